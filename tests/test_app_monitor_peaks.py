"""The monitor's per-interval peak: every interval whose peak exceeds swl_n raises ERROR (issue 10.3)."""

from __future__ import annotations

import pytest

from multistring_sim.app.monitor import AlertLimits, Monitor
from multistring_sim.config import scenario_from_mapping
from multistring_sim.physics.simulation import Simulation

#: A 20 kg load dropped 0.4 m onto one elastic string (EA 2e5 N, zeta 0.05) under a fixed support:
#: it snatches at 0.2856 s (peak 5399.3 N), flies, snatches again at 0.8044 s (peak 4627.8 N, lower),
#: each catch lasting ~31 ms.  Peaks from sampling the core every 0.1 ms: a ~31 ms half-sine sampled
#: that finely is within T (pi dt / tau)^2 / 2 < 0.3 N of its top, the tolerance below.
SNATCH = {'geometry': {'preset': 'custom', 'strings': [{'name': 's1', 'anchor_m': [0, 0, 0], 'rest_length_m': 1.0}]},
          'mass_kg': 20.0, 'strings': {'model': 'elastic', 'axial_stiffness_n': 2.0e5, 'damping_ratio': 0.05},
          'initial': {'position_m': [0.0, 0.0, -0.6], 'velocity_mps': [0.0, 0.0, 0.0]},
          'support': {'profile': 'fixed'}}


def _monitor(mapping, limits=None):
    cfg = scenario_from_mapping(mapping)
    return Monitor(Simulation(cfg.scenario, cfg.motion, cfg.settings), cfg.motion, limits), cfg


def test_two_snatches_above_swl_the_second_lower_raise_two_errors():
    """Before: the alert fired only when the cumulative peak rose (2765 N then 2056 N: one ERROR)."""
    mon, _ = _monitor(SNATCH, AlertLimits(swl_n=4000.0))
    swl_at = []
    for k in range(10):  # reports at 0.05, 0.15, ... : every report instant is in free flight
        r = mon.tick(0.05 + 0.1 * k)
        assert r.snapshot.strings[0].tension_n == 0.0
        if any('tension above swl_n' in e for e in r.errors):
            swl_at.append(round(r.t_s, 2))
    assert swl_at == [0.35, 0.85]


def test_interval_peak_is_the_peak_since_the_previous_report():
    mon, _ = _monitor(SNATCH)
    r1 = mon.tick(0.35)
    r2 = mon.tick(0.55)
    r3 = mon.tick(0.85)
    assert r1.interval_peak_n['s1'] == pytest.approx(5399.27, abs=0.3)
    assert r2.interval_peak_n['s1'] == 0.0  # in free flight all interval long
    assert r3.interval_peak_n['s1'] == pytest.approx(4627.81, abs=0.3)
    assert r3.peak_n['s1'] == r1.interval_peak_n['s1']
