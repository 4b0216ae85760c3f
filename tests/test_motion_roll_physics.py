"""Angular support motion reaches the physics as such (issue 6: a roll-only sea and the V)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from multistring_sim.motion.profiles import build_support
from multistring_sim.physics import geometry
from multistring_sim.physics.model import Mode, Scenario
from multistring_sim.physics.simulation import Simulation

G = 9.81
ROLL_DEG, ROLL_PERIOD_S = 5.0, 6.0
ALPHA_DEG, DROP_M = 30.0, 1.0
# roll about the motion reference point, support there: no linear acceleration at all
ROLL_ONLY = {'profile': 'regular_wave', 'roll': {'amplitude_deg': ROLL_DEG, 'period_s': ROLL_PERIOD_S}}


def _v_across_roll_axis() -> geometry.Geometry:
    l = DROP_M / math.cos(math.radians(ALPHA_DEG))
    s = l * math.sin(math.radians(ALPHA_DEG))
    return geometry.custom(['s1', 's2'], [(0.0, s, 0.0), (0.0, -s, 0.0)], [l, l])


def test_roll_only_sea_at_the_roll_axis_has_no_linear_acceleration():
    src = build_support(ROLL_ONLY, G)
    for t in np.linspace(0.0, 12.0, 25):
        st = src.state(float(t))
        assert st.linear_accel_mps2 == (0.0, 0.0, 0.0)
        assert st.is_rotating or math.sin(2 * math.pi * t / ROLL_PERIOD_S) == pytest.approx(0.0, abs=1e-12)


def test_v_containing_the_roll_axis_swings_as_a_free_pendulum_in_space():
    # The V's anchors lie on the roll axis (x), which is fixed in space: rolling the support
    # about it exerts nothing on the load, which swings across the V's plane as a plain
    # pendulum of length DROP about that axis (the Blackburn observation).  Released at rest
    # relative to the support at roll phi(0) = A (phi'(0) = 0), its angle in space psi obeys
    # psi'' = -(g / d) sin psi, psi(0) = A, psi'(0) = 0, and in the support frame the load is at
    # (0, d sin(psi - phi), -d cos(psi - phi)).
    A = math.radians(ROLL_DEG)
    w = 2 * math.pi / ROLL_PERIOD_S
    sim = Simulation(Scenario(geometry.two_string(ALPHA_DEG, DROP_M), 1.0), build_support(ROLL_ONLY, G))
    times = np.linspace(0.1, 12.0, 120)
    ref = solve_ivp(lambda t, y: [y[1], -(G / DROP_M) * math.sin(y[0])], (0.0, times[-1]), [A, 0.0],
                    method='DOP853', rtol=1e-13, atol=1e-14, t_eval=times, dense_output=False)
    max_swing = 0.0
    for t, psi in zip(times, ref.y[0], strict=True):
        snap = sim.advance_to(float(t))
        beta = psi - A * math.cos(w * t)
        # both integrate at tolerances <= 1e-12 (DOP853): 1e-10 m over 12 s (measured: 2e-13)
        np.testing.assert_allclose(snap.position_m, (0.0, DROP_M * math.sin(beta), -DROP_M * math.cos(beta)),
                                   atol=1e-10)
        assert snap.mode is Mode.SWING
        max_swing = max(max_swing, abs(snap.position_m[1]))
    assert max_swing > 0.05  # it really swings: about 2 A d relative to the rolling support


def test_v_across_the_roll_axis_stays_at_rest():
    # The same roll moves the load only within that V's plane, where both strings hold it:
    # the quasi-static margin stays positive (|lateral| / tan(alpha) < vertical), so it never
    # leaves its rest point and no string goes slack.
    geo = _v_across_roll_axis()
    sim = Simulation(Scenario(geo, 1.0), build_support(ROLL_ONLY, G))
    for t in np.linspace(0.1, 12.0, 120):
        snap = sim.advance_to(float(t))
        np.testing.assert_allclose(snap.position_m, geo.rest_point_m, atol=1e-9)
        assert all(s.taut for s in snap.strings)
        assert not snap.events
