"""The one crossing detector and root locator of every stepping path.

A mode's guards (``forces.mode_guards``) are checked at the end of each integrator step by
:class:`CrossingDetector`, whichever stepper took it (scipy's compiled DOP853 without dense
output, or DOP853 with it; a compiled stepper of issue 11 plugs in the same way: call
:meth:`CrossingDetector.scan` at each step end).  Its rules:

* a guard that starts on its surface (|g| <= eps: a string just released or just caught) is
  *unarmed*: it must be seen off its surface, on its far side beyond eps, before a crossing
  counts; one that ends a step beyond eps on its event side without having been seen off it is
  *unseen* (a whole excursion may fit in one step) and the step must be looked inside;
* an armed guard *crosses* when it goes from <= 0 to > 0 (direction +1) or from >= 0 to < 0
  (direction -1) over the step;
* a peak guard (dT/dt of an elastic string) going from > 0 to <= 0 marks a tension maximum.

The locator puts the crossing on the dense output with Brent's method and then moves it to the
first representable time where the guard really is on its far side (:func:`locate`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from .forces import EPS, Guard, GuardFn

#: The dense output of one step: t -> [x, y, z, vx, vy, vz].
Dense = Callable[[float], np.ndarray]
#: Points at which a step is looked inside for an unseen guard's excursion.
_INSIDE = np.linspace(0.0, 1.0, 17)[1:-1]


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

    def scan(self, t: float, x: Sequence[float], v: Sequence[float]) -> Scan:
        """Evaluate every guard at a step end; arms the guards seen off their surface."""
        out = Scan([gd.fn(t, x, v) for gd in self.guards])
        for k, gd in enumerate(self.guards):
            gn, d = out.values[k], gd.direction
            if not self.armed[k]:
                if -d * gn > gd.eps:
                    self.armed[k] = True
                elif d * gn > gd.eps:
                    out.unseen.append(k)
            elif (d > 0 and self.g_old[k] <= 0.0 < gn) or (d < 0 and self.g_old[k] >= 0.0 > gn):
                out.crossed.append(k)
        if self.peaks:
            out.peak_values = [g(t, x, v) for _, g in self.peaks]
            out.maxima = [k for k, (po, pn) in enumerate(zip(self.p_old, out.peak_values, strict=True))
                          if po > 0.0 >= pn]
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
        found = None
        for frac in _INSIDE:
            tt = t0 + frac * (t1 - t0)
            yy = dense(tt).tolist()
            val = gd.fn(tt, yy[:3], yy[3:])
            if -gd.direction * val > gd.eps:
                found = (tt, val)
        self.armed[k] = True
        return found


def locate(g: GuardFn, dense: Dense, t0: float, t1: float, g0: float) -> float:
    """The first time in [t0, t1] at which the guard is on its far side (Brent, then ulps).

    Brent's root may sit a few ulps before the crossing; the event is then moved to the first
    representable time past it, so the state handled there has really crossed (this matters
    where the support motion jumps and the guard with it).
    """
    def h(t: float) -> float:
        y = dense(t).tolist()
        return g(t, y[:3], y[3:])
    if g0 == 0.0:
        return t0
    h1 = h(t1)
    if h1 == 0.0:
        return t1
    sign1 = h1 > 0.0
    if (h(t0) > 0.0) == sign1:
        return t0
    t = root(h, t0, t1)
    step = EPS * max(1.0, abs(t))
    for _ in range(64):
        if t >= t1:
            return t1
        val = h(t)
        if val != 0.0 and (val > 0.0) == sign1:
            return t
        t = min(t1, t + step)
        step *= 2.0
    return t1


def root(h: Callable[[float], float], t0: float, t1: float) -> float:
    """Brent's root of h on [t0, t1] (a sign change) to round-off in t."""
    return float(brentq(h, t0, t1, xtol=4 * EPS * max(1.0, abs(t1)), rtol=1e-15, maxiter=200))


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
        gn = scan.values[k]
        if not ((gd.direction > 0 and g_lo <= 0.0 < gn) or (gd.direction < 0 and g_lo >= 0.0 > gn)):
            continue
        t_hit = locate(gd.fn, dense, t_lo, t1, g_lo)
        if hit is None or t_hit < hit[0]:
            hit = (t_hit, k)
    return hit


def located_maxima(det: CrossingDetector, scan: Scan, dense: Dense, t0: float, t1: float) -> list[tuple[int, float]]:
    """(string, time) of each tension maximum inside the step (peak guards through zero)."""
    out = []
    for k in scan.maxima:
        i, g = det.peaks[k]
        out.append((i, locate(g, dense, t0, t1, det.p_old[k])))
    return out
