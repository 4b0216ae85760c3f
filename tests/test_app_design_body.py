"""``multistring-sim design check`` of a rigid-body load: the body's margin at its rest pose over the
envelope (statics only: no simulation), the same numbers as the point load where the body is one."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from multistring_sim.analysis import design as ds
from multistring_sim.app.scenario import body_load_from_mapping, load_scenario_mapping
from multistring_sim.cli.design_cmd import body_design_check
from multistring_sim.cli.main import main
from multistring_sim.physics import geometry as geo

ROOT = Path(__file__).resolve().parents[1]
G = 9.81


def test_the_four_string_body_at_its_cog_checks_as_the_point_load():
    load = body_load_from_mapping(load_scenario_mapping(ROOT / 'config' / 'body_thesis_four_string.yaml'))
    env = ds.parse_envelope('x=-2:2,y=-1:1,z=-2:2', 50)
    b = body_design_check(load, 1.0, G, env, 0.1, None)
    p = ds.design_check(geo.four_string(2.0, 2.0, 1.0), 1.0, env, gravity_mps2=G, warn_margin=0.1)
    assert b.worst_margin == pytest.approx(p.worst_margin, abs=1e-12)
    for sb, sp in zip(b.strings, p.strings, strict=True):
        assert sb.static_tension_n == pytest.approx(sp.static_tension_n, rel=1e-12)
        assert sb.max_tension_n == pytest.approx(sp.max_tension_n, rel=1e-12)
        assert sb.min_quasi_static_tension_n == pytest.approx(sp.min_quasi_static_tension_n, abs=1e-12)


def test_the_davit_boat_body_on_its_hook_rig_has_margin_g_a_over_g(capsys):
    # a heave envelope only: the rig hangs along the apparent gravity, margin (g + zdd) / g, worst at zdd = -2;
    # the largest tension (g + 2) / g times the static one
    path = ROOT / 'config' / 'davit_rescue_boat_body.yaml'
    assert main(['design', 'check', str(path), '--envelope', 'z=-2:2', '--swl-n', '8000', '--json']) == 1
    out = json.loads(capsys.readouterr().out)
    assert out['worst_margin'] == pytest.approx((G - 2.0) / G, rel=1e-12)
    for s in out['strings']:
        assert s['max_tension_n'] == pytest.approx(s['static_tension_n'] * (G + 2.0) / G, rel=1e-12)
    assert out['slack_criterion_ok'] and not out['swl_ok']  # the fall carries (1500 + 35) (g + 2) N > 8000 N
    assert main(['design', 'check', str(path), '--envelope', 'x=-2:2,y=-1.5:1.5,z=-2:2']) == 0
    assert 'a rigid body: its margin at the rest pose' in capsys.readouterr().out
