"""Regular-wave vessel motion: rigid-body kinematics of a support point at a lever arm."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from multistring_sim.errors import ConfigError
from multistring_sim.motion.profiles import build_support
from multistring_sim.physics.kinematics import SupportMotion

G = 9.81

WAVE = {
    'profile': 'regular_wave',
    'lever_arm_m': [-12.0, 6.5, 9.0],
    'surge': {'amplitude_m': 0.4, 'period_s': 9.0, 'phase_deg': 10.0},
    'sway': {'amplitude_m': 0.7, 'period_s': 8.0, 'phase_deg': -40.0},
    'heave': {'amplitude_m': 1.1, 'period_s': 7.0, 'phase_deg': 75.0},
    'roll': {'amplitude_deg': 6.0, 'period_s': 10.0, 'phase_deg': 20.0},
    'pitch': {'amplitude_deg': 2.5, 'period_s': 6.5},
    'yaw': {'amplitude_deg': 1.5, 'period_s': 11.0, 'phase_deg': 130.0},
}


def _rot(q):
    """Rotation matrix of a quaternion (x, y, z, w)."""
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def test_regular_wave_is_a_support_motion_without_breakpoints():
    src = build_support(WAVE, G)
    assert isinstance(src, SupportMotion)
    assert tuple(src.breakpoints_s(0.0, 100.0)) == ()


def test_heave_acceleration_is_minus_omega_squared_times_displacement():
    A, T, ph = 1.3, 7.5, math.radians(33.0)
    src = build_support({'profile': 'regular_wave',
                         'heave': {'amplitude_m': A, 'period_s': T, 'phase_deg': 33.0}}, G)
    w = 2 * math.pi / T
    for t in np.linspace(0.0, 20.0, 41):
        az = src.state(float(t)).linear_accel_mps2[2]
        assert az == pytest.approx(-w * w * A * math.cos(w * t + ph), abs=1e-14)


def test_support_acceleration_integrates_twice_to_the_displacement():
    # a(t) is in the rotating support frame: in the level frame it is R(t) a(t); integrating
    # it twice from the closed-form start must land on the closed-form position p_mrp + R r.
    src = build_support(WAVE, G)

    def rhs(t, y):
        k = src.kinematics(t)
        a_level = np.array(k.rotation) @ np.array(k.support.linear_accel_mps2)
        return np.concatenate([y[3:], a_level])

    k0 = src.kinematics(0.0)
    y0 = np.array([*k0.position_m, *k0.velocity_mps])
    t1 = 30.0
    sol = solve_ivp(rhs, (0.0, t1), y0, method='DOP853', rtol=1e-13, atol=1e-13)
    k1 = src.kinematics(t1)
    # DOP853 at rtol = atol = 1e-13 over ~5 periods: global error of order 1e-11 m
    np.testing.assert_allclose(sol.y[:3, -1], k1.position_m, atol=1e-9, rtol=0)
    np.testing.assert_allclose(sol.y[3:, -1], k1.velocity_mps, atol=1e-9, rtol=0)


def test_pure_heave_integrates_twice_to_its_amplitude_by_quadrature():
    A, T = 0.8, 6.0
    src = build_support({'profile': 'regular_wave', 'heave': {'amplitude_m': A, 'period_s': T}}, G)
    w = 2 * math.pi / T
    t1 = 4.3

    def vz(t):
        return quad(lambda s: src.state(s).linear_accel_mps2[2], 0.0, t, epsabs=1e-14)[0]

    v1 = vz(t1)
    z1 = A + quad(vz, 0.0, t1, epsabs=1e-13)[0]  # z(0) = A, z'(0) = 0
    assert v1 == pytest.approx(-A * w * math.sin(w * t1), abs=1e-12)
    assert z1 == pytest.approx(A * math.cos(w * t1), abs=1e-11)


def test_angular_velocity_integrates_to_the_orientation():
    src = build_support(WAVE, G)

    def rhs(t, q):
        wx, wy, wz = src.state(t).angular_velocity_rps
        x, y, z, w = q
        # q' = 1/2 q (x) (w, 0): body-frame angular velocity
        return 0.5 * np.array([w * wx + y * wz - z * wy,
                               w * wy + z * wx - x * wz,
                               w * wz + x * wy - y * wx,
                               -x * wx - y * wy - z * wz])

    q0 = np.array(src.sample(0.0).orientation_xyzw)
    t1 = 25.0
    sol = solve_ivp(rhs, (0.0, t1), q0, method='DOP853', rtol=1e-13, atol=1e-13)
    q1 = np.array(src.sample(t1).orientation_xyzw)
    np.testing.assert_allclose(_rot(sol.y[:, -1]), _rot(q1), atol=1e-10)


def test_angular_acceleration_is_the_rate_of_the_angular_velocity():
    src = build_support(WAVE, G)
    t1 = 7.7
    w0 = np.array(src.state(0.0).angular_velocity_rps)
    w1 = np.array(src.state(t1).angular_velocity_rps)
    for i in range(3):
        dw = quad(lambda t, i=i: src.state(t).angular_accel_rps2[i], 0.0, t1, epsabs=1e-15, limit=200)[0]
        assert dw == pytest.approx(w1[i] - w0[i], abs=1e-13)


def test_gravity_in_support_frame_matches_the_imu_orientation():
    src = build_support(WAVE, G)
    for t in (0.0, 1.7, 4.4, 9.1):
        st, sm = src.state(t), src.sample(t)
        g_frame = _rot(sm.orientation_xyzw).T @ np.array([0.0, 0.0, -G])
        np.testing.assert_allclose(st.gravity_mps2, g_frame, atol=1e-14)
        assert np.linalg.norm(st.gravity_mps2) == pytest.approx(G, rel=1e-15)


def test_accel_and_imu_samples_agree_with_support_state():
    src = build_support(WAVE, G)
    for t in (0.0, 0.3, 2.9, 13.0):
        st, sm = src.state(t), src.sample(t)
        assert sm.linear_accel_mps2 == st.linear_accel_mps2
        assert sm.angular_velocity_rps == st.angular_velocity_rps
        assert sm.angular_accel_rps2 == st.angular_accel_rps2
        a, g = st.linear_accel_mps2, st.gravity_mps2
        assert sm.specific_force_mps2 == (a[0] - g[0], a[1] - g[1], a[2] - g[2])
        assert sum(c * c for c in sm.orientation_xyzw) == pytest.approx(1.0, abs=1e-15)


def test_calm_vessel_imu_reads_plus_g_up():
    src = build_support({'profile': 'regular_wave', 'lever_arm_m': [3.0, 2.0, 8.0]}, G)
    sm = src.sample(5.0)
    assert sm.specific_force_mps2 == (0.0, 0.0, G)
    assert sm.angular_velocity_rps == (0.0, 0.0, 0.0)
    assert sm.orientation_xyzw == (0.0, 0.0, 0.0, 1.0)


def test_roll_reaches_the_physics_as_rotation_not_as_linear_acceleration():
    # pure roll phi(t) about the MRP, support at height h above it: w = (phi', 0, 0),
    # a = dw x r + w x (w x r) = (0, -h phi'', -h phi'^2); gravity tilts to (0, -g sin phi, -g cos phi)
    A, T, h = math.radians(8.0), 9.0, 5.0
    src = build_support({'profile': 'regular_wave', 'lever_arm_m': [0.0, 0.0, h],
                         'roll': {'amplitude_deg': 8.0, 'period_s': T}}, G)
    w = 2 * math.pi / T
    for t in (0.0, 1.0, 2.5, 6.0):
        phi = A * math.cos(w * t)
        dphi = -A * w * math.sin(w * t)
        ddphi = -A * w * w * math.cos(w * t)
        st = src.state(t)
        np.testing.assert_allclose(st.angular_velocity_rps, (dphi, 0.0, 0.0), atol=1e-15)
        np.testing.assert_allclose(st.angular_accel_rps2, (ddphi, 0.0, 0.0), atol=1e-15)
        np.testing.assert_allclose(st.linear_accel_mps2, (0.0, -h * ddphi, -h * dphi * dphi), atol=1e-14)
        np.testing.assert_allclose(st.gravity_mps2, (0.0, -G * math.sin(phi), -G * math.cos(phi)), atol=1e-14)


def test_same_regular_wave_gives_identical_states():
    a, b = build_support(WAVE, G), build_support(WAVE, G)
    assert [a.state(t) for t in (0.1, 3.3, 8.0)] == [b.state(t) for t in (0.1, 3.3, 8.0)]


@pytest.mark.parametrize(('patch', 'key'), [
    ({'bob': {'amplitude_m': 1.0, 'period_s': 3.0}}, 'support.bob'),
    ({'heave': {'amplitude_m': -1.0, 'period_s': 3.0}}, 'support.heave.amplitude_m'),
    ({'heave': {'amplitude_m': 1.0, 'period_s': 0.0}}, 'support.heave.period_s'),
    ({'heave': {'amplitude_m': 1.0}}, 'support.heave.period_s'),
    ({'heave': {'amplitude_deg': 1.0, 'period_s': 3.0}}, 'support.heave.amplitude_deg'),
    ({'roll': {'amplitude_deg': 95.0, 'period_s': 3.0}}, 'support.roll.amplitude_deg'),
    ({'roll': {'amplitude_deg': 5.0, 'period_s': 3.0, 'phase_deg': float('nan')}}, 'support.roll.phase_deg'),
    ({'roll': 5.0}, 'support.roll'),
    ({'lever_arm_m': [1.0, 2.0]}, 'support.lever_arm_m'),
])
def test_bad_regular_wave_spec_names_the_key(patch, key):
    with pytest.raises(ConfigError) as err:
        build_support({'profile': 'regular_wave', **patch}, G)
    assert err.value.key == key
