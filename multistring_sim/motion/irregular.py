"""Irregular sea: a seeded JONSWAP realisation through vessel RAOs to a support at a lever arm.

``support.profile: irregular_sea`` keys:

``hs_m``
    significant wave height, m, >= 0 (required);
``tp_s``
    peak period, s, > 0 (required); its frequency 2 pi / Tp must lie inside the RAO table;
``gamma``
    JONSWAP peak enhancement, [1, 10], default 3.3;
``heading_deg``
    mean direction the waves travel to, from the bow towards port (0 following, 90 waves
    travelling to port, 180 head seas), default 180; must lie inside the table's headings;
``spreading_exponent``
    n of cos^n directional spreading (DNV-RP-C205 3.5.8.4), > 0; omitted: long-crested;
``seed``
    integer >= 0 of the random phases (and in-bin frequencies, directions), default 0;
``n_frequencies``
    number of harmonics, 16..8192, default 256;
``rao_table``
    a shipped table name (``davit_vessel``, the default: the davit vessel's hull by BEM;
    ``davit_vessel_synthetic``: its synthetic predecessor) or a CSV path in the format of
    :mod:`multistring_sim.motion.rao`;
``lever_arm_m``
    [x, y, z], the crane tip or davit head from the vessel's motion reference point, vessel
    axes, m (default [0, 0, 0]).

The harmonics span [max(0.4 wp, table min), min(8 wp, table max)]; the table must hold at least
99 % of the spectrum's m0 in that band (else ConfigError on ``support.rao_table``).  Each
harmonic j of the realisation (:class:`~multistring_sim.motion.spectrum.WaveRealisation`,
amplitude a_j, phase eps_j, frequency w_j, direction beta_j) moves DOF k by
``a_j |RAO_k(w_j, beta_j)| cos(w_j t + eps_j + phase_k(w_j, beta_j))``; the sum drives the
exact rigid-body kinematics of :class:`~multistring_sim.motion.vessel.HarmonicVesselMotion`.
The motion is smooth (no breakpoints) and not periodic (frequencies drawn inside their bins).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..physics.kinematics import SupportState
from ._spec import Spec
from .rao import RaoTable
from .sample import MotionSample
from .spectrum import BAND_HI_WP, BAND_LO_WP, Jonswap, WaveRealisation
from .vessel import HarmonicVesselMotion, VesselKinematics

#: The RAO table's frequency range must hold at least this fraction of the sea's m0.
MIN_ENERGY_FRACTION = 0.99


@dataclass(frozen=True, eq=False)
class IrregularSea:
    """A support motion from one realisation of a JONSWAP sea on a vessel (see module doc)."""

    spectrum: Jonswap
    realisation: WaveRealisation
    table: RaoTable
    motion: HarmonicVesselMotion

    def state(self, t_s: float) -> SupportState:
        return self.motion.state(t_s)

    def compiled(self, t0_s: float, t1_s: float) -> tuple[int, np.ndarray]:
        return self.motion.compiled(t0_s, t1_s)

    def breakpoints_s(self, t0_s: float, t1_s: float) -> Sequence[float]:
        return ()

    def sample(self, t_s: float) -> MotionSample:
        return self.motion.sample(t_s)

    def kinematics(self, t_s: float) -> VesselKinematics:
        return self.motion.kinematics(t_s)


def irregular_sea(hs_m: float, tp_s: float, *, gamma: float = 3.3, heading_deg: float = 180.0,
                  spreading_exponent: float | None = None, seed: int = 0, n_frequencies: int = 256,
                  table: RaoTable | None = None, lever_arm_m: tuple[float, float, float] = (0.0, 0.0, 0.0),
                  gravity_mps2: float = 9.81) -> IrregularSea:
    """Build an :class:`IrregularSea`, validating it against the table before anything runs."""
    spectrum = Jonswap(hs_m, tp_s, gamma)
    table = table if table is not None else RaoTable.load('davit_vessel')
    wp = spectrum.omega_p_rps
    if not table.omega_min_rps <= wp <= table.omega_max_rps:
        raise ConfigError('support.tp_s', tp_s,
                          f'a peak period inside the RAO table {table.source}: {table.period_range_text}')
    heading = table.check_heading(heading_deg, 'support.heading_deg')
    if spreading_exponent is not None and not table.covers_all_headings:
        for edge in (heading - 90.0, heading + 90.0):
            table.check_heading(edge, 'support.spreading_exponent')
    lo = max(BAND_LO_WP * wp, table.omega_min_rps)
    hi = min(BAND_HI_WP * wp, table.omega_max_rps)
    if spectrum.m0_m2 > 0.0:
        fraction = spectrum.band_m0_m2(lo, hi) / spectrum.m0_m2
        if fraction < MIN_ENERGY_FRACTION:
            raise ConfigError('support.rao_table', table.source,
                              f'frequencies holding >= {MIN_ENERGY_FRACTION:.0%} of the sea state\'s energy '
                              f'(its [{table.omega_min_rps:g}, {table.omega_max_rps:g}] rad/s holds '
                              f'{fraction:.2%} for Tp = {tp_s:g} s)')
    real = WaveRealisation(spectrum, seed, n_frequencies, lo, hi, math.radians(heading), spreading_exponent)
    dirs_deg = np.degrees(real.direction_rad)
    if table.covers_all_headings:
        dirs_deg = dirs_deg % 360.0
    rao = table.interpolate(real.omega_rps, dirs_deg)
    coeff = rao * (real.amplitude_m * np.exp(1j * real.phase_rad))[None, :]
    motion = HarmonicVesselMotion(real.omega_rps, coeff, lever_arm_m, gravity_mps2)
    return IrregularSea(spectrum, real, table, motion)


def irregular_sea_from_spec(spec: Spec, gravity_mps2: float) -> IrregularSea:
    spec.check_keys(('profile', 'hs_m', 'tp_s', 'gamma', 'heading_deg', 'spreading_exponent', 'seed',
                     'n_frequencies', 'rao_table', 'lever_arm_m'))
    hs = spec.number('hs_m', lo=0.0, unit='m')
    tp = spec.number('tp_s', lo=0.0, lo_open=True, unit='s')
    gamma = spec.number('gamma', 3.3, lo=1.0, hi=10.0)
    heading = spec.number('heading_deg', 180.0, unit='deg')
    spread = spec.optional_number('spreading_exponent', lo=0.0, lo_open=True, hi=100.0)
    seed = spec.integer('seed', 0, lo=0)
    n = spec.integer('n_frequencies', 256, lo=16, hi=8192)
    table = RaoTable.load(spec.string('rao_table', 'davit_vessel'), key=spec.key('rao_table'))
    lever = spec.vec3('lever_arm_m', (0.0, 0.0, 0.0), unit='m')
    return irregular_sea(hs, tp, gamma=gamma, heading_deg=heading, spreading_exponent=spread, seed=seed,
                         n_frequencies=n, table=table, lever_arm_m=lever, gravity_mps2=gravity_mps2)
