"""rosbag2 MCAP bags written by BagWriter, read back by independent readers (rosbags, mcap_ros2)."""

from __future__ import annotations

import errno
import warnings

import pytest
import yaml
from mcap.reader import make_reader
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader as Rosbag2Reader

from multistring_sim.errors import BagError, ConfigError, InputError
from multistring_sim.logs import bag_writer
from multistring_sim.logs.bag_reader import BagReader
from multistring_sim.logs.bag_writer import (
    SENSOR_DATA_QOS,
    BagClosedError,
    BagWriter,
    BagWriterConfig,
    QosProfile,
)
from multistring_sim.logs.samples import CONTRACT_TOPICS, contract_messages
from multistring_sim.logs.schemas import JAZZY
from tests.logs_helpers import RECEIVE_DELAY_NS, T0_NS, plain, write_contract_bag

with warnings.catch_warnings():
    warnings.simplefilter('ignore', DeprecationWarning)
    from mcap_ros2.decoder import DecoderFactory

SAMPLES = 150


@pytest.fixture(scope='module')
def contract_bag(tmp_path_factory):
    path = tmp_path_factory.mktemp('bags') / 'contract'
    written = write_contract_bag(path, SAMPLES)
    return path, written


def test_bag_round_trip_read_by_rosbags_anyreader(contract_bag):
    path, written = contract_bag
    got = {t: [] for t in written}
    with AnyReader([path]) as reader:
        for conn, timestamp, raw in reader.messages():
            got[conn.topic].append((timestamp, plain(reader.deserialize(raw, conn.msgtype))))
    for topic, items in written.items():
        assert got[topic] == [(log, plain(msg)) for log, _, msg in items], topic


def test_bag_round_trip_read_by_rosbags_rosbag2_reader(contract_bag):
    path, written = contract_bag
    with Rosbag2Reader(path) as reader:
        assert reader.message_count == SAMPLES * len(CONTRACT_TOPICS)
        conns = {c.topic: c for c in reader.connections}
        assert {t: c.msgtype for t, c in conns.items()} == CONTRACT_TOPICS
        for topic, conn in conns.items():
            assert conn.msgcount == SAMPLES
            assert conn.digest == JAZZY.schema(conn.msgtype).type_hash, topic
            assert conn.ext.serialization_format == 'cdr'
            qos = conn.ext.offered_qos_profiles[0]
            assert (qos.history.name, qos.depth, qos.reliability.name, qos.durability.name) == (
                'KEEP_LAST', 10, 'RELIABLE', 'VOLATILE')
        by_topic = {t: [] for t in written}
        for conn, timestamp, raw in reader.messages():
            by_topic[conn.topic].append((timestamp, plain(JAZZY.deserialize(raw, conn.msgtype))))
    for topic, items in written.items():
        assert by_topic[topic] == [(log, plain(msg)) for log, _, msg in items], topic


def test_bag_round_trip_read_by_mcap_ros2_with_log_and_publish_times(contract_bag):
    path, written = contract_bag
    got = {t: [] for t in written}
    with (path / 'contract_0.mcap').open('rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=False):
            got[channel.topic].append((message.log_time, message.publish_time, plain(decoded)))
    for topic, items in written.items():
        assert got[topic] == [(log, pub, plain(msg)) for log, pub, msg in items], topic
    # publish time = header stamp for stamped types, = log time (send time unknown) for Float64
    log, pub, _ = got['/lars/mass/pose'][3]
    assert pub == T0_NS + 3 * 1_000_000 and log > pub
    log, pub, _ = got['/lars/stability/margin'][3]
    assert pub == log


def test_round_trip_read_by_own_reader(contract_bag):
    path, written = contract_bag
    records = list(BagReader(path).records())
    assert len(records) == SAMPLES * len(CONTRACT_TOPICS)
    for topic, items in written.items():
        mine = [(r.log_time_ns, r.publish_time_ns, plain(r.message)) for r in records if r.topic == topic]
        assert mine == [(log, pub, plain(msg)) for log, pub, msg in items], topic


def test_mcap_file_carries_the_ros2_profile_metadata(contract_bag):
    path, _ = contract_bag
    with (path / 'contract_0.mcap').open('rb') as f:
        reader = make_reader(f)
        assert reader.get_header().profile == 'ros2'
        summary = reader.get_summary()
        assert summary is not None
        assert summary.statistics.message_count == SAMPLES * len(CONTRACT_TOPICS)
        assert summary.chunk_indexes and all(ci.compression == 'zstd' for ci in summary.chunk_indexes)
        assert all(ci.message_index_offsets for ci in summary.chunk_indexes)
        schemas = {s.name: s for s in summary.schemas.values()}
        assert set(schemas) == set(CONTRACT_TOPICS.values())
        for name, schema in schemas.items():
            assert schema.encoding == 'ros2msg'
            assert schema.data.decode() == JAZZY.schema(name).msgdef
        for channel in summary.channels.values():
            type_name = summary.schemas[channel.schema_id].name
            assert channel.message_encoding == 'cdr'
            assert channel.metadata['topic_type_hash'] == JAZZY.schema(type_name).type_hash
            qos = yaml.safe_load(channel.metadata['offered_qos_profiles'])
            assert qos == [QosProfile().to_dict()]
            assert qos[0]['reliability'] == 'reliable' and qos[0]['history'] == 'keep_last'
        records = list(reader.iter_metadata())
    assert [m.name for m in records] == ['rosbag2']
    inner = yaml.safe_load(records[0].metadata['serialized_metadata'])
    outer = yaml.safe_load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert inner == outer


def test_metadata_yaml_is_version_9_with_every_item(contract_bag):
    path, written = contract_bag
    info = yaml.safe_load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['version'] == 9
    assert info['storage_identifier'] == 'mcap'
    assert info['ros_distro'] == 'jazzy'
    assert info['relative_file_paths'] == ['contract_0.mcap']
    assert info['message_count'] == SAMPLES * len(CONTRACT_TOPICS)
    logs = sorted(log for items in written.values() for log, _, _ in items)
    assert info['starting_time'] == {'nanoseconds_since_epoch': logs[0]}
    assert info['duration'] == {'nanoseconds': logs[-1] - logs[0]}
    assert info['files'] == [{'path': 'contract_0.mcap',
                              'starting_time': {'nanoseconds_since_epoch': logs[0]},
                              'duration': {'nanoseconds': logs[-1] - logs[0]},
                              'message_count': SAMPLES * len(CONTRACT_TOPICS)}]
    topics = {t['topic_metadata']['name']: t for t in info['topics_with_message_count']}
    assert set(topics) == set(CONTRACT_TOPICS)
    for name, t in topics.items():
        meta = t['topic_metadata']
        assert t['message_count'] == SAMPLES
        assert meta['type'] == CONTRACT_TOPICS[name]
        assert meta['serialization_format'] == 'cdr'
        assert meta['type_description_hash'] == JAZZY.schema(meta['type']).type_hash
        assert isinstance(meta['offered_qos_profiles'], list)  # v9: a YAML list, string enums
        assert meta['offered_qos_profiles'][0]['durability'] == 'volatile'
        assert meta['offered_qos_profiles'][0]['deadline'] == {'sec': 9223372036, 'nsec': 854775807}


def test_non_default_qos_is_stored_for_playback(tmp_path):
    with BagWriter(tmp_path / 'qos') as w:
        w.add_topic('/lars/support/imu', 'sensor_msgs/msg/Imu', (SENSOR_DATA_QOS,))
        w.write('/lars/support/imu', contract_messages(0, T0_NS)['/lars/support/imu'], T0_NS)
    with Rosbag2Reader(tmp_path / 'qos') as reader:
        qos = reader.connections[0].ext.offered_qos_profiles[0]
    assert (qos.reliability.name, qos.depth) == ('BEST_EFFORT', 5)
    topics = BagReader(tmp_path / 'qos').topics()
    assert topics['/lars/support/imu'].offered_qos_profiles == (SENSOR_DATA_QOS,)


def test_split_by_size_lists_every_file(tmp_path):
    config = BagWriterConfig(chunk_size_bytes=16 * 1024, max_file_size_bytes=40 * 1024)
    written = write_contract_bag(tmp_path / 'big', 300, config=config)
    info = yaml.safe_load((tmp_path / 'big' / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    names = info['relative_file_paths']
    assert len(names) >= 3
    assert names == [f'big_{i}.mcap' for i in range(len(names))]
    assert sorted(p.name for p in (tmp_path / 'big').glob('*.mcap')) == sorted(names)
    assert [f['path'] for f in info['files']] == names
    assert sum(f['message_count'] for f in info['files']) == 300 * len(CONTRACT_TOPICS)
    for name in names[:-1]:  # each file is cut once the chunk just finished takes it past the limit
        with (tmp_path / 'big' / name).open('rb') as f:
            last = make_reader(f).get_summary().chunk_indexes[-1]
        assert last.chunk_start_offset < 40 * 1024
        assert last.chunk_start_offset + last.chunk_length + last.message_index_length >= 40 * 1024
    with AnyReader([tmp_path / 'big']) as reader:
        n = sum(1 for _ in reader.messages())
        assert n == 300 * len(CONTRACT_TOPICS)
    total = {t: len(v) for t, v in written.items()}
    assert {t: c for t, c in ((t['topic_metadata']['name'], t['message_count'])
                              for t in info['topics_with_message_count'])} == total


def test_split_by_duration_keeps_each_file_within_the_span(tmp_path):
    config = BagWriterConfig(max_file_duration_s=0.05)
    write_contract_bag(tmp_path / 'long', 200, config=config)  # 0.2 s of 1 kHz cycles
    info = yaml.safe_load((tmp_path / 'long' / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert len(info['files']) == 4
    for f in info['files']:
        assert f['duration']['nanoseconds'] < 50_000_000
        assert f['message_count'] == 50 * len(CONTRACT_TOPICS)
    records = list(BagReader(tmp_path / 'long').records(decode=False))
    assert len(records) == 200 * len(CONTRACT_TOPICS)
    with Rosbag2Reader(tmp_path / 'long') as reader:
        assert sum(1 for _ in reader.messages()) == 200 * len(CONTRACT_TOPICS)


def test_chunks_close_after_the_chunk_interval(tmp_path):
    config = BagWriterConfig(chunk_interval_s=0.01)
    write_contract_bag(tmp_path / 'fine', 100, config=config)  # 0.1 s
    with (tmp_path / 'fine' / 'fine_0.mcap').open('rb') as f:
        chunks = make_reader(f).get_summary().chunk_indexes
    assert 9 <= len(chunks) <= 11
    assert all(c.message_end_time - c.message_start_time < 10_000_000 + RECEIVE_DELAY_NS for c in chunks)


def test_existing_bag_is_never_written_over(contract_bag):
    path, _ = contract_bag
    before = (path / 'contract_0.mcap').read_bytes()
    with pytest.raises(BagError, match=str(path)):
        BagWriter(path)
    assert (path / 'contract_0.mcap').read_bytes() == before


def test_unwritable_path_is_a_bag_error_naming_it(tmp_path):
    blocker = tmp_path / 'a_file'
    blocker.write_text('x')
    with pytest.raises(BagError, match=r'a_file/bag.*cannot create'):
        BagWriter(blocker / 'bag')


def _fail_after(monkeypatch, limit, err=errno.ENOSPC):
    real = bag_writer._os_write
    state = {'n': 0}

    def write(fd, data):
        if state['n'] + len(data) > limit:
            raise OSError(err, 'No space left on device')
        state['n'] += len(data)
        return real(fd, data)

    monkeypatch.setattr(bag_writer, '_os_write', write)


def test_full_disk_is_a_bag_error_and_keeps_what_was_written(tmp_path, monkeypatch):
    config = BagWriterConfig(chunk_size_bytes=4096)
    _fail_after(monkeypatch, 30_000)
    writer = BagWriter(tmp_path / 'full', config=config)
    k = 0
    with pytest.raises(BagError) as info:
        while True:
            for topic, msg in contract_messages(k, T0_NS + k * 1_000_000).items():
                writer.write(topic, msg, T0_NS + k * 1_000_000)
            k += 1
    text = str(info.value)
    assert 'full_0.mcap' in text and 'disk full' in text and 'bag repair' in text
    with pytest.raises(BagClosedError):
        writer.write('/lars/stability/margin', contract_messages(0, T0_NS)['/lars/stability/margin'], T0_NS)
    writer.close()  # no error, no further bytes
    kept = (tmp_path / 'full' / 'full_0.mcap').stat().st_size
    assert 20_000 < kept <= 30_000
    monkeypatch.undo()
    reader = BagReader(tmp_path / 'full', allow_truncated=True)
    records = list(reader.records())
    assert len(records) > 0 and reader.problems


def test_close_from_a_signal_handler_during_a_write_finishes_the_bag(tmp_path, monkeypatch):
    """A handler that runs while a write is inside the file I/O: the close follows that write."""
    writer = BagWriter(tmp_path / 'sig', config=BagWriterConfig(chunk_size_bytes=2048))
    real = bag_writer._os_write
    calls = {'n': 0}

    def write(fd, data):
        calls['n'] += 1
        if calls['n'] == 3:  # inside a chunk write of writer.write(): the "signal" arrives
            writer.close()
            assert not (tmp_path / 'sig' / 'metadata.yaml').exists()  # deferred, not done yet
        return real(fd, data)

    monkeypatch.setattr(bag_writer, '_os_write', write)
    n = 0
    with pytest.raises(BagClosedError):
        for k in range(10_000):
            for topic, msg in contract_messages(k, T0_NS + k * 1_000_000).items():
                writer.write(topic, msg, T0_NS + k * 1_000_000)
                n += 1
    assert writer.closed
    records = list(BagReader(tmp_path / 'sig').records())
    assert len(records) == n
    with AnyReader([tmp_path / 'sig']) as reader:
        assert sum(1 for _ in reader.messages()) == n


def test_close_is_idempotent(tmp_path):
    writer = BagWriter(tmp_path / 'twice')
    writer.write('/lars/stability/margin', contract_messages(0, T0_NS)['/lars/stability/margin'], T0_NS)
    writer.close()
    first = (tmp_path / 'twice' / 'twice_0.mcap').read_bytes()
    writer.close()
    assert (tmp_path / 'twice' / 'twice_0.mcap').read_bytes() == first


def test_write_raw_stores_the_bytes_unchanged(tmp_path):
    msg = contract_messages(7, T0_NS)['/lars/strings/state']
    data = JAZZY.serialize(msg)
    with BagWriter(tmp_path / 'raw') as w:
        w.add_topic('/lars/strings/state', 'sensor_msgs/msg/JointState')
        w.write_raw('/lars/strings/state', data, T0_NS + 5, T0_NS + 1)
    [rec] = list(BagReader(tmp_path / 'raw').records(decode=False))
    assert (rec.message, rec.log_time_ns, rec.publish_time_ns) == (data, T0_NS + 5, T0_NS + 1)


def test_message_of_the_wrong_type_is_refused(tmp_path):
    msgs = contract_messages(0, T0_NS)
    with BagWriter(tmp_path / 'wrong') as w:
        w.write('/lars/mass/pose', msgs['/lars/mass/pose'], T0_NS)
        with pytest.raises(InputError, match='/lars/mass/pose'):
            w.write('/lars/mass/pose', msgs['/lars/stability/margin'], T0_NS)
        with pytest.raises(ConfigError, match='topic'):
            w.add_topic('no_slash', 'std_msgs/msg/Float64')
        with pytest.raises(InputError, match='negative'):
            w.write('/lars/mass/pose', msgs['/lars/mass/pose'], -1)


@pytest.mark.parametrize('kwargs', [{'compression': 'gzip'}, {'chunk_size_bytes': 10},
                                    {'chunk_interval_s': -1.0}, {'max_file_size_bytes': 5},
                                    {'max_file_duration_s': float('nan')}])
def test_writer_config_rejects_bad_values(kwargs):
    key = next(iter(kwargs))
    with pytest.raises(ConfigError, match=key):
        BagWriterConfig(**kwargs)


def test_qos_profile_rejects_unknown_policy():
    with pytest.raises(ConfigError, match='reliability'):
        QosProfile(reliability='sometimes')


def test_flush_puts_the_open_chunk_on_disk(tmp_path):
    msg = contract_messages(0, T0_NS)['/lars/stability/margin']
    with BagWriter(tmp_path / 'flush') as w:
        assert w.open_chunk_since_ns is None
        w.write('/lars/stability/margin', msg, T0_NS + 7)
        assert w.open_chunk_since_ns == T0_NS + 7
        size = (tmp_path / 'flush' / 'flush_0.mcap').stat().st_size
        w.flush()
        assert w.open_chunk_since_ns is None
        assert (tmp_path / 'flush' / 'flush_0.mcap').stat().st_size > size
        reader = BagReader(tmp_path / 'flush', allow_truncated=True)
        assert len(list(reader.records())) == 1  # readable before the close


def test_write_accepts_messages_of_the_dds_transport(tmp_path):
    pytest.importorskip('cyclonedds', reason='the DDS transport needs cyclonedds')
    from multistring_sim.ros.transport_dds import msg_type
    Float64 = msg_type('std_msgs/msg/Float64')
    with BagWriter(tmp_path / 'dds') as w:
        w.write('/lars/stability/margin', Float64(data=0.25), T0_NS)
    [rec] = list(BagReader(tmp_path / 'dds').records())
    assert (rec.type_name, rec.message.data) == ('std_msgs/msg/Float64', 0.25)
