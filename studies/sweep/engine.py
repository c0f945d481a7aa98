"""The client side of a sweep: validate, open the output folder, connect to
Dask (:mod:`.cluster`: a LocalCluster by default, or a scheduler by address),
keep a bounded number of batches in flight, write rows as they come back,
show progress, and at the end write the sorted table, the influence ranking
and the figures.

An interruption (Ctrl-C, SIGTERM: :mod:`dualsteer.runtime.interrupt`) stops
submitting, writes what has come back and closes the cluster (bounded in
time); ``resume=True`` later runs only the runs that have no row.  The folder
is opened (manifest and design written) and each part written without
interruption, so that an interrupted sweep leaves either nothing or a folder
that ``--resume`` continues.
"""
from __future__ import annotations

import contextlib
import json
import logging
import math
import sys
import time
from collections import Counter, deque
from dataclasses import dataclass, field
from pathlib import Path

from dualsteer.runtime.errors import InputError, shown
from dualsteer.runtime.files import RUN_MARKER, read_json, run_marker
from dualsteer.runtime.interrupt import deferred, stop_on_signals
from dualsteer.runtime.model import Model

from . import runner
from .cluster import LOCAL_CLUSTER_CONFIG, connect  # noqa: F401  (LOCAL_CLUSTER_CONFIG: for the tests)
from .design import Design, build_design
from .spec import SweepError, SweepSpec, load_sweep, max_local_workers
from .store import MANIFEST, RUNS, SweepStore, folder_state, read_rows, row_schema

TASK_SECONDS = 1.0           # runs_per_task "auto": tasks of about this long (Dask costs ms of CPU per task)
MAX_RUNS_PER_TASK = 32
THREADS_SECONDS = 2.0        # how often the number of worker threads is asked again


def _require_dask():
    try:
        import distributed  # noqa: F401
        import pyarrow  # noqa: F401
    except ImportError as exc:
        raise ImportError(f"sweeps need dask.distributed and pyarrow ({exc}): "
                          "pip install 'dualsteer[sweep]'") from None


@dataclass
class Progress:
    """tqdm bar of runs done / failed, rate and time left; made when the runs
    start (the cluster start and the model loading do not count in the rate)."""
    total: int
    initial: int
    failed: int
    enabled: bool
    label: str
    bar: object = field(default=None, repr=False)

    def __enter__(self):
        return self

    def note(self, text: str):
        if self.enabled and self.bar is None:
            print(f"{self.label}: {text}", file=sys.stderr, flush=True)

    def start(self):
        if self.enabled and self.bar is None:
            from tqdm import tqdm
            self.bar = tqdm(total=self.total, initial=self.initial, unit="run", desc=self.label,
                            file=sys.stderr, dynamic_ncols=True, smoothing=0.05)
            self.bar.set_postfix(failed=self.failed, refresh=False)

    def update(self, n: int, failed: int):
        self.failed += failed
        if self.bar is not None:
            if failed:
                self.bar.set_postfix(failed=self.failed, refresh=False)
            self.bar.update(n)

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.close()
        return False


def _run_info(design: Design, r: int) -> dict:
    run = design.run(r)
    return {"run": r, "point": run.point, "scenario": design.scenarios[run.scenario], **run.changes}


def _failed(r: int, error: str) -> dict:
    return {"run": r, "series": None,
            "row": {"status": "failed", "error": error, "simulated_time": float("nan"), "steps": -1,
                    "wall_time": float("nan"), "worker": ""}}


def execute(client, plan: runner.Plan, design: Design, store: SweepStore, todo: list[int],
            runs_per_task: int | None, progress: Progress) -> dict:
    """Run ``todo`` on the cluster; rows go to ``store`` as they come back."""
    from distributed import as_completed

    stats = {"warm": [], "tasks": 0}
    tic = time.perf_counter()
    # the plan as a task's result: sent once, fetched once by each worker, and made
    # again by the scheduler if every worker holding it dies
    plan_future = client.submit(runner.identity, plan, pure=False, key=f"dualsteer-plan-{plan.key}")
    stats["warm"] = _warm(client, plan, plan_future, len(todo), progress)
    stats["warm_seconds"] = time.perf_counter() - tic
    cpu0 = _cpu(client)
    tic = time.perf_counter()
    progress.start()

    queue = deque(todo)
    single = deque()                        # runs of a batch whose worker died: one per task
    deaths = Counter()
    inflight = {}
    done_seconds, done_runs = 0.0, 0
    k = runs_per_task or 1
    results = as_completed()

    seen = [0, -math.inf]                   # worker threads, when last asked

    def threads() -> int:
        """Worker threads of the cluster: asked again at most every THREADS_SECONDS
        (workers may join or leave), not at each submission (a scheduler round trip)."""
        now = time.monotonic()
        if now - seen[1] >= THREADS_SECONDS:
            seen[:] = [max(1, sum(client.nthreads().values())), now]
        return seen[0]

    def submit():
        n = threads()
        window = 2 * n
        while (single or queue) and len(inflight) < window:
            if single:
                batch = [single.popleft()]
            else:
                size = k
                if runs_per_task is None and n > 1:     # small tasks near the end keep every worker busy
                    size = max(1, min(k, -(-len(queue) // window)))     # (one thread: nobody to wait for)
                batch = [queue.popleft() for _ in range(min(size, len(queue)))]
            fut = client.submit(runner.run_batch, plan_future, [design.run(r) for r in batch], pure=False,
                                key=f"dualsteer-{plan.key}-{batch[0]}-{stats['tasks']}")
            stats["tasks"] += 1
            inflight[fut] = batch
            results.add(fut)

    submit()
    try:
        for fut in results:
            batch = inflight.pop(fut)
            try:
                outcomes = fut.result()
            except Exception as exc:        # noqa: BLE001 - a worker died, or Dask could not run the task
                outcomes = _after_failure(exc, batch, single, deaths)
                if outcomes is None:        # to be run again
                    submit()
                    continue
            failed, seconds, timed = _store(store, design, outcomes)
            done_seconds, done_runs = done_seconds + seconds, done_runs + timed
            progress.update(len(outcomes), failed)
            if runs_per_task is None and done_runs:
                k = max(1, min(MAX_RUNS_PER_TASK, round(TASK_SECONDS / max(done_seconds / done_runs, 1e-3))))
            submit()
    finally:
        with deferred():
            if inflight:
                with contextlib.suppress(Exception):
                    client.cancel(list(inflight))
            store.flush()
    stats["run_seconds"] = time.perf_counter() - tic       # first submission to last row written
    cpu1 = _cpu(client)
    stats["cpu_seconds"] = {"client": cpu1["client"] - cpu0["client"],
                            "workers": sum(cpu1["workers"][w] - c for w, c in cpu0["workers"].items()
                                           if w in cpu1["workers"])}
    return stats


def _warm(client, plan: runner.Plan, plan_future, n_runs: int, progress: Progress) -> list:
    """Load the plan's models on every worker (one compiles first when numba's cache
    is empty, the others then load it); what each worker's warm-up returned."""
    workers = list(client.scheduler_info()["workers"])
    progress.note(f"{n_runs} runs to do on {len(workers)} workers; loading the model on each")
    first_use = plan.backend == "numba" and any(
        not Model.load(sc.model).numba_is_compiled() for sc in plan.scenarios)
    if first_use:
        progress.note("compiling the numba code on first use (15-30 s per model; cached afterwards)")
    warm = []
    for i, w in enumerate(workers):
        warm.append(client.submit(runner.warm, plan_future, workers=[w], allow_other_workers=True,
                                  pure=False, key=f"dualsteer-warm-{plan.key}-{i}"))
        if first_use and i == 0:           # one worker compiles, the others then load the cache
            warm[0].result()
    return [f.result() for f in warm]


def _after_failure(exc: Exception, batch: list[int], single: deque, deaths: Counter) -> list[dict] | None:
    """The outcome of a task that raised: None when its runs are to be run again (one
    per task, in ``single``), else the failed run's row."""
    if len(batch) > 1:
        single.extend(batch)    # one run per task: find the run that fails
        return None
    r = batch[0]
    deaths[r] += 1
    killed = type(exc).__name__ == "KilledWorker"
    if killed and deaths[r] < 2:
        # Dask blames every task a dying worker held; give this one a second chance alone
        single.append(r)
        return None
    text = " ".join(str(exc).split())[:300]
    why = (f"the worker process died running it ({type(exc).__name__}: {text})" if killed
           else f"Dask could not run it ({type(exc).__name__}: {text})")
    return [_failed(r, why)]


def _store(store: SweepStore, design: Design, outcomes: list[dict]) -> tuple[int, float, int]:
    """Add the outcomes' rows to the store (flushed when due); the number that did not
    complete, and the wall time and number of those that report one."""
    failed, seconds, timed = 0, 0.0, 0
    with deferred():
        for o in outcomes:
            store.add(_run_info(design, o["run"]), o)
            failed += o["row"]["status"] != "complete"
            if math.isfinite(o["row"].get("wall_time", float("nan"))):
                seconds += o["row"]["wall_time"]
                timed += 1
        if store.due():
            store.flush()
    return failed, seconds, timed


def _cpu(client) -> dict:
    """CPU seconds so far of this process (client, and the scheduler of a LocalCluster) and of each worker."""
    found = client.run(runner.cpu_seconds, on_error="return")
    return {"client": time.process_time(), "workers": {w: c for w, c in found.items() if isinstance(c, float)}}


class _QuietLogs:
    """After an interruption, closing the cluster mid-work makes Dask log
    errors about lost connections and data: expected, and not the user's news.
    Pushed onto the exit stack after the cluster, so it acts before the cluster closes."""

    def __init__(self):
        self.old = {}

    def on_exit(self, exc_type, exc, tb):
        if exc_type is not None and issubclass(exc_type, KeyboardInterrupt):
            for name in ("distributed", "asyncio", "tornado"):
                lg = logging.getLogger(name)
                self.old.setdefault(name, lg.level)
                lg.setLevel(logging.CRITICAL + 1)
        return False

    def restore(self):
        for name, level in self.old.items():
            logging.getLogger(name).setLevel(level)
        self.old = {}


def _manifest(spec: SweepSpec, design: Design, columns: list[str]) -> dict:
    from dualsteer import __version__
    return {RUN_MARKER: run_marker("sweep"), "name": spec.name, "description": spec.description,
            "digest": spec.digest,
            "sweep_file": str(spec.path) if spec.path else None, "dualsteer": __version__,
            "created": time.strftime("%Y-%m-%dT%H:%M:%S"), "backend": spec.backend,
            "method": spec.vary.method, "runs": design.n_runs, "points": design.n_points,
            "scenarios": list(design.scenarios), "varied": list(design.keys),
            "tied": {k: list(v) for k, v in design.tied.items()}, "fixed": spec.fixed,
            "saltelli": design.saltelli, "results": columns, "keep": list(spec.results.keep),
            "units": spec.units(), "table": spec.table}


def sweep(spec, out=None, *, scheduler: str | None = None, workers: int | None = None,
          resume: bool = False, progress: bool = True, plots: bool = True, security=None) -> SweepResult:
    """Run a sweep: ``spec`` is a sweep file (TOML) or a table with its keys.
    Results go to ``out`` (default ``results/<name>``) as runs finish; on a
    LocalCluster of ``workers`` processes (default: one per core), or on the
    Dask scheduler at ``scheduler`` ("tcp://host:port", or "tls://host:port"
    with ``security``, a :class:`distributed.security.Security`; default:
    Dask's TLS configuration).  ``resume=True`` continues an interrupted sweep
    in ``out`` (or returns a finished one).  Bad input raises
    :class:`~dualsteer.runtime.errors.InputError` before anything is written."""
    _require_dask()
    if not isinstance(spec, SweepSpec):
        spec = load_sweep(spec)
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise SweepError(f"--workers: must be an integer >= 1, got {shown(workers)}")
    if workers is not None and workers > max_local_workers():
        raise SweepError(f"--workers: at most {max_local_workers()} worker processes on this machine "
                         f"(4 per core), got {workers}")
    for name, value in (("resume", resume), ("progress", progress), ("plots", plots)):
        if not isinstance(value, bool):
            raise SweepError(f"sweep: {name} must be True or False, got {shown(value)}")
    if out is not None and not isinstance(out, (str, Path)):
        raise SweepError(f"--out: a folder name, got {shown(out)}")
    if scheduler is not None and not isinstance(scheduler, str):
        raise SweepError(f"--scheduler: an address tcp://HOST:PORT or tls://HOST:PORT, got {shown(scheduler)}")
    out = Path(out) if out is not None else Path("results") / spec.name
    state = folder_state(out, spec.digest, resume, spec.files())
    design = build_design(spec)
    columns = spec.results.columns()
    schema = row_schema(design.columns, columns, spec.units())
    tic = time.perf_counter()

    # connect before writing anything: a wrong --scheduler leaves no folder behind
    interrupted = None
    quiet = _QuietLogs()
    stack = contextlib.ExitStack()
    try:
        with stack:
            stack.enter_context(stop_on_signals())
            if state == "new":
                client = stack.enter_context(connect(scheduler, workers or spec.execution.workers, security))
                stack.push(quiet.on_exit)
            with deferred():          # the manifest and the design whole, or no folder: --resume works
                store = SweepStore.open(out, _manifest(spec, design, columns), design.table(), schema,
                                        list(spec.results.keep), spec.execution.flush_seconds, state)
            stack.callback(store.close)
            todo = [r for r in range(design.n_runs) if r not in store.done]
            failed = store.counts.get("incomplete", 0) + store.counts.get("failed", 0)
            bar = stack.enter_context(Progress(design.n_runs, len(store.done), failed, progress, spec.name))
            if todo:
                if state != "new":
                    client = stack.enter_context(connect(scheduler, workers or spec.execution.workers,
                                                         security))
                    stack.push(quiet.on_exit)
                stats = execute(client, runner.Plan.of(spec), design, store, todo,
                                spec.execution.runs_per_task, bar)
            else:
                stats = {}
            with deferred():
                store.finalize()
    except KeyboardInterrupt as exc:       # Ctrl-C, or SIGTERM (Interrupted); the stack closed the cluster
        interrupted = exc
    finally:
        quiet.restore()
    if interrupted is not None:
        raise interrupted
    res = SweepResult(out)
    if stats or not (out / "summary.json").exists():       # a finished sweep resumed: already written
        res.write_summary(plots=plots, wall=time.perf_counter() - tic, stats=stats)
    return res


def resumable(out) -> bool:
    """Whether ``out`` holds a sweep that ``resume=True`` continues (its manifest)."""
    return (Path(out) / MANIFEST).is_file()


class SweepResult:
    """A sweep folder read back: ``runs`` (pandas DataFrame, one row per run),
    ``series()`` (kept channels, long format), ``influence`` (ranking) and
    ``figures()``."""

    def __init__(self, path):
        self.path = Path(path)
        if not (self.path / MANIFEST).is_file():
            raise InputError(f"{self.path}: not a sweep folder (no {MANIFEST})")
        self.manifest = read_json(self.path / MANIFEST)
        if not isinstance(self.manifest, dict) or not {"name", "units", "runs", "varied"} <= set(self.manifest):
            raise InputError(f"{self.path / MANIFEST}: not the manifest of a sweep")
        self.name = self.manifest["name"]
        self.units = self.manifest["units"]
        self._runs = None

    def __repr__(self) -> str:
        c = self.counts
        return (f"SweepResult({str(self.path)!r}: {c['runs']} runs, {c['complete']} complete, "
                f"{c['incomplete']} incomplete, {c['failed']} failed)")

    @property
    def keys(self) -> list[str]:
        return list(self.manifest["varied"])

    @property
    def results(self) -> list[str]:
        return list(self.manifest["results"])

    @property
    def runs(self):
        """One row per run (pandas): run, point, scenario, the parameter values, status,
        error, simulated_time, steps, wall_time, worker and the results.  Units:
        ``.attrs["units"]``."""
        if self._runs is None:
            final = self.path / RUNS
            if final.exists():
                import pyarrow.parquet as pq
                table = pq.read_table(final)
            else:
                table = read_rows(self.path)
            self._runs = table.to_pandas()
            self._runs.attrs["units"] = dict(self.units)
        return self._runs

    @property
    def counts(self) -> dict:
        runs = self.runs
        status = runs["status"].value_counts().to_dict() if len(runs) else {}
        return {"runs": int(self.manifest["runs"]), "finished": int(len(runs)),
                **{s: int(status.get(s, 0)) for s in ("complete", "incomplete", "failed")}}

    def series(self, channels=None, scenario: str | None = None, runs=None):
        """The kept time series (pandas, long format: scenario, run, t, channels)."""
        import pandas as pd
        import pyarrow.dataset as ds_

        folder = self.path / "series"
        keep = list(self.manifest["keep"])
        if not keep or not folder.exists():
            return pd.DataFrame(columns=["scenario", "run", "t"])
        channels = keep if channels is None else list(channels)
        for c in channels:
            if c not in keep:
                raise InputError(f"{self.path}: channel {shown(c)} was not kept (kept: {', '.join(keep)})")
        dataset = ds_.dataset(folder, format="parquet", partitioning="hive")
        flt = None
        if scenario is not None:
            flt = ds_.field("scenario") == scenario
        if runs is not None:
            cond = ds_.field("run").isin(list(runs))
            flt = cond if flt is None else flt & cond
        frame = dataset.to_table(columns=["scenario", "run", "t", *channels], filter=flt).to_pandas()
        frame["scenario"] = frame["scenario"].astype(str)
        return frame.sort_values(["scenario", "run", "t"], kind="stable").reset_index(drop=True)

    @property
    def influence(self):
        """Influence of each varied parameter on each result, per scenario (pandas)."""
        import pandas as pd

        from .analysis import COLUMNS, influence
        rows = influence(self.runs, self.keys, self.results, self.manifest.get("saltelli"))
        return pd.DataFrame(rows, columns=COLUMNS)

    def figures(self):
        """The summary figures (``.save(folder)`` writes PNGs)."""
        from .figures import sweep_figures
        keep = list(self.manifest["keep"])
        series = self.series() if keep else None
        return sweep_figures(self.runs, series, self.keys, self.results, keep, self.units,
                             self.influence.to_dict("records"))

    def ranking(self, top: int = 3) -> list[str]:
        from .analysis import ranking_text
        return ranking_text(self.influence.to_dict("records"), top)

    def write_summary(self, plots: bool = True, wall: float | None = None, stats: dict | None = None) -> None:
        """influence.csv, summary.json and (``plots``) the PNG figures into the folder."""
        from .store import _atomic_text
        infl = self.influence
        _atomic_text(infl.to_csv(index=False), self.path / "influence.csv")
        stats = stats or {}
        summary = {"name": self.name, "counts": self.counts, "wall_time": wall,
                   "warm_seconds": stats.get("warm_seconds"), "run_seconds": stats.get("run_seconds"),
                   "cpu_seconds": stats.get("cpu_seconds"),
                   "tasks": stats.get("tasks"), "workers": stats.get("warm"), "ranking": self.ranking()}
        _atomic_text(json.dumps(summary, indent=1, default=str) + "\n", self.path / "summary.json")
        if plots:
            from dualsteer.runtime.viewing import save_figure as save
            for name, fig in self.figures().items():
                save(fig, self.path / f"{name}.png")


def open_sweep(path) -> SweepResult:
    """Read back a sweep folder written by ``dualsteer sweep`` / :func:`sweep`."""
    return SweepResult(path)
