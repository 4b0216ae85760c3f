"""Linear complementarity problems of the rigid strings: tensions and impulses.

``solve_lcp_min_norm(G, q, tol)`` returns the least-norm solution of

    z >= 0,  w = G z + q >= 0,  z . w = 0

for a small symmetric positive semidefinite ``G`` (a Gram matrix ``G_ij = n_i . n_j``, possibly
scaled by 1/m), see the module docstring of :mod:`multistring_sim.physics.simulation`.
"""

from __future__ import annotations

import itertools
import math

import numpy as np


def solve_lcp_min_norm_enumerated(G: np.ndarray, q: np.ndarray, tol: float) -> np.ndarray:
    """Solve the LCP  z >= 0, w = G z + q >= 0, z.w = 0  for a small PSD ``G``.

    Every complementary basis is tried (N is small: the strings of one suspension); among the
    solutions the one of least norm is returned, which for a redundant set of strings is the
    minimum-norm statics (eq. 3.9).  Raises ``ArithmeticError`` when there is none (cannot
    happen for a Gram matrix and a consistent q).
    """
    n = len(q)
    best: np.ndarray | None = None
    best_norm = math.inf
    for size in range(n + 1):
        for subset in itertools.combinations(range(n), size):
            z = np.zeros(n)
            if size:
                idx = list(subset)
                sub = G[np.ix_(idx, idx)]
                zs = np.linalg.lstsq(sub, -q[idx], rcond=1e-12)[0]
                if np.any(np.abs(sub @ zs + q[idx]) > tol):
                    continue  # not solvable exactly on this basis
                if np.any(zs < -tol):
                    continue
                z[idx] = np.maximum(zs, 0.0)
            w = G @ z + q
            if np.any(w < -tol):
                continue
            norm = float(z @ z)
            if norm < best_norm - tol * tol:
                best, best_norm = z, norm
        if best is not None and size >= 1 and best_norm == 0.0:
            break
    if best is None:
        raise ArithmeticError('no complementary solution')
    return best


solve_lcp_min_norm = solve_lcp_min_norm_enumerated
