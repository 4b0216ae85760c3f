"""Physics-core benchmark: simulated seconds per CPU second, with the accuracy reached.

    python bench/bench_physics.py [--duration 600] [--cases a,b,c,d,e]

(a) one string, 85 deg amplitude, fixed support: accuracy = phase error against the exact
    elliptic period (time error of the final state) and energy drift;
(b) the V (alpha 10 deg, drop 1 m) driven by a periodic in-plane acceleration of 2.5 m/s^2
    (``sine`` profile, period 2 s; above its stability limit g tan(alpha) = 1.73 m/s^2) so that
    it keeps switching, on the compiled kernel and on the scipy path in the same run (their
    ratio printed): accuracy = largest event-time difference against a run at 4x tighter
    tolerance over 20 s, and the kernel's against the scipy path's; beside it the thesis's own
    method (forward Euler, dt = 1 ms, Program_3) and its switch-time error;
(c) the four-string suspension (H 2 m, L_front 2 m, L_side 1 m, 500 kg) on elastic steel-wire
    slings (EA 2e7 N, damping ratio 0.05) under a three-axis sine support motion (periods 7, 9,
    6 s), kernel and scipy path: accuracy = largest position difference against a run at 100x
    tighter tolerance over the first 60 s;
(d) a winch lowering and stopping a load on one fall (12 m paid out, 2 t, from a support heaving
    at 1.5 m/s^2, period 8 s): the drum pays out at 0.5 m/s (accel limit 0.5 m/s^2) for 20 s,
    then brakes at once, 10 s later pays out again, and so on; rigid (every brake an impact) and
    elastic (EA 1e8 N, zeta 0.02: every brake a snatch), kernel and scipy path;
(e) the hook preset (fall 6 m, hook 50 kg, four slings 2 m, 2 t) on elastic wires (EA 1e8 N, zeta
    0.02) from a davit head 12 m aft and 8 m up in an irregular sea (Hs 2.5 m, Tp 9 s), on
    physics/network.py on the compiled kernel (net_model.py) and on its scipy path (plain numpy, the first
    60 s at most), their ratio printed;
(f) the node's calls: 10 ms advances with the guards resolved at 1 ms (physics_rate_hz 1000), the step
    capped at 1 ms (``max_step_s``, the node before the guard interval) against the guard interval at
    1 ms (``guard_interval_s``, the step the tolerance's, at most 0.05 s), rtol = atol = 1e-13, on (b)'s
    driven V and (c)'s four-string: evaluations (DOP853's and the inner points' guards, as the work bound
    counts them) and CPU microseconds per whole advance_to (median, p99), their
    ratio, and the two runs' events against each other (same sequence, largest time difference).
Goals: (a) >= 2000; (b), (c) at rtol 1e-9 >= 1500 on the kernel (issue 11), event times <= 1e-9 s.
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Sequence

import numpy as np

from multistring_sim.analysis.thesis_euler import run_thesis_euler
from multistring_sim.config import scenario_from_mapping
from multistring_sim.motion.profiles import build_support
from multistring_sim.physics import geometry
from multistring_sim.physics.model import ElasticStrings, Event, EventKind, RigidStrings, Scenario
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


def _driven_v(rtol: float, stepper: str = 'kernel') -> Simulation:
    motion = build_support({'profile': 'sine', 'amplitude_mps2': [2.5, 0.0, 0.0], 'period_s': 2.0}, G)
    scen = Scenario(geometry.two_string(10.0, 1.0), 1.0, RigidStrings(0.0))
    return Simulation(scen, motion, IntegratorSettings(rtol=rtol, atol=rtol, stepper=stepper))


def _switches(events: Sequence[Event]) -> list[Event]:
    return [e for e in events if e.kind in (EventKind.IMPACT, EventKind.SLACK)]


def _event_diff(ours: Sequence[Event], ref: Sequence[Event]) -> tuple[int, bool, float]:
    n = min(len(ours), len(ref))
    same = all(a.kind == b.kind and a.string == b.string for a, b in zip(ours[:n], ref[:n], strict=True))
    worst = max(abs(a.t_s - b.t_s) for a, b in zip(ours[:n], ref[:n], strict=True)) if n else float('nan')
    return n, same, worst


def case_b(duration_s: float) -> None:
    window = min(duration_s, 20.0)
    rates = {}
    for stepper in ('scipy', 'kernel'):
        sim = _driven_v(1e-13, stepper)
        sim.advance_to(1e-3)  # compiled (or loaded from the cache) before the clock starts
        snap, cpu = _cpu(lambda sim=sim: sim.advance_to(duration_s))
        rates[stepper] = duration_s / cpu
        print(f'(b) driven V alpha 10 deg, {duration_s:.0f} s, {stepper:6s}: {rates[stepper]:8.0f} sim s / CPU s '
              f'(cpu {cpu:.2f} s); {sum(1 for e in snap.events if e.kind is EventKind.IMPACT)} impacts')
    print(f'    kernel / scipy path: x{rates["kernel"] / rates["scipy"]:.1f}')
    first = {s: _switches(_driven_v(1e-13, s).advance_to(window).events) for s in ('scipy', 'kernel')}
    n, same, worst = _event_diff(first['kernel'], first['scipy'])
    print(f'    kernel vs scipy path over the first {window:.0f} s: {n} events, same sequence: {same}, '
          f'max diff {worst:.1e} s')
    sim = _driven_v(1e-13)
    ev = _switches(sim.advance_to(duration_s).events)
    # Reference at a 4x tighter tolerance (DOP853's floor is rtol 2.2e-14) over the first 20 s:
    # the driven V above its limit is chaotic, so any two runs part ways eventually.
    ref_ev = _switches(_driven_v(2.5e-14).advance_to(window).events)
    n, same, worst = _event_diff([e for e in ev if e.t_s <= window], ref_ev)
    print(f'    kernel event times vs a 4x tighter run over the first {window:.0f} s ({n} events, '
          f'same sequence: {same}): max diff {worst:.1e} s')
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


def _four_elastic(rtol: float, stepper: str = 'kernel') -> Simulation:
    motion = build_support({'profile': 'sine', 'amplitude_mps2': [0.8, 0.6, 1.2], 'period_s': [7.0, 9.0, 6.0],
                            'phase_rad': [0.0, 0.5, 0.0]}, G)
    geo = geometry.four_string(2.0, 2.0, 1.0)
    scen = Scenario(geo, 500.0, ElasticStrings(2e7, 0.05))
    return Simulation(scen, motion, IntegratorSettings(rtol=rtol, atol=rtol, stepper=stepper))


def case_c(duration_s: float) -> None:
    rates = {}
    for stepper in ('scipy', 'kernel'):
        sim = _four_elastic(1e-9, stepper)
        sim.advance_to(1e-3)  # compiled (or loaded from the cache) before the clock starts
        _, cpu = _cpu(lambda sim=sim: sim.advance_to(duration_s))
        rates[stepper] = duration_s / cpu
        print(f'(c) four-string elastic, {duration_s:.0f} s, rtol 1e-09, {stepper:6s}: {rates[stepper]:8.0f} '
              f'sim s / CPU s (cpu {cpu:.2f} s); {sim.events_total} events')
    print(f'    kernel / scipy path: x{rates["kernel"] / rates["scipy"]:.1f}')
    for rtol in (1e-9, 1e-8):
        sim = _four_elastic(rtol)
        sim.advance_to(1e-3)
        snap, cpu = _cpu(lambda sim=sim: sim.advance_to(duration_s))
        window = min(duration_s, 60.0)
        a, b = _four_elastic(rtol), _four_elastic(rtol / 100)
        worst = 0.0
        for k in range(1, int(window * 10) + 1):
            pa, pb = a.advance_to(k / 10).position_m, b.advance_to(k / 10).position_m
            worst = max(worst, float(np.max(np.abs(np.subtract(pa, pb)))))
        peak = max(sim.peak_tension_n.values())
        print(f'(c) four-string elastic (EA 2e7 N, zeta 0.05, 500 kg), {duration_s:.0f} s, rtol {rtol:g}, kernel: '
              f'{duration_s / cpu:8.0f} sim s / CPU s (cpu {cpu:.2f} s); {sim.events_total} events; '
              f'peak tension {peak:.0f} N; position vs 100x tighter run over {window:.0f} s: max diff {worst:.1e} m')


def _winch_fall(elastic: bool, duration_s: float, stepper: str) -> Simulation:
    from multistring_sim.physics.winch import WinchCommand, WinchSpec
    motion = build_support({'profile': 'sine', 'amplitude_mps2': [0.0, 0.0, 1.5], 'period_s': 8.0}, G)
    spec = WinchSpec('main', 12.0, 1.0, 0.5, None)
    cmds = []
    t = 1.0
    while t < duration_s:
        cmds += [('main', WinchCommand(t, 0.5)), ('main', WinchCommand(t + 20.0, brake=True))]
        t += 30.0
    geo = geometry.custom(['fall'], [(0.0, 0.0, 0.0)], [12.0]).with_winches({'fall': 'main'})
    law = ElasticStrings(1e8, 0.02) if elastic else RigidStrings(0.0)
    scen = Scenario(geo, 2000.0, law, winches=(spec,), winch_commands=tuple(cmds))
    return Simulation(scen, motion, IntegratorSettings(stepper=stepper))


def case_d(duration_s: float) -> None:
    for elastic in (False, True):
        rates = {}
        for stepper in ('scipy', 'kernel'):
            sim = _winch_fall(elastic, duration_s, stepper)
            sim.advance_to(1e-3)  # compiled (or loaded from the cache) before the clock starts
            snaps, cpu = _cpu(lambda sim=sim: [sim.advance_to(duration_s * k / 100) for k in range(1, 101)])
            rates[stepper] = duration_s / cpu
            snap = snaps[-1]
            impacts = sum(1 for s in snaps for e in s.events if e.kind is EventKind.IMPACT)
            law = 'elastic' if elastic else 'rigid  '
            print(f'(d) winch lowering and braking one fall, {law}, {duration_s:.0f} s, '
                  f'{stepper:6s}: {rates[stepper]:8.0f} sim s / CPU s (cpu {cpu:.2f} s); {sim.events_total} events, '
                  f'{impacts} impacts; paid out {snap.winches[0].paid_out_m:.2f} m; peak tension '
                  f'{sim.peak_tension_n["fall"]:.0f} N')
        print(f'    kernel / scipy path: x{rates["kernel"] / rates["scipy"]:.1f}')


def case_e(duration_s: float) -> None:
    from multistring_sim.motion.irregular import irregular_sea
    from multistring_sim.physics.network import NetworkSimulation
    sea = irregular_sea(2.5, 9.0, lever_arm_m=(-12.0, 0.0, 8.0))
    geo = geometry.hook(6.0, 50.0, [2.0, 2.0, 2.0, 2.0])
    rates: dict[str, float] = {}
    for stepper in ('scipy', 'kernel'):
        sim = NetworkSimulation(Scenario(geo, 2000.0, ElasticStrings(1e8, 0.02)), sea, rtol=1e-9, atol=1e-9,
                                stepper=stepper)
        sim.advance_to(1e-3)  # (compiles or loads the kernel outside the timing)
        seconds = min(duration_s, 60.0) if stepper == 'scipy' else duration_s  # plain numpy: a minute is enough
        snaps, cpu = _cpu(lambda sim=sim, seconds=seconds: [sim.advance_to(seconds * k / 50) for k in range(1, 51)])
        rates[stepper] = seconds / cpu
        peak = float(sim.peak.max())
        print(f'(e) hook network, four elastic slings, irregular sea Hs 2.5 m Tp 9 s, {seconds:.0f} s, '
              f'{stepper:6s}: {rates[stepper]:8.1f} sim s / CPU s (cpu {cpu:.2f} s); {sim.events_total} events; '
              f'peak tension {peak:.0f} N (static fall {(2050.0 * G):.0f} N)')
    print(f'    kernel / scipy path: x{rates["kernel"] / rates["scipy"]:.1f}')


def _node_calls(make: object, how: str, duration_s: float) -> tuple[list[int], list[float], list[Event]]:
    sim = make(how)  # type: ignore[operator]
    sim.advance_to(0.01)  # (compiles or loads the kernel outside the timing)
    evals, cpus, events = [], [], []
    for k in range(2, int(round(duration_s * 100)) + 1):
        t0 = time.process_time()
        snap = sim.advance_to(0.01 * k)
        cpus.append(time.process_time() - t0)
        evals.append(sim._evals_budget - sim._evals_left)
        events += snap.events
    return evals, cpus, events


def case_f(duration_s: float) -> None:
    seconds = min(duration_s, 60.0)

    def v(how: str) -> Simulation:
        sim = _driven_v(1e-13)
        return Simulation(sim.scenario, sim.motion, IntegratorSettings(stepper='kernel', **{how: 1e-3}))

    def four(how: str) -> Simulation:
        sim = _four_elastic(1e-13)
        return Simulation(sim.scenario, sim.motion, IntegratorSettings(stepper='kernel', **{how: 1e-3}))
    for name, make in (('driven V alpha 10 deg', v), ('four-string elastic', four)):
        out = {how: _node_calls(make, how, seconds) for how in ('max_step_s', 'guard_interval_s')}
        med = {}
        for how, (evals, cpus, _) in out.items():
            med[how] = float(np.median(cpus))
            print(f'(f) {name}, {seconds:.0f} s in 10 ms advances, {how} 1 ms: evaluations per advance median '
                  f'{np.median(evals):.0f} (p99 {np.percentile(evals, 99):.0f}), CPU per advance median '
                  f'{med[how] * 1e6:.1f} us (p99 {np.percentile(cpus, 99) * 1e6:.1f} us)')
        n, same, worst = _event_diff(out['guard_interval_s'][2], out['max_step_s'][2])
        print(f'    capped / interval CPU per advance: x{med["max_step_s"] / med["guard_interval_s"]:.2f}; '
              f'{n} events, same sequence: {same}, max time difference {worst:.1e} s')


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--duration', type=float, default=600.0)
    p.add_argument('--cases', default='a,b,c,d,e,f')
    args = p.parse_args()
    cases = {'a': case_a, 'b': case_b, 'c': case_c, 'd': case_d, 'e': case_e, 'f': case_f}
    for c in args.cases.split(','):
        cases[c](args.duration)


if __name__ == '__main__':
    main()
