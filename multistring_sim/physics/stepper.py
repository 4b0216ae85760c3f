"""scipy's compiled DOP853 (``scipy.integrate.ode('dop853')``), reused and leak-free.

scipy's Fortran wrapper keeps one reference to the right-hand side and to the step callback it
is handed on every run and never releases it (scipy 1.11-1.17): a solver built per segment with
bound methods as callbacks stays alive for ever, with its work arrays and everything the
callbacks reach (2,000 input gaps, 2,000 live solvers).  Here the wrapper only ever sees two
module-level trampolines, whose leaked references cost nothing, and they dispatch to the
callbacks of the run in progress (kept per thread).  One :class:`CompiledDop853` per
simulation is reused for every segment.

An exception raised by a callback cannot cross the compiled code (scipy 1.17 goes on
stepping): the trampolines keep the first one, make the run stop (``solout`` returns -1, the
right-hand side returns NaN, on which DOP853 gives up within a few hundred evaluations), and
``run`` raises it afterwards.
"""

from __future__ import annotations

import inspect
import math
import threading
import warnings
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import scipy
from scipy.integrate import ode

#: rhs(t, y) -> dy/dt
Rhs = Callable[[float, np.ndarray], Sequence[float]]
#: solout(t, y) -> 0 to go on, -1 to stop after this step
Solout = Callable[[float, np.ndarray], int]

_current = threading.local()


_NAN6 = [math.nan] * 6


def _rhs_trampoline(t: float, y: np.ndarray) -> Sequence[float]:
    if _current.error is None:
        rhs: Rhs = _current.rhs
        try:
            return rhs(t, y)
        except Exception as exc:  # re-raised by run()
            _current.error = exc
    return _NAN6[:len(y)] if len(y) <= 6 else [math.nan] * len(y)


def _solout_trampoline(t: float, y: np.ndarray) -> int:
    if _current.error is None:
        solout: Solout = _current.solout
        try:
            return solout(t, y)
        except Exception as exc:  # re-raised by run()
            _current.error = exc
    return -1


def _solout_trampoline_f2py(nr: int, xold: float, x: float, y: np.ndarray, nd: int, icomp: Any, con: Any) -> int:
    """:func:`_solout_trampoline` for scipy 1.11-1.16 (Ubuntu 24.04 and ROS 2 Jazzy have 1.11): their f2py
    wrapper calls ``_solout(nr, xold, x, y, nd, icomp, con)`` (and hands a callback as many of those as it
    takes); scipy 1.17 calls ``_solout(x, y)``."""
    return _solout_trampoline(x, y)


def _wrapper_solout(integrator: Any) -> Callable[..., int]:
    """The trampoline for this scipy's wrapper: the one taking the arguments its ``_solout`` takes."""
    params = list(inspect.signature(type(integrator)._solout).parameters)[1:]  # (without self)
    if params[:2] == ['x', 'y'] and len(params) == 2:
        return _solout_trampoline
    if params == ['nr', 'xold', 'x', 'y', 'nd', 'icomp', 'con']:
        return _solout_trampoline_f2py
    raise ImportError(f'scipy {scipy.__version__}: dop853._solout{tuple(params)}, expected (x, y) or '
                      '(nr, xold, x, y, nd, icomp, con)')


class CompiledDop853:
    """One reusable compiled DOP853 run at a time: ``run(...)`` integrates from t0 towards t1."""

    def __init__(self, rtol: float, atol: float) -> None:
        self._ode = ode(_rhs_trampoline).set_integrator('dop853', rtol=rtol, atol=atol, nsteps=2**31 - 1)
        integrator = self._ode._integrator
        # The wrapper is handed ``integrator._solout`` at every reset: make it the trampoline
        # (an instance attribute, so the bound method scipy would create each time is never made).
        integrator._solout = _wrapper_solout(integrator)
        integrator.set_solout(_solout_trampoline)
        self._integrator = integrator

    def run(self, rhs: Rhs, solout: Solout, y0: Sequence[float], t0_s: float, t1_s: float,
            first_step_s: float, max_step_s: float) -> bool:
        """Integrate; ``solout`` sees every accepted step.  Returns whether scipy reported success
        (an interruption by ``solout`` counts as success); raises what a callback raised."""
        integ = self._integrator
        integ.first_step = float(first_step_s)
        integ.max_step = float(max_step_s)
        self._ode.set_initial_value(np.asarray(y0, dtype=float), t0_s)
        _current.rhs, _current.solout, _current.error = rhs, solout, None
        try:
            with warnings.catch_warnings():
                warnings.simplefilter('ignore', UserWarning)  # a failed step: the caller decides
                self._ode.integrate(t1_s)
            error = _current.error
        finally:
            _current.rhs = _current.solout = _current.error = None
        if error is not None:
            raise error
        return bool(self._ode.successful())
