"""Cost of a motion source's ``state(t)`` (Python callers: the scipy path's right-hand side) and
of its compiled form (the compiled kernel).

Prints, per profile: the time to build the source; the mean wall time of one ``state(t)`` and
one ``sample(t)`` call from Python over many distinct times; ``compiled_motion(src, t0, t1)``
(what the simulation asks once per segment); and ``support_state`` of that form called from
compiled code (the kernel's cost per right-hand side), in ns.  A sampled stream
(:class:`SampledSupport`, as the node feeds it) is timed level and rotating, with ``compiled``
asked for a new interval each time (the node: every 1-10 ms).  Best of 5 repeats: the machine
may be shared.  Run:

    python bench/bench_motion_state.py
"""

from __future__ import annotations

import time

import numpy as np

from multistring_sim.motion.profiles import build_support
from multistring_sim.physics import jit, kinematics
from multistring_sim.physics.kinematics import SampledSupport, SupportState

G = 9.81
SPECS = {
    'fixed': {},
    'ramp': {'profile': 'ramp', 'rate_mps3': [2.0, -4.0, 0.0]},
    'sine': {'profile': 'sine', 'amplitude_mps2': [1.0, 2.0, 0.5], 'period_s': 2.0},
    'sudden_stop': {'profile': 'sudden_stop', 'cruise_velocity_mps': [1.5, 0.0, 0.0], 'build_s': 1.0,
                    'stop_duration_s': 0.05},
    'regular_wave (6 DOF)': {'profile': 'regular_wave', 'lever_arm_m': [-12.0, 6.0, 9.0],
                             'heave': {'amplitude_m': 1.0, 'period_s': 7.0},
                             'roll': {'amplitude_deg': 5.0, 'period_s': 10.0},
                             'pitch': {'amplitude_deg': 2.0, 'period_s': 6.0},
                             'surge': {'amplitude_m': 0.3, 'period_s': 8.0},
                             'sway': {'amplitude_m': 0.5, 'period_s': 9.0},
                             'yaw': {'amplitude_deg': 1.0, 'period_s': 12.0}},
    'irregular_sea (256 harmonics)': {'profile': 'irregular_sea', 'hs_m': 2.5, 'tp_s': 9.0,
                                      'heading_deg': 150.0, 'lever_arm_m': [-12.0, 6.0, 9.0]},
    'irregular_sea (1024 harmonics, spread)': {'profile': 'irregular_sea', 'hs_m': 2.5, 'tp_s': 9.0,
                                               'heading_deg': 150.0, 'n_frequencies': 1024,
                                               'spreading_exponent': 4.0, 'lever_arm_m': [-12.0, 6.0, 9.0]},
}
REPEATS = 5
HAS_COMPILED = hasattr(kinematics, 'compiled_motion')


def per_call_us(fn, n: int) -> float:
    best = float('inf')
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        for i in range(n):
            fn(0.001 * i)
        best = min(best, (time.perf_counter() - t0) / n * 1e6)
    return best


if HAS_COMPILED:
    @jit.njit
    def _loop(kind, params, n):  # type: ignore[no-untyped-def]
        out = np.empty(kinematics.STATE_SIZE)
        acc = 0.0
        for i in range(n):
            kinematics.support_state(kind, params, 1e-4 * i, out)
            acc += out[0]
        return acc


def compiled_ns(src) -> float:
    """support_state of src's compiled form, called from compiled code: ns per call."""
    kind, params = kinematics.compiled_motion(src, 0.5, 0.75)
    n = 20000 if jit.ENABLED else 200
    _loop(kind, params, 10)
    best = float('inf')
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        _loop(kind, params, n)
        best = min(best, (time.perf_counter() - t0) / n * 1e9)
    return best


def stream(rotating: bool, n: int = 4000) -> SampledSupport:
    sup = SampledSupport()
    for i in range(n):
        w = (0.0, 0.01 * i, 0.0) if rotating else (0.0, 0.0, 0.0)
        sup.append(0.01 * i, SupportState((0.1 * i, 0.2, 0.3), w, (0.0, 0.0, 0.0), (0.0, 0.0, -G)))
    return sup


def main() -> None:
    print(f'physics: {jit.status()}')
    if hasattr(jit, 'warm_up'):
        print(f'warm-up (compile or load from the cache), s: {jit.warm_up()}')
    print(f'{"profile":42s} {"build ms":>9s} {"state us":>9s} {"sample us":>10s} {"compiled_motion us":>19s} '
          f'{"compiled ns":>12s}')
    for name, spec in SPECS.items():
        t0 = time.perf_counter()
        src = build_support(spec, G)
        build_ms = (time.perf_counter() - t0) * 1e3
        n = 20000
        src.state(0.0)  # compile / load once, outside the timing
        st = per_call_us(src.state, n)
        sm = per_call_us(src.sample, n)
        cm = per_call_us(lambda t, src=src: kinematics.compiled_motion(src, t, t + 0.5), n) if HAS_COMPILED else None
        ns = compiled_ns(src) if HAS_COMPILED else None
        print(f'{name:42s} {build_ms:9.2f} {st:9.2f} {sm:10.2f} '
              f'{"-" if cm is None else f"{cm:.2f}":>19s} {"-" if ns is None else f"{ns:.0f}":>12s}')
    for label, rotating in (('sampled stream, level', False), ('sampled stream, rotating', True)):
        sup = stream(rotating)
        n = 3999
        # 10 state calls per interval (an integration step's stages), the interval changing
        st = per_call_us(sup.state, n)
        if HAS_COMPILED:
            def new_interval(t: float, sup: SampledSupport = sup) -> None:
                k = round(t * 1000.0)  # 0.001 * i -> i: interval i of the stream
                kinematics.compiled_motion(sup, 0.01 * k, 0.01 * (k + 1))
            cm = per_call_us(new_interval, n)
            ns = compiled_ns(sup)
        print(f'{label:42s} {"":>9s} {st:9.2f} {"":>10s} '
              f'{"-" if not HAS_COMPILED else f"{cm:.2f}":>19s} {"-" if not HAS_COMPILED else f"{ns:.0f}":>12s}')


if __name__ == '__main__':
    main()
