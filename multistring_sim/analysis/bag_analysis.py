"""Analysis of a simulator bag (live recording or ``simulate --out``): what the strings carried.

:func:`analyze_records` takes the bag's records (``topic, type_name, log_time_ns, publish_time_ns,
message`` as :class:`multistring_sim.logs.bag_reader.BagRecord` yields them; the caller reads the
bag, so this module depends on no reader) and returns a :class:`BagAnalysis`:

* per string: maximum and minimum tension (``strings/state`` effort) and when, the dynamic
  amplification ``max / static``, the time spent below 10 % of static (DNV slack-sling criterion),
  the slack and impact events of that string;
* the free-flight events, the switches (impacts) with their speed ratio ``|v+| / |v-|`` and energy
  loss ``1 - ratio^2``, for a V (two_string) next to the plastic-impact value ``cos 2 alpha``;
* the margin over time (``stability/margin``): minimum and when, time below ``margin_warn``, time
  negative;
* per winch (``winch/state``, sensor_msgs/JointState: position = paid-out length m, velocity = line
  speed m/s, payout positive, effort = line tension N): paid-out length at the start and the end,
  its least and largest, the fastest line speed, the largest and least line tension and when, and
  the winch's ``winch_stop`` / ``winch_limit`` events; plotted as paid-out length and line tension
  over time (``winch.png``);
* a rigid-body load (``mass/pose`` orientation not the identity): its attitude in the support frame
  over time as REP-103 roll, pitch, yaw (:func:`multistring_sim.physics.body.attitude_change_rpy` from
  the support's axes), the largest of each and when, and the largest tilt from the rest attitude the
  monitor reported (``/diagnostics`` key ``tilt_deg``, when the bag has it); plotted as ``attitude.png``;
* a rigging network's free points (a hook: ``/tf`` frames ``<frame_id>_point_<name>``): each point's
  lowest and highest z and its largest horizontal excursion from its first position; plotted as
  x, y, z over time (``points.png``);
* the water at the load (a scenario with water: ``water/surface`` PointStamped, ``water/submerged_fraction``
  Float64, ``water/wrench`` WrenchStamped, from ``simulate --out`` or a live node with ``input:=scenario``): the
  time in the water (submerged fraction > 0, hold durations), the largest submerged fraction, the largest
  hydrodynamic force |F| and upward F_z and when, the water_entry / water_exit / submerged / emerged events;
  plotted as the surface and the load's height, the submerged fraction and the force over time
  (``water.png``).  ``water/submerged_fraction`` has no header: it is placed at the newest ``water/surface``
  stamp (the node publishes the surface, then the fraction, each tick).

Where the figures come from:

* **events** come from ``/diagnostics`` key ``events``: the core's events exactly (``t_s``, kind,
  string, speeds before and after; see :mod:`multistring_sim.app.monitor`), which both the
  live node and offline bags carry.  A bag without that key (an older recording) falls back to
  the ``last_event`` text (``slack s3 at 0.613125 s``: times to 1 us, no speeds; an event that is
  not the last of its tick is missed) -- ``events_source`` says which was used.
* **time** is the simulation's: ``t_s = stamp - start``, ``start`` from the first ``/diagnostics``
  whose ``sim_time_s`` is known (stamp - sim_time_s), else the first ``strings/state`` stamp.
  The margin is taken from ``/diagnostics`` key ``margin`` (stamped, exact repr) when the bag has
  it at least as often as ``stability/margin``; otherwise (the node sends /diagnostics at about 1 Hz
  and on level changes) from ``stability/margin`` (Float64, no header), placed at the newest
  ``strings/state`` stamp (the node publishes the state, then the margin, each tick).
* **durations below a level** (10 % of static, margin_warn, 0) are sums over samples of the hold
  interval to the next sample: resolution one publish period.
* **static tensions** from the scenario (``metadata.yaml`` custom data ``multistring_sim.scenario``
  of offline bags, or the one given) through :func:`multistring_sim.physics.statics.static_tensions`
  (a rigid-body load: its rest on its strings, :func:`multistring_sim.physics.statics.body_rest_of`);
  without a scenario, the first ``strings/state`` sample is taken as static (``static_source``).
  With strings on winches and ``winch/state`` in the bag, at each sample's paid-out lengths (the
  amplification is the largest tension / static ratio over the samples, the slack level 10 % of the
  static at that sample; ``static_n`` is the first sample's, ``static_end_n`` the last's).
"""

from __future__ import annotations

import base64
import contextlib
import html
import io
import json
import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from ..errors import InputError
from ..physics.geometry import Geometry
from ..physics.model import Scenario
from ..physics.statics import body_rest_of, static_tensions, wound_rest_state

SLACK_FRACTION = 0.1  # DNV: at least 10 % of the static tension must remain
SUSPENSION_STATUS_SUFFIX = ': suspension'


@dataclass
class StringFigures:
    name: str
    static_n: float
    max_n: float
    max_t_s: float
    min_n: float
    min_t_s: float
    amplification: float
    below_slack_level_s: float
    slack_events_t_s: list[float]
    impact_events_t_s: list[float]
    #: The static tension at the last sample (differs from ``static_n`` when a winch changed the lengths).
    static_end_n: float = math.nan


@dataclass
class WinchFigures:
    name: str
    paid_out_start_m: float
    paid_out_end_m: float
    paid_out_min_m: float
    paid_out_max_m: float
    max_line_speed_mps: float
    max_tension_n: float
    max_tension_t_s: float
    min_tension_n: float
    min_tension_t_s: float
    stop_events_t_s: list[float]
    limit_events_t_s: list[float]


def scenario_static_n(scenario: Scenario, geometry: Any = None) -> np.ndarray:
    """The static tension of each string (the geometry's order; ``geometry`` defaults to the scenario's): a
    rigid-body load's from its rest on its strings (:func:`~multistring_sim.physics.statics.body_rest_of`),
    else the point load's (:func:`~multistring_sim.physics.statics.static_tensions`)."""
    geo = scenario.geometry if geometry is None else geometry
    body = getattr(scenario, 'body', None)
    if body is not None:
        rest = body_rest_of(body, geo, None, scenario.strings, scenario.gravity_mps2)
        return np.array([float(rest.tensions_n.get(n, 0.0)) for n in geo.names], dtype=float)
    return np.asarray(static_tensions(geo, scenario.mass_kg, scenario.gravity_mps2), float)


def static_at_lengths(scenario: Scenario, winch_names: Sequence[str], paid_out_rows: Iterable[Sequence[float]],
                      ) -> np.ndarray:
    """The static tension of each string (rows: samples) at each sample's paid-out lengths: a wound
    string's rest length is its winch's paid-out length (the suspension's rest point moves with it)."""
    geo = scenario.geometry
    col = {name: i for i, name in enumerate(winch_names)}
    zeros = [0.0] * len(geo.strings)
    cache: dict[tuple[float, ...], np.ndarray] = {}
    rows = []
    for paid in paid_out_rows:
        lengths = tuple(float(paid[col[st.winch]]) if st.winch is not None else float(st.rest_length_m)
                        for st in geo.strings)
        if lengths not in cache:
            g, _, _ = wound_rest_state(geo, lengths, zeros, zeros)
            cache[lengths] = scenario_static_n(scenario, g)
        rows.append(cache[lengths])
    return np.array(rows, dtype=float).reshape(len(rows), len(geo.strings))


@dataclass
class AttitudeFigures:
    """A body load's attitude (support frame, REP-103 fixed-axis roll x, pitch y, yaw z), degrees."""

    max_abs_roll_deg: float
    max_abs_roll_t_s: float
    max_abs_pitch_deg: float
    max_abs_pitch_t_s: float
    max_abs_yaw_deg: float
    max_abs_yaw_t_s: float
    #: The monitor's tilt from the rest attitude (/diagnostics tilt_deg), largest seen; NaN without it.
    max_tilt_from_rest_deg: float = math.nan


@dataclass
class PointFigures:
    """A rigging network's free point (a hook) from ``/tf``, support frame."""

    name: str
    samples: int
    min_z_m: float
    max_z_m: float
    max_horizontal_excursion_m: float


@dataclass
class WaterFigures:
    """The water at the load over the bag (support frame, SI)."""

    samples: int
    in_water_s: float
    max_submerged_fraction: float
    max_submerged_fraction_t_s: float
    max_hydro_force_n: float
    max_hydro_force_t_s: float
    max_upward_hydro_force_n: float
    max_upward_hydro_force_t_s: float
    entry_events_t_s: list[float] = field(default_factory=list)
    exit_events_t_s: list[float] = field(default_factory=list)
    submerged_events_t_s: list[float] = field(default_factory=list)
    emerged_events_t_s: list[float] = field(default_factory=list)


#: The water topics relative to the simulator's namespace (ros/messages.WATER_TOPICS).
WATER_SUFFIXES = ('water/surface', 'water/submerged_fraction', 'water/wrench')

#: The TF child frame of a network's free point: ``<frame_id>_point_<name>`` (ros/messages.point_frame_id).
POINT_FRAME_INFIX = '_point_'


@dataclass
class Switch:
    """An impact: the load's speeds, and where the event carries them the kinetic energies of the whole
    system in the metric of its dynamics (a network's ``1/2 u^T (M + A) u``: the hook, the points, the
    water's added mass)."""

    t_s: float
    string: str | None
    speed_before_mps: float
    speed_after_mps: float
    kinetic_energy_before_j: float | None = None
    kinetic_energy_after_j: float | None = None

    @property
    def ratio(self) -> float:
        """The load's speed ratio ``|v+| / |v-|``."""
        return self.speed_after_mps / self.speed_before_mps if self.speed_before_mps > 0 else math.nan

    @property
    def energy_loss(self) -> float:
        """The fraction of kinetic energy the impact takes: from the event's energies where it has them,
        else ``1 - ratio^2`` (exact for a point load alone on its strings, where the load is the whole
        system; a network's load can speed up in an impact that loses energy, its hook's momentum passing
        to it, so its speed ratio is no energy figure)."""
        before, after = self.kinetic_energy_before_j, self.kinetic_energy_after_j
        if before is not None and after is not None:
            return 1.0 - after / before if before > 0 else math.nan
        return 1.0 - self.ratio ** 2


@dataclass
class BagAnalysis:
    """The figures of one bag (plus the time series the plots need)."""

    namespace: str
    duration_s: float
    samples: int
    static_source: str
    events_source: str
    margin_source: str
    strings: list[StringFigures]
    events: list[dict[str, Any]]
    switches: list[Switch]
    expected_switch_ratio: float | None
    free_flight_events_t_s: list[float]
    margin_min: float
    margin_min_t_s: float
    margin_warn: float
    margin_below_warn_s: float
    margin_negative_s: float
    series: dict[str, np.ndarray] = field(repr=False, default_factory=dict)
    names: list[str] = field(default_factory=list)
    anchors_m: list[tuple[float, float, float]] | None = None
    winches: list[WinchFigures] = field(default_factory=list)
    winch_names: list[str] = field(default_factory=list)
    attitude: AttitudeFigures | None = None
    points: list[PointFigures] = field(default_factory=list)
    water: WaterFigures | None = None

    def figures(self) -> dict[str, Any]:
        """JSON-ready figures (no time series)."""
        return {
            'namespace': self.namespace, 'duration_s': self.duration_s, 'samples': self.samples,
            'static_source': self.static_source, 'events_source': self.events_source,
            'margin_source': self.margin_source,
            'strings': {s.name: {k: v for k, v in asdict(s).items() if k != 'name'} for s in self.strings},
            'events': self.events,
            'switches': [{'t_s': s.t_s, 'string': s.string, 'speed_before_mps': s.speed_before_mps,
                          'speed_after_mps': s.speed_after_mps, 'speed_ratio': s.ratio,
                          'kinetic_energy_before_j': s.kinetic_energy_before_j,
                          'kinetic_energy_after_j': s.kinetic_energy_after_j,
                          'energy_loss': s.energy_loss} for s in self.switches],
            'expected_switch_ratio_cos_2alpha': self.expected_switch_ratio,
            'mean_energy_loss_per_switch': self.mean_energy_loss,
            'free_flight_events_t_s': self.free_flight_events_t_s,
            'margin': {'min': self.margin_min, 'min_t_s': self.margin_min_t_s, 'warn': self.margin_warn,
                       'below_warn_s': self.margin_below_warn_s, 'negative_s': self.margin_negative_s},
            'winches': {w.name: {k: v for k, v in asdict(w).items() if k != 'name'} for w in self.winches},
            'attitude': None if self.attitude is None else asdict(self.attitude),
            'points': {p.name: {k: v for k, v in asdict(p).items() if k != 'name'} for p in self.points},
            'water': None if self.water is None else asdict(self.water),
        }

    @property
    def mean_energy_loss(self) -> float | None:
        losses = [s.energy_loss for s in self.switches if math.isfinite(s.energy_loss)]
        return float(np.mean(losses)) if losses else None


def _finite_or_none(value: object) -> float | None:
    """An event's optional number (absent, null or not finite: None)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        return None
    return float(value)


def _stamp_ns(header: Any) -> int:
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


def _split(topic: str) -> tuple[str, str]:
    for suffix in ('strings/state', 'mass/pose', 'mass/twist', 'stability/margin', 'winch/state', *WATER_SUFFIXES):
        if topic.endswith('/' + suffix):
            return topic[: -len(suffix) - 1] or '/', suffix
    return '', topic


def wanted_topic(topic: str) -> bool:
    """True for the topics the analysis reads (the caller may filter the bag with it)."""
    return topic in ('/diagnostics', '/tf') or bool(_split(topic)[0])


def _parse_last_event(text: str) -> dict[str, Any] | None:
    # "slack s3 at 0.613125 s" / "free_flight at 1.2 s"
    parts = text.split()
    if len(parts) < 4 or parts[-1] != 's' or parts[-3] != 'at':
        return None
    try:
        t = float(parts[-2])
    except ValueError:
        return None
    string = parts[1] if len(parts) == 5 else None
    return {'t_s': t, 'kind': parts[0], 'string': string, 'load_speed_before_mps': math.nan,
            'load_speed_after_mps': math.nan}


def parse_events(text: str) -> list[dict[str, Any]]:
    """The ``events`` key value of ``/diagnostics``: a JSON list of event records."""
    value = json.loads(text)
    if not isinstance(value, list) or not all(isinstance(v, dict) and 't_s' in v and 'kind' in v for v in value):
        raise ValueError(f'not a list of events: {text[:80]!r}')
    return value


def _norm_ns(ns: str) -> str:
    return '/' + ns.strip('/') if ns.strip('/') else '/'


def _hold_durations(t: np.ndarray) -> np.ndarray:
    if len(t) < 2:
        return np.zeros(len(t))
    return np.append(np.diff(t), 0.0)


def analyze_records(records: Iterable[Any], *, scenario: Scenario | None = None, namespace: str | None = None,
                    margin_warn: float = 0.1, progress: Callable[[int], None] | None = None) -> BagAnalysis:
    """Figures of the simulator topics in ``records`` (see the module docstring).

    ``namespace``: which simulator when the bag holds several (default: the first seen).
    ``progress(n)`` is called every 1000 records with the count so far.
    """
    state_t: list[int] = []
    names: list[str] | None = None
    eff: list[Sequence[float]] = []
    pose_t: list[int] = []
    pose: list[tuple[float, float, float]] = []
    orientation: list[tuple[float, float, float, float]] = []
    point_t: dict[str, list[int]] = {}
    point_xyz: dict[str, list[tuple[float, float, float]]] = {}
    tilt_deg: list[float] = []
    twist_t: list[int] = []
    twist: list[tuple[float, float, float]] = []
    margin_t: list[int] = []
    margin: list[float] = []
    winch_names: list[str] | None = None
    winch_t: list[int] = []
    winch_rows: list[tuple[Sequence[float], Sequence[float], Sequence[float]]] = []
    diag_margin: list[tuple[int, float]] = []
    water = _WaterSeries()
    events: list[dict[str, Any]] = []
    exact_events = False
    fallback: list[dict[str, Any]] = []
    start_ns: int | None = None
    ns = _norm_ns(namespace) if namespace is not None else None
    n = 0
    for rec in records:
        n += 1
        if progress is not None and n % 1000 == 0:
            progress(n)
        topic = rec.topic
        msg = rec.message
        if topic == '/diagnostics':
            for st in msg.status:
                if not st.name.endswith(SUSPENSION_STATUS_SUFFIX):
                    continue
                if ns is not None and st.hardware_id and not st.hardware_id.startswith(ns.rstrip('/') + '/'):
                    continue
                values = {kv.key: kv.value for kv in st.values}
                if 'tilt_deg' in values:
                    with contextlib.suppress(ValueError):
                        tilt_deg.append(float(values['tilt_deg']))
                if 'margin' in values and 'sim_time_s' in values:
                    with contextlib.suppress(ValueError):
                        diag_margin.append((_stamp_ns(msg.header), float(values['margin'])))
                if start_ns is None and 'sim_time_s' in values:
                    with contextlib.suppress(ValueError):  # 'nan' while waiting: try the next one
                        start_ns = _stamp_ns(msg.header) - round(float(values['sim_time_s']) * 1e9)
                if 'events' in values:
                    exact_events = True
                    try:
                        events += parse_events(values['events'])
                    except ValueError as exc:
                        raise InputError(f'/diagnostics at log time {rec.log_time_ns} ns: key events: {exc}') from None
                elif 'last_event' in values and values['last_event'] != 'none':
                    e = _parse_last_event(values['last_event'])
                    if e is not None and (not fallback or fallback[-1]['t_s'] != e['t_s']
                                          or fallback[-1]['kind'] != e['kind']):
                        fallback.append(e)
            continue
        if topic == '/tf':
            for tr in msg.transforms:
                head = tr.header.frame_id + POINT_FRAME_INFIX
                if tr.child_frame_id.startswith(head):
                    name = tr.child_frame_id[len(head):]
                    v = tr.transform.translation
                    point_t.setdefault(name, []).append(_stamp_ns(tr.header))
                    point_xyz.setdefault(name, []).append((float(v.x), float(v.y), float(v.z)))
            continue
        prefix, kind = _split(topic)
        if not prefix:
            continue
        if ns is None:
            ns = prefix
        elif prefix != ns:
            continue
        if kind == 'strings/state':
            if names is None:
                names = list(msg.name)
            state_t.append(_stamp_ns(msg.header))
            eff.append([float(v) for v in msg.effort])
        elif kind == 'mass/pose':
            p = msg.pose.position
            q = msg.pose.orientation
            pose_t.append(_stamp_ns(msg.header))
            pose.append((float(p.x), float(p.y), float(p.z)))
            orientation.append((float(q.x), float(q.y), float(q.z), float(q.w)))
        elif kind == 'mass/twist':
            v = msg.twist.linear
            twist_t.append(_stamp_ns(msg.header))
            twist.append((float(v.x), float(v.y), float(v.z)))
        elif kind == 'winch/state':
            if winch_names is None:
                winch_names = list(msg.name)
            elif list(msg.name) != winch_names:
                raise InputError(f'{topic} at log time {rec.log_time_ns} ns: winches {list(msg.name)} after '
                                 f'{winch_names} (one set of winches per bag)')
            winch_t.append(_stamp_ns(msg.header))
            winch_rows.append(([float(v) for v in msg.position], [float(v) for v in msg.velocity],
                               [float(v) for v in msg.effort]))
        elif kind == 'stability/margin':  # no header: the tick of the newest state (the node's order)
            margin_t.append(state_t[-1] if state_t else int(rec.log_time_ns))
            margin.append(float(msg.data))
        elif kind in WATER_SUFFIXES:
            water.take(kind, msg, int(rec.log_time_ns))
    if names is None or not state_t:
        raise InputError('no strings/state messages: not a simulator bag')
    if start_ns is None:
        start_ns = state_t[0]
    ts = (np.array(state_t, dtype=np.int64) - start_ns) * 1e-9
    T = np.array(eff, dtype=float)
    if scenario is not None and list(scenario.geometry.names) == names:
        static = scenario_static_n(scenario)
        static_source = 'scenario' + (" (the body's rest)" if getattr(scenario, 'body', None) is not None else '')
    else:
        static = T[0].copy()
        static_source = 'first strings/state sample (no scenario given or in the bag)'
    if not exact_events:
        events = fallback
    events_source = '/diagnostics events (exact)' if exact_events else \
        ('/diagnostics last_event text (rounded to 1 us, no speeds)' if fallback else 'none in the bag')
    hold = _hold_durations(ts)
    static_rows = np.tile(static, (len(ts), 1))
    if static_source.startswith('scenario') and scenario is not None and scenario.winches and winch_names:
        by_stamp = {t: row[0] for t, row in zip(winch_t, winch_rows, strict=True)}
        if all(t in by_stamp for t in state_t) and set(winch_names) >= {
                st.winch for st in scenario.geometry.strings if st.winch is not None}:
            static_rows = static_at_lengths(scenario, winch_names, (by_stamp[t] for t in state_t))
            static_source = "scenario, at each sample's paid-out lengths (winch/state)"
    figures = []
    for i, name in enumerate(names):
        col = T[:, i]
        imax, imin = int(np.argmax(col)), int(np.argmin(col))
        st = float(static_rows[0, i])
        st_col = static_rows[:, i]
        ratio = np.divide(col, st_col, out=np.full(len(col), math.inf), where=st_col > 0)
        figures.append(StringFigures(
            name=name, static_n=st, max_n=float(col[imax]), max_t_s=float(ts[imax]), min_n=float(col[imin]),
            min_t_s=float(ts[imin]), amplification=float(ratio.max()) if len(ratio) else math.inf,
            below_slack_level_s=float(hold[col < SLACK_FRACTION * st_col].sum()), static_end_n=float(st_col[-1]),
            slack_events_t_s=[e['t_s'] for e in events if e['kind'] == 'slack' and e['string'] == name],
            impact_events_t_s=[e['t_s'] for e in events if e['kind'] == 'impact' and e['string'] == name]))
    switches = [Switch(e['t_s'], e['string'], e['load_speed_before_mps'], e['load_speed_after_mps'],
                       _finite_or_none(e.get('kinetic_energy_before_j')),
                       _finite_or_none(e.get('kinetic_energy_after_j')))
                for e in events if e['kind'] == 'impact']
    expected = None
    if scenario is not None and scenario.geometry.preset == 'two_string' and len(names) == 2:
        expected = _cos_two_alpha(scenario.geometry)
    # /diagnostics margins are stamped and exact (repr), but the node sends /diagnostics at ~1 Hz (and
    # on level changes): they are preferred only where they are not sparser than stability/margin.
    if diag_margin and len(diag_margin) >= len(margin):
        margin_t = [t for t, _ in diag_margin]
        margin = [v for _, v in diag_margin]
        margin_source = '/diagnostics margin'
    else:
        margin_source = 'stability/margin at the newest strings/state stamp'
    mt = (np.array(margin_t, dtype=np.int64) - start_ns) * 1e-9 if margin_t else np.zeros(0)
    mv = np.array(margin, dtype=float)
    mhold = _hold_durations(mt)
    if len(mv):
        k = int(np.argmin(mv))
        mmin, mmin_t = float(mv[k]), float(mt[k])
    else:
        mmin, mmin_t = math.nan, math.nan
    series = {'t_s': ts, 'tension_n': T, 'margin_t_s': mt, 'margin': mv,
              'pose_t_s': (np.array(pose_t, dtype=np.int64) - start_ns) * 1e-9, 'position_m': np.array(pose),
              'twist_t_s': (np.array(twist_t, dtype=np.int64) - start_ns) * 1e-9, 'velocity_mps': np.array(twist)}
    from_scenario = static_source.startswith('scenario') and scenario is not None
    anchors = [s.anchor_m for s in scenario.geometry.strings] if from_scenario and scenario else None
    wt = (np.array(winch_t, dtype=np.int64) - start_ns) * 1e-9 if winch_t else np.zeros(0)
    nw = len(winch_names or [])
    for i, (pos_w, vel_w, eff_w) in enumerate(winch_rows):
        if not len(pos_w) == len(vel_w) == len(eff_w) == nw:
            raise InputError(f'winch/state sample {i}: position, velocity and effort of {nw} winches expected, got '
                             f'{len(pos_w)}, {len(vel_w)}, {len(eff_w)}')
    WL, WV, WT = (np.array([r[j] for r in winch_rows], dtype=float).reshape(len(winch_rows), nw) for j in range(3))
    series.update({'winch_t_s': wt, 'winch_paid_out_m': WL, 'winch_speed_mps': WV, 'winch_tension_n': WT})
    winch_figures = []
    for i, name in enumerate(winch_names or []):
        if not len(wt):
            break
        kmax, kmin = int(np.argmax(WT[:, i])), int(np.argmin(WT[:, i]))
        winch_figures.append(WinchFigures(
            name=name, paid_out_start_m=float(WL[0, i]), paid_out_end_m=float(WL[-1, i]),
            paid_out_min_m=float(WL[:, i].min()), paid_out_max_m=float(WL[:, i].max()),
            max_line_speed_mps=float(np.abs(WV[:, i]).max()), max_tension_n=float(WT[kmax, i]),
            max_tension_t_s=float(wt[kmax]), min_tension_n=float(WT[kmin, i]), min_tension_t_s=float(wt[kmin]),
            stop_events_t_s=[e['t_s'] for e in events if e['kind'] == 'winch_stop' and e.get('winch') == name],
            limit_events_t_s=[e['t_s'] for e in events if e['kind'] == 'winch_limit' and e.get('winch') == name]))
    attitude = _attitude(series, orientation, tilt_deg)
    points = []
    for name in sorted(point_t):
        P = np.array(point_xyz[name], dtype=float)
        series[f'point_t_s.{name}'] = (np.array(point_t[name], dtype=np.int64) - start_ns) * 1e-9
        series[f'point_m.{name}'] = P
        horizontal = np.hypot(P[:, 0] - P[0, 0], P[:, 1] - P[0, 1])
        points.append(PointFigures(name, len(P), float(P[:, 2].min()), float(P[:, 2].max()),
                                   float(horizontal.max())))
    water_figures = water.figures(series, start_ns, events)
    return BagAnalysis(
        namespace=ns or '/', duration_s=float(ts[-1] - ts[0]), samples=len(ts), static_source=static_source,
        events_source=events_source, margin_source=margin_source, strings=figures, events=events, switches=switches,
        expected_switch_ratio=expected,
        free_flight_events_t_s=[e['t_s'] for e in events if e['kind'] == 'free_flight'],
        margin_min=mmin, margin_min_t_s=mmin_t, margin_warn=margin_warn,
        margin_below_warn_s=float(mhold[mv < margin_warn].sum()) if len(mv) else 0.0,
        margin_negative_s=float(mhold[mv < 0.0].sum()) if len(mv) else 0.0,
        series=series, names=names, anchors_m=anchors, winches=winch_figures, winch_names=list(winch_names or []),
        attitude=attitude, points=points, water=water_figures)


class _WaterSeries:
    """The water topics of one simulator as they come (stamps in ns)."""

    def __init__(self) -> None:
        self.surface_t: list[int] = []
        self.surface: list[tuple[float, float, float]] = []
        self.fraction_t: list[int] = []
        self.fraction: list[float] = []
        self.force_t: list[int] = []
        self.force: list[tuple[float, float, float]] = []

    def take(self, kind: str, msg: Any, log_time_ns: int) -> None:
        if kind == 'water/surface':
            p = msg.point
            self.surface_t.append(_stamp_ns(msg.header))
            self.surface.append((float(p.x), float(p.y), float(p.z)))
        elif kind == 'water/wrench':
            f = msg.wrench.force
            self.force_t.append(_stamp_ns(msg.header))
            self.force.append((float(f.x), float(f.y), float(f.z)))
        else:  # no header: the tick of the newest surface (the node's order)
            self.fraction_t.append(self.surface_t[-1] if self.surface_t else log_time_ns)
            self.fraction.append(float(msg.data))

    def figures(self, series: dict[str, np.ndarray], start_ns: int,
                events: list[dict[str, Any]]) -> WaterFigures | None:
        """The figures (None without water topics); the series into ``series`` (``water_*``)."""
        if not (self.surface_t or self.fraction_t or self.force_t):
            return None

        def times(t: list[int]) -> np.ndarray:
            return (np.array(t, dtype=np.int64) - start_ns) * 1e-9

        ft, fr = times(self.fraction_t), np.array(self.fraction, dtype=float)
        ht, F = times(self.force_t), np.array(self.force, dtype=float).reshape(-1, 3)
        series.update({'water_surface_t_s': times(self.surface_t),
                       'water_surface_m': np.array(self.surface, dtype=float).reshape(-1, 3),
                       'water_fraction_t_s': ft, 'water_fraction': fr, 'water_force_t_s': ht, 'water_force_n': F})
        kf = int(np.argmax(fr)) if len(fr) else -1
        norm = np.linalg.norm(F, axis=1)
        kn = int(np.argmax(norm)) if len(norm) else -1
        kz = int(np.argmax(F[:, 2])) if len(F) else -1
        nan = math.nan

        def at(kind: str) -> list[float]:
            return [e['t_s'] for e in events if e['kind'] == kind]
        return WaterFigures(
            samples=max(len(self.surface_t), len(fr), len(F)),
            in_water_s=float(_hold_durations(ft)[fr > 0.0].sum()) if len(fr) else 0.0,
            max_submerged_fraction=float(fr[kf]) if kf >= 0 else nan,
            max_submerged_fraction_t_s=float(ft[kf]) if kf >= 0 else nan,
            max_hydro_force_n=float(norm[kn]) if kn >= 0 else nan,
            max_hydro_force_t_s=float(ht[kn]) if kn >= 0 else nan,
            max_upward_hydro_force_n=float(F[kz, 2]) if kz >= 0 else nan,
            max_upward_hydro_force_t_s=float(ht[kz]) if kz >= 0 else nan,
            entry_events_t_s=at('water_entry'), exit_events_t_s=at('water_exit'),
            submerged_events_t_s=at('submerged'), emerged_events_t_s=at('emerged'))


def _attitude(series: dict[str, np.ndarray], orientation: Sequence[tuple[float, float, float, float]],
              tilt_deg: Sequence[float]) -> AttitudeFigures | None:
    """The body's roll, pitch, yaw (deg) per ``mass/pose`` into ``series['attitude_deg']`` and their
    extremes; None for a point load (every orientation the identity)."""
    if not orientation or all(q == (0.0, 0.0, 0.0, 1.0) for q in orientation):
        return None
    from ..physics.body import attitude_change_rpy
    level = (1.0, 0.0, 0.0, 0.0)
    rpy = np.degrees(np.array([attitude_change_rpy(level, (q[3], q[0], q[1], q[2])) for q in orientation]))
    series['attitude_deg'] = rpy
    t = series['pose_t_s']
    k = [int(np.argmax(np.abs(rpy[:, j]))) for j in range(3)]
    return AttitudeFigures(float(abs(rpy[k[0], 0])), float(t[k[0]]), float(abs(rpy[k[1], 1])), float(t[k[1]]),
                           float(abs(rpy[k[2], 2])), float(t[k[2]]),
                           float(max(tilt_deg)) if tilt_deg else math.nan)


def _cos_two_alpha(geometry: Geometry) -> float:
    """cos 2 alpha of a V from its anchors and rest point (alpha: each string's angle from the vertical)."""
    x0 = np.array(geometry.rest_point_m)
    a = np.array(geometry.strings[0].anchor_m)
    d = a - x0
    cos_alpha = d[2] / np.linalg.norm(d)
    return float(2.0 * cos_alpha ** 2 - 1.0)


# ---------------------------------------------------------------------------------------- report

def _png(fig: Any) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format='png', dpi=110)
    return buf.getvalue()


def plots(a: BagAnalysis) -> dict[str, bytes]:
    """PNG bytes of the figures: tensions, trajectory, phase portrait (first two strings), margin."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    s = a.series
    out: dict[str, bytes] = {}
    fig, ax = plt.subplots(figsize=(8, 4), layout='constrained')
    for i, name in enumerate(a.names):
        ax.plot(s['t_s'], s['tension_n'][:, i], label=name, lw=1)
    for f in a.strings:
        for t in f.slack_events_t_s:
            ax.axvline(t, color='grey', ls=':', lw=0.8)
    ax.set_xlabel('t (s)')
    ax.set_ylabel('tension (N)')
    ax.set_title('Tension per string (dotted: slack events)')
    ax.legend()
    out['tension'] = _png(fig)
    plt.close(fig)

    pos = s['position_m']
    fig, axs = plt.subplots(1, 2, figsize=(9, 4), layout='constrained')
    if len(pos):
        for ax, (i, j, li, lj) in zip(axs, ((0, 2, 'x', 'z'), (0, 1, 'x', 'y')), strict=True):
            ax.plot(pos[:, i], pos[:, j], lw=1)
            ax.plot(pos[0, i], pos[0, j], 'go', label='start')
            if a.anchors_m:
                ax.plot([p[i] for p in a.anchors_m], [p[j] for p in a.anchors_m], 'k^', label='anchors')
            ax.set_xlabel(f'{li} (m)')
            ax.set_ylabel(f'{lj} (m)')
            ax.set_aspect('equal', adjustable='datalim')
            ax.legend(fontsize=8)
    fig.suptitle('Load trajectory in the support frame')
    out['trajectory'] = _png(fig)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 5), layout='constrained')
    theta = phase_portrait(a)
    for name, (th, dth) in theta.items():
        ax.plot(np.degrees(th), np.degrees(dth), lw=0.8, label=name)
    ax.set_xlabel('theta (deg)')
    ax.set_ylabel('theta dot (deg/s)')
    ax.set_title('Phase portrait, string angle in the x-z plane')
    if theta:
        ax.legend()
    out['phase'] = _png(fig)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(8, 3.5), layout='constrained')
    ax.plot(s['margin_t_s'], s['margin'], lw=1)
    ax.axhline(a.margin_warn, color='orange', ls='--', lw=0.8, label=f'warn {a.margin_warn:g}')
    ax.axhline(0.0, color='red', ls='--', lw=0.8, label='0')
    ax.set_xlabel('t (s)')
    ax.set_ylabel('margin')
    ax.set_title('Quasi-static stability margin')
    ax.legend()
    out['margin'] = _png(fig)
    plt.close(fig)
    if a.winches:
        fig, (ax_l, ax_t) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True, layout='constrained')
        for i, w in enumerate(a.winches):
            ax_l.plot(s['winch_t_s'], s['winch_paid_out_m'][:, i], lw=1, label=w.name)
            ax_t.plot(s['winch_t_s'], s['winch_tension_n'][:, i], lw=1, label=w.name)
            for t in w.stop_events_t_s:
                for ax in (ax_l, ax_t):
                    ax.axvline(t, color='grey', ls=':', lw=0.8)
            for t in w.limit_events_t_s:
                for ax in (ax_l, ax_t):
                    ax.axvline(t, color='orange', ls=':', lw=0.8)
        ax_l.set_ylabel('paid-out length (m)')
        ax_l.set_title('Winches (dotted: winch_stop grey, winch_limit orange)')
        ax_l.legend()
        ax_t.set_ylabel('line tension (N)')
        ax_t.set_xlabel('t (s)')
        out['winch'] = _png(fig)
        plt.close(fig)
    if a.attitude is not None:
        fig, ax = plt.subplots(figsize=(8, 3.5), layout='constrained')
        for j, label in enumerate(('roll (x)', 'pitch (y)', 'yaw (z)')):
            ax.plot(s['pose_t_s'], s['attitude_deg'][:, j], lw=1, label=label)
        ax.set_xlabel('t (s)')
        ax.set_ylabel('angle (deg)')
        ax.set_title('Load attitude in the support frame (REP-103 roll, pitch, yaw)')
        ax.legend()
        out['attitude'] = _png(fig)
        plt.close(fig)
    if a.points:
        fig, axs = plt.subplots(3, 1, figsize=(8, 6.5), sharex=True, layout='constrained')
        for p in a.points:
            P = s[f'point_m.{p.name}']
            for j, ax in enumerate(axs):
                ax.plot(s[f'point_t_s.{p.name}'], P[:, j], lw=1, label=p.name)
        for j, ax in enumerate(axs):
            ax.set_ylabel(f'{"xyz"[j]} (m)')
        axs[0].set_title('Free points of the rigging (hook...) in the support frame')
        axs[0].legend()
        axs[-1].set_xlabel('t (s)')
        out['points'] = _png(fig)
        plt.close(fig)
    if a.water is not None:
        out['water'] = _water_png(a, plt)
    return out


def _water_png(a: BagAnalysis, plt: Any) -> bytes:
    """The surface above (below) the load and the load's height, the submerged fraction, the force."""
    s, w = a.series, a.water
    assert w is not None
    fig, (ax_z, ax_f, ax_F) = plt.subplots(3, 1, figsize=(8, 7), sharex=True, layout='constrained')
    if len(s['water_surface_t_s']):
        ax_z.plot(s['water_surface_t_s'], s['water_surface_m'][:, 2], lw=1, label='water surface at the load')
    if len(s['position_m']):
        ax_z.plot(s['pose_t_s'], s['position_m'][:, 2], lw=1, label='load reference point')
    ax_z.set_ylabel('z, support frame (m)')
    ax_z.set_title('Water at the load (dotted: water_entry blue, water_exit grey)')
    ax_z.legend()
    ax_f.plot(s['water_fraction_t_s'], s['water_fraction'], lw=1)
    ax_f.set_ylabel('submerged fraction')
    F = s['water_force_n']
    for j, label in enumerate(('F_x', 'F_y', 'F_z')):
        ax_F.plot(s['water_force_t_s'], F[:, j], lw=1, label=label)
    ax_F.set_ylabel('hydrodynamic force (N)')
    ax_F.set_xlabel('t (s)')
    ax_F.legend()
    for t in w.entry_events_t_s:
        for ax in (ax_z, ax_f, ax_F):
            ax.axvline(t, color='tab:blue', ls=':', lw=0.8)
    for t in w.exit_events_t_s:
        for ax in (ax_z, ax_f, ax_F):
            ax.axvline(t, color='grey', ls=':', lw=0.8)
    data = _png(fig)
    plt.close(fig)
    return data


def phase_portrait(a: BagAnalysis) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """theta_i = atan2(dx, -dz) of the first two strings (x-z plane, from the vertical) and its rate."""
    pos, vel = a.series['position_m'], a.series['velocity_mps']
    if not a.anchors_m or len(pos) == 0 or len(vel) != len(pos):
        return {}
    out = {}
    for i, name in enumerate(a.names[:2]):
        anc = a.anchors_m[i]
        dx, dz = pos[:, 0] - anc[0], pos[:, 2] - anc[2]
        r2 = dx * dx + dz * dz
        out[name] = (np.arctan2(dx, -dz), (-dz * vel[:, 0] + dx * vel[:, 2]) / r2)
    return out


def summary_lines(a: BagAnalysis) -> list[str]:
    lines = [f'namespace {a.namespace}: {a.samples} samples over {a.duration_s:.3f} s; static tensions from '
             f'{a.static_source}; events from {a.events_source}']
    for f in a.strings:
        slack = ', '.join(f'{t:.6f}' for t in f.slack_events_t_s[:6]) or 'none'
        if len(f.slack_events_t_s) > 6:
            slack += f' ... ({len(f.slack_events_t_s)} in all)'
        lines.append(f'  {f.name}: max {f.max_n:.4f} N at {f.max_t_s:.3f} s, min {f.min_n:.4f} N, static '
                     f'{f.static_n:.4f} N, amplification {f.amplification:.4f}, below 10 % static '
                     f'{f.below_slack_level_s:.3f} s, slack at {slack} s, {len(f.impact_events_t_s)} impacts')
    if a.switches:
        exp = f' (cos 2 alpha = {a.expected_switch_ratio:.6f})' if a.expected_switch_ratio is not None else ''
        metric = ('the kinetic energy of the system' if all(s.kinetic_energy_before_j is not None for s in a.switches)
                  else "the load's speed ratio")
        lines.append(f'  switches: {len(a.switches)}, the load\'s speed ratio |v+|/|v-|{exp}, mean energy loss '
                     f'{a.mean_energy_loss:.4f} per switch (from {metric})')
        for s in a.switches[:10]:
            energy = '' if s.kinetic_energy_before_j is None or s.kinetic_energy_after_j is None else \
                f'  energy {s.kinetic_energy_before_j:.6g} -> {s.kinetic_energy_after_j:.6g} J'
            lines.append(f'    t = {s.t_s:.9f} s  {s.string or "-"}  {s.speed_before_mps:.6f} -> '
                         f'{s.speed_after_mps:.6f} m/s  ratio {s.ratio:.9f}{energy}')
        if len(a.switches) > 10:
            lines.append(f'    ... {len(a.switches) - 10} more (--json)')
    lines.append(f'  free flight: {len(a.free_flight_events_t_s)} events')
    lines.append(f'  margin: min {a.margin_min:.4f} at {a.margin_min_t_s:.3f} s, below {a.margin_warn:g} for '
                 f'{a.margin_below_warn_s:.3f} s, negative for {a.margin_negative_s:.3f} s')
    for w in a.winches:
        lines.append(f'  winch {w.name}: paid out {w.paid_out_start_m:.4f} -> {w.paid_out_end_m:.4f} m (range '
                     f'{w.paid_out_min_m:.4f} to {w.paid_out_max_m:.4f} m), fastest {w.max_line_speed_mps:.4f} m/s, '
                     f'line tension max {w.max_tension_n:.2f} N at {w.max_tension_t_s:.3f} s, min '
                     f'{w.min_tension_n:.2f} N at {w.min_tension_t_s:.3f} s, {len(w.stop_events_t_s)} winch_stop, '
                     f'{len(w.limit_events_t_s)} winch_limit')
    if a.attitude is not None:
        at = a.attitude
        tilt = '' if math.isnan(at.max_tilt_from_rest_deg) else \
            f'; tilt from rest (monitor) max {at.max_tilt_from_rest_deg:.3f} deg'
        lines.append(f'  attitude: |roll| max {at.max_abs_roll_deg:.3f} deg at {at.max_abs_roll_t_s:.3f} s, |pitch| '
                     f'max {at.max_abs_pitch_deg:.3f} deg at {at.max_abs_pitch_t_s:.3f} s, |yaw| max '
                     f'{at.max_abs_yaw_deg:.3f} deg at {at.max_abs_yaw_t_s:.3f} s{tilt}')
    for p in a.points:
        lines.append(f'  point {p.name}: z {p.min_z_m:.4f} to {p.max_z_m:.4f} m, largest horizontal excursion '
                     f'{p.max_horizontal_excursion_m:.4f} m ({p.samples} samples)')
    if a.water is not None:
        wf = a.water
        lines.append(f'  water: in the water {wf.in_water_s:.3f} s, submerged fraction max '
                     f'{wf.max_submerged_fraction:.4f} '
                     f'at {wf.max_submerged_fraction_t_s:.3f} s, |F_hydro| max {wf.max_hydro_force_n:.1f} N at '
                     f'{wf.max_hydro_force_t_s:.3f} s, F_z max {wf.max_upward_hydro_force_n:.1f} N at '
                     f'{wf.max_upward_hydro_force_t_s:.3f} s; {len(wf.entry_events_t_s)} water_entry, '
                     f'{len(wf.exit_events_t_s)} water_exit, {len(wf.submerged_events_t_s)} submerged, '
                     f'{len(wf.emerged_events_t_s)} emerged ({wf.samples} samples)')
    return lines


def _winch_table(a: BagAnalysis) -> str:
    if not a.winches:
        return ''
    rows = ''.join(
        f'<tr><td>{html.escape(w.name)}</td><td>{w.paid_out_start_m:.4f}</td><td>{w.paid_out_end_m:.4f}</td>'
        f'<td>{w.max_line_speed_mps:.4f}</td><td>{w.max_tension_n:.2f}</td><td>{w.max_tension_t_s:.3f}</td>'
        f'<td>{w.min_tension_n:.2f}</td><td>{len(w.stop_events_t_s)}</td><td>{len(w.limit_events_t_s)}</td></tr>'
        for w in a.winches)
    return ('<h2>Winches</h2><table><tr><th>winch</th><th>paid out at start m</th><th>at end m</th>'
            '<th>fastest m/s</th><th>max tension N</th><th>at s</th><th>min tension N</th><th>winch_stop</th>'
            f'<th>winch_limit</th></tr>{rows}</table>')


def html_report(a: BagAnalysis, pngs: dict[str, bytes], title: str) -> str:
    """One self-contained HTML page: the figures as tables, the plots embedded (base64 PNG)."""
    rows = ''.join(
        f'<tr><td>{html.escape(f.name)}</td><td>{f.max_n:.4f}</td><td>{f.max_t_s:.3f}</td><td>{f.min_n:.4f}</td>'
        f'<td>{f.static_n:.4f}</td><td>{f.amplification:.4f}</td><td>{f.below_slack_level_s:.3f}</td>'
        f'<td>{html.escape(", ".join(f"{t:.6f}" for t in f.slack_events_t_s) or "none")}</td>'
        f'<td>{len(f.impact_events_t_s)}</td></tr>' for f in a.strings)
    sw = ''.join(f'<tr><td>{s.t_s:.9f}</td><td>{html.escape(s.string or "-")}</td><td>{s.speed_before_mps:.6f}</td>'
                 f'<td>{s.speed_after_mps:.6f}</td><td>{s.ratio:.9f}</td><td>{s.energy_loss:.6f}</td></tr>'
                 for s in a.switches)
    imgs = ''.join(f'<h2>{html.escape(k)}</h2><img alt="{html.escape(k)}" src="data:image/png;base64,'
                   f'{base64.b64encode(v).decode("ascii")}">' for k, v in pngs.items())
    exp = '' if a.expected_switch_ratio is None else f'<p>cos 2 alpha = {a.expected_switch_ratio:.9f}</p>'
    return f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>body{{font-family:sans-serif;margin:2em}}table{{border-collapse:collapse}}
td,th{{border:1px solid #999;padding:2px 6px;text-align:right}}img{{max-width:100%}}</style></head>
<body><h1>{html.escape(title)}</h1>
<pre>{html.escape(chr(10).join(summary_lines(a)))}</pre>
<h2>Strings</h2><table><tr><th>string</th><th>max N</th><th>at s</th><th>min N</th><th>static N</th>
<th>amplification</th><th>below 10 % static, s</th><th>slack at, s</th><th>impacts</th></tr>{rows}</table>
<h2>Switches (impacts)</h2>{exp}<table><tr><th>t s</th><th>string</th><th>speed before m/s</th>
<th>after m/s</th><th>ratio</th><th>energy loss</th></tr>{sw}</table>
<p>Margin: min {a.margin_min:.4f} at {a.margin_min_t_s:.3f} s; below {a.margin_warn:g} for
{a.margin_below_warn_s:.3f} s; negative for {a.margin_negative_s:.3f} s.</p>
{_winch_table(a)}
{imgs}
</body></html>
"""
