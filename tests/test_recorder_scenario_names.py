"""The recorder takes the wrenches to record from the simulator's scenario file (issue 13: a network's fall
and slings), in process on the memory transport."""

from __future__ import annotations

from pathlib import Path

import pytest

from multistring_sim.errors import ConfigError
from multistring_sim.ros.memory_transport import MemoryBus, MemoryNode
from multistring_sim.ros.recorder_node import Recorder

REPO = Path(__file__).resolve().parents[1]
DAVIT = str(REPO / 'config' / 'davit_rescue_boat_lowering.yaml')
RAMP = str(REPO / 'config' / 'thesis_four_string_ramp.yaml')


def _wrenches(tmp_path, **params):
    node = MemoryNode('recorder', parameter_overrides={'bag_path': str(tmp_path / 'bag'), **params}, bus=MemoryBus())
    rec = Recorder(node)
    try:
        return [t for t in rec.topics if t.startswith('/strings/') and t.endswith('/wrench')]
    finally:
        rec.close()


def test_a_networks_fall_and_slings_come_from_the_scenario_file(tmp_path):
    assert _wrenches(tmp_path, scenario_file=DAVIT) == [f'/strings/{n}/wrench' for n in ('fall', 's1', 's2', 's3',
                                                                                            's4')]


def test_a_presets_strings_come_from_the_scenario_file_and_the_default_stays_two(tmp_path):
    assert _wrenches(tmp_path / 'a', scenario_file=RAMP) == [f'/strings/s{i}/wrench' for i in range(1, 5)]
    assert _wrenches(tmp_path / 'b') == ['/strings/s1/wrench', '/strings/s2/wrench']


def test_string_names_with_a_scenario_file_choose_among_its_strings(tmp_path):
    assert _wrenches(tmp_path / 'a', scenario_file=DAVIT, string_names=['fall']) == ['/strings/fall/wrench']
    with pytest.raises(ConfigError) as err:
        _wrenches(tmp_path / 'b', scenario_file=DAVIT, string_names=['fall', 's9'])
    assert err.value.key == 'string_names' and 's4' in err.value.allowed
    assert not (tmp_path / 'b' / 'bag').exists()  # refused before the bag folder exists
