"""Quasi-static tensions and the stability margin (physics/statics.py) against the thesis's statics.

Thesis axes: X = our x, Y = our z (up); for four strings the thesis's lateral Z points right,
so Z'' = -ydd.  The support's linear acceleration is (X'', -Z'', Y'') in ours.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from multistring_sim.errors import ConfigError
from multistring_sim.physics.geometry import custom, four_string, two_string
from multistring_sim.physics.kinematics import SupportState, gravity_in_frame
from multistring_sim.physics.statics import (
    margin_report,
    quasi_static_solution,
    quasi_static_tensions,
    stability_margin,
    static_tensions,
    taut_at_rest,
)

G = 9.81  # the thesis's value


def accel(xdd: float = 0.0, ydd: float = 0.0, zdd: float = 0.0, g: float = G) -> SupportState:
    return SupportState(linear_accel_mps2=(xdd, ydd, zdd), gravity_mps2=(0.0, 0.0, -g))


@pytest.mark.parametrize('alpha_deg', [1.0, 10.0, 30.0, 45.0, 60.0, 89.0])
def test_v_static_tension_is_mg_over_two_cos_alpha(alpha_deg: float) -> None:
    # eq. (2.42): Ts = m g / (2 cos alpha)
    m = 2.5
    t = static_tensions(two_string(alpha_deg, 1.3), m, G)
    expected = m * G / (2.0 * math.cos(math.radians(alpha_deg)))
    np.testing.assert_allclose(t, [expected, expected], rtol=1e-13)


def test_single_string_static_tension_is_mg() -> None:
    # eq. (2.45)
    geo = custom(['s'], [[0.0, 0.0, 0.0]], [1.7])
    np.testing.assert_allclose(static_tensions(geo, 3.0, G), [3.0 * G], rtol=1e-14)


@pytest.mark.parametrize('alpha_deg', [10.0, 30.0, 55.0])
@pytest.mark.parametrize(('xdd', 'ydd'), [(0.0, 0.0), (3.0, 0.0), (-4.0, 2.0), (9.81, -2.9), (1.0, -12.0)])
def test_v_driven_tensions_match_eq_2_62(alpha_deg: float, xdd: float, ydd: float) -> None:
    # eq. (2.62): T1,2 = m/2 ((Y'' + g)/cos alpha +- X''/sin alpha); s1 is the front string (+x)
    m, a = 1.7, math.radians(alpha_deg)
    t, residual = quasi_static_solution(two_string(alpha_deg, 0.8), m, accel(xdd, 0.0, ydd))
    t1 = m / 2 * ((ydd + G) / math.cos(a) + xdd / math.sin(a))
    t2 = m / 2 * ((ydd + G) / math.cos(a) - xdd / math.sin(a))
    scale = m * (G + abs(xdd) + abs(ydd)) / math.sin(a) / math.cos(a)
    np.testing.assert_allclose(t, [t1, t2], rtol=0, atol=1e-14 * scale)
    assert np.linalg.norm(residual) <= 1e-14 * scale


@pytest.mark.parametrize('alpha_deg', [5.0, 10.0, 30.0, 45.0, 70.0])
@pytest.mark.parametrize('f', [0.0, 0.25, 0.5, 0.999, 1.0, 1.5, -0.7])
def test_v_margin_is_one_minus_f_under_f_g_tan_alpha(alpha_deg: float, f: float) -> None:
    xdd = f * G * math.tan(math.radians(alpha_deg))
    margin = stability_margin(two_string(alpha_deg, 1.0), 1.0, accel(xdd))
    assert margin == pytest.approx(1.0 - abs(f), abs=1e-12)


def test_margin_is_exactly_one_at_rest_for_every_preset() -> None:
    for geo in (two_string(10.0, 1.0), four_string(2.0, 2.0, 1.0),
                custom(['a', 'b', 'c'], [[1, 0, 0], [-0.5, 0.8, 0], [-0.5, -0.8, 0.1]], [1.5, 1.6, 1.7])):
        assert stability_margin(geo, 1.0, SupportState()) == 1.0


@pytest.mark.parametrize('alpha_deg', [10.0, 30.0, 50.0])
@pytest.mark.parametrize('ydd', [-5.0, 0.0, 4.0])
def test_v_margin_crosses_zero_on_the_boundary_of_eq_2_63(alpha_deg: float, ydd: float) -> None:
    # eq. (2.63): the load leaves rest when |X''| / tan alpha - Y'' > g
    geo, t = two_string(alpha_deg, 1.0), math.tan(math.radians(alpha_deg))
    x_lim = (G + ydd) * t
    for sign in (1.0, -1.0):
        on = stability_margin(geo, 1.0, accel(sign * x_lim, 0.0, ydd))
        assert abs(on) <= 1e-13
        # either side of the boundary, the margin's sign agrees with the criterion
        for dx in (1e-9, 1e-3, 0.5):
            assert stability_margin(geo, 1.0, accel(sign * (x_lim + dx), 0.0, ydd)) < 0.0
            assert stability_margin(geo, 1.0, accel(sign * (x_lim - dx), 0.0, ydd)) > 0.0


@settings(max_examples=200, deadline=None)
@given(alpha_deg=st.floats(1.0, 85.0), xdd=st.floats(-30.0, 30.0), ydd=st.floats(-9.0, 30.0))
def test_v_margin_sign_agrees_with_eq_2_63(alpha_deg: float, xdd: float, ydd: float) -> None:
    lhs = abs(xdd) / math.tan(math.radians(alpha_deg)) - ydd
    margin = stability_margin(two_string(alpha_deg, 1.0), 1.0, accel(xdd, 0.0, ydd))
    # margin = (g - lhs) / g exactly, so sign(margin) = sign(g - lhs) away from round-off
    assert margin == pytest.approx((G - lhs) / G, abs=1e-12 * (1.0 + abs(lhs) / G))


def test_v_lateral_acceleration_swings_it_sideways_and_every_tension_grows() -> None:
    # Across its plane a V is a plain pendulum: a lateral acceleration cannot be balanced at rest, so the V
    # swings about its anchor line until its plane holds the apparent gravity (g, ydd): each tension
    # m sqrt(g^2 + ydd^2) / (2 cos alpha), the margin sqrt(g^2 + ydd^2) / g.
    geo = two_string(20.0, 1.0)
    for ydd in (1e-3, 0.5, -2.0, 9.81):
        rep = margin_report(geo, 1.3, accel(0.0, ydd))
        assert rep.swung and rep.balanced
        g_a = math.hypot(G, ydd)
        assert rep.margin == pytest.approx(g_a / G, rel=1e-13)
        assert rep.tensions_n == pytest.approx([1.3 * g_a / (2 * math.cos(math.radians(20.0)))] * 2, rel=1e-13)
        np.testing.assert_allclose(rep.residual_n, [0.0, 0.0, 0.0], atol=1e-13)


def test_a_swung_v_keeps_the_in_plane_margin_of_eq_2_63_with_the_swung_gravity() -> None:
    # In the swung plane the V is loaded by the along-axis part xdd and the across part g' = sqrt(g^2 + ydd^2):
    # margin g' / g - |xdd| / (g tan alpha) (eq. 2.63 with g'), negative past it (a string would push).
    geo, a = two_string(20.0, 1.0), math.tan(math.radians(20.0))
    for xdd, ydd in ((3.0 * G * a, 0.1), (0.5 * G * a, 4.0), (-1.0, 2.0)):
        rep = margin_report(geo, 1.0, accel(xdd, ydd))
        assert rep.swung
        assert rep.margin == pytest.approx(math.hypot(G, ydd) / G - abs(xdd) / (G * a), rel=1e-12)
        assert rep.limiting_string == ('s2' if xdd > 0 else 's1')


def test_a_swing_of_more_than_90_deg_is_not_taken_the_rest_stays_unbalanced() -> None:
    # the support falling faster than g with a lateral part: the apparent gravity points above the horizontal,
    # the V would swing over the top (its strings go slack on the way): the unbalanced rest's margin stands
    geo = two_string(20.0, 1.0)
    rep = margin_report(geo, 1.0, accel(0.0, 2.0, -G - 1.0))
    assert not rep.swung and not rep.balanced and rep.margin < 0.0


def test_single_string_pendulum_horizontal_acceleration_swings_it() -> None:
    # One string: any horizontal acceleration swings it into the apparent gravity: T = m |g_a|.
    geo = custom(['s'], [[0.1, -0.2, 0.3]], [2.0])
    m = 0.7
    rep = margin_report(geo, m, accel(0.0, 0.0, 2.0))   # vertical only: balanced, T = m (g + a)
    assert rep.balanced and not rep.swung and rep.tensions_n[0] == pytest.approx(m * (G + 2.0), rel=1e-14)
    assert rep.margin == pytest.approx((G + 2.0) / G, rel=1e-14)
    rep = margin_report(geo, m, accel(3.0, 4.0, 0.0))
    assert rep.swung and rep.tensions_n[0] == pytest.approx(m * math.sqrt(G * G + 25.0), rel=1e-14)
    assert rep.margin == pytest.approx(math.sqrt(G * G + 25.0) / G, rel=1e-13)
    rep = margin_report(geo, m, accel(0.0, 0.0, -G - 1.0))  # support falls faster than g
    assert rep.balanced and rep.margin == pytest.approx(-1.0 / G, rel=1e-12)


def eq_3_9(m: float, H: float, lf: float, ls: float, X: float, Y: float, Z: float) -> list[float]:
    # thesis eq. (3.9), strings numbered as in Fig. 109
    # (s1 front-right, s2 rear-right, s3 rear-left, s4 front-left)
    ell = math.sqrt(H * H + (lf / 2) ** 2 + (ls / 2) ** 2)
    v, x, z = (Y + G) / H, 2 * X / ls, 2 * Z / lf
    return [m / 4 * (v + x + z) * ell, m / 4 * (v - x + z) * ell,
            m / 4 * (v - x - z) * ell, m / 4 * (v + x - z) * ell]


@pytest.mark.parametrize(('H', 'lf', 'ls'), [(2.0, 2.0, 1.0), (1.0, 0.2, 2.0), (3.0, 5.0, 5.0)])
@pytest.mark.parametrize(('X', 'Y', 'Z'),
                         [(0.0, 0.0, 0.0), (2.0, 0.0, 4.0), (-3.0, 2.0, 1.0), (5.0, -4.0, -6.0)])
def test_four_string_tensions_match_eq_3_9(H: float, lf: float, ls: float,
                                           X: float, Y: float, Z: float) -> None:
    m = 1.3
    t, residual = quasi_static_solution(four_string(H, lf, ls), m, accel(X, -Z, Y))
    expected = eq_3_9(m, H, lf, ls, X, Y, Z)
    scale = max(abs(e) for e in expected) + m * G
    np.testing.assert_allclose(t, expected, rtol=0, atol=1e-14 * scale)
    assert np.linalg.norm(residual) <= 1e-13 * scale


def test_thesis_ramp_string_3_slackens_first_at_0_613125_s() -> None:
    # Thesis Sec. III.A.2: m = 1, Lfront = 2, Lside = 1, H = 2, X'' = 2t, Z'' = 4t (ydd = -4t).
    # eq. (3.9): T3 = m/4 (g/H - 4t - 4t) l = 0 at t = g / 16 = 0.613125 s.
    geo = four_string(2.0, 2.0, 1.0)
    t_zero = 0.613125
    t3 = quasi_static_tensions(geo, 1.0, accel(2 * t_zero, -4 * t_zero))[geo.index('s3')]
    assert abs(t3) <= 1e-14 * 1.0 * G
    for t_s in np.linspace(0.0, t_zero, 50)[1:-1]:  # at t = 0 all four tie
        rep = margin_report(geo, 1.0, accel(2 * t_s, -4 * t_s))
        assert rep.margin > 0.0 and rep.limiting_string == 's3'
        assert rep.margin == pytest.approx(1.0 - t_s / t_zero, abs=1e-13)
    rep = margin_report(geo, 1.0, accel(2 * 0.62, -4 * 0.62))
    assert rep.margin < 0.0 and rep.limiting_string == 's3'
    assert min(rep.tensions_n) == rep.tension('s3')   # s3 goes first; the others still pull


def test_margin_uses_the_rotating_frame_terms_at_the_rest_point() -> None:
    # Spinning about the vertical axis through the anchors' centre: the rest point lies on the
    # axis, so the centripetal term vanishes there and the margin stays 1.
    geo = four_string(2.0, 2.0, 1.0)
    spin = SupportState(angular_velocity_rps=(0.0, 0.0, 3.0))
    assert stability_margin(geo, 1.0, spin) == pytest.approx(1.0, abs=1e-14)
    # Angular acceleration about y with the load 2 m below: f_app = -dw x x0 = -(0.5,0,0) x ... ;
    # dw x x0 = (0, 0.5, 0) x (0, 0, -2) = (-1, 0, 0), so f_app.x = +1: like X'' = -1.
    tilt = SupportState(angular_accel_rps2=(0.0, 0.5, 0.0))
    np.testing.assert_allclose(quasi_static_tensions(geo, 1.0, tilt),
                               eq_3_9(1.0, 2.0, 2.0, 1.0, -1.0, 0.0, 0.0), atol=1e-13)


def test_pitched_support_loads_the_v_like_a_forward_acceleration() -> None:
    # Pitch theta tilts gravity into the frame's x: g_x = g sin(theta) acts like X'' = -g sin(theta),
    # and the level-equivalent vertical is g cos(theta): margin = cos - sin / tan(alpha).
    alpha, pitch = 30.0, math.radians(4.0)
    st_ = SupportState(gravity_mps2=gravity_in_frame(0.0, pitch, G))
    margin = stability_margin(two_string(alpha, 1.0), 1.0, st_)
    expected = math.cos(pitch) - math.sin(pitch) / math.tan(math.radians(alpha))
    assert margin == pytest.approx(expected, abs=1e-13)


def test_strings_slack_at_rest_carry_nothing_and_do_not_limit() -> None:
    # A vertical string plus a long one that does not reach the rest point.
    geo = custom(['main', 'loose'], [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], [1.0, 3.0])
    assert taut_at_rest(geo) == ('main',)
    rep = margin_report(geo, 1.0, accel(0.0, 0.0, 1.0))
    assert rep.tension('loose') == 0.0 and rep.static_tensions_n[1] == 0.0
    assert rep.limiting_string == 'main'


def test_bad_mass_is_a_config_error() -> None:
    geo = two_string(10.0, 1.0)
    for m in (0.0, -1.0, math.nan, math.inf):
        with pytest.raises(ConfigError, match='mass_kg'):
            stability_margin(geo, m, SupportState())
    with pytest.raises(ConfigError, match='gravity_mps2'):
        static_tensions(geo, 1.0, 0.0)


def test_statics_imports_no_middleware() -> None:
    code = ('import sys, multistring_sim.physics.statics; '
            'print(any(m in sys.modules for m in ("rclpy", "cyclonedds")))')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == 'False'


def test_after_s3_slackens_three_strings_hold_the_load_in_the_ramp_case() -> None:
    # Past t = 0.613125 s eq. (3.9) would make T3 negative; pull-only statics set T3 = 0 and the
    # other three strings alone balance F (unique: three independent directions).
    from multistring_sim.physics.statics import holding_tensions, required_string_force_n
    geo = four_string(2.0, 2.0, 1.0)
    state = accel(2 * 0.7, -4 * 0.7)
    t, residual = holding_tensions(geo, 1.0, state)
    assert t[geo.index('s3')] == 0.0 and float(t.min()) >= 0.0
    F = required_string_force_n(geo, 1.0, state)
    idx = [geo.index(n) for n in ('s1', 's2', 's4')]
    U = np.array([np.subtract(geo.strings[i].anchor_m, geo.rest_point_m) / geo.strings[i].rest_length_m
                  for i in idx]).T
    np.testing.assert_allclose(t[idx], np.linalg.solve(U, F), rtol=1e-12)
    assert np.linalg.norm(residual) <= 1e-12 * G
    # before the slack point it is eq. (3.9) itself
    t_before, _ = holding_tensions(geo, 1.0, accel(2 * 0.3, -4 * 0.3))
    np.testing.assert_allclose(t_before, eq_3_9(1.0, 2.0, 2.0, 1.0, 0.6, 0.0, 1.2), rtol=1e-13)


def test_holding_tensions_leave_a_residual_when_nothing_can_hold_the_load() -> None:
    from multistring_sim.physics.statics import holding_tensions
    geo, a = two_string(20.0, 1.0), math.tan(math.radians(20.0))
    t, residual = holding_tensions(geo, 1.0, accel(2.0 * G * a))   # past eq. 2.63: s2 would push
    assert float(t.min()) >= 0.0 and np.linalg.norm(residual) > 0.1 * G
