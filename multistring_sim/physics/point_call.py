"""The point load's kernel call with its scratch in three buffers (issue 11 item 7: the set-up of a short call).

``kernel.run_segment(args, t0, y, t_stop, h0, max_step, rtol, atol, evals_left, work, peaks)`` takes
the model tuple of ``kernel.model_args`` (fifteen items, six of them scratch arrays) and the
eighteen scratch arrays of ``kernel.work_arrays``: numba unboxes each array at every call, about
0.15 us apiece, 4-6 us of a 1 ms advance whose integration costs 7-9 us.  :func:`run_packed`
takes the model's own arrays and ONE float64, ONE int64 and ONE bool buffer instead, makes the
same arrays as views of them inside compiled code (:func:`packed_views`: the same shapes, dtypes
and C layout, so ``run_segment`` runs its one compiled specialisation) and calls it: ten arrays
cross the boundary instead of thirty-three.  The steps, events and states are ``run_segment``'s
to the bit (the same function on the same values).  ``tests/test_physics_setup_paths.py`` checks
the views against ``model_args`` and ``work_arrays`` (a layout change there fails it) and both
calls' results.  With numba disabled the same code runs as plain Python.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .dop853 import INTERPOLATOR_POWER, N_EXTRA, N_STAGES, dop853_proposed_step
from .jit import njit
from .kernel import N_STATE, SEG_END, run_segment
from .kinematics import STATE_SIZE

#: float64 scratch: model (support state, apparent acceleration, acceleration) | work's three
#: stage tables and five state vectors; per string: model (tm, rtm) and work's seven vectors.
_F_FIXED = STATE_SIZE + 3 + 3 + (N_STAGES + 1 + N_EXTRA + INTERPOLATOR_POWER + 5) * N_STATE
_F_PER_STRING = 2 + 7


def buffers(n_strings: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The three buffers of :func:`run_packed` for ``n_strings`` strings (made once, reused)."""
    n = max(n_strings, 1)
    return (np.zeros(_F_FIXED + _F_PER_STRING * n), np.zeros(3 * n, dtype=np.int64), np.zeros(n, dtype=np.bool_))


@njit
def packed_views(n_strings: int, fb: Any, ib: Any, bb: Any) -> tuple[Any, Any]:
    """(model scratch, work): ``kernel.model_args``' last six items (support state, f, acc, tm,
    ridx, rtm) and the eighteen arrays of ``kernel.work_arrays(n_strings)``, as views of the
    buffers of :func:`buffers`."""
    n = max(n_strings, 1)
    o = 0
    s12 = fb[o:o + STATE_SIZE]
    o += STATE_SIZE
    f3 = fb[o:o + 3]
    o += 3
    acc = fb[o:o + 3]
    o += 3
    tm = fb[o:o + n]
    o += n
    rtm = fb[o:o + n]
    o += n
    model = (s12, f3, acc, tm, ib[0:n], rtm)
    K = fb[o:o + (N_STAGES + 1) * N_STATE].reshape((N_STAGES + 1, N_STATE))
    o += (N_STAGES + 1) * N_STATE
    Kx = fb[o:o + N_EXTRA * N_STATE].reshape((N_EXTRA, N_STATE))
    o += N_EXTRA * N_STATE
    Q = fb[o:o + INTERPOLATOR_POWER * N_STATE].reshape((INTERPOLATOR_POWER, N_STATE))
    o += INTERPOLATOR_POWER * N_STATE
    s = N_STATE
    v0, v1, v2, v3, v4 = fb[o:o + s], fb[o + s:o + 2 * s], fb[o + 2 * s:o + 3 * s], fb[o + 3 * s:o + 4 * s], \
        fb[o + 4 * s:o + 5 * s]
    o += 5 * s
    w0, w1, w2, w3 = fb[o:o + n], fb[o + n:o + 2 * n], fb[o + 2 * n:o + 3 * n], fb[o + 3 * n:o + 4 * n]
    w4, w5, w6 = fb[o + 4 * n:o + 5 * n], fb[o + 5 * n:o + 6 * n], fb[o + 6 * n:o + 7 * n]
    work = (K, Kx, Q, v0, v1, v2, v3, v4, w0, w1, w2, w3, w4, w5, w6, bb[0:n], ib[n:2 * n], ib[2 * n:3 * n])
    return model, work


@njit
def run_packed(S: Any, law: Any, mass_kg: float, gravity_mps2: float, active: Any, na: int, taut: Any, kind: int,
               params: Any, fb: Any, ib: Any, bb: Any, t0: float, y: Any, t_stop: float, h0: float, max_step: float,
               rtol: float, atol: float, evals_left: int, peaks: Any,
               ) -> tuple[int, float, float, int, int, float, bool, float]:
    """``kernel.run_segment`` on the model (S, law, mass, gravity, taut set, motion form) of
    ``kernel.model_args`` with the scratch in the buffers of :func:`buffers`; returns as it does,
    plus the step-size controller's proposal for the step after the last accepted one when the
    segment reached t_stop (``dop853.dop853_proposed_step`` on its stages; else 0): the last step
    was cut short to end at t_stop, so its own length is no measure for the next call's first."""
    model, work = packed_views(law.shape[0], fb, ib, bb)
    s12, f3, acc, tm, ridx, rtm = model
    args = (S, law, mass_kg, gravity_mps2, active, na, taut, kind, params, s12, f3, acc, tm, ridx, rtm)
    status, t, h_last, nfev, k, retry, moved = run_segment(args, t0, y, t_stop, h0, max_step, rtol, atol, evals_left,
                                                           work, peaks)
    h_next = 0.0
    if status == SEG_END and h_last > 0.0:
        h_next = dop853_proposed_step(work[0], h_last, y, rtol, atol)
    return status, t, h_last, nfev, k, retry, moved, h_next
