"""Whether a scenario is one by path (``[path]``, ``[vineyard]``, ``[speed]``,
``[driver]`` or ``[implement]``, docs/driving.md): the question ``dualsteer simulate`` asks of every
scenario before it runs, so it reads the file's keys and imports nothing of the
driver (a scenario with inputs runs without loading :mod:`dualsteer.driving`'s
paths and loop)."""
from __future__ import annotations

from os import PathLike

from dualsteer.runtime.errors import InputError
from dualsteer.runtime.files import ScenarioError, read_toml, resolve

__all__ = ["DRIVING_KEYS", "is_driven"]

DRIVING_KEYS = ("path", "vineyard", "speed", "driver", "implement")


def is_driven(source) -> bool:
    """Whether a scenario (a file, a bundled name or a table) has a path to drive; a
    file that cannot be read, or a value that names no file, is not (the scenario
    loader then reports its fault)."""
    if isinstance(source, dict):
        return any(k in source for k in DRIVING_KEYS)
    if not isinstance(source, (str, PathLike)):      # not a scenario at all: the loader says so
        return False
    try:
        table = read_toml(resolve(source, "scenarios"), ScenarioError)
    except InputError:
        return False
    return any(k in table for k in DRIVING_KEYS)
