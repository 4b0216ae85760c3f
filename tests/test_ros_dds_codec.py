"""The DDS transport's compiled XCDR1 codec writes and reads exactly what cyclonedds-python's generic machines do.

Every message type of the Jazzy type store the transport can build, and the service request /
reply types, with seeded random values (empty and filled sequences, strings of every length
residue, unicode, extreme integers, non-finite floats): the bytes equal the generic serializer's,
and both deserializers give the same message back.
"""

from __future__ import annotations

import math
import random
import struct
import sys
from typing import Any

import pytest

pytest.importorskip('cyclonedds')

from cyclonedds.idl import IdlStruct  # noqa: E402

from multistring_sim.errors import ConfigError  # noqa: E402
from multistring_sim.ros import transport_dds as td  # noqa: E402

pytestmark = pytest.mark.skipif(sys.byteorder != 'little', reason='the compiled codec is little endian only')

_INT_RANGES = {'int8': 8, 'int16': 16, 'int32': 32, 'int64': 64}
_UINT_RANGES = {'uint8': 8, 'byte': 8, 'char': 8, 'uint16': 16, 'uint32': 32, 'uint64': 64}
_STRINGS = ('', 'a', 'ab', 'abc', 'abcd', 'frame_ü', 'x' * 9, '日本')


def _value(rng: random.Random, node: tuple[Any, Any]) -> Any:
    kind, desc = node
    if kind == td.Nodetype.BASE:
        name, bound = desc
        if name == 'string':
            s = rng.choice(_STRINGS)
            return s[:bound] if bound else s
        if name == 'bool':
            return rng.random() < 0.5
        if name in _INT_RANGES:
            n = _INT_RANGES[name]
            return rng.choice((-(2 ** (n - 1)), 2 ** (n - 1) - 1, rng.randint(-(2 ** (n - 1)), 2 ** (n - 1) - 1)))
        if name in _UINT_RANGES:
            return rng.choice((0, 2 ** _UINT_RANGES[name] - 1, rng.randint(0, 2 ** _UINT_RANGES[name] - 1)))
        if name == 'float32':
            return struct.unpack('<f', struct.pack('<f', rng.uniform(-1e6, 1e6)))[0]
        return rng.choice((rng.uniform(-1e9, 1e9), math.inf, -0.0, 5e-324, 1.0 / 3.0))
    if kind == td.Nodetype.NAME:
        return _message(rng, td.msg_type(desc))
    if kind == td.Nodetype.ARRAY:
        sub, n = desc
        return [_value(rng, sub) for _ in range(n)]
    sub, bound = desc
    return [_value(rng, sub) for _ in range(rng.randint(0, min(bound or 3, 3)))]


def _message(rng: random.Random, cls: Any) -> Any:
    _consts, fields = td.typestore().fielddefs[cls.__ros_type__]
    msg = cls()
    for fname, node in fields:
        setattr(msg, fname, _value(rng, node))
    return msg


def _message_types() -> list[Any]:
    out = []
    for name in sorted(td.typestore().fielddefs):
        if '/msg/' not in name:
            continue
        try:
            out.append(td.msg_type(name))
        except ConfigError:  # a field type the transport does not build (wstring): not on the wire here
            continue
    return out


def _same(a: Any, b: Any) -> bool:
    """Equal, NaN-safe and -0.0-aware, field by field."""
    if isinstance(a, float) and isinstance(b, float):
        return struct.pack('<d', a) == struct.pack('<d', b)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if hasattr(a, '__codec_fields__'):
        return type(a) is type(b) and all(_same(getattr(a, f), getattr(b, f)) for f, _ in a.__codec_fields__)
    return type(a) is type(b) and a == b


def _check(msg: Any) -> None:
    cls = type(msg)
    fast, generic = msg.serialize(), msg.generic_serialize()
    assert fast == generic, cls.__ros_type__
    back, generic_back = cls.deserialize(fast), cls.generic_deserialize(generic)
    assert _same(back, generic_back), cls.__ros_type__


def test_the_codec_covers_the_types_the_nodes_use() -> None:
    types = {t.__ros_type__ for t in _message_types()}
    assert len(types) > 100
    for name in ('geometry_msgs/msg/PoseStamped', 'geometry_msgs/msg/AccelStamped', 'sensor_msgs/msg/Imu',
                 'sensor_msgs/msg/JointState', 'tf2_msgs/msg/TFMessage', 'visualization_msgs/msg/MarkerArray',
                 'diagnostic_msgs/msg/DiagnosticArray', 'rmw_dds_common/msg/ParticipantEntitiesInfo'):
        assert name in types
        assert td.msg_type(name).serialize is not IdlStruct.serialize


@pytest.mark.parametrize('seed', range(4))
def test_every_message_type_encodes_and_decodes_as_cyclonedds_does(seed: int) -> None:
    rng = random.Random(seed)
    for cls in _message_types():
        _check(cls() if seed == 0 else _message(rng, cls))


def test_service_types_with_their_request_header_encode_as_cyclonedds_does() -> None:
    rng = random.Random(7)
    for srv in td.SRV_DEFINITIONS:
        for cls in td.service_types(srv):
            msg = cls(client_guid=2 ** 64 - 1, sequence_number=-(2 ** 63))
            _check(msg)
            req_fields = td.get_types_from_msg(
                td.SRV_DEFINITIONS[srv][0 if cls.__name__.endswith('Request') else 1],
                'x/msg/Y')['x/msg/Y'][1]
            for fname, node in req_fields:
                setattr(msg, fname, _value(rng, node))
            _check(msg)


def test_a_field_of_the_wrong_size_or_type_is_refused_not_written() -> None:
    Gid = td.msg_type('rmw_dds_common/msg/Gid')
    with pytest.raises(ValueError):
        Gid(data=[0] * 15).serialize()
    with pytest.raises(struct.error):
        td.msg_type('std_msgs/msg/Float64')(data='x').serialize()
    with pytest.raises(struct.error):
        td.msg_type('geometry_msgs/msg/Vector3')(x=None).serialize()


def test_other_encodings_go_to_the_generic_machines() -> None:
    Pose = td.msg_type('geometry_msgs/msg/PoseStamped')
    msg = Pose()
    msg.header.frame_id = 'world'
    msg.pose.position.x = 1.5
    v2 = msg.serialize(use_version_2=True)
    assert v2 == msg.generic_serialize(use_version_2=True) and v2[:2] != b'\x00\x01'
    assert _same(Pose.deserialize(v2), msg)


def test_a_sample_that_does_not_decode_is_a_malformed_sample_not_an_exception() -> None:
    """cyclonedds takes a batch, then decodes it: an exception would lose the batch and stop the spin."""
    P = td.msg_type('geometry_msgs/msg/PoseStamped')
    good = P().serialize()
    for data in (good[:len(good) // 2], good[:6], b'\x00\x01\x00\x00' + b'\xff' * 3):
        m = P.deserialize(data)
        assert isinstance(m, td.MalformedSample), data
        assert m.type_name in str(m) and str(len(data)) in str(m)
    assert not isinstance(P.deserialize(good), td.MalformedSample)


def test_the_spin_drops_and_counts_malformed_samples_and_hands_on_the_rest() -> None:
    """_drain decodes each taken sample itself: one that does not decode is counted and logged (the
    first), a dispose / unregister (no data) is skipped, the rest reach the callback with their
    sample info, and a full batch is followed by another take (tests/test_ros_dds_transport.py has
    the same on the wire)."""
    P = td.msg_type('geometry_msgs/msg/PoseStamped')
    got: list[Any] = []
    good = P()
    good.header.frame_id = 'support'
    data = good.serialize()

    class Info:
        def __init__(self, valid: bool) -> None:
            self.valid_data = valid

    batches = [[(data[:6], Info(True)), (data, Info(True))] * (td._TAKE_BATCH // 2),
               [(b'', Info(False)), (data[:-3], Info(True)), (data, Info(True))]]
    taken: list[int] = []

    class Reader:
        topic = type('Topic', (), {'data_type': P})()

    sub = td._Subscription(Reader(), None, got.append, 'mass/pose')  # type: ignore[arg-type]
    sub.take_raw = lambda n: (taken.append(n), batches.pop(0))[1]  # type: ignore[method-assign]
    warnings: list[str] = []

    class Node:
        _logger = type('L', (), {'warning': staticmethod(warnings.append)})()
    td.DdsNode._drain(Node(), sub)  # type: ignore[arg-type]
    assert taken == [td._TAKE_BATCH, td._TAKE_BATCH] and not batches
    assert len(got) == td._TAKE_BATCH // 2 + 1 and sub.malformed == td._TAKE_BATCH // 2 + 1
    assert all(m.header.frame_id == 'support' and isinstance(m.sample_info, Info) for m in got)
    assert len(warnings) == 1 and 'mass/pose' in warnings[0] and 'PoseStamped' in warnings[0]


_FLAT = ('geometry_msgs/msg/PoseStamped', 'geometry_msgs/msg/TwistStamped', 'geometry_msgs/msg/WrenchStamped',
         'geometry_msgs/msg/TransformStamped', 'geometry_msgs/msg/AccelStamped', 'geometry_msgs/msg/PointStamped',
         'sensor_msgs/msg/Imu', 'std_msgs/msg/Float64', 'rosgraph_msgs/msg/Clock', 'std_msgs/msg/String')


def test_the_one_pack_serializer_writes_what_the_appending_one_does() -> None:
    """A type whose layout depends only on its strings' lengths (no sequence) is written with one pack of a
    layout kept per tuple of those lengths: the appending serializer's bytes for every string length 0 .. 40
    (every alignment residue after it, unicode too) and random values; a type with a sequence appends."""
    rng = random.Random(5)
    for name in _FLAT:
        cls = td.msg_type(name)
        flat = td._flat_serializer(cls)
        assert flat is not None and td._top_serializer(cls) is flat
        for n in range(41):
            msg = _message(rng, cls)
            for f in ('header', 'child_frame_id', 'data'):
                if f == 'header' and hasattr(msg, 'header'):
                    msg.header.frame_id = ('é' if n % 3 == 0 else 'f') * n
                elif f == 'child_frame_id' and hasattr(msg, f):
                    msg.child_frame_id = 'c' * (40 - n)
                elif f == 'data' and isinstance(getattr(msg, f, None), str):
                    msg.data = '日' * n
            assert flat(msg) == td._appending_serializer(cls)(msg) == msg.generic_serialize(), (name, n)
    for name in ('sensor_msgs/msg/JointState', 'tf2_msgs/msg/TFMessage', 'diagnostic_msgs/msg/DiagnosticArray'):
        assert td._flat_serializer(td.msg_type(name)) is None


def test_the_one_pack_serializer_refuses_what_the_appending_one_does() -> None:
    cls = td.msg_type('geometry_msgs/msg/PoseStamped')
    flat, appending = td._flat_serializer(cls), td._appending_serializer(cls)
    assert flat is not None
    for bad in ('x', None):
        msg = cls()
        msg.pose.position.x = bad
        for ser in (flat, appending):
            with pytest.raises(struct.error):
                ser(msg)
    msg = cls()
    msg.header.frame_id = 5
    for ser in (flat, appending):
        with pytest.raises(AttributeError):
            ser(msg)


def test_the_one_pack_serializer_keeps_a_bounded_number_of_layouts() -> None:
    cls = td.msg_type('geometry_msgs/msg/TransformStamped')
    flat = td._flat_serializer(cls)
    assert flat is not None
    msg = cls()
    for n in range(td._FLAT_LAYOUTS + 50):
        msg.header.frame_id, msg.child_frame_id = 'a' * (n % 300), 'b' * (n // 300)
        assert flat(msg) == msg.generic_serialize()
    assert len(flat.__globals__['_layouts']) == td._FLAT_LAYOUTS


def test_the_fixed_string_writer_writes_what_publish_writes_and_declines_what_it_cannot() -> None:
    """_fixed_string_writer: the numbers of a flat type in wire order, its strings fixed, one pack padded to 4
    bytes -- publish's bytes for every flat type of the contract with random values and every frame length
    0 .. 12; the same struct refusals; a sink's negative answer raised; None for a type with a sequence or a
    byte array, a string not given, a path that is not a string field, a string beyond its bound."""
    rng = random.Random(11)
    for name in _FLAT:
        cls = td.msg_type(name)
        items: list[tuple[str, Any, str]] = []
        assert td._flat_items(('struct', cls), 'm', items)
        for n in range(13):
            msg = _message(rng, cls)
            strings = {}
            for kind, _, expr in items:
                if kind == 'string':
                    path = expr[2:]
                    obj = msg
                    for part in path.split('.')[:-1]:
                        obj = getattr(obj, part)
                    setattr(obj, path.split('.')[-1], ('é' if n % 2 else 'f') * n)
                    strings[path] = getattr(obj, path.split('.')[-1])
            numbers = []
            for kind, _, expr in items:
                if kind != 'string':
                    v = eval(expr, {'m': msg})  # noqa: S307 - a field path of the type above
                    numbers += list(v) if kind == 'array' else [v]
            got: list[bytes] = []
            write = td._fixed_string_writer(cls, strings, lambda b, got=got: got.append(b) or 0)
            assert write is not None, name
            write(*numbers)
            want = msg.serialize()
            assert got == [want + bytes(-len(want) % 4)], (name, n)
    pose = td.msg_type('geometry_msgs/msg/PoseStamped')
    write = td._fixed_string_writer(pose, {'header.frame_id': 'support'}, lambda b: 0)
    assert write is not None
    with pytest.raises(struct.error):
        write(2**31, 0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)  # sec beyond int32, as publish refuses it
    with pytest.raises(struct.error):
        write(0, 0, 'x', 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
    failing = td._fixed_string_writer(pose, {'header.frame_id': 'support'}, lambda b: -3, 'in the writer')
    assert failing is not None
    with pytest.raises(td.DDSException):
        failing(0, 0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
    sink = lambda b: 0  # noqa: E731
    assert td._fixed_string_writer(td.msg_type('sensor_msgs/msg/JointState'), {'header.frame_id': 'a'}, sink) is None
    assert td._fixed_string_writer(pose, {}, sink) is None  # the frame not given
    assert td._fixed_string_writer(pose, {'header.frame_id': 'a', 'pose.position.x': 'b'}, sink) is None
    assert td._fixed_string_writer(pose, {'header.frame_id': 'a', 'nowhere': 'b'}, sink) is None
    assert td._fixed_string_writer(td.msg_type('unique_identifier_msgs/msg/UUID'), {}, sink) is None  # uint8[16]
    field_type = td.msg_type('type_description_interfaces/msg/FieldType')  # string<=255 nested_type_name
    assert td._fixed_string_writer(field_type, {'nested_type_name': 'x' * 255}, sink) is not None
    assert td._fixed_string_writer(field_type, {'nested_type_name': 'x' * 256}, sink) is None
