"""``multistring-sim demo``: the main job on the embedded default scenario, nothing to set up.

Simulates the thesis's V pendulum (alpha 10 deg, drop 1 m, 1 kg, released from 18 deg) with
the event-driven core and prints what happened: the string switches, the speed ratio at each
(cos 2 alpha), the accumulation of the switches at a finite time and the rest state.
"""

from __future__ import annotations

import argparse
import math

from ..config import DEFAULT_SCENARIO, scenario_from_mapping
from ..physics.model import EventKind
from .simulate_cmd import run


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser('demo', help='run the embedded default scenario and show the result',
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--duration', type=float, default=25.0, metavar='S', help='simulated time, s (default 25)')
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
    return 0
