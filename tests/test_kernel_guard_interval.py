"""The guard interval (``IntegratorSettings.guard_interval_s``, ``kernel.segment_loop``'s ``guard_dt``):
the guards resolved at the interval on each long step's dense output, the step not capped there.

Exact reference (the dip): a load of mass m on one vertical elastic string (k = m w^2, no damping,
fixed support), started at its static stretch d = g / w^2 moving up at u0.  While taut the stretch is
e(t) = d - (u0 / w) sin(w t); with u0 = d w / cos(w D / 2) it goes below zero exactly for the time D
around t = pi / (2 w).  The string slackens at t_s = asin(d w / u0) / w with the load rising at
v_s = u0 cos(w t_s); in free flight it is back at the string's length (the catch) 2 v_s / g later.
A step longer than D can straddle the whole dip: with the guards taken at step ends only it is
missed (the load runs through it on the elastic law, pulled by a negative tension); with a guard
interval shorter than D the stretch is seen below zero at an inner point, and the slack and the
catch are at their closed-form times.  Tolerance: a crossing is located to round-off on the dense
output, whose state is the integrator's (rtol, atol): the time is off by at most the state's error
over the guard's rate, 2 (atol + rtol |x|) / v_s.

Against the step capped at the interval (the guarantee before the interval, at many more
evaluations): the same events, times to 1e-12 s and states to 1e-10 on the V's slack/impact/taut
cycles; on the elastic four-string, whose stiff strings make any two step sequences part by
~2e-11 s (1 ms against 0.5 ms caps), within twice that spread of the capped run.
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

from multistring_sim.errors import ConfigError
from multistring_sim.motion.profiles import build_support
from multistring_sim.physics import geometry, jit
from multistring_sim.physics.kinematics import FixedSupport
from multistring_sim.physics.model import ElasticStrings, EventKind, RigidStrings, Scenario
from multistring_sim.physics.network import NetworkSimulation
from multistring_sim.physics.simulation import IntegratorSettings, Simulation

ROOT = Path(__file__).resolve().parents[1]
G = 9.81
GI_S = 1e-3  # the interval of the node at 1 kHz


def _settings(**kw: object) -> IntegratorSettings:
    return IntegratorSettings(stepper='kernel', **kw)  # type: ignore[arg-type]


def _dip(period_s: float, dip_s: float) -> tuple[Scenario, float, float]:
    """The dip's scenario (module doc), its slack time and the speed there."""
    w = 2.0 * math.pi / period_s
    d = G / (w * w)
    u0 = d * w / math.cos(w * dip_s / 2.0)
    geo = geometry.custom(['s'], [(0.0, 0.0, 0.0)], [1.0])
    scen = Scenario(geo, 1.0, ElasticStrings(w * w, 0.0), initial_position_m=(0.0, 0.0, -1.0 - d),
                    initial_velocity_mps=(0.0, 0.0, u0), gravity_mps2=G)
    t_s = math.asin(d * w / u0) / w
    return scen, t_s, u0 * math.cos(w * t_s)


def _run(sim: Simulation | NetworkSimulation, t_end_s: float, calls: int) -> tuple[list[tuple], list[float]]:
    events: list[tuple] = []
    for k in range(1, calls + 1):
        snap = sim.advance_to(t_end_s * k / calls)
        events += [(e.t_s, e.kind.name, e.string) for e in snap.events]
    if isinstance(sim, NetworkSimulation):
        return events, [c for p in snap.points for c in (*p.position_m, *p.velocity_mps)]
    return events, [*snap.position_m, *snap.velocity_mps]


def _v(settings: IntegratorSettings) -> Simulation:
    motion = build_support({'profile': 'sine', 'amplitude_mps2': [3.0, 0.0, 0.9], 'period_s': 0.3}, G)
    scen = Scenario(geometry.two_string(20.0, 1.0), 1.0, RigidStrings(0.0), initial_velocity_mps=(0.6, 0.0, 0.0),
                    gravity_mps2=G)
    return Simulation(scen, motion, settings)


def _four(settings: IntegratorSettings) -> Simulation:
    motion = build_support({'profile': 'sine', 'amplitude_mps2': [6.0, 3.0, 9.0], 'period_s': 0.5,
                            'phase_rad': [0.0, 0.5, 1.0]}, G)
    scen = Scenario(geometry.four_string(2.0, 2.0, 1.0), 500.0, ElasticStrings(2e7, 0.05),
                    initial_velocity_mps=(0.3, 0.0, 0.2), gravity_mps2=G)
    return Simulation(scen, motion, settings)


def _spread(a: tuple[list, list], b: tuple[list, list]) -> tuple[float, float]:
    """Two runs' largest event-time and final-state differences (the same events, in order)."""
    assert [e[1:] for e in a[0]] == [e[1:] for e in b[0]] and a[0]
    dt = max(abs(x[0] - y[0]) for x, y in zip(a[0], b[0], strict=True))
    return dt, float(np.max(np.abs(np.subtract(a[1], b[1]))))


def test_the_guard_interval_is_checked_at_the_boundary():
    assert IntegratorSettings().guard_interval_s is None and IntegratorSettings().guard_dt_s == math.inf
    st = IntegratorSettings(max_step_s=0.05, guard_interval_s=2e-3)
    assert st.guard_dt_s == 2e-3 and st.scipy_max_step_s == 2e-3
    assert IntegratorSettings(max_step_s=1e-3, guard_interval_s=2e-3).scipy_max_step_s == 1e-3
    for bad in (0.0, -1e-3, math.inf, math.nan, '1e-3', True):
        with pytest.raises(ConfigError) as err:
            IntegratorSettings(guard_interval_s=bad)  # type: ignore[arg-type]
        assert 'integrator.guard_interval_s' in str(err.value)
        with pytest.raises(ConfigError):
            NetworkSimulation(Scenario(geometry.hook(2.0, 5.0, [1.0]), 20.0), FixedSupport(),
                              guard_interval_s=bad)  # type: ignore[arg-type]


@pytest.mark.skipif(not jit.ENABLED, reason='which dips a step sequence misses is measured on the compiled kernel')
@pytest.mark.parametrize(('period_s', 'dip_s'), [(1.0, 1.5e-3), (1.0, 2e-3), (1.0, 3e-3), (2.0, 1.5e-3),
                                                 (2.0, 2e-3)])
def test_a_dip_inside_one_step_is_found_with_the_interval_and_missed_without(period_s, dip_s):
    scen, t_s, v_s = _dip(period_s, dip_s)
    t_catch = t_s + 2.0 * v_s / G
    without = Simulation(scen, FixedSupport(G), _settings())
    assert without.advance_to(period_s / 2).events == ()  # the steps (up to 50 ms) straddle the whole dip
    tol = 2.0 * (1e-13 + 1e-13 * 1.3) / v_s  # the state's error over the stretch's rate (module doc)
    for settings in (_settings(guard_interval_s=GI_S), IntegratorSettings(stepper='scipy', guard_interval_s=GI_S)):
        sim = Simulation(scen, FixedSupport(G), settings)
        events = sim.advance_to(period_s / 2).events
        assert [e.kind for e in events] == [EventKind.SLACK, EventKind.FREE_FLIGHT, EventKind.IMPACT]
        assert events[0].t_s == events[1].t_s
        assert abs(events[0].t_s - t_s) <= tol and abs(events[2].t_s - t_catch) <= tol, (events, t_s, t_catch, tol)
    # the scipy path caps its step at the interval: exactly the run with max_step_s there
    assert _run(Simulation(scen, FixedSupport(G), IntegratorSettings(stepper='scipy', guard_interval_s=GI_S)),
                period_s / 2, 5) == _run(Simulation(scen, FixedSupport(G), IntegratorSettings(
                    stepper='scipy', max_step_s=GI_S)), period_s / 2, 5)


def test_the_vs_events_with_the_interval_are_those_with_the_step_capped_there():
    for gi in (GI_S, GI_S / 2):
        capped = _run(_v(_settings(max_step_s=gi)), 2.0, 200)
        spaced = _run(_v(_settings(guard_interval_s=gi)), 2.0, 200)
        assert {e[1] for e in capped[0]} >= {'SLACK', 'IMPACT'} and len(capped[0]) > 20
        dt, dy = _spread(capped, spaced)
        assert dt <= 1e-12 and dy <= 1e-10 * max(1.0, float(np.max(np.abs(capped[1])))), (gi, dt, dy)


def test_the_elastic_four_strings_events_with_the_interval_are_those_with_the_step_capped_there():
    runs = {(how, gi): _run(_four(_settings(**{how: gi})), 1.0, 100)
            for how in ('max_step_s', 'guard_interval_s') for gi in (GI_S, GI_S / 2, GI_S / 4)}
    for gi in (GI_S, GI_S / 2):
        capped = runs['max_step_s', gi]
        step_dt, step_dy = _spread(capped, runs['max_step_s', gi / 2])  # the step sequences' own spread
        dt, dy = _spread(capped, runs['guard_interval_s', gi])
        assert len(capped[0]) > 20 and step_dt < 1e-10
        assert dt <= 2.0 * step_dt and dy <= 2.0 * step_dy, (gi, dt, step_dt, dy, step_dy)


def test_an_interval_longer_than_every_step_leaves_the_run_bit_for_bit():
    for make in (_v, _four):
        ref = make(_settings())
        got = make(_settings(guard_interval_s=1.0))  # max_step_s 0.05: no step is longer
        assert _run(ref, 0.8, 80) == _run(got, 0.8, 80) and ref.peak_tension_n == got.peak_tension_n


def test_the_interval_costs_a_fraction_of_the_capped_evaluations():
    """The node's case: 10 ms advances, the interval at 1 ms instead of the step cap (evaluations
    counted by the simulation's work bound: DOP853's and the inner points' model evaluations)."""
    counts = {}
    for how in ('max_step_s', 'guard_interval_s'):
        sim = _v(_settings(**{how: GI_S}))
        n = 0
        for k in range(1, 201):
            sim.advance_to(0.01 * k)
            n += sim._evals_budget - sim._evals_left
        counts[how] = n
    assert counts['guard_interval_s'] < 0.4 * counts['max_step_s'], counts


def test_the_inner_points_count_against_the_work_bound():
    from multistring_sim.errors import SimulationError
    # 1e-9 s: 1e7 inner points a 10 ms step, against a bound of 16 (100 + 1000 / s) evaluations
    sim = _v(_settings(guard_interval_s=1e-9, max_steps_base=100, max_steps_per_s=1e3))
    sim.advance_to(1e-9)
    before = sim.checkpoint()
    with pytest.raises(SimulationError) as err:
        sim.advance_to(0.01)
    assert 'integrator.max_steps_base/per_s' in str(err.value) and sim.checkpoint() == before
    net = _hook(guard_interval_s=1e-9, max_steps_base=100, max_steps_per_s=1e3)
    with pytest.raises(SimulationError):
        net.advance_to(0.05)
    for sim in (_v(_settings(guard_interval_s=GI_S)), _hook(guard_interval_s=GI_S)):
        sim.advance_to(0.05)  # the default bound: no trouble


def test_a_restart_with_the_interval_is_bit_for_bit():
    def rest_of(sim: Simulation | NetworkSimulation) -> list[tuple]:
        out = []
        for k in range(1, 14):
            snap = sim.advance_to(0.7 + 0.1 * k)
            out.append(([(e.t_s, e.kind.name, e.string) for e in snap.events], snap.position_m, snap.velocity_mps,
                        [s.tension_n for s in snap.strings]))
        return out
    a = _v(_settings(guard_interval_s=GI_S))
    a.advance_to(0.7)
    cp = a.checkpoint()
    first = rest_of(a)
    b = _v(_settings(guard_interval_s=GI_S))
    b.restart_from(cp)
    b.snapshot()  # the events of b's own start at t = 0
    assert rest_of(b) == first and any(ev for ev, *_ in first)
    # the network's (the snatching hook)
    net = _hook_snatch(guard_interval_s=GI_S)
    net.advance_to(0.7)
    cp_net = net.checkpoint()
    first = rest_of(net)
    again = _hook_snatch(guard_interval_s=GI_S)
    again.snapshot()
    again.restart_from(cp_net)
    assert rest_of(again) == first and any(ev for ev, *_ in first)


def _hook(**kw: object) -> NetworkSimulation:
    sim = NetworkSimulation(Scenario(geometry.hook(2.0, 5.0, [1.0, 1.2]), 20.0, RigidStrings(0.4), gravity_mps2=G),
                            FixedSupport(G), stepper='kernel', **kw)  # type: ignore[arg-type]
    sim.set_points_state({'load': ((0.1, 0.05, -3.0), (0.6, -0.2, 0.8)), 'hook': ((0.0, 0.0, -2.0), (0.3, 0.0, 0.0))})
    return sim


def _hook_snatch(**kw: object) -> NetworkSimulation:
    motion = build_support({'profile': 'sine', 'amplitude_mps2': [1.5, 0.5, 3.0], 'period_s': 1.3}, G)
    geo = geometry.hook(3.0, 20.0, [1.5, 1.6])
    sim = NetworkSimulation(Scenario(geo, 100.0, ElasticStrings(2e6, 0.05), gravity_mps2=G), motion,
                            stepper='kernel', **kw)  # type: ignore[arg-type]
    sim.set_points_state({'load': ((0.2, 0.0, -4.4), (0.3, 0.1, 1.5))})
    return sim


@pytest.mark.skipif(not jit.ENABLED, reason='the network kernel runs compiled here (plain: the subprocess test)')
def test_the_networks_events_with_the_interval_are_those_with_the_step_capped_there():
    # rtol = atol = 1e-12 (the network's default): the kernel and scipy paths agree to 1e-9 s there
    # (tests/test_physics_network_kernel.py); two step sequences of the kernel agree as closely
    for make, t_end in ((_hook, 2.0), (_hook_snatch, 2.0)):
        capped = _run(make(max_step_s=GI_S), t_end, 200)
        spaced = _run(make(guard_interval_s=GI_S), t_end, 200)
        dt, dy = _spread(capped, spaced)
        assert dt <= 1e-9 and dy <= 1e-8 * (1.0 + float(np.max(np.abs(capped[1])))), (make.__name__, dt, dy)
        assert _run(make(), 0.5, 20) == _run(make(guard_interval_s=1.0), 0.5, 20)  # no step longer: bit for bit


_SUBPROCESS = '''
import json, sys
from multistring_sim.physics.network import NetworkSimulation
from tests.test_kernel_guard_interval import GI_S, _four, _hook_snatch, _run, _settings, _v
out = []
for sim, t_end in ((_v(_settings(guard_interval_s=GI_S)), 1.0), (_four(_settings(guard_interval_s=GI_S)), 0.3),
                   (_hook_snatch(guard_interval_s=GI_S), 0.6)):
    ev, y = _run(sim, t_end, 20)
    out.append({'events': ev, 'y': y,
                'peaks': sim.peak.tolist() if isinstance(sim, NetworkSimulation) else sim.peak_tension_n})
json.dump(out, sys.stdout)
'''


@pytest.mark.skipif(not jit.ENABLED, reason='compares the compiled kernel with its plain-Python run')
def test_the_interval_compiled_equals_plain_python_bit_for_bit():
    env = dict(os.environ, NUMBA_DISABLE_JIT='1')
    res = subprocess.run([sys.executable, '-c', _SUBPROCESS], cwd=ROOT, env=env, capture_output=True, text=True,
                         timeout=1200)
    assert res.returncode == 0, res.stderr[-2000:]
    plain = json.loads(res.stdout)
    cases = ((_v(_settings(guard_interval_s=GI_S)), 1.0), (_four(_settings(guard_interval_s=GI_S)), 0.3),
             (_hook_snatch(guard_interval_s=GI_S), 0.6))
    for (sim, t_end), ref in zip(cases, plain, strict=True):
        ev, y = _run(sim, t_end, 20)
        assert ev and [list(e) for e in ev] == ref['events'] and y == ref['y']
        peaks = sim.peak.tolist() if isinstance(sim, NetworkSimulation) else sim.peak_tension_n
        assert peaks == ref['peaks']


def test_a_scenarios_guard_interval_reaches_the_point_loads_and_the_networks_integrator():
    from multistring_sim.app.offline import NetworkRun, make_simulation
    from multistring_sim.app.scenario import scenario_from_mapping
    point = {'geometry': {'preset': 'two_string', 'alpha_deg': 20.0, 'drop_m': 1.0}, 'mass_kg': 1.0}
    hook = {'geometry': {'preset': 'hook', 'fall_length_m': 2.0, 'hook_mass_kg': 20.0,
                         'slings': [{'name': 's1', 'length_m': 1.0}, {'name': 's2', 'length_m': 1.0}]},
            'mass_kg': 200.0, 'strings': {'model': 'rigid'}, 'initial': {'position_m': [0.3, 0.0, -2.95]}}
    assert scenario_from_mapping(point).settings.guard_interval_s is None
    for raw in (point, hook):
        cfg = scenario_from_mapping({**raw, 'integrator': {'guard_interval_s': 2e-3}})
        assert cfg.settings.guard_interval_s == 2e-3
        sim = make_simulation(cfg.scenario, cfg.motion, cfg.settings)
        if isinstance(sim, NetworkRun):
            assert sim.sim.guard_interval_s == 2e-3 and sim.sim._guard_dt == 2e-3
        else:
            assert sim.settings.guard_interval_s == 2e-3
        for bad in (0.0, -1.0, 'fast', 20.0):
            with pytest.raises(ConfigError) as err:
                scenario_from_mapping({**raw, 'integrator': {'guard_interval_s': bad}})
            assert 'integrator.guard_interval_s' in str(err.value)
