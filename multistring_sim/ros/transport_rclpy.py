"""The node API on rclpy (ROS 2 Jazzy, Python 3.12), for ``ros2 run`` and launch files.

Jazzy idioms: ``rclpy.init(args=...)`` with the ``--ros-args`` section (rcl itself applies the
params files, ``-p``, ``__ns``/``__node`` and topic remaps); parameters declared with a
``ParameterDescriptor`` (description, ``FloatingPointRange`` / ``IntegerRange``, read-only,
the allowed values in ``additional_constraints``); run-time changes checked in an
``add_on_set_parameters_callback`` that refuses out-of-range values with
``SetParametersResult(successful=False, reason=...)``; ``use_sim_time`` (declared by rclpy) makes
the node clock and its timers follow ``/clock``; spinning ends cleanly on Ctrl-C (SIGINT), SIGTERM
and ``ExternalShutdownException``.

The same validation as the DDS transport runs at declaration (``Node.declare_parameter``), so a
bad params file stops the node at start with the key, value and allowed range on both.

Callback order as on the DDS transport (whose spin takes every sample of the node's subscriptions,
then ``/clock``, then runs the due timers).  rclpy's executor runs due timers before ready
subscriptions, takes one sample per subscription per wait and serves its own ``/clock``
subscription (created first) before the node's, so under lock-step sim time a tick could miss the
input sample that arrived before its ``/clock``.  Here each timer callback and rclpy's ``/clock``
callback first take every sample already received on the node's subscriptions
(``Subscription.handle.take_message``, what the executor itself calls) and run their callbacks.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable
from typing import Any

import rclpy
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.exceptions import InvalidHandle
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node as RosNode
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rosgraph_msgs.msg import Clock

from ..errors import ConfigError
from .args import RosArgs
from .node_api import (
    DEFAULT_QOS,
    USE_SIM_TIME,
    Logger,
    Node,
    ParameterSpec,
    QoS,
    as_qos,
    descriptor_fields,
    join_name,
    same_value,
)


def msg_type(type_name: str) -> Any:
    """The rclpy class of ``'pkg/msg/Type'``."""
    try:
        pkg, sub, name = type_name.split('/')
        return getattr(importlib.import_module(f"{pkg}.{sub}"), name)
    except (ValueError, ImportError, AttributeError):
        raise ConfigError('message type', type_name, 'an installed ROS 2 message type pkg/msg/Type') from None


def ros_qos(qos: QoS) -> QoSProfile:
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=qos.depth,
        reliability=ReliabilityPolicy.RELIABLE if qos.reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if qos.transient_local else DurabilityPolicy.VOLATILE)


def descriptor(spec: ParameterSpec) -> ParameterDescriptor:
    """A ParameterDescriptor carrying the spec's description, range and read-only flag
    (``node_api.descriptor_fields``: the same fields the DDS transport serves)."""
    f = descriptor_fields(spec)
    d = ParameterDescriptor(name=f.name, type=f.type, description=f.description,
                            additional_constraints=f.additional_constraints, read_only=f.read_only,
                            dynamic_typing=f.dynamic_typing)
    if f.floating_point_range is not None:
        d.floating_point_range = [FloatingPointRange(from_value=f.floating_point_range[0],
                                                     to_value=f.floating_point_range[1], step=0.0)]
    if f.integer_range is not None:
        d.integer_range = [IntegerRange(from_value=f.integer_range[0], to_value=f.integer_range[1], step=0)]
    return d


class _Publisher:
    def __init__(self, pub: Any) -> None:
        self._pub = pub
        self.topic = pub.topic_name

    def publish(self, msg: Any) -> None:
        self._pub.publish(msg)

    def matched_count(self) -> int:
        return int(self._pub.get_subscription_count())


class RclpyNode(Node):
    """A Node on rclpy; name, namespace and parameter overrides resolved by rcl."""

    def __init__(self, name: str, namespace: str, args: RosArgs) -> None:
        if not rclpy.ok():
            # The node's own SIGINT/SIGTERM handlers (Node.spin) stop it: rclpy's would shut the
            # context down first, and the last log lines (the recorder's summary) could no longer
            # reach /rosout ("publisher's context is invalid").
            rclpy.init(args=[sys.argv[0] if sys.argv else 'simulator', *args.ros_argv],
                       signal_handler_options=SignalHandlerOptions.NO)
        # rcl applies -r __node:= / __ns:= over these
        self._ros = RosNode(name, namespace=None if namespace in ('', '/') else namespace)
        fq_ns = self._ros.get_namespace()
        real_name = self._ros.get_name()
        super().__init__(real_name, fq_ns, args.parameter_overrides(join_name(fq_ns, real_name)), dict(args.remaps))
        self._ros.add_on_set_parameters_callback(self._on_set_parameters)
        #: The node's own executor, the node added once: ``rclpy.spin_once(node)`` adds the node to the
        #: global executor and removes it again at every call, and each of the two wakes that executor
        #: (its guard condition), so every spin built rclpy's wait set twice before it waited and a
        #: sample's callback came ~0.2 ms (warm) to ~0.5 ms (cold) after the spin began; with the node
        #: kept, the wait set is built once a wait.
        self._executor = SingleThreadedExecutor(context=self._ros.context)
        self._executor.add_node(self._ros)
        #: The node's own subscriptions, whose samples are taken before /clock and the timers.
        self._inputs: list[Any] = []
        #: rclpy's /clock subscription (under use_sim_time) once its callback takes the inputs first.
        self._clock_sub: Any = None
        self._inputs_before_clock()

    # -- parameters -----------------------------------------------------------------------------
    def _declare_on_transport(self, spec: ParameterSpec, value: Any) -> None:
        d = descriptor(spec)
        if isinstance(value, list) and not value:
            d.dynamic_typing = True  # rclpy would type an empty list as a bool array
        # The value is already the override (checked and coerced, e.g. 2 -> 2.0): declare it as is.
        self._ros.declare_parameter(spec.name, value, d, ignore_override=True)

    def _on_set_parameters(self, params: list[Parameter]) -> SetParametersResult:
        changes = {p.name: p.value for p in params if p.name in self._specs}
        if not changes:
            return SetParametersResult(successful=True)
        try:
            if not all(same_value(changes[k], self._values.get(k)) for k in changes):
                self.set_parameters(changes)
        except ConfigError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    # -- API --------------------------------------------------------------------------------------
    @property
    def use_sim_time(self) -> bool:
        return bool(self._ros.get_parameter(USE_SIM_TIME).value)

    def msg_type(self, type_name: str) -> Any:
        return msg_type(type_name)

    def create_publisher(self, type_name: str, topic: str, qos: QoS | int = DEFAULT_QOS) -> _Publisher:
        return _Publisher(self._ros.create_publisher(msg_type(type_name), topic, ros_qos(as_qos(qos))))

    def create_subscription(self, type_name: str, topic: str, callback: Callable[[Any], None],
                            qos: QoS | int = DEFAULT_QOS) -> object:
        sub = self._ros.create_subscription(msg_type(type_name), topic, callback, ros_qos(as_qos(qos)))
        self._inputs.append(sub)
        return sub

    def create_timer(self, period_s: float, callback: Callable[[], None]) -> object:
        def on_timer() -> None:
            self._inputs_before_clock()  # use_sim_time may have been switched on since
            self.take_inputs()
            callback()
        return self._ros.create_timer(period_s, on_timer)

    def restart_timer(self, timer: Any, period_s: float) -> None:
        ns = round(period_s * 1e9)
        if timer.timer_period_ns != ns:
            timer.timer_period_ns = ns  # rcl_timer_exchange_period: from the next call on
        timer.reset()  # the next call one period from now

    def take_inputs(self) -> None:
        """Run the callbacks of every sample already received on the node's subscriptions (at most
        one queue depth each), in the order they were created, as the DDS transport's spin does
        before ``/clock`` and the timers."""
        for sub in list(self._inputs):
            for _ in range(max(1, sub.qos_profile.depth)):
                try:
                    with sub.handle:
                        taken = sub.handle.take_message(sub.msg_type, sub.raw)
                except InvalidHandle:  # destroyed meanwhile
                    break
                if taken is None:
                    break
                sub.callback(taken[0])

    def _inputs_before_clock(self) -> None:
        """Make rclpy's ``/clock`` subscription (its TimeSource's, present under use_sim_time) take
        the node's input samples before it advances the clock: a sample that came before a
        ``/clock`` is received at the time before it, as on the DDS transport."""
        for sub in self._ros.subscriptions:
            if sub.msg_type is not Clock or sub is self._clock_sub or any(sub is s for s in self._inputs):
                continue
            advance = sub.callback

            def on_clock(msg: Any, advance: Callable[[Any], None] = advance) -> None:
                self.take_inputs()
                advance(msg)
            sub.callback = on_clock
            self._clock_sub = sub

    def now_ns(self) -> int:
        return int(self._ros.get_clock().now().nanoseconds)

    @property
    def logger(self) -> Logger:
        return self._ros.get_logger()  # type: ignore[no-any-return]

    def resolve_topic(self, topic: str) -> str:
        return str(self._ros.resolve_topic_name(topic))

    # -- lifecycle --------------------------------------------------------------------------------
    def _spin_once(self, timeout_s: float) -> None:
        self._executor.spin_once(timeout_sec=timeout_s)

    def spin(self, install_signal_handlers: bool = True) -> None:
        """Spin until SIGINT/SIGTERM (the node's handlers, as on DDS), an external shutdown or
        ``request_shutdown``; the context stays valid until ``destroy``."""
        if install_signal_handlers:
            self._install_stop_handlers()
        try:
            while self.ok() and rclpy.ok():
                self._executor.spin_once(timeout_sec=0.1)
        except (KeyboardInterrupt, ExternalShutdownException):
            pass

    def destroy(self) -> None:
        if getattr(self, '_executor', None) is not None:
            self._executor.remove_node(self._ros)
            self._executor.shutdown(timeout_sec=0.0)
            self._executor = None
        if getattr(self, '_ros', None) is not None:
            self._ros.destroy_node()
            self._ros = None
        rclpy.try_shutdown()
