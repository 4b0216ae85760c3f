"""Linear complementarity problems of the rigid strings: tensions and impulses.

Both rigid problems of :mod:`multistring_sim.physics.simulation` are an LCP

    z >= 0,  w = G z + q >= 0,  z . w = 0,                                     (1)

with ``G = A A^T`` a Gram matrix (rows of ``A``: the taut strings' unit vectors ``n_i``,
scaled by ``1/sqrt(m)`` for the impulses), so ``G`` is symmetric positive semidefinite and,
for a point load, of rank <= 3 whatever the number of strings.  When more strings are taut
than the load has degrees of freedom (1) has a whole polyhedron of solutions; the physics takes
the one of least norm |z| (the minimum-norm statics, eq. 3.9 of the thesis for four strings).

Why it has one such answer, and how it is computed here.  (1) is the Karush-Kuhn-Tucker system
of the least-distance problem in the load's coordinates

    minimise  |y|^2 / 2   subject to   A y + q >= 0,                           (2)

(Lagrangian |y|^2/2 - z.(A y + q): stationarity y = A^T z, so w = A y + q = G z + q).  (2) is
strictly convex, so y (the acceleration or velocity change, up to a factor) and w are the same
for every solution of (1) (for symmetric PSD G, G z is the same for all of them), and so is the
set S = {i : w_i = 0} of strings that may pull.  The solutions of (1) are then the z >= 0 with
z_i = 0 off S and G_SS z_S = -q_S, and the least-norm one is the unique solution of a second
strictly convex problem

    minimise  |z_S|^2   subject to   A_S^T z_S = y,  z_S >= 0.                 (3)

``solve_lcp_min_norm_active_set`` first checks the guessed set (by default every string, the
common case of the tension problem: all taut strings pull): if z_S = lstsq(G_SS, -q_S) is
>= -tol, solves its rows to tol, leaves every other w_i > tol and every w_i >= -tol, then S is
the whole set that may pull and z is the answer (one solve, the enumeration's on that subset).
Otherwise it solves (2) by the dual active-set method of Goldfarb and Idnani (Math. Programming
27, 1983), written for the identity Hessian and in terms of G alone (y = A^T z is never formed:
A y = G z).  It starts from the unconstrained minimum y = 0 (or from a given warm-start set of
strings), adds the most violated constraint, and drops a string whose multiplier would turn
negative; every iterate is dual feasible (z >= 0) and |y| grows strictly at each addition, so
no working set repeats and the method ends, in practice after about rank(G) additions, each
costing O(N r + r^3) for r <= rank(G) independent strings in the working set W.  A violated
constraint that depends linearly on W with no multiplier to shift makes (2) infeasible, which
is exactly "no complementary solution".  The basic z is then re-solved on W; if more strings
have w_i <= tol than W holds, the least-norm solution on that set S is lstsq(G_SS, -q_S) and,
in the rare case that has a negative entry, (3) is brought to the same least-distance form
(z_S = z_p + K xi with K an orthonormal basis of ker G_SS, K K^T = P0 the projector onto it),
i.e. z_S = P0 u + z_p with u the solution of the LCP (P0, z_p), solved by the same method;
the strings it leaves free are re-solved by least squares.  Last, the enumeration's acceptance
test (|w_i| <= tol where z_i > 0, w >= -tol) is applied to the result, and a string whose
share is at most tol (round-off on a string exactly at the boundary, w_i = 0 = z_i) is made
slack by a re-solve on the others.

One and two strings (every impact and switch of a V) are answered in closed form first
(``solve_lcp_small``: the floats in one compiled call, no numpy array; callers with lists call it
directly and go to the general method only when it returns None): G is then positive definite and (1) has exactly
one solution, on one of the 2^n bases the enumeration tries.  Each basis is classified as
accepted (every sign it tests -- z_i on it, w_j off it -- clear of the band [-2 tol, 2 tol] by
1e-8 of the terms, and its solve's residual below tol/4 and below any backward-stable solve's
bound 64 eps |G| |z|), rejected (some sign clearly negative) or undecided; the closed form answers
only when one basis is accepted and every other rejected (for two strings also det G >= 1e-6
g11 g22).  Every method here then takes that basis; anything else (a tie, a string at the
boundary, parallel strings, a zero row) goes on to the general method below.

Against the alternatives: Lemke's pivoting finds some solution of (1), not the least-norm one,
and needs lexicographic anti-cycling on the degenerate rank-deficient G; ``scipy.optimize.nnls``
solves (2) through Lawson and Hanson's LDP reduction but has no warm start, returns a basic z
(the tie-break still needs step (3)), and its implementation is not the same across the scipy
versions this package supports (a Python FNNLS from 1.12 with reported failures, scipy issues
20813 and 20984, the Fortran algorithm again in Cython from 1.15, scipy PR 21021).  The
active-set method gives the exact KKT point, reuses the previous taut set, and each step is one
r x r solve.

Tolerances are those of the enumeration (``solve_lcp_min_norm_enumerated``, kept as the
reference): ``tol`` bounds the violations w_i >= -tol and z_i >= -tol, and systems on a set of
strings are solved with ``rcond = 1e-12`` on G (strings closer than ~1e-6 rad to parallel count as
parallel).  Every answer passes the enumeration's acceptance test on the z returned (after the
clamping of shares in [-tol, 0) to 0, which moves w by G_ij tol).

Degenerate and near-singular G (doubled, parallel and near-coincident strings).  Two slings
between the same anchor and lifting point, or strings along one line, give G equal rows: the
solutions of (1) then share one load motion (A^T z, the generalised force of the tensions: unique)
and differ in how identical strings split it.  The model's choice is the least-norm z: identical
strings share equally, which is the rigid limit of strings of equal compliance (the elastic
strings' least complementary energy |z|^2 / 2 k under the same balance); so k identical strings
carry 1/k each of what one would, and a doubled sling in a statically indeterminate rig takes a
larger part of the load than one sling there (it is stiffer).  Exactly degenerate problems get it
from the same steps as any other (the least-squares solves on the range of G_SS are minimum-norm).
Strings a few 1e-8 rad apart (a G singular only to round-off) make the least-norm z
ill-conditioned: the basic solution may have every string at w = 0 while problem (3) on them is
infeasible to round-off (its kernel vector has components ~1e-7: the case of three slings within
6e-8 m that raised "no complementary solution").  Where the active-set route cannot certify an
answer the enumeration's is taken (the least-norm z among the bases whose least-squares solve
passes the acceptance test; at most ``ENUMERATION_MAX_STRINGS`` strings, 2^N solves, else
``ArithmeticError``); there the pair of near-coincident strings shares equally, as identical ones
do.  On such problems the two methods may return different solutions to tol (a share moved
between strings closer than the tolerance resolves); both move the load alike to what the
tolerance allows, |A^T (z - z')|^2 <= 2 tol (|z|_1 + |z'|_1) (tests/test_physics_lcp_degenerate.py).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from . import jit
from .jit import njit

FloatArray = NDArray[np.float64]

#: Singular values of a Gram block below this fraction of the largest count as zero (the
#: enumeration's ``rcond``); a constraint whose distance |t|^2 to the span of the working set is
#: below this fraction of |n_p|^2 depends on it.
RCOND = 1e-12
#: A dual step direction component below this (relative) does not bound the step.
_STEP_RTOL = 1e-12
#: Additions of the dual active-set method allowed per constraint (it needs about rank(G)).
_ADDITIONS_PER_ROW = 8


def solve_lcp_min_norm_enumerated(G: FloatArray, q: FloatArray, tol: float) -> FloatArray:
    """Solve the LCP  z >= 0, w = G z + q >= 0, z.w = 0  for a small PSD ``G``.

    Every complementary basis is tried (N is small: the strings of one suspension); among the
    solutions the one of least norm is returned, which for a redundant set of strings is the
    minimum-norm statics (eq. 3.9).  Raises ``ArithmeticError`` when there is none (cannot
    happen for a Gram matrix and a consistent q).
    """
    n = len(q)
    best: FloatArray | None = None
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


def _independent(G: FloatArray, W: Sequence[int], p: int) -> tuple[FloatArray, float]:
    """Coefficients r of n_p on the working set and |t|^2, t = n_p - sum_j r_j n_j (from G)."""
    if not W:
        return np.zeros(0), float(G[p, p])
    gw = G[np.ix_(W, W)]
    r = np.asarray(np.linalg.solve(gw, G[W, p]), dtype=np.float64)
    return r, float(G[p, p] - G[p, W] @ r)


def _add_constraint(G: FloatArray, q: FloatArray, p: int, z: FloatArray, W: list[int]) -> None:
    """Goldfarb-Idnani: make constraint p active, dropping strings whose multiplier reaches 0.

    Primal direction t = n_p - N_W^T r (r = G_WW^-1 G_Wp), dual direction (-r, 1).  The full
    step -w_p / |t|^2 makes w_p = 0; the partial step min_j z_j / r_j (r_j > 0) drops string j.
    With t = 0 (n_p depends on the working set) only the partial step exists; with no r_j > 0
    the constraints are inconsistent and (1) has no solution.  ``z`` and ``W`` are updated.
    """
    for _ in range(len(W) + 2):
        r, t2 = _independent(G, W, p)
        dependent = t2 <= RCOND * float(G[p, p]) or t2 <= 0.0
        bound = r > _STEP_RTOL * max(1.0, float(np.abs(r).max(initial=0.0)))
        ratios = np.where(bound, z[W] / np.where(bound, r, 1.0), math.inf)
        k = int(np.argmin(ratios)) if W else -1
        partial = float(ratios[k]) if W else math.inf
        if dependent and partial == math.inf:
            raise ArithmeticError('no complementary solution')
        full = math.inf if dependent else -float(G[p] @ z + q[p]) / t2
        step = min(partial, full)
        z[W] -= step * r
        z[p] += step
        if full <= partial:
            W.append(p)
            return
        z[W[k]] = 0.0
        del W[k]
    raise ArithmeticError('dual active-set step did not settle')


def _warm_set(G: FloatArray, q: FloatArray, warm: Sequence[int]) -> tuple[list[int], FloatArray]:
    """A dual-feasible start from a guessed taut set: an independent subset W, z_W = -G_WW^-1 q_W.

    Accepted only when z_W >= 0 (then y = A_W^T z_W is the least-distance point on W's
    constraints as equalities, a valid Goldfarb-Idnani start); otherwise the cold start y = 0.
    """
    z = np.zeros(len(q))
    W: list[int] = []
    for i in warm:
        if G[i, i] > 0.0 and _independent(G, W, i)[1] > RCOND * float(G[i, i]):
            W.append(i)
    if W:
        zw = np.linalg.solve(G[np.ix_(W, W)], -q[W])
        if float(zw.min()) >= 0.0:
            z[W] = zw
            return W, z
    return [], np.zeros(len(q))


def _dual_active_set(G: FloatArray, q: FloatArray, tol: float,
                     warm: Sequence[int]) -> tuple[FloatArray, list[int]]:
    """A basic solution z of (1) (support W, independent strings) by Goldfarb-Idnani on (2)."""
    W, z = _warm_set(G, q, warm)
    for _ in range(_ADDITIONS_PER_ROW * (len(q) + 1)):
        w = G @ z + q
        w[W] = 0.0   # active by construction; round-off must not pick them again
        p = int(np.argmin(w))
        if float(w[p]) >= -tol:
            return z, W
        _add_constraint(G, q, p, z, W)
    raise ArithmeticError(f'dual active-set method did not converge in '
                          f'{_ADDITIONS_PER_ROW * (len(q) + 1)} additions')


def _least_norm_on_set(gs: FloatArray, qs: FloatArray, tol: float) -> FloatArray:
    """Problem (3) on the set S (Gram block ``gs``, ``qs``): the least-norm z_S >= 0, G_SS z_S = -q_S.

    The least-squares z_p = lstsq(G_SS, -q_S) when it is >= -tol; otherwise z_S = z_p + P0 u with
    P0 the projector onto ker G_SS and u the LCP (P0, z_p) solution, then re-solved by least
    squares on the strings left free (the enumeration's solve on that subset).
    """
    zs = np.asarray(np.linalg.lstsq(gs, -qs, rcond=RCOND)[0], dtype=np.float64)
    if float(zs.min()) >= -tol:
        return np.maximum(zs, 0.0)
    lam, V = np.linalg.eigh(gs)
    top = float(lam.max())
    vr = V[:, lam > RCOND * top] if top > 0.0 else V[:, :0]
    p0 = np.eye(len(qs)) - vr @ vr.T
    _, zeroed = _dual_active_set(p0, zs, tol, ())
    free = [k for k in range(len(qs)) if k not in zeroed]
    out = np.zeros(len(qs))
    if free:
        out[free] = np.maximum(np.linalg.lstsq(gs[np.ix_(free, free)], -qs[free], rcond=RCOND)[0], 0.0)
    return out


def _least_norm_on_taut(G: FloatArray, q: FloatArray, W: list[int], tol: float) -> FloatArray:
    """The least-norm solution from the working set W of a basic solution (module doc, (3))."""
    out = np.zeros(len(q))
    if W:   # re-solve on the working set (independent strings), as the enumeration does
        out[W] = np.maximum(np.linalg.solve(G[np.ix_(W, W)], -q[W]), 0.0)
    w = G @ out + q
    S = sorted(set(W) | {int(i) for i in np.flatnonzero(w <= tol)})
    if len(S) == len(W):
        return out
    out[:] = 0.0
    out[S] = _least_norm_on_set(G[np.ix_(S, S)], q[S], tol)
    return out


def _verified_guess(G: FloatArray, q: FloatArray, tol: float,
                    guess: Sequence[int]) -> FloatArray | None:
    """The least-norm solution if the strings ``guess`` are exactly the set S, else None.

    On a guessed S the least-norm candidate is ``lstsq(G_SS, -q_S)`` (the enumeration's solve on
    that subset); it is the answer when z_S >= -tol, |w_S| <= tol, w >= -tol, and no string off
    S has w_i <= tol (then S is the whole set that may pull, and among all z with G_SS z = -q_S
    the least-squares one is the least-norm one).
    """
    S = sorted(guess)
    if not S:
        return None
    gs = G if len(S) == len(q) else G[np.ix_(S, S)]
    zs = np.linalg.lstsq(gs, -q[S], rcond=RCOND)[0]
    if float(zs.min()) < -tol or float(np.abs(gs @ zs + q[S]).max()) > tol:
        return None
    z = np.zeros(len(q))
    z[S] = np.maximum(zs, 0.0)
    w = G @ z + q
    if not _passes(w, z, tol):   # on the clamped z: a share clamped from -tol moves w by G_ij tol
        return None
    w[S] = math.inf
    return z if float(w.min()) > tol else None


def _passes(w: FloatArray, z: FloatArray, tol: float) -> bool:
    """The enumeration's acceptance test of z >= 0 with w = G z + q: w >= -tol, |w_i| <= tol where z_i > 0."""
    return float(w.min(initial=0.0)) >= -tol and float(np.abs(w[z > 0.0]).max(initial=0.0)) <= tol


def _checked(G: FloatArray, q: FloatArray, z: FloatArray, tol: float) -> FloatArray:
    """``z`` if it passes the enumeration's test (|w_i| <= tol where z_i > 0, w >= -tol).

    A problem so ill-conditioned that the solve on the pulling strings leaves a residual above
    tol has, to that tolerance, no solution (the enumeration rejects that subset likewise).
    """
    w = G @ z + q
    if not _passes(w, z, tol):
        raise ArithmeticError('no complementary solution (to tol: the solve on the pulling strings '
                              f'leaves a residual {float(np.abs(np.minimum(w, 0) + w * (z > 0)).max()):.3g}'
                              f' > tol {tol:.3g})')
    return z


def _without_negligible(G: FloatArray, q: FloatArray, z: FloatArray, tol: float) -> FloatArray:
    """Strings whose least-norm share is at most tol are slack: z re-solved without them.

    A string exactly at the boundary (w_i = 0 and least-norm z_i = 0, e.g. one of a symmetric
    pair in a degenerate tie) keeps a round-off share (~1e-12 of the tensions) whose sign depends
    on the order of operations, and callers tell taut from slack by z_i > 0.  The least-squares
    solve on the strings above tol (the enumeration's on that subset) replaces z when it passes
    the enumeration's test (z >= -tol, residual <= tol on them, w >= -tol); otherwise z stays.
    """
    if not bool(((z > 0.0) & (z <= tol)).any()):
        return z
    P = np.flatnonzero(z > tol)
    out = np.zeros(len(q))
    if len(P):
        gp = G[np.ix_(P, P)]
        zp = np.linalg.lstsq(gp, -q[P], rcond=RCOND)[0]
        if float(zp.min()) < -tol or float(np.abs(gp @ zp + q[P]).max()) > tol:
            return z
        out[P] = np.maximum(zp, 0.0)
    return out if _passes(G @ out + q, out, tol) else z


def _strings(warm_start: Sequence[int] | None, n: int) -> list[int]:
    """The guessed set as distinct indices in 0..n-1 (all strings when None)."""
    if warm_start is None:
        return list(range(n))
    out = list(dict.fromkeys(int(i) for i in warm_start))
    for i in out:
        if not 0 <= i < n:
            raise ValueError(f'warm_start index {i} is outside 0..{n - 1}')
    return out


def _check_small(G: Sequence[Sequence[float]], q: Sequence[float], tol: float) -> None:
    _raise_small(_small_check(len(q), *_small_floats(G, q), float(tol)), tol)


def _small_floats(G: Sequence[Sequence[float]], q: Sequence[float]) -> tuple[float, float, float, float, float, float]:
    """(g11, g12, g21, g22, q1, q2) of a problem of one or two strings (one string: g11 and q1, the rest 0)."""
    if len(q) <= 1:
        return (float(G[0][0]), 0.0, 0.0, 0.0, float(q[0]), 0.0) if len(q) else (0.0,) * 6
    (g11, g12), (g21, g22) = G
    return float(g11), float(g12), float(g21), float(g22), float(q[0]), float(q[1])


#: :func:`_small_check`'s findings, in the order it looks: a non-finite entry, a bad tol, an asymmetric G.
_BAD_VALUES = 1
_BAD_TOL = 2
_BAD_SYMMETRY = 3


def _raise_small(code: int, tol: float) -> None:
    """The ValueError of a finding of :func:`_small_check` (0: none)."""
    if code == _BAD_VALUES:
        raise ValueError('G and q must be finite')
    if code == _BAD_TOL:
        raise ValueError(f'tol must be a finite number >= 0, got {tol}')
    if code == _BAD_SYMMETRY:
        raise ValueError('G must be symmetric (a Gram matrix)')


@njit
def _small_check(n: int, g11: float, g12: float, g21: float, g22: float, q1: float, q2: float, tol: float) -> int:
    """The checks of :func:`solve_lcp_small` on the floats of :func:`_small_floats`: every entry
    finite, tol finite and >= 0, G symmetric to 1e-12 (1 + max |g_ij|); the first failing one's
    code, else 0."""
    if n == 1:
        finite = math.isfinite(q1) and math.isfinite(g11)
    else:
        finite = (math.isfinite(q1) and math.isfinite(q2) and math.isfinite(g11) and math.isfinite(g12)
                  and math.isfinite(g21) and math.isfinite(g22))
    if not finite:
        return _BAD_VALUES
    if not (math.isfinite(tol) and tol >= 0.0):
        return _BAD_TOL
    if n == 2:
        big = abs(g11)  # Python's max over the entries of G, in their order
        for g in (g12, g21, g22):
            if abs(g) > big:
                big = abs(g)
        if abs(g12 - g21) > 1e-12 * (1.0 + big):
            return _BAD_SYMMETRY
    return 0


def _check_problem(G: FloatArray, q: FloatArray, tol: float) -> None:
    n = len(q)
    if q.shape != (n,) or G.shape != (n, n):
        raise ValueError(f'G must be {n} x {n} for q of length {n}, got G of shape {G.shape}')
    if n <= 2:   # the same checks in plain floats (numpy's per-call cost dominates here)
        _check_small(G.tolist(), q.tolist(), tol)
        return
    if not (np.isfinite(G).all() and np.isfinite(q).all()):
        raise ValueError('G and q must be finite')
    if not (math.isfinite(tol) and tol >= 0.0):
        raise ValueError(f'tol must be a finite number >= 0, got {tol}')
    if n and float(np.abs(G - G.T).max()) > 1e-12 * (1.0 + float(np.abs(G).max())):
        raise ValueError('G must be symmetric (a Gram matrix)')


#: The closed forms for one and two strings (and the simulation's held-load statics) are used only
#: when every sign they decide is clear by more than 2 tol plus this fraction of the terms involved
#: (and two strings are well conditioned: det G >= _SMALL_DET_RTOL g11 g22); otherwise the general
#: method decides.
MARGIN_RTOL = 1e-8
_SMALL_MARGIN_RTOL = MARGIN_RTOL
_SMALL_DET_RTOL = 1e-6
#: ... and the residual of the solve on the pulling strings is at most this fraction of tol (the
#: enumeration rejects a basis whose residual exceeds tol).
_SMALL_RESIDUAL = 0.25
_RESIDUAL_BOUND = 64.0 * float(np.finfo(np.float64).eps)


@njit
def _clear(value: float, size: float, tol: float) -> int:
    """+1 / -1 when ``value`` is above / below zero by more than the margin, else 0 (undecided)."""
    margin = 2.0 * tol + _SMALL_MARGIN_RTOL * size
    return 1 if value > margin else -1 if value < -margin else 0


@njit
def _solve_one(g: float, q0: float, tol: float) -> tuple[bool, float]:
    """One string: z = 0 if q > 0, else -q / g (when both signs are clear): (answered, z)."""
    if not g > 0.0 or _clear(q0, abs(q0), tol) == 0:
        return False, 0.0
    if q0 > 0.0:
        return True, 0.0
    z0 = -q0 / g
    ok = _clear(z0, z0, tol) > 0 and _solved(abs(g * z0 + q0), g, z0, tol)
    return ok, z0 if ok else 0.0


@njit
def _solved(residual: float, g_size: float, z_size: float, tol: float) -> bool:
    """The solve on a basis leaves a residual below tol for every method: this one's is at most
    tol / 4 and any backward-stable solve's (the enumeration's lstsq) is below 64 eps |G| |z|."""
    return residual <= _SMALL_RESIDUAL * tol and _RESIDUAL_BOUND * g_size * z_size <= tol


@njit
def _verdict(sign1: int, sign2: int, solved: bool) -> int:
    """A basis of the enumeration: +1 accepted (both tested values clearly > 0 and ``solved``),
    -1 rejected (one clearly < 0), 0 undecided."""
    low = sign2 if sign2 < sign1 else sign1
    if low < 0:
        return -1
    return 1 if low > 0 and solved else 0


@njit
def _solve_two(g11: float, g12: float, g22: float, q1: float, q2: float, tol: float) -> tuple[bool, float, float]:
    """Two strings: the one basis of {}, {1}, {2}, {1, 2} clearly accepted while every other
    is clearly rejected (module doc): (answered, z1, z2).  (Python's min and max of two floats
    written out: the first unless the second is below / above it.)"""
    if not (g11 > 0.0 and g22 > 0.0):
        return False, 0.0, 0.0
    det = g11 * g22 - g12 * g12
    if not det >= _SMALL_DET_RTOL * g11 * g22:
        return False, 0.0, 0.0
    if _verdict(_clear(q1, abs(q1), tol), _clear(q2, abs(q2), tol), True) > 0:
        return True, 0.0, 0.0   # the enumeration's first basis, of norm 0: nothing replaces it
    za, zb = -q1 / g11, -q2 / g22           # one string pulling: z_i = -q_i / g_ii
    wa, wb = g12 * za + q2, g12 * zb + q1   # ... and the other's w_j = g_ij z_i + q_j
    z1 = (g12 * q2 - g22 * q1) / det        # both pulling: z = -G^-1 q (Cramer; det >= 1e-6
    z2 = (g12 * q1 - g11 * q2) / det        # g11 g22 bounds the round-off)
    size = abs(z1) + abs(z2)
    g_size = g11 + g22 + 2.0 * abs(g12)
    q_low = q2 if q2 < q1 else q1
    q_big = abs(q2) if abs(q2) > abs(q1) else abs(q1)
    r1, r2 = abs(g11 * z1 + g12 * z2 + q1), abs(g12 * z1 + g22 * z2 + q2)
    v0 = -1 if q_low < -2.0 * tol - _SMALL_MARGIN_RTOL * q_big else 0
    v1 = _verdict(_clear(za, abs(za), tol), _clear(wa, abs(g12 * za) + abs(q2), tol),
                  _solved(abs(g11 * za + q1), g11, abs(za), tol))
    v2 = _verdict(_clear(zb, abs(zb), tol), _clear(wb, abs(g12 * zb) + abs(q1), tol),
                  _solved(abs(g22 * zb + q2), g22, abs(zb), tol))
    v3 = _verdict(_clear(z1, size, tol), _clear(z2, size, tol), _solved(r2 if r2 > r1 else r1, g_size, size, tol))
    if not _one_accepted(v0, v1, v2, v3):
        return False, 0.0, 0.0
    if v1 == 1:
        return True, za, 0.0
    if v2 == 1:
        return True, 0.0, zb
    return True, z1, z2


@njit
def _one_accepted(v0: int, v1: int, v2: int, v3: int) -> bool:
    """Exactly one of the four bases accepted and the three others rejected (the verdicts sorted
    are -1, -1, -1, 1)."""
    accepted = 0
    rejected = 0
    for v in (v0, v1, v2, v3):
        if v == 1:
            accepted += 1
        elif v == -1:
            rejected += 1
    return accepted == 1 and rejected == 3


@njit
def _small_lcp(n: int, g11: float, g12: float, g21: float, g22: float, q1: float, q2: float, tol: float,
               ) -> tuple[int, bool, float, float]:
    """:func:`solve_lcp_small` on its floats in one compiled call: (:func:`_small_check`'s finding,
    answered, z1, z2)."""
    code = _small_check(n, g11, g12, g21, g22, q1, q2, tol)
    if code != 0:
        return code, False, 0.0, 0.0
    if n == 1:
        ok, z = _solve_one(g11, q1, tol)
        return 0, ok, z, 0.0
    ok, z1, z2 = _solve_two(g11, g12, g22, q1, q2, tol)
    return 0, ok, z1, z2


def solve_lcp_small(G: Sequence[Sequence[float]], q: Sequence[float], tol: float) -> list[float] | None:
    """The least-norm solution for one or two strings in closed form, or None when undecided.

    ``G`` and ``q`` as plain floats (lists: the callers with a handful of strings, an impact, a
    V's switch, build them so; no numpy call), checked as :func:`solve_lcp_min_norm_active_set`
    checks them (ValueError).  With g_ii > 0 (and, for two, det G > 0) G is positive definite
    and (1) has exactly one solution, one of the 2^n bases the enumeration tries: the one whose
    candidate passes with every tested sign clear of the tolerance band (z_i on the basis > 0,
    w_i off it > 0).  Only then is the answer returned (the same basis every method here
    accepts: a margin of 2 tol plus 1e-8 of the terms, far above the round-off of a
    well-conditioned 2 x 2 solve, and a residual at most tol / 4); anything near a tie, a
    singular or ill-conditioned G, or a string at the boundary returns None: the caller goes
    on to :func:`solve_lcp_min_norm_active_set` (the general method).
    """
    n = len(q)
    if n not in (1, 2) or len(G) != n or any(len(row) != n for row in G):
        raise ValueError(f'solve_lcp_small: one or two strings, G n x n, got G {G} for q {q}')
    code, ok, z1, z2 = _small_lcp(n, *_small_floats(G, q), float(tol))
    if code:
        _raise_small(code, tol)
    if not ok:
        return None
    return [z1] if n == 1 else [z1, z2]


def _small_closed(G: Sequence[Sequence[float]], q: Sequence[float], tol: float) -> list[float] | None:
    """:func:`solve_lcp_small` on a checked problem."""
    if len(q) == 1:
        ok, z = _solve_one(float(G[0][0]), float(q[0]), float(tol))
        return [z] if ok else None
    (g11, g12), (_, g22) = G
    ok, z1, z2 = _solve_two(float(g11), float(g12), float(g22), float(q[0]), float(q[1]), float(tol))
    return [z1, z2] if ok else None


def _solve_small(G: FloatArray, q: FloatArray, tol: float) -> FloatArray | None:
    """:func:`solve_lcp_small` on arrays (checked), as an array."""
    small = _small_closed(G.tolist(), q.tolist(), tol)
    return None if small is None else np.array(small)


def solve_lcp_min_norm_active_set(G: FloatArray, q: FloatArray, tol: float,
                                  warm_start: Sequence[int] | None = None) -> FloatArray:
    """Least-norm solution of the LCP (1)  z >= 0, w = G z + q >= 0, z.w = 0  (see module doc).

    ``G`` symmetric positive semidefinite (n x n), ``q`` (n,), ``tol`` >= 0 the admitted
    violation of w >= 0 and z >= 0 (units of q and z).  ``warm_start``: the strings expected to
    pull, e.g. those that pulled in the previous solve (default: all of them; the tension
    problem is posed over the taut strings, which nearly always all pull).  The guess is first
    verified as the whole set S with one least-squares solve; otherwise the independent part of
    a given ``warm_start`` starts the dual active-set method (by default it starts at y = 0).
    The guess changes the work, not the answer beyond round-off.  Same answer as
    :func:`solve_lcp_min_norm_enumerated` (to the round-off of a solve on G_SS, ~ n eps
    cond(G_SS) relative) in O(N r (N + r^2)) work per addition instead of 2^N least-squares
    solves.  Raises ``ArithmeticError`` when (1) has no solution.
    """
    G = np.asarray(G, dtype=np.float64)
    q = np.asarray(q, dtype=np.float64)
    _check_problem(G, q, tol)
    if not len(q):
        return np.zeros(0)
    guess = _strings(warm_start, len(q))
    if len(q) <= 2:
        small = _solve_small(G, q, tol)
        if small is not None:
            return small
    z = _verified_guess(G, q, tol, guess)
    if z is None:
        try:
            _, W = _dual_active_set(G, q, tol, guess if warm_start is not None else ())
            z = _checked(G, q, _least_norm_on_taut(G, q, W, tol), tol)
        except ArithmeticError:
            z = _ill_conditioned(G, q, tol)
    return _without_negligible(G, q, z, tol)


#: The most strings :func:`_ill_conditioned` enumerates (2^N least-squares solves: 1024, ~0.16 s at load 7).
ENUMERATION_MAX_STRINGS = 10


def _ill_conditioned(G: FloatArray, q: FloatArray, tol: float) -> FloatArray:
    """The enumeration's answer where the active-set route cannot certify one (module doc,
    "Near-singular G"): the least-norm z among the bases whose least-squares solve passes the
    tolerance test; ``ArithmeticError`` when none does or N > ENUMERATION_MAX_STRINGS."""
    if len(q) > ENUMERATION_MAX_STRINGS:
        raise ArithmeticError(f'no complementary solution certified on {len(q)} strings (G near-singular; '
                              f'the enumeration is for at most {ENUMERATION_MAX_STRINGS})')
    return solve_lcp_min_norm_enumerated(G, q, tol)


solve_lcp_min_norm = solve_lcp_min_norm_active_set


def _warm_up() -> None:
    """Compile (or load) the closed forms of one and two strings ahead of the first impact."""
    solve_lcp_small([[1.0]], [-1.0], 1e-12)
    solve_lcp_small([[1.0, 0.5], [0.5, 1.0]], [-1.0, -1.0], 1e-12)
    _small_closed([[1.0, 0.5], [0.5, 1.0]], [-1.0, -1.0], 1e-12)


jit.on_warm_up('lcp', _warm_up)


#: :func:`_small_lcp` for compiled callers (``point_call.taut_tension_lcp``).
small_lcp = _small_lcp
