"""The runtime's commands (dispatched by :mod:`dualsteer.cli`):

    dualsteer simulate SCENARIO [--params FILE] [--backend numba|casadi] [--out DIR] [--force]
                       [--max-wall-time S] [--min-step-ratio R]
    dualsteer plot RUN_DIR [RUN_DIR ...] [--channels NAME ...] [--out DIR]
    dualsteer animate RUN_DIR -o FILE.html|FILE.mp4|FILE.gif [--fps F] [--start T] [--end T]
    dualsteer describe MODEL [--out FILE.md] [--sparsity FILE.png] [--check FILE.md]
"""
from __future__ import annotations

import argparse
import sys
from contextlib import nullcontext
from pathlib import Path

from .errors import InputError

EXIT_BAD_INPUT = 2
EXIT_SOLVER_FAILED = 1
FORCE_HELP = ("write into a folder that holds other files: they are kept (never replaced), and the folder "
              "is marked shared; without --force only a new or empty folder or an earlier output folder of "
              "the same command (replaced as a whole) is written; never the output folder of another "
              "command or a folder holding one of the command's input files")


def _bad_input(exc: Exception) -> int:
    print(f"dualsteer: error: {exc}", file=sys.stderr)
    return EXIT_BAD_INPUT


def prepare_simulate(args):
    """Everything ``simulate`` checks before it runs: the scenario and parameter
    files, the output folder (with the inputs it must not hold), the solver
    overrides; returns (scenario, parameter set, output folder) or raises InputError."""
    from .files import load_parameters, load_scenario
    from .model import Model
    from .simulation import default_parameters

    scenario = load_scenario(args.scenario)
    model = Model.load(scenario.model)
    params = load_parameters(args.params or scenario.params or default_parameters(model), model)
    return scenario, params, simulate_output(args, scenario, [*scenario.files(), *params.files()])


def simulate_output(args, scenario, inputs) -> Path:
    """``simulate``'s output folder (``--out``, else results/<scenario name>), checked
    before the run (``--force``; it must not hold the ``inputs`` files), and the
    solver overrides (``--max-wall-time``, ``--min-step-ratio``) set on ``scenario``;
    raises InputError."""
    from .files import check_output_folder
    out = Path(args.out) if args.out else Path("results") / scenario.name
    check_output_folder(out, force=args.force, kind="simulate", inputs=inputs)      # before the run, not after it
    if args.max_wall_time is not None:
        scenario.solver.max_wall_time = args.max_wall_time
    if args.min_step_ratio is not None:
        scenario.solver.min_step_ratio = args.min_step_ratio
    return out


def _simulate(args) -> int:
    from .model import Model
    from .simulation import simulate
    from .solvers import InitialConditionError
    from .viewing import PlotProcess

    try:
        scenario, params, out = prepare_simulate(args)
    except InputError as exc:
        return _bad_input(exc)
    model = Model.load(scenario.model)
    # the plots' process imports matplotlib and makes the figures on the other core while this one integrates
    with PlotProcess(model) if not args.no_plots else nullcontext() as renderer:
        try:
            if args.backend == "numba" and not model.numba_is_compiled():
                print(f"compiling the numba code of model {model.name} (first use only, 15-30 s) ...",
                      file=sys.stderr)
            result = simulate(scenario, params=params, backend=args.backend, progress=not args.quiet)
        except InputError as exc:
            return _bad_input(exc)
        except InitialConditionError as exc:
            print(f"dualsteer: error: initial conditions: {exc}", file=sys.stderr)
            return EXIT_BAD_INPUT
        try:
            result.write(out, plots=not args.no_plots, force=args.force, renderer=renderer)
        except InputError as exc:
            return _bad_input(exc)
    s = result.stats
    rtf = s.get("real_time_factor")
    print(f"{scenario.name}: {result.t[-1]:.2f} s simulated on {args.backend} in {s['wall_time']:.2f} s "
          f"({rtf:.1f}x real time, {s['steps']} steps); largest loop-closure residual "
          f"{result.constraint_residual['position_m']:.1e} m")
    if not result.complete and result.failure.get("kind") == "event":       # e.g. tipped over
        print(f"dualsteer: {result.failure['cause']}; results up to then are in {out} "
              "(summary.json: status incomplete, tip_over)", file=sys.stderr)
        return EXIT_SOLVER_FAILED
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
    from .files import load_run
    from .viewing import plots

    try:
        runs = [load_run(d) for d in args.runs]
    except InputError as exc:
        return _bad_input(exc)
    if args.out:
        out = Path(args.out)
    elif len(runs) == 1:
        out = runs[0].path
    else:
        out = Path("results") / ("compare-" + "-".join(r.path.name for r in runs))
    try:
        figures = plots.figures(runs, args.channels)
    except KeyError as exc:
        print(f"dualsteer: error: --channels: {exc.args[0]}", file=sys.stderr)
        return EXIT_BAD_INPUT
    for path in figures.save(out):
        print(path)
    return 0


def _animate(args) -> int:
    from .files import load_run
    from .viewing import animate

    try:
        run = load_run(args.run)
        anim = animate(run, fps=args.fps, start=args.start, end=args.end)
        path = anim.save(args.output, width=args.width, height=args.height)
    except InputError as exc:
        return _bad_input(exc)
    print(f"{path} ({anim.n_frames} frames, {anim.scene['t'][0]:.2f} to {anim.scene['t'][-1]:.2f} s)")
    return 0


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not 0 < value < float("inf"):
        raise argparse.ArgumentTypeError(f"must be > 0 (and finite), got {text}")
    return value


def _fraction(text: str) -> float:
    value = _positive(text)
    if value >= 1:
        raise argparse.ArgumentTypeError(f"must be < 1, got {text}")
    return value


def _simulate_arguments(sim: argparse.ArgumentParser) -> None:
    sim.add_argument("scenario", help="scenario file (TOML), e.g. scenarios/figure8.toml, or the name "
                                      "of a bundled scenario (figure8, headland_turn, toy_lift)")
    sim.add_argument("--params", help="parameter file (TOML) or bundled set (vega85); default: the "
                                      "scenario's, else the model's")
    sim.add_argument("--backend", choices=("numba", "casadi"), default="numba")
    sim.add_argument("--out", help="output folder (default: results/<scenario name>): new, empty or "
                                   "an earlier output folder of simulate (replaced as a whole)")
    sim.add_argument("--force", action="store_true", help=FORCE_HELP)
    sim.add_argument("--max-wall-time", type=_positive, metavar="S",
                     help="fail the run after S seconds of wall-clock time (default: the scenario's "
                          "solver.max_wall_time, else 3600)")
    sim.add_argument("--min-step-ratio", type=_fraction, metavar="R",
                     help="fail the run when its steps shrink below R x min(max_step, output "
                          "interval), less for tight tolerances (default: the scenario's "
                          "solver.min_step_ratio, else 5e-4; docs/errors.md)")
    sim.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    sim.add_argument("--quiet", action="store_true", help="no progress bar")


def _plot_arguments(plot: argparse.ArgumentParser) -> None:
    plot.add_argument("runs", nargs="+", metavar="RUN_DIR", help="run folder(s) written by simulate")
    plot.add_argument("--channels", nargs="+", metavar="NAME",
                      help="plot these trajectory.csv columns instead of the standard figures")
    plot.add_argument("--out", help="folder for the PNGs (default: the run folder; for several runs "
                                    "results/compare-<names>)")


def _animate_arguments(anim: argparse.ArgumentParser) -> None:
    anim.add_argument("run", metavar="RUN_DIR", help="run folder written by simulate")
    anim.add_argument("-o", "--output", required=True, help="output file: .html, .mp4 or .gif")
    anim.add_argument("--fps", type=_positive, default=20.0, help="frames per second of simulated time "
                      "(default 20; the run's output rate is the most there is)")
    anim.add_argument("--start", type=float, default=0.0, help="first time shown [s]")
    anim.add_argument("--end", type=float, default=None, help="last time shown [s] (default: the end)")
    anim.add_argument("--width", type=int, default=800, help="MP4/GIF width [px]")
    anim.add_argument("--height", type=int, default=600, help="MP4/GIF height [px]")


def _describe_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("model", help="a generated model, e.g. tractor, toy (`dualsteer describe` of any of "
                                      "generated/)")
    parser.add_argument("--out", metavar="FILE", help="write the Markdown to FILE (default: print it)")
    parser.add_argument("--sparsity", metavar="FILE.png",
                        help="also draw the sparsity of the iteration matrix as a PNG picture")
    parser.add_argument("--check", metavar="FILE",
                        help="write nothing; exit 1 when FILE differs from what describe writes "
                             "(docs/equations.md: `dualsteer describe tractor --check docs/equations.md`)")


def prepare_describe(args):
    """The model's description and the checked output files (raises InputError)."""
    from .files import check_output_file
    from .model import Model

    description = Model.load(args.model).describe()
    if args.out is not None:
        check_output_file(args.out, what="--out")
    if args.sparsity is not None:
        if not str(args.sparsity).lower().endswith(".png"):
            raise InputError(f"{args.sparsity}: --sparsity: a .png file, got another name")
        check_output_file(args.sparsity, what="--sparsity")
    if args.check is not None and not Path(args.check).is_file():
        raise InputError(f"{args.check}: --check: not an existing file")
    return description


def _describe(args) -> int:
    from .files import write_output_file

    try:
        description = prepare_describe(args)
        text = description.to_markdown()
        if args.check is not None:
            try:
                same = Path(args.check).read_text() == text
            except (OSError, UnicodeDecodeError) as exc:
                raise InputError(f"{args.check}: --check: cannot read it ({exc})") from None
            if not same:
                print(f"{args.check} is stale: run `dualsteer describe {args.model} --out {args.check}`",
                      file=sys.stderr)
                return 1
            print(f"{args.check} is up to date")
            return 0
        if args.sparsity is not None:
            print(_write_bytes(Path(args.sparsity), description.sparsity_png()))
        if args.out is None:
            print(text, end="")                 # the same bytes as --out writes
        else:
            print(write_output_file(args.out, text, what="--out"))
    except InputError as exc:
        return _bad_input(exc)
    return 0


def _write_bytes(path: Path, data: bytes) -> Path:
    """A binary output file all or nothing (its name checked before)."""
    import os

    from .files import OutputFolderError
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_bytes(data)
        os.replace(tmp, path)
    except OSError as exc:
        raise OutputFolderError(f"{path}: --sparsity: cannot write it ({exc.strerror or exc})") from None
    return path


def _prepare_runs(args):
    from .files import load_run
    return [load_run(d) for d in ([args.run] if hasattr(args, "run") else args.runs)]


COMMANDS = {"simulate": (_simulate_arguments, _simulate, prepare_simulate),
            "plot": (_plot_arguments, _plot, _prepare_runs),
            "animate": (_animate_arguments, _animate, _prepare_runs),
            "describe": (_describe_arguments, _describe, prepare_describe)}


def add_arguments(command: str, parser: argparse.ArgumentParser) -> None:
    COMMANDS[command][0](parser)


def run(command: str, args: argparse.Namespace) -> int:
    return COMMANDS[command][1](args)


def prepare(command: str, args: argparse.Namespace):
    """The checks of ``command`` before its work starts (raises InputError)."""
    return COMMANDS[command][2](args)
