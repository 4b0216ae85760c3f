"""Offline bags: a simulation written as the live simulator node would have published it.

``write_simulation_bag(cfg, duration_s, out_path)`` runs the physics core on the scenario's own
support motion and writes a rosbag2 (MCAP) bag with :class:`~multistring_sim.logs.bag_writer.BagWriter`
whose topics, types and frames are those of :mod:`multistring_sim.ros.simulator_node` (names relative
to ``namespace``, default ``/``):

=============================  ==========================================  =====================
topic                          type                                        every
=============================  ==========================================  =====================
``support/accel``              geometry_msgs/msg/AccelStamped              tick (the input)
``support/imu``                sensor_msgs/msg/Imu                         tick (the input)
``mass/pose``                  geometry_msgs/msg/PoseStamped               tick
``mass/twist``                 geometry_msgs/msg/TwistStamped              tick
``strings/state``              sensor_msgs/msg/JointState                  tick
``strings/<name>/wrench``      geometry_msgs/msg/WrenchStamped             tick
``stability/margin``           std_msgs/msg/Float64                        tick
``/diagnostics``               diagnostic_msgs/msg/DiagnosticArray         tick
``markers``                    visualization_msgs/msg/MarkerArray          ``markers_every`` ticks
=============================  ==========================================  =====================

Ticks are at ``t_s = k / publish_rate_hz`` for ``k = 0 .. floor(duration_s * rate)``; every message
of a tick is stamped (and logged at) ``start_ns + t_s``, frame ``frame_id`` (``support``).  The
support inputs carry the scenario's support state at ``t_s``: AccelStamped = kinematic
acceleration and angular acceleration; Imu = specific force (gravity included), angular velocity,
and the orientation (roll, pitch; yaw 0) that tilts gravity into the frame, as the node reads them.

``/diagnostics`` carries the node's key values (:func:`~multistring_sim.logs.sim_messages.suspension_values`)
including ``events``: the core's events since the previous tick, exact (``t_s`` and speeds as the
core returned them), so an analysis of the bag sees every switch, slack and impact at its located
time, not rounded to a tick.  The node's input counters are left out (there is no transport).

The bag's ``metadata.yaml`` ``custom_data`` holds ``multistring_sim.scenario`` (the scenario mapping
as YAML, without its support motion when that is not plain data) and ``multistring_sim.source``
(``simulate``), so an analysis can compute the static tensions.

Messages are rosbags' typestore classes (:func:`build`, missing fields zero as in rclpy, a
Quaternion's ``w`` 1): no middleware import.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
import yaml
from rosbags.interfaces import Nodetype

from ..errors import ConfigError
from ..physics.kinematics import SupportState
from ..physics.simulation import Simulation
from ..physics.statics import stability_margin
from .bag_writer import BagWriter, BagWriterConfig
from .schemas import JAZZY, MessageTypes
from .sim_messages import (
    INPUT_TOPICS,
    OUTPUT_TOPICS,
    STATUS_NAME,
    WRENCH_TYPE,
    AlertLimits,
    assess,
    event_text,
    level_and_message,
    suspension_values,
    wrench_force_n,
)

SCENARIO_KEY = 'multistring_sim.scenario'
SOURCE_KEY = 'multistring_sim.source'

_NUMPY = {'float64': np.float64, 'float32': np.float32, 'int8': np.int8, 'int16': np.int16, 'int32': np.int32,
          'int64': np.int64, 'uint8': np.uint8, 'uint16': np.uint16, 'uint32': np.uint32, 'uint64': np.uint64,
          'byte': np.uint8, 'char': np.uint8, 'octet': np.uint8}


def _default(types: MessageTypes, desc: tuple[Any, Any]) -> Any:
    kind, arg = desc
    if kind == Nodetype.BASE:
        name = arg[0]
        if name == 'string':
            return ''
        if name == 'bool':
            return False
        return 0.0 if name.startswith('float') else 0
    if kind == Nodetype.NAME:
        return build(arg, types)
    if kind == Nodetype.ARRAY:
        inner, size = arg
        if inner[0] == Nodetype.BASE and inner[1][0] in _NUMPY:
            return np.zeros(size, dtype=_NUMPY[inner[1][0]])
        return [_default(types, inner) for _ in range(size)]
    if kind == Nodetype.SEQUENCE:
        inner = arg[0]
        if inner[0] == Nodetype.BASE and inner[1][0] in _NUMPY:
            return np.zeros(0, dtype=_NUMPY[inner[1][0]])
        return []
    raise ConfigError('field descriptor', desc, 'a rosbags field descriptor')


def build(type_name: str, types: MessageTypes = JAZZY, /, **fields: Any) -> Any:
    """A rosbags message of ``type_name``; fields not given are zero ('' / False / empty), w = 1."""
    cls = types.message_class(type_name)
    _consts, defs = types.typestore.fielddefs[type_name]
    values = {}
    for name, desc in defs:
        if name in fields:
            values[name] = fields.pop(name)
        elif type_name == 'geometry_msgs/msg/Quaternion' and name == 'w':
            values[name] = 1.0
        else:
            values[name] = _default(types, desc)
    if fields:
        raise ConfigError(f'fields of {type_name}', sorted(fields), 'field names of the type')
    return cls(**values)


def quaternion_from_gravity(gravity_mps2: tuple[float, float, float]) -> tuple[float, float, float, float]:
    """(x, y, z, w) of the frame orientation (roll, pitch, yaw 0) whose ``R^T (0, 0, -g)`` is ``gravity_mps2``."""
    gx, gy, gz = gravity_mps2
    g = math.sqrt(gx * gx + gy * gy + gz * gz)
    if g == 0.0:
        return (0.0, 0.0, 0.0, 1.0)
    pitch = math.asin(max(-1.0, min(1.0, gx / g)))
    roll = math.atan2(-gy, -gz)
    sr, cr = math.sin(roll / 2), math.cos(roll / 2)
    sp, cp = math.sin(pitch / 2), math.cos(pitch / 2)
    return (sr * cp, cr * sp, -sr * sp, cr * cp)


def join(namespace: str, name: str) -> str:
    """Fully qualified topic of ``name`` (relative) under ``namespace``; absolute names stay."""
    if name.startswith('/'):
        return name
    ns = namespace.rstrip('/')
    return f'{ns}/{name}'


@dataclass(frozen=True)
class BagOptions:
    """How the offline bag imitates the node (its parameters of the same names)."""

    publish_rate_hz: float = 100.0
    markers_rate_hz: float = 10.0
    namespace: str = '/'
    node_name: str = 'simulator'
    frame_id: str = 'support'
    start_ns: int = 0
    limits: AlertLimits = AlertLimits()

    def __post_init__(self) -> None:
        r = self.publish_rate_hz
        if isinstance(r, bool) or not (isinstance(r, (int, float)) and math.isfinite(r) and 0.1 <= r <= 10000.0):
            raise ConfigError('publish_rate_hz', r, 'a rate in [0.1, 10000] Hz')
        m = self.markers_rate_hz
        if not (isinstance(m, (int, float)) and math.isfinite(m) and m > 0.0):
            raise ConfigError('markers_rate_hz', m, 'a rate > 0 Hz')
        if not self.namespace.startswith('/'):
            raise ConfigError('namespace', self.namespace, 'an absolute namespace such as / or /lars')
        if not self.frame_id:
            raise ConfigError('frame_id', self.frame_id, 'a non-empty frame name')
        if not (isinstance(self.start_ns, int) and self.start_ns >= 0):
            raise ConfigError('start_ns', self.start_ns, 'an integer time >= 0 in ns')

    @property
    def markers_every(self) -> int:
        return max(1, round(self.publish_rate_hz / self.markers_rate_hz))


class _Messages:
    """rosbags messages of one tick, the same fields as the node's."""

    def __init__(self, types: MessageTypes, frame_id: str) -> None:
        self.types = types
        self.frame_id = frame_id

    def b(self, type_name: str, /, **fields: Any) -> Any:
        return build(type_name, self.types, **fields)

    def header(self, stamp_ns: int, frame: str | None = None) -> Any:
        return self.b('std_msgs/msg/Header', stamp=self.b('builtin_interfaces/msg/Time', sec=stamp_ns // 10**9,
                                                          nanosec=stamp_ns % 10**9),
                      frame_id=self.frame_id if frame is None else frame)

    def v3(self, v: Any) -> Any:
        return self.b('geometry_msgs/msg/Vector3', x=float(v[0]), y=float(v[1]), z=float(v[2]))

    def point(self, v: Any) -> Any:
        return self.b('geometry_msgs/msg/Point', x=float(v[0]), y=float(v[1]), z=float(v[2]))

    def accel(self, h: Any, s: SupportState) -> Any:
        return self.b('geometry_msgs/msg/AccelStamped', header=h,
                      accel=self.b('geometry_msgs/msg/Accel', linear=self.v3(s.linear_accel_mps2),
                                   angular=self.v3(s.angular_accel_rps2)))

    def imu(self, h: Any, s: SupportState) -> Any:
        q = quaternion_from_gravity(s.gravity_mps2)
        return self.b('sensor_msgs/msg/Imu', header=h,
                      orientation=self.b('geometry_msgs/msg/Quaternion', x=q[0], y=q[1], z=q[2], w=q[3]),
                      angular_velocity=self.v3(s.angular_velocity_rps),
                      linear_acceleration=self.v3(s.specific_force_mps2))

    def pose(self, h: Any, x: Any) -> Any:
        return self.b('geometry_msgs/msg/PoseStamped', header=h,
                      pose=self.b('geometry_msgs/msg/Pose', position=self.point(x)))

    def twist(self, h: Any, v: Any) -> Any:
        return self.b('geometry_msgs/msg/TwistStamped', header=h,
                      twist=self.b('geometry_msgs/msg/Twist', linear=self.v3(v)))

    def joint_state(self, h: Any, snap: Any) -> Any:
        return self.b('sensor_msgs/msg/JointState', header=h, name=[s.name for s in snap.strings],
                      position=np.array([s.length_m for s in snap.strings], dtype=np.float64),
                      velocity=np.array([s.rate_mps for s in snap.strings], dtype=np.float64),
                      effort=np.array([s.tension_n for s in snap.strings], dtype=np.float64))

    def wrench(self, h: Any, force: Any) -> Any:
        return self.b(WRENCH_TYPE, header=h, wrench=self.b('geometry_msgs/msg/Wrench', force=self.v3(force)))

    def float64(self, value: float) -> Any:
        return self.b('std_msgs/msg/Float64', data=float(value))

    def markers(self, h: Any, snap: Any, anchors: Any, swl_n: float) -> Any:
        b = self.b
        pts, cols = [], []
        x = snap.position_m
        for s, a in zip(snap.strings, anchors, strict=True):
            frac = min(1.0, max(0.0, s.tension_n / swl_n))
            col = b('std_msgs/msg/ColorRGBA', r=frac, g=1.0 - frac, b=0.0, a=1.0) if s.taut else \
                b('std_msgs/msg/ColorRGBA', r=0.5, g=0.5, b=0.5, a=0.6)
            pts += [self.point(a), self.point(x)]
            cols += [col, col]
        lines = b('visualization_msgs/msg/Marker', header=h, ns='strings', id=0, type=5, action=0,
                  scale=self.v3((0.01, 0.0, 0.0)), points=pts, colors=cols,
                  color=b('std_msgs/msg/ColorRGBA', r=0.0, g=1.0, b=0.0, a=1.0))
        load = b('visualization_msgs/msg/Marker', header=h, ns='load', id=1, type=2, action=0,
                 pose=b('geometry_msgs/msg/Pose', position=self.point(x)), scale=self.v3((0.1, 0.1, 0.1)),
                 color=b('std_msgs/msg/ColorRGBA', r=0.2, g=0.4, b=1.0, a=1.0))
        return b('visualization_msgs/msg/MarkerArray', markers=[lines, load])

    def diagnostics(self, h: Any, level: int, name: str, message: str, hardware_id: str,
                    values: list[tuple[str, str]]) -> Any:
        b = self.b
        status = b('diagnostic_msgs/msg/DiagnosticStatus', level=level, name=name,
                   message=message, hardware_id=hardware_id,
                   values=[b('diagnostic_msgs/msg/KeyValue', key=k, value=v) for k, v in values])
        return b('diagnostic_msgs/msg/DiagnosticArray', header=h, status=[status])


def scenario_yaml(raw: Any) -> str:
    """The scenario mapping as YAML text (for ``custom_data``); support left out when not plain data."""
    data = dict(raw)
    try:
        return yaml.safe_dump(data, sort_keys=False)
    except yaml.YAMLError:
        data.pop('support', None)
        return yaml.safe_dump(data, sort_keys=False)


def simulation_ticks(cfg: Any, duration_s: float, options: BagOptions) -> Iterator[tuple[int, float, Any, Any]]:
    """``(k, t_s, snapshot, simulation)`` at every tick of the bag (the core advanced to ``t_s``)."""
    sim = Simulation(cfg.scenario, cfg.motion, cfg.settings)
    n = math.floor(duration_s * options.publish_rate_hz + 1e-9)
    for k in range(n + 1):
        t_s = k / options.publish_rate_hz
        yield k, t_s, sim.advance_to(t_s), sim


def write_simulation_bag(cfg: Any, duration_s: float, out_path: str | os.PathLike[str],
                         publish_rate_hz: float = 100.0, *, options: BagOptions | None = None,
                         types: MessageTypes = JAZZY, writer_config: BagWriterConfig | None = None,
                         source: str = 'simulate', extra_custom_data: dict[str, str] | None = None,
                         progress: Callable[[float], None] | None = None) -> dict[str, int]:
    """Simulate ``cfg`` (a :class:`~multistring_sim.config.ScenarioConfig`) for ``duration_s`` into a bag.

    ``out_path`` must not exist (or be an empty directory); BagError otherwise, naming it.
    Returns the message count per topic.  ``options`` overrides ``publish_rate_hz``.
    """
    if not (isinstance(duration_s, (int, float)) and math.isfinite(duration_s) and duration_s > 0.0):
        raise ConfigError('duration_s', duration_s, 'a finite time > 0 in s')
    opt = options or BagOptions(publish_rate_hz=publish_rate_hz)
    scen = cfg.scenario
    geo = scen.geometry
    anchors = [s.anchor_m for s in geo.strings]
    ns = opt.namespace
    t_accel, t_imu = (join(ns, n) for n, _ in INPUT_TOPICS)
    out = {n: join(ns, n) for n, _ in OUTPUT_TOPICS}
    t_wrench = [join(ns, f'strings/{name}/wrench') for name in geo.names]
    custom = {SCENARIO_KEY: scenario_yaml(cfg.raw), SOURCE_KEY: source, **(extra_custom_data or {})}
    m = _Messages(types, opt.frame_id)
    status_name = f'{opt.node_name}: {STATUS_NAME}'
    hardware_id = join(ns, opt.node_name)
    last_event = 'none'
    peak_prev: dict[str, float] = {}
    with BagWriter(out_path, config=writer_config, types=types, custom_data=custom) as w:
        for topic, type_name in ((t_accel, INPUT_TOPICS[0][1]), (t_imu, INPUT_TOPICS[1][1]),
                                 *((out[n], t) for n, t in OUTPUT_TOPICS[:4]), *((t, WRENCH_TYPE) for t in t_wrench),
                                 *((out[n], t) for n, t in OUTPUT_TOPICS[4:])):
            w.add_topic(topic, type_name)
        for k, t_s, snap, sim in simulation_ticks(cfg, duration_s, opt):
            stamp = opt.start_ns + round(t_s * 1e9)
            h = m.header(stamp)
            state = cfg.motion.state(t_s)
            w.write(t_accel, m.accel(h, state), stamp)
            w.write(t_imu, m.imu(h, state), stamp)
            margin = stability_margin(geo, scen.mass_kg, state)
            for e in snap.events:
                last_event = event_text(e)
            peaks = sim.peak_tension_n
            peak_over = [n for n, p in peaks.items() if p > opt.limits.swl_n and p > peak_prev.get(n, 0.0)]
            peak_prev = peaks
            w.write(out['mass/pose'], m.pose(h, snap.position_m), stamp)
            w.write(out['mass/twist'], m.twist(h, snap.velocity_mps), stamp)
            w.write(out['strings/state'], m.joint_state(h, snap), stamp)
            for topic, s, a in zip(t_wrench, snap.strings, anchors, strict=True):
                w.write(topic, m.wrench(h, wrench_force_n(snap.position_m, a, s.tension_n)), stamp)
            w.write(out['stability/margin'], m.float64(margin), stamp, stamp)
            if (k + 1) % opt.markers_every == 0:  # the node's tick counter starts at 1
                w.write(out['markers'], m.markers(h, snap, anchors, opt.limits.swl_n), stamp)
            a = assess(snap, margin, geo.rest_point_m, opt.limits, peak_over)
            level, message = level_and_message(a.errors, a.warnings)
            values = suspension_values(snap, margin, opt.limits.margin_warn, a, peaks, last_event, sim.events_total)
            w.write(out['/diagnostics'], m.diagnostics(m.header(stamp, ''), level, status_name, message,
                                                       hardware_id, values), stamp)
            if progress is not None:
                progress(t_s / duration_s)
        return w.message_counts
