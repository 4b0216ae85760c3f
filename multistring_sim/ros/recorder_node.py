"""The recorder node: the simulator's topics into a rosbag2 bag with MCAP storage.

    recorder [--transport dds|rclpy] --ros-args -r __ns:=/lars -p bag_path:=/data/run1 \\
             -p string_names:="[s1, s2, s3, s4]"

Records, by default, every input and output of the simulator in the node's namespace
(``support/accel``, ``support/imu``, ``mass/pose``, ``mass/twist``, ``strings/state``,
``strings/<name>/wrench`` for each of ``string_names``, ``stability/margin``, ``markers``) and
``/diagnostics``; ``topics`` (``name:pkg/msg/Type`` entries) replaces that list,
``extra_topics`` adds to it.  The bag is written by :class:`~multistring_sim.logs.bag_writer.BagWriter`
(metadata v9, ``ros2msg`` schemas, ``cdr``, QoS and type-hash channel metadata, zstd chunks,
splits by ``max_bag_size_bytes`` / ``max_bag_duration_s``).

Each message is stored as the CDR bytes received (the DDS transport's samples serialise
byte-identically to rosbags' CDR), with log time = the node clock at reception and publish time =
the header stamp (receive time for messages without a header).  Subscriptions are RELIABLE with
a deep history (``qos_depth``) so a burst does not overwrite samples before they are taken.

SIGINT / SIGTERM finish the bag cleanly (the node's spin ends, then the bag is closed); after a
SIGKILL the bag is readable to its last chunk and ``multistring-sim bag repair`` completes it.
A write error (full disk, unwritable path) is logged with the file and the problem, the node
stops, what was written is kept, and the exit code is 1.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..errors import BagError, ConfigError
from ..logs.bag_writer import DEFAULT_QOS as BAG_DEFAULT_QOS
from ..logs.bag_writer import BagWriter, BagWriterConfig
from ..logs.schemas import JAZZY
from .node_api import Node, QoS, configure_logging, stamp_ns

NODE_NAME = 'recorder'

#: The simulator's contract (DESIGN.md), relative to the namespace; wrench topics are added per string.
CONTRACT_TOPICS: tuple[tuple[str, str], ...] = (
    ('support/accel', 'geometry_msgs/msg/AccelStamped'),
    ('support/imu', 'sensor_msgs/msg/Imu'),
    ('mass/pose', 'geometry_msgs/msg/PoseStamped'),
    ('mass/twist', 'geometry_msgs/msg/TwistStamped'),
    ('strings/state', 'sensor_msgs/msg/JointState'),
    ('stability/margin', 'std_msgs/msg/Float64'),
    ('markers', 'visualization_msgs/msg/MarkerArray'),
    ('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray'),
)
WRENCH_TYPE = 'geometry_msgs/msg/WrenchStamped'


def parse_topic_entry(entry: str, key: str) -> tuple[str, str]:
    """``'mass/pose:geometry_msgs/msg/PoseStamped'`` -> (topic, type); ConfigError when malformed."""
    topic, sep, type_name = entry.rpartition(':')
    if not sep or not topic or not JAZZY.knows(type_name):
        raise ConfigError(key, entry, 'entries "topic:pkg/msg/Type" with a ROS 2 Jazzy message type')
    return topic, type_name


def default_bag_path(now_s: float | None = None) -> str:
    """``rosbag2_YYYY_MM_DD-HH_MM_SS`` in the working directory, as ``ros2 bag record`` names it."""
    return time.strftime('rosbag2_%Y_%m_%d-%H_%M_%S', time.localtime(now_s))


def cdr_bytes(msg: Any) -> bytes:
    """CDR bytes (with the 4-byte encapsulation header) of a message from either transport."""
    serialize = getattr(msg, 'serialize', None)
    if serialize is not None:  # cyclonedds IdlStruct: XCDR1 little endian, header included
        return bytes(serialize())
    from rclpy.serialization import serialize_message  # rclpy transport
    return bytes(serialize_message(msg))


class Recorder:
    """Subscribes to the configured topics and writes what arrives into one bag."""

    def __init__(self, node: Node) -> None:
        self.node = node
        p = node.declare_parameter
        bag_path = p('bag_path', '', 'Bag directory to create (must not exist); empty: '
                     'rosbag2_YYYY_MM_DD-HH_MM_SS in the working directory.', read_only=True)
        names = p('string_names', ['s1', 's2'], 'Strings whose strings/<name>/wrench topics are '
                  'recorded (the simulator config\'s string names).', read_only=True)
        topics = p('topics', [''], 'Replace the default topic list: "topic:pkg/msg/Type" entries '
                   '(relative names are put in the namespace); [""]: the simulator contract.',
                   read_only=True)
        extra = p('extra_topics', [''], 'More "topic:pkg/msg/Type" entries to record.', read_only=True)
        depth = p('qos_depth', 10000, 'History depth of each subscription (RELIABLE, KEEP_LAST): '
                  'how many samples per topic may wait while the recorder is busy (10 s at 1 kHz).',
                  range=(1, 100000), read_only=True)
        size = p('max_bag_size_bytes', 0, 'Split into a new .mcap file at this size (0: never).',
                 range=(0, 2**62), read_only=True)
        duration_s = p('max_bag_duration_s', 0.0, 'Split into a new .mcap file after this log-time '
                       'span, s (0: never).', range=(0.0, 1e9), read_only=True)
        chunk_s = p('chunk_interval_s', 1.0, 'Finish a chunk after this log-time span, s: bounds '
                    'what a SIGKILL loses (0: by size only).', range=(0.0, 3600.0), read_only=True)
        compression = p('compression', 'zstd', 'Chunk compression.', choices=('zstd', 'lz4', 'none'),
                        read_only=True)
        if size and size < 1024:
            raise ConfigError('max_bag_size_bytes', size, '0 or at least 1024')
        for name in names:
            if not name or not all(c.isalnum() or c == '_' for c in name):
                raise ConfigError('string_names', names, 'names of letters, digits and _')

        entries: list[tuple[str, str]]
        if [t for t in topics if t]:
            entries = [parse_topic_entry(t, 'topics') for t in topics if t]
        else:
            entries = list(CONTRACT_TOPICS) + [(f'strings/{n}/wrench', WRENCH_TYPE) for n in names]
        entries += [parse_topic_entry(t, 'extra_topics') for t in extra if t]

        self.bag_path = Path(bag_path or default_bag_path())
        config = BagWriterConfig(compression=compression, chunk_interval_s=chunk_s,
                                 max_file_size_bytes=size, max_file_duration_s=duration_s)
        self.writer = BagWriter(self.bag_path, config=config,
                                custom_data={'recorder': node.fully_qualified_name})
        self.error: BagError | None = None
        self.topics: list[str] = []
        qos = QoS(depth=int(depth), reliable=True)
        for topic, type_name in entries:
            fq = node.resolve_topic(topic)
            if fq in self.topics:
                continue
            # The publishers' offered QoS is not visible through the node API: the bag stores
            # the ROS default profile (what the simulator offers).
            self.writer.add_topic(fq, type_name, (BAG_DEFAULT_QOS,))
            node.create_subscription(type_name, topic, self._callback(fq), qos)
            self.topics.append(fq)
        node.logger.info(f'recording {len(self.topics)} topics into {self.bag_path}')

    def _callback(self, fq: str) -> Any:
        writer, node = self.writer, self.node

        def on_message(msg: Any) -> None:
            if self.error is not None:
                return
            log_ns = node.now_ns()
            header = getattr(msg, 'header', None)
            publish_ns = stamp_ns(header.stamp) if header is not None else log_ns
            try:
                writer.write_raw(fq, cdr_bytes(msg), log_ns, publish_ns or log_ns)
            except BagError as exc:
                if writer.closed and self.error is None and writer.failure is None:
                    return  # shutting down: messages after the close are not recorded
                self.error = exc
                node.logger.error(str(exc))
                node.request_shutdown()

        return on_message

    @property
    def message_counts(self) -> dict[str, int]:
        return self.writer.message_counts

    def close(self) -> None:
        """Finish the bag (idempotent) and log what it holds."""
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
    from .args import parse_command_line
    from .runtime import create_node

    configure_logging()
    argv = list(sys.argv[1:] if argv is None else argv)
    node: Node | None = None
    recorder: Recorder | None = None
    try:
        args = parse_command_line(argv)
        node = create_node(args, NODE_NAME)
        recorder = Recorder(node)
        node.spin()
        recorder.close()
        return 0 if recorder.error is None else 1
    except ConfigError as exc:
        print(f'{NODE_NAME}: invalid configuration: {exc}', file=sys.stderr)
        return 2
    except BagError as exc:
        print(f'{NODE_NAME}: {exc}', file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        return 0
    finally:
        if recorder is not None:
            recorder.close()
        if node is not None:
            node.destroy()


if __name__ == '__main__':  # pragma: no cover
    sys.exit(main())
