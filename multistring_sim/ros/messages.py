"""The one message builder: a monitor :class:`~multistring_sim.app.monitor.Report` -> the simulator's messages.

The live node (any transport) and the offline bag (:mod:`multistring_sim.ros.offline_bag`) build
every message here, through the message-class factory they are given: ``factory(type_name)``
returns a class (or callable) built with rclpy's keyword fields -- a transport's ``msg_type``, or
:func:`multistring_sim.logs.sim_bag.rosbags_factory` for rosbags' classes.  No middleware import.

The topic contract (names relative to the node's namespace; DESIGN.md):

=============================  ==========================================  ===============================
topic                          type                                        when
=============================  ==========================================  ===============================
``mass/pose``                  geometry_msgs/msg/PoseStamped               every tick (first)
``mass/twist``                 geometry_msgs/msg/TwistStamped              every tick
``strings/state``              sensor_msgs/msg/JointState                  every tick (position = anchor-to-
                                                                           load distance, velocity, effort
                                                                           = tension)
``strings/<name>/wrench``      geometry_msgs/msg/WrenchStamped             every tick (force on the anchor)
``stability/margin``           std_msgs/msg/Float64                        every tick
``winch/state``                sensor_msgs/msg/JointState                  every tick, when the scenario has
                                                                           winches (position = paid-out
                                                                           length, velocity = line speed,
                                                                           payout positive, effort = line
                                                                           tension)
``/tf``                        tf2_msgs/msg/TFMessage                      every tick: ``frame_id`` ->
                                                                           ``load_frame_id`` (the load)
``/tf_static``                 tf2_msgs/msg/TFMessage                      once, latched: ``frame_id`` ->
                                                                           ``<frame_id>_anchor_<name>``
``water/surface``              geometry_msgs/msg/PointStamped              every tick, with water: the free
                                                                           surface above (below) the load's
                                                                           reference point
``water/submerged_fraction``   std_msgs/msg/Float64                        every tick, with water: V(h) / V
``water/wrench``               geometry_msgs/msg/WrenchStamped             every tick, with water: the
                                                                           hydrodynamic force on the load
``markers``                    visualization_msgs/msg/MarkerArray          ``markers_rate_hz``
``/diagnostics``               diagnostic_msgs/msg/DiagnosticArray         ``diagnostics_rate_hz`` (1 Hz),
                                                                           and at once when the level
                                                                           changes
=============================  ==========================================  ===============================

Inputs besides the support motion, when the scenario has winches (:mod:`multistring_sim.ros.winch_commands`):
``winch/command`` and ``winch/brake``, both sensor_msgs/msg/JointState by winch name.

Rates other than "every tick" are on the time grid (:class:`RateGate`): a message goes out at the
first tick of each period ``k / rate``, so the node and the offline bag, ticking at the same
times, publish at the same stamps.  ``/diagnostics`` key ``events`` carries every event since the
previous ``/diagnostics`` message (:class:`DiagnosticsGate` collects those of the ticks between).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

from ..app.monitor import Report
from ..physics.geometry import LOAD
from ..physics.kinematics import SupportState
from ..physics.model import Event, Snapshot

Vec3 = tuple[float, float, float]
MessageFactory = Callable[[str], Any]

#: Name of the one DiagnosticStatus the simulator publishes (``<node>: suspension``).
STATUS_NAME = 'suspension'
#: The simulator's topics relative to its namespace (wrench topics are per string), with types.
OUTPUT_TOPICS: tuple[tuple[str, str], ...] = (
    ('mass/pose', 'geometry_msgs/msg/PoseStamped'),
    ('mass/twist', 'geometry_msgs/msg/TwistStamped'),
    ('strings/state', 'sensor_msgs/msg/JointState'),
    ('stability/margin', 'std_msgs/msg/Float64'),
    ('markers', 'visualization_msgs/msg/MarkerArray'),
    ('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray'),
)
INPUT_TOPICS: tuple[tuple[str, str], ...] = (
    ('support/accel', 'geometry_msgs/msg/AccelStamped'),
    ('support/imu', 'sensor_msgs/msg/Imu'),
)
WRENCH_TYPE = 'geometry_msgs/msg/WrenchStamped'
#: The water topics (a scenario with ``water:``; ``Snapshot.water``, hydro's NodeWaterReading), relative.
WATER_TOPICS: tuple[tuple[str, str], ...] = (
    ('water/surface', 'geometry_msgs/msg/PointStamped'),
    ('water/submerged_fraction', 'std_msgs/msg/Float64'),
    ('water/wrench', WRENCH_TYPE),
)
#: The support's motion the node publishes when it is its own sea (``input`` scenario), relative: the support
#: origin in the seakeeping frame (nav_msgs/Odometry, twist in the support frame) and what an MRU there reads.
ODOM_TOPIC = 'support/odom'
ODOM_TYPE = 'nav_msgs/msg/Odometry'
MRU_TOPIC = 'support/mru'
SUPPORT_TOPICS: tuple[tuple[str, str], ...] = ((ODOM_TOPIC, ODOM_TYPE), (MRU_TOPIC, 'sensor_msgs/msg/Imu'))
#: Side of the square water patch the markers draw around the load, m.
WATER_PATCH_M = 6.0
TF_TYPE = 'tf2_msgs/msg/TFMessage'
TF_TOPICS: tuple[tuple[str, str], ...] = (('/tf', TF_TYPE), ('/tf_static', TF_TYPE))

_TYPES = {
    'Time': 'builtin_interfaces/msg/Time', 'Header': 'std_msgs/msg/Header',
    'PoseStamped': 'geometry_msgs/msg/PoseStamped', 'Pose': 'geometry_msgs/msg/Pose',
    'TwistStamped': 'geometry_msgs/msg/TwistStamped', 'Twist': 'geometry_msgs/msg/Twist',
    'JointState': 'sensor_msgs/msg/JointState', 'WrenchStamped': WRENCH_TYPE, 'Wrench': 'geometry_msgs/msg/Wrench',
    'Float64': 'std_msgs/msg/Float64', 'DiagnosticArray': 'diagnostic_msgs/msg/DiagnosticArray',
    'DiagnosticStatus': 'diagnostic_msgs/msg/DiagnosticStatus', 'KeyValue': 'diagnostic_msgs/msg/KeyValue',
    'MarkerArray': 'visualization_msgs/msg/MarkerArray', 'Marker': 'visualization_msgs/msg/Marker',
    'Point': 'geometry_msgs/msg/Point', 'Vector3': 'geometry_msgs/msg/Vector3',
    'Quaternion': 'geometry_msgs/msg/Quaternion', 'ColorRGBA': 'std_msgs/msg/ColorRGBA',
    'TFMessage': TF_TYPE, 'TransformStamped': 'geometry_msgs/msg/TransformStamped',
    'Transform': 'geometry_msgs/msg/Transform', 'AccelStamped': 'geometry_msgs/msg/AccelStamped',
    'Accel': 'geometry_msgs/msg/Accel', 'Imu': 'sensor_msgs/msg/Imu',
    'PointStamped': 'geometry_msgs/msg/PointStamped',
}


_ZERO: Vec3 = (0.0, 0.0, 0.0)


#: The message types of :meth:`MessageBuilder.pose` and their fields (ROS 2 Jazzy's definitions).
_POSE_FIELDS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ('PoseStamped', ('header', 'pose')), ('Header', ('stamp', 'frame_id')), ('Time', ('sec', 'nanosec')),
    ('Pose', ('position', 'orientation')), ('Point', ('x', 'y', 'z')), ('Quaternion', ('x', 'y', 'z', 'w')))
#: The types of the other every-tick messages (:meth:`MessageBuilder.twist`, ``joint_state``, ``wrenches``, ``tf``)
#: filled the same way, and their fields.
_TICK_FIELDS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ('TwistStamped', ('header', 'twist')), ('Twist', ('linear', 'angular')), ('Vector3', ('x', 'y', 'z')),
    ('JointState', ('header', 'name', 'position', 'velocity', 'effort')), ('WrenchStamped', ('header', 'wrench')),
    ('Wrench', ('force', 'torque')), ('TFMessage', ('transforms',)),
    ('TransformStamped', ('header', 'child_frame_id', 'transform')), ('Transform', ('translation', 'rotation')))
_new_object = object.__new__


def _filled_xyz(cls: Any, x: float, y: float, z: float) -> Any:
    """A plain record ``cls`` (Vector3, Point) of x, y, z filled without its ``__init__``."""
    out = _new_object(cls)
    d = out.__dict__
    d['x'], d['y'], d['z'] = x, y, z
    return out


def plain_record(cls: Any, names: tuple[str, ...]) -> bool:
    """Whether an instance of ``cls`` is made exactly by filling its ``__dict__`` with these fields: a dataclass
    with exactly these fields, not frozen, no ``__post_init__``, no ``__slots__`` (the DDS transport's classes;
    rclpy's have slots and checking setters, rosbags' are frozen: they are made through their constructors)."""
    return (isinstance(cls, type) and dataclasses.is_dataclass(cls) and not cls.__dataclass_params__.frozen  # type: ignore[attr-defined]
            and tuple(f.name for f in dataclasses.fields(cls)) == names and not hasattr(cls, '__post_init__')
            and '__slots__' not in vars(cls) and '__dict__' in dir(cls))


def record_maker(cls: Any) -> Any:
    """What the builder makes a ``cls`` message with: for a plain record (:func:`plain_record` of its own
    fields: the DDS and memory transports' classes) a maker with the constructor's keywords that, given
    every field, fills a new instance's ``__dict__`` with them -- the constructor's message without its
    ``__init__`` (one small function for every type, instead of one keyword ``__init__`` per type); given
    fewer (a field left to its default), the constructor.  Any other class is itself: rclpy's (slots),
    rosbags' (a ``__msgtype__`` field besides the ROS ones, which never start with ``_``)."""
    if not (isinstance(cls, type) and dataclasses.is_dataclass(cls)):
        return cls
    names = tuple(f.name for f in dataclasses.fields(cls))
    if not plain_record(cls, names) or any(n.startswith('_') for n in names):
        return cls
    n = len(names)
    new = _new_object

    def make(**fields: Any) -> Any:
        if len(fields) != n:
            return cls(**fields)
        out = new(cls)
        out.__dict__ = fields
        return out
    make.__qualname__ = make.__name__ = f'record_maker({cls.__name__})'
    return make


def _snapshot(r: Report | Snapshot) -> Snapshot:
    """The snapshot of a report (the node passes the snapshot itself, before the report exists)."""
    return r.snapshot if isinstance(r, Report) else r


def wrench_force_n(position_m: Sequence[float], anchor_m: Sequence[float], tension_n: float) -> Vec3:
    """Force of a string of tension ``tension_n`` on its anchor: it pulls the anchor towards the load."""
    d = (position_m[0] - anchor_m[0], position_m[1] - anchor_m[1], position_m[2] - anchor_m[2])
    r = math.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)
    k = tension_n / r if r > 0 else 0.0
    return (k * d[0], k * d[1], k * d[2])


#: The rotation (w, x, y, z) that turns z (RViz's cylinder axis) onto the body axis x, y or z.
_Z_ONTO: dict[str, tuple[float, float, float, float]] = {
    'x': (math.sqrt(0.5), 0.0, math.sqrt(0.5), 0.0),   # +90 deg about y: z -> x
    'y': (math.sqrt(0.5), -math.sqrt(0.5), 0.0, 0.0),  # -90 deg about x: z -> y
    'z': (1.0, 0.0, 0.0, 0.0)}


def quaternion_product(p: Sequence[float], q: Sequence[float]) -> tuple[float, float, float, float]:
    """Hamilton product p q of scalar-first quaternions (the rotation q, then p)."""
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return (pw * qw - px * qx - py * qy - pz * qz, pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx, pw * qz + px * qy - py * qx + pz * qw)


def quaternion_z_onto(n: Sequence[float]) -> tuple[float, float, float, float]:
    """The shortest rotation (w, x, y, z) turning the z axis onto the unit vector ``n``:
    axis z x n, angle acos(n_z); q = (1 + n_z, -n_y, n_x, 0) normalised (n = -z: half a turn about x)."""
    nx, ny, nz = (float(c) for c in n)
    w = 1.0 + nz
    if w < 1e-12:
        return (0.0, 1.0, 0.0, 0.0)
    norm = math.sqrt(w * w + nx * nx + ny * ny)
    return (w / norm, -ny / norm, nx / norm, 0.0)


def anchor_frame_id(frame_id: str, string_name: str) -> str:
    """The TF frame of a string's anchor (on ``/tf_static``)."""
    return f'{frame_id}_anchor_{string_name}'


class RateGate:
    """True at the first tick of each period of a time grid (``t_ns // period_ns`` changed); at every
    tick when ``rate_hz`` is None (a rate at or above the publish rate)."""

    def __init__(self, rate_hz: float | None) -> None:
        self.period_ns = None if rate_hz is None else max(1, round(1e9 / rate_hz))
        self._slot: int | None = None

    def due(self, t_ns: int) -> bool:
        if self.period_ns is None:
            return True
        slot = int(t_ns) // self.period_ns
        if slot == self._slot:
            return False
        self._slot = slot
        return True


def every_tick_or(rate_hz: float, publish_rate_hz: float) -> float | None:
    """A gate's rate: None (every tick) at or above the publish rate, where a grid would skip ticks
    whose times fall in one period (irregular ticks under /clock)."""
    return None if rate_hz >= publish_rate_hz else rate_hz


class DiagnosticsGate:
    """When ``/diagnostics`` goes out: on the ``rate_hz`` grid (None: every tick) and at once when the level
    changes or the losses of support change (``Report.support_lost``: a string taut at rest going slack while
    the level is already ERROR still goes out at once).

    ``offer(t_ns, report)`` returns the report to publish (its snapshot carrying every event since
    the previous published one) or None; the events of the reports held back are kept.
    """

    def __init__(self, rate_hz: float | None) -> None:
        self._grid = RateGate(rate_hz)
        self._level: int | None = None
        self._lost: tuple[str, ...] = ()
        self._events: list[Event] = []

    def due(self, t_ns: int, level: int, lost: tuple[str, ...] = ()) -> bool:
        """Whether a status of ``level`` (with the losses of support ``lost``) at ``t_ns`` goes out (the
        grid's next period, a new level, other losses of support)."""
        grid = self._grid.due(t_ns)
        if not grid and level == self._level and lost == self._lost:
            return False
        self._level, self._lost = level, lost
        return True

    def offer(self, t_ns: int, report: Report) -> Report | None:
        """The report to publish now, carrying every event since the last one published, or None."""
        self._events += report.snapshot.events
        if not self.due(t_ns, report.level, report.support_lost):
            return None
        if self._events != list(report.snapshot.events):
            report = replace(report, snapshot=replace(report.snapshot, events=tuple(self._events)))
        self._events = []
        return report


@dataclass(frozen=True)
class SupportPose:
    """The support origin in the seakeeping frame at one instant: position (m) and attitude (x, y, z, w; support
    -> seakeeping axes) there, and its velocity (m/s) and angular velocity (rad/s) in the support frame's axes."""

    position_m: Vec3
    orientation_xyzw: tuple[float, float, float, float]
    velocity_mps: Vec3
    angular_velocity_rps: Vec3


@dataclass(frozen=True)
class Identity:
    """Who publishes: the frames, the DiagnosticStatus name and hardware id, the strings.

    A rigging network's strings need not hang from an anchor nor end on the load: ``uppers[i]`` is
    the free point at string i's upper end (None: its anchor ``anchors_m[i]``), ``lowers[i]`` the
    free point at its lower end (``'load'``), ``lifting_points[i]`` the lifting point of the body
    it ends on (None: the point itself).  Empty tuples: every string from its anchor to the load
    (the point-load presets).  ``body``: the load's :class:`~multistring_sim.physics.body.BodySpec`
    (its shape is drawn, its lifting points placed), None for a point load."""

    frame_id: str
    load_frame_id: str
    status_name: str
    hardware_id: str
    names: tuple[str, ...]
    anchors_m: tuple[Vec3, ...]
    uppers: tuple[str | None, ...] = ()
    lowers: tuple[str, ...] = ()
    lifting_points: tuple[str | None, ...] = ()
    body: Any = None

    def __post_init__(self) -> None:
        n = len(self.names)
        if not self.uppers:
            object.__setattr__(self, 'uppers', (None,) * n)
        if not self.lowers:
            object.__setattr__(self, 'lowers', (LOAD,) * n)
        if not self.lifting_points:
            object.__setattr__(self, 'lifting_points', (None,) * n)
        if not (len(self.anchors_m) == len(self.uppers) == len(self.lowers) == len(self.lifting_points) == n):
            raise ValueError(f'Identity: one anchor, upper end, lower end and lifting point per string ({n})')

    @classmethod
    def of(cls, frame_id: str, load_frame_id: str, status_name: str, hardware_id: str, scenario: Any) -> Identity:
        """The identity of ``scenario`` (a :class:`~multistring_sim.physics.model.Scenario`): its strings'
        ends (a network's points, a body's lifting points) and its body."""
        strings = scenario.geometry.strings
        return cls(frame_id, load_frame_id, status_name, hardware_id, tuple(s.name for s in strings),
                   tuple(tuple(float(c) for c in s.anchor_m) for s in strings),  # type: ignore[misc]
                   tuple(s.from_point for s in strings), tuple(s.to_point for s in strings),
                   tuple(getattr(s, 'lifting_point', None) for s in strings), getattr(scenario, 'body', None))

    @property
    def anchored(self) -> tuple[int, ...]:
        """The strings that hang from an anchor (their anchors go on ``/tf_static``)."""
        return tuple(i for i, u in enumerate(self.uppers) if u is None)


def point_frame_id(frame_id: str, point_name: str) -> str:
    """The TF frame of a rigging network's free point (a hook) other than the load (on ``/tf``)."""
    return f'{frame_id}_point_{point_name}'


def _body_of(snap: Snapshot) -> Any:
    """The load's BodyReading of a snapshot, None for a point load (or a core without bodies)."""
    bodies = getattr(snap, 'bodies', ())
    return bodies[0] if bodies else None


def ros_xyzw(orientation_wxyz: Sequence[float]) -> tuple[float, float, float, float]:
    """A scalar-first unit quaternion (w, x, y, z) as geometry_msgs/Quaternion's (x, y, z, w)."""
    w, x, y, z = (float(c) for c in orientation_wxyz)
    return (x, y, z, w)


def rotation_matrix(orientation_wxyz: Sequence[float]) -> Any:
    """R (body axes -> support axes) of a body's attitude: :func:`multistring_sim.physics.body.rotation_matrix`,
    imported on the first body (a point-load node does not load the body's compiled functions)."""
    from ..physics.body import rotation_matrix as body_rotation
    return body_rotation(orientation_wxyz)


def string_ends_m(identity: Identity, snap: Snapshot) -> list[tuple[Vec3, Vec3]]:
    """Each string's upper and lower end (support frame, m) in ``snap``: its anchor or the free point
    at its top, and the free point (or the body's lifting point, ``x + R (p_k - cog)``) at its bottom."""
    where: dict[str, Vec3] = {p.name: p.position_m for p in snap.points}
    where[LOAD] = snap.position_m
    body, spec = _body_of(snap), identity.body
    R = None
    out = []
    for i, (upper, lower, lift) in enumerate(zip(identity.uppers, identity.lowers, identity.lifting_points,
                                                 strict=True)):
        top = identity.anchors_m[i] if upper is None else where[upper]
        bottom = where[lower]
        if lift is not None and body is not None and spec is not None and lower == LOAD:
            if R is None:
                R = rotation_matrix(body.orientation_wxyz)
            p = spec.lifting_points[spec.point_index(lift)].position_m
            c = spec.cog_m
            arm = (p[0] - c[0], p[1] - c[1], p[2] - c[2])
            x = body.position_m
            bottom = tuple(float(x[r] + R[r, 0] * arm[0] + R[r, 1] * arm[1] + R[r, 2] * arm[2])
                           for r in range(3))  # type: ignore[assignment]
        out.append((top, bottom))
    return out


class MessageBuilder:
    """Builds the simulator's messages with the classes of ``factory``."""

    def __init__(self, factory: MessageFactory, identity: Identity) -> None:
        self.T = {k: factory(v) for k, v in _TYPES.items()}
        #: What each message is made with (:func:`record_maker`: the class, or a plain record's maker).
        self.N = {k: record_maker(cls) for k, cls in self.T.items()}
        #: The classes of :meth:`pose`, in its order, and whether each is a plain record of exactly the ROS
        #: fields (the DDS transport's classes: :meth:`pose` then fills them without their ``__init__``).
        self._pose_types = tuple(self.T[k] for k, _ in _POSE_FIELDS)
        self._pose_plain = all(plain_record(self.T[k], names) for k, names in _POSE_FIELDS)
        #: The same for the other every-tick messages (twist, joint_state, wrenches, tf).
        self._tick_plain = self._pose_plain and all(plain_record(self.T[k], names) for k, names in _TICK_FIELDS)
        self._factory = factory
        self.id = identity
        self._all_to_load = identity.body is None and all(u is None for u in identity.uppers) and \
            all(lo == LOAD for lo in identity.lowers)

    # -- small parts ------------------------------------------------------------------------------
    def time(self, t_ns: int) -> Any:
        sec, nsec = divmod(int(t_ns), 1_000_000_000)
        return self.N['Time'](sec=sec, nanosec=nsec)

    def header(self, t_ns: int, frame_id: str | None = None) -> Any:
        return self.N['Header'](stamp=self.time(t_ns), frame_id=self.id.frame_id if frame_id is None else frame_id)

    def v3(self, v: Sequence[float]) -> Any:
        return self.N['Vector3'](x=float(v[0]), y=float(v[1]), z=float(v[2]))

    def point(self, v: Sequence[float]) -> Any:
        return self.N['Point'](x=float(v[0]), y=float(v[1]), z=float(v[2]))

    def identity_q(self) -> Any:
        return self.N['Quaternion'](x=0.0, y=0.0, z=0.0, w=1.0)

    def quaternion(self, xyzw: Sequence[float]) -> Any:
        return self.N['Quaternion'](x=float(xyzw[0]), y=float(xyzw[1]), z=float(xyzw[2]), w=float(xyzw[3]))

    def orientation(self, snap: Snapshot) -> Any:
        """The load's attitude in the support frame: a body's, identity for a point load."""
        body = _body_of(snap)
        return self.identity_q() if body is None else self.quaternion(ros_xyzw(body.orientation_wxyz))

    def _filled_header(self, t_ns: int) -> Any:
        """``header(t_ns)`` of plain records filled without their ``__init__`` (the every-tick messages')."""
        sec, nsec = divmod(int(t_ns), 1_000_000_000)
        T = self.T
        t = _new_object(T['Time'])
        d = t.__dict__
        d['sec'], d['nanosec'] = sec, nsec
        h = _new_object(T['Header'])
        d = h.__dict__
        d['stamp'], d['frame_id'] = t, self.id.frame_id
        return h

    # -- every tick (from the snapshot alone: the node writes these before the rest of the report) ----
    def pose(self, t_ns: int, r: Report | Snapshot) -> Any:
        """The load's pose: the first message of a tick, on the input -> pose path.  A point load's on
        the plain records of the DDS and memory transports is filled without their ``__init__`` (the
        same message); any other through the constructors (``header``, ``point``, ``orientation``)."""
        stamped, _header, _time, pose, point, quaternion = self._pose_types
        snap = r.snapshot if isinstance(r, Report) else r
        x = snap.position_m
        if not self._pose_plain or _body_of(snap) is not None:
            return stamped(header=self.header(t_ns),
                           pose=pose(position=self.point(x), orientation=self.orientation(snap)))
        new = _new_object
        q = new(quaternion)
        d = q.__dict__
        d['x'], d['y'], d['z'], d['w'] = 0.0, 0.0, 0.0, 1.0
        ps = new(pose)
        d = ps.__dict__
        d['position'], d['orientation'] = _filled_xyz(point, float(x[0]), float(x[1]), float(x[2])), q
        out = new(stamped)
        d = out.__dict__
        d['header'], d['pose'] = self._filled_header(t_ns), ps
        return out

    def pose_writer(self, publisher: Any) -> Callable[[int, Snapshot], None]:
        """``write(t_ns, snap)``: ``publisher.publish(self.pose(t_ns, snap))`` in one call.  Where the publisher
        writes a message of the pose's class from its numbers with its frame fixed (the DDS transport's
        ``DdsPublisher.fixed_string_writer``), a point load's pose is written so, straight from the snapshot:
        no message object, the same bytes (tests/test_ros_messages_filled.py); a body's (its attitude), or on
        any other publisher, through :meth:`pose`."""
        pose = self.pose
        fixed = getattr(publisher, 'fixed_string_writer', None)
        write = None if fixed is None else fixed(self.T['PoseStamped'], {'header.frame_id': self.id.frame_id})
        if write is None:  # (the publisher's publish looked up at each write: a test or a trace may wrap it)
            return lambda t_ns, snap: publisher.publish(pose(t_ns, snap))

        def write_pose(t_ns: int, snap: Snapshot) -> None:
            if getattr(snap, 'bodies', ()):  # _body_of: a body's attitude
                publisher.publish(pose(t_ns, snap))
                return
            x = snap.position_m
            sec, nsec = divmod(int(t_ns), 1_000_000_000)  # _filled_header's
            write(sec, nsec, float(x[0]), float(x[1]), float(x[2]), 0.0, 0.0, 0.0, 1.0)  # identity_q's
        return write_pose

    def twist(self, t_ns: int, r: Report | Snapshot) -> Any:
        """The load's velocity (a body's: its CoG's, and its angular velocity relative to the support
        frame in support axes), support frame."""
        N = self.N
        snap = _snapshot(r)
        body = _body_of(snap)
        angular = _ZERO if body is None else body.angular_velocity_rps
        if not self._tick_plain:
            return N['TwistStamped'](header=self.header(t_ns),
                                     twist=N['Twist'](linear=self.v3(snap.velocity_mps), angular=self.v3(angular)))
        T = self.T
        v3 = T['Vector3']
        v = snap.velocity_mps
        tw = _new_object(T['Twist'])
        d = tw.__dict__
        d['linear'] = _filled_xyz(v3, float(v[0]), float(v[1]), float(v[2]))
        d['angular'] = _filled_xyz(v3, float(angular[0]), float(angular[1]), float(angular[2]))
        out = _new_object(T['TwistStamped'])
        d = out.__dict__
        d['header'], d['twist'] = self._filled_header(t_ns), tw
        return out

    def joint_state(self, t_ns: int, r: Report | Snapshot) -> Any:
        s = _snapshot(r).strings
        if not self._tick_plain:
            return self.N['JointState'](header=self.header(t_ns), name=[x.name for x in s],
                                        position=[float(x.length_m) for x in s],
                                        velocity=[float(x.rate_mps) for x in s], effort=[float(x.tension_n) for x in s])
        name, position, velocity, effort = [], [], [], []
        for x in s:
            name.append(x.name)
            position.append(float(x.length_m))
            velocity.append(float(x.rate_mps))
            effort.append(float(x.tension_n))
        out = _new_object(self.T['JointState'])
        d = out.__dict__
        d['header'], d['name'], d['position'], d['velocity'], d['effort'] = \
            self._filled_header(t_ns), name, position, velocity, effort
        return out

    def winch_state(self, t_ns: int, r: Report | Snapshot) -> Any:
        """``winch/state``: per winch, position = paid-out length m, velocity = line speed m/s (payout
        positive), effort = line tension N -- as ros2_control's joint_state_broadcaster reports joints."""
        w = _snapshot(r).winches
        return self.N['JointState'](header=self.header(t_ns), name=[x.name for x in w],
                                    position=[float(x.paid_out_m) for x in w],
                                    velocity=[float(x.line_speed_mps) for x in w],
                                    effort=[float(x.line_tension_n) for x in w])

    def wrenches(self, t_ns: int, r: Report | Snapshot) -> list[Any]:
        """The force each string exerts on its upper end (its anchor, or the hook above a sling): what
        a load cell there reads, support frame."""
        N = self.N
        snap = _snapshot(r)
        if self._all_to_load:  # the point-load presets: anchor to load (the every-tick fast path)
            x = snap.position_m
            ends: Sequence[tuple[Sequence[float], Sequence[float]]] = [(a, x) for a in self.id.anchors_m]
        else:
            ends = string_ends_m(self.id, snap)
        if not self._tick_plain:
            return [N['WrenchStamped'](header=self.header(t_ns), wrench=N['Wrench'](
                force=self.v3(wrench_force_n(bottom, top, s.tension_n)), torque=self.v3(_ZERO)))
                for s, (top, bottom) in zip(snap.strings, ends, strict=True)]
        T = self.T
        stamped, wrench, v3 = T['WrenchStamped'], T['Wrench'], T['Vector3']
        out = []
        for s, (top, bottom) in zip(snap.strings, ends, strict=True):
            f = wrench_force_n(bottom, top, s.tension_n)
            w = _new_object(wrench)
            d = w.__dict__
            d['force'] = _filled_xyz(v3, float(f[0]), float(f[1]), float(f[2]))
            d['torque'] = _filled_xyz(v3, 0.0, 0.0, 0.0)
            m = _new_object(stamped)
            d = m.__dict__
            d['header'], d['wrench'] = self._filled_header(t_ns), w
            out.append(m)
        return out

    def margin(self, r: Report) -> Any:
        return self.N['Float64'](data=float(r.margin))

    def tf(self, t_ns: int, r: Report | Snapshot) -> Any:
        """The load's pose as the transform ``frame_id`` -> ``load_frame_id`` (a body's attitude; a point
        load's axes are the support's), then each other free point (a hook) as ``frame_id`` ->
        ``<frame_id>_point_<name>`` (translation only)."""
        N = self.N
        snap = _snapshot(r)
        if self._tick_plain and not snap.points and _body_of(snap) is None:  # a point load, no other free point
            T = self.T
            x = snap.position_m
            q = _new_object(T['Quaternion'])
            d = q.__dict__
            d['x'], d['y'], d['z'], d['w'] = 0.0, 0.0, 0.0, 1.0
            tr = _new_object(T['Transform'])
            d = tr.__dict__
            d['translation'], d['rotation'] = _filled_xyz(T['Vector3'], float(x[0]), float(x[1]), float(x[2])), q
            ts = _new_object(T['TransformStamped'])
            d = ts.__dict__
            d['header'], d['child_frame_id'], d['transform'] = self._filled_header(t_ns), self.id.load_frame_id, tr
            out = _new_object(T['TFMessage'])
            out.__dict__['transforms'] = [ts]
            return out
        head = self.header(t_ns)
        trs = [N['TransformStamped'](header=head, child_frame_id=self.id.load_frame_id,
                                     transform=N['Transform'](translation=self.v3(snap.position_m),
                                                              rotation=self.orientation(snap)))]
        for p in snap.points:
            if p.name != LOAD:
                trs.append(N['TransformStamped'](
                    header=head, child_frame_id=point_frame_id(self.id.frame_id, p.name),
                    transform=N['Transform'](translation=self.v3(p.position_m), rotation=self.identity_q())))
        return N['TFMessage'](transforms=trs)

    def tf_static(self, t_ns: int) -> Any:
        """The anchors of the strings that hang from one, as fixed transforms ``frame_id`` ->
        ``<frame_id>_anchor_<name>``."""
        N = self.N
        trs = [N['TransformStamped'](header=self.header(t_ns),
                                     child_frame_id=anchor_frame_id(self.id.frame_id, self.id.names[i]),
                                     transform=N['Transform'](translation=self.v3(self.id.anchors_m[i]),
                                                              rotation=self.identity_q()))
               for i in self.id.anchored]
        return N['TFMessage'](transforms=trs)

    # -- water (a scenario with water: Snapshot.water is hydro's NodeWaterReading) ------------------
    def water_surface(self, t_ns: int, r: Report | Snapshot) -> Any:
        """``water/surface``: the free surface above (below) the load's reference point, support frame."""
        w = _snapshot(r).water  # type: ignore[attr-defined]
        return self.N['PointStamped'](header=self.header(t_ns), point=self.point(w.surface_point_m))

    def water_fraction(self, r: Report | Snapshot) -> Any:
        """``water/submerged_fraction``: the submerged volume over the load's volume, 0 .. 1."""
        return self.N['Float64'](data=float(_snapshot(r).water.submerged_fraction))  # type: ignore[attr-defined]

    def water_wrench(self, t_ns: int, r: Report | Snapshot) -> Any:
        """``water/wrench``: the hydrodynamic force on the load (buoyancy, Froude-Krylov, added mass on the
        water's acceleration, slamming, drag), support frame, at the load's reference point."""
        N = self.N
        w = _snapshot(r).water  # type: ignore[attr-defined]
        return N['WrenchStamped'](header=self.header(t_ns), wrench=N['Wrench'](force=self.v3(w.force_n),
                                                                               torque=self.v3(_ZERO)))

    # -- slower -----------------------------------------------------------------------------------
    def markers(self, t_ns: int, r: Report, swl_n: float) -> Any:
        """RViz / Foxglove: the strings as lines from their upper to their lower end (green to red with
        tension / swl_n, grey when slack), the load (a body as its box or cylinder, else a sphere)
        and every other free point (a hook) as a small sphere."""
        T, N = self.T, self.N
        M = T['Marker']
        snap = r.snapshot
        pts, cols = [], []
        for s, (top, bottom) in zip(snap.strings, string_ends_m(self.id, snap), strict=True):
            frac = min(1.0, max(0.0, s.tension_n / swl_n))
            col = N['ColorRGBA'](r=frac, g=1.0 - frac, b=0.0, a=1.0) if s.taut else \
                N['ColorRGBA'](r=0.5, g=0.5, b=0.5, a=0.6)
            pts += [self.point(top), self.point(bottom)]
            cols += [col, col]
        lines = M(header=self.header(t_ns), ns='strings', id=0, type=M.LINE_LIST, action=M.ADD,
                  pose=N['Pose'](position=self.point((0, 0, 0)), orientation=self.identity_q()),
                  scale=self.v3((0.01, 0.0, 0.0)), points=pts, colors=cols,
                  color=N['ColorRGBA'](r=0.0, g=1.0, b=0.0, a=1.0))
        out = [lines, self._load_marker(t_ns, snap)]
        k = 2
        for p in snap.points:
            if p.name == LOAD:
                continue
            out.append(M(header=self.header(t_ns), ns='points', id=k, type=M.SPHERE, action=M.ADD,
                         pose=N['Pose'](position=self.point(p.position_m), orientation=self.identity_q()),
                         scale=self.v3((0.06, 0.06, 0.06)), color=N['ColorRGBA'](r=0.9, g=0.7, b=0.1, a=1.0)))
            k += 1
        water = getattr(snap, 'water', None)
        if water is not None:
            out.append(self._water_marker(t_ns, water, k))
        return N['MarkerArray'](markers=out)

    def _water_marker(self, t_ns: int, water: Any, marker_id: int) -> Any:
        """The water surface around the load: a thin translucent square of side WATER_PATCH_M centred on
        the surface point, its z axis along the surface normal (the local tangent plane)."""
        T, N = self.T, self.N
        M = T['Marker']
        q = quaternion_z_onto(water.surface_normal)
        return M(header=self.header(t_ns), ns='water', id=marker_id, type=M.CUBE, action=M.ADD,
                 pose=N['Pose'](position=self.point(water.surface_point_m), orientation=self.quaternion(ros_xyzw(q))),
                 scale=self.v3((WATER_PATCH_M, WATER_PATCH_M, 0.005)),
                 color=N['ColorRGBA'](r=0.1, g=0.4, b=0.8, a=0.35))

    def _load_marker(self, t_ns: int, snap: Snapshot) -> Any:
        """The load: a body's shape (BodySpec.shape: a box, or a cylinder -- RViz's along its z axis,
        turned onto the body's axis) centred on the body frame's origin ``x_cog - R cog``; a sphere
        of 0.1 m at a point load (and at a body without a shape, at its CoG)."""
        T, N = self.T, self.N
        M = T['Marker']
        body, spec = _body_of(snap), self.id.body
        shape = None if spec is None or body is None else getattr(spec, 'shape', None)
        colour = N['ColorRGBA'](r=0.2, g=0.4, b=1.0, a=1.0)
        if shape is None:
            return M(header=self.header(t_ns), ns='load', id=1, type=M.SPHERE, action=M.ADD,
                     pose=N['Pose'](position=self.point(snap.position_m), orientation=self.orientation(snap)),
                     scale=self.v3((0.1, 0.1, 0.1)), color=colour)
        R = rotation_matrix(body.orientation_wxyz)
        c = spec.cog_m
        x = body.position_m
        origin = tuple(float(x[i] - (R[i, 0] * c[0] + R[i, 1] * c[1] + R[i, 2] * c[2])) for i in range(3))
        q = tuple(float(v) for v in body.orientation_wxyz)
        if hasattr(shape, 'radius_m'):  # a cylinder
            d = 2.0 * float(shape.radius_m)
            scale, kind = (d, d, float(shape.length_m)), M.CYLINDER
            q = quaternion_product(q, _Z_ONTO[shape.axis])
        else:
            scale, kind = (float(shape.length_m), float(shape.width_m), float(shape.height_m)), M.CUBE
        return M(header=self.header(t_ns), ns='load', id=1, type=kind, action=M.ADD,
                 pose=N['Pose'](position=self.point(origin), orientation=self.quaternion(ros_xyzw(q))),
                 scale=self.v3(scale), color=colour)

    def status(self, t_ns: int, level: int, message: str, values: Sequence[tuple[str, str]]) -> Any:
        """A DiagnosticArray with the one status ``<node>: suspension``."""
        T, N = self.T, self.N
        S = T['DiagnosticStatus']
        lv = (S.OK, S.WARN, S.ERROR)[level]
        st = N['DiagnosticStatus'](level=lv, name=self.id.status_name, message=message,
                                   hardware_id=self.id.hardware_id,
                                   values=[N['KeyValue'](key=k, value=v) for k, v in values])
        return N['DiagnosticArray'](header=self.header(t_ns, ''), status=[st])

    def diagnostics(self, t_ns: int, r: Report) -> Any:
        return self.status(t_ns, r.level, r.message, r.values())

    # -- the support's motion (the node with input scenario; the offline bag's inputs below) ----------
    def odometry(self, t_ns: int, sea_frame_id: str, s: SupportPose) -> Any:
        """``support/odom``: the support origin's pose in ``sea_frame_id`` (header) and its twist in the
        support frame (``child_frame_id`` = ``frame_id``, as nav_msgs/Odometry has it); covariances 0 (exact)."""
        T, N = self.T, self.N
        if 'Odometry' not in T:  # built on first use: only a node that is its own sea needs nav_msgs
            for k, v in (('Odometry', ODOM_TYPE), ('PoseWithCovariance', 'geometry_msgs/msg/PoseWithCovariance'),
                         ('TwistWithCovariance', 'geometry_msgs/msg/TwistWithCovariance')):
                T[k] = self._factory(v)
                N[k] = record_maker(T[k])
        pose = N['Pose'](position=self.point(s.position_m), orientation=self.quaternion(s.orientation_xyzw))
        twist = N['Twist'](linear=self.v3(s.velocity_mps), angular=self.v3(s.angular_velocity_rps))
        return N['Odometry'](header=self.header(t_ns, sea_frame_id), child_frame_id=self.id.frame_id,
                             pose=N['PoseWithCovariance'](pose=pose), twist=N['TwistWithCovariance'](twist=twist))

    # -- inputs (the offline bag writes the support motion it was driven by) -----------------------
    def accel(self, t_ns: int, s: SupportState) -> Any:
        N = self.N
        return N['AccelStamped'](header=self.header(t_ns), accel=N['Accel'](linear=self.v3(s.linear_accel_mps2),
                                                                            angular=self.v3(s.angular_accel_rps2)))

    def imu(self, t_ns: int, s: SupportState, orientation_xyzw: Sequence[float]) -> Any:
        q = orientation_xyzw
        return self.N['Imu'](header=self.header(t_ns),
                             orientation=self.N['Quaternion'](x=q[0], y=q[1], z=q[2], w=q[3]),
                             angular_velocity=self.v3(s.angular_velocity_rps),
                             linear_acceleration=self.v3(s.specific_force_mps2))
