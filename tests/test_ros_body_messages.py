"""The message builder with a rigid-body load (issue 14 item 4): ``mass/pose`` and ``/tf`` carry the
body's attitude, ``mass/twist`` its angular velocity, the markers draw its box or cylinder and every
sling to its lifting point, the wrenches pull along each sling.

The snapshot is written by hand with the contract's ``Snapshot.bodies`` (kernel_api.md section 1:
``BodyReading(name, position_m (CoG), orientation_wxyz (body -> support), velocity_mps,
angular_velocity_rps (support frame))``).
References here: a yaw of theta about z is the quaternion (cos theta/2, 0, 0, sin theta/2) and the
rotation Rz(theta) = [[c, -s, 0], [s, c, 0], [0, 0, 1]], written out; a lifting point p of a body with
CoG c is at x + Rz (p - c), the body frame's origin (the shape's centre) at x - Rz c.
"""

from __future__ import annotations

import math

import pytest

from multistring_sim.physics import model
from multistring_sim.physics.body import BodySpec, BoxShape, CylinderShape, LiftingPoint
from multistring_sim.physics.model import Mode, Snapshot, StringReading
from multistring_sim.ros.memory_transport import msg_type
from multistring_sim.ros.messages import Identity, MessageBuilder

THETA = math.radians(30.0)
C, S = math.cos(THETA), math.sin(THETA)
Q_WXYZ = (math.cos(THETA / 2), 0.0, 0.0, math.sin(THETA / 2))
X_COG = (0.3, -0.2, -4.0)
COG = (0.1, 0.0, -0.05)
POINTS = {'bow': (1.0, 0.0, 0.25), 'stern': (-1.0, 0.0, 0.25)}
ANCHORS = ((1.2, 0.0, 0.0), (-1.0, 0.0, 0.0))
OMEGA = (0.01, -0.02, 0.05)
TENSIONS = (1200.0, 800.0)


def rz(v):
    return (C * v[0] - S * v[1], S * v[0] + C * v[1], v[2])


def at(p):
    """Where a body-frame point is in the support frame: x + Rz (p - c)."""
    r = rz(tuple(a - b for a, b in zip(p, COG, strict=True)))
    return tuple(x + d for x, d in zip(X_COG, r, strict=True))


def spec(shape):
    return BodySpec(200.0, ((20.0, 0.0, 0.0), (0.0, 60.0, 0.0), (0.0, 0.0, 70.0)), COG,
                    tuple(LiftingPoint(n, p) for n, p in POINTS.items()), shape)


def builder(shape):
    ident = Identity('support', 'load', 'sim: suspension', '/sim', ('s1', 's2'), ANCHORS, (None, None),
                     ('load', 'load'), ('bow', 'stern'), spec(shape))
    return MessageBuilder(msg_type, ident)


def snapshot():
    reading = model.BodyReading(name='load', position_m=X_COG, orientation_wxyz=Q_WXYZ, velocity_mps=(0.1, 0.0, 0.0),
                                angular_velocity_rps=OMEGA)
    strings = tuple(StringReading(n, 3.0, 0.0, t, True, t) for n, t in zip(('s1', 's2'), TENSIONS, strict=True))
    return Snapshot(1.0, X_COG, (0.1, 0.0, 0.0), strings, Mode.SWING, bodies=(reading,))


def _xyz(v):
    return (v.x, v.y, v.z)


def _xyzw(q):
    return (q.x, q.y, q.z, q.w)


ROS_Q = (Q_WXYZ[1], Q_WXYZ[2], Q_WXYZ[3], Q_WXYZ[0])


def test_pose_and_tf_carry_the_bodys_cog_and_attitude_and_twist_its_angular_velocity():
    b = builder(BoxShape(2.4, 1.0, 0.6))
    snap = snapshot()
    pose = b.pose(5, snap).pose
    assert _xyz(pose.position) == X_COG and _xyzw(pose.orientation) == ROS_Q
    assert _xyz(b.twist(5, snap).twist.angular) == OMEGA
    (load,) = b.tf(5, snap).transforms
    assert load.child_frame_id == 'load' and _xyz(load.transform.translation) == X_COG
    assert _xyzw(load.transform.rotation) == ROS_Q


def test_every_sling_is_drawn_to_its_lifting_point_and_pulls_its_anchor_towards_it():
    b = builder(BoxShape(2.4, 1.0, 0.6))
    snap = snapshot()
    report = type('R', (), {'snapshot': snap})()
    lines = b.markers(5, report, 1e4).markers[0]
    got = [c for p in lines.points for c in _xyz(p)]
    want = [c for a, n in zip(ANCHORS, POINTS, strict=True) for c in (*a, *at(POINTS[n]))]
    assert got == pytest.approx(want, abs=1e-12)
    for w, a, n, t in zip(b.wrenches(5, snap), ANCHORS, POINTS, TENSIONS, strict=True):
        d = [p - q for p, q in zip(at(POINTS[n]), a, strict=True)]
        r = math.sqrt(sum(c * c for c in d))
        assert _xyz(w.wrench.force) == pytest.approx(tuple(t * c / r for c in d), rel=1e-12)


def test_a_box_body_is_a_cube_marker_of_its_dimensions_centred_on_the_body_frame():
    b = builder(BoxShape(2.4, 1.0, 0.6))
    report = type('R', (), {'snapshot': snapshot()})()
    load = b.markers(5, report, 1e4).markers[1]
    assert load.type == load.CUBE and _xyz(load.scale) == (2.4, 1.0, 0.6)
    assert _xyz(load.pose.position) == pytest.approx(at((0.0, 0.0, 0.0)), abs=1e-12)
    assert _xyzw(load.pose.orientation) == pytest.approx(ROS_Q, abs=1e-15)


def test_a_cylinder_body_is_a_cylinder_marker_whose_axis_is_the_bodys():
    """RViz draws a cylinder along its z axis: the marker's orientation turns z onto the body's x axis."""
    b = builder(CylinderShape(0.5, 3.0, 'x'))
    report = type('R', (), {'snapshot': snapshot()})()
    load = b.markers(5, report, 1e4).markers[1]
    assert load.type == load.CYLINDER and _xyz(load.scale) == (1.0, 1.0, 3.0)
    q = load.pose.orientation
    # the image of z under the quaternion (x, y, z, w): the third column of its rotation matrix
    z_image = (2 * (q.x * q.z + q.w * q.y), 2 * (q.y * q.z - q.w * q.x), 1 - 2 * (q.x * q.x + q.y * q.y))
    assert z_image == pytest.approx(rz((1.0, 0.0, 0.0)), abs=1e-15)
