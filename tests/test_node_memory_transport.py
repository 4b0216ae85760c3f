"""The in-memory transport: delivery, latching, the manual clocks and their timers (as the DDS executor)."""

from __future__ import annotations

from multistring_sim.ros.memory_transport import MemoryBus, MemoryNode, msg_type
from multistring_sim.ros.node_api import LATCHED_QOS


def test_messages_have_rclpy_defaults_and_constants():
    q = msg_type('geometry_msgs/msg/Quaternion')()
    assert (q.x, q.y, q.z, q.w) == (0.0, 0.0, 0.0, 1.0)
    imu = msg_type('sensor_msgs/msg/Imu')()
    assert imu.orientation_covariance == [0.0] * 9 and imu.header.frame_id == ''
    assert msg_type('diagnostic_msgs/msg/DiagnosticStatus').WARN == 1


def test_published_messages_reach_subscribers_on_spin_in_order_and_are_logged():
    bus = MemoryBus()
    a = MemoryNode('a', '/ns', bus=bus)
    b = MemoryNode('b', '/ns', bus=bus)
    got = []
    b.create_subscription('std_msgs/msg/Float64', 'x', lambda m: got.append(m.data))
    pub = a.create_publisher('std_msgs/msg/Float64', 'x')
    F = a.msg_type('std_msgs/msg/Float64')
    pub.publish(F(data=1.0))
    pub.publish(F(data=2.0))
    assert got == []  # queued until the subscriber's node spins
    assert b.spin_once() == 2 and got == [1.0, 2.0]
    assert [m.data for m in bus.messages('/ns/x')] == [1.0, 2.0] and pub.matched_count() == 1


def test_a_latched_topic_reaches_a_late_subscriber():
    bus = MemoryBus()
    a = MemoryNode('a', bus=bus)
    F = a.msg_type('std_msgs/msg/Float64')
    a.create_publisher('std_msgs/msg/Float64', '/static', LATCHED_QOS).publish(F(data=3.0))
    b = MemoryNode('b', bus=bus)
    got = []
    b.create_subscription('std_msgs/msg/Float64', '/static', lambda m: got.append(m.data), LATCHED_QOS)
    b.spin_once()
    assert got == [3.0]


def test_sim_time_timers_fire_once_per_clock_update_and_not_before_the_first_clock():
    n = MemoryNode('t', parameter_overrides={'use_sim_time': True})
    fired = []
    n.create_timer(0.01, lambda: fired.append(n.now_ns()))
    assert n.now_ns() == 0
    n.spin_once()
    n.advance_clock_to(35_000_000)  # three periods passed: one callback, as rcl does
    n.spin_once()  # no clock update: nothing
    n.advance_clock_to(40_000_000)
    assert fired == [35_000_000, 40_000_000]


def test_system_clock_timers_skip_missed_periods_keeping_their_phase():
    n = MemoryNode('t', system_start_ns=0)
    fired = []
    n.create_timer(0.01, lambda: fired.append(n.now_ns()))
    n.advance_clock_to(35_000_000)
    n.advance_clock_to(39_000_000)
    n.advance_clock_to(40_000_000)
    assert fired == [35_000_000, 40_000_000]


def test_destroyed_nodes_get_nothing_more():
    bus = MemoryBus()
    a, b = MemoryNode('a', bus=bus), MemoryNode('b', bus=bus)
    got = []
    b.create_subscription('std_msgs/msg/Float64', '/x', got.append)
    b.destroy()
    a.create_publisher('std_msgs/msg/Float64', '/x').publish(a.msg_type('std_msgs/msg/Float64')(data=1.0))
    assert b.spin_once() == 0 and got == [] and bus.subscriptions('/x') == []
