"""The simulator executable runs the davit rescue boat's rigging network (config/davit_rescue_boat_lowering.yaml:
a fall wound on the davit winch, a 35 kg hook, four 2.5 m slings to a 1500 kg point load) over a real
transport, lock step under /clock: ``MULTISTRING_SIM_TRANSPORT`` picks it (dds by default; rclpy inside a
sourced ROS 2 Jazzy environment), the harness speaks Cyclone DDS.

References computed here: at rest the fall carries (m + m_h) g, each sling m g / 4 (four vertical
slings meeting the point load share it equally), the hook hangs at the paid-out 0.5 m below the sheave
and the load 2.5 m below the hook; a command pays the fall out at the winch's 0.25 m/s^2 and the hook
follows the paid-out length.  Short runs: the network is integrated in Python (numpy) until the
compiled kernel takes it, about 2 CPU s per simulated s here.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from multistring_sim.ros.args import TRANSPORT_ENV
from multistring_sim.ros.node_api import stamp_ns
from multistring_sim.testing import SimulatorProcess

REPO = Path(__file__).resolve().parents[1]
DAVIT = str(REPO / 'config' / 'davit_rescue_boat_lowering.yaml')
TRANSPORT = os.environ.get(TRANSPORT_ENV, 'dds') or 'dds'
MASS, HOOK, FALL0, SLING, ACC = 1500.0, 35.0, 0.5, 2.5, 0.25
G = 9.81  # the scenario file's gravity_mps2

if TRANSPORT == 'rclpy':
    pytest.importorskip('rclpy', reason='MULTISTRING_SIM_TRANSPORT=rclpy needs a sourced ROS 2 Jazzy environment')
pytest.importorskip('cyclonedds', reason='the harness speaks Cyclone DDS')

pytestmark = [pytest.mark.dds, pytest.mark.slow]


def _xyz(v):
    return (v.x, v.y, v.z)


def test_the_davit_network_runs_on_the_node_with_its_statics_tf_and_winch():
    with SimulatorProcess({'scenario_file': DAVIT, 'winch_command_timeout_s': 5.0}, winch_names=('davit',),
                          start_timeout_s=60.0, step_timeout_s=30.0) as sim:
        tfs = []
        sim._node.create_subscription('tf2_msgs/msg/TFMessage', '/tf', tfs.append, 100)
        ticks = sim.run_accel(lambda t: (0.0, 0.0, 0.0), until_s=0.1)
        rest = ticks[-1]
        assert rest.state.name == ['fall', 's1', 's2', 's3', 's4']
        assert list(rest.state.effort) == pytest.approx([(MASS + HOOK) * G] + [MASS * G / 4] * 4, rel=1e-12)
        assert list(rest.state.position) == pytest.approx([FALL0] + [SLING] * 4, rel=1e-12)
        assert rest.position_m == pytest.approx((0.0, 0.0, -(FALL0 + SLING)), abs=1e-12)
        assert rest.paid_out_m == {'davit': FALL0}
        assert rest.line_tension_n['davit'] == pytest.approx((MASS + HOOK) * G, rel=1e-12)
        assert rest.level == 0, rest.status.message
        t0_s = sim.clock_ns * 1e-9
        sim.publish_winch_command({'davit': 0.5})
        ticks = sim.run_accel(lambda t: (0.0, 0.0, 0.0), until_s=0.4, from_s=0.1)
        moving = ticks[-1]
        # the command is taken at the node's clock when it arrives (t0 here, the lock step's clock),
        # then the drum accelerates at 0.25 m/s^2: 0.5 + a (t - t0)^2 / 2 at t = 0.4 s
        dt = 0.4 - t0_s
        assert moving.paid_out_m['davit'] == pytest.approx(FALL0 + ACC * dt * dt / 2, rel=1e-9)
        assert moving.line_speed_mps['davit'] == pytest.approx(ACC * dt, rel=1e-9)
        assert moving.tensions_n['fall'] == pytest.approx((MASS + HOOK) * (G - ACC), rel=1e-9)
        sim.wait_for(lambda: any(stamp_ns(m.transforms[0].header.stamp) == moving.t_ns for m in list(tfs)),
                     '/tf of the last tick')
        tf = next(m for m in tfs if stamp_ns(m.transforms[0].header.stamp) == moving.t_ns)
        frames = {t.child_frame_id: _xyz(t.transform.translation) for t in tf.transforms}
        assert set(frames) == {'load', 'support_point_hook'}
        L = moving.paid_out_m['davit']
        assert frames['support_point_hook'] == pytest.approx((0.0, 0.0, -L), abs=1e-9)
        assert frames['load'] == pytest.approx((0.0, 0.0, -L - SLING), abs=1e-9)
    assert sim.proc is not None and sim.proc.returncode == 0
