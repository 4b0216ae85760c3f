"""Impacts of rigid strings: the impulse complementarity problem, restitution and the Zeno limits.

A string becoming taut with the load moving outward along it takes an impulse.  Over the
strings then at full length (``cand``) the impulses P solve

    P >= 0,  u = G P / m - (n . v-) - r (n . v-)^+ >= 0,  P . u = 0,   v+ = v- - sum P_k n_k / m,

(``G_ij = n_i . n_j``; Newton's restitution r on each string, eq. 2.48-2.55), least-norm when
redundant.  Three limits keep chains of impacts finite (each a pure function here, applied by
the core):

* chatter: a rebound slower than ``chatter_speed_mps`` (r times the approach speed) is taken as
  its chatter's limit, a plastic catch (r = 0) -- the bounces would sum to ~2 u / a seconds and
  move the load by less than u^2 / a;
* accumulation: a plastic chain whose speed falls geometrically (the V's switches) is summed
  to its accumulation time once the speed after an impact is below ``zeno_speed_mps``;
* crease: two strings catching the load in turn while it slides along the crease of their
  spheres: below ``zeno_speed_mps`` across the crease, both strings are taut and the load keeps
  its speed along it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .forces import COL_RATE, Strings, Vec, dot, unit
from .lcp import solve_lcp_min_norm, solve_lcp_small

#: Two crease normals this far from parallel are solved in closed form (module doc of ``lcp``).
CREASE_DET_RTOL = 1e-6
_CREASE_DET_RTOL = CREASE_DET_RTOL


@dataclass(frozen=True)
class ImpactLaw:
    """How impacts are resolved (from the scenario's rigid strings and the integrator settings)."""

    restitution: float
    lossless_switch: bool
    chatter_speed_mps: float
    zeno_speed_mps: float


@dataclass(frozen=True)
class Impulse:
    """The outcome of one impact: the velocity after, the string that hit, the speeds (m/s)."""

    v_plus: Vec
    hit: int
    before_mps: float
    after_mps: float


#: The impulse problem's parts (restitution taken, unit vectors N, approach speeds nv, impulses P).
Solved = tuple[float, list[Vec], list[float], list[float]]


def impulse(s: Strings, law: ImpactLaw, x: Sequence[float], v: Sequence[float], cand: Sequence[int],
            new_string: int | None, any_taut_before: bool, solved: Solved | None = None) -> Impulse:
    """Solve the impulse LCP over ``cand`` (the strings at full length) at the state (x, v-).

    Plain floats throughout (a handful of strings: numpy's per-call cost would dominate); G is
    exactly symmetric (each n_i . n_j is summed in the same order both ways).  ``solved``: the
    problem's parts as :func:`impulse_problem` gives them, computed already (the simulation's
    compiled twin of it, ``point_call.impulse_lcp``).
    """
    r, N, nv, P = impulse_problem(s, law, x, v, cand) if solved is None else solved
    v_plus = _after_impulses(v, N, P, s.mass_kg)
    before = math.sqrt(dot(v, v))
    after = math.sqrt(dot(v_plus, v_plus))
    if law.lossless_switch and r == 0.0 and any_taut_before and after > 0.0:
        # Thesis Sec. II.A idealisation: the switch turns the velocity without loss.
        v_plus = [c * (before / after) for c in v_plus]
        after = math.sqrt(dot(v_plus, v_plus))
    hit = new_string if new_string is not None else cand[max(range(len(nv)), key=nv.__getitem__)]
    return Impulse(v_plus, hit, before, after)


def impulse_problem(s: Strings, law: ImpactLaw, x: Sequence[float], v: Sequence[float], cand: Sequence[int],
                    ) -> Solved:
    """The impulse LCP over ``cand`` at (x, v-) and its solution: (the restitution taken -- a chatter's
    is 0 --, the strings' unit vectors, their approach speeds, the impulses)."""
    r = law.restitution
    m = s.mass_kg
    N = [unit(s, i, x)[0] for i in cand]
    # the approach speed along each string, relative to its rest length's rate (a winch: n . v - L')
    nv = [dot(n, v) - s.rows[i][COL_RATE] for n, i in zip(N, cand, strict=True)]
    if r * max(nv) < law.chatter_speed_mps:
        # A rebound this slow (r times the approach speed) starts a chatter whose bounces sum
        # to a finite time of order 2 u / a; its limit, a plastic catch, moves the load by less
        # than u^2 / a (~1e-11 m at the default threshold; the bounces must stay well above the
        # gap guard's round-off floor to be seen at all: with a small r, a fast approach still
        # rebounds below it).
        r = 0.0
    q = [-a - r * max(a, 0.0) for a in nv]
    G = [[dot(a, b) / m for b in N] for a in N]
    P = _solve(G, q, 1e-12 * (1.0 + max(abs(a) for a in nv)))
    return r, N, nv, P


def _solve(G: list[list[float]], q: list[float], tol: float) -> list[float]:
    """The impulse LCP: one or two strings in closed form on the floats, else (three or more, or a
    tie) the general method."""
    P = solve_lcp_small(G, q, tol) if len(q) <= 2 else None
    return P if P is not None else solve_lcp_min_norm(np.array(G), np.array(q), tol).tolist()


def _after_impulses(v: Sequence[float], N: Sequence[Vec], P: Sequence[float], m: float) -> Vec:
    """v+ = v- - sum_k P_k n_k / m, each sum from 0.0 in the strings' order, one rounding per term (as
    ``point_call.impulse_taken`` sums): not ``sum()``, which Python 3.12 compensates, so that v+ has the
    same bits on Python 3.11 and on a ROS 2 Jazzy machine's 3.12."""
    out = []
    for c in range(3):
        acc = 0.0
        for k in range(len(N)):
            acc += P[k] * N[k][c]
        out.append(v[c] - acc / m)
    return out


def across_crease(s: Strings, x: Sequence[float], v: Sequence[float], pair: Sequence[int]) -> Vec:
    """The part of v across the crease of the strings in ``pair`` (in the span of their normals):
    :func:`span_part` of the point load (J = the normals, the mass metric m I: M^-1 = I / m, whose
    scale cancels in the projection, so M^-1 = I)."""
    return span_part([unit(s, i, x)[0] for i in pair], None, v)[0]


def span_part(J: Sequence[Sequence[float]], Minv: Sequence[Sequence[float]] | None, u: Sequence[float],
              ) -> tuple[Vec, float]:
    """The part du of the generalised velocity u in the span of M^-1 J^T of the rows J, in the mass
    metric (the M-orthogonal projection: du = M^-1 J^T c with (J M^-1 J^T) c = J u, so that J (u - du)
    = 0 and u - du is M-orthogonal to du), and du^T M du = c . (J M^-1 J^T) c.

    ``Minv`` None: the identity (a point load, whose metric m I scales out of du; du^T M du is then
    |du|^2).  Two well-separated rows (det >= 1e-6 g11 g22, all singular values far above lstsq's
    rcond): the 2 x 2 normal equations by Cramer's rule on the floats; otherwise least squares.
    """
    W = [list(row) for row in J] if Minv is None else [_mul(Minv, row) for row in J]
    if len(J) == 2:
        g11, g12, g22 = _dotn(J[0], W[0]), _dotn(J[0], W[1]), _dotn(J[1], W[1])
        det = g11 * g22 - g12 * g12
        if det >= _CREASE_DET_RTOL * g11 * g22:
            b1, b2 = _dotn(J[0], u), _dotn(J[1], u)
            c1 = (g22 * b1 - g12 * b2) / det
            c2 = (g11 * b2 - g12 * b1) / det
            du = [c1 * a + c2 * b for a, b in zip(W[0], W[1], strict=True)]
            return du, _norm2(du, Minv, c1 * (g11 * c1 + g12 * c2) + c2 * (g12 * c1 + g22 * c2))
    Jm, Wm = np.array(J, dtype=float), np.array(W, dtype=float)
    G = Jm @ Wm.T
    c = np.linalg.lstsq(G, Jm @ np.asarray(u, dtype=float), rcond=1e-12)[0]
    part: Vec = (Wm.T @ c).tolist()
    return part, _norm2(part, Minv, float(c @ (G @ c)))


def _mul(A: Sequence[Sequence[float]], x: Sequence[float]) -> Vec:
    return [_dotn(row, x) for row in A]


def _dotn(a: Sequence[float], b: Sequence[float]) -> float:
    """a . b summed left to right (for 3-vectors: ``forces.dot``'s rounding)."""
    s = a[0] * b[0]
    for k in range(1, len(a)):
        s += a[k] * b[k]
    return s


def _norm2(du: Vec, Minv: Sequence[Sequence[float]] | None, cgc: float) -> float:
    """du^T M du: |du|^2 in the identity metric, else c . G c (>= 0)."""
    return _dotn(du, du) if Minv is None else max(cgc, 0.0)


def metric_speed_mps(M: Sequence[Sequence[float]], u: Sequence[float], mass_kg: float) -> float:
    """The speed of a generalised velocity u in the mass metric, sqrt(u^T M u / m) (m/s): the speed
    at which a mass m carries u's kinetic energy; for a point load (M = m I) its |v|, for a rigid body
    (M = diag(m I, I)) sqrt(|v|^2 + omega . I omega / m)."""
    return math.sqrt(max(_dotn(u, _mul(M, u)), 0.0) / mass_kg)


def crease_limit(J: Sequence[Sequence[float]], Minv: Sequence[Sequence[float]] | None, u: Sequence[float],
                 mass_kg: float, zeno_speed_mps: float) -> Vec | None:
    """The crease limit of strings catching in turn (the rows J of two or more strings at full
    length, each caught in the chain): the part of u across them (:func:`span_part`) if its speed in
    the mass metric, sqrt(du^T M du / m), is below ``zeno_speed_mps`` -- the chain's limit is one
    plastic bilateral impulse on those strings together, u+ = u - du, the rest of u kept -- else None.
    (``Minv`` None, m = 1: the point load, its |across|.)"""
    du, n2 = span_part(J, Minv, u)
    return du if math.sqrt(n2 / mass_kg) < zeno_speed_mps else None


def accumulation_limit(t_s: float, chain: tuple[float, float] | None, before_mps: float, after_mps: float,
                       zeno_speed_mps: float) -> float | None:
    """The accumulation limit of a plastic chain of impacts: ``chain`` the chain's previous impact
    (time, speed after it), ``before/after`` this impact's speeds (any one measure of the chain:
    the mass metric's for a network).  Below ``zeno_speed_mps`` after an impact that lost speed, the
    rest of the chain is summed (:func:`accumulation_time_s`): its time, where the load is at rest on
    its taut set; None while the chain goes on (or there is none: the first impact, or a previous
    one whose speed after it is not this one's before to a factor 2 -- a chain in between whose
    intervals the series does not describe)."""
    if chain is None or not (0.0 < after_mps < before_mps and after_mps < zeno_speed_mps):
        return None
    if not 0.5 * chain[1] <= before_mps <= 2.0 * chain[1]:
        return None
    return accumulation_time_s(t_s, chain[0], before_mps, after_mps)


def accumulation_time_s(t_s: float, chain_t_s: float, before_mps: float, after_mps: float) -> float:
    """Where a plastic chain of impacts accumulates: the impact's own speed ratio is exact
    geometry; between impacts this close together the speed barely changes, so the intervals
    shrink by the same ratio rho and the rest of the series sums to dt rho / (1 - rho)."""
    rho = after_mps / before_mps
    return t_s + (t_s - chain_t_s) * rho / (1.0 - rho)
