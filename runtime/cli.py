"""The ``dualsteer`` command line.

    dualsteer derive [--check] [--model NAME]        regenerate generated/ (needs SymPy)
    dualsteer simulate SCENARIO [--params FILE] [--backend numba|casadi] [--out DIR]
"""
from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path

EXIT_BAD_INPUT = 2
EXIT_SOLVER_FAILED = 1


def _simulate(args) -> int:
    from .initial import InitialConditionError
    from .model import Model, ModelError
    from .params import ParameterError
    from .scenario import ScenarioError, load_scenario
    from .simulation import simulate

    try:
        scenario = load_scenario(args.scenario)
        out = Path(args.out) if args.out else Path("results") / scenario.name
        model = Model.load(scenario.model)
        if args.backend == "numba" and not model.numba_is_compiled():
            print(f"compiling the numba code of model {model.name} (first use only, about a minute) ...",
                  file=sys.stderr)
        result = simulate(scenario, params=args.params, backend=args.backend, progress=not args.quiet)
    except (ParameterError, ScenarioError, ModelError) as exc:
        print(f"dualsteer: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except InitialConditionError as exc:
        print(f"dualsteer: error: initial conditions: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    result.write(out, plots=not args.no_plots)
    s = result.stats
    rtf = s.get("real_time_factor")
    print(f"{scenario.name}: {result.t[-1]:.2f} s simulated on {args.backend} in {s['wall_time']:.2f} s "
          f"({rtf:.1f}x real time, {s['steps']} steps); largest loop-closure residual "
          f"{result.constraint_residual['position_m']:.1e} m")
    if not result.complete:
        f = result.failure
        states = ", ".join(f"{o['state']} = {o['value']:.4g}" for o in f["states"])
        print(f"dualsteer: solver failed at t = {f['time']:.4f} s: {f['cause']} (fastest-changing "
              f"states: {states}); results up to then are in {out} (summary.json: status incomplete)",
              file=sys.stderr)
        return EXIT_SOLVER_FAILED
    print(f"results in {out.resolve()}")
    return 0


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="dualsteer", description="dualsteer: articulated, "
                                     "dual-steering vehicle simulation")
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("derive", help="regenerate generated/ from derive/ (see dualsteer derive -h)",
                   add_help=False)
    sim = sub.add_parser("simulate", help="run a scenario and write trajectory.csv, summary.json, plots")
    sim.add_argument("scenario", help="scenario file (TOML), e.g. scenarios/figure8.toml")
    sim.add_argument("--params", help="parameter file (TOML); default: the scenario's, else the model's")
    sim.add_argument("--backend", choices=("numba", "casadi"), default="numba")
    sim.add_argument("--out", help="output folder (default: results/<scenario name>)")
    sim.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    sim.add_argument("--quiet", action="store_true", help="no progress bar")
    return parser


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == "derive":
        # derive's options live in derive.cli, imported only here: the runtime
        # commands never import SymPy.
        derive_cli = importlib.import_module("derive.cli")
        parser = argparse.ArgumentParser(prog="dualsteer derive",
                                         description="regenerate generated/ from derive/")
        derive_cli.add_arguments(parser)
        return derive_cli.run(parser.parse_args(argv[1:]))
    args = _parser().parse_args(argv)
    if args.command == "simulate":
        return _simulate(args)
    return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
