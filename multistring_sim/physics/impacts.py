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

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .forces import Strings, Vec, unit
from .lcp import solve_lcp_min_norm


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
    """Solve the impulse LCP over ``cand`` (the strings at full length) at the state (x, v-)."""
    r = law.restitution
    va = np.array(v)
    N = np.array([unit(s, i, x)[0] for i in cand])
    G = N @ N.T
    nv = N @ va
    if r * float(nv.max()) < law.chatter_speed_mps:
        # A rebound this slow (r times the approach speed) starts a chatter whose bounces sum
        # to a finite time of order 2 u / a; its limit, a plastic catch, moves the load by less
        # than u^2 / a (~1e-11 m at the default threshold; the bounces must stay well above the
        # gap guard's round-off floor to be seen at all: with a small r, a fast approach still
        # rebounds below it).
        r = 0.0
    q = -nv - r * np.maximum(nv, 0.0)
    P = solve_lcp_min_norm(G / s.mass_kg, q, 1e-12 * (1.0 + float(np.abs(nv).max())))
    v_plus = va - (N.T @ P) / s.mass_kg
    before = float(np.linalg.norm(va))
    if law.lossless_switch and r == 0.0 and any_taut_before and float(np.linalg.norm(v_plus)) > 0.0:
        # Thesis Sec. II.A idealisation: the switch turns the velocity without loss.
        v_plus *= before / float(np.linalg.norm(v_plus))
    hit = new_string if new_string is not None else cand[int(np.argmax(nv))]
    return Impulse(v_plus.tolist(), hit, before, float(np.linalg.norm(v_plus)))


def across_crease(s: Strings, x: Sequence[float], v: Sequence[float], pair: Sequence[int]) -> Vec:
    """The part of v across the crease of the strings in ``pair`` (in the span of their normals)."""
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
