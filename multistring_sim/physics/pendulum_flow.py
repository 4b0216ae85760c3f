"""The exact flow of a load on one taut string from a fixed anchor, swinging in a vertical plane.

With the support at rest and level the swing is the simple pendulum, solved by Jacobi's
elliptic functions: with omega = sqrt(g / L), k = sin(phi_max / 2), m = k^2,

    sin(phi / 2) = k sn(u | m),   dphi/dt = 2 k omega cn(u | m),   u = u0 + omega (t - t0),

phi measured from the downward vertical.  The string pulls T = m_load g (3 cos(phi) - 2 cos(phi_max))
and lets go where cos(phi) = (2/3) cos(phi_max) (only when phi_max > 90 deg).  The times at which
the swing reaches a given angle follow from the incomplete elliptic integral F (scipy), so events
(the string going slack, another string becoming taut) come out in closed form, to round-off.
Only oscillations (phi_max < 180 deg) are handled; the caller integrates anything else.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from scipy.special import ellipj, ellipk, ellipkinc

Vec3 = tuple[float, float, float]


def _dot(a: Sequence[float], b: Sequence[float]) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@dataclass(frozen=True)
class PlanarPendulumFlow:
    """The swing about ``anchor`` (support frame, m) of a string of ``length_m``, gravity -z."""

    anchor: Vec3
    length_m: float
    g_mps2: float
    t0_s: float
    e: Vec3            # horizontal unit vector of the swing plane (phi > 0 towards +e)
    omega_rps: float   # sqrt(g / L)
    k: float           # sin(phi_max / 2)
    u0: float          # elliptic argument at t0
    quarter: float     # K(m)

    @staticmethod
    def start(anchor: Sequence[float], length_m: float, g_mps2: float, t0_s: float,
              x: Sequence[float], v: Sequence[float]) -> PlanarPendulumFlow | None:
        """The flow through state (x, v), or None when it is not a planar oscillation."""
        L = length_m
        r = (x[0] - anchor[0], x[1] - anchor[1], x[2] - anchor[2])
        rh = math.hypot(r[0], r[1])
        vh = math.hypot(v[0], v[1])
        if rh > 1e-9 * L:
            e = (r[0] / rh, r[1] / rh, 0.0)
        elif vh > 0.0:
            e = (v[0] / vh, v[1] / vh, 0.0)
        else:
            e = (1.0, 0.0, 0.0)
        # Out-of-plane angular momentum must vanish (else: a spherical pendulum, not handled here).
        normal = (-e[1], e[0], 0.0)
        speed = math.sqrt(_dot(v, v))
        if abs(_dot(normal, v)) > 1e-13 * (speed + math.sqrt(g_mps2 * L)) or abs(_dot(normal, r)) > 1e-12 * L:
            return None
        phi = math.atan2(_dot(r, e), -r[2])
        tangent = (math.cos(phi) * e[0], math.cos(phi) * e[1], math.sin(phi))
        w2 = g_mps2 / L
        rate = _dot(v, tangent) / L
        omega = math.sqrt(w2)
        # k^2 = sin^2(phi_max / 2) = sin^2(phi / 2) + (dphi/dt)^2 / (4 omega^2): no cancellation.
        sin_half = math.sin(phi / 2.0)
        cn_scaled = rate / (2.0 * omega)
        m = sin_half * sin_half + cn_scaled * cn_scaled
        if m >= 1.0 - 1e-9:
            return None  # over the top: not an oscillation
        k = math.sqrt(m)
        if k == 0.0:
            return None  # at rest at the bottom: nothing to gain
        K = float(ellipk(m))
        # Jacobi amplitude psi: sin(psi) = sn(u0), cos(psi) = cn(u0), from position and velocity
        # together (well conditioned at the turning points too); F(psi + n pi) = F(psi) + 2 n K.
        psi = math.atan2(sin_half / k, cn_scaled / k)
        n = round(psi / math.pi)
        u0 = float(ellipkinc(psi - n * math.pi, m)) + 2.0 * n * K
        return PlanarPendulumFlow(tuple(anchor), L, g_mps2, t0_s, e, omega, k, u0, K)  # type: ignore[arg-type]

    @property
    def cos_phi_max(self) -> float:
        return 1.0 - 2.0 * self.k * self.k

    def _u(self, t_s: float) -> float:
        u = self.u0 + self.omega_rps * (t_s - self.t0_s)
        return math.fmod(u, 4.0 * self.quarter)

    def angle(self, t_s: float) -> tuple[float, float]:
        """(phi, dphi/dt) at ``t_s``."""
        sn, cn, _dn, _ph = ellipj(self._u(t_s), self.k * self.k)
        return 2.0 * math.asin(max(-1.0, min(1.0, self.k * float(sn)))), 2.0 * self.k * self.omega_rps * float(cn)

    def state(self, t_s: float) -> tuple[list[float], list[float]]:
        """Position and velocity (support frame) at ``t_s``."""
        phi, rate = self.angle(t_s)
        s, c = math.sin(phi), math.cos(phi)
        L, a, e = self.length_m, self.anchor, self.e
        x = [a[0] + L * s * e[0], a[1] + L * s * e[1], a[2] - L * c]
        v = [L * rate * c * e[0], L * rate * c * e[1], L * rate * s]
        return x, v

    def peak_tension_n(self, mass_kg: float) -> float:
        """T at the bottom of the swing: m g (3 - 2 cos(phi_max))."""
        return mass_kg * self.g_mps2 * (3.0 - 2.0 * self.cos_phi_max)

    def passes_bottom(self, t0_s: float, t1_s: float) -> bool:
        """Whether phi goes through 0 in (t0, t1] (sn(u) = 0 at u = 2 n K)."""
        two_k = 2.0 * self.quarter
        u0 = self.u0 + self.omega_rps * (t0_s - self.t0_s)
        u1 = self.u0 + self.omega_rps * (t1_s - self.t0_s)
        return math.floor(u1 / two_k) > math.floor(u0 / two_k)

    def next_time_at(self, phi: float, increasing: bool, after_s: float) -> float | None:
        """First time > ``after_s`` at which the swing reaches ``phi`` moving the given way."""
        s = math.sin(phi / 2.0) / self.k
        if abs(s) > 1.0:
            return None
        m = self.k * self.k
        ua = float(ellipkinc(math.asin(s), m))
        target = ua if increasing else 2.0 * self.quarter - ua
        period_u = 4.0 * self.quarter
        u_after = self.u0 + self.omega_rps * (after_s - self.t0_s)
        n = math.floor((u_after - target) / period_u) + 1
        u = target + n * period_u
        t = self.t0_s + (u - self.u0) / self.omega_rps
        if t <= after_s:
            t += period_u / self.omega_rps
        return t

    def angles_at_distance(self, point: Sequence[float], distance_m: float) -> list[float]:
        """Angles at which the load is ``distance_m`` from ``point`` (another string's anchor).

        |a + L w(phi) - p|^2 = d^2 with w = (sin(phi) e, -cos(phi)) gives A sin(phi) + B cos(phi) = C.
        """
        dvec = (self.anchor[0] - point[0], self.anchor[1] - point[1], self.anchor[2] - point[2])
        L = self.length_m
        A = 2.0 * L * _dot(dvec, self.e)
        B = -2.0 * L * dvec[2]
        C = distance_m * distance_m - _dot(dvec, dvec) - L * L
        R = math.hypot(A, B)
        if R == 0.0 or abs(C) > R:
            return []
        base = math.atan2(A, B)
        spread = math.acos(C / R)
        out = []
        for phi in (base + spread, base - spread):
            phi = math.atan2(math.sin(phi), math.cos(phi))
            out.append(phi)
        return out

    def distance_rate_sign(self, point: Sequence[float], phi: float) -> float:
        """Sign of d|x - p|/dphi at ``phi``: > 0 when swinging towards larger phi lengthens it."""
        dvec = (self.anchor[0] - point[0], self.anchor[1] - point[1], self.anchor[2] - point[2])
        A = 2.0 * self.length_m * _dot(dvec, self.e)
        B = -2.0 * self.length_m * dvec[2]
        return A * math.cos(phi) - B * math.sin(phi)
