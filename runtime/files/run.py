"""Run folders: what ``dualsteer simulate`` or :meth:`Result.write` writes
(``trajectory.csv``, ``units.json``, ``summary.json``, ``parameters.json``, the
plots), how it is put in place, and reading it back; and the rules for the
output folders of every command.

An output folder is recognised by the key :data:`RUN_MARKER` in its index file
(:data:`INDEX_FILES`), whose ``"kind"`` names the command that wrote it.
Writing one (:func:`check_output_folder` before the work, :func:`output_folder`
for the writing; docs/errors.md):

* into a missing or empty folder, or over an earlier output folder of the same
  command: the output is written to a temporary folder next to it and renamed
  into place, so an interrupted command leaves the earlier folder as it was,
  never a mix of old and new files; output folders of other commands inside
  the earlier one (``RUN/measured``) are kept;
* into a folder that holds anything else: refused (:class:`OutputFolderError`),
  unless ``force`` (``--force``): then the files are moved in among the
  others (never over one of them), and the folder is marked ``"shared"`` so
  that a later command does not replace it (and delete the other files)
  without ``force`` either;
* never into the output folder of another command, a folder that holds one of
  the command's own input files (at any depth), or a path with a file in the
  middle or an unwritable folder: refused before any work, ``force`` or not.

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
from .textfile import path_kind, read_json, read_text

REQUIRED_FILES = ("trajectory.csv", "summary.json", "parameters.json")
RUN_MARKER = "dualsteer_run"       # key of the index file: {"format": 1, "kind": ..., "shared": false}
RUN_FORMAT = 1
# the command that wrote an output folder -> its index file, which carries RUN_MARKER
INDEX_FILES = {"simulate": "summary.json", "sensitivity": "sensitivity.json", "measure": "sensors.json",
               "calibrate": "fit.json", "sweep": "sweep.json", "stability": "summary.json",
               "tipover": "summary.json", "turning": "summary.json",
               "headland": "summary.json"}
KINDS = tuple(INDEX_FILES)
MARKED_FILES = ("sweep.json", "summary.json", "sensitivity.json", "fit.json", "sensors.json")
# the kind of a folder whose marker has none (written before kinds existed), by its index file
LEGACY_KINDS = {"summary.json": "simulate", "sensitivity.json": "sensitivity", "fit.json": "calibrate",
                "sensors.json": "measure", "sweep.json": "sweep"}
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
    if not isinstance(path, (str, Path)):
        raise RunError(f"load_run: a run folder, got {shown(path)}")
    path = Path(path)
    if path_kind(path) != "folder":
        raise RunError(f"{path}: not a run folder (expected the --out folder of `dualsteer simulate`)")
    for name in REQUIRED_FILES:
        if path_kind(path / name) != "file":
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
    units = read_json(units_file, RunError) if path_kind(units_file) == "file" else {}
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

def _index(path: Path) -> dict | None:
    try:
        index = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return None
    return index if isinstance(index, dict) else None


def folder_kind(path: str | Path) -> tuple[str, bool] | None:
    """``(kind, shared)`` of an output folder of dualsteer's own (``kind``: the
    command that wrote it, one of :data:`KINDS`), or None.  Folders written
    before the marker had a kind: the kind follows from the index file (and a
    stability or tip-over study's ``"study"`` key)."""
    path = Path(path)
    for name in MARKED_FILES:
        index = _index(path / name)
        if index is None:
            continue
        marker = index.get(RUN_MARKER)
        if isinstance(marker, dict):
            kind = marker.get("kind")
            if kind not in KINDS:
                kind = LEGACY_KINDS[name]
                if name == "summary.json" and index.get("study") in ("stability", "tipover"):
                    kind = index["study"]
            return kind, bool(marker.get("shared"))
        if name == "sweep.json" and "digest" in index:
            return "sweep", False               # written before sweep folders had the marker
        if name == "summary.json" and _LEGACY_KEYS <= set(index) and (path / "trajectory.csv").is_file():
            return "simulate", False            # written before the marker existed
    return None


def output_folder_state(path: Path) -> str:
    """What lies at ``path``: ``"missing"``, ``"file"``, ``"empty"``, ``"run"``
    (an output folder of dualsteer's own, of any kind: :func:`folder_kind`),
    ``"shared"`` (one written among other files with ``force``) or ``"other"``
    (a folder with other files)."""
    path = Path(path)
    if not path.exists():
        return "file" if path.is_symlink() else "missing"
    if not path.is_dir():
        return "file"
    if not any(path.iterdir()):
        return "empty"
    found = folder_kind(path)
    if found is None:
        return "other"
    return "shared" if found[1] else "run"


def _resolved(path: Path) -> Path:
    try:
        return Path(os.path.realpath(path))
    except (OSError, ValueError):
        return Path(os.path.abspath(path))


def _inside(inner: Path, outer: Path) -> bool:
    return inner == outer or outer in inner.parents


def _names(paths) -> str:
    names = sorted(str(p) for p in paths)
    return ", ".join(names[:3]) + (f" and {len(names) - 3} more" if len(names) > 3 else "")


def _holds_output(entry: Path, limit: int = 20000) -> bool:
    """Whether ``entry`` (a file or folder) is or holds, at any depth, an output
    folder of dualsteer's own (looked for in at most ``limit`` entries)."""
    if not entry.is_dir() or entry.is_symlink():
        return False
    seen = 0
    for folder, dirs, files in os.walk(entry):
        if set(files) & set(MARKED_FILES) and folder_kind(folder) is not None:
            return True
        seen += len(dirs) + len(files)
        if seen > limit:
            return False
    return False


def kept_entries(path: Path) -> list[Path]:
    """The entries of an output folder that replacing it as a whole keeps: the
    ones that are or hold another output folder of dualsteer's own (e.g.
    ``RUN/measured``, written by ``dualsteer measure`` into a run folder)."""
    return [entry for entry in sorted(Path(path).iterdir()) if _holds_output(entry)]


def _check_ancestors(path: Path, where: str) -> None:
    """The nearest existing folder above ``path`` is a folder (not a file in the
    middle of the path) and writable."""
    for ancestor in Path(os.path.abspath(path)).parents:
        if ancestor.exists():
            if not ancestor.is_dir():
                raise OutputFolderError(f"{where}: {ancestor} is a file, not a folder")
            if not os.access(ancestor, os.W_OK | os.X_OK):
                raise OutputFolderError(f"{where}: cannot write into {ancestor} (permission denied)")
            return


def check_output_path(path: str | Path, kind: str, inputs=()) -> None:
    """The checks of an output path that hold for every command, with or without
    ``--force``: every existing part of the path is a folder and the place is
    writable; it is not the output folder of another command (``kind`` is the
    command's own, :data:`KINDS`); it holds none of the command's ``inputs``
    (files or folders, symlinks resolved) at any depth and is none of them.
    Raises :class:`OutputFolderError` (one line)."""
    if kind not in KINDS:
        raise ValueError(f"unknown kind of output folder {kind!r}")
    path = Path(path)
    try:
        _check_output_path(path, kind, inputs)
    except OSError as exc:
        raise OutputFolderError(f"{path}: output folder: cannot use it ({exc.strerror or exc})") from None


def _check_output_path(path: Path, kind: str, inputs) -> None:
    where = f"{path}: output folder"
    if "\0" in str(path):
        raise OutputFolderError(f"{path!r}: output folder: not a usable folder name (a NUL byte)")
    _check_ancestors(path, where)
    if path.is_dir() and not os.access(path, os.W_OK | os.X_OK):
        raise OutputFolderError(f"{where}: cannot write into it (permission denied)")
    found = folder_kind(path) if path.is_dir() else None
    if found is not None and found[0] != kind:
        raise OutputFolderError(
            f"{where}: holds the output of `dualsteer {found[0]}`; `dualsteer {kind}` replaces or "
            f"writes into only its own output folders (--force does not change that); choose another folder")
    target = _resolved(path)
    held = [Path(p) for p in inputs if p is not None and _inside(_resolved(Path(p)), target)]
    if held:
        raise OutputFolderError(f"{where}: holds {_names(held)}, an input of this command; writing "
                                f"the output there could replace it; choose another folder")


def check_output_folder(path: str | Path, force: bool = False, *, kind: str, inputs=()) -> str:
    """Raise :class:`OutputFolderError` unless the output of command ``kind`` may be
    written to ``path`` (call it before any long work); returns its
    :func:`output_folder_state`.  The rules (docs/errors.md): a new or empty
    folder, or an earlier output folder of the same command, which is replaced
    as a whole; a folder holding other files only with ``force``, which writes in
    among them (never over them); never the output folder of another command or a folder that
    holds one of the command's ``inputs`` (:func:`check_output_path`).  Replacing
    an earlier output folder keeps the output folders of other commands inside it
    (:func:`kept_entries`)."""
    path = Path(path)
    try:
        return _check_output_folder(path, force, kind, inputs)
    except OSError as exc:
        raise OutputFolderError(f"{path}: output folder: cannot use it ({exc.strerror or exc})") from None


def _check_output_folder(path: Path, force: bool, kind: str, inputs) -> str:
    check_output_path(path, kind, inputs)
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
    if state == "other" and (path / INDEX_FILES[kind]).exists():
        raise OutputFolderError(
            f"{path}: output folder: holds a {INDEX_FILES[kind]} that dualsteer did not write, which "
            f"--force would replace; choose another folder")
    if state == "shared" and not force:
        raise OutputFolderError(
            f"{path}: output folder: a run was written into it among other files (with --force); "
            f"--force (force=True) to write into it again, or choose another folder")
    return state


def install_run_folder(tmp: Path, out: Path, state: str) -> None:
    """Put the finished run folder ``tmp`` in place at ``out`` (``state`` from
    :func:`check_output_folder`; ``tmp`` must lie next to ``out``).  Replacing an
    earlier output folder keeps its :func:`kept_entries` (moved into the new one)."""
    cwd = Path.cwd().resolve()
    holds_cwd = out.exists() and (cwd == out.resolve() or out.resolve() in cwd.parents)
    kept = kept_entries(out) if state == "run" else []
    clash = sorted(e.name for e in kept if (tmp / e.name).exists())
    if state == "other":
        clash = sorted(f.name for f in tmp.iterdir() if (out / f.name).exists())
    if clash:
        raise OutputFolderError(f"{out}: output folder: holds {', '.join(clash[:3])}, which dualsteer "
                                f"did not write here and the new output would replace; nothing written; "
                                f"choose another folder")
    if state == "missing":
        os.rename(tmp, out)
    elif state in ("empty", "run") and not holds_cwd:
        old = out.parent / f".dualsteer-old-{uuid.uuid4().hex[:12]}"
        os.rename(out, old)
        moved = []
        try:
            os.rename(tmp, out)
            for entry in kept:
                os.rename(old / entry.name, out / entry.name)
                moved.append(entry.name)
        except BaseException:
            for name in moved:
                os.rename(out / name, old / name)
            if out.exists():
                os.rename(out, tmp)
            os.rename(old, out)
            raise
        shutil.rmtree(old, ignore_errors=True)
    else:                           # among other files (force), or the current folder
        if state == "run":
            keep = {e.name for e in kept}
            for entry in out.iterdir():
                if entry.name in keep:
                    continue
                shutil.rmtree(entry) if entry.is_dir() and not entry.is_symlink() else entry.unlink()
        for f in sorted(tmp.iterdir()):
            os.replace(f, out / f.name)
        tmp.rmdir()


def run_marker(kind: str, shared: bool = False) -> dict:
    """The value of :data:`RUN_MARKER` in the index file of an output folder of ``kind``."""
    if kind not in KINDS:
        raise ValueError(f"unknown kind of output folder {kind!r}")
    return {"format": RUN_FORMAT, "kind": kind, "shared": bool(shared)}


@contextmanager
def output_folder(out_dir: str | Path, force: bool = False, *, kind: str, inputs=()):
    """Write an output folder of command ``kind`` all or nothing: checks
    ``out_dir`` (:func:`check_output_folder`, with the command's ``inputs``),
    yields a temporary folder next to it and the :data:`RUN_MARKER` value for
    the index file, and puts the folder in place (:func:`install_run_folder`,
    not interrupted by a signal: :func:`~dualsteer.runtime.interrupt.deferred`)
    when the block finishes; an exception in the block (a signal too) leaves
    ``out_dir`` as it was.  OS errors become :class:`OutputFolderError`."""
    from ..interrupt import deferred

    out_dir = Path(out_dir)
    target = out_dir.resolve() if out_dir.is_symlink() else out_dir
    state = check_output_folder(target, force, kind=kind, inputs=inputs)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=".dualsteer-", dir=target.parent))
    except OSError as exc:
        raise OutputFolderError(f"{out_dir}: output folder: cannot create it "
                                f"({exc.strerror or exc})") from None
    try:
        yield tmp, run_marker(kind, shared=state in ("other", "shared"))
        with deferred():
            install_run_folder(tmp, target, check_output_folder(target, force, kind=kind, inputs=inputs))
    except OSError as exc:
        raise OutputFolderError(f"{out_dir}: output folder: cannot write it "
                                f"({exc.strerror or exc})") from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def check_output_file(path: str | Path, inputs=(), what: str = "output file") -> Path:
    """An output file (not a folder) that a command may write: its folder's path
    checked like an output folder's ancestors, and not one of the command's
    ``inputs``.  Raises :class:`OutputFolderError` (one line)."""
    path = Path(path)
    if "\0" in str(path):
        raise OutputFolderError(f"{path!r}: {what}: not a usable file name (a NUL byte)")
    if path_kind(path) == "unusable":
        raise OutputFolderError(f"{path}: {what}: not a usable file name")
    if path.is_dir():
        raise OutputFolderError(f"{path}: {what}: is a folder, not a file")
    _check_ancestors(path, f"{path}: {what}")
    target = _resolved(path)
    if any(_resolved(Path(p)) == target for p in inputs if p is not None):
        raise OutputFolderError(f"{path}: {what}: is an input of this command; choose another file")
    return path


def write_output_file(path: str | Path, text: str, inputs=(), what: str = "output file") -> Path:
    """Write a text file all or nothing (``name.tmp``, then renamed into place)."""
    from ..interrupt import deferred

    path = check_output_file(path, inputs, what)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text(text)
        with deferred():
            os.replace(tmp, path)
    except OSError as exc:
        raise OutputFolderError(f"{path}: {what}: cannot write it ({exc.strerror or exc})") from None
    return path
