"""The sudden-stop profile (thesis Figs 95, 100) makes the load jump, as the thesis meant it to."""

from __future__ import annotations

import numpy as np
import pytest

from multistring_sim.motion.profiles import build_support
from multistring_sim.physics import geometry
from multistring_sim.physics.model import EventKind, Mode, Scenario
from multistring_sim.physics.simulation import Simulation

G = 9.81
# A gentle build-up (peak 2 V / T_b = 0.67 m/s^2, below the V's limit g tan(10 deg) = 1.73 m/s^2,
# so the load stays at rest) to 1 m/s forward and 1 m/s up (Fig. 100: horizontal and vertical),
# then a stop over 50 ms: 20 m/s^2 of deceleration, twice g upward, throws the load off both strings.
STOP = {'profile': 'sudden_stop', 'cruise_velocity_mps': [1.0, 0.0, 1.0], 'build_s': 3.0, 'coast_s': 0.5,
        'stop_duration_s': 0.05}
STOP_START_S, STOP_END_S = 3.5, 3.55


def _sim() -> Simulation:
    return Simulation(Scenario(geometry.two_string(10.0, 1.0), 1.0), build_support(STOP, G))


def test_load_stays_at_rest_during_the_gentle_build_up():
    sim = _sim()
    for t in np.linspace(0.5, STOP_START_S - 1e-3, 8):
        snap = sim.advance_to(float(t))
        assert not snap.events
        np.testing.assert_allclose(snap.position_m, (0.0, 0.0, -1.0), atol=1e-12)
        assert snap.speed_mps < 1e-12
        assert all(s.taut for s in snap.strings)


def test_sudden_stop_throws_the_load_into_free_flight_when_the_stop_starts():
    sim = _sim()
    sim.advance_to(STOP_START_S - 1e-3)
    snap = sim.advance_to(STOP_START_S + 0.01)
    flights = [e for e in snap.events if e.kind is EventKind.FREE_FLIGHT]
    assert len(flights) == 1
    assert flights[0].t_s == pytest.approx(STOP_START_S, abs=1e-9)
    assert snap.mode is Mode.FREE_FLIGHT


def test_flight_after_the_stop_is_the_exact_parabola():
    sim = _sim()
    start = sim.advance_to(STOP_END_S)
    assert start.mode is Mode.FREE_FLIGHT
    x0, v0 = np.array(start.position_m), np.array(start.velocity_mps)
    g = np.array([0.0, 0.0, -G])
    checked = 0
    for t in np.linspace(STOP_END_S + 0.005, STOP_END_S + 0.07, 14):
        snap = sim.advance_to(float(t))
        if snap.mode is not Mode.FREE_FLIGHT or snap.events:
            break
        dt = t - STOP_END_S
        # the support is at rest: its frame is inertial; DOP853 at 1e-12 is exact on a parabola
        np.testing.assert_allclose(snap.position_m, x0 + v0 * dt + 0.5 * g * dt * dt, atol=1e-12)
        np.testing.assert_allclose(snap.velocity_mps, v0 + g * dt, atol=1e-12)
        checked += 1
    assert checked >= 5  # the flight lasts long enough to be checked on several points


def test_jump_ends_with_a_string_catching_the_load():
    sim = _sim()
    events = []
    for t in np.linspace(STOP_START_S, STOP_START_S + 0.5, 51):
        events += sim.advance_to(float(t)).events
    kinds = [e.kind for e in events]
    assert EventKind.FREE_FLIGHT in kinds
    i = kinds.index(EventKind.FREE_FLIGHT)
    assert EventKind.IMPACT in kinds[i + 1:]
