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


def test_timers_restart_after_the_clock_jumps_back_as_rcl_and_the_dds_transport():
    """/clock going back (a bag replayed from its start) makes a timer whose last call is now ahead start
    afresh from the new time, one period later -- the DDS transport's rule (d074ca7), rcl's -- instead of
    staying silent until the clock passes the old time; the same numbers as the DDS transport's test."""
    n = MemoryNode('t', parameter_overrides={'use_sim_time': True})
    calls = []
    timer = n.create_timer(0.1, lambda: calls.append(n.now_ns()))
    for k in range(1, 11):
        n.advance_clock_to(k * 50_000_000)  # 0.05 .. 0.5 s: calls at 0.1, 0.2, ..., 0.5
    assert calls == [k * 100_000_000 for k in range(1, 6)]
    n.advance_clock_to(3_600_000_000_000)  # an hour ahead: one call (missed periods skipped), phase kept
    assert len(calls) == 6 and timer.next_ns == 3_600_100_000_000
    n.advance_clock_to(20_000_000)  # back to 0.02 s: the next call at 0.12 s
    assert timer.next_ns == 120_000_000
    n.advance_clock_to(110_000_000)
    assert len(calls) == 6
    n.advance_clock_to(120_000_000)
    assert calls[-1] == 120_000_000 and len(calls) == 7
    n.advance_clock_to(150_000_000)  # a step forward is no jump back: nothing reset
    assert timer.next_ns == 220_000_000


def test_system_clock_timers_restart_when_the_manual_clock_is_set_back():
    """The manual system clock set earlier: the timers carry on one period after the new time (a real
    node's timers run on the steady clock, which a wall-clock change does not stop)."""
    n = MemoryNode('t', system_start_ns=0)
    fired = []
    timer = n.create_timer(0.01, lambda: fired.append(n.now_ns()))
    n.advance_clock_to(50_000_000)
    assert fired == [50_000_000] and timer.next_ns == 60_000_000
    n.advance_clock_to(5_000_000)
    assert timer.next_ns == 15_000_000
    n.advance_clock_to(15_000_000)
    assert fired == [50_000_000, 15_000_000]
