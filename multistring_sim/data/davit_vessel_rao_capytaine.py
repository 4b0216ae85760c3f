"""Generator and provenance of ``davit_vessel_rao_capytaine.csv``, the shipped ``davit_vessel`` RAO table:
the davit vessel's motions from its hull by BEM.

The same ~50 m davit-launch support vessel as the synthetic ``davit_vessel_rao.csv`` (shipped as
``davit_vessel_synthetic``), its motions computed by ``multistring-sim rao`` (Capytaine, linear
potential flow; see :mod:`multistring_sim.motion.hull_rao`) from a hull with these dimensions:

* length 50 m and beam 12 m: the vessel's documented dimensions, from the synthetic table's
  header and its generator (``davit_vessel_rao.py``: LENGTH_M, BEAM_M);
* everything else is an assumption of this script (the synthetic table documents no more):
  draft 4.0 m (B/T = 3, usual for an offshore support vessel of this size);
  hull form the generalised Wigley monohull with waterline exponent 3 and section exponent 4
  (waterplane coefficient 0.75, block coefficient 0.60, usual for such a vessel);
  centre of gravity on the waterline (KG = 4.0 m, GM_T about 1.2 m);
  radii of gyration 0.35 B, 0.25 L, 0.25 L (the customary first estimates);
  viscous roll damping 0.10 of critical (bilge keels; the synthetic table took 0.15);
  seawater 1025 kg/m^3, deep water.
* frequencies 0.10 to 5.00 rad/s by 0.05, headings every 30 deg.  An irregular sea needs 99 % of
  its energy inside the table: 5 rad/s covers the JONSWAP seas with Tp >= 3.8 s at gamma 3.3 (>= 4.2 s
  at gamma 1); the operability sweep's shortest, Tp = 4 s at gamma 3.3, holds 99.2 %.

The mesh (``--graded-above 3.0``): waves of 5 rad/s are 2.5 m long, but their potential decays as
exp(-k d) with the depth d (k = w^2/g = 2.5 /m: 8 % at 1 m).  The panels are 0.35 m at the waterline
(lambda/7 at 5 rad/s) and grow with depth as exp(k d / 2), which holds a constant panel's error
(k h)^2 exp(-k d) at its waterline value, up to the 0.98 m that resolves every wave to 3 rad/s at any
depth (a uniform mesh for 3 rad/s): 1304 panels instead of the ~5000 of a uniform 0.35 m mesh.  The
hull is solved on its quarter with Capytaine's two reflection symmetries (xOz, yOz).

The check (run here, written into the table's header): the same hull on the uniform 0.98 m mesh
(sized for 3 rad/s) at 0.1-3.0 rad/s by 0.1, where both meshes resolve the waves; the largest
difference of each dof's RAO over those frequencies and every heading, against the dof's peak.

Regenerate (needs the extra: pip install 'multistring_sim[hull]'; ~5-10 min on 2 cores, printed):
``python -m multistring_sim.data.davit_vessel_rao_capytaine``.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

from multistring_sim.motion.rao import RaoTable
from multistring_sim.motion.vessel import DOFS

LENGTH_M, BEAM_M = 50.0, 12.0          # documented: davit_vessel_rao.py
DRAFT_M = 4.0                          # assumed
WATERLINE_EXPONENT, SECTION_EXPONENT = 3.0, 4.0  # assumed: Cw 0.75, Cb 0.60
KG_M = 4.0                             # assumed: CoG on the waterline
ROLL_DAMPING_RATIO = 0.10              # assumed: bilge keels
OMEGA_MAX_RPS = 5.0                    # covers JONSWAP seas with Tp >= 3.8 s (gamma 3.3)
GRADED_ABOVE_RPS = 3.0                 # the deep panels resolve waves to 3 rad/s

HULL_ARGS = ['--hull', 'monohull', '--length-m', f'{LENGTH_M:g}', '--beam-m', f'{BEAM_M:g}',
             '--draft-m', f'{DRAFT_M:g}', '--waterline-exponent', f'{WATERLINE_EXPONENT:g}',
             '--section-exponent', f'{SECTION_EXPONENT:g}', '--kg-m', f'{KG_M:g}',
             '--roll-damping-ratio', f'{ROLL_DAMPING_RATIO:g}', '--heading-step-deg', '30']
ARGS = [*HULL_ARGS, '--omega-min', '0.1', '--omega-max', f'{OMEGA_MAX_RPS:g}', '--omega-step', '0.05',
        '--graded-above', f'{GRADED_ABOVE_RPS:g}']
#: The convergence check: a uniform mesh sized for 3 rad/s, where both meshes resolve the waves.
CHECK_ARGS = [*HULL_ARGS, '--omega-min', '0.1', '--omega-max', f'{GRADED_ABOVE_RPS:g}', '--omega-step', '0.1']


def mesh_differences(table: RaoTable, check: RaoTable) -> dict[str, tuple[float, float]]:
    """Per dof: (largest |X_table - X_check| over the check's frequencies and headings, largest |X_table|
    over the table), SI (m/m, rad/m); the check's frequencies are grid points of the table."""
    w = np.repeat(check.frequencies_rps, check.headings_deg.size)
    h = np.tile(check.headings_deg, check.frequencies_rps.size)
    xt = table.interpolate(w, h)
    xc = check.rao.reshape(6, -1)
    return {dof: (float(np.abs(xt[k] - xc[k]).max()), float(np.abs(table.rao[k]).max()))
            for k, dof in enumerate(DOFS)}


def check_line(diffs: dict[str, tuple[float, float]]) -> str:
    return ('mesh check: the uniform 0.98 m mesh (waves to 3 rad/s) at 0.1-3.0 rad/s by 0.1, every heading, '
            'largest difference: ' + differences_text(diffs))


def differences_text(diffs: dict[str, tuple[float, float]]) -> str:
    parts = []
    for dof in ('surge', 'sway', 'heave', 'roll', 'pitch', 'yaw'):
        d, peak = diffs[dof]
        scale, unit = (180.0 / math.pi, 'deg/m') if dof in ('roll', 'pitch', 'yaw') else (1.0, 'm/m')
        parts.append(f'{dof} {d * scale:.3g} {unit} ({100.0 * d / peak:.2g} % of its peak {peak * scale:.3g})')
    return ', '.join(parts)


#: The high band's check: the graded mesh with its waterline panels 0.7 x as large (half the area), at
#: these frequencies (where only the panels near the waterline see the waves).
HIGH_CHECK_RPS = (4.0, 5.0)
HIGH_CHECK_REFINEMENT = 0.7


def high_band_differences(table: RaoTable, summary: dict[str, object]) -> tuple[dict[str, tuple[float, float]], int]:
    """The graded mesh refined at the waterline (x HIGH_CHECK_REFINEMENT) at HIGH_CHECK_RPS, every heading:
    per dof (largest |X_table - X_refined|, largest |X_table| over the table); and the refined panel count."""
    from multistring_sim.cli import rao_cmd as rc
    from multistring_sim.motion import hull_rao as hr

    hull = hr.HullForm('monohull', LENGTH_M, BEAM_M, DRAFT_M, WATERLINE_EXPONENT, SECTION_EXPONENT)
    surface = float(summary['surface_panel_m']) * HIGH_CHECK_REFINEMENT  # type: ignore[arg-type]
    verts, quads = hull.quarter_panels(float(summary['panel_m']), surface,  # type: ignore[arg-type]
                                       OMEGA_MAX_RPS ** 2 / hr.G_MPS2)
    w = np.array(HIGH_CHECK_RPS)
    heads = table.headings_deg[:-1]
    coeffs, props = rc.bem_coefficients(verts, quads, kg_m=KG_M, radii_of_gyration_m=None, omegas_rps=w,
                                        heads_deg=heads, quarter=True, omega_max_rps=OMEGA_MAX_RPS)
    fine = hr.rao_from_coefficients(coeffs, props.matrix(), ROLL_DAMPING_RATIO)
    check = RaoTable(w, fine.headings_deg, fine.rao, 'refined')
    return mesh_differences(table, check), int(coeffs.info['faces'])  # type: ignore[call-overload]


def main() -> int:
    from multistring_sim.cli import rao_cmd as rc
    from multistring_sim.errors import MultistringError
    from multistring_sim.motion import hull_rao as hr

    out = Path(__file__).with_name('davit_vessel_rao_capytaine.csv')
    t0 = time.perf_counter()
    try:
        rc.import_capytaine().set_logging('ERROR')
        table, summary, comments = rc.compute_table(rc.parse_args([*ARGS, '--out', str(out)]))
        print(f'table: {summary["faces"]} panels + {summary["lid_faces"]} lid panels, {summary["frequencies"]} '
              f'frequencies x {summary["headings"]} headings: {summary["bem_wall_s"]:.0f} s', flush=True)
        check, csum, _ = rc.compute_table(rc.parse_args([*CHECK_ARGS, '--out', str(out)]))
        print(f'check: {csum["faces"]} panels + {csum["lid_faces"]} lid panels, {csum["frequencies"]} frequencies: '
              f'{csum["bem_wall_s"]:.0f} s', flush=True)
        high, high_faces = high_band_differences(table, summary)
        print(f'high-band check: {high_faces} panels: {time.perf_counter() - t0:.0f} s so far', flush=True)
    except MultistringError as exc:
        print(f'davit_vessel_rao_capytaine: error: {exc}', file=sys.stderr)
        return 2
    line = check_line(mesh_differences(table, check))
    high_line = ('high-band check: waterline panels x 0.7 (' + f'{high_faces} panels) at '
                 + ', '.join(f'{v:g}' for v in HIGH_CHECK_RPS) + ' rad/s, every heading, largest difference: '
                 + differences_text(high))
    comments.insert(-1, f'generated by python -m multistring_sim.data.davit_vessel_rao_capytaine; {line}')
    comments.insert(-1, high_line)
    out.write_text(hr.table_text(table, comments), encoding='utf-8')
    print(line)
    print(high_line)
    print(f'wrote {out} in {time.perf_counter() - t0:.0f} s wall')
    return 0


if __name__ == '__main__':
    sys.exit(main())
