"""The V-shaped two-string pendulum with a fixed support: switches, their times, rest (thesis Sec. II)."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from multistring_sim.physics.model import EventKind, Mode
from tests.physics_helpers import G, energy_j, make_sim


def v_free(alpha_deg, theta0_deg=18.0, restitution=0.0, drop_m=1.0, **extra):
    raw = {'geometry': {'preset': 'two_string', 'alpha_deg': alpha_deg, 'drop_m': drop_m}, 'mass_kg': 1.0,
           'strings': {'model': 'rigid', 'restitution': restitution},
           'initial': {'swing_angle_deg': theta0_deg}}
    raw.update(extra)
    return make_sim(raw)


def _excursion_rad(alpha, w):
    """delta with cos(alpha) - cos(alpha + delta) = w, written 2 sin(alpha + delta/2) sin(delta/2) = w."""
    d = w / math.sin(alpha)
    for _ in range(60):
        f = 2 * math.sin(alpha + d / 2) * math.sin(d / 2) - w
        df = math.cos(alpha + d / 2) * math.sin(d / 2) + math.sin(alpha + d / 2) * math.cos(d / 2)
        step = f / df
        d -= step
        if abs(step) <= 1e-17 * d:
            break
    return d


def _swing_time_s(l, phi_max, delta):
    """Time to swing from phi_max - delta to phi_max on a simple pendulum of length l (quadrature).

    t = sqrt(l / 2g) * int_0^delta d(eps) / sqrt(cos(phi_max - eps) - cos(phi_max)); with
    eps = delta sin^2(beta) the integrand is smooth, and the difference of cosines is written
    2 sin(phi_max - eps/2) sin(eps/2), so tiny swings keep full precision.
    """
    def integrand(beta):
        eps = delta * math.sin(beta) ** 2
        if eps == 0.0:
            return 2 * delta / math.sqrt(delta * math.sin(phi_max))
        return 2 * delta * math.sin(beta) * math.cos(beta) / math.sqrt(
            2 * math.sin(phi_max - eps / 2) * math.sin(eps / 2))
    return math.sqrt(l / (2 * G)) * quad(integrand, 0.0, math.pi / 2, epsabs=0.0, epsrel=2e-14, limit=200)[0]


def exact_switches(alpha_deg, theta0_deg, n, drop_m=1.0):
    """Switch times, speeds before/after and amplitudes from the piecewise simple-pendulum motion.

    Between switches the load swings about one anchor as a simple pendulum of length
    l = drop / cos(alpha) (string angle phi from the vertical, switch at phi = alpha).  A plastic
    switch keeps the speed component across the new string: u -> u cos(2 alpha).  Stops when
    the half-swings are below 1e-18 s (the series' tail is then negligible).
    """
    a = math.radians(alpha_deg)
    l = drop_m / math.cos(a)
    theta0 = math.radians(theta0_deg)
    t = _swing_time_s(l, a + theta0, theta0)
    u = math.sqrt(2 * G * l * (math.cos(a) - math.cos(a + theta0)))
    out = []
    for _ in range(n):
        u_after = u * math.cos(2 * a)
        delta = _excursion_rad(a, u_after ** 2 / (2 * G * l))
        half = 2 * _swing_time_s(l, a + delta, delta) if delta > 0 else 0.0
        out.append((t, u, u_after, delta, half))
        t += half
        u = u_after
        if half < 1e-18:
            break
    return out


def impacts(events):
    return [e for e in events if e.kind is EventKind.IMPACT]


@pytest.mark.parametrize('alpha_deg', [10.0, 15.0, 30.0])
def test_switch_scales_speed_by_cos_two_alpha(alpha_deg):
    sim = v_free(alpha_deg)
    hits = impacts(sim.advance_to(10.0).events)
    assert len(hits) >= 10
    c = math.cos(math.radians(2 * alpha_deg))
    for e in hits[:10]:
        assert e.load_speed_after_mps / e.load_speed_before_mps == pytest.approx(c, rel=1e-10)


@pytest.mark.parametrize('alpha_deg', [10.0, 15.0, 30.0])
def test_switch_times_match_exact_quadrature(alpha_deg):
    sim = v_free(alpha_deg)
    hits = impacts(sim.advance_to(10.0).events)[:10]
    exact = exact_switches(alpha_deg, 18.0, 10)
    assert len(hits) == 10
    for e, (t, u, u_after, _amp, _half) in zip(hits, exact, strict=True):
        assert abs(e.t_s - t) <= 1e-9
        assert e.load_speed_before_mps == pytest.approx(u, rel=1e-9)
        assert e.load_speed_after_mps == pytest.approx(u_after, rel=1e-9)
    # Strings alternate: the load always switches to the other string.
    names = [e.string for e in hits]
    assert all(a != b for a, b in zip(names, names[1:], strict=False))


@pytest.mark.parametrize('alpha_deg', [10.0, 30.0])
def test_amplitude_after_switch_follows_from_energy(alpha_deg):
    exact = exact_switches(alpha_deg, 18.0, 6)
    a = math.radians(alpha_deg)
    l = 1.0 / math.cos(a)
    sim = v_free(alpha_deg)
    for t, _u, _ua, amp, half in exact:
        # The swing between two switches is symmetric: it turns half-way.
        snap = sim.advance_to(t + half / 2)
        x, _, z = snap.position_m
        anchor_x = -math.copysign(l * math.sin(a), x)  # the anchor on the far side
        phi = math.atan2(abs(x - anchor_x), -z)
        assert phi - a == pytest.approx(amp, abs=1e-10)


@pytest.mark.parametrize('alpha_deg', [10.0, 30.0])
def test_load_reaches_rest_at_accumulation_time_of_switch_series(alpha_deg):
    # Sum the exact half-swing series until its terms vanish (a geometric tail).
    exact = exact_switches(alpha_deg, 18.0, 2000)
    t_rest = exact[-1][0] + exact[-1][4]
    sim = v_free(alpha_deg)
    snap = sim.advance_to(t_rest + 1.0)
    rest = [e for e in snap.events if e.kind is EventKind.REST]
    assert len(rest) == 1
    # ~150 switches, each located to ~1e-11 s: their sum, not one event, sets this tolerance.
    assert rest[0].t_s == pytest.approx(t_rest, abs=3e-9)
    assert snap.mode is Mode.REST
    assert np.allclose(snap.position_m, (0.0, 0.0, -1.0), atol=1e-9)
    # and stays at rest
    later = sim.advance_to(t_rest + 30.0)
    assert later.mode is Mode.REST and not later.events
    assert np.allclose(later.position_m, (0.0, 0.0, -1.0), atol=1e-9)
    tension = G / (2 * math.cos(math.radians(alpha_deg)))  # eq. 2.42, m = 1 kg
    assert later.tensions_n['s1'] == pytest.approx(tension, rel=1e-9)
    assert later.tensions_n['s2'] == pytest.approx(tension, rel=1e-9)


@pytest.mark.parametrize('alpha_deg', [45.0, 50.0, 60.0])
def test_v_at_or_above_45_deg_stops_dead_at_first_switch(alpha_deg):
    sim = v_free(alpha_deg, theta0_deg=10.0)
    snap = sim.advance_to(5.0)
    hits = impacts(snap.events)
    assert len(hits) == 1
    assert hits[0].load_speed_after_mps == pytest.approx(0.0, abs=1e-12)
    rest = [e for e in snap.events if e.kind is EventKind.REST]
    assert len(rest) == 1 and rest[0].t_s == hits[0].t_s
    assert snap.mode is Mode.REST and snap.speed_mps <= 1e-12


def test_restitution_rebound_flies_free_until_a_string_is_taut_again():
    sim = v_free(10.0, restitution=0.5)
    snap = sim.advance_to(3.0)
    kinds = [(e.kind, e.string) for e in snap.events]
    first = kinds.index((EventKind.IMPACT, 's1'))
    assert kinds[first + 1][0] in (EventKind.SLACK, EventKind.FREE_FLIGHT)
    assert (EventKind.FREE_FLIGHT, None) in kinds[first:first + 3]
    i_ff = kinds.index((EventKind.FREE_FLIGHT, None))
    assert snap.events[i_ff + 1].kind is EventKind.IMPACT  # caught again
    # Newton's rule on string s1: its speed along the string reverses with factor r.
    e = snap.events[first]
    assert e.load_speed_after_mps < e.load_speed_before_mps


def test_lossless_switch_keeps_speed():
    sim = v_free(10.0, strings={'model': 'rigid', 'restitution': 0.0, 'lossless_switch': True})
    e0 = energy_j(sim)
    hits = impacts(sim.advance_to(10.0).events)
    assert len(hits) > 10
    for e in hits:
        assert e.load_speed_after_mps == pytest.approx(e.load_speed_before_mps, rel=1e-12)
    assert energy_j(sim) == pytest.approx(e0, abs=1e-9)


def test_same_input_same_trajectory():
    runs = []
    for _ in range(2):
        sim = v_free(15.0, restitution=0.3)
        trace = []
        for k in range(1, 400):
            s = sim.advance_to(k * 0.01)
            trace.append((s.position_m, s.velocity_mps, tuple(st.tension_n for st in s.strings),
                          tuple((e.t_s, e.kind, e.string) for e in s.events)))
        runs.append(trace)
    assert runs[0] == runs[1]
