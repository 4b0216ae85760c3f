"""The design optimisers (analysis/design.py) against the thesis's analytic optima and constraints."""

from __future__ import annotations

import math

import pytest

from multistring_sim.analysis import closed_forms as cf
from multistring_sim.analysis.design import (
    four_string_vertices,
    optimal_alpha,
    optimal_four_string,
)
from multistring_sim.errors import ConfigError, DesignInfeasibleError
from multistring_sim.physics.geometry import four_string
from multistring_sim.physics.kinematics import SupportState
from multistring_sim.physics.statics import margin_report

G = 9.81
# The tension is quadratic about its minimum: round-off 1e-16 in T moves the argmin by ~1e-8 rad
# (~1e-6 deg); bounded Brent is asked for 1e-10 deg.  Hence 1e-5 deg.
ALPHA_TOL_DEG = 1e-5


def analytic_alpha_deg(x: float, zmin: float, zmax: float) -> float:
    # eq. (2.64): tan^3(alpha) = X''max / (g + Y''max), subject to tan(alpha) >= X''max / (g + Y''min)
    return math.degrees(max(math.atan((x / (G + zmax)) ** (1 / 3)), math.atan(x / (G + zmin))))


def test_optimal_alpha_is_38_44_deg_for_xdd_ydd_g_unconstrained() -> None:
    d = optimal_alpha(G, G, G)
    assert d.alpha_deg == pytest.approx(math.degrees(math.atan(0.5 ** (1 / 3))), abs=ALPHA_TOL_DEG)
    assert round(d.alpha_deg, 2) == 38.44
    assert not d.stability_binds and not d.stops_dead_at_first_switch
    assert d.tension_n == pytest.approx(cf.max_tension_n(1.0, math.radians(d.alpha_deg), G, G), rel=1e-12)


def test_optimal_alpha_is_55_01_deg_where_stability_binds() -> None:
    # thesis Fig. 92: X'' = g with Y'' in [-0.3 g, 0.7 g] requires alpha = 55 deg
    d = optimal_alpha(G, -0.3 * G, 0.7 * G)
    assert d.alpha_deg == pytest.approx(math.degrees(math.atan(1 / 0.7)), abs=1e-9)
    assert round(d.alpha_deg, 2) == 55.01
    assert d.stability_binds and d.stops_dead_at_first_switch
    assert abs(d.margin_at_optimum) <= 1e-12
    unconstrained = analytic_alpha_deg(G, 0.7 * G, 0.7 * G)
    assert d.unconstrained_alpha_deg == pytest.approx(unconstrained, abs=ALPHA_TOL_DEG)


@pytest.mark.parametrize(('x', 'zmin', 'zmax'), [(0.2 * G, 0.0, 0.5 * G), (G, -0.1 * G, G), (2 * G, 0.0, 0.0),
                                                  (0.5 * G, -0.6 * G, 0.3 * G), (3.0, -1.0, 8.0)])
def test_optimal_alpha_matches_the_analytic_optimum(x: float, zmin: float, zmax: float) -> None:
    d = optimal_alpha(x, zmin, zmax)
    assert d.alpha_deg == pytest.approx(analytic_alpha_deg(x, zmin, zmax), abs=ALPHA_TOL_DEG)
    assert d.stability_binds == (math.atan(x / (G + zmin)) > math.atan((x / (G + zmax)) ** (1 / 3)))
    assert d.margin_at_optimum >= -1e-12


def test_dnv_margin_raises_the_angle_to_keep_ten_percent() -> None:
    # margin at (X''max, Y''min) = 1 + Y''min/g - X''max/(g tan alpha) >= 0.1
    x, zmin = G, -0.3 * G
    d = optimal_alpha(x, zmin, 0.7 * G, min_margin=0.1)
    assert d.alpha_deg == pytest.approx(math.degrees(math.atan(x / (G * (0.7 - 0.1)))), abs=1e-9)
    assert d.margin_at_optimum == pytest.approx(0.1, abs=1e-12)


def test_optimal_alpha_bounds_that_exclude_stability_say_by_how_much() -> None:
    with pytest.raises(DesignInfeasibleError, match=r'above alpha_max = 50 deg by 5\.00'):
        optimal_alpha(G, -0.3 * G, 0.7 * G, alpha_max_deg=50.0)


def test_optimal_alpha_refuses_a_lifted_load() -> None:
    with pytest.raises(DesignInfeasibleError, match=r"g \+ Y''_min.*by more than 0\.19"):
        optimal_alpha(1.0, -G - 0.19, 0.0)


def test_optimal_alpha_refuses_a_margin_no_angle_reaches() -> None:
    # with Y''min = -0.95 g, even X'' = 0 leaves only 5 % of the static tension
    with pytest.raises(DesignInfeasibleError, match='below the required 0.1 by 0.05'):
        optimal_alpha(1.0, -0.95 * G, 0.0, min_margin=0.1)


def test_optimal_alpha_rejects_inverted_vertical_range() -> None:
    with pytest.raises(ConfigError, match='ydd_min'):
        optimal_alpha(1.0, 2.0, 1.0)


def test_thesis_four_string_example_lands_at_two_metres_on_the_stability_boundary() -> None:
    # Sec. III.B: H = 1 m, lengths >= 0.2 m, X''max = Z''max = Y''max = g/3, Y''min = -g/3.
    # All taut at the worst vertex (X''max, Z''max, Y''min) needs 1/L_side + 1/L_front <= 1; on that
    # boundary T_max = m g sqrt(1 + (Lf^2 + Ls^2)/4) / 2 (eq. 3.9), least at Lf = Ls = 2 m:
    # T = m g sqrt(3) / 2.  The tension alone would be least at Lf = Ls = 2^(1/3) m, where a string is slack.
    d = optimal_four_string(1.0, G / 3, G / 3, -G / 3, G / 3)
    # SLSQP (ftol 1e-13) along a boundary where T is quadratic in the position: ~1e-7 m
    assert d.length_front_m == pytest.approx(2.0, abs=1e-6)
    assert d.length_side_m == pytest.approx(2.0, abs=1e-6)
    assert d.tension_n == pytest.approx(G * math.sqrt(3) / 2, rel=1e-12)
    assert d.stability_binds
    assert d.unconstrained_length_front_m == pytest.approx(2 ** (1 / 3), abs=1e-4)
    assert d.unconstrained_worst_margin < 0.0


def test_four_string_optimum_satisfies_every_vertex() -> None:
    d = optimal_four_string(1.0, G / 3, G / 3, -G / 3, G / 3)
    geo = four_string(1.0, d.length_front_m, d.length_side_m)
    verts = four_string_vertices(G / 3, G / 3, -G / 3, G / 3)
    assert len(verts) == 8
    for v in verts:
        rep = margin_report(geo, 1.0, SupportState(linear_accel_mps2=v))
        assert rep.margin >= 0.0, v
        assert min(rep.tensions_n) >= 0.0
        assert max(rep.tensions_n) <= d.tension_n * (1 + 1e-15)


def test_four_string_bounds_too_narrow_name_the_shortfall() -> None:
    # widest allowed design Lf = Ls = 4/3 m: worst vertex margin (eq. 3.9)
    # [(g + Y''min)/H - 2 X''/Ls - 2 Z''/Lf] / (g/H) = (2/3)(1 - 3/4 - 3/4) = -1/3
    with pytest.raises(DesignInfeasibleError, match='short by 0.3333'):
        optimal_four_string(1.0, G / 3, G / 3, -G / 3, G / 3, length_max_m=4 / 3)


def test_four_string_refuses_a_lifted_load() -> None:
    with pytest.raises(DesignInfeasibleError, match="g \\+ Y''_min"):
        optimal_four_string(1.0, 1.0, 1.0, -2 * G, 0.0)


def test_four_string_asymmetric_envelope_matches_the_lagrange_optimum() -> None:
    # With the all-taut constraint binding, 2 X''/Ls + 2 Z''/Lf = (g + Y''min)/H =: c, and
    # eq. (3.9)'s T_max = (m/4) sqrt(H^2 + (Lf^2 + Ls^2)/4) ((g + Y''max)/H + c): least where
    # Lf^2 + Ls^2 is, i.e. Ls = k X''^(1/3), Lf = k Z''^(1/3), k = 2 (X''^(2/3) + Z''^(2/3)) / c.
    H, X, Z, ymin, ymax = 1.5, G / 3, G / 8, -G / 4, G / 5
    c = (G + ymin) / H
    k = 2 * (X ** (2 / 3) + Z ** (2 / 3)) / c
    ls, lf = k * X ** (1 / 3), k * Z ** (1 / 3)
    t = 0.25 * math.sqrt(H * H + (lf * lf + ls * ls) / 4) * ((G + ymax) / H + c)
    d = optimal_four_string(H, X, Z, ymin, ymax)
    assert d.stability_binds
    assert d.length_side_m == pytest.approx(ls, abs=1e-5)
    assert d.length_front_m == pytest.approx(lf, abs=1e-5)
    assert d.tension_n == pytest.approx(t, rel=1e-10)
    assert d.worst_margin >= 0.0
