"""Shared helpers of the physics tests: building scenarios and exact pendulum quadratures."""

from __future__ import annotations

import math

from scipy.special import ellipk, ellipkinc

from multistring_sim.config import scenario_from_mapping
from multistring_sim.physics.simulation import Simulation

G = 9.81


def make_sim(raw: dict) -> Simulation:
    cfg = scenario_from_mapping(raw)
    return Simulation(cfg.scenario, cfg.motion, cfg.settings)


def one_string(position, velocity, length_m=1.0, mass_kg=1.0, **extra) -> Simulation:
    raw = {'geometry': {'preset': 'custom',
                        'strings': [{'name': 's1', 'anchor_m': [0.0, 0.0, 0.0], 'rest_length_m': length_m}]},
           'mass_kg': mass_kg, 'initial': {'position_m': list(position), 'velocity_mps': list(velocity)}}
    raw.update(extra)
    return make_sim(raw)


def pendulum_period_s(length_m: float, amplitude_rad: float, g: float = G) -> float:
    """Exact period of the simple pendulum: 4 sqrt(l/g) K(k), k = sin(amplitude/2)."""
    k = math.sin(amplitude_rad / 2.0)
    return 4.0 * math.sqrt(length_m / g) * float(ellipk(k * k))


def time_from_bottom_s(length_m: float, amplitude_rad: float, angle_rad: float, g: float = G) -> float:
    """Time for a simple pendulum of the given amplitude to swing from the bottom to ``angle``.

    sin(phi/2) = k sin(psi) turns the quadrature into F(psi, k) sqrt(l/g) (incomplete elliptic
    integral of the first kind).
    """
    k = math.sin(amplitude_rad / 2.0)
    psi = math.asin(min(1.0, math.sin(angle_rad / 2.0) / k))
    return math.sqrt(length_m / g) * float(ellipkinc(psi, k * k))


def energy_j(sim: Simulation, g: float = G) -> float:
    y = sim.state_vector()
    m = sim.scenario.mass_kg
    return 0.5 * m * float(y[3:] @ y[3:]) + m * g * float(y[2])
