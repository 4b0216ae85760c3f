"""Linters as tests (ament's test_flake8 / rosbags' mypy habit): ruff everywhere, mypy on the core."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.skipif(shutil.which('ruff') is None, reason='ruff is not installed (pip install .[test])')
def test_ruff_reports_nothing():
    out = subprocess.run(['ruff', 'check', '--output-format', 'concise', 'multistring_sim', 'tests', 'bench', 'launch'],
                         cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


def test_mypy_on_the_physics_core_reports_nothing():
    pytest.importorskip('mypy', reason='mypy is not installed (pip install .[test])')
    out = subprocess.run([sys.executable, '-m', 'mypy', 'multistring_sim/physics'], cwd=ROOT,
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
