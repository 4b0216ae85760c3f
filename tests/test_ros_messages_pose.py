"""``MessageBuilder.pose`` fills plain message records without their constructors (the DDS transport's and the
memory transport's classes, the input -> pose path): the message is the constructors' one -- equal, the same
field types, the same bytes on the wire -- for any stamp and position; a body's pose, and classes that are not
plain records (rosbags' frozen ones), go through the constructors."""

from __future__ import annotations

import math
from types import SimpleNamespace

from hypothesis import given, settings
from hypothesis import strategies as st

from multistring_sim.config import load_scenario
from multistring_sim.ros import memory_transport, transport_dds
from multistring_sim.ros.messages import Identity, MessageBuilder, plain_record

SCENARIO = load_scenario('config/thesis_four_string_ramp.yaml').scenario
coordinates = st.one_of(st.floats(-1e3, 1e3), st.sampled_from([0.0, -0.0, 5e-324, math.pi]))


def _builder(factory) -> MessageBuilder:
    return MessageBuilder(factory, Identity.of('support', 'load', 'sim: suspension', '/sim', SCENARIO))


def _by_constructors(b: MessageBuilder, t_ns: int, x) -> object:
    """The pose as the constructors make it (what pose() did before the plain-record fill)."""
    T = b.T
    sec, nsec = divmod(t_ns, 1_000_000_000)
    return T['PoseStamped'](header=T['Header'](stamp=T['Time'](sec=sec, nanosec=nsec), frame_id='support'),
                            pose=T['Pose'](position=T['Point'](x=float(x[0]), y=float(x[1]), z=float(x[2])),
                                           orientation=T['Quaternion'](x=0.0, y=0.0, z=0.0, w=1.0)))


def _fields(m, path=()):
    """Every leaf of a message with its type: (path, type, repr) -- -0.0 is not 0.0, an int is not a float."""
    if hasattr(m, '__dataclass_fields__'):
        return [leaf for name in m.__dataclass_fields__ for leaf in _fields(getattr(m, name), (*path, name))]
    return [(path, type(m).__name__, repr(m))]


DDS = _builder(transport_dds.msg_type)
MEMORY = _builder(memory_transport.msg_type)


def test_the_transports_classes_are_plain_records_and_rosbags_are_not():
    from multistring_sim.logs.schemas import JAZZY
    assert DDS._pose_plain and MEMORY._pose_plain
    assert not plain_record(JAZZY.typestore.types['geometry_msgs/msg/Point'], ('x', 'y', 'z'))
    assert not plain_record(DDS.T['Point'], ('x', 'y'))  # not exactly the fields named


@settings(max_examples=200, deadline=None)
@given(st.integers(0, (2**31 - 1) * 10**9 + 999_999_999), st.tuples(coordinates, coordinates, coordinates))
def test_the_filled_pose_is_the_constructors_pose(t_ns, x):
    snap = SimpleNamespace(position_m=x, bodies=())
    for b in (DDS, MEMORY):
        got, want = b.pose(t_ns, snap), _by_constructors(b, t_ns, x)
        assert type(got) is type(want) and got == want
        assert _fields(got) == _fields(want)
    got, want = DDS.pose(t_ns, snap), _by_constructors(DDS, t_ns, x)
    assert got.serialize() == want.serialize()


def test_a_body_pose_carries_its_attitude_through_the_constructors():
    half = math.radians(15.0)
    body = SimpleNamespace(orientation_wxyz=(math.cos(half), 0.0, 0.0, math.sin(half)))
    m = DDS.pose(10**9, SimpleNamespace(position_m=(0.1, 0.2, -3.0), bodies=(body,)))
    q = m.pose.orientation
    assert (q.x, q.y, q.z, q.w) == (0.0, 0.0, math.sin(half), math.cos(half))


class _Recording:
    """A publisher recording the bytes it writes: ``publish`` as the DDS publisher serializes and pads a
    message, and (``fixed``) the DDS transport's fixed-string writer on a recording sink."""

    def __init__(self, fixed: bool) -> None:
        self.wire: list[bytes] = []
        self.published: list[object] = []
        if fixed:
            self.fixed_string_writer = lambda cls, strings: transport_dds._fixed_string_writer(
                cls, strings, self._sink)

    def _sink(self, data: bytes) -> int:
        self.wire.append(data)
        return 0

    def publish(self, msg) -> None:
        self.published.append(msg)
        data = msg.serialize()
        self._sink(data + bytes(-len(data) % 4))


frames = st.one_of(st.sampled_from(['support', '', 'a', 'abcd', 'frame_ü', '日本']), st.text(max_size=12))


@settings(max_examples=200, deadline=None)
@given(st.integers(0, (2**31 - 1) * 10**9 + 999_999_999), st.tuples(coordinates, coordinates, coordinates), frames)
def test_the_pose_writer_writes_the_poses_bytes_without_the_message(t_ns, x, frame):
    """MessageBuilder.pose_writer on a publisher with a fixed-string writer (DDS) packs a point load's pose
    straight from the snapshot: byte for byte what publish(pose(...)) writes, for any stamp, position
    (-0.0, subnormals) and frame; publish is not called."""
    b = MessageBuilder(transport_dds.msg_type, Identity.of(frame, 'load', 'sim: suspension', '/sim', SCENARIO))
    snap = SimpleNamespace(position_m=x, bodies=())
    fast, ref = _Recording(True), _Recording(False)
    b.pose_writer(fast)(t_ns, snap)
    ref.publish(b.pose(t_ns, snap))
    assert fast.published == [] and fast.wire == ref.wire and len(ref.wire) == 1


def test_the_pose_writer_publishes_a_body_pose_and_on_other_publishers_the_message():
    """A body's pose (its attitude), a publisher without a fixed-string writer (the memory transport, rclpy)
    and a publisher whose publish is replaced after the writer was made (a test, a trace): publish(pose(...))."""
    half = math.radians(15.0)
    body = SimpleNamespace(orientation_wxyz=(math.cos(half), 0.0, 0.0, math.sin(half)))
    body_snap = SimpleNamespace(position_m=(0.1, 0.2, -3.0), bodies=(body,))
    point_snap = SimpleNamespace(position_m=(0.1, 0.2, -3.0), bodies=())
    pub = _Recording(True)
    write = DDS.pose_writer(pub)
    write(10**9, body_snap)
    assert pub.published == [DDS.pose(10**9, body_snap)] and len(pub.wire) == 1
    plain = _Recording(False)
    write = MEMORY.pose_writer(plain)
    seen: list[object] = []
    plain.publish = seen.append  # type: ignore[method-assign]
    write(10**9, point_snap)
    assert seen == [MEMORY.pose(10**9, point_snap)]
