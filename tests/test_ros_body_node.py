"""The simulator node with a rigid-body load in process (memory transport, lock step):
config/davit_rescue_boat_body.yaml, the rescue boat as a 6 x 2.4 x 1.1 m box (CoG 0.15 m aft and low) on a
fall, a hook and four slings to its bow and stern lifting points.

References: the rest attitude and CoG from app's statics (``ScenarioConfig.body.rest``, solved independently
of the dynamics); at rest the node's ``mass/pose`` and ``/tf`` carry them, ``mass/twist`` no rotation, the
markers a CUBE of the box's dimensions centred on the body frame's origin ``x - R cog`` and each sling from
the hook (its ``/tf`` frame) to its lifting point ``x + R (p - cog)``; a roll acceleration of the support
tilts the boat, and a tilt_warn_deg below that tilt turns /diagnostics WARN naming the tilt.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tests.node_helpers import PERIOD_NS, WARN, Rig

BOAT = str(Path(__file__).resolve().parents[1] / 'config' / 'davit_rescue_boat_body.yaml')


def _rest():
    from multistring_sim.app.scenario import load_scenario
    return load_scenario(BOAT).body


def _rot(q_xyzw):
    from multistring_sim.physics.body import rotation_matrix
    x, y, z, w = q_xyzw
    return rotation_matrix((w, x, y, z))


def test_at_rest_the_node_publishes_the_bodys_rest_pose_tf_and_no_rotation():
    rest = _rest().rest
    rig = Rig({'scenario_file': BOAT}, base={})
    rig.run_accel(PERIOD_NS, 5)
    p = rig.poses()[-1].pose
    assert (p.position.x, p.position.y, p.position.z) == pytest.approx(rest.position_m, abs=1e-9)
    w, x, y, z = rest.orientation_wxyz
    assert (p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w) == pytest.approx((x, y, z, w), abs=1e-9)
    tw = rig.bus.last('/mass/twist').twist.angular
    assert (tw.x, tw.y, tw.z) == pytest.approx((0.0, 0.0, 0.0), abs=1e-9)
    load = rig.bus.last('/tf').transforms[0]
    q = load.transform.rotation
    assert (q.x, q.y, q.z, q.w) == (p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w)
    assert float(rig.last_values()['tilt_deg']) == pytest.approx(0.0, abs=1e-6)


def test_the_markers_draw_the_box_and_each_sling_from_the_hook_to_its_lifting_point():
    body = _rest().spec
    rig = Rig({'scenario_file': BOAT}, base={})
    rig.run_accel(PERIOD_NS, 5)
    pose = rig.poses()[-1].pose
    x = np.array([pose.position.x, pose.position.y, pose.position.z])
    o = pose.orientation
    R = _rot((o.x, o.y, o.z, o.w))
    markers = {(m.ns, m.id): m for m in rig.bus.last('/markers').markers}
    box = markers[('load', 1)]
    assert box.type == box.CUBE and (box.scale.x, box.scale.y, box.scale.z) == (6.0, 2.4, 1.1)
    origin = x - R @ np.array(body.cog_m)
    assert (box.pose.position.x, box.pose.position.y, box.pose.position.z) == pytest.approx(tuple(origin), abs=1e-12)
    hook = next(t for t in rig.bus.last('/tf').transforms if t.child_frame_id == 'support_point_hook')
    h = (hook.transform.translation.x, hook.transform.translation.y, hook.transform.translation.z)
    pts = [(q.x, q.y, q.z) for q in markers[('strings', 0)].points]
    ends = {tuple(round(c, 9) for c in pts[2 * i + 1]) for i in range(1, 5)}
    want = {tuple(round(float(c), 9) for c in x + R @ (np.array(lp.position_m) - np.array(body.cog_m)))
            for lp in body.lifting_points}
    assert ends == want
    assert all(pts[2 * i] == pytest.approx(h, abs=1e-12) for i in range(1, 5))


def test_a_roll_acceleration_tilts_the_boat_and_a_low_tilt_warn_deg_warns():
    rig = Rig({'scenario_file': BOAT, 'tilt_warn_deg': 0.05}, base={})
    for k in range(1, 60):
        rig.accel(k * PERIOD_NS, angular=(0.2, 0.0, 0.0))
        rig.clock(k * PERIOD_NS)
    tilt = float(rig.last_values()['tilt_deg'])
    assert tilt > 0.05
    assert rig.last_level() >= WARN and 'tilt' in rig.last_status().message
    tw = rig.bus.last('/mass/twist').twist.angular
    assert abs(tw.x) > 0.0  # it rotates (relative to the support)
