"""The monitor's report on the node's every tick without the generic paths: the Report filled directly (the
frozen dataclass's ``__init__`` bypassed) is the constructor's, field for field; the displacement and speed
of ``assess`` are ``sqrt(sum((p - r) ** 2 ...))`` to the bit; ``support_losses`` in one pass finds the same
strings as the set and list comprehensions it replaced."""

from __future__ import annotations

import dataclasses
import itertools
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from multistring_sim.app import monitor
from multistring_sim.app.monitor import AlertLimits, Report, support_losses
from multistring_sim.app.offline import simulation_reports
from multistring_sim.config import load_scenario
from multistring_sim.physics.model import Mode

CONFIGS = ('config/thesis_two_string_jump.yaml', 'config/body_thesis_four_string.yaml',
           'config/davit_rescue_boat_splash.yaml')


@pytest.mark.parametrize('path', CONFIGS)
def test_the_filled_report_is_the_constructors_report(path):
    cfg = load_scenario(path)
    for _k, _t, r in itertools.islice(simulation_reports(cfg, 1.0, 20.0), 21):
        built = dataclasses.replace(r)  # every field through Report.__init__
        assert type(r) is Report and r == built
        assert [(f.name, type(getattr(r, f.name))) for f in dataclasses.fields(Report)] == \
            [(f.name, type(getattr(built, f.name))) for f in dataclasses.fields(Report)]
        assert set(vars(r)) == {f.name for f in dataclasses.fields(Report)}
        with pytest.raises(dataclasses.FrozenInstanceError):
            r.margin = 0.0  # type: ignore[misc]


def test_a_report_filled_without_every_field_is_refused():
    r = next(iter(simulation_reports(load_scenario(CONFIGS[0]), 0.1, 20.0)))[2]
    values = {f.name: getattr(r, f.name) for f in dataclasses.fields(Report)}
    assert monitor._filled_report(**values) == r
    del values['margin_t_s']
    with pytest.raises(TypeError, match='margin_t_s'):
        monitor._filled_report(**values)


floats = st.floats(allow_nan=True, allow_infinity=True)
vectors = st.tuples(floats, floats, floats)


@settings(max_examples=300, deadline=None)
@given(vectors, vectors)
def test_the_distance_is_the_generator_sum_to_the_bit(a, b):
    try:
        want = math.sqrt(sum((p - r) ** 2 for p, r in zip(a, b, strict=True)))
    except OverflowError:  # a float ** 2 beyond the largest double raises: the same then
        with pytest.raises(OverflowError):
            monitor._distance3(a, b)
        return
    got = monitor._distance3(a, b)
    assert repr(got) == repr(want)


def test_the_distance_wants_3_vectors():
    with pytest.raises(ValueError, match='3-vectors'):
        monitor._distance3((0.0, 0.0), (0.0, 0.0, 0.0))


class _S:
    def __init__(self, name, tension_n, taut):
        self.name, self.tension_n, self.taut = name, tension_n, taut


class _Snap:
    def __init__(self, strings, mode):
        self.strings, self.mode = strings, mode


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.floats(0.0, 2e5), st.booleans(), st.floats(0.0, 2e5) | st.none()), min_size=1,
                max_size=6), st.sampled_from(list(Mode)),
       st.none() | st.sets(st.sampled_from([f's{i}' for i in range(6)])))
def test_support_losses_in_one_pass_are_the_comprehensions(strings, mode, held):
    snap = _Snap([_S(f's{i}', t, taut) for i, (t, taut, _) in enumerate(strings)], mode)
    peaks = {f's{i}': p for i, (_, _, p) in enumerate(strings) if p is not None}
    limits = AlertLimits(swl_n=1e5)
    taut_at_rest = None if held is None else tuple(sorted(held))
    names = set(s.name for s in snap.strings) if taut_at_rest is None else set(taut_at_rest)
    want = (mode == Mode.FREE_FLIGHT, [s.name for s in snap.strings if s.name in names and not s.taut],
            [s.name for s in snap.strings if max(s.tension_n, peaks.get(s.name, 0.0)) > limits.swl_n])
    assert support_losses(snap, limits, peaks, taut_at_rest) == want  # type: ignore[arg-type]
