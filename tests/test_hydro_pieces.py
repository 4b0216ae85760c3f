"""The water's law on the hybrid mode's piece (physics/hydro.py, "The law's pieces") and the water entry the
integrator could not step across (issue 15; the wave-zone boat of config/davit_rescue_boat_splash_live.yaml
stopped at t = 136.9366 s with "step size less than spacing").

The force on a box is piecewise smooth in its submergence h: at the entry (h = 0) the slamming term's
dA33/dh = A33(inf) / H, the water-plane area and the drag area jump from 0.  Switched on the geometric h inside
a step, that jump sits in the step that straddles the entry guard's root, and DOP853's error control (rtol =
atol = 1e-13) can accept no such step once the clock's spacing is coarse: it asks for ever shorter ones
until they fall below it.  The simulation now evaluates the piece its mode remembers (dry: no water force,
whatever h says; wet: the wet law continued, the submerged quantities clipped at 0 / H) and switches at the
located event only.

* each piece's law against its closed form (box, table, the clipped quantities, the buoyancy potential), the
  depth's reading equal to the piece the depth names, bit for bit, compiled and plain;
* the constructed failure: a 500 kg box on one rigid string swinging from a fixed anchor so that its bottom
  dips 5 cm into calm water at the bottom of each swing, the string taut throughout, started at a clock of
  10^4 s.  With the depth's switching (the old behaviour) both integration paths stop at the first entry with
  "step size less than spacing"; with the mode's piece both run through two entries and exits, the same
  events on both paths (bit-identical here), compiled = plain Python bit for bit;
* at the located entry: the bottom's clearance is 0 to round-off (one ulp of the clock), the entry time is
  the dry pendulum's closed form (the elliptic integral) to the integration's error, the dry side's force is
  0 and the wet side's the wet law there (at h -> 0+: slamming and drag of the entry speed) to 1e-12.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.special import ellipkinc

from multistring_sim.errors import SimulationError
from multistring_sim.motion import water
from multistring_sim.physics import geometry, hydro, jit, network
from multistring_sim.physics.jit import plain
from multistring_sim.physics.kinematics import FixedSupport, compiled_motion
from multistring_sim.physics.model import RigidStrings, Scenario
from multistring_sim.physics.network import NetworkSimulation

ROOT = Path(__file__).resolve().parents[1]
G = 9.81
RHO = 1025.0
SUPPORT = FixedSupport(G)
FIXED = compiled_motion(SUPPORT, 0.0, 0.0)
# the pendulum: string L from the anchor at the origin, released from rest at THETA0; the box's bottom dips DIP
L_M, THETA0, DIP_M, MASS_KG, T0_S = 5.0, 0.5, 0.05, 500.0, 1.0e4


def _both(name):
    fn = getattr(hydro, name)
    return [fn, plain(fn)]


def _box(**kw) -> water.LoadShape:
    return water.LoadShape('box', length_m=2.0, width_m=1.0, height_m=0.5, g_mps2=G, rho_kgpm3=RHO, **kw)


def _on(shape: np.ndarray, code: float) -> np.ndarray:
    p = shape.copy()
    p[hydro.S_PIECE] = code
    return p


def _force(fn, shape: np.ndarray, h: float, vel=(0.3, -0.2, -1.1)) -> np.ndarray:
    """hydro_force in calm water (the water at rest, still level at 0) on the body with submergence h."""
    x = np.array([0.0, 0.0, shape[hydro.S_BOTTOM] - h])
    out = np.empty(hydro.HYDRO_OUT_SIZE)
    fn(shape, x, np.array(vel, dtype=float), np.zeros(hydro.WATER_STATE_SIZE), 0.0, out)
    return out


def _depth_piece(shape: np.ndarray, h: float) -> float:
    geo = hydro.GEO_DRY if h <= 0.0 else (hydro.GEO_FULL if h >= shape[hydro.S_H] else hydro.GEO_PARTIAL)
    n = int(shape[hydro.S_N])
    row = sum(1 for i in range(n) if h >= shape[hydro.SHAPE_SIZE + i])
    return float(geo + 3 * row)


SHAPES = {
    'box': _box(),
    'cylinder': water.LoadShape('vertical_cylinder', radius_m=0.8, height_m=1.5, g_mps2=G),
    'sphere': water.LoadShape('sphere', radius_m=0.6, g_mps2=G),
    'table': _box(added_mass_table=((0.1, 300.0), (0.3, 900.0), (0.45, 1000.0))),
}


@pytest.mark.parametrize('fn', _both('hydro_force'))
@pytest.mark.parametrize('name', sorted(SHAPES))
def test_the_depths_reading_is_the_piece_the_depth_names_bit_for_bit(fn, name):
    shape = SHAPES[name].params
    assert shape[hydro.S_PIECE] == hydro.PIECE_BY_DEPTH
    H = shape[hydro.S_H]
    for h in (-0.2, 0.0, 1e-9, 0.05, 0.1, 0.2, 0.3, 0.31, 0.45, 0.6 * H, H, H + 0.2):
        a = _force(fn, shape, h)
        b = _force(fn, _on(shape, _depth_piece(shape, h)), h)
        assert np.array_equal(a, b), (name, h)


@pytest.mark.parametrize('fn', _both('hydro_force'))
def test_the_dry_piece_has_no_water_force_under_the_surface(fn):
    shape = _box().params
    out = _force(fn, _on(shape, hydro.piece_code(hydro.GEO_DRY, 0)), 0.3)
    assert out[7] == pytest.approx(0.3, abs=1e-15)
    assert np.count_nonzero(np.delete(out, 7)) == 0


@pytest.mark.parametrize('fn', _both('hydro_force'))
def test_the_wet_piece_above_the_surface_is_the_entry_laws_limit(fn):
    """Calm water, the box moving at (u, v, w) = vel: on the wet piece at h < 0 the submerged quantities are
    clipped at 0 (V = A33 = A11 = 0, no lateral area) but A_w = A_p = a b and dA33/dh = A33(inf) / H:
    F_z = (A33(inf) / H) hdot (-w) + 1/2 rho C_D a b |w| (-w), F_x = (A11(inf) / H) hdot (-u), F_y likewise,
    hdot = -w -- the force of the depth's law at h -> 0+ (to the O(h) of the volume it still has there)."""
    lw = _box()
    shape = lw.params
    u, v, w = 0.3, -0.2, -1.1
    wet = hydro.piece_code(hydro.GEO_PARTIAL, 0)
    hdot = -w
    a33 = lw.added_mass_inf_kg / 0.5
    a11 = shape[hydro.S_A11] / 0.5
    fz = a33 * hdot * (-w) + 0.5 * RHO * shape[hydro.S_CDV] * 2.0 * abs(w) * (-w)
    for h in (-0.05, -1e-6, 0.0):
        out = _force(fn, _on(shape, wet), h)
        assert out[6] == 0.0 and out[3] == 0.0 and out[5] == 0.0 and out[10] == 0.0
        assert out[8] == a33 and out[13] == 2.0
        assert out[2] == pytest.approx(fz, rel=1e-15)
        assert out[0] == pytest.approx(a11 * hdot * (-u), rel=1e-15)
        assert out[1] == pytest.approx(a11 * hdot * (-v), rel=1e-15)
    near = _force(fn, shape, 1e-9)  # the depth's law just under the surface
    np.testing.assert_allclose(_force(fn, _on(shape, wet), -0.05)[0:3], near[0:3], rtol=1e-7)


@pytest.mark.parametrize('fn', _both('hydro_force'))
def test_the_full_piece_is_the_whole_body_and_the_partial_piece_clips_at_the_top(fn):
    lw = _box()
    shape = lw.params
    vt = 1.0
    out = _force(fn, _on(shape, hydro.piece_code(hydro.GEO_FULL, 0)), 0.45)  # just emerged, not yet located
    assert out[6] == vt and out[5] == lw.added_mass_inf_kg and out[8] == 0.0 and out[13] == 0.0
    assert out[10] == pytest.approx(RHO * G * vt, rel=1e-15) and out[9] == 0.0
    out = _force(fn, _on(shape, hydro.piece_code(hydro.GEO_PARTIAL, 0)), 0.55)  # submerged, not yet located
    assert out[6] == vt and out[5] == lw.added_mass_inf_kg
    assert out[8] == lw.added_mass_inf_kg / 0.5 and out[13] == 2.0


@pytest.mark.parametrize('fn', _both('added_mass'))
def test_a_table_piece_is_its_segment_clipped(fn):
    shape = SHAPES['table'].params
    wet = hydro.GEO_PARTIAL
    # segment 1 (rows 0.1 -> 0.3: 300 -> 900 kg) evaluated below and above it
    assert fn(_on(shape, hydro.piece_code(wet, 1)), 0.05) == (300.0, pytest.approx(3000.0, rel=1e-14))
    a, d = fn(_on(shape, hydro.piece_code(wet, 1)), 0.35)
    assert a == pytest.approx(900.0, rel=1e-15) and d == pytest.approx(3000.0, rel=1e-14)
    assert fn(_on(shape, hydro.piece_code(wet, 0)), 0.2) == (300.0, 3000.0)  # (0, 0) -> row 0, clipped at it
    assert fn(_on(shape, hydro.piece_code(wet, 3)), 0.2) == (1000.0, 0.0)  # beyond the last row
    assert fn(_on(shape, hydro.piece_code(hydro.GEO_DRY, 2)), 0.2) == (0.0, 0.0)


@pytest.mark.parametrize('fn', _both('buoyancy_potential_j'))
def test_the_buoyancy_potential_on_a_piece_integrates_that_pieces_volume(fn):
    """U_b on a piece is rho g int_0^h V_piece: 0 on the wet piece above the surface (V clipped at 0), on the
    full piece below the top U_b(H) + rho g V (h - H), on the wet piece above the top the same line."""
    shape = _box().params
    rg = RHO * G
    wet, full = hydro.piece_code(hydro.GEO_PARTIAL, 0), hydro.piece_code(hydro.GEO_FULL, 0)
    assert fn(_on(shape, wet), -0.05) == 0.0
    u_top = rg * 2.0 * 0.5 ** 2 / 2.0
    assert fn(_on(shape, full), 0.4) == pytest.approx(u_top + rg * 1.0 * (0.4 - 0.5), rel=1e-15)
    assert fn(_on(shape, wet), 0.6) == pytest.approx(u_top + rg * 1.0 * (0.6 - 0.5), rel=1e-15)
    assert fn(_on(shape, hydro.piece_code(hydro.GEO_DRY, 0)), 0.3) == 0.0
    for h in (-0.1, 0.0, 0.2, 0.5, 0.7):
        assert fn(_on(shape, _depth_piece(shape, h)), h) == fn(shape, h)


def test_the_piece_of_the_guards_sides():
    """Side +1: the guard is below 0 (its next event a rise through it): the bottom under the surface is wet,
    the top under it fully submerged; a table row's guard h - h_i above 0 (side -1) counts the row."""
    assert hydro.piece_of_sides([-1, -1]) == 0.0
    assert hydro.piece_of_sides([1, -1]) == 1.0
    assert hydro.piece_of_sides([1, 1]) == 2.0
    assert hydro.piece_of_sides([1, -1, -1, 1, 1]) == 1.0 + 3.0
    assert hydro.piece_of_sides([1, 1, -1, -1, -1]) == 2.0 + 9.0


# -- the constructed failure: the box swinging into calm water on a taut rigid string, at a clock of 1e4 s

def _pendulum(stepper: str, t0_s: float = T0_S) -> NetworkSimulation:
    shape = _box()
    sea = water.Sea(np.empty(0), np.empty(0), np.empty(0), np.empty(0), gravity_mps2=G,
                    swl_z_m=-(L_M + 0.25 - DIP_M))  # the bottom, 0.25 m under the reference point, dips DIP_M
    geo = geometry.custom(['sling'], [(0.0, 0.0, 0.0)], [L_M])
    sc = Scenario(geo, MASS_KG, RigidStrings(), gravity_mps2=G,
                  initial_position_m=(L_M * math.sin(THETA0), 0.0, -L_M * math.cos(THETA0)))
    return NetworkSimulation(sc, SUPPORT, rtol=1e-13, atol=1e-13, max_step_s=0.001, stepper=stepper, t0_s=t0_s,
                             water=water.node_water(sea, shape, SUPPORT))


def _swing(sim: NetworkSimulation, seconds: float) -> list[tuple[float, str]]:
    out = []
    t0 = sim.t
    for k in range(1, round(seconds * 100) + 1):
        out += [(e.t_s, e.kind.name) for e in sim.advance_to(t0 + k * 0.01).events]
    return out


@pytest.mark.parametrize('stepper', ['kernel', 'scipy'])
def test_switching_on_the_depth_cannot_step_across_the_entry(stepper, monkeypatch):
    """The old behaviour (the piece left to the depth: nothing written into the water's parameters) stops at
    the first entry, on both paths, with the integrator's step-size failure -- the wave-zone boat's."""
    monkeypatch.setattr(network, 'set_node_piece', lambda hp, code: None)
    sim = _pendulum(stepper)
    with pytest.raises(SimulationError, match='less than spacing') as err:
        _swing(sim, 1.2)
    assert 'integrator failed' in str(err.value)
    assert sim.t - T0_S == pytest.approx(0.93, abs=0.01)


def _entry_time_s() -> float:
    """The first entry of the dry pendulum released from rest at THETA0: sqrt(L/g) (K(k) - F(phi_c, k)),
    k = sin(THETA0 / 2), sin phi_c = sin(theta_c / 2) / k, cos theta_c = (L - DIP) / L."""
    m = math.sin(0.5 * THETA0) ** 2
    theta_c = math.acos((L_M - DIP_M) / L_M)
    phi_c = math.asin(math.sin(0.5 * theta_c) / math.sqrt(m))
    return math.sqrt(L_M / G) * (float(ellipkinc(0.5 * math.pi, m)) - float(ellipkinc(phi_c, m)))


def _record_water_events(monkeypatch) -> list[dict]:
    seen: list[dict] = []
    orig = NetworkSimulation._water_event

    def spy(self, j, direction):
        before = hydro.node_piece(self.water.params)
        orig(self, j, direction)
        seen.append({'t': self.t, 'j': j, 'dir': direction, 'x': self.X[0].copy(), 'v': self.V[0].copy(),
                     'before': before, 'after': hydro.node_piece(self.water.params), 'active': self.active})
    monkeypatch.setattr(NetworkSimulation, '_water_event', spy)
    return seen


@pytest.fixture(scope='module')
def swings() -> dict:
    """Both paths swung through 4 s (two entries and exits), with the located water events recorded."""
    mp = pytest.MonkeyPatch()
    out = {}
    try:
        for stepper in ('kernel', 'scipy'):
            seen = _record_water_events(mp)
            sim = _pendulum(stepper)
            out[stepper] = (_swing(sim, 4.0), seen, sim)
            mp.undo()
    finally:
        mp.undo()
    return out


@pytest.mark.parametrize('stepper', ['kernel', 'scipy'])
def test_the_modes_piece_steps_across_every_entry_and_exit(swings, stepper):
    events, seen, sim = swings[stepper]
    kinds = [k for _, k in events]
    assert kinds == ['WATER_ENTRY', 'WATER_EXIT'] * 2
    assert sim.on_kernel == (stepper == 'kernel')
    assert all(s['active'] == (0,) for s in seen)  # the string taut at every crossing
    # the pieces: dry -> wet at each entry, wet -> dry at each exit
    assert [(s['before'], s['after']) for s in seen] == [(0.0, 1.0), (1.0, 0.0)] * 2


def test_both_paths_give_the_same_events(swings):
    (ek, _, sk), (es, _, ss) = swings['kernel'], swings['scipy']
    assert [k for _, k in ek] == [k for _, k in es]
    np.testing.assert_allclose([t for t, _ in ek], [t for t, _ in es], rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(sk.X, ss.X, rtol=0.0, atol=1e-9)


@pytest.mark.parametrize('stepper', ['kernel', 'scipy'])
def test_at_the_located_entry_each_side_has_its_own_law(swings, stepper):
    """The first entry: at the dry pendulum's closed-form time (to the integration's error, rtol = atol =
    1e-13 over ~0.9 s: 1e-10 s), the bottom's clearance 0 to round-off; the dry side's force 0, the wet
    side's the law's limit h -> 0+ (slamming and drag of the entry velocity) to 1e-12."""
    _, seen, sim = swings[stepper]
    e = seen[0]
    assert (e['j'], e['dir']) == (0, -1)
    assert e['t'] - T0_S == pytest.approx(_entry_time_s(), abs=1e-10)
    kind, mp = FIXED
    hp = sim.water.params.copy()
    g = np.empty(int(hp[1]))
    hydro.node_guards(hp, kind, mp, e['t'], e['x'], g)
    # located on the far side of the root, the neighbouring double before it on the near side: |g| within one
    # ulp of the clock times the clearance's rate (10^4 s: 1.8e-12 s, 8e-13 m), + the position's round-off
    u, _, w = e['v']
    floor = 64 * 2.2e-16 * (np.abs(e['x']).max() + 1.0)
    assert -(abs(w) * math.ulp(e['t']) + floor) <= g[0] <= floor
    F, A = np.empty(3), np.empty(9)
    hydro.set_node_piece(hp, e['before'])
    hydro.node_force(hp, kind, mp, e['t'], e['x'], e['v'], F, A)
    assert not F.any() and not A.any()
    hydro.set_node_piece(hp, e['after'])
    hydro.node_force(hp, kind, mp, e['t'], e['x'], e['v'], F, A)
    shape = _box()
    assert w < -0.3 and u < -1.0  # entering, swinging back through the bottom
    # the wet law at h = -g (a few 1e-13 m): its O(h) volume, lateral area and added masses included
    hp_ = max(-g[0], 0.0)
    a33 = shape.added_mass_inf_kg / 0.5
    a11 = shape.params[hydro.S_A11] / 0.5
    cdv, cdh = shape.params[hydro.S_CDV], shape.params[hydro.S_CDH]
    fz = RHO * G * 2.0 * hp_ + a33 * w * w + 0.5 * RHO * cdv * 2.0 * w * w
    fx = a11 * (-w) * (-u) + 0.5 * RHO * cdh * (1.0 * hp_) * abs(u) * (-u)
    expect = np.array([fx, 0.0, fz])
    assert np.max(np.abs(F - expect)) <= 1e-12 * np.abs(expect).max()
    np.testing.assert_allclose(A, np.diag([a11 * hp_, a11 * hp_, a33 * hp_]).ravel(), rtol=1e-12, atol=0.0)


_PLAIN = '''
import json, sys
from tests.test_hydro_pieces import _pendulum, _swing
sim = _pendulum('kernel')
ev = _swing(sim, 1.5)
json.dump({'events': [[t.hex(), k] for t, k in ev], 'x': [v.hex() for v in sim.X.ravel()],
           'v': [v.hex() for v in sim.V.ravel()], 'kernel': sim.on_kernel}, sys.stdout)
'''


@pytest.mark.skipif(not jit.ENABLED, reason='compares the compiled code with its plain-Python run')
def test_the_compiled_kernel_equals_plain_python_bit_for_bit_across_an_entry():
    env = dict(os.environ, NUMBA_DISABLE_JIT='1')
    res = subprocess.run([sys.executable, '-c', _PLAIN], cwd=ROOT, env=env, capture_output=True, text=True,
                         timeout=1200)
    assert res.returncode == 0, res.stderr[-2000:]
    ref = json.loads(res.stdout)
    sim = _pendulum('kernel')
    ev = _swing(sim, 1.5)
    assert ref['kernel'] and sim.on_kernel
    assert [k for _, k in ev] == [k for _, k in ref['events']] == ['WATER_ENTRY', 'WATER_EXIT']
    assert [t.hex() for t, _ in ev] == [t for t, _ in ref['events']]
    assert [v.hex() for v in sim.X.ravel()] == ref['x'] and [v.hex() for v in sim.V.ravel()] == ref['v']
