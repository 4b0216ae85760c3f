"""The frozen hybrid state of a simulation: everything that determines how it goes on.

A :class:`HybridState` is the continuous state (time, position, velocity in the support frame)
plus the discrete one (the taut set, whether three strings hold the load still, whether it is
at rest) and the memory the event handling carries between instants (the impact chain in
progress for the Zeno limits, the last event's time and gap, the integrator's last step).
``Simulation.checkpoint()`` returns one; ``Simulation.restart_from(state)`` goes on from it
exactly (bit for bit as if it had never stopped, given the same support motion).
"""

from __future__ import annotations

from dataclasses import dataclass

from .geometry import Vec3
from .winch import DriveState


@dataclass(frozen=True)
class HybridState:
    """One instant of a simulation's hybrid state (support frame, SI)."""

    t_s: float
    position_m: Vec3
    velocity_mps: Vec3
    taut: tuple[int, ...]                  # indices of the taut strings, ascending
    held: bool = False                     # rigid: three independent taut strings hold the load still
    at_rest: bool = False                  # rigid: at rest (start at rest, Zeno limit, held)
    chain: tuple[float, float] | None = None  # (t_s, speed after) of the impact chain in progress
    last_impact_string: int | None = None
    last_event_t_s: float | None = None
    last_event_gap_s: float | None = None
    step_s: float | None = None            # the integrator's last step size (its next first step)
    #: The winches' drives (their live tails: ``winch.DriveState``), by winch name.
    winch_drives: tuple[tuple[str, DriveState], ...] = ()
    #: A plastic chain summed to an accumulation point not reached yet: (its time, the strings the load
    #: rests on there, the speed it was summed from); the chain's tail goes on until then.
    pending_rest: tuple[float, tuple[int, ...], float] | None = None
