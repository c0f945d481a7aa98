"""The calibration commands (dispatched by :mod:`dualsteer.cli`):

    dualsteer sensitivity SCENARIO --wrt KEY [KEY+TIED ...] [--params FILE] [--out DIR] [--force]
    dualsteer identifiability SCENARIO [SCENARIO ...] --wrt KEY ... [--sensors FILE] [--params FILE]
    dualsteer measure RUN_DIR [--sensors FILE] [--out DIR] [--force]
    dualsteer calibrate CALIB.toml [--out DIR] [--force]

Exit codes: 0 success, 1 a solver failure or a fit that did not converge
(nothing that looks like a result is written), 2 bad input.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from dualsteer.runtime.errors import InputError
from dualsteer.runtime.files import check_output_folder

EXIT_BAD_INPUT = 2
EXIT_FAILED = 1
FORCE_HELP = ("write into a folder that holds other files (an earlier output folder of the same "
              "command is replaced without it)")


def _error(msg) -> int:
    print(f"dualsteer: error: {msg}", file=sys.stderr)
    return EXIT_BAD_INPUT


def _sensitivity(args) -> int:
    from dualsteer.runtime.files import load_scenario

    from .parameters import parse_wrt
    from .sensitivities import SimulationFailed, sensitivity

    try:
        scenario = load_scenario(args.scenario)
        out = Path(args.out) if args.out else Path("results") / f"{scenario.name}-sensitivity"
        check_output_folder(out, force=args.force)          # before the run, not after it
        sens = sensitivity(scenario, parse_wrt(args.wrt), params=args.params)
        if args.channels:
            missing = [c for c in args.channels if not sens.result.has(c)]
            if missing:
                return _error(f"--channels: {missing[0]!r} is not a channel of model {sens.result.model.name}")
        sens.write(out, channels=args.channels, plots=not args.no_plots, force=args.force)
    except InputError as exc:
        return _error(exc)
    except SimulationFailed as exc:
        print(f"dualsteer: solver failed: {exc}", file=sys.stderr)
        return EXIT_FAILED
    s = sens.stats
    print(f"{scenario.name}: sensitivities to {len(sens.directions)} parameter(s) in {s['wall_time']:.2f} s "
          f"({s['steps']} steps); {out / 'sensitivity.csv'}")
    return 0


def _identifiability(args) -> int:
    from .identifiability import identifiability
    from .parameters import parse_wrt
    from .sensitivities import SimulationFailed

    try:
        result = identifiability(args.scenarios, parse_wrt(args.wrt), sensors=args.sensors, params=args.params,
                                 max_relative=args.max_relative)
    except InputError as exc:
        return _error(exc)
    except SimulationFailed as exc:
        print(f"dualsteer: solver failed: {exc}", file=sys.stderr)
        return EXIT_FAILED
    text = result.report()
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text("# Identifiability\n\n" + text)
    print(text, end="")
    return 0


def _measure(args) -> int:
    from dualsteer.runtime.files import load_run, load_scenario
    from dualsteer.runtime.model import Model

    from .sensors import load_sensors, measure, write_measurement

    try:
        run = load_run(args.run)
        out = Path(args.out) if args.out else Path(args.run) / "measured"
        check_output_folder(out, force=args.force)
        model = Model.load(run.model_name)
        sensors = load_sensors(args.sensors, model)
        scenario = None
        try:
            scenario = load_scenario(run.summary.get("scenario"))
        except (InputError, TypeError):
            scenario = None
        m = measure(run, sensors, scenario)
        write_measurement(m, sensors, out, source=str(args.run), force=args.force)
    except InputError as exc:
        return _error(exc)
    print(f"{len(m.channels)} channels from {len(sensors.sensors)} sensors: {out / 'measured.csv'}, "
          f"{out / 'measured.mf4'} (with {out / 'mapping.toml'})")
    return 0


def _calibrate(args) -> int:
    from .config import load_calibration
    from .fit import FitNotConverged, calibrate

    try:
        cal = load_calibration(args.config)
        out = Path(args.out) if args.out else Path("results") / f"{Path(args.config).stem}-fit"
        check_output_folder(out, force=args.force)          # before the fit, not after it
        fit = calibrate(cal, progress=not args.quiet)
        fit.write(out, force=args.force)
    except InputError as exc:
        return _error(exc)
    except FitNotConverged as exc:
        print(f"dualsteer: error: {exc}; nothing written", file=sys.stderr)
        return EXIT_FAILED
    flagged = [r["key"] for r in fit.table() if not r["identifiable"]]
    print(f"fitted {int(fit.identifiable.sum())} parameter(s) in {len(fit.iterations) - 1} iterations "
          f"({fit.wall_time:.1f} s); " + (f"not identifiable: {', '.join(flagged)}; " if flagged else "")
          + f"{out / 'report.md'}, {out / 'fitted.toml'}, {out / 'fit.json'}")
    return 0


def _positive(text: str) -> float:
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def _sensitivity_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="scenario file (TOML) or bundled name (figure8, headland_turn, toy_lift)")
    p.add_argument("--wrt", nargs="+", required=True, metavar="KEY",
                   help="parameter keys (bodies.V2.mass, bodies.V1.cm[0]); tie keys with + "
                        "(cylinders.P1.friction+cylinders.P2.friction)")
    p.add_argument("--params", help="parameter file (default: the scenario's)")
    p.add_argument("--out", help="output folder (default: results/<scenario>-sensitivity)")
    p.add_argument("--channels", nargs="+", metavar="NAME", help="channels to plot (default: a few key ones)")
    p.add_argument("--no-plots", action="store_true", help="skip sensitivity.png")
    p.add_argument("--force", action="store_true", help=FORCE_HELP)


def _identifiability_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenarios", nargs="+", metavar="SCENARIO", help="one or several scenarios (the tests)")
    p.add_argument("--wrt", nargs="+", required=True, metavar="KEY", help="candidate parameters (as for sensitivity)")
    p.add_argument("--sensors", help="sensor set (TOML; default: the bundled logger of the model family)")
    p.add_argument("--params", help="parameter file (default: each scenario's)")
    p.add_argument("--max-relative", type=_positive, default=0.5,
                   help="95 %% half-width (relative) above which a parameter counts as not identifiable")
    p.add_argument("--out", help="also write the report to this Markdown file")


def _measure_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("run", metavar="RUN_DIR", help="run folder written by simulate")
    p.add_argument("--sensors", help="sensor set (TOML; default: the bundled logger of the model family)")
    p.add_argument("--out", help="output folder (default: RUN_DIR/measured)")
    p.add_argument("--force", action="store_true", help=FORCE_HELP)


def _calibrate_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("config", metavar="CALIB.toml", help="calibration file (see docs/calibration.md)")
    p.add_argument("--out", help="output folder (default: results/<config name>-fit)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--force", action="store_true", help=FORCE_HELP)


COMMANDS = {"sensitivity": (_sensitivity_arguments, _sensitivity),
            "identifiability": (_identifiability_arguments, _identifiability),
            "measure": (_measure_arguments, _measure), "calibrate": (_calibrate_arguments, _calibrate)}


def add_arguments(command: str, parser: argparse.ArgumentParser) -> None:
    COMMANDS[command][0](parser)


def run(command: str, args: argparse.Namespace) -> int:
    return COMMANDS[command][1](args)
