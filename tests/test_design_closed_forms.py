"""Each closed form of analysis/closed_forms.py against an independent evaluation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq, minimize_scalar

from multistring_sim.analysis import closed_forms as cf
from multistring_sim.errors import ConfigError, DesignInfeasibleError
from multistring_sim.physics.geometry import two_string
from multistring_sim.physics.kinematics import SupportState
from multistring_sim.physics.statics import quasi_static_tensions, static_tensions

G = 9.81
ALPHAS = [math.pi / 6, math.pi / 12, math.pi / 18, math.pi / 36, math.pi / 90, math.pi / 180]  # Figs 28-31
THETA0S = [math.pi / 6, math.pi / 10, math.pi / 20, math.pi / 30]


@pytest.mark.parametrize('alpha', ALPHAS)
@pytest.mark.parametrize('amp', THETA0S)
def test_eq_2_27_is_four_times_the_first_zero_of_eq_2_23(alpha: float, amp: float) -> None:
    ell = 1.0 / math.cos(alpha)
    w0 = math.sqrt(G / ell * math.cos(alpha))

    def theta(t: float) -> float:  # eq. (2.23)
        return -math.tan(alpha) + (amp + math.tan(alpha)) * math.cos(w0 * t)

    t1 = brentq(theta, 0.0, math.pi / w0, xtol=1e-15, rtol=4 * np.finfo(float).eps)
    assert cf.piecewise_linear_period_s(alpha, amp, ell, G) == pytest.approx(4 * t1, rel=1e-13)


@pytest.mark.parametrize(('alpha', 'amp'), [(math.pi / 6, math.pi / 6), (math.pi / 36, math.pi / 20),
                                            (math.pi / 180, math.pi / 30)])
def test_eq_2_27_is_the_period_of_the_integrated_piecewise_linear_model(alpha: float, amp: float) -> None:
    # theta'' + w0^2 theta + P sign(theta) = 0 (eq. 2.29), integrated across its switches by events.
    ell = 1.3
    w0sq, P = G / ell * math.cos(alpha), G / ell * math.sin(alpha)
    t, y, side, crossings = 0.0, np.array([amp, 0.0]), 1.0, []
    while len(crossings) < 4:
        def zero(_t: float, q: np.ndarray) -> float:
            return float(q[0])
        zero.terminal = True  # type: ignore[attr-defined]
        zero.direction = -side  # type: ignore[attr-defined]  # leaving this side, not the start point
        sol = solve_ivp(lambda _t, q, s=side: [q[1], -w0sq * q[0] - P * s], (t, t + 100.0), y,
                        events=zero, rtol=1e-12, atol=1e-14, method='DOP853')
        t = float(sol.t_events[0][0])
        y = np.array([0.0, sol.y_events[0][0][1]])
        crossings.append(t)
        side = -side
    # the 4th zero crossing (counting from release) is at 7/4 of a period; the 2nd at 3/4
    period = crossings[3] - crossings[1]
    # DOP853 at rtol 1e-12 locates the crossings to ~1e-12 relative over two periods
    assert cf.piecewise_linear_period_s(alpha, amp, ell, G) == pytest.approx(period, rel=1e-10)


def test_scpa_matches_its_averaging_integral() -> None:
    # eq. (2.30)-(2.31): psi' = (1 / (2 pi a w0)) int_0^{2 pi} P sign(a sin u) sin u du; omega = w0 + psi'
    for alpha in ALPHAS:
        for amp in THETA0S:
            ell = 2.0
            w0, P = cf.omega0_rps(alpha, ell), cf.pseudo_forcing_rps2(alpha, ell)
            def f(u: float, amp: float = amp, P: float = P) -> float:
                return P * math.copysign(1.0, amp * math.sin(u)) * math.sin(u)
            # the integrand has a kink at pi: integrate each half
            integral = (quad(f, 0, math.pi, epsabs=0, epsrel=1e-13)[0]
                        + quad(f, math.pi, 2 * math.pi, epsabs=0, epsrel=1e-13)[0])
            omega = w0 + integral / (2 * math.pi * amp * w0)
            assert cf.scpa_omega_rps(alpha, amp, ell) == pytest.approx(omega, rel=1e-13)


def test_scpa_agrees_with_eq_2_27_to_second_order_in_tan_alpha_over_amplitude() -> None:
    # eps = tan(alpha) / A.  Exact: T w0 / 4 = pi/2 - eps + eps^2 + O(eps^3); SCPA: pi/2 - eps + 2 eps^2/pi.
    # So (T_scpa - T_exact) / T_exact -> (2/pi)(2/pi - 1) eps^2.
    c2 = (2 / math.pi) * (2 / math.pi - 1)
    for eps in (1e-2, 3e-3, 1e-3):
        alpha = math.atan(eps * 0.5)
        rel = cf.scpa_period_s(alpha, 0.5, 1.0) / cf.piecewise_linear_period_s(alpha, 0.5, 1.0) - 1.0
        assert rel / eps ** 2 == pytest.approx(c2, rel=3 * eps)  # next term is O(eps^3)


@pytest.mark.parametrize('alpha', ALPHAS)
@pytest.mark.parametrize('amp', THETA0S + [1e-4])
def test_energy_factor_equals_its_work_integrals(alpha: float, amp: float) -> None:
    # eq. (2.38): F = int_0^A sin(alpha + t) dt / int_0^A sin(t) dt
    num = quad(lambda t: math.sin(alpha + t), 0, amp, epsabs=0, epsrel=1e-13)[0]
    den = quad(math.sin, 0, amp, epsabs=0, epsrel=1e-13)[0]
    assert cf.energy_factor(alpha, amp) == pytest.approx(num / den, rel=1e-12)
    assert cf.energy_omega_rps(alpha, amp, 1.5) == pytest.approx(math.sqrt(num / den * G / 1.5), rel=1e-12)


@pytest.mark.parametrize('alpha', [math.pi / 6, math.pi / 18, math.pi / 180])
@pytest.mark.parametrize('amp', [math.pi / 6, math.pi / 30, 1.2])
def test_nonlinear_v_period_equals_quadrature_of_its_energy_integral(alpha: float, amp: float) -> None:
    # quarter period = int_0^A dtheta / sqrt(2 g / l (cos(alpha + theta) - cos(alpha + A)));
    # substitute theta = A - u^2 to remove the endpoint singularity.
    ell = 0.7

    def integrand(u: float) -> float:
        th = amp - u * u
        return 2 * u / math.sqrt(2 * G / ell * (math.cos(alpha + th) - math.cos(alpha + amp)))

    quarter = quad(integrand, 1e-300, math.sqrt(amp), epsabs=0, epsrel=1e-13, limit=200)[0]
    assert cf.nonlinear_period_s(alpha, amp, ell) == pytest.approx(4 * quarter, rel=1e-11)


def test_pendulum_period_is_the_elliptic_period() -> None:
    # K(sin^2(45 deg)) = K(m = 0.5) = 1.8540746773013719 (DLMF 19.6 / A&S table 17.1)
    expected = 4 * math.sqrt(1 / G) * 1.8540746773013719
    assert cf.pendulum_period_s(math.pi / 2, 1.0, G) == pytest.approx(expected, rel=1e-15)
    small = cf.simple_pendulum_small_period_s(2.0, G)
    assert cf.pendulum_period_s(1e-6, 2.0, G) == pytest.approx(small, rel=1e-12)


def test_static_tension_equals_statics_module() -> None:
    # eq. (2.42) against the minimum-norm statics of physics/statics.py
    for deg in (5.0, 30.0, 60.0):
        expected = static_tensions(two_string(deg, 1.0), 2.0, G)
        assert cf.static_tension_n(2.0, math.radians(deg)) == pytest.approx(expected[0], rel=1e-14)
    assert cf.pendulum_static_tension_n(2.0) == 2.0 * G


@pytest.mark.parametrize(('xdd', 'zdd'), [(0.0, 0.0), (3.0, -2.0), (-5.0, 4.0)])
def test_driven_equilibrium_tensions_equal_statics_module(xdd: float, zdd: float) -> None:
    alpha = math.radians(25.0)
    t = quasi_static_tensions(two_string(25.0, 1.0), 1.5, SupportState(linear_accel_mps2=(xdd, 0.0, zdd)))
    np.testing.assert_allclose(cf.driven_equilibrium_tensions_n(1.5, alpha, xdd, zdd), t,
                               rtol=1e-13, atol=1e-13)


def _radial_tension(m: float, alpha: float, ell: float, theta: float, w: float, xdd: float, zdd: float,
                    string: str) -> float:
    # Newton in the support frame, vector form: T u = m (a - f_app), a the load's acceleration on
    # its circle computed by central differences of position along theta(t) = theta + w t.
    half = ell * math.sin(alpha)
    anchor = np.array([half, 0.0, 0.0]) if string == 's1' else np.array([-half, 0.0, 0.0])
    side = -1.0 if string == 's1' else 1.0   # s1 holds the load when it has moved back (-x)

    def pos(t: float) -> np.ndarray:
        # inclination of the taut string from the vertical; smooth in t (the string stays taut)
        beta = alpha + (theta + w * t) if string == 's2' else alpha - (theta + w * t)
        return anchor + ell * np.array([side * math.sin(beta), 0.0, -math.cos(beta)])

    h = 1e-4
    acc = (pos(h) - 2 * pos(0.0) + pos(-h)) / (h * h)
    f_app = np.array([-xdd, 0.0, -G - zdd])
    u = (anchor - pos(0.0)) / ell
    return float(m * (acc - f_app) @ u)


@pytest.mark.parametrize('string', ['s1', 's2'])
@pytest.mark.parametrize(('theta', 'w', 'xdd', 'zdd'), [(0.1, 0.5, 2.0, 1.0), (0.3, -1.2, -3.0, -2.0),
                                                        (0.0, 2.0, 5.0, 0.0)])
def test_eq_2_61_equals_newton_along_the_taut_string(string: str, theta: float, w: float, xdd: float,
                                                     zdd: float) -> None:
    m, alpha, ell = 1.2, math.radians(20.0), 1.4
    th = -theta if string == 's1' else theta   # s1 carries the load on the back side
    expected = _radial_tension(m, alpha, ell, th, w, xdd, zdd, string)
    got = cf.driven_swing_tension_n(m, alpha, ell, th, w, xdd, zdd, string)
    # central differences: error ~ h^2 |x''''| / 12 ~ 1e-8 relative
    assert got == pytest.approx(expected, rel=1e-6)


def test_eq_2_61_at_rest_on_the_limit_of_eq_2_63_equals_eq_2_62() -> None:
    # At X'' = (g + Y'') tan(alpha) the rear string is exactly slack and both forms give
    # m (g + Y'') / cos(alpha).
    m, alpha, zdd = 1.0, math.radians(35.0), -1.5
    x_lim = cf.stability_limit_xdd_mps2(alpha, zdd)
    t1, t2 = cf.driven_equilibrium_tensions_n(m, alpha, x_lim, zdd)
    assert t2 == pytest.approx(0.0, abs=1e-14)
    t_swing = cf.driven_swing_tension_n(m, alpha, 1.0, 0.0, 0.0, x_lim, zdd, 's1')
    assert t_swing == pytest.approx(t1, rel=1e-14)


def test_swing_tension_equals_eq_2_43_along_an_integrated_swing() -> None:
    # Integrate theta'' = -(g/l) sin(alpha + theta) from A down to 0 and evaluate eq. (2.43) directly.
    m, alpha, amp, ell = 1.0, math.pi / 18, math.pi / 10, 1.0
    sol = solve_ivp(lambda _t, q: [q[1], -G / ell * math.sin(alpha + q[0])], (0.0, 0.5), [amp, 0.0],
                    dense_output=True, rtol=1e-12, atol=1e-14, method='DOP853')
    for t in np.linspace(0.0, 0.3, 7):
        th, w = sol.sol(t)
        if th < 0:
            break
        direct = m * w * w * ell + abs(m * G * math.cos(alpha + th))   # eq. (2.43)
        assert cf.swing_tension_n(m, alpha, amp, th) == pytest.approx(direct, rel=1e-9)
    t_max, t_min = cf.swing_tension_extremes_n(m, alpha, amp)
    assert t_min == pytest.approx(m * G * math.cos(alpha + amp), rel=1e-15)
    assert t_max == pytest.approx(m * G * (3 * math.cos(alpha) - 2 * math.cos(alpha + amp)), rel=1e-15)
    t_pend = cf.pendulum_swing_tension_n(m, amp, 0.0)
    assert t_pend == pytest.approx(m * G * (3 - 2 * math.cos(amp)), rel=1e-15)


def test_max_tension_is_the_worst_envelope_corner_of_eq_2_62() -> None:
    m, alpha, xmax, zmax = 2.0, math.radians(40.0), 4.0, 3.0
    corners = [max(cf.driven_equilibrium_tensions_n(m, alpha, x, z))
               for x in (-xmax, xmax) for z in (-1.0, zmax)]
    assert cf.max_tension_n(m, alpha, xmax, zmax) == pytest.approx(max(corners), rel=1e-14)


@pytest.mark.parametrize(('x', 'z'), [(G, G), (0.3 * G, 0.0), (2 * G, -0.5 * G)])
def test_unconstrained_optimum_minimises_eq_2_64(x: float, z: float) -> None:
    res = minimize_scalar(lambda a: cf.max_tension_n(1.0, a, x, z), bounds=(1e-3, math.pi / 2 - 1e-3),
                          method='bounded', options={'xatol': 1e-12})
    # the minimum is quadratic: xatol 1e-12 on alpha is well inside 1e-8
    assert cf.unconstrained_optimal_alpha_rad(x, z) == pytest.approx(res.x, abs=1e-8)


def test_thesis_optimal_alpha_38_44_deg_for_xdd_ydd_g() -> None:
    assert math.degrees(cf.unconstrained_optimal_alpha_rad(G, G)) == pytest.approx(38.44, abs=0.005)


def test_stability_limit_refuses_a_lifted_load() -> None:
    with pytest.raises(DesignInfeasibleError, match='by more than 1'):
        cf.stability_limit_xdd_mps2(0.5, -G - 1.0)


def test_bad_angles_are_config_errors() -> None:
    for a in (0.0, math.pi / 2, -0.1, math.nan):
        with pytest.raises(ConfigError, match='alpha_rad'):
            cf.piecewise_linear_period_s(a, 0.1, 1.0)
    with pytest.raises(ConfigError, match='amplitude_rad'):
        cf.scpa_omega_rps(0.1, 0.0, 1.0)


@pytest.mark.parametrize('amp', THETA0S)
def test_alpha_of_largest_peak_tension_maximises_eq_2_43(amp: float) -> None:
    res = minimize_scalar(lambda a: -cf.swing_tension_extremes_n(1.0, a, amp)[0],
                          bounds=(1e-4, math.pi / 2 - amp - 1e-4), method='bounded', options={'xatol': 1e-12})
    # quadratic maximum: 1e-12 in alpha resolves it to ~1e-8
    assert cf.alpha_of_largest_swing_tension_rad(amp) == pytest.approx(res.x, abs=1e-7)
