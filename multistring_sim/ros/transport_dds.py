"""The node API on Cyclone DDS (PyPI ``cyclonedds``), wire-compatible with ROS 2 Jazzy.

What makes a ROS 2 peer (rmw_cyclonedds_cpp or rmw_fastrtps) see these entities as ROS ones
(see ``shared/reference/ros2_interop_facts.md``):

* topic ``/a/b`` is DDS topic ``rt/a/b``; type ``pkg/msg/T`` is DDS type ``pkg::msg::dds_::T_``;
* the types are generated at run time from rosbags' Jazzy type store (its field definitions),
  as final structs, so the payload is plain CDR (XCDR1) like rmw's;
* QoS: the node API's profiles (default KEEP_LAST 10 RELIABLE VOLATILE, sensor data, /clock);
* USER_DATA ``enclave=/;`` on the participant and ``typehash=RIHS01_<hex>;`` on every reader
  and writer (the RIHS01 hash of the type, from rosbags);
* the node is announced on ``ros_discovery_info`` (``rmw_dds_common/msg/ParticipantEntitiesInfo``,
  RELIABLE TRANSIENT_LOCAL KEEP_LAST 1; GIDs are the 16-byte DDS GUIDs), so ``ros2 node list``
  lists it;
* ``ROS_DOMAIN_ID`` selects the domain (Cyclone itself does not read it).

``MULTISTRING_SIM_DDS_LOOPBACK=1`` (the tests set it) keeps all traffic on 127.0.0.1.
"""

from __future__ import annotations

import ctypes
import dataclasses
import functools
import math
import os
import struct
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from cyclonedds._clayer import ddspy_take, ddspy_write
from cyclonedds.core import (
    DDSException,
    GuardCondition,
    InstanceState,
    Policy,
    Qos,
    ReadCondition,
    SampleState,
    ViewState,
    WaitSet,
)
from cyclonedds.domain import Domain, DomainParticipant
from cyclonedds.idl import make_idl_struct
from cyclonedds.idl import types as T  # noqa: N812
from cyclonedds.internal import InvalidSample, dds_c_t
from cyclonedds.pub import DataWriter, Publisher
from cyclonedds.sub import DataReader, Subscriber
from cyclonedds.topic import Topic
from cyclonedds.util import duration
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

try:
    from rosbags.interfaces import Nodetype
except ImportError:  # older rosbags
    from rosbags.typesys.base import Nodetype  # type: ignore[attr-defined,no-redef,unused-ignore]

from ..errors import ConfigError
from .node_api import (
    CLOCK_QOS,
    DEFAULT_QOS,
    LATCHED_QOS,
    PARAMETER_TYPES,
    USE_SIM_TIME,
    Logger,
    Node,
    ParameterSpec,
    QoS,
    Timer,
    Timers,
    as_qos,
    descriptor_fields,
    same_value,
    stamp_ns,
)

LOOPBACK_ENV = 'MULTISTRING_SIM_DDS_LOOPBACK'
DISCOVERY_TOPIC = 'ros_discovery_info'

#: Cyclone configuration keeping discovery and data on the loopback interface (no multicast:
#: unicast discovery to the local participant indices).
LOOPBACK_CONFIG = (
    '<CycloneDDS><Domain id="any"><General>'
    '<Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces>'
    '<AllowMulticast>false</AllowMulticast></General>'
    '<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>'
    '<Peers><Peer address="127.0.0.1"/></Peers></Discovery>'
    '</Domain></CycloneDDS>'
)
#: The same with reliable writers heartbeating every 5 ms (1 ms at the soonest) instead of Cyclone's
#: 100 ms while data is unacknowledged: a writer that waits for acknowledgements (``wait_for_acks``, the
#: test harness's lock step before each ``/clock``) has them in ~1 ms instead of up to ~200 ms (a reader
#: acknowledges on a heartbeat).  For the harness's own participant; the nodes keep the default.
FAST_ACKS_CONFIG = LOOPBACK_CONFIG.replace(
    '</Domain>', '<Internal><HeartbeatInterval min="1ms" minsched="1ms" max="20ms">5ms</HeartbeatInterval>'
    '</Internal></Domain>')


@functools.cache
def typestore() -> Any:
    return get_typestore(Stores.ROS2_JAZZY)


_BASE = {
    'bool': (bool, False), 'byte': (T.byte, 0), 'char': (T.uint8, 0),
    'int8': (T.int8, 0), 'uint8': (T.uint8, 0), 'int16': (T.int16, 0), 'uint16': (T.uint16, 0),
    'int32': (T.int32, 0), 'uint32': (T.uint32, 0), 'int64': (T.int64, 0), 'uint64': (T.uint64, 0),
    'float32': (T.float32, 0.0), 'float64': (T.float64, 0.0),
}


def _field_type(node: tuple[Any, Any]) -> tuple[Any, Callable[[], Any]]:
    """A cyclonedds annotation and a default factory for one rosbags field definition."""
    kind, desc = node
    if kind == Nodetype.BASE:
        name, bound = desc
        if name == 'string':
            return (T.bounded_str[bound] if bound else str), str  # type: ignore[misc]
        if name not in _BASE:
            raise ConfigError('message field type', name, 'a type the DDS transport supports')
        ann, zero = _BASE[name]
        return ann, (lambda z=zero: z)
    if kind == Nodetype.NAME:
        cls = msg_type(desc)
        return cls, cls
    if kind == Nodetype.ARRAY:
        (sub, n) = desc
        ann, factory = _field_type(sub)
        return T.array[ann, n], (lambda f=factory, n=n: [f() for _ in range(n)])  # type: ignore[misc]
    if kind == Nodetype.SEQUENCE:
        (sub, bound) = desc
        ann, _ = _field_type(sub)
        return (T.sequence[ann, bound] if bound else T.sequence[ann]), list  # type: ignore[misc]
    raise ConfigError('message field kind', kind, 'BASE, NAME, ARRAY or SEQUENCE')


#: Default values from .msg files that rclpy applies and rosbags' store does not carry (its field
#: definitions have no defaults).  Of the types the nodes use only Quaternion has one (w = 1).
MSG_DEFAULTS: dict[tuple[str, str], Any] = {('geometry_msgs/msg/Quaternion', 'w'): 1.0}


@functools.cache
def msg_type(type_name: str) -> Any:
    """The cyclonedds class of a ROS 2 message type (``'geometry_msgs/msg/PoseStamped'``).

    Built once from rosbags' Jazzy field definitions; keyword construction with defaults like
    rclpy's classes; the type's constants are class attributes (``DiagnosticStatus.WARN``).
    """
    store = typestore()
    if type_name not in store.fielddefs:
        raise ConfigError('message type', type_name, 'a type in the ROS 2 Jazzy type store')
    consts, fields = store.fielddefs[type_name]
    pkg, sub, short = type_name.split('/')
    return _make_struct(type_name, f'{pkg}::{sub}::dds_::{short}_', consts, fields)


def _make_struct(type_name: str, dds_type_name: str, consts: Any, fields: Any,
                 leading: tuple[tuple[str, Any], ...] = ()) -> Any:
    """A final (XCDR1) cyclonedds struct: ``leading`` (name, annotation) members, then ``fields``."""
    annotations: dict[str, Any] = {}
    defaults: dict[str, Callable[[], Any]] = {}
    for fname, ann in leading:
        annotations[fname], defaults[fname] = ann, int
    for fname, node in fields:
        annotations[fname], defaults[fname] = _field_type(node)
        if (type_name, fname) in MSG_DEFAULTS:
            defaults[fname] = functools.partial(_constant, MSG_DEFAULTS[type_name, fname])
    if not annotations:  # IDL structs cannot be empty; rosidl adds this member
        annotations['structure_needs_at_least_one_member'] = T.uint8
        defaults['structure_needs_at_least_one_member'] = int
    cls = make_idl_struct(type_name.rsplit('/', 1)[1], dds_type_name, annotations, dataclassify=False)
    for fname, factory in defaults.items():
        setattr(cls, fname, dataclasses.field(default_factory=factory))
    cls = dataclasses.dataclass(cls)
    for cname, _ctype, cvalue in consts:
        setattr(cls, cname, cvalue)
    cls.__ros_type__ = type_name  # type: ignore[attr-defined]
    if sys.byteorder == 'little':  # cyclonedds writes native endianness; the compiled codec is little endian
        _install_codec(cls, fields, leading)
    return cls


# -- a compiled XCDR1 codec (the generic one of cyclonedds-python costs ~60 us a PoseStamped) ----------
#: (struct code, size) of the primitive field types (as cyclonedds packs the annotations of _BASE).
_PRIMITIVES = {'bool': ('?', 1), 'byte': ('B', 1), 'char': ('B', 1), 'int8': ('b', 1), 'uint8': ('B', 1),
               'int16': ('h', 2), 'uint16': ('H', 2), 'int32': ('i', 4), 'uint32': ('I', 4), 'int64': ('q', 8),
               'uint64': ('Q', 8), 'float32': ('f', 4), 'float64': ('d', 8)}
_PAD = tuple(bytes(n) for n in range(8))
#: CDR little endian, XCDR1 (what cyclonedds writes on a little-endian host for a final struct).
_CDR_LE_HEADER = b'\x00\x01\x00\x00'


class _Codegen:
    """Python source of a serializer or a deserializer of one struct type, byte for byte what
    cyclonedds-python's generic machines write and read (XCDR1, little endian): every primitive
    aligned to its size (at most 8) from the end of the 4-byte encapsulation header, strings as
    uint32 length + 1, the bytes and a NUL, sequences as a uint32 count then the elements, arrays of
    uint8 / byte / char as bytes.  Runs of fields whose alignment is known here become one
    ``struct.Struct``; alignment that depends on an earlier string or sequence is computed at run time."""

    def __init__(self, consts: dict[str, Any]) -> None:
        self.lines: list[str] = []
        self.consts = consts
        self.fmt = ''
        self.vals: list[str] = []  # serializer: value expressions; deserializer: target names
        self.base, self.r = 8, 0   # (position - 4) % base == r
        self.n = 0
        self.indent = '    '

    def var(self, prefix: str) -> str:
        self.n += 1
        return f'{prefix}{self.n}'

    def const(self, value: Any, prefix: str = '_k') -> str:
        name = f'{prefix}{len(self.consts)}'
        self.consts[name] = value
        return name

    def emit(self, line: str) -> None:
        self.lines.append(self.indent + line)

    def unknown(self, base: int = 1) -> None:
        self.base, self.r = base, 0

    def advance(self, size: int) -> None:
        self.r = (self.r + size) % self.base

    def align(self, k: int, write: bool) -> None:
        k = min(k, 8)
        if k == 1:
            return
        if k <= self.base:
            pad = (-self.r) % k
            if pad:
                self.fmt += f'{pad}x'
                self.r = (self.r + pad) % self.base
            return
        self.flush(write)
        self.emit(f'b += _PAD[(4 - len(b)) % {k}]' if write else f'pos += (4 - pos) % {k}')
        self.unknown(k)

    def flush(self, write: bool) -> None:
        if not self.fmt:
            return
        s = self.const(struct.Struct('<' + self.fmt), '_s')
        if write:
            self.emit(f'b += {s}.pack({", ".join(self.vals)})')
        elif self.vals:
            self.emit(f'{", ".join(self.vals)}, = {s}.unpack_from(data, pos)')
            self.emit(f'pos += {s}.size')
        else:
            self.emit(f'pos += {s}.size')
        self.fmt, self.vals = '', []


def _codec_type(node: tuple[Any, Any]) -> tuple[str, Any]:
    """('prim', (code, size)), ('bytes', n), ('string', bound), ('struct', cls), ('array', (sub, n)),
    ('sequence', (sub, bound)) of a rosbags field definition."""
    kind, desc = node
    if kind == Nodetype.BASE:
        name, bound = desc
        if name == 'string':
            return 'string', bound
        return 'prim', _PRIMITIVES[name]
    if kind == Nodetype.NAME:
        return 'struct', msg_type(desc)
    if kind == Nodetype.ARRAY:
        sub, n = desc
        t = _codec_type(sub)
        if t[0] == 'prim' and t[1][0] == 'B' and sub[1][0] in ('uint8', 'byte', 'char'):
            return 'bytes', n
        return 'array', (t, n)
    if kind == Nodetype.SEQUENCE:
        sub, bound = desc
        return 'sequence', (_codec_type(sub), bound)
    raise ConfigError('message field kind', kind, 'BASE, NAME, ARRAY or SEQUENCE')


def _struct_fields(cls: Any) -> list[tuple[str, tuple[str, Any]]]:
    return cls.__codec_fields__  # type: ignore[no-any-return]


def _gen_write(g: _Codegen, t: tuple[str, Any], expr: str) -> None:
    kind, d = t
    if kind == 'prim':
        code, size = d
        g.align(size, True)
        g.fmt += code
        g.vals.append(expr)
        g.advance(size)
    elif kind == 'bytes':
        v = g.var('_b')
        g.emit(f'{v} = bytes({expr})')
        g.emit(f'if len({v}) != {d}: raise ValueError("Incorrectly sized array.")')
        g.fmt += f'{d}s'
        g.vals.append(v)
        g.advance(d)
    elif kind == 'string':
        v = g.var('_e')
        if d:
            g.emit(f'if len({expr}) > {d}: raise ValueError("String longer than bound.")')
        g.emit(f'{v} = {expr}.encode("utf-8")')
        g.align(4, True)
        g.fmt += 'I'
        g.vals.append(f'len({v}) + 1')
        g.flush(True)
        g.emit(f'b += {v}')
        g.emit("b += b'\\x00'")
        g.unknown()
    elif kind == 'struct':
        for fname, ft in _struct_fields(d):
            _gen_write(g, ft, f'{expr}.{fname}')
    elif kind == 'array':
        sub, n = d
        if sub[0] == 'prim':
            code, size = sub[1]
            g.align(size, True)
            g.fmt += f'{n}{code}'
            g.vals.append(f'*{expr}')
            g.advance(n * size)
            return
        v = g.var('_a')
        g.emit(f'{v} = {expr}')
        g.emit(f'if len({v}) != {n}: raise ValueError("Incorrectly sized array.")')
        _gen_write_loop(g, sub, v)
    elif kind == 'sequence':
        sub, bound = d
        v = g.var('_q')
        g.emit(f'{v} = {expr}')
        if bound:
            g.emit(f'if len({v}) > {bound}: raise ValueError("Sequence longer than bound.")')
        g.align(4, True)
        g.fmt += 'I'
        g.vals.append(f'len({v})')
        g.advance(4)
        if sub[0] == 'prim':
            code, size = sub[1]
            g.flush(True)
            g.emit(f'if {v}:')
            if size > 4:
                g.emit(f'    b += _PAD[(4 - len(b)) % {size}]')
            g.emit(f"    b += _pack('<%d{code}' % len({v}), *{v})")
            g.unknown(min(size, 4))
        else:
            _gen_write_loop(g, sub, v)


def _gen_write_loop(g: _Codegen, sub: tuple[str, Any], v: str) -> None:
    g.flush(True)
    x = g.var('_x')
    g.emit(f'for {x} in {v}:')
    outer = g.indent
    g.indent += '    '
    g.unknown()
    if sub[0] == 'struct':
        g.emit(f'{g.const(_serializer(sub[1]), "_f")}(b, {x})')
    else:
        _gen_write(g, sub, x)
        g.flush(True)
    g.indent = outer
    g.unknown()


def _gen_read(g: _Codegen, t: tuple[str, Any], post: list[str]) -> str:
    """Read one field; returns the name that holds its value (lines in ``post`` build structs)."""
    kind, d = t
    if kind == 'prim':
        code, size = d
        g.align(size, False)
        v = g.var('_t')
        g.fmt += code
        g.vals.append(v)
        g.advance(size)
        return v
    if kind == 'bytes':
        v = g.var('_t')
        g.fmt += f'{d}s'
        g.vals.append(v)
        g.advance(d)
        return v
    if kind == 'string':
        g.align(4, False)
        n = g.var('_n')
        g.fmt += 'I'
        g.vals.append(n)
        g.flush(False)
        v = g.var('_t')
        g.emit(f'{v} = data[pos:pos + {n} - 1].decode("utf-8")')
        g.emit(f'pos += {n}')
        g.unknown()
        return v
    if kind == 'struct':
        # the instance made without the dataclass's __init__ (half its cost: a message's structs are
        # most of its decoding) and given its fields in their order, as __init__ would
        items = [f'{fname!r}: {_gen_read(g, ft, post)}' for fname, ft in _struct_fields(d)]
        v = g.var('_o')
        post.append(f'{v} = _new({g.const(d, "_c")})')
        post.append(f'{v}.__dict__ = {{{", ".join(items)}}}')
        return v
    if kind == 'array':
        sub, n = d
        if sub[0] == 'prim':
            code, size = sub[1]
            g.align(size, False)
            g.flush(False)
            s = g.const(struct.Struct(f'<{n}{code}'), '_s')
            v = g.var('_t')
            g.emit(f'{v} = list({s}.unpack_from(data, pos))')
            g.emit(f'pos += {s}.size')
            g.advance(n * size)
            return v
        return _gen_read_loop(g, sub, str(n))
    if kind == 'sequence':
        sub, _bound = d
        g.align(4, False)
        n = g.var('_n')
        g.fmt += 'I'
        g.vals.append(n)
        g.flush(False)
        g.advance(4)
        if sub[0] == 'prim':
            code, size = sub[1]
            v = g.var('_t')
            g.emit(f'if {n}:')
            if size > 4:
                g.emit(f'    pos += (4 - pos) % {size}')
            g.emit(f"    {v} = list(_unpack_from('<%d{code}' % {n}, data, pos))")
            g.emit(f'    pos += {n} * {size}')
            g.emit('else:')
            g.emit(f'    {v} = []')
            g.unknown(min(size, 4))
            return v
        return _gen_read_loop(g, sub, n)
    raise ConfigError('message field kind', kind, 'a kind the codec knows')


def _gen_read_loop(g: _Codegen, sub: tuple[str, Any], count: str) -> str:
    g.flush(False)
    v = g.var('_l')
    g.emit(f'{v} = []')
    g.emit(f'for _ in range({count}):')
    outer = g.indent
    g.indent += '    '
    g.unknown()
    if sub[0] == 'struct':
        x = g.var('_x')
        g.emit(f'{x}, pos = {g.const(_deserializer(sub[1]), "_f")}(data, pos)')
    else:
        post: list[str] = []
        x = _gen_read(g, sub, post)
        g.flush(False)
        for line in post:
            g.emit(line)
    g.emit(f'{v}.append({x})')
    g.indent = outer
    g.unknown()
    return v


def _compile(name: str, args: str, body: list[str], ret: str, consts: dict[str, Any]) -> Any:
    src = f'def {name}({args}):\n' + '\n'.join(body) + f'\n    return {ret}\n'
    scope = {'_PAD': _PAD, '_pack': struct.pack, '_unpack_from': struct.unpack_from, '_new': object.__new__, **consts}
    exec(compile(src, f'<cdr {name}>', 'exec'), scope)  # noqa: S102 - source generated above from a type definition
    return scope[name]


@functools.cache
def _serializer(cls: Any) -> Callable[[bytearray, Any], None]:
    """``f(b, msg)``: append the XCDR1 body of ``msg`` (alignment taken from ``len(b) - 4``)."""
    g = _Codegen({})
    g.unknown()
    _gen_write(g, ('struct', cls), 'm')
    g.flush(True)
    return _compile('ser', 'b, m', g.lines or ['    pass'], 'None', g.consts)  # type: ignore[no-any-return]


def _flat_items(t: tuple[str, Any], expr: str, out: list[tuple[str, Any, str]]) -> bool:
    """The fields of ``t`` in wire order as (kind, desc, expression) into ``out``; False when a sequence or an
    array of strings or structs makes the layout depend on more than the strings' lengths."""
    kind, d = t
    if kind in ('prim', 'bytes', 'string') or (kind == 'array' and d[0][0] == 'prim'):
        out.append((kind, d, expr))
        return True
    if kind == 'struct':
        return all(_flat_items(ft, f'{expr}.{fname}', out) for fname, ft in _struct_fields(d))
    return False


#: Most layouts a flat serializer keeps (one per tuple of its strings' encoded lengths).
_FLAT_LAYOUTS = 256


def _flat_layout(items: list[tuple[str, Any, str]], lengths: tuple[int, ...]) -> struct.Struct:
    """The whole message as one ``struct.Struct`` (the encapsulation header, then the body: every primitive
    aligned to its size, at most 8, from the body's start; a string as uint32 length + 1, its bytes and a NUL)
    for the strings' encoded ``lengths`` -- byte for byte what :func:`_gen_write` writes."""
    fmt, pos, k = ['<4s'], 0, iter(lengths)
    for kind, d, _ in items:
        if kind == 'bytes':
            fmt.append(f'{d}s')
            pos += d
            continue
        if kind == 'string':
            code, size, count = 'I', 4, 1
        elif kind == 'prim':
            (code, size), count = d, 1
        else:  # an array of primitives
            (_, (code, size)), count = d
        pad = (-pos) % min(size, 8) if size > 1 else 0
        fmt.append(f'{pad}x{count}{code}' if pad else f'{count}{code}')
        pos += pad + count * size
        if kind == 'string':
            n = next(k) + 1
            fmt.append(f'{n}s')  # the bytes and the NUL ('s' pads with NUL)
            pos += n
    return struct.Struct(''.join(fmt))


@functools.cache
def _flat_serializer(cls: Any) -> Callable[[Any], bytes] | None:
    """``serialize(m)`` of a type whose layout depends only on its strings' lengths (no sequence): one
    ``pack`` of a layout kept per tuple of those lengths, instead of appending each run to a bytearray
    (~2x faster; the same bytes, the same refusals); None for any other type."""
    items: list[tuple[str, Any, str]] = []
    if not _flat_items(('struct', cls), 'm', items):
        return None
    lines, vals, strings, consts = [], ['_H'], [], {'_H': _CDR_LE_HEADER, '_struct': struct}
    for i, (kind, d, expr) in enumerate(items):
        if kind == 'prim':
            vals.append(expr)
        elif kind == 'array':
            vals.append(f'*{expr}')
        elif kind == 'bytes':
            lines.append(f'    _b{i} = bytes({expr})')
            lines.append(f'    if len(_b{i}) != {d}: raise ValueError("Incorrectly sized array.")')
            vals.append(f'_b{i}')
        else:
            if d:
                lines.append(f'    if len({expr}) > {d}: raise ValueError("String longer than bound.")')
            lines.append(f'    _e{i} = {expr}.encode("utf-8")')
            vals += [f'len(_e{i}) + 1', f'_e{i}']
            strings.append(f'len(_e{i})')
    if not strings:
        consts['_s'] = _flat_layout(items, ())
        lines.append(f'    return _s.pack({", ".join(vals)})')
        return _compile('serialize', 'm', lines, 'None', consts)  # type: ignore[no-any-return]
    layouts: dict[tuple[int, ...], struct.Struct] = {}

    def layout(key: tuple[int, ...]) -> struct.Struct:
        s = _flat_layout(items, key)
        if len(layouts) < _FLAT_LAYOUTS:
            layouts[key] = s
        return s
    consts.update(_layouts=layouts, _layout=layout)
    lines.append(f'    _k = ({", ".join(strings)},)')
    lines.append('    _s = _layouts.get(_k)')
    lines.append('    if _s is None:')
    lines.append('        _s = _layout(_k)')
    lines.append(f'    return _s.pack({", ".join(vals)})')
    return _compile('serialize', 'm', lines, 'None', consts)  # type: ignore[no-any-return]


def _fixed_string_writer(cls: Any, strings: Mapping[str, str], sink: Callable[[bytes], int],
                         failure: str = 'Occurred while writing sample') -> Callable[..., None] | None:
    """``write(*numbers)``: ``sink`` of the bytes :meth:`DdsPublisher.publish` writes for a ``cls`` whose
    string fields are ``strings`` (each by its dotted path, ``'header.frame_id'``) and whose other fields
    are ``numbers`` in wire order (each primitive, each item of an array) -- one pack of a layout made
    here, the strings' bytes in it, the payload padded to 4 bytes as ``publish`` pads it; a negative answer
    of ``sink`` raises as ``publish``'s write does (``DDSException(ret, failure)``).  None for a type that is
    not flat (a sequence, a byte array), a string not given (or given for a field that is not a string), or
    one beyond its bound."""
    items: list[tuple[str, Any, str]] = []
    if not _flat_items(('struct', cls), 'm', items) or any(kind == 'bytes' for kind, _, _ in items):
        return None
    paths = {expr[2:]: kind for kind, _, expr in items}
    if any(paths.get(path) != 'string' for path in strings):
        return None
    args: list[str] = []
    vals, lengths, consts = ['_H'], [], {'_H': _CDR_LE_HEADER, '_sink': sink}
    for i, (kind, d, expr) in enumerate(items):
        name = expr[2:].replace('.', '_')
        if kind == 'prim':
            args.append(name)
            vals.append(name)
        elif kind == 'array':
            names = [f'{name}_{j}' for j in range(d[1])]
            args += names
            vals += names
        else:  # a string: fixed
            text = strings.get(expr[2:])
            if text is None:
                return None
            encoded = text.encode('utf-8')
            if d and len(text) > d:
                return None
            consts[f'_e{i}'] = encoded
            vals += [str(len(encoded) + 1), f'_e{i}']
            lengths.append(len(encoded))
    layout = _flat_layout(items, tuple(lengths))
    consts['_s'] = struct.Struct(layout.format + f'{-layout.size % 4}x')
    lines = [f'    ret = _sink(_s.pack({", ".join(vals)}))',
             '    if ret < 0:',
             '        raise _DDSException(ret, _failure)']
    consts.update(_DDSException=DDSException, _failure=failure)
    return _compile('write', ', '.join(args), lines, 'None', consts)  # type: ignore[no-any-return]


@functools.cache
def _top_serializer(cls: Any) -> Callable[[Any], bytes]:
    """``serialize(m)``: the encapsulation header and the XCDR1 body -- :func:`_flat_serializer`'s one pack
    where the type allows it, else :func:`_appending_serializer`."""
    return _flat_serializer(cls) or _appending_serializer(cls)


@functools.cache
def _appending_serializer(cls: Any) -> Callable[[Any], bytes]:
    """``serialize(m)`` appending each run of fields to a bytearray (any type)."""
    g = _Codegen({})
    g.emit(f'b = bytearray({_CDR_LE_HEADER!r})')
    _gen_write(g, ('struct', cls), 'm')
    g.flush(True)
    return _compile('serialize', 'm', g.lines, 'bytes(b)', g.consts)  # type: ignore[no-any-return]


@functools.cache
def _deserializer(cls: Any) -> Callable[[bytes, int], tuple[Any, int]]:
    """``f(data, pos) -> (msg, pos)``: read one ``cls`` at ``pos`` (alignment from ``pos - 4``)."""
    g = _Codegen({})
    g.unknown()
    post: list[str] = []
    v = _gen_read(g, ('struct', cls), post)
    g.flush(False)
    for line in post:
        g.emit(line)
    return _compile('de', 'data, pos', g.lines, f'{v}, pos', g.consts)  # type: ignore[no-any-return]


@functools.cache
def _top_deserializer(cls: Any) -> Callable[[bytes], Any]:
    g = _Codegen({})
    g.emit('pos = 4')
    post: list[str] = []
    v = _gen_read(g, ('struct', cls), post)
    g.flush(False)
    for line in post:
        g.emit(line)
    return _compile('deserialize', 'data', g.lines, v, g.consts)  # type: ignore[no-any-return]


def _install_codec(cls: Any, fields: Any, leading: tuple[tuple[str, Any], ...]) -> None:
    """Give the struct class the compiled codec (XCDR1 little endian, as the transport writes it:
    ``DataRepresentation(use_cdrv0_representation=True)``); any other request (XCDR2, big endian, a
    caller's buffer, data that is not plain little-endian CDR) goes to cyclonedds's generic machines."""
    codec_fields = [(fname, ('prim', _PRIMITIVES[{T.uint64: 'uint64', T.int64: 'int64'}[ann]]))
                    for fname, ann in leading]
    codec_fields += [(fname, _codec_type(node)) for fname, node in fields]
    if not codec_fields:
        codec_fields = [('structure_needs_at_least_one_member', ('prim', _PRIMITIVES['uint8']))]
    cls.__codec_fields__ = codec_fields
    generic_serialize, generic_deserialize = cls.serialize, cls.deserialize

    def serialize(self: Any, buffer: Any = None, endianness: Any = None, use_version_2: bool | None = None) -> bytes:
        if buffer is None and endianness is None and not use_version_2:
            return _top_serializer(cls)(self)
        return generic_serialize(self, buffer=buffer, endianness=endianness,  # type: ignore[no-any-return]
                                 use_version_2=use_version_2)

    def deserialize(data: Any, has_header: bool = True, use_version_2: bool | None = None) -> Any:
        try:
            if has_header and use_version_2 is None and isinstance(data, bytes) and data[:2] == b'\x00\x01':
                return _top_deserializer(cls)(data)
            return generic_deserialize(data, has_header=has_header, use_version_2=use_version_2)
        except (struct.error, ValueError, IndexError, TypeError, UnicodeDecodeError) as exc:
            # a sample that does not decode (truncated, another type under the name): cyclonedds
            # takes a batch first and decodes it after, so raising would lose the whole batch
            return MalformedSample(cls.__name__, len(data) if isinstance(data, (bytes, bytearray)) else -1, exc)

    cls.serialize = serialize
    cls.deserialize = staticmethod(deserialize)
    cls.generic_serialize, cls.generic_deserialize = generic_serialize, generic_deserialize


# -- services (rmw_cyclonedds_cpp's wire format) ------------------------------------------------------
#: The request and response of the services the DDS transport serves, as the .msg text of Jazzy's
#: rcl_interfaces 2.0.2 ``.srv`` files (rosbags' store has no services).
SRV_DEFINITIONS: dict[str, tuple[str, str]] = {
    'rcl_interfaces/srv/ListParameters': ('uint64 DEPTH_RECURSIVE=0\nstring[] prefixes\nuint64 depth\n',
                                          'rcl_interfaces/msg/ListParametersResult result\n'),
    'rcl_interfaces/srv/DescribeParameters': ('string[] names\n',
                                              'rcl_interfaces/msg/ParameterDescriptor[] descriptors\n'),
    'rcl_interfaces/srv/GetParameters': ('string[] names\n', 'rcl_interfaces/msg/ParameterValue[] values\n'),
    'rcl_interfaces/srv/GetParameterTypes': ('string[] names\n', 'uint8[] types\n'),
    'rcl_interfaces/srv/SetParameters': ('rcl_interfaces/msg/Parameter[] parameters\n',
                                         'rcl_interfaces/msg/SetParametersResult[] results\n'),
    'rcl_interfaces/srv/SetParametersAtomically': ('rcl_interfaces/msg/Parameter[] parameters\n',
                                                   'rcl_interfaces/msg/SetParametersResult result\n'),
}
#: Their RIHS01 hashes (``share/rcl_interfaces/srv/*.json`` of Jazzy), advertised as ``typehash=``.
SRV_TYPE_HASHES = {
    'rcl_interfaces/srv/ListParameters': 'RIHS01_3e6062bfbb27bfb8730d4cef2558221f51a11646d78e7bb30a1e83afac3aad9d',
    'rcl_interfaces/srv/DescribeParameters':
        'RIHS01_845b484d71eb0673dae682f2e3ba3c4851a65a3dcfb97bddd82c5b57e91e4cff',
    'rcl_interfaces/srv/GetParameters': 'RIHS01_bf9803d5c74cf989a5de3e0c2e99444599a627c7ff75f97b8c05b01003675cbc',
    'rcl_interfaces/srv/GetParameterTypes':
        'RIHS01_da199c878688b3e530bdfe3ca8f74cb9fa0c303101e980a9e8f260e25e1c80ca',
    'rcl_interfaces/srv/SetParameters': 'RIHS01_56eed9a67e169f9cb6c1f987bc88f868c14a8fc9f743a263bc734c154015d7e0',
    'rcl_interfaces/srv/SetParametersAtomically':
        'RIHS01_0e192ef259c07fc3c07a13191d27002222e65e00ccec653ca05e856f79285fcd',
}
#: rmw_cyclonedds_cpp's ``cdds_request_header_t``, written before the request (and copied into
#: its reply): the client's request writer instance handle and the request's sequence number.
REQUEST_HEADER = (('client_guid', T.uint64), ('sequence_number', T.int64))


@functools.cache
def service_types(srv_type: str) -> tuple[Any, Any]:
    """(request, reply) classes of ``'pkg/srv/Name'`` as rmw_cyclonedds puts them on the wire:
    DDS types ``pkg::srv::dds_::Name_Request_`` / ``Name_Response_``, the request header first."""
    if srv_type not in SRV_DEFINITIONS:
        raise ConfigError('service type', srv_type, 'one of ' + ', '.join(sorted(SRV_DEFINITIONS)))
    pkg, _, name = srv_type.split('/')
    out = []
    for part, text in zip(('Request', 'Response'), SRV_DEFINITIONS[srv_type], strict=True):
        ((consts, fields),) = get_types_from_msg(text, f'{pkg}/msg/{name}_{part}').values()
        out.append(_make_struct(f'{pkg}/srv/{name}_{part}', f'{pkg}::srv::dds_::{name}_{part}_', consts, fields,
                                REQUEST_HEADER))
    return out[0], out[1]


def to_rosbags(msg: Any) -> Any:
    """The same message as a rosbags object (for ``typestore().serialize_cdr``)."""
    name = type(msg).__ros_type__
    rb = typestore().types[name]
    kwargs = {}
    for f in dataclasses.fields(rb):
        if f.name == '__msgtype__':
            continue
        v = getattr(msg, f.name) if hasattr(msg, f.name) else 0
        kwargs[f.name] = _to_rb_value(v)
    import numpy as np
    consts, fields = typestore().fielddefs[name]
    for fname, (kind, desc) in fields:
        if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE) and desc[0][0] == Nodetype.BASE and \
                desc[0][1][0] != 'string':
            base = desc[0][1][0]
            dtype = {'bool': np.bool_, 'byte': np.uint8, 'char': np.uint8}.get(base) or np.dtype(base)
            kwargs[fname] = np.asarray(kwargs[fname], dtype=dtype)
    return rb(**kwargs)


def _to_rb_value(v: Any) -> Any:
    if hasattr(type(v), '__ros_type__'):
        return to_rosbags(v)
    if isinstance(v, list):
        return [_to_rb_value(x) for x in v]
    return v


#: RIHS01 hashes that Jazzy's own type descriptions give and rosbags' computation does not: rosbags
#: hashes ``char`` (``rmw_dds_common/msg/Gid``'s ``char[16]``) with another field type id than rosidl
#: (from ``share/rmw_dds_common/msg/ParticipantEntitiesInfo.json`` of Jazzy's rmw_dds_common 3.1.0).
JAZZY_TYPE_HASHES = {
    'rmw_dds_common/msg/ParticipantEntitiesInfo':
        'RIHS01_91a0593bacdcc50ea9bdcf849a938b128412cc1ea821245c663bcd26f83c295e',
}


def type_hash(type_name: str) -> str:
    """The RIHS01 hash a Jazzy peer advertises for ``type_name``."""
    known = JAZZY_TYPE_HASHES.get(type_name)
    return known if known is not None else str(typestore().hash_rihs01(type_name))


def dds_topic_name(fq_topic: str) -> str:
    return 'rt' + fq_topic


def dds_qos(qos: QoS, type_name: str | None = None, lifespan_s: float | None = None) -> Qos:
    policies = [
        (Policy.Reliability.Reliable(duration(milliseconds=100)) if qos.reliable
         else Policy.Reliability.BestEffort),
        Policy.History.KeepLast(qos.depth),
        Policy.Durability.TransientLocal if qos.transient_local else Policy.Durability.Volatile,
        Policy.DataRepresentation(use_cdrv0_representation=True),
    ]
    if lifespan_s is not None:
        policies.append(Policy.Lifespan(duration(seconds=lifespan_s)))
    if type_name is not None:
        policies.append(Policy.Userdata(data=f'typehash={type_hash(type_name)};'.encode()))
    return Qos(*policies)


def domain_id_from_env() -> int:
    raw = os.environ.get('ROS_DOMAIN_ID', '').strip()
    if not raw:
        return 0
    try:
        d = int(raw)
    except ValueError:
        raise ConfigError('ROS_DOMAIN_ID', raw, 'an integer in [0, 232]') from None
    if not 0 <= d <= 232:
        raise ConfigError('ROS_DOMAIN_ID', raw, 'an integer in [0, 232]')
    return d


def loopback_from_env() -> bool:
    return os.environ.get(LOOPBACK_ENV, '').strip().lower() in ('1', 'true', 'yes', 'on')


_domains: dict[int, Domain] = {}


def participant(domain_id: int, loopback: bool, fast_acks: bool = False) -> DomainParticipant:
    """A ROS-like participant (``enclave=/;``), on loopback only if asked (with :data:`FAST_ACKS_CONFIG`
    when ``fast_acks``: the first participant of a domain in a process sets its configuration)."""
    if loopback and domain_id not in _domains:
        _domains[domain_id] = Domain(domain_id, FAST_ACKS_CONFIG if fast_acks else LOOPBACK_CONFIG)
    return DomainParticipant(domain_id, qos=Qos(Policy.Userdata(data=b'enclave=/;')))


#: rcl's /rosout publisher: KEEP_LAST 1000, RELIABLE, TRANSIENT_LOCAL, lifespan 10 s.
ROSOUT_QOS = QoS(1000, True, True)
ROSOUT_LIFESPAN_S = 10.0
#: rmw_qos_profile_parameters and rmw_qos_profile_parameter_events: KEEP_LAST 1000, RELIABLE, VOLATILE.
PARAMETERS_QOS = QoS(1000, True, False)


class _DdsLogger:
    """rclpy-like console lines, and each line at INFO or above on ``/rosout`` (``rcl_interfaces/msg/Log``)
    as rcl does, once the node's rosout writer exists."""

    def __init__(self, name: str) -> None:
        import logging
        self.name = name
        self._log = logging.getLogger('multistring_sim.' + name)
        self.rosout: DataWriter[Any] | None = None

    def _publish(self, level: int, msg: str) -> None:
        if self.rosout is None:
            return
        Log, Time = msg_type('rcl_interfaces/msg/Log'), msg_type('builtin_interfaces/msg/Time')
        sec, nsec = divmod(time.time_ns(), 1_000_000_000)
        try:
            self.rosout.write(Log(stamp=Time(sec=sec, nanosec=nsec), level=level, name=self.name, msg=msg))
        except Exception as exc:  # noqa: BLE001 - a log line must never stop the node
            self._log.debug(f'/rosout: {exc}')

    def debug(self, msg: str) -> None:
        self._log.debug(msg)

    def info(self, msg: str) -> None:
        self._log.info(msg)
        self._publish(20, msg)

    def warning(self, msg: str) -> None:
        self._log.warning(msg)
        self._publish(30, msg)

    warn = warning

    def error(self, msg: str) -> None:
        self._log.error(msg)
        self._publish(40, msg)


class DdsPublisher:
    """A writer.  ``publish`` of a message of the writer's own class goes straight to the compiled
    serializer and cyclonedds-python's C write (``ddspy_write``), with the padding ``DataWriter.write``
    adds (the payload to a multiple of 4 bytes): the same bytes on the wire, without the generic
    method's checks and dispatch (~1 us warm, a few us cold).  Anything else (another class, a
    big-endian host) goes through ``DataWriter.write``."""

    def __init__(self, writer: DataWriter[Any], topic: str, type_name: str) -> None:
        self._writer = writer
        self.topic = topic
        self.type_name = type_name
        cls: Any = writer.data_type
        self._cls = cls
        self._serialize: Callable[[Any], bytes] | None = (
            _top_serializer(cls) if hasattr(cls, '__codec_fields__') and writer._use_version_2 is False else None)

    def publish(self, msg: Any) -> None:
        ser = self._serialize
        if ser is None or type(msg) is not self._cls:
            self._writer.write(msg)
            return
        data = ser(msg)
        if len(data) & 3:
            data += _PAD[4 - (len(data) & 3)]
        ret = ddspy_write(self._writer._ref, data)
        if ret < 0:
            raise DDSException(ret, f'Occurred while writing sample in {self._writer!r}')

    def fixed_string_writer(self, cls: Any, strings: Mapping[str, str]) -> Callable[..., None] | None:
        """``write(*numbers)``: ``publish`` of a message of class ``cls`` whose string fields are ``strings``
        (by dotted path) and whose other fields are ``numbers`` in wire order, without the message object --
        the same bytes on the wire (one pack, ``ddspy_write``), for a message written every tick (the node's
        pose); None where ``publish`` would not take the compiled path (``cls`` not the writer's class, a
        big-endian host) or the type's layout depends on more than its strings (:func:`_fixed_string_writer`)."""
        if self._serialize is None or cls is not self._cls:
            return None
        return _fixed_string_writer(self._cls, strings, functools.partial(ddspy_write, self._writer._ref),
                                    f'Occurred while writing sample in {self._writer!r}')

    @property
    def gid(self) -> bytes:
        return self._writer.guid.bytes

    def matched_count(self) -> int:
        return matched_count(self._writer)

    def wait_for_acks(self, timeout_s: float) -> bool:
        """Block until every matched reliable reader holds what was written (True), or ``timeout_s``
        passed (False)."""
        try:
            return bool(self._writer.wait_for_acks(max(0, round(timeout_s * 1e9))))
        except AttributeError:  # cyclonedds-python's timeout branch (11.0.1) reads Exception.DDS_RETCODE_TIMEOUT
            return False
        except DDSException:  # the writer or its participant is gone
            return False


#: How often :func:`matched_handles` asks again while peers keep matching between its two calls.
_MATCHED_TRIES = 4


def _matched_call(entity: DataWriter[Any] | DataReader[Any]) -> Callable[..., int]:
    # dds_get_matched_subscriptions / _publications (entity, handles, size): the number matched now
    call: Callable[..., int] = entity._get_matched_subscriptions if isinstance(entity, DataWriter) else \
        entity._get_matched_publications
    return call


def matched_count(entity: DataWriter[Any] | DataReader[Any]) -> int:
    """How many readers a writer (writers a reader) matches now, in one call: cyclonedds-python's
    ``get_matched_subscriptions`` / ``get_matched_publications`` count, then fill an array of that
    count, and index past it when a peer matches between the two calls (the C call answers how many
    match, not how many it filled): an ``IndexError`` -- seen in the demo as the recorder's readers
    matched, and possible in the node's service replies as a ``ros2 param`` client appears."""
    n = int(_matched_call(entity)(entity._ref, None, 0))
    if n < 0:
        raise DDSException(n, f'Occurred when getting the number of matched endpoints of {entity!r}')
    return n


def matched_handles(entity: DataWriter[Any] | DataReader[Any]) -> list[int]:
    """The instance handles of the endpoints ``entity`` matches now (see :func:`matched_count`: asked
    again, at most ``_MATCHED_TRIES`` times, with room for those that matched meanwhile; then the ones
    that fit)."""
    call = _matched_call(entity)
    n = matched_count(entity)
    handles: Any = ()
    for _ in range(_MATCHED_TRIES):
        if n == 0:
            return []
        handles = (dds_c_t.instance_handle * n)()
        got = int(call(entity._ref, ctypes.cast(handles, ctypes.POINTER(dds_c_t.instance_handle)), n))
        if got < 0:
            raise DDSException(got, f'Occurred when getting the matched endpoints of {entity!r}')
        if got <= n:
            return [int(h) for h in handles[:got]]
        n = got
    return [int(h) for h in handles]


class MalformedSample:
    """What a reader gives for a sample whose bytes do not decode as its type: skipped and counted
    by the subscription (``malformed``), never handed to its callback."""

    def __init__(self, type_name: str, size_bytes: int, error: Exception) -> None:
        self.type_name, self.size_bytes, self.error = type_name, size_bytes, error
        self.sample_info: Any = None  # cyclonedds sets it on every valid sample

    def __str__(self) -> str:
        return f'a {self.size_bytes}-byte sample that does not decode as {self.type_name}: {self.error}'


class _Subscription:
    def __init__(self, reader: DataReader[Any], condition: ReadCondition, callback: Callable[[Any], None],
                 topic: str) -> None:
        self.reader = reader
        self.condition = condition
        self.callback = callback
        self.topic = topic
        self.malformed = 0  # samples that did not decode (MalformedSample)
        self.deserialize: Callable[[bytes], Any] = reader.topic.data_type.deserialize

    def take_raw(self, n: int) -> list[tuple[bytes, Any]]:
        """Up to ``n`` samples as (serialized bytes, sample info), oldest first (what
        ``DataReader.take`` decodes; the transport decodes them itself, one call less a sample)."""
        ret = ddspy_take(self.reader._ref, _ANY_STATE, n)
        if type(ret) is int:
            raise DDSException(ret, f'Occurred while taking data in {self.reader!r}')
        return ret  # type: ignore[no-any-return]

    @property
    def gid(self) -> bytes:
        return self.reader.guid.bytes


class _Service:
    """A ROS 2 service on DDS as rmw_cyclonedds_cpp makes one: a request reader on
    ``rq<service>Request`` and a reply writer on ``rr<service>Reply``, both with USER_DATA
    ``serviceid=<id>;`` (which pairs them for the client's availability check) and the type hash."""

    def __init__(self, reader: DataReader[Any], writer: DataWriter[Any], condition: ReadCondition,
                 handler: Callable[[Any], Any], reply_type: Any, name: str) -> None:
        self.reader = reader
        self.writer = writer
        self.condition = condition
        self.handler = handler
        self.reply_type = reply_type
        self.name = name


def csid_to_string(csid: bytes) -> str:
    """rmw_cyclonedds's text of a client/service id: hex octets joined by '.', the first one
    padded to two characters with a space (``std::setw(2)``), the others without leading zeros."""
    return f'{csid[0]:2x}' + ''.join(f'.{b:x}' for b in csid[1:])


def _constant(value: Any) -> Any:
    """A message field's default factory that returns ``value`` (see :data:`MSG_DEFAULTS`)."""
    return value


def _endpoint_qos(endpoint: Any) -> Any:
    """The QoS of a matched endpoint's built-in data (None when it went meanwhile)."""
    return getattr(endpoint, 'qos', None)


def _user_data_value(qos: Any, key: str) -> str | None:
    for policy in qos or ():
        data = getattr(policy, 'data', None)
        if isinstance(data, bytes) and type(policy).__name__ == 'Userdata':
            for item in data.decode('utf-8', 'replace').split(';'):
                k, sep, v = item.partition('=')
                if sep and k == key:
                    return v
    return None


PARAMETER_SERVICES = (
    ('describe_parameters', 'rcl_interfaces/srv/DescribeParameters'),
    ('get_parameters', 'rcl_interfaces/srv/GetParameters'),
    ('get_parameter_types', 'rcl_interfaces/srv/GetParameterTypes'),
    ('list_parameters', 'rcl_interfaces/srv/ListParameters'),
    ('set_parameters', 'rcl_interfaces/srv/SetParameters'),
    ('set_parameters_atomically', 'rcl_interfaces/srv/SetParametersAtomically'),
)
#: rclpy's ``Parameter.Type`` names, for its refusal words.
_TYPE_NAMES = {0: 'NOT_SET', 1: 'BOOL', 2: 'INTEGER', 3: 'DOUBLE', 4: 'STRING', 5: 'BYTE_ARRAY',
               6: 'BOOL_ARRAY', 7: 'INTEGER_ARRAY', 8: 'DOUBLE_ARRAY', 9: 'STRING_ARRAY'}
_VALUE_FIELDS = {1: 'bool_value', 2: 'integer_value', 3: 'double_value', 4: 'string_value',
                 5: 'byte_array_value', 6: 'bool_array_value', 7: 'integer_array_value',
                 8: 'double_array_value', 9: 'string_array_value'}
#: rclpy's ``Node.PARAM_REL_TOL``: values this close to a range's edge are accepted by its check.
PARAM_REL_TOL = 1e-6


def _from_parameter_value(pv: Any) -> tuple[int, Any]:
    kind = int(pv.type)
    if kind not in _VALUE_FIELDS:
        return kind, None
    value = getattr(pv, _VALUE_FIELDS[kind])
    return kind, list(value) if isinstance(value, (list, tuple)) else value


def list_parameter_names(names: list[str], prefixes: list[str], depth: int) -> list[str]:
    """rclpy's ``Node.list_parameters`` selection (``depth`` 0 = recursive; ``.`` separates)."""
    recursive = not prefixes and depth == 0

    def shallow(name: str) -> bool:
        return name.count('.') < depth

    def under(name: str, prefix: str) -> bool:
        return name == prefix or (name.startswith(prefix + '.') and (depth == 0 or shallow(name[len(prefix) + 1:])))

    return [name for name in names
            if recursive or (not prefixes and shallow(name)) or any(under(name, p) for p in prefixes)]


def rclpy_descriptor_refusal(name: str, kind: int, value: Any, d: Any) -> str | None:
    """Why rclpy's ``_apply_descriptor`` refuses ``value`` (of ParameterType ``kind``) for a
    parameter described by ``d``, in its words; None when it accepts it."""
    if d.read_only:
        return f'Trying to set a read-only parameter: {name}.'
    if not d.dynamic_typing:
        if kind == 0:
            return 'Static parameter cannot be undeclared'
        if kind != d.type:
            return (f"Wrong parameter type, expected 'Type.{_TYPE_NAMES[d.type]}'"
                    f" got 'Type.{_TYPE_NAMES.get(kind, kind)}'")
    if kind == 2 and d.integer_range:
        r = d.integer_range[0]
        lo, hi = min(r.from_value, r.to_value), max(r.from_value, r.to_value)
        if value not in (lo, hi) and not lo < value < hi:
            return f'Parameter {name} out of range. Min: {lo}, Max: {hi}, value: {value}'
    if kind == 3 and d.floating_point_range:
        r = d.floating_point_range[0]
        lo, hi = min(r.from_value, r.to_value), max(r.from_value, r.to_value)
        at_edge = math.isclose(value, lo, rel_tol=PARAM_REL_TOL) or math.isclose(value, hi, rel_tol=PARAM_REL_TOL)
        if not at_edge and not lo < value < hi:
            return f'Parameter {name} out of range Min: {lo}, Max: {hi}, value: {value}'
    return None


#: Samples taken per call when a subscription is drained.
_TAKE_BATCH = 64
#: Every sample, view and instance state (the read conditions' mask and the takes').
_ANY_STATE = SampleState.Any | ViewState.Any | InstanceState.Any
#: What the waitset's dispatch does with a triggered attachment: a subscription, /clock, a service.
_SUB, _CLOCK, _SRV = 0, 1, 2


class DdsNode(Node):
    """A ROS 2-compatible node on one Cyclone DDS participant, single-threaded like rclpy's
    SingleThreadedExecutor: ``spin`` waits on a waitset, takes every subscription's samples in
    creation order, then the ``/clock`` sample, then runs the timers that are due."""

    def __init__(self, name: str, namespace: str = '/', parameter_overrides: Mapping[str, Any] | None = None,
                 remaps: Mapping[str, str] | None = None, *, domain_id: int | None = None,
                 loopback: bool | None = None, fast_acks: bool = False) -> None:
        super().__init__(name, namespace, parameter_overrides or {}, remaps)
        self.domain_id = domain_id_from_env() if domain_id is None else domain_id
        self._dp = participant(self.domain_id, loopback_from_env() if loopback is None else loopback, fast_acks)
        self._publisher = Publisher(self._dp)
        self._subscriber = Subscriber(self._dp)
        self._topics: dict[str, Topic[Any]] = {}
        self._writers: list[DdsPublisher] = []
        self._subs: list[_Subscription] = []
        self._timers = Timers()
        self._waitset = WaitSet(self._dp)
        #: attach value -> (kind, creation order, subscription or service) of each attached condition
        self._dispatch: dict[int, tuple[int, int, Any]] = {}
        self._triggered: Any = None  # the waitset's answer: the attach values of the triggered conditions
        self._guard_value = 0
        self._guard = GuardCondition(self._dp)
        self._attach(self._guard, None)
        self._logger = _DdsLogger(self.fully_qualified_name.lstrip('/').replace('/', '.'))
        self._destroyed = False
        self._clock_ns = 0
        self._clock_sub: _Subscription | None = None
        Info = msg_type('rmw_dds_common/msg/ParticipantEntitiesInfo')
        self._info_type = Info
        self._info_writer = DataWriter(
            self._publisher, self._topic(DISCOVERY_TOPIC, 'rmw_dds_common/msg/ParticipantEntitiesInfo'),
            qos=dds_qos(LATCHED_QOS, 'rmw_dds_common/msg/ParticipantEntitiesInfo'))
        self._services: list[_Service] = []
        self._csid_counter = 0
        self._rosout = DataWriter(self._publisher, self._topic('rt/rosout', 'rcl_interfaces/msg/Log'),
                                  qos=dds_qos(ROSOUT_QOS, 'rcl_interfaces/msg/Log', lifespan_s=ROSOUT_LIFESPAN_S))
        self._events = DataWriter(self._publisher,
                                  self._topic('rt/parameter_events', 'rcl_interfaces/msg/ParameterEvent'),
                                  qos=dds_qos(PARAMETERS_QOS, 'rcl_interfaces/msg/ParameterEvent'))
        self._logger.rosout = self._rosout
        self._sim_time = False  # until use_sim_time is declared (its own event is stamped by the system clock)
        self._sim_time = bool(self.declare_parameter(
            USE_SIM_TIME, False, 'Follow /clock (rosgraph_msgs/msg/Clock) instead of the system clock.'))
        if self._sim_time:
            reader = DataReader(self._subscriber, self._topic('rt/clock', 'rosgraph_msgs/msg/Clock'),
                                qos=dds_qos(CLOCK_QOS, 'rosgraph_msgs/msg/Clock'))
            cond = ReadCondition(reader, _ANY_STATE)
            self._clock_sub = _Subscription(reader, cond, self._on_clock, '/clock')
            self._attach(cond, (_CLOCK, 0, self._clock_sub))
        for service, srv_type in PARAMETER_SERVICES:
            self.create_service(srv_type, f'~/{service}', getattr(self, f'_srv_{service}'))
        self._announce()

    # -- entities -------------------------------------------------------------------------------
    def _attach(self, condition: Any, what: tuple[int, int, Any] | None) -> None:
        """Attach ``condition`` to the waitset and remember what a trigger of it asks for
        (:meth:`_spin_once`), keyed by its attach value (cyclonedds-python attaches each entity with
        the address of a ``c_int`` it keeps in ``WaitSet.attached``; ``dds_waitset_wait`` returns
        the attach values of the triggered ones)."""
        self._waitset.attach(condition)
        entity, value = self._waitset.attached[-1]
        assert entity is condition
        if what is not None:
            self._dispatch[ctypes.addressof(value)] = what
        else:  # the guard, the only attachment without an entry
            self._guard_value = ctypes.addressof(value)
        self._triggered = (ctypes.c_void_p * len(self._waitset.attached))()

    def _topic(self, dds_name: str, type_name: str) -> Topic[Any]:
        t = self._topics.get(dds_name)
        if t is None:
            t = Topic(self._dp, dds_name, msg_type(type_name))
            self._topics[dds_name] = t
        return t

    @property
    def use_sim_time(self) -> bool:
        return self._sim_time

    def msg_type(self, type_name: str) -> Any:
        return msg_type(type_name)

    @property
    def logger(self) -> Logger:
        return self._logger

    @property
    def guid(self) -> bytes:
        return self._dp.guid.bytes

    def create_publisher(self, type_name: str, topic: str, qos: QoS | int = DEFAULT_QOS) -> DdsPublisher:
        fq = self.resolve_topic(topic)
        w = DataWriter(self._publisher, self._topic(dds_topic_name(fq), type_name),
                       qos=dds_qos(as_qos(qos), type_name))
        p = DdsPublisher(w, fq, type_name)
        self._writers.append(p)
        self._announce()
        return p

    def create_subscription(self, type_name: str, topic: str, callback: Callable[[Any], None],
                            qos: QoS | int = DEFAULT_QOS) -> _Subscription:
        fq = self.resolve_topic(topic)
        r = DataReader(self._subscriber, self._topic(dds_topic_name(fq), type_name),
                       qos=dds_qos(as_qos(qos), type_name))
        cond = ReadCondition(r, _ANY_STATE)
        s = _Subscription(r, cond, callback, fq)
        self._subs.append(s)
        self._attach(cond, (_SUB, len(self._subs), s))
        self._announce()
        return s

    def create_service(self, srv_type: str, name: str, handler: Callable[[Any], Any]) -> _Service:
        """Serve ``srv_type`` on ``name`` the way rmw_cyclonedds_cpp does (so rclpy and rclcpp
        clients, e.g. ``ros2 param``, call it); ``handler(request)`` returns the response (the
        request header is copied into it here)."""
        fq = self.resolve_topic(name)
        Req, Rep = service_types(srv_type)
        self._csid_counter += 1
        csid = self.guid[:12] + self._csid_counter.to_bytes(4, 'big')
        user_data = f'serviceid={csid_to_string(csid)};typehash={SRV_TYPE_HASHES[srv_type]};'.encode()
        qos = Qos(*dds_qos(PARAMETERS_QOS), Policy.Userdata(data=user_data))
        reader = DataReader(self._subscriber, Topic(self._dp, f'rq{fq}Request', Req), qos=qos)
        writer = DataWriter(self._publisher, Topic(self._dp, f'rr{fq}Reply', Rep), qos=qos)
        cond = ReadCondition(reader, _ANY_STATE)
        service = _Service(reader, writer, cond, handler, Rep, fq)
        self._services.append(service)
        self._attach(cond, (_SRV, len(self._services), service))
        self._announce()
        return service

    def _serve(self, service: _Service) -> None:
        while True:
            requests = service.reader.take(N=16)
            if not requests:
                return
            for req in requests:
                if isinstance(req, (InvalidSample, MalformedSample)):  # no header to answer to
                    continue
                try:
                    rep = service.handler(req)
                except Exception as exc:  # noqa: BLE001 - one bad request must not stop the node
                    self._logger.error(f'{service.name}: request failed: {exc}')
                    continue
                rep.client_guid, rep.sequence_number = req.client_guid, req.sequence_number
                self._wait_for_reply_reader(service, req)
                service.writer.write(rep)

    def _wait_for_reply_reader(self, service: _Service, request: Any, timeout_s: float = 0.1) -> None:
        """As rmw_cyclonedds does before replying: wait (at most 100 ms) until the reply writer has
        matched the reader of the client that sent ``request`` (same ``clientid``), else the reply
        of a client that has just appeared would go nowhere."""
        try:
            handle = request.sample_info.publication_handle
            client = _user_data_value(_endpoint_qos(service.reader.get_matched_publication_data(handle)), 'clientid')
        except Exception:  # noqa: BLE001 - no client id to look for: reply at once
            return
        if client is None:
            return
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            for h in matched_handles(service.writer):
                try:
                    if _user_data_value(_endpoint_qos(service.writer.get_matched_subscription_data(h)),
                                        'clientid') == client:
                        return
                except Exception:  # noqa: BLE001 - unmatched meanwhile
                    continue
            time.sleep(0.005)

    # -- parameter services (answers as rclpy 7.1's ParameterService gives them) -----------------
    def _declare_on_transport(self, spec: ParameterSpec, value: Any) -> None:
        self._publish_parameter_event(new=[(spec.name, value)])

    def _publish_parameter_event(self, new: Sequence[tuple[str, Any]] = (),
                                 changed: Sequence[tuple[str, Any]] = ()) -> None:
        Event, P = msg_type('rcl_interfaces/msg/ParameterEvent'), msg_type('rcl_interfaces/msg/Parameter')
        sec, nsec = divmod(self.now_ns(), 1_000_000_000)
        self._events.write(Event(
            stamp=msg_type('builtin_interfaces/msg/Time')(sec=sec, nanosec=nsec), node=self.fully_qualified_name,
            new_parameters=[P(name=n, value=self._parameter_value(n, v)) for n, v in new],
            changed_parameters=[P(name=n, value=self._parameter_value(n, v)) for n, v in changed]))

    def _parameter_type(self, name: str, value: Any) -> int:
        spec = self._specs[name]
        if isinstance(value, list) and not value:
            return PARAMETER_TYPES[spec.kind] if spec.default else PARAMETER_TYPES['double array']
        return PARAMETER_TYPES[ParameterSpec(name, value).kind]

    def _parameter_value(self, name: str, value: Any) -> Any:
        PV = msg_type('rcl_interfaces/msg/ParameterValue')
        kind = self._parameter_type(name, value)
        field = {1: 'bool_value', 2: 'integer_value', 3: 'double_value', 4: 'string_value',
                 6: 'bool_array_value', 7: 'integer_array_value', 8: 'double_array_value',
                 9: 'string_array_value'}[kind]
        return PV(type=kind, **{field: list(value) if isinstance(value, list) else value})

    def _descriptor(self, name: str) -> Any:
        D = msg_type('rcl_interfaces/msg/ParameterDescriptor')
        f = descriptor_fields(self._specs[name])
        d = D(name=f.name, type=self._parameter_type(name, self._values[name]), description=f.description,
              additional_constraints=f.additional_constraints, read_only=f.read_only,
              dynamic_typing=f.dynamic_typing)
        if f.floating_point_range is not None:
            d.floating_point_range = [msg_type('rcl_interfaces/msg/FloatingPointRange')(
                from_value=f.floating_point_range[0], to_value=f.floating_point_range[1], step=0.0)]
        if f.integer_range is not None:
            d.integer_range = [msg_type('rcl_interfaces/msg/IntegerRange')(
                from_value=f.integer_range[0], to_value=f.integer_range[1], step=0)]
        return d

    def _srv_list_parameters(self, req: Any) -> Any:
        _, Rep = service_types('rcl_interfaces/srv/ListParameters')
        result = msg_type('rcl_interfaces/msg/ListParametersResult')()
        for name in list_parameter_names(list(self._values), list(req.prefixes), int(req.depth)):
            result.names.append(name)
            prefix = name.rpartition('.')[0]
            if prefix and prefix not in result.prefixes:
                result.prefixes.append(prefix)
        return Rep(result=result)

    def _srv_describe_parameters(self, req: Any) -> Any:
        _, Rep = service_types('rcl_interfaces/srv/DescribeParameters')
        if any(n not in self._specs for n in req.names):
            return Rep(descriptors=[])  # rclpy: one undeclared name empties the answer
        return Rep(descriptors=[self._descriptor(n) for n in req.names])

    def _srv_get_parameters(self, req: Any) -> Any:
        _, Rep = service_types('rcl_interfaces/srv/GetParameters')
        if any(n not in self._values for n in req.names):
            return Rep(values=[])
        return Rep(values=[self._parameter_value(n, self._values[n]) for n in req.names])

    def _srv_get_parameter_types(self, req: Any) -> Any:
        _, Rep = service_types('rcl_interfaces/srv/GetParameterTypes')
        if any(n not in self._values for n in req.names):
            return Rep(types=[])
        return Rep(types=[self._parameter_type(n, self._values[n]) for n in req.names])

    def _srv_set_parameters(self, req: Any) -> Any:
        _, Rep = service_types('rcl_interfaces/srv/SetParameters')
        return Rep(results=[self._set_atomically([p]) for p in req.parameters])

    def _srv_set_parameters_atomically(self, req: Any) -> Any:
        _, Rep = service_types('rcl_interfaces/srv/SetParametersAtomically')
        return Rep(result=self._set_atomically(list(req.parameters)))

    def _set_atomically(self, params: list[Any]) -> Any:
        """rclpy's ``set_parameters_atomically``: undeclared names, then each descriptor (read-only,
        type, range, with rclpy's words), then the node's own checks (ConfigError's words), then
        the change and a ``/parameter_events`` message."""
        Result = msg_type('rcl_interfaces/msg/SetParametersResult')
        undeclared = [p.name for p in params if p.name not in self._specs]
        if undeclared:
            # rclpy 7.1 names the undeclared parameters after the first one (its generator is
            # consumed by any() before list()): a single undeclared name gives "[]".
            return Result(successful=False, reason=f'Invalid access to undeclared parameter(s): {undeclared[1:]}')
        changes: dict[str, Any] = {}
        for p in params:
            kind, value = _from_parameter_value(p.value)
            refusal = rclpy_descriptor_refusal(p.name, kind, value, self._descriptor(p.name))
            if refusal is not None:
                return Result(successful=False, reason=refusal)
            changes[p.name] = value
        if not all(same_value(changes[k], self._values.get(k)) for k in changes):
            try:
                self.set_parameters(changes)
            except ConfigError as exc:
                return Result(successful=False, reason=str(exc))
        self._publish_parameter_event(changed=list(changes.items()))
        return Result(successful=True, reason='')

    def create_timer(self, period_s: float, callback: Callable[[], None]) -> Timer:
        return self._timers.create(period_s, callback, self._timer_now_ns())

    def restart_timer(self, timer: Timer, period_s: float) -> None:
        self._timers.restart(timer, period_s, self._timer_now_ns())

    def _announce(self) -> None:
        """Publish this participant's node and its endpoints on ros_discovery_info."""
        Gid = msg_type('rmw_dds_common/msg/Gid')
        NodeInfo = msg_type('rmw_dds_common/msg/NodeEntitiesInfo')
        readers = [s.gid for s in self._subs] + ([self._clock_sub.gid] if self._clock_sub else []) + \
            [v.reader.guid.bytes for v in self._services]
        writers = [self._rosout.guid.bytes, self._events.guid.bytes] + [w.gid for w in self._writers] + \
            [v.writer.guid.bytes for v in self._services]
        node = NodeInfo(node_namespace=self.namespace, node_name=self.name,
                        reader_gid_seq=[Gid(data=list(g)) for g in readers],
                        writer_gid_seq=[Gid(data=list(g)) for g in writers])
        self._info_writer.write(self._info_type(gid=Gid(data=list(self.guid)), node_entities_info_seq=[node]))

    # -- time -----------------------------------------------------------------------------------
    def now_ns(self) -> int:
        return self._clock_ns if self._sim_time else time.time_ns()

    def _timer_now_ns(self) -> int:
        return self._clock_ns if self._sim_time else time.monotonic_ns()

    def _on_clock(self, msg: Any) -> None:
        now = stamp_ns(msg.clock)
        self._timers.clock_moved(self._clock_ns, now)  # back: not silent until the clock passes the old
        self._clock_ns = now

    # -- executor -------------------------------------------------------------------------------
    def _wake(self) -> None:
        if not self._destroyed:
            self._guard.set(True)

    def _spin_once(self, timeout_s: float) -> None:
        """Wait (at most ``timeout_s``, less when a timer is due sooner) and do what is ready: the
        waitset answers which conditions triggered, so only those are looked at -- the
        subscriptions' in creation order, then ``/clock``, then the services -- then the timers."""
        if self._destroyed:
            return
        timeout_ns = int(timeout_s * 1e9)
        if not self._sim_time and self._timers:
            now = time.monotonic_ns()
            nxt = self._timers.next_ns(now + timeout_ns)
            timeout_ns = max(0, min(timeout_ns, nxt - now))
        ws, triggered = self._waitset, self._triggered
        n = ws._waitset_wait(ws._ref, triggered, len(triggered), max(0, timeout_ns))
        if n < 0:
            raise DDSException(n, f'Occurred while waiting in {ws!r}')
        if n == 1:  # the common case, one reader with data: a few us less than the general one, cold
            hit = self._dispatch.get(triggered[0])
            if hit is not None:
                self._handle(hit)
            elif triggered[0] == self._guard_value:
                self._guard.set(False)
            else:
                self._handle_all()
        elif n > 1:
            dispatch = self._dispatch
            hits = []
            for x in triggered[:min(n, len(triggered))]:
                hit = dispatch.get(x)
                if hit is not None:
                    hits.append(hit)
                elif x == self._guard_value:
                    self._guard.set(False)
                else:
                    self._handle_all()
                    hits = []
                    break
            hits.sort(key=_dispatch_order)
            for hit in hits:
                self._handle(hit)
        if self._timers:
            self._run_timers()

    def _handle_all(self) -> None:
        """Every condition asked in turn (what the spin did before it read the waitset's answer): for
        an attach value the node does not know, were cyclonedds-python to attach otherwise."""
        self._guard.set(False)
        for hit in sorted(self._dispatch.values(), key=_dispatch_order):
            if hit[2].condition.is_triggered():
                self._handle(hit)

    def _handle(self, hit: tuple[int, int, Any]) -> None:
        if hit[0] == _SRV:
            self._serve(hit[2])
        else:
            self._drain(hit[2])

    def _run_timers(self) -> None:
        now = self._timer_now_ns()
        due = self._timers.due(now)
        if not due:
            return
        # Samples that arrived after the waitset answered (the spin looked only at what had
        # triggered by then) are handed on before a timer runs: a sample published before a
        # /clock that woke the node first (the player sends each sample, then /clock) is
        # taken before the tick at that clock, which would otherwise run on the held sample.
        for s in self._subs:
            if s.condition.is_triggered():
                self._drain(s)
        for t in due:
            if self._timers.fire(t, now) and not self.ok():
                return

    def _drain(self, s: _Subscription) -> None:
        """Take the subscription's samples in batches, decode each with the type's codec and hand it
        to the callback; a dispose / unregister (no data) is skipped, a sample that does not decode
        (:class:`MalformedSample`) is counted and logged (the first and every thousandth)."""
        deserialize, callback = s.deserialize, s.callback
        while True:
            batch = s.take_raw(_TAKE_BATCH)
            for data, info in batch:
                if not info.valid_data:  # a dispose / unregister, not data
                    continue
                m = deserialize(data)
                if type(m) is MalformedSample:
                    s.malformed += 1
                    if s.malformed == 1 or s.malformed % 1000 == 0:
                        self._logger.warning(f'{s.topic}: dropped {m} ({s.malformed} so far)')
                    continue
                m.sample_info = info
                callback(m)
            if len(batch) < _TAKE_BATCH:
                # the reader is empty (a sample arriving since triggers the waitset at the next spin):
                # no empty take to find that out
                return

    def spin_some(self, duration_s: float) -> None:
        """Process work for ``duration_s`` (tests and tools that are not a node's main loop)."""
        end = time.monotonic() + duration_s
        while self.ok() and time.monotonic() < end:
            self._spin_once(min(0.01, max(0.0, end - time.monotonic())))

    def destroy(self) -> None:
        """Leave the ROS graph at once: withdraw the node from ``ros_discovery_info`` (an entry
        without nodes, as rmw does when a node is destroyed), then delete its entities, children
        first (:meth:`_entities_in_order`: the waitset, conditions, readers and writers, topics,
        publisher and subscriber, last the participant, which tells every peer that it is gone;
        otherwise peers keep it until its lease expires, ~10 s), and drop every reference to them.

        Each entity is deleted once, explicitly, while its handle is valid: cyclonedds-python
        deletes an entity's handle again when its Python object is collected unless it was deleted
        through that object (its registry forgets it then), and a handle deleted with its parent
        only -- the participant's deletion takes every child in C -- would be deleted once more at
        some later collection, when another node's entities may be live (the class of
        entity-lifetime crashes of cyclonedds-python's issues, e.g. a segfault seen once in
        ``Topic.__init__``)."""
        if self._destroyed:
            return
        self._destroyed = True
        if self._dp is not None:
            Gid = msg_type('rmw_dds_common/msg/Gid')
            try:
                self._info_writer.write(self._info_type(gid=Gid(data=list(self.guid)), node_entities_info_seq=[]))
            except Exception as exc:  # noqa: BLE001 - leaving anyway; the participant's deletion withdraws it too
                self._logger.debug(f'withdrawing from ros_discovery_info: {exc}')
            for entity in self._entities_in_order():
                _delete_entity(entity)
        self._timers.clear()
        self._dispatch.clear()
        self._triggered = None
        self._subs.clear()
        self._writers.clear()
        self._services.clear()
        self._clock_sub = None
        self._logger.rosout = None
        for attr in ('_waitset', '_guard', '_info_writer', '_rosout', '_events', '_publisher', '_subscriber'):
            setattr(self, attr, None)
        self._topics.clear()
        self._dp = None  # type: ignore[assignment]

    def _entities_in_order(self) -> list[Any]:
        """Every cyclonedds entity of this node, each once, children before their parents."""
        subs = [*self._subs, *([self._clock_sub] if self._clock_sub is not None else [])]
        readers: list[Any] = [s.reader for s in subs] + [v.reader for v in self._services]
        writers: list[Any] = [w._writer for w in self._writers] + [self._info_writer, self._rosout, self._events] + \
            [v.writer for v in self._services]
        conditions = [s.condition for s in subs] + [v.condition for v in self._services] + [self._guard]
        topics = [*self._topics.values(), *(e.topic for e in (*readers, *writers))]
        out: list[Any] = []
        seen: set[int] = set()
        for e in (self._waitset, *conditions, *readers, *writers, *topics, self._publisher, self._subscriber,
                  self._dp):
            if e is not None and id(e) not in seen:
                seen.add(id(e))
                out.append(e)
        return out


def _dispatch_order(hit: tuple[int, int, Any]) -> tuple[int, int]:
    return hit[0], hit[1]


def _delete_entity(entity: Any) -> None:
    """Delete a cyclonedds entity now, through its object (cyclonedds-python deletes it only when
    the object is collected, which a reference held anywhere postpones; deleted through the
    object, it is forgotten by cyclonedds-python's registry, so its collection deletes nothing);
    a waitset forgets the conditions it had attached (detached by the deletion)."""
    entity.__del__()
    if isinstance(getattr(entity, 'attached', None), list):
        entity.attached.clear()
