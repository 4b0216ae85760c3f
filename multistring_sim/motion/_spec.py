"""Validation of a ``support:`` mapping (plain YAML data) into typed values.

Every failure raises one :class:`~multistring_sim.errors.ConfigError` naming the dotted key
(``support.<key>``), the offending value and what is allowed.  ``bool`` is never accepted as a
number (YAML ``yes`` would otherwise pass as 1).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from ..errors import ConfigError

Vec3 = tuple[float, float, float]


class Spec:
    """A view of one mapping with its dotted prefix; records which keys were read."""

    def __init__(self, data: object, prefix: str) -> None:
        if data is None:
            data = {}
        if not isinstance(data, Mapping):
            raise ConfigError(prefix, data, 'a mapping of keys to values')
        for k in data:
            if not isinstance(k, str):
                raise ConfigError(prefix, k, 'string keys')
        self.data: Mapping[str, object] = data
        self.prefix = prefix

    def key(self, name: str) -> str:
        return f'{self.prefix}.{name}'

    def has(self, name: str) -> bool:
        return name in self.data

    def check_keys(self, allowed: Sequence[str]) -> None:
        """Refuse any key not in ``allowed``."""
        for k in self.data:
            if k not in allowed:
                raise ConfigError(self.key(k), self.data[k],
                                  f'no such key here; allowed keys: {", ".join(sorted(allowed))}')

    def number(self, name: str, default: float | None = None, *, lo: float | None = None,
               hi: float | None = None, lo_open: bool = False, hi_open: bool = False,
               unit: str = '') -> float:
        if name not in self.data:
            if default is None:
                raise ConfigError(self.key(name), None, f'a required number{_unit(unit)}')
            return float(default)
        return check_number(self.key(name), self.data[name], lo=lo, hi=hi, lo_open=lo_open,
                            hi_open=hi_open, unit=unit)

    def optional_number(self, name: str, **kw: object) -> float | None:
        if name not in self.data or self.data[name] is None:
            return None
        return self.number(name, **kw)  # type: ignore[arg-type]

    def integer(self, name: str, default: int | None = None, *, lo: int | None = None,
                hi: int | None = None) -> int:
        if name not in self.data:
            if default is None:
                raise ConfigError(self.key(name), None, 'a required integer')
            return default
        v = self.data[name]
        if isinstance(v, bool) or not isinstance(v, int):
            raise ConfigError(self.key(name), v, _range_text('an integer', lo, hi, False, False, ''))
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            raise ConfigError(self.key(name), v, _range_text('an integer', lo, hi, False, False, ''))
        return int(v)

    def vec3(self, name: str, default: Vec3 | None = None, *, unit: str = '') -> Vec3:
        if name not in self.data:
            if default is None:
                raise ConfigError(self.key(name), None, f'a required list of 3 finite numbers{_unit(unit)}')
            return default
        return check_vec3(self.key(name), self.data[name], unit=unit)

    def choice(self, name: str, options: Sequence[str], default: str | None = None) -> str:
        if name not in self.data:
            if default is None:
                raise ConfigError(self.key(name), None, f'one of {", ".join(options)}')
            return default
        v = self.data[name]
        if not isinstance(v, str) or v not in options:
            raise ConfigError(self.key(name), v, f'one of {", ".join(options)}')
        return v

    def string(self, name: str, default: str | None = None) -> str:
        if name not in self.data:
            if default is None:
                raise ConfigError(self.key(name), None, 'a required string')
            return default
        v = self.data[name]
        if not isinstance(v, str) or not v:
            raise ConfigError(self.key(name), v, 'a non-empty string')
        return v

    def sub(self, name: str) -> Spec:
        return Spec(self.data.get(name), self.key(name))


def _unit(unit: str) -> str:
    return f' in {unit}' if unit else ''


def _range_text(what: str, lo: float | None, hi: float | None, lo_open: bool, hi_open: bool,
                unit: str) -> str:
    parts = []
    if lo is not None:
        parts.append(f'{">" if lo_open else ">="} {lo:g}')
    if hi is not None:
        parts.append(f'{"<" if hi_open else "<="} {hi:g}')
    rng = (' ' + ' and '.join(parts)) if parts else ''
    return f'{what}{rng}{_unit(unit)}'


def check_number(key: str, v: object, *, lo: float | None = None, hi: float | None = None,
                 lo_open: bool = False, hi_open: bool = False, unit: str = '') -> float:
    allowed = _range_text('a finite number', lo, hi, lo_open, hi_open, unit)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ConfigError(key, v, allowed)
    x = float(v)
    if lo is not None and (x < lo or (lo_open and x == lo)):
        raise ConfigError(key, v, allowed)
    if hi is not None and (x > hi or (hi_open and x == hi)):
        raise ConfigError(key, v, allowed)
    return x


def check_vec3(key: str, v: object, *, unit: str = '') -> Vec3:
    allowed = f'a list of 3 finite numbers [x, y, z]{_unit(unit)}'
    if isinstance(v, (str, bytes)) or not isinstance(v, Sequence) or len(v) != 3:
        raise ConfigError(key, v, allowed)
    out = []
    for c in v:
        if isinstance(c, bool) or not isinstance(c, (int, float)) or not math.isfinite(c):
            raise ConfigError(key, v, allowed)
        out.append(float(c))
    return (out[0], out[1], out[2])
