"""A plastic chain summed to an accumulation point past a call's target (``Simulation._impact``).

Below ``zeno_speed_mps`` the rest of the chain is summed in closed form: the load is at rest at its
accumulation time t_acc.  When t_acc lies beyond the stretch being integrated (the call's target, the
next breakpoint) the rest is pending: the load takes its accumulated state at once (on the chain's
strings, v = 0) and is held there, mode SWING, until t_acc, where the REST event is -- so every call
ends at its target (a node on a fine grid publishes each stamp once, in order) and the rest is the one
of a single long call.  The held state is the limit the chain converges to: the tail's own motion is
within its excursion (~1e-9 m for the V, speeds below zeno_speed_mps) and is not integrated, because
below that speed the integration is not exact (strings within TAUT_TOL_M = 1e-9 m count as taut; the
V's integrated tail comes to rest 1.2e-6 s before its summed limit at alpha 10 deg, after 126 tiny
impacts).
"""

import math

import pytest

from multistring_sim.errors import ConfigError
from multistring_sim.physics.model import EventKind, Mode
from tests.physics_helpers import make_sim
from tests.test_physics_v_pendulum import v_free


def _long_call(alpha_deg: float):
    snap = v_free(alpha_deg).advance_to(30.0)
    (rest,) = [e for e in snap.events if e.kind is EventKind.REST]
    return rest.t_s, snap


@pytest.mark.parametrize('alpha_deg', [10.0, 20.0])
def test_a_fine_grid_across_the_accumulation_point_is_served_at_each_target_with_the_long_calls_rest(alpha_deg):
    t_rest, long = _long_call(alpha_deg)
    sim = v_free(alpha_deg)
    sim.advance_to(t_rest - 0.05)
    dt = 1e-4
    t = t_rest - 0.05
    rests, held = [], 0
    while t < t_rest + 0.01:
        t += dt
        snap = sim.advance_to(t)
        assert snap.t_s == t  # every stamp is its target: once each, in order
        rests += [e.t_s for e in snap.events if e.kind is EventKind.REST]
        held += snap.mode is Mode.SWING and snap.velocity_mps == (0.0, 0.0, 0.0)
    assert held >= 1, 'no target fell between the chain being summed and its accumulation time: nothing checked'
    assert len(rests) == 1 and rests[0] == pytest.approx(t_rest, abs=1e-9)
    assert snap.mode is Mode.REST
    assert sim.advance_to(30.0).position_m == pytest.approx(long.position_m, abs=1e-12)


def test_the_held_state_is_the_accumulated_rest_with_the_rest_event_at_its_time():
    t_rest, long = _long_call(10.0)
    sim = v_free(10.0)
    t = t_rest - 0.05
    sim.advance_to(t)
    while True:  # the first target after the chain was summed
        t += 1e-4
        snap = sim.advance_to(t)
        if snap.velocity_mps == (0.0, 0.0, 0.0):
            break
    assert t < t_rest and snap.mode is Mode.SWING
    assert not [e for e in snap.events if e.kind is EventKind.REST]
    assert snap.position_m == pytest.approx(long.position_m, abs=1e-12)  # where the long call rests
    before = sim.advance_to(0.5 * (t + t_rest))
    assert before.position_m == snap.position_m and not before.events
    at = sim.advance_to(t_rest + 1e-6)
    assert [e.kind for e in at.events] == [EventKind.REST] and at.mode is Mode.REST
    assert at.events[0].t_s == pytest.approx(t_rest, abs=1e-9)


def test_a_checkpoint_while_held_restarts_bit_for_bit():
    t_rest, _ = _long_call(20.0)
    sim = v_free(20.0)
    t = t_rest - 0.05
    sim.advance_to(t)
    while sim.snapshot().velocity_mps != (0.0, 0.0, 0.0) or sim.snapshot().mode is not Mode.SWING:
        t += 1e-5
        sim.advance_to(t)
    cp = sim.checkpoint()
    assert cp.pending_rest is not None and cp.pending_rest[0] > t
    other = v_free(20.0)
    other.restart_from(cp)
    a, b = sim.advance_to(t_rest + 0.5), other.advance_to(t_rest + 0.5)
    assert [(e.kind, e.t_s) for e in a.events] == [(e.kind, e.t_s) for e in b.events]
    assert (a.position_m, a.velocity_mps, a.mode) == (b.position_m, b.velocity_mps, b.mode)


def test_a_time_before_the_simulation_time_is_refused_and_a_repeated_one_is_served():
    t_rest, _ = _long_call(10.0)
    sim = v_free(10.0)
    t = t_rest - 1e-3
    snap = sim.advance_to(t)
    assert snap.t_s == t
    with pytest.raises(ConfigError, match='t_s'):
        sim.advance_to(t - 1e-4)
    again = sim.advance_to(t)
    assert again.t_s == t and not again.events and again.position_m == snap.position_m
    assert math.isfinite(again.tensions_n[next(iter(again.tensions_n))])



def _catch_rig() -> dict:
    """String a from the origin (1 m); string b (1 m) whose line at 20 deg past the bottom on a's circle is
    within 1e-5 rad of a's path there; the load at rest 2 cm above a's sphere at 30 deg."""
    eps = 1e-5
    p = (-math.sin(math.radians(20)), 0.0, -math.cos(math.radians(20)))
    tangent = (-math.cos(math.radians(20)), 0.0, math.sin(math.radians(20)))
    n_b = (tangent[0] * math.cos(eps), math.sin(eps), tangent[2] * math.cos(eps))
    q1 = (math.sin(math.radians(30)), 0.0, -math.cos(math.radians(30)))
    return {'geometry': {'preset': 'custom', 'strings': [
        {'name': 'a', 'anchor_m': [0.0, 0.0, 0.0], 'rest_length_m': 1.0},
        {'name': 'b', 'anchor_m': [p[k] - n_b[k] for k in range(3)], 'rest_length_m': 1.0}]},
        'mass_kg': 1.0, 'strings': {'model': 'rigid', 'restitution': 0.0},
        'initial': {'position_m': [q1[0], 0.0, q1[2] + 0.02], 'velocity_mps': [0.0, 0.0, 0.0]}}


def test_a_slow_catch_after_a_faster_swing_is_not_the_tail_of_a_chain():
    # Dropped onto a (the catch leaves 0.313 m/s), the load swings through the bottom and b catches it at
    # 1.24 m/s leaving 1.24e-5 m/s, below zeno_speed_mps.  The two impacts are not one chain (the speed
    # before the second is 4x the speed after the first): no series is summed (impacts.accumulation_limit's
    # rule, the network's), no REST, the load keeps its speed.  (Before, any impact below zeno_speed_mps
    # after any earlier one was summed: REST 6.8e-6 s later, the load stopped.)
    sim = make_sim(_catch_rig())
    first, second = sim.advance_to(0.75).events
    assert (first.kind, first.string, second.kind, second.string) == (EventKind.IMPACT, 'a', EventKind.IMPACT, 'b')
    assert 0.0 < second.load_speed_after_mps < sim.settings.zeno_speed_mps
    assert second.load_speed_before_mps > 2.0 * first.load_speed_after_mps
    just_after = make_sim(_catch_rig()).advance_to(second.t_s + 1e-9)
    assert [e.kind for e in just_after.events] == [EventKind.IMPACT, EventKind.IMPACT]
    assert math.hypot(*just_after.velocity_mps) == pytest.approx(second.load_speed_after_mps, rel=1e-3)
