"""The extended Kalman filter on the generated DAE, in the subspace of its
differential states x (the algebraic states follow them).

* Prediction: the model's own implicit step from sample to sample, a restart
  through the solver layer (``problem.starting_from(t, y, y')`` with the
  measured inputs, ``solver(...).solve``): the nonlinear DAE itself; on numba
  by TR-BDF2 in fixed steps (``solver("trbdf2", step=...)``: one compiled call
  per sample, the iteration matrix kept while its Newton converges; IDA where
  it does not) or by one IDA object re-initialised in place at every sample
  (``solver("numba", persistent=True)``, ``first_step``); on casadi by IDAS at
  the scenario's tolerances.  The covariance P of x goes with the
  state-transition matrix of the linearised DAE, Phi = expm(A h), and the
  input noise through Gamma (:mod:`.linearise`: one LU of the consistency
  system and one matrix exponential per sample, of the mean of the
  Jacobians at the interval's two ends):
  P <- Phi P Phi^T + Gamma Q_u Gamma^T + diag(q^2) h + Q_int, Q_int the
  covariance of the prediction's own local error, measured: every
  :data:`CALIBRATION_EVERY`-th interval is integrated again at tolerances
  :data:`TIGHTER` times tighter (see ``_calibrate``, ``_integration_noise``).
* Update: per sensor, sequentially, with H = dh/dx through the tangent of the
  constraint manifold (dy/dx, dy'/dx) and the output channels' Jacobian (one
  forward difference of the outputs per differential state along that
  tangent); gated (:mod:`.gating`); the Joseph form, multiplied out into
  products of nd x m blocks (m a sensor's channels) and symmetrised.
* Re-projection: the corrected x is made consistent again, its algebraic
  states and x' by a simplified Newton on the consistency system (unknowns:
  the algebraic states and x'; differential states held) with the LU the
  linearisation already holds, starting from the linear correction (dz =
  dz/dx dx, dx' = A dx), to the solver's tolerances.

P is kept in scaled states x / atol (each state's absolute tolerance of the
manifest), so that pressures [Pa] and angles [rad] are numbers of one size.
With ``parameters`` (:class:`~.parameters.ParameterStates`) the state is
augmented by slowly varying parameters (random walks, scaled by their prior
sd): P is then (nd + k) x (nd + k), its last k rows theirs (:mod:`.parameters`).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg
from dualsteer.runtime.solvers import InitialConditionError, solver
from scipy.linalg.lapack import dgetrs as _dgetrs
from scipy.linalg.lapack import dposv as _dposv

from .gating import threshold
from .linearise import Linearisation, averaged, linearise
from .measurements import SensorModel, jacobian, predicted

PROJECTION_ITERATIONS = 8
CALIBRATION_EVERY = 10   # every this many predictions one is repeated at tighter tolerances (the local error)
TIGHTER = 100.0          # [1] the repetition's tolerances: the solver's rtol and atol over this


class FilterFailed(RuntimeError):
    """The prediction's integration failed (time, cause) or a state could not be
    made consistent again."""

    def __init__(self, t: float, cause: str):
        super().__init__(f"t = {t:.4f} s: {cause}")
        self.t, self.cause = t, cause


@dataclass
class UpdateRecord:
    """What one sensor sample did: its NIS, degrees of freedom, accepted or rejected."""

    t: float
    sensor: str
    nis: float
    dof: int
    accepted: bool


class ExtendedKalmanFilter:
    """The filter on ``problem`` (a :class:`~dualsteer.runtime.solvers.Problem`
    whose inputs are the measured ones): ``P0`` [state units^2] (nd x nd),
    ``input_sd`` (per model input, sd over a sample interval [input unit]),
    ``state_q`` (nd, white noise on the differential states [unit/sqrt(s)]),
    ``gate`` (chi-square probability), ``integration`` (the prediction's local
    error before it is measured, over rtol |x| + atol; 0: no integration noise), ``window(t0, t1)``: the measured
    inputs over an interval as short profiles (name -> profile; the same values
    there as the problem's whole tables, whose packing each restart would
    otherwise repeat: 2 ms a step for 10 s of 100 Hz inputs); the prediction on
    numba: ``fixed_step`` [s] > 0: TR-BDF2 in steps of at most that
    (``solver("trbdf2")``, its iteration matrix kept across samples), else IDA
    on one object re-initialised in place with ``first_step`` [s]."""

    def __init__(self, problem, P0: np.ndarray, input_sd: np.ndarray, state_q: np.ndarray, gate: float,
                 integration: float = 1.0, window=None, first_step: float = 0.0, fixed_step: float = 0.0,
                 parameters=None):
        self.parameters = parameters      # ParameterStates (the augmented state), or None
        if parameters is not None:
            try:
                problem = parameters.start(problem)
            except InitialConditionError as exc:
                raise FilterFailed(problem.t0, f"the starting parameters: {exc}") from None
        self.problem = problem
        self.model = problem.model
        self.backend = problem.backend
        self.diff = np.flatnonzero(~self.model.algebraic)
        self.alg = np.flatnonzero(self.model.algebraic)
        self.scale = np.asarray(self.model.atol, dtype=float)[self.diff]
        self.fixed = problem.backend.name == "numba" and bool(fixed_step)
        if problem.backend.name != "numba":
            self.solver = solver(problem.backend.name)
        elif fixed_step:
            self.solver = solver("trbdf2", step=fixed_step, keep_matrix=True)
        else:
            self.solver = solver("numba", persistent=True, first_step=first_step)
        self.t, self.y, self.yp = float(problem.t0), np.array(problem.y0), np.array(problem.yp0)
        self.P = P0 / np.outer(self.scale, self.scale)
        if parameters is not None:
            self.P = scipy.linalg.block_diag(self.P, parameters.prior())
        input_sd = np.asarray(input_sd, dtype=float)
        self.noisy = np.flatnonzero(input_sd > 0)     # the inputs with noise: B's columns
        self.Qu = np.diag(input_sd[self.noisy] ** 2)
        self.q = np.asarray(state_q, dtype=float) / self.scale
        self.gate = gate
        self.integration = float(integration)
        # the covariance of the prediction's local error over rtol |x| + atol (nd x nd): the running mean of
        # r r^T of the repeated predictions (_calibrate), the configured factor's integration^2 I weighing as one
        self.local_error2 = np.eye(len(self.diff)) * self.integration ** 2
        self.calibrations = 0
        self.predictions = 0
        self._fine = solver("numba", persistent=True, first_step=first_step) if problem.backend.name == "numba" \
            else solver(problem.backend.name)
        self.window = window        # (t0, t1) -> the measured inputs over the interval (name -> profile), or None
        self.atol = np.asarray(self.model.atol, dtype=float)[self.diff] * problem.options.atol
        self.records: list[UpdateRecord] = []
        self.plin = None
        self._relinearise()

    # -- the point and its linearisation --------------------------------------------------------

    def _relinearise(self) -> None:
        u = self.problem.inputs(self.t)
        self.u = u
        try:
            self.lin: Linearisation = linearise(self.backend, self.model, self.t, self.y, self.yp, self.problem.p, u,
                                                self.noisy)
        except np.linalg.LinAlgError as exc:
            raise FilterFailed(self.t, f"linearisation: {exc}") from None
        self.out = self.backend.outputs(self.t, self.y, self.yp, self.problem.p, u)
        self._jo = None
        if self.parameters is not None:
            self.plin = self.parameters.linearise(self.backend, self.model, self.t, self.y, self.yp,
                                                  self.problem.p, u, self.lin.lu)

    @property
    def output_jacobian(self) -> np.ndarray:
        """d outputs / d x_scaled (n_out x nd), forward differences of one atol along the tangent."""
        if self._jo is None:
            self._jo = self.backend.outputs_along(self.t, self.y, self.yp, self.lin.tangent * self.scale,
                                                  self.lin.tangent_rate * self.scale, self.problem.p, self.u,
                                                  self.out)
            if self.parameters is not None:
                self._jo = np.hstack([self._jo, self.parameters.output_columns(
                    self.backend, self.t, self.y, self.yp, self.problem.p, self.u, self.out, self.plin)])
        return self._jo

    @property
    def state_tangent(self) -> np.ndarray:
        """d y / d x_scaled (n x nd), and d y / d theta_scaled with parameters."""
        T = self.lin.tangent * self.scale
        return T if self.parameters is None else np.hstack([T, self.plin.tangent])

    def covariance(self) -> np.ndarray:
        """P of the differential states [state units^2]."""
        nd = len(self.diff)
        return self.P[:nd, :nd] * np.outer(self.scale, self.scale)

    def state_sd(self) -> np.ndarray:
        """The standard deviation of every state (n)."""
        T = self.state_tangent
        return np.sqrt(np.maximum(((T @ self.P) * T).sum(axis=1), 0.0))

    def output_sd(self) -> np.ndarray:
        J = self.output_jacobian
        return np.sqrt(np.maximum(((J @ self.P) * J).sum(axis=1), 0.0))

    # -- prediction -------------------------------------------------------------------------------

    def predict(self, t1: float) -> None:
        """From the current sample to ``t1`` [s]."""
        h = float(t1) - self.t
        start, pstart = self.lin, self.plin
        inputs = self.window(self.t, float(t1)) if self.window is not None else None
        segment = self.problem.starting_from(self.t, self.y, self.yp, inputs=inputs,
                                             times=np.array([self.t, float(t1)]))
        if self.fixed:
            self.solver.supply_matrix(segment, start.dF_dy, start.dF_dyp)   # the linearisation's, at the prior point
        sol = self.solver.solve(segment)
        if sol.failure is not None:
            raise FilterFailed(sol.failure.time, f"prediction: {sol.failure.cause}")
        if self.integration and self.predictions % CALIBRATION_EVERY == 0:
            self._calibrate(segment, sol.y[-1])
        self.predictions += 1
        self.t, self.y, self.yp = float(t1), np.array(sol.y[-1]), np.array(sol.yp[-1])
        self._relinearise()
        lin = averaged(start, self.lin)
        if self.parameters is None:
            Phi, Gamma = lin.transition(h, self.scale)
        else:
            Phi, Gamma = self.parameters.transition(lin, pstart, self.plin, h, self.scale)
        P = Phi @ self.P @ Phi.T + Gamma @ self.Qu @ Gamma.T
        noise = np.diag(self.q ** 2 * h) + self._integration_noise()
        if self.parameters is not None:          # the parameters' random walks: a block of their own
            k = len(self.P) - len(noise)
            noise = np.block([[noise, np.zeros((len(noise), k))],
                              [np.zeros((k, len(noise))), np.diag(self.parameters.noise(h))]])
        P += noise
        self.P = 0.5 * (P + P.T)

    def _calibrate(self, segment, y1: np.ndarray) -> None:
        """The prediction ``y1`` of ``segment`` against the same interval integrated at
        the tolerances over :data:`TIGHTER` (its error negligible beside the
        prediction's): the local error r of every differential state over rtol |x| +
        atol, its outer product r r^T into the running mean ``local_error2``.  A
        failed repetition is no sample."""
        options = segment.options
        fine = self._fine.solve(replace(segment, options=replace(options, rtol=options.rtol / TIGHTER,
                                                                 atol=options.atol / TIGHTER)))
        if fine.failure is not None:
            return
        x = fine.y[-1][self.diff]
        r = (y1[self.diff] - x) / (options.rtol * np.abs(x) + self.atol)
        self.calibrations += 1
        self.local_error2 += (np.outer(r, r) - self.local_error2) / (self.calibrations + 1)

    def _integration_noise(self) -> np.ndarray:
        """The prediction's local error as noise per prediction (scaled, nd x nd):
        D C D with C its measured covariance over rtol |x| + atol (``_calibrate``) and
        D = diag(rtol |x| + atol) at the current point.  Measured rather than a
        fraction of the tolerance because the local error differs by two orders of
        magnitude between states (headland_turn: the pressures about 1 to 2 x (rtol
        |x| + atol) per 10 ms, the positions and tyre deflections 0.01 to 0.1 x) and
        is correlated between them (a lightly damped body mode after the steering's
        end stops: with the diagonal alone its error grew to 10 sd); a single
        factor is too large in most directions and too small in the stiff ones."""
        if not self.integration:
            return 0.0
        x = self.y[self.diff]
        w = self.problem.options.rtol * np.abs(x) + self.atol
        d = w / self.scale
        return self.local_error2 * np.outer(d, d)

    # -- update -----------------------------------------------------------------------------------

    def update(self, samples: list[tuple[SensorModel, np.ndarray]]) -> int:
        """The sensors' samples at the current time (each: the sensor and its values,
        NaN where not sampled), sequentially; returns how many were rejected."""
        dx = np.zeros(len(self.P))
        rejected = 0
        T = None
        jo = None
        P = self.P
        for sensor, z in samples:
            use = np.isfinite(z)
            m = int(use.sum())
            if not m:
                continue
            if jo is None:
                jo, T = self.output_jacobian, self.state_tangent
            h0 = predicted(sensor, self.out, self.y)[0]
            H = jacobian(sensor, self.out, self.y, jo, T, h0)
            R = sensor.R
            if m < len(use):
                H, R, nu = H[use], R[np.ix_(use, use)], (z - h0)[use]
            else:
                nu = z - h0
            nu = nu - H @ dx
            HP = H @ P
            S = HP @ H.T + R
            solved = _solve_positive(S, np.column_stack([nu, HP]))      # S^-1 [nu | H P]
            value = float(nu @ solved[:, 0])
            accepted = value <= threshold(self.gate, m)
            self.records.append(UpdateRecord(self.t, sensor.name, value, m, bool(accepted)))
            if not accepted:
                rejected += 1
                continue
            K = solved[:, 1:].T                                         # P H^T S^-1
            dx = dx + K @ nu
            # the Joseph form (I - K H) P (I - K H)^T + K R K^T, multiplied out (the same for any K):
            # P - K (H P) - (K (H P))^T + K S K^T, products of nd x m blocks instead of two nd x nd x nd
            KHP = K @ HP
            P = P - KHP - KHP.T + K @ S @ K.T
            P = 0.5 * (P + P.T)
        self.P = P
        if np.any(dx):
            nd = len(self.diff)
            self._project(dx[:nd] * self.scale, dx[nd:])
        return rejected

    def _project(self, dx: np.ndarray, dtheta=None) -> None:
        """x += dx (and the scaled parameters by ``dtheta``), the algebraic states and x'
        made consistent again (module docstring), for the new parameters."""
        lin = self.lin
        y, yp = self.y + lin.tangent @ dx, self.yp + lin.tangent_rate @ dx
        moved = self.parameters is not None and dtheta is not None and np.any(dtheta)
        if moved:
            y += self.plin.tangent @ dtheta
            yp += self.plin.tangent_rate @ dtheta
            self.problem = self.parameters.move(self.problem, dtheta)
        atol = np.asarray(self.model.atol, dtype=float)
        rtol = self.problem.options.rtol
        floor = 1e-3 * np.concatenate([atol[self.alg], atol[self.diff]])
        na = len(self.alg)
        for _ in range(PROJECTION_ITERATIONS):
            r = self.backend.residual(self.t, y, yp, self.problem.p, self.u)
            dw = -_dgetrs(*lin.lu, r)[0]
            y[self.alg] += dw[:na]
            yp[self.diff] += dw[na:]
            w = np.concatenate([y[self.alg], yp[self.diff]])
            if np.all(np.abs(dw) <= floor + 1e-3 * rtol * np.abs(w)):
                break
        else:
            if moved:         # the LU is the old parameters': the solver layer's consistency (a full Newton)
                y, yp = self._consistent(y)
            else:
                raise FilterFailed(self.t, "the corrected state could not be made consistent again "
                                           f"(residual {np.max(np.abs(r)):.3g} after {PROJECTION_ITERATIONS} "
                                           "simplified Newton steps)")
        self.y, self.yp = y, yp
        self.out = self.backend.outputs(self.t, y, yp, self.problem.p, self.u)
        # the tangent and Jacobians stay those of the prior point (a second-order difference)

    def _consistent(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """y's algebraic states and y' made consistent by the solver layer (differential states held)."""
        try:
            state = self.problem.starting_from(self.t, y)
        except InitialConditionError as exc:
            raise FilterFailed(self.t, f"the corrected state with the new parameters: {exc}") from None
        return np.array(state.y0), np.array(state.yp0)


def _solve_positive(S: np.ndarray, B: np.ndarray) -> np.ndarray:
    """S^-1 B for a symmetric positive definite S (LAPACK's Cholesky solve, dposv,
    called directly: a tenth of numpy's overhead for the 1 to 4 channels of a sensor)."""
    _, x, info = _dposv(S, B)
    return x if info == 0 else np.linalg.solve(S, B)
