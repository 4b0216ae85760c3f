"""The rigid-body load of physics/body.py: its spec and presets, its compiled functions against their
plain Python, and its Newton-Euler equations against closed forms computed here -- torque-free
rotation (axisymmetric precession, the asymmetric body's invariants and axis stability), a free body
seen from an accelerating rotating support, the point-load equivalence through the CoG, and the
snatch impulse through the effective mass.  Integration: scipy's DOP853 around body_rhs, rtol 1e-12."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp, tplquad
from scipy.spatial.transform import Rotation

from multistring_sim.errors import ConfigError
from multistring_sim.physics import body, forces, geometry, jit
from multistring_sim.physics.kinematics import SupportState
from multistring_sim.physics.lcp import solve_lcp_min_norm
from multistring_sim.physics.model import ElasticStrings, RigidStrings, Scenario

ROOT = Path(__file__).resolve().parents[1]
EPS = float(np.finfo(float).eps)
G = 9.81
RTOL = 1e-12


def _free_fun(spec: body.BodySpec, s12_of_t):
    """dy/dt of the body under no lifting-point force, for solve_ivp."""
    B, arms = spec.packed, spec.arms_m
    F = np.zeros((len(spec.lifting_points), 3))

    def fun(t, y):
        out = np.empty(body.N_BODY_STATE)
        body.body_rhs(B, arms, s12_of_t(t), y, F, out)
        return out
    return fun


def _quat(R) -> np.ndarray:
    """Scalar-first quaternion of a scipy Rotation."""
    x, y, z, w = R.as_quat()
    return np.array([w, x, y, z])


def _integrate(fun, y0, t_end, t_eval=None, **kw):
    sol = solve_ivp(fun, (0.0, t_end), y0, method='DOP853', rtol=RTOL, atol=1e-12, t_eval=t_eval,
                    dense_output=t_eval is None, **kw)
    assert sol.success, sol.message
    return sol


# ------------------------------------------------------------------------------ spec and presets

@pytest.mark.parametrize(('kwargs', 'key'), [
    ({'mass_kg': 0.0}, 'body.mass_kg'),
    ({'mass_kg': -1.0}, 'body.mass_kg'),
    ({'mass_kg': math.nan}, 'body.mass_kg'),
    ({'mass_kg': True}, 'body.mass_kg'),
    ({'inertia_kgm2': ((1, 0, 0), (0, 1, 0))}, 'body.inertia_kgm2'),
    ({'inertia_kgm2': ((1, 0.1, 0), (0, 1, 0), (0, 0, 1))}, 'body.inertia_kgm2'),        # not symmetric
    ({'inertia_kgm2': ((1, 0, 0), (0, -1, 0), (0, 0, 1))}, 'body.inertia_kgm2'),          # not positive
    ({'inertia_kgm2': ((1, 0, 0), (0, 1, 0), (0, 0, 2.5))}, 'body.inertia_kgm2'),         # 1 + 1 < 2.5
    ({'inertia_kgm2': ((1, 0, 0), (0, 1, 0), (0, 0, math.inf))}, 'body.inertia_kgm2'),
    ({'inertia_kgm2': 'diag'}, 'body.inertia_kgm2'),
    ({'cog_m': (0.0, 0.0)}, 'body.cog_m'),
    ({'cog_m': (0.0, math.nan, 0.0)}, 'body.cog_m'),
])
def test_bad_body_specs_name_key_and_value(kwargs, key):
    args = {'mass_kg': 10.0, 'inertia_kgm2': ((1, 0, 0), (0, 2, 0), (0, 0, 2.5))} | kwargs
    with pytest.raises(ConfigError) as err:
        body.BodySpec(**args)
    assert err.value.key == key
    assert err.value.value is (args[key.split('.')[1]])
    assert 'expected' in str(err.value)


def test_bad_lifting_points_and_presets_name_key_and_value():
    with pytest.raises(ConfigError) as err:
        body.box(1.0, 1.0, 1.0, 1.0, {'a': (0, 0, 0), 'b': (0, 0, math.inf)})
    assert err.value.key == 'body.lifting_points.b.position_m'
    with pytest.raises(ConfigError) as err:
        body.box(1.0, 1.0, 1.0, 1.0, [body.LiftingPoint('a', (0, 0, 0)), body.LiftingPoint('a', (1, 0, 0))])
    assert (err.value.key, err.value.value) == ('body.lifting_points[1].name', 'a')
    with pytest.raises(ConfigError) as err:
        body.LiftingPoint('', (0, 0, 0))
    assert err.value.key == 'body.lifting_points.name'
    with pytest.raises(ConfigError) as err:
        body.box(1.0, 0.0, 1.0, 1.0)
    assert (err.value.key, err.value.value) == ('body.box.width_m', 0.0)
    with pytest.raises(ConfigError) as err:
        body.cylinder(1.0, 1.0, 'w', 1.0)
    assert (err.value.key, err.value.value) == ('body.cylinder.axis', 'w')
    with pytest.raises(ConfigError) as err:
        body.cylinder(-1.0, 1.0, 'x', 1.0)
    assert err.value.key == 'body.cylinder.radius_m'
    with pytest.raises(ConfigError) as err:
        body.box(1.0, 1.0, 1.0, 1.0).point_index('nope')
    assert err.value.value == 'nope'
    with pytest.raises(ConfigError) as err:
        body.body_state((0, 0, 0), (0, 0, 0, 0))
    assert err.value.key == 'body.quaternion'
    with pytest.raises(ConfigError) as err:
        body.body_state((0, 0, 0), (1, 0, 0, 0), (0, math.nan, 0))
    assert err.value.key == 'body.velocity_mps' and 'm/s' in str(err.value)
    with pytest.raises(ConfigError) as err:
        body.body_state((0, 0, 0), (1, 0, 0, 0), (0, 0, 0), 'abc')
    assert err.value.key == 'body.angular_velocity_rps' and 'rad/s' in str(err.value)


def test_a_thin_plate_meets_the_triangle_inequality_with_equality():
    # a lamina in the x-y plane: I_zz = I_xx + I_yy exactly (perpendicular-axis theorem), admitted
    spec = body.BodySpec(2.0, ((1.0, 0.0, 0.0), (0.0, 3.0, 0.0), (0.0, 0.0, 4.0)))
    assert spec.principal_moments_kgm2 == (1.0, 3.0, 4.0)


def test_packed_body_holds_mass_inertia_and_its_inverse_and_the_lever_arms():
    I = ((2.0, 0.1, -0.2), (0.1, 3.0, 0.3), (-0.2, 0.3, 4.0))
    spec = body.BodySpec(7.0, I, (0.1, -0.2, 0.3), (body.LiftingPoint('a', (1.0, 1.0, 1.0)),))
    B = spec.packed
    assert B.shape == (body.BODY_SIZE,) and B[0] == 7.0
    assert np.array_equal(B[1:10].reshape(3, 3), np.array(I))
    assert np.allclose(B[10:19].reshape(3, 3) @ np.array(I), np.eye(3), rtol=0, atol=4 * EPS * 4)
    assert np.allclose(spec.arms_m, [[0.9, 1.2, 0.7]], rtol=0, atol=2 * EPS)
    assert not spec.packed.flags.writeable and not spec.arms_m.flags.writeable


def _quadrature_inertia(inside_z, x_lim, y_lim, density):
    """The inertia tensor about the origin of a solid {x in x_lim, y in y_lim(x), z in inside_z(x, y)}
    by scipy's tplquad (every component, products included)."""
    comps = {
        (0, 0): lambda z, y, x: y * y + z * z, (1, 1): lambda z, y, x: x * x + z * z,
        (2, 2): lambda z, y, x: x * x + y * y, (0, 1): lambda z, y, x: -x * y,
        (0, 2): lambda z, y, x: -x * z, (1, 2): lambda z, y, x: -y * z}
    out = np.zeros((3, 3))
    for (i, j), f in comps.items():
        v, _ = tplquad(f, x_lim[0], x_lim[1], lambda x: y_lim(x)[0], lambda x: y_lim(x)[1],
                       lambda x, y: inside_z(x, y)[0], lambda x, y: inside_z(x, y)[1], epsabs=1e-13, epsrel=1e-12)
        out[i, j] = out[j, i] = density * v
    return out


def test_box_inertia_is_the_quadrature_of_its_volume():
    a, b, c, m = 2.0, 0.8, 0.5, 120.0
    spec = body.box(a, b, c, m)
    Iq = _quadrature_inertia(lambda x, y: (-c / 2, c / 2), (-a / 2, a / 2), lambda x: (-b / 2, b / 2), m / (a * b * c))
    assert np.allclose(np.array(spec.inertia_kgm2), Iq, rtol=1e-10, atol=1e-10 * np.abs(Iq).max())
    assert spec.shape == body.BoxShape(a, b, c) and spec.cog_m == (0.0, 0.0, 0.0)


@pytest.mark.parametrize('axis', ['x', 'y', 'z'])
def test_cylinder_inertia_is_the_quadrature_of_its_volume(axis):
    r, length, m = 0.4, 1.5, 80.0
    spec = body.cylinder(r, length, axis, m)
    rho = m / (math.pi * r * r * length)
    # integrate in the cylinder's own frame (axis along x), then permute the axes to 'axis'
    def disc(x, y):
        half = math.sqrt(max(r * r - y * y, 0.0))
        return (-half, half)
    Iq = _quadrature_inertia(disc, (-length / 2, length / 2), lambda x: (-r, r), rho)
    perm = {'x': [0, 1, 2], 'y': [1, 0, 2], 'z': [2, 1, 0]}[axis]
    P = np.eye(3)[perm]
    Iq = P.T @ Iq @ P
    assert np.allclose(np.array(spec.inertia_kgm2), Iq, rtol=1e-9, atol=1e-9 * np.abs(Iq).max())


# ------------------------------------------------------------------------------ compiled = plain

finite = st.floats(-2.0, 2.0, allow_nan=False)


@settings(max_examples=40, deadline=None)
@given(q=st.tuples(finite, finite, finite, finite).filter(lambda q: sum(c * c for c in q) > 0.1),
       xv=st.lists(finite, min_size=9, max_size=9), s=st.lists(finite, min_size=12, max_size=12),
       f=st.lists(finite, min_size=9, max_size=9))
def test_compiled_and_plain_body_functions_agree(q, xv, s, f):
    spec = body.BodySpec(3.0, ((2.0, 0.1, -0.2), (0.1, 3.0, 0.3), (-0.2, 0.3, 4.0)), (0.1, 0.0, -0.1),
                         (body.LiftingPoint('a', (1.0, 0.5, 0.3)), body.LiftingPoint('b', (-1.0, 0.2, 0.4)),
                          body.LiftingPoint('c', (0.0, -0.7, 0.5))))
    B, arms = spec.packed, spec.arms_m
    y = np.array([*xv[0:3], 0.0, 0.0, -3.0, *q, *xv[3:6]])
    y[3:6] = xv[6:9]
    s12 = np.array(s)
    F = np.array(f).reshape(3, 3)
    anchors = np.array([[1.5, 0.5, 3.0], [-1.5, 0.2, 3.0], [0.0, -1.0, 3.0]])
    pts = np.array([0, 1, 2], dtype=np.int64)
    S_el, law_el = forces.Strings(('a', 'b', 'c'), tuple(map(tuple, anchors)), (0.5, 0.5, 0.5), 3.0, G, True,
                                  (1e4, 2e4, 3e4), (10.0, 20.0, 30.0)).packed  # short: stretched, pulling
    res = []
    for fn in (lambda name: getattr(body, name), lambda name: body.plain_fns[name]):
        dy = np.empty(13)
        fn('body_rhs')(B, arms, s12, y, F, dy)
        P, V = np.empty((3, 3)), np.empty((3, 3))
        fn('lifting_points')(arms, y, P, V)
        acc = np.empty(3)
        fn('point_accel')(arms, 2, y, dy, acc)
        N, C, Gm, dist, b = np.empty((3, 3)), np.empty((3, 3)), np.empty((3, 3)), np.empty(3), np.empty(3)
        fn('anchored_strings')(B, arms, y, dy, anchors, pts, 3, N, dist, C, Gm, b)
        yj = y.copy()
        fn('apply_string_impulses')(B, arms, yj, pts, N, np.array([1.0, 2.0, 0.5]), 3)
        d2 = dy.copy()
        fn('add_point_force')(B, arms, y, 1, 3.0, -1.0, 2.0, d2)
        L = np.empty(3)
        fn('angular_momentum')(B, s12, y, L)
        FL = np.empty((3, 3))
        fn('anchored_law_forces')(arms, y, S_el, law_el, pts, FL)
        res.append(np.concatenate([dy, P.ravel(), V.ravel(), acc, N.ravel(), dist, Gm.ravel(), b, yj, d2, L,
                                   [fn('kinetic_energy')(B, y)], FL.ravel()]))
    scale = np.maximum(1.0, np.abs(res[1]))
    assert np.all(np.abs(res[0] - res[1]) <= 8 * EPS * scale)


def test_rotation_is_scipys_and_homogeneous_in_q():
    R = Rotation.from_rotvec([0.3, -1.1, 0.7])
    q = _quat(R)
    assert np.allclose(body.rotation_matrix(q), R.as_matrix(), rtol=0, atol=4 * EPS)
    assert np.allclose(body.rotation_matrix(3.7 * q), R.as_matrix(), rtol=0, atol=8 * EPS)
    y = body.body_state((0, 0, 0), 2.0 * q)
    assert body.renormalise(y) == pytest.approx(1.0, abs=4 * EPS)


def test_the_derivative_does_not_see_the_quaternions_norm():
    # the invariance that makes step-end projection exact: (x, v, s q, w) -> (v, a, s dq, dw)
    spec = body.box(1.0, 0.6, 0.4, 50.0, {'a': (0.5, 0.3, 0.2)})
    s = body.support_row(SupportState((0.1, 0.2, 0.3), (0.05, -0.1, 0.2), (0.01, 0.02, -0.03), (0.3, -0.2, -9.7)))
    y = body.body_state((0.1, 0.2, -1.0), _quat(Rotation.from_rotvec([0.2, 0.4, -0.3])), (0.3, 0.1, 0.0),
                        (0.5, -0.2, 0.8))
    F = np.array([[10.0, -20.0, 300.0]])
    d1, d2 = np.empty(13), np.empty(13)
    body.body_rhs(spec.packed, spec.arms_m, s, y, F, d1)
    y2 = y.copy()
    y2[6:10] *= 1.0 + 1e-6
    body.body_rhs(spec.packed, spec.arms_m, s, y2, F, d2)
    assert np.allclose(d2[6:10], d1[6:10] * (1.0 + 1e-6), rtol=4 * EPS, atol=0)
    assert np.allclose(np.delete(d2, range(6, 10)), np.delete(d1, range(6, 10)), rtol=64 * EPS, atol=64 * EPS)


def test_the_quaternion_rate_is_the_body_frame_angular_velocity():
    # dR/dt = R [omega]x with R(q(t)): by central differences of R along dq/dt from body_rhs, and
    # [dR/dt R^T] = [R omega]x, the support-axes rate that mass/twist carries
    spec = body.box(1.0, 0.5, 0.3, 10.0)
    y = body.body_state((0, 0, 0), _quat(Rotation.from_rotvec([0.4, -0.9, 0.2])), (0, 0, 0), (0.7, -0.3, 1.1))
    dy = body.derivative(spec, SupportState(), y)
    h = 1e-6
    dR = (body.rotation_matrix(y[6:10] + h * dy[6:10]) - body.rotation_matrix(y[6:10] - h * dy[6:10])) / (2 * h)
    R = body.rotation_matrix(y[6:10])
    W = R.T @ dR
    assert np.allclose([W[2, 1], W[0, 2], W[1, 0]], y[10:13], rtol=0, atol=1e-9)
    assert np.allclose(W + W.T, 0, atol=1e-9)
    Ws = dR @ R.T
    assert np.allclose([Ws[2, 1], Ws[0, 2], Ws[1, 0]], body.angular_velocity_support_rps(y), rtol=0, atol=1e-9)
    x, yy, z, w = body.ros_quaternion(2.0 * y)
    assert np.allclose([w, x, yy, z], y[6:10], atol=2 * EPS)


@pytest.mark.parametrize('rpy', [(0.1, -0.2, 0.3), (-0.7, 0.4, 2.9), (0.0, 1.2, 0.0), (3.0, -1.4, -2.0)])
def test_attitude_change_is_the_roll_pitch_yaw_of_the_rotation_from_rest(rpy):
    rest = Rotation.from_rotvec([0.2, -0.5, 1.0])
    change = Rotation.from_euler('ZYX', rpy[::-1])   # R = Rz(yaw) Ry(pitch) Rx(roll)
    q = _quat(rest * change)
    assert body.attitude_change_rpy(_quat(rest), q) == pytest.approx(rpy, abs=1e-13)
    # the tilt: the angle between the body's z axis now and at rest
    z_now, z_rest = (rest * change).apply([0, 0, 1]), rest.apply([0, 0, 1])
    exact = math.atan2(np.linalg.norm(np.cross(z_rest, z_now)), z_now @ z_rest)
    assert body.tilt_rad(_quat(rest), q) == pytest.approx(exact, rel=1e-13, abs=1e-15)
    assert body.tilt_rad(_quat(rest), _quat(rest * Rotation.from_rotvec([0, 0, 2.0]))) == pytest.approx(0, abs=1e-15)


@pytest.mark.parametrize('angle', [1e-12, 1e-9, 1e-6, 1e-3, 1.0, math.pi - 1e-7, math.pi - 1e-12])
def test_tilt_is_exact_to_rounding_at_small_angles_and_near_upside_down(angle):
    """The tilt of a turn by ``angle`` about a horizontal axis (and any yaw after it) is ``angle`` to the
    rounding of the attitudes' matrices (a few 1e-16 rad, scipy's composition of the turn included): atan2 of
    the z axis's sine and cosine, not acos of its cosine, which resolves only ~1.5e-8 rad near 0 and pi (a
    test comparing two equal attitudes saw 1.49e-8 on one machine's rounding)."""
    rest = Rotation.from_rotvec([0.2, -0.5, 1.0])
    turn = Rotation.from_rotvec(angle * np.array([0.6, 0.8, 0.0])) * Rotation.from_rotvec([0, 0, 0.7])
    tilt = body.tilt_rad(_quat(rest), _quat(rest * turn))
    assert abs(tilt - angle) <= 1e-14


# ------------------------------------------------------------------------------ work and energy

@settings(max_examples=40, deadline=None)
@given(q=st.tuples(finite, finite, finite, finite).filter(lambda q: sum(c * c for c in q) > 0.1),
       w=st.tuples(finite, finite, finite), v=st.tuples(finite, finite, finite),
       f=st.lists(st.floats(-500, 500), min_size=9, max_size=9))
def test_the_kinetic_energy_changes_by_the_power_of_the_forces(q, w, v, f):
    # fixed support: d/dt (m |v|^2/2 + omega . I omega/2) = sum_k F_k . pdot_k + m g . v  (the gyroscopic
    # term does no work, the torques' power is omega . tau), for any state and forces
    spec = body.BodySpec(6.0, ((2.0, 0.3, -0.1), (0.3, 1.5, 0.2), (-0.1, 0.2, 2.4)), (0.1, -0.1, 0.05),
                         (body.LiftingPoint('a', (1.0, 0.2, 0.5)), body.LiftingPoint('b', (-0.6, 0.4, 0.5)),
                          body.LiftingPoint('c', (0.0, -0.8, -0.3))))
    y = body.body_state((0.3, -0.2, -1.0), q, v, w)
    F = np.array(f).reshape(3, 3)
    s12 = body.support_row(SupportState())
    dy = np.empty(13)
    body.body_rhs(spec.packed, spec.arms_m, s12, y, F, dy)
    I = np.array(spec.inertia_kgm2)
    power_kinetic = spec.mass_kg * y[3:6] @ dy[3:6] + y[10:13] @ I @ dy[10:13]
    P, V = np.empty((3, 3)), np.empty((3, 3))
    body.lifting_points(spec.arms_m, y, P, V)
    power = sum(F[k] @ V[k] for k in range(3)) + spec.mass_kg * s12[9:12] @ y[3:6]
    scale = spec.mass_kg * G * np.abs(y[3:6]).sum() + np.abs(F).sum() * (1 + np.abs(V).sum()) + 1.0
    assert power_kinetic == pytest.approx(power, abs=1e-13 * scale)


def test_energy_is_conserved_on_undamped_elastic_slings():
    # A box tumbling and swinging on three undamped springs from fixed anchors to three lifting points:
    # kinetic + gravity + spring energy constant to the integrator's tolerance over 20 s.
    spec = body.box(1.0, 0.6, 0.4, 30.0, {'a': (0.5, 0.3, 0.2), 'b': (-0.5, 0.3, 0.2), 'c': (0.0, -0.3, 0.2)})
    anchors = np.array([[0.6, 0.4, 1.5], [-0.4, 0.5, 1.6], [0.1, -0.6, 1.4]])
    k_n, L0 = 4.0e4, 1.2
    s12 = body.support_row(SupportState())
    B, arms = spec.packed, spec.arms_m
    P, V = np.empty((3, 3)), np.empty((3, 3))

    def springs(y):
        body.lifting_points(arms, y, P, V)
        d_ = P - anchors
        r = np.linalg.norm(d_, axis=1)
        return -(k_n * (r - L0) / r)[:, None] * d_, r  # two-sided springs: smooth, exactly conservative

    def fun(t, y):
        F, _ = springs(y)
        out = np.empty(13)
        body.body_rhs(B, arms, s12, y, F, out)
        return out

    def energy(y):
        _, r = springs(y)
        return body.kinetic_energy(B, y) + spec.mass_kg * G * y[2] + 0.5 * k_n * np.sum((r - L0) ** 2)

    y0 = body.body_state((0.05, -0.02, -0.1), _quat(Rotation.from_rotvec([0.2, -0.1, 0.3])), (0.3, -0.2, 0.1),
                         (1.0, -0.5, 0.8))
    sol = _integrate(fun, y0, 20.0, t_eval=np.linspace(0.0, 20.0, 201))
    E0 = energy(y0)
    scale = spec.mass_kg * G * 1.0 + abs(E0)
    # rtol 1e-12 over ~4000 steps (the springs' 36 rad/s): 4e-11 measured
    assert max(abs(energy(y) - E0) for y in sol.y.T) <= 2e-10 * scale
    assert np.ptp([np.linalg.norm(y[6:10]) for y in sol.y.T]) < 1e-10  # (no projection in solve_ivp)


def test_a_box_with_its_cog_offset_rests_tilted_under_the_hook_of_four_elastic_slings():
    # Four elastic slings from one hook point to the corners of a box whose CoG is off the corners' centre.
    # Independent statics (scipy's least_squares on the 6 balance equations, scipy's Rotation): the CoG rests
    # exactly below the hook (every sling force passes through it), the box tilted; the body's equations hold
    # still there (derivative zero to round-off), and the damped motion from a level start ends there.
    from scipy.optimize import least_squares

    m, EA, L = 500.0, 1.0e6, 2.8
    cog = np.array([0.3, -0.1, -0.05])
    corners = {f'c{k}': (sx * 1.0, sy * 0.6, 0.4) for k, (sx, sy) in enumerate(((1, -1), (-1, -1), (-1, 1), (1, 1)))}
    base = body.box(2.0, 1.2, 0.8, m)
    spec = body.BodySpec(m, base.inertia_kgm2, tuple(cog), tuple(body.LiftingPoint(n, p) for n, p in corners.items()))
    hook = np.array([0.0, 0.0, 3.0])
    k = EA / L
    c = 2 * 0.1 * math.sqrt(k * m)
    S, law = forces.Strings(tuple(corners), (tuple(hook),) * 4, (L,) * 4, m, G, True, (k,) * 4, (c,) * 4).packed
    pts = np.arange(4, dtype=np.int64)
    arms = np.array(list(corners.values())) - cog
    g = np.array([0.0, 0.0, -G])

    def balance(z):
        x, R = z[0:3], Rotation.from_rotvec(z[3:6]).as_matrix()
        P = x + arms @ R.T
        d_ = P - hook
        r = np.linalg.norm(d_, axis=1)
        F = -(k * (r - L) / r)[:, None] * d_
        return np.concatenate([F.sum(axis=0) + m * g, np.cross(P - x, F).sum(axis=0) / L]), k * (r - L)

    eq = least_squares(lambda z: balance(z)[0], np.array([0.3, -0.1, 0.0, 0.0, 0.0, 0.0]), xtol=1e-15, ftol=1e-15,
                       gtol=1e-15)
    x_eq, tensions = eq.x[0:3], balance(eq.x)[1]
    assert np.abs(balance(eq.x)[0]).max() < 1e-9 * m * G
    assert np.allclose(x_eq[0:2], hook[0:2], rtol=0, atol=1e-12)   # the CoG under the hook
    assert tensions.sum() > m * G and np.all(tensions > 0)
    q_eq = _quat(Rotation.from_rotvec(eq.x[3:6]))
    assert body.tilt_rad((1, 0, 0, 0), q_eq) > math.radians(5.0)  # visibly tilted
    # the equations at that state: at rest, and the slings' tensions those of the statics
    y_eq = body.body_state(x_eq, q_eq)
    F = np.empty((4, 3))
    body.anchored_law_forces(spec.arms_m, y_eq, S, law, pts, F)
    assert np.allclose(np.linalg.norm(F, axis=1), tensions, rtol=1e-10)
    dy = np.empty(13)
    s12 = body.support_row(SupportState())
    body.body_rhs(spec.packed, spec.arms_m, s12, y_eq, F, dy)
    assert np.abs(dy[3:6]).max() < 1e-9 * G and np.abs(dy[10:13]).max() < 1e-9

    # the damped motion from a level start (slings just taut; a drag on v and omega for the test) ends there,
    # up to a turn about the vertical through the hook (a neutral direction: every sling force passes through
    # the hook): the same CoG, tilt from level and tensions
    def fun(t, y):
        Fk = np.empty((4, 3))
        body.anchored_law_forces(spec.arms_m, y, S, law, pts, Fk)
        out = np.empty(13)
        body.body_rhs(spec.packed, spec.arms_m, s12, y, Fk, out)
        out[3:6] -= 2.0 * y[3:6]
        out[10:13] -= 2.0 * y[10:13]
        return out

    zb = 3.0 - 0.4 - math.sqrt((1.001 * L) ** 2 - 1.36)
    sol = _integrate(fun, body.body_state(cog + np.array([0.0, 0.0, zb])), 40.0, t_eval=[40.0])
    y_end = sol.y[:, -1]
    assert np.allclose(y_end[0:3], x_eq, rtol=0, atol=1e-9)
    level = (1.0, 0.0, 0.0, 0.0)
    assert body.tilt_rad(level, y_end[6:10]) == pytest.approx(body.tilt_rad(level, q_eq), rel=1e-8)
    body.anchored_law_forces(spec.arms_m, y_end, S, law, pts, F)
    assert np.allclose(np.linalg.norm(F, axis=1), tensions, rtol=1e-8)


# ------------------------------------------------------------------------------ torque-free rotation

def test_torque_free_axisymmetric_body_precesses_at_l_over_a_and_keeps_l():
    # Closed form (Landau & Lifshitz, Mechanics, sec. 33): with A = I1 = I2, C = I3, the attitude is
    # R(t) = Rot(L^, |L| t / A) R0 Rot(e3, Omega3 (A - C) / A t), L = R0 I Omega0 fixed; in the body
    # frame (Omega1 + i Omega2) turns at lambda = (C - A) Omega3 / A.  Free flight: the CoG's parabola.
    spec = body.cylinder(0.5, 2.0, 'z', 10.0)
    A, _, C = np.diag(np.array(spec.inertia_kgm2))
    R0 = Rotation.from_rotvec([0.4, -0.2, 0.9])
    W0 = np.array([0.3, 0.1, 2.0])
    x0, v0 = np.array([0.0, 0.0, -5.0]), np.array([1.0, -0.5, 2.0])
    y0 = body.body_state(x0, _quat(R0), v0, W0)
    s12 = body.support_row(SupportState())
    t = np.linspace(0.0, 20.0, 201)
    sol = _integrate(_free_fun(spec, lambda _t: s12), y0, 20.0, t_eval=t)
    L0 = R0.as_matrix() @ (np.array(spec.inertia_kgm2) @ W0)
    Lhat = L0 / np.linalg.norm(L0)
    phi_dot = np.linalg.norm(L0) / A
    psi_dot = W0[2] * (A - C) / A
    lam = (C - A) * W0[2] / A
    for k, tk in enumerate(t):
        y = sol.y[:, k]
        R = body.rotation_matrix(y[6:10])
        R_exact = (Rotation.from_rotvec(Lhat * phi_dot * tk) * R0 * Rotation.from_rotvec([0, 0, psi_dot * tk]))
        assert np.allclose(R, R_exact.as_matrix(), rtol=0, atol=2e-10)
        L = np.empty(3)
        body.angular_momentum(spec.packed, s12, y, L)
        assert np.allclose(L, L0, rtol=0, atol=1e-10 * np.linalg.norm(L0))
        w12 = (W0[0] + 1j * W0[1]) * np.exp(1j * lam * tk)
        assert abs(y[10] + 1j * y[11] - w12) < 1e-10 and abs(y[12] - W0[2]) < 1e-12
        assert np.allclose(y[0:3], x0 + v0 * tk + 0.5 * np.array([0, 0, -G]) * tk * tk, rtol=0, atol=1e-9)
    # the precession rate itself: the symmetry axis' azimuth about L advances at |L| / A
    e1 = np.cross(Lhat, [1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(Lhat, e1)
    az = [math.atan2(body.rotation_matrix(sol.y[6:10, k])[:, 2] @ e2, body.rotation_matrix(sol.y[6:10, k])[:, 2] @ e1)
          for k in range(len(t))]
    rate = np.polyfit(t, np.unwrap(az), 1)[0]
    assert rate == pytest.approx(phi_dot, rel=1e-10)


ASYM = ((1.0, 0.0, 0.0), (0.0, 2.0, 0.0), (0.0, 0.0, 2.5))


def test_torque_free_asymmetric_body_keeps_energy_and_angular_momentum():
    spec = body.BodySpec(4.0, ASYM)
    R0 = Rotation.from_rotvec([0.1, 0.7, -0.4])
    W0 = np.array([1.1, -0.7, 0.9])
    s12 = body.support_row(SupportState((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)))
    sol = _integrate(_free_fun(spec, lambda _t: s12), body.body_state((0, 0, 0), _quat(R0), (0, 0, 0), W0), 100.0,
                     t_eval=np.linspace(0.0, 100.0, 1001))
    I = np.diag(np.array(ASYM))
    E0 = 0.5 * W0 @ (I * W0)
    L0 = R0.as_matrix() @ (I * W0)
    for y in sol.y.T:
        E = body.kinetic_energy(spec.packed, y)
        L = np.empty(3)
        body.angular_momentum(spec.packed, s12, y, L)
        # the integrator's tolerance, accumulated over ~100 steps per unit time for 100 s
        assert abs(E - E0) <= 1e-9 * E0
        assert abs(np.linalg.norm(L) - np.linalg.norm(L0)) <= 1e-9 * np.linalg.norm(L0)
        assert np.allclose(L, L0, rtol=0, atol=1e-9 * np.linalg.norm(L0))


def test_rotation_about_the_intermediate_axis_grows_at_the_linearised_rate_and_flips():
    # Euler's equations linearised about W = (0, W2, 0): W1'' = lam^2 W1, lam = W2 sqrt((I2 - I1)(I3 - I2) / (I1 I3));
    # from W1 = eps, W3 = 0: W1 = eps cosh(lam t), W3 = (I1 - I2) W2 eps sinh(lam t) / (I3 lam).
    spec = body.BodySpec(4.0, ASYM)
    I1, I2, I3 = 1.0, 2.0, 2.5
    W2, eps = 1.0, 1e-9
    lam = W2 * math.sqrt((I2 - I1) * (I3 - I2) / (I1 * I3))
    s12 = np.zeros(12)
    t_lin = math.log(1e-4 / eps) / lam  # still linear: perturbation <= 1e-4, nonlinear terms ~1e-8 of it
    t = np.linspace(0.0, t_lin, 50)
    sol = _integrate(_free_fun(spec, lambda _t: s12), body.body_state((0, 0, 0), (1, 0, 0, 0), (0, 0, 0),
                                                                       (eps, W2, 0.0)), t_lin, t_eval=t)
    W1 = eps * np.cosh(lam * t)
    W3 = (I1 - I2) * W2 * eps * np.sinh(lam * t) / (I3 * lam)
    assert np.allclose(sol.y[10], W1, rtol=1e-6, atol=0)
    assert np.allclose(sol.y[12], W3, rtol=1e-6, atol=1e-6 * eps)
    # and beyond: the spin about the intermediate axis turns over (the tennis-racket flip)
    t_flip = 2.0 * math.log(4.0 / eps) / lam
    sol = _integrate(_free_fun(spec, lambda _t: s12), body.body_state((0, 0, 0), (1, 0, 0, 0), (0, 0, 0),
                                                                       (eps, W2, 0.0)), t_flip)
    assert sol.y[11].min() < -0.99 * W2


@pytest.mark.parametrize('axis', [0, 2])
def test_rotation_about_the_extreme_axes_is_stable_at_the_linearised_frequency(axis):
    # about the smallest / largest axis a: W_b'' = -nu^2 W_b, nu = Wa sqrt((Ia - Ib)(Ia - Ic) / (Ib Ic)) (real):
    # the perturbation stays bounded (its linear closed form) for 200 s.
    spec = body.BodySpec(4.0, ASYM)
    I = [1.0, 2.0, 2.5]
    a, b, c = axis, 1, 2 - axis
    Wa, eps = 1.5, 1e-7
    nu = Wa * math.sqrt((I[a] - I[b]) * (I[a] - I[c]) / (I[b] * I[c]))
    W0 = np.zeros(3)
    W0[a], W0[b], W0[c] = Wa, eps, eps
    t = np.linspace(0.0, 200.0, 2001)
    sol = _integrate(_free_fun(spec, lambda _t: np.zeros(12)), body.body_state((0, 0, 0), (1, 0, 0, 0), (0, 0, 0), W0),
                     200.0, t_eval=t)
    # W_b' = (I_c - I_a) / I_b Wa W_c (sign by the cyclic order of (a, b, c))
    sign = 1.0 if (a, b, c) == (0, 1, 2) else -1.0
    Wb = eps * np.cos(nu * t) + sign * (I[c] - I[a]) / I[b] * Wa * eps / nu * np.sin(nu * t)
    assert np.allclose(sol.y[10 + b], Wb, rtol=0, atol=1e-4 * eps)
    assert np.max(np.hypot(sol.y[10 + b], sol.y[10 + c])) < 10 * eps


# ------------------------------------------------------------------------------ a moving support

def _frame(t):
    """An accelerating, rotating support: w(t), dw(t) (own axes), a0(t) (own axes)."""
    w = np.array([0.2 * math.sin(t), 0.1, 0.3 + 0.05 * t])
    dw = np.array([0.2 * math.cos(t), 0.0, 0.05])
    a0 = np.array([0.4 * math.cos(2 * t), -0.3, 0.2 * math.sin(t)])
    return w, dw, a0


def test_a_free_body_seen_from_a_moving_rotating_support_is_inertially_free():
    # Support frame kinematics integrated alongside (its origin O and attitude Qs in an inertial frame);
    # the body in the frame under the frame's a0, w, dw and gravity R_s^T g must be, seen inertially,
    # a CoG on the parabola X0 + V0 t + g t^2 / 2 and a constant angular momentum R_s R I W.
    spec = body.box(1.2, 0.7, 0.3, 30.0)
    g_in = np.array([0.0, 0.0, -G])

    def fun(t, Y):
        y, O_dot, qs = Y[:13], Y[16:19], Y[19:23]
        Rs = body.rotation_matrix(qs)
        w, dw, a0 = _frame(t)
        s12 = np.concatenate([a0, w, dw, Rs.T @ g_in])
        out = np.empty(23)
        body.body_rhs(spec.packed, spec.arms_m, s12, y, np.zeros((0, 3)), out[:13])
        out[13:16] = O_dot
        out[16:19] = Rs @ a0
        q0, q1, q2, q3 = qs
        out[19] = -0.5 * (q1 * w[0] + q2 * w[1] + q3 * w[2])
        out[20:23] = 0.5 * (q0 * w + np.cross(qs[1:], w))
        return out

    Rs0 = Rotation.from_rotvec([0.1, 0.2, 0.3])
    x0, v0, W0 = np.array([1.0, -0.5, -2.0]), np.array([0.2, 0.1, 0.3]), np.array([0.4, -1.0, 0.6])
    y0 = body.body_state(x0, _quat(Rotation.from_rotvec([0.5, 0.0, -0.2])), v0, W0)
    O0, Od0 = np.array([3.0, 0.0, 1.0]), np.array([0.5, 0.5, 0.0])
    Y0 = np.concatenate([y0, O0, Od0, _quat(Rs0)])
    t = np.linspace(0.0, 10.0, 101)
    sol = _integrate(fun, Y0, 10.0, t_eval=t)
    w0 = _frame(0.0)[0]
    X0 = O0 + Rs0.as_matrix() @ x0
    V0 = Od0 + Rs0.as_matrix() @ (v0 + np.cross(w0, x0))
    s0 = np.concatenate([np.zeros(3), w0, np.zeros(6)])
    L = np.empty(3)
    body.angular_momentum(spec.packed, s0, y0, L)
    L0 = Rs0.as_matrix() @ L
    for k, tk in enumerate(t):
        Y = sol.y[:, k]
        Rs = body.rotation_matrix(Y[19:23])
        X = Y[13:16] + Rs @ Y[0:3]
        assert np.allclose(X, X0 + V0 * tk + 0.5 * g_in * tk * tk, rtol=0, atol=1e-9)
        s = np.concatenate([np.zeros(3), _frame(tk)[0], np.zeros(6)])
        body.angular_momentum(spec.packed, s, Y[:13], L)
        assert np.allclose(Rs @ L, L0, rtol=0, atol=1e-9 * np.linalg.norm(L0))


# ------------------------------------------------------------------------------ the point load

def _point_geometry(n: int) -> geometry.Geometry:
    return geometry.two_string(30.0, 2.0) if n == 2 else geometry.custom(['s'], [(0.1, -0.2, 0.0)], [2.0])


def _point_strings(elastic: bool, n: int) -> forces.Strings:
    law = ElasticStrings(2e6, 0.05) if elastic else RigidStrings(0.0)
    return forces.Strings.of(Scenario(_point_geometry(n), 200.0, law))


@settings(max_examples=60, deadline=None)
@given(dx=st.tuples(st.floats(-0.05, 0.05), st.floats(-0.05, 0.05), st.floats(-0.01, 0.03)),
       v=st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)),
       s=st.lists(st.floats(-1.0, 1.0), min_size=12, max_size=12), elastic=st.booleans(),
       n=st.sampled_from([1, 2]))
def test_a_body_on_strings_through_its_cog_is_the_point_load(dx, v, s, elastic, n):
    # One string, or both strings of a V, end on one lifting point at the CoG: the translational
    # equations are the point load's of forces.py (accel_tensions) to round-off, whatever the support does.
    st_ = _point_strings(elastic, n)
    rest = np.array(_point_geometry(n).rest_point_m)
    active = tuple(range(n))
    x = rest + np.array(dx) * (1.0 if elastic else 0.0)
    s12 = np.array(s)
    s12[9:12] += (0.0, 0.0, -G)
    support = SupportState(tuple(s12[0:3]), tuple(s12[3:6]), tuple(s12[6:9]), tuple(s12[9:12]))
    spec = body.box(0.5, 0.4, 0.3, st_.mass_kg, {'hook': (0.0, 0.0, 0.0)})
    y = body.body_state(x, _quat(Rotation.from_rotvec([0.3, 0.1, -0.2])), v, (0.2, -0.1, 0.3))
    if elastic:
        f = support.apparent_accel_mps2(tuple(x), v)
        acc, tm = forces.accel_tensions(st_, f, tuple(x), v, active)
        Fk = np.zeros((1, 3))
        for i in active:
            u, _ = forces.unit(st_, i, tuple(x))
            Fk[0] -= max(0.0, forces.elastic_tension(st_, i, tuple(x), v)) * np.array(u)
        dy = np.empty(13)
        body.body_rhs(spec.packed, spec.arms_m, s12, y, Fk, dy)
        F_lib = np.empty((1, 3))   # the same pulls from the packed rows
        S, law = st_.packed
        body.anchored_law_forces(spec.arms_m, y, S, law, np.zeros(n, dtype=np.int64), F_lib)
        assert np.allclose(F_lib, Fk, rtol=1e-14, atol=1e-14 * (1 + np.abs(Fk).max()))
    else:
        x = rest  # the rigid strings taut at the rest point
        y[0:3] = x
        f = support.apparent_accel_mps2(tuple(x), v)
        acc, tm = forces.accel_tensions(st_, f, tuple(x), v, active)
        dy = np.empty(13)
        body.body_rhs(spec.packed, spec.arms_m, s12, y, np.zeros((1, 3)), dy)
        anchors = np.array(st_.anchors)
        N, C, Gm, dist, b = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, n)), np.empty(n), np.empty(n)
        body.anchored_strings(spec.packed, spec.arms_m, y, dy, anchors, np.zeros(n, dtype=np.int64), n, N, dist, C,
                              Gm, b)
        T = np.linalg.solve(Gm, b)
        assert np.allclose(T, st_.mass_kg * np.array(tm), rtol=1e-12, atol=1e-12 * st_.mass_kg * G)
        for i in active:
            body.add_point_force(spec.packed, spec.arms_m, y, 0, *(-T[i] * N[i]), dy)
    assert np.allclose(dy[3:6], acc, rtol=1e-13, atol=1e-13 * G)
    assert np.array_equal(dy[0:3], y[3:6])
    # no torque about the CoG: the rotation is the torque-free one
    dy0 = np.empty(13)
    body.body_rhs(spec.packed, spec.arms_m, s12, y, np.zeros((1, 3)), dy0)
    assert np.allclose(dy[6:13], dy0[6:13], rtol=1e-13, atol=1e-15)


# ------------------------------------------------------------------------------ Jacobian and impulses

@settings(max_examples=30, deadline=None)
@given(q=st.tuples(finite, finite, finite, finite).filter(lambda q: sum(c * c for c in q) > 0.1),
       w=st.tuples(finite, finite, finite), v=st.tuples(finite, finite, finite),
       u=st.lists(st.tuples(finite, finite, finite).filter(lambda u: sum(c * c for c in u) > 0.01),
                  min_size=3, max_size=3))
def test_string_rows_are_the_lifting_point_velocities_and_g_is_j_minv_jt(q, w, v, u):
    spec = body.BodySpec(5.0, ((2.0, 0.3, 0.0), (0.3, 1.5, -0.1), (0.0, -0.1, 2.2)), (0.1, 0.2, 0.0),
                         (body.LiftingPoint('a', (1.0, 0.0, 0.5)), body.LiftingPoint('b', (-0.6, 0.4, 0.5))))
    y = body.body_state((0.2, 0.0, -1.0), q, v, w)
    U = np.array([np.array(c) / np.linalg.norm(c) for c in u])
    pts = np.array([0, 1, 1], dtype=np.int64)
    J = np.empty((3, 6))
    ps = np.empty(6)
    for i in range(3):
        body.string_row(spec.arms_m, pts[i], y, U[i], J[i])
        body.lifting_point(spec.arms_m, pts[i], y, ps)
        assert J[i] @ np.concatenate([y[3:6], y[10:13]]) == pytest.approx(U[i] @ ps[3:6], rel=1e-13, abs=1e-13)
    Minv = np.zeros((6, 6))
    Minv[0:3, 0:3] = np.eye(3) / spec.mass_kg
    Minv[3:6, 3:6] = np.linalg.inv(np.array(spec.inertia_kgm2))
    Gm, C = np.empty((3, 3)), np.empty((3, 3))
    body.inverse_mass_rows(spec.packed, spec.arms_m, y, pts, U, 3, C, Gm)
    assert np.allclose(Gm, J @ Minv @ J.T, rtol=1e-13, atol=1e-14)
    # the velocity jump of impulses P is -M^-1 J^T P, through the lifting point's velocity: J dV = -G P
    P = np.array([0.7, 1.3, 0.2])
    y2 = y.copy()
    body.apply_string_impulses(spec.packed, spec.arms_m, y2, pts, U, P, 3)
    dV = np.concatenate([y2[3:6] - y[3:6], y2[10:13] - y[10:13]])
    assert np.allclose(dV, -Minv @ J.T @ P, rtol=1e-12, atol=1e-14)
    assert np.allclose(J @ dV, -Gm @ P, rtol=1e-12, atol=1e-13)


def test_a_sling_snatch_on_a_hanging_bar_takes_the_effective_mass_impulse():
    # A bar (2 m along z) hangs from a vertical rigid string at its top end and swings about it; a
    # horizontal sling at its bottom end snatches when the bottom moves away from its anchor at u.
    # Closed form: the top string takes nothing (its row is orthogonal in the metric M^-1), the sling
    # P = (1 + r) u / (1/m + r_arm^2 / I_yy), r_arm = 1 m from the CoG, perpendicular to the sling.
    m, a, h = 40.0, 0.1, 2.0
    spec = body.box(a, a, h, m, {'top': (0.0, 0.0, h / 2), 'bottom': (0.0, 0.0, -h / 2)})
    I_yy = m * (a * a + h * h) / 12.0
    Om = -1.5                               # about y: the bottom moves along +x at -2 Om, the top is still
    y = body.body_state((0.0, 0.0, -3.0), (1, 0, 0, 0), (-Om * h / 2, 0.0, 0.0), (0.0, Om, 0.0))
    anchors = np.array([[0.0, 0.0, -3.0 + h / 2 + 2.0], [-1.0, 0.0, -3.0 - h / 2]])
    pts = np.array([0, 1], dtype=np.int64)
    N, C, Gm, dist, b = np.empty((2, 3)), np.empty((2, 3)), np.empty((2, 2)), np.empty(2), np.empty(2)
    dy = np.zeros(13)
    body.anchored_strings(spec.packed, spec.arms_m, y, dy, anchors, pts, 2, N, dist, C, Gm, b)
    assert np.allclose(N, [[0, 0, -1], [1, 0, 0]], atol=1e-15)
    ps = np.empty((2, 6))
    for k in (0, 1):
        body.lifting_point(spec.arms_m, k, y, ps[k])
    un = np.array([N[k] @ ps[k, 3:6] for k in (0, 1)])   # outward speeds before
    u = -2.0 * Om * (h / 2)
    assert un == pytest.approx([0.0, u], abs=1e-15)
    for r in (0.0, 0.3, 1.0):
        q = -un - r * np.maximum(un, 0.0)
        P = solve_lcp_min_norm(Gm, q, 1e-12)
        m_eff = 1.0 / (1.0 / m + (h / 2) ** 2 / I_yy)
        assert P[0] == pytest.approx(0.0, abs=1e-12)
        assert P[1] == pytest.approx((1.0 + r) * m_eff * u, rel=1e-13)
        y2 = y.copy()
        body.apply_string_impulses(spec.packed, spec.arms_m, y2, pts, N, P, 2)
        body.lifting_point(spec.arms_m, 1, y2, ps[1])
        assert N[1] @ ps[1, 3:6] == pytest.approx(-r * u, rel=1e-12, abs=1e-14)
        e0, e1 = body.kinetic_energy(spec.packed, y), body.kinetic_energy(spec.packed, y2)
        assert e1 == pytest.approx(e0 - 0.5 * (1 - r * r) * m_eff * u * u, rel=1e-12)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), r=st.floats(0.0, 1.0), n=st.integers(1, 4), approaching=st.booleans())
def test_impulse_energy_balance_and_no_gain_for_approaching_strings(seed, r, n, approaching):
    # Over the impulse LCP (P >= 0, G P - u - r u+ >= 0, complementary; u the outward speeds before),
    # Delta E = -P.u + P.G P / 2 = -(1 - r)/2 P.u+ - P.u- / 2 exactly (u+- the positive / negative
    # parts): never a gain when every candidate string approaches (u >= 0) or r = 0 (then -P.G P / 2).
    # A string at full length moving inwards that the others pull (P > 0, u < 0) gains energy for r > 0:
    # Newton's restitution on simultaneous impacts is not dissipative there (reported to core).
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(3, 3))
    S = A @ A.T + 0.1 * np.eye(3)        # a mass distribution's second moments; its inertia is physical
    I = np.trace(S) * np.eye(3) - S
    spec = body.BodySpec(float(rng.uniform(1, 100)), tuple(map(tuple, I)), tuple(rng.normal(size=3) * 0.1),
                         tuple(body.LiftingPoint(f'p{k}', tuple(rng.normal(size=3))) for k in range(n)))
    y = body.body_state(rng.normal(size=3), rng.normal(size=4), rng.normal(size=3), rng.normal(size=3))
    U = rng.normal(size=(n, 3))
    U /= np.linalg.norm(U, axis=1)[:, None]
    pts = np.arange(n, dtype=np.int64)
    ps = np.empty(6)
    un = np.empty(n)
    for k in range(n):
        body.lifting_point(spec.arms_m, k, y, ps)
        un[k] = U[k] @ ps[3:6]
        if approaching and un[k] < 0.0:
            U[k], un[k] = -U[k], -un[k]
    Gm, C = np.empty((n, n)), np.empty((n, 3))
    body.inverse_mass_rows(spec.packed, spec.arms_m, y, pts, U, n, C, Gm)
    P = solve_lcp_min_norm(Gm, -un - r * np.maximum(un, 0.0), 1e-13 * (1 + np.abs(un).max()))
    y2 = y.copy()
    body.apply_string_impulses(spec.packed, spec.arms_m, y2, pts, U, P, n)
    e0, e1 = body.kinetic_energy(spec.packed, y), body.kinetic_energy(spec.packed, y2)
    de = -0.5 * (1 - r) * P @ np.maximum(un, 0.0) - 0.5 * P @ np.minimum(un, 0.0)
    assert e1 - e0 == pytest.approx(de, abs=1e-10 * (e0 + 1.0))
    if approaching or r == 0.0:
        assert e1 <= e0 + 1e-10 * (e0 + 1.0)


# ------------------------------------------------------------------------------ plain Python

@pytest.mark.skipif(not jit.ENABLED or os.environ.get('MULTISTRING_SIM_NESTED') == '1',
                    reason='runs the body tests again with numba disabled')
def test_the_body_tests_pass_with_numba_disabled():
    env = dict(os.environ, NUMBA_DISABLE_JIT='1', MULTISTRING_SIM_NESTED='1')
    out = subprocess.run([sys.executable, '-m', 'pytest', '-q', '-p', 'no:cacheprovider', __file__,
                          '-k', 'compiled_and_plain or point_load or snatch or rows or axisymmetric or energy_balance'],
                         cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-2000:]
