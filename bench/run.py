"""``make bench``: the whole benchmark suite -> bench/results.json and
docs/performance.md (+ docs/img/performance/scaling.png).
``python -m bench.run [--quick] [--only PART,...]`` (--quick: one repeat, no C
code, no scaling; --only: measure only these parts (derive, compilation,
evaluation, simulation, steps, sweep, calibration, fit, coverage, ipopt, hydraulics, fmu,
driving, estimation, mhe, explore, scaling) and
keep the others from bench/results.json)."""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time

from . import (
    calibration,
    driving,
    estimation,
    evaluation,
    explore,
    fit,
    fmu,
    hydraulics,
    ipopt,
    mhe,
    simulation,
    steps,
    sweep,
)
from .common import ROOT, in_fresh_process, machine, repeated_fresh

RESULTS = ROOT / "bench" / "results.json"
DOC = ROOT / "docs" / "performance.md"
IMG = ROOT / "docs" / "img" / "performance"


PARTS = ("derive", "compilation", "evaluation", "simulation", "steps", "sweep", "calibration", "fit", "coverage",
         "ipopt", "hydraulics", "fmu", "driving", "estimation", "mhe", "explore", "scaling")


def measure(quick: bool, parts=PARTS, previous: dict | None = None) -> dict:
    repeats = 1 if quick else 3
    res = dict(previous or {})
    res.update({"machine": machine(), "quick": quick})
    tic = time.perf_counter()
    if "derive" in parts:
        res["derive"] = repeated_fresh("derive", repeats, "tractor")          # empty mechanics cache each
        with tempfile.TemporaryDirectory(prefix="bench-mechanics-") as cache:
            in_fresh_process("derive", "tractor", cache)                      # fills it
            res["derive_circuit_only"] = repeated_fresh("derive", max(repeats, 3), "tractor", cache)
        res["derive_naive"] = in_fresh_process("derive_naive", "tractor")
    if "compilation" in parts:
        with tempfile.TemporaryDirectory(prefix="bench-numba-") as cache:
            env = {"NUMBA_CACHE_DIR": cache}
            res["numba_cold"] = in_fresh_process("numba_import", "tractor", env=env)
            res["numba_warm"] = repeated_fresh("numba_import", max(repeats, 3), "tractor", env=env)
        res["casadi_build"] = repeated_fresh("casadi_build", repeats, "tractor")
    library = None
    c_dir = tempfile.TemporaryDirectory(prefix="bench-c-")
    if not quick and "compilation" in parts:
        res["casadi_c"] = in_fresh_process("casadi_c", "tractor", c_dir.name)
        library = res["casadi_c"]["library"]
    if "evaluation" in parts:
        res["evaluation"] = evaluation.run(library)
    if "simulation" in parts:
        res["simulation"] = simulation.run()
    if "steps" in parts:
        IMG.mkdir(parents=True, exist_ok=True)
        res["steps"] = steps.run(IMG / "steps.png")
    if "sweep" in parts:
        res["sweep"] = sweep.run(quick)
    if "calibration" in parts:
        res["calibration"] = calibration.run()
    if "fit" in parts:
        res["fit"] = fit.run(1 if quick else 3)
    if "coverage" in parts:
        res["coverage"] = fit.coverage_case(10 if quick else fit.COVERAGE_REPEATS)
    if "ipopt" in parts:
        res["ipopt"] = ipopt.run()
    if "hydraulics" in parts:
        res["hydraulics"] = hydraulics.run(quick)
    if "fmu" in parts:
        res["fmu"] = fmu.run(quick)
    if "driving" in parts:
        res["driving"] = driving.run(quick)
    if "estimation" in parts:
        res["estimation"] = estimation.run(quick)
    if "mhe" in parts:
        res["mhe"] = mhe.run(quick)
    if "explore" in parts:
        res["explore"] = explore.run(quick)
    if not quick and "scaling" in parts:
        res["scaling"] = [in_fresh_process("chain", str(n)) for n in (2, 3, 4)]
    c_dir.cleanup()
    wall = time.perf_counter() - tic
    if previous and set(parts) != set(PARTS):       # a partial run: the suite's wall time stays the last full one
        res["suite_wall"] = previous.get("suite_wall", wall)
        res["remeasured"] = {"parts": list(parts), "wall": wall, "date": res["machine"]["date"]}
    else:
        res["suite_wall"] = wall
        res.pop("remeasured", None)
    res["parts"] = list(parts)
    return res


TARGETS = [
    ("full derive + emit of both backends (tractor)", lambda r: r["derive"]["wall"], "<", 15.0, "s"),
    ("circuit-only regeneration of the tractor (mechanics from the cache)",
     lambda r: r["derive_circuit_only"]["wall"], "<", 5.0, "s"),
    ("numba residual evaluation", lambda r: 1e6 * r["evaluation"]["numba"]["residual_python_call"], "<", 3.0, "us"),
    ("numba residual vs sympy.lambdify (cse=True)", lambda r: r["evaluation"]["lambdify"]["residual"]
     / r["evaluation"]["numba"]["residual_python_call"], ">", 100.0, "x"),
    ("figure8 real-time factor, numba + IDA (warm; goal 200 x)",
     lambda r: r["simulation"]["numba"]["real_time_factor"], ">=", 100.0, "x"),
    ("standing still 1 s, settled, valves closed, gamma 0.35 rad: IDA steps",
     lambda r: r["steps"]["standing_still"]["steps"], "<=", 100, "steps"),
    ("end stops: largest travel past the stroke in figure8",
     lambda r: 1e3 * max(r["steps"]["overtravel"].values()), "<=", 0.5, "mm"),
    ("figure8 real-time factor, CasADi IDAS", lambda r: r["simulation"]["casadi"]["real_time_factor"],
     ">", 50.0, "x"),
    ("figure8 CasADi compiled C vs its virtual machine (same run)", lambda r: r["calibration"]["casadi"]["speedup"],
     ">", 1.0, "x"),
    ("sensitivities to 10 parameters vs the 11 runs of forward differences (CPU, faster backend)",
     lambda r: r["calibration"]["sensitivities"]["ratio"], "<=", 0.3, "x"),
    ("fit of figure8 (25 s) + headland_turn (10 s) from the defaults, multiple shooting (median wall)",
     lambda r: r["fit"]["multiple_wall_median"], "<=", 60.0, "s"),
    ("warm `dualsteer simulate scenarios/figure8.toml` process", lambda r: r["simulation"]["cli_with_plots"]["wall"],
     "<", 1.5, "s"),
    ("numba cold compile", lambda r: r["numba_cold"]["module"], "<", 10.0, "s"),
    ("numba cache-warm start (import numba + module)", lambda r: r["numba_warm"]["wall"], "<", 0.5, "s"),
    ("sweep throughput, 2 workers vs 1 (headland turn)", lambda r: r["sweep"]["tractor"]["throughput_ratio"],
     ">", 1.7, "x"),
    ("sweep per-run overhead over bare simulate (headland turn, 1 worker)",
     lambda r: 100 * r["sweep"]["tractor"]["overhead"], "<", 10.0, "%"),
    ("realistic circuit, numba + IDA: real-time factor of its slowest scenario",
     lambda r: hydraulics.slowest_numba(r["hydraulics"]), ">=", 5.0, "x"),
    ("figure8 through the exported FMU in FMPy, 10 ms communication steps: real-time factor",
     lambda r: r["fmu"]["fmu"]["real_time_factor"], ">=", 50.0, "x"),
    ("closed-loop headland turn (simple circuit, driver at 20 Hz), numba + IDA: real-time factor",
     lambda r: r["driving"]["simple"]["numba_stepping"]["real_time_factor"], ">=", 20.0, "x"),
    ("extended Kalman filter at 100 Hz on headland_turn (estimation/): real-time factor",
     lambda r: r["estimation"]["real_time_factor"], ">=", 5.0, "x"),
    ("moving-horizon estimation, 1 s window, 100 Hz, headland_turn (estimation/mhe.py): real-time factor",
     lambda r: r["mhe"]["real_time_factor"], ">=", 1.0, "x"),
    ("ds.explore: a slider's change to the figures updated, headland turn, model warm (figures made ahead)",
     lambda r: r["explore"]["prepared"]["wall"], "<=", 0.5, "s"),
]


def _f(x, d=3):
    return f"{x:.{d}g}"


def render(r: dict) -> str:
    m = r["machine"]
    d, dn = r["derive"], r["derive_naive"]
    ev, sim = r["evaluation"], r["simulation"]
    L = ["# Performance", "",
         "Generated by `make bench` (`python -m bench.run`); do not edit by hand.  Every figure is the",
         "median of repeated runs (repeats given), with a baseline measured in the same run.  Raw numbers:",
         "`bench/results.json`.", "",
         f"Machine: {m['cpu']}, {m['cores']} cores, {m['system']}, Python {m['python']}; "
         + ", ".join(f"{k} {v}" for k, v in m["versions"].items()) + f"; {m['date']}.",
         f"Suite wall time: {r['suite_wall']:.0f} s."
         + (f"  Re-measured on {r['remeasured']['date']}: {', '.join(r['remeasured']['parts'])} "
            f"({r['remeasured']['wall']:.0f} s; the machine line is that run's)." if r.get("remeasured") else ""),
         "", "## Targets", "",
         "| target | measured | goal | met |", "|---|---|---|---|"]
    for name, get, op, goal, unit in TARGETS:
        try:
            value = get(r)
        except (KeyError, TypeError):
            continue
        ok = {"<": value < goal, "<=": value <= goal, ">": value > goal, ">=": value >= goal}[op]
        L.append(f"| {name} | {_f(value)} {unit} | {op} {goal:g} {unit} | {'yes' if ok else '**no**'} |")
    if "coverage" in r:
        L += fit.coverage_targets(r["coverage"])
    L += ["", "## Derivation (full tractor, fresh process each)", "",
          f"`dualsteer derive --model tractor` with an empty mechanics cache: **{d['wall']:.1f} s** (repeats "
          f"{d['repeats']}: " + ", ".join(f"{x:.1f}" for x in d["wall_all"]) + " s).", "",
          "| stage | time [s] |", "|---|---|"]
    for stage, sec in d["timings"].items():
        L.append(f"| {stage.strip()}{' (part of the above)' if stage.startswith('  ') else ''} | {sec:.2f} |")
    if "derive_circuit_only" in r:
        w = r["derive_circuit_only"]
        L += ["", "Circuit-only regeneration (what a change in derive/hydraulics/ or derive/circuits/ costs): the "
              "mechanics part comes from the cache (derive/mechanics_cache.py, keyed by the mechanics' own "
              f"sources), only the circuit is derived: **{w['wall']:.2f} s** (repeats {w['repeats']}: "
              + ", ".join(f"{x:.2f}" for x in w["wall_all"]) + f" s; {d['wall'] / w['wall']:.0f} x faster than "
              "the full derivation above; both include importing sympy).", "",
              "| stage | time [s] |", "|---|---|"]
        L += [f"| {stage.strip()} | {sec:.2f} |" for stage, sec in w["timings"].items()]
    c = d["counts"]
    L += ["", "| size | value |", "|---|---|",
          f"| residual operations after CSE | {c['residual_operations']:,} "
          f"({c['residual_assignments']:,} assignments) |",
          f"| residual operations without CSE (expression tree, baseline) | {dn['tree_operations']:,} "
          f"({dn['tree_operations'] / c['residual_operations']:.0f} x) |",
          f"| forward-mode Jacobian terms | {c['tangent_terms']:,} ({c['jacobian_nonzeros']} structural nonzeros) |",
          f"| output operations after CSE | {c['output_operations']:,} |"]
    for name, size in d["sizes"].items():
        L.append(f"| generated {name} | {size / 1024:.0f} KiB |")
    L += ["", f"Baseline (no CSE): formulating the same equations {dn['formulate']:.1f} s, substituting the "
          f"definitions into the residual {dn['substitute']:.1f} s and printing it as Python {dn['print']:.1f} s"
          + (f" (extrapolated from {dn['rows_printed']} of {dn['rows']} rows)" if dn.get("print_extrapolated") else "")
          + " "
          f"({dn['printed_bytes'] / 1e6:.1f} MB of source, {dn['printed_bytes'] / d['sizes']['numba_model.py']:.0f} x "
          "the generated numba module, which also holds the Jacobian and outputs); such a file is not compilable "
          "by numba in practice.", "",
          "## Compilation", "", "| step | time [s] |", "|---|---|",
          f"| numba cold compile of the generated module (empty cache) | {r['numba_cold']['module']:.1f} |",
          f"| numba cache-warm start: import numba | {r['numba_warm']['import_numba']:.2f} |",
          f"| numba cache-warm start: load the module's compiled functions | {r['numba_warm']['module']:.2f} |",
          f"| CasADi: import | {r['casadi_build']['import_casadi']:.2f} |",
          "| CasADi: construct residual, iteration matrix and outputs Functions | "
          f"{r['casadi_build']['construct']:.2f} |"]
    if "casadi_c" in r:
        cc = r["casadi_c"]
        L.append(f"| CasADi C code generation (residual + iteration matrix, {cc['c_bytes'] / 1e6:.1f} MB of C) | "
                 f"{cc['generate']:.1f} |")
        L.append(f"| gcc -O1 of that C | {cc['compile']:.1f} |")
    base = ev["lambdify"]["residual"]
    nb = ev["numba"]
    L += ["", "## Evaluation (one call from Python, full tractor)", "",
          "| function | backend | time [us] | vs sympy.lambdify |", "|---|---|---|---|",
          f"| residual | sympy.lambdify, numpy, cse=True (baseline) | {1e6 * base:.1f} | 1 |",
          f"| residual | numba | {1e6 * nb['residual_python_call']:.2f} | {base / nb['residual_python_call']:.0f} x |",
          f"| residual | numba, called in a numba loop | {1e6 * nb['residual_in_loop']:.2f} | "
          f"{base / nb['residual_in_loop']:.0f} x |",
          f"| residual | CasADi virtual machine | {1e6 * ev['casadi']['vm_residual']:.1f} | "
          f"{base / ev['casadi']['vm_residual']:.0f} x |"]
    if "c_residual" in ev["casadi"]:
        L.append(f"| residual | CasADi compiled C | {1e6 * ev['casadi']['c_residual']:.1f} | "
                 f"{base / ev['casadi']['c_residual']:.0f} x |")
    jbase = ev["lambdify"].get("iteration_matrix_fd")
    rows = [("numba (exact, forward mode)", nb["iteration_matrix"]),
            ("CasADi virtual machine (exact, AD)", ev["casadi"]["vm_iteration_matrix"])]
    if "c_iteration_matrix" in ev["casadi"]:
        rows.append(("CasADi compiled C (exact, AD)", ev["casadi"]["c_iteration_matrix"]))
    if jbase:
        L.append(f"| iteration matrix | sympy.lambdify residual + forward differences, 1 + 2n calls (baseline) | "
                 f"{1e6 * jbase:.0f} | 1 |")
    for label, value in rows:
        L.append(f"| iteration matrix | {label} | {1e6 * value:.0f} | "
                 f"{f'{jbase / value:.0f} x' if jbase else ''} |")
    L += ["", f"lambdify baseline built in {ev['lambdify']['build']:.1f} s; it agrees with the numba residual to "
          f"{ev['lambdify']['agrees']:.1e} (relative).", "",
          "## Simulation: figure8 (25 s simulated) and the headland turn", "",
          "| run | wall [s] | steps | residual / Jacobian evaluations | real-time factor |", "|---|---|---|---|---|"]
    for key, label in (("numba", "numba + IDA (scikit-sundae)"), ("casadi", "CasADi + IDAS"),
                       ("headland_numba", "headland_turn (10 s), numba + IDA"),
                       ("headland_casadi", "headland_turn (10 s), CasADi + IDAS")):
        if key not in sim:
            continue
        s = sim[key]
        evals = f"{s['residual_evaluations']} / {s['jacobian_evaluations']}" if s["residual_evaluations"] else "-"
        L.append(f"| {label} | {s['integration']:.2f} (whole `simulate` {s['wall_total']:.2f}) | {s['steps']:,} | "
                 f"{evals} | {s['real_time_factor']:.1f} x |")
    for key in ("solve_ivp_BDF", "solve_ivp_Radau"):
        s = sim[key]
        status = "finished" if s["finished"] else f"stopped at t = {s['reached']:.2f} s"
        L.append(f"| baseline: scipy solve_ivp {s['method']}, explicit ODE, first {s['horizon']:g} s "
                 f"({status}) | {s['wall']:.1f} | - | "
                 f"{s['rhs_calls']:,} right-hand sides | {s['real_time_factor']:.2f} x |")
    ratio = sim["numba"]["real_time_factor"] / sim["solve_ivp_BDF"]["real_time_factor"]
    L += ["", f"numba + IDA runs {ratio:.0f} x faster than solve_ivp BDF (per simulated second).", "",
          "Whole process `dualsteer simulate scenarios/figure8.toml` (warm caches): "
          f"{sim['cli_with_plots']['wall']:.2f} s "
          f"with the PNG plots, {sim['cli_no_plots']['wall']:.2f} s with `--no-plots`"
          + (f", {sim['import_dualsteer']['wall']:.2f} s for a bare `python -c \"import dualsteer\"` "
             f"(median of {sim['import_dualsteer']['repeats']}, interleaved)." if "import_dualsteer" in sim
             else " (median of 3).")]
    if "scaling" in r:
        L += ["", "## Scaling: a chain of articulated units (derive/chain.py)", "",
              "| units | bodies | states | derive + emit [s] | Kane + DAE [s] | Jacobian [s] | residual ops | "
              "CasADi residual [us] |", "|---|---|---|---|---|---|---|---|"]
        for s in r["scaling"]:
            L.append(f"| {s['units']} | {s['bodies']} | {s['states']} | {s['wall']:.1f} | {s['kane_and_dae']:.1f} | "
                     f"{s['jacobian_and_outputs']:.1f} | {s['residual_operations']:,} | "
                     f"{1e6 * s['casadi_residual_eval']:.0f} |")
        L += ["", "![scaling](img/performance/scaling.png)"]
    if "steps" in r:
        L += steps.render(r["steps"], "img/performance/steps.png")
    if "sweep" in r:
        L += sweep.render(r["sweep"])
    if "calibration" in r:
        L += calibration.render(r["calibration"])
    if "fit" in r:
        L += fit.render(r["fit"])
    if "coverage" in r:
        L += fit.render_coverage(r["coverage"])
    if "ipopt" in r:
        L += ipopt.render(r["ipopt"])
    if "hydraulics" in r:
        L += hydraulics.render(r["hydraulics"])
    if "fmu" in r:
        L += fmu.render(r["fmu"])
    if "driving" in r:
        L += driving.render(r["driving"])
    if "estimation" in r:
        L += estimation.render(r["estimation"])
    if "mhe" in r:
        L += mhe.render(r["mhe"])
    if "explore" in r:
        L += explore.render(r["explore"])
    return "\n".join(L) + "\n"


def scaling_figure(r: dict) -> None:
    from matplotlib.figure import Figure
    IMG.mkdir(parents=True, exist_ok=True)
    s = r["scaling"]
    bodies = [x["bodies"] for x in s]
    fig = Figure(figsize=(9, 3.5))
    a1, a2 = fig.subplots(1, 2)
    a1.plot(bodies, [x["wall"] for x in s], "o-", label="derive + emit")
    a1.plot(bodies, [x["kane_and_dae"] for x in s], "s--", label="Kane + DAE")
    a1.set_xlabel("bodies")
    a1.set_ylabel("time [s]")
    a2.plot(bodies, [x["residual_operations"] / 1e3 for x in s], "o-", label="residual ops [1000]")
    a2.plot(bodies, [1e6 * x["casadi_residual_eval"] / 10 for x in s], "s--", label="CasADi residual [10 us]")
    a2.set_xlabel("bodies")
    for ax in (a1, a2):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Chain of 2, 3, 4 articulated units")
    fig.tight_layout()
    fig.savefig(IMG / "scaling.png", dpi=90)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.run", description=__doc__)
    parser.add_argument("--quick", action="store_true", help="one repeat, no C code, no scaling")
    parser.add_argument("--only", type=lambda v: v.split(","), default=list(PARTS),
                        help=f"comma-separated parts to measure ({', '.join(PARTS)}); the others are kept "
                             "from bench/results.json")
    args = parser.parse_args(argv)
    unknown = set(args.only) - set(PARTS)
    if unknown:
        parser.error(f"--only: unknown part {sorted(unknown)[0]!r} (allowed: {', '.join(PARTS)})")
    previous = json.loads(RESULTS.read_text()) if set(args.only) != set(PARTS) and RESULTS.exists() else None
    r = measure(args.quick, args.only, previous)
    RESULTS.write_text(json.dumps(r, indent=1) + "\n")
    if "scaling" in r:
        scaling_figure(r)
    DOC.write_text(render(r))
    print(f"{DOC} and {RESULTS} written ({r.get('remeasured', {}).get('wall', r['suite_wall']):.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
