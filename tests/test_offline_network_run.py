"""app.offline.NetworkRun's restart path (the node's re-anchor and failure restart call it as they call
Simulation's): state_vector, restart_from (a state vector or a snapshot, at a later time, the gap not
integrated), reset_to_rest (every free node at its rest for the paid-out lengths of then)."""

from __future__ import annotations

import numpy as np
import pytest

from multistring_sim.app.offline import NetworkRun, make_simulation
from multistring_sim.app.scenario import scenario_from_mapping
from multistring_sim.errors import ConfigError

G, M, MH = 9.81, 200.0, 20.0


def _hook_run(winch: bool = False) -> NetworkRun:
    raw = {'geometry': {'preset': 'hook', 'fall_length_m': 2.0, 'hook_mass_kg': MH,
                        'slings': [{'name': 's1', 'length_m': 1.0}, {'name': 's2', 'length_m': 1.0}]},
           'mass_kg': M, 'strings': {'model': 'rigid'}, 'initial': {'position_m': [0.3, 0.0, -2.95]},
           'gravity_mps2': G}
    if winch:
        raw['geometry'] = {**raw['geometry'], 'fall_winch': 'w'}
        del raw['geometry']['fall_length_m']
        raw['winches'] = [{'name': 'w', 'initial_paid_out_m': 2.0, 'speed_limit_mps': 0.5, 'accel_limit_mps2': 1.0,
                           'commands': [{'t_s': 0.0, 'speed_mps': 0.5}]}]
        del raw['initial']
    cfg = scenario_from_mapping(raw)
    sim = make_simulation(cfg.scenario, cfg.motion, cfg.settings)
    assert isinstance(sim, NetworkRun)
    return sim


def test_state_vector_and_restart_from_a_later_time_without_integrating_the_gap() -> None:
    sim = _hook_run()
    snap = sim.advance_to(0.5)
    state = sim.state_vector()
    # the load first, then the hook: positions, then velocities
    assert state.shape == (12,)
    assert np.array_equal(state[0:3], snap.position_m) and np.array_equal(state[6:9], snap.velocity_mps)
    assert np.array_equal(state[3:6], snap.points[1].position_m)
    events_total = sim.events_total
    sim.restart_from(state, 7.0)
    assert sim.t_s == 7.0
    again = sim.advance_to(7.0)
    assert np.allclose(again.position_m, snap.position_m, rtol=0, atol=1e-12)
    assert np.allclose(again.velocity_mps, snap.velocity_mps, rtol=0, atol=1e-12)
    assert sim.events_total >= events_total  # kept, not reset
    # from a snapshot: its own time
    sim.restart_from(snap)
    assert sim.t_s == 0.5
    later = sim.advance_to(1.0)
    ref = _hook_run()
    assert np.allclose(later.position_m, ref.advance_to(1.0).position_m, rtol=0, atol=1e-9)


def test_reset_to_rest_puts_every_node_at_its_rest_for_the_lengths_paid_out_then() -> None:
    sim = _hook_run(winch=True)
    sim.advance_to(1.0)
    sim.reset_to_rest(3.0)
    snap = sim.advance_to(3.0)
    # paid out at 0.5 m/s after 0.5 s at 1 m/s^2: 2 + 0.125 + 0.5 * 2.5 at t = 3 s
    fall = 2.0 + 0.125 + 0.5 * 2.5
    assert snap.points[1].position_m == pytest.approx((0.0, 0.0, -fall), abs=1e-12)
    assert snap.position_m == pytest.approx((0.0, 0.0, -fall - 1.0), abs=1e-12)
    assert snap.velocity_mps == (0.0, 0.0, 0.0)


def test_restart_refusals_name_the_state() -> None:
    sim = _hook_run()
    with pytest.raises(ConfigError, match='state'):
        sim.restart_from([0.0] * 6, 1.0)
    with pytest.raises(ConfigError, match='t_s'):
        sim.reset_to_rest(float('nan'))


def _boat_run() -> NetworkRun:
    from pathlib import Path

    from multistring_sim.app.scenario import load_scenario_mapping
    cfg = scenario_from_mapping(load_scenario_mapping(Path(__file__).resolve().parents[1] / 'config'
                                                      / 'davit_rescue_boat_body.yaml'))
    sim = make_simulation(cfg.scenario, cfg.motion, cfg.settings)
    assert isinstance(sim, NetworkRun)
    return sim


def test_a_body_loads_state_vector_carries_its_attitude_and_spin_and_restarts_from_it() -> None:
    # the davit boat (a body on a hook rig) in its wave: [x_load, x_hook, v_load, v_hook, q, omega (support axes)]
    sim = _boat_run()
    snap = sim.advance_to(2.0)
    state = sim.state_vector()
    (b,) = snap.bodies
    assert state.shape == (19,)
    assert np.array_equal(state[0:3], b.position_m) and np.array_equal(state[6:9], b.velocity_mps)
    q = state[12:16] / np.linalg.norm(state[12:16])
    assert np.allclose(q, b.orientation_wxyz, rtol=0, atol=1e-15)
    assert np.allclose(state[16:19], b.angular_velocity_rps, rtol=0, atol=1e-15)
    assert np.abs(state[16:19]).max() > 1e-3  # it pitches in the wave
    sim.restart_from(state, 2.0)
    again = sim.advance_to(3.0)
    ref = _boat_run()
    ref.advance_to(2.0)
    want = ref.advance_to(3.0)
    assert np.allclose(again.bodies[0].orientation_wxyz, want.bodies[0].orientation_wxyz, rtol=0, atol=1e-9)
    assert np.allclose(again.position_m, want.position_m, rtol=0, atol=1e-9)
    # from a snapshot: its own time, attitude and spin
    sim.restart_from(snap)
    assert sim.t_s == 2.0
    assert np.allclose(sim.advance_to(3.0).bodies[0].angular_velocity_rps, want.bodies[0].angular_velocity_rps,
                       rtol=0, atol=1e-9)
    with pytest.raises(ConfigError, match='attitude'):
        sim.restart_from(state[:12], 3.0)


def test_a_body_load_reset_to_rest_is_at_its_rest_pose_not_turning() -> None:
    from multistring_sim.physics.statics import body_rest
    sim = _boat_run()
    sim.advance_to(2.0)
    sim.reset_to_rest(5.0)
    snap = sim.advance_to(5.0)
    rest = body_rest(sim.scenario)
    (b,) = snap.bodies
    assert np.allclose(b.position_m, rest.position_m, rtol=0, atol=1e-12)
    assert np.allclose(b.orientation_wxyz, rest.orientation_wxyz, rtol=0, atol=1e-12)
    assert b.angular_velocity_rps == (0.0, 0.0, 0.0) and b.velocity_mps == (0.0, 0.0, 0.0)
    assert np.allclose(snap.points[1].position_m, rest.points_m['hook'], rtol=0, atol=1e-12)
