"""The water at the load: the same sea that moves the vessel, as elevation and particle kinematics.

A :class:`Sea` holds the components of a sea (frequency, amplitude, phase, direction) and
evaluates linear Airy kinematics with depth decay at any point and time through the one compiled
function :func:`multistring_sim.physics.hydro.water_state` (its module doc has the equations,
the frame and the stretching).  It is built from the very objects the vessel's motion is built
from -- never from a copy of their random draws:

* an irregular sea: :func:`sea_from_irregular` takes the
  :class:`~multistring_sim.motion.irregular.IrregularSea`'s own
  :class:`~multistring_sim.motion.spectrum.WaveRealisation` (frequencies, amplitudes, phases,
  directions), whose elevation at the origin is the one the RAOs are referred to;
* a regular wave through the RAOs (``support.wave``): :func:`regular_sea`, one component
  ``a cos(w t + eps)`` at the MRP travelling to ``heading_deg``, as
  :func:`~multistring_sim.motion.waves.regular_wave_through_rao` reads it;
* a scenario's ``support:`` mapping: :func:`sea_for_support` builds the vessel's motion with the
  same builder the scenario uses and takes the sea from it (regular or irregular).

Frame: the vessel's seakeeping frame (origin at the MRP's mean position, x forward, y left, z up),
so the wave that heaves the vessel is the wave at the load; the still-water level is
``mrp_above_swl_m`` below the MRP.  :func:`load_in_seakeeping_frame` turns a load position and
velocity in the support frame into that frame (the compiled
:func:`~multistring_sim.physics.hydro.support_to_earth`); :func:`hydro_reading` gives the water at
the load and the force on it as a record.

Scenario keys (a ``water:`` mapping, :func:`water_options_from_spec`):

``depth_m``
    water depth, m, > 0; omitted: deep water;
``mrp_above_swl_m``
    height of the vessel's motion reference point above the still-water level, m (default 0);
``stretching``
    ``wheeler`` (default) or ``none``: the kinematics above the still-water level
    (:mod:`multistring_sim.physics.hydro`).

The load's shape for the water (a ``load_shape:`` mapping, :func:`load_shape_from_spec`):
``kind`` (box | vertical_cylinder | sphere), ``length_m``, ``width_m``, ``radius_m``,
``height_m``, ``bottom_below_ref_m``, ``added_mass_kg``, ``lateral_added_mass_kg``,
``cd_vertical``, ``cd_horizontal``, ``law``, ``added_mass_table``, ``slam_on_exit``, ``density_kgpm3`` -- the fields
of :class:`~multistring_sim.physics.hydro.LoadShape`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigError
from ..physics.hydro import (
    HYDRO_OUT_SIZE,
    NODE_READING_SIZE,
    S_BOTTOM,
    S_G,
    S_RHO,
    STRETCH_NONE,
    STRETCH_WHEELER,
    WATER_HEADER,
    WATER_PER,
    WATER_STATE_SIZE,
    LoadShape,
    hydro_at,
    node_params,
    node_reading,
    support_to_earth,
    water_state,
    wavenumber,
)
from ..physics.jit import plain
from ..physics.kinematics import MOTION_LINEAR, MOTION_VESSEL, Steadiness, compiled_motion, steadiness_of
from ..physics.statics import WaterLoad
from ._spec import Spec
from .irregular import IrregularSea, irregular_sea_from_spec
from .spectrum import WaveRealisation
from .vessel import HarmonicVesselMotion

Vec3 = tuple[float, float, float]
STRETCHINGS: dict[str, int] = {'wheeler': STRETCH_WHEELER, 'none': STRETCH_NONE}
_wavenumber_py = plain(wavenumber)


@dataclass(frozen=True)
class WaterState:
    """The water at one point and instant (seakeeping frame, SI)."""

    elevation_m: float               # eta, above still water, at the point's (x, y)
    elevation_rate_mps: float        # d eta / dt
    slope: tuple[float, float]       # d eta / dx, d eta / dy
    velocity_mps: Vec3               # particle velocity (u, v, w)
    accel_mps2: Vec3                 # local particle acceleration (du/dt, dv/dt, dw/dt)


@dataclass(frozen=True, eq=False)
class Sea:
    """Linear waves: component j has amplitude ``amplitude_m[j]``, frequency ``omega_rps[j]``,
    phase ``phase_rad[j]`` and travels to ``direction_rad[j]`` (from x towards y); the elevation at
    the origin is ``sum a_j cos(w_j t + eps_j)``.  ``depth_m`` inf is deep water;
    ``swl_z_m`` is the still-water level's z in the frame."""

    omega_rps: np.ndarray
    amplitude_m: np.ndarray
    phase_rad: np.ndarray
    direction_rad: np.ndarray
    depth_m: float = math.inf
    gravity_mps2: float = 9.81
    swl_z_m: float = 0.0
    stretching: str = 'wheeler'
    wavenumber_rpm: np.ndarray = field(init=False, repr=False)
    _params: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        w = np.asarray(self.omega_rps, dtype=float).reshape(-1)
        arrays = [np.asarray(getattr(self, n), dtype=float).reshape(-1)
                  for n in ('amplitude_m', 'phase_rad', 'direction_rad')]
        if any(a.size != w.size for a in arrays):
            raise ConfigError('water.components', [a.size for a in (w, *arrays)],
                              'as many amplitudes, phases and directions as frequencies')
        if not (np.all(np.isfinite(w)) and np.all(w > 0.0) and all(np.all(np.isfinite(a)) for a in arrays)
                and np.all(arrays[0] >= 0.0)):
            raise ConfigError('water.components', 'non-finite or negative values',
                              'frequencies > 0, amplitudes >= 0, finite phases and directions')
        if not (self.depth_m > 0.0) or math.isnan(self.depth_m):
            raise ConfigError('water.depth_m', self.depth_m, 'a depth > 0 in m (inf: deep water)')
        if not (math.isfinite(self.gravity_mps2) and self.gravity_mps2 > 0.0):
            raise ConfigError('gravity_mps2', self.gravity_mps2, 'a finite number > 0')
        if not math.isfinite(self.swl_z_m):
            raise ConfigError('water.mrp_above_swl_m', -self.swl_z_m, 'a finite height in m')
        if self.stretching not in STRETCHINGS:
            raise ConfigError('water.stretching', self.stretching, f'one of {", ".join(STRETCHINGS)}')
        k = np.array([_wavenumber_py(float(om), float(self.depth_m), float(self.gravity_mps2)) for om in w])
        m = w.size
        p = np.empty(WATER_HEADER + WATER_PER * m)
        p[0] = m
        p[1] = self.depth_m
        p[2] = self.gravity_mps2
        p[3] = self.swl_z_m
        p[4] = STRETCHINGS[self.stretching]
        p[5] = float(w.max()) if m else 0.0
        per = p[WATER_HEADER:].reshape(m, WATER_PER)
        per[:, 0] = w
        per[:, 1] = k
        per[:, 2] = arrays[0]
        per[:, 3] = arrays[1]
        per[:, 4] = np.cos(arrays[2])
        per[:, 5] = np.sin(arrays[2])
        q = np.exp(-2.0 * k * self.depth_m) if math.isfinite(self.depth_m) else np.zeros(m)
        per[:, 6] = q
        per[:, 7] = 1.0 / -np.expm1(-2.0 * k * self.depth_m) if math.isfinite(self.depth_m) else np.ones(m)
        for name, arr in (('omega_rps', w), ('amplitude_m', arrays[0]), ('phase_rad', arrays[1]),
                          ('direction_rad', arrays[2]), ('wavenumber_rpm', k), ('_params', p)):
            object.__setattr__(self, name, arr)

    @property
    def params(self) -> np.ndarray:
        """The compiled form (:func:`~multistring_sim.physics.hydro.water_state`'s ``params``)."""
        return self._params

    def values(self, x_m: float, y_m: float, z_m: float, t_s: float) -> np.ndarray:
        """:func:`~multistring_sim.physics.hydro.water_state`'s 10 numbers at (x, y, z), t."""
        out = np.empty(WATER_STATE_SIZE)
        water_state(self._params, float(x_m), float(y_m), float(z_m), float(t_s), out)
        return out

    def state(self, x_m: float, y_m: float, z_m: float, t_s: float) -> WaterState:
        o = self.values(x_m, y_m, z_m, t_s).tolist()
        return WaterState(o[0], o[1], (o[2], o[3]), (o[4], o[5], o[6]), (o[7], o[8], o[9]))

    def elevation_m(self, x_m: float, y_m: float, t_s: float) -> float:
        return float(self.values(x_m, y_m, self.swl_z_m, t_s)[0])


def _options(depth_m: float | None, mrp_above_swl_m: float, stretching: str,
             gravity_mps2: float) -> dict[str, object]:
    return {'depth_m': math.inf if depth_m is None else float(depth_m), 'swl_z_m': -float(mrp_above_swl_m),
            'stretching': stretching, 'gravity_mps2': gravity_mps2}


def sea_from_realisation(real: WaveRealisation, *, depth_m: float | None = None, mrp_above_swl_m: float = 0.0,
                         stretching: str = 'wheeler', gravity_mps2: float = 9.81) -> Sea:
    """The sea of one realisation: its own arrays (no copy of its random draws)."""
    return Sea(real.omega_rps, real.amplitude_m, real.phase_rad, real.direction_rad,
               **_options(depth_m, mrp_above_swl_m, stretching, gravity_mps2))  # type: ignore[arg-type]


def sea_from_irregular(sea: IrregularSea, *, depth_m: float | None = None, mrp_above_swl_m: float = 0.0,
                       stretching: str = 'wheeler') -> Sea:
    """The water of the irregular sea that moves the vessel (the same realisation, the vessel's g)."""
    return sea_from_realisation(sea.realisation, depth_m=depth_m, mrp_above_swl_m=mrp_above_swl_m,
                                stretching=stretching, gravity_mps2=sea.motion.gravity_mps2)


def regular_sea(amplitude_m: float, period_s: float, heading_deg: float = 180.0, phase_rad: float = 0.0, *,
                depth_m: float | None = None, mrp_above_swl_m: float = 0.0, stretching: str = 'wheeler',
                gravity_mps2: float = 9.81) -> Sea:
    """One regular wave, eta = a cos(2 pi t / T + phase) at the MRP, travelling to heading_deg --
    the wave :func:`~multistring_sim.motion.waves.regular_wave_through_rao` moves the vessel with."""
    if not (math.isfinite(period_s) and period_s > 0.0):
        raise ConfigError('support.wave.period_s', period_s, 'a finite period > 0 in s')
    return Sea(np.array([2.0 * math.pi / period_s]), np.array([amplitude_m]), np.array([phase_rad]),
               np.array([math.radians(heading_deg)]),
               **_options(depth_m, mrp_above_swl_m, stretching, gravity_mps2))  # type: ignore[arg-type]


def water_options_from_spec(data: object, prefix: str = 'water') -> dict[str, object]:
    """The ``water:`` mapping's keys (module doc) as keyword arguments of the builders here."""
    spec = Spec(data, prefix)
    spec.check_keys(('depth_m', 'mrp_above_swl_m', 'stretching'))
    return {'depth_m': spec.optional_number('depth_m', lo=0.0, lo_open=True, unit='m'),
            'mrp_above_swl_m': spec.number('mrp_above_swl_m', 0.0, unit='m'),
            'stretching': spec.choice('stretching', tuple(STRETCHINGS), 'wheeler')}


def sea_for_support(support: Mapping[str, object], gravity_mps2: float = 9.81,
                    water: object = None) -> tuple[Sea, HarmonicVesselMotion]:
    """The sea and the vessel motion of a scenario's ``support:`` mapping (``regular_wave`` with
    ``wave``, or ``irregular_sea``), the motion built by the scenario's own builder."""
    spec = Spec(support, 'support')
    opts = water_options_from_spec(water)
    profile = support.get('profile')
    if profile == 'irregular_sea':
        isea = irregular_sea_from_spec(spec, gravity_mps2)
        return sea_from_irregular(isea, **opts), isea.motion  # type: ignore[arg-type]
    if profile == 'regular_wave' and spec.has('wave'):
        from .waves import regular_wave_from_spec
        motion = regular_wave_from_spec(spec, gravity_mps2)
        wave = spec.sub('wave')
        sea = regular_sea(wave.number('amplitude_m', lo=0.0, unit='m'), wave.number('period_s', lo=0.0,
                                                                                   lo_open=True, unit='s'),
                          wave.number('heading_deg', 180.0, unit='deg'),
                          math.radians(wave.number('phase_deg', 0.0, unit='deg')),
                          gravity_mps2=gravity_mps2, **opts)  # type: ignore[arg-type]
        return sea, motion
    raise ConfigError('support.profile', profile,
                      'irregular_sea, or regular_wave with support.wave (a sea through the RAOs): the other '
                      'profiles move the support without a sea')


def load_shape_from_spec(data: object, prefix: str = 'load_shape', gravity_mps2: float = 9.81) -> LoadShape:
    """A :class:`~multistring_sim.physics.hydro.LoadShape` from a ``load_shape:`` mapping."""
    spec = Spec(data, prefix)
    names = ('length_m', 'width_m', 'radius_m', 'height_m', 'bottom_below_ref_m', 'added_mass_kg',
             'lateral_added_mass_kg', 'cd_vertical', 'cd_horizontal')
    spec.check_keys(('kind', 'law', 'added_mass_table', 'density_kgpm3', 'slam_on_exit', *names))
    kw: dict[str, object] = {n: spec.optional_number(n) for n in names}
    table = spec.data.get('added_mass_table', ())
    if not isinstance(table, (list, tuple)):
        raise ConfigError(spec.key('added_mass_table'), table, 'a list of [h_m, A33_kg] rows')
    return LoadShape(spec.choice('kind', ('box', 'vertical_cylinder', 'sphere')),
                     law=spec.data.get('law'),  # type: ignore[arg-type]
                     added_mass_table=tuple(tuple(r) for r in table),  # type: ignore[misc]
                     slam_on_exit=spec.data.get('slam_on_exit', True),  # type: ignore[arg-type]
                     rho_kgpm3=spec.number('density_kgpm3', 1025.0, lo=0.0, lo_open=True, unit='kg/m^3'),
                     g_mps2=gravity_mps2, key=prefix, **kw)  # type: ignore[arg-type]


@dataclass(frozen=True)
class HydroReading:
    """The water at the load and its force at one instant (seakeeping frame, SI): what a report
    or a topic carries (the surface at the load, the submerged fraction, the force)."""

    water: WaterState                # at the submerged part's centroid (the bottom in the air)
    surface_z_m: float               # the local surface's z in the frame (still water + eta)
    submergence_m: float             # h, the bottom's depth under the local surface (< 0: in the air)
    submerged_fraction: float        # V(h) / V
    force_n: Vec3                    # explicit force (buoyancy, Froude-Krylov, added mass on the water's
    #                                  acceleration, slamming, drag); the added mass is apart
    added_mass_kg: Vec3              # A11, A22, A33
    slamming_n: float
    buoyancy_n: float
    drag_n: Vec3


def hydro_reading(shape: LoadShape, sea: Sea, t_s: float, position_m: Vec3, velocity_mps: Vec3) -> HydroReading:
    """The compiled :func:`~multistring_sim.physics.hydro.hydro_at` for a load whose reference point
    is at ``position_m`` moving at ``velocity_mps`` (seakeeping frame) at ``t_s``."""
    wat = np.empty(WATER_STATE_SIZE)
    out = np.empty(HYDRO_OUT_SIZE)
    hydro_at(shape.params, sea.params, float(t_s), np.asarray(position_m, dtype=float),
             np.asarray(velocity_mps, dtype=float), wat, out)
    w = wat.tolist()
    o = out.tolist()
    return HydroReading(WaterState(w[0], w[1], (w[2], w[3]), (w[4], w[5], w[6]), (w[7], w[8], w[9])),
                        sea.swl_z_m + w[0], o[7], o[6] / shape.volume_m3, (o[0], o[1], o[2]),
                        (o[3], o[4], o[5]), o[9], o[10], (o[14], o[15], o[11]))


def load_in_seakeeping_frame(motion: HarmonicVesselMotion, t_s: float, position_m: Vec3,
                             velocity_mps: Vec3) -> tuple[Vec3, Vec3, np.ndarray]:
    """A load at ``position_m`` moving at ``velocity_mps`` in the support frame of ``motion`` at
    ``t_s``: (position, velocity) in the seakeeping frame and R (3 x 3, support -> level axes)."""
    out = np.empty(15)
    _, params = motion.compiled(t_s, t_s)
    support_to_earth(params, float(t_s), np.asarray(position_m, dtype=float), np.asarray(velocity_mps, dtype=float),
                     out)
    o = out.tolist()
    return (o[0], o[1], o[2]), (o[3], o[4], o[5]), out[6:15].reshape(3, 3).copy()


# ---------------------------------------------------------------------------------------------
# the load node's water (kernel_api.md section 2): what the simulation carries

@dataclass(frozen=True)
class NodeWaterReading:
    """The water at the load node at one instant, as a snapshot reports it (SI; :func:`~multistring_sim.
    physics.hydro.node_reading`): the surface, the submergence and the force in the support frame."""

    elevation_m: float               # eta: the surface above still water at the load's horizontal position
    submergence_m: float             # h: the bottom's depth under the local surface (< 0: in the air)
    submerged_fraction: float        # V(h) / V, 0 .. 1
    force_n: Vec3                    # the explicit hydrodynamic force, support frame (buoyancy, Froude-Krylov,
    #                                  added mass on the water's acceleration, slamming, drag)
    added_mass_kg: Vec3              # A11, A22, A33 (level axes)
    slamming_n: float                # vertical (level axes)
    buoyancy_n: float                # vertical (level axes)
    drag_n: Vec3                     # support frame
    surface_point_m: Vec3            # the surface above (below) the load's reference point, support frame
    surface_normal: Vec3             # the surface's unit normal there, support frame

    def as_dict(self) -> dict[str, object]:
        return {name: getattr(self, name) for name in self.__dataclass_fields__}


@dataclass(frozen=True, eq=False)
class NodeWater:
    """The water of a load node: the sea, the load's shape and their compiled form ``params``
    (``hp`` of :func:`~multistring_sim.physics.hydro.node_force`, :func:`~multistring_sim.physics.
    hydro.node_guards`, :func:`~multistring_sim.physics.hydro.node_reading`), for a support motion
    whose frame the compiled code knows (a vessel, or a fixed level support: :func:`node_water`)."""

    sea: Sea
    shape: LoadShape
    params: np.ndarray
    guard_count: int

    def reading(self, t_s: float, kind: int, mparams: np.ndarray, position_m: Vec3 | np.ndarray,
                velocity_mps: Vec3 | np.ndarray) -> NodeWaterReading:
        """The water at a load node at ``position_m`` moving at ``velocity_mps`` (support frame) at
        ``t_s``, the support motion's compiled form (``kind``, ``mparams``)."""
        out = np.empty(NODE_READING_SIZE)
        node_reading(self.params, int(kind), mparams, float(t_s), np.asarray(position_m, dtype=float),
                     np.asarray(velocity_mps, dtype=float), out)
        o = out.tolist()
        return NodeWaterReading(o[0], o[1], o[2], (o[3], o[4], o[5]), (o[6], o[7], o[8]), o[9], o[10],
                                (o[11], o[12], o[13]), (o[14], o[15], o[16]), (o[17], o[18], o[19]))

    def reading_for(self, motion: object, t_s: float, position_m: Vec3 | np.ndarray,
                    velocity_mps: Vec3 | np.ndarray) -> NodeWaterReading:
        """:meth:`reading` with the compiled form ``motion`` gives at ``t_s``."""
        kind, mparams = _node_motion(motion, t_s)
        return self.reading(t_s, kind, mparams, position_m, velocity_mps)

    def still_buoyancy_n(self, motion: object, position_m: Vec3 | Sequence[float]) -> float:
        """The buoyancy (N) of the load with its reference point at ``position_m`` (support frame) in still
        water, the support at rest: a vessel at its mean position (the support's origin at its lever arm
        from the MRP, level), a fixed support where it is -- the static reference of the margin
        (:class:`~multistring_sim.physics.statics.WaterLoad`)."""
        kind, mparams = _node_motion(motion, 0.0)
        z = float(position_m[2]) + (float(mparams[3]) if kind == MOTION_VESSEL else 0.0)
        p = self.shape.params
        h = self.sea.swl_z_m - (z - float(p[S_BOTTOM]))
        return float(p[S_RHO] * p[S_G]) * self.shape.submerged_volume_m3(h)

    def water_load(self, motion: object, reading: NodeWaterReading,
                   rest_point_m: Vec3 | Sequence[float]) -> WaterLoad:
        """The margin's water (:class:`~multistring_sim.physics.statics.WaterLoad`): a snapshot's water
        ``reading`` and the still-water buoyancy at the rest point (:meth:`still_buoyancy_n`)."""
        return WaterLoad.of_reading(reading, self.still_buoyancy_n(motion, rest_point_m))


def _node_motion(motion: object, t_s: float) -> tuple[int, np.ndarray]:
    """The compiled form of a motion the node water supports, or ConfigError naming it."""
    form = compiled_motion(motion, t_s, t_s)
    if form is not None and form[0] == MOTION_VESSEL:
        return form
    if form is not None and form[0] == MOTION_LINEAR and steadiness_of(motion) == Steadiness.AT_REST_LEVEL:
        return form
    raise ConfigError('support.profile', type(motion).__name__,
                      'a vessel motion (regular_wave with wave, irregular_sea) or a fixed level support, with '
                      'water: the other motions give the support\'s acceleration, not where it is above the '
                      'water')


def node_water(sea: Sea, shape: LoadShape, motion: object) -> NodeWater:
    """The load node's water for ``sea`` and ``shape`` on ``motion``: a vessel (the sea must be
    the vessel's, as :func:`sea_for_support` gives them) or a fixed level support (its origin at
    the frame's origin, the still water ``mrp_above_swl_m`` below it).  The sea's, the shape's
    and the motion's gravity must agree."""
    kind, mparams = _node_motion(motion, 0.0)
    g = float(mparams[4]) if kind == MOTION_VESSEL else -float(mparams[12])
    for key, value in (('water.gravity_mps2', sea.gravity_mps2), ('load_shape.g_mps2', shape.g_mps2)):
        if value != g:
            raise ConfigError(key, value, f'the support motion\'s gravity {g} m/s^2')
    hp = node_params(shape.params, sea.params)
    return NodeWater(sea, shape, hp, int(hp[1]))


def node_water_from_spec(support: Mapping[str, object], water: object, load_shape: object, motion: object,
                         gravity_mps2: float = 9.81) -> NodeWater:
    """The node water of a scenario's ``support:``, ``water:`` and ``load_shape:`` mappings (the
    one call the schema makes): a fixed support (``profile: fixed``) over calm water, or the sea
    of a vessel's ``regular_wave`` (with ``wave``) / ``irregular_sea``, built by the scenario's own
    builder and checked to be the one ``motion`` moves with (the same compiled form, bit for bit)."""
    shape = load_shape_from_spec(load_shape, gravity_mps2=gravity_mps2)
    if support.get('profile', 'fixed') == 'fixed':
        opts = water_options_from_spec(water)
        sea = Sea(np.empty(0), np.empty(0), np.empty(0), np.empty(0),
                  **_options(opts['depth_m'], opts['mrp_above_swl_m'], opts['stretching'],  # type: ignore[arg-type]
                             gravity_mps2))
        return node_water(sea, shape, motion)
    sea, own = sea_for_support(support, gravity_mps2, water)
    given = compiled_motion(motion, 0.0, 0.0)
    mine = own.compiled(0.0, 0.0)
    if given is None or given[0] != mine[0] or not np.array_equal(given[1], mine[1]):
        raise ConfigError('support', dict(support), 'the motion the water is built from (the scenario\'s own '
                          'support motion): the sea would not be the one that moves the vessel')
    return node_water(sea, shape, motion)
