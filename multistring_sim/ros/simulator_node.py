"""The simulator node: support motion in, load, strings, margin and alerts out (DESIGN.md contract).

    simulator [--transport dds|rclpy] --ros-args --params-file config/simulator_params.yaml \\
              -p mass_kg:=2.0 -r __ns:=/crane

A thin shell around the physics core: it declares its parameters, turns them once into a frozen
:class:`SimulatorConfig` (the scenario through ``multistring_sim.config``), feeds the input
samples into a :class:`~multistring_sim.physics.kinematics.SampledSupport`, asks the simulation
that :func:`~multistring_sim.app.offline.make_simulation` picks for the scenario (the point load's
:class:`~multistring_sim.physics.simulation.Simulation`, a rigging network's
:class:`~multistring_sim.app.offline.NetworkRun`: the ``hook`` preset, ``geometry.points``) to
advance to the node's clock at every publish tick and converts the snapshot into messages.  A
network's strings go on ``strings/state`` and their wrenches (the pull on each string's upper end:
its anchor, or the hook above a sling) as the presets' do, its free points on ``/tf``
(``<frame_id>_point_<name>``) and in the markers (docs/topics.md).

A tick that cannot keep up (a network integrated slower than real time, a loaded machine) stays
bounded: it integrates chunks of two publish periods until ``tick_budget_s`` of wall time is spent
and publishes what it has, WARN "<s> behind the clock" on ``/diagnostics``; once behind by more
than ``catch_up_limit_s`` the node re-anchors (the gap is not integrated), so neither the held
support samples nor a tick's work grow with the lag.

Time.  The simulation starts (t_s = 0, the scenario's initial state) at the stamp of the first
accepted input sample; a sample stamped ``s`` enters the support motion at ``s - start``, outputs
are stamped ``start + t_s`` (the input's time line).  At each publish tick (``publish_rate_hz`` on
the node's clock, which is ``/clock`` under ``use_sim_time``) the core is advanced to
``now - lag - start``; ``lag`` is 0 until a re-anchor.  The work of a tick is bounded: the core
advances in chunks of two publish periods and the tick stops after ``tick_budget_s`` of wall time
(WARN "behind the clock"; the next tick carries on), so SIGINT / SIGTERM are served within a
tick.  Hostile time, and what the node does:

* a gap beyond ``catch_up_limit_s`` between the node clock and the simulation (the first sample
  stamped 0, 100 s or an hour in the past; a clock jump; a stalled process) is not integrated: the
  node re-anchors (``lag`` = node clock - simulation time, never < 0), skips to the newest sample
  when the input went on, WARNs once on ``/diagnostics`` and carries on;
* a sample stamped more than ``catch_up_limit_s`` ahead of the node's mapped clock (live samples
  after a re-anchor to old ones) re-anchors to it;
* a sample stamped more than ``future_tolerance_s`` after the node clock is rejected
  (``rejected_future``) and never enters the ordering;
* inputs stamped in simulated time while the node runs on the system clock (or the reverse) are
  reported with the fix (``use_sim_time:=true`` / ``false``) while it lasts;
* under ``use_sim_time``, samples that arrive before the first ``/clock`` are kept (up to
  ``PRE_CLOCK_SAMPLES``) and judged when it comes, received at that time (no spurious "no input").

The node as its own sea (``input:=scenario``): no input drives the support; the node drives it from its
``scenario_file``'s own ``support:`` motion (``ScenarioConfig.motion``: the irregular sea through the vessel RAO,
the regular wave, a profile -- the object ``multistring-sim simulate`` integrates) on the node clock, the simulation
starting (t_s = 0) at the first tick on a valid clock, outputs stamped ``start + t_s`` on the node clock.  The
scenario's ``water:`` is taken then (with ``input`` accel or imu it is refused, naming ``input:=scenario``): the
water at the load is that motion's sea, and ``water/surface``, ``water/submerged_fraction``, ``water/wrench``,
the ``water`` marker and the water keys of ``/diagnostics`` go out.  The support's motion goes out every tick
for a stack on the node: ``support/mru`` (sensor_msgs/Imu, the motion's ``sample``: what an MRU at the support
origin reads) and ``support/odom`` (nav_msgs/Odometry in ``sea_frame_id``, a vessel's or a fixed support's:
:class:`SupportOdometry`).  Samples on the input topics are counted (``input_received``, ``input_ignored``),
not used.  A gap between the node clock and the simulation beyond ``catch_up_limit_s`` either way (a
``/clock`` jump, a stall) re-anchors: the simulation's present becomes the node clock's, the sea carries on
from the simulation's time; the tick's budget holds as on the other inputs; a core failure restarts at the
next tick from the last good state, from rest when that fails again at once.

Winches (a scenario with ``winches``, from ``scenario_file``: the structured keys come from the file
only): ``winch/command`` and ``winch/brake`` in, ``winch/state`` out every tick (sensor_msgs/JointState
by winch name; :mod:`multistring_sim.ros.winch_commands`); the file's command profile
(``winches[].commands``) is for the offline tools and is not run on the node (logged at start).
Each accepted order reaches the core at its reception time on the node clock (never before the
simulation's present); a winch without an accepted command for ``winch_command_timeout_s`` is
braked exactly at that deadline; clamped and refused commands are counted and reported WARN on
``/diagnostics`` (``winch_*`` keys).

Before the first sample only ``/diagnostics`` goes out (WARN, waiting for input; no margin, input
age ``none``).  With ``publish_on_input`` (system clock only) each accepted sample triggers a tick at
once, for the lowest latency: the core advances to the sample's time (not past it on the held
sample: one smooth stretch per sample) and the outputs carry the sample's stamp; the timer then only
ticks when no sample came for ``ON_INPUT_TIMER_PERIODS`` (2) publish periods -- a sample a little late
is waited for (after one period the timer's tick would run just ahead of it, on the held sample, and
keep it waiting a whole tick: ~2 % of the samples at 100 Hz on a loaded machine).

Inputs (``input`` says which one drives the support; messages on the other are counted, not used;
subscribed BEST_EFFORT KEEP_LAST 1000 by default so that sensor-data publishers match, or RELIABLE
with ``input_reliability:=reliable``) go through the one conditioner,
:class:`~multistring_sim.app.conditioner.SupportConditioner` (conversion of AccelStamped and Imu,
the frame check against ``input_frame_id`` / ``frame_id``, non-finite values, unit quaternions,
duplicates, out-of-order and future stamps, and the plausibility limits ``max_accel_mps2``
(50 g), ``max_angular_rate_rps`` (20 rad/s) and ``max_angular_accel_rps2`` (1000 rad/s^2, gyro
differences included): each rejected sample is counted under its reason).  Between samples every
component is interpolated linearly (``SampledSupport``), past the last sample it is held.  When
no sample has been accepted for ``input_timeout_s`` of node time, ``/diagnostics`` turns WARN and
the last sample is held until samples arrive again.

Each tick's :class:`~multistring_sim.app.monitor.Report` (the one monitor: state, margin,
per-interval peaks, alert) goes out through the one message builder
(:mod:`multistring_sim.ros.messages`): pose, twist, strings/state and wrenches first, every tick,
from the snapshot as soon as the core has advanced (the rest of the report -- margin, alerts --
is computed after them, for the input -> pose latency); then ``/tf``; the report: the snapshot's
alerts every tick (a loss of support -- a string taut at rest slack, free flight, a tension above
``swl_n`` -- is never delayed), the margin (the quasi-static balance, the costly part) and
``stability/margin`` on the ``/diagnostics`` grid (``diagnostics_rate_hz``; between its instants the
latest margin is carried, ``margin_sim_time_s`` says when it was computed); markers at
``markers_rate_hz``; ``/diagnostics`` last, at ``diagnostics_rate_hz`` and at once when the level
changes, its ``events`` key carrying every event since the previous ``/diagnostics``;
``/tf_static`` (latched) once at the first sample.

Alerts on ``/diagnostics`` (one DiagnosticStatus, name ``<node>: suspension``): the monitor's
(ERROR: negative margin, load off its rest point or in free flight, a string above ``swl_n`` at any
instant of the interval; WARN: margin below ``margin_warn``, a body load tilted from its rest attitude
by more than ``tilt_warn_deg``, a live parameter in [0, 180] deg), plus the node's: WARN when the input
timed out, samples were rejected since the previous ``/diagnostics``, the clock was re-anchored,
the time bases are mixed up, or a tick ran out of budget; ERROR when the physics core failed.
A core failure keeps the node up: ERROR with the reason until the next good input, from which the
simulation restarts from the last good state (from rest when the core refuses that state) and
outputs resume.  Key values: the monitor's (margin, margin_warn, mode, core_mode, taut_strings,
displacement_m, tension_n.<s>, interval_peak_tension_n.<s>, peak_tension_n, last_event, events,
events_total, sim_time_s; for a body tilt_deg, roll_deg, pitch_deg, yaw_deg, tilt_warn_deg) and the
node's (input, input_<counter> for every counter of
:class:`~multistring_sim.app.conditioner.InputCounts`, input_age_s, last_rejection,
clock_reanchors, physics_restarts).
"""

from __future__ import annotations

import dataclasses
import functools
import gc
import math
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from ..app import schema
from ..app.conditioner import Accepted, InputLimits, Rejected, SupportConditioner, ns_to_s, time_base_mismatch
from ..app.monitor import ERROR, WARN, AlertLimits, Monitor, Report
from ..app.offline import load_network, make_simulation, network_needed
from ..app.scenario import load_scenario_mapping, scenario_from_mapping
from ..app.schema import unflatten
from ..errors import ConfigError
from ..physics import jit
from ..physics.kinematics import SampledSupport, Steadiness, SupportState, steadiness_of
from ..physics.model import Scenario
from ..physics.simulation import IntegratorSettings
from .args import flatten as ros_flatten
from .args import refuse_undeclared_parameters
from .messages import (
    MRU_TOPIC,
    ODOM_TOPIC,
    ODOM_TYPE,
    STATUS_NAME,
    TF_TYPE,
    WATER_TOPICS,
    WRENCH_TYPE,
    DiagnosticsGate,
    Identity,
    MessageBuilder,
    RateGate,
    SupportPose,
    every_tick_or,
)
from .node_api import DEFAULT_QOS, LATCHED_QOS, Node, ParameterSpec, QoS
from .runtime import run
from .winch_commands import (
    BRAKE_TOPIC,
    COMMAND_TOPIC,
    JOINT_STATE,
    STATE_TOPIC,
    WinchCommandGate,
    WinchOrder,
    WinchRefusal,
)

INF = math.inf
#: Input reader history: a node busy for a while (a loaded machine, a long tick) still finds every sample
#: that came meanwhile (10 s at 100 Hz); with KEEP_LAST 10 a reliable stream lost ~5 % of a 400 Hz burst.
INPUT_QUEUE_DEPTH = 1000
#: tf2_ros's dynamic broadcaster QoS: KEEP_LAST 100, RELIABLE, VOLATILE.
TF_QOS = QoS(100, True, False)
#: Input samples kept for judgement while a use_sim_time node waits for its first /clock (10 s at 100 Hz).
PRE_CLOCK_SAMPLES = 1000
#: The ``input`` choice of a node that is its own sea: the support moves as the scenario's ``support:`` says.
SCENARIO_INPUT = 'scenario'
#: With ``publish_on_input`` the timer ticks only after this many publish periods without a sample.
ON_INPUT_TIMER_PERIODS = 2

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
#: The winch command timeout (a node key of the schema; live), s.
WINCH_TIMEOUT_KEY = 'winch_command_timeout_s'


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
    tilt_warn_deg: float
    input_timeout_s: float
    rest_tolerance_m: float
    rest_speed_mps: float
    #: The support motion of ``input`` scenario: the scenario's own (``ScenarioConfig.motion``); None otherwise.
    motion: Any = None
    #: The water at the load (``ScenarioConfig.water``, motion/water.py's NodeWater): only with ``input`` scenario.
    water: Any = None

    def __post_init__(self) -> None:
        if self.publish_rate_hz > self.physics_rate_hz:
            raise ConfigError('publish_rate_hz', self.publish_rate_hz,
                              f'a rate <= physics_rate_hz ({self.physics_rate_hz:g} Hz)')
        if not self.frame_id:
            raise ConfigError('frame_id', self.frame_id, 'a non-empty frame name')

    @property
    def own_sea(self) -> bool:
        """The node drives the support from the scenario's own motion (``input`` scenario)."""
        return self.input == SCENARIO_INPUT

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
                     note: Any = None, structured: dict[str, Any] | None = None) -> dict[str, Any]:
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
        if k.name == 'geometry.fall_length_m' and k.name not in given and params['geometry.fall_winch']:
            continue  # a wound fall's length is its winch's paid-out length (the default would conflict)
        flat[k.name] = value
    custom_keys = ('geometry.string_names', 'geometry.anchors_m', 'geometry.rest_lengths_m')
    structured = dict(structured or {})
    if selectors['geometry.preset'] == 'custom' and 'geometry.strings' in structured:
        pass  # the scenario file's network form, as it is (below)
    elif selectors['geometry.preset'] == 'custom':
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
    flat.update(structured)
    return unflatten(flat)


#: Scenario keys the node has no parameter for (the schema's ``node=False`` keys: structured lists of
#: mappings a ROS parameter cannot hold -- the winches, the hook's slings, a network's points -- and the
#: sections of a body load and of the water, ``load.body.*``, ``water.*``, ``load_shape.*``): the node
#: takes them from its ``scenario_file`` only, as they are; a custom ``geometry.strings`` too when it is
#: in the network form (``from``/``to``), names winches or lifting points, else it becomes the three
#: flat arrays.  ``name``, ``description`` and ``support.*`` are not the node's (its support motion comes
#: from its input topics).
FILE_ONLY_KEYS: tuple[str, ...] = tuple(
    k.name for k in schema.scenario_keys()
    if not k.node and k.name not in ('name', 'description', 'geometry.strings') and not k.name.startswith('support.'))


def _flat_strings(strings: list[Any]) -> bool:
    """Whether a custom geometry's strings fit the node's flat form (anchor and rest length each)."""
    return all(isinstance(s, dict) and set(s) <= {'name', 'anchor_m', 'rest_length_m'} and 'anchor_m' in s
               and 'rest_length_m' in s for s in strings)


def _dotted_get(raw: Any, dotted: str) -> tuple[bool, Any]:
    """``(found, value)`` of the dotted key in a nested mapping."""
    node = raw
    for part in dotted.split('.'):
        if not isinstance(node, dict) or part not in node:
            return False, None
        node = node[part]
    return True, node


def _dotted_pop(raw: dict[str, Any], dotted: str) -> None:
    """Remove the dotted key from a nested mapping (copying the sections on the way, leaving none
    empty behind)."""
    head, _, leaf = dotted.partition('.')
    if not leaf:
        raw.pop(head, None)
        return
    section = raw.get(head)
    if isinstance(section, dict):
        section = dict(section)
        _dotted_pop(section, leaf)
        if section:
            raw[head] = section
        else:
            raw.pop(head)


def scenario_file_structures(path: str) -> dict[str, Any]:
    """The keys of a scenario file the node has no parameter for (:data:`FILE_ONLY_KEYS`, a network
    ``geometry.strings``), by dotted name, as the file gives them (the scenario checks them)."""
    raw = load_scenario_mapping(path)
    out = {}
    for dotted in (*FILE_ONLY_KEYS, 'geometry.strings'):
        found, value = _dotted_get(raw, dotted)
        if not found:
            continue
        if dotted == 'geometry.strings' and isinstance(value, list) and _flat_strings(value):
            continue
        out[dotted] = value
    return out


def scenario_file_support(path: str) -> dict[str, Any] | None:
    """The ``support:`` mapping of a scenario file as it is (None when it has none): the motion of the node
    with ``input`` scenario (with another input the support comes from the topics and this is not read)."""
    found, value = _dotted_get(load_scenario_mapping(path), 'support')
    return value if found and value is not None else None


def scenario_file_defaults(path: str) -> dict[str, Any]:
    """The parameters a scenario YAML file (``multistring-sim simulate``'s format) gives the node.

    ``support.*``, ``name`` and ``description`` are left out (the node's support motion comes from
    its input topics); a custom geometry's ``strings`` list becomes ``geometry.string_names``,
    ``geometry.anchors_m`` and ``geometry.rest_lengths_m``; the structured keys
    (:func:`scenario_file_structures`) are left to the scenario as they are.
    """
    raw = dict(load_scenario_mapping(path))
    for k in ('support', 'name', 'description'):
        raw.pop(k, None)
    for dotted in scenario_file_structures(path):
        _dotted_pop(raw, dotted)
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
    structured = scenario_file_structures(path) if path else {}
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
                                  note=node.logger.info, structured=structured,
                                  support=scenario_file_support(path) if path else None)


def config_from_parameters(p: dict[str, Any], given: set[str], soft: set[str] | frozenset[str] = frozenset(),
                           note: Any = None, structured: dict[str, Any] | None = None,
                           support: dict[str, Any] | None = None) -> SimulatorConfig:
    """The frozen config from the flat parameter values (``given``: explicitly set; ``soft``: set
    only by the scenario file, see :func:`scenario_mapping`; ``structured``: the scenario file's
    structured keys, :func:`scenario_file_structures`; ``support``: the file's ``support:`` mapping,
    :func:`scenario_file_support`, the support motion with ``input`` scenario, not read otherwise).

    ``water:`` is taken with ``input`` scenario only: the water at the load must be the sea that moves the
    vessel, and only the scenario's own support motion says where the vessel is in that sea (the topics say
    how the support accelerates and turns, not where it is)."""
    own_sea = p['input'] == SCENARIO_INPUT
    structured = dict(structured or {})
    if own_sea and support is not None:
        structured['support'] = support
    if own_sea and p['publish_on_input']:
        raise ConfigError('publish_on_input', p['publish_on_input'], 'false with input scenario (no input sample '
                          'to tick on: the node ticks on its clock)')
    cfg = scenario_from_mapping(scenario_mapping(p, given, soft, note, structured))
    if getattr(cfg, 'water', None) is not None and not own_sea:
        raise ConfigError('water', 'given', f'no water section with input {p["input"]}: the support motion then '
                          'comes from the input topics, which say how the support accelerates, not where the '
                          'vessel is in the sea the water needs; run the node with input:=scenario (it drives the '
                          'support from the scenario\'s own support: motion, and the water is that sea), or '
                          'offline: multistring-sim simulate --out BAG writes the water topics')
    scenario = cfg.scenario
    if scenario.winch_commands:  # the node's winches follow winch/command (and winch/brake) only
        if note is not None:
            note(f'scenario_file: the winches\' commands ({len(scenario.winch_commands)}, the offline profile) '
                 'ignored: the node takes winch/command and winch/brake')
        scenario = dataclasses.replace(scenario, winch_commands=())
    # physics_rate_hz: the guards and tension maxima resolved at least every 1 / physics_rate_hz (the kernel's guard
    # interval, on the dense output of the tolerance's steps: a node's 10 ms advance in ~16 evaluations instead of
    # ten capped 1 ms steps' 121-313); the scenario's own integrator.guard_interval_s when it is finer
    given_gi = cfg.settings.guard_interval_s
    settings = dataclasses.replace(cfg.settings, guard_interval_s=min(INF if given_gi is None else given_gi,
                                                                      1.0 / p['physics_rate_hz']))
    return SimulatorConfig(
        scenario=scenario, settings=settings, physics_rate_hz=p['physics_rate_hz'],
        publish_rate_hz=p['publish_rate_hz'], markers_rate_hz=p['markers_rate_hz'], frame_id=p['frame_id'],
        input_frame_id=p['input_frame_id'],
        input=p['input'], input_reliability=p['input_reliability'], publish_on_input=p['publish_on_input'],
        margin_warn=p['margin_warn'], swl_n=p['swl_n'], tilt_warn_deg=p['tilt_warn_deg'],
        input_timeout_s=p['input_timeout_s'],
        rest_tolerance_m=p['rest_tolerance_m'], rest_speed_mps=p['rest_speed_mps'],
        motion=cfg.motion if own_sea else None, water=getattr(cfg, 'water', None) if own_sea else None)


@dataclass(frozen=True)
class RuntimeConfig:
    """The run-time rules' parameters (schema keys of the node: time, plausibility, outputs), validated once."""

    load_frame_id: str
    sea_frame_id: str
    diagnostics_rate_hz: float
    catch_up_limit_s: float
    tick_budget_s: float
    limits: InputLimits
    pose_yield_s: float

    @classmethod
    def from_parameters(cls, p: dict[str, Any], publish_rate_hz: float) -> RuntimeConfig:
        for key in ('load_frame_id', 'sea_frame_id'):
            if not p[key]:
                raise ConfigError(key, p[key], 'a non-empty frame name')
        return cls(p['load_frame_id'], p['sea_frame_id'], min(p['diagnostics_rate_hz'], publish_rate_hz),
                   p['catch_up_limit_s'],
                   p['tick_budget_s'], InputLimits(p['max_accel_mps2'], p['max_angular_rate_rps'],
                                                   p['max_angular_accel_rps2'], p['future_tolerance_s']),
                   p['pose_yield_s'])


class SupportOdometry:
    """Where the support of a scenario's own motion is (``support/odom``): a vessel motion's kinematics
    (``kinematics(t)``: the support point in the seakeeping frame, R vessel -> level axes) -- its velocity turned
    into the support frame's axes, ``R^T v`` -- or a fixed level support at the frame's origin; None for the
    other motions (a profile gives the support's acceleration, not where it is: ``support/mru`` only)."""

    def __init__(self, motion: Any) -> None:
        self._kinematics = getattr(motion, 'kinematics', None)
        self._fixed = self._kinematics is None and steadiness_of(motion) == Steadiness.AT_REST_LEVEL

    def at(self, t_s: float) -> SupportPose | None:
        if self._kinematics is not None:
            k = self._kinematics(t_s)
            R, v = k.rotation, k.velocity_mps
            v_s = tuple(float(R[0][i] * v[0] + R[1][i] * v[1] + R[2][i] * v[2]) for i in range(3))
            return SupportPose(tuple(float(c) for c in k.position_m),  # type: ignore[arg-type]
                               tuple(float(c) for c in k.orientation_xyzw),  # type: ignore[arg-type]
                               v_s, tuple(float(c) for c in k.support.angular_velocity_rps))  # type: ignore[arg-type]
        if self._fixed:
            return SupportPose((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        return None


class SimulatorNode:
    """The node's behaviour on any transport (``Node``): conditioner -> monitor -> message builder."""

    STATUS_NAME = STATUS_NAME

    def __init__(self, node: Node) -> None:
        self.node = node
        #: The physics' warm-up, seconds by module (on each /diagnostics while waiting for the first input).
        self._warm_up_s: dict[str, float] = {}
        self._warm_up()  # first: building the scenario calls compiled code too
        self.config = declare_parameters(node)
        c = self.config
        if network_needed(c.scenario, c.water):  # its core too, before the first input makes it (uncached,
            load_network()  # its compile would hold that input for a minute)
            self._warm_up()
        self.runtime = RuntimeConfig.from_parameters(node.parameters(), c.publish_rate_hz)
        rt = self.runtime
        node.add_on_set_parameters_callback(self._on_parameters)
        self._g = c.scenario.gravity_mps2
        #: input scenario: the node is its own sea (no input drives the support; samples are counted, ignored).
        self.own_sea = c.own_sea
        self.conditioner = SupportConditioner('accel' if c.own_sea else c.input, self._g, c.expected_input_frame,
                                              rt.limits, history_gap_s=rt.catch_up_limit_s)
        self.counts = self.conditioner.counts
        #: The input callbacks (the subscriptions'): _on_input with the conditioner's take bound once (a call
        #: and a bound method less a sample than a method calling _on_input).
        self.on_accel: Callable[[Any], None] = functools.partial(self._on_input, self.conditioner.take_accel)
        self.on_imu: Callable[[Any], None] = functools.partial(self._on_input, self.conditioner.take_imu)
        self.support = SampledSupport(gravity_mps2=self._g)
        #: What make_simulation gives (Simulation | NetworkRun; the monitor's protocol, typed Any there).
        self.sim: Any = None
        self.monitor: Monitor | None = None
        self.start_ns: int | None = None
        #: Node clock minus the input timeline (ns): 0 until a re-anchor.
        self.lag_ns = 0
        self._newest_t_s = 0.0
        self._last_rx_ns: int | None = None
        #: Samples received under use_sim_time before the first /clock (at most PRE_CLOCK_SAMPLES).
        self._pre_clock: deque[tuple[Callable[[Any, int | None], Accepted | Rejected | None], Any]] = \
            deque(maxlen=PRE_CLOCK_SAMPLES)
        self._rejected_reason = ''
        self._rejected_since_diag = False
        self._clock_note = ''
        self._reanchor_note = ''
        self.reanchors = 0
        self.restarts = 0
        self._failure = ''
        self._restarted_note = ''
        #: input scenario: the core failed again right after a restart from the last good state (then from rest).
        self._failed_again = False
        self._stale_logged = False
        geo = c.scenario.geometry
        self._names = geo.names
        self.messages = MessageBuilder(node.msg_type, Identity.of(
            c.frame_id, rt.load_frame_id, f'{node.name}: {STATUS_NAME}', node.fully_qualified_name, c.scenario))
        q = DEFAULT_QOS
        self.pub_pose = node.create_publisher('geometry_msgs/msg/PoseStamped', 'mass/pose', q)
        #: The pose written in one call (MessageBuilder.pose_writer: on DDS packed straight from the snapshot).
        self._write_pose = self.messages.pose_writer(self.pub_pose)
        self.pub_twist = node.create_publisher('geometry_msgs/msg/TwistStamped', 'mass/twist', q)
        self.pub_state = node.create_publisher('sensor_msgs/msg/JointState', 'strings/state', q)
        self.pub_wrench = [node.create_publisher(WRENCH_TYPE, f'strings/{n}/wrench', q) for n in geo.names]
        self.pub_margin = node.create_publisher('std_msgs/msg/Float64', 'stability/margin', q)
        self.pub_tf = node.create_publisher(TF_TYPE, '/tf', TF_QOS)
        self.pub_tf_static = node.create_publisher(TF_TYPE, '/tf_static', LATCHED_QOS)
        self.pub_markers = node.create_publisher('visualization_msgs/msg/MarkerArray', 'markers', q)
        self.pub_diag = node.create_publisher('diagnostic_msgs/msg/DiagnosticArray', '/diagnostics', q)
        #: The water topics (water/surface, water/submerged_fraction, water/wrench): a scenario with water.
        self.pub_water = [node.create_publisher(t, n, q) for n, t in WATER_TOPICS] if c.water is not None else []
        if c.own_sea:  # the support's motion as the load sees it: for a stack (an AHC controller) on the node
            self.pub_odom = node.create_publisher(ODOM_TYPE, ODOM_TOPIC, q)
            self.pub_mru = node.create_publisher('sensor_msgs/msg/Imu', MRU_TOPIC, q)
            self._odometry = SupportOdometry(c.motion)
        self._markers_gate = RateGate(every_tick_or(c.markers_rate_hz, c.publish_rate_hz))
        self._diag_gate = DiagnosticsGate(every_tick_or(rt.diagnostics_rate_hz, c.publish_rate_hz))
        #: The margin's instants: the same grid as /diagnostics' (the margin is off the input -> pose path).
        self._margin_gate = RateGate(every_tick_or(rt.diagnostics_rate_hz, c.publish_rate_hz))
        qin = QoS(INPUT_QUEUE_DEPTH, c.input_reliability == 'reliable', False)
        node.create_subscription('geometry_msgs/msg/AccelStamped', 'support/accel', self.on_accel, qin)
        node.create_subscription('sensor_msgs/msg/Imu', 'support/imu', self.on_imu, qin)
        self.winches = self._winch_gate(node.parameters(), rt.limits.future_tolerance_s)
        if self.winches is not None:
            self.pub_winch = node.create_publisher(JOINT_STATE, STATE_TOPIC, q)
            node.create_subscription(JOINT_STATE, COMMAND_TOPIC, self.on_winch_command, QoS(10, qin.reliable, False))
            node.create_subscription(JOINT_STATE, BRAKE_TOPIC, self.on_winch_brake, QoS(10, qin.reliable, False))
        self._winch_warned = 0
        #: Simulation time of each winch's latest order (the core takes a winch's orders in time order).
        self._winch_order_t_s: dict[str, float] = {}
        self._timer = node.create_timer(1.0 / c.publish_rate_hz, self.tick)
        self._tick_count = 0
        self._tick_on_input = c.publish_on_input and not node.use_sim_time and not c.own_sea
        self._last_input_tick_ns: int | None = None
        #: publish_on_input: the timer is a fallback -- each tick on input re-arms it to fire
        #: ON_INPUT_TIMER_PERIODS publish periods after that input (so it never fires while inputs flow);
        #: its tick then puts it back on the publish period (True in between).
        self._timer_rearmed = False
        self._publish_period_s = 1.0 / c.publish_rate_hz
        self._fallback_s = ON_INPUT_TIMER_PERIODS * self._publish_period_s
        node.logger.info(
            f'simulator: {geo.preset} ({", ".join(geo.names)}), {c.scenario.mass_kg:g} kg, '
            f'{type(c.scenario.strings).__name__}, input {self._input_name}, physics {c.physics_rate_hz:g} Hz, '
            f'publish {c.publish_rate_hz:g} Hz, sim time {node.use_sim_time}')

    @property
    def _input_name(self) -> str:
        """What drives the support: ``support/accel``, ``support/imu``, or the scenario's own motion."""
        c = self.config
        return f'the scenario\'s support motion ({type(c.motion).__name__})' if c.own_sea else f'support/{c.input}'

    def _winch_gate(self, p: dict[str, Any], future_tolerance_s: float | None) -> WinchCommandGate | None:
        """The command gate of the scenario's winches (None without winches: no winch topics)."""
        winches = self.config.scenario.winches
        if not winches:
            return None
        timeout_s = float(p[WINCH_TIMEOUT_KEY])
        return WinchCommandGate([w.name for w in winches], [w.speed_limit_mps for w in winches], timeout_s,
                                future_tolerance_s)

    def _warm_up(self) -> None:
        """Compile (or load from numba's cache) the physics before the node declares its parameters
        (the scenario's support motion is built with compiled code) or creates any publisher or
        subscription, so that the first input is served at once -- and again, once the parameters say
        that the scenario needs the network's core, its modules (those not warmed yet); logged at INFO."""
        seconds = jit.warm_up(skip=self._warm_up_s)
        self._warm_up_s.update(seconds)
        status = jit.status()
        modules = ', '.join(f'{name} {s:.3f} s' for name, s in seconds.items()) or 'nothing registered'
        self.node.logger.info(f'physics: compiled {status["compiled"]} (numba {status["numba"]}, cache '
                              f'{status["cache"]}), warm-up {sum(seconds.values()):.3f} s ({modules})')

    def _startup_values(self) -> list[tuple[str, str]]:
        """The values that ``/diagnostics`` carries while the node waits for its first input (the first
        status, and the later ones for a reader that matched after it; never on the simulation's outputs,
        which depend on the inputs only): the compiled physics' status and its warm-up's seconds."""
        seconds = self._warm_up_s
        return [*((f'physics_{k}', str(v)) for k, v in jit.status().items()),
                ('physics_warm_up_s', f'{sum(seconds.values()):.6f}'),
                *((f'physics_warm_up_s.{name}', f'{s:.6f}') for name, s in seconds.items())]

    # -- parameters -------------------------------------------------------------------------------
    def _on_parameters(self, changes: dict[str, Any]) -> None:
        for k in changes:
            if k not in LIVE_PARAMETERS:
                raise ConfigError(k, changes[k], 'no change: read-only after start (restart the node)')
        if WINCH_TIMEOUT_KEY in changes and self.winches is not None:
            self.winches.set_timeout(float(changes[WINCH_TIMEOUT_KEY]))
        fields = {f.name for f in dataclasses.fields(self.config)}
        self.config = dataclasses.replace(self.config, **{k: v for k, v in changes.items() if k in fields})
        if self.monitor is not None:
            self.monitor.limits = self._alert_limits()

    def _alert_limits(self) -> AlertLimits:
        c = self.config
        return AlertLimits(c.margin_warn, c.swl_n, c.rest_tolerance_m, c.rest_speed_mps, c.tilt_warn_deg)

    # -- time -------------------------------------------------------------------------------------
    def _clock_valid(self, now_ns: int) -> bool:
        """False under use_sim_time before the first /clock (the clock reads 0 then)."""
        return not (self.node.use_sim_time and now_ns == 0)

    def _target_t_s(self, now_ns: int) -> float:
        assert self.start_ns is not None
        return ns_to_s(now_ns - self.lag_ns - self.start_ns)

    def _stamp_ns(self, t_s: float) -> int:
        assert self.start_ns is not None
        return self.start_ns + round(t_s * 1e9)

    def _start_own_sea(self, now: int) -> None:
        """input scenario: the simulation starts at this tick (t_s = 0 now) on the scenario's own support motion
        (``SimulatorConfig.motion``, the object the offline tools integrate) with its water, if any."""
        c = self.config
        self.start_ns = now
        self.sim = make_simulation(c.scenario, c.motion, c.settings, c.water)
        self.monitor = Monitor(self.sim, c.motion, self._alert_limits(), chunk_s=2.0 / c.publish_rate_hz,
                               budget_s=self.runtime.tick_budget_s, margin_rate_hz=self.runtime.diagnostics_rate_hz)
        self.pub_tf_static.publish(self.messages.tf_static(now))
        self.node.logger.info(f'first tick at {now} ns: simulation started on {self._input_name}'
                              + (' with the water at the load' if c.water is not None else ''))

    def _reanchor_own_sea(self, now_ns: int, why: str) -> None:
        """input scenario: the simulation's present becomes the node clock's (the gap is not integrated; the
        sea carries on from the simulation's time, so it stays the sea that moves the vessel); outputs stay
        stamped on the node clock."""
        assert self.sim is not None
        self.start_ns = now_ns - round(self.sim.t_s * 1e9)
        self.reanchors += 1
        self._reanchor_note = f'clock re-anchored ({why}): the simulation carries on from t = {self.sim.t_s:.6f} s'
        self.node.logger.warning(self._reanchor_note)

    def _reanchor(self, now_ns: int, t_s: float, why: str) -> None:
        """Take the simulation's time ``t_s`` as the node clock's present: ``lag_ns`` from now on."""
        self.lag_ns = max(0, now_ns - self._stamp_ns(t_s))  # outputs never stamped ahead of the node clock
        self.reanchors += 1
        self._reanchor_note = f'clock re-anchored to the input ({why}); outputs carry the input stamps'
        if self._clock_note:
            self._reanchor_note += f'; {self._clock_note}'
        self.node.logger.warning(self._reanchor_note)

    # -- inputs -----------------------------------------------------------------------------------
    def _on_input(self, take: Callable[[Any, int | None], Accepted | Rejected | None], msg: Any) -> None:
        if self.own_sea:  # input scenario: the support is the scenario's; samples arriving are counted, not used
            self.counts.received += 1
            self.counts.ignored += 1
            if self.counts.ignored in (1, 1000) or self.counts.ignored % 100_000 == 0:
                self.node.logger.warning(f'input: {self.counts.ignored} support sample(s) received and ignored: the '
                                         'node drives the support from its scenario (input scenario)')
            return
        now = self.node.now_ns()
        if now == 0 and not self._clock_valid(now):  # under use_sim_time before the first /clock: judged once
            self._pre_clock.append((take, msg))  # it comes (a clock that reads 0 only then)
            return
        if self._pre_clock:
            self._flush_pre_clock(now)
        self._take(take(msg, now), now)

    def _flush_pre_clock(self, now: int) -> None:
        while self._pre_clock:
            take, msg = self._pre_clock.popleft()
            self._take(take(msg, now), now)

    def _take(self, out: Accepted | Rejected | None, now: int) -> None:
        """The conditioner's answer ``out`` to a sample received at ``now`` (the node clock read once per
        sample, in the callback: the receive time, the clock a tick on input advances to)."""
        if out is None:
            return
        if isinstance(out, Rejected):
            note = '' if out.stamp_ns is None else \
                time_base_mismatch(out.stamp_ns, now, self.node.use_sim_time)
            self._rejected_reason = out.reason + (f': {note}' if note else '')
            self._rejected_since_diag = True
            n = self.counts.rejected
            if n <= 5 or n % 100 == 0:
                self.node.logger.warning(f'input rejected ({n} so far): {out.reason}')
            return
        stamp_ns = out.stamp_ns
        note = time_base_mismatch(stamp_ns, now, self.node.use_sim_time)
        if note and not self._clock_note:
            self.node.logger.warning(note)
        self._clock_note = note
        start = self.start_ns
        if start is None:
            self.start_ns = start = stamp_ns
            t_s = 0.0  # ns_to_s(stamp_ns - start)
            self.support.append(t_s, out.state)
            self.sim = make_simulation(self.config.scenario, self.support, self.config.settings)
            self.monitor = Monitor(self.sim, self.support, self._alert_limits(),
                                   chunk_s=2.0 / self.config.publish_rate_hz, budget_s=self.runtime.tick_budget_s,
                                   margin_rate_hz=self.runtime.diagnostics_rate_hz)
            self.pub_tf_static.publish(self.messages.tf_static(stamp_ns))
            self.node.logger.info(f'first input sample at {stamp_ns} ns: simulation started')
        else:
            t_s = ns_to_s(stamp_ns - start)
            if self._failure:
                self._restart(t_s, out.state, f'after {self._failure}')
            elif t_s - self._target_t_s(now) > self.runtime.catch_up_limit_s:
                ahead = t_s - self._target_t_s(now)
                self._restart(t_s, out.state, None)
                self._reanchor(now, t_s, f'input {ahead:.3f} s ahead of the node clock')
            else:
                self.support.append(t_s, out.state)
            self._newest_t_s = t_s
        self._last_rx_ns = now
        if self._tick_on_input:
            self._last_input_tick_ns = now
            self._do_tick(t_s, now)  # ns_to_s(stamp_ns - start): the sample's time
            self.node.restart_timer(self._timer, self._fallback_s)  # the fallback, after the outputs
            self._timer_rearmed = True
        if self._stale_logged:
            self.node.logger.info('input resumed')
            self._stale_logged = False

    # -- winches ----------------------------------------------------------------------------------
    def on_winch_command(self, msg: Any) -> None:
        self._on_winch(msg, command=True)

    def on_winch_brake(self, msg: Any) -> None:
        self._on_winch(msg, command=False)

    def _on_winch(self, msg: Any, command: bool) -> None:
        gate = self.winches
        assert gate is not None
        now = self.node.now_ns()
        if self.sim is None or self._failure or not self._clock_valid(now):
            gate.ignore_waiting()  # nothing to drive yet (or the core is failed): not applied, counted
            return
        out = gate.take_command(msg, now) if command else gate.take_brake(msg, now)
        if isinstance(out, WinchRefusal):
            n = gate.counts.rejected
            if n <= 5 or n % 100 == 0:
                self.node.logger.warning(f'winch command rejected ({n} so far): {out.reason}')
            return
        for order in out:
            if order.clamped_from_mps is not None and gate.counts.clamped <= 5:
                self.node.logger.warning(gate.last_clamp)
            self._apply_winch(order)

    def _apply_winch(self, order: WinchOrder) -> None:
        """Give the core one order, at the simulation time of its node-clock time (never before the
        simulation's present)."""
        assert self.sim is not None and self.start_ns is not None
        t_s = max(self.sim.t_s, ns_to_s(order.at_ns - self.lag_ns - self.start_ns),
                  self._winch_order_t_s.get(order.name, -INF))  # per winch in time order (a re-anchor)
        self._winch_order_t_s[order.name] = t_s
        try:
            if order.brake:
                self.sim.brake_winch(order.name, t_s)
            else:
                self.sim.command_winch(order.name, order.speed_mps, t_s)
        except Exception as exc:  # the gate let it through, the core refused it: said, not fatal
            self._winch_warned += 1
            if self._winch_warned <= 5:
                self.node.logger.error(f'winch {order.name!r}: the core refused the order at t = {t_s:.6f} s: '
                                       f'{type(exc).__name__}: {exc}')

    def _restart(self, t_s: float, first: SupportState | None, failure: str | None, from_rest: bool = False) -> None:
        """Carry the simulation on from ``t_s`` (``first``, when given, the support sample there): from
        its current state (a re-anchor: the gap is not integrated), or after a failure from the last
        good state (the core keeps it), from rest if the core refuses that state too (or ``from_rest``)."""
        assert self.sim is not None and self.monitor is not None
        if first is not None:
            self.support.append(t_s, first)
        self.support.discard_before(t_s)
        self.conditioner.restart_history()
        where = 'the last good state'
        try:
            if from_rest:
                raise ArithmeticError('the last good state failed again')
            self.sim.restart_from([float(c) for c in self.sim.state_vector()], t_s)
        except Exception:  # a state the core refuses (out of reach, not finite): start again at rest
            where = 'rest'
            try:
                self.sim.reset_to_rest(t_s)
            except Exception as exc:
                self._failure = f'restart at t = {t_s:.6f} s failed: {type(exc).__name__}: {exc}'
                self.node.logger.error(self._failure)
                return
        self.monitor.restart(self.sim)
        if failure is not None:
            self.restarts += 1
            self._restarted_note = f'simulation restarted at t = {t_s:.6f} s from {where} {failure}'
            self.node.logger.warning(self._restarted_note)
            self._failure = ''

    # -- output tick ------------------------------------------------------------------------------
    def tick(self) -> None:
        """The publish timer's callback (with ``publish_on_input``: only after ``ON_INPUT_TIMER_PERIODS``
        publish periods without a sample -- the timer, re-armed by each tick on input, fires then, and is put
        back on the publish period here; the check below holds for a timer due in the same spin as a sample)."""
        if self._tick_on_input and self._last_input_tick_ns is not None:
            if self.node.now_ns() - self._last_input_tick_ns < ON_INPUT_TIMER_PERIODS * self.config.publish_period_ns:
                return
            if self._timer_rearmed:  # no sample for ON_INPUT_TIMER_PERIODS periods: ticks at the publish rate
                self._timer_rearmed = False
                self.node.restart_timer(self._timer, self._publish_period_s)
        self._do_tick()

    def _do_tick(self, until_t_s: float | None = None, now_ns: int | None = None) -> None:
        """Advance to the node clock (to ``until_t_s`` when it is earlier: an input's time) and publish;
        ``now_ns``: the node clock already read (a tick on input: the sample's receive time)."""
        self._tick_count += 1
        now = self.node.now_ns() if now_ns is None else now_ns
        c = self.config
        own_sea = self.own_sea
        if self._pre_clock and self._clock_valid(now):
            self._flush_pre_clock(now)  # samples that came before the first /clock: received now
        rx = self._last_rx_ns
        stale = rx is not None and (now - rx) * 1e-9 > c.input_timeout_s
        if stale and not self._stale_logged:
            self.node.logger.warning(f'no input on support/{c.input} for {c.input_timeout_s:g} s: '
                                     'holding the last sample')
            self._stale_logged = True
        if self.sim is None and own_sea and self._clock_valid(now):
            self._start_own_sea(now)
        sim, monitor = self.sim, self.monitor
        if sim is None or monitor is None or self.start_ns is None:
            waiting = '/clock' if own_sea else f'input on support/{c.input}'
            self._publish_status(now, WARN, f'waiting for {waiting}', [('mode', 'waiting')])
            return
        if self._failure:
            if own_sea and self._clock_valid(now):  # no input to wait for: restart now; from rest when the
                # last good state failed again at once (the same state would fail on every tick)
                self._restart(max(sim.t_s, self._target_t_s(now)), None, f'after {self._failure}',
                              from_rest=self._failed_again)
            if self._failure:
                self._publish_status(now, ERROR, self._failure + '; waiting for the next good input to restart',
                                     [('mode', 'failed')])
                return
        sim_t = sim.t_s
        target = self._target_t_s(now)
        gap = target - sim_t
        catch_up_s = self.runtime.catch_up_limit_s
        if own_sea and abs(gap) > catch_up_s:  # a clock jump, a stalled process
            self._reanchor_own_sea(now, f'node clock {gap:+.3f} s from the simulation, beyond catch_up_limit_s '
                                        f'{catch_up_s:g}')
            target = sim_t = sim.t_s
        elif gap > catch_up_s:
            newest = self._newest_t_s
            if newest > sim_t:  # the input went on: skip to its newest sample
                self._restart(newest, None, None)
            self._reanchor(now, sim.t_s, f'node clock {gap:.3f} s ahead of the simulation, more than '
                                         f'catch_up_limit_s {catch_up_s:g}')
            target = sim_t = sim.t_s
        if until_t_s is not None:  # a tick on input: to the sample, not on past it on the held sample
            target = min(target, until_t_s)
        target = max(target, sim_t)  # the clock went back (a replay restarted): keep the present state
        winches = self.winches
        if winches is not None:  # a dead command stream: each winch braked at its deadline
            for order in winches.stale(now):
                self.node.logger.warning(f'winch {order.name!r}: no command for '
                                         f'{winches.timeout_ns * 1e-9:g} s: braked')
                self._apply_winch(order)
        try:
            snap, behind_s = monitor.advance(target)
        except Exception as exc:  # the core failed: ERROR on /diagnostics, restart with the next good input
            self._failed_again = bool(self._restarted_note)  # failed again before a /diagnostics went out
            self._physics_failed(now, exc)
            return
        self._failed_again = False
        # The snapshot's messages first (the input -> pose latency), then the report's (margin,
        # alerts), /tf, markers, /diagnostics and the bookkeeping.
        stamp = self._stamp_ns(snap.t_s)
        self._write_pose(stamp, snap)
        b = self.messages
        pause_s = self.runtime.pose_yield_s
        if until_t_s is not None and pause_s > 0.0:
            time.sleep(pause_s)  # the core to a pose reader woken on it, before the other outputs
        self.pub_twist.publish(b.twist(stamp, snap))
        self.pub_state.publish(b.joint_state(stamp, snap))
        if self.winches is not None:
            self.pub_winch.publish(b.winch_state(stamp, snap))
        for pub, msg in zip(self.pub_wrench, b.wrenches(stamp, snap), strict=True):
            pub.publish(msg)
        if self.pub_water and snap.water is not None:
            self.pub_water[0].publish(b.water_surface(stamp, snap))
            self.pub_water[1].publish(b.water_fraction(snap))
            self.pub_water[2].publish(b.water_wrench(stamp, snap))
        self.pub_tf.publish(b.tf(stamp, snap))
        if self.own_sea:
            self._publish_support(stamp, snap.t_s)
        margin_due = self._margin_gate.due(stamp)
        try:  # the snapshot's alerts (a loss of support) every tick; the margin on the diagnostics grid
            report = monitor.report(snap, behind_s, fresh_margin=margin_due)
        except Exception as exc:
            self._physics_failed(now, exc)
            return
        if margin_due:
            self.pub_margin.publish(b.margin(report))
        if self._markers_gate.due(stamp):
            self.pub_markers.publish(b.markers(stamp, report, c.swl_n))
        shown = self._diag_gate.offer(stamp, self._node_alerts(report, stale))
        if shown is not None:  # last, and only at the diagnostics rate or on a level change (latency)
            self.pub_diag.publish(b.diagnostics(stamp, shown.with_alerts(values=self._input_values(now))))
            self._published_diagnostics()
        self.support.discard_before(snap.t_s)

    def _publish_support(self, stamp: int, t_s: float) -> None:
        """input scenario: the support's motion at ``t_s`` -- ``support/mru`` (Imu) always, ``support/odom``
        (Odometry in ``sea_frame_id``) when the motion says where the support is (a vessel, a fixed support)."""
        motion = self.config.motion
        b = self.messages
        sample = motion.sample(t_s)
        self.pub_mru.publish(b.imu(stamp, sample, sample.orientation_xyzw))
        odom = self._odometry.at(t_s)
        if odom is not None:
            self.pub_odom.publish(b.odometry(stamp, self.runtime.sea_frame_id, odom))

    def _physics_failed(self, now: int, exc: Exception) -> None:
        assert self.sim is not None
        self._failure = f'physics failed at t = {self.sim.t_s:.6f} s: {type(exc).__name__}: {exc}'
        self.node.logger.error(self._failure)
        self._publish_status(now, ERROR, self._failure + '; waiting for the next good input to restart',
                             [('mode', 'failed')])

    def _node_alerts(self, report: Report, stale: bool) -> Report:
        errors, warns = [], []
        if self._restarted_note:
            errors.append(self._restarted_note)
        if stale:
            warns.append(f'no input for more than {self.config.input_timeout_s:g} s (holding the last sample)')
        if self._rejected_since_diag:
            warns.append(f'input rejected: {self._rejected_reason}')
        if self._reanchor_note:
            warns.append(self._reanchor_note)
        elif self._clock_note:
            warns.append(self._clock_note)
        if report.behind_s > 0.0:
            warns.append(f'{report.behind_s:.3f} s behind the clock (tick_budget_s {self.runtime.tick_budget_s:g})')
        if self.winches is not None:
            warns += self.winches.warnings()
        return report.with_alerts(errors, warns) if errors or warns else report

    def _published_diagnostics(self) -> None:
        if self.winches is not None:
            self.winches.published_diagnostics()
        self._rejected_since_diag = False
        self._reanchor_note = ''
        self._restarted_note = ''

    def _input_values(self, now: int) -> list[tuple[str, str]]:
        age = 'none' if self._last_rx_ns is None else f'{(now - self._last_rx_ns) * 1e-9:.6f}'
        source = SCENARIO_INPUT if self.own_sea else f'support/{self.config.input}'
        return [('input', source), *self.counts.as_values(), ('input_age_s', age),
                ('last_rejection', self._rejected_reason or 'none'), ('clock_reanchors', str(self.reanchors)),
                ('physics_restarts', str(self.restarts)), *(self.winches.values() if self.winches else ())]

    def _publish_status(self, now: int, level: int, message: str, values: list[tuple[str, str]]) -> None:
        """A /diagnostics without a report (waiting for input, failed), on the same gate."""
        if self._diag_gate.due(now, level):
            if self._rejected_since_diag:
                message += f'; input rejected: {self._rejected_reason}'
            startup = self._startup_values() if self.sim is None else []  # not on a run's outputs: wall time
            self.pub_diag.publish(self.messages.status(now, level, message,
                                                       values + self._input_values(now) + startup))
            self._published_diagnostics()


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


def started_process_node(node: Node) -> SimulatorNode:
    """The node of a simulator process: built, then everything that start-up left (the compiled
    physics, the message types, the parameters: ~200 MB of objects) moved out of the garbage
    collector's reach (``gc.freeze``, no collection: the harness may already be sending), so that a
    full collection no longer scans it: otherwise a 60-80 ms pause of the input -> pose path every
    few seconds.  Not in :class:`SimulatorNode` itself: a process that builds many nodes (the
    tests) must keep collecting their cycles."""
    app = SimulatorNode(node)
    gc.freeze()
    return app


def main(argv: Sequence[str] | None = None) -> int:
    return run(argv, 'simulator', started_process_node, parameters_help)


if __name__ == '__main__':
    raise SystemExit(main())
