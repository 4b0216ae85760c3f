"""Support-motion profiles from a scenario's ``support:`` mapping.

``build_support(spec, gravity_mps2)`` turns the YAML mapping into a motion source (a
:class:`~multistring_sim.physics.kinematics.SupportMotion` that also gives topic samples, see
:mod:`multistring_sim.motion.sample`).  Axes: support frame x forward, y left, z up (REP-103);
the thesis's X is our x, its Y our z, its lateral Z (to the right) our -y.  Every vector key is
a list ``[x, y, z]`` in the support frame.

The translational profiles keep the support level (no rotation); they are at rest before
``t = 0`` and start there (``t = 0`` is a breakpoint when an interval straddles it).  Each also
gives the support's own velocity and position relative to where it was at ``t = 0``, in closed
form (``velocity_mps(t)``, ``position_m(t)``).

Keys, by ``support.profile``:

``fixed`` (the default)
    no other keys: the support is at rest and level.
``constant``
    ``accel_mps2`` [x, y, z] -- a constant acceleration from ``t = 0`` on.
``ramp``
    the thesis's ramp (Sec. III: X'' = 2t, Z'' = 4t): acceleration = ``rate_mps3`` * t.
    ``rate_mps3`` [x, y, z]; optional ``until_s`` (> 0): the ramp ends there and then, by
    ``after`` (default ``hold``), the acceleration either holds its last value
    ``rate_mps3 * until_s`` (``hold``) or drops to zero, the support coasting at the velocity
    it had reached (``zero``).  ``until_s`` is a breakpoint.
``sine``
    acceleration_i = ``amplitude_mps2``_i * sin(2 pi t / ``period_s``_i + ``phase_rad``_i) for
    t >= 0.  ``amplitude_mps2`` [x, y, z]; ``period_s`` a number or [x, y, z] (> 0);
    ``phase_rad`` a number or [x, y, z] (default 0).
``sudden_stop``
    the thesis's jump-making motion (Ch. II, the driven 2-pendulum's "Evaluation of Results",
    Figs 95 and 100: "a sudden stop to a motion that was previously under the effect of
    variable acceleration"; the thesis drove its support from recorded data, so the shape
    below is ours).  Phases, from
    ``start_s`` (default 0):

    1. build-up over ``build_s``: a variable acceleration
       a(tau) = (2 V / build_s) sin^2(pi tau / build_s), which brings the support from rest to
       the velocity V = ``cruise_velocity_mps`` [x, y, z] (horizontal as in Fig. 95, or with a
       vertical part as in Fig. 100) smoothly, the acceleration starting and ending at zero;
    2. an optional coast at constant velocity V for ``coast_s`` (default 0);
    3. the stop: a constant deceleration -V / ``stop_duration_s`` brings the support to rest
       over ``stop_duration_s`` (short: "violent");
    4. rest: zero acceleration and zero velocity from then on, so a load thrown into free
       flight by the stop follows an exact parabola in the support frame.

    Breakpoints: the start and end of every phase, the stop's start and end included.
    Example that makes the thesis's V (alpha 10 deg, drop 1 m) jump: ``cruise_velocity_mps:
    [1.0, 0.0, 1.0]``, ``build_s: 3.0`` (peak 0.67 m/s^2, below g tan(alpha): the load stays at
    rest), ``coast_s: 0.5``, ``stop_duration_s: 0.05`` (20 m/s^2, twice g, upward on the load):
    free flight from the stop's start (tests/test_motion_jump.py).
``regular_wave``, ``irregular_sea``
    vessel motion, see :mod:`multistring_sim.motion.waves` and
    :mod:`multistring_sim.motion.irregular`.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from ..errors import ConfigError
from ..physics.kinematics import (
    MOTION_LINEAR,
    MOTION_SIN2,
    MOTION_SINE,
    Steadiness,
    SupportState,
    evaluate_state,
    interior_time_s,
    level_row,
    linear_params,
)
from ._spec import Spec, Vec3, check_number, check_vec3
from .sample import IDENTITY_XYZW, MotionSample, MotionSource, sample_from_state

ZERO3: Vec3 = (0.0, 0.0, 0.0)


def _add(a: Vec3, b: Vec3) -> Vec3:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def _scale(k: float, a: Vec3) -> Vec3:
    return (k * a[0], k * a[1], k * a[2])


@dataclass(frozen=True)
class _Level:
    """Base of the level (non-rotating) profiles: subclasses give their pieces, each a compiled
    form (:mod:`multistring_sim.physics.kinematics`), by ``_piece(t_s)`` -- the piece holding at
    ``t_s`` by the profile's conventions at its breakpoints.  ``state`` evaluates that piece,
    ``compiled(t0_s, t1_s)`` gives the piece holding inside the interval: one formula."""

    gravity_mps2: float

    @property
    def gravity_vector_mps2(self) -> Vec3:
        return (0.0, 0.0, -self.gravity_mps2)

    def _piece(self, t_s: float) -> tuple[int, np.ndarray]:  # pragma: no cover - overridden
        raise NotImplementedError

    @functools.cached_property
    def _rest(self) -> np.ndarray:
        """The piece at rest: no acceleration (before the start, after a stop)."""
        return linear_params(level_row(ZERO3, self.gravity_mps2))

    def _constant(self, accel_mps2: Vec3) -> np.ndarray:
        return linear_params(level_row(accel_mps2, self.gravity_mps2))

    def linear_accel_mps2(self, t_s: float) -> Vec3:
        return self.state(t_s).linear_accel_mps2

    def _breaks(self) -> tuple[float, ...]:
        return (0.0,)

    def state(self, t_s: float) -> SupportState:
        kind, params = self._piece(t_s)
        return evaluate_state(kind, params, t_s)

    def compiled(self, t0_s: float, t1_s: float) -> tuple[int, np.ndarray]:
        """The piece holding on (t0_s, t1_s) (no breakpoint inside), continued to its ends."""
        return self._piece(interior_time_s(t0_s, t1_s))

    def breakpoints_s(self, t0_s: float, t1_s: float) -> Sequence[float]:
        return tuple(b for b in self._breaks() if t0_s < b < t1_s)

    def sample(self, t_s: float) -> MotionSample:
        return sample_from_state(t_s, self.state(t_s), IDENTITY_XYZW)

    @property
    def orientation_xyzw(self) -> tuple[float, float, float, float]:
        return IDENTITY_XYZW


@dataclass(frozen=True)
class FixedProfile(_Level):
    """At rest, level."""

    #: Tells the physics core the support never moves (it may then use closed-form flows).
    steadiness: ClassVar[Steadiness] = Steadiness.AT_REST_LEVEL

    _state: SupportState = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, '_state', evaluate_state(MOTION_LINEAR, self._rest, 0.0))

    def _piece(self, t_s: float) -> tuple[int, np.ndarray]:
        return MOTION_LINEAR, self._rest

    def _breaks(self) -> tuple[float, ...]:
        return ()

    def state(self, t_s: float) -> SupportState:
        return self._state

    def velocity_mps(self, t_s: float) -> Vec3:
        return ZERO3

    def position_m(self, t_s: float) -> Vec3:
        return ZERO3


@dataclass(frozen=True)
class ConstantProfile(_Level):
    """a(t) = accel for t >= 0."""

    accel_mps2: Vec3 = ZERO3
    #: Constant on each side of its breakpoint at t = 0 (the core skips rest scans).
    steadiness: ClassVar[Steadiness] = Steadiness.PIECEWISE_CONSTANT

    @functools.cached_property
    def _on(self) -> np.ndarray:
        return self._constant(self.accel_mps2)

    def _piece(self, t_s: float) -> tuple[int, np.ndarray]:
        return MOTION_LINEAR, (self._on if t_s >= 0.0 else self._rest)

    def velocity_mps(self, t_s: float) -> Vec3:
        return _scale(max(t_s, 0.0), self.accel_mps2)

    def position_m(self, t_s: float) -> Vec3:
        t = max(t_s, 0.0)
        return _scale(0.5 * t * t, self.accel_mps2)


@dataclass(frozen=True)
class RampProfile(_Level):
    """a(t) = rate * t on [0, until]; then held (``after='hold'``) or zero (``'zero'``)."""

    rate_mps3: Vec3 = ZERO3
    until_s: float | None = None
    after: str = 'hold'

    def _breaks(self) -> tuple[float, ...]:
        return (0.0,) if self.until_s is None else (0.0, self.until_s)

    @functools.cached_property
    def _ramp(self) -> np.ndarray:
        """rate * t: the row at t = 0 at rest, the slope the rate."""
        return linear_params(level_row(ZERO3, self.gravity_mps2), level_row(self.rate_mps3, 0.0), 0.0)

    @functools.cached_property
    def _after(self) -> np.ndarray:
        u = self.until_s
        return self._constant(_scale(u, self.rate_mps3)) if u is not None and self.after == 'hold' else self._rest

    def _piece(self, t_s: float) -> tuple[int, np.ndarray]:
        if t_s <= 0.0:
            return MOTION_LINEAR, self._rest
        u = self.until_s
        if u is None or t_s <= u:
            return MOTION_LINEAR, self._ramp
        return MOTION_LINEAR, self._after

    def velocity_mps(self, t_s: float) -> Vec3:
        t = max(t_s, 0.0)
        u = self.until_s
        if u is None or t <= u:
            return _scale(0.5 * t * t, self.rate_mps3)
        v_u = _scale(0.5 * u * u, self.rate_mps3)
        return _add(v_u, _scale(u * (t - u), self.rate_mps3)) if self.after == 'hold' else v_u

    def position_m(self, t_s: float) -> Vec3:
        t = max(t_s, 0.0)
        u = self.until_s
        if u is None or t <= u:
            return _scale(t ** 3 / 6.0, self.rate_mps3)
        tau = t - u
        x = _scale(u ** 3 / 6.0 + 0.5 * u * u * tau, self.rate_mps3)
        return _add(x, _scale(0.5 * u * tau * tau, self.rate_mps3)) if self.after == 'hold' else x


@dataclass(frozen=True)
class SineProfile(_Level):
    """a_i(t) = A_i sin(omega_i t + phi_i) for t >= 0, omega_i = 2 pi / period_i."""

    amplitude_mps2: Vec3 = ZERO3
    period_s: Vec3 = (1.0, 1.0, 1.0)
    phase_rad: Vec3 = ZERO3
    _omega: Vec3 = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, '_omega', tuple(2.0 * math.pi / p for p in self.period_s))

    @functools.cached_property
    def _sine(self) -> np.ndarray:
        return np.array((*self.amplitude_mps2, *self._omega, *self.phase_rad, self.gravity_mps2), dtype=np.float64)

    def _piece(self, t_s: float) -> tuple[int, np.ndarray]:
        return (MOTION_LINEAR, self._rest) if t_s < 0.0 else (MOTION_SINE, self._sine)

    def velocity_mps(self, t_s: float) -> Vec3:
        t = max(t_s, 0.0)
        return tuple(A / w * (math.cos(p) - math.cos(w * t + p))  # type: ignore[return-value]
                     for A, w, p in zip(self.amplitude_mps2, self._omega, self.phase_rad, strict=True))

    def position_m(self, t_s: float) -> Vec3:
        t = max(t_s, 0.0)
        return tuple(A / w * math.cos(p) * t - A / (w * w) * (math.sin(w * t + p) - math.sin(p))  # type: ignore[return-value]
                     for A, w, p in zip(self.amplitude_mps2, self._omega, self.phase_rad, strict=True))


@dataclass(frozen=True)
class SuddenStopProfile(_Level):
    """Variable-acceleration build-up to ``cruise_velocity_mps``, optional coast, violent stop, rest."""

    cruise_velocity_mps: Vec3 = ZERO3
    build_s: float = 1.0
    stop_duration_s: float = 0.05
    coast_s: float = 0.0
    start_s: float = 0.0

    @property
    def stop_start_s(self) -> float:
        return self.start_s + self.build_s + self.coast_s

    @property
    def stop_end_s(self) -> float:
        return self.stop_start_s + self.stop_duration_s

    def _breaks(self) -> tuple[float, ...]:
        b = sorted({0.0, self.start_s, self.start_s + self.build_s, self.stop_start_s, self.stop_end_s})
        return tuple(b)

    @functools.cached_property
    def _build(self) -> np.ndarray:
        """(2 V / build_s) sin^2(pi (t - start_s) / build_s)."""
        return np.array((self.start_s, self.build_s, *self.cruise_velocity_mps, self.gravity_mps2), dtype=np.float64)

    @functools.cached_property
    def _stop(self) -> np.ndarray:
        return self._constant(_scale(-1.0 / self.stop_duration_s, self.cruise_velocity_mps))

    def _piece(self, t_s: float) -> tuple[int, np.ndarray]:
        tau = t_s - self.start_s
        if tau <= 0.0 or t_s >= self.stop_end_s:
            return MOTION_LINEAR, self._rest
        if tau < self.build_s:
            return MOTION_SIN2, self._build
        if t_s < self.stop_start_s:
            return MOTION_LINEAR, self._rest  # coasting at V
        return MOTION_LINEAR, self._stop

    def _speed_fraction_and_distance_s(self, t_s: float) -> tuple[float, float]:
        """(v / V, x / V): velocity and distance travelled as multiples of V (x / V in s)."""
        tb, tc, ts = self.build_s, self.coast_s, self.stop_duration_s
        tau = t_s - self.start_s
        if tau <= 0.0:
            return 0.0, 0.0
        two_pi = 2.0 * math.pi
        if tau < tb:
            f = tau / tb - math.sin(two_pi * tau / tb) / two_pi
            d = tau * tau / (2.0 * tb) + tb / (two_pi * math.pi) * (math.cos(two_pi * tau / tb) - 1.0) * 0.5
            return f, d
        d_build = 0.5 * tb
        tau -= tb
        if tau < tc:
            return 1.0, d_build + tau
        tau -= tc
        if tau < ts:
            return 1.0 - tau / ts, d_build + tc + tau - tau * tau / (2.0 * ts)
        return 0.0, d_build + tc + 0.5 * ts

    def velocity_mps(self, t_s: float) -> Vec3:
        return _scale(self._speed_fraction_and_distance_s(t_s)[0], self.cruise_velocity_mps)

    def position_m(self, t_s: float) -> Vec3:
        return _scale(self._speed_fraction_and_distance_s(t_s)[1], self.cruise_velocity_mps)


# ---------------------------------------------------------------------------------------------
# spec -> source

def _scalar_or_vec3(spec: Spec, name: str, default: float | None, *, positive: bool, unit: str) -> Vec3:
    if not spec.has(name):
        if default is None:
            raise ConfigError(spec.key(name), None, f'a required number or list of 3 numbers in {unit}')
        return (default, default, default)
    v = spec.data[name]
    key = spec.key(name)
    if isinstance(v, (list, tuple)):
        vec = check_vec3(key, v, unit=unit)
        if positive and min(vec) <= 0.0:
            raise ConfigError(key, v, f'3 finite numbers > 0 in {unit}')
        return vec
    x = check_number(key, v, lo=0.0 if positive else None, lo_open=positive, unit=unit)
    return (x, x, x)


def _fixed(spec: Spec, g: float) -> MotionSource:
    spec.check_keys(('profile',))
    return FixedProfile(g)


def _constant(spec: Spec, g: float) -> MotionSource:
    spec.check_keys(('profile', 'accel_mps2'))
    return ConstantProfile(g, spec.vec3('accel_mps2', unit='m/s^2'))


def _ramp(spec: Spec, g: float) -> MotionSource:
    spec.check_keys(('profile', 'rate_mps3', 'until_s', 'after'))
    rate = spec.vec3('rate_mps3', unit='m/s^3')
    until = spec.optional_number('until_s', lo=0.0, lo_open=True, unit='s')
    after = spec.choice('after', ('hold', 'zero'), 'hold')
    if until is None and spec.has('after'):
        raise ConfigError(spec.key('after'), spec.data['after'], 'to be given only with support.until_s')
    return RampProfile(g, rate, until, after)


def _sine(spec: Spec, g: float) -> MotionSource:
    spec.check_keys(('profile', 'amplitude_mps2', 'period_s', 'phase_rad'))
    amp = spec.vec3('amplitude_mps2', unit='m/s^2')
    period = _scalar_or_vec3(spec, 'period_s', None, positive=True, unit='s')
    phase = _scalar_or_vec3(spec, 'phase_rad', 0.0, positive=False, unit='rad')
    return SineProfile(g, amp, period, phase)


def _sudden_stop(spec: Spec, g: float) -> MotionSource:
    spec.check_keys(('profile', 'cruise_velocity_mps', 'build_s', 'coast_s', 'stop_duration_s', 'start_s'))
    return SuddenStopProfile(
        g,
        cruise_velocity_mps=spec.vec3('cruise_velocity_mps', unit='m/s'),
        build_s=spec.number('build_s', lo=0.0, lo_open=True, unit='s'),
        stop_duration_s=spec.number('stop_duration_s', lo=0.0, lo_open=True, unit='s'),
        coast_s=spec.number('coast_s', 0.0, lo=0.0, unit='s'),
        start_s=spec.number('start_s', 0.0, lo=0.0, unit='s'))


def _regular_wave(spec: Spec, g: float) -> MotionSource:
    from .waves import regular_wave_from_spec
    return regular_wave_from_spec(spec, g)


def _irregular_sea(spec: Spec, g: float) -> MotionSource:
    from .irregular import irregular_sea_from_spec
    return irregular_sea_from_spec(spec, g)


_BUILDERS: dict[str, Callable[[Spec, float], MotionSource]] = {
    'fixed': _fixed,
    'constant': _constant,
    'ramp': _ramp,
    'sine': _sine,
    'sudden_stop': _sudden_stop,
}


def _register_optional() -> None:
    import importlib.util
    if importlib.util.find_spec(f'{__package__}.waves') is not None:
        _BUILDERS['regular_wave'] = _regular_wave
    if importlib.util.find_spec(f'{__package__}.irregular') is not None:
        _BUILDERS['irregular_sea'] = _irregular_sea


_register_optional()

PROFILES: tuple[str, ...] = tuple(_BUILDERS)


def build_support(spec: Mapping[str, object] | None, gravity_mps2: float) -> MotionSource:
    """The motion source a scenario's ``support:`` mapping describes (see the module doc).

    Raises ConfigError naming ``support.<key>``, the value and what is allowed for an unknown
    key, a wrong type, a non-finite number or an out-of-range value.
    """
    g = check_number('gravity_mps2', gravity_mps2, lo=0.0, lo_open=True, unit='m/s^2')
    s = Spec(spec, 'support')
    profile = s.choice('profile', tuple(_BUILDERS), 'fixed')
    return _BUILDERS[profile](s, g)
