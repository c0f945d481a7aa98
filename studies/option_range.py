"""A command-line value or range, ``VALUE`` or ``START:STOP:STEP`` (STOP included
when it lies on the grid), as the study commands take them (``dualsteer
stability --speeds``, ``dualsteer tipover --gamma``), and the range of the
articulation angle they accept."""
from __future__ import annotations

import math

import numpy as np
from dualsteer.runtime.errors import InputError, shown

# [deg] the Vega 85's articulation stroke: |gamma| of a steady turn or a tip-over point
ARTICULATION_LIMIT_DEG = 34.0


def option_range(option: str, text: str, unit: str, most: int, example: str) -> np.ndarray:
    """The values of ``text`` [``unit``]; :class:`InputError` (one line naming
    ``option``) for text that is not a number or a range, a range with STEP <= 0 or
    STOP < START, more than ``most`` values, or values that are not finite."""
    try:
        values = [float(v) for v in text.split(":")]
    except ValueError:
        raise InputError(f"{option}: expected VALUE or START:STOP:STEP in {unit} (e.g. {example}), "
                         f"got {shown(text)}") from None
    if len(values) == 1:
        grid = np.array(values)
    elif len(values) == 3:
        start, stop, step = values
        if not all(math.isfinite(v) for v in values):
            raise InputError(f"{option}: values must be finite, got {shown(text)}")
        if not (step > 0 and stop >= start):
            raise InputError(f"{option}: need STEP > 0 and STOP >= START, got {shown(text)}")
        span = (stop - start) / step                  # inf for a step of 1e-320
        if not span + 1 <= most:
            raise InputError(f"{option}: too many values: STEP {step:g} from START to STOP makes "
                             f"{span + 1:.3g} (at most {most}), got {shown(text)}")
        count = int(math.floor(span + 1e-9)) + 1
        grid = start + step * np.arange(count)
    else:
        raise InputError(f"{option}: expected VALUE or START:STOP:STEP in {unit} (e.g. {example}), "
                         f"got {shown(text)}")
    if not np.all(np.isfinite(grid)):
        raise InputError(f"{option}: values must be finite, got {shown(text)}")
    return grid


def check_articulation(option: str, degrees) -> None:
    """Articulation angles [deg] within the central cylinders' stroke
    (:data:`ARTICULATION_LIMIT_DEG`), else :class:`InputError` naming ``option``."""
    values = np.atleast_1d(np.asarray(degrees, dtype=float))
    if not np.all(np.abs(values) < ARTICULATION_LIMIT_DEG):
        worst = float(values[np.argmax(np.abs(values))])
        raise InputError(f"{option}: angles must lie within the articulation's stroke "
                         f"(|gamma| < {ARTICULATION_LIMIT_DEG:g} deg), got {worst:g} deg")
