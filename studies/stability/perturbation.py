"""A mode checked by simulation: the nonlinear model started from a steady
motion displaced a little along a mode shape, integrated with IDA, and the
decay (or growth) rate and frequency of the response fitted.

The start is the steady state plus ``amplitude`` times the real part of the
mode shape (scaled so that the state that moves most, measured in its
typical size, moves by ``amplitude`` of it) on the differential states; the
algebraic states and the derivatives are then made consistent
(the solver layer's ``prepare``).  The inputs stay at their trim values.  The fit is
``c + e^(sigma t) (a cos(omega t) + b sin(omega t))`` (or ``c + a e^(sigma t)``
for a real mode) by variable projection: sigma and omega by nonlinear least
squares, the linear coefficients solved inside.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from dualsteer.runtime.files import SolverOptions
from dualsteer.runtime.solvers import prepare, solver

from .linearise import LinearModel
from .modes import Mode


@dataclass
class PerturbedRun:
    t: np.ndarray
    y: np.ndarray                   # (len(t), n) states
    signal: str                     # the state whose response is fitted
    response: np.ndarray            # its deviation from the steady value
    eigenvalue: complex             # of the linear model
    fitted: complex                 # sigma + i omega from the simulation

    @property
    def rate_error(self) -> float:
        """Relative error of the fitted decay/growth rate against the eigenvalue's real part."""
        return abs(self.fitted.real - self.eigenvalue.real) / abs(self.eigenvalue.real)

    @property
    def frequency_error(self) -> float:
        """Relative error of the fitted angular frequency (0 for a real mode)."""
        if abs(self.eigenvalue.imag) == 0:
            return 0.0
        return abs(self.fitted.imag - abs(self.eigenvalue.imag)) / abs(self.eigenvalue.imag)


def perturbed_run(lin: LinearModel, mode: Mode, amplitude: float = 0.1, periods: float = 6.0,
                  duration: float | None = None, rtol: float = 1e-9) -> PerturbedRun:
    """Simulate the nonlinear model from the steady state displaced along ``mode``."""
    st = lin.steady
    m, be = st.model, st.backend
    scale = {s["name"]: s["scale"] for s in m.manifest["states"]}
    shape = np.array([mode.shape.get(n, 0.0) for n in lin.names])
    diff = lin.names[:lin.differential]
    sizes = np.array([abs(mode.shape.get(n, 0.0)) / scale.get(n, 1.0) for n in diff])
    k = int(np.argmax(sizes))
    # the fitted signal: the mechanical coordinate or speed (wheel spins aside) that moves most
    spins = {s for w in m.vehicle.wheels for s in (w.spin, w.spin_rate)}
    mech = [j for j, n in enumerate(diff) if m.blocks[m.state_index[n]] in ("q", "u") and n not in spins]
    j = max(mech, key=lambda jj: sizes[jj]) if mech and sizes[max(mech, key=lambda jj: sizes[jj])] > 0.05 * sizes[k] \
        else k
    signal = diff[j]
    # phase so that the signal starts at its extreme, real
    phase = np.exp(-1j * np.angle(mode.shape[signal]))
    direction = np.real(shape * phase) / sizes[k]
    y0 = st.y.copy()
    for name, value in zip(lin.names[:lin.differential], direction[:lin.differential]):
        y0[m.state_index[name]] += amplitude * value
    lam = mode.eigenvalue
    if duration is None:
        duration = periods * 2 * math.pi / abs(lam.imag) if mode.oscillatory else periods / abs(lam.real)
    step = (2 * math.pi / abs(lam.imag) if mode.oscillatory else 1.0 / abs(lam.real)) / 40.0
    times = np.arange(0.0, duration + 0.5 * step, step)
    opts = SolverOptions(rtol=rtol, atol=1e-3, max_step=step, max_steps=200_000)
    problem = prepare(m, st.params, st.u, backend=be, initial=y0, times=times, options=opts)
    traj = solver("numba").solve(problem)
    if not traj.complete:
        raise RuntimeError(f"perturbation run failed at t = {traj.failure.time:.3f} s: {traj.failure.cause}")
    i = m.state_index[signal]
    response = traj.y[:, i] - st.y[i]
    fitted = fit_damped(traj.t, response, lam, mode.oscillatory)
    return PerturbedRun(traj.t, traj.y, signal, response, complex(lam), fitted)


def fit_damped(t, x, guess: complex, oscillatory: bool) -> complex:
    """sigma + i omega of ``x(t) = c + e^(sigma t) (a cos(omega t) + b sin(omega t))``
    (or ``c + a e^(sigma t)``) fitted by variable projection, started from ``guess``."""
    from scipy.optimize import least_squares
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    norm = np.max(np.abs(x)) or 1.0

    def basis(theta):
        sigma = theta[0]
        e = np.exp(sigma * t)
        if oscillatory:
            omega = theta[1]
            return np.column_stack([np.ones_like(t), e * np.cos(omega * t), e * np.sin(omega * t)])
        return np.column_stack([np.ones_like(t), e])

    def residual(theta):
        B = basis(theta)
        coef = np.linalg.lstsq(B, x / norm, rcond=None)[0]
        return B @ coef - x / norm

    theta0 = [guess.real, abs(guess.imag)] if oscillatory else [guess.real]
    sol = least_squares(residual, theta0, x_scale=[abs(v) or 1.0 for v in theta0], xtol=1e-12, ftol=1e-12)
    return complex(sol.x[0], sol.x[1] if oscillatory else 0.0)
