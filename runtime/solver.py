"""Time integration: SUNDIALS IDA through scikit-sundae on the numba backend,
SUNDIALS IDAS through CasADi on the CasADi backend.

Both return a :class:`Trajectory`; a failure does not raise: the trajectory
holds what was computed, ``complete`` is False and ``failure`` says when, why
and which states were moving fastest (relative to their tolerance).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .backends import readonly
from .model import Model
from .profiles import PackedInputs


@dataclass
class Trajectory:
    t: np.ndarray
    y: np.ndarray            # (len(t), n)
    yp: np.ndarray
    complete: bool
    stats: dict = field(default_factory=dict)
    failure: dict | None = None


def _tolerances(model: Model, opts):
    return opts.atol * model.scales


def _offending(model: Model, y, yp, atol, dt, k=4):
    """States changing most over the last step, relative to their tolerance."""
    score = np.abs(yp) * max(dt, 1e-12) / atol
    order = np.argsort(score)[::-1][:k]
    return [{"state": model.state_names[i], "value": float(y[i]), "rate": float(yp[i])} for i in order]


def integrate_ida(model: Model, backend, p, inputs: PackedInputs, y0, yp0, times, breakpoints,
                  opts, progress=None) -> Trajectory:
    from sksundae.ida import IDA

    module = backend.module
    p_ro = readonly(p)
    u_buf = np.zeros(len(model.input_names))
    u_ro = u_buf.view()
    u_ro.flags.writeable = False
    counters = {"residuals": 0, "jacobians": 0}
    res_fn, jac_fn = module.residual, module.iteration_matrix
    evaluate = inputs.evaluate

    def resfn(t, y, yp, res):
        evaluate(t, u_buf)
        res_fn(t, y, yp, p_ro, u_ro, res)
        counters["residuals"] += 1

    def jacfn(t, y, yp, res, cj, JJ):
        evaluate(t, u_buf)
        jac_fn(t, y, yp, p_ro, u_ro, cj, JJ)
        counters["jacobians"] += 1

    atol = _tolerances(model, opts)
    solver = IDA(resfn, jacfn=jacfn, rtol=opts.rtol, atol=atol, max_step=opts.max_step,
                 max_num_steps=opts.max_steps, algebraic_idx=np.flatnonzero(model.algebraic),
                 linsolver="dense")
    tic = time.perf_counter()
    solver.init_step(float(times[0]), np.array(y0, dtype=float), np.array(yp0, dtype=float))
    ts, ys, yps = [times[0]], [np.array(y0)], [np.array(yp0)]
    steps, failure = 0, None
    last_t, last_y, last_yp = times[0], y0, yp0
    for t_out in times[1:]:
        while True:
            stops = [b for b in breakpoints if last_t < b < t_out]
            tstop = stops[0] if stops else t_out
            r = solver.step(float(tstop), method="onestep", tstop=float(tstop))
            if not r.success:
                failure = {"time": float(last_t), "cause": str(r.message), "status": int(r.status),
                           "states": _offending(model, last_y, last_yp, atol, r.t - last_t if r.t else 0)}
                break
            steps += 1
            last_t, last_y, last_yp = float(r.t), np.array(r.y), np.array(r.yp)
            if last_t >= t_out - 1e-12 * max(1.0, abs(t_out)):
                break
        if failure:
            break
        ts.append(last_t)
        ys.append(last_y)
        yps.append(last_yp)
        if progress:
            progress(last_t)
    wall = time.perf_counter() - tic
    stats = {"solver": "SUNDIALS IDA (scikit-sundae)", "steps": steps,
             "residual_evaluations": counters["residuals"],
             "jacobian_evaluations": counters["jacobians"], "wall_time": wall,
             "rtol": opts.rtol, "atol": opts.atol, "max_step": opts.max_step}
    return Trajectory(np.array(ts), np.array(ys), np.array(yps), failure is None, stats, failure)


def integrate_idas(model: Model, backend, p, profiles: list, y0, yp0, times, breakpoints,
                  opts, progress=None, chunk: float = 1.0) -> Trajectory:
    """CasADi's IDAS on the semi-explicit form: x = differential states,
    z = (algebraic states, derivatives of the differential states),
    x' = z_xdot, 0 = F(t, y(x, z), y'(z)); states scaled by their typical size
    so that one absolute tolerance fits all.  One integrator over the whole
    output grid; if it fails, the run is repeated in chunks of ``chunk`` seconds
    to keep what can be computed and to locate the failure."""
    import casadi as ca

    mod = backend.module
    alg = np.flatnonzero(model.algebraic)
    diff = np.flatnonzero(~model.algebraic)
    scale = model.scales
    n = model.n
    t = ca.SX.sym("t")
    x = ca.SX.sym("x", len(diff))
    z = ca.SX.sym("z", len(alg) + len(diff))
    pp = ca.SX.sym("p", len(p))
    y = [None] * n
    yp = [ca.SX(0)] * n
    for k, i in enumerate(diff):
        y[i] = scale[i] * x[k]
        yp[i] = scale[i] * z[len(alg) + k]
    for k, i in enumerate(alg):
        y[i] = scale[i] * z[k]
    F = mod.residual_expr(t, ca.vertcat(*y), ca.vertcat(*yp), pp,
                          ca.vertcat(*[prof.casadi(t) for prof in profiles]))
    dae = {"t": t, "x": x, "z": z, "p": pp, "ode": z[len(alg):], "alg": F}
    options = {"abstol": opts.atol, "reltol": opts.rtol, "max_num_steps": opts.max_steps,
               "calc_ic": False, "max_step_size": opts.max_step, "suppress_algebraic": True}

    def pack(yy, yyp):
        return yy[diff] / scale[diff], np.concatenate([yy[alg] / scale[alg], yyp[diff] / scale[diff]])

    def unpack(X, Z):
        yy, yyp = np.empty(n), np.zeros(n)
        yy[diff] = X * scale[diff]
        yy[alg] = Z[:len(alg)] * scale[alg]
        yyp[diff] = Z[len(alg):] * scale[diff]
        return yy, yyp

    def run(t0, grid, yy, yyp):
        integ = ca.integrator("idas", "idas", dae, float(t0), [float(g) for g in grid], options)
        x0, z0 = pack(yy, yyp)
        out = integ(x0=x0, z0=z0, p=p)
        X, Z = np.asarray(out["xf"]), np.asarray(out["zf"])
        states = [unpack(X[:, j], Z[:, j]) for j in range(len(grid))]
        return states, int(integ.stats().get("nsteps", 0))

    tic = time.perf_counter()
    y0, yp0 = np.asarray(y0, dtype=float), np.asarray(yp0, dtype=float)
    ts, ys, yps = [times[0]], [y0], [yp0]
    failure, steps = None, 0
    try:
        states, steps = run(times[0], times[1:], y0, yp0)
        for g, (yy, yyp) in zip(times[1:], states):
            ts.append(g); ys.append(yy); yps.append(yyp)
        if progress:
            progress(times[-1])
    except RuntimeError:
        edges = sorted(set(np.concatenate([np.arange(times[0], times[-1], chunk), [times[-1]],
                                           breakpoints])))
        current = (y0, yp0)
        for a, b in zip(edges[:-1], edges[1:]):
            grid = [g for g in times if a < g <= b + 1e-12]
            if not grid or grid[-1] < b - 1e-12:
                grid.append(b)
            try:
                states, nst = run(a, grid, *current)
            except RuntimeError as exc:
                lines = [ln for ln in str(exc).strip().splitlines() if ln.strip()]
                failure = {"time": float(a), "cause": lines[-1] if lines else "IDAS failed",
                           "states": _offending(model, ys[-1], yps[-1], _tolerances(model, opts), b - a)}
                break
            steps += nst
            current = states[-1]
            for g, (yy, yyp) in zip(grid, states):
                if any(abs(g - tt) < 1e-9 for tt in times):
                    ts.append(g); ys.append(yy); yps.append(yyp)
            if progress:
                progress(b)
    wall = time.perf_counter() - tic
    stats = {"solver": "SUNDIALS IDAS (CasADi)", "steps": steps, "wall_time": wall,
             "rtol": opts.rtol, "atol": opts.atol, "max_step": opts.max_step}
    return Trajectory(np.array(ts), np.array(ys), np.array(yps), failure is None, stats, failure)
