"""The export command (dispatched by :mod:`dualsteer.cli`):

    dualsteer export-fmu MODEL [--params FILE] [--inputs NAME ...] [--outputs NAME ...]
                         [--out NAME.fmu] [--force]
"""
from __future__ import annotations

import argparse
import sys

from dualsteer.runtime.errors import InputError

EXIT_BAD_INPUT = 2
EXIT_BUILD_FAILED = 1


def add_arguments(command: str, parser: argparse.ArgumentParser) -> None:
    parser.add_argument("model", help="generated model to export (tractor, toy, tractor_orbitrol, ...)")
    parser.add_argument("--params", help="parameter file (TOML) or bundled set (vega85); default: the model's "
                                         "bundled set; its values are the FMU's parameter start values")
    parser.add_argument("--inputs", nargs="+", metavar="NAME",
                        help="model inputs that become FMU inputs (default: all; the others are held "
                             "constant, as tunable parameters inputs.NAME)")
    parser.add_argument("--outputs", nargs="+", metavar="NAME",
                        help="trajectory channels that become FMU outputs (default: positions, yaw, "
                             "articulation, steer angles, pressures, wheel loads)")
    parser.add_argument("--out", metavar="NAME.fmu", help="the FMU file (default: results/fmu/MODEL.fmu); "
                                                          "an existing FMU is replaced")
    parser.add_argument("--force", action="store_true",
                        help="replace an existing --out file that is not an FMU")


def run(command: str, args: argparse.Namespace) -> int:
    from .build import BuildError
    from .fmu import export_fmu

    try:
        exported = export_fmu(args.model, params=args.params, inputs=args.inputs, outputs=args.outputs,
                              out=args.out, force=args.force, notice=lambda text: print(text, file=sys.stderr))
    except InputError as exc:
        print(f"dualsteer: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BuildError as exc:
        print(f"dualsteer: error: building the FMU: {exc}", file=sys.stderr)
        return EXIT_BUILD_FAILED
    print(exported.summary())
    return 0
