"""Irregular sea: JONSWAP spectrum, seeded realisation, RAO table, kinematics at a lever arm."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp
from scipy.optimize import minimize_scalar
from scipy.signal import welch

from multistring_sim.errors import ConfigError
from multistring_sim.motion.profiles import build_support
from multistring_sim.motion.rao import SHIPPED_TABLES, RaoTable
from multistring_sim.motion.spectrum import Jonswap, WaveRealisation, spreading_density

G = 9.81
SEA = {'profile': 'irregular_sea', 'hs_m': 2.5, 'tp_s': 9.0, 'heading_deg': 150.0, 'seed': 7,
       'lever_arm_m': [-15.0, 5.5, 9.0]}


@pytest.mark.parametrize('gamma', [1.0, 2.0, 3.3, 7.0])
def test_jonswap_zeroth_moment_gives_back_hs(gamma):
    s = Jonswap(3.0, 10.0, gamma)
    assert 4.0 * math.sqrt(s.moment(0)) == pytest.approx(3.0, rel=1e-10)


def test_jonswap_normaliser_is_close_to_dnv_approximation():
    # DNV-RP-C205: A_gamma ~ 1 - 0.287 ln(gamma), "approximately"; ours is exact by quadrature
    s = Jonswap(3.0, 10.0, 3.3)
    assert s.a_gamma == pytest.approx(1.0 - 0.287 * math.log(3.3), rel=5e-3)


@pytest.mark.parametrize(('tp', 'gamma'), [(6.0, 1.0), (9.0, 3.3), (13.0, 5.0)])
def test_jonswap_peak_is_at_tp(tp, gamma):
    s = Jonswap(2.0, tp, gamma)
    wp = 2 * math.pi / tp
    res = minimize_scalar(lambda w: -s.density(w), bounds=(0.7 * wp, 1.3 * wp), method='bounded',
                          options={'xatol': 1e-10})
    assert res.x == pytest.approx(wp, rel=1e-7)


def test_realisation_m0_is_the_spectrum_in_its_band():
    s = Jonswap(2.5, 9.0, 3.3)
    r = WaveRealisation(s, seed=3)
    band = s.band_m0_m2(r.omega_lo_rps, r.omega_hi_rps)
    assert r.m0_m2 == pytest.approx(band, rel=1e-12)
    # the default band [0.4, 8] wp leaves out under 1e-3 of m0 (PM tail: 1 - exp(-1.25 / 8**4))
    assert 0.0 <= 1.0 - r.m0_m2 / s.m0_m2 < 1e-3


@pytest.mark.parametrize(('seed', 'duration_s'), [(11, 10800.0), (12, 1800.0), (13, 3600.0)])
def test_realisation_record_gives_back_hs_within_its_sampling_tolerance(seed, duration_s):
    s = Jonswap(2.5, 9.0, 3.3)
    r = WaveRealisation(s, seed=seed)
    t = np.arange(0.0, duration_s, 0.25)
    m0_hat = float(np.mean(r.elevation_m(t) ** 2))
    sd = r.sampling_sd_of_m0(duration_s)
    # 4 standard deviations (over the random phases) of the estimate from a record this long
    assert abs(m0_hat - r.m0_m2) <= 4.0 * sd
    hs_hat = 4.0 * math.sqrt(m0_hat)
    # dHs/Hs = dm0 / (2 m0), plus the band's loss (< 1e-3 of m0, see above)
    assert abs(hs_hat - 2.5) / 2.5 <= 2.0 * sd / r.m0_m2 + 5e-4


def test_sampling_tolerance_tends_to_the_gaussian_one_for_short_records():
    r = WaveRealisation(Jonswap(2.5, 9.0, 3.3), seed=1, n_frequencies=8192)
    # 2 pi / bin width ~ 9700 s: a 300 s record cannot resolve the harmonics, and the realisation
    # behaves like a Gaussian sea; the Gaussian formula drops terms of order Tp / T = 3 %
    assert r.sampling_sd_of_m0(300.0) == pytest.approx(r.gaussian_sampling_sd_of_m0(300.0), rel=0.05)


def test_realisation_peak_lies_at_tp():
    s = Jonswap(2.5, 9.0, 3.3)
    r = WaveRealisation(s, seed=5)
    wp = s.omega_p_rps
    bin_w = (r.omega_hi_rps - r.omega_lo_rps) / r.n_frequencies
    # the largest harmonic sits in the bin holding wp or in its neighbour
    assert abs(r.omega_rps[np.argmax(r.amplitude_m)] - wp) <= 1.5 * bin_w
    # and a Welch estimate of a 3 h record peaks where the spectrum is within 20 % of its peak
    fs = 4.0
    t = np.arange(0.0, 3 * 3600.0, 1 / fs)
    f, p = welch(r.elevation_m(t), fs=fs, nperseg=8192)
    w_hat = 2 * math.pi * f[np.argmax(p)]
    assert s.density(w_hat) >= 0.8 * s.density(wp)


def test_same_seed_gives_identical_series_and_another_seed_does_not():
    a, b = build_support(SEA, G), build_support(SEA, G)
    c = build_support({**SEA, 'seed': 8}, G)
    ts = np.linspace(0.0, 600.0, 97)
    sa = [a.state(float(t)) for t in ts]
    assert sa == [b.state(float(t)) for t in ts]
    assert sa != [c.state(float(t)) for t in ts]


def test_irregular_support_acceleration_integrates_twice_to_the_displacement():
    src = build_support(SEA, G)

    def rhs(t, y):
        k = src.kinematics(t)
        return np.concatenate([y[3:], np.array(k.rotation) @ np.array(k.support.linear_accel_mps2)])

    k0 = src.kinematics(0.0)
    t1 = 60.0
    sol = solve_ivp(rhs, (0.0, t1), np.array([*k0.position_m, *k0.velocity_mps]), method='DOP853',
                    rtol=1e-12, atol=1e-12)
    k1 = src.kinematics(t1)
    # DOP853 at 1e-12 over ~7 peak periods: global error well below 1e-8 m
    np.testing.assert_allclose(sol.y[:3, -1], k1.position_m, atol=1e-8, rtol=0)


def _table_rows(path: Path) -> list[list[str]]:
    lines = [ln for ln in path.read_text().splitlines() if ln and not ln.startswith('#')]
    return list(csv.reader(lines))


def test_regular_wave_through_rao_integrates_twice_to_the_rao_displacement():
    # a grid point of the shipped table: no interpolation, RAO straight from the CSV
    w, heading, a, eps = 0.70, 120.0, 1.2, math.radians(25.0)
    period = 2 * math.pi / w
    rows = _table_rows(SHIPPED_TABLES['davit_vessel'])[1:]
    rao = {r[2]: (float(r[3]), math.radians(float(r[4]))) for r in rows
           if float(r[0]) == w and float(r[1]) == heading}
    src = build_support({'profile': 'regular_wave', 'lever_arm_m': [-15.0, 5.5, 9.0],
                         'wave': {'amplitude_m': a, 'period_s': period, 'heading_deg': heading,
                                  'phase_deg': 25.0}}, G)
    for t in (0.0, 2.0, 5.5):
        q, _, _ = src.dof_motion(t)
        for k, dof in enumerate(('surge', 'sway', 'heave', 'roll', 'pitch', 'yaw')):
            amp, ph = rao[dof]
            scale = math.radians(1.0) if dof in ('roll', 'pitch', 'yaw') else 1.0
            assert q[k] == pytest.approx(a * amp * scale * math.cos(w * t + eps + ph), abs=1e-12)

    def rhs(t, y):
        k = src.kinematics(t)
        return np.concatenate([y[3:], np.array(k.rotation) @ np.array(k.support.linear_accel_mps2)])

    k0 = src.kinematics(0.0)
    sol = solve_ivp(rhs, (0.0, 3 * period), np.array([*k0.position_m, *k0.velocity_mps]),
                    method='DOP853', rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(sol.y[:3, -1], src.kinematics(3 * period).position_m, atol=1e-9, rtol=0)


def test_head_seas_roll_only_when_spread():
    long_crested = build_support({**SEA, 'heading_deg': 180.0}, G)
    spread = build_support({**SEA, 'heading_deg': 180.0, 'spreading_exponent': 4.0}, G)
    ts = np.linspace(0.0, 300.0, 301)
    roll_lc = long_crested.motion.dof_series(ts)[3]
    roll_sp = spread.motion.dof_series(ts)[3]
    # the hull is symmetric and solved on its quarter: its head-sea roll RAO is round-off
    assert np.max(np.abs(roll_lc)) < 1e-12
    assert np.max(np.abs(roll_sp)) > 1e-3


def test_spreading_function_is_normalised():
    for n in (2.0, 4.0, 10.0):
        total = quad(lambda d, n=n: float(spreading_density(np.array([d]), n)[0]),
                     -math.pi / 2, math.pi / 2)[0]
        assert total == pytest.approx(1.0, rel=1e-9)


def test_spread_directions_centre_on_the_mean_heading():
    s = Jonswap(2.0, 8.0)
    r = WaveRealisation(s, seed=2, n_frequencies=4096, mean_direction_rad=1.0, spreading_exponent=4.0)
    d = r.direction_rad - 1.0
    assert np.max(np.abs(d)) <= math.pi / 2
    # E[d] = 0; sd of the mean of 4096 draws with sd ~0.43 rad is ~0.007 rad
    assert abs(np.mean(d)) < 0.03


def test_calm_sea_imu_reads_plus_g_up():
    src = build_support({**SEA, 'hs_m': 0.0}, G)
    sm = src.sample(12.0)
    assert sm.specific_force_mps2 == (0.0, 0.0, G)
    assert sm.orientation_xyzw == (0.0, 0.0, 0.0, 1.0)


def test_irregular_sample_agrees_with_state():
    src = build_support(SEA, G)
    for t in (0.0, 17.0, 333.3):
        st, sm = src.state(t), src.sample(t)
        assert sm.linear_accel_mps2 == st.linear_accel_mps2
        assert sm.angular_velocity_rps == st.angular_velocity_rps
        a, g = st.linear_accel_mps2, st.gravity_mps2
        assert sm.specific_force_mps2 == (a[0] - g[0], a[1] - g[1], a[2] - g[2])


# -- bad input --------------------------------------------------------------------------------

def _write_table(tmp_path: Path, keep, name='t.csv') -> str:
    rows = _table_rows(SHIPPED_TABLES['davit_vessel'])
    out = [rows[0]] + [r for r in rows[1:] if keep(r)]
    p = tmp_path / name
    p.write_text('\n'.join(','.join(r) for r in out) + '\n')
    return str(p)


@pytest.mark.parametrize(('patch', 'key'), [
    ({'hs_m': -1.0}, 'support.hs_m'),
    ({'hs_m': float('nan')}, 'support.hs_m'),
    ({'tp_s': 100.0}, 'support.tp_s'),
    ({'tp_s': 0.5}, 'support.tp_s'),
    ({'tp_s': -3.0}, 'support.tp_s'),
    ({'gamma': 0.5}, 'support.gamma'),
    ({'seed': -1}, 'support.seed'),
    ({'seed': 1.5}, 'support.seed'),
    ({'n_frequencies': True}, 'support.n_frequencies'),
    ({'spreading_exponent': 0.0}, 'support.spreading_exponent'),
    ({'rao_table': 'no_such_vessel'}, 'support.rao_table'),
    ({'wind_mps': 12.0}, 'support.wind_mps'),
])
def test_bad_irregular_sea_spec_names_the_field(patch, key):
    with pytest.raises(ConfigError) as err:
        build_support({**SEA, **patch}, G)
    assert err.value.key == key


def test_rao_table_with_missing_frequency_is_refused(tmp_path):
    path = _write_table(tmp_path,
                        lambda r: not (float(r[0]) == 0.5 and r[2] == 'roll' and float(r[1]) == 90.0))
    with pytest.raises(ConfigError) as err:
        RaoTable.load(path)
    assert err.value.key == 'support.rao_table'
    assert 'no row for frequency 0.5 rad/s, heading 90 deg, dof roll' in str(err.value)


def test_heading_outside_rao_table_is_refused(tmp_path):
    path = _write_table(tmp_path, lambda r: float(r[1]) <= 180.0)
    with pytest.raises(ConfigError) as err:
        build_support({**SEA, 'rao_table': path, 'heading_deg': 270.0}, G)
    assert err.value.key == 'support.heading_deg'
    build_support({**SEA, 'rao_table': path, 'heading_deg': 120.0}, G)  # inside: fine


def test_rao_table_too_narrow_for_the_sea_state_is_refused(tmp_path):
    path = _write_table(tmp_path, lambda r: 0.5 <= float(r[0]) <= 0.9)
    with pytest.raises(ConfigError) as err:
        build_support({**SEA, 'rao_table': path}, G)
    assert err.value.key == 'support.rao_table'


@pytest.mark.parametrize(('text', 'fragment'), [
    ('freq,heading,dof,amp,phase\n', 'header'),
    ('frequency_rad_s,heading_deg,dof,amplitude,phase_deg\n0.5,0,heave,x,0\n', 'numbers'),
    ('frequency_rad_s,heading_deg,dof,amplitude,phase_deg\n0.5,0,bob,1,0\n', 'bob'),
    ('frequency_rad_s,heading_deg,dof,amplitude,phase_deg\n0.5,0,heave,-1,0\n', 'amplitude'),
    ('frequency_rad_s,heading_deg,dof,amplitude,phase_deg\n0.5,400,heave,1,0\n', 'heading'),
    ('frequency_rad_s,heading_deg,dof,amplitude,phase_deg\n0.5,0,heave,1,0\n0.5,0,heave,1,0\n', 'repeated'),
    ('frequency_rad_s,heading_deg,dof,amplitude,phase_deg\n0.5,0,heave,nan,0\n', 'finite'),
])
def test_malformed_rao_table_is_refused(text, fragment):
    with pytest.raises(ConfigError) as err:
        RaoTable.parse(text, source='bad.csv')
    assert err.value.key == 'support.rao_table'
    assert fragment in str(err.value)
