"""``dualsteer sweep SWEEP.toml [--out DIR] [--scheduler tcp://HOST:PORT] [--workers N] [--resume]``

Exit codes: 0 every run complete; 1 the sweep finished but some runs failed
or did not complete (their rows say why); 2 bad input (nothing written);
130 / 143 interrupted by SIGINT / SIGTERM (``--resume`` continues).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from dualsteer.runtime.errors import InputError

EXIT_BAD_INPUT = 2
EXIT_RUNS_FAILED = 1


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}")
    return value


def add_arguments(command: str, parser: argparse.ArgumentParser) -> None:
    parser.add_argument("sweep", help="sweep file (TOML): parameter set, scenarios, what to vary, results to keep "
                                      "(see docs/sweeps.md)")
    parser.add_argument("--out", help="output folder (default: results/<sweep name>)")
    parser.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                        help="run on this Dask scheduler (default: a local cluster on this machine)")
    parser.add_argument("--workers", type=_positive_int, metavar="N",
                        help="worker processes of the local cluster (default: execution.workers, else one per core)")
    parser.add_argument("--resume", action="store_true",
                        help="continue the interrupted sweep in --out (runs with a row are not run again)")
    parser.add_argument("--no-plots", action="store_true", help="skip the summary figures")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def run(command: str, args: argparse.Namespace) -> int:
    from .engine import Interrupted, sweep
    from .spec import load_sweep

    try:
        spec = load_sweep(args.sweep)
        out = Path(args.out) if args.out else Path("results") / spec.name
        result = sweep(spec, out, scheduler=args.scheduler, workers=args.workers, resume=args.resume,
                       progress=not args.quiet, plots=not args.no_plots)
    except InputError as exc:
        print(f"dualsteer: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except ImportError as exc:
        print(f"dualsteer: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Interrupted as exc:
        print(f"dualsteer: sweep interrupted ({exc}); what finished is in {out}; continue with "
              f"`dualsteer sweep {args.sweep} --out {out} --resume`", file=sys.stderr)
        return 128 + exc.signum
    except KeyboardInterrupt:
        print(f"dualsteer: sweep interrupted; continue with `dualsteer sweep {args.sweep} --out {out} --resume`",
              file=sys.stderr)
        return 130
    c = result.counts
    print(f"{spec.name}: {c['runs']} runs: {c['complete']} complete, {c['incomplete']} incomplete, "
          f"{c['failed']} failed")
    for line in result.ranking():
        print(f"  {line}")
    print(f"results in {result.path.resolve()} (runs.parquet, series/, influence.csv"
          f"{', summary.png' if not args.no_plots else ''})")
    if c["incomplete"] or c["failed"]:
        bad = result.runs[result.runs["status"] != "complete"].head(3)
        for _, row in bad.iterrows():
            print(f"dualsteer: run {row['run']} ({row['scenario']}) {row['status']}: {row['error']}",
                  file=sys.stderr)
        return EXIT_RUNS_FAILED
    return 0
