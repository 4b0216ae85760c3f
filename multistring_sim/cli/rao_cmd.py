"""``multistring-sim rao --hull box|monohull ... --out TABLE.csv``: vessel RAOs from a hull by BEM.

The hull (:class:`~multistring_sim.motion.hull_rao.HullForm`, or a mesh file), its mass and the
equation of motion are :mod:`multistring_sim.motion.hull_rao`'s; the radiation and diffraction
problems and the hydrostatic stiffness are solved by Capytaine (an optional extra:
``pip install 'multistring_sim[hull]'``), through :func:`bem_coefficients`, the one place that
imports it.  Without Capytaine the command says how to install it and exits 2; the shipped
tables are used as before.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ConfigError, MultistringError
from ..motion import hull_rao as hr
from ..motion.rao import RaoTable

INSTALL_HINT = ("multistring-sim rao needs Capytaine (the BEM solver, an optional extra): "
                "pip install 'multistring_sim[hull]'  (or: pip install capytaine)")


class MissingExtraError(MultistringError):
    """An optional dependency the command needs is not installed."""


def import_capytaine() -> Any:
    try:
        import capytaine
    except ImportError as exc:
        raise MissingExtraError(f'{INSTALL_HINT} ({exc})') from None
    return capytaine


def register(subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = subparsers.add_parser(
        'rao', help='vessel motion RAOs from a hull (box barge, monohull or mesh) with Capytaine',
        description='Six-dof motion RAOs against frequency and heading from a hull by linear potential flow '
                    '(Capytaine: radiation + diffraction, hydrostatic stiffness), the mass of the displaced '
                    'water with the given KG and radii of gyration; written in the RAO table format of '
                    'multistring_sim.motion.rao (MRP at the waterplane centre, REP-103 axes).  Needs the '
                    "extra: pip install 'multistring_sim[hull]'.")
    p.add_argument('--hull', choices=hr.HULL_KINDS, default='box',
                   help='box: a barge L x B x T; monohull: the generalised Wigley hull (see --waterline-exponent)')
    p.add_argument('--length-m', type=float, metavar='L', help='length on the waterline, m')
    p.add_argument('--beam-m', type=float, metavar='B', help='beam, m')
    p.add_argument('--draft-m', type=float, metavar='T', help='draft, m')
    p.add_argument('--mesh', type=Path, metavar='FILE',
                   help='a hull mesh file instead of --hull (any format Capytaine reads; z = 0 the waterline, '
                        'x forward, y to port); clipped to its immersed part')
    p.add_argument('--waterline-exponent', type=float, default=2.0, metavar='A',
                   help='monohull: y = B/2 (1 - |2x/L|^A)(1 - |z/T|^S); 2 and 2 give the Wigley hull')
    p.add_argument('--section-exponent', type=float, default=2.0, metavar='S', help='monohull: S above')
    p.add_argument('--kg-m', type=float, default=None, metavar='KG',
                   help='centre of gravity above the keel, m (default: the draft, i.e. at the waterline)')
    p.add_argument('--radii-of-gyration-m', type=float, nargs=3, default=None, metavar=('KXX', 'KYY', 'KZZ'),
                   help='about the centre of gravity, m (default 0.35 B, 0.25 L, 0.25 L)')
    p.add_argument('--roll-damping-ratio', type=float, default=0.0, metavar='ZETA',
                   help='viscous roll damping added to potential flow, fraction of critical (default 0)')
    p.add_argument('--omega-min', type=float, default=0.1, metavar='W', help='lowest frequency, rad/s')
    p.add_argument('--omega-max', type=float, default=3.0, metavar='W', help='highest frequency, rad/s')
    p.add_argument('--omega-step', type=float, default=0.05, metavar='W', help='frequency step, rad/s')
    p.add_argument('--heading-step-deg', type=float, default=30.0, metavar='DEG',
                   help='headings 0, step, ... < 360 (360 written as a copy of 0); must divide 360')
    p.add_argument('--panel-m', type=float, default=None, metavar='H',
                   help='panel size, m (default: the shortest wavelength / 7, <= L/8, <= B/4)')
    p.add_argument('--graded-above', type=float, default=None, metavar='W',
                   help='grade the panels in depth: sized for W rad/s (--panel-m) at depth and for --omega-max '
                        'at the waterline, growing as exp(k d / 2) (k of --omega-max): the short waves above W '
                        'decay with depth (default: uniform panels sized for --omega-max)')
    p.add_argument('--no-symmetry', action='store_true',
                   help='solve the whole hull (default: a box or monohull is solved on its quarter with '
                        "Capytaine's two reflection symmetries, the same coefficients at ~1/4 of the cost)")
    p.add_argument('--no-lid', action='store_true',
                   help='no interior lid (the lid removes the irregular frequencies of the BEM)')
    p.add_argument('--water-depth-m', type=float, default=math.inf, metavar='D',
                   help='water depth, m (default: deep water); > the draft')
    p.add_argument('--rho', type=float, default=hr.RHO_SEAWATER_KGPM3, metavar='KG_M3', help='water density')
    p.add_argument('--gravity', type=float, default=hr.G_MPS2, metavar='M_S2', help='g, m/s^2')
    p.add_argument('--out', type=Path, required=True, metavar='TABLE.csv', help='the RAO table to write')
    p.add_argument('--json', action='store_true', help='print a JSON summary')
    p.set_defaults(func=rao_command)


# -- inputs ---------------------------------------------------------------------------------

def frequencies_rps(omega_min: float, omega_max: float, step: float) -> np.ndarray:
    hr.require_positive('--omega-min', omega_min, 'a frequency > 0 rad/s')
    hr.require_positive('--omega-step', step, 'a frequency step > 0 rad/s')
    if not (math.isfinite(omega_max) and omega_max > omega_min):
        raise ConfigError('--omega-max', omega_max, f'a frequency > --omega-min {omega_min:g} rad/s')
    n = int(math.floor((omega_max - omega_min) / step + 1e-9)) + 1
    if n < 2 or n > 2000:
        raise ConfigError('--omega-step', step, f'2..2000 frequencies in [{omega_min:g}, {omega_max:g}] rad/s')
    out: np.ndarray = np.round(omega_min + step * np.arange(n), 10)
    return out


def headings_deg(step_deg: float) -> np.ndarray:
    hr.require_positive('--heading-step-deg', step_deg, 'a heading step > 0 deg that divides 360')
    n = 360.0 / step_deg
    if abs(n - round(n)) > 1e-9 or round(n) > 360:
        raise ConfigError('--heading-step-deg', step_deg, 'a heading step > 0 deg that divides 360 (at least 1 deg)')
    out: np.ndarray = np.round(step_deg * np.arange(round(n)), 10)
    return out


def hull_from_args(args: argparse.Namespace) -> hr.HullForm | None:
    """The parametric hull (ConfigError naming a bad dimension), or None with --mesh."""
    if args.mesh is not None:
        for key in ('length_m', 'beam_m', 'draft_m'):
            if getattr(args, key) is not None:
                raise ConfigError(f'--{key.replace("_", "-")}', getattr(args, key),
                                  'no main dimension with --mesh (the mesh gives them)')
        return None
    for key in ('length_m', 'beam_m', 'draft_m'):
        if getattr(args, key) is None:
            raise ConfigError(f'--{key.replace("_", "-")}', None, f'a value for --hull {args.hull} (or --mesh FILE)')
    return hr.HullForm(args.hull, args.length_m, args.beam_m, args.draft_m,
                       args.waterline_exponent, args.section_exponent)


# -- Capytaine --------------------------------------------------------------------------------

def capytaine_body(verts: np.ndarray | None, quads: np.ndarray | None, *, kg_m: float | None,
                   radii_of_gyration_m: tuple[float, float, float] | None, omega_max_rps: float,
                   rho_kgpm3: float = hr.RHO_SEAWATER_KGPM3, gravity_mps2: float = hr.G_MPS2, lid: bool = True,
                   mesh_file: Path | None = None, quarter: bool = False,
                   capytaine: Any = None) -> tuple[Any, hr.MassProperties, np.ndarray, dict[str, object]]:
    """(Capytaine FloatingBody, mass properties, hydrostatic stiffness (6, 6), info) of a hull.

    The hull is ``verts``/``quads`` (wetted surface, outward normals) or ``mesh_file`` (clipped at
    z = 0); it is moved so that its waterplane centre is at the origin, the MRP and the centre of
    the rotations.  Its mass is the displaced water's, its CoG above the centre of buoyancy at
    ``kg_m`` above the keel (default: on the waterline).  With ``lid`` an interior lid at
    Capytaine's ``lowest_lid_position`` for ``omega_max_rps`` removes the irregular frequencies.

    With ``quarter`` the panels are the hull's quarter x >= 0, y >= 0 (:meth:`HullForm.quarter_panels`,
    waterplane centre at the origin by symmetry): the mesh is Capytaine's nested
    ``ReflectionSymmetricMesh`` (xOz, then yOz), the same panels as :func:`hull_rao.mirror_quarter`'s,
    and the solver builds a quarter of each influence matrix and four quarter-size LU factorisations
    (its block-circulant structure) -- the same coefficients to round-off, about 4x to 16x cheaper.
    """
    cpt = capytaine if capytaine is not None else import_capytaine()
    if mesh_file is not None:
        try:
            mesh = cpt.load_mesh(str(mesh_file))
        except (OSError, ValueError, KeyError) as exc:
            raise ConfigError('--mesh', str(mesh_file), f'a mesh file Capytaine reads ({exc})') from None
        mesh = mesh.immersed_part()
        if mesh.nb_faces == 0:
            raise ConfigError('--mesh', str(mesh_file), 'a hull with faces below the waterline z = 0')
    elif quarter:
        mesh = cpt.ReflectionSymmetricMesh(
            cpt.ReflectionSymmetricMesh(cpt.Mesh(vertices=verts, faces=quads, name='hull_quarter'), plane='xOz'),
            plane='yOz', name='hull')
    else:
        mesh = cpt.Mesh(vertices=verts, faces=quads, name='hull')
    xf, yf = (0.0, 0.0) if quarter else (float(v) for v in mesh.waterplane_center)
    if not quarter:
        mesh = mesh.translated((-xf, -yf, 0.0))
    keel_z = float(mesh.vertices[:, 2].min())
    volume = float(mesh.disp_volume)
    if not volume > 0.0:
        raise ConfigError('--mesh', str(mesh_file), 'a closed hull with a displaced volume > 0 (outward normals)')
    radii = radii_of_gyration_m if radii_of_gyration_m is not None else \
        hr.default_radii_of_gyration_m(float(np.ptp(mesh.vertices[:, 0])), float(np.ptp(mesh.vertices[:, 1])))
    props = hr.mass_properties(volume, tuple(mesh.center_of_buoyancy), keel_z,
                               -keel_z if kg_m is None else kg_m, radii, rho_kgpm3)  # type: ignore[arg-type]
    lid_mesh = None
    if lid:
        with np.errstate(invalid='ignore'):  # NaN: no irregular frequency below w_max for any lid depth
            z_lid = float(mesh.lowest_lid_position(omega_max_rps, g=gravity_mps2))
        if not math.isfinite(z_lid):
            z_lid = 0.5 * keel_z
        lid_mesh = mesh.generate_lid(z=z_lid)
        if lid_mesh.nb_faces == 0:  # its candidate panels all touch the hull's edges (seen on graded boxes)
            raise ConfigError('--no-lid', False, f'a hull Capytaine can put an interior lid in (at z = {z_lid:.4g} m '
                                                 'it generated none for these panels: try another --panel-m, or '
                                                 '--no-lid below the first irregular frequency)')
    body = cpt.FloatingBody(mesh=mesh, lid_mesh=lid_mesh,
                            dofs=cpt.rigid_body_dofs(rotation_center=(0.0, 0.0, 0.0)),
                            center_of_mass=props.cog_m, mass=props.mass_kg, name='hull')
    stiffness = np.asarray(body.compute_hydrostatic_stiffness(rho=rho_kgpm3, g=gravity_mps2).values, dtype=float)
    info: dict[str, object] = {
        'faces': int(mesh.nb_faces), 'lid_faces': int(lid_mesh.nb_faces) if lid_mesh is not None else 0,
        'volume_m3': volume, 'waterplane_area_m2': float(mesh.waterplane_area), 'keel_z_m': keel_z,
        'waterplane_centre_shift_m': [xf, yf], 'capytaine': str(cpt.__version__),
        'minimal_wavelength_m': float(body.minimal_computable_wavelength),
    }
    return body, props, stiffness, info


def solve_coefficients(body: Any, stiffness: np.ndarray, omegas_rps: np.ndarray, heads_deg: np.ndarray, *,
                       rho_kgpm3: float = hr.RHO_SEAWATER_KGPM3, gravity_mps2: float = hr.G_MPS2,
                       water_depth_m: float = math.inf, info: dict[str, object] | None = None,
                       capytaine: Any = None) -> hr.HydroCoefficients:
    """Radiation (6 dofs) and diffraction (every heading) at every frequency, in water of the given
    depth (default deep).

    Capytaine works in exp(-i w t): its excitation forces are conjugated here into this package's
    exp(+i w t) (A, B and C are real and unchanged)."""
    cpt = capytaine if capytaine is not None else import_capytaine()
    import xarray as xr  # a dependency of capytaine

    dofs = list(body.dofs)  # Surge .. Yaw, the order of multistring_sim.motion.vessel.DOFS
    w = np.asarray(omegas_rps, dtype=float).reshape(-1)
    heads = np.asarray(heads_deg, dtype=float).reshape(-1)
    test_matrix = xr.Dataset(coords={
        'omega': w, 'wave_direction': np.radians(heads), 'radiating_dof': dofs,
        'water_depth': [float(water_depth_m)], 'rho': [rho_kgpm3], 'g': [gravity_mps2]})
    ds = _solver(cpt).fill_dataset(test_matrix, body, progress_bar=False)
    extra = [d for d in ('water_depth', 'rho', 'g', 'forward_speed') if d in ds.dims]
    ds = ds.squeeze(extra) if extra else ds

    def matrix(name: str) -> np.ndarray:
        out: np.ndarray = np.asarray(ds[name].transpose('omega', 'influenced_dof', 'radiating_dof').sel(
            influenced_dof=dofs, radiating_dof=dofs).values, dtype=float).reshape(w.size, 6, 6)
        return out

    exc = ds['excitation_force'].transpose('omega', 'wave_direction', 'influenced_dof').sel(influenced_dof=dofs)
    coeffs = hr.HydroCoefficients(w, heads, matrix('added_mass'), matrix('radiation_damping'),
                                  np.conj(np.asarray(exc.values, dtype=complex)).reshape(w.size, heads.size, 6),
                                  stiffness, dict(info or {}))
    bad = ~(np.isfinite(coeffs.added_mass).all(axis=(1, 2)) & np.isfinite(coeffs.damping).all(axis=(1, 2))
            & np.isfinite(coeffs.excitation).all(axis=(1, 2)))
    if bad.any():  # Capytaine 3.0's finite-depth Green function gives NaN below w^2 d / g ~ 0.02
        good = w[~bad]
        raise ConfigError('--omega-min', float(w[bad][0]),
                          'frequencies where Capytaine returns finite coefficients'
                          + (f' (here w >= {good.min():.4g} rad/s' if good.size else ' (none here')
                          + (f'; in water {water_depth_m:g} m deep it fails below w^2 d / g ~ 0.02)'
                             if math.isfinite(water_depth_m) else ')'))
    return coeffs


_SOLVERS: dict[int, Any] = {}


def _solver(cpt: Any) -> Any:
    """One BEMSolver per process (its Green function tabulation is loaded once)."""
    key = id(cpt)
    if key not in _SOLVERS:
        _SOLVERS[key] = cpt.BEMSolver()
    return _SOLVERS[key]


def bem_coefficients(verts: np.ndarray | None, quads: np.ndarray | None, *, kg_m: float | None,
                     radii_of_gyration_m: tuple[float, float, float] | None, omegas_rps: np.ndarray,
                     heads_deg: np.ndarray, rho_kgpm3: float = hr.RHO_SEAWATER_KGPM3,
                     gravity_mps2: float = hr.G_MPS2, water_depth_m: float = math.inf, lid: bool = True,
                     mesh_file: Path | None = None, quarter: bool = False, omega_max_rps: float | None = None,
                     capytaine: Any = None) -> tuple[hr.HydroCoefficients, hr.MassProperties]:
    """:func:`capytaine_body` (its lid for ``omega_max_rps``, default the highest of ``omegas_rps``) then
    :func:`solve_coefficients`."""
    cpt = capytaine if capytaine is not None else import_capytaine()
    body, props, stiffness, info = capytaine_body(
        verts, quads, kg_m=kg_m, radii_of_gyration_m=radii_of_gyration_m,
        omega_max_rps=float(np.max(omegas_rps)) if omega_max_rps is None else omega_max_rps, rho_kgpm3=rho_kgpm3,
        gravity_mps2=gravity_mps2, lid=lid, mesh_file=mesh_file, quarter=quarter, capytaine=cpt)
    keel_z = float(info['keel_z_m'])  # type: ignore[arg-type]
    if stiffness[3, 3] <= 0.0:  # before any BEM solve
        raise ConfigError('--kg-m', props.cog_m[2] - keel_z,
                          'a centre of gravity below the transverse metacentre of the panels '
                          f'(C44 = {stiffness[3, 3]:.4g} N m/rad <= 0; a finer --panel-m or a lower --kg-m)')
    if not water_depth_m > -keel_z:
        raise ConfigError('--water-depth-m', water_depth_m, f'a water depth > the draft {-keel_z:.4g} m')
    coeffs = solve_coefficients(body, stiffness, omegas_rps, heads_deg, rho_kgpm3=rho_kgpm3,
                                gravity_mps2=gravity_mps2, water_depth_m=water_depth_m, info=info, capytaine=cpt)
    return coeffs, props


# -- the command ----------------------------------------------------------------------------

def compute_table(args: argparse.Namespace) -> tuple[RaoTable, dict[str, Any], list[str]]:
    hull = hull_from_args(args)
    omegas = frequencies_rps(args.omega_min, args.omega_max, args.omega_step)
    heads = headings_deg(args.heading_step_deg)
    hr.require_positive('--rho', args.rho, 'a water density > 0 kg/m^3')
    hr.require_positive('--gravity', args.gravity, 'g > 0 m/s^2')
    if math.isnan(args.water_depth_m) or (hull is not None and not args.water_depth_m > hull.draft_m):
        draft = f' {hull.draft_m:g} m' if hull is not None else ''
        raise ConfigError('--water-depth-m', args.water_depth_m, f'a water depth > the draft{draft} (or none: deep)')
    if not (math.isfinite(args.roll_damping_ratio) and 0.0 <= args.roll_damping_ratio < 1.0):
        raise ConfigError('--roll-damping-ratio', args.roll_damping_ratio, 'a fraction of critical in [0, 1)')
    if hull is None and args.graded_above is not None:
        raise ConfigError('--graded-above', args.graded_above, 'a box or monohull (not --mesh): it grades their panels')
    verts = quads = None
    panel_m = args.panel_m
    surface_panel_m: float | None = None
    decay_k = 0.0
    radii: tuple[float, float, float] | None = None
    if args.radii_of_gyration_m:
        radii = (float(args.radii_of_gyration_m[0]), float(args.radii_of_gyration_m[1]),
                 float(args.radii_of_gyration_m[2]))
    if hull is not None:
        kg = hull.draft_m if args.kg_m is None else args.kg_m
        if kg >= hull.km_t_m:
            raise ConfigError('--kg-m', kg, f'a centre of gravity below the transverse metacentre, '
                                            f'KM = {hull.km_t_m:.4g} m above the keel (else the hull capsizes)')
        if args.graded_above is not None and not omegas[0] < args.graded_above < omegas[-1]:
            raise ConfigError('--graded-above', args.graded_above,
                              f'a frequency inside ({omegas[0]:g}, {omegas[-1]:g}) rad/s (--omega-min, --omega-max)')
        if panel_m is None:
            panel_m = hr.default_panel_m(hull, float(omegas[-1] if args.graded_above is None else args.graded_above),
                                         args.gravity)
        if args.graded_above is not None:
            surface_panel_m = min(panel_m, hr.default_panel_m(hull, float(omegas[-1]), args.gravity))
            decay_k = float(omegas[-1]) ** 2 / args.gravity  # deep water's: the slower decay, finer panels
        make = hull.panels if args.no_symmetry else hull.quarter_panels
        verts, quads = make(panel_m, surface_panel_m, decay_k)
        if radii is None:
            radii = hr.default_radii_of_gyration_m(hull.length_m, hull.beam_m)
    cpt = import_capytaine()
    t0 = time.perf_counter()
    coeffs, props = bem_coefficients(verts, quads, kg_m=args.kg_m, radii_of_gyration_m=radii,
                                     omegas_rps=omegas, heads_deg=heads, rho_kgpm3=args.rho,
                                     gravity_mps2=args.gravity, water_depth_m=args.water_depth_m,
                                     lid=not args.no_lid, mesh_file=args.mesh,
                                     quarter=hull is not None and not args.no_symmetry, capytaine=cpt)
    bem_s = time.perf_counter() - t0
    M = props.matrix()
    source = str(args.out)
    table = hr.rao_from_coefficients(coeffs, M, args.roll_damping_ratio, source)
    periods = {d: hr.natural_period_s(coeffs, M, d) for d in ('heave', 'roll', 'pitch')}
    peaks = {'heave_beam': hr.peak_period_s(table, 'heave', 90.0),
             'heave_head': hr.peak_period_s(table, 'heave', 180.0),
             'roll_beam': hr.peak_period_s(table, 'roll', 90.0),
             'pitch_head': hr.peak_period_s(table, 'pitch', 180.0)}
    what = (f'mesh {args.mesh}' if hull is None else
            f'{hull.kind} L {hull.length_m:g} m, B {hull.beam_m:g} m, T {hull.draft_m:g} m'
            + (f', waterline exponent {hull.waterline_exponent:g}, section exponent {hull.section_exponent:g}'
               if hull.kind == 'monohull' else ''))
    mesh_text = ''
    if hull is not None:
        mesh_text = (f'panels {panel_m:.4g} m' if surface_panel_m is None else
                     f'panels graded in depth: {surface_panel_m:.4g} m at the waterline (for {omegas[-1]:g} rad/s) '
                     f'growing as exp(k d / 2), k = {decay_k:.4g} 1/m, to {panel_m:.4g} m '
                     f'(for {args.graded_above:g} rad/s)')
        mesh_text += ('; whole hull solved' if args.no_symmetry
                      else '; solved on the quarter x, y >= 0 with the two reflection symmetries')
    summary: dict[str, Any] = {
        'hull': what, 'out': str(args.out), 'capytaine': coeffs.info['capytaine'],
        'water_depth_m': None if math.isinf(args.water_depth_m) else args.water_depth_m,
        'faces': coeffs.info['faces'], 'lid_faces': coeffs.info['lid_faces'],
        'panel_m': panel_m, 'surface_panel_m': surface_panel_m, 'graded_above_rps': args.graded_above,
        'symmetry': hull is not None and not args.no_symmetry,
        'frequencies': int(omegas.size), 'headings': int(heads.size),
        'mass_kg': props.mass_kg, 'cog_m': list(props.cog_m), 'radii_of_gyration_m': list(props.radii_of_gyration_m),
        'volume_m3': coeffs.info['volume_m3'], 'waterplane_area_m2': coeffs.info['waterplane_area_m2'],
        'gm_t_m': float(coeffs.stiffness[3, 3] / (props.mass_kg * args.gravity)),
        'gm_l_m': float(coeffs.stiffness[4, 4] / (props.mass_kg * args.gravity)),
        'roll_damping_ratio': args.roll_damping_ratio,
        'natural_period_s': periods, 'peak_period_s': peaks, 'bem_wall_s': bem_s,
    }
    comments = [
        'multistring_sim RAO table (format: multistring_sim.motion.rao)',
        f'computed by multistring-sim rao with Capytaine {coeffs.info["capytaine"]} (linear potential flow, '
        'radiation + diffraction, ' + ('deep water)' if math.isinf(args.water_depth_m)
                                       else f'water depth {args.water_depth_m:g} m)'),
        f'hull: {what}; {coeffs.info["faces"]} panels + {coeffs.info["lid_faces"]} lid panels'
        + (f' ({mesh_text})' if hull is not None else ''),
        f'mass {props.mass_kg:.6g} kg (displaced water, rho {args.rho:g} kg/m^3), CoG '
        f'({props.cog_m[0]:.4g}, {props.cog_m[1]:.4g}, {props.cog_m[2]:.4g}) m from the MRP, radii of gyration '
        f'{props.radii_of_gyration_m[0]:.4g} {props.radii_of_gyration_m[1]:.4g} '
        f'{props.radii_of_gyration_m[2]:.4g} m; viscous roll damping {args.roll_damping_ratio:g} of critical',
        f'natural periods (fixed point of the added mass): heave {periods["heave"]:.4g} s, roll '
        f'{periods["roll"]:.4g} s, pitch {periods["pitch"]:.4g} s; GM_T {summary["gm_t_m"]:.4g} m',
        'MRP at the waterplane centre on the waterline; amplitude m/m (surge, sway, heave), deg/m (roll, pitch, yaw).',
    ]
    return table, summary, comments


def rao_command(args: argparse.Namespace) -> int:
    t0 = time.perf_counter()
    table, summary, comments = compute_table(args)
    text = hr.table_text(table, comments)
    try:
        args.out.write_text(text, encoding='utf-8')
    except OSError as exc:
        raise ConfigError('--out', str(args.out), f'a writable file ({exc.strerror})') from None
    RaoTable.parse(text, source=str(args.out), key='--out')  # the reader takes what was written
    summary['wall_s'] = time.perf_counter() - t0
    if args.json:
        print(json.dumps(summary, indent=2, allow_nan=False))
    else:
        p, k = summary['natural_period_s'], summary['peak_period_s']
        print(f'{summary["hull"]}: {summary["faces"]} panels, {summary["frequencies"]} frequencies x '
              f'{summary["headings"]} headings in {summary["bem_wall_s"]:.1f} s (Capytaine {summary["capytaine"]})')
        print(f'  mass {summary["mass_kg"]:.5g} kg, GM_T {summary["gm_t_m"]:.3g} m, GM_L {summary["gm_l_m"]:.4g} m')
        print(f'  natural periods: heave {p["heave"]:.3f} s, roll {p["roll"]:.3f} s, pitch {p["pitch"]:.3f} s')
        print(f'  RAO peaks: heave {k["heave_beam"]:.3f} s (beam) / {k["heave_head"]:.3f} s (head), '
              f'roll {k["roll_beam"]:.3f} s (beam), pitch {k["pitch_head"]:.3f} s (head)')
        print(f'  wrote {args.out}')
    sys.stdout.flush()
    return 0


def parse_args(argv: list[str]) -> argparse.Namespace:
    """The command's arguments (``argv`` without the word ``rao``), as ``multistring-sim rao`` parses them."""
    parser = argparse.ArgumentParser(prog='multistring-sim')
    register(parser.add_subparsers(dest='command', required=True))
    return parser.parse_args(['rao', *argv])


def main(argv: list[str] | None = None) -> int:
    """``python -m multistring_sim.cli.rao_cmd ARGS``: the command on its own (same arguments and exit codes)."""
    try:
        args = parse_args(sys.argv[1:] if argv is None else argv)
    except SystemExit as exc:
        return exc.code if isinstance(exc.code, int) else 2
    try:
        return int(args.func(args))
    except MultistringError as exc:
        print(f'multistring-sim rao: error: {exc}', file=sys.stderr)
        return 2


if __name__ == '__main__':  # pragma: no cover
    sys.exit(main())
