"""Fits of issue 22's real-length case: synthetic data of the bundled ``figure8``
(all 25 s) and ``headland_turn`` (10 s) from a "real" tractor with seven
parameters off params/vega85.toml (the done-when set of tests/test_calibration.py),
sampled by the issue's logger (RTK GNSS 2 cm at 10 Hz, yaw rate, articulation
and kingpin potentiometers, three chamber pressures at 1 bar), fitted from the
defaults with wide bounds; multiple shooting against single shooting on the
same case in the same run (``python -m bench.run --only fit``)."""
from __future__ import annotations

import json
import statistics
import time
from pathlib import Path

from .common import ROOT

TRUTH = {"bodies.V2.mass": 750.0, "bodies.V1.cm[0]": 0.35, "cylinders.P1.friction": 250.0,
         "cylinders.P3.viscous": 450.0, "pacejka.Fy.a3": 950.0, "circuit.central.relief_pressure": 1.5e7,
         "tyre.relaxation_length_y": 0.5}
TIES = {"cylinders.P1.friction": ["cylinders.P2.friction"], "cylinders.P3.viscous": ["cylinders.P4.viscous"]}
UNSEEN = "bodies.BD.inertia[0]"          # the tie bar's roll inertia: the tie bar does not roll
BOUNDS = {"bodies.V2.mass": (300.0, 1500.0), "bodies.V1.cm[0]": (0.1, 0.6), "cylinders.P1.friction": (10.0, 2000.0),
          "cylinders.P3.viscous": (10.0, 5000.0), "pacejka.Fy.a3": (300.0, 3000.0),
          "circuit.central.relief_pressure": (5e6, 3e7), "tyre.relaxation_length_y": (0.05, 2.0),
          UNSEEN: (0.01, 2.0)}
# the logger: [channel unit] one standard deviation, [Hz]
LOGGER = {"gnss": (["V1.x", "V1.y"], 0.02, 10.0), "gyro": (["imu.yaw_rate"], 0.003, 50.0),
          "potentiometers": (["gamma", "delta_FL", "delta_FR"], 0.002, 50.0),
          "pressure": (["p_central_A", "p_central_B", "p_front_A"], 1e5, 50.0)}
MANOEUVRES = ("figure8", "headland_turn")


def sensors_text(seed: int = 1) -> str:
    lines = ['description = "issue 22 logger"', f"seed = {seed}", ""]
    for name, (channels, noise, rate) in LOGGER.items():
        lines += [f"[sensors.{name}]", "channels = [" + ", ".join(f'"{c}"' for c in channels) + "]",
                  f"noise = {noise!r}", "bias = 0.0", f"rate = {rate!r}", ""]
    return "\n".join(lines)


def truth_parameters():
    from dualsteer.calibration.parameters import directions, with_values
    from dualsteer.runtime.files import load_parameters
    base = load_parameters(ROOT / "params" / "vega85.toml")
    return with_values(base, directions(base, [[k] + TIES.get(k, []) for k in TRUTH]), list(TRUTH.values()))


def make_data(folder: Path, manoeuvres=MANOEUVRES, seed: int = 1, windows: dict | None = None,
              fit: dict | None = None, data_model: str | None = None, free=None) -> Path:
    """Simulate the manoeuvres with the true parameters (100 Hz output), measure them
    with the issue's logger, write calib.toml; returns its path.  ``data_model``: the
    data made with another model than the scenarios' (a richer "real" tractor, such as
    ``tractor_seed_tyre``; the fit uses the scenarios' model); ``free``: the keys of
    BOUNDS fitted (default: all)."""
    from dualsteer.runtime.simulation import simulate

    from dualsteer.cli import main
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "sensors.toml").write_text(sensors_text(seed))
    real = truth_parameters()
    for name in manoeuvres:
        if not (folder / "runs" / name / "trajectory.csv").exists():
            text = (ROOT / "scenarios" / f"{name}.toml").read_text().replace(
                'params = "../params/vega85.toml"', f'params = "{ROOT / "params" / "vega85.toml"}"')
            text = text.replace("output_rate = 20.0", "output_rate = 100.0")
            if data_model:
                text = text.replace('model = "tractor"', f'model = "{data_model}"')
            (folder / f"{name}.toml").write_text(text)
            run = simulate(folder / f"{name}.toml", params=real, backend="casadi")
            assert run.complete, name
            run.write(folder / "runs" / name, plots=False, force=True)
        if main(["measure", str(folder / "runs" / name), "--sensors", str(folder / "sensors.toml"),
                 "--out", str(folder / "data" / name), "--force"]) != 0:
            raise RuntimeError(f"measure {name} failed")
    lines = [f'params = "{ROOT / "params" / "vega85.toml"}"', ""]
    for name in manoeuvres:
        lines += ["[[tests]]", f'name = "{name}"', f'scenario = "{ROOT / "scenarios" / name}.toml"',
                  f'measured = "data/{name}/measured.csv"']
        if windows and name in windows:
            lines.append(f"windows = {json.dumps(windows[name])}")
        lines.append("")
    for key, (lo, hi) in BOUNDS.items():
        if free is not None and key not in free:
            continue
        lines += [f'[free."{key}"]', f"min = {lo!r}", f"max = {hi!r}"]
        if key in TIES:
            lines.append("tie = [" + ", ".join(f'"{k}"' for k in TIES[key]) + "]")
        lines.append("")
    for channels, noise, _ in LOGGER.values():
        for ch in channels:
            lines += [f'[channels."{ch}"]', f"noise = {noise!r}", ""]
    if fit:
        lines.append("[fit]")
        lines += [f"{k} = {json.dumps(v)}" for k, v in fit.items()]
    path = folder / "calib.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def fit_once(calib: Path, shooting: str) -> dict:
    """One fit from the defaults; what it found against the truth."""
    import dataclasses

    from dualsteer.calibration.config import load_calibration
    from dualsteer.calibration.fit import FitNotConverged, calibrate
    cal = dataclasses.replace(load_calibration(calib), shooting=shooting, accept_lack_of_fit=True, keep=True)
    tic = time.perf_counter()
    try:
        fit = calibrate(cal, progress=False)
    except FitNotConverged as exc:
        return {"shooting": shooting, "converged": False, "wall": time.perf_counter() - tic, "why": str(exc)}
    wall = time.perf_counter() - tic
    inside = {}
    for row in fit.table():
        key = row["key"].split(" ")[0]
        if key in TRUTH and row["low"] is not None:
            inside[key] = bool(row["low"] <= TRUTH[key] <= row["high"])
    return {"shooting": shooting, "converged": True, "wall": wall, "iterations": len(fit.iterations) - 1,
            "cost": fit.cost, "expected_cost": 0.5 * fit.samples, "inside": inside,
            "all_inside": bool(inside) and all(inside.values()) and len(inside) == len(TRUTH),
            "unidentifiable": [r["key"] for r in fit.table() if not r["identifiable"]],
            "problems": list(fit.problems), "estimates": {r["key"]: r["estimate"] for r in fit.table()},
            "shooting_per_iteration": [h.get("shooting", "single") for h in fit.iterations[1:]],
            "run_notes": list(fit.run_notes)}


COVERAGE_REPEATS = 50     # the done-when's N >= 50
COVERAGE_GOAL = (0.90, 0.99)   # every parameter's 95 % interval contains the truth in 90 to 99 % of the fits
COVERAGE_FREE = ("bodies.V2.mass", "bodies.V1.cm[0]", "pacejka.Fy.a3", "tyre.relaxation_length_y")  # all seen in 3 s


def coverage_case(repeats: int = 50, span: float = 3.0, folder: Path | None = None) -> dict:
    """Coverage of the 95 % intervals on the tractor: headland_turn's first ``span`` s (the issue's
    logger), four of the seven parameters free (the other three at their true values),
    ``repeats`` noise realisations of the truth, each fitted from the defaults."""
    import dataclasses

    from dualsteer.calibration.config import load_calibration
    from dualsteer.calibration.coverage import coverage
    from dualsteer.calibration.parameters import with_values
    folder = Path(folder or ROOT / "build" / "bench-coverage")
    cal = load_calibration(make_data(folder, ["headland_turn"], windows={"headland_turn": [[0.0, span]]}))
    keep = [i for i, d in enumerate(cal.directions) if d.name in COVERAGE_FREE]
    # the three others at their true values, the free ones at their defaults (the start)
    base = with_values(truth_parameters(), [cal.directions[i] for i in keep], [cal.directions[i].value for i in keep])
    cal = dataclasses.replace(cal, params=base, free=[cal.free[i] for i in keep],
                              directions=[cal.directions[i] for i in keep])
    cov = coverage(cal, repeats, truth={k: TRUTH[k] for k in COVERAGE_FREE})
    return {"case": f"headland_turn, first {span:g} s, {len(keep)} parameters free", **cov.as_dict()}


def run(repeats: int = 3, folder: Path | None = None) -> dict:
    """Multiple shooting (``repeats`` times, median wall time) and single shooting
    (once: the baseline) on the figure8 + headland_turn case, in this process."""
    import os
    folder = Path(folder or ROOT / "build" / "bench-fit")
    calib = make_data(folder)
    load = os.getloadavg()
    fit_once(calib, "multiple")                        # warm: compiled libraries of the set
    multiple = [fit_once(calib, "multiple") for _ in range(repeats)]
    single = fit_once(calib, "single")
    walls = [m["wall"] for m in multiple]
    return {"case": "figure8 (25 s) + headland_turn (10 s), 7 parameters off vega85 + 1 unseen",
            "load_average_before": load, "multiple": multiple, "multiple_wall_median": statistics.median(walls),
            "single": single, "ratio_single_over_multiple": single["wall"] / statistics.median(walls)}


def render(f: dict) -> list[str]:
    def row(label, x):
        if not x["converged"]:
            return f"| {label} | {x['wall']:.1f} | - | - | did not converge: {x['why'][:160]} |"
        inside = sum(x["inside"].values())
        return (f"| {label} | {x['wall']:.1f} | {x['iterations']} | {x['cost']:.6g} "
                f"(noise: {x['expected_cost']:.0f}) | "
                f"{inside} of {len(TRUTH)} true values inside their 95 % interval; flagged: "
                f"{', '.join(x['unidentifiable']) or 'none'}"
                + (f"; not to be trusted: {'; '.join(x['problems'])[:200]}" if x["problems"] else "") + " |")
    from dualsteer.calibration.shooting import HANDOVER_SD
    m = f["multiple"]
    load = ", ".join(f"{x:.1f}" for x in f["load_average_before"])
    ms_iterations = [x.get("shooting_per_iteration", []).count("multiple") for x in m if x["converged"]]
    return (["", "## Calibration of a long test: multiple against single shooting (bench/fit.py)", "",
            f"{f['case']}; synthetic data of the issue's logger, wide bounds, fitted from the defaults "
            f"(`python -m bench.run --only fit`; load average before: {load} on 2 cores).", "",
            "| fit | wall [s] | iterations | final cost | result |", "|---|---|---|---|---|"]
            + [row(f"multiple shooting, repeat {i + 1}", x) for i, x in enumerate(m)]
            + [row("single shooting (baseline, same run)", f["single"]), "",
               f"Multiple shooting: median **{f['multiple_wall_median']:.1f} s** wall; single shooting / multiple "
               f"shooting wall-time ratio {f['ratio_single_over_multiple']:.2f}.  The iterations of multiple "
               "shooting count those of single shooting after the handover (within "
               f"{HANDOVER_SD:g} standard deviations, docs/calibration.md); of them multiple shooting: "
               + (", ".join(str(k) for k in ms_iterations) or "-") + ".  A multiple-shooting linearisation "
               "integrates every segment with its 38 start-state directions besides the parameters, a "
               "line-search trial the segments without sensitivities, a single-shooting iteration the two whole "
               "runs with the parameters' directions only: on these data, where single shooting finds the "
               "optimum from the defaults, it is the faster.  The wall times depend on the machine's load "
               "(above: the load average before the run)."])


def coverage_verdict(p: dict) -> tuple[str, bool | None]:
    """(how it stands, met) for one parameter of :func:`coverage_case`: met when its coverage
    lies within COVERAGE_GOAL or its Wilson band is consistent with 95 % (a band of N = 50 fits
    is about +-6 %); None when it had no interval in any repeat (not identifiable)."""
    if not p["with_interval"]:
        return "no interval in any repeat (not identifiable)", None
    lo, hi = p["band_95"]
    inside = COVERAGE_GOAL[0] <= p["fraction"] <= COVERAGE_GOAL[1]
    consistent = lo <= 0.95 <= hi
    why = "inside 90-99 %" if inside else ("band consistent with 95 %" if consistent else "outside")
    return why, inside or consistent


def coverage_targets(c: dict) -> list[str]:
    """The goal table's rows: per parameter its coverage and Wilson band."""
    out = []
    for key, p in c["parameters"].items():
        why, met = coverage_verdict(p)
        lo, hi = p["band_95"]
        measured = (f"{p['inside']} of {p['with_interval']} ({100 * p['fraction']:.0f} %; band {100 * lo:.0f} to "
                    f"{100 * hi:.0f} %)"
                    if p["with_interval"] else "-")
        out.append(f"| coverage of the 95 % interval, {key} ({c['case']}, N = {c['repeats']}) | {measured} | "
                   f"90 to 99 % or band consistent with 95 % | "
                   f"{'yes' if met else ('**no**' if met is False else 'n/a: ' + why)} |")
    return out


def render_coverage(c: dict) -> list[str]:
    rows = []
    for key, p in c["parameters"].items():
        why, _ = coverage_verdict(p)
        lo, hi = p["band_95"]
        shown = f"{100 * p['fraction']:.1f} % | {100 * lo:.1f} to {100 * hi:.1f} %" if p["with_interval"] else "- | -"
        rows.append(f"| {key} | {p['truth']:.6g} | {p['inside']} of {p['with_interval']} | {shown} | {why} |")
    return (["", "## Coverage of the calibration's intervals (bench/fit.py: coverage_case)", "",
             f"{c['case']}: {c['repeats']} noise realisations of the truth, each fitted from the defaults "
             f"(`python -m bench.run --only coverage`; {c['wall_time']:.0f} s, {len(c['failed'])} repeats failed).  "
             "A correct 95 % interval contains the truth in about 95 % of the fits; the band is Wilson's 95 % "
             "interval of that fraction.", "",
             "| parameter | truth | contained | coverage | 95 % band | verdict |", "|---|---|---|---|---|---|"]
            + rows)
