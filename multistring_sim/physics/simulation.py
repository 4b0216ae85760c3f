"""The hybrid multi-string model, integrated event by event.

State: the load's position ``x`` and velocity ``v`` in the support frame (m, m/s).  String i
runs from anchor ``a_i`` to the load; ``r_i = |x - a_i|``, outward unit ``n_i = (x - a_i)/r_i``,
gap ``phi_i = r_i - L_i`` (<= 0; slack below zero).

Rigid strings (complementarity).  Over the set S of taut strings the tensions solve the
linear complementarity problem

    T >= 0,  w = G T - b >= 0,  T . w = 0,   G_ij = n_i . n_j,
    b_i = m (n_i . f + (|v|^2 - (n_i . v)^2) / r_i),

(``w_i = -m d2phi_i/dt2``) and the load accelerates as ``a = f - sum_i T_i n_i / m`` where
``f`` is the apparent acceleration of the support frame (``SupportState.apparent_accel_mps2``:
gravity, frame acceleration, Euler, Coriolis, centrifugal).  When more strings are taut than the
load has degrees of freedom the tensions are the minimum-norm solution, which is eq. (3.9) for
the four-string pendulum.  With three independent taut strings the load cannot move: it is at
rest, and only the tensions change with the support's motion.

An impact (a string becoming taut while the load moves outward along it) solves the impulse
complementarity problem over every string then taut,

    P >= 0,  u = G P / m - (n . v-) - r (n . v-)^+ >= 0,  P . u = 0,   v+ = v- - sum P_k n_k / m,

i.e. Newton's restitution r on each string (eq. 2.48-2.55; r = 0 by default).  For the V
(alpha < 45 deg) it removes the speed along the new string and so scales the speed by
cos(2 alpha); at alpha >= 45 deg both strings take an impulse and the load stops dead.

Elastic strings: each string is a tension-only spring-damper,
``T_i = max(0, k_i e_i + c_i de_i/dt)`` while ``e_i = r_i - L_i > 0``, ``k_i = EA / L_i``,
``c_i = 2 zeta sqrt(k_i m)``.

Between events a DOP853 integrator (scipy) advances the smooth flow; events (string taut,
tension zero) are located on its dense output with Brent's method to round-off and handled
exactly at the event.  A plastic chain of impacts whose speeds fall geometrically (the V's
string switches, a load bouncing on a string with r > 0) accumulates at a finite time: once the
speed after an impact is below ``zeno_speed_mps`` the remaining geometric series of impact
intervals is summed in closed form and the load is put at rest at the accumulation time.  When
that time lies beyond the stretch being integrated (the call's target, a breakpoint) the rest is
pending: the load takes its accumulated state at once (on the chain's strings, v = 0) and is held
there, mode SWING, until the accumulation time, where the REST event is; every call ends at its
target.  (The tail itself is not integrated: below zeno_speed_mps its hops are smaller than
TAUT_TOL_M and its integration is not exact.)

The parts: ``forces.py`` (force laws and each mode's guards, pure functions of a frozen
``Strings``), ``events.py`` (the one crossing detector and root locator, used by the compiled
stepper's callback and the dense loop), ``impacts.py`` (impulse LCP, restitution, chatter, crease
and accumulation limits), ``lcp.py`` (the least-norm LCP), ``pendulum_flow.py`` (the exact
one-string flow where the support is ``Steadiness.AT_REST_LEVEL``), ``stepper.py`` (scipy's
compiled DOP853, reused), ``state.py`` (the frozen ``HybridState``).  :class:`Simulation` holds
the current hybrid state and sequences them; ``advance_to`` is its facade.  Every loop advances
time or is counted, and a failure raises ``SimulationError`` with the simulation left as before
the call.
"""

from __future__ import annotations

import dataclasses
import importlib
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.integrate import DOP853
from scipy.optimize import brentq

from ..errors import ConfigError, SimulationError
from . import forces, jit, kernel, kinematics, lcp, point_call
from . import impacts as impulses
from . import winch as winches
from .events import CrossingDetector, Dense, first_event, located_maxima
from .geometry import LOAD
from .kinematics import (
    OWN_FORMS,
    SampledSupport,
    Steadiness,
    SupportMotion,
    SupportState,
    compiled_motion,
    steadiness_of,
)
from .model import (
    Event,
    EventKind,
    Mode,
    RigidStrings,
    Scenario,
    Snapshot,
    StringReading,
    WinchReading,
)
from .pendulum_flow import PlanarPendulumFlow
from .state import HybridState
from .stepper import CompiledDop853

Vec = list[float]
#: The held load's statics (``Simulation._held_projector``): the unit vectors n_i and P = pinv(N^T), as rows.
_Held = tuple[list[tuple[float, float, float]], list[tuple[float, float, float]]]

#: A string within this distance (m) of its full length counts as taut (rigid model).
TAUT_TOL_M = 1e-9
#: Relative speed (m/s) below which a string is neither extending nor retracting.
SPEED_TOL_MPS = 1e-11
EPS = forces.EPS
#: A load slower than this (m/s) relative to the support, with a string taut, is at rest.
REST_SPEED_MPS = 1e-12


#: The values of ``IntegratorSettings.stepper``.
STEPPERS = ('auto', 'kernel', 'scipy')


@dataclass(frozen=True)
class IntegratorSettings:
    """Accuracy and housekeeping of the event-driven integration."""

    rtol: float = 1e-13
    atol: float = 1e-13
    #: Largest integrator step (s).  Guards are checked at step ends, so a guard that crosses
    #: zero twice within one step (a tension dipping below zero and back under a fast support
    #: motion) would be missed: the cap makes the guards resolve support motion slower than
    #: about 10 Hz even while the load is at rest, where the error estimate allows any step.
    #: To resolve them finer, give ``guard_interval_s`` rather than a smaller cap (the same
    #: guarantee at a fraction of the evaluations).
    max_step_s: float = 0.05
    #: The guard interval (s): guards (and the elastic strings' tension rates that find the
    #: tension maxima) are resolved at least this finely without the step being capped there.
    #: On the kernel an accepted step longer than this has its guards evaluated on its DOP853
    #: dense output at inner points no more than this apart, each stretch between them scanned
    #: as a step end is and a crossing in it located on the dense output as within any step: a
    #: guard on its event side for longer than the interval is seen, and located to round-off,
    #: however long the tolerance lets the step be (``kernel.segment_loop``).  The scipy path
    #: (stepper 'scipy', or a motion without a compiled form) caps its step at the interval
    #: instead: the same guarantee.  None: only ``max_step_s`` resolves the guards (the
    #: behaviour before the interval, bit for bit).  The node sets it to 1 / physics_rate_hz.
    guard_interval_s: float | None = None
    #: Project the state back onto the taut strings at least this often (s of simulated time).
    reproject_interval_s: float = 1.0
    #: A plastic chain of impacts is summed to its accumulation point below this speed (m/s).
    #: Chosen where both errors are smallest: the tail model (intervals shrinking exactly like
    #: the speed) is off by O(u^2 / g l) relative, while the speed itself, set by energy, carries
    #: a round-off error g dz / u that grows as u falls (dz ~ 1e-16 m).  At 1e-4 m/s both stay
    #: below 1e-9 s on the accumulation time of a metre-scale V.
    zeno_speed_mps: float = 1e-4
    #: In the rest mode (three or more independent taut strings) the support's kinematics are
    #: scanned at this interval (s) for a tension going to zero, besides the motion's breakpoints.
    rest_scan_s: float = 0.005
    #: With the support at rest, swing a load on one string along the exact elliptic-function flow.
    closed_form_flows: bool = True
    #: Take the bulk of each segment on scipy's compiled DOP853 (events stay on the dense path);
    #: the scipy path only (see ``stepper``).
    compiled_stepper: bool = True
    #: Who steps a smooth segment: 'kernel' (physics/kernel.py: DOP853, guards, event location and
    #: peaks in compiled code -- plain Python when numba is off), 'scipy' (scipy's DOP853 and the
    #: Python detector), 'auto' (the kernel when numba compiles and the support motion has a
    #: compiled form, ``kinematics.compiled_motion``; else scipy).  A motion without a compiled
    #: form (a ``FunctionSupport``, a user's class) always takes the scipy path.
    stepper: str = 'auto'
    #: A rebound (r > 0) slower than this along the string (m/s) is taken as its chatter's limit.
    chatter_speed_mps: float = 1e-5
    #: At most this many events at one instant before the model is declared inconsistent.
    max_events_per_instant: int = 64
    #: Work bound of one ``advance_to`` call: at most ``max_steps_base + max_steps_per_s * (t1 - t0)``
    #: integrator steps (an input no real suspension sees, e.g. 1e30 m/s^2, would otherwise take
    #: steps of 1e-16 s for ever); beyond it the call raises ``SimulationError``.
    max_steps_base: int = 10_000
    max_steps_per_s: float = 1e6

    def __post_init__(self) -> None:
        for key in ('rtol', 'atol', 'reproject_interval_s', 'zeno_speed_mps', 'rest_scan_s', 'max_steps_base',
                    'max_steps_per_s'):
            value = getattr(self, key)
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigError(f'integrator.{key}', value, 'a finite number > 0')
        if not (isinstance(self.stepper, str) and self.stepper in STEPPERS):
            raise ConfigError('integrator.stepper', self.stepper, 'one of ' + ', '.join(repr(k) for k in STEPPERS))
        gi = self.guard_interval_s
        if gi is not None and not (isinstance(gi, (int, float)) and not isinstance(gi, bool) and math.isfinite(gi)
                                   and gi > 0.0):
            raise ConfigError('integrator.guard_interval_s', gi, 'a finite number > 0 (s), or none')

    @property
    def guard_dt_s(self) -> float:
        """The guard interval as the kernel takes it (``math.inf``: none)."""
        return math.inf if self.guard_interval_s is None else float(self.guard_interval_s)

    @property
    def scipy_max_step_s(self) -> float:
        """The scipy path's largest step: ``max_step_s``, capped at the guard interval."""
        return min(self.max_step_s, self.guard_dt_s)


_dot = forces.dot


class Simulation:
    """Advance a load hung by N strings from a moving support; see the module docstring.

    ``advance_to(t_s)`` integrates to ``t_s`` and returns a :class:`Snapshot` with the events
    since the previous call.  Deterministic: the same scenario, motion and call times give
    bit-identical results.
    """

    def __init__(self, scenario: Scenario, motion: SupportMotion,
                 settings: IntegratorSettings | None = None, t0_s: float = 0.0) -> None:
        self.scenario = scenario
        self.motion = motion
        self.settings = settings or IntegratorSettings()
        geo = scenario.geometry
        _check_point_load(scenario)
        self._names = geo.names
        self._anchors: list[tuple[float, float, float]] = [s.anchor_m for s in geo.strings]
        self._lengths: list[float] = [s.rest_length_m for s in geo.strings]
        self._n = len(self._anchors)
        self._m = float(scenario.mass_kg)
        self._strings = forces.Strings.of(scenario)
        rigid = scenario.strings if isinstance(scenario.strings, RigidStrings) else RigidStrings()
        self._impact_law = impulses.ImpactLaw(float(rigid.restitution), bool(rigid.lossless_switch),
                                              self.settings.chatter_speed_mps, self.settings.zeno_speed_mps)
        self._elastic = self._strings.elastic
        self._k = list(self._strings.stiffness)
        self._t = float(t0_s)
        #: The winches' drives (physics/winch.py) and, for the stretch in progress, the wound
        #: strings' rows of their drums' quadratics (forces.Q_*): the rest lengths L(t) there.
        self._drives = winches.drives_of(tuple(scenario.winches), tuple(scenario.winch_commands), self._t)
        self._drive_list = list(self._drives.values())
        self._wound = bool(self._strings.wound)
        self._wound_on = {w: tuple(i for i, st in enumerate(geo.strings) if st.winch == w) for w in self._drives}
        self._wq: tuple[tuple[float, ...], ...] = self._stretch_quads(self._t)
        self._sv_memo: tuple[float, forces.Strings] | None = None
        self._winch_emitted_t: dict[str, float] = {w: -math.inf for w in self._drives}
        x0 = scenario.initial_position_m if scenario.initial_position_m is not None else geo.rest_point_m
        self._x: Vec = [float(c) for c in x0]
        self._v: Vec = [float(c) for c in scenario.initial_velocity_mps]
        self._check_reach(self._x)
        self._active: tuple[int, ...] = ()
        self._fixed = False          # rigid: three independent taut strings hold the load still
        self._at_rest = False        # rigid: put at rest (start at rest, Zeno limit, fixed mode)
        self._pending: list[Event] = []
        self._events_total = 0
        self._last_impact: tuple[float, float] | None = None  # (t_s, speed after) of the chain
        self._peak = [0.0] * self._n         # largest tension so far (N)
        self._report_peak = [0.0] * self._n  # since the last take_interval_peaks_n
        self._snap_peak = [0.0] * self._n    # since the last snapshot
        self._h: float | None = None
        self._stepper: CompiledDop853 | None = None  # made on first use, reused
        #: The compiled kernel's model and work arrays, made on first use, reused for every segment.
        self._kernel: _KernelState | None = None
        #: The support motion's compiled form on the smooth stretch in progress (None: scipy path).
        self._form: tuple[int, np.ndarray] | None = None
        self._form_span = (0.0, 0.0)  # [t0, t_stop] of a form not made yet (_PENDING_FORM)
        self._evals_left = 0  # work bound of the advance_to in progress (rhs evaluations): what is left
        self._evals_budget = 0  # and what it started with (their difference: the evaluations so far)
        self._in_call = False  # inside advance_to (the support's states are kept: _support)
        #: A plastic chain summed to an accumulation point beyond the stretch being integrated
        #: (``_impact``): (its time, the strings it rests on, the speed it was summed from); the chain
        #: goes on impact by impact until then, so every call ends at its target.
        self._pending_rest: tuple[float, tuple[int, ...], float] | None = None
        #: The end of the smooth stretch being integrated (the call's target, a breakpoint): a chain
        #: accumulating by then is summed at once, later ones are pending (-inf outside a call).
        self._horizon = -math.inf
        self._state_memo: tuple[float, SupportState] | None = None
        self._tension_memo: tuple[tuple[Any, ...] | None, dict[int, float]] = (None, {})
        #: (x and the taut set, P) of the held load's statics (``_held_tensions``).
        self._held_memo: tuple[tuple[float, ...], _Held | None] | None = None
        self._held_memo_sub: tuple[tuple[float, ...], _Held | None] | None = None  # (``_held_subset_tensions``)
        self._last_event_t_s: float | None = None
        self._last_impact_string: int | None = None
        self._last_event_gap_s: float | None = None
        self._quiet = _QuietFloats()
        #: The tensions of the current state and what they depend on (``_current_tensions``).
        self._now_memo: tuple[Any, ...] | None = None
        self._full_memo: tuple[Vec, tuple[int, ...]] | None = None  # (x, strings at full length there)
        self._tick_settings: tuple[Any, ...] = (None,)  # (``_settings_of_ticks``, made on first use)
        if self._elastic and scenario.initial_position_m in (None, geo.rest_point_m) and not any(self._v):
            self._x = self._elastic_equilibrium(self._x)
        self._start()
        self._note_now()

    def _elastic_equilibrium(self, x0: Sequence[float]) -> Vec:
        """Static equilibrium on elastic strings under the support's state at t0 (Newton).

        Starts from the rigid rest point; each taut string stretches by about T / k.
        """
        x = np.array(x0, dtype=float)
        f = np.array(self._support(self._t).apparent_accel_mps2(list(x), [0.0, 0.0, 0.0])) * self._m
        rows = self._sv(self._t).rows
        lengths: list[float] = [float(row[forces.COL_LENGTH]) for row in rows]
        ks: list[float] = [float(row[forces.COL_STIFFNESS]) for row in rows]

        def residual(p: np.ndarray) -> np.ndarray:
            force: np.ndarray = f.copy()
            for i in range(self._n):
                n, r = self._unit(i, p.tolist())
                e = r - lengths[i]
                if e > 0.0:
                    force -= ks[i] * e * np.array(n)
            return force

        scale = max(ks) if ks else 1.0
        for _ in range(60):
            res = residual(x)
            if float(np.abs(res).max()) <= 1e-12 * self._m * self.scenario.gravity_mps2:
                break
            J = np.zeros((3, 3))
            h = 1e-9 * max(1.0, float(np.abs(x).max()))
            for k in range(3):
                dx = np.zeros(3)
                dx[k] = h
                J[:, k] = (residual(x + dx) - residual(x - dx)) / (2 * h)
            if float(np.abs(J).max()) < 1e-9 * scale:
                # No string stretched yet: fall along the apparent gravity until one is.
                x = x + f / (self._m * scale)
                continue
            x = x - np.linalg.lstsq(J, res, rcond=1e-12)[0]
        return [float(c) for c in x]

    # ------------------------------------------------------------------ public API

    @property
    def t_s(self) -> float:
        return self._t

    @property
    def peak_tension_n(self) -> dict[str, float]:
        """Largest tension each string carried so far, N: every instant it jumps (t = 0, a catch,
        a restart) and its located maxima between, whatever the step size."""
        return dict(zip(self._names, self._peak, strict=True))

    def take_interval_peaks_n(self) -> dict[str, float]:
        """Largest tension of each string since the previous call (or the start), N, including
        the current instant; the next interval starts from the current tensions."""
        now = self._current_tensions()
        out = {name: max(p, T) for name, p, T in zip(self._names, self._report_peak, now, strict=True)}
        self._report_peak = list(now)
        return out

    take_interval_peaks = take_interval_peaks_n

    @property
    def events_total(self) -> int:
        return self._events_total

    def advance_to(self, t_s: float) -> Snapshot:
        """Integrate to ``t_s`` (>= the current time) and return the state there.

        Raises ``SimulationError`` (never loops, never returns a non-finite state) when the
        support's kinematics or the state become non-finite, the work bound of the call
        (``IntegratorSettings.max_steps_base/per_s``) is exceeded, or an event cannot be
        resolved; the simulation is then left exactly as it was before the call, and
        :meth:`restart_from` or :meth:`reset_to_rest` carry on from a state of the caller's choice.
        """
        if not math.isfinite(t_s):
            raise ConfigError('t_s', t_s, 'a finite time')
        if t_s < self._t - 1e-12:
            raise ConfigError('t_s', t_s, f'a time >= the simulation time {self._t}')
        out = None  # the call's first kernel segment, run ahead on a node's every tick
        if type(self.motion) is SampledSupport and not self._drive_list:
            out = self._sampled_segment(t_s)
            if out is not None:
                snap = self._sampled_end(t_s, out)
                if snap is not None:
                    return snap
        saved = self._save()
        self._in_call = True  # the motion cannot change until the call returns: its states may be kept
        try:
            try:
                with self._quiet:  # numpy's over/invalid/divide ignored: non-finite numbers are checked
                    if out is None:
                        self._advance(t_s)
                    else:  # an event (or else): the general path goes on from that segment
                        self._advance_taken(t_s, out)
            except SimulationError:
                self._restore(saved)
                raise
            except (ArithmeticError, ValueError, np.linalg.LinAlgError) as exc:
                # numpy/scipy refusing non-finite or degenerate numbers deep inside a step
                t_fail = self._t
                self._restore(saved)
                raise SimulationError(f'{type(exc).__name__}: {exc}', t_fail, self._state_repr()) from exc
            for drive in self._drive_list:
                drive.forget_before(self._t)  # a live node's drives stay bounded
            return self.snapshot()
        finally:
            self._in_call, self._state_memo, self._horizon = False, None, -math.inf

    def _sampled_segment(self, t_s: float) -> tuple[Any, ...] | None:
        """The first kernel segment of ``advance_to(t_s)`` run ahead, exactly as the general path
        runs it, where that segment is the whole call's: a SampledSupport (no winch) advanced from
        within its last interval to its last sample's time (no breakpoint inside), no plastic chain
        pending, not held, the kernel stepping, rigid strings on at most two taut strings (projected
        in the kernel, the end's tensions taken there) or elastic ones.  ``run_packed``'s result, or
        None (nothing run, nothing changed but caches) where the general path does something else first."""
        motion: SampledSupport = self.motion  # type: ignore[assignment]
        t0 = self._t
        kc = self._tick_settings
        if kc[0] is not self.settings:
            kc = self._tick_settings = self._settings_of_ticks()
        active = self._active
        if (not motion.holds_last_interval(t0, t_s) or t_s > t0 + kc[1]
                or self._pending_rest is not None or self._fixed or len(active) > kc[2]):
            return None
        # What _advance, _advance_smooth (no closed-form flow: a SampledSupport is VARYING),
        # _integrate_segment, _integrate_segment_kernel and _run_kernel do up to run_packed's call:
        self._evals_left = self._evals_budget = int(16 * (kc[3] + kc[4] * (t_s - t0)))
        first = self._first_step(t_s, None)
        ks = self._kernel if self._kernel is not None else self._make_kernel()
        if active != ks._key:
            ks.set_taut(active)
        return self._sampled_run(ks, motion, t0, t_s, first, kc)

    def _sampled_run(self, ks: _KernelState, motion: SampledSupport, t0: float, t_s: float, first: float,
                     kc: tuple[Any, ...]) -> tuple[Any, ...] | None:
        """:meth:`_sampled_segment`'s kernel call: the motion's form on [t0, t_s] -- its last interval
        [ts[-2], t_s) (``SampledSupport.compiled`` -> ``_params_at``), made by this very call
        (``point_call.INTERVAL``) into fresh arrays the motion keeps (``last_interval``), unless kept
        already -- and ``_end_request``'s flags and row (rigid: the motion's ``state_row`` at t_s, its end row)."""
        rigid = bool(self._active) and not self._elastic
        flags = point_call.END_TENSIONS | point_call.PROJECT if rigid else point_call.END_TENSIONS
        if rigid and jit.ENABLED:  # (numba off: the peaks' plain Python, as the general path takes them)
            flags |= point_call.EVENT_TENSIONS
        lo, hi, r0, r1, params, made_row = motion.last_interval()
        # (the row state_row(t_s) gives: made or kept by last_interval; self._form: _advance_taken's)
        row = motion.last_sample_row() if rigid else None
        if made_row is not None:  # (filled by the call)
            flags |= point_call.INTERVAL
            end_row = made_row
        else:
            end_row = row if row is not None else ks.no_row
        ks.end_token = (motion.state_row, row) if rigid else None
        x0, x1, x2 = self._x
        v0, v1, v2 = self._v
        fb, ib, bb = ks.buffers
        args = (fb, ib, bb, params, end_row, kinematics.MOTION_LINEAR, t0, x0, x1, x2, v0, v1, v2, t_s, first,
                kc[5], kc[6], kc[7], self._evals_left, flags, kc[8], lo, hi, r0, r1)
        out: tuple[Any, ...] | None = ks.run(*args) if jit.ENABLED else self._plain_run(ks, motion, args)
        return None if out is None or out[0] == point_call.UNPROJECTED else out

    def _plain_run(self, ks: _KernelState, motion: SampledSupport, args: tuple[Any, ...]) -> tuple[Any, ...] | None:
        """``run_packed`` as plain Python (numba off), as quiet as the general path; None on an error
        there (the general path then takes it as it does), the motion's interval unkept."""
        try:
            with self._quiet:
                return ks.run(*args)  # type: ignore[no-any-return]
        except (ArithmeticError, ValueError, np.linalg.LinAlgError):
            motion.forget_interval()  # maybe unfilled: made again when asked for
            return None

    def _settings_of_ticks(self) -> tuple[Any, ...]:
        """:meth:`_sampled_segment`'s settings: the settings object they are of, the reprojection
        interval, the most taut strings it takes (none, -1, where the kernel does not step these
        segments: ``_compiles``, no string wound; rigid two: the kernel projects on two at most),
        the work bound's two terms, the largest step, the tolerances and the guard interval as the
        kernel takes it (``guard_dt_s``)."""
        st = self.settings
        most = -1 if not self._compiles or self._wound else self._n if self._elastic else 2
        return (st, st.reproject_interval_s, most, st.max_steps_base, st.max_steps_per_s, st.max_step_s, st.rtol,
                st.atol, st.guard_dt_s)

    def _sampled_end(self, t_s: float, out: tuple[Any, ...]) -> Snapshot | None:
        """``advance_to``'s end after :meth:`_sampled_segment`'s segment when it reached t_s with no
        event, a finite state and the end's tensions taken: the general path's state changes
        (_integrate_segment_kernel's, the end of _advance and advance_to) and its snapshot; else None
        (nothing changed)."""
        (status, t, _, _, _, _, _, _, ended, y0, y1, y2, y3, y4, y5) = out
        if status != kernel.SEG_END or not ended or not math.isfinite(t + y0 + y1 + y2 + y3 + y4 + y5):
            return None  # (a non-finite state: the general path raises)
        ks = self._kernel
        assert ks is not None
        self._take_segment(ks, out, t_s, t_s)
        memo = self._now_memo
        assert memo is not None
        return self._snapshot_of(memo[7])  # the end's tensions (the memo's, as _current_tensions reads them)

    def _advance_taken(self, t_s: float, out: tuple[Any, ...]) -> None:
        """:meth:`_advance` to t_s from the first segment of its one smooth stretch, run already
        (``_sampled_segment``: no breakpoint, winch, pending chain inside; not held)."""
        motion: SampledSupport = self.motion  # type: ignore[assignment]
        seg = motion.kept_interval()
        assert seg is not None
        self._form = (kinematics.MOTION_LINEAR, seg[2])  # the stretch's (_sampled_run's interval)
        self._horizon = t_s
        self._advance_smooth(t_s, out)
        self._check_state()

    def _advance(self, t_s: float) -> None:
        """Smooth stretches between the motion's breakpoints, within the call's work bound."""
        st = self.settings
        # DOP853 takes 12 evaluations a step (more on rejected steps): count evaluations.
        self._evals_left = self._evals_budget = int(16 * (st.max_steps_base
                                                         + st.max_steps_per_s * max(0.0, t_s - self._t)))
        checked = False
        if self._drives:
            self._check_support(self._t)
            checked = True
            self._winch_breakpoint()  # a command at the current time takes effect here
        while self._t < t_s:
            bps = self._breakpoints(t_s)
            t_stop = bps[0] if bps else t_s
            wbps = self._winch_breakpoints(self._t, t_stop) if self._drives else ()
            if wbps:
                t_stop = wbps[0]
            self._form = self._stretch_form(t_stop)
            if self._form is None and not checked:
                # A Python motion's kinematics, checked before any solve sees them (a compiled
                # form's are checked by the kernel: a non-finite state stops it, named).
                self._check_support(self._t)
                checked = True
            self._horizon = t_stop
            self._advance_smooth(t_stop)
            if self._t >= t_stop:
                if bps and t_stop == bps[0]:
                    self._check_support(self._t)
                    self._on_breakpoint()
                if wbps:
                    self._winch_breakpoint()
        self._check_state()

    def _breakpoints(self, t_s: float) -> Sequence[float]:
        """The motion's breakpoints in (t, t_s) (kinematics' own motions give no other)."""
        bps = self.motion.breakpoints_s(self._t, t_s)
        if type(self.motion) in OWN_FORMS or not bps:
            return bps
        return [b for b in bps if b > self._t]

    def restart_from(self, state: HybridState | Snapshot | Sequence[float], t_s: float | None = None) -> None:
        """Carry on from ``state`` at ``t_s`` (default: the state's time, else the current time).

        ``state`` is a :class:`HybridState` (from :meth:`checkpoint`: taken as it is, exactly),
        a :class:`Snapshot` (e.g. the last good one) or ``[x, y, z, vx, vy, vz]`` (support frame,
        m and m/s); for the last two the taut set is derived afresh there (as at the start).  The
        pending events, the event count and the peak tensions are kept.  A position no rigid
        string can reach raises ``ConfigError``.
        """
        if isinstance(state, HybridState):
            if not all(0 <= i < self._n for i in state.taut):
                raise ConfigError('state.taut', state.taut, f'string indices in [0, {self._n})')
            self._apply(state if t_s is None else dataclasses.replace(state, t_s=float(t_s)))
            return
        if isinstance(state, Snapshot):
            x, v = list(state.position_m), list(state.velocity_mps)
            t = state.t_s if t_s is None else t_s
        else:
            vals = [float(c) for c in state]
            if len(vals) != 6:
                raise ConfigError('state', list(state), '[x, y, z, vx, vy, vz]')
            x, v = vals[:3], vals[3:]
            t = self._t if t_s is None else t_s
        if not (math.isfinite(t) and all(math.isfinite(c) for c in (*x, *v))):
            raise ConfigError('state', (t, *x, *v), 'a finite time, position and velocity')
        self._check_reach(x)
        self._reset_mode(float(t), [float(c) for c in x], [float(c) for c in v])

    def reset_to_rest(self, t_s: float) -> None:
        """Carry on from the load at rest at its rest point (elastic: static equilibrium) at ``t_s``."""
        if not math.isfinite(t_s):
            raise ConfigError('t_s', t_s, 'a finite time')
        x = list(self.scenario.geometry.rest_point_m)
        self._reset_mode(float(t_s), x, [0.0, 0.0, 0.0])
        if self._elastic:
            self._x = self._elastic_equilibrium(self._x)
            self._reset_mode(self._t, self._x, [0.0, 0.0, 0.0])

    def _reset_mode(self, t_s: float, x: Vec, v: Vec) -> None:
        self._pending_rest = None
        self._t, self._x, self._v = t_s, x, v
        self._active, self._fixed, self._at_rest = (), False, False
        self._last_impact = None
        self._h = None
        self._last_event_t_s = self._last_impact_string = self._last_event_gap_s = None
        self._start()
        self._note_now()

    def checkpoint(self) -> HybridState:
        """The current hybrid state, frozen (``restart_from`` goes on from it exactly)."""
        x, v = self._x, self._v
        return HybridState(self._t, (x[0], x[1], x[2]), (v[0], v[1], v[2]), self._active, self._fixed,
                           self._at_rest, self._last_impact, self._last_impact_string, self._last_event_t_s,
                           self._last_event_gap_s, self._h,
                           tuple((name, d.checkpoint()) for name, d in self._drives.items()), self._pending_rest)

    def _apply(self, hs: HybridState) -> None:
        self._pending_rest = hs.pending_rest
        self._t, self._x, self._v = hs.t_s, list(hs.position_m), list(hs.velocity_mps)
        self._active, self._fixed, self._at_rest = hs.taut, hs.held, hs.at_rest
        self._last_impact, self._last_impact_string = hs.chain, hs.last_impact_string
        self._last_event_t_s, self._last_event_gap_s, self._h = hs.last_event_t_s, hs.last_event_gap_s, hs.step_s
        if self._drives:
            self._drives = winches.restored_drives(tuple(self.scenario.winches), hs.winch_drives)
            self._drive_list = list(self._drives.values())
            self._winch_emitted_t = {w: hs.t_s for w in self._drives}
            self._set_quads(self._stretch_quads(hs.t_s))

    def _save(self) -> tuple[Any, ...]:
        """The hybrid state (checkpoint's fields, without building one) and the bookkeeping
        (events, peaks) to return to after a failure."""
        # The events only grow during an advance (appended, never rewritten): their count will do.
        # The position and velocity lists are replaced, never changed in place: they will do too.
        return (self._t, self._x, self._v, self._active, self._fixed, self._at_rest,
                self._last_impact, self._last_impact_string, self._last_event_t_s, self._last_event_gap_s, self._h,
                len(self._pending), self._events_total, self._peak[:], self._report_peak[:], self._snap_peak[:],
                self._wq, dict(self._winch_emitted_t) if self._winch_emitted_t else self._winch_emitted_t,
                self._pending_rest)

    def _restore(self, saved: tuple[Any, ...]) -> None:
        (t, x, v, self._active, self._fixed, self._at_rest, self._last_impact, self._last_impact_string,
         self._last_event_t_s, self._last_event_gap_s, self._h, pending, total, peak, report, snap, wq,
         self._winch_emitted_t, self._pending_rest) = saved
        if wq != self._wq:
            self._set_quads(wq)
        self._t, self._x, self._v = t, list(x), list(v)
        self._pending, self._events_total = self._pending[:pending], total
        self._peak, self._report_peak, self._snap_peak = list(peak), list(report), list(snap)

    def _state_repr(self) -> tuple[float, ...]:
        return (*self._x, *self._v)

    def _check_support(self, t: float) -> None:
        self._support(t)  # raises SimulationError on non-finite kinematics

    def _check_state(self) -> None:
        if not _all_finite((self._t, *self._x, *self._v)):
            raise SimulationError('non-finite state', self._t, self._state_repr())

    def _over_budget(self, t: float, y: Sequence[float] | np.ndarray) -> SimulationError:
        st = self.settings
        return SimulationError(f'more than {st.max_steps_base} + {st.max_steps_per_s:g} per s of simulated time '
                               'integrator steps in one advance (integrator.max_steps_base/per_s)',
                               t, tuple(float(c) for c in y))

    def snapshot(self) -> Snapshot:
        """The current state, taking the events accumulated since the last snapshot."""
        return self._snapshot_of(self._current_tensions())

    def _snapshot_of(self, tensions: Sequence[float]) -> Snapshot:
        """:meth:`snapshot` with the current state's tensions (``_current_tensions``)."""
        events = tuple(self._pending)
        self._pending = []
        snap_peak = self._snap_peak
        x0, x1, x2 = self._x
        v0, v1, v2 = self._v
        active, names = self._active, self._names
        readings = []
        for i, (a0, a1, a2) in enumerate(self._anchors):
            d0, d1, d2 = x0 - a0, x1 - a1, x2 - a2
            r = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            rate = (d0 * v0 + d1 * v1 + d2 * v2) / r if r > 0 else 0.0
            T = float(tensions[i])
            p = snap_peak[i]
            readings.append(_string_reading(names[i], r, rate, T, i in active, float(T if p < T else p)))
        self._snap_peak = list(tensions)
        winch_readings = self._winch_readings(tensions) if self._drives else ()
        return _snapshot(self._t, (x0, x1, x2), (v0, v1, v2), tuple(readings), self._mode(tensions), events,
                         winch_readings)

    def _current_tensions(self) -> list[float]:
        """:meth:`_tensions` of the current state (do not modify the list), kept for the next
        asker (the snapshot's are take_interval_peaks_n's) while the state, the taut set, the
        wound strings' stretch and -- for rigid strings, whose tensions depend on it -- the
        support's state object at that time (``motion.state(t)`` returning the very object the
        tensions were computed with: a SampledSupport at its last sample) stay the same."""
        memo = self._now_memo
        t = self._t
        if (memo is not None and memo[1] is self._x and memo[2] is self._v and memo[0] == t
                and memo[3] == self._active and memo[4] == self._fixed and memo[5] is self._wq
                and memo[8] is self.motion and (memo[6] is None or memo[6][0](t) is memo[6][1])):
            tensions: list[float] = memo[7]
            return tensions
        token = None if self._elastic or not self._active else (self.motion.state, self._support(t))
        tensions = self._tensions(t, self._x, self._v)
        self._now_memo = (t, self._x, self._v, self._active, self._fixed, self._wq, token, tensions, self.motion)
        return tensions

    def state_vector(self) -> np.ndarray:
        """``[x, y, z, vx, vy, vz]`` now (a copy)."""
        return np.array(self._x + self._v)

    # ------------------------------------------------------------------ geometry helpers

    def _gap(self, i: int, x: Sequence[float]) -> float:
        return forces.gap(self._sv(self._t), i, x)

    # ------------------------------------------------------------------ winches

    def _sv(self, t: float) -> forces.Strings:
        """The strings at t: with strings wound on winches, their rows at t of the stretch in
        progress (``forces.Strings.at``); else the strings themselves."""
        if not self._wound:
            return self._strings
        memo = self._sv_memo
        if memo is not None and memo[0] == t:
            return memo[1]
        sv = self._strings.at(self._wq, t)
        self._sv_memo = (t, sv)
        return sv

    def _stretch_quads(self, t: float) -> tuple[tuple[float, ...], ...]:
        """The wound strings' rows of the stretch that starts at t (each drum's segment there)."""
        if not self._strings.wound:
            return ()
        segs = []
        for name in self._strings.winch_names:
            seg = self._drives[name].segment_at(t)
            segs.append((seg.t0_s, seg.L0_m, seg.v0_mps, seg.a_mps2))
        return self._strings.wound_quads(segs)

    def _moving(self, active: Sequence[int]) -> bool:
        """Whether a string of ``active`` is wound on a drum that moves in this stretch."""
        if not self._wound:
            return False
        for p, i in enumerate(self._strings.wound):
            q = self._wq[p]
            if i in active and (q[forces.Q_V0] != 0.0 or q[forces.Q_A] != 0.0):
                return True
        return False

    def _winch_breakpoint(self) -> None:
        """At the current time: the drums' events there, and where a drum's segment changes (a
        command, a limit, a stop) the taut set afresh (a jump of L' is an impact or a snatch, a jump
        of L'' may make a rigid string let go)."""
        t = self._t
        for name, drive in self._drives.items():
            if t > self._winch_emitted_t[name]:
                kinds = drive.events_at(t)
                if kinds:
                    self._winch_emitted_t[name] = t
                for kind in kinds:
                    wound = self._wound_on[name]
                    speed = math.sqrt(_dot(self._v, self._v))
                    self._pending.append(Event(t, EventKind(kind), self._names[wound[0]] if wound else None,
                                               speed, speed, name))
                    self._events_total += 1
        new = self._stretch_quads(t)
        if new == self._wq:
            return
        self._set_quads(new)
        self._h = None
        if self._elastic:
            before = self._active
            self._resolve(t)
            speed = math.sqrt(_dot(self._v, self._v))
            for i in self._active:
                if i not in before:
                    n, _ = self._unit(i, self._x)
                    rel = _dot(n, self._v) - self._sv(t).rows[i][forces.COL_RATE]
                    self._emit(EventKind.IMPACT if rel > SPEED_TOL_MPS else EventKind.TAUT, i, speed, speed)
            for i in before:
                if i not in self._active:
                    self._emit(EventKind.SLACK, i, speed, speed)
            if before and not self._active:
                self._emit(EventKind.FREE_FLIGHT, None, speed, speed)
            return
        self._resolve(t)

    def _set_quads(self, quads: tuple[tuple[float, ...], ...]) -> None:
        self._wq = quads
        self._sv_memo = None
        if self._kernel is not None:
            self._kernel.set_wound(quads)

    def _winch_breakpoints(self, t0: float, t1: float) -> list[float]:
        out: set[float] = set()
        for drive in self._drive_list:
            out.update(drive.breakpoints_s(t0, t1))
        return sorted(out)

    @property
    def winch_drives(self) -> dict[str, winches.WinchDrive]:
        """The winches' drives by name (their commands, segments and events so far)."""
        return dict(self._drives)

    def _drive_for(self, name: str, t_s: float | None) -> tuple[winches.WinchDrive, float]:
        if name not in self._drives:
            raise ConfigError('winch', name, 'one of the winches ' + (', '.join(self._drives) or '(none)'))
        t = self._t if t_s is None else t_s
        if isinstance(t, bool) or not isinstance(t, (int, float)) or not math.isfinite(t):
            raise ConfigError('t_s', t_s, 'a finite time in s')
        if t < self._t:
            raise ConfigError('t_s', t_s, f'a time >= the simulation time {self._t} s (not in the past)')
        return self._drives[name], float(t)

    def command_winch(self, name: str, speed_mps: float, t_s: float | None = None) -> bool:
        """From ``t_s`` (default: now) on, drive winch ``name`` towards the line speed ``speed_mps``
        (payout positive) within its limits; releases its brake.  Returns whether the speed was
        clamped (to the speed limit, or by an end stop).  Refused (``ConfigError``) for an unknown
        winch, a speed or time that is not finite, a time in the past or before the winch's
        previous command."""
        drive, t = self._drive_for(name, t_s)
        if isinstance(speed_mps, bool) or not isinstance(speed_mps, (int, float)) or not math.isfinite(speed_mps):
            raise ConfigError('speed_mps', speed_mps, 'a finite line speed in m/s')
        return drive.command(winches.WinchCommand(t, float(speed_mps)))

    def brake_winch(self, name: str, t_s: float | None = None) -> None:
        """From ``t_s`` (default: now) on, brake winch ``name`` (at its brake's deceleration, or
        at once); refused as :meth:`command_winch`."""
        drive, t = self._drive_for(name, t_s)
        drive.command(winches.WinchCommand(t, None, brake=True))

    def _winch_readings(self, tensions: Sequence[float]) -> tuple[WinchReading, ...]:
        out = []
        for name, drive in self._drives.items():
            L, Ld, _ = drive.state(self._t)
            T = 0.0
            for i in self._wound_on[name]:
                T += tensions[i]
            out.append(WinchReading(name, L, Ld, T, drive.braked(self._t)))
        return tuple(out)

    def _unit(self, i: int, x: Sequence[float]) -> tuple[list[float], float]:
        return forces.unit(self._strings, i, x)

    def _check_reach(self, x: Sequence[float]) -> None:
        if self._elastic:
            return
        for i in range(self._n):
            gap = self._gap(i, x)
            if gap > 1e-7:
                raise ConfigError('initial.position_m', list(x),
                                  f'a point within reach of every string ({self._names[i]} would be '
                                  f'stretched {gap:.3g} m past its rest length)')

    def _project(self, x: Vec, v: Vec, active: Sequence[int]) -> tuple[Vec, Vec]:
        """Put x exactly on the taut strings' spheres (Gauss-Newton) and v in their tangent space."""
        if not active:
            return x, v
        if self._wound:
            return self._project_wound(x, v, active)
        if len(active) <= 2:  # one sphere radially, two in closed form: the kernel's own projection
            small = self._project_small(x, v, active)
            if small is not None:
                return small
        elif not any(v) and all(abs(self._gap(i, x)) < 1e-15 for i in active):
            return x, v  # on every sphere already, not moving (a load at rest)
        xa = np.array(x)
        for _ in range(3):
            rows, res = [], []
            for i in active:
                d = xa - np.array(self._anchors[i])
                r = float(np.linalg.norm(d))
                rows.append(d / r)
                res.append(r - self._lengths[i])
            J = np.array(rows)
            if max(abs(e) for e in res) < 1e-15:
                break
            xa = xa - np.linalg.lstsq(J, np.array(res), rcond=1e-12)[0]
        J = np.array([self._unit(i, xa.tolist())[0] for i in active])
        va = np.array(v)
        va = va - J.T @ np.linalg.lstsq(J @ J.T, J @ va, rcond=1e-12)[0]
        return xa.tolist(), va.tolist()

    def _project_small(self, x: Vec, v: Vec, active: Sequence[int]) -> tuple[Vec, Vec] | None:
        """``point_call.project_taut`` onto one or two strings (its machine code on the kernel state's
        scratch once the buffers are made); None where its closed form refuses (nearly parallel)."""
        ks = self._kernel
        if ks is not None and ks.project is not None:
            y, idx = ks.project_y, ks.min_norm_idx
            y[0], y[1], y[2] = x
            y[3], y[4], y[5] = v
            for k, i in enumerate(active):
                idx[k] = i
            ok = ks.project(self._strings.packed[0], idx, len(active), y)
        else:
            y = np.array([*x, *v])
            ok = point_call.project_taut(self._strings.packed[0], np.array(active, dtype=np.int64), len(active), y)
        return (y[0:3].tolist(), y[3:6].tolist()) if ok else None

    def _project_wound(self, x: Vec, v: Vec, active: Sequence[int]) -> tuple[Vec, Vec]:
        """:meth:`_project` with rest lengths L_i(t) and rates L'_i(t) (now): x on the spheres
        |x - a_i| = L_i (Gauss-Newton), v with n_i . v = L'_i (the minimum-norm correction)."""
        rows = self._sv(self._t).rows
        if len(active) == 1:
            i = active[0]
            n, r = self._unit(i, x)
            a, L, Ld = self._anchors[i], rows[i][forces.COL_LENGTH], rows[i][forces.COL_RATE]
            nv = _dot(n, v) - Ld
            return ([a[0] + L * n[0], a[1] + L * n[1], a[2] + L * n[2]],
                    [v[0] - nv * n[0], v[1] - nv * n[1], v[2] - nv * n[2]])
        xa = np.array(x)
        for _ in range(3):
            J = np.array([self._unit(i, xa.tolist())[0] for i in active])
            res = np.array([self._unit(i, xa.tolist())[1] - rows[i][forces.COL_LENGTH] for i in active])
            if float(np.abs(res).max()) < 1e-15:
                break
            xa = xa - np.linalg.lstsq(J, res, rcond=1e-12)[0]
        J = np.array([self._unit(i, xa.tolist())[0] for i in active])
        va = np.array(v)
        ld = np.array([rows[i][forces.COL_RATE] for i in active])
        va = va - J.T @ np.linalg.lstsq(J @ J.T, J @ va - ld, rcond=1e-12)[0]
        return xa.tolist(), va.tolist()

    def _rank(self, active: Sequence[int], x: Sequence[float]) -> int:
        """The rank of the taut strings' unit vectors (tolerance 1e-9): at most len(active)."""
        if len(active) <= 1:
            return len(active)
        J = np.array([self._unit(i, x)[0] for i in active])
        return int(np.linalg.matrix_rank(J, tol=1e-9))

    # ------------------------------------------------------------------ forces

    def _support(self, t: float) -> SupportState:
        """The support's state at t; within an advance_to the last one asked for is kept (the
        breakpoint's check and the snapshot ask for the same instant)."""
        memo = self._state_memo
        if memo is not None and memo[0] == t:
            return memo[1]
        st = self.motion.state(t)
        if not _all_finite((*st.linear_accel_mps2, *st.angular_velocity_rps, *st.angular_accel_rps2,
                            *st.gravity_mps2)):  # a Python motion gone wrong: never integrated
            raise SimulationError(f'non-finite support kinematics {st}', t, self._state_repr())
        if self._in_call:
            self._state_memo = (t, st)
        return st

    def _rigid_tensions(self, t: float, x: Sequence[float], v: Sequence[float],
                        active: Sequence[int], lcp: bool) -> dict[int, float]:
        """Tensions of the strings in ``active`` (the LCP over them if ``lcp``, else the solve)."""
        if not active:
            return {}
        f = self._support(t).apparent_accel_mps2(x, v)
        key = (f, *x, *v, *active, lcp, self._wq)
        if key == self._tension_memo[0]:  # the same problem again (a load held still, a snapshot)
            return dict(self._tension_memo[1])
        out = self._held_tensions(f, x, v, active) if lcp and len(active) >= 3 and not self._wound else None
        if out is None:
            if not lcp and jit.ENABLED:
                out = self._min_norm_compiled(t, f, x, v, active)
            else:
                out = self._small_lcp_compiled(f, x, v, active) if lcp and len(active) <= 2 else None
                if out is None:
                    out = forces.rigid_tensions(self._sv(t), f, x, v, active, lcp)
        self._tension_memo = (key, out)
        return dict(out)

    def _held_tensions(self, f: Sequence[float], x: Sequence[float], v: Sequence[float],
                       active: tuple[int, ...] | Sequence[int]) -> dict[int, float] | None:
        """The tension LCP over ``active`` for a load at rest (v = 0) when its answer is clear:
        every string pulls, clearly.

        At rest b = m N f (N: the strings' unit vectors as rows), in the range of G = N N^T, so
        with N of rank 3 the least-norm solution of G T = b -- the LCP's answer when it is
        positive -- is T = m P f, P = N (N^T N)^-1 = pinv(N^T), which depends on x and the set
        only: kept while the load is held there (one 3-vector product per call instead of the
        LCP).  Taken only when every T_i clears the LCP's tolerance band by the margin of
        ``lcp._clear`` (2 tol + 1e-8 of the tensions) and N is well conditioned; anything else
        (a tension near zero, a slack string, nearly coplanar strings) returns None: the LCP.
        """
        if v[0] != 0.0 or v[1] != 0.0 or v[2] != 0.0:
            return None
        key = (x[0], x[1], x[2], *active)
        memo = self._held_memo
        if memo is None or memo[0] != key:
            memo = (key, self._held_projector(x, active))
            self._held_memo = memo
        if memo[1] is None:
            return None
        N, P = memo[1]
        m = self._m
        f0, f1, f2 = f
        T = [m * (p0 * f0 + p1 * f1 + p2 * f2) for p0, p1, p2 in P]
        # the LCP's tolerance (forces.rigid_tensions): 1e-10 m (|g| + max_i |b_i| / m + 1), b_i = m n_i . f
        nf = max([abs(n0 * f0 + n1 * f1 + n2 * f2) for n0, n1, n2 in N])
        tol = 1e-10 * m * (abs(self.scenario.gravity_mps2) + nf + 1.0)
        if min(T) <= 2.0 * tol + lcp.MARGIN_RTOL * max(T):
            return self._held_subset_tensions(f, x, active, tol)
        return dict(zip(active, T, strict=True))

    def _held_subset_tensions(self, f: Sequence[float], x: Sequence[float], active: Sequence[int],
                              tol: float) -> dict[int, float] | None:
        """The tension LCP over ``active`` (the strings at full length) for a load at rest held by
        its taut set S (``_active``, three or more of them, a strict subset): T_S = m pinv(N_S^T) f
        and 0 for the others, when that answer is clear.

        At rest every T >= 0 with N^T T = m f solves the LCP (w = 0 for all), and of those the
        least-norm one -- the LCP's answer -- is (T_S, 0) exactly when T_S > 0 and each other
        string j has n_j . lambda <= 0, lambda = N_S^-1 T_S = m (N_S^T N_S)^-1 f (the KKT
        conditions of min |T|^2 over that set; the multiplier of T_j >= 0 is -n_j . lambda).
        Taken when both hold by the margin of :meth:`_held_tensions` (a string clearly slack, the
        others clearly pulling); anything else returns None: the LCP.  (A held load whose string
        let go stays on that string's sphere: the four-string ramp after s3's release.)"""
        sub = self._active
        if len(sub) < 3 or len(sub) >= len(active) or not set(sub) <= set(active):
            return None
        key = (x[0], x[1], x[2], *sub)
        memo = self._held_memo_sub
        if memo is None or memo[0] != key:
            memo = (key, self._held_projector(x, sub))
            self._held_memo_sub = memo
        if memo[1] is None:
            return None
        _, P = memo[1]
        m = self._m
        f0, f1, f2 = f
        T = [m * (p0 * f0 + p1 * f1 + p2 * f2) for p0, p1, p2 in P]
        margin = 2.0 * tol + lcp.MARGIN_RTOL * max(T)
        if min(T) <= margin:
            return None
        out = dict(zip(sub, T, strict=True))
        lam = _lambda_of(P, T)
        for j in active:
            if j not in out:
                n, _ = self._unit(j, x)
                if not n[0] * lam[0] + n[1] * lam[1] + n[2] * lam[2] < -margin:
                    return None
                out[j] = 0.0
        return {i: out[i] for i in active}

    def _held_projector(self, x: Sequence[float], active: Sequence[int]) -> _Held | None:
        """N (rows n_i) and P = pinv(N^T) (rows p_i) of :meth:`_held_tensions`, or None unless N
        is of rank 3 by a wide margin (its smallest singular value above 1e-4 of its largest)."""
        rows = [tuple(self._unit(i, x)[0]) for i in active]
        N = np.array(rows)
        sv = np.linalg.svd(N, compute_uv=False)
        if not sv[-1] >= 1e-4 * sv[0]:
            return None
        P = [(float(a), float(b), float(c)) for a, b, c in np.linalg.pinv(N.T).tolist()]
        return [(a, b, c) for a, b, c in rows], P

    def _min_norm_compiled(self, t: float, f: Sequence[float], x: Sequence[float], v: Sequence[float],
                           active: Sequence[int]) -> dict[int, float]:
        """``forces.rigid_tensions(..., lcp=False)``: the same minimum-norm solve, compiled
        (``forces.rigid_min_norm``; its plain-Python run costs ~25 us in numpy's lstsq wrapper)."""
        ks = self._kernel if self._kernel is not None else self._make_kernel()
        nr = len(active)
        buf, idx, T = ks.fxv, ks.min_norm_idx, ks.min_norm_T
        buf[0], buf[1], buf[2] = f
        buf[3], buf[4], buf[5] = x
        buf[6], buf[7], buf[8] = v
        for k, i in enumerate(active):
            idx[k] = i
        if ks.n_wound:
            forces.wound_rows(ks.rows, self._n, t)
        forces.rigid_min_norm(ks.rows, self._m, buf[0:3], buf[3:6], buf[6:9], idx, nr, T)
        return {i: float(T[k]) for k, i in enumerate(active)}

    def _small_lcp_compiled(self, f: Sequence[float], x: Sequence[float], v: Sequence[float],
                            active: Sequence[int]) -> dict[int, float] | None:
        """``forces.rigid_tensions(..., lcp=True)`` of one or two strings (not wound) compiled on the
        kernel's buffers (``point_call.taut_tension_lcp``: the same floats, ~7 us less at an event),
        None where its closed form declines (the plain path then: the general method, or the error)."""
        ks = self._kernel
        if ks is None or ks.tension_lcp is None or self._wound:
            return None
        idx = ks.min_norm_idx
        for k, i in enumerate(active):
            idx[k] = i
        fb, ib, bb = ks.buffers
        ok, T1, T2 = ks.tension_lcp(fb, ib, bb, idx, len(active), f[0], f[1], f[2], x[0], x[1], x[2], v[0], v[1], v[2])
        if not ok:
            return None
        return {active[0]: T1} if len(active) == 1 else {active[0]: T1, active[1]: T2}

    def _elastic_tension(self, t: float, i: int, x: Sequence[float], v: Sequence[float]) -> float:
        return forces.elastic_tension(self._sv(t), i, x, v)

    def _tensions(self, t: float, x: Sequence[float], v: Sequence[float]) -> list[float]:
        out = [0.0] * self._n
        if self._elastic:
            for i in self._active:
                out[i] = max(0.0, self._elastic_tension(t, i, x, v))
            return out
        if len(self._active) == 1 and not self._fixed:  # one string: T = m (n . f + v_t^2 / r)
            out[self._active[0]] = max(0.0, self._accel_tensions(t, x, v)[1][0] * self._m)
            return out
        pair = self._pair_tensions(t, x, v) if len(self._active) == 2 and not self._fixed else None
        if pair is not None:
            out[self._active[0]], out[self._active[1]] = max(0.0, pair[0]), max(0.0, pair[1])
            return out
        # The reported tensions: the LCP when held, else the least-squares solve of the taut set
        # (better conditioned than the integrator's closed form for nearly parallel strings).
        for i, T in self._rigid_tensions(t, x, v, self._active, lcp=self._fixed).items():
            out[i] = max(0.0, T)
        return out

    def _pair_tensions(self, t: float, x: Sequence[float], v: Sequence[float]) -> tuple[float, float] | None:
        """The tensions (N) of two taut rigid strings far from parallel (1 - (n1 . n2)^2 >= 1e-6, G's
        condition number below 4e6), by ``forces.accel_into``'s two-string closed form (Cramer's
        rule on the 2 x 2 normal equations; the same floats, tests/test_physics_setup_paths.py),
        as accurate there as the least-squares solve, which nearly parallel strings keep (None);
        None also for wound strings (their L'' term: the general path)."""
        if self._wound:
            return None
        i, j = self._active
        n1x, n1y, n1z, r1 = _unit_to(self._anchors[i], x)
        n2x, n2y, n2z, r2 = _unit_to(self._anchors[j], x)
        c = n1x * n2x + n1y * n2y + n1z * n2z
        det = 1.0 - c * c
        if not det >= 1e-6:
            return None
        f0, f1, f2 = self._support(t).apparent_accel_mps2(x, v)
        v0, v1, v2 = v
        vv = v0 * v0 + v1 * v1 + v2 * v2
        nv1 = n1x * v0 + n1y * v1 + n1z * v2
        nv2 = n2x * v0 + n2y * v1 + n2z * v2
        b1 = n1x * f0 + n1y * f1 + n1z * f2 + (vv - nv1 * nv1) / r1
        b2 = n2x * f0 + n2y * f1 + n2z * f2 + (vv - nv2 * nv2) / r2
        m = self._m
        return (b1 - c * b2) / det * m, (b2 - c * b1) / det * m

    def _mode(self, tensions: Sequence[float]) -> Mode:
        if not self._active:
            return Mode.FREE_FLIGHT
        if self._elastic:
            return Mode.REST if math.sqrt(_dot(self._v, self._v)) < 1e-6 else Mode.SWING
        return Mode.REST if (self._fixed or self._at_rest) else Mode.SWING  # at_rest: v == 0

    def _accel_tensions(self, t: float, x: Sequence[float], v: Sequence[float]) -> tuple[list[float], list[float]]:
        """Load acceleration and the taut strings' tensions per unit mass (in ``_active`` order):
        ``forces.accel_tensions``, or with the kernel's buffers made (strings not on winches) the same
        function compiled on the same floats (``point_call.taut_accel``; ~8 us less at an event)."""
        sv = self._sv(t)
        f = self._support(t).apparent_accel_mps2(x, v)
        ks = self._kernel
        if ks is not None and ks.taut_accel is not None and not self._wound:
            active = self._active
            idx = ks.min_norm_idx
            for k, i in enumerate(active):
                idx[k] = i
            fb, ib, bb = ks.buffers
            if ks.taut_accel(fb, ib, bb, idx, len(active), f[0], f[1], f[2], x[0], x[1], x[2], v[0], v[1], v[2]):
                return ks.acc.tolist(), ks.tm[:len(active)].tolist()
        return forces.accel_tensions(sv, f, x, v, self._active)

    def _rhs(self, t: float, y: np.ndarray) -> list[float]:
        self._evals_left -= 1
        if self._evals_left < 0:
            raise self._over_budget(t, y)
        s = y.tolist()
        v = s[3:]
        a = self._accel_tensions(t, s[:3], v)[0]
        return [v[0], v[1], v[2], a[0], a[1], a[2]]

    # ------------------------------------------------------------------ integration

    def _start(self) -> None:
        """Classify the initial state: which strings are taut, impacts if moving outward."""
        self._resolve(self._t, initial=True)

    def _advance_smooth(self, t_end: float, taken: tuple[Any, ...] | None = None) -> None:
        """Integrate the current mode up to ``t_end`` (no motion breakpoint inside); ``taken``: the
        first kernel segment's ``run_packed`` result, run already (``_advance_taken``)."""
        guard_count = 0
        stalled = 0  # passes of this loop in a row that did not advance the time
        ticked = taken is not None  # the call's first segment taken on the tick path: its next ones too
        while self._t < t_end:
            t_before = self._t
            if stalled > self.settings.max_events_per_instant:
                raise SimulationError(f'no progress in {stalled} passes (taut set {self._active})', self._t,
                                      self._state_repr())
            if self._pending_rest is not None:
                # a plastic chain summed to a later accumulation time: the load held there until then
                self._t = min(t_end, self._pending_rest[0])
                if self._t >= self._pending_rest[0]:
                    self._rest_pending()
                continue
            if self._fixed:
                self._advance_fixed(t_end)
                stalled = stalled + 1 if self._t <= t_before else 0
                continue
            run = self._next_run(taken, ticked, t_end)
            if run is not None:
                assert self._kernel is not None
                event, taken = self._take_segment(self._kernel, run, t_end, t_end), None
            else:
                flow = self._closed_form_flow()
                event = self._closed_form_segment(flow, t_end) if flow is not None else self._integrate_segment(t_end)
            retries = 0
            while isinstance(event, float):  # a step too long to see a guard's excursion: shorten it
                retries += 1
                if retries > 40:
                    raise SimulationError('cannot resolve a guard', self._t, self._state_repr())
                event = self._integrate_segment(t_end, max_step=event)
            stalled = stalled + 1 if self._t <= t_before else 0
            if event is None:
                continue
            guard_count += 1
            if guard_count > 100000:
                raise SimulationError('more than 100000 events in one smooth stretch', self._t, self._state_repr())

    def _next_run(self, taken: tuple[Any, ...] | None, ticked: bool, t_end: float) -> tuple[Any, ...] | None:
        """The kernel segment :meth:`_advance_smooth` takes next: the tick path's first (``taken``, run
        already), on the tick path the next one (:meth:`_continued_run`), or None (the general path's)."""
        if taken is not None or not ticked:
            return taken
        return self._continued_run(t_end)

    def _continued_run(self, t_end: float) -> tuple[Any, ...] | None:
        """After the tick path's first segment (and its event), the next kernel segment of the same call as
        :meth:`_sampled_segment` runs it (``_sampled_run``: the interval kept, the end's row the motion's
        own) where it is what ``_integrate_segment`` would run: the segment to t_end in one (within the
        reprojection interval), the kernel stepping at most kc[2] taut strings (no closed-form flow: a
        SampledSupport is VARYING; no Python projection first), compiled; else None (nothing changed but
        caches: the general path runs it)."""
        motion: SampledSupport = self.motion  # type: ignore[assignment]
        kc = self._tick_settings
        active = self._active
        t0 = self._t
        if (not jit.ENABLED or kc[0] is not self.settings or t_end > t0 + kc[1] or len(active) > kc[2]
                or motion.kept_interval() is None):  # (numba off: the general path's plain run, quiet floats)
            return None
        first = self._first_step(t_end, None)
        ks = self._kernel
        assert ks is not None
        if active != ks._key:
            ks.set_taut(active)
        return self._sampled_run(ks, motion, t0, t_end, first, kc)

    def _closed_form_flow(self) -> PlanarPendulumFlow | None:
        """The exact pendulum flow when it applies: rigid, one taut string, support at rest, planar swing."""
        if (self._elastic or self._wound or len(self._active) != 1 or not self.settings.closed_form_flows
                or steadiness_of(self.motion) < Steadiness.AT_REST_LEVEL):
            return None
        g = self.motion.state(self._t).gravity_mps2
        if g[0] != 0.0 or g[1] != 0.0 or g[2] >= 0.0:
            return None
        i = self._active[0]
        self._x, self._v = self._project(self._x, self._v, self._active)
        return PlanarPendulumFlow.start(self._anchors[i], self._lengths[i], -g[2], self._t, self._x, self._v)

    def _closed_form_segment(self, flow: PlanarPendulumFlow, t_end: float) -> tuple[float, int] | None:
        """Advance on the exact flow to t_end or to its first event (slack, another string taut)."""
        t0 = self._t
        i = self._active[0]
        hits = [h for h in self._closed_form_events(flow, i, t0) if h[0] > t0]
        first = min(hits) if hits else None
        t_stop = first[0] if first is not None and first[0] <= t_end else t_end
        if flow.passes_bottom(t0, t_stop):
            self._note_peak(i, flow.peak_tension_n(self._m))
        x, v = flow.state(t_stop)
        self._record_peaks(t_stop, x, v)
        self._t, self._x, self._v = t_stop, x, v
        if first is None or first[0] > t_end:
            return None
        _, j, direction = first
        self._handle_guard(j, direction)
        return (t_stop, j)

    def _closed_form_events(self, flow: PlanarPendulumFlow, i: int, t0: float) -> list[tuple[float, int, int]]:
        """(time, string, direction) of the exact flow's next events: string i letting go past
        90 deg, another string reaching its full length."""
        hits: list[tuple[float, int, int]] = []
        c = flow.cos_phi_max
        if c < 0.0:  # the swing would pass 90 deg: the string lets go where cos(phi) = 2/3 cos(phi_max)
            phi_s = math.acos(2.0 * c / 3.0)
            for phi, inc in ((phi_s, True), (-phi_s, False)):
                t = flow.next_time_at(phi, inc, t0)
                if t is not None:
                    hits.append((t, i, -1))
        for j in range(self._n):
            if j == i:
                continue
            for phi in flow.angles_at_distance(self._anchors[j], self._lengths[j]):
                inc = flow.distance_rate_sign(self._anchors[j], phi) > 0.0
                t = flow.next_time_at(phi, inc, t0)
                if t is not None:
                    hits.append((t, j, +1))
        return hits

    def _integrate_segment(self, t_end: float, max_step: float | None = None) -> tuple[float, int] | float | None:
        """One smooth segment, the bulk on scipy's compiled DOP853, every event on the exact path.

        The compiled stepper (``scipy.integrate.ode('dop853')``, same method and tolerances)
        has no dense output, so after each of its steps the crossing detector checks the guards
        at the step's end; at the first step that needs attention (a crossing, a peak, a guard on
        its event side without having been seen off its surface) the step is taken again from
        its start by :meth:`_integrate_segment_dense`, which locates the event on DOP853's dense
        output.  Without attention the two paths are the same integrator, 3-4x cheaper here.
        """
        st = self.settings
        if self._form is _PENDING_FORM:
            self._form = self._compiled_form(*self._form_span)
        if self._form is not None:
            return self._integrate_segment_kernel(t_end, max_step)
        if max_step is not None or not st.compiled_stepper or t_end - self._t < 1e-6:
            return self._integrate_segment_dense(t_end, max_step)
        self._segment_start()
        t0 = self._t
        t_seg_end = min(t_end, t0 + st.reproject_interval_s)
        watch = _CompiledWatch(self, self._detector(), t0, self._x + self._v)
        if self._stepper is None:
            self._stepper = CompiledDop853(st.rtol, st.atol)
        ok = self._stepper.run(self._rhs, watch, self._x + self._v, t0, t_seg_end,
                               self._first_step(t_seg_end, None), st.scipy_max_step_s)
        if watch.h:
            self._h = watch.h
        self._t, self._x, self._v = watch.t, watch.y[:3], watch.y[3:]
        if watch.fail:
            raise SimulationError('non-finite state in a step', self._t, self._state_repr())
        if watch.stop_t is not None:
            # Take the step that needs attention again on the exact (dense-output) path.
            return self._integrate_segment_dense(watch.stop_t)
        if not ok:
            # The compiled stepper gave up (a step too small near a kink): finish on the dense path.
            return self._integrate_segment_dense(t_seg_end)
        if self._t >= t_seg_end or t_seg_end - self._t <= 4 * EPS * max(1.0, abs(t_seg_end)):
            self._t = t_seg_end if t_seg_end < t_end else t_end
        return None

    def _stretch_form(self, t_stop: float) -> tuple[int, np.ndarray] | None:
        """The compiled form of the stretch [t, t_stop], or for kinematics' own motions (a form
        there always) _PENDING_FORM: made when a segment needs it (a load held still needs none;
        :meth:`_integrate_segment`)."""
        if type(self.motion) in OWN_FORMS and self._compiles:
            self._form_span = (self._t, t_stop)
            return _PENDING_FORM
        return self._compiled_form(self._t, t_stop)

    @property
    def _compiles(self) -> bool:
        """Whether the kernel steps the smooth segments of a motion with a compiled form."""
        which = self.settings.stepper
        return not (which == 'scipy' or (which == 'auto' and not jit.ENABLED))

    def _compiled_form(self, t0: float, t_stop: float) -> tuple[int, np.ndarray] | None:
        """The motion's compiled form on [t0, t_stop] when the kernel steps it, else None."""
        return compiled_motion(self.motion, t0, t_stop) if self._compiles else None

    def _integrate_segment_kernel(self, t_end: float, max_step: float | None = None,
                                  ) -> tuple[float, int] | float | None:
        """One smooth segment on the compiled kernel (physics/kernel.py): to t_end or the first
        event (handled here, in Python, as on the scipy path); returns as
        :meth:`_integrate_segment_dense` does."""
        st = self.settings
        t_seg_end = min(t_end, self._t + st.reproject_interval_s)
        if max_step is not None:
            t_seg_end = min(t_seg_end, self._t + 16.0 * max_step)  # a retry covers the step that needed it
        first = self._first_step(t_seg_end, max_step)
        ks = self._kernel if self._kernel is not None else self._make_kernel()
        out = self._run_kernel(ks, t_seg_end, t_end, first, st.max_step_s if not max_step
                               else min(st.max_step_s, max_step))
        return self._take_segment(ks, out, t_seg_end, t_end)

    def _take_segment(self, ks: _KernelState, out: tuple[Any, ...], t_seg_end: float, t_end: float,
                      ) -> tuple[float, int] | float | None:
        """The state, peaks, step size and end tensions of a kernel segment's result ``out``
        (``run_packed``'s, to t_seg_end <= t_end), and its event handled; returns as
        :meth:`_integrate_segment_kernel` does."""
        (status, t, h, nfev, k, retry, moved, h_next, ended, y0, y1, y2, y3, y4, y5) = out
        self._evals_left -= nfev
        if status >= kernel.SEG_STEP_TOO_SMALL:
            raise self._kernel_failure(status, t, [y0, y1, y2, y3, y4, y5])
        self._take_kernel_peaks(ks.peaks.tolist(), moved)
        if h:
            # at the segment's end: the controller's next step (the last one was cut to end there)
            self._h = h_next if h_next > 0.0 else h
        self._t, self._x, self._v = t, [y0, y1, y2], [y3, y4, y5]
        if status == kernel.SEG_EVENT:
            if ended:  # the event's tensions, taken by the kernel (run_packed's EVENT_TENSIONS)
                self._event_peaks(ks.end_tensions.tolist())
            else:
                self._record_peaks(t, self._x, self._v)
            self._handle_guard(k, -1 if k in self._active else +1)
            return (t, k)
        if ended:  # the snapshot's tensions there, taken by the kernel (``_current_tensions``)
            self._now_memo = (t, self._x, self._v, self._active, self._fixed, self._wq, ks.end_token,
                              ks.end_tensions.tolist(), self.motion)
        if status == kernel.SEG_RETRY:
            return float(retry)
        if t_seg_end >= t_end:
            self._t = t_end
        return None

    def _run_kernel(self, ks: _KernelState, t_seg_end: float, t_end: float, first: float, max_step: float,
                    ) -> tuple[Any, ...]:
        """``point_call.run_packed`` from the current state in the current mode: on one or two taut
        rigid strings it projects the state onto them first (else :meth:`_project` has); at t_end
        it takes the snapshot's tensions where it can (:meth:`_end_request`)."""
        st = self.settings
        active = self._active
        na = len(active)
        small_rigid = not self._elastic and not self._wound and 0 < na <= 2
        if na and not self._elastic and not small_rigid:  # on the taut strings exactly (the kernel takes the peaks)
            self._x, self._v = self._project(self._x, self._v, active)
        assert self._form is not None
        kind, params = self._form
        params = ks.params(params)
        ks.set_taut(active)
        flags, end_row = self._end_request(ks, t_seg_end, t_end)
        if small_rigid:
            flags |= point_call.PROJECT
        fb, ib, bb = ks.buffers
        for _ in range(2):
            x0, x1, x2 = self._x
            v0, v1, v2 = self._v
            out = ks.run(fb, ib, bb, params, end_row, kind, self._t, x0, x1, x2, v0, v1, v2, t_seg_end, first,
                         max_step, st.rtol, st.atol, self._evals_left, flags, st.guard_dt_s, 0.0, 0.0, _NO_ROW, _NO_ROW)
            if out[0] != point_call.UNPROJECTED:
                break
            # two strings too near parallel for the closed form: the least-squares projection
            self._x, self._v = self._project(self._x, self._v, active)
            flags &= ~point_call.PROJECT
        return out  # type: ignore[no-any-return]

    def _end_request(self, ks: _KernelState, t_seg_end: float, t_end: float) -> tuple[int, np.ndarray]:
        """``run_packed``'s END_TENSIONS flag and support row for a segment to t_end: wherever
        ``point_call.end_tensions`` gives ``_tensions``' answer (not for strings on winches, whose
        rows change with time; rigid strings under a motion that gives its state there as a row,
        ``SampledSupport.state_row``: a float64 array of its own, another motion's checked to be
        one); ``ks.end_token``: what the tensions depend on (see :meth:`_current_tensions`)."""
        ks.end_token = None
        if t_seg_end != t_end or self._wound:
            return 0, ks.no_row
        if self._elastic or not self._active:
            return point_call.END_TENSIONS, ks.no_row
        motion = self.motion
        fn = getattr(motion, 'state_row', None)
        row = fn(t_end) if fn is not None and len(self._active) <= 2 else None
        if row is None or (type(motion) not in _OWN_ROWS and not _exact_row(row)):
            return 0, ks.no_row
        ks.end_token = (fn, row)
        return point_call.END_TENSIONS, row

    def _take_kernel_peaks(self, vals: list[float], moved: bool) -> None:
        """The tensions the kernel took on its way (the start, step ends, located maxima; -inf: none), or
        at an event (:meth:`_event_peaks`), by string: :meth:`_note_peak` of the taut strings'."""
        if moved and self._at_rest:
            self._at_rest = False
        peak, report, snap = self._peak, self._report_peak, self._snap_peak
        for i in self._active:
            tension = vals[i]
            if tension > -math.inf:  # _note_peak's three peaks, inline
                if tension > peak[i]:
                    peak[i] = tension
                if tension > report[i]:
                    report[i] = tension
                if tension > snap[i]:
                    snap[i] = tension

    def _kernel_failure(self, status: int, t: float, y: Sequence[float]) -> SimulationError:
        if status == kernel.SEG_OVER_BUDGET:
            return self._over_budget(t, y)
        if status == kernel.SEG_NONFINITE:
            return SimulationError('non-finite state in a step', t, tuple(y))
        return SimulationError('integrator failed: Required step size is less than spacing between numbers.',
                               t, tuple(y))

    def _make_kernel(self) -> _KernelState:
        self._kernel = _KernelState(self._strings)
        self._kernel.set_wound(self._wq)
        return self._kernel

    def _segment_start(self) -> None:
        """Start of a smooth segment: on the taut strings exactly; the tensions there count."""
        if not self._elastic and self._active:
            self._x, self._v = self._project(self._x, self._v, self._active)
        self._record_peaks(self._t, self._x, self._v)  # a jump may end here

    def _first_step(self, t_seg_end: float, max_step: float | None) -> float:
        """The first step to try (0: the integrator's own guess)."""
        h0 = self._h
        gap_s, last_s = self._last_event_gap_s, self._last_event_t_s
        if gap_s is not None and last_s is not None and self._t - last_s <= 64.0 * gap_s:
            # Just after an event: the next one may come much sooner than the last step size.
            h0 = gap_s / 8.0 if h0 is None else min(h0, gap_s / 8.0)
        first = min(h0, t_seg_end - self._t) if (h0 is not None and h0 > 0.0) else 0.0
        if max_step is not None:
            first = min(first, max_step) if first else max_step
        return first

    def _detector(self) -> CrossingDetector:
        """The crossing detector of the current mode, started at the current state."""
        act = self._active
        if self._wound:
            s, at = self._sv(self._t), self._sv
            return CrossingDetector(forces.mode_guards(s, self._apparent, act, at),
                                    forces.peak_guards(s, self._apparent, act, at), self._t, self._x, self._v)
        return CrossingDetector(forces.mode_guards(self._strings, self._apparent, act),
                                forces.peak_guards(self._strings, self._apparent, act), self._t, self._x, self._v)

    def _apparent(self, t: float, x: Sequence[float], v: Sequence[float]) -> tuple[float, float, float]:
        return self.motion.state(t).apparent_accel_mps2(x, v)

    def _integrate_segment_dense(self, t_end: float, max_step: float | None = None,
                                 ) -> tuple[float, int] | float | None:
        """One smooth segment: DOP853 until t_end or the first guard crossing.

        Returns the (time, guard) hit, None at t_end, or a shorter max step (float) to retry with
        when a guard ended a step on its event side with no sign of having left its surface.
        """
        self._segment_start()
        solver, t_seg_end = self._dense_solver(t_end, max_step)
        det = self._detector()
        while solver.status == 'running':
            x_new, v_new = self._dense_step(solver)
            scan = det.scan(solver.t, x_new, v_new)
            dense = solver.dense_output() if scan.attention else None
            found = first_event(det, scan, dense, solver.t_old, solver.t) if dense and (
                scan.crossed or scan.unseen) else None
            if isinstance(found, float):
                return found
            self._h = solver.step_size if solver.step_size else self._h
            if found is not None:
                assert dense is not None
                return self._take_event(found, det, dense)
            self._record_peaks(solver.t, x_new, v_new)
            if dense is not None:
                for i, tp in located_maxima(det, scan, dense, solver.t_old, solver.t):
                    yp = dense(tp).tolist()
                    self._note_peak(i, forces.elastic_tension(self._sv(tp), i, yp[:3], yp[3:]))
            det.accept(scan)
        self._t, self._x, self._v = t_seg_end, solver.y[:3].tolist(), solver.y[3:].tolist()
        if t_seg_end >= t_end:
            self._t = t_end
        return None

    def _dense_solver(self, t_end: float, max_step: float | None) -> tuple[DOP853, float]:
        """scipy's DOP853 (with dense output) from the current state; the segment's end."""
        st = self.settings
        t_seg_end = min(t_end, self._t + st.reproject_interval_s)
        if max_step is not None:
            # A retry with short steps covers only the step that needed them.
            t_seg_end = min(t_seg_end, self._t + 16.0 * max_step)
        first = self._first_step(t_seg_end, max_step)
        kwargs = {'first_step': first} if first else {}
        solver = DOP853(self._rhs, self._t, np.array(self._x + self._v), t_seg_end, rtol=st.rtol, atol=st.atol,
                        max_step=min(st.scipy_max_step_s, max_step or math.inf), **kwargs)
        return solver, t_seg_end

    def _dense_step(self, solver: DOP853) -> tuple[Vec, Vec]:
        message = solver.step()
        if solver.status == 'failed':
            raise SimulationError(f'integrator failed: {message}', float(solver.t), self._state_repr())
        ys = solver.y.tolist()
        if not all(map(math.isfinite, ys)):
            raise SimulationError('non-finite state in a step', float(solver.t), self._state_repr())
        return ys[:3], ys[3:]

    def _take_event(self, hit: tuple[float, int], det: CrossingDetector, dense: Dense) -> tuple[float, int]:
        t_hit, k = hit
        y_hit = dense(t_hit).tolist()
        self._record_peaks(t_hit, y_hit[:3], y_hit[3:])
        self._t, self._x, self._v = t_hit, y_hit[:3], y_hit[3:]
        guard = det.guards[k]
        self._handle_guard(guard.string, guard.direction)
        return hit

    def _record_peaks(self, t: float, x: Sequence[float], v: Sequence[float]) -> None:
        if self._at_rest and _dot(v, v) > REST_SPEED_MPS ** 2:
            self._at_rest = False
        if not self._active:
            return
        if self._elastic:
            for i in self._active:
                self._note_peak(i, self._elastic_tension(t, i, x, v))
            return
        m = self._m
        for i, tm in zip(self._active, self._accel_tensions(t, x, v)[1], strict=True):
            self._note_peak(i, tm * m)

    def _event_peaks(self, vals: list[float]) -> None:
        """:meth:`_record_peaks` at an event instant of rigid taut strings whose tensions the kernel took
        there (``point_call.event_tensions``: the same floats, m tm per string in ``vals``)."""
        v = self._v
        if self._at_rest and _dot(v, v) > REST_SPEED_MPS ** 2:
            self._at_rest = False
        self._take_kernel_peaks(vals, False)  # (finite tensions: its -inf test passes them all)

    def _note_peak(self, i: int, tension_n: float) -> None:
        """A tension string i carries at some instant: the total, report and snapshot peaks."""
        if tension_n > self._peak[i]:
            self._peak[i] = tension_n
        if tension_n > self._report_peak[i]:
            self._report_peak[i] = tension_n
        if tension_n > self._snap_peak[i]:
            self._snap_peak[i] = tension_n

    def _note_now(self) -> None:
        """Take the tensions of the current instant into the peaks (t = 0, a restart, a jump)."""
        for i, T in enumerate(self._tensions(self._t, self._x, self._v)):
            self._note_peak(i, T)

    def _advance_fixed(self, t_end: float) -> None:
        """Three or more independent taut strings hold the load still; only tensions change.

        The taut set is the LCP's over every string at full length, re-evaluated every
        ``rest_scan_s`` (at once to ``t_end`` under a steady support); where it changes, the
        instant is found with Brent's method on the tension that goes through zero (the old
        set's for a string letting go, the new set's for one taking load again).
        """
        t0 = self._t
        # A support constant up to t_end (its next breakpoint at the latest): nothing to scan.
        steady = steadiness_of(self.motion) >= Steadiness.PIECEWISE_CONSTANT
        t1 = t_end if steady else min(t_end, t0 + self.settings.rest_scan_s)
        cand = self._at_full_length()
        T1 = self._rigid_tensions(t1, self._x, [0.0, 0.0, 0.0], cand, lcp=True)
        new_set = tuple([i for i in cand if T1[i] > 0.0])
        self._v = [0.0, 0.0, 0.0]
        if new_set == self._active:
            for i, T in T1.items():
                self._note_peak(i, T)
            self._t = t1
            if len(cand) == len(new_set):  # T1 is the LCP of the taut set itself: the snapshot's tensions
                self._hold_tensions(t1, T1)
            return
        old = self._active
        self._t = self._set_change_time(old, new_set, t0, t1)
        left = [i for i in old if i not in new_set]
        for i in left:
            self._emit(EventKind.SLACK, i, 0.0, 0.0)
        self._resolve(self._t, released=left)
        if self._t <= t0 and self._active == old and self._fixed:
            # The change is at t0 itself (a tension exactly zero there, as -0.0): the LCP at t0
            # still answers the old set, the one just after is new_set's.  Take it from t0 on.
            for i in new_set:
                if i not in old:
                    self._emit(EventKind.TAUT, i, 0.0, 0.0)
            self._active = new_set
            self._fixed = self._rank(new_set, self._x) >= 3

    def _hold_tensions(self, t: float, T: dict[int, float]) -> None:
        """The held load's tensions ``T`` (the LCP over the taut set at t, at the current state) as
        :meth:`_current_tensions`' (what ``_tensions`` gives: each clipped at zero)."""
        out = [0.0] * self._n
        for i, Ti in T.items():
            out[i] = max(0.0, Ti)
        self._now_memo = (t, self._x, self._v, self._active, self._fixed, self._wq,
                          (self.motion.state, self._support(t)), out, self.motion)

    def _set_change_time(self, old: tuple[int, ...], new_set: tuple[int, ...], t0: float, t1: float) -> float:
        """When the held load's taut set changes from ``old`` (at t0) to ``new_set`` (at t1): the
        first zero of a leaving string's tension (old set) or an entering one's (new set)."""
        x, v0 = self._x, [0.0, 0.0, 0.0]
        hits: list[float] = []
        for group, others in ((old, set(new_set)), (new_set, set(old))):
            for i in (j for j in group if j not in others):
                def tension(t: float, i: int = i, group: tuple[int, ...] = group) -> float:
                    return self._rigid_tensions(t, x, v0, group, lcp=False)[i]
                if (tension(t0) > 0.0) != (tension(t1) > 0.0):
                    hits.append(float(brentq(tension, t0, t1, xtol=4e-16 * max(1.0, t1), rtol=1e-15)))
        return min(hits) if hits else t1

    def _on_breakpoint(self) -> None:
        """At a breakpoint of the support motion: where it jumps, re-derive the taut set.

        A kink (continuous acceleration, as between the samples of a stream) only restarts the
        integrator; a jump (a sudden stop) may change the LCP's answer at once.
        """
        if self._elastic:
            return
        t = self._t
        a = self._support(t)
        b = self._support(t + 1e-9 * max(1.0, abs(t)))
        jump = max(abs(p - q) for p, q in zip(
            (*a.linear_accel_mps2, *a.angular_accel_rps2, *a.angular_velocity_rps, *a.gravity_mps2),
            (*b.linear_accel_mps2, *b.angular_accel_rps2, *b.angular_velocity_rps, *b.gravity_mps2), strict=True))
        if jump <= 1e-6:
            return
        self._h = None
        self._resolve(t)

    # ------------------------------------------------------------------ events

    def _emit(self, kind: EventKind, i: int | None, before: float, after: float) -> None:
        self._pending.append(_event(self._t, kind, None if i is None else self._names[i], before, after))
        self._events_total += 1

    def _handle_guard(self, i: int, direction: int) -> None:
        speed = math.sqrt(_dot(self._v, self._v))
        if self._last_event_t_s is not None and self._t > self._last_event_t_s:
            self._last_event_gap_s = self._t - self._last_event_t_s
        self._last_event_t_s = self._t
        if self._elastic:
            self._elastic_guard(i, direction, speed)
        elif direction < 0:
            # Tension zero: string i lets go.
            self._emit(EventKind.SLACK, i, speed, speed)
            self._resolve(self._t, released=(i,))
        else:
            self._resolve(self._t, new_string=i)

    def _elastic_guard(self, i: int, direction: int, speed: float) -> None:
        """Elastic string i engaging (direction +1) or letting go (-1), with its twins."""
        twins = self._twins(i)
        if direction > 0:
            n, _ = self._unit(i, self._x)
            outward = _dot(n, self._v)
            joining = [j for j in twins if j not in self._active]
            self._active = tuple(sorted((*self._active, *joining)))
            for j in joining:
                self._emit(EventKind.IMPACT if outward > SPEED_TOL_MPS else EventKind.TAUT, j, speed, speed)
            self._record_peaks(self._t, self._x, self._v)  # a damped catch jumps to c de/dt here
            return
        leaving = [j for j in twins if j in self._active]
        self._active = tuple(j for j in self._active if j not in twins)
        for j in leaving:
            self._emit(EventKind.SLACK, j, speed, speed)
        if not self._active:
            self._emit(EventKind.FREE_FLIGHT, None, speed, speed)

    def _twins(self, i: int) -> tuple[int, ...]:
        """String i and the strings identical to it (anchor, rest length, stiffness, damping and
        winch rows equal to the bit, now): their guards are the same function, so one event takes
        them all (a doubled sling goes taut and slack as one; located one after the other, the
        second would be found again at the same instant and stepped to on a step of round-off)."""
        rows = self._sv(self._t).rows
        return tuple(j for j in range(self._n) if rows[j] == rows[i])

    def _elastic_engaged(self, t: float, i: int) -> bool:
        """Whether elastic string i pulls now: stretched with a positive tension, or at its full
        length to round-off with the load moving, or being pulled, outward along it.

        The second case (a load released still on a string's full length, off the vertical) has
        its activation guard on its surface; it would never be seen off it and the integrator
        would shrink its steps without end.
        """
        x, v = self._x, self._v
        gap = self._gap(i, x)
        if gap > 0.0 and self._elastic_tension(t, i, x, v) > 0.0:
            return True
        sv = self._sv(t)
        if abs(gap) > forces.guard_eps(sv, i, +1):
            return False
        n, r = self._unit(i, x)
        nv = _dot(n, v)
        rel = nv - sv.rows[i][forces.COL_RATE]  # relative to the rest length's rate (a winch)
        if rel > SPEED_TOL_MPS:
            return True
        if rel < -SPEED_TOL_MPS:
            return False
        f = self._support(t).apparent_accel_mps2(x, v)
        # free radial acceleration outward, relative to the rest length's
        return _dot(n, f) + (_dot(v, v) - nv * nv) / r - sv.rows[i][forces.COL_ACCEL] > 0.0

    def _resolve(self, t: float, new_string: int | None = None, initial: bool = False,
                 released: Sequence[int] = ()) -> None:
        """At an event instant: impulses, then the taut set (rigid LCP); the taut set (elastic).

        ``released`` strings have just reached zero tension: they stay slack at this instant.
        Each pass applies one impulse or settles; at most ``max_events_per_instant`` passes.
        """
        if self._elastic:
            self._active = tuple(i for i in range(self._n) if self._elastic_engaged(t, i))
            self._record_peaks(self._t, self._x, self._v)
            return
        impacted: set[int] = set()
        for _ in range(self.settings.max_events_per_instant):
            new_string, settled = self._resolve_pass(new_string, initial, released, impacted)
            if settled:
                return
        raise SimulationError(f'more than {self.settings.max_events_per_instant} events at one instant',
                              self._t, self._state_repr())

    def _resolve_pass(self, new_string: int | None, initial: bool, released: Sequence[int], impacted: set[int],
                      ) -> tuple[int | None, bool]:
        """One pass of :meth:`_resolve` on rigid strings: an impulse (the string that hit into ``impacted``;
        returns (None, False): re-classify after it), or the taut set settled (returns (new_string, True));
        in one compiled call where :meth:`_settle_pass` answers."""
        passed = self._settle_pass(released)
        outcome = point_call.NO_CANDIDATES if passed is None else passed[0]
        if passed is not None and outcome == point_call.SETTLED:
            self._settled(passed, impacted, released, initial)
            return new_string, True
        if passed is not None and outcome == point_call.IMPULSE:
            impacted.add(self._impact(self._passed_candidates(passed), new_string, passed))
            return None, False
        cand, outward = self._candidates(passed)
        speed = math.sqrt(_dot(self._v, self._v))
        if any(u > SPEED_TOL_MPS for u in outward.values()):
            impacted.add(self._impact(cand, new_string))
            return None, False
        # No string extending: the taut set is the force LCP over the strings not retracting.
        keep = [i for i in cand if outward[i] >= -SPEED_TOL_MPS and i not in released]
        T = self._rigid_tensions(self._t, self._x, self._v, keep, lcp=True) if keep else {}
        active = tuple(i for i in keep if T[i] > 0.0)
        if not initial:
            self._emit_set_change(set(self._active), active, impacted, released, speed)
        self._settle(active, T, speed, initial)
        return new_string, True

    def _settle_pass(self, released: Sequence[int]) -> tuple[Any, ...] | None:
        """``point_call.settle_pass`` at the current state (its machine code on the kernel's buffers), where
        it stands for :meth:`_resolve`'s pass exactly: rigid strings not wound, at most one released, the
        support a SampledSupport whose kept interval holds the current time (not its last sample's:
        ``state`` takes the hold's row there), so that its form is what ``state`` evaluates; else None."""
        ks = self._kernel
        motion = self.motion
        if (ks is None or ks.settle_pass is None or self._wound or len(released) > 1
                or type(motion) is not SampledSupport):
            return None
        seg = motion.kept_interval()
        t = self._t
        if seg is None or not seg[0] <= t < seg[1] or t == motion.last_t_s:
            return None
        x, v = self._x, self._v
        fb, ib, bb = ks.buffers
        law = self._impact_law
        prev = self._last_impact_string  # (_impact's chain test: only where a chain goes on)
        out: tuple[Any, ...] = ks.settle_pass(fb, ib, bb, ks.cand, ks.cand_outward, ks.min_norm_idx, TAUT_TOL_M,
                                              SPEED_TOL_MPS, released[0] if released else -1,
                                              -1 if prev is None or self._last_impact is None else prev,
                                              kinematics.MOTION_LINEAR, seg[2], t, x[0], x[1], x[2], v[0], v[1], v[2],
                                              law.restitution, law.chatter_speed_mps)
        return out

    def _settled(self, passed: tuple[Any, ...], impacted: set[int], released: Sequence[int], initial: bool) -> None:
        """:meth:`_resolve`'s end after a pass :meth:`_settle_pass` settled: the set change's events and
        :meth:`_settle`, its projection taken there."""
        (_, _, projected, na, a0, a1, T0, T1, x0, x1, x2, v0, v1, v2, *_) = passed
        speed = math.sqrt(_dot(self._v, self._v))
        active = () if na == 0 else (a0,) if na == 1 else (a0, a1)
        if not initial:
            self._emit_set_change(set(self._active), active, impacted, released, speed)
        if na:
            self._settle(active, {a0: T0} if na == 1 else {a0: T0, a1: T1}, speed, initial,
                         ([x0, x1, x2], [v0, v1, v2]))
        else:
            if projected:
                self._x = [x0, x1, x2]
            self._settle(active, {}, speed, initial)

    def _passed_candidates(self, passed: tuple[Any, ...]) -> list[int]:
        """The candidates :meth:`_settle_pass` took (``_candidates``' list), x projected onto them as there."""
        ks = self._kernel
        assert ks is not None
        if passed[2]:
            self._x = [passed[8], passed[9], passed[10]]
        cand: list[int] = ks.cand[:passed[1]].tolist()
        return cand

    def _candidates(self, passed: tuple[Any, ...] | None = None) -> tuple[list[int], dict[int, float]]:
        """:meth:`_onto_full_length`, then :meth:`_outward` of those strings: compiled on the kernel's
        buffers where the strings are not wound (``point_call.full_length``: the same floats), in
        Python where it declines (a projection by least squares) or there are no buffers.  ``passed``:
        :meth:`_settle_pass`'s result that did not settle (its candidates taken, or declined)."""
        ks = self._kernel
        if passed is not None:
            assert ks is not None
            if passed[0] == point_call.CANDIDATES:
                cand = self._passed_candidates(passed)
                return cand, dict(zip(cand, ks.cand_outward[:passed[1]].tolist(), strict=True))
            cand = self._onto_full_length()
            return cand, self._outward(cand)
        if ks is not None and ks.full_length is not None and not self._wound:
            x, v = self._x, self._v
            fb, ib, bb = ks.buffers
            done, nc, projected, x0, x1, x2 = ks.full_length(fb, ib, bb, ks.cand, ks.cand_outward, TAUT_TOL_M,
                                                             x[0], x[1], x[2], v[0], v[1], v[2])
            if done:
                cand = ks.cand[:nc].tolist()
                if projected:
                    self._x = [x0, x1, x2]
                return cand, dict(zip(cand, ks.cand_outward[:nc].tolist(), strict=True))
        cand = self._onto_full_length()
        return cand, self._outward(cand)

    def _onto_full_length(self) -> list[int]:
        """:meth:`_at_full_length`, with x projected onto those strings' spheres.  On two or more
        of them to 1e-15 already, the projection's Gauss-Newton would stop at once and return x
        unchanged: skipped (one sphere's radial projection is not the identity: always taken)."""
        cand: list[int] = []
        worst = 0.0
        for i in range(self._n):
            gap = self._gap(i, self._x)
            if gap >= -TAUT_TOL_M:
                cand.append(i)
                worst = max(worst, abs(gap))
        if len(cand) == 1 or (cand and worst >= 1e-15):
            self._x, _ = self._project(self._x, self._v, cand)
        return cand

    def _at_full_length(self) -> list[int]:
        """The strings at full length (to TAUT_TOL_M) at x; kept while x is the same object (a
        held load's), unless the strings are wound (their lengths change)."""
        memo = self._full_memo
        if memo is not None and memo[0] is self._x and not self._wound:
            return list(memo[1])
        cand = [i for i in range(self._n) if self._gap(i, self._x) >= -TAUT_TOL_M]
        self._full_memo = (self._x, tuple(cand))
        return cand

    def _outward(self, cand: Sequence[int]) -> dict[int, float]:
        """Speed of the load outward along each string in ``cand`` (m/s), relative to the rate of
        its rest length (a winch paying out: n . v - L')."""
        if self._wound:
            rows = self._sv(self._t).rows
            return {i: _dot(self._unit(i, self._x)[0], self._v) - rows[i][forces.COL_RATE] for i in cand}
        return {i: _dot(self._unit(i, self._x)[0], self._v) for i in cand}

    def _emit_set_change(self, prev: set[int], active: tuple[int, ...], impacted: set[int],
                         released: Sequence[int], speed: float) -> None:
        for i in active:
            if i not in prev and i not in impacted:
                self._emit(EventKind.TAUT, i, speed, speed)
        for i in sorted(prev - set(active)):
            if i not in released:
                self._emit(EventKind.SLACK, i, speed, speed)
        if prev and not active:
            self._emit(EventKind.FREE_FLIGHT, None, speed, speed)

    def _settle(self, active: tuple[int, ...], T: dict[int, float], speed: float, initial: bool,
                projected: tuple[Vec, Vec] | None = None) -> None:
        """Take the taut set: on its strings exactly, held still by three, at rest if not moving
        (``projected``: the state put on them already, ``point_call.settle_pass``)."""
        self._active = active
        if active:
            self._x, self._v = self._project(self._x, self._v, active) if projected is None else projected
        self._fixed = len(active) >= 3 and self._rank(active, self._x) >= 3 and not self._moving(active)
        if self._fixed:
            self._v = [0.0, 0.0, 0.0]
        # (held by a summed chain, the load is at rest from the chain's accumulation time: _rest_pending)
        at_rest = (bool(active) and (self._fixed or _dot(self._v, self._v) <= REST_SPEED_MPS ** 2)
                   and self._pending_rest is None)
        if at_rest and not self._at_rest and not initial:
            self._emit(EventKind.REST, None, speed, 0.0)
        self._at_rest = at_rest
        for i in active:
            self._note_peak(i, T[i])

    def _impact(self, cand: list[int], new_string: int | None, passed: tuple[Any, ...] | None = None) -> int:
        """One impulse over the strings at full length; Zeno chains taken to their limit (``passed``: the
        impulse :meth:`_settle_pass` took, ``point_call.settle_pass``'s IMPULSE)."""
        taken = self._impulse_taken(cand, new_string) if passed is None else self._impulse_passed(cand, new_string,
                                                                                                   passed)
        if taken is None:
            imp = impulses.impulse(self._sv(self._t), self._impact_law, self._x, self._v, cand, new_string,
                                   bool(self._active), self._impulse_compiled(cand))
            hit, before, after = imp.hit, imp.before_mps, imp.after_mps
            self._v = imp.v_plus
        else:
            hit, before, after, self._v, rescaled = taken
            if rescaled:
                passed = None  # (v+ is not the pass's: its gap and crease part are of another v+)
        self._emit(EventKind.IMPACT, hit, before, after)
        chain = self._last_impact
        self._last_impact = (self._t, after)
        prev = self._last_impact_string
        self._last_impact_string = hit
        zeno = self.settings.zeno_speed_mps
        self._pending_rest = None   # (an impact while a summed chain holds the load: that chain is over)
        if chain is None:
            if after == 0.0:
                self._last_impact = None
            return hit
        if prev is not None and prev != hit and after >= zeno and self._crease_chained(cand, prev, passed):
            return hit
        t_acc = impulses.accumulation_limit(self._t, chain, before, after, zeno)
        if t_acc is not None and t_acc <= self._horizon:
            self._accumulate(t_acc, after, cand)
        elif t_acc is not None:
            self._hold(t_acc, after, cand)
        elif after == 0.0:
            self._last_impact = None
        return hit

    def _crease_chained(self, cand: list[int], prev: int, passed: tuple[Any, ...] | None) -> bool:
        """:meth:`_impact`'s chain along a crease: the string hit before, ``prev``, at full length (to 1e-6 m)
        and :meth:`_crease_limit`; ``passed``: the IMPULSE of :meth:`_settle_pass` whose v+ the state took
        as it is (not rescaled by the lossless switch, ``_impulse_of``), with prev's gap and the crease part
        of v+ taken there (``point_call.settle_pass``: passed[14:])."""
        if passed is None:
            return self._gap(prev, self._x) > -1e-6 and self._crease_limit(cand, prev)
        return passed[14] > -1e-6 and self._crease_limit(cand, prev, [passed[16], passed[17], passed[18]]
                                                         if passed[15] else None)

    def _impulse_taken(self, cand: Sequence[int], new_string: int | None,
                       ) -> tuple[int, float, float, list[float], bool] | None:
        """``impacts.impulse`` over one or two strings (not wound) in one compiled call on the kernel's
        buffers (``point_call.impulse_taken``: the problem, v+ and the speeds on the same floats):
        (hit, before, after, v+, rescaled: :meth:`_impulse_of`'s), None where the closed form declines
        (``impulse`` then solves it)."""
        ks = self._kernel
        out = None if ks is None else self._impulse_call(ks.impulse_taken, cand)
        if out is None or not out[0]:
            return None
        _, w0, w1, w2, before, after, r, k = out
        return self._impulse_of(cand, new_string, r == 0.0, k, before, after, [w0, w1, w2])

    def _impulse_call(self, fn: Callable[..., tuple[Any, ...]] | None, cand: Sequence[int]) -> tuple[Any, ...] | None:
        """``fn`` (``point_call.impulse_taken`` or ``impulse_lcp``'s machine code, None when not compiled) over
        the strings ``cand`` (one or two, not wound) at the current state on the kernel's buffers; None where
        it does not apply."""
        ks = self._kernel
        if ks is None or fn is None or self._wound or not 0 < len(cand) <= 2:
            return None
        idx = ks.min_norm_idx
        for k, i in enumerate(cand):
            idx[k] = i
        fb, ib, bb = ks.buffers
        x, v, law = self._x, self._v, self._impact_law
        out: tuple[Any, ...] = fn(fb, ib, bb, idx, len(cand), law.restitution, law.chatter_speed_mps, x[0], x[1], x[2],
                                  v[0], v[1], v[2])
        return out

    def _impulse_passed(self, cand: Sequence[int], new_string: int | None, passed: tuple[Any, ...],
                        ) -> tuple[int, float, float, list[float], bool]:
        """:meth:`_impulse_taken`'s answer from :meth:`_settle_pass`'s IMPULSE (the same call's floats)."""
        (_, _, _, k, plastic, _, before, after, _, _, _, w0, w1, w2, *_) = passed
        return self._impulse_of(cand, new_string, plastic == 1, k, before, after, [w0, w1, w2])

    def _impulse_of(self, cand: Sequence[int], new_string: int | None, plastic: bool, k: int, before: float,
                    after: float, v_plus: list[float]) -> tuple[int, float, float, list[float], bool]:
        """(hit, before, after, v+) of ``impacts.impulse`` from ``point_call.impulse_taken``'s floats
        (``plastic``: the restitution taken is 0; k: the position in cand of the fastest approach), and
        whether v+ was rescaled to its speed before (the switch without loss), not the floats given."""
        hit = new_string if new_string is not None else cand[k]
        if plastic and self._impact_law.lossless_switch and self._active and after > 0.0:
            # (impacts.impulse's switch without loss)
            v_plus = [c * (before / after) for c in v_plus]
            return hit, before, math.sqrt(_dot(v_plus, v_plus)), v_plus, True
        return hit, before, after, v_plus, False

    def _impulse_compiled(self, cand: Sequence[int]) -> impulses.Solved | None:
        """``impacts.impulse_problem`` over one or two strings (not wound) compiled on the kernel's
        buffers (``point_call.impulse_lcp``: the same floats), None where its closed form declines
        (``impulse`` then solves it in Python: the general method, or the check's error)."""
        ks = self._kernel
        out = None if ks is None else self._impulse_call(ks.impulse_lcp, cand)
        if out is None or not out[0]:
            return None
        (_, n1x, n1y, n1z, n2x, n2y, n2z, nv1, nv2, P1, P2, r) = out
        if len(cand) == 1:
            return r, [[n1x, n1y, n1z]], [nv1], [P1]
        return r, [[n1x, n1y, n1z], [n2x, n2y, n2z]], [nv1, nv2], [P1, P2]

    def _across_compiled(self, pair: Sequence[int]) -> list[float] | None:
        """``impacts.across_crease`` of two strings (not wound) compiled on the kernel's buffers
        (``point_call.crease_part``: span_part's closed form on the same floats), None where span_part
        takes least squares (nearly parallel strings) or there is no pair."""
        ks = self._kernel
        if ks is None or ks.crease_part is None or self._wound or len(pair) != 2:
            return None
        fb, ib, bb = ks.buffers
        x, v = self._x, self._v
        ok, d0, d1, d2 = ks.crease_part(fb, ib, bb, pair[0], pair[1], x[0], x[1], x[2], v[0], v[1], v[2])
        return [d0, d1, d2] if ok else None

    def _crease_limit(self, cand: list[int], prev: int, across: list[float] | None = None) -> bool:
        """Two strings catching the load in turn while it keeps moving along the crease where
        their spheres meet: the speed across the crease falls geometrically, the speed along it
        stays.  Below zeno_speed_mps across it, take the chain's limit now: both strings taut,
        the load sliding along the crease (no time shift: the tail lasts ~1e-6 s, so the position
        error is below 1e-10 m).  ``across``: that part, taken already (``point_call.settle_pass``)."""
        if across is None:
            pair = sorted({*cand, prev})
            across = self._across_compiled(pair)
            if across is None:
                across = impulses.across_crease(self._strings, self._x, self._v, pair)
        if math.sqrt(_dot(across, across)) >= self.settings.zeno_speed_mps:
            return False
        self._x, _ = self._project(self._x, self._v, sorted({*cand, prev}))
        self._v = [a - b for a, b in zip(self._v, across, strict=True)]
        self._last_impact = None
        return True

    def _hold(self, t_acc: float, after: float, cand: Sequence[int]) -> None:
        """A plastic chain summed to an accumulation time beyond the stretch being integrated: the load
        takes its accumulated state now (on the strings ``cand``, v = 0), held there (no integration)
        until ``t_acc``, when :meth:`_rest_pending` puts it at rest as :meth:`_accumulate` does."""
        self._v = [0.0, 0.0, 0.0]
        self._x, _ = self._project(self._x, self._v, cand)
        self._pending_rest = (t_acc, tuple(cand), after)
        self._last_impact = None

    def _rest_pending(self) -> None:
        """At a pending chain's accumulation time (``_pending_rest``): at rest there, as
        :meth:`_accumulate` puts it, then the taut set re-derived (as after any impact)."""
        if self._pending_rest is None:
            return
        t_acc, cand, after = self._pending_rest
        self._pending_rest = None
        if self._at_rest:
            return
        self._accumulate(t_acc, after, list(cand))
        self._resolve(self._t)

    def _accumulate(self, t_acc: float, after: float, cand: Sequence[int]) -> None:
        """A plastic chain slower than zeno_speed_mps (``impacts.accumulation_limit``, the network's
        rule: one chain, its speeds falling): at rest at its accumulation time ``t_acc``."""
        self._v = [0.0, 0.0, 0.0]
        self._t = t_acc
        self._x, _ = self._project(self._x, self._v, cand)
        self._emit(EventKind.REST, None, after, 0.0)
        self._at_rest = True
        self._last_impact = None


def _fp_state() -> tuple[Any, Any]:
    """numpy's floating-point error state (a context variable on numpy >= 2) and the function
    np.errstate makes a state with; (None, None) where numpy has neither (1.x: ROS Jazzy's 1.26) or
    where that private function no longer takes np.errstate's keywords (then np.errstate is used)."""
    try:
        cfg = importlib.import_module('numpy._core._ufunc_config')
        state, make = cfg._extobj_contextvar, cfg._make_extobj
        make(over='ignore', invalid='ignore', divide='ignore')  # a private API: probe its call once here
        return state, make
    except (ImportError, AttributeError, TypeError):  # pragma: no cover - numpy 1.x, or numpy changed it
        return None, None


_FP_STATE, _make_extobj = _fp_state()


class _QuietFloats:
    """``np.errstate(over='ignore', invalid='ignore', divide='ignore')`` as one reusable context
    manager (np.errstate cannot be entered twice, and making one costs ~1 us a call): on numpy >=
    2 it sets numpy's error-state context variable to the quiet state made -- as np.errstate
    makes it, from the state around it -- once for each state around it; on numpy 1.x it is
    np.errstate.  Not reentrant (``advance_to`` is not)."""

    __slots__ = ('_around', '_quiet', '_token', '_errstate')

    def __init__(self) -> None:
        self._around: Any = None
        self._quiet: Any = None
        self._token: Any = None
        self._errstate: Any = None

    def __enter__(self) -> None:
        if _FP_STATE is None:  # pragma: no cover - numpy 1.x
            self._errstate = np.errstate(over='ignore', invalid='ignore', divide='ignore')
            self._errstate.__enter__()
            return
        around = _FP_STATE.get()
        if around is not self._around:
            self._quiet = _make_extobj(over='ignore', invalid='ignore', divide='ignore')
            self._around = around
        self._token = _FP_STATE.set(self._quiet)

    def __exit__(self, *exc: object) -> None:
        if _FP_STATE is None:  # pragma: no cover - numpy 1.x
            self._errstate.__exit__(*exc)
            return
        _FP_STATE.reset(self._token)


def _lambda_of(P: Sequence[Sequence[float]], T: Sequence[float]) -> tuple[float, float, float]:
    """lambda = P^T T = sum_i p_i T_i (P = pinv(N^T), its rows p_i): N^T-space multiplier of the
    least-norm tensions T = N lambda (``Simulation._held_subset_tensions``)."""
    l0 = l1 = l2 = 0.0
    for p, Ti in zip(P, T, strict=True):
        l0 += p[0] * Ti
        l1 += p[1] * Ti
        l2 += p[2] * Ti
    return l0, l1, l2


def _all_finite(values: tuple[float, ...]) -> bool:
    """Whether every value is finite: their sum is (a nan or an infinity never sums to a finite
    number), else, when the sum only overflowed, each of them is."""
    return math.isfinite(sum(values)) or all(map(math.isfinite, values))


def _unit_to(a: Sequence[float], x: Sequence[float]) -> tuple[float, float, float, float]:
    """(n_x, n_y, n_z, r): the outward unit vector from anchor ``a`` to ``x`` and the distance, with
    ``forces.string_unit``'s arithmetic (the same floats) as a tuple."""
    dx, dy, dz = x[0] - a[0], x[1] - a[1], x[2] - a[2]
    r = math.sqrt(dx * dx + dy * dy + dz * dz)
    return dx / r, dy / r, dz / r, r


_new_object = object.__new__


def _string_reading(name: str, length_m: float, rate_mps: float, tension_n: float, taut: bool,
                    peak_tension_n: float) -> StringReading:
    """``StringReading(...)`` without the frozen dataclass's ``__init__`` (it sets each field through
    ``object.__setattr__``: ~0.8 us more per string and snapshot); the same record
    (tests/test_physics_snapshot_records.py checks equality with the constructor's)."""
    rec: StringReading = _new_object(StringReading)
    d = rec.__dict__
    d['name'] = name
    d['length_m'] = length_m
    d['rate_mps'] = rate_mps
    d['tension_n'] = tension_n
    d['taut'] = taut
    d['peak_tension_n'] = peak_tension_n
    return rec


#: Every field of :class:`Snapshot` in its order, with its default (None for the fields without one):
#: :func:`_snapshot` starts from it, so a field added to Snapshot with a default is filled too.
_SNAPSHOT_TEMPLATE: dict[str, Any] = {
    f.name: (f.default if f.default is not dataclasses.MISSING else None) for f in dataclasses.fields(Snapshot)}


def _snapshot(t_s: float, position_m: tuple[float, float, float], velocity_mps: tuple[float, float, float],
              strings: tuple[StringReading, ...], mode: Mode, events: tuple[Event, ...],
              winches: tuple[WinchReading, ...]) -> Snapshot:
    """``Snapshot(...)`` filled directly, as :func:`_string_reading`; the point load's other
    fields (``points``, ``water``, ``bodies``, ...) take their defaults."""
    rec: Snapshot = _new_object(Snapshot)
    d = rec.__dict__
    d.update(_SNAPSHOT_TEMPLATE)
    d['t_s'] = t_s
    d['position_m'] = position_m
    d['velocity_mps'] = velocity_mps
    d['strings'] = strings
    d['mode'] = mode
    d['events'] = events
    d['winches'] = winches
    return rec


def _event(t_s: float, kind: EventKind, string: str | None, before: float, after: float) -> Event:
    """``Event(t_s, kind, string, before, after)`` filled directly, as :func:`_string_reading`."""
    rec: Event = _new_object(Event)
    d = rec.__dict__
    d['t_s'] = t_s
    d['kind'] = kind
    d['string'] = string
    d['load_speed_before_mps'] = before
    d['load_speed_after_mps'] = after
    d['winch'] = None
    d['kinetic_energy_before_j'] = None
    d['kinetic_energy_after_j'] = None
    return rec


#: ``Simulation._form`` of a stretch whose compiled form is made when a segment needs it.
_PENDING_FORM: tuple[int, np.ndarray] = (-1, np.zeros(0))

#: ``run_packed``'s sample rows where it makes no interval (no ``point_call.INTERVAL``).
_NO_ROW = (0.0,) * kinematics.STATE_SIZE

#: The motions whose ``state_row`` arrays the kernel takes unchecked (float64, C, writable, fresh).
_OWN_ROWS: frozenset[type] = frozenset({SampledSupport})


def _exact_row(row: object) -> bool:
    """Whether another motion's ``state_row`` is the array ``point_call.run_packed``'s machine code
    reads (``jit.entry_point``: its type is not checked at the call)."""
    return (type(row) is np.ndarray and row.dtype == np.float64 and row.ndim == 1  # type: ignore[union-attr]
            and row.flags.c_contiguous and row.flags.writeable and row.flags.aligned)  # type: ignore[union-attr]


def _check_point_load(scenario: Scenario) -> None:
    body = getattr(scenario, 'body', None)
    if body is not None:
        raise ConfigError('load.body', body, 'a point load: a rigid body runs on network.NetworkSimulation')
    geo = scenario.geometry
    if geo.points or any(st.from_point is not None or st.to_point != LOAD for st in geo.strings):
        raise ConfigError('geometry.preset', geo.preset, 'a suspension whose strings all run from an anchor to '
                          'the load (a rigging network with intermediate points: physics.network)')


class _CompiledWatch:
    """The compiled stepper's step callback: the crossing detector at each step end; stops at
    the first step that needs attention (or a non-finite state), else records its peaks."""

    def __init__(self, sim: Simulation, det: CrossingDetector, t0: float, y0: Vec) -> None:
        self.sim, self.det = sim, det
        self.t, self.y, self.h = t0, y0, 0.0
        self.stop_t: float | None = None
        self.fail = False

    def __call__(self, t: float, y: np.ndarray) -> int:
        if t <= self.t:
            return 0
        ys = y.tolist()
        if not all(map(math.isfinite, ys)):
            self.fail = True
            return -1
        x, v = ys[:3], ys[3:]
        scan = self.det.scan(t, x, v)
        if scan.attention:
            self.stop_t = t
            return -1
        self.det.accept(scan)
        self.sim._record_peaks(t, x, v)
        self.h = t - self.t
        self.t, self.y = t, ys
        return 0


class _KernelState:
    """The compiled kernel's arrays of one simulation, packed once: the buffers of
    ``point_call.run_packed`` (the strings' rows and law codes, mass, gravity, the taut set, the
    model's and the segment loop's scratch, the state, the end's tensions and the segment's
    peaks; views of their parts here), and ``run``: ``run_packed``'s machine code for exactly
    these argument types (``jit.entry_point``: no type dispatch per call)."""

    def __init__(self, strings: forces.Strings) -> None:
        n = strings.n
        S, law = strings.packed
        # One row more per wound string (below the strings' rows): its stretch's quadratic
        # (forces.Q_*), from which each evaluation writes the string's L(t), L', L''.
        self.n_wound = len(strings.wound)
        rows = np.vstack([S, np.zeros((self.n_wound, forces.N_COLS))])
        for p, i in enumerate(strings.wound):
            rows[n + p, forces.Q_STRING] = i
        fb, ib, bb = self.buffers = point_call.buffers(rows, law, strings.mass_kg, strings.gravity_mps2)
        self.ib = ib
        #: Views of the buffers: the strings' rows (writable: the wound strings' rows), the taut
        #: set and flags, the end's tensions, the state, the segment's peaks.
        (self.rows, _, self.active, self.taut, model, _, self.end_tensions, self.y,
         self.peaks) = point_call.views(fb, ib, bb)
        #: The model's scratch acceleration and tensions per unit mass (``point_call.taut_accel``'s results).
        self.acc, self.tm = model[2], model[3]
        #: What the end's tensions depend on (``Simulation._end_request``), the support row of a
        #: request without one.
        self.end_token: tuple[Any, Any] | None = None
        self.no_row = np.zeros(0)
        #: Arguments of the compiled minimum-norm tension solve (``Simulation._min_norm_compiled``).
        self.fxv = np.zeros(9)
        self.min_norm_idx = np.zeros(max(n, 1), dtype=np.int64)
        self.min_norm_T = np.zeros(max(n, 1))
        self._n = n
        self._key: tuple[int, ...] | None = None  # the taut set in the buffers
        #: The motion form's parameters last given (:meth:`params`) and the array passed for them.
        self._given: np.ndarray | None = None
        self._params = self.no_row
        #: ``point_call.run_packed`` for these buffers, float64 parameters and support rows (the
        #: arrays :meth:`params` and ``Simulation._end_request`` pass), Python floats and ints.
        self.run = jit.entry_point(point_call.run_packed, (fb, ib, bb, self.no_row, self.no_row, 0, *[0.0] * 12,
                                                           0, 0, 0.0, 0.0, 0.0, _NO_ROW, _NO_ROW))
        #: ``point_call.taut_accel``'s machine code for these buffers (None when not compiled: the
        #: plain Python of ``forces.accel_tensions`` on tuples is the faster then).
        self.taut_accel = (jit.entry_point(point_call.taut_accel, (fb, ib, bb, self.min_norm_idx, 0, *[0.0] * 9))
                           if jit.ENABLED else None)
        #: ``point_call.impulse_lcp``'s (the restitution and chatter speed after na), None when not compiled.
        self.impulse_lcp = (jit.entry_point(point_call.impulse_lcp, (fb, ib, bb, self.min_norm_idx, 0, *[0.0] * 8))
                            if jit.ENABLED else None)
        #: ``point_call.impulse_taken``'s (its arguments impulse_lcp's), None when not compiled.
        self.impulse_taken = (jit.entry_point(point_call.impulse_taken, (fb, ib, bb, self.min_norm_idx, 0,
                                                                         *[0.0] * 8)) if jit.ENABLED else None)
        #: ``point_call.project_taut``'s for the strings' rows (``strings.packed``), the taut set in
        #: ``min_norm_idx`` and the state in ``project_y``; None when not compiled.
        self.project_y = np.zeros(6)
        self.project = (jit.entry_point(point_call.project_taut, (S, self.min_norm_idx, 0, self.project_y))
                        if jit.ENABLED else None)
        #: ``point_call.full_length``'s (the strings at full length and the speeds outward along them
        #: into ``cand`` and ``cand_outward``), None when not compiled.
        self.cand = np.zeros(max(n, 1), dtype=np.int64)
        self.cand_outward = np.zeros(max(n, 1))
        self.full_length = (jit.entry_point(point_call.full_length, (fb, ib, bb, self.cand, self.cand_outward,
                                                                     *[0.0] * 7)) if jit.ENABLED else None)
        #: ``point_call.settle_pass``'s (the candidates in ``cand``, ``cand_outward``; the strings kept in
        #: ``min_norm_idx``), None when not compiled.
        self.settle_pass = (jit.entry_point(point_call.settle_pass, (fb, ib, bb, self.cand, self.cand_outward,
                                                                     self.min_norm_idx, 0.0, 0.0, 0, 0, 0, self.no_row,
                                                                     *[0.0] * 9)) if jit.ENABLED else None)
        #: ``point_call.crease_part``'s, None when not compiled.
        self.crease_part = (jit.entry_point(point_call.crease_part, (fb, ib, bb, 0, 0, *[0.0] * 6))
                            if jit.ENABLED else None)
        #: ``point_call.taut_tension_lcp``'s (the same arguments), None when not compiled.
        self.tension_lcp = (jit.entry_point(point_call.taut_tension_lcp, (fb, ib, bb, self.min_norm_idx, 0,
                                                                          *[0.0] * 9)) if jit.ENABLED else None)

    def set_wound(self, quads: Sequence[Sequence[float]]) -> None:
        """The wound strings' rows of the stretch in progress (``forces.Q_*``)."""
        for p, q in enumerate(quads):
            self.rows[self._n + p, :forces.N_QCOLS] = q

    def set_taut(self, active: tuple[int, ...]) -> None:
        """The taut set ``active`` (ascending) into the buffers: active[:na], taut[i], na."""
        if active != self._key:
            self.taut.fill(0)
            for k, i in enumerate(active):
                self.active[k] = i
                self.taut[i] = 1
            self.ib[2] = len(active)
            self._key = active

    def params(self, params: np.ndarray) -> np.ndarray:
        """The motion form's parameters as ``run`` takes them: a writable, aligned float64 array
        (``kinematics.compiled_motion`` checked dtype, shape and layout; a read-only or
        unaligned one, or a subclass, is copied)."""
        if params is self._given:
            return self._params
        self._given = params
        if type(params) is not np.ndarray or not (params.flags.writeable and params.flags.aligned):
            params = np.array(params, dtype=np.float64)
        self._params = params
        return params


def _warm_up() -> None:
    """Compile (or load) the kernel ahead: a tiny rigid V swinging, an elastic four-string load and
    a V on two winches paying out, all on the kernel, a few steps and events each."""
    from .geometry import four_string, two_string
    from .kinematics import FixedSupport
    from .model import ElasticStrings
    settings = IntegratorSettings(stepper='kernel')
    v = Scenario(two_string(30.0, 1.0), 1.0, RigidStrings(0.0), initial_velocity_mps=(0.3, 0.0, 0.0))
    four = Scenario(four_string(2.0, 2.0, 1.0), 500.0, ElasticStrings(2e7, 0.05), initial_velocity_mps=(0.0, 0.0, 0.5))
    for scen in (v, four):
        Simulation(scen, FixedSupport(), settings).advance_to(0.05)
    # strings on winches: the kernel's loop is the same; the Python side's compiled row update of the
    # reported tensions (two wound rigid strings taut) is compiled here
    from .winch import WinchCommand, WinchSpec
    geo = two_string(30.0, 1.0)
    L = geo.strings[0].rest_length_m
    wound = Scenario(geo.with_winches({'s1': 'a', 's2': 'b'}), 1.0, RigidStrings(0.0),
                     winches=(WinchSpec('a', L, 1.0, 1.0), WinchSpec('b', L, 1.0, 1.0)),
                     winch_commands=(('a', WinchCommand(0.0, 0.1)), ('b', WinchCommand(0.0, 0.1))))
    Simulation(wound, FixedSupport(), settings).advance_to(0.05)  # its snapshot takes the tensions


jit.on_warm_up('kernel', _warm_up)
