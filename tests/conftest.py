"""Fixtures shared by the suite: DDS domain ids unique on this host (see tests/dds_domains.py)."""

from __future__ import annotations

from collections.abc import Callable, Iterator

import pytest

from tests.dds_domains import allocate_domain_id, release_domain_id


@pytest.fixture
def new_domain_id() -> Iterator[Callable[[], int]]:
    """Call it for each ROS_DOMAIN_ID the test needs; no other process on this host uses them
    while the test runs, and they are given back when it ends."""
    taken: list[int] = []

    def take() -> int:
        taken.append(allocate_domain_id())
        return taken[-1]

    yield take
    for domain_id in taken:
        release_domain_id(domain_id)


@pytest.fixture
def dds_domain_id(new_domain_id: Callable[[], int]) -> int:
    """One ROS_DOMAIN_ID that no other process on this host uses while the test runs."""
    return new_domain_id()
