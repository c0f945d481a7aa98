"""``dualsteer sweep SWEEP.toml [--out DIR] [--scheduler tcp://HOST:PORT | tls://HOST:PORT
[--tls-ca-file F --tls-cert F [--tls-key F]]] [--workers N] [--resume]``

Exit codes: 0 every run complete; 1 the sweep finished but some runs failed
or did not complete (their rows say why); 2 bad input (nothing written);
130 / 143 interrupted by SIGINT / SIGTERM (``--resume`` continues).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from dualsteer.runtime.errors import InputError, shown
from dualsteer.runtime.interrupt import Interrupted

EXIT_BAD_INPUT = 2
EXIT_RUNS_FAILED = 1


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {shown(text)}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {shown(text)}")
    return value


def add_arguments(command: str, parser: argparse.ArgumentParser) -> None:
    parser.add_argument("sweep", help="sweep file (TOML): parameter set, scenarios, what to vary, results to keep "
                                      "(see docs/sweeps.md)")
    parser.add_argument("--out", help="output folder (default: results/<sweep name>): new, or an interrupted "
                                      "sweep with --resume; never another command's output folder")
    parser.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                        help="run on this Dask scheduler, tcp:// or tls:// (default: a local cluster on this "
                             "machine); what answers there is checked first (5 s)")
    parser.add_argument("--tls-ca-file", metavar="FILE", help="with tls://: the CA that signed the scheduler's "
                                                               "certificate (PEM; default: Dask's configuration)")
    parser.add_argument("--tls-cert", metavar="FILE", help="with tls://: this client's certificate (PEM)")
    parser.add_argument("--tls-key", metavar="FILE", help="with tls://: this client's private key (PEM), if not "
                                                           "in --tls-cert")
    parser.add_argument("--workers", type=_positive_int, metavar="N",
                        help="worker processes of the local cluster (default: execution.workers, else one per "
                             "core; at most 4 per core)")
    parser.add_argument("--resume", action="store_true",
                        help="continue the interrupted sweep in --out (runs with a row are not run again)")
    parser.add_argument("--no-plots", action="store_true", help="skip the summary figures")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def prepare(command: str, args: argparse.Namespace):
    """Everything ``sweep`` checks before it connects: the sweep file (and what
    it names, the number of runs), the options, the output folder; returns
    (spec, out, security or None)."""
    from .cluster import parse_address, security
    from .engine import _require_dask
    from .spec import SweepError, load_sweep, max_local_workers
    from .store import folder_state

    _require_dask()
    spec = load_sweep(args.sweep)
    out = Path(args.out) if args.out else Path("results") / spec.name
    tls = (args.tls_ca_file, args.tls_cert, args.tls_key)
    sec = None
    if any(tls):
        if not (args.scheduler or "").startswith("tls://"):
            raise SweepError("--tls-ca-file, --tls-cert, --tls-key: only with --scheduler tls://HOST:PORT")
        sec = security(*tls)
    if args.workers is not None and args.scheduler:
        raise SweepError("--workers: sizes the local cluster; a cluster of --scheduler has its own workers")
    if args.workers is not None and args.workers > max_local_workers():
        raise SweepError(f"--workers: at most {max_local_workers()} worker processes on this machine "
                         f"(4 per core), got {args.workers}")
    if args.scheduler:
        parse_address(args.scheduler)
    folder_state(out, spec.digest, args.resume, spec.files())
    return spec, out, sec


def run(command: str, args: argparse.Namespace) -> int:
    from .engine import resumable, sweep

    out = Path(args.out) if args.out else None
    try:
        spec, out, sec = prepare(command, args)
        result = sweep(spec, out, scheduler=args.scheduler, workers=args.workers, resume=args.resume,
                       progress=not args.quiet, plots=not args.no_plots, security=sec)
    except InputError as exc:
        print(f"dualsteer: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except ImportError as exc:
        print(f"dualsteer: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Interrupted as exc:
        if out is not None and resumable(out):
            exc.outcome = (f"what finished is in {out}; continue with `dualsteer sweep {args.sweep} --out {out} "
                           f"--resume`")
        raise                                  # dualsteer.cli says it in one line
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
