"""``dualsteer headland STUDY.toml [--workers N] [--out DIR] [--force] [--no-plots]``:
the narrowest headland per steering mode and turn pattern (:mod:`.headland`),
every check before the first run (the study file, its parameter set, the
options, the output folder); bad input one line and exit 2; a case none of
whose turns succeeded is a row saying why, and exit 1."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path as FilePath

from dualsteer.runtime.errors import InputError, shown

__all__ = ["add_arguments", "prepare", "run"]


def _workers(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 1, got {shown(text)}") from None
    if not 1 <= n <= 64:
        raise argparse.ArgumentTypeError(f"must be a whole number from 1 to 64, got {shown(text)}")
    return n


def add_arguments(command: str, parser: argparse.ArgumentParser) -> None:
    from dualsteer.runtime.cli import FORCE_HELP
    parser.add_argument("study", help="the study file (TOML: spacing, speed, modes, patterns, implement, "
                                      "tolerance; docs/driving.md)")
    parser.add_argument("--workers", type=_workers, help="Dask worker processes (1: in this process; default: "
                                                         "the file's workers, 1)")
    parser.add_argument("--out", help="output folder (default results/headland): new, empty or an earlier "
                                      "output folder of headland (replaced as a whole)")
    parser.add_argument("--force", action="store_true", help=FORCE_HELP)
    parser.add_argument("--no-plots", action="store_true", help="write the tables only")


def prepare(command: str, args):
    """The checks before the first run; returns (spec, out)."""
    from dualsteer.runtime.files import check_output_folder

    from .headland_spec import load_headland

    spec = load_headland(args.study)
    if args.workers is not None:
        spec.workers = args.workers
    out = FilePath(args.out) if args.out else FilePath("results") / "headland"
    check_output_folder(out, args.force, kind="headland", inputs=spec.files)
    return spec, out


def run(command: str, args) -> int:
    from .headland_study import HeadlandStudy, run_cases

    try:
        spec, out = prepare(command, args)
    except InputError as exc:
        print(f"dualsteer: error: {exc}", file=sys.stderr)
        return 2
    study = HeadlandStudy(spec, run_cases(spec.cases, spec.workers))
    print(study.text())
    try:
        study.write(out, force=args.force, plots=not args.no_plots)
    except InputError as exc:
        print(f"dualsteer: error: {exc}", file=sys.stderr)
        return 2
    print(f"results in {out.resolve()}")
    failed = [r for r in study.results if not r.feasible and r.runs]
    if failed:
        print(f"dualsteer: error: headland: no turn succeeded for {', '.join(f'{r.mode} {r.pattern}' for r in failed)}"
              f" (headland.csv says why)", file=sys.stderr)
        return 1
    return 0
