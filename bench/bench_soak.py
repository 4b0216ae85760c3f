"""Soak: feed the simulator node support/accel at 100 Hz for a while and print its memory growth (MB/h).

    python bench/bench_soak.py --seconds 1200                 # in process, memory transport, paced 100 Hz
    python bench/bench_soak.py --seconds 1200 --fast          # same, as fast as it goes (simulated time)
    python bench/bench_soak.py --seconds 600 --dds            # the simulator as a process over DDS loopback

Goal (issue 9): at most 5 MB of growth over 1 h.  The memory in use (``VmRSS + VmSwap``) is sampled
every ``--every`` seconds; the slope is the least-squares line through the samples after the
first 10 % (warm-up: caches, the integrator, the allocator's arenas), in MB per hour of the feed's
time (= wall time when paced; simulated time with ``--fast``).  The node runs the V (alpha 30 deg,
2 kg) on a sway of ``--sway`` times its stability limit at 0.5 Hz, so it publishes every output.
"""

from __future__ import annotations

import argparse
import math
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time

G = 9.81
PARAMS = {'geometry.alpha_deg': 30.0, 'mass_kg': 2.0, 'input_timeout_s': 5.0}


def rss_mb(pid: int | None = None) -> float:
    """Resident plus swapped-out memory of the process (VmRSS + VmSwap), MB: on a busy machine the
    kernel swaps idle pages out, which lowers VmRSS alone without the process freeing anything."""
    kb = {}
    with open(f'/proc/{pid or "self"}/status') as f:
        for line in f:
            key = line.split(':', 1)[0]
            if key in ('VmRSS', 'VmSwap'):
                kb[key] = int(line.split()[1])
    return (kb.get('VmRSS', 0) + kb.get('VmSwap', 0)) / 1024.0 if kb else math.nan


def slope_mb_per_h(samples: list[tuple[float, float]]) -> tuple[float, float]:
    """(slope MB/h after the warm-up, growth MB over that span)."""
    keep = samples[len(samples) // 10:]
    if len(keep) < 3:
        return math.nan, math.nan
    t = [s for s, _ in keep]
    m = [v for _, v in keep]
    tm, mm = statistics.fmean(t), statistics.fmean(m)
    den = sum((x - tm) ** 2 for x in t)
    slope_s = sum((x - tm) * (y - mm) for x, y in zip(t, m, strict=True)) / den if den else math.nan
    return slope_s * 3600.0, m[-1] - m[0]


def accel(k: int, sway: float) -> float:
    amp = sway * G * math.tan(math.radians(30.0))
    return amp * math.sin(2.0 * math.pi * 0.5 * k * 0.01)


def soak_memory(seconds: float, every_s: float, sway: float, fast: bool) -> list[tuple[float, float]]:
    """In process on the memory transport: a sample, then the clock, every 10 ms."""
    from multistring_sim.ros.memory_transport import MemoryBus, MemoryNode
    from multistring_sim.ros.simulator_node import SimulatorNode
    bus = MemoryBus(keep_last=1)  # the bus keeps only the newest message per topic: no growth of its own
    node = MemoryNode('simulator', parameter_overrides={'use_sim_time': True, **PARAMS}, bus=bus)
    SimulatorNode(node)
    A = node.msg_type('geometry_msgs/msg/AccelStamped')
    samples: list[tuple[float, float]] = []
    wall0 = time.monotonic()
    n = round(seconds * 100)
    next_sample = 0.0
    for k in range(n + 1):
        t_s = k * 0.01
        m = A()
        m.header.frame_id = 'support'
        m.header.stamp = node.time_msg(k * 10_000_000)
        m.accel.linear.x = accel(k, sway)
        node.deliver('support/accel', m)
        node.advance_clock_to(k * 10_000_000)
        if not fast:
            lag = wall0 + t_s - time.monotonic()
            if lag > 0:
                time.sleep(lag)
        if t_s >= next_sample:
            samples.append((t_s, rss_mb()))
            next_sample += every_s
            if len(samples) % 10 == 0:
                s, g = slope_mb_per_h(samples)
                print(f'  t {t_s:8.1f} s  RSS {samples[-1][1]:7.1f} MB  slope so far {s:7.2f} MB/h', flush=True)
    node.destroy()
    return samples


def soak_dds(seconds: float, every_s: float, sway: float, domain: int) -> list[tuple[float, float]]:
    """The simulator process (system clock) fed over Cyclone DDS loopback at 100 Hz, paced."""
    from multistring_sim.ros.transport_dds import DdsNode
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), MULTISTRING_SIM_DDS_LOOPBACK='1')
    with tempfile.NamedTemporaryFile('w', suffix='.yaml', delete=False) as f:
        f.write('simulator:\n  ros__parameters:\n' + ''.join(f'    {k}: {v}\n' for k, v in PARAMS.items()))
        params_file = f.name
    proc = subprocess.Popen([sys.executable, '-m', 'multistring_sim.ros.simulator_node', '--transport', 'dds',
                             '--ros-args', '--params-file', params_file], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    feeder = DdsNode('soak_feeder', domain_id=domain, loopback=True)
    try:
        A = feeder.msg_type('geometry_msgs/msg/AccelStamped')
        pub = feeder.create_publisher('geometry_msgs/msg/AccelStamped', 'support/accel', 10)
        time.sleep(3.0)
        samples: list[tuple[float, float]] = []
        wall0 = time.monotonic()
        next_sample = 0.0
        for k in range(round(seconds * 100) + 1):
            t_s = k * 0.01
            m = A()
            m.header.frame_id = 'support'
            m.header.stamp = feeder.time_msg(time.time_ns())
            m.accel.linear.x = accel(k, sway)
            pub.publish(m)
            lag = wall0 + t_s - time.monotonic()
            if lag > 0:
                time.sleep(lag)
            if t_s >= next_sample:
                samples.append((t_s, rss_mb(proc.pid)))
                next_sample += every_s
                if len(samples) % 10 == 0:
                    s, _ = slope_mb_per_h(samples)
                    print(f'  t {t_s:8.1f} s  RSS {samples[-1][1]:7.1f} MB  slope so far {s:7.2f} MB/h', flush=True)
        return samples
    finally:
        feeder.destroy()
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
        os.unlink(params_file)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seconds', type=float, default=600.0, help='feed time, s (simulated with --fast)')
    ap.add_argument('--every', type=float, default=5.0, help='RSS sampling period, s')
    ap.add_argument('--sway', type=float, default=1.3, help='sway amplitude / stability limit (1.3: swinging)')
    ap.add_argument('--fast', action='store_true', help='in process, not paced: simulated time')
    ap.add_argument('--dds', action='store_true', help='the simulator as a process over DDS loopback')
    ap.add_argument('--domain', type=int, default=88)
    a = ap.parse_args()
    mode = 'DDS process, paced 100 Hz' if a.dds else ('in process, memory transport, ' +
                                                       ('as fast as it goes' if a.fast else 'paced 100 Hz'))
    print(f'soak: simulator node, V alpha 30 deg, sway {a.sway:g} x limit, support/accel 100 Hz, {a.seconds:g} s, '
          f'{mode}', flush=True)
    t0, c0 = time.monotonic(), time.process_time()
    samples = soak_dds(a.seconds, a.every, a.sway, a.domain) if a.dds else \
        soak_memory(a.seconds, a.every, a.sway, a.fast)
    slope, growth = slope_mb_per_h(samples)
    print(f'RSS {samples[0][1]:.1f} -> {samples[-1][1]:.1f} MB over {samples[-1][0]:.0f} s '
          f'({len(samples)} samples); after warm-up: {growth:+.2f} MB, slope {slope:+.2f} MB/h '
          f'(goal <= 5 MB over 1 h) | wall {time.monotonic() - t0:.0f} s, CPU {time.process_time() - c0:.0f} s')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
