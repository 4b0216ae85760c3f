"""The monitor's margin with the water on the load (issue 15 item 2): the snapshot's water reading and the
still-water buoyancy at the rest point passed to the statics (``NodeWater.water_load``), report by report."""

from __future__ import annotations

import numpy as np
import pytest

from multistring_sim.app.monitor import Monitor
from multistring_sim.app.offline import NetworkRun
from multistring_sim.motion import water
from multistring_sim.physics.geometry import two_string
from multistring_sim.physics.kinematics import FixedSupport
from multistring_sim.physics.model import RigidStrings, Scenario
from multistring_sim.physics.simulation import IntegratorSettings
from multistring_sim.physics.statics import margin_report

G = 9.81
RHO = 1025.0


def test_the_margin_of_a_box_swinging_through_calm_water_is_the_statics_with_the_snapshots_water():
    """A box 0.6 m deep in calm water on a rigid V, swinging across the V's plane: each report's margin is
    the statics' margin with that snapshot's water (buoyancy, added mass, drag) to the bit, 1 at rest
    (the weight in water is the static reference) and not the dry margin while the water drags the box."""
    geo = two_string(30.0, 10.0)
    sup = FixedSupport(G)
    sea = water.Sea(np.empty(0), np.empty(0), np.empty(0), np.empty(0), gravity_mps2=G, swl_z_m=-10.4)
    nw = water.node_water(sea, water.LoadShape('box', length_m=3.0, width_m=2.0, height_m=2.0, g_mps2=G,
                                               rho_kgpm3=RHO), sup)
    sc = Scenario(geo, 30000.0, RigidStrings(), gravity_mps2=G, initial_velocity_mps=(0.0, 0.3, 0.0))
    mon = Monitor(NetworkRun(sc, sup, IntegratorSettings(), water=nw), sup)
    wet_differs = 0
    for k in range(1, 41):
        r = mon.tick(0.05 * k)
        wl = nw.water_load(sup, r.snapshot.water, geo.rest_point_m)
        assert r.margin == margin_report(geo, sc.mass_kg, r.support, wl).margin
        wet_differs += r.margin != margin_report(geo, sc.mass_kg, r.support).margin
    assert wet_differs >= 20  # the water's drag and added mass are in the margin
    rest = Monitor(NetworkRun(Scenario(geo, 30000.0, RigidStrings(), gravity_mps2=G), sup, IntegratorSettings(),
                              water=nw), sup).tick(1.0)
    assert rest.margin == pytest.approx(1.0, abs=1e-10) and rest.snapshot.water.submerged_fraction == \
        pytest.approx(0.3, rel=1e-12)


def test_a_load_that_floats_has_no_margin_and_no_margin_alert_and_the_monitor_carries_on():
    """3 t of box whose still-water buoyancy at the V's apex (0.6 m deep: rho g 3.6 m^3 = 36.2 kN) exceeds its
    weight (29.4 kN): it floats (the end of a launch), so the margin does not apply -- NaN, 'n/a: the load
    floats' on /diagnostics, no margin ERROR -- and the monitor goes on reporting; off both its strings the load
    is in free flight, still the snapshot's ERROR."""
    geo = two_string(30.0, 10.0)
    sup = FixedSupport(G)
    sea = water.Sea(np.empty(0), np.empty(0), np.empty(0), np.empty(0), gravity_mps2=G, swl_z_m=-10.4)
    nw = water.node_water(sea, water.LoadShape('box', length_m=3.0, width_m=2.0, height_m=2.0, g_mps2=G,
                                               rho_kgpm3=RHO), sup)
    assert nw.still_buoyancy_n(sup, geo.rest_point_m) > 3000.0 * G
    mon = Monitor(NetworkRun(Scenario(geo, 3000.0, RigidStrings(), gravity_mps2=G), sup, IntegratorSettings(),
                             water=nw), sup)
    reports = [mon.tick(0.1 * k) for k in range(1, 11)]
    for r in reports:
        assert np.isnan(r.margin) and dict(r.values())['margin'] == 'n/a: the load floats'
        assert not any(e.startswith('margin') for e in r.errors) and not any(w.startswith('margin') for w in r.warnings)
    assert 'load in free flight' in reports[-1].errors  # it rose off both strings: the snapshot says so
