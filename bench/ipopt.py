"""IPOPT against the project's constrained Gauss-Newton on one multiple-shooting problem
(issue 22, item 1: "solved by IPOPT through nlpsol or by a constrained Gauss-Newton of
your own design if it is faster and as robust (say which and why, with numbers)").

The case: bench/fit.py's synthetic data, the first CASE_SPAN s of figure8 and of
headland_turn, segments of 2 s, the parameters the data see at the defaults free (as
``calibrate`` chooses them), fitted from the defaults.  Both solvers get the same
problem from :func:`dualsteer.calibration.shooting.multiple_shooting` (the same
segments, starts, scaling and evaluations: every segment integrated by IDAS with its
sensitivities):

- Gauss-Newton: the project's own (calibration/shooting.py), run to its own
  convergence (no handover to single shooting);
- IPOPT (casadi ``nlpsol("ipopt")``, bundled MUMPS), given the cost, its gradient, the
  continuity constraints and their Jacobian from the same evaluation, and as the
  Hessian of the Lagrangian the Gauss-Newton matrix J^T J (the constraints' curvature
  left out: second-order sensitivities are not computed).  An evaluation at a new point
  costs the same as one of Gauss-Newton's (one run of every segment with sensitivities).

Compared: iterations, evaluations, wall time, final cost and defects, and whether the
true values lie inside the 95 % intervals of the KKT system at each one's estimate
(``python -m bench.run --only ipopt``)."""
from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import numpy as np

from .common import ROOT
from .fit import TRUTH, make_data

CASE_SPAN = {"figure8": 8.0, "headland_turn": 6.0}     # [s] fitted from each test's start
IPOPT_MAX_ITER = 15         # Gauss-Newton converges in 4 to 6 here; the bench stays within about 3 min


def _numeric(name, fn, ins, outs, jacobian=None):
    """A casadi Function computed by the Python function ``fn``; with ``jacobian``
    (``jacobian(jname)`` -> the Function of its d out / d in blocks), differentiable by it,
    else without derivatives of its own."""
    import casadi as ca

    class Numeric(ca.Callback):
        def __init__(self):
            ca.Callback.__init__(self)
            self.construct(name, {})

        def get_n_in(self):
            return len(ins)

        def get_n_out(self):
            return len(outs)

        def get_sparsity_in(self, i):
            return ins[i]

        def get_sparsity_out(self, i):
            return outs[i]

        def eval(self, args):
            return fn(*[np.asarray(a) for a in args])

        def has_jacobian(self):
            return jacobian is not None

        def get_jacobian(self, jname, inames, onames, opts):
            self._jacobian = jacobian(jname)     # kept alive as long as this callback
            return self._jacobian
    return Numeric()


def ipopt_optimiser(record: dict, max_iter: int = IPOPT_MAX_ITER):
    """An ``optimiser`` for :func:`~dualsteer.calibration.shooting.multiple_shooting`: IPOPT
    with the Gauss-Newton Hessian; ``record`` receives its statistics."""
    import casadi as ca

    def optimiser(z0, lin0, evaluate, lay, bounds):
        n, nc = lay.n, len(lin0.c)
        last = {"z": z0.copy(), "lin": lin0}
        plain = {"z": None, "lin": None}
        record["evaluations"] = record["plain_evaluations"] = 0

        def at(z):
            """The linearisation at z (with the sensitivities)."""
            z = np.asarray(z, dtype=float).ravel()
            if not np.array_equal(z, last["z"]):
                record["evaluations"] += 1
                lin, _ = evaluate(z)
                last["z"], last["lin"] = z.copy(), lin
            return last["lin"]

        def values_at(z):
            """Cost and defects at z: from the linearisation there if there is one, else from plain runs
            (IPOPT's line-search trials, as Gauss-Newton's)."""
            z = np.asarray(z, dtype=float).ravel()
            if np.array_equal(z, last["z"]):
                return last["lin"]
            if not np.array_equal(z, plain["z"]):
                record["plain_evaluations"] += 1
                lin, _ = evaluate(z, plain=True)
                plain["z"], plain["lin"] = z.copy(), lin
            return plain["lin"]

        def fg(z, p):
            lin = values_at(z)
            if lin is None:              # a failed run: IPOPT cuts the step back
                return [np.array([[np.nan]]), np.full((nc, 1), np.nan)]
            return [np.array([[lin.cost]]), lin.c.reshape(-1, 1)]

        def jac(z, p, f, g):
            lin = at(z)
            if lin is None:
                return [np.full((1, n), np.nan), np.zeros((1, 0)), np.full((nc, n), np.nan), np.zeros((nc, 0))]
            return [lin.g.reshape(1, -1), np.zeros((1, 0)), lin.A, np.zeros((nc, 0))]

        def hess(z, p, lam_f, lam_g):
            lin = at(z)
            H = np.zeros((n, n)) if lin is None else lam_f.item() * lin.H
            return [ca.triu(ca.DM(H))]

        D = ca.Sparsity.dense
        jacobian = _numeric("jac_fg", jac, [D(n, 1), D(0, 1), D(1, 1), D(nc, 1)],
                            [D(1, n), D(1, 0), D(nc, n), D(nc, 0)])
        FG = _numeric("fg", fg, [D(n, 1), D(0, 1)], [D(1, 1), D(nc, 1)], lambda name: jacobian)
        HL = _numeric("hess_lag", hess, [D(n, 1), D(0, 1), D(1, 1), D(nc, 1)], [ca.Sparsity.upper(n)])
        x = ca.MX.sym("z", n)
        f, g = FG(x, ca.MX(0, 1))
        solver = ca.nlpsol("ms", "ipopt", {"x": x, "f": f, "g": g},
                           {"hess_lag": HL, "print_time": False, "ipopt.print_level": 0,
                            "ipopt.max_iter": max_iter, "ipopt.tol": 1e-6, "ipopt.acceptable_tol": 1e-3,
                            "ipopt.acceptable_iter": 3, "ipopt.constr_viol_tol": 1.0})
        lbx, ubx = np.full(n, -np.inf), np.full(n, np.inf)
        lbx[:lay.n_phi], ubx[:lay.n_phi] = bounds
        out = solver(x0=z0, lbx=lbx, ubx=ubx, lbg=0.0, ubg=0.0)
        stats = solver.stats()
        record.update(status=stats["return_status"], iterations=int(stats["iter_count"]),
                      success=bool(stats["success"]), cost_per_iteration=list(stats["iterations"]["obj"]))
        z = np.asarray(out["x"]).ravel()
        if np.array_equal(z, last["z"]):
            record["last_lin"] = last["lin"]
        history = [{"iteration": i, "cost": c, "shooting": "multiple (IPOPT)"}
                   for i, c in enumerate(stats["iterations"]["obj"])]
        return z, history, bool(stats["success"]), stats["return_status"]
    return optimiser


def gauss_newton_recorder(record: dict):
    """The project's own constrained Gauss-Newton (shooting._iterate, no handover), counting
    its evaluations."""
    from dualsteer.calibration import shooting

    def optimiser(z0, lin0, evaluate, lay, bounds):
        record["evaluations"] = record["plain_evaluations"] = 0

        def counted(z, plain=False):
            record["plain_evaluations" if plain else "evaluations"] += 1
            return evaluate(z, plain)
        lo, hi = bounds
        res = shooting._iterate(record["cal"], lay, z0, lin0, counted, np.arange(lay.n_phi), lo, hi, [], None,
                                time.perf_counter(), len(lay.segments), lambda phi: (phi, None, None), None)
        record.update(iterations=len(res.history) - 1, success=res.converged, status=res.why or "converged")
        return res.z, res.history, res.converged, res.why
    return optimiser


def judged(inner, record: dict):
    """``inner`` (an optimiser), then the cost, largest defect and standard deviations (KKT
    system) at its end, from an evaluation there (IPOPT's last one, if at that point)."""
    def optimiser(z0, lin0, evaluate, lay, bounds):
        z, history, converged, why = inner(z0, lin0, evaluate, lay, bounds)
        lin, failed = (record.pop("last_lin", None), "")
        if lin is None:
            lin, failed = evaluate(z)
        if lin is None:
            record.update(final_cost=float("nan"), final_defect=float("nan"), why_failed=failed)
            return z, history, converged, why
        n, nc = lay.n, len(lin.c)
        K = np.zeros((n + nc, n + nc))
        K[:n, :n], K[:n, n:], K[n:, :n] = lin.H, lin.A.T, lin.A
        record.update(final_cost=lin.cost, final_defect=float(np.abs(lin.c).max(initial=0.0)),
                      sd_scaled=np.sqrt(np.abs(np.diag(np.linalg.pinv(K))[:lay.n_phi])).tolist(),
                      phi=z[:lay.n_phi].tolist())
        return z, history, converged, why
    return optimiser


def _setup(folder: Path):
    from dualsteer.calibration.config import load_calibration
    from dualsteer.calibration.fit import _prior_rows, _scales, _to_phi, evaluate
    from dualsteer.calibration.identifiability import Identifiability
    windows = {k: [[0.0, v]] for k, v in CASE_SPAN.items()}
    cal = load_calibration(make_data(folder, windows=windows))
    cal = dataclasses.replace(cal, shooting="multiple")
    dirs = cal.directions
    kinds, s = _scales(dirs)
    lo = _to_phi(np.array([f.low for f in cal.free]), kinds, s)
    hi = _to_phi(np.array([f.high for f in cal.free]), kinds, s)
    values = np.array([d.value for d in dirs])
    ev = evaluate(cal, dirs, values)
    free = Identifiability(dirs, ev.J.T @ ev.J, len(ev.r), cal.max_relative).identifiable()
    prior = _prior_rows(cal, free, kinds, s, _to_phi(values, kinds, s))
    return cal, dirs, values, free, kinds, s, lo, hi, prior, len(ev.r)


def _inside(record, dirs, free, kinds, s) -> dict:
    """Whether each true value lies inside the estimate's 95 % interval (+-1.96 sd in the scaled variable)."""
    from dualsteer.calibration.fit import _to_values
    inside = {}
    for j, i in enumerate(np.flatnonzero(free)):
        if dirs[i].name not in TRUTH or "phi" not in record:
            continue
        ends = sorted(float(_to_values([record["phi"][j] + k * 1.96 * record["sd_scaled"][j]], [kinds[i]], [s[i]])[0])
                      for k in (-1, 1))
        inside[dirs[i].name] = bool(ends[0] <= TRUTH[dirs[i].name] <= ends[1])
    return inside


def run(folder: Path | None = None) -> dict:
    """Both solvers on the same multiple-shooting problem, one after the other in this process."""
    from dualsteer.calibration import shooting
    folder = Path(folder or ROOT / "build" / "bench-ipopt")
    cal, dirs, values, free, kinds, s, lo, hi, prior, samples = _setup(folder)
    out = {"case": f"figure8 first {CASE_SPAN['figure8']:g} s + headland_turn first {CASE_SPAN['headland_turn']:g} s, "
                   f"segments of {cal.segment:g} s, {int(free.sum())} parameters free "
                   f"({', '.join(d.name for d, f in zip(dirs, free) if f)})",
           "samples": samples, "expected_cost": 0.5 * samples}
    for name, make in (("gauss_newton", gauss_newton_recorder), ("ipopt", ipopt_optimiser)):
        record: dict = {"cal": cal}
        tic = time.perf_counter()
        res = shooting.multiple_shooting(cal, dirs, values, free, kinds, s, lo, hi, prior, handover=False,
                                         optimiser=judged(make(record), record))
        record["wall"] = time.perf_counter() - tic
        record["segments"] = res.segments
        record.pop("cal")
        record["inside"] = _inside(record, dirs, free, kinds, s)
        out[name] = record
    g, i = out["gauss_newton"], out["ipopt"]
    if "phi" in g and "phi" in i:          # how far IPOPT's estimate is from Gauss-Newton's, in its sd
        out["ipopt_from_gauss_newton_sd"] = float(np.max(np.abs(np.subtract(i["phi"], g["phi"]))
                                                         / np.asarray(g["sd_scaled"])))
    return out


def render(r: dict) -> list[str]:
    def row(label, x):
        inside = sum(x["inside"].values())
        return (f"| {label} | {x['wall']:.1f} | {x['iterations']} | {x['evaluations']} + {x['plain_evaluations']} | "
                f"{x['final_cost']:.6g} (noise: {r['expected_cost']:.0f}) | {x['final_defect']:.2g} | "
                f"{inside} of {len(x['inside'])} | "
                f"{x['status']} |")
    g, i = r["gauss_newton"], r["ipopt"]
    return ["", "## Multiple shooting: IPOPT against the constrained Gauss-Newton (bench/ipopt.py)", "",
            f"{r['case']}; the same problem, start and evaluations (every segment integrated with its "
            "sensitivities); IPOPT (casadi nlpsol, MUMPS) with the Gauss-Newton matrix as its Hessian "
            "(`python -m bench.run --only ipopt`).", "",
            "| solver | wall [s] | iterations | evaluations (linearised + plain) | final cost | "
            "largest defect (scaled) | true values inside their 95 % interval | status |",
            "|---|---|---|---|---|---|---|---|",
            row("constrained Gauss-Newton (ours)", g), row("IPOPT, Gauss-Newton Hessian", i), "",
            f"IPOPT / Gauss-Newton wall-time ratio {i['wall'] / g['wall']:.2f}; IPOPT's estimate lies "
            f"{r.get('ipopt_from_gauss_newton_sd', float('nan')):.2g} standard deviations from Gauss-Newton's "
            f"(largest over the parameters).  IPOPT stops at {IPOPT_MAX_ITER} iterations.  An evaluation "
            "integrates every segment, linearised with its sensitivities to the parameters and its start "
            "state, or plain (a line-search trial: cost and defects only, about a sixth of the cost); one "
            "more linearisation at each one's end gives the intervals (not counted)."]
