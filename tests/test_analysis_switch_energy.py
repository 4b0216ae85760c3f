"""An impact's energy loss in ``analyze``: from the kinetic energies the event carries (the whole system in
the metric of its dynamics), the load's speed ratio only where it has none.

A network's load can speed up in an impact that loses energy (the hook's momentum passes to it; in water
the added mass changes the metric): the 40 s splash run showed a "loss" of 1 - 1.026^2 < 0 from the speeds."""

from __future__ import annotations

import math

import pytest

from multistring_sim.analysis.bag_analysis import Switch, _finite_or_none
from multistring_sim.physics.model import Event, EventKind


def test_the_loss_comes_from_the_events_energies_where_it_has_them():
    # a 35 kg hook at 2 m/s catching a 1500 kg load at rest on a rigid sling (plastic): the common velocity
    # is the momentum balance's, the loss 1/2 mu dv^2 -- while the load's own speed grows from 0
    m_hook, m_load, v = 35.0, 1500.0, 2.0
    u = m_hook * v / (m_hook + m_load)
    before, after = 0.5 * m_hook * v ** 2, 0.5 * (m_hook + m_load) * u ** 2
    s = Switch(1.0, 's1', 0.0, u, before, after)
    mu = m_hook * m_load / (m_hook + m_load)
    assert s.energy_loss == pytest.approx(0.5 * mu * v ** 2 / before, rel=1e-14)
    assert math.isnan(s.ratio)  # the load was at rest: no speed ratio
    # a load sped up by 2.6 % in an impact that loses 5 % of the system's energy
    s = Switch(2.0, 's1', 1.0, 1.026, 100.0, 95.0)
    assert s.ratio == pytest.approx(1.026) and s.energy_loss == pytest.approx(0.05, rel=1e-14)


def test_without_energies_the_loss_is_the_point_loads_speed_identity():
    s = Switch(0.5, 's2', 2.0, 1.0)
    assert s.energy_loss == pytest.approx(0.75, rel=1e-15)
    assert Switch(0.5, 's2', 2.0, 1.0, None, 3.0).energy_loss == pytest.approx(0.75, rel=1e-15)


def test_the_event_writes_its_energies_only_when_it_has_them():
    e = Event(1.0, EventKind.IMPACT, 's1', 1.0, 0.5)
    assert 'kinetic_energy_before_j' not in e.as_dict() and 'kinetic_energy_after_j' not in e.as_dict()
    d = Event(1.0, EventKind.IMPACT, 's1', 1.0, 0.5, None, 10.0, 7.5).as_dict()
    assert (d['kinetic_energy_before_j'], d['kinetic_energy_after_j']) == (10.0, 7.5)


@pytest.mark.parametrize('value', [None, 'x', True, math.nan, math.inf, [1.0]])
def test_an_events_bad_energy_is_read_as_absent(value):
    assert _finite_or_none(value) is None


def test_an_events_energy_is_read_as_a_float():
    assert _finite_or_none(3) == 3.0 and isinstance(_finite_or_none(3), float)
