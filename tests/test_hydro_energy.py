"""The energy of the load with the water (physics/hydro.py's module doc, "Energy"):

    E = 1/2 v^T (m I + A(h)) v + m g z + U_b(h),   U_b = rho g int_0^h V,
    dE/dt = v . T + P_drag + P_slam + P_wave

* the buoyancy potential against its closed forms (box, cylinder, sphere) and dU_b/dh = rho g V;
* the power terms in calm water against their closed forms (-1/2 rho C_D A |v|^3 per axis, -1/2 hdot v^T A' v);
* the rate identity along the equation of motion (node_accel) in a wave, fixed support and a vessel, by a
  central difference (its error O(dt^2));
* against the network's simulation (rtol = atol = 1e-12): a sphere dropped into calm water and sinking,
  and a box bobbing in and out, close E(t) - E(0) = int (P_drag + P_slam) dt (the power integrated by
  Gauss-Legendre between the located events, where it is smooth); with slam_on_exit off and drag the
  energy never grows; a floating box whose added mass is constant (a table's last row below its draft)
  conserves E over 10 periods, and with the volume law E - int P_slam is conserved while E is not.

Compiled and plain (and the whole file once more under NUMBA_DISABLE_JIT=1).
"""

from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import pytest

from multistring_sim.motion import water
from multistring_sim.motion.vessel import HarmonicVesselMotion
from multistring_sim.physics import geometry, hydro, jit
from multistring_sim.physics.jit import plain
from multistring_sim.physics.kinematics import FixedSupport, compiled_motion
from multistring_sim.physics.model import RigidStrings, Scenario
from multistring_sim.physics.network import NetworkSimulation

G = 9.81
RHO = 1025.0
SUPPORT = FixedSupport(G)
FIXED = compiled_motion(SUPPORT, 0.0, 0.0)
#: Gauss-Legendre nodes per piece, and the longest piece (s): the power is analytic between events, so
#: the quadrature's error (~ (omega dt)^(2 n) / (2 n)!) is far below the integrator's.
GAUSS_N = 12
PIECE_S = 0.1


def _both(name):
    fn = getattr(hydro, name)
    return [fn, plain(fn)]


def _calm() -> water.Sea:
    return water.Sea(np.empty(0), np.empty(0), np.empty(0), np.empty(0), gravity_mps2=G, swl_z_m=0.0)


def _box(**kw) -> water.LoadShape:
    args = {'length_m': 3.0, 'width_m': 2.0, 'height_m': 2.0, 'g_mps2': G, 'rho_kgpm3': RHO}
    args.update(kw)
    return water.LoadShape('box', **args)


def _sphere(**kw) -> water.LoadShape:
    return water.LoadShape('sphere', radius_m=0.5, g_mps2=G, rho_kgpm3=RHO, **kw)


# ---------------------------------------------------------------------------------------------
# the buoyancy potential and the power terms

@pytest.mark.parametrize('fn', _both('buoyancy_potential_j'))
def test_buoyancy_potential_is_rho_g_times_the_integral_of_the_submerged_volume(fn):
    box = _box().params
    cyl = water.LoadShape('vertical_cylinder', radius_m=1.2, height_m=2.0, g_mps2=G, rho_kgpm3=RHO).params
    sph = _sphere().params
    rg = RHO * G
    assert fn(box, -0.3) == 0.0 and fn(box, 0.0) == 0.0
    for h in (0.3, 1.0, 2.0, 3.5):
        hs = min(h, 2.0)
        assert fn(box, h) == pytest.approx(rg * 6.0 * (hs * hs / 2.0 + 2.0 * (h - hs)), rel=1e-15)
        ap = math.pi * 1.44
        assert fn(cyl, h) == pytest.approx(rg * ap * (hs * hs / 2.0 + 2.0 * (h - hs)), rel=1e-15)
    R = 0.5
    for h in (0.2, 0.5, 0.9, 1.0, 1.7):
        hs = min(h, 2 * R)
        # int_0^h pi s^2 (3 R - s) / 3 ds, then the whole volume per metre
        exact = math.pi * (R * hs ** 3 / 3.0 - hs ** 4 / 12.0) + 4.0 / 3.0 * math.pi * R ** 3 * (h - hs)
        assert fn(sph, h) == pytest.approx(rg * exact, rel=1e-14)
    # dU_b/dh = rho g V(h) (central differences: O(dh^2) of U''' = rho g A_w')
    for p, shape in ((box, _box()), (sph, _sphere())):
        for h in (0.13, 0.61, 0.87):
            dh = 1e-5
            d = (fn(p, h + dh) - fn(p, h - dh)) / (2.0 * dh)
            assert d == pytest.approx(rg * shape.submerged_volume_m3(h), rel=1e-8)


def _node(shape: water.LoadShape, sea: water.Sea | None = None, motion: object = SUPPORT) -> np.ndarray:
    return water.node_water(sea or _calm(), shape, motion).params


@pytest.mark.parametrize('variant', ['compiled', 'plain'])
@pytest.mark.parametrize('exit_on', [True, False])
def test_calm_water_powers_are_drag_and_half_the_added_mass_rate_times_v_squared(variant, exit_on):
    """Calm water, fixed support: P_drag = -1/2 rho (C_D_v A_p |w|^3 + C_D_h (A_x |u|^3 + A_y |v|^3)),
    P_slam = -1/2 hdot (A11' (u^2 + v^2) + A33' w^2) with hdot = -w (the term the force drops on exit
    when slam_on_exit is off, its kinetic energy still falling: then P_slam = +1/2 hdot v^T A' v), P_wave = 0;
    the water's energy 1/2 v^T A v + U_b."""
    power = hydro.node_power_w if variant == 'compiled' else plain(hydro.node_power_w)
    energy = hydro.node_energy_j if variant == 'compiled' else plain(hydro.node_energy_j)
    shape = _box(slam_on_exit=exit_on)
    hp = _node(shape)
    a11inf = RHO * 12.0  # Ca = 1 on the displaced volume
    for z, v in (((0.0, 0.0, 0.3), (0.4, -0.2, -1.3)), ((0.0, 0.0, -0.4), (-0.1, 0.3, 0.9)),
                 ((0.0, 0.0, 2.0), (0.1, 0.0, -1.0))):
        x = np.array(z)
        vv = np.array(v)
        out = np.empty(4)
        power(hp, FIXED[0], FIXED[1], 0.0, x, vv, out)
        h = 1.0 - x[2]
        if h <= 0.0:
            assert list(out) == [0.0, 0.0, 0.0, 0.0]
            assert energy(hp, FIXED[0], FIXED[1], 0.0, x, vv) == 0.0
            continue
        hs = min(h, 2.0)
        drag = -0.5 * RHO * 1.05 * (6.0 * abs(v[2]) ** 3 + 2.0 * hs * abs(v[0]) ** 3 + 3.0 * hs * abs(v[1]) ** 3)
        a33, da33 = shape.added_mass_at(h)
        da11 = a11inf / 2.0 if h < 2.0 else 0.0
        hdot = -v[2]
        vtv = da11 * (v[0] ** 2 + v[1] ** 2) + da33 * v[2] ** 2
        slam = -0.5 * hdot * vtv if (hdot > 0.0 or exit_on) else 0.5 * hdot * vtv
        assert out[1] == pytest.approx(drag, rel=1e-14)
        assert out[2] == pytest.approx(slam, rel=1e-14, abs=1e-12)
        assert out[3] == 0.0
        assert out[0] == out[1] + out[2] + out[3]
        if hdot > 0.0 or not exit_on:
            assert out[2] <= 0.0
        a11 = a11inf * hs / 2.0
        e = 0.5 * (a11 * (v[0] ** 2 + v[1] ** 2) + a33 * v[2] ** 2) + RHO * G * 6.0 * (hs * hs / 2 + 2.0 * (h - hs))
        assert energy(hp, FIXED[0], FIXED[1], 0.0, x, vv) == pytest.approx(e, rel=1e-14)


def _wave_sea() -> water.Sea:
    return water.Sea(np.array([0.7, 1.1]), np.array([0.6, 0.3]), np.array([0.4, 2.0]), np.array([0.3, 2.4]),
                     depth_m=40.0, gravity_mps2=G, swl_z_m=0.0)


def _earth_energy(hp, kind, mp, t, x_s, v_s, m):
    """1/2 v_e^T (m I + A_e) v_e + m g z_e + U_b(h) in the seakeeping frame, from node_frame / node_reading."""
    fr = np.empty(hydro.NODE_FRAME_SIZE)
    hydro.node_frame(kind, mp, t, x_s, v_s, fr)
    rd = np.empty(hydro.NODE_READING_SIZE)
    hydro.node_reading(hp, kind, mp, t, x_s, v_s, rd)
    ve = fr[3:6]
    kin = 0.5 * (m * float(ve @ ve) + float(rd[6:9] @ (ve * ve)))
    return kin + m * G * fr[2] + hydro.buoyancy_potential_j(hp[hydro.NODE_HEADER:int(hp[2])], rd[1]), fr


def _vessel() -> HarmonicVesselMotion:
    rng = np.random.default_rng(5)
    w = np.array([0.7, 1.1])
    amp = np.array([0.5, 0.4, 0.6, 0.08, 0.06, 0.04])[:, None]
    coeff = amp * (rng.normal(size=(6, 2)) + 1j * rng.normal(size=(6, 2))) / 2.0
    return HarmonicVesselMotion(w, coeff, (-8.0, 3.0, 6.0), G)


@pytest.mark.parametrize('support', ['fixed', 'vessel'])
@pytest.mark.parametrize('shape', ['box', 'sphere'])
def test_the_energy_rate_along_the_equation_of_motion_is_the_strings_and_the_waters_power(support, shape):
    """In a two-component wave (Wheeler, finite depth), drag on: along (m I + A) a_rel = m f_app + T + F
    (node_accel) with a constant string force T, the central difference of E (seakeeping frame) over +-dt
    equals v_e . T_e + node_power_w's total.  The states at +-dt are the Taylor steps x +- v dt + a dt^2/2,
    v +- a dt: their O(dt^2) velocity error is the same on both sides and cancels, so the difference is
    E' + O(dt^2): with dt = 1e-4 s and frequencies ~1 rad/s, 1e-7 of the terms' scale covers it."""
    motion = SUPPORT if support == 'fixed' else _vessel()
    lw = water.LoadShape('box', length_m=3.0, width_m=2.0, height_m=2.0, g_mps2=G, rho_kgpm3=RHO) \
        if shape == 'box' else water.LoadShape('sphere', radius_m=0.8, g_mps2=G, rho_kgpm3=RHO)
    hp = _node(lw, _wave_sea(), motion)
    t = 3.7
    kind, mp = compiled_motion(motion, t, t)
    m = 9000.0
    T = np.array([800.0, -500.0, 40000.0])
    checked = 0
    for xs, vs in (((1.0, -0.5, -0.2), (0.3, -0.2, -0.7)), ((-0.5, 0.8, 0.5), (-0.4, 0.5, 0.6))):
        x = np.array(xs)
        v = np.array(vs)
        if support == 'vessel':  # the same places relative to the sea: below the support's origin
            x = x + np.array([8.0, -3.0, -6.0])
        height = lw.params[hydro.S_H]
        rd = np.empty(hydro.NODE_READING_SIZE)
        for _ in range(8):  # lower or raise it until it is 45 % (first) or 60 % (second) under the local surface
            hydro.node_reading(hp, kind, mp, t, x, v, rd)
            x[2] += rd[1] - (0.45 + 0.15 * checked) * height
        fa = np.array(motion.state(t).apparent_accel_mps2(x.tolist(), v.tolist()), dtype=float)
        a = np.empty(3)
        hydro.node_accel(hp, kind, mp, t, x, v, m, fa, T, a)
        dt = 1e-4
        ep, _ = _earth_energy(hp, *compiled_motion(motion, t + dt, t + dt), t + dt, x + v * dt + 0.5 * a * dt * dt,
                              v + a * dt, m)
        em, _ = _earth_energy(hp, *compiled_motion(motion, t - dt, t - dt), t - dt, x - v * dt + 0.5 * a * dt * dt,
                              v - a * dt, m)
        e0, fr = _earth_energy(hp, kind, mp, t, x, v, m)
        out = np.empty(4)
        hydro.node_power_w(hp, kind, mp, t, x, v, out)
        rows = fr[6:15].reshape(3, 3)
        t_e = rows @ T
        p_t = float(fr[3:6] @ t_e)
        hydro.node_reading(hp, kind, mp, t, x, v, rd)
        assert 0.05 < rd[2] < 0.95  # partly submerged: every term is there
        assert min(abs(out[1]), abs(out[2]), abs(out[3])) > 1.0
        scale = abs(p_t) + abs(out[1]) + abs(out[2]) + abs(out[3]) + m * G * float(np.abs(fr[3:6]).max())
        assert (ep - em) / (2.0 * dt) == pytest.approx(p_t + out[0], abs=1e-7 * scale)
        assert out[0] == out[1] + out[2] + out[3]
        checked += 1
    assert checked == 2


# ---------------------------------------------------------------------------------------------
# against the simulation

def _sim(shape: water.LoadShape, m: float, x0, v0=(0.0, 0.0, 0.0), stepper: str = 'auto') -> NetworkSimulation:
    """The load on a slack string (100 m from an anchor 20 m up): a free body in calm water."""
    geo = geometry.custom(['sling'], [(0.0, 0.0, 20.0)], [100.0])
    sc = Scenario(geo, m, RigidStrings(), initial_position_m=x0, initial_velocity_mps=v0, gravity_mps2=G)
    return NetworkSimulation(sc, SUPPORT, rtol=1e-12, atol=1e-12, water=water.node_water(_calm(), shape, SUPPORT),
                             stepper=stepper)


def _energy_includes_water() -> bool:
    """Whether NetworkSimulation.energy_j has the water's part (hydro.node_energy_j) yet."""
    sim = _sim(_box(), 4200.0, (0.0, 0.0, 0.0), (0.0, 0.0, -1.0))
    m = 4200.0
    dry = 0.5 * m * float(sim.V[0] @ sim.V[0]) + m * G * float(sim.X[0][2])
    return abs(sim.energy_j() - dry) > 1e-6 * abs(dry)


WATER_IN_ENERGY = _energy_includes_water()


def _total(sim: NetworkSimulation) -> float:
    """The load's energy with the water: energy_j, + the water's part while energy_j lacks it."""
    e = sim.energy_j()
    if not WATER_IN_ENERGY:
        e += hydro.node_energy_j(sim.water.params, FIXED[0], FIXED[1], sim.t, np.array(sim.X[0]), np.array(sim.V[0]))
    return e


def _power(sim: NetworkSimulation) -> np.ndarray:
    out = np.empty(4)
    hydro.node_power_w(sim.water.params, FIXED[0], FIXED[1], sim.t, np.array(sim.X[0]), np.array(sim.V[0]), out)
    return out


def _crossings(make, t_end: float, z_cuts: tuple[float, ...], dt: float = 0.005) -> list[float]:
    """The times the load's reference point passes the heights ``z_cuts`` (where the force law's second
    derivative jumps without an event: a sphere's h = R), from samples every dt by the root of the cubic
    Hermite interpolant of (z, zdot) (its error O(dt^4): ~1e-9 s here)."""
    from scipy.interpolate import CubicHermiteSpline
    from scipy.optimize import brentq
    sim = make()
    ts, zs, ws = [0.0], [float(sim.X[0][2])], [float(sim.V[0][2])]
    for t in np.arange(dt, t_end, dt):
        sim.advance_to(float(t))
        ts.append(sim.t)
        zs.append(float(sim.X[0][2]))
        ws.append(float(sim.V[0][2]))
    out = []
    for zc in z_cuts:
        for i in range(len(ts) - 1):
            if (zs[i] - zc) * (zs[i + 1] - zc) < 0.0:
                sp = CubicHermiteSpline(ts[i:i + 2], zs[i:i + 2], ws[i:i + 2])
                out.append(brentq(lambda t, sp=sp, zc=zc: float(sp(t)) - zc, ts[i], ts[i + 1], xtol=1e-15))
    return out


def _balance(make, t_end: float, z_cuts: tuple[float, ...] = ()):
    """(E(t_end) - E(0), int_0^t_end P dt (4 parts), the events, E samples): a first run finds the events
    (where the power is not smooth), a second integrates the power by Gauss-Legendre between them."""
    first = make()
    events = sorted({e.t_s for e in first.advance_to(t_end).events})
    cuts = sorted([0.0, *[t for t in events if 0.0 < t < t_end], *_crossings(make, t_end, z_cuts), t_end])
    xg, wg = np.polynomial.legendre.leggauss(GAUSS_N)
    sim = make()
    e0 = _total(sim)
    acc = np.zeros(4)
    samples = [(0.0, e0)]
    for a, b in zip(cuts, cuts[1:], strict=False):
        # t = a + (b - a) (3 s^2 - 2 s^3): at an entry or exit a sphere's wetted radius grows as
        # sqrt(t - t_event) (von Karman's A33' ~ sqrt h), smooth in s; a smooth integrand stays smooth
        n = max(1, math.ceil((b - a) / PIECE_S))
        for i in range(n):
            lo, hi = i / n, (i + 1) / n
            for xi, wi in zip(xg, wg, strict=True):
                sk = 0.5 * (lo + hi) + 0.5 * (hi - lo) * xi
                sim.advance_to(a + (b - a) * sk * sk * (3.0 - 2.0 * sk))
                acc += 0.5 * (hi - lo) * wi * (b - a) * 6.0 * sk * (1.0 - sk) * _power(sim)
            samples.append((sim.t, _total(sim)))
    sim.advance_to(t_end)
    return _total(sim) - e0, acc, events, samples


def _tol(m: float, shape: water.LoadShape, speed_mps: float) -> float:
    """The energy's error from the states' (rtol = atol = 1e-12, integrated over ~10^3-10^4 steps: 1e-10 m,
    m/s): dE = (m g + B_max) dz + (m + A33) |v| dv."""
    return 1e-10 * ((m + RHO * shape.volume_m3) * G + (m + shape.added_mass_inf_kg) * speed_mps)


@pytest.mark.parametrize('stepper', ['kernel', 'scipy'])
def test_a_sphere_sinking_through_calm_water_loses_the_drag_and_slamming_work(stepper):
    """Dropped 1 m onto calm water, heavier than water: it enters, submerges and sinks, always downwards
    (so the drag's |v|^3 is smooth).  E(t) - E(0) = int (P_drag + P_slam) dt to the integrator's error;
    the energy only falls; the entry's slamming took energy (von Karman's law: P_slam < 0 throughout)."""
    m = 1500.0
    shape = _sphere()
    # h = R (the reference point, the centre, at the surface): von Karman's A33'' and the drag area's
    # slope jump there (no event), so the quadrature cuts there too
    dE, work, _, samples = _balance(lambda: _sim(shape, m, (0.0, 0.0, 1.5), stepper=stepper), 3.0, z_cuts=(0.0,))
    assert work[3] == 0.0
    assert work[1] < 0.0 and work[2] < 0.0
    assert abs(work[2]) > 100.0 * _tol(m, shape, 5.0) and abs(work[1]) > 100.0 * _tol(m, shape, 5.0)
    assert dE == pytest.approx(work[0], abs=_tol(m, shape, 5.0))
    es = [e for _, e in samples]
    assert all(b <= a + _tol(m, shape, 5.0) for a, b in zip(es, es[1:], strict=False))


@pytest.mark.parametrize('stepper', ['kernel', 'scipy'])
def test_a_box_bobbing_in_and_out_of_calm_water_closes_its_balance_with_the_slamming_work(stepper):
    """A floating box (draft 0.68 m) dropped from 1.5 m, no drag: it enters, bobs out of the water and back
    (entry and exit events).  Only the momentum term works: E(t) - E(0) = int P_slam dt to the integrator's
    error; the energy falls at each entry and (slam_on_exit, the default) rises while it leaves."""
    m = 4200.0
    shape = _box(cd_vertical=0.0, cd_horizontal=0.0)
    dE, work, kinds, samples = _balance(lambda: _sim(shape, m, (0.0, 0.0, 2.5), stepper=stepper), 6.0)
    assert work[1] == 0.0 and work[3] == 0.0
    tol = _tol(m, shape, 6.0)
    assert dE == pytest.approx(work[0], abs=tol)
    assert dE < -1000.0 * tol
    es = np.array([e for _, e in samples])
    assert np.any(np.diff(es) > 1000.0 * tol)  # the exits return the added mass's momentum


@pytest.mark.parametrize('stepper', ['kernel', 'scipy'])
def test_without_slamming_on_exit_the_energy_in_calm_water_never_grows(stepper):
    """slam_on_exit off, drag on: drag and the momentum term only take (P_drag, P_slam <= 0 at every
    state), so E is non-increasing along the whole bobbing motion, to the integrator's error -- sampled
    every 0.01 s over 8 s (dropped from 5 m: an entry, an exit, a second entry)."""
    m = 3000.0
    shape = _box(slam_on_exit=False, cd_vertical=0.3)
    sim = _sim(shape, m, (0.0, 0.0, 6.0), stepper=stepper)
    tol = _tol(m, shape, 10.0)
    e_prev = _total(sim)
    kinds = set()
    drop = 0.0
    for t in np.arange(0.01, 8.0, 0.01):
        s = sim.advance_to(float(t))
        kinds.update(e.kind.value for e in s.events)
        p = _power(sim)
        assert p[1] <= 0.0 and p[2] <= 0.0
        e = _total(sim)
        assert e <= e_prev + tol
        drop += e_prev - e
        e_prev = e
    assert {'water_entry', 'water_exit'} <= kinds
    assert drop > 1e4  # it did lose energy


def test_a_floating_box_with_a_constant_added_mass_conserves_its_energy():
    """Floating at its draft 0.683 m with an added-mass table whose last row is 0.3 m: A33 is constant
    over the heave (+-0.05 m), so without drag nothing works: E is constant over 10 periods to the
    integrator's error, at 400 samples."""
    m = 4200.0
    shape = _box(cd_vertical=0.0, cd_horizontal=0.0, added_mass_table=((0.1, 4000.0), (0.3, 6000.0)))
    draft = m / (RHO * 6.0)
    sim = _sim(shape, m, (0.0, 0.0, 1.0 - draft + 0.05))
    period = 2.0 * math.pi * math.sqrt((m + 6000.0) / (RHO * G * 6.0))
    e0 = _total(sim)
    tol = _tol(m, shape, 0.2)
    es = []
    for t in np.linspace(0.0, 10.0 * period, 401)[1:]:
        sim.advance_to(float(t))
        es.append(_total(sim))
        assert 0.3 < 1.0 - sim.X[0][2] < 2.0
    assert max(abs(e - e0) for e in es) <= tol
    # the motion has the energy of its amplitude: 1/2 rho g A_w eps^2 = 75 J >> tol
    assert 1e6 * tol < 0.5 * RHO * G * 6.0 * 0.05 ** 2


def test_a_floating_box_with_the_volume_law_conserves_energy_less_the_slamming_work():
    """The same box with the volume law: A33 grows with the draft, so the momentum term works each
    half-period (P_slam = 1/2 A33' zdot^3) and E is not constant (by >> the tolerance), but
    E(t) - int_0^t P_slam is, to the integrator's error."""
    m = 4200.0
    shape = _box(cd_vertical=0.0, cd_horizontal=0.0)
    draft = m / (RHO * 6.0)
    period = 2.0 * math.pi * math.sqrt((m + shape.added_mass_at(draft)[0]) / (RHO * G * 6.0))
    dE, work, _, samples = _balance(lambda: _sim(shape, m, (0.0, 0.0, 1.0 - draft + 0.05)), 3.0 * period)
    tol = _tol(m, shape, 0.2)
    assert dE == pytest.approx(work[2], abs=tol)
    es = np.array([e for _, e in samples])
    assert es.max() - es.min() > 1e3 * tol


def test_energy_j_includes_the_water():
    """NetworkSimulation.energy_j = 1/2 m v^2 + m g z + hydro.node_energy_j (asked of network.py's owner)."""
    if not WATER_IN_ENERGY:
        pytest.skip('NetworkSimulation.energy_j has no water yet (requests.md: to bodycore from hydro)')
    m = 4200.0
    sim = _sim(_box(), m, (0.0, 0.0, 0.2), (0.1, 0.0, -1.0))
    dry = 0.5 * m * float(sim.V[0] @ sim.V[0]) + m * G * float(sim.X[0][2])
    wet = hydro.node_energy_j(sim.water.params, FIXED[0], FIXED[1], sim.t, np.array(sim.X[0]), np.array(sim.V[0]))
    assert wet > 0.0
    assert sim.energy_j() == pytest.approx(dry + wet, rel=1e-14)


@pytest.mark.skipif(not jit.ENABLED, reason='already running as plain Python (NUMBA_DISABLE_JIT=1)')
def test_this_file_passes_as_plain_python():
    env = dict(os.environ, NUMBA_DISABLE_JIT='1')
    r = subprocess.run([sys.executable, '-m', 'pytest', '-q', '-p', 'no:cacheprovider', '-x',
                        '-k', 'not sinking and not bobbing and not never_grows and not floating', __file__],
                       env=env, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]
