"""repair_bag / `multistring-sim bag repair`: complete a killed writer's bag, never losing input data."""

from __future__ import annotations

import hashlib
import shutil
import warnings

import pytest
import yaml
from mcap.reader import make_reader
from rosbags.highlevel import AnyReader

from multistring_sim.errors import BagError
from multistring_sim.logs.bag_reader import BagReader, file_is_complete, read_bag
from multistring_sim.logs.bag_writer import BagWriterConfig
from multistring_sim.logs.repair import repair_bag
from multistring_sim.logs.samples import CONTRACT_TOPICS
from tests.logs_helpers import plain, write_contract_bag

with warnings.catch_warnings():
    warnings.simplefilter('ignore', DeprecationWarning)
    from mcap_ros2.decoder import DecoderFactory

N = len(CONTRACT_TOPICS)


@pytest.fixture(scope='module')
def master(tmp_path_factory):
    path = tmp_path_factory.mktemp('repair') / 'rec'
    write_contract_bag(path, 120, config=BagWriterConfig(chunk_interval_s=0.01,
                                                         max_file_duration_s=0.05))
    return path  # files rec_0 .. rec_2 (50, 50, 20 cycles), chunks of about 10 cycles


@pytest.fixture
def bag(master, tmp_path):
    copy = tmp_path / 'rec'
    shutil.copytree(master, copy)
    return copy


def _digest(path):
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(path.iterdir())}


def _kill_like(bag, keep_chunks):
    """What SIGKILL leaves: last file cut after `keep_chunks` chunks, no summary, no metadata.yaml."""
    last = sorted(bag.glob('*.mcap'))[-1]
    with last.open('rb') as f:
        indexes = make_reader(f).get_summary().chunk_indexes
    ci = indexes[keep_chunks]
    with last.open('r+b') as f:
        f.truncate(ci.chunk_start_offset + ci.chunk_length // 2)  # inside the next chunk
    (bag / 'metadata.yaml').unlink()
    return last


def test_repair_completes_a_killed_bag_with_every_complete_chunk(bag):
    last = _kill_like(bag, keep_chunks=1)
    before = read_bag(bag, allow_truncated=True)
    cut_bytes = last.read_bytes()
    report = repair_bag(bag)
    assert report.rewritten == [last]
    assert file_is_complete(last)
    after = read_bag(bag)  # strict: complete now
    assert [(r.topic, r.log_time_ns, r.publish_time_ns, plain(r.message)) for r in after] == [
        (r.topic, r.log_time_ns, r.publish_time_ns, plain(r.message)) for r in before]
    assert 100 * N < len(after) < 120 * N  # two complete files and the first chunk of the third
    (backup,) = [p for p in report.backups if p.name == 'rec_2.mcap']
    assert backup.read_bytes() == cut_bytes  # the input, byte for byte
    assert backup.parent.parent == bag.parent and backup.parent.name.startswith('rec.orig')  # beside the bag
    assert sorted(p.name for p in bag.iterdir()) == ['metadata.yaml', 'rec_0.mcap', 'rec_1.mcap', 'rec_2.mcap']


def test_repair_keeps_the_metadata_yaml_it_replaces_beside_the_bag(bag):
    _kill_like(bag, keep_chunks=1)
    (bag / 'metadata.yaml').write_text('rosbag2_bagfile_information: {version: 9, files: []}\n')
    original = (bag / 'metadata.yaml').read_bytes()
    report = repair_bag(bag)
    assert report.metadata_written
    (kept,) = [p for p in report.backups if p.name == 'metadata.yaml']
    assert kept.read_bytes() == original and kept.parent.parent == bag.parent
    assert not list(bag.glob('*.orig*')) and BagReader(bag).metadata is not None


def test_repaired_bag_is_read_by_rosbags_and_mcap_ros2(bag):
    _kill_like(bag, keep_chunks=0)
    expected = read_bag(bag, allow_truncated=True)
    repair_bag(bag)
    with AnyReader([bag]) as reader:
        got = [(c.topic, t, plain(reader.deserialize(raw, c.msgtype))) for c, t, raw in reader.messages()]
    assert sorted(got, key=lambda x: (x[1], x[0])) == sorted(
        [(r.topic, r.log_time_ns, plain(r.message)) for r in expected], key=lambda x: (x[1], x[0]))
    n = 0
    for path in sorted(bag.glob('*.mcap')):
        with path.open('rb') as f:
            reader = make_reader(f, decoder_factories=[DecoderFactory()])
            n += sum(1 for _ in reader.iter_decoded_messages())
            names = [m.name for m in reader.iter_metadata()]
            assert names == ['rosbag2']
    assert n == len(expected)


def test_rebuilt_metadata_lists_every_file_and_count(bag):
    _kill_like(bag, keep_chunks=1)
    expected = read_bag(bag, allow_truncated=True)
    repair_bag(bag)
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['version'] == 9
    assert info['relative_file_paths'] == ['rec_0.mcap', 'rec_1.mcap', 'rec_2.mcap']
    assert info['message_count'] == len(expected)
    counts = {t['topic_metadata']['name']: t['message_count'] for t in info['topics_with_message_count']}
    assert counts == {t: sum(r.topic == t for r in expected) for t in CONTRACT_TOPICS}
    assert [f['message_count'] for f in info['files']][:2] == [50 * N, 50 * N]


def test_metadata_rebuilt_from_complete_files_equals_the_writers(master, bag):
    (bag / 'metadata.yaml').unlink()
    report = repair_bag(bag)
    assert report.rewritten == [] and report.metadata_written
    assert yaml.safe_load((bag / 'metadata.yaml').read_text()) == yaml.safe_load(
        (master / 'metadata.yaml').read_text())


def test_repair_of_a_complete_bag_changes_nothing(bag):
    before = _digest(bag)
    report = repair_bag(bag)
    assert not report.changed
    assert _digest(bag) == before


def test_corrupt_chunk_stops_the_repair_before_any_change(bag):
    last = _kill_like(bag, keep_chunks=1)
    with (bag / 'rec_0.mcap').open('rb') as f:
        ci = make_reader(f).get_summary().chunk_indexes[1]
    with (bag / 'rec_0.mcap').open('r+b') as f:
        f.seek(ci.chunk_start_offset + ci.chunk_length - 30)
        f.write(b'\xff' * 8)
    before = _digest(bag)
    with pytest.raises(BagError, match=r'rec_0\.mcap: corrupt at byte'):
        repair_bag(bag)
    assert _digest(bag) == before
    assert not file_is_complete(last)


def test_no_backup_option_leaves_no_orig_file(bag):
    _kill_like(bag, keep_chunks=1)
    siblings = set(bag.parent.iterdir())
    repair_bag(bag, keep_backup=False)
    assert not list(bag.glob('*.orig*')) and set(bag.parent.iterdir()) == siblings
    assert BagReader(bag).files == [bag / f'rec_{i}.mcap' for i in range(3)]


def test_leftover_temporary_copy_of_an_interrupted_repair_is_replaced(bag):
    last = _kill_like(bag, keep_chunks=1)
    (bag / 'rec_2.mcap.repair.tmp').write_bytes(b'half a copy')
    repair_bag(bag)
    assert not (bag / 'rec_2.mcap.repair.tmp').exists()
    assert file_is_complete(last)


def test_bare_mcap_file_is_completed_in_place(bag, tmp_path):
    last = _kill_like(bag, keep_chunks=1)
    bare = tmp_path / 'bare.mcap'
    shutil.copyfile(last, bare)
    n = len(read_bag(bare, allow_truncated=True))
    report = repair_bag(bare)
    assert report.rewritten == [bare] and len(read_bag(bare)) == n
    assert (tmp_path / 'bare.mcap.orig').exists()


def test_missing_bag_is_named(tmp_path):
    with pytest.raises(BagError, match='gone: no such bag'):
        repair_bag(tmp_path / 'gone')
