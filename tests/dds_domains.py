"""ROS_DOMAIN_IDs for DDS tests that are unique on this host, whichever test runs are going on.

The allocator is the harness's own (:func:`multistring_sim.testing.allocate_domain_id`, an
exclusive ``flock`` per id held until the process exits), so the suite, the demo and a user's
tests built on ``multistring_sim.testing`` never share a domain on one machine.
"""

from multistring_sim.testing import (
    DOMAIN_LOCK_DIR,
    FIRST_DOMAIN_ID,
    LAST_DOMAIN_ID,
    NoFreeDomainError,
    allocate_domain_id,
    release_domain_id,
)

__all__ = ['DOMAIN_LOCK_DIR', 'FIRST_DOMAIN_ID', 'LAST_DOMAIN_ID', 'NoFreeDomainError', 'allocate_domain_id',
           'release_domain_id']
