"""An in-process transport with a manual clock: node behaviour tests and benchmarks in milliseconds.

    bus = MemoryBus()
    node = MemoryNode('simulator', parameter_overrides={'use_sim_time': True}, bus=bus)
    app = SimulatorNode(node)
    node.deliver('support/accel', accel_msg)   # queued, like a sample arriving on the wire
    node.advance_clock_to(10_000_000)          # /clock (or the system clock): callbacks, then timers
    bus.messages('/mass/pose')                 # everything published there, in order

A :class:`MemoryNode` is a :class:`~multistring_sim.ros.node_api.Node`, so the nodes run on it
unchanged.  What it does, as the DDS transport's executor does:

* Publishing appends the message to the bus's log of that topic (``bus.messages(topic)``) and
  queues it for every subscription of that topic on the bus (any node); a TRANSIENT_LOCAL
  publisher's last ``depth`` messages are also given to subscriptions created later (``/tf_static``).
* :meth:`MemoryNode.spin_once` runs the queued callbacks in arrival order, then the timers that are
  due on the node's clock.  Under ``use_sim_time`` the clock is the newest ``/clock`` given
  (``advance_clock_to`` publishes one; 0 before the first) and a timer fires at most once per clock
  update, as rcl's do; otherwise the clock is a manual "system clock" (``system_clock_ns``, start
  ``system_start_ns``) and a timer skips the periods it missed, keeping its phase.  A clock that goes
  back (a ``/clock`` jump back: a bag replayed from its start; the manual system clock set earlier)
  restarts each timer whose last call is now ahead of it from the new time, one period later, as rcl
  does and as the DDS transport's ``DdsNode`` does -- not silent until the clock passes the old time.
* Message classes are plain Python dataclasses generated from rosbags' Jazzy type store: keyword
  construction, every field defaulted as rclpy does (numbers 0, strings '', a Quaternion's ``w``
  1), the type's constants as class attributes (``DiagnosticStatus.WARN``).  No middleware import.
* The logger keeps every line (``node.log_lines``: ``(level, text)``) and forwards to ``logging``.
"""

from __future__ import annotations

import dataclasses
import functools
import logging
import threading
from collections import deque
from collections.abc import Callable, Mapping
from typing import Any

from rosbags.interfaces import Nodetype

from ..errors import ConfigError
from ..logs.schemas import JAZZY
from .node_api import DEFAULT_QOS, USE_SIM_TIME, Logger, Node, QoS, Timer, Timers, as_qos, stamp_ns

#: A plausible wall-clock start (2026-12-15T00:00:00Z) for the manual system clock, ns.
DEFAULT_SYSTEM_START_NS = 1_797_292_800_000_000_000

_DEFAULTS: dict[tuple[str, str], Any] = {('geometry_msgs/msg/Quaternion', 'w'): 1.0}


def _field_default(desc: tuple[Any, Any]) -> Callable[[], Any]:
    kind, arg = desc
    if kind == Nodetype.BASE:
        name = arg[0]
        if name == 'string':
            return str
        if name == 'bool':
            return bool
        return float if name.startswith('float') else int
    if kind == Nodetype.NAME:
        return msg_type(arg)  # type: ignore[no-any-return]
    if kind == Nodetype.ARRAY:
        inner, size = arg
        f = _field_default(inner)
        return lambda: [f() for _ in range(size)]
    if kind == Nodetype.SEQUENCE:
        return list
    raise ConfigError('message field kind', kind, 'BASE, NAME, ARRAY or SEQUENCE')


def _constant(value: Any) -> Callable[[], Any]:
    return lambda: value


@functools.cache
def msg_type(type_name: str) -> Any:
    """A plain dataclass for the ROS 2 Jazzy type ``type_name`` (rclpy-like keyword construction)."""
    store = JAZZY.typestore
    if type_name not in store.fielddefs:
        raise ConfigError('message type', type_name, 'a type in the ROS 2 Jazzy type store')
    consts, fields = store.fielddefs[type_name]
    spec = []
    for fname, desc in fields:
        if (type_name, fname) in _DEFAULTS:
            spec.append((fname, Any, dataclasses.field(default_factory=_constant(_DEFAULTS[type_name, fname]))))
        else:
            spec.append((fname, Any, dataclasses.field(default_factory=_field_default(desc))))
    cls = dataclasses.make_dataclass(type_name.rsplit('/', 1)[-1], spec)
    for cname, _ctype, cvalue in consts:
        setattr(cls, cname, cvalue)
    cls.__ros_type__ = type_name  # type: ignore[attr-defined]
    return cls


class _Logger:
    def __init__(self, name: str, lines: list[tuple[str, str]]) -> None:
        self._log = logging.getLogger(f'multistring_sim.{name}')
        self._lines = lines

    def _add(self, level: str, msg: str) -> None:
        self._lines.append((level, msg))

    def debug(self, msg: str) -> None:
        self._add('DEBUG', msg)
        self._log.debug(msg)

    def info(self, msg: str) -> None:
        self._add('INFO', msg)
        self._log.info(msg)

    def warning(self, msg: str) -> None:
        self._add('WARN', msg)
        self._log.warning(msg)

    def error(self, msg: str) -> None:
        self._add('ERROR', msg)
        self._log.error(msg)


class _Subscription:
    def __init__(self, node: MemoryNode, topic: str, type_name: str, callback: Callable[[Any], None],
                 qos: QoS) -> None:
        self.node = node
        self.topic = topic
        self.type_name = type_name
        self.callback = callback
        self.qos = qos


class MemoryPublisher:
    """``publish`` logs the message on the bus and queues it for the topic's subscriptions."""

    def __init__(self, bus: MemoryBus, topic: str, type_name: str, qos: QoS) -> None:
        self.bus = bus
        self.topic = topic
        self.type_name = type_name
        self.qos = qos
        self._latched: deque[Any] = deque(maxlen=qos.depth)

    def publish(self, msg: Any) -> None:
        if self.qos.transient_local:
            self._latched.append(msg)
        self.bus.publish(self.topic, msg)

    def matched_count(self) -> int:
        return sum(1 for s in self.bus.subscriptions(self.topic))


class MemoryBus:
    """The topics shared by the memory nodes of one test: a log per topic and the subscriptions."""

    def __init__(self, keep_last: int | None = None) -> None:
        self._log: dict[str, deque[Any]] = {}
        self._keep_last = keep_last
        self._subs: dict[str, list[_Subscription]] = {}
        self._publishers: dict[str, list[MemoryPublisher]] = {}

    def publish(self, topic: str, msg: Any) -> None:
        self._log.setdefault(topic, deque(maxlen=self._keep_last)).append(msg)
        for s in self._subs.get(topic, ()):
            s.node._enqueue(s, msg)

    def messages(self, topic: str) -> list[Any]:
        """Every message published on ``topic`` (fully qualified) so far, oldest first."""
        return list(self._log.get(topic, ()))

    def last(self, topic: str) -> Any:
        log = self._log.get(topic)
        if not log:
            raise KeyError(f'nothing published on {topic}')
        return log[-1]

    def topics(self) -> list[str]:
        return sorted(self._log)

    def clear(self) -> None:
        """Forget the logged messages (subscriptions and latched messages stay)."""
        self._log.clear()

    def subscriptions(self, topic: str) -> list[_Subscription]:
        return list(self._subs.get(topic, ()))

    def _add_publisher(self, p: MemoryPublisher) -> None:
        self._publishers.setdefault(p.topic, []).append(p)

    def _add_subscription(self, s: _Subscription) -> None:
        self._subs.setdefault(s.topic, []).append(s)
        if s.qos.transient_local:
            for p in self._publishers.get(s.topic, ()):
                for m in p._latched:
                    s.node._enqueue(s, m)

    def _remove_node(self, node: MemoryNode) -> None:
        for subs in self._subs.values():
            subs[:] = [s for s in subs if s.node is not node]


class MemoryNode(Node):
    """A node whose topics live on a :class:`MemoryBus` and whose clock the caller moves."""

    def __init__(self, name: str, namespace: str = '/', parameter_overrides: Mapping[str, Any] | None = None,
                 remaps: Mapping[str, str] | None = None, *, bus: MemoryBus | None = None,
                 system_start_ns: int = DEFAULT_SYSTEM_START_NS) -> None:
        super().__init__(name, namespace, parameter_overrides or {}, remaps)
        self.bus = bus if bus is not None else MemoryBus()
        self.log_lines: list[tuple[str, str]] = []
        self._logger = _Logger(self.fully_qualified_name.lstrip('/').replace('/', '.'), self.log_lines)
        self._queue: deque[tuple[_Subscription, Any]] = deque()
        self._timers = Timers()
        self._destroyed = False
        self._ready = threading.Event()
        self.system_clock_ns = int(system_start_ns)
        self._clock_ns = 0
        self._clock_updated = False
        self._sim_time = bool(self.declare_parameter(
            USE_SIM_TIME, False, 'Follow /clock (rosgraph_msgs/msg/Clock) instead of the system clock.'))
        self._clock_pub = MemoryPublisher(self.bus, '/clock', 'rosgraph_msgs/msg/Clock', QoS(1, False, False))
        if self._sim_time:
            self.create_subscription('rosgraph_msgs/msg/Clock', '/clock', self._on_clock, QoS(1, False, False))

    # -- Node primitives --------------------------------------------------------------------------
    @property
    def use_sim_time(self) -> bool:
        return self._sim_time

    def msg_type(self, type_name: str) -> Any:
        return msg_type(type_name)

    @property
    def logger(self) -> Logger:
        return self._logger

    def create_publisher(self, type_name: str, topic: str, qos: QoS | int = DEFAULT_QOS) -> MemoryPublisher:
        p = MemoryPublisher(self.bus, self.resolve_topic(topic), type_name, as_qos(qos))
        self.bus._add_publisher(p)
        return p

    def create_subscription(self, type_name: str, topic: str, callback: Callable[[Any], None],
                            qos: QoS | int = DEFAULT_QOS) -> _Subscription:
        s = _Subscription(self, self.resolve_topic(topic), type_name, callback, as_qos(qos))
        self.bus._add_subscription(s)
        return s

    def create_timer(self, period_s: float, callback: Callable[[], None]) -> Timer:
        return self._timers.create(period_s, callback, self.now_ns())

    def restart_timer(self, timer: Timer, period_s: float) -> None:
        self._timers.restart(timer, period_s, self.now_ns())

    def now_ns(self) -> int:
        return self._clock_ns if self._sim_time else self.system_clock_ns

    def _on_clock(self, msg: Any) -> None:
        now = stamp_ns(msg.clock)
        self._timers.clock_moved(self._clock_ns, now)
        self._clock_ns = now
        self._clock_updated = True

    def _enqueue(self, sub: _Subscription, msg: Any) -> None:
        if not self._destroyed:
            self._queue.append((sub, msg))
            self._ready.set()

    def _spin_once(self, timeout_s: float) -> None:
        if not self._queue and not self._timers.due(self.now_ns()):
            self._ready.wait(timeout_s)
        self.spin_once()

    def destroy(self) -> None:
        if self._destroyed:
            return
        self._destroyed = True
        self._timers.clear()
        self._queue.clear()
        self.bus._remove_node(self)

    # -- what a test drives -----------------------------------------------------------------------
    def deliver(self, topic: str, msg: Any) -> None:
        """A message arriving on ``topic`` (resolved like the node's own names) from outside."""
        self.bus.publish(self.resolve_topic(topic), msg)

    def spin_once(self) -> int:
        """Run the queued callbacks, then the due timers; returns how many callbacks ran."""
        n = 0
        self._ready.clear()
        while self._queue and not self._destroyed:
            sub, msg = self._queue.popleft()
            sub.callback(msg)
            n += 1
        if self._sim_time and not self._clock_updated:
            return n
        self._clock_updated = False
        now = self.now_ns()
        for t in self._timers.due(now):
            if self._timers.fire(t, now):
                n += 1
                if not self.ok():
                    break
        return n

    def advance_clock_to(self, t_ns: int) -> None:
        """Move the node's clock to ``t_ns`` (a ``/clock`` message under use_sim_time) and spin once."""
        if self._sim_time:
            self._clock_pub.publish(self.msg_type('rosgraph_msgs/msg/Clock')(clock=self.time_msg(t_ns)))
        else:
            self._timers.clock_moved(self.system_clock_ns, int(t_ns))
            self.system_clock_ns = int(t_ns)
        self.spin_once()

    def advance_clock_by(self, dt_ns: int) -> None:
        self.advance_clock_to(self.now_ns() + int(dt_ns))
