"""A sweep's output folder, written as runs finish::

    OUT/sweep.json                     what was run (the sweep file, digest, columns, units)
    OUT/design.parquet                 the planned runs (run, point, scenario, parameter values)
    OUT/runs/part-000001.parquet ...   one row per finished run (inputs, results, status, error, ...)
    OUT/series/scenario=NAME/part-000001.parquet ...   kept channels (run, t, channels), long format
    OUT/runs.parquet                   at the end: every row, sorted by run

Every file is written under a temporary name and renamed into place, and a
rows part is written only after the series part of the same runs: a sweep
killed at any moment leaves whole files, and on resume the runs that have a
row are done, series parts without their rows part are removed and the other
runs are run again.  A lock (``OUT/.lock``) keeps two sweeps out of one folder.
"""
from __future__ import annotations

import fcntl
import json
import os
import re
import time
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from dualsteer.runtime.files import OutputFolderError, check_output_path

from .spec import SweepError

MANIFEST = "sweep.json"
DESIGN = "design.parquet"
RUNS = "runs.parquet"
PART = re.compile(r"part-(\d{6})\.parquet")
FIXED_COLUMNS = [("run", pa.int64()), ("point", pa.int64()), ("scenario", pa.string())]
STATUS_COLUMNS = [("status", pa.string()), ("error", pa.string()), ("simulated_time", pa.float64()),
                  ("steps", pa.int64()), ("wall_time", pa.float64()), ("worker", pa.string())]
STATUSES = ("complete", "incomplete", "failed")


def _atomic_parquet(table: pa.Table, path: Path) -> None:
    tmp = path.with_name(f".tmp-{os.getpid()}-{path.name}")
    pq.write_table(table, tmp)
    os.replace(tmp, path)


def _atomic_text(text: str, path: Path) -> None:
    tmp = path.with_name(f".tmp-{os.getpid()}-{path.name}")
    tmp.write_text(text)
    os.replace(tmp, path)


def row_schema(parameter_columns: list[str], result_columns: list[str], units: dict) -> pa.Schema:
    fields = [pa.field(n, t) for n, t in FIXED_COLUMNS]
    fields += [pa.field(c, pa.float64()) for c in parameter_columns]
    fields += [pa.field(n, t) for n, t in STATUS_COLUMNS]
    fields += [pa.field(c, pa.float64()) for c in result_columns]
    return pa.schema(fields, metadata={"units": json.dumps(units)})


def _is_scratch(p: Path) -> bool:
    """What a sweep killed before its manifest was written can leave behind."""
    return (p.name in (".lock", DESIGN) or p.name.startswith(".tmp-")
            or p.name == "runs" and p.is_dir() and not any(p.iterdir()))


def folder_state(path: Path, digest: str, resume: bool, inputs=()) -> str:
    """'new' or 'resume' for the output folder, or a SweepError; writes nothing.
    The path is checked like every command's (:func:`check_output_path`: no file
    in the middle, writable, not another command's output, none of the sweep's
    ``inputs`` inside)."""
    try:
        check_output_path(path, "sweep", inputs)
    except OutputFolderError as exc:
        raise SweepError(f"--out {exc}") from None
    if path.exists() and not path.is_dir():
        raise SweepError(f"--out {path}: is a file, not a folder")
    if not path.exists():
        return "new"
    manifest = path / MANIFEST
    if not manifest.exists():
        if all(_is_scratch(p) for p in path.iterdir()):
            return "new"
        raise SweepError(f"--out {path}: exists and is not a sweep folder (no {MANIFEST}); choose another --out")
    try:
        old = json.loads(manifest.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise SweepError(f"--out {path}: {MANIFEST} is unreadable ({exc})") from None
    if not resume:
        raise SweepError(f"--out {path}: holds a sweep already ({old.get('name')!r}); pass --resume to "
                         "continue it, or choose another --out")
    if old.get("digest") != digest:
        raise SweepError(f"--out {path}: holds a different sweep ({old.get('name')!r}, digest "
                         f"{old.get('digest')}; this one {digest}): its sweep file, scenarios or parameters "
                         "changed; choose another --out")
    return "resume"


class SweepStore:
    def __init__(self, path: Path, schema: pa.Schema, keep: list[str], flush_seconds: float):
        self.path = Path(path)
        self.schema = schema
        self.keep = list(keep)
        self.flush_seconds = flush_seconds
        self._rows: list[dict] = []
        self._series: list[tuple[int, str, dict]] = []
        self._last_flush = time.monotonic()
        self._lock_fh = None
        self.next_part = 1
        self.done: set[int] = set()
        self.counts = dict.fromkeys(STATUSES, 0)

    # ------------------------------------------------------------ opening
    @classmethod
    def open(cls, path: Path, manifest: dict, design_table: dict, schema: pa.Schema, keep: list[str],
             flush_seconds: float, state: str) -> SweepStore:
        store = cls(path, schema, keep, flush_seconds)
        store.path.mkdir(parents=True, exist_ok=True)
        store._lock()
        if state == "new":
            for p in store.path.iterdir():
                if _is_scratch(p) and p.name != ".lock":
                    p.unlink()
            (store.path / "runs").mkdir(exist_ok=True)
            _atomic_parquet(pa.table(design_table), store.path / DESIGN)
            _atomic_text(json.dumps(manifest, indent=1, default=str) + "\n", store.path / MANIFEST)
        else:
            store._recover()
        return store

    def _lock(self):
        fh = open(self.path / ".lock", "a+")
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            fh.seek(0)
            holder = fh.read().strip()
            fh.close()
            raise SweepError(f"--out {self.path}: another sweep is writing to it (process {holder or '?'})") from None
        fh.seek(0)
        fh.truncate()
        fh.write(str(os.getpid()))
        fh.flush()
        self._lock_fh = fh

    def close(self):
        if self._lock_fh is not None:
            fcntl.flock(self._lock_fh, fcntl.LOCK_UN)
            self._lock_fh.close()
            self._lock_fh = None

    def _parts(self, folder: Path) -> dict[int, Path]:
        return {int(m.group(1)): p for p in folder.glob("part-*.parquet") if (m := PART.fullmatch(p.name))}

    def _recover(self):
        """Resume: drop temporary files and series parts whose rows part is
        missing; the runs with a row are done."""
        for p in self.path.rglob(".tmp-*"):
            p.unlink()
        rows = self._parts(self.path / "runs")
        series = self.path / "series"
        if series.exists():
            for folder in series.iterdir():
                for k, p in self._parts(folder).items():
                    if k not in rows:
                        p.unlink()
        if rows:
            self.next_part = max(rows) + 1
            table = pq.read_table(self.path / "runs", columns=["run", "status"])
            for run, status in zip(table["run"].to_pylist(), table["status"].to_pylist()):
                if run not in self.done:
                    self.done.add(run)
                    self.counts[status] = self.counts.get(status, 0) + 1

    # ------------------------------------------------------------ writing
    def add(self, run_info: dict, outcome: dict) -> None:
        """Buffer a finished run (``run_info``: run, point, scenario and parameter values)."""
        row = {**run_info, **outcome["row"]}
        self._rows.append(row)
        if outcome.get("series") is not None and self.keep:
            self._series.append((row["run"], row["scenario"], outcome["series"]))
        self.done.add(row["run"])
        self.counts[row["status"]] = self.counts.get(row["status"], 0) + 1

    def due(self) -> bool:
        return bool(self._rows) and (time.monotonic() - self._last_flush >= self.flush_seconds
                                     or len(self._rows) >= 512)

    def flush(self) -> None:
        """Write the buffered runs: their series parts first, then their rows part."""
        if not self._rows:
            return
        k = self.next_part
        self.next_part += 1
        by_scenario: dict[str, list] = {}
        for run, scenario, series in self._series:
            by_scenario.setdefault(scenario, []).append((run, series))
        for scenario, items in by_scenario.items():
            folder = self.path / "series" / f"scenario={scenario}"
            folder.mkdir(parents=True, exist_ok=True)
            cols = {"run": np.concatenate([np.full(len(s["t"]), r, dtype=np.int64) for r, s in items]),
                    "t": np.concatenate([s["t"] for _, s in items])}
            for c in self.keep:
                cols[c] = np.concatenate([s[c] for _, s in items])
            _atomic_parquet(pa.table(cols), folder / f"part-{k:06d}.parquet")
        names = self.schema.names
        columns = {n: [r.get(n) for r in self._rows] for n in names}
        for f in self.schema:
            if pa.types.is_floating(f.type):
                columns[f.name] = [float("nan") if v is None else v for v in columns[f.name]]
        _atomic_parquet(pa.table(columns, schema=self.schema), self.path / "runs" / f"part-{k:06d}.parquet")
        self._rows, self._series = [], []
        self._last_flush = time.monotonic()

    # ------------------------------------------------------------ reading
    def table(self) -> pa.Table:
        return read_rows(self.path, self.schema)

    def finalize(self) -> Path:
        """``runs.parquet``: every row, sorted by run (rewritten from the parts)."""
        self.flush()
        table = self.table()
        _atomic_parquet(table, self.path / RUNS)
        return self.path / RUNS


def read_rows(path: Path, schema: pa.Schema | None = None) -> pa.Table:
    """Every row part of a sweep folder, sorted by run."""
    runs = Path(path) / "runs"
    parts = sorted(p for p in runs.glob("part-*.parquet") if PART.fullmatch(p.name))
    if not parts:
        if schema is None:
            schema = pq.read_schema(Path(path) / RUNS) if (Path(path) / RUNS).exists() else pa.schema([])
        return schema.empty_table()
    table = pa.concat_tables([pq.read_table(p) for p in parts])
    if schema is not None:
        table = table.cast(schema)
    return table.sort_by("run")
