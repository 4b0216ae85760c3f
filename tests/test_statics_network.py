"""Statics and the stability margin of a rigging network (physics/statics.py): a fall from an anchor to
a hook of mass m_h, slings from the hook to points on the load, against the two-level statics computed
here independently (the fall carries what hangs below it; the slings are the load's own statics)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from multistring_sim.errors import ConfigError
from multistring_sim.physics.geometry import custom, four_string
from multistring_sim.physics.kinematics import SupportState
from multistring_sim.physics.statics import (
    Network,
    margin_report,
    network_margin_report,
    network_of,
    network_quasi_static,
    network_static_tensions,
)

G = 9.81
EPS = np.finfo(float).eps


def hook_network(anchor, fall_m, hook_kg, load_kg, slings):
    """The hook network at rest: hook straight below the anchor, the load's reference point at the
    lowest point the slings let it reach (custom geometry with the sling points seen from the hook)."""
    hook = np.array(anchor, float) - np.array([0.0, 0.0, fall_m])
    rel = custom([n for n, _, _ in slings], [list(hook - np.array(o, float)) for _, o, _ in slings],
                 [L for _, _, L in slings])
    load = rel.rest_point_m
    zero = (0.0, 0.0, 0.0)
    return Network(points=('load', 'hook'), masses_kg=(load_kg, hook_kg), positions_m=(load, tuple(hook)),
                   anchors_m=(tuple(anchor),), names=('fall', *[n for n, _, _ in slings]),
                   ends=((-1, 1), *[(1, 0)] * len(slings)),
                   offsets_m=((zero, zero), *[(zero, tuple(o)) for _, o, _ in slings]),
                   rest_lengths_m=(fall_m, *[L for _, _, L in slings]))


def _all_dirs(net):
    load, hook = np.array(net.positions_m[0]), np.array(net.positions_m[1])
    out = []
    for s in range(1, len(net.names)):
        d = hook - (load + np.array(net.offsets_m[s][1]))
        out.append(d / np.linalg.norm(d))
    return out


SYMMETRIC = [('s1', (1.0, -0.5, 0.0), 1.5), ('s2', (-1.0, -0.5, 0.0), 1.5), ('s3', (-1.0, 0.5, 0.0), 1.5),
             ('s4', (1.0, 0.5, 0.0), 1.5)]
_HOOK_REL = np.array([0.1, -0.05, 1.4])  # the hook above the load's reference point, inside the sling points
_SKEWED_POINTS = [('s1', (1.2, -0.4, 0.1)), ('s2', (-0.9, -0.6, 0.0)), ('s3', (-1.1, 0.5, -0.05)),
                  ('s4', (0.8, 0.7, 0.0))]
#: Unequal slings, every one taut at rest (their lengths the distances to the hook above their hull).
SKEWED = [(n, o, float(np.linalg.norm(_HOOK_REL - np.array(o)))) for n, o in _SKEWED_POINTS]
#: Unequal slings of which only some are taut at the lowest point.
UNEVEN = [('s1', (1.2, -0.4, 0.1), 1.7), ('s2', (-0.9, -0.6, 0.0), 1.5), ('s3', (-1.1, 0.5, -0.05), 1.6),
          ('s4', (0.8, 0.7, 0.0), 1.4)]


def two_level(net: Network, f_load, f_hook):
    """Independent statics: the load's slings by their own minimum-norm solve (numpy lstsq on the 3 x 4
    directions, load to hook end), the fall from the hook's balance (the fall's direction times T_f
    equals the hook's required force plus what the slings pull down)."""
    load, hook = np.array(net.positions_m[0]), np.array(net.positions_m[1])
    dirs, taut = [], []
    for s in range(1, len(net.names)):
        end = load + np.array(net.offsets_m[s][1])
        d = hook - end
        if np.linalg.norm(d) >= net.rest_lengths_m[s] - 1e-9:  # slack slings carry nothing
            dirs.append(d / np.linalg.norm(d))
            taut.append(s - 1)
    U = np.array(dirs).T
    t_slings = np.zeros(len(net.names) - 1)
    t_slings[taut] = np.linalg.lstsq(U, f_load, rcond=None)[0]
    U = np.array([d if i in taut else np.zeros(3) for i, d in enumerate(_all_dirs(net))]).T
    down = f_hook + U @ t_slings  # the slings pull the hook towards the load: -U T
    u_f = np.array(net.anchors_m[0]) - hook
    u_f /= np.linalg.norm(u_f)
    t_fall = float(u_f @ down)
    return t_fall, t_slings, float(np.linalg.norm(down - u_f * t_fall))


@pytest.mark.parametrize('slings', [SYMMETRIC, SKEWED, UNEVEN])
def test_hook_at_rest_fall_carries_m_plus_mh_g_and_slings_the_two_level_statics(slings) -> None:
    m, mh = 1500.0, 35.0
    net = hook_network((0.3, -0.2, 0.0), 4.0, mh, m, slings)
    t = network_static_tensions(net, G)
    t_fall, t_slings, leftover = two_level(net, np.array([0.0, 0.0, m * G]), np.array([0.0, 0.0, mh * G]))
    assert leftover <= 1e-12 * m * G
    assert t[0] == pytest.approx((m + mh) * G, rel=1e-13)
    assert t_fall == pytest.approx((m + mh) * G, rel=1e-13)
    np.testing.assert_allclose(t[1:], t_slings, rtol=0, atol=64 * EPS * m * G)
    if slings is SYMMETRIC:  # by symmetry T = m g / (4 cos beta), beta the slings' angle from the vertical
        d = np.array(net.positions_m[1]) - (np.array(net.positions_m[0]) + np.array(slings[0][1]))
        cos_beta = d[2] / np.linalg.norm(d)
        np.testing.assert_allclose(t[1:], m * G / (4.0 * cos_beta), rtol=1e-13)


@pytest.mark.parametrize(('xdd', 'ydd', 'zdd'), [(0.0, 0.0, 2.0), (1.5, 0.0, 0.0), (0.7, -0.4, -3.0)])
def test_hook_under_a_support_acceleration_matches_the_two_level_statics(xdd, ydd, zdd) -> None:
    m, mh = 800.0, 20.0
    net = hook_network((0.0, 0.0, 0.0), 3.0, mh, m, SKEWED)
    state = SupportState(linear_accel_mps2=(xdd, ydd, zdd), gravity_mps2=(0.0, 0.0, -G))
    f_app = np.array([-xdd, -ydd, -G - zdd])  # no rotation: the same at every point
    t, residual = network_quasi_static(net, state)
    t_fall, t_slings, leftover = two_level(net, -m * f_app, -mh * f_app)
    # a horizontal acceleration pulls the hook off the vertical: the vertical fall cannot balance it.
    # Then the least squares (mass-weighted) leaves a common unbalanced acceleration alpha on both
    # masses: r_p = m_p alpha with (m + m_h) alpha = the hook's leftover, and the slings carry the load's
    # statics under f_app + alpha (U T = F_l - m alpha).
    assert t[0] == pytest.approx(t_fall, rel=1e-12)
    alpha = (residual[:3] + residual[3:]) / (m + mh)
    assert np.linalg.norm(residual[:3] + residual[3:]) == pytest.approx(leftover, abs=1e-9 * m * G)
    np.testing.assert_allclose(residual.reshape(2, 3), [m * alpha, mh * alpha], rtol=0, atol=1e-9 * m * G)
    _, t_slings_alpha, _ = two_level(net, -m * (f_app + alpha), -mh * (f_app + alpha))
    np.testing.assert_allclose(t[1:], t_slings_alpha, rtol=0, atol=64 * EPS * m * (G + 4.0))
    if xdd == ydd == 0.0:
        assert leftover <= 1e-12 * m * G
        np.testing.assert_allclose(t[1:], t_slings, rtol=0, atol=64 * EPS * m * (G + 4.0))


def test_hook_margin_is_one_at_rest_and_one_minus_a_over_g_for_a_winch_accelerating_the_payout() -> None:
    m, mh = 1500.0, 35.0
    net = hook_network((0.0, 0.0, 0.0), 4.0, mh, m, SYMMETRIC)
    assert network_margin_report(net, SupportState()).margin == pytest.approx(1.0, abs=1e-14)
    for a in (0.5, 3.0, 9.0, 12.0):
        # payout at L'' = a moves the hook and the load down at a: the fall carries (m + m_h)(g - a)
        acc = np.tile([0.0, 0.0, -a], 2)
        r = network_margin_report(net, SupportState(), acc)
        assert r.tensions_n[0] == pytest.approx((m + mh) * (G - a), rel=1e-12)
        assert r.margin == pytest.approx(1.0 - a / G, rel=1e-12)
        assert r.balanced


def test_hook_under_lateral_acceleration_swings_about_the_fall_anchor() -> None:
    # One anchor: the whole rig (fall, hook, slings, load) turns about it into the apparent gravity
    # (2, 0, -g): every tension times sqrt(g^2 + 4) / g, the fall (m + m_h) sqrt(g^2 + 4).
    m, mh = 1000.0, 50.0
    net = hook_network((0.0, 0.0, 0.0), 2.0, mh, m, SYMMETRIC)
    r = network_margin_report(net, SupportState(linear_accel_mps2=(2.0, 0.0, 0.0)))
    assert r.swung and r.balanced
    k = math.sqrt(G * G + 4.0) / G
    assert r.margin == pytest.approx(k, rel=1e-12)
    assert r.tensions_n == pytest.approx([t * k for t in network_static_tensions(net, G)], rel=1e-12)
    assert r.tension('fall') == pytest.approx((m + mh) * math.sqrt(G * G + 4.0), rel=1e-12)


def test_single_load_network_is_the_geometry_statics_bit_for_bit() -> None:
    geo = four_string(2.0, 2.0, 1.0)
    state = SupportState(linear_accel_mps2=(2.0, -1.0, 0.5), gravity_mps2=(0.0, 0.3, -G))
    a = margin_report(geo, 3.0, state)
    b = network_margin_report(network_of(geo, 3.0), state)
    assert a == b


def test_a_slack_sling_at_rest_carries_nothing_and_is_outside_the_margin() -> None:
    slings = [*SYMMETRIC, ('spare', (0.0, 0.0, 0.0), 3.0)]  # longer than the hook is above the load
    net = hook_network((0.0, 0.0, 0.0), 2.0, 10.0, 100.0, slings)
    t = network_static_tensions(net, G)
    assert t[-1] == 0.0
    r = network_margin_report(net, SupportState())
    assert r.margin == pytest.approx(1.0, abs=1e-14)


@pytest.mark.parametrize(('field', 'value', 'key'), [
    ('masses_kg', (1.0, -2.0), 'mass_kg'),
    ('masses_kg', (1.0, math.nan), 'mass_kg'),
    ('ends', ((-1, 1), (1, 1), (1, 0), (1, 0), (1, 0)), 'network.strings.s1'),
    ('ends', ((-1, 1), (-1, -1), (1, 0), (1, 0), (1, 0)), 'network.strings.s1'),
    ('ends', ((-1, 5), (1, 0), (1, 0), (1, 0), (1, 0)), 'network.strings.fall'),
])
def test_a_network_with_a_bad_mass_or_end_is_refused_by_name(field, value, key) -> None:
    net = hook_network((0.0, 0.0, 0.0), 2.0, 10.0, 100.0, SYMMETRIC)
    fields = {f: getattr(net, f) for f in Network.__dataclass_fields__}
    fields[field] = value
    with pytest.raises(ConfigError) as err:
        Network(**fields)
    assert err.value.key == key


def test_point_accelerations_of_the_wrong_shape_or_not_finite_are_refused() -> None:
    net = hook_network((0.0, 0.0, 0.0), 2.0, 10.0, 100.0, SYMMETRIC)
    for bad in (np.zeros(3), np.array([0.0, 0.0, math.nan, 0.0, 0.0, 0.0])):
        with pytest.raises(ConfigError) as err:
            network_margin_report(net, SupportState(), bad)
        assert err.value.key == 'point_accels_mps2'


def test_a_swung_hook_rig_in_a_turning_frame_takes_the_resultant_apparent_gravity() -> None:
    # The frame pitches (rate and acceleration): the Euler and centripetal terms differ at the hook and at
    # the load; the swung rig carries the resultant of the required forces shared by mass (module doc):
    # margin |sum_p m_p (-f_app(x_p))| / (M g), every tension times that.
    m, mh = 1000.0, 50.0
    net = hook_network((0.0, 0.0, 0.0), 2.0, mh, m, SYMMETRIC)
    state = SupportState(linear_accel_mps2=(0.7, -0.3, 0.2), angular_velocity_rps=(0.05, 0.3, 0.0),
                         angular_accel_rps2=(0.0, 0.2, 0.1))
    F = sum(-mp * np.array(state.apparent_accel_mps2(x, (0.0, 0.0, 0.0)))
            for mp, x in zip(net.masses_kg, net.positions_m, strict=True))
    k = float(np.linalg.norm(F)) / ((m + mh) * G)
    r = network_margin_report(net, state)
    assert r.swung and r.balanced
    assert r.margin == pytest.approx(k, rel=1e-12)
    assert r.tensions_n == pytest.approx([t * k for t in network_static_tensions(net, G)], rel=1e-11)
