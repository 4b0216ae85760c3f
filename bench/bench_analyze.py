"""Cost of ``simulate --out`` and of ``analyze`` per recorded hour.

Usage: python bench/bench_analyze.py [--minutes 5] [--rate 100] [--config config/thesis_two_string_free.yaml]

Writes an offline bag of the scenario for --minutes of simulated time at --rate Hz (every topic of
the live node), then times ``analyze`` on it (read + decode + figures, and with the plots and the
HTML report), and prints seconds per simulated minute and the extrapolation to one recorded hour.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from multistring_sim.cli.analyze_cmd import analyze_bag  # noqa: E402
from multistring_sim.config import load_scenario  # noqa: E402
from multistring_sim.ros.offline_bag import write_simulation_bag  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--minutes', type=float, default=5.0)
    ap.add_argument('--rate', type=float, default=100.0)
    ap.add_argument('--config', default='config/thesis_two_string_free.yaml')
    a = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix='bench_analyze_'))
    try:
        cfg = load_scenario(a.config)
        duration = a.minutes * 60.0
        t0 = time.perf_counter()
        counts = write_simulation_bag(cfg, duration, tmp / 'bag', publish_rate_hz=a.rate)
        t_write = time.perf_counter() - t0
        n = sum(counts.values())
        size = sum(f.stat().st_size for f in (tmp / 'bag').iterdir())
        t0 = time.perf_counter()
        analyze_bag(tmp / 'bag', None)
        t_fig = time.perf_counter() - t0
        t0 = time.perf_counter()
        analyze_bag(tmp / 'bag', tmp / 'report')
        t_all = time.perf_counter() - t0
        per_h = 60.0 / a.minutes
        print(f'{a.config}: {duration:g} s at {a.rate:g} Hz: {n} messages, {size / 1e6:.1f} MB')
        print(f'simulate --out: {t_write:.2f} s ({n / t_write:.0f} msg/s) -> {t_write * per_h / 60:.1f} min per hour')
        print(f'analyze, figures only: {t_fig:.2f} s ({n / t_fig:.0f} msg/s) -> {t_fig * per_h / 60:.1f} min per hour')
        print(f'analyze, with plots and HTML: {t_all:.2f} s -> {t_all * per_h / 60:.1f} min per hour '
              '(plots do not scale linearly)')
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
