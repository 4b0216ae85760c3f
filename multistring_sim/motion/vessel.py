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

All of it is one compiled function (:func:`~multistring_sim.physics.kinematics.vessel_frame`,
the compiled form ``MOTION_VESSEL``: a cosine and a sine per harmonic, then the rigid-body
formulas above), which ``state``, ``kinematics``, ``sample`` and the compiled simulation share.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..physics.kinematics import (
    MOTION_VESSEL,
    VESSEL_COEFFS,
    VESSEL_FRAME_SIZE,
    VESSEL_HEADER,
    SupportState,
    evaluate_state,
    state_from_row,
    vessel_frame,
)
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
    #: The MOTION_VESSEL compiled form's parameters (shared, read-only by convention).
    _params: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        w = np.asarray(self.omega_rps, dtype=float).reshape(-1)
        c = np.asarray(self.coeff, dtype=complex).reshape(6, w.size)
        object.__setattr__(self, 'omega_rps', w)
        object.__setattr__(self, 'coeff', c)
        # header, the frequencies, then per harmonic j the coefficients of q (6), q' (6), q'' (6)
        # on cos(w_j t) and on sin(w_j t): Re(C exp(i w t)) = Re(C) cos(w t) - Im(C) sin(w t)
        stack = np.concatenate([c, c * (1j * w), c * (-(w * w))], axis=0)  # (18, M)
        m, h = w.size, VESSEL_HEADER
        params = np.empty(h + (1 + VESSEL_COEFFS) * m)
        params[0] = m
        params[1:4] = np.asarray(self.lever_arm_m, dtype=float).reshape(3)
        params[4] = self.gravity_mps2
        params[5] = float(np.abs(w).max()) if m else 0.0
        params[h:h + m] = w
        per = params[h + m:].reshape(m, VESSEL_COEFFS)
        per[:, 0:18] = stack.real.T
        per[:, 18:36] = -stack.imag.T
        object.__setattr__(self, '_params', params)

    # -- the six motions -------------------------------------------------------------------
    def dof_motion(self, t_s: float) -> tuple[list[float], list[float], list[float]]:
        """(q, q', q'') of surge, sway, heave (m), roll, pitch, yaw (rad) at ``t_s``."""
        o = self._frame_values(t_s)
        return o[12:18], o[18:24], o[24:30]

    def dof_series(self, t_s: np.ndarray) -> np.ndarray:
        """q_k at many times: array (6, len(t_s))."""
        t = np.asarray(t_s, dtype=float).reshape(-1)
        out = np.empty((6, t.size))
        for i0 in range(0, t.size, 4096):
            tt = t[i0:i0 + 4096]
            out[:, i0:i0 + tt.size] = (self.coeff @ np.exp(1j * np.outer(self.omega_rps, tt))).real
        return out

    # -- rigid-body kinematics ------------------------------------------------------------
    def _frame_values(self, t_s: float) -> list[float]:
        """The compiled frame: state(12) | q q' q''(18) | R rows(9) | w x r(3)."""
        out = np.empty(VESSEL_FRAME_SIZE)
        vessel_frame(self._params, float(t_s), out)
        return out.tolist()  # type: ignore[no-any-return]

    def _frame(self, t_s: float) -> tuple[list[float], list[float], tuple[Vec3, Vec3, Vec3], Vec3,
                                          Vec3, SupportState]:
        """(q, q', R, w, w x r, state): the shared part of ``state`` and ``kinematics``."""
        o = self._frame_values(t_s)
        R = ((o[30], o[31], o[32]), (o[33], o[34], o[35]), (o[36], o[37], o[38]))
        return o[12:18], o[18:24], R, (o[3], o[4], o[5]), (o[39], o[40], o[41]), state_from_row(o)

    def kinematics(self, t_s: float) -> VesselKinematics:
        q, dq, R, _w, wr, state = self._frame(t_s)
        r = self.lever_arm_m
        pos = tuple(q[i] + R[i][0] * r[0] + R[i][1] * r[1] + R[i][2] * r[2] for i in range(3))
        vel = tuple(dq[i] + R[i][0] * wr[0] + R[i][1] * wr[1] + R[i][2] * wr[2] for i in range(3))
        return VesselKinematics(state, quat_from_euler_zyx(q[3], q[4], q[5]), (q[3], q[4], q[5]),
                                pos, vel, R)  # type: ignore[arg-type]

    def state(self, t_s: float) -> SupportState:
        return evaluate_state(MOTION_VESSEL, self._params, t_s)

    def compiled(self, t0_s: float, t1_s: float) -> tuple[int, np.ndarray]:
        """The compiled form, the same at every time (the motion is smooth)."""
        return MOTION_VESSEL, self._params

    def breakpoints_s(self, t0_s: float, t1_s: float) -> Sequence[float]:
        return ()

    def sample(self, t_s: float) -> MotionSample:
        q, _dq, _R, _w, _wr, state = self._frame(t_s)
        return sample_from_state(t_s, state, quat_from_euler_zyx(q[3], q[4], q[5]))

