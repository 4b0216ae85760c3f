"""String force laws and the guards of each mode, as pure functions of the load's state.

Everything here is a function of a frozen :class:`Strings` (the suspension: anchors, rest
lengths, mass, elastic constants, a force-law code per string), the apparent acceleration ``f``
of the support frame at the load (:meth:`SupportState.apparent_accel_mps2`), the position ``x``
and velocity ``v`` (support frame, SI) and the taut set ``active`` (string indices, ascending).
Nothing is cached or mutated; the integrators (``simulation.py``, ``kernel.py``) and the
crossing detector (``events.py``) call them.

Rigid strings: the tensions of the taut set solve ``G T = b`` (``G_ij = n_i . n_j``,
``b_i = m (n_i . f + (|v|^2 - (n_i . v)^2) / r_i)``), minimum-norm when redundant, or the LCP of
the module docstring of ``simulation.py``.  Elastic strings: ``T_i = max(0, k_i e_i + c_i de_i/dt)``.

One formula per law, written once in the compiled subset (:func:`~.jit.njit`) over the strings
*packed* into arrays (:attr:`Strings.packed`: one row per string ``anchor x, y, z | rest length |
k | c | L' | L''`` and an integer law code per string, :data:`LAW_RIGID`, :data:`LAW_ELASTIC`).

A string wound on a winch (``winch.py``) has a rest length ``L(t)``, its rate ``L'`` and
acceleration ``L''`` in its row (zero for every other string), written for each instant from the
stretch's quadratic of its drum (:func:`wound_rows` on the kernel's rows in place,
:meth:`Strings.at` for the plain-Python path; k = EA / L(t), c = 2 zeta sqrt(k m) with it).  The
laws take them as: gap ``r - L``, elastic ``e = r - L``, ``de/dt = n.v - L'`` (and dk/dt, dc/dt in
dT/dt), rigid ``b_i`` gains ``- L''`` (``phi = r - L(t)``: ``d2phi/dt2 = n.a + (|v|^2 - (n.v)^2)/r
- L''``), impacts take the relative speed ``n.v - L'``.  Another time-dependent law (a splash
zone's force, a rigid body's lifting point) adds its columns the same way.  The
compiled kernel (``kernel.py``) calls the compiled functions on arrays; the Python API below
(``accel_tensions``, ``mode_guards``, ...) calls the same functions as plain Python
(:func:`~.jit.plain`) on tuples, which is faster there than crossing into compiled code.

Guards: a signed function g(t, x, v) per string for the current mode, crossing zero at the
event (``direction`` +1: a slack string becoming taut, -1: a taut string's tension reaching zero),
with the round-off floor ``eps`` below which it counts as on its surface.  A new force law (a
winch's paid-out length, a drag term) is one more law code: its force in :func:`law_tension`
and, if it switches, its guards in :func:`taut_guard` / :func:`slack_guard` -- the stepper and
the kernel loop do not change.
"""

from __future__ import annotations

import copy
import math
import types
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .jit import njit, njit_inline, plain
from .lcp import solve_lcp_min_norm, solve_lcp_small
from .model import ElasticStrings, Scenario

Vec = list[float]
Vec3 = tuple[float, float, float]
#: f(t, x, v): the apparent acceleration of the support frame at the load (m/s^2).
Apparent = Callable[[float, Sequence[float], Sequence[float]], Vec3]
#: A signed guard g(t, x, v): its zero crossing is an event.
GuardFn = Callable[[float, Sequence[float], Sequence[float]], float]

EPS = float(np.finfo(float).eps)

#: Force-law codes (one per string, ``Strings.law``).
LAW_RIGID = 0    # inextensible, tension-only: a constraint while taut (the LCP)
LAW_ELASTIC = 1  # tension-only spring-damper k e + c de/dt
LAW_ELASTIC_WOUND = 2  # the same on a winch: e = r - L(t), de/dt = n.v - L', k = EA / L(t) (a rigid wound
#                        string keeps LAW_RIGID: its b_i's - L'' is 0 for every other string)
#: Columns of a packed string row.
COL_AX, COL_AY, COL_AZ, COL_LENGTH, COL_STIFFNESS, COL_DAMPING, COL_RATE, COL_ACCEL = range(8)
N_COLS = 8
#: Columns of a wound string's row of the stretch (``Strings.wound_quads``): the drum's quadratic
#: L = L0 + v0 (t - t0) + a (t - t0)^2 / 2, and EA (0: rigid), 2 zeta sqrt(m).
Q_T0, Q_L0, Q_V0, Q_A, Q_EA, Q_CZ, Q_STRING = range(7)
N_QCOLS = 6  # the stretch's values; Q_STRING (the kernel's rows only): the wound string's index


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
    #: The strings wound on a winch (indices, ascending) and their winch's index in ``winch_names``.
    wound: tuple[int, ...] = ()
    wound_winch: tuple[int, ...] = ()
    winch_names: tuple[str, ...] = ()
    axial_stiffness_n: float = 0.0     # EA (elastic): a wound string's k = EA / L(t)
    damping_ratio: float = 0.0
    #: One row per string, ``N_COLS`` floats (see the module doc), as tuples (the plain-Python path).
    rows: tuple[tuple[float, ...], ...] = field(init=False, repr=False, compare=False)
    #: The force-law code of each string.
    law: tuple[int, ...] = field(init=False, repr=False, compare=False)
    #: The same packed once as arrays for the compiled kernel: (rows float64[N, N_COLS], law int64[N]).
    packed: tuple[np.ndarray, np.ndarray] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        n = len(self.anchors)
        k = self.stiffness if self.elastic else (0.0,) * n
        c = self.damping if self.elastic else (0.0,) * n
        rows = tuple((float(a[0]), float(a[1]), float(a[2]), float(L), float(ki), float(ci), 0.0, 0.0)
                     for a, L, ki, ci in zip(self.anchors, self.lengths, k, c, strict=True))
        law = tuple((LAW_ELASTIC_WOUND if i in self.wound else LAW_ELASTIC) if self.elastic else LAW_RIGID
                    for i in range(n))
        object.__setattr__(self, 'rows', rows)
        object.__setattr__(self, 'law', law)
        arr = np.array(rows, dtype=np.float64).reshape(n, N_COLS)
        law_arr = np.array(law, dtype=np.int64)
        arr.setflags(write=False)
        law_arr.setflags(write=False)
        object.__setattr__(self, 'packed', (arr, law_arr))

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
        winch_names = tuple(w.name for w in scenario.winches)
        wound = tuple(i for i, st in enumerate(geo.strings) if st.winch is not None)
        wound_winch = tuple(winch_names.index(str(geo.strings[i].winch)) for i in wound)
        elastic = isinstance(scenario.strings, ElasticStrings)
        ea = float(scenario.strings.axial_stiffness_n) if isinstance(scenario.strings, ElasticStrings) else 0.0
        zeta = float(scenario.strings.damping_ratio) if isinstance(scenario.strings, ElasticStrings) else 0.0
        return cls(tuple(geo.names), anchors, lengths, m, float(scenario.gravity_mps2), elastic, k, c,
                   wound, wound_winch, winch_names, ea, zeta)

    @property
    def n(self) -> int:
        return len(self.anchors)

    def wound_quads(self, segments: Sequence[tuple[float, float, float, float]]) -> tuple[tuple[float, ...], ...]:
        """The rows (``Q_*`` columns) of the wound strings for one stretch, given each winch's
        segment (t0, L0, v0, a) in ``winch_names`` order."""
        cz = 2.0 * self.damping_ratio * math.sqrt(self.mass_kg)
        return tuple((*segments[w], self.axial_stiffness_n, cz) for w in self.wound_winch)

    def at(self, quads: Sequence[Sequence[float]], t: float) -> Strings:
        """The strings at time t of the stretch whose wound rows are ``quads``: a copy whose
        rows hold each wound string's L, k, c, L', L'' there (:func:`wound_values`)."""
        rows = list(self.rows)
        for p, i in enumerate(self.wound):
            L, Ld, Ldd, k, c = _wound_values(quads[p], t)
            r = rows[i]
            rows[i] = (r[0], r[1], r[2], L, k if quads[p][Q_EA] > 0.0 else r[4],
                       c if quads[p][Q_EA] > 0.0 else r[5], Ld, Ldd)
        view = copy.copy(self)
        object.__setattr__(view, 'rows', tuple(rows))
        return view


@dataclass(frozen=True)
class Guard:
    """One string's guard in the current mode: g crosses zero (towards ``direction``) at the event."""

    string: int
    direction: int  # +1: becomes taut; -1: lets go
    fn: GuardFn
    eps: float      # round-off floor: |g| <= eps is on its surface


# ---------------------------------------------------------------------------- compiled laws
# Written in numba's nopython subset; every argument is indexable (arrays compiled, tuples and
# lists as plain Python).  S: the packed rows; law: the law codes; m: the mass (kg).
# The ones the kernel runs at every evaluation (accel_into, guard_values and the step end's) are
# inlined into their compiled callers (``njit_inline``): a compiled call takes a reference to each
# array argument and drops it again (an atomic add each way), which took a third of a short
# kernel call (issue 12).

@njit
def wound_values(q: Any, t: Any) -> tuple[float, float, float, float, float]:
    """A wound string at t from its stretch row q (``Q_*``): L, L', L'' of its drum and, elastic
    (q[Q_EA] > 0), k = EA / L and c = 2 zeta sqrt(k m) (else 0, 0)."""
    tau = t - q[0]
    L = q[1] + tau * (q[2] + 0.5 * q[3] * tau)
    Ld = q[2] + q[3] * tau
    k = 0.0
    c = 0.0
    if q[4] > 0.0:
        k = q[4] / L
        c = q[5] * math.sqrt(k)
    return L, Ld, q[3], k, c


@njit
def wound_rows(S: Any, n: Any, t: Any) -> None:
    """Write the wound strings' L, k, c, L', L'' at t into their rows of S (in place): S's rows
    from n on are the wound strings' stretch rows (``Q_*``, the string's index in ``Q_STRING``)."""
    for p in range(n, S.shape[0]):
        q = S[p]
        L, Ld, Ldd, k, c = wound_values(q, t)
        row = S[int(q[6])]
        row[3] = L
        row[6] = Ld
        row[7] = Ldd
        if q[4] > 0.0:
            row[4] = k
            row[5] = c

@njit
def string_unit(S: Any, i: Any, x: Any, n: Any) -> Any:
    """Writes the outward unit vector of string i at the load into n; returns the distance (m)."""
    row = S[i]
    dx, dy, dz = x[0] - row[0], x[1] - row[1], x[2] - row[2]
    r = math.sqrt(dx * dx + dy * dy + dz * dz)
    n[0] = dx / r
    n[1] = dy / r
    n[2] = dz / r
    return r


@njit
def string_gap(S: Any, i: Any, x: Any) -> Any:
    """Distance minus rest length (m): <= 0 slack (rigid), > 0 stretched (elastic)."""
    row = S[i]
    dx, dy, dz = x[0] - row[0], x[1] - row[1], x[2] - row[2]
    return math.sqrt(dx * dx + dy * dy + dz * dz) - row[3]


@njit
def law_tension(law: Any, S: Any, i: Any, x: Any, v: Any) -> Any:
    """The unclipped tension (N) of a string with a force law (not the rigid constraint): elastic
    k e + c de/dt (negative: it would push).  A new law is one more branch here."""
    row = S[i]
    dx, dy, dz = x[0] - row[0], x[1] - row[1], x[2] - row[2]
    r = math.sqrt(dx * dx + dy * dy + dz * dz)
    if law[i] == LAW_ELASTIC:
        return row[4] * (r - row[3]) + row[5] * (dx / r * v[0] + dy / r * v[1] + dz / r * v[2])
    if law[i] == LAW_ELASTIC_WOUND:
        return row[4] * (r - row[3]) + row[5] * ((dx / r * v[0] + dy / r * v[1] + dz / r * v[2]) - row[6])
    return 0.0


@njit
def law_tension_rate(law: Any, S: Any, i: Any, x: Any, v: Any, a: Any) -> Any:
    """dT/dt (N/s) of a taut string with a force law, given the load's acceleration ``a``."""
    row = S[i]
    dx, dy, dz = x[0] - row[0], x[1] - row[1], x[2] - row[2]
    r = math.sqrt(dx * dx + dy * dy + dz * dz)
    if law[i] == LAW_ELASTIC:
        nx, ny, nz = dx / r, dy / r, dz / r
        nv = nx * v[0] + ny * v[1] + nz * v[2]
        e_ddot = nx * a[0] + ny * a[1] + nz * a[2] + (v[0] * v[0] + v[1] * v[1] + v[2] * v[2] - nv * nv) / r
        return row[4] * nv + row[5] * e_ddot
    if law[i] == LAW_ELASTIC_WOUND:
        nx, ny, nz = dx / r, dy / r, dz / r
        nv = nx * v[0] + ny * v[1] + nz * v[2]
        e_ddot = nx * a[0] + ny * a[1] + nz * a[2] + (v[0] * v[0] + v[1] * v[1] + v[2] * v[2] - nv * nv) / r - row[7]
        e_dot = nv - row[6]
        out = row[4] * e_dot + row[5] * e_ddot
        if row[6] != 0.0:  # wound: k = EA / L(t), c ~ sqrt(k): dk/dt = -k L'/L, dc/dt = -c L' / (2 L)
            q = row[6] / row[3]
            out -= q * (row[4] * (r - row[3]) + 0.5 * row[5] * e_dot)
        return out
    return 0.0


@njit
def _rigid_b(S: Any, i: Any, f: Any, x: Any, v: Any, n: Any) -> Any:
    """n_i . f + (|v|^2 - (n_i . v)^2) / r_i - L''_i: string i's free radial acceleration outward
    relative to its rest length's (n written)."""
    r = string_unit(S, i, x, n)
    nv = n[0] * v[0] + n[1] * v[1] + n[2] * v[2]
    vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    return n[0] * f[0] + n[1] * f[1] + n[2] * f[2] + (vv - nv * nv) / r - S[i][7]


@njit
def rigid_min_norm(S: Any, m: Any, f: Any, x: Any, v: Any, idx: Any, nr: Any, T_out: Any) -> None:
    """Minimum-norm tensions (N) of the nr rigid taut strings idx[:nr] of a load of mass m under
    the per-unit-mass force f (lstsq of G T = b), written into T_out[:nr]."""
    G = np.zeros((nr, nr))
    b = np.zeros(nr)
    N = np.zeros((nr, 3))
    for p in range(nr):
        b[p] = m * _rigid_b(S, idx[p], f, x, v, N[p])
    for p in range(nr):
        for q in range(nr):
            G[p, q] = N[p, 0] * N[q, 0] + N[p, 1] * N[q, 1] + N[p, 2] * N[q, 2]
    T = np.linalg.lstsq(G, b, rcond=1e-12)[0]
    for p in range(nr):
        T_out[p] = T[p]


@njit_inline
def accel_into(S: Any, law: Any, m: Any, active: Any, na: Any, f: Any, x: Any, v: Any,
               acc: Any, tm: Any, ridx: Any, rtm: Any) -> bool:
    """The load's acceleration (m/s^2, into acc) and the taut strings' tensions per unit mass
    (m/s^2, into tm[:na], ``active`` order) under the apparent acceleration f.

    The strings with a force law pull with max(0, T) first; the rigid taut strings then take the
    rest as constraint forces: one in closed form, two in closed form unless parallel, more by
    the minimum-norm solve.  ridx, rtm: work arrays of length >= na.  Returns whether the
    minimum-norm solve was taken."""
    ax, ay, az = f[0], f[1], f[2]
    n = acc  # the unit vector lives in acc until the end
    nr = 0
    for k in range(na):
        i = active[k]
        if law[i] == LAW_RIGID:
            ridx[nr] = k
            nr += 1
            continue
        T = law_tension(law, S, i, x, v)
        tmk = T / m if T > 0.0 else 0.0
        tm[k] = tmk
        string_unit(S, i, x, n)
        ax -= tmk * n[0]
        ay -= tmk * n[1]
        az -= tmk * n[2]
    if nr == 1:
        i = active[ridx[0]]
        t1 = _rigid_b(S, i, (ax, ay, az), x, v, n)
        tm[ridx[0]] = t1
        ax, ay, az = ax - t1 * n[0], ay - t1 * n[1], az - t1 * n[2]
        nr = 0
    elif nr == 2:
        i1, i2 = active[ridx[0]], active[ridx[1]]
        b1 = _rigid_b(S, i1, (ax, ay, az), x, v, n)
        n1x, n1y, n1z = n[0], n[1], n[2]
        b2 = _rigid_b(S, i2, (ax, ay, az), x, v, n)
        c = n1x * n[0] + n1y * n[1] + n1z * n[2]
        det = 1.0 - c * c
        if det >= 1e-12:
            t1 = (b1 - c * b2) / det
            t2 = (b2 - c * b1) / det
            tm[ridx[0]] = t1
            tm[ridx[1]] = t2
            ax, ay, az = ax - t1 * n1x - t2 * n[0], ay - t1 * n1y - t2 * n[1], az - t1 * n1z - t2 * n[2]
            nr = 0
    min_norm = nr > 0
    if min_norm:  # three or more, or a parallel pair: minimum norm
        for p in range(nr):
            ridx[p] = active[ridx[p]]
        rigid_min_norm(S, m, (ax, ay, az), x, v, ridx, nr, rtm)
        p = 0
        for k in range(na):
            i = active[k]
            if law[i] != LAW_RIGID:
                continue
            T = rtm[p]
            tm[k] = T / m
            string_unit(S, i, x, n)
            ax -= T * n[0] / m
            ay -= T * n[1] / m
            az -= T * n[2] / m
            p += 1
    acc[0] = ax
    acc[1] = ay
    acc[2] = az
    return min_norm


@njit
def slack_guard(law: Any, S: Any, i: Any, x: Any, v: Any) -> Any:
    """Guard of a slack string, crossing zero upwards when it takes load: the gap (m) for a rigid
    string; for an elastic one the gap until stretched, then min(gap, T / k) (m)."""
    e = string_gap(S, i, x)
    if law[i] == LAW_RIGID or e <= 0.0:
        return e
    return min(e, law_tension(law, S, i, x, v) / S[i][4])


@njit
def taut_guard(law: Any, S: Any, i: Any, k: Any, x: Any, v: Any, tm: Any) -> Any:
    """Guard of taut string i (k-th of the taut set), crossing zero downwards when it lets go:
    its tension per unit mass tm[k] (m/s^2, rigid) or its unclipped tension (N, a force law)."""
    if law[i] == LAW_RIGID:
        return tm[k]
    return law_tension(law, S, i, x, v)


@njit
def guard_eps_of(law: Any, S: Any, g: Any, i: Any, direction: Any) -> Any:
    """Round-off floor of a guard: gaps in m, rigid tensions per unit mass in m/s^2, elastic N."""
    row = S[i]
    if law[i] == LAW_RIGID:
        if direction < 0:
            return 1e-12 * g
        return 64 * EPS * (row[3] + max(abs(row[0]), abs(row[1]), abs(row[2])))
    return 1e-9 * row[4] * 1e-6 if direction < 0 else 64 * EPS * row[3]


@njit_inline
def guard_values(S: Any, law: Any, m: Any, active: Any, na: Any, taut: Any, f: Any, x: Any, v: Any,
                 acc: Any, tm: Any, ridx: Any, rtm: Any, out: Any) -> None:
    """Every string's guard value at one state (out[i] for string i; taut[i] != 0 for the taut
    ones); acc and tm[:na] hold the state's acceleration and taut tensions per unit mass after."""
    accel_into(S, law, m, active, na, f, x, v, acc, tm, ridx, rtm)
    guards_given_tensions(S, law, taut, x, v, tm, out)


@njit_inline
def guards_given_tensions(S: Any, law: Any, taut: Any, x: Any, v: Any, tm: Any, out: Any) -> None:
    """:func:`guard_values` when tm[:na] already holds the taut tensions per unit mass at (x, v)
    (an integrator's last evaluation was there)."""
    k = 0
    for i in range(len(out)):
        if taut[i]:
            out[i] = taut_guard(law, S, i, k, x, v, tm)
            k += 1
        else:
            out[i] = slack_guard(law, S, i, x, v)


@njit_inline
def peak_values(S: Any, law: Any, active: Any, na: Any, x: Any, v: Any, acc: Any, out: Any) -> None:
    """dT/dt of each taut string with a force law (out[k], ``active`` order; 0 for a rigid one): its
    downward zero is a tension maximum (not an event).  acc: the load's acceleration there."""
    for k in range(na):
        i = active[k]
        out[k] = 0.0 if law[i] == LAW_RIGID else law_tension_rate(law, S, i, x, v, acc)


@njit_inline
def step_tensions(S: Any, law: Any, m: Any, active: Any, na: Any, x: Any, v: Any, tm: Any, out: Any) -> None:
    """The taut strings' tensions (N) at a step end, as the peaks take them (out[k], ``active``
    order): m tm[k] for a rigid string (unclipped), T for a force law."""
    for k in range(na):
        i = active[k]
        out[k] = m * tm[k] if law[i] == LAW_RIGID else law_tension(law, S, i, x, v)


# ---------------------------------------------------------------------------- Python API
# The same functions as plain Python on the tuples of ``Strings``: each compiled function's own
# Python code, bound to globals in which the functions it calls are plain Python too (a plain
# function calling a compiled one would cross into compiled code on every call, with tuples).

def _plain_twins(*fns: Callable[..., Any]) -> dict[str, Callable[..., Any]]:
    scope = dict(globals())
    for fn in fns:
        py = plain(fn)
        scope[py.__name__] = types.FunctionType(py.__code__, scope, py.__name__, py.__defaults__, py.__closure__)
    return {plain(fn).__name__: scope[plain(fn).__name__] for fn in fns}


_py = _plain_twins(string_unit, string_gap, law_tension, law_tension_rate, _rigid_b, rigid_min_norm, accel_into,
                   slack_guard, taut_guard, guard_eps_of, wound_values)
_wound_values = _py['wound_values']
_unit = _py['string_unit']
_gap = _py['string_gap']
_law_tension = _py['law_tension']
_law_tension_rate = _py['law_tension_rate']
_rigid_b_py = _py['_rigid_b']
_rigid_min_norm = _py['rigid_min_norm']
_accel_into = _py['accel_into']
_slack_guard = _py['slack_guard']
_guard_eps = _py['guard_eps_of']


def dot(a: Sequence[float], b: Sequence[float]) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def unit(s: Strings, i: int, x: Sequence[float]) -> tuple[Vec, float]:
    """Outward unit vector of string i at the load, and the anchor-to-load distance (m)."""
    n = [0.0, 0.0, 0.0]
    r = _unit(s.rows, i, x, n)
    return n, r


def gap(s: Strings, i: int, x: Sequence[float]) -> float:
    """Distance minus rest length (m): <= 0 slack (rigid), > 0 stretched (elastic)."""
    return float(_gap(s.rows, i, x))


def elastic_tension(s: Strings, i: int, x: Sequence[float], v: Sequence[float]) -> float:
    """k e + c de/dt (N), unclipped (negative: it would push)."""
    return float(_law_tension(s.law, s.rows, i, x, v))


def elastic_activation(s: Strings, i: int, x: Sequence[float], v: Sequence[float]) -> float:
    """Crosses zero upwards when a slack elastic string starts pulling (m)."""
    return float(_slack_guard(s.law, s.rows, i, x, v))


def elastic_tension_rate(s: Strings, i: int, x: Sequence[float], v: Sequence[float], a: Sequence[float]) -> float:
    """dT/dt (N/s) of a taut elastic string, given the load's acceleration ``a``."""
    return float(_law_tension_rate(s.law, s.rows, i, x, v, a))


def rigid_tensions(s: Strings, f: Sequence[float], x: Sequence[float], v: Sequence[float],
                   active: Sequence[int], lcp: bool) -> dict[int, float]:
    """Tensions (N) of the strings in ``active``: the LCP over them if ``lcp``, else the
    minimum-norm solve of the taut set (every string pulling)."""
    if not active:
        return {}
    m = s.mass_kg
    if not lcp:
        T = [0.0] * len(active)
        _rigid_min_norm(s.rows, m, f, x, v, active, len(active), T)
        return {i: float(T[k]) for k, i in enumerate(active)}
    n = [0.0, 0.0, 0.0]
    ns, b = [], []
    for i in active:
        b.append(m * _rigid_b_py(s.rows, i, f, x, v, n))
        ns.append(list(n))
    tol = 1e-10 * (m * (abs(s.gravity_mps2) + max(abs(c) for c in b) / m + 1.0))
    T_lcp: Sequence[float] | None = None
    if len(active) <= 2:  # closed form on plain floats (a V's switch, a catch), else the general method
        T_lcp = solve_lcp_small([[dot(p, q) for q in ns] for p in ns], [-c for c in b], tol)
    if T_lcp is None:
        N = np.array(ns)
        T_lcp = solve_lcp_min_norm(N @ N.T, -np.array(b), tol).tolist()
    return {i: float(T_lcp[k]) for k, i in enumerate(active)}


def accel_tensions(s: Strings, f: Sequence[float], x: Sequence[float], v: Sequence[float],
                   active: Sequence[int]) -> tuple[Vec, Vec]:
    """Load acceleration (m/s^2) and the taut strings' tensions per unit mass (``active`` order)."""
    na = len(active)
    acc = [0.0, 0.0, 0.0]
    tm = [0.0] * na
    _accel_into(s.rows, s.law, s.mass_kg, active, na, f, x, v, acc, tm, [0] * na, [0.0] * na)
    return acc, tm


def guard_eps(s: Strings, i: int, direction: int) -> float:
    """Round-off floor of a guard: gaps in m, rigid tensions per unit mass in m/s^2, elastic N."""
    return float(_guard_eps(s.law, s.rows, s.gravity_mps2, i, direction))


#: t -> the strings at t (wound strings' rows at that instant, ``Strings.at``).
At = Callable[[float], Strings]


def _taut_guard_fn(s: Strings, f: Apparent, active: tuple[int, ...], k: int, at: At | None) -> GuardFn:
    i = active[k]
    if s.law[i] != LAW_RIGID:
        if at is not None:
            def g_law_at(t: float, x: Sequence[float], v: Sequence[float]) -> float:
                return float(_law_tension(s.law, at(t).rows, i, x, v))
            return g_law_at

        def g_law(t: float, x: Sequence[float], v: Sequence[float]) -> float:
            return float(_law_tension(s.law, s.rows, i, x, v))
        return g_law

    if at is not None:
        def g_at(t: float, x: Sequence[float], v: Sequence[float]) -> float:
            return accel_tensions(at(t), f(t, x, v), x, v, active)[1][k]
        return g_at

    def g(t: float, x: Sequence[float], v: Sequence[float]) -> float:
        return accel_tensions(s, f(t, x, v), x, v, active)[1][k]
    return g


def _slack_guard_fn(s: Strings, i: int, at: At | None) -> GuardFn:
    if at is not None:
        def g_at(t: float, x: Sequence[float], v: Sequence[float]) -> float:
            return float(_slack_guard(s.law, at(t).rows, i, x, v))
        return g_at

    def g(t: float, x: Sequence[float], v: Sequence[float]) -> float:
        return float(_slack_guard(s.law, s.rows, i, x, v))
    return g


def mode_guards(s: Strings, f: Apparent, active: tuple[int, ...], at: At | None = None) -> list[Guard]:
    """Every string's guard in the mode with taut set ``active`` (``at``: the strings at each
    instant when some are wound on a moving winch; their floors from ``s``)."""
    out: list[Guard] = []
    for i in range(s.n):
        if i in active:
            out.append(Guard(i, -1, _taut_guard_fn(s, f, active, active.index(i), at), guard_eps(s, i, -1)))
        else:
            out.append(Guard(i, +1, _slack_guard_fn(s, i, at), guard_eps(s, i, +1)))
    return out


def peak_guards(s: Strings, f: Apparent, active: tuple[int, ...], at: At | None = None,
                ) -> list[tuple[int, GuardFn]]:
    """dT/dt of each taut string with a force law: its downward zero is a tension maximum (not an event)."""
    laws = [i for i in active if s.law[i] != LAW_RIGID]
    if not laws:
        return []
    memo: list[object] = [None, None]  # every string's rate at one state shares one acceleration

    def strings(t: float) -> Strings:
        return s if at is None else at(t)

    def accel(t: float, x: Sequence[float], v: Sequence[float]) -> Vec:
        key = (t, *x, *v)
        if key != memo[0]:
            memo[0], memo[1] = key, accel_tensions(strings(t), f(t, x, v), x, v, active)[0]
        a: Vec = memo[1]  # type: ignore[assignment]
        return a

    out: list[tuple[int, GuardFn]] = []
    for i in laws:
        def g(t: float, x: Sequence[float], v: Sequence[float], i: int = i) -> float:
            return float(_law_tension_rate(s.law, strings(t).rows, i, x, v, accel(t, x, v)))
        out.append((i, g))
    return out
