"""``dualsteer derive`` (dispatched by :mod:`dualsteer.cli`): regenerate
generated/ (progress bar and timings), or ``--check`` that it is up to date."""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from tqdm import tqdm

from . import generate
from .mechanics_cache import MechanicsCache
from .models import MODELS

MECHANICS = {"hit": "from the cache", "miss": "derived and cached", "off": "derived (cache off)"}

DEFAULT_OUT = Path(__file__).resolve().parent.parent / "generated"


def add_arguments(command: str, parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--check", action="store_true",
                        help="only check that generated/ matches derive/ (exit 1 when stale)")
    parser.add_argument("--model", action="append", choices=sorted(MODELS),
                        help="derive only this model (repeatable); default: all")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT,
                        help="output folder (default: the package's generated/)")
    parser.add_argument("--no-cache", action="store_true",
                        help="derive the mechanics too, without reading or writing the mechanics cache "
                             "(.derive-cache/ or $DUALSTEER_DERIVE_CACHE; the files are the same either way)")


def run(command: str, args: argparse.Namespace) -> int:
    if args.check:
        problems = generate.stale(args.out, args.model)
        if args.out == DEFAULT_OUT and (not args.model or generate.EQUATIONS_DOC_MODEL in args.model):
            problems += generate.stale_equations_doc()
        for p in problems:
            print(f"stale: {p}", file=sys.stderr)
        if problems:
            print("generated/ (or docs/equations.md) is stale: run `dualsteer derive` "
                  "(and `dualsteer describe tractor --out docs/equations.md`)", file=sys.stderr)
            return 1
        print(f"generated/ is up to date ({len(args.model or MODELS)} models)")
        return 0
    models = args.model or list(MODELS)
    args.out.mkdir(parents=True, exist_ok=True)
    tqdm.monitor_interval = 0       # no monitor thread: derive forks a child (derive.side_job)
    generate.write_registry(args.out)
    cache = MechanicsCache(enabled=not args.no_cache)
    total = time.perf_counter()
    for model in models:
        with tqdm(desc=model, unit="stage", file=sys.stderr, leave=False) as bar:
            def progress(stage):
                bar.set_postfix_str(stage)
                bar.update(1)
            report = generate.derive_model(model, args.out, progress, cache=cache)
        print(f"{model}: {report.counts['states']} states, {report.counts['parameters']} parameters, "
              f"{report.counts['residual_operations']} residual operations after CSE; mechanics "
              + MECHANICS.get(report.mechanics, f"derived, cache entry {report.mechanics}"))
        for stage, seconds in report.timings.items():
            print(f"  {stage:28s} {seconds:7.2f} s")
        for name, size in report.sizes.items():
            print(f"  {name:28s} {size / 1024:7.1f} KiB")
    print(f"derived {len(models)} model(s) into {args.out} in {time.perf_counter() - total:.1f} s")
    return 0
