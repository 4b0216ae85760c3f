"""SimulatorProcess's ``outputs``: the harness reads only the output topics asked for (a latency
measurement reads ``mass/pose`` as a client after the pose does); the lock step keeps every topic it
waits for; a topic outside the contract is refused naming it."""

from __future__ import annotations

import time

import pytest

from multistring_sim.errors import ConfigError
from multistring_sim.testing import LOCK_STEP_TOPICS, OUTPUT_TOPICS, SimulatorProcess

V30 = {'geometry.alpha_deg': 30.0, 'mass_kg': 2.0, 'input_timeout_s': 5.0}


@pytest.mark.parametrize('outputs', [('mass/pose', 'mass/wrench'), (), ('mass/pose', 'mass/pose')])
def test_outputs_outside_the_contract_empty_or_repeated_are_refused(outputs):
    with pytest.raises(ConfigError) as e:
        SimulatorProcess(V30, use_sim_time=False, outputs=outputs, domain_id=199)
    assert 'outputs' in str(e.value) and 'mass/twist' in str(e.value)


def test_the_lock_step_keeps_the_topics_it_waits_for():
    with pytest.raises(ConfigError) as e:
        SimulatorProcess(V30, use_sim_time=True, outputs=('mass/pose',), domain_id=199)
    assert 'use_sim_time' in str(e.value) and all(t in str(e.value) for t in LOCK_STEP_TOPICS)
    sim = SimulatorProcess(V30, use_sim_time=True, outputs=LOCK_STEP_TOPICS, domain_id=199)
    assert sim.output_topics == LOCK_STEP_TOPICS
    assert SimulatorProcess(V30, domain_id=199).output_topics == OUTPUT_TOPICS


@pytest.mark.dds
@pytest.mark.slow
def test_a_pose_only_harness_reads_the_pose_and_nothing_else():
    """Free-running (no sim time), the node's default best-effort input: poses arrive; the harness
    has one reader (so the node's writers of the other topics match nobody of it)."""
    sim = SimulatorProcess({**V30, 'input_reliability': 'best_effort'}, use_sim_time=False,
                           outputs=('mass/pose',))
    sim.start()
    try:
        assert [s.topic for s in sim._subs] == ['/mass/pose']
        t0 = time.time()
        for k in range(60):
            sim.publish_accel(t0 + 0.01 * k, (0.5, 0.0, 0.0))
            sim.spin(0.01)
        sim.wait_for(lambda: sum(tk.pose is not None for tk in list(sim.ticks.values())) >= 10, 'ten poses', 20.0)
        ticks = list(sim.ticks.values())
        assert all(tk.twist is None and tk.state is None and tk.diagnostics is None and tk.margin is None
                   for tk in ticks)
        assert '-p input_reliability:=best_effort' in ' '.join(sim.command())
        assert 'input_reliability:=reliable' not in ' '.join(sim.command())
    finally:
        assert sim.stop() == 0
