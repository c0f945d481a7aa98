"""Logged streams with clocks of their own (``[streams.<name>]`` in calib.toml):
GNSS, CAN and analogue inputs are rarely synchronised, and a GNSS receiver's
position is typically 20 to 100 ms late against the CAN bus.

A stream's time offset tau (per test) is what its time stamps are late by: the
sample stamped t was measured at t - tau.  The simulated channel is then
s(t - tau) = s(t) - tau s'(t) + O(tau^2 s''), linear in tau to first order: tau
is a linear nuisance parameter like a sensor offset, with the column
-s'(t) / noise over the stream's samples (single shooting projects it out,
multiple shooting carries it as a decision variable), s' the simulated channel's
rate by second-order differences over the simulation's output grid (every
fitted sample time of the test).  The neglected term tau^2 s'' / 2 is 0.3 mm
for a GNSS position 40 ms late in a turn of 3 m radius at 1 m/s (noise 2 cm);
far larger offsets than the signals' time scales allow are not for this model
of them.
"""
from __future__ import annotations

import numpy as np


def stream_of(cal) -> dict[str, str]:
    """Channel -> the declared stream that logs it."""
    return {name: stream for stream, channels in cal.streams.items() for name in channels}


def rate(t: np.ndarray, values: np.ndarray) -> np.ndarray:
    """[unit/s] d values / dt on the grid ``t`` (second-order differences, one-sided at the ends)."""
    if len(t) < 3:
        return np.gradient(values, t) if len(t) == 2 else np.zeros_like(values)
    return np.gradient(values, t, edge_order=2)


def label(stream: str) -> str:
    """How a stream's time offset is named in the report and fit.json."""
    return f"time offset of stream {stream} [s]"
