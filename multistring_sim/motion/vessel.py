"""Rigid-body kinematics of a support point on a vessel moving in six degrees of freedom.

The vessel's motion reference point (MRP) moves in a frame that is earth-fixed in orientation
and follows the vessel's mean position (the seakeeping frame; x forward along the mean
heading, y left, z up -- REP-103).  Its six motions, each a sum of harmonics

    q_k(t) = sum_j Re(C_kj exp(i omega_j t)),   k = surge, sway, heave (m), roll, pitch, yaw (rad)

are: the MRP's translation (surge x, sway y, heave z, in the seakeeping frame) and the
vessel's attitude as Z-Y-X Euler angles, R = Rz(yaw) Ry(pitch) Rx(roll) (vessel axes -> level
axes; right-handed about x forward, y left, z up: positive roll lifts the port side, positive
pitch puts the bow down).  Tables in the naval convention (x forward, y starboard, z down)
convert with sway, heave, pitch, yaw sign-flipped.

The support point sits at the lever arm ``r`` (vessel axes) from the MRP, at a crane tip or
davit head; the support frame has the vessel's axes.  Then, exactly (no small-angle
approximation):

* angular velocity, support frame:  w = (phi' - psi' s_th,
  th' c_phi + psi' c_th s_phi,  -th' s_phi + psi' c_th c_phi), and its time derivative;
* linear acceleration of the support origin, support frame, gravity not included:
  a = R^T p_mrp'' + dw/dt x r + w x (w x r);
* gravity in the support frame: R^T (0, 0, -g) -- the tilt reaches the physics as a
  direction of gravity and an angular velocity, never as an equivalent linear acceleration.

``state(t)`` costs one complex exponential per harmonic and one small matrix product (all
harmonics at once), then plain-float arithmetic.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..physics.kinematics import SupportState
from .sample import MotionSample, Quat, Vec3, quat_from_euler_zyx, sample_from_state

DOFS: tuple[str, ...] = ('surge', 'sway', 'heave', 'roll', 'pitch', 'yaw')


@dataclass(frozen=True)
class VesselKinematics:
    """Everything about the support point at one instant (``state`` plus what tests need)."""

    support: SupportState
    orientation_xyzw: Quat
    euler_rad: Vec3                 # roll, pitch, yaw
    position_m: Vec3                # support point, seakeeping frame
    velocity_mps: Vec3              # support point, seakeeping frame
    rotation: tuple[Vec3, Vec3, Vec3]  # R (rows), vessel -> level axes


@dataclass(frozen=True, eq=False)
class HarmonicVesselMotion:
    """Support motion at ``lever_arm_m`` from the MRP of a vessel with harmonic 6-DOF motion.

    ``omega_rps`` (M,) are the harmonics' angular frequencies and ``coeff`` (6, M) their complex
    amplitudes per DOF (m for surge/sway/heave, rad for roll/pitch/yaw), so that
    ``q_k(t) = Re(sum_j coeff[k, j] exp(1j * omega_rps[j] * t))``.
    """

    omega_rps: np.ndarray
    coeff: np.ndarray
    lever_arm_m: Vec3 = (0.0, 0.0, 0.0)
    gravity_mps2: float = 9.81
    _stack: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        w = np.asarray(self.omega_rps, dtype=float).reshape(-1)
        c = np.asarray(self.coeff, dtype=complex).reshape(6, w.size)
        object.__setattr__(self, 'omega_rps', w)
        object.__setattr__(self, 'coeff', c)
        # rows: q (6), q' (6), q'' (6); columns: [cos(w t) | sin(w t)], so that
        # Re(C exp(i w t)) = Re(C) cos(w t) - Im(C) sin(w t): one real matrix product per call
        stack = np.concatenate([c, c * (1j * w), c * (-(w * w))], axis=0)
        object.__setattr__(self, '_stack', np.ascontiguousarray(np.hstack([stack.real, -stack.imag])))

    # -- the six motions -------------------------------------------------------------------
    def dof_motion(self, t_s: float) -> tuple[list[float], list[float], list[float]]:
        """(q, q', q'') of surge, sway, heave (m), roll, pitch, yaw (rad) at ``t_s``."""
        wt = self.omega_rps * t_s
        v = (self._stack @ np.concatenate((np.cos(wt), np.sin(wt)))).tolist()
        return v[0:6], v[6:12], v[12:18]

    def dof_series(self, t_s: np.ndarray) -> np.ndarray:
        """q_k at many times: array (6, len(t_s))."""
        t = np.asarray(t_s, dtype=float).reshape(-1)
        out = np.empty((6, t.size))
        for i0 in range(0, t.size, 4096):
            tt = t[i0:i0 + 4096]
            out[:, i0:i0 + tt.size] = (self.coeff @ np.exp(1j * np.outer(self.omega_rps, tt))).real
        return out

    # -- rigid-body kinematics ------------------------------------------------------------
    def _frame(self, t_s: float) -> tuple[list[float], list[float], tuple[Vec3, Vec3, Vec3], Vec3,
                                          Vec3, SupportState]:
        """(q, q', R, w, w x r, state): the shared part of ``state`` and ``kinematics``."""
        q, dq, ddq = self.dof_motion(t_s)
        phi, th, psi = q[3], q[4], q[5]
        dphi, dth, dpsi = dq[3], dq[4], dq[5]
        ddphi, ddth, ddpsi = ddq[3], ddq[4], ddq[5]
        sf, cf = math.sin(phi), math.cos(phi)
        st, ct = math.sin(th), math.cos(th)
        sp, cp = math.sin(psi), math.cos(psi)
        # R = Rz(psi) Ry(th) Rx(phi), rows
        R = ((cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf),
             (sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf),
             (-st, ct * sf, ct * cf))
        w = (dphi - dpsi * st,
             dth * cf + dpsi * ct * sf,
             -dth * sf + dpsi * ct * cf)
        dw = (ddphi - ddpsi * st - dpsi * dth * ct,
              ddth * cf - dth * dphi * sf + ddpsi * ct * sf - dpsi * dth * st * sf + dpsi * dphi * ct * cf,
              -ddth * sf - dth * dphi * cf + ddpsi * ct * cf - dpsi * dth * st * cf - dpsi * dphi * ct * sf)
        r = self.lever_arm_m
        a0x, a0y, a0z = ddq[0], ddq[1], ddq[2]
        # R^T a0 + dw x r + w x (w x r)
        wr = _cross(w, r)
        t1 = _cross(dw, r)
        t2 = _cross(w, wr)
        accel = (R[0][0] * a0x + R[1][0] * a0y + R[2][0] * a0z + t1[0] + t2[0],
                 R[0][1] * a0x + R[1][1] * a0y + R[2][1] * a0z + t1[1] + t2[1],
                 R[0][2] * a0x + R[1][2] * a0y + R[2][2] * a0z + t1[2] + t2[2])
        g = self.gravity_mps2
        state = SupportState(accel, w, dw, (-g * R[2][0], -g * R[2][1], -g * R[2][2]))
        return q, dq, R, w, wr, state

    def kinematics(self, t_s: float) -> VesselKinematics:
        q, dq, R, _w, wr, state = self._frame(t_s)
        r = self.lever_arm_m
        pos = tuple(q[i] + R[i][0] * r[0] + R[i][1] * r[1] + R[i][2] * r[2] for i in range(3))
        vel = tuple(dq[i] + R[i][0] * wr[0] + R[i][1] * wr[1] + R[i][2] * wr[2] for i in range(3))
        return VesselKinematics(state, quat_from_euler_zyx(q[3], q[4], q[5]), (q[3], q[4], q[5]),
                                pos, vel, R)  # type: ignore[arg-type]

    def state(self, t_s: float) -> SupportState:
        return self._frame(t_s)[5]

    def breakpoints_s(self, t0_s: float, t1_s: float) -> Sequence[float]:
        return ()

    def sample(self, t_s: float) -> MotionSample:
        q, _dq, _R, _w, _wr, state = self._frame(t_s)
        return sample_from_state(t_s, state, quat_from_euler_zyx(q[3], q[4], q[5]))


def _cross(a: Sequence[float], b: Sequence[float]) -> Vec3:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
