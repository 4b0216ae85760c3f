"""The V-pendulum's free swing from the event-driven core, beside the thesis's closed forms.

Thesis Sec. II.A idealisation: lossless switch (|Va| = |Vb|, ``RigidStrings(lossless_switch=True)``),
fixed support, released from rest at theta0 about the trailing anchor.  Over alpha x theta0
(Figs 28-31) this gives the exact nonlinear period to compare eq. (2.27), SCPA (2.35) and the
energy method (2.41) with; the largest and smallest string tension (Figs 35-39, eq. 2.43); and
the load's horizontal and vertical excursions (Figs 32-33).

``simulate_free_swing`` runs ``physics.simulation.Simulation`` (imported when called).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

from ..errors import ConfigError
from ..physics.geometry import Geometry, two_string
from ..physics.kinematics import STANDARD_GRAVITY_MPS2, FixedSupport
from ..physics.model import EventKind, RigidStrings, Scenario
from . import closed_forms as cf

G = STANDARD_GRAVITY_MPS2


def v_release_point_m(geometry: Geometry, theta0_rad: float) -> tuple[float, float, float]:
    """Load swung by theta0 (> 0: towards +x) about the trailing anchor of a ``two_string`` V."""
    if geometry.preset != 'two_string':
        raise ConfigError('geometry.preset', geometry.preset, "'two_string'")
    s1, s2 = geometry.strings
    pivot = s2 if theta0_rad >= 0.0 else s1   # swinging forward, the rear string stays taut
    ax, _, az = pivot.anchor_m
    ell = pivot.rest_length_m
    rest = geometry.rest_point_m
    phi0 = math.atan2(rest[0] - ax, -(rest[2] - az))
    phi = phi0 + theta0_rad
    return (ax + ell * math.sin(phi), 0.0, az - ell * math.cos(phi))


def excursions_m(alpha_rad: float, theta0_rad: float, length_m: float) -> tuple[float, float]:
    """(horizontal, vertical) excursion from the rest point at amplitude theta0 (Figs 32-33).

    On a string of length l inclined alpha + theta0: dx = l (sin(alpha + A) - sin(alpha)),
    dz = l (cos(alpha) - cos(alpha + A)).
    """
    a, amp = alpha_rad, abs(theta0_rad)
    return (length_m * (math.sin(a + amp) - math.sin(a)), length_m * (math.cos(a) - math.cos(a + amp)))


@dataclass(frozen=True)
class FreeSwing:
    """One lossless free swing from the core (for the given mass and drop)."""

    alpha_deg: float
    theta0_deg: float
    length_m: float
    period_s: float                  # between the 1st and 3rd string switches
    switch_times_s: tuple[float, ...]
    max_tension_n: float             # largest over the run (at a switch: the core's peak tension)
    min_tension_n: float             # taut string at the turning points between switches
    max_horizontal_m: float          # |x| of the load at those turning points
    max_rise_m: float                # height above the rest point at those turning points

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def simulate_free_swing(alpha_rad: float, theta0_rad: float, *, drop_m: float = 1.0, mass_kg: float = 1.0,
                        g_mps2: float = G, switches: int = 3) -> FreeSwing:
    """Release the lossless V from theta0 and run it to its ``switches``-th string switch.

    Two deterministic runs: the first finds the switch times (events), the second stops at the
    midpoints between consecutive switches -- the turning points of the lossless swing, by its
    symmetry -- where the tension is least and the excursion largest.  The release point itself
    is not used (it is the initial condition).
    """
    from ..physics.simulation import Simulation  # the core; imported on use

    if not 0.0 < alpha_rad < math.pi / 4:
        raise ConfigError('alpha_rad', alpha_rad, 'an angle in (0, pi/4): the thesis idealisation needs a switch')
    if not 0.0 < abs(theta0_rad) < math.pi / 2 - alpha_rad:
        raise ConfigError('theta0_rad', theta0_rad, f'0 < |theta0| < pi/2 - alpha = {math.pi / 2 - alpha_rad:.6g}')
    if switches < 3:
        raise ConfigError('switches', switches, 'at least 3 (a full period)')
    geo = two_string(math.degrees(alpha_rad), drop_m)
    scenario = Scenario(geometry=geo, mass_kg=mass_kg, strings=RigidStrings(lossless_switch=True),
                        initial_position_m=v_release_point_m(geo, theta0_rad), gravity_mps2=g_mps2)
    ell = geo.strings[0].rest_length_m
    # A sampling pace only.  Deliberately incommensurate with the period: the core (as of this
    # writing) can miss a switch that falls exactly on an advance_to target.
    step = cf.nonlinear_period_s(alpha_rad, abs(theta0_rad), ell, g_mps2) / (16 + 1 / math.pi)
    sim = Simulation(scenario, FixedSupport(g_mps2))
    switch_t: list[float] = []
    k = 0
    while len(switch_t) < switches:
        k += 1
        if k > 64 * switches:
            raise ConfigError('theta0_rad', theta0_rad, 'a swing that switches strings (the core found '
                              f'{len(switch_t)} switches by {sim.t_s:.3g} s)')
        snap = sim.advance_to(k * step)
        _check_reach(snap, geo)
        switch_t += [e.t_s for e in snap.events if e.kind in (EventKind.IMPACT, EventKind.TAUT)]
    peak = max(sim.peak_tension_n.values())
    rerun = Simulation(scenario, FixedSupport(g_mps2))
    rest = geo.rest_point_m
    t_min, x_max, z_max = math.inf, 0.0, -math.inf
    for a, b in zip(switch_t[:switches - 1], switch_t[1:switches], strict=True):
        snap = rerun.advance_to((a + b) / 2)
        _check_reach(snap, geo)
        t_min = min(t_min, max(s.tension_n for s in snap.strings))
        x_max = max(x_max, abs(snap.position_m[0] - rest[0]))
        z_max = max(z_max, snap.position_m[2] - rest[2])
    return FreeSwing(
        alpha_deg=math.degrees(alpha_rad), theta0_deg=math.degrees(theta0_rad), length_m=ell,
        period_s=switch_t[2] - switch_t[0], switch_times_s=tuple(switch_t[:switches]),
        max_tension_n=peak, min_tension_n=t_min, max_horizontal_m=x_max, max_rise_m=z_max)


#: Largest overstretch (m) of a rigid string the core may show (its constraint drift goal is 1e-9 m).
REACH_TOL_M = 1e-8


class CoreInconsistencyError(RuntimeError):
    """The core returned a state its own model forbids (a rigid string longer than its length)."""


def _check_reach(snap: Any, geo: Geometry) -> None:
    for r, spec in zip(snap.strings, geo.strings, strict=True):
        if r.length_m - spec.rest_length_m > REACH_TOL_M:
            raise CoreInconsistencyError(
                f'core state at t = {snap.t_s:.12g} s has rigid string {r.name} overstretched by '
                f'{r.length_m - spec.rest_length_m:.3g} m (a missed event); no result reported')


def comparison_rows(alphas_rad: Sequence[float], theta0s_rad: Sequence[float], *, drop_m: float = 1.0,
                    mass_kg: float = 1.0, g_mps2: float = G) -> list[dict[str, float]]:
    """Per (alpha, theta0): core period, tensions and excursions, and each closed form's error."""
    rows = []
    for a in alphas_rad:
        for th in theta0s_rad:
            sw = simulate_free_swing(a, th, drop_m=drop_m, mass_kg=mass_kg, g_mps2=g_mps2)
            ell = sw.length_m
            exact = cf.nonlinear_period_s(a, th, ell, g_mps2)
            t_hi, t_lo = cf.swing_tension_extremes_n(mass_kg, a, th, g_mps2)
            dx, dz = excursions_m(a, th, ell)
            rows.append({
                'alpha_deg': math.degrees(a), 'theta0_deg': math.degrees(th), 'length_m': ell,
                'simulated_period_s': sw.period_s, 'elliptic_period_s': exact,
                'elliptic_vs_simulated': exact / sw.period_s - 1.0,
                'eq2_27_rel_err': cf.piecewise_linear_period_s(a, th, ell, g_mps2) / sw.period_s - 1.0,
                'scpa_rel_err': cf.scpa_period_s(a, th, ell, g_mps2) / sw.period_s - 1.0,
                'energy_rel_err': cf.energy_period_s(a, th, ell, g_mps2) / sw.period_s - 1.0,
                'simulated_max_tension_n': sw.max_tension_n, 'eq2_43_max_tension_n': t_hi,
                'simulated_min_tension_n': sw.min_tension_n, 'eq2_43_min_tension_n': t_lo,
                'simulated_max_horizontal_m': sw.max_horizontal_m, 'max_horizontal_m': dx,
                'simulated_max_rise_m': sw.max_rise_m, 'max_rise_m': dz,
            })
    return rows
