"""Physics-core benchmark: simulated seconds per CPU second, with the accuracy reached.

    python bench/bench_physics.py [--duration 600] [--cases a,b,c]

(a) one string, 85 deg amplitude, fixed support: accuracy = phase error against the exact
    elliptic period (time error of the final state) and energy drift;
(b) the V (alpha 10 deg, drop 1 m) driven by a periodic in-plane acceleration of 2.5 m/s^2
    (above its stability limit g tan(alpha) = 1.73 m/s^2) so that it keeps switching:
    accuracy = largest event-time difference against a run at 4x tighter tolerance over 20 s; beside it
    the thesis's own method (forward Euler, dt = 1 ms, Program_3) and its switch-time error;
(c) the four-string suspension (H 2 m, L_front 2 m, L_side 1 m, 500 kg) on elastic steel-wire
    slings (EA 2e7 N, damping ratio 0.05) under a three-frequency support motion: accuracy =
    largest position difference against a run at 100x tighter tolerance over the first 60 s.
Goals (issue 2): (a) >= 2000, (b) >= 1000 with event times <= 1e-9 s, (c) >= 200.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from multistring_sim.analysis.thesis_euler import run_thesis_euler
from multistring_sim.config import scenario_from_mapping
from multistring_sim.physics import geometry
from multistring_sim.physics.kinematics import FunctionSupport
from multistring_sim.physics.model import ElasticStrings, EventKind, RigidStrings, Scenario
from multistring_sim.physics.simulation import IntegratorSettings, Simulation

G = 9.81


def _cpu(fn):
    t0 = time.process_time()
    out = fn()
    return out, time.process_time() - t0


def case_a(duration_s: float) -> None:
    from scipy.special import ellipk
    L, amp = 1.0, math.radians(85.0)
    v0 = math.sqrt(2 * G * L * (1 - math.cos(amp)))
    one = [{'name': 's1', 'anchor_m': [0, 0, 0], 'rest_length_m': L}]
    raw = {'geometry': {'preset': 'custom', 'strings': one},
           'mass_kg': 1.0, 'initial': {'position_m': [0.0, 0.0, -L], 'velocity_mps': [v0, 0.0, 0.0]}}
    cfg = scenario_from_mapping(raw)
    period = 4 * math.sqrt(L / G) * float(ellipk(math.sin(amp / 2) ** 2))
    n = int(duration_s // period)
    for closed in (True, False):
        settings = IntegratorSettings(closed_form_flows=closed)
        sim = Simulation(cfg.scenario, cfg.motion, settings)
        # 100 calls, as a node or a sweep would make them.
        snap, cpu = _cpu(lambda sim=sim: [sim.advance_to(k * n * period / 100) for k in range(1, 101)][-1])
        dt = math.hypot(snap.position_m[0], snap.position_m[2] + L) / v0
        e = 0.5 * v0 ** 2 - G * L
        e_end = 0.5 * snap.speed_mps ** 2 + G * snap.position_m[2]
        drift = abs(e_end - e) / (G * L * (1 - math.cos(amp)))
        how = 'closed-form flow' if closed else 'DOP853 only     '
        print(f'(a) one string 85 deg, {n * period:.0f} s, {how}: {n * period / max(cpu, 1e-9):9.0f} sim s / CPU s '
              f'(cpu {cpu:.3f} s); time error after {n} periods {dt:.2e} s '
              f'({dt / (n * period):.1e} of the elapsed time); energy drift {drift:.1e}')


def _driven_v(rtol: float) -> tuple[Simulation, FunctionSupport]:
    amp, period = 2.5, 2.0
    motion = FunctionSupport(lambda t: (amp * math.sin(2 * math.pi * t / period), 0.0, 0.0))
    scen = Scenario(geometry.two_string(10.0, 1.0), 1.0, RigidStrings(0.0))
    return Simulation(scen, motion, IntegratorSettings(rtol=rtol, atol=rtol)), motion


def case_b(duration_s: float) -> None:
    sim, _ = _driven_v(1e-13)
    snap, cpu = _cpu(lambda: sim.advance_to(duration_s))
    ev = [e for e in snap.events if e.kind in (EventKind.IMPACT, EventKind.SLACK)]
    # Reference at a 4x tighter tolerance (DOP853's floor is rtol 2.2e-14) over the first 20 s:
    # the driven V above its limit is chaotic, so any two runs part ways eventually.
    window = min(duration_s, 20.0)
    ref, _ = _driven_v(2.5e-14)
    ref_ev = [e for e in ref.advance_to(window).events if e.kind in (EventKind.IMPACT, EventKind.SLACK)]
    ours = [e for e in ev if e.t_s <= window]
    n = min(len(ours), len(ref_ev))
    same = all(a.kind == b.kind and a.string == b.string for a, b in zip(ours[:n], ref_ev[:n], strict=True))
    worst = max(abs(a.t_s - b.t_s) for a, b in zip(ours[:n], ref_ev[:n], strict=True)) if n else float('nan')
    impacts = [e for e in ev if e.kind is EventKind.IMPACT]
    print(f'(b) driven V alpha 10 deg, {duration_s:.0f} s: {duration_s / cpu:8.0f} sim s / CPU s '
          f'(cpu {cpu:.2f} s); {len(impacts)} impacts; event times vs a 4x tighter run over the first '
          f'{window:.0f} s ({n} events, same sequence: {same}): max diff {worst:.1e} s')
    # The thesis's forward Euler at 1 ms over the same window.
    accel = lambda t: (2.5 * math.sin(math.pi * t), 0.0, 0.0)  # noqa: E731
    run, cpu_e = _cpu(lambda: run_thesis_euler(math.radians(10.0), 1.0, 1.0, accel, duration_s, 0.001))
    ref_sw = [e.t_s for e in ref_ev if e.kind is EventKind.IMPACT]
    eu_sw = [t for t in run.switches_s if t <= window]
    k = min(10, len(ref_sw), len(eu_sw))
    err = max(abs(a - b) for a, b in zip(eu_sw[:k], ref_sw[:k], strict=True)) if k else float('nan')
    print(f'    thesis forward Euler dt 1 ms, {duration_s:.0f} s: {duration_s / cpu_e:8.0f} sim s / CPU s '
          f'(cpu {cpu_e:.2f} s); {len(run.switches_s)} switches; first {k} switch times off by up to '
          f'{err:.1e} s; switches in the first {window:.0f} s: Euler {len(eu_sw)}, exact {len(ref_sw)}')


def _four_elastic(rtol: float) -> Simulation:
    def accel(t: float) -> tuple[float, float, float]:
        return (0.8 * math.sin(2 * math.pi * t / 7.0) + 0.3 * math.sin(2 * math.pi * t / 3.1 + 1.0),
                0.6 * math.sin(2 * math.pi * t / 9.0 + 0.5),
                1.2 * math.sin(2 * math.pi * t / 6.0) + 0.4 * math.sin(2 * math.pi * t / 2.3 + 2.0))
    geo = geometry.four_string(2.0, 2.0, 1.0)
    scen = Scenario(geo, 500.0, ElasticStrings(2e7, 0.05))
    return Simulation(scen, FunctionSupport(accel), IntegratorSettings(rtol=rtol, atol=rtol))


def case_c(duration_s: float) -> None:
    for rtol in (1e-9, 1e-8):
        sim = _four_elastic(rtol)
        snap, cpu = _cpu(lambda sim=sim: sim.advance_to(duration_s))
        window = min(duration_s, 60.0)
        a, b = _four_elastic(rtol), _four_elastic(rtol / 100)
        worst = 0.0
        for k in range(1, int(window * 10) + 1):
            pa, pb = a.advance_to(k / 10).position_m, b.advance_to(k / 10).position_m
            worst = max(worst, float(np.max(np.abs(np.subtract(pa, pb)))))
        peak = max(sim.peak_tension_n.values())
        print(f'(c) four-string elastic (EA 2e7 N, zeta 0.05, 500 kg), {duration_s:.0f} s, rtol {rtol:g}: '
              f'{duration_s / cpu:8.0f} sim s / CPU s (cpu {cpu:.2f} s); {sim.events_total} events; '
              f'peak tension {peak:.0f} N; position vs 100x tighter run over {window:.0f} s: max diff {worst:.1e} m')


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--duration', type=float, default=600.0)
    p.add_argument('--cases', default='a,b,c')
    args = p.parse_args()
    cases = {'a': case_a, 'b': case_b, 'c': case_c}
    for c in args.cases.split(','):
        cases[c](args.duration)


if __name__ == '__main__':
    main()
