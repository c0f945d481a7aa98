"""Where IDA's steps go: the step size over figure8 and, at every step, the
state that dominates IDA's local error test (the largest term of the weighted
RMS norm, error weight x estimated local error, read from IDA itself with
bench/ida_probe.py); the tractor standing still; how far the end stops let the
cylinders run past their stroke."""
from __future__ import annotations

import time

import numpy as np

from .common import ROOT

FIGURE8 = ROOT / "scenarios" / "figure8.toml"
# The baseline measured in the same run: the model with the settings of earlier versions
# (the seed's rigid tyre contact, soft lightly damped end stops, no carcass damping,
# rtol 1e-6 and coordinates to 1e-11 m)
EARLIER = {"params": ROOT / "params" / "vega85_rigid_tyres.toml",
           "changes": {"tyre.carcass_damping_x": 0.0, "tyre.carcass_damping_y": 0.0,
                       "cylinders.stop_stiffness": 1e7, "cylinders.stop_damping": 2e4,
                       "cylinders.stop_width": 5e-4},
           "solver": {"rtol": 1e-6, "atol": 1e-6}}
RELIEF_STEADY = 1.7e7    # [Pa] a pump against closed valves: relief setting + pump flow / relief gain
STANDING_GAMMA = 0.35    # [rad]


def standing_still(pumps_at_relief: bool = True, repeats: int = 3) -> dict:
    """The tractor standing still for 1 s: settled on its tyres, valves closed,
    articulated by 0.35 rad, no torque.  With ``pumps_at_relief`` the pump lines
    start where a running pump against closed valves sits (the relief valve
    passing the pump flow, 170 bar); without, they start at tank pressure and
    the run includes their pressurisation."""
    from dualsteer.runtime.files import scenario_from_table
    from dualsteer.runtime.simulation import simulate
    states = {"gamma": STANDING_GAMMA}
    if pumps_at_relief:
        states.update({"p_central_pump": RELIEF_STEADY, "p_front_pump": RELIEF_STEADY})
    table = {"name": "standing_still", "model": "tractor", "params": str(ROOT / "params" / "vega85.toml"),
             "duration": 1.0, "output_rate": 20.0, "initial": {"settle": True, "states": states}}
    scenario = scenario_from_table(table)
    runs = []
    for _ in range(repeats):
        r = simulate(scenario)
        runs.append(r)
    walls = sorted(r.stats["wall_time"] for r in runs)
    r = runs[0]
    moved = float(np.max(np.abs(r.channel("gamma") - STANDING_GAMMA)))
    return {"steps": r.stats["steps"], "residual_evaluations": r.stats["residual_evaluations"],
            "jacobian_evaluations": r.stats["jacobian_evaluations"], "wall": walls[len(walls) // 2],
            "complete": r.complete, "pumps_at_relief": pumps_at_relief, "gamma_moved": moved}


def stop_overtravel(result) -> dict[str, float]:
    """Largest run of each cylinder past its stroke (either end) [m], from its
    pin-to-pin length and the parameter set."""
    out = {}
    for c in ("P1", "P2", "P3", "P4"):
        x = result.channel(f"cyl_{c}") - result.param(f"cylinders.{c}.closed_length")
        stroke = result.param(f"cylinders.{c}.stroke")
        out[c] = float(max(0.0, -x.min(), (x - stroke).max()))
    return out


def step_record(path=FIGURE8, params=None, changes=None, solver=None) -> dict:
    """figure8 on numba + IDA with a record of every accepted step: time, step
    size, order and each state's share of IDA's local error test (``params``,
    ``changes``, ``solver``: another parameter file, parameter values, solver
    settings)."""
    from dualsteer.runtime.files import load_parameters, load_scenario
    from dualsteer.runtime.model import Model
    from dualsteer.runtime.solvers import prepare
    from dualsteer.runtime.solvers import solver as make_solver

    from .ida_probe import IdaProbe

    scen = load_scenario(path)
    for key, value in (solver or {}).items():
        setattr(scen.solver, key, value)
    model = Model.load(scen.model)
    params = load_parameters(params or scen.params, model)
    if changes:
        params = params.replace(changes)
    problem = prepare(model, params, scen)
    be, p = problem.backend, problem.p
    rec = {"t": [], "h": [], "order": [], "share": []}
    probe = {}

    def monitor(step):
        if "ida" not in probe:
            probe["ida"] = IdaProbe(step.native, model.n)
            probe["ida"].check_time(step.t)
        ida = probe["ida"]
        terms = (ida.local_errors() * ida.error_weights()) ** 2
        rec["t"].append(step.t)
        rec["h"].append(ida.last_step())
        rec["order"].append(ida.last_order())
        rec["share"].append(terms / terms.sum() if terms.sum() > 0 else terms)

    tic = time.perf_counter()
    traj = make_solver("numba").solve(problem, step_callback=monitor)
    wall = time.perf_counter() - tic
    ida = probe["ida"]
    share = np.array(rec["share"])
    dominant = np.argmax(share, axis=1)
    counts = np.bincount(dominant, minlength=model.n)
    table = [{"state": model.state_names[i], "block": str(model.blocks[i]), "dominant_steps": int(counts[i]),
              "mean_share": float(share[:, i].mean())}
             for i in np.argsort(counts)[::-1] if counts[i] > 0]
    h = np.array(rec["h"])
    k = int(np.argmin(np.abs(traj.t - MODES_AT)))
    u = problem.inputs(traj.t[k])
    return {"modes": light_modes(model, be, p, u, traj.t[k], traj.y[k], traj.yp[k]),
            "steps": traj.statistics.steps, "complete": traj.complete, "wall_with_probe": wall,
            "error_test_failures": ida.error_test_failures(),
            "convergence_failures": ida.convergence_failures(),
            "t": rec["t"], "h": rec["h"], "order": rec["order"],
            "dominant": [model.state_names[i] for i in dominant], "table": table,
            "h_median": float(np.median(h)), "h_max": float(h.max()), "max_step": scen.solver.max_step,
            "at_max_step": int(np.sum(h >= 0.999 * scen.solver.max_step)),
            "rtol": scen.solver.rtol, "atol": scen.solver.atol}


# figure8 with one change of issue 15 reverted at a time: what each costs in steps
REVERTED = (
    ("none (the defaults)", None, {}, {}),
    ("soft, lightly damped end stops (1e7 N/m, 2e4 N s/m, 0.5 mm)", None,
     {"cylinders.stop_stiffness": 1e7, "cylinders.stop_damping": 2e4, "cylinders.stop_width": 5e-4}, {}),
    ("no carcass damping", None, {"tyre.carcass_damping_x": 0.0, "tyre.carcass_damping_y": 0.0}, {}),
    ("the seed's rigid tyre contact (vega85_rigid_tyres.toml)", ROOT / "params" / "vega85_rigid_tyres.toml", {}, {}),
    ("tolerances like the earlier ones (rtol 1e-6, coordinates to 1e-11 m)", None, {}, {"rtol": 1e-6, "atol": 1e-6}),
)


def reverted() -> list[dict]:
    from dualsteer.runtime.files import load_parameters, load_scenario
    from dualsteer.runtime.simulation import simulate
    rows = []
    for label, path, changes, solver in REVERTED:
        scen = load_scenario(FIGURE8)
        for key, value in solver.items():
            setattr(scen.solver, key, value)
        params = load_parameters(path or scen.params).replace(changes) if changes else \
            load_parameters(path or scen.params)
        r = simulate(scen, params=params)
        rows.append({"reverted": label, "steps": r.stats["steps"], "wall": r.stats["wall_time"],
                     "jacobian_evaluations": r.stats["jacobian_evaluations"], "complete": r.complete,
                     "overtravel": max(stop_overtravel(r).values())})
    return rows


def run(image) -> dict:
    """Every measurement of this module; the step record's figure goes to
    ``image``, its summary (not the per-step arrays) into the result."""
    from dualsteer.runtime.simulation import simulate
    figure8 = simulate(FIGURE8)
    record = step_record()
    earlier = step_record(params=EARLIER["params"], changes=EARLIER["changes"], solver=EARLIER["solver"])
    figure(record, earlier, image)

    def summary(rec):
        return {k: v for k, v in rec.items() if k not in ("t", "h", "order", "dominant")}
    return {"record": summary(record), "earlier": summary(earlier), "standing_still": standing_still(True),
            "standing_still_from_tank": standing_still(False, repeats=1),
            "overtravel": stop_overtravel(figure8), "reverted": reverted()}


MODES_AT = 3.0          # [s] figure8 turning left at constant articulation, valves open


def light_modes(model, be, p, u, t, y, yp, max_damping=0.2, min_frequency=5.0) -> list[dict]:
    """Oscillatory modes of the DAE linearised at (t, y, y') with damping ratio
    below ``max_damping`` and frequency above ``min_frequency`` [Hz]: the
    finite generalised eigenvalues of dF/dy v = -lambda dF/dy' v, each with
    the differential states that move most in it (relative to their tolerances)."""
    import scipy.linalg as sl
    from dualsteer.runtime.solvers import state_tolerances
    J0 = be.iteration_matrix(t, y, yp, p, u, 0.0)
    B = be.iteration_matrix(t, y, yp, p, u, 1.0) - J0
    lam, vecs = sl.eig(J0, -B)
    atol = state_tolerances(model)
    out = []
    for i in np.flatnonzero(np.isfinite(lam) & (lam.imag > 0)):
        w = abs(lam[i])
        zeta = -lam[i].real / w
        if zeta < max_damping and w / (2 * np.pi) > min_frequency:
            v = np.abs(vecs[:, i]) / atol
            v[model.algebraic] = 0.0
            states = [model.state_names[j] for j in np.argsort(v)[::-1][:3]]
            out.append({"frequency": float(w / (2 * np.pi)), "damping": float(zeta), "states": states})
    return sorted(out, key=lambda m: -m["frequency"])


GROUPS = (("coordinates and speeds", ("q", "q_dep", "u", "u_dep")),
          ("tyre deflections, pressures", ("x",)), ("accelerations, loop forces", ("a_dep", "lambda")))


def figure(record: dict, earlier: dict, path) -> None:
    """Step size over figure8, coloured by the state that dominates the error
    test: the defaults, and the earlier settings (same run)."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=(10, 7.5))
    axes = fig.subplots(3, 1, sharex=True, gridspec_kw={"height_ratios": [2, 2, 1]})
    for ax, rec, title in ((axes[0], record, "defaults"), (axes[1], earlier, "earlier settings")):
        t, h = np.array(rec["t"]), np.array(rec["h"])
        dom = np.array(rec["dominant"])
        top = [row["state"] for row in rec["table"][:6]]
        ax.semilogy(t, h, "-", color="0.8", lw=0.6)
        m = ~np.isin(dom, top)
        ax.semilogy(t[m], h[m], ".", ms=2.5, color="0.45", label="other states")
        for j, name in enumerate(top):
            m = dom == name
            ax.semilogy(t[m], h[m], ".", ms=2.5, color=f"C{j}", label=name)
        ax.axhline(rec["max_step"], color="0.4", ls=":", lw=1)
        ax.set_ylabel("step size [s]")
        ax.set_title(f"{title}: {rec['steps']:,} steps; dot colour: the state that dominates the local "
                     "error test", fontsize=9)
        ax.legend(fontsize=7, markerscale=3, ncol=4, loc="lower right")
    edges = np.arange(0.0, np.ceil(record["t"][-1]) + 0.5, 0.5)
    axes[2].hist(earlier["t"], bins=edges, color="C1", alpha=0.6, label="earlier settings")
    axes[2].hist(record["t"], bins=edges, color="C0", label="defaults")
    axes[2].set_yscale("log")
    axes[2].set_ylabel("steps per 0.5 s")
    axes[2].set_xlabel("t [s]")
    axes[2].legend(fontsize=7)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=90)


def _dominance(rec: dict) -> dict[str, int]:
    blocks = {}
    for row in rec["table"]:
        blocks[row["block"]] = blocks.get(row["block"], 0) + row["dominant_steps"]
    return {name: sum(blocks.get(b, 0) for b in members) for name, members in GROUPS}


def render(s: dict, image: str) -> list[str]:
    rec, old = s["record"], s["earlier"]
    still, tank, over = s["standing_still"], s["standing_still_from_tank"], s["overtravel"]
    L = ["", "## Where the steps go (figure8, numba + IDA)", "",
         "At every accepted step the state with the largest term of IDA's weighted RMS error norm (error "
         "weight x estimated local error: IDAGetErrWeights, IDAGetEstLocalErrors, read by bench/ida_probe.py) "
         "dominates the local error test.  Defaults: rtol "
         f"{rec['rtol']:g}, atol factor {rec['atol']:g} on each state's own tolerance (docs/model.md); "
         "earlier settings, measured in the same run as the baseline: the seed's rigid tyre contact "
         "(1e8 N/m), soft lightly damped end stops (1e7 N/m, 2e4 N s/m), no carcass damping, rtol 1e-6 and "
         "coordinates to 1e-11 m.", "",
         "| | defaults | earlier settings |", "|---|---|---|",
         f"| steps | **{rec['steps']:,}** | {old['steps']:,} |",
         f"| error-test / convergence failures | {rec['error_test_failures']} / {rec['convergence_failures']} | "
         f"{old['error_test_failures']} / {old['convergence_failures']} |",
         f"| median step | {1e3 * rec['h_median']:.2f} ms | {1e3 * old['h_median']:.2f} ms |",
         f"| steps at max_step ({1e3 * rec['max_step']:.0f} ms) | {rec['at_max_step']:,} | {old['at_max_step']:,} |"]
    dom_new, dom_old = _dominance(rec), _dominance(old)
    for name in dom_new:
        L.append(f"| steps dominated by {name} | {dom_new[name]:,} | {dom_old[name]:,} |")
    L += ["", f"![steps]({image})", "", "| defaults: state | steps it dominates | mean share | "
          "earlier: state | steps it dominates | mean share |", "|---|---|---|---|---|---|"]
    for a, b in zip(rec["table"][:10], old["table"][:10]):
        L.append(f"| {a['state']} | {a['dominant_steps']:,} | {a['mean_share']:.2f} | {b['state']} | "
                 f"{b['dominant_steps']:,} | {b['mean_share']:.2f} |")
    L += ["", f"Oscillatory modes of the linearised DAE at t = {MODES_AT:g} s damped less than 20 % "
          "(above 5 Hz; the states that move most in each, relative to their tolerances):", "",
          "| settings | frequency [Hz] | damping ratio | states |", "|---|---|---|---|"]
    for label, r in (("defaults", rec), ("earlier", old)):
        for m in r["modes"] or [{"frequency": float("nan"), "damping": float("nan"), "states": ["none"]}]:
            L.append(f"| {label} | {m['frequency']:.1f} | {m['damping']:.3f} | {', '.join(m['states'])} |")
    L += ["", "figure8 (numba + IDA) with one change reverted at a time:", "",
          "| reverted | steps | Jacobian evaluations | integration [s] | largest stop overtravel [mm] |",
          "|---|---|---|---|---|"]
    for row in s.get("reverted", []):
        L.append(f"| {row['reverted']} | {row['steps']:,} | {row['jacobian_evaluations']} | {row['wall']:.2f} | "
                 f"{1e3 * row['overtravel']:.2f} |")
    L += ["", "Earlier, the step size was set everywhere by stiff, lightly damped modes that the tolerances "
          "made IDA resolve: the bounce of the tractor on its rigid tyres (V1_vz, V1_wx, V1_wy), the spin "
          "of the wheels against the undamped carcass (the 20 Hz mode above) and the accelerations of the "
          "steering linkage (a_dep, with absolute tolerances a million times below their size); the end "
          "stops bounced and rang after every engagement.  Now most steps follow events (stops engaging, "
          "valves passing through their closed centre, relief valves opening) and the step size reaches "
          "max_step in between.", "",
          "## Standing still", "",
          f"Tractor settled on its tyres, valves closed, articulated by {STANDING_GAMMA} rad, no torque, 1 s: "
          f"**{still['steps']} steps** ({still['residual_evaluations']} residual / "
          f"{still['jacobian_evaluations']} Jacobian evaluations, {1e3 * still['wall']:.0f} ms) with the pump "
          f"lines at their steady pressure against closed valves (relief, {RELIEF_STEADY / 1e5:.0f} bar); "
          f"{tank['steps']} steps when they start at tank pressure (the first 20 ms pressurise them).  "
          f"The articulation moves by {still['gamma_moved']:.1e} rad.", "",
          "## End stops (figure8)", "",
          "| cylinder | largest travel past its stroke [mm] |", "|---|---|"]
    for c, v in over.items():
        L.append(f"| {c} | {1e3 * v:.2f} |")
    return L
