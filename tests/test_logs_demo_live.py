"""``multistring-sim demo``: the offline part, then the live suite over DDS analysed from its bag."""

from __future__ import annotations

import math

import pytest

from multistring_sim.cli.main import main
from multistring_sim.logs.bag_reader import BagReader
from tests.dds_domains import allocate_domain_id


def test_demo_offline_only_runs_no_live_part(capsys):
    assert main(['demo', '--duration', '2', '--offline']) == 0
    out = capsys.readouterr().out
    assert 'string switches' in out and 'live' not in out


@pytest.mark.timeout(180)
def test_demo_records_the_live_simulator_and_analyses_the_bag(tmp_path, capsys):
    pytest.importorskip('cyclonedds', reason='the live part needs the cyclonedds package')
    assert main(['demo', '--duration', '2', '--live-duration', '1.5', '--domain', str(allocate_domain_id()),
                 '--out', str(tmp_path)]) == 0
    out = capsys.readouterr().out
    topics = BagReader(tmp_path / 'live_bag').topics()
    assert {'/support/accel', '/mass/pose', '/strings/state', '/diagnostics', '/strings/s1/wrench'} <= set(topics)
    assert (tmp_path / 'report' / 'report.html').exists()
    # the live bag carries the core's events: both switches of the first 1.5 s at cos 2 alpha
    live = out[out.index('live:'):]
    assert 'switches: 2,' in live
    assert live.count(f'ratio {math.cos(math.radians(20.0)):.9f}') == 2
    assert 'events from /diagnostics events (exact)' in out
