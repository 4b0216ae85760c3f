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


def test_hypothesis_examples_do_not_depend_on_the_modules_loaded_so_far():
    """tests/__init__.py: derandomized, no example database, no constants mined from loaded modules."""
    pytest.importorskip('hypothesis', reason='hypothesis is not installed (pip install .[test])')
    from hypothesis import settings
    from hypothesis.internal.conjecture import providers

    import multistring_sim.physics.simulation  # noqa: F401 - a local module full of float constants

    assert settings.get_current_profile_name() in ('multistring_sim', 'explore')
    if settings.get_current_profile_name() == 'multistring_sim':
        assert settings.default.derandomize is True
    assert settings.default.database is None
    constants = providers._get_local_constants()
    assert not any(constants.set_for_type(kind) for kind in ('integer', 'float', 'string', 'bytes'))
