"""The rest of a body whose sling is doubled, exactly or to lifting points 6e-8 m apart.

A doubled sling (two slings from the hook to one lifting point) is real rigging; so is a second
lifting eye a hair from the first.  Exactly doubled, both slings are taut and share (least-norm).
6e-8 m apart, the two rigid slings can both be taut only with the hook on their bisector plane, and
four equal slings from one hook only to four lifting points on a circle: at the rest some are slack
by ~1e-8 m.  The rest solver used to force every sling at length to SLSQP's accuracy taut and refuse
the scenario ('the closest attempt overstretches one by 2.47e-08 m'); it must find the rest.  Checked
against what any rest of a single fall must satisfy: the fall vertical (the hook and the total CoG
right below its anchor), its tension the total weight, no sling longer than its length, every taut
one at it, and the tensions balancing the weight.
"""

from __future__ import annotations

import numpy as np
import pytest

from multistring_sim.app.scenario import scenario_from_mapping

G = 9.81


def _boat(offset_m: float) -> dict:
    points = [{'name': 'bow_stbd', 'position_m': [1.8, -0.5, 0.55]},
              {'name': 'stern_stbd', 'position_m': [-1.8, -0.5, 0.55]},
              {'name': 'stern_port', 'position_m': [-1.8, 0.5, 0.55]},
              {'name': 'bow_port', 'position_m': [1.8, 0.5, 0.55]}]
    twin = 'bow_stbd'
    if offset_m:
        points.append({'name': 'bow_stbd2', 'position_m': [1.8 + offset_m, -0.5, 0.55]})
        twin = 'bow_stbd2'
    slings = [{'name': 'bow_stbd', 'length_m': 2.5, 'lifting_point': 'bow_stbd'},
              {'name': 'bow_stbd2', 'length_m': 2.5, 'lifting_point': twin},
              {'name': 'stern_stbd', 'length_m': 2.5, 'lifting_point': 'stern_stbd'},
              {'name': 'stern_port', 'length_m': 2.5, 'lifting_point': 'stern_port'},
              {'name': 'bow_port', 'length_m': 2.5, 'lifting_point': 'bow_port'}]
    return {'geometry': {'preset': 'hook', 'fall_anchor_m': [0.0, 0.0, 0.0], 'fall_length_m': 0.5,
                         'hook_mass_kg': 35.0, 'slings': slings},
            'mass_kg': 1500.0,
            'load': {'body': {'shape': 'box', 'length_m': 6.0, 'width_m': 2.4, 'height_m': 1.1,
                              'cog_m': [-0.15, 0.0, -0.15],
                              'inertia_kgm2': [[1058.4, 0.0, 0.0], [0.0, 3375.0, 0.0], [0.0, 0.0, 3375.0]],
                              'lifting_points': points}},
            'strings': {'model': 'rigid', 'restitution': 0.0}, 'support': {'profile': 'fixed'},
            'gravity_mps2': G}


@pytest.mark.parametrize('offset_m', [0.0, 6e-8, -6e-8, 2e-7])
def test_a_doubled_or_near_coincident_sling_has_a_rest(offset_m):
    cfg = scenario_from_mapping(_boat(offset_m))
    rest = cfg.body.rest
    R = rest.rotation
    cog = np.array(rest.position_m)
    hook = np.array(rest.points_m['hook'])
    body = cfg.body.spec
    assert rest.tensions_n['fall'] == pytest.approx((1500.0 + 35.0) * G, rel=1e-12)
    # the fall hangs vertically: the hook, and the CoG of hook and boat together, below its anchor
    assert np.abs(hook[:2]).max() <= 1e-9
    assert np.abs((1500.0 * cog[:2] + 35.0 * hook[:2]) / 1535.0).max() <= 1e-9
    force = np.array([0.0, 0.0, -1500.0 * G])
    torque = np.zeros(3)
    for spec in cfg.scenario.geometry.strings:
        if spec.lifting_point is None:
            continue
        p = cog + R @ body.arms_m[body.point_index(spec.lifting_point)]
        d = hook - p
        over = float(np.linalg.norm(d)) - spec.rest_length_m
        T = rest.tensions_n[spec.name]
        assert over <= 1e-9 and T >= 0.0
        if T > 0.0:
            assert abs(over) <= 1e-9
        force += T * d / np.linalg.norm(d)
        torque += np.cross(p - cog, T * d / np.linalg.norm(d))
    assert np.abs(force).max() <= 1e-8 * 1500.0 * G
    assert np.abs(torque).max() <= 1e-8 * 1500.0 * G * 3.0
    if offset_m == 0.0:   # exactly doubled: the two share equally (the least-norm split)
        assert rest.tensions_n['bow_stbd'] == pytest.approx(rest.tensions_n['bow_stbd2'], rel=1e-9)
        assert rest.tensions_n['bow_stbd'] > 0.0
