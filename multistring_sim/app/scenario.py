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
import dataclasses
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

__all__ = ['DEFAULT_SCENARIO', 'BodyLoad', 'body_load_from_mapping',
           'GEOMETRY_KEYS', 'INITIAL_KEYS', 'INTEGRATOR_KEYS', 'STRING_KEYS', 'TOP_KEYS',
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
    #: The winches as validated (the core's ``WinchSpec`` are in ``scenario.winches``).
    winches: tuple[WinchInput, ...] = ()
    #: The rigging network with free points (hook preset, custom network form); None otherwise.
    rigging: RiggingInput | None = None
    #: A rigid-body load (``load.body``): its spec, the strings' lifting points and its rest; None otherwise.
    body: BodyLoad | None = None
    #: The water at the load (``water:`` and ``load_shape:``; motion/water.py's ``NodeWater``); None: dry.
    water: Any = None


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


# -- winches and the rigging network ------------------------------------------------------------------

#: The load's point name in a network (geometry.points may not use it).
LOAD_POINT = 'load'


def _is_name(value: object) -> bool:
    return isinstance(value, str) and bool(value) and all(c.isalnum() or c == '_' for c in value)


@dataclass(frozen=True)
class WinchInput:
    """One validated winch of the scenario (the core's ``WinchSpec`` is built from it) and its profile:
    ``commands`` as ``(t_s, speed_mps or None, brake)`` in time order."""

    name: str
    initial_paid_out_m: float
    speed_limit_mps: float
    accel_limit_mps2: float
    brake_decel_mps2: float | None
    min_paid_out_m: float
    max_paid_out_m: float
    commands: tuple[tuple[float, float | None, bool], ...]


@dataclass(frozen=True)
class LinkInput:
    """One validated string of a network: its ends (point names, or ``anchor:<i>`` for an anchor given by
    position in a custom string), rest length or winch, and where it came from (for errors)."""

    name: str
    end_a: str
    end_b: str
    rest_length_m: float | None
    winch: str | None
    key: str
    attachment_m: tuple[float, float, float] = (0.0, 0.0, 0.0)  # offset on the load of end_b (hook slings)


@dataclass(frozen=True)
class RiggingInput:
    """A validated network: anchors (name -> support-frame position), free points (name -> mass kg; the
    load is :data:`LOAD_POINT` with the scenario's mass) and the strings between them."""

    anchors: Mapping[str, tuple[float, float, float]]
    masses: Mapping[str, float]
    links: tuple[LinkInput, ...]


def _winches(raw: object) -> tuple[WinchInput, ...]:
    items = schema.check_items(KEYS['winches'], [] if raw is None else raw, 'winches')
    out: list[WinchInput] = []
    seen: set[str] = set()
    for n, w in enumerate(items):
        name = w['name']
        if not _is_name(name):
            raise ConfigError(f'winches[{n}].name', name, 'a non-empty name of letters, digits or _')
        if name in seen:
            raise ConfigError(f'winches[{n}].name', name, f'winch names that are distinct ({name} is given twice)')
        seen.add(name)
        lo, hi = w['min_paid_out_m'], (math.inf if w['max_paid_out_m'] is None else w['max_paid_out_m'])
        if not hi > lo:
            raise ConfigError(f'winches[{n}].max_paid_out_m', w['max_paid_out_m'], f'a length > min_paid_out_m '
                              f'{lo:g} m')
        if not lo <= w['initial_paid_out_m'] <= hi:
            raise ConfigError(f'winches[{n}].initial_paid_out_m', w['initial_paid_out_m'], f'a length between the '
                              f'end stops min_paid_out_m {lo:g} m and max_paid_out_m {hi:g} m')
        commands = []
        last_t = -math.inf
        for c_i, c in enumerate(w['commands']):
            where = f'winches[{n}].commands[{c_i}]'
            speed, brake = c['speed_mps'], c['brake']
            if (speed is None) == (not brake):
                raise ConfigError(where, {k: v for k, v in c.items() if v is not None and v is not False},
                                  'either {t_s, speed_mps} or {t_s, brake: true}')
            if speed is not None and abs(speed) > w['speed_limit_mps']:
                raise ConfigError(f'{where}.speed_mps', speed, f'a line speed of at most the winch\'s speed_limit_mps '
                                  f'{w["speed_limit_mps"]:g} m/s in size')
            if c['t_s'] < last_t:
                raise ConfigError(f'{where}.t_s', c['t_s'], f'a time >= the previous command\'s {last_t:g} s '
                                  '(the profile in time order)')
            last_t = c['t_s']
            commands.append((c['t_s'], speed, bool(brake)))
        out.append(WinchInput(name, w['initial_paid_out_m'], w['speed_limit_mps'], w['accel_limit_mps2'],
                              w['brake_decel_mps2'], lo, hi, tuple(commands)))
    return tuple(out)


def _length_or_winch(key: str, length: float | None, winch: object, winches: Mapping[str, WinchInput],
                     length_leaf: str) -> tuple[float | None, str | None]:
    if winch is not None:
        if length is not None:
            raise ConfigError(f'{key}.{length_leaf}', length, f'either {length_leaf} or winch, not both (the '
                              'rest length of a wound string is its winch\'s paid-out length)')
        if winch not in winches:
            raise ConfigError(f'{key}.winch', winch, 'the name of a winch of winches (' + (
                ', '.join(winches) if winches else 'none is given') + ')')
        return None, str(winch)
    if length is None:
        raise ConfigError(f'{key}.{length_leaf}', None, f'a rest length in m, or winch: <name> '
                          f'({length_leaf} or winch is required)')
    return length, None


def _hook_rigging(spec: Mapping[str, Any], winches: Mapping[str, WinchInput]) -> RiggingInput:
    anchor = _vec3('geometry.fall_anchor_m', spec.get('fall_anchor_m', KEYS['geometry.fall_anchor_m'].default))
    fall_winch = _value('geometry', spec, 'fall_winch') or None
    fall_length = _value('geometry', spec, 'fall_length_m') if 'fall_length_m' in spec or not fall_winch else None
    if fall_winch is not None and fall_length is not None:
        raise ConfigError('geometry.fall_length_m', fall_length, 'either geometry.fall_length_m or '
                          'geometry.fall_winch, not both (a wound fall\'s length is its winch\'s paid-out length)')
    if fall_winch is not None and fall_winch not in winches:
        raise ConfigError('geometry.fall_winch', fall_winch, 'the name of a winch of winches (' + (
            ', '.join(winches) if winches else 'none is given') + ')')
    hook_mass = _value('geometry', spec, 'hook_mass_kg')
    slings = schema.check_items(KEYS['geometry.slings'], spec.get('slings', KEYS['geometry.slings'].default),
                                'geometry.slings')
    links = [LinkInput('fall', 'fall_anchor', 'hook', fall_length, fall_winch, 'geometry.fall_length_m')]
    for n, s in enumerate(slings):
        key = f'geometry.slings[{n}]'
        if not _is_name(s['name']):
            raise ConfigError(f'{key}.name', s['name'], 'a non-empty name of letters, digits or _')
        length, winch = _length_or_winch(key, s['length_m'], s['winch'], winches, 'length_m')
        a = s['attachment_m']
        if any(a):
            raise ConfigError(f'{key}.attachment_m', a, '[0, 0, 0]: the load is a point mass in this build, every '
                              'sling meets it at its reference point')
        links.append(LinkInput(s['name'], 'hook', LOAD_POINT, length, winch, key, (a[0], a[1], a[2])))
    _distinct_names(links, 'geometry.slings')
    return RiggingInput({'fall_anchor': anchor}, {'hook': hook_mass}, tuple(links))


def _distinct_names(links: list[LinkInput], key: str) -> None:
    seen: set[str] = set()
    for link in links:
        if link.name in seen:
            raise ConfigError(f'{link.key}.name', link.name, f'string names that are distinct within {key} and '
                              f'from the fall ({link.name} is given twice)')
        seen.add(link.name)


def _network_rigging(spec: Mapping[str, Any], winches: Mapping[str, WinchInput]) -> RiggingInput | None:
    """The custom geometry as a network when it uses the network form (points, from/to, winch), else None
    (the plain custom geometry: strings from anchors to the load, built as before)."""
    points = _value('geometry', spec, 'points')
    strings = spec.get('strings', KEYS['geometry.strings'].default)
    network_form = bool(points) or (isinstance(strings, (list, tuple)) and any(
        isinstance(s, Mapping) and ({'from', 'to', 'winch'} & set(s)) for s in strings))
    if not network_form:
        return None
    anchors: dict[str, tuple[float, float, float]] = {}
    masses: dict[str, float] = {}
    for n, p in enumerate(points):
        key = f'geometry.points[{n}]'
        name = p['name']
        if not _is_name(name) or name == LOAD_POINT:
            raise ConfigError(f'{key}.name', name, f'a non-empty name of letters, digits or _ other than '
                              f'{LOAD_POINT} (the load is the point {LOAD_POINT})')
        if name in anchors or name in masses:
            raise ConfigError(f'{key}.name', name, f'point names that are distinct ({name} is given twice)')
        if (p['anchor_m'] is None) == (p['mass_kg'] is None):
            raise ConfigError(key, {k: v for k, v in p.items() if v is not None}, 'either anchor_m (an anchor) or '
                              'mass_kg (a free point), exactly one')
        if p['anchor_m'] is not None:
            a = p['anchor_m']
            anchors[name] = (a[0], a[1], a[2])
        else:
            masses[name] = p['mass_kg']
    items = schema.check_items(KEYS['geometry.strings'], strings, 'geometry.strings')
    if not items:
        raise ConfigError('geometry.strings', strings, KEYS['geometry.strings'].allowed())
    links: list[LinkInput] = []
    known = set(anchors) | set(masses) | {LOAD_POINT}
    for n, s in enumerate(items):
        key = f'geometry.strings[{n}]'
        name = s['name']
        if not _is_name(name):
            raise ConfigError(f'{key}.name', name, 'a non-empty name of letters, digits or _')
        length, winch = _length_or_winch(key, s['rest_length_m'], s['winch'], winches, 'rest_length_m')
        if s['anchor_m'] is not None:
            if s['from'] is not None or s['to'] is not None:
                raise ConfigError(f'{key}.anchor_m', s['anchor_m'], 'either anchor_m (a string from an anchor to '
                                  'the load) or from/to, not both')
            a = s['anchor_m']
            end_a = f'{name}_anchor'
            if end_a in known:
                raise ConfigError(f'{key}.anchor_m', a, f'from/to ends: the implicit anchor name {end_a} is taken '
                                  'by a point')
            anchors[end_a] = (a[0], a[1], a[2])
            known.add(end_a)
            links.append(LinkInput(name, end_a, LOAD_POINT, length, winch, key))
            continue
        for leaf in ('from', 'to'):
            if s[leaf] is None:
                raise ConfigError(f'{key}.{leaf}', None, 'both from and to (point names of geometry.points or '
                                  f'{LOAD_POINT}), or anchor_m')
            if s[leaf] not in known:
                raise ConfigError(f'{key}.{leaf}', s[leaf], f'a point of geometry.points or {LOAD_POINT} (one of '
                                  f'{", ".join(sorted(known))})')
        if s['from'] == s['to']:
            raise ConfigError(f'{key}.to', s['to'], f'a point other than its from end {s["from"]}')
        if s['from'] in anchors and s['to'] in anchors:
            raise ConfigError(f'{key}.to', s['to'], f'a free point or {LOAD_POINT}: a string between two anchors '
                              f'({s["from"]} and {s["to"]}) holds nothing')
        links.append(LinkInput(name, s['from'], s['to'], length, winch, key))
    _distinct_names(links, 'geometry.strings')
    _check_connected(anchors, masses, links)
    return RiggingInput(anchors, masses, tuple(links))


def _check_connected(anchors: Mapping[str, Any], masses: Mapping[str, float], links: tuple[LinkInput, ...] | list[
        LinkInput]) -> None:
    """Every free point and the load hang from an anchor through strings (no floating part)."""
    adjacent: dict[str, set[str]] = {}
    for link in links:
        adjacent.setdefault(link.end_a, set()).add(link.end_b)
        adjacent.setdefault(link.end_b, set()).add(link.end_a)
    reached = set(anchors)
    todo = list(anchors)
    while todo:
        for nxt in adjacent.get(todo.pop(), ()):
            if nxt not in reached:
                reached.add(nxt)
                todo.append(nxt)
    for name in [LOAD_POINT, *masses]:
        if name not in reached:
            key = 'geometry.strings' if name == LOAD_POINT else 'geometry.points'
            raise ConfigError(key, name, f'a network in which every free point and the load hang from an anchor '
                              f'through strings ({name} does not)')


def _check_winch_use(winches: tuple[WinchInput, ...], geometry: geo.Geometry | None, rig: RiggingInput | None,
                     ) -> None:
    """Every winch has a string wound on it (a winch may wind several: its line tension is their sum)."""
    used = {s.winch for s in geometry.strings if getattr(s, 'winch', None)} if geometry is not None else set()
    if rig is not None:
        used |= {link.winch for link in rig.links if link.winch}
    for n, w in enumerate(winches):
        if w.name not in used:
            raise ConfigError(f'winches[{n}].name', w.name, 'a winch a string is wound on (name it with winch: '
                              f'{w.name} on a string, or geometry.fall_winch)')


def _geometry(spec: Mapping[str, Any], winches: Mapping[str, WinchInput] | None = None, mass_kg: float = 1.0,
              ) -> tuple[geo.Geometry, RiggingInput | None]:
    """The geometry and, for a network with free points (the hook preset, the custom network form),
    its validated rigging (None for a plain suspension of anchors and the load)."""
    from ..physics import geometry as geo
    winches = winches or {}
    preset = _value('geometry', spec, 'preset')
    _no_unknown('geometry', spec, GEOMETRY_KEYS[preset], repr(preset))
    if preset == 'two_string':
        return geo.two_string(_value('geometry', spec, 'alpha_deg'), _value('geometry', spec, 'drop_m')), None
    if preset == 'four_string':
        return geo.four_string(_value('geometry', spec, 'height_m'), _value('geometry', spec, 'length_front_m'),
                               _value('geometry', spec, 'length_side_m')), None
    if preset == 'hook':
        rig = _hook_rigging(spec, winches)
        _check_winch_use(tuple(winches.values()), None, rig)
        return _network_geometry(rig, winches, mass_kg), rig
    net = _network_rigging(spec, winches)
    if net is None:
        return _plain_custom(spec), None
    if not net.masses:  # anchors to the load only: a plain custom geometry, some strings wound on winches
        names: list[str] = []
        anchors: list[tuple[float, float, float]] = []
        lengths: list[float] = []
        wound: dict[str, str] = {}
        for link in net.links:
            anchor = link.end_a if link.end_b == LOAD_POINT else link.end_b
            names.append(link.name)
            anchors.append(net.anchors[anchor])
            lengths.append(_link_length(link, winches))
            if link.winch is not None:
                wound[link.name] = link.winch
        g = geo.custom(names, anchors, lengths)
        return (g.with_winches(wound) if wound else g), None
    _check_winch_use(tuple(winches.values()), None, net)
    return _network_geometry(net, winches, mass_kg), net


def _link_length(link: LinkInput, winches: Mapping[str, WinchInput]) -> float:
    """A string's rest length at the start: its own, or its winch's initial paid-out length."""
    if link.winch is not None:
        return winches[link.winch].initial_paid_out_m
    assert link.rest_length_m is not None  # _length_or_winch gives one of the two
    return link.rest_length_m


def _network_geometry(rig: RiggingInput, winches: Mapping[str, WinchInput], mass_kg: float) -> geo.Geometry:
    """The core's rigging network (``physics.geometry.network``) with its rest configuration."""
    from ..physics import geometry as geo
    from ..physics.statics import network_rest_positions
    if not hasattr(geo, 'network'):
        raise ConfigError('geometry.preset', 'hook' if 'hook' in rig.masses else 'custom',
                          'a geometry without free points (this build of the core has no rigging network)')
    free = [LOAD_POINT, *rig.masses]
    anchors = list(rig.anchors)
    index = {**{p: i for i, p in enumerate(free)}, **{a: -1 - i for i, a in enumerate(anchors)}}
    lengths = [_link_length(link, winches) for link in rig.links]
    positions = network_rest_positions([rig.anchors[a] for a in anchors], [mass_kg, *rig.masses.values()],
                                       [(index[link.end_a], index[link.end_b]) for link in rig.links], lengths)
    g: geo.Geometry = _network_from(rig, winches, positions, geo)
    return g


def _network_from(rig: RiggingInput, winches: Mapping[str, WinchInput], positions: Any, geo: Any) -> Any:
    from ..physics.statics import network_fall
    points = [geo.PointSpec(name, mass, positions[i + 1]) for i, (name, mass) in enumerate(rig.masses.items())]
    strings = []
    for link in rig.links:
        a, b = link.end_a, link.end_b
        if b in rig.anchors or (a == LOAD_POINT and b in rig.masses):
            a, b = b, a  # the upper end first: an anchor, else a free point; the load last
        length = _link_length(link, winches)
        if a in rig.anchors:
            strings.append(geo.StringSpec(link.name, rig.anchors[a], length, link.winch, None, b))
        else:
            strings.append(geo.StringSpec(link.name, (0.0, 0.0, 0.0), length, link.winch, a, b))
    g: geo.Geometry = geo.network(points, strings, positions[0])
    if 'hook' in rig.masses and rig.anchors.keys() == {'fall_anchor'}:
        g = dataclasses.replace(g, preset='hook')
    fall = network_fall(g)
    for link in rig.links:
        if link.winch is not None and (fall is None or g.strings[fall].name != link.name):
            raise ConfigError(f'{link.key}.winch' if link.name != 'fall' else 'geometry.fall_winch', link.winch,
                              'a winch on the network\'s fall only (its one string from an anchor: the whole rig '
                              'hangs from it and moves with its payout)')
    return g


def _plain_custom(spec: Mapping[str, Any]) -> geo.Geometry:
    from ..physics import geometry as geo
    strings = _value('geometry', spec, 'strings')
    names, anchors, lengths = [], [], []
    length_key = KEYS['geometry.rest_lengths_m']
    for i, s in enumerate(strings):
        s = _mapping(f'geometry.strings[{i}]', s)
        _no_unknown(f'geometry.strings[{i}]', s, {'name', 'anchor_m', 'rest_length_m', 'lifting_point'})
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


def _initial(init: Mapping[str, Any], geometry: geo.Geometry, elastic: bool, rig: RiggingInput | None = None,
             ) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    _no_unknown('initial', init, INITIAL_KEYS)
    if rig is not None:
        for leaf in ('swing_angle_deg', 'swing_rate_deg_s'):
            if init.get(leaf, 0.0) != 0.0:
                raise ConfigError(f'initial.{leaf}', init[leaf], '0 for a rigging network with free points (it '
                                  'starts at rest; give initial.position_m / velocity_mps for the load)')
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


def _check_string_rate(strings: ElasticStrings, geometry: geo.Geometry, mass_kg: float,
                       rig: RiggingInput | None = None, winches: Mapping[str, WinchInput] | None = None) -> None:
    """Refuse elastic strings faster than the integrator is asked to follow.

    All strings taut in parallel give the stiffest spring, k = sum EA / L_i, with w = sqrt(k / m)
    (at most :data:`~multistring_sim.app.schema.MAX_STRING_W_RAD_S`); overdamped (zeta > 1), the
    fast mode decays at w (zeta + sqrt(zeta^2 - 1)) (at most ``MAX_STRING_RATE_PER_S``).
    """
    ea, zeta = strings.axial_stiffness_n, strings.damping_ratio
    w = math.sqrt(sum(ea / s.rest_length_m for s in geometry.strings) / mass_kg)
    here = f'w = sqrt(sum EA / L / m) = {w:.3g} rad/s with mass_kg {mass_kg:g}'
    if rig is not None:  # per free point: the strings ending on it, in parallel, on its own mass
        for point, m in [(LOAD_POINT, mass_kg), *rig.masses.items()]:
            k = sum(ea / _link_length(link, winches or {}) for link in rig.links if point in (link.end_a, link.end_b))
            w_p = math.sqrt(k / m)
            if w_p > w:
                w, here = w_p, f'w = sqrt(sum EA / L / m) = {w_p:.3g} rad/s at {point} of {m:g} kg'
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
    winch_inputs = _winches(raw.get('winches'))
    by_name = {w.name: w for w in winch_inputs}
    raw_geometry = _mapping('geometry', raw.get('geometry'))
    mass = _value('', raw, 'mass_kg')
    geometry, rig = _geometry(raw_geometry, by_name, mass)
    _check_winch_use(winch_inputs, geometry, rig)
    strings = _strings(_mapping('strings', raw.get('strings')))
    if rig is None and _mapping('load', raw.get('load')).get('body') is None:  # a body: its rest is solved below
        _check_string_angles(geometry, raw_geometry)
    body = _body_load(raw, raw_geometry, geometry, mass, strings, g)
    init = _mapping('initial', raw.get('initial'))
    if body is not None:
        for leaf in ('swing_angle_deg', 'swing_rate_deg_s'):
            if init.get(leaf, 0.0) != 0.0:
                raise ConfigError(f'initial.{leaf}', init[leaf], '0 for a body load (it starts at its rest pose; '
                                  'give initial.position_m / velocity_mps for its CoG)')
        geometry = body.geometry
    pos, vel = _initial(init, geometry, isinstance(strings, ElasticStrings), rig)
    integ = _mapping('integrator', raw.get('integrator'))
    _no_unknown('integrator', integ, INTEGRATOR_KEYS)
    settings = IntegratorSettings(rtol=_value('integrator', integ, 'rtol'), atol=_value('integrator', integ, 'atol'),
                                  max_step_s=_value('integrator', integ, 'max_step_s'),
                                  guard_interval_s=_value('integrator', integ, 'guard_interval_s'),
                                  stepper=_value('integrator', integ, 'stepper'))
    if isinstance(strings, ElasticStrings):
        _check_string_rate(strings, geometry, mass, rig, by_name)
    specs, commands = _winch_objects(winch_inputs)
    scenario = Scenario(geometry=geometry, mass_kg=mass, strings=strings, initial_position_m=pos,
                        initial_velocity_mps=vel, gravity_mps2=g, winches=specs, winch_commands=commands)
    if body is not None:
        scenario = _scenario_with_body(scenario, body, init)
    else:
        for leaf in ('attitude_rpy_deg', 'angular_velocity_rps'):
            if leaf in init:
                raise ConfigError(f'initial.{leaf}', init[leaf], 'no attitude or angular velocity for a point load '
                                  '(they need load.body)')
    motion = build_support(_mapping('support', raw.get('support')), g)
    name = _value('', raw, 'name')
    _value('', raw, 'description')
    return ScenarioConfig(name=name, scenario=scenario, motion=motion, settings=settings, raw=raw,
                          winches=winch_inputs, rigging=rig, body=body, water=_water(raw, motion, g))


def _winch_objects(winches: tuple[WinchInput, ...]) -> tuple[tuple[Any, ...], tuple[tuple[str, Any], ...]]:
    """The core's ``WinchSpec`` per winch and its offline commands ``(winch name, WinchCommand)``."""
    if not winches:
        return (), ()
    from ..physics.winch import WinchCommand, WinchSpec
    specs = tuple(WinchSpec(w.name, w.initial_paid_out_m, w.speed_limit_mps, w.accel_limit_mps2, w.brake_decel_mps2,
                            w.min_paid_out_m, w.max_paid_out_m) for w in winches)
    commands = tuple((w.name, WinchCommand(t, speed, brake)) for w in winches for t, speed, brake in w.commands)
    return specs, commands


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


# -- a rigid-body load ------------------------------------------------------------------------------

@dataclass(frozen=True)
class BodyLoad:
    """A validated body load: ``spec`` (``physics.body.BodySpec``), the lifting point each string to the
    load ends on (``lifting_points``: string name -> lifting point name), the geometry with its free
    points and the load's rest point (the CoG) at the body's rest, and that rest (``statics.BodyRest``)."""

    spec: Any
    lifting_points: Mapping[str, str]
    geometry: Any
    rest: Any


def _body_spec(raw_body: object, mass_kg: float) -> Any:
    """The ``load.body`` mapping as a ``BodySpec`` (its mass ``mass_kg``)."""
    from ..physics import body as rigid
    spec = _mapping('load.body', raw_body)
    shape = _value('load.body', spec, 'shape')
    allowed = {leaf_of(k.name) for k in schema.scenario_keys() if k.name.startswith('load.body.')
               and (k.when is None or shape in k.when[1])}
    _no_unknown('load.body', spec, allowed, repr(shape))
    items = schema.check_items(KEYS['load.body.lifting_points'], spec.get('lifting_points', []),
                               'load.body.lifting_points')
    points: list[Any] = []
    for n, item in enumerate(items):
        if not _is_name(item['name']) or item['name'] in {p.name for p in points}:
            raise ConfigError(f'load.body.lifting_points[{n}].name', item['name'], 'a name of letters, digits or _ '
                              'that no other lifting point has')
        points.append(rigid.LiftingPoint(item['name'], tuple(item['position_m'])))
    if shape == 'box':
        preset = rigid.box(_value('load.body', spec, 'length_m'), _value('load.body', spec, 'width_m'),
                           _value('load.body', spec, 'height_m'), mass_kg, points)
    else:
        preset = rigid.cylinder(_value('load.body', spec, 'radius_m'), _value('load.body', spec, 'length_m'),
                                _value('load.body', spec, 'axis'), mass_kg, points)
    inertia = _value('load.body', spec, 'inertia_kgm2') if 'inertia_kgm2' in spec else None
    cog = _vec3('load.body.cog_m', spec.get('cog_m', [0.0, 0.0, 0.0]))
    return rigid.BodySpec(mass_kg, preset.inertia_kgm2 if inertia is None else inertia, cog, tuple(points),
                          preset.shape)


def _named_points(raw_geometry: Mapping[str, Any]) -> dict[str, tuple[str, object]]:
    """{string name: (the key that named it, lifting point given)} from the raw geometry mapping."""
    preset = raw_geometry.get('preset', KEYS['geometry.preset'].default)
    if preset in ('two_string', 'four_string'):
        given = raw_geometry.get('lifting_points')
        if given is None:
            return {}
        names = _value('geometry', raw_geometry, 'lifting_points')
        return {f's{i + 1}': (f'geometry.lifting_points[{i}]', lp) for i, lp in enumerate(names)}
    leaf = 'slings' if preset == 'hook' else 'strings'
    out = {}
    for i, item in enumerate(raw_geometry.get(leaf) or []):
        if isinstance(item, Mapping) and item.get('lifting_point') is not None:
            out[str(item.get('name', f's{i + 1}'))] = (f'geometry.{leaf}[{i}].lifting_point', item['lifting_point'])
    return out


def _lifting_points(raw_geometry: Mapping[str, Any], geometry: Any, body: Any) -> dict[str, str]:
    """The lifting point of each string ending on the load, checked against the body's points."""
    named = _named_points(raw_geometry)
    on_load = [s.name for s in geometry.strings if getattr(s, 'to_point', 'load') == LOAD_POINT]
    if body is None:
        for key, lp in named.values():
            raise ConfigError(key, lp, 'no lifting point: the load is a point mass (give load.body for a body)')
        return {}
    out: dict[str, str] = {}
    for name, (key, lp) in named.items():
        if name not in on_load:
            raise ConfigError(key, lp, f'a lifting point only on a string to the load ({name} ends elsewhere)')
        if lp not in body.names:
            raise ConfigError(key, lp, 'one of the body\'s lifting points (' + (', '.join(body.names) or 'none') + ')')
        out[name] = str(lp)
    missing = [n for n in on_load if n not in out]
    if missing:
        preset = geometry.preset
        key = 'geometry.lifting_points' if preset in ('two_string', 'four_string') else \
            f'geometry.{"slings" if preset == "hook" else "strings"}'
        raise ConfigError(key, missing, 'a lifting_point (one of ' + (', '.join(body.names) or 'none') + ') for every '
                          'string to a body load')
    return out


def _body_load(raw: Mapping[str, Any], raw_geometry: Mapping[str, Any], geometry: Any, mass_kg: float,
               strings: Any, g: float) -> BodyLoad | None:
    """The ``load:`` section (a rigid body, or nothing: the point load) with its rest under level gravity."""
    load = _mapping('load', raw.get('load'))
    _no_unknown('load', load, {'body'})
    body = _body_spec(load['body'], mass_kg) if load.get('body') is not None else None
    points = _lifting_points(raw_geometry, geometry, body)
    if body is None:
        return None
    from ..physics.statics import body_rest_of
    rest = body_rest_of(body, geometry, points, strings, g)
    geometry = dataclasses.replace(geometry, rest_point_m=rest.position_m, points=tuple(
        dataclasses.replace(p, rest_position_m=rest.points_m[p.name]) for p in geometry.points))
    return BodyLoad(body, points, geometry, rest)


def body_load_from_mapping(raw: Mapping[str, Any]) -> BodyLoad | None:
    """The body load of a scenario mapping (its spec, lifting points and rest from the statics), validated as
    :func:`scenario_from_mapping` does, without building the core's scenario (statics and design tools)."""
    if not isinstance(raw, Mapping):
        raise ConfigError('scenario', raw, 'a mapping of scenario keys')
    check_depth('scenario', raw)
    raw = copy.deepcopy(dict(raw))
    _no_unknown('', raw, TOP_KEYS)
    winches = {w.name: w for w in _winches(raw.get('winches'))}
    raw_geometry = _mapping('geometry', raw.get('geometry'))
    mass = _value('', raw, 'mass_kg')
    geometry, _ = _geometry(raw_geometry, winches, mass)
    strings = _strings(_mapping('strings', raw.get('strings')))
    return _body_load(raw, raw_geometry, geometry, mass, strings, _value('', raw, 'gravity_mps2'))


def _scenario_with_body(scenario: Any, body: BodyLoad, init: Mapping[str, Any]) -> Any:
    """The core's Scenario of a body load: the body, the strings on their lifting points, the rest CoG and
    attitude as the initial state unless given (``initial.position_m``, ``initial.attitude_rpy_deg``,
    ``initial.angular_velocity_rps``)."""
    strings = tuple(dataclasses.replace(s, lifting_point=body.lifting_points.get(s.name))
                    for s in body.geometry.strings)
    geometry = dataclasses.replace(body.geometry, strings=strings)
    q = tuple(float(c) for c in body.rest.orientation_wxyz)
    if 'attitude_rpy_deg' in init:
        from scipy.spatial.transform import Rotation
        rpy = _vec3('initial.attitude_rpy_deg', init['attitude_rpy_deg'])
        KEYS['initial.attitude_rpy_deg'].check(list(rpy))
        x, y, z, w = Rotation.from_euler('xyz', rpy, degrees=True).as_quat()
        q = (float(w), float(x), float(y), float(z))
    spin = _vec3('initial.angular_velocity_rps', init.get('angular_velocity_rps', [0.0, 0.0, 0.0]))
    KEYS['initial.angular_velocity_rps'].check(list(spin))
    return dataclasses.replace(scenario, geometry=geometry, body=body.spec, initial_orientation_wxyz=q,
                               initial_angular_velocity_rps=spin)


def _water(raw: Mapping[str, Any], motion: Any, g: float) -> Any:
    """motion/water.py's NodeWater of ``water:`` and ``load_shape:`` (None when neither is given)."""
    if raw.get('water') is None and raw.get('load_shape') is None:
        return None
    if raw.get('load_shape') is None:
        raise ConfigError('load_shape', None, 'a load shape for the water (load_shape.kind: '
                          + ', '.join(schema.LOAD_SHAPES) + ')')
    for section in ('water', 'load_shape'):  # the schema's checks first (names, ranges); then the builders'
        given = _mapping(section, raw.get(section))
        _no_unknown(section, given, _section_keys(section))
        for leaf, value in given.items():
            if value is not None:
                KEYS[f'{section}.{leaf}'].check(value)
    from ..motion import water
    build = getattr(water, 'node_water_from_spec', None)
    if build is None:
        raise ConfigError('water', raw.get('water'), 'a build with the water at the load (motion/water.py\'s '
                          'node_water_from_spec)')
    return build(support=_mapping('support', raw.get('support')), water=raw.get('water'),
                 load_shape=raw.get('load_shape'), motion=motion, gravity_mps2=g)
