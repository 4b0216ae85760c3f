"""The water in the time domain: the rigging network's simulation with the load node's water
(``NetworkSimulation(..., water=NodeWater)``, physics/hydro.py's node force) against closed forms
computed here (issue 15, item 5):

* a floating box in calm water: its static draft m / (rho A_w) and its heave period
  2 pi sqrt((m + A33) / (rho g A_w));
* a sphere sinking on a slack string: the tanh transient and the terminal speed
  sqrt(2 (m - rho V) g / (rho C_D A));
* a box pushed through the calm surface at a constant speed v by a winch on a rigid string: the
  slamming force (dA33/dh) v^2 between the located entry and submersion, whose impulse is A33(inf) v
  (volume law, and an added-mass table whose rows are restart points);
* an elastic sling snatching a submerged sphere: the peak tension W' + sqrt(W'^2 + K (M + A33) v^2)
  (DNV-RP-H103 4.7.2's F_static + v sqrt(K (M + A33)) short of it by less than W').

Each tolerance is the method's: the integrator's (rtol = atol = 1e-12 on states of order 1, events
located to round-off) unless a model error is larger, said where it is.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from multistring_sim.motion import water
from multistring_sim.physics import geometry
from multistring_sim.physics.kinematics import FixedSupport
from multistring_sim.physics.model import ElasticStrings, RigidStrings, Scenario
from multistring_sim.physics.network import NetworkSimulation
from multistring_sim.physics.winch import WinchCommand, WinchSpec

G = 9.81
RHO = 1025.0
SUPPORT = FixedSupport(G)
#: The network's compiled kernel and its scipy path (the snatch's located tension maximum is the kernel's).
STEPPERS = ('kernel', 'scipy')


def _calm(mrp_above_swl_m: float = 0.0) -> water.Sea:
    return water.Sea(np.empty(0), np.empty(0), np.empty(0), np.empty(0), gravity_mps2=G, swl_z_m=-mrp_above_swl_m)


def _sim(shape: water.LoadShape, m: float, x0: tuple[float, float, float], v0: tuple[float, float, float] = (0, 0, 0),
         strings: object = None, anchor_z: float = 20.0, length_m: float = 100.0, winch: WinchSpec | None = None,
         commands: tuple = (), mrp_above_swl_m: float = 0.0, stepper: str = 'auto') -> NetworkSimulation:
    geo = geometry.custom(['sling'], [(0.0, 0.0, anchor_z)], [length_m])
    if winch is not None:
        geo = geo.with_winches({'sling': winch.name})
    sc = Scenario(geo, m, strings or RigidStrings(), initial_position_m=x0, initial_velocity_mps=v0, gravity_mps2=G,
                  winches=(winch,) if winch else (), winch_commands=commands)
    nw = water.node_water(_calm(mrp_above_swl_m), shape, SUPPORT)
    return NetworkSimulation(sc, SUPPORT, rtol=1e-12, atol=1e-12, water=nw, stepper=stepper)


def _box(**kw) -> water.LoadShape:
    args = {'length_m': 3.0, 'width_m': 2.0, 'height_m': 2.0, 'g_mps2': G, 'rho_kgpm3': RHO}
    args.update(kw)
    return water.LoadShape('box', **args)


# ---------------------------------------------------------------------------------------------
# floating box

@pytest.mark.parametrize('stepper', STEPPERS)
def test_floating_box_rests_at_the_draft_m_over_rho_aw(stepper):
    """Put at the closed-form draft at rest, on a slack string, the box stays there: the
    buoyancy of the water-plane A_w = 6 m^2 at draft m / (rho A_w) balances m g to round-off."""
    m = 4200.0
    draft = m / (RHO * 6.0)
    z_ref = 1.0 - draft  # reference point at the box's centre, bottom 1 m below it, still water at 0
    sim = _sim(_box(), m, (0.0, 0.0, z_ref), stepper=stepper)
    s = sim.advance_to(20.0)
    assert s.mode.value == 'free_flight' and s.strings[0].tension_n == 0.0
    assert abs(s.position_m[2] - z_ref) < 1e-12 and abs(s.velocity_mps[2]) < 1e-12
    assert s.events == () or all(e.kind.value not in ('water_entry', 'water_exit') for e in s.events)


def test_floating_box_heaves_with_the_period_2pi_sqrt_m_plus_a33_over_rho_g_aw():
    """Released eps = 1e-4 d above its draft d, without drag: a sinusoid about the draft with the
    period of the added mass at the draft (volume law, A33(d) = A33(inf) d / H).  The added mass and
    the momentum term vary with the displacement (quadratic terms), which moves the period and the
    mean by O((eps / d)^2) = 1e-8 relative; the samples are integrated to 1e-12 m.  The period and
    the draft are read by a least-squares fit of z0 + a cos(w t) + b sin(w t) over 10 periods."""
    from scipy.optimize import least_squares

    shape = _box(cd_vertical=0.0, cd_horizontal=0.0)
    m = 4200.0
    draft = m / (RHO * 6.0)
    eps = 1e-4 * draft
    sim = _sim(shape, m, (0.0, 0.0, 1.0 - draft + eps))
    a33 = shape.added_mass_at(draft)[0]
    period = 2.0 * math.pi * math.sqrt((m + a33) / (RHO * G * 6.0))
    ts = np.linspace(0.0, 10.0 * period, 401)[1:]
    zs = np.array([sim.advance_to(float(t)).position_m[2] for t in ts])

    def resid(p):
        return (p[0] + p[1] * np.cos(p[3] * ts) + p[2] * np.sin(p[3] * ts) - zs) / eps

    fit = least_squares(resid, [1.0 - draft, eps, 0.0, 2.0 * math.pi / period * 1.001], xtol=1e-15, ftol=1e-15,
                        gtol=1e-15)
    z0, a, b, w = fit.x
    assert 2.0 * math.pi / w == pytest.approx(period, rel=1e-7)
    assert 1.0 - z0 == pytest.approx(draft, abs=1e-7 * draft)
    assert math.hypot(a, b) == pytest.approx(eps, rel=1e-3)  # (the quadratic terms: O(eps / d))
    assert a33 > 0.1 * m  # the added mass matters: without it the period would be 10 % off


# ---------------------------------------------------------------------------------------------
# sphere sinking

@pytest.mark.parametrize('stepper', STEPPERS)
def test_sphere_sinks_on_a_slack_string_with_the_tanh_transient_to_its_terminal_speed(stepper):
    """Fully submerged from rest, A33 = (2/3) pi rho R^3 constant: (m + A33) v' = -(m - rho V) g +
    1/2 rho C_D A v^2, so v = -v_t tanh(g' t / v_t), g' = (m - rho V) g / (m + A33), v_t =
    sqrt(2 (m - rho V) g / (rho C_D A)).  Integrated to rtol 1e-12: 1e-10 relative."""
    R, cd, m = 0.5, 0.5, 1500.0
    shape = water.LoadShape('sphere', radius_m=R, cd_vertical=cd, cd_horizontal=cd, g_mps2=G, rho_kgpm3=RHO)
    V = 4.0 / 3.0 * math.pi * R ** 3
    sim = _sim(shape, m, (0.0, 0.0, -10.0), length_m=500.0, stepper=stepper)
    vt = math.sqrt(2.0 * (m - RHO * V) * G / (RHO * cd * math.pi * R * R))
    gp = (m - RHO * V) * G / (m + shape.added_mass_inf_kg)
    for t in (0.5, 1.0, 2.0, 4.0, 8.0):
        s = sim.advance_to(t)
        assert s.velocity_mps[2] == pytest.approx(-vt * math.tanh(gp * t / vt), rel=1e-10)
        assert s.position_m[2] == pytest.approx(-10.0 - vt * vt / gp * math.log(math.cosh(gp * t / vt)), rel=1e-10)
    # at 8 s the terminal speed to what remains of the transient, 1 - tanh x < 2 exp(-2 x) = 7.6e-6
    rest = 2.0 * math.exp(-2.0 * gp * 8.0 / vt)
    assert rest < 1e-5
    assert s.velocity_mps[2] == pytest.approx(-vt, rel=rest + 1e-10)
    assert s.mode.value == 'free_flight' and s.strings[0].tension_n == 0.0


@pytest.mark.parametrize('stepper', STEPPERS)
def test_a_sphere_dropped_into_calm_water_enters_and_submerges_at_located_events(stepper):
    """Dropped from 1 m above the surface: the entry at the free-fall time sqrt(2 / g) and speed
    sqrt(2 g) and the submersion later, as events.  The entry is located on the step's dense output
    (7th order, its error the step's, rtol = atol = 1e-12): 1e-11 relative."""
    R, m = 0.5, 1500.0
    shape = water.LoadShape('sphere', radius_m=R, g_mps2=G, rho_kgpm3=RHO)
    sim = _sim(shape, m, (0.0, 0.0, 1.0 + R), length_m=500.0, stepper=stepper)
    s = sim.advance_to(3.0)
    kinds = [e.kind.value for e in s.events]
    assert kinds[:2] == ['water_entry', 'submerged']
    assert s.events[0].t_s == pytest.approx(math.sqrt(2.0 / G), rel=1e-11)
    assert s.events[0].load_speed_before_mps == pytest.approx(math.sqrt(2.0 * G), rel=1e-11)
    assert s.events[1].t_s > s.events[0].t_s
    assert s.position_m[2] < -R


# ---------------------------------------------------------------------------------------------
# pushed through the surface at constant speed

def _pushed(shape: water.LoadShape, m: float, v: float, t_end: float, stepper: str = 'auto'):
    """The box's bottom 1 m above still water moving down at v; the winch pays out at v from t = 0
    (speed stepped at once): the rigid string holds the load at exactly that speed."""
    L0 = 10.0
    bottom = shape.params[4]
    x0 = (0.0, 0.0, 1.0 + bottom)
    winch = WinchSpec('w', L0, speed_limit_mps=v, accel_limit_mps2=math.inf, min_paid_out_m=1.0, max_paid_out_m=100.0)
    sim = _sim(shape, m, x0, (0.0, 0.0, -v), anchor_z=x0[2] + L0, length_m=L0, winch=winch,
               commands=(('w', WinchCommand(0.0, v)),), stepper=stepper)
    samples = [sim.advance_to(float(t)) for t in np.linspace(0.05, t_end, 60)]
    events = [e for s in samples for e in s.events if e.kind.value in ('water_entry', 'submerged')]
    return samples, events


@pytest.mark.parametrize('kind, stepper', [('box', 'kernel'), ('vertical_cylinder', 'kernel'), ('box', 'scipy')])
def test_slamming_of_a_body_pushed_through_calm_water_at_constant_speed_gives_a33_inf_v(kind, stepper):
    """Volume law: A33(h) = A33(inf) h / H, so between the entry and the submersion (located: at
    1 / v and (1 + H) / v) the momentum force is the constant (A33(inf) / H) v^2 and its impulse
    A33(inf) v.  The load moves at constant speed, so the tension is m g - rho g V(h) - (A33 / H) v^2
    (no drag): checked on the samples to 1e-10 relative, and the crossing's duration H / v to
    round-off."""
    v, m = 1.5, 30000.0
    shape = (_box(cd_vertical=0.0, cd_horizontal=0.0) if kind == 'box' else
             water.LoadShape('vertical_cylinder', radius_m=1.2, height_m=2.0, cd_vertical=0.0, cd_horizontal=0.0,
                             g_mps2=G, rho_kgpm3=RHO))
    H = 2.0
    ainf = shape.added_mass_inf_kg
    ap = shape.projected_area_m2
    samples, events = _pushed(shape, m, v, 3.6 / v, stepper)
    assert [e.kind.value for e in events] == ['water_entry', 'submerged']
    t_in, t_sub = events[0].t_s, events[1].t_s
    assert t_in == pytest.approx(1.0 / v, rel=1e-13)
    assert t_sub - t_in == pytest.approx(H / v, rel=1e-12)
    slam = ainf / H * v * v
    for s in samples:
        assert s.velocity_mps[2] == pytest.approx(-v, rel=1e-12)
        h = min(max(v * s.t_s - 1.0, 0.0), H)
        expected = m * G - RHO * G * ap * h - (slam if t_in < s.t_s < t_sub else 0.0)
        assert s.strings[0].tension_n == pytest.approx(expected, rel=1e-10)
    assert slam * (t_sub - t_in) == pytest.approx(ainf * v, rel=1e-12)


def test_slamming_impulse_with_an_added_mass_table_is_its_last_row_times_v():
    """A table (h_i, A_i): dA33/dh is constant between rows (restart points of the integration),
    so the momentum force is piecewise constant, slope_i v^2 for a time (h_i+1 - h_i) / v, and the
    impulse is A_last v."""
    v, m = 1.0, 30000.0
    rows = ((0.2, 3000.0), (0.8, 6000.0), (1.5, 7000.0))
    shape = _box(cd_vertical=0.0, cd_horizontal=0.0, added_mass_table=rows)
    samples, events = _pushed(shape, m, v, 3.4)
    t_in = events[0].t_s
    hs = [0.0] + [r[0] for r in rows]
    As = [0.0] + [r[1] for r in rows]
    impulse = 0.0
    for i in range(len(rows)):
        slope = (As[i + 1] - As[i]) / (hs[i + 1] - hs[i])
        impulse += slope * v * v * (hs[i + 1] - hs[i]) / v
        inside = [s for s in samples if t_in + hs[i] / v < s.t_s < t_in + hs[i + 1] / v]
        assert inside
        for s in inside:
            h = v * (s.t_s - t_in)
            assert s.strings[0].tension_n == pytest.approx(m * G - RHO * G * 6.0 * h - slope * v * v, rel=1e-10)
    assert impulse == pytest.approx(rows[-1][1] * v, rel=1e-13)


# ---------------------------------------------------------------------------------------------
# snatch

@pytest.mark.parametrize('k', [2.0e5, 5.0e6])
def test_an_elastic_sling_snatching_a_submerged_sphere_peaks_at_the_spring_closed_form(k):
    """Fully submerged, no drag: after the sling goes taut at speed v, (M + A33) x'' = -W' - K x,
    so T_max = W' + sqrt(W'^2 + K (M + A33) v^2) (W' the weight in water), to the located tension
    maximum (the kernel locates the maxima of an elastic string's tension): 1e-9.  DNV-RP-H103
    4.7.2's F_static + v sqrt(K (M + A33)) falls short of it by less than W'.  Without the added
    mass the peak would be off by far more than the tolerance."""
    R = 0.6
    shape = water.LoadShape('sphere', radius_m=R, cd_vertical=0.0, cd_horizontal=0.0, g_mps2=G, rho_kgpm3=RHO)
    V = 4.0 / 3.0 * math.pi * R ** 3
    m = 3.0 * RHO * V
    a33 = shape.added_mass_inf_kg
    w_sub = (m - RHO * V) * G
    L = 20.0
    # the sling slack by 0.2 m, the sphere falling at 1 m/s: it goes taut at the speed the event reports
    sim = _sim(shape, m, (0.0, 0.0, -L + 0.2), (0.0, 0.0, -1.0), strings=ElasticStrings(k * L, 0.0),
               anchor_z=0.0, length_m=L, mrp_above_swl_m=-5.0, stepper='kernel')
    s = sim.advance_to(0.5 if k > 1e6 else 2.5)
    taut = [e for e in s.events if e.kind.value in ('taut', 'impact')]
    assert taut
    v = taut[0].load_speed_before_mps
    assert v > 1.0
    exact = w_sub + math.sqrt(w_sub ** 2 + k * (m + a33) * v ** 2)
    peak = s.strings[0].peak_tension_n
    assert peak == pytest.approx(exact, rel=1e-9)
    rp = w_sub + v * math.sqrt(k * (m + a33))
    assert 0.0 < peak - rp < w_sub
    assert abs(w_sub + math.sqrt(w_sub ** 2 + k * m * v ** 2) - peak) > 1e3 * 1e-9 * peak
