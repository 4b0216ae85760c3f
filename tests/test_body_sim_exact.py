"""Issue 14 item 5 through the simulation the node and ``simulate`` run: a rigid body as the load of
``physics/network.py``'s NetworkSimulation against closed forms computed here, independently of
physics/body.py and physics/statics.py (inertias, statics, impulses written out in this file).

(a) a body whose strings all end on a lifting point at its CoG is today's point load: the same events
    and tensions as ``Simulation`` (one string: a catch, a swing, a slack and a re-catch; the V with
    impacts at its switches), its attitude the torque-free one;
(d) a box on four splayed slings with its CoG off the lifting points' centre: the rest attitude and the
    four tensions against the 10 balance and closure equations solved here (rigid and elastic slings);
(e) a bar hanging from one end struck by a sling snatch at the other: the impulse is the effective
    mass 1 / (1/m + r^2/I) times the approach speed (times 1 + restitution);
(f) the quaternion's norm within 1e-12 of one over a long irregular-sea run of the davit boat on its
    hook rig (the 1-hour run on four elastic slings is tests/test_physics_body_network*.py's).
The pendulums (double pendulum, bifilar, trifilar) are in tests/test_body_sim_pendulums.py.

(a), (d), (e) run on both of NetworkSimulation's steppers (the compiled kernel, the scipy path).
Tolerances: the network integrates at rtol = atol = 1e-12 (its default), the point-load core likewise,
so states and event times agree to ~1e-9 and tensions to ~1e-7 of their scale over a few seconds
(the point-load test of tests/test_physics_network.py, same reasoning); statics are exact to the
solvers' round-off (1e-9 of the weight leaves room for the constraint projection's 1e-12 m)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from multistring_sim.physics import geometry
from multistring_sim.physics.body import BodySpec, LiftingPoint
from multistring_sim.physics.geometry import Geometry, StringSpec
from multistring_sim.physics.kinematics import FixedSupport
from multistring_sim.physics.model import ElasticStrings, EventKind, RigidStrings, Scenario
from multistring_sim.physics.network import NetworkSimulation
from multistring_sim.physics.simulation import Simulation

G = 9.81
#: Both ways NetworkSimulation steps a smooth segment: the compiled kernel and the scipy path.
STEPPERS = ['kernel', 'scipy']


# ------------------------------------------------------------------------------ helpers (shared)

def box_inertia(m: float, lx: float, ly: float, lz: float) -> tuple[tuple[float, float, float], ...]:
    """The uniform box's inertia about its centre, m/12 diag(ly^2 + lz^2, lx^2 + lz^2, lx^2 + ly^2)."""
    return ((m * (ly * ly + lz * lz) / 12.0, 0.0, 0.0), (0.0, m * (lx * lx + lz * lz) / 12.0, 0.0),
            (0.0, 0.0, m * (lx * lx + ly * ly) / 12.0))


def body_scenario(spec: BodySpec, strings: Sequence[tuple[str, Sequence[float], float, str]], cog_m: Sequence[float],
                  q_wxyz: Sequence[float] | None = (1.0, 0.0, 0.0, 0.0), v_mps: Sequence[float] = (0.0, 0.0, 0.0),
                  w_rps: Sequence[float] = (0.0, 0.0, 0.0), law: RigidStrings | ElasticStrings | None = None,
                  ) -> Scenario:
    """A body hung from anchors by strings (name, anchor, length, lifting point), its CoG at cog_m."""
    specs = tuple(StringSpec(name, (float(a[0]), float(a[1]), float(a[2])), float(L), lifting_point=lp)
                  for name, a, L, lp in strings)
    cog = (float(cog_m[0]), float(cog_m[1]), float(cog_m[2]))
    geo = Geometry('custom', specs, cog)
    return Scenario(geo, spec.mass_kg, law or RigidStrings(0.0), initial_position_m=cog,
                    initial_velocity_mps=tuple(map(float, v_mps)),  # type: ignore[arg-type]
                    gravity_mps2=G, body=spec,
                    initial_orientation_wxyz=None if q_wxyz is None else tuple(map(float, q_wxyz)),  # type: ignore
                    initial_angular_velocity_rps=tuple(map(float, w_rps)))  # type: ignore[arg-type]


def rotation_of(reading) -> Rotation:
    """The body's attitude (body -> support) from a BodyReading, by scipy (x, y, z, w order)."""
    w, x, y, z = reading.orientation_wxyz
    return Rotation.from_quat([x, y, z, w])


def point_of(reading, p_body: Sequence[float], cog_body: Sequence[float]) -> np.ndarray:
    """Where the body point p (body frame) is: CoG + R (p - c)."""
    return np.asarray(reading.position_m) + rotation_of(reading).apply(np.subtract(p_body, cog_body))


# ------------------------------------------------------------------------------ (a) = the point load

def _events(snaps) -> list[tuple[float, EventKind, str | None]]:
    return [(e.t_s, e.kind, e.string) for s in snaps for e in s.events]


def _run(sim, times):
    return [sim.advance_to(t) for t in times]


def _compare_with_point_load(body_scen: Scenario, point_scen: Scenario, t_end: float, spin_rps: float,
                             stepper: str) -> None:
    times = np.linspace(0.0, t_end, 61)
    body = NetworkSimulation(body_scen, FixedSupport(G), stepper=stepper)
    ref = Simulation(point_scen, FixedSupport(G))
    first = [body.snapshot()]
    a, b = first + _run(body, times[1:]), _run(ref, times)
    ev_a, ev_b = _events(a), _events(b)
    assert [e[1:] for e in ev_a] == [e[1:] for e in ev_b]
    assert np.allclose([e[0] for e in ev_a], [e[0] for e in ev_b], rtol=0.0, atol=1e-9)
    spec = body_scen.body
    assert spec is not None
    for sa, sb in zip(a, b, strict=True):
        (reading,) = sa.bodies
        assert sa.position_m == reading.position_m and sa.velocity_mps == reading.velocity_mps
        assert np.allclose(sa.position_m, sb.position_m, rtol=0.0, atol=1e-9)
        assert np.allclose(sa.velocity_mps, sb.velocity_mps, rtol=0.0, atol=1e-8)
        assert sa.tensions_n == pytest.approx(sb.tensions_n, rel=1e-7, abs=1e-7 * spec.mass_kg * G)
        assert [s.taut for s in sa.strings] == [s.taut for s in sb.strings]
        # no torque about the CoG: the spin about the vertical principal axis is steady, R = Rot(z, w t)
        expect = Rotation.from_rotvec([0.0, 0.0, spin_rps * sa.t_s])
        assert (rotation_of(reading) * expect.inv()).magnitude() < 1e-9
        assert np.allclose(reading.angular_velocity_rps, (0.0, 0.0, spin_rps), rtol=0.0, atol=1e-12)
    assert len(ev_b) >= 3


@pytest.mark.parametrize('stepper', STEPPERS)
def test_a_body_on_one_string_through_its_cog_is_the_point_load(stepper):
    # the load starts inside the string's reach moving sideways: free flight, a plastic catch, a swing
    # above the horizontal, slack, free flight, a second catch (Simulation's events, located to 1e-9 s)
    m = 3.0
    cog = (0.05, -0.02, 0.1)
    spec = BodySpec(m, ((0.3, 0.0, 0.0), (0.0, 0.4, 0.0), (0.0, 0.0, 0.5)), cog, (LiftingPoint('c', cog),))
    x0, v0 = (0.0, 0.0, -0.95), (5.0, 1.0, 0.0)
    scen = body_scenario(spec, [('s1', (0.0, 0.0, 0.0), 1.0, 'c')], x0, v_mps=v0, w_rps=(0.0, 0.0, 0.7))
    point = Scenario(geometry.custom(['s1'], [(0.0, 0.0, 0.0)], [1.0]), m, RigidStrings(0.0), initial_position_m=x0,
                     initial_velocity_mps=v0, gravity_mps2=G)
    _compare_with_point_load(scen, point, 2.5, 0.7, stepper)


@pytest.mark.parametrize('stepper', STEPPERS)
@pytest.mark.parametrize('r', [0.0, 0.5])
def test_a_body_on_a_v_with_its_strings_at_the_cog_is_the_point_load(r, stepper):
    # the V of tests/test_physics_network.py swinging with impacts at every switch, the load a body of
    # finite size whose lifting point (both strings') is its CoG: its inertia never enters
    geo = geometry.two_string(30.0, 1.0)
    m = 2.0
    spec = BodySpec(m, box_inertia(m, 0.4, 0.3, 0.2), (0.0, 0.0, 0.0), (LiftingPoint('c', (0.0, 0.0, 0.0)),))
    v0 = (0.9, 0.2, 0.0)
    strings = [(s.name, s.anchor_m, s.rest_length_m, 'c') for s in geo.strings]
    scen = body_scenario(spec, strings, geo.rest_point_m, v_mps=v0, law=RigidStrings(r))
    point = Scenario(geo, m, RigidStrings(r), initial_velocity_mps=v0, gravity_mps2=G)
    _compare_with_point_load(scen, point, 0.6, 0.0, stepper)


# ------------------------------------------------------------------------------ (d) static tilt

#: A box 1.6 x 1.0 x 0.6 m of 120 kg, its CoG 0.25 m forward, 0.1 m to starboard and 0.1 m low; lifting
#: points at its top corners, slings of 1.5 m converging to anchors 0.1 m either side of the centre line.
BOX_M = 120.0
BOX_COG = (0.25, -0.1, -0.1)
BOX_POINTS = {'fs': (0.7, -0.4, 0.3), 'as': (-0.7, -0.4, 0.3), 'ap': (-0.7, 0.4, 0.3), 'fp': (0.7, 0.4, 0.3)}
BOX_ANCHORS = {'fs': (0.1, -0.1, 0.0), 'as': (-0.1, -0.1, 0.0), 'ap': (-0.1, 0.1, 0.0), 'fp': (0.1, 0.1, 0.0)}
SLING_M = 1.5


def _box_spec() -> BodySpec:
    # a uniform box about its centre, shifted to the CoG (parallel axes: I_c = I_0 - m (|c|^2 1 - c c^T))
    c = np.array(BOX_COG)
    inertia = np.array(box_inertia(BOX_M, 1.6, 1.0, 0.6)) - BOX_M * (c @ c * np.eye(3) - np.outer(c, c))
    return BodySpec(BOX_M, tuple(map(tuple, inertia)), BOX_COG,  # type: ignore[arg-type]
                    tuple(LiftingPoint(k, p) for k, p in BOX_POINTS.items()))


def _box_statics(ea_n: float | None) -> tuple[np.ndarray, Rotation, np.ndarray]:
    """The hanging box's rest: CoG, attitude and the four tensions from the six balance equations
    (sum T_i n_i = m g e_z, sum r_i x T_i n_i = 0; n_i from the lifting point to its anchor) and the four
    closures |a_i - p_i| = L (1 + T_i / EA) (inextensible: EA = None), by least squares from level."""
    names = list(BOX_POINTS)
    arms = np.array([np.subtract(BOX_POINTS[k], BOX_COG) for k in names])
    anchors = np.array([BOX_ANCHORS[k] for k in names])
    w = BOX_M * G

    def parts(z):
        x, R = z[0:3], Rotation.from_rotvec(z[3:6])
        T = z[6:10] * w
        p = x + R.apply(arms)
        d = anchors - p
        dist = np.linalg.norm(d, axis=1)
        n = d / dist[:, None]
        return x, R, T, p, n, dist

    def residual(z):
        x, R, T, p, n, dist = parts(z)
        force = (T[:, None] * n).sum(axis=0) - np.array([0.0, 0.0, w])
        torque = np.cross(p - x, T[:, None] * n).sum(axis=0)
        stretch = 1.0 if ea_n is None else 1.0 + T / ea_n
        return np.concatenate([force / w, torque / w, dist - SLING_M * stretch])

    z0 = np.concatenate([[0.0, 0.0, -1.87], np.zeros(3), np.full(4, 0.25)])
    sol = least_squares(residual, z0, xtol=1e-15, ftol=1e-15, gtol=1e-15)
    assert np.abs(sol.fun).max() < 1e-13
    x, R, T, _, _, _ = parts(sol.x)
    assert T.min() > 0.05 * w  # every sling carries: the rest of the taut set of four
    return x, R, T


@pytest.mark.parametrize('stepper', STEPPERS)
@pytest.mark.parametrize('law', ['rigid', 'elastic'])
def test_a_box_with_its_cog_offset_rests_tilted_with_the_tensions_of_its_statics(law, stepper):
    ea = 2.0e5 if law == 'elastic' else None
    x, R, T = _box_statics(ea)
    tilt = math.degrees(math.acos(R.apply([0.0, 0.0, 1.0])[2]))
    assert tilt > 5.0  # the offset CoG tilts it (6.6 deg rigid)
    spec = _box_spec()
    xyzw = R.as_quat()
    strings = [(k, BOX_ANCHORS[k], SLING_M, k) for k in BOX_POINTS]
    strength = RigidStrings(0.0) if ea is None else ElasticStrings(ea, 0.3)
    sim = NetworkSimulation(body_scenario(spec, strings, x, (xyzw[3], *xyzw[:3]), law=strength), FixedSupport(G),
                            stepper=stepper)
    w = BOX_M * G
    for t in (0.0, 2.0, 10.0):
        snap = sim.advance_to(t)
        (reading,) = snap.bodies
        # held there: the statics' pose is the simulation's equilibrium (a wrong lever arm, inertia
        # frame or tension would accelerate it) ...
        assert np.allclose(reading.position_m, x, rtol=0.0, atol=1e-9)
        assert (rotation_of(reading) * R.inv()).magnitude() < 1e-9
        assert np.abs(reading.velocity_mps).max() < 1e-9 and np.abs(reading.angular_velocity_rps).max() < 1e-9
        # ... with the statics' four tensions, and every sling's length from anchor to lifting point
        assert [snap.tensions_n[k] for k in BOX_POINTS] == pytest.approx(list(T), rel=1e-9, abs=1e-9 * w)
        for s in snap.strings:
            expect = SLING_M * (1.0 if ea is None else 1.0 + snap.tensions_n[s.name] / ea)
            assert s.length_m == pytest.approx(expect, abs=1e-9)
            assert math.dist(point_of(reading, BOX_POINTS[s.name], BOX_COG), BOX_ANCHORS[s.name]) == \
                pytest.approx(s.length_m, abs=1e-12)


def test_a_box_started_without_an_attitude_starts_at_the_rest_of_its_statics():
    # Scenario.initial_orientation_wxyz None: the rest attitude (statics.body_rest), which must be the
    # independent statics' (the CoG given as the statics' CoG)
    x, R, T = _box_statics(None)
    strings = [(k, BOX_ANCHORS[k], SLING_M, k) for k in BOX_POINTS]
    sim = NetworkSimulation(body_scenario(_box_spec(), strings, x, None), FixedSupport(G))
    snap = sim.advance_to(1.0)
    (reading,) = snap.bodies
    assert np.allclose(reading.position_m, x, rtol=0.0, atol=1e-9)
    assert (rotation_of(reading) * R.inv()).magnitude() < 1e-9
    assert [snap.tensions_n[k] for k in BOX_POINTS] == pytest.approx(list(T), rel=1e-9, abs=1e-9 * BOX_M * G)


# ------------------------------------------------------------------------------ (e) the sling snatch

#: A bar of 40 kg, 0.1 x 0.1 x 2 m along z: I_yy = m (0.1^2 + 2^2) / 12 about its centre; a vertical
#: string of 2 m from its top end to an anchor above, a horizontal sling from its bottom end to an
#: anchor 1 m aft (-x).  Swinging about its top end at Om = -1.5 rad/s (about y), the bottom end moves
#: forward (+x) at u = 3 m/s, the top end not at all.
BAR_M, BAR_A, BAR_H, OM = 40.0, 0.1, 2.0, -1.5


def _bar(sling_m: float, r: float) -> tuple[Scenario, float, float]:
    spec = BodySpec(BAR_M, box_inertia(BAR_M, BAR_A, BAR_A, BAR_H), (0.0, 0.0, 0.0),
                    (LiftingPoint('top', (0.0, 0.0, BAR_H / 2)), LiftingPoint('bottom', (0.0, 0.0, -BAR_H / 2))))
    cog = (0.0, 0.0, -3.0)
    strings = [('top', (0.0, 0.0, -3.0 + BAR_H / 2 + 2.0), 2.0, 'top'),
               ('bottom', (-1.0, 0.0, -3.0 - BAR_H / 2), sling_m, 'bottom')]
    v = (-OM * BAR_H / 2, 0.0, 0.0)
    scen = body_scenario(spec, strings, cog, v_mps=v, w_rps=(0.0, OM, 0.0), law=RigidStrings(r))
    i_yy = BAR_M * (BAR_A ** 2 + BAR_H ** 2) / 12.0
    m_eff = 1.0 / (1.0 / BAR_M + (BAR_H / 2) ** 2 / i_yy)
    return scen, m_eff, -OM * BAR_H


@pytest.mark.parametrize('stepper', STEPPERS)
@pytest.mark.parametrize('r', [0.0, 0.3, 1.0])
def test_a_sling_snatch_on_a_hanging_bar_takes_the_effective_mass_impulse(r, stepper):
    # the sling at full length at t = 0 with its end separating at u: the impulse P = (1 + r) m_eff u
    # along it, m_eff = 1 / (1/m + r_arm^2 / I_yy) (r_arm = 1 m, perpendicular to the sling); the top
    # string's row is orthogonal to the sling's in M^-1 (it takes nothing): the CoG's velocity jumps by
    # -P/m along x, the spin by +P r_arm / I_yy about y; the bottom end leaves at -r u
    scen, m_eff, u = _bar(1.0, r)
    sim = NetworkSimulation(scen, FixedSupport(G), stepper=stepper)
    snap = sim.snapshot()
    assert [(e.kind, e.string) for e in snap.events if e.kind is EventKind.IMPACT] == [(EventKind.IMPACT, 'bottom')]
    (b,) = snap.bodies
    P = (1.0 + r) * m_eff * u
    i_yy = BAR_M * (BAR_A ** 2 + BAR_H ** 2) / 12.0
    assert np.allclose(b.velocity_mps, (u / 2 - P / BAR_M, 0.0, 0.0), rtol=0.0, atol=1e-12)
    assert np.allclose(b.angular_velocity_rps, (0.0, OM + P * (BAR_H / 2) / i_yy, 0.0), rtol=0.0, atol=1e-12)
    bottom_speed = b.velocity_mps[0] - b.angular_velocity_rps[1] * (BAR_H / 2)  # v + w x (0, 0, -h/2), along x
    assert bottom_speed == pytest.approx(-r * u, abs=1e-12)
    e0 = 0.5 * BAR_M * (u / 2) ** 2 + 0.5 * i_yy * OM ** 2
    e1 = 0.5 * BAR_M * float(np.dot(b.velocity_mps, b.velocity_mps)) + 0.5 * i_yy * b.angular_velocity_rps[1] ** 2
    assert e0 - e1 == pytest.approx(0.5 * (1.0 - r * r) * m_eff * u * u, rel=1e-12, abs=1e-12 * e0)


@pytest.mark.parametrize('stepper', STEPPERS)
def test_a_located_sling_snatch_takes_the_effective_mass_impulse_of_its_approach_speed(stepper):
    # the sling 5 mm slack at t = 0: it snatches at a located instant t_e; the state just before it
    # (a second run stopped at t_e - eps) gives the approach speed, the state at t_e + 1e-9 s the jump.
    # Over eps = 1e-7 s the smooth forces change the velocities by ~g eps = 1e-6 m/s: the tolerance 1e-5.
    r = 0.4
    scen, m_eff, _ = _bar(1.005, r)
    first = NetworkSimulation(scen, FixedSupport(G), stepper=stepper)
    hits = [e for e in first.advance_to(0.05).events if e.kind is EventKind.IMPACT and e.string == 'bottom']
    assert len(hits) == 1
    t_e = hits[0].t_s
    assert 0.001 < t_e < 0.003
    sim = NetworkSimulation(scen, FixedSupport(G), stepper=stepper)
    (pre,) = sim.advance_to(t_e - 1e-7).bodies
    snap = sim.advance_to(t_e + 1e-9)   # (this run locates its event to round-off of t_e too)
    # the one impulse at t_e is the sling's (the bar's rebound then lets the top string go slack: r > 0)
    assert [(e.kind, e.string) for e in snap.events if e.kind is EventKind.IMPACT] == [(EventKind.IMPACT, 'bottom')]
    assert snap.events[0].t_s == pytest.approx(t_e, abs=1e-12)
    (post,) = snap.bodies
    anchor = np.array(scen.geometry.strings[1].anchor_m)

    def end_state(rd):
        p = point_of(rd, (0.0, 0.0, -BAR_H / 2), (0.0, 0.0, 0.0))
        v = np.asarray(rd.velocity_mps) + np.cross(rd.angular_velocity_rps, p - np.asarray(rd.position_m))
        return p, v
    p0, v0 = end_state(pre)
    n = (p0 - anchor) / np.linalg.norm(p0 - anchor)
    u = float(n @ v0)
    arm = p0 - np.asarray(pre.position_m)
    i_body = np.diag(box_inertia(BAR_M, BAR_A, BAR_A, BAR_H)).astype(float)
    R = rotation_of(pre).as_matrix()
    i_inv = R @ np.diag(1.0 / i_body) @ R.T   # support axes
    c = np.cross(arm, n)
    m_eff_here = 1.0 / (1.0 / BAR_M + float(c @ i_inv @ c))
    assert m_eff_here == pytest.approx(m_eff, rel=1e-3)  # the bar has barely turned
    P = (1.0 + r) * m_eff_here * u
    dv = np.subtract(post.velocity_mps, pre.velocity_mps)
    assert np.allclose(dv, -P * n / BAR_M, rtol=0.0, atol=1e-5 * abs(P) / BAR_M)
    dw = np.subtract(post.angular_velocity_rps, pre.angular_velocity_rps)
    assert np.allclose(dw, -P * (i_inv @ c), rtol=0.0, atol=1e-5 * abs(P) * float(np.abs(i_inv @ c).max()))
    _, v1 = end_state(post)
    assert float(n @ v1) == pytest.approx(-r * u, abs=1e-5 * u)


# ------------------------------------------------------------------------------ (f) the quaternion's norm

def test_quaternion_norm_stays_within_1e_12_of_one_over_ten_minutes_of_irregular_sea_on_the_hook_rig():
    # config/davit_rescue_boat_body.yaml (1.5 t boat, fall, 35 kg hook, four slings to bow and stern,
    # rigid) in a JONSWAP sea (Hs 2.5 m, Tp 9 s, 30 deg off the bow) through the davit vessel's RAOs, the
    # integrator as the scenario has it: the quaternion as integrated (the checkpoint's, not the
    # snapshot's normalised reading), every 0.1 s for 600 s, stays a unit quaternion to round-off (the
    # projection at every step end); the boat pitches in the sea (it is not at rest)
    from multistring_sim.app.offline import make_simulation
    from multistring_sim.app.scenario import load_scenario_mapping, scenario_from_mapping
    raw = load_scenario_mapping(Path(__file__).resolve().parents[1] / 'config' / 'davit_rescue_boat_body.yaml')
    raw['support'] = {'profile': 'irregular_sea', 'hs_m': 2.5, 'tp_s': 9.0, 'heading_deg': 150.0, 'seed': 3,
                      'n_frequencies': 128, 'rao_table': 'davit_vessel', 'lever_arm_m': [-12.0, 7.0, 10.0]}
    cfg = scenario_from_mapping(raw)
    run = make_simulation(cfg.scenario, cfg.motion, cfg.settings)
    worst, pitch = 0.0, 0.0
    for k in range(1, 6001):
        snap = run.advance_to(0.1 * k)
        q = np.array(run.sim.checkpoint().body_q_omega[:4])
        worst = max(worst, abs(math.sqrt(float(q @ q)) - 1.0))
        pitch = max(pitch, (rotation_of(snap.bodies[0]) * Rotation.from_quat(
            [*cfg.body.rest.orientation_wxyz[1:], cfg.body.rest.orientation_wxyz[0]]).inv()).magnitude())
    assert run.t_s == pytest.approx(600.0)
    assert worst <= 1e-12
    assert pitch > math.radians(0.5)
