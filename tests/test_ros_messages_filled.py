"""The message builder fills plain message records without their constructors (the DDS and memory
transports' classes): ``record_maker`` for every type, and the every-tick messages -- twist, joint_state,
wrenches, tf -- filled field by field as the pose is (tests/test_ros_messages_pose.py).  Every message the
simulator publishes is the constructors' one -- equal, the same leaf types and reprs, the same bytes on the
wire -- on the reports of a point load with events, a rigid body, winches and water; classes that are not
plain records (rosbags' frozen ones) go through the constructors."""

from __future__ import annotations

import itertools
import math
from types import SimpleNamespace

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from multistring_sim.app.offline import simulation_reports
from multistring_sim.config import load_scenario
from multistring_sim.physics.kinematics import SupportState
from multistring_sim.physics.model import StringReading
from multistring_sim.ros import memory_transport, transport_dds
from multistring_sim.ros.messages import Identity, MessageBuilder, SupportPose, record_maker

CONFIGS = ('config/thesis_two_string_jump.yaml', 'config/thesis_four_string_ramp.yaml',
           'config/body_thesis_four_string.yaml', 'config/davit_rescue_boat_lowering.yaml',
           'config/davit_rescue_boat_splash.yaml')
FACTORIES = (transport_dds.msg_type, memory_transport.msg_type)


def _builders(factory, scenario) -> tuple[MessageBuilder, MessageBuilder]:
    """(the builder, the same builder making everything through the constructors)."""
    ident = Identity.of('support', 'load', 'sim: suspension', '/sim', scenario)
    b, ref = MessageBuilder(factory, ident), MessageBuilder(factory, ident)
    ref.N = dict(ref.T)
    ref._pose_plain = ref._tick_plain = False
    return b, ref


def _fields(m, path=()):
    """Every leaf of a message with its type: (path, type, repr) -- -0.0 is not 0.0, an int is not a float."""
    if hasattr(m, '__dataclass_fields__'):
        return [leaf for name in m.__dataclass_fields__ for leaf in _fields(getattr(m, name), (*path, name))]
    if isinstance(m, list):
        return [(path, 'list', len(m))] + [leaf for i, x in enumerate(m) for leaf in _fields(x, (*path, i))]
    return [(path, type(m).__name__, repr(m))]


def _same(got, want, dds: bool) -> None:
    assert type(got) is type(want) and got == want
    assert _fields(got) == _fields(want)
    if dds:
        assert got.serialize() == want.serialize()


def _messages(b: MessageBuilder, t_ns: int, report, swl_n: float) -> list:
    snap = report.snapshot
    out = [b.pose(t_ns, snap), b.twist(t_ns, snap), b.joint_state(t_ns, snap), *b.wrenches(t_ns, snap),
           b.tf(t_ns, snap), b.tf_static(t_ns), b.margin(report), b.markers(t_ns, report, swl_n),
           b.diagnostics(t_ns, report)]
    if snap.winches:
        out.append(b.winch_state(t_ns, snap))
    if getattr(snap, 'water', None) is not None:
        out += [b.water_surface(t_ns, snap), b.water_fraction(snap), b.water_wrench(t_ns, snap)]
    return out


@pytest.mark.parametrize('path', CONFIGS)
def test_every_message_of_a_run_is_the_constructors_message(path):
    cfg = load_scenario(path)
    builders = [_builders(f, cfg.scenario) for f in FACTORIES]
    n = 0
    for k, _t_s, report in itertools.islice(simulation_reports(cfg, 1.0, 20.0), 21):
        t_ns = 1_700_000_000_123_456_789 + k * 50_000_000
        for (b, ref), dds in zip(builders, (True, False), strict=True):
            got, want = _messages(b, t_ns, report, 1e5), _messages(ref, t_ns, report, 1e5)
            assert len(got) == len(want)
            for g, w in zip(got, want, strict=True):
                _same(g, w, dds)
                n += 1
    assert n > 0


coordinates = st.one_of(st.floats(-1e3, 1e3), st.sampled_from([0.0, -0.0, 5e-324, math.pi]))
vectors = st.tuples(coordinates, coordinates, coordinates)


@settings(max_examples=100, deadline=None)
@given(st.integers(0, (2**31 - 1) * 10**9 + 999_999_999), vectors, vectors,
       st.lists(st.tuples(st.floats(0.0, 1e3), st.floats(-10.0, 10.0), st.floats(0.0, 1e6)), min_size=4, max_size=4))
def test_the_filled_tick_messages_are_the_constructors_for_any_values(t_ns, x, v, strings):
    scenario = load_scenario('config/thesis_four_string_ramp.yaml').scenario
    readings = tuple(StringReading(f's{i + 1}', length, rate, tension, tension > 0.0, tension)
                     for i, (length, rate, tension) in enumerate(strings))
    snap = SimpleNamespace(position_m=x, velocity_mps=v, strings=readings, points=(), bodies=())
    for factory, dds in zip(FACTORIES, (True, False), strict=True):
        b, ref = _builders(factory, scenario)
        assert b._tick_plain
        for name in ('pose', 'twist', 'joint_state', 'tf'):
            _same(getattr(b, name)(t_ns, snap), getattr(ref, name)(t_ns, snap), dds)
        for g, w in zip(b.wrenches(t_ns, snap), ref.wrenches(t_ns, snap), strict=True):
            _same(g, w, dds)


def test_the_support_messages_and_a_maker_given_fewer_fields_are_the_constructors():
    scenario = load_scenario('config/thesis_four_string_ramp.yaml').scenario
    s = SupportState((0.1, -0.2, 0.3), (0.01, 0.02, -0.03), (1.0, 2.0, 3.0), (0.0, 0.0, -9.81))
    pose = SupportPose((1.0, 2.0, 3.0), (0.0, 0.0, math.sin(0.1), math.cos(0.1)), (0.1, 0.2, 0.3), (0.0, 0.0, 0.01))
    for factory, dds in zip(FACTORIES, (True, False), strict=True):
        b, ref = _builders(factory, scenario)
        _same(b.accel(10**18, s), ref.accel(10**18, s), dds)
        _same(b.imu(10**18, s, (0.0, 0.0, 0.0, 1.0)), ref.imu(10**18, s, (0.0, 0.0, 0.0, 1.0)), dds)
        _same(b.odometry(10**18, 'sea', pose), ref.odometry(10**18, 'sea', pose), dds)
        _same(b.status(10**18, 1, 'waiting', [('mode', 'waiting')]),
              ref.status(10**18, 1, 'waiting', [('mode', 'waiting')]), dds)
        q = b.N['Quaternion'](x=0.5)  # w left to its default (1.0): the constructor
        assert q == b.T['Quaternion'](x=0.5) and q.w == 1.0


def test_classes_that_are_not_plain_records_are_made_by_themselves():
    from multistring_sim.logs.schemas import JAZZY
    frozen = JAZZY.typestore.types['geometry_msgs/msg/Vector3']
    assert record_maker(frozen) is frozen
    assert record_maker(dict) is dict
    assert record_maker(transport_dds.msg_type('geometry_msgs/msg/Vector3')) is not \
        transport_dds.msg_type('geometry_msgs/msg/Vector3')
