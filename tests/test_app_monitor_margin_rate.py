"""The margin off the input -> pose path (issue 12): computed at a lower rate or cached while its inputs stay
the same, equal to the margin computed at every report at the instants it is computed, and the losses of
support (slack, free flight, swl_n) assessed from the snapshot at every report, never delayed."""

from __future__ import annotations

import math

import pytest

from multistring_sim.app.monitor import ERROR, Monitor
from multistring_sim.config import scenario_from_mapping
from multistring_sim.errors import ConfigError
from multistring_sim.physics.simulation import Simulation

G = 9.81
V30 = {'geometry': {'preset': 'two_string', 'alpha_deg': 30.0, 'drop_m': 1.0}, 'mass_kg': 2.0}
#: A sway of 1.5 x the V's limit: the margin goes negative, strings go slack and snap taut again.
SWAY = {'profile': 'sine', 'amplitude_mps2': [1.5 * G * math.tan(math.radians(30.0)), 0.0, 0.0], 'period_s': 2.0}
JUMP = {'geometry': {'preset': 'two_string', 'alpha_deg': 10.0, 'drop_m': 1.0}, 'mass_kg': 1.0,
        'strings': {'model': 'rigid', 'restitution': 0.0},
        'support': {'profile': 'sudden_stop', 'cruise_velocity_mps': [1.0, 0.0, 1.0], 'build_s': 3.0, 'coast_s': 0.5,
                    'stop_duration_s': 0.05}}


def _pair(mapping, margin_rate_hz):
    """The same scenario twice: a monitor computing the margin at every report and one at ``margin_rate_hz``."""
    out = []
    for rate in (None, margin_rate_hz):
        cfg = scenario_from_mapping(mapping)
        out.append(Monitor(Simulation(cfg.scenario, cfg.motion, cfg.settings), cfg.motion, margin_rate_hz=rate))
    return out


def _run(mon, n, dt=0.01):
    return [mon.tick(k * dt) for k in range(1, n + 1)]


def test_a_margin_at_a_lower_rate_equals_the_every_report_margin_at_its_instants():
    every, sparse = _pair({**V30, 'support': SWAY}, 5.0)
    a, b = _run(every, 400), _run(sparse, 400)
    fresh = [k for k, r in enumerate(b) if r.margin_fresh]
    # the first report, then the first report of each 0.2 s period of the 4 s
    assert [round(b[k].t_s, 2) for k in fresh] == [0.01] + [round(0.2 * i, 2) for i in range(1, 21)]
    # computed at each instant whose support state differs from the previous computed one's (sin(0.4 pi) ==
    # sin(0.6 pi): equal inputs, the cached margin)
    changed = [k for i, k in enumerate(fresh) if i == 0 or b[k].support != b[fresh[i - 1]].support]
    assert sparse.margins_computed == len(changed) >= 15
    assert every.margins_computed == 1 + sum(a[k].support != a[k - 1].support for k in range(1, 400)) >= 380
    for k in fresh:
        assert b[k].margin == a[k].margin and b[k].margin_t_s == b[k].t_s  # bit for bit
    by_t = {r.t_s: r.margin for r in a}
    for r in b:  # between its instants: the margin of its latest instant, said so
        assert r.margin == by_t[r.margin_t_s] and r.margin_t_s <= r.t_s < r.margin_t_s + 0.2 + 1e-12
    assert min(r.margin for r in a) < 0.0  # the sway does take the margin below 0


def test_the_losses_of_support_are_assessed_every_report_whatever_the_margin_rate():
    every, sparse = _pair({**V30, 'support': SWAY}, 1.0)
    a, b = _run(every, 400), _run(sparse, 400)

    def lost(r):
        return [e for e in r.errors if not e.startswith('margin')]
    assert [r.support_lost for r in b] == [r.support_lost for r in a]
    assert [lost(r) for r in b] == [lost(r) for r in a]
    assert any('slack' in e for r in a for e in lost(r))  # the sway slackens strings
    for ra, rb in zip(a, b, strict=True):  # the snapshot's own values are the same report by report
        assert (rb.snapshot.t_s, rb.mode, rb.displacement_m) == (ra.snapshot.t_s, ra.mode, ra.displacement_m)


def test_free_flight_is_an_error_at_once_with_the_margin_at_one_hz():
    every, sparse = _pair(JUMP, 1.0)
    a, b = _run(every, 420), _run(sparse, 420)
    first = next(k for k, r in enumerate(a) if 'free flight' in r.support_lost)
    assert 3.5 < a[first].t_s < 4.2
    assert b[first].level == ERROR and 'load in free flight' in b[first].errors
    assert all('free flight' not in r.support_lost for r in b[:first])
    assert not b[first].margin_fresh  # the margin carried from the latest 1 s instant; the ERROR is not


def test_a_held_support_reuses_the_margin_exactly_without_computing_it():
    cfg = scenario_from_mapping({**V30, 'support': {'profile': 'constant', 'accel_mps2': [1.0, 0.0, 0.0]}})
    mon = Monitor(Simulation(cfg.scenario, cfg.motion, cfg.settings), cfg.motion, margin_rate_hz=1.0)
    reports = _run(mon, 300)
    assert mon.margins_computed == 1  # the support state never changes: one balance for the 3 s
    assert all(r.margin_fresh and r.margin == reports[0].margin for r in reports)
    f = 1.0 / (G * math.tan(math.radians(30.0)))  # eq. 2.63: 1 - a / (g tan alpha)
    assert reports[-1].margin == pytest.approx(1.0 - f, abs=1e-9)


def test_the_monitor_forced_and_refused_margin_rates():
    every, sparse = _pair({**V30, 'support': SWAY}, 1.0)
    r0 = sparse.tick(0.01)
    r1 = sparse.report(sparse.advance(0.02)[0], fresh_margin=True)  # the caller's own grid (the node's)
    assert r1.margin_fresh and sparse.margins_computed == 2 and r0.margin_fresh
    r2 = sparse.report(sparse.advance(0.03)[0], fresh_margin=False)
    assert not r2.margin_fresh and r2.margin == r1.margin and r2.margin_t_s == r1.t_s
    cfg = scenario_from_mapping({**V30, 'support': SWAY})
    for bad in (0.0, -1.0, math.inf, math.nan):
        with pytest.raises(ConfigError) as err:
            Monitor(Simulation(cfg.scenario, cfg.motion, cfg.settings), cfg.motion, margin_rate_hz=bad)
        assert err.value.key == 'margin_rate_hz'
