"""``multistring-sim design splash --time-domain``: the simplified method's case simulated beside it
(analysis/splash_zone.time_domain_lowering on the network core with the load node's water)."""

from __future__ import annotations

import json
import math

import pytest

from multistring_sim.analysis import splash_zone as sz
from multistring_sim.errors import ConfigError
from multistring_sim.physics.hydro import LoadShape

G = 9.81


def _parser():
    import argparse

    from multistring_sim.cli import splash_cmd
    p = argparse.ArgumentParser()
    splash_cmd.register_action(p.add_subparsers())
    return p


ARGS = ['splash', '--shape', 'sphere', '--radius-m', '0.5', '--mass-kg', '2000', '--stiffness-n-per-m', '1e6',
        '--lowering-speed', '1.0', '--tp', '6', '--hs', '0.5', '--time-domain', '--seeds', '1', '--json']


def test_time_domain_beside_the_simplified_method(capsys):
    """One realisation, a 0.5 m sphere lowered at 1 m/s through Hs 0.5 m: the load starts at rest in
    the air on its stretched sling, paid out at the speed it moves, so the tension is M g there
    (the largest tension is at least that) and T - F_static is 0 in the air (the first stage's window
    starts a quarter height above the surface); every stage is reached."""
    p = _parser()
    args = p.parse_args(ARGS)
    args.func(args)
    out = json.loads(capsys.readouterr().out)
    (td,) = out['time_domain']
    assert td['duration_s'] == pytest.approx(3.0)
    assert td['max_tension_n'] >= 2000.0 * G * (1.0 - 1e-12)
    assert [s['submergence_m'] for s in td['stages']] == [0.0, 0.5, 1.0, 2.0]
    for s in td['stages']:
        assert math.isfinite(s['max_dynamic_n']) and math.isfinite(s['min_dynamic_n'])
        assert s['simplified_hydrodynamic_n'] > 0.0 and s['ratio'] >= 0.0
    assert td['stages'][0]['max_dynamic_n'] >= 0.0  # (0 in the air part of its window)
    case = sz.SplashCase(LoadShape('sphere', radius_m=0.5), 2000.0, lowering_speed_mps=1.0, stiffness_n_per_m=1e6)
    assert td['simplified_max_total_n'] == max(s.total_n for s in sz.splash_check(case, 0.5, 6.0).stages)


def test_time_domain_needs_hs_and_the_stiffness():
    p = _parser()
    i = ARGS.index('--hs')
    args = p.parse_args(ARGS[:i] + ARGS[i + 2:])
    with pytest.raises(ConfigError, match='--time-domain'):
        args.func(args)
    i = ARGS.index('--stiffness-n-per-m')
    args = p.parse_args(ARGS[:i] + ARGS[i + 2:])
    with pytest.raises(ConfigError, match='--stiffness-n-per-m'):
        args.func(args)


# ---------------------------------------------------------------------------------------------
# the crane tip moving with the vessel

TIP = (-12.0, 7.0, 10.0)


def _vessel_sea(hs=1.5, tp=8.0, seed=0):
    case = sz.SplashCase(LoadShape('box', length_m=3.0, width_m=2.0, height_m=2.0), 20000.0,
                         stiffness_n_per_m=2e6)
    return case, sz._lowering_sea(case, hs, tp, seed, 128, -25.0, G, sz.CraneTip(TIP))


def test_the_moving_crane_tips_sea_is_the_one_that_moves_the_vessel():
    """The vessel is motion/irregular.py's for the same Hs, Tp, gamma, seed (bit for bit), the water is that
    realisation's (sea_from_irregular: the same arrays), and the still water is 25 m below the tip with the
    vessel at its mean position (the MRP 15 m above it)."""
    import numpy as np

    from multistring_sim.motion import water
    from multistring_sim.motion.irregular import irregular_sea
    case, (vessel, sea) = _vessel_sea()
    own = irregular_sea(1.5, 8.0, gamma=case.gamma, seed=0, n_frequencies=128, lever_arm_m=TIP, gravity_mps2=G)
    assert np.array_equal(vessel.compiled(0.0, 0.0)[1], own.compiled(0.0, 0.0)[1])
    assert np.array_equal(sea.params, water.sea_from_irregular(own, mrp_above_swl_m=15.0).params)
    assert sea.swl_z_m == TIP[2] - 25.0


def test_the_stages_depth_under_still_water_is_the_waters_submergence_less_the_elevation():
    """The lowering bins its stages by the bottom's depth under still water in the earth frame
    (analysis/splash_zone._earth_z of the support-frame position): it equals the node water's own
    submergence (under the local surface) minus the local elevation, to round-off, on the moving vessel."""

    from multistring_sim.motion import water
    case, (vessel, sea) = _vessel_sea()
    nw = water.node_water(sea, case.shape, vessel)
    bottom = float(case.shape.params[4])
    for t in (0.0, 3.3, 11.7):
        x = (0.4, -0.2, -24.0)
        r = nw.reading_for(vessel, t, x, (0.0, 0.0, 0.0))
        h = sea.swl_z_m - (sz._earth_z(vessel, t, x) - bottom)
        assert h == pytest.approx(r.submergence_m - r.elevation_m, abs=1e-12)
        assert abs(sz._earth_z(vessel, t, x) - (x[2] + TIP[2])) > 1e-3  # the tip does move


def test_the_crane_tips_linear_vertical_motion_is_the_exact_frames_to_second_order_in_the_angles():
    """crane_tip_vertical_sigma's linear vertical motion z = heave - pitch r_x + roll r_y (R = Rz Ry Rx):
    against the tip's exact height (hydro.support_to_earth of the support's origin) over 300 s, the
    difference is bounded by the second-order terms |r_x| th^3/6 + |r_y| (ph^3/6 + th^2 |ph|/2) +
    |r_z| (th^2 + ph^2)/2 (th, ph the pitch and roll there) at every sample -- a wrong sign would be off by
    first-order terms, far above it; its standard deviations are the sums over the components."""
    import numpy as np

    from multistring_sim.physics import hydro
    _, (vessel, _sea) = _vessel_sea()
    m = vessel.motion
    rx, ry, rz = TIP
    c = np.asarray(m.coeff)
    cz = c[2] - c[4] * rx + c[3] * ry
    out = np.empty(15)
    worst_first = 0.0
    for t in np.linspace(0.0, 300.0, 601):
        q = np.real(c @ np.exp(1j * m.omega_rps * t))
        hydro.support_to_earth(m.compiled(t, t)[1], float(t), np.zeros(3), np.zeros(3), out)
        lin = float(np.real(cz @ np.exp(1j * m.omega_rps * t)))
        ph, th = abs(q[3]), abs(q[4])
        bound = abs(rx) * th ** 3 / 6 + abs(ry) * (ph ** 3 / 6 + th * th * ph / 2) + abs(rz) * (th * th + ph * ph) / 2
        assert abs((out[2] - rz) - lin) <= bound * (1.0 + 1e-9) + 1e-12
        worst_first = max(worst_first, abs(q[4] * rx) + abs(q[3] * ry))
    assert worst_first > 0.1  # the angles' first-order terms are large: the check has teeth
    s = sz.crane_tip_vertical_sigma(m)
    p = np.abs(cz) ** 2 / 2
    assert s == pytest.approx((math.sqrt(p.sum()), math.sqrt((m.omega_rps ** 2 * p).sum()),
                               math.sqrt((m.omega_rps ** 4 * p).sum())), rel=1e-14)


def test_time_domain_with_the_crane_tip_moving_with_the_vessel(capsys):
    """--crane-tip-m: the same sphere case from a crane tip on the davit vessel (head seas): every stage is
    reached, the report carries the tip and its vertical motion's standard deviations (the first
    realisation's vessel)."""
    from multistring_sim.motion.irregular import irregular_sea
    p = _parser()
    args = p.parse_args(ARGS + ['--crane-tip-m', *map(str, TIP)])
    args.func(args)
    out = json.loads(capsys.readouterr().out)
    (td,) = out['time_domain']
    assert td['crane_tip']['lever_arm_m'] == list(TIP) and td['crane_tip']['rao_table'] == 'davit_vessel'
    own = irregular_sea(0.5, 6.0, seed=0, n_frequencies=128, lever_arm_m=TIP, gravity_mps2=G)
    assert td['crane_tip_sigma'] == pytest.approx(list(sz.crane_tip_vertical_sigma(own.motion)), rel=1e-14)
    for s in td['stages']:
        assert math.isfinite(s['max_dynamic_n']) and math.isfinite(s['min_dynamic_n'])
    assert td['max_tension_n'] > 2000.0 * G * 0.5
