"""physics/dop853.py against scipy's DOP853 (scipy.integrate.DOP853 driven step by step).

Where the two can agree to round-off they are held to it: the integration formula over many
steps of a fixed size, the dense output of a step, the first step.  Where they cannot, the
tolerance comes from the method: the error estimate is a sum of the 13 stages with weights that
add up to zero, so it cancels down to ~rtol of its terms and its rounding -- scipy sums through
BLAS, this port in a fixed order -- differs at eps x (sum of |terms|) / |sum|; the step size
goes as its -1/8 power.  The compiled and the plain-Python runs are compared bit for bit.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import DOP853

from multistring_sim.physics import dop853 as d
from multistring_sim.physics import jit
from multistring_sim.physics.jit import njit

ROOT = Path(__file__).resolve().parents[1]
EPS = float(np.finfo(float).eps)
HARMONIC, PENDULUM, SPRING3D, BLOWUP = 0.0, 1.0, 2.0, 3.0
N_MAX = 4000
FRACS = np.array([0.125, 0.5, 0.875])


@njit
def model(t: float, y: np.ndarray, args: tuple, out: np.ndarray) -> None:
    """The test systems, by code p[0]: harmonic oscillator x'' = -w^2 x; pendulum
    th'' = -w^2 sin th - c th' + a cos(t); 3-D elastic pendulum (6 states) r'' = g - k (|r| - L) r/|r|
    - c r'; blow-up y' = y^2 (y = 1/(1 - t), no solution past t = 1)."""
    p = args[0]
    code = p[0]
    if code == HARMONIC:
        out[0] = y[1]
        out[1] = -p[1] * p[1] * y[0]
    elif code == PENDULUM:
        out[0] = y[1]
        out[1] = -p[1] * p[1] * math.sin(y[0]) - p[2] * y[1] + p[3] * math.cos(t)
    elif code == SPRING3D:
        r = math.sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2])
        s = p[1] * (r - p[2]) / r
        for i in range(3):
            out[i] = y[3 + i]
            out[3 + i] = -s * y[i] - p[3] * y[3 + i]
        out[5] -= 9.81
    else:
        out[0] = y[0] * y[0]


@njit
def run(p: np.ndarray, y0: np.ndarray, t0: float, t_bound: float, first_step: float, max_step: float,
        rtol: float, atol: float, fracs: np.ndarray) -> tuple:
    """Steps from t0 to t_bound (first_step 0: dop853_initial_step), every step's end and its
    dense output at t_old + frac h; (count, status, t, y, dense, h_next, nfev)."""
    args = (p,)
    n = y0.size
    y = y0.copy()
    f = np.empty(n)
    model(t0, y, args, f)
    nfev = 1
    h_abs = first_step
    if h_abs == 0.0:
        h_abs = d.dop853_initial_step(model, args, t0, y, f, t_bound, max_step, rtol, atol)
        nfev += 1
    K = np.empty((d.N_STAGES + 1, n))
    Kx = np.empty((d.N_EXTRA, n))
    Q = np.empty((d.INTERPOLATOR_POWER, n))
    y_new = np.empty(n)
    f_new = np.empty(n)
    ts = np.empty(N_MAX)
    ys = np.empty((N_MAX, n))
    hs = np.empty(N_MAX)
    dense = np.empty((N_MAX, fracs.size, n))
    t = t0
    status = 0
    count = 0
    while count < N_MAX and t != t_bound:
        status, t_new, h_abs, k = d.dop853_step(model, args, t, y, f, h_abs, t_bound, max_step, rtol, atol,
                                               K, y_new, f_new)
        nfev += k
        if status != d.STEP_ACCEPTED:
            break
        h = t_new - t
        nfev += d.dop853_dense_prepare(model, args, t, h, y, y_new, K, Kx, Q)
        for m in range(fracs.size):
            d.dop853_dense_eval(Q, y, t, h, t + fracs[m] * h, dense[count, m])
        t = t_new
        y[:] = y_new
        f[:] = f_new
        ts[count] = t
        ys[count] = y
        hs[count] = h_abs
        count += 1
    return count, status, ts[:count].copy(), ys[:count].copy(), dense[:count].copy(), hs[:count].copy(), nfev


@njit
def one_step(p: np.ndarray, t: float, y: np.ndarray, f: np.ndarray, h_abs: float, t_bound: float, max_step: float,
             rtol: float, atol: float, K: np.ndarray, y_new: np.ndarray, f_new: np.ndarray) -> tuple:
    return d.dop853_step(model, (p,), t, y, f, h_abs, t_bound, max_step, rtol, atol, K, y_new, f_new)


@njit
def first_step(p: np.ndarray, t0: float, y0: np.ndarray, f0: np.ndarray, t_bound: float, max_step: float,
               rtol: float, atol: float) -> float:
    return d.dop853_initial_step(model, (p,), t0, y0, f0, t_bound, max_step, rtol, atol)


def scipy_run(p, y0, t0, t_bound, first_step, max_step, rtol, atol):
    """scipy's DOP853 on the same system: step ends, dense output at FRACS, h_abs after each."""
    def fun(t, y):
        out = np.empty(y.size)
        jit.plain(model)(t, y, (p,), out)
        return out
    kw = {'first_step': first_step} if first_step else {}
    s = DOP853(fun, t0, np.array(y0, dtype=float), t_bound, max_step=max_step, rtol=rtol, atol=atol, **kw)
    ts, ys, dense, hs = [], [], [], []
    while s.status == 'running':
        s.step()
        if s.status == 'failed':
            break
        do = s.dense_output()
        ts.append(s.t)
        ys.append(s.y.copy())
        hs.append(s.h_abs)
        dense.append([do(s.t_old + fr * (s.t - s.t_old)) for fr in FRACS])
    return s, np.array(ts), np.array(ys), np.array(dense), np.array(hs)


CASES = {
    'harmonic': (np.array([HARMONIC, 2.0, 0.0, 0.0]), np.array([1.0, 0.0])),
    'pendulum': (np.array([PENDULUM, 3.0, 0.1, 0.5]), np.array([2.5, 0.3])),
    'spring3d': (np.array([SPRING3D, 400.0, 1.0, 0.05]), np.array([0.3, -0.2, -1.1, 0.4, 0.7, 0.0])),
}


@pytest.mark.parametrize('name', sorted(CASES))
def test_fixed_steps_take_scipys_times_and_states_to_round_off(name):
    # max_step well below the step the error allows: every step is max_step in both, so the
    # times are the same floats and the states differ by the stages' rounding only.
    p, y0 = CASES[name]
    max_step = 0.01
    count, status, ts, ys, dense, _, _ = run(p, y0, 0.0, 3.0, max_step, max_step, 1e-8, 1e-10, FRACS)
    s, ts_s, ys_s, dense_s, _ = scipy_run(p, y0, 0.0, 3.0, max_step, max_step, 1e-8, 1e-10)
    assert status == d.STEP_ACCEPTED and count == len(ts_s) >= 300 and s.status == 'finished'
    assert np.array_equal(ts, ts_s) and ts[-1] == 3.0
    scale = np.max(np.abs(ys_s), axis=0)
    # round-off of 300 steps of 12 stages (a random walk of a few eps per step)
    assert np.max(np.abs(ys - ys_s) / scale) < 300 * EPS
    assert np.max(np.abs(dense - dense_s) / scale) < 300 * EPS


def _error_sum_condition(s) -> float:
    """eps x sum |K_j E5_j| / |sum K_j E5_j|, largest over the components: the relative rounding
    of the error estimate (scipy's _estimate_error_norm), with the stages as scipy left them."""
    terms = s.K * d._E5[:, None]
    return EPS * float(np.max(np.sum(np.abs(terms), axis=0) / np.maximum(np.abs(np.sum(terms, axis=0)), 1e-300)))


@pytest.mark.parametrize('name', sorted(CASES))
def test_each_step_from_scipys_state_lands_on_scipys_step(name):
    p, y0 = CASES[name]
    rtol, atol = 1e-9, 1e-12
    s = DOP853(lambda t, y: _f(p, t, y), 0.0, y0.copy(), 5.0, rtol=rtol, atol=atol)
    n = y0.size
    K, y_new, f_new = np.empty((13, n)), np.empty(n), np.empty(n)
    steps = 0
    while s.status == 'running':
        t, y, f, h_abs, nfev_s = s.t, s.y.copy(), s.f.copy(), s.h_abs, s.nfev
        s.step()
        status, t_new, h_next, nfev = one_step(p, t, y, f, h_abs, 5.0, math.inf, rtol, atol, K, y_new, f_new)
        assert status == d.STEP_ACCEPTED and nfev % 12 == 0
        # the next step ~ err^(-1/8): the relative rounding of err (both sums) / 8, times 4
        bound = 4 * 2 * 16 * _error_sum_condition(s) / 8 + 4 * EPS
        if nfev == 12 == s.nfev - nfev_s:
            assert t_new == s.t
            # y + h sum_j B_j K_j: both round at eps x (|y| + h sum_j |B_j K_j|) per component, the
            # weights' signs mixed (scipy's sum through BLAS, whose order and FMA vary by CPU)
            terms = np.abs(y) + (s.t - t) * np.sum(np.abs(s.K[:d.N_STAGES] * d._B[:, None]), axis=0)
            assert np.all(np.abs(y_new - s.y) <= 16 * EPS * terms)
        else:  # a rejected try: the retry's size comes from the estimate too
            assert nfev == s.nfev - nfev_s and abs(t_new - s.t) <= bound * h_abs
        rel = abs(h_next - s.h_abs) / s.h_abs
        assert rel <= bound, (t, rel)
        steps += 1
    # (no step may differ at all: OpenBLAS's Sandybridge kernel sums in this port's order)
    assert steps > 20


def _f(p, t, y):
    out = np.empty(y.size)
    jit.plain(model)(t, y, (p,), out)
    return out


@pytest.mark.parametrize('name', sorted(CASES))
def test_free_run_matches_scipy_to_the_integrators_tolerance(name):
    p, y0 = CASES[name]
    rtol, atol = 1e-9, 1e-12
    count, status, ts, ys, _, _, nfev = run(p, y0, 0.0, 5.0, 0.0, math.inf, rtol, atol, FRACS)
    s, ts_s, ys_s, _, _ = scipy_run(p, y0, 0.0, 5.0, 0.0, math.inf, rtol, atol)
    assert status == d.STEP_ACCEPTED and ts[-1] == 5.0 == ts_s[-1]
    # the same controller on estimates that differ in their rounding: where the estimate is
    # all rounding (the first steps of the harmonic oscillator, err ~ 1e-20) the two grow their
    # steps differently, so the steps differ, their number by a few per cent, the states by
    # the integrator's tolerance
    assert abs(count - len(ts_s)) <= 0.05 * len(ts_s) and abs(nfev - s.nfev) <= 0.05 * s.nfev
    scale = np.max(np.abs(ys_s), axis=0)
    assert np.max(np.abs(ys[-1] - ys_s[-1]) / scale) < 1000 * rtol


def test_first_step_is_scipys_select_initial_step():
    for name in sorted(CASES):
        p, y0 = CASES[name]
        for rtol, atol, max_step in ((1e-9, 1e-12, math.inf), (1e-6, 1e-9, math.inf), (1e-3, 1e-6, 1e-3)):
            s = DOP853(lambda t, y, p=p: _f(p, t, y), 0.0, y0.copy(), 2.0, rtol=rtol, atol=atol, max_step=max_step)
            h = first_step(p, 0.0, y0, _f(p, 0.0, y0), 2.0, max_step, rtol, atol)
            # older scipy (1.11) leaves the clipping to max_step and to the interval to the step
            assert h == pytest.approx(min(s.h_abs, 2.0, max_step), rel=8 * EPS, abs=0.0), (name, rtol)
    p, y0 = CASES['harmonic']
    f0 = _f(p, 0.0, y0)
    assert first_step(p, 1.0, y0, f0, 1.0, math.inf, 1e-9, 1e-12) == 0.0


def test_step_too_small_as_scipy_at_a_blow_up():
    # y' = y^2, y(0) = 1: y = 1/(1 - t); scipy gives up just past t = 1 ('Required step size is
    # less than spacing between numbers.'), the port too, there, with the state left as it was.
    p, y0 = np.array([BLOWUP, 0.0, 0.0, 0.0]), np.array([1.0])
    count, status, ts, ys, _, _, _ = run(p, y0, 0.0, 2.0, 0.0, math.inf, 1e-9, 1e-12, FRACS)
    s, ts_s, _, _, _ = scipy_run(p, y0, 0.0, 2.0, 0.0, math.inf, 1e-9, 1e-12)
    assert s.status == 'failed' and status == d.STEP_TOO_SMALL
    assert abs(ts[-1] - 1.0) < 1e-9 and abs(ts_s[-1] - 1.0) < 1e-9
    assert abs(count - len(ts_s)) <= 2
    K, y_new, f_new = np.empty((13, 1)), np.empty(1), np.empty(1)
    t, y = float(ts[-1]), ys[-1].copy()
    out = one_step(p, t, y, _f(p, t, y), 1e-3, 2.0, math.inf, 1e-9, 1e-12, K, y_new, f_new)
    assert out[0] == d.STEP_TOO_SMALL and out[1] == t


def test_a_step_at_the_bound_takes_none():
    p, y0 = CASES['harmonic']
    K, y_new, f_new = np.empty((13, 2)), np.empty(2), np.empty(2)
    f0 = _f(p, 1.0, y0)
    out = one_step(p, 1.0, y0, f0, 0.1, 1.0, math.inf, 1e-9, 1e-12, K, y_new, f_new)
    assert out == (d.STEP_AT_BOUND, 1.0, 0.1, 0)
    assert np.array_equal(y_new, y0) and np.array_equal(f_new, f0)


def test_steps_backwards_in_time_as_scipy():
    p, y0 = CASES['pendulum']
    count, status, ts, ys, _, _, _ = run(p, y0, 1.0, -1.0, 0.01, 0.01, 1e-8, 1e-10, FRACS)
    _, ts_s, ys_s, _, _ = scipy_run(p, y0, 1.0, -1.0, 0.01, 0.01, 1e-8, 1e-10)
    assert np.array_equal(ts, ts_s) and ts[-1] == -1.0
    assert np.max(np.abs(ys - ys_s)) < 200 * EPS * np.max(np.abs(ys_s))


def _plain_run_json() -> str:
    """The pendulum's free run (and its dense output) as exact hex floats."""
    p, y0 = CASES['pendulum']
    count, status, ts, ys, dense, hs, nfev = run(p, y0, 0.0, 1.0, 0.0, math.inf, 1e-9, 1e-12, FRACS)
    return json.dumps({'count': int(count), 'status': int(status), 'nfev': int(nfev),
                       'floats': [float(v).hex() for v in np.concatenate([ts, ys.ravel(), dense.ravel(), hs])]})


@pytest.mark.skipif(not jit.ENABLED, reason='compares the compiled run with the plain-Python one')
def test_plain_python_takes_the_very_same_steps_as_compiled():
    code = 'from tests import test_dop853 as t; print(t._plain_run_json())'
    env = dict(os.environ, NUMBA_DISABLE_JIT='1')
    out = subprocess.run([sys.executable, '-c', code], cwd=ROOT, env=env, capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout.strip().splitlines()[-1]) == json.loads(_plain_run_json())


@pytest.mark.skipif(not jit.ENABLED or os.environ.get('MULTISTRING_SIM_NESTED') == '1',
                    reason='runs this file again with numba disabled')
def test_this_file_passes_with_numba_disabled():
    env = dict(os.environ, NUMBA_DISABLE_JIT='1', MULTISTRING_SIM_NESTED='1')
    out = subprocess.run([sys.executable, '-m', 'pytest', '-q', '-p', 'no:cacheprovider', __file__,
                          '-k', 'not free_run and not plain_python'], cwd=ROOT, env=env,
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-2000:]
