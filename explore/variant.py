"""What "Save" writes besides the run: the parameter variant as an ``extends``
file (only the keys that differ from the file it extends) and the scenario as
run (its file's keys with the app's values, naming the variant)."""
from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from pathlib import Path

from dualsteer.runtime.files import load_parameters

VARIANT = "variant.toml"        # the file names in a saved run folder
SCENARIO = "scenario.toml"


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        if isinstance(v, float) and not math.isfinite(v):
            raise ValueError(f"not a finite number: {v}")
        return repr(float(v)) if isinstance(v, float) else str(v)
    if isinstance(v, str):
        return json.dumps(v)          # a TOML basic string (JSON's escapes are TOML's)
    if isinstance(v, Mapping):
        return "{ " + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + " }"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if hasattr(v, "tolist"):
        return _value(v.tolist())
    raise TypeError(f"no TOML form for {type(v).__name__}")


def _key(k: str) -> str:
    bare = k.replace("_", "").replace("-", "").isalnum()
    return k if bare else json.dumps(k)


def changed_keys(params) -> dict:
    """Key -> value of every key of ``params`` that differs from its file
    (``params.path``; every key when it has none)."""
    raw = params.raw()
    if params.path is None:
        return raw
    base = load_parameters(params.path, params.model).raw()
    return {k: v for k, v in raw.items() if base.get(k) != v}


def variant_toml(params, folder: Path, note: str = "") -> str:
    """The ``extends`` parameter file of ``params`` to be written in ``folder``."""
    lines = ["# Saved by ds.explore" + (f": {note}" if note else "") + ".",
             "# Only the keys that differ from the extended set; units as in that file (SI).", ""]
    if params.path is not None:
        rel = os.path.relpath(Path(params.path).resolve(), Path(folder).resolve())
        lines.append(f"extends = {_value(rel)}")
    description = (params.description + " " if params.description else "") + "(explored variant)"
    lines.append(f"description = {_value(description)}")
    lines.append("")
    for key, value in changed_keys(params).items():
        lines.append(f"{'.'.join(_key(p) for p in key.split('.'))} = {_value(value)}")
    return "\n".join(lines) + "\n"


def scenario_toml(table: Mapping, params_file: str, note: str = "") -> str:
    """A scenario file of ``table`` (a scenario's keys) that runs with ``params_file``."""
    table = {**table, "params": params_file}
    lines = ["# Saved by ds.explore" + (f": {note}" if note else "") + ".", ""]
    sections = {k: v for k, v in table.items() if isinstance(v, Mapping)}
    for key, value in table.items():
        if key not in sections:
            lines.append(f"{_key(key)} = {_value(value)}")
    for name, section in sections.items():
        lines += ["", f"[{_key(name)}]"]
        lines += [f"{_key(k)} = {_value(v)}" for k, v in section.items()]
    return "\n".join(lines) + "\n"
