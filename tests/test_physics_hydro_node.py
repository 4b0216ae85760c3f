"""The load node's water force of physics/hydro.py (kernel_api.md section 2) on its own: the support
frame <-> seakeeping frame transforms of a vessel against an independent numpy computation (rotation
matrices and their derivatives from the Euler angles written out here), the equation of motion
(m I + A) a_rel = m f_app + strings + F against the same equation solved in the seakeeping frame, the
fixed support, the guards and the reading; compiled and plain (and the whole file once more under
NUMBA_DISABLE_JIT=1)."""

from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import pytest

from multistring_sim.errors import ConfigError
from multistring_sim.motion import water
from multistring_sim.motion.profiles import SineProfile
from multistring_sim.motion.vessel import HarmonicVesselMotion
from multistring_sim.physics import hydro, jit
from multistring_sim.physics.jit import plain
from multistring_sim.physics.kinematics import FixedSupport, apparent_accel, support_state

G = 9.81
LEVER = (-12.0, 7.0, 10.0)


def _both(name):
    fn = getattr(hydro, name)
    return [fn, plain(fn)]


def _vessel(seed: int = 3) -> HarmonicVesselMotion:
    rng = np.random.default_rng(seed)
    w = np.array([0.45, 0.8, 1.3])
    amp = np.array([0.6, 0.5, 0.7, 0.12, 0.08, 0.05])[:, None]
    coeff = amp * (rng.normal(size=(6, 3)) + 1j * rng.normal(size=(6, 3))) / 2.0
    return HarmonicVesselMotion(w, coeff, LEVER, G)


def _sea() -> water.Sea:
    return water.Sea(np.array([0.7, 0.9, 1.2]), np.array([0.5, 0.3, 0.2]), np.array([0.1, 1.9, 4.0]),
                     np.array([math.pi, 2.5, 3.6]), depth_m=40.0, swl_z_m=0.0)


def _box() -> water.LoadShape:
    return water.LoadShape('box', length_m=3.0, width_m=2.0, height_m=2.0)


# -- the independent frame: R = Rz(psi) Ry(theta) Rx(phi) and its first two time derivatives

def _rx(a):
    c, s = math.cos(a), math.sin(a)
    return (np.array([[1, 0, 0], [0, c, -s], [0, s, c]]), np.array([[0, 0, 0], [0, -s, -c], [0, c, -s]]),
            np.array([[0, 0, 0], [0, -c, s], [0, -s, -c]]))


def _ry(a):
    c, s = math.cos(a), math.sin(a)
    return (np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]), np.array([[-s, 0, c], [0, 0, 0], [-c, 0, -s]]),
            np.array([[-c, 0, -s], [0, 0, 0], [s, 0, -c]]))


def _rz(a):
    c, s = math.cos(a), math.sin(a)
    return (np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]), np.array([[-s, -c, 0], [c, -s, 0], [0, 0, 0]]),
            np.array([[-c, s, 0], [-s, -c, 0], [0, 0, 0]]))


def _reference_frame(motion: HarmonicVesselMotion, t: float):
    """(p, p', p'', R, R', R'') of the vessel at t from its complex amplitudes (numpy only)."""
    e = np.exp(1j * motion.omega_rps * t)
    w = motion.omega_rps
    q = np.real(motion.coeff @ e)
    qd = np.real(motion.coeff @ (1j * w * e))
    qdd = np.real(motion.coeff @ (-(w * w) * e))
    (X, Xd, Xdd), (Y, Yd, Ydd), (Z, Zd, Zdd) = _rx(q[3]), _ry(q[4]), _rz(q[5])
    f, th, ps = qd[3], qd[4], qd[5]
    R = Z @ Y @ X
    Rd = Zd @ Y @ X * ps + Z @ Yd @ X * th + Z @ Y @ Xd * f
    Rdd = (Zdd @ Y @ X * ps * ps + Z @ Ydd @ X * th * th + Z @ Y @ Xdd * f * f
           + 2.0 * (Zd @ Yd @ X * ps * th + Zd @ Y @ Xd * ps * f + Z @ Yd @ Xd * th * f)
           + Zd @ Y @ X * qdd[5] + Z @ Yd @ X * qdd[4] + Z @ Y @ Xd * qdd[3])
    return q[:3], qd[:3], qdd[:3], R, Rd, Rdd


STATES = [(t, np.array(x), np.array(v)) for t, x, v in (
    (0.0, (0.3, -0.2, -10.4), (0.1, 0.05, -0.4)),
    (3.7, (-0.5, 0.4, -12.7), (-0.3, 0.2, 0.6)),
    (11.2, (0.0, 0.0, -9.6), (0.0, 0.0, -1.2)),
    (27.9, (0.8, -0.6, -11.2), (0.4, -0.1, 0.1)))]


@pytest.mark.parametrize('variant', [0, 1], ids=['compiled', 'plain'])
@pytest.mark.parametrize('t, xs, vs', STATES)
def test_node_frame_is_the_vessel_frame_written_out_in_numpy(variant, t, xs, vs):
    motion = _vessel()
    kind, mp = motion.compiled(t, t)
    out = np.empty(hydro.NODE_FRAME_SIZE)
    _both('node_frame')[variant](kind, mp, t, xs, vs, out)
    p, pd, pdd, R, Rd, Rdd = _reference_frame(motion, t)
    rx = np.array(LEVER) + xs
    xe = p + R @ rx
    ve = pd + Rd @ rx + R @ vs
    a_frame = R.T @ (pdd + Rdd @ rx + 2.0 * Rd @ vs)  # R^T a_e = a_rel + a_frame
    assert np.allclose(out[0:3], xe, rtol=0, atol=1e-13 * 20)
    assert np.allclose(out[3:6], ve, rtol=0, atol=1e-13 * 10)
    assert np.allclose(out[6:15].reshape(3, 3), R, rtol=0, atol=1e-15 * 4)
    assert np.allclose(out[15:18], a_frame, rtol=0, atol=1e-13 * 10)


@pytest.mark.parametrize('variant', [0, 1], ids=['compiled', 'plain'])
@pytest.mark.parametrize('t, xs, vs', STATES)
def test_node_force_is_r_transpose_of_the_seakeeping_force_and_added_mass(variant, t, xs, vs):
    motion, sea, shape = _vessel(), _sea(), _box()
    nw = water.node_water(sea, shape, motion)
    kind, mp = motion.compiled(t, t)
    F, A = np.empty(3), np.empty(9)
    _both('node_force')[variant](nw.params, kind, mp, t, xs, vs, F, A)
    p, pd, pdd, R, Rd, Rdd = _reference_frame(motion, t)
    rx = np.array(LEVER) + xs
    xe, ve = p + R @ rx, pd + Rd @ rx + R @ vs
    ho, wat = np.empty(hydro.HYDRO_OUT_SIZE), np.empty(hydro.WATER_STATE_SIZE)
    plain(hydro.hydro_at)(shape.params, sea.params, t, xe, ve, wat, ho)
    assert ho[7] > 0.0 and ho[5] > 0.0  # (partly) submerged: a real added mass
    As = R.T @ np.diag(ho[3:6]) @ R
    a_frame = R.T @ (pdd + Rdd @ rx + 2.0 * Rd @ vs)
    Fs = R.T @ ho[0:3] - As @ a_frame
    scale_a = float(ho[5])
    scale_f = float(np.abs(ho[0:3]).max() + scale_a * np.abs(a_frame).max())
    assert np.allclose(A.reshape(3, 3), As, rtol=0, atol=1e-12 * scale_a)
    assert np.array_equal(A.reshape(3, 3), A.reshape(3, 3).T)
    assert np.allclose(F, Fs, rtol=0, atol=1e-12 * scale_f)


@pytest.mark.parametrize('variant', [0, 1], ids=['compiled', 'plain'])
@pytest.mark.parametrize('t, xs, vs', STATES)
def test_node_accel_solves_the_equation_of_motion_written_in_the_seakeeping_frame(variant, t, xs, vs):
    """(m I + A_e) a_e = m g_e + T_e + F_e (inertial frame, gravity on m only) against the node's
    (m I + A) a_rel = m f_app + T + F in the support frame."""
    motion, sea, shape = _vessel(), _sea(), _box()
    nw = water.node_water(sea, shape, motion)
    kind, mp = motion.compiled(t, t)
    m = 4000.0
    T_s = np.array([300.0, -900.0, 31000.0])
    s12, f_app = np.empty(12), np.empty(3)
    support_state(kind, mp, t, s12)
    apparent_accel(s12, xs, vs, f_app)
    a = np.empty(3)
    _both('node_accel')[variant](nw.params, kind, mp, t, xs, vs, m, f_app, T_s, a)
    p, pd, pdd, R, Rd, Rdd = _reference_frame(motion, t)
    rx = np.array(LEVER) + xs
    xe, ve = p + R @ rx, pd + Rd @ rx + R @ vs
    ho, wat = np.empty(hydro.HYDRO_OUT_SIZE), np.empty(hydro.WATER_STATE_SIZE)
    plain(hydro.hydro_at)(shape.params, sea.params, t, xe, ve, wat, ho)
    a_e = np.linalg.solve(m * np.eye(3) + np.diag(ho[3:6]), m * np.array([0.0, 0.0, -G]) + R @ T_s + ho[0:3])
    a_rel = R.T @ (a_e - pdd - Rdd @ rx - 2.0 * Rd @ vs)
    assert np.allclose(a, a_rel, rtol=0, atol=1e-11 * max(1.0, float(np.abs(a_e).max())))
    # the network's form: free acceleration + the inverse mass block times the strings' force
    acc, minv = np.empty(3), np.empty(9)
    _both('node_free')[variant](nw.params, kind, mp, t, xs, vs, m, f_app, acc, minv)
    assert np.allclose(acc + minv.reshape(3, 3) @ T_s, a_rel, rtol=0, atol=1e-11 * max(1.0, float(np.abs(a_e).max())))


@pytest.mark.parametrize('variant', [0, 1], ids=['compiled', 'plain'])
def test_mass_inverse_is_numpys_inverse(variant):
    rng = np.random.default_rng(5)
    for _ in range(20):
        Q = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        A = Q @ np.diag(rng.uniform(0.0, 3e4, 3)) @ Q.T
        A = 0.5 * (A + A.T)
        m = float(rng.uniform(10.0, 1e4))
        out = np.empty(9)
        _both('mass_inverse_3x3')[variant](m, A.ravel().copy(), out)
        ref = np.linalg.inv(m * np.eye(3) + A)
        assert np.allclose(out.reshape(3, 3), ref, rtol=0, atol=1e-14 * np.abs(ref).max())


@pytest.mark.parametrize('variant', [0, 1], ids=['compiled', 'plain'])
def test_fixed_support_is_the_seakeeping_frame_and_calm_water_gives_buoyancy(variant):
    """A fixed level support 5 m above still water, a 3 x 2 x 2 m box's bottom 1.5 m under it: the
    force is the buoyancy rho g a b h and the added mass the volume law's A33(inf) h / H."""
    shape = _box()
    nw = water.node_water_from_spec({'profile': 'fixed'}, {'mrp_above_swl_m': 5.0},
                                    {'kind': 'box', 'length_m': 3.0, 'width_m': 2.0, 'height_m': 2.0}, FixedSupport())
    kind, mp = FixedSupport().compiled(0.0, 1.0)
    xs, vs = np.array([0.2, -0.1, -5.5]), np.zeros(3)
    F, A = np.empty(3), np.empty(9)
    _both('node_force')[variant](nw.params, kind, mp, 0.0, xs, vs, F, A)
    h = 1.5
    assert F[0] == 0.0 and F[1] == 0.0
    assert F[2] == pytest.approx(1025.0 * G * 6.0 * h, rel=1e-15)
    assert A[8] == pytest.approx(shape.added_mass_inf_kg * h / 2.0, rel=1e-15)
    assert A[1] == A[2] == A[3] == A[5] == A[6] == A[7] == 0.0
    g = np.empty(2)
    _both('node_guards')[variant](nw.params, kind, mp, 0.0, xs, g)
    assert g[0] == pytest.approx(-1.5, abs=1e-15) and g[1] == pytest.approx(0.5, abs=1e-15)


@pytest.mark.parametrize('variant', [0, 1], ids=['compiled', 'plain'])
def test_a_support_whose_place_is_unknown_gives_nan_and_the_builder_refuses_it(variant):
    nw = water.node_water(water.regular_sea(0.5, 8.0), _box(), FixedSupport())
    sine = SineProfile(G, amplitude_mps2=(0.0, 0.0, 0.5), period_s=(2.0, 2.0, 2.0))
    kind, mp = sine.compiled(0.0, 1.0)
    F, A = np.empty(3), np.empty(9)
    _both('node_force')[variant](nw.params, kind, mp, 0.0, np.array([0.0, 0.0, -1.0]), np.zeros(3), F, A)
    assert np.all(np.isnan(F))
    with pytest.raises(ConfigError, match='support.profile'):
        water.node_water(water.regular_sea(0.5, 8.0), _box(), sine)
    with pytest.raises(ConfigError, match='gravity'):
        water.node_water(water.regular_sea(0.5, 8.0, gravity_mps2=9.80665), _box(), FixedSupport())


def test_node_water_from_spec_refuses_a_motion_that_is_not_the_seas():
    sup = {'profile': 'regular_wave', 'rao_table': 'davit_vessel', 'lever_arm_m': [-12.0, 7.0, 10.0],
           'wave': {'amplitude_m': 0.5, 'period_s': 8.0}}
    sea, own = water.sea_for_support(sup)
    nw = water.node_water_from_spec(sup, None, {'kind': 'sphere', 'radius_m': 1.0}, own)
    assert np.array_equal(nw.params[int(nw.params[2]):], sea.params)
    other = water.sea_for_support(dict(sup, wave={'amplitude_m': 0.6, 'period_s': 8.0}))[1]
    with pytest.raises(ConfigError, match='support'):
        water.node_water_from_spec(sup, None, {'kind': 'sphere', 'radius_m': 1.0}, other)


@pytest.mark.parametrize('variant', [0, 1], ids=['compiled', 'plain'])
@pytest.mark.parametrize('t, xs, vs', STATES)
def test_guards_and_reading_are_the_sea_at_the_node(variant, t, xs, vs):
    motion, sea = _vessel(), _sea()
    shape = water.LoadShape('vertical_cylinder', radius_m=1.0, height_m=2.0,
                            added_mass_table=((0.5, 800.0), (1.0, 2000.0), (2.0, 3000.0)))
    nw = water.node_water(sea, shape, motion)
    assert nw.guard_count == 5
    kind, mp = motion.compiled(t, t)
    p, _, _, R, _, _ = _reference_frame(motion, t)
    xe = p + R @ (np.array(LEVER) + xs)
    eta = sea.elevation_m(xe[0], xe[1], t)
    g = np.empty(nw.guard_count)
    _both('node_guards')[variant](nw.params, kind, mp, t, xs, g)
    bottom = xe[2] - 1.0
    assert g[0] == pytest.approx(bottom - eta, abs=1e-12)
    assert g[1] == pytest.approx(bottom + 2.0 - eta, abs=1e-12)
    assert np.allclose(g[2:], (eta - bottom) - np.array([0.5, 1.0, 2.0]), rtol=0, atol=1e-12)
    r = nw.reading(t, kind, mp, xs, vs) if variant == 0 else None
    out = np.empty(hydro.NODE_READING_SIZE)
    _both('node_reading')[variant](nw.params, kind, mp, t, xs, vs, out)
    if r is not None:
        assert r.submergence_m == out[1] and r.force_n == tuple(out[3:6])
    assert out[0] == pytest.approx(eta, abs=1e-12) and out[1] == pytest.approx(eta - bottom, abs=1e-12)
    # the surface point, taken back to the seakeeping frame, is on the surface above the load
    P = p + R @ (np.array(LEVER) + out[14:17])
    assert np.allclose(P, [xe[0], xe[1], eta], rtol=0, atol=1e-12)
    sl = sea.values(xe[0], xe[1], 0.0, t)[2:4]
    n_e = R @ out[17:20]
    assert np.allclose(n_e, np.array([-sl[0], -sl[1], 1.0]) / math.hypot(sl[0], sl[1], 1.0), rtol=0, atol=1e-14)


# ---------------------------------------------------------------------------------------------
# the same file as plain Python

@pytest.mark.skipif(not jit.ENABLED, reason='already running as plain Python (NUMBA_DISABLE_JIT=1)')
def test_this_file_passes_as_plain_python():
    env = dict(os.environ, NUMBA_DISABLE_JIT='1')
    r = subprocess.run([sys.executable, '-m', 'pytest', '-q', '-p', 'no:cacheprovider', '-x', __file__],
                       env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert ' passed' in r.stdout and 'skipped' in r.stdout
