"""The core's former livelock and cost cliffs (issue 10 item 7): each case finishes, with work
counted (events, integrator evaluations), never wall time (speed: bench/bench_core_cliffs.py)."""

import math

import pytest

from multistring_sim.motion.profiles import build_support
from multistring_sim.physics import geometry
from multistring_sim.physics.kinematics import Steadiness, steadiness_of
from multistring_sim.physics.model import EventKind, Mode, RigidStrings, Scenario
from multistring_sim.physics.simulation import Simulation
from tests.physics_helpers import make_sim

# the sea of the former livelock: the synthetic davit vessel it was found on (on the BEM table, davit_vessel
# since 2026-12-24, the davit head moves less and the four slings stay taut: no event to replay)
DAVIT_SEA = {'profile': 'irregular_sea', 'hs_m': 3.0, 'tp_s': 6.0, 'heading_deg': 120.0, 'seed': 2,
             'lever_arm_m': [-12.0, 7.0, 10.0], 'n_frequencies': 128, 'rao_table': 'davit_vessel_synthetic'}


def davit(motion) -> Simulation:
    """The shipped davit rescue boat: rigid four slings (H 3 m, 2.2 x 4.5 m), 1500 kg."""
    return Simulation(Scenario(geometry.four_string(3.0, 2.2, 4.5), 1500.0, RigidStrings(0.0)), motion)


class _Counted:
    """Counts the right-hand-side evaluations of a simulation (the integration work)."""

    def __init__(self, sim: Simulation) -> None:
        self.n = 0
        rhs = sim._rhs

        def counted(t, y):
            self.n += 1
            return rhs(t, y)
        sim._rhs = counted


def test_davit_sweep_case_runs_through_the_former_livelock_to_60_s():
    # Case 5 of bench/bench_motion_sweep.py's sweep at the sweep's call times 30 k / 600 s: it
    # stopped making progress at t = 22.0822057592467 s (a tension exactly -0.0 at a scan start).
    sim = davit(build_support(DAVIT_SEA, 9.81))
    times = []
    for k in range(1, 1201):
        snap = sim.advance_to(30.0 * k / 600)
        times += [e.t_s for e in snap.events]
        assert all(math.isfinite(c) for c in (*snap.position_m, *snap.tensions_n.values()))
    assert snap.t_s == 60.0 and times == sorted(times)
    assert sum(1 for t in times if 22.08 < t < 22.09) < 10  # the instant is handled, not looped on
    # the chain ends with a string going taut at ~22.08 s and the load on all four strings to the end.  That
    # last catch is a grazing one, its time ill-conditioned: 22.0822057592467 s with OpenBLAS's Haswell and
    # Sandybridge kernels (the instant of the livelock), 22.0872 s with its SkylakeX one
    assert 22.08 < times[-1] < 22.09 and len(times) > 100
    assert len(snap.strings) == 4 and all(s.taut for s in snap.strings)


def _released_v(restitution: float, **integ) -> Simulation:
    raw = {'geometry': {'preset': 'two_string', 'alpha_deg': 10.0, 'drop_m': 1.0}, 'mass_kg': 1.0,
           'strings': {'model': 'rigid', 'restitution': restitution}, 'initial': {'swing_angle_deg': 18.0}}
    if integ:
        raw['integrator'] = integ
    return make_sim(raw)


def test_v_with_small_restitution_takes_its_slow_rebounds_plastic_with_events_exact():
    # r = 0.0086: the rebound after a slow approach (r times it) hops below the gap's round-off
    # floor; it cost ~10,000 integrator restarts per simulated second.  Now a rebound slower than
    # chatter_speed_mps is its chatter's limit, and the events agree with a 4x tighter run.
    sim = _released_v(0.0086)
    counter = _Counted(sim)
    events = sim.advance_to(10.0).events
    assert counter.n < 20_000  # 1,208 here; it was 601,755 evaluations for these 10 s
    tight = _released_v(0.0086, rtol=2.5e-14, atol=2.5e-14).advance_to(10.0).events
    assert [(e.kind, e.string) for e in events] == [(e.kind, e.string) for e in tight]
    assert max(abs(a.t_s - b.t_s) for a, b in zip(events, tight, strict=True)) < 1e-9
    assert sum(e.kind is EventKind.IMPACT for e in events) > 20


@pytest.mark.parametrize('spec', [{'profile': 'fixed'}, {'profile': 'constant', 'accel_mps2': [0.5, 0.2, 0.0]}])
def test_load_held_by_four_taut_strings_under_a_steady_support_costs_no_integration(spec):
    motion = build_support(spec, 9.81)
    assert steadiness_of(motion) >= Steadiness.PIECEWISE_CONSTANT
    sim = davit(motion)
    counter = _Counted(sim)
    first = sim.advance_to(1.0)
    for k in range(2, 3601):
        snap = sim.advance_to(float(k))
    assert counter.n == 0 and snap.mode is Mode.REST and snap.t_s == 3600.0
    assert snap.tensions_n == first.tensions_n and not snap.events


def test_a_motion_that_declares_nothing_is_varying_and_still_exact():
    class Plain:
        def state(self, t_s):
            return build_support({'profile': 'fixed'}, 9.81).state(t_s)

        def breakpoints_s(self, t0_s, t1_s):
            return ()
    assert steadiness_of(Plain()) is Steadiness.VARYING
    held = davit(Plain()).advance_to(2.0)
    assert held.tensions_n == davit(build_support({'profile': 'fixed'}, 9.81)).advance_to(2.0).tensions_n


def test_a_load_at_rest_after_a_zeno_chain_keeps_its_step_across_short_advances():
    # The first-step cap after an event (a tenth of the last event gap) held for ever after the
    # V's chain accumulated (gaps of ~1e-6 s): every 1 ms advance then took 4 steps (49 evaluations).
    from multistring_sim.physics.kinematics import SampledSupport, SupportState
    support = SampledSupport()
    raw = {'geometry': {'preset': 'two_string', 'alpha_deg': 30.0, 'drop_m': 1.0}, 'mass_kg': 1.0,
           'initial': {'swing_angle_deg': 10.0}}
    sim = Simulation(make_sim(raw).scenario, support)
    for k in range(6001):  # 1 kHz samples of a support at rest until the V has come to rest
        support.append(k * 1e-3, SupportState())
        snap = sim.advance_to(k * 1e-3)
        support.discard_before(k * 1e-3)
    assert snap.mode is Mode.REST
    counter = _Counted(sim)
    for k in range(6001, 6101):
        support.append(k * 1e-3, SupportState())
        sim.advance_to(k * 1e-3)
    # At most two DOP853 steps (12 evaluations each, + the first) per advance: the step carried
    # over is the last, clipped one, so advances alternate 0.6 + 0.4 ms; it was four.
    assert counter.n <= 100 * 25
