"""``multistring-sim design splash --time-domain``: the simplified method's case simulated beside it
(analysis/splash_zone.time_domain_lowering on the network core with the load node's water)."""

from __future__ import annotations

import inspect
import json
import math

import pytest

from multistring_sim.analysis import splash_zone as sz
from multistring_sim.errors import ConfigError
from multistring_sim.physics.hydro import LoadShape
from multistring_sim.physics.network import NetworkSimulation

HAS_WATER = 'water' in inspect.signature(NetworkSimulation).parameters
G = 9.81


def _parser():
    import argparse

    from multistring_sim.cli import splash_cmd
    p = argparse.ArgumentParser()
    splash_cmd.register_action(p.add_subparsers())
    return p


ARGS = ['splash', '--shape', 'sphere', '--radius-m', '0.5', '--mass-kg', '2000', '--stiffness-n-per-m', '1e6',
        '--lowering-speed', '1.0', '--tp', '6', '--hs', '0.5', '--time-domain', '--seeds', '1', '--json']


@pytest.mark.skipif(not HAS_WATER, reason='the network core has no water slot yet (NetworkSimulation(water=))')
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


@pytest.mark.skipif(HAS_WATER, reason='the network core takes the water')
def test_time_domain_is_refused_by_name_without_the_network_water_slot():
    p = _parser()
    args = p.parse_args(ARGS)
    with pytest.raises(ConfigError, match='time_domain'):
        args.func(args)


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
