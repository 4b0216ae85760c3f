"""The simulator compiles its physics at start-up, before it is on the graph (issue 11.3), and says so:
an INFO line with the time, and the compiled status and warm-up time on /diagnostics while it waits
for its first input."""

from __future__ import annotations

from pathlib import Path

import pytest

from multistring_sim.physics import jit
from multistring_sim.ros.memory_transport import MemoryBus, MemoryNode
from multistring_sim.ros.simulator_node import SimulatorNode
from multistring_sim.testing import allocate_domain_id, running_simulator
from tests.node_helpers import EVERY_TICK, PERIOD_NS, V30


def _values(diag):
    return {kv.key: kv.value for kv in diag.status[0].values}


def test_warm_up_runs_before_parameters_publishers_and_subscriptions_and_is_reported_while_waiting(monkeypatch):
    events: list[str] = []
    monkeypatch.setattr(jit, '_warm_ups', [('probe', lambda: events.append('warm_up'))])
    bus = MemoryBus()
    node = MemoryNode('simulator', parameter_overrides={'use_sim_time': True, 'diagnostics_rate_hz': EVERY_TICK,
                                                        **V30}, bus=bus)
    create_publisher, create_subscription = node.create_publisher, node.create_subscription
    declare_parameter = node.declare_parameter

    def declare(name, *a, **k):
        events.append(f'parameter {name}')
        return declare_parameter(name, *a, **k)

    def publisher(type_name, topic, *a, **k):
        events.append(f'publisher {topic}')
        return create_publisher(type_name, topic, *a, **k)

    def subscription(type_name, topic, *a, **k):
        events.append(f'subscription {topic}')
        return create_subscription(type_name, topic, *a, **k)
    monkeypatch.setattr(node, 'create_publisher', publisher)
    monkeypatch.setattr(node, 'create_subscription', subscription)
    monkeypatch.setattr(node, 'declare_parameter', declare)
    SimulatorNode(node)

    assert events[0] == 'warm_up' and events.count('warm_up') == 1
    assert {'parameter mass_kg', 'publisher mass/pose', 'subscription support/accel'} <= set(events)
    lines = [(level, text) for level, text in node.log_lines if 'warm-up' in text]
    assert len(lines) == 1 and lines[0][0].upper() == 'INFO'
    assert lines[0][1].startswith(f'physics: compiled {jit.ENABLED} ') and 'probe 0.0' in lines[0][1]

    node.advance_clock_to(PERIOD_NS)  # a tick before any input: "waiting"
    A = node.msg_type('geometry_msgs/msg/AccelStamped')
    for k in range(2, 5):
        m = A()
        m.header.frame_id = 'support'
        m.header.stamp = node.time_msg(k * PERIOD_NS)
        node.deliver('support/accel', m)
        node.spin_once()
        node.advance_clock_to(k * PERIOD_NS)
    waiting, *running = bus.messages('/diagnostics')
    v = _values(waiting)
    assert v['mode'] == 'waiting'
    status = jit.status()
    assert {k: v[f'physics_{k}'] for k in status} == {k: str(s) for k, s in status.items()}
    assert float(v['physics_warm_up_s']) == pytest.approx(float(v['physics_warm_up_s.probe']), abs=1e-6)
    assert 0.0 <= float(v['physics_warm_up_s']) < 60.0
    assert len(running) == 3 and all('sim_time_s' in _values(d) for d in running)
    assert not any(k.startswith(('physics_warm_up', 'physics_compiled')) for d in running for k in _values(d)), \
        'never on the outputs of the simulation (they depend on the inputs only)'


def test_the_simulator_process_reports_its_compiled_physics_while_waiting_for_input():
    """On the transport under test (MULTISTRING_SIM_TRANSPORT: dds, or rclpy in CI)."""
    with running_simulator(V30, domain_id=allocate_domain_id()) as sim:
        sim.run(None, until_s=0.02)  # /clock without input: waiting
        sim.publish_accel(0.03)  # the lock step goes on one sample ahead of /clock
        sim.run_accel(lambda t: (0.0, 0.0, 0.0), until_s=0.07, from_s=0.02)
        rc = sim.stop()
        ticks = [tk for tk in sim.outputs() if tk.diagnostics is not None]
    assert rc == 0 and len(ticks) >= 5
    waiting = [tk for tk in ticks if tk.values['mode'] == 'waiting']
    assert len(waiting) >= 2
    for tk in waiting:
        assert tk.values['physics_compiled'] == str(jit.ENABLED)  # the same interpreter and environment
        assert tk.values['physics_cache'] == jit.status()['cache']
        assert float(tk.values['physics_warm_up_s']) >= 0.0
    assert all('physics_warm_up_s' not in tk.values for tk in ticks if tk.values['mode'] != 'waiting')


@pytest.mark.parametrize('network', [True, False])
def test_a_scenario_on_the_network_core_has_its_modules_warmed_after_the_parameters_before_any_publisher(
        monkeypatch, network):
    """The network's core is imported when the first input makes the simulation: uncached, its compile would
    hold that input for about a minute (76 s on a new machine), so the node warms it at start when its
    parameters say the scenario needs it (a davit's hook network) -- once, after the parameters, before it is
    on the graph -- and reports it with the rest; a point load's scenario does not pay for it."""
    import multistring_sim.ros.simulator_node as sn
    from multistring_sim.app import offline
    events: list[str] = []
    monkeypatch.setattr(jit, '_warm_ups', [('probe', lambda: events.append('warm_up probe'))])

    def load_network():
        jit.on_warm_up('network', lambda: events.append('warm_up network'))
    monkeypatch.setattr(sn, 'load_network', load_network)
    davit = Path(__file__).resolve().parents[1] / 'config' / 'davit_rescue_boat_lowering.yaml'
    params = {'scenario_file': str(davit)} if network else V30
    node = MemoryNode('simulator', parameter_overrides={'use_sim_time': True, 'diagnostics_rate_hz': EVERY_TICK,
                                                        **params}, bus=MemoryBus())
    create_publisher, declare_parameter = node.create_publisher, node.declare_parameter
    monkeypatch.setattr(node, 'declare_parameter',
                        lambda name, *a, **k: (events.append('parameter'), declare_parameter(name, *a, **k))[1])
    monkeypatch.setattr(node, 'create_publisher',
                        lambda *a, **k: (events.append('publisher'), create_publisher(*a, **k))[1])
    app = SimulatorNode(node)
    assert offline.network_needed(app.config.scenario, app.config.water) is network
    compact = [e for i, e in enumerate(events) if i == 0 or e != events[i - 1]]
    if network:
        assert compact == ['warm_up probe', 'parameter', 'warm_up network', 'publisher']
        assert list(app._warm_up_s) == ['probe', 'network']
    else:
        assert compact == ['warm_up probe', 'parameter', 'publisher'] and list(app._warm_up_s) == ['probe']
    lines = [text for _, text in node.log_lines if 'warm-up' in text]
    assert len(lines) == 1 + network and ('network 0.0' in lines[-1]) is network


def test_load_network_registers_the_network_cores_warm_ups():
    from multistring_sim.app.offline import load_network
    load_network()
    assert {'network', 'hydro'} <= {name for name, _ in jit._warm_ups}
