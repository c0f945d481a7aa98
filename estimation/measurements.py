"""Measurement models: the calibration's sensor models (calibration/sensors.py)
read the other way round, as the filter's h(y, y') and its noise R.

A sensor measures channels of a run (output channels or states, as in
trajectory.csv); its model here: the channel's value, at a point fixed on
the body for a sensor with a ``point`` (a GNSS antenna: the body's position
plus R(yaw, pitch, roll) (point - cm), as calibration/antenna.py), plus its
known ``bias``; R = noise^2 per channel.  A sensor's samples at logged time t
are of time t - ``time_offset`` (its clock runs ahead by the offset).  Input
channels (valve commands, wheel torques) are no measurements: they drive the
prediction (estimation/config.py puts them into the scenario's inputs).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from dualsteer.runtime.viewing import rotation

ANGLES = ("yaw", "pitch", "roll")


@dataclass
class SensorModel:
    """One sensor's measured channels and their samples (times already shifted
    by its time offset): ``values[k]`` the sample at ``times[k]``, NaN where a
    channel was not sampled."""

    name: str
    channels: tuple[str, ...]
    noise: float
    bias: float
    offset: float
    times: np.ndarray
    values: np.ndarray
    columns: list            # per channel: ("output", i) or ("state", i), and the pose columns of a point
    arms: list               # per channel: None, or (lever arm [m] in body axes, axis index)

    @cached_property
    def R(self) -> np.ndarray:
        """noise^2 per channel (channels x channels; made once: the filter reads it at every sample)."""
        return np.eye(len(self.channels)) * self.noise ** 2


def sensor_models(config) -> list[SensorModel]:
    """The :class:`SensorModel` of each measured sensor of ``config`` (an
    :class:`~.config.EstimateConfig`), its samples from the measurement."""
    model = config.model
    outputs = {n: i for i, n in enumerate(model.output_names)}
    found = []
    for s in config.sensors:
        channels = tuple(c for c in s.channels if c not in model.input_names)
        if not channels:
            continue
        offset = config.time_offset.get(s.name, 0.0)
        times = np.unique(np.concatenate([config.measurement[c].t for c in channels]))
        values = np.full((len(times), len(channels)), np.nan)
        for j, c in enumerate(channels):
            series = config.measurement[c]
            values[np.searchsorted(times, series.t), j] = series.values
        columns, arms = [], []
        for c in channels:
            columns.append(("output", outputs[c]) if c in outputs else ("state", model.state_index[c]))
            if s.point is not None:
                body, _, axis = c.rpartition(".")
                arm = np.asarray(s.point, dtype=float) - np.asarray(config.params.get(f"bodies.{body}.cm"), float)
                arms.append((arm, "xyz".index(axis), [outputs[f"{body}.{a}"] for a in ANGLES]))
            else:
                arms.append(None)
        found.append(SensorModel(s.name, channels, s.noise, s.bias, offset, times - offset, values, columns, arms))
    return found


def predicted(sensor: SensorModel, out: np.ndarray, y: np.ndarray) -> np.ndarray:
    """h: the sensor's channels (rows of ``out`` outputs and ``y`` states, k x ...)
    as it measures them (k x channels), bias included."""
    out, y = np.atleast_2d(out), np.atleast_2d(y)
    h = np.empty((out.shape[0], len(sensor.channels)))
    for j, ((kind, i), arm) in enumerate(zip(sensor.columns, sensor.arms)):
        h[:, j] = out[:, i] if kind == "output" else y[:, i]
        if arm is not None:
            lever, axis, pose = arm
            R = rotation(out[:, pose[0]], out[:, pose[1]], out[:, pose[2]])
            h[:, j] += R[:, axis, :] @ lever
    return h + sensor.bias


def jacobian(sensor: SensorModel, out: np.ndarray, y: np.ndarray, d_out: np.ndarray, d_y: np.ndarray,
             h0: np.ndarray) -> np.ndarray:
    """H (channels x nd): h's change along each column of (``d_out``, ``d_y``) (the
    outputs' and states' changes, n_out x nd and n x nd) from ``h0`` = h(out, y).
    A channel without a point is a row of them; a point's channel is h at the
    moved outputs less h0 (its lever arm turns with the body's angles)."""
    H = np.empty((len(sensor.channels), d_out.shape[1]))
    moved = None
    for j, ((kind, i), arm) in enumerate(zip(sensor.columns, sensor.arms)):
        if arm is None:
            H[j] = d_out[i] if kind == "output" else d_y[i]
            continue
        if moved is None:
            moved = (predicted(sensor, out[None, :] + d_out.T, y[None, :] + d_y.T) - h0).T
        H[j] = moved[j]
    return H
