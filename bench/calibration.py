"""CasADi on compiled C against its virtual machine (figure8, same run), and the
cost of forward sensitivities through IDAS against the simulations that
forward differences need (same scenario, same run)."""
from __future__ import annotations

import os
import resource
import statistics
import time

from .common import ROOT

FIGURE8 = ROOT / "scenarios" / "figure8.toml"
HEADLAND = ROOT / "scenarios" / "headland_turn.toml"
TEN = ["bodies.V2.mass", "bodies.V1.mass", "bodies.V1.cm[0]", "cylinders.P1.friction+cylinders.P2.friction",
       "cylinders.P3.viscous+cylinders.P4.viscous", "pacejka.Fy.a3", "pacejka.Fx.a2",
       "circuit.central.relief_pressure", "tyre.relaxation_length_y", "tyre.vertical_stiffness"]


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def casadi_compiled_vs_vm(repeats: int = 3) -> dict:
    from dualsteer.runtime.simulation import simulate
    out = {}
    for mode in ("c", "vm"):
        os.environ["DUALSTEER_CASADI"] = mode
        simulate(FIGURE8, backend="casadi")          # warm: compile / build once
        runs = []
        for _ in range(repeats):
            c0 = _cpu()
            r = simulate(FIGURE8, backend="casadi")
            runs.append((r.stats["wall_time"], _cpu() - c0, r))
        runs.sort(key=lambda x: x[0])
        wall, cpu, r = runs[len(runs) // 2]
        out[mode] = {"integration": wall, "cpu_whole_simulate": cpu, "steps": r.stats["steps"],
                     "solver": r.stats["solver"], "real_time_factor": float(r.t[-1] / wall),
                     "integration_all": [x[0] for x in runs]}
    os.environ.pop("DUALSTEER_CASADI", None)
    out["speedup"] = out["vm"]["integration"] / out["c"]["integration"]
    return out


def sensitivity_cost(duration: float = 6.0, repeats: int = 5) -> dict:
    """Sensitivities to ten parameters (two of them ties) in one IDAS run, against
    the 11 plain simulations of forward differences, headland_turn (first
    ``duration`` s), CPU time of this process.

    Fair to the baseline: the same scenario, duration, tolerances and parameter
    set (loaded once, given to both), both warm (libraries compiled and loaded,
    the set's sensitivity library too: a one-time cost per set of parameters,
    measured separately), and the baseline on each backend, the faster one
    (numba + IDA) being the one the goal is measured against; the three are
    measured in turn, ``repeats`` times, medians reported."""
    from dualsteer.calibration.parameters import directions, parse_wrt, with_values
    from dualsteer.calibration.sensitivities import sensitivity
    from dualsteer.runtime.files import load_parameters, load_scenario
    from dualsteer.runtime.model import Model
    from dualsteer.runtime.simulation import default_parameters, simulate
    from dualsteer.runtime.solvers import sensitivity_library_compiled

    sc = load_scenario(HEADLAND)
    sc.duration = duration
    model = Model.load(sc.model)
    params = load_parameters(sc.params or default_parameters(model), model)
    wrt = parse_wrt(TEN)
    dirs = directions(params, wrt)
    # one-time: the set's library (compiled once per set of parameters and kept), timed on its own
    selected = sorted({i for d in dirs for i in d.entries})
    existed = sensitivity_library_compiled(model, selected)
    tic = time.perf_counter()
    sensitivity(sc, wrt, params=params)
    first = time.perf_counter() - tic
    for backend in ("numba", "casadi"):
        simulate(sc, params=params, backend=backend)

    def forward_differences(backend):
        simulate(sc, params=params, backend=backend)
        for d in dirs:
            simulate(sc, params=with_values(params, [d], [d.value * (1 + 1e-6)]), backend=backend)

    sensitivity(sc, wrt, params=params, per_step=False)
    runs = {"sensitivities": [], "per_point": [], "numba": [], "casadi": []}
    steps, point_steps = {}, {}
    for _ in range(repeats):
        for name in runs:
            tic, c0 = time.perf_counter(), _cpu()
            if name == "sensitivities":
                sens = sensitivity(sc, wrt, params=params)
                steps = sens.stats
            elif name == "per_point":
                point = sensitivity(sc, wrt, params=params, per_step=False)
                point_steps = point.stats
            else:
                forward_differences(name)
            runs[name].append((_cpu() - c0, time.perf_counter() - tic))
    accuracy = _accuracy(sc, params, dirs, wrt, sens, point)
    med = {name: (statistics.median(c for c, _ in r), statistics.median(w for _, w in r)) for name, r in runs.items()}
    plain_steps = {b: simulate(sc, params=params, backend=b).stats["steps"] for b in ("numba", "casadi")}
    fastest = min(("numba", "casadi"), key=lambda b: med[b][0])
    return {"scenario": f"headland_turn, first {duration:g} s", "directions": len(dirs), "repeats": repeats,
            "sensitivity_cpu": med["sensitivities"][0], "sensitivity_wall": med["sensitivities"][1],
            "sensitivity_steps": steps["steps"], "sensitivity_residual_evaluations": steps["residual_evaluations"],
            "sensitivity_integration_wall": steps["wall_time"],
            "sensitivity_initial_conditions_wall": steps["initial_conditions_time"],
            "sensitivity_outputs_wall": steps["outputs_time"],
            "forward_differences_cpu": med[fastest][0], "forward_differences_wall": med[fastest][1],
            "baseline_backend": fastest,
            "forward_differences": {b: {"cpu": med[b][0], "wall": med[b][1], "steps_per_run": plain_steps[b],
                                        "cpu_all": [c for c, _ in runs[b]]} for b in ("numba", "casadi")},
            "sensitivity_cpu_all": [c for c, _ in runs["sensitivities"]],
            "per_point": {"cpu": med["per_point"][0], "wall": med["per_point"][1], "steps": point_steps["steps"],
                          "residual_evaluations": point_steps["residual_evaluations"],
                          "ratio": med["per_point"][0] / med[fastest][0]},
            "accuracy": accuracy,
            "first_call_wall": first, "set_library_compiled_in_first_call": not existed,
            "ratio": med["sensitivities"][0] / med[fastest][0],
            "ratio_casadi": med["sensitivities"][0] / med["casadi"][0]}


FD_STEPS = (1e-6, 3e-3)    # relative steps of forward differences: the timed one, and about sqrt(rtol)


def _accuracy(sc, params, dirs, wrt, step, point) -> dict:
    """Errors of the sensitivities (per step, per point) and of one-sided forward
    differences (relative steps FD_STEPS, numba + IDA) at the scenario's tolerances,
    against sensitivities at rtol 1e-10: per output channel and direction, the
    largest error over time as a fraction of the channel's largest sensitivity
    to any of the directions (value x d channel / d value); median, 99th
    percentile and largest over the pairs."""
    import copy

    import numpy as np
    from dualsteer.calibration.parameters import with_values
    from dualsteer.calibration.sensitivities import sensitivity
    from dualsteer.runtime.simulation import simulate

    tight = copy.deepcopy(sc)
    tight.solver.rtol, tight.solver.atol = 1e-10, 1e-5
    ref = sensitivity(tight, wrt, params=params, per_step=False)
    names = ref.result.model.output_names
    base = simulate(sc, params=params, backend="numba")
    fd = {}
    for rel in FD_STEPS:
        for d in dirs:
            h = rel * abs(d.value)
            up = simulate(sc, params=with_values(params, [d], [d.value + h]), backend="numba")
            fd[rel, d.name] = (up.outputs - base.outputs) / h * d.value
    out = {"reference": "IDAS sensitivities per point, rtol 1e-10", "pairs": 0, "fd_steps": list(FD_STEPS)}
    for label, get in (("per_step", lambda ch, k: step.relative(ch, k)),
                       ("per_point", lambda ch, k: point.relative(ch, k)),
                       *((f"forward_differences_{rel:g}", lambda ch, k, rel=rel: fd[rel, k][:, names.index(ch)])
                         for rel in FD_STEPS)):
        errs = []
        for ch in names:
            peak = max(np.max(np.abs(ref.relative(ch, d.name))) for d in dirs)
            if peak > 0:
                errs += [np.max(np.abs(get(ch, d.name) - ref.relative(ch, d.name))) / peak for d in dirs]
        out[label] = {"median": float(np.median(errs)), "p99": float(np.quantile(errs, 0.99)),
                      "max": float(np.max(errs))}
        out["pairs"] = len(errs)
    return out


def run() -> dict:
    return {"casadi": casadi_compiled_vs_vm(), "sensitivities": sensitivity_cost()}


def render(c: dict) -> list[str]:
    cc, vm, s = c["casadi"]["c"], c["casadi"]["vm"], c["sensitivities"]
    pp, acc = s["per_point"], s["accuracy"]
    return ["", "## CasADi: compiled C against the virtual machine (figure8, same run)", "",
            "| CasADi + IDAS | integration wall [s] | real-time factor | steps |", "|---|---|---|---|",
            f"| compiled C (generated/<model>/__pycache__, cached) | {cc['integration']:.2f} | "
            f"{cc['real_time_factor']:.1f} x | {cc['steps']:,} |",
            f"| SX virtual machine (baseline) | {vm['integration']:.2f} | {vm['real_time_factor']:.1f} x | "
            f"{vm['steps']:,} |", "",
            f"Compiled C is {c['casadi']['speedup']:.1f} x faster than the virtual machine.", "",
            "## Sensitivities and calibration", "",
            f"Forward sensitivities to {s['directions']} parameters in one IDAS run against the "
            f"{s['directions'] + 1} plain runs of forward differences ({s['scenario']}; the same parameter set, "
            f"tolerances and duration; warm; CPU time of the process, median of {s['repeats']} interleaved "
            "repeats):", "",
            "| method | CPU [s] | wall [s] | steps |", "|---|---|---|---|",
            f"| IDAS forward sensitivities, compiled C, linearised per step | {s['sensitivity_cpu']:.3f} | "
            f"{s['sensitivity_wall']:.3f} | {s['sensitivity_steps']:,} |",
            f"| the same, linearised at every Newton iterate (per point) | {pp['cpu']:.3f} | {pp['wall']:.3f} | "
            f"{pp['steps']:,} |"] + [
            f"| forward differences, {s['directions'] + 1} runs, {label} | {fd[b]['cpu']:.3f} | {fd[b]['wall']:.3f} | "
            f"{s['directions'] + 1} x {fd[b]['steps_per_run']:,} |"
            for b, label in (("numba", "numba + IDA"), ("casadi", "CasADi + IDAS, compiled C"))
            for fd in [s["forward_differences"]]] + ["",
            f"Ratio sensitivities / forward differences on the faster backend ({s['baseline_backend']}): "
            f"**{s['ratio']:.2f}** (goal <= 0.3; per point {pp['ratio']:.2f}); against CasADi + IDAS: "
            f"{s['ratio_casadi']:.2f}.  The first call "
            "for a new set of parameters compiles its library (here "
            f"{'compiled' if s['set_library_compiled_in_first_call'] else 'already compiled'}; "
            f"first call {s['first_call_wall']:.1f} s wall), a one-time cost per set like numba's cache.", "",
            f"Where the sensitivity run's time goes (wall, last repeat): IDAS integration "
            f"{s['sensitivity_integration_wall']:.3f} s ({s['sensitivity_steps']:,} steps, "
            f"{s['sensitivity_residual_evaluations']:,} residual evaluations of the DAE with its "
            f"{s['directions']} sensitivity copies, each a linear solve for {s['directions'] + 1} right-hand sides), "
            f"initial state and its derivatives {s['sensitivity_initial_conditions_wall']:.3f} s, output channels "
            f"and their sensitivities {s['sensitivity_outputs_wall']:.3f} s.  The sensitivities are in IDAS's "
            f"error test: {s['sensitivity_steps'] / s['forward_differences']['casadi']['steps_per_run']:.2f} x the "
            "steps of the plain CasADi run.", "",
            f"Accuracy at these tolerances, against IDAS sensitivities at rtol 1e-10 ({acc['pairs']:,} pairs of "
            "output channel and direction; per pair the largest error over time as a fraction of the channel's "
            "largest sensitivity to any direction):", "",
            "| method | median | 99th percentile | largest |", "|---|---|---|---|"] + [
            f"| {label} | {acc[key]['median']:.1e} | {acc[key]['p99']:.1e} | {acc[key]['max']:.1e} |"
            for key, label in (("per_step", "sensitivities, linearised per step"),
                               ("per_point", "sensitivities, per point"),
                               *((f"forward_differences_{rel:g}", f"forward differences, step {rel:g} x value "
                                  f"(numba){' (the timed ones)' if i == 0 else ''}")
                                 for i, rel in enumerate(acc.get("fd_steps", [])))) if key in acc] + ["",
            "Forward differences at the same tolerances are only accurate to about rtol / step; the "
            "sensitivities are accurate to the integration tolerance (tests/test_sensitivities.py checks 1e-4 "
            "against central differences at rtol 1e-10, and per step against per point)."]
