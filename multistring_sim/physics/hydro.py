"""Water at a point and the hydrodynamic force on a load crossing the surface, as compiled laws.

Two groups of pure compiled functions (``@njit`` from :mod:`.jit`: numba when it is there, the
same code as plain Python otherwise), written in the shape the kernel's force laws take -- flat
float64 arrays in, flat arrays out, no Python objects -- so that plugging them into the kernel
is a matter of calling them (the recipe is at the end of this docstring).

Water (linear Airy waves, finite or infinite depth)
---------------------------------------------------

Frame: the seakeeping frame of :mod:`multistring_sim.motion.vessel` (earth-fixed in orientation,
origin at the vessel's motion reference point's mean position, x forward, y left, z up).  The
still-water level is the plane ``z = swl_z`` (``swl_z = -(height of the MRP above the still
water)``); below, ``zeta = z - swl_z`` is the height above still water.  Component j of the sea
(amplitude a_j, frequency w_j, phase eps_j, travelling to the direction beta_j measured from x
towards y, wavenumber k_j) has the phase

    theta_j = w_j t + eps_j - k_j (x cos beta_j + y sin beta_j)

so at the origin it is the realisation's ``a_j cos(w_j t + eps_j)`` -- the wave elevation the
vessel's RAOs are referred to (:mod:`multistring_sim.motion.rao`): the wave that heaves the
vessel is the wave at the load.  The linear (Airy) solution, summed over j (DNV-RP-C205's
linear-wave table in its section 3.2; Faltinsen, *Sea Loads on Ships and Offshore Structures*
(1990), Table 2.1):

    eta       =  a cos theta                               free-surface elevation
    u_h       =  a w F_c(zeta) cos theta                   horizontal velocity, along beta
    w         = -a w F_s(zeta) sin theta                   vertical velocity
    du_h/dt   = -a w^2 F_c(zeta) sin theta
    dw/dt     = -a w^2 F_s(zeta) cos theta

with the depth decay ``F_c = cosh k(zeta + d) / sinh kd``, ``F_s = sinh k(zeta + d) / sinh kd``
(both ``e^{k zeta}`` in deep water) and the finite-depth dispersion relation

    w^2 = g k tanh(k d)

solved by :func:`wavenumber` (Newton on ``x tanh x = w^2 d / g``, x = k d, from Eckart's
approximation, to a relative residual below 1e-12).  Written with ``g k / w = w / tanh kd``,
``a w F_c = (g k a / w) cosh k(zeta + d) / cosh kd`` -- the pressure's decay.  The ratios are
evaluated as ``(e^{k zeta} +- e^{-k (zeta + 2 d)}) / (1 - e^{-2 k d})``, which neither overflows
nor cancels at large kd.  Points below the seabed are taken on it.

Above the still-water level (under a crest) linear theory has no kinematics of its own:
``stretching`` chooses them.  ``STRETCH_NONE`` continues the formulas upwards (the exponential
extrapolation); ``STRETCH_WHEELER`` (Wheeler 1970; DNV-RP-C205 section 3.2 on the kinematics of
irregular waves) evaluates the decay at
``zeta' = (zeta - eta) d / (d + eta)`` (``zeta - eta`` in deep water), so the surface always has
the kinematics linear theory gives at z = 0; points above the instantaneous surface are taken on
it.  The elevation and its slopes do not depend on the stretching.

Compiled form of a sea (:func:`water_state`): ``params`` =
``[M, depth_m (inf: deep), g, swl_z, stretching, max |w|, then per component w, k, a, eps,
cos beta, sin beta, q = e^{-2 k d}, 1 / (1 - q)]`` (:data:`WATER_HEADER` + :data:`WATER_PER` M
floats; q = 0 in deep water, so one exponential per component and no branch), built by
:mod:`multistring_sim.motion.water` from the same realisation the vessel moves with.  The output
(:data:`WATER_STATE_SIZE`): ``eta, deta/dt, deta/dx, deta/dy, u, v, w, du/dt, dv/dt, dw/dt``.

Hydrodynamic force on a load (box, vertical cylinder, sphere)
-------------------------------------------------------------

The load's reference point (the point where the slings meet, the point load of the model) is at
``x`` (seakeeping frame) moving at ``xdot``; the body hangs level below it, its bottom
``bottom_below_ref_m`` under it.  The submergence ``h = eta - z_bottom`` is measured from the
undisturbed incident surface at the body's horizontal position (the body is small against the
wave length: the long-wave assumption of DNV-RP-H103 4.3), and the water's kinematics are taken
at the centroid height of the submerged part.  With ``V(h)`` the submerged volume, ``A_w(h) =
dV/dh`` the water-plane area, ``A33(h)`` the heave added mass and the relative velocity ``u_r =
w - zdot``, the vertical force is (DNV-RP-H103 (2011) section 3.2, forces on an object crossing
the water surface: Morison's equation with an added mass that varies with submergence)

    F_z = rho g V                                  buoyancy (under the instantaneous surface)
        + rho V dw/dt + A33 dw/dt                  Froude-Krylov and added mass on the water's accel.
        + (dA33/dh) (dh/dt) u_r                    slamming: the rest of d/dt[A33 u_r]
        + 1/2 rho C_D A_p(h) |u_r| u_r             quadratic drag
        - A33 zddot                                (left to the caller: it adds A33 to the mass)

with ``dh/dt = deta/dt + xdot deta/dx + ydot deta/dy - zdot`` (the surface seen by the moving
body).  ``d/dt[A33 u_r] = A33 (dw/dt - zddot) + (dA33/dh)(dh/dt) u_r`` is the momentum force; its
``-A33 zddot`` part is an inertia, so :func:`hydro_force` returns the explicit part and the added
masses separately, and the equation of motion is ``(m + A33) zddot = F_z - m g + strings``.  The
horizontal forces are the same with ``A11 = A22 = Ca_h rho V(h)`` growing with the submerged
volume and the lateral projected area ``A_lat(h)``; drag is quadratic per axis (vertical and each
horizontal axis on its own relative velocity).

Shapes and their defaults (all overridable, see :mod:`multistring_sim.motion.water` /
:func:`shape_params`):

* **box** a x b (x, y), height H, flat bottom: ``V = a b h``; fully submerged added mass
  ``A33(inf) = [1 + sqrt((1 - l^2) / (2 (1 + l^2)))] A33_plate``, ``l = sqrt(A_p) / (H + sqrt(A_p))``
  (DNV-RP-H103 (2011) 4.6.3: a 3-D body from the flat plate of its projected area), with the
  plate's ``A33_plate = Ca rho (pi/4) a_s^2 b_l`` and Ca(b_l / a_s) from DNV-RP-H103 Table A-2
  (rectangular plate, a_s <= b_l the sides);
* **vertical cylinder** radius R, height H, moving along its axis: the same 3-D formula from the
  circular disc ``A33_plate = (8/3) rho R^3`` (Table A-2);
* **sphere** radius R: ``A33(inf) = A11 = (2/3) pi rho R^3`` (potential flow, Table A-2).

Growth of A33 with submergence (``law``):

* ``LAW_VOLUME`` (box and cylinder default): ``A33(h) = A33(inf) V(h) / V_total`` -- continuous
  from 0, so the slamming force stays finite and its impulse over the crossing is exactly
  ``A33(inf) v`` at constant speed.  A model choice of this package, not the RP's: a flat bottom
  picks up most of its added mass in the first centimetres (von Karman's flat plate), so this
  law gives a smaller peak slamming force than the RP's simplified slamming coefficient
  ``C_s >= 5`` (equivalent ``C_s = 2 (dA33/dh) / (rho A_p)``; :func:`equivalent_slamming_coefficient`);
* ``LAW_KARMAN_SPHERE`` (sphere default): von Karman's (1929) momentum theory for the lower
  hemisphere, the wetted disc of radius ``c = sqrt(2 R h - h^2)`` at the free surface carrying
  half the infinite-fluid disc's added mass, ``A33 = (4/3) rho c^3`` (DNV-RP-H103 section 3.2:
  the slamming coefficient as the rate of change of the added mass); from h = R to 2R a cubic
  Hermite blend
  (zero slope at both ends) to ``A33(inf)``;
* ``LAW_TABLE``: piecewise linear in a table (h_i, A33_i), constant beyond its last row (a
  user's model-test or BEM curve).

The momentum term acts both ways by default: entering (dh/dt > 0) it takes the body's energy at
the rate 1/2 (dA33/dh) |dh/dt| u_r^2 (the spray and jets of the water entry), leaving it gives the
added mass's momentum back.  ``slam_on_exit`` off drops it while dh/dt < 0 (the momentum shed in
the wake on exit, the usual choice of time-domain lifting tools when exit slamming is not wanted).

Shape parameters (:func:`shape_params`, :data:`SHAPE_SIZE` + 2 n for a table of n rows):
``[kind, a, b, H, bottom_below_ref, A33_inf, A11_inf, C_D_vertical, C_D_horizontal, rho, g, law,
slam_on_exit, n, piece, h_1..h_n, A_1..A_n]`` (for the cylinder and the sphere a = b = R; for the sphere H = 2 R;
``piece`` below).

The law's pieces
----------------

The force is piecewise smooth in h: the water entry (h = 0: the slamming term's dA33/dh, the
water-plane and drag areas jump from 0), full submersion (h = H: dA33/dh and A_w drop to 0) and the
rows of an added-mass table (its slope jumps) bound its pieces.  The shape's ``piece`` slot says
which piece the force is evaluated on: ``PIECE_BY_DEPTH`` (-1, what :func:`shape_params` writes:
the submergence h decides, the geometric reading) or a hybrid mode's code ``geo + 3 row``
(:func:`piece_code`; ``geo`` GEO_DRY / GEO_PARTIAL / GEO_FULL, ``row`` the table's rows at or below
h) that the simulation writes from its water guards' sides (:func:`piece_of_sides`,
:func:`set_node_piece`) and changes only at their located events.  On a mode's piece the law is
that piece's, whatever h says: dry, no water force; partly submerged, V, A33, A11, the lateral
areas and the centroid at h clipped to [0, H] but A_w, A_p and dA33/dh the wet piece's (so the
force at h <= 0 is the limit h -> 0+ of the wet law, with the slamming term on); fully submerged,
the whole body's; on a table piece its segment, h clipped to the segment.  A step that straddles a
guard's root then integrates one smooth law (the integrator's error control cannot accept a step
across a jump of the right-hand side: at rtol = atol = 1e-13 the slamming jump of a box entering
at 1 m/s wants steps below the spacing of the time), the event is located on it and the mode --
the piece -- changes there.

Output of :func:`hydro_force` (:data:`HYDRO_OUT_SIZE`): ``F_explicit (3) | A11, A22, A33 |
V | h | dA33/dh | slamming_z | buoyancy | drag_z | inertia_z (Froude-Krylov + added mass on
dw/dt) | A_w | drag_x, drag_y``.

Guards (events as data, :mod:`.events` style): :func:`bottom_clearance_m` (the bottom's height
above the local surface: water entry where it falls through zero, exit where it rises through
zero) and :func:`top_clearance_m` (the top's: full submersion and emergence); both at once from
the sea by :func:`water_guards`.

The load node in the support frame (kernel_api.md section 2)
------------------------------------------------------------

The kernel integrates the load node in the support frame; :func:`node_force` gives it the water
from the support motion's compiled form (``kind``, ``mparams``) as the kernel has it:

1. :func:`node_frame`: the node's place and velocity in the seakeeping frame, ``R`` (support ->
   level axes) and the frame's acceleration at the node ``a_frame = a0 + dw x x + 2 w x v + w x (w
   x x)`` (``= gravity - f_app``), from the vessel's compiled frame (``MOTION_VESSEL``) or, for a
   fixed level support (``MOTION_LINEAR`` at rest), the identity -- the support's origin at the
   frame's origin, the still water ``mrp_above_swl_m`` below it; any other form has no place above
   the water and gives NaN (the builder refuses it first);
2. :func:`hydro_at` there (the water at the load and the force);
3. into the support frame: in the inertial seakeeping frame ``(m I + A_e) a_e = m g_e + T_e + F_e``
   (gravity on m only, buoyancy in F_e), and ``R^T a_e = a_rel + a_frame``, so

       (m I + A) a_rel = m f_app + T + F,   A = R^T A_e R,   F = R^T F_e - A a_frame

   -- the frame's inertial terms act on the added mass too.  :func:`node_force` returns F and A
   (symmetric to the bit), :func:`node_accel` the solve (:func:`mass_inverse_3x3`);
4. :func:`node_guards`: entry / exit (the bottom's clearance), submersion / emergence (the top's)
   and, for an added-mass table, h - h_i per row: each bounds a piece of the law (the volume law's
   dA33/dh jumps at h = 0 and h = H, so the slamming force does); the simulation changes the piece
   it evaluates (``S_PIECE``, "The law's pieces") only at their located crossings;
5. :func:`node_reading`: what a snapshot reports (the surface at the load, the submerged
   fraction, the force in the support frame, the surface point and normal for a marker).

The node's parameters ``hp`` (:func:`node_params`): ``[NODE_HEADER, guard count, water offset,
length, shape, water]``, built by :func:`multistring_sim.motion.water.node_water`.

Energy
------

In the inertial seakeeping frame the load's equation is ``(m I + A) a = m g + T + F_e`` with A =
diag(A11, A22, A33)(h).  Its energy with the water is

    E = 1/2 v^T (m I + A(h)) v + m g z + U_b(h),   U_b(h) = rho g int_0^h V(s) ds

(:func:`buoyancy_potential_j`: -int B dz under a frozen surface; :func:`node_energy_j` gives the
water's part 1/2 v^T A v + U_b).  Along the motion, with ``dh/dt = deta/dt + v_h . grad eta - zdot``,

    dE/dt = v . T + P_drag + P_slam + P_wave
    P_drag = v . F_drag
    P_slam = v . F_slam + 1/2 (dh/dt) v^T (dA/dh) v
    P_wave = v . F_inertia + B (deta/dt + v_h . grad eta)

(:func:`node_power_w`; F_slam = (dA/dh)(dh/dt)(u - v) by axis, F_inertia = (rho V + A) du/dt, B the
buoyancy).  The buoyancy is conservative only under a frozen surface: its work against the moving
surface is in P_wave.  In calm water P_wave = 0, P_drag = -1/2 rho C_D A |v|^3 per axis and P_slam
= -1/2 (dh/dt) v^T (dA/dh) v: entering (dh/dt > 0) the momentum term takes energy (half the product
of the added mass's rate and v^2 -- the momentum form d/dt[A (u - v)] puts twice the Lagrangian
1/2 A' v^2 into the force, so it is dissipative, not conservative); leaving it returns that energy
with ``slam_on_exit`` and takes it again without (the force drops the term, the added mass's
kinetic energy still falls).  So with a fixed support in calm water the energy never grows with
``slam_on_exit`` off; with it on it grows only while the body leaves the water, by the momentum
returned.  While A does not change (fully submerged, or floating beyond an added-mass table's last
row) a body without drag conserves E exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigError
from . import jit
from .jit import njit
from .kinematics import (
    MOTION_LINEAR,
    MOTION_VESSEL,
    SINCOS_FAST_LIMIT,
    VESSEL_FRAME_SIZE,
    VESSEL_HEADER,
    apparent_accel,
    sincos_scaled,
    vessel_frame,
)

# ---------------------------------------------------------------------------------------------
# water

#: Floats before the components in a water parameter array: M, depth, g, swl_z, stretching, max|w|.
WATER_HEADER = 6
#: Floats per component: w, k, a, eps, cos beta, sin beta, e^{-2 k d}, 1 / (1 - e^{-2 k d}).
WATER_PER = 8
#: Length of :func:`water_state`'s output.
WATER_STATE_SIZE = 10
STRETCH_NONE = 0
STRETCH_WHEELER = 1
#: Relative residual of the dispersion relation :func:`wavenumber` reaches (or better).
DISPERSION_RTOL = 1e-12


@njit
def wavenumber(omega: float, depth_m: float, g: float) -> float:
    """k > 0 with omega^2 = g k tanh(k d) (d = ``depth_m``; inf: deep water, k = omega^2 / g).

    Newton on F(x) = x tanh x - y, x = k d, y = omega^2 d / g, from Eckart's x0 = y / sqrt(tanh y):
    F is increasing and convex for x > 0, so from above the root the iterates decrease
    monotonically to it; from below one step lands above.  Stops when the step is below 1e-16 x
    (the residual is then a few ulp), at most 100 steps.  omega = 0 gives 0.
    """
    w = abs(omega)
    if w == 0.0:
        return 0.0
    k_deep = w * w / g
    if not depth_m < math.inf:
        return k_deep
    y = k_deep * depth_m
    if y > 40.0:  # tanh(x) = 1 to double precision for x > 19: deep water exactly
        return k_deep
    x = y / math.sqrt(math.tanh(y))
    for _ in range(100):
        t = math.tanh(x)
        f = x * t - y
        fp = t + x * (1.0 - t * t)
        dx = f / fp
        x -= dx
        if abs(dx) <= 1e-16 * x:
            break
    return x / depth_m


@njit
def water_phases(params: np.ndarray, x: float, y: float, t: float, c: np.ndarray, s: np.ndarray) -> None:
    """c[j], s[j] = cos, sin of theta_j = w_j t + eps_j - k_j (x cos beta_j + y sin beta_j)."""
    m = int(params[0])
    th = np.empty(m)
    big = 0.0
    for j in range(m):
        b = WATER_HEADER + WATER_PER * j
        v = params[b] * t + params[b + 3] - params[b + 1] * (x * params[b + 4] + y * params[b + 5])
        th[j] = v
        if abs(v) > big:
            big = abs(v)
    if big <= SINCOS_FAST_LIMIT:
        sincos_scaled(th, 1.0, c, s)
    else:
        for j in range(m):
            c[j] = math.cos(th[j])
            s[j] = math.sin(th[j])


@njit
def water_surface(params: np.ndarray, c: np.ndarray, s: np.ndarray, out: np.ndarray) -> None:
    """out[0:4] = eta, deta/dt, deta/dx, deta/dy from the phases (height above still water)."""
    m = int(params[0])
    e = 0.0
    et = 0.0
    ex = 0.0
    ey = 0.0
    for j in range(m):
        b = WATER_HEADER + WATER_PER * j
        a = params[b + 2]
        e += a * c[j]
        et -= a * params[b] * s[j]
        ak = a * params[b + 1] * s[j]
        ex += ak * params[b + 4]
        ey += ak * params[b + 5]
    out[0] = e
    out[1] = et
    out[2] = ex
    out[3] = ey


@njit
def water_kinematics(params: np.ndarray, c: np.ndarray, s: np.ndarray, z: float, eta: float,
                     out: np.ndarray) -> None:
    """out[4:10] = u, v, w, du/dt, dv/dt, dw/dt at height z (frame) under the surface eta."""
    m = int(params[0])
    depth = params[1]
    zeta = z - params[3]
    if int(params[4]) == STRETCH_WHEELER:
        if zeta > eta:
            zeta = eta
        if depth < math.inf:
            zeta = (zeta - eta) * depth / (depth + eta)
        else:
            zeta = zeta - eta
    if zeta < -depth:  # below the seabed: on it
        zeta = -depth
    u = 0.0
    v = 0.0
    w = 0.0
    ut = 0.0
    vt = 0.0
    wt = 0.0
    for j in range(m):
        b = WATER_HEADER + WATER_PER * j
        om = params[b]
        a = params[b + 2]
        # (F_c, F_s) = (e^{k zeta} +- q e^{-k zeta}) / (1 - q), q = e^{-2 k d}
        e1 = math.exp(params[b + 1] * zeta)
        e2 = params[b + 6] / e1 if e1 > 0.0 else 0.0  # e1 underflows only where q has (k d > 745)
        fc = (e1 + e2) * params[b + 7]
        fs = (e1 - e2) * params[b + 7]
        aw = a * om
        h = aw * fc * c[j]
        ht = -aw * om * fc * s[j]
        u += h * params[b + 4]
        v += h * params[b + 5]
        ut += ht * params[b + 4]
        vt += ht * params[b + 5]
        w -= aw * fs * s[j]
        wt -= aw * om * fs * c[j]
    out[4] = u
    out[5] = v
    out[6] = w
    out[7] = ut
    out[8] = vt
    out[9] = wt


@njit
def water_state(params: np.ndarray, x: float, y: float, z: float, t: float, out: np.ndarray) -> None:
    """out (WATER_STATE_SIZE) = eta, deta/dt, deta/dx, deta/dy, u, v, w, du/dt, dv/dt, dw/dt of
    the sea ``params`` at (x, y, z) (seakeeping frame; eta above still water) and time t."""
    m = int(params[0])
    c = np.empty(m)
    s = np.empty(m)
    water_phases(params, x, y, t, c, s)
    water_surface(params, c, s, out)
    water_kinematics(params, c, s, z, out[0], out)


# ---------------------------------------------------------------------------------------------
# shapes

SHAPE_BOX = 0
SHAPE_VERTICAL_CYLINDER = 1
SHAPE_SPHERE = 2
SHAPE_NAMES: dict[int, str] = {SHAPE_BOX: 'box', SHAPE_VERTICAL_CYLINDER: 'vertical_cylinder',
                               SHAPE_SPHERE: 'sphere'}
LAW_VOLUME = 0
LAW_KARMAN_SPHERE = 1
LAW_TABLE = 2
#: Floats of a shape parameter array before its (optional) added-mass table.
SHAPE_SIZE = 15
#: Length of :func:`hydro_force`'s output.
HYDRO_OUT_SIZE = 16
# shape parameter indices
S_KIND, S_A, S_B, S_H, S_BOTTOM, S_A33, S_A11, S_CDV, S_CDH, S_RHO, S_G, S_LAW, S_EXIT, S_N, S_PIECE = range(15)
#: ``S_PIECE``: the piece of the piecewise law the force is evaluated on (module doc, "The law's pieces"):
#: PIECE_BY_DEPTH (the submergence says, the default), or :func:`piece_code` of a hybrid mode.
PIECE_BY_DEPTH = -1.0
#: The geometric pieces: in the air, partly submerged, fully submerged.
GEO_DRY = 0
GEO_PARTIAL = 1
GEO_FULL = 2

#: DNV-RP-H103 (2011) Table A-2, flat rectangular plate: Ca against b/a (b the longer side),
#: A33 = Ca rho (pi/4) a^2 b; the last row is the limit b/a -> inf (Ca = 1).
PLATE_CA_TABLE: tuple[tuple[float, float], ...] = (
    (1.00, 0.579), (1.25, 0.642), (1.50, 0.690), (1.59, 0.704), (2.00, 0.757), (2.50, 0.801),
    (3.00, 0.830), (3.17, 0.840), (4.00, 0.872), (5.00, 0.897), (6.25, 0.917), (8.00, 0.934),
    (10.00, 0.947))


def plate_added_mass_kg(a_m: float, b_m: float, rho: float) -> float:
    """Infinite-fluid added mass of a flat a x b plate moving normal to itself (DNV-RP-H103 Table
    A-2): Ca rho (pi/4) a_s^2 b_l, Ca interpolated linearly in b_l / a_s, tending to 1 (strip
    theory, (pi/4) rho a^2 per unit length) beyond the table by Ca = 1 - (1 - 0.947) 10 / (b/a)."""
    s, lo = min(a_m, b_m), max(a_m, b_m)
    r = lo / s
    tab = PLATE_CA_TABLE
    if r >= tab[-1][0]:
        ca = 1.0 - (1.0 - tab[-1][1]) * tab[-1][0] / r
    else:
        ca = tab[0][1]
        for (r0, c0), (r1, c1) in zip(tab, tab[1:], strict=False):
            if r0 <= r <= r1:
                ca = c0 + (c1 - c0) * (r - r0) / (r1 - r0)
                break
    return ca * rho * math.pi / 4.0 * s * s * lo


def three_d_factor(projected_area_m2: float, height_m: float) -> float:
    """DNV-RP-H103 (2011) 4.6.3: A33 = [1 + sqrt((1 - l^2) / (2 (1 + l^2)))] A33_plate with
    l = sqrt(A_p) / (H + sqrt(A_p)) -- 1 for a thin plate, 1 + 1/sqrt(2) for a tall body."""
    r = math.sqrt(projected_area_m2)
    lam = r / (height_m + r)
    return 1.0 + math.sqrt((1.0 - lam * lam) / (2.0 * (1.0 + lam * lam)))


def default_added_mass_kg(kind: int, a_m: float, b_m: float, height_m: float, rho: float) -> tuple[float, float]:
    """(A33(inf), A11(inf)) of a fully submerged shape, by the sources in the module doc; A11 of
    the box and the cylinder with Ca = 1 on the displaced volume (a 2-D circle's value)."""
    if kind == SHAPE_SPHERE:
        a = 2.0 / 3.0 * math.pi * rho * a_m ** 3
        return a, a
    if kind == SHAPE_VERTICAL_CYLINDER:
        ap = math.pi * a_m * a_m
        return (8.0 / 3.0) * rho * a_m ** 3 * three_d_factor(ap, height_m), rho * ap * height_m
    ap = a_m * b_m
    return plate_added_mass_kg(a_m, b_m, rho) * three_d_factor(ap, height_m), rho * ap * height_m


def shape_params(kind: int, a_m: float, b_m: float, height_m: float, *, bottom_below_ref_m: float,
                 added_mass_kg: float, lateral_added_mass_kg: float, cd_vertical: float,
                 cd_horizontal: float, rho_kgpm3: float, g_mps2: float, law: int, slam_on_exit: bool = True,
                 table_h_m: np.ndarray | None = None, table_a33_kg: np.ndarray | None = None) -> np.ndarray:
    """The packed shape parameters (module doc); values are checked by the caller
    (:class:`multistring_sim.motion.water.LoadShape`)."""
    n = 0 if table_h_m is None else int(np.asarray(table_h_m).size)
    p = np.zeros(SHAPE_SIZE + 2 * n)
    p[S_KIND] = kind
    p[S_A] = a_m
    p[S_B] = b_m
    p[S_H] = height_m
    p[S_BOTTOM] = bottom_below_ref_m
    p[S_A33] = added_mass_kg
    p[S_A11] = lateral_added_mass_kg
    p[S_CDV] = cd_vertical
    p[S_CDH] = cd_horizontal
    p[S_RHO] = rho_kgpm3
    p[S_G] = g_mps2
    p[S_LAW] = law
    p[S_EXIT] = 1.0 if slam_on_exit else 0.0
    p[S_N] = n
    p[S_PIECE] = PIECE_BY_DEPTH
    if n:
        p[SHAPE_SIZE:SHAPE_SIZE + n] = np.asarray(table_h_m, dtype=float)
        p[SHAPE_SIZE + n:] = np.asarray(table_a33_kg, dtype=float)
    return p


@njit
def piece_code(geo: int, row: int) -> float:
    """The ``S_PIECE`` value of the geometric piece ``geo`` (GEO_DRY, GEO_PARTIAL, GEO_FULL) and the
    added-mass table's piece ``row`` (how many of its rows are at or below the submergence)."""
    return float(geo + 3 * row)


@njit
def geo_piece(shape: np.ndarray, h: float) -> int:
    """The geometric piece the force is evaluated on: the mode's (``S_PIECE``), or by the submergence
    h (GEO_DRY for h <= 0, GEO_FULL for h >= H, GEO_PARTIAL between)."""
    code = shape[S_PIECE]
    if code >= 0.0:
        return int(code) % 3
    if h <= 0.0:
        return GEO_DRY
    return GEO_FULL if h >= shape[S_H] else GEO_PARTIAL


@njit
def table_piece(shape: np.ndarray, h: float) -> int:
    """The added-mass table's piece: the mode's (``S_PIECE``), or how many rows h_i <= h."""
    code = shape[S_PIECE]
    if code >= 0.0:
        return int(code) // 3
    n = int(shape[S_N])
    row = 0
    while row < n and h >= shape[SHAPE_SIZE + row]:
        row += 1
    return row


@njit
def _geometry(shape: np.ndarray, h: float) -> tuple[float, float, float, float, float, float]:
    """(V, A_w, A_p, A_lat_x, A_lat_y, centroid height above the bottom) at submergence h, on the
    piece :func:`geo_piece` gives."""
    return _geometry_on(shape, h, geo_piece(shape, h))


@njit
def _geometry_on(shape: np.ndarray, h: float, geo: int) -> tuple[float, float, float, float, float, float]:
    """:func:`_geometry` on the piece ``geo``: in the air all 0; partly submerged the law at h clipped
    to [0, H] (A_w that of the partly submerged body); fully submerged the whole body's (A_w = 0)."""
    kind = int(shape[S_KIND])
    a = shape[S_A]
    b = shape[S_B]
    H = shape[S_H]
    if geo == GEO_DRY:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    full = geo == GEO_FULL
    hs = H if (full or h > H) else (h if h > 0.0 else 0.0)
    if kind == SHAPE_SPHERE:
        R = a
        vol = math.pi * hs * hs * (3.0 * R - hs) / 3.0
        c2 = hs * (2.0 * R - hs)
        aw = 0.0 if full else math.pi * c2
        ap = math.pi * c2 if hs < R else math.pi * R * R
        d = R - hs
        seg = R * R * math.acos(d / R) - d * math.sqrt(c2)
        # centroid of a cap of height hs above its bottom: hs (4 R - hs) / (4 (3 R - hs)) below its top
        zc = hs - hs * (4.0 * R - hs) / (4.0 * (3.0 * R - hs))
        return vol, aw, ap, seg, seg, zc
    if kind == SHAPE_VERTICAL_CYLINDER:
        ap = math.pi * a * a
        return ap * hs, (0.0 if full else ap), ap, 2.0 * a * hs, 2.0 * a * hs, 0.5 * hs
    ap = a * b
    return ap * hs, (0.0 if full else ap), ap, b * hs, a * hs, 0.5 * hs


@njit
def total_volume_m3(shape: np.ndarray) -> float:
    """The body's whole volume (its displacement fully submerged)."""
    return _geometry_on(shape, shape[S_H] * 2.0, GEO_FULL)[0]


@njit
def added_mass(shape: np.ndarray, h: float) -> tuple[float, float]:
    """(A33(h), dA33/dh) at submergence h (the law of the module doc), on the pieces
    :func:`geo_piece` and :func:`table_piece` give (a piece's law at h clipped to its interval, its
    slope there)."""
    ainf = shape[S_A33]
    geo = geo_piece(shape, h)
    if geo == GEO_DRY:
        return 0.0, 0.0
    law = int(shape[S_LAW])
    if law == LAW_TABLE:
        return _table_added_mass(shape, h, table_piece(shape, h))
    if geo == GEO_FULL:
        return ainf, 0.0
    if law == LAW_KARMAN_SPHERE:
        R = shape[S_A]
        rho = shape[S_RHO]
        hc = h if h > 0.0 else 0.0
        if hc >= 2.0 * R:
            return ainf, 0.0
        if hc <= R:  # (the two halves meet with equal values and slopes: no piece of their own)
            c = math.sqrt(hc * (2.0 * R - hc))
            return (4.0 / 3.0) * rho * c * c * c, 4.0 * rho * c * (R - hc)
        a_r = (4.0 / 3.0) * rho * R * R * R
        s = (hc - R) / R
        return a_r + (ainf - a_r) * s * s * (3.0 - 2.0 * s), (ainf - a_r) * 6.0 * s * (1.0 - s) / R
    vol, aw, _ap, _lx, _ly, _zc = _geometry_on(shape, h, GEO_PARTIAL)
    vt = total_volume_m3(shape)
    return ainf * vol / vt, ainf * aw / vt


@njit
def _table_added_mass(shape: np.ndarray, h: float, row: int) -> tuple[float, float]:
    """(A33, dA33/dh) of the table law on its piece ``row`` (0: from (0, 0) to the first row; i: from
    row i - 1 to row i; n: constant beyond the last), h clipped to the piece."""
    n = int(shape[S_N])
    hh = shape[SHAPE_SIZE:SHAPE_SIZE + n]
    aa = shape[SHAPE_SIZE + n:SHAPE_SIZE + 2 * n]
    if row >= n:
        return aa[n - 1], 0.0
    if row == 0:
        hc = h if h > 0.0 else 0.0
        hc = hc if hc < hh[0] else hh[0]
        return aa[0] * hc / hh[0], aa[0] / hh[0]
    i = row - 1
    hc = h if h > hh[i] else hh[i]
    hc = hc if hc < hh[i + 1] else hh[i + 1]
    slope = (aa[i + 1] - aa[i]) / (hh[i + 1] - hh[i])
    return aa[i] + slope * (hc - hh[i]), slope


@njit
def bottom_clearance_m(shape: np.ndarray, z_ref: float, eta: float) -> float:
    """Height of the body's bottom above the local surface (m): > 0 in the air; water entry where
    it falls through 0, exit where it rises through 0."""
    return float(z_ref - shape[S_BOTTOM] - eta)


@njit
def top_clearance_m(shape: np.ndarray, z_ref: float, eta: float) -> float:
    """Height of the body's top above the local surface (m): < 0 fully submerged."""
    return float(z_ref - shape[S_BOTTOM] + shape[S_H] - eta)


@njit
def water_guards(shape: np.ndarray, water_params: np.ndarray, t: float, x: np.ndarray, out: np.ndarray) -> None:
    """out[0:2] = the bottom's and the top's height above the local surface (m) of the load whose
    reference point is at ``x`` (seakeeping frame) at t: :func:`bottom_clearance_m` and
    :func:`top_clearance_m` with the surface of ``water_params`` -- the kernel's entry/exit and
    submersion/emergence guards in one evaluation of the phases."""
    m = int(water_params[0])
    c = np.empty(m)
    s = np.empty(m)
    surf = np.empty(4)
    water_phases(water_params, x[0], x[1], t, c, s)
    water_surface(water_params, c, s, surf)
    z = x[2] - water_params[3]
    out[0] = bottom_clearance_m(shape, z, surf[0])
    out[1] = top_clearance_m(shape, z, surf[0])


@njit
def hydro_force(shape: np.ndarray, x: np.ndarray, xdot: np.ndarray, water: np.ndarray, swl_z: float,
                out: np.ndarray) -> None:
    """The hydrodynamic force on the body (module doc) from the load's position ``x`` and velocity
    ``xdot`` (seakeeping frame), the water state ``water`` (:func:`water_state`'s 10 numbers at
    the submerged part's centroid) and the still-water level ``swl_z``; ``out`` (HYDRO_OUT_SIZE):
    F_explicit(3) | A11, A22, A33 | V | h | dA33/dh | slamming_z | buoyancy | drag_z | inertia_z |
    A_w | drag_x, drag_y.  In the air (h <= 0, or the dry piece of a mode: :func:`geo_piece`)
    everything is 0 but h; on a mode's piece the law of that piece (module doc, "The law's pieces")."""
    eta = water[0]
    zb = x[2] - shape[S_BOTTOM] - swl_z
    h = eta - zb
    for i in range(HYDRO_OUT_SIZE):
        out[i] = 0.0
    out[7] = h
    if geo_piece(shape, h) == GEO_DRY:
        return
    rho = shape[S_RHO]
    g = shape[S_G]
    vol, aw, ap, alx, aly, _zc = _geometry(shape, h)
    a33, da33 = added_mass(shape, h)
    vt = total_volume_m3(shape)
    frac = vol / vt
    a11 = shape[S_A11] * frac
    da11 = shape[S_A11] * aw / vt
    hdot = water[1] + xdot[0] * water[2] + xdot[1] * water[3] - xdot[2]
    if hdot < 0.0 and shape[S_EXIT] == 0.0:  # leaving the water: the added mass's momentum is shed
        da33 = 0.0
        da11 = 0.0
    ur = water[4] - xdot[0]
    vr = water[5] - xdot[1]
    wr = water[6] - xdot[2]
    buoy = rho * g * vol
    inertia_z = (rho * vol + a33) * water[9]
    slam = da33 * hdot * wr
    drag_z = 0.5 * rho * shape[S_CDV] * ap * abs(wr) * wr
    drag_x = 0.5 * rho * shape[S_CDH] * alx * abs(ur) * ur
    drag_y = 0.5 * rho * shape[S_CDH] * aly * abs(vr) * vr
    out[0] = (rho * vol + a11) * water[7] + da11 * hdot * ur + drag_x
    out[1] = (rho * vol + a11) * water[8] + da11 * hdot * vr + drag_y
    out[2] = buoy + inertia_z + slam + drag_z
    out[3] = a11
    out[4] = a11
    out[5] = a33
    out[6] = vol
    out[8] = da33
    out[9] = slam
    out[10] = buoy
    out[11] = drag_z
    out[12] = inertia_z
    out[13] = aw
    out[14] = drag_x
    out[15] = drag_y


@njit
def hydro_at(shape: np.ndarray, water_params: np.ndarray, t: float, x: np.ndarray, xdot: np.ndarray,
             water_out: np.ndarray, out: np.ndarray) -> None:
    """The sea ``water_params`` at the load and its force: the surface at the body's horizontal
    position, the kinematics at the submerged part's centroid (the bottom when in the air), then
    :func:`hydro_force`.  ``water_out`` (WATER_STATE_SIZE) receives the water state used."""
    m = int(water_params[0])
    c = np.empty(m)
    s = np.empty(m)
    water_phases(water_params, x[0], x[1], t, c, s)
    water_surface(water_params, c, s, water_out)
    swl = water_params[3]
    zb = x[2] - shape[S_BOTTOM]
    h = water_out[0] - (zb - swl)
    zc = _geometry(shape, h)[5]
    water_kinematics(water_params, c, s, zb + zc, water_out[0], water_out)
    hydro_force(shape, x, xdot, water_out, swl, out)


@njit
def support_to_earth(vessel_params: np.ndarray, t: float, xs: np.ndarray, vs: np.ndarray,
                     out: np.ndarray) -> None:
    """A point at ``xs`` moving at ``vs`` in the support frame of the vessel motion
    ``vessel_params`` (MOTION_VESSEL) at time t, in the seakeeping frame: out[0:3] position
    p_mrp + R (r + xs), out[3:6] velocity p_mrp' + R (w x (r + xs) + vs), out[6:15] R's rows
    (vessel -> level axes, for :func:`earth_to_support`)."""
    f = np.empty(VESSEL_FRAME_SIZE)
    vessel_frame(vessel_params, t, f)
    _frame_to_earth(vessel_params, f, xs, vs, out)


@njit
def _frame_to_earth(vessel_params: np.ndarray, f: np.ndarray, xs: np.ndarray, vs: np.ndarray,
                    out: np.ndarray) -> None:
    """:func:`support_to_earth` given the vessel's frame ``f`` at that time (``vessel_frame``)."""
    px = vessel_params[1] + xs[0]
    py = vessel_params[2] + xs[1]
    pz = vessel_params[3] + xs[2]
    w0 = f[3]
    w1 = f[4]
    w2 = f[5]
    rv0 = w1 * pz - w2 * py + vs[0]
    rv1 = w2 * px - w0 * pz + vs[1]
    rv2 = w0 * py - w1 * px + vs[2]
    for i in range(3):
        r0 = f[30 + 3 * i]
        r1 = f[31 + 3 * i]
        r2 = f[32 + 3 * i]
        out[i] = f[12 + i] + r0 * px + r1 * py + r2 * pz
        out[3 + i] = f[18 + i] + r0 * rv0 + r1 * rv1 + r2 * rv2
    for i in range(9):
        out[6 + i] = f[30 + i]


@njit
def earth_to_support(rows: np.ndarray, fe: np.ndarray, out: np.ndarray) -> None:
    """out[0:3] = R^T fe: a vector of the seakeeping frame in the support frame (``rows`` R's 9
    entries row by row, as :func:`support_to_earth` gives them)."""
    for j in range(3):
        out[j] = rows[j] * fe[0] + rows[3 + j] * fe[1] + rows[6 + j] * fe[2]


# ---------------------------------------------------------------------------------------------
# the load node's water force in the support frame (kernel_api.md section 2)

#: Floats of a node parameter array before the shape: shape offset, guard count, water offset, length.
NODE_HEADER = 4
#: Length of :func:`node_frame`'s output: x_e(3) | v_e(3) | R rows(9) | a_frame(3).
NODE_FRAME_SIZE = 18
#: Length of :func:`node_reading`'s output (see there).
NODE_READING_SIZE = 22
#: Water guards of a shape without an added-mass table: the bottom's and the top's clearance.
NODE_BASE_GUARDS = 2


def piece_of_sides(sides: list[int] | tuple[int, ...]) -> float:
    """The ``S_PIECE`` code of a hybrid mode from its water guards' event sides (:func:`node_guards`'
    order; side +1: the guard is below 0 and rises through it next, -1: above, falls next): wet while
    the bottom's clearance is below 0, fully submerged while the top's is, and the added-mass table's
    piece = the rows whose h - h_i is above 0 (module doc, "The law's pieces")."""
    full = len(sides) > 1 and sides[1] > 0
    geo = GEO_FULL if full else (GEO_PARTIAL if sides[0] > 0 else GEO_DRY)
    return float(piece_code(geo, sum(1 for s in sides[2:] if s < 0)))


def set_node_piece(hp: np.ndarray, code: float) -> None:
    """Write the piece ``code`` (:func:`piece_of_sides`, or PIECE_BY_DEPTH) into the node parameters
    ``hp`` (its shape's ``S_PIECE``): every compiled function of ``hp`` then evaluates that piece."""
    hp[NODE_HEADER + S_PIECE] = code


def node_piece(hp: np.ndarray) -> float:
    """The piece code in the node parameters ``hp`` (:func:`set_node_piece`)."""
    return float(hp[NODE_HEADER + S_PIECE])


def node_params(shape: np.ndarray, water: np.ndarray) -> np.ndarray:
    """The load node's water parameters ``hp``: [NODE_HEADER, guard count, water offset, length,
    shape (:func:`shape_params`), water (:func:`water_state`'s params)], one C-contiguous array."""
    shape = np.ascontiguousarray(shape, dtype=np.float64)
    water = np.ascontiguousarray(water, dtype=np.float64)
    off = NODE_HEADER + shape.size
    hp = np.empty(off + water.size)
    hp[0] = NODE_HEADER
    hp[1] = NODE_BASE_GUARDS + int(shape[S_N])
    hp[2] = off
    hp[3] = hp.size
    hp[NODE_HEADER:off] = shape
    hp[off:] = water
    return hp


@njit
def _at_rest_level(mparams: np.ndarray) -> bool:
    """A MOTION_LINEAR form at rest and level at every time: a0 = w = dw = 0, gravity (0, 0, -g), no slope."""
    for i in range(1, 10):
        if mparams[i] != 0.0:
            return False
    if mparams[10] != 0.0 or mparams[11] != 0.0 or not mparams[12] < 0.0:
        return False
    for i in range(13, 25):  # noqa: SIM110 - numba: no generators
        if mparams[i] != 0.0:
            return False
    return True


@njit
def node_frame(kind: int, mparams: np.ndarray, t: float, x_s: np.ndarray, v_s: np.ndarray,
               out: np.ndarray) -> None:
    """The load node at ``x_s`` moving at ``v_s`` (support frame) seen from the seakeeping frame
    at t, for the support motion's compiled form (``kind``, ``mparams``): out (NODE_FRAME_SIZE) =
    position x_e(3) | velocity v_e(3) | R's rows(9, support -> level axes) | the support frame's
    acceleration at the node a_frame(3, support axes) = a0 + dw x x + 2 w x v + w x (w x x) =
    gravity - apparent_accel (so that R^T a_e = a_rel + a_frame).

    ``MOTION_VESSEL``: the vessel's exact rigid-body frame (:func:`support_to_earth`).  A fixed
    level support (``MOTION_LINEAR`` whose state is at rest and level at every time): the
    identity, the support's origin at the seakeeping frame's.  Any other form writes NaN (the
    builder :func:`multistring_sim.motion.water.node_water` refuses such motions by name).
    """
    if kind == MOTION_VESSEL:
        f = np.empty(VESSEL_FRAME_SIZE)
        vessel_frame(mparams, t, f)
        _frame_to_earth(mparams, f, x_s, v_s, out)
        fa = np.empty(3)
        apparent_accel(f[0:12], x_s, v_s, fa)
        out[15] = f[9] - fa[0]
        out[16] = f[10] - fa[1]
        out[17] = f[11] - fa[2]
        return
    still = kind == MOTION_LINEAR and _at_rest_level(mparams)
    for i in range(NODE_FRAME_SIZE):
        out[i] = 0.0 if still else math.nan
    if still:
        for i in range(3):
            out[i] = x_s[i]
            out[3 + i] = v_s[i]
        out[6] = 1.0
        out[10] = 1.0
        out[14] = 1.0


@njit
def _node_eval(hp: np.ndarray, kind: int, mparams: np.ndarray, t: float, x_s: np.ndarray, v_s: np.ndarray,
               fr: np.ndarray, wat: np.ndarray, ho: np.ndarray) -> None:
    """The node's frame (fr), the water at it (wat) and hydro_at's output (ho)."""
    node_frame(kind, mparams, t, x_s, v_s, fr)
    if math.isnan(fr[0]):  # a support form without a place (node_frame): NaN throughout
        for i in range(WATER_STATE_SIZE):
            wat[i] = math.nan
        for i in range(HYDRO_OUT_SIZE):
            ho[i] = math.nan
        return
    off = int(hp[2])
    hydro_at(hp[NODE_HEADER:off], hp[off:int(hp[3])], t, fr[0:3], fr[3:6], wat, ho)


@njit
def node_force(hp: np.ndarray, kind: int, mparams: np.ndarray, t: float, x_s: np.ndarray, v_s: np.ndarray,
               out_F: np.ndarray, out_A: np.ndarray) -> None:
    """The water on the load node at ``x_s`` moving at ``v_s`` (support frame) at t, the support
    motion's compiled form (``kind``, ``mparams``) as the kernel has it: ``out_F`` (3, N) and
    ``out_A`` (9, kg, row major, symmetric), both in the support frame, such that the node's
    equation of motion is

        (m I + A) a_rel = m f_app(x, v) + (string forces) + F

    with ``f_app`` the apparent acceleration of :func:`~multistring_sim.physics.kinematics.apparent_accel`
    (gravity, frame acceleration, Euler, Coriolis, centrifugal per unit mass): ``A = R^T diag(A11,
    A22, A33) R`` and ``F = R^T F_e - A a_frame``, F_e the explicit force of :func:`hydro_force`
    (buoyancy, Froude-Krylov and added mass on the water's acceleration, slamming, drag; seakeeping
    frame) and ``-A a_frame`` the frame's inertial terms acting on the added mass (the module doc,
    "Plugging into the kernel").  Gravity acts on m only (the buoyancy is in F).  In the air both
    are zero."""
    fr = np.empty(NODE_FRAME_SIZE)
    wat = np.empty(WATER_STATE_SIZE)
    ho = np.empty(HYDRO_OUT_SIZE)
    _node_eval(hp, kind, mparams, t, x_s, v_s, fr, wat, ho)
    # A = R^T diag(a) R: A_ij = sum_k R_ki a_k R_kj; R_ki = fr[6 + 3 k + i]
    for i in range(3):
        for j in range(i, 3):  # computed once, mirrored: symmetric to the bit
            s = 0.0
            for k in range(3):
                s += fr[6 + 3 * k + i] * ho[3 + k] * fr[6 + 3 * k + j]
            out_A[3 * i + j] = s
            out_A[3 * j + i] = s
    for i in range(3):
        fe = fr[6 + i] * ho[0] + fr[9 + i] * ho[1] + fr[12 + i] * ho[2]
        out_F[i] = fe - (out_A[3 * i] * fr[15] + out_A[3 * i + 1] * fr[16] + out_A[3 * i + 2] * fr[17])


@njit
def mass_inverse_3x3(m: float, A: np.ndarray, out: np.ndarray) -> None:
    """out (9, row major) = (m I + A)^-1 for a symmetric positive semi-definite A (9, row major)
    and m > 0: the adjugate over the determinant (m I + A is symmetric positive definite with
    eigenvalues >= m, so the determinant is >= m^3)."""
    a = m + A[0]
    b = A[1]
    c = A[2]
    d = m + A[4]
    e = A[5]
    f = m + A[8]
    c00 = d * f - e * e
    c01 = c * e - b * f
    c02 = b * e - c * d
    det = a * c00 + b * c01 + c * c02
    inv = 1.0 / det
    out[0] = c00 * inv
    out[1] = c01 * inv
    out[2] = c02 * inv
    out[3] = c01 * inv
    out[4] = (a * f - c * c) * inv
    out[5] = (b * c - a * e) * inv
    out[6] = c02 * inv
    out[7] = (b * c - a * e) * inv
    out[8] = (a * d - b * b) * inv


@njit
def node_accel(hp: np.ndarray, kind: int, mparams: np.ndarray, t: float, x_s: np.ndarray, v_s: np.ndarray,
               m: float, f_app: np.ndarray, f_strings: np.ndarray, out_a: np.ndarray) -> None:
    """out_a (3) = the load node's acceleration relative to the support frame: (m I + A)^-1 (m f_app
    + f_strings + F) with A, F of :func:`node_force` (``f_app`` per unit mass, ``f_strings`` the
    strings' force on the node, N, both in the support frame)."""
    F = np.empty(3)
    A = np.empty(9)
    node_force(hp, kind, mparams, t, x_s, v_s, F, A)
    Mi = np.empty(9)
    mass_inverse_3x3(m, A, Mi)
    r0 = m * f_app[0] + f_strings[0] + F[0]
    r1 = m * f_app[1] + f_strings[1] + F[1]
    r2 = m * f_app[2] + f_strings[2] + F[2]
    for i in range(3):
        out_a[i] = Mi[3 * i] * r0 + Mi[3 * i + 1] * r1 + Mi[3 * i + 2] * r2


@njit
def node_free(hp: np.ndarray, kind: int, mparams: np.ndarray, t: float, x_s: np.ndarray, v_s: np.ndarray,
              m: float, f_app: np.ndarray, out_acc: np.ndarray, out_minv: np.ndarray) -> None:
    """The load node's free acceleration and inverse mass block, for a network's solve: ``out_acc``
    (3) = (m I + A)^-1 (m f_app + F) (the node's acceleration with no string pulling) and
    ``out_minv`` (9) = (m I + A)^-1, so that with the strings' force f_s the acceleration is
    ``out_acc + out_minv f_s`` (the rigid strings' G = J M^-1 J^T and impulses take out_minv as the
    node's block)."""
    F = np.empty(3)
    A = np.empty(9)
    node_force(hp, kind, mparams, t, x_s, v_s, F, A)
    mass_inverse_3x3(m, A, out_minv)
    r0 = m * f_app[0] + F[0]
    r1 = m * f_app[1] + F[1]
    r2 = m * f_app[2] + F[2]
    for i in range(3):
        out_acc[i] = out_minv[3 * i] * r0 + out_minv[3 * i + 1] * r1 + out_minv[3 * i + 2] * r2


@njit
def node_guards(hp: np.ndarray, kind: int, mparams: np.ndarray, t: float, x_s: np.ndarray, out: np.ndarray) -> None:
    """out[:hp[1]] = the load node's water guards at ``x_s`` (support frame) at t: out[0] the
    bottom's height above the local surface (m; water entry falling through 0, exit rising),
    out[1] the top's (submerged falling through 0, emerged rising), out[2 + i] = h - h_i for
    each row of an added-mass table (dA33/dh jumps there).  Each bounds a piece of the law: the
    simulation switches the piece it evaluates (``S_PIECE``) at their located crossings (module doc,
    "The law's pieces")."""
    fr = np.empty(NODE_FRAME_SIZE)
    node_frame(kind, mparams, t, x_s, x_s, fr)  # (the velocity is not used)
    off = int(hp[2])
    shape = hp[NODE_HEADER:off]
    g2 = np.empty(2)
    if math.isnan(fr[0]):
        g2[0] = math.nan
        g2[1] = math.nan
    else:
        water_guards(shape, hp[off:int(hp[3])], t, fr[0:3], g2)
    out[0] = g2[0]
    out[1] = g2[1]
    n = int(shape[S_N])
    for i in range(n):
        out[2 + i] = -g2[0] - shape[SHAPE_SIZE + i]


@njit
def node_reading(hp: np.ndarray, kind: int, mparams: np.ndarray, t: float, x_s: np.ndarray, v_s: np.ndarray,
                 out: np.ndarray) -> None:
    """What a snapshot reports of the water at the load node (NODE_READING_SIZE): out[0] the
    surface's elevation above still water at the load (eta, m), out[1] the submergence h (m, < 0
    in the air), out[2] the submerged fraction V(h) / V, out[3:6] the explicit force R^T F_e
    (support frame, N: buoyancy, Froude-Krylov, added mass on the water's acceleration, slamming,
    drag -- not the frame's terms on the added mass), out[6:9] A11, A22, A33 (kg, level axes),
    out[9] the slamming force (vertical, N), out[10] the buoyancy (vertical, N), out[11:14] the
    drag (support frame, N), out[14:17] the surface point above (or below)
    the load's reference point and out[17:20] the surface's unit normal, both in the support frame,
    out[20] the still-water level's z (seakeeping frame), out[21] the body's volume (m^3)."""
    fr = np.empty(NODE_FRAME_SIZE)
    wat = np.empty(WATER_STATE_SIZE)
    ho = np.empty(HYDRO_OUT_SIZE)
    _node_eval(hp, kind, mparams, t, x_s, v_s, fr, wat, ho)
    off = int(hp[2])
    shape = hp[NODE_HEADER:off]
    swl = hp[off + 3]
    vt = total_volume_m3(shape)
    out[0] = wat[0]
    out[1] = ho[7]
    out[2] = ho[6] / vt
    for i in range(3):  # R^T F_e, R^T drag_e
        out[3 + i] = fr[6 + i] * ho[0] + fr[9 + i] * ho[1] + fr[12 + i] * ho[2]
        out[6 + i] = ho[3 + i]
        out[11 + i] = fr[6 + i] * ho[14] + fr[9 + i] * ho[15] + fr[12 + i] * ho[11]
    out[9] = ho[9]
    out[10] = ho[10]
    # the surface point P_e = (x_e, y_e, swl + eta): P_s = x_s + R^T (P_e - x_e); normal R^T n_e
    dz = swl + wat[0] - fr[2]
    nx = -wat[2]
    ny = -wat[3]
    nn = 1.0 / math.sqrt(nx * nx + ny * ny + 1.0)
    for i in range(3):
        out[14 + i] = x_s[i] + fr[12 + i] * dz
        out[17 + i] = (fr[6 + i] * nx + fr[9 + i] * ny + fr[12 + i]) * nn
    out[20] = swl
    out[21] = vt


@njit
def buoyancy_potential_j(shape: np.ndarray, h: float) -> float:
    """The buoyancy's potential U_b(h) = rho g int_0^h V(s) ds (J) at submergence h (0 in the air):
    -int B dz along the body's descent under a frozen surface (dU_b/dh = rho g V(h) = B, dh = -dz).
    Box and cylinder: rho g A_p h^2 / 2 up to H, then + rho g A_p H (h - H); sphere: rho g pi (R h^3 / 3
    - h^4 / 12) up to 2 R, then + rho g V (h - 2 R)."""
    geo = geo_piece(shape, h)
    if geo == GEO_DRY:
        return 0.0
    kind = int(shape[S_KIND])
    a = shape[S_A]
    top = 2.0 * a if kind == SHAPE_SPHERE else shape[S_H]
    s = top if geo == GEO_FULL else (h if h < top else top)
    s = s if s > 0.0 else 0.0
    if kind == SHAPE_SPHERE:
        u = math.pi * (a * s * s * s / 3.0 - s * s * s * s / 12.0)
        if h > s or geo == GEO_FULL:
            u += 4.0 / 3.0 * math.pi * a * a * a * (h - s)
    else:
        ap = math.pi * a * a if kind == SHAPE_VERTICAL_CYLINDER else a * shape[S_B]
        u = 0.5 * ap * s * s
        if h > s or geo == GEO_FULL:
            u += ap * top * (h - s)
    return float(shape[S_RHO] * shape[S_G] * u)


@njit
def node_energy_j(hp: np.ndarray, kind: int, mparams: np.ndarray, t: float, x_s: np.ndarray,
                  v_s: np.ndarray) -> float:
    """The water's part of the load node's energy (J) at ``x_s``, ``v_s`` (support frame), to add to
    the load's 1/2 m v^2 + m g z (+ elastic): the added mass's kinetic energy 1/2 v_s^T A v_s (A =
    R^T diag(A11, A22, A33) R of :func:`node_force`) and the buoyancy's potential
    :func:`buoyancy_potential_j` at the node's submergence.  With a fixed support (the support frame
    is the inertial seakeeping frame) the total's rate is the strings' power plus
    :func:`node_power_w`'s total (the module doc, "Energy"); NaN for a support form without a place."""
    fr = np.empty(NODE_FRAME_SIZE)
    wat = np.empty(WATER_STATE_SIZE)
    ho = np.empty(HYDRO_OUT_SIZE)
    _node_eval(hp, kind, mparams, t, x_s, v_s, fr, wat, ho)
    kin = 0.0
    for k in range(3):  # (R v_s)_k: the velocity along level axis k
        rv = fr[6 + 3 * k] * v_s[0] + fr[7 + 3 * k] * v_s[1] + fr[8 + 3 * k] * v_s[2]
        kin += ho[3 + k] * rv * rv
    return 0.5 * kin + buoyancy_potential_j(hp[NODE_HEADER:int(hp[2])], ho[7])


@njit
def _slam_power_w(shape: np.ndarray, ho: np.ndarray, wat: np.ndarray, v: np.ndarray, hdot: float) -> float:
    """v . F_slam + 1/2 (dA/dt) v^T v by axis (dA/dt = (dA/dh) hdot with the law's own derivative,
    also where the force drops the term on exit)."""
    vt = total_volume_m3(shape)
    da11 = shape[S_A11] * ho[13] / vt  # the lateral added mass grows with the volume
    da33 = added_mass(shape, ho[7])[1]
    used = 0.0 if (hdot < 0.0 and shape[S_EXIT] == 0.0) else 1.0
    fx = used * da11 * hdot * (wat[4] - v[0])
    fy = used * da11 * hdot * (wat[5] - v[1])
    return float(v[0] * fx + v[1] * fy + v[2] * ho[9]
                 + 0.5 * hdot * (da11 * (v[0] * v[0] + v[1] * v[1]) + da33 * v[2] * v[2]))


@njit
def node_power_w(hp: np.ndarray, kind: int, mparams: np.ndarray, t: float, x_s: np.ndarray, v_s: np.ndarray,
                 out: np.ndarray) -> None:
    """The water's power on the load node (W) in the seakeeping frame, split (module doc, "Energy"):
    out[0] the total = out[1] + out[2] + out[3]; out[1] the drag's v . F_drag; out[2] the momentum
    (slamming) term's v . F_slam + 1/2 (dA/dt) v^T v; out[3] the waves' v . F_inertia (Froude-Krylov
    and added mass on the water's acceleration) + B (deta/dt + v_h . grad eta).  In calm water out[3]
    = 0, out[1] = -1/2 rho C_D A_p |v|^3 <= 0 (per axis), out[2] = -1/2 hdot v^T (dA/dh) v: <= 0 while
    the body enters, and while it leaves with ``slam_on_exit`` off (>= 0 with it on: the added mass's
    momentum returned).  In the air all 0; NaN for a support form without a place."""
    fr = np.empty(NODE_FRAME_SIZE)
    wat = np.empty(WATER_STATE_SIZE)
    ho = np.empty(HYDRO_OUT_SIZE)
    _node_eval(hp, kind, mparams, t, x_s, v_s, fr, wat, ho)
    for i in range(4):
        out[i] = 0.0 * ho[7]  # 0, or NaN where the frame is
    shape = hp[NODE_HEADER:int(hp[2])]
    if math.isnan(ho[7]) or geo_piece(shape, ho[7]) == GEO_DRY:
        return
    v = fr[3:6]
    hdot = wat[1] + v[0] * wat[2] + v[1] * wat[3] - v[2]
    out[1] = v[0] * ho[14] + v[1] * ho[15] + v[2] * ho[11]
    out[2] = _slam_power_w(shape, ho, wat, v, hdot)
    mh = shape[S_RHO] * ho[6] + ho[3]
    out[3] = mh * (v[0] * wat[7] + v[1] * wat[8]) + v[2] * ho[12] + ho[10] * (wat[1] + v[0] * wat[2] + v[1] * wat[3])
    out[0] = out[1] + out[2] + out[3]


def equivalent_slamming_coefficient(shape: np.ndarray, h_m: float) -> float:
    """DNV-RP-H103 section 3.2's C_s = 2 (dA33/dh) / (rho A_p) of the added-mass law at submergence h:
    the slamming force of the law at entry speed v is 1/2 rho C_s A_p v^2."""
    _a, da = _added_mass_py(shape, h_m)
    ap = _geometry_py(shape, h_m)[2]
    return 2.0 * da / (shape[S_RHO] * ap) if ap > 0.0 else 0.0


_added_mass_py = jit.plain(added_mass)
_geometry_py = jit.plain(_geometry)
assert VESSEL_HEADER == 6  # support_to_earth reads the lever arm at params[1:4]


SHAPE_KINDS: dict[str, int] = {v: k for k, v in SHAPE_NAMES.items()}
LAW_NAMES: dict[str, int] = {'volume': LAW_VOLUME, 'karman_sphere': LAW_KARMAN_SPHERE, 'table': LAW_TABLE}
#: Default drag coefficients (vertical, horizontal) per shape: engineering values for a first
#: estimate (a cube face-on ~1.05, a short cylinder in axial flow ~1.0, a sphere at subcritical
#: Reynolds numbers ~0.5; DNV-RP-C205 (2021) App. E and DNV-RP-H103 App. B give the ranges) --
#: give the load's own for a real check.
DEFAULT_CD: dict[int, tuple[float, float]] = {SHAPE_BOX: (1.05, 1.05), SHAPE_VERTICAL_CYLINDER: (1.0, 1.0),
                                             SHAPE_SPHERE: (0.5, 0.5)}
SEAWATER_KGPM3 = 1025.0


def _positive(key: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or value <= 0.0:
        raise ConfigError(key, value, 'a finite number > 0')
    return float(value)


@dataclass(frozen=True)
class LoadShape:
    """The load's shape for the water (module doc): ``kind`` box | vertical_cylinder | sphere;
    ``length_m`` x ``width_m`` for the box, ``radius_m`` for the cylinder and the sphere,
    ``height_m`` for the box and the cylinder; the bottom ``bottom_below_ref_m`` below the load's
    reference point (default: half the height -- the reference point at the body's centre).
    ``None`` coefficients take the defaults of the module doc; ``added_mass_table`` ((h_m,
    A33_kg), ...) with increasing h > 0 sets the law to ``table`` and its last row to A33(inf);
    ``slam_on_exit`` keeps the momentum term while the body leaves the water (module doc)."""

    kind: str
    length_m: float | None = None
    width_m: float | None = None
    radius_m: float | None = None
    height_m: float | None = None
    bottom_below_ref_m: float | None = None
    added_mass_kg: float | None = None
    lateral_added_mass_kg: float | None = None
    cd_vertical: float | None = None
    cd_horizontal: float | None = None
    law: str | None = None
    added_mass_table: tuple[tuple[float, float], ...] = ()
    slam_on_exit: bool = True
    rho_kgpm3: float = SEAWATER_KGPM3
    g_mps2: float = 9.81
    key: str = 'load_shape'
    _params: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        k = self.key
        if not isinstance(self.slam_on_exit, bool):
            raise ConfigError(f'{k}.slam_on_exit', self.slam_on_exit, 'true or false')
        if self.kind not in SHAPE_KINDS:
            raise ConfigError(f'{k}.kind', self.kind, f'one of {", ".join(SHAPE_KINDS)}')
        kind = SHAPE_KINDS[self.kind]
        a, b, H = self._dimensions(kind)
        rho = _positive(f'{k}.rho_kgpm3', self.rho_kgpm3)
        g = _positive(f'{k}.g_mps2', self.g_mps2)
        bottom = 0.5 * H if self.bottom_below_ref_m is None else self.bottom_below_ref_m
        if isinstance(bottom, bool) or not isinstance(bottom, (int, float)) or not math.isfinite(bottom):
            raise ConfigError(f'{k}.bottom_below_ref_m', bottom, 'a finite number (m)')
        vals = self._coefficients(kind, a, b, H, rho)
        th, ta = self._table()
        if ta is not None:
            if self.added_mass_kg is not None and self.added_mass_kg != float(ta[-1]):
                raise ConfigError(f'{k}.added_mass_kg', self.added_mass_kg,
                                  f'the table\'s last A33 ({ta[-1]:g} kg) or nothing, with added_mass_table')
            vals['added_mass_kg'] = float(ta[-1])
        p = shape_params(kind, a, b, H, bottom_below_ref_m=float(bottom),
                         added_mass_kg=vals['added_mass_kg'], lateral_added_mass_kg=vals['lateral_added_mass_kg'],
                         cd_vertical=vals['cd_vertical'], cd_horizontal=vals['cd_horizontal'], rho_kgpm3=rho,
                         g_mps2=g, law=self._law(kind, ta is not None), slam_on_exit=bool(self.slam_on_exit),
                         table_h_m=th, table_a33_kg=ta)
        object.__setattr__(self, '_params', p)

    def _dimensions(self, kind: int) -> tuple[float, float, float]:
        """(a, b, H) of the packed parameters, each given dimension checked, no other one given."""
        need = {SHAPE_BOX: ('length_m', 'width_m', 'height_m'),
                SHAPE_VERTICAL_CYLINDER: ('radius_m', 'height_m'), SHAPE_SPHERE: ('radius_m',)}[kind]
        dims = {}
        for name in ('length_m', 'width_m', 'radius_m', 'height_m'):
            v = getattr(self, name)
            if name in need:
                dims[name] = _positive(f'{self.key}.{name}', v)
            elif v is not None:
                raise ConfigError(f'{self.key}.{name}', v, f'no {name} for a {self.kind} (it takes {", ".join(need)})')
        if kind == SHAPE_BOX:
            return dims['length_m'], dims['width_m'], dims['height_m']
        if kind == SHAPE_VERTICAL_CYLINDER:
            return dims['radius_m'], dims['radius_m'], dims['height_m']
        return dims['radius_m'], dims['radius_m'], 2.0 * dims['radius_m']

    def _coefficients(self, kind: int, a: float, b: float, H: float, rho: float) -> dict[str, float]:
        """The added masses and drag coefficients: given (finite, >= 0) or the defaults."""
        a33_def, a11_def = default_added_mass_kg(kind, a, b, H, rho)
        cdv_def, cdh_def = DEFAULT_CD[kind]
        vals = {}
        for name, default in (('added_mass_kg', a33_def), ('lateral_added_mass_kg', a11_def),
                              ('cd_vertical', cdv_def), ('cd_horizontal', cdh_def)):
            v = getattr(self, name)
            if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v)
                                  or v < 0.0):
                raise ConfigError(f'{self.key}.{name}', v, 'a finite number >= 0')
            vals[name] = default if v is None else float(v)
        return vals

    def _table(self) -> tuple[np.ndarray | None, np.ndarray | None]:
        """The added-mass table's (h, A33) columns, checked, or (None, None)."""
        table = tuple(self.added_mass_table)
        if not table:
            return None, None
        key = f'{self.key}.added_mass_table'
        try:
            arr = np.array(table, dtype=float).reshape(-1, 2)
        except (TypeError, ValueError):
            raise ConfigError(key, table, 'rows [h_m, A33_kg]') from None
        if not (np.all(np.isfinite(arr)) and arr[0, 0] > 0.0 and np.all(np.diff(arr[:, 0]) > 0.0)
                and np.all(arr[:, 1] >= 0.0)):
            raise ConfigError(key, table, 'rows [h_m, A33_kg] with h > 0 increasing and A33 >= 0')
        return arr[:, 0].copy(), arr[:, 1].copy()

    def _law(self, kind: int, has_table: bool) -> int:
        """The added-mass law's code: given, or table / karman_sphere (a sphere) / volume."""
        name = self.law if self.law is not None else (
            'table' if has_table else ('karman_sphere' if kind == SHAPE_SPHERE else 'volume'))
        sphere_only = name == 'karman_sphere' and kind != SHAPE_SPHERE
        if name not in LAW_NAMES or (name == 'table') != has_table or sphere_only:
            raise ConfigError(f'{self.key}.law', self.law, 'volume, karman_sphere (a sphere only) or table '
                              '(exactly when added_mass_table is given)')
        return LAW_NAMES[name]

    @property
    def params(self) -> np.ndarray:
        """The packed shape parameters (shared, read-only by convention)."""
        return self._params

    @property
    def volume_m3(self) -> float:
        return float(_total_volume_py(self._params))

    @property
    def projected_area_m2(self) -> float:
        """Horizontal projected area (the drag area in heave, the slamming area of the RP)."""
        return float(_geometry_py(self._params, 2.0 * self._params[S_H])[2])

    @property
    def waterplane_area_m2(self) -> float:
        """Water-plane area at half submergence (a prism's at any draft; the sphere's largest)."""
        return float(_geometry_py(self._params, 0.5 * self._params[S_H])[1])

    @property
    def added_mass_inf_kg(self) -> float:
        return float(self._params[S_A33])

    def added_mass_at(self, h_m: float) -> tuple[float, float]:
        """(A33(h), dA33/dh) at submergence h."""
        a, d = _added_mass_py(self._params, float(h_m))
        return float(a), float(d)

    def submerged_volume_m3(self, h_m: float) -> float:
        return float(_geometry_py(self._params, float(h_m))[0])

    def geometry_at(self, h_m: float) -> tuple[float, float, float, float, float, float]:
        """(V, A_w, A_p, A_lat_x, A_lat_y, centroid height above the bottom) at submergence h:
        the submerged volume, water-plane area, projected areas (horizontal, and facing x and y)."""
        o = _geometry_py(self._params, float(h_m))
        return (float(o[0]), float(o[1]), float(o[2]), float(o[3]), float(o[4]), float(o[5]))


_total_volume_py = jit.plain(total_volume_m3)


def _warm_up() -> None:
    wp = np.array([1.0, math.inf, 9.81, 0.0, 1.0, 1.0, 1.0, 0.1, 0.5, 0.0, 1.0, 0.0, 0.0, 1.0])
    out = np.empty(WATER_STATE_SIZE)
    water_state(wp, 0.0, 0.0, -1.0, 0.5, out)
    sh = shape_params(SHAPE_BOX, 1.0, 1.0, 1.0, bottom_below_ref_m=0.5, added_mass_kg=1.0,
                      lateral_added_mass_kg=1.0, cd_vertical=1.0, cd_horizontal=1.0, rho_kgpm3=1025.0,
                      g_mps2=9.81, law=LAW_VOLUME)
    f = np.empty(HYDRO_OUT_SIZE)
    x = np.array([0.0, 0.0, 0.0])
    hydro_at(sh, wp, 0.5, x, x, out, f)
    wavenumber(1.0, 10.0, 9.81)
    bottom_clearance_m(sh, 0.0, 0.1)
    top_clearance_m(sh, 0.0, 0.1)
    water_guards(sh, wp, 0.5, x, np.empty(2))
    vp = np.concatenate(([1.0, 0.0, 0.0, 0.0, 9.81, 1.0], np.ones(37)))
    o = np.empty(15)
    support_to_earth(vp, 0.5, x, x, o)
    earth_to_support(o[6:15], x, np.empty(3))
    hp = node_params(sh, wp)
    for kind, mp in ((MOTION_VESSEL, vp), (MOTION_LINEAR, np.concatenate(([0.0], np.zeros(11), [-9.81],
                                                                          np.zeros(12))))):
        node_force(hp, kind, mp, 0.5, x, x, np.empty(3), np.empty(9))
        node_accel(hp, kind, mp, 0.5, x, x, 1.0, x, x, np.empty(3))
        node_free(hp, kind, mp, 0.5, x, x, 1.0, x, np.empty(3), np.empty(9))
        node_guards(hp, kind, mp, 0.5, x, np.empty(2))
        node_reading(hp, kind, mp, 0.5, x, x, np.empty(NODE_READING_SIZE))
        node_energy_j(hp, kind, mp, 0.5, x, x)
        node_power_w(hp, kind, mp, 0.5, x, x, np.empty(4))
    mass_inverse_3x3(1.0, np.zeros(9), np.empty(9))


jit.on_warm_up('hydro', _warm_up)
