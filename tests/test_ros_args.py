"""The ROS 2 command line and params files, read as rcl reads them."""

import textwrap

import pytest

from multistring_sim.errors import ConfigError
from multistring_sim.ros.args import TRANSPORT_ENV, flatten, load_params_file, parse_command_line, parse_value


def _write(tmp_path, text, name='params.yaml'):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return str(p)


def test_full_command_line_gives_namespace_node_name_files_and_assignments(tmp_path, monkeypatch):
    monkeypatch.delenv(TRANSPORT_ENV, raising=False)
    f = _write(tmp_path, """
        /**:
          ros__parameters:
            mass_kg: 3.0
    """)
    a = parse_command_line(['--transport', 'dds', '--ros-args', '--params-file', f, '-p', 'mass_kg:=2',
                            '-r', '__ns:=/crane', '-r', '__node:=sim1', '-r', 'support/imu:=mru'])
    assert a.transport == 'dds'
    assert a.namespace == '/crane' and a.node_name == 'sim1'
    assert a.params_files == (f,)
    assert dict(a.remaps) == {'support/imu': 'mru'}
    assert a.parameter_overrides('/crane/sim1') == {'mass_kg': 2}  # -p wins over the file


def test_nested_parameters_flatten_to_dotted_names(tmp_path):
    f = _write(tmp_path, """
        simulator:
          ros__parameters:
            geometry:
              preset: two_string
              alpha_deg: 30.0
            strings: {model: rigid, restitution: 0.0}
    """)
    assert load_params_file(f, '/simulator') == {
        'geometry.preset': 'two_string', 'geometry.alpha_deg': 30.0,
        'strings.model': 'rigid', 'strings.restitution': 0.0}


def test_node_name_key_must_match_the_fully_qualified_name(tmp_path):
    f = _write(tmp_path, """
        /crane/simulator:
          ros__parameters: {mass_kg: 1.0}
        /other/simulator:
          ros__parameters: {mass_kg: 9.0}
        /*/simulator:
          ros__parameters: {swl_n: 100.0, mass_kg: 5.0}
    """)
    assert load_params_file(f, '/crane/simulator') == {'mass_kg': 1.0, 'swl_n': 100.0}
    assert load_params_file(f, '/simulator') == {}


def test_wildcard_double_star_matches_any_namespace(tmp_path):
    f = _write(tmp_path, """
        /**:
          ros__parameters: {mass_kg: 2.0}
    """)
    assert load_params_file(f, '/a/b/simulator') == {'mass_kg': 2.0}
    assert load_params_file(f, '/simulator') == {'mass_kg': 2.0}


def test_values_are_read_as_yaml_scalars():
    assert parse_value('x', '2') == 2 and isinstance(parse_value('x', '2'), int)
    assert parse_value('x', '2.0') == 2.0
    assert parse_value('x', 'true') is True
    assert parse_value('x', 'imu') == 'imu'
    assert parse_value('x', '[1, 2.5]') == [1.0, 2.5]
    assert parse_value('x', "'30'") == '30'


def test_mixed_array_is_refused():
    with pytest.raises(ConfigError):
        parse_value('x', '[1, a]')


def test_file_without_ros_parameters_is_refused(tmp_path):
    f = _write(tmp_path, """
        simulator:
          mass_kg: 1.0
    """)
    with pytest.raises(ConfigError) as err:
        load_params_file(f, '/simulator')
    assert 'ros__parameters' in err.value.allowed


def test_missing_params_file_is_refused():
    with pytest.raises(ConfigError) as err:
        parse_command_line(['--ros-args', '--params-file', '/nonexistent/p.yaml'])
    assert err.value.key == '--params-file'


def test_assignment_without_colon_equals_is_refused():
    with pytest.raises(ConfigError):
        parse_command_line(['--ros-args', '-p', 'mass_kg=2'])


def test_transport_comes_from_the_environment_when_no_flag(monkeypatch):
    monkeypatch.setenv(TRANSPORT_ENV, 'dds')
    assert parse_command_line([]).transport == 'dds'
    monkeypatch.setenv(TRANSPORT_ENV, 'zenoh')
    with pytest.raises(ConfigError):
        parse_command_line([])


def test_default_transport_is_rclpy_only_when_importable(monkeypatch):
    import importlib.util
    monkeypatch.delenv(TRANSPORT_ENV, raising=False)
    expected = 'rclpy' if importlib.util.find_spec('rclpy') is not None else 'dds'
    assert parse_command_line([]).transport == expected


def test_unknown_transport_flag_is_refused():
    with pytest.raises(ConfigError):
        parse_command_line(['--transport', 'zenoh'])


def test_flatten_keeps_lists_as_arrays():
    assert flatten({'geometry': {'names': ['a', 'b']}}) == {'geometry.names': ['a', 'b']}
