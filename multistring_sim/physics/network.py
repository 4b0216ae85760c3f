"""The rigging network: free points with mass joined by unilateral strings (issue 13, item 1).

Nodes.  Anchors are fixed in the support frame; the *free nodes* are the load (node 0) and the
intermediate points of the geometry (``Geometry.points``: a hook, a latch; node 1, 2, ...), each a
point mass m_p with position x_p and velocity v_p in the support frame.  The state is
``y = [x_0, ..., x_P, v_0, ..., v_P]`` (3 (P + 1) each).  String i joins its upper end a_i (an
anchor, or a free node) to its lower end b_i (a free node); ``d_i = x_b - x_a``, ``r_i = |d_i|``,
``n_i = d_i / r_i``, relative velocity ``w_i = v_b - v_a``.

Free flight.  Every free node accelerates as ``f(x_p, v_p)`` (the support frame's apparent
acceleration, ``SupportState.apparent_accel_mps2``: gravity, frame acceleration, Euler, Coriolis,
centrifugal) plus its strings' forces / m_p.  A string pulls its ends together: ``-T_i n_i`` on
b_i, ``+T_i n_i`` on a free a_i.

Jacobian.  String i's rate is ``dr_i/dt = J_i u`` with ``u`` the free nodes' velocities and
``J_i = [..., -n_i (at a_i), ..., +n_i (at b_i), ...]``; the mass matrix is ``M = diag(m_p I3)``.

Rigid strings.  Over the taut set the tensions solve the LCP of ``lcp.py`` with
``G = J M^-1 J^T`` and ``b_i = n_i . (f_b - f_a) + (|w_i|^2 - (n_i . w_i)^2) / r_i - L''_i`` (the
constraint ``phi_i = r_i - L_i(t)``: ``d2phi/dt2 = n . (a_b - a_a) + (|w|^2 - (n . w)^2)/r - L''``),
i.e. ``T >= 0, G T - b >= 0, T . (G T - b) = 0``, minimum-norm where redundant (parallel slings
sharing a load).  For one free node and anchored strings ``G = (n_i . n_j) / m``: the point load's
problem of ``forces.py`` divided by m.  Between events the taut set's minimum-norm solve of
``G T = b`` is integrated (as ``forces.accel_into`` does); its sign is the taut guard.

Impacts.  A string at full length whose ends separate (``n . w - L' > 0``) takes an impulse: over
the strings then at full length ``P >= 0, u = G P - c - r c^+ >= 0, P . u = 0``, ``c_i = n_i . w_i
- L'_i`` (the approach speed), ``u^+ = u^- - M^-1 J^T P``: Newton's restitution r per string, as
``impacts.py`` for the point load.  A rebound slower than ``chatter_speed_mps`` is plastic.

Elastic strings ``T = max(0, k e + c de/dt)``, ``e = r - L``, ``k = EA / L``, ``c = 2 zeta sqrt(k m_b)``
(m_b: the lower end's mass).  A string pulls once stretched, or at its length with its ends separating or
pulled apart, or -- at its length, its ends not moving apart -- where the rigid contact problem over those
strings gives it a positive tension (a network started unstretched at its rigid rest: a sling's gap there
opens only at the fourth order in time, and its guard would start on its surface).

Integration.  The compiled segment loop of ``kernel.py`` over the network's model
(``net_model.py``: the packed node table and string rows, the compiled right-hand side, guards,
tensions and peaks -- the same DOP853, crossing detector and locator as the point load's), when
numba compiles and the support motion has a compiled form (``stepper='auto'``; ``'kernel'``
insists on it where the motion has one, ``'scipy'`` takes the plain-numpy path below); else
scipy's DOP853 with dense output and the guards of each mode (gap of a slack string, tension of a
taut one) through the one crossing detector and locator of ``events.py``.  Events are handled at
the instant in Python on either path (impacts, then the force LCP for the taut set).

Zeno limits (the point load's of ``impacts.py``, the same pure functions, in the generalised
velocities u with the mass metric M: 1/m_p I3 per node, a body's I in its block).  A chain's speed is
``impacts.metric_speed_mps``: sqrt(u^T M u / m), m every free node's mass -- the speed at which the
whole mass carries u's kinetic energy (a point load's |v|; a body at rest turning carries its spin in
it).  After each impact of a chain (the previous impact's time and speed kept): a string caught other
than the one before it, with that one still within 1e-6 m of its full length -- the strings catching
in turn, across a body's lever arms too -- is the crease limit when the part of u across the strings
at full length and that one (``impacts.crease_limit``: the M-orthogonal projection onto the span of
M^-1 J^T of their rows) is slower than ``zeno_speed_mps``: it is removed, one plastic bilateral
impulse on them together, the rest of u kept (for a point that is ``impacts.across_crease``);
otherwise an impact that lost speed to below ``zeno_speed_mps`` is the accumulation limit
(``impacts.accumulation_limit``): the rest of the geometric series summed, the time moved to the
chain's accumulation point (not past the smooth stretch's end) and the nodes put at rest on the
strings at full length (u = 0, then J u = L' there), a REST event.  A taut set on which the nodes
come to rest (metric speed <= 1e-12 m/s) emits REST once until they move.  A rigid string left slack
on its full length within its guard's floor is put two floors (~1e-13 m) short of it, so that the
detector does not retry ever shorter steps on a string grazing its sphere.  Work bounds (each a
``SimulationError`` naming it and the strings involved, never a hang): ``max_events_per_instant``
passes at one instant, as many segments in a row without progress, 40 nested located retries,
``max_events_base + max_events_per_s (t1 - t0)`` events and ``max_steps_base + max_steps_per_s
(t1 - t0)`` integrator steps per ``advance_to``.

The packing (docs/DESIGN.md, "Rigging network"): each free node owns a block of generalised
velocities (3 for a point); a string's end is (node, lifting point) and contributes its Jacobian
block; a rigid body (issue 14, ``body.py``) is one more kind of node with 6 velocities whose
string rows are ``body.string_row`` -- G, b and the impulses are written in terms of those blocks.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from scipy.integrate import DOP853

from ..errors import ConfigError, SimulationError
from . import impacts, jit, kernel, net_model, statics
from . import winch as winches
from .body import body_rhs, kinetic_energy, rotation_matrix, support_row
from .events import CrossingDetector, first_event
from .forces import LAW_ELASTIC, LAW_ELASTIC_WOUND, LAW_RIGID, Guard, GuardFn
from .geometry import LOAD, Geometry, Vec3
from .hydro import node_energy_j, node_free, node_guards, piece_of_sides, set_node_piece
from .kinematics import SupportMotion, compiled_motion
from .lcp import solve_lcp_min_norm
from .model import (
    BodyReading,
    ElasticStrings,
    Event,
    EventKind,
    Mode,
    PointReading,
    RigidStrings,
    Scenario,
    Snapshot,
    StringReading,
    WinchReading,
)
from .simulation import (  # the point-load core's tolerances, one definition; its settings (the guard interval)
    REST_SPEED_MPS,
    SPEED_TOL_MPS,
    TAUT_TOL_M,
    IntegratorSettings,
)

#: Who steps a smooth segment (``NetworkSimulation(stepper=...)``), as ``IntegratorSettings.stepper``.
STEPPERS = ('auto', 'kernel', 'scipy')
#: The gravity scale of the rigid taut guards' floor (m/s^2).
_G_FLOOR_MPS2 = 9.81
#: A string caught in a chain of impacts and still this close to its full length (m) is one of the
#: chain's strings for the crease limit (the point load's bound, ``Simulation._impact``).
_CHAIN_GAP_M = 1e-6
#: Located retries of one segment (each a shorter largest step) before the guard is declared unresolvable.
_MAX_RETRIES = 40


@dataclass(frozen=True)
class NetworkState:
    """One instant of a network simulation's hybrid state (``checkpoint`` / ``restart_from``)."""

    t_s: float
    positions_m: tuple[Vec3, ...]       # every free node, the load first
    velocities_mps: tuple[Vec3, ...]
    taut: tuple[int, ...]
    winch_drives: tuple[tuple[str, winches.DriveState], ...] = ()
    #: A body load's attitude and spin: q (w, x, y, z) then omega (body axes, relative to the support
    #: frame, rad/s) -- the state as integrated, for an exact restart; () for a point load.
    body_q_omega: tuple[float, ...] = ()
    #: The chain of impacts in progress (the Zeno limits'): (t_s of its last impact, speed after it in the
    #: mass metric, the last string caught, the strings caught...); () between chains.
    chain: tuple[float, ...] = ()
    #: At rest on the taut set (its REST event emitted).
    at_rest: bool = False
    #: Each water guard's side after its last event (+1 / -1; 0: none yet), for the hybrid mode's piece of the
    #: water's law on the guards' surfaces (``NetworkSimulation._water_sides``); () without water.
    water_sides: tuple[int, ...] = ()


class Network:
    """The network packed for the force laws: free nodes (load first), string ends and laws."""

    def __init__(self, scenario: Scenario) -> None:
        geo: Geometry = scenario.geometry
        self.node_names: tuple[str, ...] = (LOAD, *(p.name for p in geo.points))
        self.masses = np.array([float(scenario.mass_kg), *(float(p.mass_kg) for p in geo.points)])
        index = {name: k for k, name in enumerate(self.node_names)}
        self.names = geo.names
        self.a = np.array([-1 if s.from_point is None else index[s.from_point] for s in geo.strings], dtype=int)
        self.b = np.array([index[s.to_point] for s in geo.strings], dtype=int)
        self.anchors = np.array([s.anchor_m for s in geo.strings], dtype=float)
        self.lengths = np.array([s.rest_length_m for s in geo.strings], dtype=float)
        law = scenario.strings
        self.elastic = isinstance(law, ElasticStrings)
        #: EA and zeta (elastic; 0 for rigid strings): k = EA / L, c = 2 zeta sqrt(k m_b) (m_b: lower end's mass)
        self.ea = float(law.axial_stiffness_n) if isinstance(law, ElasticStrings) else 0.0
        self.zeta = float(law.damping_ratio) if isinstance(law, ElasticStrings) else 0.0
        self.k = self.ea / self.lengths
        self.c = 2.0 * self.zeta * np.sqrt(self.k * self.masses[self.b])
        #: The strings wound on a winch and their winch's name.
        self.wound = tuple(i for i, s in enumerate(geo.strings) if s.winch is not None)
        self.winch_of = {i: str(geo.strings[i].winch) for i in self.wound}
        self.n = len(self.lengths)
        self.nodes = len(self.node_names)
        #: A rigid-body load (the load node is then the body: its CoG, and 3 angular velocities, body
        #: axes, after the nodes' 3 (P + 1) translational ones in u); each string's lifting point at
        #: its upper / lower end (-1: none).
        self._body_rows(scenario)

    def _body_rows(self, scenario: Scenario) -> None:
        """The body's lever arms, each string end's lifting point, the dof count and M^-1."""
        geo = scenario.geometry
        self.body = scenario.body
        lp = [-1 if s.lifting_point is None or self.body is None else self.body.point_index(s.lifting_point)
              for s in geo.strings]
        self.lp_a = np.array([lp[i] if s.from_point == LOAD else -1 for i, s in enumerate(geo.strings)], dtype=int)
        self.lp_b = np.array([lp[i] if s.to_point == LOAD else -1 for i, s in enumerate(geo.strings)], dtype=int)
        self.arms = np.zeros((0, 3)) if self.body is None else np.array(self.body.arms_m, dtype=float)
        self.p3 = 3 * self.nodes
        self.dof = self.p3 + (0 if self.body is None else 3)
        #: M^-1 without water (dof x dof): 1/m_p I3 per node, the body's I^-1 (body axes).
        self.minv = np.diag(np.concatenate([np.repeat(1.0 / self.masses, 3), np.zeros(self.dof - self.p3)]))
        #: M (the mass metric of the Zeno limits' speeds): m_p I3 per node, the body's I (body axes).
        self.mass = np.diag(np.concatenate([np.repeat(self.masses, 3), np.zeros(self.dof - self.p3)]))
        if self.body is not None:
            self.minv[self.p3:, self.p3:] = np.array(self.body.packed[10:19]).reshape(3, 3)
            self.mass[self.p3:, self.p3:] = np.array(self.body.packed[1:10]).reshape(3, 3)
        #: The mass the metric speed is per: every free node's (a body's included), kg.
        self.total_mass_kg = float(self.masses.sum())

    def ends(self, X: np.ndarray, V: np.ndarray, B: np.ndarray | None,
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Every string's upper and lower end: positions and velocities (N, 3 each; support frame).
        B: the body's q | omega (None: a point load); an end on lifting point k is at x + R r_k,
        moving at v + R (omega x r_k)."""
        top = np.where(self.a[:, None] >= 0, X[np.maximum(self.a, 0)], self.anchors)
        vtop = np.where(self.a[:, None] >= 0, V[np.maximum(self.a, 0)], 0.0)
        bot, vbot = X[self.b], V[self.b]
        if B is not None:
            R = rotation_matrix(B[:4])
            for lp, p, v in ((self.lp_a, top, vtop), (self.lp_b, bot, vbot)):
                sel = lp >= 0
                if sel.any():
                    r = self.arms[lp[sel]]
                    p[sel] += r @ R.T
                    v[sel] += np.cross(B[4:7], r) @ R.T
        return top, vtop, bot, vbot

    def geometry(self, X: np.ndarray, V: np.ndarray, B: np.ndarray | None = None,
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Unit vectors n (N, 3), lengths r (N) and relative velocities w (N, 3) of every string."""
        top, vtop, bot, vbot = self.ends(X, V, B)
        d = bot - top
        r = np.sqrt(np.einsum('ij,ij->i', d, d))
        return d / r[:, None], r, vbot - vtop

    def jacobian(self, n: np.ndarray, idx: Sequence[int], B: np.ndarray | None = None) -> np.ndarray:
        """The rows J_i (len(idx) x dof) of the strings idx: +-n_i in its ends' blocks, and at an end
        on lifting point k of the body +-c, c = r_k x R^T n_i in the angular block (body.string_row)."""
        J = np.zeros((len(idx), self.dof))
        R = rotation_matrix(B[:4]) if B is not None else None
        for row, i in enumerate(idx):
            for node, lp, sign in ((self.b[i], self.lp_b[i], 1.0), (self.a[i], self.lp_a[i], -1.0)):
                if node < 0:
                    continue
                J[row, 3 * node:3 * node + 3] += sign * n[i]
                if lp >= 0 and R is not None:
                    J[row, self.p3:] += sign * np.cross(self.arms[lp], R.T @ n[i])
        return J

    def relative_accel(self, idx: Sequence[int], B: np.ndarray | None, A: np.ndarray) -> np.ndarray:
        """a_b - a_a (len(idx), 3) of the strings idx under the generalised accelerations A (the
        nodes' 3 (P + 1), then the body's domega/dt): a lifting point's a + R (domega/dt x r + omega x
        (omega x r)) (body.point_accel)."""
        At = A[:self.p3].reshape(-1, 3)
        R = rotation_matrix(B[:4]) if B is not None else None
        out = np.zeros((len(idx), 3))
        for row, i in enumerate(idx):
            for node, lp, sign in ((self.b[i], self.lp_b[i], 1.0), (self.a[i], self.lp_a[i], -1.0)):
                if node < 0:
                    continue
                e = At[node].copy()
                if lp >= 0 and R is not None and B is not None:
                    r, om = self.arms[lp], B[4:7]
                    e += R @ (np.cross(A[self.p3:], r) + np.cross(om, np.cross(om, r)))
                out[row] += sign * e
        return out


class NetworkSimulation:
    """A rigging network event by event (module doc); ``advance_to`` as ``Simulation``'s."""

    def __init__(self, scenario: Scenario, motion: SupportMotion, rtol: float = 1e-12, atol: float = 1e-12,
                 max_step_s: float = 0.05, chatter_speed_mps: float = 1e-5, max_events_per_instant: int = 64,
                 t0_s: float = 0.0, stepper: str = 'auto', water: Any = None, zeno_speed_mps: float = 1e-4,
                 max_events_base: int = 10_000, max_events_per_s: float = 1e5, max_steps_base: int = 10_000,
                 max_steps_per_s: float = 1e6, guard_interval_s: float | None = None) -> None:
        if stepper not in STEPPERS:
            raise ConfigError('integrator.stepper', stepper, 'one of ' + ', '.join(repr(s) for s in STEPPERS))
        self.stepper = stepper
        self.scenario = scenario
        self.motion = motion
        self.net = Network(scenario)
        if water is not None and scenario.body is not None:
            raise ConfigError('water', 'water', 'a point load (the water of a rigid-body load is not modelled yet)')
        #: The load node's water (motion/water.py's NodeWater; physics/hydro.py's node force), or None: a copy
        #: of its own parameters, whose piece slot (hydro's "The law's pieces") is this simulation's mode.
        self.water = None if water is None else replace(water, params=np.array(water.params, dtype=np.float64))
        #: (motion/water.py's ``node_water`` checked that the motion has a place above the water.)
        self._wform = compiled_motion(motion, float(t0_s), float(t0_s)) if water is not None else None
        #: Each water guard's side after its last event (its next event crosses back).
        self._wside: dict[int, int] = {}
        rigid = scenario.strings if isinstance(scenario.strings, RigidStrings) else RigidStrings()
        self.restitution = float(rigid.restitution)
        self.rtol, self.atol, self.max_step_s = rtol, atol, max_step_s
        #: The guard interval (s; ``IntegratorSettings.guard_interval_s``): the kernel resolves the guards
        #: on each long step's dense output at least this finely, the scipy path caps its step there;
        #: None: only max_step_s does (the behaviour before it, bit for bit).
        self.guard_interval_s = IntegratorSettings(guard_interval_s=guard_interval_s).guard_interval_s
        self._guard_dt = math.inf if self.guard_interval_s is None else float(self.guard_interval_s)
        self.chatter_speed_mps = chatter_speed_mps
        self.max_events = max_events_per_instant
        #: The Zeno limits (module doc, "Zeno limits"): a chain's speed in the mass metric below this (m/s).
        self.zeno_speed_mps = zeno_speed_mps
        #: Work bounds of one ``advance_to`` call: events, and integrator steps (DOP853: 12 evaluations
        #: each, 16 counted), each ``base + per_s * (t1 - t0)``; exceeded: a SimulationError naming it.
        self.max_events_base, self.max_events_per_s = int(max_events_base), float(max_events_per_s)
        self.max_steps_base, self.max_steps_per_s = int(max_steps_base), float(max_steps_per_s)
        self._events_left = self._evals_left = 0
        #: The chain of impacts in progress: the last impact's (time, speed after it in the mass metric),
        #: the strings caught in it, the last one caught; None / () between chains.
        self._chain: tuple[float, float] | None = None
        self._chain_hits: tuple[int, ...] = ()
        self._last_hit: int | None = None
        #: At rest on the taut set (the REST event emitted once until it moves).
        self._at_rest = False
        #: The end of the smooth stretch in progress (an accumulation limit does not step past it).
        self._t_stop = float(t0_s)
        geo = scenario.geometry
        self.t = float(t0_s)
        X = np.array([geo.rest_point_m, *(p.rest_position_m for p in geo.points)], dtype=float)
        if scenario.initial_position_m is not None:
            X[0] = scenario.initial_position_m
        V = np.zeros_like(X)
        V[0] = scenario.initial_velocity_mps
        self.X, self.V = X, V
        #: A body load's q | omega (omega: body axes, relative to the support frame); None: a point load.
        self.B: np.ndarray | None = None
        self._packed = np.zeros(0) if scenario.body is None else np.array(scenario.body.packed)
        self._dq = np.zeros(4)
        if scenario.body is not None:
            self._initial_body(scenario)
        self.active: tuple[int, ...] = ()
        self.pending: list[Event] = []
        self.events_total = 0
        self.peak = np.zeros(self.net.n)
        self._t0 = self.t
        self.drives = winches.drives_of(tuple(scenario.winches), tuple(scenario.winch_commands), self.t)
        self._winch_emitted: dict[str, float] = {w: -math.inf for w in self.drives}
        self._laws_memo: tuple[float, tuple[np.ndarray, ...]] | None = None
        self._quads = self._stretch_quads(self.t)
        #: The compiled model's arrays (net_model.NetworkKernel), made on first use.
        self._kernel: net_model.NetworkKernel | None = None
        #: Whether the last segment ran on the compiled kernel.
        self.on_kernel = False
        self._water_sides()
        self._resolve(initial=True)

    # ------------------------------------------------------------------ state

    def _initial_body(self, scenario: Scenario) -> None:
        """The body's initial pose: the scenario's, or where it is not given (CoG, attitude) the rest
        of ``statics.body_rest`` (the free points then at their rest with the body)."""
        q0 = scenario.initial_orientation_wxyz
        if scenario.initial_position_m is None or q0 is None:
            rest = statics.body_rest(scenario)
            if scenario.initial_position_m is None:
                self.X[0] = rest.position_m
                for p, name in enumerate(self.net.node_names[1:], start=1):
                    if name in rest.points_m:
                        self.X[p] = rest.points_m[name]
            if q0 is None:
                q0 = rest.orientation_wxyz
        q = np.array(q0, dtype=float)
        q /= math.sqrt(float(q @ q))
        om = rotation_matrix(q).T @ np.array(scenario.initial_angular_velocity_rps, dtype=float)
        self.B = np.concatenate([q, om])

    def _set_body(self, name: str, vals: Sequence[float]) -> None:
        """A body's attitude (w, x, y, z) and angular velocity (support axes, rad/s), ``set_points_state``'s."""
        if self.B is None or name != LOAD:
            raise ConfigError(f'point.{name}', list(vals), 'a position and velocity (3 + 3): only the body has more')
        q = np.array(vals[:4], dtype=float)
        if len(vals) != 7 or not all(map(math.isfinite, vals)) or not float(q @ q) > 0.0:
            raise ConfigError(f'point.{name}', list(vals), 'a finite attitude (w, x, y, z) and angular velocity (3)')
        q /= math.sqrt(float(q @ q))
        self.B = np.concatenate([q, rotation_matrix(q).T @ np.array(vals[4:7], dtype=float)])

    def set_points_state(self, states: dict[str, tuple[Sequence[float], ...]]) -> None:
        """Put free nodes (the load, points) at positions and velocities ({name: (position_m,
        velocity_mps)}, the others unchanged; a body load also ``(position_m, velocity_mps,
        orientation_wxyz, angular_velocity_rps)``: CoG, attitude body -> support, angular velocity
        relative to the support frame in support axes; without the last two its attitude and spin
        stay); the taut set is derived afresh there (impacts if a string at full length is extending)."""
        for name, entry in states.items():
            if name not in self.net.node_names:
                raise ConfigError('point', name, 'one of ' + ', '.join(self.net.node_names))
            if len(entry) == 4:
                self._set_body(name, [float(c) for c in (*entry[2], *entry[3])])
            elif len(entry) != 2:
                raise ConfigError(f'point.{name}', entry, '(position_m, velocity_mps) or, for a body, with '
                                  '(orientation_wxyz, angular_velocity_rps)')
            position_m, velocity_mps = entry[0], entry[1]
            vals = [float(c) for c in (*position_m, *velocity_mps)]
            if len(vals) != 6 or not all(map(math.isfinite, vals)):
                raise ConfigError(f'point.{name}', vals, 'a finite position and velocity (3 + 3)')
            p = self.net.node_names.index(name)
            self.X[p], self.V[p] = vals[:3], vals[3:]
        self.active = ()
        self._end_chain()
        self._at_rest = False
        self._water_sides()
        self._resolve(initial=True)

    def checkpoint(self) -> NetworkState:
        """The current hybrid state, frozen (``restart_from`` goes on from it exactly)."""
        chain = () if self._chain is None else (*self._chain, float(-1 if self._last_hit is None else self._last_hit),
                                                *map(float, self._chain_hits))
        wsides = () if self.water is None else tuple(self._wside.get(j, 0) for j in range(self.water.guard_count))
        return NetworkState(self.t, tuple(_v3(x) for x in self.X), tuple(_v3(v) for v in self.V), self.active,
                            tuple((name, d.checkpoint()) for name, d in self.drives.items()),
                            () if self.B is None else tuple(float(c) for c in self.B), chain, self._at_rest, wsides)

    def restart_from(self, state: NetworkState) -> None:
        """Carry on from a checkpoint exactly (its winch commands replace the drives'); the pending
        events, the event count and the peak tensions are kept."""
        if len(state.positions_m) != self.net.nodes or not all(0 <= i < self.net.n for i in state.taut) or \
                len(state.body_q_omega) != (0 if self.B is None else 7):
            raise ConfigError('state', state, f'a checkpoint of this network ({self.net.nodes} nodes)')
        self.t = state.t_s
        self.X = np.array(state.positions_m, dtype=float)
        self.V = np.array(state.velocities_mps, dtype=float)
        self.B = None if self.B is None else np.array(state.body_q_omega, dtype=float)
        self.active = tuple(state.taut)
        self._wside = {j: int(s) for j, s in enumerate(state.water_sides) if s != 0}
        self._end_chain()
        if state.chain:
            self._chain = (float(state.chain[0]), float(state.chain[1]))
            self._last_hit = None if state.chain[2] < 0 else int(state.chain[2])
            self._chain_hits = tuple(int(i) for i in state.chain[3:])
        self._at_rest = bool(state.at_rest)
        self.drives = winches.restored_drives(tuple(self.scenario.winches), state.winch_drives)
        self._winch_emitted = {w: state.t_s for w in self.drives}
        self._quads, self._laws_memo = self._stretch_quads(self.t), None
        self._water_sides()

    def _free_accel(self, t: float, X: np.ndarray, V: np.ndarray, B: np.ndarray | None = None) -> np.ndarray:
        """Every node's acceleration without the strings, generalised (dof: the nodes' 3 (P + 1),
        then a body's domega/dt from body.body_rhs, its dq/dt into ``self._dq``); the nodes' inverse
        mass blocks into ``self._Mi`` (1/m I, the load's (m I + A)^-1 with the water: hydro.node_free)."""
        st = self.motion.state(t)
        A = np.array([st.apparent_accel_mps2(X[p].tolist(), V[p].tolist()) for p in range(self.net.nodes)])
        Mi = np.zeros((self.net.nodes, 3, 3))
        Mi[:, [0, 1, 2], [0, 1, 2]] = (1.0 / self.net.masses)[:, None]
        if self.water is not None and self._wform is not None:
            kind, mp = self._wform
            acc, minv = np.empty(3), np.empty(9)
            node_free(self.water.params, kind, mp, t, np.array(X[0], dtype=float), np.array(V[0], dtype=float),
                      float(self.net.masses[0]), np.array(A[0], dtype=float), acc, minv)
            A[0] = acc
            Mi[0] = minv.reshape(3, 3)
        self._Mi = Mi
        body = self.net.body
        if body is None or B is None:
            return A.ravel()
        out = np.empty(13)
        body_rhs(self._packed, self.net.arms[:0], support_row(st), np.concatenate([X[0], V[0], B]), self.net.arms[:0],
                 out)
        A[0] = out[3:6]
        self._dq = out[6:10]
        return np.concatenate([A.ravel(), out[10:13]])

    def _minv_matrix(self) -> np.ndarray:
        """The block-diagonal M^-1 (dof x dof) of the last ``_free_accel``."""
        if self.water is None:
            return self.net.minv
        k = self.net.dof
        M = np.zeros((k, k))
        for p in range(self.net.nodes):
            M[3 * p:3 * p + 3, 3 * p:3 * p + 3] = self._Mi[p]
        return M

    def _laws(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Every string's rest length, its rate and acceleration, k and c at t: a wound string's
        from its drum's segment of the stretch in progress (k = EA / L(t), c = 2 zeta sqrt(k m_b))."""
        memo = self._laws_memo
        if memo is not None and memo[0] == t:
            L, Ld, Ldd, k, c = memo[1]
            return L, Ld, Ldd, k, c
        net = self.net
        L, Ld, Ldd, k, c = net.lengths.copy(), np.zeros(net.n), np.zeros(net.n), net.k.copy(), net.c.copy()
        for i in net.wound:
            t0, L0, v0, a = self._quads[i]
            tau = t - t0
            L[i] = L0 + tau * (v0 + 0.5 * a * tau)
            Ld[i], Ldd[i] = v0 + a * tau, a
            if net.elastic:
                k[i] = net.ea / L[i]
                c[i] = 2.0 * net.zeta * math.sqrt(k[i] * float(net.masses[net.b[i]]))
        self._laws_memo = (t, (L, Ld, Ldd, k, c))
        return L, Ld, Ldd, k, c

    def _stretch_quads(self, t: float) -> dict[int, tuple[float, float, float, float]]:
        out = {}
        for i in self.net.wound:
            seg = self.drives[self.net.winch_of[i]].segment_at(t)
            out[i] = (seg.t0_s, seg.L0_m, seg.v0_mps, seg.a_mps2)
        return out

    def _elastic_tensions(self, n: np.ndarray, r: np.ndarray, w: np.ndarray, t: float | None = None) -> np.ndarray:
        L, Ld, _, k, c = self._laws(self.t if t is None else t)
        out: np.ndarray = k * (r - L) + c * (np.einsum('ij,ij->i', n, w) - Ld)
        return out

    def _accel(self, t: float, X: np.ndarray, V: np.ndarray, active: Sequence[int], lcp: bool = False,
               B: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The free nodes' generalised accelerations (dof: nodes x 3, then a body's domega/dt) and
        every string's tension (N; unclipped for the taut rigid strings: the minimum-norm solve, or
        the LCP if ``lcp``); B the body's q | omega (None: the simulation's)."""
        net = self.net
        B = self.B if B is None else B
        A = self._free_accel(t, X, V, B)
        n, r, w = net.geometry(X, V, B)
        T = np.zeros(net.n)
        idx = list(active)
        if not idx:
            return A, T
        J = net.jacobian(n, idx, B)
        Minv = self._minv_matrix()
        if net.elastic:
            Te = self._elastic_tensions(n, r, w, t)[idx]  # unclipped in the mode (net_model.net_rhs's note)
            T[idx] = np.maximum(0.0, Te)
            return _pulled(A, Minv, J, Te), T
        Tr = self._constraint_tensions(t, A, n, r, w, idx, J, Minv, B, lcp)
        T[idx] = Tr
        return _pulled(A, Minv, J, Tr), T

    def _constraint_tensions(self, t: float, A: np.ndarray, n: np.ndarray, r: np.ndarray, w: np.ndarray,
                             idx: list[int], J: np.ndarray, Minv: np.ndarray, B: np.ndarray | None,
                             lcp: bool) -> np.ndarray:
        """The strings idx as rigid constraints under the accelerations A: G T = b (minimum norm), or its
        LCP if ``lcp`` (module doc, "Rigid strings")."""
        G = J @ Minv @ J.T
        dA = self.net.relative_accel(idx, B, A)
        ww = np.einsum('ij,ij->i', w[idx], w[idx])
        nw = np.einsum('ij,ij->i', n[idx], w[idx])
        bvec = np.einsum('ij,ij->i', n[idx], dA) + (ww - nw * nw) / r[idx] - self._laws(t)[2][idx]
        if lcp:
            # per unit of the load's mass (tensions and residuals both in m/s^2), as forces.py scales it
            mref = float(self.net.masses[0])
            scale = float(np.linalg.norm(A[:3])) + float(np.abs(bvec).max()) + 1.0
            out: np.ndarray = mref * solve_lcp_min_norm(G * mref, -bvec, 1e-10 * scale)
            return out
        sol: np.ndarray = np.linalg.lstsq(G, bvec, rcond=1e-12)[0]
        return sol

    def _split(self, y: Sequence[float] | np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """The scipy path's state [X | V | q | omega] as the nodes' positions, velocities and the body's
        q | omega (None: a point load)."""
        y = np.asarray(y, dtype=float)
        k = self.net.p3
        return y[:k].reshape(-1, 3), y[k:2 * k].reshape(-1, 3), (None if self.B is None else y[2 * k:2 * k + 7])

    def _state_vector(self) -> list[float]:
        return [*self.X.ravel().tolist(), *self.V.ravel().tolist(), *([] if self.B is None else self.B.tolist())]

    def _take(self, y: Sequence[float] | np.ndarray) -> None:
        """The state from the scipy path's vector, the quaternion normalised (R is homogeneous in q:
        nothing but the representation changes, body.py's module doc)."""
        X, V, B = self._split(y)
        self.X, self.V = X.copy(), V.copy()
        if B is not None:
            B = B.copy()
            B[:4] /= math.sqrt(float(B[:4] @ B[:4]))
            self.B = B

    def _rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        X, V, B = self._split(y)
        A, _ = self._accel(t, X, V, self.active, B=B)
        if B is None:
            return np.concatenate([V.ravel(), A])
        k = self.net.p3
        return np.concatenate([V.ravel(), A[:k], self._dq, A[k:]])

    # ------------------------------------------------------------------ guards

    def _guard_fn(self, i: int, taut: bool) -> GuardFn:
        net = self.net
        mref = float(net.masses[net.b[i]])

        def g(t: float, x: Sequence[float], v: Sequence[float]) -> float:
            X, V, B = self._split([*x, *v])
            n, r, w = net.geometry(X, V, B)
            L, _, _, k, _ = self._laws(t)
            gap = float(r[i] - L[i])
            if taut:
                if net.elastic:
                    return float(self._elastic_tensions(n, r, w, t)[i])
                return float(self._accel(t, X, V, self.active, B=B)[1][i]) / mref  # per unit mass (m/s^2)
            if net.elastic and gap > 0.0:
                return min(gap, float(self._elastic_tensions(n, r, w, t)[i]) / float(k[i]))
            return gap
        return g

    def _detector(self, y: list[float]) -> CrossingDetector:
        net = self.net
        floors = self._floors()
        guards = []
        for i in range(net.n):
            taut = i in self.active
            guards.append(Guard(i, -1 if taut else +1, self._guard_fn(i, taut), float(floors[i, 1 if taut else 0])))
        for j, (side, eps) in enumerate(self._water_sides()):
            guards.append(Guard(net.n + j, side, self._water_guard_fn(j), eps))
        return CrossingDetector(guards, [], self.t, y[:3], y[3:])

    # ------------------------------------------------------------------ water

    def _water_guards(self, t: float, x0: Sequence[float]) -> np.ndarray:
        """hydro.node_guards of the load node at x0 (support frame): the bottom's and top's clearance
        above the local surface, h - h_i per added-mass table row."""
        assert self.water is not None and self._wform is not None
        kind, mp = self._wform
        out = np.empty(self.water.guard_count)
        node_guards(self.water.params, kind, mp, t, np.array(x0[:3], dtype=float), out)
        return out

    def _water_guard_fn(self, j: int) -> GuardFn:
        def g(t: float, x: Sequence[float], v: Sequence[float]) -> float:
            return float(self._water_guards(t, x)[j])
        return g

    def _water_sides(self) -> list[tuple[int, float]]:
        """Each water guard's event side (-1: falls through 0) and floor now: from its sign, or, on
        its surface (an event just handled there, or a rigid projection moved it back by round-off),
        the side it was crossed to (``_wside``): its next event is the crossing back.  The sides are the
        hybrid mode's piece of the water's law (hydro's "The law's pieces": dry or wet, fully submerged,
        the added-mass table's segment), written into the water's parameters: every evaluation until the
        next located crossing is that piece's, whatever the submergence says."""
        if self.water is None:
            return []
        g = self._water_guards(self.t, self.X[0])
        # round-off of the position, and the rigid projections' moves at an instant (``_off_the_surface`` puts
        # strings two of their floors short): within it a guard is on its surface and keeps its side
        floors = self._floors()[:, 0]
        eps = 64 * 2.2e-16 * (float(np.abs(self.X[0]).max()) + 1.0) + (4.0 * float(floors.max()) if floors.size
                                                                       else 0.0)
        out = []
        for j, v in enumerate(g):
            side = (-1 if v > 0.0 else 1) if abs(v) > eps else self._wside.get(j, -1 if v >= 0.0 else 1)
            out.append((side, eps))
        set_node_piece(self.water.params, piece_of_sides([s for s, _ in out]))
        return out

    def _water_event(self, j: int, direction: int) -> None:
        """Water guard j crossed in ``direction``: the mode's piece of the water's law changes to the other
        side's (``_water_sides``); entry, exit, submersion and emergence are events."""
        self._wside[j] = -direction
        self._water_sides()
        kinds = {(0, -1): EventKind.WATER_ENTRY, (0, 1): EventKind.WATER_EXIT, (1, -1): EventKind.SUBMERGED,
                 (1, 1): EventKind.EMERGED}
        if (j, direction) in kinds:
            self._emit(kinds[(j, direction)], None)

    # ------------------------------------------------------------------ public API

    def advance_to(self, t_s: float) -> Snapshot:
        """Integrate to ``t_s`` (>= now) event by event and return the state there."""
        if not math.isfinite(t_s) or t_s < self.t:
            raise ConfigError('t_s', t_s, f'a finite time >= the simulation time {self.t}')
        guard = stalled = 0
        self._budget(t_s)
        if self.drives:
            self._winch_breakpoint()  # a command at the current time takes effect here
        while self.t < t_s:
            bps = [b for b in self.motion.breakpoints_s(self.t, t_s) if b > self.t]
            wbps = sorted({b for d in self.drives.values() for b in d.breakpoints_s(self.t, t_s)})
            t_stop = min([t_s, *bps[:1], *wbps[:1]])
            self._t_stop = t_stop
            t_before = self.t
            self._segment(t_stop)
            stalled = self._stalled(stalled, t_before)
            guard += 1
            if guard > 1_000_000:
                raise SimulationError('no progress', self.t, None)
            if self.t >= t_stop:
                if bps and t_stop == bps[0]:
                    self._resolve()
                if wbps and t_stop == wbps[0]:
                    self._winch_breakpoint()
        self._forget()
        return self.snapshot()

    def _budget(self, t_s: float) -> None:
        """The work bounds of a call to ``t_s`` (events, integrator evaluations; the constructor's doc)."""
        span = t_s - self.t
        self._events_left = int(self.max_events_base + self.max_events_per_s * span)
        self._evals_left = int(16 * (self.max_steps_base + self.max_steps_per_s * span))
        self._t_stop = self.t

    def _stalled(self, stalled: int, t_before: float) -> int:
        """Segments in a row that did not advance the time; more than max_events_per_instant: an error."""
        stalled = stalled + 1 if self.t <= t_before else 0
        if stalled > self.max_events:
            raise SimulationError(f'no progress in {stalled} segments in a row (taut set {self._named(self.active)}): '
                                  'events at one instant that do not settle', self.t, None)
        return stalled

    def _forget(self) -> None:
        for drive in self.drives.values():
            drive.forget_before(self.t)  # bounded however many commands

    # ------------------------------------------------------------------ winches

    def command_winch(self, name: str, speed_mps: float, t_s: float | None = None) -> bool:
        """As ``Simulation.command_winch``: from t_s (default now) drive towards speed_mps."""
        drive, t = self._drive_for(name, t_s)
        if isinstance(speed_mps, bool) or not isinstance(speed_mps, (int, float)) or not math.isfinite(speed_mps):
            raise ConfigError('speed_mps', speed_mps, 'a finite line speed in m/s')
        return drive.command(winches.WinchCommand(t, float(speed_mps)))

    def brake_winch(self, name: str, t_s: float | None = None) -> None:
        """As ``Simulation.brake_winch``."""
        drive, t = self._drive_for(name, t_s)
        drive.command(winches.WinchCommand(t, None, brake=True))

    def _drive_for(self, name: str, t_s: float | None) -> tuple[winches.WinchDrive, float]:
        if name not in self.drives:
            raise ConfigError('winch', name, 'one of the winches ' + (', '.join(self.drives) or '(none)'))
        t = self.t if t_s is None else t_s
        if isinstance(t, bool) or not isinstance(t, (int, float)) or not math.isfinite(t) or t < self.t:
            raise ConfigError('t_s', t_s, f'a finite time >= the simulation time {self.t} s')
        return self.drives[name], float(t)

    def _winch_breakpoint(self) -> None:
        """The drums' events now; where a segment changes, the taut set afresh (an impact or a snatch)."""
        t = self.t
        for name, drive in self.drives.items():
            if t > self._winch_emitted[name]:
                kinds = drive.events_at(t)
                if kinds:
                    self._winch_emitted[name] = t
                for kind in kinds:
                    speed = float(np.linalg.norm(self.V[0]))
                    on = [self.net.names[i] for i in self.net.wound if self.net.winch_of[i] == name]
                    self.pending.append(Event(t, EventKind(kind), on[0] if on else None, speed, speed, name))
                    self.events_total += 1
        new = self._stretch_quads(t)
        if new == self._quads:
            return
        self._quads, self._laws_memo = new, None
        before = self.active
        self._resolve()
        if self.net.elastic:
            for i in self.active:
                if i not in before:
                    self._emit(EventKind.TAUT, i)
            for i in before:
                if i not in self.active:
                    self._emit(EventKind.SLACK, i)
            self._free_flight_event(before)

    def _named(self, idx: Sequence[int]) -> str:
        return '(' + ', '.join(self.net.names[i] for i in idx) + ')'

    def _retry(self, t_end: float, max_step: float, retries: int) -> None:
        """A step too long to see a guard's excursion: the segment again with largest step ``max_step``,
        at most ``_MAX_RETRIES`` times in a row (then a SimulationError naming the taut set)."""
        if retries >= _MAX_RETRIES:
            raise SimulationError(f'cannot resolve a guard: {retries} located retries down to a largest step of '
                                  f'{max_step:.3g} s (taut set {self._named(self.active)}, strings at full length '
                                  f'{self._named(self._at_full_length()[0])})', self.t, None)
        self._segment(min(t_end, self.t + 16 * max_step), max_step=max_step, retries=retries + 1)

    def _over_budget(self, what: str) -> SimulationError:
        return SimulationError(f'more than {what} in one advance (NetworkSimulation max_{what.split()[-1]}_base/per_s;'
                               f' taut set {self._named(self.active)}, last strings caught '
                               f'{self._named(self._chain_hits)}): a cascade the Zeno limits did not take', self.t,
                               None)

    def _segment(self, t_end: float, max_step: float | None = None, retries: int = 0) -> None:
        if self._evals_left <= 0:
            raise self._over_budget(f'{self.max_steps_base} + {self.max_steps_per_s:g} per s of simulated time steps')
        if not self.net.elastic:
            self._project(self.active)  # rigid: on the taut strings exactly
        form = None
        if self.stepper == 'kernel' or (self.stepper == 'auto' and jit.ENABLED):
            form = compiled_motion(self.motion, self.t, t_end)
        self.on_kernel = form is not None
        if form is not None:
            self._segment_kernel(t_end, form, max_step, retries)
            return
        y0 = self._state_vector()
        solver = DOP853(self._rhs, self.t, np.array(y0), t_end, rtol=self.rtol, atol=self.atol,
                        max_step=min(self.max_step_s, self._guard_dt, max_step or math.inf))
        det = self._detector(y0)
        while solver.status == 'running':
            self._evals_left -= 16
            if self._evals_left < 0:
                raise self._over_budget(f'{self.max_steps_base} + {self.max_steps_per_s:g} per s of simulated time '
                                        'steps')
            msg = solver.step()
            if solver.status == 'failed':
                raise SimulationError(f'integrator failed: {msg}', float(solver.t), None)
            ys = solver.y.tolist()
            if not all(map(math.isfinite, ys)):
                raise SimulationError('non-finite state', float(solver.t), None)
            scan = det.scan(solver.t, ys[:3], ys[3:])
            if scan.attention:
                dense = solver.dense_output()
                found = first_event(det, scan, dense, solver.t_old, solver.t)
                if isinstance(found, float):
                    self.t = float(solver.t_old)
                    self._take(dense(solver.t_old))
                    self._retry(t_end, found, retries)
                    return
                if found is not None:
                    t_hit, k = found
                    self.t = float(t_hit)
                    self._take(dense(t_hit))
                    self._note_peaks()
                    gd = det.guards[k]
                    self._handle(gd.string, gd.direction)
                    return
            det.accept(scan)
            self.t = float(solver.t)
            self._take(solver.y)
            self._note_peaks()
        self.t = t_end

    def _segment_kernel(self, t_end: float, form: tuple[int, np.ndarray], max_step: float | None,
                        retries: int = 0) -> None:
        """One smooth segment on the compiled kernel (net_model.run_network_segment): to t_end or
        the first event, handled here as on the scipy path."""
        ks = self._kernel if self._kernel is not None else self._make_kernel()
        ks.set_wound([self._quads[i] for i in self.net.wound])
        args = ks.mode(self.active, form)
        wsides = self._water_sides()
        if wsides:
            ks.set_water_sides([s for s, _ in wsides], [e for _, e in wsides])
        y = ks.y
        self._pack(ks, y)
        peaks = ks.peaks
        peaks.fill(-math.inf)
        status, t, _, nfev, k, retry, _ = net_model.run_network_segment(
            args, self.t, y, t_end, 0.0, min(self.max_step_s, max_step or math.inf), self.rtol, self.atol,
            self._evals_left, ks.work, peaks, self._guard_dt)
        self._evals_left -= int(nfev)
        if status == kernel.SEG_OVER_BUDGET:
            raise self._over_budget(f'{self.max_steps_base} + {self.max_steps_per_s:g} per s of simulated time steps')
        if status >= kernel.SEG_STEP_TOO_SMALL:
            what = 'non-finite state' if status == kernel.SEG_NONFINITE else \
                'integrator failed: Required step size is less than spacing between numbers.'
            raise SimulationError(what, t, tuple(y.tolist()))
        self.t = float(t)
        self._unpack(ks, y)
        np.maximum(self.peak, peaks[:self.net.n], out=self.peak)
        if status == kernel.SEG_RETRY:
            self._retry(t_end, retry, retries)
            return
        if status == kernel.SEG_EVENT:
            self._note_peaks()
            if k >= self.net.n:
                self._water_event(int(k) - self.net.n, wsides[int(k) - self.net.n][0])
                return
            self._handle(int(k), -1 if k in self.active else +1)
            return
        self.t = t_end

    def _pack(self, ks: net_model.NetworkKernel, y: np.ndarray) -> None:
        """The state into the kernel's vector (each node at its offset; a body x | v | q | omega)."""
        for p in range(self.net.nodes):
            so = int(ks.NT[p, net_model.NT_STATE])
            y[so:so + 3] = self.X[p]
            y[so + 3:so + 6] = self.V[p]
            if p == 0 and self.B is not None:
                y[so + 6:so + 13] = self.B

    def _unpack(self, ks: net_model.NetworkKernel, y: np.ndarray) -> None:
        X, V = np.empty_like(self.X), np.empty_like(self.V)
        for p in range(self.net.nodes):
            so = int(ks.NT[p, net_model.NT_STATE])
            X[p], V[p] = y[so:so + 3], y[so + 3:so + 6]
            if p == 0 and self.B is not None:
                self.B = y[so + 6:so + 13].copy()
        self.X, self.V = X, V

    def _make_kernel(self) -> net_model.NetworkKernel:
        net = self.net
        ends = np.array([[net.a[i], net.lp_a[i], net.b[i], net.lp_b[i]] for i in range(net.n)],
                        dtype=float).reshape(net.n, 4)
        if net.elastic:
            law = np.array([LAW_ELASTIC_WOUND if i in net.wound else LAW_ELASTIC for i in range(net.n)])
        else:
            law = np.full(net.n, LAW_RIGID)
        kinds = [net_model.NODE_POINT_WATER if (p == 0 and self.water is not None) else net_model.NODE_POINT
                 for p in range(net.nodes)]
        rows = [np.array([m]) for m in net.masses]
        if net.body is not None:
            kinds[0], rows[0] = net_model.NODE_BODY, self._packed
        self._kernel = net_model.NetworkKernel(
            kinds, rows, net.arms, ends,
            net.anchors, net.lengths, net.k if net.elastic else np.zeros(net.n),
            net.c if net.elastic else np.zeros(net.n), law, net.wound,
            [(net.ea, 2.0 * net.zeta * math.sqrt(float(net.masses[net.b[i]]))) for i in net.wound], self._floors(),
            hp=None if self.water is None else self.water.params)
        return self._kernel

    def _floors(self) -> np.ndarray:
        """Each string's guard floor (slack, taut): the scipy path's detector's, one definition."""
        net = self.net
        out = np.zeros((net.n, 2))
        for i in range(net.n):
            out[i, 0] = 64 * 2.2e-16 * (float(net.lengths[i]) + float(np.abs(net.anchors[i]).max()) + 1.0)
            out[i, 1] = (1e-9 * float(net.k[i]) * 1e-6) if net.elastic else 1e-12 * _G_FLOOR_MPS2
        return out

    def _note_peaks(self) -> None:
        T = self._tensions()
        np.maximum(self.peak, T, out=self.peak)

    def _tensions(self) -> np.ndarray:
        _, T = self._accel(self.t, self.X, self.V, self.active)
        out: np.ndarray = np.maximum(T, 0.0)
        return out

    def snapshot(self) -> Snapshot:
        events = tuple(self.pending)
        self.pending = []
        T = self._tensions()
        n, r, w = self.net.geometry(self.X, self.V, self.B)
        rate = np.einsum('ij,ij->i', n, w)
        readings = tuple(StringReading(name, float(r[i]), float(rate[i]), float(T[i]), i in self.active,
                                       float(self.peak[i])) for i, name in enumerate(self.net.names))
        points = tuple(PointReading(name, _v3(self.X[p]), _v3(self.V[p])) for p, name in enumerate(self.net.node_names))
        on_load = [i for i in self.active if self.net.b[i] == 0 or self.net.a[i] == 0]
        speed = max(float(np.abs(self.V).max()), 0.0 if self.B is None else float(np.abs(self.B[4:]).max()))
        mode = Mode.FREE_FLIGHT if not on_load else (Mode.REST if speed < 1e-6 else Mode.SWING)
        wr = []
        for name, drive in self.drives.items():
            L, Ld, _ = drive.state(self.t)
            tension = sum(float(T[i]) for i in self.net.wound if self.net.winch_of[i] == name)
            wr.append(WinchReading(name, L, Ld, tension, drive.braked(self.t)))
        wat = None
        if self.water is not None and self._wform is not None:
            wat = self.water.reading(self.t, self._wform[0], self._wform[1], self.X[0], self.V[0])
        return Snapshot(self.t, _v3(self.X[0]), _v3(self.V[0]), readings, mode, events, winches=tuple(wr),
                        points=points, water=wat, bodies=self._body_readings())

    def _body_readings(self) -> tuple[BodyReading, ...]:
        """The body load's reading (CoG, attitude body -> support, velocity, angular velocity R omega)."""
        if self.B is None:
            return ()
        q = self.B[:4] / math.sqrt(float(self.B[:4] @ self.B[:4]))
        w = rotation_matrix(q) @ self.B[4:7]
        return (BodyReading(LOAD, _v3(self.X[0]), (float(q[0]), float(q[1]), float(q[2]), float(q[3])),
                            _v3(self.V[0]), _v3(w)),)

    def energy_j(self) -> float:
        """Kinetic (a body's rotation too) + gravitational (level gravity of the support's state now) +
        elastic energy (J); with water, + the added mass's 1/2 v^T A v and the buoyancy's potential
        (hydro.node_energy_j)."""
        g = np.array(self.motion.state(self.t).gravity_mps2)
        net = self.net
        e = 0.5 * float(np.sum(net.masses[:, None] * self.V * self.V)) - float(np.sum(net.masses * (self.X @ g)))
        if self.B is not None:  # the rotation's m |v|^2 / 2 + omega . I omega / 2 less the translation's, counted above
            y = np.concatenate([self.X[0], self.V[0], self.B])
            e += float(kinetic_energy(self._packed, y)) - 0.5 * float(net.masses[0] * (self.V[0] @ self.V[0]))
        if net.elastic:
            _, r, _ = net.geometry(self.X, self.V, self.B)
            L, _, _, k, _ = self._laws(self.t)
            ext = np.maximum(r - L, 0.0)
            e += 0.5 * float(np.sum(k * ext * ext))
        if self.water is not None and self._wform is not None:
            e += float(node_energy_j(self.water.params, self._wform[0], self._wform[1], self.t,
                                     np.array(self.X[0], dtype=float), np.array(self.V[0], dtype=float)))
        return e

    # ------------------------------------------------------------------ events

    def _emit(self, kind: EventKind, i: int | None) -> None:
        speed = float(np.linalg.norm(self.V[0]))
        self.pending.append(Event(self.t, kind, None if i is None else self.net.names[i], speed, speed))
        self.events_total += 1

    def _handle(self, i: int, direction: int) -> None:
        self._events_left -= 1
        if self._events_left < 0:
            raise self._over_budget(f'{self.max_events_base} + {self.max_events_per_s:g} per s of simulated time '
                                    'events')
        if i >= self.net.n:  # a water guard (scipy path)
            self._water_event(i - self.net.n, direction)
            return
        if self.net.elastic:
            before = self.active
            if direction > 0:
                self.active = tuple(sorted((*self.active, i)))
                n, _, w = self.net.geometry(self.X, self.V, self.B)
                rel = float(n[i] @ w[i]) - float(self._laws(self.t)[1][i])
                self._emit(EventKind.IMPACT if rel > SPEED_TOL_MPS else EventKind.TAUT, i)
            else:
                self.active = tuple(j for j in self.active if j != i)
                self._emit(EventKind.SLACK, i)
            self._free_flight_event(before)
            return
        if direction < 0:
            self._emit(EventKind.SLACK, i)
            self._resolve(released=(i,))
        else:
            self._resolve()

    def _free_flight_event(self, before: tuple[int, ...]) -> None:
        on = [j for j in before if self.net.b[j] == 0]
        now = [j for j in self.active if self.net.b[j] == 0]
        if on and not now:
            self._emit(EventKind.FREE_FLIGHT, None)

    def _resolve(self, initial: bool = False, released: Sequence[int] = ()) -> None:
        """At an event instant: impulses, then the taut set (rigid LCP); the taut set (elastic)."""
        net = self.net
        if net.elastic:
            self.active = self._elastic_set()
            return
        before = self.active
        impacted: set[int] = set()
        for _ in range(self.max_events):
            cand, n, c = self._at_full_length()
            if any(u > SPEED_TOL_MPS for u in c.values()):
                hit, u_before, u_after = self._impulse(cand, n, c)
                impacted.add(hit)
                self._zeno(cand, hit, u_before, u_after)
                continue
            keep = [i for i in cand if c[i] >= -SPEED_TOL_MPS and i not in released]
            T = self._accel(self.t, self.X, self.V, keep, lcp=True)[1] if keep else np.zeros(net.n)
            self._settle(tuple(i for i in keep if T[i] > 0.0), before, impacted, released, initial)
            return
        full = self._named(self._at_full_length()[0])
        raise SimulationError(f'more than {self.max_events} events at one instant (strings caught '
                              f'{self._named(sorted(impacted))}, at full length {full})', self.t, None)

    def _elastic_set(self) -> tuple[int, ...]:
        """The elastic strings that pull: stretched with a positive tension, or at their length to
        round-off with their ends separating, or not moving apart yet but pulled apart (the free
        relative acceleration of the ends, under the other strings, outward: a string at its
        length would otherwise stay on its guard's surface for ever)."""
        n, r, w = self.net.geometry(self.X, self.V, self.B)
        T = self._elastic_tensions(n, r, w)
        L, Ld, _, _, _ = self._laws(self.t)
        gap = r - L
        rate = np.einsum('ij,ij->i', n, w) - Ld
        out = [i for i in range(self.net.n) if gap[i] > 0.0 and T[i] > 0.0]
        edge = [i for i in range(self.net.n)
                if i not in out and abs(gap[i]) <= TAUT_TOL_M and rate[i] >= -SPEED_TOL_MPS]
        stretched = tuple(sorted(out))
        for _ in range(len(edge) + 1):  # each pass may engage one more (the others' pull changes)
            A, _ = self._accel(self.t, self.X, self.V, tuple(sorted(out)))
            more = [i for i in edge if i not in out and (rate[i] > SPEED_TOL_MPS or self._pulled_apart(i, A, n, r, w))]
            if not more:
                break
            out.append(more[0])
        return tuple(sorted({*out, *self._carried_at_length(edge, rate, stretched, n, r, w)}))

    def _carried_at_length(self, edge: list[int], rate: np.ndarray, stretched: tuple[int, ...], n: np.ndarray,
                           r: np.ndarray, w: np.ndarray) -> list[int]:
        """The strings at their length whose ends do not move apart (to SPEED_TOL_MPS) that the rigid contact
        problem over them (under the stretched strings' pull) gives a positive tension: they start to carry
        what rigid ones would -- a load started unstretched at the rigid rest, where a sling's gap opens only at
        the fourth order in time (the fall's tension grows, the hook decelerates) and its guard would start on
        its surface and leave it."""
        idx = [i for i in edge if abs(float(rate[i])) <= SPEED_TOL_MPS]
        if not idx:
            return []
        A, _ = self._accel(self.t, self.X, self.V, stretched)
        J = self.net.jacobian(n, idx, self.B)
        T = self._constraint_tensions(self.t, A, n, r, w, idx, J, self._minv_matrix(), self.B, lcp=True)
        scale = 1e-9 * float(self.net.total_mass_kg) * _G_FLOOR_MPS2
        return [i for i, Ti in zip(idx, T, strict=True) if Ti > scale]

    def _pulled_apart(self, i: int, A: np.ndarray, n: np.ndarray, r: np.ndarray, w: np.ndarray) -> bool:
        da = self.net.relative_accel([i], self.B, A)[0]
        nw = float(n[i] @ w[i])
        Ldd = float(self._laws(self.t)[2][i])
        return float(n[i] @ da) + (float(w[i] @ w[i]) - nw * nw) / float(r[i]) - Ldd > 0.0

    def _at_full_length(self) -> tuple[list[int], np.ndarray, dict[int, float]]:
        """The strings at full length (the nodes put exactly on them), their unit vectors and
        their ends' separation speeds."""
        net = self.net
        n, r, w = net.geometry(self.X, self.V, self.B)
        L, Ld, _, _, _ = self._laws(self.t)
        cand = [i for i in range(net.n) if r[i] - L[i] >= -TAUT_TOL_M]
        if cand:
            self._project(cand, velocities=False)
            n, r, w = net.geometry(self.X, self.V, self.B)
        return cand, n, {i: float(n[i] @ w[i]) - float(Ld[i]) for i in cand}

    def _settle(self, active: tuple[int, ...], before: tuple[int, ...], impacted: set[int], released: Sequence[int],
                initial: bool) -> None:
        """Take the taut set ``active`` (on its strings exactly), with the events of the change."""
        if not initial:
            for i in active:
                if i not in before and i not in impacted:
                    self._emit(EventKind.TAUT, i)
            for i in before:
                if i not in active and i not in released:
                    self._emit(EventKind.SLACK, i)
        self.active = active
        self._project(active)
        self._off_the_surface(active)
        on_load = any(self.net.b[i] == 0 or self.net.a[i] == 0 for i in active)
        at_rest = on_load and self._speed() <= REST_SPEED_MPS
        if at_rest and not self._at_rest and not initial:
            self._emit(EventKind.REST, None)
        self._at_rest = at_rest
        if not initial:
            self._free_flight_event(before)

    def _off_the_surface(self, active: tuple[int, ...]) -> None:
        """A rigid string left slack on its full length (released, or not pulled at an impact's end), its ends
        moving slower than any rebound (``chatter_speed_mps``: slower ones are plastic), with its gap above its
        guard's floor -- beyond its length by round-off, or within the floor, where the segment's detector
        cannot tell it leaving from it grazing and retries ever shorter steps: put 2 floors short of it
        (~1e-13 m; the taut set stays on its strings), so that the next crossing is a clean one.  (A rebound
        leaves at its own speed: kept.)"""
        if self.net.elastic:
            return
        n, r, w = self.net.geometry(self.X, self.V, self.B)
        L, Ld, _, _, _ = self._laws(self.t)
        floors = self._floors()[:, 0]
        near = {i: 2.0 * float(floors[i]) for i in range(self.net.n)
                if i not in active and r[i] - L[i] > -float(floors[i])
                and abs(float(n[i] @ w[i]) - float(Ld[i])) < self.chatter_speed_mps}
        if near:
            self._project([*active, *near], velocities=False, short=near)

    def _speed(self) -> float:
        """The generalised velocity's speed in the mass metric (impacts.metric_speed_mps: sqrt(u^T M u / m), m
        every free node's mass; with the water, the load's added mass in M)."""
        M = self.net.mass if self.water is None else np.linalg.inv(self._minv_matrix())
        return impacts.metric_speed_mps(M.tolist(), self._u().tolist(), self.net.total_mass_kg)

    def _zeno(self, cand: list[int], hit: int, before: float, after: float) -> None:
        """The Zeno limits after an impact (module doc, "Zeno limits"; the point load's order,
        ``Simulation._impact``): the crease limit of the chain's strings caught in turn, else its
        accumulation limit."""
        chain, prev = self._chain, self._last_hit
        self._chain, self._last_hit = (self.t, after), hit
        if hit not in self._chain_hits:
            self._chain_hits = (*self._chain_hits, hit)
        if chain is not None:
            if prev is not None and prev != hit and after >= self.zeno_speed_mps and self._crease(cand, prev):
                return
            t_acc = impacts.accumulation_limit(self.t, chain, before, after, self.zeno_speed_mps)
            if t_acc is not None:
                self._accumulate(t_acc, cand, after)
                return
        if after == 0.0:
            self._end_chain()

    def _end_chain(self) -> None:
        self._chain, self._chain_hits, self._last_hit = None, (), None

    def _crease(self, cand: list[int], prev: int) -> bool:
        """The crease limit (impacts.crease_limit) over the strings at full length and the one caught before
        this impact if it is still within _CHAIN_GAP_M of it (the point load's set: the smallest that
        shows strings catching in turn, whose speed across falls first), put on their full length first:
        below zeno_speed_mps across them (mass metric), u loses its part in the span of M^-1 J^T (one
        plastic bilateral impulse on them together) and keeps the rest; the chain ends."""
        net = self.net
        _, r, _ = net.geometry(self.X, self.V, self.B)
        if r[prev] - self._laws(self.t)[0][prev] <= -_CHAIN_GAP_M:
            return False
        rows = sorted({*cand, prev})
        saved = (self.X, self.B)
        self._project(rows, velocities=False)
        n, _, _ = net.geometry(self.X, self.V, self.B)
        J = net.jacobian(n, rows, self.B)
        self._free_accel(self.t, self.X, self.V, self.B)
        du = impacts.crease_limit(J.tolist(), self._minv_matrix().tolist(), self._u().tolist(), net.total_mass_kg,
                                  self.zeno_speed_mps)
        if du is None:
            self.X, self.B = saved
            return False
        self._add_u(-np.array(du))
        if any(i in net.wound for i in rows):
            self._project(rows)  # J u = L' on the wound ones (the bilateral impulse relative to the drums)
        self._end_chain()
        return True

    def _accumulate(self, t_acc: float, cand: list[int], after: float) -> None:
        """The accumulation limit: at rest on the strings at full length (u = 0, then J u = L' there) at
        the chain's accumulation time (not past the smooth stretch's end), the REST event; the chain ends."""
        self.t = max(self.t, min(t_acc, self._t_stop))
        self._add_u(-self._u())
        self._project(cand)
        self.pending.append(Event(self.t, EventKind.REST, None, after, 0.0))
        self.events_total += 1
        self._at_rest = True
        self._end_chain()

    def _impulse(self, cand: list[int], n: np.ndarray, c: dict[int, float]) -> tuple[int, float, float]:
        """One impulse over the strings at full length (module doc); the string that hit, the speeds
        before and after in the mass metric (``_speed``).  The IMPACT event carries the kinetic energy before
        and after in the metric of the dynamics (1/2 u^T M u, M with the load's added mass in water): a
        network's impact may speed the load up (a hook's momentum passes to it) but never adds energy."""
        net = self.net
        r = self.restitution
        if r * max(c.values()) < self.chatter_speed_mps:
            r = 0.0
        J = net.jacobian(n, cand, self.B)
        self._free_accel(self.t, self.X, self.V, self.B)
        Minv = self._minv_matrix()
        G = J @ Minv @ J.T
        q = np.array([-c[i] - r * max(c[i], 0.0) for i in cand])
        mref = float(net.masses[0])  # impulses per unit of the load's mass (m/s), as impacts.py
        P = mref * solve_lcp_min_norm(G * mref, q, 1e-12 * (1.0 + max(abs(v) for v in c.values())))
        du = -(Minv @ (J.T @ P))
        before, u_before = float(np.linalg.norm(self.V[0])), self._speed()
        M = net.mass if self.water is None else np.linalg.inv(Minv)  # the metric of the dynamics (+ the added mass)
        u0 = self._u()
        self._add_u(du)
        u1 = self._u()
        hit = max(cand, key=lambda i: c[i])
        speed = float(np.linalg.norm(self.V[0]))
        self.pending.append(Event(self.t, EventKind.IMPACT, net.names[hit], before, speed,
                                  kinetic_energy_before_j=0.5 * float(u0 @ M @ u0),
                                  kinetic_energy_after_j=0.5 * float(u1 @ M @ u1)))
        self.events_total += 1
        self._at_rest = False
        return hit, u_before, self._speed()

    def _project(self, idx: Sequence[int], velocities: bool = True, short: dict[int, float] | None = None) -> None:
        """Put the free nodes on the strings ``idx`` at full length (Gauss-Newton, minimum-norm
        steps in the mass metric) and, with ``velocities``, their relative speeds to zero; the strings
        of ``short`` (index: m) that much short of it (positions only)."""
        net = self.net
        idx = list(idx)
        if not idx:
            return
        X = self.X.copy()
        B = None if self.B is None else self.B.copy()
        L, Ld, _, _, _ = self._laws(self.t)
        if short:
            L = L.copy()
            for i, d in short.items():
                L[i] -= d
        for _ in range(4):
            n, r, _ = net.geometry(X, self.V, B)
            res = r[idx] - L[idx]
            if float(np.abs(res).max()) < 1e-15:
                break
            J = net.jacobian(n, idx, B)
            JM = J @ net.minv
            dz = JM.T @ np.linalg.lstsq(JM @ J.T, res, rcond=1e-12)[0]
            X = X - dz[:net.p3].reshape(-1, 3)
            if B is not None:
                B[:4] = _turned(B[:4], -dz[net.p3:])
        self.X, self.B = X, B
        if velocities:
            n, _, _ = net.geometry(X, self.V, B)
            J = net.jacobian(n, idx, B)
            self._free_accel(self.t, X, self.V, B)
            JM = J @ self._minv_matrix()  # the velocities in the metric of the impulses (the added mass too)
            u = self._u()
            self._add_u(-JM.T @ np.linalg.lstsq(JM @ J.T, J @ u - Ld[idx], rcond=1e-12)[0])

    def _u(self) -> np.ndarray:
        """The generalised velocities: the nodes' v, then a body's omega (body axes)."""
        return self.V.ravel() if self.B is None else np.concatenate([self.V.ravel(), self.B[4:7]])

    def _add_u(self, du: np.ndarray) -> None:
        k = self.net.p3
        self.V = self.V + du[:k].reshape(-1, 3)
        if self.B is not None:
            self.B = np.concatenate([self.B[:4], self.B[4:7] + du[k:]])


def _pulled(A: np.ndarray, Minv: np.ndarray, J: np.ndarray, T: np.ndarray) -> np.ndarray:
    """A - M^-1 J^T T, string by string in the order given (each string's pull on its ends as the
    point network has always added them: the same rounding)."""
    for k in range(len(T)):
        A = A - Minv @ (J[k] * float(T[k]))
    return A


def _turned(q: np.ndarray, dtheta: np.ndarray) -> np.ndarray:
    """q (x) exp(dtheta / 2), normalised: q turned by the rotation vector dtheta (body axes), so that
    R(q') = R(q) Rot(dtheta) and a lifting point moves by R (dtheta x r) to first order."""
    a = math.sqrt(float(dtheta @ dtheta))
    if a == 0.0:
        return q
    s = math.sin(0.5 * a) / a
    p0, p1, p2, p3 = math.cos(0.5 * a), s * dtheta[0], s * dtheta[1], s * dtheta[2]
    q0, q1, q2, q3 = q
    out = np.array([q0 * p0 - q1 * p1 - q2 * p2 - q3 * p3, q0 * p1 + q1 * p0 + q2 * p3 - q3 * p2,
                    q0 * p2 - q1 * p3 + q2 * p0 + q3 * p1, q0 * p3 + q1 * p2 - q2 * p1 + q3 * p0])
    out /= math.sqrt(float(out @ out))
    return out


def _v3(a: np.ndarray) -> Vec3:
    return (float(a[0]), float(a[1]), float(a[2]))
