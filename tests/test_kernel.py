"""The compiled smooth-segment kernel (physics/kernel.py) against the scipy path, the exact
references, and itself as plain Python (NUMBA_DISABLE_JIT=1 in a subprocess)."""

from __future__ import annotations

import dataclasses
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from multistring_sim.config import load_scenario
from multistring_sim.errors import ConfigError, SimulationError
from multistring_sim.motion.profiles import build_support
from multistring_sim.physics import geometry, jit
from multistring_sim.physics.kinematics import FixedSupport, FunctionSupport, SampledSupport, SupportState
from multistring_sim.physics.model import ElasticStrings, EventKind, Mode, RigidStrings, Scenario
from multistring_sim.physics.simulation import IntegratorSettings, Simulation
from tests.test_physics_v_pendulum import exact_switches, impacts, v_free

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = sorted([*ROOT.glob('config/thesis_*.yaml'), ROOT / 'multistring_sim/data/davit_rescue_boat.yaml'])


def _with(sim: Simulation, **changes: object) -> Simulation:
    return Simulation(sim.scenario, sim.motion, dataclasses.replace(sim.settings, **changes))


def _run(sim: Simulation, t_end_s: float, calls: int) -> tuple[list[tuple[float, str, str | None]], np.ndarray]:
    events: list[tuple[float, str, str | None]] = []
    for k in range(1, calls + 1):
        snap = sim.advance_to(t_end_s * k / calls)
        events += [(e.t_s, e.kind.name, e.string) for e in snap.events]
    return events, np.array([*snap.position_m, *snap.velocity_mps])


def _assert_same_run(a: tuple[list, np.ndarray], b: tuple[list, np.ndarray], dt_s: float, dstate: float,
                     symmetric: bool = False) -> None:
    """The same events (kind, string) at times within dt_s, and final states within dstate.
    ``symmetric``: strings symmetric about a plane of the load's motion catch it at the same
    instant to round-off, in an order round-off decides: events are compared per string."""
    (ev_a, y_a), (ev_b, y_b) = a, b
    if symmetric:
        ev_a, ev_b = (sorted(ev, key=lambda e: (e[1], str(e[2]), e[0])) for ev in (ev_a, ev_b))
    assert [e[1:] for e in ev_a] == [e[1:] for e in ev_b]
    for ea, eb in zip(ev_a, ev_b, strict=True):
        assert abs(ea[0] - eb[0]) <= dt_s, (ea, eb)
    assert float(np.max(np.abs(y_a - y_b))) <= dstate


def test_stepper_setting_is_checked_at_the_boundary():
    assert IntegratorSettings().stepper == 'auto'
    for bad in ('fast', '', None, 1):
        with pytest.raises(ConfigError) as err:
            IntegratorSettings(stepper=bad)  # type: ignore[arg-type]
        assert 'integrator.stepper' in str(err.value) and "'kernel'" in str(err.value)


def test_auto_takes_the_kernel_only_for_a_compiled_motion():
    scen = Scenario(geometry.two_string(20.0, 1.0), 1.0, RigidStrings(0.0), initial_velocity_mps=(0.3, 0.0, 0.0))
    sim = Simulation(scen, FixedSupport())
    sim.advance_to(0.1)
    assert (sim._form is not None) == jit.ENABLED
    python_motion = Simulation(scen, FunctionSupport(lambda t: (0.0, 0.0, 0.0)), IntegratorSettings(stepper='kernel'))
    python_motion.advance_to(0.1)
    assert python_motion._form is None  # no compiled form: the scipy path, whatever the setting
    assert Simulation(scen, FixedSupport(), IntegratorSettings(stepper='scipy'))._compiled_form(0.0, 1.0) is None


@pytest.mark.parametrize('path', SHIPPED, ids=lambda p: p.stem)
def test_kernel_and_scipy_paths_agree_on_every_shipped_scenario(path):
    cfg = load_scenario(path)
    runs = []
    for stepper in ('scipy', 'kernel'):
        sim = Simulation(cfg.scenario, cfg.motion, dataclasses.replace(cfg.settings, stepper=stepper))
        runs.append(_run(sim, 6.0, 60))
        assert (sim._form is not None) == (stepper == 'kernel')
    _assert_same_run(runs[0], runs[1], 1e-9, 1e-8)


@pytest.mark.parametrize('alpha_deg', [10.0, 30.0])
def test_kernel_switch_times_match_the_exact_quadrature(alpha_deg):
    # The free V on the integrator (no closed-form flow): every switch within 1e-9 s of the exact one.
    sim = _with(v_free(alpha_deg), closed_form_flows=False, stepper='kernel')
    hits = impacts(sim.advance_to(10.0).events)[:10]
    exact = exact_switches(alpha_deg, 18.0, 10)
    assert len(hits) == 10 and sim._form is not None
    for e, (t, u, u_after, _amp, _half) in zip(hits, exact, strict=True):
        assert abs(e.t_s - t) <= 1e-9
        assert e.load_speed_before_mps == pytest.approx(u, rel=1e-9)
        assert e.load_speed_after_mps == pytest.approx(u_after, rel=1e-9)


def test_free_flight_after_the_sudden_stop_is_the_exact_parabola_on_the_kernel():
    cfg = load_scenario(ROOT / 'config/thesis_two_string_jump.yaml')
    sim = Simulation(cfg.scenario, cfg.motion, dataclasses.replace(cfg.settings, stepper='kernel'))
    stop_end = cfg.motion.stop_end_s
    s0 = sim.advance_to(stop_end)
    assert [e.kind for e in s0.events][:3] == [EventKind.SLACK, EventKind.SLACK, EventKind.FREE_FLIGHT]
    assert s0.events[0].t_s == pytest.approx(cfg.motion.stop_start_s, abs=1e-9)
    p0, u0 = np.array(s0.position_m), np.array(s0.velocity_mps)
    for tau in (0.01, 0.03, 0.05):  # the first catch comes ~0.076 s after the stop
        st_ = sim.advance_to(stop_end + tau)
        assert st_.mode is Mode.FREE_FLIGHT
        np.testing.assert_allclose(st_.position_m, p0 + u0 * tau + 0.5 * np.array([0, 0, -9.81]) * tau * tau,
                                   atol=1e-12)


def _driven_v(alpha_deg: float, vx: float, amp: float, period: float, stepper: str) -> Simulation:
    motion = build_support({'profile': 'sine', 'amplitude_mps2': [amp, 0.0, 0.3 * amp], 'period_s': period}, 9.81)
    scen = Scenario(geometry.two_string(alpha_deg, 1.0), 1.0, RigidStrings(0.0), initial_velocity_mps=(vx, 0.0, 0.0))
    return Simulation(scen, motion, IntegratorSettings(stepper=stepper))


def _four_elastic(vx: float, vz: float, amp: float, period: float, stepper: str, rtol: float = 1e-12) -> Simulation:
    motion = build_support({'profile': 'sine', 'amplitude_mps2': [amp, 0.5 * amp, 1.5 * amp], 'period_s': period,
                            'phase_rad': [0.0, 0.5, 1.0]}, 9.81)
    scen = Scenario(geometry.four_string(2.0, 2.0, 1.0), 500.0, ElasticStrings(2e7, 0.05),
                    initial_velocity_mps=(vx, 0.0, vz))
    return Simulation(scen, motion, IntegratorSettings(rtol=rtol, atol=rtol, stepper=stepper))


@settings(max_examples=8, deadline=None)
@given(alpha=st.floats(8.0, 40.0), speed=st.floats(0.2, 1.0), left=st.booleans(), amp=st.floats(0.0, 3.0),
       period=st.floats(1.0, 4.0))
def test_kernel_and_scipy_agree_on_drawn_driven_vs(alpha, speed, left, amp, period):
    # Speeds >= 0.2 m/s: slower swings graze their guards and the two paths part by ~1e-9 s at rtol 1e-13.
    # (A load started on the crease at rest with a speed of ~1e-6 m/s exhausts the scipy path's
    # work bound at t ~ 4e-7 s: not drawn here; see the report of issue 11.)
    vx = -speed if left else speed
    runs = [_run(_driven_v(alpha, vx, amp, period, s), 2.0, 4) for s in ('scipy', 'kernel')]
    _assert_same_run(runs[0], runs[1], 1e-9, 1e-8)


@settings(max_examples=6, deadline=None)
@given(vx=st.floats(-0.5, 0.5), vz=st.floats(0.0, 0.3), amp=st.floats(0.0, 4.0), period=st.floats(1.0, 5.0))
def test_kernel_and_scipy_agree_on_drawn_elastic_four_string_loads(vx, vz, amp, period):
    # At rtol 1e-13, not 1e-12: the load's ~50 snatches in 1 s amplify the two integrators' different local
    # errors, and at 1e-12 the paths part by more than 1e-9 s where the dynamics is sensitive -- scipy 1.11's
    # compiled DOP853 (another step sequence than scipy 1.17's from the same first step) put a short slack
    # 1.2e-8 s and its catch 5.5e-8 s from the converged answer (the kernel at 1e-14), where 1.17's were 1e-11
    # and the kernel's 2e-10 off; at 1e-13 all three are within 3e-12 of it.
    sims = [_four_elastic(vx, vz, amp, period, s, rtol=1e-13) for s in ('scipy', 'kernel')]
    runs = [_run(sim, 1.0, 4) for sim in sims]
    _assert_same_run(runs[0], runs[1], 1e-9, 1e-6, symmetric=True)
    pa, pb = sims[0].peak_tension_n, sims[1].peak_tension_n  # located maxima on both paths
    for name in pa:
        assert pb[name] == pytest.approx(pa[name], rel=1e-7, abs=1e-6)


def test_a_slack_elastic_snatch_is_caught_and_its_peak_located():
    # Thrown upward, the load falls back on its four slings: slack, then a snatch each time.
    a, b = (_four_elastic(0.2, 3.0, 0.0, 1.0, s) for s in ('scipy', 'kernel'))
    runs = [_run(sim, 2.0, 2) for sim in (a, b)]
    kinds = [e[1] for e in runs[1][0]]
    assert 'FREE_FLIGHT' in kinds and 'IMPACT' in kinds
    _assert_same_run(runs[0], runs[1], 1e-9, 1e-6)
    for name, peak in a.peak_tension_n.items():
        assert b.peak_tension_n[name] == pytest.approx(peak, rel=1e-7)


def test_kernel_work_bound_and_failure_leave_the_simulation_as_it_was():
    support = SampledSupport()
    support.append(0.0, SupportState())
    support.append(1.0, SupportState(linear_accel_mps2=(1e30, 0.0, 0.0)))
    scen = Scenario(geometry.two_string(20.0, 1.0), 1.0, RigidStrings(0.0))
    # A small work bound, so that the plain-Python kernel (NUMBA_DISABLE_JIT=1) reaches it quickly too.
    sim = Simulation(scen, support, IntegratorSettings(stepper='kernel', max_steps_base=200, max_steps_per_s=1000.0))
    before = sim.checkpoint(), sim.peak_tension_n
    with pytest.raises(SimulationError):
        sim.advance_to(1.0)
    assert (sim.checkpoint(), sim.peak_tension_n) == before


_SUBPROCESS = '''
import json, sys
from tests.test_kernel import _driven_v, _four_elastic, _run
out = []
for sim, t_end in ((_driven_v(15.0, 0.4, 2.5, 2.0, 'kernel'), 3.0), (_four_elastic(0.2, 2.0, 1.0, 2.0, 'kernel'), 1.0)):
    ev, y = _run(sim, t_end, 3)
    out.append({'events': ev, 'y': y.tolist(), 'peaks': sim.peak_tension_n, 'kernel': sim._form is not None})
json.dump(out, sys.stdout)
'''


def test_kernel_compiled_equals_plain_python():
    """The same kernel with numba disabled (plain Python, a subprocess): the same events and states."""
    env = dict(os.environ, NUMBA_DISABLE_JIT='1')
    res = subprocess.run([sys.executable, '-c', _SUBPROCESS], cwd=ROOT, env=env, capture_output=True, text=True,
                         timeout=900)
    assert res.returncode == 0, res.stderr[-2000:]
    plain = json.loads(res.stdout)
    cases = ((_driven_v(15.0, 0.4, 2.5, 2.0, 'kernel'), 3.0), (_four_elastic(0.2, 2.0, 1.0, 2.0, 'kernel'), 1.0))
    for (sim, t_end), ref in zip(cases, plain, strict=True):
        ev, y = _run(sim, t_end, 3)
        assert ref['kernel'] and sim._form is not None
        assert [e[1:] for e in ev] == [tuple(e[1:]) for e in ref['events']] and ev
        np.testing.assert_allclose([e[0] for e in ev], [e[0] for e in ref['events']], rtol=0.0, atol=1e-12)
        np.testing.assert_allclose(y, ref['y'], rtol=1e-12, atol=1e-12)
        for name, peak in ref['peaks'].items():
            assert sim.peak_tension_n[name] == pytest.approx(peak, rel=1e-12)


def test_kernel_is_deterministic_and_restarts_from_a_checkpoint_exactly():
    a = _driven_v(12.0, 0.3, 2.5, 2.0, 'kernel')
    a.advance_to(1.0)
    cp = a.checkpoint()
    ev1, y1 = _run(a, 3.0, 1)
    b = _driven_v(12.0, 0.3, 2.5, 2.0, 'kernel')
    b.restart_from(cp)
    b.snapshot()  # the events of b's own start at t = 0
    ev2, y2 = _run(b, 3.0, 1)
    assert ev1 == ev2 and np.array_equal(y1, y2)
    assert math.isfinite(float(y1[0]))
