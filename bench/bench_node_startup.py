"""Simulator start-up with compiled physics: process start -> ready -> first pose after the first input.

    PYTHONPATH=. python bench/bench_node_startup.py [--runs 2] [--transport dds|rclpy]

The node compiles (or loads from numba's cache) its physics at start-up, before it creates its
publishers and subscriptions (issue 11.3: publishing within 2 s of its first input including
compilation).  Each case starts a simulator process on the system clock (no sim time) with
``NUMBA_CACHE_DIR`` pointing at a fresh empty directory (``uncached``: everything compiles), then
again at the same directory (``cached``: loaded from disk).  Measured from the harness, wall clock:

* ``ready``: process start -> the node's readers and writers match the harness (after its warm-up);
* ``input->pose``: the first support/accel sample, sent once matched, -> the first mass/pose
  stamped at or after it;
* ``start->pose``: process start -> that pose (what a user who starts the node and its input
  together waits);
* the node's own INFO line: compiled or not, cache, warm-up seconds per module.

``--transport rclpy`` needs a sourced ROS 2 Jazzy.  The machine is shared: run it twice.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from multistring_sim.ros.node_api import stamp_ns  # noqa: E402
from multistring_sim.testing import SimulatorProcess, allocate_domain_id, release_domain_id  # noqa: E402

PARAMS = {'geometry.alpha_deg': 30.0, 'mass_kg': 2.0, 'physics_rate_hz': 1000.0, 'publish_rate_hz': 100.0,
          'diagnostics_rate_hz': 1.0}


def one_start(label: str, cache_dir: str, transport: str, timeout_s: float = 60.0) -> dict[str, float]:
    os.environ['NUMBA_CACHE_DIR'] = cache_dir  # the process's environment is copied from this one
    domain = allocate_domain_id()
    sim = SimulatorProcess(PARAMS, domain_id=domain, use_sim_time=False, transport=transport,
                           start_timeout_s=timeout_s)
    try:
        t0 = time.time_ns()
        sim.start()  # the harness node, Popen, then wait until every reader and writer matches
        t_ready = time.time_ns()
        poses: list[tuple[int, int]] = []  # (stamp ns, arrival wall ns)
        sim._subs[0].callback = lambda m: poses.append((stamp_ns(m.header.stamp), time.time_ns()))
        t_in = time.time_ns()
        sim.publish_accel(t_in * 1e-9, (0.0, 0.0, 0.0))
        deadline = time.monotonic() + timeout_s
        k = 1
        while not any(st >= t_in for st, _ in poses):
            if time.monotonic() > deadline:
                raise RuntimeError(f'no pose within {timeout_s} s of the first input')
            now = time.time_ns()
            if now >= t_in + k * 10_000_000:  # the input goes on at 100 Hz
                sim.publish_accel(now * 1e-9, (0.0, 0.0, 0.0))
                k += 1
            sim.spin(0.002)
        t_pose = next(arr for st, arr in poses if st >= t_in)
    finally:
        sim.stop()
        release_domain_id(domain)
    # its INFO line (the waiting /diagnostics carrying the figures may have gone before the match)
    line = next((ln for ln in sim.stderr().splitlines() if 'warm-up' in ln), 'no warm-up line')
    out = {'ready_s': (t_ready - t0) * 1e-9, 'input_to_pose_s': (t_pose - t_in) * 1e-9,
           'start_to_pose_s': (t_pose - t0) * 1e-9}
    print(f'{label:9s} {transport:5s}: ready {out["ready_s"]:6.3f} s | input->pose {out["input_to_pose_s"]:6.3f} s | '
          f'start->pose {out["start_to_pose_s"]:6.3f} s\n    node: {line[line.find("physics:"):]}', flush=True)
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--runs', type=int, default=2, help='uncached + cached pairs')
    ap.add_argument('--transport', choices=('dds', 'rclpy'), default='dds')
    a = ap.parse_args()
    worst = 0.0
    for _ in range(a.runs):
        with tempfile.TemporaryDirectory(prefix='numba_cache_') as cache:
            for label in ('uncached', 'cached'):
                r = one_start(label, cache, a.transport)
                worst = max(worst, r['input_to_pose_s'])
    print(f'worst first input -> pose: {worst:.3f} s (goal <= 2 s including compilation: '
          f'{"met" if worst <= 2.0 else "NOT met"})')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
