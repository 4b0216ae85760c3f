"""Offline bags: a simulation written as the live simulator node would have published it.

``write_simulation_bag(cfg, duration_s, out_path)`` runs the scenario on its own support motion
tick by tick (:func:`multistring_sim.app.offline.simulation_reports`, the node's monitor) and writes
a rosbag2 (MCAP) bag with :class:`~multistring_sim.logs.bag_writer.BagWriter` whose messages come
from the node's own message builder (:mod:`multistring_sim.ros.messages`, rosbags' classes): the
same topics, types, frames, values and rates as the node (names relative to ``namespace``), plus
the support inputs:

* ``support/accel`` (AccelStamped: kinematic and angular acceleration) and ``support/imu`` (Imu:
  specific force, angular velocity, and the orientation (roll, pitch; yaw 0) that tilts gravity
  into the frame) every tick, carrying the scenario's support state at ``t_s``, as the node reads them;
* the node's outputs (see :mod:`multistring_sim.ros.messages`; ``winch/state`` when the scenario has
  winches, driven by its offline command profile; ``water/surface``, ``water/submerged_fraction`` and
  ``water/wrench`` when it has water, from ``Snapshot.water``), ``/tf_static`` once at the first tick.

Ticks are at ``t_s = k / publish_rate_hz`` for ``k = 0 .. floor(duration_s * rate)``; every message
of a tick is stamped (and logged at) ``start_ns + t_s``.  ``/diagnostics`` goes out every tick by
default (``diagnostics_rate_hz`` None: an offline bag has no latency to save, and an analysis then
sees the exact margin and events at every tick); its ``events`` key carries the core's events since
the previous ``/diagnostics``, exact.  The node's input counters are left out (there is no transport).

The bag's ``metadata.yaml`` ``custom_data`` holds ``multistring_sim.scenario`` (the scenario mapping
as YAML, without its support motion when that is not plain data) and ``multistring_sim.source``.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass

from ..app.conditioner import quaternion_from_gravity
from ..app.monitor import AlertLimits
from ..app.offline import simulation_reports, tick_count
from ..errors import ConfigError
from ..logs.bag_writer import LATCHED_QOS, BagWriter, BagWriterConfig
from ..logs.schemas import JAZZY, MessageTypes
from ..logs.sim_bag import SCENARIO_KEY, SOURCE_KEY, rosbags_factory, scenario_yaml
from .messages import (
    INPUT_TOPICS,
    OUTPUT_TOPICS,
    STATUS_NAME,
    TF_TYPE,
    WATER_TOPICS,
    WRENCH_TYPE,
    DiagnosticsGate,
    Identity,
    MessageBuilder,
    RateGate,
    every_tick_or,
)
from .winch_commands import JOINT_STATE, STATE_TOPIC


def join(namespace: str, name: str) -> str:
    """Fully qualified topic of ``name`` (relative) under ``namespace``; absolute names stay."""
    if name.startswith('/'):
        return name
    return f'{namespace.rstrip("/")}/{name}'


@dataclass(frozen=True)
class BagOptions:
    """How the offline bag imitates the node (its parameters of the same names)."""

    publish_rate_hz: float = 100.0
    markers_rate_hz: float = 10.0
    diagnostics_rate_hz: float | None = None  # None: every tick
    namespace: str = '/'
    node_name: str = 'simulator'
    frame_id: str = 'support'
    load_frame_id: str = 'load'
    start_ns: int = 0
    limits: AlertLimits = AlertLimits()

    def __post_init__(self) -> None:
        r = self.publish_rate_hz
        if isinstance(r, bool) or not (isinstance(r, (int, float)) and math.isfinite(r) and 0.1 <= r <= 10000.0):
            raise ConfigError('publish_rate_hz', r, 'a rate in [0.1, 10000] Hz')
        for key in ('markers_rate_hz', 'diagnostics_rate_hz'):
            m = getattr(self, key)
            if m is None and key == 'diagnostics_rate_hz':
                continue
            if isinstance(m, bool) or not (isinstance(m, (int, float)) and math.isfinite(m) and m > 0.0):
                raise ConfigError(key, m, 'a rate > 0 Hz')
        if not self.namespace.startswith('/'):
            raise ConfigError('namespace', self.namespace, 'an absolute namespace such as / or /lars')
        for key in ('frame_id', 'load_frame_id'):
            if not getattr(self, key):
                raise ConfigError(key, getattr(self, key), 'a non-empty frame name')
        if isinstance(self.start_ns, bool) or not (isinstance(self.start_ns, int) and self.start_ns >= 0):
            raise ConfigError('start_ns', self.start_ns, 'an integer time >= 0 in ns')


def write_simulation_bag(cfg: object, duration_s: float, out_path: str | os.PathLike[str],
                         publish_rate_hz: float = 100.0, *, options: BagOptions | None = None,
                         types: MessageTypes = JAZZY, writer_config: BagWriterConfig | None = None,
                         source: str = 'simulate', extra_custom_data: dict[str, str] | None = None,
                         progress: Callable[[float], None] | None = None) -> dict[str, int]:
    """Simulate ``cfg`` (a :class:`~multistring_sim.config.ScenarioConfig`) for ``duration_s`` into a bag.

    ``out_path`` must not exist (or be an empty directory); BagError otherwise, naming it.
    Returns the message count per topic.  ``options`` overrides ``publish_rate_hz``.
    """
    opt = options or BagOptions(publish_rate_hz=publish_rate_hz)
    tick_count(duration_s, opt.publish_rate_hz)  # refuse an unbounded run before creating anything
    scen = cfg.scenario  # type: ignore[attr-defined]
    geo = scen.geometry
    ns = opt.namespace
    t_accel, t_imu = (join(ns, n) for n, _ in INPUT_TOPICS)
    out = {n: join(ns, n) for n, _ in OUTPUT_TOPICS}
    t_wrench = [join(ns, f'strings/{name}/wrench') for name in geo.names]
    t_winch = join(ns, STATE_TOPIC) if scen.winches else None
    t_water = [join(ns, n) for n, _ in WATER_TOPICS] if getattr(cfg, 'water', None) is not None else []
    custom = {SCENARIO_KEY: scenario_yaml(cfg.raw), SOURCE_KEY: source,  # type: ignore[attr-defined]
              **(extra_custom_data or {})}
    b = MessageBuilder(rosbags_factory(types), Identity.of(
        opt.frame_id, opt.load_frame_id, f'{opt.node_name}: {STATUS_NAME}', join(ns, opt.node_name), scen))
    markers = RateGate(every_tick_or(opt.markers_rate_hz, opt.publish_rate_hz))
    diag = DiagnosticsGate(None if opt.diagnostics_rate_hz is None else
                           every_tick_or(opt.diagnostics_rate_hz, opt.publish_rate_hz))
    with BagWriter(out_path, config=writer_config, types=types, custom_data=custom) as w:
        for topic, type_name in ((t_accel, INPUT_TOPICS[0][1]), (t_imu, INPUT_TOPICS[1][1]),
                                 *((out[n], t) for n, t in OUTPUT_TOPICS[:3]), *((t, WRENCH_TYPE) for t in t_wrench),
                                 *((out[n], t) for n, t in OUTPUT_TOPICS[3:]), ('/tf', TF_TYPE)):
            w.add_topic(topic, type_name)
        if t_winch is not None:
            w.add_topic(t_winch, JOINT_STATE)
        for topic, (_, type_name) in zip(t_water, WATER_TOPICS, strict=False):
            w.add_topic(topic, type_name)
        w.add_topic('/tf_static', TF_TYPE, (LATCHED_QOS,))
        for k, t_s, r in simulation_reports(cfg, duration_s, opt.publish_rate_hz, opt.limits):
            stamp = opt.start_ns + round(t_s * 1e9)
            s = r.support
            w.write(t_accel, b.accel(stamp, s), stamp)
            w.write(t_imu, b.imu(stamp, s, quaternion_from_gravity(s.gravity_mps2)), stamp)
            if k == 0:
                w.write('/tf_static', b.tf_static(stamp), stamp)
            w.write(out['mass/pose'], b.pose(stamp, r), stamp)
            w.write(out['mass/twist'], b.twist(stamp, r), stamp)
            w.write(out['strings/state'], b.joint_state(stamp, r), stamp)
            if t_winch is not None:
                w.write(t_winch, b.winch_state(stamp, r), stamp)
            for topic, msg in zip(t_wrench, b.wrenches(stamp, r), strict=True):
                w.write(topic, msg, stamp)
            if t_water and getattr(r.snapshot, 'water', None) is not None:
                w.write(t_water[0], b.water_surface(stamp, r), stamp)
                w.write(t_water[1], b.water_fraction(r), stamp, stamp)
                w.write(t_water[2], b.water_wrench(stamp, r), stamp)
            w.write(out['stability/margin'], b.margin(r), stamp, stamp)
            w.write('/tf', b.tf(stamp, r), stamp)
            if markers.due(stamp):
                w.write(out['markers'], b.markers(stamp, r, opt.limits.swl_n), stamp)
            shown = diag.offer(stamp, r)
            if shown is not None:
                w.write(out['/diagnostics'], b.diagnostics(stamp, shown), stamp)
            if progress is not None:
                progress(t_s / duration_s)
        return w.message_counts
