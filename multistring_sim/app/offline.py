"""Offline orchestration: a scenario simulated at a publish rate, tick by tick, as the live node would.

:func:`make_simulation` is the one place that picks the core's simulation of a scenario: the point
load's :class:`~multistring_sim.physics.simulation.Simulation`, or, for a rigging network with free
points (the ``hook`` preset, the custom network form), a rigid-body load or water at the load,
:class:`NetworkRun` around
:class:`~multistring_sim.physics.network.NetworkSimulation` with the interface the monitor uses.

:func:`simulation_reports` drives one :class:`~multistring_sim.physics.simulation.Simulation` on the
scenario's own support motion through the one :class:`~multistring_sim.app.monitor.Monitor`, at
``t_s = k / publish_rate_hz`` for ``k = 0 .. floor(duration_s * rate)``: the reports an offline bag
(:mod:`multistring_sim.ros.offline_bag`) turns into messages with the node's message builder.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import replace
from typing import Any

import numpy as np

from ..errors import ConfigError
from ..physics.simulation import IntegratorSettings, Simulation
from .monitor import AlertLimits, Monitor, Report

#: The most ticks one offline run may have (10 kHz for 10^5 s): a bound, not a working point.
MAX_TICKS = 1_000_000_000


def tick_count(duration_s: float, publish_rate_hz: float) -> int:
    """Number of ticks after the one at t = 0 (``floor(duration_s * rate)``), ConfigError when unbounded."""
    if isinstance(duration_s, bool) or not (isinstance(duration_s, (int, float)) and math.isfinite(duration_s)
                                            and duration_s > 0.0):
        raise ConfigError('duration_s', duration_s, 'a finite time > 0 in s')
    n = math.floor(duration_s * publish_rate_hz + 1e-9)
    if n > MAX_TICKS:
        raise ConfigError('duration_s', duration_s, f'at most {MAX_TICKS} ticks at {publish_rate_hz:g} Hz')
    return n


class NetworkRun:
    """A rigging network's simulation with the point-load ``Simulation``'s interface the monitor,
    ``simulate`` and the offline bag use (``t_s``, ``scenario``, ``advance_to``, ``peak_tension_n``,
    ``take_interval_peaks_n``, ``events_total``, ``winch_drives``, ``command_winch``, ``brake_winch``).

    Interval peaks: the network keeps each string's running peak (every accepted step and event);
    the largest tension since the previous call is that peak where it rose in the interval (exact),
    else the larger of the tensions at the interval's two ends (the running peak then says nothing
    about the interval: a bound from below).
    """

    def __init__(self, scenario: Any, motion: Any, settings: IntegratorSettings, water: Any = None) -> None:
        import inspect

        from ..physics.network import NetworkSimulation
        self.scenario = scenario
        self.motion = motion
        extra: dict[str, Any] = {}
        if water is not None:
            if 'water' not in inspect.signature(NetworkSimulation).parameters:
                raise ConfigError('water', type(water).__name__, "a build whose network core takes the water at the "
                                  "load (NetworkSimulation(..., water=); kernel_api.md section 1)")
            extra['water'] = water
        self.sim = NetworkSimulation(scenario, motion, rtol=settings.rtol, atol=settings.atol,
                                     max_step_s=settings.max_step_s, guard_interval_s=settings.guard_interval_s,
                                     stepper=settings.stepper,
                                     chatter_speed_mps=settings.chatter_speed_mps,
                                     max_events_per_instant=settings.max_events_per_instant,
                                     zeno_speed_mps=settings.zeno_speed_mps, max_steps_base=settings.max_steps_base,
                                     max_steps_per_s=settings.max_steps_per_s, **extra)
        snap = self.sim.snapshot()
        self._pending_events = list(snap.events)
        self._last_peak = {s.name: s.peak_tension_n for s in snap.strings}
        self._last_tension = {s.name: s.tension_n for s in snap.strings}
        self._interval: dict[str, float] = dict(self._last_tension)

    @property
    def t_s(self) -> float:
        return float(self.sim.t)

    @property
    def events_total(self) -> int:
        return int(self.sim.events_total)

    @property
    def winch_drives(self) -> dict[str, Any]:
        return dict(self.sim.drives)

    @property
    def peak_tension_n(self) -> dict[str, float]:
        return {name: float(p) for name, p in zip(self.sim.net.names, self.sim.peak, strict=True)}

    def command_winch(self, name: str, speed_mps: float, t_s: float | None = None) -> bool:
        return bool(self.sim.command_winch(name, speed_mps, t_s))

    def brake_winch(self, name: str, t_s: float | None = None) -> None:
        self.sim.brake_winch(name, t_s)

    def advance_to(self, t_s: float) -> Any:
        snap = self.sim.advance_to(t_s)
        if self._pending_events:  # the initial resolution's events go out with the first snapshot
            snap = replace(snap, events=(*self._pending_events, *snap.events))
            self._pending_events = []
        for s in snap.strings:
            rose = s.peak_tension_n > self._last_peak[s.name]
            here = s.peak_tension_n if rose else max(self._last_tension[s.name], s.tension_n)
            self._interval[s.name] = max(self._interval.get(s.name, 0.0), here)
            self._last_peak[s.name] = s.peak_tension_n
            self._last_tension[s.name] = s.tension_n
        return snap

    def take_interval_peaks_n(self) -> dict[str, float]:
        out, self._interval = self._interval, {}
        return out

    # -- the node's restart path (Simulation's semantics) ------------------------------------------------

    def state_vector(self) -> Any:
        """Every free node's position then velocity (support frame), the load first: a flat copy
        ``[x_0, .., x_P, v_0, .., v_P]`` (m, m/s); a rigid-body load then its attitude (w, x, y, z; body ->
        support) and angular velocity (support axes, rad/s): ``[.., q, omega]``."""
        ck = self.sim.checkpoint()
        out = [np.ravel(ck.positions_m), np.ravel(ck.velocities_mps)]
        if ck.body_q_omega:
            from ..physics.body import rotation_matrix
            q = np.array(ck.body_q_omega[:4], dtype=float)
            out += [q, rotation_matrix(q.tolist()) @ np.array(ck.body_q_omega[4:7], dtype=float)]
        return np.concatenate(out)

    def restart_from(self, state: Any, t_s: float | None = None) -> None:
        """Carry on from ``state`` (:meth:`state_vector`'s layout, or a Snapshot with every free node in
        ``points`` and a body load in ``bodies``) at ``t_s`` (default: the snapshot's time, else now); the gap
        is not integrated, the taut set is derived afresh there; the event count, the peaks and the winch
        drives are kept."""
        names = self.sim.net.node_names
        body = self.scenario.body is not None
        if hasattr(state, 'points'):
            by_name: dict[str, tuple[Any, ...]] = {p.name: (p.position_m, p.velocity_mps) for p in state.points}
            if set(by_name) != set(names):
                raise ConfigError('state.points', sorted(by_name), 'a snapshot of every free node: ' + ', '.join(names))
            if body:
                readings = {b.name: b for b in getattr(state, 'bodies', ())}
                if names[0] not in readings:
                    raise ConfigError('state.bodies', sorted(readings), f'a snapshot with the body {names[0]!r}')
                b = readings[names[0]]
                by_name[names[0]] = (b.position_m, b.velocity_mps, b.orientation_wxyz, b.angular_velocity_rps)
            t = state.t_s if t_s is None else t_s
        else:
            vals = np.asarray(state, dtype=float).ravel()
            size = 6 * len(names) + (7 if body else 0)
            if vals.shape != (size,):
                raise ConfigError('state', list(vals), f'{size} numbers: the positions then velocities of '
                                  + ', '.join(names) + (', then the body\'s attitude (w, x, y, z) and angular '
                                                        'velocity (support axes)' if body else ''))
            k = 3 * len(names)
            X, V = vals[:k].reshape(-1, 3), vals[k:2 * k].reshape(-1, 3)
            by_name = {n: (X[i], V[i]) for i, n in enumerate(names)}
            if body:
                by_name[names[0]] = (X[0], V[0], vals[2 * k:2 * k + 4], vals[2 * k + 4:2 * k + 7])
            t = self.t_s if t_s is None else t_s
        if not math.isfinite(float(t)):
            raise ConfigError('t_s', t, 'a finite time')
        self._restart_at(float(t), by_name)

    def _restart_at(self, t: float, by_name: dict[str, Any]) -> None:
        ck = self.sim.checkpoint()
        drives = tuple((name, d.checkpoint()) for name, d in self.sim.drives.items())
        self.sim.restart_from(replace(ck, t_s=t, winch_drives=drives))
        self.sim.set_points_state({n: tuple([float(c) for c in part] for part in parts)
                                   for n, parts in by_name.items()})
        self._pending_events += list(self.sim.snapshot().events)

    def reset_to_rest(self, t_s: float) -> None:
        """Carry on from rest at ``t_s``: every free node at its rest position for the paid-out lengths of
        now (a winch on the fall translates the whole rest configuration, ``statics.wound_rest_state``),
        velocities 0; a rigid-body load at its rest pose (``statics.body_rest``: CoG, attitude, the free
        points), translated likewise, not turning.  Elastic strings start at that rigid rest (their static
        stretch, m g / k, is not added here; a body's rest on elastic strings is its elastic rest)."""
        from ..physics.statics import body_rest, wound_rest_state
        if not math.isfinite(t_s):
            raise ConfigError('t_s', t_s, 'a finite time')
        geo = self.scenario.geometry
        lengths = [st.rest_length_m if st.winch is None else self.sim.drives[st.winch].state(t_s)[0]
                   for st in geo.strings]
        still = [0.0] * len(lengths)
        g, _, _ = wound_rest_state(geo, lengths, still, still)
        zero = (0.0, 0.0, 0.0)
        by_name: dict[str, tuple[Any, ...]] = {
            'load': (g.rest_point_m, zero), **{p.name: (p.rest_position_m, zero) for p in g.points}}
        if self.scenario.body is not None:
            rest = body_rest(self.scenario)
            shift = np.subtract(g.rest_point_m, geo.rest_point_m) if self.scenario.winches else np.zeros(3)
            by_name = {'load': (np.add(rest.position_m, shift), zero, rest.orientation_wxyz, zero),
                       **{p.name: (np.add(rest.points_m[p.name], shift), zero) for p in geo.points}}
        self._restart_at(float(t_s), by_name)


def make_simulation(scenario: Any, motion: Any, settings: IntegratorSettings, water: Any = None) -> Any:
    """The core's simulation of ``scenario`` (the one choice, for the node and the offline tools): the point
    load's :class:`~multistring_sim.physics.simulation.Simulation`, or a :class:`NetworkRun` for a network
    with free points, a rigid-body load (``Scenario.body``) or water at the load (``water``: motion/water.py's
    ``NodeWater``, ``ScenarioConfig.water``; a point load in water is a one-node network)."""
    if network_needed(scenario, water):
        return NetworkRun(scenario, motion, settings, water)
    return Simulation(scenario, motion, settings)


def network_needed(scenario: Any, water: Any = None) -> bool:
    """Whether :func:`make_simulation` makes a :class:`NetworkRun` of ``scenario`` (and ``water``)."""
    return bool(scenario.geometry.points) or scenario.body is not None or water is not None


def load_network() -> None:
    """Import the network's core (imported when the first :class:`NetworkRun` is made): its compiled
    modules register their warm-ups, so that ``jit.warm_up`` compiles or loads them ahead of that."""
    from ..physics import network  # noqa: F401 - its modules register their warm-ups with jit


def simulation_reports(cfg: Any, duration_s: float, publish_rate_hz: float,
                       limits: AlertLimits | None = None) -> Iterator[tuple[int, float, Report]]:
    """``(k, t_s, report)`` at every tick; ``cfg`` a :class:`~multistring_sim.config.ScenarioConfig`."""
    n = tick_count(duration_s, publish_rate_hz)
    monitor = Monitor(make_simulation(cfg.scenario, cfg.motion, cfg.settings, getattr(cfg, 'water', None)),
                      cfg.motion, limits,
                      chunk_s=max(0.1, 2.0 / publish_rate_hz))  # one core call per tick, as the node
    for k in range(n + 1):
        t_s = k / publish_rate_hz
        yield k, t_s, monitor.tick(t_s)
