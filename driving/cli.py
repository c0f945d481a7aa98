"""``dualsteer simulate`` for every scenario (dispatched by :mod:`dualsteer.cli`):
a scenario by path (``[path]`` or ``[vineyard]``, docs/driving.md) runs with
the driver closing the loop (:mod:`.run`); any other scenario is the runtime's
(``dualsteer.runtime.cli``), unchanged.  The options, the checks before the
run, the exit codes and the output folder rules are the runtime's."""
from __future__ import annotations

import argparse
import sys
from contextlib import nullcontext

from dualsteer.runtime import cli as runtime_cli
from dualsteer.runtime.errors import InputError

__all__ = ["add_arguments", "run", "prepare"]


def _driven(args) -> bool:
    from .detect import is_driven
    return is_driven(args.scenario)


def prepare_driven(args):
    """The checks before a run by path: the scenario (its path against the
    vehicle too), the parameter set, the output folder; returns (driven
    scenario, parameter set, output folder) or raises InputError."""
    from dualsteer.runtime.files import load_parameters
    from dualsteer.runtime.model import Model
    from dualsteer.runtime.simulation import default_parameters

    from .drive import check_drivable, check_drive
    from .geometry import Geometry
    from .scenario import check_feasible, load_driven_scenario

    driven = load_driven_scenario(args.scenario)
    scenario = driven.scenario
    model = Model.load(scenario.model)
    params = load_parameters(args.params or scenario.params or default_parameters(model), model)
    drive = check_drivable(driven, model)
    geometry = Geometry.of(params)
    check_drive(driven, check_feasible(driven, geometry, model), drive, params, geometry)
    return driven, params, runtime_cli.simulate_output(args, scenario, [*driven.files(), *params.files()])


def _simulate_driven(args) -> int:
    from dualsteer.runtime.model import Model
    from dualsteer.runtime.solvers import InitialConditionError
    from dualsteer.runtime.viewing import PlotProcess

    from .run import simulate_driven

    try:
        driven, params, out = prepare_driven(args)
    except InputError as exc:
        return runtime_cli._bad_input(exc)
    with PlotProcess() if not args.no_plots else nullcontext() as renderer:
        try:
            model = Model.load(driven.scenario.model)
            if args.backend == "numba" and not model.numba_is_compiled():
                print(f"compiling the numba code of model {model.name} (first use only, 15-30 s) ...",
                      file=sys.stderr)
            result = simulate_driven(driven, params, backend=args.backend)
        except InputError as exc:
            return runtime_cli._bad_input(exc)
        except InitialConditionError as exc:
            print(f"dualsteer: error: initial conditions: {exc}", file=sys.stderr)
            return runtime_cli.EXIT_BAD_INPUT
        try:
            result.write(out, plots=not args.no_plots, force=args.force, renderer=renderer)
        except InputError as exc:
            return runtime_cli._bad_input(exc)
    s, d = result.stats, result.driving
    f = d["final"]
    print(f"{driven.name}: {result.t[-1]:.2f} s driven on {args.backend} in {s['wall_time']:.2f} s "
          f"({s['real_time_factor']:.1f}x real time, {s['steps']} steps, driver at {d['controller_rate_hz']:g} Hz, "
          f"{d['method']}); path error: largest {d['max_abs_lateral_error_m']:.3f} m, at the end "
          f"{f['lateral_error_m']:+.3f} m and {f['heading_error_rad']:+.4f} rad, speed {f['speed_error_m_s']:+.3f} m/s")
    if not result.complete:
        fail = result.failure
        states = ", ".join(f"{o['state']} = {o['value']:.4g}" for o in fail.get("states", []))
        print(f"dualsteer: run stopped at t = {fail['time']:.4f} s: {fail['cause']}"
              f"{f' (fastest-changing states: {states})' if states else ''}; results up to then are in {out} "
              f"(summary.json: status incomplete)", file=sys.stderr)
        return runtime_cli.EXIT_SOLVER_FAILED
    print(f"results in {out.resolve()}")
    return 0


def add_arguments(command: str, parser: argparse.ArgumentParser) -> None:
    runtime_cli.add_arguments(command, parser)


def run(command: str, args: argparse.Namespace) -> int:
    if command == "simulate" and _driven(args):
        return _simulate_driven(args)
    return runtime_cli.run(command, args)


def prepare(command: str, args: argparse.Namespace):
    """The checks of ``command`` before its work starts (raises InputError)."""
    if command == "simulate" and _driven(args):
        return prepare_driven(args)
    return runtime_cli.prepare(command, args)
