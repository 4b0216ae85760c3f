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
``python -m multistring_sim.data.davit_vessel_rao_capytaine`` (it runs
:mod:`multistring_sim.cli.rao_shipped`, which does the work: the data layer imports nothing of the package).
"""

from __future__ import annotations

import subprocess
import sys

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
#: The high band's check: the graded mesh with its waterline panels 0.7 x as large (half the area), at
#: these frequencies (where only the panels near the waterline see the waves).
HIGH_CHECK_RPS = (4.0, 5.0)
HIGH_CHECK_REFINEMENT = 0.7


def main() -> int:
    return subprocess.run([sys.executable, '-m', 'multistring_sim.cli.rao_shipped'], check=False).returncode


if __name__ == '__main__':
    sys.exit(main())
