"""The start of a run, computed in one place: :func:`prepare` makes a
:class:`Problem` (the model and its evaluation backend, the parameter vector,
the inputs as profiles, a consistent initial state, output times,
breakpoints, solver options), and a problem re-starts from any state of a
solution with changed inputs (:meth:`Problem.restarted`,
:meth:`Problem.starting_from`)."""
from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from ..files import (
    Initial,
    PackedInputs,
    ParameterSet,
    Profile,
    Scenario,
    SolverOptions,
    load_parameters,
)
from ..model import Model
from . import initial as ic
from .backends import backend as make_backend
from .budget import absolute_tolerances


@dataclass(eq=False)
class Problem:
    """What a solver integrates: F(t, y, y', p, u(t)) = 0 from a consistent
    (t0, y0, y0') over output ``times`` (times[0] = t0).

    ``backend`` evaluates the residual, iteration matrix and output channels
    (the consistent initial state, the outputs of a solution, the events);
    ``profiles`` are the model's inputs in its order; ``params`` and ``start``
    (the scenario's initial block, or None when the state was given) are kept
    for the initial state's derivatives (sensitivities); ``initial`` says how
    the consistent state was found, ``initial_time`` [s] how long it took."""

    model: Model
    backend: object
    p: np.ndarray
    profiles: tuple[Profile, ...]
    t0: float
    y0: np.ndarray
    yp0: np.ndarray
    times: np.ndarray
    breakpoints: tuple[float, ...]
    options: SolverOptions
    params: ParameterSet | None = None
    start: Initial | None = None
    settle: bool = False
    initial: ic.InitialState | None = None
    initial_time: float = 0.0
    scenario: Scenario | None = field(default=None, repr=False)

    def __repr__(self) -> str:
        return (f"Problem(model {self.model.name!r} on {self.backend.name}, t0 = {self.t0:g} s, "
                f"{len(self.times)} output times to {self.times[-1]:g} s)")

    @cached_property
    def packed(self) -> PackedInputs:
        """The profiles as arrays for the numba kernel (the IDA residual)."""
        return PackedInputs.pack(list(self.profiles))

    def inputs(self, t: float, out: np.ndarray | None = None) -> np.ndarray:
        """The model inputs u(t)."""
        out = np.zeros(len(self.profiles)) if out is None else out
        return self.packed.evaluate(float(t), out)

    def output_times(self, times=None) -> np.ndarray:
        """``times`` (default: the problem's), which must start at t0 and increase."""
        times = self.times if times is None else np.asarray(times, dtype=float)
        if len(times) < 2 or abs(times[0] - self.t0) > 1e-12 * max(1.0, abs(self.t0)) or np.any(np.diff(times) <= 0):
            raise ValueError(f"output times: at least two, increasing from t0 = {self.t0:g} s, got "
                             f"{np.array2string(np.asarray(times)[:4])}{' ...' if len(times) > 4 else ''}")
        return times

    def with_inputs(self, inputs) -> tuple[Profile, ...]:
        """The profiles with ``inputs`` (a mapping name -> profile or number) replaced."""
        if inputs is None:
            return self.profiles
        return _profiles(self.model, inputs, self.profiles)

    def starting_from(self, t0: float, y, yp=None, *, inputs=None, times=None) -> Problem:
        """The problem from state ``y`` at ``t0`` (a shooting segment, a
        controller's next sample) with ``inputs`` changed (name -> profile or
        number).  Without ``yp`` the differential states of ``y`` are kept and
        the algebraic states and y' made consistent for the inputs at t0, to a
        thousandth of the solver's tolerances (a
        :class:`~dualsteer.runtime.solvers.initial.InitialConditionError` if
        there is no such state); with ``yp`` (y, yp) is taken as consistent.
        ``times``: the output times (default: the problem's after t0, with t0
        first)."""
        t0 = float(t0)
        profiles = self.with_inputs(inputs)
        if times is None:
            later = self.times[self.times > t0 + 1e-12 * max(1.0, abs(t0))]
            times = np.concatenate([[t0], later])
        problem = replace(self, profiles=profiles, t0=t0, times=np.asarray(times, dtype=float), start=None,
                          settle=False, initial=None, initial_time=0.0)
        if inputs is not None:                       # the new profiles' breakpoints
            problem.breakpoints = _breakpoints(profiles, None, t0)
        y = np.array(y, dtype=float)
        if yp is None:
            u0 = problem.inputs(t0)
            tic = time.perf_counter()
            tolerance = (self.options.rtol, absolute_tolerances(self.model, self.options))
            state = ic.consistent(self.model, self.backend, self.p, u0, t0, y, settle=False, tolerance=tolerance)
            problem.y0, problem.yp0, problem.initial = state.y, state.yp, state
            problem.initial_time = time.perf_counter() - tic
        else:
            problem.y0, problem.yp0 = y, np.array(yp, dtype=float)
        return problem

    def restarted(self, solution, at: float | None = None, *, inputs=None, times=None) -> Problem:
        """The problem re-started from ``solution``'s point at time ``at``
        (default: its last) with ``inputs`` changed: :meth:`starting_from` that
        state (its algebraic states and y' made consistent again)."""
        k = solution.index(at)
        return self.starting_from(float(solution.t[k]), solution.y[k], inputs=inputs, times=times)


def _profiles(model: Model, inputs, base=None) -> tuple[Profile, ...]:
    """Profiles in the model's input order from a mapping (name -> profile or
    number; the others from ``base``, else 0), a sequence or an array (one per input)."""
    names = model.input_names

    def as_profile(v) -> Profile:
        return v if isinstance(v, Profile) else Profile.constant(float(v))

    if isinstance(inputs, Mapping):
        unknown = sorted(set(inputs) - set(names))
        if unknown:
            raise KeyError(f"inputs: {unknown[0]!r} is not an input of model {model.name} "
                           f"(allowed: {', '.join(names)})")
        start = list(base) if base is not None else [Profile.constant(0.0)] * len(names)
        return tuple(as_profile(inputs[n]) if n in inputs else start[i] for i, n in enumerate(names))
    values = list(inputs) if isinstance(inputs, (Sequence, np.ndarray)) else None
    if values is None or len(values) != len(names):
        raise ValueError(f"inputs: one per input of model {model.name} ({', '.join(names)}), got {inputs!r}")
    return tuple(as_profile(v) for v in values)


def _breakpoints(profiles, scenario: Scenario | None, t0: float) -> tuple[float, ...]:
    """Where the integrators stop: the scenario's breakpoints (inside its
    duration), or every breakpoint of the profiles after t0."""
    if scenario is not None and t0 == 0.0:
        return tuple(scenario.breakpoints())
    return tuple(sorted({b for p in profiles for b in p.breakpoints() if b > t0}))


def prepare(model, params, source=None, *, backend="numba", initial=None, times=None,
            options: SolverOptions | None = None, t0: float = 0.0) -> Problem:
    """The problem of a run.

    ``model``: a :class:`Model` or its name (None: the scenario's).
    ``params``: a :class:`ParameterSet` (validated again for ``model`` if it
    is another model of the family) or a parameter file.  ``source``: a
    :class:`Scenario` (its inputs, initial block, output times, solver
    options), or the inputs alone: a mapping name -> profile or number (the
    others 0), a sequence or array with one per input, None for all 0.
    ``backend``: ``"numba"``, ``"casadi"`` or a backend object: what evaluates
    the model for the initial state, the outputs and the events (any solver
    integrates the problem).  ``initial``: None (the scenario's initial block,
    else :class:`Initial` defaults), an :class:`Initial`, a state vector (its
    differential states kept, the rest made consistent, no settling) or a pair
    (y, yp) taken as consistent.  ``times``: output times (default: the
    scenario's; without a scenario they are given to the solve).  ``options``:
    solver options (default: the scenario's, else the defaults).

    Raises :class:`~dualsteer.runtime.solvers.initial.InitialConditionError`
    when there is no consistent initial state."""
    scenario = source if isinstance(source, Scenario) else None
    if model is None:
        if scenario is None:
            raise ValueError("prepare: a model, or a scenario to take it from")
        model = scenario.model
    model = model if isinstance(model, Model) else Model.load(model)
    params = params.for_model(model) if isinstance(params, ParameterSet) else load_parameters(params, model)
    be = make_backend(model, backend) if isinstance(backend, str) else backend
    if scenario is not None:
        profiles = tuple(scenario.inputs[name] for name in model.input_names)
        times = scenario.output_times() if times is None else times
        options = scenario.solver if options is None else options
        initial = scenario.initial if initial is None else initial
    else:
        profiles = _profiles(model, {} if source is None else source)
    times = np.array([t0]) if times is None else np.asarray(times, dtype=float)
    problem = Problem(model, be, params.vector(), profiles, float(t0), None, None, times,
                      _breakpoints(profiles, scenario, float(t0)), options or SolverOptions(), params,
                      scenario=scenario)
    if isinstance(initial, tuple):
        y, yp = initial
        problem.y0, problem.yp0 = np.array(y, dtype=float), np.array(yp, dtype=float)
        return problem
    u0 = problem.inputs(t0)
    tic = time.perf_counter()
    if initial is None or isinstance(initial, Initial):
        start = initial or Initial()
        y_guess = ic.initial_guess(model, params, start)
        problem.start, problem.settle = start, start.settle
    else:
        y_guess = np.array(initial, dtype=float)
    state = ic.consistent(model, be, problem.p, u0, float(t0), y_guess, settle=problem.settle)
    problem.y0, problem.yp0, problem.initial = state.y, state.yp, state
    problem.initial_time = time.perf_counter() - tic
    return problem
