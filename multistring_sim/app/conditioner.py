"""The one support-input conditioner: support-topic message values -> support states, and the counts.

Used by the simulator node (``support/accel``, ``support/imu``), by bag playback and replay
(:mod:`multistring_sim.app.support_playback`) and by the motion player (which publishes only what
the node would take).  A sample is taken in and turned into a
:class:`~multistring_sim.physics.kinematics.SupportState` as follows.

* AccelStamped: linear = the support origin's kinematic acceleration (gravity not included),
  angular = angular acceleration, support frame; gravity is taken level ``(0, 0, -g)``; the angular
  velocity is the trapezoidal integral of the angular acceleration from 0 at the first sample.
* Imu: ``linear_acceleration`` is specific force (+g up when level at rest); an orientation, when
  given (``orientation_covariance[0] != -1`` and not all zero), tilts gravity into the frame
  (:func:`gravity_from_quaternion`), else the frame is level; the kinematic acceleration is
  ``specific force + gravity in the frame``; the angular acceleration is the backward difference
  of the angular velocities of successive accepted samples (0 for the first).

A sample is rejected, counted under its reason and never enters the support motion nor the
ordering (checks in this order):

=========================  ==========================================================================
counter                    reason
=========================  ==========================================================================
``rejected_frame``         ``header.frame_id`` is not the expected frame (when one is expected)
``rejected_nonfinite``     a NaN or infinite value (the message names the field and its values)
``rejected_orientation``   an orientation that is not a unit quaternion (to 1e-3)
``rejected_future``        stamped more than ``future_tolerance_s`` after the receiver's clock
``dropped_duplicate``      stamped exactly as the newest accepted sample
``dropped_out_of_order``   stamped before the newest accepted sample
``rejected_implausible``   beyond the plausibility limits (:class:`InputLimits`): acceleration,
                           angular rate, or angular acceleration (given, or from gyro differences)
=========================  ==========================================================================

Times are integer nanoseconds (the stamps); the conditioner keeps no timeline of its own.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields
from typing import Any

from ..errors import ConfigError
from ..physics.kinematics import STANDARD_GRAVITY_MPS2, SupportState, Vec3, support_state_of

support_state = support_state_of

#: One "g" for the plausibility limits (ISO 80000-3 standard gravity), m/s^2.
G_N_MPS2 = 9.80665
ACCEL_INPUT = 'accel'
IMU_INPUT = 'imu'
TOPICS = {ACCEL_INPUT: 'support/accel', IMU_INPUT: 'support/imu'}
#: Largest |q| - 1 of an orientation taken as a unit quaternion.
UNIT_QUATERNION_TOLERANCE = 1e-3
#: Stamps below this (about 31.7 years after the epoch) look like simulated time, ns.
SIM_TIME_STAMP_LIMIT_NS = 1_000_000_000 * 1_000_000_000


def ns_to_s(t_ns: int) -> float:
    """Seconds of an integer time in ns, correctly rounded (``t_ns / 1e9``, not ``t_ns * 1e-9``).

    The one conversion of stamps to simulated time: sample times and tick times computed with it
    from the same nanoseconds are the same doubles, and ``k`` periods of ``1 / rate`` give exactly
    ``k / rate`` (the offline tick times), so a tick never lands an ulp before a sample's breakpoint
    (which costs the integrator an extra restart per tick).
    """
    return t_ns / 1e9


def gravity_from_quaternion(x: float, y: float, z: float, w: float, g_mps2: float) -> Vec3:
    """Gravity in a frame whose orientation (frame -> world, world z up) is ``q``: ``R^T (0, 0, -g)``.

    ``R^T e_z`` is the third row of R, ``(2(xz - wy), 2(yz + wx), 1 - 2(x^2 + y^2))``.
    """
    r20 = 2.0 * (x * z - w * y)
    r21 = 2.0 * (y * z + w * x)
    r22 = 1.0 - 2.0 * (x * x + y * y)
    return (-g_mps2 * r20, -g_mps2 * r21, -g_mps2 * r22)


def quaternion_from_gravity(gravity_mps2: Sequence[float]) -> tuple[float, float, float, float]:
    """(x, y, z, w) of the frame orientation (roll, pitch, yaw 0) whose ``R^T (0, 0, -g)`` is ``gravity_mps2``.

    The inverse of :func:`gravity_from_quaternion` for yaw 0 (what an IMU message written offline carries).
    """
    gx, gy, gz = (float(c) for c in gravity_mps2)
    g = math.sqrt(gx * gx + gy * gy + gz * gz)
    if g == 0.0:
        return (0.0, 0.0, 0.0, 1.0)
    pitch = math.asin(max(-1.0, min(1.0, gx / g)))
    roll = math.atan2(-gy, -gz)
    sr, cr = math.sin(roll / 2), math.cos(roll / 2)
    sp, cp = math.sin(pitch / 2), math.cos(pitch / 2)
    return (sr * cp, cr * sp, -sr * sp, cr * cp)


def _norm(v: Sequence[float]) -> float:
    if len(v) == 3:  # the vectors of every sample: no generator (the node's input path)
        return math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    total = 0.0
    for c in v:
        total += c * c
    return math.sqrt(total)


_isfinite = math.isfinite
_sqrt = math.sqrt


def _finite3(v: Vec3) -> bool:
    return _isfinite(v[0]) and _isfinite(v[1]) and _isfinite(v[2])


def _all_finite(v: Sequence[float]) -> bool:
    return _finite3(v) if len(v) == 3 else all(map(_isfinite, v))  # type: ignore[arg-type]


def _fmt(v: Sequence[float]) -> str:
    return '(' + ', '.join(f'{c:g}' for c in v) + ')'


@dataclass(frozen=True)
class InputLimits:
    """Plausibility limits of a support sample, and the future-stamp tolerance.

    The defaults are far beyond what a vessel, a crane or a davit can do (50 g, 20 rad/s,
    1000 rad/s^2), so only broken or hostile inputs reach them.  ``future_tolerance_s`` None: no
    future check (offline, where there is no receiver clock).
    """

    max_accel_mps2: float = 50.0 * G_N_MPS2
    max_angular_rate_rps: float = 20.0
    max_angular_accel_rps2: float = 1000.0
    future_tolerance_s: float | None = 1.0

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if v is None and f.name == 'future_tolerance_s':
                continue
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0.0 or math.isnan(v):
                raise ConfigError(f.name, v, 'a number > 0')


@dataclass
class InputCounts:
    """What happened to the support samples received so far."""

    received: int = 0
    accepted: int = 0
    rejected_nonfinite: int = 0
    rejected_frame: int = 0
    rejected_orientation: int = 0
    rejected_future: int = 0
    rejected_implausible: int = 0
    dropped_out_of_order: int = 0
    dropped_duplicate: int = 0
    ignored: int = 0

    @property
    def rejected(self) -> int:
        return (self.rejected_nonfinite + self.rejected_frame + self.rejected_orientation + self.rejected_future
                + self.rejected_implausible + self.dropped_out_of_order + self.dropped_duplicate)

    def as_values(self) -> list[tuple[str, str]]:
        """``(input_<counter>, count)`` pairs for ``/diagnostics``."""
        out = []
        for f in fields(self):
            out.append((f'input_{f.name}', str(getattr(self, f.name))))
        return out


@dataclass(frozen=True)
class Accepted:
    """A sample taken in: its stamp and the support state it gives."""

    stamp_ns: int
    state: SupportState


@dataclass(frozen=True)
class Rejected:
    """A sample refused: the counter it went to and why, in words."""

    counter: str
    reason: str
    stamp_ns: int | None = None


_new_object = object.__new__


@dataclass(frozen=True)
class AccelValues:
    """The values of an AccelStamped the conditioner reads."""

    stamp_ns: int
    frame_id: str
    linear_mps2: Vec3
    angular_rps2: Vec3


@dataclass(frozen=True)
class ImuValues:
    """The values of an Imu the conditioner reads; ``orientation_xyzw`` None when not given."""

    stamp_ns: int
    frame_id: str
    specific_force_mps2: Vec3
    angular_velocity_rps: Vec3
    orientation_xyzw: tuple[float, float, float, float] | None


def _v3(v: Any) -> Vec3:
    return (float(v.x), float(v.y), float(v.z))


def _stamp_ns(header: Any) -> int:
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


def accel_values(msg: Any) -> AccelValues:
    """The values of an AccelStamped message of any message-class family (rclpy, DDS, rosbags)."""
    return AccelValues(_stamp_ns(msg.header), str(msg.header.frame_id), _v3(msg.accel.linear),
                       _v3(msg.accel.angular))


def imu_values(msg: Any) -> ImuValues:
    """The values of an Imu message; the orientation counts as given unless ``orientation_covariance[0]``
    is -1 (REP 145: no orientation) or the quaternion is all zero."""
    o = msg.orientation
    q = (float(o.x), float(o.y), float(o.z), float(o.w))
    given = float(msg.orientation_covariance[0]) != -1.0 and (q[0] != 0.0 or q[1] != 0.0 or q[2] != 0.0
                                                              or q[3] != 0.0)
    return ImuValues(_stamp_ns(msg.header), str(msg.header.frame_id), _v3(msg.linear_acceleration),
                     _v3(msg.angular_velocity), q if given else None)


def time_base_mismatch(stamp_ns: int, now_ns: int, use_sim_time: bool) -> str:
    """'' when the stamp and the receiver's clock look like the same time base, else what is wrong and the fix.

    Simulated time starts near 0 (``/clock``); wall-clock time is more than 31 years after the epoch.
    """
    stamp_sim = stamp_ns < SIM_TIME_STAMP_LIMIT_NS
    if stamp_sim == (now_ns < SIM_TIME_STAMP_LIMIT_NS):  # the same side of the limit (every sample of a node)
        return ''
    if not use_sim_time and now_ns >= SIM_TIME_STAMP_LIMIT_NS and stamp_sim:
        return (f'input stamped {stamp_ns * 1e-9:.3f} s looks like simulated time (/clock) while the node runs '
                'on the system clock: start the node with use_sim_time:=true')
    if use_sim_time and 0 < now_ns < SIM_TIME_STAMP_LIMIT_NS and not stamp_sim:
        return (f'input stamped {stamp_ns * 1e-9:.3f} s looks like wall-clock time while the node follows /clock '
                f'({now_ns * 1e-9:.3f} s): stamp the inputs from /clock, or run the node with use_sim_time:=false')
    return ''


class SupportConditioner:
    """Turns one support topic's samples into support states, with the checks and counts above.

    ``input_kind`` is ``accel`` or ``imu`` (the topic that drives the support; a sample of the other
    kind is counted as ``ignored``); ``expected_frame_id`` None skips the frame check.  A sample more
    than ``history_gap_s`` after the previous accepted one starts the angular integration (accel) or
    difference (imu) afresh, as the first sample does (None: never).
    """

    def __init__(self, input_kind: str, gravity_mps2: float = STANDARD_GRAVITY_MPS2,
                 expected_frame_id: str | None = None, limits: InputLimits | None = None,
                 history_gap_s: float | None = None) -> None:
        if input_kind not in TOPICS:
            raise ConfigError('input', input_kind, 'accel or imu')
        self.input_kind = input_kind
        self.topic = TOPICS[input_kind]
        self.g_mps2 = float(gravity_mps2)
        self.expected_frame_id = expected_frame_id
        self.limits = limits or InputLimits()
        #: (future_tolerance_s, its ns) of the last check: ``round(tol * 1e9)`` once per limits.
        self._tol_ns: tuple[float | None, int] = (None, 0)
        self.counts = InputCounts()
        self.history_gap_ns = None if history_gap_s is None else round(history_gap_s * 1e9)
        self.last_stamp_ns: int | None = None
        #: (stamp, angular velocity, angular acceleration) of the newest accepted sample.
        self._prev: tuple[int, Vec3, Vec3] | None = None

    def restart_history(self) -> None:
        """Forget the previous sample's rates (the next one starts the angular integration/difference
        afresh, as the first did); the stamp ordering is kept."""
        self._prev = None

    # -- messages ---------------------------------------------------------------------------------
    def take_accel(self, msg: Any, now_ns: int | None = None) -> Accepted | Rejected | None:
        """An AccelStamped message; None when ``accel`` is not the input (counted as ignored).

        The node's input path: a sample that passes every check is converted here in one pass over
        the message (no intermediate :class:`AccelValues`, the checks inline); any sample this pass does
        not accept goes through :meth:`accel`, which refuses it with its reason and counter, or accepts
        it with the same state (tests/test_app_conditioner_fast.py: the two agree on random inputs)."""
        counts = self.counts
        counts.received += 1
        if self.input_kind != ACCEL_INPUT:
            counts.ignored += 1
            return None
        a = msg.accel
        v = a.linear
        lin = (float(v.x), float(v.y), float(v.z))
        v = a.angular
        dw = (float(v.x), float(v.y), float(v.z))
        t_ns = self._header_ns(msg.header, now_ns)
        if t_ns is not None and _isfinite(lin[0] + lin[1] + lin[2] + dw[0] + dw[1] + dw[2]):  # each finite
            prev = self._prev
            gap = self.history_gap_ns
            if prev is None or (gap is not None and t_ns - prev[0] > gap):
                w: Vec3 = (0.0, 0.0, 0.0)
            else:  # the trapezoid of accel(), term for term
                t0, w0, dw0 = prev
                dt = (t_ns - t0) * 1e-9
                w = (w0[0] + 0.5 * dt * (dw0[0] + dw[0]), w0[1] + 0.5 * dt * (dw0[1] + dw[1]),
                     w0[2] + 0.5 * dt * (dw0[2] + dw[2]))
            lim = self.limits
            if (_sqrt(lin[0] * lin[0] + lin[1] * lin[1] + lin[2] * lin[2]) <= lim.max_accel_mps2  # _norm's
                    and _sqrt(dw[0] * dw[0] + dw[1] * dw[1] + dw[2] * dw[2]) <= lim.max_angular_accel_rps2):
                counts.accepted += 1
                return self._accept(t_ns, support_state(lin, w, dw, (0.0, 0.0, -self.g_mps2)))
        return self._count(self.accel(accel_values(msg), now_ns))

    def take_imu(self, msg: Any, now_ns: int | None = None) -> Accepted | Rejected | None:
        """An Imu message; None when ``imu`` is not the input (counted as ignored).

        As :meth:`take_accel`: a sample passing every check is converted in one pass, any other goes
        through :meth:`imu` (its refusal, or the same state)."""
        counts = self.counts
        counts.received += 1
        if self.input_kind != IMU_INPUT:
            counts.ignored += 1
            return None
        v = msg.linear_acceleration
        f = (float(v.x), float(v.y), float(v.z))
        v = msg.angular_velocity
        w = (float(v.x), float(v.y), float(v.z))
        o = msg.orientation
        qx, qy, qz, qw = float(o.x), float(o.y), float(o.z), float(o.w)
        # given as imu_values says: covariance[0] != -1 and not all zero (a NaN counts as given)
        given = float(msg.orientation_covariance[0]) != -1.0 and (qx != 0.0 or qy != 0.0 or qz != 0.0
                                                                  or qw != 0.0)
        total = f[0] + f[1] + f[2] + w[0] + w[1] + w[2]
        if given:
            total += qx + qy + qz + qw
        t_ns = self._header_ns(msg.header, now_ns)
        if (t_ns is not None
                and _isfinite(total)  # finite sum: each finite
                and (not given or abs(_sqrt(qx * qx + qy * qy + qz * qz + qw * qw) - 1.0)
                     <= UNIT_QUATERNION_TOLERANCE)):  # _norm's sum, in its order
            g = self.g_mps2
            grav = gravity_from_quaternion(qx, qy, qz, qw, g) if given else (0.0, 0.0, -g)
            acc = (f[0] + grav[0], f[1] + grav[1], f[2] + grav[2])
            prev = self._prev
            gap = self.history_gap_ns
            if prev is None or (gap is not None and t_ns - prev[0] > gap):
                dw: Vec3 = (0.0, 0.0, 0.0)
            else:  # the backward difference of imu(), term for term
                t0, w0, _ = prev
                dt = (t_ns - t0) * 1e-9
                dw = ((w[0] - w0[0]) / dt, (w[1] - w0[1]) / dt, (w[2] - w0[2]) / dt)
            lim = self.limits
            if (_sqrt(acc[0] * acc[0] + acc[1] * acc[1] + acc[2] * acc[2]) <= lim.max_accel_mps2  # _norm's
                    and _sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]) <= lim.max_angular_rate_rps
                    and _sqrt(dw[0] * dw[0] + dw[1] * dw[1] + dw[2] * dw[2]) <= lim.max_angular_accel_rps2):
                counts.accepted += 1
                return self._accept(t_ns, support_state(acc, w, dw, grav))
        return self._count(self.imu(imu_values(msg), now_ns))

    def _header_ns(self, h: Any, now_ns: int | None) -> int | None:
        """The fast path's header checks (take_accel / take_imu): the stamp in ns when the frame is the expected
        one, the stamp after the newest sample and not beyond the future tolerance; else None (the sample then
        goes through :meth:`accel` / :meth:`imu`, which name the reason)."""
        exp = self.expected_frame_id
        if exp is not None and str(h.frame_id) != exp:
            return None
        st = h.stamp
        t_ns = int(st.sec) * 1_000_000_000 + int(st.nanosec)
        last = self.last_stamp_ns
        if last is not None and t_ns <= last:
            return None
        tol = self.limits.future_tolerance_s
        if now_ns is not None and tol is not None:
            memo = self._tol_ns  # (tol, its ns): _tolerance_ns
            if t_ns > now_ns + (memo[1] if memo[0] == tol else self._tolerance_ns(tol)):
                return None
        return t_ns

    def _count(self, out: Accepted | Rejected) -> Accepted | Rejected:
        if isinstance(out, Rejected):
            setattr(self.counts, out.counter, getattr(self.counts, out.counter) + 1)
        else:
            self.counts.accepted += 1
        return out

    # -- values -----------------------------------------------------------------------------------
    def _check_frame(self, frame_id: str) -> Rejected | None:
        if self.expected_frame_id is not None and frame_id != self.expected_frame_id:
            return Rejected('rejected_frame', f'{self.topic}: frame_id {frame_id!r}, expected '
                                              f'{self.expected_frame_id!r}')
        return None

    def _check_stamp(self, t_ns: int, now_ns: int | None) -> Rejected | None:
        tol = self.limits.future_tolerance_s
        if now_ns is not None and tol is not None and t_ns > now_ns + self._tolerance_ns(tol):
            return Rejected('rejected_future', f'{self.topic}: stamp {t_ns} ns is {(t_ns - now_ns) * 1e-9:.3f} s '
                                               f'ahead of the clock (future_tolerance_s {tol:g})', t_ns)
        last = self.last_stamp_ns
        if last is not None and t_ns == last:
            return Rejected('dropped_duplicate', f'{self.topic}: duplicate stamp {t_ns} ns')
        if last is not None and t_ns < last:
            return Rejected('dropped_out_of_order', f'{self.topic}: stamp {t_ns} ns before the newest sample '
                                                    f'{last} ns')
        return None

    def _tolerance_ns(self, tol: float) -> int:
        memo = self._tol_ns
        if memo[0] != tol:
            memo = self._tol_ns = (tol, round(tol * 1e9))
        return memo[1]

    def _check_plausible(self, a: Vec3, w: Vec3 | None, dw: Vec3) -> Rejected | None:
        lim = self.limits
        if (_norm(a) <= lim.max_accel_mps2 and (w is None or _norm(w) <= lim.max_angular_rate_rps)
                and _norm(dw) <= lim.max_angular_accel_rps2):
            return None  # (the checks below, in their order, name the first limit passed)
        for what, v, limit, unit in (('acceleration', a, lim.max_accel_mps2, 'm/s^2'),
                                     ('angular rate', w, lim.max_angular_rate_rps, 'rad/s'),
                                     ('angular acceleration', dw, lim.max_angular_accel_rps2, 'rad/s^2')):
            if v is None:
                continue
            n = _norm(v)
            if not n <= limit:
                return Rejected('rejected_implausible', f'{self.topic}: {what} {n:.6g} {unit} beyond the '
                                                        f'plausibility limit {limit:g} {unit}')
        return None

    def _previous(self, t_ns: int) -> tuple[int, Vec3, Vec3] | None:
        """The previous accepted sample's rates, unless it is more than ``history_gap_s`` ago."""
        p = self._prev
        if p is not None and self.history_gap_ns is not None and t_ns - p[0] > self.history_gap_ns:
            return None
        return p

    def _accept(self, t_ns: int, state: SupportState) -> Accepted:
        """The sample becomes the newest and the rate history's last point (counted by the caller):
        ``Accepted(t_ns, state)``, filled directly (without the frozen dataclass's ``__init__``: the same
        record, for the input path)."""
        self.last_stamp_ns = t_ns
        self._prev = (t_ns, state.angular_velocity_rps, state.angular_accel_rps2)
        out: Accepted = _new_object(Accepted)
        fields = out.__dict__
        fields['stamp_ns'] = t_ns
        fields['state'] = state
        return out

    def accel(self, s: AccelValues, now_ns: int | None = None) -> Accepted | Rejected:
        """Check an AccelStamped's values; accepted ones advance the ordering and the angular integral."""
        bad = self._check_frame(s.frame_id)
        if bad is None and not (_finite3(s.linear_mps2) and _finite3(s.angular_rps2)):
            for name, v in (('linear', s.linear_mps2), ('angular', s.angular_rps2)):
                if not _all_finite(v):
                    bad = Rejected('rejected_nonfinite', f'{self.topic}: non-finite accel.{name} {_fmt(v)}')
                    break
        bad = bad or self._check_stamp(s.stamp_ns, now_ns)
        if bad is not None:
            return bad
        dw = s.angular_rps2
        prev = self._previous(s.stamp_ns)
        if prev is None:
            w: Vec3 = (0.0, 0.0, 0.0)
        else:
            t0, w0, dw0 = prev
            h = (s.stamp_ns - t0) * 1e-9
            w = (w0[0] + 0.5 * h * (dw0[0] + dw[0]), w0[1] + 0.5 * h * (dw0[1] + dw[1]),
                 w0[2] + 0.5 * h * (dw0[2] + dw[2]))
        bad = self._check_plausible(s.linear_mps2, None, dw)  # w is derived: the sample's own values only
        if bad is not None:
            return bad
        return self._accept(s.stamp_ns, support_state(s.linear_mps2, w, dw, (0.0, 0.0, -self.g_mps2)))

    def imu(self, s: ImuValues, now_ns: int | None = None) -> Accepted | Rejected:
        """Check an Imu's values; accepted ones advance the ordering and the gyro difference."""
        bad = self._check_frame(s.frame_id)
        q = s.orientation_xyzw
        if bad is None and not (_finite3(s.specific_force_mps2) and _finite3(s.angular_velocity_rps)
                                and (q is None or all(map(_isfinite, q)))):
            for name, v in (('linear_acceleration', s.specific_force_mps2),
                            ('angular_velocity', s.angular_velocity_rps), ('orientation', q or ())):
                if not _all_finite(v):
                    bad = Rejected('rejected_nonfinite', f'{self.topic}: non-finite {name} {_fmt(v)}')
                    break
        if bad is None and q is not None and abs(_norm(q) - 1.0) > UNIT_QUATERNION_TOLERANCE:
            bad = Rejected('rejected_orientation', f'{self.topic}: orientation {_fmt(q)} is not a unit quaternion '
                                                   f'(norm {_norm(q):.6g})')
        bad = bad or self._check_stamp(s.stamp_ns, now_ns)
        if bad is not None:
            return bad
        f, w = s.specific_force_mps2, s.angular_velocity_rps
        grav = gravity_from_quaternion(*q, self.g_mps2) if q is not None else (0.0, 0.0, -self.g_mps2)
        a = (f[0] + grav[0], f[1] + grav[1], f[2] + grav[2])
        prev = self._previous(s.stamp_ns)
        if prev is None:
            dw: Vec3 = (0.0, 0.0, 0.0)
        else:
            t0, w0, _ = prev
            h = (s.stamp_ns - t0) * 1e-9
            dw = ((w[0] - w0[0]) / h, (w[1] - w0[1]) / h, (w[2] - w0[2]) / h)
        bad = self._check_plausible(a, w, dw)
        if bad is not None:
            return bad
        return self._accept(s.stamp_ns, support_state(a, w, dw, grav))
