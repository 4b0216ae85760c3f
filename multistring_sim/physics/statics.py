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

Stability margin
----------------
With ``T_s`` the static tensions at rest, level, under the same gravity magnitude,

    margin_T = min_i  T_i / T_s,i                over the strings taut at rest,

is 1 at rest and 0 when a string is about to go slack; for the V it is
``1 + Y''/g - |X''| / (g tan alpha)`` and it is negative exactly when eq. (2.63) holds.
The residual enters as follows (the precise combination):

    margin = margin_T                            if |r| <= RESIDUAL_TOL * W
    margin = min(margin_T, -|r| / W)             otherwise,

where ``W = m |g|`` is the load's weight (``|g|`` the magnitude of the support state's gravity).
So wherever the taut strings cannot balance the apparent weight the margin is negative, and at
least as negative as the unbalanced fraction of the weight: a V under a pure lateral
acceleration ``ydd`` has ``margin_T = 1`` and ``margin = -|ydd| / g``.  The margin jumps from 1 to
just below 0 as a lateral acceleration appears: that is the physics (across its plane a V is a
plain pendulum, with no stiffness at rest), not a numerical artefact.

A string that is taut at rest but carries no static tension (``T_s,i <= STATIC_ZERO_TOL * W``,
e.g. a horizontal string exactly reaching the rest point) has no ratio; it is left out of
``margin_T`` while its quasi-static tension is >= 0 and contributes ``T_i / W`` (< 0) when it
would have to push.  Strings slack at rest carry nothing and never enter the margin.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from itertools import combinations

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import nnls

from ..errors import ConfigError
from .geometry import REST_TAUT_TOL_M, Geometry, Vec3
from .kinematics import SupportState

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

    @property
    def residual_fraction(self) -> float:
        """|r| / W: the unbalanced part of the apparent weight as a fraction of the weight."""
        r = self.residual_n
        return math.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]) / self.weight_n

    def tension(self, name: str) -> float:
        return self.tensions_n[self.names.index(name)]


@dataclass(frozen=True)
class _Solver:
    taut: tuple[int, ...]     # indices of the strings taut at rest
    U: FloatArray             # 3 x k unit vectors load -> anchor
    U_pinv: FloatArray        # k x 3 Moore-Penrose pseudo-inverse
    rest_point_m: FloatArray


@lru_cache(maxsize=64)
def _solver(geometry: Geometry) -> _Solver:
    x0 = np.asarray(geometry.rest_point_m, dtype=float)
    d = geometry.anchors_m - x0
    dist = np.linalg.norm(d, axis=1)
    lengths = geometry.rest_lengths_m
    tol = np.maximum(REST_TAUT_TOL_M, 1e-9 * lengths)
    taut = tuple(int(i) for i in np.flatnonzero(dist >= lengths - tol))
    if not taut:
        raise ConfigError('geometry.strings', list(geometry.names),
                          'a geometry with at least one string taut at its rest point')
    U = (d[list(taut)] / dist[list(taut), None]).T
    return _Solver(taut, U, np.linalg.pinv(U), x0)


def _check_mass(mass_kg: float) -> float:
    if isinstance(mass_kg, bool) or not isinstance(mass_kg, (int, float)) or not (
            math.isfinite(mass_kg) and mass_kg > 0.0):
        raise ConfigError('mass_kg', mass_kg, 'a finite mass > 0 in kg')
    return float(mass_kg)


def taut_at_rest(geometry: Geometry) -> tuple[str, ...]:
    """Names of the strings taut at the rest point (the ones that carry the static load)."""
    return tuple(geometry.names[i] for i in _solver(geometry).taut)


def required_string_force_n(geometry: Geometry, mass_kg: float, support_state: SupportState) -> FloatArray:
    """F = -m f_app(x0, 0): the force the strings must exert on the load held at rest (N)."""
    m = _check_mass(mass_kg)
    x0 = geometry.rest_point_m
    f = support_state.apparent_accel_mps2(x0, (0.0, 0.0, 0.0))
    F = -m * np.array(f, dtype=float)
    if not np.all(np.isfinite(F)):
        raise ConfigError('support_state', support_state, 'finite accelerations and gravity')
    return F


def _solve(geometry: Geometry, F: FloatArray) -> tuple[FloatArray, FloatArray]:
    s = _solver(geometry)
    t_taut = s.U_pinv @ F
    residual = F - s.U @ t_taut
    tensions = np.zeros(len(geometry.strings))
    tensions[list(s.taut)] = t_taut
    return tensions, residual


def quasi_static_solution(geometry: Geometry, mass_kg: float,
                          support_state: SupportState) -> tuple[FloatArray, FloatArray]:
    """(tensions N per string, residual N 3-vector): minimum-norm statics ``U T = F`` at rest.

    Eq. (2.62) for the V, eq. (3.9) for the four-string preset.  Tensions may be negative (the
    string would have to push: it has gone slack).  The residual ``F - U T`` is nonzero when the
    taut strings cannot balance ``F`` at all.
    """
    return _solve(geometry, required_string_force_n(geometry, mass_kg, support_state))


def quasi_static_tensions(geometry: Geometry, mass_kg: float, support_state: SupportState) -> FloatArray:
    """Tensions (N, per string) if the load stayed at its rest point under ``support_state``."""
    return quasi_static_solution(geometry, mass_kg, support_state)[0]


def static_tensions(geometry: Geometry, mass_kg: float, gravity_mps2: float) -> FloatArray:
    """Tensions (N, per string) at rest, level support, gravity ``g`` along -z (eq. 2.42, 2.45)."""
    if isinstance(gravity_mps2, bool) or not isinstance(gravity_mps2, (int, float)) or not (
            math.isfinite(gravity_mps2) and gravity_mps2 > 0.0):
        raise ConfigError('gravity_mps2', gravity_mps2, 'a finite g > 0 in m/s^2')
    m = _check_mass(mass_kg)
    return _solve(geometry, np.array([0.0, 0.0, m * float(gravity_mps2)]))[0]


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
    k = len(s.taut)
    weight = _check_mass(mass_kg) * float(np.linalg.norm(support_state.gravity_mps2))
    tol = RESIDUAL_TOL * max(weight, float(np.linalg.norm(F)))
    full = np.zeros(len(geometry.strings))
    t_mn = s.U_pinv @ F
    if float(t_mn.min()) >= 0.0 and float(np.linalg.norm(F - s.U @ t_mn)) <= tol:
        full[list(s.taut)] = t_mn
        return full, F - s.U @ t_mn
    if k > MAX_HOLDING_STRINGS:
        raise ConfigError('geometry.strings', list(geometry.names),
                          f'at most {MAX_HOLDING_STRINGS} strings taut at rest for the pull-only statics')
    best: FloatArray | None = None
    best_norm = math.inf
    for size in range(1, k + 1):
        for sub in combinations(range(k), size):
            Us = s.U[:, list(sub)]
            ts = np.linalg.lstsq(Us, F, rcond=None)[0]
            if float(ts.min()) < -1e-12 * weight or float(np.linalg.norm(F - Us @ ts)) > tol:
                continue
            n = float(ts @ ts)
            if n < best_norm:
                cand = np.zeros(k)
                cand[list(sub)] = np.maximum(ts, 0.0)
                best, best_norm = cand, n
    if best is None:
        best = np.asarray(nnls(s.U, F)[0], dtype=float)
    full[list(s.taut)] = best
    return full, F - s.U @ best


def margin_report(geometry: Geometry, mass_kg: float, support_state: SupportState) -> MarginReport:
    """The quasi-static tensions, residual and stability margin (see the module docstring)."""
    m = _check_mass(mass_kg)
    g_vec = support_state.gravity_mps2
    g = math.sqrt(g_vec[0] ** 2 + g_vec[1] ** 2 + g_vec[2] ** 2)
    if not (math.isfinite(g) and g > 0.0):
        raise ConfigError('support_state.gravity_mps2', g_vec, 'a finite nonzero gravity vector')
    F = required_string_force_n(geometry, m, support_state)
    tensions, residual = _solve(geometry, F)
    static = static_tensions(geometry, m, g)
    weight = m * g
    tension_margin = math.inf
    limiting: str | None = None
    for i in _solver(geometry).taut:
        ts, t = float(static[i]), float(tensions[i])
        if ts > STATIC_ZERO_TOL * weight:
            ratio = t / ts
        elif t < 0.0:
            ratio = t / weight
        else:
            continue
        if ratio < tension_margin:
            tension_margin, limiting = ratio, geometry.names[i]
    if limiting is None:  # every taut string carries no static load: nothing to lose but balance
        tension_margin = 1.0
    res_norm = float(np.linalg.norm(residual))
    balanced = res_norm <= RESIDUAL_TOL * weight
    margin = tension_margin
    if not balanced and -res_norm / weight < margin:
        margin, limiting = -res_norm / weight, None
    return MarginReport(
        names=geometry.names,
        tensions_n=tuple(float(t) for t in tensions),
        static_tensions_n=tuple(float(t) for t in static),
        required_force_n=(float(F[0]), float(F[1]), float(F[2])),
        residual_n=(float(residual[0]), float(residual[1]), float(residual[2])),
        weight_n=weight,
        tension_margin=float(tension_margin),
        margin=float(margin),
        limiting_string=limiting,
        balanced=balanced,
    )


def stability_margin(geometry: Geometry, mass_kg: float, support_state: SupportState) -> float:
    """min_i T_i(quasi-static) / T_i(static) over the strings taut at rest; negative when unbalanced.

    1 at rest, 0 when a string is about to go slack, < 0 past it; minus the unbalanced fraction
    of the weight where the taut strings cannot balance the apparent weight (module docstring).
    """
    return margin_report(geometry, mass_kg, support_state).margin
