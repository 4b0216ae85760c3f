"""The rigging network's compiled model (physics/net_model.py) with a rigid-body node, against body.py's own
functions (body_rhs, anchored_strings, anchored_law_forces, add_point_force) assembled independently here:
the derivative of a body hanging from anchors by strings on its lifting points, in a rotating, accelerating
support frame, to round-off (the same equations, summed in another order: 1e-12 of their scale).

This checks the body kind of the node table and the string rows with lifting points (docs/DESIGN.md,
"Rigging network"); NetworkSimulation does not take a body load yet (see the module doc of network.py)."""

from __future__ import annotations

import numpy as np
import pytest

from multistring_sim.physics import body, net_model
from multistring_sim.physics.forces import LAW_ELASTIC, LAW_RIGID, N_COLS
from multistring_sim.physics.kinematics import MOTION_LINEAR, SupportState, linear_params

SUPPORT = SupportState(linear_accel_mps2=(0.4, -0.2, 0.3), angular_velocity_rps=(0.05, -0.08, 0.12),
                       angular_accel_rps2=(0.02, 0.01, -0.03), gravity_mps2=(0.3, -0.2, -9.78))
SPEC = body.box(3.0, 1.6, 1.0, 900.0, {'bow': (1.3, 0.0, 0.5), 'stern': (-1.3, 0.1, 0.5), 'side': (0.0, 0.7, 0.45)})
ANCHORS = np.array([[1.0, 0.2, 3.0], [-1.6, -0.3, 3.2], [0.1, 1.5, 2.9]])


def _state() -> np.ndarray:
    q = np.array([0.98, 0.05, -0.1, 0.12])
    return body.body_state((0.05, -0.02, 0.1), q, (0.2, -0.1, 0.05), (0.03, -0.04, 0.02))


def _kernel(law: int, lengths: np.ndarray, k: np.ndarray, c: np.ndarray) -> net_model.NetworkKernel:
    ends = np.array([[-1, -1, 0, j] for j in range(3)], dtype=float)
    return net_model.NetworkKernel([net_model.NODE_BODY], [SPEC.packed], SPEC.arms_m, ends, ANCHORS, lengths, k, c,
                                   np.full(3, law), (), [], np.zeros((3, 2)))


def _distances(y: np.ndarray) -> np.ndarray:
    ps = np.empty(6)
    out = []
    for j in range(3):
        body.lifting_point(SPEC.arms_m, j, y, ps)
        out.append(float(np.linalg.norm(ps[:3] - ANCHORS[j])))
    return np.array(out)


def test_a_body_on_three_rigid_strings_has_body_py_s_constrained_derivative():
    y = _state()
    ks = _kernel(LAW_RIGID, _distances(y), np.zeros(3), np.zeros(3))
    args = ks.mode((0, 1, 2), (MOTION_LINEAR, linear_params(body.support_row(SUPPORT))))
    dy, T = ks.evaluate(0.0, y, args)
    # independently: the free derivative, then the taut strings' G T = b of body.anchored_strings
    s12 = body.support_row(SUPPORT)
    ref = np.empty(body.N_BODY_STATE)
    body.body_rhs(SPEC.packed, SPEC.arms_m, s12, y, np.zeros((3, 3)), ref)
    pts = np.arange(3, dtype=np.int64)
    N, C, Gm, dist, b = np.empty((3, 3)), np.empty((3, 3)), np.empty((3, 3)), np.empty(3), np.empty(3)
    body.anchored_strings(SPEC.packed, SPEC.arms_m, y, ref, ANCHORS, pts, 3, N, dist, C, Gm, b)
    T_ref = np.linalg.solve(Gm, b)
    for j in range(3):
        body.add_point_force(SPEC.packed, SPEC.arms_m, y, j, *(-T_ref[j] * N[j]), ref)
    assert min(T_ref) > 0.0
    np.testing.assert_allclose(T, T_ref, rtol=1e-11)
    np.testing.assert_allclose(dy, ref, rtol=0.0, atol=1e-12 * (1.0 + np.abs(ref).max()))
    # the constraint holds: every string's second derivative of its length is zero under dy
    body.anchored_strings(SPEC.packed, SPEC.arms_m, y, dy, ANCHORS, pts, 3, N, dist, C, Gm, b)
    np.testing.assert_allclose(b, 0.0, atol=1e-11)


def test_a_body_on_three_elastic_strings_has_the_law_forces_of_body_py():
    y = _state()
    L = _distances(y) - np.array([0.01, 0.004, -0.002])  # two stretched, one slack
    k = np.array([2e6, 3e6, 1e6])
    c = np.array([4e3, 1e3, 2e3])
    ks = _kernel(LAW_ELASTIC, L, k, c)
    # the taut set holds the two stretched strings (a mode applies its strings' laws as they are: net_model)
    args = ks.mode((0, 1), (MOTION_LINEAR, linear_params(body.support_row(SUPPORT))))
    dy, T = ks.evaluate(0.0, y, args)
    S = np.zeros((3, N_COLS))
    S[:, 0:3] = ANCHORS
    S[:, 3] = L
    S[:, 4] = k
    S[:, 5] = c
    F = np.empty((3, 3))
    pts = np.arange(3, dtype=np.int64)
    body.anchored_law_forces(SPEC.arms_m, y, S, np.full(3, LAW_ELASTIC, dtype=np.int64), pts, F)
    ref = np.empty(body.N_BODY_STATE)
    body.body_rhs(SPEC.packed, SPEC.arms_m, body.support_row(SUPPORT), y, F, ref)
    assert T[2] == 0.0 and T[0] > 0.0 and T[1] > 0.0
    np.testing.assert_allclose(np.linalg.norm(F, axis=1), T, rtol=1e-12)
    np.testing.assert_allclose(dy, ref, rtol=0.0, atol=1e-12 * (1.0 + np.abs(ref).max()))


def test_a_point_hook_above_a_body_shares_the_rigid_solve_over_both_blocks():
    # A hook (point node 1) on a fall from an anchor; two slings from the hook to two lifting points.
    # Independently: the 3 x 3 G = J M^-1 J^T assembled here from the Jacobian rows in u = (v_body,
    # omega_body, v_hook) and the block-diagonal M^-1; b from the free accelerations.
    y_b = _state()
    ps = np.empty((2, 6))
    for j in range(2):
        body.lifting_point(SPEC.arms_m, j, y_b, ps[j])
    hook = np.array([0.0, 0.0, 2.5])
    anchor = np.array([0.1, -0.1, 5.0])
    mh = 40.0
    vh = np.array([0.1, 0.0, -0.05])
    ends = np.array([[-1, -1, 1, -1], [1, -1, 0, 0], [1, -1, 0, 1]], dtype=float)
    lengths = np.array([np.linalg.norm(hook - anchor), *(np.linalg.norm(ps[j, :3] - hook) for j in range(2))])
    anchors = np.array([anchor, np.zeros(3), np.zeros(3)])
    ks = net_model.NetworkKernel([net_model.NODE_BODY, net_model.NODE_POINT], [SPEC.packed, np.array([mh])],
                                 SPEC.arms_m, ends, anchors, lengths, np.zeros(3), np.zeros(3), np.full(3, LAW_RIGID),
                                 (), [], np.zeros((3, 2)))
    y = np.concatenate([y_b, hook, vh])
    s12 = body.support_row(SUPPORT)
    args = ks.mode((0, 1, 2), (MOTION_LINEAR, linear_params(s12)))
    dy, T = ks.evaluate(0.0, y, args)
    # free derivatives
    free_b = np.empty(body.N_BODY_STATE)
    body.body_rhs(SPEC.packed, SPEC.arms_m, s12, y_b, np.zeros((3, 3)), free_b)
    fh = np.array(SUPPORT.apparent_accel_mps2(tuple(hook), tuple(vh)))
    # rows over u = (v_b, omega_b, v_h) (9)
    R = body.rotation_matrix(y_b[6:10])
    rows, bvec = [], []
    for i in range(3):
        J = np.zeros(9)
        if i == 0:
            n = (hook - anchor) / np.linalg.norm(hook - anchor)
            J[6:9] = n
            w = vh
            a_rel = fh
        else:
            j = i - 1
            n = (ps[j, :3] - hook) / np.linalg.norm(ps[j, :3] - hook)
            J[0:3] = n
            J[3:6] = np.cross(SPEC.arms_m[j], R.T @ n)
            J[6:9] = -n
            w = ps[j, 3:] - vh
            acc = np.empty(3)
            body.point_accel(SPEC.arms_m, j, y_b, free_b, acc)
            a_rel = acc - fh
        r = lengths[i]
        rows.append(J)
        bvec.append(n @ a_rel + (w @ w - (n @ w) ** 2) / r)
    Jm = np.array(rows)
    Minv = np.zeros((9, 9))
    Minv[0:3, 0:3] = np.eye(3) / SPEC.mass_kg
    Minv[3:6, 3:6] = np.linalg.inv(np.array(SPEC.inertia_kgm2))
    Minv[6:9, 6:9] = np.eye(3) / mh
    T_ref = np.linalg.solve(Jm @ Minv @ Jm.T, np.array(bvec))
    np.testing.assert_allclose(T, T_ref, rtol=1e-10)
    du = -Minv @ Jm.T @ T_ref  # the strings' accelerations in u
    np.testing.assert_allclose(dy[3:6], free_b[3:6] + du[0:3], rtol=0.0, atol=1e-11 * (1 + np.abs(dy).max()))
    np.testing.assert_allclose(dy[10:13], free_b[10:13] + du[3:6], rtol=0.0, atol=1e-11 * (1 + np.abs(dy).max()))
    np.testing.assert_allclose(dy[16:19], fh + du[6:9], rtol=0.0, atol=1e-11 * (1 + np.abs(dy).max()))
    assert T_ref.min() > 0.0 or pytest.fail(f'a string pushes: {T_ref}')
