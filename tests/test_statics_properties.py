"""Properties of the shared statics over random geometries (Hypothesis)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from multistring_sim.errors import ConfigError
from multistring_sim.physics.geometry import custom
from multistring_sim.physics.kinematics import SupportState
from multistring_sim.physics.statics import (
    holding_tensions,
    margin_report,
    quasi_static_solution,
    required_string_force_n,
    taut_at_rest,
)

coord = st.floats(-2.0, 2.0, allow_nan=False)
accel = st.floats(-15.0, 15.0, allow_nan=False)


@st.composite
def geometries(draw):  # type: ignore[no-untyped-def]
    n = draw(st.integers(1, 5))
    anchors = [[draw(coord), draw(coord), draw(st.floats(-0.5, 0.5))] for _ in range(n)]
    lengths = [draw(st.floats(1.0, 4.0)) for _ in range(n)]
    try:
        return custom([f's{i}' for i in range(n)], anchors, lengths)
    except ConfigError:
        assume(False)
        raise


def _unit_vectors(geo):  # type: ignore[no-untyped-def]
    x0 = np.array(geo.rest_point_m)
    idx = [geo.index(n) for n in taut_at_rest(geo)]
    d = geo.anchors_m[idx] - x0
    return idx, (d / np.linalg.norm(d, axis=1)[:, None]).T


@settings(max_examples=60, deadline=None)
@given(geo=geometries(), a=st.tuples(accel, accel, accel), m=st.floats(0.1, 100.0))
def test_tensions_plus_residual_balance_the_required_force(geo, a, m) -> None:  # type: ignore[no-untyped-def]
    state = SupportState(linear_accel_mps2=a)
    t, r = quasi_static_solution(geo, m, state)
    F = required_string_force_n(geo, m, state)
    idx, U = _unit_vectors(geo)
    scale = float(np.linalg.norm(F)) + m * 9.81
    np.testing.assert_allclose(U @ t[idx] + r, F, atol=1e-11 * scale)
    # the residual is what no tensions can reach: orthogonal to every taut string's direction
    assert float(np.abs(U.T @ r).max(initial=0.0)) <= 1e-11 * scale
    # strings slack at rest carry nothing
    assert all(t[i] == 0.0 for i in range(len(geo.strings)) if i not in idx)


@settings(max_examples=60, deadline=None)
@given(geo=geometries(), m=st.floats(0.1, 100.0))
def test_margin_is_one_at_rest_for_any_geometry(geo, m) -> None:  # type: ignore[no-untyped-def]
    rep = margin_report(geo, m, SupportState())
    assert rep.balanced
    assert rep.margin == 1.0 or math.isclose(rep.margin, 1.0, abs_tol=1e-12)


@settings(max_examples=60, deadline=None)
@given(geo=geometries(), a=st.tuples(accel, accel, accel), m=st.floats(0.1, 100.0))
def test_holding_tensions_never_push_and_balance_when_possible(geo, a, m) -> None:  # type: ignore[no-untyped-def]
    state = SupportState(linear_accel_mps2=a)
    hold, r_hold = holding_tensions(geo, m, state)
    assert float(hold.min()) >= 0.0
    idx, U = _unit_vectors(geo)
    F = required_string_force_n(geo, m, state)
    scale = float(np.linalg.norm(F)) + m * 9.81
    np.testing.assert_allclose(U @ hold[idx] + r_hold, F, atol=1e-10 * scale)
    rep = margin_report(geo, m, state)
    if rep.balanced and not rep.swung and rep.margin >= 0.0:
        # everything taut-able and pulling: the pull-only solution is the minimum-norm one
        np.testing.assert_allclose(hold, rep.tensions_n, atol=1e-10 * scale)
        assert float(np.linalg.norm(r_hold)) <= 1e-9 * scale
