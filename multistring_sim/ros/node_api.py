"""The transport-neutral node API every multistring_sim node is written against.

A node declares parameters, creates publishers, subscriptions and timers, reads its clock and
logs -- the rclpy vocabulary, reduced to what the nodes need, so one node implementation runs on
rclpy (``transport_rclpy``) and on Cyclone DDS directly (``transport_dds``).

* Message types are named as ROS 2 names them (``'geometry_msgs/msg/PoseStamped'``); a transport
  turns the name into a class with ``msg_type(name)``; instances are built with the same keyword
  fields as rclpy's message classes (``PoseStamped(header=..., pose=...)``).
* Topic names are resolved as ROS does: absolute names (``/diagnostics``) stay, relative names
  (``mass/pose``) are put under the node's namespace (``-r __ns:=/crane``), ``~/x`` under the
  node's fully qualified name; exact-match remappings (``-r from:=to``) apply first.
* Parameters are declared with a description and a range (numbers) or choices (strings); a value
  outside them is refused with ``ConfigError`` naming the key, the value and what is allowed --
  at declaration (from a params file or ``-p``) and when set at run time.
* With ``use_sim_time`` true the clock follows ``/clock`` (0 until the first message) and timers
  fire when that clock passes their next due time (at most once per clock update, as rcl does);
  otherwise they follow the system clock.
"""

from __future__ import annotations

import logging
import math
import signal
import sys
import threading
import time
from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from ..errors import ConfigError

#: Parameters every node has (rclpy declares ``use_sim_time`` itself).
USE_SIM_TIME = 'use_sim_time'
#: Declared by rclpy (Jazzy) on every node, so ``ros2 param dump`` of any node writes it: a dumped
#: file loaded back with ``--params-file`` must not be refused for it.  The DDS transport serves
#: no type description service and ignores it.
START_TYPE_DESCRIPTION_SERVICE = 'start_type_description_service'
#: Overrides a node accepts without declaring them itself.
TRANSPORT_PARAMETERS = frozenset({USE_SIM_TIME, START_TYPE_DESCRIPTION_SERVICE})


@dataclass(frozen=True)
class QoS:
    """The QoS the nodes use: history KEEP_LAST ``depth``, reliability, durability."""

    depth: int = 10
    reliable: bool = True
    transient_local: bool = False

    def __post_init__(self) -> None:
        if isinstance(self.depth, bool) or not isinstance(self.depth, int) or self.depth < 1:
            raise ConfigError('qos.depth', self.depth, 'an integer >= 1')


#: rclpy's default profile for ``create_publisher(T, topic, 10)``: KEEP_LAST 10, RELIABLE, VOLATILE.
DEFAULT_QOS = QoS(10, True, False)
#: rclpy's ``qos_profile_sensor_data``: KEEP_LAST 5, BEST_EFFORT, VOLATILE.
SENSOR_DATA_QOS = QoS(5, False, False)
#: How rclpy subscribes to ``/clock``: KEEP_LAST 1, BEST_EFFORT.
CLOCK_QOS = QoS(1, False, False)
#: A latched topic (what ``ros_discovery_info`` uses): KEEP_LAST 1, RELIABLE, TRANSIENT_LOCAL.
LATCHED_QOS = QoS(1, True, True)


def as_qos(qos: QoS | int) -> QoS:
    """An int is a depth with the default reliability and durability, as in rclpy."""
    if isinstance(qos, QoS):
        return qos
    return QoS(depth=qos)


_PARAM_TYPES = (bool, int, float, str)


def same_value(a: Any, b: Any) -> bool:
    """Parameter values equal, NaN equal to NaN (a declared NaN, e.g. an elastic string's EA that
    has no default, is not a change when it is set to itself)."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same_value(x, y) for x, y in zip(a, b, strict=True))
    return bool(a == b)


def _type_name(value: object) -> str:
    if isinstance(value, bool):
        return 'bool'
    if isinstance(value, int):
        return 'integer'
    if isinstance(value, float):
        return 'double'
    if isinstance(value, str):
        return 'string'
    if isinstance(value, (list, tuple)):
        return f'{_type_name(value[0]) if value else "double"} array'
    return type(value).__name__


@dataclass(frozen=True)
class ParameterSpec:
    """One declared parameter: its default (which fixes its type), description and limits.

    ``range`` is an inclusive ``(low, high)`` for numbers (``math.inf`` for no bound; a bound
    given as ``('>', 0.0)`` style is expressed with ``exclusive_low``/``exclusive_high``);
    ``choices`` lists the allowed strings.  Number arrays check every element against ``range``.
    """

    name: str
    default: Any
    description: str = ''
    range: tuple[float, float] | None = None
    choices: tuple[str, ...] | None = None
    exclusive_low: bool = False
    exclusive_high: bool = False
    read_only: bool = False

    def __post_init__(self) -> None:
        if isinstance(self.default, tuple):
            object.__setattr__(self, 'default', list(self.default))
        if not isinstance(self.default, (*_PARAM_TYPES, list)):
            raise ConfigError(self.name, self.default, 'a bool, integer, double, string or array default')

    @property
    def kind(self) -> str:
        return _type_name(self.default)

    def allowed(self) -> str:
        """What values are allowed, in words (used in refusals and descriptors)."""
        text = f'{"an" if self.kind[0] in "aeiou" else "a"} {self.kind}'
        if self.range is not None:
            lo, hi = self.range
            lb = '(' if self.exclusive_low or math.isinf(lo) else '['
            rb = ')' if self.exclusive_high or math.isinf(hi) else ']'
            text += f' in {lb}{lo:g}, {hi:g}{rb}'
        if self.choices is not None:
            text += ' in {' + ', '.join(self.choices) + '}'
        return text

    def check(self, value: Any) -> Any:
        """The value, coerced to the parameter's type (int -> double), or ConfigError."""
        v = self._coerce(value)
        items = v if isinstance(v, list) else [v]
        for x in items:
            if isinstance(x, float) and not math.isfinite(x) and self.range is not None:
                raise ConfigError(self.name, value, self.allowed())
            if self.range is not None and isinstance(x, (int, float)) and not isinstance(x, bool):
                lo, hi = self.range
                too_low = x <= lo if self.exclusive_low else x < lo
                too_high = x >= hi if self.exclusive_high else x > hi
                if too_low or too_high:
                    raise ConfigError(self.name, value, self.allowed())
            if self.choices is not None and x not in self.choices:
                raise ConfigError(self.name, value, self.allowed())
        return v

    def _coerce(self, value: Any) -> Any:
        d = self.default
        bad = ConfigError(self.name, value, self.allowed())
        if isinstance(d, bool):
            if isinstance(value, bool):
                return value
            raise bad
        if isinstance(d, int):
            if isinstance(value, int) and not isinstance(value, bool):
                return value
            raise bad
        if isinstance(d, float):
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                return float(value)
            raise bad
        if isinstance(d, str):
            if isinstance(value, str):
                return value
            raise bad
        # arrays: the element type comes from the default (doubles when it is empty)
        if not isinstance(value, (list, tuple)):
            raise bad
        proto: Any = d[0] if d else 0.0
        out = []
        for x in value:
            if isinstance(proto, bool) != isinstance(x, bool):
                raise bad
            if isinstance(proto, float) and isinstance(x, (int, float)):
                out.append(float(x))
            elif type(proto) is type(x) or (isinstance(proto, int) and isinstance(x, int)):
                out.append(x)
            else:
                raise bad
        return out


#: rcl_interfaces/msg/ParameterType values.
PARAMETER_TYPES = {'bool': 1, 'integer': 2, 'double': 3, 'string': 4, 'bool array': 6,
                   'integer array': 7, 'double array': 8, 'string array': 9}
_DOUBLE_MAX = sys.float_info.max
_INT64_MAX = 2 ** 63 - 1


@dataclass(frozen=True)
class DescriptorFields:
    """What a ``rcl_interfaces/msg/ParameterDescriptor`` of a spec holds, on both transports.

    ROS ranges are inclusive (``from_value <= x <= to_value``).  An exclusive bound is advertised
    as the nearest value inside it -- ``math.nextafter(0.0, inf)`` = 5e-324 for ``mass_kg > 0``,
    ``lo + 1`` for integers -- which allows exactly the same doubles (no double lies between a bound
    and its neighbour), so rclpy's own range check refuses the bound itself; the words
    (``additional_constraints``) still say ``(0, inf)``.  An unbounded side is +-DBL_MAX
    (+-2^63-1 for integers).  Arrays carry no range (rcl ranges are for scalars); their elements
    are checked by the node.
    """

    name: str
    type: int
    description: str
    additional_constraints: str
    read_only: bool
    dynamic_typing: bool
    floating_point_range: tuple[float, float] | None
    integer_range: tuple[int, int] | None


def descriptor_fields(spec: ParameterSpec) -> DescriptorFields:
    fp = ir = None
    if spec.range is not None and not isinstance(spec.default, list):
        lo, hi = spec.range
        if isinstance(spec.default, float):
            flo = -_DOUBLE_MAX if math.isinf(lo) else (math.nextafter(lo, math.inf) if spec.exclusive_low else lo)
            fhi = _DOUBLE_MAX if math.isinf(hi) else (math.nextafter(hi, -math.inf) if spec.exclusive_high else hi)
            fp = (float(flo), float(fhi))
        elif isinstance(spec.default, int) and not isinstance(spec.default, bool):
            ilo = -_INT64_MAX if math.isinf(lo) else int(lo) + (1 if spec.exclusive_low else 0)
            ihi = _INT64_MAX if math.isinf(hi) else int(hi) - (1 if spec.exclusive_high else 0)
            ir = (ilo, ihi)
    empty_list = isinstance(spec.default, list) and not spec.default
    return DescriptorFields(spec.name, 0 if empty_list else PARAMETER_TYPES[spec.kind], spec.description,
                            f'allowed: {spec.allowed()}', spec.read_only, empty_list, fp, ir)


class Logger(Protocol):
    def debug(self, msg: str) -> Any: ...
    def info(self, msg: str) -> Any: ...
    def warning(self, msg: str) -> Any: ...
    def error(self, msg: str) -> Any: ...


class Publisher(Protocol):
    topic: str

    def publish(self, msg: Any) -> None: ...

    def matched_count(self) -> int:
        """How many subscriptions match this publisher now."""


ParameterCallback = Callable[[dict[str, Any]], None]


def join_name(namespace: str, name: str) -> str:
    ns = '/' + namespace.strip('/') if namespace.strip('/') else ''
    return f'{ns}/{name}'


def validate_namespace(namespace: str) -> str:
    """A ROS namespace: absolute, segments of letters, digits and _, not starting with a digit."""
    ns = namespace if namespace.startswith('/') else '/' + namespace
    ns = ns.rstrip('/') or '/'
    for seg in ns.strip('/').split('/') if ns != '/' else []:
        ok = seg and (seg[0].isalpha() or seg[0] == '_') and all(c.isalnum() or c == '_' for c in seg)
        if not ok:
            raise ConfigError('__ns', namespace, 'a namespace such as /crane or /ship1/lar')
    return ns


def validate_node_name(name: str) -> str:
    ok = name and (name[0].isalpha() or name[0] == '_') and all(c.isalnum() or c == '_' for c in name)
    if not ok:
        raise ConfigError('__node', name, 'a node name of letters, digits and _, not starting with a digit')
    return name


def resolve_topic(name: str, namespace: str, node_name: str,
                  remaps: Mapping[str, str] | None = None) -> str:
    """A fully qualified topic name, as rcl resolves it (remap, then namespace)."""
    if remaps and name in remaps:
        name = remaps[name]
    if name.startswith('/'):
        fq = name
    elif name.startswith('~'):
        fq = join_name(namespace, node_name) + name[1:]
    else:
        fq = join_name(namespace, name)
    if remaps and fq in remaps:
        fq = remaps[fq]
    bad_char = any(not (c.isalnum() or c in '_/') for c in fq)
    if not fq.startswith('/') or '//' in fq or fq.endswith('/') or bad_char:
        raise ConfigError('topic', name, 'a topic name of letters, digits, _ and /')
    return fq


def stamp_ns(stamp: Any) -> int:
    """Nanoseconds of a ``builtin_interfaces/msg/Time``."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


class Timer:
    """The timer of a transport that runs its own (DDS, memory): ``callback`` every ``period_ns`` of the
    transport's timer clock, the first at ``now_ns + period_ns``; the transport calls it when due."""

    def __init__(self, period_ns: int, callback: Callable[[], None], now_ns: int) -> None:
        self.period_ns = period_ns
        self.callback = callback
        self.next_ns = now_ns + period_ns
        self.cancelled = False

    def cancel(self) -> None:
        self.cancelled = True

    def restart(self, period_ns: int, now_ns: int) -> None:
        """The next call ``period_ns`` after ``now_ns``, then every ``period_ns``."""
        self.period_ns = period_ns
        self.next_ns = now_ns + period_ns


class Timers(list[Timer]):
    """The timers of a transport that runs its own (DDS, memory), on its timer clock (the caller gives
    its reading): created and re-armed with the same refusals, run with rcl's rules -- missed periods
    skipped with the phase kept, and on a clock that jumped back each timer whose last call is now in the
    future started afresh."""

    def create(self, period_s: float, callback: Callable[[], None], now_ns: int) -> Timer:
        if not (isinstance(period_s, (int, float)) and period_s > 0):
            raise ConfigError('timer period_s', period_s, 'a period > 0 s')
        t = Timer(round(period_s * 1e9), callback, now_ns)
        self.append(t)
        return t

    @staticmethod
    def restart(timer: Timer, period_s: float, now_ns: int) -> None:
        timer.restart(round(period_s * 1e9), now_ns)

    def next_ns(self, default_ns: int) -> int:
        """When the first live timer is due (``default_ns`` without one)."""
        return min((t.next_ns for t in self if not t.cancelled), default=default_ns)

    def due(self, now_ns: int) -> list[Timer]:
        return [t for t in self if not t.cancelled and now_ns >= t.next_ns]

    @staticmethod
    def fire(t: Timer, now_ns: int) -> bool:
        """Call ``t`` when it is still due at ``now_ns`` (its next call put past ``now_ns``, on its phase):
        whether it ran."""
        if t.cancelled or now_ns < t.next_ns:
            return False
        missed = (now_ns - t.next_ns) // t.period_ns
        t.next_ns += (missed + 1) * t.period_ns  # rcl: skip missed periods, keep the phase
        t.callback()
        return True

    def clock_moved(self, before_ns: int, now_ns: int) -> None:
        """The clock went from ``before_ns`` to ``now_ns``: when that is back, each timer whose last call
        is now in the future starts its period afresh from ``now_ns`` (rcl's rule on a ROS time jump)."""
        if now_ns >= before_ns:
            return
        for t in self:
            if now_ns < t.next_ns - t.period_ns:
                t.next_ns = now_ns + t.period_ns


class Node(ABC):
    """What a node implementation may use; ``transport_dds`` and ``transport_rclpy`` provide it.

    Subclasses implement the transport primitives (the abstract methods); parameter
    bookkeeping and validation live here so both transports refuse the same values the same way.
    """

    def __init__(self, name: str, namespace: str, parameter_overrides: Mapping[str, Any],
                 remaps: Mapping[str, str] | None = None) -> None:
        self.name = validate_node_name(name)
        self.namespace = validate_namespace(namespace)
        self._overrides = dict(parameter_overrides)
        self._remaps = dict(remaps or {})
        self._specs: dict[str, ParameterSpec] = {}
        self._values: dict[str, Any] = {}
        self._param_callbacks: list[ParameterCallback] = []
        self._shutdown = threading.Event()
        #: Set by the stop signals' handler (:meth:`_on_stop_signal`): a plain attribute, no lock taken.
        #: Python runs a signal's handler in the main thread between two of its bytecodes -- also inside
        #: the previous handler, when a second signal (launch sends two SIGINTs ~50 ms apart) arrives
        #: while that one is still running.  A handler calling ``Event.set`` there, inside the first
        #: call's ``with self._cond`` (a plain Lock), would wait for its own thread forever: the
        #: class of deadlock of cpython gh-126434.  ``ok`` reads both.
        self._stop_signalled = False

    # -- names ----------------------------------------------------------------------------------
    @property
    def fully_qualified_name(self) -> str:
        return join_name(self.namespace, self.name)

    def resolve_topic(self, topic: str) -> str:
        return resolve_topic(topic, self.namespace, self.name, self._remaps)

    # -- parameters -----------------------------------------------------------------------------
    def declare_parameter(self, name: str, default: Any, description: str = '', *,
                          range: tuple[float, float] | None = None,  # noqa: A002 - the ROS word
                          choices: Sequence[str] | None = None, exclusive_low: bool = False,
                          exclusive_high: bool = False, read_only: bool = False) -> Any:
        """Declare ``name``; returns its value (override if given, else default), validated."""
        if name in self._specs:
            raise ConfigError(name, default, 'a parameter declared only once')
        spec = ParameterSpec(name, default, description, range,
                             tuple(choices) if choices is not None else None,
                             exclusive_low, exclusive_high, read_only)
        value = spec.check(self._overrides[name]) if name in self._overrides else spec.check(spec.default)
        self._specs[name] = spec
        self._values[name] = value
        self._declare_on_transport(spec, value)
        return value

    def get_parameter(self, name: str) -> Any:
        if name not in self._values:
            raise ConfigError(name, None, f'a declared parameter of {self.fully_qualified_name}')
        return self._values[name]

    def parameters(self) -> dict[str, Any]:
        return dict(self._values)

    def parameter_specs(self) -> dict[str, ParameterSpec]:
        return dict(self._specs)

    def overridden_names(self) -> set[str]:
        """Names a params file or ``-p`` gives a value other than the declared default (and every
        override of an undeclared name).  An override equal to the default says nothing the default
        does not: a ``ros2 param dump`` lists every parameter, the keys of other presets included,
        and must load back as the node it came from."""
        out = set()
        for name, value in self._overrides.items():
            spec = self._specs.get(name)
            if spec is not None:
                try:
                    if same_value(spec.check(value), spec.check(spec.default)):
                        continue
                except ConfigError:
                    pass
            out.add(name)
        return out

    def undeclared_overrides(self) -> dict[str, Any]:
        """Overrides (params file, ``-p``) that name no declared parameter: usually typos.  The
        parameters the transports declare themselves (``TRANSPORT_PARAMETERS``) are not among them."""
        known = set(self._specs) | TRANSPORT_PARAMETERS
        return {k: v for k, v in self._overrides.items() if k not in known}

    def add_on_set_parameters_callback(self, callback: ParameterCallback) -> None:
        """``callback(changes)`` runs after run-time changes pass validation; it may raise
        ConfigError to refuse them (then nothing changes)."""
        self._param_callbacks.append(callback)

    def set_parameters(self, changes: Mapping[str, Any]) -> dict[str, Any]:
        """Validate and apply run-time changes atomically; ConfigError refuses all of them."""
        checked = self.check_parameter_changes(changes)
        for cb in self._param_callbacks:
            cb(dict(checked))
        self._values.update(checked)
        return checked

    def check_parameter_changes(self, changes: Mapping[str, Any]) -> dict[str, Any]:
        checked = {}
        for name, value in changes.items():
            spec = self._specs.get(name)
            if spec is None:
                raise ConfigError(name, value, f'a declared parameter of {self.fully_qualified_name}')
            if spec.read_only and not same_value(value, self._values[name]):
                raise ConfigError(name, value,
                                  f'no change: read-only after start (is {self._values[name]!r})')
            checked[name] = spec.check(value)
        return checked

    # -- transport primitives -------------------------------------------------------------------
    def _declare_on_transport(self, spec: ParameterSpec, value: Any) -> None:  # noqa: B027
        """Hook for transports that keep their own parameter store (rclpy)."""

    @property
    @abstractmethod
    def use_sim_time(self) -> bool: ...

    @abstractmethod
    def msg_type(self, type_name: str) -> Any: ...

    @abstractmethod
    def create_publisher(self, type_name: str, topic: str, qos: QoS | int = DEFAULT_QOS) -> Publisher: ...

    @abstractmethod
    def create_subscription(self, type_name: str, topic: str, callback: Callable[[Any], None],
                            qos: QoS | int = DEFAULT_QOS) -> object: ...

    @abstractmethod
    def create_timer(self, period_s: float, callback: Callable[[], None]) -> object: ...

    def restart_timer(self, timer: Any, period_s: float) -> None:
        """A timer of :meth:`create_timer`: its next call ``period_s`` from now, then every ``period_s``
        (each transport's; not abstract so that a parameter-only node of a test need not have it)."""
        raise NotImplementedError(f'{type(self).__name__}.restart_timer')

    @abstractmethod
    def now_ns(self) -> int:
        """The node's clock in ns: /clock under use_sim_time, else the system clock."""

    @property
    @abstractmethod
    def logger(self) -> Logger: ...

    @abstractmethod
    def _spin_once(self, timeout_s: float) -> None:
        """Wait up to ``timeout_s`` for work and do it (callbacks, due timers)."""

    @abstractmethod
    def destroy(self) -> None:
        """Release the transport's entities (idempotent)."""

    # -- lifecycle ------------------------------------------------------------------------------
    def time_msg(self, t_ns: int) -> Any:
        sec, nsec = divmod(int(t_ns), 1_000_000_000)
        return self.msg_type('builtin_interfaces/msg/Time')(sec=sec, nanosec=nsec)

    def ok(self) -> bool:
        return not (self._stop_signalled or self._shutdown.is_set())

    def request_shutdown(self) -> None:
        self._shutdown.set()
        self._wake()

    def _wake(self) -> None:  # noqa: B027
        """Interrupt a blocking wait (transports with a guard condition override this)."""

    def drain(self, duration_s: float = 0.2) -> None:
        """Handle what has arrived, for ``duration_s``, even after a stop was requested (a recorder
        stopped right after a burst still stores the samples already received)."""
        end = time.monotonic() + duration_s
        while time.monotonic() < end:
            self._spin_once(min(0.01, max(0.0, end - time.monotonic())))

    def _on_stop_signal(self, signum: int, frame: object) -> None:
        """SIGINT / SIGTERM: stop spinning.  Takes no lock (see ``_stop_signalled``): it may run
        inside any code of the main thread, itself included."""
        self._stop_signalled = True
        self._wake()

    def _install_stop_handlers(self) -> None:
        """SIGINT and SIGTERM stop :meth:`spin` (main thread only: Python's rule for handlers)."""
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                signal.signal(sig, self._on_stop_signal)

    def spin(self, install_signal_handlers: bool = True) -> None:
        """Run callbacks until shutdown is requested (SIGINT, SIGTERM or ``request_shutdown``)."""
        if install_signal_handlers:
            self._install_stop_handlers()
        while self.ok():
            self._spin_once(0.05)


def configure_logging(level: int = logging.INFO) -> None:
    """rclpy-like console lines: ``[INFO] [1700000000.123456789] [simulator]: text``."""
    root = logging.getLogger('multistring_sim')
    if root.handlers:
        return
    handler = logging.StreamHandler(sys.stderr)

    class _Fmt(logging.Formatter):
        def format(self, record: logging.LogRecord) -> str:
            lvl = {'WARNING': 'WARN', 'CRITICAL': 'FATAL'}.get(record.levelname, record.levelname)
            return f'[{lvl}] [{record.created:.9f}] [{record.name.removeprefix("multistring_sim.")}]: ' \
                   f'{record.getMessage()}'

    handler.setFormatter(_Fmt())
    root.addHandler(handler)
    root.setLevel(level)
    root.propagate = False
