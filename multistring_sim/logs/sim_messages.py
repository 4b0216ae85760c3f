"""Transitional shim: what the simulator publishes moved out of logs/ (formats only).

The topic contract and the message builder are :mod:`multistring_sim.ros.messages`; the alert
policy, the report and the ``/diagnostics`` key values are :mod:`multistring_sim.app.monitor`.
The names below are resolved lazily for the callers not yet switched (ros/recorder_node); import
them from their new modules -- this module goes with the last caller.
"""

from __future__ import annotations

import importlib
from typing import Any

_MOVED = {
    'STATUS_NAME': 'multistring_sim.ros.messages', 'OUTPUT_TOPICS': 'multistring_sim.ros.messages',
    'INPUT_TOPICS': 'multistring_sim.ros.messages', 'WRENCH_TYPE': 'multistring_sim.ros.messages',
    'wrench_force_n': 'multistring_sim.ros.messages', 'AlertLimits': 'multistring_sim.app.monitor',
    'event_text': 'multistring_sim.app.monitor', 'events_json': 'multistring_sim.app.monitor',
    'level_and_message': 'multistring_sim.app.monitor',
}


def __getattr__(name: str) -> Any:
    if name in _MOVED:
        return getattr(importlib.import_module(_MOVED[name]), name)
    raise AttributeError(f'module {__name__!r} has no attribute {name!r}')
