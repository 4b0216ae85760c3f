"""Sweep throughput and the cost of one hour of irregular sea (issue 6 benchmark).

Prints:

1. sweep throughput, in simulated seconds per wall second, of a reduced davit-rescue-boat sweep
   (the shipped example's scenario: rigid four slings, 1500 kg; 2 Hs x 2 Tp x 2 seeds, 30 s
   each) with 1 and 2 local workers and with the Dask executor on a 2-worker LocalCluster;
2. the cost of one hour of irregular sea (Hs 2.5 m, Tp 9 s, 60 deg off the bow, davit head
   lever arm) for the rigid V (alpha 30 deg, drop 2 m, 500 kg) and for the elastic four-string
   (EA 2e7 N, zeta 0.05): each run is given a wall-time budget (``--budget-s``, default 300 s);
   when the hour does not finish within it, the simulated time reached and the rate are printed
   and the hour's cost is extrapolated from that rate (said so in the output).  Each run is a
   fresh process that compiles (or loads from numba's cache) the physics first (``jit.warm_up``,
   its seconds printed) and then times the hour in wall and CPU seconds of that process alone;
   ``--steppers auto,scipy`` runs each case once per stepper (``IntegratorSettings.stepper``) in
   the same run and prints the CPU-time ratio and whether the event counts and peaks agree.

Run:  python bench/bench_motion_sweep.py [--budget-s 300] [--skip-dask] [--skip-sweep] [--steppers auto,scipy]
"""

from __future__ import annotations

import argparse
import dataclasses
import io
import multiprocessing as mp
import tempfile
import time
from pathlib import Path

from multistring_sim.app import sweep as sw
from multistring_sim.config import scenario_from_mapping
from multistring_sim.physics.simulation import STEPPERS, Simulation

SEA = {'profile': 'irregular_sea', 'hs_m': 2.5, 'tp_s': 9.0, 'heading_deg': 120.0, 'seed': 1,
       'lever_arm_m': [-12.0, 7.0, 10.0], 'n_frequencies': 128}

SWEEP = {
    'name': 'bench',
    'scenario': str(sw.SHIPPED_SPECS['davit_rescue_boat'].parent / 'davit_rescue_boat.yaml'),
    'duration_s': 30.0,
    'sample_dt_s': 0.05,
    'sea': {'hs_m': [1.0, 3.0], 'tp_s': [6.0, 10.0], 'heading_deg': [120.0], 'lever_arm_m': [-12.0, 7.0, 10.0],
            'n_frequencies': 128},
    'seeds': [1, 2],
    'criteria': {'safe_working_load_n': 9000.0},
}

HOUR_CASES = {
    'rigid V (alpha 30 deg, drop 2 m, 500 kg)': {
        'geometry': {'preset': 'two_string', 'alpha_deg': 30.0, 'drop_m': 2.0}, 'mass_kg': 500.0},
    'elastic four-string (H 3 m, 2.2 x 4.5 m, 1500 kg, EA 2e7 N, zeta 0.05)': {
        'geometry': {'preset': 'four_string', 'height_m': 3.0, 'length_front_m': 2.2, 'length_side_m': 4.5},
        'mass_kg': 1500.0, 'strings': {'model': 'elastic', 'axial_stiffness_n': 2.0e7, 'damping_ratio': 0.05}},
}


def sweep_throughput(skip_dask: bool) -> None:
    spec = sw.sweep_spec_from_mapping(SWEEP)
    sim_total = sum(c.duration_s for c in spec.cases)
    print(f'1. sweep: {len(spec.cases)} cases x {SWEEP["duration_s"]:g} s = {sim_total:g} simulated s')
    runs: list[tuple[str, dict]] = [('local, 1 worker', {'workers': 1}), ('local, 2 workers', {'workers': 2})]
    cluster = client = None
    if not skip_dask:
        import distributed
        cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                           dashboard_address=None, host='127.0.0.1')
        client = distributed.Client(cluster)
        runs.append(('dask LocalCluster, 2 workers', {'scheduler': client}))
    tables = []
    try:
        for name, kw in runs:
            with tempfile.TemporaryDirectory() as d:
                t0 = time.perf_counter()
                res = sw.run_sweep(spec, d, progress_stream=io.StringIO(), **kw)
                wall = time.perf_counter() - t0
                tables.append(Path(d, 'results.csv').read_bytes())
            print(f'   {name:30s} wall {wall:7.1f} s   {sim_total / wall:7.2f} simulated s per wall s'
                  f'   ({res.computed} computed, {len(res.failures)} failed)')
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    print(f'   tables identical across executors: {all(t == tables[0] for t in tables)}')


def _hour_worker(raw: dict, stepper: str, queue: mp.Queue) -> None:  # type: ignore[type-arg]
    from multistring_sim.physics import jit
    w0 = time.perf_counter()
    jit.warm_up()
    queue.put(('warm', time.perf_counter() - w0))
    cfg = scenario_from_mapping({**raw, 'support': SEA})
    sim = Simulation(cfg.scenario, cfg.motion, dataclasses.replace(cfg.settings, stepper=stepper))
    t0, c0 = time.perf_counter(), time.process_time()
    t_sim = 0.0
    while t_sim < 3600.0:
        t_sim = min(3600.0, t_sim + 0.5)
        sim.advance_to(t_sim)
        queue.put((t_sim, time.perf_counter() - t0, time.process_time() - c0, sim.events_total,
                   max(sim.peak_tension_n.values())))


def hour_cost(budget_s: float, steppers: list[str]) -> None:
    print(f'2. one hour of irregular sea (Hs {SEA["hs_m"]} m, Tp {SEA["tp_s"]} s, heading {SEA["heading_deg"]} deg), '
          f'wall budget {budget_s:g} s per run (the run is stopped at the budget), steppers {", ".join(steppers)}')
    for name, raw in HOUR_CASES.items():
        done: dict[str, tuple[float, float, float, int, float]] = {}
        for stepper in steppers:
            r = _hour_run(name, raw, stepper, budget_s)
            if r is not None:
                done[stepper] = r
        if len(done) > 1:
            (s0, r0), *rest = done.items()
            for s1, r1 in rest:
                print(f'   {name}: CPU {s1} / {s0} = {r1[2] / r0[2]:.2f} x; events {r0[3]} vs {r1[3]}, '
                      f'peak tension {r0[4]:.6g} vs {r1[4]:.6g} N (relative difference '
                      f'{abs(r1[4] - r0[4]) / max(abs(r0[4]), 1e-300):.1e})')


def _hour_run(name: str, raw: dict, stepper: str, budget_s: float) -> tuple[float, float, float, int, float] | None:
    """One case on one stepper in a fresh process; the last progress tuple when the hour finished."""
    queue: mp.Queue = mp.Queue()  # type: ignore[type-arg]
    proc = mp.Process(target=_hour_worker, args=(raw, stepper, queue), daemon=True)
    t0 = time.perf_counter()
    proc.start()
    last: tuple = (0.0, 0.0, 0.0, 0, 0.0)
    warm_s = float('nan')
    while True:
        left = budget_s - (time.perf_counter() - t0)
        if left <= 0:
            break
        try:
            msg = queue.get(timeout=min(left, 1.0))
        except Exception:  # noqa: BLE001 - queue.Empty
            if not proc.is_alive():
                break
            continue
        if msg[0] == 'warm':
            warm_s = msg[1]
            continue
        last = msg
        if last[0] >= 3600.0:
            break
    wall_total = time.perf_counter() - t0
    if proc.is_alive():
        proc.terminate()
    proc.join()
    t_sim, wall, cpu, events, peak = last
    label = f'{name} [{stepper}]'
    if t_sim >= 3600.0:
        print(f'   {label}: 3600 s simulated in {wall:.1f} s wall, {cpu:.1f} s CPU '
              f'({t_sim / cpu:.1f} simulated s per CPU s), {events} events, peak tension {peak:.0f} N '
              f'(warm-up before the timing {warm_s:.2f} s)', flush=True)
        return last
    if t_sim > 0:
        rate = t_sim / cpu
        print(f'   {label}: NOT FINISHED within {budget_s:g} s: {t_sim:g} s simulated '
              f'({rate:.3g} simulated s per CPU s); the hour extrapolates to {3600.0 / rate:.3g} s CPU', flush=True)
    else:
        print(f'   {label}: NOT FINISHED: not even 0.5 s simulated in {wall_total:.0f} s wall '
              f'(exit code {proc.exitcode})', flush=True)
    return None


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument('--budget-s', type=float, default=300.0)
    ap.add_argument('--skip-dask', action='store_true')
    ap.add_argument('--skip-sweep', action='store_true')
    ap.add_argument('--skip-hour', action='store_true')
    ap.add_argument('--steppers', default='auto',
                    help="comma-separated IntegratorSettings.stepper values for the hour, e.g. 'auto,scipy'")
    a = ap.parse_args()
    steppers = [s.strip() for s in a.steppers.split(',') if s.strip()]
    bad = [s for s in steppers if s not in STEPPERS]
    if bad or not steppers:
        ap.error(f'--steppers {a.steppers!r}: each must be one of {", ".join(STEPPERS)}')
    if not a.skip_sweep:
        sweep_throughput(a.skip_dask)
    if not a.skip_hour:
        hour_cost(a.budget_s, steppers)


if __name__ == '__main__':
    main()
