"""The recorder with a rigging network's simulator (config/davit_rescue_boat_lowering.yaml) on a real
transport: every string's wrench (fall and slings), winch/state, ``/tf`` with the hook's frame and the
latched ``/tf_static`` -- taken by a recorder started after the simulator published it -- land in the
bag, and ``/tf_static`` is stored with the latched QoS (so ``ros2 bag play`` latches it again).

Processes: the simulator and the recorder on ``MULTISTRING_SIM_TRANSPORT`` (dds by default, rclpy inside
a sourced ROS 2 Jazzy environment); the harness (tests' lock step) speaks Cyclone DDS.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from multistring_sim.logs.bag_reader import read_bag
from multistring_sim.ros.args import TRANSPORT_ENV
from multistring_sim.testing import SimulatorProcess, stop_process

REPO = Path(__file__).resolve().parents[1]
DAVIT = str(REPO / 'config' / 'davit_rescue_boat_lowering.yaml')
TRANSPORT = os.environ.get(TRANSPORT_ENV, 'dds') or 'dds'
STRINGS = ['fall', 's1', 's2', 's3', 's4']

if TRANSPORT == 'rclpy':
    pytest.importorskip('rclpy', reason='MULTISTRING_SIM_TRANSPORT=rclpy needs a sourced ROS 2 Jazzy environment')
pytest.importorskip('cyclonedds', reason='the harness speaks Cyclone DDS')

pytestmark = [pytest.mark.dds, pytest.mark.slow]


def _wait_for_line(proc: subprocess.Popen, text: str, timeout_s: float = 60.0) -> str:
    seen = []
    end = time.monotonic() + timeout_s
    assert proc.stderr is not None
    while time.monotonic() < end:
        line = proc.stderr.readline()
        if not line and proc.poll() is not None:
            break
        seen.append(line)
        if text in line:
            return ''.join(seen)
    raise AssertionError(f'{text!r} not logged; stderr: {"".join(seen)}')


def test_a_network_run_is_recorded_with_every_string_tf_and_the_latched_tf_static(tmp_path):
    bag = tmp_path / 'bag'
    with SimulatorProcess({'scenario_file': DAVIT}, winch_names=('davit',), start_timeout_s=60.0,
                          step_timeout_s=30.0) as sim:
        sim.run_accel(lambda t: (0.0, 0.0, 0.0), until_s=0.05)  # /tf_static went out at the first sample
        env = sim.env()
        cmd = [sys.executable, '-m', 'multistring_sim.ros.recorder_node', '--transport', sim.transport, '--ros-args',
               '-p', f'bag_path:={bag}', '-p', f'scenario_file:={DAVIT}']  # its strings: the fall and slings
        rec = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            head = _wait_for_line(rec, 'recording 21 topics')  # contract 8, wrenches 5, winch 3, water 3, TF 2
            end = time.monotonic() + 30.0
            while sim.input_subscriber_count() < 2 and time.monotonic() < end:
                sim.spin(0.05)  # the recorder's support/accel reader matched: the rest match alike
            ticks = sim.run_accel(lambda t: (0.0, 0.0, 0.0), until_s=0.25, from_s=0.05)
            sim.spin(1.0)
        finally:
            _, rest, hung = stop_process(rec, signal.SIGINT, 60.0)
        assert not hung and rec.returncode == 0, head + rest
    records = read_bag(bag)
    by_topic: dict[str, list] = {}
    for r in records:
        by_topic.setdefault(r.topic, []).append(r)
    for name in STRINGS:
        assert by_topic.get(f'/strings/{name}/wrench'), f'no wrench of {name}'
    (static,) = by_topic['/tf_static']
    assert [t.child_frame_id for t in static.message.transforms] == ['support_anchor_fall']
    last_stamp = ticks[-1].t_ns
    tf = [r.message for r in by_topic['/tf']]
    frames = {t.child_frame_id for m in tf for t in m.transforms}
    assert frames == {'load', 'support_point_hook'}
    assert any(m.transforms[0].header.stamp.sec * 10**9 + m.transforms[0].header.stamp.nanosec == last_stamp
               for m in tf)
    assert by_topic['/winch/state'][-1].message.name == ['davit']
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    qos = {t['topic_metadata']['name']: t['topic_metadata']['offered_qos_profiles']
           for t in meta['topics_with_message_count']}
    assert 'transient_local' in str(qos['/tf_static']) and 'transient_local' not in str(qos['/tf'])
