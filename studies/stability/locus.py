"""Root locus against speed: steady motion, linearisation and modes at each
speed of a grid, the least-damped mode, the critical speed where a mode
crosses to instability (``dualsteer stability``).

At each speed the steady motion (straight, or on a circle) is solved from
the previous one (continuation), linearised and its modes named
(:mod:`.modes`).  Modes are followed from speed to speed by their shapes
(the modal assurance criterion between neighbouring speeds, one-to-one
matching), so that each line of the root locus is one mode; a line is named
by the name its mode has most often.  Neutral modes (conserved quantities)
are listed but never count as unstable.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from dualsteer.runtime.cli import FORCE_HELP
from dualsteer.runtime.errors import InputError, finite_number, shown
from dualsteer.runtime.files import RUN_MARKER, ParameterSet, check_output_folder, output_folder, path_kind

from ..option_range import check_articulation
from .linearise import linearise
from .modes import Mode, least_damped, modes
from .steady import SteadyState, SteadyStateError, resolve_parameters, speeds_grid, steady_state


@dataclass
class SpeedPoint:
    speed: float
    steady: SteadyState
    modes: list[Mode]

    @property
    def least_damped(self) -> Mode | None:
        return least_damped(self.modes)

    @property
    def least_damped_lateral(self) -> Mode | None:
        """Among the modes of the lateral plane (snaking, jack-knife, yaw/sideslip)."""
        return least_damped(self.modes, lateral=True)


@dataclass
class Track:
    """One mode followed over the speeds (None where it was not found)."""

    name: str
    modes: list[Mode | None]


@dataclass
class StabilityResult:
    points: list[SpeedPoint]
    params: ParameterSet
    circle: float | None
    source: str
    skipped: list[tuple[float, str]] = field(default_factory=list)   # (speed, why no steady motion)

    @property
    def speeds(self) -> np.ndarray:
        return np.array([p.speed for p in self.points])

    def tracks(self) -> list[Track]:
        return track_modes(self.points)

    def least_damped(self) -> list[tuple[float, Mode]]:
        return [(p.speed, p.least_damped) for p in self.points if p.least_damped is not None]

    def minimum_damping(self) -> tuple[float, Mode] | None:
        """(speed, mode) with the smallest damping ratio over all speeds."""
        pairs = self.least_damped()
        return min(pairs, key=lambda sm: sm[1].damping_ratio) if pairs else None

    def critical_speed(self) -> dict | None:
        """The lowest speed at which a followed mode crosses from stable to unstable
        (Re(lambda) through 0, interpolated linearly between the grid speeds), or
        None if every mode is stable over the grid.  A mode already unstable at
        the lowest speed is reported with ``"from_start": True``."""
        best = None
        speeds = self.speeds
        for tr in self.tracks():
            re = [m.eigenvalue.real if m is not None and not m.neutral else np.nan for m in tr.modes]
            for k in range(len(re)):
                if np.isnan(re[k]) or re[k] <= 0:
                    continue
                if k == 0:
                    hit = {"speed": float(speeds[0]), "mode": tr.name, "from_start": True}
                elif not np.isnan(re[k - 1]) and re[k - 1] <= 0:
                    v = speeds[k - 1] + (speeds[k] - speeds[k - 1]) * (-re[k - 1]) / (re[k] - re[k - 1])
                    hit = {"speed": float(v), "mode": tr.name, "from_start": False,
                           "frequency_hz": tr.modes[k].frequency}
                else:
                    continue
                if best is None or hit["speed"] < best["speed"]:
                    best = hit
                break
        return best

    def rows(self) -> list[dict]:
        """One row per speed and (non-neutral) mode: the root locus as a table."""
        rows = []
        tracks = self.tracks()
        for k, p in enumerate(self.points):
            for t, tr in enumerate(tracks):
                m = tr.modes[k]
                if m is None:
                    continue
                rows.append({"speed": p.speed, "track": t, "track_name": tr.name, "mode": m.name,
                             "re": m.eigenvalue.real, "im": m.eigenvalue.imag,
                             "frequency_hz": m.frequency, "damping_ratio": m.damping_ratio,
                             "articulation_index": m.articulation_index})
        return rows

    def text(self) -> str:
        """The table the command prints: the least-damped mode at each speed."""
        what = f"steady turns on a circle of {self.circle:g} m" if self.circle else "straight running"
        lines = [f"{self.source}: {what}, {len(self.points)} speeds",
                 "speed   least-damped mode           f [Hz]  zeta    | least-damped lateral mode"
                 "           f [Hz]  zeta",
                 "[m/s]                                               |"]
        for p in self.points:
            m, lat = p.least_damped, p.least_damped_lateral
            row = f"{p.speed:5.2f}   {m.name[:26]:26s} {m.frequency:7.2f} {m.damping_ratio:6.3f}  | "
            if lat is not None:
                row += f"{lat.name[:32]:32s} {lat.frequency:6.2f} {lat.damping_ratio:6.3f}"
            lines.append(row)
        for v, why in self.skipped:
            lines.append(f"{v:12.2f}  (no steady motion: {why})")
        lines.append(self.verdict())
        return "\n".join(lines)

    def verdict(self) -> str:
        crit = self.critical_speed()
        low = self.minimum_damping()
        if crit is not None:
            if crit["from_start"]:
                return f"unstable from the lowest speed {crit['speed']:g} m/s: {crit['mode']}"
            return (f"critical speed {crit['speed']:.2f} m/s: {crit['mode']} becomes unstable "
                    f"({crit['frequency_hz']:.2f} Hz)")
        if low is None:
            return "no modes"
        v, m = low
        return (f"stable over {self.speeds.min():g}-{self.speeds.max():g} m/s; least damping "
                f"{m.damping_ratio:.3f} ({m.name}, {m.frequency:.2f} Hz) at {v:g} m/s")

    def summary(self) -> dict:
        crit = self.critical_speed()
        low = self.minimum_damping()
        return {
            "source": self.source, "model": self.params.model.name,
            "parameters": str(self.params.path) if self.params.path else None,
            "motion": "circle" if self.circle else "straight", "circle_radius_m": self.circle,
            "speeds_m_s": [float(v) for v in self.speeds],
            "critical_speed": crit,
            "least_damping": None if low is None else {
                "speed": low[0], "mode": low[1].name, "damping_ratio": low[1].damping_ratio,
                "frequency_hz": low[1].frequency},
            "verdict": self.verdict(),
            "skipped": [{"speed": v, "why": w} for v, w in self.skipped],
            "least_damped_by_speed": [{"speed": v, "mode": m.name, "re": m.eigenvalue.real,
                                       "im": m.eigenvalue.imag, "damping_ratio": m.damping_ratio,
                                       "frequency_hz": m.frequency} for v, m in self.least_damped()],
        }

    def figures(self) -> dict:
        import matplotlib
        if "matplotlib.pyplot" not in sys.modules:
            matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        tracks = self.tracks()
        speeds = self.speeds
        names = sorted({t.name for t in tracks if not t.name.startswith("neutral")})
        colours = {n: plt.cm.tab20(i % 20) for i, n in enumerate(names)}
        fig_rl, (ax, axz) = plt.subplots(1, 2, figsize=(13, 5.5))
        shown = set()
        for tr in tracks:
            if tr.name.startswith("neutral"):
                continue
            lam = np.array([m.eigenvalue if m is not None else np.nan for m in tr.modes])
            if np.all(np.isnan(lam.real)) or np.nanmin(lam.real) < -200:
                continue
            label = tr.name if tr.name not in shown else None
            shown.add(tr.name)
            ax.plot(lam.real, np.abs(lam.imag) / (2 * np.pi), "-", color=colours[tr.name], lw=1.5, label=label)
            ax.plot(lam.real[-1:], np.abs(lam.imag[-1:]) / (2 * np.pi), "o", color=colours[tr.name], ms=4)
            zeta = np.array([m.damping_ratio if m is not None else np.nan for m in tr.modes])
            axz.plot(speeds, zeta, "-", color=colours[tr.name], lw=1.5)
        ax.axvline(0.0, color="k", lw=0.8)
        ax.set_xlabel("Re(lambda) [1/s]")
        ax.set_ylabel("damped frequency [Hz]")
        ax.set_title(f"Root locus, {speeds.min():g} to {speeds.max():g} m/s (dot: highest speed)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="upper left")
        axz.axhline(0.0, color="k", lw=0.8)
        axz.set_xlabel("speed [m/s]")
        axz.set_ylabel("damping ratio [1]")
        axz.set_ylim(-0.2, 1.05)
        axz.set_title("Damping ratio of each mode")
        axz.grid(True, alpha=0.3)
        fig_rl.tight_layout()
        fig_ld, ax2 = plt.subplots(figsize=(7, 4))
        ld = self.least_damped()
        ax2.plot([v for v, _ in ld], [m.damping_ratio for _, m in ld], "o-", ms=3)
        for v, m in ld[:: max(1, len(ld) // 6)]:
            ax2.annotate(m.name[:28], (v, m.damping_ratio), fontsize=7, rotation=20)
        ax2.axhline(0.0, color="k", lw=0.8)
        ax2.set_xlabel("speed [m/s]")
        ax2.set_ylabel("damping ratio of the least-damped mode")
        ax2.set_title(self.verdict(), fontsize=8)
        ax2.grid(True, alpha=0.3)
        fig_ld.tight_layout()
        return {"root_locus": fig_rl, "least_damped": fig_ld}

    def inputs(self) -> list[Path]:
        """The files the study read (the parameter files; the scenario, if one was given)."""
        source = Path(self.source)
        return self.params.files() + ([source] if path_kind(source) == "file" else [])

    def write(self, out_dir: str | Path, force: bool = False) -> Path:
        """root_locus.csv, summary.json (with the run-folder marker),
        root_locus.png, least_damped.png, written to a temporary folder next to
        ``out_dir`` and moved into place (docs/errors.md: a new or empty folder
        or an earlier study folder; a folder with other files only with ``force``)."""
        out_dir = Path(out_dir)
        with output_folder(out_dir, force, kind="stability", inputs=self.inputs()) as (tmp, marker):
            rows = self.rows()
            keys = ["speed", "track", "track_name", "mode", "re", "im", "frequency_hz", "damping_ratio",
                    "articulation_index"]
            with (tmp / "root_locus.csv").open("w") as fh:
                fh.write(",".join(keys) + "\n")
                for r in rows:
                    fh.write(",".join(f'"{r[k]}"' if isinstance(r[k], str) else f"{r[k]:.8g}" for k in keys)
                             + "\n")
            summary = {RUN_MARKER: marker, "study": "stability",
                       **self.summary()}
            (tmp / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
            import matplotlib.pyplot as plt
            for name, fig in self.figures().items():
                fig.savefig(tmp / f"{name}.png", dpi=110)
                plt.close(fig)
        return out_dir


def _shape_vector(mode: Mode, names: list[str], scale: dict[str, float]) -> np.ndarray:
    v = np.array([mode.shape.get(n, 0.0) / scale.get(n, 1.0) for n in names])
    nrm = np.linalg.norm(v)
    return v / nrm if nrm > 0 else v


def track_modes(points: list[SpeedPoint]) -> list[Track]:
    """Follow the modes over the speeds: one-to-one matching of neighbouring
    speeds' modes by the modal assurance criterion |phi_a^H phi_b|^2 of their
    shapes (states scaled by their typical sizes) and the distance of the
    eigenvalues; a mode without a partner starts a new track."""
    from scipy.optimize import linear_sum_assignment
    if not points:
        return []
    model = points[0].steady.model
    scale = {s["name"]: s["scale"] for s in model.manifest["states"]}
    scale.update({n + "'": 1e-3 for n in model.state_names})
    names = sorted({n for p in points for m in p.modes for n in m.shape})
    tracks: list[Track] = []
    prev: list[int] = []          # track index of each mode of the previous speed
    for k, p in enumerate(points):
        live = list(p.modes)
        if k == 0:
            for m in live:
                tracks.append(Track("", [m] + [None] * (len(points) - 1)))
            prev = list(range(len(live)))
            continue
        before = [tracks[t].modes[k - 1] for t in prev]
        if before and live:
            A = np.array([_shape_vector(m, names, scale) for m in before])
            B = np.array([_shape_vector(m, names, scale) for m in live])
            mac = np.abs(np.conj(A) @ B.T) ** 2
            la = np.array([m.eigenvalue for m in before])[:, None]
            lb = np.array([m.eigenvalue for m in live])[None, :]
            dist = np.abs(la - lb) / (np.abs(la) + np.abs(lb) + 1e-9)
            cost = (1.0 - mac) + dist
            ri, ci = linear_sum_assignment(cost)
        else:
            ri, ci = np.array([], dtype=int), np.array([], dtype=int)
        now = [None] * len(live)
        for r, c in zip(ri, ci):
            if cost[r, c] < 1.2:
                tracks[prev[r]].modes[k] = live[c]
                now[c] = prev[r]
        for c, t in enumerate(now):
            if t is None:
                tracks.append(Track("", [None] * k + [live[c]] + [None] * (len(points) - k - 1)))
                now[c] = len(tracks) - 1
        prev = now
    for tr in tracks:
        names_seen = Counter(m.name for m in tr.modes if m is not None)
        tr.name = names_seen.most_common(1)[0][0] if names_seen else "?"
    return tracks


MAX_SPEEDS = 2000           # speeds of one root locus (as --speeds allows)


def check_motion(circle, gamma, delta, drive, preload, backend, option=lambda name: name):
    """The steady motion's options, checked (``option(name)``: how a message names
    one, e.g. ``--gamma``); returns ``preload``.  Angles in rad."""
    if circle is not None and not (finite_number(circle) and circle > 0):
        raise InputError(f"{option('circle')}: the radius must be a finite number > 0 [m], got {shown(circle)}")
    for name, value in (("gamma", gamma), ("delta", delta)):
        if not finite_number(value):
            raise InputError(f"{option(name)}: must be a finite angle, got {shown(value)}")
    if circle is not None and gamma != 0:
        raise InputError(f"{option('gamma')}: a steady turn is given by the circle's radius or by the "
                         f"articulation angle, not both (with {option('circle')} the angle follows from the "
                         f"radius)")
    check_articulation(option("gamma"), math.degrees(gamma))
    if not abs(delta) < math.pi / 2:
        raise InputError(f"{option('delta')}: the front steer angle must lie within +-90 deg, got "
                         f"{math.degrees(delta):g} deg")
    if not (drive in ("front", "rear", "all") if isinstance(drive, str) else
            isinstance(drive, (list, tuple)) and drive and all(isinstance(d, str) for d in drive)):
        raise InputError(f"{option('drive')}: allowed front, rear, all (or a list of torque inputs), "
                         f"got {shown(drive)}")
    if preload is not None and not (finite_number(preload) and preload > 0):
        raise InputError(f"{option('preload')}: must be a finite pressure > 0 [Pa], got {shown(preload)}")
    if backend not in ("numba", "casadi"):
        raise InputError(f"{option('backend')}: allowed numba, casadi, got {shown(backend)}")
    return preload


def stability(source="vega85", speeds="0.5:10:0.25", circle: float | None = None, *, gamma: float = 0.0,
              delta: float = 0.0, drive="front", preload: float | None = None, backend="numba",
              changes: dict | None = None) -> StabilityResult:
    """Root locus against speed for a scenario or parameter set (``source``).

    ``speeds``: an array [m/s] or ``"start:stop:step"``; ``circle``: radius [m]
    of the front axle centre's circle (None: straight running, or a steady turn
    at articulation ``gamma`` [rad] when it is not 0); ``delta``: front steer
    [rad]; ``changes``: parameter changes ({key: value}) applied to the set."""
    params, scenario = resolve_parameters(source, None)
    if changes is not None:
        if not isinstance(changes, dict):
            raise InputError(f"stability: changes must be a table of parameter key -> value, got {shown(changes)}")
        params = params.replace(changes)
    if isinstance(speeds, str):
        grid = speeds_grid(speeds)
    else:
        try:
            grid = np.atleast_1d(np.asarray(speeds, dtype=float))
        except (TypeError, ValueError):
            raise InputError(f"speeds: need speeds > 0 m/s, got {shown(speeds)}") from None
    if grid.ndim != 1 or not 0 < grid.size <= MAX_SPEEDS or not np.all(np.isfinite(grid)) or np.any(grid <= 0):
        raise InputError(f"speeds: need 1 to {MAX_SPEEDS} finite speeds > 0 m/s, got {shown(speeds)}")
    preload = check_motion(circle, gamma, delta, drive, preload, backend)
    if preload is None and scenario is not None and scenario.initial.pressure is not None:
        preload = scenario.initial.pressure
    from dualsteer.runtime.solvers import backend as make_backend
    be = make_backend(params.model, backend)
    points, skipped = [], []
    guess = None
    for v in sorted(grid):
        try:
            st = steady_state(params, float(v), gamma=gamma, delta=delta, radius=circle, drive=drive,
                              preload=preload, backend=be, guess=guess)
        except SteadyStateError as exc:
            if guess is not None:
                try:
                    st = steady_state(params, float(v), gamma=gamma, delta=delta, radius=circle,
                                      drive=drive, preload=preload, backend=be)
                except SteadyStateError as exc2:
                    skipped.append((float(v), str(exc2)))
                    continue
            else:
                skipped.append((float(v), str(exc)))
                continue
        guess = st
        points.append(SpeedPoint(float(v), st, modes(linearise(st))))
    name = str(scenario.path or scenario.name) if scenario is not None else str(params.path or source)
    if not points:
        raise SteadyStateError(skipped[0][1] if skipped else f"{name}: no speeds")
    return StabilityResult(points, params, circle, name, skipped)


# --- command line ------------------------------------------------------------------------------

def _finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return value


def add_arguments(command: str, parser: argparse.ArgumentParser) -> None:
    parser.add_argument("source", metavar="SCENARIO_OR_PARAMS",
                        help="a scenario (its parameter set) or a parameter set, file or bundled name "
                             "(vega85)")
    parser.add_argument("--speeds", default="0.5:10:0.25",
                        help="speeds [m/s] START:STOP:STEP or one speed (default 0.5:10:0.25)")
    parser.add_argument("--circle", type=_finite, metavar="R",
                        help="steady turns on a circle of R [m] (front axle centre) instead of straight running")
    parser.add_argument("--gamma", type=_finite, default=0.0,
                        help="articulation angle held in a steady turn [deg], |gamma| < 34 (not with --circle)")
    parser.add_argument("--front-steer", type=_finite, default=0.0, help="front steer delta_FL held [deg]")
    parser.add_argument("--drive", choices=("front", "rear", "all"), default="front",
                        help="driven wheels (the trim torque is split equally; default front)")
    parser.add_argument("--preload", type=_finite,
                        help="mean pressure of the closed steering lines [Pa] (default: the scenario's "
                             "initial pressure, else 5e6)")
    parser.add_argument("--out", help="output folder (default results/stability-<name>): new, empty or an "
                                      "earlier output folder of stability (replaced as a whole)")
    parser.add_argument("--force", action="store_true", help=FORCE_HELP)


_OPTIONS = {"circle": "--circle", "gamma": "--gamma", "delta": "--front-steer", "drive": "--drive",
            "preload": "--preload", "backend": "--backend"}


def prepare(command: str, args: argparse.Namespace):
    """Everything ``stability`` checks before the long work: the speeds, the
    motion's options, the source, the output folder; returns (grid, out)."""
    grid = speeds_grid(args.speeds)
    check_motion(args.circle, math.radians(args.gamma), math.radians(args.front_steer), args.drive, args.preload,
                 "numba", option=_OPTIONS.get)
    params, scenario = resolve_parameters(args.source, None)
    stem = Path(str(args.source)).stem
    out = Path(args.out) if args.out else Path("results") / f"stability-{stem}"
    inputs = params.files() + (scenario.files() if scenario is not None else [])
    check_output_folder(out, args.force, kind="stability", inputs=inputs)          # before the long work
    return grid, out


def run(command: str, args: argparse.Namespace) -> int:
    try:
        grid, out = prepare(command, args)
        result = stability(args.source, grid, args.circle, gamma=math.radians(args.gamma),
                           delta=math.radians(args.front_steer), drive=args.drive, preload=args.preload)
        print(result.text())
        result.write(out, force=args.force)
    except InputError as exc:
        print(f"dualsteer: error: {exc}", file=sys.stderr)
        return 2
    print(f"results in {out.resolve()}")
    return 0
