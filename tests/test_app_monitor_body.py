"""The monitor's tilt for a rigid-body load (issue 14 item 3): the attitude from the rest attitude
(roll, pitch, yaw, tilt against rotations built here with scipy), the WARN above tilt_warn_deg and the
/diagnostics key values."""

from __future__ import annotations

import math

import pytest
from scipy.spatial.transform import Rotation

from multistring_sim.app.monitor import OK, WARN, AlertLimits, Attitude, Report, assess, level_and_message
from multistring_sim.errors import ConfigError
from multistring_sim.physics.kinematics import SupportState
from multistring_sim.physics.model import Mode, Snapshot, StringReading


def _wxyz(R: Rotation) -> tuple[float, float, float, float]:
    x, y, z, w = R.as_quat()
    return (w, x, y, z)


REST = Rotation.from_euler('xyz', [3.0, -4.0, 25.0], degrees=True)  # a rest attitude tilted and turned


def test_the_attitude_is_the_rotation_from_the_rest_attitude_in_its_own_axes():
    # q = q_rest * Rz(yaw) Ry(pitch) Rx(roll) (REP-103 fixed axes of the rest attitude)
    for roll, pitch, yaw in ((7.0, 0.0, 0.0), (0.0, -5.0, 0.0), (4.0, 6.0, 30.0)):
        now = REST * Rotation.from_euler('ZYX', [yaw, pitch, roll], degrees=True)
        a = Attitude.of(_wxyz(REST), _wxyz(now))
        assert math.degrees(a.roll_rad) == pytest.approx(roll, abs=1e-10)
        assert math.degrees(a.pitch_rad) == pytest.approx(pitch, abs=1e-10)
        assert math.degrees(a.yaw_rad) == pytest.approx(yaw, abs=1e-10)
        # the tilt: the angle between the body's z axis now and at rest (a yaw does not tilt)
        z_rest, z_now = REST.apply([0, 0, 1.0]), now.apply([0, 0, 1.0])
        assert a.tilt_rad == pytest.approx(math.acos(min(1.0, float(z_rest @ z_now))), abs=1e-7)
    turned = Attitude.of(_wxyz(REST), _wxyz(REST * Rotation.from_euler('z', 40.0, degrees=True)))
    assert turned.tilt_rad == pytest.approx(0.0, abs=2e-8)


def _snap() -> Snapshot:
    return Snapshot(1.0, (0.0, 0.0, -2.0), (0.0, 0.0, 0.0), (StringReading('s1', 2.0, 0.0, 100.0, True, 100.0),),
                    Mode.REST)


@pytest.mark.parametrize(('tilt_deg', 'level'), [(9.0, OK), (11.0, WARN)])
def test_a_tilt_above_tilt_warn_deg_warns(tilt_deg, level):
    now = REST * Rotation.from_euler('x', tilt_deg, degrees=True)
    att = Attitude.of(_wxyz(REST), _wxyz(now))
    limits = AlertLimits(tilt_warn_deg=10.0)
    errors, warns, mode, _ = assess(_snap(), 1.0, (0.0, 0.0, -2.0), limits, {'s1': 100.0}, attitude=att)
    assert level_and_message(errors, warns)[0] == level and mode == 'rest'
    if level == WARN:
        assert warns == (f'tilt {tilt_deg:.2f} deg > tilt_warn_deg 10 (roll {tilt_deg:.2f}, pitch 0.00 deg)',)


def test_the_attitude_reaches_the_diagnostics_key_values():
    att = Attitude.of(_wxyz(REST), _wxyz(REST * Rotation.from_euler('ZYX', [10.0, 2.0, 3.0], degrees=True)))
    r = Report(1.0, _snap(), SupportState(), 1.0, 0.1, {'s1': 100.0}, {'s1': 100.0}, 'rest', 0.0, (), (), 'none', 0,
               attitude=att, tilt_warn_deg=7.5)
    values = dict(r.values())
    assert float(values['roll_deg']) == pytest.approx(3.0, abs=1e-10)
    assert float(values['pitch_deg']) == pytest.approx(2.0, abs=1e-10)
    assert float(values['yaw_deg']) == pytest.approx(10.0, abs=1e-10)
    assert float(values['tilt_deg']) == pytest.approx(math.degrees(att.tilt_rad), rel=1e-15)
    assert values['tilt_warn_deg'] == '7.5'
    point = Report(1.0, _snap(), SupportState(), 1.0, 0.1, {'s1': 100.0}, {'s1': 100.0}, 'rest', 0.0, (), (), 'none',
                   0)
    assert 'tilt_deg' not in dict(point.values())  # a point load has no attitude


def test_tilt_warn_deg_is_refused_out_of_range():
    for bad in (-1.0, 181.0, math.nan, True):
        with pytest.raises(ConfigError, match='tilt_warn_deg'):
            AlertLimits(tilt_warn_deg=bad)


def test_the_water_at_the_load_reaches_the_diagnostics_key_values():
    import dataclasses

    from multistring_sim.motion.water import NodeWaterReading
    water = NodeWaterReading(0.25, 0.4, 0.3, (10.0, -2.0, 5000.0), (0.0, 0.0, 800.0), 120.0, 4800.0, (1.0, 0.0, 0.0),
                             (0.0, 0.0, -1.75), (0.0, 0.0, 1.0))
    snap = dataclasses.replace(_snap(), water=water)
    r = Report(1.0, snap, SupportState(), 1.0, 0.1, {'s1': 100.0}, {'s1': 100.0}, 'rest', 0.0, (), (), 'none', 0)
    values = dict(r.values())
    assert values['water_elevation_m'] == '0.25' and values['water_submergence_m'] == '0.4'
    assert values['submerged_fraction'] == '0.3'
    assert (values['hydro_force_n.x'], values['hydro_force_n.y'], values['hydro_force_n.z']) == ('10.0', '-2.0',
                                                                                                  '5000.0')
    assert 'water_elevation_m' not in dict(Report(1.0, _snap(), SupportState(), 1.0, 0.1, {}, {}, 'rest', 0.0, (),
                                                   (), 'none', 0).values())
