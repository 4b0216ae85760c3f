"""Hypothesis properties of the rigid core: energy never grows for r <= 1 with a fixed support.

Impacts (eq. 2.48-2.55 as an impulse complementarity problem) remove or keep kinetic energy, never
add it; between events the flow conserves energy.  The tolerance is what the method leaves: DOP853
at rtol 1e-13 over the run, events located to round-off, and the projection onto the taut
strings' spheres (at most TAUT_TOL_M = 1e-9 m of height per event, i.e. m g 1e-9 J), summed
over at most a few hundred events: 1e-7 of the energy scale m g (L + v^2 / 2g).
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from multistring_sim.physics.model import EventKind
from tests.physics_helpers import make_sim

G = 9.81
T_END_S = 1.0
SAMPLES = 10
# derandomize: the same 25 examples on every run, so the suite's time on CI is bounded and repeatable
# derandomize: the same examples on every run, so the time on CI (2 cores) is bounded and repeatable
PROPERTY = settings(max_examples=25, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])

mass = st.floats(0.05, 200.0)
restitution = st.one_of(st.just(0.0), st.just(1.0), st.floats(0.0, 1.0))
# Coordinates on a 1 mm grid: Hypothesis otherwise mixes in constants from every loaded module
# (1e-6, 1e-11, ...), so the derandomized examples, and the suite's time, changed with the test
# selection.  The near-degenerate crease those constants found is its own test below.
component = st.integers(-2000, 2000).map(lambda k: k / 1000.0)


def energy_j(snap, m, g=G):
    v = np.array(snap.velocity_mps)
    return 0.5 * m * float(v @ v) + m * g * snap.position_m[2]


def check_energy_never_grows(raw, length_scale_m):
    sim = make_sim(raw)
    m = sim.scenario.mass_kg
    snap = sim.snapshot()
    e0 = energy_j(snap, m)
    scale = m * G * length_scale_m + 0.5 * m * snap.speed_mps ** 2
    tol = 1e-7 * scale
    worst = -math.inf
    previous = e0
    events = 0
    for t in np.linspace(T_END_S / SAMPLES, T_END_S, SAMPLES):
        snap = sim.advance_to(float(t))
        e = energy_j(snap, m)
        events += len(snap.events)
        # never above the start, and never up from one sample to the next (no source of energy)
        assert e <= e0 + tol, (e - e0) / scale
        assert e <= previous + tol, (e - previous) / scale
        previous = min(previous, e)
        worst = max(worst, e - e0)
        assert all(s.tension_n >= 0.0 for s in snap.strings)
    return worst


@PROPERTY
@given(alpha_deg=st.floats(3.0, 87.0), drop_m=st.floats(0.2, 3.0), m=mass, r=restitution,
       swing=st.floats(-1.0, 1.0), rate_deg_s=st.floats(-120.0, 120.0))
def test_v_pendulum_energy_never_grows_for_restitution_at_most_one(alpha_deg, drop_m, m, r, swing, rate_deg_s):
    # swung about the trailing anchor, the load stays within the other string's reach below the
    # support line: |theta| < 90 - alpha
    theta_deg = swing * (89.0 - alpha_deg)
    raw = {'geometry': {'preset': 'two_string', 'alpha_deg': alpha_deg, 'drop_m': drop_m}, 'mass_kg': m,
           'strings': {'model': 'rigid', 'restitution': r},
           'initial': {'swing_angle_deg': theta_deg, 'swing_rate_deg_s': rate_deg_s}}
    check_energy_never_grows(raw, drop_m / math.cos(math.radians(alpha_deg)))


@PROPERTY
@given(anchor=st.tuples(component, component, component), length_m=st.floats(0.2, 3.0), m=mass, r=restitution,
       direction=st.tuples(component, component, st.floats(-2.0, -0.05)), reach=st.floats(0.5, 1.0),
       velocity=st.tuples(component, component, component))
def test_one_string_energy_never_grows_for_restitution_at_most_one(anchor, length_m, m, r, direction, reach, velocity):
    d = np.array(direction)
    d /= np.linalg.norm(d)
    position = np.array(anchor) + d * length_m * reach
    raw = {'geometry': {'preset': 'custom',
                        'strings': [{'name': 's1', 'anchor_m': list(anchor), 'rest_length_m': length_m}]},
           'mass_kg': m, 'strings': {'model': 'rigid', 'restitution': r},
           'initial': {'position_m': position.tolist(), 'velocity_mps': list(velocity)}}
    check_energy_never_grows(raw, length_m)


@PROPERTY
@given(a1=st.tuples(component, component, component.map(lambda c: c / 4)),
       a2=st.tuples(component, component, component.map(lambda c: c / 4)),
       below=st.floats(0.3, 2.0), slack=st.tuples(st.one_of(st.just(0.0), st.floats(0.0, 0.5)),
                                                  st.one_of(st.just(0.0), st.floats(0.0, 0.5))),
       m=mass, r=restitution, velocity=st.tuples(component, component, component))
def test_two_string_custom_energy_never_grows_for_restitution_at_most_one(a1, a2, below, slack, m, r, velocity):
    a1, a2 = np.array(a1), np.array(a2)
    start = (a1 + a2) / 2 - np.array([0.0, 0.0, below])  # the load starts here, within both strings' reach
    lengths = [float(np.linalg.norm(start - a)) + s for a, s in zip((a1, a2), slack, strict=True)]
    raw = {'geometry': {'preset': 'custom',
                        'strings': [{'name': 'a', 'anchor_m': a1.tolist(), 'rest_length_m': lengths[0]},
                                    {'name': 'b', 'anchor_m': a2.tolist(), 'rest_length_m': lengths[1]}]},
           'mass_kg': m, 'strings': {'model': 'rigid', 'restitution': r},
           'initial': {'position_m': start.tolist(), 'velocity_mps': list(velocity)}}
    check_energy_never_grows(raw, max(lengths))


# Found by the property above: two equal strings whose anchors lie (to 1e-6 m) on the y axis, the
# load moving along the circle where both spheres meet.  Each plastic impact on one string sends
# the load inward on the other, which catches it again ~1e-7 s later: a chain whose speed *normal
# to the crease* falls geometrically while the speed along it stays (ratio 1 - 3e-13 per impact).
# The core takes the chain's limit once the speed across the crease is below zeno_speed_mps: both
# strings taut, the load sliding along the crease.
CREASE = {'geometry': {'preset': 'custom', 'strings': [
    {'name': 'a', 'anchor_m': [-1e-06, 0.0, 0.0], 'rest_length_m': 0.7532027214469602},
    {'name': 'b', 'anchor_m': [1e-11, 1.0515427165782452, 0.0], 'rest_length_m': 0.7532027214469602}]},
    'mass_kg': 0.05, 'strings': {'model': 'rigid', 'restitution': 0.0},
    'initial': {'position_m': [-4.999949999999999e-07, 0.5257713582891226, -0.5393318258711585],
                'velocity_mps': [1.0515427165782452, -2.0, 0.987579509458747]}}


@pytest.mark.timeout(120)
def test_load_on_the_crease_of_two_taut_strings_does_not_chatter_between_them():
    sim = make_sim(CREASE)
    m = sim.scenario.mass_kg
    e0 = energy_j(sim.snapshot(), m)
    snap = sim.advance_to(0.46845)  # the first impact on a is at 0.4537 s
    impacts = [e for e in snap.events if e.kind is EventKind.IMPACT]
    # catching the second string once, then both taut: a handful of events, not ~100
    assert len(impacts) <= 10
    assert all(s.taut for s in snap.strings)
    assert all(abs(s.length_m - 0.7532027214469602) <= 1e-9 for s in snap.strings)
    assert energy_j(snap, m) <= e0 + 1e-9
