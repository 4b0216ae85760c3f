"""The rigging network on the compiled segment loop (physics/net_model.py through kernel.segment_loop)
against its scipy path (network.py's plain-numpy DOP853, the previous integrator), and itself as plain
Python (NUMBA_DISABLE_JIT=1 in a subprocess).

Tolerances: both paths are DOP853 at rtol = atol = 1e-12 (the kernel's step for step scipy's, with sums in
a fixed order, see dop853.py), so events agree to ~1e-10 s and states to ~1e-9 over a few seconds of
impacts; compiled and plain Python run the very same code (1e-12, the rounding of LAPACK's lstsq)."""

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
from multistring_sim.motion.irregular import irregular_sea
from multistring_sim.motion.profiles import build_support
from multistring_sim.physics import geometry, jit
from multistring_sim.physics.geometry import PointSpec, StringSpec
from multistring_sim.physics.kinematics import FixedSupport, FunctionSupport
from multistring_sim.physics.model import ElasticStrings, RigidStrings, Scenario
from multistring_sim.physics.network import NetworkSimulation

ROOT = Path(__file__).resolve().parents[1]
G = 9.81


def _hook_rigid(stepper: str) -> NetworkSimulation:
    sim = NetworkSimulation(Scenario(geometry.hook(2.0, 5.0, [1.0, 1.2]), 20.0, RigidStrings(0.4), gravity_mps2=G),
                            FixedSupport(G), stepper=stepper)
    sim.set_points_state({'load': ((0.1, 0.05, -3.0), (0.6, -0.2, 0.8)), 'hook': ((0.0, 0.0, -2.0), (0.3, 0.0, 0.0))})
    return sim


def _hook_elastic_sea(stepper: str) -> NetworkSimulation:
    sea = irregular_sea(2.5, 9.0, lever_arm_m=(-12.0, 0.0, 8.0))
    geo = geometry.hook(6.0, 50.0, [2.0, 2.0, 2.0, 2.0])
    return NetworkSimulation(Scenario(geo, 2000.0, ElasticStrings(1e8, 0.02)), sea, stepper=stepper)


def _hook_elastic_snatch(stepper: str) -> NetworkSimulation:
    motion = build_support({'profile': 'sine', 'amplitude_mps2': [1.5, 0.5, 3.0], 'period_s': 1.3}, G)
    geo = geometry.hook(3.0, 20.0, [1.5, 1.6])
    sim = NetworkSimulation(Scenario(geo, 100.0, ElasticStrings(2e6, 0.05), gravity_mps2=G), motion, stepper=stepper)
    sim.set_points_state({'load': ((0.2, 0.0, -4.4), (0.3, 0.1, 1.5))})
    return sim


def _asymmetric(stepper: str) -> NetworkSimulation:
    A1, A2, A3 = (-1.0, 0.0, 0.0), (2.0, 0.0, 0.0), (3.0, 0.0, -3.0)
    H, L = (0.0, 0.0, -2.0), (0.5, 0.0, -4.0)
    strings = [StringSpec('f1', A1, math.dist(A1, H), to_point='hook'),
               StringSpec('f2', A2, math.dist(A2, H), to_point='hook'),
               StringSpec('sling', H, math.dist(H, L), from_point='hook'),
               StringSpec('tag', A3, math.dist(A3, L))]
    geo = geometry.network([PointSpec('hook', 5.0, H)], strings, L)
    motion = build_support({'profile': 'sine', 'amplitude_mps2': [6.0, 1.0, 0.0], 'period_s': 1.5}, G)
    return NetworkSimulation(Scenario(geo, 40.0, RigidStrings(0.0), gravity_mps2=G), motion, stepper=stepper)


def _hook_elastic_wound_from_rest(stepper: str) -> NetworkSimulation:
    # started unstretched at the rigid rest (the default start): the slings' gaps open only at the fourth order
    # in time (the fall's tension grows, the hook decelerates), so they engage at t = 0 by the rigid contact
    # problem (network.py, _carried_at_length) -- before, their guards started on their surface and the
    # located retries crawled; then lowered on the winch and braked (a snatch)
    from multistring_sim.physics.winch import WinchCommand, WinchSpec
    geo = geometry.hook(5.0, 20.0, [2.0, 2.0]).with_winches({'fall': 'w'})
    scen = Scenario(geo, 200.0, ElasticStrings(1e7, 0.05), gravity_mps2=G,
                    winches=(WinchSpec('w', 5.0, 1.0, 0.4, None),),
                    winch_commands=(('w', WinchCommand(0.5, 0.8)), ('w', WinchCommand(2.0, brake=True))))
    return NetworkSimulation(scen, FixedSupport(G), stepper=stepper)


CASES = {'hook_rigid_impacts': (_hook_rigid, 3.0), 'hook_elastic_sea': (_hook_elastic_sea, 6.0),
         'hook_elastic_snatches': (_hook_elastic_snatch, 3.0), 'asymmetric_rigid_driven': (_asymmetric, 1.5),
         'hook_elastic_wound_from_rest': (_hook_elastic_wound_from_rest, 2.5)}


def _run(sim: NetworkSimulation, t_end_s: float, calls: int) -> dict[str, object]:
    events: list[tuple[float, str, str | None]] = []
    for k in range(1, calls + 1):
        snap = sim.advance_to(t_end_s * k / calls)
        events += [(e.t_s, e.kind.name, e.string) for e in snap.events]
    y = [c for p in snap.points for c in (*p.position_m, *p.velocity_mps)]
    return {'events': events, 'y': y, 'tensions': [s.tension_n for s in snap.strings], 'peaks': sim.peak.tolist(),
            'kernel': sim.on_kernel}


@pytest.mark.skipif(not jit.ENABLED, reason='the compiled path needs numba')
@pytest.mark.parametrize('name', sorted(CASES))
def test_the_kernel_and_the_scipy_path_give_the_same_events_and_states(name):
    make, t_end = CASES[name]
    a, b = _run(make('scipy'), t_end, 6), _run(make('kernel'), t_end, 6)
    assert b['kernel'] and not a['kernel']
    assert [e[1:] for e in a['events']] == [e[1:] for e in b['events']]
    assert name == 'hook_elastic_sea' or a['events']
    for ea, eb in zip(a['events'], b['events'], strict=True):
        assert abs(ea[0] - eb[0]) <= 1e-9, (ea, eb)
    scale = 1.0 + float(np.abs(a['y']).max())
    assert np.max(np.abs(np.subtract(a['y'], b['y']))) <= 1e-8 * scale
    assert b['tensions'] == pytest.approx(a['tensions'], rel=1e-7, abs=1e-6)
    # the kernel locates the elastic maxima inside the steps, the scipy path takes step ends and events only: not
    # below it, but for the two paths' own difference, the tensions' above (a rigid string's peak is at an event
    # or a step end on both: 6.5e-9 relative apart on one machine's rounding, in the driven asymmetric case)
    for pa, pb in zip(a['peaks'], b['peaks'], strict=True):
        assert pb >= pa * (1.0 - 1e-7) - 1e-6 and pb == pytest.approx(pa, rel=1e-3, abs=1e-6)


def test_the_stepper_setting_is_checked_and_a_python_motion_takes_the_scipy_path():
    with pytest.raises(ConfigError, match='integrator.stepper'):
        NetworkSimulation(Scenario(geometry.hook(2.0, 5.0, [1.0]), 20.0), FixedSupport(), stepper='fast')
    sim = NetworkSimulation(Scenario(geometry.hook(2.0, 5.0, [1.0]), 20.0), FunctionSupport(lambda t: (0.0, 0.0, 0.0)),
                            stepper='kernel')
    sim.advance_to(0.1)
    assert not sim.on_kernel  # no compiled form


_SUBPROCESS = '''
import json, sys
from tests.test_physics_network_kernel import CASES, _run
out = {}
for name in ('hook_rigid_impacts', 'hook_elastic_snatches'):
    make, t_end = CASES[name]
    out[name] = _run(make('kernel'), min(t_end, 1.5), 3)
json.dump(out, sys.stdout)
'''


@pytest.mark.skipif(not jit.ENABLED, reason='compares the compiled code with its plain-Python run')
def test_the_network_kernel_compiled_equals_plain_python():
    env = dict(os.environ, NUMBA_DISABLE_JIT='1')
    res = subprocess.run([sys.executable, '-c', _SUBPROCESS], cwd=ROOT, env=env, capture_output=True, text=True,
                         timeout=1200)
    assert res.returncode == 0, res.stderr[-2000:]
    plain = json.loads(res.stdout)
    for name, ref in plain.items():
        make, t_end = CASES[name]
        got = _run(make('kernel'), min(t_end, 1.5), 3)
        assert ref['kernel'] and got['kernel']
        assert [e[1:] for e in got['events']] == [tuple(e[1:]) for e in ref['events']] and got['events']
        np.testing.assert_allclose([e[0] for e in got['events']], [e[0] for e in ref['events']], rtol=0.0, atol=1e-12)
        np.testing.assert_allclose(got['y'], ref['y'], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(got['peaks'], ref['peaks'], rtol=1e-12, atol=1e-9)
