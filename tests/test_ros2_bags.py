"""Real rosbag2 (``ros2 bag info``) on a bag that ``bag repair`` completed: the bag folder holds the
bag and nothing else, so rosbag2's size and counts are the bag's (issue 12.9).  Needs the ``ros2``
command (a sourced Jazzy environment, as ``.ci/run`` makes one); elsewhere it skips."""

from __future__ import annotations

import os
import re
import shutil
import subprocess

import pytest
from mcap.reader import make_reader

from multistring_sim.logs.bag_writer import BagWriterConfig
from multistring_sim.logs.repair import repair_bag
from multistring_sim.logs.samples import CONTRACT_TOPICS
from tests.logs_helpers import write_contract_bag

if shutil.which('ros2') is None:
    pytest.skip('the ros2 command is not on PATH: source a ROS 2 Jazzy environment', allow_module_level=True)

pytestmark = pytest.mark.rclpy

UNITS = {'B': 1, 'KiB': 1024, 'MiB': 1024 ** 2}


def test_ros2_bag_info_of_a_repaired_bag_counts_only_the_bag(tmp_path):
    bag = tmp_path / 'rec'
    write_contract_bag(bag, 120, config=BagWriterConfig(chunk_interval_s=0.01, max_file_duration_s=0.05))
    last = sorted(bag.glob('*.mcap'))[-1]
    with last.open('rb') as f:  # what SIGKILL leaves: the last file cut inside a chunk, no metadata.yaml
        ci = make_reader(f).get_summary().chunk_indexes[1]
    with last.open('r+b') as f:
        f.truncate(ci.chunk_start_offset + ci.chunk_length // 2)
    (bag / 'metadata.yaml').unlink()
    report = repair_bag(bag)
    assert report.backups and all(p.parent.parent == tmp_path for p in report.backups)
    r = subprocess.run(['ros2', 'bag', 'info', str(bag)], capture_output=True, text=True, timeout=120,
                       env=dict(os.environ))
    assert r.returncode == 0, r.stderr
    size = re.search(r'Bag size:\s+([\d.]+) (B|KiB|MiB)', r.stdout)
    assert size, r.stdout
    # rosbag2 counts every file in the folder: with the originals kept inside it was about twice this
    assert sorted(p.suffix for p in bag.iterdir()) == ['.mcap'] * 3 + ['.yaml']
    on_disk = sum(p.stat().st_size for p in bag.iterdir())
    assert abs(float(size.group(1)) * UNITS[size.group(2)] - on_disk) <= 0.05 * UNITS[size.group(2)]
    count = int(re.search(r'Messages:\s+(\d+)', r.stdout).group(1))
    assert count == report.message_count and count > len(CONTRACT_TOPICS)
