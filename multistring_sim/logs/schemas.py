"""ROS 2 message schemas and CDR without a ROS install, from rosbags' Jazzy typestore.

What a rosbag2 MCAP file needs per type (facts: ``shared/reference/ros2_interop_facts.md``):

- the ``ros2msg`` schema text: the root ``.msg`` definition, then for each dependency a line of
  80 ``=``, ``MSG: pkg/Type`` and its text (``typestore.generate_msgdef(name, ros_version=2)``);
- the RIHS01 type hash (``RIHS01_<64 hex>``), stored as ``topic_type_hash`` and
  ``type_description_hash``;
- little-endian plain CDR (XCDR1) payloads, ``00 01 00 00`` header included.

``MessageTypes`` wraps one typestore.  The module-level :data:`JAZZY` is shared and read-only:
types learnt from a bag's own schemas go into a reader's private copy (:meth:`MessageTypes.fork`),
never into the shared one.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import cache
from typing import Any

from rosbags.interfaces import Nodetype
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from ..errors import ConfigError

#: The separator between the root definition and each dependency in ``ros2msg`` schema text.
MSGDEF_SEPARATOR = '=' * 80

#: Schema encoding and message encoding of the rosbag2 MCAP ``ros2`` profile.
SCHEMA_ENCODING = 'ros2msg'
MESSAGE_ENCODING = 'cdr'

_TYPE_NAME = re.compile(r'^[A-Za-z][A-Za-z0-9_]*/msg/[A-Za-z][A-Za-z0-9_]*$')
_RIHS01 = re.compile(r'^RIHS01_[0-9a-f]{64}$')


@dataclass(frozen=True)
class MessageSchema:
    """What a bag stores about one message type."""

    type_name: str  #: ``pkg/msg/Type``
    msgdef: str  #: full ``ros2msg`` definition text (root + dependencies)
    type_hash: str  #: ``RIHS01_<hex>``
    encoding: str = SCHEMA_ENCODING

    def __post_init__(self) -> None:
        if not _TYPE_NAME.match(self.type_name):
            raise ConfigError('type_name', self.type_name, 'a ROS 2 message type name pkg/msg/Type')
        if not _RIHS01.match(self.type_hash):
            raise ConfigError('type_hash', self.type_hash, 'RIHS01_ followed by 64 lowercase hex digits')


class MessageTypes:
    """Message definitions, type hashes and CDR (de)serialisation of one typestore."""

    def __init__(self, typestore: Typestore, *, shared: bool = False) -> None:
        self._store = typestore
        self._shared = shared

    @property
    def typestore(self) -> Typestore:
        return self._store

    def fork(self) -> MessageTypes:
        """A private copy (Jazzy types plus whatever this one learnt) that may be extended."""
        store = get_typestore(Stores.ROS2_JAZZY)
        extra = {k: v for k, v in self._store.fielddefs.items() if k not in store.fielddefs}
        if extra:
            store.register(extra)
        return MessageTypes(store)

    def knows(self, type_name: str) -> bool:
        return type_name in self._store.fielddefs

    def _check(self, type_name: str) -> None:
        if not self.knows(type_name):
            raise ConfigError(
                'type_name', type_name,
                'a message type of the ROS 2 Jazzy typestore (e.g. geometry_msgs/msg/PoseStamped)')

    def schema(self, type_name: str) -> MessageSchema:
        """The ``ros2msg`` schema and RIHS01 hash of ``type_name``; ConfigError if unknown."""
        self._check(type_name)
        return _schema_cached(self, type_name) if self._shared else self._schema(type_name)

    def _schema(self, type_name: str) -> MessageSchema:
        msgdef, _ = self._store.generate_msgdef(type_name, ros_version=2)
        return MessageSchema(type_name, msgdef, self._store.hash_rihs01(type_name))

    def message_class(self, type_name: str) -> type:
        """The dataclass of ``type_name`` (construct messages with it)."""
        self._check(type_name)
        cls: type = self._store.types[type_name]
        return cls

    def serialize(self, message: Any, type_name: str | None = None) -> bytes:
        """Little-endian CDR bytes of ``message`` (its ``__msgtype__`` unless given)."""
        name = type_name or message.__msgtype__
        self._check(name)
        return bytes(self._store.serialize_cdr(message, name))

    def deserialize(self, data: bytes | memoryview, type_name: str) -> Any:
        """The message that ``data`` (CDR bytes) encodes."""
        self._check(type_name)
        return self._store.deserialize_cdr(data, type_name)

    def learn(self, type_name: str, msgdef: str) -> None:
        """Register ``type_name`` and its dependencies from ``ros2msg`` schema text.

        Raises ConfigError when the text does not parse or does not define ``type_name``.
        Types already known keep their typestore definition.
        """
        if self._shared:
            raise ConfigError('typestore', 'JAZZY', 'a private copy (MessageTypes.fork()) to learn types')
        types: dict[str, Any] = {}
        try:
            for name, text in split_msgdef(type_name, msgdef):
                types.update(get_types_from_msg(text, name))
        except Exception as exc:  # rosbags raises TypesysError and parser errors
            raise ConfigError('msgdef', type_name, f'parseable ros2msg text ({exc})') from None
        if type_name not in types:
            raise ConfigError('msgdef', type_name, 'ros2msg text that defines this type')
        new = {k: v for k, v in types.items() if k not in self._store.fielddefs}
        for name, (_consts, fields) in new.items():
            for field_name, desc in fields:
                for ref in _referenced_types(desc):
                    if ref not in new and ref not in self._store.fielddefs:
                        raise ConfigError('msgdef', type_name,
                                          f'a definition of every type it uses ({name}.{field_name} '
                                          f'uses {ref}, defined nowhere)')
        try:
            self._store.register(new)
        except Exception as exc:
            raise ConfigError('msgdef', type_name, f'a definition rosbags can register ({exc})') from None


def _referenced_types(desc: Any) -> list[str]:
    """Message type names a rosbags field descriptor refers to (through arrays and sequences)."""
    kind, rest = desc
    if kind == Nodetype.NAME:
        return [rest]
    if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
        return _referenced_types(rest[0])
    return []


def split_msgdef(type_name: str, msgdef: str) -> list[tuple[str, str]]:
    """``[(pkg/msg/Type, text), ...]`` of a ``ros2msg`` schema: the root first, then each ``MSG:``."""
    parts: list[tuple[str, str]] = []
    blocks = msgdef.split(MSGDEF_SEPARATOR + '\n')
    parts.append((type_name, blocks[0]))
    for block in blocks[1:]:
        head, _, text = block.partition('\n')
        if not head.startswith('MSG: '):
            raise ValueError(f'dependency block starts with {head!r}, expected "MSG: pkg/Type"')
        name = head[5:].strip()
        if '/msg/' not in name:
            pkg, _, typ = name.partition('/')
            name = f'{pkg}/msg/{typ}'
        parts.append((name, text))
    return parts


@cache
def _schema_cached(types: MessageTypes, type_name: str) -> MessageSchema:
    return types._schema(type_name)


#: The shared ROS 2 Jazzy message types (read-only).
JAZZY = MessageTypes(get_typestore(Stores.ROS2_JAZZY), shared=True)


def schema(type_name: str) -> MessageSchema:
    """Jazzy ``ros2msg`` schema and RIHS01 hash of ``type_name``."""
    return JAZZY.schema(type_name)


def serialize(message: Any, type_name: str | None = None) -> bytes:
    """CDR bytes of a Jazzy message."""
    return JAZZY.serialize(message, type_name)


def deserialize(data: bytes | memoryview, type_name: str) -> Any:
    """Jazzy message decoded from CDR bytes."""
    return JAZZY.deserialize(data, type_name)


def message_class(type_name: str) -> type:
    """Dataclass of a Jazzy message type."""
    return JAZZY.message_class(type_name)


def header_stamp_ns(message: Any) -> int | None:
    """``header.stamp`` of ``message`` in nanoseconds, or None without a header or with a zero stamp."""
    header = getattr(message, 'header', None)
    stamp = getattr(header, 'stamp', None)
    if stamp is None:
        return None
    ns = int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)
    return ns if ns > 0 else None
