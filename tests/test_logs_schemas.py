"""Message schemas, RIHS01 hashes and CDR of the logs layer (rosbags' Jazzy typestore)."""

from __future__ import annotations

import subprocess
import sys

import pytest
from rosbags.typesys import get_types_from_msg

from multistring_sim.errors import ConfigError
from multistring_sim.logs import schemas
from multistring_sim.logs.samples import CONTRACT_TOPICS, contract_messages
from tests.logs_helpers import T0_NS, plain


def test_schema_text_is_root_definition_then_each_dependency():
    sc = schemas.schema('geometry_msgs/msg/PoseStamped')
    blocks = sc.msgdef.split(schemas.MSGDEF_SEPARATOR + '\n')
    assert blocks[0] == 'std_msgs/Header header\ngeometry_msgs/Pose pose\n'
    heads = [b.splitlines()[0] for b in blocks[1:]]
    assert heads == ['MSG: std_msgs/Header', 'MSG: builtin_interfaces/Time', 'MSG: geometry_msgs/Pose',
                     'MSG: geometry_msgs/Point', 'MSG: geometry_msgs/Quaternion']
    assert sc.encoding == 'ros2msg'


@pytest.mark.parametrize('type_name', sorted(set(CONTRACT_TOPICS.values())))
def test_schema_text_parses_back_to_the_typestore_fields(type_name):
    sc = schemas.schema(type_name)
    parsed = {}
    for name, text in schemas.split_msgdef(type_name, sc.msgdef):
        parsed.update(get_types_from_msg(text, name))
    store = schemas.JAZZY.typestore.fielddefs
    assert parsed
    for name, (_consts, fields) in parsed.items():
        assert fields == store[name][1], name


def test_type_hash_matches_ros2_jazzy():
    # `ros2 topic info -v /chatter` on Jazzy prints this hash for std_msgs/msg/String.
    assert schemas.schema('std_msgs/msg/String').type_hash == (
        'RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18')


@pytest.mark.parametrize('topic', sorted(CONTRACT_TOPICS))
def test_cdr_round_trip_keeps_every_field(topic):
    msg = contract_messages(123, T0_NS)[topic]
    data = schemas.serialize(msg)
    assert data[:4] == b'\x00\x01\x00\x00'  # plain CDR, little endian (XCDR1)
    back = schemas.deserialize(data, CONTRACT_TOPICS[topic])
    assert plain(back) == plain(msg)


def test_header_stamp_ns_reads_the_stamp_and_ignores_headerless_messages():
    msgs = contract_messages(0, T0_NS + 42)
    assert schemas.header_stamp_ns(msgs['/lars/mass/pose']) == T0_NS + 42
    assert schemas.header_stamp_ns(msgs['/lars/stability/margin']) is None


def test_unknown_type_is_a_config_error_naming_it():
    with pytest.raises(ConfigError, match='no_pkg/msg/Nothing'):
        schemas.schema('no_pkg/msg/Nothing')


def test_learned_types_stay_in_the_private_copy():
    private = schemas.JAZZY.fork()
    text = 'float64 a\nmy_pkg/Sub b\n' + schemas.MSGDEF_SEPARATOR + '\nMSG: my_pkg/Sub\nint32 c\n'
    private.learn('my_pkg/msg/Thing', text)
    assert private.knows('my_pkg/msg/Thing') and private.knows('my_pkg/msg/Sub')
    assert not schemas.JAZZY.knows('my_pkg/msg/Thing')
    with pytest.raises(ConfigError):
        schemas.JAZZY.learn('my_pkg/msg/Thing', text)


@pytest.mark.parametrize('text', ['float64[ a\n', '!!!\n', 'float64 a\nnopkg/Missing m\n'])
def test_bad_definition_text_is_a_config_error(text):
    with pytest.raises(ConfigError, match='my_pkg/msg/Bad'):
        schemas.JAZZY.fork().learn('my_pkg/msg/Bad', text)


def test_logs_layer_imports_no_middleware():
    code = ('import sys, multistring_sim.logs.schemas, multistring_sim.logs.bag_writer, '
            'multistring_sim.logs.bag_reader, multistring_sim.logs.repair, multistring_sim.logs.samples, '
            'multistring_sim.cli.bag_cmd\n'
            'bad = [m for m in sys.modules if m.split(".")[0] in ("rclpy", "cyclonedds")]\n'
            'assert not bad, bad')
    subprocess.run([sys.executable, '-c', code], check=True)
