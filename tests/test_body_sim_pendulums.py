"""Issue 14 item 5's pendulums through NetworkSimulation (the simulation the node and ``simulate`` run),
against closed forms computed here:

(b) the string-plus-body double pendulum: both small-oscillation frequencies from det(K - w^2 M) = 0,
    M = [[m L^2, m L d], [m L d, m d^2 + I]], K = diag(m g L, m g d), to 1e-4 at 0.5 deg (each normal
    mode excited alone);
(c) the bifilar T = 2 pi sqrt(I_z L / (m g (d/2)^2)) and the trifilar T = 2 pi sqrt(I_z L / (m g R^2))
    to 1e-4 at 0.5 deg, and the amplitude dependence: the exact period at 0.5, 10 and 30 deg by
    quadrature of the one-degree-of-freedom energy (written here).

Measurement.  The periods come from the zero crossings of a coordinate sampled from snapshots every
T / SAMPLES_PER_PERIOD, located on the cubic spline through the samples.  At a crossing a sinusoid has
no curvature, so the spline puts the root within ~1e-10 of a period (measured on sampled
cosines at several phases below: 1e-11 - 8e-11), far below the closed forms' 1e-4 and below the 1e-8
at which the runs are compared with the quadrature (measured: 3e-11 - 3e-10).  The
network integrates at rtol = atol = 1e-12 (its default)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.interpolate import CubicSpline
from scipy.linalg import eigh

from multistring_sim.physics.body import BodySpec, LiftingPoint
from multistring_sim.physics.kinematics import FixedSupport
from multistring_sim.physics.network import NetworkSimulation
from tests.test_body_sim_exact import G, body_scenario, box_inertia, point_of, rotation_of

#: samples a period, not a whole number: the samples fall at a different phase at every crossing, so the
#: spline's errors do not cancel by construction between the first and the last crossing
SAMPLES_PER_PERIOD = 100.618


def crossings(times: np.ndarray, values: np.ndarray) -> np.ndarray:
    """The zero crossings of the sampled signal, located on its cubic spline."""
    roots = CubicSpline(times, values).roots(extrapolate=False)
    return np.unique(np.round(roots, 13))


def period_from_crossings(t: np.ndarray) -> float:
    """Two crossings a period: T = 2 (t_last - t_first) / (n - 1)."""
    return 2.0 * float(t[-1] - t[0]) / (len(t) - 1)


def sampled(sim: NetworkSimulation, t_end: float, dt: float, signal) -> tuple[np.ndarray, np.ndarray]:
    times = np.arange(0.0, t_end + 0.5 * dt, dt)
    vals = [signal(sim.snapshot() if k == 0 else sim.advance_to(t)) for k, t in enumerate(times)]
    return times, np.array(vals)


@pytest.mark.parametrize('phase', [0.0, 0.3, 1.1, 2.0])
def test_the_period_measurement_is_good_to_1e_9_on_a_sampled_cosine(phase):
    # the method alone: a cosine of period T sampled SAMPLES_PER_PERIOD times a period
    T = 1.9789837
    dt = T / SAMPLES_PER_PERIOD
    times = np.arange(0.0, 4.3 * T, dt)
    t = crossings(times, 0.0087 * np.cos(2 * math.pi * times / T + phase))
    assert len(t) >= 8
    assert period_from_crossings(t) == pytest.approx(T, rel=1e-9)


# ------------------------------------------------------------------------------ (b) double pendulum

#: a 2 t boat-sized box (4 x 1.8 x 1.2 m) on a 3 m string tied 1 m above its CoG, swinging in x-z
M_KG, L_M, D_M, DIMS = 2000.0, 3.0, 1.0, (4.0, 1.8, 1.2)


def _modes():
    i_yy = box_inertia(M_KG, *DIMS)[1][1]
    M = np.array([[M_KG * L_M ** 2, M_KG * L_M * D_M], [M_KG * L_M * D_M, M_KG * D_M ** 2 + i_yy]])
    K = np.diag([M_KG * G * L_M, M_KG * G * D_M])
    w2, vecs = eigh(K, M)   # det(K - w^2 M) = 0; vecs M-orthonormal
    return np.sqrt(w2), vecs, M


def _double_pendulum(mode: int, amplitude_deg: float) -> tuple[float, float, float]:
    """Started at rest in normal mode e_k, its largest angle ``amplitude_deg``; angles: theta1 of the
    string from the vertical, theta2 of the line from the lifting point to the CoG (the body turned by
    -theta2 about y).  Returns (the measured angular frequency from the zero crossings of the mode's own
    coordinate e_k^T M theta, the closed form's, the other mode's largest coordinate / this one's)."""
    w, vecs, M = _modes()
    e = vecs[:, mode]
    th = e * math.radians(amplitude_deg) / np.abs(e).max()
    p = L_M * np.array([math.sin(th[0]), 0.0, -math.cos(th[0])])
    beta = -th[1]
    cog = p - D_M * np.array([math.sin(beta), 0.0, math.cos(beta)])
    spec = BodySpec(M_KG, box_inertia(M_KG, *DIMS), (0.0, 0.0, 0.0), (LiftingPoint('top', (0.0, 0.0, D_M)),))
    scen = body_scenario(spec, [('s', (0.0, 0.0, 0.0), L_M, 'top')], cog,
                         (math.cos(beta / 2), 0.0, math.sin(beta / 2), 0.0))
    sim = NetworkSimulation(scen, FixedSupport(G))
    other = vecs[:, 1 - mode]
    samples: list[np.ndarray] = []

    def modal(snap):
        assert all(s.taut for s in snap.strings)
        (b,) = snap.bodies
        lp = point_of(b, (0.0, 0.0, D_M), (0.0, 0.0, 0.0))
        down = np.asarray(b.position_m) - lp
        a = np.array([math.atan2(lp[0], -lp[2]), math.atan2(down[0], -down[2])])
        samples.append(a)
        return float(e @ M @ a)
    period = 2 * math.pi / w[mode]
    times, vals = sampled(sim, 4.3 * period, period / SAMPLES_PER_PERIOD, modal)
    t = crossings(times, vals)
    assert len(t) >= 8
    purity = max(abs(float(other @ M @ a)) for a in samples) / abs(float(e @ M @ th))
    return 2 * math.pi / period_from_crossings(t), float(w[mode]), purity


@pytest.mark.parametrize('mode', [0, 1])
def test_string_plus_body_double_pendulum_frequencies_are_the_roots_of_det_k_minus_w2_m(mode):
    w_measured, w_exact, purity = _double_pendulum(mode, 0.5)
    assert w_measured == pytest.approx(w_exact, rel=1e-4)
    # a pure mode stays pure: the other mode's coordinate stays at the amplitude's second order
    assert purity < 1e-4


def test_double_pendulum_departs_from_the_closed_form_as_the_amplitude_squared():
    # w(A) = w0 (1 + c A^2 + O(A^4)): the runs at 0.5 and 0.25 deg extrapolate (Richardson) to the
    # closed-form w0 with the O(A^4) remainder, (c A^2)^2 < 1e-8 here: what is left at 0.5 deg (3e-6,
    # 4e-5) is the amplitude's, not the simulation's
    for mode in (0, 1):
        w1, w0, _ = _double_pendulum(mode, 0.5)
        w2, _, _ = _double_pendulum(mode, 0.25)
        assert (4.0 * w2 - w1) / 3.0 == pytest.approx(w0, rel=1e-8)
        assert w1 < w2 < w0  # softening


# ------------------------------------------------------------------------------ (c) bifilar, trifilar

def exact_torsion_period(I: float, m: float, L: float, rho: float, A: float) -> float:
    """The symmetric n-filar torsion pendulum's period at amplitude A (vertical strings of length L at
    radius rho about the axis through the CoG): a twist psi moves each lifting point along a chord
    c sin(psi/2) (c = 2 rho), so the body rises by z(psi) = L - sqrt(L^2 - c^2 sin^2(psi/2)); its energy
    (I + m z'(psi)^2) psi'^2 / 2 + m g z(psi) = m g z(A) gives T = 4 int_0^A dpsi / psi', here with
    psi = A sin(s) (no endpoint singularity) and z(A) - z(psi) written without cancellation."""
    c = 2.0 * rho

    def root(psi):
        return math.sqrt(L * L - (c * math.sin(psi / 2)) ** 2)

    def integrand(s):
        psi = A * math.sin(s)
        dz = c * c * math.sin(psi / 2) * math.cos(psi / 2) / (2.0 * root(psi))   # z'(psi)
        half_gap = A * math.cos(s) ** 2 / (1.0 + math.sin(s)) / 2.0                # (A - psi) / 2
        rise = c * c * math.sin((A + psi) / 2) * math.sin(half_gap) / (root(psi) + root(A))
        return math.sqrt((I + m * dz * dz) / (2.0 * m * G * rise)) * A * math.cos(s)

    val, _ = quad(integrand, 0.0, math.pi / 2, epsabs=0.0, epsrel=1e-13, limit=200)
    return 4.0 * val


def _suspension(case: str):
    """(spec, strings, L, rho, I_z, h): the body, its strings from anchors right above its lifting points,
    their length, the lifting points' radius, the moment about the vertical (computed here) and the
    lifting points' height above the CoG."""
    if case == 'bifilar':   # a box 1 x 0.3 x 0.2 m of 20 kg, strings of 1.5 m at +-d/2 = +-0.4 m
        m, L, d, h = 20.0, 1.5, 0.8, 0.1
        pts = {'left': (d / 2, 0.0, h), 'right': (-d / 2, 0.0, h)}
        inertia = box_inertia(m, 1.0, 0.3, 0.2)
        i_z, rho = inertia[2][2], d / 2
    else:                   # a cylinder r 0.6 m, 0.3 m long (axis z) of 30 kg, strings of 1.2 m at R = 0.5 m
        m, L, R, h, r = 30.0, 1.2, 0.5, 0.15, 0.6
        pts = {f's{k}': (R * math.cos(math.radians(90 + 120 * k)), R * math.sin(math.radians(90 + 120 * k)), h)
               for k in range(3)}
        across = m * (3 * r * r + 0.3 ** 2) / 12.0
        inertia = ((across, 0.0, 0.0), (0.0, across, 0.0), (0.0, 0.0, m * r * r / 2))
        i_z, rho = inertia[2][2], R
    spec = BodySpec(m, inertia, (0.0, 0.0, 0.0), tuple(LiftingPoint(k, p) for k, p in pts.items()))
    strings = [(k, (p[0], p[1], 0.0), L, k) for k, p in pts.items()]
    return spec, strings, L, rho, i_z, h


def _torsion_period(case: str, amplitude_deg: float, periods: int = 3) -> tuple[float, float, float]:
    """(the measured period at the amplitude, the small-angle closed form, the exact period)."""
    spec, strings, L, rho, i_z, h = _suspension(case)
    A = math.radians(amplitude_deg)
    z_lift = -math.sqrt(L * L - (2 * rho * math.sin(A / 2)) ** 2)   # every string at full length, twisted by A
    scen = body_scenario(spec, strings, (0.0, 0.0, z_lift - h), (math.cos(A / 2), 0.0, 0.0, math.sin(A / 2)))
    sim = NetworkSimulation(scen, FixedSupport(G))
    small = 2 * math.pi * math.sqrt(i_z * L / (spec.mass_kg * G * rho * rho))
    exact = exact_torsion_period(i_z, spec.mass_kg, L, rho, A)

    def twist(snap):
        assert all(s.taut for s in snap.strings)
        (b,) = snap.bodies
        x_axis = rotation_of(b).apply([1.0, 0.0, 0.0])
        return math.atan2(x_axis[1], x_axis[0])
    times, vals = sampled(sim, (periods + 0.3) * small, small / SAMPLES_PER_PERIOD, twist)
    assert np.abs(vals).max() == pytest.approx(A, rel=1e-5)
    t = crossings(times, vals)
    assert len(t) >= 2 * periods
    return period_from_crossings(t), small, exact


@pytest.mark.parametrize('case', ['bifilar', 'trifilar'])
def test_torsional_period_at_half_a_degree_is_the_small_angle_formula(case):
    period, small, exact = _torsion_period(case, 0.5)
    assert period == pytest.approx(small, rel=1e-4)
    assert period == pytest.approx(exact, rel=1e-8)   # the measurement's accuracy (module doc)


@pytest.mark.parametrize('case', ['bifilar', 'trifilar'])
@pytest.mark.parametrize('amplitude_deg', [10.0, 30.0])
def test_torsional_period_grows_with_the_amplitude_as_the_quadrature_of_the_energy(case, amplitude_deg):
    period, small, exact = _torsion_period(case, amplitude_deg, periods=2)
    assert period == pytest.approx(exact, rel=1e-8)
    # the amplitude's effect, far above the measurement's: (T / T0 - 1) ~ A^2 / 16 (0.2 % at 10 deg)
    assert period / small - 1.0 > 0.5 * math.radians(amplitude_deg) ** 2 / 16
