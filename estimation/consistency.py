"""Consistency of the filter: the normalised innovation squared (NIS) of every
sensor sample, and, against the simulated truth (a run folder of the same
model), the normalised estimation error squared of the differential states,
NEES = e^T P^-1 e, at the truth's output times that are filter steps, with
its two-sided 95 % chi-square band (as many degrees of freedom as
differential states), and the RMS errors of channels against the truth."""
from __future__ import annotations

import numpy as np
from dualsteer.runtime.errors import InputError, quoted, shown

from .gating import band

MATCH = 1e-9           # [s] a truth time this close to a filter step is at it
# the channels whose RMS errors summary.json reports (those the model has)
KEY_CHANNELS = ("FL.alpha", "FR.alpha", "BL.alpha", "BR.alpha", "FL.Fy", "FR.Fy", "BL.Fy", "BR.Fy",
                "FL.Fz", "FR.Fz", "BL.Fz", "BR.Fz", "gamma_dot", "gamma", "V1.x", "V1.y", "theta", "theta_dot")


def matched(estimate, truth) -> tuple[np.ndarray, np.ndarray]:
    """(rows of the estimate, rows of the truth) at common times."""
    tt = np.asarray(truth.t, dtype=float)
    k = np.clip(np.searchsorted(estimate.t, tt - MATCH), 0, max(len(estimate.t) - 1, 0))
    ok = np.abs(estimate.t[k] - tt) <= MATCH if len(estimate.t) else np.zeros(len(tt), bool)
    return k[ok], np.flatnonzero(ok)


def check_truth_folder(model, truth, where: str) -> None:
    """The truth is a run folder of the same model with every differential state."""
    if getattr(truth, "model_name", model.name) != model.name:
        raise InputError(f"{where}: a run of model {shown(truth.model_name)}, the estimate is of model {model.name}")
    missing = [s for s, a in zip(model.state_names, model.algebraic) if not a and not truth.has(s)]
    if missing:
        raise InputError(f"{where}: trajectory.csv has no column {quoted(missing[0])} (a run of simulate has every "
                         "state)")


def nees(estimate, truth) -> tuple[np.ndarray, np.ndarray]:
    """(times, NEES) of the differential states against ``truth``."""
    model = estimate.model
    diff = np.flatnonzero(~model.algebraic)
    rows, trows = matched(estimate, truth)
    X = np.column_stack([np.asarray(truth.channel(model.state_names[i]), dtype=float)[trows] for i in diff])
    out = np.empty(len(rows))
    for j, k in enumerate(rows):
        e = estimate.y[k, diff] - X[j]
        s = np.sqrt(np.diag(estimate.P[k]))
        s = np.where(s > 0, s, 1.0)
        C = estimate.P[k] / np.outer(s, s)
        z = e / s
        out[j] = float(z @ np.linalg.lstsq(C, z, rcond=1e-14)[0])
    return estimate.t[rows], out


def nees_summary(estimate, truth) -> dict:
    t, values = nees(estimate, truth)
    dof = int((~estimate.model.algebraic).sum())
    lo, hi = band(dof)
    inside = (values >= lo) & (values <= hi)
    return {"dof": dof, "band_95": [lo, hi], "samples": len(values),
            "fraction_inside": float(inside.mean()) if len(values) else None,
            "fraction_above": float((values > hi).mean()) if len(values) else None,
            "median": float(np.median(values)) if len(values) else None,
            "mean": float(np.mean(values)) if len(values) else None}


def monte_carlo_nees(runs) -> dict:
    """The textbook Monte-Carlo consistency test (Bar-Shalom, Li, Kirubarajan 2001,
    5.4.2): ``runs``, pairs (estimate, truth) of N independent runs (other sensor
    noise seeds and prior draws) of one manoeuvre; at each common time the NEES
    averaged over the runs, which for a consistent filter is chi-square with N x
    dof degrees of freedom over N: the fraction of the times inside its two-sided
    95 % band, the band, the median of the averaged NEES."""
    series = [nees(est, truth) for est, truth in runs]
    if not series:
        return {"runs": 0}
    times = series[0][0]
    for t, _ in series[1:]:
        times = times[np.isin(np.round(times, 9), np.round(t, 9))]
    values = np.array([v[np.isin(np.round(t, 9), np.round(times, 9))] for t, v in series])
    n = len(series)
    dof = int((~runs[0][0].model.algebraic).sum())
    lo, hi = band(n * dof)
    mean = values.mean(axis=0)
    inside = (mean >= lo / n) & (mean <= hi / n)
    return {"runs": n, "dof": dof, "samples": len(times), "band_95": [lo / n, hi / n],
            "fraction_inside": float(inside.mean()) if len(times) else None,
            "fraction_above": float((mean > hi / n).mean()) if len(times) else None,
            "median": float(np.median(mean)) if len(times) else None}


def nis_summary(estimate) -> dict:
    """Per sensor: updates, rejected, mean NIS / dof and the fraction in its 95 % band (accepted samples)."""
    out = {}
    for name in dict.fromkeys(r.sensor for r in estimate.records):
        recs = [r for r in estimate.records if r.sensor == name]
        good = [r for r in recs if r.accepted]
        inside = [band(r.dof)[0] <= r.nis <= band(r.dof)[1] for r in good]
        out[name] = {"samples": len(recs), "rejected": len(recs) - len(good),
                     "mean_nis_per_dof": float(np.mean([r.nis / r.dof for r in good])) if good else None,
                     "fraction_in_band_95": float(np.mean(inside)) if good else None}
    return out


def rms_errors(estimate, truth, channels=KEY_CHANNELS) -> dict:
    """RMS error and mean sd of each of ``channels`` (those of the model) against the truth."""
    model = estimate.model
    rows, trows = matched(estimate, truth)
    found = {}
    for c in channels:
        if (c not in model.output_names and c not in model.state_index) or not truth.has(c):
            continue
        err = estimate.channel(c)[rows] - np.asarray(truth.channel(c), dtype=float)[trows]
        sd = estimate.sd(c)[rows]
        found[c] = {"rms_error": float(np.sqrt(np.mean(err ** 2))) if len(err) else None,
                    "mean_sd": float(np.mean(sd)) if len(sd) else None,
                    "fraction_within_2sd": float(np.mean(np.abs(err) <= 2 * sd)) if len(err) else None,
                    "unit": model.output_units.get(c) or model.state_units.get(c, "")}
    return found
