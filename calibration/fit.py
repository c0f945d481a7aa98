"""Levenberg-Marquardt (Gauss-Newton with damping) on IDAS sensitivities.

Decision variables are scaled: log(value) for a positive quantity (so steps
and intervals are relative), value / |start| otherwise.  Residuals are
(simulated - measured) / noise for every sample of every fitted channel in the
windows of every test, plus (value - prior) / prior_sd for parameters with a
prior, plus optional constant sensor offsets (linear nuisance parameters).
A parameter that the data cannot identify (its expected 95 % half-width at
the start exceeds ``max_relative``) is fixed at its start value, or kept and
regularised by its prior when it has one, and reported as unidentifiable.

Long tests are fitted by multiple shooting (:mod:`.shooting`, the rule in
:func:`~.shooting.use_multiple_shooting`).  After the fit: identifiability
judged again at the estimate (what the data see there is freed and fitted
again), the integration error checked at tolerances ten times tighter, the
lack of fit per channel (:mod:`.residuals`), the covariance with the fixed
parameters' uncertainty (consider covariance), and one judgement
(:func:`_judge`): a cost the noise cannot explain or an estimate on a bound is
refused unless kept.
"""
from __future__ import annotations

import dataclasses
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from dualsteer.runtime.errors import InputError, shown
from dualsteer.runtime.interrupt import raise_if_pending

from .antenna import at_point
from .config import Calibration, load_calibration
from .identifiability import Z95, Identifiability
from .loss import robust, threshold_of, winsorised
from .parameters import Direction, with_values
from .residuals import channel_fits, row_scale
from .samples import fitted_samples
from .sensitivities import SimulationFailed, simulate_sensitivities
from .shooting import STATE_SCALE, multiple_shooting, use_multiple_shooting
from .static import static_rows
from .streams import label, rate, stream_of

# [0.5 chi^2 units] a predicted decrease this small is a third of a standard deviation
# of the estimates (0.5 k^2 with k = 0.32): below it, a failed line search is the end
NOISE_FLOOR_GAIN = 0.05
# a converged fit fails when noise of the stated levels would give its cost or more with
# a probability below this (chi-square test of 2 x cost, :func:`lack_of_fit`)
LACK_OF_FIT_LEVEL = 1e-6
# fits with identifiability re-judged at the estimate (a parameter freed again means one more)
MAX_ROUNDS = 3
# re-evaluated at tolerances ten times tighter, no estimate may move by more than this many
# standard deviations; else the fit tightens itself (at most TIGHTENINGS times) and says so
INTEGRATION_MOVE = 0.1
TIGHTENINGS = 2


class FitNotConverged(RuntimeError):
    """The fit stopped without converging (the message says why)."""


class NotTrusted(FitNotConverged):
    """The fit converged, but not to a result to report with intervals (an estimate on a bound:
    :func:`_judge`); ``fit`` is the fit, for a look at it."""

    def __init__(self, message: str, fit: Fit):
        super().__init__(message)
        self.fit = fit


class LackOfFit(NotTrusted):
    """The fit converged, but to a cost that the stated noise cannot explain
    (:func:`lack_of_fit`); ``fit`` is the fit, for a look at it."""


def lack_of_fit(cost: float, samples: int, parameters: int, level: float = LACK_OF_FIT_LEVEL) -> str | None:
    """Why a converged fit does not explain the data, or None.  With residuals
    normalised by the stated noise, 2 x ``cost`` of a model that explains the
    data is chi-square distributed with ``samples`` - ``parameters`` degrees of
    freedom (``samples``: data and prior rows; ``parameters``: fitted parameters
    and sensor offsets); a cost whose probability under that distribution is
    below ``level`` is far above what the noise predicts (a wrong mapping or
    unit, a wrong noise level, a model that cannot follow the data)."""
    from scipy.stats import chi2

    dof = samples - parameters
    if dof < 1 or not np.isfinite(cost):
        return None if dof < 1 else "the final cost is not finite"
    probability = float(chi2.sf(2.0 * cost, dof))
    if probability >= level:
        return None
    return (f"the final cost {cost:.4g} is far above the {dof / 2:.4g} that noise of the channels' stated "
            f"levels explains (chi-square test with {dof} degrees of freedom: probability {probability:.2g}, "
            f"below {level:g}); check the mapping and units of the measured data and the noise levels, or "
            f"set [fit] accept_lack_of_fit = true to keep such a fit")


@dataclass
class Evaluation:
    r: np.ndarray                 # noise-normalised residuals (data rows only)
    J: np.ndarray                 # d r / d phi (free parameters), rows as r
    runs: list                    # per test: Sensitivity
    rows: list                    # per test: list of (channel, times, measured, row slice)
    rates: list = field(default_factory=list)    # per test: channel -> simulated rate at its samples (streams)
    complete: bool = False        # J holds the sensitivities to every direction (not only the active ones)


@dataclass
class Fit:
    """A finished calibration: estimates, intervals, correlations, the runs."""

    calibration: Calibration
    directions: list[Direction]
    estimate: np.ndarray                     # [SI] per direction (unidentified: start value)
    identifiable: np.ndarray                 # bool per direction
    covariance_scaled: np.ndarray            # of phi, identified directions only
    scale_kind: list[str]                    # "log" or "linear" per direction
    offsets: dict                            # (test, channel) -> (estimate, sd)
    iterations: list[dict]
    evaluation: Evaluation
    cost: float
    samples: int
    wall_time: float
    analysis: Identifiability | None = None
    notes: list[str] = field(default_factory=list)         # what the data cannot tell apart
    run_notes: list[str] = field(default_factory=list)     # how the fit ran (solver, noise floor, weights)
    problems: list[str] = field(default_factory=list)      # why the result is not to be trusted (kept: [fit] keep)
    covariance_considered_scaled: np.ndarray | None = None # with the fixed parameters' uncertainty (consider)
    channel_fits: list = field(default_factory=list)       # .residuals.ChannelFit per channel and test

    @property
    def keys(self) -> list[str]:
        return [d.name for d in self.directions]

    def _scaled(self, plain: bool = False) -> np.ndarray:
        if plain or self.covariance_considered_scaled is None:
            return self.covariance_scaled
        return self.covariance_considered_scaled

    def _sd_scaled(self, plain: bool = False) -> np.ndarray:
        sd = np.full(len(self.directions), np.nan)
        idx = np.flatnonzero(self.identifiable)
        sd[idx] = np.sqrt(np.abs(np.diag(self._scaled(plain))))
        return sd

    def intervals(self, plain: bool = False) -> list[tuple[float, float] | None]:
        """95 % intervals [SI] (None for an unidentifiable parameter): with the uncertainty of the
        parameters kept fixed (consider covariance), or ``plain`` (as if those were exact)."""
        out = []
        for d, v, sd, kind, ok in zip(self.directions, self.estimate, self._sd_scaled(plain), self.scale_kind,
                                      self.identifiable):
            if not ok:
                out.append(None)
            elif kind == "log":
                out.append((v * np.exp(-Z95 * sd), v * np.exp(Z95 * sd)))
            else:
                s = max(abs(d.value), 1e-3)
                out.append((v - Z95 * sd * s, v + Z95 * sd * s))
        return out

    def covariance(self, plain: bool = False) -> tuple[list[str], np.ndarray]:
        """Covariance [SI] of the identified parameters (linearised at the estimate; with the fixed
        parameters' uncertainty unless ``plain``)."""
        idx = np.flatnonzero(self.identifiable)
        g = []
        for i in idx:
            d, v = self.directions[i], self.estimate[i]
            g.append(v if self.scale_kind[i] == "log" else max(abs(d.value), 1e-3))
        g = np.array(g)
        return [self.keys[i] for i in idx], self._scaled(plain) * np.outer(g, g)

    def correlation(self) -> tuple[list[str], np.ndarray]:
        keys, C = self.covariance()
        sd = np.sqrt(np.abs(np.diag(C)))
        return keys, C / np.outer(sd, sd)

    def parameters(self) -> dict:
        """Fitted key -> value [SI] (every key of a tie; identified parameters only)."""
        out = {}
        for d, v, ok in zip(self.directions, self.estimate, self.identifiable):
            if ok:
                for k in d.keys:
                    out[k] = float(v)
        return out

    def parameter_set(self):
        """The parameter set with the identified estimates."""
        idx = np.flatnonzero(self.identifiable)
        return with_values(self.calibration.params, [self.directions[i] for i in idx], self.estimate[idx])

    def table(self) -> list[dict]:
        rows = []
        for d, v, iv, ip, ok in zip(self.directions, self.estimate, self.intervals(), self.intervals(plain=True),
                                    self.identifiable):
            rows.append({"key": d.label, "start": d.value, "estimate": float(v) if ok else None,
                         "low": iv[0] if iv else None, "high": iv[1] if iv else None, "unit": d.unit,
                         "plain_low": ip[0] if ip else None, "plain_high": ip[1] if ip else None,
                         "identifiable": bool(ok)})
        return rows

    def plot(self, test: int = 0):
        """Measured and simulated channels of one test (and residuals)."""
        from .report import fit_figure
        return fit_figure(self, test)

    def write(self, out_dir, force: bool = False, extra: dict | None = None):
        """fitted.toml, report.md, fit.json and the figures (see :func:`report.write_fit`)."""
        from .report import write_fit
        return write_fit(self, out_dir, force, extra)


def _scales(dirs):
    kinds = ["log" if d.positive else "linear" for d in dirs]
    s = np.array([max(abs(d.value), 1e-3) for d in dirs])
    return kinds, s


def _to_values(phi, kinds, s):
    return np.array([np.exp(f) if k == "log" else f * si for f, k, si in zip(phi, kinds, s)])


def _to_phi(values, kinds, s):
    return np.array([np.log(v) if k == "log" else v / si for v, k, si in zip(values, kinds, s)])


def _dvalue_dphi(values, kinds, s):
    return np.array([v if k == "log" else si for v, k, si in zip(values, kinds, s)])


def evaluate(cal: Calibration, dirs: list[Direction], values: np.ndarray, active=None,
             per_step: bool = True) -> Evaluation:
    """Residuals and their Jacobian at ``values`` (one IDAS run with sensitivities per
    test, to the ``active`` directions only; the other columns are 0; ``per_step``:
    see :func:`~dualsteer.calibration.sensitivities.simulate_sensitivities`)."""
    params = with_values(cal.params, dirs, values)
    active = np.ones(len(dirs), dtype=bool) if active is None else np.asarray(active, dtype=bool)
    sub = [d for d, a in zip(dirs, active) if a]
    kinds, s = _scales(dirs)
    dv = _dvalue_dphi(values, kinds, s)
    rs, Js, runs, rows, rates = [], [], [], [], []
    logged = stream_of(cal)
    offset = 0
    for test in cal.tests:
        sampled = fitted_samples(cal, test)
        times = np.unique(np.concatenate([[0.0]] + [v[0] for v in sampled.values()]))
        sens = simulate_sensitivities(test.scenario, params, sub, times, per_step=per_step)
        test_rows, test_rates = [], {}
        for name, (t, y, ch) in sampled.items():
            j = np.searchsorted(sens.t, t)
            if ch.point is None:
                full, block = sens.result.channel(name), sens.channel(name)
            else:                       # logged at a point of the body (an antenna): calibration/antenna.py
                full, block = at_point(ch, sens.result.channel, sens.channel, params, sub)
            sim = full[j]
            if name in logged:
                test_rates[name] = rate(sens.t, full)[j]
            rs.append((sim - y) / ch.noise)
            Jt = np.zeros((len(j), len(dirs)))
            Jt[:, active] = block[j] * dv[active] / ch.noise
            Js.append(Jt)
            test_rows.append((name, t, y, slice(offset, offset + len(t)), sim))
            offset += len(t)
        runs.append(sens)
        rows.append(test_rows)
        rates.append(test_rates)
    for test in cal.static:             # wheel-scale weighings: finite differences (calibration/static.py)
        r_s, J_s = static_rows(cal.params, dirs, values, test, active)
        rs.append(r_s)
        Js.append(J_s * dv)
    return Evaluation(np.concatenate(rs), np.vstack(Js), runs, rows, rates, bool(active.all()))


def _offset_columns(cal: Calibration, ev: Evaluation):
    """Columns of the linear nuisance parameters and their labels (test, name, unit of the column's
    coefficient): the sensor offsets (in units of the channel noise) and the streams' time offsets
    ([s]: column -rate / noise over the stream's samples, :mod:`.streams`)."""
    cols, labels = [], []
    m = len(ev.r)
    logged = stream_of(cal)
    for ti, test_rows in enumerate(ev.rows):
        times = {}
        for name, _t, _y, sl, _sim in test_rows:
            ch = next(c for c in cal.channels if c.name == name)
            if ch.offset:
                c = np.zeros(m)
                c[sl] = 1.0
                cols.append(c)
                labels.append((cal.tests[ti].name, name, ch.noise))
            if name in logged:
                c = times.setdefault(logged[name], np.zeros(m))
                c[sl] = -ev.rates[ti][name] / ch.noise
        for stream, c in times.items():
            cols.append(c)
            labels.append((cal.tests[ti].name, label(stream), 1.0))
    return (np.column_stack(cols) if cols else np.zeros((m, 0))), labels


def _without_nuisance(cal: Calibration, ev: Evaluation) -> np.ndarray:
    """The data residuals with the least-squares sensor and time offsets taken out."""
    B, _ = _offset_columns(cal, ev)
    if not B.shape[1]:
        return ev.r
    Q, _ = np.linalg.qr(B)
    return ev.r - Q @ (Q.T @ ev.r)


def _system(cal, dirs, phi, phi0, free_mask, ev, kinds, s, row_scale=None):
    """Stacked residuals and Jacobian (data, offsets eliminated by least squares, the loss's
    transformation (:func:`.loss.robust`), priors);
    ``row_scale``: a factor per data row (re-estimated noise levels: :func:`.residuals.row_scale`)."""
    r, J = ev.r, ev.J[:, free_mask]
    if row_scale is not None:
        r, J = r * row_scale, J * row_scale[:, None]
    B, labels = _offset_columns(cal, ev)
    if B.shape[1]:
        # project the offsets out (variable projection): residuals orthogonal to the offset columns
        Q, _ = np.linalg.qr(B)
        r = r - Q @ (Q.T @ r)
        J = J - Q @ (Q.T @ J)
    r, J = robust(r, J, threshold_of(cal))          # Huber's loss, when asked for (calibration/loss.py)
    pr, pJ = [], []
    values = _to_values(phi, kinds, s)
    for k, (f, _d) in enumerate(zip(cal.free, dirs)):
        if f.prior is None or not free_mask[k]:
            continue
        row = np.zeros(int(free_mask.sum()))
        row[int(free_mask[:k].sum())] = _dvalue_dphi(values, kinds, s)[k] / f.prior_sd
        pr.append((values[k] - f.prior) / f.prior_sd)
        pJ.append(row)
    if pr:
        r = np.concatenate([r, pr])
        J = np.vstack([J, pJ])
    return r, J, labels


def _values_at(phi_all, act, kinds, s):
    """phi_free -> (the parameter values with the free directions ``act`` of ``phi_all`` set
    to phi_free, d value / d phi of each)."""
    def at(phi_free):
        full = phi_all.copy()
        full[act] = phi_free
        values = _to_values(full, kinds, s)
        return values, _dvalue_dphi(values, kinds, s)
    return at


def _prior_rows(cal, free_mask, kinds, s, phi_all):
    """The prior rows over the free directions: phi_free -> [(residual, d residual / d phi_free)]."""
    act = np.flatnonzero(free_mask)
    values_at = _values_at(phi_all, act, kinds, s)

    def rows(phi_free):
        values, dv = values_at(phi_free)
        out = []
        for j, k in enumerate(act):
            f = cal.free[k]
            if f.prior is None:
                continue
            row = np.zeros(len(act))
            row[j] = dv[k] / f.prior_sd
            out.append(((values[k] - f.prior) / f.prior_sd, row))
        return out
    return rows


def _static_test_rows(cal, dirs, free_mask, kinds, s, phi_all):
    """The static tests' rows over the free directions, for multiple shooting beside the priors:
    phi_free -> [(residual, d residual / d phi_free)] (the loss's transformation applied, as single
    shooting's :func:`_system` does).  They depend on the parameters only, not on any segment's
    state (calibration/static.py: finite differences of the settled wheel loads)."""
    act = np.flatnonzero(free_mask)
    threshold = threshold_of(cal)
    values_at = _values_at(phi_all, act, kinds, s)

    def rows(phi_free):
        values, dv = values_at(phi_free)
        out = []
        for test in cal.static:
            r, J = static_rows(cal.params, dirs, values, test, free_mask)
            r, J = robust(r, (J * dv)[:, act], threshold)
            out += list(zip(r.tolist(), J))
        return out
    return rows


def _multiple_shooting(cal, dirs, values, free_mask, kinds, s, lo, hi, bar, handover=True):
    def progress(h):
        if bar is not None:
            bar.update(1)
            bar.set_postfix(cost=f"{h['cost']:.5g}", defect=f"{h['defect']:.2e}")
    phi = _to_phi(values, kinds, s)
    priors = _prior_rows(cal, free_mask, kinds, s, phi)
    statics = _static_test_rows(cal, dirs, free_mask, kinds, s, phi)
    shot = multiple_shooting(cal, dirs, values, free_mask, kinds, s, lo, hi,
                             lambda phi_free: priors(phi_free) + statics(phi_free), progress, handover)
    if not shot.converged:
        h = shot.history[-1] if shot.history else {"cost": np.nan, "defect": np.nan}
        raise FitNotConverged(f"calibration did not converge (multiple shooting, {shot.segments} segments): "
                              f"{shot.why} (cost {h['cost']:.6g}, largest continuity defect {h['defect']:.3g} "
                              f"in units of {STATE_SCALE:g} x the state's absolute tolerance)")
    return shot


def _estimate(cal, dirs, values, ev, free_mask, kinds, s, lo, hi, bar, history, run_notes, handover=True):
    """The fit of the ``free_mask`` directions from ``values`` (single or multiple shooting by
    :func:`~.shooting.use_multiple_shooting`); ``ev``: the evaluation at ``values``.  Appends to
    ``history`` and ``run_notes``; returns (phi, evaluation, cost) or raises FitNotConverged.
    Multiple shooting hands over to single shooting within :data:`~.shooting.HANDOVER_SD`
    (``handover``); where single shooting then does not converge, multiple shooting is resumed
    from there to its own convergence."""
    shot = None
    phi = _to_phi(values, kinds, s)
    if use_multiple_shooting(cal):
        shot = _multiple_shooting(cal, dirs, values, free_mask, kinds, s, lo, hi, bar, handover)
        start = len(history)
        history.extend({**h, "iteration": start + h["iteration"]} for h in shot.history)
        run_notes.extend(shot.notes)
        phi = _to_phi(shot.values, kinds, s)
        try:          # single shooting from there: the whole runs, their residuals and covariance, with the
            # sensitivities to every direction (identifiability re-judged at the estimate needs them: one run less)
            ev = evaluate(cal, dirs, shot.values)
        except SimulationFailed as exc:
            raise FitNotConverged(f"the single-shooting run at the multiple-shooting estimate failed: {exc}") \
                from None
        run_notes.append(f"multiple shooting converged in {len(shot.history) - 1} iterations "
                         f"({shot.wall:.1f} s); residuals and covariance from the whole runs at its estimate")
    r, J, _ = _system(cal, dirs, phi, phi, free_mask, ev, kinds, s)
    cost = 0.5 * float(r @ r)
    lam = 1e-3
    history.append({"iteration": len(history), "cost": cost, "step": 0.0, "lambda": lam, "accepted": True,
                    "shooting": "single"})
    first = len(history)
    # a converged multiple-shooting estimate is the estimate (its step criterion is in standard deviations);
    # one handed over (within HANDOVER_SD, the path closed) is finished here: a single-shooting iteration
    # costs a run of each test with sensitivities to the parameters only, a multiple-shooting one the
    # segments' sensitivities to their start states too (on the figure8 + headland_turn case about 1.5 s
    # against 15 s)
    converged, gain = shot is not None and not shot.handover, np.inf
    # the sensitivities linearised once per step: as accurate as the integration, but near
    # the optimum, where the gradient J^T r is small against J and r, their differences
    # from the exact derivatives of the discrete run can turn Gauss-Newton's step the
    # wrong way; the first line search that fails goes on with the exact ones
    per_step = True
    for it in range(first, first + (0 if converged else cal.max_iterations)):
        g = J.T @ r
        # a parameter on its bound with the gradient pushing it out stays there (active set)
        f_lo, f_hi = lo[free_mask], hi[free_mask]
        blocked = ((phi[free_mask] - f_lo < BOUND_TOLERANCE) & (g > 0)) | \
            ((f_hi - phi[free_mask] < BOUND_TOLERANCE) & (g < 0))
        J = np.where(blocked[None, :], 0.0, J)
        g = np.where(blocked, 0.0, g)
        H = J.T @ J + np.diag(blocked.astype(float))
        D = np.diag(np.maximum(np.diag(H), 1e-12 * max(np.max(np.diag(H)), 1e-300)))
        # Gauss-Newton's predicted decrease: below 1e-3 (0.5 chi^2 units: a thousandth of the
        # change that moves an estimate by one standard deviation) nothing left to gain
        gn = np.linalg.lstsq(J, -r, rcond=None)[0]
        gain = 0.5 * float(-(g @ gn))
        if gain < 1e-3:
            converged = True
            history.append({"iteration": it, "cost": cost, "step": 0.0, "lambda": lam, "accepted": True,
                            "shooting": "single"})
            break
        accepted = False
        # a predicted decrease below the noise floor is within the integration's noise: four damped
        # trials, not twelve (each a run of every test with sensitivities), before the noise-floor stop
        for _ in range(12 if gain >= NOISE_FLOOR_GAIN else 4):
            try:
                delta = -np.linalg.solve(H + lam * D, g)
            except np.linalg.LinAlgError:
                lam *= 10
                continue
            trial = phi.copy()
            trial[free_mask] = np.clip(phi[free_mask] + delta, lo[free_mask], hi[free_mask])
            step = float(np.max(np.abs(trial - phi)))
            try:
                ev_t = evaluate(cal, dirs, _to_values(trial, kinds, s), free_mask, per_step)
                r_t, J_t, _ = _system(cal, dirs, trial, phi, free_mask, ev_t, kinds, s)
                cost_t = 0.5 * float(r_t @ r_t)
            except SimulationFailed:
                raise_if_pending()          # a signal is no rejected step
                cost_t = np.inf
            if cost_t < cost:
                accepted = True
                drop = cost - cost_t
                phi, ev, r, J, cost = trial, ev_t, r_t, J_t, cost_t
                lam = max(lam / 3, 1e-9)
                break
            lam *= 4
        history.append({"iteration": it, "cost": cost, "step": step if accepted else 0.0, "lambda": lam,
                        "accepted": accepted, "shooting": "single"})
        if bar is not None:
            bar.update(1)
            bar.set_postfix(cost=f"{cost:.5g}", step=f"{step:.2e}")
        if not accepted and per_step:
            per_step = False
            try:
                ev = evaluate(cal, dirs, _to_values(phi, kinds, s), free_mask, per_step)
            except SimulationFailed:
                raise_if_pending()
                break
            r, J, _ = _system(cal, dirs, phi, phi, free_mask, ev, kinds, s)
            cost = 0.5 * float(r @ r)
            run_notes.append(f"from iteration {it + 1} on, sensitivities linearised at every Newton "
                             "iterate (a line search with the ones linearised per step failed)")
            continue
        if not accepted:
            # the cost of a simulated run is only as smooth as its integration: when no step
            # lowers it and Gauss-Newton promises less than NOISE_FLOOR_GAIN, the estimates
            # are within a third of a standard deviation of the optimum
            if gain < NOISE_FLOOR_GAIN:
                converged = True
                run_notes.append(f"stopped at the simulation's noise floor: no step lowered the cost "
                                 f"and Gauss-Newton predicted {gain:.3g} more (0.5 chi^2 units)")
            break
        if step < cal.tolerance or drop < 1e-9 * max(cost, 1.0):
            converged = True
            break
    if not converged and shot is not None and shot.handover:
        run_notes.append("single shooting did not converge after the handover; multiple shooting resumed from "
                         "its last estimate to its own convergence")
        return _estimate(cal, dirs, _to_values(phi, kinds, s), ev, free_mask, kinds, s, lo, hi, bar, history,
                         run_notes, handover=False)
    if not converged:
        why = "no step lowered the cost" if not history[-1]["accepted"] else \
            f"{cal.max_iterations} iterations without convergence"
        raise FitNotConverged(f"calibration did not converge: {why} (cost {cost:.6g}, last step "
                              f"{history[-1]['step']:.3g} in scaled units, predicted gain {gain:.3g})")
    return phi, ev, cost


def calibrate(config, progress: bool = True) -> Fit:
    """Fit the free parameters of ``config`` (a calibration file or a
    :class:`~dualsteer.calibration.config.Calibration`) to its tests.  Raises
    :class:`FitNotConverged` when the fit does not converge, :class:`LackOfFit` (a
    FitNotConverged) when it converges to a cost that the noise cannot explain
    (:func:`lack_of_fit`), unless the calibration accepts that (``accept_lack_of_fit``)."""
    if not isinstance(config, (Calibration, str, Path, dict)):
        raise InputError(f"calibrate: a calibration file, a table of its keys or a Calibration, got "
                         f"{shown(config)}")
    cal = config if isinstance(config, Calibration) else load_calibration(config)
    dirs = cal.directions
    kinds, s = _scales(dirs)
    lo = _to_phi(np.array([f.low for f in cal.free]), kinds, s)
    hi = _to_phi(np.array([f.high for f in cal.free]), kinds, s)
    values = np.array([d.value for d in dirs])
    phi = _to_phi(values, kinds, s)
    tic = time.perf_counter()
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=cal.max_iterations, desc="calibrate", unit="it", file=sys.stderr, leave=False)
    try:
        ev = evaluate(cal, dirs, values)
    except SimulationFailed as exc:
        raise FitNotConverged(f"the simulation at the start values failed: {exc}") from None
    # identifiability at the start: fix what the data cannot see (unless a prior holds it)
    start_info = Identifiability(dirs, ev.J.T @ ev.J, len(ev.r), cal.max_relative)
    seen = start_info.identifiable()
    has_prior = np.array([f.prior is not None for f in cal.free])
    free_mask = seen | has_prior
    notes = [g["text"] for g in start_info.groups()]
    if not free_mask.any():
        raise FitNotConverged("no free parameter is identifiable from these data: " + "; ".join(notes))
    run_notes: list[str] = []
    history: list[dict] = []
    ev_all = ev
    try:
        for round_ in range(MAX_ROUNDS):
            phi, ev, cost = _estimate(cal, dirs, values, ev, free_mask, kinds, s, lo, hi, bar, history, run_notes)
            values = _to_values(phi, kinds, s)
            ev_all = ev
            if free_mask.all():
                break
            # identifiability re-judged at the estimate over every direction: what the data see there
            # is freed again (and fitted from here); what stays fixed carries its uncertainty below
            try:
                ev_all = ev if ev.complete else evaluate(cal, dirs, values)
            except SimulationFailed as exc:
                raise FitNotConverged(f"the run at the estimate failed: {exc}") from None
            r_a, J_a, _ = _system(cal, dirs, phi, phi, np.ones(len(dirs), dtype=bool), ev_all, kinds, s)
            at_estimate = Identifiability(dirs, J_a.T @ J_a, len(ev_all.r), cal.max_relative)
            freed = at_estimate.identifiable() & ~free_mask
            if not freed.any() or round_ == MAX_ROUNDS - 1:
                break
            run_notes.append("identifiable at the estimate, freed again and fitted from there: "
                             + ", ".join(dirs[i].label for i in np.flatnonzero(freed))
                             + " (judged unidentifiable at the start values)")
            free_mask = free_mask | freed
            ev = ev_all
        # integration error: the estimate re-evaluated at tighter tolerances must not move
        for _ in range(TIGHTENINGS if cal.tests else 0):     # static tests alone: no integration
            tight = _tightened(cal)
            moved, ev_t = _moved_at(tight, dirs, phi, free_mask, kinds, s, ev)
            rtol = tight.tests[0].scenario.solver.rtol
            if moved <= INTEGRATION_MOVE:
                run_notes.append(f"integration error: re-evaluated at tolerances ten times tighter (rtol "
                                 f"{rtol:g}), no estimate would move by more than {moved:.2g} standard deviations")
                break
            run_notes.append(f"integration error: at tolerances ten times tighter (rtol {rtol:g}) an estimate "
                             f"would move by {moved:.2g} standard deviations (above {INTEGRATION_MOVE:g}): "
                             "tightened and fitted again at those tolerances (single shooting from the estimate)")
            cal = tight
            # from the estimate, single shooting: no new segment starts to initialise (from measurements that
            # may be outliers or late), and Gauss-Newton starts next to the optimum
            phi, ev, cost = _estimate(dataclasses.replace(cal, shooting="single"), dirs, values, ev_t, free_mask,
                                      kinds, s, lo, hi, None, history, run_notes)
            values = _to_values(phi, kinds, s)
            ev_all = ev
            if not free_mask.all():
                try:
                    ev_all = evaluate(cal, dirs, values)
                except SimulationFailed as exc:
                    raise FitNotConverged(f"the run at the estimate failed: {exc}") from None
    finally:
        if bar is not None:
            bar.close()
    values = _to_values(phi, kinds, s)
    # lack of fit per channel and test; a channel the model does not explain gets its noise level
    # re-estimated, so that its intervals widen instead of staying tight
    fits = [] if any(c.weighted for c in cal.channels) else channel_fits(cal, ev, LACK_OF_FIT_LEVEL,
                                                                         _without_nuisance(cal, ev))
    scale = row_scale(ev, fits)
    if threshold_of(cal) is not None:
        outliers = [f"{f.channel} in {f.test}: {f.beyond} of {f.samples}" for f in fits if f.beyond]
        run_notes.append(f"Huber's loss, threshold {cal.huber_threshold:g} noise standard deviations; samples beyond "
                         f"it (outliers, weighed down): {'; '.join(outliers) or 'none'}")
    if scale is not None:
        run_notes.append("intervals widened: the noise level of every channel the model does not explain "
                         "re-estimated from its residuals (" + ", ".join(
                             f"{f.channel} in {f.test} x {f.noise_factor:.3g}" for f in fits if not f.explained) + ")")
    # covariance at the estimate; identifiability re-checked there
    r_all, J_all, labels = _system(cal, dirs, phi, phi, free_mask, ev, kinds, s, scale)
    end_info = Identifiability([d for d, m in zip(dirs, free_mask) if m], J_all.T @ J_all, len(ev.r),
                               cal.max_relative)
    ok_free = end_info.identifiable() | has_prior[free_mask]
    identifiable = np.zeros(len(dirs), dtype=bool)
    identifiable[np.flatnonzero(free_mask)[ok_free]] = True
    H = J_all.T @ J_all
    m_data, n_par = len(ev.r), int(free_mask.sum())
    sigma2 = 1.0
    if any(c.weighted for c in cal.channels):
        sigma2 = 2 * cost / max(m_data - n_par - len(labels), 1)
        run_notes.append(f"noise levels from weights: covariance scaled by the residual variance {sigma2:.3g}")
    cov = np.linalg.pinv(H) * sigma2
    keep = ok_free
    cov_id = cov[np.ix_(keep, keep)]
    for g in end_info.groups():
        if g["text"] not in notes:
            notes.append(g["text"])
    offsets = {}
    if labels:
        B, _ = _offset_columns(cal, ev)
        coef, *_ = np.linalg.lstsq(B, -ev.r, rcond=None)      # measured = model + offset
        BtB = np.linalg.inv(B.T @ B)
        for (tname, ch, noise), c, v in zip(labels, coef, np.diag(BtB)):
            offsets[(tname, ch)] = (float(c * noise), float(np.sqrt(v) * noise))
    considered, carried = _considered(cal, dirs, phi, ev_all, identifiable, cov_id, kinds, s, lo, hi,
                                      scale if ev_all is ev else None)
    fit = Fit(cal, dirs, np.where(identifiable, values, [d.value for d in dirs]), identifiable, cov_id,
              kinds, offsets, history, ev, cost, len(ev.r), time.perf_counter() - tic, start_info, notes,
              run_notes, covariance_considered_scaled=considered, channel_fits=fits)
    if carried:
        run_notes.append("intervals include the uncertainty of the parameters kept fixed (consider covariance: "
                         + "; ".join(carried) + ")")
    _judge(fit, cal, len(r_all), n_par + len(labels), phi, lo, hi,
           _judged_cost(cal, dirs, phi, free_mask, ev, kinds, s))
    return fit


def _judged_cost(cal, dirs, phi, free_mask, ev, kinds, s) -> float:
    """The cost the chi-square test judges: the fit's, with every data residual beyond the Huber
    threshold counted as the threshold (winsorised: :mod:`.loss`; least squares: the fit's cost)."""
    r, _, _ = _system(cal, dirs, phi, phi, free_mask, ev, kinds, s)
    m = len(ev.r)
    data = winsorised(r[:m], threshold_of(cal))
    return 0.5 * float(data @ data + r[m:] @ r[m:])


def _tightened(cal):
    """The calibration with every test's solver tolerances (rtol and the atol factor) ten times tighter."""
    import copy
    tests = []
    for test in cal.tests:
        scenario = copy.deepcopy(test.scenario)
        scenario.solver.rtol /= 10.0
        scenario.solver.atol /= 10.0
        tests.append(dataclasses.replace(test, scenario=scenario))
    return dataclasses.replace(cal, tests=tests)


def _moved_at(cal, dirs, phi, free_mask, kinds, s, ev_now):
    """(largest change of the Gauss-Newton step of the free parameters, in units of their standard
    deviations, from ``ev_now`` (the evaluation at ``phi`` under the tolerances of the fit) to
    ``cal``'s tolerances; the evaluation there).  The change of the step, not the step: at an
    estimate held by a bound (a fit kept with ``[fit] keep``) the step itself points out of the
    bounds at any tolerance."""
    try:
        ev = evaluate(cal, dirs, _to_values(phi, kinds, s), free_mask)
    except SimulationFailed as exc:
        raise FitNotConverged(f"the run at the estimate with tighter tolerances failed: {exc}") from None
    r, J, _ = _system(cal, dirs, phi, phi, free_mask, ev, kinds, s)
    r0, J0, _ = _system(cal, dirs, phi, phi, free_mask, ev_now, kinds, s)
    step = np.linalg.lstsq(J, -r, rcond=None)[0] - np.linalg.lstsq(J0, -r0, rcond=None)[0]
    sd = np.sqrt(np.maximum(np.abs(np.diag(np.linalg.pinv(J.T @ J))), 1e-300))
    seen = np.isfinite(sd) & (sd > 0)
    return float(np.max(np.abs(step[seen]) / sd[seen], initial=0.0)), ev


def _considered(cal, dirs, phi, ev_all, identifiable, cov_plain, kinds, s, lo, hi, scale=None):
    """Consider covariance of the identified parameters (scaled): C_aa + S C_bb S^T, S = d estimate_a /
    d value_b = -(J_a^T J_a)^-1 J_a^T J_b / (d value_b / d phi_b) for the parameters b kept fixed, C_bb
    from their prior (sd) or, without one, a uniform distribution over their bounds ((high - low)^2 /
    12, in their units).  Returns the matrix and a note per fixed parameter that widened an interval."""
    a, b = np.flatnonzero(identifiable), np.flatnonzero(~identifiable)
    if not len(b) or not len(a):
        return cov_plain, []
    _, J, _ = _system(cal, dirs, phi, phi, np.ones(len(dirs), dtype=bool), ev_all, kinds, s, scale)
    Ja, Jb = J[:, a], J[:, b]
    S = -np.linalg.lstsq(Ja.T @ Ja, Ja.T @ Jb, rcond=None)[0]
    # in the fixed parameters' own units: most effects are linear in a value (a mass, a friction force)
    # and far from linear in its logarithm, and a fixed value may be far from the truth
    S = S / _dvalue_dphi(_to_values(phi, kinds, s), kinds, s)[b]
    var = []
    for k in b:
        f = cal.free[k]
        var.append(f.prior_sd ** 2 if f.prior is not None else (f.high - f.low) ** 2 / 12.0)
    extra = S @ np.diag(var) @ S.T
    sd_plain = np.sqrt(np.abs(np.diag(cov_plain)))
    carried = []
    for j, k in enumerate(b):
        widen = np.sqrt(np.abs(np.diag(np.outer(S[:, j], S[:, j])) * var[j]))
        if np.any(widen > 0.1 * sd_plain):
            what = "its prior" if cal.free[k].prior is not None else "its bounds"
            carried.append(f"{dirs[k].label} from {what}")
    return cov_plain + extra, carried


BOUND_TOLERANCE = 1e-3      # [scaled] an estimate this close to a bound is on it


def _judge(fit, cal, rows, parameters, phi, lo, hi, cost):
    """Whether the converged fit can be reported with intervals: a cost the noise cannot explain
    (:func:`lack_of_fit` of ``cost``, :func:`_judged_cost`) or an estimate on a bound is not, unless
    kept (``[fit] keep``, or ``accept_lack_of_fit`` for the first); raises :class:`LackOfFit` /
    :class:`NotTrusted`, else records what was kept in ``fit.problems`` and the report's notes."""
    lack = None
    if not any(c.weighted for c in cal.channels):      # weights: the noise level is not stated
        lack = lack_of_fit(cost, rows, parameters)
    bounds = []
    for k in np.flatnonzero(fit.identifiable):
        side = "lower" if phi[k] - lo[k] < BOUND_TOLERANCE else "upper" if hi[k] - phi[k] < BOUND_TOLERANCE else None
        if side:
            f, d = cal.free[k], fit.directions[k]
            bounds.append(f"{d.label} is on its {side} bound {f.low if side == 'lower' else f.high:g} {d.unit}")
    unexplained = [f.words() for f in fit.channel_fits if not f.explained]
    if lack and not (cal.accept_lack_of_fit or cal.keep):
        which = f"{'; '.join(unexplained[:3])}{' (and more)' if len(unexplained) > 3 else ''}; " if unexplained else ""
        raise LackOfFit(f"calibration converged but does not explain the data: {which}{lack}", fit)
    if bounds and not cal.keep:
        raise NotTrusted("calibration converged to an estimate on a bound (bound active: a local minimum or a "
                         "model that cannot follow the data; its interval means nothing): " + "; ".join(bounds)
                         + "; widen the bounds or check the model, or set [fit] keep = true to keep such a fit",
                         fit)
    fit.problems.extend(unexplained)
    if lack:
        fit.problems.append(lack.split("; check")[0])
        fit.run_notes.append(f"kept although {lack.split('; check')[0]} ([fit] accept_lack_of_fit = true)")
    for text in bounds:
        fit.problems.append(f"bound active: {text}")
        fit.run_notes.append(f"kept although {text} ([fit] keep = true)")
