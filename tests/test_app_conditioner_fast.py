"""The conditioner's one-pass conversion of a message (``take_accel`` / ``take_imu``, the node's input path)
gives what the general path (``accel(accel_values(msg))`` / ``imu(imu_values(msg))``) gives: the same support
state to the bit for every sample it accepts, the same refusal (counter, reason) for every other, the same
counts and the same history, on random streams that mix good samples with every kind of bad one."""

from __future__ import annotations

import math
from types import SimpleNamespace

from hypothesis import given, settings
from hypothesis import strategies as st

from multistring_sim.app.conditioner import (
    Accepted,
    InputLimits,
    Rejected,
    SupportConditioner,
    accel_values,
    imu_values,
)

NOW_NS = 1_766_000_000 * 1_000_000_000
#: Tight limits, so that a random value passes them or not (every plausibility branch is reached).
LIMITS = InputLimits(max_accel_mps2=30.0, max_angular_rate_rps=3.0, max_angular_accel_rps2=40.0,
                     future_tolerance_s=1.0)

#: Any value: finite (some beyond the limits), signed zeros, the smallest subnormal, infinities, NaN, and
#: values whose sum overflows.
values = st.one_of(st.floats(-100.0, 100.0), st.sampled_from([0.0, -0.0, math.nan, math.inf, -math.inf, 1e308,
                                                              -1e308, 5e-324]))


def _vectors(bound: float) -> st.SearchStrategy[tuple[float, float, float]]:
    """Three in four vectors within +-bound (mostly plausible), the rest of any values."""
    plain = st.tuples(st.floats(-bound, bound), st.floats(-bound, bound), st.floats(-bound, bound))
    return st.one_of(plain, plain, plain, st.tuples(values, values, values))


steps_ns = st.sampled_from([10_000_000] * 6 + [1, 0, -5_000_000, 2_000_000_000, 700_000_000])
frames = st.sampled_from(['support'] * 6 + ['base_link', ''])


def _unit(x: float, y: float, z: float, w: float) -> tuple[float, float, float, float]:
    n = math.sqrt(x * x + y * y + z * z + w * w)
    return (x / n, y / n, z / n, w / n) if n > 1e-3 and math.isfinite(n) else (0.0, 0.0, 0.0, 1.0)


unit_quaternions = st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1), st.floats(0.1, 1)).map(
    lambda q: _unit(*q))
quaternions = st.one_of(unit_quaternions, unit_quaternions, st.tuples(values, values, values, values),
                        st.just((0.0, 0.0, 0.0, 0.0)))
samples = st.tuples(steps_ns, frames, _vectors(15.0), _vectors(1.5), quaternions, st.sampled_from([-1.0, 0.0, 0.01]))


def _v3(v: tuple[float, float, float]) -> SimpleNamespace:
    return SimpleNamespace(x=v[0], y=v[1], z=v[2])


def _header(t_ns: int, frame: str) -> SimpleNamespace:
    return SimpleNamespace(stamp=SimpleNamespace(sec=t_ns // 1_000_000_000, nanosec=t_ns % 1_000_000_000),
                           frame_id=frame)


def _general(c: SupportConditioner, msg: object, now_ns: int, kind: str) -> Accepted | Rejected:
    """What take_accel / take_imu did before the one-pass conversion: the values, then accel() / imu()."""
    c.counts.received += 1
    return c._count(c.accel(accel_values(msg), now_ns) if kind == 'accel' else c.imu(imu_values(msg), now_ns))


def _bits(out: Accepted | Rejected | None) -> str:
    """The result with every float's sign and digits (``repr``: -0.0 is not 0.0)."""
    if isinstance(out, Accepted):
        s = out.state
        return repr((out.stamp_ns, s.linear_accel_mps2, s.angular_velocity_rps, s.angular_accel_rps2,
                     s.gravity_mps2))
    return repr(out)


def _run(kind: str, stream: list, frame: str | None, fast: SupportConditioner | None = None) -> None:
    fast = fast or SupportConditioner(kind, 9.81, frame, LIMITS, history_gap_s=0.5)
    slow = SupportConditioner(kind, 9.81, frame, LIMITS, history_gap_s=0.5)
    t_ns = NOW_NS - 3_000_000_000
    for step, frame_id, lin, ang, q, cov0 in stream:
        t_ns += step
        if kind == 'accel':
            msg = SimpleNamespace(header=_header(t_ns, frame_id), accel=SimpleNamespace(linear=_v3(lin),
                                                                                        angular=_v3(ang)))
            got = fast.take_accel(msg, NOW_NS)
        else:
            msg = SimpleNamespace(header=_header(t_ns, frame_id), linear_acceleration=_v3(lin),
                                  angular_velocity=_v3(ang), orientation=SimpleNamespace(x=q[0], y=q[1], z=q[2],
                                                                                         w=q[3]),
                                  orientation_covariance=[cov0] + [0.0] * 8)
            got = fast.take_imu(msg, NOW_NS)
        want = _general(slow, msg, NOW_NS, kind)
        assert _bits(got) == _bits(want)
        assert fast.counts == slow.counts
        assert repr(fast._prev) == repr(slow._prev) and fast.last_stamp_ns == slow.last_stamp_ns


@settings(max_examples=300, deadline=None)
@given(st.lists(samples, min_size=1, max_size=12), st.sampled_from(['support', None]))
def test_take_accel_equals_the_general_conversion_and_refuses_the_same_samples(stream, frame):
    _run('accel', stream, frame)


@settings(max_examples=300, deadline=None)
@given(st.lists(samples, min_size=1, max_size=12), st.sampled_from(['support', None]))
def test_take_imu_equals_the_general_conversion_and_refuses_the_same_samples(stream, frame):
    _run('imu', stream, frame)


def test_every_outcome_is_the_general_one():
    """A stream that reaches every outcome once (the random streams above mix them): accepted, then each
    refusal in turn; the one-pass path and the general one agree on each."""
    ok = (1.0, 0.0, 0.0), (0.0, 0.0, 0.1), (0.0, 0.0, 0.0, 1.0), 0.0
    lin, ang, q, cov0 = ok
    stream = [(10_000_000, 'support', *ok), (0, 'support', *ok), (-1, 'support', *ok),
              (10_000_000, 'base_link', *ok), (10_000_000, 'support', (math.nan, 0.0, 0.0), ang, q, cov0),
              (10_000_000, 'support', (100.0, 0.0, 0.0), ang, q, cov0),
              (10_000_000, 'support', lin, ang, (0.0, 0.0, 0.5, 1.0), cov0),
              (5_000_000_000, 'support', *ok), (-4_000_000_000, 'support', *ok)]
    outcomes = {}
    for kind in ('accel', 'imu'):
        c = SupportConditioner(kind, 9.81, 'support', LIMITS, history_gap_s=0.5)
        _run(kind, stream, 'support', c)
        outcomes[kind] = c.counts
    # the first and the last sample; an AccelStamped has no orientation (the seventh is good there)
    assert outcomes['accel'].accepted == 3 and outcomes['imu'].accepted == 2
    for counter in ('dropped_duplicate', 'dropped_out_of_order', 'rejected_frame', 'rejected_nonfinite',
                    'rejected_implausible', 'rejected_future'):
        assert getattr(outcomes['accel'], counter) == 1 and getattr(outcomes['imu'], counter) == 1, counter
    assert outcomes['imu'].rejected_orientation == 1 and outcomes['accel'].rejected_orientation == 0
