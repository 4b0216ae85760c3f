"""Fuzz of the node running a rigging network (the hook of tests/test_ros_network_node.py) in process: a
seeded stream of support samples (good, NaN, 100 g, future, duplicate, wrong frame), winch messages of
every kind (good, NaN, 1e300, unknown names, ragged, brakes, silences beyond the timeout) and clock jumps
beyond catch_up_limit_s while the support heaves.  The node never crashes or fails, every output stays
finite, each rejected sample is counted under its reason, the line speed never exceeds its limit, the
hook stays above the load and below the anchor, and what the node holds (support samples) stays bounded.
The memory slope of a long run is bench/bench_node_network.py's --soak (docs/topics.md)."""

from __future__ import annotations

import math
import random

import pytest

from multistring_sim.ros.memory_transport import MemoryBus, MemoryNode
from multistring_sim.ros.simulator_node import SimulatorNode
from tests.node_helpers import EVERY_TICK, PERIOD_NS
from tests.test_ros_network_node import NETWORK, SLING, VMAX

SUPPORT_KINDS = ('good',) * 10 + ('nan', 'huge', 'future', 'duplicate', 'frame')
WINCH_KINDS = ('good', 'good', 'good', 'nan', 'huge', 'unknown', 'ragged', 'brake', 'silence')


@pytest.fixture(scope='module')
def fuzz_run(tmp_path_factory):
    f = tmp_path_factory.mktemp('fuzz') / 'hook.yaml'
    f.write_text(NETWORK)
    bus = MemoryBus(keep_last=1)
    node = MemoryNode('simulator', parameter_overrides={'use_sim_time': True, 'diagnostics_rate_hz': EVERY_TICK,
                                                        'scenario_file': str(f), 'swl_n': 1e7,
                                                        'winch_command_timeout_s': 0.3}, bus=bus)
    app = SimulatorNode(node)
    A, JS = node.msg_type('geometry_msgs/msg/AccelStamped'), node.msg_type('sensor_msgs/msg/JointState')
    rng = random.Random(7)
    sent = {k: 0 for k in SUPPORT_KINDS}
    sent_winch = {k: 0 for k in WINCH_KINDS}
    w = 2.0 * math.pi / 4.0
    jump_ns, last_ns, silent_until, held = 0, 0, 0, []
    rows = []
    for k in range(1, 401):
        if k % 150 == 0:  # the clock jumps beyond catch_up_limit_s (1 s), then the input follows: re-anchors
            jump_ns += 2_000_000_000
            node.advance_clock_to((k - 1) * PERIOD_NS + jump_ns)
        t_ns = k * PERIOD_NS + jump_ns
        kind = rng.choice(SUPPORT_KINDS)
        sent[kind] += 1
        m = A()
        m.header.frame_id = 'elsewhere' if kind == 'frame' else 'support'
        stamp = {'future': t_ns + 5_000_000_000, 'duplicate': last_ns}.get(kind, t_ns)
        m.header.stamp = node.time_msg(stamp)
        m.accel.linear.z = 0.3 * w * w * math.cos(w * k * 0.01)
        m.accel.linear.x = {'nan': math.nan, 'huge': 100 * 9.81}.get(kind, 0.05 * math.sin(w * k * 0.01))
        node.deliver('support/accel', m)
        node.spin_once()
        if kind == 'good':
            last_ns = t_ns  # the newest sample that can be accepted
        if k % 2 == 0 and t_ns >= silent_until and k > 4:
            wk = rng.choice(WINCH_KINDS)
            sent_winch[wk] += 1
            if wk == 'silence':
                silent_until = t_ns + 600_000_000
            elif wk == 'brake':
                node.deliver('winch/brake', JS(name=['w1']))
            else:
                c = JS(name=['w1'], velocity=[rng.uniform(-0.8, 0.8)])
                if wk == 'nan':
                    c.velocity = [math.nan]
                elif wk == 'huge':
                    c.velocity = [1e300]
                elif wk == 'unknown':
                    c.name = ['w2']
                elif wk == 'ragged':
                    c.velocity = [0.1, 0.2]
                node.deliver('winch/command', c)
            node.spin_once()
        node.advance_clock_to(t_ns)
        held.append(len(app.support))
        tf = bus.last('/tf')
        state, winch = bus.last('/strings/state'), bus.last('/winch/state')
        if tf is not None and state is not None and winch is not None:
            load, hook = tf.transforms
            rows.append(((load.transform.translation.x, load.transform.translation.y, load.transform.translation.z),
                         (hook.transform.translation.x, hook.transform.translation.y, hook.transform.translation.z),
                         list(state.effort), winch.velocity[0], bus.last('/stability/margin').data))
    return app, sent, sent_winch, rows, held


def test_the_network_node_survives_a_hostile_stream_with_finite_outputs(fuzz_run):
    app, _, _, rows, _ = fuzz_run
    assert len(rows) > 300
    assert app.restarts == 0 and not app._failure
    for load, hook, tensions, speed, margin in rows:
        assert all(math.isfinite(c) for c in (*load, *hook, *tensions, speed, margin))
        assert abs(speed) <= VMAX + 1e-12, 'clamped to the speed limit'
        assert min(tensions) >= 0.0
        assert hook[2] < 0.0 and load[2] < hook[2], 'the hook hangs below the anchor, the load below the hook'
        span = math.dist(load, hook)
        assert span <= SLING + 1e-9, 'a rigid sling never stretches'


def test_every_rejected_support_sample_and_winch_message_is_counted_under_its_reason(fuzz_run):
    app, sent, sent_winch, _, _ = fuzz_run
    c = app.counts
    assert c.received == sum(sent.values()) and c.accepted == sent['good']
    assert c.rejected_nonfinite == sent['nan']
    assert c.rejected_implausible == sent['huge']
    assert c.rejected_future == sent['future']
    assert c.rejected_frame == sent['frame']
    assert c.dropped_duplicate + c.dropped_out_of_order == sent['duplicate']
    wc = app.winches.counts
    assert wc.rejected_nonfinite == sent_winch['nan'] and wc.rejected_unknown == sent_winch['unknown']
    assert wc.rejected_malformed == sent_winch['ragged'] and wc.brakes == sent_winch['brake']
    assert wc.clamped >= sent_winch['huge'] and wc.stale_brakes >= 1
    assert app.reanchors >= 2


def test_what_the_network_node_holds_stays_bounded(fuzz_run):
    *_, held = fuzz_run
    assert max(held) <= 3, held  # the support samples between the simulation's present and the newest
