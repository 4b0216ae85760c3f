"""Kinematics of the support frame, as the load's equations of motion need them.

Everything is expressed in the (moving) support frame, SI units:

* ``linear_accel_mps2`` -- kinematic acceleration of the support-frame origin (gravity not
  included), as on ``support/accel``;
* ``angular_velocity_rps`` / ``angular_accel_rps2`` -- of the frame, about its own axes;
* ``gravity_mps2`` -- the gravity vector seen in the frame: ``(0, 0, -g)`` when level, tilted
  by the frame's roll and pitch otherwise.

The specific force an IMU at the origin measures is ``linear_accel - gravity`` (+g up at rest).
In the support frame the load of mass m at ``x`` with velocity ``v`` feels, per unit mass,

    f_app(x, v) = gravity - a0 - dw/dt x x - 2 w x v - w x (w x x)

plus the string forces.  A ``SupportMotion`` gives a ``SupportState`` at any time and says where
(``breakpoints_s``) the motion is not smooth, so the integrator can restart exactly there.

Compiled form (one source).  Every shipped motion also gives, for an interval without a
breakpoint inside, a compiled form ``compiled(t0_s, t1_s) -> (kind, params)``: an integer kind
code ``MOTION_*`` and a float64 parameter array that :func:`support_state` (``@njit``, see
:mod:`.jit`) turns into the 12 numbers ``a0 | w | dw | gravity`` (the fields of
:class:`SupportState`, in that order) at any time of the closed interval -- the piece that holds
on the open interval, continued to its ends.  The motions' Python ``state()`` evaluates through
the same :func:`support_state`, so there is one formula per motion; :func:`apparent_accel` is the
compiled apparent acceleration, the same code as :meth:`SupportState.apparent_accel_mps2`.
:func:`compiled_motion` asks a motion for its compiled form; ``None`` (a
:class:`FunctionSupport`, a user's class without ``compiled``) sends the simulation to its
scipy path.  The parameter arrays a motion returns are shared: callers must not write to them.

Kinds and their parameters:

* :data:`MOTION_LINEAR` -- ``[t_ref, row(12), slope(12)]``: ``row + slope (t - t_ref)`` (a fixed
  support, a constant or ramp acceleration, one interval of a sampled stream);
* :data:`MOTION_SINE` -- ``[A(3), omega(3), phase(3), g]``: ``a_i = A_i sin(omega_i t + phase_i)``,
  level, gravity ``(0, 0, -g)``;
* :data:`MOTION_SIN2` -- ``[t_start, duration, V(3), g]``: ``a = (2 V / duration) sin^2(pi (t -
  t_start) / duration)``, level (the build-up of the sudden stop);
* :data:`MOTION_VESSEL` -- ``[M, r(3), g, max|omega|, omega(M), then per harmonic j: C_j(18),
  S_j(18)]``: the six motions and their first two derivatives ``d_k = sum_j C_kj cos(omega_j t)
  + S_kj sin(omega_j t)`` (k: q, q', q'' of surge, sway, heave, roll, pitch, yaw) driving the
  exact rigid-body kinematics of :mod:`multistring_sim.motion.vessel` at lever arm ``r``.

The harmonics' cosines and sines are the cost of a sea (hundreds per evaluation): they come from
:func:`sincos_scaled`, fdlibm's kernels behind a three-part Cody-Waite reduction, written without
branches so the compiler vectorises it (about 6x faster than a libm call per harmonic; within
2.2e-16 of libm, see tests/test_motion_compiled.py); beyond ``|omega t|`` =
:data:`SINCOS_FAST_LIMIT` libm takes over.
"""

from __future__ import annotations

import bisect
import functools
import math
import operator
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from enum import IntEnum
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from ..errors import ConfigError
from . import jit
from .jit import njit

Vec3 = tuple[float, float, float]
ZERO3: Vec3 = (0.0, 0.0, 0.0)
STANDARD_GRAVITY_MPS2 = 9.81  # the thesis's value; configs may set another

#: Compiled-form kind codes (see the module doc for each one's parameters).
MOTION_LINEAR = 0
MOTION_SINE = 1
MOTION_SIN2 = 2
MOTION_VESSEL = 3
MOTION_KINDS: dict[int, str] = {MOTION_LINEAR: 'linear', MOTION_SINE: 'sine', MOTION_SIN2: 'sin2',
                                MOTION_VESSEL: 'vessel'}
#: Length of the support state vector a0 | w | dw | gravity.
STATE_SIZE = 12
#: Length of a MOTION_LINEAR parameter array.
LINEAR_SIZE = 25
#: Floats before the harmonics in a MOTION_VESSEL parameter array: M, r(3), g, max |omega|.
VESSEL_HEADER = 6
#: Coefficients per harmonic in a MOTION_VESSEL parameter array (18 on the cosine, 18 on the sine).
VESSEL_COEFFS = 36
#: Up to this |omega t| the vessel's harmonics use :func:`sincos_scaled`'s reduction, exact there
#: (n pi/2 in two exact parts for n < 2^19); above it libm's cos and sin.
SINCOS_FAST_LIMIT = 8.0e5
#: Length of :func:`vessel_frame`'s output: state(12) | q q' q''(18) | R rows(9) | w x r(3).
VESSEL_FRAME_SIZE = 42


@dataclass(frozen=True)
class SupportState:
    """The support frame's kinematics at one instant (support frame, SI)."""

    linear_accel_mps2: Vec3 = ZERO3
    angular_velocity_rps: Vec3 = ZERO3
    angular_accel_rps2: Vec3 = ZERO3
    gravity_mps2: Vec3 = (0.0, 0.0, -STANDARD_GRAVITY_MPS2)

    @property
    def specific_force_mps2(self) -> Vec3:
        """What an IMU at the origin reads: ``a0 - gravity`` (+g up when level and at rest)."""
        a, g = self.linear_accel_mps2, self.gravity_mps2
        return (a[0] - g[0], a[1] - g[1], a[2] - g[2])

    @property
    def is_rotating(self) -> bool:
        w, dw = self.angular_velocity_rps, self.angular_accel_rps2
        return bool(w[0] or w[1] or w[2] or dw[0] or dw[1] or dw[2])

    def apparent_accel_mps2(self, x: Sequence[float], v: Sequence[float]) -> Vec3:
        """Per-unit-mass non-string force on a load at ``x`` moving at ``v`` (support frame)."""
        return _apparent_py(self.linear_accel_mps2, self.angular_velocity_rps, self.angular_accel_rps2,
                            self.gravity_mps2, x, v)


# ---------------------------------------------------------------------------------------------
# compiled form: one source for the support state and the apparent acceleration

@njit
def _apparent(a: Any, w: Any, dw: Any, g: Any, x: Any, v: Any) -> tuple[float, float, float]:
    """(fx, fy, fz) = g - a - dw x x - 2 w x v - w x (w x x), each argument a 3-vector.

    Plain Python on tuples for :meth:`SupportState.apparent_accel_mps2` (via :func:`jit.plain`),
    compiled on array views for :func:`apparent_accel`: the same code.  The rotation terms are
    skipped when the frame does not rotate (they are exactly zero then).
    """
    fx = g[0] - a[0]
    fy = g[1] - a[1]
    fz = g[2] - a[2]
    if (w[0] != 0.0 or w[1] != 0.0 or w[2] != 0.0 or dw[0] != 0.0 or dw[1] != 0.0
            or dw[2] != 0.0):
        # w x x, then dw x x, w x v, w x (w x x)
        wx0 = w[1] * x[2] - w[2] * x[1]
        wx1 = w[2] * x[0] - w[0] * x[2]
        wx2 = w[0] * x[1] - w[1] * x[0]
        t10 = dw[1] * x[2] - dw[2] * x[1]
        t11 = dw[2] * x[0] - dw[0] * x[2]
        t12 = dw[0] * x[1] - dw[1] * x[0]
        t20 = w[1] * v[2] - w[2] * v[1]
        t21 = w[2] * v[0] - w[0] * v[2]
        t22 = w[0] * v[1] - w[1] * v[0]
        t30 = w[1] * wx2 - w[2] * wx1
        t31 = w[2] * wx0 - w[0] * wx2
        t32 = w[0] * wx1 - w[1] * wx0
        fx -= t10 + 2.0 * t20 + t30
        fy -= t11 + 2.0 * t21 + t31
        fz -= t12 + 2.0 * t22 + t32
    return fx, fy, fz


_apparent_py = jit.plain(_apparent)


@njit
def apparent_accel(s12: np.ndarray, x: Any, v: Any, out: np.ndarray) -> None:
    """``out[0:3]`` = the apparent acceleration of a load at ``x`` moving at ``v`` in the support
    state ``s12`` (a0 | w | dw | gravity): gravity - a0 - dw x x - 2 w x v - w x (w x x)."""
    f = _apparent(s12[0:3], s12[3:6], s12[6:9], s12[9:12], x, v)
    out[0] = f[0]
    out[1] = f[1]
    out[2] = f[2]


@njit
def _level_rest(out: np.ndarray, g: float) -> None:
    """A level, non-rotating frame under gravity g: out[3:12] = 0 | 0 | (0, 0, -g)."""
    for i in range(3, 11):
        out[i] = 0.0
    out[11] = -g


# fdlibm (Sun Microsystems, freely redistributable): 2/pi, pi/2 in three parts (the first two
# with 33 significant bits, so n * part is exact for n < 2^20), __kernel_sin / __kernel_cos.
_INV_PIO2 = 6.36619772367581382433e-01
_PIO2_1 = 1.57079632673412561417e+00
_PIO2_2 = 6.07710050630396597660e-11
_PIO2_2T = 2.02226624879595063154e-21
_S1 = -1.66666666666666324348e-01
_S2 = 8.33333333332248946124e-03
_S3 = -1.98412698298579493134e-04
_S4 = 2.75573137070700676789e-06
_S5 = -2.50507602534068634195e-08
_S6 = 1.58969099521155010221e-10
_C1 = 4.16666666666666019037e-02
_C2 = -1.38888888888741095749e-03
_C3 = 2.48015872894767294178e-05
_C4 = -2.75573143513906633035e-07
_C5 = 2.08757232129817482790e-09
_C6 = -1.13596475577881948265e-11


@njit
def sincos_scaled(w: np.ndarray, t: float, c: np.ndarray, s: np.ndarray) -> None:
    """c[j] = cos(w[j] t), s[j] = sin(w[j] t) for |w[j] t| <= SINCOS_FAST_LIMIT (absolute error
    within a few 1e-16): x = n pi/2 + r, |r| <= pi/4, fdlibm's polynomials of r, the quadrant
    n mod 4 chosen without branches (so the loop vectorises)."""
    for j in range(w.shape[0]):
        x = w[j] * t
        n = math.floor(x * _INV_PIO2 + 0.5)
        r = ((x - n * _PIO2_1) - n * _PIO2_2) - n * _PIO2_2T
        z = r * r
        sr = r + r * z * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
        cr = 1.0 - 0.5 * z + z * z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
        q = int(n) & 3
        odd = q & 1  # quadrants 1, 3: sin <-> cos
        sin_sign = 1.0 - 2.0 * ((q >> 1) & 1)  # quadrants 2, 3
        cos_sign = 1.0 - 2.0 * (((q + 1) >> 1) & 1)  # quadrants 1, 2
        s[j] = sin_sign * (cr if odd else sr)
        c[j] = cos_sign * (sr if odd else cr)


@njit
def _vessel_dofs(params: np.ndarray, t: float, d: np.ndarray) -> None:
    """d[0:18] = q, q', q'' of surge, sway, heave, roll, pitch, yaw at t (MOTION_VESSEL params)."""
    m = int(params[0])
    w = params[VESSEL_HEADER:VESSEL_HEADER + m]
    c = np.empty(m)
    s = np.empty(m)
    if abs(t) * params[5] <= SINCOS_FAST_LIMIT:
        sincos_scaled(w, t, c, s)
    else:
        for j in range(m):
            c[j] = math.cos(w[j] * t)
            s[j] = math.sin(w[j] * t)
    for k in range(18):
        d[k] = 0.0
    base = VESSEL_HEADER + m
    for j in range(m):
        cj = c[j]
        sj = s[j]
        for k in range(18):
            d[k] += params[base + k] * cj + params[base + 18 + k] * sj
        base += VESSEL_COEFFS


@njit
def _vessel_rigid(params: np.ndarray, d: np.ndarray, out: np.ndarray, frame: bool) -> None:
    """The exact rigid-body kinematics of the support point at lever arm r = params[1:4] under
    gravity g = params[4], from the six motions d (q | q' | q''): out[0:12] the support state;
    when ``frame`` (out a whole frame, VESSEL_FRAME_SIZE) also out[30:39] R's rows (vessel ->
    level axes, R = Rz(psi) Ry(th) Rx(phi)) and out[39:42] w x r."""
    phi = d[3]
    th = d[4]
    psi = d[5]
    dphi = d[9]
    dth = d[10]
    dpsi = d[11]
    ddphi = d[15]
    ddth = d[16]
    ddpsi = d[17]
    sf = math.sin(phi)
    cf = math.cos(phi)
    st = math.sin(th)
    ct = math.cos(th)
    sp = math.sin(psi)
    cp = math.cos(psi)
    r00 = cp * ct
    r01 = cp * st * sf - sp * cf
    r02 = cp * st * cf + sp * sf
    r10 = sp * ct
    r11 = sp * st * sf + cp * cf
    r12 = sp * st * cf - cp * sf
    r20 = -st
    r21 = ct * sf
    r22 = ct * cf
    w0 = dphi - dpsi * st
    w1 = dth * cf + dpsi * ct * sf
    w2 = -dth * sf + dpsi * ct * cf
    dw0 = ddphi - ddpsi * st - dpsi * dth * ct
    dw1 = ddth * cf - dth * dphi * sf + ddpsi * ct * sf - dpsi * dth * st * sf + dpsi * dphi * ct * cf
    dw2 = -ddth * sf - dth * dphi * cf + ddpsi * ct * cf - dpsi * dth * st * cf - dpsi * dphi * ct * sf
    rx = params[1]
    ry = params[2]
    rz = params[3]
    # a = R^T a0 + dw x r + w x (w x r)
    wr0 = w1 * rz - w2 * ry
    wr1 = w2 * rx - w0 * rz
    wr2 = w0 * ry - w1 * rx
    t10 = dw1 * rz - dw2 * ry
    t11 = dw2 * rx - dw0 * rz
    t12 = dw0 * ry - dw1 * rx
    t20 = w1 * wr2 - w2 * wr1
    t21 = w2 * wr0 - w0 * wr2
    t22 = w0 * wr1 - w1 * wr0
    a0x = d[12]
    a0y = d[13]
    a0z = d[14]
    out[0] = r00 * a0x + r10 * a0y + r20 * a0z + t10 + t20
    out[1] = r01 * a0x + r11 * a0y + r21 * a0z + t11 + t21
    out[2] = r02 * a0x + r12 * a0y + r22 * a0z + t12 + t22
    out[3] = w0
    out[4] = w1
    out[5] = w2
    out[6] = dw0
    out[7] = dw1
    out[8] = dw2
    g = params[4]
    out[9] = -g * r20
    out[10] = -g * r21
    out[11] = -g * r22
    if frame:
        out[30] = r00
        out[31] = r01
        out[32] = r02
        out[33] = r10
        out[34] = r11
        out[35] = r12
        out[36] = r20
        out[37] = r21
        out[38] = r22
        out[39] = wr0
        out[40] = wr1
        out[41] = wr2


@njit
def support_state(kind: int, params: np.ndarray, t: float, out: np.ndarray) -> None:
    """``out[0:12]`` = the support state a0 | w | dw | gravity at ``t`` of the compiled form
    (``kind``, ``params``) (see the module doc); an unknown kind writes NaN."""
    if kind == MOTION_LINEAR:
        dt = t - params[0]
        for i in range(12):
            out[i] = params[1 + i] + params[13 + i] * dt
    elif kind == MOTION_SINE:
        for i in range(3):
            out[i] = params[i] * math.sin(params[3 + i] * t + params[6 + i])
        _level_rest(out, params[9])
    elif kind == MOTION_SIN2:
        s = math.sin(math.pi * (t - params[0]) / params[1])
        k = 2.0 * s * s / params[1]
        for i in range(3):
            out[i] = k * params[2 + i]
        _level_rest(out, params[5])
    elif kind == MOTION_VESSEL:
        d = np.empty(18)
        _vessel_dofs(params, t, d)
        _vessel_rigid(params, d, out, False)
    else:
        for i in range(12):
            out[i] = math.nan


@njit
def vessel_frame(params: np.ndarray, t: float, out: np.ndarray) -> None:
    """The whole vessel frame at ``t`` (MOTION_VESSEL params): out (VESSEL_FRAME_SIZE) = support
    state(12) | q q' q''(18) | R rows(9) | w x r(3); ``support_state`` is its first 12."""
    _vessel_dofs(params, t, out[12:30])
    _vessel_rigid(params, out[12:30], out, True)


@njit
def linear_interval(t0: float, t1: float, r0: np.ndarray, r1: np.ndarray, out: np.ndarray) -> None:
    """``out`` (LINEAR_SIZE) = the MOTION_LINEAR parameters of the straight line from the state
    row ``r0`` at ``t0`` to ``r1`` at ``t1`` (t1 > t0): t0 | r0 | (r1 - r0) / (t1 - t0)."""
    inv = 1.0 / (t1 - t0)
    out[0] = t0
    for i in range(STATE_SIZE):
        out[1 + i] = r0[i]
        out[13 + i] = (r1[i] - r0[i]) * inv


def support_state_of(linear_accel_mps2: Vec3, angular_velocity_rps: Vec3, angular_accel_rps2: Vec3,
                     gravity_mps2: Vec3) -> SupportState:
    """``SupportState(a, w, dw, g)`` of four 3-tuples, filled directly (without the frozen
    dataclass's ``__init__``, which sets each field through ``object.__setattr__``): the same
    record, for a caller making one per input sample (the support conditioner)."""
    st: SupportState = _new_object(SupportState)
    fields = st.__dict__
    fields['linear_accel_mps2'] = linear_accel_mps2
    fields['angular_velocity_rps'] = angular_velocity_rps
    fields['angular_accel_rps2'] = angular_accel_rps2
    fields['gravity_mps2'] = gravity_mps2
    return st


def state_from_row(o: Sequence[float]) -> SupportState:
    """The :class:`SupportState` of 12 floats a0 | w | dw | gravity (filled directly, as
    :func:`evaluate_state` does: the same record as the constructor's)."""
    return support_state_of((o[0], o[1], o[2]), (o[3], o[4], o[5]), (o[6], o[7], o[8]), (o[9], o[10], o[11]))


@njit
def _state_parts(kind: int, params: np.ndarray, t: float) -> tuple[Vec3, Vec3, Vec3, Vec3]:
    """:func:`support_state` boxed as four 3-tuples (cheaper from Python than an array)."""
    out = np.empty(STATE_SIZE)
    support_state(kind, params, t, out)
    return (out[0], out[1], out[2]), (out[3], out[4], out[5]), (out[6], out[7], out[8]), (out[9], out[10], out[11])


_new_object = object.__new__


def evaluate_state(kind: int, params: np.ndarray, t_s: float) -> SupportState:
    """:func:`support_state` of a compiled form at ``t_s``, as a :class:`SupportState` (Python floats).

    The motions' ``state()`` (hot on the scipy path): the frozen dataclass is filled directly
    (its ``__init__`` sets each field through ``object.__setattr__``, 0.3 us more per call).
    """
    if jit.ENABLED:
        return support_state_of(*_state_parts(kind, params, float(t_s)))
    out = np.empty(STATE_SIZE)
    support_state(kind, params, float(t_s), out)
    return state_from_row(out.tolist())


def linear_params(row: Sequence[float] | np.ndarray, slope: Sequence[float] | np.ndarray | None = None,
                  t_ref_s: float = 0.0) -> np.ndarray:
    """MOTION_LINEAR parameters: the state ``row + slope (t - t_ref_s)`` (slope zero when omitted)."""
    p = np.zeros(LINEAR_SIZE)
    p[0] = t_ref_s
    p[1:13] = row
    if slope is not None:
        p[13:25] = slope
    return p


def level_row(accel_mps2: Sequence[float], g_mps2: float) -> tuple[float, ...]:
    """The state row of a level, non-rotating frame: a0 | 0 | 0 | (0, 0, -g)."""
    return (float(accel_mps2[0]), float(accel_mps2[1]), float(accel_mps2[2]), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
            0.0, 0.0, -g_mps2)


def interior_time_s(t0_s: float, t1_s: float) -> float:
    """A time strictly inside (t0_s, t1_s) -- the midpoint, or a finite time inside an unbounded
    interval -- to pick the piece of a piecewise motion that holds there; t0_s when there is none
    (an empty interval, or two adjacent floats)."""
    if not t1_s > t0_s:
        return t0_s
    m = 0.5 * t0_s + 0.5 * t1_s
    if t0_s < m < t1_s:
        return m
    if math.isfinite(t0_s) and not math.isfinite(t1_s):
        return t0_s + max(1.0, abs(t0_s))
    if math.isfinite(t1_s) and not math.isfinite(t0_s):
        return t1_s - max(1.0, abs(t1_s))
    return 0.0 if not math.isfinite(m) else t0_s


def _params_size(kind: int, params: np.ndarray) -> int:
    if kind == MOTION_LINEAR:
        return LINEAR_SIZE
    if kind == MOTION_SINE:
        return 10
    if kind == MOTION_SIN2:
        return 6
    m = float(params[0]) if params.size >= VESSEL_HEADER else -1.0
    if not (math.isfinite(m) and m >= 0.0 and m == int(m)):
        return -1
    size = VESSEL_HEADER + (1 + VESSEL_COEFFS) * int(m)
    if params.size != size:
        return -1
    omega = params[VESSEL_HEADER:VESSEL_HEADER + int(m)]
    if omega.size and not float(np.abs(omega).max()) <= params[5]:  # the header's max |omega| bounds them
        return -1
    return size


def compiled_motion(motion: object, t0_s: float, t1_s: float) -> tuple[int, np.ndarray] | None:
    """The compiled form ``(kind, params)`` of ``motion`` valid on [t0_s, t1_s] (the caller
    guarantees no breakpoint inside), or None when the motion has none (no ``compiled`` method,
    or it returned None): the simulation then takes its scipy path.

    Raises ConfigError when a motion's ``compiled`` gives something else than a known kind and a
    C-contiguous 1-D float64 array of that kind's length (compiled code does not check bounds).
    """
    if type(motion) in _OWN_FORMS:  # this module's motions: their forms are valid by construction
        return motion.compiled(t0_s, t1_s)  # type: ignore[attr-defined, no-any-return]
    fn = getattr(motion, 'compiled', None)
    if fn is None:
        return None
    form = fn(t0_s, t1_s)
    if form is None:
        return None
    try:
        kind, params = form
        kind = operator.index(kind)
    except (TypeError, ValueError):
        raise ConfigError(f'{type(motion).__name__}.compiled', form,
                          'None or a pair (kind, params) with an integer kind') from None
    if kind not in MOTION_KINDS or not isinstance(params, np.ndarray) or params.dtype != np.float64 \
            or params.ndim != 1 or not params.flags.c_contiguous or params.size != _params_size(kind, params):
        allowed = ', '.join(f'{k} ({n})' for k, n in MOTION_KINDS.items())
        raise ConfigError(f'{type(motion).__name__}.compiled', form,
                          f'a kind among {allowed} and its parameters as a C-contiguous 1-D float64 array '
                          'of the kind\'s length (physics/kinematics.py module doc)')
    return kind, params


def _warm_up() -> None:
    out = np.empty(VESSEL_FRAME_SIZE)
    x = np.array([0.1, 0.2, -1.0])
    v = np.array([0.3, 0.0, 0.1])
    apparent_accel(out[:STATE_SIZE], x, v, out[12:15])
    linear_interval(0.0, 1.0, out[:STATE_SIZE], out[STATE_SIZE:2 * STATE_SIZE], np.empty(LINEAR_SIZE))
    for kind, params in ((MOTION_LINEAR, linear_params(level_row((0.0, 0.0, 0.0), 9.81))),
                         (MOTION_SINE, np.ones(10)), (MOTION_SIN2, np.ones(6)),
                         (MOTION_VESSEL, np.concatenate(([1.0, 0.0, 0.0, 0.0, 9.81, 1.0],
                                                         np.ones(1 + VESSEL_COEFFS))))):
        support_state(kind, params, 0.5, out)
        _state_parts(kind, params, 0.5)
        if kind == MOTION_VESSEL:
            vessel_frame(params, 0.5, out)
    sampled = SampledSupport()  # the interval between two samples, the state there (_interval_and_end)
    sampled.append(0.0, SupportState())
    sampled.append(0.01, SupportState((0.1, 0.0, 0.0)))
    sampled.compiled(0.0, 0.01)
    sampled.state(0.005)
    sampled.state_row(0.01)


jit.on_warm_up('kinematics', _warm_up)


class Steadiness(IntEnum):
    """How a support motion varies, as far as the core can exploit it (larger = steadier).

    A motion declares it as a class attribute ``steadiness`` (see :class:`SupportMotion`);
    :func:`steadiness_of` reads it, ``VARYING`` when absent.
    """

    #: Anything (the default): the core integrates and scans as needed.
    VARYING = 0
    #: ``state(t)`` is the same at every time between consecutive breakpoints (a constant
    #: acceleration, a constant rotation): a load held still by three taut strings stays held
    #: until the next breakpoint, so the core skips straight to it.
    PIECEWISE_CONSTANT = 1
    #: Never moves and stays level (gravity along -z, no acceleration, no rotation): also the
    #: exact elliptic-function flow of a load on one string applies.
    AT_REST_LEVEL = 2


@runtime_checkable
class SupportMotion(Protocol):
    """A source of support-frame kinematics.

    Required: ``state(t_s)`` and ``breakpoints_s(t0_s, t1_s)``.  Optional capability: a class
    attribute ``steadiness: ClassVar[Steadiness]`` declaring how steady the motion is (it lets
    the core use closed-form flows and skip rest scans; read it with :func:`steadiness_of`).
    A motion that does not declare it is ``Steadiness.VARYING``.
    """

    def state(self, t_s: float) -> SupportState:
        """The support's kinematics at time ``t_s``."""
        ...

    def breakpoints_s(self, t0_s: float, t1_s: float) -> Sequence[float]:
        """Sorted times in the open interval (t0_s, t1_s) where the motion is not smooth."""
        ...


def steadiness_of(motion: object) -> Steadiness:
    """The steadiness ``motion`` declares (:class:`SupportMotion`), ``VARYING`` if none."""
    value = getattr(motion, 'steadiness', Steadiness.VARYING)
    return value if isinstance(value, Steadiness) else Steadiness.VARYING


@dataclass(frozen=True)
class FixedSupport:
    """A support at rest, level, under gravity ``g`` (m/s^2) along -z."""

    gravity_mps2: float = STANDARD_GRAVITY_MPS2
    #: The support never moves and stays level (the core may then use closed-form flows).
    steadiness: ClassVar[Steadiness] = Steadiness.AT_REST_LEVEL

    def state(self, t_s: float) -> SupportState:
        return _fixed_state(self.gravity_mps2)

    def breakpoints_s(self, t0_s: float, t1_s: float) -> Sequence[float]:
        return ()

    def compiled(self, t0_s: float, t1_s: float) -> tuple[int, np.ndarray]:
        return MOTION_LINEAR, _fixed_params(self.gravity_mps2)


@dataclass(frozen=True)
class FunctionSupport:
    """Support kinematics from analytic functions of time.

    ``linear_accel`` (and optionally ``angular_velocity``, ``angular_accel``, ``gravity``) map
    ``t_s`` to a 3-vector in the support frame.  ``breaks_s`` lists the times where any of them
    is not smooth (a sudden stop, the end of a ramp).
    """

    linear_accel: Callable[[float], Sequence[float]]
    angular_velocity: Callable[[float], Sequence[float]] | None = None
    angular_accel: Callable[[float], Sequence[float]] | None = None
    gravity: Callable[[float], Sequence[float]] | None = None
    gravity_mps2: float = STANDARD_GRAVITY_MPS2
    breaks_s: tuple[float, ...] = ()

    def state(self, t_s: float) -> SupportState:
        a = _v3(self.linear_accel(t_s))
        w = _v3(self.angular_velocity(t_s)) if self.angular_velocity else ZERO3
        dw = _v3(self.angular_accel(t_s)) if self.angular_accel else ZERO3
        g = _v3(self.gravity(t_s)) if self.gravity else (0.0, 0.0, -self.gravity_mps2)
        return SupportState(a, w, dw, g)

    def breakpoints_s(self, t0_s: float, t1_s: float) -> Sequence[float]:
        return tuple(b for b in sorted(self.breaks_s) if t0_s < b < t1_s)


def _v3(v: Sequence[float]) -> Vec3:
    return (float(v[0]), float(v[1]), float(v[2]))


@functools.lru_cache(maxsize=64)
def _fixed_params(g_mps2: float) -> np.ndarray:
    return linear_params(level_row(ZERO3, g_mps2))


@functools.lru_cache(maxsize=64)
def _fixed_state(g_mps2: float) -> SupportState:
    return evaluate_state(MOTION_LINEAR, _fixed_params(g_mps2), 0.0)


@dataclass
class SampledSupport:
    """Support kinematics from a stream of stamped samples.

    Interpolation: piecewise linear in time between consecutive samples, for every component
    (acceleration, angular velocity, angular acceleration, gravity direction); before the first
    sample and after the last one the nearest sample is held.  Every sample time is a
    breakpoint (the interpolant's kinks), so the integrator never steps across one.  Samples
    must arrive in strictly increasing time; ``append`` refuses anything else and any non-finite
    value (the caller counts what it drops).  With no sample: at rest, level, under gravity.

    Each interval (and each hold) is one MOTION_LINEAR compiled form, row at its start + slope;
    ``state`` evaluates the same form.
    """

    gravity_mps2: float = STANDARD_GRAVITY_MPS2
    _t: list[float] = field(default_factory=list)
    #: a0 | w | dw | gravity per sample, 12 Python floats (no array per sample: the arrays the compiled
    #: forms take are made from two rows at once, :func:`_interval_and_end`).
    _rows: list[tuple[float, ...]] = field(default_factory=list)
    #: The interpolation interval last used: [t0, t1) (-inf / inf for the holds) and its
    #: MOTION_LINEAR parameters (t0, row at t0, slope per s).
    _segment: tuple[float, float, np.ndarray] | None = None
    #: The state at the last sample's time (the hold's start: the row exactly), made on first use.
    _last_state: SupportState | None = field(default=None, repr=False, compare=False)
    #: That state's row as an array (``state_row``), made on first use (or with the interval ending there).
    _last_row: np.ndarray | None = field(default=None, repr=False, compare=False)

    def append(self, t_s: float, state: SupportState) -> None:
        row = tuple(map(float, (*state.linear_accel_mps2, *state.angular_velocity_rps, *state.angular_accel_rps2,
                                *state.gravity_mps2)))
        if not (math.isfinite(t_s + sum(row)) or (math.isfinite(t_s) and all(map(math.isfinite, row)))):
            # (a finite sum: every component finite; else the components one by one, the sum may overflow)
            raise ConfigError('support sample', (t_s, row), 'finite time and components')
        ts = self._t
        if ts and t_s <= ts[-1]:
            raise ConfigError('support sample t_s', t_s, f'a time after the last sample {ts[-1]}')
        ts.append(float(t_s))
        self._rows.append(row)
        self._last_state = self._last_row = None
        seg = self._segment
        if seg is not None and seg[1] == math.inf:  # the hold after the last sample ends here now
            self._segment = None

    def __len__(self) -> int:
        return len(self._t)

    @property
    def last_t_s(self) -> float | None:
        return self._t[-1] if self._t else None

    def discard_before(self, t_s: float) -> None:
        """Forget samples no longer needed for times >= t_s (keeps one at or before t_s)."""
        k = bisect.bisect_right(self._t, t_s) - 1
        if k > 0:
            del self._t[:k]
            del self._rows[:k]
            self._segment = None

    def _params_at(self, t_s: float) -> np.ndarray:
        """The MOTION_LINEAR parameters of the interval holding ``t_s`` ([t_k, t_k+1))."""
        seg = self._segment
        if seg is not None and seg[0] <= t_s < seg[1]:
            return seg[2]
        ts = self._t
        k = bisect.bisect_right(ts, t_s)
        n = len(ts)
        if n == 0:
            lo, hi, p = -math.inf, math.inf, _fixed_params(self.gravity_mps2)
        elif k == 0:
            lo, hi, p = -math.inf, ts[0], linear_params(self._rows[0], None, ts[0])
        elif k == n:
            lo, hi, p = ts[-1], math.inf, linear_params(self._rows[-1], None, ts[-1])
        else:
            lo, hi = ts[k - 1], ts[k]
            p, end = interval_arrays()
            _interval_entry()(lo, hi, self._rows[k - 1], self._rows[k], p, end)
            if k == n - 1 and self._last_row is None:  # the interval to the last sample (a node's every tick):
                self._last_row = end  # its row there, kept (one made already stays: the same object)
        self._segment = (lo, hi, p)
        return p

    def state(self, t_s: float) -> SupportState:
        ts = self._t
        if ts and t_s == ts[-1]:
            # At the last sample (where a node advances to): the hold's MOTION_LINEAR form there is
            # row + 0 * 0, i.e. row + 0.0 to the bit; kept until the next sample, and the interval
            # cached for the compiled form stays.
            st = self._last_state
            if st is None:
                r = self._rows[-1]
                st = support_state_of((r[0] + 0.0, r[1] + 0.0, r[2] + 0.0), (r[3] + 0.0, r[4] + 0.0, r[5] + 0.0),
                                      (r[6] + 0.0, r[7] + 0.0, r[8] + 0.0), (r[9] + 0.0, r[10] + 0.0, r[11] + 0.0))
                self._last_state = st
            return st
        return evaluate_state(MOTION_LINEAR, self._params_at(t_s), t_s)

    def state_row(self, t_s: float) -> np.ndarray | None:
        """``state(t_s)`` as the 12 floats a0 | w | dw | gravity of an array (do not modify it) at
        the last sample's time -- the same object until the next sample -- else None."""
        ts = self._t
        if ts and t_s == ts[-1]:
            return self.last_sample_row()
        return None

    def last_sample_row(self) -> np.ndarray:
        """The hold's MOTION_LINEAR state at the last sample (row + 0 * 0: row + 0.0), kept: ``state_row``
        at the last sample's time (do not modify it); one sample at least."""
        row = self._last_row
        if row is None:
            row = np.array(self._rows[-1], dtype=np.float64) + 0.0
            self._last_row = row
        return row

    def holds_last_interval(self, t0_s: float, t1_s: float) -> bool:
        """Whether [t0_s, t1_s] is within the interval to the last sample and ends there: two samples
        at least, t1_s the last one's time, the one before it at or before t0_s < t1_s (a node's tick)."""
        ts = self._t
        return len(ts) >= 2 and ts[-1] == t1_s and ts[-2] <= t0_s < t1_s

    def last_interval(self) -> tuple[float, float, tuple[float, ...], tuple[float, ...], np.ndarray,
                                     np.ndarray | None]:
        """The interval to the last sample (two samples at least): its times, its two rows (12 floats each),
        its MOTION_LINEAR parameters and, where it was not kept, a fresh array for the row at the last
        sample; else None there.  Not kept, the two arrays are made (:func:`interval_arrays`, uninitialised),
        kept as ``_params_at`` and ``state_row`` keep theirs, for the caller's compiled call to fill
        (``_interval_and_end``'s, ``point_call.run_packed``'s INTERVAL flag) before any other use."""
        ts = self._t
        lo, hi = ts[-2], ts[-1]
        seg = self._segment
        if seg is not None and seg[1] == hi:
            return lo, hi, self._rows[-2], self._rows[-1], seg[2], None
        params, end_row = interval_arrays()
        self._segment = (lo, hi, params)
        if self._last_row is None:
            self._last_row = end_row
        return lo, hi, self._rows[-2], self._rows[-1], params, end_row

    def kept_interval(self) -> tuple[float, float, np.ndarray] | None:
        """The interpolation interval last used, [t0, t1) (-inf / inf for the holds), with its
        MOTION_LINEAR parameters (t0, row at t0, slope per s); None when none is kept."""
        return self._segment

    def forget_interval(self) -> None:
        """Drop the kept interval and the last sample's row (a compiled call that was to fill
        :meth:`last_interval`'s arrays failed): both made again when asked for."""
        self._segment = self._last_row = None

    def compiled(self, t0_s: float, t1_s: float) -> tuple[int, np.ndarray]:
        """The interval (or hold) holding (t0_s, t1_s): row + slope (no sample time inside)."""
        return MOTION_LINEAR, self._params_at(interior_time_s(t0_s, t1_s))

    def breakpoints_s(self, t0_s: float, t1_s: float) -> Sequence[float]:
        lo = bisect.bisect_right(self._t, t0_s)
        hi = bisect.bisect_left(self._t, t1_s)
        return self._t[lo:hi]


@njit
def _interval_and_end(t0: float, t1: float, r0: Any, r1: Any, p: np.ndarray, end: np.ndarray) -> None:
    """Into ``p`` (LINEAR_SIZE) the MOTION_LINEAR parameters of the interval [t0, t1] between the state rows
    ``r0`` and ``r1`` (:func:`linear_interval`) and into ``end`` (STATE_SIZE) the row at ``t1`` as the hold
    there evaluates it (``r1 + 0.0``), from two tuples of 12 floats in one call (a sampled support's every
    sample).  The caller makes the two arrays (:func:`interval_arrays`): a compiled function returning arrays
    boxes each on the way back, a Python-level unpickle of its type every call (1.1 -> 0.6 us a call, warm).
    ``point_call.run_packed`` calls it too (its INTERVAL flag: a node's tick makes the interval in its kernel
    call)."""
    linear_interval(t0, t1, r0, r1, p)
    for i in range(STATE_SIZE):
        end[i] = r1[i] + 0.0


_ZERO_ROW = (0.0,) * STATE_SIZE
_entry: list[Any] = []
#: Unused pairs of (parameters, end row) arrays for intervals (:func:`interval_arrays`).
_interval_pool: list[tuple[np.ndarray, np.ndarray]] = []
_POOL_BLOCK = 64


def interval_arrays() -> tuple[np.ndarray, np.ndarray]:
    """Two fresh float64 arrays (LINEAR_SIZE, STATE_SIZE), uninitialised, for an interval's MOTION_LINEAR
    parameters and its end row (:func:`_interval_and_end` fills them): rows of two blocks made 64 at a time
    (C-contiguous, writable, aligned, each handed out once), as ``np.empty`` makes them but without two
    numpy calls per interval -- a node makes one every tick, and after its idle each numpy call it makes
    costs microseconds."""
    pool = _interval_pool
    if not pool:
        pool.extend(zip(np.empty((_POOL_BLOCK, LINEAR_SIZE)), np.empty((_POOL_BLOCK, STATE_SIZE)), strict=True))
    return pool.pop()


def _interval_entry() -> Any:
    """:func:`_interval_and_end` without numba's type dispatch (``jit.entry_point``: its arguments are
    always two floats, two tuples of 12 floats, as ``SampledSupport.append`` makes the rows, and two fresh
    float64 arrays of ``np.empty``), made once."""
    if not _entry:
        _entry.append(jit.entry_point(_interval_and_end, (0.0, 1.0, _ZERO_ROW, _ZERO_ROW, np.empty(LINEAR_SIZE),
                                                          np.empty(STATE_SIZE))))
    return _entry[0]


#: The motions whose ``compiled`` forms :func:`compiled_motion` takes unchecked (exactly these
#: classes, not subclasses): a known kind and a fresh C-contiguous float64 array of its length.
OWN_FORMS: frozenset[type] = frozenset({FixedSupport, SampledSupport})
_OWN_FORMS = OWN_FORMS


def gravity_in_frame(roll_rad: float, pitch_rad: float, g_mps2: float = STANDARD_GRAVITY_MPS2) -> Vec3:
    """Gravity expressed in a frame rolled then pitched (ZYX Euler, yaw irrelevant): R^T (0,0,-g)."""
    sr, cr = math.sin(roll_rad), math.cos(roll_rad)
    sp, cp = math.sin(pitch_rad), math.cos(pitch_rad)
    return (g_mps2 * sp, -g_mps2 * sr * cp, -g_mps2 * cr * cp)


def as_array(v: Sequence[float]) -> np.ndarray:
    return np.asarray(v, dtype=float).reshape(3)
