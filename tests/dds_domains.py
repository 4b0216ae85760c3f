"""ROS_DOMAIN_IDs for DDS tests that are unique on this host, whichever test runs are going on.

Two test runs on one machine (two ``scripts/test`` at once, a developer's run beside CI) must not
see each other's topics.  Each id is taken by an exclusive ``flock`` on a file of its own in the
system temporary directory, held by this process until it exits (the kernel releases it even when
the process is killed), so no two live processes hold the same id and nothing needs cleaning up.

Ids come from ``FIRST_ID`` to ``LAST_ID``: Cyclone DDS computes its ports from the domain id and
refuses ids above 232; ids below 100 stay free for a developer's own ROS 2 graph (ROS's default
0, the ROS bundle's 42).
"""

from __future__ import annotations

import fcntl
import os
import tempfile
from pathlib import Path
from typing import IO

FIRST_ID = 100
LAST_ID = 230
LOCK_DIR = Path(tempfile.gettempdir()) / 'multistring_sim_dds_domains'

_held: dict[int, IO[bytes]] = {}


class NoFreeDomainError(RuntimeError):
    """Every id from FIRST_ID to LAST_ID is held by some live process."""


def allocate_domain_id() -> int:
    """A domain id no other live process on this host holds; held until this process exits."""
    LOCK_DIR.mkdir(parents=True, exist_ok=True)
    start = FIRST_ID + os.getpid() % (LAST_ID - FIRST_ID + 1)  # spread concurrent runs apart
    span = LAST_ID - FIRST_ID + 1
    for k in range(span):
        domain_id = FIRST_ID + (start - FIRST_ID + k) % span
        if domain_id in _held:
            continue
        f = open(LOCK_DIR / f'{domain_id}.lock', 'wb')  # noqa: SIM115 - held open on purpose
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            f.close()
            continue
        _held[domain_id] = f
        return domain_id
    raise NoFreeDomainError(f'no free ROS_DOMAIN_ID in [{FIRST_ID}, {LAST_ID}] on this host '
                            f'(each is held by a live test process; see {LOCK_DIR})')


def release_domain_id(domain_id: int) -> None:
    """Give an id back before this process exits (a no-op for an id this process does not hold)."""
    f = _held.pop(domain_id, None)
    if f is not None:
        f.close()
