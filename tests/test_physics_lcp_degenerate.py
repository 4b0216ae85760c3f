"""Degenerate and near-singular LCPs: doubled, parallel and near-coincident strings.

Two slings between the same anchor and lifting point (a doubled sling), strings along one line, or
strings a few 1e-8 rad apart make G = A A^T singular, or singular to round-off.  The LCP then has a
set of solutions with the same load motion (A^T z, "the tension sum") and the model takes the
least-norm z (lcp.py, "Degenerate and near-singular G"): identical strings share equally, as the rigid
limit of equally compliant strings does.  Exactly degenerate problems are checked against the closed
form, the pseudo-inverse on the range (z = -pinv(G) q when that pulls everywhere), to the forward
error of a solve on G's range (16 n eps cond+(G) (1 + |z|), cond+ over the eigenvalues above RCOND);
near-singular ones (noise 1e-10..1e-16 on A) must be solved whenever the enumeration finds a solution
to tol, pass its acceptance test, and move the load as the enumeration's answer does to what the
tolerance allows (|A^T (z - z_ref)|^2 <= 2 tol (|z|_1 + |z_ref|_1): two solutions to tol, see
``_motion_bound``).  Through the simulation: a point load on two identical strings moves as on one
string (rigid, each tension half) or on one string of twice the stiffness (elastic), to 1e-12.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from multistring_sim.physics import lcp
from multistring_sim.physics.lcp import RCOND, solve_lcp_min_norm, solve_lcp_min_norm_enumerated
from multistring_sim.physics.simulation import Simulation
from tests.physics_helpers import make_sim

EPS = float(np.finfo(float).eps)
G_MPS2 = 9.81


def _cond_plus(G: np.ndarray) -> float:
    lam = np.linalg.eigvalsh(G)
    lam = lam[lam > RCOND * lam.max()]
    return float(lam.max() / lam.min())


def _pinv_bound(G: np.ndarray, z: np.ndarray) -> float:
    return 16 * len(z) * EPS * _cond_plus(G) * (1.0 + float(np.abs(z).max()))


def _accepted(G: np.ndarray, q: np.ndarray, z: np.ndarray, tol: float) -> bool:
    """The enumeration's acceptance test: z >= 0, w >= -tol, |w_i| <= tol where z_i > 0."""
    w = G @ z + q
    return bool((z >= 0.0).all() and w.min() >= -tol and np.abs(w[z > 0.0]).max(initial=0.0) <= tol)


def _motion_bound(z: np.ndarray, z_ref: np.ndarray, tol: float, G: np.ndarray) -> float:
    """For two solutions to tol (both pass ``_accepted``) y = A^T z and y' = A^T z' satisfy
    |y - y'|^2 = (z - z').(w - w') = z.w - z.w' - z'.w + z'.w' <= 2 tol (|z|_1 + |z'|_1)
    (z.w <= tol |z|_1 on its support, -z.w' <= tol |z|_1 as w' >= -tol); plus the round-off of
    forming w (a few eps |G| |z|)."""
    roundoff = 64 * EPS * float(np.abs(G).max()) * float(np.abs(z).sum() + np.abs(z_ref).sum())
    return 2.0 * tol * float(np.abs(z).sum() + np.abs(z_ref).sum()) + roundoff * (1.0 + float(np.abs(z).max()))


# ---------------------------------------------------------------- exactly degenerate: closed forms

def _rig(n_base: int) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors of ``n_base`` strings from anchors on a circle to a load below, and f."""
    ang = 2 * math.pi * np.arange(n_base) / n_base + 0.3
    anchors = np.c_[np.cos(ang), 0.7 * np.sin(ang), np.zeros(n_base)]
    x = np.array([0.05, -0.02, -1.3])
    N = (x - anchors) / np.linalg.norm(x - anchors, axis=1, keepdims=True)
    return N, np.array([0.4, -0.3, -G_MPS2])


@pytest.mark.parametrize('copies', [(2, 1, 1), (2, 2, 2), (3, 1, 2), (1, 4, 1), (2, 1, 3, 1), (2, 2, 2, 2),
                                    (1, 1, 1, 1, 3)])
def test_doubled_strings_at_rest_take_the_pseudo_inverse_statics(copies):
    # Each string of a 3- to 5-string rig repeated d_i times (d_i slings in parallel), the load held:
    # the least-norm tensions are pinv(N^T) m f, and equivalently each copy carries S_i / d_i with
    # S = D N0 (N0^T D N0)^-1 m f the least-norm statics weighted by the copies (min sum S_i^2 / d_i).
    m = 3.0
    N0, f = _rig(len(copies))
    N = np.repeat(N0, copies, axis=0)
    G, q = N @ N.T, -(m * (N @ f))
    z = solve_lcp_min_norm(G, q, 1e-10 * m * G_MPS2)
    ref = np.linalg.pinv(N.T) @ (m * f)
    assert (ref > 0.0).all()
    assert float(np.abs(z - ref).max()) <= _pinv_bound(G, ref)
    D = np.diag(np.array(copies, dtype=float))
    S = D @ N0 @ np.linalg.solve(N0.T @ D @ N0, m * f)
    assert np.allclose(z, np.repeat(S / np.array(copies), copies), rtol=1e-13, atol=0.0)
    for start, d in zip(np.cumsum((0, *copies[:-1])), copies, strict=True):   # the copies of one string
        share = z[start:start + d]
        assert float(np.ptp(share)) <= _pinv_bound(G, ref)


@pytest.mark.parametrize('k', [2, 3, 6])
def test_identical_strings_share_an_impulse_equally(k):
    # A plastic catch on k identical strings: G = n n^T / m (all ones / m), q = -(n . v-); one string
    # would take P = m (n . v-); k share it, P / k each (the least-norm of sum P_i = P).
    m, nv = 2.5, 1.7
    G = np.full((k, k), 1.0 / m)
    P = solve_lcp_min_norm(G, np.full(k, -nv), 1e-12 * (1.0 + nv))
    assert np.allclose(P, m * nv / k, rtol=1e-15, atol=0.0)


def test_parallel_strings_on_a_moving_load_leave_the_outer_one_slack():
    # Two strings along one line (anchors at 1 m and 2 m from the load, same unit vector n), the load
    # moving across it at speed u: b_i = m (n . f + u^2 / r_i).  G has equal rows, so w_1 - w_2 = q_1 - q_2
    # and only the string with the larger b (the shorter one, whose sphere curves more) can bind: it
    # carries b_1 alone and the other is slack (w_2 = b_1 - b_2 > 0) -- one exact solution, no tie.
    m, u, nf = 1.5, 0.8, G_MPS2
    b = np.array([m * (nf + u * u / 1.0), m * (nf + u * u / 2.0)])
    z = solve_lcp_min_norm(np.ones((2, 2)), -b, 1e-10 * m * (G_MPS2 + 1))
    assert z[1] == 0.0 and z[0] == pytest.approx(b[0], rel=1e-15)


@pytest.mark.parametrize('seed', range(20))
def test_body_rows_with_a_doubled_sling_take_the_pseudo_inverse(seed):
    # A rigid body's G = J M^-1 J^T (rows (n_i, p_i x n_i)) with one sling doubled (two equal rows):
    # where every sling pulls the least-norm answer is -pinv(G) q, the doubled pair split equally.
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 7))
    N = rng.normal(size=(n, 3))
    N[:, 2] = -np.abs(N[:, 2]) - 0.5
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    p = rng.uniform(-1.0, 1.0, (n, 3))
    J = np.c_[N, np.cross(p, N)]
    J = np.vstack([J, J[0]])
    Minv = np.diag(1.0 / np.r_[np.full(3, 40.0), rng.uniform(2.0, 9.0, 3)])
    G = J @ Minv @ J.T
    z0 = rng.uniform(0.5, 2.0, n + 1)   # a positive split: q = -G z0 (all bind)
    q = -G @ z0
    ref = -np.linalg.pinv(G, rcond=RCOND) @ q
    if not (ref > 1e-6).all():
        pytest.skip('the pseudo-inverse answer does not pull everywhere for this draw')
    z = solve_lcp_min_norm(G, q, 1e-10 * (1.0 + float(np.abs(q).max())))
    assert float(np.abs(z - ref).max()) <= _pinv_bound(G, ref)
    assert abs(z[0] - z[-1]) <= _pinv_bound(G, ref)


def test_three_near_coincident_slings_are_solved():
    # The network's tension LCP that raised "no complementary solution" (/tmp/zeno/case2.py, a body on
    # three slings within 6e-8 m): strings 0 and 1 6e-8 rad apart, string 2 coplanar with them, the
    # load along string 0.  G has rank 2; the basic solution (9.81, 0, 0) leaves all three at w = 0,
    # and the least-norm problem on those three is infeasible to round-off (its kernel vector has a
    # 6e-7 component).  The answer is the enumeration's: the near-coincident pair shares equally.
    G = np.array([[1.0, 0.9999999999999997, 0.9994383340538745],
                  [0.9999999999999997, 1.000000000000007, 0.9994383461732012],
                  [0.9994383340538745, 0.9994383461732013, 1.0179517521727253]])
    G = 0.5 * (G + G.T)
    q = np.array([-9.81, -9.809999999999999, -9.80449005706851])
    tol = 2.062e-09
    z = solve_lcp_min_norm(G, q, tol)
    assert _accepted(G, q, z, tol)
    assert np.allclose(z, solve_lcp_min_norm_enumerated(G, q, tol), rtol=1e-12, atol=tol)
    assert z[0] == pytest.approx(9.81 / 2, rel=1e-9) and z[1] == pytest.approx(9.81 / 2, rel=1e-9) and z[2] == 0.0


# ---------------------------------------------------------------- near-singular: Hypothesis

def _near_singular(seed: int, n: int, log_noise: float, statics: bool) -> tuple[np.ndarray, np.ndarray, float]:
    """G = A A^T with A rank-deficient (rows repeated, scaled, or sums of earlier rows) plus noise
    10^log_noise; q of a held load (-G z0, every constraint at its boundary) or of a moving one."""
    rng = np.random.default_rng(seed)
    d = int(rng.choice([2, 3, 6]))
    A = rng.normal(size=(n, d))
    for i in range(1, n):
        kind, j = int(rng.integers(0, 4)), int(rng.integers(0, i))
        if kind == 0:
            A[i] = A[j]
        elif kind == 1:
            A[i] = A[j] * rng.uniform(0.3, 2.0)
        elif kind == 2 and i >= 2:
            A[i] = rng.uniform(0.1, 1.0) * A[j] + rng.uniform(0.1, 1.0) * A[int(rng.integers(0, i))]
    A = A + 10.0 ** log_noise * rng.normal(size=A.shape)
    G = A @ A.T
    if statics:
        q = -G @ np.where(rng.random(n) < 0.5, 0.0, rng.uniform(0.0, 10.0, n))
    else:
        q = -A @ rng.normal(size=d) + np.where(rng.random(n) < 0.5, 0.0, rng.uniform(0.0, 1.0, n))
    tol = float(rng.choice([1e-10, 1e-12])) * (1.0 + float(np.abs(q).max()))
    return G, q, tol


@settings(max_examples=1500, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2 ** 32 - 1), st.integers(2, 7), st.floats(-16.0, -10.0), st.booleans())
def test_near_singular_problems_are_solved_as_the_enumeration_moves_the_load(seed, n, log_noise, statics):
    G, q, tol = _near_singular(seed, n, log_noise, statics)
    try:
        ref = solve_lcp_min_norm_enumerated(G, q, tol)
    except ArithmeticError:
        ref = None
    try:
        z = solve_lcp_min_norm(G, q, tol)
    except ArithmeticError:
        z = None
    if ref is None:   # no basis passes the test to tol: the active-set method may still find one
        assert z is None or _accepted(G, q, z, tol)
        return
    assert z is not None, (G, q, tol, ref)
    assert _accepted(G, q, z, tol), (G, q, tol, z)
    dz = z - ref
    assert float(dz @ G @ dz) <= _motion_bound(z, ref, tol, G), (G, q, tol, z, ref)


def test_the_enumeration_fallback_is_bounded():
    # Beyond ENUMERATION_MAX_STRINGS the fallback refuses rather than try 2^N subsets.
    n = lcp.ENUMERATION_MAX_STRINGS + 1
    with pytest.raises(ArithmeticError, match='at most'):
        lcp._ill_conditioned(np.ones((n, n)), -np.ones(n), 1e-12)


# ---------------------------------------------------------------- through the simulation

def _pendulum(n_strings: int, model: str, axial_n: float = 0.0, support: dict | None = None,
              position=(0.3, 0.1, -0.8)):
    strings = {'model': 'rigid', 'restitution': 0.0} if model == 'rigid' else {
        'model': 'elastic', 'axial_stiffness_n': axial_n, 'damping_ratio': 0.0}
    raw = {'geometry': {'preset': 'custom', 'strings': [
        {'name': f's{i}', 'anchor_m': [0.0, 0.0, 0.0], 'rest_length_m': 1.0} for i in range(n_strings)]},
        'mass_kg': 2.0, 'strings': strings,
        'initial': {'position_m': list(position), 'velocity_mps': [0.0, 0.0, 0.0]}}
    if support is not None:
        raw['support'] = support
    return make_sim(raw)


@pytest.mark.parametrize('support', [None, {'profile': 'ramp', 'rate_mps3': [0.5, -0.3, 0.2]}],
                         ids=['fixed', 'ramp'])
def test_two_identical_rigid_strings_move_the_load_as_one_with_half_the_tension(support):
    # Dropped slack, snatched (a plastic impact shared by the pair), then swinging (the pair's
    # tension LCP): the motion of one string, each tension half of its, to 1e-12.
    one, two = _pendulum(1, 'rigid', support=support), _pendulum(2, 'rigid', support=support)
    events_one, events_two = [], []
    for k in range(1, 201):
        a, b = one.advance_to(0.01 * k), two.advance_to(0.01 * k)
        events_one += [(e.kind.name, e.string, e.t_s) for e in a.events]
        events_two += [(e.kind.name, e.string, e.t_s) for e in b.events]
        assert np.allclose(a.position_m + a.velocity_mps, b.position_m + b.velocity_mps, rtol=0.0, atol=1e-12)
        T = a.strings[0].tension_n
        assert abs(b.strings[0].tension_n - T / 2) <= 1e-12 * max(1.0, T)
        assert abs(b.strings[0].tension_n - b.strings[1].tension_n) <= 1e-12 * max(1.0, T)
    (catch,) = events_one   # the catch: one impulse, shared by the pair (the second string taut with it)
    assert events_two == [('IMPACT', 's0', catch[2]), ('TAUT', 's1', catch[2])]
    # the peaks: against one string on the same (integrated) path -- on the fixed support one string
    # swings on the exact pendulum flow, whose peak at the bottom is exact, while the integrated path
    # samples a rigid string's tension at its step ends (2e-6 to 6e-5 low here, for one string as for two)
    numeric = Simulation(one.scenario, one.motion, dataclasses.replace(one.settings, closed_form_flows=False))
    for k in range(1, 201):
        numeric.advance_to(0.01 * k)
    assert two.peak_tension_n['s0'] == pytest.approx(numeric.peak_tension_n['s0'] / 2, rel=1e-12)


@pytest.mark.parametrize('support', [None, {'profile': 'ramp', 'rate_mps3': [0.5, -0.3, 0.2]}],
                         ids=['fixed', 'ramp'])
def test_two_identical_elastic_strings_are_one_string_of_twice_the_stiffness(support):
    # Two strings of EA 2000 N against one of EA 4000 N (undamped: c = 2 zeta sqrt(k m) is not
    # additive), dropped slack: the catch, the bounce and the release, each pair's events at once.
    one, two = _pendulum(1, 'elastic', 4000.0, support), _pendulum(2, 'elastic', 2000.0, support)
    kinds = []
    for k in range(1, 31):
        a, b = one.advance_to(0.01 * k), two.advance_to(0.01 * k)
        kinds += [(e.kind.name, e.string) for e in b.events]
        assert np.allclose(a.position_m + a.velocity_mps, b.position_m + b.velocity_mps, rtol=0.0, atol=1e-12)
        T = a.strings[0].tension_n
        assert abs(b.strings[0].tension_n - T / 2) <= 1e-12 * max(1.0, T)
    assert [k for k, _ in kinds] == ['IMPACT', 'IMPACT', 'SLACK', 'SLACK', 'FREE_FLIGHT']
