"""The DDS transport's own share of a sample's path, in process: input (the waitset's wake -> the callback)
and output (``publish`` of a PoseStamped -> written), against cyclonedds-python's plain API in the same run.

    PYTHONPATH=. python bench/bench_dds_transport.py [--n 400] [--domain 81]

* ``in``: a support/accel sample is written by a second participant of this process, then (after
  ``--gap`` ms idle, as between 100 Hz inputs, or at once: ``warm``) the node's ``_spin_once`` runs: the
  time from its waitset's return to the subscription's callback (the node as the simulator has it: two
  input subscriptions, the six parameter services, a timer).  Baseline: what bench_node_latency's echo
  does, ``WaitSet.wait`` then ``DataReader.take`` on a reader of the same topic, from the wait's return
  to the decoded sample in hand.
* ``out``: ``DdsPublisher.publish`` of a PoseStamped (serialize and write); baseline ``DataWriter.write``
  of the same message on the same writer.
* Cases interleaved sample by sample (the node's and the baseline's), so both see the same load;
  p50 / p99 and the ratio node / baseline.  The first samples of each case are left out (warm-up).

What is not here: the operating system's part (the receive thread's and the spinning thread's wake-ups,
loopback), which is most of bench_node_latency's ``in`` and ``out``, and the same for node and echo.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable
from typing import Any

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from multistring_sim.ros.node_api import QoS  # noqa: E402
from multistring_sim.ros.transport_dds import DdsNode, _delete_entity, dds_qos, msg_type  # noqa: E402

pc = time.perf_counter_ns


def _pct(v: list[int], q: float) -> float:
    v = sorted(v)
    return v[min(len(v) - 1, int(q * len(v)))] * 1e-3


def _line(label: str, node: list[int], base: list[int]) -> None:
    print(f'  {label:34s} node p50 {_pct(node, .5):6.1f} p99 {_pct(node, .99):6.1f} us | cyclonedds-python '
          f'p50 {_pct(base, .5):6.1f} p99 {_pct(base, .99):6.1f} us | p50 ratio {_pct(node, .5) / _pct(base, .5):.2f}',
          flush=True)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--n', type=int, default=400, help='samples per case')
    ap.add_argument('--gap', type=float, default=10.0, help='idle ms before each cold sample')
    ap.add_argument('--domain', type=int, default=81)
    a = ap.parse_args()
    from cyclonedds.core import InstanceState, ReadCondition, SampleState, ViewState, WaitSet
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic

    qin = QoS(10, True, False)
    baseline: list[Any] = []
    node = DdsNode('simulator', domain_id=a.domain, loopback=True, parameter_overrides={'use_sim_time': False})
    peer = DdsNode('bench_peer', domain_id=a.domain, loopback=True, parameter_overrides={'use_sim_time': False})
    try:
        A, P = msg_type('geometry_msgs/msg/AccelStamped'), msg_type('geometry_msgs/msg/PoseStamped')
        got: list[int] = []
        node.create_subscription('geometry_msgs/msg/AccelStamped', 'support/accel', lambda m: got.append(pc()), qin)
        node.create_subscription('sensor_msgs/msg/Imu', 'support/imu', lambda m: None, qin)
        node.create_timer(10.0, lambda: None)  # a timer, not due
        pose_pub = node.create_publisher('geometry_msgs/msg/PoseStamped', 'mass/pose')
        # the baseline's reader: the echo's (bench_node_latency.echo_child) on its own participant's topic
        dp = peer._dp
        base_topic = Topic(dp, 'rt/bench/support/accel', A)
        base_reader = DataReader(dp, base_topic, qos=dds_qos(qin))
        base_cond = ReadCondition(base_reader, SampleState.Any | ViewState.Any | InstanceState.Any)
        base_ws = WaitSet(dp)
        base_ws.attach(base_cond)
        baseline[:] = [base_ws, base_cond, base_reader, base_topic]
        to_node = peer.create_publisher('geometry_msgs/msg/AccelStamped', 'support/accel', qin)
        to_base = node.create_publisher('geometry_msgs/msg/AccelStamped', 'bench/support/accel', qin)
        peer.create_subscription('geometry_msgs/msg/PoseStamped', 'mass/pose', lambda m: None)
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and (to_node.matched_count() < 1 or to_base.matched_count() < 1
                                               or pose_pub.matched_count() < 1):
            time.sleep(0.02)
        woke: list[int] = []
        ws = node._waitset
        raw_wait = ws._waitset_wait

        def marked_wait(*args: Any) -> int:
            r = raw_wait(*args)
            woke.append(pc())
            return int(r)
        ws._waitset_wait = marked_wait  # the wait's return, marked (the spin's code unchanged)

        msg = A()
        msg.header.frame_id = 'support'
        msg.accel.linear.x = 0.5
        pose = P()
        pose.header.frame_id = 'support'
        pose.pose.position.z = -1.5

        def node_in(gap_s: float) -> int | None:
            got.clear()
            woke.clear()
            to_node.publish(msg)
            time.sleep(gap_s)
            node._spin_once(0.05)
            return got[0] - woke[0] if got and woke else None

        def base_in(gap_s: float) -> int | None:
            to_base.publish(msg)
            time.sleep(gap_s)
            base_ws.wait(50_000_000)
            t0 = pc()
            samples = base_reader.take(N=64)
            return pc() - t0 if samples else None

        def timed(f: Callable[[], None], gap_s: float) -> int:
            time.sleep(gap_s)
            t0 = pc()
            f()
            return pc() - t0

        print(f'load average {os.getloadavg()[0]:.2f}; {a.n} samples per case, interleaved; cold: after {a.gap:g} ms '
              'idle (as between 100 Hz inputs), warm: 0.5 ms')
        for label, gap_s in (('warm', 0.0005), (f'after {a.gap:g} ms idle', a.gap * 1e-3)):
            n_in: list[int] = []
            b_in: list[int] = []
            n_out: list[int] = []
            b_out: list[int] = []
            for k in range(a.n):
                x, y = node_in(gap_s), base_in(gap_s)
                p = timed(lambda: pose_pub.publish(pose), gap_s)
                q = timed(lambda: pose_pub._writer.write(pose), gap_s)
                if k >= 20 and x is not None and y is not None:
                    n_in.append(x)
                    b_in.append(y)
                    n_out.append(p)
                    b_out.append(q)
            _line(f'in  (wake -> callback), {label}', n_in, b_in)
            _line(f'out (publish PoseStamped), {label}', n_out, b_out)
        print(f'load average {os.getloadavg()[0]:.2f}')
    finally:
        for entity in baseline:  # deleted before their participant, children first (see DdsNode.destroy)
            _delete_entity(entity)
        node.destroy()
        peer.destroy()
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
