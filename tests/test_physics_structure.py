"""The core stays readable: no function in physics/ above cyclomatic complexity 15 (radon) or
80 lines; the crossing logic has one implementation; the frozen hybrid state restarts exactly."""

import ast
import dataclasses
import importlib.util
import math
from pathlib import Path

import pytest

from multistring_sim.physics import events, simulation
from multistring_sim.physics.kinematics import FunctionSupport
from tests.physics_helpers import make_sim

PHYSICS = Path(simulation.__file__).resolve().parent
MAX_COMPLEXITY = 15
MAX_LINES = 80


def _functions():
    for path in sorted(PHYSICS.glob('*.py')):
        tree = ast.parse(path.read_text(encoding='utf-8'))
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                yield path.name, node


def test_no_function_in_physics_is_longer_than_80_lines():
    long = [(f, n.name, n.end_lineno - n.lineno + 1) for f, n in _functions()
            if n.end_lineno - n.lineno + 1 > MAX_LINES]
    assert not long, long
    assert sum(1 for _ in _functions()) > 100  # it did look at the core


@pytest.mark.skipif(importlib.util.find_spec('radon') is None, reason='radon (test extra) not installed')
def test_no_function_in_physics_above_cyclomatic_complexity_15():
    from radon.complexity import cc_visit
    worst = []
    for path in sorted(PHYSICS.glob('*.py')):
        for block in cc_visit(path.read_text(encoding='utf-8')):
            if block.complexity > MAX_COMPLEXITY:
                worst.append((path.name, block.name, block.complexity))
    assert not worst, worst


def test_the_crossing_rules_are_written_once():
    # Both stepping paths use events.CrossingDetector: no other module compares guard signs.
    src = (PHYSICS / 'simulation.py').read_text(encoding='utf-8')
    assert 'CrossingDetector' in src and 'armed' not in src
    assert 'def scan' in Path(events.__file__).read_text(encoding='utf-8')


def _driven_v():
    raw = {'geometry': {'preset': 'two_string', 'alpha_deg': 10.0, 'drop_m': 1.0}, 'mass_kg': 1.0,
           'initial': {'swing_angle_deg': 18.0}, 'strings': {'model': 'rigid', 'restitution': 0.3}}
    sim = make_sim(raw)
    sim.motion = FunctionSupport(lambda t: (2.5 * math.sin(math.pi * t), 0.0, 0.0))
    return sim


def test_checkpoint_is_frozen_and_restarts_exactly():
    sim = _driven_v()
    sim.advance_to(3.0)
    cp = sim.checkpoint()
    with pytest.raises(dataclasses.FrozenInstanceError):
        cp.t_s = 0.0  # type: ignore[misc]
    ahead = sim.advance_to(8.0)
    sim.restart_from(cp)
    again = sim.advance_to(8.0)
    assert again.position_m == ahead.position_m and again.velocity_mps == ahead.velocity_mps
    assert [(e.t_s, e.kind) for e in again.events] == [(e.t_s, e.kind) for e in ahead.events]
