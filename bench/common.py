"""Timing helpers, machine information and isolated measurements in fresh
processes (``python -m bench.worker NAME``)."""
from __future__ import annotations

import json
import os
import platform
import statistics
import subprocess
import sys
import time
from importlib import metadata
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def median_time(fn, repeats: int = 5, number: int = 1) -> float:
    """Median over ``repeats`` of the mean time of ``number`` calls [s]."""
    times = []
    for _ in range(repeats):
        tic = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - tic) / number)
    return statistics.median(times)


def in_fresh_process(name: str, *args: str, env: dict | None = None, timeout: float = 900) -> dict:
    """Run ``bench.worker.NAME(*args)`` in a new interpreter; its JSON result."""
    full_env = {**os.environ, "PYTHONPATH": str(ROOT), **(env or {})}
    done = subprocess.run([sys.executable, "-m", "bench.worker", name, *args], cwd=ROOT, env=full_env,
                          capture_output=True, text=True, timeout=timeout)
    if done.returncode != 0:
        raise RuntimeError(f"bench.worker {name} failed: {done.stderr[-2000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def repeated_fresh(name: str, repeats: int, *args: str, env: dict | None = None, key: str = "wall") -> dict:
    """A fresh-process measurement repeated; the run with the median ``key``."""
    runs = [in_fresh_process(name, *args, env=env) for _ in range(repeats)]
    runs.sort(key=lambda r: r[key])
    out = dict(runs[len(runs) // 2])
    out["repeats"] = repeats
    out[f"{key}_all"] = [r[key] for r in runs]
    return out


def flat_residual(dae) -> list:
    """The residual with every definition substituted (the expression tree a
    derivation without CSE has): the input of the no-CSE and lambdify baselines."""
    subs = {}
    for s, e in dae.definitions:
        subs[s] = e.xreplace(subs)
    return [r.xreplace(subs) for r in dae.residual]


def machine() -> dict:
    cpu = platform.processor() or ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    versions = {}
    for pkg in ("sympy", "numpy", "scipy", "numba", "casadi", "scikit-sundae"):
        try:
            versions[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            versions[pkg] = None
    return {"cpu": cpu, "cores": os.cpu_count(), "machine": platform.machine(),
            "python": platform.python_version(), "system": platform.platform(), "versions": versions,
            "date": time.strftime("%Y-%m-%d %H:%M")}
