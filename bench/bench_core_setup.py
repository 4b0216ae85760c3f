"""Set-up cost of one short ``advance_to`` (issue 11 item 7: goal <= 30 us), printed.

    python bench/bench_core_setup.py [--calls 3000]

A node advances the core once per input sample.  For each case the load is driven by a
``SampledSupport`` fed one sample per millisecond and advanced to each sample, as the node does;
printed per call: the CPU time, the right-hand-side evaluations (the integration proper), their
cost (evaluations x the measured cost of one), and the rest -- the set-up: event bookkeeping,
guards, the stepper's start, the snapshot.  Each case runs on the compiled kernel (the default,
``stepper='auto'``; an evaluation's cost measured inside the kernel on a long advance) and on
the scipy path (a Python evaluation's cost measured by calling it).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from multistring_sim.physics import geometry, point_call
from multistring_sim.physics.kinematics import FixedSupport, SampledSupport, SupportState
from multistring_sim.physics.model import ElasticStrings, RigidStrings, Scenario
from multistring_sim.physics.simulation import IntegratorSettings, Simulation

CASES = {
    'one string swinging (rigid)': Scenario(geometry.custom(['s1'], [[0.0, 0.0, 0.0]], [1.0]), 1.0, RigidStrings(0.0),
                                            initial_position_m=(0.5, 0.0, -math.sqrt(0.75))),
    'V alpha 30 deg (rigid)': Scenario(geometry.two_string(30.0, 1.0), 1.0, RigidStrings(0.0),
                                       initial_velocity_mps=(0.3, 0.0, 0.0)),
    'davit four-string at rest (rigid)': Scenario(geometry.four_string(3.0, 2.2, 4.5), 1500.0, RigidStrings(0.0)),
    'davit four-string (elastic EA 2e7 N)': Scenario(geometry.four_string(3.0, 2.2, 4.5), 1500.0,
                                                     ElasticStrings(2e7, 0.05)),
}


#: Issue 11 item 7: the set-up of a short call (its cost beyond the integration it does).
GOAL_SETUP_S = 30e-6


def _sample(t_s: float) -> SupportState:
    return SupportState(linear_accel_mps2=(0.3 * math.sin(t_s), 0.1 * math.cos(2.0 * t_s), 0.0))


_KERNEL_EVALS = [0]
_run_packed = point_call.run_packed


def _counted_segment(*args: object) -> tuple:
    out = _run_packed(*args)
    _KERNEL_EVALS[0] += out[3]
    return out


point_call.run_packed = _counted_segment  # the simulation calls point_call.run_packed: count its evaluations


def _kernel_eval_cost(scen: Scenario) -> float:
    """CPU per right-hand-side evaluation inside the kernel (with its share of the guards and
    step control): one long kernel call on a fixed support (the compiled motion kind of a
    sample interval), divided by its evaluations."""
    settings = IntegratorSettings(stepper='kernel', closed_form_flows=False, max_step_s=1e-3,
                                  reproject_interval_s=100.0)
    sim = Simulation(scen, FixedSupport(), settings)
    sim.advance_to(0.01)
    _KERNEL_EVALS[0] = 0
    t0 = time.process_time()
    sim.advance_to(10.0)  # one kernel call of 10,000 steps (no event: the load swings or hangs)
    return (time.process_time() - t0) / max(_KERNEL_EVALS[0], 1)


def measure(scen: Scenario, calls: int, stepper: str, dt_s: float = 1e-3) -> tuple[float, float, float]:
    support = SampledSupport()
    sim = Simulation(scen, support, IntegratorSettings(stepper=stepper))
    evals = [0]
    rhs = sim._rhs

    def counted(t: float, y: np.ndarray) -> list[float]:
        evals[0] += 1
        return rhs(t, y)
    sim._rhs = counted  # type: ignore[method-assign]
    for k in range(200):  # warm up (the first samples, the first solver)
        support.append(k * dt_s, _sample(k * dt_s))
        sim.advance_to(k * dt_s)
    evals[0] = _KERNEL_EVALS[0] = 0
    t0 = time.process_time()
    for k in range(200, 200 + calls):
        t_s = k * dt_s
        support.append(t_s, _sample(t_s))
        sim.advance_to(t_s)
        support.discard_before(t_s)
    per_call = (time.process_time() - t0) / calls
    per_call_evals = (evals[0] + _KERNEL_EVALS[0]) / calls
    if stepper == 'kernel':
        return per_call, per_call_evals, _kernel_eval_cost(scen)
    # cost of one evaluation at the current state (the work bound is lifted for the measurement)
    y = sim.state_vector()
    t_now = sim.t_s
    sim._evals_left = 10**9
    t1 = time.process_time()
    for _ in range(5000):
        rhs(t_now, y)
    per_eval = (time.process_time() - t1) / 5000
    return per_call, per_call_evals, per_eval


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--calls', type=int, default=3000, help='advances of 1 ms per case (default 3000)')
    args = ap.parse_args()
    print(f'load average before: {_loadavg()}; goal: set-up <= {1e6 * GOAL_SETUP_S:.0f} us on the kernel '
          '(issue 11 item 7)')
    for name, scen in CASES.items():
        calls = {}
        for stepper in ('kernel', 'scipy'):
            per_call, n_evals, per_eval = measure(scen, args.calls, stepper)
            setup = per_call - n_evals * per_eval
            calls[stepper] = per_call
            verdict = ('' if stepper != 'kernel' else
                       ' (goal met)' if setup <= GOAL_SETUP_S else ' (goal NOT met)')
            print(f'{name:38s} {stepper:6s}: {1e6 * per_call:7.1f} us per 1 ms advance; {n_evals:5.1f} rhs '
                  f'evaluations x {1e6 * per_eval:5.2f} us = {1e6 * n_evals * per_eval:6.1f} us; '
                  f'set-up {1e6 * setup:6.1f} us{verdict}')
        print(f'{name:38s} scipy / kernel per call: {calls["scipy"] / calls["kernel"]:.2f}x')
    print(f'load average after: {_loadavg()}')


def _loadavg() -> str:
    try:
        with open('/proc/loadavg', encoding='ascii') as f:
            return ' '.join(f.read().split()[:3])
    except OSError:
        return 'n/a'


if __name__ == '__main__':
    main()
