"""Elastic strings: T = max(0, k e + c de/dt), k = EA / L, c = 2 zeta sqrt(k m); the rigid model as its stiff limit.

Closed forms used here:

* static: a load hanging still stretches each string by e = T / k;
* an undamped vertical string catching a load that arrives at speed v: energy
  (1/2) m v^2 + m g e = (1/2) k e^2 at the lowest point gives T_max = k e = m g + sqrt((m g)^2 + k m v^2);
* a tension-only spring-damper hit at v0 with no other force: the extension is
  x = (v0 / wd) exp(-zeta w t) sin(wd t) (w^2 = k / m, wd = w sqrt(1 - zeta^2)); the string lets go
  where the tension k x + c x' is zero, i.e. wd t = pi - 2 asin(zeta), and there |x'| = e(zeta) v0 with

      e(zeta) = exp(-zeta (pi - 2 asin zeta) / sqrt(1 - zeta^2))        (zeta < 1),
      e(1)    = exp(-2),
      e(zeta) = exp(-2 zeta acosh(zeta) / sqrt(zeta^2 - 1))             (zeta > 1, ~ 1 / (4 zeta^2)).

  The impact tests cancel gravity with a support in free fall (support acceleration -g): the load
  then feels only the string.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from multistring_sim.physics.model import EventKind
from tests.physics_helpers import G, make_sim


def restitution_of_damping(zeta):
    if zeta < 1.0:
        return math.exp(-zeta * (math.pi - 2.0 * math.asin(zeta)) / math.sqrt(1.0 - zeta * zeta))
    if zeta == 1.0:
        return math.exp(-2.0)
    return math.exp(-2.0 * zeta * math.acosh(zeta) / math.sqrt(zeta * zeta - 1.0))


def restitution_from_oscillator(zeta, w=1.0, v0=1.0):
    """e(zeta) straight from x(t) = (v0/wd) exp(-zeta w t) sin(wd t): root of k x + c x' = 0, then |x'|/v0."""
    if zeta >= 1.0:
        raise ValueError('underdamped only')
    wd = w * math.sqrt(1.0 - zeta * zeta)

    def x(t):
        return v0 / wd * math.exp(-zeta * w * t) * math.sin(wd * t)

    def xdot(t):
        return v0 / wd * math.exp(-zeta * w * t) * (wd * math.cos(wd * t) - zeta * w * math.sin(wd * t))

    def tension(t):  # per unit mass
        return w * w * x(t) + 2.0 * zeta * w * xdot(t)
    # the tension is positive from contact until it first returns to zero, before wd t = pi
    t_sep = brentq(tension, 1e-9 / w, math.pi / wd, xtol=1e-16, rtol=1e-15)
    return -xdot(t_sep) / v0


def one_elastic(position, velocity, ea_n, zeta, mass_kg=1.0, length_m=1.0, free_fall=False):
    raw = {'geometry': {'preset': 'custom',
                        'strings': [{'name': 's1', 'anchor_m': [0.0, 0.0, 0.0], 'rest_length_m': length_m}]},
           'mass_kg': mass_kg, 'strings': {'model': 'elastic', 'axial_stiffness_n': ea_n, 'damping_ratio': zeta},
           'initial': {'position_m': list(position), 'velocity_mps': list(velocity)}}
    if free_fall:
        raw['support'] = {'profile': 'constant', 'accel_mps2': [0.0, 0.0, -G]}
    return make_sim(raw)


def test_restitution_closed_form_matches_the_damped_oscillator_solution():
    for zeta in (0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99):
        assert restitution_of_damping(zeta) == pytest.approx(restitution_from_oscillator(zeta), rel=1e-12)
    assert restitution_of_damping(0.0) == 1.0
    # continuous through critical damping from both sides
    assert restitution_of_damping(1.0 - 1e-7) == pytest.approx(math.exp(-2.0), rel=1e-6)
    assert restitution_of_damping(1.0 + 1e-7) == pytest.approx(math.exp(-2.0), rel=1e-6)


def test_restitution_falls_to_zero_only_as_damping_grows():
    zetas = [0.0, 0.2, 0.5, 1.0, 2.0, 5.0, 20.0, 100.0, 1000.0]
    es = [restitution_of_damping(z) for z in zetas]
    assert all(a > b for a, b in zip(es, es[1:], strict=False))
    assert all(e > 0.0 for e in es)
    assert restitution_of_damping(1.0) == pytest.approx(0.1353352832366127, rel=1e-15)
    # heavy damping: e ~ 1 / (4 zeta^2), never zero at a finite ratio
    assert restitution_of_damping(1000.0) * 4e6 == pytest.approx(1.0, rel=1e-5)


@pytest.mark.parametrize('zeta', [0.0, 0.1, 0.5, 1.0, 2.0, 5.0, 100.0])
def test_spring_damper_impact_restitution_is_fixed_by_the_damping_ratio(zeta):
    v0 = 1.0
    sim = one_elastic((0.0, 0.0, -0.99), (0.0, 0.0, -v0), ea_n=1e4, zeta=zeta, mass_kg=2.0, free_fall=True)
    snap = sim.advance_to(0.2)
    kinds = [e.kind for e in snap.events]
    assert kinds == [EventKind.IMPACT, EventKind.SLACK, EventKind.FREE_FLIGHT]
    # the load flies back at the rebound speed, exactly along the string
    assert snap.velocity_mps[0] == 0.0 and snap.velocity_mps[1] == 0.0
    # DOP853 at rtol 1e-13 on a linear oscillator: the rebound to ~1e-11 of v0
    assert abs(snap.velocity_mps[2] - restitution_of_damping(zeta) * v0) <= 1e-9 * v0


@pytest.mark.parametrize(('ea_n', 'v_mps'), [(1e3, 0.5), (1e5, 2.0), (1e7, 3.0)])
def test_undamped_vertical_string_catching_a_falling_load_peaks_at_the_energy_tension(ea_n, v_mps):
    m, L, drop = 2.0, 1.0, 0.1
    # released 0.1 m above the string's full length, moving down at v0: caught at v
    v0 = math.sqrt(v_mps * v_mps - 2 * G * drop) if v_mps * v_mps > 2 * G * drop else None
    if v0 is None:
        sim = one_elastic((0.0, 0.0, -L + v_mps * v_mps / (2 * G)), (0.0, 0.0, 0.0), ea_n, 0.0, m, L)
    else:
        sim = one_elastic((0.0, 0.0, -L + drop), (0.0, 0.0, -v0), ea_n, 0.0, m, L)
    k = ea_n / L
    w = math.sqrt(k / m)
    snap = sim.advance_to(0.1 + 4.0 / w)  # caught, then past the lowest point
    assert snap.events[0].kind is EventKind.IMPACT
    assert snap.events[0].load_speed_before_mps == pytest.approx(v_mps, rel=1e-10)
    mg = m * G
    expect = mg + math.sqrt(mg * mg + k * m * v_mps * v_mps)
    assert sim.peak_tension_n['s1'] == pytest.approx(expect, rel=1e-6)


def test_static_extension_is_tension_over_stiffness():
    # A load dropped 1 mm into a critically damped string settles; k = EA / L.
    m, L, ea = 3.0, 2.0, 5e4
    k = ea / L
    sim = one_elastic((0.0, 0.0, -L + 1e-3), (0.0, 0.0, 0.0), ea, 1.0, m, L)
    snap = sim.advance_to(2.0)  # e^{-w t} with w = sqrt(k / m) ~ 91 rad/s: settled to round-off
    s = snap.strings[0]
    assert s.taut
    assert s.tension_n == pytest.approx(m * G, rel=1e-9)
    assert s.length_m - L == pytest.approx(s.tension_n / k, rel=1e-9)
    assert abs(snap.velocity_mps[2]) <= 1e-9


def test_v_pendulum_at_rest_on_elastic_strings_stretches_each_by_its_tension_over_k():
    raw = {'geometry': {'preset': 'two_string', 'alpha_deg': 30.0, 'drop_m': 1.0}, 'mass_kg': 2.0,
           'strings': {'model': 'elastic', 'axial_stiffness_n': 1e5, 'damping_ratio': 0.5}}
    sim = make_sim(raw)
    snap = sim.advance_to(1.0)
    L = 1.0 / math.cos(math.radians(30.0))
    k = 1e5 / L
    for s in snap.strings:
        assert s.taut
        assert s.length_m - L == pytest.approx(s.tension_n / k, rel=1e-9)
        # eq. 2.42 up to the stretched geometry (relative change of the angle ~ e / L)
        assert s.tension_n == pytest.approx(2.0 * G / (2 * math.cos(math.radians(30.0))), rel=1e-3)
    # equilibrium: the string forces balance the weight
    x = np.array(snap.position_m)
    force = np.array([0.0, 0.0, -2.0 * G])
    for spec, s in zip(sim.scenario.geometry.strings, snap.strings, strict=True):
        force += s.tension_n * (np.array(spec.anchor_m) - x) / s.length_m
    assert float(np.abs(force).max()) <= 1e-9 * 2.0 * G


def _v_start(alpha_deg, theta0_deg):
    """The rigid V's start (swung about its trailing anchor) and the taut string's anchor."""
    rigid = make_sim({'geometry': {'preset': 'two_string', 'alpha_deg': alpha_deg, 'drop_m': 1.0}, 'mass_kg': 1.0,
                      'initial': {'swing_angle_deg': theta0_deg}})
    snap = rigid.snapshot()
    taut = [i for i, s in enumerate(snap.strings) if s.taut]
    assert len(taut) == 1
    spec = rigid.scenario.geometry.strings[taut[0]]
    return np.array(snap.position_m), spec


def test_elastic_v_converges_to_the_rigid_v_with_restitution_of_its_damping_ratio():
    alpha, theta0, zeta, m = 10.0, 18.0, 0.5, 1.0
    e = restitution_of_damping(zeta)
    p0, spec = _v_start(alpha, theta0)
    geometry = {'preset': 'two_string', 'alpha_deg': alpha, 'drop_m': 1.0}
    rigid = make_sim({'geometry': geometry, 'mass_kg': m, 'strings': {'model': 'rigid', 'restitution': e},
                      'initial': {'position_m': p0.tolist(), 'velocity_mps': [0.0, 0.0, 0.0]}})
    first_impact = None
    ts = np.linspace(0.02, 0.42, 41)
    ref = []
    for t in ts:
        snap = rigid.advance_to(float(t))
        ref.append(snap.position_m)
        if first_impact is None:
            first_impact = next((ev.t_s for ev in snap.events if ev.kind is EventKind.IMPACT), None)
    assert first_impact is not None and first_impact < ts[-1] - 0.01  # the window holds the rebound
    ref = np.array(ref)
    a = np.array(spec.anchor_m)
    n = (p0 - a) / spec.rest_length_m
    errors = []
    for ea in (1e4, 1e5, 1e6):
        k = ea / spec.rest_length_m
        # the elastic load starts still, its string stretched by its static tension / k
        stretch = m * G * (-n[2]) / k
        start = a + n * (spec.rest_length_m + stretch)
        elastic = make_sim({'geometry': geometry, 'mass_kg': m,
                            'strings': {'model': 'elastic', 'axial_stiffness_n': ea, 'damping_ratio': zeta},
                            'initial': {'position_m': start.tolist(), 'velocity_mps': [0.0, 0.0, 0.0]}})
        pos = np.array([elastic.advance_to(float(t)).position_m for t in ts])
        errors.append(float(np.abs(pos - ref).max()))
    # The error falls with k like the impact's duration pi / w, w = sqrt(k / m): by sqrt(10) per
    # decade of stiffness (measured 2.9 and 3.7 here: 4.1 mm, 1.4 mm, 0.39 mm).
    assert errors[0] / errors[1] > 2.5 and errors[1] / errors[2] > 2.5
    assert errors[2] < 1e-3


@pytest.mark.timeout(60)
@pytest.mark.parametrize('angle_deg', [0.0, 30.0, 70.0])
def test_elastic_load_released_still_at_full_length_engages_its_string_at_once(angle_deg):
    # On the string's full length to round-off, pulled outward by gravity: taut from the start
    # (this start used to shrink the integrator's steps without end).  Undamped, the elastic
    # pendulum keeps its energy, the string's strain energy k e^2 / 2 included.
    m, L, ea = 1.5, 1.0, 1e5
    k = ea / L
    a = math.radians(angle_deg)
    sim = one_elastic((L * math.sin(a), 0.0, -L * math.cos(a)), (0.0, 0.0, 0.0), ea, 0.0, m, L)

    def energy():
        y = sim.state_vector()
        e = max(0.0, float(np.linalg.norm(y[:3])) - L)
        return 0.5 * m * float(y[3:] @ y[3:]) + m * G * float(y[2]) + 0.5 * k * e * e
    e0 = energy()
    first = sim.advance_to(1e-3)
    assert first.strings[0].taut and first.strings[0].tension_n > 0.0
    assert not [ev for ev in first.events if ev.kind is EventKind.IMPACT]
    snap = sim.advance_to(0.5)
    assert snap.strings[0].taut and not snap.events
    assert abs(energy() - e0) <= 1e-9 * m * G * L
