"""Input hygiene, plausibility limits and physics-failure restarts of the node (issue 9.2, 9.5), in process."""

from __future__ import annotations

import math

import pytest

from multistring_sim.errors import ConfigError, SimulationError
from tests.node_helpers import ERROR, OK, PERIOD_NS, WARN, Rig, finite_pose

G = 9.81


def test_waiting_diagnostics_carry_no_nan_margin_nor_infinite_age():
    """Issue 9.5: the waiting state showed margin: nan and input_age_s: inf."""
    rig = Rig()
    rig.clock(PERIOD_NS)
    values = rig.last_values()
    assert rig.last_level() == WARN and 'waiting for input' in rig.last_status().message
    assert 'margin' not in values
    assert values['input_age_s'] == 'none' and values['mode'] == 'waiting'
    assert not rig.poses()


@pytest.mark.parametrize('value', [1e300, -1e300, 60 * G])
def test_accelerations_beyond_50_g_are_rejected_as_implausible_and_outputs_go_on(value):
    """Before: five samples of 1e300 m/s^2 -> 'physics failed' and no output ever again."""
    rig = Rig()
    rig.run_accel(PERIOD_NS, 5)
    for k in range(5, 10):
        rig.accel(k * PERIOD_NS + 1, (value, 0.0, 0.0))
    rig.clock(10 * PERIOD_NS)
    assert rig.app.counts.rejected_implausible == 5
    assert 'plausibility limit 490.3' in rig.last_status().message
    rig.run_accel(11 * PERIOD_NS, 20)
    assert len(rig.poses()) == 5 + 1 + 20 and all(finite_pose(p) for p in rig.poses())  # a pose every tick
    assert rig.last_level() == OK
    assert rig.app.restarts == 0


def test_two_imu_samples_one_nanosecond_apart_with_a_gyro_step_are_rejected_not_fatal():
    """Before: 1 rad/s in 1 ns = 1e9 rad/s^2 of angular acceleration broke the core for good."""
    rig = Rig({'input': 'imu'})
    for k in range(1, 6):
        rig.imu(k * PERIOD_NS)
        rig.clock(k * PERIOD_NS)
    rig.imu(5 * PERIOD_NS + 1, angular_velocity=(1.0, 0.0, 0.0))
    assert rig.app.counts.rejected_implausible == 1
    assert 'angular acceleration 1e+09 rad/s^2' in rig.app._rejected_reason
    for k in range(6, 30):
        rig.imu(k * PERIOD_NS)
        rig.clock(k * PERIOD_NS)
    assert len(rig.poses()) == 29 and all(finite_pose(p) for p in rig.poses())
    assert rig.app.restarts == 0


def test_angular_rate_beyond_the_limit_is_rejected():
    rig = Rig({'input': 'imu', 'max_angular_rate_rps': 5.0})
    rig.clock(1)
    rig.imu(PERIOD_NS, angular_velocity=(0.0, 0.0, 6.0))
    assert rig.app.counts.rejected_implausible == 1 and rig.app.sim is None


def test_nan_quaternion_is_reported_with_the_quaternion():
    """Issue 9.5: the NaN orientation was reported with the acceleration's values."""
    rig = Rig({'input': 'imu'})
    rig.clock(1)
    rig.imu(PERIOD_NS, orientation_xyzw=(math.nan, 0.0, 0.0, 1.0))
    assert rig.app.counts.rejected_nonfinite == 1
    assert rig.app._rejected_reason == 'support/imu: non-finite orientation (nan, 0, 0, 1)'


def test_non_unit_quaternion_and_wrong_frame_are_counted_by_reason():
    rig = Rig({'input': 'imu'})
    rig.imu(PERIOD_NS, orientation_xyzw=(0.0, 0.0, 0.0, 2.0))
    rig.imu(2 * PERIOD_NS, frame_id='base_link')
    rig.clock(2 * PERIOD_NS)
    c = rig.counts()
    assert c['rejected_orientation'] == 1 and c['rejected_frame'] == 1 and c['accepted'] == 0
    assert "frame_id 'base_link', expected 'support'" in rig.last_status().message


def test_duplicate_and_out_of_order_samples_are_dropped_and_counted():
    rig = Rig()
    rig.clock(1)
    rig.accel(2 * PERIOD_NS)
    rig.accel(2 * PERIOD_NS)
    rig.accel(PERIOD_NS)
    c = rig.app.counts
    assert (c.accepted, c.dropped_duplicate, c.dropped_out_of_order) == (1, 1, 1)


def test_samples_of_the_other_input_are_counted_as_ignored():
    rig = Rig({'input': 'accel'})
    rig.clock(1)
    rig.imu(PERIOD_NS)
    assert rig.app.counts.ignored == 1 and rig.app.counts.accepted == 0


def test_a_physics_failure_restarts_from_the_last_good_state_with_the_next_good_input(monkeypatch):
    """Before: 'physics failed' and no state output ever again."""
    rig = Rig()
    a = 1.3 * G * math.tan(math.radians(30.0))  # beyond the V's limit: the load swings
    rig.run_accel(PERIOD_NS, 30, (a, 0.0, 0.0))
    good = rig.poses()[-1].pose.position
    sim = rig.app.sim
    real_advance = sim.advance_to
    failures = []

    def fail_twice(t_s):  # the core refuses two ticks (it stays at its last good state), then works again
        if len(failures) < 2:
            failures.append(t_s)
            raise SimulationError('no complementary solution', sim.t_s)
        return real_advance(t_s)
    monkeypatch.setattr(sim, 'advance_to', fail_twice)
    rig.clock(31 * PERIOD_NS)
    st = rig.last_status()
    assert st.level == ERROR and 'physics failed' in st.message and 'no complementary solution' in st.message
    n = len(rig.poses())
    rig.clock(32 * PERIOD_NS)  # no input yet: still failed, no state output (and the core is not asked)
    assert len(rig.poses()) == n and len(failures) == 1
    rig.accel(33 * PERIOD_NS, (a, 0.0, 0.0))
    rig.clock(33 * PERIOD_NS)
    assert rig.app.restarts == 1
    assert len(rig.poses()) == n  # restarted at the sample's time; this tick's advance fails once more
    rig.accel(34 * PERIOD_NS, (a, 0.0, 0.0))
    rig.clock(34 * PERIOD_NS)
    assert rig.app.restarts == 2 and len(rig.poses()) == n + 1  # outputs resume with this good input
    st = rig.last_status()
    # t from the first sample (stamped 0.01 s): the sample stamped 0.34 s is t = 0.33 s
    assert st.level == ERROR and 'restarted at t = 0.330000 s from the last good state' in st.message
    p = rig.poses()[-1].pose.position
    assert math.dist((p.x, p.y, p.z), (good.x, good.y, good.z)) < 0.05  # from where it was, not from rest
    rig.run_accel(36 * PERIOD_NS, 5, (a, 0.0, 0.0))
    assert rig.last_values()['physics_restarts'] == '2'
    assert 'restarted' not in rig.last_status().message  # said once


def test_a_tension_above_the_safe_working_load_is_an_error():
    rig = Rig({'swl_n': 5.0})
    rig.run_accel(PERIOD_NS, 3)
    assert rig.last_level() == ERROR and 'tension above swl_n 5 N on s1, s2' in rig.last_status().message


def test_live_parameter_changes_apply_and_read_only_ones_are_refused():
    rig = Rig()
    rig.run_accel(PERIOD_NS, 2)
    rig.node.set_parameters({'swl_n': 5.0})
    rig.run_accel(3 * PERIOD_NS, 1)
    assert rig.last_level() == ERROR
    with pytest.raises(ConfigError) as err:
        rig.node.set_parameters({'mass_kg': 3.0})
    assert 'read-only' in err.value.allowed
    with pytest.raises(ConfigError) as err:
        rig.node.set_parameters({'margin_warn': 2.0})
    assert err.value.key == 'margin_warn'


@pytest.mark.parametrize(('key', 'value'), [('catch_up_limit_s', 0.0), ('tick_budget_s', 2.0),
                                            ('future_tolerance_s', -1.0), ('max_accel_mps2', 0.0),
                                            ('diagnostics_rate_hz', 0.0), ('load_frame_id', '')])
def test_run_time_parameters_out_of_range_are_refused_naming_the_key(key, value):
    with pytest.raises(ConfigError) as err:
        Rig({key: value})
    assert err.value.key == key
