"""An impact of a rigid string on a load in the water: the impulse in the metric of the dynamics, M + A(h)
(physics/network.py ``_impulse``: G = J (M + A)^-1 J^T with the load's added mass, hydro.node_free's block).

A 35 kg hook on a slack fall, a 1500 kg box 0.3 m into calm water (A33(h) = A33(inf) h / H, A11 likewise)
hanging below it on one sling, both moving vertically: when the sling is at its length with its ends
separating, the plastic impulse leaves both at the common velocity of the momentum balance

    v = (m_h v_h + (m + A33) v_l) / (m_h + m + A33)

and the kinetic energy in the metric M + A falls by 1/2 mu (v_h - v_l)^2, mu = m_h (m + A33) / (m_h + m + A33).
The load's own speed may grow (the hook's momentum passes to it): the ratio |v+| / |v-| of the load's speed,
what a switch's ``load_speed_*`` fields give, is not the energy of a network's impact -- never above 1 only
in M + A, which the IMPACT event carries (``kinetic_energy_before_j`` / ``_after_j``)."""

from __future__ import annotations

import numpy as np
import pytest

from multistring_sim.motion import water
from multistring_sim.physics import geometry
from multistring_sim.physics.kinematics import FixedSupport
from multistring_sim.physics.model import RigidStrings, Scenario
from multistring_sim.physics.network import NetworkSimulation

G = 9.81
M_LOAD, M_HOOK, FALL_M, SLING_M, H_IN_M = 1500.0, 35.0, 6.0, 2.5, 0.3


def _snatch(v_hook: float, v_load: float, stepper: str) -> tuple[NetworkSimulation, float]:
    """The hook 0.5 m above its fall's full length, the sling at its length, the box's bottom H_IN_M under the
    still water; the velocities set: the initial resolution takes the impact.  Returns (sim, A33)."""
    sup = FixedSupport(G)
    shape = water.LoadShape('box', length_m=6.0, width_m=2.4, height_m=1.0, bottom_below_ref_m=1.5, g_mps2=G)
    z_hook = -(FALL_M - 0.5)
    z_load = z_hook - SLING_M
    swl = z_load - 1.5 + H_IN_M
    sea = water.Sea(np.empty(0), np.empty(0), np.empty(0), np.empty(0), gravity_mps2=G, swl_z_m=swl)
    geo = geometry.hook(FALL_M, M_HOOK, [SLING_M])
    sim = NetworkSimulation(Scenario(geo, M_LOAD, RigidStrings(0.0), gravity_mps2=G), sup, rtol=1e-13, atol=1e-13,
                            water=water.node_water(sea, shape, sup), stepper=stepper)
    sim.set_points_state({'load': ((0.0, 0.0, z_load), (0.0, 0.0, v_load)),
                          'hook': ((0.0, 0.0, z_hook), (0.0, 0.0, v_hook))})
    return sim, shape.added_mass_at(H_IN_M)[0]


@pytest.mark.parametrize('stepper', ['kernel', 'scipy'])
@pytest.mark.parametrize(('v_hook', 'v_load'), [(0.8, 0.0), (0.4, -0.6), (1.5, 1.0)])
def test_a_sling_snatching_a_load_in_water_leaves_the_momentum_balance_with_its_added_mass(stepper, v_hook, v_load):
    sim, a33 = _snatch(v_hook, v_load, stepper)
    assert a33 == pytest.approx(0.3 * sim.water.shape.added_mass_inf_kg, rel=1e-15) and a33 > 1000.0
    ml = M_LOAD + a33
    v = (M_HOOK * v_hook + ml * v_load) / (M_HOOK + ml)
    assert sim.V[0][2] == pytest.approx(v, rel=1e-12, abs=1e-13)
    assert sim.V[1][2] == pytest.approx(v, rel=1e-12, abs=1e-13)
    assert np.abs(sim.V[:, :2]).max() <= 1e-13
    kinds = [e.kind.name for e in sim.pending]
    assert kinds.count('IMPACT') == 1
    # kinetic energy in M + A: falls by the plastic loss 1/2 mu dv^2; the load alone speeds up here
    before = 0.5 * (M_HOOK * v_hook ** 2 + ml * v_load ** 2)
    after = 0.5 * (M_HOOK + ml) * v ** 2
    mu = M_HOOK * ml / (M_HOOK + ml)
    assert before - after == pytest.approx(0.5 * mu * (v_hook - v_load) ** 2, rel=1e-12)
    assert after < before
    impact = next(e for e in sim.pending if e.kind.name == 'IMPACT')
    assert impact.load_speed_before_mps == pytest.approx(abs(v_load), abs=1e-13)
    assert impact.load_speed_after_mps == pytest.approx(abs(v), rel=1e-12)
    if v_load == 0.0 or abs(v) > abs(v_load):
        assert impact.load_speed_after_mps > impact.load_speed_before_mps  # the load's speed ratio > 1
    # the event's energies: the whole network's, in M + A
    assert impact.kinetic_energy_before_j == pytest.approx(before, rel=1e-12)
    assert impact.kinetic_energy_after_j == pytest.approx(after, rel=1e-12)
    assert impact.as_dict()['kinetic_energy_after_j'] == impact.kinetic_energy_after_j
