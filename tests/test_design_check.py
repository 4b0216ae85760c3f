"""Design check over an acceleration envelope, and the `multistring-sim design` command."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from multistring_sim.analysis.design import Envelope, design_check, parse_envelope
from multistring_sim.cli import design_cmd
from multistring_sim.errors import ConfigError, DesignInfeasibleError
from multistring_sim.physics.geometry import custom, four_string, two_string

G = 9.81


def eq_3_9_extremes(m: float, H: float, lf: float, ls: float, X: float, Z: float, ymin: float,
                    ymax: float) -> tuple[float, float]:
    # largest and smallest string tension of eq. (3.9) over the box
    # |X''| <= X, |Z''| <= Z, Y'' in [ymin, ymax]
    ell = math.sqrt(H * H + (lf / 2) ** 2 + (ls / 2) ** 2)
    hi = m / 4 * ((ymax + G) / H + 2 * X / ls + 2 * Z / lf) * ell
    lo = m / 4 * ((ymin + G) / H - 2 * X / ls - 2 * Z / lf) * ell
    return hi, lo


def test_four_string_check_worst_cases_equal_eq_3_9_at_the_box_corners() -> None:
    geo = four_string(2.0, 2.0, 1.0)
    env = Envelope((-1.0, -0.5, -2.0), (1.0, 0.5, 1.5), ellipsoid_samples=50)
    res = design_check(geo, 1.0, env)
    hi, lo = eq_3_9_extremes(1.0, 2.0, 2.0, 1.0, 1.0, 0.5, -2.0, 1.5)
    assert lo > 0  # all taut everywhere: the pull-only and minimum-norm statics agree
    for s in res.strings:
        assert s.max_tension_n == pytest.approx(hi, rel=1e-12)
        assert s.min_quasi_static_tension_n == pytest.approx(lo, rel=1e-12)
    static = 1.0 * G / 4 * math.sqrt(4 + 1 + 0.25) / 2
    assert res.worst_margin == pytest.approx(lo / static, rel=1e-12)
    assert res.points_checked == 8 + 51
    assert res.slack_criterion_ok == (lo / static >= 0.1)


def test_dnv_criterion_fails_below_ten_percent_and_names_the_string() -> None:
    # V at 30 deg: margin at (X'', Y'') = 1 + Y''/g - |X''| / (g tan 30deg)
    geo = two_string(30.0, 1.0)
    f = 0.95  # X'' = f g tan(alpha) leaves 5 % of the static tension
    x = f * G * math.tan(math.radians(30.0))
    res = design_check(geo, 1.0, Envelope((-x, 0.0, 0.0), (x, 0.0, 0.0), ellipsoid_samples=0))
    assert res.worst_margin == pytest.approx(1 - f, abs=1e-12)
    assert not res.slack_criterion_ok and not res.ok
    assert res.limiting_string in ('s1', 's2')
    env = Envelope((-x, 0.0, 0.0), (x, 0.0, 0.0), ellipsoid_samples=0)
    ok = design_check(geo, 1.0, env, warn_margin=0.04)
    assert ok.slack_criterion_ok


def test_swl_is_checked_against_the_pull_only_tensions() -> None:
    # Within eq. 2.63's limit the largest tension over |X''| <= x is eq. 2.62's T1 at X'' = x.
    geo, a = two_string(20.0, 1.0), math.radians(20.0)
    x = 0.5 * G * math.tan(a)
    t1 = 0.5 * (G / math.cos(a) + x / math.sin(a))
    env = Envelope((-x, 0.0, 0.0), (x, 0.0, 0.0), ellipsoid_samples=10)
    assert design_check(geo, 1.0, env, safe_working_load_n=t1 * 1.001).swl_ok
    res = design_check(geo, 1.0, env, safe_working_load_n=t1 * 0.999)
    assert res.swl_ok is False and not res.ok
    assert max(s.max_tension_n for s in res.strings) == pytest.approx(t1, rel=1e-12)


def test_v_with_lateral_envelope_swings_sideways_and_its_tensions_grow() -> None:
    # across its plane the V swings into the apparent gravity: margin sqrt(g^2 + ydd^2) / g >= 1, worst at
    # ydd = 0; the largest tension at |ydd| = 0.5: m sqrt(g^2 + 0.25) / (2 cos 20 deg)
    res = design_check(two_string(20.0, 1.0), 2.0, parse_envelope('y=0.5', 20))
    assert res.balanced_everywhere
    assert res.worst_margin == pytest.approx(1.0, rel=1e-12)
    assert res.strings[0].max_tension_n == pytest.approx(2.0 * math.sqrt(G * G + 0.25) / (2 * math.cos(
        math.radians(20.0))), rel=1e-12)


def test_ellipsoid_samples_lie_on_the_inscribed_ellipsoid() -> None:
    env = Envelope((-1.0, -2.0, 0.0), (3.0, 2.0, 1.0), ellipsoid_samples=100)
    pts = np.array(env.ellipsoid_points())
    c, r = np.array([1.0, 0.0, 0.5]), np.array([2.0, 2.0, 0.5])
    np.testing.assert_allclose(pts[0], c)
    np.testing.assert_allclose(np.sum(((pts[1:] - c) / r) ** 2, axis=1), 1.0, rtol=1e-14)
    assert len(env.corners()) == 8


def test_parse_envelope_rejects_bad_text() -> None:
    assert parse_envelope('x=-1:2,z=3').upper_mps2 == (2.0, 0.0, 3.0)
    for bad in ('', 'q=1', 'x=1,x=2', 'x=a:b', 'x=2:1', 'x=nan'):
        with pytest.raises(ConfigError):
            parse_envelope(bad)


def run(argv: list[str]) -> int:
    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers(dest='command', required=True)
    design_cmd.register(sub)
    args = parser.parse_args(argv)
    return int(args.func(args))


def test_cli_alpha_json_reproduces_55_01_deg(capsys: pytest.CaptureFixture[str]) -> None:
    assert run(['design', 'alpha', '--xdd-max', str(G), '--ydd-min', str(-0.3 * G), '--ydd-max', str(0.7 * G),
                '--json']) == 0
    out = json.loads(capsys.readouterr().out)
    assert round(out['alpha_deg'], 2) == 55.01
    assert out['stability_binds'] is True and out['stops_dead_at_first_switch'] is True
    assert out['tension_n'] > 0


def test_cli_alpha_plots_are_written_without_nan(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert run(['design', 'alpha', '--xdd-max', str(G), '--ydd-min', str(G), '--ydd-max', str(G),
                '--plots', str(tmp_path), '--json']) == 0
    out = json.loads(capsys.readouterr().out)
    # stability does not bind (Y''min = g): the worst tension's minimum, tan^3 alpha = X''max / (g + Y''max) = 1/2
    # (38.4390497 deg); bounded Brent on that flat minimum finds it to ~sqrt(eps) rad (~1e-6 deg), which is why
    # the plot's name (alpha to 6 digits, 38.4390|497: either side of 38.43905) is built from the answer
    assert out['alpha_deg'] == pytest.approx(math.degrees(math.atan(0.5 ** (1 / 3))), abs=1e-5)
    pngs = sorted(p.name for p in tmp_path.glob('*.png'))
    assert pngs == [f"margin_map_v_alpha{out['alpha_deg']:g}.png", 'optimal_alpha.png', 'optimal_alpha_map.png']
    for csv_file in tmp_path.glob('*.csv'):
        text = csv_file.read_text()
        assert 'nan' not in text.lower() and 'inf' not in text.lower()


def test_cli_four_string_defaults_are_the_thesis_example(capsys: pytest.CaptureFixture[str]) -> None:
    assert run(['design', 'four-string', '--json']) == 0
    out = json.loads(capsys.readouterr().out)
    assert out['length_front_m'] == pytest.approx(2.0, abs=1e-6)
    assert out['length_side_m'] == pytest.approx(2.0, abs=1e-6)


def test_cli_infeasible_design_raises_and_writes_no_plot(tmp_path: Path) -> None:
    with pytest.raises(DesignInfeasibleError, match='lifts the load'):
        run(['design', 'alpha', '--xdd-max', '1', '--ydd-min', '-10', '--ydd-max', '0',
             '--plots', str(tmp_path)])
    assert not any(tmp_path.iterdir())


def test_cli_check_reads_a_scenario_yaml(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    cfg = tmp_path / 'four.yaml'
    cfg.write_text(yaml.safe_dump({'geometry': {'preset': 'four_string', 'height_m': 2.0,
                                                'length_front_m': 2.0, 'length_side_m': 1.0},
                                   'mass_kg': 1.0}))
    assert run(['design', 'check', str(cfg), '--envelope', 'x=1,y=0.5,z=-2:1.5', '--swl-n', '10',
                '--json']) == 0
    out = json.loads(capsys.readouterr().out)
    hi, lo = eq_3_9_extremes(1.0, 2.0, 2.0, 1.0, 1.0, 0.5, -2.0, 1.5)
    assert out['ok'] is True and out['swl_ok'] is True
    assert max(s['max_tension_n'] for s in out['strings']) == pytest.approx(hi, rel=1e-12)
    # the thesis ramp at t = 0.7 s (X'' = 1.4, Z'' = 2.8 -> ydd = -2.8): s3 slack, check fails
    assert run(['design', 'check', str(cfg), '--envelope', 'x=1.4:1.4,y=-2.8:-2.8', '--samples', '0']) == 1
    text = capsys.readouterr().out
    assert 'limited by s3' in text and 'RESULT: FAIL' in text


def test_custom_single_string_check() -> None:
    geo = custom(['hook'], [[0.0, 0.0, 0.0]], [3.0])
    res = design_check(geo, 5.0, parse_envelope('z=-1:2', 0), safe_working_load_n=5.0 * (G + 2.0))
    assert res.balanced_everywhere and res.ok
    assert res.strings[0].max_tension_n == pytest.approx(5.0 * (G + 2.0), rel=1e-14)
    assert res.worst_margin == pytest.approx((G - 1.0) / G, rel=1e-14)


def _main_or_skip():  # type: ignore[no-untyped-def]
    import importlib

    from multistring_sim.cli import main as cli_main
    for name in cli_main.COMMAND_MODULES:
        try:
            importlib.import_module(f'multistring_sim.cli.{name}')
        except ModuleNotFoundError as exc:
            pytest.skip(f'CLI module {name} is not in the tree yet ({exc})')
    return cli_main.main


def test_main_design_infeasible_exits_2_with_the_constraint(capsys: pytest.CaptureFixture[str]) -> None:
    main = _main_or_skip()
    assert main(['design', 'alpha', '--xdd-max', '9.81', '--ydd-min', '-2.943', '--ydd-max', '6.867',
                 '--alpha-max-deg', '50']) == 2
    err = capsys.readouterr().err
    assert 'stability' in err and 'by 5.0080 deg' in err and 'Traceback' not in err


def test_main_design_alpha_runs(capsys: pytest.CaptureFixture[str]) -> None:
    main = _main_or_skip()
    assert main(['design', 'alpha', '--xdd-max', '9.81', '--ydd-min', '9.81', '--ydd-max', '9.81', '--json']) == 0
    assert round(json.loads(capsys.readouterr().out)['alpha_deg'], 2) == 38.44


def test_cli_margin_map_equals_eq_2_63_everywhere(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import csv
    assert run(['design', 'margin-map', '--alpha-deg', '30', '--plots', str(tmp_path), '--json']) == 0
    out = json.loads(capsys.readouterr().out)
    assert out['xdd_lim_at_ydd_0_mps2'] == pytest.approx(G * math.tan(math.radians(30.0)), rel=1e-15)
    rows = list(csv.DictReader((tmp_path / 'margin_map_v_alpha30.csv').open()))
    assert len(rows) == 81 * 81
    t = math.tan(math.radians(30.0))
    for r in rows:
        x, z, m = float(r['xdd_mps2']), float(r['zdd_mps2']), float(r['margin'])
        # margin = (g - (|X''|/tan(alpha) - Y'')) / g: negative exactly where eq. (2.63) holds
        assert m == pytest.approx(1 + z / G - abs(x) / (G * t), abs=1e-12)
    assert (tmp_path / 'margin_map_v_alpha30.png').stat().st_size > 10_000
