"""DOP853 in compiled form: scipy's ``scipy.integrate.DOP853``, step for step.

A port of scipy's DOP853 (``scipy/integrate/_ivp/rk.py``: ``RungeKutta._step_impl``,
``DOP853._estimate_error_norm``, ``DOP853._dense_output_impl``, ``Dop853DenseOutput``, and
``common.select_initial_step``) to the subset of Python numba compiles, so a whole smooth
segment can be stepped without returning to Python.  The tableau is scipy's own
(``scipy.integrate._ivp.dop853_coefficients``, module-level arrays numba takes as constants), as
are the step-size controller's constants (``SAFETY``, ``MIN_FACTOR``, ``MAX_FACTOR``); the
error exponent is scipy's ``-1 / (error_estimator_order + 1)`` = -1/8.  A step of a given size,
its state and its dense output equal scipy's to round-off; the sums are taken in a fixed order
(scipy's go through BLAS, whose order and fused multiply-adds depend on the machine), so the
error estimate -- 13 stages with weights adding up to zero, cancelling down to ~rtol of its
terms -- differs from scipy's in its rounding, at eps x (sum of |terms|) / |sum|, and the next
step size by an eighth of that: where the estimate is nearly all rounding (a very small first
step) the two take different steps, at the integrator's tolerance (``tests/test_dop853.py``).
Compiled and plain Python take the very same steps (no fast-math: no reordering, no FMA).

The right-hand side is a compiled function ``rhs(t, y, args, out) -> None`` that writes dy/dt
into ``out`` (``args`` a tuple of the model's arrays and numbers); with numba disabled the same
functions run as plain Python with a plain ``rhs``.  Scalar tolerances only; the caller
validates them as scipy does (``rtol >= 100 * eps``, ``atol >= 0``, ``max_step > 0``).  Arrays:

* ``K``: float64[N_STAGES + 1, n] (at least), the stages of the last step attempt: row 0 is
  f(t, y), row ``N_STAGES`` f(t_new, y_new); kept for the dense output;
* ``Kx``: float64[N_EXTRA, n], the three extra stages of the dense output;
* ``Q``: float64[INTERPOLATOR_POWER, n], the interpolant's coefficients (scipy's ``F``).

The functions that take the rhs are inlined into their compiled caller (:func:`jit.njit_inline`):
call them from a compiled function (the kernel's segment loop) that names its rhs as a global,
and that caller caches on disk; whoever owns the caller warms it up (``jit.on_warm_up``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy.integrate._ivp import dop853_coefficients as _coef
from scipy.integrate._ivp import rk as _rk

from .jit import njit, njit_inline

Vec = npt.NDArray[np.float64]
Mat = npt.NDArray[np.float64]
#: rhs(t, y, args, out): dy/dt at (t, y) written into out.
Rhs = Callable[[float, Vec, tuple[Any, ...], Vec], None]

N_STAGES = int(_coef.N_STAGES)                              # 12
N_EXTRA = int(_coef.N_STAGES_EXTENDED) - N_STAGES - 1       # 3 extra stages for the dense output
INTERPOLATOR_POWER = int(_coef.INTERPOLATOR_POWER)          # 7
_A = np.array(_coef.A, dtype=np.float64)        # (16, 16)
_B = np.array(_coef.B, dtype=np.float64)        # (12,)
_C = np.array(_coef.C, dtype=np.float64)        # (16,)
_E3 = np.array(_coef.E3, dtype=np.float64)      # (13,)
_E5 = np.array(_coef.E5, dtype=np.float64)      # (13,)
_D = np.array(_coef.D, dtype=np.float64)        # (4, 16)
# (own copies: numba embeds a global array as a constant, and a cached function only when the
# array owns its data -- scipy's B is a view of A)

SAFETY = float(_rk.SAFETY)            # 0.9
MIN_FACTOR = float(_rk.MIN_FACTOR)    # 0.2
MAX_FACTOR = float(_rk.MAX_FACTOR)    # 10
ERROR_EXPONENT = -1.0 / (7 + 1)       # scipy: -1 / (error_estimator_order + 1)
#: Right-hand-side evaluations of one step attempt (stages 1..11 and f at the new point).
STEP_NFEV = N_STAGES

#: dop853_step status: the step was accepted.
STEP_ACCEPTED = 0
#: dop853_step status: the step size fell below 10 ulps of t (scipy's 'Required step size is
#: less than spacing between numbers.'); nothing was written to the state.
STEP_TOO_SMALL = 1
#: dop853_step status: t is t_bound already (scipy's solver is 'finished' there and takes no
#: step); y_new, f_new are y, f.
STEP_AT_BOUND = 2
#: A bound on the step attempts of one call (every rejection shrinks the step by 0.9 at least, so
#: 'too small' comes first: from 1e308 to 1e-323 takes under 14,000 rejections).
MAX_ATTEMPTS = 16384


@njit
def _py_min(a: float, b: float) -> float:
    """Python's min(a, b): a unless b < a (NaN handled as scipy's Python code does)."""
    return b if b < a else a


@njit
def _py_max(a: float, b: float) -> float:
    """Python's max(a, b): a unless b > a."""
    return b if b > a else a


@njit
def _direction(t: float, t_bound: float) -> float:
    """scipy's integration direction: sign(t_bound - t), +1 when they are equal."""
    return -1.0 if t_bound < t else 1.0


@njit
def _rms(x_sq_sum: float, n: int) -> float:
    """scipy's ``common.norm``: np.linalg.norm(x) / x.size ** 0.5, from sum(x * x)."""
    return math.sqrt(x_sq_sum) / math.pow(n, 0.5)


@njit_inline
def dop853_initial_step(rhs: Rhs, args: tuple[Any, ...], t0: float, y0: Vec, f0: Vec, t_bound: float,
                        max_step: float, rtol: float, atol: float) -> float:
    """scipy's ``select_initial_step`` for DOP853 (error order 7; Hairer, Norsett, Wanner,
    Sec. II.4), as scipy 1.17 has it: the absolute first step, at most |t_bound - t0| and
    max_step (scipy 1.11 leaves those clips to the step).  One rhs call."""
    n = y0.size
    if n == 0:
        return math.inf
    interval_length = abs(t_bound - t0)
    if interval_length == 0.0:
        return 0.0
    direction = _direction(t0, t_bound)
    s0 = 0.0
    s1 = 0.0
    for i in range(n):
        scale = atol + abs(y0[i]) * rtol
        a = y0[i] / scale
        b = f0[i] / scale
        s0 += a * a
        s1 += b * b
    d0 = _rms(s0, n)
    d1 = _rms(s1, n)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = _py_min(h0, interval_length)
    y1 = np.empty(n)
    f1 = np.empty(n)
    hd = h0 * direction
    for i in range(n):
        y1[i] = y0[i] + hd * f0[i]
    rhs(t0 + hd, y1, args, f1)
    s2 = 0.0
    for i in range(n):
        c = (f1[i] - f0[i]) / (atol + abs(y0[i]) * rtol)
        s2 += c * c
    d2 = _rms(s2, n) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = _py_max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / _py_max(d1, d2)) ** (1.0 / (7 + 1))
    return _py_min(_py_min(_py_min(100 * h0, h1), interval_length), max_step)


@njit_inline
def _rk_stages(rhs: Rhs, args: tuple[Any, ...], t: float, y: Vec, f: Vec, h: float,
               K: Mat, y_new: Vec, f_new: Vec) -> None:
    """scipy's ``rk_step`` with DOP853's tableau: the stages into K, y_new, f_new = f(t + h, y_new).
    y_new holds each stage's state on the way (the rhs must not keep it)."""
    n = y.size
    for i in range(n):
        K[0, i] = f[i]
    for s in range(1, N_STAGES):
        for i in range(n):
            acc = 0.0
            for j in range(s):
                acc += K[j, i] * _A[s, j]
            y_new[i] = y[i] + acc * h
        rhs(t + _C[s] * h, y_new, args, K[s])
    for i in range(n):
        acc = 0.0
        for j in range(N_STAGES):
            acc += K[j, i] * _B[j]
        y_new[i] = y[i] + h * acc
    rhs(t + h, y_new, args, f_new)
    for i in range(n):
        K[N_STAGES, i] = f_new[i]


@njit
def _nan_max(a: float, b: float) -> float:
    """np.maximum(a, b): NaN if either is."""
    if a != a:
        return a
    return a if a >= b else b


@njit
def _error_norm(K: Mat, h: float, y: Vec, y_new: Vec, rtol: float, atol: float) -> float:
    """``DOP853._estimate_error_norm``: the 5th- and 3rd-order estimates combined (Hairer's
    DOP853), scaled by atol + max(|y|, |y_new|) rtol."""
    n = y.size
    s5 = 0.0
    s3 = 0.0
    for i in range(n):
        scale = atol + _nan_max(abs(y[i]), abs(y_new[i])) * rtol
        e5 = 0.0
        e3 = 0.0
        for j in range(N_STAGES + 1):
            e5 += K[j, i] * _E5[j]
            e3 += K[j, i] * _E3[j]
        e5 /= scale
        e3 /= scale
        s5 += e5 * e5
        s3 += e3 * e3
    r5 = math.sqrt(s5)      # scipy: np.linalg.norm(err5) ** 2
    r3 = math.sqrt(s3)
    err5_norm_2 = r5 * r5
    err3_norm_2 = r3 * r3
    if err5_norm_2 == 0.0 and err3_norm_2 == 0.0:
        return 0.0
    denom = err5_norm_2 + 0.01 * err3_norm_2
    return abs(h) * err5_norm_2 / math.sqrt(denom * n)


@njit
def _accepted_factor(error_norm: float, rejected: bool) -> float:
    """The growth of the step after an accepted one (error_norm < 1)."""
    if error_norm == 0.0:
        factor = MAX_FACTOR
    else:
        factor = _py_min(MAX_FACTOR, SAFETY * error_norm ** ERROR_EXPONENT)
    if rejected:
        factor = _py_min(1.0, factor)
    return factor


@njit
def dop853_proposed_step(K: Mat, h: float, y_new: Vec, rtol: float, atol: float) -> float:
    """The controller's next step after an accepted, unrejected step of size h whose stages are K and
    end state y_new: h times the growth :func:`dop853_step` returns (the error norm scaled by
    atol + |y_new| rtol alone; the step's start is not kept).  For a caller that starts a new
    segment where the last one was cut short by its end (a short call): its truncated length is
    no measure of the step the error allows."""
    return abs(h) * _accepted_factor(_error_norm(K, h, y_new, y_new, rtol, atol), False)


@njit_inline
def dop853_step(rhs: Rhs, args: tuple[Any, ...], t: float, y: Vec, f: Vec, h_abs: float, t_bound: float,
                max_step: float, rtol: float, atol: float, K: Mat, y_new: Vec, f_new: Vec,
                ) -> tuple[int, float, float, int]:
    """One accepted step from t towards t_bound: scipy's ``RungeKutta._step_impl``.

    h_abs is the step to try (clipped to [10 ulps of t, max_step]); rejected attempts shrink it
    by max(MIN_FACTOR, SAFETY err^-1/8) until the error norm is below 1.  Returns (status, t_new,
    h_abs for the next step, rhs evaluations); y_new = y(t_new), f_new = f(t_new, y_new) and K
    the accepted stages.  t_new == t_bound exactly when the step reaches it; the step taken is
    t_new - t.  status: STEP_ACCEPTED, STEP_TOO_SMALL (t_new = t), STEP_AT_BOUND.
    """
    if t == t_bound:
        y_new[:] = y
        f_new[:] = f
        return STEP_AT_BOUND, t, h_abs, 0
    direction = _direction(t, t_bound)
    min_step = 10.0 * abs(np.nextafter(t, direction * np.inf) - t)
    if h_abs > max_step:
        h_abs = max_step
    elif h_abs < min_step:
        h_abs = min_step
    rejected = False
    nfev = 0
    for _ in range(MAX_ATTEMPTS):
        if h_abs < min_step:
            return STEP_TOO_SMALL, t, h_abs, nfev
        t_new = t + h_abs * direction
        if direction * (t_new - t_bound) > 0:
            t_new = t_bound
        h = t_new - t
        h_abs = abs(h)
        _rk_stages(rhs, args, t, y, f, h, K, y_new, f_new)
        nfev += STEP_NFEV
        error_norm = _error_norm(K, h, y, y_new, rtol, atol)
        if error_norm < 1.0:
            return STEP_ACCEPTED, t_new, h_abs * _accepted_factor(error_norm, rejected), nfev
        h_abs *= _py_max(MIN_FACTOR, SAFETY * error_norm ** ERROR_EXPONENT)
        rejected = True
    return STEP_TOO_SMALL, t, h_abs, nfev


@njit_inline
def dop853_dense_prepare(rhs: Rhs, args: tuple[Any, ...], t_old: float, h: float, y_old: Vec, y_new: Vec,
                         K: Mat, Kx: Mat, Q: Mat) -> int:
    """``DOP853._dense_output_impl`` of the step just accepted (t_old -> t_old + h, h = t_new -
    t_old, K its stages): the three extra stages into Kx and the 7th-order interpolant's
    coefficients into Q.  Returns the rhs evaluations (3).  Q's last row is scratch on the way."""
    n = y_old.size
    ytmp = Q[INTERPOLATOR_POWER - 1]
    for s in range(N_STAGES + 1, N_STAGES + 1 + N_EXTRA):
        for i in range(n):
            acc = 0.0
            for j in range(N_STAGES + 1):  # K_extended's rows j < s: the step's stages, then the extra ones
                acc += K[j, i] * _A[s, j]
            for j in range(N_STAGES + 1, s):
                acc += Kx[j - N_STAGES - 1, i] * _A[s, j]
            ytmp[i] = y_old[i] + acc * h
        rhs(t_old + _C[s] * h, ytmp, args, Kx[s - N_STAGES - 1])
    n_rows = N_STAGES + 1 + N_EXTRA
    for i in range(n):
        dy = y_new[i] - y_old[i]
        f_old = K[0, i]
        Q[0, i] = dy
        Q[1, i] = h * f_old - dy
        Q[2, i] = 2 * dy - h * (K[N_STAGES, i] + f_old)
        for r in range(INTERPOLATOR_POWER - 3):
            acc = 0.0
            for j in range(N_STAGES + 1):
                acc += _D[r, j] * K[j, i]
            for j in range(N_STAGES + 1, n_rows):
                acc += _D[r, j] * Kx[j - N_STAGES - 1, i]
            Q[3 + r, i] = h * acc
    return N_EXTRA


@njit
def dop853_dense_eval(Q: Mat, y_old: Vec, t_old: float, h: float, t: float, out: Vec) -> None:
    """``Dop853DenseOutput._call_impl`` at one t: y(t) on the step t_old -> t_old + h into out."""
    x = (t - t_old) / h
    n = y_old.size
    for i in range(n):
        acc = 0.0
        for r in range(INTERPOLATOR_POWER):
            acc += Q[INTERPOLATOR_POWER - 1 - r, i]
            if r % 2 == 0:
                acc *= x
            else:
                acc *= 1 - x
        out[i] = acc + y_old[i]
