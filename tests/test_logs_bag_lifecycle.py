"""A writer process stopped by SIGINT/SIGTERM, killed by SIGKILL, or running out of disk."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
import yaml
from rosbags.highlevel import AnyReader

from multistring_sim.errors import BagError
from multistring_sim.logs.bag_reader import BagReader, file_is_complete, read_bag
from multistring_sim.logs.repair import repair_bag
from multistring_sim.logs.samples import CONTRACT_TOPICS
from multistring_sim.testing import stop_process

REPO = Path(__file__).resolve().parents[1]
CHUNK_INTERVAL_S = 0.05
ON_DISK = 2000  #: the signal comes once at least this many messages are in finished chunks

WRITER = textwrap.dedent(f"""
    import sys, time
    from multistring_sim.errors import BagError
    from multistring_sim.logs.bag_writer import BagClosedError, BagWriter, BagWriterConfig, close_on_signals
    from multistring_sim.logs.samples import CONTRACT_TOPICS, contract_messages
    writer = BagWriter(sys.argv[1], config=BagWriterConfig(chunk_interval_s={CHUNK_INTERVAL_S},
                                                           chunk_size_bytes=256 * 1024))
    stop = close_on_signals(writer)
    for topic, type_name in CONTRACT_TOPICS.items():
        writer.add_topic(topic, type_name)
    print('READY', flush=True)
    k = n = on_disk = 0
    last_since = -1
    try:
        while not stop.is_set():
            stamp = time.time_ns()
            for topic, msg in contract_messages(k, stamp).items():
                writer.write(topic, msg, time.time_ns())
                n += 1
                since = writer.open_chunk_since_ns  # changes when a chunk has gone to disk
                if since != last_since:
                    on_disk, last_since = max(on_disk, n - 1), since
                    if on_disk >= {ON_DISK}:
                        print('ON_DISK', on_disk, flush=True)
            k += 1
    except BagClosedError:
        pass
    except BagError as exc:
        print('BAGERROR', exc, flush=True)
        sys.exit(3)
    print('DONE', n, flush=True)
""")


def _start(bag: Path) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(REPO), PYTHONFAULTHANDLER='1')  # stop_process: a hang's stacks
    proc = subprocess.Popen([sys.executable, '-c', WRITER, str(bag)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)
    assert proc.stdout is not None
    line = proc.stdout.readline()
    assert line.strip() == 'READY', (line, proc.stderr.read() if proc.poll() is not None else '')
    line = proc.stdout.readline()  # a count, not a time: at least ON_DISK messages in finished chunks
    assert line.startswith('ON_DISK'), (line, proc.stderr.read() if proc.poll() is not None else '')
    return proc


@pytest.mark.parametrize('sig', [signal.SIGTERM, signal.SIGINT])
def test_stop_signal_mid_write_leaves_a_complete_bag(tmp_path, sig):
    bag = tmp_path / 'stopped'
    proc = _start(bag)
    out, err, hung = stop_process(proc, sig, 30.0)
    assert not hung and proc.returncode == 0, err
    n = int(out.split('DONE')[1])
    assert n >= ON_DISK
    assert file_is_complete(bag / 'stopped_0.mcap')
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['message_count'] == n
    assert len(read_bag(bag)) == n  # strict reader: complete, every message decodes
    with AnyReader([bag]) as reader:
        assert sum(1 for _ in reader.messages()) == n
        assert {c.topic for c in reader.connections} == set(CONTRACT_TOPICS)


def test_sigkill_mid_write_is_readable_to_the_last_chunk_and_complete_after_repair(tmp_path):
    bag = tmp_path / 'killed'
    proc = _start(bag)
    proc.kill()
    kill_ns = time.time_ns()
    proc.communicate(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    mcap = bag / 'killed_0.mcap'
    assert not (bag / 'metadata.yaml').exists() and not file_is_complete(mcap)
    with pytest.raises(BagError, match=r'metadata\.yaml: missing'):
        BagReader(bag)
    reader = BagReader(bag, allow_truncated=True)
    records = list(reader.records())
    assert len(records) >= ON_DISK and reader.problems
    # at most the open chunk is lost: the last message read is at most one chunk interval old
    # (plus scheduling slack on a shared 2-core machine)
    assert kill_ns - records[-1].log_time_ns < (CHUNK_INTERVAL_S + 0.5) * 1e9
    killed_bytes = mcap.read_bytes()
    report = repair_bag(bag)
    assert report.rewritten == [mcap]
    (backup,) = [p for p in report.backups if p.name.startswith('killed_0.mcap')]  # wherever repair keeps it
    assert backup.read_bytes() == killed_bytes
    repaired = read_bag(bag)
    assert [(r.topic, r.log_time_ns) for r in repaired] == [(r.topic, r.log_time_ns) for r in records]
    with AnyReader([bag]) as any_reader:
        assert sum(1 for _ in any_reader.messages()) == len(records)


def _unshare_tmpfs_works() -> bool:
    if shutil.which('unshare') is None:
        return False
    probe = subprocess.run(['unshare', '-Urm', 'sh', '-c', 'mount -t tmpfs -o size=64k none /mnt'],
                           capture_output=True)
    return probe.returncode == 0


FULL_DISK = textwrap.dedent("""
    set -e
    mkdir -p "$1"
    mount -t tmpfs -o size=256k none "$1"
    set +e
    "$PYTHON" -c "$WRITER" "$1/bag"
    echo "EXIT $?"
    cp -r "$1/bag" "$2"
""")


@pytest.mark.skipif(not _unshare_tmpfs_works(),
                    reason='needs unprivileged user+mount namespaces (unshare -Urm) for a small tmpfs')
def test_full_disk_gives_a_clear_error_and_keeps_what_was_written(tmp_path):
    mount, saved = tmp_path / 'small_disk', tmp_path / 'saved'
    env = dict(os.environ, PYTHONPATH=str(REPO), WRITER=WRITER, PYTHON=sys.executable)
    proc = subprocess.run(['unshare', '-Urm', 'sh', '-c', FULL_DISK, 'sh', str(mount), str(saved)],
                          capture_output=True, text=True, env=env, timeout=120)
    out = proc.stdout
    assert 'EXIT 3' in out, (out, proc.stderr)
    error = out.split('BAGERROR')[1].splitlines()[0]
    assert f'{mount}/bag/bag_0.mcap: cannot write' in error and 'disk full' in error
    assert 'bag repair' in error
    assert (saved / 'bag_0.mcap').stat().st_size > 100_000  # what fitted is kept
    records = read_bag(saved, allow_truncated=True)
    assert len(records) > 500
    repair_bag(saved)  # with room again, the bag is completed
    assert len(read_bag(saved)) == len(records)


SECOND_SIGNAL = textwrap.dedent("""
    import os, signal, sys
    from multistring_sim.logs.bag_writer import BagWriter, close_on_signals
    from multistring_sim.logs.bag_reader import read_bag
    from multistring_sim.logs.samples import CONTRACT_TOPICS, contract_messages
    (topic, type_name), = list(CONTRACT_TOPICS.items())[:1]
    pid, n = os.getpid(), 0
    OWN = (os.sep + 'bag_writer.py', os.sep + 'threading.py')  # the handler's own code and the stdlib's locks
    while True:  # the second signal at instruction n of the first handler's run, for every n
        writer = BagWriter(f'{sys.argv[1]}/bag{n}')
        writer.add_topic(topic, type_name)
        writer.write(topic, contract_messages(0, 1)[topic], 1)
        stop = close_on_signals(writer)
        handler, count, fired = signal.getsignal(signal.SIGINT), [0], [False]

        def opcodes(frame, event, arg):
            if not frame.f_code.co_filename.endswith(OWN):  # yaml, mcap, ...: their own instructions untried
                return None
            frame.f_trace_opcodes = True
            if event == 'opcode':
                if count[0] == n and not fired[0]:
                    fired[0] = True
                    os.kill(pid, signal.SIGINT)  # its handler runs inside this one, at the next check
                count[0] += 1
            return opcodes

        def first(signum, frame):
            signal.signal(signal.SIGINT, handler)  # the second signal runs the handler itself
            sys.settrace(opcodes)
            try:
                handler(signum, frame)
            finally:
                sys.settrace(None)

        signal.signal(signal.SIGINT, first)
        os.kill(pid, signal.SIGINT)
        assert stop.is_set() and writer.closed, n
        assert len(read_bag(f'{sys.argv[1]}/bag{n}')) == 1, n  # complete: metadata, summary, the message
        if not fired[0]:  # n past the first handler's last instruction: every point was tried
            break
        n += 1
    print('POINTS', n, flush=True)
""")


def test_a_second_signal_at_any_instruction_of_the_first_handler_neither_hangs_nor_spoils_the_bag(tmp_path):
    """launch sends SIGINT twice ~50 ms apart: on a loaded machine the second can arrive while the
    first's handler still runs, and Python runs the handler again inside it.  Its old
    ``threading.Event.set`` deadlocked there (a plain Lock held by the same thread)."""
    env = dict(os.environ, PYTHONPATH=str(REPO))
    try:
        r = subprocess.run([sys.executable, '-c', SECOND_SIGNAL, str(tmp_path)], env=env, capture_output=True,
                           text=True, timeout=120)
    except subprocess.TimeoutExpired as exc:
        raise AssertionError(f'a second signal inside the handler hung the writer: {exc.stderr!r}') from None
    assert r.returncode == 0, r.stderr
    assert int(r.stdout.split('POINTS')[1]) > 50, r.stdout  # the close's whole run was covered
