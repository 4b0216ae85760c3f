"""``multistring-sim demo``: the offline part, then the live suite over DDS analysed from its bag."""

from __future__ import annotations

import math
import re
import tempfile

import pytest

from multistring_sim.cli.main import main
from multistring_sim.logs.bag_reader import BagReader
from multistring_sim.testing import FIRST_DOMAIN_ID, LAST_DOMAIN_ID


def test_demo_offline_only_runs_no_live_part(capsys):
    assert main(['demo', '--duration', '2', '--offline']) == 0
    out = capsys.readouterr().out
    assert 'string switches' in out and 'live' not in out


@pytest.mark.timeout(180)
def test_demo_records_the_live_simulator_and_analyses_the_bag(tmp_path, capsys):
    pytest.importorskip('cyclonedds', reason='the live part needs the cyclonedds package')
    assert main(['demo', '--duration', '2', '--live-duration', '1.5', '--out', str(tmp_path)]) == 0
    out = capsys.readouterr().out
    # no --domain: a free one of the allocator's range (no other process on this host holds it)
    domain_id = int(re.search(r'loopback, domain (\d+)\)', out).group(1))
    assert FIRST_DOMAIN_ID <= domain_id <= LAST_DOMAIN_ID
    topics = BagReader(tmp_path / 'live_bag').topics()
    assert {'/support/accel', '/mass/pose', '/strings/state', '/diagnostics', '/strings/s1/wrench'} <= set(topics)
    assert (tmp_path / 'report' / 'report.html').exists()
    # the live bag carries the core's events: both switches of the first 1.5 s at cos 2 alpha
    live = out[out.index('live:'):]
    assert 'switches: 2,' in live
    assert live.count(f'ratio {math.cos(math.radians(20.0)):.9f}') == 2
    assert 'events from /diagnostics events (exact)' in out


@pytest.mark.timeout(180)
def test_demo_without_out_removes_its_temporary_directory(tmp_path, capsys, monkeypatch):
    pytest.importorskip('cyclonedds', reason='the live part needs the cyclonedds package')
    monkeypatch.setattr(tempfile, 'tempdir', str(tmp_path))  # where mkdtemp / TemporaryDirectory go
    assert main(['demo', '--duration', '1', '--live-duration', '0.3']) == 0
    out = capsys.readouterr().out
    assert 'live: 30 simulator ticks' in out and 'now removed' in out
    assert list(tmp_path.iterdir()) == []
