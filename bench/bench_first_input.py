"""How long the simulator process takes to start and to serve its first inputs, for a scenario.

    python bench/bench_first_input.py [--scenario config/davit_rescue_boat_lowering.yaml]

The harness (``multistring_sim.testing.SimulatorProcess``: the node as a process over DDS loopback, under sim
time) starts the node -- the harness compiles or loads the physics first, so "started" includes that -- and
feeds it 0.05 s of support/accel at rest, then 0.05 s more; it prints the wall time of each.  On a machine
whose numba cache is empty (a fresh clone), "started" carries the compile; the first 0.05 s shows whether the
node compiled anything at its first input (the network core of a davit's hook rig once did: 76 s).  Run it
twice: the second run shows the cached figures.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from multistring_sim.testing import SimulatorProcess  # noqa: E402

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--scenario', default=os.path.join(REPO, 'config', 'davit_rescue_boat_lowering.yaml'))
    ap.add_argument('--winch', default='davit', help="the scenario's winch names, comma-separated ('' for none)")
    a = ap.parse_args()
    if not os.path.isfile(a.scenario):
        ap.error(f'--scenario {a.scenario!r}: no such file')
    winches = tuple(w for w in a.winch.split(',') if w)
    t0 = time.monotonic()
    with SimulatorProcess({'scenario_file': os.path.abspath(a.scenario)}, winch_names=winches, start_timeout_s=600.0,
                          step_timeout_s=600.0) as sim:
        started = time.monotonic() - t0
        t1 = time.monotonic()
        sim.run_accel(lambda t: (0.0, 0.0, 0.0), until_s=0.05)
        first = time.monotonic() - t1
        t1 = time.monotonic()
        sim.run_accel(lambda t: (0.0, 0.0, 0.0), until_s=0.10, from_s=0.05)
        second = time.monotonic() - t1
    print(f'{os.path.basename(a.scenario)}: started in {started:.2f} s (the harness\'s compile or load included), '
          f'the first 0.05 s of input in {first:.3f} s, the next 0.05 s in {second:.3f} s; '
          f'load average {os.getloadavg()[0]:.2f}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
