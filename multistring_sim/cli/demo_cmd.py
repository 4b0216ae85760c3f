"""``multistring-sim demo``: the main job on the embedded default scenario, nothing to set up.

Simulates the thesis's V pendulum (alpha 10 deg, drop 1 m, 1 kg, released from 18 deg) with
the event-driven core and prints what happened: the string switches, the speed ratio at each
(cos 2 alpha), the accumulation of the switches at a finite time and the rest state.

Then the live suite on the same scenario, without a ROS install: the simulator node and the
recorder node start over Cyclone DDS (loopback only, on domain ``--domain``, by default one that no
other live process on this host holds);
the test harness (:mod:`multistring_sim.testing`) drives the simulator in lock step on ``/clock``
with the scenario's support motion on ``support/accel``; the recorder writes a rosbag2 MCAP bag,
which is analysed (``multistring-sim analyze``) and summarised.  The bag and the HTML report go to
``--out`` (default: a temporary directory, removed at the end).  Without the ``cyclonedds``
package the live part is skipped, saying so; ``--offline`` skips it on purpose.
"""

from __future__ import annotations

import argparse
import math
from typing import Any

from ..app.scenario import DEFAULT_SCENARIO, scenario_from_mapping
from ..errors import ConfigError
from ..physics.model import EventKind
from .simulate_cmd import run


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser('demo', help='run the embedded default scenario and show the result',
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--duration', type=float, default=25.0, metavar='S', help='simulated time, s (default 25)')
    p.add_argument('--live-duration', type=float, default=5.0, metavar='S',
                   help='simulated time of the live part, s (default 5)')
    p.add_argument('--offline', action='store_true', help='skip the live part (DDS simulator and recorder)')
    p.add_argument('--domain', type=int, default=None,
                   help='ROS_DOMAIN_ID of the live part (default: one no other process on this host holds)')
    p.add_argument('--out', metavar='DIR',
                   help='keep the live bag and report in DIR (default: a temporary directory, removed at the end)')
    p.set_defaults(func=command)


def command(args: argparse.Namespace) -> int:
    cfg = scenario_from_mapping(DEFAULT_SCENARIO)
    result = run(cfg, args.duration)
    alpha = DEFAULT_SCENARIO['geometry']['alpha_deg']
    impacts = [e for e in result['events'] if e['kind'] == EventKind.IMPACT.value]
    rest = [e for e in result['events'] if e['kind'] == EventKind.REST.value]
    print(f"multistring_sim demo: {cfg.name} (V pendulum, alpha {alpha:g} deg, drop 1 m, 1 kg, released "
          f"from 18 deg, fixed support, plastic switches)")
    print(f"simulated {args.duration:g} s in {result['cpu_s']:.3f} s CPU; {len(impacts)} string switches")
    print(f"expected speed ratio per switch cos(2 alpha) = {math.cos(math.radians(2 * alpha)):.12f}")
    for e in impacts[:5]:
        before, after = e['load_speed_before_mps'], e['load_speed_after_mps']
        print(f"  t = {e['t_s']:.9f} s  onto {e['string']}: {before:.6f} -> {after:.6f} m/s  "
              f"ratio {after / before:.12f}")
    if rest:
        print(f"switches accumulate: load at rest at t = {rest[0]['t_s']:.9f} s")
    f = result['final']
    tensions = ', '.join(f"{k} {v['tension_n']:.6f} N" for k, v in f['strings'].items())
    print(f"final: mode {f['mode']}, tensions {tensions} "
          f"(eq. 2.42: m g / (2 cos alpha) = {9.81 / (2 * math.cos(math.radians(alpha))):.6f} N)")
    print('peak tension: ' + ', '.join(f'{k} {v:.4f} N' for k, v in result['peak_tension_n'].items()))
    if args.offline:
        return 0
    import importlib.util
    if importlib.util.find_spec('cyclonedds') is None:  # found, not imported: the cli loads no middleware
        print('live part skipped: the cyclonedds package is not installed (pip install cyclonedds); '
              'the offline part above is all that ran')
        return 0
    return live_demo(cfg, args.live_duration, args.domain, args.out)


def live_demo(cfg: Any, duration_s: float, domain_id: int | None, out: str | None) -> int:
    """Simulator + recorder over DDS, driven by the harness; analyse the bag.  0 on success, 1 if it failed.

    ``domain_id`` None takes a free one (:func:`multistring_sim.testing.allocate_domain_id`);
    ``out`` None works in a temporary directory that is removed at the end."""
    import tempfile
    from pathlib import Path

    if not (math.isfinite(duration_s) and duration_s > 0.0):
        raise ConfigError('--live-duration', duration_s, 'a finite time > 0 in s')
    if domain_id is not None and not 0 <= domain_id <= 232:
        raise ConfigError('--domain', domain_id, 'a ROS_DOMAIN_ID in [0, 232]')
    if out is not None:
        work = Path(out)
        work.mkdir(parents=True, exist_ok=True)
        if (work / 'live_bag').exists():
            raise ConfigError('--out', str(work), 'a directory without a live_bag from an earlier run')
        rc = _live_demo_in(cfg, duration_s, domain_id, work)
        if rc == 0:
            print(f'live report: {work / "report" / "report.html"}')
        return rc
    with tempfile.TemporaryDirectory(prefix='multistring_demo_') as tmp:
        rc = _live_demo_in(cfg, duration_s, domain_id, Path(tmp))
    print('(the live bag and report were in a temporary directory, now removed: --out DIR keeps them)')
    return rc


def _live_demo_in(cfg: Any, duration_s: float, domain_id: int | None, work: Any) -> int:
    import subprocess
    import sys
    import time

    import yaml

    from ..testing import SimulatorProcess, SimulatorTimeoutError, stop_process
    from .analyze_cmd import analyze_bag

    bag = work / 'live_bag'
    scenario_file = work / 'scenario.yaml'
    scenario_file.write_text(yaml.safe_dump(dict(cfg.raw), sort_keys=False))
    names = list(cfg.scenario.geometry.names)
    t0 = time.monotonic()
    with SimulatorProcess({'scenario_file': str(scenario_file)}, domain_id=domain_id) as sim:
        print(f'live: simulator and recorder over Cyclone DDS (loopback, domain {sim.domain_id}), {duration_s:g} s '
              f'in lock step on /clock; bag {bag}')
        rec = subprocess.Popen(
            [sys.executable, '-m', 'multistring_sim.ros.recorder_node', '--transport', 'dds', '--ros-args',
             '-p', f'bag_path:={bag}', '-p', f'string_names:=[{", ".join(names)}]'],
            env=sim.env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            try:  # the simulator and the recorder read support/accel
                sim.wait_for(lambda: sim.input_subscriber_count() >= 2 or rec.poll() is not None,
                             'recorder matching support/accel', timeout_s=60.0)
            except SimulatorTimeoutError as e:
                print(f'live part failed: {e}')
                return 1
            if rec.poll() is not None:
                print(f'live part failed: the recorder did not start: {rec.communicate()[1][-2000:]}')
                return 1
            sim.spin(1.0)  # let the recorder match the simulator's outputs too
            motion = cfg.motion
            ticks = sim.run_accel(lambda t: motion.state(t).linear_accel_mps2, duration_s,
                                  angular=lambda t: motion.state(t).angular_accel_rps2)
            sim.spin(0.5)
        finally:
            _, err, hung = stop_process(rec)
    wall = time.monotonic() - t0
    if rec.returncode != 0:
        print(f'live part failed: recorder exit code {rec.returncode}'
              f'{" (no exit within 30 s of SIGINT: its stacks last)" if hung else ""}: {err[-2000:]}')
        return 1
    print(f'live: {len(ticks)} simulator ticks in {wall:.1f} s wall; recorder: '
          + (err.strip().splitlines()[-1] if err.strip() else 'no output'))
    figures = analyze_bag(bag, work / 'report', config=str(scenario_file))
    for line in figures['summary']:
        print(line)
    return 0
