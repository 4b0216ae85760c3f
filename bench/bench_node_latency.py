"""Simulator node over DDS on loopback: input->output latency, CPU share, highest sustained rate.

    PYTHONPATH=. python bench/bench_node_latency.py [--seconds 8] [--domain 75]

* Latency: support/accel at 100 Hz in (stamped with the wall clock at send), the node on the
  system clock (no sim time).  The send time is taken just before the write: each message is built
  ahead in the harness's idle time and only its stamp set at the send (the same for the echo's
  probes), so the harness's own message building (printed: ``message build``) is not in the figure
  (until commit 50a657f it was: p50 26-47 us, p99 0.8-3.2 ms at load 2-3).  For each input, the
  first mass/pose whose stamp is at or after the input's stamp is the first output that can reflect
  it (the node stamps outputs with its clock at the tick); latency = that pose's arrival time - the
  input's send time.  p50 / p99 / max.  The harness's heap is frozen and its collector off during each
  case's measured seconds (:func:`measuring`): its pauses are the measurer's, not the node's.
* CPU share: the node process's utime + stime (from /proc) over the run / wall time, in % of one core.
* Sustained rate: poses received per wall second vs the publish_rate_hz asked for.
* ``publish_on_input``: the node ticks as each sample arrives (its low-latency mode).
* The transport's floor, in the same run: a minimal Cyclone DDS echo process (take support/accel ->
  write mass/pose with the input's stamp, same QoS as the node, nothing else) measured the same way,
  alone before and after the node cases, and interleaved with each publish_on_input case (a probe half
  a period after each input, on ``echo/...`` topics): the same seconds, the same load.
  Goal (issue 12): node p50 <= 0.6 ms and node p99 <= 1.3 x the interleaved echo's p99.
* Who reads what (the goal's cases, :data:`WAYS`): the goal is measured **as a user runs the node**
  (``user``): the node's own input QoS (``input_reliability`` best_effort, its default; the echo's reader
  is best-effort too) and a client that reads ``mass/pose`` only -- a latency-minded client subscribes
  to what it needs.  Beside it, never instead, the same case **as the test harness runs it**
  (``harness``): ``SimulatorProcess``'s six output readers (pose, twist, strings/state, margin, markers,
  /diagnostics) and ``input_reliability:=reliable`` (its lock step must not lose a sample).  Both with the
  echo interleaved in the same seconds; the other cases (timer-driven rates, the sustain probe) are
  measured the harness's way.
* ``--trace``: only the publish_on_input cases, the node under ``bench/node_tick_trace.py`` (its steps
  timed, its code unchanged), and each sample above the echo's p99 classified by what made it late
  (:func:`classify`): in (send -> the node's callback), work (-> pose written: its publish returned; the
  publish's own median printed beside) or out (-> arrival; the packet leaves inside the write, so out can
  be ~0 or below when the write's tail outlasts the delivery to the other core), a
  collection in the node or the harness, the node busy with a previous tick, a long advance; and the p99 of
  each leg.  ``--pose-yield-s 0.0001,0`` runs each case with the node's pause after the pose
  (``pose_yield_s``) and without it, one after the other: the pause's effect in the same minutes.
* Scenarios: the V (alpha 30 deg, 2 kg) on support/accel, a 0.5 Hz sway below or above its
  stability limit; and ``sea4``: the elastic four-string davit slings (H 3 m, 2.2 x 4.5 m, 1500 kg,
  EA 2e7 N, zeta 0.05) on support/imu samples of an irregular sea (Hs 2.5 m, Tp 9 s, 60 deg off the
  bow, davit lever arm, 128 frequencies) at 100 Hz, sampled before the run (``IrregularSea.sample``).

The machine is shared (2 cores, several engineers): figures are noisy; run it twice.
"""

from __future__ import annotations

import argparse
import functools
import gc
import json
import math
import os
import statistics
import sys
import time
from typing import Any

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from multistring_sim.ros.node_api import stamp_ns  # noqa: E402
from multistring_sim.testing import OUTPUT_TOPICS, SimulatorProcess  # noqa: E402

G = 9.81
CLK_TCK = os.sysconf('SC_CLK_TCK')


SEA = {'profile': 'irregular_sea', 'hs_m': 2.5, 'tp_s': 9.0, 'heading_deg': 120.0, 'seed': 1,
       'lever_arm_m': [-12.0, 7.0, 10.0], 'n_frequencies': 128}
SEA4_PARAMS = {'geometry.preset': 'four_string', 'geometry.height_m': 3.0, 'geometry.length_front_m': 2.2,
               'geometry.length_side_m': 4.5, 'mass_kg': 1500.0, 'strings.model': 'elastic',
               'strings.axial_stiffness_n': 2.0e7, 'strings.damping_ratio': 0.05, 'input': 'imu'}
V_PARAMS = {'geometry.alpha_deg': 30.0, 'mass_kg': 2.0}

Vec3 = tuple[float, float, float]
#: One input sample: (linear, angular, orientation xyzw or None): accel: linear and angular
#: acceleration; imu: specific force and angular velocity.
Values = tuple[Vec3, Vec3, 'tuple[float, float, float, float] | None']


@functools.lru_cache(maxsize=1)
def _sea_samples(n: int) -> tuple[Values, ...]:
    """The irregular sea's support/imu samples at 100 Hz, k = 0 .. n - 1 (computed once, before a run)."""
    from multistring_sim.config import scenario_from_mapping
    geo = {'preset': 'four_string', 'height_m': 3.0, 'length_front_m': 2.2, 'length_side_m': 4.5}
    cfg = scenario_from_mapping({'geometry': geo, 'mass_kg': 1500.0, 'support': SEA,
                                 'strings': {'model': 'elastic', 'axial_stiffness_n': 2.0e7, 'damping_ratio': 0.05}})
    out = []
    for k in range(n):
        m = cfg.motion.sample(k * 0.01)
        out.append((m.specific_force_mps2, m.angular_velocity_rps, m.orientation_xyzw))
    return tuple(out)


def scenario(sway_f: float | None, n: int) -> tuple[dict[str, object], str, list[Values]]:
    """(node parameters, input topic kind, n inputs at 100 Hz): the V swayed at ``sway_f`` x its limit,
    or (``sway_f`` None) the elastic four-string in the irregular sea on support/imu."""
    if sway_f is None:
        return dict(SEA4_PARAMS), 'imu', list(_sea_samples(n))
    amp = sway_f * G * math.tan(math.radians(30.0))
    return dict(V_PARAMS), 'accel', [((amp * math.sin(2 * math.pi * 0.5 * k * 0.01), 0.0, 0.0), (0.0, 0.0, 0.0), None)
                                     for k in range(n)]


def cpu_s(pid: int) -> float:
    with open(f'/proc/{pid}/stat') as f:
        fields = f.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLK_TCK


class TracedSimulatorProcess(SimulatorProcess):
    """The simulator process under bench/node_tick_trace.py (the node's steps timed; its code unchanged)."""

    def __init__(self, params: dict[str, object], trace_path: str, **kw: object) -> None:
        super().__init__(params, **kw)  # type: ignore[arg-type]
        self.trace_path = trace_path

    def command(self) -> list[str]:
        cmd = super().command()
        i = cmd.index('-m')
        assert cmd[i + 1] == 'multistring_sim.ros.simulator_node'
        return [*cmd[:i], os.path.join(os.path.dirname(os.path.abspath(__file__)), 'node_tick_trace.py'),
                self.trace_path, *cmd[i + 2:]]


class GcLog:
    """The collections of this (the harness's) process while it measures: (start, stop ns, generation)."""

    def __init__(self) -> None:
        self.spans: list[tuple[int, int, int]] = []
        self._t0 = 0

    def __call__(self, phase: str, info: dict[str, int]) -> None:
        if phase == 'start':
            self._t0 = time.time_ns()
        else:
            self.spans.append((self._t0, time.time_ns(), info['generation']))



def _overlap(spans: list[tuple[int, int, int]], a: int, b: int, min_ns: int = 100_000) -> tuple[int, int] | None:
    """(generation, duration ns) of the longest collection of at least ``min_ns`` overlapping [a, b]."""
    best = None
    for s0, s1, g in spans:
        if s0 < b and s1 > a and s1 - s0 >= min_ns and (best is None or s1 - s0 > best[1]):
            best = (g, s1 - s0)
    return best


def classify(samples: list[tuple[int, int, int]], trace: dict[str, list[int]], harness_gc: GcLog,
             threshold_ms: float) -> dict[str, object]:
    """Each measured input above ``threshold_ms`` by what made it late: its latency split into in (send ->
    the node's input callback), work (callback -> pose written) and out (pose written -> the harness's
    arrival); the part with the largest excess over its median names the cause, refined by what the node
    (its trace) and the harness did meanwhile: a collection in either process, the node busy with a
    previous tick (and what that tick did: margin, markers, /diagnostics, a timer tick), an advance
    longer than usual (its events)."""
    nt = len(trace['tick_fields'])
    F = {f: i for i, f in enumerate(trace['tick_fields'])}
    ticks = [trace['ticks'][i:i + nt] for i in range(0, len(trace['ticks']), nt)]
    rx = {trace['inputs'][i]: trace['inputs'][i + 1] for i in range(0, len(trace['inputs']), 3)}
    tick_of = {t[F['until_ns']]: t for t in ticks if t[F['on_input']] == 1}
    node_gc = [(trace['gc'][i], trace['gc'][i + 1], trace['gc'][i + 2]) for i in range(0, len(trace['gc']), 4)]
    rows = []
    for stamp, sent, arr in samples:
        t = tick_of.get(stamp)
        r = rx.get(stamp)
        if t is None or r is None or t[F['pose']] < 0:
            continue
        rows.append((stamp, sent, arr, r, t))
    if not rows:
        return {'n': 0}
    legs = {'in': sorted(r - s for _, s, _, r, _ in rows), 'work': sorted(t[F['pose']] - r for _, _, _, r, t in rows),
            'out': sorted(a - t[F['pose']] for _, _, a, _, t in rows)}
    med_in, med_work, med_out = (statistics.median(legs[k]) for k in ('in', 'work', 'out'))
    leg_p99_ms = {k: v[int(0.99 * (len(v) - 1))] * 1e-6 for k, v in legs.items()}
    med_adv = statistics.median(t[F['advance1']] - t[F['advance0']] for *_, t in rows)
    writes = [t[F['pose']] - t[F['pose_write']] for *_, t in rows if 'pose_write' in F and t[F['pose_write']] >= 0]
    med_write = statistics.median(writes) if writes else math.nan
    causes: dict[str, list[float]] = {}
    for _stamp, sent, arr, r, t in rows:
        lat_ms = (arr - sent) * 1e-6
        if lat_ms <= threshold_ms:
            continue
        pose = t[F['pose']]
        parts = {'in': (r - sent) - med_in, 'work': (pose - r) - med_work, 'out': (arr - pose) - med_out}
        part = max(parts, key=lambda k: parts[k])
        cause = part
        if part == 'in':
            g = _overlap(node_gc, sent, r)
            busy = [u for u in ticks if u[F['start']] < r and u[F['end']] > sent and u is not t]
            if g is not None:
                cause = f'in: node gc gen {g[0]}'
            elif busy:
                u = busy[-1]
                what = [k for k, on in (('margin', u[F['margins']] > 0), ('markers', u[F['markers']] >= 0),
                                        ('diagnostics', u[F['diagnostics']] >= 0)) if on]
                kind = 'input tick' if u[F['on_input']] else 'timer tick'
                cause = f'in: node busy, previous {kind}' + (f' ({"+".join(what)})' if what else '')
            elif _overlap(harness_gc.spans, sent, r) is not None:
                cause = 'in: harness gc (send delayed)'
            else:
                cause = 'in: node idle, not yet woken (OS scheduling / transport)'
        elif part == 'work':
            g = _overlap(node_gc, r, pose)
            adv = t[F['advance1']] - t[F['advance0']]
            if g is not None:
                cause = f'work: node gc gen {g[0]}'
            elif adv - med_adv > 0.5 * parts['work']:
                cause = f'work: long advance ({"events" if t[F["events"]] else "no event"})'
            else:
                cause = 'work: outside the advance (preemption / allocation)'
        else:
            g = _overlap(harness_gc.spans, pose, arr)
            cause = f'out: harness gc gen {g[0]}' if g is not None else \
                'out: pose written, not yet taken (OS / transport)'
        causes.setdefault(cause, []).append(lat_ms)
    w0, w1 = rows[0][1], max(a for _, _, a, _, _ in rows)  # the measured window (start-up's collections left out)
    in_window = [x for x in node_gc if w0 <= x[0] <= w1]
    return {'n': len(rows), 'median_in_ms': med_in * 1e-6, 'median_work_ms': med_work * 1e-6,
            'median_out_ms': med_out * 1e-6, 'median_advance_ms': med_adv * 1e-6,
            'median_pose_write_ms': med_write * 1e-6, 'leg_p99_ms': leg_p99_ms,
            'node_gc': {g: sum(1 for x in in_window if x[2] == g) for g in (0, 1, 2)},
            'node_gc_max_ms': {g: round(max([(x[1] - x[0]) * 1e-6 for x in in_window if x[2] == g], default=0.0), 3)
                               for g in (0, 1, 2)},
            'harness_gc_max_ms': max([(x[1] - x[0]) * 1e-6 for x in harness_gc.spans], default=0.0),
            'causes': {k: (len(v), max(v)) for k, v in sorted(causes.items(), key=lambda kv: -len(kv[1]))}}


def print_breakdown(label: str, out: dict[str, float], br: dict[str, object], threshold_ms: float) -> None:
    if not br.get('n'):
        print(f'  {label}: no traced sample')
        return
    causes: dict[str, tuple[int, float]] = br['causes']  # type: ignore[assignment]
    above = sum(n for n, _ in causes.values())
    print(f'  {label}: {above} of {br["n"]} above {threshold_ms:.2f} ms (the echo p99); medians in '
          f'{br["median_in_ms"]:.3f} / work {br["median_work_ms"]:.3f} (advance {br["median_advance_ms"]:.3f}, '
          f'the pose\'s publish {br["median_pose_write_ms"]:.3f}) / '
          f'out {br["median_out_ms"]:.3f} ms; p99 in / work / out '
          f'{" / ".join(f"{v:.3f}" for v in br["leg_p99_ms"].values())} ms; '  # type: ignore[attr-defined]
          f'node gc in the window by gen {br["node_gc"]}, longest '
          f'{br["node_gc_max_ms"]} ms; '
          f'harness gc longest {br["harness_gc_max_ms"]:.2f} ms')
    for k, (n, mx) in causes.items():
        print(f'      {n:4d}  max {mx:6.2f} ms  {k}')


def measuring() -> None:
    """Before a measurement: this process's heap (the harness node, the compiled physics, the sea's samples)
    moved out of the collector's reach, as the simulator process does with its own (``gc.freeze``): a full
    collection of it paused the harness 60-200 ms, delaying a send or an arrival -- the measurer's pause,
    not the node's nor the transport's.  Then the collector is off until :func:`measured` (the seconds'
    garbage is a few MB): with six output readers storing ticks, its collections during the run paused
    the harness up to 4.5 ms (--trace, 2026-12-24), in the node's figures and the echo's alike.  The same
    for the node's cases and the echo's."""
    gc.collect()
    gc.freeze()
    gc.disable()


def measured() -> None:
    """After a measurement: the harness's collector on again (see :func:`measuring`)."""
    gc.enable()


#: How a case is read (see the module's doc): the harness's output topics and the node's input QoS.
WAYS: dict[str, dict[str, Any]] = {
    'user': {'outputs': ('mass/pose',), 'input_reliability': 'best_effort'},
    'harness': {'outputs': OUTPUT_TOPICS, 'input_reliability': 'reliable'},
}


def run_case(label: str, publish_hz: float, sway_f: float | None, seconds: float, domain: int,
             on_input: bool = False, trace_path: str | None = None,
             samples: list[tuple[int, int, int]] | None = None, harness_gc: GcLog | None = None,
             paired: bool = False, way: str = 'harness', extra: dict[str, Any] | None = None) -> dict[str, float]:
    """``way``: a key of :data:`WAYS` (what the harness reads, the node's input QoS); ``extra``: further node
    parameters (``pose_yield_s``).
    ``sway_f`` None: the four-string sea scenario (see :func:`scenario`).  ``trace_path``: run the node
    under bench/node_tick_trace.py writing its trace there; ``samples`` then gets each measured input's
    (stamp ns, send ns, arrival ns of its pose) and ``harness_gc`` this process's collections.

    ``paired``: the echo process measured in the same seconds, interleaved -- a probe on ``echo/support/accel``
    half a period after each input, echoed on ``echo/mass/pose`` -- so that node and echo see the same load
    on a shared machine (sequential runs 8 s apart saw echo p99 0.4 and 5 ms at the same load average);
    ``echo_p50_ms`` / ``echo_p99_ms`` in the result."""
    base, kind, inputs = scenario(sway_f, math.ceil(seconds * 100) + 10)
    BUILD_NS.clear()
    params = {**base, 'physics_rate_hz': 1000.0,
              'publish_rate_hz': publish_hz, 'input_timeout_s': 5.0, 'swl_n': 1e6, 'publish_on_input': on_input,
              'diagnostics_rate_hz': 1.0,  # the node's default (the harness asks for every tick)
              'input_reliability': WAYS[way]['input_reliability'], **(extra or {})}
    outputs = WAYS[way]['outputs']
    sim = SimulatorProcess(params, domain_id=domain, use_sim_time=False, outputs=outputs) if trace_path is None \
        else TracedSimulatorProcess(params, trace_path, domain_id=domain, use_sim_time=False, outputs=outputs)
    echo_trace = None if trace_path is None else trace_path + '.echo.json'
    echo_proc = _start_echo(domain, ECHO_PREFIX, echo_trace) if paired else None
    try:
        sim.start()  # leaves nothing running if it fails
    except BaseException:
        _stop_echo(echo_proc)
        raise
    echo_sent: list[int] = []
    echo_got: dict[int, int] = {}
    try:
        node = sim._node
        if echo_proc is not None:
            echo_pub = _echo_probe(node, ECHO_PREFIX, echo_got)
        measuring()
        if harness_gc is not None:
            gc.callbacks.append(harness_gc)
        arrivals: list[tuple[int, int]] = []  # (pose stamp ns, arrival wall ns)
        assert sim.output_topics[0] == 'mass/pose'
        sim._subs[0].callback = lambda m: arrivals.append((stamp_ns(m.header.stamp), time.time_ns()))
        # (the stamp the harness put on the input, its send time): each message is built ahead, in the
        # idle time before its send (the harness's own Python, not the node's nor the transport's, and the
        # same for the echo's probes: :data:`BUILD_NS` keeps what it cost); at the send time only its stamp
        # is set, to that time, and it is written (``_send``)
        sent: list[tuple[int, int]] = []
        next_input = _input_message(sim, kind, inputs[0])
        next_probe = _probe(node, 0) if echo_proc is not None else None
        period_ns = 10_000_000
        t_start = time.time_ns()
        pid = sim.proc.pid
        cpu0, wall0 = None, None
        k = 0
        e = 0  # the echo probes, half a period after each input
        half = period_ns // 2
        while True:
            now = time.time_ns()
            if now - t_start > seconds * 1e9:
                break
            if echo_proc is not None and now >= t_start + e * period_ns + half:
                echo_sent.append(_send(echo_pub, next_probe))
                e += 1
                next_probe = _probe(node, 0)
            if now >= t_start + k * period_ns and k < len(inputs):
                t_send = _send(sim.pub_accel if kind == 'accel' else sim.pub_imu, next_input)
                sent.append((t_send, t_send))
                k += 1
                if k < len(inputs):
                    next_input = _input_message(sim, kind, inputs[k])
                if k == 100:  # measure CPU after a 1 s warm-up
                    cpu0, wall0 = cpu_s(pid), time.monotonic()
                    n_arr0 = len(arrivals)
            nxt = t_start + k * period_ns
            if echo_proc is not None:
                nxt = min(nxt, t_start + e * period_ns + half)
            node._spin_once(max(0.0, (nxt - time.time_ns()) * 1e-9))
        cpu1, wall1 = cpu_s(pid), time.monotonic()
        n_arr1 = len(arrivals)
        if echo_proc is not None:
            node.spin_some(0.1)
    finally:
        measured()
        if harness_gc is not None and harness_gc in gc.callbacks:
            gc.callbacks.remove(harness_gc)
        sim.stop()
        _stop_echo(echo_proc)
    lat = []
    j = 0
    arrivals.sort()
    for stamp, s in sent[100:]:
        while j < len(arrivals) and arrivals[j][0] < stamp:
            j += 1
        if j < len(arrivals):
            lat.append((arrivals[j][1] - s) * 1e-6)
            if samples is not None:
                samples.append((stamp, s, arrivals[j][1]))
    lat.sort()
    out = {
        'p50_ms': statistics.median(lat) if lat else math.nan,
        'p99_ms': lat[int(0.99 * (len(lat) - 1))] if lat else math.nan,
        'max_ms': lat[-1] if lat else math.nan,
        'cpu_pct': 100.0 * (cpu1 - cpu0) / (wall1 - wall0),
        'rate_hz': (n_arr1 - n_arr0) / (wall1 - wall0),
        'inputs': len(sent),
    }
    tag = f'{label} [{way}]'
    print(f'{tag:44s} publish {publish_hz:6.0f} Hz: latency p50 {out["p50_ms"]:6.2f} ms  p99 {out["p99_ms"]:6.2f} ms'
          f'  max {out["max_ms"]:6.2f} ms | node CPU {out["cpu_pct"]:5.1f} % of a core | poses '
          f'{out["rate_hz"]:7.1f}/s', flush=True)
    build = sorted(BUILD_NS)
    out['build_p50_us'] = build[len(build) // 2] * 1e-3 if build else math.nan
    out['build_p99_us'] = build[int(0.99 * (len(build) - 1))] * 1e-3 if build else math.nan
    print(f'{"  message build (not measured)":44s}                harness, per input / probe: p50 '
          f'{out["build_p50_us"]:5.1f} us  p99 {out["build_p99_us"]:5.1f} us', flush=True)
    if echo_proc is not None:
        if samples is not None:
            out['echo_samples'] = [(x, echo_got.get(x, -1)) for x in echo_sent[100:]]  # type: ignore[assignment]
        elat = sorted((echo_got[x] - x) * 1e-6 for x in echo_sent[100:] if x in echo_got)
        out.update(echo_p50_ms=statistics.median(elat) if elat else math.nan,
                   echo_p99_ms=elat[int(0.99 * (len(elat) - 1))] if elat else math.nan,
                   echo_max_ms=elat[-1] if elat else math.nan)
        print(f'{"  the echo, interleaved":44s}                latency p50 {out["echo_p50_ms"]:6.2f} ms  p99 '
              f'{out["echo_p99_ms"]:6.2f} ms  max {out["echo_max_ms"]:6.2f} ms | {len(elat)} of '
              f'{max(0, len(echo_sent) - 100)} echoed', flush=True)
        if echo_trace is not None and os.path.exists(echo_trace):
            with open(echo_trace) as f:
                rx = dict(json.load(f))  # the probe's stamp (= its send time) -> taken in the echo
            legs = {'in': sorted(rx[x] - x for x in echo_sent[100:] if x in rx and x in echo_got),
                    'take+write+out': sorted(echo_got[x] - rx[x] for x in echo_sent[100:] if x in rx and x in echo_got)}
            out['echo_legs_ms'] = {k: (v[len(v) // 2] * 1e-6, v[int(0.99 * (len(v) - 1))] * 1e-6)  # type: ignore[assignment]
                                   for k, v in legs.items() if v}
            print('    the echo\'s legs (p50 / p99): ' + ', '.join(
                f'{k} {a:.3f} / {b:.3f} ms' for k, (a, b) in out['echo_legs_ms'].items()), flush=True)  # type: ignore[attr-defined]
    return out


#: The interleaved echo's topics (``paired``): beside the node's, on the same domain.
ECHO_PREFIX = 'echo/'


def _start_echo(domain: int, prefix: str, trace: str | None = None) -> Any:
    """``trace``: the echo writes there, when it stops, each sample's (stamp ns, wall ns its take returned)."""
    import subprocess
    return subprocess.Popen([sys.executable, os.path.abspath(__file__), '--echo-child', str(domain),
                             '--echo-prefix', prefix] + ([] if trace is None else ['--echo-trace', trace]))


def _stop_echo(proc: Any) -> None:
    if proc is not None and proc.poll() is None:
        proc.terminate()
        proc.wait(10)


def _probe(node: Any, now_ns: int) -> Any:
    t0 = time.perf_counter_ns()
    m = node.msg_type('geometry_msgs/msg/AccelStamped')()
    m.header.frame_id = 'support'
    m.header.stamp = node.time_msg(now_ns)
    BUILD_NS.append(time.perf_counter_ns() - t0)
    return m


#: How long the harness took to build each input and probe message (ns), outside the measured span.
BUILD_NS: list[int] = []


def _input_message(sim: SimulatorProcess, kind: str, values: Values) -> Any:
    """The next input message, built ahead of its send (its stamp set at the send, :func:`_send`)."""
    lin, ang, q = values
    t0 = time.perf_counter_ns()
    m = sim.accel_message(0.0, lin, ang) if kind == 'accel' else sim.imu_message(0.0, lin, ang, q)
    BUILD_NS.append(time.perf_counter_ns() - t0)
    return m


def _send(pub: Any, msg: Any) -> int:
    """Stamp ``msg`` with the wall clock now and write it: the send time (ns), the stamp as sent."""
    t = time.time_ns()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(t, 1_000_000_000)
    pub.publish(msg)
    return t


def _echo_probe(node: Any, prefix: str, got: dict[int, int], timeout_s: float = 20.0) -> Any:
    """The probe's publisher and reader on ``node``, once the echo answers (arrivals into ``got``)."""
    node.create_subscription('geometry_msgs/msg/PoseStamped', prefix + 'mass/pose',
                             lambda m: got.__setitem__(stamp_ns(m.header.stamp), time.time_ns()), 10)
    pub = node.create_publisher('geometry_msgs/msg/AccelStamped', prefix + 'support/accel', 10)
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if pub.matched_count():
            t = time.time_ns()
            pub.publish(_probe(node, t))
            node.spin_some(0.05)
            if t in got:
                got.clear()
                return pub
        node.spin_some(0.05)
    raise RuntimeError(f'the echo did not answer within {timeout_s:g} s')


def echo_child(domain: int, prefix: str = '', trace: str | None = None) -> int:
    """The echo process: take every support/accel sample, write a PoseStamped with its header at once.
    ``trace``: a JSON file written at the stop, each sample's (stamp ns, wall ns when its take returned)."""
    import signal
    from array import array

    from cyclonedds.core import InstanceState, ReadCondition, SampleState, ViewState, WaitSet
    from cyclonedds.pub import DataWriter
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic

    from multistring_sim.ros.node_api import DEFAULT_QOS, QoS
    from multistring_sim.ros.transport_dds import dds_qos, msg_type, participant
    dp = participant(domain, True)
    A, P = msg_type('geometry_msgs/msg/AccelStamped'), msg_type('geometry_msgs/msg/PoseStamped')
    r = DataReader(dp, Topic(dp, f'rt/{prefix}support/accel', A), qos=dds_qos(QoS(10, False, False)))
    w = DataWriter(dp, Topic(dp, f'rt/{prefix}mass/pose', P), qos=dds_qos(DEFAULT_QOS))
    ws = WaitSet(dp)
    ws.attach(ReadCondition(r, SampleState.Any | ViewState.Any | InstanceState.Any))
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    rx = array('q')
    now = time.time_ns
    while not stop:
        ws.wait(50_000_000)
        got = r.take(N=64)
        t = now()
        for m in got:
            if hasattr(m, 'header'):
                w.write(P(header=m.header))
                if trace is not None:
                    rx.extend((m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec, t))
    if trace is not None:
        with open(trace, 'w') as f:
            json.dump([rx[i:i + 2].tolist() for i in range(0, len(rx), 2)], f)
    return 0


def run_echo(seconds: float, domain: int) -> dict[str, float]:
    """The echo process measured as run_case measures the node."""
    import subprocess

    from multistring_sim.ros.transport_dds import DdsNode
    proc = subprocess.Popen([sys.executable, os.path.abspath(__file__), '--echo-child', str(domain)])
    node = DdsNode('echo_probe', domain_id=domain, loopback=True)
    try:
        arrivals: list[tuple[int, int]] = []
        node.create_subscription('geometry_msgs/msg/PoseStamped', 'mass/pose',
                                 lambda m: arrivals.append((stamp_ns(m.header.stamp), time.time_ns())), 10)
        pub = node.create_publisher('geometry_msgs/msg/AccelStamped', 'support/accel', 10)
        deadline = time.monotonic() + 20.0
        while pub.matched_count() == 0 and time.monotonic() < deadline:
            node.spin_some(0.05)
        node.spin_some(1.0)
        measuring()
        sent: list[int] = []
        t_start = time.time_ns()
        k = 0
        m = _probe(node, 0)
        while time.time_ns() - t_start < seconds * 1e9:
            now = time.time_ns()
            if now >= t_start + k * 10_000_000:
                sent.append(_send(pub, m))
                k += 1
                m = _probe(node, 0)
            node._spin_once(max(0.0, (t_start + k * 10_000_000 - time.time_ns()) * 1e-9))
        node.spin_some(0.2)
    finally:
        measured()
        node.destroy()
        proc.terminate()
        proc.wait(10)
    got = dict(arrivals)
    lat = sorted((got[s] - s) * 1e-6 for s in sent[100:] if s in got)
    out = {'p50_ms': statistics.median(lat) if lat else math.nan,
           'p99_ms': lat[int(0.99 * (len(lat) - 1))] if lat else math.nan, 'max_ms': lat[-1] if lat else math.nan}
    print(f'{"Cyclone DDS echo (take -> write)":34s}                latency p50 {out["p50_ms"]:6.2f} ms  p99 '
          f'{out["p99_ms"]:6.2f} ms  max {out["max_ms"]:6.2f} ms | {len(lat)} of {len(sent) - 100} echoed', flush=True)
    return out


def input_message(cls: Any, kind: str, values: Values, stamp: Any) -> Any:
    """One input sample as the message ``cls`` (AccelStamped for ``accel``, Imu for ``imu``) with
    frame ``support`` and ``stamp``; an Imu without orientation has covariance[0] = -1."""
    lin, ang, q = values
    m = cls()
    m.header.frame_id = 'support'
    m.header.stamp = stamp
    if kind == 'accel':
        m.accel.linear.x, m.accel.linear.y, m.accel.linear.z = lin
        m.accel.angular.x, m.accel.angular.y, m.accel.angular.z = ang
        return m
    m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = lin
    m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = ang
    if q is None:
        m.orientation_covariance = [-1.0] + [0.0] * 8
    else:
        m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w = q
    return m


def tick_cost(publish_hz: float, sway_f: float | None, n_ticks: int, domain: int,
              physics_hz: float = 1000.0, stepper: str = 'auto') -> float:
    """CPU seconds per tick of the node's work (input handling, physics, messages, DDS writes),
    measured in this process on a sim-time node fed its samples and clock directly: independent of
    how busy the machine is, unlike the process figures.  ``sway_f`` None: the four-string sea.
    ``stepper``: the node's ``IntegratorSettings.stepper`` (not a node parameter; set here on its
    configuration before the first input)."""
    import dataclasses

    from multistring_sim.ros.simulator_node import SimulatorNode
    from multistring_sim.ros.transport_dds import DdsNode, msg_type
    every = max(1, round(publish_hz / 100.0))  # inputs at 100 Hz
    base, kind, inputs = scenario(sway_f, n_ticks // every + 3)
    node = DdsNode('simulator', domain_id=domain, loopback=True, parameter_overrides={
        'use_sim_time': True, **base, 'physics_rate_hz': physics_hz,
        'publish_rate_hz': publish_hz, 'input_timeout_s': 5.0})
    try:
        app = SimulatorNode(node)
        app.config = dataclasses.replace(app.config, settings=dataclasses.replace(app.config.settings, stepper=stepper))
        A, Imu = msg_type('geometry_msgs/msg/AccelStamped'), msg_type('sensor_msgs/msg/Imu')
        period_ns = round(1e9 / publish_hz)

        def feed(j: int) -> None:
            m = input_message(A if kind == 'accel' else Imu, kind, inputs[j], node.time_msg(j * 10_000_000))
            (app.on_accel if kind == 'accel' else app.on_imu)(m)
        feed(0)
        feed(1)
        t0 = None
        for k in range(1, n_ticks + 1):
            if k == n_ticks // 5:
                t0 = time.process_time()
                k0 = k
            if k % every == 0:
                feed(k // every + 1)
            node._clock_ns = k * period_ns
            app.tick()
        return (time.process_time() - t0) / (n_ticks - k0)
    finally:
        node.destroy()


def input_path_cost(kind: str, n: int = 5000) -> tuple[float, float]:
    """CPU seconds per support sample of the input path before the physics, in this process: the
    DDS transport's decoding of the serialized message (``deserialize``, what a take does per
    sample) and the conditioner's checks and conversion (``SupportConditioner.take_accel/imu``)."""
    from multistring_sim.app.conditioner import SupportConditioner
    from multistring_sim.ros.transport_dds import msg_type
    cls = msg_type('geometry_msgs/msg/AccelStamped' if kind == 'accel' else 'sensor_msgs/msg/Imu')
    data = []
    for k in range(n):
        m = cls()
        m.header.frame_id = 'support'
        m.header.stamp.sec, m.header.stamp.nanosec = 1_800_000_000 + k // 100, (k % 100) * 10_000_000
        if kind == 'accel':
            m.accel.linear.x, m.accel.linear.z, m.accel.angular.x = 0.3 * math.sin(k), 0.1, 0.01
        else:
            m.linear_acceleration.x, m.linear_acceleration.z, m.angular_velocity.x = 0.3 * math.sin(k), G, 0.01
            m.orientation.w = 1.0
        data.append(m.serialize())
    t0 = time.process_time()
    msgs = [cls.deserialize(d) for d in data]
    t1 = time.process_time()
    cond = SupportConditioner(kind, expected_frame_id='support')
    take = cond.take_accel if kind == 'accel' else cond.take_imu
    now = 1_900_000_000 * 10**9
    t2 = time.process_time()
    for m in msgs:
        take(m, now)
    t3 = time.process_time()
    assert cond.counts.accepted == n
    return (t1 - t0) / n, (t3 - t2) / n


def traced(seconds: float, domain: int, keep: str | None = None, ways: tuple[str, ...] = ('user', 'harness'),
           yields: tuple[float | None, ...] = (None,)) -> int:
    """The goal's cases with the node's trace and the echo interleaved (``run_case(paired=True)``): rest /
    swinging / sea4 on input, each ``way`` (:data:`WAYS`), each against the echo measured in the same seconds;
    what made each sample above that echo p99 late.  ``keep``: a directory for the traces and samples (JSON per
    case: ``<case>_user.json`` / ``<case>.json`` for the harness's way, ``_yield<s>`` added for a ``pose_yield_s``
    given), else dropped.  ``yields``: the node's ``pose_yield_s`` values run, each case in turn (None: its default)."""
    import tempfile
    print(f'load average {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f}; publish_on_input, 1 kHz physics, '
          f'{seconds:g} s each, the node under bench/node_tick_trace.py, the echo interleaved')
    found = []
    if keep:
        os.makedirs(keep, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp_dir:
        tmp = keep or tmp_dir
        for sway, case in ((0.5, 'rest'), (1.3, 'swinging'), (None, 'sea4')):
            for way, y in ((w, y) for w in ways for y in yields):
                label = (case if way == 'harness' else f'{case}_{way}') + ('' if y is None else f'_yield{y:g}')
                path = os.path.join(tmp, f'{label}.json')
                samples: list[tuple[int, int, int]] = []
                hgc = GcLog()
                load = os.getloadavg()[0]
                out = run_case(case + ', publish_on_input', 100.0, sway, seconds, domain, on_input=True,
                               trace_path=path, samples=samples, harness_gc=hgc, paired=True, way=way,
                               extra=None if y is None else {'pose_yield_s': y})
                with open(path) as f:
                    trace = json.load(f)
                if keep:
                    with open(os.path.join(keep, f'{label}_samples.json'), 'w') as f:
                        json.dump({'samples': samples, 'harness_gc': hgc.spans, 'result': out, 'way': way}, f)
                found.append((f'{case} [{way}' + ('' if y is None else f', yield {y:g} s') + ']', out, samples, trace,
                              hgc, load))
    print(f'load average {os.getloadavg()[0]:.2f}; goal: node p50 <= 0.6 ms and node p99 <= 1.3 x the echo p99 '
          'of the same seconds (measured [user]; [harness] beside)')
    for label, out, samples, trace, hgc, load in found:
        p99 = out['echo_p99_ms']
        ok = goal_met(out)
        print(f'{label:30s} (load {load:.2f}) node p50 {out["p50_ms"]:.2f} p99 {out["p99_ms"]:.2f} ms | echo p50 '
              f'{out["echo_p50_ms"]:.2f} p99 {p99:.2f} ms | p50 over the echo\'s {excess_p50_ms(out):+.2f} ms | p99 '
              f'ratio {out["p99_ms"] / p99:.2f}: goal '
              f'{"met" if ok else "NOT met"} (objects frozen in the node: {trace["gc_freeze_count"]})')
        print_breakdown(label, out, classify(samples, trace, hgc, p99), p99)
    return 0


def goal_met(r: dict[str, Any]) -> bool:
    """Issue 12's goal for a case measured beside the interleaved echo: node p50 <= 0.6 ms and node p99
    <= 1.3 x the echo's p99."""
    return bool(r['p50_ms'] <= 0.6 and r['p99_ms'] <= 1.3 * r['echo_p99_ms'])


def excess_p50_ms(r: dict[str, Any]) -> float:
    """The node's p50 over the interleaved echo's (ms): what the node adds to the transport's floor at the
    median.  The goal's 0.6 ms was set when the echo's p50 was 0.33 ms (issue 12): 0.27 ms over it."""
    return float(r['p50_ms'] - r['echo_p50_ms'])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seconds', type=float, default=8.0)
    ap.add_argument('--domain', type=int, default=75)
    ap.add_argument('--rates', default='100,1000', help='publish rates for the latency/CPU cases')
    ap.add_argument('--sustain', default='250,500', help='further publish rates to probe (<= 1000, the physics rate)')
    ap.add_argument('--tick-steppers', default='auto,scipy',
                    help="IntegratorSettings.stepper values for the in-process tick cost ('auto,scipy': the ratio)")
    ap.add_argument('--trace', action='store_true',
                    help='only the publish_on_input cases, the node under bench/node_tick_trace.py: the goal\'s '
                         'figures and what made each sample above the echo p99 late (between two echo runs)')
    ap.add_argument('--trace-dir', default=None, help='with --trace: keep the traces (JSON) in this directory')
    ap.add_argument('--ways', default='user,harness',
                    help="the goal's cases read as a user runs the node (user: mass/pose only, the node's "
                         "best_effort input) and/or as the test harness does (harness: six topics, reliable input)")
    ap.add_argument('--pose-yield-s', default='',
                    help="with --trace: the node's pose_yield_s values to run each case with, in turn ('0.0001,0': "
                         "the pause after the pose and none, the same minutes); empty: the node's default")
    ap.add_argument('--echo-child', type=int, default=None, help=argparse.SUPPRESS)
    ap.add_argument('--echo-prefix', default='', help=argparse.SUPPRESS)
    ap.add_argument('--echo-trace', default=None, help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.echo_child is not None:
        return echo_child(a.echo_child, a.echo_prefix, a.echo_trace)
    ways = tuple(w.strip() for w in a.ways.split(',') if w.strip())
    if not ways or any(w not in WAYS for w in ways):
        ap.error(f'--ways {a.ways!r}: each must be one of {", ".join(WAYS)}')
    if a.trace:
        try:
            yields = tuple(float(y) for y in a.pose_yield_s.split(',') if y.strip()) or (None,)
        except ValueError:
            ap.error(f'--pose-yield-s {a.pose_yield_s!r}: comma-separated seconds expected')
        return traced(a.seconds, a.domain, a.trace_dir, ways, yields)
    from multistring_sim.physics.simulation import STEPPERS
    bad = [x for x in a.tick_steppers.split(',') if x.strip() not in STEPPERS]
    if bad or not a.tick_steppers.strip():
        ap.error(f'--tick-steppers {a.tick_steppers!r}: each must be one of {", ".join(STEPPERS)}')
    steppers = [x.strip() for x in a.tick_steppers.split(',') if x.strip()]
    print('input path per support sample, in process (before the physics):')
    for kind in ('accel', 'imu'):
        decode, cond = min(input_path_cost(kind) for _ in range(3))
        print(f'  {kind:5s}: DDS decode {1e6 * decode:5.1f} us, conditioner {1e6 * cond:5.1f} us (best of 3)')
    print('node work per tick, in process (1 kHz physics, 100 Hz input), CPU share = cost x rate:')
    for sway, label in ((0.5, 'rest'), (1.3, 'swinging'), (None, 'sea4')):
        for rate in (100.0, 1000.0):
            costs = []
            for st in steppers:
                c = tick_cost(rate, sway, 500 if rate == 100.0 else 2000, a.domain + 1, stepper=st)
                costs.append(c)
                print(f'  {label:9s} [{st:6s}] publish {rate:6.0f} Hz: {c * 1e3:6.3f} ms CPU per tick -> '
                      f'{100 * c * rate:6.1f} % of one core', flush=True)
            if len(costs) > 1:
                print(f'  {label:9s} publish {rate:6.0f} Hz: ' + ', '.join(
                    f'{st} / {steppers[0]} = {c / costs[0]:.2f} x' for st, c in zip(steppers[1:], costs[1:],
                                                                                    strict=True)), flush=True)
        c = tick_cost(100.0, sway, 500, a.domain + 1, physics_hz=100.0, stepper=steppers[0])
        print(f'  {label:9s} [{steppers[0]:6s}] publish    100 Hz, physics_rate_hz 100 (integrator steps up to 10 ms): '
              f'{c * 1e3:6.3f} ms per tick -> {100 * c * 100:6.1f} %', flush=True)
    print(f'simulator node, 1 kHz physics, support/accel at 100 Hz over Cyclone DDS loopback, {a.seconds:g} s each')
    run_echo(a.seconds, a.domain + 2)
    goal = []
    for sway, label in ((0.5, 'sway below the limit (rest)'), (1.3, 'sway above the limit (swinging)')):
        for rate in [float(r) for r in a.rates.split(',')]:
            run_case(label, rate, sway, a.seconds, a.domain)
        for way in ways:
            load = os.getloadavg()[0]
            goal.append((f'{label} [{way}]', load, run_case(label + ', publish_on_input', 100.0, sway, a.seconds,
                                                            a.domain, on_input=True, paired=True, way=way)))
    sea_label = 'sea4: elastic 4-string, irregular sea, imu'
    run_case(sea_label, 100.0, None, a.seconds, a.domain)
    for way in ways:
        load = os.getloadavg()[0]
        goal.append((f'{sea_label} [{way}]', load, run_case(sea_label + ', publish_on_input', 100.0, None, a.seconds,
                                                            a.domain, on_input=True, paired=True, way=way)))
    run_echo(a.seconds, a.domain + 2)
    print('goal: node p50 <= 0.6 ms and node p99 <= 1.3 x the p99 of the echo interleaved with it (publish_on_input;'
          ' the goal is [user], [harness] beside):')
    for label, load, r in goal:
        ok = goal_met(r)
        print(f'  {label:54s} load {load:5.2f}: node p50 {r["p50_ms"]:.2f} p99 {r["p99_ms"]:.2f} ms, echo p50 '
              f'{r["echo_p50_ms"]:.2f} p99 {r["echo_p99_ms"]:.2f} ms, p50 over the echo\'s {excess_p50_ms(r):+.2f} ms, '
              f'p99 ratio {r["p99_ms"] / r["echo_p99_ms"]:.2f}: '
              f'{"met" if ok else "NOT met"}')
    best = None
    probes = sorted({*[float(r) for r in a.sustain.split(',') if r], *[float(r) for r in a.rates.split(',')]})
    for rate in probes:
        r = run_case('sustain probe (swinging)', rate, 1.3, a.seconds, a.domain)
        if r['rate_hz'] >= 0.95 * rate:
            best = rate
    print(f'highest probed publish rate sustained (>= 95 % of asked): {best if best else "below the probes"}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
