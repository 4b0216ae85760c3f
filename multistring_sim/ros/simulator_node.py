"""The simulator node: support motion in, load, strings, margin and alerts out (DESIGN.md contract).

    simulator [--transport dds|rclpy] --ros-args --params-file config/simulator_params.yaml \\
              -p mass_kg:=2.0 -r __ns:=/crane

A thin shell around the physics core: it declares its parameters, turns them once into a frozen
:class:`SimulatorConfig` (the scenario through ``multistring_sim.config``), feeds the input
samples into a :class:`~multistring_sim.physics.kinematics.SampledSupport`, asks the
:class:`~multistring_sim.physics.simulation.Simulation` to advance to the node's clock at every
publish tick and converts the snapshot into messages.

Time.  The simulation starts (t_s = 0, the scenario's initial state) at the stamp of the first
accepted input sample; a sample stamped ``s`` enters the support motion at ``s - start``, outputs
are stamped ``start + t_s``.  At each publish tick (``publish_rate_hz`` on the node's clock, which
is ``/clock`` under ``use_sim_time``) the core is advanced to ``now - start``; its integrator takes
steps of at most ``1 / physics_rate_hz`` between the events it locates exactly.  Before the first
sample only ``/diagnostics`` is published (WARN, waiting for input).  With ``publish_on_input``
(system clock only) each accepted sample triggers a tick at once, for the lowest latency; the
timer then only ticks when no sample came for a publish period.

Inputs (``input`` says which one drives the support; messages on the other are counted, not used;
subscribed BEST_EFFORT KEEP_LAST 10 by default so that sensor-data publishers match, or RELIABLE
with ``input_reliability:=reliable``):

* ``support/accel`` (AccelStamped): linear = the support origin's kinematic acceleration (gravity
  not included), angular = angular acceleration, support frame; gravity is taken level (0, 0, -g);
  the angular velocity is the trapezoidal integral of the angular acceleration from 0 at start.
* ``support/imu`` (Imu): ``linear_acceleration`` is specific force (+g up when level at rest);
  the orientation, when given (``orientation_covariance[0] != -1`` and a unit quaternion), tilts
  gravity into the frame (``R^T (0, 0, -g)``), else the frame is taken level; the kinematic
  acceleration is ``specific force + gravity in the frame``; the angular acceleration is the
  backward difference of successive angular velocities (0 for the first sample).

The sample buffer is ordered by stamp; between samples every component is interpolated linearly
(``SampledSupport``), past the last sample it is held.  A sample is rejected and counted when a
value is not finite, when its ``header.frame_id`` is not the expected one (``input_frame_id``, by
default ``frame_id``), or when an orientation is not a unit quaternion; a sample whose stamp is
equal to (duplicate) or before (out of order) the newest accepted one is dropped and counted.
When no sample has been accepted for ``input_timeout_s`` of node time, ``/diagnostics`` turns WARN
and the hold policy applies: the last sample is held (the support keeps its last acceleration,
angular velocity and tilt) until samples arrive again.

Alerts on ``/diagnostics`` (one DiagnosticStatus, name ``<node>: suspension``):
OK; WARN when the margin is below ``margin_warn``, the input has timed out, or samples were
rejected since the previous tick; ERROR when the margin is negative, the load has left its rest
point (more than ``rest_tolerance_m`` from it or moving faster than ``rest_speed_mps``), the load is
in free flight, or a string carries more than ``swl_n`` (now, or at a peak since the previous tick).
Key values: margin, margin_warn, mode (rest while the load is within rest_tolerance_m of its rest
point and slower than rest_speed_mps, else the core's swing / free_flight), core_mode, taut_strings,
tension_n.<s>, peak_tension_n, last_event, events (the core's events since the previous tick, exact:
JSON of Event.as_dict(), see multistring_sim.logs.sim_messages),
events_total, displacement_m, input, input_received, input_accepted, input_rejected_nonfinite,
input_rejected_frame, input_dropped_out_of_order, input_dropped_duplicate, input_ignored,
input_age_s, sim_time_s.  Should the physics core raise, the node stays up and publishes ERROR
with the reason on ``/diagnostics`` (and no more state outputs).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from ..app import schema
from ..app.scenario import load_scenario_mapping, scenario_from_mapping
from ..app.schema import unflatten
from ..errors import ConfigError
from ..logs.sim_messages import AlertLimits, assess, event_text, level_and_message, suspension_values, wrench_force_n
from ..physics.kinematics import SampledSupport, SupportState, Vec3
from ..physics.model import Scenario
from ..physics.simulation import IntegratorSettings, Simulation
from ..physics.statics import stability_margin
from .args import flatten as ros_flatten
from .args import refuse_undeclared_parameters
from .node_api import DEFAULT_QOS, Node, ParameterSpec, QoS, stamp_ns
from .runtime import run

INF = math.inf

#: The node's parameters, generated from the one scenario schema (multistring_sim.app.schema):
#: the scenario keys the node has (dotted names of the YAML scenario; a custom geometry as three
#: flat arrays) and its own.  Same defaults, same ranges as a scenario YAML; only the keys the
#: chosen preset / string model uses are passed to the scenario (a key given for another preset
#: is refused by the scenario's own check).
PARAMETER_KEYS: tuple[schema.Key, ...] = schema.node_scenario_keys() + schema.NODE_KEYS
SCENARIO_PARAMETERS: tuple[ParameterSpec, ...] = tuple(
    ParameterSpec(k.name, schema.node_default(k), schema.node_description(k), read_only=not k.live,
                  **schema.node_limits(k)) for k in schema.node_scenario_keys())
NODE_PARAMETERS: tuple[ParameterSpec, ...] = tuple(
    ParameterSpec(k.name, schema.node_default(k), schema.node_description(k), read_only=not k.live,
                  **schema.node_limits(k)) for k in schema.NODE_KEYS)

#: Alert thresholds that may change while the node runs; every other parameter is read-only.
LIVE_PARAMETERS = tuple(k.name for k in PARAMETER_KEYS if k.live)


@dataclass(frozen=True)
class SimulatorConfig:
    """The node's parameters, validated once at start."""

    scenario: Scenario
    settings: IntegratorSettings
    physics_rate_hz: float
    publish_rate_hz: float
    markers_rate_hz: float
    frame_id: str
    input_frame_id: str
    input: str
    input_reliability: str
    publish_on_input: bool
    margin_warn: float
    swl_n: float
    input_timeout_s: float
    rest_tolerance_m: float
    rest_speed_mps: float

    def __post_init__(self) -> None:
        if self.publish_rate_hz > self.physics_rate_hz:
            raise ConfigError('publish_rate_hz', self.publish_rate_hz,
                              f'a rate <= physics_rate_hz ({self.physics_rate_hz:g} Hz)')
        if not self.frame_id:
            raise ConfigError('frame_id', self.frame_id, 'a non-empty frame name')

    @property
    def markers_every(self) -> int:
        """Markers go out every this many publish ticks."""
        return max(1, round(self.publish_rate_hz / self.markers_rate_hz))

    @property
    def publish_period_ns(self) -> int:
        return round(1e9 / self.publish_rate_hz)

    @property
    def expected_input_frame(self) -> str:
        return self.input_frame_id or self.frame_id


def scenario_mapping(params: dict[str, Any], given: set[str], soft: set[str] | frozenset[str] = frozenset(),
                     note: Any = None) -> dict[str, Any]:
    """The scenario mapping (as a YAML scenario) from the flat parameters.

    Keys the preset / model does not use are left out unless they were explicitly given
    (``given``), in which case the scenario's own check refuses them by name; those given only by
    the scenario file (``soft``) are dropped with a ``note`` instead (a file's rigid
    ``restitution`` once ``strings.model`` is ``elastic``).  A required key (EA of an elastic
    string, declared NaN) is passed only when given, so the scenario refuses it when it is missing.
    """
    selectors = {'geometry.preset': params['geometry.preset'], 'strings.model': params['strings.model']}
    flat: dict[str, Any] = {}
    for k in schema.node_scenario_keys():
        if k.name in ('geometry.string_names', 'geometry.anchors_m', 'geometry.rest_lengths_m',
                      'initial.position_m', 'initial.velocity_mps', 'initial.swing_angle_deg',
                      'initial.swing_rate_deg_s'):
            continue
        value = params[k.name]
        if not k.applies(selectors):
            if k.name in given and k.name not in soft:
                flat[k.name] = value
            elif k.name in soft and note is not None:
                note(f'scenario_file: {k.name} = {value!r} ignored (a key of {k.when[0]} '  # type: ignore[index]
                     f'{" or ".join(k.when[1])})')  # type: ignore[index]
            continue
        if k.required and k.name not in given and isinstance(value, float) and math.isnan(value):
            continue
        flat[k.name] = value
    custom_keys = ('geometry.string_names', 'geometry.anchors_m', 'geometry.rest_lengths_m')
    if selectors['geometry.preset'] == 'custom':
        names = list(params['geometry.string_names'])
        anchors = list(params['geometry.anchors_m'])
        lengths = list(params['geometry.rest_lengths_m'])
        if len(anchors) != 3 * len(names):
            raise ConfigError('geometry.anchors_m', anchors, f'3 coordinates per string ({3 * len(names)} numbers '
                              f'for {len(names)} strings)')
        if len(lengths) != len(names):
            raise ConfigError('geometry.rest_lengths_m', lengths, f'one rest length per string ({len(names)})')
        flat['geometry.strings'] = [{'name': n, 'anchor_m': anchors[3 * i:3 * i + 3], 'rest_length_m': lengths[i]}
                                    for i, n in enumerate(names)]
    elif any(name in given and name not in soft for name in custom_keys):
        first = next(name for name in custom_keys if name in given and name not in soft)
        raise ConfigError(first, params[first], "a key of geometry.preset 'custom' only")
    pos, vel = list(params['initial.position_m']), list(params['initial.velocity_mps'])
    unset: tuple[list[float], ...] = ([], [0.0])
    if pos not in unset:
        flat['initial.position_m'] = pos
        if vel not in unset:
            flat['initial.velocity_mps'] = vel
        for name in ('initial.swing_angle_deg', 'initial.swing_rate_deg_s'):
            if name in given:
                flat[name] = params[name]
    else:
        if vel not in unset and 'initial.velocity_mps' in given:
            flat['initial.velocity_mps'] = vel  # refused by the scenario: only with initial.position_m
        flat['initial.swing_angle_deg'] = params['initial.swing_angle_deg']
        flat['initial.swing_rate_deg_s'] = params['initial.swing_rate_deg_s']
    return unflatten(flat)


def scenario_file_defaults(path: str) -> dict[str, Any]:
    """The parameters a scenario YAML file (``multistring-sim simulate``'s format) gives the node.

    ``support.*``, ``name`` and ``description`` are left out (the node's support motion comes from
    its input topics); a custom geometry's ``strings`` list becomes ``geometry.string_names``,
    ``geometry.anchors_m`` and ``geometry.rest_lengths_m``.
    """
    raw = dict(load_scenario_mapping(path))
    for k in ('support', 'name', 'description'):
        raw.pop(k, None)
    geo = raw.get('geometry')
    if isinstance(geo, dict) and isinstance(geo.get('strings'), list):
        geo = dict(geo)
        strings = geo.pop('strings')
        try:
            geo['string_names'] = [str(s.get('name', f's{i + 1}')) for i, s in enumerate(strings)]
            geo['anchors_m'] = [float(c) for s in strings for c in s['anchor_m']]
            geo['rest_lengths_m'] = [float(s['rest_length_m']) for s in strings]
        except (AttributeError, KeyError, TypeError, ValueError, OverflowError):
            raise ConfigError(f'{path}: geometry.strings', strings,
                              'a list of {name, anchor_m: [x, y, z], rest_length_m}') from None
        raw['geometry'] = geo
    flat = ros_flatten(raw)  # each value checked as a ROS parameter value (types, int64)
    known = {k.name for k in schema.node_scenario_keys()}
    for key, value in flat.items():
        if key not in known:
            raise ConfigError(f'{path}: {key}', value, 'a scenario key the simulator has as a parameter (one of '
                              + ', '.join(sorted(known)) + ')')
    return flat


def declare_parameters(node: Node) -> SimulatorConfig:
    """Declare every parameter on ``node`` and build the frozen config (ConfigError if invalid).

    ``scenario_file`` (a scenario YAML) is read first: its keys become the defaults of the scenario
    parameters; params files and ``-p`` still win over it.  Overrides that name no parameter are
    refused.
    """
    path = node.declare_parameter('scenario_file', '', 'Scenario YAML file whose keys are the defaults of the '
                                  'scenario parameters ("" = none); params files and -p win over it.',
                                  read_only=True)
    from_file = scenario_file_defaults(path) if path else {}
    for spec in SCENARIO_PARAMETERS + NODE_PARAMETERS:
        default = spec.default
        if spec.name in from_file:  # checked against the parameter (its type stays the schema's)
            try:
                default = spec.check(from_file[spec.name])
            except ConfigError as exc:
                raise ConfigError(f'{path}: {exc.key}', exc.value, exc.allowed) from None
        node.declare_parameter(spec.name, default, spec.description,
                               range=spec.range, choices=spec.choices, exclusive_low=spec.exclusive_low,
                               exclusive_high=spec.exclusive_high, read_only=spec.read_only)
    refuse_undeclared_parameters(node, 'the simulator')
    explicit = node.overridden_names()
    return config_from_parameters(node.parameters(), explicit | set(from_file), set(from_file) - explicit,
                                  note=node.logger.info)


def config_from_parameters(p: dict[str, Any], given: set[str], soft: set[str] | frozenset[str] = frozenset(),
                           note: Any = None) -> SimulatorConfig:
    """The frozen config from the flat parameter values (``given``: explicitly set; ``soft``: set
    only by the scenario file, see :func:`scenario_mapping`)."""
    cfg = scenario_from_mapping(scenario_mapping(p, given, soft, note))
    settings = dataclasses.replace(cfg.settings, max_step_s=min(cfg.settings.max_step_s, 1.0 / p['physics_rate_hz']))
    return SimulatorConfig(
        scenario=cfg.scenario, settings=settings, physics_rate_hz=p['physics_rate_hz'],
        publish_rate_hz=p['publish_rate_hz'], markers_rate_hz=p['markers_rate_hz'], frame_id=p['frame_id'],
        input_frame_id=p['input_frame_id'],
        input=p['input'], input_reliability=p['input_reliability'], publish_on_input=p['publish_on_input'],
        margin_warn=p['margin_warn'], swl_n=p['swl_n'], input_timeout_s=p['input_timeout_s'],
        rest_tolerance_m=p['rest_tolerance_m'], rest_speed_mps=p['rest_speed_mps'])


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


def gravity_from_quaternion(x: float, y: float, z: float, w: float, g: float) -> Vec3:
    """Gravity in a frame whose orientation (frame -> world, ENU z up) is ``q``: ``R^T (0, 0, -g)``.

    The third row of R is (2(xz - wy), 2(yz + wx), 1 - 2(x^2 + y^2)); R^T e_z is that row.
    """
    r20 = 2.0 * (x * z - w * y)
    r21 = 2.0 * (y * z + w * x)
    r22 = 1.0 - 2.0 * (x * x + y * y)
    return (-g * r20, -g * r21, -g * r22)


@dataclass
class InputCounts:
    received: int = 0
    accepted: int = 0
    rejected_nonfinite: int = 0
    rejected_frame: int = 0
    rejected_orientation: int = 0
    dropped_out_of_order: int = 0
    dropped_duplicate: int = 0
    ignored: int = 0

    @property
    def rejected(self) -> int:
        return (self.rejected_nonfinite + self.rejected_frame + self.rejected_orientation
                + self.dropped_out_of_order + self.dropped_duplicate)


class SimulatorNode:
    """The node's behaviour on any transport (``Node``)."""

    STATUS_NAME = 'suspension'

    def __init__(self, node: Node) -> None:
        self.node = node
        self.config = declare_parameters(node)
        node.add_on_set_parameters_callback(self._on_parameters)
        c = self.config
        self._g = c.scenario.gravity_mps2
        self.support = SampledSupport(gravity_mps2=self._g)
        self.sim: Simulation | None = None
        self.start_ns: int | None = None
        self.counts = InputCounts()
        self._last_stamp_ns: int | None = None
        self._last_rx_ns: int | None = None
        self._prev_input: tuple[float, Vec3, Vec3] | None = None  # (t_s, angular vel, angular accel)
        self._rejected_reason = ''
        self._rejected_at_tick = 0
        self._last_event = 'none'
        self._peak_prev: dict[str, float] = {}
        self._stale_logged = False
        names = c.scenario.geometry.names
        self._names = names
        self._anchors = [s.anchor_m for s in c.scenario.geometry.strings]
        T = node.msg_type
        self.M = {k: T(v) for k, v in {
            'Pose': 'geometry_msgs/msg/PoseStamped', 'Twist': 'geometry_msgs/msg/TwistStamped',
            'JointState': 'sensor_msgs/msg/JointState', 'Wrench': 'geometry_msgs/msg/WrenchStamped',
            'Float64': 'std_msgs/msg/Float64', 'DiagArray': 'diagnostic_msgs/msg/DiagnosticArray',
            'Status': 'diagnostic_msgs/msg/DiagnosticStatus', 'KeyValue': 'diagnostic_msgs/msg/KeyValue',
            'MarkerArray': 'visualization_msgs/msg/MarkerArray', 'Marker': 'visualization_msgs/msg/Marker',
            'Header': 'std_msgs/msg/Header', 'Point': 'geometry_msgs/msg/Point',
            'Vector3': 'geometry_msgs/msg/Vector3', 'Quaternion': 'geometry_msgs/msg/Quaternion',
            'ColorRGBA': 'std_msgs/msg/ColorRGBA', 'Duration': 'builtin_interfaces/msg/Duration',
        }.items()}
        q = DEFAULT_QOS
        self.pub_pose = node.create_publisher('geometry_msgs/msg/PoseStamped', 'mass/pose', q)
        self.pub_twist = node.create_publisher('geometry_msgs/msg/TwistStamped', 'mass/twist', q)
        self.pub_state = node.create_publisher('sensor_msgs/msg/JointState', 'strings/state', q)
        self.pub_wrench = [node.create_publisher('geometry_msgs/msg/WrenchStamped', f'strings/{n}/wrench', q)
                           for n in names]
        self.pub_margin = node.create_publisher('std_msgs/msg/Float64', 'stability/margin', q)
        self.pub_markers = node.create_publisher('visualization_msgs/msg/MarkerArray', 'markers', q)
        self.pub_diag = node.create_publisher('diagnostic_msgs/msg/DiagnosticArray', '/diagnostics', q)
        qin = QoS(10, c.input_reliability == 'reliable', False)
        node.create_subscription('geometry_msgs/msg/AccelStamped', 'support/accel', self.on_accel, qin)
        node.create_subscription('sensor_msgs/msg/Imu', 'support/imu', self.on_imu, qin)
        self._timer = node.create_timer(1.0 / c.publish_rate_hz, self.tick)
        self._tick_count = 0
        self._failure = ''
        self._tick_on_input = c.publish_on_input and not node.use_sim_time
        self._last_input_tick_ns: int | None = None
        g = c.scenario.geometry
        node.logger.info(
            f'simulator: {g.preset} ({", ".join(names)}), {c.scenario.mass_kg:g} kg, '
            f'{type(c.scenario.strings).__name__}, input support/{c.input}, physics {c.physics_rate_hz:g} Hz, '
            f'publish {c.publish_rate_hz:g} Hz, sim time {node.use_sim_time}')

    # -- parameters -------------------------------------------------------------------------------
    def _on_parameters(self, changes: dict[str, Any]) -> None:
        for k in changes:
            if k not in LIVE_PARAMETERS:
                raise ConfigError(k, changes[k], 'no change: read-only after start (restart the node)')
        self.config = dataclasses.replace(self.config, **{k: v for k, v in changes.items()})

    # -- inputs -----------------------------------------------------------------------------------
    def _reject(self, reason: str, counter: str) -> None:
        setattr(self.counts, counter, getattr(self.counts, counter) + 1)
        self._rejected_reason = reason
        self._rejected_at_tick = self._tick_count + 1
        n = self.counts.rejected
        if n <= 5 or n % 100 == 0:
            self.node.logger.warning(f'input rejected ({n} so far): {reason}')

    def _check_header(self, header: Any, topic: str) -> int | None:
        frame = header.frame_id
        if frame != self.config.expected_input_frame:
            self._reject(f'{topic}: frame_id {frame!r}, expected {self.config.expected_input_frame!r}',
                         'rejected_frame')
            return None
        t_ns = stamp_ns(header.stamp)
        if self._last_stamp_ns is not None and t_ns <= self._last_stamp_ns:
            if t_ns == self._last_stamp_ns:
                self._reject(f'{topic}: duplicate stamp {t_ns} ns', 'dropped_duplicate')
            else:
                self._reject(f'{topic}: stamp {t_ns} ns before the newest sample {self._last_stamp_ns} ns',
                             'dropped_out_of_order')
            return None
        return t_ns

    def on_accel(self, msg: Any) -> None:
        self.counts.received += 1
        if self.config.input != 'accel':
            self.counts.ignored += 1
            return
        la, aa = msg.accel.linear, msg.accel.angular
        a = (float(la.x), float(la.y), float(la.z))
        dw = (float(aa.x), float(aa.y), float(aa.z))
        if not _finite(*a, *dw):
            self._reject(f'support/accel: non-finite value {a + dw}', 'rejected_nonfinite')
            return
        t_ns = self._check_header(msg.header, 'support/accel')
        if t_ns is None:
            return
        t_s = self._t_s(t_ns)
        if self._prev_input is None:
            w: Vec3 = (0.0, 0.0, 0.0)
        else:
            t0, w0, dw0 = self._prev_input
            h = t_s - t0
            w = (w0[0] + 0.5 * h * (dw0[0] + dw[0]), w0[1] + 0.5 * h * (dw0[1] + dw[1]),
                 w0[2] + 0.5 * h * (dw0[2] + dw[2]))
        self._accept(t_ns, t_s, SupportState(a, w, dw, (0.0, 0.0, -self._g)))
        self._prev_input = (t_s, w, dw)

    def on_imu(self, msg: Any) -> None:
        self.counts.received += 1
        if self.config.input != 'imu':
            self.counts.ignored += 1
            return
        f = (float(msg.linear_acceleration.x), float(msg.linear_acceleration.y),
             float(msg.linear_acceleration.z))
        w = (float(msg.angular_velocity.x), float(msg.angular_velocity.y), float(msg.angular_velocity.z))
        o = msg.orientation
        q = (float(o.x), float(o.y), float(o.z), float(o.w))
        has_orientation = float(msg.orientation_covariance[0]) != -1.0 and any(q)
        if not _finite(*f, *w, *(q if has_orientation else ())):
            self._reject(f'support/imu: non-finite value {f + w}', 'rejected_nonfinite')
            return
        if has_orientation and abs(math.sqrt(sum(c * c for c in q)) - 1.0) > 1e-3:
            self._reject(f'support/imu: orientation {q} is not a unit quaternion', 'rejected_orientation')
            return
        t_ns = self._check_header(msg.header, 'support/imu')
        if t_ns is None:
            return
        t_s = self._t_s(t_ns)
        grav = gravity_from_quaternion(*q, self._g) if has_orientation else (0.0, 0.0, -self._g)
        a = (f[0] + grav[0], f[1] + grav[1], f[2] + grav[2])
        if self._prev_input is None:
            dw: Vec3 = (0.0, 0.0, 0.0)
        else:
            t0, w0, _ = self._prev_input
            h = t_s - t0
            dw = ((w[0] - w0[0]) / h, (w[1] - w0[1]) / h, (w[2] - w0[2]) / h)
        self._accept(t_ns, t_s, SupportState(a, w, dw, grav))
        self._prev_input = (t_s, w, dw)

    def _t_s(self, t_ns: int) -> float:
        if self.start_ns is None:
            return 0.0
        return (t_ns - self.start_ns) * 1e-9

    def _accept(self, t_ns: int, t_s: float, state: SupportState) -> None:
        self.support.append(t_s, state)
        if self.start_ns is None:
            self.start_ns = t_ns
            self.sim = Simulation(self.config.scenario, self.support, self.config.settings)
            self.node.logger.info(f'first input sample at {t_ns} ns: simulation started')
        self._last_stamp_ns = t_ns
        self._last_rx_ns = self.node.now_ns()
        self.counts.accepted += 1
        if self._tick_on_input:
            self._last_input_tick_ns = self.node.now_ns()
            self._do_tick()
        if self._stale_logged:
            self.node.logger.info('input resumed')
            self._stale_logged = False

    # -- output tick ------------------------------------------------------------------------------
    def tick(self) -> None:
        """The publish timer's callback."""
        if self._tick_on_input and self._last_input_tick_ns is not None and \
                self.node.now_ns() - self._last_input_tick_ns < self.config.publish_period_ns:
            return
        self._do_tick()

    def _do_tick(self) -> None:
        self._tick_count += 1
        now = self.node.now_ns()
        c = self.config
        stale = self._last_rx_ns is not None and (now - self._last_rx_ns) * 1e-9 > c.input_timeout_s
        if stale and not self._stale_logged:
            self.node.logger.warning(f'no input on support/{c.input} for {c.input_timeout_s:g} s: '
                                     'holding the last sample')
            self._stale_logged = True
        if self.sim is None or self.start_ns is None:
            self._publish_waiting(now)
            return
        t_s = (now - self.start_ns) * 1e-9
        if t_s < self.sim.t_s:  # the clock went back (a replay restarted): keep the present state
            t_s = self.sim.t_s
        if self._failure:
            self._publish_failure(now)
            return
        try:
            snap = self.sim.advance_to(t_s)
        except Exception as exc:  # the core failed: say so on /diagnostics, keep the node up
            self._failure = f'physics failed at t = {self.sim.t_s:.6f} s: {type(exc).__name__}: {exc}'
            self.node.logger.error(self._failure)
            self._publish_failure(now)
            return
        self.support.discard_before(snap.t_s)
        stamp = self.node.time_msg(self.start_ns + round(snap.t_s * 1e9))
        support_state = self.support.state(snap.t_s)
        margin = stability_margin(c.scenario.geometry, c.scenario.mass_kg, support_state)
        for e in snap.events:
            self._last_event = event_text(e)
        peaks = self.sim.peak_tension_n
        peak_over = [n for n, p in peaks.items() if p > c.swl_n and p > self._peak_prev.get(n, 0.0)]
        self._peak_prev = peaks
        self._publish_state(stamp, snap)
        self.pub_margin.publish(self.M['Float64'](data=float(margin)))
        if self._tick_count % c.markers_every == 0:
            self._publish_markers(stamp, snap)
        self._publish_diagnostics(stamp, snap, margin, stale, peaks, peak_over, now)

    def _header(self, stamp: Any) -> Any:
        return self.M['Header'](stamp=stamp, frame_id=self.config.frame_id)

    def _publish_state(self, stamp: Any, snap: Any) -> None:
        M = self.M
        x, v = snap.position_m, snap.velocity_mps
        pose = M['Pose'](header=self._header(stamp))
        pose.pose.position = M['Point'](x=x[0], y=x[1], z=x[2])
        pose.pose.orientation = M['Quaternion'](x=0.0, y=0.0, z=0.0, w=1.0)
        self.pub_pose.publish(pose)
        tw = M['Twist'](header=self._header(stamp))
        tw.twist.linear = M['Vector3'](x=v[0], y=v[1], z=v[2])
        self.pub_twist.publish(tw)
        self.pub_state.publish(M['JointState'](
            header=self._header(stamp), name=[s.name for s in snap.strings],
            position=[float(s.length_m) for s in snap.strings], velocity=[float(s.rate_mps) for s in snap.strings],
            effort=[float(s.tension_n) for s in snap.strings]))
        for pub, s, a in zip(self.pub_wrench, snap.strings, self._anchors, strict=True):
            f = wrench_force_n(x, a, s.tension_n)  # pulls the anchor to the load
            w = M['Wrench'](header=self._header(stamp))
            w.wrench.force = M['Vector3'](x=f[0], y=f[1], z=f[2])
            pub.publish(w)

    def _publish_markers(self, stamp: Any, snap: Any) -> None:
        M = self.M
        x = snap.position_m
        lines = M['Marker'](header=self._header(stamp), ns='strings', id=0, type=M['Marker'].LINE_LIST,
                            action=M['Marker'].ADD, scale=M['Vector3'](x=0.01, y=0.0, z=0.0))
        lines.pose.orientation = M['Quaternion'](x=0.0, y=0.0, z=0.0, w=1.0)
        pts, cols = [], []
        for s, a in zip(snap.strings, self._anchors, strict=True):
            frac = min(1.0, max(0.0, s.tension_n / self.config.swl_n))
            col = M['ColorRGBA'](r=frac, g=1.0 - frac, b=0.0, a=1.0) if s.taut else \
                M['ColorRGBA'](r=0.5, g=0.5, b=0.5, a=0.6)
            pts += [M['Point'](x=a[0], y=a[1], z=a[2]), M['Point'](x=x[0], y=x[1], z=x[2])]
            cols += [col, col]
        lines.points, lines.colors = pts, cols
        lines.color = M['ColorRGBA'](r=0.0, g=1.0, b=0.0, a=1.0)
        load = M['Marker'](header=self._header(stamp), ns='load', id=1, type=M['Marker'].SPHERE,
                           action=M['Marker'].ADD, scale=M['Vector3'](x=0.1, y=0.1, z=0.1),
                           color=M['ColorRGBA'](r=0.2, g=0.4, b=1.0, a=1.0))
        load.pose.position = M['Point'](x=x[0], y=x[1], z=x[2])
        load.pose.orientation = M['Quaternion'](x=0.0, y=0.0, z=0.0, w=1.0)
        self.pub_markers.publish(M['MarkerArray'](markers=[lines, load]))

    def _input_values(self, now: int) -> list[tuple[str, str]]:
        c = self.counts
        age = 'inf' if self._last_rx_ns is None else f'{(now - self._last_rx_ns) * 1e-9:.6f}'
        return [('input', f'support/{self.config.input}'), ('input_received', str(c.received)),
                ('input_accepted', str(c.accepted)), ('input_rejected_nonfinite', str(c.rejected_nonfinite)),
                ('input_rejected_frame', str(c.rejected_frame)),
                ('input_rejected_orientation', str(c.rejected_orientation)),
                ('input_dropped_out_of_order', str(c.dropped_out_of_order)),
                ('input_dropped_duplicate', str(c.dropped_duplicate)), ('input_ignored', str(c.ignored)),
                ('input_age_s', age), ('last_rejection', self._rejected_reason or 'none')]

    def _status(self, stamp: Any, level: int, message: str, values: Sequence[tuple[str, str]]) -> None:
        M = self.M
        S = M['Status']
        lv = {0: S.OK, 1: S.WARN, 2: S.ERROR}[level]
        status = S(level=lv, name=f'{self.node.name}: {self.STATUS_NAME}', message=message,
                   hardware_id=self.node.fully_qualified_name,
                   values=[M['KeyValue'](key=k, value=v) for k, v in values])
        self.pub_diag.publish(M['DiagArray'](header=M['Header'](stamp=stamp, frame_id=''), status=[status]))

    def _publish_failure(self, now: int) -> None:
        self._status(self.node.time_msg(now), 2, self._failure, [('mode', 'failed')] + self._input_values(now))

    def _publish_waiting(self, now: int) -> None:
        self._status(self.node.time_msg(now), 1, f'waiting for input on support/{self.config.input}',
                     [('margin', 'nan'), ('mode', 'waiting')] + self._input_values(now))

    def _publish_diagnostics(self, stamp: Any, snap: Any, margin: float, stale: bool, peaks: dict[str, float],
                             peak_over: list[str], now: int) -> None:
        c = self.config
        limits = AlertLimits(c.margin_warn, c.swl_n, c.rest_tolerance_m, c.rest_speed_mps)
        a = assess(snap, margin, c.scenario.geometry.rest_point_m, limits, peak_over)
        warns = list(a.warnings)
        if stale:
            warns.append(f'no input for more than {c.input_timeout_s:g} s (holding the last sample)')
        if self._rejected_at_tick == self._tick_count:
            warns.append(f'input rejected: {self._rejected_reason}')
        level, message = level_and_message(a.errors, warns)
        values = suspension_values(snap, margin, c.margin_warn, a, peaks, self._last_event,
                                   self.sim.events_total if self.sim else 0)
        self._status(stamp, level, message, values + self._input_values(now))


def parameters_help() -> str:
    """The command line and every parameter with its default and what is allowed (from the schema)."""
    lines = ['usage: simulator [--transport dds|rclpy] --ros-args [--params-file F] [-p name:=value ...] '
             '[-r __ns:=/ns] [-r __node:=name]', '', 'parameters (default; allowed):']
    for spec in SCENARIO_PARAMETERS + NODE_PARAMETERS:
        lines.append(f'  {parameter_help_line(spec)}\n      {spec.description}')
    lines.append("  scenario_file = ''; a string [read-only after start]\n      Scenario YAML whose keys are the "
                 'defaults of the scenario parameters; params files and -p win over it.')
    lines.append('  use_sim_time = False; a bool\n      Follow /clock.')
    return '\n'.join(lines)


def parameter_help_line(spec: ParameterSpec) -> str:
    """``name = default; allowed`` in the node's words (ROS types), with the schema's reason."""
    k = schema.KEYS[spec.name]
    default = 'required' if k.required else repr(spec.default)
    allowed = spec.allowed()
    if k.required:
        allowed += f' in {k.range_text()}' + (f' (required when {k.when[0]} is {"/".join(k.when[1])})'
                                               if k.when else ' (required)')
    if k.default is schema.ABSENT:
        allowed += ' ([] or [0.0]: not given)'
    if k.why:
        allowed += f'; {k.why}'
    live = '' if spec.name in LIVE_PARAMETERS else ' [read-only after start]'
    return f'{spec.name} = {default}; {allowed}{live}'


def main(argv: Sequence[str] | None = None) -> int:
    return run(argv, 'simulator', SimulatorNode, parameters_help)


if __name__ == '__main__':
    raise SystemExit(main())
