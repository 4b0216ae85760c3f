"""Offline bags (``simulate --out``): the live node's topics, types and frames; the core's events exactly."""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from rosbags.highlevel import AnyReader

from multistring_sim.app.conditioner import gravity_from_quaternion, quaternion_from_gravity
from multistring_sim.app.monitor import events_json
from multistring_sim.config import load_scenario, scenario_from_mapping
from multistring_sim.errors import BagError
from multistring_sim.logs.bag_reader import BagReader, read_bag
from multistring_sim.logs.schemas import JAZZY
from multistring_sim.logs.sim_bag import SCENARIO_KEY, build
from multistring_sim.physics.simulation import Simulation
from multistring_sim.physics.statics import stability_margin
from multistring_sim.ros.messages import TF_TOPICS
from multistring_sim.ros.offline_bag import BagOptions, write_simulation_bag
from multistring_sim.ros.recorder_node import CONTRACT_TOPICS, WRENCH_TYPE
from tests.logs_helpers import plain

with warnings.catch_warnings():
    warnings.simplefilter('ignore', DeprecationWarning)
    from mcap_ros2.decoder import DecoderFactory

FREE = 'config/thesis_two_string_free.yaml'
RAMP = 'config/thesis_four_string_ramp.yaml'


@pytest.fixture(scope='module')
def free_bag(tmp_path_factory):
    cfg = load_scenario(FREE)
    path = tmp_path_factory.mktemp('sim') / 'free'
    counts = write_simulation_bag(cfg, 3.0, path, publish_rate_hz=50.0)
    return cfg, path, counts


@pytest.fixture(scope='module')
def ramp_bag(tmp_path_factory):
    cfg = load_scenario(RAMP)
    path = tmp_path_factory.mktemp('sim') / 'ramp'
    write_simulation_bag(cfg, 1.0, path, options=BagOptions(publish_rate_hz=100.0, namespace='/lars'))
    return cfg, path


def test_offline_bag_has_the_recorder_contract_topics_types_and_frames(ramp_bag):
    cfg, path = ramp_bag
    expected = {('/diagnostics' if t.startswith('/') else f'/lars/{t}'): ty for t, ty in CONTRACT_TOPICS}
    expected.update({f'/lars/strings/{n}/wrench': WRENCH_TYPE for n in cfg.scenario.geometry.names})
    expected.update(dict(TF_TOPICS))
    topics = BagReader(path).topics()
    assert {t: c.type_name for t, c in topics.items()} == expected
    for rec in read_bag(path):
        header = getattr(rec.message, 'header', None)
        if rec.topic == '/diagnostics':
            assert header.frame_id == ''
        elif rec.topic in ('/tf', '/tf_static'):
            assert {t.header.frame_id for t in rec.message.transforms} == {'support'}
        elif rec.topic.endswith('/markers'):
            assert {m.header.frame_id for m in rec.message.markers} == {'support'}
        elif header is not None:
            assert header.frame_id == 'support', rec.topic


def test_offline_bag_reads_the_same_with_rosbags_and_mcap_ros2(free_bag):
    _cfg, path, counts = free_bag
    mine = [(r.topic, r.log_time_ns, plain(r.message)) for r in read_bag(path)]
    with AnyReader([path]) as reader:
        theirs = [(c.topic, ts, plain(reader.deserialize(raw, c.msgtype))) for c, ts, raw in reader.messages()]
    with (path / 'free_0.mcap').open('rb') as f:
        decoded = [(ch.topic, m.log_time, plain(d)) for _s, ch, m, d in
                   make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages(log_time_order=False)]
    # 151 ticks of accel, imu, pose, twist, state, 2 wrenches, margin, /tf, /diagnostics; markers on the
    # 10 Hz grid (t = 0, 0.1, ... 3.0); /tf_static once
    assert len(mine) == sum(counts.values()) == 151 * 10 + 31 + 1
    assert sorted(theirs, key=repr) == sorted(mine, key=repr)
    assert decoded == mine


def test_offline_bag_carries_the_core_events_exactly(free_bag):
    cfg, path, _ = free_bag
    sim = Simulation(cfg.scenario, cfg.motion, cfg.settings)
    direct = [e for k in range(151) for e in sim.advance_to(k / 50.0).events]  # the bag's tick times
    assert len(direct) >= 6
    one_call = Simulation(cfg.scenario, cfg.motion, cfg.settings).advance_to(3.0).events
    assert [e.t_s for e in direct] == pytest.approx([e.t_s for e in one_call], abs=1e-11)
    got = []
    for rec in read_bag(path, ['/diagnostics']):
        values = {kv.key: kv.value for kv in rec.message.status[0].values}
        got += json.loads(values['events'])
    assert got == [e.as_dict() for e in direct]  # floats compare exactly


def test_state_wrench_and_margin_follow_the_snapshot(ramp_bag):
    cfg, path = ramp_bag
    recs = read_bag(path)
    states = [r.message for r in recs if r.topic == '/lars/strings/state']
    poses = [r.message.pose.position for r in recs if r.topic == '/lars/mass/pose']
    margins = [r.message.data for r in recs if r.topic == '/lars/stability/margin']
    w1 = [r.message.wrench.force for r in recs if r.topic == '/lars/strings/s1/wrench']
    anchor = np.array(cfg.scenario.geometry.strings[0].anchor_m)
    for k in (0, 40, 80):
        t_s = k / 100.0
        assert margins[k] == stability_margin(cfg.scenario.geometry, cfg.scenario.mass_kg, cfg.motion.state(t_s))
        x = np.array([poses[k].x, poses[k].y, poses[k].z])
        f = np.array([w1[k].x, w1[k].y, w1[k].z])
        tension = states[k].effort[0]
        assert tension > 0
        assert np.linalg.norm(f) == pytest.approx(tension, rel=1e-14)
        assert np.allclose(f / tension, (x - anchor) / np.linalg.norm(x - anchor), rtol=0, atol=1e-14)
        assert states[k].position[0] == pytest.approx(np.linalg.norm(x - anchor), rel=1e-14)
    assert list(states[0].name) == ['s1', 's2', 's3', 's4']


def test_offline_bag_metadata_carries_the_scenario(ramp_bag):
    _cfg, path = ramp_bag
    meta = yaml.safe_load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    scenario = yaml.safe_load(meta['custom_data'][SCENARIO_KEY])
    assert scenario['geometry']['preset'] == 'four_string'
    assert meta['version'] == 9 and meta['storage_identifier'] == 'mcap'
    from rosbags.rosbag2 import Reader as Rosbag2Reader
    with Rosbag2Reader(path) as reader:
        for conn in reader.connections:
            assert conn.digest == JAZZY.schema(conn.msgtype).type_hash, conn.topic
            assert conn.ext.serialization_format == 'cdr'
            assert conn.ext.offered_qos_profiles[0].reliability.name == 'RELIABLE'


@pytest.mark.parametrize('roll_deg, pitch_deg', [(0, 0), (10, 0), (0, -15), (20, 25), (-30, 5)])
def test_imu_orientation_tilts_gravity_back_as_the_node_reads_it(roll_deg, pitch_deg):
    g = 9.81
    r, p = math.radians(roll_deg), math.radians(pitch_deg)
    grav = (g * math.sin(p), -g * math.sin(r) * math.cos(p), -g * math.cos(r) * math.cos(p))
    q = quaternion_from_gravity(grav)
    assert math.fsum(c * c for c in q) == pytest.approx(1.0, abs=1e-15)
    assert gravity_from_quaternion(*q, g) == pytest.approx(grav, abs=1e-14)


def test_build_fills_missing_fields_like_rclpy():
    m = build('sensor_msgs/msg/Imu')
    assert m.orientation.w == 1.0 and m.header.frame_id == '' and m.orientation_covariance.shape == (9,)
    assert plain(JAZZY.deserialize(JAZZY.serialize(m), 'sensor_msgs/msg/Imu')) == plain(m)


def test_existing_output_is_refused_naming_it(tmp_path):
    out = tmp_path / 'taken'
    out.mkdir()
    (out / 'x').write_text('keep')
    with pytest.raises(BagError, match='taken'):
        write_simulation_bag(load_scenario(FREE), 0.1, out)
    assert (out / 'x').read_text() == 'keep'


def test_events_key_is_json_with_round_trip_floats():
    cfg = load_scenario(FREE)
    e = Simulation(cfg.scenario, cfg.motion, cfg.settings).advance_to(0.5).events[0]
    assert json.loads(events_json([e]))[0]['t_s'] == e.t_s


def test_offline_bag_analysis_and_replay_import_no_middleware(tmp_path):
    import subprocess
    import sys
    code = ('import sys\n'
            'from multistring_sim.cli.main import main\n'
            f'assert main(["simulate", "{RAMP}", "--duration", "0.2", "--out", "{tmp_path / "b"}"]) == 0\n'
            f'assert main(["analyze", "{tmp_path / "b"}", "--out", "{tmp_path / "r"}"]) == 0\n'
            f'assert main(["replay", "{tmp_path / "b"}", "--config", "{RAMP}", "--out", "{tmp_path / "c"}"]) == 0\n'
            'import multistring_sim.app.support_playback, multistring_sim.ros.offline_bag\n'
            'bad = [m for m in sys.modules if m.split(".")[0] in ("rclpy", "cyclonedds")]\n'
            'assert not bad, bad')
    subprocess.run([sys.executable, '-c', code], check=True, capture_output=True)


@pytest.mark.parametrize('f', [0.5, 0.9])
def test_bag_margin_is_one_minus_f_under_a_constant_acceleration_f_g_tan_alpha(tmp_path, f):
    """Eq. 2.63, independent of the writer's own margin call: X'' = f g tan(alpha) leaves the V 1 - f."""
    a = f * 9.81 * math.tan(math.radians(30.0))
    cfg = scenario_from_mapping({'geometry': {'preset': 'two_string', 'alpha_deg': 30.0, 'drop_m': 1.0},
                                 'mass_kg': 2.0, 'support': {'profile': 'constant', 'accel_mps2': [a, 0.0, 0.0]}})
    write_simulation_bag(cfg, 0.2, tmp_path / 'b', publish_rate_hz=50.0)
    margins = [r.message.data for r in read_bag(tmp_path / 'b', ['/stability/margin'])]
    assert len(margins) == 11 and margins == pytest.approx([1.0 - f] * 11, abs=1e-12)


def test_tf_carries_the_load_pose_and_tf_static_the_anchors(ramp_bag):
    cfg, path = ramp_bag
    recs = read_bag(path, ['/tf', '/tf_static', '/lars/mass/pose'])
    static = [r.message for r in recs if r.topic == '/tf_static']
    assert len(static) == 1
    anchors = {t.child_frame_id: (t.transform.translation.x, t.transform.translation.y, t.transform.translation.z)
               for t in static[0].transforms}
    assert anchors == {f'support_anchor_{s.name}': tuple(s.anchor_m) for s in cfg.scenario.geometry.strings}
    tfs = [r.message.transforms[0] for r in recs if r.topic == '/tf']
    poses = [r.message for r in recs if r.topic == '/lars/mass/pose']
    assert len(tfs) == len(poses) == 101
    for t, p in zip(tfs, poses, strict=True):
        assert t.child_frame_id == 'load' and t.header.stamp == p.header.stamp
        tr = t.transform.translation
        assert (tr.x, tr.y, tr.z) == (p.pose.position.x, p.pose.position.y, p.pose.position.z)
