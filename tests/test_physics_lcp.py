"""The rigid strings' complementarity problems: the active-set solver against eq. 3.9 and the enumeration.

Both solvers return the least-norm solution of  z >= 0, w = G z + q >= 0, z.w = 0  (G a Gram
matrix).  They solve the same small systems (G_SS z_S = -q_S on the set S of strings that may
pull), by different routes, so they agree to the forward error of such a solve: a backward-stable
solve on G_SS leaves a relative error of a few n eps cond(G_SS) (Higham, Accuracy and Stability,
ch. 7, 20), hence the bound ``16 n eps cond(G_SS) (1 + |z|)`` below (the largest seen over the
families here is ~6 eps cond).  On problems without a solution both raise ArithmeticError.

Beyond the seeds here, 140,000 problems of the same families (n <= 6, and 1,200 with n <= 10)
agreed but for two ill-conditioned ones (cond(G_SS) 5e3 and 8e5, |z| 2e4 and 1e5) whose solution
the enumeration rejects because its own SVD solve leaves a residual just above tol, while the
active-set method's solve passes it (same z): at that conditioning the tolerance, not the
method, decides.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from multistring_sim.physics import lcp
from multistring_sim.physics.lcp import (
    RCOND,
    solve_lcp_min_norm,
    solve_lcp_min_norm_active_set,
    solve_lcp_min_norm_enumerated,
)

G_MPS2 = 9.81
EPS = float(np.finfo(float).eps)
SOLVERS = [solve_lcp_min_norm_enumerated, solve_lcp_min_norm_active_set]
PROBLEMS_PER_FAMILY = 1000


def _condition(G: np.ndarray, z: np.ndarray) -> float:
    support = np.flatnonzero(z > 0.0)
    if not len(support):
        return 1.0
    lam = np.linalg.eigvalsh(G[np.ix_(support, support)])
    lam = lam[lam > RCOND * lam.max()]
    return float(lam.max() / lam.min())


def _solve_or_none(solver, G, q, tol):
    try:
        return solver(G, q, tol)
    except ArithmeticError:
        return None


def assert_same_as_enumeration(G: np.ndarray, q: np.ndarray, tol: float) -> bool:
    """Both solvers find a solution or both raise; solutions agree to the solve's round-off."""
    ref = _solve_or_none(solve_lcp_min_norm_enumerated, G, q, tol)
    new = _solve_or_none(solve_lcp_min_norm_active_set, G, q, tol)
    assert (ref is None) == (new is None), (G, q, ref, new)
    if ref is None:
        return False
    bound = 16 * len(q) * EPS * _condition(G, ref) * (1.0 + float(np.abs(ref).max()))
    assert float(np.abs(new - ref).max()) <= bound, (G, q, ref, new)
    return True


# ---------------------------------------------------------------- problem families

def point_load_tensions(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray, float]:
    """The tension LCP of a point load under n strings, built as Simulation._rigid_tensions does.

    b_i = m (n_i . f + (|v|^2 - (n_i . v)^2) / r_i), G = N N^T, q = -b; one string in three may be
    a duplicate of, or parallel to (same line, other length), an earlier one.
    """
    m = float(rng.uniform(0.1, 100.0))
    x = np.array([*rng.uniform(-0.5, 0.5, 2), -rng.uniform(0.5, 3.0)])
    anchors = np.c_[rng.uniform(-2.0, 2.0, (n, 2)), rng.uniform(-0.3, 0.3, n)]
    for i in range(1, n):
        kind = rng.integers(0, 6)
        if kind == 0:
            anchors[i] = anchors[rng.integers(0, i)]
        elif kind == 1:
            anchors[i] = x + (anchors[rng.integers(0, i)] - x) * rng.uniform(0.3, 2.0)
    d = x - anchors
    r = np.linalg.norm(d, axis=1)
    N = d / r[:, None]
    f = np.array([*rng.normal(0.0, 3.0, 2), -G_MPS2 + rng.normal(0.0, 3.0)])
    v = rng.normal(0.0, 1.0, 3) * rng.integers(0, 2)
    nv = N @ v
    b = m * (N @ f + (v @ v - nv * nv) / r)
    scale = m * (G_MPS2 + float(np.abs(b).max()) / m + 1.0)
    return N @ N.T, -b, 1e-10 * scale


def impulses(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray, float]:
    """The impulse LCP of Simulation._impact: G = N N^T / m, q = -(n.v) - r (n.v)^+."""
    m = float(rng.uniform(0.1, 100.0))
    N = rng.normal(size=(n, 3))
    N[:, 2] = -np.abs(N[:, 2])
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    if n > 1 and rng.integers(0, 3) == 0:
        N[-1] = N[0]
    v = rng.normal(size=3)
    nv = N @ v
    restitution = float(rng.choice([0.0, 0.5, 1.0]))
    q = -nv - restitution * np.maximum(nv, 0.0)
    return N @ N.T / m, q, 1e-12 * (1.0 + float(np.abs(nv).max()))


def rigid_body(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray, float]:
    """A rigid-body-like G = J M^-1 J^T of rank up to 6: rows (n_i, p_i x n_i), M = diag(m, I)."""
    N = rng.normal(size=(n, 3))
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    p = rng.uniform(-1.0, 1.0, (n, 3))
    J = np.c_[N, np.cross(p, N)]
    m_inv = 1.0 / np.r_[np.full(3, rng.uniform(0.5, 50.0)), rng.uniform(0.1, 10.0, 3)]
    G = (J * m_inv) @ J.T
    q = rng.normal(size=n) * float(np.abs(G).max())
    if rng.integers(0, 4) == 0:
        q = -np.abs(q)
    return G, q, 1e-10 * (1.0 + float(np.abs(q).max()))


def low_rank_with_zero_rows(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray, float]:
    """Random A (n x d, d = 1..3) with zero rows (q_i of either sign there) and consistent q."""
    d = int(rng.integers(1, 4))
    A = rng.normal(size=(n, d))
    A[rng.random(n) < 0.25] = 0.0
    q = rng.normal(size=n) if rng.integers(0, 2) else A @ rng.normal(size=d)
    return A @ A.T, q, 1e-10


FAMILIES = [point_load_tensions, impulses, rigid_body, low_rank_with_zero_rows]


@pytest.mark.parametrize('family', FAMILIES, ids=lambda f: f.__name__)
def test_active_set_equals_enumeration_on_seeded_random_problems(family):
    rng = np.random.default_rng(20261215)
    solved = sum(assert_same_as_enumeration(*family(rng, int(rng.integers(1, 7))))
                 for _ in range(PROBLEMS_PER_FAMILY))
    assert solved >= PROBLEMS_PER_FAMILY // 2  # the family mostly poses solvable problems


# Lattice entries (multiples of 1/4): exact duplicates, parallels, zero rows and ties w_i = 0 are
# frequent, the degenerate cases where the least-norm tie-break decides.
lattice = st.integers(-6, 6).map(lambda k: k / 4.0)


@settings(max_examples=300, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(1, 6).flatmap(lambda n: st.tuples(
    st.lists(st.lists(lattice, min_size=3, max_size=3), min_size=n, max_size=n),
    st.lists(lattice, min_size=n, max_size=n))))
def test_active_set_equals_enumeration_on_degenerate_lattice_problems(problem):
    rows, q = problem
    A = np.array(rows)
    assert_same_as_enumeration(A @ A.T, np.array(q), 1e-10)


@settings(max_examples=100, deadline=None, derandomize=True)
@given(st.integers(0, 2 ** 32 - 1), st.integers(1, 6), st.lists(st.integers(0, 5), max_size=6))
def test_warm_start_changes_the_work_not_the_answer(seed, n, warm):
    G, q, tol = point_load_tensions(np.random.default_rng(seed), n)
    cold = _solve_or_none(solve_lcp_min_norm_active_set, G, q, tol)
    warm_set = [i for i in warm if i < n]
    try:
        hot = solve_lcp_min_norm_active_set(G, q, tol, warm_start=warm_set)
    except ArithmeticError:
        hot = None
    assert (cold is None) == (hot is None)
    if cold is not None:
        bound = 16 * n * EPS * _condition(G, cold) * (1.0 + float(np.abs(cold).max()))
        assert float(np.abs(hot - cold).max()) <= bound


# ---------------------------------------------------------------- closed forms

def four_string_problem(accel_mps2, m=1.0, l_side_m=1.0, l_front_m=2.0, h_m=2.0):
    """The load at rest under the thesis' four-string rig (Sec. 3 validation: m 1 kg, Lfront 2 m,
    Lside 1 m, H 2 m); z up, the thesis' X, Y (vertical), Z are x, z, y here."""
    anchors = np.array([[sx * l_side_m / 2, sy * l_front_m / 2, 0.0]
                        for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))])
    x = np.array([0.0, 0.0, -h_m])
    N = (x - anchors) / np.linalg.norm(x - anchors, axis=1, keepdims=True)
    f = np.array([0.0, 0.0, -G_MPS2]) - np.asarray(accel_mps2)
    return N, -(m * (N @ f))


def eq_3_9_tensions_n(accel_mps2, m=1.0, l_side_m=1.0, l_front_m=2.0, h_m=2.0):
    ax, ay, az = accel_mps2
    length = math.sqrt(h_m ** 2 + (l_front_m / 2) ** 2 + (l_side_m / 2) ** 2)
    base = (az + G_MPS2) / h_m
    return np.array([m / 4 * (base + sx * 2 * ax / l_side_m + sy * 2 * ay / l_front_m) * length
                     for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))])


@pytest.mark.parametrize('solver', SOLVERS, ids=lambda s: s.__name__)
@pytest.mark.parametrize('t_s', [0.0, 0.25, 0.5])
def test_four_string_tensions_match_eq_3_9(solver, t_s):
    # The thesis' validation run: X'' = 2t, Z'' = 4t (m/s^2), Y'' = 0; all four strings taut.
    accel = (2.0 * t_s, 4.0 * t_s, 0.0)
    N, q = four_string_problem(accel)
    T = solver(N @ N.T, q, 1e-10 * 20.0)
    assert np.allclose(T, eq_3_9_tensions_n(accel), rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize('solver', SOLVERS, ids=lambda s: s.__name__)
def test_four_string_string_goes_slack_where_eq_3_9_turns_negative(solver):
    # At t = 1 s eq. 3.9 gives T3 < 0: string 3 goes slack and the other three hold the load
    # alone, their tensions the unique statics sum_i T_i u_i = m (a - g).
    accel = (2.0, 4.0, 0.0)
    assert eq_3_9_tensions_n(accel)[2] < 0.0
    N, q = four_string_problem(accel)
    T = solver(N @ N.T, q, 1e-10 * 20.0)
    assert T[2] == 0.0
    three = [0, 1, 3]
    expected = np.linalg.solve(-N[three].T, np.array([*accel[:2], accel[2] + G_MPS2]))
    assert np.allclose(T[three], expected, rtol=1e-13, atol=1e-13)
    assert (T[three] > 0.0).all()


@pytest.mark.parametrize('solver', SOLVERS, ids=lambda s: s.__name__)
def test_least_norm_keeps_signs_where_least_squares_would_not(solver):
    # y >= 1 and -y >= -1 pin y = 1 = z1 - z2; least squares gives (1/2, -1/2), the least-norm
    # nonnegative solution is (1, 0).
    G = np.array([[1.0, -1.0], [-1.0, 1.0]])
    assert np.allclose(np.linalg.lstsq(G, [1.0, -1.0], rcond=RCOND)[0], [0.5, -0.5])
    assert np.array_equal(solver(G, np.array([-1.0, 1.0]), 1e-12), [1.0, 0.0])


@pytest.mark.parametrize('solver', SOLVERS, ids=lambda s: s.__name__)
def test_duplicate_strings_share_the_load_equally(solver):
    # Two identical strings under a weight m g: the least-norm split is m g / 2 each.
    G = np.ones((2, 2))
    T = solver(G, np.array([-G_MPS2, -G_MPS2]), 1e-10)
    assert np.allclose(T, [G_MPS2 / 2, G_MPS2 / 2], rtol=1e-15)


@pytest.mark.parametrize('solver', SOLVERS, ids=lambda s: s.__name__)
@pytest.mark.parametrize('G, q', [
    (np.array([[1.0, -1.0], [-1.0, 1.0]]), np.array([-1.0, -1.0])),  # y >= 1 and -y >= 1
    (np.zeros((1, 1)), np.array([-1.0])),                            # a zero row asked to pull
], ids=['opposed strings', 'zero row'])
def test_no_complementary_solution_raises(solver, G, q):
    with pytest.raises(ArithmeticError, match='no complementary solution'):
        solver(G, q, 1e-12)


def test_strings_exactly_at_the_boundary_are_slack_not_taut_by_round_off():
    # A vertical string and a symmetric pair at angle theta in the x-z plane hold the weight; two
    # horizontal strings (+-y) are exactly at the boundary (w = 0) with least-norm tension 0.
    # Least norm of T0^2 + 2 t^2 with T0 + 2 t cos(theta) = g: T0 = g / (1 + 2 c^2), t = c T0.
    # In a rotated frame round-off leaves the horizontal pair ~1e-16 of tension of either sign
    # (the simulation would count it taut): it must come out exactly 0.
    theta = 0.7
    c, s = math.cos(theta), math.sin(theta)
    rows = np.array([[0, 0, -1.0], [s, 0, -c], [-s, 0, -c], [0, 1.0, 0], [0, -1.0, 0]])
    T0 = G_MPS2 / (1 + 2 * c * c)
    for seed in range(50):
        R = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))[0]
        N = rows @ R.T
        T = solve_lcp_min_norm_active_set(N @ N.T, -(N @ (R @ [0.0, 0.0, -G_MPS2])), 1e-9)
        assert T[3] == 0.0 and T[4] == 0.0
        assert np.allclose(T[:3], [T0, c * T0, c * T0], rtol=1e-13)


def test_thirty_two_strings_at_rest_take_the_least_norm_statics():
    # 32 strings on a circle over an off-centre load: all pull; the least-norm statics is the
    # pseudo-inverse solution of N^T T = m f, f = g - a (the generalisation of eq. 3.9).
    n = 32
    ang = 2 * math.pi * np.arange(n) / n
    anchors = np.c_[np.cos(ang), np.sin(ang), np.zeros(n)]
    x = np.array([0.1, 0.05, -1.5])
    N = (x - anchors) / np.linalg.norm(x - anchors, axis=1, keepdims=True)
    f = np.array([0.3, -0.2, -G_MPS2])
    T = solve_lcp_min_norm(N @ N.T, -(N @ f), 1e-9)
    assert np.allclose(T, np.linalg.pinv(N.T) @ f, rtol=1e-12, atol=1e-12)
    assert (T > 0.0).all()


def test_ten_strings_some_slack_equal_the_enumeration():
    # Larger than the random families (2^10 subsets for the enumeration), one string in three slack.
    rng = np.random.default_rng(10)
    for _ in range(5):
        G, q, tol = point_load_tensions(rng, 10)
        assert_same_as_enumeration(G, q, tol)


def test_default_solver_is_the_active_set_method():
    assert solve_lcp_min_norm is solve_lcp_min_norm_active_set
    assert lcp.solve_lcp_min_norm is solve_lcp_min_norm_active_set


@pytest.mark.parametrize('G, q, tol, warm, message', [
    (np.eye(2), np.zeros(3), 1e-12, None, 'G must be 3 x 3'),
    (np.eye(2), np.array([math.nan, 0.0]), 1e-12, None, 'finite'),
    (np.eye(2), np.zeros(2), -1.0, None, 'tol must be a finite number >= 0, got -1.0'),
    (np.array([[1.0, 0.5], [0.0, 1.0]]), np.zeros(2), 1e-12, None, 'symmetric'),
    (np.eye(2), -np.ones(2), 1e-12, [0, 2], 'warm_start index 2 is outside 0..1'),
])
def test_bad_input_is_refused_naming_it(G, q, tol, warm, message):
    with pytest.raises(ValueError, match=message):
        solve_lcp_min_norm_active_set(G, q, tol, warm_start=warm)


def test_empty_problem_has_the_empty_solution():
    assert solve_lcp_min_norm_active_set(np.zeros((0, 0)), np.zeros(0), 1e-12).shape == (0,)
