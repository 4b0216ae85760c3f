"""``multistring-sim simulate CONFIG.yaml --duration S [--set k=v ...] [--json] [--out BAG]``.

Runs the event-driven core offline and reports every event, each string's peak tension and
the final state.  ``CONFIG`` may be ``default`` for the embedded default scenario.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from typing import Any

from ..config import DEFAULT_SCENARIO, ScenarioConfig, apply_overrides, load_scenario_mapping, scenario_from_mapping
from ..errors import ConfigError
from ..physics.model import Snapshot
from ..physics.simulation import Simulation


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser('simulate', help='simulate a scenario offline and report events and tensions',
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('config', help="scenario YAML file, or 'default' for the embedded default")
    p.add_argument('--duration', type=float, default=10.0, metavar='S', help='simulated time, s (default 10)')
    p.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                   help='override a scenario key (dotted, value read as YAML); repeatable')
    p.add_argument('--json', action='store_true', help='print one JSON object on stdout')
    p.add_argument('--out', metavar='BAG', help='also write a rosbag2 (MCAP) bag with the simulator topics')
    p.add_argument('--publish-rate', type=float, default=100.0, metavar='HZ',
                   help='sample rate of the bag topics, Hz (default 100)')
    p.set_defaults(func=command)


def load(config: str, overrides: list[str]) -> ScenarioConfig:
    raw = DEFAULT_SCENARIO if config == 'default' else load_scenario_mapping(config)
    return scenario_from_mapping(apply_overrides(raw, overrides))


def state_dict(snap: Snapshot) -> dict[str, Any]:
    return {
        't_s': snap.t_s,
        'mode': snap.mode.value,
        'position_m': list(snap.position_m),
        'velocity_mps': list(snap.velocity_mps),
        'strings': {s.name: {'length_m': s.length_m, 'rate_mps': s.rate_mps, 'tension_n': s.tension_n,
                             'taut': s.taut} for s in snap.strings},
    }


def run(cfg: ScenarioConfig, duration_s: float) -> dict[str, Any]:
    """Simulate and summarise: events, peak tensions, final state, cost."""
    if not (math.isfinite(duration_s) and duration_s > 0.0):
        raise ConfigError('--duration', duration_s, 'a finite time > 0 in s')
    sim = Simulation(cfg.scenario, cfg.motion, cfg.settings)
    t0 = time.process_time()
    snap = sim.advance_to(duration_s)
    cpu_s = time.process_time() - t0
    return {
        'scenario': cfg.name,
        'duration_s': duration_s,
        'events': [e.as_dict() for e in snap.events],
        'peak_tension_n': sim.peak_tension_n,
        'final': state_dict(snap),
        'cpu_s': cpu_s,
    }


def command(args: argparse.Namespace) -> int:
    cfg = load(args.config, args.set)
    if args.out:
        from ..logs.sim_bag import write_simulation_bag  # the logs layer, only when asked for
        write_simulation_bag(cfg, args.duration, args.out, publish_rate_hz=args.publish_rate)
    result = run(cfg, args.duration)
    if args.json:
        json.dump(result, sys.stdout, indent=1, allow_nan=False)
        sys.stdout.write('\n')
        return 0
    print(f"scenario {result['scenario']}: {args.duration:g} s simulated in {result['cpu_s']:.3f} s CPU")
    counts: dict[str, int] = {}
    for e in result['events']:
        counts[e['kind']] = counts.get(e['kind'], 0) + 1
    print('events: ' + (', '.join(f'{n} {k}' for k, n in sorted(counts.items())) or 'none'))
    for e in result['events'][:12]:
        who = e['string'] or '-'
        print(f"  t = {e['t_s']:.9f} s  {e['kind']:<11} {who:<4} speed {e['load_speed_before_mps']:.6f} -> "
              f"{e['load_speed_after_mps']:.6f} m/s")
    if len(result['events']) > 12:
        print(f"  ... {len(result['events']) - 12} more (use --json)")
    print('peak tension: ' + ', '.join(f'{k} {v:.4f} N' for k, v in result['peak_tension_n'].items()))
    f = result['final']
    print(f"final: t = {f['t_s']:.3f} s, mode {f['mode']}, position "
          f"({', '.join(f'{c:.6f}' for c in f['position_m'])}) m")
    if args.out:
        print(f'bag written: {args.out}')
    return 0
