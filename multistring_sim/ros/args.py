"""The ROS 2 command line, read the way rcl reads it, for both transports.

    simulator [--transport dds|rclpy] --ros-args --params-file F -p name:=value \\
              -r __ns:=/ns -r __node:=name -r from:=to

* ``--params-file``: a ROS 2 params YAML file: top-level keys are node names (``simulator``,
  ``/ns/simulator``, with ``*`` for one name segment and ``/**`` for any), each holding
  ``ros__parameters:``; nested mappings flatten to dotted names (``geometry: {alpha_deg: 30}``
  is ``geometry.alpha_deg``).  Several files apply in order; for the same node later keys win, and
  the more specific node name wins over a wildcard in the same file, as in rcl.
* ``-p name:=value``: the value is a YAML scalar or flow sequence (``2``, ``2.0``, ``true``,
  ``[1.0, 2.0]``, ``hello``); ``-p`` assignments win over params files.
* ``-r __ns:=/ns``, ``-r __node:=name``: namespace and node name; ``-r a:=b`` remaps a topic.
* ``--transport``: before ``--ros-args``; else ``MULTISTRING_SIM_TRANSPORT``; else rclpy when it
  can be imported, Cyclone DDS otherwise.  Asking for rclpy where it cannot be imported is one
  ConfigError (source ROS 2, or use dds).

Values are read with the scenario schema's YAML reader (``1e9`` is a number, as rcl reads it);
this module imports neither numpy nor scipy.
"""

from __future__ import annotations

import importlib.util
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

from ..app.schema import flatten as schema_flatten
from ..app.schema import load_yaml, one_line, read_yaml_file
from ..errors import ConfigError

TRANSPORTS = ('dds', 'rclpy')
TRANSPORT_ENV = 'MULTISTRING_SIM_TRANSPORT'


@dataclass(frozen=True)
class RosArgs:
    """What the command line says, before the parameter files are read."""

    transport: str
    node_name: str | None = None
    namespace: str | None = None
    params_files: tuple[str, ...] = ()
    param_assignments: tuple[tuple[str, Any], ...] = ()
    remaps: tuple[tuple[str, str], ...] = ()
    ros_argv: tuple[str, ...] = ()           # the --ros-args section as given (for rclpy.init)
    other_args: tuple[str, ...] = field(default=())  # anything that is neither

    def parameter_overrides(self, node_fqn: str) -> dict[str, Any]:
        """Every override for the node ``node_fqn`` (files in order, then ``-p``)."""
        out: dict[str, Any] = {}
        for path in self.params_files:
            out.update(load_params_file(path, node_fqn))
        out.update(dict(self.param_assignments))
        return out


def default_transport() -> str:
    env = os.environ.get(TRANSPORT_ENV, '').strip().lower()
    if env:
        if env not in TRANSPORTS:
            raise ConfigError(TRANSPORT_ENV, env, 'dds or rclpy')
        return env
    return 'rclpy' if importlib.util.find_spec('rclpy') is not None else 'dds'


def parse_command_line(argv: Sequence[str]) -> RosArgs:
    """Parse ``argv`` (without the program name)."""
    argv = list(argv)
    transport: str | None = None
    other: list[str] = []
    i = 0
    while i < len(argv) and argv[i] != '--ros-args':
        a = argv[i]
        if a == '--transport' or a.startswith('--transport='):
            if '=' in a:
                transport = a.split('=', 1)[1]
            else:
                if i + 1 >= len(argv):
                    raise ConfigError('--transport', None, 'dds or rclpy')
                i += 1
                transport = argv[i]
            if transport not in TRANSPORTS:
                raise ConfigError('--transport', transport, 'dds or rclpy')
        else:
            other.append(a)
        i += 1
    ros_argv: list[str] = []
    files: list[str] = []
    params: list[tuple[str, Any]] = []
    remaps: list[tuple[str, str]] = []
    node_name = namespace = None
    while i < len(argv):
        a = argv[i]
        if a == '--ros-args':
            ros_argv.append(a)
            i += 1
            continue
        if a == '--':  # end of the ROS section
            other.extend(argv[i + 1:])
            break
        if a in ('--params-file', '-p', '--param', '-r', '--remap'):
            if i + 1 >= len(argv):
                raise ConfigError(a, None, f'a value after {a}')
            val = argv[i + 1]
            ros_argv += [a, val]
            i += 2
            if a == '--params-file':
                if not os.path.isfile(val):
                    raise ConfigError('--params-file', val, 'an existing params YAML file')
                files.append(val)
            elif a in ('-p', '--param'):
                params.append(parse_assignment(val))
            else:
                src, dst = _split_assignment(a, val)
                if src == '__ns':
                    namespace = dst
                elif src == '__node' or src == '__name':
                    node_name = dst
                else:
                    remaps.append((src, dst))
            continue
        if a in ('--log-level', '--enclave', '-e'):
            ros_argv += argv[i:i + 2]
            i += 2
            continue
        if a.startswith('--'):
            ros_argv.append(a)  # flags such as --disable-stdout-logs: rclpy's business
            i += 1
            continue
        raise ConfigError('--ros-args', a, '--params-file F, -p name:=value or -r from:=to')
    transport = transport or default_transport()
    if transport == 'rclpy' and importlib.util.find_spec('rclpy') is None:
        raise ConfigError('--transport', 'rclpy', 'dds, or rclpy after sourcing a ROS 2 environment (rclpy is not '
                          'importable here)')
    return RosArgs(transport, node_name, namespace, tuple(files), tuple(params),
                   tuple(remaps), tuple(ros_argv), tuple(other))


def _split_assignment(flag: str, text: str) -> tuple[str, str]:
    if ':=' not in text:
        raise ConfigError(flag, text, 'name:=value')
    name, value = text.split(':=', 1)
    if not name:
        raise ConfigError(flag, text, 'name:=value with a name')
    return name, value


def parse_assignment(text: str) -> tuple[str, Any]:
    """``name:=value`` with the value read as YAML, as rcl reads ``-p``."""
    name, raw = _split_assignment('-p', text)
    return name, parse_value(name, raw)


def parse_value(name: str, raw: str) -> Any:
    value = load_yaml(raw, name, raw) if raw != '' else ''
    if value is None:
        value = raw  # rcl keeps an empty / ~ value as a string
    return _check_value(name, value)


#: ROS 2 integer parameters are int64.
INT64 = (-(2 ** 63), 2 ** 63 - 1)


def _check_value(name: str, value: Any) -> Any:
    for v in value if isinstance(value, list) else [value]:
        if isinstance(v, int) and not isinstance(v, bool) and not INT64[0] <= v <= INT64[1]:
            raise ConfigError(name, one_line(repr(value), 60), 'integers in the int64 range (a ROS 2 integer '
                              'parameter), or a double such as 1e30')
    if isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, list):
        if not value:
            return value
        kinds = {type(v) for v in value}
        if kinds <= {bool} or kinds <= {int} or kinds <= {float, int} - {bool} or kinds <= {str}:
            if kinds == {int, float}:
                return [float(v) for v in value]
            return value
        raise ConfigError(name, value, 'an array whose elements are all bools, numbers or strings')
    raise ConfigError(name, value, 'a bool, integer, double, string or array')


def flatten(mapping: Mapping[str, Any], prefix: str = '') -> dict[str, Any]:
    """``{'a': {'b': 1}}`` -> ``{'a.b': 1}`` (what rcl does with nested parameter mappings),
    every value checked as a ROS parameter value."""
    return {key: _check_value(key, v) for key, v in schema_flatten(mapping, prefix).items()}


def _name_pattern(key: str) -> re.Pattern[str]:
    k = key if key.startswith('/') else '/' + key
    parts = []
    for seg in k.strip('/').split('/'):
        if seg == '**':
            parts.append('(?:/[^/]+)*')
        else:
            parts.append('/' + re.escape(seg).replace(r'\*', '[^/]*'))
    return re.compile(''.join(parts) + '$')


def load_params_file(path: str, node_fqn: str) -> dict[str, Any]:
    """The parameters a ROS 2 params file gives the node ``node_fqn`` (``/ns/name``)."""
    doc = read_yaml_file(path, '--params-file')
    if doc is None:
        raise ConfigError('--params-file', path, 'a params file with a node name holding ros__parameters: '
                          '(the file is empty)')
    if not isinstance(doc, Mapping):
        raise ConfigError('--params-file', path, 'a mapping of node names to {ros__parameters: ...}')
    matches: list[tuple[int, dict[str, Any]]] = []
    for key, body in doc.items():
        if not isinstance(key, str) or not isinstance(body, Mapping) or 'ros__parameters' not in body:
            raise ConfigError(f'{path}: {one_line(repr(key), 80)}', one_line(repr(body), 80),
                              'a node name holding a ros__parameters: mapping')
        params = body['ros__parameters']
        if params is None:
            params = {}
        if not isinstance(params, Mapping):
            raise ConfigError(f'{path}: {key}.ros__parameters', params, 'a mapping of parameter names')
        if _name_pattern(key).match(node_fqn):
            specificity = 0 if '*' in key else 1
            matches.append((specificity, flatten(params)))
    out: dict[str, Any] = {}
    for _, params in sorted(matches, key=lambda m: m[0]):  # stable: file order within a class
        out.update(params)
    return out


class _DeclaresParameters(Protocol):
    def undeclared_overrides(self) -> dict[str, Any]: ...

    def parameter_specs(self) -> Mapping[str, Any]: ...


def refuse_undeclared_parameters(node: _DeclaresParameters, program: str) -> None:
    """Refuse an override (params file, ``-p``) that names no declared parameter of ``node``,
    as rcl does without ``allow_undeclared_parameters``: one ConfigError naming the first such
    key, its value and the parameters ``program`` declares.  Call it after declaring them all."""
    unknown = node.undeclared_overrides()
    if unknown:
        name, value = sorted(unknown.items())[0]
        known = ', '.join(sorted(node.parameter_specs()))
        raise ConfigError(name, value, f'a parameter {program} declares (one of {known})')
