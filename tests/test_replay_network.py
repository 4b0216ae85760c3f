"""``multistring-sim replay`` with a rigging network: the support motion of a recorded bag drives the
hook network of tests/test_ros_network_node.py offline (make_simulation picks the network core).

The recording: the thesis V at rest on a fixed support (config/thesis_two_string_rest.yaml, 1 s), so
the replayed support is at rest too.  The network's winch profile runs offline: a speed step to
0.2 m/s at 0.5 s reached at 2 m/s^2 (0.5 .. 0.6 s).  References: every string stays taut, the fall
carries (m + m_h) g at rest and (m + m_h)(g - a) while the drum accelerates; the hook ends at the
paid-out 2 + 0.01 + 0.2 * 0.4 m below the anchor.
"""

from __future__ import annotations

import json

import pytest

from multistring_sim.cli import analyze_cmd
from multistring_sim.cli.main import main
from tests.test_ros_network_node import HOOK, MASS, NETWORK

G = 9.81


def test_a_recorded_support_motion_replays_through_a_hook_network(tmp_path, capsys):
    recorded = tmp_path / 'rest'
    assert main(['simulate', 'config/thesis_two_string_rest.yaml', '--duration', '1.0', '--out', str(recorded)]) == 0
    other = tmp_path / 'hook.yaml'
    other.write_text(NETWORK + f'gravity_mps2: {G}\n')
    capsys.readouterr()
    assert main(['replay', str(recorded), '--config', str(other), '--out', str(tmp_path / 'replayed'),
                 '--json']) == 0
    result = json.loads(capsys.readouterr().out)
    replayed = result['replayed']
    assert replayed['peak_tension_n']['fall'] == pytest.approx((MASS + HOOK) * G, rel=1e-9)
    assert replayed['peak_tension_n']['s1'] == pytest.approx(MASS * G / 2, rel=1e-9)
    assert replayed['point_min_z_m'] == {'hook': pytest.approx(-(2.0 + 0.01 + 0.2 * 0.4), abs=1e-9)}
    assert result['recorded']['point_min_z_m'] == {}  # the V has no free point
    assert replayed['attitude_max_abs_deg'] is None and replayed['free_flight_jumps'] == 0
    fall = analyze_cmd.analyze_bag(tmp_path / 'replayed', None)['strings']['fall']
    assert fall['min_n'] == pytest.approx((MASS + HOOK) * (G - 2.0), rel=1e-9)  # while the drum accelerates


def test_the_replay_table_names_the_hooks_lowest_point(tmp_path, capsys):
    recorded = tmp_path / 'rest'
    assert main(['simulate', 'config/thesis_two_string_rest.yaml', '--duration', '1.0', '--out', str(recorded)]) == 0
    other = tmp_path / 'hook.yaml'
    other.write_text(NETWORK + f'gravity_mps2: {G}\n')
    capsys.readouterr()
    assert main(['replay', str(recorded), '--config', str(other), '--out', str(tmp_path / 'replayed')]) == 0
    out = capsys.readouterr().out
    line = next(x for x in out.splitlines() if x.startswith('lowest z of hook (m)'))
    assert line.split()[-2:] == ['-', '-2.0900']
