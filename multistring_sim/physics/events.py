"""The one crossing detector and root locator of every stepping path.

A mode's guards (``forces.mode_guards``) are checked at the end of each integrator step, whichever
stepper took it: the compiled segment loop (``kernel.py``) calls :func:`scan_guards` on arrays,
the scipy path (scipy's compiled DOP853 without dense output, or DOP853 with it) goes through
:class:`CrossingDetector`, which calls the same function.  Its rules:

* a guard that starts on its surface (|g| <= eps: a string just released or just caught) is
  *unarmed*: it must be seen off its surface, on its far side beyond eps, before a crossing
  counts; one that ends a step beyond eps on its event side without having been seen off it is
  *unseen* (a whole excursion may fit in one step) and the step must be looked inside
  (:func:`look_inside`, at 15 inner points);
* an armed guard *crosses* when it goes from <= 0 to > 0 (direction +1) or from >= 0 to < 0
  (direction -1) over the step (:func:`crosses`);
* a peak guard (dT/dt of an elastic string) going from > 0 to <= 0 marks a tension maximum
  (:func:`is_maximum`, :func:`scan_peaks`).

The locator (:func:`locate`) puts the crossing on the dense output with Brent's method (scipy's
``brentq``, Brent 1973, as ``scipy/optimize/Zeros/brentq.c``) and then narrows it on the grid of
doubles to the first representable time on the far side: the time it returns has the guard on
its far side, the double just before it has not (this matters where the support motion jumps
and the guard with it: the state handled there has really crossed).

The functions on arrays and functions are compiled (``jit.njit``; those taking a function are
inlined into their compiled caller, see ``jit.njit_inline``); the Python classes below call
their plain-Python form (``jit.plain``) with Python guard functions.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from .forces import EPS, Guard, GuardFn
from .jit import njit, njit_inline, on_warm_up, plain

#: The dense output of one step: t -> [x, y, z, vx, vy, vz].
Dense = Callable[[float], npt.NDArray[np.float64]]
#: h(t, hargs) -> the guard's value at t (the function :func:`locate` finds the crossing of).
Hfn = Callable[[float, Any], float]

#: scan_guards flags: nothing to see, an armed guard crossed, an unarmed one ends on its event side.
NOTHING, CROSSED, UNSEEN = 0, 1, 2
#: Inner points at which a step is looked inside for an unseen guard's excursion: j/16, j = 1..15.
INSIDE_POINTS = 15
#: Brent's tolerances (scipy's brentq: xtol absolute, rtol relative, maxiter).
BRENT_RTOL = 1e-15
BRENT_MAXITER = 200
#: Bound on the bisection of the last bracket on the grid of doubles (53 halvings reach one ulp
#: from any bracket within a binade; more only across many binades).
GRID_BISECTIONS = 128


@njit
def crosses(direction: int, g_old: float, g_new: float) -> bool:
    """An armed guard crossed over the step: <= 0 to > 0 (direction +1), >= 0 to < 0 (-1)."""
    if direction > 0:
        return g_old <= 0.0 < g_new
    return g_old >= 0.0 > g_new


@njit
def is_maximum(p_old: float, p_new: float) -> bool:
    """A peak guard (dT/dt) went from > 0 to <= 0: a tension maximum inside the step."""
    return p_old > 0.0 >= p_new


@njit
def scan_guards(g_old: Any, g_new: Any, armed: Any, eps: Any, direction: Any, flags_out: Any) -> int:
    """The guards at a step end against the rules of the module doc, guard by guard: flags_out[k]
    = NOTHING, CROSSED or UNSEEN; armed[k] set once guard k is seen off its surface on its far
    side.  Returns how many need attention.  Arrays (compiled) or sequences (plain Python)."""
    count = 0
    for k in range(len(g_new)):
        gn = g_new[k]
        d = direction[k]
        flag = NOTHING
        if not armed[k]:
            if -d * gn > eps[k]:
                armed[k] = True
            elif d * gn > eps[k]:
                flag = UNSEEN
        elif crosses(d, g_old[k], gn):
            flag = CROSSED
        flags_out[k] = flag
        if flag != NOTHING:
            count += 1
    return count


@njit
def scan_peaks(p_old: Any, p_new: Any, flags_out: Any) -> int:
    """Peak guards through a maximum over the step (flags_out[k] 1, else 0); how many."""
    count = 0
    for k in range(len(p_new)):
        flags_out[k] = 1 if is_maximum(p_old[k], p_new[k]) else 0
        count += flags_out[k]
    return count


@njit_inline
def look_inside(h: Hfn, hargs: Any, t0: float, t1: float, direction: int, eps: float) -> tuple[bool, float, float]:
    """An unseen guard: the last of the 15 inner points t0 + j/16 (t1 - t0) where it is off its
    surface on its far side, (True, t, g) -- the crossing is after it -- or (False, t0, 0)."""
    found = False
    t_lo = t0
    g_lo = 0.0
    for j in range(1, INSIDE_POINTS + 1):
        tt = t0 + (j / (INSIDE_POINTS + 1.0)) * (t1 - t0)
        val = h(tt, hargs)
        if -direction * val > eps:
            found = True
            t_lo = tt
            g_lo = val
    return found, t_lo, g_lo


@njit
def _far_side(val: float, positive: bool) -> bool:
    """val is strictly on the far side (zero is not): > 0 when the far side is positive."""
    return val != 0.0 and (val > 0.0) == positive


@njit
def _narrow(near: float, far: float, t: float, val: float, positive: bool) -> tuple[float, float]:
    """The bracket (near: not on the far side, far: on it) with one more evaluation inside it."""
    if near < t < far or far < t < near:
        if _far_side(val, positive):
            return near, t
        return t, far
    return near, far


@njit
def _brent_iter(xpre: float, xcur: float, xblk: float, fpre: float, fcur: float, fblk: float, spre: float,
                scur: float, xtol: float, rtol: float,
                ) -> tuple[float, float, float, float, float, float, float, float, bool]:
    """One pass of scipy's brentq loop (brentq.c) up to its next evaluation: the new state and
    whether it converged (then xcur is the root); else f is to be evaluated at the new xcur."""
    if fpre != 0.0 and fcur != 0.0 and (math.copysign(1.0, fpre) != math.copysign(1.0, fcur)):
        xblk, fblk = xpre, fpre
        spre = scur = xcur - xpre
    if abs(fblk) < abs(fcur):
        xpre, xcur, xblk = xcur, xblk, xcur
        fpre, fcur, fblk = fcur, fblk, fcur
    delta = (xtol + rtol * abs(xcur)) / 2
    sbis = (xblk - xcur) / 2
    if fcur == 0.0 or abs(sbis) < delta:
        return xpre, xcur, xblk, fpre, fcur, fblk, spre, scur, True
    if abs(spre) > delta and abs(fcur) < abs(fpre):
        if xpre == xblk:  # interpolate
            stry = -fcur * (xcur - xpre) / (fcur - fpre)
        else:  # extrapolate
            dpre = (fpre - fcur) / (xpre - xcur)
            dblk = (fblk - fcur) / (xblk - xcur)
            stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
        if 2 * abs(stry) < min(abs(spre), 3 * abs(sbis) - delta):  # good short step
            spre, scur = scur, stry
        else:  # bisect
            spre = scur = sbis
    else:  # bisect
        spre = scur = sbis
    xpre, fpre = xcur, fcur
    xcur += scur if abs(scur) > delta else (delta if sbis > 0 else -delta)
    return xpre, xcur, xblk, fpre, fcur, fblk, spre, scur, False


@njit_inline
def locate(h: Hfn, hargs: Any, t0: float, t1: float, g0: float) -> float:
    """The first time in [t0, t1] at which h(t, hargs) is on its far side (the side of h(t1)).

    t0 when g0 (the guard at t0) is 0 or h(t0) is already on h(t1)'s side, t1 when h(t1) = 0;
    else Brent's method on [t0, t1] (scipy's brentq with xtol = 4 eps max(1, |t1|), rtol 1e-15,
    200 iterations), every evaluation narrowing a bracket (near: not on the far side, far: on
    it), then that bracket bisected on the grid of doubles until near and far are neighbours:
    far is returned.
    """
    if g0 == 0.0:
        return t0
    h1 = h(t1, hargs)
    if h1 == 0.0:
        return t1
    positive = h1 > 0.0
    h0 = h(t0, hargs)
    if (h0 > 0.0) == positive:
        return t0
    near, far = t0, t1
    xtol = 4 * EPS * max(1.0, abs(t1))
    xpre, xcur, xblk, fpre, fcur, fblk, spre, scur = t0, t1, 0.0, h0, h1, 0.0, 0.0, 0.0
    for _ in range(BRENT_MAXITER if h0 != 0.0 else 0):
        xpre, xcur, xblk, fpre, fcur, fblk, spre, scur, done = _brent_iter(
            xpre, xcur, xblk, fpre, fcur, fblk, spre, scur, xtol, BRENT_RTOL)
        if done:
            break
        fcur = h(xcur, hargs)
        near, far = _narrow(near, far, xcur, fcur, positive)
    for _ in range(GRID_BISECTIONS):
        mid = near + 0.5 * (far - near)
        if mid == near or mid == far:  # noqa: SIM109 - numba: no tuple membership
            break
        near, far = _narrow(near, far, mid, h(mid, hargs), positive)
    return far


def _on_dense(t: float, hargs: tuple[GuardFn, Dense]) -> float:
    """A Python guard on a step's dense output (the scipy path's h for :func:`locate`)."""
    g, dense = hargs
    y = dense(t).tolist()
    return g(t, y[:3], y[3:])


_scan_guards = plain(scan_guards)
_scan_peaks = plain(scan_peaks)
_look_inside = plain(look_inside)
_locate = plain(locate)


@dataclass
class Scan:
    """What the detector saw at one step end."""

    values: list[float]
    crossed: list[int] = field(default_factory=list)  # armed guards that crossed (indices)
    unseen: list[int] = field(default_factory=list)   # unarmed guards ending on the event side
    maxima: list[int] = field(default_factory=list)   # peak guards through a maximum
    peak_values: list[float] = field(default_factory=list)

    @property
    def attention(self) -> bool:
        return bool(self.crossed or self.unseen or self.maxima)


class CrossingDetector:
    """Arming and crossing of a mode's guards over a sequence of step ends (see module doc)."""

    def __init__(self, guards: Sequence[Guard], peaks: Sequence[tuple[int, GuardFn]],
                 t: float, x: Sequence[float], v: Sequence[float]) -> None:
        self.guards = list(guards)
        self.peaks = list(peaks)
        self.g_old = [gd.fn(t, x, v) for gd in self.guards]
        self.armed = [abs(val) > gd.eps for val, gd in zip(self.g_old, self.guards, strict=True)]
        self.p_old = [g(t, x, v) for _, g in self.peaks]
        self._eps = [gd.eps for gd in self.guards]
        self._direction = [gd.direction for gd in self.guards]
        self._flags = [NOTHING] * len(self.guards)
        self._peak_flags = [0] * len(self.peaks)

    def scan(self, t: float, x: Sequence[float], v: Sequence[float]) -> Scan:
        """Evaluate every guard at a step end (:func:`scan_guards`); arms the guards seen off
        their surface."""
        out = Scan([gd.fn(t, x, v) for gd in self.guards])
        flags = self._flags
        if _scan_guards(self.g_old, out.values, self.armed, self._eps, self._direction, flags):
            out.crossed = [k for k, f in enumerate(flags) if f == CROSSED]
            out.unseen = [k for k, f in enumerate(flags) if f == UNSEEN]
        if self.peaks:
            out.peak_values = [g(t, x, v) for _, g in self.peaks]
            if _scan_peaks(self.p_old, out.peak_values, self._peak_flags):
                out.maxima = [k for k, f in enumerate(self._peak_flags) if f]
        return out

    def accept(self, scan: Scan) -> None:
        """The step ends here (no event in it): its values become the next step's start."""
        self.g_old = scan.values
        if self.peaks:
            self.p_old = scan.peak_values

    def look_inside(self, k: int, dense: Dense, t0: float, t1: float) -> tuple[float, float] | None:
        """An unseen guard: the last of 15 inner points where it is off its surface on its far
        side (t, g) -- the crossing is after it -- or None if it never was (it is armed now)."""
        gd = self.guards[k]
        found, t_in, g_in = _look_inside(_on_dense, (gd.fn, dense), t0, t1, gd.direction, gd.eps)
        self.armed[k] = True
        return (t_in, g_in) if found else None


def first_event(det: CrossingDetector, scan: Scan, dense: Dense, t0: float, t1: float,
                ) -> tuple[float, int] | float | None:
    """The earliest located event of a step with attention: (t, guard index), a shorter step
    (float) to retry with when an unseen guard's excursion was not found inside, or None."""
    hit: tuple[float, int] | None = None
    starts = [(k, t0, det.g_old[k]) for k in scan.crossed]
    for k in scan.unseen:
        inside = det.look_inside(k, dense, t0, t1)
        if inside is None:
            if t1 - t0 > 1e-12 * max(1.0, abs(t1)):
                return float(t1 - t0) / 16.0
            inside = (t0, 0.0)  # it really left its surface the wrong way: the event is at the start
        starts.append((k, inside[0], inside[1]))
    for k, t_lo, g_lo in starts:
        gd = det.guards[k]
        if not crosses(gd.direction, g_lo, scan.values[k]):
            continue
        t_hit = float(_locate(_on_dense, (gd.fn, dense), t_lo, t1, g_lo))
        if hit is None or t_hit < hit[0]:
            hit = (t_hit, k)
    return hit


def located_maxima(det: CrossingDetector, scan: Scan, dense: Dense, t0: float, t1: float) -> list[tuple[int, float]]:
    """(string, time) of each tension maximum inside the step (peak guards through zero)."""
    out = []
    for k in scan.maxima:
        i, g = det.peaks[k]
        out.append((i, float(_locate(_on_dense, (g, dense), t0, t1, det.p_old[k]))))
    return out


def _warm_up() -> None:
    """Compile (or load) the scalar functions the Python detector calls (the compiled kernel
    compiles the rest as part of its own loop)."""
    _brent_iter(0.0, 1.0, 0.0, -1.0, 1.0, 0.0, 0.0, 0.0, 1e-15, 1e-15)
    _narrow(0.0, 1.0, 0.5, 1.0, True)
    crosses(1, -1.0, 1.0)
    is_maximum(1.0, -1.0)


on_warm_up('events', _warm_up)
