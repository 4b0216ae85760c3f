"""``multistring-sim analyze`` of a rigging network (the hook's track from ``/tf``) and of a body load
(its attitude from ``mass/pose``).

The network: the hook of tests/test_ros_network_node.py lowered by its scenario profile (from 2 m, a
speed step to 0.2 m/s at 0.5 s reached at 2 m/s^2), support fixed: every string stays taut, so the
hook hangs at the paid-out length below the anchor -- 2 m until 0.5 s and 2 + 0.01 + 0.2 (t - 0.6)
after 0.6 s (the drive's ramp), straight down.  The body: a hand-written bag whose ``mass/pose``
yaws to 20 deg, then rolls to -5 deg about the new x; roll, pitch, yaw read back as REP-103 angles.
"""

from __future__ import annotations

import math

import pytest

from multistring_sim.cli import analyze_cmd
from multistring_sim.cli.main import main
from multistring_sim.logs.bag_writer import BagWriter
from multistring_sim.logs.sim_bag import build
from tests.test_ros_network_node import NETWORK

PNG = b'\x89PNG\r\n\x1a\n'


def test_the_hooks_track_from_tf_is_analysed_and_plotted(tmp_path):
    scenario = tmp_path / 'hook.yaml'
    scenario.write_text(NETWORK + 'support: {profile: fixed}\ngravity_mps2: 9.81\n')
    bag = tmp_path / 'bag'
    assert main(['simulate', str(scenario), '--duration', '1.0', '--out', str(bag)]) == 0
    fig = analyze_cmd.analyze_bag(bag, tmp_path / 'report')
    hook = fig['points']['hook']
    assert hook['max_z_m'] == pytest.approx(-2.0, abs=1e-9)
    assert hook['min_z_m'] == pytest.approx(-(2.0 + 0.01 + 0.2 * 0.4), abs=1e-9)
    assert hook['max_horizontal_excursion_m'] == pytest.approx(0.0, abs=1e-9)
    assert set(fig['points']) == {'hook'}  # the load is the load frame, not a point
    assert fig['attitude'] is None  # a point load: no attitude plot
    assert (tmp_path / 'report' / 'points.png').read_bytes()[:8] == PNG
    assert not (tmp_path / 'report' / 'attitude.png').exists()
    assert any(line.startswith('  point hook: z -2.0900 to -2.0000 m') for line in fig['summary'])


def _header(t_ns, frame='support'):
    return build('std_msgs/msg/Header', stamp=build('builtin_interfaces/msg/Time', sec=t_ns // 1_000_000_000,
                                                    nanosec=t_ns % 1_000_000_000), frame_id=frame)


def _q_mul(p, q):
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return (pw * qw - px * qx - py * qy - pz * qz, pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx, pw * qz + px * qy - py * qx + pz * qw)


def _about(axis, deg):
    h = math.radians(deg) / 2
    v = [0.0, 0.0, 0.0]
    v['xyz'.index(axis)] = math.sin(h)
    return (math.cos(h), *v)


def test_a_body_loads_attitude_is_read_back_as_roll_pitch_yaw_and_plotted(tmp_path):
    # R = Rz(yaw) Rx(roll): yaw 20 deg, then roll -5 deg about the body's x (REP-103 fixed-axis order)
    rows = []
    for k in range(101):
        yaw = 20.0 * min(1.0, k / 50)
        roll = -5.0 * max(0.0, (k - 50) / 50)
        rows.append((k / 100, _q_mul(_about('z', yaw), _about('x', roll))))
    bag = tmp_path / 'body'
    with BagWriter(bag) as w:
        for t_s, (qw, qx, qy, qz) in rows:
            t_ns = round(t_s * 1e9)
            w.write('/strings/state', build('sensor_msgs/msg/JointState', header=_header(t_ns), name=['s1'],
                                            position=[1.0], velocity=[0.0], effort=[981.0]), t_ns)
            pose = build('geometry_msgs/msg/Pose', position=build('geometry_msgs/msg/Point', x=0.0, y=0.0, z=-1.0),
                         orientation=build('geometry_msgs/msg/Quaternion', x=qx, y=qy, z=qz, w=qw))
            w.write('/mass/pose', build('geometry_msgs/msg/PoseStamped', header=_header(t_ns), pose=pose), t_ns)
    fig = analyze_cmd.analyze_bag(bag, tmp_path / 'report')
    at = fig['attitude']
    assert at['max_abs_yaw_deg'] == pytest.approx(20.0, abs=1e-9)
    assert at['max_abs_roll_deg'] == pytest.approx(5.0, abs=1e-9) and at['max_abs_roll_t_s'] == pytest.approx(1.0)
    assert at['max_abs_pitch_deg'] == pytest.approx(0.0, abs=1e-9)
    assert at['max_tilt_from_rest_deg'] is None  # no monitor tilt in this bag (JSON: NaN -> null)
    assert (tmp_path / 'report' / 'attitude.png').read_bytes()[:8] == PNG
    assert fig['points'] == {}


def test_a_simulated_body_bag_is_analysed_with_the_bodys_rest_tensions_and_its_attitude(tmp_path):
    """The davit boat (config/davit_rescue_boat_body.yaml) as a rigid body on a fixed support, simulated
    offline: analyze's static tensions are the body's rest tensions on its hook rig (statics.body_rest, not
    the hook's weight alone), the tensions stay at them (amplification 1), the attitude is the rest's."""
    from pathlib import Path

    import yaml

    from multistring_sim.app.scenario import load_scenario
    from multistring_sim.physics.statics import body_rest
    boat = Path(__file__).resolve().parents[1] / 'config' / 'davit_rescue_boat_body.yaml'
    raw = yaml.safe_load(boat.read_text())
    raw['support'] = {'profile': 'fixed'}
    scenario = tmp_path / 'boat_fixed.yaml'
    scenario.write_text(yaml.safe_dump(raw))
    bag = tmp_path / 'bag'
    assert main(['simulate', str(scenario), '--duration', '1.0', '--out', str(bag)]) == 0
    fig = analyze_cmd.analyze_bag(bag, tmp_path / 'report')
    rest = body_rest(load_scenario(str(scenario)).scenario)
    assert rest.tensions_n['fall'] == pytest.approx((1500.0 + 35.0) * 9.81, rel=1e-9)
    by_name = fig['strings']
    assert set(by_name) == {'fall', 'bow_stbd', 'stern_stbd', 'stern_port', 'bow_port'}
    for name, st in by_name.items():
        assert st['static_n'] == pytest.approx(rest.tensions_n[name], rel=1e-12)
        assert st['amplification'] == pytest.approx(1.0, abs=1e-6)
    assert by_name['stern_port']['static_n'] > by_name['bow_port']['static_n'] > 0.0  # the aft slings carry more
    assert fig['attitude'] is not None and (tmp_path / 'report' / 'attitude.png').read_bytes()[:8] == PNG
