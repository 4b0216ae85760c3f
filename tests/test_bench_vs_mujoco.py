"""Smoke test of bench/bench_vs_mujoco.py (--quick): it runs, builds the same cases in MuJoCo, and its
figures mean what they say.  Speeds are printed by the bench, never asserted here."""

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

mujoco = pytest.importorskip('mujoco', reason='MuJoCo is not installed (the bench extra: pip install .[bench])')

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope='module')
def rows():
    out = subprocess.run([sys.executable, str(ROOT / 'bench' / 'bench_vs_mujoco.py'), '--quick', '--json'],
                         cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def test_every_case_and_drive_is_measured_with_this_mujoco(rows):
    assert [(r['case'], r['drive']) for r in rows] == [
        ('free V', 'fixed'), ('driven V', 'mocap'), ('driven V', 'slider'),
        ('rigid four-string ramp', 'mocap'), ('rigid four-string ramp', 'slider')]
    for r in rows:
        assert r['mujoco_version'] == mujoco.__version__
        assert r['duration_s'] == 2.0
        for key in ('core_sim_s_per_cpu_s', 'mujoco_sim_s_per_cpu_s', 'mujoco_1e-4_sim_s_per_cpu_s'):
            assert math.isfinite(r[key]) and r[key] > 0.0, key
        assert r['events_compared'] >= 3


def test_core_events_are_exact(rows):
    # against the closed forms (free V, ramp) or the core at rtol 2.5e-14 (driven V, no closed form)
    for r in rows:
        assert r['core_event_error_s'] <= 1e-9, r


def test_mujoco_strings_hold_and_its_events_converge_with_the_step(rows):
    # With a fixed or slider-driven support the tendons stretch < 1 mm, MuJoCo finds every compared
    # event within a few steps of dt 1e-3, and dt 1e-4 (limit time constant 2 dt) is closer still.
    for r in rows:
        if r['drive'] == 'mocap':
            continue  # a mocap support's velocity is invisible to the limit solver: printed, not held
        assert r['mujoco_max_stretch_m'] <= 1e-3, r
        assert r['mujoco_1e-4_max_stretch_m'] <= r['mujoco_max_stretch_m'], r
        assert r['mujoco_event_error_s'] <= 5e-3, r
        assert r['mujoco_1e-4_event_error_s'] <= r['mujoco_event_error_s'] / 3.0, r


def test_table_is_printed_with_the_settings():
    out = subprocess.run([sys.executable, str(ROOT / 'bench' / 'bench_vs_mujoco.py'), '--duration', '0.5',
                          '--repeat', '1'], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[0].startswith(f'MuJoCo {mujoco.__version__};')
    assert 'solreflimit "2 dt 1"' in out.stdout and 'slider' in out.stdout
    head = lines.index(next(line for line in lines if line.startswith('case | drive | core sim-s/CPU-s')))
    table = lines[head + 1:head + 6]
    assert [line.split(' | ')[:2] for line in table] == [
        ['free V', 'fixed'], ['driven V', 'mocap'], ['driven V', 'slider'],
        ['rigid four-string ramp', 'mocap'], ['rigid four-string ramp', 'slider']]


def test_bad_duration_is_one_clear_error():
    out = subprocess.run([sys.executable, str(ROOT / 'bench' / 'bench_vs_mujoco.py'), '--duration', '-1'],
                         cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert out.returncode == 2
    assert '--duration -1.0: expected a number of seconds in (0, 3600]' in out.stderr
    assert 'Traceback' not in out.stderr
