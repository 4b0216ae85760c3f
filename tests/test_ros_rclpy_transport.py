"""The same node on rclpy (Jazzy).  rclpy cannot be installed with pip: these tests run where a
ROS 2 Jazzy environment is sourced and skip otherwise."""

import math
import os

import pytest

rclpy = pytest.importorskip('rclpy', reason='rclpy is not importable: source a ROS 2 Jazzy environment '
                                            '(/opt/ros/jazzy/setup.bash) to run the rclpy transport tests')

from multistring_sim.errors import ConfigError  # noqa: E402
from multistring_sim.ros.args import parse_command_line  # noqa: E402
from multistring_sim.testing import running_simulator  # noqa: E402
from tests.dds_domains import allocate_domain_id  # noqa: E402

pytestmark = pytest.mark.rclpy


@pytest.fixture
def rclpy_node():
    from multistring_sim.ros.transport_rclpy import RclpyNode
    nodes = []

    def make(*ros_args, name='simulator'):
        n = RclpyNode(name, '/', parse_command_line(['--transport', 'rclpy', '--ros-args', *ros_args]))
        nodes.append(n)
        return n
    yield make
    for n in nodes:
        n.destroy()


def test_descriptor_carries_description_and_floating_point_range(rclpy_node):
    node = rclpy_node()
    node.declare_parameter('margin_warn', 0.1, 'WARN below this margin', range=(0.0, 1.0))
    d = node._ros.describe_parameter('margin_warn')
    assert d.description == 'WARN below this margin'
    assert (d.floating_point_range[0].from_value, d.floating_point_range[0].to_value) == (0.0, 1.0)


def test_out_of_range_override_is_refused_at_declaration(rclpy_node):
    node = rclpy_node('-p', 'geometry.alpha_deg:=95.0')
    with pytest.raises(ConfigError) as err:
        node.declare_parameter('geometry.alpha_deg', 30.0, range=(0.0, 90.0), exclusive_low=True,
                               exclusive_high=True)
    assert err.value.key == 'geometry.alpha_deg'


def test_run_time_out_of_range_set_is_refused_with_a_reason(rclpy_node):
    """rclpy's own range check answers first (its wording); what the descriptor cannot express
    (choices) is refused by the node's check, with the key, value and what is allowed."""
    from rclpy.parameter import Parameter
    node = rclpy_node()
    node.declare_parameter('margin_warn', 0.1, range=(0.0, 1.0))
    node.declare_parameter('input', 'accel', choices=('accel', 'imu'))
    (result,) = node._ros.set_parameters([Parameter('margin_warn', value=1.5)])
    assert not result.successful
    assert result.reason == 'Parameter margin_warn out of range Min: 0.0, Max: 1.0, value: 1.5'
    assert node._ros.get_parameter('margin_warn').value == 0.1
    (result,) = node._ros.set_parameters([Parameter('input', value='gps')])
    assert not result.successful and result.reason == "input = 'gps' is invalid: expected a string in {accel, imu}"


def test_exclusive_lower_bound_is_advertised_and_enforced_by_rclpy(rclpy_node):
    from rclpy.parameter import Parameter
    node = rclpy_node()
    node.declare_parameter('mass_kg', 1.0, 'load mass', range=(0.0, float('inf')), exclusive_low=True)
    d = node._ros.describe_parameter('mass_kg')
    assert d.floating_point_range[0].from_value == 5e-324  # the smallest double > 0
    assert d.additional_constraints == 'allowed: a double in (0, inf)'
    (result,) = node._ros.set_parameters([Parameter('mass_kg', value=0.0)])
    assert not result.successful and result.reason.startswith('Parameter mass_kg out of range Min: 5e-324')
    (result,) = node._ros.set_parameters([Parameter('mass_kg', value=1e-300)])
    assert result.successful


@pytest.mark.skipif(os.environ.get('RMW_IMPLEMENTATION', 'rmw_cyclonedds_cpp') not in
                    ('rmw_cyclonedds_cpp', 'rmw_fastrtps_cpp'), reason='needs a DDS rmw')
def test_simulator_on_rclpy_at_rest_carries_mg_over_two_cos_alpha():
    params = {'geometry.alpha_deg': 30.0, 'mass_kg': 2.0}
    with running_simulator(params, domain_id=allocate_domain_id(), transport='rclpy') as sim:
        ticks = sim.run_accel(lambda t: (0.0, 0.0, 0.0), until_s=0.2)
    assert ticks[-1].tensions_n['s1'] == pytest.approx(2.0 * 9.81 / (2 * math.cos(math.radians(30))), rel=1e-9)


def test_read_only_nan_parameter_declares_on_rclpy(rclpy_node):
    node = rclpy_node()
    assert math.isnan(node.declare_parameter('strings.axial_stiffness_n', math.nan, read_only=True))
    assert math.isnan(node._ros.get_parameter('strings.axial_stiffness_n').value)


def test_restart_timer_gives_the_rclpy_timer_its_new_period_from_now(rclpy_node):
    """RclpyNode.restart_timer (the simulator's publish_on_input fallback): the rclpy timer's period becomes
    period_s and its next call is period_s from now (reset), not the old period's."""
    node = rclpy_node()
    calls = []
    timer = node.create_timer(0.01, lambda: calls.append(1))
    node.restart_timer(timer, 0.5)
    assert timer.timer_period_ns == 500_000_000
    assert 0.4 < timer.time_until_next_call() * 1e-9 <= 0.5
    _spin_for(node, 0.1)  # the old 10 ms period would have called it ~10 times
    assert calls == []
    node.restart_timer(timer, 0.01)
    assert timer.timer_period_ns == 10_000_000
    _spin_for(node, 0.1)
    assert len(calls) >= 3


def _spin_for(node, seconds):
    import time
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        node._spin_once(0.005)


@pytest.mark.skipif(os.environ.get('RMW_IMPLEMENTATION', 'rmw_cyclonedds_cpp') not in
                    ('rmw_cyclonedds_cpp', 'rmw_fastrtps_cpp'), reason='needs a DDS rmw')
def test_simulator_on_rclpy_with_publish_on_input_carries_mg_over_two_cos_alpha():
    """publish_on_input on rclpy: the ticks on input re-arm the rclpy timer (restart_timer) and the node runs."""
    params = {'geometry.alpha_deg': 30.0, 'mass_kg': 2.0, 'publish_on_input': True}
    with running_simulator(params, domain_id=allocate_domain_id(), transport='rclpy') as sim:
        ticks = sim.run_accel(lambda t: (0.0, 0.0, 0.0), until_s=0.2)
    assert ticks[-1].tensions_n['s1'] == pytest.approx(2.0 * 9.81 / (2 * math.cos(math.radians(30))), rel=1e-9)
