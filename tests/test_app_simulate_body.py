"""``multistring-sim simulate`` for a rigid-body load: the rest (roll and pitch from level, tensions), the
attitude from the rest attitude sampled every 0.1 s and the largest tilt (the monitor's Attitude)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from types import SimpleNamespace

import pytest
from scipy.spatial.transform import Rotation

from multistring_sim.app.scenario import body_load_from_mapping, load_scenario_mapping
from multistring_sim.cli import simulate_cmd
from multistring_sim.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
BOAT = ROOT / 'config' / 'davit_rescue_boat_body.yaml'


def test_attitude_deg_is_roll_pitch_yaw_tilt_from_the_rest_attitude():
    rest = Rotation.from_euler('xyz', [1.0, -3.0, 20.0], degrees=True)
    now = rest * Rotation.from_euler('ZYX', [5.0, 2.0, -4.0], degrees=True)

    def wxyz(r):
        x, y, z, w = r.as_quat()
        return (w, x, y, z)
    roll, pitch, yaw, tilt = simulate_cmd.attitude_deg(wxyz(rest), wxyz(now))
    assert (roll, pitch, yaw) == pytest.approx((-4.0, 2.0, 5.0), abs=1e-10)
    z0, z1 = rest.apply([0, 0, 1.0]), now.apply([0, 0, 1.0])
    assert tilt == pytest.approx(math.degrees(math.acos(float(z0 @ z1))), abs=1e-6)


def test_the_body_rest_block_of_the_report_is_the_statics():
    load = body_load_from_mapping(load_scenario_mapping(BOAT))
    out = simulate_cmd.body_rest_dict(SimpleNamespace(body=load))  # type: ignore[arg-type]
    assert out['roll_deg'] == pytest.approx(0.0, abs=1e-10)
    assert out['pitch_deg'] == pytest.approx(-3.6348, abs=1e-4)  # trimmed by the stern (bow up)
    assert out['tensions_n'] == load.rest.tensions_n and out['position_m'] == list(load.rest.position_m)
    json.dumps(out, allow_nan=False)


def test_simulate_reports_the_bodys_attitude_and_largest_tilt(capsys):
    assert main(['simulate', str(BOAT), '--duration', '2', '--json']) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out['body_samples']) == 20 and out['body_samples'][-1][0] == pytest.approx(2.0)
    assert out['body_max_tilt']['tilt_deg'] == max(r[4] for r in out['body_samples'])
    assert out['final']['bodies']
    assert main(['simulate', str(BOAT), '--duration', '1']) == 0
    text = capsys.readouterr().out
    assert 'body at rest: CoG' in text and 'largest tilt sampled every 0.1 s' in text


def test_the_four_string_thesis_case_as_a_body_at_its_cog_reproduces_the_point_load_through_simulate():
    # config/body_thesis_four_string.yaml = config/thesis_four_string_ramp.yaml with the load a 0.2 m cube
    # whose four lifting points are its CoG: the point-load Simulation and the body on NetworkSimulation
    # (make_simulation's two choices) give the same events -- T3 = 0 at 8 t = g / H (eq. 3.9), t =
    # 0.613125 s -- the same peaks and final state, to the integrators' tolerance (rtol 1e-12 for 1 s)
    from multistring_sim.app.offline import NetworkRun, make_simulation
    from multistring_sim.physics.simulation import Simulation
    body = simulate_cmd.load(str(ROOT / 'config' / 'body_thesis_four_string.yaml'), [])
    point = simulate_cmd.load(str(ROOT / 'config' / 'thesis_four_string_ramp.yaml'), [])
    assert isinstance(make_simulation(body.scenario, body.motion, body.settings), NetworkRun)
    assert isinstance(make_simulation(point.scenario, point.motion, point.settings), Simulation)
    a, b = simulate_cmd.run(body, 1.0), simulate_cmd.run(point, 1.0)
    slack = [e for e in b['events'] if e['kind'] == 'slack']
    assert [e['string'] for e in slack] == ['s3'] and slack[0]['t_s'] == pytest.approx(9.81 / 16.0, abs=1e-9)
    assert [(e['kind'], e['string']) for e in a['events']] == [(e['kind'], e['string']) for e in b['events']]
    for ea, eb in zip(a['events'], b['events'], strict=True):
        assert ea['t_s'] == pytest.approx(eb['t_s'], abs=1e-9)
    assert a['peak_tension_n'] == pytest.approx(b['peak_tension_n'], rel=1e-8)
    fa, fb = a['final'], b['final']
    assert fa['position_m'] == pytest.approx(fb['position_m'], abs=1e-9)
    assert fa['velocity_mps'] == pytest.approx(fb['velocity_mps'], abs=1e-9)
    assert {k: s['tension_n'] for k, s in fa['strings'].items()} == \
        pytest.approx({k: s['tension_n'] for k, s in fb['strings'].items()}, rel=1e-8, abs=1e-9)
    # the body neither turns nor spins (no lever arm): tilt 0 at every sample
    assert max(r[4] for r in a['body_samples']) < 1e-9


def test_a_body_started_turned_and_spinning_turns_steadily_while_its_cog_follows_the_point_load():
    # the thesis cube (isotropic inertia, lifting points at its CoG: no torque) started at roll 10 deg
    # spinning at w = (0, 0.3, 0.5) rad/s (support axes; the ramp's support does not turn): R(t) =
    # Rot(w t) R0 exactly, the CoG's motion and events the point load's
    from scipy.spatial.transform import Rotation
    sets = ['initial.attitude_rpy_deg=[10.0, 0.0, 0.0]', 'initial.angular_velocity_rps=[0.0, 0.3, 0.5]']
    body = simulate_cmd.load(str(ROOT / 'config' / 'body_thesis_four_string.yaml'), sets)
    point = simulate_cmd.load(str(ROOT / 'config' / 'thesis_four_string_ramp.yaml'), [])
    a, b = simulate_cmd.run(body, 1.0), simulate_cmd.run(point, 1.0)
    assert [(e['kind'], e['string']) for e in a['events']] == [(e['kind'], e['string']) for e in b['events']]
    assert a['final']['position_m'] == pytest.approx(b['final']['position_m'], abs=1e-9)
    (fb,) = a['final']['bodies'].values()
    w, x, y, z = fb['orientation_wxyz']
    expect = Rotation.from_rotvec([0.0, 0.3, 0.5]) * Rotation.from_euler('xyz', [10.0, 0.0, 0.0], degrees=True)
    assert (Rotation.from_quat([x, y, z, w]) * expect.inv()).magnitude() < 1e-9
    assert fb['angular_velocity_rps'] == pytest.approx([0.0, 0.3, 0.5], abs=1e-12)
