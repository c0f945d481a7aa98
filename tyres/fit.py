"""Fitting MF 6.1 coefficients to rig data by CasADi least squares, with
intervals (``dualsteer tyre-fit``; docs/tyres.md, "Fitting a tyre").

The Magic Formula (:mod:`.magic_formula`, combined slip, which is pure slip
exactly at zero of the other slip) is built once as a CasADi function of the
free coefficients and one measured point, mapped over the points; its
Jacobian is CasADi's (automatic differentiation).  Levenberg-Marquardt on the
residuals of the measured channels, each divided by its noise level (first
the channel's RMS, then, refitted, the RMS of its residuals: iteratively
reweighted least squares); the covariance of the estimate is (J^T J)^-1 of the
weighted residuals, the intervals are Student-t 95 % intervals.

Which coefficients are free (``DEFAULT_FREE``): the pure-slip coefficients of
each measured channel, the camber ones where the camber varies, the
combined-slip ones where points have both slips; the others keep the base
file's values (or the neutral values of ``NEUTRAL``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
from dualsteer.runtime.errors import InputError, shown
from dualsteer.runtime.files.tir import REQUIRED

from . import magic_formula as mf
from .rig import RigData

CASADI = mf.math_of(ca.sin, ca.cos, ca.atan, ca.exp, ca.sqrt, lambda x: ca.if_else(x > 0, 1, -1), math.pi)
NUMPY = mf.math_of(np.sin, np.cos, np.arctan, np.exp, np.sqrt, lambda x: np.where(np.asarray(x) > 0, 1.0, -1.0),
                   math.pi)

PURE_FREE = {
    "FX": ("PCX1", "PDX1", "PDX2", "PEX1", "PEX2", "PEX3", "PEX4", "PKX1", "PKX2", "PKX3", "PHX1", "PHX2",
           "PVX1", "PVX2"),
    "FY": ("PCY1", "PDY1", "PDY2", "PEY1", "PEY2", "PEY3", "PKY1", "PKY2", "PKY4", "PHY1", "PHY2", "PVY1", "PVY2"),
    "MZ": ("QBZ1", "QBZ2", "QBZ3", "QCZ1", "QDZ1", "QDZ2", "QEZ1", "QEZ2", "QEZ3", "QHZ1", "QHZ2", "QBZ10",
           "QDZ6", "QDZ7"),
}
CAMBER_FREE = {"FX": ("PDX3",), "FY": ("PDY3", "PEY4", "PKY3", "PKY6", "PKY7", "PVY3", "PVY4"),
               "MZ": ("QBZ4", "QBZ5", "QDZ3", "QDZ4", "QHZ3", "QHZ4", "QDZ8", "QDZ9")}
COMBINED_FREE = {"FX": ("RBX1", "RBX2", "RCX1", "REX1", "RHX1"),
                 "FY": ("RBY1", "RBY2", "RBY3", "RCY1", "REY1", "RHY1", "RVY1", "RVY4", "RVY5", "RVY6"), "MZ": ()}
# a start for every coefficient: unit scalings, typical shape factors, zeros elsewhere
NEUTRAL = {**{k: 0.0 for keys in REQUIRED.values() for k in keys},
           **{k: 1.0 for k in REQUIRED["SCALING_COEFFICIENTS"]},
           "PCX1": 1.6, "PDX1": 1.0, "PKX1": 20.0, "PCY1": 1.3, "PDY1": 0.9, "PKY1": -15.0, "PKY2": 1.7,
           "PKY4": 2.0, "QBZ1": 10.0, "QCZ1": 1.1, "QDZ1": 0.1, "QBZ10": 0.5, "RBX1": 10.0, "RCX1": 1.0,
           "RBY1": 10.0, "RCY1": 1.0, "INFLPRES": 2e5, "NOMPRES": 2e5}
CONFIDENCE = 0.95


class FitError(InputError):
    """Fit options that cannot work (one line)."""


@dataclass
class TyreFit:
    """The fitted coefficients: every value (fixed and fitted), the free keys,
    their 95 % half-intervals, the RMS of the residuals per channel."""

    values: dict[str, float]
    free: tuple[str, ...]
    interval: dict[str, float]
    rms: dict[str, float]
    points: int
    iterations: int
    covariance: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((0, 0)))

    def table(self) -> str:
        lines = ["coefficient       estimate    +- 95 % interval"]
        lines += [f"{k:<10s} {self.values[k]:>16.6g}  {self.interval[k]:>12.3g}" for k in self.free]
        lines.append("RMS of the residuals: " + ", ".join(f"{c} {v:.4g} {'N m' if c == 'MZ' else 'N'}"
                                                          for c, v in self.rms.items()))
        return "\n".join(lines)


def default_free(data: RigData) -> tuple[str, ...]:
    """The coefficients the data can determine (module docstring)."""
    c = data.columns
    camber = np.ptp(c["IA"]) > 1e-6
    both = np.any((np.abs(c["SA"]) > 1e-6) & (np.abs(c["SL"]) > 1e-6))
    keys = []
    for channel in data.measured:
        keys += PURE_FREE[channel] + (CAMBER_FREE[channel] if camber else ()) \
            + (COMBINED_FREE[channel] if both else ())
    if "MZ" in data.measured and "FY" not in data.measured:
        keys += PURE_FREE["FY"]              # the aligning moment's trail multiplies the side force
    return tuple(dict.fromkeys(keys))


def evaluate(values: dict[str, float], columns: dict[str, np.ndarray], m=NUMPY) -> dict[str, np.ndarray]:
    """FX, FY, MZ of MF 6.1 (combined slip) at the rig points ``columns`` (FZ, SA, SL, IA)."""
    sa = np.asarray(columns["SA"], dtype=float)
    fx, fy, mz = mf.forces(m, values, np.asarray(columns["SL"], dtype=float), np.tan(sa),
                           np.asarray(columns["IA"], dtype=float), np.asarray(columns["FZ"], dtype=float),
                           np.cos(sa), "combined")
    return {"FX": fx, "FY": fy, "MZ": mz}


def _model_function(values: dict[str, float], free: tuple[str, ...]):
    """CasADi function (theta, point[4]) -> [FX, FY, MZ]."""
    theta = ca.SX.sym("theta", len(free))
    point = ca.SX.sym("point", 4)           # FZ, SA, SL, IA
    p = {k: v for k, v in values.items()} | {k: theta[i] for i, k in enumerate(free)}
    fz, sa, sl, ia = (point[i] for i in range(4))
    out = mf.forces(CASADI, p, sl, ca.tan(sa), ia, fz, ca.cos(sa), "combined")
    return ca.Function("mf61", [theta, point], [ca.vertcat(*out)])


def fit_tyre(data: RigData, base: dict[str, float] | None = None, free: tuple[str, ...] | None = None,
             radius: float | None = None, max_iter: int = 200) -> TyreFit:
    """Fit the ``free`` coefficients (default :func:`default_free`) to ``data``,
    the others from ``base`` (a .tir file's values) or NEUTRAL; FNOMIN defaults
    to the median load, UNLOADED_RADIUS to ``radius``."""
    values = {**NEUTRAL, "FNOMIN": float(np.median(data.columns["FZ"])), **(base or {})}
    if radius is not None:
        values["UNLOADED_RADIUS"] = float(radius)
    if values.get("UNLOADED_RADIUS", 0.0) <= 0 and "MZ" in data.measured:
        raise FitError("tyre-fit: the aligning moment needs the unloaded radius: --radius R [m] or a --base .tir")
    values.setdefault("UNLOADED_RADIUS", 0.3)
    free = default_free(data) if free is None else tuple(free)
    unknown = [k for k in free if k not in values]
    if unknown:
        raise FitError(f"tyre-fit: {shown(unknown[0])} is not an MF 6.1 coefficient of the model "
                       f"(runtime/files/tir.py REQUIRED)")
    channels = data.measured
    if len(data) * len(channels) <= len(free):
        raise FitError(f"tyre-fit: {len(data) * len(channels)} measured values for {len(free)} free coefficients")
    rows = [("FX", "FY", "MZ").index(c) for c in channels]
    points = np.vstack([data.columns[k] for k in ("FZ", "SA", "SL", "IA")])
    mapped = _model_function(values, free).map(len(data))
    theta = ca.MX.sym("theta", len(free))
    out = mapped(ca.repmat(theta, 1, len(data)), ca.DM(points))[rows, :]
    model = ca.vec(out.T)                    # channel by channel
    evaluate_ = ca.Function("rj", [theta], [model, ca.jacobian(model, theta)])
    measured = np.concatenate([data.columns[c] for c in channels])
    start = np.array([values[k] for k in free])
    weights = np.repeat([1.0 / max(np.sqrt(np.mean(data.columns[c] ** 2)), 1e-12) for c in channels], len(data))
    estimate, iterations = _levenberg_marquardt(evaluate_, measured, weights, start, max_iter)
    resid = [measured - np.asarray(evaluate_(estimate)[0]).ravel()]
    chunks = np.split(resid[0], len(channels))
    weights = np.repeat([1.0 / max(np.sqrt(np.mean(r ** 2)), 1e-12 * max(np.sqrt(np.mean(data.columns[c] ** 2)),
                                                                        1e-12))
                         for r, c in zip(chunks, channels)], len(data))
    estimate, more = _levenberg_marquardt(evaluate_, measured, weights, estimate, max_iter)
    model_values, jac = (np.asarray(v) for v in evaluate_(estimate))
    r = (measured - model_values.ravel()) * weights
    J = jac * weights[:, None]
    dof = len(r) - len(free)
    s2 = float(r @ r) / dof
    norm = np.maximum(np.linalg.norm(J, axis=0), 1e-300)     # columns scaled: channels of very different noise
    cov = s2 * np.linalg.pinv((J / norm).T @ (J / norm)) / np.outer(norm, norm)
    from scipy.stats import t as student
    half = student.ppf(0.5 + CONFIDENCE / 2, dof) * np.sqrt(np.clip(np.diag(cov), 0.0, None))
    values.update({k: float(v) for k, v in zip(free, estimate)})
    rms = {c: float(np.sqrt(np.mean(ch ** 2)))
           for c, ch in zip(channels, np.split(measured - model_values.ravel(), len(channels)))}
    return TyreFit(values, free, dict(zip(free, half.tolist())), rms, len(data), iterations + more, cov)


def _levenberg_marquardt(fun, measured, weights, start, max_iter):
    """Minimise |weights (measured - model(theta))|^2; returns (theta, iterations)."""
    theta = start.astype(float).copy()
    lam = 1e-3

    def cost(th):
        model, _ = fun(th)
        r = (measured - np.asarray(model).ravel()) * weights
        return float(r @ r), r

    current, r = cost(theta)
    for k in range(max_iter):
        _, jac = fun(theta)
        J = np.asarray(jac) * weights[:, None]
        g, H = J.T @ r, J.T @ J
        scale = np.sqrt(np.maximum(np.diag(H), 1e-30))
        improved = False
        while lam < 1e12:
            A = H / np.outer(scale, scale) + lam * np.eye(len(theta))
            step = np.linalg.solve(A, g / scale) / scale
            trial = theta + step
            value, r_trial = cost(trial)
            if np.isfinite(value) and value < current:
                theta, r, lam, improved = trial, r_trial, max(lam / 3, 1e-12), True
                break
            lam *= 4
        if not improved or (current - value) <= 1e-12 * current:
            current = value if improved else current
            return theta, k + 1
        current = value
    return theta, max_iter
