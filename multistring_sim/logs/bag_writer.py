"""rosbag2 bag writer with MCAP storage, in the layout ROS 2 Jazzy writes (metadata version 9).

A bag is a directory ``NAME/`` holding ``metadata.yaml`` and ``NAME_0.mcap``, ``NAME_1.mcap``, ...
Each MCAP file has profile ``ros2``; one ``ros2msg`` schema per type with the full definition;
one ``cdr`` channel per topic whose metadata carries ``offered_qos_profiles`` (the YAML list with
Jazzy's string enums) and ``topic_type_hash`` (RIHS01); zstd-compressed chunks with message
indexes; at close a Metadata record ``rosbag2`` whose ``serialized_metadata`` is the bag metadata
YAML; then the summary section (schemas, channels, statistics, chunk indexes).
Message ``log_time`` is the receive time and ``publish_time`` the header stamp or send time, ns.

Robustness:

- Bytes reach the operating system when each chunk is finished (no user-space buffering) and a
  chunk is finished at the latest ``chunk_interval_s`` of log time after it was opened, so a
  writer killed outright loses at most its open chunk; everything before is readable, and
  :func:`multistring_sim.logs.repair.repair_bag` rebuilds the summary and ``metadata.yaml``.
- An unwritable path or a full disk raises :class:`~multistring_sim.errors.BagError` naming the
  file and the problem; nothing already written is removed.
- :meth:`BagWriter.close` is idempotent, thread-safe, and safe to call from a signal handler,
  even one that interrupts a write in progress on the same thread: the close then happens as
  soon as that write returns.  :func:`close_on_signals` installs such handlers.
"""

from __future__ import annotations

import errno
import os
import re
import signal
import threading
from collections.abc import Iterable, Mapping, Sequence
from contextlib import suppress
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any, cast

import yaml
from mcap.writer import CompressionType, Writer

from ..errors import BagError, ConfigError, InputError
from .schemas import JAZZY, MESSAGE_ENCODING, MessageTypes, header_stamp_ns

#: rosbag2 metadata version of ROS 2 Jazzy.
METADATA_VERSION = 9
#: rmw's "infinite" duration as a recorder sees it on a default publisher (sec 9223372036, nsec 854775807).
INFINITE_NS = 2**63 - 1

_HISTORY = ('keep_last', 'keep_all', 'system_default', 'unknown')
_RELIABILITY = ('reliable', 'best_effort', 'system_default', 'best_available', 'unknown')
_DURABILITY = ('volatile', 'transient_local', 'system_default', 'best_available', 'unknown')
_LIVELINESS = ('automatic', 'manual_by_topic', 'system_default', 'best_available', 'unknown')
_COMPRESSION = {'zstd': CompressionType.ZSTD, 'lz4': CompressionType.LZ4, 'none': CompressionType.NONE}
_TOPIC = re.compile(r'^(/[A-Za-z0-9_~{}]+)+$')


class BagClosedError(BagError):
    """A write to a bag writer that is closed (or closing)."""


def _duration(ns: int) -> dict[str, int]:
    sec, nsec = divmod(int(ns), 1_000_000_000)
    return {'sec': sec, 'nsec': nsec}


@dataclass(frozen=True)
class QosProfile:
    """An offered QoS profile as rosbag2 stores it (v9: string enums, durations as sec/nsec)."""

    history: str = 'keep_last'
    depth: int = 10
    reliability: str = 'reliable'
    durability: str = 'volatile'
    deadline_ns: int = INFINITE_NS
    lifespan_ns: int = INFINITE_NS
    liveliness: str = 'automatic'
    liveliness_lease_duration_ns: int = INFINITE_NS
    avoid_ros_namespace_conventions: bool = False

    def __post_init__(self) -> None:
        for key, value, allowed in (('history', self.history, _HISTORY),
                                    ('reliability', self.reliability, _RELIABILITY),
                                    ('durability', self.durability, _DURABILITY),
                                    ('liveliness', self.liveliness, _LIVELINESS)):
            if value not in allowed:
                raise ConfigError(f'qos.{key}', value, f'one of {", ".join(allowed)}')
        if not isinstance(self.depth, int) or self.depth < 0:
            raise ConfigError('qos.depth', self.depth, 'an integer >= 0')
        for key in ('deadline_ns', 'lifespan_ns', 'liveliness_lease_duration_ns'):
            value = getattr(self, key)
            if not isinstance(value, int) or not 0 <= value <= INFINITE_NS:
                raise ConfigError(f'qos.{key}', value, f'an integer in [0, {INFINITE_NS}] ns')

    def to_dict(self) -> dict[str, Any]:
        """The rosbag2 v9 mapping (key order as rosbag2 writes it)."""
        return {
            'history': self.history,
            'depth': self.depth,
            'reliability': self.reliability,
            'durability': self.durability,
            'deadline': _duration(self.deadline_ns),
            'lifespan': _duration(self.lifespan_ns),
            'liveliness': self.liveliness,
            'liveliness_lease_duration': _duration(self.liveliness_lease_duration_ns),
            'avoid_ros_namespace_conventions': self.avoid_ros_namespace_conventions,
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> QosProfile:
        """Parse a v9 (string enums) or v8 (integer enums) mapping; ConfigError when malformed."""
        ints = {'history': ('system_default', 'keep_last', 'keep_all'),
                'reliability': ('system_default', 'reliable', 'best_effort'),
                'durability': ('system_default', 'transient_local', 'volatile'),
                'liveliness': ('system_default', 'automatic', 'manual_by_node', 'manual_by_topic')}

        def enum(key: str) -> str:
            value = data.get(key, 'unknown')
            if isinstance(value, int):
                names = ints[key]
                return names[value] if 0 <= value < len(names) else 'unknown'
            return str(value).lower()

        def dur(key: str) -> int:
            value = data.get(key) or {}
            try:
                return min(INFINITE_NS, int(value.get('sec', 0)) * 1_000_000_000 + int(value.get('nsec', 0)))
            except (AttributeError, TypeError, ValueError):
                raise ConfigError(f'qos.{key}', value, 'a mapping with integer sec and nsec') from None

        return cls(history=enum('history'), depth=int(data.get('depth', 0)),
                   reliability=enum('reliability'), durability=enum('durability'),
                   deadline_ns=dur('deadline'), lifespan_ns=dur('lifespan'),
                   liveliness=enum('liveliness'),
                   liveliness_lease_duration_ns=dur('liveliness_lease_duration'),
                   avoid_ros_namespace_conventions=bool(data.get('avoid_ros_namespace_conventions', False)))


#: rclpy's default publisher QoS (depth 10): KEEP_LAST 10, RELIABLE, VOLATILE.
DEFAULT_QOS = QosProfile()
#: rclpy's sensor-data profile: KEEP_LAST 5, BEST_EFFORT, VOLATILE.
SENSOR_DATA_QOS = QosProfile(depth=5, reliability='best_effort')
#: A latched topic: KEEP_LAST 1, RELIABLE, TRANSIENT_LOCAL.
LATCHED_QOS = QosProfile(depth=1, durability='transient_local')


def qos_yaml(profiles: Sequence[QosProfile]) -> str:
    """``offered_qos_profiles`` as the YAML text stored in MCAP channel metadata."""
    if not profiles:
        return ''
    return yaml.safe_dump([p.to_dict() for p in profiles], sort_keys=False, default_flow_style=False)


@dataclass(frozen=True)
class BagWriterConfig:
    """How a bag is written.

    ``chunk_size_bytes``: uncompressed size at which a chunk is finished.
    ``chunk_interval_s``: log-time span after which an open chunk is finished (0: size only); it
    bounds what a SIGKILL can lose.
    ``max_file_size_bytes`` / ``max_file_duration_s``: split into a new ``NAME_<i>.mcap`` when the
    file reaches that size (checked as each chunk is finished, so a file may exceed it by one chunk
    and its summary) or that log-time span; 0 disables.
    """

    compression: str = 'zstd'
    chunk_size_bytes: int = 1024 * 1024
    chunk_interval_s: float = 1.0
    max_file_size_bytes: int = 0
    max_file_duration_s: float = 0.0
    ros_distro: str = 'jazzy'

    def __post_init__(self) -> None:
        if self.compression not in _COMPRESSION:
            raise ConfigError('compression', self.compression, f'one of {", ".join(_COMPRESSION)}')
        if not isinstance(self.chunk_size_bytes, int) or self.chunk_size_bytes < 1024:
            raise ConfigError('chunk_size_bytes', self.chunk_size_bytes, 'an integer >= 1024')
        if not self.chunk_interval_s >= 0.0 or self.chunk_interval_s == float('inf'):
            raise ConfigError('chunk_interval_s', self.chunk_interval_s, 'a finite number >= 0 (0: off)')
        if not isinstance(self.max_file_size_bytes, int) or not (
                self.max_file_size_bytes == 0 or self.max_file_size_bytes >= 1024):
            raise ConfigError('max_file_size_bytes', self.max_file_size_bytes,
                              '0 (no split) or an integer >= 1024')
        if not self.max_file_duration_s >= 0.0 or self.max_file_duration_s == float('inf'):
            raise ConfigError('max_file_duration_s', self.max_file_duration_s,
                              'a finite number >= 0 (0: no split)')
        if not self.ros_distro:
            raise ConfigError('ros_distro', self.ros_distro, 'a non-empty distribution name')


@dataclass
class TopicInfo:
    """One topic of a bag."""

    name: str
    type_name: str
    type_hash: str
    msgdef: str
    offered_qos_profiles: tuple[QosProfile, ...] = (DEFAULT_QOS,)
    serialization_format: str = MESSAGE_ENCODING
    message_count: int = 0


@dataclass
class FileInfo:
    """One ``.mcap`` file of a bag."""

    path: str  #: relative to the bag directory
    message_count: int = 0
    start_ns: int | None = None
    end_ns: int | None = None

    def add(self, log_time_ns: int) -> None:
        self.message_count += 1
        if self.start_ns is None or log_time_ns < self.start_ns:
            self.start_ns = log_time_ns
        if self.end_ns is None or log_time_ns > self.end_ns:
            self.end_ns = log_time_ns


@dataclass
class BagSummary:
    """What ``metadata.yaml`` says about a bag."""

    topics: list[TopicInfo] = field(default_factory=list)
    files: list[FileInfo] = field(default_factory=list)
    compression_format: str = ''
    compression_mode: str = ''
    custom_data: dict[str, str] | None = None
    ros_distro: str = 'jazzy'


def bag_metadata(summary: BagSummary) -> dict[str, Any]:
    """The ``rosbag2_bagfile_information`` mapping (metadata version 9) of ``summary``."""
    starts = [f.start_ns for f in summary.files if f.start_ns is not None]
    ends = [f.end_ns for f in summary.files if f.end_ns is not None]
    start = min(starts) if starts else 0
    end = max(ends) if ends else start
    return {
        'version': METADATA_VERSION,
        'storage_identifier': 'mcap',
        'duration': {'nanoseconds': end - start},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': sum(f.message_count for f in summary.files),
        'topics_with_message_count': [
            {'topic_metadata': {
                'name': t.name,
                'type': t.type_name,
                'serialization_format': t.serialization_format,
                'offered_qos_profiles': [q.to_dict() for q in t.offered_qos_profiles],
                'type_description_hash': t.type_hash,
            },
             'message_count': t.message_count}
            for t in summary.topics],
        'compression_format': summary.compression_format,
        'compression_mode': summary.compression_mode,
        'relative_file_paths': [f.path for f in summary.files],
        'files': [
            {'path': f.path,
             'starting_time': {'nanoseconds_since_epoch': f.start_ns or 0},
             'duration': {'nanoseconds': (f.end_ns or 0) - (f.start_ns or 0)},
             'message_count': f.message_count}
            for f in summary.files],
        'custom_data': summary.custom_data,
        'ros_distro': summary.ros_distro,
    }


def metadata_yaml(summary: BagSummary) -> str:
    """The text of ``metadata.yaml``."""
    return yaml.safe_dump({'rosbag2_bagfile_information': bag_metadata(summary)},
                          sort_keys=False, default_flow_style=False)


def write_text_atomically(path: Path, text: str) -> None:
    """Write ``path`` via a temporary file, fsync and rename: readers see the old or the new file."""
    tmp = path.with_name(path.name + '.tmp')
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        try:
            _write_all(fd, text.encode('utf8'))
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, path)
        _fsync_dir(path.parent)
    except OSError as exc:
        with suppress(OSError):
            tmp.unlink()
        raise BagError(f'{path}: cannot write: {exc.strerror or exc}') from exc


def _fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


_os_write = os.write  # indirection so tests can simulate a full disk


def _write_all(fd: int, data: bytes | memoryview) -> None:
    view = memoryview(data)
    while view:
        n = _os_write(fd, view)
        if n <= 0:
            raise OSError(errno.EIO, 'write returned 0')
        view = view[n:]


class _FileSink:
    """An unbuffered output stream for ``mcap.Writer``: each write goes to the OS at once.

    mcap writes whole records (a finished chunk and its message indexes at a time), so this costs
    one system call per chunk and leaves nothing in user space for a SIGKILL to lose.
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        self.fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        self.pos = 0

    def write(self, data: bytes | memoryview) -> int:
        if not data:
            return 0
        _write_all(self.fd, data)
        self.pos += len(data)
        return len(data)

    def tell(self) -> int:
        return self.pos

    def flush(self) -> None:
        return None

    def close(self, sync: bool = True) -> None:
        fd, self.fd = self.fd, -1
        if fd < 0:
            return
        try:
            if sync:
                os.fsync(fd)
        finally:
            os.close(fd)


class _McapFile:
    """One open ``.mcap`` file of a bag."""

    def __init__(self, path: Path, config: BagWriterConfig) -> None:
        self.sink = _FileSink(path)
        self.mcap = Writer(cast(IO[bytes], self.sink), chunk_size=config.chunk_size_bytes,
                           compression=_COMPRESSION[config.compression])
        self.mcap.start(profile='ros2', library='multistring_sim')
        self.schema_ids: dict[str, int] = {}
        self.channel_ids: dict[str, int] = {}
        self.chunk_open_since_ns: int | None = None


class BagWriter:
    """Writes one rosbag2 bag (MCAP storage).  Use as a context manager or call :meth:`close`.

    ``path`` is the bag directory; it must not exist yet (or be empty).  Topics are fully
    qualified names (``/ns/mass/pose``).  ``write`` serialises a message; ``write_raw`` stores CDR
    bytes as received (what the recorder does).
    """

    def __init__(self, path: str | os.PathLike[str], *, config: BagWriterConfig | None = None,
                 types: MessageTypes = JAZZY, custom_data: Mapping[str, str] | None = None) -> None:
        self.path = Path(path)
        self.config = config or BagWriterConfig()
        self._types = types
        self._summary = BagSummary(custom_data=dict(custom_data) if custom_data else None,
                                   ros_distro=self.config.ros_distro)
        self._topics: dict[str, TopicInfo] = {}
        self._sequence: dict[str, int] = {}
        self._lock = threading.RLock()
        self._busy = False
        self._close_requested = False
        self._closing = False
        self._closed = False
        self.failure: BagError | None = None
        self._file: _McapFile | None = None
        self._file_info: FileInfo | None = None
        self._split_interval_ns = int(self.config.max_file_duration_s * 1e9)
        self._chunk_interval_ns = int(self.config.chunk_interval_s * 1e9)
        self._create_directory()
        self._open_next_file()

    # -- public API -----------------------------------------------------------------------------

    @property
    def closed(self) -> bool:
        return self._closed or self._close_requested

    @property
    def files(self) -> list[Path]:
        """The ``.mcap`` files written so far, in order."""
        return [self.path / f.path for f in self._summary.files]

    @property
    def message_counts(self) -> dict[str, int]:
        return {t.name: t.message_count for t in self._summary.topics}

    @property
    def message_count(self) -> int:
        return sum(f.message_count for f in self._summary.files)

    def add_topic(self, topic: str, type_name: str,
                  offered_qos_profiles: Sequence[QosProfile] = (DEFAULT_QOS,)) -> None:
        """Declare ``topic`` of ``type_name`` (a Jazzy type); a repeat with the same type is a no-op."""
        if not _TOPIC.match(topic):
            raise ConfigError('topic', topic, 'a fully qualified topic name such as /ns/mass/pose')
        with self._guard():
            known = self._topics.get(topic)
            if known is not None:
                if known.type_name != type_name:
                    raise ConfigError(f'type of {topic}', type_name, f'{known.type_name} (already added)')
                return
            schema = self._types.schema(type_name)
            info = TopicInfo(topic, type_name, schema.type_hash, schema.msgdef,
                             tuple(offered_qos_profiles))
            self._topics[topic] = info
            self._sequence[topic] = 0
            self._summary.topics.append(info)
            self._io(self._register, info)

    def write(self, topic: str, message: Any, log_time_ns: int, publish_time_ns: int | None = None) -> None:
        """Serialise and store ``message``; the topic is added (default QoS) on first use.

        ``message`` is a rosbags message (``__msgtype__``) or a message of the DDS transport (its
        class has ``__ros_type__`` and instances ``serialize()`` to CDR): no middleware import here.

        ``publish_time_ns`` defaults to the message's header stamp, else ``log_time_ns``.
        """
        type_name = getattr(message, '__msgtype__', None)  # a rosbags message
        native = None
        if type_name is None:  # a message of the DDS transport (cyclonedds IdlStruct): its own CDR
            type_name = getattr(type(message), '__ros_type__', None)
            native = getattr(message, 'serialize', None)
        if type_name is None:
            raise InputError(f'{topic}: {type(message).__name__} is not a ROS 2 message')
        if topic not in self._topics:
            self.add_topic(topic, type_name)
        elif self._topics[topic].type_name != type_name:
            raise InputError(f'{topic}: message of type {type_name}, the topic carries '
                             f'{self._topics[topic].type_name}')
        try:
            data = bytes(native()) if native is not None else self._types.serialize(message, type_name)
        except Exception as exc:
            raise InputError(f'{topic}: message does not serialise as {type_name}: {exc}') from exc
        if publish_time_ns is None:
            publish_time_ns = header_stamp_ns(message)
        self.write_raw(topic, data, log_time_ns, publish_time_ns)

    def write_raw(self, topic: str, data: bytes | memoryview, log_time_ns: int,
                  publish_time_ns: int | None = None, sequence: int | None = None) -> None:
        """Store CDR bytes received on ``topic`` (added before) at ``log_time_ns`` (receive time)."""
        log_time_ns = int(log_time_ns)
        if log_time_ns < 0:
            raise InputError(f'{topic}: log_time_ns = {log_time_ns} is negative')
        with self._guard():
            info = self._topics.get(topic)
            if info is None:
                raise ConfigError('topic', topic, 'a topic declared with add_topic() first')
            if sequence is None:
                sequence = self._sequence[topic] = self._sequence[topic] + 1
            self._io(self._add, info, data, log_time_ns,
                     log_time_ns if publish_time_ns is None else int(publish_time_ns), sequence)

    @property
    def open_chunk_since_ns(self) -> int | None:
        """Log time of the first message of the chunk not yet on disk (None: nothing pending)."""
        return self._file.chunk_open_since_ns if self._file is not None else None

    def flush(self) -> None:
        """Finish the open chunk now, so everything written so far is on disk."""
        with self._guard():
            assert self._file is not None
            self._io(self._file.mcap.flush)
            self._file.chunk_open_since_ns = None

    def close(self) -> None:
        """Finish the bag: last chunk, ``rosbag2`` metadata record, summary, ``metadata.yaml``.

        Idempotent.  Safe from a signal handler: if the handler interrupted a write of this
        writer on the same thread, the close is done when that write returns.  After a write
        failure it closes the file without adding to it and re-raises nothing.
        """
        if self._closed or self._closing:
            return
        with self._lock:  # re-entrant: a signal handler on the writing thread gets here at once
            if self._busy:
                self._close_requested = True
                return
            if self._closed or self._closing:
                return
            self._closing = True
            try:
                self._close_locked()
            finally:
                self._closed = True
                self._closing = False

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- internals ------------------------------------------------------------------------------

    def _guard(self) -> _Guard:
        return _Guard(self)

    def _io(self, fn: Any, *args: Any) -> Any:
        """Run a step that writes to the file; an OSError becomes BagError and stops the writer."""
        try:
            return fn(*args)
        except OSError as exc:
            raise self._fail(exc) from exc

    def _fail(self, exc: OSError) -> BagError:
        file = self._file.sink.path if self._file else self.path
        kept = self._file.sink.pos if self._file else 0
        problem = exc.strerror or str(exc)
        if exc.errno in (errno.ENOSPC, errno.EDQUOT):
            problem = f'{problem} (disk full)'
        self.failure = BagError(
            f'{file}: cannot write: {problem}; the {kept} bytes already in it and any earlier files '
            f'of the bag are kept (complete chunks are readable); once writable, run '
            f'"multistring-sim bag repair {self.path}" to rebuild its index and metadata.yaml')
        if self._file is not None:
            with suppress(OSError):
                self._file.sink.close(sync=False)
        self._closed = True
        return self.failure

    def _create_directory(self) -> None:
        try:
            if self.path.exists() and (not self.path.is_dir() or any(self.path.iterdir())):
                raise BagError(f'{self.path}: exists already and is not an empty directory; '
                               'a bag is never written over')
            self.path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise BagError(f'{self.path}: cannot create the bag directory: {exc.strerror or exc}') from exc

    def _open_next_file(self) -> None:
        name = f'{self.path.name}_{len(self._summary.files)}.mcap'
        try:
            self._file = _McapFile(self.path / name, self.config)
        except OSError as exc:
            raise BagError(f'{self.path / name}: cannot create: {exc.strerror or exc}') from exc
        self._file_info = FileInfo(name)
        self._summary.files.append(self._file_info)
        for info in self._topics.values():
            self._io(self._register, info)

    def _register(self, info: TopicInfo) -> None:
        f = self._file
        assert f is not None
        schema_id = f.schema_ids.get(info.type_name)
        if schema_id is None:
            schema_id = f.mcap.register_schema(info.type_name, 'ros2msg', info.msgdef.encode('utf8'))
            f.schema_ids[info.type_name] = schema_id
        f.channel_ids[info.name] = f.mcap.register_channel(
            info.name, info.serialization_format, schema_id,
            {'offered_qos_profiles': qos_yaml(info.offered_qos_profiles),
             'topic_type_hash': info.type_hash})

    def _add(self, info: TopicInfo, data: bytes | memoryview, log_time_ns: int,
             publish_time_ns: int, sequence: int) -> None:
        f = self._file
        fi = self._file_info
        assert f is not None and fi is not None
        if (self._split_interval_ns and fi.start_ns is not None
                and log_time_ns - fi.start_ns >= self._split_interval_ns):
            self._split()
            f, fi = self._file, self._file_info
            assert f is not None and fi is not None
        before = f.sink.pos
        f.mcap.add_message(f.channel_ids[info.name], log_time_ns,
                           data if isinstance(data, bytes) else bytes(data), publish_time_ns,
                           sequence & 0xFFFFFFFF)
        info.message_count += 1
        fi.add(log_time_ns)
        if f.sink.pos != before:  # mcap finished a chunk (size reached) with this message in it
            f.chunk_open_since_ns = None
        elif f.chunk_open_since_ns is None:
            f.chunk_open_since_ns = log_time_ns
        elif self._chunk_interval_ns and log_time_ns - f.chunk_open_since_ns >= self._chunk_interval_ns:
            f.mcap.flush()  # type: ignore[no-untyped-call]
            f.chunk_open_since_ns = None
        if (self.config.max_file_size_bytes and f.chunk_open_since_ns is None
                and f.sink.pos >= self.config.max_file_size_bytes):
            self._split()

    def _finish_file(self) -> None:
        f = self._file
        assert f is not None
        text = yaml.safe_dump(bag_metadata(self._summary), sort_keys=False, default_flow_style=False)
        f.mcap.add_metadata('rosbag2', {'serialized_metadata': text})
        f.mcap.finish()  # type: ignore[no-untyped-call]
        f.sink.close()
        self._file = None

    def _split(self) -> None:
        self._finish_file()
        self._open_next_file()

    def _close_locked(self) -> None:
        if self.failure is not None:
            return
        if self._file is not None:
            self._io(self._finish_file)
        write_text_atomically(self.path / 'metadata.yaml', metadata_yaml(self._summary))


class _Guard:
    """Lock, mark busy, refuse when closed; on exit run a close a signal handler asked for."""

    def __init__(self, writer: BagWriter) -> None:
        self.w = writer

    def __enter__(self) -> None:
        w = self.w
        w._lock.acquire()
        w._busy = True
        if w._closed or w._closing or w._close_requested:
            w._busy = False
            w._lock.release()
            if w.failure is not None:
                raise BagClosedError(f'{w.path}: the writer stopped after an error: {w.failure}')
            raise BagClosedError(f'{w.path}: the bag is closed')

    def __exit__(self, *exc: object) -> None:
        w = self.w
        w._busy = False
        w._lock.release()
        if w._close_requested and not w._closed:
            w._close_requested = False
            w.close()


class SignalFlag:
    """A flag a signal handler sets and a loop reads: a plain attribute, no lock.  (A
    ``threading.Event`` deadlocks here: its ``set`` holds a plain Lock, and a second signal whose
    handler runs inside the first one's ``set`` waits for its own thread forever -- cpython gh-126434's
    class.)"""

    __slots__ = ('_set',)

    def __init__(self) -> None:
        self._set = False

    def set(self) -> None:
        self._set = True

    def is_set(self) -> bool:
        return self._set


def close_on_signals(writer: BagWriter,
                     signals: Iterable[int] = (signal.SIGINT, signal.SIGTERM)) -> SignalFlag:
    """Make SIGINT/SIGTERM close ``writer`` cleanly; returns a flag set when one arrived.

    Call from the main thread.  The handler does not raise and takes no lock another call of it may
    hold (a second signal runs it inside the first), so a write it interrupts completes (the close
    follows it); loops should stop when the flag is set or ``writer.closed``.
    """
    stop = SignalFlag()

    def handler(signum: int, frame: object) -> None:
        stop.set()
        writer.close()

    for sig in signals:
        signal.signal(sig, handler)
    return stop
