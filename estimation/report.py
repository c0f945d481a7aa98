"""The output folder of ``dualsteer estimate`` (all or nothing, by the rules of
output folders: runtime/files/run.py ``output_folder``, kind ``estimate``):

* ``estimated.csv``: ``t``, then every output channel and every state that is
  no output (as trajectory.csv), each followed by ``sd(<name>)``, its standard
  deviation; then the normalised wheel loads ``<wheel>.load`` with their sd,
  the tip-over ``margin``, ``sd(margin)`` and ``margin_lower`` (its lower
  2-sigma bound) for a model with wheels; the ``[parameters]`` estimated
  jointly and ``sd(<name>)``;
* ``units.json``;
* ``summary.json``: status (``complete`` or ``incomplete`` with the cause),
  steps, wall time and real-time factor, the samples, rejected samples and NIS
  per sensor, the outages, the tip-over warning, the estimated parameters
  (:func:`.parameters.summary`), and against a truth (``--truth``)
  the NEES statistics and the RMS errors of the key channels;
* the figures (:mod:`.plots`).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from dualsteer.runtime.files import RUN_MARKER, output_folder

from . import parameters
from .consistency import check_truth_folder, nees_summary, nis_summary, rms_errors
from .tipover import truth_loads, wheel_loads


def columns(estimate) -> list[str]:
    model = estimate.model
    return model.output_names + [s for s in model.state_names if s not in model.output_names]


def table(estimate) -> tuple[list[str], np.ndarray]:
    """(header, data) of estimated.csv."""
    header, data = ["t"], [estimate.t]
    for c in columns(estimate):
        header += [c, f"sd({c})"]
        data += [estimate.channel(c), estimate.sd(c)]
    loads = wheel_loads(estimate)
    if loads is not None:
        for j, w in enumerate(loads.wheels):
            header += [f"{w}.load", f"sd({w}.load)"]
            data += [loads.loads[:, j], loads.sd[:, j]]
        header += ["margin", "sd(margin)", "margin_lower"]
        data += [loads.margin, loads.margin_sd, loads.lower]
    if estimate.parameter_values is not None:
        more = parameters.columns(estimate)
        header, data = header + more[0], data + more[1]
    return header, np.column_stack(data) if len(estimate.t) else np.empty((0, len(header)))


def units(estimate) -> dict:
    model = estimate.model
    found = {"t": "s"}
    for c in columns(estimate):
        unit = model.output_units.get(c) if c in model.output_names else model.state_units.get(c, "")
        found[c] = found[f"sd({c})"] = unit or ""
    for e in estimate.config.parameters:
        found[e.name] = found[f"sd({e.name})"] = e.unit
    return found


def summary(estimate, truth=None) -> dict:
    """summary.json's content (without the output folder's marker)."""
    config = estimate.config
    span = float(estimate.t[-1] - estimate.t[0]) if len(estimate.t) > 1 else 0.0
    info = {
        "status": "complete" if estimate.complete else "incomplete",
        "failure": estimate.failure,
        "model": estimate.model.name,
        "scenario": str(config.scenario.path or config.scenario.name),
        "measured": str(config.measurement.path),
        "estimate_file": str(config.path) if config.path else None,
        "method": config.method,
        "rate_Hz": config.rate,
        "start": config.start, "end": config.end,
        "steps": len(estimate.t),
        "estimated_span_s": span,
        "wall_time_s": estimate.wall_time,
        "real_time_factor": span / estimate.wall_time if estimate.wall_time > 0 else None,
        "gate": config.gate,
        "measured_inputs": list(config.measured_inputs),
        "rejected_samples": estimate.rejected(),
        "rejected_total": int(sum(estimate.rejected().values())),
        "nis": nis_summary(estimate),
        "outages": [{"sensor": o.sensor, "start": o.start, "end": o.end, "duration": o.duration}
                    for o in estimate.outages],
    }
    if "mhe" in estimate.info:
        info["mhe"] = estimate.info["mhe"]
    if estimate.parameter_values is not None:
        info["parameters"] = parameters.summary(estimate, truth)
        info["parameters_clipped"] = estimate.parameters_clipped
    loads = wheel_loads(estimate)
    if loads is not None:
        info["tipover"] = {"threshold": loads.threshold, "warning_time": loads.warning_time,
                           "smallest_normalised_wheel_load": loads.smallest(),
                           "smallest_lower_2sd": float(loads.lower.min()),
                           "reference": "static load of each wheel on level ground, articulation straight"}
    if truth is not None:
        against = {"run": str(getattr(truth, "path", "") or ""), "nees": nees_summary(estimate, truth),
                   "rms_errors": rms_errors(estimate, truth)}
        true_loads = truth_loads(estimate, truth)
        if true_loads is not None and loads is not None:
            k, j = np.unravel_index(np.argmin(true_loads), true_loads.shape)
            est = loads.smallest()
            against["smallest_normalised_wheel_load"] = {
                "truth": float(true_loads[k, j]), "truth_time": float(truth.t[k]),
                "truth_wheel": loads.wheels[j], "estimate": est["value"], "estimate_sd": est["sd"],
                "within_2sd": bool(abs(est["value"] - true_loads[k, j]) <= 2 * est["sd"])}
        info["truth"] = against
    return info


def write_estimate(estimate, out_dir, *, truth=None, plots: bool = True, force: bool = False) -> Path:
    """The output folder (module docstring) at ``out_dir``; ``truth``: a run
    folder (``load_run``) of the simulated truth."""
    out = Path(out_dir)
    if truth is not None:
        check_truth_folder(estimate.model, truth, str(getattr(truth, "path", "truth")))
    inputs = list(estimate.config.files()) + ([Path(truth.path)] if getattr(truth, "path", None) else [])
    info = summary(estimate, truth)
    with output_folder(out, force, kind="estimate", inputs=inputs) as (tmp, marker):
        header, data = table(estimate)
        np.savetxt(tmp / "estimated.csv", data, delimiter=",", header=",".join(header), comments="", fmt="%.10g")
        (tmp / "units.json").write_text(json.dumps(units(estimate), indent=1) + "\n")
        if plots:
            from .plots import figures
            for name, fig in figures(estimate, truth).items():
                fig.savefig(tmp / name, dpi=90)
        (tmp / "summary.json").write_text(json.dumps(info | {RUN_MARKER: marker}, indent=2) + "\n")
    return out
