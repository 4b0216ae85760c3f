"""Operability sweep: validation before any case, determinism, resume, failures, Dask == local."""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
from pathlib import Path

import pytest

from multistring_sim.app import sweep as sw
from multistring_sim.cli import sweep_cmd
from multistring_sim.errors import ConfigError
from multistring_sim.testing import stop_process

SPEC = {
    'name': 'tiny',
    'base': {'geometry': {'preset': 'two_string', 'alpha_deg': 30.0, 'drop_m': 1.0}, 'mass_kg': 100.0},
    'duration_s': 3.0,
    'sample_dt_s': 0.1,
    'sea': {'hs_m': [0.0, 2.0], 'tp_s': [5.0, 8.0], 'heading_deg': [180.0], 'lever_arm_m': [-10.0, 5.0, 8.0],
            'n_frequencies': 32},
    'seeds': [1],
    'criteria': {'slack_fraction': 0.1, 'safe_working_load_n': 620.0},
}


def _spec(**patch) -> sw.SweepSpec:
    raw = json.loads(json.dumps(SPEC))
    for k, v in patch.items():
        raw[k] = v
    return sw.sweep_spec_from_mapping(raw)


def _run(spec, out, **kw):
    return sw.run_sweep(spec, out, progress_stream=io.StringIO(), **kw)


def test_grid_holds_every_design_sea_state_and_seed():
    spec = _spec(seeds=[1, 2], designs=[{'name': 'a'}, {'name': 'b', 'set': {'geometry.alpha_deg': 40.0}}])
    assert len(spec.cases) == 2 * 2 * 2 * 2
    assert len({c.case_id for c in spec.cases}) == len(spec.cases)
    b = [c for c in spec.cases if c.design == 'b'][0]
    assert b.scenario['geometry']['alpha_deg'] == 40.0
    assert b.scenario['support']['profile'] == 'irregular_sea'


def test_calm_sea_case_carries_exactly_the_static_tension():
    spec = _spec()
    calm = [c for c in spec.cases if c.hs_m == 0.0][0]
    row = sw.run_case(calm)
    # eq. 2.62 at rest: T = m g / (2 cos alpha)
    static = 100.0 * 9.81 / (2.0 * math.cos(math.radians(30.0)))
    assert row['static_tension_n'] == pytest.approx(static, rel=1e-12)
    assert row['max_tension_n'] == pytest.approx(static, rel=1e-12)
    assert row['dynamic_amplification'] == pytest.approx(1.0, rel=1e-12)
    assert row['min_margin'] == pytest.approx(1.0, abs=1e-12)
    assert (row['n_jumps'], row['free_flight_s'], row['slack_time_fraction']) == (0, 0.0, 0.0)
    assert row['operable']


def test_same_spec_gives_the_same_table_bit_for_bit(tmp_path):
    a = _run(_spec(), tmp_path / 'a', workers=1)
    b = _run(_spec(), tmp_path / 'b', workers=2)
    assert a.computed == b.computed == 4 and not a.failures
    assert (tmp_path / 'a' / 'results.csv').read_bytes() == (tmp_path / 'b' / 'results.csv').read_bytes()
    assert (tmp_path / 'a' / 'results.parquet').read_bytes() == (tmp_path / 'b' / 'results.parquet').read_bytes()
    assert (tmp_path / 'a' / 'operability.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_dask_executor_gives_the_same_table_as_the_local_one(tmp_path):
    distributed = pytest.importorskip('distributed', reason="the Dask executor needs 'dask[distributed]'")
    _run(_spec(), tmp_path / 'local', workers=1)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, host='127.0.0.1') as cluster, \
            distributed.Client(cluster) as client:
        res = _run(_spec(), tmp_path / 'dask', scheduler=client)
    assert res.computed == 4 and not res.failures
    for name in ('results.csv', 'results.parquet'):
        assert (tmp_path / 'local' / name).read_bytes() == (tmp_path / 'dask' / name).read_bytes()


def test_interrupted_sweep_resumes_without_recomputing_finished_cases(tmp_path):
    out = tmp_path / 'out'
    _run(_spec(), out, workers=1)
    full = (out / 'results.csv').read_bytes()
    lines = (out / 'cases.jsonl').read_text().splitlines()
    # as if interrupted after two cases, in the middle of writing the third
    (out / 'cases.jsonl').write_text('\n'.join(lines[:2]) + '\n' + lines[2][:40])
    res = _run(_spec(), out, workers=1)
    assert (res.reused, res.computed) == (2, 2)
    assert (out / 'results.csv').read_bytes() == full
    again = _run(_spec(), out, workers=1)
    assert (again.reused, again.computed) == (4, 0)


def test_failing_case_is_reported_with_its_parameters_and_does_not_stop_the_others(tmp_path, monkeypatch):
    real = sw.run_case

    def flaky(case):
        if case.hs_m == 2.0 and case.tp_s == 8.0:
            raise RuntimeError('solver blew up')
        return real(case)

    monkeypatch.setattr(sw, 'run_case', flaky)
    out = tmp_path / 'out'
    res = _run(_spec(), out, workers=1)
    assert res.computed == 3 and len(res.failures) == 1
    f = res.failures[0]
    assert (f['hs_m'], f['tp_s'], f['heading_deg'], f['seed'], f['design']) == (2.0, 8.0, 180.0, 1, 'base')
    assert 'solver blew up' in f['error']
    assert json.loads((out / 'failures.jsonl').read_text().splitlines()[0])['case_id'] == f['case_id']
    monkeypatch.setattr(sw, 'run_case', real)
    res2 = _run(_spec(), out, workers=1)  # the failed case is retried, the others reused
    assert (res2.reused, res2.computed, len(res2.failures)) == (3, 1, 0)


@pytest.mark.parametrize(('patch', 'key'), [
    ({'bogus': 1}, 'sweep.bogus'),
    ({'duration_s': -1.0}, 'sweep.duration_s'),
    ({'sea': {**SPEC['sea'], 'hs_m': [1.0, -0.5]}}, 'sweep.sea.hs_m[1]'),
    ({'sea': {**SPEC['sea'], 'tp_s': [5.0, 100.0]}}, 'sweep.sea.tp_s'),
    ({'sea': {**SPEC['sea'], 'rao_table': 'nowhere.csv'}}, 'sweep.sea.rao_table'),
    ({'sea': {**SPEC['sea'], 'wind_mps': 3}}, 'sweep.sea.wind_mps'),
    ({'seeds': [1, 1]}, 'sweep.seeds'),
    ({'criteria': {'safe_working_load_n': 0.0}}, 'sweep.criteria.safe_working_load_n'),
    ({'designs': [{'name': 'x', 'set': {'support.hs_m': 3.0}}]}, 'sweep.designs[0].set.support.hs_m'),
])
def test_bad_spec_is_refused_naming_the_field_before_any_case_runs(tmp_path, patch, key):
    with pytest.raises(ConfigError) as err:
        _spec(**patch)
    assert err.value.key == key


def test_bad_design_names_the_design_and_its_key():
    with pytest.raises(ConfigError) as err:
        _spec(designs=[{'name': 'steep', 'set': {'geometry.alpha_deg': 95.0}}])
    assert 'steep' in err.value.key and 'geometry.alpha_deg' in err.value.key


def test_rao_table_with_headings_outside_its_range_is_refused(tmp_path):
    from multistring_sim.motion.rao import SHIPPED_TABLES
    lines = SHIPPED_TABLES['davit_vessel'].read_text().splitlines()
    keep = [ln for ln in lines if ln.startswith(('#', 'frequency')) or float(ln.split(',')[1]) <= 90.0]
    (tmp_path / 'half.csv').write_text('\n'.join(keep) + '\n')
    with pytest.raises(ConfigError) as err:
        _spec(sea={**SPEC['sea'], 'rao_table': str(tmp_path / 'half.csv')})
    assert err.value.key == 'sweep.sea.heading_deg'


def test_cli_sweep_writes_the_table_and_exits_zero(tmp_path, capsys):
    import yaml
    spec_path = tmp_path / 'spec.yaml'
    spec_path.write_text(yaml.safe_dump(SPEC))
    parser = argparse.ArgumentParser()
    sweep_cmd.register(parser.add_subparsers())
    args = parser.parse_args(['sweep', str(spec_path), '--out', str(tmp_path / 'o'), '--workers', '1',
                              '--no-progress', '--json'])
    assert args.func(args) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary['cases'] == 4 and summary['computed'] == 4 and summary['failed'] == 0
    assert (tmp_path / 'o' / 'results.parquet').exists() and (tmp_path / 'o' / 'results.csv').exists()


def test_shipped_example_spec_validates():
    spec = sw.load_sweep_spec('davit_rescue_boat')
    assert len(spec.cases) == 8 * 6 * 2 * 2
    assert min(spec.hs_m) == 0.5 and max(spec.hs_m) == 4.0
    assert min(spec.tp_s) == 4.0 and max(spec.tp_s) == 14.0
    assert Path(spec.source).name == 'sweep_davit_rescue_boat.yaml'


def test_rao_table_with_a_missing_frequency_is_refused_before_any_case_runs(tmp_path):
    import yaml

    from multistring_sim.motion.rao import SHIPPED_TABLES
    lines = SHIPPED_TABLES['davit_vessel'].read_text().splitlines()
    keep = [ln for ln in lines if not ln.startswith('0.5,60.0,pitch,')]
    assert len(keep) == len(lines) - 1
    (tmp_path / 'holey.csv').write_text('\n'.join(keep) + '\n')
    spec_path = tmp_path / 'spec.yaml'
    spec_path.write_text(yaml.safe_dump({**SPEC, 'sea': {**SPEC['sea'], 'rao_table': 'holey.csv'}}))
    parser = argparse.ArgumentParser()
    sweep_cmd.register(parser.add_subparsers())
    args = parser.parse_args(['sweep', str(spec_path), '--out', str(tmp_path / 'o'), '--no-progress'])
    with pytest.raises(ConfigError) as err:
        args.func(args)
    assert err.value.key == 'sweep.sea.rao_table'
    assert 'no row for frequency 0.5 rad/s, heading 60 deg, dof pitch' in str(err.value)
    assert not (tmp_path / 'o').exists()  # nothing ran, nothing was written


def test_sweep_says_its_case_count_and_eta_before_the_first_case(tmp_path):
    stream = io.StringIO()
    sw.run_sweep(_spec(), tmp_path / 'out', workers=1, progress=False, progress_stream=stream)
    first = stream.getvalue().splitlines()[0]
    assert first.startswith('sweep tiny: 4 cases of 3 s simulated; 4 to run (12 s of simulated time); '
                            'estimated wall time about ')
    assert 'from a short calibration run' in first
    again = io.StringIO()
    sw.run_sweep(_spec(), tmp_path / 'out', workers=1, progress=False, progress_stream=again)
    assert again.getvalue().splitlines()[0].endswith('4 already done in ' + str(tmp_path / 'out' / 'cases.jsonl')
                                                     + '; nothing to run')


@pytest.mark.timeout(300)
def test_ctrl_c_keeps_every_finished_case_and_exits_within_5_s(tmp_path):
    import os
    import signal
    import subprocess
    import sys
    import time

    import yaml

    raw = json.loads(json.dumps(SPEC))
    raw.update(duration_s=12.0, seeds=[1, 2, 3])  # 12 cases of a few seconds each
    spec_file = tmp_path / 'spec.yaml'
    spec_file.write_text(yaml.safe_dump(raw))
    out = tmp_path / 'out'
    proc = subprocess.Popen([sys.executable, '-m', 'multistring_sim.cli.main', 'sweep', str(spec_file), '--out',
                             str(out), '--workers', '2', '--no-progress'],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=dict(os.environ, PYTHONUNBUFFERED='1', PYTHONFAULTHANDLER='1'),
                            start_new_session=True)  # (its own group: the workers too are killed on a hang)
    cases = out / 'cases.jsonl'
    for _ in range(2400):  # until the first case is kept (at most 120 s)
        if cases.exists() and cases.read_text().count('\n') >= 1 or proc.poll() is not None:
            break
        time.sleep(0.05)
    assert proc.poll() is None, proc.communicate()
    t0 = time.monotonic()
    # SIGINT to the parent; hung 30 s later: SIGABRT prints its threads' stacks (seen once in CI, 2026-12-25)
    _, err, hung = stop_process(proc, signal.SIGINT, timeout_s=30.0)
    if hung:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
    assert not hung, err[-6000:]
    assert time.monotonic() - t0 < 5.0
    assert proc.returncode == 130
    kept = [json.loads(line) for line in cases.read_text().splitlines()]
    assert 1 <= len(kept) < 12
    assert f'interrupted: {len(kept)} of 12 cases are done and kept in {cases}' in err
    assert 'Traceback' not in err
    # the next run takes them as they are
    spec = sw.load_sweep_spec(spec_file)
    assert {r['case_id'] for r in kept} <= {c.case_id for c in spec.cases}


#: A Ctrl-C at a random instant of a pool's life, many times over, in one process: each must end the map
#: with KeyboardInterrupt at once, hand on every result it got, and leave no worker process behind.
_CTRL_C_TRIALS = r"""
import multiprocessing, os, random, signal, sys, threading, time
from multistring_sim.app import sweep as sw
rng = random.Random(int(sys.argv[2]))
for i in range(int(sys.argv[1])):
    got = []
    delay = rng.uniform(0.005, 0.08)
    t0 = time.monotonic()
    try:  # (the timer started inside: a SIGINT before the map counts too)
        threading.Timer(delay, os.kill, (os.getpid(), signal.SIGINT)).start()
        sw._local_map([0.0003] * 1_000_000, 2, got.append, run=time.sleep)
    except KeyboardInterrupt:
        pass
    else:
        sys.exit(f'trial {i}: no KeyboardInterrupt')
    late = time.monotonic() - t0 - delay
    left = multiprocessing.active_children()
    if late > 2.0 or left or got != [None] * len(got):
        sys.exit(f'trial {i} (SIGINT at {delay * 1e3:.1f} ms): out {late:.3f} s after it, {len(left)} worker(s) '
                 f'left, results {got[:3]}')
if signal.getsignal(signal.SIGINT) is not signal.default_int_handler:
    sys.exit(f'the SIGINT handler left after the map: {signal.getsignal(signal.SIGINT)!r}')
print('trials passed')
"""


def test_ctrl_c_at_any_instant_of_the_pool_ends_the_map_and_leaves_no_worker(tmp_path):
    """The interrupt is taken as a flag and raised after the pool is terminated: before, a KeyboardInterrupt
    raised inside the pool's own lock code left workers alive (80 of 100 such trials) and, once in CI, hung."""
    import os
    import signal
    import subprocess
    import sys

    script = tmp_path / 'trials.py'
    script.write_text(_CTRL_C_TRIALS)
    out_path, err_path = tmp_path / 'out.txt', tmp_path / 'err.txt'
    with out_path.open('w') as out_f, err_path.open('w') as err_f:  # files: a worker left alive holds no pipe
        proc = subprocess.Popen([sys.executable, str(script), '60', '2'], stdout=out_f, stderr=err_f, text=True,
                                env=dict(os.environ, PYTHONFAULTHANDLER='1'), start_new_session=True)
        _, _, hung = stop_process(proc, None, timeout_s=90.0)
    with contextlib.suppress(ProcessLookupError):  # its group: any worker left behind
        os.killpg(proc.pid, signal.SIGKILL)
    out, err = out_path.read_text(), err_path.read_text()
    assert not hung, err[-6000:]
    assert proc.returncode == 0, err[-6000:]
    assert 'trials passed' in out


@pytest.mark.parametrize(('content', 'says'), [
    (b'name: x\n\xff\xfe bad\n', 'UTF-8'),
    (('a:\n' + ''.join('  ' * (i + 1) + f'b{i}:\n' for i in range(200))).encode(), 'nested at most'),
])
def test_unreadable_spec_is_one_line_naming_what_is_wrong(tmp_path, content, says):
    """A sweep spec is read like a scenario file: non-UTF-8 bytes or deep nesting are refused, no traceback."""
    path = tmp_path / 'spec.yaml'
    path.write_bytes(content)
    with pytest.raises(ConfigError) as err:
        sw.load_sweep_spec(path)
    assert says in str(err.value) and '\n' not in str(err.value)
