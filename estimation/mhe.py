"""Moving-horizon estimation (``method = "mhe"``): the estimate of a window of
the last ``[mhe] window`` seconds of measurements, re-solved every ``shift``
seconds (estimation/mhe_window.py: the NLP, implicit Euler on the generated
CasADi residual, IPOPT with the Gauss-Newton Hessian).

* **Windows.**  The nodes are the filter's grid (every multiple of 1/rate and
  every sample time, as the filter's steps), each interval cut into
  ``substeps``.  The first windows grow from the span's start by one shift at a
  time until they hold ``window`` seconds; then each moves by a shift.  Each
  window's newest ``shift`` seconds are reported (the estimate at a time uses
  the measurements up to the window's end: a filter, not a smoother, the same
  information as the EKF's at that time; the last window reports all of its
  nodes that no earlier window reported).
* **Arrival cost.**  The first window's x_0 has the filter's prior (``[initial]``:
  its mean, a draw with ``draw``, and covariance).  A later window's start node
  has the previous window's estimate there and, as its covariance, the previous
  window's *filtered* covariance there: the inverse Gauss-Newton KKT matrix of
  the arrival cost and the nodes up to that node only (the measurements after it
  are in the new window: counted once).
* **Warm start.**  The previous window's nodes shifted (the variables, and the
  constraints' multipliers); the new nodes from a plain prediction (IDA, the
  solver layer's persistent restart) from the previous window's last node.
  IPOPT then takes at most ``iterations`` iterations (``first_iterations`` for
  the first window); the iterate is used as it stands when the limit is reached
  (``summary.json``: ``mhe.limited``, the largest constraint violation).
* **Process noise** as the filter's (``[process]``): the inputs' noise held over
  each interval (du_k, sd per interval), the states' white noise and the
  integration noise (q_k: variance q^2 h + (integration (rtol |x| + atol))^2 per
  interval).
* **Outliers.**  After each converged solve a sample whose whitened residual
  squared exceeds the chi-square ``gate`` quantile of its channels is rejected (its
  weight 0) and the window solved again (at most twice; an iterate at the
  iteration limit rejects nothing: its residuals are not yet the fit's); records: that statistic of each reported
  sample (a post-fit residual: its mean is below the NIS's 1 per channel).
* **Standard deviations.**  From the window's inverse Gauss-Newton KKT matrix:
  the covariance of x at each reported node (scaled as the filter's P), mapped
  to every state and output channel through the tangent of the constraint
  manifold there (estimation/linearise.py, as the filter).
"""
from __future__ import annotations

import time

import numpy as np
import scipy.linalg
from dualsteer.runtime.interrupt import raise_if_pending
from dualsteer.runtime.solvers import backend, solver

from .filter import FilterFailed, UpdateRecord
from .gating import threshold
from .linearise import linearise
from .measurements import SensorModel, predicted
from .mhe_window import WindowProblem, bdf_coefficients

FIRST_STEP = 0.01        # [1] IDA's first step of a warm start's prediction: this fraction of an interval
EULER = np.array([1.0, -1.0, 0.0])   # implicit Euler's coefficients of x_k, x_{k-1}, x_{k-2}
NEWTON_ITERATIONS = 10   # of the BDF step in a defect


class MovingHorizon:
    """The windows over ``grid`` (the filter's steps) for ``config`` from ``problem``
    (the consistent start, :func:`~.run.start_problem`), ``P0`` [state units^2]."""

    def __init__(self, config, problem, sensors: list[SensorModel], grid: np.ndarray, rows: list[dict],
                 P0: np.ndarray, input_sd: np.ndarray, state_q: np.ndarray):
        self.config, self.problem, self.model = config, problem, problem.model
        model = self.model
        self.diff = np.flatnonzero(~model.algebraic)
        self.scale = np.asarray(model.atol, dtype=float)
        self.sdiff = self.scale[self.diff]
        spec = config.mhe
        self.sub = int(spec.substeps)
        self.grid = grid
        self.t = np.concatenate([np.linspace(a, b, self.sub + 1)[:-1] for a, b in zip(grid[:-1], grid[1:])]
                                + [grid[-1:]])
        self.on_grid = np.arange(len(grid)) * self.sub          # node index of each grid step
        self.window = int(round(spec.window * config.rate)) * self.sub
        self.shift = int(round(spec.shift * config.rate)) * self.sub
        self.noisy = np.flatnonzero(input_sd > 0)
        self.input_sd = np.asarray(input_sd, dtype=float)[self.noisy]
        self.state_q = np.asarray(state_q, dtype=float)
        self.functions = backend(model, "casadi").functions
        self.numba = backend(model, "numba")
        self.predictor = solver("numba", persistent=True)
        self.sensors = sensors
        self._slots(sensors, rows)
        self._problems: dict[tuple[int, int], WindowProblem] = {}
        self.y = np.full((len(self.t), model.n), np.nan)
        self.yp = np.full((len(self.t), model.n), np.nan)
        self.du = np.zeros((len(self.t), len(self.noisy)))
        self.D = np.zeros((len(self.t), model.n))
        self.D1 = np.zeros((len(self.t), model.n))      # the defect of implicit Euler (a window's first node)
        steps = np.diff(self.t)
        self.C = np.zeros((3, len(self.t)))
        self.C[:, 1:] = bdf_coefficients(steps, np.concatenate([[0.0], steps[:-1]]))
        self.y[0], self.yp[0] = problem.y0, problem.yp0
        self.xbar = np.array(problem.y0)[self.diff] / self.sdiff
        self.Pbar = P0 / np.outer(self.sdiff, self.sdiff)
        self.records: list[UpdateRecord] = []
        self.filtered: dict[int, tuple[np.ndarray, np.ndarray]] = {}   # window end -> (x / atol, P scaled)
        self.stats = {"windows": 0, "iterations": 0, "limited": 0, "max_violation": 0.0, "resolves": 0,
                      "window_wall": [], "window_nodes": []}

    # -- measurements -----------------------------------------------------------------------------

    def _slots(self, sensors, rows) -> None:
        """Every measured channel as a slot; Z and the weights at every node."""
        self.slots, self.slot_sensor = [], []
        for j, s in enumerate(sensors):
            for (kind, i), arm in zip(s.columns, s.arms):
                self.slots.append((kind, i, arm, s.bias))
                self.slot_sensor.append(j)
        self.slot_sensor = np.asarray(self.slot_sensor, dtype=int)
        ns = len(self.slots)
        self.Z = np.zeros((ns, len(self.t)))
        self.W = np.zeros((ns, len(self.t)))
        self.sample_rows = []        # (node, sensor index, its slots)
        first = 0
        for j, (s, r) in enumerate(zip(sensors, rows)):
            slots = np.arange(first, first + len(s.channels))
            first += len(s.channels)
            for k, row in r.items():
                node = self.on_grid[k]
                z = s.values[row]
                use = np.isfinite(z)
                if not use.any():
                    continue
                self.Z[slots[use], node] = z[use]
                self.W[slots[use], node] = 1.0 / s.noise
                self.sample_rows.append((node, j, slots[use]))

    # -- the loop ---------------------------------------------------------------------------------

    def run(self, report) -> None:
        """Every window; ``report(nodes, P_blocks)`` with the reported nodes and their covariances."""
        end, last = 0, len(self.t) - 1
        lam = None
        smoothed = self.config.mhe.output == "smoothed"
        done = 0                      # the last node reported
        while end < last:
            new_end = min(end + self.shift, last)
            if last - new_end < self.shift // 2 and new_end < last:      # no sliver of a last window
                new_end = last
            begin = max(0, new_end - self.window)
            self._predict(end, new_end)
            self._window_problem(new_end - begin, end == 0)         # built (once per size) outside the timing
            tic = time.perf_counter()
            w, lam, problem, pp = self._solve(begin, new_end, lam, first=(end == 0))
            next_begin = max(0, min(new_end + self.shift, last) - self.window)
            if not smoothed:
                upto = new_end
            else:                     # the nodes no later window changes (the next one's x_0 is its arrival state)
                upto = new_end if new_end == last else next_begin
            reported = [k for k in range(done + 1, upto + 1) if k % self.sub == 0]
            done = max(done, upto)
            wanted = reported + ([] if new_end in reported else [new_end])
            blocks = problem.covariance_blocks(w, pp, [k - begin for k in wanted])
            self._store(begin, new_end, w, problem)
            self.filtered[new_end] = (self.y[new_end, self.diff] / self.sdiff, blocks[wanted.index(new_end)])
            blocks = blocks[:len(reported)]
            self.stats["window_wall"].append(time.perf_counter() - tic)
            self.stats["window_nodes"].append(new_end - begin)
            report(reported, blocks)
            if next_begin > begin:
                self._arrival(problem, w, pp, begin, next_begin)
            lam = self._shifted(lam, next_begin - begin, problem)
            end = new_end
            raise_if_pending()

    def _predict(self, end: int, new_end: int) -> None:
        """The new nodes' start values: a plain prediction (IDA) from node ``end``."""
        times = self.t[end:new_end + 1]
        segment = self.problem.starting_from(float(times[0]), self.y[end], self.yp[end], times=times)
        sol = self.predictor.solve(segment)
        if sol.failure is not None:
            raise FilterFailed(sol.failure.time, f"prediction (warm start): {sol.failure.cause}")
        self.y[end + 1:new_end + 1] = sol.y[1:]
        self.yp[end + 1:new_end + 1] = sol.yp[1:]
        self.du[end + 1:new_end + 1] = 0.0
        for k in range(end + 1, new_end + 1):
            self.D[k] = self._defect(k, self.C[:, k])
            self.D1[k] = self._defect(k, EULER)

    def _defect(self, k: int, c: np.ndarray) -> np.ndarray:
        """IDA's state at node k less the BDF's step (coefficients ``c``) from the nodes before it (Newton
        on F with the BDF's iteration matrix, from IDA's state); 0 where that Newton does not converge."""
        h = self.t[k] - self.t[k - 1]
        before = c[1] * self.y[k - 1, self.diff] + (c[2] * self.y[k - 2, self.diff] if k >= 2 else 0.0)
        t, p, u = float(self.t[k]), self.problem.p, self.problem.inputs(float(self.t[k]))
        y = np.array(self.y[k])
        yp = np.zeros_like(y)
        limit = 1e-3 * self.scale
        for _ in range(NEWTON_ITERATIONS):
            yp[self.diff] = (c[0] * y[self.diff] + before) / h
            r = self.numba.residual(t, y, yp, p, u)
            J = self.numba.iteration_matrix(t, y, yp, p, u, c[0] / h)
            try:
                dy = np.linalg.solve(J, -r)
            except np.linalg.LinAlgError:
                return np.zeros_like(y)
            y += dy
            if np.all(np.abs(dy) <= limit):
                return self.y[k] - y
        return np.zeros_like(y)

    def _window_problem(self, N: int, first: bool) -> WindowProblem:
        spec = self.config.mhe
        key = (N, spec.first_iterations if first else spec.iterations)
        if key not in self._problems:
            self._problems[key] = WindowProblem(self.model, self.functions, self.problem.p, self.noisy, self.slots,
                                                N, key[1])
        return self._problems[key]

    def _parameters(self, problem: WindowProblem, begin: int, end: int) -> np.ndarray:
        t = self.t[begin + 1:end + 1]
        h = np.diff(self.t[begin:end + 1])
        u = np.column_stack([self.problem.inputs(float(tk)) for tk in t])
        x = np.abs(self.y[begin + 1:end + 1][:, self.diff]).T
        rtol, atol = self.problem.options.rtol, self.sdiff * self.problem.options.atol
        integ = (self.config.integration * (rtol * x + atol[:, None])) ** 2 / self.sub
        sdq = np.sqrt(self.state_q[:, None] ** 2 * h[None, :] + integ)
        sdu = np.repeat(self.input_sd[:, None], len(t), axis=1) * np.sqrt(self.sub)
        L = information_root(self.Pbar)
        c, d = self._transcription(begin, end)
        return problem.parameters(t, h, self.xbar, L, u, self.Z[:, begin + 1:end + 1], self.W[:, begin + 1:end + 1],
                                  sdq, sdu, c, d.T, np.zeros(len(self.diff)))

    def _transcription(self, begin: int, end: int) -> tuple[np.ndarray, np.ndarray]:
        """The window's BDF coefficients (3 x N) and defects (N x n): BDF2, implicit Euler at its first
        node (x_0 carries the arrival cost alone; a BDF2 step there would need the node before it, and
        holding that node fixed loses the arrival cost's information)."""
        c = self.C[:, begin + 1:end + 1].copy()
        d = self.D[begin + 1:end + 1].copy()
        c[:, 0] = EULER
        d[0] = self.D1[begin + 1]
        return c, d

    def _start(self, problem: WindowProblem, begin: int, end: int) -> np.ndarray:
        """The window's variables from the stored nodes (q = 0)."""
        lay = problem.layout
        nodes = np.vstack([self.y[begin + 1:end + 1].T / self.scale[:, None], np.zeros((lay.nd, lay.N)),
                           (self.du[begin + 1:end + 1] / self._du_scale()).T])
        return np.concatenate([self.y[begin, self.diff] / self.sdiff, nodes.ravel(order="F")])

    def _du_scale(self) -> np.ndarray:
        return self.input_sd * np.sqrt(self.sub)

    def _solve(self, begin: int, end: int, lam, first: bool):
        problem = self._window_problem(end - begin, first)
        pp = self._parameters(problem, begin, end)
        w0 = self._start(problem, begin, end)
        if lam is not None and len(lam) != problem.ng:
            lam = np.concatenate([lam, np.zeros(problem.ng - len(lam))])[:problem.ng]
        for attempt in range(3):
            try:
                w, lam, stats = problem.solve(w0, pp, lam)
            except RuntimeError as exc:           # CasADi's: an evaluation failed (NaN, inf) in IPOPT
                raise FilterFailed(float(self.t[end]), f"IPOPT in the window {self.t[begin]:.3f} to "
                                                       f"{self.t[end]:.3f} s: {str(exc).splitlines()[0]}") from None
            self.stats["windows" if attempt == 0 else "resolves"] += 1
            self.stats["iterations"] += int(stats.get("iter_count", 0))
            if stats.get("return_status") == "Maximum_Iterations_Exceeded":
                self.stats["limited"] += 1
            if not np.all(np.isfinite(w)):
                raise FilterFailed(float(self.t[end]), f"IPOPT: {stats.get('return_status')} in the window "
                                                       f"{self.t[begin]:.3f} to {self.t[end]:.3f} s")
            if not stats.get("success") or not self._reject(problem, w, pp, begin, end):   # judged when converged
                break
            pp = self._parameters(problem, begin, end)
            w0 = w
        r, g = (np.asarray(a).ravel() for a in problem.residuals(w, pp))
        self.stats["max_violation"] = max(self.stats["max_violation"], float(np.max(np.abs(g))) if len(g) else 0.0)
        return w, lam, problem, pp

    def _residual_statistics(self, problem, w, pp, begin, end):
        """Per sample in the window: (node, sensor, slots, whitened residual squared)."""
        lay = problem.layout
        r = np.asarray(problem.residuals(w, pp)[0]).ravel()
        meas = r[lay.nd:].reshape(lay.N, lay.nd + lay.nn + lay.ns)[:, lay.nd + lay.nn:]
        for node, j, slots in self.sample_rows:
            if begin < node <= end:
                yield node, j, slots, float(np.sum(meas[node - begin - 1, slots] ** 2))

    def _reject(self, problem, w, pp, begin, end) -> bool:
        """Weights 0 for the samples beyond the gate; True when any was newly rejected."""
        if self.config.gate >= 1:
            return False
        found = False
        for node, _, slots, value in self._residual_statistics(problem, w, pp, begin, end):
            if value > threshold(self.config.gate, len(slots)) and np.any(self.W[slots, node] > 0):
                self.W[slots, node] = 0.0
                found = True
        return found

    def record(self, k: int, out: np.ndarray, y: np.ndarray) -> None:
        """The reported node's samples: their whitened residual squared at the estimate, accepted or not."""
        for node, j, slots in self.sample_rows:
            if node != k:
                continue
            sensor = self.sensors[j]
            first = int(np.flatnonzero(self.slot_sensor == j)[0])
            use = slots - first
            h = predicted(sensor, out, y)[0][use]
            value = float(np.sum(((self.Z[slots, node] - h) / sensor.noise) ** 2))
            self.records.append(UpdateRecord(float(self.t[node]), sensor.name, value, len(slots),
                                             bool(np.any(self.W[slots, node] > 0))))

    def _store(self, begin: int, end: int, w: np.ndarray, problem: WindowProblem) -> None:
        """The window's nodes (y, y' of the transcription, du) into the estimate's arrays."""
        lay = problem.layout
        nodes = w[lay.nd:].reshape(lay.N, lay.per_node)
        Y = nodes[:, :lay.n] * self.scale
        Q = nodes[:, lay.n:lay.n + lay.nd]
        pp = self._parameters(problem, begin, end)
        sdq = self._sdq_from(pp, problem)
        x0 = w[:lay.nd] * self.sdiff
        X = Y[:, self.diff]
        x_prev = np.vstack([x0, X[:-1]])
        x_prev2 = np.vstack([np.zeros((1, lay.nd)), x0[None, :], X[:-2]])[:lay.N]
        h = np.diff(self.t[begin:end + 1])
        c, d = self._transcription(begin, end)
        d = d[:, self.diff]
        YP = np.zeros_like(Y)
        YP[:, self.diff] = (c[0][:, None] * (X - sdq.T * Q - d) + c[1][:, None] * x_prev
                            + c[2][:, None] * x_prev2) / h[:, None]
        self.y[begin, self.diff] = w[:lay.nd] * self.sdiff
        self.y[begin + 1:end + 1] = Y
        self.yp[begin + 1:end + 1] = YP
        if lay.nn:
            self.du[begin + 1:end + 1] = nodes[:, lay.n + lay.nd:] * self._du_scale()

    def _sdq_from(self, pp: np.ndarray, problem: WindowProblem) -> np.ndarray:
        sizes = [a * b for a, b in problem.parameter_shapes]
        start = int(np.sum(sizes[:7]))
        nd, N = problem.parameter_shapes[7]
        return pp[start:start + nd * N].reshape((nd, N), order="F")

    def _arrival(self, problem, w, pp, begin: int, next_begin: int) -> None:
        """The next window's arrival cost at ``next_begin``: the estimate and covariance of the window that
        ended there (the filtered ones: the measurements up to there), else this window's estimate there
        with the covariance of its arrival cost and measurements up to there."""
        if next_begin in self.filtered:           # the window that ended there: its estimate and covariance
            self.xbar, self.Pbar = self.filtered[next_begin]
        else:                                     # this window's estimate, the covariance of the data up to there
            k = next_begin - begin
            self.xbar = self.y[next_begin, self.diff] / self.sdiff
            self.Pbar = problem.covariance_blocks(w, pp, [k], upto=k)[0]
        for node in [n for n in self.filtered if n < next_begin]:
            del self.filtered[node]

    def _shifted(self, lam, by: int, problem: WindowProblem):
        """The constraints' multipliers moved to the next window's nodes."""
        if lam is None or by <= 0:
            return lam
        return lam[by * problem.layout.n:]

    def summary(self) -> dict:
        """summary.json's ``mhe``: the windows, IPOPT's iterations, the wall time per window."""
        spec, wall = self.config.mhe, np.asarray(self.stats["window_wall"], dtype=float)
        full = wall[np.asarray(self.stats["window_nodes"], dtype=int) == self.window]   # the windows of full size
        return {"window": spec.window, "shift": spec.shift, "iterations_per_shift": spec.iterations,
                "first_iterations": spec.first_iterations, "substeps": spec.substeps,
                "windows": self.stats["windows"], "resolves": self.stats["resolves"],
                "ipopt_iterations": self.stats["iterations"], "limited": self.stats["limited"],
                "max_constraint_violation": self.stats["max_violation"],
                "window_wall_mean": float(wall.mean()) if len(wall) else None,
                "window_wall_max": float(wall.max()) if len(wall) else None,
                "full_window_wall_mean": float(full.mean()) if len(full) else None,
                "full_window_real_time_factor": spec.shift / float(full.mean()) if len(full) else None}

    def inputs_at(self, k: int) -> np.ndarray:
        u = np.array(self.problem.inputs(float(self.t[k])), dtype=float)
        u[self.noisy] += self.du[k]
        return u


def information_root(P: np.ndarray) -> np.ndarray:
    """L with L L^T = P^-1: C^-T of P's Cholesky factor C; when P is not numerically positive definite
    (the stiff, nearly algebraic directions of a KKT inverse can come out at round-off, of either sign),
    from its eigen-decomposition with the eigenvalues held above 1e-15 of the largest."""
    P = 0.5 * (P + P.T)
    try:
        C = np.linalg.cholesky(P)
        return scipy.linalg.solve_triangular(C, np.eye(len(P)), lower=True).T
    except np.linalg.LinAlgError:
        e, V = np.linalg.eigh(P)
        e = np.maximum(e, max(float(e.max()), 1e-300) * 1e-15)
        return V / np.sqrt(e)[None, :]


def moving_horizon(config, sensors, grid, rows, store, progress, start_problem, P0, input_sd, state_q):
    """The MHE's loop (one BLAS thread) filling ``store`` (t, y, y sd, outputs, their sd, P) at every
    grid step; returns (the estimator or None, failure or None)."""
    ts, ys, ysd, outs, osd, Ps = store
    mhe = None
    try:
        problem = start_problem(config)
        mhe = MovingHorizon(config, problem, sensors, grid, rows, P0, input_sd, state_q)
        numba = mhe.numba

        def report(nodes, blocks):
            for k, P in zip(nodes, blocks):
                t, y, yp, u = float(mhe.t[k]), mhe.y[k], mhe.yp[k], mhe.inputs_at(k)
                if k == 0:
                    yp = np.array(problem.yp0)
                try:
                    lin = linearise(numba, mhe.model, t, y, yp, problem.p, u, [])
                except np.linalg.LinAlgError as exc:
                    raise FilterFailed(t, f"linearisation of the estimate: {exc}") from None
                T = lin.tangent * mhe.sdiff
                out = numba.outputs(t, y, yp, problem.p, u)
                J = numba.outputs_along(t, y, yp, T, lin.tangent_rate * mhe.sdiff, problem.p, u, out)
                ts.append(t)
                ys.append(y.copy())
                ysd.append(np.sqrt(np.maximum(((T @ P) * T).sum(axis=1), 0.0)))
                outs.append(out)
                osd.append(np.sqrt(np.maximum(((J @ P) * J).sum(axis=1), 0.0)))
                Ps.append(P * np.outer(mhe.sdiff, mhe.sdiff))
                mhe.record(k, out, y)
                if progress is not None:
                    progress(t)

        report([0], [mhe.Pbar])
        mhe.run(report)
    except FilterFailed as exc:
        return mhe, str(exc)
    return mhe, None
