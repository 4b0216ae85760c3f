"""The short-call paths of ``Simulation`` (issue 11 item 7) give the records and answers of the long ones.

* the snapshot's records, filled without the frozen dataclasses' ``__init__``, equal the
  constructors' (field for field, equality and hash);
* a load held still by four rigid strings takes its tensions from the cached statics
  ``T = m pinv(N^T) f`` (``Simulation._held_tensions``): equal to the tension LCP's answer to
  round-off at every call under a varying support, and the LCP itself decides wherever a tension
  comes near zero (the four-string ramp's slack times stay the closed forms g/16 and g/8).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from multistring_sim.config import load_scenario
from multistring_sim.physics import forces, geometry
from multistring_sim.physics import simulation as simmod
from multistring_sim.physics.kinematics import SampledSupport, SupportState
from multistring_sim.physics.model import (
    ElasticStrings,
    Event,
    EventKind,
    Mode,
    RigidStrings,
    Scenario,
    Snapshot,
    StringReading,
)
from multistring_sim.physics.simulation import IntegratorSettings, Simulation
from tests.physics_helpers import G

ROOT = __import__('pathlib').Path(__file__).resolve().parents[1]


def test_fast_records_equal_the_constructors():
    r = simmod._string_reading('s1', 1.25, -0.5, 12.0, True, 13.5)
    assert r == StringReading('s1', 1.25, -0.5, 12.0, True, 13.5)
    assert hash(r) == hash(StringReading('s1', 1.25, -0.5, 12.0, True, 13.5))
    assert dataclasses.asdict(r) == dataclasses.asdict(StringReading('s1', 1.25, -0.5, 12.0, True, 13.5))
    e = simmod._event(0.5, EventKind.SLACK, 's2', 1.0, 0.75)
    assert e == Event(0.5, EventKind.SLACK, 's2', 1.0, 0.75) and e.winch is None
    snap = simmod._snapshot(1.0, (0.0, 0.0, -1.0), (0.1, 0.0, 0.0), (r,), Mode.SWING, (e,), ())
    assert snap == Snapshot(1.0, (0.0, 0.0, -1.0), (0.1, 0.0, 0.0), (r,), Mode.SWING, (e,), ())
    assert snap.points == () and snap.tensions_n == {'s1': 12.0}
    with pytest.raises(dataclasses.FrozenInstanceError):
        snap.t_s = 2.0  # type: ignore[misc]
    # every field is filled: a field added to a record must be added here too
    assert [f.name for f in dataclasses.fields(StringReading)] == list(r.__dict__)
    assert [f.name for f in dataclasses.fields(Snapshot)] == list(snap.__dict__)
    assert [f.name for f in dataclasses.fields(Event)] == list(e.__dict__)


def _held_davit() -> tuple[Simulation, SampledSupport]:
    support = SampledSupport()
    scen = Scenario(geometry.four_string(3.0, 2.2, 4.5), 1500.0, RigidStrings(0.0))
    return Simulation(scen, support, IntegratorSettings(stepper='auto')), support


def _sample(t_s: float) -> SupportState:
    return SupportState(linear_accel_mps2=(0.3 * math.sin(t_s), 0.1 * math.cos(2.0 * t_s), 0.0))


def test_held_load_tensions_equal_the_lcp_at_every_call():
    sim, support = _held_davit()
    calls = 0
    for k in range(400):
        t = 1e-3 * k
        support.append(t, _sample(t))
        snap = sim.advance_to(t)
        assert snap.mode is Mode.REST and sim._fixed
        f = support.state(t).apparent_accel_mps2(list(snap.position_m), [0.0, 0.0, 0.0])
        lcp = forces.rigid_tensions(sim._strings, f, list(snap.position_m), [0.0, 0.0, 0.0], sim._active, True)
        for i, s in enumerate(snap.strings):
            assert s.tension_n == pytest.approx(lcp[i], rel=1e-12, abs=1e-9)
            assert s.tension_n > 0.0
        calls += 1
    assert calls == 400
    assert sim._held_memo is not None and sim._held_memo[1] is not None  # the cached statics answered


def test_held_statics_give_way_to_the_lcp_near_a_slack_string():
    # The ramp: s3's tension falls through zero at g/16, s2 and s4 at g/8 (closed forms, eq. 3.9 and
    # the three-string statics); the held load's fast path must not decide any of them.
    cfg = load_scenario(ROOT / 'config' / 'thesis_four_string_ramp.yaml')
    sim = Simulation(cfg.scenario, cfg.motion, cfg.settings)
    events = []
    for k in range(1, 141):
        events += sim.advance_to(0.01 * k).events
    slack = {e.string: e.t_s for e in events if e.kind is EventKind.SLACK}
    assert slack['s3'] == pytest.approx(G / 16.0, abs=1e-9)
    assert slack['s2'] == pytest.approx(G / 8.0, abs=1e-9)
    assert slack['s4'] == pytest.approx(G / 8.0, abs=1e-9)


def test_held_statics_refuse_coplanar_strings():
    # three strings in one vertical plane cannot hold the load (rank 2): no cached statics
    sim, _ = _held_davit()
    x = [0.0, 0.0, -1.0]
    sim._held_memo = None
    flat = sim._held_projector.__func__  # type: ignore[attr-defined]

    class _Planar:
        _unit = staticmethod(lambda i, _x: ([(-1.0, 0.0, 1.0), (1.0, 0.0, 1.0), (0.0, 0.0, 1.0)][i], 1.0))
    assert flat(_Planar(), x, (0, 1, 2)) is None


@pytest.mark.parametrize('n_strings', [1, 2, 4, 7])
def test_packed_views_are_the_kernels_scratch(n_strings):
    from multistring_sim.physics import kernel, point_call
    from multistring_sim.physics.jit import plain
    work = kernel.work_arrays(n_strings)
    law = np.zeros(n_strings, dtype=np.int64)
    scratch = kernel.model_args(np.zeros((n_strings, 8)), law, 1.0, 9.81, np.zeros(n_strings, dtype=np.int64), 0,
                                np.zeros(n_strings, dtype=np.int64), 0, np.zeros(25))[9:]
    fb, ib, bb = point_call.buffers(n_strings)
    for views in (point_call.packed_views(n_strings, fb, ib, bb),
                  plain(point_call.packed_views)(n_strings, fb, ib, bb)):
        model, packed = views
        assert len(model) == len(scratch) and len(packed) == len(work)
        for got, want in zip((*model, *packed), (*scratch, *work), strict=True):
            assert got.shape == want.shape and got.dtype == want.dtype and got.flags.c_contiguous
        # disjoint views covering each buffer exactly once
        for buf in (fb, ib, bb):
            mine = [a for a in (*model, *packed) if np.shares_memory(a, buf)]
            assert sum(a.size for a in mine) == buf.size
            for a in mine:
                a.fill(1)
            assert np.all(buf == 1)
            buf.fill(0)


def test_the_packed_call_is_run_segment_to_the_bit():
    from multistring_sim.physics import kernel, point_call
    for scen in (Scenario(geometry.two_string(30.0, 1.0), 1.0, RigidStrings(0.0), initial_velocity_mps=(0.3, 0.0, 0.0)),
                 Scenario(geometry.four_string(3.0, 2.2, 4.5), 1500.0, ElasticStrings(2e7, 0.05))):
        sim = Simulation(scen, SampledSupport(), IntegratorSettings(stepper='kernel'))
        sim.advance_to(0.01)
        ks = sim._kernel
        args9 = ks.mode(sim._active, sim._form)
        y0 = np.array(sim._x + sim._v)
        outs = []
        for packed in (True, False):
            y, peaks = y0.copy(), np.full(len(sim._names), -math.inf)
            if packed:
                res = point_call.run_packed(*args9, *point_call.buffers(len(sim._names)), 0.01, y, 0.05, 0.0, 0.05,
                                            1e-13, 1e-13, 10**6, peaks)
            else:
                full = kernel.model_args(*args9)
                res = kernel.run_segment(full, 0.01, y, 0.05, 0.0, 0.05, 1e-13, 1e-13, 10**6,
                                         kernel.work_arrays(len(sim._names)), peaks)
            outs.append((res[:7], y.tolist(), peaks.tolist()))
            if packed:
                h_next = res[7]
        assert outs[0] == outs[1]
        assert outs[0][0][1] > 0.01
        # reached t_stop: the controller's proposal after the (truncated) last step, at least that step
        assert outs[0][0][0] == kernel.SEG_END and h_next > 0.0 and outs[0][0][2] > 0.0


def test_sampled_support_state_at_its_last_sample_is_the_forms_to_the_bit():
    from multistring_sim.physics.kinematics import MOTION_LINEAR, evaluate_state
    sup = SampledSupport()
    for k in range(6):
        t = 1e-3 * k
        sup.append(t, SupportState(linear_accel_mps2=(0.3 * math.sin(k), -0.0, 0.1 * k),
                                   angular_velocity_rps=(-0.0, 0.0, 0.01 * k), gravity_mps2=(0.0, -0.1, -9.8)))
        for tq in (t, t - 0.5e-3):  # the last sample (kept state) and inside the last interval
            got = sup.state(tq)
            want = evaluate_state(MOTION_LINEAR, sup._params_at(tq), tq)
            assert got == want
            for a, b in zip((*got.linear_accel_mps2, *got.angular_velocity_rps),
                            (*want.linear_accel_mps2, *want.angular_velocity_rps), strict=True):
                assert math.copysign(1.0, a) == math.copysign(1.0, b)  # signed zeros too
        assert sup.state(t) is sup.state(t)  # kept until the next sample


def test_the_pair_tensions_are_accel_intos_closed_form_to_the_bit():
    from multistring_sim.physics.kinematics import FunctionSupport
    rng = np.random.default_rng(5)
    motion = FunctionSupport(lambda t: (0.7 * math.sin(3 * t), -0.4, 0.2 * t), lambda t: (0.0, 0.1 * t, 0.05))
    sim = Simulation(Scenario(geometry.two_string(30.0, 1.0), 2.0, RigidStrings(0.0)), motion)
    assert sim._active == (0, 1)
    checked = 0
    for _ in range(300):
        x = (np.array(sim._x) + rng.normal(scale=1e-3, size=3)).tolist()
        v = rng.normal(size=3).tolist()
        t = float(rng.uniform(0.0, 5.0))
        f = motion.state(t).apparent_accel_mps2(x, v)
        _, tm = forces.accel_tensions(sim._strings, f, x, v, (0, 1))
        pair = sim._pair_tensions(t, x, v)
        assert pair == (tm[0] * 2.0, tm[1] * 2.0)
        checked += 1
    assert checked == 300
