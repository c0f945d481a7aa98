"""Multiple shooting for long tests: each test cut into segments of about
``segment`` seconds, each integrated by IDAS (CasADi) with sensitivities to
the free parameters and to its own initial differential state; continuity
between segments as equality constraints; a constrained Gauss-Newton on the
whole (Bock's method, the KKT system solved as it stands, not condensed).

Why: over a long, path-unstable manoeuvre (figure8, 25 s) a small parameter
change moves the end of a single-shooting path by metres, and the cost has
local minima on the bounds; a segment of a second or two starts from the
measurements and sees only its own stretch of path, so the cost is close to
quadratic and the continuity defects close linearly.

Decision variables: the fitted parameters (scaled as in :mod:`.fit`), the
sensor offsets (in units of the channel noise), the streams' time offsets [s]
(:mod:`.streams`) and, for every segment but a
test's first (which starts from the scenario's consistent initial state, its
derivatives to the parameters by the solver layer), the differential states
at its start, each scaled by 1000 x its absolute tolerance; the algebraic
states follow from the layer's consistent initialisation (``prepare(...,
initial=y)``).  Segment starts are initialised from the measurements where
a fitted channel is a differential state (the state itself, or an output
channel equal to one, e.g. ``V1.x`` and the state ``V1_x``; checked on the
first segment's values) and from the end of the segment before elsewhere.

A step: the KKT system of the linearised problem (Gauss-Newton Hessian of the
data, priors and offsets; linearised continuity) with a Levenberg term of
1e-8 on the parameters, scaled back to the first bound it meets, then a
backtracking line search on the L1 merit function cost + nu |c|_1 (nu above
the largest multiplier), each trial judged by plain runs of the segments (no
sensitivities: about a sixth of a linearisation's cost) and only the accepted
one linearised.  Converged when the next step moves no parameter by
more than WITHIN_SD (0.1) of its standard deviation (from the KKT inverse) or
by less than ``tolerance``, with every continuity defect below CLOSE (1000 x
the state's absolute tolerance); or, when no step lowers the merit function,
with less than 1 (0.5 chi^2) predicted and the defects below CLOSE (the
simulation's noise floor).  :func:`~.fit.calibrate` then takes the residuals,
covariance and report from one single-shooting run per test at the estimate
(no further iterations: over a long, path-unstable run they would only add
its integration noise)."""
from __future__ import annotations

import multiprocessing
import os
import signal
import time
from dataclasses import dataclass, field

import numpy as np
from dualsteer.runtime.forking import fork_is_safe
from dualsteer.runtime.interrupt import raise_if_pending
from dualsteer.runtime.model import Model
from dualsteer.runtime.solvers import InitialConditionError, Sensitivities, absolute_tolerances, prepare, solver

from .antenna import at_point
from .loss import robust, threshold_of
from .parameters import with_values
from .samples import channel_columns, fitted_samples
from .streams import label, rate, stream_of

SEGMENT = 2.0          # [s] default length of a shooting segment
AUTO_SPAN = 6.0        # [s] a test whose fitted span exceeds this is fitted by multiple shooting (shooting = "auto")
STATE_SCALE = 1e3      # a segment's start state in units of STATE_SCALE x the state's absolute tolerance
MERIT_DECREASE = 1e-4  # Armijo constant of the line search
WITHIN_SD = 0.1        # converged when the next step moves no parameter by more than this x its sd
HANDOVER_SD = 10.0    # steps within this many sd (defects closed): single shooting finishes (None: never)
CLOSE = 1.0            # [scaled] continuity defects below this (1000 x atol) are left to single shooting


def use_multiple_shooting(cal) -> bool:
    """The documented rule: ``[fit] shooting`` "single" or "multiple" as given;
    "auto" (the default): multiple shooting when some test's fitted samples span
    more than AUTO_SPAN (6 s) and the segments would be at least two.  A static
    test's rows (calibration/static.py) join either: they depend on the parameters
    only (``prior_fn`` of :func:`multiple_shooting` carries them)."""
    from .samples import fitted_span
    if cal.shooting != "auto":
        return cal.shooting == "multiple"
    return any(fitted_span(cal, t) > max(AUTO_SPAN, 2 * cal.segment) for t in cal.tests)


@dataclass
class Segment:
    test: int
    index: int                      # within its test (0: from the scenario's initial state)
    times: np.ndarray               # the integration grid: start, samples, end [s]
    rows: list                      # (channel, grid indices, measured, ChannelSpec, global row offset)


@dataclass
class Layout:
    """Where each decision variable is: parameters, offsets, segment starts."""
    n_phi: int
    offsets: list                   # (test, channel) per offset variable
    starts: dict                    # (test, segment index) -> first column of its start state
    n: int
    segments: list
    m: int                          # data rows


def cut(cal, length: float) -> list[Segment]:
    """The segments of every test: [0, last fitted sample] cut into pieces of about ``length`` s."""
    out = []
    m = 0
    for ti, test in enumerate(cal.tests):
        sampled = fitted_samples(cal, test)
        end = max(t[-1] for t, _, _ in sampled.values())
        k = max(1, int(round(end / length)))
        edges = np.linspace(0.0, end, k + 1)
        for j in range(k):
            a, b = edges[j], edges[j + 1]
            pieces = {}
            for name, (t, y, ch) in sampled.items():
                sel = (t >= a) & ((t < b) | (j == k - 1))
                if sel.any():
                    pieces[name] = (t[sel], y[sel], ch)
            grid = np.unique(np.concatenate([[a, b]] + [p[0] for p in pieces.values()]))
            rows = []
            for name, (t, y, ch) in pieces.items():
                rows.append((name, np.searchsorted(grid, t), y, ch, m))
                m += len(t)
            out.append(Segment(ti, j, grid, rows))
    return out


def _layout(cal, segments, n_phi) -> Layout:
    offsets = [(ti, ch.name) for ti, test in enumerate(cal.tests) for ch in cal.channels
               if ch.offset and ch.name in fitted_samples(cal, test)]
    offsets += [(ti, label(stream)) for ti, test in enumerate(cal.tests) for stream, channels in cal.streams.items()
                if any(c in fitted_samples(cal, test) for c in channels)]     # the streams' time offsets [s]
    n = n_phi + len(offsets)
    starts = {}
    model = Model.load(cal.tests[0].scenario.model)
    n_s = int((~model.algebraic).sum())
    for seg in segments:
        if seg.index > 0:
            starts[seg.test, seg.index] = n
            n += n_s
    m = sum(len(r[1]) for seg in segments for r in seg.rows)
    return Layout(n_phi, offsets, starts, n, segments, m)


def _measured_states(model, cal, first_solution, segment) -> dict:
    """Differential state index -> (test-independent) channel name whose samples are that state:
    a channel named as the state, or an output equal to it (``V1.x`` and ``V1_x``) on the
    first segment's grid."""
    diff = set(np.flatnonzero(~model.algebraic))
    out = {}
    outputs = first_solution.outputs()
    for name, _idx, _y, ch, _ in segment.rows:
        if ch.point is not None:        # logged at a point of the body, not the state
            continue
        state = name if name in model.state_index else name.replace(".", "_")
        i = model.state_index.get(state)
        if i is None or i not in diff:
            continue
        value = channel_columns(model, name, outputs, first_solution.y)
        if np.allclose(value, first_solution.y[:, i], rtol=1e-9, atol=1e-12):
            out[i] = name
    return out


def _segment_problem(cal, seg, params, y_start, model):
    test = cal.tests[seg.test]
    if seg.index == 0:
        return prepare(model, params, test.scenario, backend="numba", times=seg.times)
    return prepare(model, params, test.scenario, backend="numba", initial=y_start, times=seg.times,
                   t0=float(seg.times[0]))


def _plain_segment(cal, seg, params, y_start, model):
    """(ok, end state or why not, solution) of one segment without sensitivities."""
    try:
        problem = _segment_problem(cal, seg, params, y_start, model)
    except InitialConditionError as exc:
        return False, f"initial conditions at t = {seg.times[0]:g} s: {exc}", None
    sol = solver("casadi").solve(problem)
    if sol.failure is not None:
        return False, f"IDAS failed in the segment from t = {seg.times[0]:g} s: {sol.failure.cause}", None
    return True, sol.y[-1].copy(), sol


@dataclass
class SegmentRun:
    ok: bool
    why: str = ""
    y_end: np.ndarray | None = None
    rows: list = field(default_factory=list)          # (global offset, residual, d/d phi, d/d start)
    end_phi: np.ndarray | None = None                # d y_end(diff) / d phi (n_s x n_phi), scaled
    end_start: np.ndarray | None = None              # d y_end(diff) / d start (n_s x n_s), scaled
    solution: object = None
    steps: int = 0


def _run_segment(cal, seg, params, y_start, dirs, dv, scales, diff, model, plain=False) -> SegmentRun:
    """One segment with sensitivities to the active directions and to its start state
    (``plain``: without; the derivative blocks are then zeros of their shapes: a line-search
    trial needs the cost and the defects only)."""
    try:
        problem = _segment_problem(cal, seg, params, y_start, model)
    except InitialConditionError as exc:
        return SegmentRun(False, f"initial conditions at t = {seg.times[0]:g} s: {exc}")
    n_p, n_s = len(problem.p), len(diff)
    if plain:
        return _plain_run(cal, seg, params, problem, dirs, n_s, model)
    D = np.column_stack([d.seed(n_p) for d in dirs]) if dirs else np.zeros((n_p, 0))
    S = None
    if seg.index > 0:
        S = np.zeros((model.n, n_s))
        S[diff, np.arange(n_s)] = scales
    request = Sensitivities(parameters=D, initial_state=S,
                            scale=np.array([abs(d.value) if d.value != 0 else 1.0 for d in dirs]))
    sol = solver("casadi").solve(problem, sensitivities=request)
    if sol.failure is not None:
        return SegmentRun(False, f"IDAS failed in the segment from t = {seg.times[0]:g} s: {sol.failure.cause}")
    k = len(dirs)
    dS, dO = sol.sensitivities.d_states, sol.sensitivities.d_outputs
    outputs = sol.outputs()
    rows = []
    logged = stream_of(cal)
    for name, idx, y, ch, offset in seg.rows:
        if ch.point is None:
            full = channel_columns(model, name, outputs, sol.y)
            block = channel_columns(model, name, dO, dS)[idx]           # len x (k + m)
        else:                           # logged at a point of the body (an antenna): calibration/antenna.py
            full, block = at_point(ch, lambda n: channel_columns(model, n, outputs, sol.y),
                                   lambda n: channel_columns(model, n, dO, dS), params, dirs)
            block = block[idx]
        sim = full[idx]
        clock = -rate(seg.times, full)[idx] / ch.noise if name in logged else None   # d r / d time offset
        rows.append((offset, name, (sim - y) / ch.noise, block[:, :k] * dv / ch.noise,
                     block[:, k:] / ch.noise, sim, clock))
    end = dS[-1][diff]
    return SegmentRun(True, "", sol.y[-1].copy(), rows, end[:, :k] * dv,
                      end[:, k:] if seg.index > 0 else None, sol, sol.statistics.steps)


def _plain_run(cal, seg, params, problem, dirs, n_s, model) -> SegmentRun:
    """:func:`_run_segment` without sensitivities (IDAS on the same compiled C)."""
    sol = solver("casadi").solve(problem)
    if sol.failure is not None:
        return SegmentRun(False, f"IDAS failed in the segment from t = {seg.times[0]:g} s: {sol.failure.cause}")
    k = len(dirs)
    outputs = sol.outputs()
    rows = []
    logged = stream_of(cal)
    for name, idx, y, ch, offset in seg.rows:
        if ch.point is None:
            full = channel_columns(model, name, outputs, sol.y)
        else:
            full = at_point(ch, lambda n: channel_columns(model, n, outputs, sol.y), None, params, [])[0]
        sim = full[idx]
        clock = -rate(seg.times, full)[idx] / ch.noise if name in logged else None
        rows.append((offset, name, (sim - y) / ch.noise, np.zeros((len(idx), k)), np.zeros((len(idx), n_s)), sim,
                     clock))
    return SegmentRun(True, "", sol.y[-1].copy(), rows, np.zeros((n_s, k)),
                      np.zeros((n_s, n_s)) if seg.index > 0 else None, sol, sol.statistics.steps)


_WORK: dict = {}      # what a forked worker needs (set before the pool forks): cal, segments, model, ...


def _worker_signals() -> None:
    """A segment worker leaves Ctrl-C to the fit's process (which stops between segments and
    terminates the pool): a KeyboardInterrupt raised inside a worker would end it with its task
    unanswered, and the parent's map would wait for that answer for ever.  SIGTERM gets its default
    back (the handler inherited by the fork would only mark it), so that ``pool.terminate()`` ends
    the workers."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _mapped(pool, tasks: list) -> list:
    """``pool.map`` that notices a signal of the fit's own process while the workers run."""
    pending = pool.map_async(_segment_task, tasks, chunksize=1)
    while True:
        raise_if_pending()
        try:
            return pending.get(timeout=0.05)
        except multiprocessing.TimeoutError:
            continue


def _segment_task(task):
    """One segment in a worker process: (segment index, values [SI], start state) -> SegmentRun."""
    j, values, y0, plain = task
    w = _WORK
    params = with_values(w["cal"].params, w["dirs"], values)
    run = _run_segment(w["cal"], w["segments"][j], params, y0, w["sub"], w["dv"](values), w["scales"], w["diff"],
                       w["model"], plain)
    run.solution = None
    return run


def workers() -> int:
    """Worker processes for the segments: the cores this process may use (at most 2 pay on this
    project's machines: docs/performance.md); 1 (none) where a fork is not safe (macOS, a process
    with threads such as a Jupyter kernel: runtime/forking.py)."""
    if not fork_is_safe():
        return 1
    return max(1, min(2, len(os.sched_getaffinity(0))))


@dataclass
class Linearisation:
    cost: float
    c: np.ndarray                   # continuity defects (scaled)
    H: np.ndarray
    g: np.ndarray
    A: np.ndarray
    runs: list
    r_data: np.ndarray


def _linearise(cal, lay, runs, z, diff, scales, prior_rows) -> Linearisation:
    n = lay.n
    H = np.zeros((n, n))
    g = np.zeros(n)
    cost = 0.0
    r_data = np.zeros(lay.m)
    off_index = {key: lay.n_phi + i for i, key in enumerate(lay.offsets)}
    threshold = threshold_of(cal)
    logged = stream_of(cal)
    for seg, run in zip(lay.segments, runs):
        cols_start = lay.starts.get((seg.test, seg.index))
        for offset, name, r, Jp, Js, _, clock in run.rows:
            cols = list(range(lay.n_phi))
            blocks = [Jp]
            oi = off_index.get((seg.test, name))
            if oi is not None:
                r = r + z[oi]
                cols.append(oi)
                blocks.append(np.ones((len(r), 1)))
            if name in logged:          # the stream's time offset: linear to first order (calibration/streams.py)
                oi = off_index[seg.test, label(logged[name])]
                r = r + z[oi] * clock
                cols.append(oi)
                blocks.append(clock[:, None])
            if cols_start is not None:
                cols += list(range(cols_start, cols_start + len(diff)))
                blocks.append(Js)
            J = np.hstack(blocks)
            r, J = robust(r, J, threshold)
            H[np.ix_(cols, cols)] += J.T @ J
            g[cols] += J.T @ r
            cost += 0.5 * float(r @ r)
            r_data[offset:offset + len(r)] = r
    for r, row in prior_rows:           # priors on the parameters
        H[:lay.n_phi, :lay.n_phi] += np.outer(row, row)
        g[:lay.n_phi] += row * r
        cost += 0.5 * r * r
    # continuity: end of segment j (scaled) - start of segment j + 1 = 0
    c, A = [], []
    for _j, (seg, run) in enumerate(zip(lay.segments, runs)):
        nxt = lay.starts.get((seg.test, seg.index + 1))
        if nxt is None:
            continue
        n_s = len(diff)
        a = np.zeros((n_s, n))
        a[:, :lay.n_phi] = run.end_phi / scales[:, None]
        here = lay.starts.get((seg.test, seg.index))
        if here is not None:
            a[:, here:here + n_s] = run.end_start / scales[:, None]
        a[:, nxt:nxt + n_s] -= np.eye(n_s)
        c.append(run.y_end[diff] / scales - z[nxt:nxt + n_s])
        A.append(a)
    c = np.concatenate(c) if c else np.zeros(0)
    A = np.vstack(A) if A else np.zeros((0, n))
    return Linearisation(cost, c, H, g, A, runs, r_data)


@dataclass
class ShootingResult:
    values: np.ndarray              # [SI] per active direction
    history: list
    notes: list
    converged: bool
    why: str
    segments: int
    wall: float
    handover: bool = False          # stopped within HANDOVER_SD: single shooting finishes
    z: np.ndarray | None = None     # the decision variables at the end (scaled; parameters, offsets, starts)


def multiple_shooting(cal, dirs, values, active, kinds, s, lo, hi, prior_fn, progress=None,
                      handover: bool = True, optimiser=None) -> ShootingResult:
    """Fit the ``active`` directions by multiple shooting from ``values`` [SI]
    (``kinds``, ``s``: their scaling; ``lo``, ``hi``: scaled bounds; ``prior_fn(phi)``:
    the rows that depend on the parameters only, the priors' and the static tests'
    (residual, d residual / d phi over the active directions); ``handover``:
    stop within HANDOVER_SD for single shooting to finish).  ``optimiser``: another solver of
    the same problem in place of the constrained Gauss-Newton (bench/ipopt.py's IPOPT), called
    as ``optimiser(z, lin, evaluate, lay, bounds)`` (``z``: the decision variables at the start,
    ``lin``: the :class:`Linearisation` there, ``evaluate(z)``: (Linearisation or None, why),
    ``bounds``: (low, high) of the scaled parameters in z) and returning (z, history,
    converged, why)."""
    from .fit import _dvalue_dphi, _to_phi, _to_values
    tic = time.perf_counter()
    model = Model.load(cal.tests[0].scenario.model)
    diff = np.flatnonzero(~model.algebraic)
    options = cal.tests[0].scenario.solver
    scales = STATE_SCALE * np.asarray(absolute_tolerances(model, options), dtype=float)[diff]
    act = np.flatnonzero(active)
    sub = [dirs[i] for i in act]
    segments = cut(cal, cal.segment)
    lay = _layout(cal, segments, len(act))
    phi_all = _to_phi(values, kinds, s)

    def state_of(phi_act):
        full = phi_all.copy()
        full[act] = phi_act
        v = _to_values(full, kinds, s)
        return v, with_values(cal.params, dirs, v), _dvalue_dphi(v, kinds, s)[act]

    def starts_of(z):
        """Full start states of the segments from z (algebraic parts: the last guesses)."""
        out = []
        for seg in segments:
            y0 = None
            if seg.index > 0:
                y0 = guesses[seg.test, seg.index].copy()
                col = lay.starts[seg.test, seg.index]
                y0[diff] = z[col:col + len(diff)] * scales
            out.append(y0)
        return out

    def initialise(z):
        """The segment starts by one pass of plain runs at the start values: each from the end of
        the one before, its measured differential states from the measurements."""
        _, params, _ = state_of(z[:lay.n_phi])
        measured, y_prev = {}, None
        for seg in segments:
            raise_if_pending()
            starts = [None]
            if seg.index > 0:
                y0 = y_prev.copy()
                test = cal.tests[seg.test]
                for i, name in measured.items():
                    ser = test.measurement.channels.get(name)
                    if ser is not None and ser.t[0] <= seg.times[0] <= ser.t[-1]:
                        y0[i] = np.interp(seg.times[0], ser.t, ser.values)
                # the measured states with the simulated rest may admit no consistent start
                # (a noisy angle against a closed loop's constraint): then the simulated end
                # state alone, consistent by construction
                starts = [y0, y_prev]
            for y0 in starts:
                if y0 is not None:
                    col = lay.starts[seg.test, seg.index]
                    z[col:col + len(diff)] = y0[diff] / scales
                    guesses[seg.test, seg.index] = y0
                ok, y_end, sol = _plain_segment(cal, seg, params, y0, model)
                if ok:
                    break
            if not ok:
                return None, y_end
            y_prev = y_end
            if seg.index == 0 and seg.test == 0:
                measured.update(_measured_states(model, cal, sol, seg))
        return measured, ""

    def evaluate(z, plain=False):
        """Every segment at z, linearised (``plain``: cost and defects only, no sensitivities)."""
        v, params, dv = state_of(z[:lay.n_phi])
        starts = starts_of(z)
        if pool is not None:
            runs = _mapped(pool, [(j, v, y0, plain) for j, y0 in enumerate(starts)])
        else:
            runs = []
            for seg, y0 in zip(segments, starts):
                raise_if_pending()
                runs.append(_run_segment(cal, seg, params, y0, sub, dv, scales, diff, model, plain))
                if not runs[-1].ok:
                    break
        raise_if_pending()
        bad = next((r for r in runs if not r.ok), None)
        if bad is not None:
            return None, bad.why
        for seg, run in zip(segments, runs):        # algebraic guesses for the next consistency solves
            nxt = (seg.test, seg.index + 1)
            if nxt in lay.starts:
                guesses[nxt] = run.y_end.copy()
        return _linearise(cal, lay, runs, z, diff, scales, prior_fn(z[:lay.n_phi])), ""

    guesses: dict = {}
    z = np.zeros(lay.n)
    z[:lay.n_phi] = phi_all[act]
    pool = None
    measured, why = initialise(z)
    if measured is None:
        return ShootingResult(values, [], [], False, f"the simulation at the start values failed: {why}",
                              len(segments), time.perf_counter() - tic)
    n_workers = workers() if len(segments) > 1 else 1
    if n_workers > 1:
        _WORK.update(cal=cal, segments=segments, model=model, dirs=dirs, sub=sub, scales=scales, diff=diff,
                     dv=lambda v: _dvalue_dphi(v, kinds, s)[act])
        pool = multiprocessing.get_context("fork").Pool(n_workers, initializer=_worker_signals)
    try:
        lin, why = evaluate(z)
        if lin is None:
            return ShootingResult(values, [], [], False, f"the simulation at the start values failed: {why}",
                                  len(segments), time.perf_counter() - tic)
        notes = notes_for(measured, segments, diff, cal, n_workers)
        if optimiser is not None:
            z, history, converged, why = optimiser(z, lin, evaluate, lay, (lo[act], hi[act]))
            v, _, _ = state_of(z[:lay.n_phi])
            return ShootingResult(v, history, notes, converged, why, len(segments), time.perf_counter() - tic, z=z)
        return _iterate(cal, lay, z, lin, evaluate, act, lo, hi, notes, progress, tic, len(segments), state_of,
                        HANDOVER_SD if handover else None)
    finally:
        if pool is not None:
            pool.terminate()
            _WORK.clear()


def notes_for(measured, segments, diff, cal, n_workers):
    return [f"multiple shooting: {len(segments)} segments of about {cal.segment:g} s, "
            f"{len(diff)} differential states per segment start, {n_workers} worker process(es); starts "
            f"initialised from the measured channels {', '.join(sorted(set(measured.values()))) or '(none)'} "
            f"and the segment before"]


def _iterate(cal, lay, z, lin, evaluate, act, lo, hi, notes, progress, tic, n_segments, state_of, handover_sd):
    nu = 1.0
    history = [{"iteration": 0, "cost": lin.cost, "defect": float(np.abs(lin.c).max(initial=0.0)),
                "step": 0.0, "alpha": 1.0, "accepted": True, "shooting": "multiple"}]
    converged, why, handover = False, "", False
    for it in range(1, cal.max_iterations + 1):
        n, nc = lay.n, len(lin.c)
        reg = np.zeros(n)
        reg[:lay.n_phi] = 1e-8 * np.maximum(np.diag(lin.H)[:lay.n_phi], 1.0)
        K = np.zeros((n + nc, n + nc))
        K[:n, :n] = lin.H + np.diag(reg)
        K[:n, n:] = lin.A.T
        K[n:, :n] = lin.A
        rhs = np.concatenate([-lin.g, -lin.c])
        try:
            sol = np.linalg.solve(K, rhs)
        except np.linalg.LinAlgError:
            sol = np.linalg.lstsq(K, rhs, rcond=None)[0]
        dz, mult = sol[:n], sol[n:]
        # keep the parameters within their bounds (the step scaled back to the first bound it meets)
        phi, dphi = z[:lay.n_phi], dz[:lay.n_phi]
        alpha_max = 1.0
        for j in range(lay.n_phi):
            if dphi[j] > 0 and phi[j] + dphi[j] > hi[act[j]]:
                alpha_max = min(alpha_max, (hi[act[j]] - phi[j]) / dphi[j])
            elif dphi[j] < 0 and phi[j] + dphi[j] < lo[act[j]]:
                alpha_max = min(alpha_max, (lo[act[j]] - phi[j]) / dphi[j])
        alpha_max = max(alpha_max, 0.0)
        nu = max(nu, 1.5 * float(np.abs(mult).max(initial=0.0)))
        merit = lin.cost + nu * float(np.abs(lin.c).sum())
        slope = float(lin.g @ dz) - nu * float(np.abs(lin.c).sum())
        step = float(np.abs(dphi).max(initial=0.0))
        defect = float(np.abs(lin.c).max(initial=0.0))
        gain = -float(lin.g @ dz)          # Gauss-Newton's predicted decrease of the cost (linearised)
        # the parameters' standard deviations (scaled) from the KKT system: the step in units of them
        try:
            sd = np.sqrt(np.abs(np.diag(np.linalg.inv(K)[:lay.n_phi, :lay.n_phi])))
        except np.linalg.LinAlgError:
            sd = np.full(lay.n_phi, np.inf)
        within = float(np.max(np.abs(dphi) / np.maximum(sd, 1e-300), initial=0.0))
        if (step < cal.tolerance or within < WITHIN_SD) and defect < CLOSE:
            converged = True
            notes.append(f"multiple shooting converged: the next step {within:.2g} standard deviations, "
                         f"largest continuity defect {defect:.3g} (scaled)")
            break
        if handover_sd is not None and within < handover_sd and defect < CLOSE:
            converged = handover = True
            notes.append(f"multiple shooting handed over to single shooting: the next step {within:.2g} "
                         f"standard deviations (below {handover_sd:g}), largest continuity defect {defect:.3g} "
                         "(scaled)")
            break
        alpha, accepted = alpha_max, False
        for _ in range(8):
            trial = z + alpha * dz
            # a trial is judged by plain runs (cost and defects: about a sixth of a run with the
            # sensitivities to the parameters and the start states); the accepted one is then linearised
            new, _ = evaluate(trial, plain=True)
            if new is not None:
                m_new = new.cost + nu * float(np.abs(new.c).sum())
                if m_new <= merit + MERIT_DECREASE * alpha * min(slope, 0.0) or \
                        (alpha == alpha_max and m_new < merit):
                    new, _ = evaluate(trial)
                    if new is not None:
                        z, lin, accepted = trial, new, True
                        break
            alpha *= 0.5
        history.append({"iteration": it, "cost": lin.cost, "defect": float(np.abs(lin.c).max(initial=0.0)),
                        "step": alpha * step if accepted else 0.0, "alpha": alpha if accepted else 0.0,
                        "accepted": accepted, "shooting": "multiple", "within_sd": within})
        if progress is not None:
            progress(history[-1])
        if not accepted:
            # near the optimum the merit function is only as smooth as the integration: with
            # little left to gain and small defects, the single-shooting iterations finish
            if gain < 1.0 and defect < CLOSE:
                converged = True
                notes.append(f"multiple shooting stopped at the simulation's noise floor (predicted gain "
                             f"{gain:.3g}, largest defect {defect:.3g})")
            else:
                why = "no step lowered the merit function (cost + nu |continuity defects|)"
            break
    else:
        why = f"{cal.max_iterations} iterations without convergence"
    v, _, _ = state_of(z[:lay.n_phi])
    return ShootingResult(v, history, notes, converged, why, n_segments, time.perf_counter() - tic, handover, z)
