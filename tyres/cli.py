"""``dualsteer tyre-fit rig.csv``: MF 6.1 coefficients fitted to rig data, written
as a ``.tir`` property file (docs/tyres.md, "Fitting a tyre")."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from dualsteer.runtime.errors import InputError, finite_number, shown
from dualsteer.runtime.files import check_output_file, write_output_file


class TyreFitError(InputError):
    pass


def add_arguments(command: str, parser: argparse.ArgumentParser) -> None:
    parser.add_argument("rig", help="rig data (CSV: FZ [N], SA [rad], SL [1], IA [rad] and any of FX [N], "
                                    "FY [N], MZ [N m])")
    parser.add_argument("--out", help="the .tir file to write (default: the rig file's name with .tir)")
    parser.add_argument("--base", help="a .tir file whose values the coefficients that are not fitted keep "
                                       "(default: neutral values)")
    parser.add_argument("--radius", type=float, help="unloaded radius [m] (needed for MZ without --base)")
    parser.add_argument("--free", help="comma-separated coefficients to fit (default: what the data determine)")


def prepare(command: str, args: argparse.Namespace):
    """Everything tyre-fit checks before it fits: (rig data, base values, free keys, out path)."""
    from dualsteer.runtime.files.tir import REQUIRED, load_tir

    from .rig import load_rig
    if args.radius is not None and (not finite_number(args.radius) or args.radius <= 0):
        raise TyreFitError(f"--radius: must be a finite radius > 0 [m], got {shown(args.radius)}")
    free = None
    if args.free is not None:
        free = tuple(k.strip().upper() for k in args.free.split(",") if k.strip())
        known = {k for keys in REQUIRED.values() for k in keys} - {"UNLOADED_RADIUS"}
        bad = [k for k in free if k not in known]
        if not free or bad:
            raise TyreFitError(f"--free: must name MF 6.1 coefficients of the model (PCX1, PKY1, ...), got "
                               f"{shown(bad[0] if bad else args.free)}")
    rig = load_rig(args.rig)
    base = load_tir(args.base).values if args.base else None
    out = Path(args.out) if args.out else Path(args.rig).with_suffix(".tir")
    inputs = [Path(args.rig)] + ([Path(args.base)] if args.base else [])
    check_output_file(out, inputs, "tyre-fit: --out")
    return rig, base, free, out, inputs


def run(command: str, args: argparse.Namespace) -> int:
    from .fit import fit_tyre
    from .tir_writer import tir_text
    try:
        rig, base, free, out, inputs = prepare(command, args)
        fit = fit_tyre(rig, base, free, args.radius)
        comments = {k: f"fitted (+- {fit.interval[k]:.3g}, 95 %)" for k in fit.free}
        write_output_file(out, tir_text(fit.values, comments, f"fitted by dualsteer tyre-fit to {rig.path.name}"),
                          inputs, "tyre-fit: --out")
    except InputError as exc:
        print(f"dualsteer: error: {exc}", file=sys.stderr)
        return 2
    print(fit.table())
    print(f"wrote {out.resolve()}")
    return 0
