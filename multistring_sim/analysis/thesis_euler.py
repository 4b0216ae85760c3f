"""The thesis's own scheme for the driven V (Program_3, Sec. II.C-D): fixed-step forward Euler.

A baseline to measure the event-driven core against, not a method to use.  Written from the
thesis's text (its appendix code is damaged), in our axes (x forward, z up; s1 the front
string at +x, s2 the rear one), planar, rigid strings, r = 0:

* swing on one string, angle theta about it (theta > 0: load forward of its rest point, on the
  rear string s2; theta < 0: on s1), inclination beta = alpha + |theta|.  Eq. (2.60) in our
  axes, from the tangential component of Newton's law with the support's acceleration (X'', Y''):

      s2: theta'' = (-X'' cos(beta) - (g + Y'') sin(beta)) / l
      s1: theta'' = (-X'' cos(beta) + (g + Y'') sin(beta)) / l

  stepped by forward Euler: theta += dt theta', theta' += dt theta''(t, theta);
* switch: when theta changes sign within a step, the other string takes over with
  theta' -> theta' cos(2 alpha) (eq. 2.55, r = 0), applied at the step, not at the crossing;
* jump: when the taut string's tension, eq. (2.61) T = m (l theta'^2 + (g + Y'') cos(beta)
  + s X'' sin(beta)) (s = +1 on s1, -1 on s2), is negative at a step, the load flies free
  (eq. 2.65, forward Euler in the support frame: x'' = -X'', z'' = -(g + Y''));
* re-catch: at the first step where the load is beyond a string's length moving outward, the string's
  angle follows from the position (eqs 2.66-2.67: the load is put back on the string's circle)
  and theta' from the velocity across the string (eq. 2.69; r = 0 removes the part along it).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from ..errors import ConfigError

Accel = Callable[[float], Sequence[float]]   # t_s -> support linear acceleration (x, y, z), m/s^2


@dataclass(frozen=True)
class EulerRun:
    """Forward-Euler trajectory of the driven V, sampled every step."""

    dt_s: float
    t_s: tuple[float, ...]
    x_m: tuple[float, ...]          # load, support frame
    z_m: tuple[float, ...]
    tension_n: tuple[float, ...]    # taut string's (0 in flight)
    jumps: tuple[tuple[float, float], ...]  # (start, end) of each free flight, s (end = inf if open)
    switches_s: tuple[float, ...]


def _pos(alpha: float, ell: float, theta: float) -> tuple[float, float]:
    half = ell * math.sin(alpha)
    beta = alpha + abs(theta)
    if theta >= 0.0:      # on s2 (anchor at -x)
        return (-half + ell * math.sin(beta), -ell * math.cos(beta))
    return (half - ell * math.sin(beta), -ell * math.cos(beta))


def run_thesis_euler(alpha_rad: float, drop_m: float, mass_kg: float, accel: Accel, t_end_s: float,
                     dt_s: float, *, g_mps2: float = 9.81, theta0_rad: float = 0.0,
                     theta_rate0_rps: float = 0.0) -> EulerRun:
    """Integrate the driven V from (theta0, theta_rate0) to ``t_end_s`` with forward Euler at ``dt_s``."""
    if not 0.0 < alpha_rad < math.pi / 4:
        raise ConfigError('alpha_rad', alpha_rad, 'an angle in (0, pi/4) (the switch rule needs alpha < 45 deg)')
    for key, v in (('drop_m', drop_m), ('mass_kg', mass_kg), ('t_end_s', t_end_s), ('dt_s', dt_s),
                   ('g_mps2', g_mps2)):
        if not (math.isfinite(v) and v > 0.0):
            raise ConfigError(key, v, 'a finite number > 0')
    ell = drop_m / math.cos(alpha_rad)
    half = ell * math.sin(alpha_rad)
    anchors = ((half, 0.0), (-half, 0.0))        # s1, s2 in (x, z)
    c2a = math.cos(2.0 * alpha_rad)
    theta, w = theta0_rad, theta_rate0_rps
    # at rest at theta = 0 the V is on both strings; treat the side by the sign of what pushes it
    flying = False
    x = z = vx = vz = 0.0
    ts, xs, zs, tens = [], [], [], []
    jumps: list[list[float]] = []
    switches: list[float] = []
    n = int(math.ceil(t_end_s / dt_s - 1e-9))
    for k in range(n + 1):
        t = k * dt_s
        a = accel(t)
        X, Y = float(a[0]), float(a[2])
        gy = g_mps2 + Y
        if not flying:
            side = 1.0 if (theta > 0.0 or (theta == 0.0 and w > 0.0)) else -1.0
            if theta == 0.0 and w == 0.0:
                # resting on both strings: it leaves towards the string that goes slack (eq. 2.63)
                side = 1.0 if -X * math.cos(alpha_rad) - gy * math.sin(alpha_rad) > 0.0 else (
                    -1.0 if -X * math.cos(alpha_rad) + gy * math.sin(alpha_rad) < 0.0 else 0.0)
            beta = alpha_rad + abs(theta)
            s_str = -1.0 if side > 0 else 1.0     # s2 carries theta > 0, s1 theta < 0
            T = mass_kg * (ell * w * w + gy * math.cos(beta) + s_str * X * math.sin(beta))
            if side == 0.0:
                # at rest on both strings: the larger of eq. (2.62)'s pair
                T = mass_kg / 2.0 * (gy / math.cos(alpha_rad) + abs(X) / math.sin(alpha_rad))
                acc_theta = 0.0
            elif side > 0:
                acc_theta = (-X * math.cos(beta) - gy * math.sin(beta)) / ell
            else:
                acc_theta = (-X * math.cos(beta) + gy * math.sin(beta)) / ell
            px, pz = _pos(alpha_rad, ell, theta)
            if T < 0.0:
                # jump: leave the circle with the current velocity (eq. 2.65)
                flying = True
                if theta >= 0.0:
                    vx, vz = ell * w * math.cos(beta), ell * w * math.sin(beta)
                else:
                    vx, vz = -ell * (-w) * math.cos(beta), ell * (-w) * math.sin(beta)
                x, z = px, pz
                jumps.append([t, math.inf])
            else:
                ts.append(t)
                xs.append(px)
                zs.append(pz)
                tens.append(T)
                new_theta = theta + dt_s * w
                w = w + dt_s * acc_theta
                if new_theta * theta < 0.0:
                    w *= c2a                       # eq. 2.55, r = 0, at the step
                    switches.append(t + dt_s)
                theta = new_theta
                continue
        # free flight
        ts.append(t)
        xs.append(x)
        zs.append(z)
        tens.append(0.0)
        x, z = x + dt_s * vx, z + dt_s * vz
        vx, vz = vx - dt_s * X, vz - dt_s * gy
        # caught: beyond a string's length and moving outward along it (right after the jump the
        # Euler step leaves the circle tangentially by O(dt^2) while the radial speed is inward)
        reach = [math.hypot(x - ax, z - az) - ell for ax, az in anchors]
        i = 0 if reach[0] >= reach[1] else 1
        ax, az = anchors[i]
        outward = (x - ax) * vx + (z - az) * vz > 0.0
        if reach[i] >= 0.0 and outward:
            beta = math.atan2(abs(x - ax), az - z)          # eq. 2.66: inclination from the position
            if i == 1:   # s2: theta = beta - alpha >= 0 (eq. 2.67)
                theta = max(beta - alpha_rad, 0.0)
                w = (vx * math.cos(beta) + vz * math.sin(beta)) / ell   # eq. 2.69: across the string
            else:
                theta = -max(beta - alpha_rad, 0.0)
                w = -(-vx * math.cos(beta) + vz * math.sin(beta)) / ell
            flying = False
            jumps[-1][1] = t + dt_s
    return EulerRun(dt_s=dt_s, t_s=tuple(ts), x_m=tuple(xs), z_m=tuple(zs), tension_n=tuple(tens),
                    jumps=tuple((a, b) for a, b in jumps), switches_s=tuple(switches))
