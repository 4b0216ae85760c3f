"""The water in the time domain from a moving vessel (issue 15, item 3): the network's simulation with the load
node's water, the support frame moving with the vessel.

* Coherence: a box floating freely (its string slack) in a regular wave moves the same in the earth
  (seakeeping) frame whether the support is fixed or a vessel surging, heaving, pitching and rolling in that
  wave: the frame's inertial terms on the load and on its added mass, and the water's kinematics seen from
  the moving frame, all cancel end to end.  Integrated in two different frames (rtol = atol = 1e-12), the two
  earth trajectories agree to the integrators' error.
* Heave against the closed-form linear response of the model: (m + A33(d)) z'' + rho g A_w z = rho g A_w eta
  + (rho V(d) + A33(d)) dw/dt(centroid), started on its steady state; the model's other terms (A33(h), the
  momentum term, Wheeler stretching, the surge's phase) are quadratic in the amplitude, so the misfit over the
  amplitude falls in proportion to it -- checked at two amplitudes ten apart -- and is small at the smaller.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from multistring_sim.motion import water
from multistring_sim.motion.vessel import HarmonicVesselMotion
from multistring_sim.physics import geometry, hydro
from multistring_sim.physics.kinematics import VESSEL_FRAME_SIZE, FixedSupport, compiled_motion, vessel_frame
from multistring_sim.physics.model import RigidStrings, Scenario
from multistring_sim.physics.network import NetworkSimulation

G = 9.81
RHO = 1025.0
LEVER = (4.0, -1.5, 6.0)


def _box(**kw) -> water.LoadShape:
    args = {'length_m': 3.0, 'width_m': 2.0, 'height_m': 2.0, 'g_mps2': G, 'rho_kgpm3': RHO}
    args.update(kw)
    return water.LoadShape('box', **args)


def _vessel(omega: float) -> HarmonicVesselMotion:
    """Surge, sway, heave, roll, pitch and yaw at the wave's frequency (amplitudes 0.3 m .. 0.06 rad)."""
    c = np.array([0.3, 0.1j, 0.5 * np.exp(0.7j), 0.04 * np.exp(-0.4j), 0.06 * np.exp(1.2j), 0.02])
    return HarmonicVesselMotion(np.array([omega]), c.reshape(6, 1), LEVER, G)


def _to_support(motion: HarmonicVesselMotion, t: float, x_e: np.ndarray, v_e: np.ndarray):
    """A point of the seakeeping frame in the vessel's support frame: x_s = R^T (x_e - p) - r,
    v_s = R^T (v_e - p') - w x (r + x_s) (the inverse of hydro.support_to_earth)."""
    f = np.empty(VESSEL_FRAME_SIZE)
    vessel_frame(motion.compiled(t, t)[1], t, f)
    R = f[30:39].reshape(3, 3)
    r = np.array(LEVER)
    x_s = R.T @ (x_e - f[12:15]) - r
    v_s = R.T @ (v_e - f[18:21]) - np.cross(f[3:6], r + x_s)
    return x_s, v_s


def _earth(motion, t: float, x_s, v_s) -> tuple[np.ndarray, np.ndarray]:
    out = np.empty(15)
    hydro.support_to_earth(compiled_motion(motion, t, t)[1], t, np.array(x_s, dtype=float),
                           np.array(v_s, dtype=float), out)
    return out[0:3].copy(), out[3:6].copy()


def _floating(shape, m, motion, sea, x0, v0, stepper: str = 'auto') -> NetworkSimulation:
    """The load on a string 500 m long from the support's origin: slack throughout."""
    geo = geometry.custom(['sling'], [(0.0, 0.0, 0.0)], [500.0])
    sc = Scenario(geo, m, RigidStrings(), initial_position_m=tuple(x0), initial_velocity_mps=tuple(v0),
                  gravity_mps2=G)
    return NetworkSimulation(sc, motion, rtol=1e-12, atol=1e-12, water=water.node_water(sea, shape, motion),
                             stepper=stepper)


@pytest.mark.parametrize('drag, stepper', [(True, 'kernel'), (False, 'kernel'), (True, 'scipy')])
def test_a_floating_box_moves_the_same_in_the_earth_frame_from_a_fixed_and_from_a_moving_vessel(drag, stepper):
    """A 4.2 t box (draft 0.68 m) in a 0.4 m, 6 s regular wave from the bow quarter, released off its
    equilibrium with a velocity: 30 s of heave, surge and sway (drag on the relative velocity or none),
    seen from a fixed support and from a vessel moving 6 DOF in that wave (lever arm 6 m up), on the compiled
    kernel and the scipy path.  The earth positions agree to 1e-8 m and velocities to 1e-8 m/s: each run's
    own error (rtol = atol = 1e-12 on states of order 10, over ~1e3 steps) is ~1e-9 (measured: 4e-10 m,
    9e-10 m/s with drag; 2e-13 without)."""
    m = 4200.0
    shape = _box() if drag else _box(cd_vertical=0.0, cd_horizontal=0.0)
    period = 6.0
    sea = water.regular_sea(0.4, period, heading_deg=210.0, phase_rad=0.3, gravity_mps2=G)
    vessel = _vessel(2.0 * math.pi / period)
    draft = m / (RHO * 6.0)
    x_e0 = np.array([2.0, -1.0, 1.0 - draft + 0.15])
    v_e0 = np.array([0.2, -0.1, 0.3])
    fixed = _floating(shape, m, FixedSupport(G), sea, x_e0, v_e0, stepper)
    x_s0, v_s0 = _to_support(vessel, 0.0, x_e0, v_e0)
    moving = _floating(shape, m, vessel, sea, x_s0, v_s0, stepper)
    e0 = _earth(vessel, 0.0, x_s0, v_s0)
    assert np.allclose(e0[0], x_e0, rtol=0, atol=1e-13) and np.allclose(e0[1], v_e0, rtol=0, atol=1e-13)
    worst_x = worst_v = 0.0
    moved = 0.0
    for t in np.linspace(0.25, 30.0, 120):
        a = fixed.advance_to(float(t))
        b = moving.advance_to(float(t))
        assert a.strings[0].tension_n == 0.0 and b.strings[0].tension_n == 0.0
        assert 0.0 < a.water.submergence_m < 2.0
        xb, vb = _earth(vessel, float(t), b.position_m, b.velocity_mps)
        worst_x = max(worst_x, float(np.abs(xb - np.array(a.position_m)).max()))
        worst_v = max(worst_v, float(np.abs(vb - np.array(a.velocity_mps)).max()))
        moved = max(moved, float(np.abs(np.array(b.position_m) - x_s0).max()))
    assert worst_x < 1e-8 and worst_v < 1e-8
    assert moved > 0.3  # the frames differ by the vessel's motion: the support-frame track is not the earth's


def _linear_heave(shape: water.LoadShape, m: float, a_m: float, omega: float) -> tuple[complex, float]:
    """(Z, k): the complex heave amplitude about the draft of the linear model, z = Re(Z e^{i w t}) for the
    wave eta = a cos(w t) at the box (deep water, k = w^2 / g): (m + A33(d)) z'' + K z = K eta + (rho V(d) +
    A33(d)) dw/dt at the submerged centroid (d/2 below still water), K = rho g A_w, dw/dt = -w^2 a e^{-k d/2}
    cos(w t)."""
    k = omega * omega / G
    d = m / (RHO * 6.0)
    a33 = shape.added_mass_at(d)[0]
    K = RHO * G * 6.0
    force = K * a_m - (RHO * 6.0 * d + a33) * omega * omega * a_m * math.exp(-k * d / 2.0)
    return force / (K - (m + a33) * omega * omega), k


def _heave_misfit(a_m: float) -> tuple[float, complex]:
    """max |z - z_lin| / |Z| over 5 wave periods, and Z / a."""
    m = 4200.0
    shape = _box(cd_vertical=0.0, cd_horizontal=0.0)
    period = 3.0
    omega = 2.0 * math.pi / period
    sea = water.regular_sea(a_m, period, heading_deg=0.0, gravity_mps2=G)
    Z, k = _linear_heave(shape, m, a_m, omega)
    d = m / (RHO * 6.0)
    # the surge's steady state too: (m + A11) x'' = (rho V + A11) du/dt, so x' = ratio u (no drift)
    a11 = RHO * 12.0 * d / 2.0
    ratio = (RHO * 6.0 * d + a11) / (m + a11)
    u0 = ratio * a_m * omega * math.exp(-k * d / 2.0)
    z0 = 1.0 - d
    sim = _floating(shape, m, FixedSupport(G), sea, (0.0, 0.0, z0 + Z.real), (u0, 0.0, -(omega * Z).imag))
    worst = 0.0
    for t in np.linspace(0.05, 5.0 * period, 300):
        s = sim.advance_to(float(t))
        z_lin = z0 + (Z * np.exp(1j * omega * t)).real
        worst = max(worst, abs(s.position_m[2] - z_lin))
    return worst / abs(Z), Z / a_m


def test_a_floating_box_heaves_with_the_closed_form_linear_response_of_the_model():
    """3 s waves (k d/2 = 0.15, (w/w_n)^2 = 0.54, box/wave length 0.21): |Z/a| = 1.178, against 1.062 without
    the added mass (and 1 for a box following the surface).  The misfit is second order in the amplitude:
    max |z - z_lin| / |Z| = 3.2e-4 at a = 1e-3 m, 3.2e-5 at 1e-4 m (0.46 a / d, d the draft) -- 10x for 10x,
    to 5 %."""
    big, ratio = _heave_misfit(1e-3)
    small, again = _heave_misfit(1e-4)
    assert again == pytest.approx(ratio, rel=1e-14)  # (linear: the same Z / a)
    m = 4200.0
    omega = 2.0 * math.pi / 3.0
    k = omega * omega / G
    d = m / (RHO * 6.0)
    K = RHO * G * 6.0
    dry = (K - RHO * 6.0 * d * omega * omega * math.exp(-k * d / 2.0)) / (K - m * omega * omega)
    assert abs(abs(ratio) - dry) > 300.0 * big  # the added mass is seen, far beyond the misfit
    assert small < 5e-5
    assert 9.5 < big / small < 10.5
