"""SampledSupport keeps its samples as tuples of 12 floats and makes the compiled forms' arrays from two rows in one
call (``_interval_and_end``): the interval's MOTION_LINEAR parameters are ``linear_interval``'s of the rows as
arrays, and the state at the last sample -- ``state`` and ``state_row``, whichever is asked first, before or after
the interval -- is the hold's MOTION_LINEAR form there (row + 0.0: a -0.0 component reads +0.0), bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from multistring_sim.errors import ConfigError
from multistring_sim.physics.kinematics import (
    LINEAR_SIZE,
    MOTION_LINEAR,
    SampledSupport,
    SupportState,
    evaluate_state,
    linear_interval,
    linear_params,
)

component = st.one_of(st.floats(-50.0, 50.0), st.sampled_from([0.0, -0.0, 5e-324, -5e-324]))
rows = st.tuples(*[component] * 12)


def _state(r: tuple[float, ...]) -> SupportState:
    return SupportState(r[0:3], r[3:6], r[6:9], r[9:12])


def _bits(values) -> list[str]:
    return [repr(float(v)) for v in values]


def _state_bits(s: SupportState) -> list[str]:
    return _bits((*s.linear_accel_mps2, *s.angular_velocity_rps, *s.angular_accel_rps2, *s.gravity_mps2))


@settings(max_examples=200, deadline=None)
@given(st.lists(rows, min_size=2, max_size=5), st.sampled_from(['interval first', 'row first', 'state first']))
def test_the_interval_and_the_last_samples_state_are_the_motion_linear_forms(samples, order):
    sup = SampledSupport()
    ts = [0.01 * k for k in range(len(samples))]
    for t, r in zip(ts, samples, strict=True):
        sup.append(t, _state(r))
    t0, t1 = ts[-2], ts[-1]
    hold = linear_params(np.array(samples[-1]), None, t1)  # the hold's form at the last sample
    want_row = _bits(evaluate_state(MOTION_LINEAR, hold, t1).__dict__[k][i] for k in (
        'linear_accel_mps2', 'angular_velocity_rps', 'angular_accel_rps2', 'gravity_mps2') for i in range(3))
    if order == 'row first':
        row = sup.state_row(t1)
    if order == 'state first':
        state = sup.state(t1)
    kind, params = sup.compiled(t0, t1)
    want = np.empty(LINEAR_SIZE)
    linear_interval(t0, t1, np.array(samples[-2]), np.array(samples[-1]), want)
    assert kind == MOTION_LINEAR and _bits(params) == _bits(want)
    if order != 'row first':
        row = sup.state_row(t1)
    if order != 'state first':
        state = sup.state(t1)
    assert row.dtype == np.float64 and row.flags.c_contiguous and row.flags.writeable
    assert _bits(row) == want_row and _state_bits(state) == want_row
    assert sup.state_row(t1) is row  # the same object until the next sample


def test_rows_of_ints_and_numpy_floats_are_floats():
    """A SupportState of ints or numpy floats gives the same rows as of Python floats (the compiled call takes
    tuples of 12 floats only)."""
    a, b = SampledSupport(), SampledSupport()
    a.append(0.0, SupportState((1, 0, 0), (0, 0, 0), (0, 0, 0), (0, 0, -10)))
    a.append(0.5, SupportState(tuple(np.float64(c) for c in (2.0, 0.0, 0.0)), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
                               (0.0, 0.0, -10.0)))
    b.append(0.0, SupportState((1.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, -10.0)))
    b.append(0.5, SupportState((2.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, -10.0)))
    assert _bits(a.compiled(0.0, 0.5)[1]) == _bits(b.compiled(0.0, 0.5)[1])
    assert a.state(0.25) == b.state(0.25) == SupportState((1.5, 0.0, 0.0), gravity_mps2=(0.0, 0.0, -10.0))


def test_a_non_finite_or_unordered_sample_is_refused():
    """Refused: a non-finite component or time, a time not after the last; finite components whose sum
    overflows are taken (the sum is only the quick check)."""
    sup = SampledSupport()
    sup.append(0.0, SupportState())
    with pytest.raises(ConfigError, match='finite'):
        sup.append(0.1, SupportState((math.nan, 0.0, 0.0)))
    with pytest.raises(ConfigError, match='finite'):
        sup.append(math.inf, SupportState())
    sup.append(0.1, SupportState((1e308, 1e308, 0.0)))
    with pytest.raises(ConfigError, match='after the last sample'):
        sup.append(0.1, SupportState())
    assert len(sup) == 2 and sup.state(0.1).linear_accel_mps2 == (1e308, 1e308, 0.0)


@settings(max_examples=100, deadline=None)
@given(st.lists(rows, min_size=2, max_size=4), st.booleans(), st.booleans())
def test_the_last_interval_made_for_a_compiled_call_is_the_one_compiled_keeps(samples, kept_first, row_first):
    """``last_interval`` (a node's tick: the interval to the last sample, its arrays for the kernel call to fill):
    made where not kept, given as kept where it is, and once filled as ``_interval_and_end`` fills them it is
    what ``compiled`` and ``state_row`` then give, the same objects; ``forget_interval`` drops both."""
    from multistring_sim.physics.kinematics import _interval_entry

    sup = SampledSupport()
    ts = [0.01 * k for k in range(len(samples))]
    for t, r in zip(ts, samples, strict=True):
        sup.append(t, _state(r))
    t0, t1 = ts[-2], ts[-1]
    assert sup.holds_last_interval(t0, t1) and sup.holds_last_interval(0.5 * (t0 + t1), t1)
    assert not sup.holds_last_interval(t1, t1) and not sup.holds_last_interval(t0, t1 + 1e-3)
    assert not sup.holds_last_interval(math.nextafter(t0, -1.0), t1)
    if row_first:
        row0 = sup.state_row(t1)
    if kept_first:
        kept = sup.compiled(t0, t1)[1]
        lo, hi, r0, r1, params, made = sup.last_interval()
        assert made is None and params is kept
    else:
        lo, hi, r0, r1, params, made = sup.last_interval()
        assert made is not None and sup.kept_interval() == (t0, t1, params)
        _interval_entry()(lo, hi, r0, r1, params, made)
    assert (lo, hi, r0, r1) == (t0, t1, tuple(samples[-2]), tuple(samples[-1]))
    want = np.empty(LINEAR_SIZE)
    linear_interval(t0, t1, np.array(samples[-2]), np.array(samples[-1]), want)
    assert _bits(params) == _bits(want) and sup.compiled(t0, t1)[1] is params
    row = sup.last_sample_row()
    assert sup.state_row(t1) is row and _bits(row) == _bits(np.array(samples[-1]) + 0.0)
    if row_first:
        assert row is row0  # a row made already stays
    sup.forget_interval()
    assert sup.kept_interval() is None and sup.state_row(t1) is not row
    assert _bits(sup.compiled(t0, t1)[1]) == _bits(want)


def test_one_sample_holds_no_last_interval():
    sup = SampledSupport()
    assert not sup.holds_last_interval(0.0, 0.0) and sup.kept_interval() is None
    sup.append(0.0, SupportState())
    assert not sup.holds_last_interval(-0.01, 0.0)
