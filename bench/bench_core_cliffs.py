"""The physics core's former cliffs (issue 10 item 7): CPU figures, printed.

    python bench/bench_core_cliffs.py [--hours 1]

1. the V (alpha 10 deg, drop 1 m, 1 kg) released from 18 deg with restitution r = 0, 0.0086,
   0.1: CPU s per simulated s over 10 s (goal for r = 0.0086: <= 0.03), and the largest event-time
   difference against a run at 4x tighter tolerance (events exact: <= 1e-9 s);
2. the davit four-string (rigid, 1500 kg) at rest under a fixed and a constant support: simulated
   s per CPU s over ``--hours`` of simulated time in 60 calls (goal >= 10,000), and the same at
   the node's cadence (100 Hz calls, 60 s), where the per-call cost dominates;
3. the davit sweep case that livelocked (irregular sea Hs 3 m, Tp 6 s, heading 120 deg, seed 2)
   advanced at the sweep's call times 30 k / 600 s to 60 s: CPU s.
"""

from __future__ import annotations

import argparse
import time

from multistring_sim.config import scenario_from_mapping
from multistring_sim.motion.profiles import build_support
from multistring_sim.physics import geometry
from multistring_sim.physics.model import RigidStrings, Scenario
from multistring_sim.physics.simulation import IntegratorSettings, Simulation

# the sea of the former livelock: the synthetic davit vessel it was found on (on the BEM table, davit_vessel
# since 2026-12-24, the davit head moves less and the four slings stay taut: no event to replay)
DAVIT_SEA = {'profile': 'irregular_sea', 'hs_m': 3.0, 'tp_s': 6.0, 'heading_deg': 120.0, 'seed': 2,
             'lever_arm_m': [-12.0, 7.0, 10.0], 'n_frequencies': 128, 'rao_table': 'davit_vessel_synthetic'}


def _released_v(r: float, tol: float) -> Simulation:
    cfg = scenario_from_mapping({'geometry': {'preset': 'two_string', 'alpha_deg': 10.0, 'drop_m': 1.0},
                                 'mass_kg': 1.0, 'strings': {'model': 'rigid', 'restitution': r},
                                 'initial': {'swing_angle_deg': 18.0}})
    return Simulation(cfg.scenario, cfg.motion, IntegratorSettings(rtol=tol, atol=tol))


def v_restitution() -> None:
    for r in (0.0, 0.0086, 0.1):
        sim = _released_v(r, 1e-13)
        t0 = time.process_time()
        ev = sim.advance_to(10.0).events
        cpu = time.process_time() - t0
        ref = _released_v(r, 2.5e-14).advance_to(10.0).events
        same = [(e.kind, e.string) for e in ev] == [(e.kind, e.string) for e in ref]
        dt = max((abs(a.t_s - b.t_s) for a, b in zip(ev, ref, strict=False)), default=0.0)
        print(f'1. V released from 18 deg, r = {r:<6g}: {cpu / 10.0:.4f} CPU s per simulated s '
              f'({len(ev)} events in 10 s; same sequence as a 4x tighter run: {same}, '
              f'largest event-time difference {dt:.1e} s)')


def davit(motion) -> Simulation:
    return Simulation(Scenario(geometry.four_string(3.0, 2.2, 4.5), 1500.0, RigidStrings(0.0)), motion)


def davit_at_rest(hours: float) -> None:
    for spec in ({'profile': 'fixed'}, {'profile': 'constant', 'accel_mps2': [0.5, 0.2, 0.0]}):
        duration = 3600.0 * hours
        sim = davit(build_support(spec, 9.81))
        t0 = time.process_time()
        for k in range(1, 61):
            sim.advance_to(duration * k / 60)
        cpu = time.process_time() - t0
        sim = davit(build_support(spec, 9.81))
        t1 = time.process_time()
        for k in range(1, 6001):
            sim.advance_to(k / 100.0)
        cpu_node = time.process_time() - t1
        print(f'2. davit four-string at rest, {spec["profile"]:8s} support: {duration / cpu:10.0f} simulated s '
              f'per CPU s ({duration:g} s in 60 calls); {60.0 / cpu_node:8.0f} at 100 Hz calls '
              f'({1e6 * cpu_node / 6000:.1f} us per call)')


def davit_livelock() -> None:
    sim = davit(build_support(DAVIT_SEA, 9.81))
    t0 = time.process_time()
    for k in range(1, 1201):
        sim.advance_to(30.0 * k / 600)
    cpu = time.process_time() - t0
    print(f'3. davit sweep case 5 (former livelock at 22.0822 s) to 60 s: {cpu:.2f} CPU s '
          f'({60.0 / cpu:.1f} simulated s per CPU s, {sim.events_total} events)')


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--hours', type=float, default=1.0, help='simulated hours of the rest case (default 1)')
    args = ap.parse_args()
    v_restitution()
    davit_at_rest(args.hours)
    davit_livelock()


if __name__ == '__main__':
    main()
