"""A rigid body as the load of the rigging network (physics/network.py with ``Scenario.body``; issue 14),
against the point load, the body's statics and closed forms computed independently here.

Tolerances: the integrator runs at rtol = atol = 1e-12 (DOP853 on the kernel and on the scipy path), so
states and event times agree to ~1e-9 over a few seconds and energies to ~1e-9 of their scale; the
tensions of rigid strings at a given state are algebraic (the solve of G T = b), so they match a closed
form at the simulation's own state to round-off (1e-12 relative); the statics are solved to 1e-10."""

from __future__ import annotations

import math

import numpy as np
import pytest

from multistring_sim.errors import ConfigError
from multistring_sim.physics import body, geometry, statics
from multistring_sim.physics.geometry import Geometry, StringSpec
from multistring_sim.physics.kinematics import FixedSupport
from multistring_sim.physics.model import ElasticStrings, EventKind, Mode, RigidStrings, Scenario
from multistring_sim.physics.network import NetworkSimulation
from multistring_sim.physics.simulation import Simulation

G = 9.81
STEPPERS = ('kernel', 'scipy')


def _one_string(length_m: float = 2.0) -> Geometry:
    return Geometry('custom', (StringSpec('s1', (0.0, 0.0, 0.0), length_m, lifting_point='c'),), (0.0, 0.0, -length_m))


def _box_at_cog(mass_kg: float = 10.0) -> body.BodySpec:
    return body.box(1.0, 0.5, 0.3, mass_kg, {'c': (0.0, 0.0, 0.0)})


def _four_slings(cog_m: tuple[float, float, float] = (0.15, -0.05, 0.0)) -> tuple[Geometry, body.BodySpec]:
    """A 2 x 1 x 0.6 m box of 200 kg, CoG offset, on four slings from anchors above its corners, splayed."""
    corners = {'p1': (1.0, -0.5, 0.3), 'p2': (-1.0, -0.5, 0.3), 'p3': (-1.0, 0.5, 0.3), 'p4': (1.0, 0.5, 0.3)}
    spec = body.BodySpec(200.0, ((200.0 / 12 * (1.0 + 0.36), 0.0, 0.0), (0.0, 200.0 / 12 * (4.0 + 0.36), 0.0),
                                 (0.0, 0.0, 200.0 / 12 * 5.0)), cog_m,
                         tuple(body.LiftingPoint(k, v) for k, v in corners.items()))
    anchors = {'p1': (1.4, -0.8, 2.5), 'p2': (-1.3, -0.7, 2.5), 'p3': (-1.2, 0.9, 2.5), 'p4': (1.5, 0.6, 2.5)}
    strings = tuple(StringSpec(f's{k[1]}', anchors[k], math.dist(anchors[k], corners[k]) + 0.01 * int(k[1]),
                               lifting_point=k) for k in corners)
    return Geometry('custom', strings, (0.0, 0.0, 0.0)), spec


def _events(snap) -> list[tuple[float, EventKind, str | None]]:
    return [(e.t_s, e.kind, e.string) for e in snap.events]


@pytest.mark.parametrize('stepper', STEPPERS)
def test_a_body_on_one_string_through_its_cog_is_the_point_load(stepper):
    # The lifting point at the CoG: no lever arm, no torque, so the body's CoG is the point load
    # exactly (G = 1/m, the same b); its attitude never changes.  Against Simulation (the point-load
    # core): the same events over the first catches (before Simulation's accumulation limits), the
    # states to the integrator's tolerance; the rigid tension at the body's own state is the closed form
    # T = m (|v|^2 / L - g . n) to round-off.
    m, L = 10.0, 2.0
    kw = dict(initial_position_m=(0.5, 0.0, -1.5), initial_velocity_mps=(0.0, 1.0, 0.5), gravity_mps2=G)
    sim = NetworkSimulation(Scenario(_one_string(L), m, RigidStrings(0.5), body=_box_at_cog(m),
                                     initial_orientation_wxyz=(1.0, 0.0, 0.0, 0.0), **kw), FixedSupport(G),
                            stepper=stepper)
    ref = Simulation(Scenario(geometry.custom(['s1'], [(0.0, 0.0, 0.0)], [L]), m, RigidStrings(0.5), **kw),
                     FixedSupport(G))
    a, b = sim.advance_to(0.7), ref.advance_to(0.7)
    assert sim.on_kernel is (stepper == 'kernel')
    ea, eb = _events(a), _events(b)
    assert [e[1:] for e in ea] == [e[1:] for e in eb] and [e[1] for e in ea].count(EventKind.IMPACT) == 2
    assert np.allclose([e[0] for e in ea], [e[0] for e in eb], rtol=0, atol=1e-9)
    assert np.allclose(a.position_m + a.velocity_mps, b.position_m + b.velocity_mps, rtol=0, atol=1e-8)
    assert a.tensions_n == pytest.approx(b.tensions_n, rel=1e-7)
    a = sim.advance_to(2.0)  # caught for good (the chain of rebounds ends at the chatter limit)
    x, v = np.array(a.position_m), np.array(a.velocity_mps)
    n = x / np.linalg.norm(x)
    assert a.strings[0].length_m == pytest.approx(L, abs=1e-12) and a.strings[0].taut
    assert a.tensions_n["s1"] == pytest.approx(m * (v @ v / L - G * n[2]), rel=1e-12)
    (rd,) = a.bodies
    assert rd.name == 'load' and rd.position_m == a.position_m and rd.velocity_mps == a.velocity_mps
    assert rd.orientation_wxyz == (1.0, 0.0, 0.0, 0.0) and rd.angular_velocity_rps == (0.0, 0.0, 0.0)
    assert a.points[0].position_m == a.position_m and a.mode is Mode.SWING


@pytest.mark.parametrize('strings', [RigidStrings(0.0), ElasticStrings(5e7, 0.0)], ids=['rigid', 'elastic'])
@pytest.mark.parametrize('stepper', STEPPERS)
def test_a_body_left_at_its_rest_pose_stays_there_with_the_statics_tensions(stepper, strings):
    # No initial pose given: the rest of statics.body_rest (solved apart from the dynamics).  Held there
    # by its four splayed slings (CoG offset: the box hangs tilted), it stays still: pose to 1e-9, the
    # tensions the statics' (1e-8 relative), each string's length anchor to lifting point.
    geo, spec = _four_slings()
    scen = Scenario(geo, spec.mass_kg, strings, gravity_mps2=G, body=spec)
    rest = statics.body_rest(scen)
    sim = NetworkSimulation(scen, FixedSupport(G), stepper=stepper)
    snap = sim.advance_to(2.0)
    (rd,) = snap.bodies
    assert rd.position_m == pytest.approx(rest.position_m, abs=1e-9)
    q, q0 = np.array(rd.orientation_wxyz), np.array(rest.orientation_wxyz)
    assert min(np.abs(q - q0).max(), np.abs(q + q0).max()) < 1e-9
    assert body.tilt_rad((1.0, 0.0, 0.0, 0.0), q) > math.radians(1.0)  # hangs tilted
    for name, T in rest.tensions_n.items():
        assert snap.tensions_n[name] == pytest.approx(T, rel=1e-8, abs=1e-8 * spec.mass_kg * G)
    R = body.rotation_matrix(q)
    for s, reading in zip(geo.strings, snap.strings, strict=True):
        p = np.array(rd.position_m) + R @ spec.arms_m[spec.point_index(s.lifting_point)]
        assert reading.length_m == pytest.approx(math.dist(s.anchor_m, p), abs=1e-12)
    assert snap.mode is Mode.REST and not snap.events


@pytest.mark.parametrize('stepper', STEPPERS)
def test_a_body_swinging_and_turning_on_undamped_elastic_slings_conserves_its_energy(stepper):
    # Kinetic (translation and rotation) + gravity + strain energy, fixed support, no damping: constant to
    # the integrator's tolerance while the slings go slack and taut again.
    geo, spec = _four_slings()
    scen = Scenario(geo, spec.mass_kg, ElasticStrings(2e6, 0.0), gravity_mps2=G, body=spec)
    rest = statics.body_rest(scen)
    sim = NetworkSimulation(scen, FixedSupport(G), stepper=stepper)
    sim.set_points_state({'load': (rest.position_m, (0.6, -0.3, 1.2), rest.orientation_wxyz, (0.4, -0.8, 0.5))})
    e0 = sim.energy_j()
    kinds = set()
    for k in range(1, 31):
        snap = sim.advance_to(0.1 * k)
        kinds |= {e.kind for e in snap.events}
        assert abs(sim.energy_j() - e0) < 1e-9 * spec.mass_kg * G * 3.0
    assert {EventKind.SLACK, EventKind.IMPACT} <= kinds


def test_the_kernel_and_the_scipy_path_agree_on_a_body_with_impacts_and_slack_slings():
    # A bar on two rigid slings (one at its end, one near its middle), thrown and spinning: catches with
    # lever arms (r = 0.4), rebounds, slack; both steppers give the same events and states.
    spec = body.box(2.0, 0.2, 0.2, 30.0, {'end': (1.0, 0.0, 0.0), 'mid': (0.0, 0.0, 0.1)})
    strings = (StringSpec('s', (1.0, 0.0, 0.0), 2.0, lifting_point='end'),
               StringSpec('t', (0.0, 0.3, 0.5), 2.2, lifting_point='mid'))
    out = []
    for stepper in STEPPERS:
        scen = Scenario(Geometry('custom', strings, (0.3, 0.0, -1.5)), 30.0, RigidStrings(0.4),
                        initial_position_m=(0.3, 0.0, -1.5), initial_velocity_mps=(0.4, 0.1, -0.5), gravity_mps2=G,
                        body=spec, initial_orientation_wxyz=(1.0, 0.0, 0.0, 0.0),
                        initial_angular_velocity_rps=(0.2, -0.1, 0.4))
        sim = NetworkSimulation(scen, FixedSupport(G), stepper=stepper)
        e0 = sim.energy_j()
        snap = sim.advance_to(0.4)
        assert sim.energy_j() < e0 - 1.0  # the catches take energy
        out.append((_events(snap), snap))
    (ea, a), (eb, b) = out
    assert [e[1:] for e in ea] == [e[1:] for e in eb] and len(ea) >= 4
    assert np.allclose([e[0] for e in ea], [e[0] for e in eb], rtol=0, atol=1e-9)
    assert np.allclose(a.position_m + a.velocity_mps, b.position_m + b.velocity_mps, rtol=0, atol=1e-8)
    assert np.allclose(a.bodies[0].orientation_wxyz + a.bodies[0].angular_velocity_rps,
                       b.bodies[0].orientation_wxyz + b.bodies[0].angular_velocity_rps, rtol=0, atol=1e-8)


def test_body_scenarios_are_validated():
    geo, spec = _four_slings()
    Scenario(geo, spec.mass_kg, body=spec)
    bad = Geometry('custom', (*geo.strings[:3], StringSpec('s4', (0.0, 0.0, 3.0), 3.0)), (0.0, 0.0, 0.0))
    with pytest.raises(ConfigError, match='s4.lifting_point'):
        Scenario(bad, spec.mass_kg, body=spec)
    bad = Geometry('custom', (*geo.strings[:3], StringSpec('s4', (0.0, 0.0, 3.0), 3.0, lifting_point='p9')),
                   (0.0, 0.0, 0.0))
    with pytest.raises(ConfigError, match="lifting points p1, p2, p3, p4"):
        Scenario(bad, spec.mass_kg, body=spec)
    with pytest.raises(ConfigError, match='mass_kg'):
        Scenario(geo, spec.mass_kg + 1.0, body=spec)
    with pytest.raises(ConfigError, match='lifting_point'):
        Scenario(geo, spec.mass_kg)  # lifting points on a point load
    with pytest.raises(ConfigError, match='orientation_wxyz'):
        Scenario(geo, spec.mass_kg, body=spec, initial_orientation_wxyz=(0.0, 0.0, 0.0, 0.0))
    with pytest.raises(ConfigError, match='orientation_wxyz'):
        Scenario(geometry.two_string(30.0, 1.0), 2.0, initial_orientation_wxyz=(1.0, 0.0, 0.0, 0.0))
