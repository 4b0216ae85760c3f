"""`multistring-sim bag repair BAG` and `multistring-sim bag info BAG`."""

from __future__ import annotations

import argparse
import importlib.util
import shutil

import pytest
from mcap.reader import make_reader

from multistring_sim.cli import bag_cmd
from multistring_sim.logs.bag_reader import read_bag
from multistring_sim.logs.bag_writer import BagWriterConfig
from multistring_sim.logs.samples import CONTRACT_TOPICS
from tests.logs_helpers import write_contract_bag


def run(argv):
    parser = argparse.ArgumentParser(prog='multistring-sim')
    sub = parser.add_subparsers(dest='command', required=True)
    bag_cmd.register(sub)
    args = parser.parse_args(argv)
    return args.func(args)


@pytest.fixture
def killed_bag(tmp_path):
    path = tmp_path / 'killed'
    write_contract_bag(path, 60, config=BagWriterConfig(chunk_interval_s=0.01))
    mcap = path / 'killed_0.mcap'
    with mcap.open('rb') as f:
        ci = make_reader(f).get_summary().chunk_indexes[3]
    with mcap.open('r+b') as f:
        f.truncate(ci.chunk_start_offset + 100)
    (path / 'metadata.yaml').unlink()
    return path


def test_bag_repair_command_completes_the_bag(killed_bag, capsys):
    n = len(read_bag(killed_bag, allow_truncated=True))
    assert run(['bag', 'repair', str(killed_bag)]) == 0
    out = capsys.readouterr().out
    assert 'rewrote killed_0.mcap' in out and f'{n} messages recovered' in out
    assert len(read_bag(killed_bag)) == n


def test_bag_info_reports_an_incomplete_bag_with_exit_code_1(killed_bag, capsys):
    assert run(['bag', 'info', str(killed_bag)]) == 1
    out = capsys.readouterr().out
    assert 'Complete: no' in out and 'truncated at byte' in out


def test_bag_info_lists_topics_types_and_counts(killed_bag, capsys):
    run(['bag', 'repair', str(killed_bag), '--no-backup'])
    capsys.readouterr()
    assert run(['bag', 'info', str(killed_bag)]) == 0
    out = capsys.readouterr().out
    assert 'Complete: yes' in out
    for topic, type_name in CONTRACT_TOPICS.items():
        assert topic in out and type_name in out
    assert 'reliable/volatile/depth 10' in out


@pytest.mark.skipif(importlib.util.find_spec('multistring_sim.cli.simulate_cmd') is None,
                    reason='cli/main.py also registers simulate_cmd, which is not in the tree yet')
def test_main_entry_point_runs_bag_repair(killed_bag, tmp_path):
    from multistring_sim.cli.main import main
    copy = tmp_path / 'copy'
    shutil.copytree(killed_bag, copy)
    assert main(['bag', 'repair', str(copy)]) == 0
    assert main(['bag', 'repair', str(tmp_path / 'missing')]) == 2
