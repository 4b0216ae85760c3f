"""Cost of one hydrodynamic force evaluation (physics/hydro.py ``hydro_at``: the water at the load
-- phases, surface, kinematics at the submerged centroid -- then the force law), compiled and as
plain Python, for a regular wave (1 component) and JONSWAP realisations (256, 1024 components).

Per case, in us per call: called from compiled code (the kernel's cost per right-hand side, once
plugged in), called from Python (one boxed call), and the same code as plain Python (this script
run again under ``NUMBA_DISABLE_JIT=1`` in a child process); the ratio plain / compiled.  The
vessel's own support state (``support_state`` of MOTION_VESSEL, the cost a sea already adds per
right-hand side) is timed beside it as the baseline of the same run.  Best of 5 repeats: the
machine may be shared.

Then the time domain (issue 15 item 7): the davit rescue boat lowered through the splash zone in an
irregular sea (config/davit_rescue_boat_splash.yaml: the hook network, rigid slings, the vessel and the
water from one JONSWAP realisation of 128 components), simulated seconds per CPU second with the water
at the boat and, in the same run, the same scenario dry (the baseline): each the best of 3 runs of
``--duration`` s (30 by default) through ``app.offline.make_simulation``, advanced at 10 Hz as the
offline tools do.  Run:

    python bench/bench_hydro.py [--duration 30] [--no-plain]
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import numpy as np

from multistring_sim.motion import water as wm
from multistring_sim.motion.irregular import irregular_sea
from multistring_sim.physics import hydro, jit, kinematics
from multistring_sim.physics.hydro import LoadShape

REPEATS = 5
G = 9.81
#: Every timing spreads its calls evenly over the same 20 s of the sea (the cost depends a little on t).
SPAN_S = 20.0


def cases() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """name -> (water params, vessel params) of the same sea."""
    out = {}
    reg = wm.regular_sea(1.0, 8.0, 160.0, 0.3, depth_m=40.0, gravity_mps2=G)
    isea_1 = irregular_sea(2.5, 9.0, heading_deg=150.0, n_frequencies=16, lever_arm_m=(-12.0, 6.0, 9.0))
    out['regular wave (1 component)'] = (reg.params, isea_1.motion.compiled(0.0, 1.0)[1])
    for n in (256, 1024):
        isea = irregular_sea(2.5, 9.0, heading_deg=150.0, n_frequencies=n, spreading_exponent=4.0,
                             lever_arm_m=(-12.0, 6.0, 9.0))
        out[f'JONSWAP, spread ({n} components)'] = (wm.sea_from_irregular(isea, depth_m=60.0).params,
                                                     isea.motion.compiled(0.0, 1.0)[1])
    return out


SHAPE = LoadShape('box', length_m=5.0, width_m=2.2, height_m=1.8, g_mps2=G).params


@jit.njit
def _loop(shape, wp, n):  # type: ignore[no-untyped-def]
    x = np.array([1.0, 0.5, -0.3])
    v = np.array([0.1, 0.0, -0.5])
    wat = np.empty(hydro.WATER_STATE_SIZE)
    out = np.empty(hydro.HYDRO_OUT_SIZE)
    acc = 0.0
    for i in range(n):
        hydro.hydro_at(shape, wp, SPAN_S * i / n, x, v, wat, out)
        acc += out[2]
    return acc


@jit.njit
def _vessel_loop(vp, n):  # type: ignore[no-untyped-def]
    out = np.empty(kinematics.STATE_SIZE)
    acc = 0.0
    for i in range(n):
        kinematics.support_state(kinematics.MOTION_VESSEL, vp, SPAN_S * i / n, out)
        acc += out[0]
    return acc


def _best(fn, n: int) -> float:
    fn(2)
    best = float('inf')
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        fn(n)
        best = min(best, (time.perf_counter() - t0) / n * 1e6)
    return best


def measure() -> dict[str, dict[str, float]]:
    res: dict[str, dict[str, float]] = {}
    x = np.array([1.0, 0.5, -0.3])
    v = np.array([0.1, 0.0, -0.5])
    wat = np.empty(hydro.WATER_STATE_SIZE)
    out = np.empty(hydro.HYDRO_OUT_SIZE)
    for name, (wp, vp) in cases().items():
        n = 20000 if jit.ENABLED else 200

        def from_python(k: int, wp: np.ndarray = wp) -> None:
            for i in range(k):
                hydro.hydro_at(SHAPE, wp, SPAN_S * i / k, x, v, wat, out)

        row = {'loop_us': _best(lambda k, wp=wp: _loop(SHAPE, wp, k), n),
               'python_call_us': _best(from_python, max(1, n // 10)),
               'vessel_us': _best(lambda k, vp=vp: _vessel_loop(vp, k), n)}
        res[name] = row
    return res


SPLASH = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'config', 'davit_rescue_boat_splash.yaml')


def lowering(duration_s: float, with_water: bool) -> tuple[float, dict[str, int]]:
    """(sim-s per CPU-s, event counts) of the boat lowered through the splash zone, best of 3."""
    from multistring_sim.app.offline import make_simulation
    from multistring_sim.app.scenario import load_scenario
    cfg = load_scenario(SPLASH)
    best = 0.0
    counts: dict[str, int] = {}
    for _ in range(3):
        sim = make_simulation(cfg.scenario, cfg.motion, cfg.settings, cfg.water if with_water else None)
        counts = {}
        t0 = time.process_time()
        for k in range(1, int(round(duration_s * 10)) + 1):
            snap = sim.advance_to(k / 10.0)
            for e in snap.events:
                counts[e.kind.value] = counts.get(e.kind.value, 0) + 1
        best = max(best, duration_s / (time.process_time() - t0))
    return best, counts


def main() -> None:
    if '--child' in sys.argv:
        print(json.dumps(measure()))
        return
    print(f'physics: {jit.status()}')
    duration = float(sys.argv[sys.argv.index('--duration') + 1]) if '--duration' in sys.argv else 30.0
    compiled = measure()
    if '--no-plain' not in sys.argv:
        _plain_table(compiled)
    dry, dry_events = lowering(duration, False)
    wet, wet_events = lowering(duration, True)
    print()
    print(f'davit boat through the splash zone (config/davit_rescue_boat_splash.yaml), {duration:g} s, best of 3:')
    print(f'  with water {wet:8.2f} sim-s/CPU-s   events {wet_events}')
    print(f'  dry        {dry:8.2f} sim-s/CPU-s   events {dry_events}')
    print(f'  water / dry {wet / dry:.3f}')


def _plain_table(compiled: dict[str, dict[str, float]]) -> None:
    env = dict(os.environ, NUMBA_DISABLE_JIT='1')
    child = subprocess.run([sys.executable, __file__, '--child'], env=env, capture_output=True, text=True, check=True)
    plain = json.loads(child.stdout.strip().splitlines()[-1])
    print(f'{"case":34s} {"compiled loop us":>16s} {"compiled, Python call us":>25s} {"plain Python us":>15s} '
          f'{"plain / compiled":>16s} {"vessel state us":>15s}')
    for name, row in compiled.items():
        p = plain[name]['loop_us']
        print(f'{name:34s} {row["loop_us"]:16.3f} {row["python_call_us"]:25.3f} {p:15.1f} '
              f'{p / row["loop_us"]:16.0f} {row["vessel_us"]:15.3f}')


if __name__ == '__main__':
    main()
