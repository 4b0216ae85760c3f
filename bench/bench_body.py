"""The rigid-body load (physics/body.py): one derivative evaluation, compiled against plain Python,
and the cost of a DOP853 step of a boat on four elastic slings in an irregular sea beside the point
load on four elastic strings in the same sea (the kernel's model_rhs), in the same run.

    python bench/bench_body.py [--seconds 600] [--rtol 1e-9] [--atol 1e-9] [--evals 200000]
    python bench/bench_body.py --simulation-only [--seconds 600] [--chunk 0.1]   (issue 14 item 7)

Printed:
* ``body_rhs`` alone (13 states, four lifting points with forces, a rotating support): ns per
  evaluation in a compiled loop, us per call from Python (compiled; the plain twin), the ratios;
* the whole model's right-hand side: the body's (support state of the sea, the four slings' elastic
  law of forces.py at their lifting points, body_rhs) and the point load's (kernel.model_rhs over the
  same support state and law), ns per evaluation and their ratio;
* a compiled DOP853 loop over ``--seconds`` of the sea (JONSWAP Hs 2.5 m, Tp 9 s, the davit
  vessel's RAOs, the crane tip 12 m aft and 8 m up): steps, rhs evaluations, us per step, simulated
  seconds per CPU second for the boat (4 x 1.8 x 1.2 m, 2 t) on four vertical slings at its
  gunwale, for the same body with the point load's four strings at one lifting point at its CoG
  (the point load's physics on the body's equations), and for the point load itself, with the
  ratios.  The body's loops project the quaternion at every step end (body.renormalise and the
  stored derivative's q part rescaled, exactly);
* issue 14 item 7, through the simulation the node and ``simulate`` run: the boat as a body on its four
  elastic slings in the same sea through ``NetworkSimulation`` (advanced every ``--chunk`` s, as the
  node's ticks do), simulated seconds per CPU second, beside the point load on the four-string preset
  (same EA, same anchors' spread) through the point-load ``Simulation`` and through ``NetworkSimulation``,
  in the same run, with the ratios (``--simulation-only``: this part alone).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from multistring_sim.motion.irregular import irregular_sea
from multistring_sim.physics import body, forces, geometry, kernel
from multistring_sim.physics import dop853 as d
from multistring_sim.physics.jit import njit
from multistring_sim.physics.kinematics import STATE_SIZE, support_state
from multistring_sim.physics.model import ElasticStrings, Scenario

MASS_KG = 2000.0
EA_N = 2.0e7
ZETA = 0.05
SLING_M = 3.0
HALF = (1.5, 0.6)   # lifting points at (+-1.5, +-0.6, 0.6) on the boat's gunwale, anchors right above


@njit
def body_model(t: float, y: np.ndarray, args: tuple, out: np.ndarray) -> None:
    """A body on slings with a force law from fixed anchors: the support state at t, the slings'
    pulls at their lifting points (body.anchored_law_forces: forces.law_tension there), body_rhs.
    The recipe the core follows."""
    B, arms, S, law, pts, kind, params, s12, F, ps = args
    support_state(kind, params, t, s12)
    body.anchored_law_forces(arms, y, S, law, pts, F)
    body.body_rhs(B, arms, s12, y, F, out)


@njit
def loop_body_rhs(B: np.ndarray, arms: np.ndarray, s12: np.ndarray, y: np.ndarray, F: np.ndarray, n: int) -> float:
    out = np.empty(13)
    acc = 0.0
    for j in range(n):
        y[0] = 1e-9 * j  # a changing input, so nothing is hoisted out of the loop
        body.body_rhs(B, arms, s12, y, F, out)
        acc += out[12]
    return acc


@njit
def loop_body_model(y: np.ndarray, args: tuple, n: int) -> float:
    out = np.empty(13)
    acc = 0.0
    for j in range(n):
        body_model(1e-6 * j, y, args, out)
        acc += out[12]
    return acc


@njit
def loop_point_model(y: np.ndarray, args: tuple, n: int) -> float:
    out = np.empty(6)
    acc = 0.0
    for j in range(n):
        kernel.model_rhs(1e-6 * j, y, args, out)
        acc += out[5]
    return acc


@njit
def run_body(y0: np.ndarray, args: tuple, t_end: float, rtol: float, atol: float) -> tuple:
    n = y0.size
    y = y0.copy()
    f = np.empty(n)
    body_model(0.0, y, args, f)
    h = d.dop853_initial_step(body_model, args, 0.0, y, f, t_end, math.inf, rtol, atol)
    K = np.empty((d.N_STAGES + 1, n))
    y_new = np.empty(n)
    f_new = np.empty(n)
    t = 0.0
    steps = 0
    nfev = 2
    while t != t_end:
        status, t, h, k = d.dop853_step(body_model, args, t, y, f, h, t_end, math.inf, rtol, atol, K, y_new, f_new)
        nfev += k
        if status != d.STEP_ACCEPTED:
            break
        nq = body.renormalise(y_new)
        for i in range(6, 10):
            f_new[i] /= nq
        y[:] = y_new
        f[:] = f_new
        steps += 1
    return steps, nfev, t, y


@njit
def run_point(y0: np.ndarray, args: tuple, t_end: float, rtol: float, atol: float) -> tuple:
    n = y0.size
    y = y0.copy()
    f = np.empty(n)
    kernel.model_rhs(0.0, y, args, f)
    h = d.dop853_initial_step(kernel.model_rhs, args, 0.0, y, f, t_end, math.inf, rtol, atol)
    K = np.empty((d.N_STAGES + 1, n))
    y_new = np.empty(n)
    f_new = np.empty(n)
    t = 0.0
    steps = 0
    nfev = 2
    while t != t_end:
        status, t, h, k = d.dop853_step(kernel.model_rhs, args, t, y, f, h, t_end, math.inf, rtol, atol, K, y_new,
                                        f_new)
        nfev += k
        if status != d.STEP_ACCEPTED:
            break
        y[:] = y_new
        f[:] = f_new
        steps += 1
    return steps, nfev, t, y


def _setup(seconds: float):
    sea = irregular_sea(2.5, 9.0, lever_arm_m=(-12.0, 0.0, 8.0))
    kind, params = sea.compiled(0.0, seconds)
    a, b = HALF
    signs = ((1, -1), (-1, -1), (-1, 1), (1, 1))  # the four-string preset's order
    points = {f's{k + 1}': (sx * a, sy * b, 0.6) for k, (sx, sy) in enumerate(signs)}
    spec = body.box(4.0, 1.8, 1.2, MASS_KG, points)
    anchors = [(sx * a, sy * b, 0.6 + SLING_M) for sx, sy in signs]
    geo = geometry.custom(list(points), anchors, [SLING_M] * 4)
    strings = forces.Strings.of(Scenario(geo, MASS_KG, ElasticStrings(EA_N, ZETA)))
    S, law = strings.packed
    S = S.copy()
    k = EA_N / SLING_M
    y_body = body.body_state((0.0, 0.0, -MASS_KG * 9.81 / (4 * k)))  # hanging at its static stretch
    pts = np.arange(4, dtype=np.int64)
    body_args = (spec.packed, spec.arms_m, S, law, pts, kind, params, np.empty(STATE_SIZE), np.zeros((4, 3)),
                 np.empty(6))
    # the point load: the four-string preset (same anchors spread, same EA), at its rest point
    pgeo = geometry.four_string(SLING_M, 2 * a, 2 * b)
    ps = forces.Strings.of(Scenario(pgeo, MASS_KG, ElasticStrings(EA_N, ZETA)))
    PS, plaw = ps.packed
    active = np.arange(4, dtype=np.int64)
    point_args = kernel.model_args(PS.copy(), plaw, MASS_KG, 9.81, active, 4, np.ones(4, dtype=np.int64), kind, params)
    y_point = np.array([*pgeo.rest_point_m, 0.0, 0.0, 0.0])
    y_point[2] -= MASS_KG * 9.81 / (4 * EA_N / ps.lengths[0])
    # the same body with the point load's four strings all at one lifting point at its CoG: the very
    # physics of the point load, on the body's equations (the body's own overhead)
    cog = body.box(4.0, 1.8, 1.2, MASS_KG, {'hook': (0.0, 0.0, 0.0)})
    cog_args = (cog.packed, cog.arms_m, PS.copy(), plaw, np.zeros(4, dtype=np.int64), kind, params,
                np.empty(STATE_SIZE), np.zeros((1, 3)), np.empty(6))
    y_cog = body.body_state(y_point[0:3])
    return spec, body_args, y_body, point_args, y_point, cog_args, y_cog


def _per(fn, n: int) -> float:
    t0 = time.perf_counter()
    fn(n)
    return (time.perf_counter() - t0) / n


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('--seconds', type=float, default=600.0)
    p.add_argument('--rtol', type=float, default=1e-9)
    p.add_argument('--atol', type=float, default=1e-9)
    p.add_argument('--evals', type=int, default=200000)
    p.add_argument('--chunk', type=float, default=0.1, help='advance_to every this much simulated time, s')
    p.add_argument('--simulation-only', action='store_true', help='only the NetworkSimulation / Simulation rows')
    a = p.parse_args()
    if a.simulation_only:
        _through_simulation(a.seconds, a.rtol, a.atol, a.chunk)
        return
    spec, body_args, y_body, point_args, y_point, cog_args, y_cog = _setup(a.seconds)
    B, arms = spec.packed, spec.arms_m
    s12 = np.array([0.3, -0.2, 0.1, 0.05, -0.08, 0.02, 0.01, 0.02, -0.03, 0.4, -0.3, -9.8])
    y = body.body_state((0.1, 0.2, -1.0), (0.9, 0.1, -0.2, 0.3), (0.3, 0.1, 0.0), (0.5, -0.2, 0.8))
    F = np.array([[10.0, -20.0, 4000.0], [0.0, 5.0, 5000.0], [1.0, 2.0, 4500.0], [-3.0, 0.0, 5100.0]])
    out = np.empty(13)
    # compile / load everything first
    loop_body_rhs(B, arms, s12, y.copy(), F, 10)
    loop_body_model(y_body.copy(), body_args, 10)
    loop_point_model(y_point.copy(), point_args, 10)
    t0 = time.perf_counter()
    run_body(y_body, body_args, 1.0, a.rtol, a.atol)
    run_point(y_point, point_args, 1.0, a.rtol, a.atol)
    warm = time.perf_counter() - t0

    n = a.evals
    compiled_loop = _per(lambda k: loop_body_rhs(B, arms, s12, y.copy(), F, k), n)

    def from_python(k: int) -> None:
        for _ in range(k):
            body.body_rhs(B, arms, s12, y, F, out)

    def plain(k: int) -> None:
        fn = body.plain_fns['body_rhs']
        for _ in range(k):
            fn(B, arms, s12, y, F, out)

    called = _per(from_python, n // 10)
    plain_call = _per(plain, n // 100)
    print(f'body_rhs (13 states, 4 forces, rotating support), {n} evaluations:')
    print(f'  compiled, in a compiled loop : {compiled_loop * 1e9:9.1f} ns')
    print(f'  compiled, called from Python : {called * 1e6:9.3f} us')
    print(f'  plain Python (the same code) : {plain_call * 1e6:9.3f} us'
          f'   plain / compiled loop = {plain_call / compiled_loop:7.0f}x, plain / compiled call = '
          f'{plain_call / called:5.1f}x')
    bm = _per(lambda k: loop_body_model(y_body.copy(), body_args, k), n)
    pm = _per(lambda k: loop_point_model(y_point.copy(), point_args, k), n)
    print('whole right-hand side in the sea, compiled loop (support state + four elastic slings + equations):')
    print(f'  body on 4 slings  : {bm * 1e9:9.1f} ns   point load on 4 strings (kernel.model_rhs): '
          f'{pm * 1e9:9.1f} ns   body / point = {bm / pm:5.2f}')

    t0 = time.process_time()
    bs, bn, bt, yb = run_body(y_body, body_args, a.seconds, a.rtol, a.atol)
    b_cpu = time.process_time() - t0
    t0 = time.process_time()
    cs, cn, ct, yc = run_body(y_cog, cog_args, a.seconds, a.rtol, a.atol)
    c_cpu = time.process_time() - t0
    t0 = time.process_time()
    ps, pn, pt, yp = run_point(y_point, point_args, a.seconds, a.rtol, a.atol)
    p_cpu = time.process_time() - t0
    assert bt == a.seconds and pt == a.seconds and ct == a.seconds, (bt, pt, ct)
    print(f'DOP853 over {a.seconds:g} s of the sea (rtol {a.rtol:g}, atol {a.atol:g}; compile/load {warm:.2f} s):')
    for name, s, nf, cpu in (('boat on 4 slings at its gunwale    ', bs, bn, b_cpu),
                             ("body, the point's strings at its CoG", cs, cn, c_cpu),
                             ('point load on 4 strings (baseline) ', ps, pn, p_cpu)):
        print(f'  {name}: {s:7d} steps {nf:8d} rhs   {cpu / s * 1e6:7.2f} us/step   '
              f'{a.seconds / cpu:9.0f} simulated s per CPU s')
    print(f'  body at CoG / point: {(c_cpu / cs) / (p_cpu / ps):5.2f}x per step, {c_cpu / p_cpu:5.2f}x per simulated '
          f'second (the same physics: the body\'s own cost)')
    print(f'  boat / point       : {(b_cpu / bs) / (p_cpu / ps):5.2f}x per step, {b_cpu / p_cpu:5.2f}x per simulated '
          f'second (the boat swings on parallel slings and rings their stiff roll/pitch modes)')
    print(f'  |q| - 1 at the end: {abs(np.linalg.norm(yb[6:10]) - 1):.1e} (boat), '
          f'{abs(np.linalg.norm(yc[6:10]) - 1):.1e} (body at CoG); '
          f'body at CoG - point at the end: {np.abs(yc[0:6] - yp).max():.1e} (position, velocity)')
    _network_segments(a.seconds, a.rtol, a.atol, spec, body_args, y_body, point_args, y_point)
    _through_simulation(a.seconds, a.rtol, a.atol, a.chunk)


def _segments(run: object, args: tuple, y: np.ndarray, seconds: float, rtol: float, atol: float, n: int,
              ) -> tuple[float, int, float, int]:
    """The whole sea through a compiled segment loop (kernel.segment_loop's wrappers), segment after
    segment: (time reached, rhs evaluations, CPU s, events met -- none expected: the slings stay taut)."""
    work = kernel.work_arrays(n, y.size)
    peaks = np.full(n, -math.inf)
    t = 0.0
    nfev = 0
    events = 0
    t0 = time.process_time()
    while t < seconds:
        status, t, _, nf, _, _, _ = run(args, t, y, seconds, 0.0, math.inf, rtol, atol, 2 ** 62, work, peaks)  # type: ignore[operator]
        nfev += nf
        if status != kernel.SEG_END:
            events += 1
            break
    return t, nfev, time.process_time() - t0, events


def _network_segments(seconds: float, rtol: float, atol: float, spec: body.BodySpec, body_args: tuple,
                      y_body: np.ndarray, point_args: tuple, y_point: np.ndarray) -> None:
    """The boat as a body node of the rigging network's compiled model (net_model.py: node table, string
    rows on lifting points, the kernel's segment loop with its guards, peaks and quaternion projection)
    beside the point load on the same model and on the point-load kernel, in the same run."""
    from multistring_sim.physics import net_model
    _, _, S, law, _, kind, params, _, _, _ = body_args
    k, m = EA_N / SLING_M, MASS_KG
    c = 2.0 * ZETA * math.sqrt(k * m)
    ends = np.array([[-1, -1, 0, j] for j in range(4)], dtype=float)
    floors = np.array([[64 * 2.2e-16 * (SLING_M + 4.0), 1e-9 * k * 1e-6]] * 4)
    boat = net_model.NetworkKernel([net_model.NODE_BODY], [spec.packed], spec.arms_m, ends, S[:, 0:3], S[:, 3],
                                   np.full(4, k), np.full(4, c), np.full(4, forces.LAW_ELASTIC), (), [], floors)
    PS = point_args[0]
    pends = np.array([[-1, -1, 0, -1]] * 4, dtype=float)
    pk = EA_N / PS[0, 3]
    point = net_model.NetworkKernel([net_model.NODE_POINT], [np.array([m])], np.zeros((0, 3)), pends, PS[:4, 0:3],
                                    PS[:4, 3], np.full(4, pk), np.full(4, 2.0 * ZETA * math.sqrt(pk * m)),
                                    np.full(4, forces.LAW_ELASTIC), (), [], floors)
    form = (kind, params)
    rows = []
    for name, run, args, y in (
            ('boat, body node of the network', net_model.run_network_segment, boat.mode((0, 1, 2, 3), form), y_body),
            ('point load, point node         ', net_model.run_network_segment, point.mode((0, 1, 2, 3), form),
             y_point),
            ('point load, kernel.run_segment ', kernel.run_segment, point_args, y_point)):
        _segments(run, args, y.copy(), 1.0, rtol, atol, 4)  # compile / load
        rows.append((name, *_segments(run, args, y.copy(), seconds, rtol, atol, 4)))
    print(f'the compiled segment loop over {seconds:g} s of the sea (guards, peaks; rtol {rtol:g}):')
    for name, t, nfev, cpu, ev in rows:
        print(f'  {name}: reached {t:8.1f} s, {nfev:9d} rhs, {ev} events, {t / cpu:9.0f} simulated s per CPU s')
    print(f'  boat (body node) / point load (kernel.run_segment): {rows[0][3] / rows[2][3]:5.2f}x CPU per '
          f'simulated second')


def _simulations(seconds: float) -> list[tuple[str, object, object]]:
    """(name, scenario, class) of the boat as a body and of the point load, on the same four elastic
    slings (EA, zeta, 3 m) and their anchors' spread, in the sea of ``_setup``."""
    from multistring_sim.physics.body import LiftingPoint
    from multistring_sim.physics.network import NetworkSimulation
    from multistring_sim.physics.simulation import Simulation
    a, b = HALF
    signs = ((1, -1), (-1, -1), (-1, 1), (1, 1))  # the four-string preset's order
    names = [f's{k + 1}' for k in range(4)]
    points = {n: (sx * a, sy * b, 0.6) for n, (sx, sy) in zip(names, signs, strict=True)}
    spec = body.box(4.0, 1.8, 1.2, MASS_KG, [LiftingPoint(n, p) for n, p in points.items()])
    k = EA_N / SLING_M
    cog = (0.0, 0.0, -MASS_KG * 9.81 / (4 * k))  # hanging at its static stretch, level
    strings = tuple(geometry.StringSpec(n, (sx * a, sy * b, 0.6 + SLING_M), SLING_M, lifting_point=n)
                    for n, (sx, sy) in zip(names, signs, strict=True))
    law = ElasticStrings(EA_N, ZETA)
    boat = Scenario(geometry.Geometry('custom', strings, cog), MASS_KG, law, initial_position_m=cog, body=spec,
                    initial_orientation_wxyz=(1.0, 0.0, 0.0, 0.0))
    pgeo = geometry.four_string(SLING_M, 2 * a, 2 * b)
    rest = pgeo.rest_point_m
    pl = math.sqrt(SLING_M ** 2 + a * a + b * b)
    # at its static stretch: each string carries m g / (4 cos theta), cos theta = H / l, and stretches by T l / EA;
    # the load sinks by that over cos theta (to first order in the stretch)
    below = (rest[0], rest[1], rest[2] - MASS_KG * 9.81 * pl ** 3 / (4 * EA_N * SLING_M ** 2))
    point = Scenario(pgeo, MASS_KG, law, initial_position_m=below)
    return [('boat, a body on 4 slings : NetworkSimulation', boat, NetworkSimulation),
            ('point load on 4 strings  : Simulation       ', point, Simulation),
            ('point load on 4 strings  : NetworkSimulation', point, NetworkSimulation)]


def _through_simulation(seconds: float, rtol: float, atol: float, chunk: float) -> None:
    """Issue 14 item 7: simulated seconds per CPU second through the simulations the node runs."""
    from multistring_sim.physics.simulation import IntegratorSettings, Simulation
    sea = irregular_sea(2.5, 9.0, lever_arm_m=(-12.0, 0.0, 8.0))
    rows = []
    for name, scen, cls in _simulations(seconds):
        def make(scen=scen, cls=cls):
            if cls is Simulation:
                return cls(scen, sea, IntegratorSettings(rtol=rtol, atol=atol))
            return cls(scen, sea, rtol=rtol, atol=atol)
        sim = make()
        sim.advance_to(2 * chunk)  # compile / load
        sim = make()
        n = int(round(seconds / chunk))
        events = 0
        t0 = time.process_time()
        for i in range(1, n + 1):
            events += len(sim.advance_to(i * chunk).events)
        cpu = time.process_time() - t0
        rows.append((name, cpu, events, getattr(sim, 'on_kernel', None)))
    print(f'through the simulations over {seconds:g} s of the sea, advance_to every {chunk:g} s '
          f'(rtol {rtol:g}, atol {atol:g}):')
    for name, cpu, events, on_kernel in rows:
        where = '' if on_kernel is None else f'  (compiled kernel: {on_kernel})'
        print(f'  {name}: {cpu:8.2f} CPU s  {seconds / cpu:8.0f} simulated s per CPU s  {events} events{where}')
    print(f'  boat (NetworkSimulation) / point load (Simulation): {rows[0][1] / rows[1][1]:5.2f}x CPU per simulated '
          f'second; / point load (NetworkSimulation): {rows[0][1] / rows[2][1]:5.2f}x')


if __name__ == '__main__':
    main()
