"""One scenario schema: the YAML reader, ``--set``, the node's parameters, ``--help`` and the README
all come from ``multistring_sim.app.schema`` and agree key by key."""

import math
import subprocess
import sys
from pathlib import Path

import pytest

from multistring_sim.app import schema
from multistring_sim.app.scenario import apply_overrides, load_scenario_mapping, scenario_from_mapping
from multistring_sim.cli.main import main as cli_main
from multistring_sim.errors import ConfigError
from multistring_sim.ros import simulator_node
from multistring_sim.ros.args import load_params_file, parse_command_line, parse_value, refuse_undeclared_parameters
from multistring_sim.ros.node_api import Node

ROOT = Path(__file__).resolve().parent.parent
FREE = str(ROOT / 'config' / 'thesis_two_string_free.yaml')


class ParamNode(Node):
    """A node with the parameter bookkeeping only (declare_parameters needs no transport)."""

    def __init__(self, overrides):
        super().__init__('simulator', '/', overrides)
        self.notes = []

    use_sim_time = False

    def msg_type(self, type_name):
        raise AssertionError('no messages here')

    def create_publisher(self, *a, **k):
        raise AssertionError('no publishers here')

    def create_subscription(self, *a, **k):
        raise AssertionError('no subscriptions here')

    def create_timer(self, *a, **k):
        raise AssertionError('no timers here')

    def now_ns(self):
        return 0

    @property
    def logger(self):
        node = self

        class _L:
            def info(self, msg):
                node.notes.append(msg)
            debug = warning = error = info
        return _L()

    def _spin_once(self, timeout_s):
        pass

    def destroy(self):
        pass


def node_config(**overrides):
    return simulator_node.declare_parameters(ParamNode(overrides))


# -- one schema, same defaults and ranges everywhere -------------------------------------------------

def test_node_parameter_specs_are_the_schemas_defaults_and_ranges_for_every_key():
    specs = {s.name: s for s in simulator_node.SCENARIO_PARAMETERS + simulator_node.NODE_PARAMETERS}
    node_keys = [k for k in schema.SCENARIO_KEYS if k.node] + list(schema.NODE_KEYS)
    assert set(specs) == {k.name for k in node_keys}
    for k in node_keys:
        s = specs[k.name]
        if k.required:
            assert math.isnan(s.default), k.name  # declared NaN: refused unless given
            assert s.range is None
            continue
        if k.default is schema.ABSENT:
            assert s.default == [0.0], k.name
        else:
            assert s.default == k.default, k.name
        if k.kind in ('number', 'numbers'):
            assert s.range == (k.low, k.high) and s.exclusive_low == k.low_open and s.exclusive_high == k.high_open
        if k.kind == 'choice':
            assert s.choices == k.choices
        assert s.read_only == (not k.live)
        for v in (k.low, k.high):  # the node refuses what the schema refuses, at both ends
            if k.kind == 'number' and math.isfinite(v):
                open_end = k.low_open if v == k.low else k.high_open
                if open_end:
                    with pytest.raises(ConfigError):
                        k.check(v)
                    with pytest.raises(ConfigError):
                        s.check(v)
                else:
                    assert k.check(v) == s.check(v) == v


def test_a_two_string_preset_without_alpha_is_the_same_v_from_yaml_and_on_the_node():
    from_yaml = scenario_from_mapping({'geometry': {'preset': 'two_string'}}).scenario.geometry
    on_node = node_config().scenario.geometry
    assert from_yaml == on_node
    assert from_yaml.strings[0].anchor_m[0] == pytest.approx(math.tan(math.radians(10.0)), rel=1e-15)


def test_an_elastic_string_without_ea_is_refused_from_yaml_and_on_the_node():
    with pytest.raises(ConfigError) as from_yaml:
        scenario_from_mapping({'strings': {'model': 'elastic'}})
    with pytest.raises(ConfigError) as on_node:
        node_config(**{'strings.model': 'elastic'})
    for err in (from_yaml.value, on_node.value):
        assert err.key == 'strings.axial_stiffness_n' and 'required' in err.allowed
    cfg = node_config(**{'strings.model': 'elastic', 'strings.axial_stiffness_n': 2.0e7})
    assert cfg.scenario.strings.axial_stiffness_n == 2.0e7


def test_every_default_builds_the_default_scenario_on_both_paths():
    from multistring_sim.motion.profiles import PROFILES
    from multistring_sim.physics.kinematics import STANDARD_GRAVITY_MPS2
    assert schema.KEYS['gravity_mps2'].default == STANDARD_GRAVITY_MPS2
    assert set(schema.SUPPORT_PROFILES) == set(PROFILES)
    cfg = scenario_from_mapping({})
    node = node_config()
    assert cfg.scenario == node.scenario
    # the node resolves the guards at 1 / physics_rate_hz (1 kHz) without capping the step there
    assert node.settings.max_step_s == schema.KEYS['integrator.max_step_s'].default
    assert node.settings.guard_interval_s == 1e-3


def test_readme_configuration_tables_are_the_schemas():
    text = (ROOT / 'README.md').read_text(encoding='utf-8')
    begin, end = text.index(schema.README_BEGIN), text.index(schema.README_END) + len(schema.README_END)
    assert text[begin:end] == schema.readme_tables(), \
        'README tables differ from the schema: paste `python -m multistring_sim.app.schema` into README.md'


def test_help_texts_list_every_key_with_its_default_and_range():
    node_help = simulator_node.parameters_help()
    for spec in simulator_node.SCENARIO_PARAMETERS + simulator_node.NODE_PARAMETERS:
        assert f'  {simulator_node.parameter_help_line(spec)}\n      {spec.description}' in node_help
    from multistring_sim.cli.simulate_cmd import keys_help
    sim_help = keys_help()
    for k in schema.scenario_keys():
        assert f'  {k.name} = {schema.default_text(k)}; {k.allowed()}' in sim_help
    assert 'geometry.alpha_deg = 10.0; a double in (0, 89]; at 0 the two strings coincide' in node_help
    assert 'strings.axial_stiffness_n = required; a double in (0, 1e+12] (required when strings.model is elastic)' \
        in node_help


def test_simulate_help_exits_0_with_the_key_list(capsys):
    assert cli_main(['simulate', '--help']) == 0
    out = capsys.readouterr().out
    assert 'strings.axial_stiffness_n = required' in out and 'geometry.alpha_deg = 10.0' in out


# -- alpha: the whole range simulates, beyond it is refused with the reason ---------------------------

@pytest.mark.parametrize('alpha_deg', [1e-12, 1e-3, 45.0, 89.0])
def test_every_alpha_in_the_range_simulates(alpha_deg):
    """Inside (0, 89] the V under a support accelerating forward swings and stays finite; at rest the
    two tensions carry the weight: (T1 + T2) cos alpha = m g (eq. 2.62 with a = 0; near alpha = 0 the
    strings are almost parallel and only their sum is well conditioned)."""
    from multistring_sim.physics.simulation import Simulation
    raw = {'geometry': {'alpha_deg': alpha_deg}, 'initial': {'swing_rate_deg_s': 5.0},
           'support': {'profile': 'constant', 'accel_mps2': [0.5, 0.0, 0.0]}}
    cfg = scenario_from_mapping(raw)
    snap = Simulation(cfg.scenario, cfg.motion, cfg.settings).advance_to(1.0)
    assert all(math.isfinite(c) for c in snap.position_m)
    rest = scenario_from_mapping({'geometry': {'alpha_deg': alpha_deg}})
    at_rest = Simulation(rest.scenario, rest.motion, rest.settings).advance_to(0.1)
    total_n = sum(s.tension_n for s in at_rest.strings)
    assert total_n * math.cos(math.radians(alpha_deg)) == pytest.approx(9.81, rel=1e-9)


@pytest.mark.parametrize('alpha_deg', [0.0, -1e-9, 89.0000001, 89.999, 90.0])
def test_alpha_beyond_the_range_is_refused_with_the_reason(alpha_deg):
    with pytest.raises(ConfigError) as err:
        scenario_from_mapping({'geometry': {'alpha_deg': alpha_deg}})
    assert err.value.key == 'geometry.alpha_deg' and '(0, 89]' in err.value.allowed
    assert 'horizontal' in err.value.allowed and 'coincide' in err.value.allowed


# -- YAML traps ---------------------------------------------------------------------------------------

@pytest.mark.parametrize(('text', 'value'), [('1e5', 1e5), ('1.0e6', 1e6), ('-2E-3', -2e-3), ('.5e1', 5.0),
                                             ('1e9', 1e9), ('2', 2), ('2.5', 2.5), ('1_000', 1000)])
def test_exponent_numbers_are_numbers_in_files_set_values_and_params(tmp_path, text, value):
    f = tmp_path / 's.yaml'
    f.write_text(f'mass_kg: {text}\n', encoding='utf-8')
    assert load_scenario_mapping(f)['mass_kg'] == value
    assert apply_overrides({}, [f'mass_kg={text}'], note=lambda n: None)['mass_kg'] == value
    p = tmp_path / 'p.yaml'
    p.write_text(f'/**:\n  ros__parameters:\n    swl_n: {text}\n', encoding='utf-8')
    assert load_params_file(str(p), '/simulator')['swl_n'] == value
    assert parse_value('swl_n', text) == value


def test_the_yaml_reader_leaves_pyyamls_safe_loader_alone():
    import yaml
    assert yaml.safe_load('a: 1e5') == {'a': '1e5'}


def test_an_elastic_ea_written_1e7_in_a_scenario_file_is_taken(tmp_path):
    f = tmp_path / 'e.yaml'
    f.write_text('strings: {model: elastic, axial_stiffness_n: 1e7, damping_ratio: 0.1}\n', encoding='utf-8')
    cfg = scenario_from_mapping(load_scenario_mapping(f))
    assert cfg.scenario.strings.axial_stiffness_n == 1e7


def test_switching_the_string_model_by_set_drops_the_other_models_keys_with_a_note():
    notes = []
    raw = apply_overrides(load_scenario_mapping(FREE), ['strings.model=elastic', 'strings.axial_stiffness_n=1e7'],
                          note=notes.append)
    assert raw['strings'] == {'model': 'elastic', 'axial_stiffness_n': 1e7}
    assert len(notes) == 1 and 'strings.restitution' in notes[0] and 'dropped' in notes[0]
    assert scenario_from_mapping(raw).scenario.strings.axial_stiffness_n == 1e7
    back = apply_overrides(raw, ['strings.model=rigid'], note=notes.append)
    assert back['strings'] == {'model': 'rigid'} and 'strings.axial_stiffness_n' in notes[-1]


def test_switching_the_preset_by_set_drops_the_other_presets_keys(capsys):
    assert cli_main(['simulate', FREE, '--duration', '0.2', '--set', 'geometry.preset=four_string',
                     '--set', 'initial.swing_angle_deg=0']) == 0
    err = capsys.readouterr().err
    assert 'dropped geometry.alpha_deg' in err and 'dropped geometry.drop_m' in err


def test_a_key_given_with_the_model_by_set_is_still_refused_by_name():
    raw = apply_overrides(load_scenario_mapping(FREE), ['strings.model=elastic', 'strings.restitution=0.5',
                                                        'strings.axial_stiffness_n=1e7'], note=lambda n: None)
    with pytest.raises(ConfigError) as err:
        scenario_from_mapping(raw)
    assert err.value.key == 'strings.restitution' and 'rigid' in err.value.allowed


def test_the_node_ignores_a_scenario_files_keys_of_another_model_with_a_note():
    node = ParamNode({'scenario_file': FREE, 'strings.model': 'elastic', 'strings.axial_stiffness_n': 1e7})
    cfg = simulator_node.declare_parameters(node)
    assert cfg.scenario.strings.axial_stiffness_n == 1e7
    assert any('strings.restitution' in n for n in node.notes)
    with pytest.raises(ConfigError) as err:  # given by -p / a params file: refused by name
        node_config(**{'strings.model': 'elastic', 'strings.axial_stiffness_n': 1e7, 'strings.restitution': 0.5})
    assert err.value.key == 'strings.restitution'


def test_empty_scenario_and_params_files_are_refused_saying_so(tmp_path):
    f = tmp_path / 'empty.yaml'
    f.write_text('# nothing\n', encoding='utf-8')
    with pytest.raises(ConfigError) as err:
        load_scenario_mapping(f)
    assert 'empty' in err.value.allowed
    with pytest.raises(ConfigError) as err:
        load_params_file(str(f), '/simulator')
    assert err.value.key == '--params-file' and 'empty' in err.value.allowed


# -- the ROS command line -----------------------------------------------------------------------------

def test_transport_rclpy_without_rclpy_is_one_line_exit_2(monkeypatch, capsys):
    import importlib.util
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, 'find_spec', lambda name, *a: None if name == 'rclpy' else real(name, *a))
    with pytest.raises(ConfigError) as err:
        parse_command_line(['--transport', 'rclpy'])
    assert err.value.key == '--transport' and 'sourcing a ROS 2' in err.value.allowed and 'dds' in err.value.allowed
    assert simulator_node.main(['--transport', 'rclpy']) == 2
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert len(lines) == 1 and 'rclpy' in lines[0]


def test_refuse_undeclared_parameters_names_the_key_and_the_declared_ones():
    node = ParamNode({'rate_hz': 5.0})
    node.declare_parameter('rate_hz', 1.0)
    refuse_undeclared_parameters(node, 'the recorder')
    node = ParamNode({'rate_hzz': 5.0, 'use_sim_time': True})
    node.declare_parameter('rate_hz', 1.0)
    with pytest.raises(ConfigError) as err:
        refuse_undeclared_parameters(node, 'the recorder')
    assert err.value.key == 'rate_hzz' and 'rate_hz' in err.value.allowed and 'the recorder' in err.value.allowed


def test_importing_the_ros_command_line_and_the_schema_imports_no_scipy():
    code = ('import sys, multistring_sim.ros.args, multistring_sim.app.schema\n'
            'print(sorted(m for m in sys.modules if m.split(".")[0] in ("scipy", "numpy")))\n')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, check=True, timeout=60)
    assert out.stdout.strip() == '[]'



def test_an_integer_beyond_int64_is_refused_as_ros_does(tmp_path):
    with pytest.raises(ConfigError) as err:
        parse_value('mass_kg', '1' + '0' * 30)
    assert err.value.key == 'mass_kg' and 'int64' in err.value.allowed
    f = tmp_path / 's.yaml'
    f.write_text('mass_kg: ' + '9' * 400 + '\n', encoding='utf-8')
    with pytest.raises(ConfigError) as err:
        node_config(scenario_file=str(f))
    assert err.value.key == 'mass_kg' and 'int64' in err.value.allowed


def test_the_shipped_scenarios_and_params_file_still_load():
    for path in sorted((ROOT / 'config').glob('thesis_*.yaml')):
        scenario_from_mapping(load_scenario_mapping(path))
    args = parse_command_line(['--transport', 'dds', '--ros-args', '--params-file',
                               str(ROOT / 'config' / 'simulator_params.yaml')])
    cfg = simulator_node.declare_parameters(ParamNode(args.parameter_overrides('/simulator')))
    assert cfg.scenario.mass_kg == 2.0 and cfg.swl_n == 1000.0


@pytest.mark.parametrize(('geometry', 'key'), [
    ({'preset': 'four_string', 'height_m': 0.001, 'length_front_m': 1998.0}, 'geometry.height_m'),
    ({'preset': 'custom', 'strings': [{'name': 'a', 'anchor_m': [-1.0, 0.0, 0.0], 'rest_length_m': 1.0 + 1e-6},
                                      {'name': 'b', 'anchor_m': [1.0, 0.0, 0.0], 'rest_length_m': 1.0 + 1e-6}]},
     'geometry.strings'),
])
def test_a_string_taut_at_rest_within_1_deg_of_horizontal_is_refused_for_every_preset(geometry, key):
    """The V's alpha <= 89 deg, said of every string taut at rest: a four-string H of 1 mm under anchors
    2 km apart hangs its strings 89.94 deg from the vertical (the statics failed: no complementary solution)."""
    with pytest.raises(ConfigError) as err:
        scenario_from_mapping({'geometry': geometry})
    assert err.value.key == key and '89 deg from the vertical' in err.value.allowed
    ok = scenario_from_mapping({'geometry': {'preset': 'four_string', 'height_m': 0.0175, 'length_front_m': 2.0,
                                             'length_side_m': 0.001}})  # 88.997 deg: taken
    assert ok.scenario.geometry.preset == 'four_string'


def test_the_nodes_run_time_parameters_are_the_schemas_and_the_conditioners_defaults():
    """The run-time rules' parameters come from the schema (so --help and the README list them); the
    plausibility defaults are the conditioner's InputLimits."""
    from multistring_sim.app.conditioner import InputLimits
    limits = InputLimits()
    for name in ('max_accel_mps2', 'max_angular_rate_rps', 'max_angular_accel_rps2', 'future_tolerance_s'):
        assert schema.KEYS[name].default == getattr(limits, name)
    declared = {s.name for s in simulator_node.NODE_PARAMETERS}
    assert {'load_frame_id', 'diagnostics_rate_hz', 'catch_up_limit_s', 'tick_budget_s', 'future_tolerance_s',
            'max_accel_mps2', 'max_angular_rate_rps', 'max_angular_accel_rps2'} <= declared
    assert 'catch_up_limit_s = 1.0' in simulator_node.parameters_help()


@pytest.mark.parametrize('stepper', ['auto', 'kernel', 'scipy'])
def test_the_stepper_is_chosen_by_the_scenario(stepper):
    cfg = scenario_from_mapping({'integrator': {'stepper': stepper}})
    assert cfg.settings.stepper == stepper


def test_an_unknown_stepper_is_refused_naming_the_key_and_the_choices():
    with pytest.raises(ConfigError) as err:
        scenario_from_mapping({'integrator': {'stepper': 'euler'}})
    msg = str(err.value)
    assert 'integrator.stepper' in msg and 'euler' in msg and 'kernel' in msg and 'scipy' in msg
