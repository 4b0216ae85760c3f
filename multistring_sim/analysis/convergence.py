"""Convergence study (thesis Sec. II.D.4, Figs 105-106): forward Euler at growing dt vs the core.

The driven case has a jump: the support builds up speed with a smooth variable acceleration,
then stops violently (Figs 95, 100), which throws the load into free flight until a string
catches it.  The reference is the event-driven core (``physics.simulation``, r = 0, imported
when called); the thesis's scheme is ``thesis_euler.run_thesis_euler``.  For each dt the study
reports the largest load-position error on a common sampling grid and the error of each jump's
start and end, or that the jump was skipped.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

from ..errors import ConfigError
from ..physics.geometry import two_string
from ..physics.kinematics import FunctionSupport
from ..physics.model import EventKind, RigidStrings, Scenario
from .thesis_euler import run_thesis_euler

DTS_S = (0.001, 0.002, 0.005, 0.01, 0.02, 0.05)


@dataclass(frozen=True)
class SuddenStop:
    """Support speed built up along x (and z) by a sin^2 acceleration, then stopped at constant rate."""

    cruise_velocity_mps: tuple[float, float] = (3.5, -1.0)   # (x, z): forward and down (cf. Fig. 100)
    build_s: float = 0.77
    stop_s: float = 0.03

    def __post_init__(self) -> None:
        for key, v in (('build_s', self.build_s), ('stop_s', self.stop_s)):
            if not (math.isfinite(v) and v > 0.0):
                raise ConfigError(key, v, 'a finite duration > 0 in s')

    def accel(self, t_s: float) -> tuple[float, float, float]:
        vx, vz = self.cruise_velocity_mps
        if t_s < 0.0:
            return (0.0, 0.0, 0.0)
        if t_s < self.build_s:
            k = 2.0 / self.build_s * math.sin(math.pi * t_s / self.build_s) ** 2
            return (k * vx, 0.0, k * vz)
        if t_s < self.build_s + self.stop_s:
            return (-vx / self.stop_s, 0.0, -vz / self.stop_s)
        return (0.0, 0.0, 0.0)

    @property
    def breaks_s(self) -> tuple[float, ...]:
        return (0.0, self.build_s, self.build_s + self.stop_s)


@dataclass(frozen=True)
class CoreRun:
    t_s: tuple[float, ...]
    x_m: tuple[float, ...]
    z_m: tuple[float, ...]
    jumps: tuple[tuple[float, float], ...]


def run_core(alpha_deg: float, drop_m: float, mass_kg: float, motion: SuddenStop, t_end_s: float,
             grid_s: float, g_mps2: float = 9.81) -> CoreRun:
    from ..physics.simulation import Simulation

    geo = two_string(alpha_deg, drop_m)
    sim = Simulation(Scenario(geometry=geo, mass_kg=mass_kg, strings=RigidStrings(), gravity_mps2=g_mps2),
                     FunctionSupport(motion.accel, gravity_mps2=g_mps2, breaks_s=motion.breaks_s))
    n = int(round(t_end_s / grid_s))
    ts, xs, zs = [], [], []
    jumps: list[list[float]] = []
    snap = sim.snapshot()
    for k in range(n + 1):
        if k > 0:
            snap = sim.advance_to(k * grid_s)
        for e in snap.events:
            if e.kind == EventKind.FREE_FLIGHT:
                jumps.append([e.t_s, math.inf])
            elif e.kind in (EventKind.IMPACT, EventKind.TAUT) and jumps and jumps[-1][1] == math.inf:
                jumps[-1][1] = e.t_s
        ts.append(k * grid_s)
        xs.append(snap.position_m[0])
        zs.append(snap.position_m[2])
    return CoreRun(tuple(ts), tuple(xs), tuple(zs), tuple((a, b) for a, b in jumps))


@dataclass(frozen=True)
class ConvergenceRow:
    dt_s: float
    max_position_error_m: float
    jumps_found: int
    jumps_in_core: int
    jump_start_errors_s: tuple[float, ...]   # Euler minus core, per matched jump
    jump_end_errors_s: tuple[float, ...]
    skipped_jumps: int
    extra_jumps: int

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


#: The core is sampled this often (the comparison grid is a multiple of it).
CORE_SAMPLE_S = 0.01
#: An Euler jump starting within this time of a core jump is the same jump (mistimed, not new).
JUMP_MATCH_WINDOW_S = 0.25


def match_jumps(core: Sequence[tuple[float, float]], euler: Sequence[tuple[float, float]], *,
                window_s: float) -> tuple[list[tuple[tuple[float, float], tuple[float, float]]], int, int]:
    """Pair each core jump with the unused Euler jump starting nearest it (within ``window_s``).

    Returns (pairs, skipped: core jumps with no partner, extra: Euler jumps with none).
    """
    used: set[int] = set()
    pairs = []
    for c in core:
        best, best_d = -1, window_s
        for k, e in enumerate(euler):
            d = abs(e[0] - c[0])
            if k not in used and d <= best_d:
                best, best_d = k, d
        if best >= 0:
            used.add(best)
            pairs.append((c, euler[best]))
    return pairs, len(core) - len(pairs), len(euler) - len(used)


def convergence_study(*, alpha_deg: float = 10.0, drop_m: float = 1.0, mass_kg: float = 1.0,
                      motion: SuddenStop | None = None, t_end_s: float = 5.0, dts_s: Sequence[float] = DTS_S,
                      g_mps2: float = 9.81, grid_s: float = 0.1,
                      runs_out: list[Any] | None = None) -> tuple[CoreRun, list[ConvergenceRow]]:
    """Error against dt of the thesis's forward Euler on the sudden-stop case, the core as reference.

    Positions are compared every ``grid_s`` (each dt must divide it: a common sampling grid).
    The Euler runs are appended to ``runs_out`` when given (for the figure).
    """
    motion = motion or SuddenStop()
    grid = grid_s
    for dt in dts_s:
        ratio = grid / dt
        if not (dt > 0 and abs(ratio - round(ratio)) < 1e-9):
            raise ConfigError('dts_s', list(dts_s), f'steps > 0 that divide grid_s = {grid_s} s')
    core_step = CORE_SAMPLE_S
    core_stride = int(round(grid / core_step))
    if abs(grid / core_step - core_stride) > 1e-9:
        raise ConfigError('grid_s', grid_s, f'a multiple of {core_step} s')
    core = run_core(alpha_deg, drop_m, mass_kg, motion, t_end_s, core_step, g_mps2)
    rows = []
    for dt in dts_s:
        run = run_thesis_euler(math.radians(alpha_deg), drop_m, mass_kg, motion.accel, t_end_s, dt, g_mps2=g_mps2)
        if runs_out is not None:
            runs_out.append(run)
        stride = int(round(grid / dt))
        err = 0.0
        for j, (xc, zc) in enumerate(zip(core.x_m[::core_stride], core.z_m[::core_stride], strict=True)):
            i = j * stride
            if i < len(run.x_m):
                err = max(err, math.hypot(run.x_m[i] - xc, run.z_m[i] - zc))
        pairs, skipped, extra = match_jumps(core.jumps, run.jumps, window_s=JUMP_MATCH_WINDOW_S)
        starts = tuple(e[0] - c[0] for c, e in pairs)
        ends = tuple(e[1] - c[1] for c, e in pairs if math.isfinite(e[1]) and math.isfinite(c[1]))
        rows.append(ConvergenceRow(dt_s=dt, max_position_error_m=err, jumps_found=len(run.jumps),
                                   jumps_in_core=len(core.jumps), jump_start_errors_s=starts,
                                   jump_end_errors_s=ends, skipped_jumps=skipped, extra_jumps=extra))
    return core, rows
