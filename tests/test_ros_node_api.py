"""The transport-neutral node API: parameter validation and ROS name resolution."""

import math

import pytest

from multistring_sim.errors import ConfigError
from multistring_sim.ros.node_api import (
    DEFAULT_QOS,
    SENSOR_DATA_QOS,
    ParameterSpec,
    QoS,
    Timers,
    as_qos,
    resolve_topic,
)


def test_out_of_range_double_is_refused_naming_key_value_and_range():
    spec = ParameterSpec('geometry.alpha_deg', 30.0, 'V half-angle', range=(0.0, 90.0),
                         exclusive_low=True, exclusive_high=True)
    with pytest.raises(ConfigError) as err:
        spec.check(95.0)
    assert err.value.key == 'geometry.alpha_deg'
    assert err.value.value == 95.0
    assert '(0, 90)' in err.value.allowed
    assert 'geometry.alpha_deg = 95.0' in str(err.value)


def test_exclusive_bound_refuses_the_bound_itself():
    spec = ParameterSpec('mass_kg', 1.0, range=(0.0, math.inf), exclusive_low=True)
    with pytest.raises(ConfigError):
        spec.check(0.0)
    assert spec.check(1e-6) == 1e-6


def test_integer_value_is_accepted_for_a_double_parameter_as_a_double():
    spec = ParameterSpec('mass_kg', 1.0, range=(0.0, math.inf))
    value = spec.check(2)
    assert value == 2.0 and isinstance(value, float)


def test_wrong_type_is_refused():
    with pytest.raises(ConfigError):
        ParameterSpec('mass_kg', 1.0).check('heavy')
    with pytest.raises(ConfigError):
        ParameterSpec('physics_rate_hz', 1000).check(2.5)
    with pytest.raises(ConfigError):
        ParameterSpec('use_sim_time', False).check(1)


def test_nan_is_refused_for_a_ranged_double():
    with pytest.raises(ConfigError):
        ParameterSpec('margin_warn', 0.1, range=(0.0, 1.0)).check(float('nan'))


def test_choices_refuse_other_strings():
    spec = ParameterSpec('input', 'accel', choices=('accel', 'imu'))
    assert spec.check('imu') == 'imu'
    with pytest.raises(ConfigError) as err:
        spec.check('gps')
    assert 'accel, imu' in err.value.allowed


def test_array_elements_are_each_checked_against_the_range():
    spec = ParameterSpec('geometry.rest_lengths_m', [1.0], range=(0.0, math.inf), exclusive_low=True)
    assert spec.check([1, 2.5]) == [1.0, 2.5]
    with pytest.raises(ConfigError):
        spec.check([1.0, -1.0])


def test_relative_topics_resolve_under_the_namespace_and_absolute_ones_stay():
    assert resolve_topic('mass/pose', '/crane', 'simulator') == '/crane/mass/pose'
    assert resolve_topic('mass/pose', '/', 'simulator') == '/mass/pose'
    assert resolve_topic('/diagnostics', '/crane', 'simulator') == '/diagnostics'
    assert resolve_topic('~/debug', '/crane', 'simulator') == '/crane/simulator/debug'


def test_remap_applies_before_the_namespace():
    assert resolve_topic('support/imu', '/crane', 'sim', {'support/imu': 'mru/imu'}) == '/crane/mru/imu'
    assert resolve_topic('support/imu', '/crane', 'sim', {'/crane/support/imu': '/mru'}) == '/mru'


def test_invalid_topic_name_is_refused():
    with pytest.raises(ConfigError):
        resolve_topic('mass pose', '/', 'simulator')


def test_depth_alone_means_the_default_reliable_volatile_profile():
    assert as_qos(10) == DEFAULT_QOS == QoS(10, True, False)
    assert QoS(5, False, False) == SENSOR_DATA_QOS
    with pytest.raises(ConfigError):
        QoS(depth=0)


def test_exclusive_lower_bound_is_advertised_as_the_nearest_double_inside_it():
    from multistring_sim.ros.node_api import descriptor_fields
    spec = ParameterSpec('mass_kg', 1.0, 'load mass', range=(0.0, math.inf), exclusive_low=True)
    f = descriptor_fields(spec)
    lo, hi = f.floating_point_range
    assert lo == math.nextafter(0.0, math.inf) == 5e-324 and hi == 1.7976931348623157e308
    # the inclusive ROS range [lo, hi] allows exactly the doubles the exclusive one does
    assert not (lo <= 0.0) and lo <= 5e-324 and spec.check(5e-324) == 5e-324
    assert f.additional_constraints == 'allowed: a double in (0, inf)'
    g = descriptor_fields(ParameterSpec('alpha_deg', 30.0, range=(0.0, 90.0), exclusive_low=True, exclusive_high=True))
    assert g.floating_point_range == (5e-324, math.nextafter(90.0, 0.0))
    n = descriptor_fields(ParameterSpec('n', 5, range=(0, 10), exclusive_low=True))
    assert n.integer_range == (1, 10) and n.type == 2


def test_parameters_rclpy_declares_itself_are_not_unknown_overrides():
    """A `ros2 param dump` file carries use_sim_time and start_type_description_service."""
    from multistring_sim.ros.node_api import Node

    class Bare(Node):
        use_sim_time = False
        logger = None
        msg_type = create_publisher = create_subscription = create_timer = now_ns = _spin_once = destroy = \
            lambda *a, **k: None

    node = Bare('simulator', '/', {'use_sim_time': False, 'start_type_description_service': True,
                                   'mass_kg': 2.0, 'mas_kg': 3.0})
    node.declare_parameter('mass_kg', 1.0, range=(0.0, math.inf), exclusive_low=True)
    assert node.undeclared_overrides() == {'mas_kg': 3.0}


def test_a_declared_nan_set_to_itself_is_no_change():
    """rclpy runs the on-set check at declaration: a read-only NaN (an elastic EA without default)
    must not be refused as a change of itself."""
    from multistring_sim.ros.node_api import Node, same_value

    class Bare(Node):
        use_sim_time = False
        logger = None
        msg_type = create_publisher = create_subscription = create_timer = now_ns = _spin_once = destroy = \
            lambda *a, **k: None

    assert same_value(math.nan, math.nan) and same_value([1.0, math.nan], [1.0, math.nan])
    assert not same_value(math.nan, 1.0) and not same_value([1.0], [1.0, 2.0])
    node = Bare('simulator', '/', {'strings.axial_stiffness_n': math.nan})  # as a ros2 param dump gives it
    node.declare_parameter('strings.axial_stiffness_n', math.nan, read_only=True)
    assert node.overridden_names() == set()  # NaN over a NaN default says nothing
    checked = node.check_parameter_changes({'strings.axial_stiffness_n': math.nan})
    assert math.isnan(checked['strings.axial_stiffness_n'])
    with pytest.raises(ConfigError):
        node.check_parameter_changes({'strings.axial_stiffness_n': 2e7})


def test_timers_refuse_a_bad_period_naming_it():
    timers = Timers()
    for bad in (0, -1.0, float('nan'), '0.1', None):
        with pytest.raises(ConfigError, match='timer period_s'):
            timers.create(bad, lambda: None, 0)  # type: ignore[arg-type]
    assert timers == []


def test_timers_skip_missed_periods_on_their_phase_and_honour_a_cancel_between_calls():
    calls: list[str] = []
    timers = Timers()
    a = timers.create(0.010, lambda: calls.append('a'), now_ns=1_000)  # due at 10_001_000, then every 10 ms
    b = timers.create(0.004, lambda: (calls.append('b'), a.cancel()), now_ns=0)  # due at 4_000_000
    assert timers.next_ns(default_ns=-1) == 4_000_000
    now = 35_000_000  # b missed 4, 8, ..., 32 ms; a missed 10.001, 20.001, 30.001 ms
    due = timers.due(now)
    assert due == [a, b]
    assert timers.fire(a, now) and b.next_ns == 4_000_000
    assert a.next_ns == 40_001_000  # the phase kept: one call, the next on the grid past now
    assert timers.fire(b, now) and b.next_ns == 36_000_000 and a.cancelled
    assert not timers.fire(a, 50_000_000) and calls == ['a', 'b']  # cancelled: no more calls
    assert timers.due(50_000_000) == [b] and timers.next_ns(default_ns=-1) == 36_000_000
    assert not timers.fire(b, 35_999_999)  # not due yet
    assert Timers().next_ns(default_ns=7) == 7


def test_timers_restart_from_the_clock_that_jumped_back_as_rcl_does():
    timers = Timers()
    t = timers.create(0.010, lambda: None, now_ns=100_000_000)  # last call (or creation) 100 ms, next 110 ms
    timers.clock_moved(100_000_000, 105_000_000)  # forward: nothing changes
    assert t.next_ns == 110_000_000
    timers.clock_moved(105_000_000, 100_000_000)  # back, but the last call (100 ms) is not in the future
    assert t.next_ns == 110_000_000
    timers.clock_moved(100_000_000, 20_000_000)  # back past the last call: the period afresh from now
    assert t.next_ns == 30_000_000
    timers.restart(t, 0.002, now_ns=21_000_000)
    assert (t.period_ns, t.next_ns) == (2_000_000, 23_000_000)
