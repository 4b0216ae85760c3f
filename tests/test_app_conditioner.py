"""The one support-input conditioner (issue 10.2): conversions, checks in order, counts."""

from __future__ import annotations

import math

import pytest

from multistring_sim.app.conditioner import (
    SIM_TIME_STAMP_LIMIT_NS,
    AccelValues,
    Accepted,
    ImuValues,
    InputLimits,
    Rejected,
    SupportConditioner,
    gravity_from_quaternion,
    quaternion_from_gravity,
    time_base_mismatch,
)
from multistring_sim.errors import ConfigError
from multistring_sim.physics.kinematics import gravity_in_frame

G = 9.81
MS = 1_000_000


@pytest.mark.parametrize(('roll_deg', 'pitch_deg'), [(0, 0), (10, 0), (0, -15), (20, 25), (-30, 5), (0, 89)])
def test_gravity_from_quaternion_is_r_transpose_of_minus_g_z(roll_deg, pitch_deg):
    """A frame rolled then pitched (ZYX, yaw 0): gravity in it is (g sin p, -g sin r cos p, -g cos r cos p)."""
    r, p = math.radians(roll_deg), math.radians(pitch_deg)
    sr, cr, sp, cp = math.sin(r / 2), math.cos(r / 2), math.sin(p / 2), math.cos(p / 2)
    q = (sr * cp, cr * sp, -sr * sp, cr * cp)  # q = q_y(pitch) q_x(roll)
    assert gravity_from_quaternion(*q, G) == pytest.approx(gravity_in_frame(r, p, G), abs=1e-14)
    assert quaternion_from_gravity(gravity_in_frame(r, p, G)) == pytest.approx(q, abs=1e-15)


def test_yaw_does_not_change_gravity_in_the_frame():
    yaw = math.radians(70.0)
    q = (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))
    assert gravity_from_quaternion(*q, G) == pytest.approx((0.0, 0.0, -G), abs=1e-15)


def test_accel_integrates_the_angular_velocity_trapezoidally_from_zero():
    c = SupportConditioner('accel', G)
    a = c.accel(AccelValues(0, 'support', (1.0, 0.0, 0.0), (0.0, 0.0, 2.0)))
    b = c.accel(AccelValues(500 * MS, 'support', (1.0, 0.0, 0.0), (0.0, 0.0, 4.0)))
    assert isinstance(a, Accepted) and isinstance(b, Accepted)
    assert a.state.angular_velocity_rps == (0.0, 0.0, 0.0)
    assert b.state.angular_velocity_rps == pytest.approx((0.0, 0.0, 0.5 * 0.5 * (2.0 + 4.0)), abs=1e-15)
    assert b.state.gravity_mps2 == (0.0, 0.0, -G)


def test_imu_adds_gravity_to_the_specific_force_and_differences_the_gyro():
    c = SupportConditioner('imu', G)
    c.imu(ImuValues(0, 'support', (0.0, 0.0, G), (0.0, 0.0, 0.0), None))
    b = c.imu(ImuValues(10 * MS, 'support', (0.5, 0.0, G), (0.0, 0.0, 0.1), None))
    assert isinstance(b, Accepted)
    assert b.state.linear_accel_mps2 == pytest.approx((0.5, 0.0, 0.0), abs=1e-15)
    assert b.state.angular_accel_rps2 == pytest.approx((0.0, 0.0, 10.0), rel=1e-12)


def test_checks_in_order_frame_values_orientation_stamp_plausibility():
    c = SupportConditioner('imu', G, 'support')
    nan = math.nan
    cases = [
        (ImuValues(1, 'base', (nan, 0, 0), (0, 0, 0), None), 'rejected_frame'),
        (ImuValues(1, 'support', (0, 0, G), (0, 0, 0), (nan, 0.0, 0.0, 1.0)), 'rejected_nonfinite'),
        (ImuValues(1, 'support', (0, 0, G), (0, 0, 0), (0.0, 0.0, 0.0, 0.5)), 'rejected_orientation'),
        (ImuValues(1, 'support', (600.0, 0, G), (0, 0, 0), None), 'rejected_implausible'),
    ]
    for values, counter in cases:
        out = c.imu(values)
        assert isinstance(out, Rejected) and out.counter == counter, (values, out)
    assert c.last_stamp_ns is None  # no rejected sample entered the ordering


def test_future_stamps_are_refused_against_the_receiver_clock_only():
    c = SupportConditioner('accel', G, limits=InputLimits(future_tolerance_s=1.0))
    out = c.accel(AccelValues(3 * 10**9, 'support', (0, 0, 0), (0, 0, 0)), now_ns=1 * 10**9)
    assert isinstance(out, Rejected) and out.counter == 'rejected_future' and out.stamp_ns == 3 * 10**9
    assert isinstance(c.accel(AccelValues(3 * 10**9, 'support', (0, 0, 0), (0, 0, 0))), Accepted)  # no clock


def test_take_counts_every_outcome():
    c = SupportConditioner('accel', G, 'support')

    class Msg:  # duck-typed message of any class family
        def __init__(self, t_ns, x):
            self.header = type('H', (), {'frame_id': 'support',
                                         'stamp': type('T', (), {'sec': t_ns // 10**9, 'nanosec': t_ns % 10**9})})
            v = type('V', (), {'x': x, 'y': 0.0, 'z': 0.0})
            self.accel = type('A', (), {'linear': v, 'angular': type('V', (), {'x': 0.0, 'y': 0.0, 'z': 0.0})})
    for m in (Msg(10, 0.0), Msg(10, 0.0), Msg(5, 0.0), Msg(20, math.inf), Msg(30, 1e300), Msg(40, 1.0)):
        c.take_accel(m)
    n = c.counts
    assert (n.received, n.accepted, n.dropped_duplicate, n.dropped_out_of_order, n.rejected_nonfinite,
            n.rejected_implausible) == (6, 2, 1, 1, 1, 1)
    assert n.rejected == 4
    assert c.take_imu(object()) is None and c.counts.ignored == 1


def test_time_base_mismatch_names_the_fix_both_ways():
    wall = 1_797_292_800 * 10**9
    assert 'use_sim_time:=true' in time_base_mismatch(12 * 10**9, wall, use_sim_time=False)
    assert 'use_sim_time:=false' in time_base_mismatch(wall, 12 * 10**9, use_sim_time=True)
    assert time_base_mismatch(wall, wall, use_sim_time=False) == ''
    assert time_base_mismatch(12 * 10**9, 0, use_sim_time=True) == ''  # no /clock yet: no judgement


def test_a_stamp_on_the_clocks_side_of_the_sim_time_limit_is_never_a_time_base_mismatch():
    """A stamp and a clock on the same side of SIM_TIME_STAMP_LIMIT_NS (every sample of a running node:
    time_base_mismatch's early return) are never a mismatch, either clock; across the limit it is what it
    says."""
    limit = SIM_TIME_STAMP_LIMIT_NS
    near = (0, 1, 12 * 10**9, limit - 1, limit, limit + 1, 1_700_000_000 * 10**9, 2**63 - 1)
    for stamp in near:
        for now in near:
            for sim in (False, True):
                if (stamp < limit) == (now < limit):
                    assert time_base_mismatch(stamp, now, sim) == '', (stamp, now, sim)
    assert time_base_mismatch(limit - 1, limit, False) != '' and time_base_mismatch(limit, limit - 1, True) != ''


def test_bad_limits_and_input_are_refused_by_name():
    with pytest.raises(ConfigError) as err:
        InputLimits(max_accel_mps2=0.0)
    assert err.value.key == 'max_accel_mps2'
    with pytest.raises(ConfigError) as err:
        SupportConditioner('gps')
    assert err.value.key == 'input'


def test_a_gap_beyond_history_gap_starts_the_angular_integration_afresh():
    c = SupportConditioner('accel', G, history_gap_s=1.0)
    c.accel(AccelValues(0, 'support', (0, 0, 0), (0.0, 0.0, 0.1)))
    b = c.accel(AccelValues(3600 * 10**9, 'support', (0, 0, 0), (0.0, 0.0, 0.1)))  # an hour later
    assert isinstance(b, Accepted) and b.state.angular_velocity_rps == (0.0, 0.0, 0.0)  # not 360 rad/s
    d = c.accel(AccelValues(3600 * 10**9 + 10 * MS, 'support', (0, 0, 0), (0.0, 0.0, 0.1)))
    assert isinstance(d, Accepted) and d.state.angular_velocity_rps[2] == pytest.approx(1e-3, rel=1e-12)


def test_every_non_finite_component_is_rejected_and_named():
    """The fast all-finite checks leave the per-field messages as they were: each component of
    each vector (and the orientation) refused alone, its field named."""
    from multistring_sim.app.conditioner import AccelValues, ImuValues, SupportConditioner, _norm
    assert _norm((3.0, 4.0, 12.0)) == 13.0 and _norm((1.0, 1.0, 1.0, 1.0)) == 2.0
    for bad in (math.nan, math.inf, -math.inf):
        for field, k in (('linear', 0), ('linear', 2), ('angular', 1)):
            c = SupportConditioner('accel')
            v = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
            v[field == 'angular'][k] = bad
            out = c.accel(AccelValues(1000 + k, 'support', tuple(v[0]), tuple(v[1])))
            assert out.counter == 'rejected_nonfinite' and f'accel.{field}' in out.reason
        for field, k in (('linear_acceleration', 1), ('angular_velocity', 0), ('orientation', 3)):
            c = SupportConditioner('imu')
            vals = {'linear_acceleration': [0.0, 0.0, 9.8], 'angular_velocity': [0.0, 0.0, 0.0],
                    'orientation': [0.0, 0.0, 0.0, 1.0]}
            vals[field][k] = bad
            out = c.imu(ImuValues(1000, 'support', tuple(vals['linear_acceleration']),
                                  tuple(vals['angular_velocity']), tuple(vals['orientation'])))
            assert out.counter == 'rejected_nonfinite' and f'non-finite {field}' in out.reason
