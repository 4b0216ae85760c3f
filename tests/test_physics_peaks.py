"""Peak tensions are exact: every instant the tension jumps (a damped catch at contact, t = 0) and
the located maxima between, whatever the integrator's step size; per-interval peaks for reports.

Reference: a load of mass m on one vertical elastic string (k = EA / L, c = 2 zeta sqrt(k m)),
caught at contact speed u0.  With the extension x (down), m x'' = m g - k x - c x', x(0) = 0,
x'(0) = u0, and the tension T = k x + c x' while positive.  With y = x - m g / k, w = sqrt(k / m):

* zeta < 1: y = e^(-s t) (A cos(wd t) + B sin(wd t)), s = zeta w, wd = w sqrt(1 - zeta^2),
  A = y0, B = (u0 + s y0) / wd;
* zeta = 1: y = (A + B t) e^(-w t), A = y0, B = u0 + w y0;
* zeta > 1: y = A e^(r1 t) + B e^(r2 t), r1,2 = -w (zeta -+ sqrt(zeta^2 - 1)),
  A = (u0 - r2 y0) / (r1 - r2), B = y0 - A.

T(t) = m g + k y + c y' is then of the same form; its maximum over t >= 0 is the larger of
T(0+) = c u0 (the jump at contact) and T at the first zero of T' where T'' < 0.
"""

import math

import pytest

from multistring_sim.physics import geometry
from multistring_sim.physics.kinematics import FixedSupport
from multistring_sim.physics.model import ElasticStrings, Scenario
from multistring_sim.physics.simulation import IntegratorSettings, Simulation

G = 9.81
M_KG = 1.0
EA_N = 1e4       # L = 1 m: k = 1e4 N/m, w = 100 rad/s
DROP_M = 0.5     # free fall before the catch
V0_MPS = 1.0     # downward speed at release


def _tension_of_time(zeta: float, u0: float):
    """T(t) and dT/dt(t) of the catch (closed form above)."""
    k = EA_N / 1.0
    w = math.sqrt(k / M_KG)
    c = 2.0 * zeta * math.sqrt(k * M_KG)
    y0 = -M_KG * G / k
    if zeta < 1.0:
        s, wd = zeta * w, w * math.sqrt(1.0 - zeta * zeta)
        A, B = y0, (u0 + s * y0) / wd

        def y(t):
            e = math.exp(-s * t)
            return (e * (A * math.cos(wd * t) + B * math.sin(wd * t)),
                    e * ((B * wd - s * A) * math.cos(wd * t) - (A * wd + s * B) * math.sin(wd * t)))
    elif zeta == 1.0:
        A, B = y0, u0 + w * y0

        def y(t):
            e = math.exp(-w * t)
            return (A + B * t) * e, (B - w * (A + B * t)) * e
    else:
        q = math.sqrt(zeta * zeta - 1.0)
        r1, r2 = -w * (zeta - q), -w * (zeta + q)
        A = (u0 - r2 * y0) / (r1 - r2)
        B = y0 - A

        def y(t):
            return A * math.exp(r1 * t) + B * math.exp(r2 * t), A * r1 * math.exp(r1 * t) + B * r2 * math.exp(r2 * t)

    def tension(t):
        yy, yd = y(t)
        return M_KG * G + k * yy + c * yd

    def rate(t):
        yy, yd = y(t)
        ydd = -(k * yy + c * yd) / M_KG
        return k * yd + c * ydd
    return tension, rate


def closed_form_peak_n(zeta: float, u0: float) -> float:
    """max over t >= 0 of T(t) before the string slackens: T(0+) or the first interior maximum."""
    tension, rate = _tension_of_time(zeta, u0)
    best = tension(0.0)
    # T' changes sign at most once per half period (underdamped) or once at all: bracket it on a
    # grid of 1e-4 s up to slack, then bisect to round-off.
    t, dt = 0.0, 1e-4
    while tension(t + dt) > 0.0 and t < 1.0:
        if rate(t) > 0.0 >= rate(t + dt):
            lo, hi = t, t + dt
            for _ in range(200):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if rate(mid) > 0.0 else (lo, mid)
            best = max(best, tension(lo))
            break
        t += dt
    return best


def caught(zeta: float, max_step_s: float, start_on_length: bool = False,
           guard_interval_s: float | None = None) -> Simulation:
    geo = geometry.custom(['s1'], [[0.0, 0.0, 0.0]], [1.0])
    if start_on_length:  # at full length already, moving down at the contact speed: the jump is at t = 0
        scen = Scenario(geo, M_KG, ElasticStrings(EA_N, zeta), initial_position_m=(0.0, 0.0, -1.0),
                        initial_velocity_mps=(0.0, 0.0, -contact_speed()))
    else:
        scen = Scenario(geo, M_KG, ElasticStrings(EA_N, zeta), initial_position_m=(0.0, 0.0, -1.0 + DROP_M),
                        initial_velocity_mps=(0.0, 0.0, -V0_MPS))
    settings = IntegratorSettings(max_step_s=max_step_s, guard_interval_s=guard_interval_s)
    return Simulation(scen, FixedSupport(G), settings)


def contact_speed() -> float:
    return math.sqrt(V0_MPS ** 2 + 2.0 * G * DROP_M)


def test_closed_form_reference_has_its_jump_and_interior_cases():
    u0 = contact_speed()
    c = 2.0 * math.sqrt(EA_N * M_KG)
    assert closed_form_peak_n(0.3, u0) > 1.3 * 0.3 * c * u0  # light damping: the maximum is inside
    for zeta in (0.6, 1.0, 2.0):  # heavy damping: the maximum is the jump at contact
        assert closed_form_peak_n(zeta, u0) == pytest.approx(zeta * c * u0, rel=1e-12)


@pytest.mark.parametrize('zeta', [0.3, 0.6, 1.0, 2.0])
@pytest.mark.parametrize(('max_step_s', 'guard_interval_s'), [(0.05, None), (1e-3, None), (0.05, 1e-3), (0.05, 1e-4)])
@pytest.mark.parametrize('start_on_length', [False, True])
def test_peak_tension_of_a_damped_catch_is_the_closed_form_maximum(zeta, max_step_s, guard_interval_s,
                                                                   start_on_length):
    # with a guard interval the maxima are also looked for between the inner points of each step
    sim = caught(zeta, max_step_s, start_on_length, guard_interval_s)
    sim.advance_to(0.5)
    assert sim.peak_tension_n['s1'] == pytest.approx(closed_form_peak_n(zeta, contact_speed()), rel=1e-9)


def test_interval_peaks_cover_each_report_interval_and_restart_from_the_current_tension():
    sim = caught(1.0, 0.05)
    t_contact = (-V0_MPS + math.sqrt(V0_MPS ** 2 + 2.0 * G * DROP_M)) / G
    first = sim.advance_to(t_contact - 1e-3)
    assert sim.take_interval_peaks_n() == {'s1': 0.0} and first.strings[0].peak_tension_n == 0.0
    snap = sim.advance_to(t_contact + 0.02)
    expected = closed_form_peak_n(1.0, contact_speed())
    assert sim.take_interval_peaks_n()['s1'] == pytest.approx(expected, rel=1e-9)
    assert snap.interval_peak_tensions_n['s1'] == pytest.approx(expected, rel=1e-9)
    later = sim.advance_to(t_contact + 0.021)
    quiet = sim.take_interval_peaks_n()['s1']
    assert later.tensions_n['s1'] <= quiet < 0.5 * expected  # the next interval forgot the catch
    assert sim.peak_tension_n['s1'] == pytest.approx(expected, rel=1e-9)  # the total did not


def test_tension_at_t0_is_a_peak():
    # The thesis four-string ramp: s3 carries its largest tension at t = 0 (it then unloads).
    scen = Scenario(geometry.four_string(2.0, 2.0, 1.0), 1.0)
    from multistring_sim.physics.kinematics import FunctionSupport
    sim = Simulation(scen, FunctionSupport(lambda t: (2.0 * t, -4.0 * t, 0.0)))
    at_start = sim.snapshot().tensions_n['s3']
    sim.advance_to(0.3)
    assert sim.peak_tension_n['s3'] == at_start
