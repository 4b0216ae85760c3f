"""The recorder node over Cyclone DDS (loopback): 10 topics at 1 kHz for 10 s, zero loss per topic.

Each test takes ROS_DOMAIN_IDs no other process on this host holds (tests/dds_domains.py).  The
tests count messages, never wall time: the pace a shared machine reaches is printed here and
measured by bench/bench_bag_recorder.py.
"""

from __future__ import annotations

import dataclasses
import os
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip('cyclonedds', reason='the DDS transport needs the cyclonedds package')

from cyclonedds._clayer import ddspy_write  # noqa: E402
from mcap.reader import make_reader  # noqa: E402
from rosbags.highlevel import AnyReader  # noqa: E402

from multistring_sim.logs.bag_reader import BagReader, file_is_complete, read_bag  # noqa: E402
from multistring_sim.logs.repair import repair_bag  # noqa: E402
from multistring_sim.logs.samples import CONTRACT_TOPICS, contract_messages  # noqa: E402
from multistring_sim.logs.schemas import JAZZY  # noqa: E402
from multistring_sim.ros.node_api import DEFAULT_QOS  # noqa: E402
from multistring_sim.ros.transport_dds import DdsNode, msg_type  # noqa: E402
from multistring_sim.testing import stop_process  # noqa: E402
from tests.dds_domains import allocate_domain_id  # noqa: E402
from tests.logs_helpers import plain  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
#: The recorder's transport (``.ci/run`` runs this file again on rclpy); the publishers here are DDS.
TRANSPORT = os.environ.get('MULTISTRING_SIM_TRANSPORT') or 'dds'
T0_NS = 1_700_000_000_000_000_000
#: the ten high-rate topics of a four-string simulator (markers and /diagnostics come slower)
LOAD_TOPICS = [t for t in CONTRACT_TOPICS if t not in ('/lars/markers', '/diagnostics')]

with warnings.catch_warnings():
    warnings.simplefilter('ignore', DeprecationWarning)
    from mcap_ros2.decoder import DecoderFactory

pytestmark = [pytest.mark.dds, pytest.mark.slow]


def to_dds(obj):
    """A rosbags message as the DDS transport's message class (same field names)."""
    if hasattr(obj, '__msgtype__'):
        fields = {f.name: to_dds(getattr(obj, f.name)) for f in dataclasses.fields(obj)
                  if f.name != '__msgtype__' and not f.name.isupper()}
        return msg_type(obj.__msgtype__)(**fields)
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, list):
        return [to_dds(x) for x in obj]
    return obj


def start_recorder(bag: Path, domain: int, *extra: str) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get('PYTHONPATH', ''),
               ROS_DOMAIN_ID=str(domain), MULTISTRING_SIM_DDS_LOOPBACK='1', ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONFAULTHANDLER='1')  # a hang found by stop_process prints every thread's stack
    cmd = [sys.executable, '-m', 'multistring_sim.ros.recorder_node', '--transport', TRANSPORT, '--ros-args',
           '-r', '__ns:=/lars', '-p', f'bag_path:={bag}', '-p', 'string_names:=[s1, s2, s3, s4]', *extra]
    return subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def wait_matched(publishers, proc, timeout_s=60.0):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if all(p.matched_count() >= 1 for p in publishers):
            return
        assert proc.poll() is None, proc.communicate()[1]
        time.sleep(0.05)
    raise AssertionError('the recorder did not subscribe to every topic in time')


def cpu_s(pid: int) -> float:
    with open(f'/proc/{pid}/stat') as f:
        fields = f.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def wait_idle(proc, timeout_s=60.0) -> float:
    """Wait until the process uses (almost) no CPU for 0.5 s; returns its CPU time."""
    end = time.monotonic() + timeout_s
    last = cpu_s(proc.pid)
    while time.monotonic() < end:
        time.sleep(0.5)
        now = cpu_s(proc.pid)
        if now - last < 0.05:
            return now
        last = now
    raise AssertionError('the recorder is still busy')


@pytest.mark.skipif(TRANSPORT == 'rclpy', reason='a throughput test of the DDS recorder: on rclpy (one '
                    'Python callback per message) the recorder was still draining the 10 s burst of 100,000 '
                    'messages 60 s later in one of two .ci/run runs on this loaded 2-core machine (2026-12-15)')
def test_recorder_takes_10_topics_at_1khz_for_10s_without_loss(tmp_path):
    domain, bag = allocate_domain_id(), tmp_path / 'load'
    proc = start_recorder(bag, domain)
    node = DdsNode('player', '/lars', domain_id=domain, loopback=True)
    try:
        pubs = {t: node.create_publisher(CONTRACT_TOPICS[t], t, DEFAULT_QOS) for t in LOAD_TOPICS}
        msgs = {t: to_dds(m) for t, m in contract_messages(0, T0_NS).items() if t in pubs}
        Time = msg_type('builtin_interfaces/msg/Time')
        cycles, period_s = 10_000, 1e-3
        # Serialise every sample before the clock starts, so the 1 kHz pace is the recorder's
        # load and not the test's own serialisation cost on a shared machine; the bytes written
        # are exactly what DataWriter.write would send (CDR, padded to 4 bytes).
        payloads = []
        for k in range(cycles):
            sec, nsec = divmod(T0_NS + k * 1_000_000, 1_000_000_000)
            row = []
            for topic, pub in pubs.items():
                msg = msgs[topic]
                if hasattr(msg, 'header'):
                    msg.header.stamp = Time(sec=sec, nanosec=nsec)
                else:
                    msg.data = float(k)  # std_msgs/Float64: the cycle number
                data = msg.serialize()
                row.append((pub._writer._ref, data.ljust((len(data) + 3) & ~3, b'\0')))
            payloads.append(row)
        wait_matched(list(pubs.values()), proc)
        blocked = 0  # writes that timed out (100 ms) because the recorder had not acknowledged
        start = time.monotonic()
        for k in range(cycles):
            delay = start + k * period_s - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            for ref, data in payloads[k]:
                while ddspy_write(ref, data) < 0:  # reliable back-pressure: send it again
                    blocked += 1
                    assert blocked < 100, 'the recorder stopped acknowledging'
        elapsed_s = time.monotonic() - start
        recorder_cpu_s = wait_idle(proc)  # the recorder has taken everything in flight
    except BaseException:
        proc.kill()  # leave no recorder behind
        proc.communicate()
        raise
    finally:
        node.destroy()
    print(f'recorder CPU {recorder_cpu_s:.1f} s since start')
    out, err, hung = stop_process(proc, signal.SIGINT, 60.0)
    assert not hung and proc.returncode == 0, err
    print(f'published {cycles} cycles of {len(pubs)} topics in {elapsed_s:.2f} s '
          f'({cycles / elapsed_s:.0f} Hz), {blocked} writes blocked by back-pressure')

    records = read_bag(bag)
    expected = set(range(cycles))
    for topic in LOAD_TOPICS:
        mine = [r for r in records if r.topic == topic]
        if topic.endswith('stability/margin'):
            seen = [int(r.message.data) for r in mine]
        else:
            seen = [(r.publish_time_ns - T0_NS) // 1_000_000 for r in mine]
            assert all(r.publish_time_ns == T0_NS + k * 1_000_000 for r, k in zip(mine, seen, strict=True))
        lost = len(expected - set(seen))
        if lost:
            miss = sorted(expected - set(seen))
            print(topic, 'missing', miss[:5], '...', miss[-5:])
        assert (len(mine), lost, len(set(seen))) == (cycles, 0, cycles), topic
    with AnyReader([bag]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert {t: counts[t] for t in LOAD_TOPICS} == {t: cycles for t in LOAD_TOPICS}
    assert counts['/diagnostics'] == 0 and counts['/lars/markers'] == 0  # declared, nothing sent


def test_recorder_refuses_a_bad_topic_entry_with_exit_code_2(tmp_path):
    proc = start_recorder(tmp_path / 'bad', 92, '-p', 'extra_topics:=[odd:no_pkg/msg/Nothing]')
    _, err, hung = stop_process(proc, None, 60.0)
    assert not hung and proc.returncode == 2, err
    assert 'extra_topics' in err and 'no_pkg/msg/Nothing' in err
    assert not (tmp_path / 'bad').exists()


def publish_some(domain, proc, topics, count, rate_hz):
    """Publish ``count`` samples on each of ``topics`` at ``rate_hz``; returns {topic: [payloads]}."""
    node = DdsNode('player', '/lars', domain_id=domain, loopback=True)
    sent = {t: [] for t in topics}
    try:
        pubs = {t: node.create_publisher(CONTRACT_TOPICS[t], t, DEFAULT_QOS) for t in topics}
        wait_matched(list(pubs.values()), proc)
        Time = msg_type('builtin_interfaces/msg/Time')
        for k in range(count):
            stamp = T0_NS + k * 1_000_000
            msgs = contract_messages(k, stamp)
            for topic, pub in pubs.items():
                msg = to_dds(msgs[topic])
                if hasattr(msg, 'header'):
                    msg.header.stamp = Time(sec=stamp // 1_000_000_000, nanosec=stamp % 1_000_000_000)
                pub.publish(msg)
                sent[topic].append(msg.serialize())
            time.sleep(1.0 / rate_hz)
        wait_idle(proc)
    finally:
        node.destroy()
    return sent


@pytest.mark.parametrize('raw', [True, False])
def test_recorder_stores_the_published_cdr_bytes_and_times(tmp_path, raw):
    domain = allocate_domain_id()
    topics = ['/lars/mass/pose', '/lars/stability/margin', '/diagnostics']
    bag = tmp_path / 'bytes'
    proc = start_recorder(bag, domain, '-p', f'raw_samples:={str(raw).lower()}')
    before_ns = time.time_ns()
    sent = publish_some(domain, proc, topics, 200, 400.0)
    _, err, hung = stop_process(proc, signal.SIGTERM, 60.0)
    assert not hung and proc.returncode == 0, err
    assert ('raw CDR samples' in err) == (raw and TRANSPORT == 'dds')  # rclpy hands over decoded messages
    records = read_bag(bag, decode=False)
    for topic in topics:
        got = [r for r in records if r.topic == topic]
        # DDS pads payloads to 4 bytes; the raw path keeps what arrived, decoding does not
        assert [r.message[:len(d)] for r, d in zip(got, sent[topic], strict=True)] == sent[topic]
        assert all(len(r.message) - len(d) < 4 for r, d in zip(got, sent[topic], strict=True))
        for k, r in enumerate(got):
            if topic.endswith('margin'):  # no header: the send time, before the receive time
                assert before_ns < r.publish_time_ns <= r.log_time_ns
            else:
                assert r.publish_time_ns == T0_NS + k * 1_000_000
    # the recorded bag read by rosbags and by mcap_ros2: the field values that were published
    expected = {t: [plain(JAZZY.deserialize(d, CONTRACT_TOPICS[t])) for d in sent[t]] for t in topics}
    with AnyReader([bag]) as reader:
        by_rosbags = {t: [] for t in topics}
        for conn, _, data in reader.messages():
            by_rosbags[conn.topic].append(plain(reader.deserialize(data, conn.msgtype)))
    assert by_rosbags == expected
    by_mcap_ros2 = {t: [] for t in topics}
    with (bag / 'bytes_0.mcap').open('rb') as f:
        for _, channel, _, msg in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages(
                log_time_order=False):
            by_mcap_ros2[channel.topic].append(plain(msg))
    assert by_mcap_ros2 == expected


def test_recorder_sigkill_leaves_a_bag_that_repair_completes(tmp_path):
    bag = tmp_path / 'killed'
    proc = start_recorder(bag, 95, '-p', 'chunk_interval_s:=0.05')
    sent = publish_some(95, proc, ['/lars/mass/pose', '/lars/strings/state'], 300, 500.0)
    # the recorder's timer finishes a chunk every 0.05 s: wait (bounded) until every sample is in a finished
    # chunk -- a fixed sleep was not enough on a loaded machine (0 of 600 readable once at load ~10)
    deadline = time.monotonic() + 60.0
    while len(list(BagReader(bag, allow_truncated=True).records())) < 600:
        assert proc.poll() is None, proc.communicate()[1]
        assert time.monotonic() < deadline, 'the recorder did not finish a chunk with every sample within 60 s'
        time.sleep(0.2)
    proc.kill()
    proc.communicate(timeout=60)
    assert not (bag / 'metadata.yaml').exists()
    assert not file_is_complete(bag / 'killed_0.mcap')
    reader = BagReader(bag, allow_truncated=True)
    readable = list(reader.records())
    assert len(readable) == 600 and reader.problems  # nothing lost: every chunk was finished
    repair_bag(bag)
    repaired = read_bag(bag)
    assert [(r.topic, r.log_time_ns) for r in repaired] == [(r.topic, r.log_time_ns) for r in readable]
    assert {r.topic for r in repaired} <= set(sent)


def test_recorder_on_an_unwritable_path_exits_1_naming_it(tmp_path):
    blocker = tmp_path / 'a_file'
    blocker.write_text('not a directory')
    proc = start_recorder(blocker / 'bag', 92)
    _, err, hung = stop_process(proc, None, 60.0)
    assert not hung and proc.returncode == 1, err
    assert f'{blocker}/bag' in err and 'cannot create' in err


def _unshare_tmpfs_works() -> bool:
    probe = subprocess.run(['unshare', '-Urm', 'sh', '-c', 'mount -t tmpfs -o size=64k none /mnt'],
                           capture_output=True)
    return probe.returncode == 0


@pytest.mark.skipif(not _unshare_tmpfs_works(),
                    reason='needs unprivileged user+mount namespaces (unshare -Urm) for a small tmpfs')
def test_recorder_on_a_full_disk_stops_with_a_clear_error_and_keeps_the_bag(tmp_path):
    disk, saved = tmp_path / 'disk', tmp_path / 'saved'
    # "$3" is this interpreter: a bare `python` need not be the one with the package (a venv not on PATH)
    script = ('set -e; mkdir -p "$1"; mount -t tmpfs -o size=192k none "$1"; set +e; '
              '"$3" -m multistring_sim.ros.recorder_node --transport dds --ros-args -r __ns:=/lars '
              '-p bag_path:="$1/bag" -p string_names:=[s1,s2,s3,s4] -p chunk_interval_s:=0.05; '
              'echo "EXIT $?"; cp -r "$1/bag" "$2"')
    domain = allocate_domain_id()
    env = dict(os.environ, PYTHONPATH=str(REPO), ROS_DOMAIN_ID=str(domain), MULTISTRING_SIM_DDS_LOOPBACK='1')
    proc = subprocess.Popen(['unshare', '-Urm', 'sh', '-c', script, 'sh', str(disk), str(saved), sys.executable],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    node = DdsNode('player', '/lars', domain_id=domain, loopback=True)
    try:
        pub = node.create_publisher(CONTRACT_TOPICS['/lars/markers'], '/lars/markers', DEFAULT_QOS)
        wait_matched([pub], proc)
        msg = to_dds(contract_messages(0, T0_NS)['/lars/markers'])
        end = time.monotonic() + 60
        while proc.poll() is None and time.monotonic() < end:  # ~1 kB a message: fills 192 kB
            pub.publish(msg)
            time.sleep(0.001)
    finally:
        node.destroy()
    out, err, hung = stop_process(proc, None, 60.0)
    assert not hung and 'EXIT 1' in out, (out, err[-3000:])
    assert f'{disk}/bag/bag_0.mcap: cannot write' in err and 'disk full' in err
    kept = read_bag(saved, allow_truncated=True)
    assert len(kept) > 20 and {r.topic for r in kept} == {'/lars/markers'}
