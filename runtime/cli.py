"""The ``dualsteer`` command line.

    dualsteer derive [--check] [--model NAME]        regenerate generated/ (needs SymPy)
    dualsteer simulate SCENARIO [--params FILE] [--backend numba|casadi] [--out DIR]
    dualsteer plot RUN_DIR [RUN_DIR ...] [--channels NAME ...] [--out DIR]
    dualsteer animate RUN_DIR -o FILE.html|FILE.mp4|FILE.gif [--fps F] [--start T] [--end T]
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


def _plot(args) -> int:
    from . import plots
    from .run import RunError, load_run

    try:
        runs = [load_run(d) for d in args.runs]
    except RunError as exc:
        print(f"dualsteer: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    if args.out:
        out = Path(args.out)
    elif len(runs) == 1:
        out = runs[0].path
    else:
        out = Path("results") / ("compare-" + "-".join(r.path.name for r in runs))
    if args.channels:
        try:
            fig = plots.channels(runs, args.channels)
        except KeyError as exc:
            print(f"dualsteer: error: --channels: {exc.args[0]}", file=sys.stderr)
            return EXIT_BAD_INPUT
        out.mkdir(parents=True, exist_ok=True)
        made = [plots.save(fig, out / ("channels-" + "-".join(args.channels) + ".png"))]
    else:
        out.mkdir(parents=True, exist_ok=True)
        made = plots.standard_plots(runs, out)
    for path in made:
        print(path)
    return 0


def _animate(args) -> int:
    from .animation import AnimationError, animate
    from .run import RunError, load_run
    from .scene import SceneError

    try:
        run = load_run(args.run)
        anim = animate(run, fps=args.fps, start=args.start, end=args.end)
        path = anim.save(args.output, width=args.width, height=args.height)
    except (RunError, AnimationError, SceneError) as exc:
        print(f"dualsteer: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(f"{path} ({anim.n_frames} frames, {anim.scene['t'][0]:.2f} to {anim.scene['t'][-1]:.2f} s)")
    return 0


def _positive(text: str) -> float:
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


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
    plot = sub.add_parser("plot", help="plot one run, or overlay several (PNG files)")
    plot.add_argument("runs", nargs="+", metavar="RUN_DIR", help="run folder(s) written by simulate")
    plot.add_argument("--channels", nargs="+", metavar="NAME",
                      help="plot these trajectory.csv columns instead of the standard figures")
    plot.add_argument("--out", help="folder for the PNGs (default: the run folder; for several runs "
                                    "results/compare-<names>)")
    anim = sub.add_parser("animate", help="3D animation of a run: HTML player, MP4 or GIF")
    anim.add_argument("run", metavar="RUN_DIR", help="run folder written by simulate")
    anim.add_argument("-o", "--output", required=True, help="output file: .html, .mp4 or .gif")
    anim.add_argument("--fps", type=_positive, default=20.0, help="frames per second of simulated time "
                      "(default 20; the run's output rate is the most there is)")
    anim.add_argument("--start", type=float, default=0.0, help="first time shown [s]")
    anim.add_argument("--end", type=float, default=None, help="last time shown [s] (default: the end)")
    anim.add_argument("--width", type=int, default=800, help="MP4/GIF width [px]")
    anim.add_argument("--height", type=int, default=600, help="MP4/GIF height [px]")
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
    if args.command == "plot":
        return _plot(args)
    if args.command == "animate":
        return _animate(args)
    return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
