"""physics/events.py's compiled detector and locator: scan_guards, scan_peaks, look_inside, locate.

locate is held to closed-form roots and to its defining property: the time it returns has the
guard on its far side and the double just before it has not.  Each function runs compiled
(called from a compiled driver, as the kernel does) and as plain Python (jit.plain, as the
scipy path does); the file runs again with numba disabled.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from multistring_sim.physics import events as ev
from multistring_sim.physics import jit
from multistring_sim.physics.jit import njit

ROOT = Path(__file__).resolve().parents[1]
EPS = float(np.finfo(float).eps)
SIN, CUBIC, STEP, NEG_SIN, FLAT, SCALED = 0, 1, 2, 3, 4, 5


@njit
def h_test(t: float, hargs: tuple) -> float:
    """The test functions by code: sin t; (t - a)(t^2 + 1); a jump from -1 to +1 at a;
    -sin t; 0 before a, then t - a; (a - t)((t - a/2)^2 + a) (a root at a, falling)."""
    code, a = hargs
    if code == SIN:
        return math.sin(t)
    if code == CUBIC:
        return (t - a) * (t * t + 1.0)
    if code == STEP:
        return 1.0 if t >= a else -1.0
    if code == NEG_SIN:
        return -math.sin(t)
    if code == SCALED:
        return (a - t) * ((t - 0.5 * a) * (t - 0.5 * a) + a)
    return 0.0 if t <= a else t - a


@njit
def locate_compiled(code: int, a: float, t0: float, t1: float, g0: float) -> float:
    return ev.locate(h_test, (code, a), t0, t1, g0)


def locate_plain(code: int, a: float, t0: float, t1: float, g0: float) -> float:
    return float(jit.plain(ev.locate)(jit.plain(h_test), (code, a), t0, t1, g0))


@njit
def look_inside_compiled(code: int, a: float, t0: float, t1: float, direction: int, eps: float) -> tuple:
    return ev.look_inside(h_test, (code, a), t0, t1, direction, eps)


LOCATORS = [pytest.param(locate_compiled, id='compiled'), pytest.param(locate_plain, id='plain')]


def _far(val: float, positive: bool) -> bool:
    return val != 0.0 and (val > 0.0) == positive


def _assert_first_on_far_side(code: int, a: float, t0: float, t1: float, t: float) -> None:
    h = jit.plain(h_test)
    positive = h(t1, (code, a)) > 0.0
    assert t0 < t <= t1
    assert _far(h(t, (code, a)), positive)
    assert not _far(h(np.nextafter(t, -math.inf), (code, a)), positive)


@pytest.mark.parametrize('locate', LOCATORS)
def test_sin_crossing_at_pi_is_the_double_just_past_pi(locate):
    # math.pi is below the real pi (sin(math.pi) = +1.22e-16): the first double with sin < 0
    # is the next one.
    t = locate(SIN, 0.0, 3.0, 3.5, math.sin(3.0))
    assert t == np.nextafter(math.pi, math.inf)
    _assert_first_on_far_side(SIN, 0.0, 3.0, 3.5, t)


@pytest.mark.parametrize('locate', LOCATORS)
def test_upward_crossing_of_minus_sin_at_two_pi(locate):
    t = locate(NEG_SIN, 0.0, 6.0, 6.5, -math.sin(6.0))
    assert abs(t - 2 * math.pi) <= 4 * EPS * 2 * math.pi
    _assert_first_on_far_side(NEG_SIN, 0.0, 6.0, 6.5, t)


@pytest.mark.parametrize('locate', LOCATORS)
@pytest.mark.parametrize('a', [0.1, 0.7316, 1.0 / 3.0, 12.345678901])
def test_cubic_root_is_the_double_just_past_it(locate, a):
    t0, t1 = a - 0.3, a + 0.5
    t = locate(CUBIC, a, t0, t1, (t0 - a) * (t0 * t0 + 1.0))
    assert t == np.nextafter(a, math.inf)  # h's sign is t - a's, exact near a
    _assert_first_on_far_side(CUBIC, a, t0, t1, t)


@pytest.mark.parametrize('locate', LOCATORS)
@pytest.mark.parametrize('a', [0.5, 1.0 + 3 * EPS, 7.25])
def test_a_jump_is_located_exactly_at_its_time(locate, a):
    # a guard that jumps (the support motion jumps): the first double at which it has jumped
    assert locate(STEP, a, a - 0.25, a + 0.5, -1.0) == a


@pytest.mark.parametrize('locate', LOCATORS)
def test_a_guard_that_leaves_zero_crosses_at_its_last_zero(locate):
    # 0 up to a, then t - a: zero is not the far side, so the event is the first double past a
    a = 0.625
    t = locate(FLAT, a, 0.0, 1.0, -1e-300)
    assert t == np.nextafter(a, math.inf)


@pytest.mark.parametrize('locate', LOCATORS)
def test_locate_ends(locate):
    assert locate(SIN, 0.0, 3.0, 3.5, 0.0) == 3.0                    # on its surface at the start
    assert locate(STEP, 1.0, 0.0, 1.0, -1.0) == 1.0                  # on the far side only at t1
    assert locate(SIN, 0.0, 4.0, 5.0, math.sin(4.0)) == 4.0          # already on the far side at t0
    assert locate(FLAT, 2.0, 0.0, 2.0, -1.0) == 2.0                  # h(t1) = 0: t1


@settings(max_examples=300, deadline=None)
@given(a=st.floats(1e-3, 1e3), left=st.floats(1e-9, 1.0), right=st.floats(1e-9, 1.0), rising=st.booleans())
def test_locate_returns_the_first_double_on_the_far_side_of_random_roots(a, left, right, rising):
    code = CUBIC if rising else SCALED
    t0, t1 = a - left * a, a + right * a
    h = jit.plain(h_test)
    t = locate_compiled(code, a, t0, t1, h(t0, (code, a)))
    assert t == locate_plain(code, a, t0, t1, h(t0, (code, a)))
    _assert_first_on_far_side(code, a, t0, t1, t)
    # the sign of h is the sign of t - a (exact near a, the other factor > 0): the double after a
    assert t == np.nextafter(a, math.inf)


@pytest.mark.parametrize('direction, values, expected', [
    (+1, [-0.5, 0.5], True), (+1, [0.0, 0.5], True), (+1, [-0.5, 0.0], False), (+1, [0.5, 1.0], False),
    (-1, [0.5, -0.5], True), (-1, [0.0, -0.5], True), (-1, [0.5, 0.0], False), (-1, [-0.5, -1.0], False),
])
def test_crossing_rule(direction, values, expected):
    assert ev.crosses(direction, *values) is expected
    assert jit.plain(ev.crosses)(direction, *values) is expected


# (armed before, direction, g_old, g_new) -> (flag, armed after); eps = 1e-9
SCAN_CASES = [
    ((False, +1, 0.0, 5e-10), (ev.NOTHING, False)),   # unarmed, still on its surface
    ((False, +1, 0.0, -2e-9), (ev.NOTHING, True)),    # unarmed, seen off its surface on its far side: armed
    ((False, +1, 0.0, 2e-9), (ev.UNSEEN, False)),     # unarmed, beyond eps on its event side: unseen
    ((False, -1, 0.0, 2e-9), (ev.NOTHING, True)),
    ((False, -1, 0.0, -2e-9), (ev.UNSEEN, False)),
    ((True, +1, -1.0, 1.0), (ev.CROSSED, True)),      # armed, <= 0 to > 0
    ((True, +1, 0.0, 1e-20), (ev.CROSSED, True)),
    ((True, +1, 1.0, -1.0), (ev.NOTHING, True)),      # armed, the other way
    ((True, -1, 1.0, -1.0), (ev.CROSSED, True)),      # armed, >= 0 to < 0
    ((True, -1, 0.0, -1e-20), (ev.CROSSED, True)),
    ((True, -1, -1.0, 1.0), (ev.NOTHING, True)),
    ((True, -1, 0.5, 0.25), (ev.NOTHING, True)),
]


@njit
def scan_compiled(g_old, g_new, armed, eps, direction, flags):
    return ev.scan_guards(g_old, g_new, armed, eps, direction, flags)


def test_scan_guards_case_by_case_compiled_and_plain():
    n = len(SCAN_CASES)
    expected_flags = [flag for _, (flag, _) in SCAN_CASES]
    expected_armed = [arm for _, (_, arm) in SCAN_CASES]
    armed0 = [c[0][0] for c in SCAN_CASES]
    direction = [c[0][1] for c in SCAN_CASES]
    g_old = [c[0][2] for c in SCAN_CASES]
    g_new = [c[0][3] for c in SCAN_CASES]
    eps = [1e-9] * n
    armed = np.array(armed0)
    flags = np.full(n, -1, dtype=np.int64)
    count = scan_compiled(np.array(g_old), np.array(g_new), armed, np.array(eps), np.array(direction), flags)
    assert flags.tolist() == expected_flags and armed.tolist() == expected_armed
    assert count == sum(f != ev.NOTHING for f in expected_flags)
    armed_l, flags_l = list(armed0), [-1] * n
    assert jit.plain(ev.scan_guards)(g_old, g_new, armed_l, eps, direction, flags_l) == count
    assert flags_l == expected_flags and armed_l == expected_armed


@njit
def peaks_compiled(p_old, p_new, flags):
    return ev.scan_peaks(p_old, p_new, flags)


def test_scan_peaks_marks_dtension_dt_going_from_positive_to_non_positive():
    p_old = [1.0, 1.0, 0.0, -1.0, 1.0]
    p_new = [-1.0, 0.0, -1.0, 1.0, 0.5]
    expected = [1, 1, 0, 0, 0]
    flags = np.zeros(5, dtype=np.int64)
    assert peaks_compiled(np.array(p_old), np.array(p_new), flags) == 2 and flags.tolist() == expected
    flags_l = [0] * 5
    assert jit.plain(ev.scan_peaks)(p_old, p_new, flags_l) == 2 and flags_l == expected


def test_look_inside_finds_the_last_inner_point_on_the_far_side():
    # a guard of direction +1 is off its surface on its far side where -g > eps: sin t < 0 past
    # pi on [3, 3.5], so the last such inner point is the 15th, at 15/16 of the step
    t0, t1 = 3.0, 3.5
    found, t, g = look_inside_compiled(SIN, 0.0, t0, t1, +1, 1e-9)
    assert found and t == t0 + (15 / 16) * (t1 - t0) and g == math.sin(t)
    plain = jit.plain(ev.look_inside)(jit.plain(h_test), (SIN, 0.0), t0, t1, +1, 1e-9)
    assert plain == (found, t, g)
    assert look_inside_compiled(SIN, 0.0, 0.5, 1.0, +1, 1e-9) == (False, 0.5, 0.0)


@pytest.mark.skipif(not jit.ENABLED or os.environ.get('MULTISTRING_SIM_NESTED') == '1',
                    reason='runs this file again with numba disabled')
def test_this_file_passes_with_numba_disabled():
    env = dict(os.environ, NUMBA_DISABLE_JIT='1', MULTISTRING_SIM_NESTED='1')
    out = subprocess.run([sys.executable, '-m', 'pytest', '-q', '-p', 'no:cacheprovider', __file__], cwd=ROOT,
                         env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-2000:]
