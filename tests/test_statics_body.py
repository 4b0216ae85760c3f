"""statics.body_rest: the rest attitude and sling tensions of a rigid-body load, each against a closed
form or a statics solved independently here (force and moment balance with the tensions as unknowns,
scipy's least_squares; scipy's Rotation), never against the dynamics."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from multistring_sim.errors import ConfigError
from multistring_sim.physics import body, statics
from multistring_sim.physics import geometry as geo
from multistring_sim.physics.model import ElasticStrings, RigidStrings

G = 9.81
M = 500.0
CORNERS = {f'c{k}': (sx * 1.0, sy * 0.6, 0.4) for k, (sx, sy) in enumerate(((1, -1), (-1, -1), (-1, 1), (1, 1)))}


def _box(cog=(0.3, -0.1, -0.05), corners=CORNERS, m=M) -> body.BodySpec:
    base = body.box(2.0, 1.2, 0.8, m)
    return body.BodySpec(m, base.inertia_kgm2, cog, tuple(body.LiftingPoint(n, p) for n, p in corners.items()))


def _rot(rest: statics.BodyRest) -> np.ndarray:
    w, x, y, z = rest.orientation_wxyz
    return Rotation.from_quat([x, y, z, w]).as_matrix()


def _balance(spec, anchors, z):
    """Force and moment balance of the body (pose z = [x, rotvec], tensions t) and the slings' closure."""
    x, R, t = z[0:3], Rotation.from_rotvec(z[3:6]).as_matrix(), z[6:]
    arms = np.array([p.position_m for p in spec.lifting_points]) - np.array(spec.cog_m)
    P = x + arms @ R.T
    d = np.asarray(anchors) - P
    r = np.linalg.norm(d, axis=1)
    F = t[:, None] * d / r[:, None]          # pulls each lifting point towards its anchor
    return F, P, x, r


def test_a_box_with_its_cog_offset_on_four_splayed_rigid_slings_against_the_balance_solved_here():
    # Four slings from four anchors (splayed outward, not through one point: the four rows of the
    # balance are independent, so the tensions are unique).  Independently: the 10 equations of the
    # body's force and moment balance and the four slings at full length, unknowns pose and tensions.
    spec = _box()
    anchors = [(1.3, -0.9, 3.0), (-1.3, -0.9, 3.0), (-1.3, 0.9, 3.0), (1.3, 0.9, 3.0)]
    L = 2.5
    g = geo.custom(list(CORNERS), anchors, [L] * 4)
    rest = statics.body_rest_of(spec, g, {n: n for n in CORNERS}, RigidStrings(), G)

    def equations(z):
        F, P, x, r = _balance(spec, anchors, z)
        return np.concatenate([(F.sum(axis=0) + [0.0, 0.0, -M * G]) / (M * G),
                               np.cross(P - x, F).sum(axis=0) / (M * G), r - L])

    sol = least_squares(equations, np.r_[0.3, -0.1, 0.5, 0.0, 0.0, 0.0, [M * G / 4] * 4], xtol=1e-15, ftol=1e-15,
                        gtol=1e-15)
    assert np.abs(equations(sol.x)).max() < 1e-13
    R_ind = Rotation.from_rotvec(sol.x[3:6]).as_matrix()
    F, P, x, r = _balance(spec, anchors, sol.x)
    U = (np.asarray(anchors) - P) / r[:, None]
    arms = P - x
    rows = np.hstack([U, np.cross(arms, U)])
    assert np.linalg.matrix_rank(rows, tol=1e-6) == 4  # determinate: the tensions are unique
    assert np.allclose(rest.position_m, sol.x[0:3], rtol=0, atol=1e-10)
    assert np.allclose(_rot(rest), R_ind, rtol=0, atol=1e-10)
    assert np.allclose([rest.tensions_n[n] for n in CORNERS], sol.x[6:], rtol=1e-9)
    assert rest.taut == tuple(CORNERS)
    tilt = body.tilt_rad((1, 0, 0, 0), rest.orientation_wxyz)
    assert math.radians(0.5) < tilt < math.radians(2.0)  # tilted, by 0.82 deg


def test_a_box_on_four_rigid_slings_to_one_hook_hangs_with_its_cog_below_it_closed_form():
    # Slings of one length to the corners of a rectangle meet at the hook h_b = (0, 0, 0.4 + sqrt(L^2 - 1 -
    # 0.36)) of the body frame: body and slings hang as one rigid pendulum from the hook, the CoG below it:
    # R^T e_z = (h_b - c) / |h_b - c|, tilt = atan(|c_xy| / (h_b,z - c_z)).  The slings' forces all pass
    # through the hook, so only the force balance constrains them: the minimum-norm U^+ (m g e_z).
    spec = _box()
    L, hook = 2.8, np.array([0.0, 0.0, 3.0])
    g = geo.custom(list(CORNERS), [tuple(hook)] * 4, [L] * 4)
    rest = statics.body_rest_of(spec, g, {n: n for n in CORNERS}, RigidStrings(), G)
    c = np.array(spec.cog_m)
    h_b = np.array([0.0, 0.0, 0.4 + math.sqrt(L * L - 1.0 - 0.36)])
    R = _rot(rest)
    assert np.allclose(R.T @ [0.0, 0.0, 1.0], (h_b - c) / np.linalg.norm(h_b - c), rtol=0, atol=1e-12)
    assert np.allclose(rest.position_m, hook - np.array([0.0, 0.0, np.linalg.norm(h_b - c)]), rtol=0, atol=1e-12)
    tilt = math.atan2(math.hypot(c[0], c[1]), h_b[2] - c[2])
    assert body.tilt_rad((1, 0, 0, 0), rest.orientation_wxyz) == pytest.approx(tilt, rel=1e-11)
    P = np.asarray(rest.position_m) + (np.array(list(CORNERS.values())) - c) @ R.T
    U = ((hook - P) / np.linalg.norm(hook - P, axis=1)[:, None]).T
    expected = np.linalg.pinv(U) @ np.array([0.0, 0.0, M * G])
    assert np.all(expected > 0)
    assert np.allclose([rest.tensions_n[n] for n in CORNERS], expected, rtol=1e-10)


def test_elastic_slings_to_one_hook_against_the_balance_solved_here():
    # The case of tests/test_physics_body.py: elastic slings (k = EA / L) to one hook; independently, the
    # six balance equations over the pose with T = k (r - L).  A turn about the vertical through the hook is
    # neutral, so the attitudes are compared through the vertical seen in the body frame.
    spec = _box()
    EA, L, hook = 1.0e6, 2.8, np.array([0.0, 0.0, 3.0])
    k = EA / L
    g = geo.custom(list(CORNERS), [tuple(hook)] * 4, [L] * 4)
    rest = statics.body_rest_of(spec, g, {n: n for n in CORNERS}, ElasticStrings(EA), G)

    def equations(z):
        x, R = z[0:3], Rotation.from_rotvec(z[3:6]).as_matrix()
        P = x + (np.array(list(CORNERS.values())) - np.array(spec.cog_m)) @ R.T
        d = hook - P
        r = np.linalg.norm(d, axis=1)
        F = (k * (r - L) / r)[:, None] * d
        return np.concatenate([F.sum(axis=0) / (M * G) - [0, 0, 1], np.cross(P - x, F).sum(axis=0) / (M * G)]), \
            k * (r - L), R

    sol = least_squares(lambda z: equations(z)[0], np.r_[0.0, 0.0, -0.1, 0.0, 0.0, 0.0], xtol=1e-15, ftol=1e-15,
                        gtol=1e-15)
    res, tensions, R_ind = equations(sol.x)
    assert np.abs(res).max() < 1e-12
    assert np.allclose(rest.position_m, sol.x[0:3], rtol=0, atol=1e-11)
    assert np.allclose(_rot(rest).T @ [0, 0, 1], R_ind.T @ [0, 0, 1], rtol=0, atol=1e-11)
    assert np.allclose([rest.tensions_n[n] for n in CORNERS], tensions, rtol=1e-9)


def test_a_body_with_its_cog_below_the_lifting_points_centre_hangs_level_with_the_point_load_tensions():
    # Symmetric splayed slings, the CoG on the vertical through the lifting points' centre: level, and the
    # tensions those of the point load on the same strings moved to end at the CoG (directions unchanged).
    cog = (0.0, 0.0, -0.2)
    spec = _box(cog=cog)
    anchors = np.array([(1.3, -0.9, 3.0), (-1.3, -0.9, 3.0), (-1.3, 0.9, 3.0), (1.3, 0.9, 3.0)])
    L = 2.5
    g = geo.custom(list(CORNERS), [tuple(a) for a in anchors], [L] * 4)
    for strings in (RigidStrings(), ElasticStrings(2.0e6)):
        rest = statics.body_rest_of(spec, g, {n: n for n in CORNERS}, strings, G)
        assert np.allclose(_rot(rest), np.eye(3), rtol=0, atol=1e-12)
        arms = np.array(list(CORNERS.values())) - cog
        point = geo.custom(list(CORNERS), [tuple(a) for a in anchors - arms], [L] * 4)
        assert np.allclose(rest.position_m[0:2], 0.0, atol=1e-12)
        if isinstance(strings, RigidStrings):
            assert rest.position_m[2] == pytest.approx(point.rest_point_m[2], abs=1e-9)
            expected = statics.static_tensions(point, M, G)
        else:  # T = k e, each sling stretched alike by symmetry: e = m g / (4 k cos theta)
            e, h = 0.0, math.hypot(0.3, 0.3)  # the slings' horizontal run, level
            for _ in range(50):  # the fixed point of e = m g / (4 k cos(theta(e)))
                cos_t = math.sqrt((L + e) ** 2 - h * h) / (L + e)
                e = M * G / (4 * (2.0e6 / L) * cos_t)
            expected = np.full(4, 2.0e6 / L * e)
        assert np.allclose([rest.tensions_n[n] for n in CORNERS], expected, rtol=1e-9)


def test_the_thesis_four_string_case_as_a_body_with_its_lifting_points_at_the_cog_is_the_point_load():
    # Every sling on lifting points at the CoG: no lever arm, any attitude (kept level), the rest point and
    # the minimum-norm tensions of statics.static_tensions (eq. 3.9 at rest: m g / (4 cos theta) each).
    four = geo.four_string(2.0, 2.0, 1.0)
    at_cog = {s.name: (0.0, 0.0, 0.0) for s in four.strings}
    spec = body.BodySpec(1.0, body.box(0.4, 0.4, 0.4, 1.0).inertia_kgm2, (0.0, 0.0, 0.0),
                         tuple(body.LiftingPoint(n, p) for n, p in at_cog.items()))
    rest = statics.body_rest_of(spec, four, {n: n for n in at_cog}, RigidStrings(), G)
    assert np.allclose(rest.position_m, four.rest_point_m, rtol=0, atol=1e-12)
    assert np.allclose(_rot(rest), np.eye(3), rtol=0, atol=1e-12)
    expected = statics.static_tensions(four, 1.0, G)
    assert np.allclose([rest.tensions_n[n] for n in four.names], expected, rtol=1e-12)
    cos_t = 2.0 / math.sqrt(4.0 + 1.0 + 0.25)
    assert expected == pytest.approx([G / (4 * cos_t)] * 4, rel=1e-12)


def test_a_hook_between_the_fall_and_the_slings_carries_the_whole_weight():
    # A network: a fall from the anchor to a hook of mass m_h, the four slings from the hook to the corners.
    # The fall carries (m + m_h) g exactly; the slings and the attitude are those of the hook fixed where it
    # hangs (the closed form of the one-hook test above, the hook L_f below the anchor).
    spec = _box()
    m_h, L_f, L = 35.0, 1.5, 2.8
    hook = geo.PointSpec('hook', m_h, (0.0, 0.0, -L_f))
    strings = (geo.StringSpec('fall', (0.0, 0.0, 0.0), L_f, None, None, 'hook'),
               *(geo.StringSpec(n, (0.0, 0.0, 0.0), L, None, 'hook', 'load') for n in CORNERS))
    g = geo.Geometry('network', strings, (0.0, 0.0, -L_f - L), (hook,))
    rest = statics.body_rest_of(spec, g, {n: n for n in CORNERS}, RigidStrings(), G)
    assert rest.tensions_n['fall'] == pytest.approx((M + m_h) * G, rel=1e-12)
    assert np.allclose(rest.points_m['hook'], (0.0, 0.0, -L_f), rtol=0, atol=1e-12)
    fixed = statics.body_rest_of(spec, geo.custom(list(CORNERS), [(0.0, 0.0, -L_f)] * 4, [L] * 4),
                                 {n: n for n in CORNERS}, RigidStrings(), G)
    assert np.allclose(rest.position_m, fixed.position_m, rtol=0, atol=1e-12)
    assert np.allclose(_rot(rest).T @ [0, 0, 1], _rot(fixed).T @ [0, 0, 1], rtol=0, atol=1e-12)
    assert np.allclose([rest.tensions_n[n] for n in CORNERS], [fixed.tensions_n[n] for n in CORNERS], rtol=1e-10)


def test_refusals_name_the_key():
    spec = _box()
    g = geo.custom(list(CORNERS), [(0.0, 0.0, 3.0)] * 4, [2.8] * 4)
    with pytest.raises(ConfigError, match='lifting_point'):
        statics.body_rest_of(spec, g, {'c0': 'c0'}, RigidStrings(), G)
    with pytest.raises(ConfigError, match='lifting point'):
        statics.body_rest_of(spec, g, {n: 'nose' for n in CORNERS}, RigidStrings(), G)
    with pytest.raises(ConfigError, match='gravity_mps2'):
        statics.body_rest_of(spec, g, {n: n for n in CORNERS}, RigidStrings(), -1.0)
    with pytest.raises(ConfigError, match='load.body'):
        statics.body_rest(type('S', (), {'body': None})())
    # slings too short to reach a common hook from corners 2.3 m apart: unmet at rest
    short = geo.custom(list(CORNERS), [(0.0, 0.0, 3.0)] * 4, [0.5] * 4)
    with pytest.raises(ConfigError, match='geometry.strings'):
        statics.body_rest_of(spec, short, {n: n for n in CORNERS}, RigidStrings(), G)


# ------------------------------------------------------------------------------ the body's margin

def _two_strings(axis: int, a: float = 0.5, L: float = 2.0, inertia=None, m: float = 80.0):
    """A body hung level by two vertical strings of length L from anchors at +-a along ``axis`` (0 x, 1 y) to
    lifting points right below them; the CoG at the body origin, L below the anchors' midpoint."""
    e = np.zeros(3)
    e[axis] = a
    I = inertia if inertia is not None else body.box(1.2, 0.8, 0.5, m).inertia_kgm2
    spec = body.BodySpec(m, I, (0.0, 0.0, 0.0), (body.LiftingPoint('p1', tuple(e)), body.LiftingPoint('p2', tuple(-e))))
    g = geo.custom(['t1', 't2'], [tuple(e), tuple(-e)], [L, L])
    pts = {'t1': 'p1', 't2': 'p2'}
    return spec, g, pts, statics.body_rest_of(spec, g, pts, RigidStrings(), G)


def test_the_margin_at_rest_is_one_and_a_heave_scales_every_tension() -> None:
    spec = _box()
    anchors = [(1.3, -0.9, 3.0), (-1.3, -0.9, 3.0), (-1.3, 0.9, 3.0), (1.3, 0.9, 3.0)]
    g = geo.custom(list(CORNERS), anchors, [2.5] * 4)
    pts = {n: n for n in CORNERS}
    rest = statics.body_rest_of(spec, g, pts, RigidStrings(), G)
    level = statics.SupportState(gravity_mps2=(0.0, 0.0, -G))
    r = statics.body_margin_report(spec, g, rest, level, pts)
    assert r.margin == pytest.approx(1.0, abs=1e-12) and r.balanced
    assert np.allclose(r.tensions_n, [rest.tensions_n[n] for n in CORNERS], rtol=1e-10)
    for a in (-3.0, 2.0):  # a heave of the support: every tension times (g + a) / g, margin 1 + a / g
        r = statics.body_margin_report(spec, g, rest, statics.SupportState((0.0, 0.0, a), gravity_mps2=(0, 0, -G)), pts)
        assert r.margin == pytest.approx(1.0 + a / G, rel=1e-12)
        assert np.allclose(r.tensions_n, np.array([rest.tensions_n[n] for n in CORNERS]) * (G + a) / G, rtol=1e-10)


def test_a_roll_acceleration_sways_the_body_to_the_pose_that_balances_the_euler_force_and_torque() -> None:
    # Two vertical strings at y = +-a; the support's angular acceleration alpha about x: the body held at rest
    # needs the torque I_x alpha and the lateral force m alpha L on its CoG L below the axis, which vertical
    # strings cannot give at the rest pose (residual m alpha L there).  The body sways to the quasi-static pose
    # next to its rest (statics' "free modes": Newton over the stiff modes; the load held fixed in the support
    # frame): independently here, the force and moment balance of the body under that load and the strings at
    # full length (pose and tensions unknown, scipy's least_squares); the margin is min T / (m g / 2).
    m, a, L, alpha = 80.0, 0.5, 2.0, 0.3
    spec, g, pts, rest = _two_strings(1, a, L, m=m)
    I = np.asarray(spec.inertia_kgm2)
    r = statics.body_margin_report(spec, g, rest, statics.SupportState(angular_accel_rps2=(alpha, 0.0, 0.0),
                                                                       gravity_mps2=(0.0, 0.0, -G)), pts)
    anchors = [(0.0, a, 0.0), (0.0, -a, 0.0)]
    f_load = m * np.array([0.0, -alpha * L, -G])      # m f_app at the rest CoG (0, 0, -L): g - alpha x x
    torque = -I @ np.array([alpha, 0.0, 0.0])          # held turning with the frame (rest attitude level)

    def equations(z):
        F, P, x, dist = _balance(spec, anchors, z)
        return np.concatenate([(F.sum(axis=0) + f_load) / (m * G),
                               (np.cross(P - x, F).sum(axis=0) + torque) / (m * G), dist - L])
    # (8 equations in 8 unknowns: Levenberg-Marquardt solves them to round-off of the O(1) terms on every BLAS
    # kernel; the default trust region stopped at gtol with 1.5e-13 left on OpenBLAS's Sandybridge one)
    sol = least_squares(equations, np.r_[0.0, 0.0, -L, 0.0, 0.0, 0.0, m * G / 2, m * G / 2], xtol=1e-15,
                        ftol=1e-15, gtol=1e-15, method='lm')
    assert np.abs(equations(sol.x)).max() < 1e-14
    assert 0.05 < abs(sol.x[1]) < 0.5  # it did sway (y of the CoG)
    assert r.balanced and r.swung
    assert r.tension('t1') == pytest.approx(sol.x[6], rel=1e-9)
    assert r.tension('t2') == pytest.approx(sol.x[7], rel=1e-9)
    assert r.margin == pytest.approx(min(sol.x[6:]) / (m * G / 2), rel=1e-9)


def test_a_body_spinning_with_the_support_needs_the_gyroscopic_torque() -> None:
    # The support turns at w about z; the body hangs on the axis (no centrifugal force on its CoG), its
    # inertia with a product I_xz: held at rest it turns with the frame and needs tau = W x I W = (0, I_xz w^2, 0),
    # which the strings at x = +-a give: a (T2 - T1) = I_xz w^2... (sign from the balance), T1 + T2 = m g.
    m, a, L, w, ixz = 80.0, 0.6, 2.0, 0.7, 1.5
    I = ((10.0, 0.0, ixz), (0.0, 12.0, 0.0), (ixz, 0.0, 8.0))
    spec, g, pts, rest = _two_strings(0, a, L, inertia=I, m=m)
    r = statics.body_margin_report(spec, g, rest, statics.SupportState(angular_velocity_rps=(0.0, 0.0, w),
                                                                       gravity_mps2=(0.0, 0.0, -G)), pts)
    # the strings' torque about y: lifting point (+-a, 0, 0) pulled up: r x F = (0, -+a T, 0); needs I_xz w^2
    assert r.tension('t1') == pytest.approx(m * G / 2 - ixz * w * w / (2 * a), rel=1e-12)
    assert r.tension('t2') == pytest.approx(m * G / 2 + ixz * w * w / (2 * a), rel=1e-12)
    assert r.balanced
    assert r.margin == pytest.approx(1.0 - ixz * w * w / (a * m * G), rel=1e-12)


def test_the_thesis_four_string_body_with_its_lifting_points_at_the_cog_has_the_point_load_margin() -> None:
    four = geo.four_string(2.0, 2.0, 1.0)
    spec = body.BodySpec(1.0, body.box(0.4, 0.4, 0.4, 1.0).inertia_kgm2, (0.0, 0.0, 0.0),
                         tuple(body.LiftingPoint(n, (0.0, 0.0, 0.0)) for n in four.names))
    pts = {n: n for n in four.names}
    rest = statics.body_rest_of(spec, four, pts, RigidStrings(), G)
    for t in (0.2, 0.613125, 0.9):  # the thesis ramp xdd = 2t, ydd = -4t: s3 slack at 0.613125 s
        state = statics.SupportState((2 * t, -4 * t, 0.0), gravity_mps2=(0.0, 0.0, -G))
        rb, rp = statics.body_margin_report(spec, four, rest, state, pts), statics.margin_report(four, 1.0, state)
        assert rb.margin == pytest.approx(rp.margin, abs=1e-12)
        assert np.allclose(rb.tensions_n, rp.tensions_n, rtol=0, atol=1e-12)
        assert rb.limiting_string == rp.limiting_string
