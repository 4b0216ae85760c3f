"""A closed loop on topics: the simulator, the active-heave-compensation example controller
(examples/ahc_controller.py) and the recorder, each its own process, on one private domain.

The harness (multistring_sim.testing) drives the support motion -- a regular heave z = A r(t) sin(w t),
A 1 m, period 6 s, r a half-cosine ramp over the first period (the support starts from rest) -- and
``/clock`` in lock step; the controller reads the same ``support/accel`` samples and commands the
winch at 50 Hz on ``winch/command``; the recorder writes everything into a bag.  The load hangs from
one rigid 5 m fall from the support origin wound on winch w1.  From the bag alone: the support's
heave (the recorded accelerations integrated exactly: the simulator interpolates them linearly) plus
the load's height in the support frame (``mass/pose``) is the load's height over the sea.  Its
amplitude over the last two periods, with the controller, is at most 20 % of the same run's without
it (the load then rides the heave in full: amplitude A); the winch's paid-out length on
``winch/state`` follows the heave.  Runs on DDS, and on rclpy with MULTISTRING_SIM_TRANSPORT=rclpy.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from multistring_sim.logs.bag_reader import read_bag
from multistring_sim.ros.node_api import stamp_ns
from multistring_sim.testing import SimulatorProcess, stop_process
from tests.dds_domains import allocate_domain_id

pytestmark = [pytest.mark.dds, pytest.mark.slow]
REPO = Path(__file__).resolve().parents[1]
TRANSPORT = os.environ.get('MULTISTRING_SIM_TRANSPORT') or 'dds'
A_M, PERIOD_S, RAMP_S, END_S, WINDOW_S = 1.0, 6.0, 6.0, 24.0, 12.0
L0_M = 5.0
SCENARIO = f"""\
name: ahc_closed_loop
geometry:
  preset: custom
  strings: [{{name: fall, anchor_m: [0.0, 0.0, 0.0], winch: w1}}]
winches: [{{name: w1, initial_paid_out_m: {L0_M}, speed_limit_mps: 2.0, accel_limit_mps2: 5.0}}]
mass_kg: 500.0
"""


def heave_accel_mps2(t: float) -> float:
    """z'' of z = A r(t) sin(w t), r = (1 - cos(pi t / RAMP_S)) / 2 up to RAMP_S, then 1."""
    w = 2.0 * math.pi / PERIOD_S
    if t < RAMP_S:
        b = math.pi / RAMP_S
        r, r1, r2 = (1.0 - math.cos(b * t)) / 2.0, b * math.sin(b * t) / 2.0, b * b * math.cos(b * t) / 2.0
    else:
        r, r1, r2 = 1.0, 0.0, 0.0
    s, c = math.sin(w * t), math.cos(w * t)
    return A_M * (r2 * s + 2.0 * r1 * w * c - r * w * w * s)


def _env(domain: int) -> dict[str, str]:
    return dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get('PYTHONPATH', ''),
                ROS_DOMAIN_ID=str(domain), MULTISTRING_SIM_DDS_LOOPBACK='1', ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                PYTHONFAULTHANDLER='1')  # stop_process's stacks


def _start(argv: list[str], domain: int) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, *argv], env=_env(domain), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _stop(proc: subprocess.Popen, what: str) -> str:
    _, err, hung = stop_process(proc)
    assert not hung and proc.returncode == 0, \
        f'{what} exited {proc.returncode}{" (hung: its stacks last)" if hung else ""}: {err[-3000:]}'
    return err


def closed_loop_run(tmp: Path, compensate: bool) -> dict[str, list]:
    """One run; the bag's records by topic."""
    domain = allocate_domain_id()
    scenario = tmp / 'fall.yaml'
    scenario.write_text(SCENARIO)
    bag = tmp / ('with_ahc' if compensate else 'without')
    procs = [('recorder', _start(['-m', 'multistring_sim.ros.recorder_node', '--transport', TRANSPORT, '--ros-args',
                                  '-p', f'bag_path:={bag}', '-p', 'string_names:=[fall]'], domain))]
    if compensate:
        procs.append(('controller', _start([str(REPO / 'examples' / 'ahc_controller.py'), '--transport', TRANSPORT,
                                            '--ros-args', '-p', 'use_sim_time:=true', '-p', 'winch:=w1'], domain)))
    try:
        with SimulatorProcess({'scenario_file': str(scenario), 'physics_rate_hz': 1000.0, 'swl_n': 1e7},
                              domain_id=domain, winch_names=('w1',), start_timeout_s=60.0) as sim:
            readers = 1 + len(procs)  # the simulator's, the recorder's and the controller's support/accel
            sim.wait_for(lambda: sim.input_subscriber_count() >= readers, f'{readers} support/accel readers',
                         timeout_s=60.0)
            sim.spin(2.0)  # the other endpoints (winch/command, the recorder's outputs) match meanwhile
            ticks = sim.run_accel(lambda t: (0.0, 0.0, heave_accel_mps2(t)), until_s=END_S)
            assert sim.proc.poll() is None
        for name, proc in reversed(procs):
            _stop(proc, name)
    finally:
        for _, proc in procs:
            if proc.poll() is None:
                proc.kill()
                proc.communicate()
    assert len(ticks) == round(END_S * 100)
    by_topic: dict[str, list] = {}
    for r in read_bag(bag):
        by_topic.setdefault(r.topic, []).append(r.message)
    return by_topic


def earth_heights(records: dict[str, list]) -> list[tuple[float, float]]:
    """(t, load height over the sea) at each recorded pose: the support's heave from the recorded
    accelerations (exact for their linear interpolation) plus the pose's z in the support frame."""
    acc = sorted((stamp_ns(m.header.stamp), float(m.accel.linear.z)) for m in records['/support/accel'])
    z_at = {acc[0][0]: 0.0}
    z = v = 0.0
    for (t0, a0), (t1, a1) in zip(acc, acc[1:], strict=False):
        h = (t1 - t0) * 1e-9
        z += v * h + (2.0 * a0 + a1) * h * h / 6.0
        v += 0.5 * (a0 + a1) * h
        z_at[t1] = z
    out = []
    for m in records['/mass/pose']:
        t = stamp_ns(m.header.stamp)
        out.append((t * 1e-9, z_at[t] + float(m.pose.position.z)))
    return sorted(out)


def amplitude(series: list[tuple[float, float]]) -> float:
    window = [z for t, z in series if t >= END_S - WINDOW_S]
    return 0.5 * (max(window) - min(window))


def test_ahc_controller_holds_the_load_against_the_heave_by_at_least_80_percent(tmp_path):
    without = closed_loop_run(tmp_path, compensate=False)
    with_ahc = closed_loop_run(tmp_path, compensate=True)
    a_off, a_on = amplitude(earth_heights(without)), amplitude(earth_heights(with_ahc))
    print(f'load heave amplitude over the sea: {a_off:.4f} m without AHC, {a_on:.4f} m with it '
          f'({100.0 * (1.0 - a_on / a_off):.1f} % reduction)')
    assert a_off == pytest.approx(A_M, rel=0.02), 'uncompensated, the load rides the heave'
    assert a_on <= 0.2 * a_off
    # the recorder kept the winch topics: the commands at 50 Hz and the winch's state every tick
    commands = with_ahc['/winch/command']
    assert len(commands) >= 0.9 * 50 * END_S and all(list(m.name) == ['w1'] for m in commands)
    state = with_ahc['/winch/state']
    assert len(state) == len(with_ahc['/mass/pose'])
    paid = [float(m.position[0]) for m in state if stamp_ns(m.header.stamp) * 1e-9 >= END_S - WINDOW_S]
    assert 0.5 * (max(paid) - min(paid)) == pytest.approx(A_M, rel=0.2), 'the winch pays out the heave'
    assert '/winch/command' not in without and all(float(m.position[0]) == L0_M for m in without['/winch/state'])
