"""The scenario schema: every key a scenario YAML, ``--set`` and the simulator node's parameters
take, declared once (type, default, unit, range or choices, one-line description).

From it come the YAML / ``--set`` value checks (:mod:`multistring_sim.app.scenario`), the node's
``ParameterSpec`` (:mod:`multistring_sim.ros.simulator_node`), ``simulator --help``,
``multistring-sim simulate --help``'s key list and the README's configuration tables
(``python -m multistring_sim.app.schema`` prints them).  One default per key everywhere; a key
without a sensible default (EA of an elastic string) is :data:`REQUIRED` everywhere.

This module imports neither numpy nor scipy (the ROS command-line parser uses it), and it holds
the YAML reader every scenario file, ``--set`` value and params file goes through
(:func:`load_yaml`): numbers such as ``1e5`` and ``1.0e6`` are numbers (YAML 1.2; PyYAML's YAML
1.1 resolver reads them as strings), nesting is bounded, and any failure is one
:class:`~multistring_sim.errors.ConfigError` line.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import yaml

from ..errors import ConfigError

INF = math.inf


class _Required:
    """The default of a key that must be given (no sensible default exists)."""

    def __repr__(self) -> str:
        return 'required'


#: The default of a key that has none: it must be given wherever the key applies.
REQUIRED: Any = _Required()
#: The default of an optional key whose absence means something (e.g. no explicit start state).
ABSENT: Any = None

#: Deepest nesting of mappings / lists accepted in any YAML input (a scenario needs 4).
MAX_DEPTH = 32
#: Most characters of YAML text read from one file or value (a scenario is ~1 kB).
MAX_YAML_CHARS = 1_000_000

#: Support profiles of :mod:`multistring_sim.motion.profiles` (a test holds them equal).
SUPPORT_PROFILES = ('fixed', 'constant', 'ramp', 'sine', 'sudden_stop', 'regular_wave', 'irregular_sea')

KINDS = ('number', 'bool', 'string', 'choice', 'vec3', 'strings', 'names', 'numbers', 'list', 'rows')


@dataclass(frozen=True)
class Key:
    """One key: dotted name, kind, default, unit, limits, one-line description, where it applies.

    ``kind``: ``number`` (a finite float in the range), ``bool``, ``string``, ``choice`` (one of
    ``choices``), ``vec3`` ([x, y, z] finite numbers), ``strings`` (a custom geometry's list of
    ``{name, anchor_m, rest_length_m}``), ``names`` / ``numbers`` (the node's flat arrays), ``list``
    (a list of mappings whose keys are the Keys in ``items``, leaf names: ``winches``, ``geometry.slings``;
    :func:`check_items` checks each item, errors name ``winches[1].speed_limit_mps``), ``rows`` (a list of
    ``row_length`` finite numbers in the range each: a 3 x 3 inertia tensor, a table's rows).
    ``when`` is ``(dotted key, values)``: the key belongs to the scenario only when that key has
    one of those values (a two_string key under a four_string preset is refused by name).
    ``scenario``: a key of a scenario YAML; ``node``: a parameter of the simulator node.
    """

    name: str
    kind: str
    default: Any
    unit: str
    description: str
    low: float = -INF
    high: float = INF
    low_open: bool = False
    high_open: bool = False
    choices: tuple[str, ...] = ()
    when: tuple[str, tuple[str, ...]] | None = None
    scenario: bool = True
    node: bool = True
    live: bool = False
    why: str = ''
    items: tuple[Key, ...] = ()
    #: ``list``: whether an empty list is allowed.
    empty_ok: bool = True
    #: ``rows``: the numbers in each row (and ``rows`` of them when > 0).
    row_length: int = 0
    rows: int = 0

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ConfigError(f'schema {self.name}', self.kind, ', '.join(KINDS))
        if (self.kind == 'list' and not self.items) or (self.items and self.kind not in ('list', 'strings')):
            raise ConfigError(f'schema {self.name}', self.items, 'item keys for a list key (and a strings key) only')

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    @property
    def has_range(self) -> bool:
        return self.kind in ('number', 'numbers', 'vec3')

    def range_text(self) -> str:
        lb = '(' if self.low_open or math.isinf(self.low) else '['
        rb = ')' if self.high_open or math.isinf(self.high) else ']'
        return f'{lb}{self.low:g}, {self.high:g}{rb}'

    def allowed(self) -> str:
        """What is allowed, in words (the ``expected ...`` of a refusal)."""
        unit = f' {self.unit}' if self.unit else ''
        if self.kind == 'number':
            text = f'a finite number in {self.range_text()}{unit}'
        elif self.kind == 'bool':
            text = 'true or false'
        elif self.kind == 'string':
            text = 'a string'
        elif self.kind == 'choice':
            text = 'one of ' + ', '.join(self.choices)
        elif self.kind == 'vec3':
            text = f'a list of three finite numbers [x, y, z]{unit}'
        elif self.kind == 'strings':
            text = 'a non-empty list of {name, anchor_m: [x, y, z], rest_length_m}'
        elif self.kind == 'names':
            text = 'a list of string names'
        elif self.kind == 'list':
            text = ('a list' if self.empty_ok else 'a non-empty list') + ' of {' + ', '.join(
                i.name for i in self.items) + '}'
        elif self.kind == 'rows':
            text = (f'{self.rows} rows' if self.rows else 'a list of rows') + f' of {self.row_length} finite ' \
                f'numbers in {self.range_text()}{unit}'
        else:
            text = f'a list of finite numbers in {self.range_text()}{unit}'
        if self.required:
            text += ' (required'
            text += f' when {self.when[0]} is {" or ".join(self.when[1])})' if self.when else ')'
        if self.why:
            text += f'; {self.why}'
        return text

    def check(self, value: object) -> Any:
        """The value (numbers as float), or one ConfigError naming key, value and what is allowed."""
        bad = ConfigError(self.name, value, self.allowed())
        if self.kind == 'number':
            return self._number(value, bad)
        if self.kind == 'bool':
            if not isinstance(value, bool):
                raise bad
            return value
        if self.kind == 'string':
            if not isinstance(value, str):
                raise bad
            return value
        if self.kind == 'choice':
            if not isinstance(value, str) or value not in self.choices:
                raise bad
            return value
        if self.kind == 'vec3':
            if not isinstance(value, (list, tuple)) or len(value) != 3:
                raise bad
            unit = f' {self.unit}' if self.unit else ''
            allowed = f'a finite number in {self.range_text()}{unit}'
            return [self._number(c, ConfigError(f'{self.name}[{i}]', c, allowed)) for i, c in enumerate(value)]
        if self.kind == 'names':
            if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) for v in value):
                raise bad
            return list(value)
        if self.kind == 'numbers':
            if not isinstance(value, (list, tuple)):
                raise bad
            return [self._number(c, bad) for c in value]
        if self.kind == 'list':
            return check_items(self, value, self.name)
        if self.kind == 'rows':
            return self._rows(value, bad)
        # 'strings': the items are checked where the geometry is built (keys per item)
        if not isinstance(value, (list, tuple)) or not value:
            raise bad
        return list(value)

    def _rows(self, value: object, bad: ConfigError) -> list[list[float]]:
        if not isinstance(value, (list, tuple)) or (self.rows and len(value) != self.rows):
            raise bad
        out = []
        for i, row in enumerate(value):
            if not isinstance(row, (list, tuple)) or len(row) != self.row_length:
                raise ConfigError(f'{self.name}[{i}]', row, f'a row of {self.row_length} finite numbers')
            out.append([self._number(c, ConfigError(f'{self.name}[{i}][{j}]', c, f'a finite number in '
                                                    f'{self.range_text()}')) for j, c in enumerate(row)])
        return out

    def _number(self, value: object, bad: ConfigError) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise bad
        try:
            v = float(value)
        except OverflowError:  # an int beyond the doubles
            raise bad from None
        if not math.isfinite(v):
            raise bad
        too_low = v <= self.low if self.low_open else v < self.low
        too_high = v >= self.high if self.high_open else v > self.high
        if too_low or too_high:
            raise bad
        return v

    def applies(self, values: Mapping[str, Any]) -> bool:
        """Whether the key belongs to a scenario whose selector keys have ``values``."""
        if self.when is None:
            return True
        sel, options = self.when
        return values.get(sel) in options


def check_items(k: Key, value: object, label: str) -> list[dict[str, Any]]:
    """The items of the ``list`` key ``k`` (named ``label`` in errors), each a dict of every item key:
    checked values, defaults filled in, :data:`ABSENT` ones None.  An item key that is not given and
    is :data:`REQUIRED` is refused (``label[i].key``), so is an unknown one."""
    if not isinstance(value, (list, tuple)) or (not value and not k.empty_ok):
        raise ConfigError(label, value, k.allowed())
    out = []
    known = {i.name: i for i in k.items}
    for n, item in enumerate(value):
        where = f'{label}[{n}]'
        if not isinstance(item, Mapping):
            raise ConfigError(where, item, 'a mapping of {' + ', '.join(known) + '}')
        for leaf in item:
            if leaf not in known:
                raise ConfigError(f'{where}.{leaf}' if isinstance(leaf, str) else f'{where}.{leaf!r}', item[leaf],
                                  f'a key of {k.name} items (one of {", ".join(known)})')
        checked: dict[str, Any] = {}
        for leaf, ik in known.items():
            if leaf not in item or (item[leaf] is None and ik.default is ABSENT):
                if ik.default is REQUIRED:
                    raise ConfigError(f'{where}.{leaf}', None, ik.allowed())
                checked[leaf] = None if ik.default is ABSENT else _copy(ik.default)
                continue
            try:
                checked[leaf] = ik.check(item[leaf]) if ik.kind != 'list' else check_items(
                    ik, item[leaf], f'{where}.{leaf}')
            except ConfigError as exc:
                if exc.key == ik.name:  # the item key's own refusal: name it in place
                    raise ConfigError(f'{where}.{leaf}', exc.value, exc.allowed) from None
                if exc.key.startswith(ik.name + '['):  # a vec3 component
                    raise ConfigError(f'{where}.{exc.key}', exc.value, exc.allowed) from None
                raise
        out.append(checked)
    return out


def _copy(v: Any) -> Any:
    return [_copy(x) for x in v] if isinstance(v, list) else dict(v) if isinstance(v, dict) else v


def _n(name: str, default: Any, unit: str, description: str, low: float = -INF, high: float = INF,
       **kw: Any) -> Key:
    return Key(name, 'number', default, unit, description, low, high, **kw)


_POS = {'low': 0.0, 'low_open': True}
#: Lengths and coordinates, m: 1 mm to 10 km.
_LENGTH = (1e-3, 1e4)
_LENGTH_WHY = '1 mm to 10 km'
#: Highest natural frequency sqrt(sum EA / L / m) of elastic strings the integrator is asked to follow,
#: rad/s (a period of 0.63 ms; DOP853 takes ~10 steps a period).  Stiffer: the rigid model is the limit.
MAX_STRING_W_RAD_S = 1.0e4
#: Fastest decay rate w (zeta + sqrt(zeta^2 - 1)) of overdamped elastic strings, 1/s (the explicit
#: integrator's steps must resolve it).
MAX_STRING_RATE_PER_S = 1.0e5
_TWO = ('geometry.preset', ('two_string',))
_FOUR = ('geometry.preset', ('four_string',))
_CUSTOM = ('geometry.preset', ('custom',))
_HOOK = ('geometry.preset', ('hook',))
_RIGID = ('strings.model', ('rigid',))
_ELASTIC = ('strings.model', ('elastic',))

#: One string from the support origin, 1 m long: the custom geometry's default (a plain pendulum).
DEFAULT_CUSTOM_STRINGS: tuple[dict[str, Any], ...] = (
    {'name': 's1', 'anchor_m': [0.0, 0.0, 0.0], 'rest_length_m': 1.0},)

#: The hook preset's default slings: four 1.5 m slings from the hook to the (point) load.
DEFAULT_SLINGS: tuple[dict[str, Any], ...] = tuple({'name': f's{i}', 'length_m': 1.5} for i in range(1, 5))

#: Fastest line speed a winch may be given, m/s (a fast crane hoist runs at ~2 m/s).
MAX_WINCH_SPEED_MPS = 100.0
#: Largest winch acceleration or brake deceleration, m/s^2 (10 g).
MAX_WINCH_ACCEL_MPS2 = 100.0
#: Latest time of a winch command in a scenario's profile, s (simulate's longest --duration).
MAX_COMMAND_TIME_S = 1.0e6

_NAME_WHY = 'letters, digits or _'


def _item(name: str, kind: str, default: Any, unit: str, description: str, low: float = -INF,
          high: float = INF, **kw: Any) -> Key:
    return Key(name, kind, default, unit, description, low, high, node=False, **kw)


WINCH_COMMAND_ITEMS: tuple[Key, ...] = (
    _item('t_s', 'number', REQUIRED, 's', 'From this time on (non-decreasing along the profile).', 0.0,
          MAX_COMMAND_TIME_S),
    _item('speed_mps', 'number', ABSENT, 'm/s', 'Commanded line speed, payout positive (reached at the '
          'acceleration limit); at most speed_limit_mps in size.', -MAX_WINCH_SPEED_MPS, MAX_WINCH_SPEED_MPS),
    _item('brake', 'bool', False, '', 'true: brake (stop at brake_decel_mps2, or at once); instead of speed_mps.'),
)

WINCH_ITEMS: tuple[Key, ...] = (
    _item('name', 'string', REQUIRED, '', f'Winch name ({_NAME_WHY}); strings name it with winch: <name>.'),
    _item('initial_paid_out_m', 'number', REQUIRED, 'm', "Paid-out length at t = 0 (the wound string's rest "
          'length).', 1e-3, 1e4, why='1 mm to 10 km'),
    _item('speed_limit_mps', 'number', 1.0, 'm/s', 'Largest line speed either way.', 0.0, MAX_WINCH_SPEED_MPS,
          low_open=True),
    _item('accel_limit_mps2', 'number', 1.0, 'm/s^2', 'Largest line acceleration of a speed change.', 0.0,
          MAX_WINCH_ACCEL_MPS2, low_open=True),
    _item('brake_decel_mps2', 'number', ABSENT, 'm/s^2', 'Deceleration of a brake (not given: the drum stops '
          'at once).', 0.0, MAX_WINCH_ACCEL_MPS2, low_open=True),
    _item('min_paid_out_m', 'number', 0.1, 'm', 'End stop: the drum stops at once where the paid-out length '
          'comes down to it (winch_limit).', 1e-3, 1e4, why='1 mm to 10 km'),
    _item('max_paid_out_m', 'number', ABSENT, 'm', 'End stop at the other end (not given: none).', 1e-3, 1e4,
          why='1 mm to 10 km'),
    Key('commands', 'list', [], '', 'Offline command profile: {t_s, speed_mps} or {t_s, brake: true} (the '
        'node takes commands from its winch topic instead).', node=False, items=WINCH_COMMAND_ITEMS),
)

SLING_ITEMS: tuple[Key, ...] = (
    _item('name', 'string', REQUIRED, '', f'Sling name ({_NAME_WHY}).'),
    _item('attachment_m', 'vec3', [0.0, 0.0, 0.0], 'm', "Sling point on the load from its reference point; the "
          'load is a point mass (every sling meets it there): [0, 0, 0] only.', -1e4, 1e4),
    _item('length_m', 'number', ABSENT, 'm', 'Rest length hook to sling point (or winch).', 1e-3, 1e4,
          why='1 mm to 10 km'),
    _item('winch', 'string', ABSENT, '', 'The winch the sling is wound on (instead of length_m).'),
    _item('lifting_point', 'string', ABSENT, '', 'A body load (load.body): the lifting point the sling ends on.'),
)

POINT_ITEMS: tuple[Key, ...] = (
    _item('name', 'string', REQUIRED, '', f'Point name ({_NAME_WHY}; `load` is the load).'),
    _item('anchor_m', 'vec3', ABSENT, 'm', 'An anchor: its position in the support frame.', -1e4, 1e4),
    _item('mass_kg', 'number', ABSENT, 'kg', 'A free point (hook, latch, spreader corner): its mass.', 0.0,
          1e9, low_open=True),
)

CUSTOM_STRING_ITEMS: tuple[Key, ...] = (
    _item('name', 'string', REQUIRED, '', f'String name ({_NAME_WHY}).'),
    _item('anchor_m', 'vec3', ABSENT, 'm', 'From an anchor here (support frame) to the load (instead of from/to).',
          -1e4, 1e4),
    _item('from', 'string', ABSENT, '', 'Network form: one end, a point of geometry.points or load.'),
    _item('to', 'string', ABSENT, '', 'Network form: the other end.'),
    _item('rest_length_m', 'number', ABSENT, 'm', 'Rest length (or winch).', 1e-3, 1e4, why='1 mm to 10 km'),
    _item('winch', 'string', ABSENT, '', 'The winch the string is wound on (its rest length is the paid-out '
          'length; instead of rest_length_m).'),
    _item('lifting_point', 'string', ABSENT, '', 'A body load (load.body): the lifting point a string to the load '
          'ends on.'),
)

LIFTING_POINT_ITEMS: tuple[Key, ...] = (
    _item('name', 'string', REQUIRED, '', f'Lifting point name ({_NAME_WHY}); strings name it with lifting_point.'),
    _item('position_m', 'vec3', REQUIRED, 'm', 'Its position in the body frame (from the shape\'s centre: x forward '
          '(bow), y to port, z up).', -1e4, 1e4),
)

_BOX = ('load.body.shape', ('box',))
_CYL = ('load.body.shape', ('cylinder',))
_BOX_CYL = ('load.body.shape', ('box', 'cylinder'))
#: The hydrodynamic shapes of physics/hydro.py (motion/water.py's load_shape parser).
LOAD_SHAPES = ('box', 'vertical_cylinder', 'sphere')

#: Every scenario key, in the order the README and the help list them.
SCENARIO_KEYS: tuple[Key, ...] = (
    Key('name', 'string', 'scenario', '', 'Scenario name (reports, bags).', node=False),
    Key('description', 'string', '', '', 'Free text.', node=False),
    Key('geometry.preset', 'choice', 'two_string', '', 'Suspension geometry (rigging network).',
        choices=('two_string', 'four_string', 'custom', 'hook')),
    _n('geometry.alpha_deg', 10.0, 'deg', 'two_string: characteristic angle alpha of the V (thesis Fig. 4).',
       0.0, 89.0, low_open=True, when=_TWO,
       why='at 0 the two strings coincide; above 89 they are within 1 deg of horizontal (tension '
           'm g / (2 cos alpha) > 28.6 m g) and the core no longer resolves the V at rest'),
    _n('geometry.drop_m', 1.0, 'm', 'two_string: vertical drop from the support line to the load '
       '(string length drop / cos alpha).', *_LENGTH, when=_TWO, why=_LENGTH_WHY),
    _n('geometry.height_m', 2.0, 'm', 'four_string: height H of the anchors above the load.', *_LENGTH,
       when=_FOUR, why=_LENGTH_WHY),
    _n('geometry.length_front_m', 2.0, 'm', 'four_string: anchor spacing L_front along y (lateral).', *_LENGTH,
       when=_FOUR, why=_LENGTH_WHY),
    _n('geometry.length_side_m', 1.0, 'm', 'four_string: anchor spacing L_side along x (forward).', *_LENGTH,
       when=_FOUR, why=_LENGTH_WHY),
    Key('geometry.strings', 'strings', [dict(s) for s in DEFAULT_CUSTOM_STRINGS], 'm',
        'custom: list of {name, anchor_m: [x, y, z] (support frame), rest_length_m}; network form '
        '{name, from, to, rest_length_m or winch} between the points of geometry.points and load.', when=_CUSTOM,
        node=False, items=CUSTOM_STRING_ITEMS),
    Key('geometry.points', 'list', [], '', 'custom (network form): named anchors {name, anchor_m} and free '
        'points {name, mass_kg} the strings join.', when=_CUSTOM, node=False, items=POINT_ITEMS),
    Key('geometry.string_names', 'names', [s['name'] for s in DEFAULT_CUSTOM_STRINGS], '',
        'custom (node form of geometry.strings): string names.', when=_CUSTOM, scenario=False),
    Key('geometry.anchors_m', 'numbers', [c for s in DEFAULT_CUSTOM_STRINGS for c in s['anchor_m']], 'm',
        'custom (node form): anchors, x y z per string, support frame.', -_LENGTH[1], _LENGTH[1], when=_CUSTOM,
        scenario=False),
    Key('geometry.rest_lengths_m', 'numbers', [s['rest_length_m'] for s in DEFAULT_CUSTOM_STRINGS], 'm',
        'custom (node form): rest length per string.', *_LENGTH, when=_CUSTOM, scenario=False, why=_LENGTH_WHY),
    Key('geometry.fall_anchor_m', 'vec3', [0.0, 0.0, 0.0], 'm', 'hook: top of the fall (davit head, sheave) '
        'in the support frame.', -_LENGTH[1], _LENGTH[1], when=_HOOK),
    _n('geometry.fall_length_m', 2.0, 'm', 'hook: rest length of the fall, anchor to hook (or geometry.fall_winch).',
       *_LENGTH, when=_HOOK, why=_LENGTH_WHY),
    Key('geometry.fall_winch', 'string', '', '', "hook: the winch the fall is wound on ('' = none; then its "
        'initial_paid_out_m is the fall length).', when=_HOOK),
    _n('geometry.hook_mass_kg', 10.0, 'kg', 'hook: mass of the hook (a free point).', 0.0, 1e9, low_open=True,
       when=_HOOK),
    Key('geometry.slings', 'list', [dict(s) for s in DEFAULT_SLINGS], 'm', 'hook: slings from the hook to '
        'points on the load.', when=_HOOK, node=False, items=SLING_ITEMS, empty_ok=False),
    _n('mass_kg', 1.0, 'kg', 'Load mass (a body load\'s too).', **_POS),
    Key('geometry.lifting_points', 'names', ABSENT, '', 'two_string, four_string with a body load: the lifting '
        'point each string (s1, s2, ...) ends on, in string order.', when=('geometry.preset', ('two_string',
                                                                                               'four_string')),
        node=False),
    Key('load.body.shape', 'choice', REQUIRED, '', 'A rigid-body load (instead of a point): box or cylinder, '
        'centred on the body frame (x forward, y to port, z up); its mass is mass_kg.', choices=('box', 'cylinder'),
        node=False),
    _n('load.body.length_m', REQUIRED, 'm', 'box: length along x; cylinder: length along its axis.', *_LENGTH,
       when=_BOX_CYL, node=False, why=_LENGTH_WHY),
    _n('load.body.width_m', REQUIRED, 'm', 'box: width along y (beam).', *_LENGTH, when=_BOX, node=False,
       why=_LENGTH_WHY),
    _n('load.body.height_m', REQUIRED, 'm', 'box: height along z.', *_LENGTH, when=_BOX, node=False, why=_LENGTH_WHY),
    _n('load.body.radius_m', REQUIRED, 'm', 'cylinder: radius.', *_LENGTH, when=_CYL, node=False, why=_LENGTH_WHY),
    Key('load.body.axis', 'choice', 'x', '', 'cylinder: the body axis it lies along.', choices=('x', 'y', 'z'),
        when=_CYL, node=False),
    Key('load.body.cog_m', 'vec3', [0.0, 0.0, 0.0], 'm', 'Centre of gravity in the body frame.', -1e4, 1e4,
        node=False),
    Key('load.body.inertia_kgm2', 'rows', ABSENT, 'kg m^2', 'Inertia tensor about the CoG, body axes, 3 rows of 3 '
        '(not given: the uniform shape\'s about its centre, taken about the CoG).', -1e12, 1e12, node=False,
        row_length=3, rows=3, why='symmetric positive definite, principal moments obeying I1 + I2 >= I3'),
    Key('load.body.lifting_points', 'list', [], 'm', 'Lifting points {name, position_m} (body frame) that strings '
        'name with lifting_point.', node=False, items=LIFTING_POINT_ITEMS, empty_ok=False),
    _n('water.depth_m', ABSENT, 'm', 'Water depth (not given: deep water).', 0.0, 1e5, low_open=True, node=False),
    _n('water.mrp_above_swl_m', 0.0, 'm', 'Height of the vessel\'s motion reference point (a fixed support: the '
       'support origin) above still water.', -1e4, 1e4, node=False),
    Key('water.stretching', 'choice', 'wheeler', '', 'Kinematics above the still-water level: wheeler stretching '
        'or none (linear, extrapolated).', choices=('wheeler', 'none'), node=False),
    Key('load_shape.kind', 'choice', REQUIRED, '', 'The load\'s shape for the water (physics/hydro.py; needed with '
        'water).', choices=LOAD_SHAPES, node=False),
    _n('load_shape.length_m', ABSENT, 'm', 'box: length.', *_LENGTH, node=False, why=_LENGTH_WHY),
    _n('load_shape.width_m', ABSENT, 'm', 'box: width.', *_LENGTH, node=False, why=_LENGTH_WHY),
    _n('load_shape.radius_m', ABSENT, 'm', 'vertical_cylinder, sphere: radius.', *_LENGTH, node=False,
       why=_LENGTH_WHY),
    _n('load_shape.height_m', ABSENT, 'm', 'box, vertical_cylinder: height.', *_LENGTH, node=False, why=_LENGTH_WHY),
    _n('load_shape.bottom_below_ref_m', ABSENT, 'm', 'The bottom below the load\'s reference point (not given: '
       'half the height).', -1e4, 1e4, node=False),
    _n('load_shape.added_mass_kg', ABSENT, 'kg', 'Heave added mass fully submerged (not given: the shape\'s '
       'default, physics/hydro.py).', 0.0, 1e12, node=False),
    _n('load_shape.lateral_added_mass_kg', ABSENT, 'kg', 'Horizontal added mass fully submerged (not given: the '
       'shape\'s default).', 0.0, 1e12, node=False),
    _n('load_shape.cd_vertical', ABSENT, '', 'Vertical drag coefficient (not given: the shape\'s default).', 0.0,
       100.0, node=False),
    _n('load_shape.cd_horizontal', ABSENT, '', 'Horizontal drag coefficient (not given: the shape\'s default).',
       0.0, 100.0, node=False),
    Key('load_shape.law', 'choice', ABSENT, '', 'Added mass against submergence: volume, karman_sphere or table '
        '(not given: the shape\'s default).', choices=('volume', 'karman_sphere', 'table'), node=False),
    Key('load_shape.added_mass_table', 'rows', ABSENT, 'm, kg', 'law table: rows [h_m, A33_kg] of the added mass '
        'against the submerged depth.', 0.0, 1e12, node=False, row_length=2),
    Key('load_shape.slam_on_exit', 'bool', True, '', 'The slamming term also while leaving the water.', node=False),
    _n('load_shape.density_kgpm3', 1025.0, 'kg/m^3', 'Water density.', 0.0, 1e5, low_open=True, node=False),
    Key('strings.model', 'choice', 'rigid', '', 'String model: rigid (impacts) or elastic (spring-damper).',
        choices=('rigid', 'elastic')),
    _n('strings.restitution', 0.0, '', "rigid: Newton's coefficient of restitution r of an impact.", 0.0, 1.0,
       when=_RIGID),
    Key('strings.lossless_switch', 'bool', False, '', 'rigid: the thesis Sec. II.A idealisation |Va| = |Vb|.',
        when=_RIGID),
    _n('strings.axial_stiffness_n', REQUIRED, 'N', 'elastic: axial stiffness EA (k = EA / L).', 0.0, 1e12,
       low_open=True, when=_ELASTIC,
       why=f'and a natural frequency sqrt(sum EA / L / m) of at most {MAX_STRING_W_RAD_S:g} rad/s (stiffer: the '
           'rigid model is the limit)'),
    _n('strings.damping_ratio', 0.0, '', 'elastic: damping ratio zeta, fraction of critical.', 0.0, 100.0,
       when=_ELASTIC, why=f'above 1, the decay rate w (zeta + sqrt(zeta^2 - 1)) at most {MAX_STRING_RATE_PER_S:g} 1/s'),
    Key('winches', 'list', [], '', 'Winches strings are wound on (a string names one with winch: <name>).',
        node=False, items=WINCH_ITEMS),
    _n('initial.swing_angle_deg', 0.0, 'deg', 'Initial swing theta in the x-z plane about the trailing anchors '
       '(one string: about its anchor).', -179.0, 179.0),
    _n('initial.swing_rate_deg_s', 0.0, 'deg/s', 'Initial d(theta)/dt.', -3600.0, 3600.0, why='10 turns/s'),
    Key('initial.position_m', 'vec3', ABSENT, 'm', 'Explicit start position (instead of the swing angle).',
        -_LENGTH[1], _LENGTH[1]),
    Key('initial.velocity_mps', 'vec3', [0.0, 0.0, 0.0], 'm/s', 'Explicit start velocity (with position_m).',
        -1e3, 1e3),
    Key('initial.attitude_rpy_deg', 'vec3', ABSENT, 'deg', 'A body load (load.body): its start attitude, roll, '
        'pitch, yaw from level (REP-103 fixed axes; instead of its rest attitude; with position_m for its CoG).',
        -180.0, 180.0, node=False),
    Key('initial.angular_velocity_rps', 'vec3', [0.0, 0.0, 0.0], 'rad/s', 'A body load (load.body): its start '
        'angular velocity relative to the support frame, support axes.', -100.0, 100.0, node=False,
        why='16 turns/s'),
    Key('support.profile', 'choice', 'fixed', '', 'Support motion (its keys: multistring_sim/motion/profiles.py; '
        'the node takes it from its input topics).', choices=SUPPORT_PROFILES, node=False),
    _n('gravity_mps2', 9.81, 'm/s^2', "Gravity g (the thesis's value).", 0.1, 100.0,
       why='a small moon to 10 g'),
    _n('integrator.rtol', 1e-13, '', 'DOP853 relative tolerance.', 1e-14, 1e-3,
       why='below 1e-14 round-off dominates'),
    _n('integrator.atol', 1e-13, '', 'DOP853 absolute tolerance.', 0.0, 1e-3, low_open=True),
    _n('integrator.max_step_s', 0.05, 's', 'Largest integrator step (below it the tolerance chooses).', 1e-6, 10.0),
    _n('integrator.guard_interval_s', ABSENT, 's', 'Guards (slack, catch, water) and tension maxima are resolved at '
       'least this finely without the step being capped: on each longer step they are also taken on its DOP853 '
       'dense output at inner points this far apart (the scipy stepper caps its step here instead); a crossing is '
       'seen if it lasts longer, located to round-off. Not given: max_step_s alone resolves them (the node: '
       '1 / physics_rate_hz, or this when finer).', 1e-6, 10.0, node=False),
    Key('integrator.stepper', 'choice', 'auto', '', 'Smooth segments on the compiled kernel (numba) or on '
        "scipy's DOP853: auto (the kernel where numba compiles and the support motion has a compiled form), "
        'kernel (always; plain Python without numba), scipy.', choices=('auto', 'kernel', 'scipy')),
)

#: The simulator node's own parameters (not scenario keys).
NODE_KEYS: tuple[Key, ...] = (
    _n('physics_rate_hz', 1000.0, 'Hz', 'Guards and tension maxima resolved at least every 1 / physics_rate_hz '
       "(the integrator's guard_interval_s; events are exact); the step is the tolerance's, at most "
       'integrator.max_step_s.', 1.0, 1.0e6, scenario=False),
    _n('publish_rate_hz', 100.0, 'Hz', 'Output rate (node clock); at most physics_rate_hz.', 0.1, 10000.0,
       scenario=False),
    _n('markers_rate_hz', 10.0, 'Hz', 'Rate of the markers (RViz / Foxglove); at most publish_rate_hz.',
       0.0, 10000.0, low_open=True, scenario=False),
    Key('frame_id', 'string', 'support', '', 'Support frame: outputs are expressed in it, inputs must be.',
        scenario=False),
    Key('input_frame_id', 'string', '', '', "Expected header.frame_id of the inputs ('' = frame_id).",
        scenario=False),
    Key('input', 'choice', 'accel', '', 'Which input drives the support: support/accel or support/imu; '
        'scenario: none, the node drives it from its scenario_file\'s own support motion (support:) on the node '
        'clock from its first tick, publishes it (support/odom, support/mru) and takes water: (the same sea).',
        choices=('accel', 'imu', 'scenario'), scenario=False),
    _n('margin_warn', 0.1, '', 'WARN below this stability margin (DNV slack-sling: 10 % of static).', 0.0, 1.0,
       scenario=False, live=True),
    _n('swl_n', 1.0e5, 'N', 'Safe working load of each string: ERROR above it.', scenario=False, live=True,
       **_POS),
    _n('tilt_warn_deg', 10.0, 'deg', 'WARN when a body load tilts further than this from its rest attitude (its z '
       'axis; roll and pitch together).', 0.0, 180.0, scenario=False, live=True),
    Key('input_reliability', 'choice', 'best_effort', '', 'QoS of the input subscriptions: best_effort '
        '(KEEP_LAST 1000; matches sensor-data and reliable publishers alike) or reliable (only reliable '
        'publishers; no sample lost).', choices=('best_effort', 'reliable'), scenario=False),
    Key('publish_on_input', 'bool', False, '', 'Low-latency mode (system clock only): every accepted input '
        'sample triggers a tick at once; the timer ticks only when no sample came for two publish periods.',
        scenario=False),
    _n('pose_yield_s', 1e-4, 's', 'publish_on_input: after the pose of a tick on input is written the node '
       'sleeps this long before the tick\'s other outputs, so that a reader of mass/pose on the same cores is '
       'scheduled first (the node\'s remaining work would otherwise hold it up to that work\'s length); those '
       'outputs come this much later. 0: no pause.', 0.0, 0.01, scenario=False),
    _n('input_timeout_s', 0.5, 's', 'WARN (and hold the last sample) after this long without input.',
       scenario=False, live=True, **_POS),
    _n('winch_command_timeout_s', 0.5, 's', 'A winch whose latest command (winch/command, winch/brake) is older '
       'than this brakes: it never keeps running on a dead command stream.', scenario=False, live=True, **_POS),
    _n('rest_tolerance_m', 1e-3, 'm', 'The load has left its rest point beyond this distance from it.',
       scenario=False, **_POS),
    _n('rest_speed_mps', 1e-3, 'm/s', 'The load has left its rest point above this speed.', scenario=False,
       **_POS),
    Key('load_frame_id', 'string', 'load', '', 'TF frame of the load: /tf carries frame_id -> load_frame_id.',
        scenario=False),
    Key('sea_frame_id', 'string', 'sea', '', 'input scenario: header.frame_id of support/odom, the seakeeping frame '
        '(origin at the vessel MRP\'s mean position, x forward, y to port, z up).', scenario=False),
    _n('diagnostics_rate_hz', 1.0, 'Hz', '/diagnostics rate on the time grid (and at once when the level '
       'changes); at most publish_rate_hz.', 0.0, 10000.0, low_open=True, scenario=False),
    _n('catch_up_limit_s', 1.0, 's', 'Largest gap of simulated time the node integrates to catch up with its '
       'clock; beyond it the node re-anchors its clock to the input (WARN on /diagnostics).', 0.0, 3600.0,
       low_open=True, scenario=False),
    _n('tick_budget_s', 0.05, 's', 'Wall time one tick may spend integrating before it publishes; the rest waits '
       'for the next tick.', 0.0, 1.0, low_open=True, scenario=False),
    _n('future_tolerance_s', 1.0, 's', 'A sample stamped more than this after the node clock is rejected '
       '(rejected_future).', scenario=False, **_POS),
    _n('max_accel_mps2', 50.0 * 9.80665, 'm/s^2', 'Plausibility limit of the support acceleration (50 g).',
       scenario=False, **_POS),
    _n('max_angular_rate_rps', 20.0, 'rad/s', 'Plausibility limit of the angular rate.', scenario=False, **_POS),
    _n('max_angular_accel_rps2', 1000.0, 'rad/s^2', 'Plausibility limit of the angular acceleration, given or '
       'from gyro differences.', scenario=False, **_POS),
)

KEYS: dict[str, Key] = {k.name: k for k in SCENARIO_KEYS + NODE_KEYS}


def key(name: str) -> Key:
    return KEYS[name]


def scenario_keys() -> tuple[Key, ...]:
    """Keys of a scenario YAML (what ``--set`` takes)."""
    return tuple(k for k in SCENARIO_KEYS if k.scenario)


def node_scenario_keys() -> tuple[Key, ...]:
    """Scenario keys that are parameters of the simulator node."""
    return tuple(k for k in SCENARIO_KEYS if k.node)


def sections() -> dict[str, tuple[Key, ...]]:
    """Scenario keys by their first segment (``''`` for top-level keys)."""
    out: dict[str, list[Key]] = {}
    for k in scenario_keys():
        head, _, tail = k.name.rpartition('.')
        out.setdefault(head, []).append(k)
    return {s: tuple(v) for s, v in out.items()}


def other_model_keys(section: str, selector: str, value: str) -> tuple[str, ...]:
    """Dotted keys of ``section`` that belong to another value of ``selector`` than ``value``."""
    return tuple(k.name for k in scenario_keys()
                 if k.name.startswith(section + '.') and k.when is not None and k.when[0] == selector
                 and value not in k.when[1])


def node_default(k: Key) -> Any:
    """The default a node parameter is declared with (its ROS type comes from it).

    A :data:`REQUIRED` number is declared NaN (a double that no valid value equals; the scenario
    check then refuses it unless it is given); an :data:`ABSENT` vector ``[0.0]`` (not given).
    """
    if k.default is REQUIRED:
        return math.nan
    if k.default is ABSENT:
        return [0.0]
    return list(k.default) if isinstance(k.default, list) else k.default


def node_limits(k: Key) -> dict[str, Any]:
    """Keyword limits for ``Node.declare_parameter`` / ``ParameterSpec`` (the schema's own)."""
    if k.kind == 'choice':
        return {'choices': k.choices}
    if k.kind in ('number', 'numbers') and k.default is not REQUIRED:
        return {'range': (k.low, k.high), 'exclusive_low': k.low_open, 'exclusive_high': k.high_open}
    return {}


def node_description(k: Key) -> str:
    unit = f' [{k.unit}]' if k.unit else ''
    extra = ''
    if k.default is REQUIRED:
        extra = ' Required, no default (NaN: not given).'
    elif k.default is ABSENT:
        extra = ' [] or [0.0]: not given.'
    return f'{k.description}{unit}{extra}'


def default_text(k: Key) -> str:
    if k.default is REQUIRED:
        return 'required'
    if k.default is ABSENT:
        return 'not given'
    if isinstance(k.default, bool):
        return 'true' if k.default else 'false'
    if isinstance(k.default, str):
        return f"'{k.default}'" if k.default else "''"
    if k.kind == 'strings':
        return 'one string s1, [0, 0, 0], 1 m'
    if k.kind == 'list':
        if not k.default:
            return 'none'
        if k.name == 'geometry.slings':
            return f'{len(k.default)} slings of {k.default[0]["length_m"]:g} m'
        return f'{len(k.default)} items'
    return repr(k.default)


def _allowed_cell(k: Key) -> str:
    if k.kind in ('number', 'numbers'):
        return k.range_text()
    if k.kind == 'choice':
        return ', '.join(f'`{c}`' for c in k.choices)
    return {'bool': 'true, false', 'string': 'text', 'vec3': '[x, y, z]', 'strings': 'list',
            'names': 'list of names', 'list': 'list', 'rows': f'rows of {k.row_length}'}[k.kind]


def with_items(keys: Sequence[Key]) -> Iterator[tuple[str, Key]]:
    """``(dotted name, key)`` of ``keys`` and, after each list key, of its item keys as ``name[].leaf``
    (recursively: ``winches[].commands[].t_s``)."""
    for k in keys:
        yield k.name, k
        stack = [(f'{k.name}[]', i) for i in k.items]
        while stack:
            prefix, ik = stack.pop(0)
            yield f'{prefix}.{ik.name}', ik
            stack[0:0] = [(f'{prefix}.{ik.name}[]', j) for j in ik.items]


def markdown_table(keys: Sequence[Key]) -> str:
    """A README table of ``keys``: key, unit, default, allowed, meaning."""
    rows = ['| key | unit | default | allowed | meaning |', '|---|---|---|---|---|']
    for name, k in with_items(keys):
        meaning = k.description.replace('|', '\\|')
        if k.why:
            meaning += f' ({k.why})'
        rows.append(f'| `{name}` | {k.unit or "–"} | {default_text(k)} | {_allowed_cell(k)} | {meaning} |')
    return '\n'.join(rows)


README_BEGIN = '<!-- schema-table: generated by python -m multistring_sim.app.schema; do not edit -->'
README_END = '<!-- /schema-table -->'


def readme_tables() -> str:
    """The README's generated block: scenario keys, then the node's own parameters."""
    node_only = [k for k in SCENARIO_KEYS if not k.scenario]
    return '\n'.join([
        README_BEGIN,
        'Scenario keys (YAML, `--set`, and node parameters of the same names; the node has no `name`, '
        '`description`, `support.*`, takes a custom geometry as the three flat arrays below, and the lists of '
        'mappings (`winches`, `geometry.points`, `geometry.slings`, a network `geometry.strings`) from its '
        '`scenario_file` only; `key[].leaf` is a key of each item of the list `key`):', '',
        markdown_table(scenario_keys()), '',
        'Node parameters (the simulator only; `scenario_file` and `use_sim_time` besides):', '',
        markdown_table(node_only + list(NODE_KEYS)),
        README_END,
    ])


def help_lines(keys: Sequence[Key], *, indent: str = '  ') -> Iterator[str]:
    """``name = default; allowed`` and the description under it (for ``--help``)."""
    for name, k in with_items(keys):
        yield f'{indent}{name} = {default_text(k)}; {k.allowed()}'
        yield f'{indent}    {k.description}'


# -- YAML --------------------------------------------------------------------------------------------

class ScenarioYamlLoader(yaml.SafeLoader):
    """SafeLoader whose floats are YAML 1.2's: ``1e5``, ``1.0e6``, ``-2E-3`` are numbers."""


ScenarioYamlLoader.yaml_implicit_resolvers = {  # own lists: add_implicit_resolver would extend SafeLoader's
    ch: list(v) for ch, v in yaml.SafeLoader.yaml_implicit_resolvers.items()}
ScenarioYamlLoader.add_implicit_resolver(
    'tag:yaml.org,2002:float',
    re.compile(r'^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$'),
    list('-+0123456789.'))


def one_line(text: object, limit: int = 300) -> str:
    """``text`` on one line (whitespace runs collapsed), at most ``limit`` characters."""
    s = ' '.join(str(text).split())
    return s if len(s) <= limit else s[:limit - 3] + '...'


def depth(value: object) -> int:
    """Nesting depth of mappings / lists (0 for a scalar), without recursion."""
    deepest = 0
    stack: list[tuple[object, int]] = [(value, 0)]
    while stack:
        v, d = stack.pop()
        if isinstance(v, Mapping):
            children: Any = list(v.values()) + list(v.keys())
        elif isinstance(v, (list, tuple)):
            children = v
        else:
            continue
        d += 1
        deepest = max(deepest, d)
        if d > MAX_DEPTH:
            return d
        stack.extend((c, d) for c in children)
    return deepest


def check_depth(key: str, value: object) -> None:
    if depth(value) > MAX_DEPTH:
        raise ConfigError(key, one_line(repr(value), 60), f'data nested at most {MAX_DEPTH} levels deep')


def load_yaml(text: str | bytes, key: str, what: str) -> Any:
    """Parse YAML ``text`` (from ``what``, named ``key`` in errors) with the scenario loader.

    Bytes must be UTF-8.  One ConfigError for any failure: not UTF-8, not YAML, nested deeper than
    :data:`MAX_DEPTH`, longer than :data:`MAX_YAML_CHARS`.
    """
    if isinstance(text, bytes):
        try:
            text = text.decode('utf-8')
        except UnicodeDecodeError as exc:
            raise ConfigError(key, what, f'UTF-8 text (byte {exc.start} is not UTF-8)') from None
    if len(text) > MAX_YAML_CHARS:
        raise ConfigError(key, what, f'YAML of at most {MAX_YAML_CHARS} characters')
    if '\x00' in text:
        raise ConfigError(key, what, 'YAML text (it holds NUL bytes: a binary file?)')
    try:
        data = yaml.load(text, Loader=ScenarioYamlLoader)  # noqa: S506 - a SafeLoader subclass
    except RecursionError:
        raise ConfigError(key, what, f'YAML nested at most {MAX_DEPTH} levels deep') from None
    except yaml.YAMLError as exc:
        raise ConfigError(key, what, f'valid YAML ({one_line(exc, 200)})') from None
    except (ValueError, TypeError, OverflowError) as exc:  # e.g. a timestamp out of range
        raise ConfigError(key, what, f'valid YAML ({one_line(exc, 200)})') from None
    check_depth(key, data)
    return data


def read_yaml_file(path: str, key: str) -> Any:
    """Read and parse a YAML file; errors name ``key`` and the file."""
    try:
        with open(path, 'rb') as f:
            raw = f.read(MAX_YAML_CHARS * 4 + 1)
    except OSError as exc:
        raise ConfigError(key, str(path), f'a readable YAML file ({exc.strerror or exc})') from None
    except ValueError as exc:  # e.g. an embedded NUL in the path
        raise ConfigError(key, str(path), f'a file name ({one_line(exc)})') from None
    if len(raw) > MAX_YAML_CHARS * 4:
        raise ConfigError(key, str(path), f'a YAML file of at most {MAX_YAML_CHARS} characters')
    return load_yaml(raw, key, str(path))


# -- dotted names ------------------------------------------------------------------------------------

def flatten(raw: Mapping[Any, Any], prefix: str = '') -> dict[str, Any]:
    """``{'geometry': {'alpha_deg': 10}}`` -> ``{'geometry.alpha_deg': 10}`` (lists kept whole)."""
    check_depth(prefix.rstrip('.') or 'parameters', raw)  # bounds the recursion below
    out: dict[str, Any] = {}
    for k, v in raw.items():
        if not isinstance(k, str) or not k.strip():
            raise ConfigError(f'{prefix}{k!r}', one_line(repr(v), 60), 'a key that is a non-empty name')
        if isinstance(v, Mapping):
            out.update(flatten(v, f'{prefix}{k}.'))
        else:
            out[f'{prefix}{k}'] = v
    return out


def set_dotted(tree: dict[str, Any], dotted: str, value: Any) -> None:
    """``tree['a']['b'] = value`` for ``dotted = 'a.b'`` (creating mappings on the way)."""
    parts = dotted.split('.')
    node = tree
    for p in parts[:-1]:
        nxt = node.setdefault(p, {})
        if not isinstance(nxt, dict):
            raise ConfigError(dotted, value, f'a key under a mapping ({p} is not one)')
        node = nxt
    node[parts[-1]] = value


def unflatten(flat: Mapping[str, Any]) -> dict[str, Any]:
    """Inverse of :func:`flatten`."""
    out: dict[str, Any] = {}
    for name, v in flat.items():
        set_dotted(out, name, v)
    return out


if __name__ == '__main__':  # pragma: no cover - prints the README block
    print(readme_tables())
