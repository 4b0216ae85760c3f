"""A bag's recorded support motion as a :class:`~multistring_sim.physics.kinematics.SampledSupport`.

:func:`support_from_bag` reads ``support/accel`` (AccelStamped) or ``support/imu`` (Imu) of a bag
and turns each sample into a support state through the node's own conditioner
(:class:`~multistring_sim.app.conditioner.SupportConditioner`: the same conversion, the same
rejections -- non-finite values, non-unit orientations, stamps at or before the newest, beyond the
plausibility limits), so a re-simulation offline sees what the node saw.  No frame check (the
bag's frame is reported) and no future check (there is no receiver clock).

Time: ``t_s = stamp - first accepted stamp`` (:func:`~multistring_sim.app.conditioner.ns_to_s`).  Every problem is a
:class:`~multistring_sim.errors.BagError` naming the file: unreadable or truncated bag (from the
reader), a type the bag does not define, no support-motion topic, no usable sample.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import BagError
from ..logs.bag_reader import BagReader
from ..logs.support_playback import ACCEL_TYPE, IMU_TYPE, check_types, support_topics
from ..physics.kinematics import STANDARD_GRAVITY_MPS2, SampledSupport, SupportState
from .conditioner import Accepted, InputCounts, InputLimits, SupportConditioner, ns_to_s


@dataclass
class Playback:
    """The support motion read from a bag, and what was read."""

    support: SampledSupport
    topic: str
    samples: int
    skipped: int
    duration_s: float
    first_stamp_ns: int
    frame_id: str
    times_s: list[float] = field(default_factory=list, repr=False)
    states: list[SupportState] = field(default_factory=list, repr=False)
    counts: InputCounts = field(default_factory=InputCounts, repr=False)


def support_from_bag(path: str | os.PathLike[str], *, source: str = 'auto', namespace: str | None = None,
                     gravity_mps2: float = STANDARD_GRAVITY_MPS2, limits: InputLimits | None = None) -> Playback:
    """The support motion of the bag at ``path``.

    ``source``: ``accel`` (support/accel), ``imu`` (support/imu) or ``auto`` (accel if the bag has
    it, else imu).  ``gravity_mps2``: g of the scenario that will be driven by it.
    """
    p = Path(path)
    reader = BagReader(p)
    check_types(reader)
    topics = support_topics(reader, namespace)
    accel = [t for t, ty in topics.items() if ty == ACCEL_TYPE]
    imu = [t for t, ty in topics.items() if ty == IMU_TYPE]
    if source not in ('auto', 'accel', 'imu'):
        raise BagError(f'{p}: support source {source!r}: expected auto, accel or imu')
    chosen = (accel or imu) if source == 'auto' else (accel if source == 'accel' else imu)
    if not chosen:
        have = ', '.join(sorted(reader.topics())) or 'none'
        want = {'auto': 'support/accel or support/imu', 'accel': 'support/accel', 'imu': 'support/imu'}[source]
        raise BagError(f'{p}: no support motion: the bag has no {want} topic (its topics: {have})')
    if len(chosen) > 1:
        raise BagError(f'{p}: several support topics ({", ".join(chosen)}): give the namespace')
    topic = chosen[0]
    is_accel = topics[topic] == ACCEL_TYPE
    g = float(gravity_mps2)
    lim = limits or InputLimits(future_tolerance_s=None)
    cond = SupportConditioner('accel' if is_accel else 'imu', g, None, lim)
    support = SampledSupport(gravity_mps2=g)
    times: list[float] = []
    states: list[SupportState] = []
    first: int | None = None
    frame = ''
    for rec in reader.records([topic]):
        m = rec.message
        out = cond.take_accel(m) if is_accel else cond.take_imu(m)
        if not isinstance(out, Accepted):
            continue
        if first is None:
            first = out.stamp_ns
            frame = str(m.header.frame_id)
        t_s = ns_to_s(out.stamp_ns - first)
        support.append(t_s, out.state)
        times.append(t_s)
        states.append(out.state)
    if first is None:
        raise BagError(f'{p}: no support motion: {topic} holds no usable sample')
    return Playback(support, topic, len(times), cond.counts.rejected, times[-1], first, frame, times, states,
                    cond.counts)
