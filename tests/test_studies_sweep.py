"""`dualsteer sweep` end to end on the toy model: a 200-run sweep on the local
cluster, killed halfway (SIGTERM, SIGKILL) and resumed to the same table;
failing runs recorded with their error; bad input rejected before anything is
written; the Python API on a shared local cluster."""
import json
import os
import signal
import socket
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
from distributed.diagnostics.plugin import WorkerPlugin
from dualsteer.runtime.files.scenario import scenario_from_table

import dualsteer as ds

ROOT = Path(__file__).resolve().parent.parent
BORE, FLOW = "cylinders.P1.bore", "circuit.boom.pump_flow"

SWEEP_200 = f"""
# 200 runs of a shortened toy lift (1 s: settle, open the valve at 0.5 s, lift)
name = "toy200"
params = "toy"
scenarios = [{{ file = "toy_lift", duration = 1.0 }}]
[vary]
method = "grid"
[vary.parameters]
"{BORE}" = {{ min = 0.035, max = 0.045, count = 20 }}
"{FLOW}" = {{ min = 0.6e-4, max = 1.4e-4, count = 10 }}
[results]
metrics = ["peak_pressure", "energy_used", "time_to_90_articulation"]
channels = {{ theta = ["min", "final"] }}
keep = ["theta", "p_P1_A"]
"""

VOLATILE = ["wall_time", "worker"]        # differ between two runs of the same sweep


def _cli(*args, **kw):
    return subprocess.run([sys.executable, "-m", "dualsteer", "sweep", *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=900, **kw)


def _table(out) -> pd.DataFrame:
    return pd.read_parquet(Path(out) / "runs.parquet").drop(columns=VOLATILE)


def _rows_written(out) -> int:
    return sum(pq.ParquetFile(p).metadata.num_rows for p in (Path(out) / "runs").glob("part-*.parquet"))


@pytest.fixture(scope="module")
def sweep_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("sweep") / "toy200.toml"
    path.write_text(SWEEP_200)
    return path


@pytest.fixture(scope="module")
def reference(sweep_file, tmp_path_factory):
    """The uninterrupted 200-run sweep on the default local cluster."""
    out = tmp_path_factory.mktemp("ref") / "toy200"
    tic = time.perf_counter()
    r = _cli(sweep_file, "--out", out, "--quiet")
    return {"out": out, "proc": r, "seconds": time.perf_counter() - tic}


def test_a_200_run_sweep_completes(reference):
    r, out = reference["proc"], reference["out"]
    assert r.returncode == 0, r.stderr[-3000:]
    assert "toy200: 200 runs: 200 complete, 0 incomplete, 0 failed" in r.stdout
    runs = pd.read_parquet(out / "runs.parquet")
    assert list(runs["run"]) == list(range(200)) and (runs["status"] == "complete").all()
    assert runs[BORE].nunique() == 20 and runs[FLOW].nunique() == 10
    assert (runs["steps"] > 0).all() and runs["worker"].nunique() == os.cpu_count()
    # more flow lifts faster and uses more energy (the pump delivers more oil)
    one_bore = runs[runs[BORE] == runs[BORE].min()].sort_values(FLOW)
    assert one_bore["energy_used"].is_monotonic_increasing
    assert one_bore["min(theta)"].is_monotonic_decreasing         # theta < 0 lifts
    series = pd.read_parquet(out / "series")
    assert set(series["run"]) == set(range(200)) and (series.groupby("run").size() == 51).all()
    for name in ("summary.png", "surface.png", "envelopes.png", "influence.csv", "summary.json", "sweep.json"):
        assert (out / name).is_file(), name
    infl = pd.read_csv(out / "influence.csv")
    top = infl[(infl["result"] == "energy_used") & (infl["rank"] == 1)]
    assert top["parameter"].item() == FLOW and top["index"].item() > 0.9
    summary = json.loads((out / "summary.json").read_text())
    assert all(w["loads"] == {"toy/numba": 1} for w in summary["workers"])     # once per worker
    assert summary["tasks"] < 200                                            # runs go in batches


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL], ids=["SIGTERM", "SIGKILL"])
def test_a_killed_sweep_resumes_to_the_same_table(sig, sweep_file, reference, tmp_path):
    import psutil
    out = tmp_path / "toy200"
    proc = subprocess.Popen([sys.executable, "-m", "dualsteer", "sweep", str(sweep_file), "--out", str(out),
                             "--quiet", "--no-plots"], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 300
    while _rows_written(out) < 80 and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.1)
    children = psutil.Process(proc.pid).children(recursive=True)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == (128 + sig if sig == signal.SIGTERM else -sig), err[-2000:]
    if sig == signal.SIGTERM:
        assert "--resume" in err and "Traceback" not in err, err[-2000:]
    _, alive = psutil.wait_procs(children, timeout=60)
    assert not alive, "worker processes outlived the killed sweep"
    partial = pq.read_table(out / "runs").to_pandas()
    assert 0 < len(partial) < 200 and partial["run"].is_unique
    assert not (out / "runs.parquet").exists()

    r = _cli(sweep_file, "--out", out, "--quiet", "--no-plots", "--resume")
    assert r.returncode == 0, r.stderr[-3000:]
    pd.testing.assert_frame_equal(_table(out), _table(reference["out"]))
    parts = pq.read_table(out / "runs").to_pandas()                 # every part file, not just the final table
    assert len(parts) == 200 and parts["run"].is_unique
    series = pd.read_parquet(out / "series")
    assert (series.groupby("run").size() == 51).all() and len(series) == 200 * 51
    ref_series = pd.read_parquet(reference["out"] / "series").sort_values(["run", "t"]).reset_index(drop=True)
    pd.testing.assert_frame_equal(series.sort_values(["run", "t"]).reset_index(drop=True), ref_series)


FAILING = f"""
name = "failing"
params = "toy"
scenarios = [{{ file = "toy_lift", duration = 1.0 }}]
[solver]
max_steps = 3000         # the effort limit: steps per output interval
[vary]
method = "list"
[vary.parameters]
# run 0, 1: fine; 2: a pump of 1000 m^3/s that the solver cannot follow;
# 3: a 10 t arm that exhausts the solver-effort budget (or 3000 steps per output interval);
# 4: a rod wider than the bore (each value is valid alone, the pair is not)
"circuit.boom.pump_flow" = {{ values = [1e-4, 1e-4, 1e3, 1e-4, 1e-4] }}
"bodies.V2.mass" = {{ values = [100.0, 120.0, 100.0, 1e4, 100.0] }}
"cylinders.P1.rod_diameter" = {{ values = [0.02, 0.02, 0.02, 0.02, 0.035] }}
"{BORE}" = {{ values = [0.04, 0.045, 0.04, 0.04, 0.03] }}
[results]
metrics = ["peak_pressure"]
channels = {{ theta = ["final"] }}
keep = ["theta"]
"""


def test_failing_runs_are_recorded_with_their_error_and_the_rest_completes(tmp_path):
    path = tmp_path / "failing.toml"
    path.write_text(FAILING)
    out = tmp_path / "out"
    r = _cli(path, "--out", out, "--quiet", "--no-plots", "--workers", "2")
    assert r.returncode == 1, r.stderr[-3000:]
    assert "5 runs: 2 complete, 2 incomplete, 1 failed" in r.stdout
    runs = pd.read_parquet(out / "runs.parquet").set_index("run")
    assert list(runs["status"]) == ["complete", "complete", "incomplete", "incomplete", "failed"]
    assert (runs.loc[[0, 1], "error"] == "").all() and np.isfinite(runs.loc[[0, 1], "peak_pressure"]).all()
    assert "solver failed at t = " in runs.loc[2, "error"]
    assert "solver-effort budget" in runs.loc[3, "error"] or "more than 3000 steps" in runs.loc[3, "error"]
    assert runs.loc[2, "simulated_time"] < 1.0 and runs.loc[3, "simulated_time"] < 1.0   # kept, marked
    assert runs.loc[4, "error"].startswith("ParameterError:") and "rod_diameter" in runs.loc[4, "error"]
    assert np.isnan(runs.loc[4, "peak_pressure"]) and runs.loc[4, "steps"] == -1
    assert "run 2 (toy_lift) incomplete" in r.stderr


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, sweep_file):
    bad = tmp_path / "bad.toml"
    bad.write_text(SWEEP_200.replace('"peak_pressure"', '"peak_presure"'))
    out = tmp_path / "out"
    cases = [
        ((bad, "--out", out), "bad.toml: key 'results.metrics': unknown metric 'peak_presure'"),
        ((tmp_path / "missing.toml", "--out", out), "missing.toml: file not found"),
        ((sweep_file, "--out", out, "--scheduler", f"tcp://127.0.0.1:{_closed_port()}"),
         "--scheduler tcp://127.0.0.1:"),
        ((sweep_file, "--out", tmp_path / "sweep.toml.d", "--workers", "0"), "--workers: must be an integer"),
    ]
    for args, expected in cases:
        r = _cli(*args)
        assert r.returncode == 2, (args, r.stderr[-2000:])
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 or "usage:" in r.stderr, r.stderr
        assert expected in r.stderr, r.stderr
        assert not out.exists() and not (tmp_path / "sweep.toml.d").exists()


def test_an_output_folder_is_never_overwritten(tmp_path, sweep_file, reference):
    other = tmp_path / "notes"
    other.mkdir()
    (other / "mine.txt").write_text("keep me")
    r = _cli(sweep_file, "--out", other)
    assert r.returncode == 2 and "is not a sweep folder" in r.stderr
    r = _cli(sweep_file, "--out", reference["out"])
    assert r.returncode == 2 and "pass --resume" in r.stderr
    changed = tmp_path / "changed.toml"
    changed.write_text(SWEEP_200.replace("count = 10", "count = 11"))
    r = _cli(changed, "--out", reference["out"], "--resume")
    assert r.returncode == 2 and "holds a different sweep" in r.stderr
    assert (other / "mine.txt").read_text() == "keep me" and len(_table(reference["out"])) == 200


# ---------------------------------------------------------------- the Python API

@pytest.fixture(scope="module")
def cluster():
    """One local cluster for the API tests (ds.sweep connects to it by address)."""
    import logging

    from distributed import LocalCluster
    with LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address="127.0.0.1:0",
                      silence_logs=logging.CRITICAL) as c:
        yield c.scheduler_address


def _toy(vary, **extra):
    return {"name": "api", "params": "toy", "scenarios": [{"file": "toy_lift", "duration": 1.0}], "vary": vary,
            "results": {"metrics": ["peak_pressure", "energy_used"], "channels": {"theta": ["min"]},
                        "keep": ["theta"]}, **extra}


def test_the_python_api_runs_and_reads_back(cluster, tmp_path):
    spec = _toy({"method": "lhs", "samples": 12, "seed": 2,
                 "parameters": {BORE: {"min": 0.035, "max": 0.045}, FLOW: {"min": 0.6e-4, "max": 1.4e-4}}})
    res = ds.sweep(spec, tmp_path / "api", scheduler=cluster, progress=False, plots=False)
    assert res.counts == {"runs": 12, "finished": 12, "complete": 12, "incomplete": 0, "failed": 0}
    runs = res.runs
    assert runs.attrs["units"][BORE] == "m" and runs.attrs["units"]["peak_pressure"] == "Pa"
    assert ((runs[BORE] >= 0.035) & (runs[BORE] <= 0.045)).all()
    one = res.series(["theta"], runs=[3])
    assert set(one["run"]) == {3} and len(one) == 51 and one["theta"].min() == runs.loc[3, "min(theta)"]
    assert set(res.influence["parameter"]) == {BORE, FLOW}
    figures = res.figures()
    assert set(figures) == {"summary", "surface", "envelopes"}
    written = (tmp_path / "api" / "summary.json").stat().st_mtime_ns
    again = ds.sweep(spec, tmp_path / "api", resume=True, progress=False, plots=False)   # finished: no cluster
    assert (tmp_path / "api" / "summary.json").stat().st_mtime_ns == written
    pd.testing.assert_frame_equal(again.runs, runs)
    with pytest.raises(ds.InputError, match="pass --resume"):
        ds.sweep(spec, tmp_path / "api", scheduler=cluster, progress=False)


def test_a_monte_carlo_sweep_from_a_fit(cluster, tmp_path):
    """Samples from a fit.json the way calibration writes it (the calibration
    engineer writes the real one; this test writes its own)."""
    fit = {"parameters": {"bodies.V2.mass": 104.0, "cylinders.P1.friction": 60.0},
           "covariance": {"keys": ["bodies.V2.mass", "cylinders.P1.friction"], "matrix": [[9.0, 0.0], [0.0, 25.0]]}}
    (tmp_path / "fit.json").write_text(json.dumps(fit))
    spec = _toy({"method": "covariance", "fit": str(tmp_path / "fit.json"), "samples": 16, "seed": 4})
    res = ds.sweep(spec, tmp_path / "mc", scheduler=cluster, progress=False, plots=False)
    runs = res.runs
    assert res.counts["complete"] == 16 and res.keys == ["bodies.V2.mass", "cylinders.P1.friction"]
    assert abs(runs["bodies.V2.mass"].mean() - 104.0) < 1.5 and 1.5 < runs["bodies.V2.mass"].std() < 4.5
    # a heavier arm needs more pressure to lift
    top = res.influence[(res.influence["result"] == "peak_pressure") & (res.influence["rank"] == 1)]
    assert top["parameter"].item() == "bodies.V2.mass" and top["index"].item() > 0


def test_sobol_indices_from_a_saltelli_design(cluster, tmp_path):
    spec = _toy({"method": "sobol", "samples": 16, "sobol_indices": True,
                 "parameters": {BORE: {"min": 0.035, "max": 0.045}, FLOW: {"min": 0.6e-4, "max": 1.4e-4}}})
    res = ds.sweep(spec, tmp_path / "sobol", scheduler=cluster, progress=False, plots=False)
    assert res.counts["complete"] == 16 * 4
    energy = res.influence[res.influence["result"] == "energy_used"].set_index("parameter")
    print(energy)
    assert (energy["method"] == "sobol").all() and energy.loc[FLOW, "rank"] == 1
    assert energy.loc[FLOW, "index"] > 0.6 and energy.loc[FLOW, "total"] > 0.6    # the pump sets the energy
    assert energy.loc[BORE, "total"] < 0.3


@pytest.mark.slow
def test_tractor_metrics_on_a_short_headland_turn(cluster, tmp_path):
    """The tractor's metrics on the first 6 s of the headland turn.  The
    turning radius is the kinematic one at the lock angles (validation's
    formula; slip makes it a little larger); the nominal design point is its
    own reference path (deviation exactly 0)."""
    from validation.turning import kinematic_radii
    spec = {"name": "turn", "params": "vega85", "scenarios": [{"file": "headland_turn", "duration": 6.0}],
            "vary": {"method": "list", "parameters": {"cylinders.P1.bore": {"values": [0.05, 0.06],
                                                                            "tied": ["cylinders.P2.bore"]}}},
            "results": {"metrics": ["turning_radius", "peak_pressure", "time_to_90_articulation",
                                    "energy_used", "lateral_deviation", "wheel_lift_margin"],
                        "channels": {"gamma": ["max"]}},
            "set": {"circuit.central.relief_gain": 2.0e-10}}
    res = ds.sweep(spec, tmp_path / "turn", scheduler=cluster, progress=False, plots=False)
    runs = res.runs.set_index("run")
    assert (runs["status"] == "complete").all(), runs["error"].tolist()
    assert runs.loc[0, "lateral_deviation"] == 0.0 and runs.loc[1, "lateral_deviation"] > 0.01
    assert (runs["cylinders.P2.bore"] == runs["cylinders.P1.bore"]).all()

    path = ds.data_path("headland_turn")
    turn = scenario_from_table({**tomllib.loads(path.read_text()), "duration": 6.0}, path)
    nominal = ds.simulate(turn, params=ds.load_parameters("vega85").replace(spec["set"]))
    g = nominal.channel("gamma")
    lock = np.abs(g) >= 0.9 * np.abs(g).max()
    dl, dr = nominal.channel("delta_FL")[lock].mean(), nominal.channel("delta_FR")[lock].mean()
    delta = np.arctan(2.0 / (1.0 / np.tan(dl) + 1.0 / np.tan(dr)))            # Ackermann mean
    r_kin = kinematic_radii(nominal.params, g[lock].mean(), delta)[0]
    assert runs.loc[0, "turning_radius"] == pytest.approx(r_kin, rel=0.03)
    assert runs.loc[0, "max(gamma)"] == g.max()
    assert (runs["time_to_90_articulation"] > 0.3).all() and (runs["time_to_90_articulation"] < 4.0).all()
    assert ((runs["wheel_lift_margin"] > 0.1) & (runs["wheel_lift_margin"] < 1.0)).all()
    assert (runs["peak_pressure"] > 1e6).all() and (runs["energy_used"] > 0).all()
    # the larger bore needs more oil for the same angle: it articulates more slowly
    assert runs.loc[1, "time_to_90_articulation"] > runs.loc[0, "time_to_90_articulation"]


class _KillsItsWorker(WorkerPlugin):
    """A worker plugin (test only) that makes run ``run`` end its worker
    process, as a segfault in a solver would."""
    name = "kill-run"

    def __init__(self, run: int):
        self.run = run

    def setup(self, worker):
        from dualsteer.studies.sweep import runner
        original = runner.run_one
        doomed = self.run

        def run_one(prep, run):
            if run.run == doomed:
                os._exit(13)
            return original(prep, run)
        runner.run_one = run_one


def test_a_run_that_kills_its_worker_is_recorded_and_the_rest_completes(tmp_path):
    """On a cluster of its own (its workers die); Dask gives up on a task at
    the first worker it kills (allowed-failures 0), the sweep retries the
    batch one run per task and records the run that kills again."""
    import logging

    import cloudpickle
    import dask
    from distributed import Client, LocalCluster
    cloudpickle.register_pickle_by_value(sys.modules[__name__])      # the workers cannot import this file
    spec = _toy({"method": "grid", "parameters": {BORE: {"values": [0.035, 0.04, 0.045]},
                                                  FLOW: {"values": [0.6e-4, 1.0e-4]}}},
                execution={"runs_per_task": 3})
    # worker-saturation 1: a worker holds only the task it runs (Dask's default 1.1 assigns a
    # second one to a one-thread worker, which dies with it: CI saw run 4 die with run 3)
    with dask.config.set({"distributed.scheduler.allowed-failures": 0, "distributed.scheduler.worker-saturation": 1.0}):
        with LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address="127.0.0.1:0",
                          silence_logs=logging.CRITICAL) as cluster:
            with Client(cluster.scheduler_address) as client:     # (closed again: one client at a time)
                client.register_plugin(_KillsItsWorker(3))
            res = ds.sweep(spec, tmp_path / "kill", scheduler=cluster.scheduler_address, progress=False,
                           plots=False)
    runs = res.runs.set_index("run")
    assert runs.loc[3, "status"] == "failed" and "the worker process died" in runs.loc[3, "error"]
    assert (runs.drop(index=3)["status"] == "complete").all() and len(runs) == 6


def test_the_local_cluster_workers_get_the_sweeps_dask_settings():
    """Less housekeeping than Dask's defaults (engine.LOCAL_CLUSTER_CONFIG), in the
    spawned worker processes too, where it would otherwise take CPU from the runs."""
    from dualsteer.studies.sweep.engine import LOCAL_CLUSTER_CONFIG, connect

    def settings(keys):
        import dask
        return {k: dask.config.get(k) for k in keys}

    with connect(None, 1) as client:
        found = client.run(settings, list(LOCAL_CLUSTER_CONFIG))
    assert list(found.values()) == [LOCAL_CLUSTER_CONFIG]
