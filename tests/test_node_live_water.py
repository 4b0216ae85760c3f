"""The live node that is its own sea (``input:=scenario``, issue 15 item 6): the support moves as the
scenario's own ``support:`` motion says (``ScenarioConfig.motion``, the object ``multistring-sim simulate``
integrates) on the node's clock, so ``water:`` is taken -- the water at the load is the sea that moves the
vessel -- and the water topics, the water marker and the water keys of ``/diagnostics`` go out live.

The scenario: config/davit_rescue_boat_splash_live.yaml, the rescue boat of config/davit_rescue_boat_splash.yaml
(the same davit, hook, slings, boat box, JONSWAP sea through the davit vessel's RAO and the same sea at the boat)
hung in the splash zone on a fixed fall of 6.0 m (its bottom at the still-water level at rest: the crests lift it,
the slings go slack and snatch taut), with the integrator's step cap 1 ms
(test_the_live_scenario_is_the_splash_boat_on_a_fixed_fall); the offline runs take the node's integrator
settings (that cap and the guard interval 1 / physics_rate_hz, ``with_node_settings``), so that both integrate
with the same settings.

References: the offline bag of the same scenario (``write_simulation_bag``: the same core, motion and message
builder, ticks at k / 100 s).  Lock-stepped on /clock at those ticks the node makes the same core calls at the
same times, so its messages are those of the bag to the last bit; the support's motion it publishes is the
scenario motion's own ``sample`` / ``kinematics`` at each stamp, exactly.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from multistring_sim.app.conditioner import ns_to_s
from multistring_sim.config import load_scenario
from multistring_sim.errors import ConfigError
from multistring_sim.logs.bag_reader import read_bag
from multistring_sim.ros.offline_bag import BagOptions, write_simulation_bag
from tests.logs_helpers import float32_colors, plain
from tests.node_helpers import Rig

ROOT = Path(__file__).resolve().parents[1]
SPLASH = ROOT / 'config' / 'davit_rescue_boat_splash.yaml'
LIVE = ROOT / 'config' / 'davit_rescue_boat_splash_live.yaml'
PERIOD_NS = 10_000_000
START_NS = 5 * 10**9
WATER = ('/water/surface', '/water/submerged_fraction', '/water/wrench')
EVERY_TICK = ('/mass/pose', '/mass/twist', '/strings/state', '/tf', '/water/surface', '/water/wrench',
              *(f'/strings/{n}/wrench' for n in ('fall', 's1', 's2', 's3', 's4')))
NODE = {'input': 'scenario', 'physics_rate_hz': 1000.0, 'publish_rate_hz': 100.0, 'markers_rate_hz': 10.0,
        'diagnostics_rate_hz': 100.0}


def splash_in_the_wave_zone(tmp_path: Path | None = None) -> Path:
    """config/davit_rescue_boat_splash_live.yaml: the splash scenario's boat on a fixed 6.0 m fall (no winch), the
    step cap 1 ms (``tmp_path`` unused: kept for the callers that pass one)."""
    return LIVE


def lock_stepped(scenario: Path, ticks: int, params: dict | None = None) -> Rig:
    rig = Rig({'scenario_file': str(scenario), **NODE, **(params or {})}, base={})
    for k in range(ticks):
        rig.clock(START_NS + k * PERIOD_NS)
    return rig


def with_node_settings(cfg, rig: Rig):
    """The offline run of a scenario with the node's integrator settings (the scenario's, with the guard interval
    1 / physics_rate_hz: config_from_parameters)."""
    assert rig.app.config.settings.guard_interval_s == 1.0 / NODE['physics_rate_hz']
    return dataclasses.replace(cfg, settings=rig.app.config.settings)


def _stamp(m) -> int:
    if hasattr(m, 'header'):
        h = m.header
    else:
        h = (m.transforms if hasattr(m, 'transforms') else m.markers)[0].header
    return h.stamp.sec * 10**9 + h.stamp.nanosec


@pytest.fixture(scope='module')
def scenario(tmp_path_factory) -> Path:
    return splash_in_the_wave_zone(tmp_path_factory.mktemp('live_water'))


@pytest.fixture(scope='module')
def runs(scenario, tmp_path_factory):
    """The node lock-stepped over 7 s and the offline bag of the same scenario, by topic (7 s: on the shipped
    davit_vessel table, the hull's BEM RAOs, the boat's first splash is at 4.95 - 6.65 s)."""
    seconds = 7.0
    n = round(seconds * 100)
    rig = lock_stepped(scenario, n + 1)
    bag = tmp_path_factory.mktemp('offline') / 'bag'
    write_simulation_bag(with_node_settings(load_scenario(scenario), rig), seconds, bag,
                         options=BagOptions(publish_rate_hz=100.0, start_ns=START_NS))
    offline: dict[str, list] = {}
    for r in read_bag(bag):
        offline.setdefault(r.topic, []).append(r.message)
    return rig, offline, n


def test_the_boat_meets_the_water_in_the_run(runs):
    """The run is a splash: a crest leaves the boat (water_exit at 2.97 s), the boat enters again (water_entry at
    4.95 s) and is slammed off its slings (slack s1..s4 and free flight at 5.36 s), the fall snatches taut (impact
    at 6.42 s) and it leaves the water (6.65 s) -- the times of the shipped davit_vessel table's sea (the hull's
    BEM RAOs, fadab3a; on the synthetic table the first crossing was at 0.8346 s)."""
    rig, _, n = runs
    fractions = [m.data for m in rig.bus.messages('/water/submerged_fraction')]
    assert len(fractions) == n + 1
    assert min(fractions) == 0.0 and 0.05 < max(fractions) < 1.0
    events = set()
    wet = set()
    for d in rig.diagnostics():
        values = {kv.key: kv.value for kv in d.status[0].values}
        events |= {e['kind'] for e in yaml.safe_load(values.get('events', '[]'))}
        if 'sim_time_s' in values:  # the monitor's water keys: in_water while a part of the boat is under the surface
            assert values['in_water'] == ('true' if float(values['submerged_fraction']) > 0.0 else 'false')
            wet.add(values['in_water'])
    assert wet == {'true', 'false'}
    assert {'water_entry', 'water_exit', 'slack', 'impact', 'free_flight'} <= events, events


def test_the_live_water_topics_equal_the_offline_bags_to_the_bit(runs):
    """Same core, same motion, same calls at the same times: pose, twist, tensions, the wrenches, /tf, the water
    surface, submerged fraction and hydrodynamic force, the markers (water patch) and /diagnostics (the water keys)
    equal the offline bag's at every stamp."""
    rig, offline, n = runs
    for topic in (*EVERY_TICK, '/markers', '/diagnostics'):
        mine = {_stamp(m): m for m in rig.bus.messages(topic)}
        theirs = {_stamp(m): m for m in offline[topic]}
        assert sorted(mine) == sorted(theirs), topic
        for st in mine:
            a, b = float32_colors(plain(mine[st])), plain(theirs[st])
            if topic == '/diagnostics':  # the node adds its input counters; every offline key is equal
                va = {kv['key']: kv['value'] for kv in a['status'][0].pop('values')}
                vb = {kv['key']: kv['value'] for kv in b['status'][0].pop('values')}
                assert {'submerged_fraction', 'water_submergence_m', 'hydro_force_n.z'} <= set(vb)
                a, b = (a, {k: va[k] for k in vb}), (b, vb)
            assert a == b, (topic, st)
    assert [m.data for m in rig.bus.messages('/water/submerged_fraction')] == \
        [m.data for m in offline['/water/submerged_fraction']]
    assert [m.data for m in rig.bus.messages('/stability/margin')] == [m.data for m in offline['/stability/margin']]
    patches = [mk for m in rig.bus.messages('/markers') for mk in m.markers if mk.ns == 'water']
    assert len(patches) == len(rig.bus.messages('/markers')) == round(n / 10) + 1  # 10 Hz, the first tick's too


def test_the_published_support_motion_is_the_scenarios_own(runs, scenario):
    """support/mru is ``motion.sample(t)`` (what the motion player publishes as support/imu) and support/odom the
    vessel's kinematics at t (the support point in the seakeeping frame, its velocity in support axes), at each
    stamp t = stamp - start, to the bit."""
    rig, _, n = runs
    motion = load_scenario(scenario).motion
    mru, odom = rig.bus.messages('/support/mru'), rig.bus.messages('/support/odom')
    assert len(mru) == len(odom) == n + 1
    for m, o in zip(mru, odom, strict=True):
        t_s = ns_to_s(_stamp(m) - START_NS)  # the node's simulation time of the stamp
        assert _stamp(o) == _stamp(m)
        s = motion.sample(t_s)
        assert m.header.frame_id == 'support'
        assert (m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z) == s.specific_force_mps2
        assert (m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z) == s.angular_velocity_rps
        assert (m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w) == s.orientation_xyzw
        k = motion.kinematics(t_s)
        assert (o.header.frame_id, o.child_frame_id) == ('sea', 'support')
        p, q = o.pose.pose.position, o.pose.pose.orientation
        assert (p.x, p.y, p.z) == k.position_m
        assert (q.x, q.y, q.z, q.w) == k.orientation_xyzw
        R = np.array(k.rotation)
        v = o.twist.twist.linear
        assert np.allclose((v.x, v.y, v.z), R.T @ np.array(k.velocity_mps), rtol=0, atol=1e-15)
        w = o.twist.twist.angular
        assert (w.x, w.y, w.z) == k.support.angular_velocity_rps
    # the heave the load sees: the support point's z in the seakeeping frame is its lever arm's 10 m plus the
    # vessel's motion there (the RAO response to Hs 1.5 m: decimetres)
    zs = [o.pose.pose.position.z for o in odom]
    assert all(abs(z - 10.0) < 1.5 for z in zs) and max(zs) - min(zs) > 0.05


def test_the_node_waits_for_the_clock_then_starts_at_its_first_tick(scenario):
    rig = Rig({'scenario_file': str(scenario), **NODE}, base={})
    rig.node.spin_once()
    assert rig.poses() == []
    rig.clock(START_NS)
    (pose,) = rig.poses()
    assert _stamp(pose) == START_NS
    assert (pose.pose.position.x, pose.pose.position.y, pose.pose.position.z) == pytest.approx((0.0, 0.0, -8.5),
                                                                                              abs=1e-15)  # at rest
    assert rig.last_values()['input'] == 'scenario'
    assert rig.bus.messages('/tf_static')


def test_water_without_input_scenario_is_refused_naming_the_way_to_get_it(scenario):
    for source in ('accel', 'imu'):
        with pytest.raises(ConfigError, match=f'no water section with input {source}') as exc:
            Rig({'scenario_file': str(scenario), 'input': source}, base={})
        assert 'input:=scenario' in str(exc.value) and 'multistring-sim simulate' in str(exc.value)


def test_input_scenario_refuses_publish_on_input(scenario):
    with pytest.raises(ConfigError, match='publish_on_input'):
        Rig({'scenario_file': str(scenario), **NODE, 'publish_on_input': True}, sim_time=False, base={})


def test_samples_on_the_input_topics_are_counted_and_ignored(scenario, runs):
    """Inputs arriving while the node is its own sea change nothing: counted ``received`` and ``ignored``."""
    _, offline, _ = runs
    rig = Rig({'scenario_file': str(scenario), **NODE}, base={})
    for k in range(51):
        rig.clock(START_NS + k * PERIOD_NS)
        rig.accel(START_NS + k * PERIOD_NS, (0.0, 0.0, 50.0))  # a violent heave, were it used
        rig.imu(START_NS + k * PERIOD_NS, (3.0, 0.0, 30.0))
    rig.clock(START_NS + 51 * PERIOD_NS)  # a /diagnostics after the last pair
    counts = rig.counts()
    assert counts['received'] == counts['ignored'] == 102 and counts['accepted'] == 0
    theirs = {_stamp(m): plain(m) for m in offline['/mass/pose']}
    for m in rig.poses():
        assert plain(m) == theirs[_stamp(m)]


def test_a_clock_jump_re_anchors_and_the_sea_carries_on_from_the_simulation_time(scenario, runs):
    """A /clock jump beyond catch_up_limit_s (forward: a stalled player; back: a replay restarted) is not
    integrated: WARN ``clock re-anchored``, the simulation carries on from its own time (the sea with it, so the
    water stays the sea that moves the vessel), outputs stamped on the node clock."""
    _, offline, _ = runs
    rig = Rig({'scenario_file': str(scenario), **NODE, 'catch_up_limit_s': 0.5}, base={})
    for k in range(21):
        rig.clock(START_NS + k * PERIOD_NS)
    jump_ns = 3600 * 10**9
    t_jump = START_NS + 20 * PERIOD_NS + jump_ns
    for k in range(1, 21):
        rig.clock(t_jump + k * PERIOD_NS)
    values = rig.last_values()
    assert values['clock_reanchors'] == '1'
    assert any('clock re-anchored' in kv.value or 'clock re-anchored' in d.status[0].message
               for d in rig.diagnostics() for kv in d.status[0].values) or \
        any('clock re-anchored' in d.status[0].message for d in rig.diagnostics())
    poses = rig.poses()
    assert _stamp(poses[-1]) == t_jump + 20 * PERIOD_NS
    # the first tick after the jump (t_jump + 1 period) re-anchors there: the simulation's present, 0.20 s, is now;
    # from it the simulation time goes on, the offline bag's state at 0.20 + (k - 1) / 100
    theirs = {_stamp(m): plain(m) for m in offline['/mass/pose']}
    fr = {_stamp(p): f.data for p, f in zip(offline['/mass/pose'], offline['/water/submerged_fraction'], strict=True)}
    mine_fr = rig.bus.messages('/water/submerged_fraction')
    for m, f in zip(poses[-20:], mine_fr[-20:], strict=True):
        t_sim_ns = _stamp(m) - jump_ns - PERIOD_NS
        expect = dict(theirs[t_sim_ns])
        expect['header'] = dict(expect['header'], stamp=plain(m)['header']['stamp'])
        assert plain(m) == expect
        assert f.data == fr[t_sim_ns]
    # and back: the clock returns an hour; the simulation carries on from where it is.  rcl resets a timer when
    # ROS time jumps back (rclpy ticks at once; DdsNode too, d074ca7); the memory transport's timers wait until
    # the clock passes their next due time again, so the tick rcl would run is called here
    before = float(rig.last_values()['sim_time_s'])
    rig.clock(START_NS + 40 * PERIOD_NS)
    rig.app.tick()
    rig.node.advance_clock_to(START_NS + 41 * PERIOD_NS)
    rig.app.tick()
    assert rig.last_values()['clock_reanchors'] == '2'
    assert float(rig.last_values()['sim_time_s']) == pytest.approx(before + 0.01, abs=1e-12)
    assert _stamp(rig.poses()[-1]) == START_NS + 41 * PERIOD_NS


def test_behind_the_clock_the_tick_is_bounded_and_warns(scenario):
    """A tick integrates at most tick_budget_s of wall time and says how far behind it is."""
    rig = Rig({'scenario_file': str(scenario), **NODE, 'tick_budget_s': 1e-4, 'catch_up_limit_s': 10.0}, base={})
    rig.clock(START_NS)
    rig.clock(START_NS + 5 * 10**9)  # 5 s at once: far more than one tick may integrate in 0.1 ms
    values = rig.last_values()
    assert float(values['sim_time_s']) < 5.0
    assert 'behind the clock' in rig.last_status().message
    assert rig.last_level() >= 1
    assert math.isfinite(rig.poses()[-1].pose.position.z)


def test_a_profile_drives_the_support_too_its_motion_on_support_mru_and_no_odometry(tmp_path):
    """input:=scenario with a profile (a sine of the support's acceleration on the thesis V): the node runs the
    offline run's support motion (its poses are the offline bag's to the bit), support/mru is the profile's
    sample; a profile gives the support's acceleration, not where it is: no support/odom.  A fixed support is at
    the sea frame's origin, level and still."""
    f = tmp_path / 'v_sine.yaml'
    f.write_text('geometry: {preset: two_string, alpha_deg: 30.0, drop_m: 1.0}\nmass_kg: 2.0\n'
                 'support: {profile: sine, amplitude_mps2: [2.0, 0.0, 0.5], period_s: 0.8}\n'
                 'integrator: {max_step_s: 1.0e-3}\n')
    rig = lock_stepped(f, 101)
    bag = tmp_path / 'bag'
    cfg = with_node_settings(load_scenario(f), rig)
    write_simulation_bag(cfg, 1.0, bag, options=BagOptions(publish_rate_hz=100.0, start_ns=START_NS))
    theirs = {_stamp(r.message): plain(r.message) for r in read_bag(bag, ['/mass/pose'])}
    assert len(rig.poses()) == 101 and all(plain(m) == theirs[_stamp(m)] for m in rig.poses())
    assert rig.bus.messages('/support/odom') == []
    for m in rig.bus.messages('/support/mru'):
        s = cfg.motion.sample(ns_to_s(_stamp(m) - START_NS))
        assert (m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z) == s.specific_force_mps2
    assert rig.bus.messages('/water/surface') == []  # no water section: no water topics
    f.write_text('geometry: {preset: two_string, alpha_deg: 30.0, drop_m: 1.0}\nmass_kg: 2.0\n')
    rig = lock_stepped(f, 3)
    (o, *_), mru = rig.bus.messages('/support/odom'), rig.bus.messages('/support/mru')[-1]
    p, q, v = o.pose.pose.position, o.pose.pose.orientation, o.twist.twist.linear
    assert (p.x, p.y, p.z, q.x, q.y, q.z, q.w, v.x, v.y, v.z) == (0.0,) * 6 + (1.0, 0.0, 0.0, 0.0)
    assert (mru.linear_acceleration.x, mru.linear_acceleration.y, mru.linear_acceleration.z) == (0.0, 0.0, 9.81)


def test_water_on_a_profile_is_refused_naming_the_motion(tmp_path):
    """The water needs to know where the support is in the sea: a vessel motion or a fixed support."""
    f = tmp_path / 'wet_sine.yaml'
    f.write_text('geometry: {preset: two_string, alpha_deg: 30.0, drop_m: 10.0}\nmass_kg: 500.0\n'
                 'support: {profile: sine, amplitude_mps2: [0.0, 0.0, 0.5], period_s: 8.0}\n'
                 'water: {mrp_above_swl_m: 5.0}\nload_shape: {kind: sphere, radius_m: 0.5}\n')
    with pytest.raises(ConfigError, match='irregular_sea, or regular_wave') as exc:
        Rig({'scenario_file': str(f), **NODE}, base={})
    assert exc.value.key == 'support.profile'


def test_the_live_scenario_is_the_splash_boat_on_a_fixed_fall():
    """config/davit_rescue_boat_splash_live.yaml is davit_rescue_boat_splash.yaml with the winch replaced by a
    fixed 6.0 m fall and the 1 ms step cap: nothing else differs (the same boat, sea, RAO and water)."""
    live, raw = yaml.safe_load(LIVE.read_text()), yaml.safe_load(SPLASH.read_text())
    for r in (live, raw):
        r.pop('name'), r.pop('description')
    raw['geometry'].pop('fall_winch')
    raw['geometry']['fall_length_m'] = 6.0
    raw.pop('winches')
    raw['integrator'] = {'max_step_s': 1e-3}
    assert live == raw


def test_a_core_failing_again_from_the_last_good_state_restarts_from_rest():
    """A core failure restarts at the next tick from the last good state; when that fails again at once (the same
    state would fail on every tick: a failure loop), the node restarts from rest instead, and carries on."""
    rig = Rig({'scenario_file': str(LIVE), **NODE}, base={})
    for k in range(5):
        rig.clock(START_NS + k * PERIOD_NS)
    sim = rig.app.sim
    real = sim.advance_to
    fails = [2]

    def failing(t_s):
        if fails[0] > 0:
            fails[0] -= 1
            raise ArithmeticError('no complementary solution (injected)')
        return real(t_s)
    sim.advance_to = failing
    for k in range(5, 10):
        rig.clock(START_NS + k * PERIOD_NS)
    notes = [line for level, line in rig.node.log_lines if 'simulation restarted' in line]
    assert len(notes) == 2 and 'from the last good state' in notes[0] and 'from rest' in notes[1], notes
    assert rig.last_values()['physics_restarts'] == '2' and rig.last_values()['mode'] != 'failed'
    # the tick of the restart from rest (t = 0.07 s) shows the rest pose; the next ones move on with the sea
    by_stamp = {_stamp(m): m.pose.position for m in rig.poses()}
    p = by_stamp[START_NS + 7 * PERIOD_NS]
    assert (p.x, p.y, p.z) == pytest.approx((0.0, 0.0, -8.5), abs=1e-12)
    assert _stamp(rig.poses()[-1]) == START_NS + 9 * PERIOD_NS
