"""The support motions in compiled form (physics/kinematics.py): one source for state().

For every shipped motion, ``support_state`` of its compiled form equals ``state()`` (the same
code) and an independent closed form; ``apparent_accel`` equals
``SupportState.apparent_accel_mps2`` and numpy's cross products; ``compiled_motion`` is None for
a Python motion.  The file also runs itself under ``NUMBA_DISABLE_JIT=1`` (plain Python).
"""

from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import pytest

from multistring_sim.errors import ConfigError
from multistring_sim.motion.profiles import build_support
from multistring_sim.physics import jit
from multistring_sim.physics.kinematics import (
    MOTION_LINEAR,
    MOTION_VESSEL,
    SINCOS_FAST_LIMIT,
    STATE_SIZE,
    VESSEL_COEFFS,
    VESSEL_HEADER,
    FixedSupport,
    FunctionSupport,
    SampledSupport,
    SupportState,
    apparent_accel,
    compiled_motion,
    interior_time_s,
    sincos_scaled,
    support_state,
)

G = 9.81
RNG_SEED = 20261215


def _flat(st: SupportState) -> list[float]:
    return [*st.linear_accel_mps2, *st.angular_velocity_rps, *st.angular_accel_rps2, *st.gravity_mps2]


def _compiled_at(motion, t0_s: float, t1_s: float, t_s: float) -> list[float]:
    form = compiled_motion(motion, t0_s, t1_s)
    assert form is not None
    out = np.full(STATE_SIZE, np.nan)
    support_state(form[0], form[1], t_s, out)
    return out.tolist()


def _interval(breaks: list[float], t_s: float, lo_s: float, hi_s: float) -> tuple[float, float]:
    """The breakpoint-free interval of [lo_s, hi_s] holding t_s (t_s not a breakpoint)."""
    pts = [lo_s, *[b for b in breaks if lo_s < b < hi_s], hi_s]
    for a, b in zip(pts, pts[1:], strict=False):
        if a < t_s < b:
            return a, b
    raise AssertionError(f'{t_s} on a breakpoint')


def _level(a) -> list[float]:
    return [float(a[0]), float(a[1]), float(a[2]), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -G]


# ---------------------------------------------------------------------------------------------
# level profiles: compiled form == state() == closed form

A_SINE = np.array([1.0, 2.0, 0.5])
OMEGA_SINE = 2.0 * math.pi / np.array([2.0, 3.0, 0.7])
PHASE_SINE = np.array([0.3, -1.2, 2.0])
RATE = np.array([2.0, -4.0, 0.5])
V_STOP = np.array([1.0, 0.0, 1.0])


def _sudden_stop_closed(t: float) -> np.ndarray:
    start, build, coast, stop = 0.5, 3.0, 0.5, 0.05
    tau = t - start
    if 0.0 < tau < build:
        return 2.0 * V_STOP / build * math.sin(math.pi * tau / build) ** 2
    if start + build + coast < t < start + build + coast + stop:
        return -V_STOP / stop
    return np.zeros(3)


LEVEL_CASES = {
    'fixed': ({}, lambda t: np.zeros(3)),
    'constant': ({'profile': 'constant', 'accel_mps2': [1.0, -2.0, 0.25]},
                 lambda t: np.array([1.0, -2.0, 0.25]) * (t > 0.0)),
    'ramp': ({'profile': 'ramp', 'rate_mps3': RATE.tolist()}, lambda t: RATE * max(t, 0.0)),
    'ramp_hold': ({'profile': 'ramp', 'rate_mps3': RATE.tolist(), 'until_s': 1.5},
                  lambda t: RATE * min(max(t, 0.0), 1.5)),
    'ramp_zero': ({'profile': 'ramp', 'rate_mps3': RATE.tolist(), 'until_s': 1.5, 'after': 'zero'},
                  lambda t: RATE * max(t, 0.0) * (t < 1.5)),
    'sine': ({'profile': 'sine', 'amplitude_mps2': A_SINE.tolist(), 'period_s': [2.0, 3.0, 0.7],
              'phase_rad': PHASE_SINE.tolist()},
             lambda t: A_SINE * np.sin(OMEGA_SINE * t + PHASE_SINE) * (t > 0.0)),
    'sudden_stop': ({'profile': 'sudden_stop', 'cruise_velocity_mps': V_STOP.tolist(), 'build_s': 3.0,
                     'coast_s': 0.5, 'stop_duration_s': 0.05, 'start_s': 0.5}, _sudden_stop_closed),
}


@pytest.mark.parametrize('name', list(LEVEL_CASES))
def test_level_profile_compiled_form_is_its_state_and_the_closed_form(name):
    spec, closed = LEVEL_CASES[name]
    src = build_support(spec, G)
    lo, hi = -2.0, 6.0
    breaks = list(src.breakpoints_s(lo, hi))
    times = np.linspace(lo, hi, 803)[1:-1] + 1e-4  # off every breakpoint
    for t in times:
        t0, t1 = _interval(breaks, float(t), lo, hi)
        got = _compiled_at(src, t0, t1, float(t))
        assert got == _flat(src.state(float(t)))  # the same code: bit-identical
        np.testing.assert_allclose(got, _level(closed(float(t))), rtol=1e-14, atol=1e-14)


@pytest.mark.parametrize('name', list(LEVEL_CASES))
def test_level_profile_compiled_piece_is_continued_to_the_interval_ends(name):
    """At a breakpoint each side's compiled form gives that side's limit (not the point value)."""
    spec, closed = LEVEL_CASES[name]
    src = build_support(spec, G)
    breaks = list(src.breakpoints_s(-2.0, 6.0))
    pts = [-2.0, *breaks, 6.0]
    for a, b in zip(pts, pts[1:], strict=False):
        for t in (a, b):
            inside = a + 1e-9 if t == a else b - 1e-9
            np.testing.assert_allclose(_compiled_at(src, a, b, t), _level(closed(inside)), rtol=1e-7, atol=1e-7)


def test_a_profile_at_a_breakpoint_keeps_its_point_convention():
    const = build_support({'profile': 'constant', 'accel_mps2': [1.0, 0.0, 0.0]}, G)
    assert const.state(0.0).linear_accel_mps2 == (1.0, 0.0, 0.0)
    assert const.state(-1e-300).linear_accel_mps2 == (0.0, 0.0, 0.0)
    ramp = build_support({'profile': 'ramp', 'rate_mps3': [2.0, 0.0, 0.0], 'until_s': 1.0, 'after': 'zero'}, G)
    assert ramp.state(1.0).linear_accel_mps2 == (2.0, 0.0, 0.0)
    assert ramp.state(1.0 + 1e-12).linear_accel_mps2 == (0.0, 0.0, 0.0)


def test_interior_time_is_strictly_inside_or_the_start():
    assert interior_time_s(1.0, 3.0) == 2.0
    assert 5.0 < interior_time_s(5.0, math.inf) < math.inf
    assert -math.inf < interior_time_s(-math.inf, -5.0) < -5.0
    assert interior_time_s(-math.inf, math.inf) == 0.0
    assert interior_time_s(2.0, 2.0) == 2.0
    assert interior_time_s(1.0, math.nextafter(1.0, 2.0)) == 1.0


def test_fixed_support_compiled_form_is_its_state():
    for g in (G, 1.62):
        sup = FixedSupport(g)
        assert _compiled_at(sup, 0.0, 10.0, 3.7) == _flat(sup.state(3.7)) == _level((0.0, 0.0, 0.0))[:11] + [-g]


# ---------------------------------------------------------------------------------------------
# sampled stream: one interval between samples, holds before and after

def _random_stream(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray, SampledSupport]:
    t = np.cumsum(rng.uniform(0.001, 0.02, n)) + 1.0
    rows = rng.normal(size=(n, 12))
    sup = SampledSupport()
    for tk, r in zip(t, rows, strict=True):
        sup.append(float(tk), SupportState(tuple(r[0:3]), tuple(r[3:6]), tuple(r[6:9]), tuple(r[9:12])))
    return t, rows, sup


def test_sampled_interval_compiled_form_is_its_state_and_the_linear_interpolant():
    rng = np.random.default_rng(RNG_SEED)
    t, rows, sup = _random_stream(rng, 60)
    for k in range(len(t) - 1):
        t0, t1 = float(t[k]), float(t[k + 1])
        assert sup.breakpoints_s(t0, t1) == []
        for tq in np.linspace(t0, t1, 7):
            got = _compiled_at(sup, t0, t1, float(tq))
            exact = [np.interp(tq, t[k:k + 2], rows[k:k + 2, i]) for i in range(12)]
            np.testing.assert_allclose(got, exact, rtol=1e-12, atol=1e-12)
            if tq < t1:  # at t1 state() is the next interval's (the same value, within round-off)
                assert got == _flat(sup.state(float(tq)))


def test_sampled_holds_before_the_first_and_after_the_last_sample():
    rng = np.random.default_rng(RNG_SEED + 1)
    t, rows, sup = _random_stream(rng, 5)
    for tq in (-3.0, 0.0, float(t[0]) - 1e-6):
        assert _compiled_at(sup, -10.0, float(t[0]), tq) == rows[0].tolist() == _flat(sup.state(tq))
    for tq in (float(t[-1]), float(t[-1]) + 0.5, 1e6):
        assert _compiled_at(sup, float(t[-1]), math.inf, tq) == rows[-1].tolist() == _flat(sup.state(tq))


def test_sampled_hold_after_the_last_sample_ends_when_a_sample_arrives():
    sup = SampledSupport()
    sup.append(0.0, SupportState((1.0, 0.0, 0.0)))
    assert sup.state(0.5).linear_accel_mps2 == (1.0, 0.0, 0.0)  # held (and cached)
    sup.append(1.0, SupportState((3.0, 0.0, 0.0)))
    assert sup.state(0.5).linear_accel_mps2 == (2.0, 0.0, 0.0)
    assert _compiled_at(sup, 0.0, 1.0, 0.25)[0] == 1.5
    sup.discard_before(1.0)
    assert sup.state(0.5).linear_accel_mps2 == (3.0, 0.0, 0.0)  # before the first kept sample: held


def test_empty_sampled_support_is_at_rest_and_level():
    sup = SampledSupport(gravity_mps2=3.7)
    assert _compiled_at(sup, 0.0, 1.0, 0.5) == _flat(sup.state(0.5)) == [0.0] * 11 + [-3.7]


# ---------------------------------------------------------------------------------------------
# vessel motion: regular waves and the irregular sea, exact rigid-body kinematics

WAVE = {
    'profile': 'regular_wave',
    'lever_arm_m': [-12.0, 6.5, 9.0],
    'surge': {'amplitude_m': 0.4, 'period_s': 9.0, 'phase_deg': 10.0},
    'sway': {'amplitude_m': 0.7, 'period_s': 8.0, 'phase_deg': -40.0},
    'heave': {'amplitude_m': 1.1, 'period_s': 7.0, 'phase_deg': 75.0},
    'roll': {'amplitude_deg': 25.0, 'period_s': 10.0, 'phase_deg': 20.0},
    'pitch': {'amplitude_deg': 12.5, 'period_s': 6.5},
    'yaw': {'amplitude_deg': 20.0, 'period_s': 11.0, 'phase_deg': 130.0},
}
SEA = {'profile': 'irregular_sea', 'hs_m': 3.0, 'tp_s': 9.0, 'heading_deg': 150.0, 'n_frequencies': 32,
       'spreading_exponent': 4.0, 'seed': 7, 'lever_arm_m': [-12.0, 6.0, 9.0]}


def _rx(a: float) -> np.ndarray:
    return np.array([[1.0, 0.0, 0.0], [0.0, math.cos(a), -math.sin(a)], [0.0, math.sin(a), math.cos(a)]])


def _ry(a: float) -> np.ndarray:
    return np.array([[math.cos(a), 0.0, math.sin(a)], [0.0, 1.0, 0.0], [-math.sin(a), 0.0, math.cos(a)]])


def _rz(a: float) -> np.ndarray:
    return np.array([[math.cos(a), -math.sin(a), 0.0], [math.sin(a), math.cos(a), 0.0], [0.0, 0.0, 1.0]])


def _reference_pose(src, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Support point position (seakeeping frame) and R = Rz Ry Rx at times t, from the six motions
    summed as complex exponentials (dof_series) -- independent of the compiled code."""
    motion = getattr(src, 'motion', src)
    q = motion.dof_series(t)
    r = np.array(motion.lever_arm_m)
    R = np.array([_rz(q[5, i]) @ _ry(q[4, i]) @ _rx(q[3, i]) for i in range(t.size)])
    return q[:3].T + R @ r, R


@pytest.mark.parametrize('spec', [WAVE, SEA], ids=['regular_wave', 'irregular_sea'])
def test_vessel_compiled_form_is_its_state_kinematics_and_sample(spec):
    src = build_support(spec, G)
    for t in np.linspace(0.0, 60.0, 23):
        st = src.state(float(t))
        got = _compiled_at(src, 0.0, 100.0, float(t))
        assert got == _flat(st) == _flat(src.kinematics(float(t)).support)
        sm = src.sample(float(t))
        assert sm.linear_accel_mps2 == st.linear_accel_mps2 and sm.angular_velocity_rps == st.angular_velocity_rps


@pytest.mark.parametrize('spec', [WAVE, SEA], ids=['regular_wave', 'irregular_sea'])
def test_vessel_six_motions_are_the_complex_exponential_sums(spec):
    src = build_support(spec, G)
    motion = getattr(src, 'motion', src)
    t = np.linspace(0.0, 100.0, 17)
    q_ref = motion.dof_series(t)
    for i, tq in enumerate(t):
        q, dq, ddq = motion.dof_motion(float(tq))
        np.testing.assert_allclose(q, q_ref[:, i], rtol=0, atol=1e-13)
        h = 1e-4  # q', q'' against central differences of the independent sum: O(h^2) ~ 1e-8
        qp, qm = motion.dof_series(np.array([tq + h, tq - h])).T
        np.testing.assert_allclose(dq, (qp - qm) / (2 * h), rtol=0, atol=1e-7)
        np.testing.assert_allclose(ddq, (qp - 2 * q_ref[:, i] + qm) / (h * h), rtol=0, atol=1e-5)


@pytest.mark.parametrize('spec', [WAVE, SEA], ids=['regular_wave', 'irregular_sea'])
def test_vessel_support_state_is_the_rigid_body_motion_by_finite_differences(spec):
    """w from R^T R', dw from the antisymmetric part of R^T R'' (= W^2 + dW), a0 = R^T p'' and
    gravity R^T (0, 0, -g), with R, p built from the Euler angles and the MRP's motion alone."""
    src = build_support(spec, G)
    h = 1e-4
    for tq in np.linspace(0.5, 50.0, 9):
        t = np.array([tq - h, tq, tq + h])
        p, R = _reference_pose(src, t)
        out = np.empty(STATE_SIZE)
        form = compiled_motion(src, 0.0, 100.0)
        support_state(form[0], form[1], float(tq), out)
        a0, w, dw, g = out[0:3], out[3:6], out[6:9], out[9:12]
        Rt = R[1].T
        W = Rt @ (R[2] - R[0]) / (2 * h)
        np.testing.assert_allclose(w, [W[2, 1], W[0, 2], W[1, 0]], rtol=0, atol=1e-7)
        A = Rt @ (R[2] - 2 * R[1] + R[0]) / (h * h)
        dW = 0.5 * (A - A.T)
        np.testing.assert_allclose(dw, [dW[2, 1], dW[0, 2], dW[1, 0]], rtol=0, atol=1e-5)
        np.testing.assert_allclose(a0, Rt @ (p[2] - 2 * p[1] + p[0]) / (h * h), rtol=0, atol=1e-5)
        np.testing.assert_allclose(g, Rt @ np.array([0.0, 0.0, -G]), rtol=0, atol=1e-13)


def test_single_harmonic_roll_at_a_lever_arm_is_the_closed_form():
    A, T, ph = math.radians(30.0), 8.0, 0.4
    r = np.array([-3.0, 7.0, 11.0])
    src = build_support({'profile': 'regular_wave', 'lever_arm_m': r.tolist(),
                         'roll': {'amplitude_deg': 30.0, 'period_s': T, 'phase_deg': math.degrees(ph)}}, G)
    om = 2.0 * math.pi / T
    for t in np.linspace(0.0, 16.0, 33):
        phi = A * math.cos(om * t + ph)
        dphi = -A * om * math.sin(om * t + ph)
        ddphi = -A * om * om * math.cos(om * t + ph)
        w, dw = np.array([dphi, 0.0, 0.0]), np.array([ddphi, 0.0, 0.0])
        a = np.cross(dw, r) + np.cross(w, np.cross(w, r))
        ref = [*a, *w, *dw, 0.0, -G * math.sin(phi), -G * math.cos(phi)]
        np.testing.assert_allclose(_compiled_at(src, 0.0, 20.0, float(t)), ref, rtol=1e-13, atol=1e-13)


def test_the_vessel_compiled_form_has_its_declared_layout():
    src = build_support(SEA, G)
    kind, params = compiled_motion(src, 0.0, 1.0)
    assert kind == MOTION_VESSEL and params.size == VESSEL_HEADER + (1 + VESSEL_COEFFS) * 32 and params[0] == 32
    assert params[1:4].tolist() == [-12.0, 6.0, 9.0] and params[4] == G
    np.testing.assert_array_equal(params[VESSEL_HEADER:VESSEL_HEADER + 32], src.realisation.omega_rps)
    assert params[5] == np.abs(src.realisation.omega_rps).max()


def test_the_harmonics_sines_and_cosines_are_libms_to_round_off():
    rng = np.random.default_rng(RNG_SEED + 3)
    quadrant_edges = np.arange(-40, 41) * (math.pi / 4.0)  # the reduction's boundaries
    w = np.concatenate([rng.uniform(0.05, 12.0, 200), [1.0] * quadrant_edges.size,
                        np.nextafter(np.ones(quadrant_edges.size), 2.0)])
    for t in [*rng.uniform(-5e4, 5e4, 40).tolist(), 0.0, 1.0, -1.0, 3600.0, 6.0e4]:
        tt = np.where(np.arange(w.size) < 200, t, 1.0)
        ww = w.copy()
        ww[200:] *= np.concatenate([quadrant_edges, quadrant_edges])
        c, s = np.empty(w.size), np.empty(w.size)
        sincos_scaled(ww * tt, 1.0, c, s)
        x = ww * tt
        assert np.abs(c - np.cos(x)).max() <= 4.5e-16 and np.abs(s - np.sin(x)).max() <= 4.5e-16


def test_vessel_far_beyond_the_fast_reduction_uses_libm():
    src = build_support(WAVE, G)
    motion = src
    t = 2.0 * SINCOS_FAST_LIMIT  # |omega t| above the limit for every harmonic
    q, _, _ = motion.dof_motion(t)
    np.testing.assert_allclose(q, motion.dof_series(np.array([t]))[:, 0], rtol=0, atol=1e-9)


def test_an_evaluated_state_is_an_ordinary_support_state():
    src = build_support(WAVE, G)
    st = src.state(3.0)
    twin = SupportState(st.linear_accel_mps2, st.angular_velocity_rps, st.angular_accel_rps2, st.gravity_mps2)
    assert st == twin and hash(st) == hash(twin) and repr(st) == repr(twin)
    assert all(type(c) is float for c in _flat(st))
    with pytest.raises(AttributeError):
        st.gravity_mps2 = (0.0, 0.0, 0.0)  # type: ignore[misc]


# ---------------------------------------------------------------------------------------------
# apparent acceleration

def test_apparent_accel_is_the_support_states_and_the_cross_product_formula():
    rng = np.random.default_rng(RNG_SEED + 2)
    out = np.empty(3)
    for i in range(300):
        s = rng.normal(size=12)
        if i % 3 == 0:
            s[3:9] = 0.0  # not rotating
        x, v = rng.normal(size=3), rng.normal(size=3)
        apparent_accel(s, x, v, out)
        st = SupportState(tuple(s[0:3]), tuple(s[3:6]), tuple(s[6:9]), tuple(s[9:12]))
        assert out.tolist() == list(st.apparent_accel_mps2(x.tolist(), v.tolist()))
        a0, w, dw, g = s[0:3], s[3:6], s[6:9], s[9:12]
        ref = g - a0 - np.cross(dw, x) - 2.0 * np.cross(w, v) - np.cross(w, np.cross(w, x))
        np.testing.assert_allclose(out, ref, rtol=1e-13, atol=1e-13)


# ---------------------------------------------------------------------------------------------
# compiled_motion: Python motions and malformed forms

def test_a_python_motion_has_no_compiled_form():
    assert compiled_motion(FunctionSupport(lambda t: (t, 0.0, 0.0)), 0.0, 1.0) is None

    class NoneForm:
        def compiled(self, t0_s, t1_s):
            return None

    assert compiled_motion(NoneForm(), 0.0, 1.0) is None
    assert compiled_motion(object(), 0.0, 1.0) is None


@pytest.mark.parametrize('form', [
    (99, np.zeros(25)),
    (MOTION_LINEAR, np.zeros(24)),
    (MOTION_LINEAR, np.zeros(25, dtype=np.float32)),
    (MOTION_LINEAR, np.zeros((25, 1))),
    (MOTION_LINEAR, np.zeros(50)[::2]),
    (MOTION_LINEAR, [0.0] * 25),
    (0.0, np.zeros(25)),
    (MOTION_VESSEL, np.array([1.0, 0.0, 0.0, 0.0, G, 1.0, *np.ones(36)])),  # one float short
    (MOTION_VESSEL, np.array([math.inf, 0.0, 0.0, 0.0, G, 1.0])),
    (MOTION_VESSEL, np.array([1.0, 0.0, 0.0, 0.0, G, 1.0, 2.0, *np.ones(36)])),  # |omega| above the header's max
    'linear',
])
def test_a_malformed_compiled_form_is_refused_with_a_config_error(form):
    class Bad:
        def compiled(self, t0_s, t1_s):
            return form

    with pytest.raises(ConfigError, match=r'Bad\.compiled'):
        compiled_motion(Bad(), 0.0, 1.0)


# ---------------------------------------------------------------------------------------------
# the same file as plain Python

@pytest.mark.skipif(not jit.ENABLED, reason='already running as plain Python (NUMBA_DISABLE_JIT=1)')
def test_this_file_passes_as_plain_python():
    env = dict(os.environ, NUMBA_DISABLE_JIT='1')
    r = subprocess.run([sys.executable, '-m', 'pytest', '-q', '-p', 'no:cacheprovider', '-x', __file__],
                       env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert ' passed' in r.stdout and 'skipped' in r.stdout  # this test itself skips there
