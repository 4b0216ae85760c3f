"""The motion player node: a bag's support motion (or a scenario's) onto the support topics.

    motion_player [--transport dds|rclpy] --ros-args -p bag_path:=/data/run1 -p rate:=2.0 \\
                  -p publish_clock:=true -r __ns:=/lars

Sources (exactly one):

* ``bag_path``: the ``support/accel`` (AccelStamped) and ``support/imu`` (Imu) messages of a bag
  (``source_namespace`` picks the simulator when the bag holds several), published on the
  player's own ``support/accel`` / ``support/imu`` with their recorded values and frame;
* ``scenario_file``: the ``support:`` motion source of a scenario YAML
  (:mod:`multistring_sim.motion`), sampled at ``sample_rate_hz`` for ``duration_s``, published on
  both topics (frame ``frame_id``).

Timing: the player's play time runs at ``rate`` times real time from the first message
(``rate`` 1 = real time, 2 = twice as fast); a timer every ``1 / tick_rate_hz`` publishes every
message whose time has come, in time order.

* ``publish_clock:=true``: the messages keep their recorded stamps (a scenario's are
  ``t_s`` from 0) and ``/clock`` follows them -- a simulator with ``use_sim_time`` follows the
  recording, at any ``rate``.  Each tick publishes the messages due, then ``/clock``.
* ``publish_clock:=false``: each message is restamped with the player's clock at sending, so a
  simulator on the system clock takes it as live input (``rate`` then compresses the motion).

``/clock`` carries the stamp of the newest sample sent, so a follower never runs past its input;
at the end it is re-sent for ``linger_s`` (it is BEST_EFFORT), then the node stops.
``wait_for_subscribers`` (default 1) holds the start until that many subscribers matched
``support/accel`` (both transports count matched subscriptions); if they do not come within
``wait_timeout_s`` the player logs an error, plays nothing and exits 1.  ``start_delay_s`` waits longer.
At the end the node logs what
it sent and stops (``loop:=true`` starts again; with ``/clock`` the stamps then continue past the
end so they keep increasing).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from ..errors import BagError, ConfigError
from .args import refuse_undeclared_parameters
from .node_api import CLOCK_QOS, Node, QoS

NODE_NAME = 'motion_player'
#: RELIABLE VOLATILE like rclpy's default, with a history deep enough that a subscriber stalled for a
#: few seconds (a loaded machine) loses nothing: a reliable writer with KEEP_LAST 10 overwrites samples
#: not yet acknowledged once 10 are outstanding (at 400 samples/s, after 25 ms).
PLAYER_QOS = QoS(depth=2000, reliable=True)
ACCEL_TYPE = 'geometry_msgs/msg/AccelStamped'
IMU_TYPE = 'sensor_msgs/msg/Imu'

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class Sample:
    """One message to send: ``kind`` accel or imu, the recorded stamp and its plain values."""

    t_ns: int
    kind: str
    frame_id: str
    linear: Vec3 = (0.0, 0.0, 0.0)           # accel: linear acceleration; imu: specific force
    angular: Vec3 = (0.0, 0.0, 0.0)          # accel: angular acceleration; imu: angular velocity
    orientation_xyzw: tuple[float, float, float, float] | None = None  # imu only; None: not given


def _v(v: Any) -> Vec3:
    return (float(v.x), float(v.y), float(v.z))


def samples_from_bag(path: str, namespace: str = '', note: Callable[[str], Any] | None = None) -> list[Sample]:
    """The support samples of a bag, in stamp order (accel and imu interleaved).

    Each topic's samples go through the simulator's conditioner
    (:class:`~multistring_sim.app.conditioner.SupportConditioner`, no frame check, no clock), so the
    player sends only what the node would take: a non-finite or implausible sample, a non-unit
    orientation, a stamp at or before the topic's newest is left out and counted; ``note`` (the
    node's logger) is told how many and why.
    """
    from ..app.conditioner import Accepted, SupportConditioner, accel_values, imu_values
    from ..logs.bag_reader import BagReader
    from ..logs.support_playback import check_types, support_topics

    reader = BagReader(path)
    check_types(reader)
    topics = support_topics(reader, namespace or None)
    if not topics:
        raise BagError(f'{path}: no support motion: the bag has no support/accel or support/imu topic '
                       f'(its topics: {", ".join(sorted(reader.topics())) or "none"})')
    nss = {t.rsplit('/support/', 1)[0] for t in topics}
    if len(nss) > 1:
        raise ConfigError('source_namespace', namespace, f'one of the bag\'s namespaces {sorted(nss)}')
    cond = {t: SupportConditioner('accel' if ty == ACCEL_TYPE else 'imu') for t, ty in topics.items()}
    out: list[Sample] = []
    reasons: dict[str, str] = {}
    for rec in reader.records(list(topics)):
        m = rec.message
        c = cond[rec.topic]
        if topics[rec.topic] == ACCEL_TYPE:
            a = accel_values(m)
            taken = c.take_accel(m)
            sample = Sample(a.stamp_ns, 'accel', a.frame_id, a.linear_mps2, a.angular_rps2)
        else:
            i = imu_values(m)
            taken = c.take_imu(m)
            sample = Sample(i.stamp_ns, 'imu', i.frame_id, i.specific_force_mps2, i.angular_velocity_rps,
                            i.orientation_xyzw)
        if isinstance(taken, Accepted):
            out.append(sample)
        elif taken is not None:
            reasons[rec.topic] = taken.reason
    for topic, c in cond.items():
        if c.counts.rejected and note is not None:
            note(f'{path}: {c.counts.rejected} of {c.counts.received} samples on {topic} left out as the '
                 f'simulator would reject them (last: {reasons[topic]})')
    out.sort(key=lambda s: (s.t_ns, s.kind))
    return out


def samples_from_scenario(path: str, sample_rate_hz: float, duration_s: float, frame_id: str) -> list[Sample]:
    """The ``support:`` source of a scenario YAML sampled at ``sample_rate_hz`` over ``duration_s``."""
    from ..app.scenario import load_scenario

    cfg = load_scenario(path)
    source = cfg.motion
    if not hasattr(source, 'sample'):
        raise ConfigError(f'{path}: support', type(source).__name__, 'a motion source with topic samples')
    n = math.floor(duration_s * sample_rate_hz + 1e-9)
    out: list[Sample] = []
    for k in range(n + 1):
        t_s = k / sample_rate_hz
        s = source.sample(t_s)
        t_ns = round(t_s * 1e9)
        out.append(Sample(t_ns, 'accel', frame_id, s.linear_accel_mps2, s.angular_accel_rps2))
        out.append(Sample(t_ns, 'imu', frame_id, s.specific_force_mps2, s.angular_velocity_rps, s.orientation_xyzw))
    return out


def declare_parameters(node: Any) -> dict[str, Any]:
    """Declare the motion player's parameters on ``node``; their values by name (also builds --help)."""
    d = node.declare_parameter
    return {
        'bag_path': d('bag_path', '', 'Bag whose support/accel and support/imu messages are played.', read_only=True),
        'scenario_file': d('scenario_file', '', 'Scenario YAML whose support: motion is played (instead of a bag).',
                           read_only=True),
        'source_namespace': d('source_namespace', '', "Namespace of the simulator in the bag ('' = the only one).",
                              read_only=True),
        'rate': d('rate', 1.0, 'Play speed, multiple of real time.', range=(1e-3, 1e3), read_only=True),
        'publish_clock': d('publish_clock', False, 'Publish /clock with the play time (recorded stamps kept); '
                           'else restamp each message with the send time.', read_only=True),
        'sample_rate_hz': d('sample_rate_hz', 100.0, 'scenario_file: sample rate of the motion, Hz.',
                            range=(0.1, 1e4), read_only=True),
        'duration_s': d('duration_s', 10.0, 'scenario_file: duration played, s.', range=(0.0, 1e7),
                        exclusive_low=True, read_only=True),
        'frame_id': d('frame_id', 'support', 'scenario_file: frame of the samples.', read_only=True),
        'tick_rate_hz': d('tick_rate_hz', 1000.0, 'How often due messages are sent, Hz.', range=(1.0, 1e5),
                          read_only=True),
        'wait_for_subscribers': d('wait_for_subscribers', 1, 'Start once this many subscribers matched '
                                  'support/accel.', range=(0, 1000), read_only=True),
        'start_delay_s': d('start_delay_s', 0.0, 'Extra wait before playing, s.', range=(0.0, 3600.0),
                           read_only=True),
        'linger_s': d('linger_s', 0.5, 'At the end, keep re-sending the last /clock this long, s.',
                      range=(0.0, 3600.0), read_only=True),
        'loop': d('loop', False, 'Start again at the end.', read_only=True),
        'wait_timeout_s': d('wait_timeout_s', 30.0, 'Give up waiting for subscribers after this long, s '
                            '(then exit 1).', range=(0.0, 1e6), exclusive_low=True, read_only=True),
    }


def parameters_help() -> str:
    from .runtime import parameters_help as help_from
    return help_from(NODE_NAME, declare_parameters, 'Plays the support motion of a bag (bag_path) or of a '
                     'scenario (scenario_file) on support/accel and support/imu.')


class MotionPlayer:
    """The node's behaviour on any transport."""

    def __init__(self, node: Node) -> None:
        self.node = node
        v = declare_parameters(node)
        refuse_undeclared_parameters(node, 'the motion player')
        bag, scen, src_ns = v['bag_path'], v['scenario_file'], v['source_namespace']
        self.rate, self.publish_clock = v['rate'], v['publish_clock']
        rate_hz, duration, frame, tick_hz = v['sample_rate_hz'], v['duration_s'], v['frame_id'], v['tick_rate_hz']
        self.wait_subs, self.start_delay_s, self.linger_s = v['wait_for_subscribers'], v['start_delay_s'], v['linger_s']
        self.loop, self.wait_timeout_s = v['loop'], v['wait_timeout_s']
        self.timed_out = False
        if bool(bag) == bool(scen):
            raise ConfigError('bag_path', bag, 'exactly one of bag_path and scenario_file')
        self.samples = samples_from_bag(bag, src_ns) if bag else samples_from_scenario(scen, rate_hz, duration, frame)
        if not self.samples:
            raise ConfigError('bag_path' if bag else 'scenario_file', bag or scen, 'a source with samples')
        self.source = bag or scen
        self.kinds = sorted({s.kind for s in self.samples})
        T = node.msg_type
        self.M = {k: T(v) for k, v in {
            'Accel': ACCEL_TYPE, 'AccelV': 'geometry_msgs/msg/Accel', 'Imu': IMU_TYPE,
            'Vector3': 'geometry_msgs/msg/Vector3', 'Quaternion': 'geometry_msgs/msg/Quaternion',
            'Header': 'std_msgs/msg/Header', 'Clock': 'rosgraph_msgs/msg/Clock'}.items()}
        self.pub = {'accel': node.create_publisher(ACCEL_TYPE, 'support/accel', PLAYER_QOS),
                    'imu': node.create_publisher(IMU_TYPE, 'support/imu', PLAYER_QOS)}
        self.pub_clock = node.create_publisher('rosgraph_msgs/msg/Clock', '/clock', CLOCK_QOS) \
            if self.publish_clock else None
        self.sent = {'accel': 0, 'imu': 0}
        self.clock_sent = 0
        self._next = 0
        self._lap_offset_ns = 0
        self._t0_ns = self.samples[0].t_ns
        self._span_ns = self.samples[-1].t_ns - self._t0_ns
        self._created_s = time.monotonic()
        self._start_wall_ns: int | None = None
        self.done = False
        self._done_s = 0.0
        self._clock_ns: int | None = None
        node.create_timer(1.0 / tick_hz, self.tick)
        node.logger.info(f'motion player: {len(self.samples)} samples ({", ".join(self.kinds)}) from {self.source}, '
                         f'{self._span_ns * 1e-9:.3f} s at {self.rate:g}x, /clock {self.publish_clock}')

    def _matched(self) -> int:
        return int(self.pub['accel'].matched_count())

    def exit_code(self) -> int:
        """0 when played (or stopped by a signal), 1 when no subscriber came within wait_timeout_s."""
        return 1 if self.timed_out else 0

    def tick(self) -> None:
        if self.done:  # re-send the final /clock (BEST_EFFORT) for linger_s, then stop
            if time.monotonic() - self._done_s >= self.linger_s:
                self.node.request_shutdown()
            else:
                self._publish_clock()
            return
        if self._start_wall_ns is None:
            waited = time.monotonic() - self._created_s
            if self._matched() < self.wait_subs:
                if waited > self.wait_timeout_s:
                    self.node.logger.error(
                        f'motion player: {self._matched()} of {self.wait_subs} subscriber(s) on '
                        f'{self.pub["accel"].topic} within wait_timeout_s = {self.wait_timeout_s:g} s: nothing '
                        f'played (start the simulator first, or set wait_for_subscribers:=0)')
                    self.timed_out = True
                    self.done = True
                    self.node.request_shutdown()
                return
            if waited < self.start_delay_s:
                return
            self._start_wall_ns = time.monotonic_ns()
        play_ns = self._t0_ns + round((time.monotonic_ns() - self._start_wall_ns) * self.rate)
        while self._next < len(self.samples):
            s = self.samples[self._next]
            if s.t_ns + self._lap_offset_ns > play_ns:
                break
            self._send(s)
            self._next += 1
        if self._next:
            self._clock_ns = self.samples[self._next - 1].t_ns + self._lap_offset_ns
        self._publish_clock()
        if self._next >= len(self.samples):
            if self.loop:
                self._next = 0
                self._lap_offset_ns += self._span_ns + max(1, self._step_ns())
                return
            self.done = True
            self._done_s = time.monotonic()
            self.node.logger.info(f'motion player: sent {self.sent["accel"]} support/accel, {self.sent["imu"]} '
                                  f'support/imu: done')

    def _publish_clock(self) -> None:
        """/clock = the stamp of the newest sample sent: a follower never runs past its input."""
        if self.pub_clock is not None and self._clock_ns is not None:
            self.pub_clock.publish(self.M['Clock'](clock=self.node.time_msg(self._clock_ns)))
            self.clock_sent += 1

    def _step_ns(self) -> int:
        ts = sorted({s.t_ns for s in self.samples[:3]})
        return ts[1] - ts[0] if len(ts) > 1 else 1_000_000

    def _send(self, s: Sample) -> None:
        M = self.M
        t_ns = s.t_ns + self._lap_offset_ns if self.publish_clock else self.node.now_ns()
        header = M['Header'](stamp=self.node.time_msg(t_ns), frame_id=s.frame_id)
        lin = M['Vector3'](x=s.linear[0], y=s.linear[1], z=s.linear[2])
        ang = M['Vector3'](x=s.angular[0], y=s.angular[1], z=s.angular[2])
        if s.kind == 'accel':
            msg = M['Accel'](header=header, accel=M['AccelV'](linear=lin, angular=ang))
        else:
            q = s.orientation_xyzw
            msg = M['Imu'](header=header,
                           orientation=M['Quaternion'](x=q[0], y=q[1], z=q[2], w=q[3]) if q else
                           M['Quaternion'](x=0.0, y=0.0, z=0.0, w=1.0),
                           orientation_covariance=[0.0] * 9 if q else [-1.0] + [0.0] * 8,
                           angular_velocity=ang, linear_acceleration=lin)
        self.pub[s.kind].publish(msg)
        self.sent[s.kind] += 1


def main(argv: Sequence[str] | None = None) -> int:
    """``motion_player`` executable: 0 when played (or stopped), 1 on a bag error or when no subscriber
    came within ``wait_timeout_s``, 2 on a bad configuration."""
    from .runtime import run
    return run(argv, NODE_NAME, MotionPlayer, parameters_help)


if __name__ == '__main__':  # pragma: no cover
    raise SystemExit(main())
