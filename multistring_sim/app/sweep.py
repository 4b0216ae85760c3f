"""Operability sweeps: sea states x designs x seeds, run on a process pool or on Dask.

The question a launch-and-recovery engineer asks -- "in which sea states may we launch?" --
answered by simulation: each case is one design (a scenario, possibly with overrides) on one
irregular sea (JONSWAP Hs, Tp, heading through the vessel's RAOs, one seed) for
``duration_s``.  Per case the table holds

* ``max_tension_n`` -- the largest tension any string carried (the core's peak tracking, over
  integrator steps and events; with rigid strings an impact is an impulse and its snatch load
  is not a force -- use elastic strings for snatch loads);
* ``static_tension_n`` -- the largest static tension at rest (level, calm);
* ``dynamic_amplification`` -- max over strings of peak / static tension;
* ``min_tension_ratio`` -- min over samples and strings taut at rest of T / T_static;
* ``slack_time_fraction`` -- fraction of the samples in which some string taut at rest carries
  less than ``criteria.slack_fraction`` (DNV: 10 %) of its static tension;
* ``n_jumps`` and ``free_flight_s`` -- free-flight events and the time spent flying (from the
  event times: a flight ends at the next impact or taut event);
* ``min_margin`` -- the smallest quasi-static stability margin (DESIGN.md) over the samples;
* ``pass_slack`` (no sample below the slack criterion and no jump), ``pass_swl``
  (``max_tension_n`` <= ``criteria.safe_working_load_n``) and ``operable`` (both).

Execution: ``run_sweep(spec, out_dir, ...)`` with a local process pool (default) or a Dask
``distributed`` scheduler (``scheduler=ADDRESS`` or a ``Client``).  Every finished case is
appended at once to ``OUT/cases.jsonl`` (one JSON object a line, flushed and fsynced), so an
interrupted sweep resumes without recomputing finished cases: a case is identified by a hash of
everything that determines its result.  A failing case is written to ``OUT/failures.jsonl``
with its parameters and the error, and does not stop the others (it is retried on the next
run).  At the end the table is written in case order -- ``results.parquet`` (pyarrow) and
``results.csv`` beside it -- and the heat map ``operability.png``.  The table holds only
deterministic columns (no wall times), so the same spec gives the same table, bit for bit,
whatever the executor; wall times are in ``cases.jsonl``.

Layering: offline orchestration of the application layer (docs/DESIGN.md): it builds each case's
scenario with the application's scenario reader and its sea with :mod:`multistring_sim.motion`,
runs the physics core and imports no transport.

Spec (YAML; unknown keys are refused, every case is validated before any runs)::

    name: davit_rescue_boat            # optional
    scenario: boat.yaml                # a scenario file (relative to the spec), or
    base: {geometry: ..., mass_kg: ...}  # an inline scenario mapping (exactly one of the two)
    duration_s: 120                    # simulated time per case, s
    sample_dt_s: 0.05                  # statistics sampling interval, s (default 0.05)
    sea:
      hs_m: [0.5, 1.0, 2.0]            # lists (or single numbers): the grid
      tp_s: [4, 8, 12]
      heading_deg: [180]               # default [180]
      gamma: 3.3                       # the rest as in support.profile irregular_sea
      spreading_exponent: 4            # optional
      rao_table: davit_vessel          # name or CSV path (relative to the spec)
      lever_arm_m: [-12, 7, 10]
      n_frequencies: 128
    designs:                           # optional; default one design "base"
      - name: wide
        set: {geometry.length_side_m: 6.0}   # dotted overrides of the scenario
    seeds: [1, 2]                      # default [0]
    criteria:
      slack_fraction: 0.1              # default 0.1 (DNV)
      safe_working_load_n: 30000       # default: no limit
"""

from __future__ import annotations

import contextlib
import copy
import csv
import hashlib
import io
import json
import math
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import ConfigError, MultistringError
from .schema import set_dotted

SPEC_KEYS = {'name', 'description', 'scenario', 'base', 'duration_s', 'sample_dt_s', 'sea', 'designs',
             'seeds', 'criteria'}
SEA_KEYS = {'hs_m', 'tp_s', 'heading_deg', 'gamma', 'spreading_exponent', 'rao_table', 'lever_arm_m',
            'n_frequencies'}
CRITERIA_KEYS = {'slack_fraction', 'safe_working_load_n'}
DESIGN_KEYS = {'name', 'set'}
SHIPPED_SPECS = {'davit_rescue_boat': Path(__file__).resolve().parent.parent / 'data' / 'sweep_davit_rescue_boat.yaml'}

#: Table columns, in order.
COLUMNS: tuple[str, ...] = (
    'case', 'case_id', 'design', 'hs_m', 'tp_s', 'heading_deg', 'seed',
    'max_tension_n', 'static_tension_n', 'dynamic_amplification', 'min_tension_ratio',
    'slack_time_fraction', 'n_jumps', 'free_flight_s', 'min_margin', 'n_events',
    'pass_slack', 'pass_swl', 'operable',
)


# ----------------------------------------------------------------------------------------------
# spec

@dataclass(frozen=True)
class Case:
    """One simulation of the sweep: a design on a sea state with a seed."""

    index: int
    design: str
    hs_m: float
    tp_s: float
    heading_deg: float
    seed: int
    scenario: Mapping[str, Any]       # the full scenario mapping, support included
    duration_s: float
    sample_dt_s: float
    slack_fraction: float
    safe_working_load_n: float

    @property
    def case_id(self) -> str:
        payload = json.dumps({'scenario': self.scenario, 'duration_s': self.duration_s,
                              'sample_dt_s': self.sample_dt_s, 'slack_fraction': self.slack_fraction,
                              'safe_working_load_n': self.safe_working_load_n, 'design': self.design},
                             sort_keys=True, default=str)
        return hashlib.sha256(payload.encode()).hexdigest()[:16]

    def params(self) -> dict[str, Any]:
        return {'case': self.index, 'case_id': self.case_id, 'design': self.design, 'hs_m': self.hs_m,
                'tp_s': self.tp_s, 'heading_deg': self.heading_deg, 'seed': self.seed}


@dataclass(frozen=True)
class SweepSpec:
    name: str
    cases: tuple[Case, ...]
    designs: tuple[str, ...]
    hs_m: tuple[float, ...]
    tp_s: tuple[float, ...]
    headings_deg: tuple[float, ...]
    seeds: tuple[int, ...]
    safe_working_load_n: float
    slack_fraction: float
    source: str = ''
    raw: Mapping[str, Any] = field(default_factory=dict)


def _num(key: str, v: object, *, positive: bool = False, nonneg: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ConfigError(key, v, 'a finite number')
    if positive and v <= 0:
        raise ConfigError(key, v, 'a finite number > 0')
    if nonneg and v < 0:
        raise ConfigError(key, v, 'a finite number >= 0')
    return float(v)


def _num_list(key: str, v: object, **kw: bool) -> tuple[float, ...]:
    items = v if isinstance(v, list) else [v]
    if not items:
        raise ConfigError(key, v, 'a number or a non-empty list of numbers')
    out = tuple(_num(f'{key}[{i}]' if isinstance(v, list) else key, x, **kw) for i, x in enumerate(items))
    if len(set(out)) != len(out):
        raise ConfigError(key, v, 'distinct values')
    return out


def _mapping(key: str, v: object) -> Mapping[str, Any]:
    if v is None:
        return {}
    if not isinstance(v, Mapping):
        raise ConfigError(key, v, 'a mapping')
    return v


def _check_keys(section: str, m: Mapping[str, Any], allowed: set[str]) -> None:
    for k in m:
        if k not in allowed:
            raise ConfigError(f'{section}.{k}', m[k], f'a known key (one of {", ".join(sorted(allowed))})')


def resolve_spec_path(spec: str | Path) -> Path:
    """A spec file path, or the name of a shipped example (``davit_rescue_boat``)."""
    p = Path(spec)
    if not p.exists() and str(spec) in SHIPPED_SPECS:
        return SHIPPED_SPECS[str(spec)]
    return p


def _read_yaml(key: str, path: Path) -> Mapping[str, Any]:
    """The scenario files' reader (UTF-8, nesting, size and YAML 1.2 number rules), one mapping."""
    from .schema import read_yaml_file
    return _mapping(key, read_yaml_file(str(path), key))


def load_sweep_spec(spec: str | Path) -> SweepSpec:
    path = resolve_spec_path(spec)
    return sweep_spec_from_mapping(_read_yaml('sweep', path), base_dir=path.parent, source=str(path))


def sweep_spec_from_mapping(raw: Mapping[str, Any], base_dir: Path | None = None,
                            source: str = '<mapping>') -> SweepSpec:
    """Validate a sweep spec and build (and validate) every case before any runs."""
    from .scenario import scenario_from_mapping  # late: building a scenario imports the physics core

    base_dir = base_dir or Path.cwd()
    raw = copy.deepcopy(dict(raw))
    _check_keys('sweep', raw, SPEC_KEYS)
    name = raw.get('name', 'sweep')
    if not isinstance(name, str):
        raise ConfigError('sweep.name', name, 'a string')
    if ('scenario' in raw) == ('base' in raw):
        raise ConfigError('sweep.scenario', raw.get('scenario'), 'exactly one of sweep.scenario (a file) '
                          'and sweep.base (an inline scenario mapping)')
    if 'scenario' in raw:
        sc = raw['scenario']
        if not isinstance(sc, str):
            raise ConfigError('sweep.scenario', sc, 'a scenario file path')
        sp = Path(sc) if Path(sc).is_absolute() else base_dir / sc
        base = dict(_read_yaml('sweep.scenario', sp))
    else:
        base = dict(_mapping('sweep.base', raw['base']))
    duration = _num('sweep.duration_s', raw.get('duration_s'), positive=True) if 'duration_s' in raw else None
    if duration is None:
        raise ConfigError('sweep.duration_s', None, 'the simulated time per case, s (> 0)')
    sample_dt = _num('sweep.sample_dt_s', raw.get('sample_dt_s', 0.05), positive=True)
    if sample_dt > duration:
        raise ConfigError('sweep.sample_dt_s', sample_dt, f'an interval <= sweep.duration_s ({duration:g})')
    sea = _mapping('sweep.sea', raw.get('sea'))
    _check_keys('sweep.sea', sea, SEA_KEYS)
    if 'hs_m' not in sea or 'tp_s' not in sea:
        raise ConfigError('sweep.sea.hs_m' if 'hs_m' not in sea else 'sweep.sea.tp_s', None,
                          'a number or list of numbers')
    hs = _num_list('sweep.sea.hs_m', sea['hs_m'], nonneg=True)
    tp = _num_list('sweep.sea.tp_s', sea['tp_s'], positive=True)
    heads = _num_list('sweep.sea.heading_deg', sea.get('heading_deg', [180.0]))
    sea_opts: dict[str, Any] = {k: sea[k] for k in ('gamma', 'spreading_exponent', 'lever_arm_m', 'n_frequencies')
                                if k in sea}
    if 'rao_table' in sea:
        table = sea['rao_table']
        if not isinstance(table, str):
            raise ConfigError('sweep.sea.rao_table', table, 'a shipped table name or a CSV path')
        from ..motion.rao import SHIPPED_TABLES
        if table not in SHIPPED_TABLES and not Path(table).is_absolute():
            table = str((base_dir / table).resolve())
        sea_opts['rao_table'] = table
    seeds_raw = raw.get('seeds', [0])
    seeds_list = seeds_raw if isinstance(seeds_raw, list) else [seeds_raw]
    if not seeds_list or any(isinstance(s, bool) or not isinstance(s, int) or s < 0 for s in seeds_list) \
            or len(set(seeds_list)) != len(seeds_list):
        raise ConfigError('sweep.seeds', seeds_raw, 'a list of distinct integers >= 0')
    seeds = tuple(int(s) for s in seeds_list)
    crit = _mapping('sweep.criteria', raw.get('criteria'))
    _check_keys('sweep.criteria', crit, CRITERIA_KEYS)
    slack = _num('sweep.criteria.slack_fraction', crit.get('slack_fraction', 0.1), nonneg=True)
    swl = _num('sweep.criteria.safe_working_load_n', crit.get('safe_working_load_n', math.inf), positive=True) \
        if 'safe_working_load_n' in crit else math.inf
    designs_raw = raw.get('designs', [{'name': 'base'}])
    if not isinstance(designs_raw, list) or not designs_raw:
        raise ConfigError('sweep.designs', designs_raw, 'a non-empty list of {name, set}')
    designs: list[tuple[str, dict[str, Any]]] = []
    for k, d in enumerate(designs_raw):
        d = _mapping(f'sweep.designs[{k}]', d)
        _check_keys(f'sweep.designs[{k}]', d, DESIGN_KEYS)
        dname = d.get('name', f'design{k + 1}')
        if not isinstance(dname, str) or not dname:
            raise ConfigError(f'sweep.designs[{k}].name', dname, 'a non-empty string')
        if dname in [n for n, _ in designs]:
            raise ConfigError(f'sweep.designs[{k}].name', dname, 'a name not used by another design')
        scen = copy.deepcopy(base)
        for dotted, value in _mapping(f'sweep.designs[{k}].set', d.get('set')).items():
            if dotted.split('.')[0] == 'support':
                raise ConfigError(f'sweep.designs[{k}].set.{dotted}', value,
                                  'a scenario key other than support.* (the sweep sets the sea)')
            set_dotted(scen, dotted, copy.deepcopy(value))
        scen.pop('support', None)
        # validate the design itself on a calm sea: errors name the design's key
        try:
            scenario_from_mapping(scen)
        except ConfigError as exc:
            raise ConfigError(f'sweep.designs[{k}] ({dname}): {exc.key}', exc.value, exc.allowed) from None
        designs.append((dname, scen))
    # validate every distinct sea state once (Tp inside the RAO table, ...), before any case runs
    from ..motion.profiles import build_support
    g = base.get('gravity_mps2', 9.81)
    for h in hs:
        for t in tp:
            for hd in heads:
                support = {'profile': 'irregular_sea', 'hs_m': h, 'tp_s': t, 'heading_deg': hd,
                           'seed': seeds[0], **sea_opts}
                try:
                    build_support(support, g)
                except ConfigError as exc:
                    key = exc.key.replace('support.', 'sweep.sea.', 1)
                    raise ConfigError(key, exc.value,
                                      f'{exc.allowed} (sea state Hs {h:g} m, Tp {t:g} s, heading {hd:g} deg)') \
                        from None
    cases: list[Case] = []
    for dname, scen in designs:
        for hd in heads:
            for h in hs:
                for t in tp:
                    for s in seeds:
                        sc = copy.deepcopy(scen)
                        sc['support'] = {'profile': 'irregular_sea', 'hs_m': h, 'tp_s': t, 'heading_deg': hd,
                                         'seed': s, **copy.deepcopy(sea_opts)}
                        cases.append(Case(len(cases), dname, h, t, hd, s, sc, duration, sample_dt, slack, swl))
    return SweepSpec(name, tuple(cases), tuple(n for n, _ in designs), hs, tp, heads, seeds, swl, slack,
                     source, raw)


# ----------------------------------------------------------------------------------------------
# one case

def run_case(case: Case) -> dict[str, Any]:
    """Simulate one case and return its table row (deterministic) plus ``wall_s``."""
    from ..physics.model import EventKind
    from ..physics.simulation import Simulation
    from ..physics.statics import margin_report, static_tensions, taut_at_rest
    from .scenario import scenario_from_mapping

    t_wall = time.perf_counter()
    cfg = scenario_from_mapping(case.scenario)
    sc = cfg.scenario
    geo = sc.geometry
    sim = Simulation(sc, cfg.motion, cfg.settings)
    static = [float(x) for x in static_tensions(geo, sc.mass_kg, sc.gravity_mps2)]
    taut = [geo.names.index(n) for n in taut_at_rest(geo)]
    taut = [i for i in taut if static[i] > 0.0]
    n_steps = max(1, int(round(case.duration_s / case.sample_dt_s)))
    min_ratio = math.inf
    below = 0
    min_margin = math.inf
    n_jumps = 0
    n_events = 0
    flight_start: float | None = None
    flight_s = 0.0
    for k in range(1, n_steps + 1):
        t = case.duration_s * k / n_steps
        snap = sim.advance_to(t)
        for ev in snap.events:
            n_events += 1
            if ev.kind is EventKind.FREE_FLIGHT:
                n_jumps += 1
                flight_start = ev.t_s
            elif ev.kind in (EventKind.IMPACT, EventKind.TAUT) and flight_start is not None:
                flight_s += ev.t_s - flight_start
                flight_start = None
        tens = [s.tension_n for s in snap.strings]
        ratio = min((tens[i] / static[i] for i in taut), default=1.0)
        min_ratio = min(min_ratio, ratio)
        if ratio < case.slack_fraction:
            below += 1
        min_margin = min(min_margin, margin_report(geo, sc.mass_kg, cfg.motion.state(t)).margin)
    if flight_start is not None:
        flight_s += case.duration_s - flight_start
    peaks = sim.peak_tension_n
    max_t = max(peaks.values())
    daf = max((peaks[geo.names[i]] / static[i] for i in taut), default=math.nan)
    pass_slack = below == 0 and n_jumps == 0
    pass_swl = max_t <= case.safe_working_load_n
    row = {**case.params(),
           'max_tension_n': max_t, 'static_tension_n': max(static), 'dynamic_amplification': daf,
           'min_tension_ratio': min_ratio, 'slack_time_fraction': below / n_steps, 'n_jumps': n_jumps,
           'free_flight_s': flight_s, 'min_margin': min_margin, 'n_events': n_events,
           'pass_slack': pass_slack, 'pass_swl': pass_swl, 'operable': pass_slack and pass_swl}
    row['wall_s'] = time.perf_counter() - t_wall
    row['sim_s'] = case.duration_s
    return row


def calibrate_sim_s_per_wall_s(cases: Sequence[Case], budget_s: float = 1.5) -> float:
    """Simulated seconds per wall second of one worker on these cases: a short run (about
    ``budget_s`` of wall time in all) of the first, middle and last case, sampled as the sweep
    samples.  A rough figure for the ETA: the start of a case is not its average."""
    from ..physics.simulation import Simulation
    from .scenario import scenario_from_mapping

    picks = list({id(c): c for c in (cases[0], cases[len(cases) // 2], cases[-1])}.values()) if cases else []
    sim_s = wall_s = 0.0
    for case in picks:
        t0 = time.perf_counter()
        cfg = scenario_from_mapping(case.scenario)
        sim = Simulation(cfg.scenario, cfg.motion, cfg.settings)
        n_steps = max(1, int(round(case.duration_s / case.sample_dt_s)))
        t = 0.0
        for k in range(1, n_steps + 1):
            t = case.duration_s * k / n_steps
            sim.advance_to(t)
            if time.perf_counter() - t0 > budget_s / len(picks):
                break
        sim_s += t
        wall_s += time.perf_counter() - t0
    return sim_s / wall_s if wall_s > 0.0 else math.nan


def _duration_text(seconds: float) -> str:
    if not math.isfinite(seconds):
        return 'unknown'
    if seconds < 90.0:
        return f'{seconds:.0f} s'
    if seconds < 5400.0:
        return f'{seconds / 60.0:.0f} min'
    return f'{seconds / 3600.0:.1f} h'


def run_case_safe(case: Case) -> dict[str, Any]:
    """``run_case``, with any exception turned into a failure record (so one case cannot stop others)."""
    try:
        return {'ok': True, 'row': run_case(case)}
    except Exception as exc:  # noqa: BLE001 - reported with the case's parameters
        return {'ok': False, 'params': case.params(), 'error': f'{type(exc).__name__}: {exc}'}


# ----------------------------------------------------------------------------------------------
# executors

class Progress:
    """A one-line progress bar on a stream (stderr by default)."""

    def __init__(self, total: int, done: int = 0, stream: Any = None, enabled: bool = True) -> None:
        self.total, self.done, self.failed = total, done, 0
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        self.t0 = time.perf_counter()
        self.start_done = done
        self._tty = bool(getattr(self.stream, 'isatty', lambda: False)())
        self._draw(force=True)

    def update(self, ok: bool) -> None:
        self.done += 1
        if not ok:
            self.failed += 1
        self._draw()

    def _draw(self, force: bool = False) -> None:
        if not self.enabled:
            return
        n = max(self.total, 1)
        width = 30
        fill = int(width * self.done / n)
        rate_n = self.done - self.start_done
        el = time.perf_counter() - self.t0
        eta = (self.total - self.done) * el / rate_n if rate_n else math.nan
        line = (f'[{"#" * fill}{"-" * (width - fill)}] {self.done}/{self.total} cases'
                f'{f", {self.failed} failed" if self.failed else ""}'
                f'{f", ETA {eta:.0f} s" if math.isfinite(eta) else ""}')
        if self._tty:
            self.stream.write('\r' + line + ('\n' if self.done >= self.total else ''))
        elif force or self.done >= self.total or self.done % max(1, n // 20) == 0:
            self.stream.write(line + '\n')
        self.stream.flush()


def _ignore_sigint() -> None:
    """Pool worker initializer: Ctrl-C (SIGINT to the whole process group) is the parent's to handle."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _local_map(cases: Sequence[Any], workers: int, on_result: Callable[[Any], None],
               run: Callable[[Any], Any] = run_case_safe) -> None:
    """Run ``cases`` on ``workers`` processes (``run`` of each: a picklable function), ``on_result``
    for each result as it finishes.

    On Ctrl-C every result already finished is handed to ``on_result`` first, then the workers are
    terminated (cases still running are lost and rerun on the next run) and KeyboardInterrupt is
    raised: the parent is free in well under a second, whatever the cases cost.

    While the pool runs, SIGINT (in the main thread) only sets a flag that the loop polls every
    ``_POLL_S``: a KeyboardInterrupt raised asynchronously inside the pool's own lock code (its
    result iterator's condition, ``terminate()``) can leave a lock held and the parent hung for
    ever -- seen once in CI, 2026-12-25. So the interrupt is raised here, after ``terminate()``."""
    if workers <= 1:
        for c in cases:
            on_result(run(c))
        return
    with _sigint_as_flag() as flag:
        interrupted = flag if flag is not None else threading.Event()
        with multiprocessing.Pool(min(workers, len(cases)) or 1, initializer=_ignore_sigint) as pool:
            results = pool.imap_unordered(run, cases, chunksize=1)
            while not interrupted.is_set():
                try:
                    res = results.next(timeout=_POLL_S)
                except multiprocessing.TimeoutError:
                    continue
                except StopIteration:
                    break
                try:
                    on_result(res)
                except KeyboardInterrupt:  # a SIGINT held back while the result was written (_sigint_deferred)
                    interrupted.set()
            if interrupted.is_set():
                while True:  # keep what finished while the interrupt arrived
                    try:
                        res = results.next(timeout=0.0)
                    except (StopIteration, multiprocessing.TimeoutError):
                        break
                    with contextlib.suppress(KeyboardInterrupt):
                        on_result(res)
            pool.terminate()  # (leaving the with block would too: Pool.__exit__ is terminate())
    if interrupted.is_set():
        raise KeyboardInterrupt


#: How often the pool's parent looks at the Ctrl-C flag while it waits for a result (s).
_POLL_S = 0.05


def _dask_map(cases: Sequence[Case], scheduler: Any, on_result: Callable[[dict[str, Any]], None]) -> None:
    try:
        from distributed import Client, as_completed
    except ImportError:  # pragma: no cover - depends on the install
        raise ConfigError('--scheduler', scheduler, "dask distributed installed (pip install 'dask[distributed]')") \
            from None
    own = not isinstance(scheduler, Client)
    client = Client(scheduler) if own else scheduler  # type: ignore[no-untyped-call]
    try:
        futures = [client.submit(run_case_safe, c, pure=False) for c in cases]
        handed: set[int] = set()
        try:
            for f in as_completed(futures):  # type: ignore[no-untyped-call]
                handed.add(id(f))
                on_result(f.result())
        except BaseException:
            for f in futures:  # keep what finished while the interrupt arrived
                if id(f) not in handed and f.done() and f.status == 'finished':
                    handed.add(id(f))
                    on_result(f.result())
            client.cancel(futures)
            raise
    finally:
        if own:
            client.close()


# ----------------------------------------------------------------------------------------------
# the sweep

@dataclass
class SweepResult:
    rows: list[dict[str, Any]]
    failures: list[dict[str, Any]]
    computed: int
    reused: int
    out_dir: Path
    wall_s: float
    sim_s_computed: float


def _read_jsonl(path: Path) -> list[dict[str, Any]]:
    if not path.exists():
        return []
    out = []
    for line in path.read_text(encoding='utf-8').splitlines():
        line = line.strip()
        if not line:
            continue
        try:
            out.append(json.loads(line))
        except json.JSONDecodeError:
            continue  # a line cut by an interruption: that case is recomputed
    return out


def _append_jsonl(path: Path, obj: Mapping[str, Any]) -> None:
    with path.open('a', encoding='utf-8') as f:
        f.write(json.dumps(obj, sort_keys=True) + '\n')
        f.flush()
        os.fsync(f.fileno())


@contextlib.contextmanager
def _sigint_as_flag() -> Iterator[threading.Event | None]:
    """Inside the block a SIGINT only sets the Event yielded; the handler before is put back after it
    (Python's own where that one was not installed from Python: ``signal.signal`` answers None then).
    Main thread only; elsewhere (no signal arrives there) None and a no-op."""
    if threading.current_thread() is not threading.main_thread():
        yield None
        return
    flag = threading.Event()
    previous = signal.signal(signal.SIGINT, lambda signum, frame: flag.set())
    try:
        yield flag
    finally:
        signal.signal(signal.SIGINT, previous if previous is not None else signal.default_int_handler)


@contextlib.contextmanager
def _sigint_deferred() -> Iterator[None]:
    """Inside the block a SIGINT is held back and raised as KeyboardInterrupt when it ends, so that
    Ctrl-C never cuts a result line or its count (main thread only; elsewhere a no-op)."""
    with _sigint_as_flag() as flag:
        yield
    if flag is not None and flag.is_set():
        raise KeyboardInterrupt


def run_sweep(spec: SweepSpec, out_dir: str | Path, *, workers: int | None = None, scheduler: Any = None,
              progress: bool = True, progress_stream: Any = None) -> SweepResult:
    """Run every case not already in ``OUT/cases.jsonl``; write the table and the heat map."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cases_path, fail_path = out / 'cases.jsonl', out / 'failures.jsonl'
    done_by_id = {r['case_id']: r for r in _read_jsonl(cases_path) if 'case_id' in r}
    if cases_path.exists():
        # drop a line cut by an interruption, so that appends start on a fresh line
        tmp = cases_path.with_suffix('.jsonl.tmp')
        tmp.write_text(''.join(json.dumps(r, sort_keys=True) + '\n' for r in done_by_id.values()),
                       encoding='utf-8')
        os.replace(tmp, cases_path)
    todo = [c for c in spec.cases if c.case_id not in done_by_id]
    reused = len(spec.cases) - len(todo)
    n_workers = workers if workers is not None else (os.cpu_count() or 1)
    stream = progress_stream or sys.stderr
    print(sweep_plan(spec, todo, reused, n_workers, scheduler, list(done_by_id.values()), cases_path),
          file=stream, flush=True)
    failures: list[dict[str, Any]] = []
    bar = Progress(len(spec.cases), reused, progress_stream, progress)
    computed = 0
    sim_s = 0.0
    t0 = time.perf_counter()

    def on_result(res: dict[str, Any]) -> None:
        with _sigint_deferred():  # a Ctrl-C here waits until the case is written and counted
            _record(res)

    def _record(res: dict[str, Any]) -> None:
        nonlocal computed, sim_s
        if res['ok']:
            row = res['row']
            _append_jsonl(cases_path, row)
            done_by_id[row['case_id']] = row
            computed += 1
            sim_s += row['sim_s']
        else:
            rec = {**res['params'], 'error': res['error']}
            failures.append(rec)
            _append_jsonl(fail_path, rec)
            print(f'case {rec["case"]} failed ({rec["design"]}, Hs {rec["hs_m"]:g} m, Tp {rec["tp_s"]:g} s, '
                  f'heading {rec["heading_deg"]:g} deg, seed {rec["seed"]}): {rec["error"]}',
                  file=progress_stream or sys.stderr)
        bar.update(res['ok'])

    try:
        if scheduler is not None:
            _dask_map(todo, scheduler, on_result)
        else:
            _local_map(todo, n_workers, on_result)
    except KeyboardInterrupt:
        print(f'\ninterrupted: {reused + computed} of {len(spec.cases)} cases are done and kept in {cases_path} '
              f'({computed} finished in this run); the same command resumes from there', file=stream, flush=True)
        raise
    rows = [done_by_id[c.case_id] for c in spec.cases if c.case_id in done_by_id]
    write_table(rows, out)
    if rows:
        write_heat_map(spec, rows, out / 'operability.png')
    return SweepResult(rows, failures, computed, reused, out, time.perf_counter() - t0, sim_s)


def sweep_plan(spec: SweepSpec, todo: Sequence[Case], reused: int, workers: int, scheduler: Any,
               done_rows: Sequence[Mapping[str, Any]], cases_path: Path) -> str:
    """The line printed before a sweep starts: its case count, simulated time and an ETA.

    The rate comes from the finished cases of an earlier run in ``cases.jsonl`` when there are
    some (their simulated and wall seconds), else from a short calibration run of a few cases."""
    sim_total_s = sum(c.duration_s for c in todo)
    head = (f'sweep {spec.name}: {len(spec.cases)} cases of {spec.cases[0].duration_s:g} s simulated'
            if spec.cases else f'sweep {spec.name}: no cases')
    if reused:
        head += f', {reused} already done in {cases_path}'
    if not todo:
        return head + '; nothing to run'
    head += f'; {len(todo)} to run ({_duration_text(sim_total_s)} of simulated time)'
    done_sim = sum(float(r.get('sim_s', 0.0)) for r in done_rows)
    done_wall = sum(float(r.get('wall_s', 0.0)) for r in done_rows)
    if done_sim > 0.0 and done_wall > 0.0:
        rate, source = done_sim / done_wall, 'from the finished cases'
    else:
        rate, source = calibrate_sim_s_per_wall_s(todo), 'from a short calibration run'
    if scheduler is not None:
        return head + f'; about {rate:.1f} simulated s per wall s per worker ({source}) on the Dask scheduler'
    parallel = max(1, min(workers, len(todo), os.cpu_count() or 1))
    eta = sim_total_s / (rate * parallel) if rate > 0.0 else math.inf
    return (head + f'; estimated wall time about {_duration_text(eta)} on {parallel} worker'
            f'{"s" if parallel > 1 else ""} ({rate:.1f} simulated s per wall s per worker, {source}; '
            'Ctrl-C keeps the finished cases, the same command resumes)')


def table_rows(rows: Iterable[Mapping[str, Any]]) -> list[dict[str, Any]]:
    return [{k: r[k] for k in COLUMNS} for r in rows]


def write_table(rows: Sequence[Mapping[str, Any]], out: Path) -> None:
    """``results.csv`` (repr floats: exact) and ``results.parquet`` in case order."""
    rows_t = table_rows(rows)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator='\n')
    w.writerow(COLUMNS)
    for r in rows_t:
        w.writerow([repr(r[k]) if isinstance(r[k], float) else r[k] for k in COLUMNS])
    (out / 'results.csv').write_text(buf.getvalue(), encoding='utf-8')
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError as exc:  # pragma: no cover - depends on the install
        # (pyarrow >= 26 installed beside numpy 1.x raises ImportError too: its message says so)
        raise MultistringError(f'results.parquet needs pyarrow (pip install pyarrow): {exc}; results.csv was '
                               'written') from None
    types = {'case': pa.int64(), 'case_id': pa.string(), 'design': pa.string(), 'seed': pa.int64(),
             'n_jumps': pa.int64(), 'n_events': pa.int64(), 'pass_slack': pa.bool_(), 'pass_swl': pa.bool_(),
             'operable': pa.bool_()}
    schema = pa.schema([(k, types.get(k, pa.float64())) for k in COLUMNS])
    table = pa.Table.from_pylist(rows_t, schema=schema)
    pq.write_table(table, out / 'results.parquet')


def write_heat_map(spec: SweepSpec, rows: Sequence[Mapping[str, Any]], path: Path) -> None:
    """Operability over Hs x Tp, one panel per design and heading: fraction of seeds passing."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    import numpy as np

    panels = [(d, h) for d in spec.designs for h in spec.headings_deg]
    ncol = min(3, len(panels))
    nrow = math.ceil(len(panels) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol + 1.0, 3.6 * nrow + 0.6), squeeze=False,
                             layout='constrained')
    hs, tp = list(spec.hs_m), list(spec.tp_s)
    for ax, (d, h) in zip(axes.flat, panels, strict=False):
        grid = np.full((len(hs), len(tp)), np.nan)
        label: dict[tuple[int, int], str] = {}
        for i, H in enumerate(hs):
            for j, T in enumerate(tp):
                sel = [r for r in rows if r['design'] == d and r['heading_deg'] == h and r['hs_m'] == H
                       and r['tp_s'] == T]
                if not sel:
                    label[i, j] = 'n/a'  # failed or not run: see failures.jsonl
                else:
                    grid[i, j] = sum(bool(r['operable']) for r in sel) / len(sel)
                    # which criterion fails (in any seed): S slack sling, W safe working load
                    why = ('S' if any(not r['pass_slack'] for r in sel) else '') + \
                          ('W' if any(not r['pass_swl'] for r in sel) else '')
                    label[i, j] = 'ok' if not why else (why if grid[i, j] == 0.0 else f'{grid[i, j]:.2g} {why}')
        im = ax.imshow(grid, origin='lower', cmap='RdYlGn', vmin=0.0, vmax=1.0, aspect='auto')
        ax.set_xticks(range(len(tp)), [f'{t:g}' for t in tp])
        ax.set_yticks(range(len(hs)), [f'{x:g}' for x in hs])
        ax.set_xlabel('Tp, s')
        ax.set_ylabel('Hs, m')
        ax.set_title(f'{d}, heading {h:g} deg', fontsize=9)
        for (i, j), text in label.items():
            ax.text(j, i, text, ha='center', va='center', fontsize=7)
    for ax in list(axes.flat)[len(panels):]:
        ax.axis('off')
    swl = f'SWL {spec.safe_working_load_n:g} N' if math.isfinite(spec.safe_working_load_n) else 'no SWL'
    fig.suptitle(f'{spec.name}: operable fraction of seeds\nS: fails slack sling (>= {spec.slack_fraction:g} '
                 f'static, no jump); W: fails {swl}; n/a: failed', fontsize=9)
    fig.colorbar(im, ax=axes.ravel().tolist(), shrink=0.8, label='operable fraction')
    fig.savefig(path, dpi=110)
    plt.close(fig)
