"""The core against MuJoCo on the same cases, in one process (issue 11 item 5).

    python bench/bench_vs_mujoco.py [--duration 20] [--quick] [--repeat 3] [--events 10] [--json]

Needs the ``bench`` extra (``pip install mujoco``).  Cases (the core's own scenarios; MuJoCo's model
is built from the core's geometry, so anchors, rest lengths and initial state are the same numbers):

1. free V: two rigid strings, alpha 10 deg, drop 1 m, 1 kg, restitution 0, released from rest at
   18 deg (``bench_core_cliffs.py`` case 1); fixed support.  Exact reference: the closed form
   (``analysis.closed_forms.pendulum_time_between_inclinations_s``: each swing is a simple
   pendulum of length l = drop / cos(alpha) from inclination alpha to alpha + delta and back; a
   plastic switch scales the speed by cos(2 alpha); delta follows from energy).
2. driven V: the same V at rest, support acceleration (2.5 sin(pi t), 0, 0) m/s^2
   (``bench_physics.py`` case (b)).  Reference: the core at rtol = atol = 2.5e-14 (no closed form).
3. rigid four-string ramp: ``config/thesis_four_string_ramp.yaml`` (H 2 m, L_front 2 m, L_side
   1 m, 1 kg, support acceleration (2t, -4t, 0) m/s^2).  Reference: closed forms, s3 slack at
   g/16 (eq. 3.9), s2 and s4 slack at g/8 (the statics of the three strings left); any later
   event (none in 20 s: the load then swings on s1) from the core at rtol = atol = 2.5e-14.

The core runs at its default tolerance (rtol = atol = 1e-13) through the public API
(``Simulation.advance_to`` in one call), whatever stepper it has at run time (``--stepper``,
default auto: the compiled kernel where the support motion has a compiled form, so the driven V
uses the ``sine`` profile).

MuJoCo: the load is a 1 kg point mass on three slide joints; each string a spatial tendon from an
anchor site to the load's site with a length limit (``limited="true" range="0 L"``), slack below L;
limit solver ``solreflimit="2dt 1"`` (time constant two steps, the stiffest MuJoCo keeps stable:
2 ms at dt 1e-3; critically damped) and ``solimplimit="0.99 0.999 0.001"``, which keeps the
stretch of every string to about a millimetre at dt 1e-3 (an impact's penetration: the time
constant cannot go below 2 dt) and a tenth of that at dt 1e-4, with the fixed and the
slider-driven support (printed).  Default integrator (semi-implicit Euler; ``--integrator`` for
another) and solver (Newton).  The stepping runs in C through ``mujoco.rollout`` (no Python per
step; here within ~10 % of ``mj_step``'s own C loop, a Python loop over ``mj_step`` costs ~30 %
more), with a tendon-length and a clock sensor.  Events: sign changes of (tendon length - L)
between steps (- to + taut/impact, + to - slack), times by linear interpolation, at dt 1e-3 and
at dt 1e-4 (with its own stiffer limit: MuJoCo converging to the rigid string).
The support is driven two ways: ``mocap`` (a mocap body whose position is set to the exact x(t)
before every step: the constraint sees no support velocity) and ``slider`` (a 1e6 kg body on x and
y slide joints pushed by qfrc_applied = M a(t): prescribed acceleration, the 1 kg load's reaction
changes it by 1e-6 of itself).

Event error: the largest |t - t_ref| over the first ``--events`` reference events that are
resolvable (>= 50 ms after the previous event of the same string and kind), each matched to the
nearest event of the same string and kind of the code under test.  Speed: simulated s per CPU s
(``time.process_time``), best of ``--repeat`` runs after a warm-up run (numba compilation, caches).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from multistring_sim.analysis.closed_forms import pendulum_time_between_inclinations_s
from multistring_sim.config import load_scenario, scenario_from_mapping
from multistring_sim.motion.profiles import build_support
from multistring_sim.physics import geometry
from multistring_sim.physics.kinematics import STANDARD_GRAVITY_MPS2
from multistring_sim.physics.model import Event, EventKind, RigidStrings, Scenario
from multistring_sim.physics.simulation import STEPPERS, IntegratorSettings, Simulation

ROOT = Path(__file__).resolve().parents[1]
G = STANDARD_GRAVITY_MPS2
CORE_TOL = 1e-13
REFERENCE_TOL = 2.5e-14  # DOP853's floor is rtol 2.2e-14
MIN_GAP_S = 0.05
SOLREF_STEPS = 2.0  # solreflimit's time constant in steps: MuJoCo's stiffest stable setting
SOLIMP = '0.99 0.999 0.001'
SUPPORT_MASS_KG = 1e6
INTEGRATORS = ('Euler', 'implicitfast', 'implicit', 'RK4')
DRIVEN_AMP_MPS2, DRIVEN_PERIOD_S = 2.5, 2.0
RAMP_RATE_MPS3 = (2.0, -4.0, 0.0)

# An event as data: (t_s, 'taut' | 'slack', string name).
Ev = tuple[float, str, str]


@dataclasses.dataclass(frozen=True)
class Case:
    name: str
    build: Callable[[float, str], Simulation]  # (tolerance, stepper) -> a fresh core simulation
    # support kinematics in the world frame, vectorised over t: (position (n, 3), acceleration (n, 3)),
    # or None for a fixed support
    support: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]] | None
    reference: Callable[[float, str], list[Ev]]  # (duration, stepper) -> exact reference events
    reference_text: str


def _core_events(events: Sequence[Event]) -> list[Ev]:
    out: list[Ev] = []
    for e in events:
        if e.kind in (EventKind.IMPACT, EventKind.TAUT):
            out.append((float(e.t_s), 'taut', str(e.string)))
        elif e.kind is EventKind.SLACK:
            out.append((float(e.t_s), 'slack', str(e.string)))
    return out


# --------------------------------------------------------------------------- the cases

def _free_v(tol: float, stepper: str) -> Simulation:
    cfg = scenario_from_mapping({'geometry': {'preset': 'two_string', 'alpha_deg': 10.0, 'drop_m': 1.0},
                                 'mass_kg': 1.0, 'strings': {'model': 'rigid', 'restitution': 0.0},
                                 'initial': {'swing_angle_deg': 18.0}})
    return Simulation(cfg.scenario, cfg.motion, IntegratorSettings(rtol=tol, atol=tol, stepper=stepper))


def _free_v_exact(duration_s: float, _stepper: str = 'auto') -> list[Ev]:
    """Switch times of the plastic free V in closed form (first impact on s1; the strings alternate).

    Listed while the swings last at least MIN_GAP_S: the shorter ones that follow (~150 of them
    until rest at ~19.55 s) are never compared, and the closed form loses digits on tiny swings.
    """
    a, theta0 = math.radians(10.0), math.radians(18.0)
    ell = 1.0 / math.cos(a)
    t = pendulum_time_between_inclinations_s(a, a + theta0, ell, G)
    u = math.sqrt(2.0 * G * ell * 2.0 * math.sin(a + theta0 / 2.0) * math.sin(theta0 / 2.0))
    taut, slack = 's1', 's2'
    out: list[Ev] = []
    for _ in range(10_000):
        if t > duration_s:
            break
        out += [(t, 'taut', taut), (t, 'slack', slack)]
        u *= math.cos(2.0 * a)
        w = u * u / (2.0 * G * ell)  # cos(alpha) - cos(alpha + delta)
        delta = math.acos(math.cos(a) - w) - a
        half = 2.0 * pendulum_time_between_inclinations_s(a, a + delta, ell, G)
        if half < MIN_GAP_S:  # only shorter swings follow (none is compared; see ``compared``)
            break
        t += half
        taut, slack = slack, taut
    return out


def _driven_v(tol: float, stepper: str) -> Simulation:
    motion = build_support({'profile': 'sine', 'amplitude_mps2': [DRIVEN_AMP_MPS2, 0.0, 0.0],
                            'period_s': DRIVEN_PERIOD_S}, G)  # a profile with a compiled form
    scen = Scenario(geometry.two_string(10.0, 1.0), 1.0, RigidStrings(0.0))
    return Simulation(scen, motion, IntegratorSettings(rtol=tol, atol=tol, stepper=stepper))


def _driven_v_support(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """x'' = A sin(w t) from rest at the origin: x = A / w (t - sin(w t) / w)."""
    w = 2 * math.pi / DRIVEN_PERIOD_S
    pos, acc = np.zeros((t.size, 3)), np.zeros((t.size, 3))
    pos[:, 0] = DRIVEN_AMP_MPS2 / w * (t - np.sin(w * t) / w)
    acc[:, 0] = DRIVEN_AMP_MPS2 * np.sin(w * t)
    return pos, acc


def _ramp(tol: float, stepper: str) -> Simulation:
    cfg = load_scenario(ROOT / 'config' / 'thesis_four_string_ramp.yaml')
    return Simulation(cfg.scenario, cfg.motion, dataclasses.replace(cfg.settings, rtol=tol, atol=tol,
                                                                        stepper=stepper))


def _ramp_support(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """x'' = rate t from rest at the origin: x = rate t^3 / 6."""
    rate = np.array(RAMP_RATE_MPS3)
    return np.outer(t ** 3 / 6.0, rate), np.outer(t, rate)


def _core_reference(build: Callable[[float, str], Simulation]) -> Callable[[float, str], list[Ev]]:
    def ref(duration_s: float, stepper: str) -> list[Ev]:
        return _core_events(build(REFERENCE_TOL, stepper).advance_to(duration_s).events)
    return ref


def _ramp_reference(duration_s: float, stepper: str) -> list[Ev]:
    """The ramp's slack times in closed form; the core at REFERENCE_TOL for anything after them.

    s3: eq. (3.9), T3 = 0 at 8 t = g / H (H = 2 m, rates 2 and 4 m/s^3): t = g / 16.  Then s1, s2,
    s4 hold the load at rest, a determinate statics: with tau_i = T_i / L and d_i = anchor_i - load,
    sum tau_i d_i = m (2t, -4t, g) gives tau_2 = tau_4 = (g/2 - 4t) / 2, zero at t = g / 8.
    """
    closed = {('slack', 's3'): G / 16.0, ('slack', 's2'): G / 8.0, ('slack', 's4'): G / 8.0}
    out: list[Ev] = []
    for t, k, s in _core_reference(_ramp)(duration_s, stepper):
        out.append((closed.pop((k, s), t), k, s))  # each closed form replaces the first such event
    return out


CASES = (
    Case('free V', _free_v, None, _free_v_exact, 'closed form (elliptic integrals)'),
    Case('driven V', _driven_v, _driven_v_support, _core_reference(_driven_v),
         f'core at rtol {REFERENCE_TOL:g}'),
    Case('rigid four-string ramp', _ramp, _ramp_support, _ramp_reference,
         f'closed forms (s3 slack at g/16, eq. 3.9; s2, s4 at g/8, three-string statics); '
         f'anything later: core at rtol {REFERENCE_TOL:g}'),
)


# --------------------------------------------------------------------------- MuJoCo

def _xyz(v: Sequence[float]) -> str:
    """A 3-vector as MJCF text, every digit kept (repr of a float round-trips)."""
    return ' '.join(repr(float(c)) for c in v)


def mjcf(sim: Simulation, dt_s: float, drive: str, integrator: str = 'Euler') -> str:
    """The case as MJCF: anchors on the support (world, mocap or slider body), the load on three slides."""
    geo = sim.scenario.geometry
    x0 = _xyz(sim.state_vector()[:3])
    g = _xyz(sim.motion.state(0.0).gravity_mps2)
    anchors = ''.join(f'<site name="a_{s.name}" pos="{_xyz(s.anchor_m)}"/>' for s in geo.strings)
    if drive == 'fixed':
        support = anchors
    elif drive == 'mocap':
        support = f'<body name="support" mocap="true">{anchors}</body>'
    elif drive == 'slider':
        support = (f'<body name="support"><joint name="sx" type="slide" axis="1 0 0"/>'
                   f'<joint name="sy" type="slide" axis="0 1 0"/>'
                   f'<inertial pos="0 0 0" mass="{SUPPORT_MASS_KG!r}" diaginertia="1 1 1"/>{anchors}</body>')
    else:
        raise ValueError(f'drive {drive!r}: expected fixed, mocap or slider')
    tendons = ''.join(
        f'<spatial name="{s.name}" limited="true" range="0 {float(s.rest_length_m)!r}" '
        f'solreflimit="{SOLREF_STEPS * dt_s!r} 1" solimplimit="{SOLIMP}">'
        f'<site site="a_{s.name}"/><site site="load"/></spatial>' for s in geo.strings)
    sensors = '<clock/>' + ''.join(f'<tendonpos tendon="{s.name}"/>' for s in geo.strings)
    return (f'<mujoco><option timestep="{dt_s!r}" gravity="{g}" integrator="{integrator}"/>'
            f'<worldbody>{support}'
            f'<body name="load" pos="{x0}">'
            f'<joint type="slide" axis="1 0 0"/><joint type="slide" axis="0 1 0"/><joint type="slide" axis="0 0 1"/>'
            f'<inertial pos="0 0 0" mass="{float(sim.scenario.mass_kg)!r}" diaginertia="1e-6 1e-6 1e-6"/>'
            f'<site name="load"/></body></worldbody>'
            f'<tendon>{tendons}</tendon><sensor>{sensors}</sensor></mujoco>')


@dataclasses.dataclass
class MujocoRun:
    cpu_s: float
    events: list[Ev]
    max_stretch_m: float


def run_mujoco(case: Case, dt_s: float, drive: str, duration_s: float, integrator: str = 'Euler') -> MujocoRun:
    import mujoco
    from mujoco import rollout

    sim = case.build(CORE_TOL, 'auto')  # its geometry and initial state only
    names = sim.scenario.geometry.names
    lengths = sim.scenario.geometry.rest_lengths_m
    model = mujoco.MjModel.from_xml_string(mjcf(sim, dt_s, drive, integrator))
    data = mujoco.MjData(model)
    data.qvel[-3:] = sim.state_vector()[3:]  # the load's slides are the last three dofs
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state0 = np.empty(mujoco.mj_stateSize(model, int(spec)))
    mujoco.mj_getState(model, data, state0, int(spec))
    nstep = int(round(duration_s / dt_s))
    t0 = time.process_time()
    t = np.arange(nstep) * dt_s  # the time at the start of each step
    if drive == 'mocap':
        assert case.support is not None
        control, control_spec = case.support(t)[0], int(mujoco.mjtState.mjSTATE_MOCAP_POS)
    elif drive == 'slider':
        assert case.support is not None
        acc = case.support(t)[1]
        if np.any(acc[:, 2] != 0.0):  # a z slide would also carry the support's weight: not built
            raise ValueError(f'{case.name}: the slider drive has x and y slides only, the support moves in z')
        control = np.zeros((nstep, model.nv))
        control[:, :2] = SUPPORT_MASS_KG * acc[:, :2]  # the support's dofs come first
        control_spec = int(mujoco.mjtState.mjSTATE_QFRC_APPLIED)
    else:
        control, control_spec = None, int(mujoco.mjtState.mjSTATE_CTRL)
    _state, sensor = rollout.rollout(model, data, state0, control, control_spec=control_spec, nstep=nstep)
    sensor = sensor[0]  # rows: the sensors at the start of each step: clock, then the tendon lengths
    ts, gap = sensor[:, 0], sensor[:, 1:] - lengths
    events: list[Ev] = []
    for j, name in enumerate(names):
        g0, g1 = gap[:-1, j], gap[1:, j]
        for k in np.nonzero((g0 < 0.0) != (g1 < 0.0))[0]:
            tc = ts[k] + (ts[k + 1] - ts[k]) * g0[k] / (g0[k] - g1[k])
            events.append((float(tc), 'taut' if g1[k] >= 0.0 else 'slack', name))
    cpu = time.process_time() - t0
    if not np.allclose(ts, t, rtol=0.0, atol=1e-9):
        raise RuntimeError('MuJoCo sensor rows are not at the start of each step (rollout changed?)')
    return MujocoRun(cpu, sorted(events), float(np.max(gap)))


# --------------------------------------------------------------------------- comparison

def compared(reference: list[Ev], n: int) -> list[Ev]:
    """The first ``n`` resolvable reference events (>= MIN_GAP_S after the last of the same string, kind)."""
    last: dict[tuple[str, str], float] = {}
    out: list[Ev] = []
    for t, kind, string in reference:
        if t - last.get((kind, string), -math.inf) >= MIN_GAP_S and len(out) < n:
            out.append((t, kind, string))
        last[(kind, string)] = t
    return out


def event_error_s(events: list[Ev], targets: list[Ev]) -> float:
    worst = 0.0
    for t, kind, string in targets:
        same = [te for te, k, s in events if k == kind and s == string]
        worst = max(worst, min((abs(te - t) for te in same), default=math.inf))
    return worst


def _best_cpu(fn: Callable[[], float], repeat: int) -> float:
    return min(fn() for _ in range(repeat))


def bench(duration_s: float, repeat: int, n_events: int, integrator: str = 'Euler',
          stepper: str = 'auto') -> list[dict[str, object]]:
    import mujoco
    rows: list[dict[str, object]] = []
    for case in CASES:
        case.build(CORE_TOL, stepper).advance_to(duration_s)  # warm-up: compilation, caches
        out: list[Ev] = []

        def core_cpu(case: Case = case, out: list[Ev] = out) -> float:
            sim = case.build(CORE_TOL, stepper)
            t0 = time.process_time()
            events = sim.advance_to(duration_s).events
            cpu = time.process_time() - t0
            out[:] = _core_events(events)
            return cpu

        cpu_core = _best_cpu(core_cpu, repeat)
        reference = case.reference(duration_s, stepper)
        targets = compared(reference, n_events)
        core_err = event_error_s(out, targets)
        for drive in (('fixed',) if case.support is None else ('mocap', 'slider')):
            run_mujoco(case, 1e-3, drive, min(duration_s, 1.0), integrator)  # warm-up
            runs = {dt: min((run_mujoco(case, dt, drive, duration_s, integrator) for _ in range(repeat)),
                            key=lambda r: r.cpu_s) for dt in (1e-3, 1e-4)}
            fast, fine = runs[1e-3], runs[1e-4]
            rows.append({
                'case': case.name, 'drive': drive, 'duration_s': duration_s, 'reference': case.reference_text,
                'events_compared': len(targets), 'reference_events': len(reference),
                'core_sim_s_per_cpu_s': duration_s / cpu_core, 'core_event_error_s': core_err,
                'core_events': len(out),
                'mujoco_sim_s_per_cpu_s': duration_s / fast.cpu_s, 'mujoco_event_error_s': event_error_s(
                    fast.events, targets), 'mujoco_events': len(fast.events),
                'mujoco_max_stretch_m': fast.max_stretch_m, 'mujoco_1e-4_max_stretch_m': fine.max_stretch_m,
                'mujoco_1e-4_sim_s_per_cpu_s': duration_s / fine.cpu_s,
                'mujoco_1e-4_event_error_s': event_error_s(fine.events, targets),
                'mujoco_1e-4_events': len(fine.events),
                'ratio_core_over_mujoco': fast.cpu_s / cpu_core, 'mujoco_version': mujoco.__version__,
                'mujoco_integrator': integrator, 'core_stepper': stepper,
            })
    return rows


def _loadavg() -> str:
    try:
        return Path('/proc/loadavg').read_text().strip()
    except OSError:
        return 'n/a'


def main(argv: Sequence[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--duration', type=float, default=20.0, help='simulated s of every case (default 20)')
    p.add_argument('--quick', action='store_true', help='2 s, one run each (the smoke test)')
    p.add_argument('--repeat', type=int, default=3, help='runs per measurement, the fastest counts (default 3)')
    p.add_argument('--events', type=int, default=10, help='reference events compared per case (default 10)')
    p.add_argument('--integrator', choices=INTEGRATORS, default='Euler',
                   help="MuJoCo's integrator (default Euler: semi-implicit, MuJoCo's default)")
    p.add_argument('--stepper', choices=STEPPERS, default='auto',
                   help="the core's IntegratorSettings.stepper (default auto: the compiled kernel where it applies)")
    p.add_argument('--json', action='store_true', help='print the rows as one JSON list instead of the table')
    args = p.parse_args(argv)
    if not (math.isfinite(args.duration) and 0.0 < args.duration <= 3600.0):
        p.error(f'--duration {args.duration}: expected a number of seconds in (0, 3600]')
    if not 1 <= args.repeat <= 100 or not 1 <= args.events <= 10_000:
        p.error('--repeat must be in [1, 100] and --events in [1, 10000]')
    duration, repeat = (2.0, 1) if args.quick else (args.duration, args.repeat)
    try:
        import mujoco
    except ImportError:
        p.exit(2, 'bench_vs_mujoco: needs MuJoCo (pip install mujoco, or the bench extra: pip install .[bench])\n')
    load_before = _loadavg()
    rows = bench(duration, repeat, args.events, args.integrator, args.stepper)
    if args.json:
        print(json.dumps(rows))
        return
    print(f'MuJoCo {mujoco.__version__}; core stepper {args.stepper}; {duration:g} simulated s per case; '
          f'best of {repeat}; '
          f'load average before: {load_before}, after: {_loadavg()}')
    print(f'MuJoCo strings: spatial tendons, limit range [0, L], solreflimit "{SOLREF_STEPS:g} dt 1", '
          f'solimplimit "{SOLIMP}", integrator {args.integrator}, solver Newton, stepped by mujoco.rollout; '
          f'drives: fixed (anchors on the world), mocap (body position set to x(t) each step), '
          f'slider ({SUPPORT_MASS_KG:g} kg body on x/y slides pushed by M a(t))')
    head = ('case', 'drive', 'core sim-s/CPU-s', 'mujoco dt 1e-3 sim-s/CPU-s', 'ratio', 'core event error',
            'mujoco event error', 'mujoco dt 1e-4 (speed, event error)', 'max stretch dt 1e-3, 1e-4',
            'events ref/core/mj')
    print(' | '.join(head))
    for r in rows:
        print(f"{r['case']} | {r['drive']} | {r['core_sim_s_per_cpu_s']:.0f} | {r['mujoco_sim_s_per_cpu_s']:.0f} | "
              f"{r['ratio_core_over_mujoco']:.2f} | {r['core_event_error_s']:.1e} s | "
              f"{r['mujoco_event_error_s']:.1e} s | {r['mujoco_1e-4_sim_s_per_cpu_s']:.0f}, "
              f"{r['mujoco_1e-4_event_error_s']:.1e} s | {1e3 * float(r['mujoco_max_stretch_m']):.3g}, "
              f"{1e3 * float(r['mujoco_1e-4_max_stretch_m']):.3g} mm | "
              f"{r['reference_events']}/{r['core_events']}/{r['mujoco_events']}")
    print('event errors: largest |t - t_ref| over the first resolvable reference events (count below), '
          'matched to the nearest event of the same string and kind; ratio = core speed / MuJoCo dt 1e-3 speed')
    for r in rows:
        print(f"  {r['case']} ({r['drive']}): {r['events_compared']} events compared; reference: {r['reference']}")


if __name__ == '__main__':
    main()
