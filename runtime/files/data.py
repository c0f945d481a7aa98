"""Bundled data: the parameter sets (``dualsteer.params``) and scenarios
(``dualsteer.scenarios``) that ship with the package, found by name so that they
work from an installed wheel as well as from a clone."""
from __future__ import annotations

from importlib import resources
from pathlib import Path

from ..errors import InputError

PACKAGES = {"params": "dualsteer.params", "scenarios": "dualsteer.scenarios"}


def _folder(kind: str) -> Path:
    return Path(str(resources.files(PACKAGES[kind])))


def bundled(kind: str) -> dict[str, Path]:
    """Bundled files of one kind (``"params"`` or ``"scenarios"``) by name (file stem)."""
    return {p.stem: p for p in sorted(_folder(kind).glob("*.toml"))}


def data_path(name: str) -> Path:
    """Path of a bundled parameter set or scenario: ``"vega85.toml"``,
    ``"vega85"``, ``"params/vega85.toml"``, ``"figure8"`` ..."""
    text = str(name)
    kind, _, rest = text.rpartition("/")
    stem = Path(rest).stem if rest.endswith(".toml") else rest
    kinds = [kind] if kind in PACKAGES else list(PACKAGES)
    for k in kinds:
        path = bundled(k).get(stem)
        if path is not None:
            return path
    names = ", ".join(f"{k}/{n}.toml" for k in PACKAGES for n in bundled(k))
    raise InputError(f"{text}: no such bundled file (bundled: {names})")


def resolve(path, kind: str) -> Path:
    """A file given by the user: an existing path as it is; otherwise the bundled
    file of that name (``figure8`` -> the bundled scenario); otherwise the path
    unchanged (the loader then reports it as not found)."""
    path = Path(path)
    try:
        if path.exists():
            return path
    except (OSError, ValueError):            # a name too long, a NUL byte: the loader says so
        return path
    stem = path.stem if path.suffix == ".toml" else path.name
    if path.parent == Path("."):
        found = bundled(kind).get(stem)
        if found is not None:
            return found
    return path


def resolve_near(folder: Path, name: str, kind: str) -> Path:
    """A file named inside another file (a scenario's ``params``, a parameter
    file's ``extends``, a calibration's scenario): relative to that file's
    ``folder``; else, for a plain name, the bundled file of that name
    (``params = "toy"``); else the relative path (the loader reports it)."""
    here = Path(folder) / name
    try:
        if here.exists() or Path(name).parent != Path("."):
            return here
    except (OSError, ValueError):
        return here
    found = resolve(name, kind)
    return found if found != Path(name) else here
