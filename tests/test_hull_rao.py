"""Vessel RAOs from a hull (motion/hull_rao.py, cli/rao_cmd.py): geometry and mass in closed form,
the equation of motion on made-up coefficients, the table writer through the reader, the command's
refusals -- and, with Capytaine installed, a box barge's heave RAO against its long-wave limit and
its natural period from its own added mass."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate

from multistring_sim.cli import rao_cmd as rc
from multistring_sim.errors import ConfigError
from multistring_sim.motion import hull_rao as hr
from multistring_sim.motion.rao import RaoTable
from multistring_sim.motion.vessel import DOFS

ROOT = Path(__file__).resolve().parents[1]
RHO, G = hr.RHO_SEAWATER_KGPM3, hr.G_MPS2


def _capytaine():
    cpt = pytest.importorskip('capytaine', reason="Capytaine is not installed (pip install 'multistring_sim[hull]')")
    cpt.set_logging('ERROR')
    return cpt


# -- geometry: closed forms -------------------------------------------------------------------

def test_box_panels_enclose_exactly_its_volume_with_outward_normals():
    hull = hr.HullForm('box', 10.0, 5.0, 2.0)
    verts, quads = hull.panels(1.25)
    assert hr.panel_volume_m3(verts, quads) == pytest.approx(10.0 * 5.0 * 2.0, rel=1e-13)
    c, n, a = hr.face_geometry(verts, quads)
    assert np.all(np.einsum('ij,ij->i', n, c - [0.0, 0.0, -1.0]) > 0.0)   # convex: out of the centre
    assert a.sum() == pytest.approx(10 * 5 + 2 * (10 + 5) * 2, rel=1e-13)  # bottom + sides, no lid
    assert np.all(c[:, 2] < 0.0)


@pytest.mark.parametrize(('a', 'b'), [(2.0, 2.0), (3.0, 4.0), (1.5, 6.0)])
def test_monohull_closed_forms_match_quadrature_of_its_half_breadth(a, b):
    hull = hr.HullForm('monohull', 50.0, 12.0, 4.0, a, b)
    L, T = hull.length_m, hull.draft_m

    def y(x, z):
        return float(hull.half_breadth_m(np.array(x), np.array(z)))
    vol = 2 * integrate.dblquad(y, -T, 0.0, -L / 2, L / 2, epsabs=1e-10)[0]
    mz = 2 * integrate.dblquad(lambda x, z: z * y(x, z), -T, 0.0, -L / 2, L / 2, epsabs=1e-10)[0]
    aw = 2 * integrate.quad(lambda x: y(x, 0.0), -L / 2, L / 2, epsabs=1e-12)[0]
    it = 2 / 3 * integrate.quad(lambda x: y(x, 0.0) ** 3, -L / 2, L / 2, epsabs=1e-12)[0]
    il = 2 * integrate.quad(lambda x: x * x * y(x, 0.0), -L / 2, L / 2, epsabs=1e-12)[0]
    assert hull.volume_m3 == pytest.approx(vol, rel=1e-8)
    assert hull.kb_m == pytest.approx(T + mz / vol, rel=1e-8)
    assert hull.waterplane_area_m2 == pytest.approx(aw, rel=1e-9)
    assert hull.waterplane_inertia_t_m4 == pytest.approx(it, rel=1e-9)
    assert hull.waterplane_inertia_l_m4 == pytest.approx(il, rel=1e-9)


def test_wigley_panels_converge_to_its_volume_at_second_order():
    """Flat panels on a smooth hull: the volume error falls as h^2 (ratio ~4 per halving)."""
    hull = hr.HullForm('monohull', 50.0, 12.0, 4.0)
    errs = [abs(hr.panel_volume_m3(*hull.panels(h)) - hull.volume_m3) / hull.volume_m3 for h in (2.0, 1.0, 0.5)]
    assert 3.5 < errs[0] / errs[1] < 4.5 and 3.5 < errs[1] / errs[2] < 4.5
    assert errs[2] < 2e-3  # h = T / 8


def test_graded_box_panels_hold_its_volume_and_grow_with_depth_as_the_wave_decays():
    """Rows of panels of size h_s exp(k d / 2) (d the depth of the row's top), at most the deep size: the
    box's flat faces are covered exactly (volume and area to round-off) by rows that share no vertices."""
    hull = hr.HullForm('box', 10.0, 5.0, 2.0)
    hs, h, k = 0.3, 1.0, 2.0
    verts, quads = hull.panels(h, hs, k)
    assert hr.panel_volume_m3(verts, quads) == pytest.approx(100.0, rel=1e-13)
    c, n, a = hr.face_geometry(verts, quads)
    assert a.sum() == pytest.approx(10 * 5 + 2 * (10 + 5) * 2, rel=1e-13)
    p = verts[quads]
    edges = np.linalg.norm(p - np.roll(p, 1, axis=1), axis=2).max(axis=1)
    top_depth = -p[:, :, 2].max(axis=1)
    allowed = np.array([hr.graded_panel_m(d, hs, k, h) for d in top_depth])
    assert np.all(edges <= allowed * (1 + 1e-12))
    assert edges[top_depth == 0.0].max() <= hs * (1 + 1e-12)      # the waterline row: the short waves' size
    assert edges[np.abs(n[:, 2] + 1.0) < 1e-12].min() > 0.5 * h   # the bottom, 2 m down: e^2 hs > h, the deep size
    uniform = hull.panels(h)[1].shape[0]
    assert quads.shape[0] < 4 * uniform < hull.panels(hs)[1].shape[0]


def _capytaine_centre(p):
    """Capytaine 3's centre of a quad (a b c d): the two triangles of the diagonal a-c, area-weighted."""
    a, b, c, d = p[:, 0], p[:, 1], p[:, 2], p[:, 3]
    a1 = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)[:, None]
    a2 = 0.5 * np.linalg.norm(np.cross(c - a, d - a), axis=1)[:, None]
    return ((a + b + c) / 3 * a1 + (a + c + d) / 3 * a2) / (a1 + a2)


def test_monohull_quads_are_planar_so_their_mirror_images_are_their_reflections():
    """Capytaine's symmetric mesh reflects the quarter and reverses each quad (split along the other
    diagonal): the reflected panels' centres are the reflections of the quarter's only for planar quads."""
    hull = hr.HullForm('monohull', 50.0, 12.0, 4.0, 3.0, 4.0)
    qv, qq = hull.quarter_panels(1.0, 0.35, 2.5)
    p = qv[qq]
    normal = np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1])
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    off_plane = np.einsum('ij,ikj->ik', normal, p - p.mean(axis=1)[:, None, :])
    assert np.abs(off_plane).max() <= 1e-12 * hull.length_m
    verts, quads = hr.mirror_quarter(qv, qq)
    m = qq.shape[0]
    centres = _capytaine_centre(verts[quads])
    for block, flip in ((1, [1, -1, 1]), (2, [-1, 1, 1]), (3, [-1, -1, 1])):
        np.testing.assert_allclose(centres[block * m:(block + 1) * m], centres[:m] * flip, rtol=0, atol=1e-12)
    # the grading keeps the volume's second-order error of the deep panels: within 1 % at 1 m
    assert hr.panel_volume_m3(verts, quads) == pytest.approx(hull.volume_m3, rel=1e-2)


def test_box_metacentre_is_kb_plus_b2_over_12t():
    hull = hr.HullForm('box', 20.0, 8.0, 2.0)
    assert hull.km_t_m == pytest.approx(1.0 + 64.0 / 24.0, rel=1e-14)


# -- mass -------------------------------------------------------------------------------------

def test_mass_matrix_gives_the_rigid_body_kinetic_energy():
    """v^T M v / 2 = m |u + w x r|^2 / 2 + w^T I_G w / 2 for any (u, w) about the MRP."""
    props = hr.MassProperties(2.5e5, (1.5, -0.4, 0.8), (3.0, 7.0, 7.5))
    M = props.matrix()
    assert np.allclose(M, M.T, rtol=0, atol=1e-9)
    rng = np.random.default_rng(3)
    r = np.array(props.cog_m)
    I_G = props.mass_kg * np.diag(np.array(props.radii_of_gyration_m) ** 2)
    for _ in range(20):
        u, w = rng.normal(size=3), rng.normal(size=3)
        v = np.concatenate([u, w])
        expected = props.mass_kg * np.sum((u + np.cross(w, r)) ** 2) + w @ I_G @ w
        assert v @ M @ v == pytest.approx(expected, rel=1e-12)


def test_a_floating_vessel_weighs_its_displaced_water_with_cog_above_the_centre_of_buoyancy():
    props = hr.mass_properties(400.0, (0.3, 0.0, -1.0), -2.0, 1.7, (2.0, 5.0, 5.0), RHO)
    assert props.mass_kg == RHO * 400.0
    assert props.cog_m == pytest.approx((0.3, 0.0, -0.3), abs=1e-15)


# -- the equation of motion on made-up coefficients --------------------------------------------

def _coefficients(omegas, heads=(0.0, 90.0, 180.0), a33=(2.0e5, -3.0e4), b33=4.0e4, c44=3.0e6):
    w = np.asarray(omegas, dtype=float)
    n, h = w.size, len(heads)
    A = np.zeros((n, 6, 6))
    B = np.zeros((n, 6, 6))
    for k in range(6):
        A[:, k, k] = 1.0e5 * (k + 1)
        B[:, k, k] = 1.0e3 * (k + 1)
    A[:, 2, 2] = a33[0] + a33[1] * w
    B[:, 2, 2] = b33
    B[:, 3, 3] = 0.0
    C = np.zeros((6, 6))
    C[2, 2], C[3, 3], C[4, 4] = 1.0e6, c44, 5.0e7
    F = (np.arange(1, 7)[None, None, :] * (1.0 + 0.5j)) * np.ones((n, h, 1)) * 1e5
    return hr.HydroCoefficients(w, np.asarray(heads, dtype=float), A, B, F, C)


def test_rao_solves_the_equation_of_motion_of_uncoupled_dofs():
    co = _coefficients(np.linspace(0.2, 2.0, 10))
    M = hr.MassProperties(3.0e5, (0.0, 0.0, 0.0), (3.0, 8.0, 8.0)).matrix()
    table = hr.rao_from_coefficients(co, M)
    w = co.omega_rps
    for k in range(6):
        z = -w ** 2 * (M[k, k] + co.added_mass[:, k, k]) + 1j * w * co.damping[:, k, k] + co.stiffness[k, k]
        assert np.allclose(table.rao[k, :, 1], co.excitation[:, 1, k] / z, rtol=1e-13, atol=0)
    assert list(table.headings_deg) == [0.0, 90.0, 180.0, 360.0]      # 360 = 0 added
    assert np.array_equal(table.rao[:, :, 3], table.rao[:, :, 0])


def test_viscous_roll_damping_is_the_given_fraction_of_critical():
    """At the roll natural frequency |X4| C44 / |F4| = 1 / (2 zeta) (potential roll damping set to 0)."""
    M = hr.MassProperties(3.0e5, (0.0, 0.0, 0.0), (3.0, 8.0, 8.0)).matrix()
    probe = _coefficients([1.0])
    i44 = M[3, 3] + probe.added_mass[0, 3, 3]
    wn = math.sqrt(probe.stiffness[3, 3] / i44)
    co = _coefficients([wn])
    x4 = hr.rao_from_coefficients(co, M, roll_damping_ratio=0.1).rao[3, 0, 0]
    assert abs(x4) * co.stiffness[3, 3] / abs(co.excitation[0, 0, 3]) == pytest.approx(1 / (2 * 0.1), rel=1e-12)


def test_natural_period_is_the_fixed_point_of_the_frequency_dependent_added_mass():
    """A33 = a0 + a1 w (exact under linear interpolation): w^2 (m + a0 + a1 w) = C33, a cubic."""
    co = _coefficients(np.linspace(0.2, 3.0, 15))
    M = hr.MassProperties(3.0e5, (0.0, 0.0, 0.0), (3.0, 8.0, 8.0)).matrix()
    a0, a1 = 2.0e5, -3.0e4
    roots = np.roots([a1, M[2, 2] + a0, 0.0, -co.stiffness[2, 2]])
    wn = min(r.real for r in roots if abs(r.imag) < 1e-12 and 0.2 < r.real < 3.0)
    assert hr.natural_period_s(co, M, 'heave') == pytest.approx(2 * math.pi / wn, rel=1e-11)
    assert math.isnan(hr.natural_period_s(co, M, 'yaw'))  # no stiffness, no natural period


def test_the_written_table_reads_back_through_motion_rao():
    co = _coefficients(np.linspace(0.2, 2.0, 7), heads=(0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0))
    M = hr.MassProperties(3.0e5, (0.5, 0.0, -0.5), (3.0, 8.0, 8.0)).matrix()
    table = hr.rao_from_coefficients(co, M, 0.05)
    text = hr.table_text(table, ['made-up coefficients', ''])
    back = RaoTable.parse(text, source='written')
    assert np.array_equal(back.frequencies_rps, table.frequencies_rps)
    assert np.array_equal(back.headings_deg, table.headings_deg)
    assert back.covers_all_headings
    assert np.allclose(back.rao, table.rao, rtol=2e-9, atol=1e-15 * np.abs(table.rao).max())
    assert text.startswith('# made-up coefficients\n#\nfrequency_rad_s,')


# -- the command's refusals (no Capytaine needed: checked before it is imported) ----------------

def _args(*extra: str):
    import argparse
    p = argparse.ArgumentParser()
    rc.register(p.add_subparsers())
    return p.parse_args(['rao', *extra])


BOX = ('--hull', 'box', '--length-m', '20', '--beam-m', '8', '--draft-m', '2', '--out', '/nonexistent/t.csv')


@pytest.mark.parametrize(('changes', 'key', 'value'), [
    ({'--length-m': '-5'}, '--length-m', '-5.0'),
    ({'--length-m': 'nan'}, '--length-m', 'nan'),
    ({'--beam-m': '0'}, '--beam-m', '0.0'),
    ({'--beam-m': '30'}, '--beam-m', '30.0'),
    ({'--draft-m': '0'}, '--draft-m', '0.0'),
    ({'--draft-m': '9'}, '--draft-m', '9.0'),
    ({'--draft-m': None}, '--draft-m', 'None'),
    ({'--kg-m': '4'}, '--kg-m', '4.0'),           # KM = 1 + 64/24 = 3.67 m
    ({'--omega-max': '0.05'}, '--omega-max', '0.05'),
    ({'--omega-step': '0'}, '--omega-step', '0.0'),
    ({'--heading-step-deg': '7'}, '--heading-step-deg', '7.0'),
    ({'--roll-damping-ratio': '1.5'}, '--roll-damping-ratio', '1.5'),
    ({'--waterline-exponent': '0.5', '--hull': 'monohull'}, '--waterline-exponent', '0.5'),
    ({'--mesh': 'hull.stl'}, '--length-m', '20.0'),
    ({'--water-depth-m': '1.5'}, '--water-depth-m', '1.5'),   # shallower than the 2 m draft
    ({'--water-depth-m': 'nan'}, '--water-depth-m', 'nan'),
    ({'--graded-above': '3.5'}, '--graded-above', '3.5'),     # not below --omega-max (3.0)
    ({'--graded-above': '3.0', '--omega-max': '5.0', '--mesh': 'hull.stl', '--length-m': None, '--beam-m': None,
      '--draft-m': None}, '--graded-above', '3.0'),
])
def test_command_refuses_bad_dimensions_naming_the_value(changes, key, value):
    args = dict(zip(BOX[::2], BOX[1::2], strict=True))
    for k, v in changes.items():
        if v is None:
            args.pop(k)
        else:
            args[k] = v
    argv = [x for kv in args.items() for x in kv]
    with pytest.raises(ConfigError) as info:
        rc.compute_table(_args(*argv))
    assert info.value.key == key
    assert repr(info.value.value) == value or str(info.value.value) == value


def test_command_refusal_is_one_line_and_exit_code_2(capsys):
    assert rc.main(['--hull', 'box', '--length-m', '20', '--beam-m', '8', '--draft-m', '-1', '--out', 'x.csv']) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and '--draft-m = -1.0 is invalid' in err


def test_without_capytaine_the_command_says_how_to_install_it(monkeypatch, capsys, tmp_path):
    monkeypatch.setitem(sys.modules, 'capytaine', None)  # import capytaine -> ImportError
    out = tmp_path / 't.csv'
    assert rc.main(['--hull', 'box', '--length-m', '20', '--beam-m', '8', '--draft-m', '2', '--out', str(out)]) == 2
    err = capsys.readouterr().err
    assert "pip install 'multistring_sim[hull]'" in err
    assert not out.exists()


def test_importing_the_package_and_the_command_loads_no_capytaine():
    code = ('import sys, multistring_sim.cli.main as m, multistring_sim.cli.rao_cmd, '
            'multistring_sim.motion.hull_rao, multistring_sim.motion.irregular; m.build_parser(); '
            'bad = sorted(k for k in sys.modules if k.split(".")[0] in ("capytaine", "xarray")); '
            'print(bad); sys.exit(1 if bad else 0)')
    out = subprocess.run([sys.executable, '-c', code], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


# -- with Capytaine -------------------------------------------------------------------------------

BOX_L, BOX_B, BOX_T, BOX_PANEL = 10.0, 5.0, 2.0, 1.25   # 104 panels: each solve takes ~0.1 s


def _box_body(cpt, kg_m=None):
    hull = hr.HullForm('box', BOX_L, BOX_B, BOX_T)
    verts, quads = hull.panels(BOX_PANEL)
    return rc.capytaine_body(verts, quads, kg_m=kg_m, radii_of_gyration_m=None, omega_max_rps=2.0, capytaine=cpt)


def test_box_barge_heave_rao_tends_to_one_at_low_frequency():
    """The box's panels hold its waterplane exactly (C33 = rho g L B to round-off), so what is left at
    low frequency is the long-wave expansion: heave = 1 + O((kL)^2) (the Froude-Krylov force
    rho g A_w (1 - kT) and the diffraction force -w^2 A33 cancel the inertia -w^2 (m + A33) to first
    order in kT); the test takes (kL)^2 as the bound."""
    cpt = _capytaine()
    body, props, K, _info = _box_body(cpt)
    assert K[2, 2] == pytest.approx(RHO * G * BOX_L * BOX_B, rel=1e-12)
    w = np.array([0.02, 0.05])
    co = rc.solve_coefficients(body, K, w, np.array([0.0, 90.0, 180.0]), capytaine=cpt)
    x3 = hr.rao_from_coefficients(co, props.matrix()).rao[2]
    k = w ** 2 / G
    for i in range(w.size):
        assert np.all(np.abs(x3[i] - 1.0) <= (k[i] * BOX_L) ** 2), (w[i], x3[i])


def test_box_barge_follows_the_long_waves_in_every_dof_with_this_packages_phases():
    """Long waves: surge cos(beta) and sway sin(beta) 90 deg behind the elevation, roll k sin(beta)
    (-90 deg) and pitch -k cos(beta) (+90 deg) -- the wave slope, REP-103 signs; bounds 2 kT for the
    horizontal particle motion averaged over the draft, plus 2 (w/w_n)^2 for the rotations."""
    cpt = _capytaine()
    body, props, K, _info = _box_body(cpt, kg_m=1.0)  # CoG at the centre of buoyancy: GM_T = B^2 / 12 T
    w0, heads = 0.05, np.array([0.0, 60.0, 90.0, 180.0])
    co = rc.solve_coefficients(body, K, np.array([w0]), heads, capytaine=cpt)
    M = props.matrix()
    X = hr.rao_from_coefficients(co, M).rao[:, 0, :heads.size]
    k, b = w0 ** 2 / G, np.radians(heads)
    lag = -1j
    horiz = 2 * k * BOX_T
    assert np.all(np.abs(X[0] - np.cos(b) * lag) <= horiz)
    assert np.all(np.abs(X[1] - np.sin(b) * lag) <= horiz)
    for dof, expected in (('roll', np.sin(b) * lag), ('pitch', -np.cos(b) * lag)):
        tn = hr.natural_period_s(co, M, dof)
        bound = horiz + 2 * (w0 * tn / (2 * math.pi)) ** 2
        assert np.all(np.abs(X[DOFS.index(dof)] / k - expected) <= bound), dof


def test_box_barge_heave_rao_peaks_at_the_natural_period_of_its_added_mass():
    """w_n = sqrt(rho g A_w / (m + A33(w_n))), the fixed point iterated on Capytaine's own A33.  A
    damped response peaks off w_n by the first-order shift zeta^2 (w F'/F - 1 - w B'/B) (zeta the
    heave damping ratio, F the heave excitation, B the radiation damping; negative here): the peak
    must lie between w_n (1 + 2 x that shift) and w_n -- a window of ~1.5 % where leaving out the
    added mass would put it 56 % higher."""
    cpt = _capytaine()
    body, props, K, _info = _box_body(cpt)
    m, aw = props.mass_kg, BOX_L * BOX_B
    solver = rc._solver(cpt)

    def a33(w):
        pb = cpt.RadiationProblem(body=body, radiating_dof='Heave', omega=w, rho=RHO, g=G)
        return solver.solve(pb, keep_details=False).added_mass['Heave']
    w = math.sqrt(RHO * G * aw / m)
    for _ in range(60):
        w_next = math.sqrt(RHO * G * aw / (m + a33(w)))
        if abs(w_next - w) <= 1e-9 * w:
            break
        w = w_next
    else:
        pytest.fail('the heave natural frequency fixed point did not converge')
    wn = w_next
    assert 2 * math.pi / wn == pytest.approx(2 * math.pi * math.sqrt((m + a33(wn)) / (RHO * G * aw)), rel=1e-8)

    ws = wn * np.linspace(0.97, 1.01, 9)
    co = rc.solve_coefficients(body, K, ws, np.array([90.0]), capytaine=cpt)
    amp = np.abs(hr.rao_from_coefficients(co, props.matrix()).rao[2, :, 0])
    i = int(np.argmax(amp))
    assert 0 < i < ws.size - 1
    dw = ws[1] - ws[0]
    w_peak = ws[i] + 0.5 * dw * (amp[i - 1] - amp[i + 1]) / (amp[i - 1] - 2 * amp[i] + amp[i + 1])

    j = ws.size * 3 // 4  # ws[j] = wn
    mt, bb = m + co.added_mass[:, 2, 2], co.damping[:, 2, 2]
    ff = np.abs(co.excitation[:, 0, 2])
    zeta = bb[j] / (2 * mt[j] * wn)
    shift = zeta ** 2 * (wn * np.gradient(np.log(ff), ws)[j] - 1 - wn * np.gradient(bb, ws)[j] / bb[j])
    assert shift < 0.0
    assert wn * (1 + 2 * shift) <= w_peak <= wn, (w_peak / wn - 1, shift)


def test_command_writes_a_table_that_motion_rao_loads(tmp_path):
    cpt = _capytaine()
    out = tmp_path / 'box.csv'
    rc_args = ['--hull', 'box', '--length-m', f'{BOX_L:g}', '--beam-m', f'{BOX_B:g}', '--draft-m', f'{BOX_T:g}',
               '--panel-m', f'{BOX_PANEL:g}', '--omega-min', '0.5', '--omega-max', '1.5', '--omega-step', '0.5',
               '--heading-step-deg', '90', '--kg-m', '1', '--roll-damping-ratio', '0.1', '--out', str(out)]
    assert cpt is not None and rc.main(rc_args) == 0
    table = RaoTable.load(str(out))
    assert list(table.frequencies_rps) == [0.5, 1.0, 1.5]
    assert list(table.headings_deg) == [0.0, 90.0, 180.0, 270.0, 360.0]
    assert table.rao.shape == (6, 3, 5) and np.all(np.isfinite(table.rao))
    assert '# computed by multistring-sim rao with Capytaine' in out.read_text(encoding='utf-8')


def _write_gdf(path: Path, verts: np.ndarray, quads: np.ndarray) -> None:
    """WAMIT's GDF: title, ULEN GRAV, ISX ISY, NPAN, then the 4 vertices of each panel."""
    lines = ['hull panels written by tests/test_hull_rao.py', f'1.0 {G}', '0 0', f'{quads.shape[0]}']
    lines += [' '.join(repr(float(c)) for c in verts[i]) for quad in quads for i in quad]
    path.write_text('\n'.join(lines) + '\n', encoding='utf-8')


def test_a_mesh_file_of_the_same_panels_gives_the_same_coefficients_about_its_waterplane_centre(tmp_path):
    """--mesh: the hull is moved so that its waterplane centre is the MRP (here 3 m aft of the file's
    origin); the same panels then give the same BEM coefficients, to the round-off of the shift."""
    cpt = _capytaine()
    hull = hr.HullForm('box', BOX_L, BOX_B, BOX_T)
    verts, quads = hull.panels(BOX_PANEL)
    f = tmp_path / 'box.gdf'
    _write_gdf(f, verts + [3.0, 0.0, 0.0], quads)
    w, heads = np.array([0.8, 1.6]), np.array([30.0, 180.0])
    ref, ref_props = rc.bem_coefficients(verts, quads, kg_m=1.0, radii_of_gyration_m=None, omegas_rps=w,
                                         heads_deg=heads, capytaine=cpt)
    got, props = rc.bem_coefficients(None, None, kg_m=1.0, radii_of_gyration_m=None, omegas_rps=w,
                                     heads_deg=heads, mesh_file=f, capytaine=cpt)
    assert got.info['waterplane_centre_shift_m'] == pytest.approx([3.0, 0.0], abs=1e-12)
    assert props.mass_kg == pytest.approx(ref_props.mass_kg, rel=1e-12)
    for name in ('added_mass', 'damping', 'excitation'):
        a, b = getattr(got, name), getattr(ref, name)
        assert np.abs(a - b).max() <= 1e-8 * np.abs(b).max(), name
    rao_ref = hr.rao_from_coefficients(ref, ref_props.matrix()).rao
    rao_got = hr.rao_from_coefficients(got, props.matrix()).rao
    assert np.abs(rao_got - rao_ref).max() <= 1e-7 * np.abs(rao_ref).max()


def test_a_mesh_file_is_clipped_at_the_waterline(tmp_path):
    """A hull drawn 1 m above the waterline floats on its immersed part only: V = L B T, C33 = rho g L B."""
    cpt = _capytaine()
    tall = hr.HullForm('box', BOX_L, BOX_B, BOX_T + 1.0)
    verts, quads = tall.panels(1.0)            # z nodes -3, -2, -1, 0: the waterline z = 0 after the lift
    f = tmp_path / 'tall.gdf'
    _write_gdf(f, verts + [0.0, 0.0, 1.0], quads)
    body, props, K, info = rc.capytaine_body(None, None, kg_m=1.0, radii_of_gyration_m=None, omega_max_rps=1.0,
                                             mesh_file=f, capytaine=cpt)
    assert info['volume_m3'] == pytest.approx(BOX_L * BOX_B * BOX_T, rel=1e-12)
    assert K[2, 2] == pytest.approx(RHO * G * BOX_L * BOX_B, rel=1e-12)
    assert info['keel_z_m'] == pytest.approx(-BOX_T, abs=1e-12)


def test_capytaine_hydrostatics_of_the_wigley_panels_converge_to_the_closed_forms_at_second_order():
    """C33 = rho g A_w, C44 = rho g V GM_T, C55 = rho g V GM_L of the Wigley hull (KB = 5T/8,
    BM_T = I_T/V, BM_L = I_L/V, m = rho V): flat panels on the curved hull, error ~ h^2."""
    cpt = _capytaine()
    hull, kg = hr.HullForm('monohull', 50.0, 12.0, 4.0), 3.0
    V, rg = hull.volume_m3, RHO * G
    exact = (rg * hull.waterplane_area_m2, rg * V * (hull.km_t_m - kg),
             rg * V * (hull.kb_m + hull.waterplane_inertia_l_m4 / V - kg))
    errs = []
    for h in (2.0, 1.0):
        verts, quads = hull.panels(h)
        _body, _props, K, _info = rc.capytaine_body(verts, quads, kg_m=kg, radii_of_gyration_m=None,
                                                    omega_max_rps=1.0, lid=False, capytaine=cpt)
        errs.append([abs(K[k, k] / e - 1.0) for k, e in zip((2, 3, 4), exact, strict=True)])
    for coarse, fine in zip(errs[0], errs[1], strict=True):
        assert 3.5 < coarse / fine < 4.6, errs


def test_box_barge_follows_long_waves_in_finite_depth():
    """In water d deep the long waves move the water column: heave still -> 1, surge -> the horizontal
    particle excursion cosh k(z + d) / sinh(kd) averaged over the draft (k from w^2 = g k tanh kd, ~7 times
    the wave amplitude at kd = 0.14), pitch -> the slope k; bounds (kL)^2 as in deep water."""
    cpt = _capytaine()
    from scipy.optimize import brentq
    body, props, K, _info = _box_body(cpt, kg_m=1.0)
    d, w = 20.0, np.array([0.1, 0.15])
    co = rc.solve_coefficients(body, K, w, np.array([0.0]), water_depth_m=d, capytaine=cpt)
    X = hr.rao_from_coefficients(co, props.matrix()).rao
    z = np.linspace(-BOX_T, 0.0, 20001)
    for i, wi in enumerate(w):
        k = brentq(lambda k, wi=wi: k * math.tanh(k * d) - wi * wi / G, 1e-9, 10.0, xtol=1e-15)
        xi = float(np.mean(np.cosh(k * (z + d)))) / math.sinh(k * d)
        bound = (k * BOX_L) ** 2
        assert abs(X[2, i, 0] - 1.0) <= bound
        assert abs(X[0, i, 0] / xi - (-1j)) <= bound, (X[0, i, 0], xi)
        assert abs(X[4, i, 0] / k - 1j) <= bound + 2 * (wi * hr.natural_period_s(co, props.matrix(), 'pitch')
                                                        / (2 * math.pi)) ** 2


def test_frequencies_where_capytaine_returns_nan_are_refused_naming_the_frequency():
    cpt = _capytaine()
    body, _props, K, _info = _box_body(cpt, kg_m=1.0)
    with pytest.raises(ConfigError) as info:   # w^2 d / g = 0.0073 at 0.06 rad/s in 20 m
        rc.solve_coefficients(body, K, np.array([0.06, 0.2]), np.array([0.0]), water_depth_m=20.0, capytaine=cpt)
    assert info.value.key == '--omega-min' and info.value.value == 0.06
    assert 'w >= 0.2 rad/s' in str(info.value)


def test_a_centre_of_gravity_above_the_panels_metacentre_is_refused_before_any_solve():
    """The box 10 x 5 x 2 m with KG on the waterline: KM = 1 + 25/24 = 2.04 m by the closed form, but its
    coarse panels' C44 is negative: refused from the panels, naming the KG, before the BEM runs."""
    cpt = _capytaine()
    hull = hr.HullForm('box', BOX_L, BOX_B, BOX_T)
    verts, quads = hull.panels(BOX_PANEL)
    with pytest.raises(ConfigError) as info:
        rc.bem_coefficients(verts, quads, kg_m=None, radii_of_gyration_m=None, omegas_rps=np.array([1.0]),
                            heads_deg=np.array([0.0]), capytaine=cpt)
    assert info.value.key == '--kg-m' and info.value.value == pytest.approx(BOX_T, abs=1e-12)
    assert 'C44 = -' in str(info.value)


def test_the_quarter_with_capytaines_two_symmetries_gives_the_whole_hulls_coefficients():
    """The same panels (mirror_quarter's are the symmetric mesh's), the same coefficients: the solver's
    block-circulant LU on the quarter against the dense LU of the whole hull.  The whole-hull solve evaluates
    each mirrored pair of panel interactions on its own (Capytaine's tabulated wave Green function: 1e-6 to
    1e-5 of the largest coefficient apart) and is asymmetric at that level -- its couplings that the
    symmetry makes zero (surge-sway, heave-roll, ...) are not; the quarter's are zero to round-off (planar
    panels: the box; the monohull's flattened quads).  Agreement to 1e-4 of the largest coefficient."""
    cpt = _capytaine()
    w, heads = np.array([0.6, 1.7]), np.array([0.0, 60.0, 90.0, 180.0])
    sym_zero = [(i, j) for i in range(6) for j in range(6) if (i in (1, 3, 5)) != (j in (1, 3, 5))]
    for hull, h in ((hr.HullForm('box', BOX_L, BOX_B, BOX_T), BOX_PANEL),
                    (hr.HullForm('monohull', 20.0, 6.0, 2.0, 3.0, 4.0), 1.5)):
        got = [rc.bem_coefficients(*make(h), kg_m=hull.draft_m / 2, radii_of_gyration_m=None, omegas_rps=w,
                                   heads_deg=heads, lid=False, quarter=quarter, capytaine=cpt)[0]
               for make, quarter in ((hull.quarter_panels, True), (hull.panels, False))]
        assert got[0].info['faces'] == got[1].info['faces']
        for name in ('added_mass', 'damping', 'excitation'):
            a, b = getattr(got[0], name), getattr(got[1], name)
            assert np.abs(a - b).max() <= 1e-4 * np.abs(b).max(), (hull.kind, name)
        for name in ('added_mass', 'damping'):
            a = getattr(got[0], name)
            assert max(np.abs(a[:, i, j]).max() for i, j in sym_zero) <= 1e-12 * np.abs(a).max(), (hull.kind, name)
        # head seas (0 and 180 deg) excite no sway, roll or yaw
        assert np.abs(got[0].excitation[:, [0, 3], :][:, :, [1, 3, 5]]).max() <= 1e-12 * np.abs(got[0].excitation).max()
