"""The lossless V's free swing from the event-driven core against the exact references (issue 5 items 1-2)."""

from __future__ import annotations

import math

import pytest

from multistring_sim.analysis import closed_forms as cf
from multistring_sim.analysis.v_sweeps import comparison_rows, excursions_m, simulate_free_swing, v_release_point_m
from multistring_sim.physics.geometry import two_string

G = 9.81
CASES = [(math.pi / 6, math.pi / 6), (math.pi / 18, math.pi / 10), (math.pi / 36, math.pi / 20),
         (math.pi / 180, math.pi / 30), (math.pi / 18, math.pi / 6)]


def test_release_point_is_on_the_trailing_string() -> None:
    geo = two_string(10.0, 1.0)
    x = v_release_point_m(geo, 0.3)
    a = geo.strings[1].anchor_m   # s2, the rear anchor, holds a load swung forward
    assert math.dist(x, a) == pytest.approx(geo.strings[1].rest_length_m, rel=1e-15)
    assert x[0] > 0.0


@pytest.mark.parametrize(('alpha', 'theta0'), CASES)
def test_core_period_equals_the_exact_elliptic_period(alpha: float, theta0: float) -> None:
    sw = simulate_free_swing(alpha, theta0)
    exact = cf.nonlinear_period_s(alpha, theta0, sw.length_m)
    # the core locates events to round-off with DOP853 at rtol 1e-12: 1e-9 is its stated goal
    assert sw.period_s == pytest.approx(exact, rel=1e-9)
    assert sw.switch_times_s[0] == pytest.approx(exact / 4, rel=1e-9)


@pytest.mark.parametrize(('alpha', 'theta0'), CASES)
def test_core_tension_extremes_equal_eq_2_43(alpha: float, theta0: float) -> None:
    sw = simulate_free_swing(alpha, theta0, mass_kg=2.0)
    t_max, t_min = cf.swing_tension_extremes_n(2.0, alpha, theta0)
    assert sw.max_tension_n == pytest.approx(t_max, rel=1e-9)
    assert sw.min_tension_n == pytest.approx(t_min, rel=1e-9)


@pytest.mark.parametrize(('alpha', 'theta0'), CASES)
def test_core_excursions_equal_the_geometry_of_the_turning_point(alpha: float, theta0: float) -> None:
    sw = simulate_free_swing(alpha, theta0)
    dx, dz = excursions_m(alpha, theta0, sw.length_m)
    assert sw.max_horizontal_m == pytest.approx(dx, abs=1e-9)
    assert sw.max_rise_m == pytest.approx(dz, abs=1e-9)


def test_table_shows_where_the_approximations_are_poor() -> None:
    # Against the core: SCPA is poor when theta0 is small against tan(alpha); the energy method is
    # off by several percent everywhere in the thesis's range.
    rows = {(round(r['alpha_deg']), round(r['theta0_deg'])): r
            for r in comparison_rows([math.pi / 6, math.pi / 180], [math.pi / 6, math.pi / 30])}
    assert rows[(30, 6)]['scpa_rel_err'] < -0.3          # tan(alpha)/theta0 = 5.5
    assert abs(rows[(1, 30)]['scpa_rel_err']) < 0.02     # tan(alpha)/theta0 = 0.03
    assert all(abs(r['energy_rel_err']) > 0.02 for r in rows.values())
    assert all(abs(r['elliptic_vs_simulated']) < 1e-9 for r in rows.values())


def test_cli_periods_simulate_writes_tables_and_figures(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    import argparse
    import json

    from multistring_sim.cli import design_cmd
    parser = argparse.ArgumentParser()
    design_cmd.register(parser.add_subparsers(dest='command', required=True))
    args = parser.parse_args(['design', 'periods', '--simulate', '--json', '--plots', str(tmp_path)])
    assert args.func(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out['rows']) == len(out['simulated']) == 24   # thesis Figs 28-31: 6 alphas x 4 theta0
    assert max(abs(r['elliptic_vs_simulated']) for r in out['simulated']) < 1e-9
    assert sorted(p.name for p in tmp_path.iterdir()) == ['periods.csv', 'periods.png', 'periods_simulated.csv',
                                                          'tension_envelopes.png']
