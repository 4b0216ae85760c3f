"""Scenario configuration: a YAML file (or ``--set`` overrides, or node parameters) -> a validated,
frozen :class:`ScenarioConfig` (physics inputs and support motion).

Every key, its default, unit and range is declared once in :mod:`multistring_sim.app.schema`;
this module reads a mapping against it and builds the physics objects.  Any bad input raises one
:class:`~multistring_sim.errors.ConfigError` naming the key, the value and what is allowed.
The physics and motion modules (numpy, scipy) are imported only when a scenario is built, so the
schema and the readers stay light.
"""

from __future__ import annotations

import copy
import math
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import ConfigError
from . import schema
from .schema import KEYS, REQUIRED, check_depth, flatten, load_yaml, one_line, read_yaml_file, unflatten

if TYPE_CHECKING:  # pragma: no cover
    from ..physics import geometry as geo
    from ..physics.kinematics import SupportMotion
    from ..physics.model import ElasticStrings, RigidStrings, Scenario
    from ..physics.simulation import IntegratorSettings

__all__ = ['DEFAULT_SCENARIO', 'GEOMETRY_KEYS', 'INITIAL_KEYS', 'INTEGRATOR_KEYS', 'STRING_KEYS', 'TOP_KEYS',
           'ScenarioConfig', 'apply_overrides', 'flatten', 'load_scenario', 'load_scenario_mapping',
           'parse_value', 'scenario_from_mapping', 'swing_state', 'unflatten']


def _section_keys(section: str, selector: str | None = None, value: str | None = None) -> set[str]:
    out = set()
    for k in schema.scenario_keys():
        head, _, leaf = k.name.rpartition('.')
        if head == section and (selector is None or k.when is None or (k.when[0] == selector
                                                                       and value in k.when[1])):
            out.add(leaf)
    return out


TOP_KEYS = {k.name.split('.')[0] for k in schema.scenario_keys()}
GEOMETRY_KEYS = {p: _section_keys('geometry', 'geometry.preset', p) for p in KEYS['geometry.preset'].choices}
STRING_KEYS = {m: _section_keys('strings', 'strings.model', m) for m in KEYS['strings.model'].choices}
INITIAL_KEYS = _section_keys('initial')
INTEGRATOR_KEYS = _section_keys('integrator')

#: The embedded default scenario: the thesis's V (alpha 10 deg, drop 1 m, 1 kg) released from 18 deg.
DEFAULT_SCENARIO: dict[str, Any] = {
    'name': 'thesis_two_string_free',
    'geometry': {'preset': 'two_string', 'alpha_deg': 10.0, 'drop_m': 1.0},
    'mass_kg': 1.0,
    'strings': {'model': 'rigid', 'restitution': 0.0},
    'initial': {'swing_angle_deg': 18.0, 'swing_rate_deg_s': 0.0},
    'support': {'profile': 'fixed'},
    'gravity_mps2': KEYS['gravity_mps2'].default,
}


@dataclass(frozen=True)
class ScenarioConfig:
    """A validated scenario: the physics inputs and the support motion."""

    name: str
    scenario: Scenario
    motion: SupportMotion
    settings: IntegratorSettings
    raw: Mapping[str, Any]


def _mapping(key: str, value: object) -> Mapping[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise ConfigError(key, value, 'a mapping of keys')
    return value


def _value(section: str, spec: Mapping[str, Any], leaf: str) -> Any:
    """The checked value of ``section.leaf`` from ``spec``, or its schema default."""
    name = f'{section}.{leaf}' if section else leaf
    k = KEYS[name]
    if leaf not in spec:
        if k.default is REQUIRED:
            raise ConfigError(name, None, k.allowed())
        return copy.deepcopy(k.default)
    return k.check(spec[leaf])


def _no_unknown(section: str, given: Mapping[Any, Any], allowed: set[str], context: str = '') -> None:
    for k in given:
        if k not in allowed:
            label = k if isinstance(k, str) and k.strip() else repr(k)
            where = f'{section}.{label}' if section else label
            other = KEYS.get(where)
            if other is not None and other.scenario and other.when is not None:
                sel, vals = other.when
                raise ConfigError(where, given[k], f'a key of {section} for {sel} {context} (one of '
                                  f'{", ".join(sorted(allowed))}); {leaf_of(where)} belongs to '
                                  f'{sel} {" or ".join(vals)}')
            raise ConfigError(where, given[k], f'a known key (one of {", ".join(sorted(map(str, allowed)))})')


def leaf_of(name: str) -> str:
    return name.rpartition('.')[2]


def _vec3(name: str, value: object, schema_key: str | None = None) -> tuple[float, float, float]:
    """[x, y, z] checked against the schema key ``schema_key`` (default ``name``); errors name ``name``."""
    k = KEYS[schema_key or name]
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise ConfigError(name, value, 'a list of three numbers [x, y, z]')
    unit = f' {k.unit}' if k.unit else ''
    out = []
    for i, c in enumerate(value):
        try:
            out.append(k.check([c] if k.kind == 'numbers' else [c, 0.0, 0.0])[0])
        except ConfigError:
            raise ConfigError(f'{name}[{i}]', c, f'a finite number in {k.range_text()}{unit}') from None
    return (out[0], out[1], out[2])


def _geometry(spec: Mapping[str, Any]) -> geo.Geometry:
    from ..physics import geometry as geo
    preset = _value('geometry', spec, 'preset')
    _no_unknown('geometry', spec, GEOMETRY_KEYS[preset], repr(preset))
    if preset == 'two_string':
        return geo.two_string(_value('geometry', spec, 'alpha_deg'), _value('geometry', spec, 'drop_m'))
    if preset == 'four_string':
        return geo.four_string(_value('geometry', spec, 'height_m'), _value('geometry', spec, 'length_front_m'),
                               _value('geometry', spec, 'length_side_m'))
    strings = _value('geometry', spec, 'strings')
    names, anchors, lengths = [], [], []
    length_key = KEYS['geometry.rest_lengths_m']
    for i, s in enumerate(strings):
        s = _mapping(f'geometry.strings[{i}]', s)
        _no_unknown(f'geometry.strings[{i}]', s, {'name', 'anchor_m', 'rest_length_m'})
        name = s.get('name', f's{i + 1}')
        if not isinstance(name, str) or not name:
            raise ConfigError(f'geometry.strings[{i}].name', name, 'a non-empty string')
        names.append(name)
        anchors.append(_vec3(f'geometry.strings[{i}].anchor_m', s.get('anchor_m'), 'geometry.anchors_m'))
        rl = s.get('rest_length_m')
        try:
            lengths.append(length_key.check([rl])[0])
        except ConfigError:
            raise ConfigError(f'geometry.strings[{i}].rest_length_m', rl, f'a finite number in '
                              f'{length_key.range_text()} m; {length_key.why}') from None
    if len(set(names)) != len(names):
        raise ConfigError('geometry.strings', names, 'strings with distinct names')
    return geo.custom(names, anchors, lengths)


def _strings(spec: Mapping[str, Any]) -> RigidStrings | ElasticStrings:
    from ..physics.model import ElasticStrings, RigidStrings
    model = _value('strings', spec, 'model')
    _no_unknown('strings', spec, STRING_KEYS[model], repr(model))
    if model == 'rigid':
        return RigidStrings(_value('strings', spec, 'restitution'), _value('strings', spec, 'lossless_switch'))
    return ElasticStrings(_value('strings', spec, 'axial_stiffness_n'), _value('strings', spec, 'damping_ratio'))


def swing_state(geometry: geo.Geometry, theta_rad: float, rate_rps: float,
                ) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """Position and velocity of the load swung by theta in the x-z plane about the trailing anchors
    (the V's other string; the four-string rear or front pair; one string: about its anchor)."""
    if geometry.preset == 'custom' and len(geometry.strings) != 1:
        raise ConfigError('initial.swing_angle_deg', math.degrees(theta_rad),
                          'only for two_string, four_string or a one-string custom geometry '
                          '(give initial.position_m and initial.velocity_mps otherwise)')
    rest = geometry.rest_point_m
    direction = theta_rad if theta_rad != 0.0 else rate_rps
    if geometry.preset == 'custom':
        pivot = geometry.strings[0].anchor_m
    else:
        xs = [s.anchor_m[0] for s in geometry.strings]
        px = min(xs) if direction >= 0.0 else max(xs)  # trailing anchors
        pivot = (px, 0.0, 0.0)
    # Pseudo-string in the x-z plane from the pivot line to the rest point.
    dx, dz = rest[0] - pivot[0], rest[2] - pivot[2]
    radius = math.hypot(dx, dz)
    phi0 = math.atan2(dx, -dz)  # angle of the pseudo-string from the downward vertical
    phi = phi0 + theta_rad
    pos = (pivot[0] + radius * math.sin(phi), rest[1], pivot[2] - radius * math.cos(phi))
    vel = (radius * rate_rps * math.cos(phi), 0.0, radius * rate_rps * math.sin(phi))
    if abs(phi) >= math.pi:
        raise ConfigError('initial.swing_angle_deg', math.degrees(theta_rad), 'a swing that keeps the load '
                          'below its pivot line by less than half a turn')
    return pos, vel


def _initial(init: Mapping[str, Any], geometry: geo.Geometry, elastic: bool,
             ) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    _no_unknown('initial', init, INITIAL_KEYS)
    if 'position_m' in init:
        if 'swing_angle_deg' in init or 'swing_rate_deg_s' in init:
            raise ConfigError('initial.position_m', init['position_m'],
                              'either position_m/velocity_mps or swing_angle_deg/swing_rate_deg_s, not both')
        return (_vec3('initial.position_m', init['position_m']),
                _vec3('initial.velocity_mps', init.get('velocity_mps', [0.0, 0.0, 0.0])))
    if 'velocity_mps' in init:
        raise ConfigError('initial.velocity_mps', init['velocity_mps'], 'given together with initial.position_m')
    theta = math.radians(_value('initial', init, 'swing_angle_deg'))
    rate = math.radians(_value('initial', init, 'swing_rate_deg_s'))
    if theta == 0.0 and rate == 0.0:
        return geometry.rest_point_m, (0.0, 0.0, 0.0)
    pos, vel = swing_state(geometry, theta, rate)
    for spec in geometry.strings:
        reach = math.dist(pos, spec.anchor_m) - spec.rest_length_m
        if reach > 1e-7 and not elastic:
            raise ConfigError('initial.swing_angle_deg', init.get('swing_angle_deg'),
                              f'a swing that string {spec.name} can reach (it would be stretched '
                              f'{reach:.3g} m past its rest length)')
    return pos, vel


#: Largest angle from the vertical of a string taut at rest, deg: closer to horizontal the statics
#: are too ill-conditioned for the core (the V's alpha range ends there too).
MAX_STRING_ANGLE_DEG = 89.0


def _check_string_angles(geometry: geo.Geometry, raw_geometry: Mapping[str, Any]) -> None:
    """Refuse a geometry with a string taut at rest within 1 deg of horizontal (all presets)."""
    rest = geometry.rest_point_m
    for s in geometry.strings:
        dist = math.dist(rest, s.anchor_m)
        if dist < s.rest_length_m * (1.0 - 1e-9):
            continue  # slack at rest
        angle = math.degrees(math.acos(max(-1.0, min(1.0, (s.anchor_m[2] - rest[2]) / dist))))
        if angle > MAX_STRING_ANGLE_DEG + 1e-9:
            key = {'two_string': 'geometry.alpha_deg', 'four_string': 'geometry.height_m'}.get(
                geometry.preset, 'geometry.strings')
            value = raw_geometry.get(key.rpartition('.')[2], KEYS[key].default)
            raise ConfigError(key, value, f'a geometry whose strings, taut at rest, hang at most '
                              f'{MAX_STRING_ANGLE_DEG:g} deg from the vertical (string {s.name} is at {angle:.6g} '
                              'deg: within 1 deg of horizontal the statics are too ill-conditioned)')


def _check_string_rate(strings: ElasticStrings, geometry: geo.Geometry, mass_kg: float) -> None:
    """Refuse elastic strings faster than the integrator is asked to follow.

    All strings taut in parallel give the stiffest spring, k = sum EA / L_i, with w = sqrt(k / m)
    (at most :data:`~multistring_sim.app.schema.MAX_STRING_W_RAD_S`); overdamped (zeta > 1), the
    fast mode decays at w (zeta + sqrt(zeta^2 - 1)) (at most ``MAX_STRING_RATE_PER_S``).
    """
    ea, zeta = strings.axial_stiffness_n, strings.damping_ratio
    w = math.sqrt(sum(ea / s.rest_length_m for s in geometry.strings) / mass_kg)
    here = f'w = sqrt(sum EA / L / m) = {w:.3g} rad/s with mass_kg {mass_kg:g}'
    if w > schema.MAX_STRING_W_RAD_S:
        raise ConfigError('strings.axial_stiffness_n', ea, f'strings whose natural frequency is at most '
                          f'{schema.MAX_STRING_W_RAD_S:g} rad/s (here {here}); a stiffer string is the rigid '
                          'model (strings.model rigid)')
    rate = w * (zeta + math.sqrt(zeta * zeta - 1.0)) if zeta > 1.0 else w
    if rate > schema.MAX_STRING_RATE_PER_S:
        raise ConfigError('strings.damping_ratio', zeta, f'a damping whose fast decay rate w (zeta + sqrt(zeta^2 - 1)) '
                          f'is at most {schema.MAX_STRING_RATE_PER_S:g} 1/s (here {rate:.3g} 1/s, {here})')


def scenario_from_mapping(raw: Mapping[str, Any] | None) -> ScenarioConfig:
    """Validate a scenario mapping (as loaded from YAML) and build the physics inputs."""
    from ..motion.profiles import build_support
    from ..physics.model import ElasticStrings, Scenario
    from ..physics.simulation import IntegratorSettings
    if raw is not None and not isinstance(raw, Mapping):
        raise ConfigError('scenario', raw, 'a mapping of scenario keys')
    check_depth('scenario', raw)
    raw = copy.deepcopy(dict(raw or {}))
    _no_unknown('', raw, TOP_KEYS)
    g = _value('', raw, 'gravity_mps2')
    geometry = _geometry(_mapping('geometry', raw.get('geometry')))
    _check_string_angles(geometry, _mapping('geometry', raw.get('geometry')))
    mass = _value('', raw, 'mass_kg')
    strings = _strings(_mapping('strings', raw.get('strings')))
    pos, vel = _initial(_mapping('initial', raw.get('initial')), geometry, isinstance(strings, ElasticStrings))
    integ = _mapping('integrator', raw.get('integrator'))
    _no_unknown('integrator', integ, INTEGRATOR_KEYS)
    settings = IntegratorSettings(rtol=_value('integrator', integ, 'rtol'), atol=_value('integrator', integ, 'atol'),
                                  max_step_s=_value('integrator', integ, 'max_step_s'),
                                  stepper=_value('integrator', integ, 'stepper'))
    if isinstance(strings, ElasticStrings):
        _check_string_rate(strings, geometry, mass)
    scenario = Scenario(geometry=geometry, mass_kg=mass, strings=strings, initial_position_m=pos,
                        initial_velocity_mps=vel, gravity_mps2=g)
    motion = build_support(_mapping('support', raw.get('support')), g)
    name = _value('', raw, 'name')
    _value('', raw, 'description')
    return ScenarioConfig(name=name, scenario=scenario, motion=motion, settings=settings, raw=raw)


def parse_value(text: str) -> Any:
    """A ``--set key=value`` value, read as YAML (numbers such as ``1e5``, booleans, lists)."""
    return load_yaml(text, '--set', text)


def _note_to_stderr(text: str) -> None:
    print(f'note: {text}', file=sys.stderr)


#: Keys whose value selects which other keys of their section apply.
SELECTORS = ('geometry.preset', 'strings.model')


def apply_overrides(raw: Mapping[str, Any], overrides: list[str],
                    note: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Apply ``dotted.key=value`` overrides to a scenario mapping (a copy).

    Switching ``strings.model`` or ``geometry.preset`` drops the keys of the previous model or
    preset that no override set (e.g. a rigid ``restitution`` once the model is ``elastic``), each
    with a ``note`` (printed to stderr when no callback is given).
    """
    check_depth('config', raw)
    out = copy.deepcopy(dict(raw))
    set_keys: list[str] = []
    for item in overrides:
        if not isinstance(item, str) or '=' not in item:
            raise ConfigError('--set', item, 'dotted.key=value')
        name, text = item.split('=', 1)
        name = name.strip()
        parts = name.split('.')
        if not all(parts):
            raise ConfigError('--set', item, 'dotted.key=value with a key such as geometry.alpha_deg')
        node: dict[str, Any] = out
        for p in parts[:-1]:
            nxt = node.setdefault(p, {})
            if not isinstance(nxt, dict):
                raise ConfigError(name, one_line(text), f'a key under a mapping ({p} is not one)')
            node = nxt
        node[parts[-1]] = load_yaml(text, name, text)
        set_keys.append(name)
    for sel in SELECTORS:
        if sel not in set_keys:
            continue
        section, _, leaf = sel.partition('.')
        body = out.get(section)
        value = body.get(leaf) if isinstance(body, dict) else None
        if not isinstance(value, str) or value not in KEYS[sel].choices:
            continue  # the validation refuses it by name
        for other in schema.other_model_keys(section, sel, value):
            o_leaf = leaf_of(other)
            if isinstance(body, dict) and o_leaf in body and other not in set_keys:
                dropped = body.pop(o_leaf)
                (note or _note_to_stderr)(f'--set {sel}={value}: dropped {other} = {dropped!r} '
                                          f'(a key of {sel} {" or ".join(KEYS[other].when[1])})'  # type: ignore[index]
                                          )
    return out


def load_scenario_mapping(path: str | Path) -> dict[str, Any]:
    """Read a scenario YAML file; errors name the file.  An empty file is refused."""
    data = read_yaml_file(str(path), 'config')
    if data is None:
        raise ConfigError('config', str(path), "a YAML mapping of scenario keys (the file is empty; 'default' "
                          'is the embedded default scenario)')
    if not isinstance(data, dict):
        raise ConfigError('config', str(path), 'a YAML mapping of scenario keys')
    for k in data:
        if not isinstance(k, str):
            raise ConfigError(f'{path}: {k!r}', data[k], 'scenario keys that are strings')
    return data


def load_scenario(path: str | Path, overrides: list[str] | None = None) -> ScenarioConfig:
    return scenario_from_mapping(apply_overrides(load_scenario_mapping(path), overrides or []))
