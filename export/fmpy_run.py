"""Run an exported FMU in FMPy (an independent importer; ``pip install fmpy``,
in the test extras) with a scenario's inputs and start values, to compare it
with ``dualsteer simulate``.

The inputs go in as the FMI standard's interpolated inputs: at each
communication point the profile's value there (from the right) and, through
``fmi2SetRealInputDerivatives``, the slope to its value at the next point (from
the left), so that the FMU sees the profile linearly interpolated between
communication points; the communication grid includes the profiles'
breakpoints, so steps and table corners fall on communication points.  (FMPy's
own ``simulate_fmu(..., set_input_derivatives=True)`` passes derivatives only
for exactly nine inputs in FMPy 0.3.32, hence this loop on its ``FMU2Slave``.)
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np


@dataclass
class FmuRun:
    t: np.ndarray
    channels: dict[str, np.ndarray]
    complete: bool
    messages: list[tuple[int, str]] = field(default_factory=list)    # (FMI status, text) from the logger
    wall_time: float = 0.0              # [s] of the stepping loop (not loading and instantiating)
    status: int = 0                     # the last doStep's fmi2Status

    def channel(self, name: str) -> np.ndarray:
        return self.channels[name]


def scenario_start_values(scenario) -> dict:
    """The scenario's initial block and solver settings as FMU start values."""
    ini = scenario.initial
    values = {"initial.position[0]": ini.position[0], "initial.position[1]": ini.position[1],
              "initial.heading": ini.heading, "initial.speed": ini.speed, "initial.settle": ini.settle,
              "solver.rtol": scenario.solver.rtol, "solver.atol": scenario.solver.atol,
              "solver.max_step": scenario.solver.max_step, "solver.min_step_ratio": scenario.solver.min_step_ratio}
    if ini.pressure is not None:
        values.update({"initial.pressure": ini.pressure, "initial.tank_pressure": False})
    values.update({f"initial.states.{k}": v for k, v in ini.states.items()})
    return values


def communication_grid(scenario, step: float) -> np.ndarray:
    n = int(round(scenario.duration / step))
    grid = np.linspace(0.0, n * step, n + 1)
    extra = [b for b in scenario.breakpoints() if np.min(np.abs(grid - b)) > 1e-9]
    return np.array(sorted(np.concatenate([grid, extra])))


def run_with_fmpy(fmu_path, scenario, step: float = 0.01, start_values: dict | None = None,
                  outputs: list[str] | None = None, logging: bool = False) -> FmuRun:
    """Simulate ``scenario`` (a loaded Scenario) through the FMU at communication
    step ``step`` [s]; ``start_values``: more (or other) values by variable name
    (e.g. ``{"bodies.V2.mass": 800.0}``); ``outputs``: the output variables to record
    (default: all); ``logging``: the FMU's information messages too (statistics at the end)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi2 import (
        FMU2Slave,
        fmi2Discard,
        fmi2Integer,
        fmi2LastSuccessfulTime,
        fmi2OK,
        fmi2Real,
        fmi2Terminated,
        fmi2True,
        fmi2ValueReference,
    )

    md = read_model_description(str(fmu_path))
    by_name = {v.name: v for v in md.modelVariables}
    outputs = outputs or [v.name for v in md.modelVariables if v.causality == "output"]
    messages: list[tuple[int, str]] = []

    def logger(component, instance, status, category, message):
        messages.append((int(status), message.decode(errors="replace")))

    unzipped = extract(str(fmu_path))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="dualsteer")
    callbacks = _callbacks(logger)
    fmu.instantiate(loggingOn=logging, callbacks=callbacks)
    inputs = [(name, prof) for name, prof in scenario.inputs.items() if name in by_name]
    values = _start_values(scenario, by_name, inputs, start_values)
    driven = [(by_name[n].valueReference, p) for n, p in inputs if by_name[n].causality == "input"]
    vrs = [vr for vr, _ in driven]
    grid = communication_grid(scenario, step)
    try:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        for name, value in values.items():
            var = by_name[name]
            if var.type == "Boolean":
                fmu.setBoolean([var.valueReference], [bool(value)])
            else:
                fmu.setReal([var.valueReference], [float(value)])
        if driven:
            fmu.setReal(vrs, [p.value(grid[0]) for _, p in driven])
        fmu.exitInitializationMode()
    except FMICallException as exc:         # bad values, no initial conditions: the FMU said why
        fmu.freeInstance()
        return FmuRun(np.array([]), {n: np.array([]) for n in outputs}, False, messages, 0.0, int(exc.status))
    out_vrs = [by_name[n].valueReference for n in outputs]
    h_all, now, slopes = _input_steps(driven, grid)
    # preallocated arguments of FMPy's FMI calls
    m, k = len(vrs), len(out_vrs)
    c_vrs, c_values, c_slopes = (fmi2ValueReference * m)(*vrs), (fmi2Real * m)(), (fmi2Real * m)()
    c_orders = (fmi2Integer * m)(*([1] * m))
    c_out_vrs, c_out = (fmi2ValueReference * k)(*out_vrs), (fmi2Real * k)()
    rows = np.empty((len(grid), k))
    fmu.fmi2GetReal(fmu.component, c_out_vrs, k, c_out)
    rows[0] = c_out
    complete, status, reached = True, fmi2OK, len(grid) - 1
    component = fmu.component
    tic = time.perf_counter()
    for i in range(len(grid) - 1):
        if m:
            c_values[:] = now[:, i].tolist()
            c_slopes[:] = slopes[:, i].tolist()
            fmu.fmi2SetReal(component, c_vrs, m, c_values)
            fmu.fmi2SetRealInputDerivatives(component, c_vrs, m, c_orders, c_slopes)
        try:
            fmu.fmi2DoStep(component, grid[i], h_all[i], fmi2True)
        except FMICallException as exc:
            status, complete, reached = exc.status, False, i
            if exc.status == fmi2Discard and fmu.getBooleanStatus(fmi2Terminated):
                grid[i + 1] = fmu.getRealStatus(fmi2LastSuccessfulTime)
                fmu.fmi2GetReal(component, c_out_vrs, k, c_out)
                rows[i + 1] = c_out
                reached = i + 1
            break
        fmu.fmi2GetReal(component, c_out_vrs, k, c_out)
        rows[i + 1] = c_out
    wall = time.perf_counter() - tic
    fmu.terminate()
    fmu.freeInstance()
    times, data = grid[:reached + 1], rows[:reached + 1]
    return FmuRun(times, {n: data[:, j] for j, n in enumerate(outputs)}, complete, messages, wall, int(status))


def _start_values(scenario, by_name: dict, inputs: list, start_values: dict | None) -> dict:
    """The FMU's start values by variable name: the scenario's (those the FMU has),
    ``start_values``, the inputs this FMU holds constant (parameters) at their value
    at t = 0, and the ``inputs.<name>`` aliases not given otherwise."""
    values = {k: v for k, v in scenario_start_values(scenario).items() if k in by_name}
    values.update(start_values or {})
    for name, prof in inputs:
        if by_name[name].causality == "parameter":         # an input held constant in this FMU
            values[name] = prof.value(0.0)
    for alias, name in ((f"inputs.{n}", n) for n, _ in list(scenario.inputs.items())):
        if alias in by_name:
            values.setdefault(alias, scenario.inputs[name].value(0.0))
    return values


def _input_steps(driven: list, grid: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The communication steps, and the driven inputs at the start of each and their
    slope over it (one row per input: the value just before the step's end)."""
    h_all = np.diff(grid)
    shape = (len(driven), len(h_all))
    now = np.array([[p.value(a) for a in grid[:-1]] for _, p in driven], dtype=float).reshape(shape)
    ahead = np.array([[p.value(b - 1e-9 * h) for b, h in zip(grid[1:], h_all)] for _, p in driven],
                     dtype=float).reshape(shape)
    return h_all, now, (ahead - now) / (h_all * (1 - 1e-9))


def _callbacks(logger):
    """FMI callbacks whose logger (formatted by FMPy's native proxy) calls ``logger``."""
    from ctypes import byref

    from fmpy import calloc, free
    from fmpy.fmi2 import (
        fmi2CallbackAllocateMemoryTYPE,
        fmi2CallbackFreeMemoryTYPE,
        fmi2CallbackFunctions,
        fmi2CallbackLoggerTYPE,
    )
    from fmpy.logging import addLoggerProxy

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(byref(callbacks))
    return callbacks
