"""Messages of the topic contract (DESIGN.md) filled with plausible values, for tests and benchmarks.

``contract_messages(k, stamp_ns)`` returns, for sample ``k``, one message per topic of a
four-string simulator in namespace ``/lars``: what a live simulator publishes each cycle.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .schemas import JAZZY, MessageTypes

NAMESPACE = '/lars'
STRINGS = ('s1', 's2', 's3', 's4')

#: topic -> type of the contract, in namespace ``/lars`` (four strings).
CONTRACT_TOPICS: dict[str, str] = {
    f'{NAMESPACE}/support/accel': 'geometry_msgs/msg/AccelStamped',
    f'{NAMESPACE}/support/imu': 'sensor_msgs/msg/Imu',
    f'{NAMESPACE}/mass/pose': 'geometry_msgs/msg/PoseStamped',
    f'{NAMESPACE}/mass/twist': 'geometry_msgs/msg/TwistStamped',
    f'{NAMESPACE}/strings/state': 'sensor_msgs/msg/JointState',
    **{f'{NAMESPACE}/strings/{s}/wrench': 'geometry_msgs/msg/WrenchStamped' for s in STRINGS},
    f'{NAMESPACE}/stability/margin': 'std_msgs/msg/Float64',
    '/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray',
    f'{NAMESPACE}/markers': 'visualization_msgs/msg/MarkerArray',
}


class _Builder:
    def __init__(self, types: MessageTypes) -> None:
        c = types.message_class
        self.Time = c('builtin_interfaces/msg/Time')
        self.Duration = c('builtin_interfaces/msg/Duration')
        self.Header = c('std_msgs/msg/Header')
        self.Vector3 = c('geometry_msgs/msg/Vector3')
        self.Point = c('geometry_msgs/msg/Point')
        self.Quaternion = c('geometry_msgs/msg/Quaternion')
        self.Pose = c('geometry_msgs/msg/Pose')
        self.Twist = c('geometry_msgs/msg/Twist')
        self.Accel = c('geometry_msgs/msg/Accel')
        self.Wrench = c('geometry_msgs/msg/Wrench')
        self.ColorRGBA = c('std_msgs/msg/ColorRGBA')
        self.types = {name: c(name) for name in set(CONTRACT_TOPICS.values())}
        self.Status = c('diagnostic_msgs/msg/DiagnosticStatus')
        self.KeyValue = c('diagnostic_msgs/msg/KeyValue')
        self.Marker = c('visualization_msgs/msg/Marker')
        self.MeshFile = c('visualization_msgs/msg/MeshFile')
        self.CompressedImage = c('sensor_msgs/msg/CompressedImage')

    def empty_image(self) -> Any:
        return self.CompressedImage(header=self.Header(stamp=self.Time(sec=0, nanosec=0), frame_id=''),
                                    format='', data=np.zeros(0, np.uint8))

    def header(self, stamp_ns: int, frame: str = 'support') -> Any:
        return self.Header(stamp=self.Time(sec=stamp_ns // 1_000_000_000, nanosec=stamp_ns % 1_000_000_000),
                           frame_id=frame)

    def v3(self, x: float, y: float, z: float) -> Any:
        return self.Vector3(x=float(x), y=float(y), z=float(z))

    def marker(self, h: Any, ident: int, a: np.ndarray, b: np.ndarray, tension: float) -> Any:
        red = min(1.0, tension / 2000.0)
        return self.Marker(
            header=h, ns='strings', id=ident, type=4, action=0,
            pose=self.Pose(position=self.Point(x=0.0, y=0.0, z=0.0),
                           orientation=self.Quaternion(x=0.0, y=0.0, z=0.0, w=1.0)),
            scale=self.v3(0.02, 0.0, 0.0), color=self.ColorRGBA(r=red, g=1.0 - red, b=0.0, a=1.0),
            lifetime=self.Duration(sec=0, nanosec=0), frame_locked=False,
            points=[self.Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in (a, b)],
            colors=[], texture_resource='', texture=self.empty_image(), uv_coordinates=[],
            text='', mesh_resource='', mesh_file=self.MeshFile(filename='', data=np.zeros(0, np.uint8)),
            mesh_use_embedded_materials=False)


_BUILDERS: dict[int, _Builder] = {}


def contract_messages(k: int, stamp_ns: int, types: MessageTypes = JAZZY) -> dict[str, Any]:
    """One message per contract topic for sample ``k`` stamped ``stamp_ns`` (a 1 kHz swing)."""
    b = _BUILDERS.get(id(types)) or _BUILDERS.setdefault(id(types), _Builder(types))
    T = b.types
    t = k * 1e-3
    phi = 0.2 * math.sin(2 * math.pi * 0.5 * t)
    dphi = 0.2 * math.pi * math.cos(2 * math.pi * 0.5 * t)
    length = 3.0
    load = np.array([length * math.sin(phi), 0.0, -length * math.cos(phi)])
    anchors = np.array([[0.5, -0.5, 0.0], [-0.5, -0.5, 0.0], [-0.5, 0.5, 0.0], [0.5, 0.5, 0.0]])
    tensions = 2450.0 * (1.0 + 0.1 * math.cos(phi * 7)) * np.array([1.0, 0.98, 1.02, 1.0])
    h = b.header(stamp_ns)
    out: dict[str, Any] = {}
    ns = NAMESPACE
    out[f'{ns}/support/accel'] = T['geometry_msgs/msg/AccelStamped'](
        header=h, accel=b.Accel(linear=b.v3(0.3 * math.sin(t), 0.0, 0.1 * math.cos(t)),
                                angular=b.v3(0, 0, 0)))
    out[f'{ns}/support/imu'] = T['sensor_msgs/msg/Imu'](
        header=h, orientation=b.Quaternion(x=0.0, y=0.0, z=0.0, w=1.0),
        orientation_covariance=np.zeros(9), angular_velocity=b.v3(0.01, -0.02, 0.0),
        angular_velocity_covariance=np.zeros(9),
        linear_acceleration=b.v3(0.3 * math.sin(t), 0.0, 9.80665 + 0.1 * math.cos(t)),
        linear_acceleration_covariance=np.zeros(9))
    out[f'{ns}/mass/pose'] = T['geometry_msgs/msg/PoseStamped'](
        header=h, pose=b.Pose(position=b.Point(x=load[0], y=load[1], z=load[2]),
                              orientation=b.Quaternion(x=0.0, y=0.0, z=0.0, w=1.0)))
    out[f'{ns}/mass/twist'] = T['geometry_msgs/msg/TwistStamped'](
        header=h, twist=b.Twist(linear=b.v3(length * dphi * math.cos(phi), 0.0,
                                            length * dphi * math.sin(phi)),
                                angular=b.v3(0, 0, 0)))
    dist = np.linalg.norm(load - anchors, axis=1)
    out[f'{ns}/strings/state'] = T['sensor_msgs/msg/JointState'](
        header=h, name=list(STRINGS), position=dist, velocity=np.zeros(4), effort=tensions)
    for i, s in enumerate(STRINGS):
        force = tensions[i] * (load - anchors[i]) / dist[i]
        out[f'{ns}/strings/{s}/wrench'] = T['geometry_msgs/msg/WrenchStamped'](
            header=h, wrench=b.Wrench(force=b.v3(*force), torque=b.v3(0, 0, 0)))
    out[f'{ns}/stability/margin'] = T['std_msgs/msg/Float64'](data=float(0.8 + 0.1 * math.cos(phi)))
    out['/diagnostics'] = T['diagnostic_msgs/msg/DiagnosticArray'](
        header=b.header(stamp_ns, ''),
        status=[b.Status(level=0, name='multistring_sim: suspension', message='rest',
                         hardware_id='lars', values=[
                             b.KeyValue(key='margin', value=f'{0.8 + 0.1 * math.cos(phi):.4f}'),
                             b.KeyValue(key='taut_strings', value='s1 s2 s3 s4'),
                             b.KeyValue(key='mode', value='rest'),
                             b.KeyValue(key='peak_tension_n', value=f'{tensions.max():.1f}'),
                             b.KeyValue(key='last_event', value='none')])])
    out[f'{ns}/markers'] = T['visualization_msgs/msg/MarkerArray'](
        markers=[b.marker(h, i, anchors[i], load, tensions[i]) for i in range(4)])
    return out
