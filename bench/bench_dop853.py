"""The compiled DOP853 (physics/dop853.py) against scipy's two, per step, and its compile time.

    python bench/bench_dop853.py [--seconds 20] [--rtol 1e-13] [--atol 1e-13]

One load on an elastic string swinging in 3-D and staying taut (6 states: x'' = g - k (|x| -
L)+ x/|x| - c x'),
integrated over the same simulated time by
* the compiled stepper: a compiled loop calling ``dop853_step`` with a compiled right-hand side;
* scipy's ``DOP853`` class (what ``solve_ivp`` uses) stepped from Python, Python right-hand side;
* scipy's Fortran ``ode('dop853')``, Python right-hand side (the core's bulk stepper today);
printed: steps, right-hand-side evaluations, microseconds per step, and the ratios.  Then the
first-call time of the compiled loop in a fresh process with an empty numba cache (compilation)
and again with that cache filled (loading), each in its own subprocess.
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.integrate import DOP853, ode

from multistring_sim.physics import dop853 as d
from multistring_sim.physics import jit
from multistring_sim.physics.jit import njit

#: stiffness per unit mass (1/s^2), rest length (m), damping (1/s), gravity (m/s^2)
PARAMS = np.array([2.0e4, 1.0, 0.05, 9.81])
#: taut from the start (1 mm stretched), swinging out of plane: a smooth, regular motion (the
#: integrators' results can be compared; a string going slack and snapping taut is chaotic)
Y0 = np.array([0.6, 0.0, -math.sqrt(1.001 ** 2 - 0.36), 0.0, 0.5, 0.0])


@njit
def pendulum6(t: float, y: np.ndarray, args: tuple, out: np.ndarray) -> None:
    """x'' = g - k (|x| - L)+ x/|x| - c x' (x the load's position from the anchor)."""
    p = args[0]
    r = math.sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2])
    s = p[0] * (r - p[1]) / r if r > p[1] else 0.0
    for i in range(3):
        out[i] = y[3 + i]
        out[3 + i] = -s * y[i] - p[2] * y[3 + i]
    out[5] -= p[3]


@njit
def run_compiled(y0: np.ndarray, t_end: float, rtol: float, atol: float, max_step: float) -> tuple:
    """The compiled loop: (steps, rhs evaluations, y at t_end)."""
    args = (PARAMS,)
    n = y0.size
    y = y0.copy()
    f = np.empty(n)
    pendulum6(0.0, y, args, f)
    h_abs = d.dop853_initial_step(pendulum6, args, 0.0, y, f, t_end, max_step, rtol, atol)
    nfev = 2
    K = np.empty((d.N_STAGES + 1, n))
    y_new = np.empty(n)
    f_new = np.empty(n)
    t = 0.0
    steps = 0
    while t < t_end:
        status, t, h_abs, k = d.dop853_step(pendulum6, args, t, y, f, h_abs, t_end, max_step, rtol, atol, K, y_new,
                                            f_new)
        nfev += k
        if status != d.STEP_ACCEPTED:
            break
        y[:] = y_new
        f[:] = f_new
        steps += 1
    return steps, nfev, y


def _py_rhs(t: float, y: np.ndarray) -> np.ndarray:
    out = np.empty(6)
    jit.plain(pendulum6)(t, y, (PARAMS,), out)
    return out


def run_scipy_class(t_end: float, rtol: float, atol: float, max_step: float) -> tuple[int, int, np.ndarray]:
    s = DOP853(_py_rhs, 0.0, Y0.copy(), t_end, rtol=rtol, atol=atol, max_step=max_step)
    steps = 0
    while s.status == 'running':
        s.step()
        steps += 1
    return steps, s.nfev, s.y


def run_scipy_ode(t_end: float, rtol: float, atol: float, max_step: float) -> tuple[int, int, np.ndarray]:
    count = [0, 0]

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        count[1] += 1
        return _py_rhs(t, y)

    def solout(t: float, y: np.ndarray) -> int:
        count[0] += 1
        return 0

    o = ode(rhs).set_integrator('dop853', rtol=rtol, atol=atol, nsteps=2**31 - 1, max_step=max_step)
    o.set_solout(solout)
    o.set_initial_value(Y0.copy(), 0.0)
    y = o.integrate(t_end)
    return count[0] - 1, count[1], y  # solout is called at the start too


def _timed(fn, *args):
    t0 = time.process_time()
    out = fn(*args)
    return time.process_time() - t0, out


def compare(seconds: float, rtol: float, atol: float, max_step: float) -> None:
    run_compiled(Y0, 0.01, rtol, atol, max_step)  # compile or load
    rows = []
    for name, fn, args in (
            ('compiled dop853_step loop', run_compiled, (Y0, seconds, rtol, atol, max_step)),
            ("scipy DOP853 class (Python rhs)", run_scipy_class, (seconds, rtol, atol, max_step)),
            ("scipy ode('dop853') Fortran (Python rhs)", run_scipy_ode, (seconds, rtol, atol, max_step))):
        cpu, (steps, nfev, y) = _timed(fn, *args)
        rows.append((name, steps, nfev, cpu, y))
    base = rows[0][3] / rows[0][1]
    print(f'6-state elastic pendulum, {seconds} s simulated, rtol {rtol:g}, atol {atol:g}, max_step {max_step:g} s')
    print(f'{"stepper":44s} {"steps":>8s} {"rhs evals":>10s} {"us/step":>9s} {"x compiled":>11s}')
    for name, steps, nfev, cpu, _ in rows:
        per = cpu / steps
        print(f'{name:44s} {steps:8d} {nfev:10d} {per * 1e6:9.2f} {per / base:11.1f}')
    dev = max(float(np.max(np.abs(r[4] - rows[0][4]))) for r in rows[1:])
    print(f'largest difference of the final states from the compiled run: {dev:.2e}')


def _probe() -> None:
    """In a subprocess: the first call of the compiled loop (compile, or load from the cache)."""
    t0 = time.perf_counter()
    run_compiled(Y0, 0.01, 1e-9, 1e-12, math.inf)
    print(f'{time.perf_counter() - t0:.3f}')


def compile_times() -> None:
    if not jit.ENABLED:
        print('numba disabled: nothing compiles')
        return
    root = Path(__file__).resolve().parents[1]
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        times = []
        for _ in range(2):
            out = subprocess.run([sys.executable, str(Path(__file__).resolve()), '--probe'], cwd=root, env=env,
                                 capture_output=True, text=True, check=True)
            times.append(float(out.stdout.strip().splitlines()[-1]))
    print(f'first call in a fresh process: {times[0]:.2f} s with an empty numba cache (compilation), '
          f'{times[1]:.3f} s with it filled (cached load)')


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--seconds', type=float, default=20.0, help='simulated time (s)')
    ap.add_argument('--rtol', type=float, default=1e-13)
    ap.add_argument('--atol', type=float, default=1e-13)
    ap.add_argument('--max-step', type=float, default=0.05, help='largest step (s), the core default')
    ap.add_argument('--probe', action='store_true', help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.probe:
        _probe()
        return
    compare(a.seconds, a.rtol, a.atol, a.max_step)
    compile_times()


if __name__ == '__main__':
    main()
