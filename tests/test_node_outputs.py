"""What the node publishes and when (issue 12 latency, 13 TF), in process on the memory transport."""

from __future__ import annotations

import json
import math

from tests.node_helpers import OK, PERIOD_NS, WARN, Rig, stamp_s

G = 9.81


def _stamp_ns(m):
    return m.header.stamp.sec * 10**9 + m.header.stamp.nanosec


def test_diagnostics_go_out_at_1_hz_by_default_and_at_once_when_the_level_changes():
    rig = Rig({'diagnostics_rate_hz': 1.0})
    rig.run_accel(PERIOD_NS, 250)  # 2.5 s at rest: OK throughout
    stamps = [_stamp_ns(d) for d in rig.diagnostics()]
    assert [round(s * 1e-9, 2) for s in stamps] == [0.01, 1.0, 2.0]  # the first tick, then the 1 s grid
    rig.accel(251 * PERIOD_NS, frame_id='base_link')  # rejected: WARN at the next tick, at once
    rig.clock(251 * PERIOD_NS)
    assert rig.last_level() == WARN and len(rig.diagnostics()) == 4
    rig.run_accel(252 * PERIOD_NS, 5)
    assert rig.last_level() == OK and len(rig.diagnostics()) == 5  # back to OK: at once too
    assert len(rig.poses()) == 256  # the state goes out every tick regardless


def _swayed_every_tick_and_at_1_hz():
    """Two rigs (/diagnostics every tick, and at 1 Hz) through 3 s of a sway twice the V's limit: the
    strings go slack and snap taut."""
    a = 2.0 * G * math.tan(math.radians(30.0))
    every = Rig()
    sparse = Rig({'diagnostics_rate_hz': 1.0})
    for rig in (every, sparse):
        for k in range(1, 301):
            rig.accel(k * PERIOD_NS, (a * math.sin(2.0 * math.pi * k * 0.01), 0.0, 0.0))
            rig.clock(k * PERIOD_NS)
    return every, sparse


def test_events_between_two_diagnostics_are_all_carried_by_the_next():
    every, sparse = _swayed_every_tick_and_at_1_hz()

    def events(rig):
        return [e for d in rig.diagnostics() for kv in d.status[0].values if kv.key == 'events'
                for e in json.loads(kv.value)]
    assert len(sparse.diagnostics()) < len(every.diagnostics()) // 5
    assert events(sparse) == events(every) and len(events(every)) >= 2


def test_tf_every_tick_and_tf_static_once_markers_at_their_rate():
    rig = Rig({'load_frame_id': 'lifted_boat', 'markers_rate_hz': 10.0})
    rig.run_accel(PERIOD_NS, 50)
    tfs = rig.bus.messages('/tf')
    poses = rig.poses()
    assert len(tfs) == len(poses) == 50
    for tf, pose in zip(tfs, poses, strict=True):
        tr = tf.transforms[0]
        assert (tr.header.frame_id, tr.child_frame_id) == ('support', 'lifted_boat')
        assert tr.header.stamp == pose.header.stamp
        assert (tr.transform.translation.x, tr.transform.translation.y, tr.transform.translation.z) == \
            (pose.pose.position.x, pose.pose.position.y, pose.pose.position.z)
        assert tr.transform.rotation.w == 1.0
    static = rig.bus.messages('/tf_static')
    assert len(static) == 1 and {t.child_frame_id for t in static[0].transforms} == \
        {'support_anchor_s1', 'support_anchor_s2'}
    assert static[0].transforms[0].transform.translation.x == rig.app.config.scenario.geometry.strings[0].anchor_m[0]
    markers = [round(stamp_s(m.markers[0]), 2) for m in rig.bus.messages('/markers')]
    assert markers == [0.01, 0.1, 0.2, 0.3, 0.4, 0.5]  # the first tick, then the 10 Hz grid


def test_pose_goes_out_before_the_other_outputs_of_a_tick():
    rig = Rig()
    order = []
    seen = rig.bus.publish

    def spy(topic, msg):
        order.append(topic)
        seen(topic, msg)
    rig.bus.publish = spy
    rig.run_accel(PERIOD_NS, 2)
    tick = order[order.index('/mass/pose', 3):]
    assert tick[0] == '/mass/pose' and tick[-1] == '/diagnostics'


def test_the_margin_goes_out_on_the_diagnostics_grid_and_a_loss_of_support_at_once():
    """The margin off the input -> pose path (issue 12): ``stability/margin`` on the /diagnostics grid, the
    margin in between carried (``margin_sim_time_s``); a string taut at rest going slack is an ERROR on
    /diagnostics at the very tick, with the margin at 1 Hz as with it at every tick."""
    every, sparse = _swayed_every_tick_and_at_1_hz()
    margins = sparse.bus.messages('/stability/margin')
    assert len(margins) == 4 and len(every.bus.messages('/stability/margin')) == 300  # 0.01, 1, 2, 3 s
    every_margin = [m.data for m in every.bus.messages('/stability/margin')]
    assert [m.data for m in margins] == [every_margin[0], every_margin[99], every_margin[199], every_margin[299]]

    def slack_stamps(rig):
        return [_stamp_ns(d) for d in rig.diagnostics() if 'slack' in d.status[0].message]
    slack = slack_stamps(every)
    onsets = [slack[0], *(s for s, prev in zip(slack[1:], slack[:-1], strict=True) if s - prev > PERIOD_NS)]
    assert len(onsets) >= 2  # the sway slackens a string again and again
    sparse_slack = set(slack_stamps(sparse))
    assert all(s in sparse_slack for s in onsets)  # each onset at its own tick, not on the 1 s grid
    for d in sparse.diagnostics():
        values = {kv.key: kv.value for kv in d.status[0].values}
        t = float(values['margin_sim_time_s'])
        assert 0.0 <= float(values['sim_time_s']) - t < 1.0  # at most one period of the 1 s grid old
