"""``multistring-sim bag repair BAG`` and ``multistring-sim bag info BAG``."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..logs.bag_reader import BagReader, file_is_complete
from ..logs.repair import repair_bag


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    parser = subparsers.add_parser('bag', help='inspect and repair rosbag2 MCAP bags',
                                   description='Inspect and repair rosbag2 bags with MCAP storage.')
    sub = parser.add_subparsers(dest='bag_command', required=True, metavar='ACTION')

    repair = sub.add_parser(
        'repair', help="complete a bag whose writer was killed",
        description='Complete the .mcap files of a bag whose writer was killed (summary, index, '
                    'rosbag2 record) and rebuild metadata.yaml.  Each rewritten file is copied, '
                    'verified, then swapped in.  The originals of every rewritten file and of a '
                    'replaced metadata.yaml are kept beside the bag, in BAG.orig/ (BAG.orig1/, ... '
                    'after earlier repairs; FILE.orig for a bare .mcap), never inside the bag folder.')
    repair.add_argument('bag', type=Path, metavar='BAG', help='bag directory or .mcap file')
    repair.add_argument('--no-backup', action='store_true',
                        help='do not keep the originals (in BAG.orig/)')
    repair.set_defaults(func=repair_command)

    info = sub.add_parser('info', help='topics, types, counts and times of a bag',
                          description='Print what a bag holds (like "ros2 bag info").')
    info.add_argument('bag', type=Path, metavar='BAG', help='bag directory or .mcap file')
    info.set_defaults(func=info_command)


def repair_command(args: argparse.Namespace) -> int:
    report = repair_bag(args.bag, keep_backup=not args.no_backup)
    print(report.describe())
    return 0


def info_command(args: argparse.Namespace) -> int:
    reader = BagReader(args.bag, allow_truncated=True)
    counts: dict[str, int] = {}
    start = end = None
    for rec in reader.records(decode=False):
        counts[rec.topic] = counts.get(rec.topic, 0) + 1
        start = rec.log_time_ns if start is None else min(start, rec.log_time_ns)
        end = rec.log_time_ns if end is None else max(end, rec.log_time_ns)
    topics = reader.topics()
    print(f'Bag:      {args.bag}')
    print(f'Files:    {", ".join(p.name for p in reader.files)}')
    incomplete = [p.name for p in reader.files if not file_is_complete(p)]
    if reader.metadata is None and not args.bag.is_file():
        incomplete.append('metadata.yaml (missing)')
    print(f'Complete: {"yes" if not incomplete else "no: " + ", ".join(incomplete)}')
    if start is not None and end is not None:
        print(f'Start:    {start} ns')
        print(f'Duration: {(end - start) / 1e9:.6f} s')
    print(f'Messages: {sum(counts.values())}')
    print('Topics:')
    width = max((len(t) for t in topics), default=0)
    for name, topic in sorted(topics.items()):
        qos = topic.offered_qos_profiles[0] if topic.offered_qos_profiles else None
        qos_text = f'{qos.reliability}/{qos.durability}/depth {qos.depth}' if qos else 'no QoS'
        print(f'  {name:<{width}}  {topic.type_name}  {counts.get(name, 0)} msgs  {qos_text}')
    for problem in reader.problems:
        print(f'Problem:  {problem}')
    return 0 if not reader.problems and not incomplete else 1
