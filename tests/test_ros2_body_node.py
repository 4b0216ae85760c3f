"""The simulator executable runs a rigid-body load (config/davit_rescue_boat_body.yaml: the rescue boat as a box
on a fall, a 35 kg hook and four slings to its bow and stern lifting points) over a real transport, lock step
under /clock: ``MULTISTRING_SIM_TRANSPORT`` picks it (dds by default; rclpy inside a sourced ROS 2 Jazzy
environment, as ``.ci/run`` runs it), the harness speaks Cyclone DDS.  tests/test_ros_body_node.py checks the
same messages in process; this is the executable on both transports.

References: the rest pose and sling tensions from app's statics (``ScenarioConfig.body.rest``: solved apart
from the dynamics, the boat 3.6348 deg by the stern); at rest ``strings/state`` carries those tensions and the
fall (m + m_h) g, ``mass/pose`` and the ``/tf`` frame of the load the rest CoG and attitude (up to the hook
rig's free yaw about the vertical), ``mass/twist`` no rotation.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import pytest

from multistring_sim.physics.body import rotation_matrix
from multistring_sim.ros.args import TRANSPORT_ENV
from multistring_sim.ros.node_api import stamp_ns
from multistring_sim.testing import SimulatorProcess

REPO = Path(__file__).resolve().parents[1]
BOAT = str(REPO / 'config' / 'davit_rescue_boat_body.yaml')
TRANSPORT = os.environ.get(TRANSPORT_ENV, 'dds') or 'dds'

if TRANSPORT == 'rclpy':
    pytest.importorskip('rclpy', reason='MULTISTRING_SIM_TRANSPORT=rclpy needs a sourced ROS 2 Jazzy environment')
pytest.importorskip('cyclonedds', reason='the harness speaks Cyclone DDS')

pytestmark = [pytest.mark.dds, pytest.mark.slow]


def test_the_body_runs_on_the_node_with_its_rest_pose_tensions_and_tf():
    from multistring_sim.app.scenario import load_scenario
    cfg = load_scenario(BOAT)
    body = cfg.body
    rest = body.rest
    w, x, y, z = rest.orientation_wxyz
    fall_n = (cfg.scenario.mass_kg + 35.0) * 9.81  # the boat and the hook on the fall (the file's gravity 9.81)
    with SimulatorProcess({'scenario_file': BOAT}, start_timeout_s=60.0, step_timeout_s=30.0) as sim:
        tfs = []
        sim._node.create_subscription('tf2_msgs/msg/TFMessage', '/tf', tfs.append, 100)
        ticks = sim.run_accel(lambda t: (0.0, 0.0, 0.0), until_s=0.1)
        tick = ticks[-1]
        assert tick.tensions_n == pytest.approx(rest.tensions_n, rel=1e-9)
        assert tick.tensions_n['fall'] == pytest.approx(fall_n, rel=1e-12)
        assert tick.position_m == pytest.approx(tuple(rest.position_m), abs=1e-9)
        o = tick.pose.pose.orientation
        # the rest attitude is defined up to a turn about the vertical (a hook rig's free yaw: the statics'
        # solves leave it at ~1e-8 rad, differently in two processes), so compare what that turn leaves:
        # the support's vertical seen in the body's axes, R^T e_z
        up_node = rotation_matrix((o.w, o.x, o.y, o.z)).T[:, 2]
        up_rest = rotation_matrix((w, x, y, z)).T[:, 2]
        assert up_node == pytest.approx(up_rest, abs=1e-9)
        pitch_deg = math.degrees(math.asin(-up_node[0]))  # the rest turns the boat about y (by the stern)
        assert abs(pitch_deg) == pytest.approx(3.6348, abs=1e-4)
        assert abs(up_node[1]) < 1e-9  # no roll
        a = tick.twist.twist.angular
        assert (a.x, a.y, a.z) == pytest.approx((0.0, 0.0, 0.0), abs=1e-9)
        sim.wait_for(lambda: any(stamp_ns(m.transforms[0].header.stamp) == tick.t_ns for m in list(tfs)),
                     '/tf of the last tick')
        tf = next(m for m in tfs if stamp_ns(m.transforms[0].header.stamp) == tick.t_ns)
        load = next(t for t in tf.transforms if t.child_frame_id == 'load')
        q = load.transform.rotation
        assert (q.x, q.y, q.z, q.w) == (o.x, o.y, o.z, o.w)
        p = load.transform.translation
        assert (p.x, p.y, p.z) == pytest.approx(tuple(rest.position_m), abs=1e-9)
    assert sim.proc is not None and sim.proc.returncode == 0
