"""What a solve returns: :class:`Solution` (the points, the outputs on demand,
statistics, the failure or the event that stopped it, sensitivities), with
:class:`Statistics`, :class:`Failure` (:class:`FailureKind`) and
:class:`EventHit`."""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .problem import Problem
    from .sensitivities import SensitivityResult


class FailureKind(str, enum.Enum):      # noqa: UP042 (StrEnum would change str() of a member)
    """Why a solution ends before its last output time."""

    BUDGET_STEPS = "budget-steps"              # steps too small (solver.min_step_ratio)
    BUDGET_WALL_CLOCK = "budget-wall-clock"    # solver.max_wall_time reached
    TOO_MUCH_WORK = "too-much-work"            # more than solver.max_steps before an output time
    SOLVER_ERROR = "solver-error"              # IDA or IDAS gave up (convergence, error test, ...)
    INITIAL_CONDITIONS = "initial-conditions"  # no consistent state to start or re-start from
    EVENT = "event"                            # a terminal event (e.g. tip-over): not a solver failure


@dataclass(frozen=True)
class Failure:
    """When (``time`` [s], the last point computed), why (``cause``, the text a
    user reads), which kind, and the states changing fastest relative to their
    tolerance (``states``: name, value, rate; empty for an event)."""

    time: float
    cause: str
    kind: FailureKind
    states: tuple[dict, ...] = ()
    event: str | None = None                   # the event's name (kind EVENT)

    def as_dict(self) -> dict:
        """The ``failure`` of summary.json."""
        out = {"time": float(self.time), "cause": self.cause, "kind": self.kind.value,
               "states": [dict(s) for s in self.states]}
        if self.event is not None:
            out["event"] = self.event
        return out


@dataclass(frozen=True)
class EventHit:
    """An event located at ``time`` [s] with the state there."""

    name: str
    time: float
    message: str
    terminal: bool
    y: np.ndarray = field(repr=False, default=None)
    yp: np.ndarray = field(repr=False, default=None)


@dataclass
class Statistics:
    """The solver's effort.  ``as_dict()`` is the ``solver`` block of summary.json."""

    solver: str                                # e.g. "SUNDIALS IDA (scikit-sundae)"
    steps: int = 0
    residual_evaluations: int = 0
    jacobian_evaluations: int = 0
    wall_time: float = 0.0                     # [s] of the integration (event location included)
    rtol: float | None = None
    atol: float | None = None                  # the factor on each state's own tolerance
    max_step: float | None = None              # [s]
    min_step_ratio: float | None = None
    max_wall_time: float | None = None         # [s]
    error_test_failures: int | None = None     # where the solver reports them (IDAS)
    sensitivity_evaluations: int | None = None
    engine: str | None = None                  # IDAS: "compiled C" or "virtual machine"
    extra: dict = field(default_factory=dict)  # solver-specific figures, kept in as_dict()

    KEYS = ("solver", "steps", "residual_evaluations", "jacobian_evaluations", "sensitivity_evaluations",
            "error_test_failures")
    BUDGET = ("rtol", "atol", "max_step", "min_step_ratio", "max_wall_time")

    def add(self, other: Statistics) -> None:
        """Count another integration's effort in (e.g. re-integrations that locate an event)."""
        for key in ("steps", "residual_evaluations", "jacobian_evaluations"):
            setattr(self, key, getattr(self, key) + getattr(other, key))
        for key in ("error_test_failures", "sensitivity_evaluations"):
            if getattr(other, key) is not None:
                setattr(self, key, (getattr(self, key) or 0) + getattr(other, key))

    def as_dict(self) -> dict:
        out = {k: getattr(self, k) for k in self.KEYS if getattr(self, k) is not None}
        out.update(self.extra)
        out["wall_time"] = self.wall_time
        out.update({k: getattr(self, k) for k in self.BUDGET if getattr(self, k) is not None})
        return out


@dataclass
class Solution:
    """The points of a solve: ``t`` (the first is the problem's start), ``y``
    and ``yp`` (len(t) x n); ``failure`` None when it reached its last output
    time; ``event`` the terminal event that ended it (also a failure of kind
    EVENT); ``events`` every event located on the way; ``sensitivities`` when
    asked for.  The output channels are computed on first use (:meth:`outputs`)."""

    problem: Problem
    t: np.ndarray
    y: np.ndarray
    yp: np.ndarray
    statistics: Statistics
    failure: Failure | None = None
    events: tuple[EventHit, ...] = ()
    sensitivities: SensitivityResult | None = None
    known_outputs: np.ndarray | None = field(default=None, repr=False)

    def __repr__(self) -> str:
        end = "complete" if self.failure is None else f"{self.failure.kind.value} at {self.failure.time:g} s"
        return f"Solution({len(self.t)} points, t = {self.t[0]:g} .. {self.t[-1]:g} s, {end})"

    @property
    def complete(self) -> bool:
        return self.failure is None

    @property
    def event(self) -> EventHit | None:
        """The terminal event that ended the solution, if one did."""
        return self.events[-1] if self.events and self.events[-1].terminal else None

    def outputs(self) -> np.ndarray:
        """The output channels at every point (len(t) x n_outputs), evaluated
        by the problem's backend once."""
        if self.known_outputs is None:
            pr = self.problem
            U = np.array([pr.inputs(tk) for tk in self.t]).reshape(len(self.t), -1)
            self.known_outputs = pr.backend.outputs_many(self.t, self.y, self.yp, pr.p, U)
        return self.known_outputs

    def constraint_residuals(self) -> dict:
        """The largest loop-closure (position, m) and velocity-constraint
        residuals over the points (:func:`constraint_residuals`)."""
        pr = self.problem
        return constraint_residuals(pr.model, pr.backend, pr.p, pr.inputs, self.t, self.y, self.yp)

    def index(self, at: float | None = None) -> int:
        """The point at time ``at`` (default: the last)."""
        if at is None:
            return len(self.t) - 1
        k = int(np.argmin(np.abs(self.t - at)))
        if not math.isclose(self.t[k], at, rel_tol=0.0, abs_tol=1e-9 * max(1.0, abs(at))):
            raise ValueError(f"no point of the solution at t = {at:g} s (restart at one of its times)")
        return k


def constraint_residuals(model, backend, p, inputs, t, y, yp) -> dict:
    """The largest loop-closure (``position_m``) and velocity-constraint
    (``velocity``) residuals of ``backend``'s residual over the points (t, y,
    yp), the inputs ``inputs(t, out)``."""
    pos_rows, vel_rows = model.rows("position"), model.rows("velocity")
    worst_pos = worst_vel = 0.0
    if len(pos_rows):
        u = np.zeros(len(model.input_names))
        for tk, yk, ypk in zip(t, y, yp):
            r = backend.residual(tk, yk, ypk, p, inputs(tk, u))
            worst_pos = max(worst_pos, float(np.max(np.abs(r[pos_rows]))))
            worst_vel = max(worst_vel, float(np.max(np.abs(r[vel_rows]))))
    return {"position_m": worst_pos, "velocity": worst_vel}
