"""``multistring-sim replay BAG --config OTHER.yaml --out BAG2 [--set k=v] [--input auto|accel|imu] [--json]``.

"What would another suspension have done in that sea": re-simulates the support motion recorded
in ``BAG`` (``support/accel`` or ``support/imu``, read as the live node reads them, see
:mod:`multistring_sim.app.support_playback`) with the scenario ``OTHER.yaml`` (its own
``support:`` is replaced by the recording), writes the result as a simulator bag ``BAG2`` (the
same topics as ``simulate --out``), analyses both bags and prints how they differ: peak tension
and time below 10 % of static per string, slack events, impacts (switches) and the mean energy
loss per switch, free-flight jumps, minimum margin and time with a negative margin, and -- for a
rigging network or a body load on either side -- each free point's lowest z (the hook) and the
body's largest roll, pitch and yaw.  ``OTHER.yaml`` may be any scenario the offline tools run (a
point load, a rigging network, a body load): the simulation comes from ``app.offline.make_simulation``.

The input is never written to: ``--out`` must be a new path outside the input bag.  A corrupt or
truncated bag, a type the bag does not define, or a bag without support-motion topics stops the
command with an error naming the file and the problem (exit code 2), before anything is written.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path
from typing import Any

from ..app.scenario import DEFAULT_SCENARIO, apply_overrides, load_scenario_mapping, scenario_from_mapping
from ..app.support_playback import support_from_bag
from ..errors import ConfigError
from ..ros.offline_bag import write_simulation_bag
from .analyze_cmd import analyze_bag, finite_or_none


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser('replay', help="re-simulate a bag's support motion with another suspension",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('bag', type=Path, metavar='BAG', help='recorded bag (directory or .mcap)')
    p.add_argument('--config', required=True, metavar='OTHER', help="scenario YAML of the other suspension "
                   "('default' for the embedded default)")
    p.add_argument('--set', action='append', default=[], metavar='KEY=VALUE', help='override a scenario key')
    p.add_argument('--out', type=Path, required=True, metavar='BAG2', help='bag to write (a new path)')
    p.add_argument('--input', choices=('auto', 'accel', 'imu'), default='auto',
                   help='which recorded topic drives the support (default: accel if present, else imu)')
    p.add_argument('--namespace', metavar='NS', help='simulator namespace in the bag (default: the only one)')
    p.add_argument('--publish-rate', type=float, default=100.0, metavar='HZ', help='BAG2 sample rate (100)')
    p.add_argument('--json', action='store_true', help='print one JSON object on stdout')
    p.set_defaults(func=command)


def _same_or_inside(a: Path, b: Path) -> bool:
    a, b = a.resolve(), b.resolve()
    return a == b or b in a.parents or a in b.parents


def compare(before: dict[str, Any], after: dict[str, Any]) -> dict[str, Any]:
    """The differences the command prints, from two ``analyze_bag`` figure sets."""
    def side(f: dict[str, Any]) -> dict[str, Any]:
        return {
            'peak_tension_n': {s: v['max_n'] for s, v in f['strings'].items()},
            'below_10pct_static_s': {s: v['below_slack_level_s'] for s, v in f['strings'].items()},
            'slack_events': sum(len(v['slack_events_t_s']) for v in f['strings'].values()),
            'switches': len(f['switches']),
            'mean_energy_loss_per_switch': f['mean_energy_loss_per_switch'],
            'free_flight_jumps': len(f['free_flight_events_t_s']),
            'margin_min': f['margin']['min'],
            'margin_negative_s': f['margin']['negative_s'],
            'point_min_z_m': {p: v['min_z_m'] for p, v in f.get('points', {}).items()},
            'attitude_max_abs_deg': None if not f.get('attitude') else {
                a: f['attitude'][f'max_abs_{a}_deg'] for a in ('roll', 'pitch', 'yaw')},
        }
    return {'recorded': side(before), 'replayed': side(after)}


def command(args: argparse.Namespace) -> int:
    if _same_or_inside(args.out, args.bag):
        raise ConfigError('--out', str(args.out), f'a new path outside the input bag {args.bag} '
                                                  '(the input is never written to)')
    raw = DEFAULT_SCENARIO if args.config == 'default' else load_scenario_mapping(args.config)
    raw = apply_overrides(raw, args.set)
    raw = {k: v for k, v in raw.items() if k != 'support'}
    cfg = scenario_from_mapping(raw)
    playback = support_from_bag(args.bag, source=args.input, namespace=args.namespace,
                                gravity_mps2=cfg.scenario.gravity_mps2)
    if playback.duration_s <= 0.0:
        raise ConfigError(f'{args.bag}: {playback.topic}', playback.samples, 'at least two samples at distinct times')
    before = analyze_bag(args.bag, None, namespace=args.namespace)
    cfg = dataclasses.replace(cfg, motion=playback.support, raw={**raw, 'support': {'profile': 'replay',
                                                                                     'bag': str(args.bag),
                                                                                     'topic': playback.topic}})
    write_simulation_bag(cfg, playback.duration_s, args.out, publish_rate_hz=args.publish_rate,
                         source=f'replay of {args.bag} ({playback.topic})')
    after = analyze_bag(args.out, None)
    result = finite_or_none({'bag': str(args.bag), 'out': str(args.out), 'support_topic': playback.topic,
                             'support_samples': playback.samples, 'support_skipped': playback.skipped,
                             'duration_s': playback.duration_s, **compare(before, after)})
    if args.json:
        json.dump(result, sys.stdout, indent=1, allow_nan=False)
        sys.stdout.write('\n')
        return 0
    print(f'replayed {playback.samples} samples of {playback.topic} ({playback.duration_s:.3f} s; '
          f'{playback.skipped} skipped) with {cfg.name}: {args.out}')
    r, n = result['recorded'], result['replayed']
    print(f'{"":32}{"recorded":>16}{"replayed":>16}')
    names = list(dict.fromkeys([*r['peak_tension_n'], *n['peak_tension_n']]))
    for s in names:
        print(f'{"peak tension " + s + " (N)":32}{_fmt(r["peak_tension_n"].get(s)):>16}'
              f'{_fmt(n["peak_tension_n"].get(s)):>16}')
    for s in names:
        print(f'{"below 10 % static " + s + " (s)":32}{_fmt(r["below_10pct_static_s"].get(s)):>16}'
              f'{_fmt(n["below_10pct_static_s"].get(s)):>16}')
    for key, label in (('slack_events', 'slack events'), ('switches', 'switches (impacts)'),
                       ('mean_energy_loss_per_switch', 'energy loss per switch'),
                       ('free_flight_jumps', 'free-flight jumps'), ('margin_min', 'minimum margin'),
                       ('margin_negative_s', 'margin < 0 (s)')):
        print(f'{label:32}{_fmt(r[key]):>16}{_fmt(n[key]):>16}')
    for p in dict.fromkeys([*r['point_min_z_m'], *n['point_min_z_m']]):
        print(f'{"lowest z of " + p + " (m)":32}{_fmt(r["point_min_z_m"].get(p)):>16}'
              f'{_fmt(n["point_min_z_m"].get(p)):>16}')
    if r['attitude_max_abs_deg'] or n['attitude_max_abs_deg']:
        for a in ('roll', 'pitch', 'yaw'):
            print(f'{"largest |" + a + "| (deg)":32}{_fmt((r["attitude_max_abs_deg"] or {}).get(a)):>16}'
                  f'{_fmt((n["attitude_max_abs_deg"] or {}).get(a)):>16}')
    return 0


def _fmt(v: Any) -> str:
    if v is None:
        return '-'
    if isinstance(v, float):
        return f'{v:.4f}'
    return str(v)
