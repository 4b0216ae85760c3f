"""Suspension geometry: named anchors in the support frame and the strings' rest lengths.

Axes (REP-103): support frame x forward, y left, z up; metres.  Presets:

* ``two_string(alpha_deg, drop_m)`` -- the thesis's V (Fig. 4): anchors on the x axis at
  ``(+-l sin(alpha), 0, 0)``, string length ``l = drop / cos(alpha)``, load at rest at
  ``(0, 0, -drop)``.  ``s1`` is the front string (+x), ``s2`` the rear one (-x): eq. (2.62)'s
  T1 grows with a forward support acceleration, which loads the front string.
* ``four_string(height_m, length_front_m, length_side_m)`` -- thesis Sec. III, Fig. 109: anchors
  at ``(+-L_side/2, +-L_front/2, 0)`` numbered as the thesis does: s1 front-right (+x, -y),
  s2 rear-right (-x, -y), s3 rear-left (-x, +y), s4 front-left (+x, +y); load at ``(0, 0, -H)``.
* ``custom(names, anchors_m, rest_lengths_m)`` -- anything else; one string is the standard
  pendulum.  The rest point is the lowest point the load can reach (minimum potential energy
  under level gravity), found with scipy's SLSQP and then checked.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from ..errors import ConfigError

Vec3 = tuple[float, float, float]

#: Strings are "taut at rest" when the rest point lies within this distance of full length.
REST_TAUT_TOL_M = 1e-9
#: The name of the load as a string's end in a rigging network.
LOAD = 'load'


@dataclass(frozen=True)
class StringSpec:
    """One string: its name, its anchor in the support frame (m) and its rest length (m); a string
    wound on a winch names it (its rest length is then the winch's paid-out length, this one at
    the start)."""

    name: str
    anchor_m: Vec3
    rest_length_m: float
    winch: str | None = None
    #: Rigging network (``points``): the string's upper end is the free point of this name instead
    #: of ``anchor_m`` (None: the anchor), its lower end the point ``to_point`` ('load': the load).
    from_point: str | None = None
    to_point: str = LOAD
    #: A rigid-body load (``Scenario.body``): the body's lifting point (``body.LiftingPoint.name``)
    #: where the string's end on the load is tied; None for a point load.
    lifting_point: str | None = None


@dataclass(frozen=True)
class PointSpec:
    """An intermediate free point of a rigging network (a hook, a latch): its name, its mass (kg)
    and its position at the rest point under level gravity (m, support frame)."""

    name: str
    mass_kg: float
    rest_position_m: Vec3


@dataclass(frozen=True)
class Geometry:
    """A suspension: its strings and the load's static rest point under level gravity (m)."""

    preset: str
    strings: tuple[StringSpec, ...]
    rest_point_m: Vec3
    #: Intermediate free points of a rigging network (``hook``); empty for the presets above.
    points: tuple[PointSpec, ...] = ()

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.strings)

    @property
    def anchors_m(self) -> np.ndarray:
        """Anchors as an (N, 3) array, metres."""
        return np.array([s.anchor_m for s in self.strings], dtype=float)

    @property
    def rest_lengths_m(self) -> np.ndarray:
        return np.array([s.rest_length_m for s in self.strings], dtype=float)

    def index(self, name: str) -> int:
        return self.names.index(name)

    def with_winches(self, winches: dict[str, str]) -> Geometry:
        """The same suspension with strings wound on winches ({string name: winch name})."""
        for name, w in winches.items():
            if name not in self.names:
                raise ConfigError('geometry.winches', name, 'one of the strings ' + ', '.join(self.names))
            if not isinstance(w, str) or not w:
                raise ConfigError(f'geometry.strings.{name}.winch', w, 'a winch name')
        specs = tuple(StringSpec(s.name, s.anchor_m, s.rest_length_m, winches.get(s.name, s.winch), s.from_point,
                                 s.to_point, s.lifting_point) for s in self.strings)
        return Geometry(self.preset, specs, self.rest_point_m, self.points)


def _finite_positive(key: str, value: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(key, value, 'a number')
    if not math.isfinite(value) or value <= 0.0:
        raise ConfigError(key, value, 'a finite number > 0')
    return float(value)


def two_string(alpha_deg: float, drop_m: float) -> Geometry:
    """The V-shaped two-string pendulum of thesis Fig. 4 (string length l = drop / cos alpha)."""
    if isinstance(alpha_deg, bool) or not isinstance(alpha_deg, (int, float)) or not (
        math.isfinite(alpha_deg) and 0.0 < alpha_deg < 90.0
    ):
        raise ConfigError('geometry.alpha_deg', alpha_deg, 'an angle in (0, 90) degrees')
    drop = _finite_positive('geometry.drop_m', drop_m)
    alpha = math.radians(alpha_deg)
    length = drop / math.cos(alpha)
    half = length * math.sin(alpha)
    return Geometry(
        preset='two_string',
        strings=(
            StringSpec('s1', (half, 0.0, 0.0), length),
            StringSpec('s2', (-half, 0.0, 0.0), length),
        ),
        rest_point_m=(0.0, 0.0, -drop),
    )


def four_string(height_m: float, length_front_m: float, length_side_m: float) -> Geometry:
    """The four-string pendulum of thesis Sec. III (l = sqrt(H^2 + (Lf/2)^2 + (Ls/2)^2), eq. 3.7)."""
    h = _finite_positive('geometry.height_m', height_m)
    lf = _finite_positive('geometry.length_front_m', length_front_m)
    ls = _finite_positive('geometry.length_side_m', length_side_m)
    length = math.sqrt(h * h + (lf / 2) ** 2 + (ls / 2) ** 2)
    x, y = ls / 2, lf / 2
    return Geometry(
        preset='four_string',
        strings=(
            StringSpec('s1', (x, -y, 0.0), length),
            StringSpec('s2', (-x, -y, 0.0), length),
            StringSpec('s3', (-x, y, 0.0), length),
            StringSpec('s4', (x, y, 0.0), length),
        ),
        rest_point_m=(0.0, 0.0, -h),
    )


def custom(names: Sequence[str], anchors_m: Sequence[Sequence[float]],
           rest_lengths_m: Sequence[float]) -> Geometry:
    """Any suspension: named anchors (support frame, m) and rest lengths (m)."""
    if len(names) == 0:
        raise ConfigError('geometry.strings', list(names), 'at least one string')
    if len(set(names)) != len(names):
        raise ConfigError('geometry.strings', list(names), 'unique string names')
    if not (len(names) == len(anchors_m) == len(rest_lengths_m)):
        raise ConfigError('geometry.strings', list(names), 'one anchor and one rest length per string')
    specs = []
    for name, anchor, length in zip(names, anchors_m, rest_lengths_m, strict=True):
        key = f'geometry.strings.{name}'
        if not isinstance(name, str) or not name or not all(c.isalnum() or c == '_' for c in name):
            raise ConfigError('geometry.strings.name', name, 'a non-empty name of letters, digits or _')
        if len(anchor) != 3 or not all(
            isinstance(c, (int, float)) and not isinstance(c, bool) and math.isfinite(c) for c in anchor
        ):
            raise ConfigError(f'{key}.anchor_m', list(anchor), 'three finite coordinates [x, y, z] in m')
        specs.append(StringSpec(name, (float(anchor[0]), float(anchor[1]), float(anchor[2])),
                                _finite_positive(f'{key}.rest_length_m', length)))
    rest = _lowest_reachable_point(specs)
    return Geometry(preset='custom', strings=tuple(specs), rest_point_m=rest)


def _lowest_reachable_point(specs: Sequence[StringSpec]) -> Vec3:
    """Minimum of z over the intersection of the balls |x - a_i| <= L_i (SLSQP), checked."""
    anchors = np.array([s.anchor_m for s in specs])
    lengths = np.array([s.rest_length_m for s in specs])
    if len(specs) == 1:
        a = anchors[0]
        return (float(a[0]), float(a[1]), float(a[2] - lengths[0]))
    # Start from the lowest point of the shortest string's ball, pulled towards the anchors' centre.
    x0 = anchors.mean(axis=0) - np.array([0.0, 0.0, lengths.min() * 0.5])
    cons = [{'type': 'ineq',
             'fun': (lambda x, a=a, L=L: L * L - float(np.dot(x - a, x - a))),
             'jac': (lambda x, a=a: -2.0 * (x - a))} for a, L in zip(anchors, lengths, strict=True)]
    res = minimize(lambda x: x[2], x0, jac=lambda x: np.array([0.0, 0.0, 1.0]), method='SLSQP',
                   constraints=cons, options={'ftol': 1e-12, 'maxiter': 500})
    x = np.asarray(res.x, dtype=float)
    excess = np.linalg.norm(anchors - x, axis=1) - lengths
    if float(excess.max()) > 1e-6:  # SLSQP's own flag is unreliable near ftol
        raise ConfigError('geometry.strings', [s.name for s in specs],
                          'anchors and rest lengths the load can hang from (the strings cannot all '
                          f'reach one point: the closest attempt overstretches by {float(excess.max()):.3g} m)')
    # Polish with Newton on the KKT system of the taut set: e_z + sum_i mu_i (x - a_i) = 0,
    # |x - a_i|^2 = L_i^2 (SLSQP stops ~1e-8 m short; the rest point is used for the margin).
    taut = np.flatnonzero(excess > -1e-6)
    x = kkt_rest_newton(x, anchors[taut], lengths[taut], 1e-15, 20)[0]
    return (float(x[0]), float(x[1]), float(x[2]))


def kkt_rest_newton(x: np.ndarray, a_t: np.ndarray, l_t: np.ndarray, tol: float, max_iter: int,
                    ) -> tuple[np.ndarray, np.ndarray, bool]:
    """Newton from ``x`` on the KKT system of the lowest point with the strings (anchors ``a_t``,
    lengths ``l_t``) at full length: ``e_z + sum_i mu_i (x - a_i) = 0``, ``|x - a_i|^2 = L_i^2``.

    Returns ``(x, mu, converged)``: converged when the residual's largest component fell below
    ``tol`` within ``max_iter`` steps (the last iterate otherwise).  The one solver of the rest
    point (this module's presets, and ``statics`` for the paid-out lengths of winches)."""
    k = len(l_t)
    ez = np.array([0.0, 0.0, 1.0])
    mu = np.linalg.lstsq((x - a_t).T, -ez, rcond=None)[0]
    for _ in range(max_iter):
        d = x - a_t
        F = np.concatenate([ez + d.T @ mu, 0.5 * (np.sum(d * d, axis=1) - l_t ** 2)])
        if float(np.abs(F).max()) < tol:
            return x, mu, True
        J = np.zeros((3 + k, 3 + k))
        J[:3, :3] = np.eye(3) * mu.sum()
        J[:3, 3:] = d.T
        J[3:, :3] = d
        step = np.linalg.lstsq(J, -F, rcond=None)[0]
        x = x + step[:3]
        mu = mu + step[3:]
    return x, mu, False


def hook(fall_length_m: float, hook_mass_kg: float, sling_lengths_m: Sequence[float],
         anchor_m: Sequence[float] = (0.0, 0.0, 0.0)) -> Geometry:
    """One fall from an anchor to a hook of mass ``hook_mass_kg``, one sling per entry of
    ``sling_lengths_m`` from the hook to the load (a point load: the slings are parallel and
    share it, the shortest ones taut).  Strings ``fall``, ``sling1`` ...; the point ``hook``.  At
    rest the hook hangs ``fall_length_m`` below the anchor and the load the shortest sling below it."""
    lf = _finite_positive('geometry.fall_length_m', fall_length_m)
    mh = _finite_positive('geometry.hook_mass_kg', hook_mass_kg)
    if len(sling_lengths_m) == 0:
        raise ConfigError('geometry.sling_lengths_m', list(sling_lengths_m), 'at least one sling')
    ls = [_finite_positive(f'geometry.sling_lengths_m[{k}]', v) for k, v in enumerate(sling_lengths_m)]
    if len(anchor_m) != 3 or not all(isinstance(c, (int, float)) and math.isfinite(c) for c in anchor_m):
        raise ConfigError('geometry.anchor_m', list(anchor_m), 'three finite coordinates [x, y, z] in m')
    a = (float(anchor_m[0]), float(anchor_m[1]), float(anchor_m[2]))
    hook_at = (a[0], a[1], a[2] - lf)
    strings = [StringSpec('fall', a, lf, to_point='hook')]
    strings += [StringSpec(f'sling{k + 1}', hook_at, L, from_point='hook') for k, L in enumerate(ls)]
    return Geometry('hook', tuple(strings), (a[0], a[1], hook_at[2] - min(ls)),
                    (PointSpec('hook', mh, hook_at),))


def network(points: Sequence[PointSpec], strings: Sequence[StringSpec], rest_point_m: Sequence[float]) -> Geometry:
    """A general rigging network: named intermediate points (their rest positions given) and strings
    between any two of the anchors, the points and the load (``StringSpec.from_point`` /
    ``to_point``), with the load's rest point; checked: unique names, known ends, finite values,
    every string reaching its ends at rest (within 1e-6 m)."""
    names = [p.name for p in points]
    if len(set(names)) != len(names) or LOAD in names:
        raise ConfigError('geometry.points', names, f'unique point names other than {LOAD!r}')
    for p in points:
        _finite_positive(f'geometry.points.{p.name}.mass_kg', p.mass_kg)
        if len(p.rest_position_m) != 3 or not all(math.isfinite(c) for c in p.rest_position_m):
            raise ConfigError(f'geometry.points.{p.name}.rest_position_m', list(p.rest_position_m),
                              'three finite coordinates in m')
    if len({s.name for s in strings}) != len(strings) or not strings:
        raise ConfigError('geometry.strings', [s.name for s in strings], 'at least one string, unique names')
    where = {p.name: p.rest_position_m for p in points}
    where[LOAD] = (float(rest_point_m[0]), float(rest_point_m[1]), float(rest_point_m[2]))
    for s in strings:
        _check_link(s, where)
    return Geometry('network', tuple(strings), where[LOAD], tuple(points))


def _check_link(s: StringSpec, where: dict[str, Vec3]) -> None:
    """A network string: a length > 0, known ends, two different ends, reaching them at rest."""
    _finite_positive(f'geometry.strings.{s.name}.rest_length_m', s.rest_length_m)
    for end in (s.from_point, s.to_point):
        if end is not None and end not in where:
            raise ConfigError(f'geometry.strings.{s.name}', end, 'an end among ' + ', '.join(where))
    if s.from_point == s.to_point:
        raise ConfigError(f'geometry.strings.{s.name}.to_point', s.to_point, 'an end other than from_point')
    upper = where[s.from_point] if s.from_point is not None else s.anchor_m
    if math.dist(upper, where[s.to_point]) > s.rest_length_m + 1e-6:
        raise ConfigError(f'geometry.strings.{s.name}.rest_length_m', s.rest_length_m,
                          f'a length that reaches its ends at rest ({math.dist(upper, where[s.to_point]):.9g} m)')
