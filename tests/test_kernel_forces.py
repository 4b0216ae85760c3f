"""The force laws and guards of physics/forces.py: compiled (numba) against their plain Python,
and against the closed forms of the thesis's two-string and four-string suspensions."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from multistring_sim.physics import forces, geometry
from multistring_sim.physics.jit import plain
from multistring_sim.physics.model import ElasticStrings, RigidStrings, Scenario

G = 9.81


def _strings(elastic: bool) -> forces.Strings:
    law = ElasticStrings(2e7, 0.05) if elastic else RigidStrings(0.0)
    return forces.Strings.of(Scenario(geometry.four_string(2.0, 2.0, 1.0), 500.0, law))


def _both(fn_name: str):
    fn = getattr(forces, fn_name)
    return fn, plain(fn)


coord = st.floats(-0.6, 0.6, allow_nan=False)
speed = st.floats(-3.0, 3.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(elastic=st.booleans(), x=st.tuples(coord, coord, st.floats(-2.4, -1.2)), v=st.tuples(speed, speed, speed),
       f=st.tuples(speed, speed, st.floats(-12.0, -8.0)), mask=st.integers(0, 15))
def test_compiled_and_plain_force_laws_agree(elastic, x, v, f, mask):
    s = _strings(elastic)
    S, law = s.packed
    active = np.array([i for i in range(4) if mask >> i & 1], dtype=np.int64)
    na = len(active)
    taut = np.array([1 if mask >> i & 1 else 0 for i in range(4)], dtype=np.int64)
    xa, va, fa = np.array(x), np.array(v), np.array(f)
    outs = []
    for fn in _both('guard_values'):
        acc, tm, gv = np.zeros(3), np.zeros(4), np.zeros(4)
        fn(S, law, s.mass_kg, active, na, taut, fa, xa, va, acc, tm, np.zeros(4, np.int64), np.zeros(4), gv)
        pv = np.zeros(4)
        _both('peak_values')[0 if fn is forces.guard_values else 1](S, law, active, na, xa, va, acc, pv)
        outs.append(np.concatenate([acc, tm, gv, pv]))
    scale = np.maximum(1.0, np.abs(outs[1]))
    assert np.all(np.abs(outs[0] - outs[1]) <= 1e-13 * scale)
    # the Python API gives the same (its tuples through the plain functions)
    acc_py, tm_py = forces.accel_tensions(s, f, x, v, tuple(int(i) for i in active))
    assert np.allclose(acc_py, outs[1][:3], rtol=1e-14, atol=1e-14)
    assert np.allclose(tm_py, outs[1][3:3 + na], rtol=1e-14, atol=1e-12)


def test_v_at_rest_tensions_are_the_closed_form():
    # The V at rest: T1 = T2 = m g / (2 cos alpha), minimum norm (two strings: the closed form).
    alpha = math.radians(10.0)
    s = forces.Strings.of(Scenario(geometry.two_string(10.0, 1.0), 2.0, RigidStrings(0.0)))
    x = list(geometry.two_string(10.0, 1.0).rest_point_m)
    acc, tm = forces.accel_tensions(s, (0.0, 0.0, -G), x, (0.0, 0.0, 0.0), (0, 1))
    assert tm == pytest.approx([G / (2 * math.cos(alpha))] * 2, rel=1e-14)
    assert max(map(abs, acc)) < 1e-13
    T = forces.rigid_tensions(s, (0.0, 0.0, -G), x, (0.0, 0.0, 0.0), (0, 1), lcp=False)
    assert [T[0], T[1]] == pytest.approx([2.0 * G / (2 * math.cos(alpha))] * 2, rel=1e-14)


def test_four_rigid_strings_take_the_minimum_norm_tensions_of_eq_3_9():
    # Symmetric four-string suspension at rest: by symmetry every string carries m g / (4 cos theta).
    geo = geometry.four_string(2.0, 2.0, 1.0)
    s = forces.Strings.of(Scenario(geo, 500.0, RigidStrings(0.0)))
    x = list(geo.rest_point_m)
    n, r = forces.unit(s, 0, x)
    cos_theta = -n[2]
    acc, tm = forces.accel_tensions(s, (0.0, 0.0, -G), x, (0.0, 0.0, 0.0), (0, 1, 2, 3))
    assert tm == pytest.approx([G / (4 * cos_theta)] * 4, rel=1e-12)
    assert max(map(abs, acc)) < 1e-12


def test_elastic_law_and_its_guards():
    s = _strings(True)
    k, c, L = s.stiffness[0], s.damping[0], s.lengths[0]
    a = np.array(s.anchors[0])
    u = np.array([0.3, -0.2, -1.0]) / np.linalg.norm([0.3, -0.2, -1.0])
    v = [0.1, 0.2, -0.3]
    x = list(a + (L + 1e-3) * u)
    assert forces.elastic_tension(s, 0, x, v) == pytest.approx(k * 1e-3 + c * float(np.dot(u, v)), rel=1e-12)
    assert forces.elastic_activation(s, 0, x, v) == pytest.approx(min(1e-3, forces.elastic_tension(s, 0, x, v) / k))
    x_slack = list(a + (L - 1e-3) * u)
    assert forces.elastic_activation(s, 0, x_slack, v) == pytest.approx(-1e-3, rel=1e-9)
    guards = forces.mode_guards(s, lambda t, x, v: (0.0, 0.0, -G), (0,))
    assert [g.direction for g in guards] == [-1, 1, 1, 1]
    assert guards[0].fn(0.0, x, v) == forces.elastic_tension(s, 0, x, v)
    assert [i for i, _ in forces.peak_guards(s, lambda t, x, v: (0.0, 0.0, -G), (0, 2))] == [0, 2]


def test_packed_arrays_are_the_strings():
    s = _strings(True)
    S, law = s.packed
    assert S.shape == (4, forces.N_COLS) and not S.flags.writeable
    assert list(law) == [forces.LAW_ELASTIC] * 4
    assert S[2, forces.COL_LENGTH] == s.lengths[2] and S[2, forces.COL_STIFFNESS] == s.stiffness[2]
    assert list(_strings(False).packed[1]) == [forces.LAW_RIGID] * 4
