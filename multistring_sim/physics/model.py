"""The data the physics core takes and returns: scenario, string models, events, snapshots.

Frozen records only; the integrator lives in ``simulation.py``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from ..errors import ConfigError
from .geometry import Geometry, Vec3
from .kinematics import STANDARD_GRAVITY_MPS2
from .winch import LIMIT, STOP, WinchCommand, WinchSpec


class Mode(str, Enum):
    """What the load is doing."""

    REST = 'rest'                # at its rest point, not moving relative to the support
    SWING = 'swing'              # at least one string taut, moving
    FREE_FLIGHT = 'free_flight'  # every string slack


class EventKind(str, Enum):
    IMPACT = 'impact'            # a string became taut with the load moving outward: impulse
    SLACK = 'slack'              # a taut string's tension reached zero and it let go
    TAUT = 'taut'                # a string became taut with no outward speed (no impulse)
    FREE_FLIGHT = 'free_flight'  # the last taut string let go
    REST = 'rest'                # the load came to rest relative to the support
    WINCH_STOP = STOP            # a winch's drum stopped (a brake, a zero speed command): ``Event.winch``
    WINCH_LIMIT = LIMIT          # a winch's line speed reached its limit, or the drum an end stop
    WATER_ENTRY = 'water_entry'  # the load's bottom went under the local water surface
    WATER_EXIT = 'water_exit'    # the load's bottom came out of the water
    SUBMERGED = 'submerged'      # the load's top went under the local water surface
    EMERGED = 'emerged'          # the load's top came out of the water


@dataclass(frozen=True)
class Event:
    """Something that happened at ``t_s`` (located to round-off), as data."""

    t_s: float
    kind: EventKind
    string: str | None
    load_speed_before_mps: float
    load_speed_after_mps: float
    winch: str | None = None  # the winch of a winch_stop / winch_limit event

    def as_dict(self) -> dict[str, object]:
        out: dict[str, object] = {'t_s': self.t_s, 'kind': self.kind.value, 'string': self.string,
                                  'load_speed_before_mps': self.load_speed_before_mps,
                                  'load_speed_after_mps': self.load_speed_after_mps}
        if self.winch is not None:
            out['winch'] = self.winch
        return out


@dataclass(frozen=True)
class RigidStrings:
    """Inextensible unilateral strings; impacts with coefficient of restitution (eq. 2.48-2.55)."""

    restitution: float = 0.0
    lossless_switch: bool = False  # thesis Sec. II.A idealisation: |Va| = |Vb| at a V switch

    def __post_init__(self) -> None:
        if not (isinstance(self.restitution, (int, float)) and math.isfinite(self.restitution)
                and 0.0 <= self.restitution <= 1.0):
            raise ConfigError('strings.restitution', self.restitution, 'a number in [0, 1]')


@dataclass(frozen=True)
class ElasticStrings:
    """Tension-only spring-dampers: T = max(0, k e + c de/dt), k = EA / L, c = 2 zeta sqrt(k m)."""

    axial_stiffness_n: float  # EA, N
    damping_ratio: float = 0.0  # zeta, of critical for the load on one string

    def __post_init__(self) -> None:
        ea = self.axial_stiffness_n
        if not (isinstance(ea, (int, float)) and math.isfinite(ea) and ea > 0.0):
            raise ConfigError('strings.axial_stiffness_n', ea, 'a finite EA > 0 in N')
        z = self.damping_ratio
        if not (isinstance(z, (int, float)) and math.isfinite(z) and z >= 0.0):
            raise ConfigError('strings.damping_ratio', z, 'a finite ratio >= 0')


@dataclass(frozen=True)
class Scenario:
    """Everything the core needs besides the support motion."""

    geometry: Geometry
    mass_kg: float
    strings: RigidStrings | ElasticStrings = field(default_factory=RigidStrings)
    initial_position_m: Vec3 | None = None   # None: the rest point
    initial_velocity_mps: Vec3 = (0.0, 0.0, 0.0)
    gravity_mps2: float = STANDARD_GRAVITY_MPS2
    #: The winches (``winch.WinchSpec``); a string wound on one names it (``StringSpec.winch``).
    winches: tuple[WinchSpec, ...] = ()
    #: The winches' commands offline, (winch name, ``winch.WinchCommand``) in time order per winch.
    winch_commands: tuple[tuple[str, WinchCommand], ...] = ()

    def __post_init__(self) -> None:
        m = self.mass_kg
        if isinstance(m, bool) or not (isinstance(m, (int, float)) and math.isfinite(m) and m > 0.0):
            raise ConfigError('mass_kg', m, 'a finite mass > 0 in kg')
        g = self.gravity_mps2
        if not (isinstance(g, (int, float)) and math.isfinite(g) and g > 0.0):
            raise ConfigError('gravity_mps2', g, 'a finite g > 0 in m/s^2')
        for key, vec in (('initial.position_m', self.initial_position_m),
                         ('initial.velocity_mps', self.initial_velocity_mps)):
            if vec is not None and (len(vec) != 3 or not all(math.isfinite(c) for c in vec)):
                raise ConfigError(key, vec, 'three finite components')
        self._check_winches()

    def _check_winches(self) -> None:
        specs = {w.name: w for w in self.winches}
        if len(specs) != len(self.winches):
            raise ConfigError('winches', [w.name for w in self.winches], 'unique winch names')
        for s in self.geometry.strings:
            if s.winch is None:
                continue
            w = specs.get(s.winch)
            if w is None:
                raise ConfigError(f'geometry.strings.{s.name}.winch', s.winch,
                                  'one of the winches ' + (', '.join(specs) or '(none given)'))
            if abs(s.rest_length_m - w.initial_paid_out_m) > 1e-12 * w.initial_paid_out_m:
                raise ConfigError(f'geometry.strings.{s.name}.rest_length_m', s.rest_length_m,
                                  f'the initial paid-out length {w.initial_paid_out_m} m of its winch {w.name}')
        for name, cmd in self.winch_commands:
            if name not in specs:
                raise ConfigError('winch_commands.winch', name, 'one of the winches ' + (', '.join(specs) or '(none)'))
            if not isinstance(cmd, WinchCommand):
                raise ConfigError('winch_commands.command', cmd, 'a WinchCommand')


@dataclass(frozen=True)
class StringReading:
    """One string at one instant: anchor-to-load distance, its rate, tension, taut flag, and the
    largest tension since the previous snapshot (including this instant and every jump between)."""

    name: str
    length_m: float
    rate_mps: float
    tension_n: float
    taut: bool
    peak_tension_n: float = 0.0


@dataclass(frozen=True)
class WinchReading:
    """One winch at one instant: paid-out length (m), line speed (m/s, payout positive; the speed
    from this instant on), the tension of the line on it (N: the sum over its strings) and whether
    its brake is on."""

    name: str
    paid_out_m: float
    line_speed_mps: float
    line_tension_n: float
    braked: bool


@dataclass(frozen=True)
class PointReading:
    """A free point of a rigging network at one instant (support frame, SI): the load, a hook..."""

    name: str
    position_m: Vec3
    velocity_mps: Vec3


@dataclass(frozen=True)
class Snapshot:
    """The load and its strings at ``t_s``, and the events since the previous snapshot; for a
    rigging network (``physics/network.py``) also every free point, the load first."""

    t_s: float
    position_m: Vec3
    velocity_mps: Vec3
    strings: tuple[StringReading, ...]
    mode: Mode
    events: tuple[Event, ...] = ()
    winches: tuple[WinchReading, ...] = ()
    points: tuple[PointReading, ...] = ()
    #: The water at the load (``motion.water.NodeWaterReading``) when the simulation has water.
    water: Any = None

    @property
    def tensions_n(self) -> dict[str, float]:
        return {s.name: s.tension_n for s in self.strings}

    @property
    def interval_peak_tensions_n(self) -> dict[str, float]:
        """Largest tension of each string since the previous snapshot (N)."""
        return {s.name: s.peak_tension_n for s in self.strings}

    @property
    def speed_mps(self) -> float:
        v = self.velocity_mps
        return math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
