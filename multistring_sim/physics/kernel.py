"""The smooth segment in compiled code: one mode, no motion breakpoint inside (issue 11).

The segment loop is written once, over the model (:func:`segment_loop` and its parts, all
``jit.njit_inline`` functions taking the model's functions): it steps the model's equations of
motion with DOP853 (``dop853.py``: scipy's method step for step) from ``t0`` towards ``t_stop``
and returns to Python at the end or at the first event; impacts, mode changes, rest, Zeno chains,
everything rare stay in Python (``simulation.py``, ``network.py``).  At each step end it

* evaluates every guard of the mode and hands them to the crossing detector
  (``events.scan_guards``: arming, crossings, unseen excursions -- the rules of ``events.py``'s
  module doc);
* on attention, builds the step's 7th-order dense output and puts the first crossing on it to
  round-off (``events.locate``); an unseen guard's step is first looked inside at 15 points as
  ``events.first_event`` does, and when its excursion is not found there the step is handed
  back with a sixteenth of its length as the largest step to retry with;
* takes the peak-carrying strings' tensions into the segment's peaks: at the step end, and for a
  string with a force law (elastic) also at each located maximum inside the step (dT/dt through
  zero);
* counts right-hand-side evaluations against the caller's work bound.

With a guard interval (``guard_dt``, ``IntegratorSettings.guard_interval_s``; ``math.inf``: none) an
accepted step longer than it is looked at in stretches of equal length no longer than the interval
(:func:`segment_inner`): the step's dense output is built, the guards, peak guards and tensions are
taken at each inner point on it (``guards_at``: an evaluation of the model, not of DOP853), and each
stretch is scanned, its first crossing located (on the narrowed bracket) and its tension maxima
found exactly as a whole step's are above -- the guarantee of a step capped at the interval (a
crossing is seen if it stays on its side longer than the interval), while DOP853's step stays the
tolerance's (at most ``max_step``).  An unseen excursion not found inside a stretch retries from
the stretch's start (its state on the dense output) with a sixteenth of the stretch.  A step no
longer than the interval is checked at its end only, as without one (bit for bit).

A *model* is a tuple ``args`` of arrays and numbers and these compiled functions of it:

=====================================  =========================================================
``rhs(t, y, args, out)``               dy/dt (also leaves the state's tensions in args' scratch)
``guards_at(t, y, args, out)``         every guard at (t, y) (evaluates the state afresh)
``guards_given(args, t, y, out)``      the guards at (t, y) when the last evaluation was there
                                       (DOP853's FSAL stage: no evaluation of its own)
``guard_setup(args, sides, floor)``    each guard's event side (+1 becomes taut, -1 lets go) and
                                       round-off floor, after ``rhs`` at the segment's start
``tensions(args, y, out)``             the peak-carrying strings' tensions (N) at the state last
                                       evaluated (``out[k]``, k < ``n_peaks(args)``)
``peak_rates(args, y, out)``           their dT/dt (zero for a rigid string) there
``n_peaks(args)``, ``peak_index(args, k)``  how many, and the string of the k-th
``moving(args, y)``                    whether the state moves faster than the rest floor
``on_accept(args, y, f)``              the state at an accepted step end may be re-represented
                                       (a body's quaternion renormalised), f with it
``dense_guard(t, hargs)``,             guard k, dT/dt of peak k on the step's dense output (the
``dense_peak(t, hargs)``               functions the locator takes; :func:`dense_guard_of`,
                                       :func:`dense_peak_of`)
=====================================  =========================================================

Each model has thin compiled wrappers that name its functions as globals and call the generic
loop (``jit.njit_inline``'s pattern, so each wrapper caches on disk): the point load's here
(:func:`run_segment`, :func:`model_args`; its force laws in ``forces.py``), the rigging network's
in ``net_model.py``.  A new force law or guard kind is a change in the model, not in the loop.
With numba disabled the same functions run as plain Python (the equality tests use that).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .dop853 import (
    INTERPOLATOR_POWER,
    N_EXTRA,
    N_STAGES,
    STEP_TOO_SMALL,
    dop853_dense_eval,
    dop853_dense_prepare,
    dop853_initial_step,
    dop853_step,
)
from .events import NOTHING, UNSEEN, crosses, is_maximum, locate, look_inside, scan_guards
from .forces import (
    accel_into,
    guard_eps_of,
    guard_values,
    guards_given_tensions,
    peak_values,
    step_tensions,
    wound_rows,
)
from .jit import njit, njit_inline
from .kinematics import STATE_SIZE, _apparent, support_state

#: Status of :func:`run_segment` (and of every model's segment wrapper).
SEG_END = 0           # reached t_stop; y is the state there
SEG_EVENT = 1         # a guard crossed: t, y at the located crossing, k the guard (= string) index
SEG_RETRY = 2         # an unseen excursion not found inside a step: retry from t, y with max step `retry`
SEG_STEP_TOO_SMALL = 3  # DOP853's step size fell below 10 ulps (scipy's failure)
SEG_NONFINITE = 4     # a non-finite state at a step end
SEG_OVER_BUDGET = 5   # the work bound (rhs evaluations) would be exceeded


#: Size of the point load's state vector [x, y, z, vx, vy, vz].
N_STATE = 6
#: A load slower than this (m/s), squared, counts as not moving (simulation.REST_SPEED_MPS).
REST_SPEED2 = 1e-24
_REST_SPEED2 = REST_SPEED2


def work_arrays(n_strings: int, n_state: int = N_STATE) -> tuple[np.ndarray, ...]:
    """The scratch arrays of the segment loop for ``n_strings`` guards and a state of ``n_state``
    (made once, reused): K, Kx, Q, f, y_new, f_new, ybuf, y_old | g_old, g_new, floor, p_old,
    p_new, gbuf, tens | armed, sides, flags | g_end, p_end, tens_end (a step's end values while
    its inner points are looked at, :func:`segment_inner`)."""
    n = max(n_strings, 1)
    s = n_state
    return (np.empty((N_STAGES + 1, s)), np.empty((N_EXTRA, s)), np.empty((INTERPOLATOR_POWER, s)),
            np.empty(s), np.empty(s), np.empty(s), np.empty(s), np.empty(s),
            np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n),
            np.zeros(n, dtype=np.bool_), np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64),
            np.empty(n), np.empty(n), np.empty(n))


# ---------------------------------------------------------------------------- the generic loop

@njit
def _finite(y: Any) -> bool:
    for i in range(y.size):  # noqa: SIM110 - numba: no generators
        if not math.isfinite(y[i]):
            return False
    return True


@njit_inline
def dense_guard_of(guards_at: Any, t: float, hargs: Any) -> float:
    """Guard k on the step's dense output at t: a model's ``dense_guard`` is this with its
    ``guards_at`` named."""
    Q, y_old, t_old, h, k, args, ybuf, gbuf = hargs
    dop853_dense_eval(Q, y_old, t_old, h, t, ybuf)
    guards_at(t, ybuf, args, gbuf)
    return float(gbuf[k])


@njit_inline
def dense_peak_of(guards_at: Any, peak_rates: Any, t: float, hargs: Any) -> float:
    """dT/dt of the k-th peak-carrying string on the step's dense output at t."""
    Q, y_old, t_old, h, k, args, ybuf, gbuf = hargs
    dop853_dense_eval(Q, y_old, t_old, h, t, ybuf)
    guards_at(t, ybuf, args, gbuf)
    peak_rates(args, ybuf, gbuf)
    return float(gbuf[k])


@njit_inline
def segment_start(rhs: Any, guards_at: Any, guard_setup: Any, tensions: Any, peak_rates: Any, n_peaks: Any,
                  peak_index: Any, args: Any, t0: float, y: Any, t_stop: float, h_first: float, max_step: float,
                  rtol: float, atol: float, work: Any, peaks: Any) -> tuple[int, float, int]:
    """The segment's start: guard directions and floors, f(t0, y), the first step, the guards and
    peak guards at t0 and their arming.  Returns (rhs evaluations, first step, the index of a
    guard already on its event side at t0 or -1).  (Local names differ from those of the
    inlined DOP853 functions.)"""
    f_start = work[3]
    g_start, floor, p_start, armed, sides = work[8], work[10], work[11], work[15], work[16]
    rhs(t0, y, args, f_start)  # (first: the wound strings' rows at t0 for the floors)
    n_g = guard_setup(args, sides, floor)
    evals = 1
    if h_first > 0.0:
        first = h_first
    else:
        first = dop853_initial_step(rhs, args, t0, y, f_start, t_stop, max_step, rtol, atol)
        evals += 1
    guards_at(t0, y, args, g_start)
    peak_rates(args, y, p_start)
    tens0 = work[14]
    tensions(args, y, tens0)
    for j in range(n_peaks(args)):  # the start's tensions count (a jump of the support may end here)
        i = peak_index(args, j)
        if tens0[j] > peaks[i]:
            peaks[i] = tens0[j]
    for j in range(n_g):
        armed[j] = abs(g_start[j]) > floor[j]
    for j in range(n_g):
        if sides[j] * g_start[j] > floor[j]:
            # On its event side already at t0 under this segment's motion (a rigid tension the
            # support's jump at t0 made negative; Python classified t0 by the motion before it).
            return evals, first, j
    return evals, first, -1


@njit_inline
def segment_first_crossing(dense_guard: Any, args: Any, t: float, h: float, a: float, b: float, work: Any,
                           ) -> tuple[int, float, int, float]:
    """The stretch a -> b of the step t -> t + h (its dense output in work; a = t, b = t_new for
    the whole step) has guards needing attention (work's flags, g_old at a, g_new at b):
    (SEG_EVENT, t, guard) of the earliest located crossing, (SEG_RETRY, .., .., largest step)
    when an unseen guard's excursion is not found inside, else (SEG_END, ..)."""
    _, _, Q, _, _, _, ybuf, y_old, g_old, g_new, eps, _, _, gbuf, _, armed, direction, flags = work[:18]
    span = b - a
    t_hit = math.inf
    k_hit = -1
    for k in range(len(flags)):
        if flags[k] == NOTHING:
            continue
        t_lo = a
        g_lo = g_old[k]
        hargs = (Q, y_old, t, h, k, args, ybuf, gbuf)
        if flags[k] == UNSEEN:
            found, t_in, g_in = look_inside(dense_guard, hargs, a, b, direction[k], eps[k])
            armed[k] = True
            if found:
                t_lo, g_lo = t_in, g_in
            elif span > 1e-12 * max(1.0, abs(b)):
                return SEG_RETRY, a, -1, span / 16.0
            else:
                g_lo = 0.0  # it really left its surface the wrong way: the event is at the start
        if crosses(direction[k], g_lo, g_new[k]):
            th = locate(dense_guard, hargs, t_lo, b, g_lo)
            if th < t_hit:
                t_hit = th
                k_hit = k
    if k_hit >= 0:
        return SEG_EVENT, t_hit, k_hit, 0.0
    return SEG_END, b, -1, 0.0


@njit_inline
def segment_located_maxima(dense_peak: Any, guards_at: Any, tensions: Any, n_peaks: Any, peak_index: Any,
                           args: Any, t: float, h: float, a: float, b: float, work: Any, peaks: Any) -> None:
    """Each peak-carrying string's tension maximum inside the stretch a -> b of the step t -> t + h
    (dT/dt through zero between p_old at a and p_new at b) into peaks."""
    _, _, Q, _, _, _, ybuf, y_old, _, _, _, p_old, p_new, gbuf = work[:14]
    for k in range(n_peaks(args)):
        if is_maximum(p_old[k], p_new[k]):
            tp = locate(dense_peak, (Q, y_old, t, h, k, args, ybuf, gbuf), a, b, p_old[k])
            dop853_dense_eval(Q, y_old, t, h, tp, ybuf)
            guards_at(tp, ybuf, args, gbuf)
            tensions(args, ybuf, gbuf)
            i = peak_index(args, k)
            if gbuf[k] > peaks[i]:
                peaks[i] = gbuf[k]


@njit_inline
def segment_step_end(guards_given: Any, tensions: Any, peak_rates: Any, args: Any, t_new: float, work: Any,
                     ) -> None:
    """Guards, peak guards and tensions at the new step end (work's y_new, just evaluated) into
    g_new, p_new, tens."""
    y_new, g_new, p_new, tens = work[4], work[9], work[12], work[14]
    # The step's last evaluation was f(t_new, y_new): the model's scratch holds the state's
    # accelerations and tensions (DOP853's FSAL stage), so the guards need no evaluation of their own.
    guards_given(args, t_new, y_new, g_new)
    tensions(args, y_new, tens)
    peak_rates(args, y_new, p_new)


@njit_inline
def segment_scan(n_peaks: Any, args: Any, work: Any) -> tuple[int, bool]:
    """The guards from g_old to g_new (``events.scan_guards``: flags set, arming): how many need
    attention, and whether a tension maximum is between p_old and p_new."""
    g_old, g_new, eps, p_old, p_new = work[8], work[9], work[10], work[11], work[12]
    armed, direction, flags = work[15], work[16], work[17]
    n_att = scan_guards(g_old, g_new, armed, eps, direction, flags)
    maxima = False
    for k in range(n_peaks(args)):
        if is_maximum(p_old[k], p_new[k]):
            maxima = True
    return n_att, maxima


@njit_inline
def segment_inner_point(guards_at: Any, tensions: Any, peak_rates: Any, moving: Any, args: Any, t: float, h: float,
                        b: float, work: Any) -> bool:
    """Guards, peak guards and tensions at b inside the step t -> t + h, on its dense output,
    into g_new, p_new, tens; whether the state moves faster than the rest floor there."""
    Q, ybuf, y_old, g_new, p_new, tens = work[2], work[6], work[7], work[9], work[12], work[14]
    dop853_dense_eval(Q, y_old, t, h, b, ybuf)
    guards_at(b, ybuf, args, g_new)
    tensions(args, ybuf, tens)
    peak_rates(args, ybuf, p_new)
    return bool(moving(args, ybuf))


@njit_inline
def segment_pass_point(n_peaks: Any, peak_index: Any, args: Any, work: Any, peaks: Any) -> None:
    """No event up to the inner point: its tensions count in the peaks, its guards and peak
    guards become the next stretch's start."""
    g_old, g_new, p_old, p_new, tens = work[8], work[9], work[11], work[12], work[14]
    for k in range(n_peaks(args)):
        i = peak_index(args, k)
        if tens[k] > peaks[i]:
            peaks[i] = tens[k]
        p_old[k] = p_new[k]
    for i in range(len(g_old)):
        g_old[i] = g_new[i]


@njit_inline
def segment_keep_end(n_peaks: Any, args: Any, work: Any, back: bool) -> None:
    """The step end's guards, peak guards and tensions aside (g_end, p_end, tens_end) while the
    inner points use g_new, p_new, tens; back: put them back."""
    g_new, p_new, tens, g_end, p_end, tens_end = work[9], work[12], work[14], work[18], work[19], work[20]
    for i in range(len(g_new)):
        if back:
            g_new[i] = g_end[i]
        else:
            g_end[i] = g_new[i]
    for k in range(n_peaks(args)):
        if back:
            p_new[k] = p_end[k]
            tens[k] = tens_end[k]
        else:
            p_end[k] = p_new[k]
            tens_end[k] = tens[k]


@njit_inline
def segment_inner(guards_at: Any, dense_guard: Any, dense_peak: Any, tensions: Any, peak_rates: Any, n_peaks: Any,
                  peak_index: Any, moving: Any, args: Any, t: float, t_new: float, n_in: int, work: Any,
                  peaks: Any) -> tuple[int, float, int, float, bool]:
    """The accepted step t -> t_new (its dense output prepared, its end's values in g_new, p_new,
    tens) looked at in ``n_in`` stretches of equal length: at each inner point the guards, peak
    guards and tensions on the dense output, each stretch scanned and its crossing or tension
    maximum located as a whole step's would be (the guard interval, :func:`segment_loop`).
    Returns (SEG_EVENT, t, guard, 0, moved), (SEG_RETRY, the stretch's start, -1, largest step,
    moved) or (SEG_END, t_new, -1, 0, moved) with the step end's values back in place."""
    h = t_new - t
    segment_keep_end(n_peaks, args, work, False)
    moved = False
    a = t
    for j in range(1, n_in + 1):
        if j < n_in:
            b = t + (j / n_in) * h
            if segment_inner_point(guards_at, tensions, peak_rates, moving, args, t, h, b, work):
                moved = True
        else:
            b = t_new
            segment_keep_end(n_peaks, args, work, True)
        n_att, maxima = segment_scan(n_peaks, args, work)
        if n_att > 0:
            found, t_hit, k_hit, retry = segment_first_crossing(dense_guard, args, t, h, a, b, work)
            if found != SEG_END:
                return found, t_hit, k_hit, retry, moved
        if maxima:
            segment_located_maxima(dense_peak, guards_at, tensions, n_peaks, peak_index, args, t, h, a, b, work,
                                   peaks)
        if j < n_in:
            segment_pass_point(n_peaks, peak_index, args, work, peaks)
        a = b
    return SEG_END, t_new, -1, 0.0, moved


@njit_inline
def segment_check(rhs: Any, guards_at: Any, dense_guard: Any, dense_peak: Any, tensions: Any, peak_rates: Any,
                  n_peaks: Any, peak_index: Any, moving: Any, args: Any, t: float, t_new: float, y: Any,
                  guard_dt: float, evals_left: int, work: Any, peaks: Any) -> tuple[int, float, int, float, bool, int]:
    """The accepted step t -> t_new (y the state at t; its end's values just taken): its first
    event, an unseen excursion's retry, or nothing; tension maxima inside it into peaks.  A step
    longer than ``guard_dt`` is looked at in stretches no longer than it (:func:`segment_inner`;
    each inner point's model evaluation counts as one against ``evals_left``, the dense output's
    three too: SEG_OVER_BUDGET, nothing done, when they would exceed it).  Returns (status, t,
    guard, largest step to retry with, moved at an inner point, evaluations); at an event y is the
    state at t, at a retry the state at its start."""
    K, Kx, Q, y_new, y_old = work[0], work[1], work[2], work[4], work[7]
    h = t_new - t
    if h > guard_dt:
        if N_EXTRA + h / guard_dt > evals_left:  # (in floats: a tiny interval's count may not fit an int)
            return SEG_OVER_BUDGET, t, -1, 0.0, False, 0
        y_old[:] = y
        nf = dop853_dense_prepare(rhs, args, t, h, y_old, y_new, K, Kx, Q)
        n_in = int(math.ceil(h / guard_dt))
        nf += n_in - 1
        found, t_hit, k_hit, retry, moved = segment_inner(guards_at, dense_guard, dense_peak, tensions, peak_rates,
                                                          n_peaks, peak_index, moving, args, t, t_new, n_in, work,
                                                          peaks)
        if found == SEG_EVENT or (found == SEG_RETRY and t_hit > t):
            dop853_dense_eval(Q, y_old, t, h, t_hit, y)
        return found, t_hit, k_hit, retry, moved, nf
    nf = 0
    n_att, maxima = segment_scan(n_peaks, args, work)
    if n_att > 0 or maxima:
        y_old[:] = y
        nf = dop853_dense_prepare(rhs, args, t, h, y_old, y_new, K, Kx, Q)
    if n_att > 0:
        found, t_hit, k_hit, retry = segment_first_crossing(dense_guard, args, t, h, t, t_new, work)
        if found == SEG_EVENT:
            dop853_dense_eval(Q, y_old, t, h, t_hit, y)
        if found != SEG_END:
            return found, t_hit, k_hit, retry, False, nf
    if maxima:
        segment_located_maxima(dense_peak, guards_at, tensions, n_peaks, peak_index, args, t, h, t, t_new, work,
                               peaks)
    return SEG_END, t_new, -1, 0.0, False, nf


@njit_inline
def segment_accept(moving: Any, on_accept: Any, n_peaks: Any, peak_index: Any, args: Any, y: Any, work: Any,
                   peaks: Any) -> bool:
    """The step ends here (no event in it): its end becomes the next step's start, its tensions
    count in the peaks.  Whether the state moves faster than the rest floor there."""
    f, y_new, f_new = work[3], work[4], work[5]
    segment_pass_point(n_peaks, peak_index, args, work, peaks)
    for i in range(y.size):
        y[i] = y_new[i]
        f[i] = f_new[i]
    on_accept(args, y, f)
    return bool(moving(args, y))


@njit_inline
def segment_loop(rhs: Any, guards_at: Any, guards_given: Any, dense_guard: Any, dense_peak: Any, guard_setup: Any,
                 tensions: Any, peak_rates: Any, n_peaks: Any, peak_index: Any, moving: Any, on_accept: Any,
                 args: Any, t0: float, y: Any, t_stop: float, h0: float, max_step: float, rtol: float, atol: float,
                 evals_left: int, work: Any, peaks: Any, guard_dt: float,
                 ) -> tuple[int, float, float, int, int, float, bool]:
    """Integrate the model (its functions and ``args``) from (t0, y) towards t_stop; see the
    module doc.

    ``y`` is overwritten with the state at the returned time; ``peaks`` (one per string) is
    raised to every tension taken on the way.  h0: the first step to try (0: DOP853's own
    choice).  ``guard_dt``: the guard interval (s; ``math.inf``: none): an accepted step longer
    than it has its guards, peak guards and tensions taken on its dense output at inner points
    no more than ``guard_dt`` apart as well, each stretch between them scanned as a step is, so
    a guard on its event side for longer than ``guard_dt`` is seen however long the step
    (:func:`segment_check`).  Returns (status, t, last accepted step, evaluations (DOP853's and the
    inner points'), guard index or -1, largest step to retry with (SEG_RETRY, from the returned t
    and y) or 0, moved: the state was above the rest floor at some step end or inner point).
    """
    K, f, y_new, f_new = work[0], work[3], work[4], work[5]
    nfev, h_abs, k0 = segment_start(rhs, guards_at, guard_setup, tensions, peak_rates, n_peaks, peak_index, args,
                                    t0, y, t_stop, h0, max_step, rtol, atol, work, peaks)
    if k0 >= 0:
        return SEG_EVENT, t0, 0.0, nfev, k0, 0.0, False
    t = t0
    h_last = 0.0
    moved = bool(moving(args, y))
    while t < t_stop:
        if nfev + 16 > evals_left:
            return SEG_OVER_BUDGET, t, h_last, nfev, -1, 0.0, moved
        status, t_new, h_next, nf = dop853_step(rhs, args, t, y, f, h_abs, t_stop, max_step, rtol, atol, K,
                                                y_new, f_new)
        nfev += nf
        if status == STEP_TOO_SMALL:
            return SEG_STEP_TOO_SMALL, t, h_last, nfev, -1, 0.0, moved
        if not _finite(y_new):
            return SEG_NONFINITE, t_new, h_last, nfev, -1, 0.0, moved
        segment_step_end(guards_given, tensions, peak_rates, args, t_new, work)
        found, t_hit, k_hit, retry, moved_in, nf = segment_check(rhs, guards_at, dense_guard, dense_peak, tensions,
                                                                 peak_rates, n_peaks, peak_index, moving, args, t,
                                                                 t_new, y, guard_dt, evals_left - nfev, work, peaks)
        nfev += nf
        if moved_in:
            moved = True
        if found == SEG_OVER_BUDGET:
            return SEG_OVER_BUDGET, t, h_last, nfev, -1, 0.0, moved
        if found == SEG_RETRY:
            return SEG_RETRY, t_hit, h_last, nfev, -1, retry, moved
        if found == SEG_EVENT:
            return SEG_EVENT, t_hit, t_new - t, nfev, k_hit, 0.0, moved
        if segment_accept(moving, on_accept, n_peaks, peak_index, args, y, work, peaks):
            moved = True
        h_last = t_new - t
        t = t_new
        h_abs = h_next
    return SEG_END, t, h_last, nfev, -1, 0.0, moved


# ---------------------------------------------------------------------------- the point load

def model_args(S: np.ndarray, law: np.ndarray, mass_kg: float, gravity_mps2: float, active: np.ndarray, na: int,
               taut: np.ndarray, kind: int, params: np.ndarray) -> tuple[Any, ...]:
    """The point load's model tuple: strings S, law codes, mass, gravity (the guards' floor), the
    taut set active[:na] (ascending) and its flags taut[i], the support motion's compiled form
    (kind, params), then scratch arrays (support state, apparent acceleration, acceleration, taut
    tensions per unit mass, two work arrays of the rigid solve).  Strings wound on a winch have
    one more row each below the N strings' rows of S (``forces.Q_*``: the stretch's quadratic of
    the drum and the string's index; S writable): each evaluation writes their L(t), L', L''
    into their rows first (``forces.wound_rows``)."""
    n = len(law)
    return (S, law, mass_kg, gravity_mps2, active, na, taut, kind, params, np.empty(STATE_SIZE), np.empty(3),
            np.empty(3), np.empty(max(n, 1)), np.empty(max(n, 1), dtype=np.int64), np.empty(max(n, 1)))


@njit_inline
def point_preamble(S: Any, law: Any, kind: int, params: Any, s12: Any, f: Any, t: float, x: Any, v: Any) -> None:
    """What every evaluation of the point load at (t, x, v) starts with (:func:`model_rhs`,
    :func:`guards_at`, given the items of their ``args``): the wound strings' rows at t (L, L',
    L'' of their drums' stretch), the support state at t into s12 and the load's apparent
    acceleration into f.  (Items, not ``args``: unpacking the tuple again would cost each array
    a reference count per evaluation.)"""
    if S.shape[0] > law.shape[0]:
        wound_rows(S, law.shape[0], t)
    support_state(kind, params, t, s12)
    # (the support state's parts and the load's state as tuples of floats: no array views to count)
    fx, fy, fz = _apparent((s12[0], s12[1], s12[2]), (s12[3], s12[4], s12[5]), (s12[6], s12[7], s12[8]),
                           (s12[9], s12[10], s12[11]), x, v)
    f[0] = fx
    f[1] = fy
    f[2] = fz


@njit
def model_rhs(t: float, y: Any, args: Any, out: Any) -> None:
    """dy/dt of the load in the mode of ``args`` (:func:`model_args`): [v, a]."""
    S, law, m, _, active, na, _, kind, params, s12, f, acc, tm, ridx, rtm = args
    x = (y[0], y[1], y[2])
    v = (y[3], y[4], y[5])
    point_preamble(S, law, kind, params, s12, f, t, x, v)
    accel_into(S, law, m, active, na, f, x, v, acc, tm, ridx, rtm)
    out[0] = y[3]
    out[1] = y[4]
    out[2] = y[5]
    out[3] = acc[0]
    out[4] = acc[1]
    out[5] = acc[2]


@njit
def guards_at(t: float, y: Any, args: Any, out: Any) -> None:
    """Every string's guard at (t, y) into out; args' acc and tm hold the acceleration and the
    taut tensions per unit mass there after."""
    S, law, m, _, active, na, taut, kind, params, s12, f, acc, tm, ridx, rtm = args
    x = (y[0], y[1], y[2])
    v = (y[3], y[4], y[5])
    point_preamble(S, law, kind, params, s12, f, t, x, v)
    guard_values(S, law, m, active, na, taut, f, x, v, acc, tm, ridx, rtm, out)


@njit_inline
def point_guards_given(args: Any, t: float, y: Any, out: Any) -> None:
    """The guards at the state of the last evaluation (its taut tensions per unit mass in args)."""
    S, law, _, _, _, _, taut, _, _, _, _, _, tm, _, _ = args
    guards_given_tensions(S, law, taut, (y[0], y[1], y[2]), (y[3], y[4], y[5]), tm, out)


@njit_inline
def point_guard_setup(args: Any, sides: Any, floor: Any) -> int:
    """Each string's event side (taut: -1) and round-off floor (``forces.guard_eps_of``)."""
    S, law, _, g_mps2, _, _, taut, _, _, _, _, _, _, _, _ = args
    n_str = len(law)
    for j in range(n_str):
        sides[j] = -1 if taut[j] else 1
        floor[j] = guard_eps_of(law, S, g_mps2, j, sides[j])
    return n_str


@njit_inline
def point_tensions(args: Any, y: Any, out: Any) -> None:
    """The taut strings' tensions (N) at the state last evaluated (``forces.step_tensions``)."""
    S, law, m, _, active, na, _, _, _, _, _, _, tm, _, _ = args
    step_tensions(S, law, m, active, na, (y[0], y[1], y[2]), (y[3], y[4], y[5]), tm, out)


@njit_inline
def point_peak_rates(args: Any, y: Any, out: Any) -> None:
    """dT/dt of the taut strings (``forces.peak_values``) at the state last evaluated."""
    S, law, _, _, active, na, _, _, _, _, _, acc, _, _, _ = args
    peak_values(S, law, active, na, (y[0], y[1], y[2]), (y[3], y[4], y[5]), acc, out)


@njit_inline
def point_n_peaks(args: Any) -> int:
    return int(args[5])


@njit_inline
def point_peak_index(args: Any, k: int) -> int:
    return int(args[4][k])


@njit_inline
def point_moving(args: Any, y: Any) -> bool:
    return bool(y[3] * y[3] + y[4] * y[4] + y[5] * y[5] > REST_SPEED2)


@njit_inline
def point_on_accept(args: Any, y: Any, f: Any) -> None:
    """A point load's state needs no re-representation."""


@njit
def dense_guard(t: float, hargs: Any) -> float:
    """Guard k on the step's dense output at t (the function ``locate`` finds the zero of)."""
    return dense_guard_of(guards_at, t, hargs)


@njit
def dense_peak(t: float, hargs: Any) -> float:
    """dT/dt of the k-th taut string on the step's dense output at t."""
    return dense_peak_of(guards_at, point_peak_rates, t, hargs)


@njit
def run_segment(args: Any, t0: float, y: Any, t_stop: float, h0: float, max_step: float, rtol: float, atol: float,
                evals_left: int, work: Any, peaks: Any, guard_dt: float = math.inf,
                ) -> tuple[int, float, float, int, int, float, bool]:
    """The point load's segment (:func:`segment_loop` over :func:`model_args`' model): ``y`` (6)
    is overwritten with the state at the returned time; ``peaks`` (one per string) is raised to
    every tension taken on the way; ``guard_dt`` the guard interval (inf: none); returns as
    :func:`segment_loop`."""
    return segment_loop(model_rhs, guards_at, point_guards_given, dense_guard, dense_peak, point_guard_setup,
                        point_tensions, point_peak_rates, point_n_peaks, point_peak_index, point_moving,
                        point_on_accept, args, t0, y, t_stop, h0, max_step, rtol, atol, evals_left, work, peaks,
                        guard_dt)
