"""The node API on Cyclone DDS (PyPI ``cyclonedds``), wire-compatible with ROS 2 Jazzy.

What makes a ROS 2 peer (rmw_cyclonedds_cpp or rmw_fastrtps) see these entities as ROS ones
(see ``shared/reference/ros2_interop_facts.md``):

* topic ``/a/b`` is DDS topic ``rt/a/b``; type ``pkg/msg/T`` is DDS type ``pkg::msg::dds_::T_``;
* the types are generated at run time from rosbags' Jazzy type store (its field definitions),
  as final structs, so the payload is plain CDR (XCDR1) like rmw's;
* QoS: the node API's profiles (default KEEP_LAST 10 RELIABLE VOLATILE, sensor data, /clock);
* USER_DATA ``enclave=/;`` on the participant and ``typehash=RIHS01_<hex>;`` on every reader
  and writer (the RIHS01 hash of the type, from rosbags);
* the node is announced on ``ros_discovery_info`` (``rmw_dds_common/msg/ParticipantEntitiesInfo``,
  RELIABLE TRANSIENT_LOCAL KEEP_LAST 1; GIDs are the 16-byte DDS GUIDs), so ``ros2 node list``
  lists it;
* ``ROS_DOMAIN_ID`` selects the domain (Cyclone itself does not read it).

``MULTISTRING_SIM_DDS_LOOPBACK=1`` (the tests set it) keeps all traffic on 127.0.0.1.
"""

from __future__ import annotations

import dataclasses
import functools
import os
import time
from collections.abc import Callable, Mapping
from typing import Any

from cyclonedds.core import (
    GuardCondition,
    InstanceState,
    Policy,
    Qos,
    ReadCondition,
    SampleState,
    ViewState,
    WaitSet,
)
from cyclonedds.domain import Domain, DomainParticipant
from cyclonedds.idl import make_idl_struct
from cyclonedds.idl import types as T  # noqa: N812
from cyclonedds.internal import InvalidSample
from cyclonedds.pub import DataWriter, Publisher
from cyclonedds.sub import DataReader, Subscriber
from cyclonedds.topic import Topic
from cyclonedds.util import duration
from rosbags.typesys import Stores, get_typestore

try:
    from rosbags.interfaces import Nodetype
except ImportError:  # older rosbags
    from rosbags.typesys.base import Nodetype  # type: ignore[attr-defined,no-redef,unused-ignore]

from ..errors import ConfigError
from .node_api import CLOCK_QOS, DEFAULT_QOS, LATCHED_QOS, USE_SIM_TIME, Logger, Node, QoS, as_qos, stamp_ns

LOOPBACK_ENV = 'MULTISTRING_SIM_DDS_LOOPBACK'
DISCOVERY_TOPIC = 'ros_discovery_info'

#: Cyclone configuration keeping discovery and data on the loopback interface (no multicast:
#: unicast discovery to the local participant indices).
LOOPBACK_CONFIG = (
    '<CycloneDDS><Domain id="any"><General>'
    '<Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces>'
    '<AllowMulticast>false</AllowMulticast></General>'
    '<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>'
    '<Peers><Peer address="127.0.0.1"/></Peers></Discovery>'
    '</Domain></CycloneDDS>'
)


@functools.cache
def typestore() -> Any:
    return get_typestore(Stores.ROS2_JAZZY)


_BASE = {
    'bool': (bool, False), 'byte': (T.byte, 0), 'char': (T.uint8, 0),
    'int8': (T.int8, 0), 'uint8': (T.uint8, 0), 'int16': (T.int16, 0), 'uint16': (T.uint16, 0),
    'int32': (T.int32, 0), 'uint32': (T.uint32, 0), 'int64': (T.int64, 0), 'uint64': (T.uint64, 0),
    'float32': (T.float32, 0.0), 'float64': (T.float64, 0.0),
}


def _field_type(node: tuple[Any, Any]) -> tuple[Any, Callable[[], Any]]:
    """A cyclonedds annotation and a default factory for one rosbags field definition."""
    kind, desc = node
    if kind == Nodetype.BASE:
        name, bound = desc
        if name == 'string':
            return (T.bounded_str[bound] if bound else str), str  # type: ignore[misc]
        if name not in _BASE:
            raise ConfigError('message field type', name, 'a type the DDS transport supports')
        ann, zero = _BASE[name]
        return ann, (lambda z=zero: z)
    if kind == Nodetype.NAME:
        cls = msg_type(desc)
        return cls, cls
    if kind == Nodetype.ARRAY:
        (sub, n) = desc
        ann, factory = _field_type(sub)
        return T.array[ann, n], (lambda f=factory, n=n: [f() for _ in range(n)])  # type: ignore[misc]
    if kind == Nodetype.SEQUENCE:
        (sub, bound) = desc
        ann, _ = _field_type(sub)
        return (T.sequence[ann, bound] if bound else T.sequence[ann]), list  # type: ignore[misc]
    raise ConfigError('message field kind', kind, 'BASE, NAME, ARRAY or SEQUENCE')


#: Default values from .msg files that rclpy applies and rosbags' store does not carry (its field
#: definitions have no defaults).  Of the types the nodes use only Quaternion has one (w = 1).
MSG_DEFAULTS: dict[tuple[str, str], Any] = {('geometry_msgs/msg/Quaternion', 'w'): 1.0}


@functools.cache
def msg_type(type_name: str) -> Any:
    """The cyclonedds class of a ROS 2 message type (``'geometry_msgs/msg/PoseStamped'``).

    Built once from rosbags' Jazzy field definitions; keyword construction with defaults like
    rclpy's classes; the type's constants are class attributes (``DiagnosticStatus.WARN``).
    """
    store = typestore()
    if type_name not in store.fielddefs:
        raise ConfigError('message type', type_name, 'a type in the ROS 2 Jazzy type store')
    consts, fields = store.fielddefs[type_name]
    pkg, sub, short = type_name.split('/')
    annotations: dict[str, Any] = {}
    defaults: dict[str, Callable[[], Any]] = {}
    for fname, node in fields:
        annotations[fname], defaults[fname] = _field_type(node)
        if (type_name, fname) in MSG_DEFAULTS:
            defaults[fname] = (lambda v=MSG_DEFAULTS[type_name, fname]: v)
    if not fields:  # IDL structs cannot be empty; rosidl adds this member
        annotations['structure_needs_at_least_one_member'] = T.uint8
        defaults['structure_needs_at_least_one_member'] = int
    cls = make_idl_struct(short, f'{pkg}::{sub}::dds_::{short}_', annotations, dataclassify=False)
    for fname, factory in defaults.items():
        setattr(cls, fname, dataclasses.field(default_factory=factory))
    cls = dataclasses.dataclass(cls)
    for cname, _ctype, cvalue in consts:
        setattr(cls, cname, cvalue)
    cls.__ros_type__ = type_name  # type: ignore[attr-defined]
    return cls


def to_rosbags(msg: Any) -> Any:
    """The same message as a rosbags object (for ``typestore().serialize_cdr``)."""
    name = type(msg).__ros_type__
    rb = typestore().types[name]
    kwargs = {}
    for f in dataclasses.fields(rb):
        if f.name == '__msgtype__':
            continue
        v = getattr(msg, f.name) if hasattr(msg, f.name) else 0
        kwargs[f.name] = _to_rb_value(v)
    import numpy as np
    consts, fields = typestore().fielddefs[name]
    for fname, (kind, desc) in fields:
        if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE) and desc[0][0] == Nodetype.BASE and \
                desc[0][1][0] != 'string':
            base = desc[0][1][0]
            dtype = {'bool': np.bool_, 'byte': np.uint8, 'char': np.uint8}.get(base) or np.dtype(base)
            kwargs[fname] = np.asarray(kwargs[fname], dtype=dtype)
    return rb(**kwargs)


def _to_rb_value(v: Any) -> Any:
    if hasattr(type(v), '__ros_type__'):
        return to_rosbags(v)
    if isinstance(v, list):
        return [_to_rb_value(x) for x in v]
    return v


#: RIHS01 hashes that Jazzy's own type descriptions give and rosbags' computation does not: rosbags
#: hashes ``char`` (``rmw_dds_common/msg/Gid``'s ``char[16]``) with another field type id than rosidl
#: (from ``share/rmw_dds_common/msg/ParticipantEntitiesInfo.json`` of Jazzy's rmw_dds_common 3.1.0).
JAZZY_TYPE_HASHES = {
    'rmw_dds_common/msg/ParticipantEntitiesInfo':
        'RIHS01_91a0593bacdcc50ea9bdcf849a938b128412cc1ea821245c663bcd26f83c295e',
}


def type_hash(type_name: str) -> str:
    """The RIHS01 hash a Jazzy peer advertises for ``type_name``."""
    known = JAZZY_TYPE_HASHES.get(type_name)
    return known if known is not None else str(typestore().hash_rihs01(type_name))


def dds_topic_name(fq_topic: str) -> str:
    return 'rt' + fq_topic


def dds_qos(qos: QoS, type_name: str | None = None) -> Qos:
    policies = [
        (Policy.Reliability.Reliable(duration(milliseconds=100)) if qos.reliable
         else Policy.Reliability.BestEffort),
        Policy.History.KeepLast(qos.depth),
        Policy.Durability.TransientLocal if qos.transient_local else Policy.Durability.Volatile,
        Policy.DataRepresentation(use_cdrv0_representation=True),
    ]
    if type_name is not None:
        policies.append(Policy.Userdata(data=f'typehash={type_hash(type_name)};'.encode()))
    return Qos(*policies)


def domain_id_from_env() -> int:
    raw = os.environ.get('ROS_DOMAIN_ID', '').strip()
    if not raw:
        return 0
    try:
        d = int(raw)
    except ValueError:
        raise ConfigError('ROS_DOMAIN_ID', raw, 'an integer in [0, 232]') from None
    if not 0 <= d <= 232:
        raise ConfigError('ROS_DOMAIN_ID', raw, 'an integer in [0, 232]')
    return d


def loopback_from_env() -> bool:
    return os.environ.get(LOOPBACK_ENV, '').strip().lower() in ('1', 'true', 'yes', 'on')


_domains: dict[int, Domain] = {}


def participant(domain_id: int, loopback: bool) -> DomainParticipant:
    """A ROS-like participant (``enclave=/;``), on loopback only if asked."""
    if loopback and domain_id not in _domains:
        _domains[domain_id] = Domain(domain_id, LOOPBACK_CONFIG)
    return DomainParticipant(domain_id, qos=Qos(Policy.Userdata(data=b'enclave=/;')))


class _DdsLogger:
    def __init__(self, name: str) -> None:
        import logging
        self._log = logging.getLogger('multistring_sim.' + name)

    def debug(self, msg: str) -> None:
        self._log.debug(msg)

    def info(self, msg: str) -> None:
        self._log.info(msg)

    def warning(self, msg: str) -> None:
        self._log.warning(msg)

    warn = warning

    def error(self, msg: str) -> None:
        self._log.error(msg)


class DdsPublisher:
    def __init__(self, writer: DataWriter[Any], topic: str, type_name: str) -> None:
        self._writer = writer
        self.topic = topic
        self.type_name = type_name

    def publish(self, msg: Any) -> None:
        self._writer.write(msg)

    @property
    def gid(self) -> bytes:
        return self._writer.guid.bytes

    def matched_count(self) -> int:
        return len(self._writer.get_matched_subscriptions())


class _Subscription:
    def __init__(self, reader: DataReader[Any], condition: ReadCondition, callback: Callable[[Any], None],
                 topic: str) -> None:
        self.reader = reader
        self.condition = condition
        self.callback = callback
        self.topic = topic

    @property
    def gid(self) -> bytes:
        return self.reader.guid.bytes


class _Timer:
    def __init__(self, period_ns: int, callback: Callable[[], None], now_ns: int) -> None:
        self.period_ns = period_ns
        self.callback = callback
        self.next_ns = now_ns + period_ns
        self.cancelled = False

    def cancel(self) -> None:
        self.cancelled = True


class DdsNode(Node):
    """A ROS 2-compatible node on one Cyclone DDS participant, single-threaded like rclpy's
    SingleThreadedExecutor: ``spin`` waits on a waitset, takes every subscription's samples in
    creation order, then the ``/clock`` sample, then runs the timers that are due."""

    def __init__(self, name: str, namespace: str = '/', parameter_overrides: Mapping[str, Any] | None = None,
                 remaps: Mapping[str, str] | None = None, *, domain_id: int | None = None,
                 loopback: bool | None = None) -> None:
        super().__init__(name, namespace, parameter_overrides or {}, remaps)
        self.domain_id = domain_id_from_env() if domain_id is None else domain_id
        self._dp = participant(self.domain_id, loopback_from_env() if loopback is None else loopback)
        self._publisher = Publisher(self._dp)
        self._subscriber = Subscriber(self._dp)
        self._topics: dict[str, Topic[Any]] = {}
        self._writers: list[DdsPublisher] = []
        self._subs: list[_Subscription] = []
        self._timers: list[_Timer] = []
        self._waitset = WaitSet(self._dp)
        self._guard = GuardCondition(self._dp)
        self._waitset.attach(self._guard)
        self._logger = _DdsLogger(self.fully_qualified_name.lstrip('/').replace('/', '.'))
        self._destroyed = False
        self._clock_ns = 0
        self._clock_sub: _Subscription | None = None
        Info = msg_type('rmw_dds_common/msg/ParticipantEntitiesInfo')
        self._info_type = Info
        self._info_writer = DataWriter(
            self._publisher, self._topic(DISCOVERY_TOPIC, 'rmw_dds_common/msg/ParticipantEntitiesInfo'),
            qos=dds_qos(LATCHED_QOS, 'rmw_dds_common/msg/ParticipantEntitiesInfo'))
        self._sim_time = bool(self.declare_parameter(
            USE_SIM_TIME, False, 'Follow /clock (rosgraph_msgs/msg/Clock) instead of the system clock.'))
        if self._sim_time:
            reader = DataReader(self._subscriber, self._topic('rt/clock', 'rosgraph_msgs/msg/Clock'),
                                qos=dds_qos(CLOCK_QOS, 'rosgraph_msgs/msg/Clock'))
            cond = ReadCondition(reader, SampleState.Any | ViewState.Any | InstanceState.Any)
            self._waitset.attach(cond)
            self._clock_sub = _Subscription(reader, cond, self._on_clock, '/clock')
        self._announce()

    # -- entities -------------------------------------------------------------------------------
    def _topic(self, dds_name: str, type_name: str) -> Topic[Any]:
        t = self._topics.get(dds_name)
        if t is None:
            t = Topic(self._dp, dds_name, msg_type(type_name))
            self._topics[dds_name] = t
        return t

    @property
    def use_sim_time(self) -> bool:
        return self._sim_time

    def msg_type(self, type_name: str) -> Any:
        return msg_type(type_name)

    @property
    def logger(self) -> Logger:
        return self._logger

    @property
    def guid(self) -> bytes:
        return self._dp.guid.bytes

    def create_publisher(self, type_name: str, topic: str, qos: QoS | int = DEFAULT_QOS) -> DdsPublisher:
        fq = self.resolve_topic(topic)
        w = DataWriter(self._publisher, self._topic(dds_topic_name(fq), type_name),
                       qos=dds_qos(as_qos(qos), type_name))
        p = DdsPublisher(w, fq, type_name)
        self._writers.append(p)
        self._announce()
        return p

    def create_subscription(self, type_name: str, topic: str, callback: Callable[[Any], None],
                            qos: QoS | int = DEFAULT_QOS) -> _Subscription:
        fq = self.resolve_topic(topic)
        r = DataReader(self._subscriber, self._topic(dds_topic_name(fq), type_name),
                       qos=dds_qos(as_qos(qos), type_name))
        cond = ReadCondition(r, SampleState.Any | ViewState.Any | InstanceState.Any)
        self._waitset.attach(cond)
        s = _Subscription(r, cond, callback, fq)
        self._subs.append(s)
        self._announce()
        return s

    def create_timer(self, period_s: float, callback: Callable[[], None]) -> _Timer:
        if not (isinstance(period_s, (int, float)) and period_s > 0):
            raise ConfigError('timer period_s', period_s, 'a period > 0 s')
        t = _Timer(round(period_s * 1e9), callback, self._timer_now_ns())
        self._timers.append(t)
        return t

    def _announce(self) -> None:
        """Publish this participant's node and its endpoints on ros_discovery_info."""
        Gid = msg_type('rmw_dds_common/msg/Gid')
        NodeInfo = msg_type('rmw_dds_common/msg/NodeEntitiesInfo')
        readers = [s.gid for s in self._subs] + ([self._clock_sub.gid] if self._clock_sub else [])
        node = NodeInfo(node_namespace=self.namespace, node_name=self.name,
                        reader_gid_seq=[Gid(data=list(g)) for g in readers],
                        writer_gid_seq=[Gid(data=list(w.gid)) for w in self._writers])
        self._info_writer.write(self._info_type(gid=Gid(data=list(self.guid)), node_entities_info_seq=[node]))

    # -- time -----------------------------------------------------------------------------------
    def now_ns(self) -> int:
        return self._clock_ns if self._sim_time else time.time_ns()

    def _timer_now_ns(self) -> int:
        return self._clock_ns if self._sim_time else time.monotonic_ns()

    def _on_clock(self, msg: Any) -> None:
        self._clock_ns = stamp_ns(msg.clock)

    # -- executor -------------------------------------------------------------------------------
    def _wake(self) -> None:
        if not self._destroyed:
            self._guard.set(True)

    def _spin_once(self, timeout_s: float) -> None:
        if self._destroyed:
            return
        timeout_ns = int(timeout_s * 1e9)
        if not self._sim_time and self._timers:
            now = time.monotonic_ns()
            nxt = min((t.next_ns for t in self._timers if not t.cancelled), default=now + timeout_ns)
            timeout_ns = max(0, min(timeout_ns, nxt - now))
        if timeout_ns > 0:
            self._waitset.wait(timeout_ns)
        self._guard.set(False)
        for s in self._subs:
            self._drain(s)
        if self._clock_sub is not None:
            self._drain(self._clock_sub)
        now = self._timer_now_ns()
        for t in list(self._timers):
            if t.cancelled or now < t.next_ns:
                continue
            missed = (now - t.next_ns) // t.period_ns
            t.next_ns += (missed + 1) * t.period_ns  # rcl: skip missed periods, keep the phase
            t.callback()
            if not self.ok():
                return

    def _drain(self, s: _Subscription) -> None:
        while True:
            samples = s.reader.take(N=64)
            if not samples:
                return
            for m in samples:
                if isinstance(m, InvalidSample):  # a dispose / unregister, not data
                    continue
                s.callback(m)

    def spin_some(self, duration_s: float) -> None:
        """Process work for ``duration_s`` (tests and tools that are not a node's main loop)."""
        end = time.monotonic() + duration_s
        while self.ok() and time.monotonic() < end:
            self._spin_once(min(0.01, max(0.0, end - time.monotonic())))

    def destroy(self) -> None:
        """Leave the ROS graph at once: withdraw the node from ``ros_discovery_info`` (an entry
        without nodes, as rmw does when a node is destroyed), then delete the participant, which
        tells every peer that it is gone (otherwise peers keep it until its lease expires, ~10 s)."""
        if self._destroyed:
            return
        self._destroyed = True
        self._timers.clear()
        self._subs.clear()
        self._writers.clear()
        self._clock_sub = None
        if self._dp is not None:
            Gid = msg_type('rmw_dds_common/msg/Gid')
            try:
                self._info_writer.write(self._info_type(gid=Gid(data=list(self.guid)), node_entities_info_seq=[]))
            except Exception as exc:  # noqa: BLE001 - leaving anyway; the participant's deletion withdraws it too
                self._logger.debug(f'withdrawing from ros_discovery_info: {exc}')
            _delete_entity(self._dp)  # deletes every reader, writer, topic and condition under it
        for attr in ('_waitset', '_guard', '_info_writer', '_publisher', '_subscriber'):
            setattr(self, attr, None)
        self._topics.clear()
        self._dp = None  # type: ignore[assignment]


def _delete_entity(entity: Any) -> None:
    """Delete a cyclonedds entity now (cyclonedds-python deletes it only when the object is
    collected, which a reference held anywhere postpones)."""
    entity.__del__()
