"""The benchmark suite's pieces that can be checked without timing anything:
the chain model it scales with, and the report it renders."""
import json

from bench import run


def test_chain_of_units_has_the_expected_structure():
    from dualsteer.derive.chain import build_chain
    for units in (1, 3):
        asm = build_chain({"units": units})
        assert len(asm.bodies) == 3 * units + 4 * (units - 1)     # frame + 2 wheels, 2 cylinders per pin
        assert len(asm.cylinders) == 2 * (units - 1)


def test_report_has_every_target_and_baseline(tmp_path):
    sample = {
        "machine": {"cpu": "cpu", "cores": 2, "system": "linux", "python": "3.11", "versions": {"numba": "0"},
                    "date": "2026-12-14"},
        "suite_wall": 10.0,
        "derive": {"wall": 20.0, "wall_all": [19.0, 20.0, 21.0], "repeats": 3,
                   "timings": {"build system": 1.0, "  kane": 0.5},
                   "counts": {"residual_operations": 100, "residual_assignments": 10, "tangent_terms": 50,
                              "jacobian_nonzeros": 5, "output_operations": 20},
                   "sizes": {"numba_model.py": 1000}},
        "derive_circuit_only": {"wall": 2.0, "wall_all": [1.9, 2.0, 2.1], "repeats": 3,
                                "timings": {"mechanics from cache": 0.1, "connect circuit": 0.1}},
        "derive_naive": {"tree_operations": 10000, "formulate": 1.0, "substitute": 1.0, "print": 1.0,
                         "printed_bytes": 50000},
        "numba_cold": {"module": 12.0}, "numba_warm": {"wall": 0.4, "import_numba": 0.3, "module": 0.1},
        "casadi_build": {"import_casadi": 0.1, "construct": 1.0},
        "evaluation": {"numba": {"residual_python_call": 2e-6, "residual_in_loop": 1.5e-6, "iteration_matrix": 1e-4},
                       "casadi": {"vm_residual": 1e-4, "vm_iteration_matrix": 3e-4},
                       "lambdify": {"residual": 1e-3, "build": 5.0, "agrees": 1e-15}},
        "simulation": {k: {"integration": 1.0, "wall_total": 1.2, "steps": 100, "residual_evaluations": 300,
                           "jacobian_evaluations": 30, "real_time_factor": 25.0} for k in ("numba", "casadi")},
    }
    def spread(median, low=None, high=None):
        low, high = median if low is None else low, median if high is None else high
        return {"median": median, "min": low, "max": high, "all": [low, median, high]}

    sample["sweep"] = {"tractor": {
        "runs": 64, "repeats": 5, "duration": 10.0,
        "startup": {"1": {"cluster_start": 2.0, "model_load": 1.0}, "2": {"cluster_start": 2.5, "model_load": 1.5}},
        "per_run": {"bare": spread(0.08, 0.079, 0.09), "one": spread(0.0825), "pair": spread(0.042),
                    "two": spread(0.043), "plain": spread(0.081)},
        "overhead": 0.031, "overhead_spread": spread(0.031, 0.012, 0.05),
        "cpu_overhead": 0.02, "cpu_overhead_spread": spread(0.02, 0.01, 0.03),
        "worker_cpu_overhead": spread(0.015), "two_overhead": spread(0.024), "plain_overhead": spread(0.018),
        "throughput_ratio": 1.92, "throughput_ratio_spread": spread(1.92, 1.81, 1.95),
        "bare_ratio": spread(1.9), "other_load": spread(0.05, 0.0, 0.3), "tasks": {"one": 8, "two": 16},
        "quiet": {"waited": 12.0, "reached": 4},
        "fastest": {"overhead": 0.021, "throughput_ratio": 1.88, "bare_ratio": 1.93}}}
    sample["simulation"]["cli_with_plots"] = {"wall": 2.0}
    sample["simulation"]["cli_no_plots"] = {"wall": 1.5}
    sample["simulation"]["import_dualsteer"] = {"wall": 0.1, "repeats": 5}
    for m in ("BDF", "Radau"):
        sample["simulation"][f"solve_ivp_{m}"] = {"method": m, "horizon": 2.0, "finished": True, "reached": 2.0,
                                                  "wall": 10.0, "rhs_calls": 1000, "real_time_factor": 0.2}
    record = {"modes": [{"frequency": 19.5, "damping": 0.03, "states": ["spin_FL_dot"]}], "steps": 3000,
              "error_test_failures": 10, "convergence_failures": 5, "h_median": 0.005,
              "h_max": 0.02, "max_step": 0.02, "at_max_step": 900, "rtol": 1e-5, "atol": 1.0,
              "table": [{"state": "p_central_pump", "block": "x", "dominant_steps": 700, "mean_share": 0.2}]}
    sample["steps"] = {
        "record": record, "earlier": dict(record, steps=45000),
        "standing_still": {"steps": 80, "residual_evaluations": 100, "jacobian_evaluations": 7, "wall": 0.01,
                           "gamma_moved": 1e-6},
        "standing_still_from_tank": {"steps": 150},
        "overtravel": {"P1": 3.6e-4, "P2": 3.2e-4, "P3": 2.1e-4, "P4": 2.2e-4},
        "reverted": [{"reverted": "no carcass damping", "steps": 7800, "jacobian_evaluations": 300, "wall": 0.5,
                      "complete": True, "overtravel": 3.6e-4}]}
    sample["calibration"] = {
        "casadi": {"c": {"integration": 0.5, "real_time_factor": 50.0, "steps": 100, "solver": "c"},
                   "vm": {"integration": 4.0, "real_time_factor": 6.25, "steps": 100, "solver": "vm"},
                   "speedup": 8.0},
        "sensitivities": {"scenario": "headland_turn, first 6 s", "directions": 10, "repeats": 5,
                          "sensitivity_wall": 3.0, "sensitivity_cpu": 3.0, "sensitivity_steps": 100,
                          "forward_differences_wall": 10.0, "forward_differences_cpu": 10.0,
                          "baseline_backend": "numba",
                          "forward_differences": {"numba": {"cpu": 10.0, "wall": 10.0, "steps_per_run": 90},
                                                  "casadi": {"cpu": 12.0, "wall": 12.0, "steps_per_run": 80}},
                          "first_call_wall": 2.0, "set_library_compiled_in_first_call": True,
                          "sensitivity_integration_wall": 2.5, "sensitivity_residual_evaluations": 300,
                          "sensitivity_initial_conditions_wall": 0.1, "sensitivity_outputs_wall": 0.1,
                          "ratio": 0.3, "ratio_casadi": 0.25,
                          "per_point": {"cpu": 3.5, "wall": 3.5, "steps": 110, "residual_evaluations": 350,
                                        "ratio": 0.35},
                          "accuracy": {"reference": "r", "pairs": 20,
                                       **{k: {"median": 1e-4, "p99": 1e-2, "max": 3e-2}
                                          for k in ("per_step", "per_point")},
                                       "fd_steps": [1e-6, 3e-3],
                                       "forward_differences_1e-06": {"median": 2.0, "p99": 50.0, "max": 90.0},
                                       "forward_differences_0.003": {"median": 1e-2, "p99": 0.1, "max": 0.2}}}}
    timing = {"simulated": 8.0, "integration": 0.8, "real_time_factor": 10.0, "steps": 12000,
              "residual_evaluations": 20000, "jacobian_evaluations": 900}
    sample["hydraulics"] = {"scenarios": {n: {"numba": dict(timing), "casadi": dict(timing, real_time_factor=4.0)}
                                          for n in ("headland_turn_orbitrol", "step_steer", "circle")},
                            "figure8_simple": dict(timing, simulated=25.0, real_time_factor=200.0)}
    sample["hydraulics"]["scenarios"]["circle"]["numba"]["real_time_factor"] = 6.5
    sample["fmu"] = {"repeats": 5, "simulated": 25.0, "communication_step": 0.01, "export_wall": 3.0,
                     "fmu": {"wall": 0.4, "whole": 0.5, "real_time_factor": 62.5, "steps": 4000,
                             "residual evaluations": 6000, "iteration matrices": 300},
                     "native": {"wall": 0.25, "whole": 0.3, "real_time_factor": 100.0, "steps": 3856,
                                "residual evaluations": 4966, "iteration matrices": 280},
                     "ratio": 0.625, "largest_position_difference": 4e-4, "largest_angle_difference": 1e-4}
    fitted = {"shooting": "multiple", "converged": True, "wall": 50.0, "iterations": 5, "cost": 6400.0,
              "expected_cost": 6484.0, "inside": {f"k{i}": True for i in range(7)}, "unidentifiable": ["u"],
              "problems": []}
    sample["fit"] = {"case": "figure8 + headland_turn", "load_average_before": [1.0, 1.0, 1.0], "multiple": [fitted],
                     "multiple_wall_median": 50.0, "ratio_single_over_multiple": 1.6,
                     "single": {"shooting": "single", "converged": False, "wall": 80.0, "why": "30 iterations"}}
    driven = {"loop": 0.6, "real_time_factor": 30.0, "steps": 2800, "restarts": 0,
              "final": {"lateral_error_m": -0.007, "heading_error_rad": 0.0003}}
    sample["driving"] = {"baseline_open_loop": dict(timing, real_time_factor=40.0, steps=2204),
                         "simple": {"numba_stepping": driven,
                                    "numba_restart": dict(driven, loop=2.4, real_time_factor=7.5, restarts=360)},
                         "orbitrol": {"numba_stepping": dict(driven, real_time_factor=3.5)},
                         "restart_overhead_per_sample": 0.005}
    sample["estimation"] = {"baseline_simulation": dict(timing, integration=0.5, real_time_factor=20.0),
                            "filter_wall": 5.0, "filter_all": [5.0], "steps": 1001, "span": 10.0,
                            "real_time_factor": 2.0, "per_step_ms": 5.0, "vs_simulation": 10.0, "repeats": 1}
    sample["mhe"] = {"baseline_simulation": dict(timing, integration=0.5, real_time_factor=20.0, simulated=10.0),
                     "mhe_wall": 40.0, "mhe_all": [40.0], "span": 2.0, "steps": 201, "real_time_factor": 0.04,
                     "overall_real_time_factor": 0.05,
                     "window_wall_mean": 2.0, "window_wall_max": 3.0, "windows": 20, "ipopt_iterations": 70,
                     "limited": 15, "vs_simulation": 400.0, "repeats": 1, "complete": True,
                     "full_window_wall_mean": 2.5, "full_window_real_time_factor": 0.04}
    change = {"wall": 0.3, "run": 0.12, "figures": 0.13, "first_figure": 0.17, "view": 0.02, "ratio": 2.0,
              "other_load": 0.0, "quiet": 9, "quiet_wall": 0.3}
    sample["explore"] = {"rounds": 9, "simulate": 0.15, "simulated": 10.0, "goal": 0.5, "parallel": True,
                         "prepared": change, "not_prepared": dict(change, wall=0.6, ratio=4.0),
                         "with_3d_view": dict(change, wall=0.32)}
    text = run.render(json.loads(json.dumps(sample)))
    assert ("| ds.explore: a slider's change to the figures updated, headland turn, model warm (figures made ahead) "
            "| 0.3 s | <= 0.5 s | yes |") in text
    assert "| figures not made ahead | 0.600 | 0.120 | 0.130 | 0.020 | 4.00 x | 0.170 | 0.00 | 9, 0.300 |" in text
    assert "| extended Kalman filter at 100 Hz on headland_turn (estimation/): real-time factor | 2 x | >= 5 x | " \
           "**no** |" in text
    assert "| filter, 1001 steps | 5.00 | 2.00 x | 10.0 x its wall time | 5.0 ms |" in text
    assert ("| moving-horizon estimation, 1 s window, 100 Hz, headland_turn (estimation/mhe.py): real-time factor "
            "| 0.04 x | >= 1 x | **no** |") in text
    assert "| MHE, 201 steps | 40.00 | 0.050 x | 400 x its wall time | 2000 / 3000 ms | 20 | 70 (15) |" in text
    assert "takes 2.50 s a shift of 0.1 s: 0.040 x real time once the window is full." in text
    assert ("| closed-loop headland turn (simple circuit, driver at 20 Hz), numba + IDA: real-time factor | 30 x "
            "| >= 20 x | yes |") in text
    assert "| simple | numba, restart | 2.40 | 7.5 x | 0.19 | 2,800 | 360 | -0.007 | +0.0003 |" in text
    assert "costs 5.0 ms a sample on numba over stepping it" in text
    assert "| fit of figure8 (25 s) + headland_turn (10 s) from the defaults, multiple shooting (median wall) " \
           "| 50 s | <= 60 s | yes |" in text
    assert "| single shooting (baseline, same run) | 80.0 | - | - | did not converge: 30 iterations |" in text
    assert "Compiled C is 8.0 x faster than the virtual machine" in text
    assert "| forward differences, 11 runs, numba + IDA | 10.000 | 10.000 | 11 x 90 |" in text
    assert "faster backend (numba): **0.30** (goal <= 0.3; per point 0.35); against CasADi + IDAS: 0.25" in text
    assert "| forward differences, step 1e-06 x value (numba) (the timed ones) | 2.0e+00 | 5.0e+01 | 9.0e+01 |" in text
    assert "| forward differences, step 0.003 x value (numba) | 1.0e-02 | 1.0e-01 | 2.0e-01 |" in text
    assert text.count("| yes |") + text.count("| **no** |") == len(run.TARGETS)
    assert "| numba residual evaluation | 2 us | < 3 us | yes |" in text
    assert "| circuit-only regeneration of the tractor (mechanics from the cache) | 2 s | < 5 s | yes |" in text
    assert "**2.00 s** (repeats 3: 1.90, 2.00, 2.10 s; 10 x faster" in text
    assert "| numba cold compile | 12 s | < 10 s | **no** |" in text
    assert "500 x" in text                      # lambdify / numba
    assert "100 x" in text                      # tree vs CSE operations
    assert "numba + IDA runs 125 x faster than solve_ivp BDF" in text
    assert "| standing still 1 s, settled, valves closed, gamma 0.35 rad: IDA steps | 80 steps | <= 100 steps | yes |" \
        in text
    assert "| end stops: largest travel past the stroke in figure8 | 0.36 mm | <= 0.5 mm | yes |" in text
    assert "| p_central_pump | 700 | 0.20 | p_central_pump | 700 | 0.20 |" in text
    assert "| steps | **3,000** | 45,000 |" in text
    assert "| earlier | 19.5 | 0.030 | spin_FL_dot |" in text
    assert "| no carcass damping | 7,800 | 300 | 0.50 | 0.36 |" in text
    assert "| sweep throughput, 2 workers vs 1 (headland turn) | 1.92 x | > 1.7 x | yes |" in text
    assert "| sweep per-run overhead over bare simulate (headland turn, 1 worker) | 3.1 % | < 10 % | yes |" in text
    assert "| realistic circuit, numba + IDA: real-time factor of its slowest scenario | 6.5 x | >= 5 x | yes |" in text
    assert "| step_steer | casadi | 8 | 0.80 | 4.0 x | 12,000 | 20,000 | 900 |" in text
    assert ("| headland turn, 10 s (tractor) | 64 x 5 | 0.0800 (0.0790 .. 0.0900) | 0.0825 | +3.1 (+1.2 .. +5.0) % | "
            "+2.0 (+1.0 .. +3.0) % | 0.0430 | 1.92 (1.81 .. 1.95) x | 8.0 / 4.0 | 2.0 + 1.0 / 2.5 + 1.5 |") in text
    assert ("| headland turn, 10 s (tractor) | 1.90 (1.90 .. 1.90) x | +2.4 (+2.4 .. +2.4) % | 0.0810 | "
            "+1.8 (+1.8 .. +1.8) % | +1.5 (+1.5 .. +1.5) % | 0.05 (0.00 .. 0.30) | +2.1 %, 1.88 x, 1.93 x |") in text
    assert "headland turn, 10 s (tractor): 12 s in all, reached before 4 of 5 rounds." in text
    assert ("| figure8 through the exported FMU in FMPy, 10 ms communication steps: real-time factor | 62.5 x | "
            ">= 50 x | yes |") in text
    assert "| FMU in FMPy (stepping loop: FMPy's calls and the FMU's C) | 0.400 | 0.500 | 62 x | 4,000 |" in text


def test_ida_probe_reads_the_error_weights_ida_uses(toy, toy_params):
    """IDAGetErrWeights through bench/ida_probe.py: after each step IDA's weights
    are 1 / (rtol |y| + atol) of the solution the step started from."""
    import numpy as np
    from dualsteer.runtime.files.scenario import load_scenario
    from dualsteer.runtime.solvers import absolute_tolerances, prepare, solver

    from bench.ida_probe import IdaProbe
    scen = load_scenario("toy_lift")
    times = np.linspace(0.0, 0.5, 11)
    problem = prepare(toy, toy_params, scen, times=times)
    atol = absolute_tolerances(toy, scen.solver)
    seen = {"y": problem.y0, "checked": 0, "errors": 0.0}

    def monitor(step):
        probe = seen.setdefault("probe", IdaProbe(step.native, toy.n))
        probe.check_time(step.t)
        expected = 1.0 / (scen.solver.rtol * np.abs(seen["y"]) + atol)
        np.testing.assert_allclose(probe.error_weights(), expected, rtol=1e-10)
        seen["errors"] = max(seen["errors"], float(np.max(np.abs(probe.local_errors()))))
        seen["y"] = step.y
        seen["checked"] += 1

    traj = solver("numba").solve(problem, step_callback=monitor)
    assert traj.complete and seen["checked"] == traj.statistics.steps > 10
    assert seen["errors"] > 0 and seen["probe"].last_order() >= 1


def _failures_by_step(model, params, after: float) -> list[tuple[float, int, float]]:
    """(t, IDA's error-test failures so far, last step) after each step of the toy
    for 0.5 s with its valve stepped from 0 to ``after`` at t = 0.25 s."""
    from dualsteer.runtime.solvers import prepare, solver

    import dualsteer as ds
    from bench.ida_probe import IdaProbe
    scen = ds.load_scenario({
        "name": "jump", "model": "toy", "params": str(ds.data_path("toy")), "duration": 0.5, "output_rate": 50.0,
        "inputs": {"valve_boom": {"kind": "step", "time": 0.25, "before": 0.0, "after": after}},
        "solver": {"rtol": 1e-7, "atol": 0.01, "max_step": 0.01}})
    seen, probe = [], {}

    def monitor(step):
        ida = probe.setdefault("ida", IdaProbe(step.native, model.n))
        seen.append((step.t, ida.error_test_failures(), ida.last_step()))

    assert solver("numba").solve(prepare(model, params, scen), step_callback=monitor).complete
    return seen


def test_ida_probe_counts_the_error_test_failures_of_a_jump(toy, toy_params):
    """IDAGetNumErrTestFails through bench/ida_probe.py: the valve jumping open at
    0.25 s makes IDA's error test fail (it cuts its step below 1e-6 s to pass the
    jump), the same run without the jump fails none near 0.25 s, and neither fails
    on the smooth stretch from 0.05 to 0.24 s (only the settling start fails)."""
    def failures(seen, t0, t1):
        before = [f for t, f, _ in seen if t < t0]
        return max(f for t, f, _ in seen if t <= t1) - (before[-1] if before else 0)

    jump, still = _failures_by_step(toy, toy_params, 1.0), _failures_by_step(toy, toy_params, 0.0)
    for seen in (jump, still):
        counts = [f for _, f, _ in seen]
        assert counts == sorted(counts)                       # a counter: never decreases
        assert failures(seen, 0.05, 0.24) == 0
    assert failures(jump, 0.24, 0.26) >= 2 and failures(still, 0.24, 0.26) == 0
    assert min(h for t, _, h in jump if 0.24 <= t <= 0.26) < 1e-6 < min(h for t, _, h in still if 0.24 <= t <= 0.26)


def test_coverage_rows_pass_inside_90_to_99_percent_or_with_a_band_consistent_with_95():
    from dualsteer.calibration.coverage import Coverage

    from bench import fit
    keys = ["a", "b", "c", "d"]
    # per key: how many of 50 repeats contain the truth (d: never identified)
    hits = {"a": 47, "b": 50, "c": 40}
    inside = [[i < hits["a"], i < hits["b"], i < hits["c"], None] for i in range(50)]
    cov = Coverage(keys, {k: 1.0 for k in keys}, inside, [], 12.0).as_dict()
    verdicts = {k: fit.coverage_verdict(p) for k, p in cov["parameters"].items()}
    assert verdicts["a"] == ("inside 90-99 %", True)
    assert verdicts["b"] == ("band consistent with 95 %", True)        # 100 %: Wilson band 92.9 to 100 %
    assert verdicts["c"][1] is False                                   # 80 %: band 67 to 89 %
    assert verdicts["d"][1] is None
    rows = fit.coverage_targets({"case": "toy", **cov})
    assert rows[0].endswith("| yes |") and rows[2].endswith("| **no** |") and "n/a" in rows[3]
    assert "| a | 1 | 47 of 50 | 94.0 % |" in "\n".join(fit.render_coverage({"case": "toy", **cov}))


def test_the_ipopt_comparison_renders_both_solvers():
    from bench import ipopt
    solver = {"wall": 30.0, "iterations": 5, "evaluations": 6, "plain_evaluations": 3, "final_cost": 3000.0,
              "final_defect": 0.01, "inside": {"k": True, "l": False}, "status": "converged"}
    text = "\n".join(ipopt.render({"case": "short", "expected_cost": 3100.0, "gauss_newton": solver,
                                   "ipopt": dict(solver, wall=60.0, status="Maximum_Iterations_Exceeded"),
                                   "ipopt_from_gauss_newton_sd": 0.5}))
    assert "| constrained Gauss-Newton (ours) | 30.0 | 5 | 6 + 3 | 3000 (noise: 3100) | 0.01 | 1 of 2 | converged |" \
        in text
    assert "wall-time ratio 2.00" in text and "Maximum_Iterations_Exceeded" in text
