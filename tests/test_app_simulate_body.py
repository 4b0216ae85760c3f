"""``multistring-sim simulate`` for a rigid-body load: the rest (roll and pitch from level, tensions), the
attitude from the rest attitude sampled every 0.1 s and the largest tilt (the monitor's Attitude)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from types import SimpleNamespace

import pytest
from scipy.spatial.transform import Rotation

from multistring_sim.app.scenario import _core_body_fields, body_load_from_mapping, load_scenario_mapping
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


@pytest.mark.skipif(not _core_body_fields(), reason='the core has no body load yet (Scenario.body, kernel_api.md 1)')
def test_simulate_reports_the_bodys_attitude_and_largest_tilt(capsys):
    assert main(['simulate', str(BOAT), '--duration', '2', '--json']) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out['body_samples']) == 20 and out['body_samples'][-1][0] == pytest.approx(2.0)
    assert out['body_max_tilt']['tilt_deg'] == max(r[4] for r in out['body_samples'])
    assert out['final']['bodies']
    assert main(['simulate', str(BOAT), '--duration', '1']) == 0
    text = capsys.readouterr().out
    assert 'body at rest: CoG' in text and 'largest tilt sampled every 0.1 s' in text
