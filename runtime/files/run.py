"""Run folders: what ``dualsteer simulate`` or :meth:`Result.write` writes
(``trajectory.csv``, ``units.json``, ``summary.json``, ``parameters.json``, the
plots), how it is put in place, and reading it back.

A run folder is recognised by the key :data:`RUN_MARKER` in its
``summary.json``.  Writing a run (:func:`check_output_folder`,
:func:`install_run_folder`):

* into a missing or empty folder, or over an earlier run folder: the run is
  written to a temporary folder next to it and renamed into place, so an
  interrupted run leaves the earlier folder as it was, never a mix of old and
  new files;
* into a folder that holds anything else: refused (:class:`OutputFolderError`),
  unless ``force`` (``--force``): then the run's files are moved in among the
  others, and the folder is marked ``"shared"`` so that a later run does not
  replace it (and delete the other files) without ``force`` either.

A :class:`RunData` offers the same channel interface as an in-memory
:class:`~runtime.simulation.Result`, so the plots and the animation take either.
"""
from __future__ import annotations

import io
import json
import os
import shutil
import tempfile
import uuid
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError, quoted, shown
from ..viewing import RunViews
from .textfile import read_json, read_text

REQUIRED_FILES = ("trajectory.csv", "summary.json", "parameters.json")
RUN_MARKER = "dualsteer_run"       # key of summary.json: {"format": 1, "shared": false}
RUN_FORMAT = 1
# the index file of each kind of output folder, which carries RUN_MARKER: a run, sensitivities
# (dualsteer sensitivity), a fit (dualsteer calibrate), synthetic measurements (dualsteer measure)
MARKED_FILES = ("summary.json", "sensitivity.json", "fit.json", "sensors.json")
_LEGACY_KEYS = {"model", "backend", "status", "solver"}   # summary.json before the marker


class RunError(InputError):
    """A folder that is not a readable run (one line: folder, file, what is wrong)."""


class OutputFolderError(InputError):
    """An output folder that a run may not be written to (one line: folder, why)."""


@dataclass
class RunData(RunViews):
    path: Path
    label: str
    model_name: str
    t: np.ndarray
    data: dict[str, np.ndarray]
    units: dict[str, str]
    summary: dict
    parameters: dict

    @property
    def complete(self) -> bool:
        return self.summary.get("status") == "complete"

    def channel(self, name: str) -> np.ndarray:
        if name == "t":
            return self.t
        try:
            return self.data[name]
        except KeyError:
            raise KeyError(f"no channel {name!r} in run {self.path}") from None

    def has(self, name: str) -> bool:
        return name == "t" or name in self.data

    @property
    def channels(self) -> list[str]:
        return ["t", *self.data]

    def unit(self, name: str) -> str:
        return self.units.get(name, "")

    def param(self, key: str):
        """A parameter value by file key (float, or array for a point or vector)."""
        value = self.parameters[key]
        return np.array(value, dtype=float) if isinstance(value, list) else float(value)


def _is_number(value) -> bool:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    try:
        float(value)
    except OverflowError:
        return False
    return True


def load_run(path: str | Path, label: str | None = None) -> RunData:
    """Read a run folder; ``label`` defaults to the folder name."""
    path = Path(path)
    if not path.is_dir():
        raise RunError(f"{path}: not a run folder (expected the --out folder of `dualsteer simulate`)")
    for name in REQUIRED_FILES:
        if not (path / name).is_file():
            raise RunError(f"{path}: {name} missing (a run folder holds {', '.join(REQUIRED_FILES)})")
    summary = read_json(path / "summary.json", RunError)
    if not isinstance(summary, dict):
        raise RunError(f"{path / 'summary.json'}: must be a JSON object, got {shown(summary)}")
    for key in ("model", "status"):
        if key in summary and not isinstance(summary[key], str):
            raise RunError(f"{path / 'summary.json'}: key {quoted(key)}: must be a string, "
                           f"got {shown(summary[key])}")
    saved = read_json(path / "parameters.json", RunError)
    parameters = saved.get("parameters", saved) if isinstance(saved, dict) else saved
    if not isinstance(parameters, dict):
        raise RunError(f"{path / 'parameters.json'}: key 'parameters': must be a JSON object of "
                       f"key: value, got {shown(parameters)}")
    for key, value in parameters.items():
        if not (_is_number(value) or isinstance(value, list) and all(_is_number(v) for v in value)):
            raise RunError(f"{path / 'parameters.json'}: key {quoted(key)}: must be a number or a "
                           f"list of numbers, got {shown(value)}")
    units_file = path / "units.json"
    units = read_json(units_file, RunError) if units_file.is_file() else {}
    if not isinstance(units, dict) or not all(isinstance(u, str) for u in units.values()):
        raise RunError(f"{units_file}: must be a JSON object of channel: unit (strings), "
                       f"got {shown(units)}")
    t, data = _read_trajectory(path / "trajectory.csv")
    return RunData(path, label or path.name, str(summary.get("model", "")), t, data,
                   units, summary, parameters)


def _read_trajectory(csv: Path) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    text = read_text(csv, RunError)
    first, _, body = text.partition("\n")
    header = [h.strip() for h in first.strip().split(",")]
    if header[0] != "t":
        raise RunError(f"{csv}: line 1: first column must be 't', got {shown(header[0])}")
    for k, name in enumerate(header):
        if not name or header.index(name) != k:
            raise RunError(f"{csv}: line 1: column {k + 1}: "
                           f"{'empty name' if not name else f'{quoted(name)} appears twice'}")
    if not body.strip():
        raise RunError(f"{csv}: line 2: no rows of numbers below the header")
    try:
        table = np.loadtxt(io.StringIO(body), delimiter=",", ndmin=2, comments=None)
    except ValueError:
        raise RunError(f"{csv}: {_first_bad_cell(body, len(header))}") from None
    if table.shape[0] == 0:
        raise RunError(f"{csv}: no rows of numbers below the header")
    if table.shape[1] != len(header):
        raise RunError(f"{csv}: {table.shape[1]} columns but {len(header)} names in the header")
    t = table[:, 0]
    bad = np.flatnonzero(~np.isfinite(t) | np.r_[False, np.diff(t) <= 0])
    if len(bad):
        raise RunError(f"{csv}: line {bad[0] + 2}: column 't' must be finite and strictly "
                       f"increasing, got {t[bad[0]]!r}")
    return t, {name: table[:, k] for k, name in enumerate(header) if k > 0}


def _first_bad_cell(body: str, n_columns: int) -> str:
    """Where a table that numpy could not read goes wrong (line, column)."""
    for k, line in enumerate(body.split("\n"), start=2):
        if not line.strip():
            continue
        cells = line.split(",")
        if len(cells) != n_columns:
            return f"line {k}: {len(cells)} cells, the header has {n_columns}"
        for c, cell in enumerate(cells, start=1):
            if not cell.strip():
                return f"line {k}: column {c}: empty"
            try:
                np.loadtxt(io.StringIO(cell), ndmin=1, comments=None)
            except ValueError:
                return f"line {k}: column {c}: not a number, got {shown(cell)}"
    return "line 2: not a numeric table"


# -- writing -----------------------------------------------------------------------------------

def output_folder_state(path: Path) -> str:
    """What lies at ``path``: ``"missing"``, ``"file"``, ``"empty"``, ``"run"``
    (an output folder of dualsteer's own: a run, sensitivities, a fit or synthetic
    measurements), ``"shared"`` (one written among other files with ``force``) or
    ``"other"`` (a folder with other files)."""
    path = Path(path)
    if not path.exists():
        return "file" if path.is_symlink() else "missing"
    if not path.is_dir():
        return "file"
    if not any(path.iterdir()):
        return "empty"
    for name in MARKED_FILES:
        try:
            index = json.loads((path / name).read_text(encoding="utf-8"))
        except (OSError, ValueError, RecursionError):
            continue
        marker = index.get(RUN_MARKER) if isinstance(index, dict) else None
        if isinstance(marker, dict):
            return "shared" if marker.get("shared") else "run"
        if name == "summary.json" and isinstance(index, dict) and _LEGACY_KEYS <= set(index) \
                and (path / "trajectory.csv").is_file():
            return "run"            # written before the marker existed
    return "other"


def check_output_folder(path: str | Path, force: bool = False) -> str:
    """Raise :class:`OutputFolderError` unless a run may be written to ``path``;
    returns its :func:`output_folder_state`."""
    path = Path(path)
    state = output_folder_state(path)
    if state == "file":
        raise OutputFolderError(f"{path}: output folder: is a file, not a folder")
    if state == "other" and not force:
        names = sorted(p.name for p in path.iterdir())
        shown_names = ", ".join(names[:4]) + (f" and {len(names) - 4} more" if len(names) > 4 else "")
        raise OutputFolderError(
            f"{path}: output folder: not empty and not a dualsteer run folder (it holds "
            f"{shown_names}; a run folder has summary.json with key '{RUN_MARKER}'); choose "
            f"another folder, or --force (force=True) to write the run's files in among them")
    if state == "shared" and not force:
        raise OutputFolderError(
            f"{path}: output folder: a run was written into it among other files (with --force); "
            f"--force (force=True) to write into it again, or choose another folder")
    return state


def install_run_folder(tmp: Path, out: Path, state: str) -> None:
    """Put the finished run folder ``tmp`` in place at ``out`` (``state`` from
    :func:`check_output_folder`; ``tmp`` must lie next to ``out``)."""
    cwd = Path.cwd().resolve()
    holds_cwd = out.exists() and (cwd == out.resolve() or out.resolve() in cwd.parents)
    if state == "missing":
        os.rename(tmp, out)
    elif state in ("empty", "run") and not holds_cwd:
        old = out.parent / f".dualsteer-old-{uuid.uuid4().hex[:12]}"
        os.rename(out, old)
        try:
            os.rename(tmp, out)
        except BaseException:
            os.rename(old, out)
            raise
        shutil.rmtree(old, ignore_errors=True)
    else:                           # among other files (force), or the current folder
        if state == "run":
            for entry in out.iterdir():
                shutil.rmtree(entry) if entry.is_dir() and not entry.is_symlink() else entry.unlink()
        for f in sorted(tmp.iterdir()):
            os.replace(f, out / f.name)
        tmp.rmdir()


def run_marker(shared: bool = False) -> dict:
    return {"format": RUN_FORMAT, "shared": bool(shared)}


@contextmanager
def output_folder(out_dir: str | Path, force: bool = False):
    """Write an output folder all or nothing: checks ``out_dir``
    (:func:`check_output_folder`), yields a temporary folder next to it and the
    :data:`RUN_MARKER` value for the index file, and puts the folder in place
    (:func:`install_run_folder`) when the block finishes; an exception in the
    block leaves ``out_dir`` as it was.  OS errors become :class:`OutputFolderError`."""
    out_dir = Path(out_dir)
    target = out_dir.resolve() if out_dir.is_symlink() else out_dir
    state = check_output_folder(target, force)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=".dualsteer-", dir=target.parent))
    except OSError as exc:
        raise OutputFolderError(f"{out_dir}: output folder: cannot create it "
                                f"({exc.strerror or exc})") from None
    try:
        yield tmp, run_marker(shared=state in ("other", "shared"))
        install_run_folder(tmp, target, check_output_folder(target, force))
    except OSError as exc:
        raise OutputFolderError(f"{out_dir}: output folder: cannot write it "
                                f"({exc.strerror or exc})") from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
