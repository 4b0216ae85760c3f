"""BagReader: every way a bag can be broken gives a BagError naming the file and the problem."""

from __future__ import annotations

import hashlib
import shutil

import pytest
from mcap.reader import make_reader
from mcap.records import Chunk, Message
from mcap.stream_reader import StreamReader, breakup_chunk
from mcap.writer import Writer

from multistring_sim.errors import BagError
from multistring_sim.logs.bag_reader import BagReader, file_is_complete, read_bag
from multistring_sim.logs.bag_writer import BagWriterConfig
from multistring_sim.logs.samples import CONTRACT_TOPICS
from multistring_sim.logs.schemas import MSGDEF_SEPARATOR
from tests.logs_helpers import T0_NS, plain, write_contract_bag

SAMPLES = 100


@pytest.fixture(scope='module')
def master(tmp_path_factory):
    path = tmp_path_factory.mktemp('reader') / 'master'
    write_contract_bag(path, SAMPLES, config=BagWriterConfig(chunk_interval_s=0.01))
    return path


@pytest.fixture
def bag(master, tmp_path):
    copy = tmp_path / 'master'
    shutil.copytree(master, copy)
    return copy


def _digest(path):
    h = hashlib.sha256()
    for p in sorted(path.rglob('*')):
        h.update(p.name.encode())
        if p.is_file():
            h.update(p.read_bytes())
    return h.hexdigest()


def _chunks(mcap_path):
    """[(start offset, end offset, messages in it)] of each chunk."""
    with mcap_path.open('rb') as f:
        indexes = make_reader(f).get_summary().chunk_indexes
    with mcap_path.open('rb') as f:
        chunks = [r for r in StreamReader(f, emit_chunks=True).records if isinstance(r, Chunk)]
    return [(ci.chunk_start_offset, ci.chunk_start_offset + ci.chunk_length,
             sum(isinstance(r, Message) for r in breakup_chunk(c)))
            for ci, c in zip(indexes, chunks, strict=True)]


def test_complete_bag_reads_every_message_as_a_directory_and_as_a_bare_file(master):
    assert len(read_bag(master)) == SAMPLES * len(CONTRACT_TOPICS)
    assert len(read_bag(master / 'master_0.mcap')) == SAMPLES * len(CONTRACT_TOPICS)


def test_topic_filter_reads_only_those_topics(master):
    records = read_bag(master, ['/lars/mass/pose'])
    assert len(records) == SAMPLES and {r.topic for r in records} == {'/lars/mass/pose'}


def test_missing_bag_names_the_path(tmp_path):
    with pytest.raises(BagError, match=r'nothing_here: no such bag'):
        BagReader(tmp_path / 'nothing_here')


def test_missing_metadata_yaml_is_refused_unless_truncation_is_allowed(bag):
    (bag / 'metadata.yaml').unlink()
    with pytest.raises(BagError, match=r'metadata\.yaml: missing'):
        BagReader(bag)
    assert len(read_bag(bag, allow_truncated=True)) == SAMPLES * len(CONTRACT_TOPICS)


def test_file_listed_in_metadata_but_missing_is_named(bag):
    (bag / 'master_0.mcap').unlink()
    with pytest.raises(BagError, match=r'master_0\.mcap: listed in .*metadata\.yaml but missing'):
        BagReader(bag)


def test_malformed_metadata_yaml_is_named(bag):
    (bag / 'metadata.yaml').write_text('rosbag2_bagfile_information: [unclosed\n')
    with pytest.raises(BagError, match=r'metadata\.yaml: not valid YAML'):
        BagReader(bag)
    (bag / 'metadata.yaml').write_text('something_else: 1\n')
    with pytest.raises(BagError, match=r'metadata\.yaml: no rosbag2_bagfile_information'):
        BagReader(bag)


def test_file_that_is_not_mcap_is_named(tmp_path):
    bogus = tmp_path / 'bogus.mcap'
    bogus.write_text('this is a text file, not a bag\n')
    with pytest.raises(BagError, match=r'bogus\.mcap: not an MCAP file'):
        read_bag(bogus, allow_truncated=True)


@pytest.mark.parametrize('allow_truncated', [False, True])
@pytest.mark.parametrize('head', [b'this is a text file, not a bag\n', b'\x89MCAP1\r\n rest', b'PK'])
def test_foreign_file_is_not_an_mcap_file_never_truncated(tmp_path, head, allow_truncated):
    bogus = tmp_path / 'bogus.mcap'
    bogus.write_bytes(head)
    with pytest.raises(BagError, match=r'bogus\.mcap: not an MCAP file') as err:
        list(BagReader(bogus, allow_truncated=allow_truncated))
    assert 'truncated' not in str(err.value) and 'repair' not in str(err.value)


def test_file_shorter_than_the_magic_that_begins_it_is_truncated(tmp_path):
    short = tmp_path / 'short.mcap'
    short.write_bytes(b'\x89MCA')
    with pytest.raises(BagError, match=r'short\.mcap: truncated'):
        BagReader(short)
    assert list(BagReader(short, allow_truncated=True)) == []


def test_truncated_file_is_refused_naming_it(bag):
    mcap = bag / 'master_0.mcap'
    start, end, _ = _chunks(mcap)[4]
    with mcap.open('r+b') as f:
        f.truncate((start + end) // 2)
    assert not file_is_complete(mcap)
    with pytest.raises(BagError, match=r'master_0\.mcap: truncated'):
        BagReader(bag)


@pytest.mark.parametrize('chunk', [0, 3, 7])
def test_truncated_file_reads_up_to_the_last_complete_chunk(bag, chunk):
    mcap = bag / 'master_0.mcap'
    chunks = _chunks(mcap)
    start, end, _ = chunks[chunk]
    with mcap.open('r+b') as f:
        f.truncate((start + end) // 2)
    expected = sum(n for _, _, n in chunks[:chunk])
    reader = BagReader(bag, allow_truncated=True)
    records = list(reader.records())
    assert len(records) == expected
    assert len(reader.problems) == 1 and 'master_0.mcap: truncated at byte' in reader.problems[0]


def test_truncated_records_match_the_complete_ones(master, tmp_path):
    full = read_bag(master)
    mcap = tmp_path / 'cut.mcap'
    shutil.copyfile(master / 'master_0.mcap', mcap)
    start, end, _ = _chunks(mcap)[5]
    with mcap.open('r+b') as f:
        f.truncate(end + 3)  # cut inside the message index right after chunk 5
    records = read_bag(mcap, allow_truncated=True)
    n = sum(c[2] for c in _chunks(master / 'master_0.mcap')[:6])
    assert len(records) == n
    assert [(r.topic, r.log_time_ns, plain(r.message)) for r in records] == [
        (r.topic, r.log_time_ns, plain(r.message)) for r in full[:n]]


def test_corrupt_chunk_is_named_with_its_offset(bag):
    mcap = bag / 'master_0.mcap'
    start, end, _ = _chunks(mcap)[2]
    with mcap.open('r+b') as f:
        f.seek(end - 40)
        byte = f.read(1)
        f.seek(end - 40)
        f.write(bytes([byte[0] ^ 0xFF]))
    with pytest.raises(BagError, match=rf'master_0\.mcap: corrupt at byte {start}'):
        read_bag(bag)


@pytest.mark.parametrize('allow_truncated', [False, True])
def test_record_length_past_the_end_of_a_complete_file_is_corruption(bag, allow_truncated):
    mcap = bag / 'master_0.mcap'
    start, _, _ = _chunks(mcap)[1]
    with mcap.open('r+b') as f:
        f.seek(start + 1)
        f.write((2**40).to_bytes(8, 'little'))
    with pytest.raises(BagError, match=rf'master_0\.mcap: corrupt at byte {start}: record of'):
        list(BagReader(mcap, allow_truncated=allow_truncated).records())


def _raw_mcap(path, schema_name, schema_encoding, schema_data, message_encoding='cdr'):
    with path.open('wb') as f:
        w = Writer(f)
        w.start(profile='ros2')
        sid = w.register_schema(schema_name, schema_encoding, schema_data)
        cid = w.register_channel('/odd', message_encoding, sid)
        w.add_message(cid, T0_NS, b'\x00\x01\x00\x00' + bytes(8), T0_NS)  # CDR header, one float64
        w.finish()


def test_unknown_type_without_definition_is_named(tmp_path):
    path = tmp_path / 'unknown.mcap'
    _raw_mcap(path, 'my_pkg/msg/Mystery', 'ros2msg', b'')
    with pytest.raises(BagError, match=r'unknown\.mcap: topic /odd has unknown type my_pkg/msg/Mystery'):
        read_bag(path)
    [raw] = list(BagReader(path).records(decode=False))  # the bytes stay readable
    assert raw.type_name == 'my_pkg/msg/Mystery'


def test_type_outside_jazzy_is_decoded_from_the_bags_own_definition(tmp_path):
    path = tmp_path / 'custom.mcap'
    text = 'my_pkg/Inner inner\n' + MSGDEF_SEPARATOR + '\nMSG: my_pkg/Inner\nfloat64 value\n'
    _raw_mcap(path, 'my_pkg/msg/Outer', 'ros2msg', text.encode())
    [record] = read_bag(path)
    assert record.message.inner.value == 0.0


def test_schema_in_another_encoding_is_refused(tmp_path):
    path = tmp_path / 'proto.mcap'
    _raw_mcap(path, 'my_pkg/msg/Proto', 'protobuf', b'\x0a\x05hello')
    with pytest.raises(BagError, match=r'proto\.mcap: .*unknown type my_pkg/msg/Proto.*protobuf'):
        read_bag(path)


def test_message_encoding_other_than_cdr_is_refused(tmp_path):
    path = tmp_path / 'json.mcap'
    _raw_mcap(path, 'std_msgs/msg/Float64', 'ros2msg', b'float64 data\n', message_encoding='json')
    with pytest.raises(BagError, match=r"json\.mcap: topic /odd uses message encoding 'json'"):
        read_bag(path)


def test_message_that_does_not_decode_is_named(tmp_path):
    path = tmp_path / 'short.mcap'
    with path.open('wb') as f:
        w = Writer(f)
        w.start(profile='ros2')
        sid = w.register_schema('sensor_msgs/msg/JointState', 'ros2msg', b'')
        cid = w.register_channel('/lars/strings/state', 'cdr', sid)
        w.add_message(cid, T0_NS, b'\x00\x01\x00\x00\x01', T0_NS)
        w.finish()
    with pytest.raises(BagError, match=r'short\.mcap: message on /lars/strings/state .* does not decode'):
        read_bag(path)


def test_reading_never_changes_the_input(bag):
    before = _digest(bag)
    read_bag(bag)
    BagReader(bag).topics()
    list(BagReader(bag, allow_truncated=True).records(decode=False))
    assert _digest(bag) == before
