"""``multistring-sim replay``: a bag's support motion re-simulated with another suspension."""

from __future__ import annotations

import hashlib
import json
import math

import pytest
from mcap.writer import Writer

from multistring_sim.app.support_playback import support_from_bag
from multistring_sim.cli.analyze_cmd import analyze_bag
from multistring_sim.cli.main import main
from multistring_sim.errors import BagError
from multistring_sim.logs.bag_writer import BagWriter
from multistring_sim.logs.sim_bag import build

G = 9.81
RAMP = 'config/thesis_four_string_ramp.yaml'
FREE = 'config/thesis_two_string_free.yaml'


def _digest(path):
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(path.iterdir())}


@pytest.fixture(scope='module')
def free10(tmp_path_factory):
    out = tmp_path_factory.mktemp('free') / 'alpha10'
    assert main(['simulate', FREE, '--duration', '5', '--out', str(out)]) == 0
    return out


@pytest.fixture(scope='module')
def ramp(tmp_path_factory):
    out = tmp_path_factory.mktemp('ramp') / 'ramp'
    assert main(['simulate', RAMP, '--duration', '1', '--out', str(out)]) == 0
    return out


def test_replay_at_alpha_30_shows_the_larger_energy_loss_per_switch(free10, tmp_path, capsys):
    capsys.readouterr()
    assert main(['replay', str(free10), '--config', FREE, '--set', 'geometry.alpha_deg=30',
                 '--out', str(tmp_path / 'alpha30'), '--json']) == 0
    r = json.loads(capsys.readouterr().out)
    # a plastic switch keeps cos 2 alpha of the speed: loses 1 - cos^2(2 alpha) of the energy
    assert r['recorded']['mean_energy_loss_per_switch'] == pytest.approx(1 - math.cos(math.radians(20)) ** 2, abs=1e-9)
    assert r['replayed']['mean_energy_loss_per_switch'] == pytest.approx(1 - math.cos(math.radians(60)) ** 2, abs=1e-9)
    assert r['replayed']['mean_energy_loss_per_switch'] > r['recorded']['mean_energy_loss_per_switch']
    assert r['support_topic'] == '/support/accel' and r['support_samples'] == 501


def test_replay_prints_the_comparison_table(free10, tmp_path, capsys):
    capsys.readouterr()
    assert main(['replay', str(free10), '--config', FREE, '--set', 'geometry.alpha_deg=30',
                 '--out', str(tmp_path / 'a30')]) == 0
    out = capsys.readouterr().out
    for label in ('peak tension s1', 'below 10 % static s2', 'energy loss per switch', 'free-flight jumps',
                  'minimum margin'):
        assert label in out


@pytest.mark.parametrize('source', ['accel', 'imu'])
def test_replaying_the_ramp_with_its_own_suspension_reproduces_the_slack_time(ramp, tmp_path, source):
    # the ramp is linear in t, so the recorded samples interpolate it exactly: the slack of s3 at
    # g / 16 (eq. 3.9) comes back to round-off
    out = tmp_path / f'again_{source}'
    assert main(['replay', str(ramp), '--config', RAMP, '--out', str(out), '--input', source]) == 0
    fig = analyze_bag(out, None)
    assert fig['strings']['s3']['slack_events_t_s'] == [pytest.approx(G / 16.0, abs=1e-9)]


def test_support_from_bag_reads_the_node_conversion(ramp):
    pb = support_from_bag(ramp, source='imu', gravity_mps2=G)
    s = pb.support.state(0.5)
    assert s.linear_accel_mps2 == pytest.approx((1.0, -2.0, 0.0), abs=1e-12)
    assert s.gravity_mps2 == pytest.approx((0.0, 0.0, -G), abs=1e-15)


def test_out_equal_to_the_input_is_refused_and_the_input_kept(free10, capsys):
    before = _digest(free10)
    assert main(['replay', str(free10), '--config', FREE, '--out', str(free10)]) == 2
    assert 'never written' in capsys.readouterr().err
    assert _digest(free10) == before


def test_corrupt_file_names_the_file(free10, tmp_path, capsys):
    bad = tmp_path / 'corrupt'
    bad.mkdir()
    (bad / 'metadata.yaml').write_bytes((free10 / 'metadata.yaml').read_bytes())
    data = bytearray((free10 / 'alpha10_0.mcap').read_bytes())
    data[200:400] = b'\xff' * 200
    (bad / 'alpha10_0.mcap').write_bytes(bytes(data))
    assert main(['replay', str(bad), '--config', FREE, '--out', str(tmp_path / 'x')]) == 2
    err = capsys.readouterr().err
    assert 'alpha10_0.mcap' in err
    assert not (tmp_path / 'x').exists()


def test_truncated_file_names_the_file(free10, tmp_path, capsys):
    bad = tmp_path / 'cut'
    bad.mkdir()
    (bad / 'metadata.yaml').write_bytes((free10 / 'metadata.yaml').read_bytes())
    data = (free10 / 'alpha10_0.mcap').read_bytes()
    (bad / 'alpha10_0.mcap').write_bytes(data[: len(data) // 2])
    assert main(['replay', str(bad), '--config', FREE, '--out', str(tmp_path / 'x')]) == 2
    err = capsys.readouterr().err
    assert 'alpha10_0.mcap' in err and 'truncated' in err
    assert not (tmp_path / 'x').exists()


def test_unknown_type_names_the_file_and_the_type(tmp_path, capsys):
    path = tmp_path / 'unknown.mcap'
    with path.open('wb') as f:
        w = Writer(f)
        w.start(profile='ros2', library='test')
        sid = w.register_schema('acme_msgs/msg/Winch', '', b'')
        cid = w.register_channel('/support/accel', 'cdr', sid)
        w.add_message(cid, log_time=1, data=b'\x00\x01\x00\x00', publish_time=1)
        w.finish()
    assert main(['replay', str(path), '--config', FREE, '--out', str(tmp_path / 'x')]) == 2
    err = capsys.readouterr().err
    assert 'unknown.mcap' in err and 'acme_msgs/msg/Winch' in err


def test_bag_without_support_motion_names_the_file(tmp_path, capsys):
    path = tmp_path / 'nosupport'
    with BagWriter(path) as w:
        w.write('/mass/pose', build('geometry_msgs/msg/PoseStamped'), 1)
    assert main(['replay', str(path), '--config', FREE, '--out', str(tmp_path / 'x')]) == 2
    err = capsys.readouterr().err
    assert 'nosupport' in err and 'no support motion' in err
    with pytest.raises(BagError, match='support/imu'):
        support_from_bag(path, source='imu')
