"""Numerical checks: self-convergence of the figure eight as the tolerances
tighten (and where the default tolerances sit in it), the two backends against
each other, independence from the output rate, constraint residuals over a
long run.

Tolerances: ``rtol`` and the ``atol`` factor on each state's own absolute
tolerance (docs/model.md, "Tolerances") are scaled together; factor 1 with
rtol 1e-5 is the default."""
from __future__ import annotations

import tomllib

import numpy as np

from .check import ROOT, Check, check

FIGURE8 = ROOT / "scenarios" / "figure8.toml"
BODIES = ("V1", "V2", "VFL", "VFR", "VBL", "VBR")
TOLERANCES = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7)   # rtol; atol factor = rtol / DEFAULT_RTOL
DEFAULT_RTOL = 1e-5                             # the scenario's (and SolverOptions') default
REFERENCE_RTOL = 1e-9
ACCURACY = 5e-4      # [m] stated accuracy of body positions at the default tolerances (docs/validation.md)


def figure8_table(**changes) -> dict:
    table = tomllib.loads(FIGURE8.read_text())
    table["params"] = str(ROOT / "params" / "vega85.toml")
    for key, value in changes.items():
        if key in ("rtol", "atol", "max_step"):
            table["solver"][key] = value
        else:
            table[key] = value
    return table


def simulate_table(table, backend="numba"):
    from dualsteer.runtime.files import scenario_from_table
    from dualsteer.runtime.simulation import simulate
    return simulate(scenario_from_table(table, FIGURE8), backend=backend)


def figure8(ctx, backend="numba"):
    return ctx.run(f"figure8-{backend}", lambda: simulate_table(figure8_table(), backend))


def position_difference(a, b) -> float:
    """Largest distance between the same body's mass centre in two runs [m]
    (at the output times of ``a``; ``b`` interpolated if its times differ)."""
    worst = 0.0
    for body in BODIES:
        pa = np.column_stack([a.channel(f"{body}.{c}") for c in "xyz"])
        pb = np.column_stack([np.interp(a.t, b.t, b.channel(f"{body}.{c}")) for c in "xyz"])
        worst = max(worst, float(np.max(np.linalg.norm(pa - pb, axis=1))))
    return worst


def reference_run(ctx):
    """figure8 at rtol 1e-9 and every absolute tolerance 1e-4 of its default
    (coordinates 1e-9 m), max step 0.01 s: converged to better than 1e-6 m."""
    return ctx.run("figure8-ref", lambda: simulate_table(
        figure8_table(rtol=REFERENCE_RTOL, atol=1e-4, max_step=0.01)))


@check("Numerics", slow=True)
def self_convergence(ctx) -> list[Check]:
    ref = reference_run(ctx)
    errors, steps = [], []
    for rtol in TOLERANCES:
        run = figure8(ctx) if rtol == DEFAULT_RTOL else \
            simulate_table(figure8_table(rtol=rtol, atol=rtol / DEFAULT_RTOL))
        errors.append(position_difference(run, ref))
        steps.append(run.stats["steps"])
    monotone = all(e2 < e1 for e1, e2 in zip(errors, errors[1:]))
    slope = float(np.polyfit(np.log10(TOLERANCES), np.log10(errors), 1)[0])
    figure = None
    if ctx.figure_dir is not None:
        from matplotlib.figure import Figure
        fig = Figure(figsize=(9, 3.8))
        ax, ax2 = fig.subplots(1, 2)
        ax.loglog(TOLERANCES, errors, "o-", label="figure eight, 25 s")
        ax.loglog(TOLERANCES, errors[0] * np.array(TOLERANCES) / TOLERANCES[0], "k:", label="slope 1")
        ax.axhline(ACCURACY, color="C3", ls="--", lw=1, label=f"stated accuracy {1e3 * ACCURACY:g} mm")
        ax.axvline(DEFAULT_RTOL, color="0.5", lw=1, label="default")
        ax.set_xlabel("rtol (atol factor = rtol / 1e-5)")
        ax.set_ylabel("largest body-position error [m]")
        ax.set_title(f"Self-convergence (reference rtol {REFERENCE_RTOL:g})", fontsize=10)
        ax2.loglog(steps, errors, "o-")
        for t, n, e in zip(TOLERANCES, steps, errors):
            ax2.annotate(f"{t:g}", (n, e), fontsize=8, textcoords="offset points", xytext=(4, 4))
        ax2.axhline(ACCURACY, color="C3", ls="--", lw=1)
        ax2.set_xlabel("IDA steps (figure eight, 25 s)")
        ax2.set_title("Cost of accuracy", fontsize=10)
        for a in (ax, ax2):
            a.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        figure = ctx.figure(fig, "convergence")
    listed = ", ".join(f"{t:g}: {e:.1e} m ({n} steps)" for t, e, n in zip(TOLERANCES, errors, steps))
    default_error = errors[TOLERANCES.index(DEFAULT_RTOL)]
    return [Check("Numerics", "self-convergence of figure8 as the tolerances tighten",
                  f"the same run at rtol {REFERENCE_RTOL:g}, every atol 1e-4 of its default",
                  f"error falls with the tolerances; < {1e3 * ACCURACY:g} mm at the defaults (rtol 1e-5, atol 1)",
                  f"{listed} (log-log slope {slope:.2f})",
                  monotone and default_error < ACCURACY, figure=figure)]


@check("Numerics", slow=True)
def old_tolerances(ctx) -> list[Check]:
    """The defaults against solver settings like those of earlier versions
    (rtol 1e-6, coordinates to 1e-11 m and rad): what the looser, per-state
    tolerances cost in accuracy, and what they save."""
    ref = reference_run(ctx)
    new = figure8(ctx)
    old = ctx.run("figure8-old-tolerances", lambda: simulate_table(figure8_table(rtol=1e-6, atol=1e-6)))
    d_new, d_old = position_difference(new, ref), position_difference(old, ref)
    return [Check("Numerics", "default tolerances vs earlier-like ones on figure8 (rtol 1e-6, atol factor 1e-6: "
                  "coordinates to 1e-11 m)",
                  f"the same run at rtol {REFERENCE_RTOL:g}", f"both < {1e3 * ACCURACY:g} mm",
                  f"defaults {d_new:.1e} m in {new.stats['steps']} steps; earlier {d_old:.1e} m in "
                  f"{old.stats['steps']} steps; the two differ by {position_difference(new, old):.1e} m",
                  d_new < ACCURACY and d_old < ACCURACY and new.complete and old.complete)]


@check("Numerics", slow=True)
def backends_agree(ctx) -> list[Check]:
    a, b = figure8(ctx, "numba"), figure8(ctx, "casadi")
    diff = position_difference(a, b)
    return [Check("Numerics", "numba + IDA vs CasADi + IDAS on figure8",
                  "two independently generated backends and integrators", "< 1 mm body positions",
                  f"{diff:.1e} m ({a.stats['steps']} vs {b.stats['steps']} steps)",
                  diff < 1e-3 and a.complete and b.complete)]


@check("Numerics", slow=True)
def output_rate_independence(ctx) -> list[Check]:
    a = figure8(ctx)                                             # 20 Hz
    b = simulate_table(figure8_table(output_rate=40.0))         # every other point is a 20 Hz point
    common = np.isin(np.round(b.t, 9), np.round(a.t, 9))
    worst = 0.0
    for body in BODIES:
        for c in "xyz":
            worst = max(worst, float(np.max(np.abs(b.channel(f"{body}.{c}")[common] - a.channel(f"{body}.{c}")))))
    return [Check("Numerics", "output rate 20 Hz vs 40 Hz", "the same run sampled at other times",
                  "< 1e-6 m at the common times", f"{worst:.1e} m", worst < 1e-6 and common.sum() == len(a.t))]


def constraint_residuals(run, mask) -> tuple[float, float]:
    """Largest position and velocity constraint residuals at the output points in ``mask``."""
    from dualsteer.runtime.files import PackedInputs
    from dualsteer.runtime.solvers import backend, constraint_residuals
    model = run.model
    packed = PackedInputs.pack([run.scenario.inputs[n] for n in model.input_names])
    worst = constraint_residuals(model, backend(model, run.backend), run.params.vector(), packed.evaluate,
                                 run.t[mask], run.y[mask], run.yp[mask])
    return worst["position_m"], worst["velocity"]


@check("Numerics", slow=True)
def long_run_constraints(ctx) -> list[Check]:
    run = ctx.run("figure8-100s", lambda: simulate_table(figure8_table(duration=100.0)))
    pos, vel = run.constraint_residual["position_m"], run.constraint_residual["velocity"]
    pos_early, vel_early = constraint_residuals(run, run.t <= 25.0)
    pos_late, vel_late = constraint_residuals(run, run.t >= 75.0)
    return [Check("Conservation", "loop-closure residuals over 100 s of figure8 (numba + IDA)",
                  "holonomic and velocity constraints kept in the DAE (index 1)",
                  "to Newton tolerance, set by the dependent states' absolute tolerances (1e-5 m, 1e-4 m/s): "
                  "< 1e-5 m and < 1e-3 m/s over the whole run, no drift",
                  f"position {pos:.1e} m, velocity {vel:.1e} m/s (first 25 s: {pos_early:.1e} m, "
                  f"{vel_early:.1e} m/s; last 25 s: {pos_late:.1e} m, {vel_late:.1e} m/s), {run.stats['steps']} steps",
                  pos < 1e-5 and vel < 1e-3 and run.complete)]
