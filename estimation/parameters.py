"""Slowly varying parameters estimated jointly with the states (``[parameters]``
of the estimation file): each a random walk, d theta = w dt with white w of
``random_walk`` [unit/sqrt(s)], its prior ``sd`` [unit] about its starting value.

The filter's state is augmented by the parameters, scaled by their prior sd
(theta / sd: numbers of one size beside the states' x / atol).  What a
parameter does to the DAE comes from the same consistency system as dx'/dx
(:mod:`.linearise`): with F_p, the residual's central difference in the
parameter (every tied entry of the parameter vector at once),

    A_c dw = -F_p dtheta,   dw = (dz, dx'),

gives dz/dtheta (the algebraic states follow the parameter on the constraint
manifold) and B_p = dx'/dtheta, with A_c's LU the linearisation already holds.
Over a sample interval h the augmented transition is

    Phi_a = [[Phi, Gamma_p], [0, I]],   Gamma_p = int_0^h expm(A s) ds B_p

(one matrix exponential with the inputs' Gamma, Van Loan), and the random
walk adds rw^2 h to the parameters' variance.  The prediction integrates with
the current estimate in the parameter vector; an update moves the parameters
with the states, and the re-projection makes the state consistent for the
new parameter vector.  A parameter's output sensitivity (its column of H) is
the outputs' forward difference at (y + dy/dtheta, y' + dy'/dtheta, p + dp),
its direct effect included (a tyre force depends on the tyre's parameters).

Names are those of the calibration (calibration/parameters.py): a key of the
parameter file, an array element as ``key[i]``, or several keys tied to one
value (``"cylinders.P1.friction+cylinders.P2.friction"``).
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Annotated

import msgspec
import numpy as np
from dualsteer.calibration.parameters import ParameterKeyError, checked_values, directions
from dualsteer.runtime.errors import quoted
from dualsteer.runtime.files import Fault, Table, number
from scipy.linalg.lapack import dgetrs

PARAMETER_STEP = 1e-6      # the residual's central difference: this fraction of max(|value|, sd)
OUTPUT_STEP = 1e-3         # [1] the outputs' forward difference: this fraction of the prior sd
INFORMED = 0.9             # a parameter whose sd fell below this fraction of its sd without data is informed


class ParameterEntry(Table):
    """One table of ``[parameters]``: ``"<key>" = { sd = ..., random_walk = ... }``."""
    what = "must be a table (sd, random_walk, value, bounds)"
    sd: Annotated[float, number(gt=0, unit="parameter unit", doc="prior sd about the starting value")]
    random_walk: Annotated[float, number(ge=0, unit="parameter unit/sqrt(s)",
                                         doc="sd of the random walk's white noise")] = 0.0
    value: Annotated[float, number(unit="parameter unit", doc="starting value (default: the parameter "
                                                               "set's)")] | msgspec.UnsetType = msgspec.UNSET
    bounds: Annotated[tuple[Annotated[float, number()], Annotated[float, number()]], msgspec.Meta(
        description="the estimate is held within [lower, upper]",
        extra={"allowed": "a list of two numbers, lower < upper [parameter unit]"})] | msgspec.UnsetType \
        = msgspec.UNSET

    def check(self, context):
        if self.bounds is not msgspec.UNSET:
            lower, upper = self.bounds
            if not lower < upper:
                raise Fault("bounds", f"lower < upper, got [{lower:g}, {upper:g}]")
            if self.value is not msgspec.UNSET and not lower <= self.value <= upper:
                raise Fault("value", f"must be within bounds [{lower:g}, {upper:g}], got {self.value:g}")


@dataclass(frozen=True)
class EstimatedParameter:
    """One estimated parameter: its name (the [parameters] key, as the calibration names
    parameters: a key, ``key[i]``, tied keys joined by ``+``), unit, the
    entries of the parameter vector it sets, starting value, prior sd [unit],
    random walk [unit/sqrt(s)], bounds [unit]."""

    name: str
    unit: str
    entries: tuple[int, ...]
    value: float
    sd: float
    random_walk: float
    lower: float = -np.inf
    upper: float = np.inf


def estimated_parameters(table: dict, params, where: str, error) -> list[EstimatedParameter]:
    """The checked ``[parameters]`` table (name -> :class:`ParameterEntry`) for
    ``params`` (a ParameterSet): names resolved as calibration's, starting values
    within bounds; a fault is one ``error`` line naming the key."""
    found, seen = [], set()
    for name, entry in table.items():
        key = f"parameters.{name}"
        try:
            direction, = directions(params, [name.split("+") if "+" in name else name], "@")
        except ParameterKeyError as exc:          # said of the key under [parameters]
            text = str(exc).removeprefix("@: ")
            text = text.replace("key '", "key 'parameters.", 1) if text.startswith("key '") \
                else f"key {quoted(key)}: {text}"
            raise error(f"{where}: {text}") from None
        if seen & set(direction.entries):
            raise error(f"{where}: key {quoted(key)}: names a parameter entry another [parameters] key names")
        seen |= set(direction.entries)
        value = direction.value if entry.value is msgspec.UNSET else float(entry.value)
        if entry.value is not msgspec.UNSET:
            try:
                checked_values(params, [direction], [value], f"{where}: key {quoted(key + '.value')}")
            except ParameterKeyError as exc:
                raise error(str(exc)) from None
        lower, upper = (-np.inf, np.inf) if entry.bounds is msgspec.UNSET else map(float, entry.bounds)
        if entry.value is msgspec.UNSET and not lower <= value <= upper:
            raise error(f"{where}: key {quoted(key + '.bounds')}: must hold the parameter set's value {value:g}, got "
                        f"[{lower:g}, {upper:g}]")
        found.append(EstimatedParameter(name, direction.unit, direction.entries, value, float(entry.sd),
                                        float(entry.random_walk), lower, upper))
    return found


@dataclass
class ParameterLinearisation:
    """What the scaled parameters do at one point: ``tangent`` (n x k) dy/dtheta_s,
    ``tangent_rate`` (n x k) dy'/dtheta_s, ``B`` (nd x k) dx'/dtheta_s."""

    tangent: np.ndarray
    tangent_rate: np.ndarray
    B: np.ndarray


class ParameterStates:
    """The parameters as extra filter states (module docstring): their current
    values, scale (prior sd), and the hooks of :class:`~.filter.ExtendedKalmanFilter`."""

    def __init__(self, estimated: list[EstimatedParameter]):
        self.estimated = list(estimated)
        self.names = [e.name for e in estimated]
        self.scale = np.array([e.sd for e in estimated], dtype=float)
        self.values = np.array([e.value for e in estimated], dtype=float)
        self.rw = np.array([e.random_walk for e in estimated], dtype=float) / self.scale
        self.lower = np.array([e.lower for e in estimated], dtype=float)
        self.upper = np.array([e.upper for e in estimated], dtype=float)
        self.clipped = 0              # updates held at a bound

    def __len__(self) -> int:
        return len(self.estimated)

    def vector(self, p) -> np.ndarray:
        """The parameter vector ``p`` with the current estimates in it."""
        p = np.array(p, dtype=float)
        for e, v in zip(self.estimated, self.values):
            p[list(e.entries)] = v
        return p

    def start(self, problem):
        """``problem`` with the starting values in its parameter vector, its algebraic
        states and y' made consistent for them (InitialConditionError if they cannot be)."""
        moved = replace(problem, p=self.vector(problem.p))          # a copy: the filter's own from here on
        if np.array_equal(moved.p, problem.p):
            return moved
        return moved.starting_from(problem.t0, problem.y0)

    def prior(self) -> np.ndarray:
        """The scaled prior covariance (the identity: each scaled by its prior sd)."""
        return np.eye(len(self))

    def noise(self, h: float) -> np.ndarray:
        """The random walk's variance over ``h`` [s], scaled."""
        return self.rw ** 2 * h

    def linearise(self, backend, model, t, y, yp, p, u, lu) -> ParameterLinearisation:
        """dy/dtheta, dy'/dtheta and dx'/dtheta per scaled parameter at the consistent
        point, through the consistency system's LU ``lu`` (:class:`~.linearise.Linearisation`)."""
        alg = np.flatnonzero(model.algebraic)
        diff = np.flatnonzero(~model.algebraic)
        Fp = np.empty((model.n, len(self)))
        for k, (e, v, s) in enumerate(zip(self.estimated, self.values, self.scale)):
            step = PARAMETER_STEP * max(abs(v), s)
            up, down = np.array(p, dtype=float), np.array(p, dtype=float)
            up[list(e.entries)] = v + step
            down[list(e.entries)] = v - step
            Fp[:, k] = (backend.residual(t, y, yp, up, u) - backend.residual(t, y, yp, down, u)) / (2 * step) * s
        dw = -dgetrs(*lu, Fp)[0]
        tangent = np.zeros((model.n, len(self)))
        tangent[alg] = dw[:len(alg)]
        rate = np.zeros((model.n, len(self)))
        rate[diff] = dw[len(alg):]
        return ParameterLinearisation(tangent, rate, dw[len(alg):])

    def output_columns(self, backend, t, y, yp, p, u, out, lin: ParameterLinearisation) -> np.ndarray:
        """d outputs / d theta_s (n_out x k): forward differences of one prior sd, along
        the tangent, the parameter's direct effect included."""
        cols = np.empty((len(out), len(self)))
        for k, (e, v, s) in enumerate(zip(self.estimated, self.values, self.scale)):
            step = OUTPUT_STEP
            moved = np.array(p, dtype=float)
            moved[list(e.entries)] = v + step * s
            cols[:, k] = (backend.outputs(t, y + lin.tangent[:, k] * step, yp + lin.tangent_rate[:, k] * step,
                                          moved, u) - out) / step
        return cols

    def transition(self, lin, start: ParameterLinearisation, end: ParameterLinearisation, h: float,
                   scale: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(Phi_a, Gamma_a) of the augmented state over ``h`` [s]: ``lin`` the states'
        (averaged) linearisation, B_p the mean of the two ends' (as B for the inputs;
        a linear ramp from one end's to the other's instead was measured no closer to the
        solver's differences on the tractor, 5.6 % either way, tests/test_estimation_parameters.py)."""
        nd, k = lin.A.shape[0], len(self)
        nu = lin.B.shape[1]
        joined = replace(lin, B=np.hstack([lin.B, 0.5 * (start.B + end.B)]))
        Phi, Gamma = joined.transition(h, scale)
        Phi_a = np.eye(nd + k)
        Phi_a[:nd, :nd] = Phi
        Phi_a[:nd, nd:] = Gamma[:, nu:]
        Gamma_a = np.zeros((nd + k, nu))
        Gamma_a[:nd] = Gamma[:, :nu]
        return Phi_a, Gamma_a

    def move(self, problem, d_scaled: np.ndarray):
        """The estimates moved by ``d_scaled`` (held within their bounds), written into
        ``problem``'s parameter vector in place (the filter's own copy since :meth:`start`;
        a new Problem would pack the measured input tables again: 3 ms a step on 10 s of
        100 Hz inputs); returns ``problem``."""
        wanted = self.values + d_scaled * self.scale
        self.values = np.clip(wanted, self.lower, self.upper)
        self.clipped += int(np.count_nonzero(self.values != wanted))
        for e, v in zip(self.estimated, self.values):
            problem.p[list(e.entries)] = v
        return problem

    def sd(self, P: np.ndarray) -> np.ndarray:
        """The parameters' sd [unit] from the augmented scaled P."""
        k = len(self)
        return np.sqrt(np.maximum(np.diag(P)[-k:], 0.0)) * self.scale

    def prior_sd(self, span: float) -> np.ndarray:
        """The sd [unit] without data after ``span`` [s]: the prior and the random walk."""
        return np.sqrt(self.scale ** 2 + (self.rw * self.scale) ** 2 * span)


# -- output ---------------------------------------------------------------------------------------

def truth_value(truth, name: str) -> float | None:
    """A parameter's value in a truth run folder (its parameters.json), or None."""
    key = name.split("+")[0]
    base, _, index = key.partition("[")
    try:
        value = truth.param(base)
    except (KeyError, AttributeError):
        return None
    return float(value[int(index.rstrip("]"))]) if index else float(np.ravel(value)[0])


def columns(estimate) -> tuple[list[str], list[np.ndarray]]:
    """estimated.csv's parameter columns: each parameter and ``sd(<name>)``."""
    header, data = [], []
    for j, e in enumerate(estimate.config.parameters):
        header += [e.name, f"sd({e.name})"]
        data += [estimate.parameter_values[:, j], estimate.parameter_sd[:, j]]
    return header, data


def described(estimate) -> str:
    """One line per parameter: its final value and sd, and whether the data informed it."""
    lines = []
    for name, item in summary(estimate).items():
        said = "informed" if item["informed"] else "not informed by the data"
        lines.append(f"  {name} = {item['final']:.6g} +- {item['sd']:.3g} [{item['unit']}] ({said}: its sd "
                     f"{item['sd_ratio']:.2g} of its sd without data)")
    return "\n".join(["parameters estimated jointly:", *lines])


def summary(estimate, truth=None) -> dict:
    """summary.json's ``parameters``: per parameter its start, final value and sd,
    the sd it would have without data (prior and random walk), whether the data
    informed it (its sd below :data:`INFORMED` of that), and against a truth run
    the true value and whether it lies within 2 sd of the final estimate."""
    found = {}
    span = float(estimate.t[-1] - estimate.t[0]) if len(estimate.t) > 1 else 0.0
    for j, e in enumerate(estimate.config.parameters):
        final, sd = float(estimate.parameter_values[-1, j]), float(estimate.parameter_sd[-1, j])
        without = float(np.sqrt(e.sd ** 2 + e.random_walk ** 2 * span))
        item = {"unit": e.unit, "start": e.value, "prior_sd": e.sd, "random_walk": e.random_walk,
                "final": final, "sd": sd, "sd_without_data": without, "sd_ratio": sd / without,
                "informed": bool(sd < INFORMED * without)}
        if e.lower > -np.inf or e.upper < np.inf:
            item["bounds"] = [e.lower, e.upper]
        true = truth_value(truth, e.name) if truth is not None else None
        if true is not None:
            item |= {"truth": true, "error": final - true, "within_2sd": bool(abs(final - true) <= 2 * sd)}
        found[e.name] = item
    return found
