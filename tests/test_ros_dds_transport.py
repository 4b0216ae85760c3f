"""The Cyclone DDS transport is wire-compatible with ROS 2 Jazzy (real processes, loopback)."""

import contextlib
import os
import subprocess
import sys
import textwrap
import time

import pytest

from multistring_sim.ros.node_api import stamp_ns
from multistring_sim.ros.transport_dds import (
    DdsNode,
    MalformedSample,
    matched_count,
    matched_handles,
    msg_type,
    to_rosbags,
    type_hash,
    typestore,
)
from tests.dds_domains import allocate_domain_id

pytestmark = pytest.mark.dds
REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _env(domain_id):
    env = dict(os.environ, PYTHONPATH=REPO + os.pathsep + os.environ.get('PYTHONPATH', ''),
               ROS_DOMAIN_ID=str(domain_id), MULTISTRING_SIM_DDS_LOOPBACK='1')
    return env


def _child(code, domain_id):
    return subprocess.Popen([sys.executable, '-c', textwrap.dedent(code)], env=_env(domain_id),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _contract_messages():
    """One message of every type of the topic contract, with non-trivial values."""
    Time = msg_type('builtin_interfaces/msg/Time')
    Header = msg_type('std_msgs/msg/Header')
    Vector3 = msg_type('geometry_msgs/msg/Vector3')
    h = Header(stamp=Time(sec=12, nanosec=345_000_000), frame_id='support')
    out = {}
    P = msg_type('geometry_msgs/msg/PoseStamped')
    Pose = msg_type('geometry_msgs/msg/Pose')
    Point = msg_type('geometry_msgs/msg/Point')
    Q = msg_type('geometry_msgs/msg/Quaternion')
    out['geometry_msgs/msg/PoseStamped'] = P(header=h, pose=Pose(position=Point(x=0.1, y=-0.2, z=-1.5),
                                                                 orientation=Q(x=0.0, y=0.0, z=0.0, w=1.0)))
    Imu = msg_type('sensor_msgs/msg/Imu')
    out['sensor_msgs/msg/Imu'] = Imu(header=h, linear_acceleration=Vector3(x=0.5, y=0.0, z=9.81),
                                     orientation_covariance=[-1.0] + [0.0] * 8)
    A = msg_type('geometry_msgs/msg/AccelStamped')
    Accel = msg_type('geometry_msgs/msg/Accel')
    out['geometry_msgs/msg/AccelStamped'] = A(header=h, accel=Accel(linear=Vector3(x=2.0, y=-4.0, z=0.0)))
    J = msg_type('sensor_msgs/msg/JointState')
    out['sensor_msgs/msg/JointState'] = J(header=h, name=['s1', 's2'], position=[1.1, 1.2],
                                          velocity=[0.0, -0.1], effort=[11.3, 0.0])
    DA = msg_type('diagnostic_msgs/msg/DiagnosticArray')
    DS = msg_type('diagnostic_msgs/msg/DiagnosticStatus')
    KV = msg_type('diagnostic_msgs/msg/KeyValue')
    out['diagnostic_msgs/msg/DiagnosticArray'] = DA(header=h, status=[DS(
        level=DS.WARN, name='simulator', message='margin low', hardware_id='sim',
        values=[KV(key='margin', value='0.05'), KV(key='mode', value='rest')])])
    F = msg_type('std_msgs/msg/Float64')
    out['std_msgs/msg/Float64'] = F(data=0.25)
    C = msg_type('rosgraph_msgs/msg/Clock')
    out['rosgraph_msgs/msg/Clock'] = C(clock=Time(sec=3, nanosec=7))
    MA = msg_type('visualization_msgs/msg/MarkerArray')
    M = msg_type('visualization_msgs/msg/Marker')
    CR = msg_type('std_msgs/msg/ColorRGBA')
    out['visualization_msgs/msg/MarkerArray'] = MA(markers=[M(
        header=h, ns='strings', id=1, type=M.LINE_LIST, action=M.ADD, scale=Vector3(x=0.01),
        points=[Point(x=0.5), Point(z=-1.0)], colors=[CR(r=1.0, a=1.0), CR(g=1.0, a=1.0)])])
    W = msg_type('geometry_msgs/msg/WrenchStamped')
    Wr = msg_type('geometry_msgs/msg/Wrench')
    out['geometry_msgs/msg/WrenchStamped'] = W(header=h, wrench=Wrench_value(Wr, Vector3))
    return out


def Wrench_value(Wr, Vector3):  # noqa: N802 - reads like the message
    return Wr(force=Vector3(x=1.0, y=2.0, z=-3.0), torque=Vector3())


@pytest.mark.parametrize('type_name', sorted(_contract_messages()))
def test_serialized_bytes_equal_rosbags_serialize_cdr(type_name):
    msg = _contract_messages()[type_name]
    ours = msg.serialize()
    theirs = bytes(typestore().serialize_cdr(to_rosbags(msg), type_name))
    assert ours[:4] == b'\x00\x01\x00\x00'  # plain CDR (XCDR1), little endian
    assert ours == theirs


@pytest.mark.parametrize('type_name', sorted(_contract_messages()))
def test_bytes_from_rosbags_deserialize_to_the_same_message(type_name):
    msg = _contract_messages()[type_name]
    theirs = bytes(typestore().serialize_cdr(to_rosbags(msg), type_name))
    assert msg_type(type_name).deserialize(theirs) == msg


def test_dds_type_names_follow_ros2():
    pose = msg_type('geometry_msgs/msg/PoseStamped')
    assert pose.__idl_typename__ == 'geometry_msgs::msg::dds_::PoseStamped_'
    assert msg_type('rosgraph_msgs/msg/Clock').__idl_typename__ == 'rosgraph_msgs::msg::dds_::Clock_'


def test_defaults_are_those_of_rclpy_classes():
    pose = msg_type('geometry_msgs/msg/PoseStamped')()
    assert (pose.pose.orientation.x, pose.pose.orientation.w) == (0.0, 1.0)  # .msg default w = 1
    assert pose.header.frame_id == '' and pose.header.stamp.sec == 0
    assert msg_type('sensor_msgs/msg/JointState')().name == []
    assert msg_type('sensor_msgs/msg/Imu')().orientation_covariance == [0.0] * 9


def test_message_constants_are_class_attributes():
    DS = msg_type('diagnostic_msgs/msg/DiagnosticStatus')
    assert (DS.OK, DS.WARN, DS.ERROR, DS.STALE) == (0, 1, 2, 3)
    assert msg_type('visualization_msgs/msg/Marker').LINE_LIST == 5


def test_pub_sub_between_two_processes_with_ros_names_qos_and_user_data():
    """A child process publishes; here we see its endpoint as a ROS 2 peer would, and its data."""
    from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsParticipant, BuiltinTopicDcpsPublication
    from cyclonedds.core import Policy
    domain = allocate_domain_id()
    node = DdsNode('listener', '/t', domain_id=domain, loopback=True)
    got = []
    node.create_subscription('geometry_msgs/msg/PoseStamped', 'mass/pose', got.append)
    pubs = BuiltinDataReader(node._dp, BuiltinTopicDcpsPublication)
    parts = BuiltinDataReader(node._dp, BuiltinTopicDcpsParticipant)
    child = _child('''
        import time
        from multistring_sim.ros.transport_dds import DdsNode
        n = DdsNode('talker', '/t')
        p = n.create_publisher('geometry_msgs/msg/PoseStamped', 'mass/pose')
        P = n.msg_type('geometry_msgs/msg/PoseStamped')
        t0 = time.time()
        while p.matched_count() == 0 and time.time() - t0 < 20:
            time.sleep(0.01)
        time.sleep(0.2)
        for i in range(5):
            m = P()
            m.header.frame_id = 'support'
            m.pose.position.z = -float(i)
            p.publish(m)
        time.sleep(1.0)
    ''', domain)
    try:
        deadline = time.time() + 20
        while len(got) < 5 and time.time() < deadline:
            node.spin_some(0.05)
        assert [m.pose.position.z for m in got] == [0.0, -1.0, -2.0, -3.0, -4.0]
        endpoints = [e for e in pubs.take(N=100) if e.topic_name == 'rt/t/mass/pose'
                     and e.participant_key != node._dp.guid]
        assert endpoints, 'the child writer is seen on rt/t/mass/pose'
        ep = endpoints[0]
        assert ep.type_name == 'geometry_msgs::msg::dds_::PoseStamped_'
        expected_hash = type_hash('geometry_msgs/msg/PoseStamped')
        assert ep.qos[Policy.Userdata].data == f'typehash={expected_hash};'.encode()
        assert ep.qos[Policy.Reliability] == Policy.Reliability.Reliable(max_blocking_time=100_000_000)
        assert ep.qos[Policy.History] == Policy.History.KeepLast(10)
        assert ep.qos[Policy.Durability] == Policy.Durability.Volatile
        remote = [p for p in parts.take(N=100) if p.key == ep.participant_key]
        assert remote and remote[0].qos[Policy.Userdata].data == b'enclave=/;'
    finally:
        child.wait(timeout=30)
        node.destroy()
    assert child.returncode == 0, child.stderr


def test_node_is_announced_on_ros_discovery_info_with_its_gids():
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic

    from multistring_sim.ros.node_api import QoS
    from multistring_sim.ros.transport_dds import dds_qos
    domain = allocate_domain_id()
    node = DdsNode('simulator', '/crane', domain_id=domain, loopback=True)
    pub = node.create_publisher('std_msgs/msg/Float64', 'stability/margin')
    sub = node.create_subscription('geometry_msgs/msg/AccelStamped', 'support/accel', lambda m: None)
    watcher = DdsNode('watcher', domain_id=domain, loopback=True)
    Info = msg_type('rmw_dds_common/msg/ParticipantEntitiesInfo')
    reader = DataReader(watcher._dp, Topic(watcher._dp, 'ros_discovery_info', Info),
                        qos=dds_qos(QoS(100, True, True), 'rmw_dds_common/msg/ParticipantEntitiesInfo'))
    try:
        found = None
        deadline = time.time() + 10
        while found is None and time.time() < deadline:
            for s in reader.take(N=20):
                if bytes(s.gid.data) == node.guid:
                    found = s
            time.sleep(0.02)
        assert found is not None, 'transient-local announcement received'
        (info,) = found.node_entities_info_seq
        assert (info.node_namespace, info.node_name) == ('/crane', 'simulator')
        writers = [bytes(g.data) for g in info.writer_gid_seq]
        readers = [bytes(g.data) for g in info.reader_gid_seq]
        # /rosout and /parameter_events first, then the node's own, then the parameter services
        assert writers[:3] == [node._rosout.guid.bytes, node._events.guid.bytes, pub.gid]
        assert readers[0] == sub.gid
        assert len(readers) - 1 == len(writers) - 3 == 6  # one request reader, one reply writer per service
    finally:
        watcher.destroy()
        node.destroy()


def test_timers_and_clock_follow_clock_topic_under_use_sim_time():
    domain = allocate_domain_id()
    node = DdsNode('sim', domain_id=domain, loopback=True, parameter_overrides={'use_sim_time': True})
    assert node.use_sim_time and node.now_ns() == 0
    ticks = []
    node.create_timer(0.01, lambda: ticks.append(node.now_ns()))
    clock = DdsNode('clock', domain_id=domain, loopback=True)
    C = msg_type('rosgraph_msgs/msg/Clock')
    pub = clock.create_publisher('rosgraph_msgs/msg/Clock', '/clock', 1)
    try:
        deadline = time.time() + 10
        while pub.matched_count() == 0 and time.time() < deadline:
            time.sleep(0.01)
        for k in range(1, 6):  # 5, 10, ... 25 ms: the 10 ms timer fires at 10 and 20 ms
            pub.publish(C(clock=clock.time_msg(k * 5_000_000)))
            t_end = time.time() + 2
            while node.now_ns() != k * 5_000_000 and time.time() < t_end:
                node.spin_some(0.01)
        assert node.now_ns() == 25_000_000
        assert ticks == [10_000_000, 20_000_000]
    finally:
        clock.destroy()
        node.destroy()


def test_ros_domain_id_is_honoured(monkeypatch):
    domain = allocate_domain_id()
    monkeypatch.setenv('ROS_DOMAIN_ID', str(domain))
    node = DdsNode('d', loopback=True)
    try:
        assert node.domain_id == domain
        assert node._dp.get_domain_id() == domain
    finally:
        node.destroy()


def test_stamp_round_trips_through_time_msg():
    node = DdsNode('s', domain_id=allocate_domain_id(), loopback=True)
    try:
        assert stamp_ns(node.time_msg(12_345_678_901)) == 12_345_678_901
    finally:
        node.destroy()


def test_discovery_info_carries_jazzys_type_hash():
    """rosbags hashes Gid's char[16] differently from rosidl; a Jazzy peer shows RIHS01_91a059..."""
    assert type_hash('rmw_dds_common/msg/ParticipantEntitiesInfo') == \
        'RIHS01_91a0593bacdcc50ea9bdcf849a938b128412cc1ea821245c663bcd26f83c295e'
    assert type_hash('geometry_msgs/msg/PoseStamped') == str(typestore().hash_rihs01('geometry_msgs/msg/PoseStamped'))


def test_destroyed_node_leaves_the_graph_at_once():
    """destroy() withdraws the node from ros_discovery_info and deletes the participant, so its
    readers unmatch at once instead of after the ~10 s lease."""
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic

    from multistring_sim.ros.node_api import QoS
    from multistring_sim.ros.transport_dds import dds_qos
    domain = allocate_domain_id()
    node = DdsNode('simulator', domain_id=domain, loopback=True)
    node.create_subscription('std_msgs/msg/Float64', 'probe', lambda m: None)
    watcher = DdsNode('watcher', domain_id=domain, loopback=True)
    pub = watcher.create_publisher('std_msgs/msg/Float64', 'probe')
    Info = msg_type('rmw_dds_common/msg/ParticipantEntitiesInfo')
    reader = DataReader(watcher._dp, Topic(watcher._dp, 'ros_discovery_info', Info),
                        qos=dds_qos(QoS(100, True, True), 'rmw_dds_common/msg/ParticipantEntitiesInfo'))
    try:
        deadline = time.monotonic() + 10
        while pub.matched_count() < 1 and time.monotonic() < deadline:
            time.sleep(0.02)
        assert pub.matched_count() == 1
        gid = node.guid
        node.destroy()
        t0 = time.monotonic()
        while pub.matched_count() and time.monotonic() - t0 < 5:
            time.sleep(0.01)
        assert pub.matched_count() == 0 and time.monotonic() - t0 < 1.0
        entries = [s for s in reader.take(N=100) if hasattr(s, 'gid') and bytes(s.gid.data) == gid]
        assert entries and entries[-1].node_entities_info_seq == []  # withdrawn before the participant went
        node.destroy()  # idempotent
    finally:
        watcher.destroy()


def test_parameter_services_answer_in_rmw_cyclonedds_wire_format():
    """A client as rmw_cyclonedds makes one (request header: writer handle + sequence number,
    clientid user data) gets values, descriptors and rclpy's refusals; changes reach /parameter_events."""
    from cyclonedds.core import Policy, Qos
    from cyclonedds.pub import DataWriter
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic

    from multistring_sim.ros.transport_dds import PARAMETERS_QOS, dds_qos, service_types
    domain = allocate_domain_id()
    node = DdsNode('simulator', '/crane', domain_id=domain, loopback=True)
    node.declare_parameter('margin_warn', 0.1, 'WARN below', range=(0.0, 1.0))
    node.declare_parameter('mass_kg', 1.0, range=(0.0, float('inf')), exclusive_low=True, read_only=True)
    client = DdsNode('client', domain_id=domain, loopback=True)
    qos = Qos(*dds_qos(PARAMETERS_QOS), Policy.Userdata(data=b'clientid=1.2.3;'))
    events = DataReader(client._dp, Topic(client._dp, 'rt/parameter_events',
                                          msg_type('rcl_interfaces/msg/ParameterEvent')), qos=dds_qos(PARAMETERS_QOS))

    def call(service, srv_type, **fields):
        Req, Rep = service_types(srv_type)
        w = DataWriter(client._dp, Topic(client._dp, f'rq/crane/simulator/{service}Request', Req), qos=qos)
        r = DataReader(client._dp, Topic(client._dp, f'rr/crane/simulator/{service}Reply', Rep), qos=qos)
        end = time.monotonic() + 10
        while (not matched_count(w) or not matched_count(r)) and time.monotonic() < end:
            node.spin_some(0.01)
        handle = w.get_instance_handle() % 2**64  # the writer's instance handle, unsigned as rmw keeps it
        w.write(Req(client_guid=handle, sequence_number=7, **fields))
        while time.monotonic() < end:
            node.spin_some(0.01)
            for rep in r.take(N=4):
                assert (rep.client_guid, rep.sequence_number) == (handle, 7)
                return rep
        raise AssertionError(f'no reply from {service}')

    PV, P = msg_type('rcl_interfaces/msg/ParameterValue'), msg_type('rcl_interfaces/msg/Parameter')
    try:
        listed = call('list_parameters', 'rcl_interfaces/srv/ListParameters', prefixes=[], depth=0)
        assert listed.result.names == ['use_sim_time', 'margin_warn', 'mass_kg']
        got = call('get_parameters', 'rcl_interfaces/srv/GetParameters', names=['mass_kg', 'use_sim_time'])
        assert [(v.type, v.double_value, v.bool_value) for v in got.values] == [(3, 1.0, False), (1, 0.0, False)]
        (d,) = call('describe_parameters', 'rcl_interfaces/srv/DescribeParameters', names=['mass_kg']).descriptors
        assert d.read_only and d.floating_point_range[0].from_value == 5e-324
        results = call('set_parameters', 'rcl_interfaces/srv/SetParameters', parameters=[
            P(name='margin_warn', value=PV(type=3, double_value=1.5)),
            P(name='mass_kg', value=PV(type=3, double_value=2.0)),
            P(name='margin_warn', value=PV(type=2, integer_value=1)),
            P(name='margin_warn', value=PV(type=3, double_value=0.3))]).results
        assert [(r.successful, r.reason) for r in results] == [
            (False, 'Parameter margin_warn out of range Min: 0.0, Max: 1.0, value: 1.5'),
            (False, 'Trying to set a read-only parameter: mass_kg.'),
            (False, "Wrong parameter type, expected 'Type.DOUBLE' got 'Type.INTEGER'"),
            (True, '')]
        assert node.get_parameter('margin_warn') == 0.3
        changed = [p for e in events.take(N=100) for p in e.changed_parameters]
        assert [(p.name, p.value.double_value) for p in changed] == [('margin_warn', 0.3)]
    finally:
        client.destroy()
        node.destroy()


def _spin_until(node, done, timeout_s=10.0):
    deadline = time.monotonic() + timeout_s
    while not done() and time.monotonic() < deadline:
        node.spin_some(0.02)


def test_destroy_deletes_every_entity_once_children_first():
    """destroy() deletes the node's entities through their objects, children before parents, so
    none is left in cyclonedds-python's registry (whose collection would delete its handle once
    more, possibly another node's by then); nodes made and destroyed around a live one, with
    their objects collected, leave it working."""
    import gc

    from cyclonedds.core import Entity

    domain = allocate_domain_id()
    live = DdsNode('live', domain_id=domain, loopback=True)
    got = []
    live.create_subscription('std_msgs/msg/Float64', 'probe', got.append)
    Float64 = msg_type('std_msgs/msg/Float64')
    try:
        for k in range(3):
            node = DdsNode(f'churn{k}', domain_id=domain, loopback=True, parameter_overrides={'use_sim_time': k == 1})
            pub = node.create_publisher('std_msgs/msg/Float64', 'probe')
            node.create_subscription('std_msgs/msg/Float64', 'other', lambda m: None)
            node.create_timer(0.01, lambda: None)
            order = node._entities_in_order()
            refs = [e._ref for e in order]
            assert len(set(refs)) == len(refs) and order[-1] is node._dp and order[0] is node._waitset
            kinds = [type(e).__name__ for e in order]
            assert kinds.index('DataReader') < kinds.index('Topic') < kinds.index('Publisher')
            assert max(i for i, n in enumerate(kinds) if n in ('DataReader', 'DataWriter')) < kinds.index('Topic')
            deadline = time.monotonic() + 10
            while pub.matched_count() < 1 and time.monotonic() < deadline:
                time.sleep(0.02)
            pub.publish(Float64(data=float(k)))
            _spin_until(live, lambda k=k: len(got) > k)
            node.destroy()
            assert not [r for r in refs if r in Entity._entities]  # deleted through their objects
            assert node._waitset is None and node._topics == {} and node._subs == []
            del node, pub, order
            gc.collect()
        assert [m.data for m in got] == [0.0, 1.0, 2.0]
        probe = DdsNode('after', domain_id=domain, loopback=True)  # new entities after the churn
        pub = probe.create_publisher('std_msgs/msg/Float64', 'probe')
        deadline = time.monotonic() + 10
        while pub.matched_count() < 1 and time.monotonic() < deadline:
            time.sleep(0.02)
        pub.publish(Float64(data=9.0))
        _spin_until(live, lambda: len(got) > 3)
        assert got[-1].data == 9.0
        probe.destroy()
    finally:
        live.destroy()


@contextlib.contextmanager
def _sim_time_timer(period_s):
    """(node, timer, the node clock at each of its calls, ``clock(t_ns)``: /clock at t_ns delivered and the due
    timers run) of a DDS node under sim time, destroyed after."""
    node = DdsNode('timers', domain_id=allocate_domain_id(), loopback=True, parameter_overrides={'use_sim_time': True})
    Clock = msg_type('rosgraph_msgs/msg/Clock')
    calls = []

    def clock(t_ns):
        node._on_clock(Clock(clock=node.time_msg(t_ns)))
        node._spin_once(0.0)
    try:
        yield node, node.create_timer(period_s, lambda: calls.append(node.now_ns())), calls, clock
    finally:
        node.destroy()


def test_timers_under_sim_time_restart_after_the_clock_jumps_back():
    """As rcl: /clock going back makes a timer whose last call is now ahead start afresh from the
    new time (one period later), instead of staying silent until the clock passes the old time."""
    with _sim_time_timer(0.1) as (node, timer, calls, clock):
        for k in range(1, 11):
            clock(k * 50_000_000)  # 0.05 .. 0.5 s: calls at 0.1, 0.2, ..., 0.5
        assert calls == [k * 100_000_000 for k in range(1, 6)]
        clock(3_600_000_000_000)  # an hour ahead: one call (missed periods skipped), phase kept
        assert len(calls) == 6 and timer.next_ns == 3_600_100_000_000
        clock(20_000_000)  # back to 0.02 s: the next call at 0.12 s
        assert timer.next_ns == 120_000_000
        clock(110_000_000)
        assert len(calls) == 6
        clock(120_000_000)
        assert calls[-1] == 120_000_000 and len(calls) == 7
        clock(150_000_000)  # a step forward is no jump back: nothing reset
        assert timer.next_ns == 220_000_000


def test_restart_timer_puts_the_next_call_a_new_period_from_now_then_every_period():
    """Node.restart_timer (the simulator's publish_on_input fallback): the next call period_s from the timer
    clock's now (/clock here), then every period_s; a call due before the restart is not made."""
    with _sim_time_timer(0.01) as (node, timer, calls, clock):
        clock(5_000_000)
        node.restart_timer(timer, 0.02)
        assert (timer.period_ns, timer.next_ns) == (20_000_000, 25_000_000)
        for t in range(6_000_000, 25_000_000, 1_000_000):  # the old period's 10 ms passes: no call
            clock(t)
        assert calls == []
        clock(25_000_000)
        clock(45_000_000)
        node.restart_timer(timer, 0.01)
        clock(50_000_000)
        clock(55_000_000)
        assert calls == [25_000_000, 45_000_000, 55_000_000]


def _wait_matched(pub, n=1, timeout_s=10.0):
    deadline = time.monotonic() + timeout_s
    while pub.matched_count() < n and time.monotonic() < deadline:
        time.sleep(0.01)
    assert pub.matched_count() >= n


def _take_raw_until(sub, n, timeout_s=10.0):
    """The next ``n`` samples of ``sub`` as (bytes, info), taken without the node's spin."""
    got = []
    deadline = time.monotonic() + timeout_s
    while len(got) < n and time.monotonic() < deadline:
        got += sub.take_raw(64)
        time.sleep(0.002)
    assert len(got) == n
    return got


def test_publish_puts_the_bytes_of_cyclonedds_and_rosbags_on_the_wire():
    """DdsPublisher.publish writes through the compiled serializer and ddspy_write: what a reader
    takes is, for every type of the topic contract, cyclonedds-python's own serialization
    (``generic_serialize``) padded to 4 bytes as DataWriter.write pads it, rosbags' ``serialize_cdr``
    likewise, the bytes DataWriter.write puts there, and it decodes to the message sent."""
    domain = allocate_domain_id()
    tx = DdsNode('wire_tx', domain_id=domain, loopback=True)
    rx = DdsNode('wire_rx', domain_id=domain, loopback=True)
    try:
        for k, (type_name, msg) in enumerate(sorted(_contract_messages().items())):
            pub = tx.create_publisher(type_name, f'wire/t{k}')
            sub = rx.create_subscription(type_name, f'wire/t{k}', lambda m: None)
            _wait_matched(pub)
            pub.publish(msg)
            pub._writer.write(msg)  # cyclonedds-python's write, for comparison
            (fast, info), (generic, _) = _take_raw_until(sub, 2)
            own = msg.generic_serialize()
            rosbags = bytes(typestore().serialize_cdr(to_rosbags(msg), type_name))
            padded = own + bytes(-len(own) % 4)
            assert info.valid_data
            assert fast == padded == generic, type_name
            assert rosbags + bytes(-len(rosbags) % 4) == padded, type_name
            assert msg_type(type_name).deserialize(fast) == msg, type_name
    finally:
        tx.destroy()
        rx.destroy()


def test_the_fixed_string_writer_puts_publishs_bytes_on_the_wire():
    """DdsPublisher.fixed_string_writer (the node's pose, MessageBuilder.pose_writer): what a reader takes is
    what publish of the same message puts there; None for another class than the writer's."""
    domain = allocate_domain_id()
    tx = DdsNode('fixed_tx', domain_id=domain, loopback=True)
    rx = DdsNode('fixed_rx', domain_id=domain, loopback=True)
    try:
        P = msg_type('geometry_msgs/msg/PoseStamped')
        pub = tx.create_publisher('geometry_msgs/msg/PoseStamped', 'mass/pose')
        sub = rx.create_subscription('geometry_msgs/msg/PoseStamped', 'mass/pose', lambda m: None)
        _wait_matched(pub)
        write = pub.fixed_string_writer(P, {'header.frame_id': 'support_ü'})
        assert write is not None
        assert pub.fixed_string_writer(msg_type('geometry_msgs/msg/TwistStamped'), {'header.frame_id': 'a'}) is None
        msg = P()
        msg.header.frame_id = 'support_ü'
        msg.header.stamp.sec, msg.header.stamp.nanosec = 1_700_000_000, 123_456_789
        msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = 0.25, -0.0, -3.5
        write(1_700_000_000, 123_456_789, 0.25, -0.0, -3.5, 0.0, 0.0, 0.0, 1.0)
        pub.publish(msg)
        (fixed, info), (published, _) = _take_raw_until(sub, 2)
        assert info.valid_data and fixed == published
        assert P.deserialize(fixed) == msg
    finally:
        tx.destroy()
        rx.destroy()


def test_a_malformed_sample_on_the_wire_is_counted_and_reported_and_the_others_handed_on(caplog):
    """Bytes that do not decode as the reader's type (written raw under its topic: a frame_id that is
    not UTF-8) never reach the callback: the subscription counts them and the node logs the first,
    naming topic and type."""
    import logging

    from cyclonedds._clayer import ddspy_write

    domain = allocate_domain_id()
    tx = DdsNode('bad_tx', domain_id=domain, loopback=True)
    rx = DdsNode('bad_rx', domain_id=domain, loopback=True)
    got = []
    try:
        P = msg_type('geometry_msgs/msg/PoseStamped')
        pub = tx.create_publisher('geometry_msgs/msg/PoseStamped', 'mass/pose')
        sub = rx.create_subscription('geometry_msgs/msg/PoseStamped', 'mass/pose', got.append)
        _wait_matched(pub)
        good = P()
        good.header.frame_id = 'support'
        good.pose.position.z = -1.5
        data = good.serialize()
        # well-formed CDR (Cyclone checks what is written) whose frame_id is not UTF-8
        bad = data.replace(b'support\x00', b'suppor\xff\x00')
        assert bad != data and isinstance(P.deserialize(bad), MalformedSample)
        for k in range(2):
            assert ddspy_write(pub._writer._ref, bad + bytes(-len(bad) % 4)) >= 0
            good.pose.position.x = float(k)
            pub.publish(good)
        with caplog.at_level(logging.WARNING):
            _spin_until(rx, lambda: len(got) >= 2 and sub.malformed >= 2)
        assert [m.pose.position.x for m in got] == [0.0, 1.0] and got[0].pose.position.z == -1.5
        assert sub.malformed == 2
        warned = [r.getMessage() for r in caplog.records if 'does not decode' in r.getMessage()]
        assert len(warned) == 1 and '/mass/pose' in warned[0] and 'PoseStamped' in warned[0]
    finally:
        tx.destroy()
        rx.destroy()


def test_the_spin_handles_the_triggered_readers_in_creation_order_then_the_timers():
    """The waitset answers which conditions triggered; the spin takes those readers in the order
    the subscriptions were made (not the order the samples came), then runs the timers that are
    due; a wake (the guard) ends a wait at once and is reset, so the next wait waits."""
    domain = allocate_domain_id()
    node = DdsNode('order', domain_id=domain, loopback=True)
    peer = DdsNode('order_peer', domain_id=domain, loopback=True)
    F = msg_type('std_msgs/msg/Float64')
    seen = []
    try:
        subs = [node.create_subscription('std_msgs/msg/Float64', f'order/{t}', lambda m, t=t: seen.append(t))
                for t in 'abc']
        node.create_timer(0.001, lambda: seen.append('timer'))
        pubs = {t: peer.create_publisher('std_msgs/msg/Float64', f'order/{t}') for t in 'abc'}
        for p in pubs.values():
            _wait_matched(p)
        time.sleep(0.002)
        pubs['c'].publish(F(data=1.0))
        pubs['a'].publish(F(data=2.0))
        deadline = time.monotonic() + 10
        while not (subs[0].condition.is_triggered() and subs[2].condition.is_triggered()) and \
                time.monotonic() < deadline:
            time.sleep(0.002)
        node._spin_once(0.0)
        assert seen == ['a', 'c', 'timer']
        node._wake()
        t0 = time.monotonic()
        node._spin_once(5.0)  # the guard is set: no wait (the timer is due in 1 ms anyway)
        node._timers.clear()
        node._spin_once(0.0)
        t1 = time.monotonic()
        node._spin_once(0.2)  # the guard was reset: this one waits
        t2 = time.monotonic()
        assert t1 - t0 < 1.0 and t2 - t1 >= 0.15
        assert seen.count('a') == 1 and seen.count('c') == 1 and 'b' not in seen
    finally:
        node.destroy()
        peer.destroy()


def test_an_attach_value_the_node_does_not_know_falls_back_to_asking_every_condition():
    """Were cyclonedds-python to attach conditions with other values than the node recorded, the
    spin would not lose a sample: it asks every condition, as before it read the waitset's answer."""
    domain = allocate_domain_id()
    node = DdsNode('fallback', domain_id=domain, loopback=True)
    peer = DdsNode('fallback_peer', domain_id=domain, loopback=True)
    F = msg_type('std_msgs/msg/Float64')
    got = []
    try:
        node.create_subscription('std_msgs/msg/Float64', 'fallback/a', lambda m: got.append(m.data))
        pub = peer.create_publisher('std_msgs/msg/Float64', 'fallback/a')
        _wait_matched(pub)
        node._dispatch = {k + 1: v for k, v in node._dispatch.items()}  # none matches a real attach value
        node._guard_value += 1
        pub.publish(F(data=3.0))
        _spin_until(node, lambda: got == [3.0], timeout_s=5.0)
        assert got == [3.0]
        node._wake()  # the guard's value unknown too: reset by the fallback, the next wait waits
        node._spin_once(0.0)
        t0 = time.monotonic()
        node._spin_once(0.2)
        assert time.monotonic() - t0 >= 0.15
    finally:
        node.destroy()
        peer.destroy()


def test_a_sample_that_came_after_the_waitset_answered_is_taken_before_a_due_timer():
    """Under use_sim_time a /clock can wake the node a moment before the input sample its sender
    published ahead of it (the motion player: each sample, then /clock); the tick at that clock
    must see the sample, not run on the one held before it (a slack found at the next rest scan,
    0.625 s instead of 0.613125 s, in test_logs_motion_player_dds at twice real time). So before
    any timer runs the spin hands on every subscription's samples that are there by then."""
    domain = allocate_domain_id()
    node = DdsNode('late', domain_id=domain, loopback=True, parameter_overrides={'use_sim_time': True})
    peer = DdsNode('late_peer', domain_id=domain, loopback=True)
    F, C = msg_type('std_msgs/msg/Float64'), msg_type('rosgraph_msgs/msg/Clock')
    got, at_tick = [], []
    try:
        sub = node.create_subscription('std_msgs/msg/Float64', 'late/input', lambda m: got.append(m.data))
        node.create_timer(0.01, lambda: at_tick.append(list(got)))
        pub = peer.create_publisher('std_msgs/msg/Float64', 'late/input')
        clock = peer.create_publisher('rosgraph_msgs/msg/Clock', '/clock', 1)
        _wait_matched(pub)
        _wait_matched(clock)
        clock.publish(C(clock=peer.time_msg(10_000_000)))
        deadline = time.monotonic() + 10
        while not node._clock_sub.condition.is_triggered() and time.monotonic() < deadline:
            time.sleep(0.002)
        # the waitset's answer holds /clock only: the spin takes it (the timer is due then) ...
        triggered = node._triggered
        n = node._waitset._waitset_wait(node._waitset._ref, triggered, len(triggered), 0)
        assert n == 1 and node._dispatch[triggered[0]][0] == 1  # _CLOCK
        node._handle(node._dispatch[triggered[0]])
        assert node.now_ns() == 10_000_000 and got == []
        # ... and the sample arrives before the timers run
        pub.publish(F(data=7.0))
        while not sub.condition.is_triggered() and time.monotonic() < deadline:
            time.sleep(0.002)
        node._run_timers()
        assert at_tick == [[7.0]]
        node._spin_once(0.0)
        assert got == [7.0]  # taken once
    finally:
        node.destroy()
        peer.destroy()


def test_matched_counts_and_handles_of_writers_and_readers():
    from cyclonedds.pub import DataWriter
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic

    from multistring_sim.ros.node_api import DEFAULT_QOS
    from multistring_sim.ros.transport_dds import dds_qos
    node = DdsNode('matched', domain_id=allocate_domain_id(), loopback=True)
    try:
        dp, F = node._dp, msg_type('std_msgs/msg/Float64')
        topic = Topic(dp, 'rt/matched', F)
        w = DataWriter(dp, topic, qos=dds_qos(DEFAULT_QOS))
        assert matched_count(w) == 0 and matched_handles(w) == []
        readers = [DataReader(dp, topic, qos=dds_qos(DEFAULT_QOS)) for _ in range(3)]
        end = time.monotonic() + 10.0
        while matched_count(w) < 3 and time.monotonic() < end:
            time.sleep(0.01)
        assert matched_count(w) == 3
        assert sorted(matched_handles(w)) == sorted(w.get_matched_subscriptions())
        assert [matched_count(r) for r in readers] == [1, 1, 1]
        assert matched_handles(readers[0]) == readers[0].get_matched_publications()
    finally:
        node.destroy()


def test_matched_handles_ask_again_when_a_peer_matches_between_the_count_and_the_fill(monkeypatch):
    """cyclonedds-python counts, then fills an array of that count and indexes past it when the C call
    answers a larger count (a reader matched in between): IndexError; ``matched_handles`` asks again with
    room for it, and gives what fit after ``_MATCHED_TRIES`` answers that kept growing."""
    from cyclonedds.pub import DataWriter
    from cyclonedds.topic import Topic

    from multistring_sim.ros import transport_dds
    node = DdsNode('matched', domain_id=allocate_domain_id(), loopback=True)
    try:
        w = DataWriter(node._dp, Topic(node._dp, 'rt/matched', msg_type('std_msgs/msg/Float64')))
        sizes: list[int] = []
        matched = [2]

        def racing(ref, handles, size):  # dds_get_matched_subscriptions with one more match at each fill
            sizes.append(size)
            if handles is None:
                return matched[0]
            matched[0] += 1 if len(sizes) <= 2 else 0
            for i in range(min(size, matched[0])):
                handles[i] = 100 + i
            return matched[0]
        monkeypatch.setattr(w, '_get_matched_subscriptions', racing)
        with pytest.raises(IndexError):
            w.get_matched_subscriptions()  # the library's own: the count of the first call, 3 answered
        sizes.clear()
        matched[0] = 2
        assert matched_handles(w) == [100, 101, 102] and sizes == [0, 2, 3]  # asked again with room for 3
        assert matched_count(w) == 3

        def growing(ref, handles, size):  # a peer more at every call: what fits after the last try
            if handles is None:
                return 1
            for i in range(size):
                handles[i] = i
            return size + 1
        monkeypatch.setattr(w, '_get_matched_subscriptions', growing)
        assert matched_handles(w) == list(range(transport_dds._MATCHED_TRIES))
        monkeypatch.setattr(w, '_get_matched_subscriptions', lambda ref, h, n: -1)
        with pytest.raises(transport_dds.DDSException):
            matched_count(w)
    finally:
        node.destroy()
