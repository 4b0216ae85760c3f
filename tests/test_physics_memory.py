"""Long runs keep their memory bounded: 10,000 short advances fed sample by sample, as the node does.

Regression (issue 9.1): each gap between input samples built a new compiled DOP853 solver whose
callbacks scipy's wrapper never released, so every solver stayed alive (2,000 gaps, 2,000 solvers).
"""

import gc
import math
import tracemalloc

from scipy.integrate import _ode

from multistring_sim.physics import geometry
from multistring_sim.physics.kinematics import SampledSupport, SupportState
from multistring_sim.physics.model import Mode, RigidStrings, Scenario
from multistring_sim.physics.simulation import Simulation

RATE_HZ = 100.0


def _live(cls: type) -> int:
    return sum(1 for o in gc.get_objects() if isinstance(o, cls))


class _FedRun:
    """A load swinging on one string under a sampled support, advanced to every sample."""

    def __init__(self) -> None:
        self.support = SampledSupport()
        geo = geometry.custom(['s1'], [[0.0, 0.0, 0.0]], [1.0])
        scen = Scenario(geo, 1.0, RigidStrings(0.0), initial_position_m=(0.5, 0.0, -math.sqrt(0.75)))
        self.sim = Simulation(scen, self.support)
        self.k = 0

    def feed(self, n_samples: int) -> None:
        for _ in range(n_samples):
            t_s = self.k / RATE_HZ
            state = SupportState(linear_accel_mps2=(0.5 * math.sin(t_s), 0.2 * math.cos(t_s), 0.0))
            self.support.append(t_s, state)
            self.sim.advance_to(t_s)
            self.support.discard_before(t_s)
            self.k += 1


def test_ten_thousand_short_advances_leave_a_bounded_number_of_solvers_and_bytes():
    gc.collect()
    before = _live(_ode.dop853) + _live(_ode.ode)
    run = _FedRun()
    run.feed(10_000)
    gc.collect()
    live = _live(_ode.dop853) + _live(_ode.ode) - before
    snap = run.sim.snapshot()
    assert snap.mode is Mode.SWING and snap.t_s == (10_000 - 1) / RATE_HZ  # it really integrated
    # One reusable solver per simulation (and its ode front end), whatever the number of gaps.
    assert live <= 2, f'{live} live DOP853 solvers after 10,000 advances'
    # Bytes: the leak was ~4 KB per advance; 1,000 more advances may keep 64 bytes each at most.
    tracemalloc.start()
    try:
        run.feed(100)  # warm the tracer's own bookkeeping
        gc.collect()
        start_bytes = tracemalloc.get_traced_memory()[0]
        run.feed(1_000)
        gc.collect()
        growth = tracemalloc.get_traced_memory()[0] - start_bytes
    finally:
        tracemalloc.stop()
    assert growth < 1_000 * 64, f'traced memory grew {growth} bytes over 1,000 advances'
