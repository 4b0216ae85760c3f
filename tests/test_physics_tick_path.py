"""The node's tick path (``Simulation._sampled_segment`` / ``_sampled_end``): a SampledSupport advanced to its
last sample's time from within its last interval runs its one kernel segment -- the interval made in the same
compiled call (``point_call.INTERVAL``) -- and, when that segment reaches the target with no event, ends the call
without the general path's layers.  Where it applies it gives exactly what the general path gives (every
snapshot's repr, the frozen hybrid state, the peaks, to the last bit; events included: an event tick goes on
from its segment in the general path); where it does not it declines with nothing changed.  The file runs
compiled and, again, with numba disabled (the kernel stepping as plain Python)."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from multistring_sim.physics import jit, kinematics, point_call
from multistring_sim.physics.geometry import custom, four_string, two_string
from multistring_sim.physics.kinematics import FixedSupport, SampledSupport, Steadiness, SupportState, steadiness_of
from multistring_sim.physics.model import ElasticStrings, RigidStrings, Scenario
from multistring_sim.physics.simulation import IntegratorSettings, Simulation
from multistring_sim.physics.winch import WinchCommand, WinchSpec

ROOT = Path(__file__).resolve().parents[1]
NESTED = os.environ.get('MULTISTRING_SIM_NESTED') == '1'
#: The node's: the kernel (also as plain Python when numba is off), a 1 ms guard interval.
KERNEL = IntegratorSettings(stepper='kernel', guard_interval_s=1e-3)
G = 9.81


def _v(**kw: object) -> Scenario:
    return Scenario(two_string(30.0, 1.0), 2.0, RigidStrings(0.0), **kw)  # type: ignore[arg-type]


def _four_elastic() -> Scenario:
    return Scenario(four_string(2.0, 2.0, 1.0), 500.0, ElasticStrings(2e7, 0.05))


def _one_string() -> Scenario:
    geo = custom(['s1'], [(0.0, 0.0, 0.0)], [1.0])
    return Scenario(geo, 1.0, RigidStrings(0.0), initial_position_m=(math.sin(0.4), 0.0, -math.cos(0.4)))


def _sway(k: int, amp: float) -> SupportState:
    return SupportState((amp * math.sin(2 * math.pi * 0.5 * k * 0.01), 0.0, 0.3 * amp * math.cos(0.7 * k * 0.01)),
                        (0.0, 0.02 * math.sin(0.3 * k * 0.01), 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, -G))


def _pair(scenario: Scenario, settings: IntegratorSettings = KERNEL) -> tuple[Simulation, Simulation, list[int]]:
    """(tick path, general path only, [ticks the tick path ended]) on two SampledSupports fed alike."""
    fast = Simulation(scenario, SampledSupport(), settings)
    general = Simulation(scenario, SampledSupport(), settings)
    general._sampled_segment = lambda t_s: None  # type: ignore[method-assign]
    ended: list[int] = []
    end = fast._sampled_end

    def counted(t_s: float, out: tuple) -> object:
        snap = end(t_s, out)
        ended.append(snap is not None)
        return snap

    fast._sampled_end = counted  # type: ignore[method-assign]
    return fast, general, ended


def _same(a: Simulation, b: Simulation) -> None:
    assert a.checkpoint() == b.checkpoint()
    assert repr((a._peak, a._report_peak, a._snap_peak)) == repr((b._peak, b._report_peak, b._snap_peak))
    assert (a._h, a._events_total) == (b._h, b._events_total)


def _run(scenario: Scenario, amp: float, ticks: int, mid_every: int = 0) -> tuple[int, int, int]:
    """Both paths ticked at every sample (and, every ``mid_every`` ticks, once inside the interval first):
    the same snapshots, states and peaks; (ticks the tick path ended, ticks it ran and handed on, events)."""
    fast, general, ended = _pair(scenario)
    events = 0
    for k in range(ticks):
        t = 0.01 * k
        for sim in (fast, general):
            sim.motion.append(t, _sway(k, amp))  # type: ignore[attr-defined]
        targets = [t - 0.004, t] if mid_every and k % mid_every == 0 and k else [t]
        for target in targets:
            a, b = fast.advance_to(target), general.advance_to(target)
            assert repr(a) == repr(b)
            events += len(a.events)
            _same(fast, general)
        if k % 7 == 0:  # the tensions kept for the next asker (the kernel's end tensions)
            assert repr(fast.take_interval_peaks_n()) == repr(general.take_interval_peaks_n())
    return sum(ended), len(ended) - sum(ended), events



def test_the_swinging_v_ticks_as_the_general_path_events_included():
    n_end, n_on, events = _run(_v(initial_velocity_mps=(0.3, 0.0, 0.0)), 1.3 * G * math.tan(math.radians(30.0)),
                               120 if NESTED else 400)
    assert events > 0 and n_on > 0  # strings going slack and taut: ticks handed on to the general path
    assert n_end > 0.8 * (n_end + n_on)  # the tick path ends the others


def test_the_elastic_four_string_and_one_string_tick_as_the_general_path():
    n_end, n_on, _ = _run(_four_elastic(), 0.8, 40 if NESTED else 150)
    assert n_end > 0.9 * (n_end + n_on)
    n_end, n_on, _ = _run(_one_string(), 0.5, 40 if NESTED else 150, mid_every=5)
    assert n_end > 0.8 * (n_end + n_on)


def test_a_load_in_free_flight_ticks_as_the_general_path():
    thrown = Scenario(two_string(30.0, 1.0), 2.0, RigidStrings(0.0), initial_velocity_mps=(0.0, 0.0, 3.0))
    n_end, _, events = _run(thrown, 0.0, 100)
    assert n_end > 0 and events > 0  # flying (no string taut), then caught


def test_a_sampled_support_declares_no_steadiness():
    # the tick path skips _closed_form_flow, which applies to AT_REST_LEVEL motions only
    assert steadiness_of(SampledSupport()) is Steadiness.VARYING and not hasattr(SampledSupport, 'steadiness')


def _fed(sim: Simulation, ticks: int) -> Simulation:
    for k in range(ticks):
        sim.motion.append(0.01 * k, _sway(k, 0.5))  # type: ignore[attr-defined]
        sim.advance_to(0.01 * k)
    return sim


def _declines(sim: Simulation, t_s: float) -> None:
    before = sim.checkpoint()
    assert sim._sampled_segment(t_s) is None
    assert sim.checkpoint() == before


def test_the_tick_path_declines_what_it_does_not_take():
    v = _fed(Simulation(_v(), SampledSupport(), KERNEL), 5)
    v.motion.append(0.05, _sway(5, 0.5))  # type: ignore[attr-defined]
    v.motion.append(0.06, _sway(6, 0.5))  # type: ignore[attr-defined]
    _declines(v, 0.06)  # a sample time inside (t, t_s): a breakpoint
    _declines(v, 0.055)  # not the last sample's time
    _declines(v, math.nan)
    for settings in (IntegratorSettings(stepper='scipy'),
                     IntegratorSettings(stepper='kernel', reproject_interval_s=0.005)):
        _declines(_fed(Simulation(_v(), SampledSupport(), settings), 3), 0.03)  # (no sample at 0.03 yet either)
        sim = _fed(Simulation(_v(), SampledSupport(), settings), 3)
        sim.motion.append(0.03, _sway(3, 0.5))  # type: ignore[attr-defined]
        _declines(sim, 0.03)
    # three rigid strings taut: held still (and projected in Python)
    four = _fed(Simulation(Scenario(four_string(2.0, 2.0, 1.0), 5.0, RigidStrings(0.0)), SampledSupport(), KERNEL), 3)
    four.motion.append(0.03, _sway(3, 0.5))  # type: ignore[attr-defined]
    assert len(four._active) >= 3
    _declines(four, 0.03)


def test_the_general_path_alone_takes_winches_and_other_motions():
    geo = two_string(30.0, 1.0)
    L = geo.strings[0].rest_length_m
    wound = Scenario(geo.with_winches({'s1': 'a', 's2': 'b'}), 1.0, RigidStrings(0.0),
                     winches=(WinchSpec('a', L, 1.0, 1.0), WinchSpec('b', L, 1.0, 1.0)),
                     winch_commands=(('a', WinchCommand(0.0, 0.1)), ('b', WinchCommand(0.0, 0.1))))
    for sim in (Simulation(wound, SampledSupport(), KERNEL), Simulation(_v(), FixedSupport(), KERNEL)):
        def refused(t_s: float) -> None:
            raise AssertionError('the tick path was tried')
        sim._sampled_segment = refused  # type: ignore[method-assign]
        if isinstance(sim.motion, SampledSupport):
            sim.motion.append(0.0, SupportState())
            sim.motion.append(0.01, SupportState())
        sim.advance_to(0.01)


def test_the_interval_made_in_the_kernel_call_is_the_motions_own():
    fast, general, _ = _pair(_v(initial_velocity_mps=(0.3, 0.0, 0.0)))
    for k in range(4):
        for sim in (fast, general):
            sim.motion.append(0.01 * k, _sway(k, 2.0))  # type: ignore[attr-defined]
            sim.advance_to(0.01 * k)
        if not k:
            continue  # one sample: no interval
        fm, gm = fast.motion, general.motion
        assert fm._segment[:2] == gm._segment[:2] and fm._segment[2].tolist() == gm._segment[2].tolist()
        assert fm._last_row.tolist() == gm._last_row.tolist()  # type: ignore[union-attr]
        assert fm.state_row(0.01 * k) is fm._last_row
    p, end = kinematics.interval_arrays()
    assert p.shape == (kinematics.LINEAR_SIZE,) and end.shape == (kinematics.STATE_SIZE,)
    assert all(a.flags.c_contiguous and a.flags.writeable and a.flags.aligned for a in (p, end))
    assert point_call.INTERVAL not in (point_call.PROJECT, point_call.END_TENSIONS)


@pytest.mark.skipif(not jit.ENABLED or NESTED, reason='runs this file again with numba disabled')
def test_this_file_passes_with_numba_disabled():
    env = dict(os.environ, NUMBA_DISABLE_JIT='1', MULTISTRING_SIM_NESTED='1')
    out = subprocess.run([sys.executable, '-m', 'pytest', '-q', '-p', 'no:cacheprovider', __file__], cwd=ROOT,
                         env=env, capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-2000:]


def test_a_failure_after_the_tick_paths_segment_leaves_the_simulation_as_before():
    from multistring_sim.errors import SimulationError
    fast, general, _ = _pair(_v(initial_velocity_mps=(0.3, 0.0, 0.0)))
    amp = 1.3 * G * math.tan(math.radians(30.0))
    failed = 0
    for k in range(200 if not NESTED else 80):
        t = 0.01 * k
        for sim in (fast, general):
            sim.motion.append(t, _sway(k, amp))  # type: ignore[attr-defined]
        before = fast.checkpoint()
        handle = fast._handle_guard

        def broken(i: int, direction: int) -> None:
            raise SimulationError('broken on purpose', fast._t, fast._state_repr())

        fast._handle_guard = broken  # type: ignore[method-assign]
        try:
            snap = fast.advance_to(t)  # no event: the tick as it is
        except SimulationError:
            failed += 1
            assert fast.checkpoint() == before  # the event tick's segment (run ahead) left no trace
            snap = None
        finally:
            fast._handle_guard = handle  # type: ignore[method-assign]
        if snap is None:
            snap = fast.advance_to(t)  # and again, as if the failure had not been
        assert repr(snap) == repr(general.advance_to(t))
        _same(fast, general)
    assert failed > 0
