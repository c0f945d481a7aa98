"""The ``[mhe]`` table of an estimation file (``method = "mhe"``): the window,
the shift and the optimiser's effort per shift (estimation/mhe.py).

::

    method = "mhe"
    [mhe]
    window = 1.0          # [s] the horizon: the measurements of the last `window` seconds
    shift = 0.1           # [s] the window moves by this much per solve (a multiple of 1/rate)
    iterations = 3        # IPOPT iterations per shift (warm-started from the window before, shifted)
    first_iterations = 20 # IPOPT iterations of the first window (from the prior and a plain prediction)
    substeps = 1          # BDF steps per filter interval (the transcription's resolution)
    output = "filtered"   # or "smoothed": each time from the last window that holds it (offline)
"""
from __future__ import annotations

from typing import Annotated, Literal

import msgspec
from dualsteer.runtime.files import Fault, Table, integer, number

MAX_NODES = 2000      # nodes of one window (window x rate x substeps): the NLP's size


class MheTable(Table):
    """``[mhe]``: moving-horizon estimation (with method = "mhe")."""
    what = "must be a table (window, shift, iterations, first_iterations, substeps, output)"
    window: Annotated[float, number(gt=0, le=10.0, unit="s", doc="the horizon: the measurements of the last "
                                                                 "window seconds")] = 1.0
    shift: Annotated[float, number(gt=0, le=10.0, unit="s", doc="the window moves by this much per solve")] = 0.1
    iterations: Annotated[int, integer(ge=1, le=1000, allowed="must be an integer from 1 to 1000",
                                       doc="IPOPT iterations per shift")] = 3
    first_iterations: Annotated[int, integer(ge=1, le=1000, allowed="must be an integer from 1 to 1000",
                                             doc="IPOPT iterations of the first window")] = 20
    substeps: Annotated[int, integer(ge=1, le=20, allowed="must be an integer from 1 to 20",
                                     doc="BDF steps per filter interval")] = 1
    output: Annotated[Literal["filtered", "smoothed"], msgspec.Meta(
        description="each time's estimate from the first window that ends at or after it (filtered: the "
                    "measurements up to then) or from the last window that holds it (smoothed, offline)")] \
        = "filtered"

    def check(self, model):
        if self.shift > self.window * (1 + 1e-12):
            raise Fault("shift", f"must be at most the window ({self.window:g} s), got {self.shift:g}")


def check_mhe(spec: MheTable, rate: float, where: str, error) -> None:
    """The window and shift against the filter rate: whole numbers of intervals, the window's nodes bounded."""
    for key, value in (("window", spec.window), ("shift", spec.shift)):
        steps = value * rate
        if abs(steps - round(steps)) > 1e-6 * max(1.0, steps) or round(steps) < 1:
            raise error(f"{where}: key 'mhe.{key}': must be a whole number (>= 1) of filter intervals "
                        f"(1/rate = {1 / rate:g} s), got {value:g} s")
    nodes = round(spec.window * rate) * spec.substeps
    if nodes > MAX_NODES:
        raise error(f"{where}: key 'mhe.window': {spec.window:g} s at {rate:g} Hz with {spec.substeps} substep(s) "
                    f"is {nodes} nodes (allowed: at most {MAX_NODES}); shorten the window or lower the rate")
