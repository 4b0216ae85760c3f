"""A bag's recorded support motion as a :class:`~multistring_sim.physics.kinematics.SampledSupport`.

:func:`support_from_bag` reads ``support/accel`` (AccelStamped) or ``support/imu`` (Imu) of a bag
and turns each sample into a support state exactly as the live simulator node does
(:mod:`multistring_sim.ros.simulator_node`), so a re-simulation offline sees what the node saw:

* AccelStamped: linear = kinematic acceleration, angular = angular acceleration; gravity level
  ``(0, 0, -g)``; angular velocity the trapezoidal integral of the angular acceleration from 0.
* Imu: ``a = specific force + gravity in the frame``, gravity tilted by the orientation when one is
  given (``orientation_covariance[0] != -1``, a non-zero quaternion), else level; the angular
  acceleration is the backward difference of successive angular velocities (0 for the first).

Time: ``t_s = stamp - first stamp``.  A sample stamped at or before the previous one, or with a
non-finite value, is skipped and counted (as the node drops it).  Every problem is a
:class:`~multistring_sim.errors.BagError` naming the file: unreadable or truncated bag (from the
reader), a type the bag does not define, no support-motion topic.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import BagError
from ..physics.kinematics import STANDARD_GRAVITY_MPS2, SampledSupport, SupportState
from .bag_reader import BagReader
from .schemas import JAZZY

ACCEL_TYPE = 'geometry_msgs/msg/AccelStamped'
IMU_TYPE = 'sensor_msgs/msg/Imu'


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


def gravity_from_quaternion(x: float, y: float, z: float, w: float, g: float) -> tuple[float, float, float]:
    """``R^T (0, 0, -g)`` for the frame orientation ``q`` (third row of R)."""
    r20 = 2.0 * (x * z - w * y)
    r21 = 2.0 * (y * z + w * x)
    r22 = 1.0 - 2.0 * (x * x + y * y)
    return (-g * r20, -g * r21, -g * r22)


def support_topics(reader: BagReader, namespace: str | None = None) -> dict[str, str]:
    """``{topic: type}`` of the bag's support-motion topics (``.../support/accel``, ``.../support/imu``)."""
    out = {}
    for topic, info in reader.topics().items():
        for suffix, type_name in (('support/accel', ACCEL_TYPE), ('support/imu', IMU_TYPE)):
            if topic.endswith('/' + suffix) and info.type_name == type_name:
                ns = topic[: -len(suffix) - 1] or '/'
                if namespace is None or ns == ('/' + namespace.strip('/') if namespace.strip('/') else '/'):
                    out[topic] = type_name
    return out


def check_types(reader: BagReader) -> None:
    """BagError naming the file when a topic's type is neither Jazzy's nor defined in the bag."""
    for topic, info in reader.topics().items():
        if not info.type_name:
            raise BagError(f'{reader.path}: topic {topic} has no schema, so its type is unknown')
        if not JAZZY.knows(info.type_name) and (info.schema_encoding != 'ros2msg' or not info.msgdef.strip()):
            raise BagError(f'{reader.path}: topic {topic} has unknown type {info.type_name}: not a ROS 2 Jazzy '
                           'type, and the bag carries no ros2msg definition of it')


def support_from_bag(path: str | os.PathLike[str], *, source: str = 'auto', namespace: str | None = None,
                     gravity_mps2: float = STANDARD_GRAVITY_MPS2) -> Playback:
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
    support = SampledSupport(gravity_mps2=g)
    times: list[float] = []
    states: list[SupportState] = []
    first: int | None = None
    last: int | None = None
    prev: tuple[float, tuple[float, float, float], tuple[float, float, float]] | None = None
    skipped = 0
    frame = ''
    for rec in reader.records([topic]):
        m = rec.message
        t_ns = int(m.header.stamp.sec) * 1_000_000_000 + int(m.header.stamp.nanosec)
        if last is not None and t_ns <= last:
            skipped += 1
            continue
        if is_accel:
            la, aa = m.accel.linear, m.accel.angular
            a = (float(la.x), float(la.y), float(la.z))
            dw = (float(aa.x), float(aa.y), float(aa.z))
            if not all(math.isfinite(c) for c in (*a, *dw)):
                skipped += 1
                continue
            t_s = 0.0 if first is None else (t_ns - first) * 1e-9
            if prev is None:
                w = (0.0, 0.0, 0.0)
            else:
                t0, w0, dw0 = prev
                h = t_s - t0
                w = (w0[0] + 0.5 * h * (dw0[0] + dw[0]), w0[1] + 0.5 * h * (dw0[1] + dw[1]),
                     w0[2] + 0.5 * h * (dw0[2] + dw[2]))
            state = SupportState(a, w, dw, (0.0, 0.0, -g))
        else:
            f = (float(m.linear_acceleration.x), float(m.linear_acceleration.y), float(m.linear_acceleration.z))
            w = (float(m.angular_velocity.x), float(m.angular_velocity.y), float(m.angular_velocity.z))
            o = m.orientation
            q = (float(o.x), float(o.y), float(o.z), float(o.w))
            has_q = float(m.orientation_covariance[0]) != -1.0 and any(q)
            if not all(math.isfinite(c) for c in (*f, *w, *(q if has_q else ()))) or \
                    (has_q and abs(math.sqrt(sum(c * c for c in q)) - 1.0) > 1e-3):
                skipped += 1
                continue
            t_s = 0.0 if first is None else (t_ns - first) * 1e-9
            grav = gravity_from_quaternion(*q, g) if has_q else (0.0, 0.0, -g)
            a = (f[0] + grav[0], f[1] + grav[1], f[2] + grav[2])
            if prev is None:
                dw = (0.0, 0.0, 0.0)
            else:
                t0, w0, _ = prev
                h = t_s - t0
                dw = ((w[0] - w0[0]) / h, (w[1] - w0[1]) / h, (w[2] - w0[2]) / h)
            state = SupportState(a, w, dw, grav)
        if first is None:
            first = t_ns
            frame = m.header.frame_id
        support.append(t_s, state)
        times.append(t_s)
        states.append(state)
        prev = (t_s, state.angular_velocity_rps, state.angular_accel_rps2)
        last = t_ns
    if first is None:
        raise BagError(f'{p}: no support motion: {topic} holds no usable sample')
    return Playback(support, topic, len(times), skipped, times[-1], first, frame, times, states)
