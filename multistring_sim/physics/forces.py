"""String force laws and the guards of each mode, as pure functions of the load's state.

Everything here is a function of a frozen :class:`Strings` (the suspension: anchors, rest
lengths, mass, elastic constants), the apparent acceleration ``f`` of the support frame at the
load (:meth:`SupportState.apparent_accel_mps2`), the position ``x`` and velocity ``v`` (support
frame, SI) and the taut set ``active`` (string indices, ascending).  Nothing is cached or
mutated; the integrator (``simulation.py``) and the crossing detector (``events.py``) call them.

Rigid strings: the tensions of the taut set solve ``G T = b`` (``G_ij = n_i . n_j``,
``b_i = m (n_i . f + (|v|^2 - (n_i . v)^2) / r_i)``), minimum-norm when redundant, or the LCP of
the module docstring of ``simulation.py``.  Elastic strings: ``T_i = max(0, k_i e_i + c_i de_i/dt)``.

Guards: a signed function g(t, x, v) per string for the current mode, crossing zero at the
event (``direction`` +1: a slack string becoming taut, -1: a taut string's tension reaching zero),
with the round-off floor ``eps`` below which it counts as on its surface.  A new force law (a
winch's paid-out length, a drag term) is one more function here and, if it switches, one more
guard kind in :func:`mode_guards`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .lcp import solve_lcp_min_norm
from .model import ElasticStrings, Scenario

Vec = list[float]
Vec3 = tuple[float, float, float]
#: f(t, x, v): the apparent acceleration of the support frame at the load (m/s^2).
Apparent = Callable[[float, Sequence[float], Sequence[float]], Vec3]
#: A signed guard g(t, x, v): its zero crossing is an event.
GuardFn = Callable[[float, Sequence[float], Sequence[float]], float]

EPS = float(np.finfo(float).eps)


@dataclass(frozen=True)
class Strings:
    """The suspension as the force laws need it (frozen)."""

    names: tuple[str, ...]
    anchors: tuple[Vec3, ...]
    lengths: tuple[float, ...]
    mass_kg: float
    gravity_mps2: float
    elastic: bool
    stiffness: tuple[float, ...] = ()  # k_i = EA / L_i (N/m), elastic only
    damping: tuple[float, ...] = ()    # c_i = 2 zeta sqrt(k_i m) (N s/m), elastic only

    @classmethod
    def of(cls, scenario: Scenario) -> Strings:
        geo = scenario.geometry
        lengths = tuple(float(s.rest_length_m) for s in geo.strings)
        m = float(scenario.mass_kg)
        k: tuple[float, ...] = ()
        c: tuple[float, ...] = ()
        if isinstance(scenario.strings, ElasticStrings):
            k = tuple(scenario.strings.axial_stiffness_n / L for L in lengths)
            c = tuple(2.0 * scenario.strings.damping_ratio * math.sqrt(ki * m) for ki in k)
        anchors = tuple((float(a[0]), float(a[1]), float(a[2])) for a in (s.anchor_m for s in geo.strings))
        return cls(tuple(geo.names), anchors, lengths, m, float(scenario.gravity_mps2),
                   isinstance(scenario.strings, ElasticStrings), k, c)

    @property
    def n(self) -> int:
        return len(self.anchors)


@dataclass(frozen=True)
class Guard:
    """One string's guard in the current mode: g crosses zero (towards ``direction``) at the event."""

    string: int
    direction: int  # +1: becomes taut; -1: lets go
    fn: GuardFn
    eps: float      # round-off floor: |g| <= eps is on its surface


def dot(a: Sequence[float], b: Sequence[float]) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def unit(s: Strings, i: int, x: Sequence[float]) -> tuple[Vec, float]:
    """Outward unit vector of string i at the load, and the anchor-to-load distance (m)."""
    a = s.anchors[i]
    d = [x[0] - a[0], x[1] - a[1], x[2] - a[2]]
    r = math.sqrt(dot(d, d))
    return [d[0] / r, d[1] / r, d[2] / r], r


def gap(s: Strings, i: int, x: Sequence[float]) -> float:
    """Distance minus rest length (m): <= 0 slack (rigid), > 0 stretched (elastic)."""
    a = s.anchors[i]
    dx, dy, dz = x[0] - a[0], x[1] - a[1], x[2] - a[2]
    return math.sqrt(dx * dx + dy * dy + dz * dz) - s.lengths[i]


def elastic_tension(s: Strings, i: int, x: Sequence[float], v: Sequence[float]) -> float:
    """k e + c de/dt (N), unclipped (negative: it would push)."""
    n, r = unit(s, i, x)
    return s.stiffness[i] * (r - s.lengths[i]) + s.damping[i] * dot(n, v)


def elastic_activation(s: Strings, i: int, x: Sequence[float], v: Sequence[float]) -> float:
    """Crosses zero upwards when a slack elastic string starts pulling (m)."""
    e = gap(s, i, x)
    if e <= 0.0:
        return e
    return min(e, elastic_tension(s, i, x, v) / s.stiffness[i])


def elastic_tension_rate(s: Strings, i: int, x: Sequence[float], v: Sequence[float], a: Sequence[float]) -> float:
    """dT/dt (N/s) of a taut elastic string, given the load's acceleration ``a``."""
    n, r = unit(s, i, x)
    nv = dot(n, v)
    e_ddot = dot(n, a) + (dot(v, v) - nv * nv) / r
    return s.stiffness[i] * nv + s.damping[i] * e_ddot


def rigid_tensions(s: Strings, f: Sequence[float], x: Sequence[float], v: Sequence[float],
                   active: Sequence[int], lcp: bool) -> dict[int, float]:
    """Tensions (N) of the strings in ``active``: the LCP over them if ``lcp``, else the
    minimum-norm solve of the taut set (every string pulling)."""
    if not active:
        return {}
    m = s.mass_kg
    vv = dot(v, v)
    ns, b = [], []
    for i in active:
        n, r = unit(s, i, x)
        nv = dot(n, v)
        ns.append(n)
        b.append(m * (dot(n, f) + (vv - nv * nv) / r))
    N = np.array(ns)
    G = N @ N.T
    bb = np.array(b)
    scale = m * (abs(s.gravity_mps2) + float(np.abs(bb).max()) / m + 1.0)
    if lcp:
        T = solve_lcp_min_norm(G, -bb, 1e-10 * scale)
    else:
        T = np.linalg.lstsq(G, bb, rcond=1e-12)[0]
    return {i: float(T[k]) for k, i in enumerate(active)}


def _accel_elastic(s: Strings, f: Sequence[float], x: Sequence[float], v: Sequence[float],
                   active: Sequence[int]) -> tuple[Vec, Vec]:
    ax, ay, az = f
    m = s.mass_kg
    tms = []
    for i in active:
        a = s.anchors[i]
        dx, dy, dz = x[0] - a[0], x[1] - a[1], x[2] - a[2]
        r = math.sqrt(dx * dx + dy * dy + dz * dz)
        nx, ny, nz = dx / r, dy / r, dz / r
        T = s.stiffness[i] * (r - s.lengths[i]) + s.damping[i] * (nx * v[0] + ny * v[1] + nz * v[2])
        tm = T / m if T > 0.0 else 0.0
        tms.append(tm)
        ax -= tm * nx
        ay -= tm * ny
        az -= tm * nz
    return [ax, ay, az], tms


def _accel_one(s: Strings, f: Sequence[float], x: Sequence[float], v: Sequence[float], i: int) -> tuple[Vec, Vec]:
    ax, ay, az = f
    a = s.anchors[i]
    dx, dy, dz = x[0] - a[0], x[1] - a[1], x[2] - a[2]
    r = math.sqrt(dx * dx + dy * dy + dz * dz)
    nx, ny, nz = dx / r, dy / r, dz / r
    nv = nx * v[0] + ny * v[1] + nz * v[2]
    vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    tm = nx * ax + ny * ay + nz * az + (vv - nv * nv) / r  # T / m
    return [ax - tm * nx, ay - tm * ny, az - tm * nz], [tm]


def _accel_two(s: Strings, f: Sequence[float], x: Sequence[float], v: Sequence[float],
               active: Sequence[int]) -> tuple[Vec, Vec] | None:
    """Two taut strings in closed form; None when they are parallel (a redundant pair)."""
    ax, ay, az = f
    vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    n1, r1 = unit(s, active[0], x)
    n2, r2 = unit(s, active[1], x)
    v1, v2 = dot(n1, v), dot(n2, v)
    b1 = dot(n1, f) + (vv - v1 * v1) / r1
    b2 = dot(n2, f) + (vv - v2 * v2) / r2
    c = dot(n1, n2)
    det = 1.0 - c * c
    if det < 1e-12:
        return None
    t1 = (b1 - c * b2) / det
    t2 = (b2 - c * b1) / det
    return [ax - t1 * n1[0] - t2 * n2[0], ay - t1 * n1[1] - t2 * n2[1], az - t1 * n1[2] - t2 * n2[2]], [t1, t2]


def _accel_general(s: Strings, f: Sequence[float], x: Sequence[float], v: Sequence[float],
                   active: Sequence[int]) -> tuple[Vec, Vec]:
    """Any number of taut strings: minimum-norm tensions (lstsq)."""
    m = s.mass_kg
    out = [f[0], f[1], f[2]]
    tms = []
    for i, Ti in rigid_tensions(s, f, x, v, active, lcp=False).items():
        n, _ = unit(s, i, x)
        tms.append(Ti / m)
        for k in range(3):
            out[k] -= Ti * n[k] / m
    return out, tms


def accel_tensions(s: Strings, f: Sequence[float], x: Sequence[float], v: Sequence[float],
                   active: Sequence[int]) -> tuple[Vec, Vec]:
    """Load acceleration (m/s^2) and the taut strings' tensions per unit mass (``active`` order)."""
    if s.elastic:
        return _accel_elastic(s, f, x, v, active)
    if not active:
        return [f[0], f[1], f[2]], []
    if len(active) == 1:
        return _accel_one(s, f, x, v, active[0])
    if len(active) == 2:
        two = _accel_two(s, f, x, v, active)
        if two is not None:
            return two
    return _accel_general(s, f, x, v, active)


def guard_eps(s: Strings, i: int, direction: int) -> float:
    """Round-off floor of a guard: gaps in m, rigid tensions per unit mass in m/s^2, elastic N."""
    if s.elastic:
        return 1e-9 * s.stiffness[i] * 1e-6 if direction < 0 else 64 * EPS * s.lengths[i]
    if direction < 0:
        return 1e-12 * s.gravity_mps2
    return 64 * EPS * (s.lengths[i] + max(abs(c) for c in s.anchors[i]))


def _rigid_tension_guard(s: Strings, f: Apparent, active: tuple[int, ...], k: int) -> GuardFn:
    def g(t: float, x: Sequence[float], v: Sequence[float]) -> float:
        return accel_tensions(s, f(t, x, v), x, v, active)[1][k]
    return g


def _gap_guard(s: Strings, i: int) -> GuardFn:
    def g(t: float, x: Sequence[float], v: Sequence[float]) -> float:
        return gap(s, i, x)
    return g


def _elastic_tension_guard(s: Strings, i: int) -> GuardFn:
    def g(t: float, x: Sequence[float], v: Sequence[float]) -> float:
        return elastic_tension(s, i, x, v)
    return g


def _elastic_activation_guard(s: Strings, i: int) -> GuardFn:
    def g(t: float, x: Sequence[float], v: Sequence[float]) -> float:
        return elastic_activation(s, i, x, v)
    return g


def mode_guards(s: Strings, f: Apparent, active: tuple[int, ...]) -> list[Guard]:
    """Every string's guard in the mode with taut set ``active``."""
    out: list[Guard] = []
    for i in range(s.n):
        if i in active:
            fn = _elastic_tension_guard(s, i) if s.elastic else _rigid_tension_guard(s, f, active, active.index(i))
            out.append(Guard(i, -1, fn, guard_eps(s, i, -1)))
        else:
            fn = _elastic_activation_guard(s, i) if s.elastic else _gap_guard(s, i)
            out.append(Guard(i, +1, fn, guard_eps(s, i, +1)))
    return out


def peak_guards(s: Strings, f: Apparent, active: tuple[int, ...]) -> list[tuple[int, GuardFn]]:
    """dT/dt of each taut elastic string: its downward zero is a tension maximum (not an event)."""
    if not s.elastic:
        return []
    memo: list[object] = [None, None]  # every string's rate at one state shares one acceleration

    def accel(t: float, x: Sequence[float], v: Sequence[float]) -> Vec:
        key = (t, *x, *v)
        if key != memo[0]:
            memo[0], memo[1] = key, accel_tensions(s, f(t, x, v), x, v, active)[0]
        a: Vec = memo[1]  # type: ignore[assignment]
        return a

    out: list[tuple[int, GuardFn]] = []
    for i in active:
        def g(t: float, x: Sequence[float], v: Sequence[float], i: int = i) -> float:
            return elastic_tension_rate(s, i, x, v, accel(t, x, v))
        out.append((i, g))
    return out
