"""The margin of a rigid-body load whose rest pose cannot balance the frame's rotation (statics.body_margin_report,
the module docstring's "free modes"): the body turns to the quasi-static pose next to its rest (Newton over the
stiff modes), and a load along a free mode (a hook rig's yaw about the vertical through the hook) is motion, not a
loss of support.

* the davit boat on its hook rig (config/davit_rescue_boat_body.yaml) under a pitch and under a roll acceleration:
  the margin is continuous in dw and tends to 1, (1 - margin) / dw constant to O(dw) (a first-order effect);
* a symmetric box on four slings from one point, a pure yaw acceleration about the vertical through that point and
  the CoG: only the free mode is loaded, the margin is 1 and the tensions the static ones, to round-off.
"""

from __future__ import annotations

import numpy as np
import pytest

from multistring_sim.app.scenario import load_scenario_mapping, scenario_from_mapping
from multistring_sim.physics import body, statics
from multistring_sim.physics import geometry as geo
from multistring_sim.physics.kinematics import SupportState
from multistring_sim.physics.model import RigidStrings

G = 9.81


@pytest.fixture(scope='module')
def boat():
    sc = scenario_from_mapping(load_scenario_mapping('config/davit_rescue_boat_body.yaml')).scenario
    return sc, statics.body_rest(sc)


@pytest.mark.parametrize('axis', [0, 1])
def test_the_boats_margin_under_a_roll_or_pitch_acceleration_is_continuous_and_tends_to_one(boat, axis):
    sc, rest = boat
    out = []
    for dw in (1e-8, 1e-6, 1e-5, 1e-4, 1e-3):
        a = [0.0, 0.0, 0.0]
        a[axis] = dw
        r = statics.body_margin_report(sc.body, sc.geometry, rest, SupportState(angular_accel_rps2=tuple(a),
                                                                                gravity_mps2=(0.0, 0.0, -G)))
        assert r.balanced and r.limiting_string is not None
        out.append((dw, r.margin))
    assert out[0][1] == pytest.approx(1.0, abs=1e-7)
    slopes = [(1.0 - m) / dw for dw, m in out[1:]]
    assert slopes[0] > 0.0  # a string unloads
    # first order in dw: the slope at 1e-6 and at 1e-3 agree to O(dw) = 1e-3 relative
    assert slopes[-1] == pytest.approx(slopes[0], rel=2e-3)
    assert slopes[1] == pytest.approx(slopes[0], rel=1e-5)


def test_a_pure_yaw_acceleration_of_a_box_hung_from_one_point_loads_only_the_free_mode():
    m = 800.0
    corners = {f'c{k}': (sx * 1.0, sy * 0.6, 0.4) for k, (sx, sy) in enumerate(((1, -1), (-1, -1), (-1, 1), (1, 1)))}
    base = body.box(2.0, 1.2, 0.8, m)
    spec = body.BodySpec(m, base.inertia_kgm2, (0.0, 0.0, 0.0),
                         tuple(body.LiftingPoint(n, p) for n, p in corners.items()))
    g = geo.custom(list(corners), [(0.0, 0.0, 3.0)] * 4, [2.5] * 4)
    lp = {n: n for n in corners}
    rest = statics.body_rest_of(spec, g, lp, RigidStrings(), G)
    assert abs(rest.position_m[0]) < 1e-12 and abs(rest.position_m[1]) < 1e-12  # the CoG below the hook
    for dw in (1e-3, 0.05, 0.5):
        r = statics.body_margin_report(spec, g, rest, SupportState(angular_accel_rps2=(0.0, 0.0, dw),
                                                                   gravity_mps2=(0.0, 0.0, -G)), lp)
        assert r.balanced
        assert r.margin == pytest.approx(1.0, abs=1e-12)
        assert np.allclose(r.tensions_n, r.static_tensions_n, rtol=1e-12, atol=1e-9)
    # the rest pose alone leaves that torque unbalanced (what the margin was before: -|r| / W)
    I_zz = spec.inertia_kgm2[2][2]
    assert I_zz * 0.5 > 1e3 * statics.RESIDUAL_TOL * m * G
