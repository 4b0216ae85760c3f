"""Design tools: optimal V angle (eq. 2.64, Fig. 93), four-string spread (Sec. III.B), design check.

All three evaluate tensions and margins with the one shared statics (``physics.statics``):
the optimisers are numerical (bracketing and bounded scalar minimisation for the V, SLSQP for the
four-string spread) over the quasi-static tensions at the vertices of the acceleration envelope,
so they are checked against the thesis's closed forms rather than built from them.

Thesis axes: X'' forward (our ``xdd``), Y'' up (our ``zdd``), Z'' lateral to the right (our
``-ydd``).  Envelopes are of the support's kinematic acceleration (m/s^2, gravity not included).

Bad input never yields NaN: an envelope no design can satisfy, bounds that exclude every design,
or a vertical acceleration that lifts the load (g + Y'' <= 0) raise ``DesignInfeasibleError``
naming the constraint and by how much.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from itertools import product
from typing import Any

import numpy as np
from scipy.optimize import brentq, minimize, minimize_scalar

from ..errors import ConfigError, DesignInfeasibleError
from ..physics.geometry import Geometry, four_string, two_string
from ..physics.kinematics import STANDARD_GRAVITY_MPS2, SupportState
from ..physics.statics import holding_tensions, margin_report

G = STANDARD_GRAVITY_MPS2
#: DNV slack-sling criterion: at least 10 % of the static tension must remain (DESIGN.md).
DNV_SLACK_MARGIN = 0.1


def _num(key: str, value: float, *, positive: bool = False, nonneg: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(key, value, 'a finite number')
    if positive and value <= 0.0:
        raise ConfigError(key, value, 'a finite number > 0')
    if nonneg and value < 0.0:
        raise ConfigError(key, value, 'a finite number >= 0')
    return float(value)


def _state(xdd: float, ydd: float, zdd: float, g: float) -> SupportState:
    return SupportState(linear_accel_mps2=(xdd, ydd, zdd), gravity_mps2=(0.0, 0.0, -g))


def _check_lift(zdd_min: float, g: float) -> None:
    if g + zdd_min <= 0.0:
        raise DesignInfeasibleError(
            f"vertical envelope lifts the load: g + Y''_min = {g:.6g} + ({zdd_min:.6g}) = "
            f"{g + zdd_min:.6g} m/s^2 <= 0; Y''_min must rise by more than {-(g + zdd_min):.6g} m/s^2 "
            'for any string to hold the load')


# --- optimal V angle -------------------------------------------------------------------------------

@dataclass(frozen=True)
class AlphaDesign:
    """Optimum characteristic angle of the V over an envelope (|X''| <= xdd_max, Y'' in [min, max])."""

    alpha_deg: float
    tension_n: float                 # largest string tension over the envelope at the optimum
    tension_per_weight: float        # tension_n / (m g)
    stability_binds: bool            # the optimum sits on the stability (margin) constraint
    stops_dead_at_first_switch: bool  # alpha >= 45 deg: r = 0 switch removes all speed
    unconstrained_alpha_deg: float   # where the tension alone is least
    stability_alpha_deg: float       # smallest angle meeting the margin at every vertex
    min_margin: float                # required quasi-static margin (0: eq. 2.63, 0.1: DNV)
    margin_at_optimum: float         # worst-vertex margin of the chosen design
    xdd_max_mps2: float
    zdd_min_mps2: float
    zdd_max_mps2: float
    mass_kg: float
    gravity_mps2: float

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def _v_vertices(xdd_max: float, zdd_min: float, zdd_max: float) -> list[tuple[float, float]]:
    return [(x, z) for x in (-xdd_max, xdd_max) for z in (zdd_min, zdd_max)]


def _v_worst(alpha_deg: float, vertices: Sequence[tuple[float, float]], mass_kg: float,
             g: float) -> tuple[float, float]:
    """(largest tension N, smallest margin) of the V at ``alpha_deg`` over the envelope vertices."""
    geo = two_string(alpha_deg, 1.0)
    t_max, margin = -math.inf, math.inf
    for x, z in vertices:
        rep = margin_report(geo, mass_kg, _state(x, 0.0, z, g))
        t_max = max(t_max, max(rep.tensions_n))
        margin = min(margin, rep.margin)
    return t_max, margin


def optimal_alpha(xdd_max_mps2: float, zdd_min_mps2: float, zdd_max_mps2: float, *,
                  mass_kg: float = 1.0, gravity_mps2: float = G, min_margin: float = 0.0,
                  alpha_min_deg: float = 1.0, alpha_max_deg: float = 89.0) -> AlphaDesign:
    """Minimise the V's largest string tension over the envelope subject to stability (Fig. 93).

    Envelope: |X''| <= ``xdd_max``, ``zdd_min`` <= Y'' <= ``zdd_max`` (planar, in the V's plane).
    Constraint: quasi-static margin >= ``min_margin`` at every vertex (``min_margin`` = 0 is the
    thesis's eq. 2.63, both strings taut; 0.1 is the DNV slack criterion).  Tensions and margins
    are the shared statics' (eq. 2.62 for the V), the largest at (X''max, Y''max) and the
    smallest margin at (X''max, Y''min).  The margin rises with alpha, so the constraint is the
    bracketed root alpha_stab; the tension is unimodal in alpha, minimised on
    [max(alpha_min, alpha_stab), alpha_max] by bounded Brent.
    """
    x = abs(_num('xdd_max_mps2', xdd_max_mps2))
    zmin, zmax = _num('ydd_min_mps2', zdd_min_mps2), _num('ydd_max_mps2', zdd_max_mps2)
    if zmin > zmax:
        raise ConfigError('ydd_min_mps2', zdd_min_mps2, f"<= ydd_max_mps2 = {zdd_max_mps2}")
    m = _num('mass_kg', mass_kg, positive=True)
    g = _num('gravity_mps2', gravity_mps2, positive=True)
    req = _num('min_margin', min_margin)
    if not req < 1.0:
        raise ConfigError('min_margin', min_margin, 'a required margin < 1 (1 is the margin at rest)')
    lo = _num('alpha_min_deg', alpha_min_deg)
    hi = _num('alpha_max_deg', alpha_max_deg)
    if not 0.0 < lo < hi < 90.0:
        raise ConfigError('alpha_min_deg/alpha_max_deg', (alpha_min_deg, alpha_max_deg),
                          'bounds with 0 < alpha_min < alpha_max < 90 deg')
    _check_lift(zmin, g)
    vertices = _v_vertices(x, zmin, zmax)

    def margin_gap(a_deg: float) -> float:
        return _v_worst(a_deg, vertices, m, g)[1] - req

    # Vertical part alone: margin = (g + Y''min) / g at best (alpha -> 90 deg removes X'' load).
    best_possible = (g + zmin) / g
    if best_possible <= req:
        raise DesignInfeasibleError(
            f"stability: even with X'' = 0 the margin is (g + Y''_min)/g = {best_possible:.6g}, "
            f'below the required {req:.6g} by {req - best_possible:.6g}; no angle helps')
    if margin_gap(lo) >= 0.0:
        # satisfied at the lower bound; where would it bind (for the report)?
        a_stab = 0.0 if margin_gap(1e-9) >= 0.0 else brentq(margin_gap, 1e-9, lo, xtol=1e-13)
    elif margin_gap(hi) < 0.0:
        # the root lies beyond the upper bound (or nowhere below 90 deg)
        top = 89.9999  # beyond this two_string's statics lose digits (l = drop / cos(alpha))
        a_need = brentq(margin_gap, hi, top, xtol=1e-13) if margin_gap(top) >= 0.0 else top
        raise DesignInfeasibleError(
            f"stability: margin >= {req:.6g} at X''max = {x:.6g}, Y''min = {zmin:.6g} m/s^2 needs "
            f'alpha >= {a_need:.4f} deg, above alpha_max = {hi:.6g} deg by {a_need - hi:.4f} deg '
            f'(worst-vertex margin at alpha_max is {margin_gap(hi) + req:.6g})')
    else:
        a_stab = brentq(margin_gap, lo, hi, xtol=1e-13)
    a_floor = max(lo, a_stab)

    def worst_tension(a_deg: float) -> float:
        return _v_worst(a_deg, vertices, m, g)[0]

    res = minimize_scalar(worst_tension, bounds=(a_floor, hi), method='bounded',
                          options={'xatol': 1e-10})
    a_opt = float(res.x)
    # bounded Brent never evaluates the endpoints exactly: take them when at least as good
    for cand in (a_floor, hi):
        if worst_tension(cand) <= worst_tension(a_opt):
            a_opt = cand
    # the unconstrained optimum (no stability constraint), for the report
    res_u = minimize_scalar(worst_tension, bounds=(lo, hi), method='bounded', options={'xatol': 1e-10})
    a_unc = float(res_u.x)
    for cand in (lo, hi):
        if worst_tension(cand) <= worst_tension(a_unc):
            a_unc = cand
    t_opt, margin_opt = _v_worst(a_opt, vertices, m, g)
    binds = a_opt == a_floor and a_stab > lo and a_unc < a_stab
    return AlphaDesign(
        alpha_deg=a_opt, tension_n=t_opt, tension_per_weight=t_opt / (m * g),
        stability_binds=bool(binds), stops_dead_at_first_switch=a_opt >= 45.0,
        unconstrained_alpha_deg=a_unc, stability_alpha_deg=float(a_stab), min_margin=req,
        margin_at_optimum=margin_opt, xdd_max_mps2=x, zdd_min_mps2=zmin, zdd_max_mps2=zmax,
        mass_kg=m, gravity_mps2=g)


# --- four-string spread ----------------------------------------------------------------------------

@dataclass(frozen=True)
class FourStringDesign:
    """Optimum L_front, L_side for a given H over an envelope (thesis Sec. III.B)."""

    height_m: float
    length_front_m: float
    length_side_m: float
    tension_n: float               # largest string tension over the envelope vertices
    tension_per_weight: float
    worst_margin: float            # smallest margin over the vertices (>= min_margin)
    limiting_vertex_mps2: tuple[float, float, float]  # (xdd, ydd, zdd) of the worst margin
    stability_binds: bool
    unconstrained_length_front_m: float
    unconstrained_length_side_m: float
    unconstrained_tension_n: float
    unconstrained_worst_margin: float
    min_margin: float
    length_min_m: float
    length_max_m: float
    vertex_margins: tuple[float, ...]
    mass_kg: float
    gravity_mps2: float

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def four_string_vertices(xdd_max: float, zdd_lat_max: float, vert_min: float,
                         vert_max: float) -> list[tuple[float, float, float]]:
    """The 8 envelope vertices as our (xdd, ydd, zdd); thesis Z'' (right) = -ydd."""
    return [(x, -zl, v) for x, zl, v in product((-xdd_max, xdd_max), (-zdd_lat_max, zdd_lat_max),
                                                  (vert_min, vert_max))]


def four_string_worst(height_m: float, length_front_m: float, length_side_m: float,
                      vertices: Sequence[tuple[float, float, float]], mass_kg: float,
                      g: float) -> tuple[float, float, int, list[float]]:
    """(largest tension, smallest margin, index of the worst-margin vertex, margins per vertex)."""
    geo = four_string(height_m, length_front_m, length_side_m)
    t_max, margins = -math.inf, []
    for v in vertices:
        rep = margin_report(geo, mass_kg, _state(*v, g))
        t_max = max(t_max, max(rep.tensions_n))
        margins.append(rep.margin)
    k = int(np.argmin(margins))
    return t_max, margins[k], k, margins


def optimal_four_string(height_m: float, xdd_max_mps2: float, lateral_max_mps2: float,
                        zdd_min_mps2: float, zdd_max_mps2: float, *, mass_kg: float = 1.0,
                        gravity_mps2: float = G, length_min_m: float = 0.2, length_max_m: float = 10.0,
                        min_margin: float = 0.0) -> FourStringDesign:
    """Minimise the largest tension over (L_front, L_side) in [length_min, length_max]^2, H fixed.

    Constraint: every string taut with margin >= ``min_margin`` at every vertex of the envelope
    |X''| <= xdd_max, |Z''| <= lateral_max, Y'' in [zdd_min, zdd_max].  Epigraph form solved by
    SLSQP (min t s.t. T_i(vertex) <= t, margin_i(vertex) >= min_margin), from a grid's best
    feasible point; a final radial step to the feasible side makes the constraints hold exactly
    (the margins rise with both spreads).

    The thesis's example (H = 1 m, |X''|, |Z''|, Y''max = g/3, Y''min = -g/3) lands at
    L_front = L_side = 2 m, T = (sqrt(3)/2) m g, as the thesis found.  Why: by eq. (3.9) the
    worst string at (X''max, Z''max, Y''min) stays taut only if 2 X''/L_side + 2 Z''/L_front <=
    (g + Y''min)/H, i.e. 1/L_side + 1/L_front <= 1.  The tension alone would be least at
    L_front = L_side = 2^(1/3) = 1.26 m (there a string goes slack, margin -0.39), so the
    constraint binds; on it the objective is (m g / 2) sqrt(1 + (L_front^2 + L_side^2)/4),
    least where L_front^2 + L_side^2 is -- the symmetric point, 2 m each.  In general the optimum
    on the boundary is L_side : L_front = X''^(1/3) : Z''^(1/3).
    """
    H = _num('height_m', height_m, positive=True)
    x = abs(_num('xdd_max_mps2', xdd_max_mps2))
    zl = abs(_num('lateral_max_mps2', lateral_max_mps2))
    vmin, vmax = _num('ydd_min_mps2', zdd_min_mps2), _num('ydd_max_mps2', zdd_max_mps2)
    if vmin > vmax:
        raise ConfigError('ydd_min_mps2', zdd_min_mps2, f'<= ydd_max_mps2 = {zdd_max_mps2}')
    m = _num('mass_kg', mass_kg, positive=True)
    g = _num('gravity_mps2', gravity_mps2, positive=True)
    req = _num('min_margin', min_margin)
    if not req < 1.0:
        raise ConfigError('min_margin', min_margin, 'a required margin < 1')
    lmin = _num('length_min_m', length_min_m, positive=True)
    lmax = _num('length_max_m', length_max_m, positive=True)
    if not lmin < lmax:
        raise ConfigError('length_min_m/length_max_m', (length_min_m, length_max_m),
                          'length_min < length_max')
    _check_lift(vmin, g)
    verts = four_string_vertices(x, zl, vmin, vmax)

    def worst(lf: float, ls: float) -> tuple[float, float, int, list[float]]:
        return four_string_worst(H, lf, ls, verts, m, g)

    # Widest design: the best margin any design in the bounds can reach.
    _, wide_margin, wide_k, _ = worst(lmax, lmax)
    if wide_margin < req:
        best_possible = (g + vmin) / g
        hint = (f'; even infinitely wide the margin is at most (g + Y\'\'min)/g = {best_possible:.6g}'
                if best_possible < req else f'; widen length_max_m beyond {lmax:.6g} m')
        raise DesignInfeasibleError(
            f'stability: no L_front, L_side in [{lmin:.6g}, {lmax:.6g}] m keeps margin >= {req:.6g} at '
            f'every envelope vertex: at the widest design ({lmax:.6g} m x {lmax:.6g} m) vertex '
            f'{verts[wide_k]} m/s^2 has margin {wide_margin:.6g}, short by {req - wide_margin:.6g}{hint}')

    # per-string tensions at each vertex, for the SLSQP constraints
    def tensions_and_margins(lf: float, ls: float) -> tuple[np.ndarray, np.ndarray]:
        geo = four_string(H, lf, ls)
        ts, ms = [], []
        for v in verts:
            rep = margin_report(geo, m, _state(*v, g))
            ts.append(rep.tensions_n)
            ms.append(np.array(rep.tensions_n) / np.array(rep.static_tensions_n))
        return np.array(ts).ravel(), np.array(ms).ravel()

    # coarse log-spaced grid for a start (and for the unconstrained optimum's start)
    grid = np.geomspace(lmin, lmax, 25)
    best_f = best_u = None
    best_fv = best_uv = math.inf
    for lf in grid:
        for ls in grid:
            t, mg, _, _ = worst(float(lf), float(ls))
            if t < best_uv:
                best_u, best_uv = (float(lf), float(ls)), t
            if mg >= req and t < best_fv:
                best_f, best_fv = (float(lf), float(ls)), t
    if best_f is None:
        best_f = (lmax, lmax)

    def solve(start: tuple[float, float], constrained: bool) -> tuple[float, float]:
        t0 = worst(*start)[0]
        cons: list[dict[str, Any]] = [{'type': 'ineq',
                                       'fun': lambda z: z[2] - tensions_and_margins(z[0], z[1])[0]}]
        if constrained:
            cons.append({'type': 'ineq', 'fun': lambda z: tensions_and_margins(z[0], z[1])[1] - req})
        res = minimize(lambda z: z[2], np.array([start[0], start[1], t0]), method='SLSQP',
                       jac=lambda z: np.array([0.0, 0.0, 1.0]),
                       bounds=[(lmin, lmax), (lmin, lmax), (0.0, None)], constraints=cons,
                       options={'ftol': 1e-13, 'maxiter': 300})
        lf, ls = float(np.clip(res.x[0], lmin, lmax)), float(np.clip(res.x[1], lmin, lmax))
        return lf, ls

    lf_u, ls_u = solve(best_u if best_u is not None else best_f, constrained=False)
    t_u, margin_u, _, _ = worst(lf_u, ls_u)
    lf, ls = solve(best_f, constrained=True)
    # restore exact feasibility: scale both spreads up (margins rise with them), capped at lmax
    if worst(lf, ls)[1] < req:
        smax = lmax / max(lf, ls)

        def gap(s: float) -> float:
            return worst(min(lf * s, lmax), min(ls * s, lmax))[1] - req
        if gap(smax) < 0.0:
            lf, ls = lmax, lmax
        else:
            s = brentq(gap, 1.0, smax, xtol=1e-15)
            while gap(s) < 0.0:
                s = min(smax, s * (1 + 4e-16) + 1e-15)
            lf, ls = min(lf * s, lmax), min(ls * s, lmax)
    t_opt, margin_opt, k, margins = worst(lf, ls)
    binds = margin_u < req and abs(margin_opt - req) < 1e-6
    return FourStringDesign(
        height_m=H, length_front_m=lf, length_side_m=ls, tension_n=t_opt, tension_per_weight=t_opt / (m * g),
        worst_margin=margin_opt, limiting_vertex_mps2=verts[k], stability_binds=bool(binds),
        unconstrained_length_front_m=lf_u, unconstrained_length_side_m=ls_u, unconstrained_tension_n=t_u,
        unconstrained_worst_margin=margin_u, min_margin=req, length_min_m=lmin, length_max_m=lmax,
        vertex_margins=tuple(margins), mass_kg=m, gravity_mps2=g)


# --- design check for any geometry ------------------------------------------------------------------

@dataclass(frozen=True)
class Envelope:
    """Support linear-acceleration envelope (support frame, m/s^2): a box, and its inscribed ellipsoid.

    ``lower``/``upper`` bound (xdd, ydd, zdd).  Checked points: the box's corners and, if
    ``ellipsoid_samples`` > 0, that many points spread evenly (Fibonacci lattice) over the
    ellipsoid inscribed in the box, plus its centre.
    """

    lower_mps2: tuple[float, float, float]
    upper_mps2: tuple[float, float, float]
    ellipsoid_samples: int = 200

    def __post_init__(self) -> None:
        for i, (lo, hi) in enumerate(zip(self.lower_mps2, self.upper_mps2, strict=True)):
            axis = 'xyz'[i]
            for v in (lo, hi):
                if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                    raise ConfigError(f'envelope.{axis}', (lo, hi), 'finite bounds in m/s^2')
            if lo > hi:
                raise ConfigError(f'envelope.{axis}', (lo, hi), 'min <= max')
        if isinstance(self.ellipsoid_samples, bool) or not isinstance(self.ellipsoid_samples, int) \
                or self.ellipsoid_samples < 0:
            raise ConfigError('envelope.ellipsoid_samples', self.ellipsoid_samples, 'an integer >= 0')

    def corners(self) -> list[tuple[float, float, float]]:
        lo, hi = self.lower_mps2, self.upper_mps2
        pts = {(a, b, c) for a in (lo[0], hi[0]) for b in (lo[1], hi[1]) for c in (lo[2], hi[2])}
        return sorted(pts)

    def ellipsoid_points(self) -> list[tuple[float, float, float]]:
        n = self.ellipsoid_samples
        if n == 0:
            return []
        c = (np.array(self.lower_mps2) + np.array(self.upper_mps2)) / 2
        r = (np.array(self.upper_mps2) - np.array(self.lower_mps2)) / 2
        k = np.arange(n) + 0.5
        z = 1.0 - 2.0 * k / n
        phi = math.pi * (3.0 - math.sqrt(5.0)) * k
        rho = np.sqrt(1.0 - z * z)
        unit = np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=1)
        pts = c + unit * r
        return [tuple(float(v) for v in p) for p in np.vstack([c, pts])]  # type: ignore[misc]


def parse_envelope(text: str, ellipsoid_samples: int = 200) -> Envelope:
    """``'x=-2:2,y=-1:1,z=-3:3'``: support-frame (REP-103: x forward, y left, z up) linear
    acceleration bounds in m/s^2; an axis left out is 0; ``x=a`` alone means ``-a:a``."""
    lower, upper = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
    seen: set[str] = set()
    axes = ('x', 'y', 'z')
    for part in (p.strip() for p in text.split(',') if p.strip()):
        key, sep, val = part.partition('=')
        key = key.strip()
        if not sep or key not in axes or key in seen:
            raise ConfigError('envelope', text,
                              "comma-separated 'x=MIN:MAX', 'y=...', 'z=...' (each axis once)")
        seen.add(key)
        i = axes.index(key)
        try:
            if ':' in val:
                a, b = val.split(':', 1)
                lo_v, hi_v = float(a), float(b)
            else:
                hi_v = abs(float(val))
                lo_v = -hi_v
        except ValueError:
            raise ConfigError(f'envelope.{key}', val, 'MIN:MAX or a magnitude, in m/s^2') from None
        lower[i], upper[i] = lo_v, hi_v
    if not seen:
        raise ConfigError('envelope', text, "at least one axis, e.g. 'x=-2:2,z=-3:3'")
    return Envelope((lower[0], lower[1], lower[2]), (upper[0], upper[1], upper[2]), ellipsoid_samples)


@dataclass(frozen=True)
class StringCheck:
    name: str
    static_tension_n: float
    max_tension_n: float           # pull-only (holding) statics: after slack strings let go
    max_tension_at_mps2: tuple[float, float, float]
    min_quasi_static_tension_n: float   # minimum-norm statics (negative: would have to push)
    min_ratio: float | None              # min T / T_static (minimum-norm); None: slack at rest
    swl_ok: bool | None


@dataclass(frozen=True)
class DesignCheck:
    """Worst cases of a suspension over an envelope, against the DNV slack criterion and a SWL."""

    worst_margin: float
    worst_margin_at_mps2: tuple[float, float, float]
    limiting_string: str | None   # None: the taut strings cannot balance the load there at all
    balanced_everywhere: bool
    warn_margin: float
    slack_criterion_ok: bool      # worst_margin >= warn_margin (DNV: 10 % of static remains)
    safe_working_load_n: float | None
    swl_ok: bool | None
    points_checked: int
    strings: tuple[StringCheck, ...] = field(default_factory=tuple)

    @property
    def ok(self) -> bool:
        return self.slack_criterion_ok and self.swl_ok is not False

    def as_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d['ok'] = self.ok
        return d


def design_check(geometry: Geometry, mass_kg: float, envelope: Envelope, *, gravity_mps2: float = G,
                 warn_margin: float = DNV_SLACK_MARGIN,
                 safe_working_load_n: float | None = None) -> DesignCheck:
    """Worst margin and tensions over the envelope's box corners and sampled ellipsoid.

    Margins are the shared quasi-static margin; maximum tensions are the pull-only (holding)
    statics, which load the remaining strings once one has gone slack.  For a balanced suspension
    the tensions are linear in the acceleration, so the box's extremes are at its corners (exact);
    the ellipsoid samples matter when the envelope is the ellipsoid (their extremes converge as
    the samples grow) and for the unbalanced residual of a V or a single string.
    """
    m = _num('mass_kg', mass_kg, positive=True)
    g = _num('gravity_mps2', gravity_mps2, positive=True)
    warn = _num('warn_margin', warn_margin)
    swl = None if safe_working_load_n is None else _num('safe_working_load_n', safe_working_load_n,
                                                         positive=True)
    points = envelope.corners() + envelope.ellipsoid_points()
    n = len(geometry.strings)
    t_max = np.full(n, -math.inf)
    t_max_at: list[tuple[float, float, float]] = [points[0]] * n
    t_min = np.full(n, math.inf)
    ratio_min = np.full(n, math.inf)
    worst, worst_at, limiting, balanced_all = math.inf, points[0], None, True
    static = None
    for p in points:
        state = _state(*p, g)
        rep = margin_report(geometry, m, state)
        static = np.array(rep.static_tensions_n)
        # swung (a V across its plane, one string): its tensions there; else the pull-only ones at rest
        hold = np.maximum(np.array(rep.tensions_n), 0.0) if rep.swung else holding_tensions(geometry, m, state)[0]
        qs = np.array(rep.tensions_n)
        with np.errstate(divide='ignore', invalid='ignore'):
            ratio = np.where(static > 0.0, qs / np.where(static > 0.0, static, 1.0), math.inf)
        for i in range(n):
            if hold[i] > t_max[i]:
                t_max[i], t_max_at[i] = hold[i], p
        t_min = np.minimum(t_min, qs)
        ratio_min = np.minimum(ratio_min, ratio)
        balanced_all = balanced_all and rep.balanced
        if rep.margin < worst:
            worst, worst_at, limiting = rep.margin, p, rep.limiting_string
    assert static is not None
    strings = tuple(
        StringCheck(name=geometry.names[i], static_tension_n=float(static[i]), max_tension_n=float(t_max[i]),
                    max_tension_at_mps2=t_max_at[i], min_quasi_static_tension_n=float(t_min[i]),
                    min_ratio=float(ratio_min[i]) if math.isfinite(ratio_min[i]) else None,
                    swl_ok=None if swl is None else bool(t_max[i] <= swl))
        for i in range(n))
    return DesignCheck(
        worst_margin=float(worst), worst_margin_at_mps2=worst_at, limiting_string=limiting,
        balanced_everywhere=balanced_all, warn_margin=warn, slack_criterion_ok=bool(worst >= warn),
        safe_working_load_n=swl, swl_ok=None if swl is None else all(s.swl_ok for s in strings),
        points_checked=len(points), strings=strings)
