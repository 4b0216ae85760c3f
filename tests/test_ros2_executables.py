"""The three node executables behave alike: --help, unknown parameters, a clean stop.

Real processes; the transport is ``MULTISTRING_SIM_TRANSPORT`` (dds by default; ``.ci/run`` runs
this file again with ``rclpy`` inside a sourced ROS 2 Jazzy environment).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from multistring_sim.ros.args import TRANSPORT_ENV
from multistring_sim.testing import stop_process

REPO = Path(__file__).resolve().parents[1]
TRANSPORT = os.environ.get(TRANSPORT_ENV, 'dds') or 'dds'
NODES = {'simulator': 'multistring_sim.ros.simulator_node', 'recorder': 'multistring_sim.ros.recorder_node',
         'motion_player': 'multistring_sim.ros.motion_player_node'}
RAMP = str(REPO / 'config' / 'thesis_four_string_ramp.yaml')

if TRANSPORT == 'rclpy':
    pytest.importorskip('rclpy', reason='MULTISTRING_SIM_TRANSPORT=rclpy needs a sourced ROS 2 Jazzy environment')
else:
    pytest.importorskip('cyclonedds', reason='the DDS transport needs the cyclonedds package')

pytestmark = pytest.mark.dds


def _env(domain_id: int | str) -> dict[str, str]:
    return dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get('PYTHONPATH', ''),
                ROS_DOMAIN_ID=str(domain_id), MULTISTRING_SIM_DDS_LOOPBACK='1',
                ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', PYTHONFAULTHANDLER='1')  # stop_process's stacks


def _cmd(node: str, *ros_args: str, transport: str = TRANSPORT) -> list[str]:
    return [sys.executable, '-m', NODES[node], '--transport', transport, '--ros-args', *ros_args]


@pytest.mark.parametrize('node', sorted(NODES))
@pytest.mark.parametrize('flag', ['--help', '-h'])
def test_every_executable_prints_its_parameters_and_exits_0_without_the_network(node, flag, tmp_path):
    # An invalid ROS_DOMAIN_ID stops any node that would open a participant; the empty working
    # directory shows that the recorder created no bag.
    r = subprocess.run([sys.executable, '-m', NODES[node], flag], cwd=tmp_path, env=_env('999'),
                       capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(f'usage: {node} ') and 'use_sim_time' in r.stdout
    expected = {'simulator': ['mass_kg', 'publish_rate_hz'], 'recorder': ['bag_path', 'qos_depth'],
                'motion_player': ['bag_path', 'wait_timeout_s']}[node]
    for name in expected:
        assert f'  {name} = ' in r.stdout
    assert list(tmp_path.iterdir()) == []


def test_help_shows_ranges_and_read_only_flags():
    r = subprocess.run([sys.executable, '-m', NODES['motion_player'], '--help'], env=_env('999'),
                       capture_output=True, text=True, timeout=180)
    assert "  rate = 1.0; a double in [0.001, 1000] [read-only after start]\n      Play speed" in r.stdout
    assert '  duration_s = 10.0; a double in (0, 1e+07]' in r.stdout


@pytest.mark.parametrize('node,params', [
    ('simulator', []),
    ('recorder', ['-p', 'bag_path:={tmp}/bag']),
    ('motion_player', ['-p', f'scenario_file:={RAMP}', '-p', 'wait_for_subscribers:=0']),
])
def test_unknown_parameter_is_refused_by_every_node_alike(node, params, tmp_path, dds_domain_id):
    args = [a.replace('{tmp}', str(tmp_path)) for a in params] + ['-p', 'no_such_parameter:=1.5']
    r = subprocess.run(_cmd(node, *args), env=_env(dds_domain_id), capture_output=True, text=True, timeout=90)
    assert r.returncode == 2, r.stderr
    assert 'no_such_parameter = 1.5' in r.stderr and 'Traceback' not in r.stderr
    assert not (tmp_path / 'bag').exists()  # the recorder refused before creating its bag


def test_motion_player_without_subscribers_exits_1_naming_the_wait(dds_domain_id):
    r = subprocess.run(_cmd('motion_player', '-p', f'scenario_file:={RAMP}', '-p', 'duration_s:=0.1',
                            '-p', 'wait_timeout_s:=0.5'),
                       env=_env(dds_domain_id), capture_output=True, text=True, timeout=90)
    assert r.returncode == 1, r.stderr
    assert '0 of 1 subscriber(s) on /support/accel within wait_timeout_s = 0.5 s' in r.stderr


def _wait_for(proc: subprocess.Popen, text: str, timeout_s: float = 60.0) -> str:
    """Read stderr lines until one contains ``text``; what was read."""
    seen = []
    end = time.monotonic() + timeout_s
    assert proc.stderr is not None
    while time.monotonic() < end:
        line = proc.stderr.readline()
        if not line:
            break
        seen.append(line)
        if text in line:
            return ''.join(seen)
    raise AssertionError(f'{text!r} not logged; stderr: {"".join(seen)}')


def _finish(proc: subprocess.Popen, head: str) -> str:
    """``head`` and the rest of the stopping process's stderr; a process that does not exit within 30 s
    fails the test with every thread's stack (``stop_process``), not only the fact that it hung."""
    _, rest, hung = stop_process(proc, None)
    assert not hung, f'no exit within 30 s of the stop; its stderr, stacks last:\n{head}{rest}'
    return head + rest


def test_recorder_stops_cleanly_on_two_sigints_and_logs_its_summary_once(tmp_path, dds_domain_id):
    """launch delivers SIGINT twice ~50 ms apart: still exit 0, the bag complete, one summary."""
    proc = subprocess.Popen(_cmd('recorder', '-p', f'bag_path:={tmp_path / "bag"}'), env=_env(dds_domain_id),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    head = _wait_for(proc, 'recording 18 topics')  # the contract, 2 wrenches, 3 winch, 3 water topics, /tf, /tf_static
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    err = _finish(proc, head)
    assert proc.returncode == 0, err
    assert err.count('recorded 0 messages into') == 1, err
    assert 'Failed to publish log message' not in err
    assert (tmp_path / 'bag' / 'metadata.yaml').exists()


def test_simulator_exits_0_on_two_sigints(dds_domain_id):
    proc = subprocess.Popen(_cmd('simulator'), env=_env(dds_domain_id), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    head = _wait_for(proc, 'simulator: ')
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    err = _finish(proc, head)
    assert proc.returncode == 0, err


@pytest.mark.skipif(__import__('importlib').util.find_spec('rclpy') is not None, reason='rclpy imports here')
def test_rclpy_transport_without_ros_is_one_clear_error():
    r = subprocess.run(_cmd('simulator', transport='rclpy'), env=_env('0'), capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 2 and 'Traceback' not in r.stderr
    assert "--transport = 'rclpy' is invalid" in r.stderr and 'sourc' in r.stderr  # names the fix
