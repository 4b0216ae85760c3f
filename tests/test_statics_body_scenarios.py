"""The shipped body scenarios (issue 14 item 6): the davit rescue boat as a body on a fall, a hook and four
slings (its rest against the closed form of a rigid pendulum from the hook), and the thesis four-string case
as a body whose lifting points are at its CoG, which is the point load (statics and margin now; the
simulation once the core takes bodies)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from multistring_sim.app.scenario import body_load_from_mapping, load_scenario_mapping
from multistring_sim.physics import body, statics
from multistring_sim.physics.kinematics import SupportState

ROOT = Path(__file__).resolve().parents[1]
G = 9.81


def _load(name: str):
    raw = load_scenario_mapping(ROOT / 'config' / name)
    load = body_load_from_mapping(raw)
    assert load is not None
    return raw, load


def test_the_davit_boat_body_hangs_its_cog_below_the_hook_trimmed_by_the_stern():
    raw, load = _load('davit_rescue_boat_body.yaml')
    spec, rest = load.spec, load.rest
    m, m_h, L_f, L = 1500.0, 35.0, 0.5, 2.5
    assert spec.mass_kg == m and spec.inertia_kgm2 == ((1058.4, 0.0, 0.0), (0.0, 3375.0, 0.0), (0.0, 0.0, 3375.0))
    # the hook in the body frame: the apex of four slings of length L over the rectangle (+-1.8, +-0.5, 0.55)
    c = np.array(spec.cog_m)
    h_b = np.array([0.0, 0.0, 0.55 + math.sqrt(L * L - 1.8 ** 2 - 0.5 ** 2)])
    w, x, y, z = rest.orientation_wxyz
    R = Rotation.from_quat([x, y, z, w]).as_matrix()
    assert np.allclose(R.T @ [0.0, 0.0, 1.0], (h_b - c) / np.linalg.norm(h_b - c), rtol=0, atol=1e-12)
    assert rest.points_m['hook'] == pytest.approx((0.0, 0.0, -L_f), abs=1e-12)
    assert rest.position_m == pytest.approx((0.0, 0.0, -L_f - float(np.linalg.norm(h_b - c))), abs=1e-12)
    roll, pitch, _ = body.attitude_change_rpy((1, 0, 0, 0), rest.orientation_wxyz)
    assert roll == pytest.approx(0.0, abs=1e-12)
    assert pitch == pytest.approx(-math.atan2(-c[0], h_b[2] - c[2]), abs=1e-12)  # bow up: the CoG is aft
    assert math.degrees(abs(pitch)) == pytest.approx(3.6348, abs=1e-4)
    assert rest.tensions_n['fall'] == pytest.approx((m + m_h) * G, rel=1e-12)
    P = np.asarray(rest.position_m) + (np.array([p.position_m for p in spec.lifting_points]) - c) @ R.T
    hook = np.asarray(rest.points_m['hook'])
    U = ((hook - P) / np.linalg.norm(hook - P, axis=1)[:, None]).T
    expected = np.linalg.pinv(U) @ np.array([0.0, 0.0, m * G])  # concurrent slings: the minimum norm
    assert np.allclose([rest.tensions_n[p.name] for p in spec.lifting_points], expected, rtol=1e-10)
    assert rest.tensions_n['stern_port'] > rest.tensions_n['bow_port']
    # at rest, level support: margin 1
    r = statics.body_margin_report(spec, load.geometry, rest, SupportState(gravity_mps2=(0, 0, -G)),
                                   dict(load.lifting_points))
    assert r.margin == pytest.approx(1.0, abs=1e-12)


def test_the_thesis_four_string_body_at_its_cog_is_the_point_load_in_statics_and_margin():
    raw, load = _load('body_thesis_four_string.yaml')
    from multistring_sim.physics import geometry as geo
    point = geo.four_string(2.0, 2.0, 1.0)
    assert load.rest.position_m == pytest.approx(point.rest_point_m, abs=1e-12)
    assert load.rest.orientation_wxyz == (1.0, 0.0, 0.0, 0.0)
    assert [load.rest.tensions_n[n] for n in point.names] == pytest.approx(
        list(statics.static_tensions(point, 1.0, G)), rel=1e-12)
    for t in np.linspace(0.0, 1.0, 11):
        state = SupportState((2 * t, -4 * t, 0.0), gravity_mps2=(0.0, 0.0, -G))
        rb = statics.body_margin_report(load.spec, load.geometry, load.rest, state, dict(load.lifting_points))
        rp = statics.margin_report(point, 1.0, state)
        assert rb.margin == pytest.approx(rp.margin, abs=1e-12)
        assert rb.tensions_n == pytest.approx(rp.tensions_n, abs=1e-12)
    # T3 = 0 where 8 t = g / H (eq. 3.9): the margin crosses 0 there
    t3 = G / 16.0
    state = SupportState((2 * t3, -4 * t3, 0.0), gravity_mps2=(0.0, 0.0, -G))
    rb = statics.body_margin_report(load.spec, load.geometry, load.rest, state, dict(load.lifting_points))
    assert rb.margin == pytest.approx(0.0, abs=1e-12) and rb.limiting_string == 's3'


def test_the_thesis_four_string_body_simulates_as_the_point_load():
    from multistring_sim.app.offline import make_simulation
    from multistring_sim.app.scenario import scenario_from_mapping
    body_cfg = scenario_from_mapping(load_scenario_mapping(ROOT / 'config' / 'body_thesis_four_string.yaml'))
    point_cfg = scenario_from_mapping(load_scenario_mapping(ROOT / 'config' / 'thesis_four_string_ramp.yaml'))
    sb = make_simulation(body_cfg.scenario, body_cfg.motion, body_cfg.settings)
    sp = make_simulation(point_cfg.scenario, point_cfg.motion, point_cfg.settings)
    events_b, events_p = [], []
    for t in np.linspace(0.05, 1.2, 24):
        a, b = sb.advance_to(float(t)), sp.advance_to(float(t))
        events_b += a.events
        events_p += b.events
        assert a.position_m == pytest.approx(b.position_m, abs=1e-9)
        assert [s.tension_n for s in a.strings] == pytest.approx([s.tension_n for s in b.strings], rel=1e-7, abs=1e-9)
    assert [(e.kind, e.string) for e in events_b] == [(e.kind, e.string) for e in events_p]
    assert [e.t_s for e in events_b] == pytest.approx([e.t_s for e in events_p], abs=1e-9)


def test_the_davit_boat_body_swings_with_its_rig_under_a_horizontal_acceleration():
    # One anchor (the davit head): the rig turns about it into the apparent gravity, every tension times
    # |g_a| / g (no rotation of the support: no torque on the body), margin |g_a| / g.
    raw, load = _load('davit_rescue_boat_body.yaml')
    for a in ((2.0, 0.0, 0.0), (0.0, -1.5, 0.0), (1.0, 1.0, 0.5)):
        g_a = math.sqrt(a[0] ** 2 + a[1] ** 2 + (G + a[2]) ** 2)
        r = statics.body_margin_report(load.spec, load.geometry, load.rest, SupportState(a, gravity_mps2=(0, 0, -G)),
                                       dict(load.lifting_points))
        assert r.swung and r.balanced
        assert r.margin == pytest.approx(g_a / G, rel=1e-12)
        assert r.tensions_n == pytest.approx([t * g_a / G for t in r.static_tensions_n], rel=1e-11)
