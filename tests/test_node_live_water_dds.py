"""The simulator executable as its own sea (``input:=scenario``) with the water at the load, over a real
transport: ``MULTISTRING_SIM_TRANSPORT`` picks the simulator's (dds by default; rclpy inside a sourced ROS 2
Jazzy environment), the harness speaks Cyclone DDS.  The scenario is tests/test_node_live_water.py's: the
splash scenario's rescue boat hung in the wave zone on a fixed fall, its bottom at the still-water level.

The node is stepped under /clock at irregular grid times (1 to 7 periods at a time, seeded), so its core calls
(chunks of two publish periods up to each tick) differ from the offline bag's (every 10 ms), and its values at
each stamp are compared with the offline bag's (``write_simulation_bag``: the same core, motion and builder).

Tolerance, from the integrator's: each run holds each DOP853 step's local error below atol + rtol |y|
(1e-13 each, the scenario's defaults); the two runs' step sequences differ from the first stop one makes and
the other does not, and over these few seconds of a damped, driven motion their errors add without growth,
so over N = duration / 1 ms (the step cap: at least that many steps) the states differ by at most
dx = 2 N (atol + rtol X), dv = 2 N (atol + rtol V) (X = 10 m, V = 3 m/s bound the positions and speeds).
Impacts (plastic) are located to round-off in both runs and leave no relative velocity, so they carry dx, dv
over.  Every quantity compared is a smooth function of the state between events:

* the pose: dx;
* the water surface at the load: the surface height at the load's horizontal position moves by at most the slope
  (< 1) times dx, and the point by dx: 2 dx;
* the submerged fraction of the box: h / height, h the submergence (the surface minus the bottom): 2 dx / height;
* the hydrodynamic force: buoyancy rho g A_w dh, slamming (dA33/dh) u^2 dh with dA33/dh <= A33(inf) / height,
  drag rho C_D A u dv and the slamming's (dA33/dh) 2 u dv, u <= U = 3 m/s the relative speed;
* the tensions: the rigid set balances the hydrodynamic force (and the inertia it changes, at most as much
  again): 2 dF.
"""

from __future__ import annotations

import os
import random
import time

import pytest

from multistring_sim.app.conditioner import ns_to_s
from multistring_sim.config import load_scenario
from multistring_sim.logs.bag_reader import read_bag
from multistring_sim.physics.hydro import S_A, S_A33, S_B, S_CDV, S_G, S_H, S_RHO
from multistring_sim.ros.args import TRANSPORT_ENV
from multistring_sim.ros.node_api import stamp_ns
from multistring_sim.ros.offline_bag import BagOptions, write_simulation_bag
from multistring_sim.testing import SimulatorProcess, stop_process
from tests.test_node_live_water import splash_in_the_wave_zone

TRANSPORT = os.environ.get(TRANSPORT_ENV, 'dds') or 'dds'
if TRANSPORT == 'rclpy':
    pytest.importorskip('rclpy', reason='MULTISTRING_SIM_TRANSPORT=rclpy needs a sourced ROS 2 Jazzy environment')
pytest.importorskip('cyclonedds', reason='the harness speaks Cyclone DDS')

pytestmark = [pytest.mark.dds, pytest.mark.slow]

PERIOD_NS = 10_000_000
START_NS = 10**9
SECONDS = 4.0
#: tick_budget_s at its largest: a lock-stepped tick must reach its /clock (a tick out of budget publishes earlier)
PARAMS = {'input': 'scenario', 'physics_rate_hz': 1000.0, 'publish_rate_hz': 100.0, 'markers_rate_hz': 10.0,
          'tick_budget_s': 1.0}


def tolerances(cfg) -> dict[str, float]:
    """The bounds of the module doc, from the scenario's integrator settings and the boat's box (its compiled
    shape parameters: dimensions, A33(inf), C_D, rho, g)."""
    s, p = cfg.settings, cfg.water.shape.params
    n = SECONDS / 1e-3
    X, V, U = 10.0, 3.0, 3.0
    dx = 2 * n * (s.atol + s.rtol * X)
    dv = 2 * n * (s.atol + s.rtol * V)
    rho, g, height, a33, cd = (float(p[i]) for i in (S_RHO, S_G, S_H, S_A33, S_CDV))
    a_w = float(p[S_A] * p[S_B])
    dh = 2 * dx
    df = rho * g * a_w * dh + a33 / height * U * U * dh + rho * cd * a_w * U * dv + a33 / height * 2 * U * dv
    return {'pose': dx, 'surface': 2 * dx, 'fraction': 2 * dx / height, 'force': df, 'tension': 2 * df}


def _stamp(m) -> int:
    return stamp_ns(m.header.stamp)


def step(sim: SimulatorProcess, t_ns: int, after_ns: int):
    """/clock = t_ns, then the node's tick: stamped t_ns, or earlier when it ran out of tick_budget_s (the
    water entry's slam takes seconds of CPU in one chunk on a loaded machine; WARN behind the clock): the
    next /clock carries it on.  Each tick complete: pose, twist, strings, margin, /diagnostics."""
    last = [0.0]

    def done():
        ready = [t for t in sim.ticks.values() if after_ns < t.t_ns <= t_ns and None not in (
            t.pose, t.twist, t.state, t.margin, t.diagnostics)]
        if ready:
            return True
        if time.monotonic() - last[0] > 0.05:  # /clock is BEST_EFFORT: again, which cannot fire a timer twice
            sim.publish_clock(t_ns)
            last[0] = time.monotonic()
        return False
    sim.wait_for(done, f'a tick stamped in ({after_ns}, {t_ns}] ns')
    return max((t for t in sim.ticks.values() if after_ns < t.t_ns <= t_ns), key=lambda t: t.t_ns)


@pytest.fixture(scope='module')
def offline(tmp_path_factory):
    scenario = splash_in_the_wave_zone(tmp_path_factory.mktemp('live_water_dds'))
    bag = tmp_path_factory.mktemp('offline') / 'bag'
    cfg = load_scenario(scenario)
    write_simulation_bag(cfg, SECONDS, bag, options=BagOptions(publish_rate_hz=100.0, start_ns=START_NS))
    out: dict[str, list] = {}
    for r in read_bag(bag):
        out.setdefault(r.topic, []).append(r.message)
    return scenario, cfg, out


def test_the_live_water_topics_match_the_offline_run_to_the_integrators_tolerance(offline):
    scenario, cfg, bag = offline
    tol = tolerances(cfg)
    got: dict[str, list] = {t: [] for t in ('water/surface', 'water/submerged_fraction', 'water/wrench',
                                            'support/odom', 'support/mru')}
    types = {'water/surface': 'geometry_msgs/msg/PointStamped', 'water/submerged_fraction': 'std_msgs/msg/Float64',
             'water/wrench': 'geometry_msgs/msg/WrenchStamped', 'support/odom': 'nav_msgs/msg/Odometry',
             'support/mru': 'sensor_msgs/msg/Imu'}
    with SimulatorProcess({'scenario_file': str(scenario), **PARAMS}, start_timeout_s=90.0,
                          step_timeout_s=60.0) as sim:
        subs = [sim._node.create_subscription(types[t], t, got[t].append, 1000) for t in got]
        from multistring_sim.ros.transport_dds import matched_count
        sim.wait_for(lambda: all(matched_count(s.reader) >= 1 for s in subs), 'the water topics')
        rng = random.Random(15)
        k = 0
        last = step(sim, START_NS, START_NS - 1).t_ns
        while k < round(SECONDS * 100) - 7:
            k += rng.choice((1, 2, 3, 5, 7))
            last = step(sim, START_NS + k * PERIOD_NS, last).t_ns
        sim.wait_for(lambda: all(got[t] and (t == 'water/submerged_fraction' or _stamp(got[t][-1]) == last)
                                 for t in got), 'the last tick\'s water and support topics')
        # inputs arriving are counted, not used
        sim.publish_accel(k * PERIOD_NS * 1e-9, (0.0, 0.0, 40.0))
        assert sim.pub_accel.wait_for_acks(60.0)
        tick = step(sim, START_NS + (k + 1) * PERIOD_NS, last)
        assert tick.values['input_ignored'] == '1' and tick.values['input_accepted'] == '0'
        ticks = [t for t in sim.outputs() if t.pose is not None and t.t_ns <= last]
    assert sim.proc is not None and sim.proc.returncode == 0

    pose = {_stamp(m): m.pose.position for m in bag['/mass/pose']}
    tension = {_stamp(m): list(m.effort) for m in bag['/strings/state']}
    surface = {_stamp(m): m.point for m in bag['/water/surface']}
    force = {_stamp(m): m.wrench.force for m in bag['/water/wrench']}
    fraction = {_stamp(p): f.data for p, f in zip(bag['/mass/pose'], bag['/water/submerged_fraction'], strict=True)}
    assert len(ticks) > 100
    worst = dict.fromkeys(tol, 0.0)
    for t in ticks:
        a, b = t.pose.pose.position, pose[t.t_ns]
        worst['pose'] = max(worst['pose'], abs(a.x - b.x), abs(a.y - b.y), abs(a.z - b.z))
        worst['tension'] = max(worst['tension'], *(abs(x - y) for x, y in zip(t.state.effort, tension[t.t_ns],
                                                                               strict=True)))
    for m in got['water/surface']:
        a, b = m.point, surface[_stamp(m)]
        worst['surface'] = max(worst['surface'], abs(a.x - b.x), abs(a.y - b.y), abs(a.z - b.z))
    for m in got['water/wrench']:
        a, b = m.wrench.force, force[_stamp(m)]
        worst['force'] = max(worst['force'], abs(a.x - b.x), abs(a.y - b.y), abs(a.z - b.z))
    # Float64 has no stamp: the k-th fraction is the k-th pose's (one of each per tick, in order)
    poses = sorted(t.t_ns for t in sim.outputs() if t.pose is not None)
    assert len(got['water/submerged_fraction']) == len(poses)
    for st, f in zip(poses, got['water/submerged_fraction'], strict=True):
        if st <= last:
            worst['fraction'] = max(worst['fraction'], abs(f.data - fraction[st]))
    assert all(worst[k] <= tol[k] for k in tol), (worst, tol)
    fr = [f.data for f in got['water/submerged_fraction']]
    assert min(fr) == 0.0 and max(fr) > 0.05  # the boat met the water in the run

    print(f'worst differences to the offline bag over {len(ticks)} ticks: {worst}; bounds {tol}')
    # the support motion published is the scenario motion's at the stamp's time, to round-off (a tick behind the
    # clock stops at a chunk's end, k 20 ms added up: its time is the stamp's to an ulp or so, not to the bit)
    motion = cfg.motion
    for m in got['support/mru']:
        s = motion.sample(ns_to_s(_stamp(m) - START_NS))
        assert _round_off((m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z),
                          s.specific_force_mps2, 10.0)
        assert _round_off((m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z), s.angular_velocity_rps)
        assert _round_off((m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w), s.orientation_xyzw)
    for m in got['support/odom']:
        kin = motion.kinematics(ns_to_s(_stamp(m) - START_NS))
        p = m.pose.pose.position
        assert (m.header.frame_id, m.child_frame_id) == ('sea', 'support')
        assert _round_off((p.x, p.y, p.z), kin.position_m, 12.0)


def _round_off(a, b, scale: float = 1.0) -> bool:
    """Equal to a few ulps of ``scale`` (the quantity's size)."""
    return all(abs(x - y) <= 8 * 2.2e-16 * scale for x, y in zip(a, b, strict=True))


def test_stop_and_start_again_begins_at_the_first_tick_with_the_same_sea(offline):
    """A node stopped (SIGINT: exit 0) and started again starts its simulation at its new first tick: t = 0,
    the scenario's initial state and its sea from the start (the motion is the scenario's, not the clock's)."""
    scenario, cfg, bag = offline
    first = {_stamp(m): m.pose.position for m in bag['/mass/pose']}
    for start in (START_NS, 7 * START_NS):
        with SimulatorProcess({'scenario_file': str(scenario), **PARAMS}, start_timeout_s=90.0,
                              step_timeout_s=60.0) as sim:
            ticks, after = [], start - 1
            for k in range(21):
                ticks.append(step(sim, start + k * PERIOD_NS, after))
                after = ticks[-1].t_ns
            assert [t.t_ns for t in ticks] == [start + k * PERIOD_NS for k in range(21)]  # no splash: on time
            assert ticks[0].values['sim_time_s'] == '0.0'
            for k, t in enumerate(ticks):
                a, b = t.pose.pose.position, first[START_NS + k * PERIOD_NS]
                assert (a.x, a.y, a.z) == (b.x, b.y, b.z), k
            rc = sim.stop()
        assert rc == 0


def test_the_recorder_records_the_live_water_topics_and_with_extra_topics_the_support_motion(offline, tmp_path):
    """The recorder's default topics include the water topics (a live node's now, not only a played-back bag's);
    the support's motion of a node that is its own sea comes with ``extra_topics`` (support/odom, support/mru)."""
    import signal
    import subprocess
    import sys

    scenario, _, _ = offline
    bag = tmp_path / 'bag'
    with SimulatorProcess({'scenario_file': str(scenario), **PARAMS}, start_timeout_s=90.0,
                          step_timeout_s=60.0) as sim:
        cmd = [sys.executable, '-m', 'multistring_sim.ros.recorder_node', '--transport', sim.transport, '--ros-args',
               '-p', f'bag_path:={bag}', '-p', f'scenario_file:={scenario}',
               '-p', 'extra_topics:=[support/odom:nav_msgs/msg/Odometry, support/mru:sensor_msgs/msg/Imu]']
        from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsSubscription
        subs = BuiltinDataReader(sim._node._dp, BuiltinTopicDcpsSubscription)
        readers: dict[str, set[bytes]] = {}  # topic -> reader keys, the harness's own among them

        def discovered() -> dict[str, set[bytes]]:
            for r in subs.take(N=500):
                readers.setdefault(r.topic_name, set()).add(r.key.bytes)
            return readers
        sim.spin(0.2)
        before = {t: set(k) for t, k in discovered().items()}
        rec = subprocess.Popen(cmd, env=sim.env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            # the recorder's reader of each topic the test counts, seen on the graph (its readers do not all
            # match at once: with support/accel matched, the water topics' first 10 ticks were missed once
            # the node no longer compiled the network core at its first tick), then time for the node's
            # writers to match them as the harness did
            recorded = ('water/surface', 'water/submerged_fraction', 'water/wrench', 'support/odom', 'support/mru')
            sim.wait_for(lambda: sim.input_subscriber_count() >= 2 and all(
                discovered().get(f'rt/{t}', set()) - before.get(f'rt/{t}', set()) for t in recorded),
                "the recorder's readers of " + ', '.join(recorded), timeout_s=60.0)
            sim.spin(0.5)
            after = START_NS - 1
            for k in range(31):
                after = step(sim, START_NS + k * PERIOD_NS, after).t_ns
            sim.spin(1.0)
        finally:
            _, err, hung = stop_process(rec, signal.SIGINT, 60.0)
        assert not hung and rec.returncode == 0, err
    by_topic: dict[str, list] = {}
    for r in read_bag(bag):
        by_topic.setdefault(r.topic, []).append(r.message)
    for topic in ('/water/surface', '/water/submerged_fraction', '/water/wrench', '/support/odom', '/support/mru'):
        assert len(by_topic.get(topic, ())) >= 25, topic
    stamps = {_stamp(m) for m in by_topic['/water/surface']}
    assert START_NS + 30 * PERIOD_NS in stamps
    # every tick sends both at one stamp; the recorder's two readers may match one tick apart (the first
    # odom at 1.00 s, the first mru at 1.01 s once under load), so compare from the later first stamp
    odom, mru = ({_stamp(m) for m in by_topic[t]} for t in ('/support/odom', '/support/mru'))
    first = max(min(odom), min(mru))
    assert first <= START_NS + 5 * PERIOD_NS
    assert {t for t in odom if t >= first} == {t for t in mru if t >= first}
    # and analyze reads the live bag's water (the largest submerged fraction is the recorded one's)
    from multistring_sim.analysis.bag_analysis import analyze_records
    water = analyze_records(read_bag(bag)).water
    assert water is not None and water.samples == len(by_topic['/water/surface'])
    assert water.max_submerged_fraction == max(m.data for m in by_topic['/water/submerged_fraction'])


def test_a_clock_jump_back_re_anchors_and_the_simulation_carries_on(offline):
    """/clock steps back 5 s (a replay restarted): the timer restarts from the new time (rcl; DdsNode likewise),
    the node re-anchors there -- its simulation's present becomes the new clock's, the gap is not integrated --
    and carries on from its own time: the offline bag's states continue, stamped on the new clock."""
    scenario, _, bag = offline
    first = {_stamp(m): m.pose.position for m in bag['/mass/pose']}
    base = 20 * START_NS
    with SimulatorProcess({'scenario_file': str(scenario), **PARAMS}, start_timeout_s=90.0,
                          step_timeout_s=60.0) as sim:
        after = base - 1
        for k in range(11):
            after = step(sim, base + k * PERIOD_NS, after).t_ns
        back = base + 10 * PERIOD_NS - 5 * START_NS
        sim.publish_clock(back)
        sim.spin(0.5)  # /clock is KEEP_LAST: let the node see the jump itself before the next time
        after = back
        for k in range(1, 7):
            after = step(sim, back + k * PERIOD_NS, after).t_ns
        ticks = [t for t in sim.outputs() if back < t.t_ns < base and t.pose is not None]
    assert sim.proc is not None and sim.proc.returncode == 0
    assert len(ticks) >= 5 and ticks[0].values['clock_reanchors'] == '1'
    t0 = ticks[0].t_ns
    for t in ticks:  # the simulation's present (0.10 s) at the first tick after the jump, then on with the clock
        sim_s = 0.10 + (t.t_ns - t0) * 1e-9
        assert float(t.values['sim_time_s']) == pytest.approx(sim_s, abs=1e-12)
        a, b = t.pose.pose.position, first[START_NS + round(sim_s * 100) * PERIOD_NS]
        assert (a.x, a.y, a.z) == (b.x, b.y, b.z), t.t_ns
