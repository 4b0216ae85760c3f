"""The point load's kernel call, its model and scratch in three buffers (issue 11 item 7: a short call's set-up).

``kernel.run_segment(args, t0, y, t_stop, h0, max_step, rtol, atol, evals_left, work, peaks)`` takes
the model tuple of ``kernel.model_args`` (fifteen items, ten of them arrays) and the eighteen
scratch arrays of ``kernel.work_arrays``: numba unboxes each array at every call, about 0.15 us
apiece, 4-6 us of a 1 ms advance whose integration costs 7-9 us.  :func:`run_packed` takes ONE
float64, ONE int64 and ONE bool buffer (:func:`buffers`: the strings' rows, law codes, mass,
gravity, the taut set, all the scratch, the state, the end's tensions and the peaks; the caller
writes the taut set into them when it changes) and the motion's parameters and support row, makes
the same arrays as views of the buffers inside compiled code (:func:`packed_views`: the same
shapes, dtypes and C layout, so ``run_segment`` runs its one compiled specialisation) and calls it:
five arrays cross the boundary instead of thirty-three, the state in and out as floats.  The
steps, events and states are ``run_segment``'s to the bit (the same function on the same values).
``tests/test_physics_setup_paths.py`` checks the views against ``model_args`` and ``work_arrays``
(a layout change there fails it) and both calls' results.  The simulation calls its machine code
directly (``jit.entry_point``: no type dispatch; the buffers are its own, the parameters and rows
float64 arrays it checked).  With numba disabled the same code runs as plain Python.

Two more things of a short call are done in the same compiled call, on the same floats as the
Python they replace (``tests/test_physics_setup_paths.py`` checks both to the bit):

* ``PROJECT``: before the segment, the state is put on one or two taut rigid strings exactly
  (:func:`project_taut`: ``Simulation._project``'s radial projection and two-sphere Gauss-Newton);
  when two strings are too near parallel for its closed form the call returns ``UNPROJECTED``
  at once (nothing done) and the simulation projects in Python;
* ``END_TENSIONS``: where the segment reaches ``t_stop`` (the end of an ``advance_to``), the
  string tensions the snapshot reports there (:func:`end_tensions`: ``Simulation._tensions`` for
  the elastic laws, and for one or two taut rigid strings -- far from parallel -- under the
  support state ``end_row`` the simulation's motion has at t_stop), into the buffer's last
  ``n`` floats (``end_view``); the call's last result says whether they were taken;
* ``INTERVAL``: first of all, a ``SampledSupport``'s interval between two samples, the
  MOTION_LINEAR parameters into ``params`` and the row at its end into ``end_row``
  (``kinematics._interval_and_end`` on the same floats: the rows ``r0`` at ``lo`` and ``r1`` at
  ``hi``), so that a node's every tick makes the interval of its new sample and runs the segment
  in one compiled call (a call less: on this machine the cost of a tick after the node's idle is
  set by how much distinct code it runs).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .dop853 import INTERPOLATOR_POWER, N_EXTRA, N_STAGES, dop853_proposed_step
from .forces import COL_RATE, LAW_RIGID, N_COLS, _rigid_b, accel_into, law_tension, string_gap, string_unit
from .impacts import CREASE_DET_RTOL
from .jit import njit, plain
from .kernel import N_STATE, SEG_END, SEG_EVENT, run_segment
from .kinematics import STATE_SIZE, _interval_and_end, apparent_accel, support_state
from .lcp import small_lcp

_N_COLS = N_COLS

#: ``run_packed``'s flags: project onto the taut rigid strings first; take the end's tensions; make the
#: motion's parameters (and the support row at the end) from two sample rows first.
PROJECT = 1
END_TENSIONS = 2
INTERVAL = 4
#: ``run_packed``'s flag: at an event (``SEG_EVENT``, before the segment's end), the taut rigid strings'
#: tensions there into the end's tensions (:func:`event_tensions`); the result's ``ended`` says they were.
EVENT_TENSIONS = 8
#: ``run_packed``'s status when PROJECT could not be done in closed form (nothing was run).
UNPROJECTED = -1

#: float64 buffer: mass, gravity | model (support state, apparent acceleration, acceleration) | work's
#: three stage tables and five state vectors | the state y (6); per string: model (tm, rtm), work's
#: ten vectors, the end's tensions (``end_view``) and the segment's peaks; last the strings' rows S
#: (``forces.N_COLS`` floats per string, then one row per string wound on a winch).
_F_HEAD = 2
_F_FIXED = _F_HEAD + STATE_SIZE + 3 + 3 + (N_STAGES + 1 + N_EXTRA + INTERPOLATOR_POWER + 5) * N_STATE + N_STATE
_F_PER_STRING = 2 + 10 + 1 + 1
#: int64 buffer: n strings, rows of S, taut count na | per string: model (ridx), work's two vectors,
#: the law codes, the taut set active[:na] and its flags taut[i].
_I_HEAD = 3
_I_PER_STRING = 1 + 2 + 3


def buffers(S: np.ndarray, law: np.ndarray, mass_kg: float, gravity_mps2: float,
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The three buffers of :func:`run_packed` for the strings ``S`` (float64[rows, N_COLS]: the
    strings' rows, then the wound strings' rows) with law codes ``law`` (int64[n]), the mass and
    gravity: made once, reused (no string taut: na = 0); :func:`packed_views` gives their parts."""
    n = int(law.shape[0])
    nn = max(n, 1)
    rows, cols = S.shape
    fb = np.zeros(_F_FIXED + _F_PER_STRING * nn + rows * cols)
    ib = np.zeros(_I_HEAD + _I_PER_STRING * nn, dtype=np.int64)
    fb[0], fb[1] = mass_kg, gravity_mps2
    fb[fb.size - rows * cols:] = S.ravel()
    ib[0], ib[1] = n, rows
    o = _I_HEAD + 3 * nn
    ib[o:o + n] = law
    return fb, ib, np.zeros(nn, dtype=np.bool_)


def views(fb: np.ndarray, ib: np.ndarray, bb: np.ndarray) -> tuple[Any, ...]:
    """:func:`packed_views` from Python (its plain function: the same slices, numpy views)."""
    return plain(packed_views)(fb, ib, bb)  # type: ignore[no-any-return]


@njit
def packed_views(fb: Any, ib: Any, bb: Any) -> tuple[Any, Any, Any, Any, Any, Any, Any, Any, Any]:
    """(S, law, active, taut, model scratch, work, end tensions, y, peaks) as views of the buffers
    of :func:`buffers`: the strings' rows, law codes, taut set and flags of ``kernel.model_args``,
    its last six items (support state, f, acc, tm, ridx, rtm), the twenty-one arrays of
    ``kernel.work_arrays(n)``, the end's tensions (n), the state (6) and the peaks (one per string)."""
    n = ib[0]
    rows = ib[1]
    nn = max(n, 1)
    o = _F_HEAD
    s12 = fb[o:o + STATE_SIZE]
    o += STATE_SIZE
    f3 = fb[o:o + 3]
    o += 3
    acc = fb[o:o + 3]
    o += 3
    tm = fb[o:o + nn]
    o += nn
    rtm = fb[o:o + nn]
    o += nn
    K = fb[o:o + (N_STAGES + 1) * N_STATE].reshape((N_STAGES + 1, N_STATE))
    o += (N_STAGES + 1) * N_STATE
    Kx = fb[o:o + N_EXTRA * N_STATE].reshape((N_EXTRA, N_STATE))
    o += N_EXTRA * N_STATE
    Q = fb[o:o + INTERPOLATOR_POWER * N_STATE].reshape((INTERPOLATOR_POWER, N_STATE))
    o += INTERPOLATOR_POWER * N_STATE
    s = N_STATE
    v0, v1, v2, v3, v4 = fb[o:o + s], fb[o + s:o + 2 * s], fb[o + 2 * s:o + 3 * s], fb[o + 3 * s:o + 4 * s], \
        fb[o + 4 * s:o + 5 * s]
    o += 5 * s
    w0, w1, w2, w3 = fb[o:o + nn], fb[o + nn:o + 2 * nn], fb[o + 2 * nn:o + 3 * nn], fb[o + 3 * nn:o + 4 * nn]
    w4, w5, w6 = fb[o + 4 * nn:o + 5 * nn], fb[o + 5 * nn:o + 6 * nn], fb[o + 6 * nn:o + 7 * nn]
    e0, e1, e2 = fb[o + 7 * nn:o + 8 * nn], fb[o + 8 * nn:o + 9 * nn], fb[o + 9 * nn:o + 10 * nn]
    o += 10 * nn
    end = fb[o:o + n]
    o += nn
    y = fb[o:o + N_STATE]
    o += N_STATE
    peaks = fb[o:o + nn]
    o += nn
    S = fb[o:o + rows * _N_COLS].reshape((rows, _N_COLS))
    i = _I_HEAD
    ridx = ib[i:i + nn]
    w7, w8 = ib[i + nn:i + 2 * nn], ib[i + 2 * nn:i + 3 * nn]
    i += 3 * nn
    law = ib[i:i + n]
    active = ib[i + nn:i + 2 * nn]
    taut = ib[i + 2 * nn:i + 3 * nn]
    model = (s12, f3, acc, tm, ridx, rtm)
    work = (K, Kx, Q, v0, v1, v2, v3, v4, w0, w1, w2, w3, w4, w5, w6, bb[0:nn], w7, w8, e0, e1, e2)
    return S, law, active, taut, model, work, end, y, peaks


@njit
def _unit_of(S: Any, i: int, x0: float, x1: float, x2: float) -> tuple[float, float, float, float]:
    """(n_x, n_y, n_z, r) of string i at (x0, x1, x2): ``forces.string_unit``'s arithmetic."""
    dx, dy, dz = x0 - S[i, 0], x1 - S[i, 1], x2 - S[i, 2]
    r = math.sqrt(dx * dx + dy * dy + dz * dz)
    return dx / r, dy / r, dz / r, r


@njit
def _project_two(S: Any, i: int, j: int, y: Any) -> bool:
    """``Simulation._project_two`` on y (written only when it succeeds): three Gauss-Newton steps
    onto both spheres with the 2 x 2 normal equations in closed form, then the velocity's
    minimum-norm correction; False (y untouched) when the strings are nearly parallel."""
    Li, Lj = S[i, 3], S[j, 3]
    x0, x1, x2 = y[0], y[1], y[2]
    for _ in range(3):
        n1x, n1y, n1z, r1 = _unit_of(S, i, x0, x1, x2)
        n2x, n2y, n2z, r2 = _unit_of(S, j, x0, x1, x2)
        e1, e2 = r1 - Li, r2 - Lj
        a1, a2 = abs(e1), abs(e2)
        if (a2 if a2 > a1 else a1) < 1e-15:  # Python's max(|e1|, |e2|), nan included
            break
        c = n1x * n2x + n1y * n2y + n1z * n2z
        det = 1.0 - c * c
        if det < 1e-12:
            return False
        a1, a2 = (e1 - c * e2) / det, (e2 - c * e1) / det
        x0, x1, x2 = x0 - a1 * n1x - a2 * n2x, x1 - a1 * n1y - a2 * n2y, x2 - a1 * n1z - a2 * n2z
    n1x, n1y, n1z, _ = _unit_of(S, i, x0, x1, x2)
    n2x, n2y, n2z, _ = _unit_of(S, j, x0, x1, x2)
    c = n1x * n2x + n1y * n2y + n1z * n2z
    det = 1.0 - c * c
    if det < 1e-12:
        return False
    v0, v1, v2 = y[3], y[4], y[5]
    w1 = n1x * v0 + n1y * v1 + n1z * v2
    w2 = n2x * v0 + n2y * v1 + n2z * v2
    b1, b2 = (w1 - c * w2) / det, (w2 - c * w1) / det
    y[0], y[1], y[2] = x0, x1, x2
    y[3], y[4], y[5] = v0 - b1 * n1x - b2 * n2x, v1 - b1 * n1y - b2 * n2y, v2 - b1 * n1z - b2 * n2z
    return True


@njit
def project_taut(S: Any, active: Any, na: int, y: Any) -> bool:
    """``Simulation._project`` of y onto the na (1 or 2) taut rigid strings of constant length
    active[:na], on the same floats: one string radially (x = a + L n, v less its n component);
    two by :func:`_project_two`, except a load on both spheres to 1e-15 already and not moving
    (taken as it is).  False (y untouched) where the closed form refuses (the caller projects)."""
    if na == 1:
        i = active[0]
        n0, n1, n2, _ = _unit_of(S, i, y[0], y[1], y[2])
        L = S[i, 3]
        nv = n0 * y[3] + n1 * y[4] + n2 * y[5]
        y[0], y[1], y[2] = S[i, 0] + L * n0, S[i, 1] + L * n1, S[i, 2] + L * n2
        y[3], y[4], y[5] = y[3] - nv * n0, y[4] - nv * n1, y[5] - nv * n2
        return True
    i, j = active[0], active[1]
    if y[3] == 0.0 and y[4] == 0.0 and y[5] == 0.0:
        on = True
        for p in (i, j):
            dx, dy, dz = y[0] - S[p, 0], y[1] - S[p, 1], y[2] - S[p, 2]
            if not abs(math.sqrt(dx * dx + dy * dy + dz * dz) - S[p, 3]) < 1e-15:
                on = False
        if on:
            return True
    return _project_two(S, i, j, y)


@njit
def end_tensions(S: Any, law: Any, mass_kg: float, active: Any, na: int, end_row: Any, y: Any, model: Any,
                 out: Any) -> bool:
    """The tensions (N, per string, 0 when slack) ``Simulation._tensions`` reports at the state y
    into out: max(0, T) of each taut string with a force law; for one taut rigid string, or two
    far from parallel (1 - (n1 . n2)^2 >= 1e-6, ``Simulation._pair_tensions``' condition), m tm
    of ``forces.accel_into`` under the apparent acceleration of the support state ``end_row``.
    False where the simulation's own solve is needed (more rigid strings, a parallel pair)."""
    s12, f3, acc, tm, ridx, rtm = model
    for i in range(out.size):
        out[i] = 0.0
    if na == 0:
        return True
    x = y[0:3]
    v = y[3:6]
    if law[active[0]] != LAW_RIGID:
        for k in range(na):
            i = active[k]
            T = law_tension(law, S, i, x, v)
            out[i] = T if T > 0.0 else 0.0
        return True
    if na > 2 or end_row.size < STATE_SIZE:
        return False
    if na == 2:
        n1x, n1y, n1z, _ = _unit_of(S, active[0], y[0], y[1], y[2])
        n2x, n2y, n2z, _ = _unit_of(S, active[1], y[0], y[1], y[2])
        c = n1x * n2x + n1y * n2y + n1z * n2z
        if not 1.0 - c * c >= 1e-6:
            return False
    apparent_accel(end_row, x, v, f3)
    accel_into(S, law, mass_kg, active, na, f3, x, v, acc, tm, ridx, rtm)
    for k in range(na):
        T = tm[k] * mass_kg
        out[active[k]] = T if T > 0.0 else 0.0
    return True


@njit
def event_tensions(S: Any, law: Any, mass_kg: float, active: Any, na: int, kind: int, params: Any, t: float, y: Any,
                   model: Any, out: Any) -> bool:
    """What ``Simulation._record_peaks`` notes at an event instant t of a segment on rigid strings, on the
    same floats: the support state of the form (kind, params) at t (``kinematics.support_state``, as
    ``evaluate_state`` gives it the simulation), the apparent acceleration at the state y
    (``apparent_accel``), ``forces.accel_into`` of the taut strings active[:na] and m tm of each into
    out[active[k]] (unclamped: the peaks take them as they are; the other entries untouched).  False
    (nothing written) where the support state is not finite (the simulation's own check raises) or
    accel_into took the minimum-norm solve (three or more strings, a parallel pair: solved in Python)."""
    s12, f3, acc, tm, ridx, rtm = model
    support_state(kind, params, t, s12)
    total = 0.0
    for c in range(STATE_SIZE):
        total += s12[c] * 0.0
    if total != 0.0:  # (a nan or an infinity: x * 0.0 is nan there)
        return False
    x = y[0:3]
    v = y[3:6]
    apparent_accel(s12, x, v, f3)
    if accel_into(S, law, mass_kg, active, na, f3, x, v, acc, tm, ridx, rtm):
        return False
    for k in range(na):
        out[active[k]] = tm[k] * mass_kg
    return True


@njit
def taut_accel(fb: Any, ib: Any, bb: Any, idx: Any, na: int, f0: float, f1: float, f2: float, x0: float, x1: float,
               x2: float, v0: float, v1: float, v2: float) -> bool:
    """``forces.accel_into`` of the strings idx[:na] at the state (x, v) under the apparent
    acceleration f, on the buffers' strings as they are (no winch rows written), into the model's
    scratch acc and tm (``_KernelState.acc``, ``.tm``): the same function on the same floats as
    ``forces.accel_tensions``' plain Python.  False when it took the minimum-norm solve (three or
    more rigid strings, a parallel pair: numba's lstsq is not numpy's to the bit; the caller then
    solves in Python)."""
    S, law, _, _, model, _, _, _, _ = packed_views(fb, ib, bb)
    _, _, acc, tm, ridx, rtm = model
    return not accel_into(S, law, fb[0], idx, na, (f0, f1, f2), (x0, x1, x2), (v0, v1, v2), acc, tm, ridx, rtm)


@njit
def taut_tension_lcp(fb: Any, ib: Any, bb: Any, idx: Any, na: int, f0: float, f1: float, f2: float, x0: float,
                     x1: float, x2: float, v0: float, v1: float, v2: float) -> tuple[bool, float, float]:
    """``forces.rigid_tensions(..., lcp=True)`` of one or two rigid strings idx[:na] (not wound) on the
    buffers' strings: b_i = m (n_i . f + (|v|^2 - (n_i . v)^2) / r_i), G_ij = n_i . n_j, its tolerance
    and the closed form ``lcp.small_lcp`` on those floats, as the plain Python takes them.  Returns
    (answered, T1, T2) (N); not answered where the closed form declines or a check fails (the
    caller then solves in Python, the general method or the check's error)."""
    S, _, _, _, model, _, _, _, _ = packed_views(fb, ib, bb)
    acc = model[2]  # scratch for each unit vector
    m = fb[0]
    f = (f0, f1, f2)
    x = (x0, x1, x2)
    v = (v0, v1, v2)
    b1 = m * _rigid_b(S, idx[0], f, x, v, acc)
    n1x, n1y, n1z = acc[0], acc[1], acc[2]
    if na == 1:
        big = abs(b1)
        tol = 1e-10 * (m * (abs(fb[1]) + big / m + 1.0))
        code, ok, z1, _ = small_lcp(1, n1x * n1x + n1y * n1y + n1z * n1z, 0.0, 0.0, 0.0, -b1, 0.0, tol)
        return code == 0 and ok, z1, 0.0
    b2 = m * _rigid_b(S, idx[1], f, x, v, acc)
    n2x, n2y, n2z = acc[0], acc[1], acc[2]
    big = abs(b2) if abs(b2) > abs(b1) else abs(b1)  # Python's max(|b1|, |b2|)
    tol = 1e-10 * (m * (abs(fb[1]) + big / m + 1.0))
    g12 = n1x * n2x + n1y * n2y + n1z * n2z
    g21 = n2x * n1x + n2y * n1y + n2z * n1z
    code, ok, z1, z2 = small_lcp(2, n1x * n1x + n1y * n1y + n1z * n1z, g12, g21, n2x * n2x + n2y * n2y + n2z * n2z,
                                 -b1, -b2, tol)
    return code == 0 and ok, z1, z2


@njit
def impulse_lcp(fb: Any, ib: Any, bb: Any, idx: Any, na: int, restitution: float, chatter_mps: float, x0: float,
                x1: float, x2: float, v0: float, v1: float, v2: float,
                ) -> tuple[bool, float, float, float, float, float, float, float, float, float, float, float]:
    """The impulse problem of ``impacts.impulse`` over one or two strings idx[:na] (not wound) on the
    buffers' strings, on the same floats as its plain Python: the unit vectors n_i, the approach speeds
    n_i . v - L'_i, the restitution (a chatter's: 0), q, G = N N^T / m and the closed form
    ``lcp.small_lcp``.  Returns (answered, n1 (3), n2 (3), nv1, nv2, P1, P2, the restitution taken);
    not answered where the closed form declines or a check fails (the caller then solves in Python)."""
    S, _, _, _, model, _, _, _, _ = packed_views(fb, ib, bb)
    n = model[2]  # scratch
    m = fb[0]
    x = (x0, x1, x2)
    string_unit(S, idx[0], x, n)
    n1x, n1y, n1z = n[0], n[1], n[2]
    a1 = n1x * v0 + n1y * v1 + n1z * v2 - S[idx[0], COL_RATE]
    n2x = n2y = n2z = a2 = 0.0
    top = a1  # Python's max(nv)
    if na == 2:
        string_unit(S, idx[1], x, n)
        n2x, n2y, n2z = n[0], n[1], n[2]
        a2 = n2x * v0 + n2y * v1 + n2z * v2 - S[idx[1], COL_RATE]
        if a2 > a1:
            top = a2
    r = restitution
    if r * top < chatter_mps:
        r = 0.0
    q1 = -a1 - r * (0.0 if a1 < 0.0 else a1)  # Python's max(a, 0.0)
    q2 = -a2 - r * (0.0 if a2 < 0.0 else a2)
    big = abs(a1)
    if na == 2 and abs(a2) > big:
        big = abs(a2)
    tol = 1e-12 * (1.0 + big)
    g11 = (n1x * n1x + n1y * n1y + n1z * n1z) / m
    if na == 1:
        code, ok, z1, _ = small_lcp(1, g11, 0.0, 0.0, 0.0, q1, 0.0, tol)
        return code == 0 and ok, n1x, n1y, n1z, 0.0, 0.0, 0.0, a1, 0.0, z1, 0.0, r
    g12 = (n1x * n2x + n1y * n2y + n1z * n2z) / m
    g21 = (n2x * n1x + n2y * n1y + n2z * n1z) / m
    g22 = (n2x * n2x + n2y * n2y + n2z * n2z) / m
    code, ok, z1, z2 = small_lcp(2, g11, g12, g21, g22, q1, q2, tol)
    return code == 0 and ok, n1x, n1y, n1z, n2x, n2y, n2z, a1, a2, z1, z2, r


@njit
def impulse_taken(fb: Any, ib: Any, bb: Any, idx: Any, na: int, restitution: float, chatter_mps: float, x0: float,
                  x1: float, x2: float, v0: float, v1: float, v2: float,
                  ) -> tuple[bool, float, float, float, float, float, float, int]:
    """``impacts.impulse`` after :func:`impulse_lcp`'s problem, on the same floats: v+ = v- - sum_k P_k n_k / m
    (the sum from 0 in the strings' order, as Python's ``sum`` takes it), |v-|, |v+| (``forces.dot``'s
    order) and the position in idx of the string with the largest approach speed (the first of equals).
    Returns (answered, v+ (3), before, after, the restitution taken, that position); not answered where
    impulse_lcp is not (the caller solves in Python).  The lossless switch's rescaling is the caller's."""
    (ok, n1x, n1y, n1z, n2x, n2y, n2z, a1, a2, P1, P2, r) = impulse_lcp(fb, ib, bb, idx, na, restitution, chatter_mps,
                                                                       x0, x1, x2, v0, v1, v2)
    if not ok:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, r, 0
    m = fb[0]
    s0, s1, s2 = 0.0 + P1 * n1x, 0.0 + P1 * n1y, 0.0 + P1 * n1z
    k = 0
    if na == 2:
        s0, s1, s2 = s0 + P2 * n2x, s1 + P2 * n2y, s2 + P2 * n2z
        if a2 > a1:
            k = 1
    w0, w1, w2 = v0 - s0 / m, v1 - s1 / m, v2 - s2 / m
    before = math.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
    after = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    return True, w0, w1, w2, before, after, r, k


@njit
def crease_part(fb: Any, ib: Any, bb: Any, i: int, j: int, x0: float, x1: float, x2: float, v0: float, v1: float,
                v2: float) -> tuple[bool, float, float, float]:
    """``impacts.across_crease`` of the strings (i, j) on the buffers' strings: the part of v in the
    span of their unit vectors by ``impacts.span_part``'s closed form (Cramer's rule on the 2 x 2 normal
    equations), on the same floats.  Returns (answered, du); not answered where span_part would take
    least squares (nearly parallel strings)."""
    S, _, _, _, model, _, _, _, _ = packed_views(fb, ib, bb)
    n = model[2]  # scratch
    x = (x0, x1, x2)
    string_unit(S, i, x, n)
    ax, ay, az = n[0], n[1], n[2]
    string_unit(S, j, x, n)
    bx, by, bz = n[0], n[1], n[2]
    g11 = ax * ax + ay * ay + az * az
    g12 = ax * bx + ay * by + az * bz
    g22 = bx * bx + by * by + bz * bz
    det = g11 * g22 - g12 * g12
    if not det >= CREASE_DET_RTOL * g11 * g22:
        return False, 0.0, 0.0, 0.0
    b1 = ax * v0 + ay * v1 + az * v2
    b2 = bx * v0 + by * v1 + bz * v2
    c1 = (g22 * b1 - g12 * b2) / det
    c2 = (g11 * b2 - g12 * b1) / det
    return True, c1 * ax + c2 * bx, c1 * ay + c2 * by, c1 * az + c2 * bz


@njit
def full_length(fb: Any, ib: Any, bb: Any, cand: Any, outward: Any, tol_m: float, x0: float, x1: float, x2: float,
                v0: float, v1: float, v2: float) -> tuple[bool, int, bool, float, float, float]:
    """``Simulation._onto_full_length`` then ``_outward`` for rigid strings not wound, on the buffers'
    strings and the same floats: the strings with gap >= -tol_m into cand (ascending), x projected
    onto their spheres (``project_taut``) when there is one or any is off its sphere by 1e-15 or more,
    the load's speed outward along each (n_i . v at the projected x) into outward.  Returns (done,
    count, projected, x); not done (nothing to keep) where the projection needs the least-squares
    Gauss-Newton (three or more strings, a nearly parallel pair): the caller then does it in Python."""
    S, law, _, _, model, _, _, y, _ = packed_views(fb, ib, bb)
    n = model[2]  # scratch
    x = (x0, x1, x2)
    nc = 0
    worst = 0.0
    for i in range(law.shape[0]):
        gap = string_gap(S, i, x)
        if gap >= -tol_m:
            cand[nc] = i
            nc += 1
            if abs(gap) > worst:  # Python's max(worst, |gap|)
                worst = abs(gap)
    projected = nc == 1 or (nc > 0 and worst >= 1e-15)
    if projected:
        if nc > 2:
            return False, nc, False, x0, x1, x2
        y[0], y[1], y[2], y[3], y[4], y[5] = x0, x1, x2, v0, v1, v2
        if not project_taut(S, cand, nc, y):
            return False, nc, False, x0, x1, x2
        x = (y[0], y[1], y[2])
    for k in range(nc):
        string_unit(S, cand[k], x, n)
        outward[k] = n[0] * v0 + n[1] * v1 + n[2] * v2
    return True, nc, projected, x[0], x[1], x[2]


#: :func:`settle_pass`'s outcomes: the taut set settled; the candidates only (the caller goes on from them);
#: not even those (``full_length`` declined: the caller takes them in Python).
SETTLED = 0
CANDIDATES = 1
NO_CANDIDATES = 2
#: ... or the impulse of a string moving outward taken (:func:`impulse_taken` over the candidates).
IMPULSE = 3


@njit
def settle_pass(fb: Any, ib: Any, bb: Any, cand: Any, outward: Any, idx: Any, tol_m: float, speed_tol: float,
                released: int, prev: int, kind: int, params: Any, t: float, x0: float, x1: float, x2: float,
                v0: float, v1: float, v2: float, restitution: float, chatter_mps: float,
                ) -> tuple[int, int, bool, int, int, int, float, float, float, float, float, float, float, float,
                           float, bool, float, float, float]:
    """:func:`_settle_core`'s pass, and after its IMPULSE what ``Simulation._impact``'s chain test takes
    next of the string ``prev`` an impact hit before (-1: none): its gap at the candidates' x
    (``forces.string_gap``) and the part of v+ across the crease of the pair sorted({*cand, prev})
    (:func:`crease_part`), on the same floats.  Returns _settle_core's 14 values, then that gap, whether
    the crease part was taken (a pair of two, crease_part's closed form answering) and the part (3);
    zeros and False where there is no IMPULSE or no prev."""
    out = _settle_core(fb, ib, bb, cand, outward, idx, tol_m, speed_tol, released, kind, params, t, x0, x1, x2,
                       v0, v1, v2, restitution, chatter_mps)
    if out[0] != IMPULSE or prev < 0:
        return out + (0.0, False, 0.0, 0.0, 0.0)
    S, _, _, _, _, _, _, _, _ = packed_views(fb, ib, bb)
    gap = string_gap(S, prev, (out[8], out[9], out[10]))
    nc = out[1]
    i, j = -1, -1
    if nc == 1 and cand[0] != prev:
        i, j = min(cand[0], prev), max(cand[0], prev)
    elif nc == 2 and (cand[0] == prev or cand[1] == prev):
        i, j = cand[0], cand[1]
    if i < 0:
        return out + (gap, False, 0.0, 0.0, 0.0)
    ok, d0, d1, d2 = crease_part(fb, ib, bb, i, j, out[8], out[9], out[10], out[11], out[12], out[13])
    return out + (gap, ok, d0, d1, d2)


@njit
def _settle_core(fb: Any, ib: Any, bb: Any, cand: Any, outward: Any, idx: Any, tol_m: float, speed_tol: float,
                 released: int, kind: int, params: Any, t: float, x0: float, x1: float, x2: float, v0: float,
                 v1: float, v2: float, restitution: float, chatter_mps: float,
                 ) -> tuple[int, int, bool, int, int, int, float, float, float, float, float, float, float, float]:
    """One pass of ``Simulation._resolve`` over rigid strings not wound that settles, in one call on the
    same floats as the Python it stands for: :func:`full_length` (the strings at full length into cand,
    the load projected onto them, the speeds outward along them into outward); with none of those
    above speed_tol, the strings kept (outward >= -speed_tol, not ``released``: -1 none) into idx, their
    tension LCP (:func:`taut_tension_lcp` under the apparent acceleration at the support state of the
    form (kind, params) at t, as ``_rigid_tensions`` takes it from ``evaluate_state``), the taut set (the
    kept strings with T > 0) and the state put on it (:func:`project_taut`, as ``_settle``'s projection).

    Where a string moves outward (above speed_tol) the pass is ``_resolve``'s impact instead: the
    impulse over the candidates (:func:`impulse_taken`, restitution and chatter speed as
    ``ImpactLaw``'s) at the projected x.

    Returns (outcome, candidates' count, whether full_length projected, taut count, the taut strings
    (-1 unused), their tensions T (N), x, v): SETTLED with x, v the state after the settling
    projection (the candidates' x where none is taut); IMPULSE with x the candidates', v = v+, the
    taut count's place the position in cand of the string hit (impulse_taken's), the first taut
    string's 1 where the restitution taken is 0 (else 0), the tensions' |v-| and |v+|; CANDIDATES
    (the candidates and their x only) where more than two are kept or move outward, the support
    state is not finite, the LCP's, the impulse's or the projection's closed form declines;
    NO_CANDIDATES where full_length did not answer."""
    done, nc, projected, x0, x1, x2 = full_length(fb, ib, bb, cand, outward, tol_m, x0, x1, x2, v0, v1, v2)
    if not done:
        return NO_CANDIDATES, nc, False, 0, -1, -1, 0.0, 0.0, x0, x1, x2, v0, v1, v2
    for k in range(nc):
        if outward[k] > speed_tol:
            return _impulse_pass(fb, ib, bb, cand, nc, projected, restitution, chatter_mps, x0, x1, x2, v0, v1, v2)
    nk = 0
    for k in range(nc):
        if outward[k] >= -speed_tol and cand[k] != released:
            if nk == 2:
                return CANDIDATES, nc, projected, 0, -1, -1, 0.0, 0.0, x0, x1, x2, v0, v1, v2
            idx[nk] = cand[k]
            nk += 1
    if nk == 0:
        return SETTLED, nc, projected, 0, -1, -1, 0.0, 0.0, x0, x1, x2, v0, v1, v2
    return _kept_pass(fb, ib, bb, idx, nk, nc, projected, kind, params, t, x0, x1, x2, v0, v1, v2)


@njit
def _impulse_pass(fb: Any, ib: Any, bb: Any, cand: Any, nc: int, projected: bool, restitution: float,
                  chatter_mps: float, x0: float, x1: float, x2: float, v0: float, v1: float, v2: float,
                  ) -> tuple[int, int, bool, int, int, int, float, float, float, float, float, float, float, float]:
    """:func:`_settle_core` where a candidate moves outward: IMPULSE, or CANDIDATES (see there)."""
    if nc <= 2:
        ok, w0, w1, w2, before, after, r, kh = impulse_taken(fb, ib, bb, cand, nc, restitution, chatter_mps,
                                                             x0, x1, x2, v0, v1, v2)
        if ok:
            return IMPULSE, nc, projected, kh, 1 if r == 0.0 else 0, -1, before, after, x0, x1, x2, w0, w1, w2
    return CANDIDATES, nc, projected, 0, -1, -1, 0.0, 0.0, x0, x1, x2, v0, v1, v2


@njit
def _kept_pass(fb: Any, ib: Any, bb: Any, idx: Any, nk: int, nc: int, projected: bool, kind: int, params: Any,
               t: float, x0: float, x1: float, x2: float, v0: float, v1: float, v2: float,
               ) -> tuple[int, int, bool, int, int, int, float, float, float, float, float, float, float, float]:
    """:func:`_settle_core` over the nk (1 or 2) strings kept, idx[:nk]: SETTLED, or CANDIDATES (see there)."""
    S, _, _, _, model, _, _, y, _ = packed_views(fb, ib, bb)
    s12, f3 = model[0], model[1]
    support_state(kind, params, t, s12)
    total = 0.0
    for c in range(STATE_SIZE):
        total += s12[c] * 0.0
    if total != 0.0:  # (a nan or an infinity: x * 0.0 is nan there)
        return CANDIDATES, nc, projected, 0, -1, -1, 0.0, 0.0, x0, x1, x2, v0, v1, v2
    apparent_accel(s12, (x0, x1, x2), (v0, v1, v2), f3)
    ok, T1, T2 = taut_tension_lcp(fb, ib, bb, idx, nk, f3[0], f3[1], f3[2], x0, x1, x2, v0, v1, v2)
    if not ok:
        return CANDIDATES, nc, projected, 0, -1, -1, 0.0, 0.0, x0, x1, x2, v0, v1, v2
    na, a0, a1, Ta0, Ta1 = _taut_of(idx, nk, T1, T2)
    if na == 0:
        return SETTLED, nc, projected, 0, -1, -1, 0.0, 0.0, x0, x1, x2, v0, v1, v2
    idx[0] = a0  # (two taut: idx[:2] as kept)
    y[0], y[1], y[2], y[3], y[4], y[5] = x0, x1, x2, v0, v1, v2
    if not project_taut(S, idx, na, y):
        return CANDIDATES, nc, projected, 0, -1, -1, 0.0, 0.0, x0, x1, x2, v0, v1, v2
    return SETTLED, nc, projected, na, a0, a1, Ta0, Ta1, y[0], y[1], y[2], y[3], y[4], y[5]


@njit
def _taut_of(idx: Any, nk: int, T1: float, T2: float) -> tuple[int, int, int, float, float]:
    """The kept strings idx[:nk] with a positive tension (``_resolve``'s taut set, in their order):
    (count, the strings (-1 unused), their tensions)."""
    na = 0
    a0 = a1 = -1
    Ta0 = Ta1 = 0.0
    if T1 > 0.0:
        a0, Ta0, na = idx[0], T1, 1
    if nk == 2 and T2 > 0.0:
        if na == 0:
            a0, Ta0 = idx[1], T2
        else:
            a1, Ta1 = idx[1], T2
        na += 1
    return na, a0, a1, Ta0, Ta1


@njit
def run_packed(fb: Any, ib: Any, bb: Any, params: Any, end_row: Any, kind: int, t0: float, x0: float, x1: float,
               x2: float, v0: float, v1: float, v2: float, t_stop: float, h0: float, max_step: float, rtol: float,
               atol: float, evals_left: int, flags: int, guard_dt: float, lo: float, hi: float, r0: Any, r1: Any,
               ) -> tuple[int, float, float, int, int, float, bool, float, bool, float, float, float, float, float,
                          float]:
    """``kernel.run_segment`` from the state (x, v) at t0 on the model of ``kernel.model_args`` --
    the strings, law codes, mass, gravity and taut set held in the buffers of :func:`buffers`
    (:func:`packed_views`), the support motion's compiled form (kind, params) -- with the scratch
    in the same buffers.  Returns as ``run_segment`` does (the peaks in the buffers' peaks view,
    each -inf where none was taken), plus the step-size controller's proposal for the step after
    the last accepted one when the segment reached t_stop (``dop853.dop853_proposed_step`` on its
    stages; else 0): the last step was cut short to end at t_stop, so its own length is no
    measure for the next call's first; whether the end's tensions were taken (``flags``: see the
    module doc; at an event with EVENT_TENSIONS: whether the event's were, :func:`event_tensions`;
    ``end_row``: the support state at t_stop, 12 floats, for rigid strings); and the state at the
    returned time (6 floats).  ``guard_dt``: the guard interval (s; inf: none,
    ``kernel.segment_loop``).  ``UNPROJECTED``: nothing was run (but the INTERVAL's arrays, made
    first).  ``lo, hi, r0, r1``: the INTERVAL's times and rows (12 floats each; unused without it)."""
    if flags & INTERVAL:
        _interval_and_end(lo, hi, r0, r1, params, end_row)
    S, law, active, taut, model, work, end_T, y, peaks = packed_views(fb, ib, bb)
    mass_kg = fb[0]
    na = ib[2]
    y[0], y[1], y[2], y[3], y[4], y[5] = x0, x1, x2, v0, v1, v2
    for i in range(peaks.size):
        peaks[i] = -math.inf
    if flags & PROJECT and not project_taut(S, active, na, y):
        return UNPROJECTED, t0, 0.0, 0, -1, 0.0, False, 0.0, False, x0, x1, x2, v0, v1, v2
    s12, f3, acc, tm, ridx, rtm = model
    args = (S, law, mass_kg, fb[1], active, na, taut, kind, params, s12, f3, acc, tm, ridx, rtm)
    status, t, h_last, nfev, k, retry, moved = run_segment(args, t0, y, t_stop, h0, max_step, rtol, atol, evals_left,
                                                           work, peaks, guard_dt)
    h_next = 0.0
    ended = False
    if status == SEG_END:
        if h_last > 0.0:
            h_next = dop853_proposed_step(work[0], h_last, y, rtol, atol)
        if flags & END_TENSIONS and t == t_stop:
            ended = end_tensions(S, law, mass_kg, active, na, end_row, y, model, end_T)
    elif status == SEG_EVENT and flags & EVENT_TENSIONS and na > 0 and t < t_stop:
        ended = event_tensions(S, law, mass_kg, active, na, kind, params, t, y, model, end_T)
    return status, t, h_last, nfev, k, retry, moved, h_next, ended, y[0], y[1], y[2], y[3], y[4], y[5]

