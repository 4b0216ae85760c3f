"""``multistring-sim simulate CONFIG.yaml --duration S [--set k=v ...] [--json] [--out BAG]``.

Runs the event-driven core offline and reports every event, each string's peak tension and
the final state; with winches, each winch's final state (paid-out length, line speed, line tension,
brake) and, in ``--json``, its state every 0.1 s of simulated time (``winch_samples``); a rigging
network with free points (the ``hook`` preset) runs on the network core (``app.offline.make_simulation``).
A rigid-body load (``load.body``): its rest (CoG, attitude as roll and pitch from level, sling tensions:
``statics.body_rest``), its final attitude and its largest tilt from the rest attitude sampled every 0.1 s
(``--json``: ``body_rest``, ``body_samples`` [t_s, roll, pitch, yaw, tilt in deg from the rest attitude],
``body_max_tilt``).
``CONFIG`` may be ``default`` for the embedded default scenario.  A run longer than a minute of
simulated time reports its progress on stderr every few seconds of wall time;
``--duration`` is at most 1e6 s (11.6 days).  Switching ``strings.model`` or ``geometry.preset``
with ``--set`` drops the previous model's or preset's keys, with a note on stderr.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from typing import Any

from ..app import schema
from ..app.monitor import Attitude
from ..app.offline import make_simulation
from ..app.scenario import (
    DEFAULT_SCENARIO,
    ScenarioConfig,
    apply_overrides,
    load_scenario_mapping,
    scenario_from_mapping,
)
from ..errors import ConfigError
from ..physics.model import Event, Snapshot

#: Longest ``--duration``, s: beyond it a run is a mistake (1e12 s would never end).
MAX_DURATION_S = 1.0e6
#: A long run advances in pieces of this much simulated time, s, reporting progress between them.
PROGRESS_CHUNK_S = 60.0
#: Wall time between two progress lines on stderr, s.
PROGRESS_EVERY_S = 5.0
#: With winches or a body, the run advances (and samples each winch's state, the body's attitude) every this
#: much simulated time, s.
WINCH_SAMPLE_S = 0.1


def keys_help() -> str:
    """The scenario keys ``--set`` takes (default; allowed), from the schema."""
    return '\n'.join(['scenario keys (--set dotted.key=value; default; allowed):',
                      *schema.help_lines(schema.scenario_keys()),
                      '  support.<key>: the keys of the chosen support.profile (multistring_sim/motion/profiles.py)'])


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser('simulate', help='simulate a scenario offline and report events and tensions',
                       description=__doc__, epilog=keys_help(),
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('config', help="scenario YAML file, or 'default' for the embedded default")
    p.add_argument('--duration', type=float, default=10.0, metavar='S',
                   help=f'simulated time, s (default 10, at most {MAX_DURATION_S:g})')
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
        'winches': {w.name: {'paid_out_m': w.paid_out_m, 'line_speed_mps': w.line_speed_mps,
                             'line_tension_n': w.line_tension_n, 'braked': w.braked} for w in snap.winches},
        # a rigging network's free points besides the load (the hook ...)
        'points': {p.name: {'position_m': list(p.position_m), 'velocity_mps': list(p.velocity_mps)}
                   for p in getattr(snap, 'points', ()) if p.name != 'load'},
        # a rigid-body load (kernel_api.md: Snapshot.bodies, BodyReading): CoG, attitude (body -> support)
        'bodies': {b.name: {'position_m': list(b.position_m), 'orientation_wxyz': list(b.orientation_wxyz),
                            'velocity_mps': list(b.velocity_mps), 'angular_velocity_rps': list(b.angular_velocity_rps)}
                   for b in snap.bodies},
    }


def attitude_deg(q_rest: Any, q: Any) -> list[float]:
    """[roll, pitch, yaw, tilt] in deg of the attitude q from q_rest (the monitor's Attitude)."""
    a = Attitude.of(q_rest, q)
    return [math.degrees(v) for v in (a.roll_rad, a.pitch_rad, a.yaw_rad, a.tilt_rad)]


def body_rest_dict(cfg: ScenarioConfig) -> dict[str, Any]:
    """The body's rest: CoG, attitude (and as roll, pitch from level), points, the strings' tensions."""
    assert cfg.body is not None
    rest = cfg.body.rest
    roll, pitch, _, tilt = attitude_deg((1.0, 0.0, 0.0, 0.0), rest.orientation_wxyz)
    return {'position_m': list(rest.position_m), 'orientation_wxyz': list(rest.orientation_wxyz), 'roll_deg': roll,
            'pitch_deg': pitch, 'tilt_deg': tilt, 'tensions_n': dict(rest.tensions_n),
            'points_m': {n: list(p) for n, p in rest.points_m.items()}}


def check_duration(duration_s: float) -> float:
    if not (math.isfinite(duration_s) and 0.0 < duration_s <= MAX_DURATION_S):
        raise ConfigError('--duration', duration_s, f'a time in (0, {MAX_DURATION_S:g}] s')
    return duration_s


def run(cfg: ScenarioConfig, duration_s: float, progress: bool = False) -> dict[str, Any]:
    """Simulate and summarise: events, peak tensions, final state, cost.

    Runs longer than :data:`PROGRESS_CHUNK_S` advance in pieces of it; with ``progress`` a line
    goes to stderr every :data:`PROGRESS_EVERY_S` of wall time (simulated time, share, CPU)."""
    check_duration(duration_s)
    sim = make_simulation(cfg.scenario, cfg.motion, cfg.settings, cfg.water)
    t0 = time.process_time()
    wall0 = last = time.monotonic()
    t_s = 0.0
    events: list[Event] = []
    chunk = PROGRESS_CHUNK_S if not (cfg.scenario.winches or cfg.body) else WINCH_SAMPLE_S
    samples: dict[str, list[list[float]]] = {w.name: [] for w in cfg.scenario.winches}
    body_samples: list[list[float]] = []
    while t_s < duration_s:
        t_s = min(duration_s, t_s + chunk)
        snap = sim.advance_to(t_s)
        events += snap.events
        for w in snap.winches:
            samples[w.name].append([snap.t_s, w.paid_out_m, w.line_speed_mps, w.line_tension_n])
        if cfg.body is not None and snap.bodies:
            q = snap.bodies[0].orientation_wxyz
            body_samples.append([snap.t_s, *attitude_deg(cfg.body.rest.orientation_wxyz, q)])
        now = time.monotonic()
        if progress and t_s < duration_s and now - last >= PROGRESS_EVERY_S:
            last = now
            print(f'simulate: t = {t_s:g} of {duration_s:g} s ({100.0 * t_s / duration_s:.1f} %), '
                  f'{now - wall0:.0f} s wall, {time.process_time() - t0:.0f} s CPU', file=sys.stderr, flush=True)
    cpu_s = time.process_time() - t0
    out: dict[str, Any] = {
        'scenario': cfg.name,
        'duration_s': duration_s,
        'events': [e.as_dict() for e in events],
        'peak_tension_n': sim.peak_tension_n,
        'final': state_dict(snap),
        'cpu_s': cpu_s,
    }
    if samples:  # each winch every WINCH_SAMPLE_S: [t_s, paid-out m, line speed m/s, line tension N]
        out['winch_samples'] = samples
        out['winch_sampled_max_line_tension_n'] = {n: max(r[3] for r in rows) for n, rows in samples.items()}
    if cfg.body is not None:
        out['body_rest'] = body_rest_dict(cfg)
        out['body_samples'] = body_samples
        if body_samples:
            worst = max(body_samples, key=lambda r: r[4])
            out['body_max_tilt'] = {'t_s': worst[0], 'tilt_deg': worst[4], 'roll_deg': worst[1], 'pitch_deg': worst[2]}
    return out


def command(args: argparse.Namespace) -> int:
    check_duration(args.duration)
    cfg = load(args.config, args.set)
    if args.out:
        from ..ros.offline_bag import write_simulation_bag  # the bag writer, only when asked for
        write_simulation_bag(cfg, args.duration, args.out, publish_rate_hz=args.publish_rate)
    result = run(cfg, args.duration, progress=True)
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
        who = e.get('winch') or e['string'] or '-'
        print(f"  t = {e['t_s']:.9f} s  {e['kind']:<11} {who:<4} speed {e['load_speed_before_mps']:.6f} -> "
              f"{e['load_speed_after_mps']:.6f} m/s")
    if len(result['events']) > 12:
        print(f"  ... {len(result['events']) - 12} more (use --json)")
    print('peak tension: ' + ', '.join(f'{k} {v:.4f} N' for k, v in result['peak_tension_n'].items()))
    f = result['final']
    print(f"final: t = {f['t_s']:.3f} s, mode {f['mode']}, position "
          f"({', '.join(f'{c:.6f}' for c in f['position_m'])}) m")
    for name, w in f['winches'].items():
        print(f"winch {name}: paid out {w['paid_out_m']:.6f} m, line speed {w['line_speed_mps']:.6f} m/s, line "
              f"tension {w['line_tension_n']:.4f} N{' (braked)' if w['braked'] else ''}; largest line tension "
              f"sampled every {WINCH_SAMPLE_S:g} s {result['winch_sampled_max_line_tension_n'][name]:.4f} N")
    if 'body_rest' in result:
        print_body(result)
    if args.out:
        print(f'bag written: {args.out}')
    return 0


def print_body(result: dict[str, Any]) -> None:
    """The body's lines of the text report: its rest, its final attitude, its largest tilt."""
    rest = result['body_rest']
    print(f"body at rest: CoG ({', '.join(f'{c:.6f}' for c in rest['position_m'])}) m, roll {rest['roll_deg']:.4f} "
          f"deg, pitch {rest['pitch_deg']:.4f} deg (from level); tensions "
          + ', '.join(f'{k} {v:.4f} N' for k, v in rest['tensions_n'].items()))
    if result['body_samples']:
        t, roll, pitch, yaw, tilt = result['body_samples'][-1]
        print(f'body at t = {t:.3f} s from its rest attitude: roll {roll:.4f}, pitch {pitch:.4f}, yaw {yaw:.4f}, '
              f'tilt {tilt:.4f} deg')
        w = result['body_max_tilt']
        print(f"largest tilt sampled every {WINCH_SAMPLE_S:g} s: {w['tilt_deg']:.4f} deg at t = {w['t_s']:.3f} s "
              f"(roll {w['roll_deg']:.4f}, pitch {w['pitch_deg']:.4f} deg)")
