"""The calibration commands (dispatched by :mod:`dualsteer.cli`):

    dualsteer sensitivity SCENARIO --wrt KEY [KEY+TIED ...] [--params FILE] [--out DIR] [--force]
    dualsteer identifiability SCENARIO [SCENARIO ...] --wrt KEY ... [--sensors FILE] [--params FILE]
                              [--out FILE.md]
    dualsteer measure RUN_DIR [--sensors FILE] [--out DIR] [--force]
    dualsteer calibrate CALIB.toml [--out DIR] [--force]

Each command checks all of its input (files, options, the output folder) in
its ``prepare_*`` function before any long work, and then runs.  Exit codes:
0 success, 1 a solver failure or a fit that did not converge or does not
explain the data (nothing that looks like a result is written), 2 bad input,
130 / 143 interrupted (:mod:`dualsteer.cli`).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from dualsteer.runtime.cli import FORCE_HELP
from dualsteer.runtime.errors import InputError, quoted, shown
from dualsteer.runtime.files import check_output_file, check_output_folder, write_output_file

EXIT_BAD_INPUT = 2
EXIT_FAILED = 1


def _error(msg) -> int:
    print(f"dualsteer: error: {msg}", file=sys.stderr)
    return EXIT_BAD_INPUT


def _check_channels(option: str, names, model) -> None:
    for c in names or ():
        if c not in model.output_names and c not in model.state_index:
            raise InputError(f"{option}: {quoted(c)} is not a channel of model {model.name} (outputs and states, "
                             "as in trajectory.csv)")


def prepare_sensitivity(args):
    """(scenario, parameter set, directions, output folder), every input checked."""
    from dualsteer.runtime.files import load_scenario
    from dualsteer.runtime.model import Model

    from .parameters import directions, parse_wrt
    from .sensitivities import _parameters

    scenario = load_scenario(args.scenario)
    model = Model.load(scenario.model)
    params = _parameters(scenario, args.params, model)
    dirs = directions(params, parse_wrt(args.wrt))
    _check_channels("--channels", args.channels, model)
    out = Path(args.out) if args.out else Path("results") / f"{scenario.name}-sensitivity"
    check_output_folder(out, force=args.force, kind="sensitivity",
                        inputs=[*scenario.files(), *params.files()])      # before the run, not after it
    return scenario, params, dirs, out


def _sensitivity(args) -> int:
    from .sensitivities import SimulationFailed, simulate_sensitivities

    try:
        scenario, params, dirs, out = prepare_sensitivity(args)
        sens = simulate_sensitivities(scenario, params, dirs)
        sens.write(out, channels=args.channels, plots=not args.no_plots, force=args.force)
    except InputError as exc:
        return _error(exc)
    except SimulationFailed as exc:
        print(f"dualsteer: solver failed: {exc}; nothing written", file=sys.stderr)
        return EXIT_FAILED
    s = sens.stats
    print(f"{scenario.name}: sensitivities to {len(sens.directions)} parameter(s) in {s['wall_time']:.2f} s "
          f"({s['steps']} steps); {out / 'sensitivity.csv'}")
    return 0


def prepare_identifiability(args):
    """The analysis's inputs checked: scenarios, keys, sensors (their samples per
    scenario), the report file; returns a function that runs it."""
    from dualsteer.runtime.files import load_scenario
    from dualsteer.runtime.model import Model

    from .identifiability import check_relative
    from .parameters import directions, parse_wrt
    from .sensitivities import _parameters
    from .sensors import load_sensors

    scenarios, inputs = [], []
    for name in args.scenarios:
        sc = load_scenario(name)
        model = Model.load(sc.model)
        params = _parameters(sc, args.params, model)
        directions(params, parse_wrt(args.wrt))
        load_sensors(args.sensors, model).check_samples(0.0, sc.duration, f"scenario {sc.name}")
        scenarios.append(sc)
        inputs += sc.files() + params.files()
    check_relative("--max-relative", args.max_relative)
    if args.out:
        check_output_file(args.out, inputs + ([Path(args.sensors)] if args.sensors else []), "--out")
    return scenarios


def _identifiability(args) -> int:
    from .identifiability import identifiability
    from .parameters import parse_wrt
    from .sensitivities import SimulationFailed

    try:
        scenarios = prepare_identifiability(args)
        result = identifiability(scenarios, parse_wrt(args.wrt), sensors=args.sensors, params=args.params,
                                 max_relative=args.max_relative)
        text = result.report()
        if args.out:
            write_output_file(args.out, "# Identifiability\n\n" + text, what="--out")
    except InputError as exc:
        return _error(exc)
    except SimulationFailed as exc:
        print(f"dualsteer: solver failed: {exc}", file=sys.stderr)
        return EXIT_FAILED
    print(text, end="")
    return 0


def prepare_measure(args):
    """(run, sensors, scenario or None, output folder), every input checked
    (the sensors' samples over the run before anything is allocated)."""
    from dualsteer.runtime.files import load_run, load_scenario
    from dualsteer.runtime.model import Model

    from .sensors import load_sensors

    run = load_run(args.run)
    model = Model.load(run.model_name)
    sensors = load_sensors(args.sensors, model)
    sensors.check_samples(float(run.t[0]), float(run.t[-1]), f"the run {args.run}")
    scenario = None
    source = run.summary.get("scenario")
    if isinstance(source, str) and source:
        try:
            scenario = load_scenario(source)
        except InputError:
            scenario = None           # the run's scenario moved: input channels cannot be measured
    out = Path(args.out) if args.out else Path(args.run) / "measured"
    check_output_folder(out, force=args.force, kind="measure",
                        inputs=[Path(args.run)] + ([sensors.path] if args.sensors else []))
    return run, sensors, scenario, out


def _measure(args) -> int:
    from .sensors import measure, write_measurement

    try:
        run, sensors, scenario, out = prepare_measure(args)
        m = measure(run, sensors, scenario)
        write_measurement(m, sensors, out, source=str(args.run), force=args.force)
    except InputError as exc:
        return _error(exc)
    print(f"{len(m.channels)} channels from {len(sensors.sensors)} sensors: {out / 'measured.csv'}, "
          f"{out / 'measured.mf4'} (with {out / 'mapping.toml'})")
    return 0


def prepare_calibrate(args):
    """(calibration, output folder): the calibration file and everything it names
    checked (:func:`~.config.load_calibration`), the output folder too."""
    from .config import load_calibration

    cal = load_calibration(args.config)
    out = Path(args.out) if args.out else Path("results") / f"{Path(args.config).stem}-fit"
    check_output_folder(out, force=args.force, kind="calibrate", inputs=cal.files())   # before the fit
    return cal, out


def _calibrate(args) -> int:
    from .fit import FitNotConverged, calibrate

    try:
        cal, out = prepare_calibrate(args)
        fit = calibrate(cal, progress=not args.quiet)
        extra = {}
        if args.coverage:
            from .coverage import coverage
            cov = coverage(cal, args.coverage, truth=fit)
            extra = {"coverage.md": cov.report_md(), "coverage.json": json.dumps(cov.as_dict(), indent=2) + "\n"}
        fit.write(out, force=args.force, extra=extra)
    except InputError as exc:
        return _error(exc)
    except FitNotConverged as exc:
        print(f"dualsteer: error: {exc}; nothing written", file=sys.stderr)
        return EXIT_FAILED
    flagged = [r["key"] for r in fit.table() if not r["identifiable"]]
    print(f"fitted {int(fit.identifiable.sum())} parameter(s) in {len(fit.iterations) - 1} iterations "
          f"({fit.wall_time:.1f} s); " + (f"not identifiable: {', '.join(flagged)}; " if flagged else "")
          + f"{out / 'report.md'}, {out / 'fitted.toml'}, {out / 'fit.json'}")
    if args.coverage:
        print(f"coverage of the 95 % intervals over {cov.n} repeats ({len(cov.failed)} failed): "
              + ", ".join(f"{k} {cov.fraction(k):.0%}" for k in cov.keys if cov.counts(k)[1])
              + f"; {out / 'coverage.md'}")
    return 0


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {shown(text)}") from None
    if not 0 < value < math.inf:
        raise argparse.ArgumentTypeError(f"must be > 0 (and finite), got {shown(text)}")
    return value


def _sensitivity_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="scenario file (TOML) or bundled name (figure8, headland_turn, toy_lift)")
    p.add_argument("--wrt", nargs="+", required=True, metavar="KEY",
                   help="parameter keys (bodies.V2.mass, bodies.V1.cm[0]); tie keys of one unit with + "
                        "(cylinders.P1.friction+cylinders.P2.friction)")
    p.add_argument("--params", help="parameter file (default: the scenario's)")
    p.add_argument("--out", help="output folder (default: results/<scenario>-sensitivity): new, empty or an "
                                 "earlier output folder of sensitivity (replaced as a whole)")
    p.add_argument("--channels", nargs="+", metavar="NAME",
                   help="channels to write and plot (default: every channel in sensitivity.csv, a few key ones "
                        "in the plot)")
    p.add_argument("--no-plots", action="store_true", help="skip sensitivity.png")
    p.add_argument("--force", action="store_true", help=FORCE_HELP)


def _identifiability_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenarios", nargs="+", metavar="SCENARIO", help="one or several scenarios (the tests)")
    p.add_argument("--wrt", nargs="+", required=True, metavar="KEY", help="candidate parameters (as for sensitivity)")
    p.add_argument("--sensors", help="sensor set (TOML; default: the bundled logger of the model family)")
    p.add_argument("--params", help="parameter file (default: each scenario's)")
    p.add_argument("--max-relative", type=_positive, default=0.5,
                   help="95 %% half-width (relative) above which a parameter counts as not identifiable")
    p.add_argument("--out", help="also write the report to this Markdown file (written all or nothing; "
                                 "never one of the input files)")


def _measure_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("run", metavar="RUN_DIR", help="run folder written by simulate")
    p.add_argument("--sensors", help="sensor set (TOML; default: the bundled logger of the model family)")
    p.add_argument("--out", help="output folder (default: RUN_DIR/measured): new, empty or an earlier output "
                                 "folder of measure (replaced as a whole)")
    p.add_argument("--force", action="store_true", help=FORCE_HELP)


def _calibrate_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("config", metavar="CALIB.toml", help="calibration file (see docs/calibration.md)")
    p.add_argument("--out", help="output folder (default: results/<config name>-fit): new, empty or an earlier "
                                 "output folder of calibrate (replaced as a whole)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--force", action="store_true", help=FORCE_HELP)
    p.add_argument("--coverage", type=_repeats, default=0, metavar="N",
                   help="also repeat the fit on N synthetic data sets (the fit's estimate + noise of the stated "
                        "levels) and write how often each 95 %% interval contains the truth (coverage.md)")


def _repeats(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number of repeats, got {shown(text)}") from None
    if not 1 <= value <= MAX_REPEATS:
        raise argparse.ArgumentTypeError(f"must be from 1 to {MAX_REPEATS}, got {shown(text)}")
    return value


MAX_REPEATS = 100_000


COMMANDS = {"sensitivity": (_sensitivity_arguments, _sensitivity, prepare_sensitivity),
            "identifiability": (_identifiability_arguments, _identifiability, prepare_identifiability),
            "measure": (_measure_arguments, _measure, prepare_measure),
            "calibrate": (_calibrate_arguments, _calibrate, prepare_calibrate)}


def add_arguments(command: str, parser: argparse.ArgumentParser) -> None:
    COMMANDS[command][0](parser)


def run(command: str, args: argparse.Namespace) -> int:
    return COMMANDS[command][1](args)


def prepare(command: str, args: argparse.Namespace):
    """The checks of ``command`` before its work starts (raises InputError)."""
    return COMMANDS[command][2](args)
