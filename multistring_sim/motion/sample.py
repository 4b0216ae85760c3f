"""What a motion source puts on the support topics, and the protocol every source follows.

A motion source is a :class:`~multistring_sim.physics.kinematics.SupportMotion` (``state(t_s)``
and ``breakpoints_s(t0_s, t1_s)`` for the physics core) that also gives, at any time, one
consistent :class:`MotionSample` for the topics of the DESIGN.md contract:

* ``support/accel`` (AccelStamped): ``linear_accel_mps2`` -- the kinematic acceleration of the
  support-frame origin, gravity not included -- and ``angular_accel_rps2``, in the support frame;
* ``support/imu`` (Imu): ``orientation_xyzw`` (the support frame relative to a level, earth-fixed
  frame with z up; REP-103 x forward, y left), ``angular_velocity_rps`` (support frame) and
  ``specific_force_mps2`` = linear acceleration - gravity, +g up when level and at rest.

The sample and the state come from the same numbers: ``sample_from_state`` builds one from the
other, so the two can never disagree.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

from ..physics.kinematics import SupportState

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]
IDENTITY_XYZW: Quat = (0.0, 0.0, 0.0, 1.0)


@dataclass(frozen=True)
class MotionSample:
    """One instant of support motion as the topics carry it (support frame, SI)."""

    t_s: float
    linear_accel_mps2: Vec3
    angular_velocity_rps: Vec3
    angular_accel_rps2: Vec3
    orientation_xyzw: Quat
    specific_force_mps2: Vec3


def sample_from_state(t_s: float, state: SupportState,
                      orientation_xyzw: Quat = IDENTITY_XYZW) -> MotionSample:
    """The topic sample of a support state: specific force = linear accel - gravity."""
    return MotionSample(t_s=float(t_s), linear_accel_mps2=state.linear_accel_mps2,
                        angular_velocity_rps=state.angular_velocity_rps,
                        angular_accel_rps2=state.angular_accel_rps2,
                        orientation_xyzw=orientation_xyzw,
                        specific_force_mps2=state.specific_force_mps2)


@runtime_checkable
class MotionSource(Protocol):
    """A support motion the core can integrate and a player can publish."""

    def state(self, t_s: float) -> SupportState:
        ...

    def breakpoints_s(self, t0_s: float, t1_s: float) -> Sequence[float]:
        ...

    def sample(self, t_s: float) -> MotionSample:
        ...


def quat_from_euler_zyx(roll_rad: float, pitch_rad: float, yaw_rad: float) -> Quat:
    """Quaternion (x, y, z, w) of R = Rz(yaw) Ry(pitch) Rx(roll): body -> level frame."""
    cr, sr = math.cos(0.5 * roll_rad), math.sin(0.5 * roll_rad)
    cp, sp = math.cos(0.5 * pitch_rad), math.sin(0.5 * pitch_rad)
    cy, sy = math.cos(0.5 * yaw_rad), math.sin(0.5 * yaw_rad)
    return (sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy)
