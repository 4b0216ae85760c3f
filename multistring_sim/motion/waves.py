"""Regular-wave vessel motion: one harmonic per degree of freedom.

``support.profile: regular_wave`` keys (each DOF optional; an omitted DOF does not move):

``surge``, ``sway``, ``heave``
    mappings ``{amplitude_m, period_s, phase_deg}``: the MRP moves
    ``q = amplitude_m * cos(2 pi t / period_s + phase_deg)`` along x forward, y left, z up.
``roll``, ``pitch``, ``yaw``
    mappings ``{amplitude_deg, period_s, phase_deg}``: the Z-Y-X Euler angle, right-handed about
    x forward, y left, z up (positive roll lifts the port side, positive pitch the stern).
``lever_arm_m``
    [x, y, z], the support point (crane tip, davit head) from the motion reference point, in
    vessel axes, m (default [0, 0, 0]).

``phase_deg`` defaults to 0.

Or, instead of the per-DOF keys, a regular wave through the vessel's RAOs:

``wave``
    ``{amplitude_m, period_s, heading_deg, phase_deg}``: the wave elevation at the MRP is
    ``amplitude_m * cos(2 pi t / period_s + phase_deg)``, travelling to ``heading_deg`` (as in
    :mod:`multistring_sim.motion.rao`; default 180, head seas); each DOF responds with its RAO.
``rao_table``
    a shipped table name (``davit_vessel``, the default: the davit vessel's hull by BEM;
    ``davit_vessel_synthetic``: its synthetic predecessor) or a CSV path.

The kinematics (exact rigid-body, angular motion given to the physics as angular velocity,
angular acceleration and gravity direction) are those of
:class:`~multistring_sim.motion.vessel.HarmonicVesselMotion`.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ConfigError
from ._spec import Spec
from .rao import RaoTable
from .vessel import DOFS, HarmonicVesselMotion

_TRANSLATIONS = ('surge', 'sway', 'heave')


def regular_wave(amplitudes: dict[str, float], periods_s: dict[str, float],
                 phases_rad: dict[str, float] | None = None,
                 lever_arm_m: tuple[float, float, float] = (0.0, 0.0, 0.0),
                 gravity_mps2: float = 9.81) -> HarmonicVesselMotion:
    """Harmonic motion per DOF: amplitude (m or rad), period (s) and phase (rad) by DOF name."""
    phases_rad = phases_rad or {}
    names = [d for d in DOFS if d in amplitudes]
    omega = np.array([2.0 * math.pi / periods_s[d] for d in names], dtype=float)
    coeff = np.zeros((6, len(names)), dtype=complex)
    for j, d in enumerate(names):
        coeff[DOFS.index(d), j] = amplitudes[d] * np.exp(1j * phases_rad.get(d, 0.0))
    return HarmonicVesselMotion(omega, coeff, lever_arm_m, gravity_mps2)


def regular_wave_through_rao(amplitude_m: float, period_s: float, heading_deg: float, phase_rad: float,
                             table: RaoTable, lever_arm_m: tuple[float, float, float] = (0.0, 0.0, 0.0),
                             gravity_mps2: float = 9.81, key: str = 'support.wave') -> HarmonicVesselMotion:
    """One wave component through the RAO table: q_k = a |RAO_k| cos(w t + eps + phase_k)."""
    w = 2.0 * math.pi / period_s
    if not table.omega_min_rps <= w <= table.omega_max_rps:
        raise ConfigError(f'{key}.period_s', period_s,
                          f'a period inside the RAO table {table.source}: {table.period_range_text}')
    h = table.check_heading(heading_deg, f'{key}.heading_deg')
    rao = table.interpolate(np.array([w]), np.array([h]))
    coeff = rao * (amplitude_m * np.exp(1j * phase_rad))
    return HarmonicVesselMotion(np.array([w]), coeff, lever_arm_m, gravity_mps2)


def regular_wave_from_spec(spec: Spec, gravity_mps2: float) -> HarmonicVesselMotion:
    spec.check_keys(('profile', 'lever_arm_m', 'wave', 'rao_table', *DOFS))
    if spec.has('wave'):
        for d in DOFS:
            if spec.has(d):
                raise ConfigError(spec.key(d), spec.data[d], 'no per-DOF motion together with support.wave')
        wave = spec.sub('wave')
        wave.check_keys(('amplitude_m', 'period_s', 'heading_deg', 'phase_deg'))
        table = RaoTable.load(spec.string('rao_table', 'davit_vessel'), key=spec.key('rao_table'))
        return regular_wave_through_rao(
            wave.number('amplitude_m', lo=0.0, unit='m'),
            wave.number('period_s', lo=0.0, lo_open=True, unit='s'),
            wave.number('heading_deg', 180.0, unit='deg'),
            math.radians(wave.number('phase_deg', 0.0, unit='deg')),
            table, spec.vec3('lever_arm_m', (0.0, 0.0, 0.0), unit='m'), gravity_mps2, spec.key('wave'))
    if spec.has('rao_table'):
        raise ConfigError(spec.key('rao_table'), spec.data['rao_table'], 'to be given only with support.wave')
    amps: dict[str, float] = {}
    periods: dict[str, float] = {}
    phases: dict[str, float] = {}
    for d in DOFS:
        if not spec.has(d):
            continue
        sub = spec.sub(d)
        amp_key = 'amplitude_m' if d in _TRANSLATIONS else 'amplitude_deg'
        sub.check_keys((amp_key, 'period_s', 'phase_deg'))
        if d in _TRANSLATIONS:
            amps[d] = sub.number(amp_key, lo=0.0, unit='m')
        else:
            amps[d] = math.radians(sub.number(amp_key, lo=0.0, hi=90.0, hi_open=True, unit='deg'))
        periods[d] = sub.number('period_s', lo=0.0, lo_open=True, unit='s')
        phases[d] = math.radians(sub.number('phase_deg', 0.0, unit='deg'))
    lever = spec.vec3('lever_arm_m', (0.0, 0.0, 0.0), unit='m')
    return regular_wave(amps, periods, phases, lever, gravity_mps2)
