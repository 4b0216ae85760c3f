"""Which topics of a bag carry support motion, and whether the bag defines their types (formats only).

The support motion itself (``support_from_bag``, ``Playback``) is read by
:mod:`multistring_sim.app.support_playback` through the node's conditioner.
"""

from __future__ import annotations

from ..errors import BagError
from .bag_reader import BagReader
from .schemas import JAZZY

ACCEL_TYPE = 'geometry_msgs/msg/AccelStamped'
IMU_TYPE = 'sensor_msgs/msg/Imu'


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
