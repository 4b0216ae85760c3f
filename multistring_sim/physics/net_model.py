"""The rigging network as a model of the compiled segment loop (``kernel.segment_loop``).

The network of ``network.py`` (free nodes joined by unilateral strings, anchors fixed in the
support frame) packed into arrays per docs/DESIGN.md, "Rigging network":

* the node table ``NT`` int64[P, 4]: ``[kind, state offset, velocity offset, mass row]`` --
  :data:`NODE_POINT` (state ``x | v``, 6 floats; 3 generalised velocities) or :data:`NODE_BODY`
  (``body.py``'s state ``x | v | q | omega``, 13 floats; 6 generalised velocities ``v, omega``);
  the state ``y`` is the nodes' states one after the other, the load (node 0) first;
* the mass rows ``MS`` float64[P, body.BODY_SIZE]: a point's ``[m, 0 ...]``, a body's packed
  ``m | I | I^-1`` (``BodySpec.packed``); the lever arms of every body's lifting points, one
  array ``ARMS`` (a string's end names its row);
* the string rows ``SR`` float64[N, :data:`N_SCOLS`]: ``[upper node, upper lifting point, lower
  node, lower lifting point | anchor x y z | L k c L' L'']`` (upper node -1: the anchor; lifting
  point -1: a point node), a law code per string (``forces.LAW_RIGID``, ``LAW_ELASTIC``); a string
  wound on a winch has one more row below the N rows, its stretch's quadratic (``forces.Q_*``:
  t0, L0, v0, a, EA, 2 zeta sqrt(m_b), the string's index), from which every evaluation writes
  its L(t), L', L'' (and k = EA / L, c = 2 zeta sqrt(k m_b) elastic) into its row.

The right-hand side (:func:`net_rhs`): every node's free motion under the support frame's
apparent acceleration at its own position (``kinematics.apparent_accel`` for a point,
``body.body_rhs`` for a body: gravity, the frame's Euler, Coriolis and centrifugal terms, the
gyroscopic term), then the taut strings' forces: a string with a force law pulls its ends
together with ``max(0, k e + c de/dt)``, ``e = r - L``, ``de/dt = n . w - L'`` (w the relative
velocity of its ends); the rigid taut strings take the rest as constraint forces, the
minimum-norm solve of ``G T = b`` over the node blocks (``G = J M^-1 J^T``: ``n_i . n_j / m``
per shared point, ``+ c_i . I^-1 c_j`` per shared body, ``c = r x R^T n`` the lever arm's row of
``body.string_row``; ``b_i = n_i . (a_b - a_a) + (|w_i|^2 - (n_i . w_i)^2) / r_i - L''_i`` under
the free accelerations), as ``forces.accel_into`` does for the point load and ``network.py``'s
``_accel`` in numpy.  Guards: a slack string's gap ``r - L`` (elastic, once stretched,
``min(gap, T / k)``), a taut one's tension (rigid: per unit mass of its lower end, m/s^2;
elastic: the unclipped law, N); the peaks: the taut strings' tensions and, with a force law, the
maxima of T (dT/dt through zero).  The kernel's loop does the stepping, crossings and location
(:func:`run_network_segment`); impacts and mode changes stay in ``network.py``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from . import body as bodies
from .body import _rot, _rot_t, _sym, rotation
from .forces import LAW_ELASTIC_WOUND, LAW_RIGID, wound_values
from .hydro import node_free, node_guards
from .jit import njit, njit_inline, on_warm_up
from .kernel import (
    REST_SPEED2,
    dense_guard_of,
    dense_peak_of,
    segment_loop,
    work_arrays,
)
from .kinematics import STATE_SIZE, apparent_accel, support_state

#: Node kinds of the node table.
NODE_POINT = 0
NODE_BODY = 1
#: A point with the water of physics/hydro.py (the load node): its mass row is ``[m, (m I + A)^-1 (9)]``,
#: the inverse block written by each evaluation (:func:`_water_free`), which replaces 1 / m in the
#: strings' pull, G and the impulses.
NODE_POINT_WATER = 2
#: Columns of the node table.
NT_KIND, NT_STATE, NT_VEL, NT_MASS = range(4)
#: State size and generalised velocities of each kind.
STATE_OF = {NODE_POINT: 6, NODE_BODY: bodies.N_BODY_STATE, NODE_POINT_WATER: 6}
VELOCITIES_OF = {NODE_POINT: 3, NODE_BODY: 6, NODE_POINT_WATER: 3}
#: Columns of a string row.
C_UP, C_UP_LP, C_LO, C_LO_LP, C_AX, C_AY, C_AZ, C_L, C_K, C_C, C_RATE, C_ACCEL = range(12)
N_SCOLS = 12
#: Columns of a string's geometry at the last evaluation (``GEO``): unit n (upper -> lower end),
#: distance r, relative velocity w of the lower end.
N_GEO = 7
#: The model tuple's entries (:func:`network_args`).
(A_NT, A_MS, A_ARMS, A_SR, A_LAW, A_ACTIVE, A_NA, A_TAUT, A_KIND, A_PARAMS, A_S12, A_T, A_DY, A_GEO, A_G, A_B,
 A_RIDX, A_CU, A_FLOOR, A_APP, A_HP, A_WSIDE, A_WFLOOR) = range(23)


def network_args(NT: np.ndarray, MS: np.ndarray, ARMS: np.ndarray, SR: np.ndarray, law: np.ndarray,
                 active: np.ndarray, na: int, taut: np.ndarray, kind: int, params: np.ndarray,
                 floors: np.ndarray, n_state: int, hp: np.ndarray | None = None, water_guards: int = 0,
                 ) -> tuple[Any, ...]:
    """The model tuple: node table, mass rows, lever arms, string rows (wound rows below), law
    codes, the taut set active[:na] (ascending) and its flags, the support motion's compiled form,
    then scratch (support state, tensions, derivative, string geometry, the rigid solve's G, b and
    indices, the body rows' c vectors), the guard floors float64[N, 2] (slack, taut), a 3-vector
    of scratch, then the load node's water (``hp`` of physics/hydro.py, empty without water) and its
    guards' event sides (int64) and floors, set by the caller before each segment."""
    n = max(len(law), 1)
    return (NT, MS, ARMS, SR, law, active, int(na), taut, int(kind), params, np.empty(STATE_SIZE), np.zeros(n),
            np.zeros(n_state), np.zeros((n, N_GEO)), np.zeros((n, n)), np.zeros(n), np.zeros(n, dtype=np.int64),
            np.zeros((n, 6)), floors, np.zeros(3), np.zeros(0) if hp is None else hp,
            np.zeros(max(water_guards, 1), dtype=np.int64), np.zeros(max(water_guards, 1)))


# ---------------------------------------------------------------------------- ends of a string

@njit_inline
def _end_state(NT: Any, ARMS: Any, y: Any, node: int, lp: int) -> tuple[float, float, float, float, float, float]:
    """Position and velocity (support frame) of a string's end on node ``node`` (lifting point
    ``lp`` of a body: ``x + R r``, ``v + R (omega x r)``, body._point_state's formula)."""
    so = NT[node, NT_STATE]
    if NT[node, NT_KIND] != NODE_BODY:
        return y[so], y[so + 1], y[so + 2], y[so + 3], y[so + 4], y[so + 5]
    R = rotation(y[so + 6], y[so + 7], y[so + 8], y[so + 9])
    rx, ry, rz = ARMS[lp, 0], ARMS[lp, 1], ARMS[lp, 2]
    px, py, pz = _rot(R, rx, ry, rz)
    ox, oy, oz = y[so + 10], y[so + 11], y[so + 12]
    ux, uy, uz = _rot(R, oy * rz - oz * ry, oz * rx - ox * rz, ox * ry - oy * rx)
    return y[so] + px, y[so + 1] + py, y[so + 2] + pz, y[so + 3] + ux, y[so + 4] + uy, y[so + 5] + uz


@njit_inline
def _end_accel(NT: Any, ARMS: Any, y: Any, dy: Any, node: int, lp: int) -> tuple[float, float, float]:
    """Acceleration (support frame) of a string's end under the derivative dy (body._point_accel's
    formula for a lifting point)."""
    so = NT[node, NT_STATE]
    if NT[node, NT_KIND] != NODE_BODY:
        return dy[so + 3], dy[so + 4], dy[so + 5]
    R = rotation(y[so + 6], y[so + 7], y[so + 8], y[so + 9])
    rx, ry, rz = ARMS[lp, 0], ARMS[lp, 1], ARMS[lp, 2]
    ox, oy, oz = y[so + 10], y[so + 11], y[so + 12]
    ex, ey, ez = dy[so + 10], dy[so + 11], dy[so + 12]
    cx, cy, cz = oy * rz - oz * ry, oz * rx - ox * rz, ox * ry - oy * rx
    ux = ey * rz - ez * ry + (oy * cz - oz * cy)
    uy = ez * rx - ex * rz + (oz * cx - ox * cz)
    uz = ex * ry - ey * rx + (ox * cy - oy * cx)
    ax, ay, az = _rot(R, ux, uy, uz)
    return dy[so + 3] + ax, dy[so + 4] + ay, dy[so + 5] + az


@njit_inline
def _lever_row(NT: Any, ARMS: Any, y: Any, node: int, lp: int, nx: float, ny: float, nz: float,
               ) -> tuple[float, float, float]:
    """c = r x R^T n: the rotational part of a body end's Jacobian row (body.string_row); 0 for a point."""
    if NT[node, NT_KIND] != NODE_BODY:
        return 0.0, 0.0, 0.0
    so = NT[node, NT_STATE]
    R = rotation(y[so + 6], y[so + 7], y[so + 8], y[so + 9])
    bx, by, bz = _rot_t(R, nx, ny, nz)
    rx, ry, rz = ARMS[lp, 0], ARMS[lp, 1], ARMS[lp, 2]
    return ry * bz - rz * by, rz * bx - rx * bz, rx * by - ry * bx


@njit_inline
def _push(NT: Any, MS: Any, ARMS: Any, y: Any, node: int, lp: int, fx: float, fy: float, fz: float,
          out: Any) -> None:
    """out += M^-1 J^T F for a force F (support axes) at the end (node, lp): F / m on the velocity
    rows, and I^-1 (r x R^T F) on a body's angular ones (body.add_point_force)."""
    so = NT[node, NT_STATE]
    row = MS[NT[node, NT_MASS]]
    if NT[node, NT_KIND] == NODE_POINT_WATER:
        for i in range(3):
            out[so + 3 + i] += row[1 + 3 * i] * fx + row[2 + 3 * i] * fy + row[3 + 3 * i] * fz
        return
    m = row[0]
    out[so + 3] += fx / m
    out[so + 4] += fy / m
    out[so + 5] += fz / m
    if NT[node, NT_KIND] == NODE_BODY:
        cx, cy, cz = _lever_row(NT, ARMS, y, node, lp, fx, fy, fz)
        jx, jy, jz = _sym(row, 10, cx, cy, cz)
        out[so + 10] += jx
        out[so + 11] += jy
        out[so + 12] += jz


@njit_inline
def _end_inertia(NT: Any, MS: Any, node: int, ax: float, ay: float, az: float, bx: float, by: float, bz: float,
                 ) -> float:
    """(c_a . I^-1 c_b) of a body node (the rotational part of a G entry); 0 for a point."""
    if NT[node, NT_KIND] != NODE_BODY:
        return 0.0
    jx, jy, jz = _sym(MS[NT[node, NT_MASS]], 10, ax, ay, az)
    return float(jx * bx + jy * by + jz * bz)


# ---------------------------------------------------------------------------- the model

@njit
def net_wound_rows(SR: Any, n: int, t: float) -> None:
    """The wound strings' L, k, c, L', L'' at t into their rows (``forces.wound_values`` of the
    stretch rows below the N string rows)."""
    for p in range(n, SR.shape[0]):
        q = SR[p]
        L, Ld, Ldd, k, c = wound_values(q, t)
        row = SR[int(q[6])]
        row[C_L] = L
        row[C_RATE] = Ld
        row[C_ACCEL] = Ldd
        if q[4] > 0.0:
            row[C_K] = k
            row[C_C] = c


@njit_inline
def _geometry(NT: Any, ARMS: Any, SR: Any, y: Any, GEO: Any, n: int) -> None:
    """Every string's unit n (upper -> lower end), distance r and relative velocity w into GEO."""
    for i in range(n):
        row = SR[i]
        lo = _end_state(NT, ARMS, y, int(row[C_LO]), int(row[C_LO_LP]))
        up_node = int(row[C_UP])
        if up_node >= 0:
            up = _end_state(NT, ARMS, y, up_node, int(row[C_UP_LP]))
        else:
            up = (row[C_AX], row[C_AY], row[C_AZ], 0.0, 0.0, 0.0)
        dx, dy, dz = lo[0] - up[0], lo[1] - up[1], lo[2] - up[2]
        r = math.sqrt(dx * dx + dy * dy + dz * dz)
        g = GEO[i]
        g[0] = dx / r
        g[1] = dy / r
        g[2] = dz / r
        g[3] = r
        g[4] = lo[3] - up[3]
        g[5] = lo[4] - up[4]
        g[6] = lo[5] - up[5]


@njit_inline
def _law_tension(law: Any, SR: Any, GEO: Any, i: int) -> float:
    """k e + c (n . w - L') of a string with a force law (unclipped, N); 0 for a rigid one."""
    if law[i] == LAW_RIGID:
        return 0.0
    row = SR[i]
    g = GEO[i]
    return float(row[C_K] * (g[3] - row[C_L]) + row[C_C] * (g[0] * g[4] + g[1] * g[5] + g[2] * g[6] - row[C_RATE]))


@njit_inline
def _apply_string(NT: Any, MS: Any, ARMS: Any, SR: Any, GEO: Any, y: Any, i: int, T: float, out: Any) -> None:
    """String i's tension T pulls its ends together: -T n on the lower end, +T n on a free upper end."""
    row = SR[i]
    g = GEO[i]
    fx, fy, fz = T * g[0], T * g[1], T * g[2]
    _push(NT, MS, ARMS, y, int(row[C_LO]), int(row[C_LO_LP]), -fx, -fy, -fz, out)
    up = int(row[C_UP])
    if up >= 0:
        _push(NT, MS, ARMS, y, up, int(row[C_UP_LP]), fx, fy, fz, out)


@njit_inline
def _free_motion(NT: Any, MS: Any, ARMS: Any, s12: Any, y: Any, out: Any, fa: Any) -> None:
    """Every node's derivative without the strings into out."""
    for p in range(NT.shape[0]):
        so = NT[p, NT_STATE]
        if NT[p, NT_KIND] != NODE_BODY:
            apparent_accel(s12, y[so:so + 3], y[so + 3:so + 6], fa)
            out[so] = y[so + 3]
            out[so + 1] = y[so + 4]
            out[so + 2] = y[so + 5]
            out[so + 3] = fa[0]
            out[so + 4] = fa[1]
            out[so + 5] = fa[2]
        else:
            bodies.body_rhs(MS[NT[p, NT_MASS]], ARMS[0:0], s12, y[so:so + 13], ARMS[0:0], out[so:so + 13])


@njit_inline
def _point_g(NT: Any, MS: Any, node: int, gp: Any, gq: Any, nn: float) -> float:
    """n_p . M^-1 n_q of the translational block of ``node``: (n_p . n_q) / m, or with the water
    n_p^T (m I + A)^-1 n_q."""
    row = MS[NT[node, NT_MASS]]
    if NT[node, NT_KIND] != NODE_POINT_WATER:
        return float(nn / row[0])
    s = 0.0
    for i in range(3):
        s += gp[i] * (row[1 + 3 * i] * gq[0] + row[2 + 3 * i] * gq[1] + row[3 + 3 * i] * gq[2])
    return s


@njit_inline
def _water_free(t: float, kind: int, params: Any, NT: Any, MS: Any, hp: Any, y: Any, out: Any, fa: Any) -> None:
    """The water point's free acceleration (hydro.node_free: buoyancy, added mass, slamming, drag, the
    frame's terms on the added mass) into out and its inverse mass block into its mass row."""
    for p in range(NT.shape[0]):
        if NT[p, NT_KIND] != NODE_POINT_WATER:
            continue
        so = NT[p, NT_STATE]
        row = MS[NT[p, NT_MASS]]
        for i in range(3):
            fa[i] = out[so + 3 + i]  # the apparent acceleration _free_motion wrote
        node_free(hp, kind, params, t, y[so:so + 3], y[so + 3:so + 6], row[0], fa, out[so + 3:so + 6], row[1:10])


@njit_inline
def _rigid_rows(NT: Any, ARMS: Any, SR: Any, y: Any, GEO: Any, ridx: Any, nr: int, out: Any, CU: Any,
                bv: Any) -> None:
    """The rigid taut strings' right-hand sides b (module doc) and their ends' lever rows into CU
    (upper end in CU[., 0:3], lower in CU[., 3:6])."""
    for p in range(nr):
        i = ridx[p]
        row = SR[i]
        g = GEO[i]
        nx, ny, nz = g[0], g[1], g[2]
        lo, lo_lp, up, up_lp = int(row[C_LO]), int(row[C_LO_LP]), int(row[C_UP]), int(row[C_UP_LP])
        ab = _end_accel(NT, ARMS, y, out, lo, lo_lp)
        ax, ay, az = ab[0], ab[1], ab[2]
        if up >= 0:
            aa = _end_accel(NT, ARMS, y, out, up, up_lp)
            ax, ay, az = ax - aa[0], ay - aa[1], az - aa[2]
            cu = _lever_row(NT, ARMS, y, up, up_lp, nx, ny, nz)
            CU[p, 0], CU[p, 1], CU[p, 2] = cu[0], cu[1], cu[2]
        cl = _lever_row(NT, ARMS, y, lo, lo_lp, nx, ny, nz)
        CU[p, 3], CU[p, 4], CU[p, 5] = cl[0], cl[1], cl[2]
        nw = nx * g[4] + ny * g[5] + nz * g[6]
        ww = g[4] * g[4] + g[5] * g[5] + g[6] * g[6]
        bv[p] = nx * ax + ny * ay + nz * az + (ww - nw * nw) / g[3] - row[C_ACCEL]


@njit_inline
def _rigid_g(NT: Any, MS: Any, SR: Any, GEO: Any, ridx: Any, nr: int, CU: Any, Gm: Any) -> None:
    """G = J M^-1 J^T of the rigid taut strings over the node blocks into Gm[:nr, :nr]."""
    for p in range(nr):
        rp = SR[ridx[p]]
        gp = GEO[ridx[p]]
        for q in range(p, nr):
            rq = SR[ridx[q]]
            gq = GEO[ridx[q]]
            nn = gp[0] * gq[0] + gp[1] * gq[1] + gp[2] * gq[2]
            s = 0.0
            # ends: (node, sign, c offset) -- lower +1 (CU[., 3:6]), upper -1 (CU[., 0:3])
            for ea in range(2):
                na_ = int(rp[C_LO]) if ea == 0 else int(rp[C_UP])
                if na_ < 0:
                    continue
                sa = 1.0 if ea == 0 else -1.0
                oa = 3 if ea == 0 else 0
                for eb in range(2):
                    nb_ = int(rq[C_LO]) if eb == 0 else int(rq[C_UP])
                    if nb_ != na_:
                        continue
                    sb = 1.0 if eb == 0 else -1.0
                    ob = 3 if eb == 0 else 0
                    s += sa * sb * (_point_g(NT, MS, na_, gp, gq, nn)
                                    + _end_inertia(NT, MS, na_, CU[p, oa], CU[p, oa + 1], CU[p, oa + 2],
                                                   CU[q, ob], CU[q, ob + 1], CU[q, ob + 2]))
            Gm[p, q] = s
            Gm[q, p] = s


@njit_inline
def _rigid_forces(NT: Any, MS: Any, ARMS: Any, SR: Any, law: Any, active: Any, na: int, y: Any, GEO: Any,
                  Gm: Any, bv: Any, ridx: Any, CU: Any, T: Any, out: Any) -> None:
    """The rigid taut strings' tensions, the minimum-norm solve of G T = b (module doc), into T and
    their forces into out (which holds the derivative under every other force)."""
    nr = 0
    for k in range(na):
        i = active[k]
        if law[i] == LAW_RIGID:
            ridx[nr] = i
            nr += 1
    if nr == 0:
        return
    _rigid_rows(NT, ARMS, SR, y, GEO, ridx, nr, out, CU, bv)
    _rigid_g(NT, MS, SR, GEO, ridx, nr, CU, Gm)
    sol = np.linalg.lstsq(Gm[:nr, :nr], bv[:nr], rcond=1e-12)[0]
    for p in range(nr):
        i = ridx[p]
        T[i] = sol[p]
        _apply_string(NT, MS, ARMS, SR, GEO, y, i, sol[p], out)


@njit
def net_rhs(t: float, y: Any, args: Any, out: Any) -> None:
    """dy/dt of the network in the mode of ``args`` (:func:`network_args`); the tensions (N:
    clipped for a force law, the solve's for a rigid string) and the derivative stay in args."""
    (NT, MS, ARMS, SR, law, active, na, _, kind, params, s12, T, dyb, GEO, Gm, bv, ridx, CU, _, fa) = args[:20]
    n = law.shape[0]
    if SR.shape[0] > n:
        net_wound_rows(SR, n, t)
    support_state(kind, params, t, s12)
    _free_motion(NT, MS, ARMS, s12, y, out, fa)
    hp = args[A_HP]
    if hp.size > 0:
        _water_free(t, kind, params, NT, MS, hp, y, out, fa)
    _geometry(NT, ARMS, SR, y, GEO, n)
    for i in range(n):
        T[i] = 0.0
    for k in range(na):
        i = active[k]
        if law[i] != LAW_RIGID:
            # the mode's smooth field: unclipped, so that a step across the slack event (where the law
            # falls through 0 and the segment ends) stays smooth and its dense output exact; T >= 0 reported
            Tk = _law_tension(law, SR, GEO, i)
            T[i] = max(Tk, 0.0)
            _apply_string(NT, MS, ARMS, SR, GEO, y, i, Tk, out)
    _rigid_forces(NT, MS, ARMS, SR, law, active, na, y, GEO, Gm, bv, ridx, CU, T, out)
    for i in range(y.size):
        dyb[i] = out[i]


@njit
def net_guards_given(args: Any, t: float, y: Any, out: Any) -> None:
    """Every string's guard at the state of the last evaluation (module doc), then the water's
    (hydro.node_guards of the water point: its bottom's and top's clearance, the table rows)."""
    NT, MS, _, SR, law, _, _, taut, kind, params, _, T, _, GEO = args[:14]
    hp = args[A_HP]
    if hp.size > 0:
        for p in range(NT.shape[0]):
            if NT[p, NT_KIND] == NODE_POINT_WATER:
                so = NT[p, NT_STATE]
                node_guards(hp, kind, params, t, y[so:so + 3], out[law.shape[0]:])
    for i in range(law.shape[0]):
        if taut[i]:
            if law[i] == LAW_RIGID:
                out[i] = T[i] / MS[NT[int(SR[i, C_LO]), NT_MASS], 0]
            else:
                out[i] = _law_tension(law, SR, GEO, i)
        else:
            e = GEO[i, 3] - SR[i, C_L]
            if law[i] == LAW_RIGID or e <= 0.0:
                out[i] = e
            else:
                out[i] = min(e, _law_tension(law, SR, GEO, i) / SR[i, C_K])


@njit
def net_guards_at(t: float, y: Any, args: Any, out: Any) -> None:
    """Every string's guard at (t, y), the state evaluated afresh."""
    net_rhs(t, y, args, args[A_DY])
    net_guards_given(args, t, y, out)


@njit_inline
def net_guard_setup(args: Any, sides: Any, floor: Any) -> int:
    """Each string's event side (taut: -1) and floor (network.py's: FLOOR[i] = (slack, taut))."""
    taut, FL = args[A_TAUT], args[A_FLOOR]
    n: int = args[A_LAW].shape[0]
    for j in range(n):
        sides[j] = -1 if taut[j] else 1
        floor[j] = FL[j, 1] if taut[j] else FL[j, 0]
    hp = args[A_HP]
    if hp.size == 0:
        return n
    nw = int(hp[1])
    WS, WF = args[A_WSIDE], args[A_WFLOOR]
    for j in range(nw):
        sides[n + j] = WS[j]
        floor[n + j] = WF[j]
    return n + nw


@njit_inline
def net_tensions(args: Any, y: Any, out: Any) -> None:
    active, na, T = args[A_ACTIVE], args[A_NA], args[A_T]
    for k in range(na):
        out[k] = T[active[k]]


@njit_inline
def net_peak_rates(args: Any, y: Any, out: Any) -> None:
    """dT/dt of each taut string with a force law (forces.law_tension_rate's formula over the
    ends' accelerations of the last evaluation); 0 for a rigid one."""
    NT, _, ARMS, SR, law, active, na = args[:7]
    dy, GEO = args[A_DY], args[A_GEO]
    for k in range(na):
        i = active[k]
        if law[i] == LAW_RIGID:
            out[k] = 0.0
            continue
        row = SR[i]
        g = GEO[i]
        ab = _end_accel(NT, ARMS, y, dy, int(row[C_LO]), int(row[C_LO_LP]))
        ax, ay, az = ab[0], ab[1], ab[2]
        up = int(row[C_UP])
        if up >= 0:
            aa = _end_accel(NT, ARMS, y, dy, up, int(row[C_UP_LP]))
            ax, ay, az = ax - aa[0], ay - aa[1], az - aa[2]
        nw = g[0] * g[4] + g[1] * g[5] + g[2] * g[6]
        ww = g[4] * g[4] + g[5] * g[5] + g[6] * g[6]
        e_dot = nw - row[C_RATE]
        e_ddot = g[0] * ax + g[1] * ay + g[2] * az + (ww - nw * nw) / g[3] - row[C_ACCEL]
        rate = row[C_K] * e_dot + row[C_C] * e_ddot
        if law[i] == LAW_ELASTIC_WOUND and row[C_RATE] != 0.0:
            q = row[C_RATE] / row[C_L]
            rate -= q * (row[C_K] * (g[3] - row[C_L]) + 0.5 * row[C_C] * e_dot)
        out[k] = rate


@njit_inline
def net_n_peaks(args: Any) -> int:
    return int(args[A_NA])


@njit_inline
def net_peak_index(args: Any, k: int) -> int:
    return int(args[A_ACTIVE][k])


@njit_inline
def net_moving(args: Any, y: Any) -> bool:
    """Any node faster than the rest floor (a body: |v|^2 + |omega|^2)."""
    NT = args[A_NT]
    for p in range(NT.shape[0]):
        so = NT[p, NT_STATE]
        s = y[so + 3] * y[so + 3] + y[so + 4] * y[so + 4] + y[so + 5] * y[so + 5]
        if NT[p, NT_KIND] == NODE_BODY:
            s += y[so + 10] * y[so + 10] + y[so + 11] * y[so + 11] + y[so + 12] * y[so + 12]
        if s > REST_SPEED2:
            return True
    return False


@njit_inline
def net_on_accept(args: Any, y: Any, f: Any) -> None:
    """Each body's quaternion renormalised at the step end (body.renormalise), its derivative's
    q part with it (dq/dt is linear in q: exact)."""
    NT = args[A_NT]
    for p in range(NT.shape[0]):
        if NT[p, NT_KIND] == NODE_BODY:
            so = NT[p, NT_STATE]
            nq = math.sqrt(y[so + 6] * y[so + 6] + y[so + 7] * y[so + 7] + y[so + 8] * y[so + 8]
                           + y[so + 9] * y[so + 9])
            for j in range(6, 10):
                y[so + j] /= nq
                f[so + j] /= nq


@njit
def net_dense_guard(t: float, hargs: Any) -> float:
    return dense_guard_of(net_guards_at, t, hargs)


@njit
def net_dense_peak(t: float, hargs: Any) -> float:
    return dense_peak_of(net_guards_at, net_peak_rates, t, hargs)


@njit
def run_network_segment(args: Any, t0: float, y: Any, t_stop: float, h0: float, max_step: float, rtol: float,
                        atol: float, evals_left: int, work: Any, peaks: Any, guard_dt: float = math.inf,
                        ) -> tuple[int, float, float, int, int, float, bool]:
    """The network's segment (``kernel.segment_loop`` over :func:`network_args`' model, ``guard_dt``
    its guard interval, inf: none); returns as ``kernel.run_segment``."""
    return segment_loop(net_rhs, net_guards_at, net_guards_given, net_dense_guard, net_dense_peak, net_guard_setup,
                        net_tensions, net_peak_rates, net_n_peaks, net_peak_index, net_moving, net_on_accept, args,
                        t0, y, t_stop, h0, max_step, rtol, atol, evals_left, work, peaks, guard_dt)


# ---------------------------------------------------------------------------- packing (Python)

class NetworkKernel:
    """A network packed once for the compiled model (module doc): the node table and mass rows,
    the string rows (the wound strings' stretch rows below), the guard floors, the work arrays;
    :meth:`mode` gives the model tuple of a taut set under a motion's compiled form."""

    def __init__(self, kinds: list[int], mass_rows: list[np.ndarray], arms: np.ndarray, ends: np.ndarray,
                 anchors: np.ndarray, lengths: np.ndarray, k: np.ndarray, c: np.ndarray, law: np.ndarray,
                 wound: tuple[int, ...], wound_ea_cz: list[tuple[float, float]], floors: np.ndarray,
                 hp: np.ndarray | None = None) -> None:
        P = len(kinds)
        NT = np.zeros((P, 4), dtype=np.int64)
        so = uo = 0
        for p, kd in enumerate(kinds):
            NT[p] = (kd, so, uo, p)
            so += STATE_OF[kd]
            uo += VELOCITIES_OF[kd]
        self.NT = NT
        self.n_state = so
        MS = np.zeros((P, bodies.BODY_SIZE))
        for p, row in enumerate(mass_rows):
            MS[p, :len(row)] = row
        self.MS = MS
        self.ARMS = np.ascontiguousarray(arms, dtype=np.float64).reshape(-1, 3) if len(arms) else np.zeros((1, 3))
        n = len(lengths)
        self.n = n
        SR = np.zeros((n + len(wound), N_SCOLS))
        SR[:n, C_UP:C_LO_LP + 1] = ends
        SR[:n, C_AX:C_AZ + 1] = anchors
        SR[:n, C_L] = lengths
        SR[:n, C_K] = k
        SR[:n, C_C] = c
        for p, (i, (ea, cz)) in enumerate(zip(wound, wound_ea_cz, strict=True)):
            SR[n + p, 4] = ea
            SR[n + p, 5] = cz
            SR[n + p, 6] = i
        self.SR = SR
        self.law = np.ascontiguousarray(law, dtype=np.int64)
        self.active = np.zeros(max(n, 1), dtype=np.int64)
        self.taut = np.zeros(max(n, 1), dtype=np.int64)
        self.floors = np.ascontiguousarray(floors, dtype=np.float64)
        #: The load node's water (hydro's node parameters) and its guards' count (after the strings').
        self.hp = hp
        self.water_guards = 0 if hp is None else int(hp[1])
        self.work = work_arrays(n + self.water_guards, self.n_state)
        self.peaks = np.zeros(max(n, 1))
        self.y = np.zeros(self.n_state)
        self._base = network_args(NT, MS, self.ARMS, SR, self.law, self.active, 0, self.taut, 0, np.zeros(1),
                                  self.floors, self.n_state, hp, self.water_guards)
        self._key: tuple[tuple[int, ...], int, int] | None = None
        self._args = self._base

    def set_water_sides(self, sides: list[int], floors: list[float]) -> None:
        """The water guards' event sides (+1: rises through 0, -1: falls) and floors for the next segment."""
        b = self._base
        for j, (s, f) in enumerate(zip(sides, floors, strict=True)):
            b[A_WSIDE][j] = s
            b[A_WFLOOR][j] = f

    def set_wound(self, quads: list[tuple[float, float, float, float]]) -> None:
        """The wound strings' stretch (t0, L0, v0, a) of each, in ``wound`` order."""
        for p, q in enumerate(quads):
            self.SR[self.n + p, 0:4] = q

    def mode(self, active: tuple[int, ...], form: tuple[int, np.ndarray]) -> tuple[Any, ...]:
        """The model tuple of taut set ``active`` under the motion's compiled form."""
        kind, params = form
        if not params.flags.writeable:
            params = params.copy()
        key = (active, kind, id(params))
        if key != self._key:
            self.taut.fill(0)
            for j, i in enumerate(active):
                self.active[j] = i
                self.taut[i] = 1
            b = self._base
            self._args = (*b[:A_NA], len(active), b[A_TAUT], int(kind), params, *b[A_S12:])
            self._key = key
        return self._args

    def evaluate(self, t: float, y: np.ndarray, args: tuple[Any, ...]) -> tuple[np.ndarray, np.ndarray]:
        """The derivative and every string's tension at (t, y) (compiled rhs; for tests and Python)."""
        out = np.empty(self.n_state)
        net_rhs(t, y, args, out)
        return out, args[A_T][:self.n].copy()


def _warm_up() -> None:
    """Compile (or load) the network's segment: a hook on rigid strings and one on elastic strings."""
    from .geometry import hook
    from .kinematics import FixedSupport
    from .model import ElasticStrings, RigidStrings, Scenario
    from .network import NetworkSimulation
    for law in (RigidStrings(0.0), ElasticStrings(1e6, 0.02)):
        sim = NetworkSimulation(Scenario(hook(2.0, 5.0, [1.0, 1.0]), 20.0, law), FixedSupport(),
                                stepper='kernel')
        sim.set_points_state({'load': ((0.1, 0.0, -3.0), (0.2, 0.0, 0.3))})
        sim.advance_to(0.05)


on_warm_up('network', _warm_up)
