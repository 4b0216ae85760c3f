"""The data the physics core takes and returns: scenario, string models, events, snapshots.

Frozen records only; the integrator lives in ``simulation.py``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum
from typing import TYPE_CHECKING, Any

from ..errors import ConfigError
from .geometry import Geometry, Vec3
from .kinematics import STANDARD_GRAVITY_MPS2
from .winch import LIMIT, STOP, WinchCommand, WinchSpec

if TYPE_CHECKING:  # body.py imports forces.py, which imports this module
    from .body import BodySpec

#: A unit quaternion, scalar first (w, x, y, z).
Quat = tuple[float, float, float, float]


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
    #: An impact's kinetic energy of the whole system just before and just after, in the metric of its
    #: dynamics (a network's 1/2 u^T (M + A) u: hook, points, body, the water's added mass); None where
    #: the event does not carry it.  A network's load can speed up in an impact that loses energy.
    kinetic_energy_before_j: float | None = None
    kinetic_energy_after_j: float | None = None

    def as_dict(self) -> dict[str, object]:
        out: dict[str, object] = {'t_s': self.t_s, 'kind': self.kind.value, 'string': self.string,
                                  'load_speed_before_mps': self.load_speed_before_mps,
                                  'load_speed_after_mps': self.load_speed_after_mps}
        if self.winch is not None:
            out['winch'] = self.winch
        if self.kinetic_energy_before_j is not None:
            out['kinetic_energy_before_j'] = self.kinetic_energy_before_j
        if self.kinetic_energy_after_j is not None:
            out['kinetic_energy_after_j'] = self.kinetic_energy_after_j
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
    #: A rigid-body load (``body.BodySpec``): the load is that body, its strings end on its lifting
    #: points (``StringSpec.lifting_point``); ``initial_position_m`` is then its CoG and ``mass_kg``
    #: its mass.  None: a point load.
    body: BodySpec | None = None
    #: The body's initial attitude, body axes -> support axes (w, x, y, z; normalised); None: the rest
    #: attitude of ``statics.body_rest``.
    initial_orientation_wxyz: Quat | None = None
    #: The body's initial angular velocity relative to the support frame, support axes (rad/s).
    initial_angular_velocity_rps: Vec3 = (0.0, 0.0, 0.0)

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
        self._check_body()

    def _check_body(self) -> None:
        """A body load: the body's mass, every string's end on the load at a lifting point of the
        body, a finite attitude and spin; a point load: no lifting point, attitude or spin."""
        from .body import BodySpec
        body = self.body
        w = self.initial_angular_velocity_rps
        if len(w) != 3 or not all(isinstance(c, (int, float)) and math.isfinite(c) for c in w):
            raise ConfigError('initial.angular_velocity_rps', w, 'three finite components in rad/s')
        if body is None:
            self._check_point_load()
            return
        if not isinstance(body, BodySpec):
            raise ConfigError('load.body', body, 'a body.BodySpec')
        if abs(self.mass_kg - body.mass_kg) > 1e-12 * body.mass_kg:
            raise ConfigError('mass_kg', self.mass_kg, f"the body's mass {body.mass_kg} kg")
        self._check_lifting_points(body.names)
        q = self.initial_orientation_wxyz
        if q is not None and (len(q) != 4 or not all(isinstance(c, (int, float)) and math.isfinite(c) for c in q)
                              or not sum(c * c for c in q) > 0.0):
            raise ConfigError('initial.orientation_wxyz', q, 'four finite components (w, x, y, z), not all zero')

    def _check_point_load(self) -> None:
        for s in self.geometry.strings:
            if s.lifting_point is not None:
                raise ConfigError(f'geometry.strings.{s.name}.lifting_point', s.lifting_point,
                                  'no lifting point (the load is a point; lifting points need load.body)')
        if self.initial_orientation_wxyz is not None or any(c != 0.0 for c in self.initial_angular_velocity_rps):
            raise ConfigError('initial.orientation_wxyz', self.initial_orientation_wxyz,
                              'no attitude or angular velocity for a point load (they need load.body)')

    def _check_lifting_points(self, names: tuple[str, ...]) -> None:
        from .geometry import LOAD
        known = ', '.join(names) or '(the body has none)'
        for s in self.geometry.strings:
            lp = s.lifting_point
            on_load = LOAD in (s.from_point, s.to_point)
            if on_load and lp not in names:
                raise ConfigError(f'geometry.strings.{s.name}.lifting_point', lp,
                                  f"one of the body's lifting points {known}")
            if not on_load and lp is not None:
                raise ConfigError(f'geometry.strings.{s.name}.lifting_point', lp,
                                  'no lifting point (the string does not end on the load)')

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
class BodyReading:
    """A rigid-body load at one instant (support frame, SI): its CoG's position and velocity
    (relative to the support frame), its attitude (body axes -> support axes, unit quaternion w, x,
    y, z) and its angular velocity relative to the support frame in support axes (rad/s)."""

    name: str
    position_m: Vec3
    orientation_wxyz: Quat
    velocity_mps: Vec3
    angular_velocity_rps: Vec3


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
    #: The rigid-body loads (``Scenario.body``): the load's body; position_m / velocity_mps are its CoG's.
    bodies: tuple[BodyReading, ...] = ()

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
