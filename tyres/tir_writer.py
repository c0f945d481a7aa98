"""Writing an MF 6.1 ``.tir`` property file: the sections and keys that
``dualsteer.runtime.files.tir`` reads, SI units, FITTYP 61."""
from __future__ import annotations

from pathlib import Path

from dualsteer.runtime.files.tir import OPTIONAL, REQUIRED

HEADER_KEYS = {"MDI_HEADER": {"FILE_TYPE": "'tir'", "FILE_VERSION": "3.0", "FILE_FORMAT": "'ASCII'"},
               "UNITS": {"LENGTH": "'meter'", "FORCE": "'newton'", "ANGLE": "'radians'", "MASS": "'kg'",
                         "TIME": "'second'"},
               "MODEL": {"FITTYP": "61", "PROPERTY_FILE_FORMAT": "'MF61'"}}
ORDER = ("DIMENSION", "OPERATING_CONDITIONS", "VERTICAL", "SCALING_COEFFICIENTS", "LONGITUDINAL_COEFFICIENTS",
         "OVERTURNING_COEFFICIENTS", "LATERAL_COEFFICIENTS", "ROLLING_COEFFICIENTS", "ALIGNING_COEFFICIENTS")


def tir_text(values: dict[str, float], comments: dict[str, str] | None = None, title: str = "") -> str:
    """The text of a property file holding ``values`` (key -> number; every
    key of REQUIRED must be there), ``comments`` after keys (``$ ...``)."""
    comments = comments or {}
    lines = [f"! : COMMENT : {line}" for line in title.splitlines()] if title else []
    for section, keys in HEADER_KEYS.items():
        lines.append(f"[{section}]")
        lines += [f"{k:<24s} = {v}" for k, v in keys.items()]
    for section in ORDER:
        keys = [k for k in (*REQUIRED.get(section, ()), *OPTIONAL.get(section, ())) if k in values]
        if not keys:
            continue
        lines.append(f"${'-' * 60}{section.lower()}")
        lines.append(f"[{section}]")
        for k in keys:
            note = f"   $ {comments[k]}" if k in comments else ""
            lines.append(f"{k:<24s} = {values[k]:<22.15g}{note}".rstrip())
    return "\n".join(lines) + "\n"


def write_tir(path: str | Path, values: dict[str, float], comments: dict[str, str] | None = None,
              title: str = "") -> Path:
    path = Path(path)
    path.write_text(tir_text(values, comments, title))
    return path
