"""Moving-horizon estimation (issue 25: "MHE with a 1 s window at >= 1x real time")
on the synthetic data of bench/estimation.py (headland_turn, the bundled logger plus
the torque and valve commands at 100 Hz): a 1 s window shifted by 0.1 s, three IPOPT
iterations per shift, against real time and against the plain simulation of the
same scenario in the same run (numba + IDA).  The target's real-time factor is that
of the windows of the full 1 s: the shift (0.1 s) over the mean wall time of one
(its IPOPT iterations and the covariance); the whole run's (growing windows, the
NLPs' construction once per window size, the start) is beside it."""
from __future__ import annotations

import tempfile
from pathlib import Path

from .estimation import _synthetic
from .simulation import scenario_timing

SPAN = 1.3              # [s] estimated from the start: the first second's windows grow to the full 1 s, then
#                         three full windows (each about half a minute on this machine: docs/estimation.md)
TOP = 'method = "mhe"\nend = {end}\n'
WINDOW = "\n[mhe]\nwindow = 1.0\nshift = 0.1\niterations = 3\n"


def run(quick: bool = False) -> dict:
    from dualsteer.estimation.run import estimate
    repeats = 1             # far from real time: one run (the NLPs' construction is outside the windows' timing)
    with tempfile.TemporaryDirectory(prefix="bench-mhe-") as tmp:
        config = _synthetic(Path(tmp))
        mhe = config.with_name("mhe.toml")
        mhe.write_text(TOP.format(end=SPAN) + config.read_text() + WINDOW)
        baseline = scenario_timing(Path(tmp) / "scenario.toml", "numba", 3)
        runs = [estimate(mhe) for _ in range(repeats)]
    e = runs[len(runs) // 2]
    span = float(e.t[-1] - e.t[0])
    info = e.info["mhe"]
    return {"baseline_simulation": baseline, "mhe_wall": e.wall_time, "mhe_all": [x.wall_time for x in runs],
            "span": span, "steps": len(e.t), "overall_real_time_factor": span / e.wall_time,
            "real_time_factor": info["full_window_real_time_factor"],
            "window_wall_mean": info["window_wall_mean"], "window_wall_max": info["window_wall_max"],
            "windows": info["windows"], "ipopt_iterations": info["ipopt_iterations"], "limited": info["limited"],
            "full_window_wall_mean": info["full_window_wall_mean"],
            "full_window_real_time_factor": info["full_window_real_time_factor"],
            "vs_simulation": e.wall_time / (baseline["integration"] * span / baseline["simulated"])
            if baseline.get("simulated") else None, "repeats": repeats, "complete": e.complete}


def render(r: dict) -> list[str]:
    base = r["baseline_simulation"]
    return ["", "## Moving-horizon estimation (estimation/mhe.py, docs/estimation.md)", "",
            f"Synthetic data of `headland_turn` (the first {r['span']:.1f} s; the bundled logger plus the torque "
            "and valve commands at 100 Hz), `method = \"mhe\"`: a 1 s window at the 100 Hz grid shifted by "
            "0.1 s, at most 3 IPOPT iterations per shift (Gauss-Newton Hessian, MUMPS), one core; one run (the "
            "NLP of each window size built once, outside the windows' timing, inside the whole wall time).  "
            "Baseline in the same run: the plain simulation of the same scenario (numba + IDA), "
            f"{base['real_time_factor']:.1f} x real time.", "",
            "| what | wall [s] | real-time factor | vs the plain simulation of the span | per window (mean / max) "
            "| windows | IPOPT iterations (windows at the limit) |",
            "|---|---|---|---|---|---|---|",
            f"| MHE, {r['steps']} steps | {r['mhe_wall']:.2f} | {r['overall_real_time_factor']:.3f} x | "
            + (f"{r['vs_simulation']:.0f} x its wall time" if r.get("vs_simulation") else "-")
            + f" | {1e3 * r['window_wall_mean']:.0f} / {1e3 * r['window_wall_max']:.0f} ms | {r['windows']} | "
              f"{r['ipopt_iterations']} ({r['limited']}) |", "",
            "A window of the full 1 s (100 intervals) takes "
            + (f"{r['full_window_wall_mean']:.2f} s a shift of 0.1 s: "
               f"{r['full_window_real_time_factor']:.3f} x real time once the window is full."
               if r.get("full_window_wall_mean") else "- (no full window in the span).")
            + "  Where the time goes and what would change it: docs/estimation.md, \"Moving-horizon estimation\"."]
