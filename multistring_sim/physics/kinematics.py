"""Kinematics of the support frame, as the load's equations of motion need them.

Everything is expressed in the (moving) support frame, SI units:

* ``linear_accel_mps2`` -- kinematic acceleration of the support-frame origin (gravity not
  included), as on ``support/accel``;
* ``angular_velocity_rps`` / ``angular_accel_rps2`` -- of the frame, about its own axes;
* ``gravity_mps2`` -- the gravity vector seen in the frame: ``(0, 0, -g)`` when level, tilted
  by the frame's roll and pitch otherwise.

The specific force an IMU at the origin measures is ``linear_accel - gravity`` (+g up at rest).
In the support frame the load of mass m at ``x`` with velocity ``v`` feels, per unit mass,

    f_app(x, v) = gravity - a0 - dw/dt x x - 2 w x v - w x (w x x)

plus the string forces.  A ``SupportMotion`` gives a ``SupportState`` at any time and says where
(``breakpoints_s``) the motion is not smooth, so the integrator can restart exactly there.
"""

from __future__ import annotations

import bisect
import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from enum import IntEnum
from typing import ClassVar, Protocol, runtime_checkable

import numpy as np

from ..errors import ConfigError

Vec3 = tuple[float, float, float]
ZERO3: Vec3 = (0.0, 0.0, 0.0)
STANDARD_GRAVITY_MPS2 = 9.81  # the thesis's value; configs may set another


@dataclass(frozen=True)
class SupportState:
    """The support frame's kinematics at one instant (support frame, SI)."""

    linear_accel_mps2: Vec3 = ZERO3
    angular_velocity_rps: Vec3 = ZERO3
    angular_accel_rps2: Vec3 = ZERO3
    gravity_mps2: Vec3 = (0.0, 0.0, -STANDARD_GRAVITY_MPS2)

    @property
    def specific_force_mps2(self) -> Vec3:
        """What an IMU at the origin reads: ``a0 - gravity`` (+g up when level and at rest)."""
        a, g = self.linear_accel_mps2, self.gravity_mps2
        return (a[0] - g[0], a[1] - g[1], a[2] - g[2])

    @property
    def is_rotating(self) -> bool:
        w, dw = self.angular_velocity_rps, self.angular_accel_rps2
        return bool(w[0] or w[1] or w[2] or dw[0] or dw[1] or dw[2])

    def apparent_accel_mps2(self, x: Sequence[float], v: Sequence[float]) -> Vec3:
        """Per-unit-mass non-string force on a load at ``x`` moving at ``v`` (support frame)."""
        g, a = self.gravity_mps2, self.linear_accel_mps2
        fx, fy, fz = g[0] - a[0], g[1] - a[1], g[2] - a[2]
        w, dw = self.angular_velocity_rps, self.angular_accel_rps2
        if w[0] or w[1] or w[2] or dw[0] or dw[1] or dw[2]:
            wx = _cross(w, x)
            t1 = _cross(dw, x)
            t2 = _cross(w, v)
            t3 = _cross(w, wx)
            fx -= t1[0] + 2.0 * t2[0] + t3[0]
            fy -= t1[1] + 2.0 * t2[1] + t3[1]
            fz -= t1[2] + 2.0 * t2[2] + t3[2]
        return (fx, fy, fz)


def _cross(a: Sequence[float], b: Sequence[float]) -> Vec3:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


class Steadiness(IntEnum):
    """How a support motion varies, as far as the core can exploit it (larger = steadier).

    A motion declares it as a class attribute ``steadiness`` (see :class:`SupportMotion`);
    :func:`steadiness_of` reads it, ``VARYING`` when absent.
    """

    #: Anything (the default): the core integrates and scans as needed.
    VARYING = 0
    #: ``state(t)`` is the same at every time between consecutive breakpoints (a constant
    #: acceleration, a constant rotation): a load held still by three taut strings stays held
    #: until the next breakpoint, so the core skips straight to it.
    PIECEWISE_CONSTANT = 1
    #: Never moves and stays level (gravity along -z, no acceleration, no rotation): also the
    #: exact elliptic-function flow of a load on one string applies.
    AT_REST_LEVEL = 2


@runtime_checkable
class SupportMotion(Protocol):
    """A source of support-frame kinematics.

    Required: ``state(t_s)`` and ``breakpoints_s(t0_s, t1_s)``.  Optional capability: a class
    attribute ``steadiness: ClassVar[Steadiness]`` declaring how steady the motion is (it lets
    the core use closed-form flows and skip rest scans; read it with :func:`steadiness_of`).
    A motion that does not declare it is ``Steadiness.VARYING``.
    """

    def state(self, t_s: float) -> SupportState:
        """The support's kinematics at time ``t_s``."""
        ...

    def breakpoints_s(self, t0_s: float, t1_s: float) -> Sequence[float]:
        """Sorted times in the open interval (t0_s, t1_s) where the motion is not smooth."""
        ...


def steadiness_of(motion: object) -> Steadiness:
    """The steadiness ``motion`` declares (:class:`SupportMotion`), ``VARYING`` if none."""
    value = getattr(motion, 'steadiness', Steadiness.VARYING)
    return value if isinstance(value, Steadiness) else Steadiness.VARYING


@dataclass(frozen=True)
class FixedSupport:
    """A support at rest, level, under gravity ``g`` (m/s^2) along -z."""

    gravity_mps2: float = STANDARD_GRAVITY_MPS2
    #: The support never moves and stays level (the core may then use closed-form flows).
    steadiness: ClassVar[Steadiness] = Steadiness.AT_REST_LEVEL

    def state(self, t_s: float) -> SupportState:
        return _fixed_state(self.gravity_mps2)

    def breakpoints_s(self, t0_s: float, t1_s: float) -> Sequence[float]:
        return ()


@dataclass(frozen=True)
class FunctionSupport:
    """Support kinematics from analytic functions of time.

    ``linear_accel`` (and optionally ``angular_velocity``, ``angular_accel``, ``gravity``) map
    ``t_s`` to a 3-vector in the support frame.  ``breaks_s`` lists the times where any of them
    is not smooth (a sudden stop, the end of a ramp).
    """

    linear_accel: Callable[[float], Sequence[float]]
    angular_velocity: Callable[[float], Sequence[float]] | None = None
    angular_accel: Callable[[float], Sequence[float]] | None = None
    gravity: Callable[[float], Sequence[float]] | None = None
    gravity_mps2: float = STANDARD_GRAVITY_MPS2
    breaks_s: tuple[float, ...] = ()

    def state(self, t_s: float) -> SupportState:
        a = _v3(self.linear_accel(t_s))
        w = _v3(self.angular_velocity(t_s)) if self.angular_velocity else ZERO3
        dw = _v3(self.angular_accel(t_s)) if self.angular_accel else ZERO3
        g = _v3(self.gravity(t_s)) if self.gravity else (0.0, 0.0, -self.gravity_mps2)
        return SupportState(a, w, dw, g)

    def breakpoints_s(self, t0_s: float, t1_s: float) -> Sequence[float]:
        return tuple(b for b in sorted(self.breaks_s) if t0_s < b < t1_s)


def _v3(v: Sequence[float]) -> Vec3:
    return (float(v[0]), float(v[1]), float(v[2]))


@functools.lru_cache(maxsize=64)
def _fixed_state(g_mps2: float) -> SupportState:
    return SupportState(gravity_mps2=(0.0, 0.0, -g_mps2))


@dataclass
class SampledSupport:
    """Support kinematics from a stream of stamped samples.

    Interpolation: piecewise linear in time between consecutive samples, for every component
    (acceleration, angular velocity, angular acceleration, gravity direction); before the first
    sample and after the last one the nearest sample is held.  Every sample time is a
    breakpoint (the interpolant's kinks), so the integrator never steps across one.  Samples
    must arrive in strictly increasing time; ``append`` refuses anything else and any non-finite
    value (the caller counts what it drops).
    """

    gravity_mps2: float = STANDARD_GRAVITY_MPS2
    _t: list[float] = field(default_factory=list)
    _rows: list[tuple[float, ...]] = field(default_factory=list)
    #: The interpolation interval last used: (t0, t1, row at t0, slope per s).
    _segment: tuple[float, float, tuple[float, ...], tuple[float, ...]] | None = None
    #: The gravity of that interval when it is level and constant there (the fast path), else None.
    _level: Vec3 | None = None

    def append(self, t_s: float, state: SupportState) -> None:
        row = (*state.linear_accel_mps2, *state.angular_velocity_rps, *state.angular_accel_rps2,
               *state.gravity_mps2)
        if not (math.isfinite(t_s) and all(math.isfinite(c) for c in row)):
            raise ConfigError('support sample', (t_s, row), 'finite time and components')
        if self._t and t_s <= self._t[-1]:
            raise ConfigError('support sample t_s', t_s, f'a time after the last sample {self._t[-1]}')
        self._t.append(float(t_s))
        self._rows.append(tuple(float(c) for c in row))

    def __len__(self) -> int:
        return len(self._t)

    @property
    def last_t_s(self) -> float | None:
        return self._t[-1] if self._t else None

    def discard_before(self, t_s: float) -> None:
        """Forget samples no longer needed for times >= t_s (keeps one at or before t_s)."""
        k = bisect.bisect_right(self._t, t_s) - 1
        if k > 0:
            del self._t[:k]
            del self._rows[:k]
            self._segment = None

    def state(self, t_s: float) -> SupportState:
        if not self._t:
            return SupportState(gravity_mps2=(0.0, 0.0, -self.gravity_mps2))
        seg = self._segment
        if seg is not None and seg[0] <= t_s < seg[1]:
            t0, r0, slope = seg[0], seg[2], seg[3]
            level = self._level
        else:
            k = bisect.bisect_right(self._t, t_s)
            if k == 0 or k == len(self._t):
                row = self._rows[0] if k == 0 else self._rows[-1]
                return SupportState(row[0:3], row[3:6], row[6:9], row[9:12])  # type: ignore[arg-type]
            t0, t1 = self._t[k - 1], self._t[k]
            r0, r1 = self._rows[k - 1], self._rows[k]
            inv = 1.0 / (t1 - t0)
            slope = tuple((b - a) * inv for a, b in zip(r0, r1, strict=True))
            self._segment = (t0, t1, r0, slope)
            # Not rotating, gravity constant over the interval: only the acceleration varies.
            level = (r0[9], r0[10], r0[11]) if not any((*r0[3:9], *slope[3:12])) else None
            self._level = level
        dt = t_s - t0
        if level is not None:
            return SupportState((r0[0] + slope[0] * dt, r0[1] + slope[1] * dt, r0[2] + slope[2] * dt),
                                ZERO3, ZERO3, level)
        v = [a + s * dt for a, s in zip(r0, slope, strict=True)]
        return SupportState((v[0], v[1], v[2]), (v[3], v[4], v[5]), (v[6], v[7], v[8]), (v[9], v[10], v[11]))

    def breakpoints_s(self, t0_s: float, t1_s: float) -> Sequence[float]:
        lo = bisect.bisect_right(self._t, t0_s)
        hi = bisect.bisect_left(self._t, t1_s)
        return self._t[lo:hi]


def gravity_in_frame(roll_rad: float, pitch_rad: float, g_mps2: float = STANDARD_GRAVITY_MPS2) -> Vec3:
    """Gravity expressed in a frame rolled then pitched (ZYX Euler, yaw irrelevant): R^T (0,0,-g)."""
    sr, cr = math.sin(roll_rad), math.cos(roll_rad)
    sp, cp = math.sin(pitch_rad), math.cos(pitch_rad)
    return (g_mps2 * sp, -g_mps2 * sr * cp, -g_mps2 * cr * cp)


def as_array(v: Sequence[float]) -> np.ndarray:
    return np.asarray(v, dtype=float).reshape(3)
