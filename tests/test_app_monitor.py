"""The one monitor: reports, the per-interval peak, the alert policy (issue 10.3)."""

from __future__ import annotations

import math

import pytest

from multistring_sim.app.monitor import ERROR, OK, WARN, Monitor, level_and_message
from multistring_sim.config import scenario_from_mapping
from multistring_sim.physics.simulation import Simulation

G = 9.81
V30 = {'geometry': {'preset': 'two_string', 'alpha_deg': 30.0, 'drop_m': 1.0}, 'mass_kg': 2.0,
       'support': {'profile': 'constant', 'accel_mps2': [0.0, 0.0, 0.0]}}


def _monitor(mapping, limits=None):
    cfg = scenario_from_mapping(mapping)
    return Monitor(Simulation(cfg.scenario, cfg.motion, cfg.settings), cfg.motion, limits), cfg


def test_rest_is_ok_with_margin_one_and_v_static_tension():
    mon, cfg = _monitor(V30)
    r = mon.tick(0.1)
    assert r.level == OK and r.message == 'ok' and r.mode == 'rest'
    assert r.margin == pytest.approx(1.0, abs=1e-12)
    expected = 2.0 * G / (2.0 * math.cos(math.radians(30.0)))  # eq. 2.42
    assert r.snapshot.tensions_n['s1'] == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize(('f', 'level'), [(0.85, OK), (0.95, WARN), (1.05, ERROR)])
def test_margin_is_one_minus_f_for_a_constant_acceleration_f_g_tan_alpha(f, level):
    """Eq. 2.63: X'' = f g tan(alpha) leaves the V a margin of 1 - f."""
    a = f * G * math.tan(math.radians(30.0))
    mon, _ = _monitor({**V30, 'support': {'profile': 'constant', 'accel_mps2': [a, 0.0, 0.0]}})
    r = mon.tick(0.2)
    assert r.margin == pytest.approx(1.0 - f, abs=1e-9)
    assert r.level == level


def test_extra_alerts_join_the_report_and_decide_the_level():
    mon, _ = _monitor(V30)
    r = mon.tick(0.01).with_alerts(warnings=['input rejected: x'], values=[('input_accepted', '3')])
    assert r.level == WARN and r.message == 'input rejected: x'
    assert ('input_accepted', '3') in r.values()
    assert dict(r.values())['margin'] == '1.0'


def test_advance_is_bounded_by_chunks_and_budget():
    mon, _ = _monitor(V30)
    mon.chunk_s, mon.budget_s = 0.01, 1e-12
    r = mon.tick(5.0)
    assert r.t_s == pytest.approx(0.01, abs=1e-15) and r.behind_s == pytest.approx(4.99, abs=1e-12)


def test_level_and_message_join_errors_first():
    assert level_and_message(['e1'], ['w1']) == (ERROR, 'e1; w1')
    assert level_and_message([], []) == (OK, 'ok')


def test_a_swing_with_every_string_taut_warns_and_a_slack_string_taut_at_rest_is_an_error():
    # One elastic string swung 10 deg: off its rest point, the string taut: WARN (no loss of support).
    one = {'geometry': {'preset': 'custom', 'strings': [{'name': 's1', 'anchor_m': [0.0, 0.0, 0.0],
                                                         'rest_length_m': 1.0}]},
           'mass_kg': 2.0, 'strings': {'model': 'elastic', 'axial_stiffness_n': 1e5},
           'initial': {'swing_angle_deg': 10.0}, 'support': {'profile': 'fixed'}}
    mon, _ = _monitor(one)
    r = mon.tick(0.3)
    assert r.errors == () and r.level == WARN and r.mode == 'swing'
    assert r.warnings[0].startswith('load left its rest point (')
    # The rigid V released from 18 deg swings on one string: the other, taut at rest, is slack: ERROR.
    mon, _ = _monitor({**V30, 'initial': {'swing_angle_deg': 18.0}})
    r = mon.tick(0.05)
    slack = [s.name for s in r.snapshot.strings if not s.taut]
    assert len(slack) == 1 and r.level == ERROR
    assert f'string {slack[0]} slack (taut at rest)' in r.errors
