"""What a finished fit writes: the fitted parameter set (an ``extends`` TOML
with only the fitted keys, each with its estimate and 95 % interval in the
comment), report.md (estimates, intervals, correlations, iterations, what
could not be identified, plots), fit.json (estimates and covariance in SI, the
format the sweeps take) and the figures."""
from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
from dualsteer.runtime.files import RUN_MARKER, output_folder


def fit_figure(fit, test: int = 0):
    """Measured (dots) and simulated (line) per fitted channel of one test, residuals beside."""
    from dualsteer.runtime.viewing import plots  # noqa: F401  (shows Figures inline in Jupyter)
    from matplotlib.figure import Figure
    rows = fit.evaluation.rows[test]
    units = fit.evaluation.runs[test].result.units()
    fig = Figure(figsize=(10, 2.0 * len(rows) + 0.8))
    axes = fig.subplots(len(rows), 2, squeeze=False, gridspec_kw={"width_ratios": [3, 1.3]})
    for (name, t, y, _sl, sim), (a, b) in zip(rows, axes):
        a.plot(t, y, ".", ms=2, color="0.5", label="measured")
        a.plot(t, sim, "-", lw=1.2, color="C0", label="fitted model")
        a.set_ylabel(f"{name}\n[{units.get(name, '')}]", fontsize=8)
        a.grid(True, alpha=0.3)
        b.plot(t, y - sim, ".", ms=2, color="C3")
        b.axhline(0, color="k", lw=0.6)
        b.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    axes[0, 0].set_title(f"test {fit.calibration.tests[test].name}: measured vs simulated", fontsize=9)
    axes[0, 1].set_title("residual (measured - simulated)", fontsize=9)
    axes[-1, 0].set_xlabel("t [s]")
    axes[-1, 1].set_xlabel("t [s]")
    fig.tight_layout()
    return fig


def correlation_figure(fit):
    from dualsteer.runtime.viewing import plots  # noqa: F401  (shows Figures inline in Jupyter)
    from matplotlib.figure import Figure
    keys, R = fit.correlation()
    fig = Figure(figsize=(1.0 + 0.7 * len(keys), 0.6 + 0.6 * len(keys)))
    ax = fig.subplots()
    im = ax.imshow(R, vmin=-1, vmax=1, cmap="RdBu_r")
    ax.set_xticks(range(len(keys)))
    ax.set_yticks(range(len(keys)))
    ax.set_xticklabels([str(i + 1) for i in range(len(keys))])
    ax.set_yticklabels([f"{i + 1} {k}" for i, k in enumerate(keys)], fontsize=7)
    for i in range(len(keys)):
        for j in range(len(keys)):
            ax.text(j, i, f"{R[i, j]:+.2f}", ha="center", va="center", fontsize=6)
    fig.colorbar(im, ax=ax, shrink=0.8)
    ax.set_title("correlation of the estimates", fontsize=9)
    fig.tight_layout()
    return fig


def _toml_value(v):
    return repr(float(v)) if not isinstance(v, list) else "[" + ", ".join(repr(float(x)) for x in v) + "]"


def fitted_toml(fit, target: Path) -> str:
    """An ``extends`` parameter file with only the fitted keys."""
    params = fit.calibration.params
    base = Path(params.path) if params.path else None
    rel = os.path.relpath(base.resolve(), target.parent.resolve()) if base else None
    lines = ["# Fitted by `dualsteer calibrate` from " + (str(fit.calibration.path) if fit.calibration.path
                                                          else "a calibration table") + ".",
             "# Only the fitted keys; everything else comes from the extended set.",
             "# Each comment: estimate and 95 % interval (linearised, from the IDAS sensitivities).", ""]
    if rel:
        lines += [f'extends = "{rel}"', ""]
    lines.append(f'description = "{params.description} (calibrated)"')
    fitted = fit.parameter_set()
    groups: dict[str, list[str]] = {}
    comments = {}
    for d, row in zip(fit.directions, fit.table()):
        if not row["identifiable"]:
            continue
        for key in d.keys:
            comments[key] = (f"fitted {row['estimate']:.6g} {d.unit}, 95 % [{row['low']:.6g}, {row['high']:.6g}]"
                             + (f" (tied to {d.name})" if key != d.name else ""))
            base_key = key.split("[")[0]
            table, _, leaf = base_key.rpartition(".")
            groups.setdefault(table, []).append(base_key)
    written = set()
    for table, keys in sorted(groups.items(), key=lambda kv: kv[0] != ""):
        lines += ["", f"[{table}]"] if table else [""]
        for key in keys:
            if key in written:
                continue
            written.add(key)
            value = fitted.get(key)
            value = value.tolist() if isinstance(value, np.ndarray) else value
            notes = "; ".join(c for k, c in comments.items() if k.split("[")[0] == key)
            lines.append(f"{key.rpartition('.')[2]} = {_toml_value(value)}   # {notes}")
    return "\n".join(lines) + "\n"


def fit_json(fit) -> dict:
    keys, C = fit.covariance()
    params, ties = {}, {}
    for d, v, ok in zip(fit.directions, fit.estimate, fit.identifiable):
        if ok:
            params[d.name] = float(v)
            if len(d.keys) > 1:
                ties[d.name] = list(d.keys[1:])
    _, C_plain = fit.covariance(plain=True)
    return {"parameters": params, "covariance": {"keys": keys, "matrix": C.tolist()},
            "covariance_plain": {"keys": keys, "matrix": C_plain.tolist()}, "problems": list(fit.problems),
            "channels": [f.as_dict() for f in fit.channel_fits],
            "ties": ties,
            "unidentifiable": [d.name for d, ok in zip(fit.directions, fit.identifiable) if not ok],
            "cost": fit.cost, "samples": fit.samples, "iterations": len(fit.iterations) - 1}


def report_md(fit, figures: list[str]) -> str:
    cal = fit.calibration
    L = ["# Calibration report", "",
         f"Calibration file: `{cal.path}`; parameter set `{cal.params.path}`; {len(cal.tests) + len(cal.static)} "
         "test(s): " + ", ".join([f"{t.name} ({t.scenario.name}, {t.measurement.path})" for t in cal.tests]
                                 + [f"{t.name} (static: {len(t.weighings)} weighings, {t.path})"
                                    for t in cal.static]) + ".", "",
         f"{fit.samples} samples, final cost {fit.cost:.6g} (0.5 x sum of squared noise-normalised residuals; "
         f"about {fit.samples / 2:.0f} expected for a model that explains the data to the noise), "
         f"{len(fit.iterations) - 1} iterations, {fit.wall_time:.1f} s.", "",
         "## Estimates", "", "| parameter | start | estimate | 95 % interval | 95 % interval, fixed ones exact | "
         "unit |", "|---|---|---|---|---|---|"]
    for row in fit.table():
        if row["identifiable"]:
            L.append(f"| {row['key']} | {row['start']:.6g} | {row['estimate']:.6g} | {row['low']:.6g} .. "
                     f"{row['high']:.6g} | {row['plain_low']:.6g} .. {row['plain_high']:.6g} | {row['unit']} |")
        else:
            L.append(f"| {row['key']} | {row['start']:.6g} | **not identifiable** (kept at the start value) | - "
                     f"| - | {row['unit']} |")
    L += ["", "The 95 % interval carries the uncertainty of the parameters kept fixed (their prior, else "
          "their bounds: consider covariance); the next column is the plain one, as if those were exact."]
    if fit.problems:
        L += ["", "## Not to be trusted", ""] + [f"- **{p}**" for p in fit.problems]
    if fit.offsets:
        L += ["", "Sensor offsets (estimated per test):", "", "| test | channel | offset | +- (1 sd) |",
              "|---|---|---|---|"]
        for (t, ch), (v, sd) in fit.offsets.items():
            L.append(f"| {t} | {ch} | {v:.4g} | {sd:.2g} |")
    if fit.channel_fits:
        L += ["", "## Lack of fit per channel and test", "",
              "Noise-normalised residuals: chi-square per sample (about 1 when the model explains the channel), "
              "lag-1 autocorrelation and Durbin-Watson (about 0 and 2 for white residuals), Ljung-Box p.", "",
              "| test | channel | samples | chi-square per sample | lag-1 | Durbin-Watson | Ljung-Box p | explained |",
              "|---|---|---|---|---|---|---|---|"]
        for f in fit.channel_fits:
            L.append(f"| {f.test} | {f.channel} | {f.samples} | {f.chi2_per_sample:.3g} | {f.lag1:+.2f} | "
                     f"{f.durbin_watson:.2f} | {f.ljung_box_p:.2g} | {'yes' if f.explained else '**no**'} |")
        if fit.calibration.loss == "huber":
            L += ["", f"Huber's loss (threshold {fit.calibration.huber_threshold:g} noise sd): the statistics count a "
                      "residual beyond the threshold as the threshold; samples beyond it: " + (", ".join(
                          f"{f.channel} in {f.test} {f.beyond}" for f in fit.channel_fits if f.beyond) or "none") + "."]
        bad = [f for f in fit.channel_fits if not f.explained]
        L += [""] + ([f"- **{f.words()[0].upper() + f.words()[1:]}**; its noise level is re-estimated "
                      f"(x {f.noise_factor:.3g}) for the intervals." for f in bad] if bad else
                     ["The model explains every channel to its stated noise."])
    if fit.notes:
        L += ["", "## What the data cannot tell apart", ""] + [f"- {n}" for n in fit.notes]
    keys, R = fit.correlation()
    if len(keys) > 1:
        L += ["", "## Correlations", "", "| | " + " | ".join(str(i + 1) for i in range(len(keys))) + " |",
              "|---" * (len(keys) + 1) + "|"]
        for i, k in enumerate(keys):
            L.append(f"| {i + 1} {k} | " + " | ".join(f"{x:+.2f}" for x in R[i]) + " |")
    L += ["", "## Iterations", ""] + [f"- {n}" for n in fit.run_notes] + [""] * bool(fit.run_notes) + [
        "| iteration | shooting | cost | largest step (scaled) | damping / line-search step | largest continuity "
        "defect (scaled) |", "|---|---|---|---|---|---|"]
    for h in fit.iterations:
        damping = f"{h['lambda']:.2g}" if "lambda" in h else f"step x {h['alpha']:.3g}"
        defect = f"{h['defect']:.3g}" if "defect" in h else "-"
        L.append(f"| {h['iteration']} | {h.get('shooting', 'single')} | {h['cost']:.6g} | {h['step']:.3g} | {damping} "
                 f"| {defect} |")
    L += ["", "## Figures", ""] + [f"![{f}]({f})" for f in figures]
    return "\n".join(L) + "\n"


def write_fit(fit, out_dir, force: bool = False, extra: dict | None = None) -> Path:
    """Write fitted.toml, report.md, fit.json and the figures (and ``extra``: file name ->
    text) into ``out_dir``, all or nothing, by the rules of run folders
    (:func:`runtime.files.run.output_folder`)."""
    out = Path(out_dir)
    with output_folder(out, force, kind="calibrate", inputs=fit.calibration.files()) as (tmp, marker):
        figures = []
        for k, test in enumerate(fit.calibration.tests):
            name = f"fit_{k + 1}_{test.name}.png"
            fit_figure(fit, k).savefig(tmp / name, dpi=80)
            figures.append(name)
        if int(fit.identifiable.sum()) > 1:
            correlation_figure(fit).savefig(tmp / "correlation.png", dpi=90)
            figures.append("correlation.png")
        (tmp / "fitted.toml").write_text(fitted_toml(fit, out / "fitted.toml"))
        (tmp / "fit.json").write_text(json.dumps({**fit_json(fit), RUN_MARKER: marker}, indent=2) + "\n")
        (tmp / "report.md").write_text(report_md(fit, figures))
        for name, text in (extra or {}).items():
            (tmp / name).write_text(text)
    return out
