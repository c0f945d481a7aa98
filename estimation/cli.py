"""``dualsteer estimate`` (dispatched by :mod:`dualsteer.cli`)::

    dualsteer estimate ESTIMATE.toml [--measured FILE] [--mapping FILE] [--params FILE]
                       [--truth RUN_DIR] [--out DIR] [--force] [--no-plots]

Every input (the estimation file, the measured file and its mapping, the
sensors, the parameter set, the truth, the output folder) is checked in
:func:`prepare` before the filter runs.  Exit codes: 0 success, 1 the filter
failed (what was computed is written, ``"status": "incomplete"``), 2 bad input,
130 / 143 interrupted (:mod:`dualsteer.cli`).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from dualsteer.runtime.cli import FORCE_HELP
from dualsteer.runtime.errors import InputError
from dualsteer.runtime.files import check_output_folder, load_run

EXIT_BAD_INPUT = 2
EXIT_FAILED = 1


def add_arguments(command: str, p: argparse.ArgumentParser) -> None:
    p.add_argument("config", metavar="ESTIMATE.toml", help="estimation file (see docs/estimation.md)")
    p.add_argument("--measured", help="measured file (.csv or .mf4) instead of the estimation file's")
    p.add_argument("--mapping", help="mapping table (TOML) of an MDF file instead of the estimation file's")
    p.add_argument("--params", help="parameter set instead of the estimation file's (a file or bundled name)")
    p.add_argument("--truth", metavar="RUN_DIR", help="run folder of the simulated truth: NEES, RMS errors and "
                                                      "the truth in the plots")
    p.add_argument("--out", help="output folder (default: results/<estimation file name>-estimate): new, empty "
                                 "or an earlier output folder of estimate (replaced as a whole)")
    p.add_argument("--force", action="store_true", help=FORCE_HELP)
    p.add_argument("--no-plots", action="store_true", help="write no figures")


def prepare(command: str, args: argparse.Namespace):
    """(config, truth or None, output folder), every input checked."""
    from .config import load_estimate
    from .consistency import check_truth_folder

    config = load_estimate(args.config, measured=args.measured, mapping=args.mapping, params=args.params)
    truth = None
    if args.truth is not None:
        truth = load_run(args.truth)
        check_truth_folder(config.model, truth, args.truth)
    out = Path(args.out) if args.out else Path("results") / f"{Path(args.config).stem}-estimate"
    check_output_folder(out, force=args.force, kind="estimate",
                        inputs=list(config.files()) + ([Path(args.truth)] if args.truth else []))
    return config, truth, out


def run(command: str, args: argparse.Namespace) -> int:
    from .run import estimate

    try:
        config, truth, out = prepare(command, args)
        result = estimate(config)
        result.write(out, truth=truth, plots=not args.no_plots, force=args.force)
    except InputError as exc:
        print(f"dualsteer: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    span = result.t[-1] - result.t[0] if len(result.t) > 1 else 0.0
    rejected = sum(result.rejected().values())
    line = (f"{config.scenario.name}: {span:.2f} s estimated at {config.rate:g} Hz in {result.wall_time:.2f} s "
            f"({span / result.wall_time if result.wall_time > 0 else 0:.1f}x real time), {rejected} sample(s) "
            f"rejected, {len(result.outages)} outage(s); {out / 'estimated.csv'}")
    if not result.complete:
        print(f"dualsteer: filter failed: {result.failure}; what was computed is in {out} "
              f"(status incomplete)", file=sys.stderr)
        return EXIT_FAILED
    print(line)
    if result.parameter_values is not None:
        from .parameters import described
        print(described(result))
    return 0
