"""Bag writer throughput and CPU share for realistic simulator messages (zstd chunks).

Usage: python bench/bench_bag_write.py [--seconds 10] [--rate 20000] [--out DIR]

1. raw:      write_raw() of pre-serialised CDR payloads as fast as possible (what the recorder
             does with bytes received from DDS): messages/s, payload MB/s, file MB/s, CPU share.
2. paced:    write_raw() at --rate messages/s for --seconds (a recorder under a fixed load):
             CPU share of one core used by the writer, and whether the rate was sustained.
3. serialise: write() of message objects (serialise + store; what `simulate --out` does).

The messages are one cycle of every topic of a four-string simulator (12 topics, 2.4 kB a cycle,
from multistring_sim.logs.samples), with time stamps advancing 1 ms per cycle.
"""

from __future__ import annotations

import argparse
import resource
import shutil
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from multistring_sim.logs.bag_writer import BagWriter, BagWriterConfig  # noqa: E402
from multistring_sim.logs.samples import CONTRACT_TOPICS, contract_messages  # noqa: E402
from multistring_sim.logs.schemas import JAZZY  # noqa: E402

T0_NS = 1_700_000_000_000_000_000


def cpu_s() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def payloads(cycles: int) -> list[list[tuple[str, bytes]]]:
    out = []
    for k in range(cycles):
        msgs = contract_messages(k, T0_NS + k * 1_000_000)
        out.append([(t, JAZZY.serialize(m)) for t, m in msgs.items()])
    return out


def open_writer(path: Path) -> BagWriter:
    w = BagWriter(path, config=BagWriterConfig())
    for topic, type_name in CONTRACT_TOPICS.items():
        w.add_topic(topic, type_name)
    return w


def bench_raw(root: Path, cycles: list[list[tuple[str, bytes]]], seconds: float) -> None:
    path = root / 'raw'
    w = open_writer(path)
    n = payload = 0
    wall0, cpu0 = time.perf_counter(), cpu_s()
    k = 0
    while time.perf_counter() - wall0 < seconds:
        base = T0_NS + k * 1_000_000
        for i, (topic, data) in enumerate(cycles[k % len(cycles)]):
            w.write_raw(topic, data, base + i * 1000, base)
            payload += len(data)
        n += len(CONTRACT_TOPICS)
        k += 1
    w.close()
    wall, cpu = time.perf_counter() - wall0, cpu_s() - cpu0
    size = sum(p.stat().st_size for p in path.glob('*.mcap'))
    print(f'raw:       {n} messages in {wall:.2f} s = {n / wall:,.0f} messages/s; '
          f'payload {payload / wall / 1e6:.1f} MB/s, file {size / wall / 1e6:.2f} MB/s '
          f'(zstd ratio {payload / size:.1f}); CPU {cpu / wall * 100:.0f} % of one core')


def bench_paced(root: Path, cycles: list[list[tuple[str, bytes]]], seconds: float, rate: float) -> None:
    path = root / 'paced'
    w = open_writer(path)
    per_cycle = len(CONTRACT_TOPICS)
    cycle_period = per_cycle / rate
    n = 0
    wall0, cpu0 = time.perf_counter(), cpu_s()
    k = 0
    behind_max = 0.0
    while True:
        due = wall0 + k * cycle_period
        now = time.perf_counter()
        if due - wall0 >= seconds:
            break
        if due > now:
            time.sleep(due - now)
        else:
            behind_max = max(behind_max, now - due)
        base = T0_NS + k * 1_000_000
        for i, (topic, data) in enumerate(cycles[k % len(cycles)]):
            w.write_raw(topic, data, base + i * 1000, base)
        n += per_cycle
        k += 1
    wall, cpu = time.perf_counter() - wall0, cpu_s() - cpu0
    t_close = time.perf_counter()
    w.close()
    close_s = time.perf_counter() - t_close
    print(f'paced:     {n} messages at a target of {rate:,.0f}/s over {wall:.2f} s '
          f'= {n / wall:,.0f} messages/s achieved, at most {behind_max * 1e3:.1f} ms behind schedule; '
          f'CPU {cpu / wall * 100:.1f} % of one core; close {close_s * 1e3:.0f} ms')


def bench_serialise(root: Path, seconds: float) -> None:
    path = root / 'ser'
    w = open_writer(path)
    msgs_cycles = [contract_messages(k, T0_NS + k * 1_000_000) for k in range(200)]
    n = 0
    wall0, cpu0 = time.perf_counter(), cpu_s()
    k = 0
    while time.perf_counter() - wall0 < seconds:
        base = T0_NS + k * 1_000_000
        for i, (topic, msg) in enumerate(msgs_cycles[k % len(msgs_cycles)].items()):
            w.write(topic, msg, base + i * 1000)
        n += len(CONTRACT_TOPICS)
        k += 1
    w.close()
    wall, cpu = time.perf_counter() - wall0, cpu_s() - cpu0
    print(f'serialise: {n} messages in {wall:.2f} s = {n / wall:,.0f} messages/s (serialise + write); '
          f'CPU {cpu / wall * 100:.0f} % of one core')


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seconds', type=float, default=10.0)
    parser.add_argument('--rate', type=float, default=20_000.0, help='paced messages/s')
    parser.add_argument('--out', type=Path, default=None, help='directory for the bags (default: temp)')
    args = parser.parse_args()
    root = args.out or Path(tempfile.mkdtemp(prefix='bench_bag_'))
    root.mkdir(parents=True, exist_ok=True)
    try:
        cycles = payloads(500)
        size = sum(len(d) for _, d in cycles[0])
        print(f'messages: {len(CONTRACT_TOPICS)} topics, {size} bytes of CDR per cycle; '
              f'chunks {BagWriterConfig().chunk_size_bytes} B, zstd; python {sys.version.split()[0]}')
        bench_raw(root, cycles, args.seconds)
        bench_paced(root, cycles, args.seconds, args.rate)
        bench_serialise(root, args.seconds)
    finally:
        if args.out is None:
            shutil.rmtree(root, ignore_errors=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
