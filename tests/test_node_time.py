"""The node's time rules on hostile stamps (issue 9.2), in process on the memory transport.

Each test names the input and shows what the node now does.  The work of a tick is bounded by
``catch_up_limit_s`` (simulated time) and ``tick_budget_s`` (wall time), so no stamp makes the node
integrate hours in one tick; counts and simulated times are asserted, never wall-clock durations.
"""

from __future__ import annotations

import pytest

from tests.node_helpers import ERROR, NOW_NS, OK, PERIOD_NS, WARN, Rig, stamp_s

HOUR_NS = 3600 * 10**9


def test_first_sample_stamped_zero_on_the_system_clock_reanchors_and_says_use_sim_time():
    """motion_player publish_clock:=true + a simulator without use_sim_time: stamps from 0 while the node
    clock reads 2026.  Before: 1.8e9 s integrated in one tick, SIGINT ignored."""
    rig = Rig(sim_time=False)
    rig.accel(0)
    rig.clock(NOW_NS + PERIOD_NS)
    assert rig.app.sim.t_s == 0.0  # the 1.8e9 s gap was not integrated
    status = rig.last_status()
    assert status.level == WARN
    assert 're-anchored' in status.message and 'use_sim_time:=true' in status.message
    assert rig.last_values()['clock_reanchors'] == '1'
    for k in range(1, 50):  # the player goes on: stamps 10 ms apart, the node clock likewise
        rig.accel(k * PERIOD_NS)
        rig.clock(NOW_NS + (k + 1) * PERIOD_NS)
    poses = rig.poses()
    assert len(poses) == 50
    assert stamp_s(poses[-1]) == pytest.approx(0.49, abs=1e-9)  # outputs carry the input's time
    assert rig.app.reanchors == 1
    assert 'use_sim_time:=true' in rig.last_status().message  # said while the mix-up lasts


@pytest.mark.parametrize('past_ns', [100 * 10**9, HOUR_NS])
def test_first_sample_in_the_past_then_live_samples_jumps_to_them_and_carries_on(past_ns):
    rig = Rig(sim_time=False)
    rig.accel(NOW_NS - past_ns)
    rig.clock(NOW_NS + PERIOD_NS)
    assert rig.app.sim.t_s == 0.0
    assert 're-anchored' in rig.last_status().message
    for k in range(1, 30):
        t = NOW_NS + k * PERIOD_NS
        rig.accel(t)
        rig.clock(t + PERIOD_NS // 2)
    poses = rig.poses()
    assert stamp_s(poses[-1]) == pytest.approx((NOW_NS + 29 * PERIOD_NS + PERIOD_NS // 2) * 1e-9, abs=1e-6)
    assert rig.app.reanchors == 2  # once to the old sample, once back to the live ones
    assert rig.last_level() == OK
    assert rig.app.lag_ns == 0  # the live samples are the node clock's present again


def test_sample_stamped_consistently_in_the_past_runs_at_the_input_time():
    rig = Rig(sim_time=False)
    for k in range(40):
        rig.accel(NOW_NS - HOUR_NS + k * PERIOD_NS)
        rig.clock(NOW_NS + k * PERIOD_NS)
    assert rig.app.reanchors == 1
    assert len(rig.poses()) == 39  # the timer's first tick is one period after the start
    assert stamp_s(rig.poses()[-1]) == pytest.approx((NOW_NS - HOUR_NS + 39 * PERIOD_NS) * 1e-9, abs=1e-6)


@pytest.mark.parametrize('future_ns', [HOUR_NS, (2**31 - 1) * 10**9 - NOW_NS])
def test_a_future_sample_is_rejected_as_such_and_never_poisons_the_ordering(future_ns):
    """Before: one sample an hour ahead made every later valid one 'out of order' (500 of 500)."""
    rig = Rig(sim_time=False)
    rig.accel(NOW_NS + future_ns)  # first
    for k in range(20):
        t = NOW_NS + k * PERIOD_NS
        rig.accel(t)
        if k == 10:
            rig.accel(NOW_NS + future_ns)  # and mid-stream
        rig.clock(t)
    c = rig.counts()
    assert c['rejected_future'] == 2
    assert c['accepted'] == 20 and c['dropped_out_of_order'] == 0
    assert len(rig.poses()) == 19  # every tick (the first is one period after the start)


def test_future_tolerance_is_a_parameter():
    rig = Rig({'future_tolerance_s': 5.0}, sim_time=False)
    rig.accel(NOW_NS + 3 * 10**9)
    rig.accel(NOW_NS + 6 * 10**9)
    assert rig.app.counts.accepted == 1 and rig.app.counts.rejected_future == 1


def test_sim_time_node_fed_wall_clock_stamps_says_how_to_fix_it():
    rig = Rig(sim_time=True)
    rig.clock(5 * 10**9)
    rig.accel(NOW_NS)
    rig.clock(5 * 10**9 + PERIOD_NS)
    msg = rig.last_status().message
    assert 'looks like wall-clock time' in msg and 'use_sim_time:=false' in msg


def test_first_input_before_the_first_clock_gives_no_spurious_no_input_warning():
    """Issue 12.5: the receive time was taken as 0 before /clock existed."""
    rig = Rig({'input_timeout_s': 0.5}, sim_time=True)
    rig.accel(7 * 10**9)  # /clock not yet published: the node clock reads 0
    for k in range(1, 20):
        rig.accel(7 * 10**9 + k * PERIOD_NS)
        rig.clock(7 * 10**9 + k * PERIOD_NS)
    assert all('no input' not in d.status[0].message for d in rig.diagnostics())
    assert rig.last_level() == OK


def test_input_stopping_turns_warn_after_input_timeout_and_holds():
    rig = Rig({'input_timeout_s': 0.2})
    rig.run_accel(PERIOD_NS, 10)
    for k in range(11, 40):
        rig.clock(k * PERIOD_NS)
    assert rig.last_level() == WARN
    assert 'no input for more than 0.2 s' in rig.last_status().message
    assert len(rig.poses()) == 39  # the state goes on, on the held sample


def test_a_gap_beyond_the_catch_up_limit_is_not_integrated():
    rig = Rig({'catch_up_limit_s': 2.0})
    rig.run_accel(PERIOD_NS, 5)
    rig.clock(PERIOD_NS * 5 + 3600 * 10**9)  # the clock jumps an hour with no input in between
    assert rig.app.sim.t_s == pytest.approx(0.04, abs=1e-12)
    assert rig.app.reanchors == 1 and 're-anchored' in rig.last_status().message
    rig.clock(PERIOD_NS * 6 + 3600 * 10**9)
    rig.accel(PERIOD_NS * 6 + 3600 * 10**9)  # live input again
    rig.clock(PERIOD_NS * 7 + 3600 * 10**9)
    assert stamp_s(rig.poses()[-1]) == pytest.approx((PERIOD_NS * 7 + 3600 * 10**9) * 1e-9, abs=1e-9)
    assert rig.app.reanchors == 2 and rig.app.lag_ns == 0


def test_within_the_catch_up_limit_a_tick_integrates_at_most_its_budget_and_says_it_is_behind():
    rig = Rig({'catch_up_limit_s': 10.0, 'tick_budget_s': 1e-9})  # every tick: one chunk only
    rig.run_accel(PERIOD_NS, 2)
    rig.clock(PERIOD_NS * 2 + 10**9)  # 1 s to catch up
    t1 = rig.app.sim.t_s
    assert t1 == pytest.approx(0.01 + 2 * 0.01, abs=1e-12)  # one chunk = two publish periods
    assert 'behind the clock' in rig.last_status().message
    for k in range(1, 110):  # each tick gains one period (a chunk of two, minus the one elapsed)
        rig.clock(PERIOD_NS * 2 + 10**9 + k * PERIOD_NS)
    assert rig.app.sim.t_s == pytest.approx(rig.app._target_t_s(rig.node.now_ns()), abs=1e-9)  # caught up
    assert rig.app.reanchors == 0


def test_clock_going_back_keeps_the_present_state():
    rig = Rig()
    rig.run_accel(PERIOD_NS, 20)
    t = rig.app.sim.t_s
    rig.clock(PERIOD_NS * 5)
    assert rig.app.sim.t_s == t
    assert rig.last_level() in (OK, WARN) and rig.last_level() != ERROR


def test_clock_going_back_the_node_keeps_ticking_one_period_after_the_new_time():
    """A /clock jump back (a bag replayed from its start): the node's publish timer carries on one period
    after the new time -- the memory transport restarts its timers as rcl and the DDS transport do -- so the
    outputs keep coming (the present state held), instead of the node falling silent until the clock passes
    the old time again."""
    rig = Rig()
    rig.run_accel(PERIOD_NS, 20)
    t, ticks, poses = rig.app.sim.t_s, rig.app._tick_count, len(rig.poses())
    rig.clock(PERIOD_NS * 5)  # back: the timer's next call is at 6 periods
    assert rig.app._tick_count == ticks
    rig.clock(PERIOD_NS * 6)
    rig.clock(PERIOD_NS * 7)
    assert rig.app._tick_count == ticks + 2 and len(rig.poses()) == poses + 2
    assert rig.app.sim.t_s == t  # the present state kept


def test_samples_before_the_first_clock_are_judged_when_it_comes():
    """Under use_sim_time a far-future sample that came before any /clock must not start the node."""
    rig = Rig(sim_time=True)
    rig.accel((2**31 - 1) * 10**9)
    rig.accel(0)
    assert rig.app.counts.received == 0  # not judged yet: no clock to judge by
    rig.clock(PERIOD_NS)
    c = rig.app.counts
    assert (c.received, c.rejected_future, c.accepted) == (2, 1, 1)
    for k in range(1, 10):
        rig.accel(k * PERIOD_NS)
        rig.clock((k + 1) * PERIOD_NS)
    assert rig.app.counts.dropped_out_of_order == 0 and len(rig.poses()) == 10
