"""Properties of the motion sources over random parameters (Hypothesis)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from multistring_sim.motion.profiles import build_support

G = 9.81
finite = st.floats(min_value=-5.0, max_value=5.0, allow_nan=False)
positive = st.floats(min_value=0.01, max_value=5.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(v=st.tuples(finite, finite, finite), build=positive, coast=st.floats(0.0, 3.0), stop=positive,
       start=st.floats(0.0, 2.0))
def test_sudden_stop_always_ends_at_rest_with_the_distance_of_its_phases(v, build, coast, stop, start):
    src = build_support({'profile': 'sudden_stop', 'cruise_velocity_mps': list(v), 'build_s': build,
                         'coast_s': coast, 'stop_duration_s': stop, 'start_s': start}, G)
    t_end = start + build + coast + stop
    assert src.velocity_mps(t_end + 1e-9) == (0.0, 0.0, 0.0)
    assert src.state(t_end + 1e-9).linear_accel_mps2 == (0.0, 0.0, 0.0)
    d = 0.5 * build + coast + 0.5 * stop
    np.testing.assert_allclose(src.position_m(t_end + 10.0), np.array(v) * d, rtol=1e-12, atol=1e-12)
    bps = src.breakpoints_s(-1.0, t_end + 1.0)
    assert list(bps) == sorted(set(bps))


@settings(max_examples=60, deadline=None)
@given(amps=st.tuples(st.floats(0.0, 3.0), st.floats(0.0, 3.0), st.floats(0.0, 3.0),
                      st.floats(0.0, 30.0), st.floats(0.0, 30.0), st.floats(0.0, 30.0)),
       periods=st.tuples(*[st.floats(2.0, 20.0)] * 6), lever=st.tuples(*[st.floats(-30.0, 30.0)] * 3),
       t=st.floats(0.0, 1000.0))
def test_vessel_gravity_keeps_its_magnitude_and_the_imu_quaternion_is_unit(amps, periods, lever, t):
    names = ('surge', 'sway', 'heave', 'roll', 'pitch', 'yaw')
    spec: dict[str, object] = {'profile': 'regular_wave', 'lever_arm_m': list(lever)}
    for k, name in enumerate(names):
        key = 'amplitude_m' if k < 3 else 'amplitude_deg'
        spec[name] = {key: amps[k], 'period_s': periods[k]}
    src = build_support(spec, G)
    st_, sm = src.state(t), src.sample(t)
    # R^T (0, 0, -g) of a rotation built from sines and cosines: a few ulps
    assert abs(math.sqrt(sum(c * c for c in st_.gravity_mps2)) - G) <= 4e-15 * G
    assert abs(sum(c * c for c in sm.orientation_xyzw) - 1.0) <= 1e-15
    a, g = st_.linear_accel_mps2, st_.gravity_mps2
    assert sm.specific_force_mps2 == (a[0] - g[0], a[1] - g[1], a[2] - g[2])
