"""The monitor's body path against kernel_api.md's contract (Scenario.body, StringSpec.lifting_point,
Snapshot.bodies), before the core lands it: the contract's fields on subclasses of today's records and a
simulation double that holds the body at a given pose.  Checks: the margin at the rest pose (1 at rest,
|g_a| / g for the swung hook rig), the rest CoG as the rest point, the tilt WARN, a slack sling ERROR."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import pytest
from scipy.spatial.transform import Rotation

from multistring_sim.app.monitor import ERROR, OK, WARN, AlertLimits, Monitor
from multistring_sim.app.scenario import body_load_from_mapping, load_scenario_mapping
from multistring_sim.physics import geometry as geo
from multistring_sim.physics.kinematics import FunctionSupport
from multistring_sim.physics.model import Mode, RigidStrings, Scenario, Snapshot, StringReading

G = 9.81
ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class LPString(geo.StringSpec):
    lifting_point: str | None = None


@dataclass(frozen=True)
class BodyScenario(Scenario):
    body: Any = None


@dataclass(frozen=True)
class BodyReading:
    name: str
    position_m: tuple[float, float, float]
    orientation_wxyz: tuple[float, float, float, float]


@dataclass(frozen=True)
class BodySnapshot(Snapshot):
    bodies: tuple[BodyReading, ...] = ()


class HeldBody:
    """A simulation double: the body held at ``position_m`` / ``orientation_wxyz``, the strings ``slack`` slack."""

    def __init__(self, scenario: BodyScenario, position_m, orientation_wxyz, slack=()):
        self.scenario, self.t = scenario, 0.0
        self.position_m, self.orientation_wxyz, self.slack = position_m, orientation_wxyz, set(slack)
        self.peak_tension_n: dict[str, float] = {}
        self.events_total = 0
        self.winch_drives: dict[str, Any] = {}

    @property
    def t_s(self) -> float:
        return self.t

    def advance_to(self, t_s: float) -> BodySnapshot:
        self.t = t_s
        strings = tuple(StringReading(s.name, s.rest_length_m, 0.0, 0.0 if s.name in self.slack else 1.0,
                                      s.name not in self.slack) for s in self.scenario.geometry.strings)
        return BodySnapshot(t_s, self.position_m, (0.0, 0.0, 0.0), strings, Mode.SWING,
                            bodies=(BodyReading('load', self.position_m, self.orientation_wxyz),))

    def take_interval_peaks_n(self) -> dict[str, float]:
        return {}


def _boat() -> tuple[BodyScenario, Any]:
    load = body_load_from_mapping(load_scenario_mapping(ROOT / 'config' / 'davit_rescue_boat_body.yaml'))
    strings = tuple(LPString(**{f: getattr(s, f) for f in ('name', 'anchor_m', 'rest_length_m', 'winch',
                                                          'from_point', 'to_point')},
                             lifting_point=load.lifting_points.get(s.name)) for s in load.geometry.strings)
    scenario = BodyScenario(geometry=replace(load.geometry, strings=strings), mass_kg=1500.0, strings=RigidStrings(),
                            gravity_mps2=G, body=load.spec)
    return scenario, load


def _support(a=(0.0, 0.0, 0.0)):
    return FunctionSupport(lambda t: a)


def test_at_its_rest_pose_the_body_is_ok_with_margin_one_and_no_tilt():
    scenario, load = _boat()
    sim = HeldBody(scenario, load.rest.position_m, load.rest.orientation_wxyz)
    r = Monitor(sim, _support()).tick(0.1)
    assert r.level == OK, r.message
    assert r.margin == pytest.approx(1.0, abs=1e-12) and r.displacement_m == pytest.approx(0.0, abs=1e-12)
    assert r.attitude is not None and r.attitude.tilt_rad == pytest.approx(0.0, abs=1e-7)


def test_a_horizontal_support_acceleration_swings_the_rig_margin_g_a_over_g():
    scenario, load = _boat()
    sim = HeldBody(scenario, load.rest.position_m, load.rest.orientation_wxyz)
    r = Monitor(sim, _support((2.0, 0.0, 0.0))).tick(0.1)
    assert r.margin == pytest.approx(math.hypot(G, 2.0) / G, rel=1e-12)


def test_a_body_tilted_beyond_tilt_warn_deg_warns_and_a_slack_sling_is_an_error():
    scenario, load = _boat()
    w, x, y, z = load.rest.orientation_wxyz
    rest = Rotation.from_quat([x, y, z, w])
    tilted = (rest * Rotation.from_euler('x', 12.0, degrees=True)).as_quat()
    q = (tilted[3], tilted[0], tilted[1], tilted[2])
    r = Monitor(HeldBody(scenario, load.rest.position_m, q), _support(), AlertLimits(tilt_warn_deg=10.0)).tick(0.1)
    assert r.level == WARN and r.errors == ()
    assert r.warnings[0].startswith('tilt 12.00 deg > tilt_warn_deg 10 (roll 12.00')
    values = dict(r.values())
    assert float(values['roll_deg']) == pytest.approx(12.0, abs=1e-9)
    r = Monitor(HeldBody(scenario, load.rest.position_m, load.rest.orientation_wxyz, slack=('bow_port',)),
                _support()).tick(0.1)
    assert r.level == ERROR and 'string bow_port slack (taut at rest)' in r.errors
