"""The ``dualsteer`` command: one dispatcher for the commands of every stage.

Each command lives in the package of its stage and is imported only when it
runs: ``dualsteer simulate`` never imports SymPy, ``dualsteer derive`` never
loads numba.  A stage's command module offers ``add_arguments(command, parser)``
and ``run(command, args) -> exit code``.

Every command runs inside :func:`~dualsteer.runtime.interrupt.stop_on_signals`:
SIGINT (Ctrl-C) or SIGTERM stops it, and the command ends with one line,
``dualsteer: simulate interrupted (SIGINT); nothing written``, and exit code 130 (143
for SIGTERM); output folders are written all or nothing, so an interrupted
command leaves the earlier output as it was (a sweep says how to resume).
"""
from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import signal
import sys

# command -> (module that implements it, one-line help)
COMMANDS = {
    "derive": ("dualsteer.derive.cli", "regenerate generated/ from derive/ (SymPy); --check fails "
                                       "when generated/ is stale"),
    "simulate": ("dualsteer.driving.cli", "run a scenario and write trajectory.csv, summary.json, plots (a "
                                          "scenario by path: the driver closes the loop)"),
    "plot": ("dualsteer.runtime.cli", "plot one run, or overlay several (PNG files)"),
    "animate": ("dualsteer.runtime.cli", "3D animation of a run: HTML player, MP4 or GIF"),
    "describe": ("dualsteer.runtime.cli", "a model's equations: bodies, joints, loops, force-element laws "
                                          "(LaTeX), states, sparsity, operation counts (Markdown)"),
    "sensitivity": ("dualsteer.calibration.cli", "forward sensitivities of every channel to named parameters "
                                                 "(IDAS): sensitivity.csv, plot"),
    "identifiability": ("dualsteer.calibration.cli", "which parameters given scenarios and sensors can "
                                                     "identify (Fisher information)"),
    "measure": ("dualsteer.calibration.cli", "synthetic sensor data from a run (CSV and MDF4)"),
    "calibrate": ("dualsteer.calibration.cli", "fit parameters to measured data (calib.toml): fitted set, "
                                               "report.md, fit.json"),
    "sweep": ("dualsteer.studies.sweep.cli", "parameter sweep / Monte Carlo of scenarios on Dask (local or a "
                                       "cluster); results in Parquet, --resume continues"),
    "stability": ("dualsteer.studies.stability.locus", "root locus against speed: steady motion, linearisation, "
                                                 "named modes, least damping, critical speed"),
    "tipover": ("dualsteer.studies.tipover", "quasi-static side-slope limit: the slope at which the uphill "
                                             "wheels unload, against the articulation angle"),
    "export-fmu": ("dualsteer.export.cli", "export a model as an FMI 2.0 co-simulation FMU (C inside, no "
                                           "Python) for Simulink, OpenModelica, Dymola, FMPy"),
    "turning": ("dualsteer.driving.turning", "turning and clearance diameters by ISO 789-3 (steady circle at full "
                                             "lock, both directions) per steering mode, beside the closed form"),
    "headland": ("dualsteer.driving.headland_cli", "the narrowest headland per steering mode and turn pattern "
                                                   "(closed-loop turns, the swept outline of tractor and implement)"),
    "tyre-fit": ("dualsteer.tyres.cli", "fit MF 6.1 tyre coefficients to rig data (force and moment against slip) "
                                        "and write a .tir property file"),
}


def _overview() -> argparse.ArgumentParser:
    from dualsteer import __version__

    parser = argparse.ArgumentParser(
        prog="dualsteer", description="dualsteer: articulated, dual-steering vehicle simulation "
        "and calibration.  `dualsteer COMMAND -h` shows a command's options.")
    parser.add_argument("--version", action="version", version=f"dualsteer {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (_, text) in COMMANDS.items():
        sub.add_parser(name, help=text, add_help=False)
    return parser


def command(name: str):
    """(the module of command ``name``, its argument parser)."""
    module_name, text = COMMANDS[name]
    module = importlib.import_module(module_name)
    parser = argparse.ArgumentParser(prog=f"dualsteer {name}", description=text)
    module.add_arguments(name, parser)
    return module, parser


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] not in COMMANDS:
        _overview().parse_args(argv)        # help, --version or a usage error (exit 2)
        return 2
    name = argv[0]
    from dualsteer.runtime.interrupt import Interrupted, ignored, quiet_after_signal, stop_on_signals
    try:
        with stop_on_signals(), quiet_after_signal():
            module, parser = command(name)
            return module.run(name, parser.parse_args(argv[1:]))
    except KeyboardInterrupt as exc:        # Interrupted (a signal), or Python's own Ctrl-C
        if not isinstance(exc, Interrupted):
            exc = Interrupted(signal.SIGINT)
        with ignored():
            print(f"dualsteer: {name} interrupted ({exc.name}); {exc.outcome}", file=sys.stderr, flush=True)
        return exc.exit_code


# The commands whose process ends without the interpreter's teardown once they have
# returned (every file, folder and child process they opened is closed by then): after
# `simulate`, tearing down numba's compiled code and typing registries costs 0.1 to 0.4 s,
# a tenth to a quarter of the whole command.
ENDS_WITHOUT_TEARDOWN = frozenset({"simulate"})


def entry() -> None:
    """The ``dualsteer`` console script and ``python -m dualsteer``: :func:`main`,
    then the process ends with its exit code (without the interpreter's teardown
    for the commands of :data:`ENDS_WITHOUT_TEARDOWN`, once stdout and stderr are
    flushed).  Code that calls :func:`main` itself gets the exit code back."""
    argv = sys.argv[1:]
    code = main(argv)
    if argv and argv[0] in ENDS_WITHOUT_TEARDOWN:
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(OSError, ValueError):     # a closed pipe: nothing more to say
                stream.flush()
        os._exit(code)
    sys.exit(code)


if __name__ == "__main__":
    entry()
