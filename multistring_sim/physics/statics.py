"""Quasi-static string tensions and the stability margin, for any geometry (DESIGN.md).

The one implementation shared by the simulator node, the alerts and the design tools.

Statics at the rest point
-------------------------
Hold the load of mass ``m`` at its rest point ``x0`` (``Geometry.rest_point_m``) while the
support moves.  In the support frame the load feels the apparent force ``m f_app(x0, 0)``
(``SupportState.apparent_accel_mps2``: gravity minus the frame's linear acceleration and the
Euler and centripetal terms at ``x0``; no Coriolis term, the load is not moving).  The strings
taut at rest must supply the *required string force*

    F = -m f_app(x0, 0),        U T = F,

where column ``i`` of ``U`` (3 x k) is the unit vector from the load to anchor ``i``.  With more
strings than the load has degrees of freedom the statics is indeterminate; as for rigid strings
in the core, the tensions are the minimum-norm solution ``T = U^+ F`` -- for the four-string
preset this is exactly eq. (3.9), for the V it is eq. (2.62), for one string ``T = u . F``.
The minimum-norm solution may come out negative: a string that would have to push, i.e. one
that has gone slack and no longer holds the load at its rest point.

When ``F`` does not lie in the span of the taut strings' directions (an acceleration across the
plane of a V, any horizontal acceleration of a single string) no tensions balance it; the
*residual* ``r = F - U T`` (N) is the unbalanced part of the apparent weight, and the load cannot
stay at rest.

Networks (free points between the anchors and the load)
--------------------------------------------------------
A rigging network (the ``hook`` preset: a fall from an anchor to a hook of mass ``m_h``, slings from
the hook to points on the load; or the custom geometry's network form) is held at its rest
configuration: every free point ``p`` (the load is one) at ``x_p`` with mass ``m_p`` needs the
string force ``F_p = m_p (a_p - f_app(x_p, 0))`` from the strings ending on it, where ``a_p`` is the
acceleration of the rest configuration itself (zero unless a winch changes its paid-out length: a
fall paid out at ``L''`` moves the hook and the load at ``-L''`` along the fall).  Stacking the
points' balances,

    A T = F,    column s of A: the unit vector from each free end of string s to its other end,

in the rows of that end's point (an end on the load may sit at an attachment offset from its
reference point: the load does not rotate, so only its translation balances).  As for a single
load, ``T = A^+ F`` (minimum norm) with the residual ``F - A T`` (least squares in the mass-weighted
norm ``sum_p |r_p|^2 / m_p``: where the strings cannot balance the points, what is left is a common
unbalanced acceleration ``alpha`` of the masses, ``r_p = m_p alpha``, and ``|r|`` below is
``sqrt(M sum_p |r_p|^2 / m_p) = M |alpha|``, ``M = sum_p m_p``); for the hook preset the fall's
column is the only one in the hook's rows beside the slings, so the fall carries the total
``(m + m_h) g`` and the slings are the load's own minimum-norm statics (the two-level statics).
With no free point besides the load ``A = U`` and everything above is unchanged.  The weight ``W``
below is then ``M |g|``, so ``|r| / W = |alpha| / |g|`` as for a single load.

Winches
-------
A string wound on a winch has the winch's paid-out length ``L(t)`` as its rest length, so the rest
point moves.  :func:`wound_rest_state` gives the suspension at the current lengths: its rest point
(the lowest point the strings reach, by Newton on the KKT system of the taut set from the rest
point at the start, checked, else solved afresh) and the rest point's velocity and acceleration,
the minimum-norm solutions of the taut strings' length rates ``n_i . v = L_i'`` and
``n_i . a = L_i'' - (|v|^2 - (n_i . v)^2) / L_i`` (``n_i`` the unit vector from anchor ``i`` to the
rest point): exact when the taut directions span space (four strings) or the motion keeps to their
span by symmetry (one string, a V on one winch); elsewhere the minimum norm picks the component
across them.
The margin with winches holds the load at that moving rest point: ``F = m (a - f_app)``, so a
load lowered at a payout acceleration ``a < g`` on one string has ``margin = 1 - a / g``.

Rigid-body load
---------------
A load that is a rigid body (``body.BodySpec``: mass m, CoG, inertia, lifting points; kernel_api's
``Scenario.body``) hangs at the pose of least potential energy under level gravity, support fixed:
:func:`body_rest` (``body_rest_of`` for a body and a geometry given apart).  Generalised coordinates:
the CoG ``x``, a rotation ``phi`` (body axes) about the present attitude ``R`` (``R exp([phi]x)``) and
each other free point (a hook); a string's end on lifting point k is at ``x + R r_k``, its Jacobian
``[I, -R [r_k]x]`` and its second derivative in phi ``1/2 (f' r^T + r f'^T) - (f' . r) I``
(``f' = R^T f``, for the Hessian of ``f . P``).  Rigid strings: the constraints ``|d_s| <= L_s``;
scipy's SLSQP from the body hung level below its strings finds the minimum (a local one: the stable
rest next to level), Newton on the KKT system of the strings taut there
(``grad V + sum mu_s grad c_s = 0``, ``c_s = (|d_s|^2 - L_s^2) / 2 = 0``, each step re-linearised
at phi = 0; least-squares steps where the pose or the multipliers are not unique) polishes it to
round-off.  The tensions are then the pull-only minimum-norm solution of the generalised balance
``sum_s T_s d|d_s|/dq = -dV/dq`` over the taut strings (``T_s = mu_s L_s`` where unique; several
slings through one point are statically indeterminate and take the minimum norm, as the point load's
strings do: a body whose lifting points are all at its CoG has the point load's tensions).  Elastic
strings (``T = k (|d| - L)+``, ``k = EA / L``): Newton with backtracking on the potential energy of
the weights and the springs, from the rigid rest with its taut strings held as two-way springs,
then every string one-way.  The pose is checked (no rigid string overstretched, the tensions balance
the weights to 1e-8 of the weight) or refused with a ConfigError.

The body's margin (:func:`body_margin_report`) is the point load's definition at the rest pose: the
body (and every free point) held there, in the support frame, needs the generalised force
``Q = [m (f_app(x, 0) - a), -(I R^T dw + W x I W), m_p (f_app(x_p, 0) - a)]`` (``W = R^T w``: held at
rest the body turns with the frame, Euler's equations; ``a`` the rest configuration's own acceleration);
the quasi-static tensions are the minimum-norm solution of ``sum_s T_s d|d_s|/dq = Q`` over the strings
taut at rest (least squares in the norm ``r^T M^-1 r``, ``M = diag(m, I, m_p)``), the static ones that of
level gravity, and ``margin_T``, the residual ``sqrt(M_total r^T M^-1 r)`` and the margin follow as below.

Free modes (a body that turns).  Where the rest pose cannot balance Q (the torque of the frame's rotation on
a body hung from one hook: the slings' torque about the CoG is (hook - CoG) x their resultant, zero while it is
vertical) and the swung equilibrium does not either, the body is taken at the quasi-static pose next to its rest
under Q held fixed in the support frame: Newton on the KKT system of the strings taut at rest
(``-Q + sum mu_s grad c_s = 0``, ``c_s = 0``) over the *stiff* modes.  The *free modes* of the taut set -- pose
directions that change no taut string's length and have no stiffness (the rest's reduced Hessian below 1e-5 of
its largest: a hook rig's yaw about the vertical through the hook, a spin on one string about it) -- take no
step: the load along them is taken by the body's acceleration along them, which is motion, not a loss of
support, and no residual.  The strings keep their lengths while it accelerates, so their tensions are
``mu L + dT``, ``(A^T M^-1 A) dT = A^T M^-1 r_free``.  So a body on a hook rig pitches by ~ I dw / (m g h) and
its margin is continuous in dw (1 at dw = 0); a pure yaw acceleration about the vertical through the hook and
the CoG of a body whose vertical is a principal axis leaves the margin at 1.

Stability margin
----------------
With ``T_s`` the static tensions at rest, level, under the same gravity magnitude,

    margin_T = min_i  T_i / T_s,i                over the strings taut at rest,

is 1 at rest and 0 when a string is about to go slack; for the V it is
``1 + Y''/g - |X''| / (g tan alpha)`` and it is negative exactly when eq. (2.63) holds.
Where the taut strings cannot balance the apparent weight at the rest point (its required force
``F`` leaves a residual ``r = F - U T``: any horizontal acceleration of a single string or of a hook
rig's fall, a V accelerated across its plane), the load does not stay there: it swings, every string
taut, to the equilibrium under the apparent gravity.  That *swung equilibrium* is taken when the rig can
turn rigidly about its anchors -- all taut strings from one anchor point (turned by the least rotation
that brings the static resultant onto the required one) or from anchors on one line (turned about that
line until the resultants' parts across it align) -- and the turn is at most 90 deg: the unit vectors
of the taut strings turn with the rig (``swing_rotation``), the tensions are the minimum-norm solution
there and ``margin_T`` is taken from them (``MarginReport.swung``).  So a single string or a hook rig
has ``margin = |g_a| / g`` (every tension times ``|g_a| / g``, ``g_a = F / m`` the apparent gravity),
and a V has ``g' / g - |X''| / (g tan alpha)`` with ``g' = sqrt(g^2 + Y''^2)`` (eq. 2.63 in the swung
plane; ``Y''`` across it).  The field is taken uniform over the swing: the resultant of the required
forces at the rest configuration (with the Euler and centripetal terms there) shared by mass,
``F_p = m_p sum_q F_q / M`` (a body's torque from the frame's rotation kept as it is).  Elsewhere --
anchors spanning a plane (then the taut strings span space and balance any F unless too few are
taut), a turn of more than 90 deg (the apparent gravity above the rest's horizontal: the strings go
slack on the way), a swing that would overstretch a string slack at rest -- the residual enters as
follows (the precise combination):

    margin = margin_T                            if |r| <= RESIDUAL_TOL * W
    margin = min(margin_T, -|r| / W)             otherwise,

where ``W = m |g|`` is the load's weight (``|g|`` the magnitude of the support state's gravity): the
unbalanced fraction of the weight, negative.

A string that is taut at rest but carries no static tension (``T_s,i <= STATIC_ZERO_TOL * W``,
e.g. a horizontal string exactly reaching the rest point) has no ratio; it is left out of
``margin_T`` while its quasi-static tension is >= 0 and contributes ``T_i / W`` (< 0) when it
would have to push.  Strings slack at rest carry nothing and never enter the margin.

Water
-----
A load in the water (the load node's water, physics/hydro.py) moves by ``(m I + A) a = m f_app + T + F``
in the support frame, ``F = force - A a_frame`` (``force`` the explicit hydrodynamic force: buoyancy under
the instantaneous surface, Froude-Krylov, added mass on the water's acceleration, slamming, drag; ``A`` the
added mass; ``a_frame = gravity - f_app(x, 0)`` the frame's acceleration at the load).  Held at its rest
point, moving with the rest configuration at ``a``, the strings must exert on it

    F_load = m (a - f_app(x0, 0)) + A (a + a_frame) - force          (:class:`WaterLoad`)

-- its weight in water, and the frame's acceleration acting on the added mass too -- with the water's
force as it is now (the snapshot's ``water.force_n`` and ``added_mass_kg``).  The static reference is the
load at rest in still water, the support at rest: its weight in water ``m g - B_static``
(``WaterLoad.static_buoyancy_n``), in the static tensions and in ``W = M |g| - B_static`` (a load that floats
at rest, ``B_static >= M |g|``, hangs on no string: refused).  So a fully submerged load on a V under a
level support acceleration (X'', Z'') in calm water has ``margin = 1 + (m + A33) Z'' / W' - (m + A11) |X''|
/ (W' tan alpha)``, ``W' = m g - rho g V`` (eq. 2.63 with the weight in water and the added masses on the
accelerations).  The swung equilibrium's static resultant is the weight in water; over a rig with other
free points the apparent gravity is still shared by mass.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from functools import lru_cache
from itertools import combinations
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import nnls

from ..errors import ConfigError
from .geometry import REST_TAUT_TOL_M, Geometry, Vec3, custom, kkt_rest_newton
from .kinematics import SupportState

__all__ = ['MAX_HOLDING_STRINGS', 'BodyRest', 'body_rest', 'body_rest_of',
           'RESIDUAL_TOL', 'STATIC_ZERO_TOL', 'MarginReport', 'Network', 'holding_tensions',
           'margin_report', 'network_margin_report', 'network_of', 'network_quasi_static', 'network_static_tensions',
           'quasi_static_solution', 'quasi_static_tensions', 'required_string_force_n', 'stability_margin',
           'body_apparent_force', 'body_margin_report',
           'network_fall', 'network_rest_positions', 'static_tensions', 'taut_at_rest', 'wound_margin_report',
           'wound_rest_state', 'WaterLoad']

FloatArray = NDArray[np.float64]

#: A residual below this fraction of the load's weight is round-off, not an unbalanced force.
RESIDUAL_TOL = 1e-9
#: A static tension below this fraction of the load's weight counts as zero (no ratio).
STATIC_ZERO_TOL = 1e-12


@dataclass(frozen=True)
class MarginReport:
    """Quasi-static statics of a suspension under one support state (SI).

    Tensions are per string of the geometry, in its order (0 for strings slack at rest).
    ``limiting_string`` names the string that sets ``margin`` (``None`` when the unbalanced
    residual sets it); ``balanced`` is False when the taut strings cannot hold the load at rest.
    ``required_force_n`` and ``residual_n`` are the load's; ``residual_norm_n`` is the residual's
    size over every free point of a network (the load's alone without free points).
    """

    names: tuple[str, ...]
    tensions_n: tuple[float, ...]
    static_tensions_n: tuple[float, ...]
    required_force_n: Vec3
    residual_n: Vec3
    weight_n: float
    tension_margin: float
    margin: float
    limiting_string: str | None
    balanced: bool
    residual_norm_n: float | None = None
    #: The taut strings could not balance the apparent weight at rest: the tensions (and the margin) are
    #: those of the equilibrium the suspension swings to (module docstring, "swung equilibrium").
    swung: bool = False

    @property
    def residual_fraction(self) -> float:
        """|r| / W: the unbalanced part of the apparent weight as a fraction of the weight."""
        if self.residual_norm_n is not None:
            return self.residual_norm_n / self.weight_n
        r = self.residual_n
        return math.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]) / self.weight_n

    def tension(self, name: str) -> float:
        return self.tensions_n[self.names.index(name)]


@dataclass(frozen=True)
class WaterLoad:
    """The water on the load, for the margin (module docstring, "Water"): ``force_n`` the explicit
    hydrodynamic force on the load (N, support frame: buoyancy, Froude-Krylov, added mass on the water's
    acceleration, slamming, drag -- ``Snapshot.water.force_n``), ``added_mass_kg`` (A11, A22, A33, kg,
    level axes, A11 = A22 as the water's laws have them -- ``Snapshot.water.added_mass_kg``) and
    ``static_buoyancy_n`` the buoyancy of the load at its rest point in still water, the support at rest
    (N, the static reference's; :meth:`multistring_sim.motion.water.NodeWater.still_buoyancy_n`)."""

    force_n: Vec3
    added_mass_kg: Vec3 = (0.0, 0.0, 0.0)
    static_buoyancy_n: float = 0.0

    def __post_init__(self) -> None:
        vals = [*self.force_n, *self.added_mass_kg, self.static_buoyancy_n]
        if len(self.force_n) != 3 or len(self.added_mass_kg) != 3 or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in vals):
            raise ConfigError('water', self, 'a finite force (3), added masses (3) and static buoyancy')
        a11, a22, a33 = self.added_mass_kg
        if min(a11, a22, a33) < 0.0 or abs(a11 - a22) > 1e-12 * max(a11, a22, 1.0):
            raise ConfigError('water.added_mass_kg', self.added_mass_kg, 'A11 = A22 >= 0 and A33 >= 0 (kg)')
        if self.static_buoyancy_n < 0.0:
            raise ConfigError('water.static_buoyancy_n', self.static_buoyancy_n, 'a buoyancy >= 0 (N)')

    @classmethod
    def of_reading(cls, reading: Any, static_buoyancy_n: float) -> WaterLoad:
        """From a snapshot's water (motion/water.py's NodeWaterReading) and the static buoyancy."""
        f, a = reading.force_n, reading.added_mass_kg
        return cls((float(f[0]), float(f[1]), float(f[2])), (float(a[0]), float(a[1]), float(a[2])),
                   float(static_buoyancy_n))

    def added_mass_matrix(self, gravity_mps2: Sequence[float]) -> FloatArray:
        """A = R^T diag(A11, A11, A33) R in the support frame: A11 I + (A33 - A11) n n^T, n the level
        vertical in support axes (-gravity / |gravity|)."""
        g = np.asarray(gravity_mps2, dtype=float)
        n = -g / float(np.linalg.norm(g))
        a11, _, a33 = self.added_mass_kg
        out: FloatArray = a11 * np.eye(3) + (a33 - a11) * np.outer(n, n)
        return out

    def required_force_n(self, support_state: SupportState, position_m: Vec3,
                         accel_mps2: FloatArray | None = None) -> FloatArray:
        """The water's part of the force the strings must exert on the load held at ``position_m`` (moving
        with the rest configuration at ``accel_mps2``): A (a + a_frame) - force_n, a_frame = gravity -
        f_app(x, 0) the frame's acceleration there (the load's equation (m I + A) a = m f_app + T + F with
        F = force - A a_frame, physics/hydro.py)."""
        f = np.asarray(support_state.apparent_accel_mps2(position_m, (0.0, 0.0, 0.0)), dtype=float)
        a = np.asarray(support_state.gravity_mps2, dtype=float) - f
        if accel_mps2 is not None:
            a = a + np.asarray(accel_mps2, dtype=float)
        out: FloatArray = self.added_mass_matrix(support_state.gravity_mps2) @ a - np.asarray(self.force_n, dtype=float)
        return out


@dataclass(frozen=True)
class Network:
    """A rigging network at its rest configuration, as the statics sees it (SI, support frame).

    ``points``: the free points, the load first (``masses_kg``, ``positions_m`` at rest);
    ``anchors_m``: the fixed ends.  Each string ``s`` joins ``ends[s] = (a, b)``: ``i >= 0`` is free
    point ``i``, ``i < 0`` is anchor ``-1 - i``; ``offsets_m[s]`` are its ends' attachment offsets
    from their points (zero on anchors and point masses), ``rest_lengths_m[s]`` its rest length.
    """

    points: tuple[str, ...]
    masses_kg: tuple[float, ...]
    positions_m: tuple[Vec3, ...]
    anchors_m: tuple[Vec3, ...]
    names: tuple[str, ...]
    ends: tuple[tuple[int, int], ...]
    offsets_m: tuple[tuple[Vec3, Vec3], ...]
    rest_lengths_m: tuple[float, ...]

    def __post_init__(self) -> None:
        n_p, n_a = len(self.points), len(self.anchors_m)
        if not n_p or len(self.masses_kg) != n_p or len(self.positions_m) != n_p:
            raise ConfigError('network.points', self.points, 'at least the load, with one mass and position each')
        for m in self.masses_kg:
            _check_mass(m)
        if not (len(self.names) == len(self.ends) == len(self.offsets_m) == len(self.rest_lengths_m)) or \
                not self.names:
            raise ConfigError('network.strings', self.names, 'strings with two ends, offsets and a rest length each')
        for name, (a, b) in zip(self.names, self.ends, strict=True):
            for e in (a, b):
                if not -n_a <= e < n_p:
                    raise ConfigError(f'network.strings.{name}', (a, b), f'ends among {n_p} points and {n_a} anchors')
            if a == b or (a < 0 and b < 0):
                raise ConfigError(f'network.strings.{name}', (a, b), 'two different ends, at least one free')

    def end_position(self, s: int, which: int) -> FloatArray:
        e = self.ends[s][which]
        base = self.anchors_m[-1 - e] if e < 0 else self.positions_m[e]
        out: FloatArray = np.asarray(base, dtype=float) + np.asarray(self.offsets_m[s][which], dtype=float)
        return out

    @property
    def load_m(self) -> float:
        return self.masses_kg[0]


def _single_load_network(geometry: Geometry, m: float) -> Network:
    zero = (0.0, 0.0, 0.0)
    return Network(points=('load',), masses_kg=(m,), positions_m=(geometry.rest_point_m,),
                   anchors_m=tuple(s.anchor_m for s in geometry.strings), names=geometry.names,
                   ends=tuple((-1 - i, 0) for i in range(len(geometry.strings))),
                   offsets_m=tuple((zero, zero) for _ in geometry.strings),
                   rest_lengths_m=tuple(float(s.rest_length_m) for s in geometry.strings))


@lru_cache(maxsize=256)
def network_of(geometry: Geometry, mass_kg: float) -> Network:
    """The statics' network of a geometry: the load (and, for a rigging network, its intermediate free
    points ``Geometry.points``, with their rest positions) and every string between its ends (an
    anchor, a point or the load: ``StringSpec.from_point`` / ``to_point``)."""
    m = _check_mass(mass_kg)
    points = tuple(getattr(geometry, 'points', ()))
    zero = (0.0, 0.0, 0.0)
    if not points and all(getattr(s, 'from_point', None) is None for s in geometry.strings):
        return _single_load_network(geometry, m)
    index = {'load': 0, **{p.name: i + 1 for i, p in enumerate(points)}}
    anchors: list[Vec3] = []
    ends = []
    for st in geometry.strings:
        upper = getattr(st, 'from_point', None)
        if upper is None:
            anchors.append(st.anchor_m)
            a = -len(anchors)
        else:
            a = index[upper]
        ends.append((a, index[getattr(st, 'to_point', 'load')]))
    return Network(points=('load', *(p.name for p in points)), masses_kg=(m, *(float(p.mass_kg) for p in points)),
                   positions_m=(geometry.rest_point_m, *(tuple(p.rest_position_m) for p in points)),
                   anchors_m=tuple(anchors), names=geometry.names, ends=tuple(ends),
                   offsets_m=tuple((zero, zero) for _ in geometry.strings),
                   rest_lengths_m=tuple(float(s.rest_length_m) for s in geometry.strings))


@dataclass(frozen=True)
class _Solver:
    taut: tuple[int, ...]     # indices of the strings taut at rest
    U: FloatArray             # 3P x k: the balance matrix A of the taut strings (U for a single load)
    U_pinv: FloatArray        # k x 3P Moore-Penrose pseudo-inverse
    rest_point_m: FloatArray  # the load's


def _taut_of(net: Network) -> tuple[int, ...]:
    """The strings taut at the network's rest positions (at full length to REST_TAUT_TOL_M)."""
    taut = []
    for s in range(len(net.names)):
        dist = float(np.linalg.norm(net.end_position(s, 1) - net.end_position(s, 0)))
        length = net.rest_lengths_m[s]
        if dist < length - max(REST_TAUT_TOL_M, 1e-9 * length) or dist == 0.0:
            continue
        taut.append(s)
    if not taut:
        raise ConfigError('geometry.strings', list(net.names),
                          'a geometry with at least one string taut at its rest point')
    return tuple(taut)


@lru_cache(maxsize=256)
def _net_solver(net: Network) -> _Solver:
    taut = _taut_of(net)
    cols = []
    n_p = len(net.points)
    for s in taut:
        d = net.end_position(s, 1) - net.end_position(s, 0)
        u = d / float(np.linalg.norm(d))  # from end a to end b
        col = np.zeros(3 * n_p)
        a, b = net.ends[s]
        if a >= 0:
            col[3 * a:3 * a + 3] += u      # pulls end a towards b
        if b >= 0:
            col[3 * b:3 * b + 3] -= u      # pulls end b towards a
        cols.append(col)
    A: FloatArray = np.array(cols, dtype=float).T
    pinv: FloatArray
    if n_p == 1:
        pinv = np.asarray(np.linalg.pinv(A), dtype=np.float64)
    else:  # least squares in the mass-weighted norm sum_p |r_p|^2 / m_p (the same T wherever A T = F holds)
        w = np.repeat(1.0 / np.sqrt(np.asarray(net.masses_kg, dtype=float)), 3)
        pinv = np.asarray(np.linalg.pinv(w[:, None] * A) * w[None, :], dtype=np.float64)
    return _Solver(taut, A, pinv, np.asarray(net.positions_m[0], dtype=float))


def _solver(geometry: Geometry) -> _Solver:
    return _net_solver(network_of(geometry, 1.0))


def _check_mass(mass_kg: float) -> float:
    if isinstance(mass_kg, bool) or not isinstance(mass_kg, (int, float)) or not (
            math.isfinite(mass_kg) and mass_kg > 0.0):
        raise ConfigError('mass_kg', mass_kg, 'a finite mass > 0 in kg')
    return float(mass_kg)


def taut_at_rest(geometry: Geometry) -> tuple[str, ...]:
    """Names of the strings taut at the rest point (the ones that carry the static load): the distance test
    alone (no balance matrix: the monitor asks every tick, and a wound geometry is new each tick)."""
    return tuple(geometry.names[i] for i in _taut_of(network_of(geometry, 1.0)))


def network_required_force_n(net: Network, support_state: SupportState,
                             point_accels_mps2: FloatArray | None = None, water: WaterLoad | None = None) -> FloatArray:
    """F_p = m_p (a_p - f_app(x_p, 0)) stacked over the free points (N, 3P): what the strings must exert;
    with ``water``, + its :meth:`WaterLoad.required_force_n` on the load (module docstring, "Water")."""
    n_p = len(net.points)
    F = np.empty(3 * n_p)
    for p in range(n_p):
        f = support_state.apparent_accel_mps2(net.positions_m[p], (0.0, 0.0, 0.0))
        F[3 * p:3 * p + 3] = -net.masses_kg[p] * np.array(f, dtype=float)
    if point_accels_mps2 is not None:
        acc = np.asarray(point_accels_mps2, dtype=float).reshape(-1)
        if acc.shape != (3 * n_p,) or not np.all(np.isfinite(acc)):
            raise ConfigError('point_accels_mps2', point_accels_mps2, f'{3 * n_p} finite accelerations (3 per point)')
        F += np.repeat(np.asarray(net.masses_kg, dtype=float), 3) * acc
    if water is not None:
        F[0:3] += water.required_force_n(support_state, net.positions_m[0],
                                         None if point_accels_mps2 is None else acc[0:3])
    if not np.all(np.isfinite(F)):
        raise ConfigError('support_state', support_state, 'finite accelerations and gravity')
    return F


def required_string_force_n(geometry: Geometry, mass_kg: float, support_state: SupportState) -> FloatArray:
    """F = -m f_app(x0, 0): the force the strings must exert on the load held at rest (N)."""
    return network_required_force_n(network_of(geometry, _check_mass(mass_kg)), support_state)


def _net_solve(net: Network, F: FloatArray) -> tuple[FloatArray, FloatArray]:
    s = _net_solver(net)
    t_taut = s.U_pinv @ F
    residual = F - s.U @ t_taut
    tensions = np.zeros(len(net.names))
    tensions[list(s.taut)] = t_taut
    return tensions, residual


def network_quasi_static(net: Network, support_state: SupportState,
                         point_accels_mps2: FloatArray | None = None,
                         water: WaterLoad | None = None) -> tuple[FloatArray, FloatArray]:
    """(tensions N per string, residual N over the points, 3P): minimum-norm statics ``A T = F``."""
    return _net_solve(net, network_required_force_n(net, support_state, point_accels_mps2, water))


def quasi_static_solution(geometry: Geometry, mass_kg: float,
                          support_state: SupportState) -> tuple[FloatArray, FloatArray]:
    """(tensions N per string, residual N 3-vector): minimum-norm statics ``U T = F`` at rest.

    Eq. (2.62) for the V, eq. (3.9) for the four-string preset.  Tensions may be negative (the
    string would have to push: it has gone slack).  The residual ``F - U T`` is nonzero when the
    taut strings cannot balance ``F`` at all.
    """
    return network_quasi_static(network_of(geometry, _check_mass(mass_kg)), support_state)


def quasi_static_tensions(geometry: Geometry, mass_kg: float, support_state: SupportState) -> FloatArray:
    """Tensions (N, per string) if the load stayed at its rest point under ``support_state``."""
    return quasi_static_solution(geometry, mass_kg, support_state)[0]


def _check_g(gravity_mps2: float) -> float:
    if isinstance(gravity_mps2, bool) or not isinstance(gravity_mps2, (int, float)) or not (
            math.isfinite(gravity_mps2) and gravity_mps2 > 0.0):
        raise ConfigError('gravity_mps2', gravity_mps2, 'a finite g > 0 in m/s^2')
    return float(gravity_mps2)


def network_static_tensions(net: Network, gravity_mps2: float, static_buoyancy_n: float = 0.0) -> FloatArray:
    """Tensions (N, per string) of the network at rest, level support, gravity ``g`` along -z; the load
    buoyed by ``static_buoyancy_n`` (N, still water: its weight in water m g - B)."""
    g = _check_g(gravity_mps2)
    F = np.zeros(3 * len(net.points))
    F[2::3] = np.asarray(net.masses_kg, dtype=float) * g
    F[2] -= static_buoyancy_n
    return _net_solve(net, F)[0]


def static_tensions(geometry: Geometry, mass_kg: float, gravity_mps2: float,
                    static_buoyancy_n: float = 0.0) -> FloatArray:
    """Tensions (N, per string) at rest, level support, gravity ``g`` along -z (eq. 2.42, 2.45); the load
    buoyed by ``static_buoyancy_n`` (N)."""
    _check_g(gravity_mps2)
    return network_static_tensions(network_of(geometry, _check_mass(mass_kg)), gravity_mps2, static_buoyancy_n)


#: Largest number of strings taut at rest for which ``holding_tensions`` enumerates supports.
MAX_HOLDING_STRINGS = 14


def holding_tensions(geometry: Geometry, mass_kg: float,
                     support_state: SupportState) -> tuple[FloatArray, FloatArray]:
    """(tensions N >= 0 per string, residual N): the pull-only statics at the rest point.

    Where the minimum-norm statics needs a string to push, a rigid suspension redistributes:
    the slack string carries nothing and the others hold the load (the thesis's ramp case after
    s3 slackens, where eq. 3.9 would make T3 negative).  This is the minimum-norm solution of
    ``U T = F`` with ``T >= 0``, the convex quadratic programme solved exactly by enumerating
    supports: its optimum is the minimum-norm solution on its own support, so it is the
    smallest of the nonnegative per-support minimum-norm solutions.  When no ``T >= 0``
    balances ``F`` (the load must leave its rest point, or a support accelerating downward
    faster than g), the returned tensions are the nonnegative least-squares ones and the
    residual ``F - U T`` is what they leave unbalanced.  Equals ``quasi_static_tensions`` when
    those are all >= 0.
    """
    F = required_string_force_n(geometry, mass_kg, support_state)
    s = _solver(geometry)
    weight = _check_mass(mass_kg) * float(np.linalg.norm(support_state.gravity_mps2))
    full = np.zeros(len(geometry.strings))
    best = _pull_only_min_norm(s.U, F, weight, list(geometry.names), s.U_pinv)
    full[list(s.taut)] = best
    return full, F - s.U @ best


def _weight_in_water(net: Network, support_state: SupportState, water: WaterLoad | None) -> tuple[float, float]:
    """(|g|, W = M |g| - B_static): the weight the margin is referred to (in water with ``water``)."""
    g_vec = support_state.gravity_mps2
    g = math.sqrt(g_vec[0] ** 2 + g_vec[1] ** 2 + g_vec[2] ** 2)
    if not (math.isfinite(g) and g > 0.0):
        raise ConfigError('support_state.gravity_mps2', g_vec, 'a finite nonzero gravity vector')
    weight = float(sum(net.masses_kg)) * g
    if water is not None:
        if not water.static_buoyancy_n < weight:
            raise ConfigError('water.static_buoyancy_n', water.static_buoyancy_n,
                              f'less than the weight {weight:g} N (a load that floats at rest hangs on no string)')
        weight -= water.static_buoyancy_n
    return g, weight


def network_margin_report(net: Network, support_state: SupportState,
                          point_accels_mps2: FloatArray | None = None, water: WaterLoad | None = None) -> MarginReport:
    """The quasi-static tensions, residual and stability margin of a network (module docstring);
    ``point_accels_mps2`` (3 per free point, the load first): the rest configuration's own
    acceleration (winches), zero when None; ``water``: the water on the load (module docstring, "Water")."""
    g, weight = _weight_in_water(net, support_state, water)
    buoy = 0.0 if water is None else water.static_buoyancy_n
    F = network_required_force_n(net, support_state, point_accels_mps2, water)
    tensions, residual = _net_solve(net, F)
    static = network_static_tensions(net, g, buoy)
    if len(net.points) == 1:
        res_norm = float(np.linalg.norm(residual))
    else:  # the unbalanced acceleration's force on the whole mass: sqrt(M sum_p |r_p|^2 / m_p)
        r2 = (residual.reshape(-1, 3) ** 2).sum(axis=1)
        res_norm = math.sqrt(float(sum(net.masses_kg)) * float((r2 / np.asarray(net.masses_kg, dtype=float)).sum()))
    if res_norm > RESIDUAL_TOL * weight:
        swung = _swung_network(net, F, static, weight, buoy / g)
        if swung is not None:
            return swung
    return _margin_of(net.names, _net_solver(net).taut, tensions, static, F, residual, res_norm, weight,
                      res_norm if len(net.points) > 1 else None)


def margin_report(geometry: Geometry, mass_kg: float, support_state: SupportState,
                  water: WaterLoad | None = None) -> MarginReport:
    """The quasi-static tensions, residual and stability margin (see the module docstring); ``water``:
    the water on the load ("Water")."""
    return network_margin_report(network_of(geometry, _check_mass(mass_kg)), support_state, water=water)


def stability_margin(geometry: Geometry, mass_kg: float, support_state: SupportState,
                     water: WaterLoad | None = None) -> float:
    """min_i T_i(quasi-static) / T_i(static) over the strings taut at rest; negative when unbalanced.

    1 at rest, 0 when a string is about to go slack, < 0 past it; minus the unbalanced fraction
    of the weight where the taut strings cannot balance the apparent weight (module docstring).
    With ``water`` both loads are the weight in water ("Water").
    """
    return margin_report(geometry, mass_kg, support_state, water).margin


#: Newton on the rest point's KKT system stops below this residual (m, and 1 of the gradient).
_REST_NEWTON_TOL = 1e-14


def _rest_by_newton(anchors: FloatArray, lengths: FloatArray, taut: Sequence[int], x0: FloatArray,
                    ) -> FloatArray | None:
    """The lowest reachable point with the strings ``taut`` at full length, by Newton from x0 on
    e_z + sum_i mu_i (x - a_i) = 0, |x - a_i|^2 = L_i^2 (i in taut); None when it does not converge,
    a multiplier comes out negative or another string would be stretched."""
    a_t, l_t = anchors[list(taut)], lengths[list(taut)]
    x, mu, converged = kkt_rest_newton(x0.copy(), a_t, l_t, _REST_NEWTON_TOL * max(1.0, float(l_t.max()) ** 2), 30)
    if not converged:
        return None
    if float(mu.min()) < -1e-9 * float(np.abs(mu).max()):
        return None
    if float((np.linalg.norm(anchors - x, axis=1) - lengths).max()) > 1e-9 * float(lengths.max()):
        return None
    return x


#: The rest point last found for each wound geometry: Newton's start for the next lengths (a winch moves
#: its lengths a little between two calls).
_LAST_REST: dict[Geometry, FloatArray] = {}


@lru_cache(maxsize=4096)
def _wound_geometry(geometry: Geometry, lengths_m: tuple[float, ...]) -> Geometry:
    if lengths_m == tuple(float(s.rest_length_m) for s in geometry.strings):
        return geometry
    specs = tuple(replace(s, rest_length_m=length) for s, length in zip(geometry.strings, lengths_m, strict=True))
    anchors = geometry.anchors_m
    lengths = np.asarray(lengths_m, dtype=float)
    if len(specs) == 1:
        a = specs[0].anchor_m
        return Geometry(geometry.preset, specs, (a[0], a[1], a[2] - lengths_m[0]))
    guess = _LAST_REST.get(geometry)
    x = _rest_by_newton(anchors, lengths, _solver(geometry).taut,
                        np.asarray(geometry.rest_point_m if guess is None else guess, dtype=float))
    if x is None and guess is not None:
        x = _rest_by_newton(anchors, lengths, _solver(geometry).taut, np.asarray(geometry.rest_point_m, dtype=float))
    if x is not None:
        if len(_LAST_REST) >= 64:
            _LAST_REST.clear()
        _LAST_REST[geometry] = x
    if x is None:  # the taut set changed: solve afresh
        rest = custom(geometry.names, [s.anchor_m for s in specs], list(lengths_m)).rest_point_m
    else:
        rest = (float(x[0]), float(x[1]), float(x[2]))
    return Geometry(geometry.preset, specs, rest)


def wound_rest_state(geometry: Geometry, lengths_m: Sequence[float], rates_mps: Sequence[float],
                     accels_mps2: Sequence[float]) -> tuple[Geometry, Vec3, Vec3]:
    """(the geometry at rest lengths ``lengths_m``, its rest point's velocity, its acceleration) for
    strings whose lengths change at ``rates_mps`` and ``accels_mps2`` (0 for strings not wound);
    see the module docstring."""
    n = len(geometry.strings)
    vals = []
    for key, seq in (('lengths_m', lengths_m), ('rates_mps', rates_mps), ('accels_mps2', accels_mps2)):
        v = tuple(float(c) for c in seq)
        if len(v) != n or not all(math.isfinite(c) for c in v):
            raise ConfigError(key, list(seq), f'{n} finite values, one per string')
        vals.append(v)
    lengths, rates, accels = vals
    if min(lengths) <= 0.0:
        raise ConfigError('lengths_m', list(lengths_m), 'rest lengths > 0 m')
    if getattr(geometry, 'points', ()):
        return _wound_network(geometry, lengths, rates, accels)
    g = _wound_geometry(geometry, lengths)
    s = _solver(g)
    x0 = np.asarray(g.rest_point_m, dtype=float)
    N = np.array([(x0 - np.asarray(g.strings[i].anchor_m, dtype=float)) for i in s.taut])
    N /= np.linalg.norm(N, axis=1)[:, None]
    taut = list(s.taut)
    vel: FloatArray = np.linalg.lstsq(N, np.asarray(rates)[taut], rcond=None)[0] if any(rates) else np.zeros(3)
    # d^2/dt^2 |x - a_i| = n_i . a + (|v|^2 - (n_i . v)^2) / d_i = L_i''
    dist = np.array([g.strings[i].rest_length_m for i in taut])
    rhs = np.asarray(accels)[taut] - (float(vel @ vel) - (N @ vel) ** 2) / dist
    acc: FloatArray = np.linalg.lstsq(N, rhs, rcond=None)[0] if np.any(rhs) else np.zeros(3)
    return g, (float(vel[0]), float(vel[1]), float(vel[2])), (float(acc[0]), float(acc[1]), float(acc[2]))


def network_fall(geometry: Geometry) -> int | None:
    """The index of a network's one string from an anchor (its fall, which carries the rest), or None
    when the network hangs from several anchors."""
    anchored = [i for i, st in enumerate(geometry.strings) if getattr(st, 'from_point', None) is None]
    return anchored[0] if len(anchored) == 1 else None


def _moved_fall(geometry: Geometry, lengths: tuple[float, ...], rates: tuple[float, ...],
                accels: tuple[float, ...]) -> int | None:
    """The index of the network's fall when its length moves (None when nothing moves); ConfigError when
    a string other than the fall (the one string from an anchor) moves."""
    fall = network_fall(geometry)
    base = [float(s.rest_length_m) for s in geometry.strings]
    moved = [i for i, (L, L0) in enumerate(zip(lengths, base, strict=True)) if L != L0 or rates[i] or accels[i]]
    if fall is None or any(i != fall for i in moved):
        raise ConfigError('winches', [getattr(s, 'winch', None) for s in geometry.strings],
                          'in a rigging network, a winch on its fall only (the one string from an anchor)')
    return fall if moved else None


def _wound_network(geometry: Geometry, lengths: tuple[float, ...], rates: tuple[float, ...],
                   accels: tuple[float, ...]) -> tuple[Geometry, Vec3, Vec3]:
    """A network whose only wound string is its fall (its one string from an anchor): the whole rest
    configuration hangs from it, so paying it out translates every free point along the fall,
    exactly, at L' and L'' (the fall hangs vertically at rest)."""
    fall = _moved_fall(geometry, lengths, rates, accels)
    if fall is None:
        return geometry, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    base = [float(s.rest_length_m) for s in geometry.strings]
    st = geometry.strings[fall]
    top = np.asarray(st.anchor_m, dtype=float)
    end = getattr(st, 'to_point', 'load')
    at = geometry.rest_point_m if end == 'load' else next(p.rest_position_m for p in geometry.points if p.name == end)
    n = np.asarray(at, dtype=float) - top
    n /= np.linalg.norm(n)  # anchor -> the fall's lower end
    shift = (lengths[fall] - base[fall]) * n

    def moved_by(x: Sequence[float]) -> Vec3:
        return (float(x[0] + shift[0]), float(x[1] + shift[1]), float(x[2] + shift[2]))
    points = tuple(replace(p, rest_position_m=moved_by(p.rest_position_m)) for p in geometry.points)
    specs = tuple(replace(s, rest_length_m=length) if i == fall else s
                  for i, (s, length) in enumerate(zip(geometry.strings, lengths, strict=True)))
    g = replace(geometry, strings=specs, rest_point_m=moved_by(geometry.rest_point_m), points=points)
    v, a = rates[fall] * n, accels[fall] * n
    return g, (float(v[0]), float(v[1]), float(v[2])), (float(a[0]), float(a[1]), float(a[2]))


def wound_margin_report(geometry: Geometry, mass_kg: float, support_state: SupportState,
                        lengths_m: Sequence[float], rates_mps: Sequence[float],
                        accels_mps2: Sequence[float],
                        water: WaterLoad | Callable[[Vec3], WaterLoad] | None = None,
                        ) -> tuple[MarginReport, Geometry, Vec3]:
    """The margin with strings on winches: the load held at the rest point of the current lengths,
    moving with it (module docstring).  Also returns that geometry and the rest point's velocity.
    ``water``: the water on the load ("Water"), or a function of the moved rest point giving it (its
    static buoyancy is that rest point's: ``lambda p: node_water.water_load(motion, snapshot.water, p)``)."""
    g, v, a = wound_rest_state(geometry, lengths_m, rates_mps, accels_mps2)
    net = network_of(g, _check_mass(mass_kg))
    acc = np.tile(np.asarray(a, dtype=float), len(net.points)) if any(a) else None  # every point moves with it
    wl = water(g.rest_point_m) if callable(water) else water
    return network_margin_report(net, support_state, acc, wl), g, v


def _network_hessian(n3: int, taut_ends: Sequence[tuple[int, int]], mu: NDArray[np.floating[Any]]) -> FloatArray:
    """sum_s mu_s d2c_s/dx2 of the taut strings' c_s = (|x_b - x_a|^2 - L_s^2) / 2 (``ends`` as in
    :class:`Network`: an anchor's end, i < 0, has no block)."""
    H = np.zeros((n3, n3))
    for r, (a, b) in enumerate(taut_ends):
        for p_i, sign_i in ((a, -1.0), (b, 1.0)):
            for p_j, sign_j in ((a, -1.0), (b, 1.0)):
                if p_i >= 0 and p_j >= 0:
                    H[3 * p_i:3 * p_i + 3, 3 * p_j:3 * p_j + 3] += mu[r] * sign_i * sign_j * np.eye(3)
    return H


def _polish_network(x: FloatArray, grad: FloatArray, ends: Sequence[tuple[int, int]], L: FloatArray,
                    pos: Any) -> FloatArray:
    """Newton on the KKT system of the strings taut at x (SLSQP stops ~1e-9 m short):
    grad + sum_s mu_s dc_s/dx = 0, c_s = (|x_b - x_a|^2 - L_s^2) / 2 = 0; x unchanged if it fails."""
    n3 = len(x)
    taut = [s_i for s_i, (a, b) in enumerate(ends) if np.linalg.norm(pos(x, b) - pos(x, a)) > L[s_i] - 1e-6]
    if not taut:
        return x
    k = len(taut)

    def jac_c(xx: FloatArray) -> FloatArray:
        J = np.zeros((k, n3))
        for r, s_i in enumerate(taut):
            a, b = ends[s_i]
            d = pos(xx, b) - pos(xx, a)
            if b >= 0:
                J[r, 3 * b:3 * b + 3] += d
            if a >= 0:
                J[r, 3 * a:3 * a + 3] -= d
        return J
    J = jac_c(x)
    mu = np.linalg.lstsq(J.T, -grad, rcond=None)[0]
    best = x
    # converged: the balance to 1e-13 of the weights, each taut string's c to 1e-14 of its L^2 (a few
    # ulps of |d|^2: its length to ~1e-14 of itself; c in m^2 is not measured against the weights)
    tol_f = 1e-13 * max(1.0, float(np.abs(grad).max()))
    tol_c = 1e-14 * np.maximum(1.0, L[taut] ** 2)
    taut_ends = [ends[s_i] for s_i in taut]
    for _ in range(30):
        J = jac_c(x)
        c = np.array([0.5 * (float(np.sum((pos(x, ends[s_i][1]) - pos(x, ends[s_i][0])) ** 2)) - L[s_i] ** 2)
                      for s_i in taut])
        if float(np.abs(grad + J.T @ mu).max()) < tol_f and bool(np.all(np.abs(c) < tol_c)):
            best = x
            break
        F = np.concatenate([grad + J.T @ mu, c])
        K = np.block([[_network_hessian(n3, taut_ends, mu), J.T], [J, np.zeros((k, k))]])
        step = np.linalg.lstsq(K, -F, rcond=None)[0]
        x = x + step[:n3]
        mu = mu + step[n3:]
        best = x
    if not np.all(np.isfinite(best)) or float(mu.min()) < -1e-9 * max(1.0, float(np.abs(mu).max())):
        return x if np.all(np.isfinite(x)) else best
    return best


def network_rest_positions(anchors_m: Sequence[Vec3], masses_kg: Sequence[float],
                           ends: Sequence[tuple[int, int]], rest_lengths_m: Sequence[float],
                           ) -> tuple[Vec3, ...]:
    """The rest configuration of a network under level gravity: the free points' positions (in the
    order of ``masses_kg``) of least potential energy ``sum_p m_p z_p`` with every string no longer
    than its rest length (``ends`` as in :class:`Network`: ``i >= 0`` free point ``i``, ``i < 0``
    anchor ``-1 - i``).  A convex problem (linear objective, convex constraints |x_b - x_a| <= L):
    scipy's SLSQP from every point hung straight below its anchor, then checked.  ConfigError when
    the strings cannot all be met (a point out of every string's reach is refused by the caller)."""
    from scipy.optimize import minimize
    n = len(masses_kg)
    A = np.asarray(anchors_m, dtype=float).reshape(-1, 3)
    m = np.asarray(masses_kg, dtype=float)
    L = np.asarray(rest_lengths_m, dtype=float)

    def pos(x: FloatArray, e: int) -> FloatArray:
        out: FloatArray = A[-1 - e] if e < 0 else x[3 * e:3 * e + 3]
        return out

    # start: breadth-first from the anchors, each point hung its string's length below the end it hangs from
    x0 = np.zeros(3 * n)
    placed: dict[int, FloatArray] = {}
    frontier = [e for e in range(-len(A), 0)]
    known = {e: A[-1 - e] for e in frontier}
    while frontier:
        nxt = []
        for s_i, (a, b) in enumerate(ends):
            for up, down in ((a, b), (b, a)):
                if up in known and down >= 0 and down not in known:
                    known[down] = known[up] - np.array([0.0, 0.0, 0.999 * L[s_i]])
                    placed[down] = known[down]
                    nxt.append(down)
        frontier = nxt
    for p, xp in placed.items():
        x0[3 * p:3 * p + 3] = xp
    grad = np.zeros(3 * n)
    grad[2::3] = m

    cons = []
    for s_i, (a, b) in enumerate(ends):
        def f(x: FloatArray, a: int = a, b: int = b, Ls: float = float(L[s_i])) -> float:
            d = pos(x, b) - pos(x, a)
            return float(Ls * Ls - d @ d)

        def jac(x: FloatArray, a: int = a, b: int = b) -> FloatArray:
            d = pos(x, b) - pos(x, a)
            g = np.zeros(3 * n)
            if b >= 0:
                g[3 * b:3 * b + 3] -= 2.0 * d
            if a >= 0:
                g[3 * a:3 * a + 3] += 2.0 * d
            return g
        cons.append({'type': 'ineq', 'fun': f, 'jac': jac})
    res = minimize(lambda x: float(grad @ x), x0, jac=lambda x: grad, method='SLSQP', constraints=cons,
                   options={'ftol': 1e-14, 'maxiter': 1000})
    x = _polish_network(np.asarray(res.x, dtype=float), grad, ends, L, pos)
    over = max(float(np.linalg.norm(pos(x, b) - pos(x, a)) - L[s_i]) for s_i, (a, b) in enumerate(ends))
    if over > 1e-6:
        raise ConfigError('geometry.strings', list(rest_lengths_m), 'strings whose ends can all be met at rest '
                          f'(the closest attempt overstretches one by {over:.3g} m)')
    return tuple((float(x[3 * p]), float(x[3 * p + 1]), float(x[3 * p + 2])) for p in range(n))


# ---------------------------------------------------------------------------- the rigid-body load

#: A rigid string counts as taut at the body's rest pose within this distance of full length (m).
BODY_TAUT_TOL_M = 1e-7
#: Newton on the body's rest pose stops when the residual of its balance is below this fraction of
#: the weight (N, and N m over the lever arms' scale).
_BODY_NEWTON_TOL = 1e-13
#: Newton on the body's rest pose also stops at a step below this fraction of the longest string (m, rad):
#: converged to round-off.
_BODY_STEP_TOL = 1e-14
#: Most Newton iterations on the body's rest pose.
_BODY_NEWTON_ITERATIONS = 60

Quat = tuple[float, float, float, float]


@dataclass(frozen=True)
class BodyRest:
    """The rest of a rigid-body load under level gravity, fixed support (SI, support frame).

    ``position_m`` the CoG; ``orientation_wxyz`` the attitude (body -> support, scalar first, unit);
    ``tensions_n`` per string (every string of the geometry, 0 when slack); ``points_m`` the rest
    positions of the network's other free points (a hook); ``taut`` the strings taut at rest."""

    position_m: Vec3
    orientation_wxyz: Quat
    tensions_n: dict[str, float]
    points_m: dict[str, Vec3]
    taut: tuple[str, ...]

    @property
    def rotation(self) -> FloatArray:
        """R of the rest attitude (3 x 3, body axes -> support axes)."""
        return _quat_matrix(self.orientation_wxyz)


def _quat_matrix(q: Sequence[float]) -> FloatArray:
    w, x, y, z = (float(c) for c in q)
    s = 2.0 / (w * w + x * x + y * y + z * z)
    return np.array([[1 - s * (y * y + z * z), s * (x * y - w * z), s * (x * z + w * y)],
                     [s * (x * y + w * z), 1 - s * (x * x + z * z), s * (y * z - w * x)],
                     [s * (x * z - w * y), s * (y * z + w * x), 1 - s * (x * x + y * y)]])


def _matrix_quat(R: FloatArray) -> Quat:
    from scipy.spatial.transform import Rotation
    x, y, z, w = Rotation.from_matrix(R).as_quat()
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    return (float(w), float(x), float(y), float(z))


def _expm(phi: FloatArray) -> FloatArray:
    """exp([phi]x): Rodrigues' rotation by the vector phi (rad)."""
    th = float(np.linalg.norm(phi))
    K = _skew(phi)
    if th < 1e-8:
        return np.eye(3) + K + 0.5 * K @ K
    return np.eye(3) + math.sin(th) / th * K + (1.0 - math.cos(th)) / (th * th) * K @ K


def _skew(v: Sequence[float] | FloatArray) -> FloatArray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


@dataclass(frozen=True)
class _BodyNet:
    """A rigging network whose load is a rigid body, in generalised coordinates: the body's 6 (CoG x,
    rotation phi in body axes about the present attitude) first, then 3 per other free point.  String
    ends are ``('anchor', i)``, ``('point', i)`` or ``('body', k)`` (lifting point k)."""

    body: Any                      # body.BodySpec
    anchors_m: FloatArray          # n_a x 3
    point_names: tuple[str, ...]
    point_masses_kg: tuple[float, ...]
    names: tuple[str, ...]
    ends: tuple[tuple[tuple[str, int], tuple[str, int]], ...]
    lengths_m: FloatArray
    stiffness_n_per_m: FloatArray | None   # k per string (elastic), None: rigid

    @property
    def n_coords(self) -> int:
        return 6 + 3 * len(self.point_names)


@dataclass
class _Pose:
    x: FloatArray          # CoG
    R: FloatArray          # attitude
    points: FloatArray     # n_p x 3

    def end(self, net: _BodyNet, e: tuple[str, int]) -> FloatArray:
        kind, i = e
        if kind == 'anchor':
            return np.asarray(net.anchors_m[i], dtype=np.float64)
        if kind == 'point':
            return np.asarray(self.points[i], dtype=np.float64)
        return np.asarray(self.x + self.R @ net.body.arms_m[i], dtype=np.float64)

    def end_jacobian(self, net: _BodyNet, e: tuple[str, int]) -> FloatArray:
        """d(end position) / d(generalised coordinates), 3 x n."""
        J = np.zeros((3, net.n_coords))
        kind, i = e
        if kind == 'point':
            J[:, 6 + 3 * i:9 + 3 * i] = np.eye(3)
        elif kind == 'body':
            J[:, 0:3] = np.eye(3)
            J[:, 3:6] = -self.R @ _skew(net.body.arms_m[i])
        return J

    def end_curvature(self, net: _BodyNet, e: tuple[str, int], f: FloatArray) -> FloatArray:
        """The Hessian of f . (end position) in the generalised coordinates (n x n): nonzero only in the
        rotation block of a lifting point, 1/2 (f' r^T + r f'^T) - (f' . r) I with f' = R^T f."""
        H = np.zeros((net.n_coords, net.n_coords))
        if e[0] == 'body':
            r = net.body.arms_m[e[1]]
            fb = self.R.T @ f
            H[3:6, 3:6] = 0.5 * (np.outer(fb, r) + np.outer(r, fb)) - float(fb @ r) * np.eye(3)
        return H

    def moved(self, step: FloatArray) -> _Pose:
        return _Pose(self.x + step[0:3], self.R @ _expm(step[3:6]), self.points + step[6:].reshape(-1, 3))


def _gravity_gradient(net: _BodyNet, g: float) -> FloatArray:
    """dV/dq of the weights under level gravity g along -z: m g on the CoG's z, m_p g on each point's."""
    grad = np.zeros(net.n_coords)
    grad[2] = net.body.mass_kg * g
    grad[8::3] = np.asarray(net.point_masses_kg, dtype=float) * g
    return grad


def _string_geometry(net: _BodyNet, pose: _Pose, s: int) -> tuple[FloatArray, float, FloatArray]:
    """(d = end b - end a, |d|, d|d|/dq = (J_b - J_a)^T d / |d|) of string s at the pose."""
    a, b = net.ends[s]
    d = pose.end(net, b) - pose.end(net, a)
    r = float(np.linalg.norm(d))
    Jd = pose.end_jacobian(net, b) - pose.end_jacobian(net, a)
    return d, r, Jd.T @ (d / r) if r > 0.0 else np.zeros(net.n_coords)


def _hang_body(net: _BodyNet, placed: dict[tuple[str, int], FloatArray]) -> FloatArray | None:
    """The level body's CoG under the placed ends of its strings: horizontally their mean, as high as
    keeps each lifting point within 0.999 of its string's vertical reach (None: no string reaches it yet)."""
    arms = net.body.arms_m
    hung = [(placed[up], float(net.lengths_m[s]), down[1]) for s, (a, b) in enumerate(net.ends)
            for up, down in ((a, b), (b, a)) if up in placed and up[0] != 'body' and down[0] == 'body']
    if not hung:
        return None
    xy = np.mean([top[0:2] - arms[k][0:2] for top, _, k in hung], axis=0)
    z = max(float(top[2] - arms[k][2]) - 0.999 * math.sqrt(max(L * L - float(np.sum(
        (top[0:2] - xy - arms[k][0:2]) ** 2)), 0.0)) for top, L, k in hung)
    return np.array([xy[0], xy[1], z])


def _start_pose(net: _BodyNet) -> _Pose:
    """The body level, every free end hung from the ends already placed (breadth-first from the anchors):
    a point 0.999 of its string's length below, the body by :func:`_hang_body`."""
    placed: dict[tuple[str, int], FloatArray] = {('anchor', i): a for i, a in enumerate(net.anchors_m)}
    points = np.zeros((len(net.point_names), 3))
    x: FloatArray | None = None
    for _ in range(len(net.names) + 1):
        for s, (a, b) in enumerate(net.ends):
            for up, down in ((a, b), (b, a)):
                if up in placed and down not in placed and down[0] == 'point':
                    placed[down] = points[down[1]] = placed[up] - np.array([0.0, 0.0, 0.999 * net.lengths_m[s]])
        if x is None:
            x = _hang_body(net, placed)
            if x is not None:
                placed.update({('body', k): x + r for k, r in enumerate(net.body.arms_m)})
    if x is None or len(placed) < len(net.anchors_m) + len(net.point_names) + len(net.body.arms_m):
        raise ConfigError('geometry.strings', list(net.names), 'strings that hang the body (and every free point) '
                          'from an anchor')
    return _Pose(x, np.eye(3), points)


def _slsqp_rest(net: _BodyNet, g: float) -> _Pose:
    """Least potential energy with every string no longer than its rest length (SLSQP over the CoG, a
    rotation vector and the points; a local minimum from the level start)."""
    from scipy.optimize import minimize
    start = _start_pose(net)
    grad = _gravity_gradient(net, g) / (net.body.mass_kg * g)
    scale = max(1.0, float(net.lengths_m.max()))

    def pose_of(z: FloatArray) -> _Pose:
        return _Pose(z[0:3], _expm(z[3:6]), z[6:].reshape(-1, 3))

    def gaps(z: FloatArray) -> FloatArray:
        p = pose_of(z)
        return np.array([(float(net.lengths_m[s]) ** 2 - float(np.sum((p.end(net, b) - p.end(net, a)) ** 2)))
                         / scale ** 2 for s, (a, b) in enumerate(net.ends)])

    z0 = np.concatenate([start.x, np.zeros(3), start.points.ravel()])
    res = minimize(lambda z: float(grad @ z), z0, jac=lambda z: grad, method='SLSQP',
                   constraints=[{'type': 'ineq', 'fun': gaps}], options={'ftol': 1e-15, 'maxiter': 2000})
    return pose_of(np.asarray(res.x, dtype=float))


_KktParts = tuple[FloatArray, FloatArray, FloatArray]


def _kkt_parts(net: _BodyNet, pose: _Pose, taut: Sequence[int]) -> _KktParts:
    """What the KKT system of the rigid strings ``taut`` takes from the pose alone: the rows grad c_s, the
    c_s = (|d_s|^2 - L_s^2) / 2 and each string's Hessian of c_s (k x n x n)."""
    n = net.n_coords
    J = np.zeros((len(taut), n))
    Hs = np.zeros((len(taut), n, n))
    c = np.zeros(len(taut))
    for row, s in enumerate(taut):
        a, b = net.ends[s]
        d = pose.end(net, b) - pose.end(net, a)
        Jd = pose.end_jacobian(net, b) - pose.end_jacobian(net, a)
        J[row] = Jd.T @ d
        c[row] = 0.5 * (float(d @ d) - float(net.lengths_m[s]) ** 2)
        Hs[row] = Jd.T @ Jd + pose.end_curvature(net, b, d) - pose.end_curvature(net, a, d)
    return J, c, Hs


def _kkt_of(parts: _KktParts, mu: FloatArray, grad_v: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(residual [grad V + sum mu_s grad c_s ; c_s], Jacobian rows grad c_s, Hessian of the Lagrangian) from
    a pose's :func:`_kkt_parts`."""
    J, c, Hs = parts
    H = np.zeros(Hs.shape[1:])
    for row in range(len(c)):
        H += mu[row] * Hs[row]
    return np.concatenate([grad_v + J.T @ mu, c]), J, H


def _rigid_kkt(net: _BodyNet, pose: _Pose, taut: Sequence[int], mu: FloatArray, grad_v: FloatArray,
               ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(residual [grad V + sum mu_s grad c_s ; c_s], Jacobian rows grad c_s, Hessian of the Lagrangian) of
    the rigid strings ``taut``, c_s = (|d_s|^2 - L_s^2) / 2."""
    return _kkt_of(_kkt_parts(net, pose, taut), mu, grad_v)


#: The most strings left short by SLSQP that :func:`_polish_rigid` tries to leave slack (2^N polishes).
_MAX_DROPPED_SHORT = 6


def _polish_rigid(net: _BodyNet, pose: _Pose, g: float) -> tuple[_Pose, tuple[int, ...]]:
    """Newton on the KKT system of the strings taut at the pose (SLSQP stops ~1e-9 m short); each step
    re-linearised about the present attitude (phi = 0).  Minimum-norm steps where the multipliers or the
    pose are not unique (strings through one point, a turn about the vertical through a hook).

    Strings at length to SLSQP's accuracy need not all be taut at once: two slings from one hook to
    lifting points 1e-8 m apart can both be taut only with the hook on their bisector plane, and four
    equal slings from one hook only to four lifting points on a circle, so with one of them moved by
    1e-8 m the rest has one or two slack by ~1e-8 m.  Where Newton on all of them leaves one
    overstretched (by more than ``_check_rest`` allows), the strings SLSQP left short are dropped, one
    then two and so on (the shortest first, at most ``_MAX_DROPPED_SHORT`` of them considered), and the
    first set whose polish overstretches none is the rest's."""
    taut = tuple(s for s in range(len(net.names))
                 if _string_geometry(net, pose, s)[1] > float(net.lengths_m[s]) - 1e-6 * max(1.0, net.lengths_m[s]))
    if not taut:
        raise ConfigError('geometry.strings', list(net.names), 'strings of which at least one is taut at rest')
    polished = _newton_rigid(net, pose, g, taut)
    limit = 1e-9 * max(1.0, float(net.lengths_m.max()))
    if _overstretch_m(net, polished) <= limit:
        return polished, taut
    return _polish_leaving_short_slack(net, pose, g, taut, limit) or (polished, taut)  # else _check_rest refuses


def _polish_leaving_short_slack(net: _BodyNet, pose: _Pose, g: float, taut: tuple[int, ...], limit: float,
                                ) -> tuple[_Pose, tuple[int, ...]] | None:
    """:func:`_polish_rigid` without some of the strings SLSQP left short (one, then two, ...): the first
    polish that overstretches no string by more than ``limit``, or None."""
    gaps = {s: _string_geometry(net, pose, s)[1] - float(net.lengths_m[s]) for s in taut}
    short = sorted((s for s in taut if gaps[s] < 0.0), key=gaps.__getitem__)[:_MAX_DROPPED_SHORT]
    for dropped in (d for size in range(1, len(short) + 1) for d in combinations(short, size)):
        sub = tuple(t for t in taut if t not in dropped)
        if not sub:
            continue
        try:
            candidate = _newton_rigid(net, pose, g, sub)
        except ConfigError:
            continue
        if _overstretch_m(net, candidate) <= limit:
            return candidate, sub
    return None


def _overstretch_m(net: _BodyNet, pose: _Pose) -> float:
    """The largest amount by which a string at the pose is longer than its rest length (m)."""
    return max(_string_geometry(net, pose, s)[1] - float(net.lengths_m[s]) for s in range(len(net.names)))


def _newton_rigid(net: _BodyNet, pose: _Pose, g: float, taut: tuple[int, ...]) -> _Pose:
    """:func:`_polish_rigid`'s Newton on the strings ``taut``."""
    grad_v = _gravity_gradient(net, g)
    n, k = net.n_coords, len(taut)
    _, J, _ = _rigid_kkt(net, pose, taut, np.zeros(k), grad_v)
    mu: FloatArray = np.asarray(np.linalg.lstsq(J.T, -grad_v, rcond=None)[0], dtype=float)
    tol = _BODY_NEWTON_TOL * float(np.abs(grad_v).max()) * max(1.0, float(net.lengths_m.max()))
    for _ in range(_BODY_NEWTON_ITERATIONS):
        F, J, H = _rigid_kkt(net, pose, taut, mu, grad_v)
        if float(np.abs(F).max()) < tol:
            break
        K = np.block([[H, J.T], [J, np.zeros((k, k))]])
        step = np.linalg.lstsq(K, -F, rcond=None)[0]
        pose = pose.moved(step[:n])
        mu = mu + step[n:]
        if float(np.abs(step[:n]).max()) <= _BODY_STEP_TOL * max(1.0, float(net.lengths_m.max())):
            break
    else:
        raise ConfigError('geometry.strings', list(net.names), 'a body whose rest pose Newton finds (it did not '
                          f'converge in {_BODY_NEWTON_ITERATIONS} iterations)')
    return pose


def _elastic_energy(net: _BodyNet, pose: _Pose, g: float, bilateral: frozenset[int] = frozenset(),
                    ) -> tuple[float, FloatArray, FloatArray]:
    """(V, dV/dq, d2V/dq2) of the weights and the elastic strings, T = k (|d| - L) where |d| > L (and
    where shorter for the strings ``bilateral``, held as two-way springs while Newton starts)."""
    assert net.stiffness_n_per_m is not None
    n = net.n_coords
    grad = _gravity_gradient(net, g)
    energy = float(net.body.mass_kg * g * pose.x[2] + g * sum(m * p[2] for m, p in zip(
        net.point_masses_kg, pose.points, strict=True)))
    H = np.zeros((n, n))
    for s, (a, b) in enumerate(net.ends):
        d = pose.end(net, b) - pose.end(net, a)
        r = float(np.linalg.norm(d))
        e = r - float(net.lengths_m[s])
        if e <= 0.0 and s not in bilateral:
            continue
        k = float(net.stiffness_n_per_m[s])
        T, u = k * e, d / r
        Jd = pose.end_jacobian(net, b) - pose.end_jacobian(net, a)
        energy += 0.5 * k * e * e
        grad += T * (Jd.T @ u)
        K3 = k * np.outer(u, u) + (T / r) * (np.eye(3) - np.outer(u, u))
        H += Jd.T @ K3 @ Jd + pose.end_curvature(net, b, T * u) - pose.end_curvature(net, a, T * u)
    return energy, grad, H


def _newton_elastic(net: _BodyNet, pose: _Pose, g: float, taut: Sequence[int]) -> _Pose:
    """The elastic network's rest pose, from the rigid one: Newton (backtracking on the potential energy)
    with the strings taut at the rigid rest held as two-way springs, then those that came out compressed
    let go and Newton again, until every two-way string is stretched; then Newton on the true energy."""
    bilateral = frozenset(taut)
    for _ in range(len(net.names) + 1):
        pose = _newton_energy(net, pose, g, bilateral)
        compressed = {s for s in bilateral if _string_geometry(net, pose, s)[1] < net.lengths_m[s]}
        if not compressed:
            break
        bilateral = bilateral - compressed
    return _newton_energy(net, pose, g, frozenset())


def _newton_energy(net: _BodyNet, pose: _Pose, g: float, bilateral: frozenset[int]) -> _Pose:
    scale = net.body.mass_kg * g + g * sum(net.point_masses_kg)
    for _ in range(_BODY_NEWTON_ITERATIONS):
        V, grad, H = _elastic_energy(net, pose, g, bilateral)
        if float(np.abs(grad).max()) < _BODY_NEWTON_TOL * scale * max(1.0, float(net.lengths_m.max())):
            return pose
        step: FloatArray = -np.asarray(np.linalg.lstsq(H, grad, rcond=None)[0], dtype=float)
        if float(np.abs(step).max()) <= _BODY_STEP_TOL * max(1.0, float(net.lengths_m.max())):
            return pose.moved(step)  # converged to round-off (the gradient's floor is k times an ulp)
        if float(grad @ step) >= 0.0:  # not a descent direction (indefinite): the gradient's
            step = -grad / scale
        t = 1.0
        # backtracking (Armijo), unless the predicted decrease is below the energy's round-off
        while t > 1e-12 and -float(grad @ step) > 1e-12 * (abs(V) + scale * float(net.lengths_m.max())):
            if _elastic_energy(net, pose.moved(t * step), g, bilateral)[0] <= V + 1e-4 * t * float(grad @ step):
                break
            t *= 0.5
        pose = pose.moved(t * step)
    k = [] if net.stiffness_n_per_m is None else net.stiffness_n_per_m.tolist()
    raise ConfigError('strings.axial_stiffness_n', k, 'elastic strings whose rest pose Newton finds (not in '
                      f'{_BODY_NEWTON_ITERATIONS} iterations)')


def _pull_only_min_norm(U: FloatArray, F: FloatArray, weight: float, names: list[str],
                        U_pinv: FloatArray | None = None) -> FloatArray:
    """The minimum-norm T >= 0 of U T = F (the convex QP solved exactly by enumerating supports: its
    optimum is the minimum-norm solution on its own support); where no T >= 0 balances F, the
    nonnegative least-squares one.  ``weight`` sets the tolerances (N); ``names`` the geometry's
    strings (for the refusal); ``U_pinv`` the pseudo-inverse when it is at hand."""
    tol = RESIDUAL_TOL * max(weight, float(np.linalg.norm(F)))
    t_mn = (np.linalg.pinv(U) if U_pinv is None else U_pinv) @ F
    if float(t_mn.min()) >= 0.0 and float(np.linalg.norm(F - U @ t_mn)) <= tol:
        return np.asarray(t_mn, dtype=float)
    k = U.shape[1]
    if k > MAX_HOLDING_STRINGS:
        raise ConfigError('geometry.strings', names, f'at most {MAX_HOLDING_STRINGS} strings taut at rest for the '
                          'pull-only statics')
    best: FloatArray | None = None
    best_norm = math.inf
    for size in range(1, k + 1):
        for sub in combinations(range(k), size):
            ts = np.linalg.lstsq(U[:, list(sub)], F, rcond=None)[0]
            if float(ts.min()) < -1e-12 * weight or float(np.linalg.norm(F - U[:, list(sub)] @ ts)) > tol:
                continue
            if float(ts @ ts) < best_norm:
                best = np.zeros(k)
                best[list(sub)] = np.maximum(ts, 0.0)
                best_norm = float(ts @ ts)
    return best if best is not None else np.asarray(nnls(U, F)[0], dtype=float)


def _body_net(body: Any, geometry: Geometry, lifting_points: dict[str, str], strings: Any) -> _BodyNet:
    """The statics' form of a body load on ``geometry``'s strings (``lifting_points``: the lifting point
    of each string ending on the load)."""
    points = tuple(getattr(geometry, 'points', ()))
    index = {p.name: i for i, p in enumerate(points)}
    anchors: list[Vec3] = []
    ends = []
    for st in geometry.strings:
        upper_name = getattr(st, 'from_point', None)
        if upper_name is None:
            anchors.append(st.anchor_m)
            upper = ('anchor', len(anchors) - 1)
        else:
            upper = ('point', index[upper_name])
        lower_name = getattr(st, 'to_point', 'load')
        if lower_name == 'load':
            lp = lifting_points.get(st.name)
            if lp is None:
                raise ConfigError(f'geometry.strings.{st.name}.lifting_point', None, 'the lifting point the string '
                                  f'ends on (one of {", ".join(body.names) or "none: the body has none"})')
            lower = ('body', body.point_index(lp))
        else:
            lower = ('point', index[lower_name])
        ends.append((upper, lower))
    lengths = np.array([float(s.rest_length_m) for s in geometry.strings])
    k = None
    if hasattr(strings, 'axial_stiffness_n'):
        k = float(strings.axial_stiffness_n) / lengths
    return _BodyNet(body, np.asarray(anchors, dtype=float).reshape(-1, 3), tuple(p.name for p in points),
                    tuple(float(p.mass_kg) for p in points), geometry.names, tuple(ends), lengths, k)


def _rest_tensions(net: _BodyNet, pose: _Pose, g: float, taut: Sequence[int]) -> FloatArray:
    """Tensions per string at the rest pose: elastic k (|d| - L)+; rigid the pull-only minimum-norm
    solution of sum_s T_s d|d_s|/dq = -dV/dq over the taut strings."""
    T = np.zeros(len(net.names))
    if net.stiffness_n_per_m is not None:
        for s in range(len(net.names)):
            T[s] = max(0.0, float(net.stiffness_n_per_m[s]) * (_string_geometry(net, pose, s)[1] - net.lengths_m[s]))
        return T
    U = np.array([_string_geometry(net, pose, s)[2] for s in taut]).T
    weight = g * (net.body.mass_kg + sum(net.point_masses_kg))
    T[list(taut)] = _pull_only_min_norm(U, -_gravity_gradient(net, g), weight, list(net.names))
    return T


def _check_rest(net: _BodyNet, pose: _Pose, g: float, T: FloatArray) -> None:
    """Refuse a pose that overstretches a rigid string or that the tensions do not balance."""
    weight = g * (net.body.mass_kg + sum(net.point_masses_kg))
    Q = _gravity_gradient(net, g).copy()
    worst = 0.0
    for s in range(len(net.names)):
        _, r, col = _string_geometry(net, pose, s)
        Q += T[s] * col
        worst = max(worst, r - float(net.lengths_m[s]))
    if net.stiffness_n_per_m is None and worst > 1e-9 * max(1.0, float(net.lengths_m.max())):
        raise ConfigError('geometry.strings', net.lengths_m.tolist(), 'strings whose ends can all be met at rest '
                          f'(the closest attempt overstretches one by {worst:.3g} m)')
    arm = max(1.0, float(np.abs(net.body.arms_m).max(initial=0.0)))
    if float(np.abs(Q).max()) > 1e-8 * weight * arm:
        raise ConfigError('geometry.strings', list(net.names), 'strings that hold the body at rest pulling only '
                          f'(the pull-only tensions leave {float(np.abs(Q).max()):.3g} N (N m) unbalanced)')


def _lifting_points_of(geometry: Geometry) -> tuple[tuple[str, str], ...]:
    out = []
    for st in geometry.strings:
        point = getattr(st, 'lifting_point', None)  # core's StringSpec field (kernel_api.md section 1)
        if point is not None:
            out.append((st.name, str(point)))
    return tuple(out)


def _free_yaw_axis(net: _BodyNet, taut: Sequence[int]) -> FloatArray | None:
    """The vertical axis (a point on it, z = 0) the rest may turn about freely: where every taut string
    hung from an anchor hangs from anchors on one vertical line (one anchor: a hook rig's fall, slings to
    one crane hook), turning body and points about it keeps every length and every height; else None."""
    tops = [net.anchors_m[e[1]] for s in taut for e in net.ends[s] if e[0] == 'anchor']
    if not tops:
        return None
    xy = np.asarray(tops, dtype=float)[:, 0:2]
    scale = max(1.0, float(net.lengths_m.max()), float(np.abs(xy).max()))
    if float(np.abs(xy - xy[0]).max()) > 1e-12 * scale:
        return None
    return np.array([xy[0, 0], xy[0, 1], 0.0])


def _yaw(R: FloatArray) -> float:
    """The heading of the body's x axis (its y axis where x is within 25 deg of the vertical) about the
    vertical: a yaw that a turn Rot(z, psi) R moves by exactly psi."""
    b = R[:, 0] if abs(float(R[2, 0])) < 0.9 else R[:, 1]
    return math.atan2(float(b[1]), float(b[0]))


def _pin_yaw(net: _BodyNet, pose: _Pose, taut: Sequence[int], guess: _Pose) -> _Pose:
    """The rest with its free yaw (:func:`_free_yaw_axis`; a null direction of the rest problem, which the
    solvers leave wherever their round-off puts it, ~1e-8 rad and differently from one build to another)
    turned back to the initial guess's: the whole pose turned about the free axis by -(yaw - yaw_guess)."""
    c = _free_yaw_axis(net, taut)
    if c is None:
        return pose
    psi = _yaw(pose.R) - _yaw(guess.R)
    if psi == 0.0:
        return pose
    cs, sn = math.cos(psi), math.sin(psi)
    Rz = np.array([[cs, sn, 0.0], [-sn, cs, 0.0], [0.0, 0.0, 1.0]])  # Rot(z, -psi)
    return _Pose(c + Rz @ (pose.x - c), Rz @ pose.R, c + (pose.points - c) @ Rz.T)


@lru_cache(maxsize=64)
def _body_rest_cached(body: Any, geometry: Geometry, lifting_points: tuple[tuple[str, str], ...], strings: Any,
                      g: float) -> BodyRest:
    net = _body_net(body, geometry, dict(lifting_points), strings)
    pose, taut = _polish_rigid(net, _slsqp_rest(net, g), g)
    if net.stiffness_n_per_m is not None:
        pose = _newton_elastic(net, pose, g, taut)
        taut = tuple(s for s in range(len(net.names)) if _string_geometry(net, pose, s)[1] > net.lengths_m[s])
    pose = _pin_yaw(net, pose, taut, _start_pose(net))
    T = _rest_tensions(net, pose, g, taut)
    _check_rest(net, pose, g, T)
    x = pose.x
    return BodyRest(position_m=(float(x[0]), float(x[1]), float(x[2])), orientation_wxyz=_matrix_quat(pose.R),
                    tensions_n={name: float(t) for name, t in zip(net.names, T, strict=True)},
                    points_m={name: (float(p[0]), float(p[1]), float(p[2]))
                              for name, p in zip(net.point_names, pose.points, strict=True)},
                    taut=tuple(net.names[s] for s in taut))


def body_rest_of(body: Any, geometry: Geometry, lifting_points: dict[str, str] | None = None,
                 strings: Any = None, gravity_mps2: float = 9.81) -> BodyRest:
    """The rest pose and string tensions of the rigid body ``body`` (``body.BodySpec``) hung by the strings
    of ``geometry`` under level gravity ``gravity_mps2`` along -z, support fixed (see "Rigid-body load" in
    the module docstring).  Every string ending on the load ends on a lifting point: its
    ``StringSpec.lifting_point``, or ``lifting_points[string name]``; ``strings`` the string model
    (``model.RigidStrings`` (default) or ``model.ElasticStrings``: k = EA / L)."""
    g = _check_g(gravity_mps2)
    pts = dict(_lifting_points_of(geometry))
    pts.update(lifting_points or {})
    return _body_rest_cached(body, geometry, tuple(sorted(pts.items())), strings, g)


def body_rest(scenario: Any) -> BodyRest:
    """The rest of the scenario's body load (``Scenario.body``) on its strings (their
    ``StringSpec.lifting_point``), its string model and gravity: :func:`body_rest_of`."""
    body = getattr(scenario, 'body', None)
    if body is None:
        raise ConfigError('load.body', None, 'a scenario whose load is a rigid body (Scenario.body)')
    return body_rest_of(body, scenario.geometry, None, scenario.strings, scenario.gravity_mps2)


# ---------------------------------------------------------------------------- the body's margin

@dataclass(frozen=True)
class _BodySolver:
    net: _BodyNet
    pose: _Pose
    taut: tuple[int, ...]
    A: FloatArray          # n x k: d|d_s|/dq of the taut strings (generalised: CoG, body-axes rotation, points)
    pinv: FloatArray       # k x n, least squares in the norm r^T M^-1 r
    minv: FloatArray       # n x n: M^-1 (1/m, I^-1, 1/m_p)
    minv_half: FloatArray  # n x n: M^-1/2
    #: What depends on the rest alone, per gravity (m/s^2): its free modes (:func:`_rest_free_modes`).
    free_modes: dict[float, FloatArray] = field(default_factory=dict, compare=False, hash=False, repr=False)


@lru_cache(maxsize=64)
def _body_solver(body: Any, geometry: Geometry, lifting_points: tuple[tuple[str, str], ...],
                 position_m: Vec3, orientation_wxyz: Quat, points_m: tuple[Vec3, ...], taut: tuple[str, ...],
                 ) -> _BodySolver:
    net = _body_net(body, geometry, dict(lifting_points), None)
    pose = _Pose(np.asarray(position_m, dtype=float), _quat_matrix(orientation_wxyz),
                 np.asarray(points_m, dtype=float).reshape(-1, 3))
    idx = tuple(net.names.index(s) for s in taut)
    if not idx:
        raise ConfigError('geometry.strings', list(net.names), 'a body with at least one string taut at rest')
    A = np.array([_string_geometry(net, pose, s)[2] for s in idx]).T
    n = net.n_coords
    minv = np.zeros((n, n))
    minv[0:3, 0:3] = np.eye(3) / body.mass_kg
    I = np.asarray(body.inertia_kgm2, dtype=float)
    minv[3:6, 3:6] = np.linalg.inv(I)
    for p, m in enumerate(net.point_masses_kg):
        minv[6 + 3 * p:9 + 3 * p, 6 + 3 * p:9 + 3 * p] = np.eye(3) / m
    ev, vecs = np.linalg.eigh(minv)
    w = vecs @ np.diag(np.sqrt(ev)) @ vecs.T       # M^-1/2
    pinv = np.asarray(np.linalg.pinv(w @ A) @ w, dtype=np.float64)
    return _BodySolver(net, pose, idx, A, pinv, minv, np.asarray(w, dtype=np.float64))


def body_apparent_force(solver: _BodySolver, support_state: SupportState,
                        accel_mps2: Sequence[float] | None = None) -> FloatArray:
    """The generalised force Q the strings must balance (``sum_s T_s d|d_s|/dq = Q``) to hold the body and
    the points at rest in the support frame (moving with the rest configuration at ``accel_mps2``): on the
    CoG m (f_app(x, 0) - a), on the rotation -(I R^T dw + W x I W) with W = R^T w (the body turns with the
    frame: Euler's equations), on each point m_p (f_app(x_p, 0) - a)."""
    net, pose = solver.net, solver.pose
    a = np.zeros(3) if accel_mps2 is None else np.asarray(accel_mps2, dtype=float)
    Q = np.zeros(net.n_coords)
    Q[0:3] = net.body.mass_kg * (np.asarray(support_state.apparent_accel_mps2(tuple(pose.x), (0.0, 0.0, 0.0))) - a)
    I = np.asarray(net.body.inertia_kgm2, dtype=float)
    W = pose.R.T @ np.asarray(support_state.angular_velocity_rps, dtype=float)
    dW = pose.R.T @ np.asarray(support_state.angular_accel_rps2, dtype=float)
    Q[3:6] = -(I @ dW + np.cross(W, I @ W))
    for p, m in enumerate(net.point_masses_kg):
        f = support_state.apparent_accel_mps2(tuple(pose.points[p]), (0.0, 0.0, 0.0))
        Q[6 + 3 * p:9 + 3 * p] = m * (np.asarray(f) - a)
    if not np.all(np.isfinite(Q)):
        raise ConfigError('support_state', support_state, 'finite accelerations and gravity')
    return Q


def body_margin_report(body: Any, geometry: Geometry, rest: BodyRest, support_state: SupportState,
                       lifting_points: dict[str, str] | None = None,
                       accel_mps2: Sequence[float] | None = None) -> MarginReport:
    """The margin of a rigid-body load held at its rest pose ``rest`` (:func:`body_rest`) under
    ``support_state``: the quasi-static tensions are the minimum-norm solution of the generalised balance
    over the strings taut at rest (:func:`body_apparent_force`), the static ones that of level gravity of
    the same magnitude, ``margin_T = min T / T_s`` and the residual (in the norm ``sqrt(M r^T M^-1 r)``,
    M the total mass) as for the point load (module docstring); ``accel_mps2``: the rest configuration's
    own acceleration (a winch on the fall), zero when None."""
    pts = dict(_lifting_points_of(geometry))
    pts.update(lifting_points or {})
    net0 = _body_net(body, geometry, pts, None)
    solver = _body_solver(body, geometry, tuple(sorted(pts.items())), tuple(rest.position_m),
                          tuple(rest.orientation_wxyz), tuple(tuple(rest.points_m[n]) for n in net0.point_names),
                          tuple(rest.taut))
    g_vec = support_state.gravity_mps2
    g = math.sqrt(g_vec[0] ** 2 + g_vec[1] ** 2 + g_vec[2] ** 2)
    if not (math.isfinite(g) and g > 0.0):
        raise ConfigError('support_state.gravity_mps2', g_vec, 'a finite nonzero gravity vector')
    Q = body_apparent_force(solver, support_state, accel_mps2)
    T_taut = solver.pinv @ Q
    residual = Q - solver.A @ T_taut
    static_taut = solver.pinv @ (-_gravity_gradient(solver.net, g))
    total = body.mass_kg + sum(solver.net.point_masses_kg)
    weight = total * g
    res_norm = math.sqrt(max(0.0, total * float(residual @ solver.minv @ residual)))
    tensions = np.zeros(len(solver.net.names))
    static = np.zeros(len(solver.net.names))
    tensions[list(solver.taut)] = T_taut
    static[list(solver.taut)] = static_taut
    if res_norm > RESIDUAL_TOL * weight:
        swung = _swung_body(solver, Q, static, weight)
        if swung is not None and swung.balanced:
            return swung
        turned = _turned_body(solver, Q, static, weight)
        if turned is not None:
            return turned
        if swung is not None:
            return swung
    return _margin_of(solver.net.names, solver.taut, tensions, static, -Q, -residual, res_norm, weight, res_norm)


def _null_space(J: FloatArray) -> FloatArray:
    """An orthonormal basis (n x m) of the pose directions that keep every taut string's length (J's null space)."""
    _, sv, vt = np.linalg.svd(J)
    rank = int((sv > 1e-12 * max(1.0, float(sv.max(initial=0.0)))).sum())
    out: FloatArray = vt[rank:].T
    return out


def _free_modes(J: FloatArray, H: FloatArray) -> FloatArray:
    """The free modes of a taut set (J = grad c, H the Lagrangian's Hessian at its rest): an orthonormal basis
    (n x f) of the pose directions that neither change a taut string's length nor have stiffness (the reduced
    Hessian's eigenvalues below 1e-5 of the largest) -- a hook rig's yaw about the vertical through the hook."""
    N = _null_space(J)
    if not N.size:
        return np.zeros((J.shape[1], 0))
    w, V = np.linalg.eigh(N.T @ H @ N)
    out: FloatArray = N @ V[:, np.abs(w) <= 1e-5 * max(float(np.abs(w).max()), 1e-300)]
    return out


def _stiff_step(F: FloatArray, J: FloatArray, H: FloatArray, free: FloatArray) -> FloatArray:
    """One Newton step of the KKT system (F = [grad V + J^T mu; c]) by the null-space method: the constraints'
    step from J^+, the pose's within J's null space less the free modes ``free`` (no step along them)."""
    n = J.shape[1]
    dq: FloatArray = -np.linalg.pinv(J) @ F[n:]
    N = _null_space(J)
    if free.size and N.size:
        N = N - free @ (free.T @ N)
        u, sv, _ = np.linalg.svd(N, full_matrices=False)
        N = u[:, sv > 1e-6]
    if not N.size:
        return dq
    g = N.T @ (F[:n] + H @ dq)
    dq = dq - N @ np.linalg.lstsq(N.T @ H @ N, g, rcond=1e-12)[0]
    return dq


def _rest_free_modes(solver: _BodySolver, g: float) -> FloatArray:
    """The free modes of the rest configuration under level gravity g (its static multipliers: two KKT
    builds, a least squares, an SVD and an eigendecomposition), once per solver and gravity."""
    free = solver.free_modes.get(g)
    if free is None:
        net, pose, taut = solver.net, solver.pose, solver.taut
        g_rest = _gravity_gradient(net, g)
        parts = _kkt_parts(net, pose, taut)
        J0 = parts[0]
        mu0 = np.asarray(np.linalg.lstsq(J0.T, -g_rest, rcond=None)[0], dtype=np.float64)
        _, J0, H0 = _kkt_of(parts, mu0, g_rest)
        free = solver.free_modes.setdefault(g, _free_modes(J0, H0))
    return free


def _turned_body(solver: _BodySolver, Q: FloatArray, static: FloatArray, weight: float) -> MarginReport | None:
    """The body's quasi-static pose next to its rest under the apparent load Q held fixed in the support frame
    (module docstring, "free modes"): Newton on the KKT system of the strings taut at rest, ``-Q + sum mu_s
    grad c_s = 0``, ``c_s = 0`` (as :func:`_polish_rigid` with ``grad V = -Q``, the rotation block's torque
    turned into the present body axes) over the stiff modes (:func:`_stiff_step`) -- a body on a hook rig
    pitches by ~ I dw / (m g h) -- while the load left along the free modes is taken by the body's acceleration
    along them: the strings keep their lengths, so their tensions are T = mu L + dT with (A^T M^-1 A) dT =
    A^T M^-1 r (r the load along the free modes, A the strings' columns d|d|/dq), and r is motion, not a loss
    of support (no residual).  None when Newton does not settle within a turn of 0.5 rad or leaves a load
    along a stiff mode (the load is not held next to its rest pose)."""
    net, taut = solver.net, solver.taut
    n = net.n_coords
    pose = solver.pose
    torque_s = pose.R @ np.asarray(Q[3:6], dtype=float)  # support axes
    grad_v = -np.asarray(Q, dtype=float)
    parts = _kkt_parts(net, pose, taut)  # each pose's once (it serves the multipliers' update and the next step)
    J = parts[0]
    mu: FloatArray = np.asarray(np.linalg.lstsq(J.T, -grad_v, rcond=None)[0], dtype=float)
    free = _rest_free_modes(solver, weight / (net.body.mass_kg + sum(net.point_masses_kg)))
    turn = np.zeros(n)
    scale = max(1.0, float(net.lengths_m.max()))
    for _ in range(_BODY_NEWTON_ITERATIONS):
        grad_v[3:6] = -(pose.R.T @ torque_s)
        F, J, H = _kkt_of(parts, mu, grad_v)
        dq = _stiff_step(F, J, H, free)
        turn += dq
        if float(np.abs(turn[3:6]).max()) > 0.5:
            return None
        pose = pose.moved(dq)
        parts = _kkt_parts(net, pose, taut)
        # the multipliers balance what the pose leaves, beside the free modes
        F, J, H = _kkt_of(parts, mu, grad_v)
        mu = mu + np.linalg.lstsq(J.T, -F[:n], rcond=None)[0]
        if float(np.abs(dq).max()) <= _BODY_STEP_TOL * scale:
            break
    grad_v[3:6] = -(pose.R.T @ torque_s)
    F, J, H = _kkt_of(parts, mu, grad_v)
    r_free = free @ (free.T @ F[:n])  # the load along the free modes
    r_stiff = F[:n] - r_free
    total = net.body.mass_kg + sum(net.point_masses_kg)
    lengths = np.asarray(net.lengths_m, dtype=float)[list(taut)]
    if math.sqrt(max(0.0, total * float(r_stiff @ solver.minv @ r_stiff))) > RESIDUAL_TOL * weight \
            or float(np.abs(F[n:] / lengths).max()) > REST_TAUT_TOL_M:
        return None
    A = J.T / lengths  # columns d|d_s|/dq = grad c_s / L_s
    dT = np.linalg.lstsq(A.T @ solver.minv @ A, A.T @ solver.minv @ r_free, rcond=None)[0]
    tensions = np.zeros(len(net.names))
    tensions[list(taut)] = mu * lengths + dT
    return _margin_of(net.names, taut, tensions, static, -Q, np.zeros(3), 0.0, weight, 0.0, swung=True)


def _swung_body(solver: _BodySolver, Q: FloatArray, static: FloatArray, weight: float) -> MarginReport | None:
    """The body's margin at the equilibrium its rig swings to (turned about its anchor point or line): the
    point blocks (CoG, free points) of the strings' columns turn with the rig, the rotation block (body axes)
    does not (module docstring)."""
    net = solver.net
    anchors = [net.anchors_m[net.ends[s][0][1]] for s in solver.taut if net.ends[s][0][0] == 'anchor']
    if not anchors:
        return None
    blocks = [slice(0, 3), *(slice(6 + 3 * p, 9 + 3 * p) for p in range(len(net.point_names)))]
    force = -sum(Q[b] for b in blocks)
    R = swing_rotation(np.array(anchors), np.array([0.0, 0.0, 1.0]), np.asarray(force, dtype=float))
    if R is None:
        return None
    A = solver.A.copy()
    Q_u = Q.copy()  # the apparent gravity taken uniform over the rig (its resultant shared by mass)
    total = net.body.mass_kg + sum(net.point_masses_kg)
    for b, m in zip(blocks, (net.body.mass_kg, *net.point_masses_kg), strict=True):
        A[b] = R @ A[b]
        Q_u[b] = -force * (m / total)
    w = solver.minv_half
    t_taut = np.linalg.lstsq(w @ A, w @ Q_u, rcond=None)[0]
    residual = Q_u - A @ t_taut
    res_norm = math.sqrt(max(0.0, total * float(residual @ solver.minv @ residual)))
    tensions = np.zeros(len(net.names))
    tensions[list(solver.taut)] = t_taut
    return _margin_of(net.names, solver.taut, tensions, static, -Q, -residual, res_norm, weight, res_norm, swung=True)


def _margin_of(names: tuple[str, ...], taut: Sequence[int], tensions: FloatArray, static: FloatArray,
               F: FloatArray, residual: FloatArray, res_norm: float, weight: float,
               residual_norm_n: float | None, swung: bool = False) -> MarginReport:
    """The report of the module docstring's margin from the quasi-static and static tensions, the load's
    required force ``F[0:3]`` and residual ``residual[0:3]`` (N, the strings' side) and the residual's size."""
    tension_margin, limiting = math.inf, None
    for i in taut:
        ts, t = float(static[i]), float(tensions[i])
        if ts > STATIC_ZERO_TOL * weight:
            ratio = t / ts
        elif t < 0.0:
            ratio = t / weight
        else:
            continue
        if ratio < tension_margin:
            tension_margin, limiting = ratio, names[i]
    if limiting is None:  # every taut string carries no static load: nothing to lose but balance
        tension_margin = 1.0
    balanced = res_norm <= RESIDUAL_TOL * weight
    margin = tension_margin
    if not balanced and -res_norm / weight < margin:
        margin, limiting = -res_norm / weight, None
    return MarginReport(names=names, tensions_n=tuple(float(t) for t in tensions),
                        static_tensions_n=tuple(float(t) for t in static),
                        required_force_n=(float(F[0]), float(F[1]), float(F[2])),
                        residual_n=(float(residual[0]), float(residual[1]), float(residual[2])),
                        weight_n=weight, tension_margin=float(tension_margin), margin=float(margin),
                        limiting_string=limiting, balanced=balanced, residual_norm_n=residual_norm_n, swung=swung)



# ---------------------------------------------------------------------------- the swung equilibrium

def _rotation_about(axis: FloatArray, angle: float) -> FloatArray:
    return _expm(axis * angle)


def _rotation_between(a: FloatArray, b: FloatArray) -> FloatArray:
    """The least rotation taking the direction of a to that of b (both nonzero, not opposite)."""
    ua, ub = a / np.linalg.norm(a), b / np.linalg.norm(b)
    c = float(ua @ ub)
    axis = np.cross(ua, ub)
    sn = float(np.linalg.norm(axis))
    if sn < 1e-15:
        return np.eye(3)
    return _rotation_about(axis / sn, math.atan2(sn, c))


def swing_rotation(anchors_m: FloatArray, force_static_n: FloatArray, force_n: FloatArray) -> FloatArray | None:
    """The rotation of the rest configuration about its anchors that turns the strings' static resultant
    ``force_static_n`` (level gravity) towards the required resultant ``force_n`` -- when the rig can turn
    rigidly about them: one anchor point (any rotation: the least one, the resultants aligned) or anchors on
    one line (about that line: the resultants' parts across it aligned).  None when the anchors span a plane
    (the rig cannot turn), when the required resultant has nothing to turn to (across the line: zero), or
    when the turn would exceed 90 deg (the apparent gravity above the horizontal of the rest's: the load goes
    slack on the way, the unbalanced rest stands)."""
    pts = np.asarray(anchors_m, dtype=float).reshape(-1, 3)
    scale = max(1.0, float(np.abs(pts).max(initial=0.0)))
    base = pts[0]
    spread = pts - base
    far = int(np.argmax(np.linalg.norm(spread, axis=1)))
    if float(np.linalg.norm(spread[far])) <= 1e-9 * scale:  # one anchor point
        if float(force_n @ force_static_n) <= 0.0:
            return None
        return _rotation_between(force_static_n, force_n)
    e = spread[far] / float(np.linalg.norm(spread[far]))
    off_line = spread - np.outer(spread @ e, e)
    if float(np.linalg.norm(off_line, axis=1).max()) > 1e-9 * scale:
        return None  # the anchors span a plane
    s_perp = force_static_n - float(force_static_n @ e) * e
    f_perp = force_n - float(force_n @ e) * e
    if float(np.linalg.norm(f_perp)) <= 1e-12 * float(np.linalg.norm(force_n)) or float(f_perp @ s_perp) <= 0.0:
        return None
    angle = math.atan2(float(e @ np.cross(s_perp, f_perp)), float(s_perp @ f_perp))
    return _rotation_about(e, angle)


def _swung_network(net: Network, F: FloatArray, static: FloatArray, weight: float,
                   buoyancy_per_g_kg: float = 0.0) -> MarginReport | None:
    """The margin at the equilibrium the network swings to (module docstring), or None where it cannot;
    ``buoyancy_per_g_kg``: the load's static buoyancy over g (its static resultant is the weight in water)."""
    s = _net_solver(net)
    n_p = len(net.points)
    anchors = [net.end_position(i, 0) for i in s.taut if net.ends[i][0] < 0]
    if not anchors:
        return None
    F_s = np.zeros(3 * n_p)
    F_s[2::3] = np.asarray(net.masses_kg, dtype=float)  # level gravity's direction, per unit g
    F_s[2] -= buoyancy_per_g_kg
    R = swing_rotation(np.array(anchors), F_s.reshape(-1, 3).sum(axis=0), F.reshape(-1, 3).sum(axis=0))
    if R is None or not _swing_keeps_slack_strings(net, s.taut, R, np.array(anchors[0])):
        return None
    block = np.kron(np.eye(n_p), R)
    A = block @ s.U  # every unit vector of the taut strings turned with the rig
    m = np.asarray(net.masses_kg, dtype=float)
    # the apparent gravity taken uniform over the rig: its resultant on the whole mass, shared by mass
    F_u = np.repeat(m, 3) * np.tile(F.reshape(-1, 3).sum(axis=0) / float(m.sum()), n_p)
    w = np.repeat(1.0 / np.sqrt(m), 3)
    t_taut = np.linalg.lstsq(w[:, None] * A, w * F_u, rcond=None)[0]
    residual = F_u - A @ t_taut
    r2 = (residual.reshape(-1, 3) ** 2).sum(axis=1)
    res_norm = math.sqrt(float(sum(net.masses_kg)) * float((r2 / np.asarray(net.masses_kg, dtype=float)).sum()))
    tensions = np.zeros(len(net.names))
    tensions[list(s.taut)] = t_taut
    return _margin_of(net.names, s.taut, tensions, static, F, residual, res_norm, weight,
                      res_norm if n_p > 1 else None, swung=True)


def _swing_keeps_slack_strings(net: Network, taut: Sequence[int], R: FloatArray, pivot: FloatArray) -> bool:
    """Whether every string slack at rest stays within its length with the rig turned by R about pivot."""
    pos = [pivot + R @ (np.asarray(p, dtype=float) - pivot) for p in net.positions_m]
    for i, (a, b) in enumerate(net.ends):
        if i in taut:
            continue
        pa = net.anchors_m[-1 - a] if a < 0 else pos[a]
        pb = net.anchors_m[-1 - b] if b < 0 else pos[b]
        if float(np.linalg.norm(np.asarray(pb) - np.asarray(pa))) > net.rest_lengths_m[i] + REST_TAUT_TOL_M:
            return False
    return True
