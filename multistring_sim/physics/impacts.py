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
_CREASE_DET_RTOL = 1e-6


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


def impulse(s: Strings, law: ImpactLaw, x: Sequence[float], v: Sequence[float], cand: Sequence[int],
            new_string: int | None, any_taut_before: bool) -> Impulse:
    """Solve the impulse LCP over ``cand`` (the strings at full length) at the state (x, v-).

    Plain floats throughout (a handful of strings: numpy's per-call cost would dominate); G is
    exactly symmetric (each n_i . n_j is summed in the same order both ways).
    """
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
    v_plus = _after_impulses(v, N, P, m)
    before = math.sqrt(dot(v, v))
    after = math.sqrt(dot(v_plus, v_plus))
    if law.lossless_switch and r == 0.0 and any_taut_before and after > 0.0:
        # Thesis Sec. II.A idealisation: the switch turns the velocity without loss.
        v_plus = [c * (before / after) for c in v_plus]
        after = math.sqrt(dot(v_plus, v_plus))
    hit = new_string if new_string is not None else cand[max(range(len(nv)), key=nv.__getitem__)]
    return Impulse(v_plus, hit, before, after)


def _solve(G: list[list[float]], q: list[float], tol: float) -> list[float]:
    """The impulse LCP: one or two strings in closed form on the floats, else (three or more, or a
    tie) the general method."""
    P = solve_lcp_small(G, q, tol) if len(q) <= 2 else None
    return P if P is not None else solve_lcp_min_norm(np.array(G), np.array(q), tol).tolist()


def _after_impulses(v: Sequence[float], N: Sequence[Vec], P: Sequence[float], m: float) -> Vec:
    """v+ = v- - sum_k P_k n_k / m."""
    return [v[c] - sum(P[k] * N[k][c] for k in range(len(N))) / m for c in range(3)]


def across_crease(s: Strings, x: Sequence[float], v: Sequence[float], pair: Sequence[int]) -> Vec:
    """The part of v across the crease of the strings in ``pair`` (in the span of their normals).

    Two well-separated strings (det >= 1e-6 g11 g22, all singular values far above lstsq's
    rcond): the 2 x 2 normal equations by Cramer's rule; otherwise least squares.
    """
    if len(pair) == 2:
        n1, n2 = unit(s, pair[0], x)[0], unit(s, pair[1], x)[0]
        g11, g12, g22 = dot(n1, n1), dot(n1, n2), dot(n2, n2)
        det = g11 * g22 - g12 * g12
        if det >= _CREASE_DET_RTOL * g11 * g22:
            b1, b2 = dot(n1, v), dot(n2, v)
            c1 = (g22 * b1 - g12 * b2) / det
            c2 = (g11 * b2 - g12 * b1) / det
            return [c1 * a + c2 * b for a, b in zip(n1, n2, strict=True)]
    Np = np.array([unit(s, i, x)[0] for i in pair])
    va = np.array(v)
    out: Vec = (Np.T @ np.linalg.lstsq(Np @ Np.T, Np @ va, rcond=1e-12)[0]).tolist()
    return out


def accumulation_time_s(t_s: float, chain_t_s: float, before_mps: float, after_mps: float) -> float:
    """Where a plastic chain of impacts accumulates: the impact's own speed ratio is exact
    geometry; between impacts this close together the speed barely changes, so the intervals
    shrink by the same ratio rho and the rest of the series sums to dt rho / (1 - rho)."""
    rho = after_mps / before_mps
    return t_s + (t_s - chain_t_s) * rho / (1.0 - rho)
