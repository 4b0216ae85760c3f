"""The schema's body load (load.body), strings on lifting points, the water keys and tilt_warn_deg: values
taken as given, defaults from the schema, bad input refused naming key, value and what was expected."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from multistring_sim.app import schema
from multistring_sim.app.scenario import body_load_from_mapping, scenario_from_mapping
from multistring_sim.errors import ConfigError
from multistring_sim.physics import body, statics
from multistring_sim.physics import geometry as geo
from multistring_sim.physics.model import RigidStrings

POINTS = [{'name': 'bow_stbd', 'position_m': [2.25, -1.1, 0.6]},
          {'name': 'stern_stbd', 'position_m': [-2.25, -1.1, 0.6]},
          {'name': 'stern_port', 'position_m': [-2.25, 1.1, 0.6]},
          {'name': 'bow_port', 'position_m': [2.25, 1.1, 0.6]}]
BOAT = {'geometry': {'preset': 'four_string', 'height_m': 3.0, 'length_front_m': 2.2, 'length_side_m': 4.5,
                     'lifting_points': ['bow_stbd', 'stern_stbd', 'stern_port', 'bow_port']},
        'mass_kg': 1500.0, 'strings': {'model': 'rigid'},
        'load': {'body': {'shape': 'box', 'length_m': 5.5, 'width_m': 2.2, 'height_m': 1.2, 'cog_m': [-0.3, 0.0, -0.1],
                          'lifting_points': POINTS}}}


def _with(path: str, value, base=BOAT):
    raw = copy.deepcopy(base)
    node = raw
    *head, leaf = path.split('.')
    for p in head:
        node = node[p]
    if value is None:
        del node[leaf]
    else:
        node[leaf] = value
    return raw


def test_a_box_body_on_the_four_string_preset_is_the_box_preset_and_rests_as_the_statics_say():
    load = body_load_from_mapping(BOAT)
    assert load is not None
    spec = load.spec
    box = body.box(5.5, 2.2, 1.2, 1500.0)
    assert spec.mass_kg == 1500.0 and spec.inertia_kgm2 == box.inertia_kgm2 and spec.cog_m == (-0.3, 0.0, -0.1)
    assert spec.names == ('bow_stbd', 'stern_stbd', 'stern_port', 'bow_port')
    assert dict(load.lifting_points) == {'s1': 'bow_stbd', 's2': 'stern_stbd', 's3': 'stern_port', 's4': 'bow_port'}
    four = geo.four_string(3.0, 2.2, 4.5)
    rest = statics.body_rest_of(spec, four, dict(load.lifting_points), RigidStrings(), 9.81)
    assert load.rest == rest
    assert load.geometry.rest_point_m == rest.position_m  # the load's rest point is the CoG at rest
    # the anchors right above the lifting points: four vertical slings of the preset's length, a parallelogram;
    # the boat hangs level, the CoG 0.3 m aft loads the stern slings: per sling m g 1.95 / 4.5 / 2 at the bow
    # and m g 2.55 / 4.5 / 2 at the stern (moments about the CoG; port and starboard alike by symmetry)
    assert body.tilt_rad((1, 0, 0, 0), rest.orientation_wxyz) == pytest.approx(0.0, abs=1e-12)
    L = float(np.sqrt(3.0 ** 2 + 1.1 ** 2 + 2.25 ** 2))
    assert rest.position_m == pytest.approx((-0.3, 0.0, -L - 0.7), abs=1e-12)
    mg = 1500.0 * 9.81
    assert [rest.tensions_n[s] for s in ('s1', 's2', 's3', 's4')] == pytest.approx(
        [mg * 1.95 / 9.0, mg * 2.55 / 9.0, mg * 2.55 / 9.0, mg * 1.95 / 9.0], rel=1e-12)


def test_a_cylinder_with_its_own_inertia_and_a_hook_network_on_lifting_points():
    raw = {'geometry': {'preset': 'hook', 'fall_length_m': 1.0, 'hook_mass_kg': 20.0,
                        'slings': [{'name': 'a', 'length_m': 2.0, 'lifting_point': 'fore'},
                                   {'name': 'b', 'length_m': 2.0, 'lifting_point': 'aft'}]},
           'mass_kg': 300.0,
           'load': {'body': {'shape': 'cylinder', 'radius_m': 0.4, 'length_m': 3.0, 'axis': 'x',
                             'inertia_kgm2': [[30.0, 0.0, 0.0], [0.0, 200.0, 0.0], [0.0, 0.0, 200.0]],
                             'lifting_points': [{'name': 'fore', 'position_m': [1.2, 0.0, 0.4]},
                                                {'name': 'aft', 'position_m': [-1.2, 0.0, 0.4]}]}}}
    load = body_load_from_mapping(raw)
    assert load is not None
    assert load.spec.inertia_kgm2 == ((30.0, 0.0, 0.0), (0.0, 200.0, 0.0), (0.0, 0.0, 200.0))
    assert isinstance(load.spec.shape, body.CylinderShape) and load.spec.shape.axis == 'x'
    assert dict(load.lifting_points) == {'a': 'fore', 'b': 'aft'}
    assert load.rest.tensions_n['fall'] == pytest.approx((300.0 + 20.0) * 9.81, rel=1e-12)
    hook = np.array(load.rest.points_m['hook'])
    assert hook == pytest.approx([0.0, 0.0, -1.0], abs=1e-12)
    assert load.geometry.points[0].rest_position_m == load.rest.points_m['hook']


def test_a_point_load_has_no_body_and_takes_no_lifting_point():
    assert body_load_from_mapping({'geometry': {'preset': 'four_string'}}) is None
    with pytest.raises(ConfigError) as e:
        body_load_from_mapping({'geometry': {'preset': 'four_string', 'lifting_points': ['a', 'b', 'c', 'd']}})
    assert e.value.key == 'geometry.lifting_points[0]' and 'point mass' in e.value.allowed


@pytest.mark.parametrize(('path', 'value', 'key', 'expected'), [
    ('load.body.shape', 'sphere', 'load.body.shape', 'one of box, cylinder'),
    ('load.body.shape', None, 'load.body.shape', 'required'),
    ('load.body.radius_m', 0.5, 'load.body.radius_m', 'belongs to load.body.shape cylinder'),
    ('load.body.width_m', -1.0, 'load.body.width_m', '[0.001, 10000]'),
    ('load.body.height_m', None, 'load.body.height_m', 'required'),
    ('load.body.inertia_kgm2', [[1.0, 0.0], [0.0, 1.0]], 'load.body.inertia_kgm2', '3 rows of 3'),
    ('load.body.inertia_kgm2', [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 5.0]], 'body.inertia_kgm2',
     'triangle inequalities'),
    ('load.body.inertia_kgm2', [[1.0, 2.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], 'body.inertia_kgm2',
     'not symmetric'),
    ('load.body.cog_m', [0.0, 'x', 0.0], 'load.body.cog_m[1]', 'finite number'),
    ('load.body.lifting_points', [], 'load.body.lifting_points', 'non-empty list'),
    ('load.body.lifting_points', POINTS + [POINTS[0]], 'load.body.lifting_points[4].name', 'no other lifting point'),
    ('load.body.lifting_points', [{'name': 'p', 'position_m': [0, 0]}], 'load.body.lifting_points[0].position_m',
     'three finite numbers'),
    ('load.body.mass_kg', 10.0, 'load.body.mass_kg', 'a known key'),
    ('geometry.lifting_points', ['bow_stbd', 'stern_stbd', 'stern_port', 'keel'], 'geometry.lifting_points[3]',
     "one of the body's lifting points"),
    ('geometry.lifting_points', ['bow_stbd', 'stern_stbd'], 'geometry.lifting_points', 'every string'),
    ('geometry.lifting_points', None, 'geometry.lifting_points', 'every string'),
])
def test_a_bad_body_is_refused_naming_key_value_and_expected(path, value, key, expected):
    with pytest.raises(ConfigError) as e:
        body_load_from_mapping(_with(path, value))
    assert e.value.key == key, e.value
    assert expected in e.value.allowed, e.value


def test_a_sling_lifting_point_names_a_point_of_the_body_and_every_sling_needs_one():
    raw = {'geometry': {'preset': 'hook', 'slings': [{'name': 'a', 'length_m': 2.0, 'lifting_point': 'fore'},
                                                     {'name': 'b', 'length_m': 2.0}]},
           'mass_kg': 300.0, 'load': {'body': {'shape': 'box', 'length_m': 3.0, 'width_m': 1.0, 'height_m': 1.0,
                                               'lifting_points': [{'name': 'fore', 'position_m': [1.0, 0, 0.5]}]}}}
    with pytest.raises(ConfigError) as e:
        body_load_from_mapping(raw)
    assert e.value.key == 'geometry.slings' and e.value.value == ['b']


def test_the_scenario_of_a_body_load_is_the_cores_body_scenario():
    cfg = scenario_from_mapping(BOAT)
    scen = cfg.scenario
    assert scen.body == cfg.body.spec
    assert {s.name: s.lifting_point for s in scen.geometry.strings} == dict(cfg.body.lifting_points)
    assert statics.body_rest(scen).position_m == pytest.approx(cfg.body.rest.position_m, abs=1e-12)


def test_a_body_refuses_a_swing_angle():
    raw = _with('initial', {'swing_angle_deg': 5.0})
    with pytest.raises(ConfigError, match='initial.swing_angle_deg'):
        scenario_from_mapping(raw)


def test_water_without_a_load_shape_and_unknown_water_keys_are_refused():
    base = {'geometry': {'preset': 'two_string'}}
    with pytest.raises(ConfigError) as e:
        scenario_from_mapping({**base, 'water': {'depth_m': 50.0}})
    assert e.value.key == 'load_shape'
    with pytest.raises(ConfigError) as e:
        scenario_from_mapping({**base, 'water': {'depth': 50.0}, 'load_shape': {'kind': 'sphere', 'radius_m': 0.5}})
    assert e.value.key == 'water.depth'
    with pytest.raises(ConfigError) as e:
        scenario_from_mapping({**base, 'load_shape': {'kind': 'cone'}})
    assert e.value.key == 'load_shape.kind' and 'box, vertical_cylinder, sphere' in e.value.allowed
    with pytest.raises(ConfigError) as e:
        scenario_from_mapping({**base, 'load_shape': {'kind': 'sphere', 'radius_m': 0.5, 'density_kgpm3': -1}})
    assert e.value.key == 'load_shape.density_kgpm3'


def test_tilt_warn_deg_is_a_node_parameter_with_its_range():
    k = schema.KEYS['tilt_warn_deg']
    assert not k.scenario and k.live and k.default == 10.0 and (k.low, k.high) == (0.0, 180.0)
    with pytest.raises(ConfigError, match='tilt_warn_deg'):
        k.check(200.0)
    # the schema is the one place: the monitor's default is the schema's
    from multistring_sim.app.monitor import AlertLimits
    assert AlertLimits().tilt_warn_deg == k.default


def test_a_body_starts_at_its_rest_attitude_or_at_the_given_attitude_and_spin():
    from scipy.spatial.transform import Rotation
    rest = scenario_from_mapping(BOAT)
    assert rest.scenario.initial_orientation_wxyz == pytest.approx(rest.body.rest.orientation_wxyz, abs=0)
    assert rest.scenario.initial_angular_velocity_rps == (0.0, 0.0, 0.0)
    raw = _with('initial', {'position_m': [0.0, 0.0, -3.5], 'attitude_rpy_deg': [4.0, -2.0, 30.0],
                            'angular_velocity_rps': [0.0, 0.1, -0.2]})
    scen = scenario_from_mapping(raw).scenario
    w, x, y, z = scen.initial_orientation_wxyz
    # REP-103 fixed axes: R = Rz(yaw) Ry(pitch) Rx(roll)
    def rot(axis, deg):
        c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
        i, j = [(1, 2), (2, 0), (0, 1)][axis]
        R = np.eye(3)
        R[i, i] = R[j, j] = c
        R[i, j], R[j, i] = -s, s
        return R
    expect = rot(2, 30.0) @ rot(1, -2.0) @ rot(0, 4.0)
    assert np.allclose(Rotation.from_quat([x, y, z, w]).as_matrix(), expect, rtol=0, atol=1e-15)
    assert scen.initial_angular_velocity_rps == (0.0, 0.1, -0.2)
    assert scen.initial_position_m == (0.0, 0.0, -3.5)


@pytest.mark.parametrize(('leaf', 'value', 'key', 'bad', 'expected'), [
    ('attitude_rpy_deg', [0.0, 190.0, 0.0], 'initial.attitude_rpy_deg[1]', 190.0, '-180'),
    ('attitude_rpy_deg', [1.0, 2.0], 'initial.attitude_rpy_deg', [1.0, 2.0], 'x, y, z'),
    ('angular_velocity_rps', [0.0, 0.0, 101.0], 'initial.angular_velocity_rps[2]', 101.0, '100'),
    ('angular_velocity_rps', 'fast', 'initial.angular_velocity_rps', 'fast', 'x, y, z')])
def test_a_bad_start_attitude_or_spin_is_refused_naming_key_value_and_expected(leaf, value, key, bad, expected):
    with pytest.raises(ConfigError) as e:
        scenario_from_mapping(_with('initial', {leaf: value}))
    assert e.value.key == key and e.value.value == bad and expected in e.value.allowed


@pytest.mark.parametrize('leaf', ['attitude_rpy_deg', 'angular_velocity_rps'])
def test_a_point_load_takes_no_start_attitude_or_spin(leaf):
    raw = {'geometry': {'preset': 'two_string', 'alpha_deg': 30.0, 'drop_m': 1.0}, 'mass_kg': 1.0,
           'initial': {leaf: [0.0, 0.0, 1.0]}}
    with pytest.raises(ConfigError) as e:
        scenario_from_mapping(raw)
    assert e.value.key == f'initial.{leaf}' and 'load.body' in e.value.allowed
