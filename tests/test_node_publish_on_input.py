"""publish_on_input: each accepted sample ticks at once, to the sample's time (not past it on the held sample)."""

from __future__ import annotations

import math

from multistring_sim.app.conditioner import ns_to_s
from multistring_sim.physics.kinematics import SampledSupport, SupportState
from multistring_sim.physics.simulation import Simulation
from multistring_sim.ros.memory_transport import DEFAULT_SYSTEM_START_NS, MemoryNode, msg_type
from multistring_sim.ros.node_api import stamp_ns
from multistring_sim.ros.simulator_node import SimulatorNode

G = 9.81


def test_each_input_gives_one_pose_stamped_with_it_exactly_as_the_core_advanced_to_the_samples() -> None:
    node = MemoryNode('simulator', parameter_overrides={
        'geometry.alpha_deg': 30.0, 'mass_kg': 2.0, 'physics_rate_hz': 1000.0, 'publish_rate_hz': 100.0,
        'publish_on_input': True, 'swl_n': 1e6})
    app = SimulatorNode(node)
    A = msg_type('geometry_msgs/msg/AccelStamped')
    amp = 1.3 * G * math.tan(math.radians(30.0))  # above the stability limit: the load swings
    start = DEFAULT_SYSTEM_START_NS
    stamps, accels = [], []
    for k in range(60):
        t_ns = start + k * 10_000_000
        a = amp * math.sin(2 * math.pi * 0.5 * k * 0.01)
        m = A()
        m.header.frame_id = 'support'
        m.header.stamp = node.time_msg(t_ns)
        m.accel.linear.x = a
        node.system_clock_ns = t_ns + 300_000  # received 0.3 ms after its stamp
        node.deliver('support/accel', m)
        node.spin_once()
        stamps.append(t_ns)
        accels.append(a)
    poses = node.bus.messages('/mass/pose')
    assert [stamp_ns(p.header.stamp) for p in poses] == stamps  # one per input, stamped with it
    support = SampledSupport(gravity_mps2=app.config.scenario.gravity_mps2)
    sim = Simulation(app.config.scenario, support, app.config.settings)
    g = (0.0, 0.0, -app.config.scenario.gravity_mps2)
    for t_ns, a, pose in zip(stamps, accels, poses, strict=True):
        t_s = ns_to_s(t_ns - start)
        support.append(t_s, SupportState((a, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), g))
        x = sim.advance_to(t_s).position_m
        p = pose.pose.position
        assert (p.x, p.y, p.z) == (x[0], x[1], x[2])
    assert abs(poses[-1].pose.position.x) > 1e-3, 'the load swings: the comparison is not of a load at rest'
    node.destroy()


def _deliver_at_rest(node: MemoryNode, count: int, period_ns: int) -> None:
    """``count`` support/accel samples of a support at rest, one a period from the system clock's start, each
    received 0.3 ms after its stamp and spun at once."""
    A = msg_type('geometry_msgs/msg/AccelStamped')
    for k in range(count):
        m = A()
        m.header.frame_id = 'support'
        m.header.stamp = node.time_msg(DEFAULT_SYSTEM_START_NS + k * period_ns)
        node.system_clock_ns = DEFAULT_SYSTEM_START_NS + k * period_ns + 300_000
        node.deliver('support/accel', m)
        node.spin_once()


def test_the_timer_ticks_only_after_two_publish_periods_without_a_sample() -> None:
    """A sample a little late is waited for: within two publish periods of the latest sample the timer does not
    tick (after one, its tick on the held sample ran just ahead of the late sample and kept it waiting); after
    two it ticks at its period, so a stalled input still gets its outputs."""
    node = MemoryNode('simulator', parameter_overrides={
        'geometry.alpha_deg': 30.0, 'mass_kg': 2.0, 'physics_rate_hz': 1000.0, 'publish_rate_hz': 100.0,
        'publish_on_input': True, 'swl_n': 1e6})
    app = SimulatorNode(node)
    start = DEFAULT_SYSTEM_START_NS
    period = 10_000_000
    _deliver_at_rest(node, 5, period)
    last_rx = start + 4 * period + 300_000
    ticks = app._tick_count
    assert ticks == 5  # one per sample
    for t in range(last_rx + period // 2, last_rx + 2 * period, period // 2):  # 0.5 .. 1.5 periods: waited for
        node.advance_clock_to(t)
    assert app._tick_count == ticks
    node.advance_clock_to(last_rx + 2 * period)  # two periods without a sample: the timer ticks
    assert app._tick_count == ticks + 1
    node.advance_clock_to(last_rx + 3 * period)  # and then at its period
    assert app._tick_count == ticks + 2
    poses = node.bus.messages('/mass/pose')
    assert len(poses) == ticks + 2 and stamp_ns(poses[-1].header.stamp) > start + 4 * period
    node.destroy()


def _pose_then_twist_gaps_s(yield_s: float, timer_ticks: int = 0) -> tuple[list[float], list[float]]:
    """Wall seconds from each tick's pose written to its twist written: ticks on input, then timer ticks."""
    import time
    node = MemoryNode('simulator', parameter_overrides={
        'geometry.alpha_deg': 30.0, 'mass_kg': 2.0, 'physics_rate_hz': 1000.0, 'publish_rate_hz': 100.0,
        'publish_on_input': True, 'swl_n': 1e6, 'pose_yield_s': yield_s})
    app = SimulatorNode(node)
    written: list[tuple[str, float]] = []
    for name in ('pub_pose', 'pub_twist'):
        pub = getattr(app, name)
        publish = pub.publish

        def recorded(msg: object, publish: object = publish, name: str = name) -> None:
            publish(msg)  # type: ignore[operator]
            written.append((name, time.perf_counter()))
        pub.publish = recorded
    start, period = DEFAULT_SYSTEM_START_NS, 10_000_000
    _deliver_at_rest(node, 4, period)
    on_input = len(written)
    for j in range(timer_ticks):
        node.advance_clock_to(start + (5 + j) * period + 300_000)
    node.destroy()

    def gaps(rows: list[tuple[str, float]]) -> list[float]:
        assert [n for n, _ in rows] == ['pub_pose', 'pub_twist'] * (len(rows) // 2)
        return [rows[i + 1][1] - rows[i][1] for i in range(0, len(rows), 2)]
    return gaps(written[:on_input]), gaps(written[on_input:])


def test_pose_yield_s_pauses_between_the_pose_and_the_other_outputs_of_a_tick_on_input_only() -> None:
    """After the pose of a tick on input the node sleeps pose_yield_s before the other outputs (a pose reader on
    the same core runs first); a timer's tick does not pause, nor does any tick with 0."""
    on_input, timer = _pose_then_twist_gaps_s(0.01, timer_ticks=3)
    assert len(on_input) == 4 and len(timer) >= 2
    assert min(on_input) >= 0.01  # the sleep's whole length (the largest allowed) between the two writes
    assert max(timer) < 0.01  # ~0.05 ms of building: a 10 ms pause would show
    off, _ = _pose_then_twist_gaps_s(0.0)
    assert len(off) == 4 and max(off) < 0.01


def test_pose_yield_s_outside_0_to_10_ms_is_refused_naming_it() -> None:
    import pytest

    from multistring_sim.errors import ConfigError
    for bad in (-1e-4, 0.02, math.nan):
        with pytest.raises(ConfigError, match='pose_yield_s'):
            SimulatorNode(MemoryNode('simulator', parameter_overrides={
                'geometry.alpha_deg': 30.0, 'publish_on_input': True, 'pose_yield_s': bad}))


def _on_input_node() -> tuple[MemoryNode, SimulatorNode]:
    node = MemoryNode('simulator', parameter_overrides={
        'geometry.alpha_deg': 30.0, 'mass_kg': 2.0, 'physics_rate_hz': 1000.0, 'publish_rate_hz': 100.0,
        'publish_on_input': True, 'swl_n': 1e6})
    return node, SimulatorNode(node)


def _spin_at(node: MemoryNode, t_ns: int) -> int:
    """The clock moved to ``t_ns`` and one spin: the callbacks it ran (here only timers: nothing is queued)."""
    node.system_clock_ns = t_ns
    return node.spin_once()


def test_the_timer_is_a_fallback_that_never_fires_while_inputs_flow() -> None:
    """publish_on_input: each tick on input re-arms the timer ON_INPUT_TIMER_PERIODS publish periods ahead, so with
    a sample every period it never fires (before, it woke the node every period and returned at once); the clock
    looked at every quarter period between the samples."""
    node, app = _on_input_node()
    period = 10_000_000
    fired = 0
    for k in range(20):
        _deliver_at_rest_one(node, k, period)
        for q in (1, 2, 3):
            fired += _spin_at(node, DEFAULT_SYSTEM_START_NS + k * period + 300_000 + q * period // 4)
    assert fired == 0 and app._tick_count == 20
    node.destroy()


def _deliver_at_rest_one(node: MemoryNode, k: int, period_ns: int) -> None:
    A = msg_type('geometry_msgs/msg/AccelStamped')
    m = A()
    m.header.frame_id = 'support'
    m.header.stamp = node.time_msg(DEFAULT_SYSTEM_START_NS + k * period_ns)
    node.system_clock_ns = DEFAULT_SYSTEM_START_NS + k * period_ns + 300_000
    node.deliver('support/accel', m)
    assert node.spin_once() == 1  # the sample's callback, no timer


def test_the_fallback_ticks_exactly_two_periods_after_the_last_input_then_each_period_until_the_next() -> None:
    """No sample for ON_INPUT_TIMER_PERIODS publish periods: the first timer tick exactly then (not somewhere in
    [2, 3) periods), then one a period; the next sample re-arms the timer (no tick until two periods after it)."""
    from multistring_sim.ros.simulator_node import ON_INPUT_TIMER_PERIODS
    node, app = _on_input_node()
    period = 10_000_000
    for k in range(5):
        _deliver_at_rest_one(node, k, period)
    rx = DEFAULT_SYSTEM_START_NS + 4 * period + 300_000
    fallback = ON_INPUT_TIMER_PERIODS * period
    step = period // 40
    assert sum(_spin_at(node, t) for t in range(rx + step, rx + fallback, step)) == 0
    ticks = app._tick_count
    assert _spin_at(node, rx + fallback) == 1 and app._tick_count == ticks + 1
    assert _spin_at(node, rx + fallback + period - 1) == 0
    for j in (1, 2, 3):
        assert _spin_at(node, rx + fallback + j * period) == 1 and app._tick_count == ticks + 1 + j
    _deliver_at_rest_one(node, 9, period)  # the input resumes (its stamp after the ticks on the held sample)
    rx2 = DEFAULT_SYSTEM_START_NS + 9 * period + 300_000
    ticks = app._tick_count
    assert sum(_spin_at(node, t) for t in range(rx2 + step, rx2 + fallback, step)) == 0
    assert _spin_at(node, rx2 + fallback) == 1 and app._tick_count == ticks + 1
    node.destroy()
