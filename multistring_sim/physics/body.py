"""The rigid-body load (issue 14): a body with mass, centre of gravity, inertia and lifting points,
its Newton-Euler equations in the moving support frame, and what the strings' problems need.

Frames.  The *support frame* is the one of :mod:`.kinematics` (origin and axes moving with the
support: acceleration ``a0``, angular velocity ``w`` and acceleration ``dw`` about its own axes,
gravity ``g`` seen in it); anchors and every position here are in it.  The *body frame* is fixed
to the body, with its origin at the body's reference point (the box's or the cylinder's centre for
the presets); the centre of gravity ``c`` (``cog_m``), the inertia tensor ``I`` about the CoG and
the lifting points ``p_k`` are given in it.  The lever arm of lifting point k is ``r_k = p_k - c``
(body axes, :attr:`BodySpec.arms_m`).

State (13 floats, :data:`N_BODY_STATE`), laid out so that its first six are the point load's
``[x, v]`` (``kernel.N_STATE``)::

    y = [ x (3) | v (3) | q (4) | omega (3) ]

* ``x`` -- the CoG's position in the support frame (m); ``v = dx/dt`` its velocity relative to the
  support frame, support axes (m/s), as the point load's;
* ``q = (q0, q1, q2, q3)`` -- the unit quaternion (Hamilton, scalar first) of the body's attitude
  in the support frame: a vector ``u`` of body axes is ``R(q) u`` in support axes, a lifting point
  is at ``x + R r_k``; ROS's geometry_msgs/Quaternion is (q1, q2, q3, q0);
* ``omega`` -- the body's angular velocity *relative to the support frame*, in body axes (rad/s):
  ``dR/dt = R [omega]x``.  At rest in the support frame v = 0 and omega = 0, as for the point load.

Equations (:func:`body_rhs`), with ``F_k`` the forces (support axes, N) at the lifting points and
``W = omega + R^T w`` the body's absolute (inertial) angular velocity in body axes::

    dx/dt     = v
    dv/dt     = f_app(x, v) + sum_k F_k / m
    dq/dt     = q (x) (0, omega) / 2
    domega/dt = I^-1 (tau - W x I W)  -  R^T dw  +  omega x (R^T w),    tau = sum_k r_k x (R^T F_k)

``f_app = g - a0 - dw x x - 2 w x v - w x (w x x)`` is :mod:`.kinematics`' apparent acceleration
(the very function, evaluated at the CoG): gravity and the frame's Euler, Coriolis and centrifugal
terms on the CoG, exact for a rigid body since its CoG obeys m a_CoG = sum of the real forces.  The
attitude obeys Euler's equations in their inertial form, ``I dW/dt + W x I W = tau`` (the
gyroscopic term ``W x I W``), where only the real forces' torques about the CoG enter: gravity is
uniform (no torque about the CoG) and an inertial frame has no fictitious torque.  The frame's
rotation enters through ``W = omega + R^T w``: differentiating it (``d(R^T)/dt = -[omega]x R^T``)
gives ``dW/dt = domega/dt + R^T dw - omega x (R^T w)``, hence the last two terms above (the Euler
and Coriolis terms of the rotation; the centrifugal one is inside the gyroscopic term).

The quaternion without drift.  ``R(q)`` is computed in its homogeneous form (:func:`rotation`:
the rotation of ``q/|q|``) and ``dq/dt = q (x) (0, omega) / 2`` is linear in q, so scaling q
changes nothing in the dynamics: the system is invariant under ``q -> s q``.  The exact flow keeps
|q| (``q . dq/dt = 0``), the integrator's truncation error makes it drift by about its tolerance per
step, and :func:`renormalise` (q / |q|, the nearest unit quaternion) at every accepted step end
removes that drift *without changing the trajectory at all* (the rotation and every derivative are
those of q / |q| anyway) -- so |q| stays within a few ulps of 1 however long the run.  A Lie-group
step (Crouch-Grossman, RKMK) would keep |q| = 1 inside the step too, but needs its own integrator
and dense output; the kernel's DOP853 with its dense output and events stays, and the dense output
between step ends (|q| off by about the tolerance) is harmless for the same reason.

What the strings' problems need (the body as one node of the rigging network):

* :func:`lifting_point` -- a lifting point's position ``x + R r_k`` and velocity
  ``v + R (omega x r_k)`` in the support frame (what a force law takes as the string's end);
* :func:`point_accel` -- its acceleration ``dv/dt + R (domega/dt x r_k + omega x (omega x r_k))``
  from a state derivative;
* :func:`string_row` -- the Jacobian row ``J_k(u) = [u, r_k x R^T u]`` mapping the generalised
  velocity ``(v, omega)`` (support axes, body axes) to the velocity of lifting point k along the
  unit vector u; the generalised mass is ``M = diag(m 1, I)`` in the same coordinates (an impulse
  does not change the support's w, so relative and absolute omega jump alike);
* :func:`inverse_mass_rows` -- ``G = J M^-1 J^T``, ``G_ij = u_i . u_j / m + c_i . I^-1 c_j`` with
  ``c_i = r_i x R^T u_i`` (1/kg), for strings on lifting points ``pts`` along ``U`` (several strings
  on one point allowed);
* :func:`anchored_strings` -- for rigid strings from fixed anchors to lifting points: the outward
  units n_i (anchor -> point), distances, ``G`` and ``b_i = n_i . a_i_free + (|pdot_i|^2 -
  (n_i . pdot_i)^2) / d_i`` (m/s^2) so that the taut strings' tensions solve ``G T = b`` (the LCP
  ``T >= 0, G T - b >= 0, T . (G T - b) = 0`` of :mod:`.lcp` with q = -b), as ``forces._rigid_b`` for
  the point load (there b and G are multiplied by m);
* :func:`add_point_force` -- a force at a lifting point added into a derivative (dv/dt, domega/dt)
  -- or, given an impulse, into the velocities (v, omega): the velocity jump ``M^-1 J^T``;
* :func:`apply_string_impulses` -- ``(v, omega)+ = (v, omega)- - M^-1 sum_k P_k J_k(n_k)^T`` for
  impulses P_k >= 0 of strings with outward units n_k, the convention of :mod:`.impacts`;
* :func:`anchored_law_forces` -- the forces at the lifting points of strings with a force law
  (``forces.law_tension``, elastic) from fixed anchors, ready for :func:`body_rhs`.

Packed forms (for the compiled kernel): the body ``B`` = float64[:data:`BODY_SIZE`] = ``m | I (9,
row-major) | I^-1 (9)`` (:attr:`BodySpec.packed`) and the lever arms float64[n_points, 3]
(:attr:`BodySpec.arms_m`), both read-only; a force at any other body point (a centre of buoyancy)
is one more named lifting point.  Every
function is written once in numba's subset (:func:`.jit.njit`); :data:`plain_fns` holds the same
functions as plain Python bound to one another (the pattern of ``forces._plain_twins``).
"""

from __future__ import annotations

import math
import types
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ConfigError
from . import jit, kinematics
from .forces import law_tension
from .jit import njit, njit_inline, plain

Vec3 = tuple[float, float, float]
Mat3 = tuple[Vec3, Vec3, Vec3]

#: Length of the packed body: m | I (9, row-major) | I^-1 (9).
BODY_SIZE = 19
#: Length of the body's state vector x | v | q | omega.
N_BODY_STATE = 13
#: Offsets in the state vector.
IX, IV, IQ, IW = 0, 3, 6, 10
#: Relative tolerance of the inertia checks (symmetry, triangle inequalities): round-off of a CAD
#: export, not a modelling allowance.
INERTIA_RTOL = 1e-9

_apparent = kinematics._apparent  # the one apparent acceleration (kinematics' compiled form)


# ---------------------------------------------------------------------------- compiled form

@njit_inline
def rotation(q0: float, q1: float, q2: float, q3: float) -> tuple[float, float, float, float, float, float,
                                                                    float, float, float]:
    """R(q / |q|), row-major (R00, R01, R02, R10, ..., R22): homogeneous of degree 0 in q."""
    s = 2.0 / (q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    return (1.0 - s * (q2 * q2 + q3 * q3), s * (q1 * q2 - q0 * q3), s * (q1 * q3 + q0 * q2),
            s * (q1 * q2 + q0 * q3), 1.0 - s * (q1 * q1 + q3 * q3), s * (q2 * q3 - q0 * q1),
            s * (q1 * q3 - q0 * q2), s * (q2 * q3 + q0 * q1), 1.0 - s * (q1 * q1 + q2 * q2))


@njit_inline
def state_rotation(y: Any) -> tuple[float, float, float, float, float, float, float, float, float]:
    """R of the state's quaternion y[6:10] (row-major 9-tuple)."""
    return rotation(y[6], y[7], y[8], y[9])


@njit_inline
def _rot(R: Any, a: float, b: float, c: float) -> tuple[float, float, float]:
    """R (a, b, c): body axes -> support axes."""
    return (R[0] * a + R[1] * b + R[2] * c, R[3] * a + R[4] * b + R[5] * c, R[6] * a + R[7] * b + R[8] * c)


@njit_inline
def _rot_t(R: Any, a: float, b: float, c: float) -> tuple[float, float, float]:
    """R^T (a, b, c): support axes -> body axes."""
    return (R[0] * a + R[3] * b + R[6] * c, R[1] * a + R[4] * b + R[7] * c, R[2] * a + R[5] * b + R[8] * c)


@njit_inline
def _sym(M: Any, o: int, a: float, b: float, c: float) -> tuple[float, float, float]:
    """M (a, b, c) for the 3x3 row-major block M[o:o+9] (the packed I or I^-1)."""
    return (M[o] * a + M[o + 1] * b + M[o + 2] * c, M[o + 3] * a + M[o + 4] * b + M[o + 5] * c,
            M[o + 6] * a + M[o + 7] * b + M[o + 8] * c)


@njit
def renormalise(y: Any) -> float:
    """q / |q| in place (y[6:10]); returns |q| before.  Call it at every accepted step end (and
    after an event's jump): the dynamics do not see |q| (module doc), so this changes nothing but
    the representation, and |q| stays within a few ulps of 1.  A derivative stored for that state
    (DOP853's first stage of the next step, f_new) stays exact when its q part dy[6:10] is divided
    by the same returned norm (dq/dt is linear in q; every other component does not depend on |q|)."""
    nq = math.sqrt(y[6] * y[6] + y[7] * y[7] + y[8] * y[8] + y[9] * y[9])
    y[6] /= nq
    y[7] /= nq
    y[8] /= nq
    y[9] /= nq
    return nq


@njit
def body_rhs(B: Any, arms: Any, s12: Any, y: Any, F: Any, out: Any) -> None:
    """dy/dt of the body (module doc's equations) into out[0:13].

    B: the packed body; arms: float64[n, 3] lever arms (body axes); s12: the support state
    a0 | w | dw | gravity (:func:`.kinematics.support_state`); y: the state x | v | q | omega;
    F: float64[n, 3], the force at each lifting point (support axes, N; zero rows skipped)."""
    m = B[0]
    R = state_rotation(y)
    # tuples, not slices: an array view per argument costs ~30x the arithmetic in compiled code
    f = _apparent((s12[0], s12[1], s12[2]), (s12[3], s12[4], s12[5]), (s12[6], s12[7], s12[8]),
                  (s12[9], s12[10], s12[11]), (y[0], y[1], y[2]), (y[3], y[4], y[5]))
    ax, ay, az = f[0], f[1], f[2]
    tx = 0.0
    ty = 0.0
    tz = 0.0
    for k in range(arms.shape[0]):
        fx, fy, fz = F[k, 0], F[k, 1], F[k, 2]
        if fx == 0.0 and fy == 0.0 and fz == 0.0:
            continue
        ax += fx / m
        ay += fy / m
        az += fz / m
        bx, by, bz = _rot_t(R, fx, fy, fz)
        rx, ry, rz = arms[k, 0], arms[k, 1], arms[k, 2]
        tx += ry * bz - rz * by
        ty += rz * bx - rx * bz
        tz += rx * by - ry * bx
    ox, oy, oz = y[10], y[11], y[12]
    wbx, wby, wbz = _rot_t(R, s12[3], s12[4], s12[5])     # R^T w
    dbx, dby, dbz = _rot_t(R, s12[6], s12[7], s12[8])     # R^T dw
    Wx, Wy, Wz = ox + wbx, oy + wby, oz + wbz             # absolute angular velocity, body axes
    Lx, Ly, Lz = _sym(B, 1, Wx, Wy, Wz)                   # I W
    ex = tx - (Wy * Lz - Wz * Ly)
    ey = ty - (Wz * Lx - Wx * Lz)
    ez = tz - (Wx * Ly - Wy * Lx)
    dWx, dWy, dWz = _sym(B, 10, ex, ey, ez)               # I^-1 (tau - W x I W)
    q0, q1, q2, q3 = y[6], y[7], y[8], y[9]
    out[0] = y[3]
    out[1] = y[4]
    out[2] = y[5]
    out[3] = ax
    out[4] = ay
    out[5] = az
    out[6] = -0.5 * (q1 * ox + q2 * oy + q3 * oz)
    out[7] = 0.5 * (q0 * ox + q2 * oz - q3 * oy)
    out[8] = 0.5 * (q0 * oy + q3 * ox - q1 * oz)
    out[9] = 0.5 * (q0 * oz + q1 * oy - q2 * ox)
    out[10] = dWx - dbx + (oy * wbz - oz * wby)
    out[11] = dWy - dby + (oz * wbx - ox * wbz)
    out[12] = dWz - dbz + (ox * wby - oy * wbx)


@njit_inline
def _point_state(R: Any, arms: Any, k: int, y: Any) -> tuple[float, float, float, float, float, float]:
    """(x + R r_k, v + R (omega x r_k)) as a 6-tuple."""
    rx, ry, rz = arms[k, 0], arms[k, 1], arms[k, 2]
    px, py, pz = _rot(R, rx, ry, rz)
    ox, oy, oz = y[10], y[11], y[12]
    ux, uy, uz = _rot(R, oy * rz - oz * ry, oz * rx - ox * rz, ox * ry - oy * rx)
    return (y[0] + px, y[1] + py, y[2] + pz, y[3] + ux, y[4] + uy, y[5] + uz)


@njit_inline
def _point_accel(R: Any, arms: Any, k: int, y: Any, dy: Any) -> tuple[float, float, float]:
    """dv/dt + R (domega/dt x r_k + omega x (omega x r_k)) as a 3-tuple."""
    rx, ry, rz = arms[k, 0], arms[k, 1], arms[k, 2]
    ox, oy, oz = y[10], y[11], y[12]
    ex, ey, ez = dy[10], dy[11], dy[12]
    cx, cy, cz = oy * rz - oz * ry, oz * rx - ox * rz, ox * ry - oy * rx  # omega x r
    ux = ey * rz - ez * ry + (oy * cz - oz * cy)
    uy = ez * rx - ex * rz + (oz * cx - ox * cz)
    uz = ex * ry - ey * rx + (ox * cy - oy * cx)
    ax, ay, az = _rot(R, ux, uy, uz)
    return (dy[3] + ax, dy[4] + ay, dy[5] + az)


@njit
def lifting_point(arms: Any, k: int, y: Any, out: Any) -> None:
    """out[0:3] = x + R r_k, out[3:6] = v + R (omega x r_k): lifting point k's position and
    velocity in the support frame (m, m/s)."""
    p = _point_state(state_rotation(y), arms, k, y)
    for i in range(6):
        out[i] = p[i]


@njit
def lifting_points(arms: Any, y: Any, P: Any, V: Any) -> None:
    """Every lifting point's position P[k] and velocity V[k] (support frame), as lifting_point."""
    R = state_rotation(y)
    for k in range(arms.shape[0]):
        p = _point_state(R, arms, k, y)
        for i in range(3):
            P[k, i] = p[i]
            V[k, i] = p[3 + i]


@njit
def point_accel(arms: Any, k: int, y: Any, dy: Any, out: Any) -> None:
    """out[0:3] = dv/dt + R (domega/dt x r_k + omega x (omega x r_k)): lifting point k's
    acceleration relative to the support frame (m/s^2), from the state y and its derivative dy."""
    a = _point_accel(state_rotation(y), arms, k, y, dy)
    out[0] = a[0]
    out[1] = a[1]
    out[2] = a[2]


@njit
def string_row(arms: Any, k: int, y: Any, u: Any, out: Any) -> None:
    """The Jacobian row J_k(u) = [u, r_k x R^T u] into out[0:6]: J_k(u) . (v, omega) is the
    velocity of lifting point k along the unit vector u (support axes)."""
    R = state_rotation(y)
    bx, by, bz = _rot_t(R, u[0], u[1], u[2])
    rx, ry, rz = arms[k, 0], arms[k, 1], arms[k, 2]
    out[0] = u[0]
    out[1] = u[1]
    out[2] = u[2]
    out[3] = ry * bz - rz * by
    out[4] = rz * bx - rx * bz
    out[5] = rx * by - ry * bx


@njit
def inverse_mass_rows(B: Any, arms: Any, y: Any, pts: Any, U: Any, count: int, C: Any, G: Any) -> None:
    """G[:count, :count] = J M^-1 J^T (1/kg) of the rows J_i = J_{pts[i]}(U[i]) (string_row):
    G_ij = U_i . U_j / m + c_i . I^-1 c_j, c_i = r x R^T U_i.  C: work float64[>= count, 3] (the
    c_i written there)."""
    R = state_rotation(y)
    m = B[0]
    for i in range(count):
        k = pts[i]
        bx, by, bz = _rot_t(R, U[i, 0], U[i, 1], U[i, 2])
        rx, ry, rz = arms[k, 0], arms[k, 1], arms[k, 2]
        C[i, 0] = ry * bz - rz * by
        C[i, 1] = rz * bx - rx * bz
        C[i, 2] = rx * by - ry * bx
    for i in range(count):
        jx, jy, jz = _sym(B, 10, C[i, 0], C[i, 1], C[i, 2])  # I^-1 c_i
        for j in range(i, count):
            g = ((U[i, 0] * U[j, 0] + U[i, 1] * U[j, 1] + U[i, 2] * U[j, 2]) / m
                 + jx * C[j, 0] + jy * C[j, 1] + jz * C[j, 2])
            G[i, j] = g
            G[j, i] = g


@njit
def add_point_force(B: Any, arms: Any, y: Any, k: int, fx: float, fy: float, fz: float, out: Any) -> None:
    """out[3:6] += F / m, out[10:13] += I^-1 (r_k x R^T F) for F = (fx, fy, fz) at lifting point k
    (support axes).  With out a derivative and F a force (N): its accelerations (to add a rigid
    string's tension after the solve without a second rhs).  With out a state and F an impulse
    (N s): the velocity jump M^-1 J^T of the impulse."""
    R = state_rotation(y)
    m = B[0]
    bx, by, bz = _rot_t(R, fx, fy, fz)
    rx, ry, rz = arms[k, 0], arms[k, 1], arms[k, 2]
    jx, jy, jz = _sym(B, 10, ry * bz - rz * by, rz * bx - rx * bz, rx * by - ry * bx)
    out[3] += fx / m
    out[4] += fy / m
    out[5] += fz / m
    out[10] += jx
    out[11] += jy
    out[12] += jz


@njit
def apply_string_impulses(B: Any, arms: Any, y: Any, pts: Any, N: Any, P: Any, count: int) -> None:
    """(v, omega) -= M^-1 sum_i P[i] J_{pts[i]}(N[i])^T in place: impulses P[i] >= 0 (N s) of
    strings pulling lifting point pts[i] inwards along -N[i] (N[i] the outward unit, anchor or
    far end -> point), the convention of impacts.py (v+ = v- - sum P n / m for a point).  The
    rotation is that of the state before the jump (an impulse moves nothing)."""
    R = state_rotation(y)
    m = B[0]
    sx = 0.0
    sy = 0.0
    sz = 0.0
    cx = 0.0
    cy = 0.0
    cz = 0.0
    for i in range(count):
        p = P[i]
        fx, fy, fz = p * N[i, 0], p * N[i, 1], p * N[i, 2]
        sx += fx
        sy += fy
        sz += fz
        bx, by, bz = _rot_t(R, fx, fy, fz)
        k = pts[i]
        rx, ry, rz = arms[k, 0], arms[k, 1], arms[k, 2]
        cx += ry * bz - rz * by
        cy += rz * bx - rx * bz
        cz += rx * by - ry * bx
    jx, jy, jz = _sym(B, 10, cx, cy, cz)
    y[3] -= sx / m
    y[4] -= sy / m
    y[5] -= sz / m
    y[10] -= jx
    y[11] -= jy
    y[12] -= jz


@njit
def anchored_strings(B: Any, arms: Any, y: Any, dy: Any, anchors: Any, pts: Any, count: int,
                     N: Any, dist: Any, C: Any, G: Any, b: Any) -> None:
    """Rigid strings i < count from anchors[i] (support frame) to lifting points pts[i]: the
    outward units N[i] (anchor -> point), the distances dist[i] (m), G = J M^-1 J^T (1/kg) and
    b_i = N_i . a_i + (|pdot_i|^2 - (N_i . pdot_i)^2) / dist_i (m/s^2), a_i the point's
    acceleration under dy (the derivative without these strings: body_rhs with every other
    force), so that the strings' tensions T (N) make d^2 dist_i / dt^2 = b_i - (G T)_i.  Taut
    rigid strings: T solves the LCP T >= 0, G T - b >= 0, T . (G T - b) = 0."""
    R = state_rotation(y)
    for i in range(count):
        k = pts[i]
        ps = _point_state(R, arms, k, y)
        dx, dyy, dz = ps[0] - anchors[i, 0], ps[1] - anchors[i, 1], ps[2] - anchors[i, 2]
        d = math.sqrt(dx * dx + dyy * dyy + dz * dz)
        nx, ny, nz = dx / d, dyy / d, dz / d
        N[i, 0] = nx
        N[i, 1] = ny
        N[i, 2] = nz
        dist[i] = d
        acc = _point_accel(R, arms, k, y, dy)
        nv = nx * ps[3] + ny * ps[4] + nz * ps[5]
        vv = ps[3] * ps[3] + ps[4] * ps[4] + ps[5] * ps[5]
        b[i] = nx * acc[0] + ny * acc[1] + nz * acc[2] + (vv - nv * nv) / d
    inverse_mass_rows(B, arms, y, pts, N, count, C, G)


@njit
def anchored_law_forces(arms: Any, y: Any, S: Any, law: Any, pts: Any, F: Any) -> None:
    """F[k] (N, support axes) = the pulls of the strings with a force law (forces.py's packed rows S
    and law codes: anchor, rest length, k, c, ...) from their anchors to lifting points pts[i]:
    -max(0, T_i) n_i, T_i = forces.law_tension at the point's position and velocity, n_i the unit
    from the anchor to the point.  F is zeroed first; rigid strings (no law) give nothing here."""
    for k in range(F.shape[0]):
        F[k, 0] = 0.0
        F[k, 1] = 0.0
        F[k, 2] = 0.0
    R = state_rotation(y)
    for i in range(S.shape[0]):
        k = pts[i]
        p = _point_state(R, arms, k, y)
        T = law_tension(law, S, i, (p[0], p[1], p[2]), (p[3], p[4], p[5]))
        if T > 0.0:
            dx, dy, dz = p[0] - S[i, 0], p[1] - S[i, 1], p[2] - S[i, 2]
            r = math.sqrt(dx * dx + dy * dy + dz * dz)
            F[k, 0] -= T * dx / r
            F[k, 1] -= T * dy / r
            F[k, 2] -= T * dz / r


@njit
def kinetic_energy(B: Any, y: Any) -> float:
    """m |v|^2 / 2 + omega . I omega / 2 (J), relative to the support frame (with a fixed support:
    the body's kinetic energy)."""
    ox, oy, oz = y[10], y[11], y[12]
    lx, ly, lz = _sym(B, 1, ox, oy, oz)
    e: float = 0.5 * B[0] * (y[3] * y[3] + y[4] * y[4] + y[5] * y[5]) + 0.5 * (ox * lx + oy * ly + oz * lz)
    return e


@njit
def angular_momentum(B: Any, s12: Any, y: Any, out: Any) -> None:
    """out[0:3] = R I W, the angular momentum about the CoG (kg m^2/s) in support axes, W = omega +
    R^T w the absolute angular velocity; constant in an inertial frame when no torque acts."""
    R = state_rotation(y)
    wbx, wby, wbz = _rot_t(R, s12[3], s12[4], s12[5])
    lx, ly, lz = _sym(B, 1, y[10] + wbx, y[11] + wby, y[12] + wbz)
    Lx, Ly, Lz = _rot(R, lx, ly, lz)
    out[0] = Lx
    out[1] = Ly
    out[2] = Lz


def _plain_twins(*fns: Callable[..., Any]) -> dict[str, Callable[..., Any]]:
    """Each function's own Python code, bound to globals in which the functions it calls are the
    plain ones too (forces._plain_twins' pattern)."""
    scope = dict(globals())
    scope['_apparent'] = plain(_apparent)
    scope['law_tension'] = plain(law_tension)
    for fn in fns:
        py = plain(fn)
        scope[py.__name__] = types.FunctionType(py.__code__, scope, py.__name__, py.__defaults__, py.__closure__)
    return {plain(fn).__name__: scope[plain(fn).__name__] for fn in fns}


#: The compiled functions as plain Python (the same code), by name.
plain_fns: dict[str, Callable[..., Any]] = _plain_twins(
    rotation, state_rotation, _rot, _rot_t, _sym, renormalise, body_rhs, _point_state, _point_accel, lifting_point,
    lifting_points,
    point_accel, string_row, inverse_mass_rows, add_point_force, apply_string_impulses, anchored_strings,
    anchored_law_forces, kinetic_energy, angular_momentum)


# ---------------------------------------------------------------------------- the body's spec

def _finite(v: object) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _vec3(key: str, v: object, unit: str = 'm') -> Vec3:
    try:
        out = tuple(float(c) for c in v)  # type: ignore[attr-defined]
    except (TypeError, ValueError):
        raise ConfigError(key, v, f'three finite components in {unit}') from None
    if len(out) != 3 or not all(math.isfinite(c) for c in out) or isinstance(v, (str, bytes)):
        raise ConfigError(key, v, f'three finite components in {unit}')
    return (out[0], out[1], out[2])


@dataclass(frozen=True)
class LiftingPoint:
    """A named point of the body where a sling ends (body frame, from the body's reference point)."""

    name: str
    position_m: Vec3

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name or not self.name.isprintable():
            raise ConfigError('body.lifting_points.name', self.name, 'a non-empty printable name')
        object.__setattr__(self, 'position_m', _vec3(f'body.lifting_points.{self.name}.position_m', self.position_m))


@dataclass(frozen=True)
class BoxShape:
    """The body drawn (and its preset inertia computed) as a box centred on the body frame."""

    length_m: float  # along x
    width_m: float   # along y
    height_m: float  # along z


@dataclass(frozen=True)
class CylinderShape:
    """The body drawn (and its preset inertia computed) as a cylinder centred on the body frame."""

    radius_m: float
    length_m: float
    axis: str  # 'x', 'y' or 'z'


@dataclass(frozen=True)
class BodySpec:
    """A rigid body: mass, CoG (body frame), inertia tensor about the CoG (body axes, kg m^2,
    symmetric positive definite, principal moments obeying the triangle inequalities) and its
    lifting points (body frame).  ``shape`` only says how to draw it.  Frozen and validated."""

    mass_kg: float
    inertia_kgm2: Mat3
    cog_m: Vec3 = (0.0, 0.0, 0.0)
    lifting_points: tuple[LiftingPoint, ...] = ()
    shape: BoxShape | CylinderShape | None = None
    #: Lever arms r_k = p_k - cog (body axes, m), float64[n, 3], read-only.
    arms_m: np.ndarray = field(init=False, repr=False, compare=False)
    #: The packed body m | I | I^-1 (float64[BODY_SIZE], read-only).
    packed: np.ndarray = field(init=False, repr=False, compare=False)
    #: Principal moments (kg m^2), ascending.
    principal_moments_kgm2: Vec3 = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        m = self.mass_kg
        if not (_finite(m) and m > 0.0):
            raise ConfigError('body.mass_kg', m, 'a finite mass > 0 in kg')
        I = _inertia(self.inertia_kgm2)
        object.__setattr__(self, 'inertia_kgm2', tuple(tuple(float(c) for c in row) for row in I))
        object.__setattr__(self, 'cog_m', _vec3('body.cog_m', self.cog_m))
        pts = tuple(self.lifting_points)
        names = set()
        for k, p in enumerate(pts):
            if not isinstance(p, LiftingPoint):
                raise ConfigError(f'body.lifting_points[{k}]', p, 'a LiftingPoint(name, position_m)')
            if p.name in names:
                raise ConfigError(f'body.lifting_points[{k}].name', p.name, 'a name not used by another lifting point')
            names.add(p.name)
        object.__setattr__(self, 'lifting_points', pts)
        arms = np.array([[p.position_m[i] - self.cog_m[i] for i in range(3)] for p in pts],
                        dtype=np.float64).reshape(len(pts), 3)
        arms.setflags(write=False)
        object.__setattr__(self, 'arms_m', arms)
        packed = np.concatenate(([float(m)], I.ravel(), np.linalg.inv(I).ravel()))
        packed.setflags(write=False)
        object.__setattr__(self, 'packed', packed)
        ev = np.linalg.eigvalsh(I)
        object.__setattr__(self, 'principal_moments_kgm2', (float(ev[0]), float(ev[1]), float(ev[2])))

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.lifting_points)

    def point_index(self, name: str) -> int:
        """The index of lifting point ``name`` (ConfigError when there is none)."""
        for k, p in enumerate(self.lifting_points):
            if p.name == name:
                return k
        raise ConfigError('lifting point', name, f'one of {list(self.names)}')

    def with_points(self, points: Sequence[LiftingPoint] | Mapping[str, Sequence[float]]) -> BodySpec:
        """The same body with these lifting points."""
        return BodySpec(self.mass_kg, self.inertia_kgm2, self.cog_m, _points(points), self.shape)


def _inertia(value: object) -> np.ndarray:
    key = 'body.inertia_kgm2'
    expected = ('a 3x3 symmetric positive definite tensor about the CoG in kg m^2 whose principal moments '
                'obey the triangle inequalities (I1 + I2 >= I3)')
    try:
        I = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ConfigError(key, value, expected) from None
    if I.shape != (3, 3) or not np.all(np.isfinite(I)):
        raise ConfigError(key, value, expected)
    scale = float(np.max(np.abs(I)))
    if scale == 0.0 or float(np.max(np.abs(I - I.T))) > INERTIA_RTOL * scale:
        raise ConfigError(key, value, expected + ' (it is not symmetric)' if scale else expected)
    I = 0.5 * (I + I.T)
    ev = np.linalg.eigvalsh(I)
    if ev[0] <= INERTIA_RTOL * ev[2]:
        raise ConfigError(key, value, expected + f' (principal moments {ev.tolist()}: not positive definite)')
    if ev[0] + ev[1] < ev[2] * (1.0 - INERTIA_RTOL):
        raise ConfigError(key, value, expected + f' (principal moments {ev.tolist()}: {ev[0]} + {ev[1]} < {ev[2]})')
    return I


def _points(points: Sequence[LiftingPoint] | Mapping[str, Sequence[float]]) -> tuple[LiftingPoint, ...]:
    if isinstance(points, Mapping):
        return tuple(LiftingPoint(str(n), _vec3(f'body.lifting_points.{n}.position_m', p)) for n, p in points.items())
    return tuple(points)


def _positive(key: str, v: object, unit: str) -> float:
    if not (_finite(v) and float(v) > 0.0):  # type: ignore[arg-type]
        raise ConfigError(key, v, f'a finite value > 0 in {unit}')
    return float(v)  # type: ignore[arg-type]


def box(length_m: float, width_m: float, height_m: float, mass_kg: float,
        lifting_points: Sequence[LiftingPoint] | Mapping[str, Sequence[float]] = ()) -> BodySpec:
    """A uniform box centred on the body frame (length along x, width y, height z): CoG at the
    centre, I = m/12 diag(w^2 + h^2, l^2 + h^2, l^2 + w^2)."""
    a = _positive('body.box.length_m', length_m, 'm')
    b = _positive('body.box.width_m', width_m, 'm')
    c = _positive('body.box.height_m', height_m, 'm')
    m = _positive('body.mass_kg', mass_kg, 'kg')
    k = m / 12.0
    I = ((k * (b * b + c * c), 0.0, 0.0), (0.0, k * (a * a + c * c), 0.0), (0.0, 0.0, k * (a * a + b * b)))
    return BodySpec(m, I, (0.0, 0.0, 0.0), _points(lifting_points), BoxShape(a, b, c))


def cylinder(radius_m: float, length_m: float, axis: str, mass_kg: float,
             lifting_points: Sequence[LiftingPoint] | Mapping[str, Sequence[float]] = ()) -> BodySpec:
    """A uniform solid cylinder centred on the body frame, its axis along 'x', 'y' or 'z': about
    the axis m r^2 / 2, across it m (3 r^2 + l^2) / 12."""
    r = _positive('body.cylinder.radius_m', radius_m, 'm')
    length = _positive('body.cylinder.length_m', length_m, 'm')
    m = _positive('body.mass_kg', mass_kg, 'kg')
    if axis not in ('x', 'y', 'z'):
        raise ConfigError('body.cylinder.axis', axis, "'x', 'y' or 'z'")
    along = 0.5 * m * r * r
    across = m * (3.0 * r * r + length * length) / 12.0
    d = [across, across, across]
    d['xyz'.index(axis)] = along
    I = ((d[0], 0.0, 0.0), (0.0, d[1], 0.0), (0.0, 0.0, d[2]))
    return BodySpec(m, I, (0.0, 0.0, 0.0), _points(lifting_points), CylinderShape(r, length, axis))


# ---------------------------------------------------------------------------- Python helpers

def body_state(position_m: Sequence[float], quaternion: Sequence[float] = (1.0, 0.0, 0.0, 0.0),
               velocity_mps: Sequence[float] = (0.0, 0.0, 0.0),
               angular_velocity_rps: Sequence[float] = (0.0, 0.0, 0.0)) -> np.ndarray:
    """The state vector x | v | q | omega (q scalar first, normalised here; omega relative to the
    support frame in body axes)."""
    q = np.array(quaternion, dtype=np.float64)
    if q.shape != (4,) or not np.all(np.isfinite(q)) or not float(np.dot(q, q)) > 0.0:
        raise ConfigError('body.quaternion', quaternion, 'four finite components (w, x, y, z), not all zero')
    x = _vec3('body.position_m', position_m)
    v = _vec3('body.velocity_mps', velocity_mps, 'm/s')
    w = _vec3('body.angular_velocity_rps', angular_velocity_rps, 'rad/s')
    return np.concatenate((x, v, q / math.sqrt(float(np.dot(q, q))), w))


def support_row(state: kinematics.SupportState) -> np.ndarray:
    """A SupportState as the 12 numbers a0 | w | dw | gravity the compiled functions take."""
    return np.array((*state.linear_accel_mps2, *state.angular_velocity_rps, *state.angular_accel_rps2,
                     *state.gravity_mps2), dtype=np.float64)


def derivative(spec: BodySpec, support: kinematics.SupportState, y: Sequence[float],
               forces_n: Sequence[Sequence[float]] | None = None) -> np.ndarray:
    """dy/dt (:func:`body_rhs`, plain Python) for forces ``forces_n[k]`` (support axes, N) at the
    lifting points (none: no force)."""
    n = len(spec.lifting_points)
    F = np.zeros((n, 3)) if forces_n is None else np.array(forces_n, dtype=np.float64).reshape(n, 3)
    out = np.empty(N_BODY_STATE)
    plain_fns['body_rhs'](spec.packed, spec.arms_m, support_row(support), np.asarray(y, dtype=np.float64), F, out)
    return out


def rotation_matrix(q: Sequence[float] | np.ndarray) -> np.ndarray:
    """R(q / |q|) as a 3x3 array (body axes -> support axes)."""
    return np.array(plain_fns['rotation'](float(q[0]), float(q[1]), float(q[2]), float(q[3]))).reshape(3, 3)


def angular_velocity_support_rps(y: Sequence[float]) -> Vec3:
    """The body's angular velocity relative to the support frame in support axes, R omega (rad/s):
    what mass/twist carries (dR/dt R^T = [R omega]x)."""
    w = rotation_matrix(y[6:10]) @ np.asarray(y[10:13], dtype=np.float64)
    return (float(w[0]), float(w[1]), float(w[2]))


def ros_quaternion(y: Sequence[float]) -> tuple[float, float, float, float]:
    """The attitude as geometry_msgs/Quaternion's (x, y, z, w), normalised."""
    q = np.asarray(y[6:10], dtype=np.float64)
    q = q / math.sqrt(float(q @ q))
    return (float(q[1]), float(q[2]), float(q[3]), float(q[0]))


def attitude_change_rpy(q_rest: Sequence[float], q: Sequence[float]) -> Vec3:
    """(roll, pitch, yaw) in rad of the attitude q relative to the rest attitude q_rest: the
    rotation R_rest^T R(q) (from the rest attitude to the present one, in the body's rest axes) as
    REP-103's fixed-axis roll about x, pitch about y, yaw about z (R = Rz(yaw) Ry(pitch) Rx(roll));
    pitch in [-pi/2, pi/2].  The body's tilt for the alerts is (roll, pitch)."""
    R = rotation_matrix(q_rest).T @ rotation_matrix(q)
    roll = math.atan2(R[2, 1], R[2, 2])
    pitch = math.asin(max(-1.0, min(1.0, -R[2, 0])))
    yaw = math.atan2(R[1, 0], R[0, 0])
    return (roll, pitch, yaw)


def tilt_rad(q_rest: Sequence[float], q: Sequence[float]) -> float:
    """The angle (rad) between the body's z axis now and at rest, in [0, pi]: its total tilt from
    the rest attitude, whatever the yaw."""
    R = rotation_matrix(q_rest).T @ rotation_matrix(q)
    # the z axis now in the rest frame, (R[0, 2], R[1, 2], R[2, 2]): its angle to the rest z axis as atan2 of
    # the sine and the cosine, exact to rounding at any angle (acos of the cosine alone resolves only
    # ~sqrt(2 eps) = 1.5e-8 rad near 0 and pi)
    return math.atan2(math.hypot(float(R[0, 2]), float(R[1, 2])), float(R[2, 2]))


def _warm_up() -> None:
    spec = box(2.0, 1.0, 0.5, 100.0, {'a': (1.0, 0.5, 0.25), 'b': (-1.0, -0.5, 0.25)})
    B, arms = spec.packed, spec.arms_m
    s12 = support_row(kinematics.SupportState())
    y = body_state((0.0, 0.0, -1.0), (1.0, 0.1, 0.0, 0.0), (0.1, 0.0, 0.0), (0.0, 0.2, 0.0))
    out = np.empty(N_BODY_STATE)
    F = np.ones((2, 3))
    body_rhs(B, arms, s12, y, F, out)
    ps = np.empty((2, 6))
    lifting_point(arms, 0, y, ps[0])
    lifting_points(arms, y, ps[:, 0:3], ps[:, 3:6])
    point_accel(arms, 0, y, out, ps[1])
    string_row(arms, 0, y, np.array([0.0, 0.0, 1.0]), ps[1])
    pts = np.array([0, 1], dtype=np.int64)
    N, C, G, dist, b = np.empty((2, 3)), np.empty((2, 3)), np.empty((2, 2)), np.empty(2), np.empty(2)
    anchors = np.array([[1.0, 0.5, 1.0], [-1.0, -0.5, 1.0]])
    anchored_strings(B, arms, y, out, anchors, pts, 2, N, dist, C, G, b)
    add_point_force(B, arms, y, 0, 1.0, 0.0, 0.0, out)
    apply_string_impulses(B, arms, y.copy(), pts, N, b, 2)
    kinetic_energy(B, y)
    angular_momentum(B, s12, y, ps[1])
    renormalise(y)


jit.on_warm_up('body', _warm_up)
