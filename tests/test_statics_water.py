"""The stability margin with the water on the load (physics/statics.py, "Water"; statics.WaterLoad):

* a fully submerged box on a V in calm water: static tensions (m g - rho g V) / (2 cos alpha), and under a
  level support acceleration (X'', Z'') the margin 1 + (m + A33) Z'' / W' - (m + A11) |X''| / (W' tan alpha)
  (eq. 2.63 with the weight in water W' and the added masses on the accelerations), computed here;
* a single string swung by a horizontal acceleration: margin |F| / W' with F the required force in water;
* the water's required force equals -(m f_app + F) - (-m f_app) of hydro.node_force at rest on a vessel (the
  added mass rebuilt from the gravity direction) to round-off;
* against the network's simulation: a box partly submerged on a rigid V at rest in calm water carries the
  static tensions of its weight in water, and its margin with the snapshot's water is 1;
* a load that floats at rest, and A11 != A22, are refused by name.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from multistring_sim.errors import ConfigError
from multistring_sim.motion import water
from multistring_sim.motion.vessel import HarmonicVesselMotion
from multistring_sim.physics import hydro
from multistring_sim.physics.geometry import custom, two_string
from multistring_sim.physics.kinematics import FixedSupport, SupportState, compiled_motion
from multistring_sim.physics.model import RigidStrings, Scenario
from multistring_sim.physics.network import NetworkSimulation
from multistring_sim.physics.statics import WaterLoad, margin_report, static_tensions

G = 9.81
RHO = 1025.0


def _accel(xdd: float = 0.0, zdd: float = 0.0) -> SupportState:
    return SupportState(linear_accel_mps2=(xdd, 0.0, zdd), gravity_mps2=(0.0, 0.0, -G))


def _box() -> water.LoadShape:
    return water.LoadShape('box', length_m=3.0, width_m=2.0, height_m=2.0, g_mps2=G, rho_kgpm3=RHO)


@pytest.mark.parametrize('alpha_deg', [15.0, 30.0, 50.0])
@pytest.mark.parametrize('xdd, zdd', [(0.0, 0.0), (1.2, 0.0), (-0.8, 1.5), (2.5, -2.0)])
def test_a_submerged_box_on_a_v_has_the_margin_of_eq_2_63_with_its_weight_in_water(alpha_deg, xdd, zdd):
    """Calm water, the box held fully submerged: buoyancy rho g V up, no Froude-Krylov, no drag (at rest),
    the added masses A11 = rho V, A33(inf) on the frame's acceleration.  In the inertial frame (m I + A) a0 =
    m g + B + T: F_z = (m + A33) Z'' + W', F_x = (m + A11) X'', T_1,2 = F_z / (2 cos a) -+ F_x / (2 sin a)."""
    shape = _box()
    m = 30000.0
    V = shape.volume_m3
    B = RHO * G * V
    a33 = shape.added_mass_inf_kg
    a11 = RHO * V
    geo = two_string(alpha_deg, 10.0)
    wl = WaterLoad((0.0, 0.0, B), (a11, a11, a33), B)
    a = math.radians(alpha_deg)
    w_in_water = m * G - B
    assert static_tensions(geo, m, G, B) == pytest.approx([w_in_water / (2 * math.cos(a))] * 2, rel=1e-14)
    r = margin_report(geo, m, _accel(xdd, zdd), wl)
    fz = (m + a33) * zdd + w_in_water
    fx = (m + a11) * xdd
    # s1 is the anchor at +x: it pulls the load towards +x
    t1 = fz / (2 * math.cos(a)) + fx / (2 * math.sin(a))
    t2 = fz / (2 * math.cos(a)) - fx / (2 * math.sin(a))
    assert r.tensions_n == pytest.approx((t1, t2), rel=1e-12, abs=1e-9 * m * G)
    margin = 1.0 + (m + a33) * zdd / w_in_water - (m + a11) * abs(xdd) / (w_in_water * math.tan(a))
    assert r.margin == pytest.approx(margin, rel=1e-12, abs=1e-13)
    assert r.weight_n == pytest.approx(w_in_water, rel=1e-15)
    if xdd:  # without the water the margin would be the dry one -- far from it
        dry = margin_report(geo, m, _accel(xdd, zdd))
        assert abs(dry.margin - r.margin) > 1e-3


def test_a_single_string_swung_by_a_horizontal_acceleration_has_margin_f_over_the_weight_in_water():
    """One string, the box half submerged in calm water, a horizontal support acceleration X'': the load
    swings to the apparent gravity; the string carries |F| with F = ((m + A11) X'', 0, m g - B) and its
    static tension is m g - B: margin |F| / (m g - B)."""
    shape = _box()
    m = 20000.0
    h = 1.0
    B = RHO * G * shape.submerged_volume_m3(h)
    a33, _ = shape.added_mass_at(h)
    a11 = RHO * 12.0 * shape.submerged_volume_m3(h) / shape.volume_m3
    geo = custom(['s'], [(0.0, 0.0, 10.0)], [10.0])
    xdd = 1.7
    r = margin_report(geo, m, _accel(xdd), WaterLoad((0.0, 0.0, B), (a11, a11, a33), B))
    assert r.swung
    f = math.hypot((m + a11) * xdd, m * G - B)
    assert r.tensions_n[0] == pytest.approx(f, rel=1e-12)
    assert r.margin == pytest.approx(f / (m * G - B), rel=1e-12)


def _vessel() -> HarmonicVesselMotion:
    rng = np.random.default_rng(11)
    w = np.array([0.6, 1.0])
    amp = np.array([0.5, 0.4, 0.6, 0.1, 0.07, 0.05])[:, None]
    coeff = amp * (rng.normal(size=(6, 2)) + 1j * rng.normal(size=(6, 2))) / 2.0
    return HarmonicVesselMotion(w, coeff, (-6.0, 2.0, 8.0), G)


@pytest.mark.parametrize('t', [0.0, 2.3, 7.1])
def test_the_waters_required_force_is_node_forces_equation_at_rest_on_a_vessel(t):
    """Held at rest in the support frame of a vessel in a wave (a_rel = 0): T = -m f_app - F with F of
    hydro.node_force at v = 0.  WaterLoad from the reading at that state (the explicit force and A11, A22,
    A33) rebuilds the frame's term -A a_frame from the support state's gravity direction: equal to
    round-off (1e-12 of the largest term)."""
    motion = _vessel()
    sea = water.Sea(np.array([0.6, 1.0]), np.array([0.8, 0.3]), np.array([0.2, 1.1]), np.array([0.3, 2.0]),
                    depth_m=50.0, gravity_mps2=G, swl_z_m=-3.0)
    nw = water.node_water(sea, _box(), motion)
    kind, mp = compiled_motion(motion, t, t)
    x = np.array([6.0, -2.0, -10.5])  # about 8.5 m below the MRP, still water 3 m below it
    zero = np.zeros(3)
    for _ in range(8):  # moved until its bottom is 1 m under the local surface (half submerged)
        reading = nw.reading(t, kind, mp, x, zero)
        x[2] += reading.submergence_m - 1.0
    assert 0.05 < reading.submerged_fraction < 0.95
    F = np.empty(3)
    A = np.empty(9)
    hydro.node_force(nw.params, kind, mp, t, x, zero, F, A)
    st = motion.state(t)
    wl = WaterLoad.of_reading(reading, 0.0)
    assert wl.added_mass_matrix(st.gravity_mps2) == pytest.approx(A.reshape(3, 3), rel=1e-13, abs=1e-10)
    assert wl.required_force_n(st, tuple(x)) == pytest.approx(-F, rel=1e-12, abs=1e-12 * float(np.abs(F).max()))


def test_a_partly_submerged_box_on_a_v_hangs_with_the_static_tensions_of_its_weight_in_water():
    """The network's simulation, rigid V, calm water, fixed support: the box (reference point at its
    centre, 0.4 m above still water, so 0.6 m submerged) released at the V's apex stays there and its
    strings carry (m g - rho g A 0.6) / (2 cos alpha) -- the statics with NodeWater.still_buoyancy_n; the
    margin with the snapshot's water is 1 (to round-off), the static tensions without the water are off
    by the buoyancy."""
    geo = two_string(30.0, 10.0)
    m = 30000.0
    shape = _box()
    sup = FixedSupport(G)
    # still water 10.4 m below the support: the reference point (at -10) 0.4 m above it
    sea = water.Sea(np.empty(0), np.empty(0), np.empty(0), np.empty(0), gravity_mps2=G, swl_z_m=-10.4)
    nw = water.node_water(sea, shape, sup)
    sc = Scenario(geo, m, RigidStrings(), gravity_mps2=G)
    sim = NetworkSimulation(sc, sup, rtol=1e-12, atol=1e-12, water=nw)
    s = sim.advance_to(5.0)
    B = RHO * G * 6.0 * 0.6
    assert nw.still_buoyancy_n(sup, geo.rest_point_m) == pytest.approx(B, rel=1e-14)
    exact = (m * G - B) / (2.0 * math.cos(math.radians(30.0)))
    assert [st.tension_n for st in s.strings] == pytest.approx([exact, exact], rel=1e-10)
    wl = nw.water_load(sup, s.water, geo.rest_point_m)
    assert static_tensions(geo, m, G, wl.static_buoyancy_n) == pytest.approx([exact, exact], rel=1e-13)
    r = margin_report(geo, m, sup.state(5.0), wl)
    assert r.margin == pytest.approx(1.0, abs=1e-10)
    assert r.tensions_n == pytest.approx([exact, exact], rel=1e-10)
    assert static_tensions(geo, m, G)[0] - exact == pytest.approx(B / (2.0 * math.cos(math.radians(30.0))),
                                                                  rel=1e-12)


def test_a_vessel_supports_still_buoyancy_is_at_its_mean_position():
    """On a vessel the static reference is the vessel at its mean position: the support's origin at its
    lever arm (here 8 m above the MRP), level; still water 3 m below the MRP: a reference point 11 m below
    the support's origin (3 m below the MRP) has the box's bottom 1 m lower, 1 m under still water."""
    motion = _vessel()
    sea = water.Sea(np.empty(0), np.empty(0), np.empty(0), np.empty(0), gravity_mps2=G, swl_z_m=-3.0)
    nw = water.node_water(sea, _box(), motion)
    assert nw.still_buoyancy_n(motion, (0.0, 0.0, -11.0)) == pytest.approx(RHO * G * 6.0 * 1.0, rel=1e-14)
    assert nw.still_buoyancy_n(motion, (0.0, 0.0, -2.0)) == 0.0


def test_a_floating_load_and_unequal_lateral_added_masses_are_refused():
    geo = two_string(30.0, 10.0)
    with pytest.raises(ConfigError, match='water.static_buoyancy_n'):
        margin_report(geo, 1000.0, _accel(), WaterLoad((0.0, 0.0, 2e4), (0.0, 0.0, 0.0), 2e4))
    with pytest.raises(ConfigError, match='water.added_mass_kg'):
        WaterLoad((0.0, 0.0, 0.0), (1.0, 2.0, 3.0), 0.0)
    with pytest.raises(ConfigError, match='water'):
        WaterLoad((0.0, math.nan, 0.0), (0.0, 0.0, 0.0), 0.0)
    with pytest.raises(ConfigError, match='water.static_buoyancy_n'):
        WaterLoad((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), -1.0)


def test_a_wound_load_lowered_into_the_water_takes_the_static_buoyancy_of_its_moved_rest_point():
    """One string on a winch paid out from 10 m to 11 m at L'' = 0.2 m/s^2, still water 10.5 m below the
    anchor, the box's reference point at its centre: the moved rest point, 11 m below the anchor (z = -1),
    has its bottom 1.5 m under still water.  Held there moving down at L'':
    F_z = m (g - L'') - A33 L'' - B, static m g - B: margin (m (g - L'') - A33 L'' - B) / (m g - B)."""
    from multistring_sim.physics.statics import wound_margin_report
    shape = _box()
    sup = FixedSupport(G)
    sea = water.Sea(np.empty(0), np.empty(0), np.empty(0), np.empty(0), gravity_mps2=G, swl_z_m=-0.5)
    nw = water.node_water(sea, shape, sup)
    geo = custom(['s'], [(0.0, 0.0, 10.0)], [10.0])
    m = 40000.0
    seen = []
    h = 1.5
    B = RHO * G * shape.submerged_volume_m3(h)
    a33 = shape.added_mass_at(h)[0]

    def water_at(p):
        seen.append(p)
        return WaterLoad((0.0, 0.0, B), (0.0, 0.0, a33), nw.still_buoyancy_n(sup, p))
    r, g, _ = wound_margin_report(geo, m, sup.state(0.0), [11.0], [0.5], [0.2], water_at)
    assert seen == [g.rest_point_m] and g.rest_point_m[2] == pytest.approx(-1.0, abs=1e-12)
    assert nw.still_buoyancy_n(sup, g.rest_point_m) == pytest.approx(B, rel=1e-12)
    assert r.margin == pytest.approx((m * (G - 0.2) - a33 * 0.2 - B) / (m * G - B), rel=1e-12)
