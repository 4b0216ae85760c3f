"""The offline bag and a lock-stepped node run carry the same messages, topic by topic (issue 10.4).

The node (memory transport, ``use_sim_time``) is fed the support/accel messages of an offline bag of
the thesis ramp, one per tick, each followed by ``/clock`` at its stamp; the offline bag writer is
run on the same support motion as the node sees it (the bag's samples read back through the same
conditioner, as ``multistring-sim replay`` does) with the node's integrator settings (the guard
interval 1 / physics_rate_hz).  Same
support samples, same call times, same monitor and message builder: the messages must be equal to
the last bit, stamps and values (the node's first tick is one period after the start, so stamps
from the second node tick on are compared; its input counters are node-only keys).
"""

from __future__ import annotations

import dataclasses

from multistring_sim.app.support_playback import support_from_bag
from multistring_sim.config import load_scenario
from multistring_sim.logs.bag_reader import read_bag
from multistring_sim.ros.offline_bag import BagOptions, write_simulation_bag
from tests.logs_helpers import float32_colors, plain
from tests.node_helpers import Rig

RAMP = 'config/thesis_four_string_ramp.yaml'
EVERY_TICK = ('/mass/pose', '/mass/twist', '/strings/state', '/tf', *(f'/strings/s{i}/wrench' for i in range(1, 5)))


def _by_stamp(msgs):
    out = {}
    for m in msgs:
        h = m.header if hasattr(m, 'header') else (m.transforms if hasattr(m, 'transforms') else m.markers)[0].header
        out[(h.stamp.sec, h.stamp.nanosec)] = m
    return out


def test_offline_bag_and_lock_stepped_node_carry_equal_messages(tmp_path):
    cfg = load_scenario(RAMP)
    write_simulation_bag(cfg, 1.0, tmp_path / 'input', publish_rate_hz=100.0)
    accels = [r.message for r in read_bag(tmp_path / 'input', ['/support/accel'])]
    playback = support_from_bag(tmp_path / 'input', source='accel', gravity_mps2=cfg.scenario.gravity_mps2)
    node_cfg = dataclasses.replace(cfg, motion=playback.support,
                                   settings=dataclasses.replace(cfg.settings, guard_interval_s=1e-3))
    write_simulation_bag(node_cfg, 1.0, tmp_path / 'offline', options=BagOptions(publish_rate_hz=100.0))
    offline: dict[str, list] = {}
    for r in read_bag(tmp_path / 'offline'):
        offline.setdefault(r.topic, []).append(r.message)

    rig = Rig({'scenario_file': RAMP, 'physics_rate_hz': 1000.0, 'publish_rate_hz': 100.0,
               'markers_rate_hz': 10.0, 'diagnostics_rate_hz': 100.0, 'input_timeout_s': 5.0}, base={})
    for m in accels:  # lock step: the tick's sample, then /clock at its stamp
        rig.node.deliver('support/accel', m)
        rig.clock(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec)
    node = {t: rig.bus.messages(t) for t in rig.bus.topics()}
    assert len(node['/mass/pose']) == 100

    compared = 0
    for topic in (*EVERY_TICK, '/markers', '/diagnostics'):
        mine, theirs = _by_stamp(node[topic]), _by_stamp(offline[topic])
        stamps = sorted(mine)[1:]
        assert stamps, topic
        for st in stamps:
            assert st in theirs, (topic, st)
            a, b = float32_colors(plain(mine[st])), plain(theirs[st])
            if topic == '/diagnostics':
                sa, sb = a['status'][0], b['status'][0]
                va = {kv['key']: kv['value'] for kv in sa.pop('values')}
                vb = {kv['key']: kv['value'] for kv in sb.pop('values')}
                assert set(vb) <= set(va)
                a, b = (a, {k: va[k] for k in vb}), (b, vb)
            assert a == b, (topic, st)
            compared += 1
    assert compared >= 8 * 99 + 9 + 99
    assert [m.data for m in node['/stability/margin']][1:] == [m.data for m in offline['/stability/margin']][2:]
    assert plain(node['/tf_static'][0]) == plain(offline['/tf_static'][0])
