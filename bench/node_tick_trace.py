"""The simulator node's process with a timing trace of every tick, for bench_node_latency's ``--trace``.

    python bench/node_tick_trace.py OUT.json [simulator arguments: --transport dds --ros-args ...]

Runs ``multistring_sim.ros.simulator_node.main`` unchanged, with the node's steps wrapped at class level
(no change to the node's code): each input's arrival in the node's callback (``_on_input``), each tick
(``_do_tick``: on an input or on the timer), the core's advance (``Monitor.advance``), the pose's write
called and returned (``pose_write``, ``pose``: the node's ``MessageBuilder.pose_writer`` write, or the
transport's ``publish`` on ``mass/pose``: serialize and write), the report (the margin's computation counted),
the markers' and ``/diagnostics``' builds, and every collection of Python's cyclic garbage collector
(``gc.callbacks``: its generation and duration).  The wall clock is ``time.time_ns`` (the bench's send and
arrival clock).  The trace is kept in ``array('q')`` (no object the collector tracks) and written as JSON
when the node stops.
"""

from __future__ import annotations

import gc
import json
import os
import sys
import time
from array import array
from typing import Any

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

#: One tick's fields, in order (``-1``: did not happen in that tick).
TICK_FIELDS = ('on_input', 'until_ns', 'start', 'advance0', 'advance1', 'pose', 'report0', 'report1',
               'markers', 'diagnostics', 'end', 'events', 'margins', 'pose_write')
#: One input sample's: its header stamp, its arrival in the node's callback, the callback's end.
INPUT_FIELDS = ('stamp', 'rx', 'end')
#: One collection's: start, stop, generation, objects collected.
GC_FIELDS = ('start', 'stop', 'generation', 'collected')


def install() -> dict[str, array]:
    """Wrap the node's steps; the arrays the trace fills."""
    from multistring_sim.app.monitor import Monitor
    from multistring_sim.ros import simulator_node as sn
    from multistring_sim.ros.messages import MessageBuilder
    now = time.time_ns
    ticks, inputs, gcs = array('q'), array('q'), array('q')
    cur = array('q', [-1] * len(TICK_FIELDS))
    idx = {f: i for i, f in enumerate(TICK_FIELDS)}
    I_ADV0, I_ADV1, I_POSE, I_REP0, I_REP1 = (idx[k] for k in ('advance0', 'advance1', 'pose', 'report0', 'report1'))
    I_MARK, I_DIAG, I_EVT, I_WRITE = idx['markers'], idx['diagnostics'], idx['events'], idx['pose_write']

    on_input, do_tick = sn.SimulatorNode._on_input, sn.SimulatorNode._do_tick
    advance, report = Monitor.advance, Monitor.report
    twist, markers, diagnostics = MessageBuilder.twist, MessageBuilder.markers, MessageBuilder.diagnostics

    def _on_input(self: Any, take: Any, msg: Any) -> None:
        rx = now()
        s = msg.header.stamp
        try:
            on_input(self, take, msg)
        finally:
            inputs.extend((s.sec * 1_000_000_000 + s.nanosec, rx, now()))

    def _do_tick(self: Any, until_t_s: float | None = None, now_ns: int | None = None) -> None:
        for i in range(len(cur)):
            cur[i] = -1
        cur[0] = int(until_t_s is not None)
        cur[1] = -1 if until_t_s is None or self.start_ns is None else self.start_ns + round(until_t_s * 1e9)
        cur[2] = now()
        m0 = self.monitor.margins_computed if self.monitor is not None else 0
        try:
            do_tick(self, until_t_s, now_ns)
        finally:
            cur[10] = now()
            cur[12] = (self.monitor.margins_computed if self.monitor is not None else 0) - m0
            ticks.extend(cur)

    def _advance(self: Any, t_s: float) -> Any:
        cur[I_ADV0] = now()
        out = advance(self, t_s)
        cur[I_ADV1] = now()
        cur[I_EVT] = len(out[0].events)
        return out

    def _report(self: Any, *a: Any, **k: Any) -> Any:
        cur[I_REP0] = now()
        out = report(self, *a, **k)
        cur[I_REP1] = now()
        return out

    def _twist(self: Any, *a: Any, **k: Any) -> Any:
        if cur[I_POSE] < 0:
            cur[I_POSE] = now()
        return twist(self, *a, **k)

    def wrap_publish(cls: Any) -> None:
        publish = cls.publish

        def _publish(self: Any, msg: Any) -> None:
            if cur[I_WRITE] >= 0 or not self.topic.endswith('/mass/pose'):
                publish(self, msg)
                return
            cur[I_WRITE] = now()
            try:
                publish(self, msg)
            finally:
                cur[I_POSE] = now()
        cls.publish = _publish

    from multistring_sim.ros.transport_dds import DdsPublisher
    wrap_publish(DdsPublisher)
    pose_writer = getattr(MessageBuilder, 'pose_writer', None)
    if pose_writer is not None:  # the node's one-call pose write (made once, at the node's start)
        def _pose_writer(self: Any, publisher: Any) -> Any:
            write = pose_writer(self, publisher)

            def _write(t_ns: int, snap: Any) -> None:
                cur[I_WRITE] = now()  # (wrap_publish then skips a body's pose, written through publish)
                try:
                    write(t_ns, snap)
                finally:
                    cur[I_POSE] = now()
            return _write
        MessageBuilder.pose_writer = _pose_writer  # type: ignore[method-assign]
    if '--transport' in sys.argv and sys.argv[sys.argv.index('--transport') + 1:][:1] == ['rclpy']:
        from multistring_sim.ros.transport_rclpy import _Publisher
        wrap_publish(_Publisher)

    def _markers(self: Any, *a: Any, **k: Any) -> Any:
        cur[I_MARK] = now()
        return markers(self, *a, **k)

    def _diagnostics(self: Any, *a: Any, **k: Any) -> Any:
        cur[I_DIAG] = now()
        return diagnostics(self, *a, **k)

    gc_start = array('q', [0])

    def _gc(phase: str, info: dict[str, int]) -> None:
        if phase == 'start':
            gc_start[0] = now()
        else:
            gcs.extend((gc_start[0], now(), info['generation'], info['collected']))

    sn.SimulatorNode._on_input = _on_input  # type: ignore[method-assign]
    sn.SimulatorNode._do_tick = _do_tick  # type: ignore[method-assign]
    Monitor.advance = _advance  # type: ignore[method-assign]
    Monitor.report = _report  # type: ignore[method-assign]
    MessageBuilder.twist = _twist  # type: ignore[method-assign]
    MessageBuilder.markers = _markers  # type: ignore[method-assign]
    MessageBuilder.diagnostics = _diagnostics  # type: ignore[method-assign]
    gc.callbacks.append(_gc)
    return {'ticks': ticks, 'inputs': inputs, 'gc': gcs}


def main() -> int:
    out_path = sys.argv[1]
    sys.argv = [sys.argv[0], *sys.argv[2:]]
    trace = install()
    from multistring_sim.ros import simulator_node
    rc = simulator_node.main()
    gc.callbacks.clear()
    with open(out_path, 'w') as f:
        json.dump({'tick_fields': TICK_FIELDS, 'input_fields': INPUT_FIELDS, 'gc_fields': GC_FIELDS,
                   'gc_freeze_count': gc.get_freeze_count(), 'gc_threshold': gc.get_threshold(),
                   **{k: list(v) for k, v in trace.items()}}, f)
    return rc


if __name__ == '__main__':
    raise SystemExit(main())
