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
from multistring_sim.errors import ConfigError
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


def test_support_state_of_is_the_constructors_record():
    from multistring_sim.physics.kinematics import support_state_of
    a, w, dw, g = (0.1, -0.0, 2.0), (0.0, 0.3, -0.1), (1e-3, 0.0, 0.0), (0.0, -0.2, -9.8)
    st = support_state_of(a, w, dw, g)
    assert st == SupportState(a, w, dw, g) and hash(st) == hash(SupportState(a, w, dw, g))
    assert [f.name for f in dataclasses.fields(SupportState)] == list(st.__dict__)
    assert st.linear_accel_mps2 is a and st.gravity_mps2 is g  # the caller's tuples, as the constructor keeps them
    with pytest.raises(dataclasses.FrozenInstanceError):
        st.gravity_mps2 = (0.0, 0.0, 0.0)  # type: ignore[misc]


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


@pytest.mark.parametrize(('n_strings', 'n_wound'), [(1, 0), (2, 1), (4, 0), (7, 3)])
def test_packed_views_are_the_kernels_scratch(n_strings, n_wound):
    from multistring_sim.physics import kernel, point_call
    from multistring_sim.physics.jit import plain
    work = kernel.work_arrays(n_strings)
    rng = np.random.default_rng(n_strings)
    S = rng.normal(size=(n_strings + n_wound, forces.N_COLS))
    law = rng.integers(0, 3, size=n_strings)
    active = np.zeros(n_strings, dtype=np.int64)
    full = kernel.model_args(S, law, 1.5, 9.81, active, 0, np.zeros(n_strings, dtype=np.int64), 0, np.zeros(25))
    fb, ib, bb = point_call.buffers(S, law, 1.5, 9.81)
    assert fb[0] == 1.5 and fb[1] == 9.81 and ib.tolist()[:3] == [n_strings, n_strings + n_wound, 0]
    S_v, law_v = point_call.views(fb, ib, bb)[:2]
    assert S_v.tolist() == S.tolist() and law_v.tolist() == law.tolist()  # the model's own, copied in
    for views in (point_call.packed_views(fb, ib, bb), plain(point_call.packed_views)(fb, ib, bb),
                  point_call.views(fb, ib, bb)):
        S_v, law_v, active_v, taut_v, model, packed, end, y, peaks = views
        want_model = (S, law, active, full[6], *full[9:])
        got_model = (S_v, law_v, active_v, taut_v, *model)
        assert len(model) == len(full) - 9 and len(packed) == len(work)
        for got, want in zip((*got_model, *packed), (*want_model, *work), strict=True):
            assert got.shape == want.shape and got.dtype == want.dtype and got.flags.c_contiguous
        assert end.shape == (n_strings,) and y.shape == (kernel.N_STATE,) and peaks.shape == (n_strings,)
        # disjoint views covering each buffer exactly once (past the headers: mass, gravity | n, rows, na)
        for buf, head in ((fb, 2), (ib, 3), (bb, 0)):
            mine = [a for a in (*got_model, *packed, end, y, peaks) if np.shares_memory(a, buf)]
            assert sum(a.size for a in mine) == buf.size - head
            for a in mine:
                a.fill(1)
            assert np.all(buf[head:] == 1)
            buf[head:] = 0


def test_the_packed_call_is_run_segment_to_the_bit():
    for scen in (Scenario(geometry.two_string(30.0, 1.0), 1.0, RigidStrings(0.0), initial_velocity_mps=(0.3, 0.0, 0.0)),
                 Scenario(geometry.four_string(3.0, 2.2, 4.5), 1500.0, ElasticStrings(2e7, 0.05))):
        sim = Simulation(scen, SampledSupport(), IntegratorSettings(stepper='kernel'))
        sim.advance_to(0.01)
        ks = sim._kernel
        assert ks is not None and sim._form is not None
        kind, params = sim._form
        S, law = np.array(sim._strings.packed[0]), sim._strings.packed[1]  # the kernel's S is writable
        active = np.zeros(len(law), dtype=np.int64)
        active[:len(sim._active)] = sim._active
        taut = np.zeros(len(law), dtype=np.int64)
        taut[list(sim._active)] = 1
        args9 = (S, law, scen.mass_kg, scen.gravity_mps2, active, len(sim._active), taut, kind, params)
        y0 = sim._x + sim._v
        for guard_dt in (math.inf, 1e-3):  # no guard interval; one shorter than the steps (its inner points)
            _packed_to_the_bit(sim, scen, params, kind, S, law, taut, args9, y0, guard_dt)


def _packed_to_the_bit(sim, scen, params, kind, S, law, taut, args9, y0, guard_dt):
    """The three calls of the packed segment (dispatch, entry point, run_segment) give the same bits."""
    from multistring_sim.physics import jit, kernel, point_call
    outs = []
    for how in ('dispatch', 'entry', 'segment'):
        y, peaks = np.array(y0), np.full(len(sim._names), -math.inf)
        if how != 'segment':
            fb, ib, bb = point_call.buffers(S, law, scen.mass_kg, scen.gravity_mps2)
            views = point_call.views(fb, ib, bb)
            views[2][:len(sim._active)] = sim._active
            views[3][:] = taut
            ib[2] = len(sim._active)
            fn = point_call.run_packed
            if how == 'entry':
                fn = jit.entry_point(fn, (fb, ib, bb, params, np.zeros(0), kind, *[0.0] * 12, 0, 0, 0.0, 0.0, 0.0,
                                          simmod._NO_ROW, simmod._NO_ROW))
            res = fn(fb, ib, bb, params, np.zeros(0), kind, 0.01, *y0, 0.05, 0.0, 0.05, 1e-13, 1e-13, 10**6, 0,
                     guard_dt, 0.0, 0.0, simmod._NO_ROW, simmod._NO_ROW)
            y[:], peaks[:] = res[9:], views[8]
        else:
            full = kernel.model_args(*args9)
            res = kernel.run_segment(full, 0.01, y, 0.05, 0.0, 0.05, 1e-13, 1e-13, 10**6,
                                     kernel.work_arrays(len(sim._names)), peaks, guard_dt)
        outs.append((res[:7], y.tolist(), peaks.tolist()))
        if how == 'dispatch':
            h_next = res[7]
    assert outs[0] == outs[1] == outs[2]
    assert outs[0][0][1] > 0.01
    # reached t_stop: the controller's proposal after the (truncated) last step, at least that step
    assert outs[0][0][0] == kernel.SEG_END and h_next > 0.0 and outs[0][0][2] > 0.0


def test_the_entry_point_is_the_functions_machine_code_or_the_function():
    from multistring_sim.physics import jit, point_call
    fn = point_call.packed_views
    fb, ib, bb = point_call.buffers(np.zeros((2, forces.N_COLS)), np.zeros(2, dtype=np.int64), 1.0, 9.81)
    ep = jit.entry_point(fn, (fb, ib, bb))
    if jit.ENABLED:
        assert ep is not fn and ep is fn.overloads[fn.signatures[0]].entry_point
    else:
        assert ep is fn
    assert [a.shape for a in ep(fb, ib, bb)[:4]] == [(2, forces.N_COLS), (2,), (2,), (2,)]


def test_a_foreign_motions_state_row_is_taken_only_when_it_is_exact():
    for row, ok in ((np.zeros(12), True), (np.zeros(12, dtype=np.float32), False), (np.zeros((12, 1)), False),
                    (np.zeros(24)[::2], False), ([0.0] * 12, False)):
        assert simmod._exact_row(row) is ok
    ro = np.zeros(12)
    ro.flags.writeable = False
    assert simmod._exact_row(ro) is False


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


def test_quiet_floats_is_errstate_and_restores_the_state_around_it():
    import warnings
    quiet = simmod._QuietFloats()
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        for _ in range(2):  # reusable, unlike np.errstate
            with quiet:
                assert np.geterr() == {**np.geterr(), 'over': 'ignore', 'invalid': 'ignore', 'divide': 'ignore'}
                _ = np.float64(1e308) * 10.0
                _ = np.array([1.0]) / 0.0
        with pytest.raises(RuntimeWarning):
            _ = np.float64(1e308) * 10.0
        with np.errstate(under='raise'):  # the state around it is kept for what it does not set
            with quiet:
                assert np.geterr()['under'] == 'raise' and np.geterr()['over'] == 'ignore'
            assert np.geterr()['over'] == 'warn'


def test_all_finite_is_all_isfinite():
    big = 1.7e308
    for values in ((0.0, 1.0, -2.0), (big, big, big), (-big, -big), (big, math.inf), (math.nan, 1.0),
                   (math.inf, -math.inf), (big, -big, math.nan), ()):
        assert simmod._all_finite(values) == all(map(math.isfinite, values))


def test_a_body_load_is_refused():
    scen = Scenario(geometry.two_string(30.0, 1.0), 1.0, RigidStrings(0.0))
    if not hasattr(scen, 'body'):
        pytest.skip('Scenario.body not there yet')
    with pytest.raises(ConfigError, match='load.body'):
        Simulation(dataclasses.replace(scen, body=object()), SampledSupport())


@pytest.mark.parametrize('strings', [RigidStrings(0.0), ElasticStrings(2e7, 0.05)])
def test_interval_peaks_take_the_snapshots_tensions_only_while_they_hold(strings):
    """take_interval_peaks_n right after a snapshot gives the tensions computed afresh (the kept
    ones only while state, taut set and the support's state object are those they came from)."""
    sims = [Simulation(Scenario(geometry.two_string(30.0, 1.0), 1.0, strings, initial_velocity_mps=(0.3, 0.0, 0.0)),
                       SampledSupport(), IntegratorSettings(stepper='auto')) for _ in range(2)]
    for k in range(60):
        t = 1e-3 * k
        for sim in sims:
            sim.motion.append(t, _sample(t))
        snaps = [sim.advance_to(t) for sim in sims]
        assert snaps[0] == snaps[1]
        sims[1]._now_memo = None  # computed afresh
        assert sims[0].take_interval_peaks_n() == sims[1].take_interval_peaks_n()
        sims[0].motion.append(t + 0.5e-3, _sample(t + 0.5e-3))  # the state at t is the interval's now
        sims[1].motion.append(t + 0.5e-3, _sample(t + 0.5e-3))
        sims[1]._now_memo = None
        assert sims[0]._current_tensions() == sims[1]._current_tensions()
        for sim in sims:
            sim.motion.discard_before(t)
            sim.advance_to(t + 0.5e-3)


def _projection_cases(rng, sim, n):
    """States near the taut strings' spheres (and some on them at rest, and nearly parallel pairs)."""
    for k in range(n):
        x = (np.array(sim._x) + rng.normal(scale=10.0 ** rng.uniform(-16, -3), size=3)).tolist()
        v = [0.0, 0.0, 0.0] if k % 5 == 0 else rng.normal(size=3).tolist()
        if k % 5 == 0 and k % 2 == 0:
            x = list(sim._x)
        yield x, v


def test_the_projection_puts_the_load_on_the_taut_spheres_compiled_and_plain_alike():
    """``point_call.project_taut`` is the projection of both paths (``Simulation._project`` calls it
    for one or two taut strings): the compiled and the plain-Python function give the same floats;
    the load ends on every taut sphere |x - a_i| = L_i and its velocity in their tangent space
    (n_i . v = 0), to the round-off of a Gauss-Newton step that has converged (a few ulps of L, and
    of |v| over the normal equations' 1 - c^2 for a pair); only nearly parallel pairs are refused,
    leaving y untouched (the least-squares path)."""
    from multistring_sim.physics import point_call
    from multistring_sim.physics.jit import plain
    eps = np.finfo(float).eps
    rng = np.random.default_rng(11)
    for geo, active in ((geometry.custom(['s1'], [[0.2, -0.1, 0.3]], [1.3]), (0,)),
                        (geometry.two_string(30.0, 1.0), (0, 1)), (geometry.two_string(0.01, 1.0), (0, 1)),
                        (geometry.four_string(3.0, 2.2, 4.5), (1, 3))):
        sim = Simulation(Scenario(geo, 1.0, RigidStrings(0.0)), SampledSupport())
        S, _ = sim._strings.packed
        act = np.array(active, dtype=np.int64)
        refused = 0
        for x, v in _projection_cases(rng, sim, 300):
            y, y_plain = np.array(x + v), np.array(x + v)
            ok = point_call.project_taut(S, act, len(active), y)
            assert plain(point_call.project_taut)(S, act, len(active), y_plain) == ok
            assert y.tolist() == y_plain.tolist()
            if not ok:  # nearly parallel: the least-squares path, and y is untouched
                assert y.tolist() == x + v and len(active) == 2
                refused += 1
                continue
            assert sim._project(x, v, active) == (y[0:3].tolist(), y[3:6].tolist())
            units = [(y[0:3] - S[i, 0:3]) / float(np.linalg.norm(y[0:3] - S[i, 0:3])) for i in active]
            # the velocity's correction solves the 2 x 2 normal equations: round-off times 1 / (1 - c^2)
            det = 1.0 - float(units[0] @ units[-1]) ** 2 if len(active) == 2 else 1.0
            for i, n in zip(active, units, strict=True):
                assert abs(float(np.linalg.norm(y[0:3] - S[i, 0:3])) - S[i, 3]) <= 8 * eps * S[i, 3]
                assert abs(float(n @ y[3:6])) <= 64 * eps * max(float(np.linalg.norm(v)), 1.0) / det
        assert refused == 0 or geo.preset == 'two_string'


def _row_state(rng):
    row = np.concatenate([rng.normal(size=3), rng.normal(scale=0.1, size=6) * (rng.uniform() < 0.5),
                          [0.0, 0.0, -9.81] + rng.normal(scale=0.1, size=3)])
    return row, SupportState(tuple(row[0:3]), tuple(row[3:6]), tuple(row[6:9]), tuple(row[9:12]))


@pytest.mark.parametrize('plain_python', [False, True])
def test_the_end_tensions_are_the_snapshots_to_the_bit(plain_python):
    """point_call.end_tensions against Simulation._tensions (the snapshot's) at random states:
    elastic four strings, one and two rigid strings (near parallel: refused), three: refused."""
    from multistring_sim.physics import point_call
    from multistring_sim.physics.jit import plain
    from multistring_sim.physics.kinematics import FunctionSupport
    end = plain(point_call.end_tensions) if plain_python else point_call.end_tensions
    rng = np.random.default_rng(3)
    cases = ((geometry.four_string(3.0, 2.2, 4.5), ElasticStrings(2e7, 0.05), [(0, 1, 2, 3), (1, 2), ()]),
             (geometry.custom(['s1'], [[0.2, -0.1, 0.3]], [1.3]), RigidStrings(0.0), [(0,)]),
             (geometry.two_string(30.0, 1.0), RigidStrings(0.0), [(0, 1), (1,)]),
             (geometry.two_string(0.02, 1.0), RigidStrings(0.0), [(0, 1)]),
             (geometry.four_string(3.0, 2.2, 4.5), RigidStrings(0.0), [(0, 1, 2)]))
    taken = refused = 0
    for geo, strings, sets in cases:
        for active in sets:
            row, state = _row_state(rng)
            sim = Simulation(Scenario(geo, 2.5, strings), FunctionSupport(lambda t, s=state: s.linear_accel_mps2,
                                                                          lambda t, s=state: s.angular_velocity_rps,
                                                                          lambda t, s=state: s.angular_accel_rps2,
                                                                          lambda t, s=state: s.gravity_mps2))
            S, law = sim._strings.packed
            model = point_call.views(*point_call.buffers(S, law, 2.5, 9.81))[4]
            out = np.empty(len(law))
            for _ in range(60):
                x = (np.array(geo.rest_point_m) + rng.normal(scale=1e-2, size=3)).tolist()
                v = rng.normal(size=3).tolist()
                sim._active, sim._fixed = active, False
                ok = end(S, law, 2.5, np.array(active, dtype=np.int64), len(active), row, np.array(x + v), model, out)
                if not ok:
                    refused += 1
                    assert len(active) >= 2 and not sim._elastic
                    continue
                taken += 1
                assert out.tolist() == sim._tensions(0.0, x, v)
    assert taken >= 300 and refused >= 60


def test_held_subset_statics_are_the_lcps_answer_after_a_release():
    """The four-string ramp after s3 lets go (g/16 < t < g/8): the load is held by s1, s2, s4 with
    s3 still at full length; the LCP over the four strings at each rest scan is taken from the
    three strings' statics with s3 at zero (``_held_subset_tensions``), equal to the LCP's answer to
    round-off, and the LCP itself wherever it is not clear (the slack events stay the closed forms,
    test_held_statics_give_way_to_the_lcp_near_a_slack_string)."""
    cfg = load_scenario(ROOT / 'config' / 'thesis_four_string_ramp.yaml')
    sim = Simulation(cfg.scenario, cfg.motion, cfg.settings)
    taken = 0
    for k in range(1, 121):
        t = 0.01 * k
        sim.advance_to(t)
        if not (G / 16.0 + 0.01 < t < G / 8.0 - 0.01):
            continue
        assert sim._fixed and sim._active == (0, 1, 3)
        x, v0 = sim._x, [0.0, 0.0, 0.0]
        f = sim.motion.state(t).apparent_accel_mps2(x, v0)
        cand = sim._at_full_length()
        assert cand == [0, 1, 2, 3]
        fast = sim._held_subset_tensions(f, x, cand, 1e-10 * (G + 2 * G + 1.0))
        want = forces.rigid_tensions(sim._strings, f, x, v0, cand, True)
        assert fast is not None and fast[2] == 0.0 and want[2] == pytest.approx(0.0, abs=1e-9)
        for i in (0, 1, 3):
            assert fast[i] == pytest.approx(want[i], rel=1e-12)
        taken += 1
    assert taken >= 50


@pytest.mark.parametrize('strings', ['rigid_v', 'rigid_four', 'elastic_four'])
def test_the_compiled_taut_accel_is_accel_tensions_to_the_bit(strings):
    """``Simulation._accel_tensions`` with the kernel's buffers (``point_call.taut_accel``, the compiled
    ``forces.accel_into``) returns exactly the plain ``forces.accel_tensions``: every taut set of the
    V and of the four-string load (rigid: one or two strings in closed form, a near-parallel pair and
    three or four strings on the plain path; elastic), random states, a rotating support."""
    from multistring_sim.physics.kinematics import FunctionSupport
    rng = np.random.default_rng(11)
    motion = FunctionSupport(lambda t: (0.7 * math.sin(3 * t), -0.4, 0.2 * t), lambda t: (0.0, 0.1 * t, 0.05))
    geo = geometry.two_string(30.0, 1.0) if strings == 'rigid_v' else geometry.four_string(2.0, 2.0, 1.0)
    law = ElasticStrings(2e7, 0.05) if strings == 'elastic_four' else RigidStrings(0.0)
    sim = Simulation(Scenario(geo, 500.0, law), motion)
    assert sim._kernel is None  # (a Python motion: the scipy path; the buffers made as the kernel's first call does)
    sim._make_kernel()
    n = len(geo.strings)
    compiled = 0
    for trial in range(400):
        active = tuple(i for i in range(n) if rng.uniform() < 0.6)
        x = (np.array(sim._x) + rng.normal(scale=1e-3, size=3)).tolist()
        if trial % 50 == 0 and n == 2:  # both strings through nearly the same point: a near-parallel pair
            x = [0.0, 1e-7, -5.0]
        v = rng.normal(size=3).tolist()
        t = float(rng.uniform(0.0, 5.0))
        sim._active = active
        want = forces.accel_tensions(sim._strings, motion.state(t).apparent_accel_mps2(x, v), x, v, active)
        got = sim._accel_tensions(t, x, v)
        assert repr(got) == repr(want), (active, x, v, t)
        compiled += sim._kernel.taut_accel is not None
    assert compiled == (400 if simmod.jit.ENABLED else 0)


def test_the_compiled_tension_lcp_is_rigid_tensions_to_the_bit():
    """``Simulation._small_lcp_compiled`` (``point_call.taut_tension_lcp``: the tension LCP of one or two
    rigid strings in closed form, compiled) equals ``forces.rigid_tensions(..., lcp=True)`` to the bit
    wherever it answers, and declines (None) only where the closed form does (a string at the margin:
    the general method decides): random states of the V and of pairs of the four-string load."""
    from multistring_sim.physics.kinematics import FunctionSupport
    rng = np.random.default_rng(12)
    motion = FunctionSupport(lambda t: (0.7 * math.sin(3 * t), -0.4, 0.2 * t), lambda t: (0.0, 0.1 * t, 0.05))
    answered = declined = 0
    for geo in (geometry.two_string(30.0, 1.0), geometry.four_string(2.0, 2.0, 1.0)):
        sim = Simulation(Scenario(geo, 2.0, RigidStrings(0.0)), motion)
        sim._make_kernel()
        n = len(geo.strings)
        for trial in range(300):
            active = [i for i in range(n) if rng.uniform() < 0.5][:2] or [int(rng.integers(n))]
            x = (np.array(sim._x) + rng.normal(scale=1e-3, size=3)).tolist()
            v = rng.normal(scale=0.3, size=3).tolist()
            f = list(motion.state(float(rng.uniform(0.0, 5.0))).apparent_accel_mps2(x, v))
            if trial % 10 == 0:  # a string's tension at the margin of the closed form's tolerance band
                f = [0.0, 0.0, 0.0]
                v = [0.0, 0.0, 0.0]
            want = forces.rigid_tensions(sim._strings, f, x, v, active, True)
            got = sim._small_lcp_compiled(f, x, v, active)
            if got is None:
                declined += 1
                if simmod.jit.ENABLED:  # (not compiled: never taken)
                    assert simmod.lcp.solve_lcp_small(*_tension_problem(sim, f, x, v, active)) is None
            else:
                answered += 1
                assert repr(got) == repr(want), (active, x, v, f)
    assert answered > 400 if simmod.jit.ENABLED else answered == 0


def _tension_problem(sim, f, x, v, active):
    """The tension LCP (G, q, tol) of ``forces.rigid_tensions`` for the strings ``active``."""
    s = sim._strings
    ns, b = [], []
    for i in active:
        n = [0.0, 0.0, 0.0]
        b.append(s.mass_kg * forces._rigid_b_py(s.rows, i, f, x, v, n))
        ns.append(n)
    tol = 1e-10 * (s.mass_kg * (abs(s.gravity_mps2) + max(abs(c) for c in b) / s.mass_kg + 1.0))
    return [[forces.dot(p, q) for q in ns] for p in ns], [-c for c in b], tol


@pytest.mark.parametrize('restitution', [0.0, 0.6])
def test_the_compiled_impulse_problem_and_crease_part_are_the_plain_ones_to_the_bit(restitution):
    """``Simulation._impulse_compiled`` (``point_call.impulse_lcp``) gives ``impacts.impulse_problem``'s
    (restitution taken, unit vectors, approach speeds, impulses) to the bit wherever its closed form
    answers (None only where the plain closed form declines too), and ``_across_compiled``
    (``point_call.crease_part``) gives ``impacts.across_crease`` to the bit, for random states of the V
    and of pairs of the four-string load, chatter (slow approaches) included."""
    from multistring_sim.physics import impacts
    from multistring_sim.physics.kinematics import FixedSupport
    rng = np.random.default_rng(13)
    answered = crossed = 0
    for geo in (geometry.two_string(30.0, 1.0), geometry.four_string(2.0, 2.0, 1.0)):
        sim = Simulation(Scenario(geo, 2.0, RigidStrings(restitution)), FixedSupport())
        sim._make_kernel()
        n = len(geo.strings)
        for _ in range(300):
            cand = sorted({int(rng.integers(n)) for _ in range(int(rng.integers(1, 3)))})
            sim._x = (np.array(sim._x) + rng.normal(scale=1e-3, size=3)).tolist()
            sim._v = (rng.normal(size=3) * 10.0 ** rng.uniform(-4, 0)).tolist()
            got = sim._impulse_compiled(cand)
            want = impacts.impulse_problem(sim._strings, sim._impact_law, sim._x, sim._v, cand)
            if got is not None:
                answered += 1
                assert repr(got) == repr(want), (cand, sim._x, sim._v)
            elif simmod.jit.ENABLED:
                G = [[forces.dot(a, b) / 2.0 for b in want[1]] for a in want[1]]
                q = [-a - want[0] * max(a, 0.0) for a in want[2]]
                assert simmod.lcp.solve_lcp_small(G, q, 1e-12 * (1.0 + max(abs(a) for a in want[2]))) is None
            if len(cand) == 2:
                across = sim._across_compiled(cand)
                if across is not None:
                    crossed += 1
                    assert repr(across) == repr(impacts.across_crease(sim._strings, sim._x, sim._v, cand))
    assert (answered > 400 and crossed > 100) if simmod.jit.ENABLED else answered == crossed == 0


def test_the_compiled_candidates_are_onto_full_length_and_outward_to_the_bit():
    """``Simulation._candidates`` (``point_call.full_length``: the strings at full length, the load
    projected onto them, the speeds outward along them) gives what ``_onto_full_length`` and
    ``_outward`` give in Python -- the same strings, position and speeds to the bit, the position
    list kept when not projected -- for random states near the spheres of the V and the four-string
    load (one, two and three or four strings at full length: the last in Python)."""
    from multistring_sim.physics.kinematics import FixedSupport
    rng = np.random.default_rng(14)
    compiled = 0
    for geo in (geometry.two_string(30.0, 1.0), geometry.four_string(2.0, 2.0, 1.0)):
        sim = Simulation(Scenario(geo, 2.0, RigidStrings(0.0)), FixedSupport())
        sim._make_kernel()
        rest = list(sim._x)
        for trial in range(300):
            x = (np.array(rest) + rng.normal(size=3) * 10.0 ** rng.uniform(-16, -8)).tolist()
            if trial % 7 == 0:
                x = (np.array(rest) * (1.0 - 1e-7)).tolist()  # inside every sphere: no string at full length
            v = rng.normal(size=3).tolist()
            sim._x, sim._v = x, v
            cand, outward = sim._candidates()
            x_c = sim._x
            sim._x, sim._v = x, v
            cand_p = sim._onto_full_length()
            want = (cand_p, sim._outward(cand_p), sim._x)
            assert repr((cand, outward, x_c)) == repr(want), (x, v)
            assert (x_c is x) == (sim._x is x)
            compiled += sim._kernel.full_length is not None and len(cand) <= 2
    assert compiled > 300 if simmod.jit.ENABLED else compiled == 0
