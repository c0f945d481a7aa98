"""Force and moment against slip as a tyre rig logs them (``dualsteer
tyre-fit rig.csv``): a CSV file with a header row naming its columns, one
measured point a row, SI units (TYDEX names; docs/tyres.md):

* inputs ``FZ`` [N] load, ``SA`` [rad] slip angle, ``SL`` [1] longitudinal slip,
  ``IA`` [rad] inclination (camber), TNO's ISO signs (as in a ``.tir`` file);
* measured ``FX`` [N], ``FY`` [N], ``MZ`` [N m]: at least one of them.

Bad files end in one line naming the file, the line and the column."""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from dualsteer.runtime.errors import InputError, shown
from dualsteer.runtime.files import read_csv

INPUTS = ("FZ", "SA", "SL", "IA")
OUTPUTS = ("FX", "FY", "MZ")
UNITS = {"FZ": "N", "SA": "rad", "SL": "1", "IA": "rad", "FX": "N", "FY": "N", "MZ": "N m"}
MAX_ROWS = 1_000_000


class RigError(InputError):
    """A bad rig data file (one line: file, line, column)."""


@dataclass(frozen=True)
class RigData:
    """Columns by name (INPUTS and the measured OUTPUTS present), the file."""

    path: Path
    columns: dict[str, np.ndarray]

    @property
    def measured(self) -> tuple[str, ...]:
        return tuple(c for c in OUTPUTS if c in self.columns)

    def __len__(self) -> int:
        return len(self.columns["FZ"])


def load_rig(path: str | Path) -> RigData:
    """Read and check a rig file (module docstring)."""
    path = Path(path)
    rows = [r for r in read_csv(path, RigError, "rig data file") if any(c.strip() for c in r)]
    if not rows:
        raise RigError(f"{path}: line 1: no header row (columns {', '.join(INPUTS + OUTPUTS)})")
    header = [c.strip().upper() for c in rows[0]]
    for k, name in enumerate(header):
        if name not in UNITS:
            raise RigError(f"{path}: line 1, column {k + 1}: {shown(rows[0][k])} is not a column of rig data "
                           f"(allowed: {', '.join(f'{c} [{UNITS[c]}]' for c in UNITS)})")
        if header.index(name) != k:
            raise RigError(f"{path}: line 1, column {k + 1}: column {name} given twice")
    missing = [c for c in INPUTS if c not in header]
    if missing:
        raise RigError(f"{path}: line 1: column {missing[0]} [{UNITS[missing[0]]}] missing (needed: "
                       f"{', '.join(INPUTS)})")
    if not any(c in header for c in OUTPUTS):
        raise RigError(f"{path}: line 1: no measured column (at least one of {', '.join(OUTPUTS)})")
    if len(rows) < 2:
        raise RigError(f"{path}: line 2: no data rows")
    if len(rows) > MAX_ROWS:
        raise RigError(f"{path}: line {MAX_ROWS + 2}: more than {MAX_ROWS} data rows")
    data = np.empty((len(rows) - 1, len(header)))
    for i, row in enumerate(rows[1:], 2):
        if len(row) != len(header):
            raise RigError(f"{path}: line {i}: {len(row)} cells, the header has {len(header)}")
        for k, cell in enumerate(row):
            try:
                value = float(cell)
            except ValueError:
                value = math.nan
            if not math.isfinite(value):
                raise RigError(f"{path}: line {i}, column {k + 1} ({header[k]}): must be a finite number "
                               f"[{UNITS[header[k]]}], got {shown(cell)}")
            data[i - 2, k] = value
    columns = {name: data[:, k] for k, name in enumerate(header)}
    if np.any(columns["FZ"] <= 0):
        line = int(np.argmax(columns["FZ"] <= 0)) + 2
        raise RigError(f"{path}: line {line}, column {header.index('FZ') + 1} (FZ): the load must be > 0 [N]")
    return RigData(path, columns)


def write_rig(path: str | Path, columns: dict[str, np.ndarray]) -> None:
    """A rig file of ``columns`` (for tests and tools/)."""
    names = [c for c in (*INPUTS, *OUTPUTS) if c in columns]
    with Path(path).open("w") as fh:
        fh.write(",".join(names) + "\n")
        for row in zip(*(columns[c] for c in names)):
            fh.write(",".join(repr(float(v)) for v in row) + "\n")
