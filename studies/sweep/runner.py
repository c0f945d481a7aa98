"""What a Dask worker does: prepare a sweep's plan once (load the compiled
model of each scenario: the numba module from its on-disk cache, or the CasADi
module), then run batches of runs with it.  A run that raises or whose solver
fails comes back as a row with its status and error; it never stops the batch.

The plan is sent to each worker once; the prepared state is kept
per process, keyed by the sweep's digest, so later batches (and later sweeps
of the same model on a long-lived cluster) reuse it.
"""
from __future__ import annotations

import os
import socket
import time
from collections import Counter
from dataclasses import dataclass, replace

import numpy as np
from dualsteer.runtime.files import ParameterSet, Scenario
from dualsteer.runtime.model import Model
from dualsteer.runtime.simulation import simulate

from .design import Run
from .metrics import front_axle_path, run_results

LOADS: Counter = Counter()          # (model, backend) -> times its module was loaded in this process
RUNS: Counter = Counter()           # sweep digest -> runs done in this process
_MODULES: dict = {}
_PREPARED: dict = {}
_WARMED: set = set()
_KEEP_PREPARED = 4                  # sweeps whose prepared state a long-lived worker keeps


@dataclass(frozen=True)
class Plan:
    """Everything a worker needs, with the files already read (a worker on
    another machine needs the installed package, not the sweep's files)."""
    key: str
    backend: str
    scenarios: tuple[Scenario, ...]
    params: tuple[ParameterSet, ...]
    metrics: tuple[str, ...]
    channels: dict
    keep: tuple[str, ...]
    reference: dict                 # scenario name -> "nominal" | (N, 2) array

    @classmethod
    def of(cls, spec) -> Plan:
        return cls(spec.digest, spec.backend, tuple(e.scenario for e in spec.scenarios),
                   tuple(e.params for e in spec.scenarios), spec.results.metrics,
                   dict(spec.results.channels), spec.results.keep, dict(spec.results.reference))


def identity(plan: Plan) -> Plan:
    return plan


def load_model(name: str, backend: str):
    """The generated module of a model, loaded once per process."""
    key = (name, backend)
    if key not in _MODULES:
        model = Model.load(name)
        _MODULES[key] = model.numba() if backend == "numba" else model.casadi()
        LOADS[key] += 1
    return _MODULES[key]


class Prepared:
    def __init__(self, plan: Plan):
        tic = time.perf_counter()
        self.plan = plan
        for sc in plan.scenarios:
            load_model(sc.model, plan.backend)
        self.references: dict = {}
        self.worker = f"{socket.gethostname()}:{os.getpid()}"
        self.seconds = time.perf_counter() - tic

    def reference(self, i: int):
        """The reference path of scenario ``i`` (the nominal run's, computed once)."""
        name = self.plan.scenarios[i].name
        ref = self.plan.reference.get(name)
        if isinstance(ref, str):                     # "nominal"
            if name not in self.references:
                try:
                    r = simulate(self.plan.scenarios[i], self.plan.params[i], backend=self.plan.backend)
                    self.references[name] = np.column_stack(front_axle_path(r))
                except Exception:                    # noqa: BLE001 - then the metric is NaN, runs go on
                    self.references[name] = None
            return self.references[name]
        return ref


def prepare(plan: Plan) -> Prepared:
    if plan.key not in _PREPARED:
        while len(_PREPARED) >= _KEEP_PREPARED:
            _PREPARED.pop(next(iter(_PREPARED)))
        _PREPARED[plan.key] = Prepared(plan)
    return _PREPARED[plan.key]


def warm(plan: Plan) -> dict:
    """Prepare the plan on this worker (the sweep's first task on each worker):
    load the models, then simulate one output interval of each model's first
    scenario, so that every compiled function is loaded from numba's cache
    before the first real run."""
    p = prepare(plan)
    tic = time.perf_counter()
    for model in dict.fromkeys(sc.model for sc in plan.scenarios):
        if (model, plan.backend) in _WARMED:
            continue
        i = next(k for k, sc in enumerate(plan.scenarios) if sc.model == model)
        sc = plan.scenarios[i]
        try:
            simulate(replace(sc, duration=1.0 / sc.output_rate), plan.params[i], backend=plan.backend)
        except Exception:                    # noqa: BLE001 - a bad nominal set shows in the runs, not here
            pass
        _WARMED.add((model, plan.backend))
    return {"worker": p.worker, "seconds": p.seconds + time.perf_counter() - tic,
            "loads": {f"{m}/{b}": n for (m, b), n in LOADS.items()}}


def cpu_seconds() -> float:
    """CPU time of this worker process so far (all its threads)."""
    return time.process_time()


def worker_state() -> dict:
    """Model loads and runs done in this process (for tests and diagnostics)."""
    return {"pid": os.getpid(), "loads": {f"{m}/{b}": n for (m, b), n in LOADS.items()}, "runs": dict(RUNS)}


def _one_line(text: str, limit: int = 600) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[:limit - 3] + "..."


def run_one(prep: Prepared, run: Run) -> dict:
    """One run -> {"run", "row", "series"}; never raises for a bad run."""
    plan = prep.plan
    tic = time.perf_counter()
    row = {"status": "failed", "error": "", "simulated_time": float("nan"), "steps": -1}
    series = None
    try:
        params = plan.params[run.scenario].replace(run.changes) if run.changes else plan.params[run.scenario]
        result = simulate(plan.scenarios[run.scenario], params, backend=plan.backend)
        row["simulated_time"] = float(result.t[-1])
        row["steps"] = int(result.stats.get("steps", -1))
        if result.complete:
            row["status"] = "complete"
        else:
            f = result.failure or {}
            states = ", ".join(f"{o['state']} = {o['value']:.4g}" for o in f.get("states", []))
            row["status"] = "incomplete"
            row["error"] = _one_line(f"solver failed at t = {f.get('time', float('nan')):.4g} s: "
                                     f"{f.get('cause', '?')} (fastest-changing states: {states})")
        context = {"reference": prep.reference(run.scenario)} if "lateral_deviation" in plan.metrics else {}
        row.update(run_results(result, list(plan.metrics), plan.channels, context))
        if plan.keep:
            series = {"t": np.asarray(result.t, float),
                      **{c: np.asarray(result.channel(c), float) for c in plan.keep}}
    except Exception as exc:                         # noqa: BLE001 - a failed run is recorded, not raised
        row["status"] = "failed"
        row["error"] = _one_line(f"{type(exc).__name__}: {exc}")
    row["wall_time"] = time.perf_counter() - tic
    row["worker"] = prep.worker
    RUNS[plan.key] += 1
    return {"run": run.run, "row": row, "series": series}


def run_batch(plan: Plan, runs: list[Run]) -> list[dict]:
    """A Dask task: several runs on one worker, in order."""
    prep = prepare(plan)
    return [run_one(prep, r) for r in runs]
