"""A rigid-body load of the rigging network in free flight, caught by its slings (impacts with lever arms,
several slings at once), restarted from checkpoints, and its energy (physics/network.py; issue 14, item 2),
against closed forms computed independently here (scipy's Rotation for attitudes, brentq for catch times,
numpy's solve for the impulse problem).

Tolerances: DOP853 at rtol = atol = 1e-12 over < 1 s: states and located times to ~1e-10; an impulse is
algebraic (the LCP over G = J M^-1 J^T), so velocities just after it match to round-off of the state they
start from; read 1e-9 s after the event they carry that interval's motion (g 1e-9 s ~ 1e-8 m/s)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.spatial.transform import Rotation

from multistring_sim.physics import body
from multistring_sim.physics.geometry import Geometry, StringSpec
from multistring_sim.physics.kinematics import FixedSupport
from multistring_sim.physics.model import EventKind, Mode, RigidStrings, Scenario
from multistring_sim.physics.network import NetworkSimulation

G = 9.81
GV = np.array([0.0, 0.0, -G])
STEPPERS = ('kernel', 'scipy')


def _wxyz(R: Rotation) -> np.ndarray:
    x, y, z, w = R.as_quat()
    return np.array([w, x, y, z])


def _sim(strings, spec, x0, v0, q0, w0, stepper, r=0.0) -> NetworkSimulation:
    geo = Geometry('custom', tuple(strings), tuple(x0))
    scen = Scenario(geo, spec.mass_kg, RigidStrings(r), initial_position_m=tuple(x0), initial_velocity_mps=tuple(v0),
                    gravity_mps2=G, body=spec, initial_orientation_wxyz=tuple(q0),
                    initial_angular_velocity_rps=tuple(w0))
    return NetworkSimulation(scen, FixedSupport(G), stepper=stepper)


@pytest.mark.parametrize('stepper', STEPPERS)
def test_free_flight_is_ballistic_with_the_torque_free_attitude_of_a_symmetric_top(stepper):
    # Every sling slack: the CoG on its parabola, the angular momentum L = R I W fixed (inertial frame:
    # a fixed support), the attitude of the axisymmetric top R(t) = Rot(L^, |L| t / A) R0 Rot(e3, W3 (A - C)/A t).
    m = 50.0
    spec = body.box(1.0, 1.0, 0.4, m, {'p': (0.5, 0.5, 0.2)})
    A, C = m / 12 * (1.0 + 0.16), m / 12 * 2.0
    R0 = Rotation.from_rotvec([0.3, -0.2, 0.5])
    x0, v0, w0 = np.array([0.0, 0.0, -1.0]), np.array([0.3, -0.2, 1.0]), np.array([0.5, 1.5, 3.0])
    sim = _sim([StringSpec('s', (0.0, 0.0, 0.0), 5.0, lifting_point='p')], spec, x0, v0, _wxyz(R0), w0, stepper)
    W = R0.inv().apply(w0)                      # body axes
    Lvec = R0.apply(np.array([A, A, C]) * W)    # support = inertial axes
    e0 = sim.energy_j()
    for t in (0.1, 0.25, 0.4):
        snap = sim.advance_to(t)
        assert snap.mode is Mode.FREE_FLIGHT and not [e for e in snap.events if e.kind is not EventKind.FREE_FLIGHT]
        (rd,) = snap.bodies
        assert rd.position_m == pytest.approx(x0 + v0 * t + 0.5 * GV * t * t, abs=1e-10)
        assert rd.velocity_mps == pytest.approx(v0 + GV * t, abs=1e-10)
        Rt = (Rotation.from_rotvec(Lvec / np.linalg.norm(Lvec) * (np.linalg.norm(Lvec) * t / A)) * R0
              * Rotation.from_rotvec([0.0, 0.0, W[2] * (A - C) / A * t]))
        q = np.array(rd.orientation_wxyz)
        assert abs(math.sqrt(float(q @ q)) - 1.0) < 1e-15
        assert body.tilt_rad(_wxyz(Rt), q) < 1e-10 and abs(body.attitude_change_rpy(_wxyz(Rt), q)[2]) < 1e-10
        Rs = body.rotation_matrix(q)
        Wt = Rs.T @ np.array(rd.angular_velocity_rps)
        assert Rs @ (np.array([A, A, C]) * Wt) == pytest.approx(Lvec, abs=1e-10 * np.linalg.norm(Lvec))
        assert sim.energy_j() == pytest.approx(e0, abs=1e-10 * m * G)


def _effective_inverse_mass(spec, R, k, n) -> tuple[float, np.ndarray]:
    """1/m + c . I^-1 c and c = r x R^T n (computed here from the inertia tensor)."""
    c = np.cross(spec.arms_m[k], R.T @ n)
    I = np.array(spec.inertia_kgm2)
    return 1.0 / spec.mass_kg + float(c @ np.linalg.solve(I, c)), c


@pytest.mark.parametrize('stepper', STEPPERS)
@pytest.mark.parametrize('r', [0.0, 0.5])
def test_a_bar_caught_at_its_end_takes_the_effective_mass_impulse(stepper, r):
    # A bar (2 m, 30 kg) translating without spin, its end's sling slack, caught when the end's ballistic
    # path reaches the sling's length: the catch time by brentq on |p(t) - a| = L; the impulse
    # P = (1 + r) u / (1/m + c . I^-1 c), c = r_k x R^T n, so v+ = v- - P n / m, omega+ = -I^-1 c P and the
    # end leaves the sling's sphere at r u.
    spec = body.box(2.0, 0.2, 0.2, 30.0, {'end': (1.0, 0.0, 0.0)})
    a, L = np.array([1.0, 0.0, 0.0]), 2.0
    x0, v0 = np.array([0.3, 0.0, -1.5]), np.array([0.4, 0.1, -0.5])
    sim = _sim([StringSpec('s', tuple(a), L, lifting_point='end')], spec, x0, v0, (1.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
               stepper, r)
    p0 = x0 + np.array([1.0, 0.0, 0.0])
    t_c = brentq(lambda t: float(np.linalg.norm(p0 + v0 * t + 0.5 * GV * t * t - a)) - L, 0.0, 2.0, xtol=1e-15)
    snap = sim.advance_to(t_c + 1e-9)
    (hit,) = [e for e in snap.events if e.kind is EventKind.IMPACT]
    assert hit.string == 's' and hit.t_s == pytest.approx(t_c, abs=1e-10)
    vm = v0 + GV * t_c
    n = (p0 + v0 * t_c + 0.5 * GV * t_c * t_c - a) / L
    u = float(n @ vm)
    minv, c = _effective_inverse_mass(spec, np.eye(3), 0, n)
    P = (1.0 + r) * u / minv
    vp = vm - P * n / spec.mass_kg
    wp = -np.linalg.solve(np.array(spec.inertia_kgm2), c) * P
    assert hit.load_speed_before_mps == pytest.approx(float(np.linalg.norm(vm)), rel=1e-9)
    assert hit.load_speed_after_mps == pytest.approx(float(np.linalg.norm(vp)), rel=1e-9)
    (rd,) = snap.bodies
    assert rd.velocity_mps == pytest.approx(vp, abs=1e-7)
    assert rd.angular_velocity_rps == pytest.approx(wp, abs=1e-7)
    rate = snap.strings[0].rate_mps
    assert rate == pytest.approx(-r * u, abs=1e-6)


@pytest.mark.parametrize('stepper', STEPPERS)
def test_two_slings_catching_at_once_share_one_impulse_problem(stepper):
    # A level bar with its CoG off centre falls onto its two vertical slings, both reaching full length
    # at the same instant: one LCP, G = J M^-1 J^T with the lever arms; here both impulses are positive,
    # so G P = (1 + r) u, solved here with numpy; v+ and omega+ from P.
    rr = 0.3
    spec = body.BodySpec(40.0, ((0.2, 0.0, 0.0), (0.0, 6.0, 0.0), (0.0, 0.0, 6.1)), (0.3, 0.0, 0.0),
                         (body.LiftingPoint('a', (1.0, 0.0, 0.0)), body.LiftingPoint('b', (-1.0, 0.0, 0.0))))
    strings = [StringSpec('sa', (1.0, 0.0, 0.0), 1.5, lifting_point='a'),
               StringSpec('sb', (-1.0, 0.0, 0.0), 1.5, lifting_point='b')]
    x0, v0 = np.array([0.3, 0.0, -1.2]), np.array([0.0, 0.0, -1.0])
    sim = _sim(strings, spec, x0, v0, (1.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0), stepper, rr)
    # both ends at z = -1.2 falling: they reach -1.5 together at the parabola's root
    t_c = (-1.0 + math.sqrt(1.0 + 2.0 * G * 0.3)) / G
    snap = sim.advance_to(t_c + 1e-9)
    hits = [e for e in snap.events if e.kind is EventKind.IMPACT]
    assert len(hits) == 1 and hits[0].t_s == pytest.approx(t_c, abs=1e-10)
    u = 1.0 + G * t_c
    n = np.array([0.0, 0.0, -1.0])
    I = np.array(spec.inertia_kgm2)
    C = np.array([np.cross(spec.arms_m[k], n) for k in range(2)])
    Gm = np.array([[1.0 / spec.mass_kg + C[i] @ np.linalg.solve(I, C[j]) for j in range(2)] for i in range(2)])
    P = np.linalg.solve(Gm, (1.0 + rr) * u * np.ones(2))
    assert (P > 0.0).all()
    vp = u * n - P.sum() * n / spec.mass_kg
    wp = -np.linalg.solve(I, C.T @ P)
    (rd,) = snap.bodies
    assert rd.velocity_mps == pytest.approx(vp, abs=1e-7)
    assert rd.angular_velocity_rps == pytest.approx(wp, abs=1e-7)
    assert [s.rate_mps for s in snap.strings] == pytest.approx([-rr * u, -rr * u], abs=1e-6)


def test_a_body_restarts_from_a_checkpoint_exactly_and_takes_a_new_pose():
    spec = body.box(2.0, 0.2, 0.2, 30.0, {'end': (1.0, 0.0, 0.0), 'mid': (0.0, 0.0, 0.1)})
    strings = [StringSpec('s', (1.0, 0.0, 0.0), 2.0, lifting_point='end'),
               StringSpec('t', (0.0, 0.3, 0.5), 2.2, lifting_point='mid')]
    a = _sim(strings, spec, (0.3, 0.0, -1.5), (0.4, 0.1, -0.5), (1.0, 0.0, 0.0, 0.0), (0.2, -0.1, 0.4), 'kernel', 0.4)
    a.advance_to(0.5)
    cp = a.checkpoint()
    assert len(cp.body_q_omega) == 7
    end_a = a.advance_to(1.2)
    b = _sim(strings, spec, (0.0, 0.0, -1.0), (0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 'kernel', 0.4)
    b.restart_from(cp)
    end_b = b.advance_to(1.2)
    assert end_a.bodies == end_b.bodies and end_a.tensions_n == end_b.tensions_n and end_a.events == end_b.events
    q = _wxyz(Rotation.from_rotvec([0.1, 0.2, 0.3]))
    b.set_points_state({'load': ((0.2, 0.0, -1.4), (0.0, 0.0, 0.0), tuple(q), (0.0, 0.0, 1.0))})
    (rd,) = b.snapshot().bodies
    assert rd.orientation_wxyz == pytest.approx(q, abs=1e-15) and rd.angular_velocity_rps == pytest.approx(
        (0.0, 0.0, 1.0), abs=1e-15)
