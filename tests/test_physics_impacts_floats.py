"""``impacts.impulse`` and ``impacts.across_crease`` (plain floats) against the same formulas in numpy.

The numpy forms below are the ones the module used before it moved to plain floats: the impulse
LCP G = N N^T / m, q = -(n.v) - r (n.v)^+, v+ = v- - N^T P / m (Newton's restitution, the chatter
limit and the lossless switch), and the crease part N^T lstsq(N N^T, N v).  They agree to a few
ulps of the velocities (the sums run in a different order).
"""

from __future__ import annotations

import numpy as np
import pytest

from multistring_sim.physics import impacts
from multistring_sim.physics.forces import Strings
from multistring_sim.physics.lcp import solve_lcp_min_norm

EPS = float(np.finfo(float).eps)


def _strings(rng: np.random.Generator, n: int) -> tuple[Strings, list[float]]:
    """n rigid strings, all at full length at the load x (anchors on a sphere of random radii)."""
    x = rng.normal(size=3)
    d = rng.normal(size=(n, 3))
    d[:, 2] = -np.abs(d[:, 2])
    lengths = rng.uniform(0.5, 3.0, n)
    anchors = x - d / np.linalg.norm(d, axis=1, keepdims=True) * lengths[:, None]
    s = Strings(tuple(f's{i}' for i in range(n)), tuple(tuple(a) for a in anchors.tolist()),
                tuple(lengths.tolist()), float(rng.uniform(0.1, 50.0)), 9.81, False)
    return s, x.tolist()


def _impulse_numpy(s, law, x, v, cand, any_taut_before):
    r = law.restitution
    N = np.array([impacts.unit(s, i, x)[0] for i in cand])
    va = np.array(v)
    nv = N @ va
    if r * float(nv.max()) < law.chatter_speed_mps:
        r = 0.0
    q = -nv - r * np.maximum(nv, 0.0)
    P = solve_lcp_min_norm(N @ N.T / s.mass_kg, q, 1e-12 * (1.0 + float(np.abs(nv).max())))
    v_plus = va - (N.T @ P) / s.mass_kg
    before = float(np.linalg.norm(va))
    if law.lossless_switch and r == 0.0 and any_taut_before and float(np.linalg.norm(v_plus)) > 0.0:
        v_plus *= before / float(np.linalg.norm(v_plus))
    return v_plus, cand[int(np.argmax(nv))]


@pytest.mark.parametrize('seed', range(4))
def test_impulse_equals_the_numpy_formulation(seed):
    rng = np.random.default_rng(seed)
    for _ in range(500):
        n = int(rng.integers(1, 5))
        s, x = _strings(rng, n)
        v = rng.normal(size=3).tolist()
        # The lossless switch (Sec. II.A, the V's idealisation) only with n <= 2: three strings
        # catching plastically can stop the load, and scaling a round-off v+ to |v-| has no
        # defined direction.
        law = impacts.ImpactLaw(float(rng.choice([0.0, 0.5, 1.0])), n <= 2 and bool(rng.integers(0, 2)),
                                float(rng.choice([0.0, 1e-3, 10.0])), 1e-3)
        cand = list(range(n))
        taut_before = bool(rng.integers(0, 2))
        ref, ref_hit = _impulse_numpy(s, law, x, v, cand, taut_before)
        out = impacts.impulse(s, law, x, v, cand, None, taut_before)
        # v+ = v - N^T P / m: its rounding scales with both terms, and the impulse's can be several times |v|
        # (three strings nearly in a plane: |v+| 5.5 from |v| 1.4, 27 eps of it apart on one machine)
        scale = 1.0 + float(np.abs(v).max()) + float(np.abs(ref).max())
        assert np.abs(np.array(out.v_plus) - ref).max() <= 64 * EPS * scale, (seed, n, v)
        assert out.hit == ref_hit
        assert out.before_mps == pytest.approx(float(np.linalg.norm(v)), rel=4 * EPS)
        assert out.after_mps == pytest.approx(float(np.linalg.norm(ref)), rel=64 * EPS, abs=64 * EPS * scale)
        assert impacts.impulse(s, law, x, v, cand, n - 1, taut_before).hit == n - 1


@pytest.mark.parametrize('seed', range(4))
def test_across_crease_equals_least_squares(seed):
    rng = np.random.default_rng(100 + seed)
    for _ in range(500):
        n = int(rng.integers(2, 4))
        s, x = _strings(rng, n)
        v = rng.normal(size=3).tolist()
        pair = list(range(n))
        N = np.array([impacts.unit(s, i, x)[0] for i in pair])
        ref = N.T @ np.linalg.lstsq(N @ N.T, N @ np.array(v), rcond=1e-12)[0]
        G = N @ N.T
        cond = float(np.linalg.cond(G)) if n == 2 else 1.0
        out = np.array(impacts.across_crease(s, x, v, pair))
        assert np.abs(out - ref).max() <= 64 * EPS * cond * (1.0 + float(np.abs(v).max())), (seed, n)


def test_v_plus_sums_each_component_in_the_strings_order_with_one_rounding_per_term():
    """v+ = v- - (sum_k P_k n_k) / m with the sum from 0.0, term by term (point_call.impulse_taken's order):
    the same bits on every Python, where sum() of floats is compensated from Python 3.12 on (Jazzy's).  The
    three terms 1, 1e-16, 1e-16 sum to 1.0 so, and to 1.0000000000000002 compensated."""
    N = [(1.0, 0.0, 0.0), (1e-16, 0.0, 0.0), (1e-16, 0.0, 0.0)]
    P = [1.0, 1.0, 1.0]
    v = [0.0, 0.5, -0.25]
    seq = 0.0
    for term in (1.0, 1e-16, 1e-16):
        seq += term
    assert seq == 1.0 != 1.0 + 2e-16  # (the exact sum, 1 + 2e-16, rounds to 1.0000000000000002)
    out = impacts._after_impulses(v, N, P, 1.0)
    assert out == [-1.0, 0.5, -0.25]
