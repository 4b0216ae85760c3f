"""The closed forms for one and two strings (``lcp._solve_small``) against the general method and the enumeration.

The closed form answers only when every sign the enumeration tests is clear of the tolerance band
(module doc of ``lcp``); where it answers, the general active-set path (``_general``: the solver
as it was before the closed forms) and the enumeration must give the same basis and the same z to
the round-off bound of ``test_physics_lcp`` (16 n eps cond(G_SS) (1 + |z|)).  Where it declines,
``solve_lcp_min_norm_active_set`` is the general path itself.
"""

from __future__ import annotations

import numpy as np
import pytest

from multistring_sim.physics import lcp
from multistring_sim.physics.lcp import solve_lcp_min_norm_active_set, solve_lcp_min_norm_enumerated

EPS = float(np.finfo(float).eps)
PROBLEMS = 4000


def _general(G: np.ndarray, q: np.ndarray, tol: float) -> np.ndarray:
    """The active-set solver without the closed forms (guess: every string, cold start)."""
    z = lcp._verified_guess(G, q, tol, list(range(len(q))))
    if z is None:
        _, W = lcp._dual_active_set(G, q, tol, ())
        z = lcp._checked(G, q, lcp._least_norm_on_taut(G, q, W, tol), tol)
    return lcp._without_negligible(G, q, z, tol)


def _problem(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, float]:
    """Unit-vector (impulse-like) or general rows, nearly parallel pairs, a q_i near zero (a string
    that was taut: its approach speed is round-off), masses over five decades."""
    n = int(rng.integers(1, 3))
    kind = int(rng.integers(0, 4))
    A = rng.normal(size=(n, 3))
    if kind == 1:
        A /= np.linalg.norm(A, axis=1, keepdims=True)
    if kind == 2 and n == 2:
        A[1] = A[0] * rng.uniform(0.5, 2.0) + rng.normal(size=3) * 10.0 ** rng.uniform(-9, -1)
    G = A @ A.T / 10.0 ** rng.uniform(-2, 3)
    q = rng.normal(size=n) * 10.0 ** rng.uniform(-3, 3)
    if kind == 3:
        q[rng.integers(0, n)] *= 10.0 ** rng.uniform(-16, -8)
    return G, q, float(10.0 ** rng.uniform(-14, -8) * (1.0 + np.abs(q).max()))


def _bound(G: np.ndarray, z: np.ndarray) -> float:
    support = np.flatnonzero(z > 0.0)
    cond = 1.0
    if len(support):
        lam = np.linalg.eigvalsh(G[np.ix_(support, support)])
        cond = float(lam.max() / lam.min())
    return 16 * len(z) * EPS * cond * (1.0 + float(np.abs(z).max()))


@pytest.mark.parametrize('seed', [1, 2, 3])
def test_closed_forms_equal_the_general_method_and_the_enumeration(seed):
    rng = np.random.default_rng(seed)
    answered = 0
    for _ in range(PROBLEMS):
        G, q, tol = _problem(rng)
        small = lcp._solve_small(G, q, tol)
        if small is None:
            continue
        answered += 1
        general = _general(G, q, tol)
        ref = solve_lcp_min_norm_enumerated(G, q, tol)
        assert (small > 0).tolist() == (general > 0).tolist() == (ref > 0).tolist(), (G, q, tol)
        bound = _bound(G, ref)
        assert float(np.abs(small - ref).max()) <= bound, (G, q, tol, small, ref)
        assert float(np.abs(small - general).max()) <= bound, (G, q, tol, small, general)
        assert solve_lcp_min_norm_active_set(G, q, tol) is not None
    assert answered > PROBLEMS // 2   # the closed forms take the common case


def test_the_free_v_switch_is_answered_in_closed_form():
    # The plastic switch of the free V (alpha 10 deg): the new string approaches at 0.49 m/s, the
    # old one's normal speed is round-off (it was taut), tol 1e-12 (1 + |n.v|).
    c = float(np.cos(np.radians(20.0)))
    G = np.array([[1.0, c], [c, 1.0]])
    q = np.array([-0.4872228344920793, 1.2621299346272912e-17])
    tol = 1e-12 * (1.0 + 0.4872228344920793)
    small = lcp._solve_small(G, q, tol)
    assert small is not None
    assert small.tolist() == [0.4872228344920793, 0.0]
    assert np.allclose(small, solve_lcp_min_norm_enumerated(G, q, tol), rtol=4 * EPS, atol=0.0)


@pytest.mark.parametrize('G, q, why', [
    (np.array([[1.0, 1.0], [1.0, 1.0]]), np.array([-1.0, -1.0]), 'parallel strings: singular G'),
    (np.array([[1.0, 0.5], [0.5, 1.0]]), np.array([-1.0, -0.5]), 'w_2 = 0 exactly: a tie at the boundary'),
    (np.array([[0.0]]), np.array([-1.0]), 'a zero row'),
    (np.array([[1.0]]), np.array([1e-13]), 'q inside the tolerance band'),
])
def test_undecided_problems_go_to_the_general_method(G, q, why):
    assert lcp._solve_small(G, q, 1e-12) is None, why


def _plain_small_lcp(n, g11, g12, g21, g22, q1, q2, tol):
    """``lcp._small_lcp`` as plain Python, the functions it calls plain too (jit.plain of each)."""
    from multistring_sim.physics.jit import plain
    names = ('_small_check', '_solve_one', '_solve_two', '_clear', '_solved', '_verdict', '_one_accepted')
    saved = {name: getattr(lcp, name) for name in names}
    try:
        for name in names:
            setattr(lcp, name, plain(saved[name]))
        return plain(lcp._small_lcp)(n, g11, g12, g21, g22, q1, q2, tol)
    finally:
        for name, fn in saved.items():
            setattr(lcp, name, fn)


@pytest.mark.parametrize('seed', [4, 5])
def test_compiled_closed_forms_equal_their_plain_python_to_the_bit(seed):
    """The one- and two-string closed forms and their checks are compiled (numba, no fast-math): on
    random problems -- near-ties with the margin, near-parallel pairs, zeros, huge and tiny entries,
    a non-finite entry or tol, an asymmetric G -- the compiled call returns exactly the plain
    Python's (check code, answered, z1, z2), and solve_lcp_small raises where the check fails."""
    rng = np.random.default_rng(seed)
    for _ in range(1500):
        G, q, tol = _problem(rng)
        n = len(q)
        floats = lcp._small_floats(G.tolist(), q.tolist())
        r = rng.uniform()
        if r < 0.05:
            floats = (*floats[:4], float(rng.choice([np.nan, np.inf, -np.inf])), floats[5])
        elif r < 0.08:
            tol = float(rng.choice([np.nan, -1.0, np.inf]))
        elif r < 0.11 and n == 2:
            floats = (floats[0], floats[1], floats[1] * (1.0 + 1e-6) + 1e-9, *floats[3:])
        elif r < 0.2:  # a q right at the margin of lcp._clear
            m = 2.0 * tol + lcp.MARGIN_RTOL * abs(floats[4])
            floats = (*floats[:4], float(rng.choice([-1.0, 1.0])) * m * (1.0 + float(rng.uniform(-1e-15, 1e-15))),
                      floats[5])
        got = lcp._small_lcp(n, *floats, tol)
        want = _plain_small_lcp(n, *floats, tol)
        assert repr(got) == repr(want), (n, floats, tol)
        if got[0]:
            G2 = [[floats[0]]] if n == 1 else [[floats[0], floats[1]], [floats[2], floats[3]]]
            with pytest.raises(ValueError):
                lcp.solve_lcp_small(G2, [floats[4]] if n == 1 else [floats[4], floats[5]], tol)
