"""Vessel RAOs from a hull (issue 15 item 4): the BEM's cost against its panel count, and the shipped
davit vessel tables side by side.

Prints:

1. ``--scaling``: a box barge 50 m x 12 m x 4 m meshed with panels of 3, 2 and 1.4 m, solved at 6
   frequencies x 4 headings (6 radiation + 4 diffraction problems each) with Capytaine: wall and
   CPU seconds per frequency, and the ratio to the coarsest mesh in the same run (dense BEM: the
   cost grows as panels^2 to panels^3);
2. ``--compare`` (the default): the shipped tables side by side, ``davit_vessel_synthetic``
   (``davit_vessel_rao.csv``, the made-up model) against ``davit_vessel`` (``davit_vessel_rao_capytaine.csv``,
   the hull by BEM): the RAO peak periods (heave and roll in beam seas, pitch in head seas, on the
   tables' frequency grids) and the standard deviations of heave, roll and pitch in a long-crested
   JONSWAP sea (Hs 2 m, gamma 3.3; Tp 4, 6, 8, 10 s; beam and head seas) from
   sigma^2 = int S(w) |RAO(w)|^2 dw over the common frequency band.

Run:  python bench/bench_hull_rao.py [--scaling] [--compare]
"""

from __future__ import annotations

import argparse
import math
import resource
import time

import numpy as np

from multistring_sim.motion import hull_rao as hr
from multistring_sim.motion.rao import RaoTable
from multistring_sim.motion.spectrum import Jonswap
from multistring_sim.motion.vessel import DOFS


def _cpu_s() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def scaling() -> None:
    from multistring_sim.cli import rao_cmd as rc

    cpt = rc.import_capytaine()
    cpt.set_logging('ERROR')
    hull = hr.HullForm('box', 50.0, 12.0, 4.0)
    w = np.linspace(0.3, 1.8, 6)
    heads = np.array([0.0, 60.0, 90.0, 180.0])
    rows = []
    for h in (3.0, 2.0, 1.4):
        verts, quads = hull.panels(h)
        body, props, K, info = rc.capytaine_body(verts, quads, kg_m=4.0, radii_of_gyration_m=None,
                                                 omega_max_rps=float(w[-1]), capytaine=cpt)
        t0, c0 = time.perf_counter(), _cpu_s()
        rc.solve_coefficients(body, K, w, heads, capytaine=cpt)
        rows.append((h, int(info['faces']), int(info['lid_faces']),  # type: ignore[call-overload]
                     (time.perf_counter() - t0) / w.size, (_cpu_s() - c0) / w.size))
    base = rows[0][3]
    print(f'box 50 x 12 x 4 m, {w.size} frequencies x {heads.size} headings (Capytaine {cpt.__version__})')
    print('panel_m  faces  lid  wall_s/freq  cpu_s/freq  wall ratio')
    for h, f, lid, ws, cs in rows:
        print(f'{h:7.1f} {f:6d} {lid:4d} {ws:12.3f} {cs:11.3f} {ws / base:11.2f}')


def _sigma(table: RaoTable, dof: str, tp_s: float, heading_deg: float, lo: float, hi: float) -> float:
    w = np.linspace(lo, hi, 4001)
    s = Jonswap(2.0, tp_s, 3.3).density_array(w)
    x = table.interpolate(w, np.full(w.size, heading_deg))[DOFS.index(dof)]
    scale = 180.0 / math.pi if dof in ('roll', 'pitch', 'yaw') else 1.0
    return float(math.sqrt(np.trapezoid(s * np.abs(x) ** 2, w))) * scale


def compare() -> None:
    syn = RaoTable.load('davit_vessel_synthetic')
    bem = RaoTable.load('davit_vessel')
    print('davit vessel: davit_vessel_synthetic vs davit_vessel (Capytaine: monohull L 50 m, B 12 m, T 4 m; see '
          'multistring_sim/data/davit_vessel_rao_capytaine.py)')
    print('RAO peak: period s (largest |RAO|, m/m or deg/m)   synthetic        capytaine')
    for dof, head, what in (('heave', 90.0, 'heave, beam seas'), ('heave', 180.0, 'heave, head seas'),
                            ('roll', 90.0, 'roll, beam seas'), ('pitch', 180.0, 'pitch, head seas')):
        cells = []
        for t in (syn, bem):
            j = int(np.argmin(np.abs(t.headings_deg - head)))
            amp = float(np.abs(t.rao[DOFS.index(dof), :, j]).max()) * (180.0 / math.pi if dof != 'heave' else 1.0)
            cells.append(f'{hr.peak_period_s(t, dof, head):6.2f} ({amp:5.2f})')
        print(f'  {what:45s} {cells[0]:>15s}  {cells[1]:>15s}')
    lo = max(syn.omega_min_rps, bem.omega_min_rps)
    hi = min(syn.omega_max_rps, bem.omega_max_rps)
    print(f'std dev in JONSWAP Hs 2 m, gamma 3.3 over [{lo:g}, {hi:g}] rad/s   synthetic  capytaine')
    for tp in (4.0, 6.0, 8.0, 10.0):
        for dof, head, unit in (('heave', 90.0, 'm'), ('roll', 90.0, 'deg'), ('heave', 180.0, 'm'),
                                ('pitch', 180.0, 'deg')):
            print(f'  Tp {tp:4.1f} s, {dof:5s} at {head:5.1f} deg, {unit:3s} '
                  f'{_sigma(syn, dof, tp, head, lo, hi):20.3f} {_sigma(bem, dof, tp, head, lo, hi):10.3f}')


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--scaling', action='store_true', help='time the BEM against the panel count (needs Capytaine)')
    p.add_argument('--compare', action='store_true', help='compare the shipped tables (default)')
    a = p.parse_args()
    if a.scaling:
        scaling()
    if a.compare or not a.scaling:
        compare()


if __name__ == '__main__':
    main()
