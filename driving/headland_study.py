"""``ds.headland``: a headland study's cases (:mod:`.headland_spec`) searched
(:func:`.headland.search`) in this process or on a Dask cluster of the sweep
machinery, and its output folder: ``headland.csv`` (one row per mode and
pattern), ``runs.csv`` (every closed-loop run), ``summary.json``,
``headland.png`` (the headland each run needed against its radius) and
``outlines.png`` (each case's narrowest swept outline)."""
from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass
from pathlib import Path as FilePath

import numpy as np

from .headland import START_BEFORE_END, HeadlandResult, search
from .headland_spec import HeadlandSpec, load_headland

__all__ = ["HeadlandStudy", "headland", "run_cases"]

RUN_COLUMNS = ("mode", "pattern", "radius", "succeeded", "needed_m", "planned_m", "furthest_part", "lateral_m",
               "heading_rad", "speed_m_s", "max_lateral_m", "simulated_s", "wall_s", "why")


def run_cases(cases, workers: int = 1) -> list[HeadlandResult]:
    """:func:`search` of every case: in this process (``workers`` 1) or one task
    per case on a local Dask cluster of ``workers`` processes (``dualsteer.studies.sweep.connect``)."""
    if workers <= 1 or len(cases) == 1:
        return [search(c) for c in cases]
    from dualsteer.studies.sweep import connect

    with connect(None, min(workers, len(cases))) as client:
        futures = client.map(search, cases, pure=False)
        return client.gather(futures)


@dataclass
class HeadlandStudy:
    """The answers (``results``: one :class:`HeadlandResult` per mode and pattern) of a study ``spec``."""

    spec: HeadlandSpec
    results: list

    def rows(self) -> list[dict]:
        out = []
        for r in self.results:
            b = r.best
            out.append({"mode": r.mode, "pattern": r.pattern, "headland_m": r.width_m, "radius_m": r.radius_m,
                        "planned_m": b.planned_m if b else math.nan, "furthest_part": b.furthest_part if b else "",
                        "lateral_m": b.lateral_m if b else math.nan, "heading_rad": b.heading_rad if b else math.nan,
                        "speed_m_s": b.speed_m_s if b else math.nan,
                        "max_lateral_m": b.max_lateral_m if b else math.nan, "runs": len(r.runs),
                        "wall_s": r.wall_s, "why": r.why})
        return out

    def text(self) -> str:
        lines = ["mode          pattern      headland [m]  radius [m]  runs  wall [s]  furthest"]
        for row in self.rows():
            if math.isfinite(row["headland_m"]):
                lines.append(f"{row['mode']:<13} {row['pattern']:<12} {row['headland_m']:>12.3f}  "
                             f"{row['radius_m']:>10.3f}  {row['runs']:>4}  {row['wall_s']:>8.1f}  "
                             f"{row['furthest_part']}")
            else:
                lines.append(f"{row['mode']:<13} {row['pattern']:<12} {'none':>12}  {'':>10}  {row['runs']:>4}  "
                             f"{row['wall_s']:>8.1f}  {row['why']}")
        return "\n".join(lines)

    def as_dict(self) -> dict:
        case = self.spec.cases[0]
        imp = case.implement
        return {"study": "headland", "where": self.spec.where, "backend": self.spec.backend,
                "spacing_m": case.spacing, "skip": case.skip, "speed_m_s": case.speed,
                "implement": None if imp is None else {"length_m": imp.length, "width_m": imp.width,
                                                       "hitch_m": imp.hitch},
                "tyre_width_m": case.tyre_width,
                "targets": {"lateral_m": case.targets.lateral, "heading_rad": case.targets.heading,
                            "speed_m_s": case.targets.speed},
                "criterion": "the furthest point of the swept outline of tractor and implement beyond the rows' "
                             "end, minimised over the turn radius among the closed-loop turns that end on the "
                             "target row within the targets",
                "complete": all(r.feasible or r.best is None and not r.runs for r in self.results),
                "cases": [_jsonable(row) for row in self.rows()]}

    def _csv(self, rows, columns) -> str:
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=list(columns), lineterminator="\n")
        w.writeheader()
        for row in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items() if k in columns})
        return buf.getvalue()

    def run_rows(self) -> list[dict]:
        return [{k: getattr(run, k) for k in RUN_COLUMNS} for r in self.results for run in r.runs]

    def figures(self, folder: FilePath) -> list[FilePath]:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        written = []
        fig, ax = plt.subplots(figsize=(7, 5))
        for k, r in enumerate(self.results):
            if not r.runs:
                continue
            radius = np.array([run.radius for run in r.runs])
            needed = np.array([run.needed_m for run in r.runs])
            ok = np.array([run.succeeded for run in r.runs])
            line, = ax.plot(radius[ok], needed[ok], "o-", ms=3, color=f"C{k}", label=f"{r.mode}, {r.pattern}")
            ax.plot(radius[~ok], needed[~ok], "x", color=f"C{k}")
            if r.feasible:
                ax.plot([r.radius_m], [r.width_m], "*", ms=12, color=line.get_color())
        ax.set_xlabel("turn radius R [m]")
        ax.set_ylabel("headland needed m(R) [m]")
        ax.set_title("swept outline beyond the rows (x: did not end on the row; *: narrowest)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        written.append(folder / "headland.png")
        fig.savefig(written[-1], dpi=110)
        plt.close(fig)

        feasible = [r for r in self.results if r.feasible]
        if feasible:
            n = len(feasible)
            cols = min(3, n)
            fig, axes = plt.subplots((n + cols - 1) // cols, cols, figsize=(4 * cols, 4 * ((n + cols - 1) // cols)),
                                     squeeze=False)
            case = self.spec.cases[0]
            for ax, r in zip(axes.flat, feasible):
                draw_outline(ax, r.best.outline, r.best.path_xy, case.settle, case.width, r.width_m)
                ax.set_title(f"{r.mode}, {r.pattern}: {r.width_m:.2f} m (R {r.radius_m:.2f} m)", fontsize=9)
            for ax in list(axes.flat)[n:]:
                ax.axis("off")
            fig.tight_layout()
            written.append(folder / "outlines.png")
            fig.savefig(written[-1], dpi=110)
            plt.close(fig)
        return written

    def write(self, out_dir, force: bool = False, plots: bool = True) -> FilePath:
        from dualsteer.runtime.files import RUN_MARKER, output_folder

        out_dir = FilePath(out_dir)
        with output_folder(out_dir, force, kind="headland", inputs=self.spec.files) as (tmp, marker):
            (tmp / "headland.csv").write_text(self._csv(self.rows(), self.rows()[0].keys()))
            (tmp / "runs.csv").write_text(self._csv(self.run_rows(), RUN_COLUMNS))
            (tmp / "headland.txt").write_text(self.text() + "\n")
            if plots:
                self.figures(FilePath(tmp))
            (tmp / "summary.json").write_text(json.dumps({**self.as_dict(), RUN_MARKER: marker}, indent=2) + "\n")
        return out_dir


def draw_outline(ax, outline: dict, path_xy, row_length: float, width: float, headland: float) -> None:
    """The swept outline (corner traces and the rectangles every 0.25 s) on ``ax``,
    with the rows, the path and the headland's edge at ``headland`` [m] beyond the rows."""
    for y in (0.0, width):
        ax.plot([0.0, row_length], [y, y], color="0.6", lw=6, alpha=0.35, solid_capstyle="butt")
    ax.axvline(row_length, color="0.4", lw=0.8)
    ax.axvline(row_length + headland, color="C3", lw=1.0, ls="--")
    if path_xy is not None:
        ax.plot(path_xy[:, 0], path_xy[:, 1], "k--", lw=0.8)
    for name, corners in outline.items():
        colour = "C1" if name == "implement" else "C0"
        closed = np.concatenate([corners, corners[:, :1]], axis=1)
        for c in closed:
            ax.plot(c[:, 0], c[:, 1], color=colour, lw=0.3, alpha=0.35)
    ax.set_xlim(row_length - START_BEFORE_END - 2.0, row_length + headland + 1.0)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def _jsonable(row: dict) -> dict:
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in row.items()}


def headland(study, workers: int | None = None) -> HeadlandStudy:
    """The narrowest headland per steering mode and turn pattern of a study
    (a TOML file, or a table; docs/driving.md); ``workers`` overrides the file's."""
    from .headland_spec import HeadlandError

    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= 64):
        raise HeadlandError(f"headland: workers must be a whole number from 1 to 64, got {workers!r}")
    spec = load_headland(study)
    return HeadlandStudy(spec, run_cases(spec.cases, spec.workers if workers is None else workers))
