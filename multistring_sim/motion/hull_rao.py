"""Vessel motion RAOs from a hull: its geometry, its mass and the six-dof equation of motion.

The hydrodynamic coefficients (added mass A(w), radiation damping B(w), wave excitation
F(w, beta), hydrostatic stiffness C) come from a boundary-element solver -- Capytaine, called by
``multistring-sim rao`` (:mod:`multistring_sim.cli.rao_cmd`); this module imports none and does
the rest with numpy:

* the hull forms (:class:`HullForm`): a **box** barge L x B x T, and a **monohull**, the
  generalised Wigley hull with half-breadth

      y(x, z) = B/2 (1 - |2x/L|^a) (1 - |z/T|^b),   -L/2 <= x <= L/2,  -T <= z <= 0

  (a the waterline exponent, b the section exponent; a = b = 2 is the classic Wigley hull of the
  seakeeping benchmarks).  Closed forms: displaced volume V = L B T a/(a+1) b/(b+1), waterplane
  area A_w = L B a/(a+1), centre of buoyancy KB = T - T (b+1)/(2 (b+2)), metacentric radii
  BM_T = I_T / V, BM_L = I_L / V with I_T = L B^3/12 J(a), J(a) = int_0^1 (1 - s^a)^3 ds
  = 1 - 3/(a+1) + 3/(2a+1) - 1/(3a+1), and I_L = B L^3/12 a/(a+3); a box is a = b = infinity
  (V = L B T, KB = T/2, BM_T = B^2/(12 T)).  :meth:`HullForm.quarter_panels` meshes the wetted
  surface's quarter x, y >= 0 (outward normals, open at the waterline z = 0; planar quads), uniformly or
  graded in depth for short waves (:func:`graded_panel_m`: h_s exp(k d / 2), the size that holds a
  panel's error (k h)^2 exp(-k d) at its waterline value); :meth:`HullForm.panels` is the whole hull,
  the quarter reflected as Capytaine's two symmetries reflect it (:func:`mirror_quarter`);
* the mass (:func:`mass_matrix`): a freely floating vessel weighs its displaced water, m = rho V,
  with its centre of gravity above the centre of buoyancy at KG above the keel and the given
  radii of gyration about it; the 6 x 6 rigid-body matrix about the MRP is

      M = [[m I, -m [r]x], [m [r]x, I_G - m [r]x [r]x]],   r = CoG - MRP;

* the equation of motion per frequency w and heading beta (:func:`rao_from_coefficients`), in
  this package's time convention q = Re(X exp(i w t)) (Capytaine's is exp(-i w t): its complex
  amplitudes are the conjugates of these):

      [-w^2 (M + A(w)) + i w (B(w) + B_v(w)) + C] X(w, beta) = F(w, beta),

  X the RAO per metre of wave amplitude, phase relative to the wave elevation at the MRP.  Potential
  flow damps roll very little; ``roll_damping_ratio`` zeta adds the equivalent linear viscous roll
  damping B_v44 = 2 zeta sqrt(C44 (M44 + A44(w))) (a fraction of critical, as bilge keels give);
* the natural period of a dof (:func:`natural_period_s`): the fixed point of
  w = sqrt(C_kk / (M_kk + A_kk(w))), A interpolated on the computed frequencies;
* the writer of the RAO table format that :mod:`multistring_sim.motion.rao` reads
  (:func:`table_text`).

Axes: the MRP at the waterplane centre on the waterline, x forward, y to port, z up (REP-103, as
:mod:`multistring_sim.motion.vessel`); heading beta the direction the waves travel to, from x
towards y (0 following seas, 180 head seas) -- Capytaine's ``wave_direction`` is the same angle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigError
from .rao import COLUMNS, RaoTable
from .vessel import DOFS

RHO_SEAWATER_KGPM3 = 1025.0
G_MPS2 = 9.81
HULL_KINDS = ('box', 'monohull')
_ANGULAR = ('roll', 'pitch', 'yaw')


def require_positive(key: str, value: float, what: str) -> float:
    """``value`` as a float if finite and > 0, else ConfigError(key, value, what)."""
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise ConfigError(key, value, what)
    return v


def _wigley_j(a: float) -> float:
    """int_0^1 (1 - s^a)^3 ds."""
    return 1.0 - 3.0 / (a + 1.0) + 3.0 / (2.0 * a + 1.0) - 1.0 / (3.0 * a + 1.0)


@dataclass(frozen=True)
class HullForm:
    """A parametric hull from its main dimensions (see the module docstring)."""

    kind: str
    length_m: float
    beam_m: float
    draft_m: float
    waterline_exponent: float = 2.0
    section_exponent: float = 2.0

    def __post_init__(self) -> None:
        if self.kind not in HULL_KINDS:
            raise ConfigError('--hull', self.kind, f'one of {", ".join(HULL_KINDS)}')
        require_positive('--length-m', self.length_m, 'a hull length > 0 m')
        require_positive('--beam-m', self.beam_m, 'a beam > 0 m')
        require_positive('--draft-m', self.draft_m, 'a draft > 0 m')
        if self.beam_m > self.length_m:
            raise ConfigError('--beam-m', self.beam_m, f'a beam <= the length {self.length_m:g} m')
        if self.draft_m > self.beam_m:
            raise ConfigError('--draft-m', self.draft_m,
                              f'a draft <= the beam {self.beam_m:g} m (a floating hull, not a spar)')
        for key, v in (('--waterline-exponent', self.waterline_exponent),
                       ('--section-exponent', self.section_exponent)):
            if not (math.isfinite(float(v)) and 1.0 <= float(v) <= 20.0):
                raise ConfigError(key, v, 'an exponent in [1, 20]')

    # -- closed forms ------------------------------------------------------------------------
    @property
    def _fractions(self) -> tuple[float, float]:
        """(waterplane coefficient a/(a+1), section fullness b/(b+1)); 1, 1 for a box."""
        if self.kind == 'box':
            return 1.0, 1.0
        a, b = self.waterline_exponent, self.section_exponent
        return a / (a + 1.0), b / (b + 1.0)

    @property
    def volume_m3(self) -> float:
        cw, cs = self._fractions
        return self.length_m * self.beam_m * self.draft_m * cw * cs

    @property
    def block_coefficient(self) -> float:
        cw, cs = self._fractions
        return cw * cs

    @property
    def waterplane_area_m2(self) -> float:
        return self.length_m * self.beam_m * self._fractions[0]

    @property
    def kb_m(self) -> float:
        """Centre of buoyancy above the keel."""
        if self.kind == 'box':
            return self.draft_m / 2.0
        b = self.section_exponent
        return self.draft_m * (1.0 - (b + 1.0) / (2.0 * (b + 2.0)))

    @property
    def waterplane_inertia_t_m4(self) -> float:
        """Second moment of the waterplane area about the x axis."""
        j = 1.0 if self.kind == 'box' else _wigley_j(self.waterline_exponent)
        return self.length_m * self.beam_m ** 3 / 12.0 * j

    @property
    def waterplane_inertia_l_m4(self) -> float:
        """Second moment of the waterplane area about the y axis."""
        a = math.inf if self.kind == 'box' else self.waterline_exponent
        f = 1.0 if a == math.inf else a / (a + 3.0)
        return self.beam_m * self.length_m ** 3 / 12.0 * f

    @property
    def km_t_m(self) -> float:
        """Transverse metacentre above the keel, KB + BM_T."""
        return self.kb_m + self.waterplane_inertia_t_m4 / self.volume_m3

    def half_breadth_m(self, x_m: np.ndarray, z_m: np.ndarray) -> np.ndarray:
        x = np.asarray(x_m, dtype=float)
        z = np.asarray(z_m, dtype=float)
        if self.kind == 'box':
            return np.full(np.broadcast(x, z).shape, self.beam_m / 2.0)
        fx = 1.0 - np.abs(2.0 * x / self.length_m) ** self.waterline_exponent
        gz = 1.0 - np.abs(z / self.draft_m) ** self.section_exponent
        out: np.ndarray = self.beam_m / 2.0 * np.clip(fx, 0.0, None) * np.clip(gz, 0.0, None)
        return out

    # -- the wetted surface ------------------------------------------------------------------
    def panels(self, panel_m: float, surface_panel_m: float | None = None,
               decay_wavenumber_per_m: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(vertices (n, 3), quads (m, 4)) of the wetted surface, normals out of the hull, open at the
        waterline: :meth:`quarter_panels` reflected across y = 0 and then x = 0 (:func:`mirror_quarter`),
        the very panels Capytaine's two reflection symmetries build from the quarter."""
        return mirror_quarter(*self.quarter_panels(panel_m, surface_panel_m, decay_wavenumber_per_m))

    def quarter_panels(self, panel_m: float, surface_panel_m: float | None = None,
                       decay_wavenumber_per_m: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """The wetted surface's quarter x >= 0, y >= 0 (the hull is symmetric about y = 0 and x = 0).

        Panels are at most about ``panel_m`` on a side.  With ``surface_panel_m`` (smaller) the mesh is
        graded in depth for waves of wavenumber k = ``decay_wavenumber_per_m``: a row of panels whose
        top is at depth d gets the size :func:`graded_panel_m` (``surface_panel_m`` exp(k d / 2), at most
        ``panel_m``) along the hull too -- rows of different sizes meet without sharing vertices
        (constant-panel BEM needs no conforming mesh).
        """
        h = require_positive('--panel-m', panel_m, 'a panel size > 0 m')
        hs = h if surface_panel_m is None else min(h, require_positive('--panel-m', surface_panel_m,
                                                                        'a surface panel size > 0 m'))
        k = float(decay_wavenumber_per_m)
        if not (math.isfinite(k) and k >= 0.0):
            raise ConfigError('decay_wavenumber_per_m', decay_wavenumber_per_m, 'a wavenumber >= 0 1/m')

        def size(depth_m: float) -> float:
            return graded_panel_m(depth_m, hs, k, h)
        L, B, T = self.length_m, self.beam_m, self.draft_m
        patches: list[tuple[np.ndarray, np.ndarray]] = []
        if self.kind == 'box':
            z = _graded_nodes(T, size, 3) - T
            hb = size(T)
            x_b = np.linspace(0.0, L / 2, max(2, math.ceil(L / 2 / hb)) + 1)
            y_b = np.linspace(0.0, B / 2, max(1, math.ceil(B / 2 / hb)) + 1)
            patches.append(_grid(lambda u, v: (u, v, np.full_like(u, -T)), x_b, y_b))          # bottom
            for z0, z1 in zip(z[:-1], z[1:], strict=True):
                hr_ = size(-z1)  # the row's top, where the waves are strongest
                zz = np.array([z0, z1])
                y = np.linspace(0.0, B / 2, max(1, math.ceil(B / 2 / hr_)) + 1)
                x = np.linspace(0.0, L / 2, max(2, math.ceil(L / 2 / hr_)) + 1)
                patches.append(_grid(lambda u, v: (np.full_like(u, L / 2), u, v), y, zz))       # bow
                patches.append(_grid(lambda u, v: (u, np.full_like(u, B / 2), v), x, zz))       # port side
        else:
            # z nodes at equal arc length along the midship section (the full sections near the keel
            # turn fast: equal z steps would give long panels there), graded with the depth
            zs = np.linspace(-T, 0.0, 2001)
            ys = self.half_breadth_m(np.zeros_like(zs), zs)
            arc = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(zs), np.diff(ys)))])
            s_keel = _graded_nodes(arc[-1], lambda s: size(-float(np.interp(arc[-1] - s, arc, zs))), 3)
            z = np.interp(s_keel, arc, zs)
            z[0], z[-1] = -T, 0.0
            for z0, z1 in zip(z[:-1], z[1:], strict=True):
                hr_ = size(-z1)
                x = np.linspace(0.0, L / 2, max(2, math.ceil(L / 2 / hr_)) + 1)
                patches.append(_grid(lambda u, v: (u, self.half_breadth_m(u, v), v), x, np.array([z0, z1])))
        verts, quads = _merge(patches)
        quads = _outward(verts, quads, np.array([0.0, 0.0, -T / 2]))
        return (verts, quads) if self.kind == 'box' else _flattened(verts, quads)


def graded_panel_m(depth_m: float, surface_panel_m: float, wavenumber_per_m: float, max_panel_m: float) -> float:
    """The panel size at ``depth_m`` below the waterline for waves of wavenumber k: h_s exp(k d / 2),
    at most ``max_panel_m``.  A wave's potential decays as exp(-k d) with depth, and a constant panel
    of size h makes an error ~ (k h)^2 in it: the size that holds (k h)^2 exp(-k d) at its value at
    the surface, (k h_s)^2."""
    return min(max_panel_m, surface_panel_m * math.exp(0.5 * wavenumber_per_m * max(depth_m, 0.0)))


def _graded_nodes(extent: float, size: object, min_count: int) -> np.ndarray:
    """Nodes on [0, extent] (``extent`` the waterline, 0 the keel), laid from the waterline down with the
    step ``size(distance from the waterline)`` at each node and stretched so the last lands on the keel;
    increasing order; at least ``min_count`` equal intervals."""
    s = [0.0]
    while s[-1] < extent * (1.0 - 1e-9):
        s.append(s[-1] + float(size(s[-1])))  # type: ignore[operator]
    nodes = np.array(s) * (extent / s[-1])
    if nodes.size - 1 < min_count:
        nodes = np.linspace(0.0, extent, min_count + 1)
    out: np.ndarray = extent - nodes[::-1]
    out[0], out[-1] = 0.0, extent
    return out


def _flattened(verts: np.ndarray, quads: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each quad of a side patch y = f(x, z) (corners on a rectangle of (x, z)) made planar by moving its
    corners' y by -+ its warp w = (y0 - y1 + y2 - y3) / 4, each quad with its own four vertices.

    A curved hull's quads are warped by O(h^2 curvature), the order of the panels' own chord error, and a
    warped quad's centre and area depend on the diagonal it is split along (Capytaine splits v0-v2):
    the mirror image Capytaine's symmetries make of a quad (its vertices reversed, split along the
    other diagonal) would not be the quad's reflection, and head seas would roll the hull by ~1e-4 of
    the beam seas' roll.  A planar quad has one centre and one area whatever the split: the reflected
    panels are exact mirror images and the symmetric solve is exact.  x and z stay as they are (the
    waterline at z = 0, the keel's depth); neighbours meet with gaps O(w), which a constant-panel BEM
    does not need closed."""
    p = verts[quads].copy()                              # (m, 4, 3)
    w = 0.25 * (p[:, 0, 1] - p[:, 1, 1] + p[:, 2, 1] - p[:, 3, 1])
    p[:, :, 1] += w[:, None] * np.array([-1.0, 1.0, -1.0, 1.0])
    return p.reshape(-1, 3), np.arange(4 * quads.shape[0]).reshape(-1, 4)


def mirror_quarter(verts: np.ndarray, quads: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The whole hull from its quarter x >= 0, y >= 0, as Capytaine's nested ``ReflectionSymmetricMesh``
    (xOz inside yOz) merges it: [quarter, its mirror in y, both mirrored in x]; a mirror reverses the
    order of each face's vertices (the normals stay outward).  Vertices on the planes are not merged."""
    vy = verts * np.array([1.0, -1.0, 1.0])
    half_v = np.concatenate([verts, vy])
    half_q = np.concatenate([quads, quads[:, ::-1] + verts.shape[0]])
    vx = half_v * np.array([-1.0, 1.0, 1.0])
    return (np.concatenate([half_v, vx]),
            np.concatenate([half_q, half_q[:, ::-1] + half_v.shape[0]]))


def _grid(surface: object, u: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    uu, vv = np.meshgrid(u, v, indexing='ij')
    px, py, pz = surface(uu, vv)  # type: ignore[operator]
    verts = np.stack([px, py, pz], axis=-1).reshape(-1, 3)
    nu, nv = u.size, v.size
    ii, jj = np.meshgrid(np.arange(nu - 1), np.arange(nv - 1), indexing='ij')
    i, j = ii.ravel(), jj.ravel()
    quads = np.stack([i * nv + j, (i + 1) * nv + j, (i + 1) * nv + j + 1, i * nv + j + 1], axis=1)
    return verts, quads


def _merge(patches: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    """Join patches, merging coincident vertices (shared edges, the keel and the stems)."""
    verts = np.concatenate([p[0] for p in patches])
    offsets = np.cumsum([0] + [p[0].shape[0] for p in patches[:-1]])
    quads = np.concatenate([p[1] + o for p, o in zip(patches, offsets, strict=True)])
    scale = float(np.abs(verts).max()) or 1.0
    keys = np.round(verts / (scale * 1e-9)).astype(np.int64)
    uniq, inverse = np.unique(keys, axis=0, return_inverse=True)
    merged = np.zeros((uniq.shape[0], 3))
    merged[inverse.reshape(-1)] = verts
    return merged, inverse.reshape(-1)[quads]


def face_geometry(verts: np.ndarray, quads: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(centres (m, 3), unit normals (m, 3), areas (m,)) of planar-ish quads (v0 v1 v2 v3)."""
    p = verts[quads]
    n = 0.5 * np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1])
    area = np.linalg.norm(n, axis=1)
    centre = p.mean(axis=1)
    return centre, n / area[:, None], area


def _outward(verts: np.ndarray, quads: np.ndarray, inside: np.ndarray) -> np.ndarray:
    c, n, _a = face_geometry(verts, quads)
    flip = np.einsum('ij,ij->i', n, c - inside) < 0.0
    out = quads.copy()
    out[flip] = out[flip][:, [0, 3, 2, 1]]  # reversed, the same diagonal v0-v2 (see panels)
    return out


def panel_volume_m3(verts: np.ndarray, quads: np.ndarray) -> float:
    """Displaced volume of an open-topped wetted surface, int z n_z dS (the lid at z = 0 adds nothing)."""
    c, n, a = face_geometry(verts, quads)
    return float(np.sum(c[:, 2] * n[:, 2] * a))


def default_panel_m(hull: HullForm, omega_max_rps: float, gravity_mps2: float = G_MPS2) -> float:
    """A panel size that resolves the shortest wave: lambda(w_max) / 7 (Capytaine asks lambda >= 8
    panel radii, a quad's radius being ~0.7 of its side), and at least 8 panels along the length and
    4 across the beam (:meth:`HullForm.panels` puts at least 3 over the draft)."""
    wavelength_m = 2.0 * math.pi * gravity_mps2 / omega_max_rps ** 2
    return min(wavelength_m / 7.0, hull.length_m / 8.0, hull.beam_m / 4.0)


# -- mass -----------------------------------------------------------------------------------

def skew(r: np.ndarray) -> np.ndarray:
    x, y, z = (float(v) for v in r)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


@dataclass(frozen=True)
class MassProperties:
    """Mass m (kg), centre of gravity (m, MRP axes) and radii of gyration about it (m)."""

    mass_kg: float
    cog_m: tuple[float, float, float]
    radii_of_gyration_m: tuple[float, float, float]

    def matrix(self) -> np.ndarray:
        """The 6 x 6 rigid-body mass matrix about the MRP (the origin), surge..yaw."""
        m = self.mass_kg
        r = np.asarray(self.cog_m, dtype=float)
        S = skew(r)
        I_G = m * np.diag(np.asarray(self.radii_of_gyration_m, dtype=float) ** 2)
        M = np.zeros((6, 6))
        M[:3, :3] = m * np.eye(3)
        M[:3, 3:] = -m * S
        M[3:, :3] = m * S
        M[3:, 3:] = I_G - m * S @ S
        return M


def mass_properties(volume_m3: float, centre_of_buoyancy_m: tuple[float, float, float], keel_z_m: float,
                    kg_m: float, radii_of_gyration_m: tuple[float, float, float],
                    rho_kgpm3: float = RHO_SEAWATER_KGPM3) -> MassProperties:
    """A vessel floating at rest: m = rho V, CoG above the centre of buoyancy at ``kg_m`` above the keel."""
    require_positive('--rho', rho_kgpm3, 'a water density > 0 kg/m^3')
    if not math.isfinite(float(kg_m)) or kg_m < 0.0:
        raise ConfigError('--kg-m', kg_m, 'a centre of gravity >= 0 m above the keel')
    radii = tuple(float(v) for v in radii_of_gyration_m)
    if len(radii) != 3:
        raise ConfigError('--radii-of-gyration-m', radii_of_gyration_m, 'three radii kxx kyy kzz, m')
    for r in radii:
        require_positive('--radii-of-gyration-m', r, 'radii of gyration > 0 m')
    xb, yb, _zb = (float(v) for v in centre_of_buoyancy_m)
    return MassProperties(rho_kgpm3 * volume_m3, (xb, yb, keel_z_m + float(kg_m)), radii)  # type: ignore[arg-type]


def default_radii_of_gyration_m(length_m: float, beam_m: float) -> tuple[float, float, float]:
    """Customary first estimates for a monohull: kxx = 0.35 B, kyy = kzz = 0.25 L (e.g. DNV-RP-C205
    and ITTC seakeeping practice give 0.30-0.40 B and 0.22-0.28 L)."""
    return 0.35 * beam_m, 0.25 * length_m, 0.25 * length_m


# -- the equation of motion -----------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class HydroCoefficients:
    """A BEM result in this package's convention (exp(+i w t)), MRP at the origin, dofs surge..yaw.

    ``added_mass`` and ``damping`` (N, 6, 6) [influenced, radiating]; ``excitation`` (N, H, 6),
    force per metre of wave amplitude, phase relative to the elevation at the MRP;
    ``stiffness`` (6, 6) the hydrostatic (and gravity) stiffness.
    """

    omega_rps: np.ndarray
    headings_deg: np.ndarray
    added_mass: np.ndarray
    damping: np.ndarray
    excitation: np.ndarray
    stiffness: np.ndarray
    info: dict[str, object] = field(default_factory=dict)


def impedance(coeffs: HydroCoefficients, mass: np.ndarray, roll_damping_ratio: float = 0.0) -> np.ndarray:
    """Z(w) = -w^2 (M + A) + i w (B + B_v) + C, shape (N, 6, 6)."""
    if not (math.isfinite(roll_damping_ratio) and 0.0 <= roll_damping_ratio < 1.0):
        raise ConfigError('--roll-damping-ratio', roll_damping_ratio, 'a fraction of critical in [0, 1)')
    w = coeffs.omega_rps[:, None, None]
    Bv = np.zeros_like(coeffs.damping)
    c44 = float(coeffs.stiffness[3, 3])
    if roll_damping_ratio > 0.0 and c44 > 0.0:
        Bv[:, 3, 3] = 2.0 * roll_damping_ratio * np.sqrt(c44 * (mass[3, 3] + coeffs.added_mass[:, 3, 3]))
    Z: np.ndarray = -w ** 2 * (mass[None] + coeffs.added_mass) + 1j * w * (coeffs.damping + Bv) \
        + coeffs.stiffness[None]
    return Z


def rao_from_coefficients(coeffs: HydroCoefficients, mass: np.ndarray, roll_damping_ratio: float = 0.0,
                          source: str = '') -> RaoTable:
    """Solve Z(w) X = F(w, beta) for every frequency and heading: the RAO table (SI, 360 = 0 added)."""
    Z = impedance(coeffs, mass, roll_damping_ratio)
    F = np.transpose(coeffs.excitation, (0, 2, 1))          # (N, 6, H)
    X = np.linalg.solve(Z, F)                                # (N, 6, H)
    rao = np.transpose(X, (1, 0, 2))                         # (6, N, H)
    heads = np.asarray(coeffs.headings_deg, dtype=float)
    if heads[0] == 0.0 and heads[-1] < 360.0:
        heads = np.append(heads, 360.0)
        rao = np.concatenate([rao, rao[:, :, :1]], axis=2)
    return RaoTable(np.asarray(coeffs.omega_rps, dtype=float), heads, rao, source)


def natural_period_s(coeffs: HydroCoefficients, mass: np.ndarray, dof: str,
                     tol: float = 1e-12, max_iter: int = 200) -> float:
    """2 pi / w_n with w_n the fixed point of w = sqrt(C_kk / (M_kk + A_kk(w))), A_kk interpolated
    linearly in w on the computed frequencies (held at the ends).  NaN when C_kk <= 0."""
    k = DOFS.index(dof)
    c = float(coeffs.stiffness[k, k])
    if c <= 0.0:
        return math.nan
    a = coeffs.added_mass[:, k, k]
    w = math.sqrt(c / mass[k, k])
    for _ in range(max_iter):
        w_new = math.sqrt(c / (mass[k, k] + float(np.interp(w, coeffs.omega_rps, a))))
        if abs(w_new - w) <= tol * w:
            return 2.0 * math.pi / w_new
        w = w_new
    return 2.0 * math.pi / w


def peak_period_s(table: RaoTable, dof: str, heading_deg: float) -> float:
    """The period of the largest |RAO| of ``dof`` at a heading of the table (grid point, no interpolation)."""
    j = int(np.argmin(np.abs(table.headings_deg - heading_deg)))
    amp = np.abs(table.rao[DOFS.index(dof), :, j])
    return 2.0 * math.pi / float(table.frequencies_rps[int(np.argmax(amp))])


# -- the table writer -----------------------------------------------------------------------

def table_text(table: RaoTable, comments: list[str]) -> str:
    """The table in the CSV format of :mod:`multistring_sim.motion.rao` (``#`` comment lines first).

    Frequencies and headings as Python writes floats (they read back exactly); amplitudes to 10
    significant digits, phases to 1e-7 deg: the reader gets the complex RAO back to ~1e-9 relative."""
    lines = [f'# {c}' if c else '#' for c in comments]
    lines.append(','.join(COLUMNS))
    for i, w in enumerate(table.frequencies_rps):
        for j, h in enumerate(table.headings_deg):
            for k, dof in enumerate(DOFS):
                c = complex(table.rao[k, i, j])
                amp = abs(c) * (180.0 / math.pi if dof in _ANGULAR else 1.0)
                ph = math.degrees(math.atan2(c.imag, c.real)) if amp > 0.0 else 0.0
                lines.append(f'{float(w)!r},{float(h)!r},{dof},{amp:.10g},{ph:.7f}')
    return '\n'.join(lines) + '\n'
