"""Vessel response amplitude operators (RAOs): the table format, its loader and interpolation.

Table format (CSV, UTF-8; lines starting with ``#`` are comments; one header line, then one row
per frequency, heading and degree of freedom)::

    frequency_rad_s,heading_deg,dof,amplitude,phase_deg
    0.10,0,surge,0.9999,-90.0
    ...

* ``frequency_rad_s`` -- wave angular frequency, rad/s, > 0;
* ``heading_deg`` -- the direction the waves *travel to*, measured from the vessel's x axis
  (forward) towards its y axis (left, port): 0 following seas, 90 waves travelling to port
  (coming from starboard), 180 head seas.  To cover every heading, list 0 and 360 (the same
  heading, with the same values); otherwise a heading outside the table's range is refused;
* ``dof`` -- one of surge, sway, heave, roll, pitch, yaw, motions of the motion reference point
  (MRP) in REP-103 axes (x forward, y left, z up; roll, pitch, yaw right-handed about them,
  Z-Y-X Euler angles), as in :mod:`multistring_sim.motion.vessel`.  Tables in the naval
  convention (y to starboard, z down) convert by flipping the sign of sway, heave, pitch and yaw
  (a phase shift of 180 deg);
* ``amplitude`` -- response per metre of wave amplitude: m/m for surge, sway, heave; deg/m for
  roll, pitch, yaw; >= 0;
* ``phase_deg`` -- the response's phase lead over the wave elevation at the MRP: a wave
  eta = a cos(w t + eps) gives q = a * amplitude * cos(w t + eps + phase).

The grid must be complete: every (frequency, heading, dof) combination exactly once, with at
least two frequencies.  Between grid points the complex RAO (amplitude * exp(i phase)) is
interpolated bilinearly in frequency and heading; outside the frequency range there is no RAO
(callers must stay inside it, see :mod:`multistring_sim.motion.irregular`).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from .vessel import DOFS

COLUMNS = ('frequency_rad_s', 'heading_deg', 'dof', 'amplitude', 'phase_deg')
_ANGULAR = ('roll', 'pitch', 'yaw')
DATA_DIR = Path(__file__).resolve().parent.parent / 'data'
#: Tables shipped with the package, by name: ``davit_vessel`` the davit vessel's RAOs computed from its
#: hull by BEM (``data/davit_vessel_rao_capytaine.py``: 0.1-5 rad/s: JONSWAP seas of Tp >= 3.8 s at
#: gamma 3.3, >= 4.2 s at gamma 1),
#: ``davit_vessel_synthetic`` the synthetic table it replaced (``data/davit_vessel_rao.py``: a made-up
#: model of the same vessel, 0.1-6.5 rad/s), kept to compare.
SHIPPED_TABLES = {'davit_vessel': DATA_DIR / 'davit_vessel_rao_capytaine.csv',
                  'davit_vessel_synthetic': DATA_DIR / 'davit_vessel_rao.csv'}
_CACHE: dict[tuple[str, int, int], RaoTable] = {}


@dataclass(frozen=True, eq=False)
class RaoTable:
    """A complete RAO grid: ``rao[k, i, j]`` complex, SI (m/m, rad/m) for dof k, freq i, heading j."""

    frequencies_rps: np.ndarray
    headings_deg: np.ndarray
    rao: np.ndarray
    source: str = ''

    @property
    def omega_min_rps(self) -> float:
        return float(self.frequencies_rps[0])

    @property
    def omega_max_rps(self) -> float:
        return float(self.frequencies_rps[-1])

    @property
    def period_range_text(self) -> str:
        return f'[{2 * math.pi / self.omega_max_rps:.4g}, {2 * math.pi / self.omega_min_rps:.4g}] s'

    @property
    def covers_all_headings(self) -> bool:
        return bool(self.headings_deg[0] <= 0.0 and self.headings_deg[-1] >= 360.0)

    def check_heading(self, heading_deg: float, key: str) -> float:
        """The heading normalised into the table's range, or ConfigError naming ``key``."""
        h = heading_deg % 360.0
        lo, hi = float(self.headings_deg[0]), float(self.headings_deg[-1])
        if self.covers_all_headings or lo <= h <= hi:
            return h
        if lo <= heading_deg <= hi:
            return heading_deg
        raise ConfigError(key, heading_deg,
                          f'a wave heading inside the RAO table {self.source} range [{lo:g}, {hi:g}] deg')

    def interpolate(self, omega_rps: np.ndarray, heading_deg: np.ndarray) -> np.ndarray:
        """Complex RAOs (6, N) at N (frequency, heading) pairs, bilinear; SI units."""
        w = np.asarray(omega_rps, dtype=float).reshape(-1)
        h = np.asarray(heading_deg, dtype=float).reshape(-1)
        if self.covers_all_headings:
            h = h % 360.0
        f, hd = self.frequencies_rps, self.headings_deg
        if np.any(w < f[0]) or np.any(w > f[-1]):
            raise ValueError('frequency outside the RAO table')  # callers check first
        if np.any(h < hd[0]) or np.any(h > hd[-1]):
            raise ValueError('heading outside the RAO table')
        i = np.clip(np.searchsorted(f, w, side='right') - 1, 0, f.size - 2)
        tw = (w - f[i]) / (f[i + 1] - f[i])
        if hd.size == 1:
            j = np.zeros(h.size, dtype=int)
            th = np.zeros(h.size)
            j1 = j
        else:
            j = np.clip(np.searchsorted(hd, h, side='right') - 1, 0, hd.size - 2)
            th = (h - hd[j]) / (hd[j + 1] - hd[j])
            j1 = j + 1
        r = self.rao
        out: np.ndarray = ((1 - tw) * (1 - th) * r[:, i, j] + tw * (1 - th) * r[:, i + 1, j]
                           + (1 - tw) * th * r[:, i, j1] + tw * th * r[:, i + 1, j1])
        return out

    # -- loading ----------------------------------------------------------------------------
    @classmethod
    def load(cls, name_or_path: str, key: str = 'support.rao_table') -> RaoTable:
        """A shipped table by name (``davit_vessel``, ``davit_vessel_synthetic``) or a CSV file by path.

        Parsed tables are cached by (path, size, modification time), so a sweep building many
        sea states reads each table once per process.
        """
        path = Path(SHIPPED_TABLES.get(name_or_path, Path(name_or_path)))
        try:
            st = path.stat()
            stamp = (str(path.resolve()), st.st_size, st.st_mtime_ns)
            cached = _CACHE.get(stamp)
            if cached is not None:
                return cached
            text = path.read_text(encoding='utf-8')
        except OSError as exc:
            raise ConfigError(key, name_or_path,
                              f'a shipped table ({", ".join(SHIPPED_TABLES)}) or a readable CSV file '
                              f'({exc.strerror})') from None
        table = cls.parse(text, source=str(name_or_path), key=key)
        if len(_CACHE) > 32:
            _CACHE.clear()
        _CACHE[stamp] = table
        return table

    @classmethod
    def parse(cls, text: str, source: str = '<text>', key: str = 'support.rao_table') -> RaoTable:
        lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith('#')]
        if not lines:
            raise ConfigError(key, source, f'a CSV table with header {",".join(COLUMNS)}')
        rows = list(csv.reader(lines))
        header = tuple(c.strip() for c in rows[0])
        if header != COLUMNS:
            raise ConfigError(key, f'{source}: header {",".join(header)}',
                              f'the header {",".join(COLUMNS)}')
        entries: dict[tuple[float, float, str], complex] = {}
        for n, row in enumerate(rows[1:], start=2):
            where = f'{source}: data row {n - 1}'
            if len(row) != 5:
                raise ConfigError(key, f'{where}: {",".join(row)}', '5 comma-separated fields')
            try:
                freq, head, amp, ph = (float(row[0]), float(row[1]), float(row[3]), float(row[4]))
            except ValueError:
                raise ConfigError(key, f'{where}: {",".join(row)}',
                                  'numbers in every field but dof') from None
            dof = row[2].strip()
            if not all(math.isfinite(v) for v in (freq, head, amp, ph)):
                raise ConfigError(key, f'{where}: {",".join(row)}', 'finite numbers')
            if dof not in DOFS:
                raise ConfigError(key, f'{where}: dof {dof!r}', f'a dof among {", ".join(DOFS)}')
            if freq <= 0.0:
                raise ConfigError(key, f'{where}: frequency_rad_s {freq:g}', 'a frequency > 0 rad/s')
            if not 0.0 <= head <= 360.0:
                raise ConfigError(key, f'{where}: heading_deg {head:g}', 'a heading in [0, 360] deg')
            if amp < 0.0:
                raise ConfigError(key, f'{where}: amplitude {amp:g}', 'an amplitude >= 0')
            k = (freq, head, dof)
            if k in entries:
                raise ConfigError(key, f'{where}: ({freq:g} rad/s, {head:g} deg, {dof}) repeated',
                                  'each (frequency, heading, dof) once')
            scale = math.radians(1.0) if dof in _ANGULAR else 1.0
            entries[k] = amp * scale * complex(math.cos(math.radians(ph)), math.sin(math.radians(ph)))
        freqs = np.array(sorted({k[0] for k in entries}))
        heads = np.array(sorted({k[1] for k in entries}))
        if freqs.size < 2:
            raise ConfigError(key, f'{source}: {freqs.size} frequency', 'at least 2 frequencies')
        rao = np.zeros((6, freqs.size, heads.size), dtype=complex)
        for kd, dof in enumerate(DOFS):
            for i, f in enumerate(freqs):
                for j, h in enumerate(heads):
                    v = entries.get((float(f), float(h), dof))
                    if v is None:
                        raise ConfigError(key, f'{source}: no row for frequency {f:g} rad/s, '
                                          f'heading {h:g} deg, dof {dof}',
                                          'a complete grid: every frequency x heading x dof')
                    rao[kd, i, j] = v
        return cls(freqs, heads, rao, source)
