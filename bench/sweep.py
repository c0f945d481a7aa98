"""Sweeps on Dask: throughput with 2 workers against 1, and the per-run
overhead of the sweep machinery (parameter set per run, metrics, scheduling,
serialisation, Parquet writing, the worker's Dask housekeeping) over bare
``simulate`` calls of the same runs, measured in the same bench run.

How (one bench run):

- Two LocalClusters made by the sweep's own ``connect`` (so with the Dask
  settings of ``dualsteer sweep``), of 1 and of 2 single-threaded worker
  processes, started once and kept for all rounds.  Their start and the model
  loading on each worker (the first sweep's warm-up) are one-off costs,
  reported apart.
- Every round measures each of these once, in an order that rotates from
  round to round so that drifting load hits each alike:
  ``bare``: the **baseline**, one task on the 1-worker cluster's worker that
  runs the same runs as plain ``simulate`` calls one after the other (their
  ParameterSets made beforehand, outside the timing) and times itself: the
  same process, warm-up and Dask housekeeping as the sweep's runs;
  ``one`` / ``two``: the **sweep** of the same runs on 1 / on 2 workers
  (``sweep(spec, scheduler=address)``; from the first batch to the last row
  written, ``run_seconds`` of summary.json);
  ``pair``: the bare loop on both workers of the 2-worker cluster at once,
  the runs dealt out in turn (what this machine gives two processes over
  one, with no sweep machinery);
  ``plain``: the bare loop in this (the client's) process, a cross-check of
  the baseline.
- Per round: overhead = one / bare - 1, throughput ratio = one / two (the same
  batch, minutes apart); reported as the median over the rounds with the
  smallest and the largest.  CPU figures (``process_time`` of the worker
  processes and of this process, which also holds the schedulers and
  nannies of both clusters) are far less sensitive to other users' load
  than wall times.  A cross-check: the same two figures from the fastest
  round of each step (other work on the machine only ever adds time).
- The steps run in blocks (``bare`` with ``one``, ``pair`` with ``two``,
  ``plain``) whose order rotates from round to round.
- The machine is shared: before each round the bench waits (at most
  QUIET_WAIT s) for other users' load to drop below QUIET_LOAD cores, and it
  records that load during every step (/proc/stat less this process and the
  workers), so that a figure taken on a busy machine says so.
"""
from __future__ import annotations

import json
import os
import statistics
import tempfile
import time
from pathlib import Path

from .common import ROOT

CASES = {
    # a realistic run: the whole headland turn, 10 s (about 0.08 s of wall time each since issue 15)
    "tractor": {"scenario": str(ROOT / "scenarios" / "headland_turn.toml"), "duration": 10.0, "params": "vega85",
                "key": "circuit.central.pump_flow", "low": 1.5e-4, "high": 2.5e-4,
                "metrics": ["time_to_90_articulation", "peak_pressure", "energy_used"], "keep": ["gamma"]},
    # short runs (about 0.015 s each), where the cost per run of the machinery shows most
    "toy": {"scenario": str(ROOT / "scenarios" / "toy_lift.toml"), "duration": 1.0, "params": "toy",
            "key": "circuit.boom.pump_flow", "low": 0.6e-4, "high": 1.4e-4,
            "metrics": ["peak_pressure", "energy_used"], "keep": ["theta"]},
}
SIZES = {"tractor": (64, 6), "toy": (192, 6)}          # runs per sweep, rounds (6: every order once)
QUICK_SIZES = {"tractor": (8, 1), "toy": (24, 1)}
QUIET_LOAD = 0.25        # [cores] other users' load under which a round starts ...
QUIET_WAIT = 30.0        # [s] ... or after waiting this long for it


def spec_of(case: dict, runs: int) -> dict:
    return {"name": "bench", "params": case["params"],
            "scenarios": [{"file": case["scenario"], "duration": case["duration"]}],
            "vary": {"method": "grid", "parameters": {case["key"]: {"min": case["low"], "max": case["high"],
                                                                     "count": runs}}},
            "results": {"metrics": case["metrics"], "keep": case["keep"]}}


def bare_sets(spec: dict):
    """The scenario and the ParameterSet of every run of the sweep, made beforehand."""
    from dualsteer.studies.sweep import build_design, load_sweep

    s = load_sweep(spec)
    design = build_design(s)
    entry = s.scenarios[0]
    return entry.scenario, [entry.params.replace(design.run(r).changes) for r in range(design.n_runs)]


def bare_loop(scenario, sets) -> dict:
    """The runs as plain ``simulate`` calls one after the other, after one
    untimed warm-up call; wall and CPU time of this process (and the clock
    times of the timed stretch, to line up loops running in parallel)."""
    from dualsteer.runtime.simulation import simulate

    simulate(scenario, sets[0])
    start, tic, cpu = time.time(), time.perf_counter(), time.process_time()
    for ps in sets:
        simulate(scenario, ps)
    wall, cpu = time.perf_counter() - tic, time.process_time() - cpu
    return {"wall": wall, "per_run": wall / len(sets), "cpu": cpu, "cpu_per_run": cpu / len(sets),
            "runs": len(sets), "start": start, "end": start + wall}


def bare_on_workers(client, scenario, sets) -> dict:
    """:func:`bare_loop` as one task on each worker of the cluster, at the same
    time, the runs dealt out in turn; per run: the wall time from the first
    loop's start to the last one's end, over all runs."""
    workers = sorted(client.scheduler_info()["workers"])
    futures = [client.submit(bare_loop, scenario, sets[i::len(workers)], workers=[w], allow_other_workers=False,
                             pure=False) for i, w in enumerate(workers)]
    loops = [f.result() for f in futures]
    wall = max(x["end"] for x in loops) - min(x["start"] for x in loops)
    return {"wall": wall, "per_run": wall / len(sets), "cpu_per_run": sum(x["cpu"] for x in loops) / len(sets),
            "runs": len(sets), "loops": loops}


def swept(spec: dict, address: str) -> dict:
    from dualsteer.studies.sweep import sweep
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as tmp:
        res = sweep(spec, Path(tmp) / "out", scheduler=address, progress=False, plots=False)
        summary = json.loads((res.path / "summary.json").read_text())
        counts = res.counts
    if counts["complete"] != counts["runs"]:
        raise RuntimeError(f"bench sweep: not every run completed: {counts}")
    n = counts["runs"]
    cpu = summary["cpu_seconds"]
    return {"runs": n, "run_seconds": summary["run_seconds"], "per_run": summary["run_seconds"] / n,
            "throughput": n / summary["run_seconds"], "cpu_per_run": (cpu["client"] + cpu["workers"]) / n,
            "worker_cpu_per_run": cpu["workers"] / n, "client_cpu_per_run": cpu["client"] / n,
            "warm_seconds": summary["warm_seconds"], "tasks": summary["tasks"]}


class OtherLoad:
    """CPU the rest of the machine used while a step ran (other users' work):
    all CPU time of the machine (/proc/stat) less that of this process and of
    the worker processes, in cores (0: none, 2: both cores of this machine)."""

    def __init__(self):
        self.tick = os.sysconf("SC_CLK_TCK")

    def _busy(self) -> float:
        with open("/proc/stat") as fh:
            f = [int(x) for x in fh.readline().split()[1:]]
        return (f[0] + f[1] + f[2] + f[5] + f[6]) / self.tick     # user nice system irq softirq

    def _ours(self, pids) -> float:
        total = 0
        for pid in [os.getpid(), *pids]:
            with open(f"/proc/{pid}/stat") as fh:
                f = fh.read().rsplit(")", 1)[1].split()
            total += int(f[11]) + int(f[12])                      # utime stime
        return total / self.tick

    def measure(self, step, pids=()):
        """``step()`` and the other users' load while it ran (None: no /proc)."""
        try:
            t0, b0, o0 = time.perf_counter(), self._busy(), self._ours(pids)
        except OSError:
            return step(), None
        out = step()
        t1, b1, o1 = time.perf_counter(), self._busy(), self._ours(pids)
        return out, max(0.0, (b1 - b0) - (o1 - o0)) / (t1 - t0)

    def quiet(self, limit: float = QUIET_WAIT, below: float = QUIET_LOAD, window: float = 2.0) -> dict:
        """Wait (at most ``limit`` seconds) until other users' load stays below
        ``below`` cores for ``window`` seconds; how long it waited and the load
        seen last (a round on a busy machine measures the others' work too)."""
        tic = time.perf_counter()
        while True:
            _, load = self.measure(lambda: time.sleep(window))
            if load is None or load < below or time.perf_counter() - tic >= limit:
                return {"waited": time.perf_counter() - tic, "load": load}


def _spread(values: list[float]) -> dict:
    return {"median": statistics.median(values), "min": min(values), "max": max(values), "all": values}


def cluster_block(workers: int, steps: list[str], spec: dict, scenario, sets, load: OtherLoad) -> dict:
    """Start a LocalCluster of ``workers`` (as ``dualsteer sweep`` does), load
    the model on every worker (the sweep's own warm-up task), then measure
    ``steps`` ("bare"/"pair": the bare loops on its workers, "one"/"two": the
    sweep) one after the other; the cluster is closed again, so that only
    this cluster's scheduler and nannies share this process with the client."""
    from dualsteer.studies.sweep import connect, load_sweep, runner

    out = {}
    tic = time.perf_counter()
    with connect(None, workers) as client:
        out["cluster_start"] = time.perf_counter() - tic
        tic = time.perf_counter()
        plan = runner.Plan.of(load_sweep(spec))
        for f in [client.submit(runner.warm, plan, workers=[w], allow_other_workers=False, pure=False)
                  for w in sorted(client.scheduler_info()["workers"])]:
            f.result()
        out["model_load"] = time.perf_counter() - tic
        pids = list(client.run(os.getpid).values())
        for name in steps:
            if name in ("bare", "pair"):
                step = lambda: bare_on_workers(client, scenario, sets)       # noqa: E731
            else:
                step = lambda: swept(spec, client.scheduler.address)         # noqa: E731
            out[name], out[f"{name}_other_load"] = load.measure(step, pids)
    return out


STEPS = ("bare", "one", "pair", "two", "plain")


def measure_case(case: dict, runs: int, rounds: int) -> dict:
    spec = spec_of(case, runs)
    scenario, sets = bare_sets(spec)
    load = OtherLoad()
    results, starts = [], []
    for r in range(rounds):
        # three blocks, their order rotating from round to round, and the two steps of a
        # cluster's block swapped every other round
        blocks = [("one", ["bare", "one"]), ("two", ["pair", "two"]), ("plain", ["plain"])]
        blocks = blocks[r % 3:] + blocks[:r % 3]
        row = {"quiet": load.quiet()}
        for kind, steps in blocks:
            steps = steps[::-1] if r % 2 else steps
            if kind == "plain":
                row["plain"], row["plain_other_load"] = load.measure(lambda: bare_loop(scenario, sets))
            else:
                got = cluster_block(1 if kind == "one" else 2, steps, spec, scenario, sets, load)
                starts.append({"workers": 1 if kind == "one" else 2, "cluster_start": got.pop("cluster_start"),
                               "model_load": got.pop("model_load")})
                row.update(got)
        results.append(row)

    def per_round(f):
        return _spread([f(x) for x in results])

    best = {n: min(x[n]["per_run"] for x in results) for n in STEPS}
    overhead = per_round(lambda x: x["one"]["per_run"] / x["bare"]["per_run"] - 1.0)
    ratio = per_round(lambda x: x["one"]["per_run"] / x["two"]["per_run"])
    loads = [x[f"{n}_other_load"] for x in results for n in STEPS if x[f"{n}_other_load"] is not None]
    return {"runs": runs, "repeats": rounds, "duration": case["duration"],
            "startup": {str(w): {k: statistics.median(x[k] for x in starts if x["workers"] == w)
                                 for k in ("cluster_start", "model_load")} for w in (1, 2)},
            "per_run": {n: per_round(lambda x, n=n: x[n]["per_run"]) for n in STEPS},
            "overhead": overhead["median"], "overhead_spread": overhead,
            "cpu_overhead": per_round(lambda x: x["one"]["cpu_per_run"] / x["bare"]["cpu_per_run"] - 1.0)["median"],
            "cpu_overhead_spread": per_round(lambda x: x["one"]["cpu_per_run"] / x["bare"]["cpu_per_run"] - 1.0),
            "worker_cpu_overhead": per_round(lambda x: x["one"]["worker_cpu_per_run"] / x["bare"]["cpu_per_run"] - 1),
            "two_overhead": per_round(lambda x: x["two"]["per_run"] / x["pair"]["per_run"] - 1.0),
            "plain_overhead": per_round(lambda x: x["one"]["per_run"] / x["plain"]["per_run"] - 1.0),
            "throughput_ratio": ratio["median"], "throughput_ratio_spread": ratio,
            "bare_ratio": per_round(lambda x: x["bare"]["per_run"] / x["pair"]["per_run"]),
            # the fastest round of each step: other work on the machine only ever adds time
            "fastest": {"overhead": best["one"] / best["bare"] - 1.0, "throughput_ratio": best["one"] / best["two"],
                        "bare_ratio": best["bare"] / best["pair"]},
            "other_load": _spread(loads) if loads else None,
            "quiet": {"waited": sum(x["quiet"]["waited"] for x in results),
                      "reached": sum(x["quiet"]["load"] is not None and x["quiet"]["load"] < QUIET_LOAD
                                     for x in results)},
            "tasks": {"one": results[0]["one"]["tasks"], "two": results[0]["two"]["tasks"]},
            "rounds": results}


def run(quick: bool = False) -> dict:
    sizes = QUICK_SIZES if quick else SIZES
    return {name: measure_case(CASES[name], *sizes[name]) for name in ("tractor", "toy")}


def _range(s: dict, fmt: str, scale: float = 1.0) -> str:
    return f"{fmt.format(scale * s['median'])} ({fmt.format(scale * s['min'])} .. {fmt.format(scale * s['max'])})"


LABELS = (("tractor", "headland turn, {d:g} s (tractor)"), ("toy", "toy lift, {d:g} s"))


def render(s: dict) -> list[str]:
    lines = ["", "## Sweeps on Dask (`dualsteer sweep`)", "",
             "Baseline: the same runs as bare `simulate` calls one after the other, in one task on the worker "
             "process of a 1-worker LocalCluster that times itself (the same process, warm-up and Dask "
             "housekeeping as the sweep's runs; the ParameterSets made beforehand).  Against it: the sweep of the "
             "same runs on that cluster, and on a LocalCluster of 2 single-threaded worker processes (from the first "
             "batch to the last row written to Parquet).  Each round starts each cluster once, as `dualsteer sweep` "
             "does (its Dask settings, one cluster at a time in this process), loads the model on its workers and "
             "measures its two steps; the order of the blocks rotates and the two steps of a block swap from round "
             "to round.  Overhead and throughput ratio are taken per round (the same batch of runs) and given as the "
             "median over the rounds with the smallest and the largest in brackets.  CPU: process time of the "
             "workers and of this process (client, scheduler and nannies) against the baseline's.", "",
             "| case | runs x rounds | bare simulate per run [s] | sweep, 1 worker, per run [s] | "
             "overhead (wall) | overhead (CPU: workers + client) | sweep, 2 workers, per run [s] | "
             "throughput 2 vs 1 workers | runs per task (1 / 2 workers) | "
             "cluster start + model load, 1 / 2 workers [s] |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    checks = ["", "Cross-checks, from the same rounds: the bare loops on both workers of the 2-worker cluster at once "
              "(the runs dealt out in turn) against the bare loop on one (what this machine gives two processes "
              "over one: 2 x at best), the sweep on 2 workers against those loops, the bare loop in the client's "
              "own process with no cluster running, the workers' CPU alone, the CPU that other users' work took "
              "on this machine while the steps ran (/proc/stat less this process and the workers; 2 cores in all; "
              "work of other virtual machines on the same host does not show there, but slows every step it meets), "
              "and the same figures from the fastest round of each step (other work only ever adds time).", "",
              "| case | two bare loops vs one | sweep on 2 workers over the two bare loops | bare loop in the "
              "client's process per run [s] | sweep, 1 worker, over that | workers' CPU over the baseline's | "
              "other users' load [cores] | fastest rounds: overhead, 2 vs 1 workers, two bare loops vs one |",
              "|---|---|---|---|---|---|---|---|"]
    for name, label in LABELS:
        if name not in s:
            continue
        c = s[name]
        pr = c["per_run"]
        tasks = c["tasks"]
        start = " / ".join(f"{c['startup'][w]['cluster_start']:.1f} + {c['startup'][w]['model_load']:.1f}"
                           for w in ("1", "2"))
        text = label.format(d=c["duration"])
        lines.append(f"| {text} | {c['runs']} x {c['repeats']} | {_range(pr['bare'], '{:.4f}')} | "
                     f"{pr['one']['median']:.4f} | {_range(c['overhead_spread'], '{:+.1f}', 100)} % | "
                     f"{_range(c['cpu_overhead_spread'], '{:+.1f}', 100)} % | {pr['two']['median']:.4f} | "
                     f"{_range(c['throughput_ratio_spread'], '{:.2f}')} x | "
                     f"{c['runs'] / tasks['one']:.1f} / {c['runs'] / tasks['two']:.1f} | {start} |")
        load = c.get("other_load")
        checks.append(f"| {text} | {_range(c['bare_ratio'], '{:.2f}')} x | "
                      f"{_range(c['two_overhead'], '{:+.1f}', 100)} % | {pr['plain']['median']:.4f} | "
                      f"{_range(c['plain_overhead'], '{:+.1f}', 100)} % | "
                      f"{_range(c['worker_cpu_overhead'], '{:+.1f}', 100)} % | "
                      f"{_range(load, '{:.2f}') if load else '-'} | "
                      + (f"{100 * c['fastest']['overhead']:+.1f} %, {c['fastest']['throughput_ratio']:.2f} x, "
                         f"{c['fastest']['bare_ratio']:.2f} x |" if "fastest" in c else "- |"))
    waits = [f"{label.format(d=s[n]['duration'])}: {s[n]['quiet']['waited']:.0f} s in all, reached before "
             f"{s[n]['quiet']['reached']} of {s[n]['repeats']} rounds"
             for n, label in LABELS if "quiet" in s.get(n, {})]
    if waits:
        checks += ["", f"Before each round the bench waited for other users' load to drop below {QUIET_LOAD:g} cores "
                   f"(at most {QUIET_WAIT:g} s): " + "; ".join(waits) + "."]
    return lines + checks
