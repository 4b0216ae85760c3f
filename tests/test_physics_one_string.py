"""One string: the exact elliptic period, energy conservation, and the slack point past 90 deg."""

import math

import numpy as np
import pytest

from multistring_sim.physics.model import EventKind
from tests.physics_helpers import G, energy_j, one_string, pendulum_period_s


@pytest.mark.parametrize('amplitude_deg', [5.0, 30.0, 60.0, 85.0])
def test_one_string_period_equals_elliptic_integral_period(amplitude_deg):
    L = 1.0
    amp = math.radians(amplitude_deg)
    v0 = math.sqrt(2 * G * L * (1 - math.cos(amp)))
    sim = one_string((0.0, 0.0, -L), (v0, 0.0, 0.0), L)
    period = pendulum_period_s(L, amp)
    snap = sim.advance_to(period)
    # Back at the bottom after one period: a timing error dt shows as a displacement v0 * dt.
    dt = math.hypot(snap.position_m[0], snap.position_m[2] + L) / v0
    assert dt / period <= 1e-9
    assert snap.velocity_mps[0] == pytest.approx(v0, rel=1e-9)
    assert not snap.events  # no string event on a swing below 90 deg


def test_one_string_energy_drift_below_1e_10_over_100_periods():
    L, amp = 1.0, math.radians(85.0)
    sim = one_string((L * math.sin(amp), 0.0, -L * math.cos(amp)), (0.0, 0.0, 0.0), L)
    e0 = energy_j(sim)
    swing_energy = G * L * (1 - math.cos(amp))  # energy above the rest point; the level of zero is arbitrary
    period = pendulum_period_s(L, amp)
    worst = 0.0
    for k in range(1, 101):
        sim.advance_to(k * period)
        worst = max(worst, abs(energy_j(sim) - e0) / swing_energy)
    assert worst <= 1e-10


def test_string_drift_stays_below_1e_9_m():
    L, amp = 1.0, math.radians(85.0)
    sim = one_string((L * math.sin(amp), 0.0, -L * math.cos(amp)), (0.0, 0.0, 0.0), L)
    for k in range(1, 201):
        snap = sim.advance_to(k * 0.37)
        assert abs(snap.strings[0].length_m - L) <= 1e-9


def test_swing_past_90_deg_goes_slack_where_cos_phi_is_two_thirds_cos_phi_max():
    L = 1.0
    phi_max = math.radians(130.0)  # where the swing would turn if the string could push
    v0 = math.sqrt(2 * G * L * (1 - math.cos(phi_max)))
    sim = one_string((0.0, 0.0, -L), (v0, 0.0, 0.0), L)
    slack_phi = math.acos(2.0 / 3.0 * math.cos(phi_max))
    snap = sim.advance_to(1.0)
    kinds = [e.kind for e in snap.events]
    assert kinds[:2] == [EventKind.SLACK, EventKind.FREE_FLIGHT]
    slack = snap.events[0]
    # The position at the slack event: recompute by re-running to its time.
    sim2 = one_string((0.0, 0.0, -L), (v0, 0.0, 0.0), L)
    s2 = sim2.advance_to(slack.t_s)
    x, _, z = s2.position_m
    phi = math.atan2(x, -z)
    assert phi == pytest.approx(slack_phi, abs=1e-9)
    assert math.cos(phi) == pytest.approx(2.0 / 3.0 * math.cos(phi_max), abs=1e-10)
    # Speed there from energy: v^2 = 2 g L (cos phi - cos phi_max).
    assert s2.speed_mps == pytest.approx(math.sqrt(2 * G * L * (math.cos(phi) - math.cos(phi_max))), rel=1e-9)


def test_free_flight_after_slack_follows_parabola_and_is_caught():
    L = 1.0
    phi_max = math.radians(130.0)
    v0 = math.sqrt(2 * G * L * (1 - math.cos(phi_max)))
    sim = one_string((0.0, 0.0, -L), (v0, 0.0, 0.0), L)
    snap = sim.advance_to(3.0)
    ev = snap.events
    i_ff = [e.kind for e in ev].index(EventKind.FREE_FLIGHT)
    catch = next(e for e in ev[i_ff:] if e.kind is EventKind.IMPACT)
    t_slack = ev[i_ff].t_s
    ref = one_string((0.0, 0.0, -L), (v0, 0.0, 0.0), L)
    s0 = ref.advance_to(t_slack)
    p0, u0 = np.array(s0.position_m), np.array(s0.velocity_mps)
    for frac in (0.25, 0.5, 0.75, 0.999):
        t = t_slack + frac * (catch.t_s - t_slack)
        st = ref.advance_to(t)
        tau = t - t_slack
        expect = p0 + u0 * tau + np.array([0.0, 0.0, -0.5 * G * tau * tau])
        assert np.allclose(st.position_m, expect, atol=1e-10)
        assert st.strings[0].length_m < L  # inside the string's reach while it flies
    at_catch = ref.advance_to(catch.t_s)
    assert at_catch.strings[0].length_m == pytest.approx(L, abs=1e-9)
    # Plastic catch (r = 0): the speed along the string is removed, the tangential part kept.
    tau = catch.t_s - t_slack
    v_before = u0 + np.array([0.0, 0.0, -G * tau])
    n = np.array(at_catch.position_m) / L
    v_expect = v_before - n * float(n @ v_before)
    assert catch.load_speed_before_mps == pytest.approx(float(np.linalg.norm(v_before)), rel=1e-9)
    assert catch.load_speed_after_mps == pytest.approx(float(np.linalg.norm(v_expect)), rel=1e-9)


def test_closed_form_flow_equals_the_integrated_flow():
    """The exact elliptic-function flow (support at rest) and DOP853 agree on a swing and its events."""
    from multistring_sim.physics.simulation import IntegratorSettings, Simulation
    L = 1.0
    phi_max = math.radians(130.0)  # passes 90 deg: slack, free flight, catch
    v0 = math.sqrt(2 * G * L * (1 - math.cos(phi_max)))
    ref = one_string((0.0, 0.0, -L), (v0, 0.0, 0.0), L)
    runs = []
    for closed in (True, False):
        sim = Simulation(ref.scenario, ref.motion, IntegratorSettings(closed_form_flows=closed))
        runs.append((sim, sim.advance_to(2.5)))
    (a, sa), (b, sb) = runs
    assert np.allclose(sa.position_m, sb.position_m, atol=1e-9)
    assert [(e.kind, e.string) for e in sa.events] == [(e.kind, e.string) for e in sb.events]
    for ea, eb in zip(sa.events, sb.events, strict=True):
        assert abs(ea.t_s - eb.t_s) <= 1e-10
    assert a.peak_tension_n['s1'] == pytest.approx(b.peak_tension_n['s1'], rel=1e-9)
