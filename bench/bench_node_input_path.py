"""The simulator node's input -> pose path split into its parts, in process.

    python bench/bench_node_input_path.py [--case 0.8|sea] [--inputs 1100] [--idle-s 0.0097]

A ``SimulatorNode`` on the DDS transport (system clock, ``publish_on_input``, 1 kHz physics, 100 Hz inputs
paced on the wall clock) is fed its input messages directly -- each serialized and decoded first, as a take
would -- and the steps of each input's path are timed with ``time.perf_counter_ns`` by wrapping them at class
level (the node's code unchanged): the conditioner's ``take_accel`` / ``take_imu``,
``SimulatorNode._do_tick``, ``Monitor.advance``, ``Simulation.advance_to``, the compiled kernel call
(the tick path's ``Simulation._sampled_run`` or the general path's ``_run_kernel``, with its evaluation count),
the snapshot (``Simulation._snapshot_of``) and the first
``DdsPublisher.publish`` (the pose; where the node writes its pose in one call, ``SimulatorNode._write_pose``,
that call: its "pose publish" then holds the build, and the sums "callback -> _do_tick" and "advance returns
-> pose written" compare trees); after the pose, the builds of the other every-tick messages
(``MessageBuilder.twist``, ``joint_state``, ``wrenches``, ``tf``), ``Monitor.report`` and the callback's
return. It prints p50 / p90 / p99 of each part and of the whole (start -> pose written; pose written ->
callback returns), and the kernel calls' evaluation counts. The node's pause after the pose (``pose_yield_s``)
is set to 0 here: these are CPU costs. No transport wake or wire is in these figures
(``bench_dds_transport.py`` has the transport's share, ``bench_node_latency.py`` the whole path between
processes). By default the process is not idle between inputs (it waits in a busy loop): these are the node's
own CPU costs on the path, warm. ``--idle-s S``: it sleeps ``S`` (``time.sleep``; less when the input is due
sooner) before each input instead, then waits in the busy loop for the input's due time if any is left, as the
real node idles between its 100 Hz inputs: the path's costs COLD (on this VM, code and data touched after a
~10 ms idle run 2-4x slower; ``--idle-s 0.0097`` is the real node's). Each input's message is decoded, and the
garbage collector run (once, before the first input measured), before the pause. Case ``0.8``: the V swayed at
0.8 x its limit (support/accel); ``sea``: the elastic four-string in the irregular sea (support/imu).
"""

from __future__ import annotations

import argparse
import collections
import gc
import os
import sys
import time
from collections.abc import Callable
from typing import Any

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bench_node_latency as lat  # noqa: E402

#: The parts printed: (from mark, to mark, label).
PARTS = (('start', 'cond0', 'callback -> conditioner'), ('cond0', 'cond1', 'conditioner take'),
         ('cond1', 'tick0', '_take -> _do_tick'), ('tick0', 'madv0', '_do_tick -> Monitor.advance'),
         ('madv0', 'sadv0', 'Monitor.advance -> advance_to'), ('sadv0', 'kern0', 'advance_to -> kernel'),
         ('kern0', 'kern1', 'kernel call'), ('kern1', 'snap0', 'kernel -> snapshot'),
         ('snap0', 'snap1', 'snapshot'), ('snap1', 'madv1', 'snapshot -> Monitor.advance returns'),
         ('madv1', 'pub0', 'pose build'), ('pub0', 'pub1', 'pose publish (serialize + write)'),
         ('start', 'tick0', 'sum: callback -> _do_tick'), ('madv1', 'pub1', 'sum: advance returns -> pose written'),
         ('start', 'pub1', 'start -> pose written'),
         ('tw0', 'tw1', 'after the pose: twist build'), ('js0', 'js1', 'after the pose: joint_state build'),
         ('wr0', 'wr1', 'after the pose: wrenches build'), ('tf0', 'tf1', 'after the pose: tf build'),
         ('rep0', 'rep1', 'after the pose: Monitor.report'), ('pub1', 'end', 'pose written -> callback returns'))


def _wrap(cls: type, name: str, key: str, marks: dict[str, int], counts: list[int] | None = None) -> None:
    """Mark ``key0`` / ``key1`` at the first call of ``cls.name`` in an input's path (and, with
    ``counts``, keep the kernel's evaluation count: the call's fourth result)."""
    f: Callable[..., Any] = getattr(cls, name)
    pc = time.perf_counter_ns

    def wrapped(*a: Any, **k: Any) -> Any:
        marks.setdefault(key + '0', pc())
        out = f(*a, **k)
        marks.setdefault(key + '1', pc())
        if counts is not None and out is not None:
            counts.append(int(out[3]))
        return out
    setattr(cls, name, wrapped)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--case', default='0.8', help="the V's sway factor (a number) or 'sea'")
    ap.add_argument('--inputs', type=int, default=1100, help='inputs measured (after 300 of warm-up)')
    ap.add_argument('--domain', type=int, default=79)
    ap.add_argument('--idle-s', type=float, default=0.0,
                    help='sleep this long before each input (the real node idles ~0.0097 s between inputs: cold)')
    a = ap.parse_args()
    from multistring_sim.app import conditioner, monitor
    from multistring_sim.physics import simulation
    from multistring_sim.ros import messages, simulator_node, transport_dds
    sway = None if a.case == 'sea' else float(a.case)
    warm = 300
    base, kind, inputs = lat.scenario(sway, warm + a.inputs)
    node = transport_dds.DdsNode('simulator', domain_id=a.domain, loopback=True, parameter_overrides={
        'use_sim_time': False, **base, 'physics_rate_hz': 1000.0, 'publish_rate_hz': 100.0, 'input_timeout_s': 5.0,
        'publish_on_input': True, 'swl_n': 1e6, 'diagnostics_rate_hz': 1.0, 'pose_yield_s': 0.0})
    try:
        marks: dict[str, int] = {}
        nfev: list[int] = []
        # (wrapped before the node is made: it binds the conditioner's take methods into its input callbacks)
        _wrap(conditioner.SupportConditioner, 'take_accel', 'cond', marks)
        _wrap(conditioner.SupportConditioner, 'take_imu', 'cond', marks)
        _wrap(simulator_node.SimulatorNode, '_do_tick', 'tick', marks)
        _wrap(monitor.Monitor, 'advance', 'madv', marks)
        _wrap(simulation.Simulation, 'advance_to', 'sadv', marks)
        # the kernel call: the tick path's (_sampled_run: a node's no-event tick) or the general path's
        _wrap(simulation.Simulation, '_sampled_run', 'kern', marks, nfev)
        _wrap(simulation.Simulation, '_run_kernel', 'kern', marks, nfev)
        _wrap(simulation.Simulation, '_snapshot_of', 'snap', marks)  # (snapshot() and the tick path's end)
        for name, key in (('twist', 'tw'), ('joint_state', 'js'), ('wrenches', 'wr'), ('tf', 'tf')):
            _wrap(messages.MessageBuilder, name, key, marks)
        _wrap(monitor.Monitor, 'report', 'rep', marks)
        app = simulator_node.SimulatorNode(node)
        if hasattr(app, '_write_pose'):  # the pose written in one call (MessageBuilder.pose_writer): its build too
            holder = type('PoseWrite', (), {'write': staticmethod(app._write_pose)})
            _wrap(holder, 'write', 'pub', marks)
            app._write_pose = holder.write
        else:
            _wrap(transport_dds.DdsPublisher, 'publish', 'pub', marks)
        msg_type = transport_dds.msg_type
        cls = msg_type('geometry_msgs/msg/AccelStamped' if kind == 'accel' else 'sensor_msgs/msg/Imu')
        take = app.on_accel if kind == 'accel' else app.on_imu
        idle_s = a.idle_s
        t0 = time.time_ns()
        rows = []
        late_ns = 0
        slept: list[int] = []
        for j in range(warm + a.inputs):
            due = t0 + j * 10_000_000
            m = cls.deserialize(lat.input_message(cls, kind, inputs[j], node.time_msg(due)).serialize())
            if j == warm - 50:  # (50 inputs before the first measured: the pause after the collection made up)
                gc.collect()
                gc.freeze()
            if j == warm:
                del nfev[:]
            if idle_s > 0.0:  # the pause, never past the input's due time (the inputs stay at 100 Hz)
                s0 = time.perf_counter_ns()
                time.sleep(min(idle_s, max(0.0, (due - time.time_ns()) * 1e-9)))
                if j >= warm:
                    slept.append(time.perf_counter_ns() - s0)
            while time.time_ns() < due:
                pass
            if j >= warm:
                late_ns = max(late_ns, time.time_ns() - due)
            marks.clear()
            marks['start'] = time.perf_counter_ns()
            take(m)
            marks['end'] = time.perf_counter_ns()
            if j >= warm:
                rows.append(dict(marks))
    finally:
        node.destroy()
    print(f'simulator node input -> pose in process, case {a.case}, {a.inputs} inputs at 100 Hz, 1 kHz physics, '
          f'publish_on_input; load average {os.getloadavg()[0]:.2f}')
    if idle_s > 0.0:
        slept.sort()
        print(f'  idle before each input: up to {idle_s:g} s (to the input\'s due time), slept p50 '
              f'{slept[len(slept) // 2] / 1e6:.2f} ms, p1 {slept[len(slept) // 100] / 1e6:.2f} ms; latest input '
              f'{late_ns / 1e6:.2f} ms after its due time')
    for m0, m1, label in PARTS:
        v = sorted(r[m1] - r[m0] for r in rows if m0 in r and m1 in r)
        if v:
            print(f'  {label:38s} p50 {v[len(v) // 2] / 1e3:7.1f}  p90 {v[int(0.9 * len(v))] / 1e3:7.1f}  '
                  f'p99 {v[int(0.99 * (len(v) - 1))] / 1e3:7.1f} us')
    print('  kernel evaluations per call (count: calls):', dict(sorted(collections.Counter(nfev).items())))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
