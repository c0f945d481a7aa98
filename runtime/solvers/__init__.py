"""Solving a generated model (``dualsteer.runtime.solvers``): one problem/solver
layer over both backends.  Code outside this room uses only the names below.

Prepare, solve::

    from dualsteer.runtime.solvers import prepare, solver
    problem = prepare(model, params, scenario, backend="numba")   # p, inputs, consistent (t0, y0, y0')
    solution = solver("numba").solve(problem)                     # or "casadi"; times=, events=, ...
    solution.t, solution.y, solution.outputs(), solution.statistics, solution.failure

* :func:`prepare` -> :class:`Problem`: the parameter vector, the inputs (input
  profiles), a consistent initial state (settled or not, as the scenario
  says), output times, breakpoints and solver options; the one place the
  start of a run is computed.  Raises :class:`InitialConditionError`.
* :func:`solver` -> a :class:`Solver`: ``"numba"`` (SUNDIALS IDA via
  scikit-sundae on the numba residual) or ``"casadi"`` (SUNDIALS IDAS via
  CasADi on compiled C); :func:`solve` picks the problem's backend.
  ``solve(problem, times=None, sensitivities=None, events=(),
  step_callback=None, progress=None)`` -> :class:`Solution`.
* :class:`Solution`: ``t``, ``y``, ``yp``, ``outputs()`` (on demand),
  ``constraint_residuals()``, ``statistics`` (:class:`Statistics`: steps,
  residual and Jacobian evaluations, error-test failures where known, wall
  time, solver and engine; ``as_dict()`` is summary.json's ``solver``),
  ``failure`` (:class:`Failure`: time, cause, :class:`FailureKind`, the
  fastest-changing states; None when complete), ``events`` and ``event``
  (:class:`EventHit`), ``sensitivities`` (:class:`SensitivityResult`).
  A solver failure never raises; a Ctrl-C (``Interrupted``) always does.
* Events, on both backends alike: :class:`Event` (a function of (t, y, y',
  outputs) crossing zero, detected at the output times and located by
  bisection on re-integrations of the interval), :class:`TimeEvent` (instants
  reached exactly).  A terminal one ends the solution there (a failure of
  kind ``event``).
* Restart: ``problem.restarted(solution, at=t, inputs={...})`` (or
  ``problem.starting_from(t, y, inputs=...)``): the same problem from that
  state with changed inputs, its algebraic states and y' made consistent again.
  Many short restarts (a filter's or a closed loop's samples):
  ``solver("numba", persistent=True)`` keeps one IDA object and re-initialises
  it in place at each problem's start (the fresh solve's result; no new IDA
  object, about a millisecond, per restart); ``first_step=`` [s] sets IDA's
  first step at each start.  ``solver("trbdf2", step=h, keep_matrix=True)``:
  fixed-step TR-BDF2 on the numba residual (:mod:`.trbdf2`; no error control,
  second order, L-stable; one compiled call per output interval; IDA takes an
  interval where its Newton iteration fails), for short restarts whose local
  error the caller bounds (the filter's predictions); ``supply_matrix(problem,
  F_y, F_y')`` gives its next solve's Newton matrix from a caller's Jacobians.
* Sensitivities (IDAS only): ``solver("casadi").solve(problem,
  sensitivities=Sensitivities(parameters=D, initial_state=S))`` - to
  directions in parameter space and to the initial differential state.
* The pieces a study builds its own equilibria from: :func:`backend`
  (residual, iteration matrix, outputs by numba or CasADi),
  :func:`initial_guess` and :func:`consistent` (the consistent-initialisation
  step), :class:`InitialState`; tolerances (:func:`absolute_tolerances`,
  :func:`state_tolerances`); :func:`semi_explicit_dae` and
  :func:`with_profiles` (the CasADi/IDAS form).
"""
from dualsteer._exports import lazy_exports

_API = {
    "prepare": ".problem", "Problem": ".problem",
    "solver": ".interface", "solve": ".interface", "Solver": ".interface", "IdaSolver": ".interface",
    "FixedStepSolver": ".interface",
    "IdasSolver": ".interface", "SolverOptionError": ".interface",
    "Solution": ".solution", "Statistics": ".solution", "Failure": ".solution", "FailureKind": ".solution",
    "EventHit": ".solution", "constraint_residuals": ".solution",
    "Event": ".events", "TimeEvent": ".events",
    "Sensitivities": ".sensitivities", "SensitivityResult": ".sensitivities",
    "sensitivity_library_compiled": ".sensitivities",
    "Step": ".ida",
    "backend": ".backends", "NumbaBackend": ".backends", "CasadiBackend": ".backends",
    "initial_guess": ".initial", "consistent": ".initial", "InitialState": ".initial",
    "InitialConditionError": ".initial", "settle_system": (".initial", "_settle_system"),
    "c_compiler": (".casadi_c", "compiler"),
    "absolute_tolerances": ".budget", "state_tolerances": ".budget", "STALL_WINDOW": ".budget",
    "semi_explicit_dae": ".semi_explicit", "with_profiles": ".semi_explicit",
}
__getattr__, __dir__ = lazy_exports(__name__, _API)
__all__ = sorted(_API)
