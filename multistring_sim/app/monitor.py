"""The one monitor: advance the simulation to a time and report the state, the margin, the peaks, the alert.

``Monitor(simulation, support, limits).tick(t_s) -> Report`` is what the simulator node does at each
publish tick and what the offline bag does at each of its ticks, so both see the same reports for
the same call times:

* the :class:`~multistring_sim.physics.model.Snapshot` at ``t_s`` with every event since the
  previous report (exact times);
* the stability margin under the support state at ``t_s`` (eq. 2.63 for the V, see
  :func:`~multistring_sim.physics.statics.stability_margin`); with strings on winches the load is
  held at the rest point of the current paid-out lengths, moving with it
  (:func:`~multistring_sim.physics.statics.wound_margin_report`), and "rest" is relative to that
  moving rest point;
* with water at the load, the margin with the water (a load whose still-water buoyancy at its rest point
  carries its weight floats -- the end of a launch, not a failure: margin NaN, ``margin`` key
  ``n/a: the load floats``, no margin alert; the losses of support still from the snapshot;
  ``statics.WaterLoad`` from the snapshot's reading, ``NodeWater.water_load``: the hydrodynamic force and
  added mass, the still-water buoyancy at the rest point
  as the static reference; a body's margin is still the dry one);
* the water at the load (``Snapshot.water``, when the scenario has water): ``water_elevation_m``,
  ``water_submergence_m``, ``submerged_fraction``, ``in_water`` (``true`` while a part of the load is under the
  local surface: submerged fraction > 0), ``hydro_force_n.x|y|z`` (support frame);
* per winch (``Snapshot.winches``): paid-out length, line speed, line tension and brake, in the
  ``/diagnostics`` key values ``winch_paid_out_m.<name>``, ``winch_speed_mps.<name>``,
  ``winch_tension_n.<name>``, ``winch_braked.<name>``;
* a rigid-body load (``Scenario.body``): the margin of the body held at its rest pose
  (:func:`~multistring_sim.physics.statics.body_rest`, :func:`~multistring_sim.physics.statics.body_margin_report`:
  the same definition, with the Euler and gyroscopic torques on the body), and its attitude from
  ``Snapshot.bodies`` relative to the rest attitude: roll, pitch, yaw (``body.attitude_change_rpy``) and the
  tilt (``body.tilt_rad``: the angle of the body's z axis from its rest direction, roll and pitch together),
  in the key values ``tilt_deg``, ``roll_deg``, ``pitch_deg``, ``yaw_deg``, ``tilt_warn_deg``;
* the peak tension of each string in the interval since the previous report, and the largest so far;
* the alert assessment (DESIGN.md "Stability margin and alerts"): ERROR -- a loss of support -- when
  the margin is negative, the load is in free flight, a string taut at rest is slack now ("string s2
  slack (taut at rest)"), or a string carried more than ``swl_n`` at any instant of the interval (so
  every interval whose peak exceeds the safe working load raises ERROR, not only the first); WARN
  when ``0 <= margin < margin_warn``, when the load has left its rest point (more than
  ``rest_tolerance_m`` from it, or faster than ``rest_speed_mps``: a swing with its strings taut), and
  when a body's tilt exceeds ``tilt_warn_deg``.  ``mode`` is ``rest``
  while the load is within the rest limits, else the core's mode.

The margin is the costly part of a report (a rig's swung equilibrium: up to ~0.5 ms); with a
``margin_rate_hz`` (the node: its ``diagnostics_rate_hz``) it is computed on that grid of simulated time
(or where the caller says, ``report(..., fresh_margin=)``) and carried in between (``Report.margin_t_s``),
and a margin whose inputs -- the support state, the winches' lengths, rates and accelerations -- equal the
latest computed one's is that one, exact.  What comes from the snapshot (the state, the mode, the losses of
support: ERROR; ``Report.support_lost``) is assessed at every report whatever the margin's rate.

The work per tick is bounded: the core is advanced in chunks of at most ``chunk_s`` of simulated
time and the tick stops after the chunk that exhausts ``budget_s`` of wall time (``Report.t_s``
then lags the asked time; the next tick carries on).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from typing import Any, Protocol

from ..errors import ConfigError
from ..physics import body as rigid_body
from ..physics.kinematics import SupportMotion, SupportState
from ..physics.model import Event, Mode, Snapshot
from ..physics.statics import (
    BodyRest,
    body_margin_report,
    body_rest,
    stability_margin,
    taut_at_rest,
    wound_margin_report,
    wound_rest_state,
)

OK, WARN, ERROR = 0, 1, 2


class SimulationLike(Protocol):
    """What the monitor asks of a simulation: the point load's ``Simulation`` and ``offline.NetworkRun``
    (what ``offline.make_simulation`` returns) both are one."""

    scenario: Any

    @property
    def t_s(self) -> float: ...

    @property
    def peak_tension_n(self) -> dict[str, float]: ...

    @property
    def events_total(self) -> int: ...

    @property
    def winch_drives(self) -> Any: ...

    def advance_to(self, t_s: float) -> Snapshot: ...

    def take_interval_peaks_n(self) -> dict[str, float]: ...


@dataclass(frozen=True)
class AlertLimits:
    """The thresholds of the alerts (the node's parameters of the same names)."""

    margin_warn: float = 0.1
    swl_n: float = 1.0e5
    rest_tolerance_m: float = 1e-3
    rest_speed_mps: float = 1e-3
    #: WARN when a body's tilt from its rest attitude exceeds this, deg.
    tilt_warn_deg: float = 10.0

    def __post_init__(self) -> None:
        for name in ('margin_warn', 'swl_n', 'rest_tolerance_m', 'rest_speed_mps', 'tilt_warn_deg'):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0.0:
                raise ConfigError(name, v, 'a finite number >= 0')
        if self.tilt_warn_deg > 180.0:
            raise ConfigError('tilt_warn_deg', self.tilt_warn_deg, 'an angle in [0, 180] deg')


@dataclass(frozen=True)
class Attitude:
    """A body's attitude relative to its rest attitude (rad): roll, pitch, yaw (REP-103 fixed axes of the
    rest attitude, ``body.attitude_change_rpy``) and the tilt (``body.tilt_rad``)."""

    roll_rad: float
    pitch_rad: float
    yaw_rad: float
    tilt_rad: float

    @classmethod
    def of(cls, q_rest: Sequence[float], q: Sequence[float]) -> Attitude:
        roll, pitch, yaw = rigid_body.attitude_change_rpy(q_rest, q)
        return cls(roll, pitch, yaw, rigid_body.tilt_rad(q_rest, q))

    def values(self, tilt_warn_deg: float) -> list[tuple[str, str]]:
        return [('tilt_deg', repr(math.degrees(self.tilt_rad))), ('roll_deg', repr(math.degrees(self.roll_rad))),
                ('pitch_deg', repr(math.degrees(self.pitch_rad))), ('yaw_deg', repr(math.degrees(self.yaw_rad))),
                ('tilt_warn_deg', repr(float(tilt_warn_deg)))]


def event_text(e: Event) -> str:
    """``impact s1 at 0.394292 s``: the ``last_event`` key value."""
    return f'{e.kind.value}{" " + e.string if e.string else ""} at {e.t_s:.6f} s'


def events_json(events: Iterable[Event]) -> str:
    """The ``events`` key value: the events as a JSON list, floats exact (shortest repr)."""
    return json.dumps([e.as_dict() for e in events], separators=(',', ':'), allow_nan=True)


def level_and_message(errors: Sequence[str], warnings: Sequence[str]) -> tuple[int, str]:
    """0 OK, 1 WARN, 2 ERROR and the message joining the reasons ('ok' when none)."""
    level = ERROR if errors else WARN if warnings else OK
    return level, '; '.join([*errors, *warnings]) or 'ok'


@dataclass(frozen=True)
class Report:
    """Everything one tick of the simulator reports (the message builder turns it into messages)."""

    t_s: float
    snapshot: Snapshot
    support: SupportState
    margin: float
    margin_warn: float
    interval_peak_n: Mapping[str, float]
    peak_n: Mapping[str, float]
    mode: str
    displacement_m: float
    errors: tuple[str, ...]
    warnings: tuple[str, ...]
    last_event: str
    events_total: int
    #: The asked time was not reached within the tick's budget (the rest comes next tick).
    behind_s: float = 0.0
    extra_values: tuple[tuple[str, str], ...] = field(default=())
    #: A body load's attitude from its rest attitude (None for a point load).
    attitude: Attitude | None = None
    tilt_warn_deg: float = 10.0
    #: The losses of support of the snapshot (``free flight``, ``slack <string>``, ``above swl_n <string>``;
    #: :func:`support_losses`): each an ERROR, and a change of them goes out on /diagnostics at once.
    support_lost: tuple[str, ...] = ()
    #: The latest simulated time the margin is exact for (``t_s`` unless the monitor has a ``margin_rate_hz`` and
    #: carries a margin computed earlier under other support inputs).
    margin_t_s: float = math.nan

    @property
    def margin_fresh(self) -> bool:
        """Whether the margin is this report's instant's (computed for it, or its inputs equal the cached one's)."""
        return self.margin_t_s == self.t_s

    @property
    def level(self) -> int:
        return level_and_message(self.errors, self.warnings)[0]

    @property
    def message(self) -> str:
        return level_and_message(self.errors, self.warnings)[1]

    def with_alerts(self, errors: Sequence[str] = (), warnings: Sequence[str] = (),
                    values: Sequence[tuple[str, str]] = ()) -> Report:
        """The same report with more reasons (the node's input and clock findings) and key values."""
        return replace(self, errors=self.errors + tuple(errors), warnings=self.warnings + tuple(warnings),
                       extra_values=self.extra_values + tuple(values))

    def values(self) -> list[tuple[str, str]]:
        """The ``/diagnostics`` key values of the suspension state, then the extra ones."""
        snap = self.snapshot
        taut = [s.name for s in snap.strings if s.taut]
        floats = math.isnan(self.margin) and getattr(self.snapshot, 'water', None) is not None
        out = [('margin', 'n/a: the load floats' if floats else repr(float(self.margin))),
               ('margin_warn', repr(float(self.margin_warn))),
               ('margin_sim_time_s', repr(float(self.margin_t_s))),
               ('mode', self.mode), ('core_mode', snap.mode.value), ('taut_strings', ','.join(taut)),
               ('displacement_m', repr(float(self.displacement_m)))]
        if self.attitude is not None:
            out += self.attitude.values(self.tilt_warn_deg)
        water = getattr(snap, 'water', None)  # the water at the load (motion/water.py's NodeWaterReading)
        if water is not None:
            f = water.force_n
            out += [('water_elevation_m', repr(float(water.elevation_m))),
                    ('water_submergence_m', repr(float(water.submergence_m))),
                    ('submerged_fraction', repr(float(water.submerged_fraction))),
                    ('in_water', 'true' if water.submerged_fraction > 0.0 else 'false'),
                    ('hydro_force_n.x', repr(float(f[0]))), ('hydro_force_n.y', repr(float(f[1]))),
                    ('hydro_force_n.z', repr(float(f[2])))]
        out += [(f'tension_n.{s.name}', repr(float(s.tension_n))) for s in snap.strings]
        for w in snap.winches:
            out += [(f'winch_paid_out_m.{w.name}', repr(float(w.paid_out_m))),
                    (f'winch_speed_mps.{w.name}', repr(float(w.line_speed_mps))),
                    (f'winch_tension_n.{w.name}', repr(float(w.line_tension_n))),
                    (f'winch_braked.{w.name}', 'true' if w.braked else 'false')]
        out += [(f'interval_peak_tension_n.{n}', repr(float(p))) for n, p in self.interval_peak_n.items()]
        out += [('peak_tension_n', repr(max(self.peak_n.values()) if self.peak_n else 0.0)),
                ('last_event', self.last_event), ('events', events_json(snap.events)),
                ('events_total', str(self.events_total)), ('sim_time_s', repr(float(snap.t_s)))]
        return out + list(self.extra_values)


_REPORT_FIELDS = frozenset(f.name for f in fields(Report))
_new_object = object.__new__


def _filled_report(**values: Any) -> Report:
    """``Report(**values)`` with every field given, filled directly (the frozen dataclass's ``__init__`` sets each
    of its 20 fields through ``object.__setattr__``): the same record, for the monitor's every report."""
    if values.keys() != _REPORT_FIELDS:
        raise TypeError(f'Report fields: {sorted(values.keys() ^ _REPORT_FIELDS)} missing or unknown')
    out: Report = _new_object(Report)
    out.__dict__.update(values)
    return out


def _distance3(a: Sequence[float], b: Sequence[float]) -> float:
    """|a - b| of two 3-vectors: ``sqrt(sum((p - r) ** 2 ...))`` term for term (the same double), no generator."""
    if len(a) != 3 or len(b) != 3:
        raise ValueError(f'3-vectors expected, got lengths {len(a)} and {len(b)}')
    return math.sqrt((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2 + (a[2] - b[2]) ** 2)


def support_losses(snap: Snapshot, limits: AlertLimits, interval_peak_n: Mapping[str, float],
                   taut_at_rest: Sequence[str] | None = None) -> tuple[bool, list[str], list[str]]:
    """The losses of support a snapshot shows (each an ERROR of :func:`assess`, from the snapshot alone,
    never from the margin): ``(free flight, the strings taut at rest slack now, the strings above swl_n at
    any instant of the interval)``; ``taut_at_rest`` None: every string of the snapshot."""
    free = snap.mode == Mode.FREE_FLIGHT
    slack: list[str] = []
    over: list[str] = []
    swl_n = limits.swl_n
    peak = interval_peak_n.get
    for s in snap.strings:  # one pass (every report: the node's every tick)
        name = s.name
        if not s.taut and (taut_at_rest is None or name in taut_at_rest):
            slack.append(name)
        if max(s.tension_n, peak(name, 0.0)) > swl_n:
            over.append(name)
    return free, slack, over


def assess(snap: Snapshot, margin: float, rest_point_m: Sequence[float], limits: AlertLimits,
           interval_peak_n: Mapping[str, float], rest_velocity_mps: Sequence[float] = (0.0, 0.0, 0.0),
           attitude: Attitude | None = None, taut_at_rest: Sequence[str] | None = None,
           losses: tuple[bool, list[str], list[str]] | None = None,
           ) -> tuple[tuple[str, ...], tuple[str, ...], str, float]:
    """``(errors, warnings, mode, displacement_m)`` of a state (the alert policy, one place); the rest
    point moves at ``rest_velocity_mps`` while winches change the strings' lengths; a body's ``attitude``
    (from its rest attitude) warns above ``limits.tilt_warn_deg``.  ERROR means a loss of support: a
    string of ``taut_at_rest`` slack now, free flight, a negative margin, a tension above swl_n; a load
    off its rest point with every string taut at rest still taut (a swing) is a WARN.  ``taut_at_rest``
    None: every string of the snapshot counts as taut at rest (a slack one is then an ERROR); ``losses``: the
    snapshot's :func:`support_losses` when the caller has them."""
    disp = _distance3(snap.position_m, rest_point_m)
    speed = _distance3(snap.velocity_mps, rest_velocity_mps)
    left_rest = disp > limits.rest_tolerance_m or speed > limits.rest_speed_mps
    mode = snap.mode.value if snap.mode == Mode.FREE_FLIGHT or left_rest else Mode.REST.value
    errors: list[str] = []
    warns: list[str] = []
    if margin < 0.0:
        errors.append(f'margin {margin:.3f} < 0')
    free, slack, over = support_losses(snap, limits, interval_peak_n, taut_at_rest) if losses is None else losses
    if free:
        errors.append('load in free flight')
    elif slack:
        errors.append(f'string{"s" if len(slack) > 1 else ""} {", ".join(slack)} slack (taut at rest)')
    if left_rest and snap.mode != Mode.FREE_FLIGHT:
        warns.append(f'load left its rest point ({disp:.4f} m, {speed:.4f} m/s)')
    if over:
        peak = max(max(interval_peak_n.get(n, 0.0), snap.tensions_n[n]) for n in over)
        errors.append(f'tension above swl_n {limits.swl_n:g} N on {", ".join(over)} (peak {peak:.1f} N)')
    if 0.0 <= margin < limits.margin_warn:
        warns.append(f'margin {margin:.3f} < margin_warn {limits.margin_warn:g}')
    if attitude is not None and math.degrees(attitude.tilt_rad) > limits.tilt_warn_deg:
        def deg(a: float) -> float:  # to 0.01 deg, no '-0.00'
            return round(math.degrees(a), 2) + 0.0
        warns.append(f'tilt {deg(attitude.tilt_rad):.2f} deg > tilt_warn_deg {limits.tilt_warn_deg:g} '
                     f'(roll {deg(attitude.roll_rad):.2f}, pitch {deg(attitude.pitch_rad):.2f} deg)')
    return tuple(errors), tuple(warns), mode, disp


class Monitor:
    """Advances one simulation tick by tick and reports (see the module docstring)."""

    def __init__(self, simulation: SimulationLike, support: SupportMotion, limits: AlertLimits | None = None, *,
                 chunk_s: float = 0.1, budget_s: float = math.inf, margin_rate_hz: float | None = None) -> None:
        if not (chunk_s > 0.0 and budget_s > 0.0):
            raise ConfigError('chunk_s / budget_s', (chunk_s, budget_s), 'both > 0 s')
        if margin_rate_hz is not None and not (isinstance(margin_rate_hz, (int, float)) and
                                               math.isfinite(margin_rate_hz) and margin_rate_hz > 0.0):
            raise ConfigError('margin_rate_hz', margin_rate_hz, 'a finite rate > 0 Hz, or None (every report)')
        self.limits = limits or AlertLimits()
        self.support = support
        self.chunk_s = float(chunk_s)
        self.budget_s = float(budget_s)
        self.last_event = 'none'
        self.sim = simulation
        #: The margin's period of simulated time (None: computed at every report); see :meth:`report`.
        self.margin_period_s = None if margin_rate_hz is None else 1.0 / float(margin_rate_hz)
        self._margin_slot: int | None = None
        #: (the margin's inputs, the margin, the simulated time it was computed at) of the latest computation.
        self._margin_cache: tuple[tuple[Any, ...], float, float] | None = None
        #: How many margins were computed (:meth:`report`; the node's benchmark and tests read it).
        self.margins_computed = 0
        #: (geometry, its strings taut at rest) of the latest report: a fixed geometry's set is found once
        #: (35 us a report for the V), a wound geometry (new each report) again each time.
        self._held: tuple[Any, tuple[str, ...]] | None = None
        #: (simulation, its water at the load or None) of the latest report (:meth:`_water_of`).
        self._water: tuple[Any, Any] | None = None

    def restart(self, simulation: SimulationLike) -> None:
        """Carry on after a restart of the simulation (after a failure or a clock re-anchor); the
        interval's peak so far is kept (the core keeps it across restart_from / reset_to_rest)."""
        self.sim = simulation

    def advance(self, t_s: float) -> tuple[Snapshot, float]:
        """Advance to ``t_s`` in bounded chunks; the snapshot (with all the events) and how far behind."""
        sim = self.sim
        if t_s <= sim.t_s + self.chunk_s:  # one chunk (the node's every tick): the loop below, its first pass
            snap = sim.advance_to(t_s)
            return snap, max(0.0, t_s - snap.t_s)
        t0 = time.perf_counter()
        events: list[Event] = []
        while True:
            target = min(t_s, sim.t_s + self.chunk_s)
            snap = sim.advance_to(target)
            events += snap.events
            if target >= t_s or time.perf_counter() - t0 >= self.budget_s:
                break
        if len(events) != len(snap.events):
            snap = replace(snap, events=tuple(events))
        return snap, max(0.0, t_s - snap.t_s)

    def tick(self, t_s: float) -> Report:
        """Advance to ``t_s`` (within the budget) and report."""
        snap, behind = self.advance(t_s)
        return self.report(snap, behind)

    def wound_lengths(self, t_s: float) -> tuple[list[float], list[float], list[float]]:
        """Each string's rest length, its rate and acceleration at ``t_s`` (a wound string's are its
        winch's paid-out length and line speed and acceleration; the others' fixed)."""
        drives = self.sim.winch_drives
        lengths, rates, accels = [], [], []
        for st in self.sim.scenario.geometry.strings:
            if st.winch is None:
                lengths.append(st.rest_length_m)
                rates.append(0.0)
                accels.append(0.0)
                continue
            L, Ld, Ldd = drives[st.winch].state(t_s)
            lengths.append(L)
            rates.append(Ld)
            accels.append(Ldd)
        return lengths, rates, accels

    def margin_due(self, t_s: float) -> bool:
        """Whether the margin is recomputed for a report at ``t_s``: always without a ``margin_rate_hz``,
        else at the first report of each period of the simulated-time grid (``t_ns // period_ns``).  The node
        decides itself (``report(..., fresh_margin=)``: its ``/diagnostics`` grid on the output stamps)."""
        if self.margin_period_s is None:
            return True
        slot = round(t_s * 1e9) // max(1, round(self.margin_period_s * 1e9))  # whole ns, as the node's gates
        if slot == self._margin_slot:
            return False
        self._margin_slot = slot
        return True

    def report(self, snap: Snapshot, behind_s: float = 0.0, fresh_margin: bool | None = None) -> Report:
        """The report of ``snap``.  What comes from the snapshot -- the state, the mode, the rest point and
        the ERRORs of a loss of support (a string taut at rest slack, free flight, a tension above ``swl_n``),
        the tilt -- is assessed at every report.  The margin (the quasi-static balance, the costly part: up
        to ~0.5 ms for a rig with its swung equilibrium) is computed when ``fresh_margin`` is True (None: when
        :meth:`margin_due` says so), and otherwise the latest one is carried (``Report.margin_t_s`` says
        when it was computed), except that a margin whose inputs (the support state, a winch's length, rate
        and acceleration) equal those of the cached one is the cached one: no computation, the same value.
        Without ``margin_rate_hz`` every report computes it (the offline tools)."""
        sim = self.sim
        support = self.support.state(snap.t_s)
        scen = sim.scenario
        rest_v: tuple[float, float, float] = (0.0, 0.0, 0.0)
        attitude = None
        due = self.margin_due(snap.t_s) if fresh_margin is None else fresh_margin
        wound = self.wound_lengths(snap.t_s) if scen.winches else None
        nw = self._water_of(sim)
        wr = getattr(snap, 'water', None)  # the snapshot's water at the load (NodeWaterReading)
        wet = nw is not None and wr is not None
        key = (support, None if wound is None else tuple(tuple(x) for x in wound), wr if wet else None)
        cache = self._margin_cache

        def margin_of(compute: Any) -> tuple[float, float]:
            if cache is not None and cache[0] == key:  # the same inputs: the same margin, exact at t_s too
                self._margin_cache = (key, cache[1], snap.t_s)
                return cache[1], snap.t_s
            if cache is not None and not due:  # carried until the next margin instant
                return cache[1], cache[2]
            try:
                m = float(compute())
            except ConfigError as exc:  # a load that floats at rest (the end of a launch): no margin, no failure
                if exc.key != 'water.static_buoyancy_n':
                    raise
                m = math.nan
            self._margin_cache = (key, m, snap.t_s)
            self.margins_computed += 1
            return m, snap.t_s

        if getattr(scen, 'body', None) is not None:
            (margin, margin_t), rest_point, rest_v, attitude, held = self._body(snap, support, wound, margin_of)
        elif wound is not None:
            lengths, rates, accels = wound
            geometry, rest_v, _ = wound_rest_state(scen.geometry, lengths, rates, accels)
            water_at = (lambda p: nw.water_load(self.support, wr, p)) if nw is not None and wr is not None else None
            margin, margin_t = margin_of(lambda: wound_margin_report(scen.geometry, scen.mass_kg, support, lengths,
                                                                     rates, accels, water=water_at)[0].margin)
            rest_point, held = geometry.rest_point_m, self._taut_at_rest(geometry)
        else:
            water = nw.water_load(self.support, wr, scen.geometry.rest_point_m) if nw is not None and wr is not None \
                else None
            margin, margin_t = margin_of(lambda: stability_margin(scen.geometry, scen.mass_kg, support, water))
            rest_point, held = scen.geometry.rest_point_m, self._taut_at_rest(scen.geometry)
        for e in snap.events:
            self.last_event = event_text(e)
        interval = self.sim.take_interval_peaks_n()  # since the previous report, every jump and maximum
        free, slack, over = losses = support_losses(snap, self.limits, interval, held)
        errors, warns, mode, disp = assess(snap, margin, rest_point, self.limits, interval, rest_v, attitude, held,
                                           losses)
        lost = [f'slack {n}' for n in slack] if not free else ['free flight']
        for n in over:
            lost.append(f'above swl_n {n}')
        return _filled_report(
            t_s=snap.t_s, snapshot=snap, support=support, margin=float(margin), margin_warn=self.limits.margin_warn,
            interval_peak_n=interval, peak_n=sim.peak_tension_n, mode=mode, displacement_m=disp, errors=errors,
            warnings=warns, last_event=self.last_event, events_total=sim.events_total, behind_s=behind_s,
            extra_values=(), attitude=attitude, tilt_warn_deg=self.limits.tilt_warn_deg, support_lost=tuple(lost),
            margin_t_s=margin_t)

    def _water_of(self, sim: Any) -> Any:
        """The simulation's water at the load (``NetworkRun.sim``: the NetworkSimulation's NodeWater), None
        without; kept for the same simulation object (a point load's has neither attribute: two missed
        lookups a report otherwise)."""
        kept = self._water
        if kept is None or kept[0] is not sim:
            kept = self._water = (sim, getattr(getattr(sim, 'sim', sim), 'water', None))
        return kept[1]

    def _taut_at_rest(self, geometry: Any) -> tuple[str, ...]:
        """``statics.taut_at_rest(geometry)``, kept for the same geometry object (a Geometry is frozen)."""
        held = self._held
        if held is None or held[0] is not geometry:
            held = self._held = (geometry, taut_at_rest(geometry))
        return held[1]

    def _body(self, snap: Snapshot, support: SupportState,
              wound: tuple[list[float], list[float], list[float]] | None, margin_of: Any,
              ) -> tuple[tuple[float, float], Sequence[float], tuple[float, float, float], Attitude | None,
                         tuple[str, ...]]:
        """A body load's (margin, its time) at its rest pose (through ``margin_of``, the cache), its rest
        CoG and that point's velocity, its attitude from the rest attitude (None while the snapshot carries
        no body) and the strings taut at rest."""
        scen = self.sim.scenario
        rest: BodyRest = body_rest(scen)
        accel: tuple[float, float, float] | None = None
        rest_v: tuple[float, float, float] = (0.0, 0.0, 0.0)
        if wound is not None:  # a winch on the network's fall translates the whole rest configuration
            lengths, rates, accels = wound
            g, rest_v, accel = wound_rest_state(scen.geometry, lengths, rates, accels)
            s = [g.rest_point_m[i] - scen.geometry.rest_point_m[i] for i in range(3)]

            def moved(p: Sequence[float]) -> tuple[float, float, float]:
                return (p[0] + s[0], p[1] + s[1], p[2] + s[2])
            rest = replace(rest, position_m=moved(rest.position_m),
                           points_m={n: moved(p) for n, p in rest.points_m.items()})
        body = getattr(scen, 'body', None)  # core's Scenario.body (kernel_api.md section 1)
        margin = margin_of(lambda: body_margin_report(body, scen.geometry, rest, support, None, accel).margin)
        bodies = getattr(snap, 'bodies', ())
        attitude = Attitude.of(rest.orientation_wxyz, bodies[0].orientation_wxyz) if bodies else None
        return margin, rest.position_m, rest_v, attitude, rest.taut
