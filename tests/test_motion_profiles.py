"""The thesis's support-motion profiles built from a scenario's ``support:`` mapping."""

from __future__ import annotations

import math
import subprocess
import sys

import pytest
from scipy.integrate import quad

from multistring_sim.errors import ConfigError
from multistring_sim.motion.profiles import PROFILES, build_support
from multistring_sim.physics.kinematics import SupportMotion

G = 9.81

# quad on each smooth piece of a polynomial / trigonometric integrand is accurate to ~1e-14;
# 1e-11 leaves room for the sum of a few pieces and double integration.
INTEGRAL_TOL = 1e-11


def _integrate(fun, t0: float, t1: float, breaks) -> float:
    pts = [t0, *[b for b in breaks if t0 < b < t1], t1]
    return sum(quad(fun, a, b, epsabs=1e-13, epsrel=1e-13, limit=200)[0]
               for a, b in zip(pts, pts[1:], strict=False))


def _check_integrates_to_closed_forms(src, t1: float) -> None:
    breaks = src.breakpoints_s(-1.0, t1 + 1.0)
    for i in range(3):
        v = _integrate(lambda t, i=i: src.state(t).linear_accel_mps2[i], 0.0, t1, breaks)
        x = _integrate(lambda t, i=i: src.velocity_mps(t)[i], 0.0, t1, breaks)
        assert v == pytest.approx(src.velocity_mps(t1)[i], abs=INTEGRAL_TOL)
        assert x == pytest.approx(src.position_m(t1)[i], abs=INTEGRAL_TOL)


def test_default_profile_is_fixed_level_support_at_rest():
    src = build_support({}, G)
    st = src.state(3.0)
    assert st.linear_accel_mps2 == (0.0, 0.0, 0.0)
    assert st.gravity_mps2 == (0.0, 0.0, -G)
    assert not st.is_rotating
    assert src.breakpoints_s(0.0, 100.0) == ()


def test_imu_specific_force_of_level_support_at_rest_is_plus_g_up():
    s = build_support({'profile': 'fixed'}, G).sample(1.0)
    assert s.specific_force_mps2 == (0.0, 0.0, G)
    assert s.orientation_xyzw == (0.0, 0.0, 0.0, 1.0)
    assert s.angular_velocity_rps == (0.0, 0.0, 0.0)


def test_every_profile_is_a_support_motion():
    specs = {
        'fixed': {},
        'constant': {'accel_mps2': [1.0, 0.0, 0.0]},
        'ramp': {'rate_mps3': [2.0, -4.0, 0.0]},
        'sine': {'amplitude_mps2': [1.0, 2.0, 0.5], 'period_s': 2.0},
        'sudden_stop': {'cruise_velocity_mps': [1.5, 0.0, 0.0], 'build_s': 1.0, 'stop_duration_s': 0.05},
    }
    for name, extra in specs.items():
        assert isinstance(build_support({'profile': name, **extra}, G), SupportMotion)


@pytest.mark.parametrize('spec', [
    {'profile': 'constant', 'accel_mps2': [1.0, -2.0, 0.5]},
    {'profile': 'ramp', 'rate_mps3': [2.0, -4.0, 0.0]},
    {'profile': 'ramp', 'rate_mps3': [2.0, -4.0, 1.0], 'until_s': 0.7, 'after': 'hold'},
    {'profile': 'sine', 'amplitude_mps2': [1.0, 2.0, 0.5], 'period_s': [2.0, 3.0, 0.7],
     'phase_rad': [0.3, -1.0, 2.0]},
    {'profile': 'sudden_stop', 'cruise_velocity_mps': [1.5, 0.0, 0.8], 'build_s': 1.0, 'coast_s': 0.3,
     'stop_duration_s': 0.05, 'start_s': 0.2},
])
def test_sample_matches_state_accel_and_specific_force(spec):
    src = build_support(spec, G)
    for t in (0.0, 0.11, 0.5, 1.23, 1.51, 2.7):
        st, sm = src.state(t), src.sample(t)
        assert sm.t_s == t
        assert sm.linear_accel_mps2 == st.linear_accel_mps2
        assert sm.angular_velocity_rps == st.angular_velocity_rps
        assert sm.angular_accel_rps2 == st.angular_accel_rps2
        a, g = st.linear_accel_mps2, st.gravity_mps2
        assert sm.specific_force_mps2 == (a[0] - g[0], a[1] - g[1], a[2] - g[2])


def test_thesis_four_string_ramp_accel_is_2t_forward_and_4t_right():
    # thesis Sec. III: X'' = 2t, Z'' = 4t (Z to the right), i.e. x'' = 2t, y'' = -4t in ours.
    src = build_support({'profile': 'ramp', 'rate_mps3': [2.0, -4.0, 0.0]}, G)
    assert src.state(0.613125).linear_accel_mps2 == (2.0 * 0.613125, -4.0 * 0.613125, 0.0)
    assert src.state(-1.0).linear_accel_mps2 == (0.0, 0.0, 0.0)


@pytest.mark.parametrize('after', ['hold', 'zero'])
def test_ramp_until_holds_or_drops_the_acceleration(after):
    src = build_support({'profile': 'ramp', 'rate_mps3': [2.0, 0.0, -1.0], 'until_s': 1.5,
                         'after': after}, G)
    assert src.breakpoints_s(0.0, 10.0) == (1.5,)
    expected = (3.0, 0.0, -1.5) if after == 'hold' else (0.0, 0.0, 0.0)
    assert src.state(4.0).linear_accel_mps2 == expected
    _check_integrates_to_closed_forms(src, 4.0)


def test_ramp_and_sine_and_constant_integrate_to_their_closed_forms():
    for spec in ({'profile': 'ramp', 'rate_mps3': [2.0, -4.0, 0.0]},
                 {'profile': 'constant', 'accel_mps2': [1.0, -2.0, 0.5]},
                 {'profile': 'sine', 'amplitude_mps2': [1.0, 2.0, 0.5], 'period_s': [2.0, 3.0, 0.7],
                  'phase_rad': [0.3, -1.0, 2.0]}):
        _check_integrates_to_closed_forms(build_support(spec, G), 3.3)


SUDDEN = {'profile': 'sudden_stop', 'cruise_velocity_mps': [1.5, 0.0, 0.8], 'build_s': 1.2,
          'coast_s': 0.4, 'stop_duration_s': 0.05, 'start_s': 0.25}


def test_sudden_stop_lists_the_stop_start_and_end_as_breakpoints():
    src = build_support(SUDDEN, G)
    stop_start = 0.25 + 1.2 + 0.4
    stop_end = stop_start + 0.05
    bps = src.breakpoints_s(0.0, 10.0)
    assert stop_start in bps and stop_end in bps
    assert list(bps) == sorted(bps)
    assert src.breakpoints_s(stop_start, stop_end) == ()


def test_sudden_stop_builds_velocity_then_stops_violently_then_rests():
    src = build_support(SUDDEN, G)
    stop_start = 0.25 + 1.2 + 0.4
    stop_end = stop_start + 0.05
    # the phase boundaries are sums of floats: a few ulps of time at V / T_stop = 30 m/s^2
    assert src.velocity_mps(stop_start) == pytest.approx((1.5, 0.0, 0.8), abs=1e-13)
    # during the stop: constant deceleration V / stop_duration
    a = src.state(stop_start + 0.02).linear_accel_mps2
    assert a == pytest.approx((-1.5 / 0.05, 0.0, -0.8 / 0.05), rel=1e-15)
    # the acceleration integrated over the whole motion is zero: the support ends at rest
    breaks = src.breakpoints_s(-1.0, 20.0)
    for i in range(3):
        dv = _integrate(lambda t, i=i: src.state(t).linear_accel_mps2[i], 0.0, stop_end + 1.0, breaks)
        assert abs(dv) <= INTEGRAL_TOL
    for t in (stop_end, stop_end + 0.3, stop_end + 100.0):
        assert src.state(t).linear_accel_mps2 == (0.0, 0.0, 0.0)
        assert src.velocity_mps(t) == (0.0, 0.0, 0.0)
    # position stops where the build (V T_b / 2), coast (V T_c) and stop (V T_s / 2) put it
    d = 0.5 * 1.2 + 0.4 + 0.5 * 0.05
    assert src.position_m(stop_end + 5.0) == pytest.approx((1.5 * d, 0.0, 0.8 * d), rel=1e-14)
    _check_integrates_to_closed_forms(src, stop_end + 0.5)


def test_sudden_stop_build_up_acceleration_is_variable_and_starts_and_ends_at_zero():
    src = build_support(SUDDEN, G)
    assert src.state(0.25).linear_accel_mps2 == (0.0, 0.0, 0.0)
    mid = src.state(0.25 + 0.6).linear_accel_mps2
    assert mid[0] == pytest.approx(2.0 * 1.5 / 1.2, rel=1e-15)  # peak 2V/T_b at mid build-up
    end = src.state(0.25 + 1.2 - 1e-9).linear_accel_mps2
    assert abs(end[0]) < 1e-12


@pytest.mark.parametrize(('spec', 'key'), [
    ({'profile': 'wobble'}, 'support.profile'),
    ({'profile': 3}, 'support.profile'),
    ({'profile': 'fixed', 'accel_mps2': [0, 0, 0]}, 'support.accel_mps2'),
    ({'profile': 'constant'}, 'support.accel_mps2'),
    ({'profile': 'constant', 'accel_mps2': [1.0, 2.0]}, 'support.accel_mps2'),
    ({'profile': 'constant', 'accel_mps2': [1.0, float('nan'), 0.0]}, 'support.accel_mps2'),
    ({'profile': 'constant', 'accel_mps2': 'fast'}, 'support.accel_mps2'),
    ({'profile': 'constant', 'accel_mps2': [True, 0.0, 0.0]}, 'support.accel_mps2'),
    ({'profile': 'ramp', 'rate_mps3': [1, 0, 0], 'until_s': -1.0}, 'support.until_s'),
    ({'profile': 'ramp', 'rate_mps3': [1, 0, 0], 'until_s': 1.0, 'after': 'stop'}, 'support.after'),
    ({'profile': 'ramp', 'rate_mps3': [1, 0, 0], 'after': 'zero'}, 'support.after'),
    ({'profile': 'sine', 'amplitude_mps2': [1, 0, 0], 'period_s': 0.0}, 'support.period_s'),
    ({'profile': 'sine', 'amplitude_mps2': [1, 0, 0], 'period_s': [1.0, -1.0, 1.0]}, 'support.period_s'),
    ({'profile': 'sine', 'amplitude_mps2': [1, 0, 0], 'period_s': float('inf')}, 'support.period_s'),
    ({'profile': 'sine', 'amplitude_mps2': [1, 0, 0]}, 'support.period_s'),
    ({**SUDDEN, 'stop_duration_s': 0.0}, 'support.stop_duration_s'),
    ({**SUDDEN, 'build_s': float('nan')}, 'support.build_s'),
    ({**SUDDEN, 'coast_s': -0.1}, 'support.coast_s'),
    ({**SUDDEN, 'start_s': '1'}, 'support.start_s'),
    ({**SUDDEN, 'stop_s': 1.0}, 'support.stop_s'),
])
def test_bad_support_spec_names_the_key(spec, key):
    with pytest.raises(ConfigError) as err:
        build_support(spec, G)
    assert err.value.key == key
    assert key in str(err.value)


def test_support_spec_that_is_not_a_mapping_is_refused():
    with pytest.raises(ConfigError) as err:
        build_support([1, 2], G)  # type: ignore[arg-type]
    assert err.value.key == 'support'


def test_non_positive_gravity_is_refused():
    with pytest.raises(ConfigError) as err:
        build_support({}, -9.81)
    assert err.value.key == 'gravity_mps2'


def test_unknown_profile_error_lists_the_profiles():
    with pytest.raises(ConfigError) as err:
        build_support({'profile': 'wobble'}, G)
    for name in PROFILES:
        assert name in err.value.allowed


def test_state_is_cheap_plain_floats():
    src = build_support(SUDDEN, G)
    st = src.state(0.7)
    assert all(type(c) is float for c in st.linear_accel_mps2)
    assert math.isfinite(sum(st.linear_accel_mps2))


def test_importing_motion_imports_no_transport():
    code = ('import sys, multistring_sim.motion.profiles, multistring_sim.motion.sample, '
            'multistring_sim.motion.waves, multistring_sim.motion.irregular, multistring_sim.motion.rao, '
            'multistring_sim.motion.spectrum, multistring_sim.motion.vessel, multistring_sim.app.sweep; '
            'bad = [m for m in ("rclpy", "cyclonedds") if m in sys.modules]; '
            'sys.exit(1 if bad else 0)')
    assert subprocess.run([sys.executable, '-c', code], check=False).returncode == 0
