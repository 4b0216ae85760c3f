"""Cost of the rigid strings' complementarity problems, and of whole runs, against the number of strings.

    python bench/bench_lcp_scaling.py [--strings 2,4,8,16,32] [--duration 3] [--enum-max 12]

(1) CPU time per solve of the least-norm LCP (physics/lcp.py): the 2^N enumeration (only up to
    --enum-max strings) against the dual active-set method, on two problems per N:
    "rest": the tension problem of a load at rest under N strings on a circle, all pulling
            (the rest mode's problem; eq. 3.9 generalised);
    "impact": the impulse problem of the load hitting its N strings with a sideways velocity,
            only some of them taking an impulse (the active-set path proper).
(2) Simulated seconds per CPU second of a 100 kg load hung by N custom strings (anchors on a
    circle of radius 1 m, load 2 m below its centre) under a support driven sideways by
    a = A sin(2 pi t / 2 s): rigid strings (A = 2 m/s^2: the load stays at rest and the rest
    mode solves the tension LCP at every scan; A = 8 m/s^2: strings go slack and are caught
    again, the impact LCP at every catch), and elastic steel slings (EA 2e7 N, damping ratio
    0.05, A = 2 m/s^2).  The rigid runs are made with each solver set in turn as Simulation's
    (the enumeration only up to --enum-max-runs strings: at 2^N solves it takes minutes beyond).
CPU time is time.process_time; the figures depend on the machine and its load (print uptime).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Callable
from types import ModuleType

import numpy as np

from multistring_sim.physics import geometry, lcp
from multistring_sim.physics.kinematics import FunctionSupport
from multistring_sim.physics.model import ElasticStrings, RigidStrings, Scenario
from multistring_sim.physics.simulation import Simulation

G_MPS2 = 9.81
RADIUS_M = 1.0
DEPTH_M = 2.0
MASS_KG = 100.0


def _anchors(n: int) -> np.ndarray:
    ang = 2.0 * math.pi * (np.arange(n) + 0.5) / n
    return np.c_[RADIUS_M * np.cos(ang), RADIUS_M * np.sin(ang), np.zeros(n)]


def rest_problem(n: int) -> tuple[np.ndarray, np.ndarray, float]:
    """Tensions of the load at rest, slightly off centre, under a sideways support acceleration."""
    x = np.array([0.05, 0.02, -DEPTH_M])
    d = x - _anchors(n)
    N = d / np.linalg.norm(d, axis=1, keepdims=True)
    f = np.array([-1.0, 0.5, -G_MPS2])
    b = MASS_KG * (N @ f)
    return N @ N.T, -b, 1e-10 * MASS_KG * (G_MPS2 + float(np.abs(b).max()) / MASS_KG + 1.0)


def impact_problem(n: int) -> tuple[np.ndarray, np.ndarray, float]:
    """Impulses of the load on the circle's strings hit with 1 m/s sideways and 0.3 m/s down."""
    x = np.array([0.05, 0.02, -DEPTH_M])
    d = x - _anchors(n)
    N = d / np.linalg.norm(d, axis=1, keepdims=True)
    nv = N @ np.array([1.0, 0.3, -0.3])
    return N @ N.T / MASS_KG, -nv, 1e-12 * (1.0 + float(np.abs(nv).max()))


def per_solve_s(solver: Callable[..., np.ndarray], problem: tuple[np.ndarray, np.ndarray, float],
                budget_s: float = 0.3) -> float:
    G, q, tol = problem
    reps, total = 0, 0.0
    while total < budget_s and reps < 10000:
        t0 = time.process_time()
        solver(G, q, tol)
        total += time.process_time() - t0
        reps += 1
    return total / reps


def solve_table(strings: list[int], enum_max: int) -> None:
    print(f'(1) CPU per LCP solve (us); enumeration only up to {enum_max} strings')
    print(f'{"N":>4} | {"rest: enum":>12} {"active set":>11} {"ratio":>9} | '
          f'{"impact: enum":>12} {"active set":>11} {"ratio":>9} {"pulling":>8}')
    for n in strings:
        cells = []
        for make in (rest_problem, impact_problem):
            prob = make(n)
            new = per_solve_s(lcp.solve_lcp_min_norm_active_set, prob)
            if n <= enum_max:
                ref = lcp.solve_lcp_min_norm_enumerated(*prob)
                assert np.allclose(ref, lcp.solve_lcp_min_norm_active_set(*prob), rtol=1e-9, atol=1e-12)
                old = per_solve_s(lcp.solve_lcp_min_norm_enumerated, prob, budget_s=0.5)
                cells.append(f'{old * 1e6:12.1f} {new * 1e6:11.1f} {old / new:8.1f}x')
            else:
                cells.append(f'{"-":>12} {new * 1e6:11.1f} {"-":>9}')
        pulling = int((lcp.solve_lcp_min_norm_active_set(*impact_problem(n)) > 0).sum())
        print(f'{n:4d} | {cells[0]} | {cells[1]} {pulling:8d}')


def _scenario(n: int, elastic: bool) -> Scenario:
    anchors = [tuple(float(c) for c in a) for a in _anchors(n)]
    length_m = math.hypot(RADIUS_M, DEPTH_M)
    geo = geometry.custom([f's{i + 1}' for i in range(n)], anchors, [length_m] * n)
    strings = ElasticStrings(2e7, 0.05) if elastic else RigidStrings(0.0)
    return Scenario(geo, MASS_KG, strings)


def sim_rate(n: int, elastic: bool, accel_mps2: float, duration_s: float) -> tuple[float, int]:
    """Simulated s per CPU s of ``duration_s`` under a = A sin(pi t), and the events seen."""
    motion = FunctionSupport(lambda t: (accel_mps2 * math.sin(math.pi * t), 0.0, 0.0))
    sim = Simulation(_scenario(n, elastic), motion)
    t0 = time.process_time()
    events = 0
    for k in range(1, 11):
        events += len(sim.advance_to(duration_s * k / 10).events)
    return duration_s / (time.process_time() - t0), events


def _solver_users() -> list[ModuleType]:
    """The physics modules that imported ``solve_lcp_min_norm`` (forces, impacts, simulation...)."""
    return [m for name, m in sorted(sys.modules.items())
            if name.startswith('multistring_sim.physics.') and name != lcp.__name__
            and callable(getattr(m, 'solve_lcp_min_norm', None))]


def _with_solver(solver: Callable[..., np.ndarray], run: Callable[[], tuple[float, int]]) -> tuple[float, int]:
    """Run with every physics module's LCP solver set to ``solver``, then restore them."""
    users = _solver_users()
    wired = [m.solve_lcp_min_norm for m in users]
    for m in users:
        m.solve_lcp_min_norm = solver
    try:
        return run()
    finally:
        for m, f in zip(users, wired, strict=True):
            m.solve_lcp_min_norm = f


def run_table(strings: list[int], duration_s: float, enum_max: int) -> None:
    users = ', '.join(m.__name__.rsplit('.', 1)[-1] for m in _solver_users())
    print(f'\n(2) simulated s per CPU s over {duration_s:g} s [events]; rigid runs with the active-set '
          f'solver and, up to {enum_max} strings, with the enumeration (swapped in: {users})')
    head = ['rigid A=2 active set', 'enumeration', 'rigid A=8 active set', 'enumeration', 'elastic A=2']
    print(f'{"N":>4} | ' + ' | '.join(f'{h:>20}' for h in head))
    for n in strings:
        cells = []
        for accel in (2.0, 8.0):
            for solver in (lcp.solve_lcp_min_norm_active_set, lcp.solve_lcp_min_norm_enumerated):
                if solver is lcp.solve_lcp_min_norm_enumerated and n > enum_max:
                    cells.append(f'{"-":>20}')
                    continue
                rate, events = _with_solver(solver, lambda a=accel, k=n: sim_rate(k, False, a, duration_s))
                cells.append(f'{rate:12.3g} [{events:5d}]')
        rate, events = sim_rate(n, True, 2.0, duration_s)
        cells.append(f'{rate:12.3g} [{events:5d}]')
        print(f'{n:4d} | ' + ' | '.join(cells), flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--strings', default='2,4,8,16,32')
    parser.add_argument('--duration', type=float, default=3.0, help='simulated s per run')
    parser.add_argument('--enum-max', type=int, default=12, help='largest N solved by enumeration')
    parser.add_argument('--enum-max-runs', type=int, default=8, help='largest N run with the enumeration')
    parser.add_argument('--no-runs', action='store_true', help='only the per-solve table')
    args = parser.parse_args()
    strings = [int(s) for s in args.strings.split(',')]
    solve_table(strings, args.enum_max)
    if not args.no_runs:
        run_table(strings, args.duration, args.enum_max_runs)


if __name__ == '__main__':
    main()
