"""rosbags messages built like rclpy's (missing fields zero), and the offline bag's metadata keys.

Formats only: :func:`build` makes a message of rosbags' typestore with every field not given
defaulted as rclpy does (numbers 0, strings '', empty sequences, a Quaternion's ``w`` 1), numeric
sequences given as lists turned into the numpy arrays rosbags serialises; :func:`rosbags_factory`
is the message-class factory the message builder (:mod:`multistring_sim.ros.messages`) takes to
build rosbags messages.  ``custom_data`` keys of a simulator bag: :data:`SCENARIO_KEY` (the
scenario mapping as YAML, :func:`scenario_yaml`) and :data:`SOURCE_KEY`.

The offline bag writer itself is :func:`multistring_sim.ros.offline_bag.write_simulation_bag`
(it uses the node's message builder).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import yaml
from rosbags.interfaces import Nodetype

from ..errors import ConfigError
from .schemas import JAZZY, MessageTypes

SCENARIO_KEY = 'multistring_sim.scenario'
SOURCE_KEY = 'multistring_sim.source'

_NUMPY = {'float64': np.float64, 'float32': np.float32, 'int8': np.int8, 'int16': np.int16, 'int32': np.int32,
          'int64': np.int64, 'uint8': np.uint8, 'uint16': np.uint16, 'uint32': np.uint32, 'uint64': np.uint64,
          'byte': np.uint8, 'char': np.uint8, 'octet': np.uint8}


def _numeric(desc: tuple[Any, Any]) -> Any:
    """The numpy dtype of a numeric array / sequence field, else None."""
    kind, arg = desc
    if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
        inner = arg[0]
        if inner[0] == Nodetype.BASE and inner[1][0] in _NUMPY:
            return _NUMPY[inner[1][0]]
    return None


def _default(types: MessageTypes, desc: tuple[Any, Any]) -> Any:
    kind, arg = desc
    if kind == Nodetype.BASE:
        name = arg[0]
        if name == 'string':
            return ''
        if name == 'bool':
            return False
        return 0.0 if name.startswith('float') else 0
    if kind == Nodetype.NAME:
        return build(arg, types)
    dtype = _numeric(desc)
    if kind == Nodetype.ARRAY:
        inner, size = arg
        if dtype is not None:
            return np.zeros(size, dtype=dtype)
        return [_default(types, inner) for _ in range(size)]
    if kind == Nodetype.SEQUENCE:
        return np.zeros(0, dtype=dtype) if dtype is not None else []
    raise ConfigError('field descriptor', desc, 'a rosbags field descriptor')


def build(type_name: str, types: MessageTypes = JAZZY, /, **fields: Any) -> Any:
    """A rosbags message of ``type_name``; fields not given are zero ('' / False / empty), w = 1."""
    cls = types.message_class(type_name)
    _consts, defs = types.typestore.fielddefs[type_name]
    values = {}
    for name, desc in defs:
        if name in fields:
            v = fields.pop(name)
            dtype = _numeric(desc)
            values[name] = np.asarray(v, dtype=dtype) if dtype is not None and not isinstance(v, np.ndarray) else v
        elif type_name == 'geometry_msgs/msg/Quaternion' and name == 'w':
            values[name] = 1.0
        else:
            values[name] = _default(types, desc)
    if fields:
        raise ConfigError(f'fields of {type_name}', sorted(fields), 'field names of the type')
    return cls(**values)


class _RosbagsType:
    """Builds ``type_name`` like an rclpy class (keyword fields, defaults); the type's constants as attributes."""

    def __init__(self, type_name: str, types: MessageTypes) -> None:
        self._name = type_name
        self._types = types
        self._cls = types.message_class(type_name)

    def __call__(self, **fields: Any) -> Any:
        return build(self._name, self._types, **fields)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._cls, name)


def rosbags_factory(types: MessageTypes = JAZZY) -> Any:
    """``factory(type_name)`` -> an rclpy-like constructor of rosbags messages (for the message builder)."""
    cache: dict[str, _RosbagsType] = {}

    def factory(type_name: str) -> _RosbagsType:
        if type_name not in cache:
            cache[type_name] = _RosbagsType(type_name, types)
        return cache[type_name]
    return factory


def scenario_yaml(raw: Any) -> str:
    """The scenario mapping as YAML text (for ``custom_data``); support left out when not plain data."""
    data = dict(raw)
    try:
        return yaml.safe_dump(data, sort_keys=False)
    except yaml.YAMLError:
        data.pop('support', None)
        return yaml.safe_dump(data, sort_keys=False)
