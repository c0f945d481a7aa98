"""A sweep on an existing Dask cluster: a separate `dask scheduler` and two
`dask worker` processes on loopback, reached with --scheduler; each worker
loads the model once and runs several of the sweep's runs."""
import json
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parent.parent
DASK = Path(sys.executable).parent / "dask"

SWEEP = """
name = "on_a_cluster"
params = "toy"
scenarios = [{ file = "toy_lift", duration = 1.0 }]
[vary]
method = "grid"
[vary.parameters]
"cylinders.P1.bore" = { values = [0.035, 0.040, 0.045] }
"circuit.boom.pump_flow" = { min = 0.6e-4, max = 1.4e-4, count = 4 }
[results]
metrics = ["peak_pressure"]
keep = ["theta"]
[execution]
runs_per_task = 1
"""


@pytest.fixture
def dask_cluster(tmp_path):
    """`dask scheduler` + 2 x `dask worker` (one thread each), stopped afterwards."""
    from distributed import Client
    info = tmp_path / "scheduler.json"
    procs = [subprocess.Popen([str(DASK), "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                               "--scheduler-file", str(info)], cwd=tmp_path,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        deadline = time.monotonic() + 120
        while not info.exists() and time.monotonic() < deadline:
            time.sleep(0.2)
        assert info.exists(), "the dask scheduler did not start"
        for _ in range(2):
            procs.append(subprocess.Popen([str(DASK), "worker", "--scheduler-file", str(info), "--nthreads", "1",
                                           "--nworkers", "1", "--no-dashboard", "--death-timeout", "60"],
                                          cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        with Client(scheduler_file=str(info), timeout="30s") as client:
            client.wait_for_workers(2, timeout=180)
            address = client.scheduler.address
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=60)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def test_a_sweep_through_a_separate_scheduler_and_two_workers(dask_cluster, tmp_path):
    from distributed import Client
    from dualsteer.studies.sweep import runner
    assert dask_cluster.startswith("tcp://127.0.0.1:")
    path = tmp_path / "cluster.toml"
    path.write_text(SWEEP)
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "dualsteer", "sweep", str(path), "--out", str(out), "--quiet",
                        "--no-plots", "--scheduler", dask_cluster], cwd=ROOT, capture_output=True, text=True,
                       timeout=900)
    assert r.returncode == 0, r.stderr[-3000:]
    runs = pd.read_parquet(out / "runs.parquet")
    assert list(runs["run"]) == list(range(12)) and (runs["status"] == "complete").all()
    assert runs["worker"].nunique() == 2            # both of the cluster's workers ran some
    with Client(dask_cluster, timeout="30s") as client:
        states = client.run(runner.worker_state)
    assert len(states) == 2
    digest = json.loads((out / "sweep.json").read_text())["digest"]
    for state in states.values():
        assert state["loads"] == {"toy/numba": 1}, state            # loaded once per worker ...
    assert sum(s["runs"][digest] for s in states.values()) == 12    # ... and reused for every run
    assert all(s["runs"][digest] >= 2 for s in states.values())
