"""Scenario configuration: the YAML file (or node parameters) -> a validated, frozen config.

Keys (SI units, in the names; dotted form as used by ``--set`` and the node's parameters):

``geometry.preset``            ``two_string`` | ``four_string`` | ``custom``
``geometry.alpha_deg``         two_string: characteristic angle alpha, (0, 90) deg
``geometry.drop_m``            two_string: vertical drop ell from the support line to the load, m
``geometry.height_m``          four_string: H, m
``geometry.length_front_m``    four_string: L_front, spacing of the anchors along y (lateral), m
``geometry.length_side_m``     four_string: L_side, spacing of the anchors along x (forward), m
``geometry.strings``           custom: list of ``{name, anchor_m: [x, y, z], rest_length_m}``
``mass_kg``                    load mass, kg (> 0)
``strings.model``              ``rigid`` (default) | ``elastic``
``strings.restitution``        rigid: Newton's coefficient r in [0, 1] (default 0, the thesis's)
``strings.lossless_switch``    rigid: the thesis's Sec. II.A idealisation |Va| = |Vb| (default false)
``strings.axial_stiffness_n``  elastic: EA, N (k = EA / L)
``strings.damping_ratio``      elastic: zeta, fraction of critical (default 0)
``initial.swing_angle_deg``    swing angle theta in the x-z plane, deg (default 0): the load is
                               swung towards +x (theta > 0) or -x about the trailing anchors (the
                               V's other string; the four-string rear or front pair); one string:
                               about its anchor.
``initial.swing_rate_deg_s``   d(theta)/dt, deg/s (default 0)
``initial.position_m``         explicit start position [x, y, z] (instead of the swing angle)
``initial.velocity_mps``       explicit start velocity [x, y, z]
``support.*``                  support motion, see :mod:`multistring_sim.motion.profiles`
``gravity_mps2``               g, m/s^2 (default 9.81, the thesis's value)
``integrator.rtol``, ``integrator.atol``  DOP853 tolerances (default 1e-13)
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from .errors import ConfigError
from .motion.profiles import build_support
from .physics import geometry as geo
from .physics.kinematics import STANDARD_GRAVITY_MPS2, SupportMotion
from .physics.model import ElasticStrings, RigidStrings, Scenario
from .physics.simulation import IntegratorSettings

TOP_KEYS = {'geometry', 'mass_kg', 'strings', 'initial', 'support', 'gravity_mps2', 'integrator', 'name',
            'description'}
GEOMETRY_KEYS = {
    'two_string': {'preset', 'alpha_deg', 'drop_m'},
    'four_string': {'preset', 'height_m', 'length_front_m', 'length_side_m'},
    'custom': {'preset', 'strings'},
}
STRING_KEYS = {'rigid': {'model', 'restitution', 'lossless_switch'},
               'elastic': {'model', 'axial_stiffness_n', 'damping_ratio'}}
INITIAL_KEYS = {'swing_angle_deg', 'swing_rate_deg_s', 'position_m', 'velocity_mps'}
INTEGRATOR_KEYS = {'rtol', 'atol', 'max_step_s'}

#: The embedded default scenario: the thesis's V (alpha 10 deg, drop 1 m, 1 kg) released from 18 deg.
DEFAULT_SCENARIO: dict[str, Any] = {
    'name': 'thesis_two_string_free',
    'geometry': {'preset': 'two_string', 'alpha_deg': 10.0, 'drop_m': 1.0},
    'mass_kg': 1.0,
    'strings': {'model': 'rigid', 'restitution': 0.0},
    'initial': {'swing_angle_deg': 18.0, 'swing_rate_deg_s': 0.0},
    'support': {'profile': 'fixed'},
    'gravity_mps2': STANDARD_GRAVITY_MPS2,
}


@dataclass(frozen=True)
class ScenarioConfig:
    """A validated scenario: the physics inputs and the support motion."""

    name: str
    scenario: Scenario
    motion: SupportMotion
    settings: IntegratorSettings
    raw: Mapping[str, Any]


def _number(key: str, value: object, *, positive: bool = False, low: float | None = None,
            high: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(key, value, 'a number')
    v = float(value)
    if not math.isfinite(v):
        raise ConfigError(key, value, 'a finite number')
    if positive and v <= 0.0:
        raise ConfigError(key, value, 'a number > 0')
    if (low is not None and v < low) or (high is not None and v > high):
        raise ConfigError(key, value, f'a number in [{low}, {high}]')
    return v


def _mapping(key: str, value: object) -> Mapping[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise ConfigError(key, value, 'a mapping of keys')
    return value


def _no_unknown(section: str, given: Mapping[str, Any], allowed: set[str]) -> None:
    for k in given:
        if k not in allowed:
            where = f'{section}.{k}' if section else str(k)
            raise ConfigError(where, given[k], f'a known key (one of {", ".join(sorted(allowed))})')


def _vec3(key: str, value: object) -> tuple[float, float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise ConfigError(key, value, 'a list of three numbers [x, y, z]')
    x, y, z = (_number(f'{key}[{i}]', c) for i, c in enumerate(value))
    return (x, y, z)


def _geometry(spec: Mapping[str, Any]) -> geo.Geometry:
    preset = spec.get('preset', 'two_string')
    if preset not in GEOMETRY_KEYS:
        raise ConfigError('geometry.preset', preset, 'two_string, four_string or custom')
    _no_unknown('geometry', spec, GEOMETRY_KEYS[preset])
    if preset == 'two_string':
        return geo.two_string(_number('geometry.alpha_deg', spec.get('alpha_deg', 10.0)),
                              _number('geometry.drop_m', spec.get('drop_m', 1.0)))
    if preset == 'four_string':
        return geo.four_string(_number('geometry.height_m', spec.get('height_m', 2.0)),
                               _number('geometry.length_front_m', spec.get('length_front_m', 2.0)),
                               _number('geometry.length_side_m', spec.get('length_side_m', 1.0)))
    strings = spec.get('strings')
    if not isinstance(strings, list) or not strings:
        raise ConfigError('geometry.strings', strings, 'a non-empty list of {name, anchor_m, rest_length_m}')
    names, anchors, lengths = [], [], []
    for k, s in enumerate(strings):
        s = _mapping(f'geometry.strings[{k}]', s)
        _no_unknown(f'geometry.strings[{k}]', s, {'name', 'anchor_m', 'rest_length_m'})
        name = s.get('name', f's{k + 1}')
        names.append(name)
        anchors.append(_vec3(f'geometry.strings[{k}].anchor_m', s.get('anchor_m')))
        lengths.append(_number(f'geometry.strings[{k}].rest_length_m', s.get('rest_length_m'), positive=True))
    return geo.custom(names, anchors, lengths)


def _strings(spec: Mapping[str, Any]) -> RigidStrings | ElasticStrings:
    model = spec.get('model', 'rigid')
    if model not in STRING_KEYS:
        raise ConfigError('strings.model', model, 'rigid or elastic')
    _no_unknown('strings', spec, STRING_KEYS[model])
    if model == 'rigid':
        lossless = spec.get('lossless_switch', False)
        if not isinstance(lossless, bool):
            raise ConfigError('strings.lossless_switch', lossless, 'true or false')
        return RigidStrings(_number('strings.restitution', spec.get('restitution', 0.0), low=0.0, high=1.0),
                            lossless)
    if 'axial_stiffness_n' not in spec:
        raise ConfigError('strings.axial_stiffness_n', None, 'EA in N (> 0) for elastic strings')
    return ElasticStrings(_number('strings.axial_stiffness_n', spec['axial_stiffness_n'], positive=True),
                          _number('strings.damping_ratio', spec.get('damping_ratio', 0.0), low=0.0, high=100.0))


def swing_state(geometry: geo.Geometry, theta_rad: float, rate_rps: float,
                ) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """Position and velocity of the load swung by theta in the x-z plane (see module docstring)."""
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


def scenario_from_mapping(raw: Mapping[str, Any] | None) -> ScenarioConfig:
    """Validate a scenario mapping (as loaded from YAML) and build the physics inputs."""
    raw = copy.deepcopy(dict(raw or {}))
    _no_unknown('', raw, TOP_KEYS)
    g = _number('gravity_mps2', raw.get('gravity_mps2', STANDARD_GRAVITY_MPS2), positive=True)
    geometry = _geometry(_mapping('geometry', raw.get('geometry')))
    mass = _number('mass_kg', raw.get('mass_kg', 1.0), positive=True)
    strings = _strings(_mapping('strings', raw.get('strings')))
    init = _mapping('initial', raw.get('initial'))
    _no_unknown('initial', init, INITIAL_KEYS)
    if 'position_m' in init:
        if 'swing_angle_deg' in init or 'swing_rate_deg_s' in init:
            raise ConfigError('initial.position_m', init['position_m'],
                              'either position_m/velocity_mps or swing_angle_deg/swing_rate_deg_s, not both')
        pos = _vec3('initial.position_m', init['position_m'])
        vel = _vec3('initial.velocity_mps', init.get('velocity_mps', [0.0, 0.0, 0.0]))
    else:
        if 'velocity_mps' in init:
            raise ConfigError('initial.velocity_mps', init['velocity_mps'], 'given together with initial.position_m')
        theta = math.radians(_number('initial.swing_angle_deg', init.get('swing_angle_deg', 0.0), low=-179.0,
                                     high=179.0))
        rate = math.radians(_number('initial.swing_rate_deg_s', init.get('swing_rate_deg_s', 0.0)))
        if theta == 0.0 and rate == 0.0:
            pos, vel = geometry.rest_point_m, (0.0, 0.0, 0.0)
        else:
            pos, vel = swing_state(geometry, theta, rate)
            for spec in geometry.strings:
                reach = math.dist(pos, spec.anchor_m) - spec.rest_length_m
                if reach > 1e-7 and not isinstance(strings, ElasticStrings):
                    raise ConfigError('initial.swing_angle_deg', init.get('swing_angle_deg'),
                                      f'a swing that string {spec.name} can reach (it would be stretched '
                                      f'{reach:.3g} m past its rest length)')
    integ = _mapping('integrator', raw.get('integrator'))
    _no_unknown('integrator', integ, INTEGRATOR_KEYS)
    settings = IntegratorSettings(
        rtol=_number('integrator.rtol', integ.get('rtol', 1e-13), positive=True),
        atol=_number('integrator.atol', integ.get('atol', 1e-13), positive=True),
        max_step_s=_number('integrator.max_step_s', integ.get('max_step_s', 0.05), positive=True),
    )
    scenario = Scenario(geometry=geometry, mass_kg=mass, strings=strings, initial_position_m=pos,
                        initial_velocity_mps=vel, gravity_mps2=g)
    motion = build_support(_mapping('support', raw.get('support')), g)
    name = raw.get('name', 'scenario')
    if not isinstance(name, str):
        raise ConfigError('name', name, 'a string')
    return ScenarioConfig(name=name, scenario=scenario, motion=motion, settings=settings, raw=raw)


def parse_value(text: str) -> Any:
    """A ``--set key=value`` value, read as YAML (numbers, booleans, lists)."""
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError('--set', text, f'a YAML value ({exc})') from None


def apply_overrides(raw: Mapping[str, Any], overrides: list[str]) -> dict[str, Any]:
    """Apply ``dotted.key=value`` overrides to a scenario mapping (a copy)."""
    out = copy.deepcopy(dict(raw))
    for item in overrides:
        if '=' not in item:
            raise ConfigError('--set', item, 'dotted.key=value')
        key, text = item.split('=', 1)
        parts = key.strip().split('.')
        node: dict[str, Any] = out
        for p in parts[:-1]:
            nxt = node.setdefault(p, {})
            if not isinstance(nxt, dict):
                raise ConfigError(key, item, f'a key under a mapping ({p} is not one)')
            node = nxt
        node[parts[-1]] = parse_value(text)
    return out


def load_scenario_mapping(path: str | Path) -> dict[str, Any]:
    """Read a scenario YAML file; errors name the file."""
    p = Path(path)
    try:
        text = p.read_text(encoding='utf-8')
    except OSError as exc:
        raise ConfigError('config', str(p), f'a readable YAML file ({exc.strerror})') from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError('config', str(p), f'valid YAML ({exc})') from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError('config', str(p), 'a YAML mapping of scenario keys')
    return data


def load_scenario(path: str | Path, overrides: list[str] | None = None) -> ScenarioConfig:
    return scenario_from_mapping(apply_overrides(load_scenario_mapping(path), overrides or []))


def flatten(raw: Mapping[str, Any], prefix: str = '') -> dict[str, Any]:
    """``{'geometry': {'alpha_deg': 10}}`` -> ``{'geometry.alpha_deg': 10}`` (lists kept whole)."""
    out: dict[str, Any] = {}
    for k, v in raw.items():
        key = f'{prefix}{k}'
        if isinstance(v, Mapping):
            out.update(flatten(v, key + '.'))
        else:
            out[key] = v
    return out


def unflatten(flat: Mapping[str, Any]) -> dict[str, Any]:
    """Inverse of :func:`flatten`."""
    out: dict[str, Any] = {}
    for key, v in flat.items():
        parts = key.split('.')
        node = out
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = v
    return out
