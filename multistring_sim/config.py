"""Compatibility module: the scenario configuration now lives in the application layer.

The keys, defaults, units and ranges are declared in :mod:`multistring_sim.app.schema`; the
validation that builds the physics inputs is :mod:`multistring_sim.app.scenario`.  The public
names stay importable from here.
"""

from __future__ import annotations

from .app.scenario import (
    DEFAULT_SCENARIO,
    GEOMETRY_KEYS,
    INITIAL_KEYS,
    INTEGRATOR_KEYS,
    STRING_KEYS,
    TOP_KEYS,
    ScenarioConfig,
    apply_overrides,
    load_scenario,
    load_scenario_mapping,
    parse_value,
    scenario_from_mapping,
    swing_state,
)
from .app.schema import flatten, unflatten

__all__ = ['DEFAULT_SCENARIO', 'GEOMETRY_KEYS', 'INITIAL_KEYS', 'INTEGRATOR_KEYS', 'STRING_KEYS', 'TOP_KEYS',
           'ScenarioConfig', 'apply_overrides', 'flatten', 'load_scenario', 'load_scenario_mapping', 'parse_value',
           'scenario_from_mapping', 'swing_state', 'unflatten']
