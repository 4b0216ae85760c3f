"""A few hostile inputs end to end over real DDS on loopback (the process, its signals, latched /tf_static).

The behaviour itself is tested in process (tests/test_node_time.py, test_node_inputs.py); these
check that the running executable does the same and stops on SIGINT / SIGTERM in that state.
"""

from __future__ import annotations

import signal

import pytest

from multistring_sim.ros.node_api import LATCHED_QOS, stamp_ns
from multistring_sim.testing import SimulatorProcess

pytestmark = [pytest.mark.dds, pytest.mark.slow]
V30 = {'geometry.alpha_deg': 30.0, 'mass_kg': 2.0, 'input_timeout_s': 5.0}


def _wait(sim, predicate, what, timeout_s=20.0):
    sim.wait_for(predicate, what, timeout_s)


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_first_sample_stamped_zero_reanchors_and_the_node_still_stops_on_a_signal(sig):
    """Before: 1.8e9 s integrated in one tick; SIGINT and SIGTERM ignored, only SIGKILL stopped it."""
    sim = SimulatorProcess(V30, use_sim_time=False)
    sim.start()
    try:
        sim.publish_accel(0.0)
        _wait(sim, lambda: any(tk.diagnostics is not None and 're-anchored' in tk.status.message
                               for tk in list(sim.ticks.values())), 're-anchored on /diagnostics')
        for k in range(1, 20):
            sim.publish_accel(0.01 * k)
            sim.spin(0.01)
        _wait(sim, lambda: any(tk.pose is not None for tk in list(sim.ticks.values())), 'a pose')
        messages = [tk.status.message for tk in list(sim.ticks.values()) if tk.diagnostics is not None]
        assert any('use_sim_time:=true' in m for m in messages)
    finally:
        rc = sim.stop(sig, timeout_s=5.0)  # a node that ignores the signal is killed: rc -9
    assert rc == 0


def test_a_future_sample_over_dds_is_rejected_and_later_samples_drive_the_node():
    sim = SimulatorProcess(V30, use_sim_time=True)
    sim.start()
    try:
        sim.publish_accel(2.0**31 - 1)
        ticks = sim.run_accel(lambda t: (0.0, 0.0, 0.0), until_s=0.2)
        values = ticks[-1].values
        assert values['input_rejected_future'] == '1' and values['input_dropped_out_of_order'] == '0'
        assert ticks[-1].pose is not None and ticks[-1].level == 0
    finally:
        assert sim.stop() == 0


def test_tf_static_reaches_a_late_subscriber_and_tf_follows_the_pose():
    sim = SimulatorProcess(V30, use_sim_time=True)
    sim.start()
    try:
        tfs = []
        sim._node.create_subscription('tf2_msgs/msg/TFMessage', '/tf', tfs.append, 100)
        ticks = sim.run_accel(lambda t: (0.0, 0.0, 0.0), until_s=0.1)
        static = []
        sim._node.create_subscription('tf2_msgs/msg/TFMessage', '/tf_static', static.append, LATCHED_QOS)
        _wait(sim, lambda: bool(static), '/tf_static (latched) for a subscriber that came late')
        assert sorted(t.child_frame_id for t in static[0].transforms) == ['support_anchor_s1', 'support_anchor_s2']
        _wait(sim, lambda: len(tfs) >= len(ticks), '/tf of every tick')
        by_stamp = {stamp_ns(m.transforms[0].header.stamp): m.transforms[0] for m in tfs}
        for tk in ticks:
            tr = by_stamp[tk.t_ns]
            assert tr.child_frame_id == 'load' and tr.header.frame_id == 'support'
            assert (tr.transform.translation.x, tr.transform.translation.y, tr.transform.translation.z) == \
                tk.position_m
    finally:
        assert sim.stop() == 0
