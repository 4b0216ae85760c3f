"""The planar driven V-pendulum between switches: thesis eq. 2.60 (motion) and eq. 2.61 (tension).

Mapping to the thesis (Sec. II.D.2, Fig. 85): its theta > 0 is the load on the -x side hanging
from the front string s1 (anchor at +x), the string at psi = alpha + theta from the vertical;
its X'' is our xdd and its Y'' our zdd.  On s1 eq. 2.60 reads

    theta'' + (g + Y'') / l sin(theta + alpha) - X'' / l cos(theta + alpha) = 0.

On the other string (theta < 0) the thesis's rule is that alpha takes the sign of theta, in the
first line of its derivation: theta'' + (g + Y'')/l sin(theta - alpha) - X''/l cos(theta - alpha) = 0.
(The expanded line printed as eq. 2.60 carries sign(theta) on the X'' term as well, which breaks
the mirror symmetry x -> -x; the unexpanded form is the physics.)  Eq. 2.61, with the same rule:

    T = m (theta'^2 l + X'' sin(theta + alpha) + Y'' cos(theta + alpha) + g cos(theta + alpha)).

The reference is scipy's DOP853 at rtol 1e-13 on the one-angle equation, restarted from the
simulator's state just after each switch (the switch itself is the impact rule, tested elsewhere).
"""

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from multistring_sim.config import load_scenario
from multistring_sim.physics.model import EventKind, Mode
from multistring_sim.physics.simulation import Simulation
from multistring_sim.physics.statics import holding_tensions, quasi_static_tensions
from tests.physics_helpers import G, make_sim

CONFIG = Path(__file__).resolve().parent.parent / 'config'

ALPHA_DEG = 10.0
DROP_M = 1.0
AMP = (1.0, 0.0, 0.5)      # support acceleration amplitudes x, y, z (m/s^2): no jump
PERIOD = (0.8, 1.0, 0.6)   # s
PHASE = (0.3, 0.0, 1.1)    # rad


def support_accel(t):
    return tuple(A * math.sin(2 * math.pi * t / P + p) for A, P, p in zip(AMP, PERIOD, PHASE, strict=True))


def driven_v(theta0_deg, rate_deg_s=0.0):
    raw = {'geometry': {'preset': 'two_string', 'alpha_deg': ALPHA_DEG, 'drop_m': DROP_M}, 'mass_kg': 1.0,
           'strings': {'model': 'rigid', 'restitution': 0.0},
           # the config's swing angle is towards +x: thesis theta = -swing_angle
           'initial': {'swing_angle_deg': -theta0_deg, 'swing_rate_deg_s': -rate_deg_s},
           'support': {'profile': 'sine', 'amplitude_mps2': list(AMP), 'period_s': list(PERIOD),
                       'phase_rad': list(PHASE)}}
    return make_sim(raw)


def thesis_angle(sign, position, velocity):
    """(theta, theta') of the thesis from the load's state on s1 (sign +1) or s2 (sign -1)."""
    a = math.radians(ALPHA_DEG)
    l = DROP_M / math.cos(a)
    anchor_x = sign * l * math.sin(a)
    x, _, z = position
    vx, _, vz = velocity
    # psi: the taut string's angle from the vertical, towards the load's side
    dx, dz = sign * (anchor_x - x), -z
    psi = math.atan2(dx, dz)
    psi_rate = (-sign * vx * dz + dx * vz) / (dx * dx + dz * dz)
    return sign * (psi - a), sign * psi_rate


def eq_2_60_rhs(sign):
    a = sign * math.radians(ALPHA_DEG)  # alpha takes the sign of theta (thesis)
    l = DROP_M / abs(math.cos(a))

    def rhs(t, y):
        X, _, Y = support_accel(t)
        th, w = y
        return [w, -(G + Y) / l * math.sin(th + a) + X / l * math.cos(th + a)]
    return rhs


def eq_2_61_tension(sign, t, theta, rate, m=1.0):
    a = sign * math.radians(ALPHA_DEG)
    l = DROP_M / abs(math.cos(a))
    X, _, Y = support_accel(t)
    return m * (rate * rate * l + X * math.sin(theta + a) + Y * math.cos(theta + a) + G * math.cos(theta + a))


def run_segments(theta0_deg, t_end, samples_per_segment=40):
    """Simulate; return the switch times and, per segment, (string sign, samples of t, state, tension)."""
    probe = driven_v(theta0_deg)
    events = probe.advance_to(t_end).events
    assert not [e for e in events if e.kind is EventKind.FREE_FLIGHT], 'the drive must not make the load jump'
    switches = [e.t_s for e in events if e.kind is EventKind.IMPACT]
    sim = driven_v(theta0_deg)
    bounds = [0.0, *switches, t_end]
    segments = []
    for t0, t1 in zip(bounds, bounds[1:], strict=False):
        # just past the switch (advancing exactly to its time may stop a round-off short of it)
        t0 = t0 + 1e-7 if t0 > 0.0 else t0
        snap = sim.advance_to(t0)
        taut = [s.name for s in snap.strings if s.taut]
        assert len(taut) == 1
        sign = 1 if taut == ['s1'] else -1
        start = (snap.position_m, snap.velocity_mps)
        rows = []
        for frac in np.linspace(0.0, 1.0, samples_per_segment + 2)[1:-1]:
            t = t0 + frac * (t1 - t0)
            s = sim.advance_to(t)
            assert [r.name for r in s.strings if r.taut] == taut
            rows.append((t, s.position_m, s.velocity_mps, s.tensions_n[taut[0]]))
        segments.append((sign, t0, t1, start, rows))
    return switches, segments


def test_driven_v_swing_between_switches_equals_direct_integration_of_eq_2_60():
    switches, segments = run_segments(15.0, 3.0)
    assert len(switches) >= 3
    assert segments[0][0] == 1  # starts on s1 (thesis theta > 0)
    worst = 0.0
    for sign, t0, t1, (p0, v0), rows in segments:
        ref = solve_ivp(eq_2_60_rhs(sign), (t0, t1), list(thesis_angle(sign, p0, v0)), method='DOP853',
                        rtol=1e-13, atol=1e-14, dense_output=True)
        for t, p, v, _T in rows:
            theta, _ = thesis_angle(sign, p, v)
            worst = max(worst, abs(theta - float(ref.sol(t)[0])))
    assert worst <= 1e-8


def test_driven_v_switch_happens_where_eq_2_60_brings_theta_back_to_zero():
    switches, segments = run_segments(15.0, 3.0, samples_per_segment=1)
    for (sign, t0, t1, (p0, v0), _rows), t_switch in zip(segments, switches, strict=False):
        def crossing(t, y):
            return y[0]
        crossing.terminal = True
        ref = solve_ivp(eq_2_60_rhs(sign), (t0, t1 + 0.5), list(thesis_angle(sign, p0, v0)), method='DOP853',
                        rtol=1e-13, atol=1e-14, events=crossing)
        t_ref = [t for t in ref.t_events[0] if t > t0 + 1e-6][0]
        # the event is located to round-off on both sides; the integrators differ by ~1e-12 s
        assert abs(t_ref - t_switch) <= 1e-9


def test_driven_v_taut_string_tension_equals_eq_2_61():
    _switches, segments = run_segments(15.0, 3.0)
    for sign, *_bounds, rows in segments:
        for t, p, v, tension in rows:
            theta, rate = thesis_angle(sign, p, v)
            # same state: eq. 2.61 is the simulator's constraint force to round-off
            assert tension == pytest.approx(eq_2_61_tension(sign, t, theta, rate), rel=1e-11, abs=1e-11)
            assert tension > 0.0


def test_eq_2_61_tension_along_the_reference_trajectory():
    # The tension of the reference solution itself: a 1e-8 rad error in the angle moves it by at
    # most m g 1e-8 plus 2 m l theta' d(theta'), well below 1e-6 N.
    _switches, segments = run_segments(15.0, 3.0, samples_per_segment=20)
    sign, t0, t1, (p0, v0), rows = segments[0]
    ref = solve_ivp(eq_2_60_rhs(sign), (t0, t1), list(thesis_angle(sign, p0, v0)), method='DOP853',
                    rtol=1e-13, atol=1e-14, dense_output=True)
    for t, _p, _v, tension in rows:
        th, w = ref.sol(t)
        assert tension == pytest.approx(eq_2_61_tension(sign, t, float(th), float(w)), abs=1e-6)


# --------------------------------------------------------------------------- thesis ramp (Sec. III.A)

def ramp_sim():
    cfg = load_scenario(CONFIG / 'thesis_four_string_ramp.yaml')
    return cfg, Simulation(cfg.scenario, cfg.motion, cfg.settings)


def test_ramp_string_3_slackens_first_at_the_eq_3_9_zero_crossing():
    # Eq. (3.9): T3 = 0 where 8 t = g / H ... (H = 2 m, ramp rates 2 and 4 m/s^3): t = g / 16.
    _cfg, sim = ramp_sim()
    snap = sim.advance_to(1.0)
    first = snap.events[0]
    assert (first.kind, first.string) == (EventKind.SLACK, 's3')
    # located by Brent's method on the tension to round-off of the time
    assert abs(first.t_s - G / 16.0) <= 1e-9
    assert [e for e in snap.events if e.t_s < first.t_s] == []


def test_ramp_three_strings_hold_the_load_at_rest_after_string_3_slackens():
    cfg, sim = ramp_sim()
    geo, m = cfg.scenario.geometry, cfg.scenario.mass_kg
    x0 = np.array(geo.rest_point_m)
    U = np.array([(np.array(s.anchor_m) - x0) / s.rest_length_m for s in geo.strings]).T  # columns: to anchors
    i3 = geo.index('s3')
    checked = 0
    for t in np.linspace(0.3, 1.2, 19):
        snap = sim.advance_to(float(t))
        assert snap.mode is Mode.REST
        np.testing.assert_allclose(snap.position_m, x0, atol=1e-12)
        T = np.array([s.tension_n for s in snap.strings])
        assert float(T.min()) >= 0.0
        state = cfg.motion.state(float(t))
        f_app = np.array(state.apparent_accel_mps2(tuple(x0), (0.0, 0.0, 0.0)))
        # the strings balance the apparent weight: sum_i T_i u_i = -m f_app
        np.testing.assert_allclose(U @ T, -m * f_app, atol=1e-10 * m * G)
        eq_3_9 = quasi_static_tensions(geo, m, state)
        if t < G / 16.0:
            assert all(s.taut for s in snap.strings)
            np.testing.assert_allclose(T, eq_3_9, rtol=1e-10)
        else:
            assert [s.name for s in snap.strings if s.taut] == ['s1', 's2', 's4']
            assert T[i3] == 0.0
            assert eq_3_9[i3] < 0.0  # the minimum-norm statics would have s3 push
            np.testing.assert_allclose(T, holding_tensions(geo, m, state)[0], rtol=1e-10, atol=1e-12)
            checked += 1
    assert checked >= 10


# --------------------------------------------------------------------------- jump (sudden stop)

def jump_sim():
    cfg = load_scenario(CONFIG / 'thesis_two_string_jump.yaml')
    return cfg, Simulation(cfg.scenario, cfg.motion, cfg.settings)


def test_sudden_stop_throws_the_load_into_free_flight_and_the_flight_is_the_exact_parabola():
    cfg, sim = jump_sim()
    stop_end = cfg.motion.stop_end_s
    events = sim.advance_to(stop_end + 1.0).events
    kinds = [e.kind for e in events]
    i_ff = kinds.index(EventKind.FREE_FLIGHT)
    assert cfg.motion.stop_start_s - 1e-9 <= events[i_ff].t_s < stop_end
    catch = next(e for e in events[i_ff:] if e.kind is EventKind.IMPACT)
    assert catch.t_s > stop_end
    _, ref = jump_sim()
    s0 = ref.advance_to(stop_end)
    assert s0.mode is Mode.FREE_FLIGHT
    p0, u0 = np.array(s0.position_m), np.array(s0.velocity_mps)
    gvec = np.array([0.0, 0.0, -G])
    for frac in np.linspace(0.02, 0.999, 25):
        tau = frac * (catch.t_s - stop_end)
        st = ref.advance_to(stop_end + tau)
        assert st.mode is Mode.FREE_FLIGHT
        # DOP853 is exact on a quadratic: only round-off remains
        np.testing.assert_allclose(st.position_m, p0 + u0 * tau + 0.5 * gvec * tau * tau, atol=1e-12)
        np.testing.assert_allclose(st.velocity_mps, u0 + gvec * tau, atol=1e-12)
    # The catch is where the parabola reaches a string's full length, and the impact rule (r = 0)
    # removes the speed along that string and keeps the rest.
    geo = cfg.scenario.geometry
    k = geo.index(catch.string)
    a, L = np.array(geo.strings[k].anchor_m), geo.strings[k].rest_length_m

    def gap(tau):
        return float(np.linalg.norm(p0 + u0 * tau + 0.5 * gvec * tau * tau - a)) - L
    tau_c = brentq(gap, 0.0, catch.t_s - stop_end + 1e-6, xtol=1e-15, rtol=1e-15)
    assert abs(stop_end + tau_c - catch.t_s) <= 1e-9
    p_c = p0 + u0 * tau_c + 0.5 * gvec * tau_c ** 2
    v_before = u0 + gvec * tau_c
    n = (p_c - a) / L
    assert float(n @ v_before) > 0.0  # moving outward: an impact
    v_after = v_before - n * float(n @ v_before)
    assert catch.load_speed_before_mps == pytest.approx(float(np.linalg.norm(v_before)), rel=1e-9)
    assert catch.load_speed_after_mps == pytest.approx(float(np.linalg.norm(v_after)), rel=1e-9)
    # Just after the catch the velocity is v_after, moved by at most |a| eps (on the string
    # |a| <= g + T / m, T / m = v^2 / L + g cos(psi) < 2 g + 1 m/s^2 here).
    eps = 1e-9
    after = ref.advance_to(catch.t_s + eps)
    np.testing.assert_allclose(after.velocity_mps, v_after, rtol=0.0, atol=(3 * G + 1.0) * eps)
    assert [s.name for s in after.strings if s.taut] == [catch.string]


def test_jump_strings_never_push_and_taut_strings_keep_their_rest_length():
    cfg, sim = jump_sim()
    lengths = {s.name: s.rest_length_m for s in cfg.scenario.geometry.strings}
    worst_taut, worst_over, taut_samples = 0.0, -math.inf, 0
    for t in np.arange(0.002, 6.0, 0.002):
        snap = sim.advance_to(float(t))
        for s in snap.strings:
            assert s.tension_n >= 0.0
            over = s.length_m - lengths[s.name]
            worst_over = max(worst_over, over)
            if s.taut:
                taut_samples += 1
                worst_taut = max(worst_taut, abs(over))
    assert taut_samples > 1000
    assert worst_taut <= 1e-9
    assert worst_over <= 1e-9
