"""The fitted samples of a test (the measured channels of the calibration, in
its windows and its scenario's span) and the simulated channels at them."""
from __future__ import annotations

import numpy as np


def fitted_samples(cal, test) -> dict:
    """Channel name -> (times [s], measured values, ChannelSpec) of ``test``:
    the samples of every fitted channel within the test's windows and its
    scenario's duration."""
    sampled = {}
    for ch in cal.channels:
        if ch.name not in test.measurement.channels:
            continue
        ser = test.measurement.channels[ch.name]
        keep = np.zeros(len(ser.t), dtype=bool)
        for a, b in test.windows:
            keep |= (ser.t >= a) & (ser.t <= b)
        keep &= (ser.t >= 0) & (ser.t <= test.scenario.duration)
        if keep.any():
            sampled[ch.name] = (ser.t[keep], ser.values[keep], ch)
    return sampled


def fitted_span(cal, test) -> float:
    """[s] from the first to the last fitted sample of ``test`` (0 without samples)."""
    times = [t for t, _, _ in fitted_samples(cal, test).values()]
    if not times:
        return 0.0
    return float(max(t[-1] for t in times) - min(t[0] for t in times))


def channel_columns(model, name: str, outputs: np.ndarray, states: np.ndarray) -> np.ndarray:
    """Column ``name`` of the output channels (first) or of the states (axis 1 of
    either array; works for values and for sensitivity blocks alike)."""
    if name in model.output_names:
        return outputs[:, model.output_names.index(name)]
    return states[:, model.state_index[name]]
