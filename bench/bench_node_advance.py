"""The simulator node's physics advance split into ticks with and without an event, in process.

    python bench/bench_node_advance.py [--case 1.3|0.8|sea] [--inputs 3000] [--idle-s S] [--dump FILE] [--compare FILE]
    python bench/bench_node_advance.py --against TREE [--case ...] [--inputs ...] [--idle-s 0.0097]

A ``SimulatorNode`` on the DDS transport under sim time (1 kHz physics: the guard interval 1 ms, 100 Hz
inputs, the inputs of ``bench_node_latency.scenario``) is fed each input and then ticked at its time --
the node's input -> advance path with the sample's time as the target, as a tick on input has it -- and
every ``Simulation.advance_to`` is timed with ``time.perf_counter_ns`` (the collector frozen and off).
It prints p50 / p90 / p99 of the advances without an event and p50 / p90 / max of those with one
(case ``1.3``: the V swung above its limit, ~1 % of the ticks have a string going slack or taut; they
set the node's p99).  The clock is the sim clock, so the run is deterministic: ``--dump`` writes every
advance's target and snapshot (``repr``: events included, to the last bit), ``--compare`` checks a dump
of another tree (e.g. a worktree of HEAD, run with that tree's copy of this file) against this run's
and says whether they are identical.  The first 200 advances are warm-up (not in the figures).

``--idle-s S`` sleeps S seconds (``time.sleep``) before each tick, as the real node idles ~10 ms between
its 100 Hz inputs: on this VM everything a tick touches runs ~3x slower after such an idle (caches and
TLB refilled), so ``--idle-s 0.0097`` gives the advance as the node sees it (cold); 0 (the default):
ticked back to back (warm).  The sleep is outside the timed call; the results do not depend on it.
``--spin`` idles as long by spinning on the clock instead of sleeping (the core kept, burnt): how much of
the cold cost is the core given up while idle (to another process, or halted by the VM), not time.

``--against TREE`` measures this tree and another (e.g. a worktree of HEAD, with this file copied into it)
paired: one worker process per tree (this file, ``--worker``), ticked alternately by this process -- one
tree's tick, ``idle_s / 2`` of sleep, the other's, ``idle_s / 2`` -- so each idles ``idle_s`` between its
own ticks and both run in the same seconds of a machine whose speed drifts by tens of percent within
minutes (sequential A/B runs do not agree to better than that); it prints both trees' figures and this
tree's ratios to the other's.
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import pickle
import subprocess
import sys
import time
from typing import Any

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bench_node_latency as lat  # noqa: E402

WARM = 200


def _quantile(v: list[int], q: float) -> float:
    return v[min(len(v) - 1, int(q * len(v)))] / 1e3 if v else float('nan')


def run(case: str, n: int, domain: int, idle_s: float = 0.0, worker: bool = False,
        spin: bool = False) -> list[tuple[float, int, Any]]:
    """(target, ns, snapshot) of every advance_to of ``n`` ticks of the node under sim time, each
    after ``idle_s`` seconds of sleep (``spin``: of spinning on the clock), or (``worker``) when a byte
    comes on stdin (a byte written to stdout after each tick, and one when ready)."""
    from multistring_sim.physics import simulation
    from multistring_sim.ros.simulator_node import SimulatorNode
    from multistring_sim.ros.transport_dds import DdsNode, msg_type
    sway = None if case == 'sea' else float(case)
    base, kind, inputs = lat.scenario(sway, n + 2)
    node = DdsNode('simulator', domain_id=domain, loopback=True, parameter_overrides={
        'use_sim_time': True, **base, 'physics_rate_hz': 1000.0, 'publish_rate_hz': 100.0, 'input_timeout_s': 5.0,
        'swl_n': 1e6, 'diagnostics_rate_hz': 1.0})
    rec: list[tuple[float, int, Any]] = []
    advance_to = simulation.Simulation.advance_to
    pc = time.perf_counter_ns
    sleep = time.sleep

    def timed(self: Any, t_s: float) -> Any:
        t0 = pc()
        snap = advance_to(self, t_s)
        rec.append((t_s, pc() - t0, snap))
        return snap

    simulation.Simulation.advance_to = timed  # type: ignore[method-assign]
    try:
        app = SimulatorNode(node)
        cls = msg_type('geometry_msgs/msg/AccelStamped' if kind == 'accel' else 'sensor_msgs/msg/Imu')
        take = app.on_accel if kind == 'accel' else app.on_imu
        msgs = [cls.deserialize(lat.input_message(cls, kind, inputs[j], node.time_msg(j * 10_000_000)).serialize())
                for j in range(n + 1)]
        take(msgs[0])
        gc.collect()
        gc.freeze()
        gc.disable()
        read, write = sys.stdin.buffer.read, sys.stdout.buffer.write
        flush = sys.stdout.buffer.flush
        if worker:
            write(b'r')
            flush()
        try:
            for k in range(1, n + 1):
                if worker:
                    read(1)
                elif spin:
                    end = pc() + int(idle_s * 1e9)
                    while pc() < end:
                        pass
                elif idle_s > 0.0:
                    sleep(idle_s)
                take(msgs[k])
                node._clock_ns = k * 10_000_000
                app.tick()
                if worker:
                    write(b't')
                    flush()
        finally:
            gc.enable()
    finally:
        simulation.Simulation.advance_to = advance_to  # type: ignore[method-assign]
        node.destroy()
    return rec


def _figures(label: str, rec: list[tuple[float, int, int]]) -> tuple[str, tuple[float, ...]]:
    """The line of one tree's no-event and event advances (rec: target, ns, events) and its p50s / p99s."""
    ev = sorted(ns for _, ns, e in rec[WARM:] if e)
    ne = sorted(ns for _, ns, e in rec[WARM:] if not e)
    q = (_quantile(ne, 0.5), _quantile(ne, 0.99), _quantile(ev, 0.5), _quantile(ev, 0.99))
    return (f'  {label}\n'
            f'    no event  n={len(ne):5d}  p50 {q[0]:7.1f}  p90 {_quantile(ne, 0.9):7.1f}  p99 {q[1]:7.1f} us\n'
            f'    event     n={len(ev):5d}  p50 {q[2]:7.1f}  p90 {_quantile(ev, 0.9):7.1f}  p99 {q[3]:7.1f}  '
            f'max {_quantile(ev, 1.0):7.1f} us'), q


def paired(a: argparse.Namespace) -> int:
    """``--against``: this tree and a.against ticked alternately (see the module doc)."""
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    trees = [here, os.path.abspath(a.against)]
    procs = [subprocess.Popen([sys.executable, os.path.join(tree, 'bench', 'bench_node_advance.py'), '--worker',
                               '--case', a.case, '--inputs', str(a.inputs), '--domain', str(a.domain + j)],
                              cwd=tree, stdin=subprocess.PIPE, stdout=subprocess.PIPE)
             for j, tree in enumerate(trees)]
    for p in procs:
        assert p.stdin is not None and p.stdout is not None
        if p.stdout.read(1) != b'r':
            raise SystemExit(f'{p.args}: no worker there (copy this file into that tree)')
    half = a.idle_s / 2.0
    for _ in range(a.inputs):
        for p in procs:
            assert p.stdin is not None and p.stdout is not None
            t_next = time.perf_counter() + half
            p.stdin.write(b't')
            p.stdin.flush()
            p.stdout.read(1)
            rest = t_next - time.perf_counter()
            if rest > 0.0:
                time.sleep(rest)
    recs = []
    for p in procs:
        out, _ = p.communicate()
        recs.append(json.loads(out.decode().strip().splitlines()[-1]))
    print(f'node advance_to, case {a.case}, {a.inputs} ticks per tree (sim time, 1 kHz physics, 100 Hz inputs), '
          f'paired: the trees ticked alternately, each idle {a.idle_s * 1e3:g} ms between its own ticks; '
          f'load average {os.getloadavg()[0]:.2f}, {time.strftime("%H:%M:%S")}')
    figs = [_figures(tree, rec) for tree, rec in zip(trees, recs, strict=True)]
    for line, _ in figs:
        print(line)
    (h, o) = figs[0][1], figs[1][1]
    print(f'  {trees[0]} / {trees[1]}: no event p50 {h[0] / o[0]:.2f}  p99 {h[1] / o[1]:.2f};  '
          f'event p50 {h[2] / o[2]:.2f}  p99 {h[3] / o[3]:.2f}')
    return 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--case', default='1.3', help="the V's sway factor (a number) or 'sea'")
    ap.add_argument('--inputs', type=int, default=3000, help='ticks (the first 200 are warm-up)')
    ap.add_argument('--domain', type=int, default=83)
    ap.add_argument('--idle-s', type=float, default=0.0,
                    help='sleep this long (s) before each tick, as the node idles between inputs (0.0097: cold)')
    ap.add_argument('--spin', action='store_true', help='idle --idle-s by spinning on the clock, not sleeping')
    ap.add_argument('--dump', help='write every advance (target, repr of its snapshot) to this file')
    ap.add_argument('--compare', help="another tree's --dump of the same case and inputs: identical?")
    ap.add_argument('--against', metavar='TREE', help='measure this tree and TREE paired (alternate ticks)')
    ap.add_argument('--worker', action='store_true', help=argparse.SUPPRESS)
    a = ap.parse_args()
    if not (a.idle_s >= 0.0 and a.idle_s < 1.0):
        ap.error(f'--idle-s {a.idle_s}: expected a time in [0, 1) s')
    if a.against and a.spin:
        ap.error('--spin: not with --against (a paired run idles by sleeping)')
    if a.against:
        return paired(a)
    rec = run(a.case, a.inputs, a.domain, a.idle_s, a.worker, a.spin)
    if a.worker:
        sys.stdout.write(json.dumps([(t, ns, len(s.events)) for t, ns, s in rec]) + '\n')
        return 0
    ev = sorted(ns for _, ns, s in rec[WARM:] if s.events)
    ne = sorted(ns for _, ns, s in rec[WARM:] if not s.events)
    from multistring_sim.physics import simulation
    print(f'node advance_to, case {a.case}, {len(rec)} advances (sim time, 1 kHz physics, 100 Hz inputs), '
          f'{os.path.dirname(os.path.dirname(simulation.__file__))}; idle {a.idle_s * 1e3:g} ms '
          f'{"spinning" if a.spin else "asleep"} before each tick; '
          f'load average {os.getloadavg()[0]:.2f}')
    print(f'  no event  n={len(ne):5d}  p50 {_quantile(ne, 0.5):7.1f}  p90 {_quantile(ne, 0.9):7.1f}  '
          f'p99 {_quantile(ne, 0.99):7.1f} us')
    print(f'  event     n={len(ev):5d}  p50 {_quantile(ev, 0.5):7.1f}  p90 {_quantile(ev, 0.9):7.1f}  '
          f'max {_quantile(ev, 1.0):7.1f} us')
    dump = [(t, repr(s)) for t, _, s in rec]
    if a.dump:
        with open(a.dump, 'wb') as f:
            pickle.dump(dump, f)
    if a.compare:
        with open(a.compare, 'rb') as f:
            other = pickle.load(f)
        diff = [k for k, (x, y) in enumerate(zip(dump, other, strict=False)) if x != y]
        same = not diff and len(dump) == len(other)
        print(f'  against {a.compare}: ' + ('identical (targets, states, tensions, events)' if same else
                                           f'DIFFERENT from advance {diff[0] if diff else min(len(dump), len(other))}'))
        return 0 if same else 1
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
