"""``multistring-sim design alpha|four-string|check|periods ...``: the thesis's design tools.

Accelerations in m/s^2.  ``alpha`` and ``four-string`` use the thesis's axes (X'' forward,
Y'' vertical up, Z'' lateral); ``check`` takes the support frame's (x forward, y left, z up);
for a rigid-body load (``load.body``) it checks the body's margin at its rest pose
(``statics.body_margin_report``) without the core's simulation.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

from ..analysis import design as ds
from ..errors import ConfigError


def _json_default(obj: object) -> object:
    if isinstance(obj, tuple):
        return list(obj)
    raise TypeError(type(obj).__name__)


def _print_json(data: dict[str, Any]) -> None:
    # allow_nan=False: a NaN or inf would be a bug; refuse to print it
    print(json.dumps(data, indent=2, allow_nan=False, default=_json_default))


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    parser = subparsers.add_parser(
        'design', help='design tools: optimal V angle, four-string spread, design check, periods',
        description='Design tools from the thesis (eq. 2.64, Sec. III.B) on the shared quasi-static '
                    'statics and margin.')
    sub = parser.add_subparsers(dest='design_command', required=True, metavar='ACTION')

    a = sub.add_parser('alpha', help="optimal V angle for an envelope (|X''| <= xdd-max, Y'' in [min, max])",
                       description="Minimise the V's largest string tension over |X''| <= XDD_MAX, "
                                   "YDD_MIN <= Y'' <= YDD_MAX (thesis axes: Y'' is vertical, up) subject "
                                   'to the quasi-static margin >= --min-margin at every vertex '
                                   '(0: eq. 2.63).')
    a.add_argument('--xdd-max', type=float, required=True, metavar='M', help="largest |X''|, m/s^2")
    a.add_argument('--ydd-min', type=float, required=True, metavar='M', help="smallest vertical Y'', m/s^2")
    a.add_argument('--ydd-max', type=float, required=True, metavar='M', help="largest vertical Y'', m/s^2")
    a.add_argument('--mass-kg', type=float, default=1.0)
    a.add_argument('--gravity', type=float, default=ds.G, metavar='M', help='g, m/s^2 (default 9.81)')
    a.add_argument('--min-margin', type=float, default=0.0,
                   help='required quasi-static margin at every vertex (0: thesis eq. 2.63; 0.1: DNV)')
    a.add_argument('--alpha-min-deg', type=float, default=1.0)
    a.add_argument('--alpha-max-deg', type=float, default=89.0)
    a.add_argument('--json', action='store_true', help='print one JSON object')
    a.add_argument('--plots', type=Path, metavar='DIR',
                   help='write optimal_alpha.png/.csv, optimal_alpha_map and the margin map at the optimum')
    a.set_defaults(func=alpha_command)

    f = sub.add_parser('four-string', help='optimal L_front, L_side for a given H (thesis Sec. III.B)',
                       description='Minimise the largest tension over L_front, L_side with every string '
                                   "taut at every vertex of |X''| <= XDD_MAX, |Z''| <= LATERAL_MAX, "
                                   "YDD_MIN <= Y'' <= YDD_MAX (thesis axes).  Defaults: the thesis's "
                                   'example, H = 1 m, lengths >= 0.2 m, all accelerations g/3, '
                                   "Y''min = -g/3.")
    f.add_argument('--height-m', type=float, default=1.0)
    f.add_argument('--xdd-max', type=float, default=ds.G / 3, metavar='M')
    f.add_argument('--lateral-max', type=float, default=ds.G / 3, metavar='M', help="largest |Z''|, m/s^2")
    f.add_argument('--ydd-min', type=float, default=-ds.G / 3, metavar='M')
    f.add_argument('--ydd-max', type=float, default=ds.G / 3, metavar='M')
    f.add_argument('--length-min-m', type=float, default=0.2)
    f.add_argument('--length-max-m', type=float, default=10.0)
    f.add_argument('--mass-kg', type=float, default=1.0)
    f.add_argument('--gravity', type=float, default=ds.G, metavar='M')
    f.add_argument('--min-margin', type=float, default=0.0)
    f.add_argument('--json', action='store_true')
    f.add_argument('--plots', type=Path, metavar='DIR', help='write four_string_map.png/.csv')
    f.set_defaults(func=four_string_command)

    c = sub.add_parser('check', help='worst-case tensions and margin of a scenario over an envelope',
                       description='Check a scenario YAML geometry over a support-acceleration envelope '
                                   '(box corners and a sampled inscribed ellipsoid) against the DNV slack '
                                   'criterion (margin >= --warn-margin) and a safe working load.')
    c.add_argument('config', type=Path, metavar='CONFIG',
                   help='scenario YAML (geometry, mass_kg, gravity_mps2)')
    c.add_argument('--envelope', required=True,
                   help="support-frame accelerations, m/s^2: 'x=MIN:MAX,y=MIN:MAX,z=MIN:MAX' (x forward, "
                        "y left, z up; 'x=A' means -A:A; a missing axis is 0)")
    c.add_argument('--samples', type=int, default=200, help='points on the ellipsoid (default 200)')
    c.add_argument('--warn-margin', type=float, default=ds.DNV_SLACK_MARGIN,
                   help='required margin (default 0.1: DNV, 10%% of static tension remains)')
    c.add_argument('--swl-n', type=float, default=None, help='safe working load of each string, N')
    c.add_argument('--set', action='append', default=[], metavar='KEY=VALUE', help='override a config key')
    c.add_argument('--json', action='store_true')
    c.set_defaults(func=check_command)

    p = sub.add_parser('periods', help='V free-swing periods: closed forms vs the exact nonlinear period',
                       description='Periods of the lossless V over alpha in {pi/6 ... pi/180} and theta0 in '
                                   '{pi/6, pi/10, pi/20, pi/30} (thesis Figs 28-31).')
    p.add_argument('--drop-m', type=float, default=1.0)
    p.add_argument('--simulate', action='store_true',
                   help='also run the event-driven core (lossless switch) for the exact period, the '
                        'tension extremes (eq. 2.43) and the excursions, and judge the closed forms by it')
    p.add_argument('--json', action='store_true')
    p.add_argument('--plots', type=Path, metavar='DIR', help='write periods.png/.csv')
    p.set_defaults(func=periods_command)

    mm = sub.add_parser('margin-map', help="the V's quasi-static margin over (X'', Y'') (Figs 87-92)",
                        description="Margin of a V of angle ALPHA over |X''| <= XDD_SPAN, Y'' in [YDD_MIN, "
                                    "YDD_MAX] (thesis axes), with eq. 2.63's boundary and the DNV 0.1 contour.")
    mm.add_argument('--alpha-deg', type=float, required=True)
    mm.add_argument('--xdd-span', type=float, default=ds.G, metavar='M')
    mm.add_argument('--ydd-min', type=float, default=-ds.G, metavar='M')
    mm.add_argument('--ydd-max', type=float, default=ds.G, metavar='M')
    mm.add_argument('--gravity', type=float, default=ds.G, metavar='M')
    mm.add_argument('--plots', type=Path, metavar='DIR', required=True, help='write margin_map_v_alpha*.png/.csv')
    mm.add_argument('--json', action='store_true')
    mm.set_defaults(func=margin_map_command)

    v = sub.add_parser('convergence', help="the thesis's forward Euler at growing dt vs the core (Figs 105-106)",
                       description='Driven V (alpha 10 deg, drop 1 m, 1 kg, r = 0) under a sudden stop that '
                                   'makes it jump; forward Euler (the thesis\'s Program_3 scheme) at dt = '
                                   '0.001 ... 0.05 s against the event-driven core.')
    v.add_argument('--t-end', type=float, default=5.0, metavar='S')
    v.add_argument('--json', action='store_true')
    v.add_argument('--plots', type=Path, metavar='DIR', help='write convergence.png/.csv')
    v.set_defaults(func=convergence_command)

    from . import splash_cmd  # DNV-RP-H103's simplified method through the splash zone
    splash_cmd.register_action(sub)


def alpha_command(args: argparse.Namespace) -> int:
    d = ds.optimal_alpha(args.xdd_max, args.ydd_min, args.ydd_max, mass_kg=args.mass_kg,
                         gravity_mps2=args.gravity, min_margin=args.min_margin,
                         alpha_min_deg=args.alpha_min_deg, alpha_max_deg=args.alpha_max_deg)
    files: list[str] = []
    if args.plots is not None:
        from ..analysis import design_plots as dp
        files += [str(x) for x in dp.optimal_alpha_figure(d, args.plots)]
        g = d.gravity_mps2
        files += [str(x) for x in dp.optimal_alpha_map(args.plots, zdd_min_mps2=d.zdd_min_mps2, g=g)]
        span = max(abs(d.xdd_max_mps2), 0.5 * g) * 1.5
        files += [str(x) for x in dp.margin_map_v(
            d.alpha_deg, args.plots, xdd_max_mps2=span, zdd_min_mps2=min(d.zdd_min_mps2, 0.0) - 0.5 * g,
            zdd_max_mps2=max(d.zdd_max_mps2, 0.0) + 0.5 * g, mass_kg=d.mass_kg, g=g)]
    if args.json:
        out = d.as_dict()
        out['files'] = files
        _print_json(out)
        return 0
    print(f'optimal alpha:        {d.alpha_deg:.4f} deg')
    print(f'largest tension:      {d.tension_n:.6g} N  ({d.tension_per_weight:.6g} m g)')
    print(f'stability binds:      {"yes" if d.stability_binds else "no"}  (stability needs alpha >= '
          f'{d.stability_alpha_deg:.4f} deg; tension alone is least at {d.unconstrained_alpha_deg:.4f} deg)')
    print(f'worst-vertex margin:  {d.margin_at_optimum:.6g} (required {d.min_margin:g})')
    dead = 'yes: with r = 0 the load stops dead at the first switch' if d.stops_dead_at_first_switch else 'no'
    print(f'alpha >= 45 deg:      {dead}')
    for x in files:
        print(f'wrote {x}')
    return 0


def four_string_command(args: argparse.Namespace) -> int:
    d = ds.optimal_four_string(args.height_m, args.xdd_max, args.lateral_max, args.ydd_min, args.ydd_max,
                               mass_kg=args.mass_kg, gravity_mps2=args.gravity,
                               length_min_m=args.length_min_m, length_max_m=args.length_max_m,
                               min_margin=args.min_margin)
    files: list[str] = []
    if args.plots is not None:
        from ..analysis import design_plots as dp
        files += [str(x) for x in dp.four_string_map(d, args.plots, xdd_max_mps2=abs(args.xdd_max),
                                                     lateral_max_mps2=abs(args.lateral_max),
                                                     zdd_min_mps2=args.ydd_min, zdd_max_mps2=args.ydd_max)]
    if args.json:
        out = d.as_dict()
        out['files'] = files
        _print_json(out)
        return 0
    print(f'H = {d.height_m:g} m:  L_front = {d.length_front_m:.6f} m, L_side = {d.length_side_m:.6f} m')
    print(f'largest tension:      {d.tension_n:.6g} N  ({d.tension_per_weight:.6g} m g)')
    print(f'worst-vertex margin:  {d.worst_margin:.3g} at (xdd, ydd, zdd) = {d.limiting_vertex_mps2} m/s^2')
    print(f'stability binds:      {"yes" if d.stability_binds else "no"}  (least tension ignoring slack: '
          f'L_front = {d.unconstrained_length_front_m:.4f}, L_side = {d.unconstrained_length_side_m:.4f} m, '
          f'{d.unconstrained_tension_n:.6g} N, worst margin {d.unconstrained_worst_margin:.4g})')
    for x in files:
        print(f'wrote {x}')
    return 0


def body_design_check(load: Any, mass_kg: float, g: float, env: ds.Envelope, warn_margin: float,
                      swl_n: float | None) -> ds.DesignCheck:
    """``design_check`` for a rigid-body load (``app.scenario.BodyLoad``): the body's margin at its rest
    pose (``statics.body_margin_report``, swung where its rig turns) over the envelope's points; the
    largest tensions are the quasi-static ones (pulling only: a string that would push counts 0)."""
    from ..physics.kinematics import SupportState
    from ..physics.statics import body_margin_report
    points = env.corners() + env.ellipsoid_points()
    names = tuple(load.geometry.names)
    t_max = {n: -math.inf for n in names}
    t_at = {n: points[0] for n in names}
    t_min = {n: math.inf for n in names}
    ratio = {n: math.inf for n in names}
    worst, worst_at, limiting, balanced = math.inf, points[0], None, True
    static: tuple[float, ...] = ()
    for p in points:
        state = SupportState(linear_accel_mps2=p, gravity_mps2=(0.0, 0.0, -g))
        rep = body_margin_report(load.spec, load.geometry, load.rest, state, dict(load.lifting_points))
        static = rep.static_tensions_n
        for n, t, ts in zip(names, rep.tensions_n, static, strict=True):
            if max(t, 0.0) > t_max[n]:
                t_max[n], t_at[n] = max(t, 0.0), p
            t_min[n] = min(t_min[n], t)
            if ts > 0.0:
                ratio[n] = min(ratio[n], t / ts)
        balanced = balanced and rep.balanced
        if rep.margin < worst:
            worst, worst_at, limiting = rep.margin, p, rep.limiting_string
    strings = tuple(ds.StringCheck(name=n, static_tension_n=float(ts), max_tension_n=float(t_max[n]),
                                   max_tension_at_mps2=t_at[n], min_quasi_static_tension_n=float(t_min[n]),
                                   min_ratio=float(ratio[n]) if math.isfinite(ratio[n]) else None,
                                   swl_ok=None if swl_n is None else bool(t_max[n] <= swl_n))
                    for n, ts in zip(names, static, strict=True))
    return ds.DesignCheck(worst_margin=float(worst), worst_margin_at_mps2=worst_at, limiting_string=limiting,
                          balanced_everywhere=balanced, warn_margin=warn_margin,
                          slack_criterion_ok=bool(worst >= warn_margin), safe_working_load_n=swl_n,
                          swl_ok=None if swl_n is None else all(x.swl_ok for x in strings),
                          points_checked=len(points), strings=strings)


def check_command(args: argparse.Namespace) -> int:
    from ..app.scenario import apply_overrides, body_load_from_mapping, load_scenario, load_scenario_mapping
    if args.samples < 0:
        raise ConfigError('--samples', args.samples, 'an integer >= 0')
    env = ds.parse_envelope(args.envelope, args.samples)
    raw = apply_overrides(load_scenario_mapping(args.config), args.set)
    load = body_load_from_mapping(raw)
    if load is not None:  # a rigid-body load: its statics (the core's simulation is not needed)
        from ..app import schema
        mass, g = schema.KEYS['mass_kg'].check(raw.get('mass_kg', 1.0)), schema.KEYS['gravity_mps2'].check(
            raw.get('gravity_mps2', schema.KEYS['gravity_mps2'].default))
        res = body_design_check(load, mass, g, env, ds._num('warn_margin', args.warn_margin),
                                None if args.swl_n is None else ds._num('--swl-n', args.swl_n, positive=True))
        n_strings = len(load.geometry.strings)
    else:
        sc = load_scenario(args.config, args.set).scenario
        res = ds.design_check(sc.geometry, sc.mass_kg, env, gravity_mps2=sc.gravity_mps2,
                              warn_margin=args.warn_margin, safe_working_load_n=args.swl_n)
        mass, n_strings = sc.mass_kg, len(sc.geometry.strings)
    if args.json:
        out = res.as_dict()
        out['config'] = str(args.config)
        out['envelope'] = {'lower_mps2': env.lower_mps2, 'upper_mps2': env.upper_mps2,
                           'ellipsoid_samples': env.ellipsoid_samples}
        _print_json(out)
        return 0 if res.ok else 1
    body = '' if load is None else ' (a rigid body: its margin at the rest pose)'
    print(f'{args.config}: {n_strings} strings, {mass:g} kg{body}, {res.points_checked} points')
    where = ', '.join(f'{v:.3g}' for v in res.worst_margin_at_mps2)
    lim = res.limiting_string if res.limiting_string is not None else 'unbalanced (load cannot stay at rest)'
    print(f'worst margin: {res.worst_margin:.4g} at a = ({where}) m/s^2, limited by {lim}')
    print(f'slack criterion (margin >= {res.warn_margin:g}): {"PASS" if res.slack_criterion_ok else "FAIL"}')
    for s in res.strings:
        ratio = 'slack at rest' if s.min_ratio is None else f'{s.min_ratio:.4g}'
        swl = '' if s.swl_ok is None else ('  SWL ok' if s.swl_ok else '  SWL EXCEEDED')
        print(f'  {s.name}: static {s.static_tension_n:.4g} N, max {s.max_tension_n:.4g} N, '
              f'min T/T_static {ratio}{swl}')
    if res.swl_ok is not None:
        print(f'safe working load {res.safe_working_load_n:g} N: {"PASS" if res.swl_ok else "FAIL"}')
    print('RESULT: ' + ('PASS' if res.ok else 'FAIL'))
    return 0 if res.ok else 1


def periods_command(args: argparse.Namespace) -> int:
    from ..analysis import design_plots as dp
    if not (math.isfinite(args.drop_m) and args.drop_m > 0):
        raise ConfigError('--drop-m', args.drop_m, 'a length > 0 in m')
    rows = dp.period_table(drop_m=args.drop_m)
    sim_rows: list[dict[str, float]] = []
    if args.simulate:
        from ..analysis.v_sweeps import comparison_rows
        sim_rows = comparison_rows(dp.ALPHAS_RAD, dp.THETA0S_RAD, drop_m=args.drop_m)
    files = [str(x) for x in dp.period_figure(rows, args.plots, sim_rows)] if args.plots is not None else []
    if args.json:
        _print_json({'rows': rows, 'simulated': sim_rows, 'files': files,
                     'note': 'lossless switch; exact = nonlinear V by elliptic integrals'})
        return 0
    print(f'{"alpha":>7} {"theta0":>7} {"exact s":>9} {"eq2.27":>8} {"SCPA":>8} {"energy":>8}'
          '  (relative errors vs the exact nonlinear period)')
    for r in rows:
        print(f'{r["alpha_deg"]:7.2f} {r["theta0_deg"]:7.2f} {r["exact_nonlinear_s"]:9.5f} '
              f'{r["piecewise_linear_rel_err"]:+8.4f} {r["scpa_rel_err"]:+8.4f} {r["energy_rel_err"]:+8.4f}')
    if sim_rows:
        print()
        print(f'{"alpha":>7} {"theta0":>7} {"core T s":>10} {"elliptic":>9} {"Tmax N":>9} {"eq2.43":>9} '
              f'{"Tmin N":>9} {"eq2.43":>9} {"dx m":>8} {"dz m":>8}')
        for r in sim_rows:
            print(f'{r["alpha_deg"]:7.2f} {r["theta0_deg"]:7.2f} {r["simulated_period_s"]:10.7f} '
                  f'{r["elliptic_vs_simulated"]:+9.1e} {r["simulated_max_tension_n"]:9.5f} '
                  f'{r["eq2_43_max_tension_n"]:9.5f} {r["simulated_min_tension_n"]:9.5f} '
                  f'{r["eq2_43_min_tension_n"]:9.5f} {r["simulated_max_horizontal_m"]:8.5f} '
                  f'{r["simulated_max_rise_m"]:8.5f}')
    for x in files:
        print(f'wrote {x}')
    return 0


def _fmt(v: float) -> str:
    return f'{v:.4f}' if math.isfinite(v) else '-'


def convergence_command(args: argparse.Namespace) -> int:
    from ..analysis.convergence import convergence_study
    if not (math.isfinite(args.t_end) and args.t_end > 1.0):
        raise ConfigError('--t-end', args.t_end, 'a duration > 1 s (the stop happens at 0.8 s)')
    runs: list[Any] = []
    core, rows = convergence_study(t_end_s=args.t_end, runs_out=runs)
    files: list[str] = []
    if args.plots is not None:
        from ..analysis import design_plots as dp
        files = [str(x) for x in dp.convergence_figure(core, rows, runs, args.plots)]
    if args.json:
        _print_json({'core_jumps_s': [list(j) for j in core.jumps], 'rows': [r.as_dict() for r in rows],
                     'files': files})
        return 0
    print('core jumps (start, end) s: ' + ', '.join(f'({a:.6f}, {b:.6f})' for a, b in core.jumps))
    print(f'{"dt s":>7} {"max pos err m":>14} {"jumps":>6} {"skipped":>8} {"spurious":>9} '
          f'{"start err s":>12} {"end err s":>10}')
    for r in rows:
        se = max((abs(x) for x in r.jump_start_errors_s), default=float('nan'))
        ee = max((abs(x) for x in r.jump_end_errors_s), default=float('nan'))
        print(f'{r.dt_s:7.3f} {r.max_position_error_m:14.4f} {r.jumps_found:6d} {r.skipped_jumps:8d} '
              f'{r.extra_jumps:9d} {_fmt(se):>12} {_fmt(ee):>10}')
    for x in files:
        print(f'wrote {x}')
    return 0


def margin_map_command(args: argparse.Namespace) -> int:
    from ..analysis import closed_forms as cf
    from ..analysis import design_plots as dp
    from ..physics.geometry import two_string
    two_string(args.alpha_deg, 1.0)  # validates the angle (ConfigError names it)
    for key, v in (('--xdd-span', args.xdd_span), ('--ydd-min', args.ydd_min), ('--ydd-max', args.ydd_max)):
        if not math.isfinite(v):
            raise ConfigError(key, v, 'a finite acceleration in m/s^2')
    if not (args.xdd_span > 0 and args.ydd_min < args.ydd_max):
        raise ConfigError('--xdd-span/--ydd-min/--ydd-max', (args.xdd_span, args.ydd_min, args.ydd_max),
                          'a span > 0 and ydd_min < ydd_max')
    files = [str(x) for x in dp.margin_map_v(args.alpha_deg, args.plots, xdd_max_mps2=args.xdd_span,
                                             zdd_min_mps2=args.ydd_min, zdd_max_mps2=args.ydd_max,
                                             g=args.gravity)]
    a = math.radians(args.alpha_deg)
    # eq. (2.64) at Y'' = 0 and Y'' = ydd_min (when the load is not lifted there)
    lim0 = cf.stability_limit_xdd_mps2(a, 0.0, args.gravity)
    out = {'alpha_deg': args.alpha_deg, 'xdd_lim_at_ydd_0_mps2': lim0, 'files': files}
    if args.gravity + args.ydd_min > 0:
        out['xdd_lim_at_ydd_min_mps2'] = cf.stability_limit_xdd_mps2(a, args.ydd_min, args.gravity)
    if args.json:
        _print_json(out)
        return 0
    print(f"alpha {args.alpha_deg:g} deg: X''_lim = (g + Y'') tan(alpha) = {lim0:.6g} m/s^2 at Y'' = 0")
    for x in files:
        print(f'wrote {x}')
    return 0
