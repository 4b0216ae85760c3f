"""The recorder node: the simulator's topics into a rosbag2 bag with MCAP storage.

    recorder [--transport dds|rclpy] --ros-args -r __ns:=/lars -p bag_path:=/data/run1 \\
             -p string_names:="[s1, s2, s3, s4]"      # or -p scenario_file:=config/davit_rescue_boat_lowering.yaml

Records, by default, every input and output of the simulator in the node's namespace
(``support/accel``, ``support/imu``, ``mass/pose``, ``mass/twist``, ``strings/state``,
``strings/<name>/wrench`` for each of ``string_names``, or of the strings of ``scenario_file`` (the
simulator's scenario: a rigging network's fall and slings too),
``stability/margin``, ``markers``), the winch topics (``winch/command``, ``winch/brake``,
``winch/state``: a topic nobody publishes stays an empty channel), the water topics (``water/surface``,
``water/submerged_fraction``, ``water/wrench``: a bag of a scenario with water played back), ``/diagnostics``,
``/tf`` (the load's frame with a body's attitude, a network's free points) and ``/tf_static`` (the anchors; subscribed
TRANSIENT_LOCAL, so a recorder started after the simulator still gets it, and stored with the latched
QoS, so ``ros2 bag play`` latches it again); ``topics`` (``name:pkg/msg/Type`` entries) replaces that
list, ``extra_topics`` adds to it.  The bag is written by :class:`~multistring_sim.logs.bag_writer.BagWriter`
(metadata v9, ``ros2msg`` schemas, ``cdr``, QoS and type-hash channel metadata, zstd chunks,
splits by ``max_bag_size_bytes`` / ``max_bag_duration_s``).

Each message is stored as the CDR bytes received, with log time = the node clock at reception
and publish time = the header stamp, or the writer's send (source) time for messages without a
header.  On the DDS transport the subscriptions hand over the bytes as received
(``raw_samples``, default true: no decode and re-encode; it wraps the transport subscription's
cyclonedds reader); otherwise each decoded message is serialised again (byte-identical CDR).
Subscriptions are RELIABLE with a deep history (``qos_depth``) so a burst does not overwrite
samples before they are taken.

SIGINT / SIGTERM finish the bag cleanly (the node's spin ends, then the bag is closed); after a
SIGKILL the bag is readable to its last chunk and ``multistring-sim bag repair`` completes it.
A chunk is finished at the latest ``chunk_interval_s`` after its first message (by a timer when
the topics go quiet), so a SIGKILL loses at most that much.
A write error (full disk, unwritable path) is logged with the file and the problem, the node
stops, what was written is kept, and the exit code is 1.
"""

from __future__ import annotations

import struct
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from rosbags.interfaces import Nodetype

from ..errors import BagError, ConfigError
from ..logs.bag_writer import DEFAULT_QOS as BAG_DEFAULT_QOS
from ..logs.bag_writer import LATCHED_QOS as BAG_LATCHED_QOS
from ..logs.bag_writer import BagWriter, BagWriterConfig
from ..logs.schemas import JAZZY
from .args import refuse_undeclared_parameters
from .messages import INPUT_TOPICS, OUTPUT_TOPICS, TF_TOPICS, WATER_TOPICS, WRENCH_TYPE
from .node_api import Node, QoS, stamp_ns
from .winch_commands import WINCH_TOPICS

NODE_NAME = 'recorder'

#: The simulator's contract (DESIGN.md), relative to the namespace; wrench topics are added per string, and
#: the winch topics (WINCH_TOPICS: a controller's commands, the winches' state) and TF_TOPICS after them.
CONTRACT_TOPICS: tuple[tuple[str, str], ...] = INPUT_TOPICS + OUTPUT_TOPICS
#: Latched topics: subscribed TRANSIENT_LOCAL and stored with the latched QoS.
LATCHED_TOPICS = frozenset({'/tf_static'})


def parse_topic_entry(entry: str, key: str) -> tuple[str, str]:
    """``'mass/pose:geometry_msgs/msg/PoseStamped'`` -> (topic, type); ConfigError when malformed."""
    topic, sep, type_name = entry.rpartition(':')
    if not sep or not topic or not JAZZY.knows(type_name):
        raise ConfigError(key, entry, 'entries "topic:pkg/msg/Type" with a ROS 2 Jazzy message type')
    return topic, type_name


def default_bag_path(now_s: float | None = None) -> str:
    """``rosbag2_YYYY_MM_DD-HH_MM_SS`` in the working directory, as ``ros2 bag record`` names it."""
    return time.strftime('rosbag2_%Y_%m_%d-%H_%M_%S', time.localtime(now_s))


def starts_with_header(type_name: str) -> bool:
    """True when the type's first field is a ``std_msgs/msg/Header`` (its stamp is bytes 4..12)."""
    fields = JAZZY.typestore.fielddefs[type_name][1]
    return bool(fields) and fields[0][1] == (Nodetype.NAME, 'std_msgs/msg/Header')


def cdr_header_stamp_ns(data: bytes) -> int:
    """``header.stamp`` of CDR bytes whose message starts with a Header (0 if too short)."""
    if len(data) < 12:
        return 0
    fmt = '<iI' if data[1] & 1 else '>iI'  # encapsulation 00 01: little endian, 00 00: big
    sec, nsec = struct.unpack_from(fmt, data, 4)
    return int(sec) * 1_000_000_000 + int(nsec)


class RawSample:
    """A sample as received: its CDR bytes and the writer's source timestamp."""

    __slots__ = ('data', 'source_timestamp_ns')

    def __init__(self, data: bytes, source_timestamp_ns: int) -> None:
        self.data = data
        self.source_timestamp_ns = source_timestamp_ns


class _RawTakeReader:
    """Stands in for the cyclonedds DataReader of a DDS-transport subscription: ``take`` hands
    over the bytes as received (no decoding and re-encoding); everything else is the reader's."""

    def __init__(self, reader: Any) -> None:
        from cyclonedds._clayer import ddspy_take
        from cyclonedds.core import DDSException, InstanceState, SampleState, ViewState
        self._reader = reader
        self._take_raw = ddspy_take
        self._error = DDSException
        self._mask = SampleState.Any | ViewState.Any | InstanceState.Any

    def take(self, N: int = 1, condition: Any = None) -> list[RawSample]:
        ret = self._take_raw(self._reader._ref, self._mask, N)
        if isinstance(ret, int):
            raise self._error(ret, f'taking samples of {self._reader!r}')
        return [RawSample(bytes(data), int(info.source_timestamp)) for data, info in ret if info.valid_data]

    def __getattr__(self, name: str) -> Any:
        return getattr(self._reader, name)


def use_raw_samples(subscription: object) -> bool:
    """Make a DDS-transport subscription deliver :class:`RawSample`; False where not possible
    (rclpy transport, or a transport without a cyclonedds ``reader``): decoded messages then."""
    reader = getattr(subscription, 'reader', None)
    if reader is None or not hasattr(reader, '_ref'):
        return False
    try:
        wrapped = _RawTakeReader(reader)
    except ImportError:
        return False
    subscription.reader = wrapped  # type: ignore[attr-defined]
    return True


def cdr_bytes(msg: Any) -> bytes:
    """CDR bytes (with the 4-byte encapsulation header) of a message from either transport."""
    serialize = getattr(msg, 'serialize', None)
    if serialize is not None:  # cyclonedds IdlStruct: XCDR1 little endian, header included
        return bytes(serialize())
    from rclpy.serialization import serialize_message  # rclpy transport
    return bytes(serialize_message(msg))


def scenario_string_names(path: str, given: Sequence[str] | None = None) -> list[str]:
    """The string names of a scenario file (every string of a network: the fall, the slings), in its order;
    ``given`` (string_names set too) must be among them (ConfigError naming the others)."""
    from ..app.scenario import load_scenario_mapping, scenario_from_mapping
    names = list(scenario_from_mapping(load_scenario_mapping(path)).scenario.geometry.names)
    if given is not None and not set(given) <= set(names):
        raise ConfigError('string_names', list(given), f'strings of scenario_file {path} ({", ".join(names)})')
    return names if given is None else list(given)


def declare_parameters(node: Any) -> dict[str, Any]:
    """Declare the recorder's parameters on ``node``; their values by name (also builds --help)."""
    p = node.declare_parameter
    return {
        'bag_path': p('bag_path', '', 'Bag directory to create (must not exist); empty: '
                      'rosbag2_YYYY_MM_DD-HH_MM_SS in the working directory.', read_only=True),
        'string_names': p('string_names', ['s1', 's2'], 'Strings whose strings/<name>/wrench topics are '
                          'recorded (the simulator config\'s string names); with scenario_file: its strings.',
                          read_only=True),
        'scenario_file': p('scenario_file', '', 'The simulator\'s scenario YAML: the wrenches recorded are its '
                           'strings\' (a network\'s fall and slings); "" = string_names.', read_only=True),
        'topics': p('topics', [''], 'Replace the default topic list: "topic:pkg/msg/Type" entries '
                    '(relative names are put in the namespace); [""]: the simulator contract.', read_only=True),
        'extra_topics': p('extra_topics', [''], 'More "topic:pkg/msg/Type" entries to record.', read_only=True),
        'qos_depth': p('qos_depth', 10000, 'History depth of each subscription (RELIABLE, KEEP_LAST): '
                       'how many samples per topic may wait while the recorder is busy (10 s at 1 kHz).',
                       range=(1, 100000), read_only=True),
        'max_bag_size_bytes': p('max_bag_size_bytes', 0, 'Split into a new .mcap file at this size (0: never).',
                                range=(0, 2**62), read_only=True),
        'max_bag_duration_s': p('max_bag_duration_s', 0.0, 'Split into a new .mcap file after this log-time '
                                'span, s (0: never).', range=(0.0, 1e9), read_only=True),
        'chunk_interval_s': p('chunk_interval_s', 1.0, 'Finish a chunk after this log-time span, s: bounds '
                              'what a SIGKILL loses (0: by size only).', range=(0.0, 3600.0), read_only=True),
        'compression': p('compression', 'zstd', 'Chunk compression.', choices=('zstd', 'lz4', 'none'),
                         read_only=True),
        'raw_samples': p('raw_samples', True, 'DDS transport: store the CDR bytes as received instead of '
                         'decoding and re-encoding each message (same bytes, several times faster).',
                         read_only=True),
    }


def parameters_help() -> str:
    from .runtime import parameters_help as help_from
    return help_from(NODE_NAME, declare_parameters, 'Records the simulator\'s topics into a rosbag2 bag '
                     '(MCAP storage); SIGINT or SIGTERM finishes the bag.')


class Recorder:
    """Subscribes to the configured topics and writes what arrives into one bag."""

    def __init__(self, node: Node) -> None:
        self.node = node
        v = declare_parameters(node)
        refuse_undeclared_parameters(node, 'the recorder')  # before the bag folder exists
        bag_path, names, topics, extra = v['bag_path'], v['string_names'], v['topics'], v['extra_topics']
        if v['scenario_file']:
            names = scenario_string_names(v['scenario_file'], names if 'string_names' in node.overridden_names()
                                          else None)
        depth, size, duration_s = v['qos_depth'], v['max_bag_size_bytes'], v['max_bag_duration_s']
        chunk_s, compression, raw = v['chunk_interval_s'], v['compression'], v['raw_samples']
        if size and size < 1024:
            raise ConfigError('max_bag_size_bytes', size, '0 or at least 1024')
        for name in names:
            if not name or not all(c.isalnum() or c == '_' for c in name):
                raise ConfigError('string_names', names, 'names of letters, digits and _')

        entries: list[tuple[str, str]]
        if [t for t in topics if t]:
            entries = [parse_topic_entry(t, 'topics') for t in topics if t]
        else:
            entries = list(CONTRACT_TOPICS) + [(f'strings/{n}/wrench', WRENCH_TYPE) for n in names] + \
                list(WINCH_TOPICS) + list(WATER_TOPICS) + list(TF_TOPICS)
        entries += [parse_topic_entry(t, 'extra_topics') for t in extra if t]

        self.bag_path = Path(bag_path or default_bag_path())
        config = BagWriterConfig(compression=compression, chunk_interval_s=chunk_s,
                                 max_file_size_bytes=size, max_file_duration_s=duration_s)
        self.writer = BagWriter(self.bag_path, config=config,
                                custom_data={'recorder': node.fully_qualified_name})
        self.error: BagError | None = None
        self._closed = False
        self.topics: list[str] = []
        self.raw = False
        qos = QoS(depth=int(depth), reliable=True)
        latched = QoS(depth=int(depth), reliable=True, transient_local=True)
        for topic, type_name in entries:
            fq = node.resolve_topic(topic)
            if fq in self.topics:
                continue
            # The publishers' offered QoS is not visible through the node API: the bag stores
            # the profile the simulator offers (ROS default; latched for /tf_static).
            is_latched = fq in LATCHED_TOPICS
            self.writer.add_topic(fq, type_name, (BAG_LATCHED_QOS if is_latched else BAG_DEFAULT_QOS,))
            sub = node.create_subscription(type_name, topic, self._callback(fq, starts_with_header(type_name)),
                                           latched if is_latched else qos)
            self.raw = bool(raw) and use_raw_samples(sub)
            self.topics.append(fq)
        self._chunk_interval_ns = int(chunk_s * 1e9)
        if chunk_s > 0:  # quiet topics: finish a pending chunk by the clock, not by the next message
            node.create_timer(chunk_s / 2, self._flush_stale_chunk)
        node.logger.info(f'recording {len(self.topics)} topics into {self.bag_path}'
                         f'{" (raw CDR samples)" if self.raw else ""}')

    def _callback(self, fq: str, stamped: bool) -> Any:
        writer, node = self.writer, self.node

        def on_message(msg: Any) -> None:
            """log time: node clock now; publish time: header stamp, else the send time."""
            if self.error is not None:
                return
            log_ns = node.now_ns()
            if isinstance(msg, RawSample):
                data = msg.data
                publish_ns = cdr_header_stamp_ns(data) if stamped else 0
                publish_ns = publish_ns or msg.source_timestamp_ns
            else:
                data = cdr_bytes(msg)
                header = getattr(msg, 'header', None)
                publish_ns = stamp_ns(header.stamp) if header is not None else 0
                info = getattr(msg, 'sample_info', None)  # cyclonedds attaches the SampleInfo
                publish_ns = publish_ns or int(getattr(info, 'source_timestamp', 0) or 0)
            try:
                writer.write_raw(fq, data, log_ns, publish_ns or log_ns)
            except BagError as exc:
                if writer.closed and self.error is None and writer.failure is None:
                    return  # shutting down: messages after the close are not recorded
                self.error = exc
                node.logger.error(str(exc))
                node.request_shutdown()

        return on_message

    def _flush_stale_chunk(self) -> None:
        since = self.writer.open_chunk_since_ns
        if since is None or self.error is not None or self.writer.closed:
            return
        if self.node.now_ns() - since >= self._chunk_interval_ns:
            try:
                self.writer.flush()
            except BagError as exc:
                self.error = exc
                self.node.logger.error(str(exc))
                self.node.request_shutdown()

    @property
    def message_counts(self) -> dict[str, int]:
        return self.writer.message_counts

    def exit_code(self) -> int:
        """0 after a clean recording, 1 after a write error."""
        return 0 if self.error is None else 1

    def close(self) -> None:
        """Finish the bag and log what it holds, once (later calls do nothing)."""
        if self._closed:
            return
        self._closed = True
        if self.error is None:
            self.node.drain()  # samples received before the stop, still in the readers' caches
        try:
            self.writer.close()
        except BagError as exc:
            self.error = self.error or exc
            self.node.logger.error(str(exc))
        counts = self.writer.message_counts
        self.node.logger.info(f'recorded {sum(counts.values())} messages into {self.bag_path}: '
                              + ', '.join(f'{t} {n}' for t, n in counts.items()))


def main(argv: Sequence[str] | None = None) -> int:
    """``recorder`` executable: exit 0 on a clean stop, 1 on a write error, 2 on a bad configuration."""
    from .runtime import run
    return run(argv, NODE_NAME, Recorder, parameters_help)


if __name__ == '__main__':  # pragma: no cover
    sys.exit(main())
