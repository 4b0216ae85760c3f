"""scipy's compiled DOP853 behind physics/stepper.py, on the scipy installed: the step callback sees each
accepted step's (t, y) -- scipy >= 1.17 calls the wrapper's ``_solout(x, y)``, scipy 1.11-1.16 (1.11: ROS 2
Jazzy's, Ubuntu 24.04's) ``_solout(nr, xold, x, y, nd, icomp, con)``; the trampoline taken must match, or
every integrated segment fails (it did on scipy 1.11: ``'float' object has no attribute 'tolist'``)."""

from __future__ import annotations

import math

import pytest
import scipy

from multistring_sim.physics import stepper


def _decay(t, y):
    return [-y[0], -2.0 * y[1]]


def test_each_accepted_step_is_seen_with_its_time_and_state_and_the_run_ends_at_t1():
    seen: list[tuple[float, float, float]] = []

    def solout(t, y):
        seen.append((t, float(y[0]), float(y[1])))
        return 0

    dop = stepper.CompiledDop853(rtol=1e-12, atol=1e-14)
    assert dop.run(_decay, solout, [1.0, 1.0], 0.0, 2.0, 1e-3, 0.5)
    ts = [t for t, _, _ in seen]
    assert ts[0] == 0.0 and ts[-1] == 2.0 and all(b > a for a, b in zip(ts, ts[1:], strict=False))
    assert len(seen) > 5
    for t, y0, y1 in seen:  # the exact solution, to the tolerance's scale (a few steps' errors)
        assert y0 == pytest.approx(math.exp(-t), rel=1e-10, abs=1e-14)
        assert y1 == pytest.approx(math.exp(-2.0 * t), rel=1e-10, abs=1e-14)
    # reused: a second run from another state sees only its own steps
    seen.clear()
    assert dop.run(_decay, solout, [2.0, 0.5], 1.0, 1.5, 1e-3, 0.5)
    assert seen[0][0] == 1.0 and seen[-1][0] == 1.5
    assert seen[-1][1] == pytest.approx(2.0 * math.exp(-0.5), rel=1e-10)


def test_a_step_callback_asking_to_stop_ends_the_run_there_and_an_error_is_raised_after_it():
    seen: list[float] = []

    def stop_after_three(t, y):
        seen.append(t)
        return -1 if len(seen) == 3 else 0

    dop = stepper.CompiledDop853(rtol=1e-10, atol=1e-12)
    assert dop.run(_decay, stop_after_three, [1.0, 1.0], 0.0, 10.0, 1e-3, 0.01)
    assert len(seen) == 3

    def fails(t, y):
        raise ValueError(f'callback at t = {t}')

    with pytest.raises(ValueError, match='callback at t = 0.0'):
        dop.run(_decay, fails, [1.0, 1.0], 0.0, 1.0, 1e-3, 0.1)


def test_the_trampoline_matches_the_wrapper_of_either_scipy_and_an_unknown_one_is_refused():
    class New:
        def _solout(self, x, y):
            return 0

    class Old:
        def _solout(self, nr, xold, x, y, nd, icomp, con):
            return 0

    class Other:
        def _solout(self, x, y, extra):
            return 0

    assert stepper._wrapper_solout(New()) is stepper._solout_trampoline
    assert stepper._wrapper_solout(Old()) is stepper._solout_trampoline_f2py
    with pytest.raises(ImportError, match=rf"scipy {scipy.__version__}: dop853._solout\('x', 'y', 'extra'\)"):
        stepper._wrapper_solout(Other())
