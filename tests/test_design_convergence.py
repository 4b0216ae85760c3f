"""The thesis's forward-Euler scheme against the event-driven core (issue 5 item 7, Figs 105-106)."""

from __future__ import annotations

import math

import pytest

from multistring_sim.analysis import closed_forms as cf
from multistring_sim.analysis.convergence import SuddenStop, convergence_study, match_jumps
from multistring_sim.analysis.thesis_euler import run_thesis_euler
from multistring_sim.errors import ConfigError

G = 9.81


def test_euler_v_stays_at_rest_on_a_fixed_support() -> None:
    run = run_thesis_euler(math.radians(10.0), 1.0, 1.0, lambda t: (0.0, 0.0, 0.0), 1.0, 0.01)
    assert set(run.x_m) == {0.0} and run.jumps == () and run.switches_s == ()
    assert run.tension_n[0] == pytest.approx(cf.static_tension_n(1.0, math.radians(10.0)), rel=1e-15)


def test_euler_free_swing_period_converges_to_the_piecewise_model_at_first_order() -> None:
    # Small amplitude free swing, no support motion: switch times from forward Euler approach the
    # exact ones (eq. 2.27 applies to the linearised model; at theta0 = 0.01 rad the nonlinear
    # period differs from it by ~1e-5 relative, far below the Euler errors measured here).
    alpha, th0 = math.radians(10.0), 0.01
    ell = 1.0 / math.cos(alpha)
    t_exact = cf.nonlinear_period_s(alpha, th0, ell) / 4   # first switch
    errs = []
    for dt in (1e-3, 1e-4):
        run = run_thesis_euler(alpha, 1.0, 1.0, lambda t: (0.0, 0.0, 0.0), 0.5, dt, theta0_rad=th0)
        errs.append(abs(run.switches_s[0] - t_exact))
    # the switch is only resolved to the step: error <= dt plus the O(dt) phase error
    assert errs[0] <= 2e-3 and errs[1] <= 2e-4


def test_euler_converges_to_the_core_at_first_order_on_the_sudden_stop() -> None:
    core, rows = convergence_study(dts_s=(0.001, 0.002, 0.005, 0.01), t_end_s=3.0)
    assert len(core.jumps) == 1                      # the stop throws the load into free flight
    errs = [r.max_position_error_m for r in rows]
    assert errs == sorted(errs)                      # error grows with dt
    # first order: ten times the step, between 5 and 20 times the error
    assert 5.0 < errs[3] / errs[0] < 20.0
    r = rows[0]
    assert r.skipped_jumps == 0 and r.extra_jumps == 0
    assert abs(r.jump_start_errors_s[0]) <= 0.001 + 1e-12   # start resolved to the step
    assert abs(r.jump_end_errors_s[0]) <= 0.003


def test_large_steps_skip_the_short_stop_and_its_jump() -> None:
    # The 0.03 s stop starting at 0.77 s falls between the 0.05 s steps 0.75 and 0.80: Euler never
    # sees the deceleration and the jump is skipped (the thesis's Fig. 106 observation).
    _, rows = convergence_study(dts_s=(0.05,), t_end_s=2.0)
    assert rows[0].skipped_jumps == 1


def test_match_jumps_pairs_nearest_within_window() -> None:
    pairs, skipped, extra = match_jumps([(1.0, 1.2), (3.0, 3.1)], [(1.05, 1.3), (5.0, 5.1)], window_s=0.25)
    assert pairs == [((1.0, 1.2), (1.05, 1.3))] and skipped == 1 and extra == 1


def test_bad_steps_are_rejected() -> None:
    with pytest.raises(ConfigError, match='dts_s'):
        convergence_study(dts_s=(0.03,))
    with pytest.raises(ConfigError, match='stop_s'):
        SuddenStop(stop_s=0.0)
    with pytest.raises(ConfigError, match='alpha_rad'):
        run_thesis_euler(math.radians(50.0), 1.0, 1.0, lambda t: (0.0, 0.0, 0.0), 1.0, 0.01)
