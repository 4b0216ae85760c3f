"""Scenario configuration: bad input gives one ConfigError (key, value, what is allowed); the CLI's
``simulate`` reports it without a traceback and prints its JSON summary; the layers import no
middleware."""

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from multistring_sim.config import scenario_from_mapping
from multistring_sim.errors import ConfigError

ROOT = Path(__file__).resolve().parent.parent
NAN, INF = float('nan'), float('inf')
EVENT_KINDS = {'impact', 'slack', 'taut', 'free_flight', 'rest'}


def base():
    return {'geometry': {'preset': 'two_string', 'alpha_deg': 10.0, 'drop_m': 1.0}, 'mass_kg': 1.0,
            'strings': {'model': 'rigid', 'restitution': 0.0},
            'initial': {'swing_angle_deg': 18.0, 'swing_rate_deg_s': 0.0},
            'support': {'profile': 'fixed'}, 'gravity_mps2': 9.81}


def two_custom(a1, l1, a2, l2):
    return {'preset': 'custom', 'strings': [{'name': 'a', 'anchor_m': a1, 'rest_length_m': l1},
                                            {'name': 'b', 'anchor_m': a2, 'rest_length_m': l2}]}


def with_(path, value, raw=None):
    """base() with the dotted ``path`` set to ``value`` (a copy)."""
    raw = base() if raw is None else raw
    node = raw
    parts = path.split('.')
    for p in parts[:-1]:
        node = node.setdefault(p, {})
    node[parts[-1]] = value
    return raw


def same_value(a, b):
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


BAD = [
    # non-positive mass or length
    ('mass_kg', 0.0, with_('mass_kg', 0.0)),
    ('mass_kg', -2.0, with_('mass_kg', -2.0)),
    ('geometry.drop_m', 0.0, with_('geometry.drop_m', 0.0)),
    ('geometry.height_m', -1.0, with_('geometry', {'preset': 'four_string', 'height_m': -1.0},
                                      {**base(), 'initial': {}})),
    ('geometry.strings[0].rest_length_m', 0.0,
     with_('geometry', {'preset': 'custom', 'strings': [{'name': 's1', 'anchor_m': [0, 0, 0], 'rest_length_m': 0.0}]},
           {**base(), 'initial': {}})),
    ('strings.axial_stiffness_n', -5.0, with_('strings', {'model': 'elastic', 'axial_stiffness_n': -5.0})),
    ('gravity_mps2', 0.0, with_('gravity_mps2', 0.0)),
    # alpha outside (0, 89]
    ('geometry.alpha_deg', 0.0, with_('geometry.alpha_deg', 0.0)),
    ('geometry.alpha_deg', 90.0, with_('geometry.alpha_deg', 90.0)),
    ('geometry.alpha_deg', -10.0, with_('geometry.alpha_deg', -10.0)),
    ('geometry.alpha_deg', 120.0, with_('geometry.alpha_deg', 120.0)),
    # NaN or inf anywhere
    ('mass_kg', NAN, with_('mass_kg', NAN)),
    ('mass_kg', INF, with_('mass_kg', INF)),
    ('geometry.alpha_deg', NAN, with_('geometry.alpha_deg', NAN)),
    ('geometry.drop_m', INF, with_('geometry.drop_m', INF)),
    ('gravity_mps2', NAN, with_('gravity_mps2', NAN)),
    ('strings.restitution', NAN, with_('strings.restitution', NAN)),
    ('strings.damping_ratio', INF, with_('strings', {'model': 'elastic', 'axial_stiffness_n': 1e5,
                                                     'damping_ratio': INF})),
    ('initial.swing_angle_deg', INF, with_('initial.swing_angle_deg', INF)),
    ('initial.swing_rate_deg_s', NAN, with_('initial.swing_rate_deg_s', NAN)),
    ('initial.velocity_mps[2]', NAN, with_('initial', {'position_m': [0.0, 0.0, -1.0],
                                                       'velocity_mps': [0.0, 0.0, NAN]})),
    ('geometry.strings[0].anchor_m[1]', INF,
     with_('geometry', {'preset': 'custom', 'strings': [{'name': 's1', 'anchor_m': [0, INF, 0], 'rest_length_m': 1.0}]},
           {**base(), 'initial': {}})),
    ('support.accel_mps2', [0.0, NAN, 0.0], with_('support', {'profile': 'constant', 'accel_mps2': [0.0, NAN, 0.0]})),
    ('integrator.rtol', NAN, with_('integrator', {'rtol': NAN})),
    # unknown keys
    ('colour', 'red', with_('colour', 'red')),
    ('geometry.alpha', 10.0, with_('geometry.alpha', 10.0)),
    ('strings.restitutio', 0.5, with_('strings.restitutio', 0.5)),
    ('strings.axial_stiffness_n', 1e5, with_('strings.axial_stiffness_n', 1e5)),  # not a rigid string's key
    ('initial.angle_deg', 5.0, with_('initial.angle_deg', 5.0)),
    ('support.amplitude', 1.0, with_('support', {'profile': 'fixed', 'amplitude': 1.0})),
    ('integrator.order', 8, with_('integrator', {'order': 8})),
    # wrong types
    ('mass_kg', 'heavy', with_('mass_kg', 'heavy')),
    ('mass_kg', True, with_('mass_kg', True)),
    ('geometry.alpha_deg', [10.0], with_('geometry.alpha_deg', [10.0])),
    ('geometry', 'two_string', with_('geometry', 'two_string')),
    ('geometry.preset', 'three_string', with_('geometry.preset', 'three_string')),
    ('strings.model', 'rubber', with_('strings.model', 'rubber')),
    ('strings.lossless_switch', 'yes', with_('strings.lossless_switch', 'yes')),
    ('strings.restitution', 1.5, with_('strings.restitution', 1.5)),
    ('initial.position_m', [0.0, -1.0], with_('initial', {'position_m': [0.0, -1.0]})),
    ('support.profile', 'wobble', with_('support', {'profile': 'wobble'})),
    ('name', 7, with_('name', 7)),
]


@pytest.mark.parametrize(('key', 'value', 'raw'), BAD, ids=[f'{k}={v!r}' for k, v, _ in BAD])
def test_bad_config_raises_one_config_error_naming_key_value_and_what_is_allowed(key, value, raw):
    with pytest.raises(ConfigError) as info:
        scenario_from_mapping(raw)
    err = info.value
    assert err.key == key
    assert same_value(err.value, value) or (isinstance(value, list) and err.value == value)
    assert err.allowed and isinstance(err.allowed, str)
    text = str(err)
    assert key in text and 'expected' in text


@pytest.mark.parametrize(('a1', 'l1', 'a2', 'l2'), [
    ([-5.0, 0.0, 0.0], 1.0, [5.0, 0.0, 0.0], 1.0),     # the balls do not meet
    ([0.0, 0.0, 0.0], 0.5, [0.0, 0.0, 3.0], 2.0),       # one above the other, out of reach
])
def test_anchors_the_load_cannot_hang_from_are_refused(a1, l1, a2, l2):
    raw = {**base(), 'initial': {}, 'geometry': two_custom(a1, l1, a2, l2)}
    with pytest.raises(ConfigError) as info:
        scenario_from_mapping(raw)
    assert info.value.key == 'geometry.strings'
    assert 'hang' in info.value.allowed


def test_a_start_out_of_every_string_reach_is_refused():
    raw = with_('initial', {'position_m': [0.0, 0.0, -1.5], 'velocity_mps': [0.0, 0.0, 0.0]})
    from multistring_sim.physics.simulation import Simulation
    cfg = scenario_from_mapping(raw)
    with pytest.raises(ConfigError) as info:
        Simulation(cfg.scenario, cfg.motion, cfg.settings)
    assert info.value.key == 'initial.position_m'


def _cli():
    exe = shutil.which('multistring-sim')
    return [exe] if exe else [sys.executable, '-m', 'multistring_sim.cli.main']


def _run_cli(*args, timeout=120):
    return subprocess.run([*_cli(), *args], capture_output=True, text=True, timeout=timeout, cwd=ROOT)


@pytest.mark.parametrize(('text', 'key'), [
    ('mass_kg: -1.0\n', 'mass_kg'),
    ('geometry: {preset: two_string, alpha_deg: 95.0, drop_m: 1.0}\n', 'geometry.alpha_deg'),
    ('mass_kg: .nan\n', 'mass_kg'),
    ('mass_kg: 1.0\nwind_mps: 3\n', 'wind_mps'),
    ('strings: {model: rigid, restitution: half}\n', 'strings.restitution'),
    ('geometry: {preset: custom, strings: [{name: a, anchor_m: [-5, 0, 0], rest_length_m: 1},'
     ' {name: b, anchor_m: [5, 0, 0], rest_length_m: 1}]}\n', 'geometry.strings'),
])
def test_cli_simulate_prints_the_config_error_and_exits_nonzero_without_traceback(tmp_path, text, key):
    bad = tmp_path / 'BAD.yaml'
    bad.write_text(text, encoding='utf-8')
    out = _run_cli('simulate', str(bad), '--duration', '1')
    assert out.returncode != 0
    assert 'Traceback' not in out.stderr and 'Traceback' not in out.stdout
    lines = [ln for ln in out.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, out.stderr
    assert key in lines[0] and 'expected' in lines[0]
    assert out.stdout == ''


def test_cli_simulate_rejects_a_bad_override_without_traceback():
    out = _run_cli('simulate', 'config/thesis_two_string_free.yaml', '--duration', '1', '--set', 'mass_kg=0')
    assert out.returncode != 0
    assert 'Traceback' not in out.stderr
    assert 'mass_kg' in out.stderr


def test_cli_simulate_json_holds_events_peak_tensions_and_final_state():
    out = _run_cli('simulate', 'config/thesis_two_string_free.yaml', '--duration', '5', '--json')
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    events = result['events']
    assert len(events) >= 10
    for e in events:
        assert set(e) >= {'t_s', 'kind', 'string', 'load_speed_before_mps', 'load_speed_after_mps'}
        assert e['kind'] in EVENT_KINDS
        assert e['string'] in ('s1', 's2', None)
        assert 0.0 <= e['t_s'] <= 5.0
        assert e['load_speed_before_mps'] >= 0.0 and e['load_speed_after_mps'] >= 0.0
    times = [e['t_s'] for e in events]
    assert times == sorted(times)
    impacts = [e for e in events if e['kind'] == 'impact']
    # the summary carries the physics: each plastic switch scales the speed by cos(2 alpha)
    for e in impacts:
        assert e['load_speed_after_mps'] / e['load_speed_before_mps'] == pytest.approx(
            math.cos(math.radians(20.0)), rel=1e-10)
    peaks = result['peak_tension_n']
    assert set(peaks) == {'s1', 's2'}
    assert all(p > 9.81 / (2 * math.cos(math.radians(10.0))) for p in peaks.values())
    final = result['final']
    assert final['t_s'] == 5.0
    assert final['mode'] in ('rest', 'swing', 'free_flight')
    assert len(final['position_m']) == 3 and len(final['velocity_mps']) == 3
    assert set(final['strings']) == {'s1', 's2'}
    # the JSON equals the same run in-process (deterministic)
    from multistring_sim.cli.simulate_cmd import load, run
    again = run(load(str(ROOT / 'config/thesis_two_string_free.yaml'), []), 5.0)
    assert again['events'] == events and again['final'] == final


def test_importing_the_offline_layers_imports_no_middleware():
    # every module of physics, analysis, motion and logs, and the config and CLI entry
    code = (
        'import importlib, pkgutil, sys\n'
        'import multistring_sim.physics, multistring_sim.analysis, multistring_sim.motion, multistring_sim.logs\n'
        'ms = multistring_sim\n'
        'names = ["multistring_sim.config", "multistring_sim.cli.simulate_cmd"]\n'
        'for pkg in (ms.physics, ms.analysis, ms.motion, ms.logs):\n'
        '    names += [m.name for m in pkgutil.iter_modules(pkg.__path__, pkg.__name__ + ".")]\n'
        'for n in names:\n'
        '    importlib.import_module(n)\n'
        'bad = sorted(m for m in sys.modules if m.split(".")[0] in ("rclpy", "cyclonedds"))\n'
        'print(len(names), bad)\n'
    )
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, check=True, cwd=ROOT,
                         timeout=120)
    count, bad = out.stdout.strip().split(' ', 1)
    assert int(count) >= 20
    assert bad == '[]'


def test_a_key_with_a_newline_is_named_on_one_line():
    """A parameter name read from a file may hold control characters: the refusal stays one line."""
    from multistring_sim.errors import ConfigError
    err = ConfigError('geometry.preset.0\n', [0, False], 'a name')
    assert '\n' not in str(err) and "'geometry.preset.0\\n'" in str(err)
