"""Cost of a motion source's ``state(t)`` (called inside the core's ODE right-hand side).

Prints, per profile, the mean wall time of one ``state(t)`` call and of one ``sample(t)`` call
over many distinct times, and the time to build the source.  Run:

    python bench/bench_motion_state.py
"""

from __future__ import annotations

import time

from multistring_sim.motion.profiles import build_support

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


def per_call_us(fn, n: int) -> float:
    t0 = time.perf_counter()
    for i in range(n):
        fn(0.001 * i)
    return (time.perf_counter() - t0) / n * 1e6


def main() -> None:
    print(f'{"profile":42s} {"build ms":>9s} {"state us":>9s} {"sample us":>10s}')
    for name, spec in SPECS.items():
        t0 = time.perf_counter()
        src = build_support(spec, G)
        build_ms = (time.perf_counter() - t0) * 1e3
        n = 20000
        st = min(per_call_us(src.state, n) for _ in range(3))
        sm = min(per_call_us(src.sample, n) for _ in range(3))
        print(f'{name:42s} {build_ms:9.2f} {st:9.2f} {sm:10.2f}')


if __name__ == '__main__':
    main()
