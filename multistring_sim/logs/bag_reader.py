"""Read rosbag2 bags with MCAP storage (a bag directory or a bare ``.mcap``) without a ROS install.

``BagReader(path).records()`` yields :class:`BagRecord` ``(topic, type_name, log_time_ns,
publish_time_ns, message)`` in file order (the order the recorder received them).

Every failure is a :class:`~multistring_sim.errors.BagError` that names the file and the problem:
a missing file or directory, a malformed ``metadata.yaml``, bytes that are not MCAP, a chunk that
fails its CRC or does not decompress, a record running past the end of the file, a type that is
neither in the ROS 2 Jazzy typestore nor defined by the bag's own schema, a message that does not
decode.  A file whose writer was killed (no footer) is refused unless ``allow_truncated=True``;
then everything up to the last complete chunk is read and :attr:`BagReader.problems` says what
was cut off.  The file is scanned record by record, checking each declared length against the
bytes present, so a partial chunk is never parsed.
"""

from __future__ import annotations

import os
import re
import struct
import zlib
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path
from typing import Any, NamedTuple

import yaml
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Channel, Footer, Header, Message, Metadata, Schema, Statistics

from ..errors import BagError, ConfigError
from .bag_writer import QosProfile
from .schemas import JAZZY, MESSAGE_ENCODING, SCHEMA_ENCODING, MessageTypes

MCAP_MAGIC = b'\x89MCAP0\r\n'
_RECORD_HEAD = struct.Struct('<BQ')
_MESSAGE_HEAD = struct.Struct('<HIQ')  # channel_id, sequence, log_time
_FOOTER_LEN = 9 + 20  # opcode + length + (summary_start u64, summary_offset_start u64, crc u32)
_SPLIT_INDEX = re.compile(r'_(\d+)\.mcap$')


class BagRecord(NamedTuple):
    """One message of a bag."""

    topic: str
    type_name: str
    log_time_ns: int  #: receive time
    publish_time_ns: int  #: header stamp or send time
    message: Any  #: the decoded message, or its CDR bytes with ``decode=False``


@dataclass
class ChannelInfo:
    """A topic as one ``.mcap`` file declares it."""

    topic: str
    type_name: str
    schema_encoding: str
    msgdef: str
    message_encoding: str
    offered_qos_profiles: tuple[QosProfile, ...]
    type_hash: str


@dataclass
class FileScan:
    """What a scan of one ``.mcap`` file found."""

    path: Path
    complete: bool = False  #: ends with a footer and the magic
    data_complete: bool = False  #: the data section ended (DataEnd record) before the end
    truncated_at: int | None = None  #: byte offset of the first incomplete record
    size: int = 0
    chunks: int = 0
    message_count: int = 0
    start_ns: int | None = None
    end_ns: int | None = None
    header: Header | None = None
    statistics: Statistics | None = None
    rosbag2_metadata: str | None = None  #: ``serialized_metadata`` of the ``rosbag2`` record
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    channel_counts: dict[int, int] = field(default_factory=dict)


def file_is_complete(path: Path) -> bool:
    """True when ``path`` ends with an MCAP footer record followed by the magic."""
    try:
        size = path.stat().st_size
        if size < 8 + 9 + _FOOTER_LEN + 8:
            return False
        with path.open('rb') as f:
            f.seek(size - 8 - _FOOTER_LEN)
            tail = f.read(_FOOTER_LEN + 8)
    except OSError as exc:
        raise BagError(f'{path}: cannot read: {exc.strerror or exc}') from exc
    opcode, length = _RECORD_HEAD.unpack_from(tail)
    return tail[-8:] == MCAP_MAGIC and opcode == Opcode.FOOTER and length == 20


def check_mcap_magic(path: Path, head: bytes | None = None) -> bool:
    """BagError "not an MCAP file" unless ``path`` starts with the MCAP magic; ``head``: its first
    8 bytes when the caller has read them.  False for a file shorter than the magic whose bytes
    begin it (a writer killed at once: truncated, not foreign), True otherwise."""
    if head is None:
        try:
            with path.open('rb') as f:
                head = f.read(len(MCAP_MAGIC))
        except FileNotFoundError:
            raise BagError(f'{path}: no such file') from None
        except OSError as exc:
            raise BagError(f'{path}: cannot open: {exc.strerror or exc}') from exc
    if head == MCAP_MAGIC:
        return True
    if len(head) < len(MCAP_MAGIC) and MCAP_MAGIC.startswith(head):
        return False
    raise BagError(f'{path}: not an MCAP file (starts with {head!r}, expected {MCAP_MAGIC!r})')


class _Scanner:
    """Walks the records of one MCAP file, yielding messages chunk by chunk."""

    def __init__(self, path: Path, allow_truncated: bool) -> None:
        self.path = path
        self.allow_truncated = allow_truncated
        self.scan = FileScan(path)
        self.tail_complete = False
        #: channel id -> True to skip a message without building it (topic filters)
        self.skip_channel: Callable[[int], bool] | None = None

    def _truncated(self, offset: int, what: str) -> None:
        if self.tail_complete:  # the file has its footer: a record cut short is damage, not a kill
            raise self._corrupt(offset, what)
        self.scan.truncated_at = offset
        if not self.allow_truncated:
            raise BagError(f'{self.path}: truncated at byte {offset} of {self.scan.size} ({what}); '
                           'the writer was probably killed: "multistring-sim bag repair" rebuilds it')

    def _corrupt(self, offset: int, what: str) -> BagError:
        return BagError(f'{self.path}: corrupt at byte {offset}: {what}')

    def messages(self) -> Iterator[Message]:
        path, scan = self.path, self.scan
        try:
            f = path.open('rb')
        except FileNotFoundError:
            raise BagError(f'{path}: no such file') from None
        except OSError as exc:
            raise BagError(f'{path}: cannot open: {exc.strerror or exc}') from exc
        with f:
            scan.size = os.fstat(f.fileno()).st_size
            self.tail_complete = file_is_complete(path)
            magic = f.read(8)
            if not check_mcap_magic(path, magic):
                self._truncated(len(magic), 'shorter than the MCAP magic')
                return
            offset = 8
            while True:
                head = f.read(9)
                if len(head) < 9:
                    self._truncated(offset, 'file ends inside a record header' if head
                                    else 'no footer: the file ends after a complete record')
                    return
                opcode, length = _RECORD_HEAD.unpack(head)
                if offset + 9 + length > scan.size:
                    self._truncated(offset, f'record of {length} bytes runs past the end of the file')
                    return
                body = f.read(length)
                if len(body) < length:
                    self._truncated(offset, 'short read')
                    return
                if opcode == Opcode.FOOTER:
                    Footer.read(ReadDataStream(BytesIO(body)))
                    if f.read(8) != MCAP_MAGIC:
                        self._truncated(offset + 9 + length, 'footer not followed by the MCAP magic')
                        return
                    scan.complete = True
                    return
                yield from self._record(opcode, body, offset)
                offset += 9 + length

    def _record(self, opcode: int, body: bytes, offset: int) -> Iterator[Message]:
        scan = self.scan
        try:
            stream = ReadDataStream(BytesIO(body))
            if opcode == Opcode.HEADER:
                scan.header = Header.read(stream)
            elif opcode == Opcode.SCHEMA:
                self._schema(Schema.read(stream), offset)
            elif opcode == Opcode.CHANNEL:
                self._channel(Channel.read(stream), offset)
            elif opcode == Opcode.MESSAGE:
                if not scan.data_complete:
                    yield self._message(Message.read(stream, len(body)), offset)
            elif opcode == Opcode.CHUNK:
                yield from self._chunk(body, offset)
            elif opcode == Opcode.METADATA:
                meta = Metadata.read(stream)
                if meta.name == 'rosbag2' and 'serialized_metadata' in meta.metadata:
                    scan.rosbag2_metadata = meta.metadata['serialized_metadata']
            elif opcode == Opcode.STATISTICS:
                scan.statistics = Statistics.read(stream)
            elif opcode == Opcode.DATA_END:
                scan.data_complete = True
            elif opcode == 0 or opcode == 0xFF:
                raise self._corrupt(offset, f'invalid record opcode 0x{opcode:02x}')
            # other records (indexes, attachments, summary offsets) are not needed to read messages
        except BagError:
            raise
        except Exception as exc:  # struct.error, UnicodeDecodeError, EndOfFile from a malformed record
            raise self._corrupt(offset, f'malformed record (opcode 0x{opcode:02x}): {exc!r}') from None

    def _chunk(self, body: bytes, offset: int) -> Iterator[Message]:
        scan = self.scan
        stream = ReadDataStream(BytesIO(body))
        try:
            stream.read8()  # message_start_time
            stream.read8()  # message_end_time
            uncompressed_size = stream.read8()
            uncompressed_crc = stream.read4()
            compression = stream.read_prefixed_string()
            data_len = stream.read8()
            data = stream.read(data_len) if data_len else b''
        except Exception as exc:
            raise self._corrupt(offset, f'malformed chunk header: {exc!r}') from None
        if len(data) != data_len:
            raise self._corrupt(offset, f'chunk declares {data_len} data bytes, holds {len(data)}')
        try:
            if compression == 'zstd':
                import zstandard
                raw = zstandard.ZstdDecompressor().decompress(data, max_output_size=uncompressed_size)
            elif compression == 'lz4':
                import lz4.frame
                raw = lz4.frame.decompress(data)
            elif compression == '':
                raw = data
            else:
                raise self._corrupt(offset, f'unsupported chunk compression {compression!r}')
        except BagError:
            raise
        except Exception as exc:
            raise self._corrupt(offset, f'{compression} chunk does not decompress: {exc}') from None
        if len(raw) != uncompressed_size:
            raise self._corrupt(offset, f'chunk decompresses to {len(raw)} bytes, '
                                        f'declares {uncompressed_size}')
        if uncompressed_crc and zlib.crc32(raw) != uncompressed_crc:
            raise self._corrupt(offset, 'chunk fails its CRC check')
        scan.chunks += 1
        pos, end = 0, len(raw)
        while pos < end:
            if pos + 9 > end:
                raise self._corrupt(offset, 'chunk ends inside a record header')
            opcode, length = _RECORD_HEAD.unpack_from(raw, pos)
            rec = raw[pos + 9:pos + 9 + length]
            if len(rec) != length:
                raise self._corrupt(offset, 'record inside the chunk runs past the chunk')
            if opcode == Opcode.MESSAGE and self.skip_channel is not None and length >= 22:
                cid, _seq, log_time = _MESSAGE_HEAD.unpack_from(rec)
                if self.skip_channel(cid):  # not wanted: count it, do not build it
                    self._count(cid, log_time, offset)
                    pos += 9 + length
                    continue
            rstream = ReadDataStream(BytesIO(rec))
            try:
                if opcode == Opcode.MESSAGE:
                    msg = Message.read(rstream, length)
                elif opcode == Opcode.SCHEMA:
                    self._schema(Schema.read(rstream), offset)
                    msg = None
                elif opcode == Opcode.CHANNEL:
                    self._channel(Channel.read(rstream), offset)
                    msg = None
                else:
                    msg = None
            except BagError:
                raise
            except Exception as exc:
                raise self._corrupt(offset, f'malformed record in chunk: {exc!r}') from None
            if msg is not None:
                yield self._message(msg, offset)
            pos += 9 + length

    def _schema(self, schema: Schema, offset: int) -> None:
        known = self.scan.schemas.get(schema.id)
        if known is not None and (known.name, known.data) != (schema.name, schema.data):
            raise self._corrupt(offset, f'schema id {schema.id} redefined')
        self.scan.schemas[schema.id] = schema

    def _channel(self, channel: Channel, offset: int) -> None:
        known = self.scan.channels.get(channel.id)
        if known is not None and (known.topic, known.schema_id) != (channel.topic, channel.schema_id):
            raise self._corrupt(offset, f'channel id {channel.id} redefined')
        if channel.schema_id and channel.schema_id not in self.scan.schemas:
            raise self._corrupt(offset, f'channel {channel.topic} refers to unknown schema '
                                        f'{channel.schema_id}')
        self.scan.channels[channel.id] = channel

    def _message(self, msg: Message, offset: int) -> Message:
        self._count(msg.channel_id, msg.log_time, offset)
        return msg

    def _count(self, channel_id: int, t: int, offset: int) -> None:
        scan = self.scan
        if channel_id not in scan.channels:
            raise self._corrupt(offset, f'message on unknown channel id {channel_id}')
        scan.message_count += 1
        scan.channel_counts[channel_id] = scan.channel_counts.get(channel_id, 0) + 1
        if scan.start_ns is None or t < scan.start_ns:
            scan.start_ns = t
        if scan.end_ns is None or t > scan.end_ns:
            scan.end_ns = t


def scan_file(path: Path, *, allow_truncated: bool = True) -> Iterator[Message]:
    """Messages of one MCAP file; the generator's ``scan`` is filled as it runs."""
    return _Scanner(path, allow_truncated).messages()


def channel_info(scan: FileScan, channel: Channel) -> ChannelInfo:
    """Topic, type, schema text, QoS and type hash of ``channel`` as declared in the file."""
    schema = scan.schemas.get(channel.schema_id)
    if schema is None:
        type_name, encoding, msgdef = '', '', ''
    else:
        type_name, encoding = schema.name, schema.encoding
        msgdef = schema.data.decode('utf8', errors='replace')
    qos: tuple[QosProfile, ...] = ()
    text = channel.metadata.get('offered_qos_profiles', '')
    if text:
        try:
            items = yaml.safe_load(text) or []
            qos = tuple(QosProfile.from_dict(item) for item in items)
        except (yaml.YAMLError, ConfigError, TypeError, AttributeError, ValueError) as exc:
            raise BagError(f'{scan.path}: offered_qos_profiles of {channel.topic} is malformed: '
                           f'{exc}') from None
    return ChannelInfo(channel.topic, type_name, encoding, msgdef, channel.message_encoding, qos,
                       channel.metadata.get('topic_type_hash', ''))


def bag_files(path: Path, *, allow_missing_metadata: bool) -> tuple[list[Path], dict[str, Any] | None]:
    """The ``.mcap`` files of a bag (directory or bare file) and its parsed ``metadata.yaml``."""
    if not path.exists():
        raise BagError(f'{path}: no such bag (neither a directory nor an .mcap file)')
    if path.is_file():
        return [path], None
    meta_path = path / 'metadata.yaml'
    if not meta_path.exists():
        found = sorted(path.glob('*.mcap'), key=_split_key)
        if not allow_missing_metadata:
            raise BagError(f'{meta_path}: missing (the writer was probably killed; '
                           '"multistring-sim bag repair" rebuilds it)')
        if not found:
            raise BagError(f'{path}: neither metadata.yaml nor any .mcap file in the directory')
        return found, None
    info = read_metadata_yaml(meta_path)
    files = [path / rel for rel in info['relative_file_paths']]
    for f in files:
        if not f.exists():
            raise BagError(f'{f}: listed in {meta_path} but missing')
    return files, info


def read_metadata_yaml(meta_path: Path) -> dict[str, Any]:
    """The ``rosbag2_bagfile_information`` mapping of a ``metadata.yaml``; BagError when malformed."""
    try:
        doc = yaml.safe_load(meta_path.read_text('utf8'))
    except OSError as exc:
        raise BagError(f'{meta_path}: cannot read: {exc.strerror or exc}') from exc
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise BagError(f'{meta_path}: not valid YAML: {exc}') from None
    info = doc.get('rosbag2_bagfile_information') if isinstance(doc, dict) else None
    if not isinstance(info, dict):
        raise BagError(f'{meta_path}: no rosbag2_bagfile_information mapping')
    for key in ('version', 'storage_identifier', 'relative_file_paths', 'topics_with_message_count'):
        if key not in info:
            raise BagError(f'{meta_path}: rosbag2_bagfile_information has no {key}')
    if info['storage_identifier'] != 'mcap':
        raise BagError(f'{meta_path}: storage {info["storage_identifier"]!r}; only mcap bags are read')
    if not isinstance(info['relative_file_paths'], list) or not all(
            isinstance(p, str) for p in info['relative_file_paths']):
        raise BagError(f'{meta_path}: relative_file_paths is not a list of file names')
    return info


def _split_key(p: Path) -> tuple[int, str]:
    m = _SPLIT_INDEX.search(p.name)
    return (int(m.group(1)) if m else -1, p.name)


class BagReader:
    """Reader of one bag.  ``path``: a bag directory or an ``.mcap`` file."""

    def __init__(self, path: str | os.PathLike[str], *, allow_truncated: bool = False,
                 types: MessageTypes = JAZZY) -> None:
        self.path = Path(path)
        self.allow_truncated = allow_truncated
        self._types = types
        self.files, self.metadata = bag_files(self.path, allow_missing_metadata=allow_truncated)
        if not allow_truncated:
            for f in self.files:
                if f.exists() and f.is_file() and not (check_mcap_magic(f) and file_is_complete(f)):
                    raise BagError(f'{f}: truncated: no MCAP footer (the writer was probably killed; '
                                   '"multistring-sim bag repair" rebuilds it)')
        self.scans: list[FileScan] = []
        self.problems: list[str] = []

    def records(self, topics: Iterable[str] | None = None, *, decode: bool = True) -> Iterator[BagRecord]:
        """Every message (of ``topics`` if given) as a BagRecord, file after file."""
        wanted = set(topics) if topics is not None else None
        self.scans = []
        self.problems = []
        for path in self.files:
            scanner = _Scanner(path, self.allow_truncated)
            self.scans.append(scanner.scan)
            channels: dict[int, tuple[str, str] | None] = {}
            if wanted is not None:
                scan_ = scanner.scan

                def skip(cid: int, scan_: FileScan = scan_) -> bool:
                    channel = scan_.channels.get(cid)
                    return channel is not None and channel.topic not in wanted

                scanner.skip_channel = skip
            for msg in scanner.messages():
                if msg.channel_id in channels:
                    route = channels[msg.channel_id]
                else:
                    route = self._route(scanner.scan, msg.channel_id, wanted, decode)
                    channels[msg.channel_id] = route
                if route is None:
                    continue
                topic, type_name = route
                if decode:
                    try:
                        value = self._types.deserialize(msg.data, type_name)
                    except Exception as exc:
                        raise BagError(f'{path}: message on {topic} at log time {msg.log_time} ns does '
                                       f'not decode as {type_name}: {exc!r}') from None
                else:
                    value = msg.data
                yield BagRecord(topic, type_name, msg.log_time, msg.publish_time, value)
            scan = scanner.scan
            if scan.truncated_at is not None:
                self.problems.append(
                    f'{path}: truncated at byte {scan.truncated_at} of {scan.size}; read the '
                    f'{scan.message_count} messages of its {scan.chunks} complete chunks')

    def __iter__(self) -> Iterator[BagRecord]:
        return self.records()

    def _route(self, scan: FileScan, channel_id: int, wanted: set[str] | None,
               decode: bool) -> tuple[str, str] | None:
        info = channel_info(scan, scan.channels[channel_id])
        if wanted is not None and info.topic not in wanted:
            return None
        if not info.type_name:
            raise BagError(f'{scan.path}: topic {info.topic} has no schema, so its type is unknown')
        if decode:
            self._ensure_type(scan.path, info)
        return info.topic, info.type_name

    def _ensure_type(self, path: Path, info: ChannelInfo) -> None:
        if info.message_encoding != MESSAGE_ENCODING:
            raise BagError(f'{path}: topic {info.topic} uses message encoding '
                           f'{info.message_encoding!r}; only {MESSAGE_ENCODING!r} is decoded')
        if self._types.knows(info.type_name):
            return
        if info.schema_encoding != SCHEMA_ENCODING or not info.msgdef.strip():
            raise BagError(f'{path}: topic {info.topic} has unknown type {info.type_name}: not a ROS 2 '
                           f'Jazzy type, and the file carries no {SCHEMA_ENCODING} definition of it '
                           f'(schema encoding {info.schema_encoding!r})')
        if self._types is JAZZY:
            self._types = JAZZY.fork()
        try:
            self._types.learn(info.type_name, info.msgdef)
        except ConfigError as exc:
            raise BagError(f'{path}: topic {info.topic} has unknown type {info.type_name} whose '
                           f'definition in the file does not parse: {exc}') from None

    def topics(self) -> dict[str, ChannelInfo]:
        """Topic -> declaration, from the files' channels (scans headers of complete files only)."""
        out: dict[str, ChannelInfo] = {}
        for path in self.files:
            scan = _summary_scan(path, self.allow_truncated)
            for channel in scan.channels.values():
                out.setdefault(channel.topic, channel_info(scan, channel))
        return out


def _summary_scan(path: Path, allow_truncated: bool) -> FileScan:
    """Schemas and channels of a file: from its summary section when complete, else by a scan."""
    if file_is_complete(path):
        from mcap.reader import make_reader
        try:
            with path.open('rb') as f:
                summary = make_reader(f).get_summary()
        except Exception as exc:
            raise BagError(f'{path}: unreadable summary section: {exc!r}') from None
        if summary is not None:
            scan = FileScan(path, complete=True)
            scan.schemas = dict(summary.schemas)
            scan.channels = dict(summary.channels)
            scan.statistics = summary.statistics
            return scan
    scanner = _Scanner(path, allow_truncated)
    for _ in scanner.messages():
        pass
    return scanner.scan


def read_bag(path: str | os.PathLike[str], topics: Iterable[str] | None = None, *, decode: bool = True,
             **kwargs: Any) -> list[BagRecord]:
    """All records of a bag as a list (``kwargs``: BagReader's options)."""
    return list(BagReader(path, **kwargs).records(topics, decode=decode))
