"""Drive the simulator from your own tests: a real process, a private DDS domain, simulated time.

    from multistring_sim.testing import running_simulator

    def test_my_stack_sees_a_slack_sling():
        with running_simulator({'geometry.alpha_deg': 30.0, 'mass_kg': 2.0}) as sim:  # a free domain id
            sim.run_accel(lambda t: (2.0 * t, 0.0, 0.0), until_s=1.0)
            assert sim.last_diagnostics().level == 2

A scenario with winches (``scenario_file``) and a controller under test:

    with running_simulator({'scenario_file': 'lowering.yaml'}, winch_names=('w1',)) as sim:
        sim.run_accel(lambda t: (0.0, 0.0, 0.0), until_s=0.05)  # the simulation starts with the first input
        sim.publish_winch_command({'w1': -0.5})  # haul in at 0.5 m/s (braked winch_command_timeout_s later)
        ticks = sim.run_accel(lambda t: (0.0, 0.0, 0.0), until_s=0.5, from_s=0.05)
        assert ticks[-1].paid_out_m['w1'] < 5.0 and ticks[-1].values['winch_accepted'] == '1'

or, with pytest, the ``simulator`` fixture (import ``simulator``, ``simulator_params`` and
``simulator_domain_id`` from here into a ``conftest.py`` or test module; override the last two
fixtures to set the parameters and the domain).

How it stays deterministic: the simulator runs with ``use_sim_time`` and reliable input
subscriptions (``input_reliability:=reliable`` unless the parameters say otherwise); the harness publishes the
support samples and ``/clock`` and advances in lock step -- at each step it publishes the input
sample one period ahead, then ``/clock``, then waits until the simulator's ``/diagnostics`` for that
time have arrived (the node publishes them last in each tick).  The node therefore always sees the
same samples before each clock tick, whatever the machine's load, and the same inputs give the
same output sequences.

Everything runs over Cyclone DDS on loopback (``MULTISTRING_SIM_DDS_LOOPBACK=1``) on the given
``ROS_DOMAIN_ID``; give each concurrently running test its own domain id: :func:`allocate_domain_id`
hands out ids that no other live process on this host holds.
"""

from __future__ import annotations

import collections
import contextlib
import fcntl
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import yaml

from .errors import ConfigError
from .ros.args import TRANSPORT_ENV
from .ros.node_api import stamp_ns

Vec3 = tuple[float, float, float]
JOINT_STATE = 'sensor_msgs/msg/JointState'
OUTPUT_TOPICS = ('mass/pose', 'mass/twist', 'strings/state', 'stability/margin', 'markers', '/diagnostics')
#: The outputs the lock step (:meth:`SimulatorProcess.step_to`) waits for at each tick.
LOCK_STEP_TOPICS = ('mass/pose', 'mass/twist', 'strings/state', 'stability/margin', '/diagnostics')


#: ROS_DOMAIN_IDs handed out by :func:`allocate_domain_id`: Cyclone DDS computes its ports from the
#: domain id and refuses ids above 232; ids below 100 stay free for a developer's own ROS 2 graph
#: (ROS's default 0, the ROS bundle's 42).
FIRST_DOMAIN_ID = 100
LAST_DOMAIN_ID = 230
DOMAIN_LOCK_DIR = Path(tempfile.gettempdir()) / 'multistring_sim_dds_domains'

_held_domains: dict[int, IO[bytes]] = {}


class NoFreeDomainError(RuntimeError):
    """Every id from FIRST_DOMAIN_ID to LAST_DOMAIN_ID is held by some live process."""


def allocate_domain_id() -> int:
    """A ROS_DOMAIN_ID that no other live process on this host holds, held until this process exits.

    Each id is taken by an exclusive ``flock`` on a file of its own in the system temporary
    directory; the kernel releases it when the process ends, even when it is killed, so two test
    runs (or a demo beside a test run) on one host never share a domain and nothing needs cleaning."""
    DOMAIN_LOCK_DIR.mkdir(parents=True, exist_ok=True)
    span = LAST_DOMAIN_ID - FIRST_DOMAIN_ID + 1
    start = os.getpid() % span  # spread concurrent runs apart
    for k in range(span):
        domain_id = FIRST_DOMAIN_ID + (start + k) % span
        if domain_id in _held_domains:
            continue
        f = open(DOMAIN_LOCK_DIR / f'{domain_id}.lock', 'wb')  # noqa: SIM115 - held open on purpose
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            f.close()
            continue
        _held_domains[domain_id] = f
        return domain_id
    raise NoFreeDomainError(f'no free ROS_DOMAIN_ID in [{FIRST_DOMAIN_ID}, {LAST_DOMAIN_ID}] on this host '
                            f'(each is held by a live process; see {DOMAIN_LOCK_DIR})')


def release_domain_id(domain_id: int) -> None:
    """Give an id back before this process exits (a no-op for an id this process does not hold)."""
    f = _held_domains.pop(domain_id, None)
    if f is not None:
        f.close()


def stop_process(proc: subprocess.Popen[str], sig: int | None = signal.SIGINT,
                 timeout_s: float = 30.0) -> tuple[str, str, bool]:
    """Stop ``proc`` (send ``sig`` if it still runs; None: only wait) and collect its output:
    ``(stdout, stderr, hung)``.  A process that has not exited within ``timeout_s`` is sent SIGABRT --
    with ``PYTHONFAULTHANDLER`` set in its environment (:meth:`SimulatorProcess.env` sets it) Python
    prints every thread's stack to stderr first, so the output names where it hung -- and killed if that
    did not end it within 15 s; ``hung`` is then True.  Its pipes must be ``text=True``."""
    if sig is not None and proc.poll() is None:
        proc.send_signal(sig)
    try:
        out, err = proc.communicate(timeout=timeout_s)
        return out or '', err or '', False
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGABRT)
    try:
        out, err = proc.communicate(timeout=15.0)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
    return out or '', err or '', True


class SimulatorTimeoutError(AssertionError):
    """An expected output did not arrive in time (the message says which, and the node's stderr)."""


@dataclass
class Tick:
    """Everything the simulator published for one tick (one publish period), by its stamp."""

    t_ns: int
    pose: Any = None
    twist: Any = None
    state: Any = None
    margin: float | None = None
    markers: Any = None
    diagnostics: Any = None
    wrenches: dict[str, Any] = field(default_factory=dict)
    #: ``winch/state`` (sensor_msgs/JointState), when the scenario has winches.
    winches: Any = None

    @property
    def t_s(self) -> float:
        return self.t_ns * 1e-9

    @property
    def status(self) -> Any:
        return self.diagnostics.status[0]

    @property
    def level(self) -> int:
        lv = self.status.level
        return lv[0] if isinstance(lv, bytes) else int(lv)

    @property
    def values(self) -> dict[str, str]:
        return {kv.key: kv.value for kv in self.status.values}

    @property
    def tensions_n(self) -> dict[str, float]:
        return dict(zip(self.state.name, (float(e) for e in self.state.effort), strict=True))

    @property
    def position_m(self) -> Vec3:
        p = self.pose.pose.position
        return (p.x, p.y, p.z)

    @property
    def paid_out_m(self) -> dict[str, float]:
        """Each winch's paid-out length (``winch/state`` position), m."""
        return dict(zip(self.winches.name, (float(x) for x in self.winches.position), strict=True))

    @property
    def line_speed_mps(self) -> dict[str, float]:
        return dict(zip(self.winches.name, (float(x) for x in self.winches.velocity), strict=True))

    @property
    def line_tension_n(self) -> dict[str, float]:
        return dict(zip(self.winches.name, (float(x) for x in self.winches.effort), strict=True))

    def key(self) -> tuple[Any, ...]:
        """A comparable record of the tick's numbers (for determinism checks)."""
        v = self.twist.twist.linear if self.twist is not None else None
        return (self.t_ns, self.position_m if self.pose else None, (v.x, v.y, v.z) if v else None,
                tuple(self.state.position) if self.state else None,
                tuple(self.state.effort) if self.state else None, self.margin, self.level,
                tuple(sorted(self.values.items())) if self.diagnostics else None)


def _yaml_value(v: Any) -> str:
    if isinstance(v, bool):
        return 'true' if v else 'false'
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, str):
        return v
    return yaml.safe_dump(v, default_flow_style=True).strip()


class SimulatorProcess:
    """A simulator process and a harness node on a private domain (use as a context manager).

    ``domain_id`` None takes a free one (:func:`allocate_domain_id`).  ``transport``: the simulator
    process's (``dds`` or ``rclpy``; None: ``MULTISTRING_SIM_TRANSPORT``, else ``dds``), so that a
    whole suite can rerun its node tests on rclpy inside a sourced ROS 2 environment; the harness
    node itself always speaks Cyclone DDS.  ``winch_names``: the scenario's winches (from a
    ``scenario_file``); the harness then also matches and waits for ``winch/state`` each tick, and
    :meth:`publish_winch_command` / :meth:`publish_winch_brake` drive them.  ``outputs``: the output
    topics the harness reads (of :data:`OUTPUT_TOPICS`; all by default); fewer only without
    ``use_sim_time`` (the lock step waits for :data:`LOCK_STEP_TOPICS`): a latency measurement reads
    ``mass/pose`` only, as a client that wants the pose does (bench/bench_node_latency.py)."""

    #: The harness's reader history (KEEP_LAST) on every output topic.
    READER_DEPTH = 1000

    def __init__(self, params: Mapping[str, Any] | None = None, *, domain_id: int | None = None,
                 namespace: str = '/', params_file: str | None = None, transport: str | None = None,
                 start_timeout_s: float = 30.0, step_timeout_s: float = 10.0,
                 extra_ros_args: Sequence[str] = (), use_sim_time: bool = True,
                 winch_names: Sequence[str] = (), outputs: Sequence[str] = OUTPUT_TOPICS) -> None:
        self.params = dict(params or {})
        unknown = [t for t in outputs if t not in OUTPUT_TOPICS]
        if unknown or not outputs or len(set(outputs)) != len(outputs):
            raise ConfigError('outputs', list(outputs), 'distinct topics of ' + ', '.join(OUTPUT_TOPICS))
        missing = [t for t in LOCK_STEP_TOPICS if t not in outputs]
        if use_sim_time and missing:
            raise ConfigError('outputs', list(outputs), 'every one of ' + ', '.join(LOCK_STEP_TOPICS) +
                              ' under use_sim_time (the lock step waits for them)')
        #: The output topics the harness reads, in :data:`OUTPUT_TOPICS`' order (``mass/pose`` first when read).
        self.output_topics = tuple(t for t in OUTPUT_TOPICS if t in outputs)
        #: The scenario's winches: the harness then waits for ``winch/state`` at each tick too.
        self.winch_names = tuple(winch_names)
        self.use_sim_time = use_sim_time
        self._own_domain = domain_id is None  # None: a free one, given back by stop()
        self.domain_id = allocate_domain_id() if domain_id is None else domain_id
        self.namespace = namespace
        self.params_file = params_file
        if transport is None:
            transport = os.environ.get(TRANSPORT_ENV, '').strip() or 'dds'
            if transport not in ('dds', 'rclpy'):
                raise ConfigError(TRANSPORT_ENV, transport, "'dds' or 'rclpy' (the simulator process's transport)")
        self.transport = transport
        self.start_timeout_s = start_timeout_s
        self.step_timeout_s = step_timeout_s
        self.extra_ros_args = list(extra_ros_args)
        rate = float(self.params.get('publish_rate_hz', 100.0))
        self.period_ns = round(1e9 / rate)
        self.frame_id = str(self.params.get('input_frame_id') or self.params.get('frame_id', 'support'))
        self.proc: subprocess.Popen[str] | None = None
        self.ticks: dict[int, Tick] = {}
        # stability/margin (Float64) has no header: the k-th margin belongs to the k-th pose; the two
        # topics arrive on separate readers, in either order within a tick
        self._poses_without_margin: collections.deque[int] = collections.deque()
        self._margins_without_pose: collections.deque[float] = collections.deque()
        self.clock_ns = 0
        self._node: Any = None

    # -- lifecycle --------------------------------------------------------------------------------
    def command(self) -> list[str]:
        cmd = [sys.executable, '-m', 'multistring_sim.ros.simulator_node', '--transport', self.transport,
               '--ros-args']
        if self.params_file:
            cmd += ['--params-file', self.params_file]
        cmd += ['-p', f'use_sim_time:={"true" if self.use_sim_time else "false"}']
        if 'input_reliability' not in self.params:  # lock step must not lose a sample
            cmd += ['-p', 'input_reliability:=reliable']
        if 'diagnostics_rate_hz' not in self.params:  # lock step waits for each tick's /diagnostics
            cmd += ['-p', 'diagnostics_rate_hz:=10000.0']
        for k, v in self.params.items():
            cmd += ['-p', f'{k}:={_yaml_value(v)}']
        if self.namespace != '/':
            cmd += ['-r', f'__ns:={self.namespace}']
        return cmd + self.extra_ros_args

    def env(self) -> dict[str, str]:
        root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
        # ROS_AUTOMATIC_DISCOVERY_RANGE keeps an rclpy (Jazzy) simulator on localhost too
        return dict(os.environ, ROS_DOMAIN_ID=str(self.domain_id), MULTISTRING_SIM_DDS_LOOPBACK='1',
                    ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', PYTHONFAULTHANDLER='1',  # stop_process's stacks
                    PYTHONPATH=root + os.pathsep + os.environ.get('PYTHONPATH', ''))

    def start(self) -> SimulatorProcess:
        """Start the process and wait until it matches the harness; on failure nothing is left running."""
        try:
            return self._start()
        except BaseException:
            self.stop()
            raise

    def _start(self) -> SimulatorProcess:
        from .ros.transport_dds import DdsNode
        _compile_physics_once()  # the process then loads numba's disk cache instead of compiling
        # fast_acks: the lock step waits for the simulator's acknowledgements before each /clock
        self._node = DdsNode('sim_test_harness', self.namespace, domain_id=self.domain_id, loopback=True,
                             fast_acks=True)
        n = self._node
        self.pub_accel = n.create_publisher('geometry_msgs/msg/AccelStamped', 'support/accel')
        self.pub_imu = n.create_publisher('sensor_msgs/msg/Imu', 'support/imu')
        self.pub_clock = n.create_publisher('rosgraph_msgs/msg/Clock', '/clock', 10)
        # a deep reader history: a harness that falls behind (a loaded machine, a bag played at 2x with
        # no lock step) must still see every tick -- with rclpy's default depth 10 a /diagnostics carrying
        # the only event was overwritten before it was taken
        depth = self.READER_DEPTH
        readers = {
            'mass/pose': ('geometry_msgs/msg/PoseStamped', self._on_pose),
            'mass/twist': ('geometry_msgs/msg/TwistStamped', self._on_twist),
            'strings/state': ('sensor_msgs/msg/JointState', self._on_state),
            'stability/margin': ('std_msgs/msg/Float64', self._on_margin),
            'markers': ('visualization_msgs/msg/MarkerArray', self._on_markers),
            '/diagnostics': ('diagnostic_msgs/msg/DiagnosticArray', self._on_diag),
        }
        self._subs = [n.create_subscription(readers[t][0], t, readers[t][1], depth) for t in self.output_topics]
        self.pub_winch_command = n.create_publisher(JOINT_STATE, 'winch/command')
        self.pub_winch_brake = n.create_publisher(JOINT_STATE, 'winch/brake')
        if self.winch_names:
            self._subs.append(n.create_subscription(JOINT_STATE, 'winch/state', self._on_winches, depth))
        self.proc = subprocess.Popen(self.command(), env=self.env(), stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + self.start_timeout_s
        while not self._matched():
            if self.proc.poll() is not None:
                raise SimulatorTimeoutError(f'the simulator exited with code {self.proc.returncode}: '
                                       f'{self.proc.stderr.read() if self.proc.stderr else ""}')
            if time.monotonic() > deadline:
                raise SimulatorTimeoutError(f'the simulator did not match the harness within {self.start_timeout_s} s'
                                       + self._stderr_tail())
            n.spin_some(0.02)
        return self

    def _matched(self) -> bool:
        if self.pub_accel.matched_count() < 1 or self.pub_imu.matched_count() < 1 or (
                self.use_sim_time and self.pub_clock.matched_count() < 1):
            return False
        if self.winch_names and (self.pub_winch_command.matched_count() < 1
                                 or self.pub_winch_brake.matched_count() < 1):
            return False
        from .ros.transport_dds import matched_count
        return all(matched_count(s.reader) >= 1 for s in self._subs)

    def input_subscriber_count(self) -> int:
        """How many readers (the simulator, a recorder, ...) match the harness's ``support/accel``."""
        return int(self.pub_accel.matched_count())

    def spin(self, duration_s: float) -> None:
        """Receive for ``duration_s`` (outputs land in :attr:`ticks`) without publishing anything."""
        self._node.spin_some(duration_s)

    def stop(self, sig: int = signal.SIGINT, timeout_s: float = 10.0) -> int:
        """Stop the process (SIGINT by default); its exit code."""
        rc = 0
        if self.proc is not None and self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                rc = self.proc.wait(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                rc = self.proc.wait()
        elif self.proc is not None:
            rc = self.proc.returncode
        if self._node is not None:
            self._node.destroy()
            self._node = None
        if self._own_domain:
            release_domain_id(self.domain_id)
        return rc

    def stderr(self) -> str:
        if self.proc is None or self.proc.poll() is None or self.proc.stderr is None:
            return ''
        return self.proc.stderr.read()

    def _stderr_tail(self) -> str:
        if self.proc is not None and self.proc.poll() is not None and self.proc.stderr is not None:
            return '\n' + self.proc.stderr.read()[-2000:]
        return ''

    def __enter__(self) -> SimulatorProcess:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # -- recording --------------------------------------------------------------------------------
    def _tick(self, t_ns: int) -> Tick:
        tk = self.ticks.get(t_ns)
        if tk is None:
            tk = self.ticks[t_ns] = Tick(t_ns)
        return tk

    def _on_pose(self, m: Any) -> None:
        t = stamp_ns(m.header.stamp)
        tk = self._tick(t)
        tk.pose = m
        if self._margins_without_pose:
            tk.margin = self._margins_without_pose.popleft()
        else:
            self._poses_without_margin.append(t)

    def _on_twist(self, m: Any) -> None:
        self._tick(stamp_ns(m.header.stamp)).twist = m

    def _on_state(self, m: Any) -> None:
        self._tick(stamp_ns(m.header.stamp)).state = m

    def _on_margin(self, m: Any) -> None:  # the margin of the oldest pose still without one
        if self._poses_without_margin:
            self._tick(self._poses_without_margin.popleft()).margin = float(m.data)
        else:
            self._margins_without_pose.append(float(m.data))

    def _on_markers(self, m: Any) -> None:
        if m.markers:
            self._tick(stamp_ns(m.markers[0].header.stamp)).markers = m

    def _on_diag(self, m: Any) -> None:
        self._tick(stamp_ns(m.header.stamp)).diagnostics = m

    def _on_winches(self, m: Any) -> None:
        self._tick(stamp_ns(m.header.stamp)).winches = m

    # -- inputs -----------------------------------------------------------------------------------
    def _stamp(self, t_ns: int, frame_id: str | None) -> Any:
        H = self._node.msg_type('std_msgs/msg/Header')
        return H(stamp=self._node.time_msg(t_ns), frame_id=self.frame_id if frame_id is None else frame_id)

    def accel_message(self, t_s: float, linear: Sequence[float] = (0.0, 0.0, 0.0),
                      angular: Sequence[float] = (0.0, 0.0, 0.0), frame_id: str | None = None) -> Any:
        """The ``support/accel`` sample :meth:`publish_accel` sends (to send later: set its
        ``header.stamp`` then ``pub_accel.publish`` it, as a latency measurement does)."""
        n = self._node
        A, Ac, V = (n.msg_type(t) for t in ('geometry_msgs/msg/AccelStamped', 'geometry_msgs/msg/Accel',
                                            'geometry_msgs/msg/Vector3'))
        return A(header=self._stamp(round(t_s * 1e9), frame_id), accel=Ac(
            linear=V(x=float(linear[0]), y=float(linear[1]), z=float(linear[2])),
            angular=V(x=float(angular[0]), y=float(angular[1]), z=float(angular[2]))))

    def publish_accel(self, t_s: float, linear: Sequence[float] = (0.0, 0.0, 0.0),
                      angular: Sequence[float] = (0.0, 0.0, 0.0), frame_id: str | None = None) -> None:
        """One ``support/accel`` sample stamped ``t_s`` (kinematic acceleration, support frame)."""
        self.pub_accel.publish(self.accel_message(t_s, linear, angular, frame_id))

    def imu_message(self, t_s: float, specific_force: Sequence[float], angular_velocity: Sequence[float] = (0, 0, 0),
                    orientation_xyzw: Sequence[float] | None = None, frame_id: str | None = None) -> Any:
        """The ``support/imu`` sample :meth:`publish_imu` sends (see :meth:`accel_message`)."""
        n = self._node
        Imu, V, Q = (n.msg_type(t) for t in ('sensor_msgs/msg/Imu', 'geometry_msgs/msg/Vector3',
                                             'geometry_msgs/msg/Quaternion'))
        q = orientation_xyzw
        return Imu(
            header=self._stamp(round(t_s * 1e9), frame_id),
            orientation=Q(x=float(q[0]), y=float(q[1]), z=float(q[2]), w=float(q[3])) if q else Q(w=1.0),
            orientation_covariance=[0.0] * 9 if q else [-1.0] + [0.0] * 8,
            angular_velocity=V(x=float(angular_velocity[0]), y=float(angular_velocity[1]),
                               z=float(angular_velocity[2])),
            linear_acceleration=V(x=float(specific_force[0]), y=float(specific_force[1]),
                                  z=float(specific_force[2])))

    def publish_imu(self, t_s: float, specific_force: Sequence[float], angular_velocity: Sequence[float] = (0, 0, 0),
                    orientation_xyzw: Sequence[float] | None = None, frame_id: str | None = None) -> None:
        """One ``support/imu`` sample (specific force, +g up at rest; orientation optional)."""
        self.pub_imu.publish(self.imu_message(t_s, specific_force, angular_velocity, orientation_xyzw, frame_id))

    def _joint_state(self, names: Sequence[str], velocity: Sequence[float], stamp_s: float | None) -> Any:
        JS = self._node.msg_type(JOINT_STATE)
        H = self._node.msg_type('std_msgs/msg/Header')
        t_ns = self.clock_ns if stamp_s is None else round(stamp_s * 1e9)
        return JS(header=H(stamp=self._node.time_msg(t_ns), frame_id=''), name=[str(n) for n in names],
                  velocity=[float(v) for v in velocity])

    def publish_winch_command(self, speeds_mps: Mapping[str, float], stamp_s: float | None = None) -> None:
        """One ``winch/command``: line speed m/s by winch name (payout positive), stamped ``stamp_s``
        (None: the harness's clock).  Acknowledged by the simulator before the next ``/clock``."""
        self.pub_winch_command.publish(self._joint_state(list(speeds_mps), list(speeds_mps.values()), stamp_s))

    def publish_winch_brake(self, names: Sequence[str], stamp_s: float | None = None) -> None:
        """One ``winch/brake`` for the named winches."""
        self.pub_winch_brake.publish(self._joint_state(names, [], stamp_s))

    def publish_clock(self, t_ns: int) -> None:
        C = self._node.msg_type('rosgraph_msgs/msg/Clock')
        self.pub_clock.publish(C(clock=self._node.time_msg(t_ns)))
        self.clock_ns = t_ns

    # -- stepping ---------------------------------------------------------------------------------
    def wait_for(self, predicate: Callable[[], bool], what: str, timeout_s: float | None = None) -> None:
        """Receive until ``predicate()`` holds; :class:`SimulatorTimeoutError` naming ``what`` after
        ``timeout_s`` (default ``step_timeout_s``) or as soon as the simulator process exits."""
        deadline = time.monotonic() + (self.step_timeout_s if timeout_s is None else timeout_s)
        while not predicate():
            if self.proc is not None and self.proc.poll() is not None:
                raise SimulatorTimeoutError(f'the simulator exited (code {self.proc.returncode}) while waiting for '
                                       f'{what}' + self._stderr_tail())
            if time.monotonic() > deadline:
                raise SimulatorTimeoutError(f'no {what} within {timeout_s or self.step_timeout_s} s')
            self._node.spin_some(0.002)

    def step_to(self, t_ns: int) -> Tick:
        """Publish ``/clock`` = ``t_ns`` and wait for the simulator's tick stamped there: its
        ``/diagnostics`` and, once the simulation runs, its pose, twist, strings and margin.

        The node reads ``/clock`` BEST_EFFORT (as rclpy does): while waiting, the same time is
        published again every 50 ms, which cannot fire a timer twice but covers a lost sample.
        The input samples published before are first acknowledged by the simulator's (reliable)
        readers: each topic has its own reader, and a ``/clock`` arriving before the input it
        follows would tick without it."""
        pubs = (self.pub_accel, self.pub_imu) + ((self.pub_winch_command, self.pub_winch_brake)
                                                 if self.winch_names else ())
        for pub in pubs:
            if not pub.wait_for_acks(self.step_timeout_s):
                raise SimulatorTimeoutError(f'the simulator did not acknowledge {pub.topic} within '
                                            f'{self.step_timeout_s} s' + self._stderr_tail())
        self.publish_clock(t_ns)
        if t_ns % self.period_ns:
            return self._tick(t_ns)
        last = [time.monotonic()]

        def arrived() -> bool:
            tick = self.ticks.get(t_ns)
            if tick is not None and tick.diagnostics is not None and (
                    'sim_time_s' not in tick.values  # waiting or failed: /diagnostics is all there is
                    or None not in (tick.pose, tick.twist, tick.state, tick.margin)
                    and (tick.winches is not None or not self.winch_names)):
                return True  # each topic has its own reader: /diagnostics may come before the pose
            if time.monotonic() - last[0] > 0.05:
                self.publish_clock(t_ns)
                last[0] = time.monotonic()
            return False
        self.wait_for(arrived, f'/diagnostics stamped {t_ns} ns')
        return self.ticks[t_ns]

    def run(self, publish_input: Callable[[float], None] | None, until_s: float, *,
            from_s: float = 0.0) -> list[Tick]:
        """Lock-step from ``from_s`` to ``until_s``: before ``/clock`` = t_k it publishes the input
        sample for t_(k+1) (``publish_input(t_s)``; None publishes nothing), then waits for tick k.
        Starting at 0 it first publishes the samples for 0 and t_1.  Continuing a run
        (``from_s`` = the previous ``until_s``) picks up where it stopped."""
        p = self.period_ns
        k0 = round(from_s * 1e9 / p)
        k1 = round(until_s * 1e9 / p)
        if publish_input is not None and k0 == 0:
            publish_input(0.0)
            publish_input(p * 1e-9)
        out = []
        for k in range(k0 + 1, k1 + 1):
            if publish_input is not None:
                publish_input((k + 1) * p * 1e-9)
            out.append(self.step_to(k * p))
        return out

    def run_accel(self, accel: Callable[[float], Sequence[float]], until_s: float, from_s: float = 0.0,
                  angular: Callable[[float], Sequence[float]] | None = None) -> list[Tick]:
        """``run`` with ``support/accel`` samples ``accel(t_s)`` (m/s^2, support frame)."""
        def pub(t_s: float) -> None:
            self.publish_accel(t_s, accel(t_s), angular(t_s) if angular else (0.0, 0.0, 0.0))
        return self.run(pub, until_s, from_s=from_s)

    def outputs(self) -> list[Tick]:
        """Every tick recorded so far, in stamp order."""
        return [self.ticks[k] for k in sorted(self.ticks)]

    def last_diagnostics(self) -> Tick:
        with_diag = [t for t in self.outputs() if t.diagnostics is not None]
        if not with_diag:
            raise SimulatorTimeoutError('no /diagnostics received yet')
        return with_diag[-1]


_physics_compiled = False


def _compile_physics_once() -> None:
    """Compile the physics into numba's disk cache here, once per test process, before a simulator
    process starts: uncached, its start-up compile (30-40 s) would outlast ``start_timeout_s``
    after every edit of ``physics/``; cached, the process loads it in well under a second."""
    global _physics_compiled
    if not _physics_compiled:
        from .app.offline import load_network
        from .physics import jit, simulation  # noqa: F401 - simulation registers the kernel's warm-up
        load_network()  # and the network's core (the davit, a body, water): a node compiling it would time out
        jit.warm_up()
        _physics_compiled = True


@contextlib.contextmanager
def running_simulator(params: Mapping[str, Any] | None = None, **kwargs: Any) -> Iterator[SimulatorProcess]:
    """``with running_simulator({...}) as sim:`` -- see :class:`SimulatorProcess`."""
    sim = SimulatorProcess(params, **kwargs)
    with sim:
        yield sim


try:  # the pytest fixtures (only when pytest is there)
    import pytest

    @pytest.fixture
    def simulator_params() -> dict[str, Any]:
        """Parameters of the ``simulator`` fixture: override this fixture in your test module."""
        return {}

    @pytest.fixture
    def simulator_domain_id() -> int:
        """ROS_DOMAIN_ID of the ``simulator`` fixture (``MULTISTRING_SIM_TEST_DOMAIN``, else one that no
        other live process on this host holds: :func:`allocate_domain_id`)."""
        raw = os.environ.get('MULTISTRING_SIM_TEST_DOMAIN')
        return int(raw) if raw else allocate_domain_id()

    @pytest.fixture
    def simulator(simulator_params: dict[str, Any], simulator_domain_id: int) -> Iterator[SimulatorProcess]:
        """A running simulator (sim time, private domain), stopped after the test.

        Use it with ``from multistring_sim.testing import simulator, simulator_params,
        simulator_domain_id`` in a ``conftest.py`` or test module, and override
        ``simulator_params`` / ``simulator_domain_id`` there."""
        with running_simulator(simulator_params, domain_id=simulator_domain_id) as sim:
            yield sim
except ImportError:  # pragma: no cover
    pass
