"""The layer table of docs/DESIGN.md, enforced on the source: every import of every module under
multistring_sim/ (absolute or relative, at module level or inside a function or TYPE_CHECKING
block), read from the AST, must go down the table -- never up, never sideways into another layer
that is not listed, and never to a third-party package the layer may not use.

    layer        may import (besides the standard library, errors.py and data/)
    physics      numpy, scipy, numba
    motion       physics; numpy, scipy
    logs         formats only: mcap, rosbags, yaml (metadata.yaml), zstandard/lz4 (chunks), numpy
    analysis     physics, motion; numpy, scipy, matplotlib
    app          physics, motion, logs, analysis (schema, conditioner, monitor, offline orchestration)
    ros          all of the above, rclpy, cyclonedds (nodes and transports); ros/messages.py, the one
                 message builder, imports no transport
    testing.py   as ros (the DDS test harness)
    cli          all of the above except the transports (ros/transport_*, ros/runtime) and rclpy/cyclonedds
    config.py    a compatibility module re-exporting app's scenario names for users; no module of
                 the package imports it

Moves in progress are listed in KNOWN_VIOLATIONS, each with the reason; the test fails on any
other violation and warns about entries that no longer occur (remove them).
"""

from __future__ import annotations

import ast
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = 'multistring_sim'
PKG_DIR = ROOT / PACKAGE

ANY = None  #: any third-party package

#: internal layers each layer may import (errors and data are importable from everywhere)
INTERNAL: dict[str, set[str]] = {
    'physics': {'physics'},
    'motion': {'physics', 'motion'},
    'logs': {'logs'},
    'analysis': {'physics', 'motion', 'analysis'},
    'app': {'physics', 'motion', 'logs', 'analysis', 'app'},
    'config': {'app'},
    'ros': {'physics', 'motion', 'logs', 'analysis', 'app', 'ros', 'testing'},
    'testing': {'physics', 'motion', 'logs', 'analysis', 'app', 'ros'},
    'cli': {'physics', 'motion', 'logs', 'analysis', 'app', 'ros', 'testing', 'cli'},
    'errors': set(),
    'data': set(),
    'root': set(),
}
LEAVES = {'errors', 'data'}

#: third-party top-level packages each layer may import (ANY: any but what FORBIDDEN says)
THIRD_PARTY: dict[str, set[str] | None] = {
    'physics': {'numpy', 'scipy', 'numba'},
    'motion': {'numpy', 'scipy'},
    'logs': {'mcap', 'mcap_ros2', 'rosbags', 'yaml', 'zstandard', 'lz4', 'numpy'},
    'analysis': {'numpy', 'scipy', 'matplotlib'},
    'app': {'numpy', 'scipy', 'matplotlib', 'yaml', 'pyarrow', 'pandas', 'dask', 'distributed', 'tqdm'},
    'config': set(),
    'ros': ANY,
    'testing': ANY,
    'cli': ANY,
    'errors': set(),
    'data': {'numpy'},
    'root': set(),
}

#: the middleware: only ros/ (and the DDS harness testing.py) may import these
MIDDLEWARE = {'rclpy', 'cyclonedds', 'rcl_interfaces', 'rosidl_runtime_py', 'rosidl_parser', 'rmw',
              'builtin_interfaces', 'std_msgs', 'geometry_msgs', 'sensor_msgs', 'diagnostic_msgs',
              'visualization_msgs', 'rosgraph_msgs', 'launch', 'launch_ros', 'ament_index_python'}
#: ros modules that load a transport when imported
TRANSPORT_MODULES = ('multistring_sim.ros.transport_', 'multistring_sim.ros.runtime')
#: modules that must stay free of the transports although their layer may use them
NO_TRANSPORT = {'multistring_sim.ros.messages'}
SHIM = 'multistring_sim.config'

def _moving(module: str, targets: list[str], why: str) -> dict[tuple[str, str], str]:
    return {(f'{PACKAGE}.{module}', f'{PACKAGE}.{t}' if t != 'yaml' else t): why for t in targets}


#: (importing module, imported module) -> why it is still there.  Shrink as the moves land (issue 10.5).
KNOWN_VIOLATIONS: dict[tuple[str, str], str] = {
}


@dataclass(frozen=True)
class Import:
    module: str      #: the importing module
    target: str      #: the imported module (resolved; absolute)
    line: int
    path: Path


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix('').parts)
    if parts[-1] == '__init__':
        parts = parts[:-1]
    return '.'.join(parts)


def layer_of(module: str) -> str:
    parts = module.split('.')
    if len(parts) == 1:
        return 'root'
    return parts[1]  # physics, motion, ..., or a top-level module: errors, config, testing


def imports_of(path: Path) -> list[Import]:
    module = module_name(path)
    package = module if path.name == '__init__.py' else module.rsplit('.', 1)[0]
    tree = ast.parse(path.read_text(encoding='utf-8'), filename=str(path))
    out: list[Import] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [Import(module, alias.name, node.lineno, path) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split('.')
                if node.level - 1 >= len(base):
                    raise AssertionError(f'{path}:{node.lineno}: relative import beyond the package')
                base = base[:len(base) - (node.level - 1)]
                prefix = '.'.join(base)
                if node.module is None:  # from . import x: x is a module (or a name of the package)
                    for alias in node.names:
                        sub = f'{prefix}.{alias.name}'
                        is_module = _module_path(sub) is not None
                        out.append(Import(module, sub if is_module else prefix, node.lineno, path))
                    continue
                target = f'{prefix}.{node.module}'
            else:
                target = node.module or ''
            out.append(Import(module, target, node.lineno, path))
    return out


def _module_path(module: str) -> Path | None:
    rel = Path(*module.split('.'))
    for cand in (ROOT / rel.with_suffix('.py'), ROOT / rel / '__init__.py'):
        if cand.exists():
            return cand
    return None


def violation(imp: Import) -> str | None:
    """Why ``imp`` breaks the layer table, or None."""
    src = layer_of(imp.module)
    top = imp.target.split('.')[0]
    if top == PACKAGE:
        dst = layer_of(imp.target)
        if imp.target == SHIM and imp.module != SHIM:
            return 'imports the compatibility module config.py: import multistring_sim.app.* instead'
        if dst in LEAVES or dst == src or dst in INTERNAL[src]:
            if src == 'cli' and imp.target.startswith(TRANSPORT_MODULES):
                return 'cli imports a transport module (the offline command line runs without middleware)'
            if imp.module in NO_TRANSPORT and imp.target.startswith(TRANSPORT_MODULES):
                return f'{imp.module} imports a transport module (it must work with any message factory)'
            return None
        return f'layer {src} may not import layer {dst} (allowed: {", ".join(sorted(INTERNAL[src])) or "none"})'
    if top in sys.stdlib_module_names:
        return None
    if top in MIDDLEWARE:
        if src in ('ros', 'testing') and imp.module not in NO_TRANSPORT:
            return None
        return f'layer {src} imports the middleware package {top} (only ros/ may)'
    allowed = THIRD_PARTY[src]
    if allowed is ANY or top in allowed:
        return None
    return f'layer {src} imports the third-party package {top} (allowed: {", ".join(sorted(allowed))})'


def all_imports() -> list[Import]:
    return [imp for path in sorted(PKG_DIR.rglob('*.py')) for imp in imports_of(path)]


def test_every_module_of_the_package_is_in_a_layer_of_the_table():
    modules = {module_name(p) for p in PKG_DIR.rglob('*.py')}
    assert modules, 'no module found under multistring_sim/'
    unknown = sorted(m for m in modules if layer_of(m) not in INTERNAL)
    assert not unknown, f'modules outside the layer table (add their layer to INTERNAL): {unknown}'


def test_no_import_breaks_the_layer_table():
    found: dict[tuple[str, str], list[str]] = {}
    for imp in all_imports():
        why = violation(imp)
        if why is not None:
            found.setdefault((imp.module, imp.target), []).append(
                f'{imp.path.relative_to(ROOT)}:{imp.line}: {imp.module} imports {imp.target}: {why}')
    new = [line for key, lines in sorted(found.items()) if key not in KNOWN_VIOLATIONS for line in lines]
    stale = sorted(key for key in KNOWN_VIOLATIONS if key not in found)
    for module, target in stale:
        warnings.warn(f'KNOWN_VIOLATIONS entry no longer occurs, remove it: {module} -> {target}', stacklevel=1)
    assert not new, 'imports that break the layer table (docs/DESIGN.md, "Layers"):\n' + '\n'.join(new)


# the checker itself, on made-up imports

def _imp(module: str, target: str) -> Import:
    return Import(module, target, 1, ROOT / 'x.py')


@pytest.mark.parametrize(('module', 'target'), [
    ('multistring_sim.physics.simulation', 'multistring_sim.motion.profiles'),
    ('multistring_sim.physics.simulation', 'yaml'),
    ('multistring_sim.logs.sim_bag', 'multistring_sim.physics.statics'),
    ('multistring_sim.analysis.sweep', 'multistring_sim.app.scenario'),
    ('multistring_sim.app.monitor', 'multistring_sim.ros.messages'),
    ('multistring_sim.app.monitor', 'rclpy'),
    ('multistring_sim.cli.demo_cmd', 'cyclonedds'),
    ('multistring_sim.cli.demo_cmd', 'multistring_sim.ros.transport_dds'),
    ('multistring_sim.cli.demo_cmd', 'multistring_sim.ros.runtime'),
    ('multistring_sim.ros.messages', 'multistring_sim.ros.transport_rclpy'),
    ('multistring_sim.ros.messages', 'rclpy'),
    ('multistring_sim.ros.simulator_node', 'multistring_sim.cli.main'),
    ('multistring_sim.app.scenario', 'multistring_sim.config'),
    ('multistring_sim.errors', 'multistring_sim.physics'),
])
def test_checker_refuses(module, target):
    assert violation(_imp(module, target)) is not None


@pytest.mark.parametrize(('module', 'target'), [
    ('multistring_sim.physics.simulation', 'numpy'),
    ('multistring_sim.physics.simulation', 'multistring_sim.errors'),
    ('multistring_sim.motion.profiles', 'multistring_sim.physics.kinematics'),
    ('multistring_sim.logs.bag_reader', 'mcap'),
    ('multistring_sim.app.sweep', 'multistring_sim.motion.profiles'),
    ('multistring_sim.ros.transport_rclpy', 'rclpy'),
    ('multistring_sim.ros.messages', 'multistring_sim.app.monitor'),
    ('multistring_sim.cli.simulate_cmd', 'multistring_sim.ros.messages'),
    ('multistring_sim.config', 'multistring_sim.app.scenario'),
])
def test_checker_allows(module, target):
    assert violation(_imp(module, target)) is None


def test_relative_imports_inside_functions_are_resolved(tmp_path):
    src = PKG_DIR / 'cli' / 'demo_cmd.py'
    targets = {imp.target for imp in imports_of(src)}
    assert 'multistring_sim.cli.simulate_cmd' in targets  # from .simulate_cmd import run
    assert 'multistring_sim.errors' in targets            # from ..errors import ConfigError
    assert 'multistring_sim.testing' in targets           # inside live_demo


def test_the_command_line_loads_no_middleware():
    """Transitively too: building every subcommand's parser imports no transport, rclpy or cyclonedds."""
    import subprocess
    code = ('import sys, multistring_sim.cli.main as m; m.build_parser(); '
            'bad = sorted(k for k in sys.modules if k.split(".")[0] in ("rclpy", "cyclonedds") '
            'or k.startswith("multistring_sim.ros.transport_") or k == "multistring_sim.ros.runtime"); '
            'print(bad); sys.exit(1 if bad else 0)')
    out = subprocess.run([sys.executable, '-c', code], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
