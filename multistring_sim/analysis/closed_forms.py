"""Closed forms of the thesis for the V (two-string) pendulum, with their exact references.

Notation (thesis Sec. II.A): ``alpha`` the characteristic angle (rad), ``l`` the *string length*
(m; for the ``two_string`` preset ``l = drop / cos(alpha)``), ``theta`` the load's angle about the
taut string's anchor measured from the rest point (rad), ``A`` (= theta0) the amplitude, ``g``
gravity (m/s^2).  ``omega0^2 = g cos(alpha) / l`` and ``P = g sin(alpha) / l`` (eq. 2.24).

Free oscillation, lossless switch (|Va| = |Vb|, the thesis's Sec. II.A idealisation), alpha < 45 deg:

* ``piecewise_linear_period_s`` -- eq. (2.26)/(2.27), the exact period of the piecewise-linear
  model ``theta'' + omega0^2 theta + P sign(theta) = 0`` (eq. 2.29).
* ``scpa_omega_rps`` / ``scpa_period_s`` -- slowly changing phase and amplitude, eq. (2.33)-(2.35):
  first order in ``tan(alpha) / A``; poor when theta0 is not large against tan(alpha).
* ``energy_factor`` / ``energy_omega_rps`` -- the energy method, eq. (2.38), (2.41), with the
  integrals in closed form: F = (cos(alpha) - cos(alpha + A)) / (1 - cos(A)).
* ``nonlinear_period_s`` -- the exact period of the full nonlinear V (theta'' = -(g/l) sin(alpha +
  |theta|) sign(theta)) with the lossless switch: four times the time a simple pendulum of length
  ``l`` takes from inclination alpha to alpha + A, by incomplete elliptic integrals.  The
  reference the three approximations should be judged against (and what the simulator must give).

Tensions (Sec. II.B and II.D.2): ``static_tension_n`` (2.42), ``swing_tension_n`` (2.43, with the
speed from energy), ``pendulum_static_tension_n`` (2.45), ``pendulum_swing_tension_n`` (2.46),
``driven_equilibrium_tensions_n`` (2.62), ``driven_swing_tension_n`` (2.61), and the stability
limit and maximum tension of eq. (2.64).  Thesis axes: X'' is our ``xdd`` (forward), Y'' our ``zdd``
(up); s1 is the front string (anchor at +x), s2 the rear one.
"""

from __future__ import annotations

import math

from scipy.special import ellipk, ellipkinc

from ..errors import ConfigError, DesignInfeasibleError
from ..physics.kinematics import STANDARD_GRAVITY_MPS2

G = STANDARD_GRAVITY_MPS2


def _positive(key: str, value: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
            math.isfinite(value) and value > 0.0):
        raise ConfigError(key, value, 'a finite number > 0')
    return float(value)


def _finite(key: str, value: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(key, value, 'a finite number')
    return float(value)


def _alpha(alpha_rad: float) -> float:
    a = _finite('alpha_rad', alpha_rad)
    if not 0.0 < a < math.pi / 2:
        raise ConfigError('alpha_rad', alpha_rad, 'an angle in (0, pi/2) rad')
    return a


def omega0_rps(alpha_rad: float, length_m: float, g_mps2: float = G) -> float:
    """Pseudo-natural frequency omega0 = sqrt(g cos(alpha) / l), eq. (2.24)."""
    g, ell = _positive('g_mps2', g_mps2), _positive('length_m', length_m)
    return math.sqrt(g * math.cos(_alpha(alpha_rad)) / ell)


def pseudo_forcing_rps2(alpha_rad: float, length_m: float, g_mps2: float = G) -> float:
    """Pseudo-forcing amplitude P = g sin(alpha) / l, eq. (2.24)."""
    return _positive('g_mps2', g_mps2) * math.sin(_alpha(alpha_rad)) / _positive('length_m', length_m)


def simple_pendulum_small_period_s(length_m: float, g_mps2: float = G) -> float:
    """2 pi sqrt(l / g): the standard pendulum of the same string length, small amplitude."""
    return 2.0 * math.pi * math.sqrt(_positive('length_m', length_m) / _positive('g_mps2', g_mps2))


def piecewise_linear_period_s(alpha_rad: float, amplitude_rad: float, length_m: float,
                              g_mps2: float = G) -> float:
    """Eq. (2.27): T = 4 / omega0 * arccos(1 / (1 + A / tan(alpha))).

    Exact for the piecewise-linear model (2.29) released from rest at ``A``: the quarter period
    is when theta = -tan(alpha) + (A + tan(alpha)) cos(omega0 t) (eq. 2.23) first reaches 0.
    """
    a = _alpha(alpha_rad)
    amp = _positive('amplitude_rad', amplitude_rad)
    return 4.0 / omega0_rps(a, length_m, g_mps2) * math.acos(1.0 / (1.0 + amp / math.tan(a)))


def scpa_omega_rps(alpha_rad: float, amplitude_rad: float, length_m: float, g_mps2: float = G) -> float:
    """Eq. (2.35): omega = sqrt(g cos(alpha) / l) (1 + 2 tan(alpha) / (pi A))."""
    a = _alpha(alpha_rad)
    amp = _positive('amplitude_rad', amplitude_rad)
    return omega0_rps(a, length_m, g_mps2) * (1.0 + 2.0 * math.tan(a) / (math.pi * amp))


def scpa_period_s(alpha_rad: float, amplitude_rad: float, length_m: float, g_mps2: float = G) -> float:
    """Eq. (2.33): T = 2 pi / omega_SCPA."""
    return 2.0 * math.pi / scpa_omega_rps(alpha_rad, amplitude_rad, length_m, g_mps2)


def energy_factor(alpha_rad: float, amplitude_rad: float) -> float:
    """Eq. (2.38) in closed form: F = (cos(alpha) - cos(alpha + A)) / (1 - cos(A)).

    ``1 - cos(A)`` is evaluated as ``2 sin^2(A/2)`` and the numerator as
    ``2 sin(alpha + A/2) sin(A/2)``, so small amplitudes lose no digits:
    F = sin(alpha + A/2) / sin(A/2).
    """
    a = _alpha(alpha_rad)
    amp = _positive('amplitude_rad', amplitude_rad)
    if amp >= math.pi:
        raise ConfigError('amplitude_rad', amplitude_rad, 'an amplitude in (0, pi) rad')
    return math.sin(a + amp / 2.0) / math.sin(amp / 2.0)


def energy_omega_rps(alpha_rad: float, amplitude_rad: float, length_m: float, g_mps2: float = G) -> float:
    """Eq. (2.41): omega = sqrt(F g / l)."""
    return math.sqrt(energy_factor(alpha_rad, amplitude_rad) * _positive('g_mps2', g_mps2)
                     / _positive('length_m', length_m))


def energy_period_s(alpha_rad: float, amplitude_rad: float, length_m: float, g_mps2: float = G) -> float:
    return 2.0 * math.pi / energy_omega_rps(alpha_rad, amplitude_rad, length_m, g_mps2)


def pendulum_time_between_inclinations_s(phi_from_rad: float, phi_max_rad: float, length_m: float,
                                         g_mps2: float = G) -> float:
    """Time a simple pendulum of amplitude ``phi_max`` takes from inclination ``phi_from`` to ``phi_max``.

    With k = sin(phi_max / 2) and sin(psi) = sin(phi / 2) / k, the time from the bottom to
    inclination phi is sqrt(l/g) F(psi | k^2); from phi_from to the turning point it is
    sqrt(l/g) (K(k^2) - F(psi_from | k^2)).  Requires 0 <= phi_from <= phi_max < pi.
    """
    phi_m = _positive('phi_max_rad', phi_max_rad)
    phi0 = _finite('phi_from_rad', phi_from_rad)
    if not (0.0 <= phi0 <= phi_m < math.pi):
        raise ConfigError('phi_from_rad', phi_from_rad, f'an inclination in [0, {phi_m}] rad, phi_max < pi')
    k = math.sin(phi_m / 2.0)
    m = k * k
    psi0 = math.asin(min(1.0, math.sin(phi0 / 2.0) / k))
    scale = math.sqrt(_positive('length_m', length_m) / _positive('g_mps2', g_mps2))
    return scale * float(ellipk(m) - ellipkinc(psi0, m))


def nonlinear_period_s(alpha_rad: float, amplitude_rad: float, length_m: float, g_mps2: float = G) -> float:
    """Exact period of the nonlinear V with the lossless switch, amplitude ``A`` about each string.

    On the string side the load is a simple pendulum of length l at inclination alpha + |theta|;
    a quarter period is its time from inclination alpha to alpha + A (elliptic integrals).
    """
    a = _alpha(alpha_rad)
    amp = _positive('amplitude_rad', amplitude_rad)
    if a + amp >= math.pi:
        raise ConfigError('amplitude_rad', amplitude_rad, f'alpha + A < pi (A < {math.pi - a:.6g} rad)')
    return 4.0 * pendulum_time_between_inclinations_s(a, a + amp, length_m, g_mps2)


def pendulum_period_s(amplitude_rad: float, length_m: float, g_mps2: float = G) -> float:
    """Exact simple-pendulum period 4 sqrt(l/g) K(sin^2(A/2))."""
    return 4.0 * pendulum_time_between_inclinations_s(0.0, amplitude_rad, length_m, g_mps2)


# --- tensions ------------------------------------------------------------------------------------

def static_tension_n(mass_kg: float, alpha_rad: float, g_mps2: float = G) -> float:
    """Eq. (2.42): Ts = m g / (2 cos(alpha)), each string of the V at rest."""
    return _positive('mass_kg', mass_kg) * _positive('g_mps2', g_mps2) / (2.0 * math.cos(_alpha(alpha_rad)))


def pendulum_static_tension_n(mass_kg: float, g_mps2: float = G) -> float:
    """Eq. (2.45): Ts = m g, the standard pendulum at rest."""
    return _positive('mass_kg', mass_kg) * _positive('g_mps2', g_mps2)


def swing_tension_n(mass_kg: float, alpha_rad: float, amplitude_rad: float, theta_rad: float,
                    g_mps2: float = G) -> float:
    """Eq. (2.43) on the taut string at angle theta of a free swing of amplitude A (|theta| <= A).

    T = m l theta'^2 + m g cos(alpha + |theta|), with the speed from energy,
    l theta'^2 = 2 g (cos(alpha + |theta|) - cos(alpha + A)):  T = m g (3 cos(alpha + |theta|) -
    2 cos(alpha + A)).  Largest at theta = 0 (just before a switch), smallest at the turning point.
    Valid while it is >= 0 (alpha + A <= pi/2 guarantees it).
    """
    a, amp = _alpha(alpha_rad), _positive('amplitude_rad', amplitude_rad)
    th = abs(_finite('theta_rad', theta_rad))
    if th > amp:
        raise ConfigError('theta_rad', theta_rad, f'|theta| <= amplitude {amp}')
    return _positive('mass_kg', mass_kg) * _positive('g_mps2', g_mps2) * (
        3.0 * math.cos(a + th) - 2.0 * math.cos(a + amp))


def swing_tension_extremes_n(mass_kg: float, alpha_rad: float, amplitude_rad: float,
                             g_mps2: float = G) -> tuple[float, float]:
    """(max, min) of eq. (2.43) over a free swing of amplitude A (Figs 35-38, lossless switch).

    The sum over both strings equals the taut one's (the other is slack during a swing).
    """
    return (swing_tension_n(mass_kg, alpha_rad, amplitude_rad, 0.0, g_mps2),
            swing_tension_n(mass_kg, alpha_rad, amplitude_rad, amplitude_rad, g_mps2))


def pendulum_swing_tension_n(mass_kg: float, amplitude_rad: float, theta_rad: float,
                             length_m: float = 1.0, g_mps2: float = G) -> float:
    """Eq. (2.46): T = m l theta'^2 + m g cos(theta) = m g (3 cos(theta) - 2 cos(A)) (speed from energy).

    The result does not depend on ``length_m``; it is accepted for symmetry with eq. (2.46).
    """
    _positive('length_m', length_m)
    amp = _positive('amplitude_rad', amplitude_rad)
    th = abs(_finite('theta_rad', theta_rad))
    if th > amp:
        raise ConfigError('theta_rad', theta_rad, f'|theta| <= amplitude {amp}')
    weight = _positive('mass_kg', mass_kg) * _positive('g_mps2', g_mps2)
    return weight * (3.0 * math.cos(th) - 2.0 * math.cos(amp))


def driven_equilibrium_tensions_n(mass_kg: float, alpha_rad: float, xdd_mps2: float, zdd_mps2: float,
                                  g_mps2: float = G) -> tuple[float, float]:
    """Eq. (2.62): (T1, T2) = m/2 ((g + Y'') / cos(alpha) +- X'' / sin(alpha)), load held at rest.

    T1 is the front string s1.  Negative values mean the string has gone slack (eq. 2.63).
    """
    m, a = _positive('mass_kg', mass_kg), _alpha(alpha_rad)
    x, v = _finite('xdd_mps2', xdd_mps2), _finite('zdd_mps2', zdd_mps2) + _positive('g_mps2', g_mps2)
    return (m / 2.0 * (v / math.cos(a) + x / math.sin(a)), m / 2.0 * (v / math.cos(a) - x / math.sin(a)))


def driven_swing_tension_n(mass_kg: float, alpha_rad: float, length_m: float, theta_rad: float,
                           theta_rate_rps: float, xdd_mps2: float, zdd_mps2: float, string: str,
                           g_mps2: float = G) -> float:
    """Eq. (2.61) on the taut string while the load swings on it alone:

        T = m (l theta'^2 + s X'' sin(alpha + |theta|) + (g + Y'') cos(alpha + |theta|)),

    with s = +1 for the front string s1 (it holds the load when it has moved back, theta <= 0)
    and s = -1 for the rear string s2 (theta >= 0): the thesis's rule that alpha takes the sign
    of theta, written for our axes.  Negative means the string lets go (a jump).
    """
    if string not in ('s1', 's2'):
        raise ConfigError('string', string, "'s1' (front) or 's2' (rear)")
    m, a, ell = _positive('mass_kg', mass_kg), _alpha(alpha_rad), _positive('length_m', length_m)
    beta = a + abs(_finite('theta_rad', theta_rad))
    s = 1.0 if string == 's1' else -1.0
    w = _finite('theta_rate_rps', theta_rate_rps)
    v = _finite('zdd_mps2', zdd_mps2) + _positive('g_mps2', g_mps2)
    return m * (ell * w * w + s * _finite('xdd_mps2', xdd_mps2) * math.sin(beta) + v * math.cos(beta))


def stability_limit_xdd_mps2(alpha_rad: float, zdd_min_mps2: float, g_mps2: float = G) -> float:
    """Eq. (2.64): X''_lim = (g + Y''_min) tan(alpha); past it the load leaves rest (eq. 2.63).

    Raises DesignInfeasibleError when g + Y''_min <= 0: the load is lifted off its strings and no
    horizontal acceleration, not even zero, keeps it at rest.
    """
    a = _alpha(alpha_rad)
    v = _positive('g_mps2', g_mps2) + _finite('zdd_min_mps2', zdd_min_mps2)
    if v <= 0.0:
        raise DesignInfeasibleError(
            f'g + Y\'\'_min = {v:.6g} m/s^2 <= 0: the support falls faster than gravity and the load '
            f'leaves its strings; Y\'\'_min must be raised by more than {-v:.6g} m/s^2')
    return v * math.tan(a)


def max_tension_n(mass_kg: float, alpha_rad: float, xdd_max_mps2: float, zdd_max_mps2: float,
                  g_mps2: float = G) -> float:
    """Eq. (2.64) with its factor m/2: T_max = m/2 ((g + Y''_max) / cos(alpha) + |X''|_max / sin(alpha)).

    The thesis writes (2.64) without m/2 (tension per half unit mass); the optimum alpha is the
    same.  It is eq. (2.62)'s loaded string at the worst corner of the envelope, valid while the
    other string stays taut (the stability constraint).
    """
    m, a = _positive('mass_kg', mass_kg), _alpha(alpha_rad)
    v = _positive('g_mps2', g_mps2) + _finite('zdd_max_mps2', zdd_max_mps2)
    return m / 2.0 * (v / math.cos(a) + abs(_finite('xdd_max_mps2', xdd_max_mps2)) / math.sin(a))


def unconstrained_optimal_alpha_rad(xdd_max_mps2: float, zdd_max_mps2: float, g_mps2: float = G) -> float:
    """d T_max / d alpha = 0:  tan^3(alpha) = |X''|_max / (g + Y''_max)."""
    v = _positive('g_mps2', g_mps2) + _finite('zdd_max_mps2', zdd_max_mps2)
    if v <= 0.0:
        raise DesignInfeasibleError(f'g + Y\'\'_max = {v:.6g} m/s^2 <= 0: the load is lifted off its strings')
    x = abs(_finite('xdd_max_mps2', xdd_max_mps2))
    return math.atan((x / v) ** (1.0 / 3.0))


def alpha_of_largest_swing_tension_rad(amplitude_rad: float) -> float:
    """The alpha at which a free swing of amplitude A has its largest peak tension (thesis Fig. 39).

    Peak (eq. 2.43 at theta = 0): m g (3 cos(alpha) - 2 cos(alpha + A)); its alpha-derivative
    -3 sin(alpha) + 2 sin(alpha + A) vanishes at tan(alpha) = 2 sin(A) / (3 - 2 cos(A)).
    """
    amp = _positive('amplitude_rad', amplitude_rad)
    return math.atan2(2.0 * math.sin(amp), 3.0 - 2.0 * math.cos(amp))
