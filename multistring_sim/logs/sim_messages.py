"""What the simulator publishes, as plain values: shared by the live node and the offline bag.

The live node (:mod:`multistring_sim.ros.simulator_node`) and :mod:`multistring_sim.logs.sim_bag`
turn a :class:`~multistring_sim.physics.model.Snapshot` into the same messages; this module holds
the transport-neutral part of that conversion (no message classes, no middleware):

* :func:`wrench_force_n`: the force a string exerts on its anchor (``strings/<name>/wrench``);
* :func:`event_text` / :func:`events_json`: how events appear on ``/diagnostics``;
* :func:`assess`: the alert level's reasons and the displayed mode;
* :func:`suspension_values`: the ``/diagnostics`` key values of the suspension state.

``/diagnostics`` key ``events`` carries the core's events since the previous tick *exactly*: a JSON
list of ``Event.as_dict()`` records (``t_s``, ``kind``, ``string``, ``load_speed_before_mps``,
``load_speed_after_mps``), floats written with Python's shortest round-trip repr, so a reader gets
back the very doubles the core produced.  ``last_event`` is the human-readable text of the newest.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from ..physics.model import Event, Mode, Snapshot

Vec3 = tuple[float, float, float]

#: Name of the one DiagnosticStatus the simulator publishes (``<node>: suspension``).
STATUS_NAME = 'suspension'
#: The simulator's topics relative to its namespace (wrench topics are per string), with types.
OUTPUT_TOPICS: tuple[tuple[str, str], ...] = (
    ('mass/pose', 'geometry_msgs/msg/PoseStamped'),
    ('mass/twist', 'geometry_msgs/msg/TwistStamped'),
    ('strings/state', 'sensor_msgs/msg/JointState'),
    ('stability/margin', 'std_msgs/msg/Float64'),
    ('markers', 'visualization_msgs/msg/MarkerArray'),
    ('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray'),
)
INPUT_TOPICS: tuple[tuple[str, str], ...] = (
    ('support/accel', 'geometry_msgs/msg/AccelStamped'),
    ('support/imu', 'sensor_msgs/msg/Imu'),
)
WRENCH_TYPE = 'geometry_msgs/msg/WrenchStamped'


def wrench_force_n(position_m: Sequence[float], anchor_m: Sequence[float], tension_n: float) -> Vec3:
    """Force of a string of tension ``tension_n`` on its anchor: it pulls the anchor towards the load."""
    d = (position_m[0] - anchor_m[0], position_m[1] - anchor_m[1], position_m[2] - anchor_m[2])
    r = math.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)
    k = tension_n / r if r > 0 else 0.0
    return (k * d[0], k * d[1], k * d[2])


def event_text(e: Event) -> str:
    """``impact s1 at 0.394292 s``: the ``last_event`` key value."""
    return f'{e.kind.value}{" " + e.string if e.string else ""} at {e.t_s:.6f} s'


def events_json(events: Iterable[Event]) -> str:
    """The ``events`` key value: the events as a JSON list, floats exact (shortest repr)."""
    return json.dumps([e.as_dict() for e in events], separators=(',', ':'), allow_nan=True)


@dataclass(frozen=True)
class AlertLimits:
    """The thresholds of the alerts (the node's parameters of the same names)."""

    margin_warn: float = 0.1
    swl_n: float = 1.0e5
    rest_tolerance_m: float = 1e-3
    rest_speed_mps: float = 1e-3


@dataclass(frozen=True)
class Assessment:
    """Why the alert level is what it is, and the mode shown (rest / swing / free_flight)."""

    errors: tuple[str, ...]
    warnings: tuple[str, ...]
    mode: str
    displacement_m: float


def assess(snap: Snapshot, margin: float, rest_point_m: Sequence[float], limits: AlertLimits,
           peak_over: Sequence[str] = ()) -> Assessment:
    """Errors and warnings of the suspension state (DESIGN.md "Stability margin and alerts").

    ``mode`` is ``rest`` while the load is within ``rest_tolerance_m`` of its rest point and slower
    than ``rest_speed_mps``, else the core's mode.  ``peak_over``: strings whose peak since the
    previous tick exceeded the safe working load.
    """
    disp = math.sqrt(sum((p - r) ** 2 for p, r in zip(snap.position_m, rest_point_m, strict=True)))
    left_rest = disp > limits.rest_tolerance_m or snap.speed_mps > limits.rest_speed_mps
    mode = snap.mode.value if snap.mode == Mode.FREE_FLIGHT or left_rest else Mode.REST.value
    errors: list[str] = []
    warns: list[str] = []
    if margin < 0.0:
        errors.append(f'margin {margin:.3f} < 0')
    if snap.mode == Mode.FREE_FLIGHT:
        errors.append('load in free flight')
    elif left_rest:
        errors.append(f'load left its rest point ({disp:.4f} m, {snap.speed_mps:.4f} m/s)')
    over = [s.name for s in snap.strings if s.tension_n > limits.swl_n]
    over += [n for n in peak_over if n not in over]
    if over:
        errors.append(f'tension above swl_n {limits.swl_n:g} N on {", ".join(over)}')
    if 0.0 <= margin < limits.margin_warn:
        warns.append(f'margin {margin:.3f} < margin_warn {limits.margin_warn:g}')
    return Assessment(tuple(errors), tuple(warns), mode, disp)


def level_and_message(errors: Sequence[str], warnings: Sequence[str]) -> tuple[int, str]:
    """0 OK, 1 WARN, 2 ERROR and the message joining the reasons ('ok' when none)."""
    level = 2 if errors else 1 if warnings else 0
    return level, '; '.join([*errors, *warnings]) or 'ok'


def suspension_values(snap: Snapshot, margin: float, margin_warn: float, assessment: Assessment,
                      peaks: Mapping[str, float], last_event: str, events_total: int) -> list[tuple[str, str]]:
    """The ``/diagnostics`` key values of the state (the node appends its input counters)."""
    taut = [s.name for s in snap.strings if s.taut]
    values = [('margin', repr(float(margin))), ('margin_warn', repr(margin_warn)), ('mode', assessment.mode),
              ('core_mode', snap.mode.value), ('taut_strings', ','.join(taut)),
              ('displacement_m', repr(assessment.displacement_m))]
    values += [(f'tension_n.{s.name}', repr(float(s.tension_n))) for s in snap.strings]
    values += [('peak_tension_n', repr(max(peaks.values()) if peaks else 0.0)),
               ('last_event', last_event), ('events', events_json(snap.events)),
               ('events_total', str(events_total)), ('sim_time_s', repr(snap.t_s))]
    return values
