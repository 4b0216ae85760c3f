"""A simulator node on the in-memory transport, driven sample by sample and clock tick by clock tick."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from multistring_sim.ros.memory_transport import DEFAULT_SYSTEM_START_NS, MemoryBus, MemoryNode
from multistring_sim.ros.simulator_node import SimulatorNode

V30 = {'geometry.preset': 'two_string', 'geometry.alpha_deg': 30.0, 'geometry.drop_m': 1.0, 'mass_kg': 2.0}
PERIOD_NS = 10_000_000  # publish_rate_hz 100
NOW_NS = DEFAULT_SYSTEM_START_NS
OK, WARN, ERROR = 0, 1, 2
#: diagnostics_rate_hz that puts /diagnostics on every tick (the default is 1 Hz): the tests read each.
EVERY_TICK = 10000.0


class Rig:
    """One simulator node and what it published (``bus``)."""

    def __init__(self, params: Mapping[str, Any] | None = None, *, sim_time: bool = True,
                 base: Mapping[str, Any] = V30) -> None:
        self.bus = MemoryBus()
        overrides = {'use_sim_time': sim_time, 'diagnostics_rate_hz': EVERY_TICK, **base, **(params or {})}
        self.node = MemoryNode('simulator', parameter_overrides=overrides, bus=self.bus)
        self.app = SimulatorNode(self.node)
        self.A = self.node.msg_type('geometry_msgs/msg/AccelStamped')
        self.I = self.node.msg_type('sensor_msgs/msg/Imu')

    def accel(self, stamp_ns: int, linear: Sequence[float] = (0.0, 0.0, 0.0),
              angular: Sequence[float] = (0.0, 0.0, 0.0), frame_id: str = 'support') -> None:
        m = self.A()
        m.header.frame_id = frame_id
        m.header.stamp = self.node.time_msg(stamp_ns)
        m.accel.linear.x, m.accel.linear.y, m.accel.linear.z = (float(c) for c in linear)
        m.accel.angular.x, m.accel.angular.y, m.accel.angular.z = (float(c) for c in angular)
        self.node.deliver('support/accel', m)
        self.node.spin_once()

    def imu(self, stamp_ns: int, specific_force: Sequence[float] = (0.0, 0.0, 9.81),
            angular_velocity: Sequence[float] = (0.0, 0.0, 0.0),
            orientation_xyzw: Sequence[float] | None = None, frame_id: str = 'support') -> None:
        m = self.I()
        m.header.frame_id = frame_id
        m.header.stamp = self.node.time_msg(stamp_ns)
        m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = specific_force
        m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = angular_velocity
        if orientation_xyzw is None:
            m.orientation_covariance[0] = -1.0
        else:
            o = m.orientation
            o.x, o.y, o.z, o.w = orientation_xyzw
        self.node.deliver('support/imu', m)
        self.node.spin_once()

    def clock(self, t_ns: int) -> None:
        self.node.advance_clock_to(t_ns)

    def run_accel(self, t0_ns: int, n: int, linear: Sequence[float] = (0.0, 0.0, 0.0)) -> None:
        """``n`` periods: a sample stamped at each period, then the clock to it (lock step)."""
        for k in range(n):
            t = t0_ns + k * PERIOD_NS
            self.accel(t, linear)
            self.clock(t)

    # -- outputs ----------------------------------------------------------------------------------
    def poses(self) -> list[Any]:
        return self.bus.messages('/mass/pose')

    def diagnostics(self) -> list[Any]:
        return self.bus.messages('/diagnostics')

    def last_status(self) -> Any:
        return self.bus.last('/diagnostics').status[0]

    def last_values(self) -> dict[str, str]:
        return {kv.key: kv.value for kv in self.last_status().values}

    def last_level(self) -> int:
        return int(self.last_status().level)

    def counts(self) -> dict[str, int]:
        return {k.removeprefix('input_'): int(v) for k, v in self.last_values().items()
                if k.startswith('input_') and k not in ('input_age_s',) and v.isdigit()}


def stamp_s(msg: Any) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def finite_pose(msg: Any) -> bool:
    p = msg.pose.position
    return all(math.isfinite(c) for c in (p.x, p.y, p.z))
