"""The extended Kalman filter (issue 25) on synthetic data of headland_turn
(10 s, the bundled logger: GNSS 10 Hz, IMU and pressures 100 Hz, angles
50 Hz; the torque and valve commands logged at 100 Hz): the filter at
100 Hz against real time and against the plain simulation of the same
scenario in the same run (numba + IDA, its real-time factor); and the filter
with the tyres' cornering stiffness estimated jointly (``[parameters]``, one
random walk: the augmented state) against the filter without it, in the same run."""
from __future__ import annotations

import tempfile
from pathlib import Path

from .common import ROOT
from .simulation import scenario_timing

SENSORS_EXTRA = """
[sensors.torque]
channels = ["T_FL", "T_FR"]
noise = 2.0
rate = 100.0
[sensors.valves]
channels = ["valve_central", "valve_front"]
noise = 0.0
rate = 100.0
"""

ESTIMATE = """scenario = "scenario.toml"
measured = "measured/measured.csv"
sensors = "sensors.toml"
rate = 100.0
[initial]
draw = 1
std = { V1_x = 0.05, V1_y = 0.05 }
"""
PARAMETERS = """[parameters]
"pacejka.Fy.a3" = { sd = 200.0, value = 900.0, random_walk = 1.0 }
"""


def _synthetic(folder: Path) -> Path:
    from dualsteer.calibration.sensors import load_sensors, measure, write_measurement
    from dualsteer.runtime.model import Model
    from dualsteer.runtime.simulation import simulate
    text = (ROOT / "scenarios" / "headland_turn.toml").read_text()
    text = text.replace("output_rate = 20.0", "output_rate = 100.0").replace(
        '"../params/vega85.toml"', f'"{(ROOT / "params" / "vega85.toml").as_posix()}"')
    (folder / "scenario.toml").write_text(text)
    (folder / "sensors.toml").write_text((ROOT / "calibration" / "tractor_sensors.toml").read_text() + SENSORS_EXTRA)
    (folder / "estimate.toml").write_text(ESTIMATE)
    (folder / "estimate_parameters.toml").write_text(ESTIMATE + PARAMETERS)
    run = simulate(folder / "scenario.toml")
    sensors = load_sensors(folder / "sensors.toml", Model.load("tractor"))
    write_measurement(measure(run, sensors, run.scenario), sensors, folder / "measured")
    return folder / "estimate.toml"


def run(quick: bool = False) -> dict:
    from dualsteer.estimation.run import estimate
    repeats = 1 if quick else 3
    with tempfile.TemporaryDirectory(prefix="bench-estimate-") as tmp:
        config = _synthetic(Path(tmp))
        baseline = scenario_timing(Path(tmp) / "scenario.toml", "numba", repeats)
        estimate(config)                                            # warm
        runs, joint = [], []
        for _ in range(repeats):         # alternating, so that a change of the machine's load hits both alike
            runs.append(estimate(config))
            joint.append(estimate(config.with_name("estimate_parameters.toml")))
        runs.sort(key=lambda e: e.wall_time)
        joint.sort(key=lambda e: e.wall_time)
    e = runs[len(runs) // 2]
    j = joint[len(joint) // 2]
    span = float(e.t[-1] - e.t[0])
    return {"baseline_simulation": baseline, "filter_wall": e.wall_time, "filter_all": [x.wall_time for x in runs],
            "steps": len(e.t), "span": span, "real_time_factor": span / e.wall_time,
            "per_step_ms": 1e3 * e.wall_time / max(len(e.t) - 1, 1),
            "vs_simulation": e.wall_time / baseline["integration"], "repeats": repeats,
            "joint_wall": j.wall_time, "joint_all": [x.wall_time for x in joint],
            "joint_vs_filter": j.wall_time / e.wall_time, "joint_real_time_factor": span / j.wall_time}


def render(r: dict) -> list[str]:
    base = r["baseline_simulation"]
    lines = ["", "## The extended Kalman filter (estimation/, docs/estimation.md)", "",
            "Synthetic data of `headland_turn` (10 s; the bundled logger plus the torque and valve commands at "
            "100 Hz), `dualsteer estimate` at 100 Hz on one core (one BLAS thread); warm, the median of "
            f"{r['repeats']} repeats.  Baseline in the same run: the plain simulation of the same scenario (numba + "
            f"IDA) in {base['integration']:.2f} s, {base['real_time_factor']:.1f} x real time.", "",
            "| what | wall [s] | real-time factor | vs the plain simulation | per filter step |",
            "|---|---|---|---|---|",
            f"| filter, {r['steps']} steps | {r['filter_wall']:.2f} | {r['real_time_factor']:.2f} x | "
            f"{r['vs_simulation']:.1f} x its wall time | {r['per_step_ms']:.1f} ms |"]
    if "joint_wall" in r:
        lines.append(f"| filter with one parameter estimated jointly (`pacejka.Fy.a3`, a random walk) | "
                     f"{r['joint_wall']:.2f} | {r['joint_real_time_factor']:.2f} x | "
                     f"{r['joint_vs_filter']:.2f} x the filter's wall time without it | "
                     f"{1e3 * r['joint_wall'] / max(r['steps'] - 1, 1):.1f} ms |")
    return lines + ["",
            "Each step restarts the prediction through the solver layer: TR-BDF2 in fixed 2 ms steps in one "
            "compiled call (`solver(\"trbdf2\", step=0.002, keep_matrix=True)`, its Newton matrix from the "
            "filter's own linearisation), then one LU of the consistency system, one matrix exponential and one "
            "forward difference of the outputs per differential state (38)."]
