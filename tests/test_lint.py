"""Linters as tests (ament's test_flake8 / rosbags' mypy habit): ruff everywhere, mypy --strict on the package."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _ruff() -> list[str]:
    """ruff of this interpreter's environment (``python -m ruff``: found whether or not the venv's bin/ is on
    PATH, as under scripts/test), else one on PATH; empty when neither is installed."""
    probe = subprocess.run([sys.executable, '-m', 'ruff', '--version'], capture_output=True, text=True)
    if probe.returncode == 0:
        return [sys.executable, '-m', 'ruff']
    found = shutil.which('ruff')
    return [found] if found else []


RUFF = _ruff()


@pytest.mark.skipif(not RUFF, reason='ruff is not installed (pip install .[test])')
def test_ruff_reports_nothing():
    out = subprocess.run([*RUFF, 'check', '--output-format', 'concise', 'multistring_sim', 'tests', 'bench', 'launch'],
                         cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


#: files whose strict type errors are known and being fixed by their owners: path -> why.  Shrink it.
MYPY_PENDING: dict[str, str] = {}


def test_mypy_strict_on_the_package_reports_nothing():
    """mypy --strict (pyproject.toml) on every module of multistring_sim/, except MYPY_PENDING's files."""
    pytest.importorskip('mypy', reason='mypy is not installed (pip install .[test])')
    numpy = pytest.importorskip('numpy')
    if int(numpy.__version__.split('.')[0]) < 2:
        pytest.skip('the types are checked against numpy >= 2 (numpy 1.26 stubs give ndarray no default '
                    'type parameters); the environment with numpy 2 runs this test')
    out = subprocess.run([sys.executable, '-m', 'mypy', 'multistring_sim'], cwd=ROOT, capture_output=True, text=True)
    errors = [line for line in out.stdout.splitlines() if ': error:' in line]
    new = [line for line in errors if line.split(':', 1)[0] not in MYPY_PENDING]
    assert out.returncode == 0 or (errors and not new), out.stdout + out.stderr
    assert not new, '\n'.join(new)


def test_jazzy_pins_passes_over_a_python312_that_does_not_run(tmp_path):
    """scripts/test_jazzy_pins takes a python3.12 only if it runs and is 3.12: CI's PATH holds pyenv's shim
    python3.12, which exits 127 where pyenv's selected version is another one (the stop-26 CI failure).
    It then takes pyenv's versions/3.12*, or skips (exit 0) saying so; _venv.sh names an interpreter that
    does not run instead of printing an empty version."""
    bash = shutil.which('bash')
    if bash is None:
        pytest.skip('no bash')
    shims = tmp_path / 'shims'
    shims.mkdir()
    shim = shims / 'python3.12'
    shim.write_text('#!/bin/sh\necho "pyenv: python3.12: command not found" >&2\nexit 127\n')
    shim.chmod(0o755)
    pyenv = tmp_path / 'pyenv'
    env = {'PATH': f'{shims}:/usr/bin:/bin', 'HOME': str(tmp_path), 'PYENV_ROOT': str(pyenv)}

    def which() -> subprocess.CompletedProcess[str]:
        return subprocess.run([bash, 'scripts/test_jazzy_pins', '--which'], cwd=ROOT, env=env,
                              capture_output=True, text=True)

    out = which()
    assert out.returncode == 0 and 'no Python 3.12 that runs here' in out.stdout and 'skipped' in out.stdout
    real = pyenv / 'versions' / '3.12.9' / 'bin' / 'python3.12'
    real.parent.mkdir(parents=True)
    # (a stand-in 3.12: the probe asks only whether it is 3.12, and it says yes)
    real.write_text('#!/bin/sh\nexit 0\n')
    real.chmod(0o755)
    out = which()
    assert out.returncode == 0 and out.stdout.strip() == str(real), out.stdout + out.stderr

    env['MULTISTRING_SIM_PYTHON'] = str(shim)
    out = subprocess.run([bash, '-c', f'. scripts/_venv.sh && _msim_make_venv {tmp_path / "venv"}'], cwd=ROOT,
                         env=env, capture_output=True, text=True)
    assert out.returncode == 1
    assert f'{shim} does not run (it said: pyenv: python3.12: command not found)' in out.stderr, out.stderr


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


def test_scripts_parse_and_skip_pip_while_the_install_stamp_is_fresh(tmp_path):
    """scripts/_venv.sh (used by scripts/demo and scripts/test): pip runs on the first call, not again while
    the stamp is newer than setup.py and pyproject.toml, and again once it is older (no network: a fake venv)."""
    bash = shutil.which('bash')
    if bash is None:
        pytest.skip('no bash')
    for script in ('scripts/_venv.sh', 'scripts/demo', 'scripts/test', 'scripts/test_rounding',
                   'scripts/test_jazzy_pins'):
        out = subprocess.run([bash, '-n', script], cwd=ROOT, capture_output=True, text=True)
        assert out.returncode == 0, script + ': ' + out.stderr
    venv = tmp_path / 'venv'
    (venv / 'bin').mkdir(parents=True)
    log = tmp_path / 'calls.log'
    fake = venv / 'bin' / 'python'
    # (asked for numpy's major version it answers $FAKE_NUMPY_MAJOR; any other call is logged)
    fake.write_text(f'#!/bin/sh\nif [ "$1" = -c ]; then echo "$FAKE_NUMPY_MAJOR"; exit 0; fi\necho "$@" >> {log}\n')
    fake.chmod(0o755)
    env = {'PATH': '/usr/bin:/bin', 'HOME': str(tmp_path), 'MULTISTRING_SIM_VENV': str(venv), 'FAKE_NUMPY_MAJOR': '2'}

    def ensure() -> str:
        out = subprocess.run([bash, '-c', '. scripts/_venv.sh && ensure_env dds && echo "PY=$PY"'], cwd=ROOT,
                             env=env, capture_output=True, text=True)
        assert out.returncode == 0, out.stdout + out.stderr
        assert f'PY={fake}' in out.stdout
        return log.read_text() if log.exists() else ''

    first = ensure()
    assert first.count('-m pip install') == 1 and f'-e {ROOT}[dds]' in first
    assert ensure() == first  # stamp fresh: no pip
    (stamp,) = venv.glob('.multistring_sim-installed-*-dds')
    os.utime(stamp, (0, 0))  # older than setup.py
    assert ensure().count('-m pip install') == 2
    assert 'constraints-numpy1' not in log.read_text()
    # beside a numpy 1.x (ROS 2 Jazzy's 1.26) pip is told pyarrow < 26 (pyarrow 26 imports only with numpy 2)
    env['FAKE_NUMPY_MAJOR'] = '1'
    os.utime(stamp, (0, 0))
    assert ensure().splitlines()[-1].count(f'-c {venv}/constraints-numpy1.txt') == 1
    assert (venv / 'constraints-numpy1.txt').read_text() == 'pyarrow<26\n'
