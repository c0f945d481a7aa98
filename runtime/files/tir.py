"""MF-Tyre property files (``.tir``, the TNO/ADAMS format that Simcenter, Adams,
Chrono and CarSim read): the Magic Formula 6.1 coefficients of a tyre, read
with one-line errors naming the file, the section and the key
(``SECTION.KEY``).

The format: INI-like text, ``[SECTION]`` headers, ``KEY = VALUE`` lines, values
numbers or quoted strings (``'meter'``), comments after ``$`` or ``!`` (a line
starting with either is a comment).  What is read (docs/tyres.md):

* [UNITS] names the file's LENGTH, FORCE, MASS and TIME units: every
  dimensional value the reader keeps is converted to SI by its dimension
  (:mod:`.tir_units` lists the unit names and each key's dimension; the MF
  coefficients are dimensionless and kept as written); ANGLE must be radians
  (a file in degrees is refused: the coefficients multiply angles in radians);
* [MODEL] FITTYP must be 61 (MF 6.1);
* the sections of a handling model ([DIMENSION], [OPERATING_CONDITIONS],
  [VERTICAL], [SCALING_COEFFICIENTS], [LONGITUDINAL_COEFFICIENTS],
  [LATERAL_COEFFICIENTS], [ALIGNING_COEFFICIENTS], [OVERTURNING_COEFFICIENTS],
  [ROLLING_COEFFICIENTS]) are checked key by key: a key the format does not
  have there is an error, and so is a missing key that dualsteer's MF 6.1
  model uses (``REQUIRED``); values must be finite numbers;
* other sections of the format (the header, ranges, inertia, structural and
  contact-patch data, turn slip, the [SHAPE] table) are accepted and not read;
  an unknown section is an error; their values (e.g. FZMIN, FZMAX) are not
  converted;
* of [MODEL], FITTYP is checked and LONGVL and VXLOW are kept (speeds, [m/s])
  where they are numbers.
"""
from __future__ import annotations

import difflib
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

import msgspec

from ..errors import InputError, quoted, shown
from .schema import Fault, Table, number, validate
from .textfile import read_text
from .tir_units import NAMES, UNESTABLISHED, si_factor, si_factors, unit_problem


class TirError(InputError):
    """A bad ``.tir`` property file (one line: file, section.key, what is allowed)."""


# The keys dualsteer's MF 6.1 model uses (derive/mf61.py KEYS["combined"]; tests/test_tir.py
# checks that the generated model's mf61.* parameters are exactly these), by section.
REQUIRED = {
    "DIMENSION": ("UNLOADED_RADIUS",),
    "OPERATING_CONDITIONS": ("INFLPRES", "NOMPRES"),
    "VERTICAL": ("FNOMIN",),
    "SCALING_COEFFICIENTS": ("LFZO", "LCX", "LMUX", "LEX", "LKX", "LHX", "LVX", "LCY", "LMUY", "LEY", "LKY",
                             "LKYC", "LKZC", "LHY", "LVY", "LTR", "LRES", "LXAL", "LYKA", "LVYKA"),
    "LONGITUDINAL_COEFFICIENTS": ("PCX1", "PDX1", "PDX2", "PDX3", "PEX1", "PEX2", "PEX3", "PEX4", "PKX1", "PKX2",
                                  "PKX3", "PHX1", "PHX2", "PVX1", "PVX2", "PPX1", "PPX2", "PPX3", "PPX4", "RBX1",
                                  "RBX2", "RBX3", "RCX1", "REX1", "REX2", "RHX1"),
    "LATERAL_COEFFICIENTS": ("PCY1", "PDY1", "PDY2", "PDY3", "PEY1", "PEY2", "PEY3", "PEY4", "PEY5", "PKY1",
                             "PKY2", "PKY3", "PKY4", "PKY5", "PKY6", "PKY7", "PHY1", "PHY2", "PVY1", "PVY2", "PVY3",
                             "PVY4", "PPY1", "PPY2", "PPY3", "PPY4", "PPY5", "RBY1", "RBY2", "RBY3", "RBY4",
                             "RCY1", "REY1", "REY2", "RHY1", "RHY2", "RVY1", "RVY2", "RVY3", "RVY4", "RVY5", "RVY6"),
    "ALIGNING_COEFFICIENTS": ("QBZ1", "QBZ2", "QBZ3", "QBZ4", "QBZ5", "QBZ9", "QBZ10", "QCZ1", "QDZ1", "QDZ2",
                              "QDZ3", "QDZ4", "QDZ6", "QDZ7", "QDZ8", "QDZ9", "QDZ10", "QDZ11", "QEZ1", "QEZ2",
                              "QEZ3", "QEZ4", "QEZ5", "QHZ1", "QHZ2", "QHZ3", "QHZ4", "PPZ1", "PPZ2"),
}
# Further keys of the format in the sections that are checked (read, not used by the model).
OPTIONAL = {
    "DIMENSION": ("WIDTH", "ASPECT_RATIO", "RIM_RADIUS", "RIM_WIDTH"),
    "OPERATING_CONDITIONS": (),
    "VERTICAL": ("VERTICAL_STIFFNESS", "VERTICAL_DAMPING", "MC_CONTOUR_A", "MC_CONTOUR_B", "BREFF", "DREFF",
                 "FREFF", "Q_RE0", *(f"Q_V{i}" for i in (1, 2)), "Q_FZ2", "Q_FCX", "Q_FCY", "Q_CAM", "PFZ1", "Q_FCY2",
                 "Q_CAM1", "Q_CAM2", "Q_CAM3", "Q_FYS1", "Q_FYS2", "Q_FYS3", "BOTTOM_OFFST", "BOTTOM_STIFF"),
    "SCALING_COEFFICIENTS": ("LS", "LSGKP", "LSGAL", "LGYR", "LMX", "LVMX", "LMY", "LMP", "LMUV", "LKYG", "LCZ",
                             "LMPHI", "LMUX_STAR", "LMUY_STAR"),
    "LONGITUDINAL_COEFFICIENTS": ("PTX1", "PTX2", "PTX3"),
    "LATERAL_COEFFICIENTS": ("PHY3", "PTY1", "PTY2"),
    "ALIGNING_COEFFICIENTS": ("QBZ6", "SSZ1", "SSZ2", "SSZ3", "SSZ4", "QTZ1", "MBELT"),
    "OVERTURNING_COEFFICIENTS": tuple(f"QSX{i}" for i in range(1, 15)) + ("PPMX1",),
    "ROLLING_COEFFICIENTS": tuple(f"QSY{i}" for i in range(1, 9)),
}
MODEL_KEYS = ("PROPERTY_FILE_FORMAT", "TYPE", "FUNCTION_NAME", "N_TIRE_STATES", "USE_MODE", "HMAX_LOCAL",
              "TIME_SWITCH_INTEG", "USER_SUB_ID", "FITTYP", "MFSAFE1", "MFSAFE2", "MFSAFE3", "VXLOW", "LONGVL",
              "TYRESIDE")
UNITS = {key: tuple(names) for key, names in NAMES.items()}      # the unit names of [UNITS] (tir_units.py)
SPEEDS = ("LONGVL", "VXLOW")                                     # the [MODEL] keys kept
# sections of the format that hold nothing the handling model reads
IGNORED = ("MDI_HEADER", "SHAPE", "TYRE_CONDITIONS", "INERTIA", "STRUCTURAL", "CONTACT_PATCH",
           "INFLATION_PRESSURE_RANGE", "VERTICAL_FORCE_RANGE", "LONG_SLIP_RANGE", "SLIP_ANGLE_RANGE",
           "INCLINATION_ANGLE_RANGE", "TURNSLIP_COEFFICIENTS", "TEMPERATURE_COEFFICIENTS", "TIRE_CONDITIONS",
           "LOADED_RADIUS_COEFFICIENTS")
TO_PARAMETERS = {"UNLOADED_RADIUS": "tyre.radius", "VERTICAL_STIFFNESS": "tyre.vertical_stiffness",
                 "VERTICAL_DAMPING": "tyre.vertical_damping"}


class Units(Table):
    LENGTH: str = "meter"
    FORCE: str = "newton"
    ANGLE: str = "radians"
    MASS: str = "kg"
    TIME: str = "second"

    def check(self, context):
        for key in UNITS:
            problem = unit_problem(key, getattr(self, key))
            if problem:
                raise Fault(key, problem)

    def as_dict(self) -> dict[str, str]:
        return {key: getattr(self, key) for key in UNITS}


def _model_check(self, context):
    if self.FITTYP != 61:
        name = {6: "PAC2002", 52: "MF 5.2", 5: "MF 5.2", 62: "MF 6.2", 21: "MF 2002"}.get(self.FITTYP, "")
        got = int(self.FITTYP) if float(self.FITTYP).is_integer() else self.FITTYP
        raise Fault("FITTYP", f"this reader reads MF 6.1 property files (FITTYP = 61), got {shown(got)}"
                              + (f" ({name})" if name else ""))


Model = msgspec.defstruct("Model", [("FITTYP", Annotated[float, number(doc="MF version")]),
                                    *[(k, Any, msgspec.UNSET) for k in MODEL_KEYS if k != "FITTYP"]],
                          bases=(Table,), namespace={"check": _model_check}, kw_only=True, forbid_unknown_fields=True)


def _section(name: str):
    value = Annotated[float, number()]
    fields = [(k, value) for k in REQUIRED.get(name, ())] + [(k, value, msgspec.UNSET) for k in OPTIONAL[name]]
    return msgspec.defstruct(name.title().replace("_", ""), fields, bases=(Table,), kw_only=True,
                             forbid_unknown_fields=True)


def _file_schema():
    fields = [("UNITS", Units, Units()), ("MODEL", Model)]
    fields += [(name, _section(name)) if name in REQUIRED else (name, _section(name), msgspec.UNSET)
               for name in OPTIONAL]
    fields += [(name, dict[str, Any], msgspec.UNSET) for name in IGNORED]
    return msgspec.defstruct("TirFile", fields, bases=(Table,), kw_only=True, forbid_unknown_fields=True)


SCHEMA = _file_schema()


@dataclass(frozen=True)
class TyreProperties:
    """The coefficients of a ``.tir`` file by key (``PCX1``) and the file."""

    path: Path
    values: dict[str, float]

    def parameters(self) -> dict[str, float]:
        """The parameter-file keys the file sets: ``mf61.<KEY>`` for each
        coefficient the model uses, and tyre.radius (UNLOADED_RADIUS),
        tyre.vertical_stiffness and tyre.vertical_damping where given."""
        out = {f"mf61.{k}": self.values[k] for keys in REQUIRED.values() for k in keys if k != "UNLOADED_RADIUS"}
        out.update({key: self.values[k] for k, key in TO_PARAMETERS.items() if k in self.values})
        return out


def parse(text: str, where: str) -> dict[str, dict[str, Any]]:
    """Sections -> key -> value (float, or str for a quoted or non-numeric
    value) of a property file's text; lines of the [SHAPE] table (no ``=``) are
    skipped; a key line before any section, or a line that is neither, is an
    error naming its line."""
    sections: dict[str, dict[str, Any]] = {}
    current = None
    for number_, raw in enumerate(text.splitlines(), 1):
        line = _without_comment(raw).strip()
        if not line:
            continue
        if line.startswith("["):
            if not line.endswith("]") or not line[1:-1].strip():
                raise TirError(f"{where}: line {number_}: a section header must be [NAME], got {shown(line)}")
            current = line[1:-1].strip().upper()
            if current not in SCHEMA.__struct_fields__:
                known = SCHEMA.__struct_fields__
                close = difflib.get_close_matches(current, known, n=3) or list(known[:6]) + ["..."]
                raise TirError(f"{where}: line {number_}: section [{shown(current)[1:-1]}]: not a section of an "
                               f"MF 6.1 property file ({len(known)} known, e.g. {', '.join(close)}; docs/tyres.md)")
            if current in sections:
                raise TirError(f"{where}: line {number_}: section [{current}] appears twice")
            sections[current] = {}
            continue
        if current == "SHAPE" or (current in IGNORED and "=" not in line):
            continue
        if "=" not in line:
            raise TirError(f"{where}: line {number_}: expected KEY = VALUE, got {shown(line)}")
        key, value = (part.strip() for part in line.split("=", 1))
        if current is None:
            raise TirError(f"{where}: line {number_}: key {quoted(key)} before the first [SECTION]")
        key = key.upper()
        if not key:
            raise TirError(f"{where}: line {number_}: a key is missing before '='")
        if key in sections[current]:
            raise TirError(f"{where}: key {quoted(f'{current}.{key}')}: given twice (line {number_})")
        sections[current][key] = _value(value)
    return sections


def _without_comment(line: str) -> str:
    """The line up to a ``$`` or ``!`` that is not inside a quoted string."""
    quote = False
    for k, c in enumerate(line):
        if c == "'":
            quote = not quote
        elif c in "$!" and not quote:
            return line[:k]
    return line


def _value(text: str):
    if len(text) >= 2 and text[0] == text[-1] == "'":
        return text[1:-1]
    try:
        value = float(text)
    except ValueError:
        return text
    return value if math.isfinite(value) else text


def load_tir(path: str | Path) -> TyreProperties:
    """Read and check an MF 6.1 ``.tir`` file (module docstring)."""
    path = Path(path)
    table = parse(read_text(path, TirError, "property file"), str(path))
    tree = validate(table, SCHEMA, str(path), TirError)
    factors = si_factors(tree.UNITS.as_dict())
    values = {}
    for name in ("MODEL", *REQUIRED, *(s for s in OPTIONAL if s not in REQUIRED)):
        section = getattr(tree, name)
        if section is msgspec.UNSET:
            continue
        for key in SPEEDS if name == "MODEL" else section.__struct_fields__:
            value = getattr(section, key)
            if value is msgspec.UNSET or (name == "MODEL" and not isinstance(value, (int, float))):
                continue
            if key in UNESTABLISHED and set(factors.values()) != {1.0}:
                units = ", ".join(f"{d} = {u!r}" for d, u in tree.UNITS.as_dict().items())
                raise TirError(f"{path}: key {quoted(f'{name}.{key}')}: its unit is not established in a file that "
                               f"is not SI ([UNITS] {units}); remove it or give the file in SI")
            values[key] = float(value) * si_factor(key, factors)
    return TyreProperties(path, values)
