"""The event instant's compiled short cuts give the Python path's floats to the bit.

* ``point_call.event_tensions`` (``run_packed``'s EVENT_TENSIONS: the tensions ``Simulation._record_peaks``
  notes at an event, taken in the kernel call that located it) equals ``_accel_tensions``' m tm under the
  motion's state there (``SampledSupport.state``: ``evaluate_state`` of the interval's form), and declines
  exactly where the Python solve is a minimum-norm one or the support state is not finite;
* ``Simulation._impulse_taken`` (``point_call.impulse_taken``: the impulse problem, v+ and the speeds in one
  call) equals ``impacts.impulse``'s Impulse (v+, hit, speeds), the lossless switch and chatter included,
  and declines only where the closed form of the impulse problem does.

The tick path's events against the general path's (where neither shortcut of the first is taken, the second
never takes EVENT_TENSIONS) are ``tests/test_physics_tick_path.py``'s.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from multistring_sim.physics import geometry, impacts, jit, kinematics, point_call
from multistring_sim.physics.kinematics import FixedSupport, SampledSupport, SupportState
from multistring_sim.physics.model import RigidStrings, Scenario
from multistring_sim.physics.simulation import Simulation

G = 9.81


def _sampled(rng: np.random.Generator, n: int) -> SampledSupport:
    """A support sampled every 10 ms: translating, and (every other sample set) rotating."""
    motion = SampledSupport()
    for k in range(n):
        motion.append(0.01 * k, SupportState(
            tuple(rng.normal(scale=2.0, size=3).tolist()), tuple(rng.normal(scale=0.2, size=3).tolist()),
            tuple(rng.normal(scale=0.5, size=3).tolist()), (0.0, 0.0, -G)))
    return motion


@pytest.mark.parametrize('geo', ['v', 'four'])
def test_the_event_tensions_are_record_peaks_to_the_bit(geo):
    rng = np.random.default_rng(21)
    g = geometry.two_string(30.0, 1.0) if geo == 'v' else geometry.four_string(2.0, 2.0, 1.0)
    motion = _sampled(rng, 40)
    sim = Simulation(Scenario(g, 3.0, RigidStrings(0.0)), motion)
    ks = sim._kernel if sim._kernel is not None else sim._make_kernel()
    S, law, active, _, model, _, end_T, y, _ = point_call.views(*ks.buffers)
    n = len(g.strings)
    taken = declined = 0
    for trial in range(400):
        act = tuple(i for i in range(n) if rng.uniform() < 0.6) or (int(rng.integers(n)),)
        x = (np.array(sim._x) + rng.normal(scale=1e-3, size=3)).tolist()
        if trial % 40 == 0 and n == 2:  # both strings through nearly the same point: a near-parallel pair
            x = [0.0, 1e-7, -5.0]
        v = rng.normal(size=3).tolist()
        k = int(rng.integers(1, 39))
        t = float(0.01 * k + rng.uniform(0.0, 0.01))
        if not 0.01 * k <= t < 0.01 * (k + 1):
            continue
        params = motion._params_at(t)
        sim._active = act
        ks.set_taut(act)
        sim._state_memo = None
        want = [float(tm * sim._m) for tm in sim._accel_tensions(t, x, v)[1]]  # (numba off: np.float64's)
        y[:] = [*x, *v]
        end_T[:] = -7.0
        ok = point_call.event_tensions(S, law, ks.buffers[0][0], active, len(act), kinematics.MOTION_LINEAR,
                                       params, t, y, model, end_T)
        if ok:
            taken += 1
            got = end_T.tolist()
            assert repr([got[i] for i in act]) == repr(want), (act, x, v, t)
            assert all(got[i] == -7.0 for i in range(n) if i not in act)  # the others untouched
        else:
            declined += 1
            assert len(act) >= 3 or n == 2 and trial % 40 == 0, (act, x)
            assert end_T.tolist() == [-7.0] * n
    assert taken > 200
    assert declined > 0 if geo == 'four' else True
    bad = np.array(motion._params_at(0.015))
    bad[1] = math.inf  # a non-finite support state: declined (the simulation's own check raises)
    ks.set_taut((0,))
    assert not point_call.event_tensions(S, law, ks.buffers[0][0], active, 1, kinematics.MOTION_LINEAR, bad,
                                         0.015, y, model, end_T)


@pytest.mark.parametrize('restitution, lossless', [(0.0, False), (0.0, True), (0.6, False), (0.6, True)])
def test_the_compiled_impulse_is_impacts_impulse_to_the_bit(restitution, lossless):
    rng = np.random.default_rng(22)
    answered = rescaled = 0
    for geo in (geometry.two_string(30.0, 1.0), geometry.four_string(2.0, 2.0, 1.0)):
        sim = Simulation(Scenario(geo, 2.0, RigidStrings(restitution, lossless_switch=lossless)), FixedSupport())
        sim._make_kernel()
        n = len(geo.strings)
        for trial in range(300):
            cand = sorted({int(rng.integers(n)) for _ in range(int(rng.integers(1, 3)))})
            sim._x = (np.array(sim._x) + rng.normal(scale=1e-3, size=3)).tolist()
            sim._v = (rng.normal(size=3) * 10.0 ** rng.uniform(-4, 0)).tolist()
            sim._active = () if trial % 3 == 0 else (cand[0],)
            new_string = cand[-1] if trial % 4 == 0 else None
            if trial % 17 == 0:
                sim._v = [0.0, -0.0, 0.0]  # (signed zeros through the sum)
            got = sim._impulse_taken(cand, new_string)
            want = impacts.impulse(sim._strings, sim._impact_law, sim._x, sim._v, cand, new_string,
                                   bool(sim._active))
            if got is not None:
                answered += 1
                assert repr(got[:4]) == repr((want.hit, want.before_mps, want.after_mps, want.v_plus)), (cand, sim._v)
                # rescaled: the switch without loss took v+ to the speed before (plastic, onto taut strings)
                r = impacts.impulse_problem(sim._strings, sim._impact_law, sim._x, sim._v, cand)[0]
                assert got[4] == (r == 0.0 and lossless and bool(sim._active) and want.after_mps > 0.0)
                rescaled += got[4]
            elif jit.ENABLED:
                assert sim._impulse_compiled(cand) is None  # declined where the closed form is
    assert answered > 400 if jit.ENABLED else answered == 0
    if jit.ENABLED and lossless and restitution == 0.0:
        assert rescaled > 50  # (the switch's v+ was among those compared)


def _resolved(sim: Simulation) -> str:
    return repr((sim._t, sim._x, sim._v, sim._active, sim._fixed, sim._at_rest, sim._peak, sim._report_peak,
                 sim._snap_peak, [repr(e) for e in sim._pending], sim._events_total, sim._last_impact,
                 sim._last_impact_string, sim._pending_rest))


def _resolve_each(sims: list[Simulation], t: float, **kw: Any) -> list[str]:
    """``_resolve(t, **kw)`` of each simulation (in a call): what it left, or the error it raised."""
    outcome = []
    for sim in sims:
        try:
            sim._resolve(t, **kw)
            outcome.append(_resolved(sim))
        except Exception as exc:  # (either way: both alike)
            outcome.append(f'{type(exc).__name__}: {exc}')
        sim._in_call = False
    return outcome


@pytest.mark.parametrize('geo', ['v', 'four'])
def test_the_compiled_settling_pass_resolves_as_the_python_passes(geo):
    """``Simulation._resolve`` with ``_settle_pass`` (``point_call.settle_pass``: the candidates, the kept
    strings' tension LCP under the sampled support's form and the settling projection in one call) leaves
    exactly the state, taut set, peaks and events the Python passes leave (``_settle_pass`` off): random
    states about the strings' full lengths inside the support's kept interval, strings released or
    catching (impacts: the pass hands its candidates on), restitution 0 and 0.5; and it settles often."""
    from multistring_sim.physics.simulation import IntegratorSettings
    rng = np.random.default_rng(23)
    g = geometry.two_string(30.0, 1.0) if geo == 'v' else geometry.four_string(2.0, 2.0, 1.0)
    n = len(g.strings)
    settled = 0
    for restitution in (0.0, 0.5):
        sims = []
        for _ in range(2):
            motion = _sampled(np.random.default_rng(5), 30)
            sim = Simulation(Scenario(g, 2.0, RigidStrings(restitution)), motion,
                             IntegratorSettings(stepper='kernel', guard_interval_s=1e-3))
            sim.advance_to(0.2)
            sims.append(sim)
        fast, plain = sims
        plain._settle_pass = lambda released: None  # type: ignore[method-assign]
        rest = list(fast._x)
        seg = fast.motion.kept_interval()
        assert seg is not None
        if fast._kernel is None:
            fast._make_kernel()
            plain._make_kernel()
        for trial in range(300):
            x = (np.array(rest) + rng.normal(size=3) * 10.0 ** rng.uniform(-13, -8)).tolist()
            v = (rng.normal(size=3) * 10.0 ** rng.uniform(-3, 0)).tolist()
            if trial % 11 == 0:
                v = [0.0, 0.0, 0.0]
            t = float(rng.uniform(seg[0], seg[1]))
            if trial % 13 == 0:
                t = float(seg[1])  # (the last sample's time: the hold's row, the pass declines)
            active = tuple(i for i in range(n) if rng.uniform() < 0.5)
            released = (int(rng.integers(n)),) if trial % 3 == 0 else ()
            new_string = int(rng.integers(n)) if trial % 5 == 0 else None
            for sim in sims:
                sim._t, sim._x, sim._v, sim._active = t, list(x), list(v), active
                sim._fixed = sim._at_rest = False
                sim._pending, sim._last_impact, sim._last_impact_string, sim._pending_rest = [], None, None, None
                sim._horizon = t + 0.01
                sim._in_call = True
                sim._state_memo = None
            passed = fast._settle_pass(released)
            settled += passed is not None and passed[0] == point_call.SETTLED
            outcome = _resolve_each(sims, t, new_string=new_string, released=released)
            assert outcome[0] == outcome[1], (trial, x, v, t, active, released, new_string)
    if jit.ENABLED:
        assert settled > 100
    else:
        assert settled == 0


@pytest.mark.parametrize('geo', ['v', 'four'])
@pytest.mark.parametrize('restitution, lossless', [(0.0, False), (0.0, True), (0.5, False)])
def test_the_compiled_pass_takes_the_chain_test_as_the_python_passes(geo, restitution, lossless):
    """``point_call.settle_pass``'s chain test after its IMPULSE (the previous string's gap and the crease
    part of v+, for ``Simulation._impact``'s Zeno chain along a crease) leaves exactly the state, taut set,
    peaks and events the Python passes leave (``_settle_pass`` off): an impact chain going on (the string
    hit before, at random), velocities along the crease of a pair of strings with a small part across it
    (the chain's limit taken, or not), restitution 0 (with and without the lossless switch) and 0.5."""
    from multistring_sim.physics.simulation import IntegratorSettings
    rng = np.random.default_rng(24)
    g = geometry.two_string(30.0, 1.0) if geo == 'v' else geometry.four_string(2.0, 2.0, 1.0)
    n = len(g.strings)
    sims = []
    for _ in range(2):
        motion = _sampled(np.random.default_rng(5), 30)
        sim = Simulation(Scenario(g, 2.0, RigidStrings(restitution, lossless_switch=lossless)), motion,
                         IntegratorSettings(stepper='kernel', guard_interval_s=1e-3))
        sim.advance_to(0.2)
        sims.append(sim)
    fast, plain = sims
    plain._settle_pass = lambda released: None  # type: ignore[method-assign]
    if fast._kernel is None:
        fast._make_kernel()
        plain._make_kernel()
    limits: list[bool] = []
    crease_limit = fast._crease_limit

    def noted(cand, prev, across=None):  # type: ignore[no-untyped-def]
        limits.append(crease_limit(cand, prev, across))
        return limits[-1]

    fast._crease_limit = noted  # type: ignore[method-assign]
    rest = list(fast._x)
    seg = fast.motion.kept_interval()
    assert seg is not None
    chained = 0
    for trial in range(400):
        x = (np.array(rest) + rng.normal(size=3) * 10.0 ** rng.uniform(-13, -8)).tolist()
        a, b = sorted(int(c) for c in rng.choice(n, size=2, replace=False))
        na, _ = fast._unit(a, x)
        nb, _ = fast._unit(b, x)
        along = np.cross(na, nb)
        v = (along / np.linalg.norm(along) * 10.0 ** rng.uniform(-3, 0)
             + rng.normal(size=3) * 10.0 ** rng.uniform(-7, -2)).tolist()
        t = float(rng.uniform(seg[0], seg[1]))
        active = tuple(i for i in range(n) if rng.uniform() < 0.5)
        prev = a if trial % 2 else int(rng.integers(n))
        new_string = b if trial % 5 == 0 else None
        chain = None if trial % 7 == 0 else (t - 1e-3, float(10.0 ** rng.uniform(-4, 0)))
        for sim in sims:
            sim._t, sim._x, sim._v, sim._active = t, list(x), list(v), active
            sim._fixed = sim._at_rest = False
            sim._pending, sim._pending_rest = [], None
            sim._last_impact = chain
            sim._last_impact_string = prev
            sim._horizon = t + 0.01
            sim._in_call = True
            sim._state_memo = None
        passed = fast._settle_pass(())
        chained += passed is not None and passed[0] == point_call.IMPULSE and passed[15]
        outcome = _resolve_each(sims, t, new_string=new_string)
        assert outcome[0] == outcome[1], (trial, x, v, t, active, prev, new_string)
    if jit.ENABLED:
        assert chained > 50
        assert sum(limits) > 10 and len(limits) - sum(limits) > 10  # the limit taken, and not
