"""Offline orchestration: a scenario simulated at a publish rate, tick by tick, as the live node would.

:func:`simulation_reports` drives one :class:`~multistring_sim.physics.simulation.Simulation` on the
scenario's own support motion through the one :class:`~multistring_sim.app.monitor.Monitor`, at
``t_s = k / publish_rate_hz`` for ``k = 0 .. floor(duration_s * rate)``: the reports an offline bag
(:mod:`multistring_sim.ros.offline_bag`) turns into messages with the node's message builder.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

from ..errors import ConfigError
from ..physics.simulation import Simulation
from .monitor import AlertLimits, Monitor, Report

#: The most ticks one offline run may have (10 kHz for 10^5 s): a bound, not a working point.
MAX_TICKS = 1_000_000_000


def tick_count(duration_s: float, publish_rate_hz: float) -> int:
    """Number of ticks after the one at t = 0 (``floor(duration_s * rate)``), ConfigError when unbounded."""
    if isinstance(duration_s, bool) or not (isinstance(duration_s, (int, float)) and math.isfinite(duration_s)
                                            and duration_s > 0.0):
        raise ConfigError('duration_s', duration_s, 'a finite time > 0 in s')
    n = math.floor(duration_s * publish_rate_hz + 1e-9)
    if n > MAX_TICKS:
        raise ConfigError('duration_s', duration_s, f'at most {MAX_TICKS} ticks at {publish_rate_hz:g} Hz')
    return n


def simulation_reports(cfg: Any, duration_s: float, publish_rate_hz: float,
                       limits: AlertLimits | None = None) -> Iterator[tuple[int, float, Report]]:
    """``(k, t_s, report)`` at every tick; ``cfg`` a :class:`~multistring_sim.config.ScenarioConfig`."""
    n = tick_count(duration_s, publish_rate_hz)
    monitor = Monitor(Simulation(cfg.scenario, cfg.motion, cfg.settings), cfg.motion, limits,
                      chunk_s=max(0.1, 2.0 / publish_rate_hz))  # one core call per tick, as the node
    for k in range(n + 1):
        t_s = k / publish_rate_hz
        yield k, t_s, monitor.tick(t_s)
