"""``multistring-sim sweep SPEC.yaml --out DIR``: an operability sweep (see app.sweep)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..app import sweep as sw


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = subparsers.add_parser(
        'sweep', help='operability sweep: sea states x designs x seeds -> table and heat map',
        description='Run every case of a sweep spec (YAML; or the shipped example name '
                    'davit_rescue_boat) on a local process pool, or on Dask with --scheduler.  '
                    'Writes DIR/results.parquet, DIR/results.csv, DIR/operability.png; finished '
                    'cases are kept in DIR/cases.jsonl, so re-running resumes.  Before the first case it '
                    'prints the case count and an estimated wall time (from a short calibration run, or from '
                    'the finished cases of an earlier run); Ctrl-C stops it within a second or two, keeping '
                    'every finished case.')
    p.add_argument('spec', help='sweep spec YAML file, or a shipped example name')
    p.add_argument('--out', required=True, type=Path, metavar='DIR', help='output directory')
    p.add_argument('--workers', type=int, default=None, metavar='N',
                   help='local worker processes (default: CPU count; 1 runs in this process)')
    p.add_argument('--scheduler', metavar='ADDRESS', default=None,
                   help='Dask distributed scheduler address (tcp://host:8786) instead of the local pool')
    p.add_argument('--no-progress', action='store_true', help='no progress bar')
    p.add_argument('--json', action='store_true', help='print a JSON summary on stdout')
    p.set_defaults(func=sweep_command)


def sweep_command(args: argparse.Namespace) -> int:
    spec = sw.load_sweep_spec(args.spec)  # validates every case before any runs
    if args.workers is not None and args.workers < 1:
        from ..errors import ConfigError
        raise ConfigError('--workers', args.workers, 'an integer >= 1')
    res = sw.run_sweep(spec, args.out, workers=args.workers, scheduler=args.scheduler,
                       progress=not args.no_progress)
    summary = {
        'cases': len(spec.cases), 'computed': res.computed, 'reused': res.reused,
        'failed': len(res.failures), 'operable': sum(bool(r['operable']) for r in res.rows),
        'wall_s': res.wall_s, 'out': str(res.out_dir),
        'failures': res.failures,
    }
    if args.json:
        print(json.dumps(summary, indent=2, allow_nan=False))
    else:
        print(f'{summary["cases"]} cases: {res.computed} computed, {res.reused} reused, '
              f'{len(res.failures)} failed; {summary["operable"]} operable; '
              f'table {res.out_dir / "results.parquet"} (+ .csv), heat map {res.out_dir / "operability.png"}')
    return 1 if res.failures else 0
