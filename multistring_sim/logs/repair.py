"""Repair a bag whose writer was killed: complete its ``.mcap`` files and rebuild ``metadata.yaml``.

A writer killed outright (SIGKILL, power cut of the process) leaves ``NAME_<i>.mcap`` files without
footer, summary or ``rosbag2`` metadata record, and no ``metadata.yaml``.  Every chunk finished
before the kill is intact.  :func:`repair_bag`:

1. scans each file; a complete file (footer and magic) is left as it is;
2. copies the readable messages of an incomplete file (every complete chunk, with its schemas,
   channels, QoS and type-hash metadata, log and publish times and sequence numbers) into
   ``<file>.repair.tmp`` next to it, finished with the ``rosbag2`` record and a summary section;
3. reads the copy back and checks that it holds exactly the messages recovered;
4. keeps the original (a hard link, unless ``keep_backup=False``) and renames the copy over the
   original (atomic), then writes ``metadata.yaml`` atomically, keeping the one it replaces.

Originals are kept *beside* the bag, in ``<bag>.orig/`` (``<bag>.orig1/``, ... when that exists
from an earlier repair) under their own names -- never inside the bag folder, where
``ros2 bag info`` would count them as part of the bag.  A bare ``.mcap`` file's original is
``<file>.orig`` next to it.

The input's readable data is never lost: nothing is renamed until its verified copy exists, and
a corrupt chunk in the middle of a file stops the repair with a BagError before any change.
"""

from __future__ import annotations

import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, cast

import yaml
from mcap.records import Channel, Schema
from mcap.writer import Writer

from ..errors import BagError
from .bag_reader import (
    FileScan,
    _Scanner,
    _split_key,
    channel_info,
    file_is_complete,
    read_metadata_yaml,
)
from .bag_writer import (
    _COMPRESSION,
    BagSummary,
    FileInfo,
    TopicInfo,
    _FileSink,
    _fsync_dir,
    bag_metadata,
    metadata_yaml,
    write_text_atomically,
)
from .schemas import JAZZY


@dataclass
class RepairReport:
    """What :func:`repair_bag` found and did."""

    bag: Path
    rewritten: list[Path] = field(default_factory=list)  #: incomplete files completed
    untouched: list[Path] = field(default_factory=list)  #: files that were already complete
    backups: list[Path] = field(default_factory=list)
    recovered: dict[str, int] = field(default_factory=dict)  #: file name -> messages it now holds
    discarded_bytes: dict[str, int] = field(default_factory=dict)  #: file name -> bytes of its cut tail
    metadata_written: bool = False
    message_count: int = 0

    @property
    def changed(self) -> bool:
        return bool(self.rewritten) or self.metadata_written

    def describe(self) -> str:
        lines = [f'bag {self.bag}: {self.message_count} messages in '
                 f'{len(self.rewritten) + len(self.untouched)} file(s)']
        for p in self.rewritten:
            lines.append(f'  rewrote {p.name}: {self.recovered[p.name]} messages recovered, '
                         f'{self.discarded_bytes[p.name]} bytes of an unfinished chunk dropped')
        for p in self.untouched:
            lines.append(f'  {p.name}: complete, left as it was')
        for p in self.backups:
            lines.append(f'  original kept as {p}')
        lines.append('  metadata.yaml rebuilt' if self.metadata_written else '  metadata.yaml was complete')
        return '\n'.join(lines)


def _bag_mcap_files(bag: Path) -> list[Path]:
    listed: list[Path] = []
    meta = bag / 'metadata.yaml'
    if meta.exists():
        try:
            listed = [bag / p for p in read_metadata_yaml(meta)['relative_file_paths']]
        except BagError:
            listed = []
    found = [p for p in bag.glob('*.mcap') if p.is_file()]
    files = sorted({*[p for p in listed if p.exists()], *found}, key=_split_key)
    if not files:
        raise BagError(f'{bag}: no .mcap files to repair')
    return files


def _scan(path: Path) -> FileScan:
    scanner = _Scanner(path, allow_truncated=True)
    for _ in scanner.messages():
        pass
    return scanner.scan


def _summary_from_scans(scans: list[FileScan]) -> BagSummary:
    summary = BagSummary()
    topics: dict[str, TopicInfo] = {}
    distro, custom = None, None
    for scan in scans:
        info_file = FileInfo(scan.path.name, scan.message_count, scan.start_ns, scan.end_ns)
        summary.files.append(info_file)
        for cid, channel in scan.channels.items():
            ch = channel_info(scan, channel)
            topic = topics.get(ch.topic)
            if topic is None:
                type_hash = ch.type_hash
                if not type_hash and JAZZY.knows(ch.type_name):
                    type_hash = JAZZY.schema(ch.type_name).type_hash
                topic = TopicInfo(ch.topic, ch.type_name, type_hash, ch.msgdef, ch.offered_qos_profiles,
                                  ch.message_encoding, 0)
                topics[ch.topic] = topic
                summary.topics.append(topic)
            topic.message_count += scan.channel_counts.get(cid, 0)
        if scan.rosbag2_metadata:
            try:
                old = yaml.safe_load(scan.rosbag2_metadata)
                distro = old.get('ros_distro') or distro
                custom = old.get('custom_data') or custom
            except (yaml.YAMLError, AttributeError):
                pass
    summary.ros_distro = distro or 'jazzy'
    summary.custom_data = custom
    return summary


def _rewrite(path: Path, scan_so_far: list[FileScan]) -> tuple[Path, FileScan]:
    """Copy the readable records of ``path`` into a complete ``<path>.repair.tmp``; verify it."""
    tmp = path.with_name(path.name + '.repair.tmp')
    if tmp.exists():
        tmp.unlink()  # left by an interrupted repair: ours, never the input
    scanner = _Scanner(path, allow_truncated=True)
    try:
        sink = _FileSink(tmp)
    except OSError as exc:
        raise BagError(f'{tmp}: cannot create: {exc.strerror or exc}') from exc
    try:
        writer = Writer(cast(IO[bytes], sink), compression=_COMPRESSION['zstd'])
        header_written = False
        schema_map: dict[int, int] = {}
        channel_map: dict[int, int] = {}
        count = 0
        for msg in scanner.messages():
            scan = scanner.scan
            if not header_written:
                writer.start(profile=scan.header.profile if scan.header else 'ros2',
                             library='multistring_sim bag repair')
                header_written = True
            cid = channel_map.get(msg.channel_id)
            if cid is None:
                channel: Channel = scan.channels[msg.channel_id]
                sid = 0
                if channel.schema_id:
                    sid = schema_map.get(channel.schema_id, 0)
                    if not sid:
                        schema: Schema = scan.schemas[channel.schema_id]
                        sid = writer.register_schema(schema.name, schema.encoding, schema.data)
                        schema_map[channel.schema_id] = sid
                cid = writer.register_channel(channel.topic, channel.message_encoding, sid,
                                              dict(channel.metadata))
                channel_map[msg.channel_id] = cid
            writer.add_message(cid, msg.log_time, msg.data, msg.publish_time, msg.sequence)
            count += 1
        scan = scanner.scan
        if not header_written:
            writer.start(profile=scan.header.profile if scan.header else 'ros2',
                         library='multistring_sim bag repair')
        for old_id, channel in scan.channels.items():  # declared topics without recovered messages
            if old_id not in channel_map and channel.schema_id in scan.schemas:
                sid = schema_map.get(channel.schema_id, 0)
                if not sid:
                    schema = scan.schemas[channel.schema_id]
                    sid = writer.register_schema(schema.name, schema.encoding, schema.data)
                    schema_map[channel.schema_id] = sid
                channel_map[old_id] = writer.register_channel(channel.topic, channel.message_encoding,
                                                              sid, dict(channel.metadata))
        summary = _summary_from_scans([*scan_so_far, scan])
        writer.add_metadata('rosbag2', {'serialized_metadata': yaml.safe_dump(
            bag_metadata(summary), sort_keys=False, default_flow_style=False)})
        writer.finish()  # type: ignore[no-untyped-call]
        sink.close()
    except OSError as exc:
        sink.close(sync=False)
        tmp.unlink(missing_ok=True)
        raise BagError(f'{tmp}: cannot write the repaired copy: {exc.strerror or exc}') from exc
    except BaseException:
        sink.close(sync=False)
        tmp.unlink(missing_ok=True)
        raise
    check = _Scanner(tmp, allow_truncated=False)
    n = sum(1 for _ in check.messages())
    if not check.scan.complete or n != count:
        tmp.unlink(missing_ok=True)
        raise BagError(f'{tmp}: the repaired copy reads back {n} messages, expected {count}; '
                       f'{path} left unchanged')
    return tmp, scan


class _Backups:
    """Where the originals of one repair go: ``<bag>.orig/`` beside a bag folder (created on first
    use; the first free of ``.orig``, ``.orig1``, ...), ``<file>.orig`` beside a bare file."""

    def __init__(self, bag: Path, bare: bool) -> None:
        self.bag = bag.resolve()
        self.bare = bare
        self.folder: Path | None = None

    def place_for(self, path: Path) -> Path:
        if self.bare:
            candidate = path.with_name(path.name + '.orig')
            i = 1
            while candidate.exists():
                candidate = path.with_name(f'{path.name}.orig{i}')
                i += 1
            return candidate
        if self.folder is None:
            folder = self.bag.with_name(self.bag.name + '.orig')
            i = 1
            while folder.exists():
                folder = self.bag.with_name(f'{self.bag.name}.orig{i}')
                i += 1
            try:
                folder.mkdir()
            except OSError as exc:
                raise BagError(f'{folder}: cannot create the folder for the originals: '
                               f'{exc.strerror or exc}') from exc
            self.folder = folder
        return self.folder / path.name


def _swap(path: Path, tmp: Path, backups: _Backups | None) -> Path | None:
    backup = None
    try:
        if backups is not None:
            backup = backups.place_for(path)
            try:
                os.link(path, backup)
            except OSError:
                shutil.copy2(path, backup)  # no hard links here: a copy, then move the repaired one in
        os.replace(tmp, path)
        _fsync_dir(path.parent)
    except OSError as exc:
        raise BagError(f'{path}: cannot put the repaired copy {tmp.name} in place: '
                       f'{exc.strerror or exc}') from exc
    return backup


def repair_bag(bag: str | os.PathLike[str], *, keep_backup: bool = True) -> RepairReport:
    """Complete every incomplete ``.mcap`` of ``bag`` and (re)write its ``metadata.yaml``.

    ``bag`` is a bag directory or a bare ``.mcap`` file (then only the file is completed).
    Raises BagError naming the file when a file is corrupt beyond its cut-off end.
    """
    path = Path(bag)
    if not path.exists():
        raise BagError(f'{path}: no such bag')
    bare = path.is_file()
    report = RepairReport(path)
    backups = _Backups(path, bare) if keep_backup else None
    files = [path] if bare else _bag_mcap_files(path)
    # First pass: read every file through (raises on corruption before anything changes).
    scans = [_scan(f) for f in files]
    final_scans: list[FileScan] = []
    for f, scan in zip(files, scans, strict=True):
        if scan.complete and file_is_complete(f):
            report.untouched.append(f)
            final_scans.append(scan)
            continue
        tmp, rescan = _rewrite(f, final_scans)
        cut = scan.size - (scan.truncated_at or scan.size)
        backup = _swap(f, tmp, backups)
        if backup is not None:
            report.backups.append(backup)
        report.rewritten.append(f)
        report.discarded_bytes[f.name] = cut
        rescan.path = f
        final_scans.append(rescan)
    for scan in final_scans:
        report.recovered[scan.path.name] = scan.message_count
    report.message_count = sum(s.message_count for s in final_scans)
    if bare:
        return report
    meta = path / 'metadata.yaml'
    summary = _summary_from_scans(final_scans)
    text = metadata_yaml(summary)
    current = None
    if meta.exists():
        try:
            read_metadata_yaml(meta)
            current = meta.read_text('utf8')
        except BagError:
            current = None
    if current is None or report.rewritten or not _metadata_matches(current, summary):
        if meta.exists() and backups is not None:  # the one being replaced, valid or not
            backup = backups.place_for(meta)
            try:
                shutil.copy2(meta, backup)
            except OSError as exc:
                raise BagError(f'{meta}: cannot keep the original as {backup}: {exc.strerror or exc}') from exc
            report.backups.append(backup)
        write_text_atomically(meta, text)
        report.metadata_written = True
    return report


def _metadata_matches(text: str, summary: BagSummary) -> bool:
    """True when ``text`` lists the same files and per-topic counts as ``summary``."""
    try:
        info = yaml.safe_load(text)['rosbag2_bagfile_information']
        files = info['relative_file_paths']
        counts = {t['topic_metadata']['name']: t['message_count'] for t in info['topics_with_message_count']}
    except (yaml.YAMLError, KeyError, TypeError):
        return False
    return (files == [f.path for f in summary.files]
            and counts == {t.name: t.message_count for t in summary.topics})
