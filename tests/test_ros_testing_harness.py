"""multistring_sim.testing: the fixture and context manager users drive the simulator with."""

import fcntl
import math
import subprocess
import sys
from types import SimpleNamespace

import pytest

from multistring_sim.errors import ConfigError
from multistring_sim.ros.simulator_node import SimulatorNode
from multistring_sim.ros.transport_dds import DdsNode
from multistring_sim.testing import (  # noqa: F401 - fixtures used by name
    DOMAIN_LOCK_DIR,
    FIRST_DOMAIN_ID,
    LAST_DOMAIN_ID,
    SimulatorProcess,
    SimulatorTimeoutError,
    release_domain_id,
    running_simulator,
    simulator,
    simulator_domain_id,
    simulator_params,
)
from multistring_sim.testing import allocate_domain_id as harness_allocate_domain_id
from tests.dds_domains import allocate_domain_id

pytestmark = pytest.mark.dds


@pytest.fixture
def simulator_params():  # noqa: F811 - overrides the harness default, as users do
    return {'geometry.preset': 'four_string', 'geometry.height_m': 2.0, 'geometry.length_front_m': 2.0,
            'geometry.length_side_m': 1.0, 'mass_kg': 1.0}


@pytest.fixture
def simulator_domain_id():  # noqa: F811
    return allocate_domain_id()


def test_fixture_runs_the_simulator_with_the_overridden_parameters(simulator):  # noqa: F811
    ticks = simulator.run_accel(lambda t: (0.0, 0.0, 0.0), until_s=0.05)
    # four strings at rest: 4 T H / l = m g, so T = m g l / (4 H), l = sqrt(H^2 + (Lf/2)^2 + (Ls/2)^2)
    # (eq. 3.7-3.9 at zero support acceleration)
    length = math.sqrt(2.0 ** 2 + 1.0 ** 2 + 0.5 ** 2)
    expected = 1.0 * 9.81 * length / (4.0 * 2.0)
    assert sorted(ticks[-1].tensions_n) == ['s1', 's2', 's3', 's4']
    for t in ticks[-1].tensions_n.values():
        assert t == pytest.approx(expected, rel=1e-9)


def test_a_simulator_that_cannot_start_raises_with_its_message():
    with pytest.raises(SimulatorTimeoutError) as err, running_simulator({'mass_kg': 0.0},
                                                                        domain_id=allocate_domain_id()):
        pass
    assert 'mass_kg = 0.0' in str(err.value)


def test_run_time_parameter_changes_are_validated_and_scenario_keys_are_read_only():
    node = DdsNode('simulator', domain_id=allocate_domain_id(), loopback=True)
    try:
        app = SimulatorNode(node)
        with pytest.raises(ConfigError) as err:
            node.set_parameters({'margin_warn': 2.0})
        assert err.value.key == 'margin_warn' and '[0, 1]' in err.value.allowed
        with pytest.raises(ConfigError) as err:
            node.set_parameters({'mass_kg': 3.0})
        assert 'read-only' in err.value.allowed
        node.set_parameters({'margin_warn': 0.2})
        assert app.config.margin_warn == 0.2
        assert node.get_parameter('margin_warn') == 0.2
    finally:
        node.destroy()


def test_domain_ids_held_by_another_process_are_never_handed_out():
    code = ('import sys; from multistring_sim.testing import allocate_domain_id; '
            'print(allocate_domain_id(), flush=True); sys.stdin.read()')
    other = subprocess.Popen([sys.executable, '-c', code], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    mine: list[int] = []
    try:
        held = int(other.stdout.readline())
        mine = [harness_allocate_domain_id() for _ in range(5)]
        assert held not in mine and len(set(mine)) == 5
        assert all(FIRST_DOMAIN_ID <= d <= LAST_DOMAIN_ID for d in [held, *mine])
    finally:
        other.stdin.close()
        other.wait(timeout=10)
        for d in mine:
            release_domain_id(d)


def _held_elsewhere(domain_id: int) -> bool:
    """True when the id's lock file is locked through another open file (flock is per open file)."""
    with (DOMAIN_LOCK_DIR / f'{domain_id}.lock').open('wb') as f:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            return True
        fcntl.flock(f, fcntl.LOCK_UN)
        return False


def test_a_simulator_process_without_a_domain_id_takes_a_free_one_and_gives_it_back():
    sim = SimulatorProcess()
    d = sim.domain_id
    assert FIRST_DOMAIN_ID <= d <= LAST_DOMAIN_ID
    assert _held_elsewhere(d)
    sim.stop()
    assert not _held_elsewhere(d)


def _pose(t_ns: int):
    return SimpleNamespace(header=SimpleNamespace(stamp=SimpleNamespace(sec=t_ns // 10**9, nanosec=t_ns % 10**9)))


def _margin(value: float):
    return SimpleNamespace(data=value)


def test_each_margin_joins_its_own_tick_whichever_topic_arrives_first():
    """stability/margin has no header and arrives on its own reader: the k-th margin is the k-th pose's."""
    sim = SimulatorProcess(domain_id=0)  # not started: only its receive callbacks are used
    sim._on_pose(_pose(10_000_000))
    sim._on_margin(_margin(1.0))          # pose first
    sim._on_margin(_margin(0.5))          # margin first ...
    sim._on_margin(_margin(0.25))
    sim._on_pose(_pose(20_000_000))       # ... then its pose
    sim._on_pose(_pose(30_000_000))
    sim._on_pose(_pose(40_000_000))       # its margin not yet in
    assert [(tk.t_ns, tk.margin) for tk in sim.outputs()] == [
        (10_000_000, 1.0), (20_000_000, 0.5), (30_000_000, 0.25), (40_000_000, None)]
    sim._on_margin(_margin(-0.1))
    assert sim.outputs()[-1].margin == -0.1
