"""The simulator node runs a rigging network in process (memory transport, lock step): a fall wound
on a winch from the support origin to a hook, two slings from the hook to the point load.

The scenario: fall from (0, 0, 0) on winch w1 (2 m paid out, speed limit 1 m/s, acceleration limit
2 m/s^2), a 20 kg hook, two 1 m slings to a 500 kg load (a point: both slings meet it, vertical).
References computed here: at rest the fall carries (m + m_h) g and each sling m g / 2 (the two
parallel slings share the load equally: the minimum-norm split); the hook hangs at the paid-out
length below the anchor and the load 1 m below it; while the drum accelerates the payout at a,
hook and load accelerate down at a (every string taut), the fall carries (m + m_h)(g - a) and each
sling m (g - a) / 2; the paid-out length is the drive's (tests/test_winch_node.py's ``paid_out``).
"""

from __future__ import annotations

import math

import pytest

from multistring_sim.ros.messages import point_frame_id
from tests.node_helpers import OK, PERIOD_NS, WARN, Rig
from tests.test_winch_node import paid_out

L0, VMAX, ACC, MASS, HOOK, SLING = 2.0, 1.0, 2.0, 500.0, 20.0, 1.0
NETWORK = f"""\
name: hook_on_winch
geometry:
  preset: hook
  fall_anchor_m: [0.0, 0.0, 0.0]
  fall_winch: w1
  hook_mass_kg: {HOOK}
  slings: [{{name: s1, length_m: {SLING}}}, {{name: s2, length_m: {SLING}}}]
mass_kg: {MASS}
strings: {{model: rigid, restitution: 0.0}}
winches:
  - name: w1
    initial_paid_out_m: {L0}
    speed_limit_mps: {VMAX}
    accel_limit_mps2: {ACC}
    commands: [{{t_s: 0.5, speed_mps: 0.2}}]
"""
P_S = PERIOD_NS * 1e-9


@pytest.fixture
def network_file(tmp_path):
    f = tmp_path / 'hook.yaml'
    f.write_text(NETWORK)
    return str(f)


class NetworkRig(Rig):
    """A Rig on the hook network; sim time t = clock - PERIOD_NS (the first sample is stamped PERIOD_NS)."""

    def __init__(self, path, params=None):
        super().__init__({'scenario_file': path, **(params or {})}, base={})
        self.JS = self.node.msg_type('sensor_msgs/msg/JointState')
        self.g = self.app.config.scenario.gravity_mps2

    def command(self, names, speeds):
        self.node.deliver('winch/command', self.JS(name=list(names), velocity=[float(v) for v in speeds]))
        self.node.spin_once()

    def t_s(self, msg):
        return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9 - P_S

    def last(self, topic):
        return self.bus.last(topic)


def _xyz(v):
    return (v.x, v.y, v.z)


def test_the_node_runs_a_hook_network_at_rest_with_the_statics_of_the_two_levels(network_file):
    rig = NetworkRig(network_file)
    rig.run_accel(PERIOD_NS, 10)
    g = rig.g
    st = rig.last('/strings/state')
    assert st.name == ['fall', 's1', 's2']
    assert st.position == pytest.approx([L0, SLING, SLING], rel=1e-12)
    assert st.effort == pytest.approx([(MASS + HOOK) * g, MASS * g / 2, MASS * g / 2], rel=1e-12)
    assert _xyz(rig.poses()[-1].pose.position) == pytest.approx((0.0, 0.0, -(L0 + SLING)), abs=1e-12)
    w = rig.last('/winch/state')
    assert (w.name, w.position, w.velocity) == (['w1'], [L0], [0.0])
    assert w.effort == pytest.approx([(MASS + HOOK) * g], rel=1e-12)
    assert rig.last_level() == OK, rig.last_status().message


def test_the_scenario_files_winch_profile_is_left_to_the_offline_tools(network_file):
    """The node's winch follows winch/command only: the file's profile (pay out at 0.5 s) is not run."""
    rig = NetworkRig(network_file)
    rig.run_accel(PERIOD_NS, 80)  # to t = 0.79 s, past the profile's 0.5 s
    assert rig.app.config.scenario.winch_commands == ()
    assert rig.last('/winch/state').position == [L0]


def test_winch_command_lowers_hook_and_load_with_the_drive_and_the_strings_carry_m_g_minus_a(network_file):
    rig = NetworkRig(network_file)
    g = rig.g
    rig.run_accel(PERIOD_NS, 5)  # t = 0 .. 0.04 s
    rig.command(['w1'], [0.8])   # received at the clock 0.05 s: t0 = 0.04 s; accelerating until 0.44 s
    rig.run_accel(6 * PERIOD_NS, 44)  # to t = 0.48 s, inside the 0.5 s command timeout
    winch = {round(rig.t_s(m), 6): m for m in rig.bus.messages('/winch/state')}
    strings = {round(rig.t_s(m), 6): m for m in rig.bus.messages('/strings/state')}
    tf = {round(rig.t_s(m.transforms[0]), 6): m for m in rig.bus.messages('/tf')}
    checked = 0
    for t, m in winch.items():
        if t <= 0.04 + 1e-9:
            continue
        L = paid_out(t, 0.04, 0.8, a=ACC, L=L0)
        assert m.position[0] == pytest.approx(L, rel=1e-12)
        load, hook = tf[t].transforms
        assert hook.child_frame_id == point_frame_id('support', 'hook')
        assert _xyz(hook.transform.translation) == pytest.approx((0.0, 0.0, -L), abs=1e-9)
        assert _xyz(load.transform.translation) == pytest.approx((0.0, 0.0, -L - SLING), abs=1e-9)
        if abs(t - 0.44) > 1e-6:  # not at the end of the acceleration itself
            a = ACC if t < 0.44 else 0.0
            assert strings[t].effort == pytest.approx(
                [(MASS + HOOK) * (g - a), MASS * (g - a) / 2, MASS * (g - a) / 2], rel=1e-9)
            checked += 1
    assert checked == 43


def test_tf_has_the_load_and_every_free_point_and_tf_static_only_the_anchored_strings(network_file):
    rig = NetworkRig(network_file)
    rig.run_accel(PERIOD_NS, 3)
    static = rig.last('/tf_static')
    assert [t.child_frame_id for t in static.transforms] == ['support_anchor_fall']
    tf = rig.last('/tf').transforms
    assert [t.child_frame_id for t in tf] == ['load', 'support_point_hook']
    for t in tf:
        assert t.header.frame_id == 'support'
        q = t.transform.rotation
        assert (q.x, q.y, q.z, q.w) == (0.0, 0.0, 0.0, 1.0)  # a point load and a hook: the support's axes
    assert _xyz(tf[1].transform.translation) == pytest.approx((0.0, 0.0, -L0), abs=1e-12)


def test_each_wrench_is_the_strings_pull_on_its_upper_end(network_file):
    """The fall pulls its anchor down with (m + m_h) g; a sling pulls the hook (not an anchor) down with m g / 2."""
    rig = NetworkRig(network_file)
    rig.run_accel(PERIOD_NS, 3)
    g = rig.g
    fall = rig.last('/strings/fall/wrench').wrench
    sling = rig.last('/strings/s1/wrench').wrench
    assert _xyz(fall.force) == pytest.approx((0.0, 0.0, -(MASS + HOOK) * g), rel=1e-12)
    assert _xyz(sling.force) == pytest.approx((0.0, 0.0, -MASS * g / 2), rel=1e-12)
    assert _xyz(fall.torque) == (0.0, 0.0, 0.0)


def test_markers_draw_every_string_between_its_ends_and_the_hook(network_file):
    rig = NetworkRig(network_file)
    rig.run_accel(PERIOD_NS, 3)
    markers = {(m.ns, m.id): m for m in rig.last('/markers').markers}
    lines = markers[('strings', 0)]
    ends = [c for p in lines.points for c in _xyz(p)]
    hook, load = (0.0, 0.0, -L0), (0.0, 0.0, -L0 - SLING)
    assert ends == pytest.approx([*(0.0, 0.0, 0.0), *hook, *hook, *load, *hook, *load], abs=1e-12)
    assert _xyz(markers[('points', 2)].pose.position) == pytest.approx(hook, abs=1e-12)
    assert markers[('points', 2)].type == markers[('points', 2)].SPHERE
    assert _xyz(markers[('load', 1)].pose.position) == pytest.approx(load, abs=1e-12)


def test_a_network_slower_than_its_clock_warns_then_reanchors_and_keeps_its_memory_bounded(network_file):
    """Clock steps of 0.3 s with a tick budget far below one chunk: each tick integrates exactly one
    chunk (two publish periods) and says how far behind it is (WARN); once behind by more than
    catch_up_limit_s the node re-anchors (skips to the newest sample, WARN) instead of integrating the
    gap, so the held support samples stay bounded and the simulation goes on."""
    rig = NetworkRig(network_file, {'tick_budget_s': 1e-6, 'catch_up_limit_s': 1.0})
    rig.run_accel(PERIOD_NS, 3)
    chunk_s = 2 * P_S
    sim_times, held, messages = [], [], []
    for k in range(1, 25):
        t = 3 * PERIOD_NS + k * 300_000_000
        rig.accel(t)
        rig.clock(t)
        v = rig.last_values()
        sim_times.append(float(v['sim_time_s']))
        held.append(len(rig.app.support))
        messages.append(rig.last_status().message)
    steps = [b - a for a, b in zip(sim_times, sim_times[1:], strict=False)]
    behind = [m for m in messages if 'behind the clock' in m]
    assert behind and all(rig.last_status().level >= WARN for _ in behind)
    assert any(s == pytest.approx(chunk_s, abs=1e-9) for s in steps), steps  # one chunk per tick while behind
    assert rig.app.reanchors >= 3 and any('re-anchored' in m for m in messages)
    assert max(held) <= 8, held  # samples of at most catch_up_limit_s (4 at 0.3 s) plus the newest
    assert rig.app.restarts == 0 and not rig.app._failure
    assert math.isfinite(sim_times[-1]) and sim_times[-1] > 6.0  # it went on with the input's time line



def test_tilt_warn_deg_is_a_live_parameter_range_checked_and_reaches_the_monitor(network_file):
    from multistring_sim.errors import ConfigError
    rig = NetworkRig(network_file)
    rig.run_accel(PERIOD_NS, 2)
    assert rig.app.monitor.limits.tilt_warn_deg == 10.0  # the schema's default
    rig.node.set_parameters({'tilt_warn_deg': 4.5})
    assert rig.app.monitor.limits.tilt_warn_deg == 4.5
    with pytest.raises(ConfigError, match='tilt_warn_deg'):
        rig.node.set_parameters({'tilt_warn_deg': 180.5})
    assert rig.app.monitor.limits.tilt_warn_deg == 4.5
    with pytest.raises(ConfigError, match='tilt_warn_deg'):
        NetworkRig(network_file, {'tilt_warn_deg': -1.0})
