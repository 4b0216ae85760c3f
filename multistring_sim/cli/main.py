"""``multistring-sim``: the offline command line.

parser -> ``command(args) -> int`` -> pure functions elsewhere.  Each subcommand lives in its
own module exposing ``register(subparsers)``; ``register`` adds a parser whose ``func`` default
is the command.  Package errors become one clear line on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from ..errors import MultistringError

#: Subcommand modules under multistring_sim.cli, in help order.
COMMAND_MODULES = (
    'demo_cmd',
    'simulate_cmd',
    'bag_cmd',
    'design_cmd',
    'sweep_cmd',
    'analyze_cmd',
    'replay_cmd',
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='multistring-sim',
        description='Offline tools of multistring_sim: simulate, replay, analyse, design.')
    sub = parser.add_subparsers(dest='command', required=True, metavar='COMMAND')
    for name in COMMAND_MODULES:
        importlib.import_module(f'{__package__}.{name}').register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except MultistringError as exc:
        print(f'multistring-sim {args.command}: error: {exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f'multistring-sim {args.command}: interrupted', file=sys.stderr)
        return 130


if __name__ == '__main__':  # pragma: no cover
    sys.exit(main())
