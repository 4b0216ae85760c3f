"""Hostile input through the entry functions, in process: fuzzed scenario files, ``--set`` values,
params files and command lines (non-UTF-8 bytes, binary files, deep nesting, lists and maps where
names go, extreme numbers, every key of the schema).

Every example either succeeds or is refused with one ConfigError line naming the key, the value
and what is allowed (exit code 2 from the CLI); any other exception is a failure (a traceback a
user would see), and so is an example that runs past a hard time limit (a hang).  Most examples
stop after validation (``simulate_cmd.load``, the node's ``declare_parameters``); some go through
``multistring_sim.cli.main.main(['simulate', ...])`` with a short ``--duration``.  The strategies
are fixed and the runs derandomized (no example database), so the examples are the same whichever
tests ran first.  Run with ``-s`` to see the counts.
"""

import contextlib
import io
import math
import signal
import traceback
from datetime import timedelta
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from multistring_sim.app import schema
from multistring_sim.cli import simulate_cmd
from multistring_sim.cli.main import main as cli_main
from multistring_sim.errors import ConfigError, MultistringError
from multistring_sim.ros import simulator_node
from multistring_sim.ros.args import parse_command_line
from tests.test_schema_config import ParamNode

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = sorted(str(p) for p in (ROOT / 'config').glob('thesis_*.yaml'))
#: A hard bound per example, s: past it the example counts as a hang (the deadline below is softer).
HANG_S = 20.0
FUZZ = settings(derandomize=True, database=None, deadline=timedelta(seconds=10),
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                       HealthCheck.filter_too_much])


def fuzz(n: int) -> settings:
    return settings(FUZZ, max_examples=n)

COUNTS = {'tried': 0, 'ok': 0, 'refused': 0, 'tracebacks': 0, 'hangs': 0, 'simulated': 0}


class HangError(Exception):
    pass


def _alarm(signum, frame):
    raise HangError(f'still running after {HANG_S} s')


@contextlib.contextmanager
def bounded():
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, HANG_S)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, old)


def check_refusal(err: ConfigError) -> None:
    text = str(err)
    assert '\n' not in text, text
    assert err.key and isinstance(err.key, str) and err.allowed and 'expected' in text, text


def outcome(call) -> str:
    """Run ``call``: 'ok', 'refused' (one clear ConfigError), else fail naming the traceback."""
    COUNTS['tried'] += 1
    try:
        with bounded():
            call()
    except ConfigError as err:
        check_refusal(err)
        COUNTS['refused'] += 1
        return 'refused'
    except HangError:
        COUNTS['hangs'] += 1
        raise AssertionError('hang: ' + traceback.format_exc(limit=-4)) from None
    except MultistringError as err:
        assert '\n' not in str(err)
        COUNTS['refused'] += 1
        return 'refused'
    except Exception:  # noqa: BLE001 - any other exception is a traceback the user would see
        COUNTS['tracebacks'] += 1
        raise AssertionError('traceback: ' + traceback.format_exc(limit=-6)) from None
    COUNTS['ok'] += 1
    return 'ok'


def run_cli(argv) -> int:
    """``multistring-sim ARGV`` in process: exit 0, or 2 with one error line (argparse: usage + error)."""
    out, err = io.StringIO(), io.StringIO()
    COUNTS['tried'] += 1
    try:
        with bounded(), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = cli_main(argv)
    except HangError:
        COUNTS['hangs'] += 1
        raise AssertionError(f'hang: {argv!r}') from None
    except BaseException:  # noqa: BLE001
        COUNTS['tracebacks'] += 1
        raise AssertionError(f'traceback from {argv!r}: ' + traceback.format_exc(limit=-6)) from None
    lines = [ln for ln in err.getvalue().splitlines() if ln.strip() and not ln.startswith(('note:', 'simulate: t'))]
    assert rc in (0, 2), (rc, argv, err.getvalue())
    if rc == 2:
        errors = [ln for ln in lines if 'error:' in ln]
        assert len(errors) == 1, err.getvalue()
        assert 'expected' in errors[0] or 'argument' in errors[0] or 'unrecognized' in errors[0] \
            or 'required' in errors[0] or 'invalid choice' in errors[0], errors[0]
        assert all(ln.startswith(('usage:', ' ')) or 'error:' in ln for ln in lines), err.getvalue()
        COUNTS['refused'] += 1
    else:
        COUNTS['ok'] += 1
        COUNTS['simulated'] += '--help' not in argv and '-h' not in argv
    return rc


# -- strategies (fixed: no constants mined from modules) ------------------------------------------------

EXTREME = [0, -0.0, 1, -1, 0.5, 2, 1e-300, -1e-300, 5e-324, 1e-13, 1e6, 1e12, 1e300, -1e300,
           1.7976931348623157e308, math.nan, math.inf, -math.inf, 10 ** 400, -(10 ** 400), 2 ** 63,
           89.0, 89.999, 90, 179, 180, -179.5, 1e5, 0.999999]
NUMBER = st.one_of(st.sampled_from(EXTREME), st.floats(), st.integers(min_value=-(10 ** 30), max_value=10 ** 30))
NAME_TEXT = st.sampled_from(['two_string', 'four_string', 'custom', 'rigid', 'elastic', 'fixed', 'constant',
                             'ramp', 'sine', 'sudden_stop', 'regular_wave', 'irregular_sea', '', 's1', 'é',
                             '\u202e', 'x' * 300, 'yes', 'null', '~', '1e5'])
SCALAR = st.one_of(NUMBER, st.booleans(), st.none(), NAME_TEXT, st.text(max_size=12))
VALUE = st.recursive(SCALAR, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                     st.dictionaries(st.text(max_size=6), inner, max_size=3)),
                     max_leaves=8)
NUMBER_LIST = st.lists(NUMBER, min_size=0, max_size=4)
SCENARIO_KEYS = [k.name for k in schema.scenario_keys()]
SUPPORT_KEYS = ['support.accel_mps2', 'support.rate_mps3', 'support.amplitude_m', 'support.period_s',
                'support.cruise_velocity_mps', 'support.build_s', 'support.hs_m', 'support.tp_s', 'support.seed']
JUNK_KEYS = ['colour', 'geometry.alpha', 'strings', 'geometry', 'initial', 'support', 'integrator', '0', '',
             'geometry.strings.0', 'mass_kg.x']
KEY = st.sampled_from(SCENARIO_KEYS + SUPPORT_KEYS + JUNK_KEYS)
NODE_PARAM_KEYS = [s.name for s in simulator_node.SCENARIO_PARAMETERS + simulator_node.NODE_PARAMETERS]


def _set(mapping: dict, dotted: str, value) -> None:
    node = mapping
    parts = dotted.split('.')
    for p in parts[:-1]:
        nxt = node.get(p)
        if not isinstance(nxt, dict):
            nxt = node[p] = {}
        node = nxt
    node[parts[-1]] = value


def _dump(data) -> str:
    try:
        return yaml.safe_dump(data, allow_unicode=True)
    except (yaml.YAMLError, RecursionError):
        return 'mass_kg: 1.0\n'


def _base(i: int) -> dict:
    return {} if i >= len(SHIPPED) else yaml.safe_load(Path(SHIPPED[i]).read_text(encoding='utf-8'))


NESTING = st.sampled_from([5, 31, 33, 200, 5000])
TEXT_TRAPS = st.one_of(
    NESTING.map(lambda n: 'mass_kg: ' + '[' * n + '1' + ']' * n + '\n'),
    NESTING.map(lambda n: 'geometry: ' + '{a: ' * n + '1' + '}' * n + '\n'),
    NESTING.map(lambda n: '- ' * n + 'x\n'),
    st.sampled_from(['', '# only a comment\n', '---\n', 'null\n', '[1, 2]\n', '"text"\n', '? [a, b]\n: 1\n',
                     '? {a: 1}\n: 2\n', '1: 2\n', 'mass_kg: 1e5\n', 'mass_kg: 1.0e6\n', 'a: &x [*x]\n',
                     'mass_kg: !!python/object:os.system x\n', 'geometry: {preset: [two_string]}\n',
                     'strings: {model: {rigid: 1}}\n', 'mass_kg: 2001-01-01\n', 'mass_kg: 99999-99-99\n',
                     'mass_kg: 1\nmass_kg: 2\n', '\t\tmass_kg: 1\n', 'mass_kg: [1\n', '%YAML 9.9\n---\na: 1\n']),
)


@st.composite
def scenario_bytes(draw) -> bytes:
    """A scenario file: a shipped one or {} with fuzzed keys, or a text trap, or bytes."""
    kind = draw(st.sampled_from(['keys', 'keys', 'keys', 'trap', 'bytes', 'mutated']))
    if kind == 'trap':
        return draw(TEXT_TRAPS).encode('utf-8')
    if kind == 'bytes':
        return draw(st.one_of(st.binary(max_size=200), st.sampled_from([b'\xff\xfe\x00m', b'mass_kg: \xe9\n',
                                                                         b'\x00' * 16, b'\x89PNG\r\n\x1a\n'])))
    raw = _base(draw(st.integers(0, len(SHIPPED))))
    for _ in range(draw(st.integers(1, 4))):
        _set(raw, draw(KEY), draw(VALUE))
    text = _dump(raw).encode('utf-8')
    if kind == 'mutated':
        at = draw(st.integers(0, len(text)))
        text = text[:at] + draw(st.binary(min_size=1, max_size=4)) + text[at:]
    return text


@pytest.fixture(scope='module', autouse=True)
def counts_report():
    """Print the module's totals (tried, tracebacks, hangs) once its tests ran (``-s`` shows them)."""
    yield
    _report('total')


@pytest.fixture(scope='module')
def workdir(tmp_path_factory):
    return tmp_path_factory.mktemp('fuzz')


def _write(workdir: Path, name: str, data: bytes) -> str:
    p = workdir / name
    p.write_bytes(data)
    return str(p)


def _report(name: str) -> None:
    print(f"\nfuzz {name}: {COUNTS['tried']} tried ({COUNTS['ok']} ok, {COUNTS['refused']} refused, "
          f"{COUNTS['tracebacks']} tracebacks, {COUNTS['hangs']} hangs; {COUNTS['simulated']} simulated)")


# -- the tests ----------------------------------------------------------------------------------------

@fuzz(400)
@given(data=scenario_bytes())
def test_fuzzed_scenario_files_load_or_are_refused_in_one_line(workdir, data):
    path = _write(workdir, 'scenario.yaml', data)
    outcome(lambda: simulate_cmd.load(path, []))


@fuzz(300)
@given(base=st.sampled_from(['default', *SHIPPED]),
       sets=st.lists(st.one_of(
           st.tuples(KEY, VALUE.map(lambda v: _dump(v).strip().replace('\n', ' '))).map('='.join),
           st.tuples(KEY, st.text(max_size=20)).map('='.join),
           st.tuples(KEY, TEXT_TRAPS).map(lambda kv: f'{kv[0]}={kv[1]}'),
           st.tuples(KEY, NUMBER.map(repr)).map('='.join),
           st.text(max_size=15)), min_size=1, max_size=3))
def test_fuzzed_set_values_apply_or_are_refused_in_one_line(base, sets):
    outcome(lambda: simulate_cmd.load(base, sets))


@st.composite
def params_bytes(draw) -> bytes:
    kind = draw(st.sampled_from(['params', 'params', 'params', 'trap', 'bytes', 'nodes']))
    if kind == 'trap':
        return draw(TEXT_TRAPS).encode('utf-8')
    if kind == 'bytes':
        return draw(st.binary(max_size=100))
    if kind == 'nodes':  # lists and maps where node names go, bodies that are not mappings
        text = draw(st.sampled_from(['? [simulator]\n: {ros__parameters: {}}\n', '/**: 3\n', '/**: {}\n',
                                     '/**: {ros__parameters: [1]}\n', '/**: {ros__parameters: null}\n',
                                     '"/**": {ros__parameters: {mass_kg: 1e9}}\n', '1: {ros__parameters: {}}\n',
                                     '/**:\n  ros__parameters:\n    geometry: {alpha_deg: {x: 1}}\n']))
        return text.encode('utf-8')
    params: dict = {}
    for _ in range(draw(st.integers(1, 4))):
        _set(params, draw(st.sampled_from(NODE_PARAM_KEYS + JUNK_KEYS + ['scenario_file'])), draw(VALUE))
    node = draw(st.sampled_from(['/**', 'simulator', '/simulator', '/*/simulator', 'other']))
    return _dump({node: {'ros__parameters': params}}).encode('utf-8')


def _node_start(argv) -> None:
    args = parse_command_line(argv)
    simulator_node.declare_parameters(ParamNode(args.parameter_overrides('/simulator')))


@fuzz(250)
@given(data=params_bytes(), extra=st.lists(st.tuples(st.sampled_from(NODE_PARAM_KEYS + ['x', 'scenario_file']),
                                                      st.one_of(NUMBER.map(repr), st.text(max_size=10))),
                                            max_size=2))
def test_fuzzed_params_files_start_the_node_or_are_refused_in_one_line(workdir, data, extra):
    path = _write(workdir, 'params.yaml', data)
    argv = ['--transport', 'dds', '--ros-args', '--params-file', path]
    for name, value in extra:
        argv += ['-p', f'{name}:={value}']
    outcome(lambda: _node_start(argv))


TOKENS = st.sampled_from(['--ros-args', '--params-file', '-p', '-r', '--transport', 'dds', 'rclpy', 'zenoh', '--',
                          '__ns:=/a', '__node:=x', '__ns:=bad ns', 'mass_kg:=2', 'mass_kg:=1e5', 'a:=', ':=1',
                          'geometry.alpha_deg:=[[[[1]]]]', '-e', '--log-level', 'x', '--help', '\udcff'])


@fuzz(150)
@given(argv=st.lists(st.one_of(TOKENS, st.text(max_size=8)), max_size=6))
def test_fuzzed_node_command_lines_parse_or_are_refused_in_one_line(argv):
    outcome(lambda: _node_start(argv))


DURATION = st.sampled_from(['0.02'] * 8 + ['0.05', '1e-300', '0', '-1', 'nan', 'inf', '1e12', 'x'])
IN_RANGE_SET = st.sampled_from([
    'geometry.alpha_deg=89', 'geometry.alpha_deg=1e-9', 'geometry.alpha_deg=89.999', 'mass_kg=1e-6', 'mass_kg=1e6',
    'strings.restitution=1', 'strings.restitution=0.5', 'strings.model=elastic', 'strings.axial_stiffness_n=1e7',
    'strings.damping_ratio=2', 'initial.swing_rate_deg_s=1e3', 'initial.swing_angle_deg=-179',
    'gravity_mps2=1e-3', 'gravity_mps2=100', 'integrator.rtol=1e-6', 'integrator.max_step_s=1e-3',
    'geometry.preset=four_string', 'geometry.preset=custom', 'support.profile=constant', 'initial.swing_angle_deg=0',
    'initial.swing_angle_deg=5', 'support.profile=sine', 'strings.restitution=0.9',
    'support.accel_mps2=[1e3, 0, 0]', 'strings.lossless_switch=true', 'geometry.drop_m=1e-3', 'geometry.drop_m=1e3',
])


@fuzz(120)
@given(config=st.sampled_from(['default', *SHIPPED]), duration=DURATION,
       sets=st.lists(st.one_of(IN_RANGE_SET, IN_RANGE_SET, IN_RANGE_SET,
                               st.tuples(st.sampled_from(SCENARIO_KEYS), NUMBER.map(repr)).map('='.join)),
                     max_size=2),
       flags=st.sampled_from([[]] * 6 + [['--json'], ['--publish-rate'], ['--bogus'], ['-h']]))
def test_fuzzed_simulate_command_lines_run_or_exit_2_with_one_line(config, duration, sets, flags):
    argv = ['simulate', config, '--duration', duration]
    for s in sets:
        argv += ['--set', s]
    argv += flags
    run_cli(argv)


def test_every_schema_key_with_every_extreme_value_is_taken_or_refused():
    """Each scenario key of the schema, alone, at each extreme value: the node and the YAML path."""
    for k in schema.scenario_keys():
        for v in [*EXTREME, [], [1.0, 2.0, 3.0], {'a': 1}, 'text', None, True]:
            text = _dump(v).strip().replace('\n', ' ')
            outcome(lambda: simulate_cmd.load('default', [f'{k.name}={text}']))  # noqa: B023 - run at once
            if k.node:
                outcome(lambda: _node_start(['--transport', 'dds', '--ros-args', '-p', f'{k.name}:={text}']))  # noqa: B023
    assert COUNTS['tracebacks'] == 0 and COUNTS['hangs'] == 0


def test_trap_texts_are_refused_saying_why(workdir):
    """The traps a user meets: a binary file, non-UTF-8 bytes, deep nesting, an empty file."""
    cases = {b'\x89PNG\r\n\x1a\n\x00\x00': 'UTF-8', b'mass_kg: \xe9t\xe9\n': 'UTF-8',
             ('mass_kg: ' + '[' * 5000 + ']' * 5000).encode(): 'nested', b'': 'empty',
             b'\x00\x00\x00\x00': 'NUL'}
    for data, why in cases.items():
        path = _write(workdir, 'trap.yaml', data)
        with pytest.raises(ConfigError) as err:
            simulate_cmd.load(path, [])
        assert why in err.value.allowed and err.value.key == 'config'
        check_refusal(err.value)


def test_a_long_duration_is_refused_at_once_and_a_long_run_reports_progress(monkeypatch, capsys):
    assert cli_main(['simulate', 'default', '--duration', '1e12']) == 2
    assert "--duration = 1000000000000.0 is invalid: expected a time in (0, 1e+06] s" in capsys.readouterr().err
    monkeypatch.setattr(simulate_cmd, 'PROGRESS_CHUNK_S', 0.5)
    monkeypatch.setattr(simulate_cmd, 'PROGRESS_EVERY_S', 0.0)
    assert cli_main(['simulate', 'default', '--duration', '2']) == 0
    err = capsys.readouterr().err
    assert err.count('simulate: t = ') == 3  # after 0.5, 1 and 1.5 of 2 s
    assert 'simulate: t = 1 of 2 s (50.0 %)' in err


def _in_range(k: schema.Key) -> st.SearchStrategy:
    """Values of a number key anywhere in its range, both ends included where they are allowed."""
    lo = k.low if math.isfinite(k.low) else -1e6
    hi = k.high if math.isfinite(k.high) else 1e6
    ends = [v for v, open_ in ((lo, k.low_open), (hi, k.high_open)) if not open_]
    inner = st.floats(lo, hi, exclude_min=k.low_open, exclude_max=k.high_open, allow_nan=False)
    return st.one_of(st.sampled_from(ends), inner) if ends else inner


@st.composite
def valid_scenario(draw) -> dict:
    """A scenario with every number key of its preset and model drawn from the schema's range."""
    preset = draw(st.sampled_from(['two_string', 'four_string']))
    model = draw(st.sampled_from(['rigid', 'elastic']))
    selectors = {'geometry.preset': preset, 'strings.model': model}
    raw: dict = {'geometry': {'preset': preset}, 'strings': {'model': model},
                 'support': draw(st.sampled_from([{'profile': 'fixed'},
                                                  {'profile': 'constant', 'accel_mps2': [0.5, 0.0, 0.2]}]))}
    for k in schema.scenario_keys():
        drawn = k.kind == 'number' and k.applies(selectors) and not k.name.startswith(('initial.', 'integrator.'))
        if drawn and (k.required or draw(st.booleans())):
            _set(raw, k.name, draw(_in_range(k)))
    _set(raw, 'initial.swing_rate_deg_s', draw(st.sampled_from([0.0, 5.0, -30.0])))
    return raw


@fuzz(60)
@given(raw=valid_scenario())
def test_scenarios_drawn_from_the_schemas_ranges_simulate_or_are_refused_naming_the_limit(raw):
    """Every value inside its range either simulates (0.02 s) or is refused by a cross-key rule (a
    string rate, a reach) in one line: the physics never raises on an accepted scenario."""
    from multistring_sim.app.scenario import scenario_from_mapping
    from multistring_sim.physics.simulation import Simulation

    def run():
        cfg = scenario_from_mapping(raw)
        snap = Simulation(cfg.scenario, cfg.motion, cfg.settings).advance_to(0.02)
        assert all(math.isfinite(c) for c in snap.position_m)
        COUNTS['simulated'] += 1
    outcome(run)
