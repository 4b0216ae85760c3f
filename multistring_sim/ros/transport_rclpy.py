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
"""

from __future__ import annotations

import importlib
import math
import sys
from collections.abc import Callable
from typing import Any

import rclpy
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node as RosNode
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from ..errors import ConfigError
from .args import RosArgs
from .node_api import DEFAULT_QOS, USE_SIM_TIME, Logger, Node, ParameterSpec, QoS, as_qos, join_name

_DOUBLE_MAX = sys.float_info.max
_INT_MAX = 2 ** 63 - 1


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
    """A ParameterDescriptor carrying the spec's description, range and read-only flag."""
    d = ParameterDescriptor(description=spec.description, read_only=False,
                            additional_constraints=f'allowed: {spec.allowed()}')
    if spec.range is not None and not isinstance(spec.default, list):  # rcl ranges are for scalars
        lo, hi = spec.range
        proto = spec.default
        if isinstance(proto, float):
            d.floating_point_range = [FloatingPointRange(
                from_value=max(-_DOUBLE_MAX, float(lo)), to_value=min(_DOUBLE_MAX, float(hi)), step=0.0)]
        elif isinstance(proto, int) and not isinstance(proto, bool):
            d.integer_range = [IntegerRange(
                from_value=-_INT_MAX if math.isinf(lo) else int(lo),
                to_value=_INT_MAX if math.isinf(hi) else int(hi), step=0)]
    return d


class _Publisher:
    def __init__(self, pub: Any) -> None:
        self._pub = pub
        self.topic = pub.topic_name

    def publish(self, msg: Any) -> None:
        self._pub.publish(msg)


class RclpyNode(Node):
    """A Node on rclpy; name, namespace and parameter overrides resolved by rcl."""

    def __init__(self, name: str, namespace: str, args: RosArgs) -> None:
        if not rclpy.ok():
            rclpy.init(args=[sys.argv[0] if sys.argv else 'simulator', *args.ros_argv])
        # rcl applies -r __node:= / __ns:= over these
        self._ros = RosNode(name, namespace=None if namespace in ('', '/') else namespace)
        fq_ns = self._ros.get_namespace()
        real_name = self._ros.get_name()
        super().__init__(real_name, fq_ns, args.parameter_overrides(join_name(fq_ns, real_name)), dict(args.remaps))
        self._ros.add_on_set_parameters_callback(self._on_set_parameters)

    # -- parameters -----------------------------------------------------------------------------
    def _declare_on_transport(self, spec: ParameterSpec, value: Any) -> None:
        d = descriptor(spec)
        d.read_only = spec.read_only
        if isinstance(value, list) and not value:
            d.dynamic_typing = True  # rclpy would type an empty list as a bool array
        # The value is already the override (checked and coerced, e.g. 2 -> 2.0): declare it as is.
        self._ros.declare_parameter(spec.name, value, d, ignore_override=True)

    def _on_set_parameters(self, params: list[Parameter]) -> SetParametersResult:
        changes = {p.name: p.value for p in params if p.name in self._specs}
        if not changes:
            return SetParametersResult(successful=True)
        try:
            if any(changes[k] != self._values.get(k) for k in changes):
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
        return self._ros.create_subscription(msg_type(type_name), topic, callback, ros_qos(as_qos(qos)))

    def create_timer(self, period_s: float, callback: Callable[[], None]) -> object:
        return self._ros.create_timer(period_s, callback)

    def now_ns(self) -> int:
        return int(self._ros.get_clock().now().nanoseconds)

    @property
    def logger(self) -> Logger:
        return self._ros.get_logger()  # type: ignore[no-any-return]

    def resolve_topic(self, topic: str) -> str:
        return str(self._ros.resolve_topic_name(topic))

    # -- lifecycle --------------------------------------------------------------------------------
    def _spin_once(self, timeout_s: float) -> None:
        rclpy.spin_once(self._ros, timeout_sec=timeout_s)

    def spin(self, install_signal_handlers: bool = True) -> None:
        """Spin until Ctrl-C, SIGTERM (rclpy's signal handlers) or an external shutdown."""
        try:
            while self.ok() and rclpy.ok():
                rclpy.spin_once(self._ros, timeout_sec=0.1)
        except (KeyboardInterrupt, ExternalShutdownException):
            pass

    def destroy(self) -> None:
        if getattr(self, '_ros', None) is not None:
            self._ros.destroy_node()
            self._ros = None
        rclpy.try_shutdown()
