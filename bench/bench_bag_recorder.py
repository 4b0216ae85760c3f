"""Recorder node throughput over Cyclone DDS (loopback): messages/s recorded, MB/s written, CPU share.

Usage: python bench/bench_bag_recorder.py [--rate-hz 1000] [--topics 10] [--seconds 10] [--domain 95]

Starts the ``recorder`` node (DDS transport) as a process, publishes ``--topics`` topics of the
simulator contract at ``--rate-hz`` each for ``--seconds`` from this process (samples serialised
before the clock starts), waits until the recorder is idle again, stops it with SIGINT and reads
the bag back.  Prints: messages published and recorded per second, lost messages, MB/s of bag
written, the recorder's CPU share of one core while loaded, and how long it needed after the
last publication to catch up (its backlog).
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from cyclonedds._clayer import ddspy_write  # noqa: E402

from multistring_sim.logs.bag_reader import read_bag  # noqa: E402
from multistring_sim.logs.samples import CONTRACT_TOPICS, contract_messages  # noqa: E402
from multistring_sim.ros.node_api import DEFAULT_QOS  # noqa: E402
from multistring_sim.ros.transport_dds import DdsNode, msg_type  # noqa: E402

T0_NS = 1_700_000_000_000_000_000


def to_dds(obj):
    if hasattr(obj, '__msgtype__'):
        return msg_type(obj.__msgtype__)(**{f.name: to_dds(getattr(obj, f.name)) for f in dataclasses.fields(obj)
                                            if f.name != '__msgtype__' and not f.name.isupper()})
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, list):
        return [to_dds(x) for x in obj]
    return obj


def cpu_s(pid: int) -> float:
    with open(f'/proc/{pid}/stat') as f:
        fields = f.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--rate-hz', type=float, default=1000.0, help='publication rate of each topic')
    parser.add_argument('--topics', type=int, default=10, help='how many topics (at most 10)')
    parser.add_argument('--seconds', type=float, default=10.0)
    parser.add_argument('--domain', type=int, default=95)
    args = parser.parse_args()
    load = [t for t in CONTRACT_TOPICS if t not in ('/lars/markers', '/diagnostics')][:args.topics]
    bag = Path(tempfile.mkdtemp(prefix='bench_rec_')) / 'bag'
    env = dict(os.environ, PYTHONPATH=str(REPO), ROS_DOMAIN_ID=str(args.domain),
               MULTISTRING_SIM_DDS_LOOPBACK='1')
    proc = subprocess.Popen([sys.executable, '-m', 'multistring_sim.ros.recorder_node', '--transport', 'dds',
                             '--ros-args', '-r', '__ns:=/lars', '-p', f'bag_path:={bag}',
                             '-p', 'string_names:=[s1, s2, s3, s4]'],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    node = DdsNode('bench_player', '/lars', domain_id=args.domain, loopback=True)
    cycles = int(args.seconds * args.rate_hz)
    try:
        pubs = [node.create_publisher(CONTRACT_TOPICS[t], t, DEFAULT_QOS) for t in load]
        base = contract_messages(0, T0_NS)
        msgs = [to_dds(base[t]) for t in load]
        Time = msg_type('builtin_interfaces/msg/Time')
        payloads = []
        for k in range(cycles):
            sec, nsec = divmod(T0_NS + k * 1_000_000, 1_000_000_000)
            row = []
            for pub, msg in zip(pubs, msgs, strict=True):
                if hasattr(msg, 'header'):
                    msg.header.stamp = Time(sec=sec, nanosec=nsec)
                else:
                    msg.data = float(k)
                data = msg.serialize()
                row.append((pub._writer._ref, data.ljust((len(data) + 3) & ~3, b'\0')))
            payloads.append(row)
        payload_bytes = sum(len(d) for row in payloads for _, d in row)
        end = time.monotonic() + 60
        while not all(p.matched_count() >= 1 for p in pubs):
            if time.monotonic() > end or proc.poll() is not None:
                print('recorder did not come up:', proc.communicate()[1][-2000:])
                return 1
            time.sleep(0.05)
        time.sleep(0.5)
        cpu0, t0 = cpu_s(proc.pid), time.monotonic()
        period = 1.0 / args.rate_hz
        failed_writes = 0
        for k in range(cycles):
            delay = t0 + k * period - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            for ref, data in payloads[k]:
                if ddspy_write(ref, data) < 0:
                    failed_writes += 1
        t_pub = time.monotonic() - t0
        cpu_pub = cpu_s(proc.pid) - cpu0
        last = cpu_s(proc.pid)
        while True:  # backlog: until the recorder is idle
            time.sleep(0.25)
            now = cpu_s(proc.pid)
            if now - last < 0.02:
                break
            last = now
        t_idle = time.monotonic() - t0 - 0.25
        cpu_total = cpu_s(proc.pid) - cpu0
    finally:
        node.destroy()
    proc.send_signal(signal.SIGINT)
    proc.communicate(timeout=60)
    records = read_bag(bag, decode=False)
    counts = {t: 0 for t in load}
    for r in records:
        if r.topic in counts:
            counts[r.topic] += 1
    sent = cycles * len(load)
    got = sum(counts.values())
    size = sum(p.stat().st_size for p in bag.glob('*.mcap'))
    print(f'load:      {len(load)} topics x {args.rate_hz:.0f} Hz = {sent / args.seconds:,.0f} messages/s offered '
          f'for {args.seconds:.0f} s ({payload_bytes / args.seconds / 1e6:.2f} MB/s of CDR); '
          f'published in {t_pub:.2f} s')
    print(f'publisher: {failed_writes} writes failed (reliable writer blocked past its 100 ms limit: '
          'back-pressure from a recorder that is behind)')
    print(f'recorded:  {got} of {sent} messages (lost {sent - got}; per topic: '
          f'{", ".join(str(sent // len(load) - c) for c in counts.values())})')
    print(f'recorder:  CPU {cpu_pub / t_pub * 100:.0f} % of one core while loaded; caught up '
          f'{max(0.0, t_idle - t_pub):.2f} s after the last publication; '
          f'sustained {got / max(t_idle, t_pub):,.0f} messages/s; bag {size / max(t_idle, t_pub) / 1e6:.2f} MB/s '
          f'written ({size / 1e6:.1f} MB, zstd); CPU {cpu_total:.1f} s in all')
    return 0


if __name__ == '__main__':
    sys.exit(main())
