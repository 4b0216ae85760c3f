"""Real ROS 2 Jazzy tools against both transports: ``ros2 param``, ``ros2 node list``, ``/rosout``.

A simulator started without ROS (Cyclone DDS transport) must answer ``ros2 param list/get/set/
describe/dump`` exactly as the same node on rclpy does -- same values, same refusals in the same
words -- and a ``ros2 param dump`` of either must load back with ``--params-file`` on both.
These tests need the ``ros2`` command and rclpy (a sourced Jazzy environment, as ``.ci/run``
makes one from ``../shared/ros2``); elsewhere they skip.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

if shutil.which('ros2') is None:
    pytest.skip('the ros2 command is not on PATH: source a ROS 2 Jazzy environment (.ci/run does, from '
                '../shared/ros2)', allow_module_level=True)
pytest.importorskip('rclpy', reason='rclpy is not importable: source a ROS 2 Jazzy environment')
pytest.importorskip('cyclonedds', reason='the DDS transport needs the cyclonedds package')

pytestmark = [pytest.mark.rclpy, pytest.mark.dds, pytest.mark.slow]

#: ros2 param commands and the order they run in: reads, refusals of every kind, a change.
COMMANDS = [
    ('get', 'mass_kg'), ('get', 'geometry.alpha_deg'), ('get', 'frame_id'), ('get', 'publish_on_input'),
    ('get', 'geometry.anchors_m'), ('get', 'no_such_parameter'),
    ('describe', 'mass_kg'), ('describe', 'margin_warn'), ('describe', 'physics_rate_hz'),
    ('describe', 'input'), ('describe', 'geometry.anchors_m'),
    ('set', 'margin_warn', '1.5'),      # out of range
    ('set', 'margin_warn', '1'),        # an integer for a double
    ('set', 'margin_warn', 'high'),     # a string for a double
    ('set', 'mass_kg', '0.0'),          # read-only (and at the exclusive bound)
    ('set', 'no_such_parameter', '1'),  # undeclared
    ('set', 'margin_warn', '0.25'),     # accepted
    ('get', 'margin_warn'),
    ('describe', 'tilt_warn_deg'),      # a body load's tilt alert: live, [0, 180] deg
    ('set', 'tilt_warn_deg', '180.5'),  # out of range
    ('set', 'tilt_warn_deg', '4.5'),    # accepted
    ('get', 'tilt_warn_deg'),
]


def _env(domain_id: int) -> dict[str, str]:
    return dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get('PYTHONPATH', ''),
                ROS_DOMAIN_ID=str(domain_id), MULTISTRING_SIM_DDS_LOOPBACK='1',
                ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')


def _ros2(env: dict[str, str], *args: str, timeout_s: float = 60.0) -> str:
    r = subprocess.run(['ros2', *args, '--no-daemon'], env=env, capture_output=True, text=True, timeout=timeout_s)
    return (r.stdout + r.stderr).strip()


class _Simulator:
    def __init__(self, transport: str, domain_id: int, *ros_args: str) -> None:
        self.env = _env(domain_id)
        self.proc = subprocess.Popen(
            [sys.executable, '-m', 'multistring_sim.ros.simulator_node', '--transport', transport, '--ros-args',
             *ros_args], env=self.env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            start_new_session=True)

    def wait_listed(self, timeout_s: float = 60.0) -> None:
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            if self.proc.poll() is not None:
                raise AssertionError(f'the simulator exited ({self.proc.returncode}): {self.proc.communicate()[1]}')
            if '/simulator' in _ros2(self.env, 'node', 'list').split():
                return
            time.sleep(0.5)
        raise AssertionError('the simulator never appeared in ros2 node list')

    def param(self, *args: str) -> str:
        return _ros2(self.env, 'param', args[0], '/simulator', *args[1:])

    def stop(self) -> int:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
        try:
            return self.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            return self.proc.wait()


def _session(transport: str, domain_id: int, dump_path: Path) -> tuple[list[str], list[str]]:
    sim = _Simulator(transport, domain_id)
    try:
        sim.wait_listed()
        listed = sim.param('list').split()
        answers = [sim.param(*c) for c in COMMANDS]
        dump_path.write_text(sim.param('dump') + '\n')
    finally:
        assert sim.stop() == 0
    return listed, answers


@pytest.fixture(scope='module')
def sessions(tmp_path_factory):
    from tests.dds_domains import allocate_domain_id, release_domain_id
    out = {}
    tmp = tmp_path_factory.mktemp('ros2_param')
    for transport in ('rclpy', 'dds'):
        domain_id = allocate_domain_id()
        try:
            out[transport] = (*_session(transport, domain_id, tmp / f'{transport}.yaml'), tmp / f'{transport}.yaml')
        finally:
            release_domain_id(domain_id)
    return out


def test_dds_node_lists_the_parameters_rclpy_lists(sessions):
    rclpy_names, dds_names = sessions['rclpy'][0], sessions['dds'][0]
    # rclpy declares start_type_description_service itself; the DDS transport serves no type
    # description service and does not claim one
    assert [n for n in rclpy_names if n != 'start_type_description_service'] == dds_names
    assert 'mass_kg' in dds_names and 'use_sim_time' in dds_names


@pytest.mark.parametrize('k', range(len(COMMANDS)), ids=[' '.join(c) for c in COMMANDS])
def test_dds_node_answers_ros2_param_exactly_as_rclpy(sessions, k):
    assert sessions['dds'][1][k] == sessions['rclpy'][1][k]


def test_refusals_are_rclpys_words(sessions):
    answers = dict(zip((' '.join(c) for c in COMMANDS), sessions['dds'][1], strict=True))
    assert answers['set margin_warn 1.5'] == \
        'Setting parameter failed: Parameter margin_warn out of range Min: 0.0, Max: 1.0, value: 1.5'
    assert answers['set margin_warn 1'] == \
        "Setting parameter failed: Wrong parameter type, expected 'Type.DOUBLE' got 'Type.INTEGER'"
    assert answers['set mass_kg 0.0'] == 'Setting parameter failed: Trying to set a read-only parameter: mass_kg.'
    assert answers['set margin_warn 0.25'] == 'Set parameter successful'
    assert answers['get margin_warn'] == 'Double value is: 0.25'
    assert 'Min value: 5e-324' in answers['describe mass_kg']  # mass_kg > 0: the smallest double above 0
    assert 'allowed: a double in (0, inf)' in answers['describe mass_kg']
    assert answers['set tilt_warn_deg 180.5'] == \
        'Setting parameter failed: Parameter tilt_warn_deg out of range Min: 0.0, Max: 180.0, value: 180.5'
    assert answers['set tilt_warn_deg 4.5'] == 'Set parameter successful'
    assert answers['get tilt_warn_deg'] == 'Double value is: 4.5'
    describe = answers['describe tilt_warn_deg']
    assert 'Min value: 0.0' in describe and 'Max value: 180.0' in describe and 'a double in [0, 180]' in describe


@pytest.mark.parametrize('dumped_by', ['rclpy', 'dds'])
@pytest.mark.parametrize('transport', ['rclpy', 'dds'])
def test_a_ros2_param_dump_loads_back(sessions, dumped_by, transport, dds_domain_id):
    """The dump carries use_sim_time (and, from rclpy, start_type_description_service)."""
    dump = sessions[dumped_by][2]
    assert 'margin_warn: 0.25' in dump.read_text()
    sim = _Simulator(transport, dds_domain_id, '--params-file', str(dump))
    try:
        sim.wait_listed()
        assert sim.param('get', 'margin_warn') == 'Double value is: 0.25'
    finally:
        assert sim.stop() == 0


def test_dds_node_logs_to_rosout_and_leaves_the_graph_at_once(dds_domain_id):
    sim = _Simulator('dds', dds_domain_id)
    try:
        sim.wait_listed()
        # /rosout is TRANSIENT_LOCAL (lifespan 10 s): a late subscriber still gets the start-up line
        echoed = _ros2(sim.env, 'topic', 'echo', '/rosout', '--once', '--qos-durability', 'transient_local',
                       '--qos-reliability', 'reliable', '--qos-depth', '1000', timeout_s=60)
        assert "name: simulator" in echoed and 'msg: ' in echoed and 'level: 20' in echoed
        assert '/simulator/list_parameters' in _ros2(sim.env, 'service', 'list')
    finally:
        assert sim.stop() == 0
    time.sleep(1.0)
    assert '/simulator' not in _ros2(sim.env, 'node', 'list').split()
