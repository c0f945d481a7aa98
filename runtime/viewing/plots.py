"""Result plots (the seed's figures 58 to 61 and more).  Every function takes
one run or a list of runs (a :class:`~runtime.simulation.Result` or a
:class:`~runtime.files.run.RunData` read from a folder) and returns a matplotlib
Figure; several runs are overlaid, one line style per run.  Channels a model
lacks are skipped; a figure with nothing to show returns None."""
from __future__ import annotations

import io
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure  # figures without pyplot: no global state, shown inline by Jupyter

from ..forking import fork_is_safe as _fork_is_safe
from .pose import body_pose
from .scene import SceneError, drawing_for, frame_box, run_vehicle, wheel_tracks

LINESTYLES = ("-", "--", ":", "-.")
FRAME_COLOURS = ("C3", "C0")      # the vehicle's frames in the drawing's order (as in the 3D scene)
DEG = 180.0 / np.pi


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100, bbox_inches="tight")
    return buf.getvalue()


def _show_figures_in_jupyter():
    """Figures made without pyplot have no display hook of their own: in an
    IPython kernel, show them as PNG (what matplotlib-inline does for pyplot)."""
    try:
        from IPython import get_ipython
    except ImportError:
        return
    shell = get_ipython()
    if shell is not None:
        shell.display_formatter.formatters["image/png"].for_type(Figure, _png)


_show_figures_in_jupyter()


def _subplots(*args, figsize, **kwargs):
    """A new figure and its axes (``Figure.subplots(*args, **kwargs)``): one made
    beforehand by :func:`prepare_figures` for the same call, else a fresh one."""
    key = _layout_key(args, figsize, kwargs)
    if _recording:
        raise _Layout(key)
    made = _PREPARED.get(key)
    if made:
        return made.pop()
    return _new_subplots(key)


def _new_subplots(key):
    args, figsize, kwargs = key
    fig = Figure(figsize=figsize)
    return fig, fig.subplots(*args, **dict(kwargs))


# Figures made ahead (prepare_figures): the axes of a figure and the tick objects of its
# axes cost about a quarter of the rendering time and do not depend on the data, so the
# plot process of `simulate` makes them while the run is still being computed.
_PREPARED: dict[tuple, list] = {}      # layout key -> figures with their axes, not yet used
_recording = False                      # True while prepare_figures asks a figure for its layout
TICKS_AHEAD = 10                        # tick objects made per axis ahead (unused ones are not drawn)


class _Layout(Exception):
    """Raised by _subplots while recording: the layout a figure function asked for."""

    def __init__(self, key):
        super().__init__(key)
        self.key = key


def _layout_key(args, figsize, kwargs) -> tuple:
    return tuple(args), tuple(float(x) for x in figsize), tuple(sorted(kwargs.items()))


def _layout_of(make, runs):
    """The layout key ``make(runs)`` asks _subplots for (None: it draws nothing)."""
    global _recording
    _recording = True
    try:
        make(runs)
    except _Layout as layout:
        return layout.key
    finally:
        _recording = False
    return None


def prepare_figures(runs, names: Sequence[str] | None = None):
    """Make ahead the figures (with their axes and tick objects) that the standard
    figures of ``runs`` will draw into: runs with the channels and model of the
    coming ones are enough (the layout depends on those, not on the data).  A
    generator: it yields after each figure, so that the caller can stop when the
    data has come; :func:`standard_plots` and :func:`figures` then use the figures
    made and make the rest.  The PNGs are the same bytes either way.  ``names``:
    only these standard figures (default: every standard and declared one)."""
    runs = _runs(runs)
    if names is not None:
        makers = [STANDARD[n] for n in names]
    else:
        makers = [*STANDARD.values(),
                  *(lambda r, spec=spec: declared(r, spec) for spec in _declared_specs(runs).values())]
    for make in makers:
        key = _layout_of(make, runs)
        if key is None:
            continue
        fig, axes = _new_subplots(key)
        for ax in fig.axes:
            ax.xaxis.get_major_ticks(TICKS_AHEAD)
            ax.yaxis.get_major_ticks(TICKS_AHEAD)
        _PREPARED.setdefault(key, []).append((fig, axes))
        yield key


def discard_prepared() -> None:
    """Forget the figures made ahead that were not used."""
    _PREPARED.clear()


def _runs(runs) -> list:
    return list(runs) if isinstance(runs, (list, tuple)) else [runs]


def _style(k: int) -> str:
    return LINESTYLES[k % len(LINESTYLES)]


def _label(run, what: str, many: bool) -> str:
    return f"{what} - {run.label}" if many else what


# the fixed layout of every figure, in inches: margins around the grid of axes (room for
# the title, the tick labels and the axis labels) and the gaps between axes (a matplotlib
# tight_layout measures every text of the figure for this: about a third of its rendering time)
MARGIN_LEFT, MARGIN_RIGHT, MARGIN_TOP, MARGIN_BOTTOM = 0.9, 0.2, 0.55, 0.55
GAP_ROWS, GAP_TITLED_ROWS, GAP_COLUMNS, TITLE = 0.15, 0.45, 0.85, 0.15


def _finish(fig, axes, title: str):
    axes = np.atleast_1d(axes).ravel()
    shown: list[list[str]] = []         # the legends drawn so far: one per different set of labels
    for ax in axes:
        ax.grid(True, alpha=0.3)
        labels = ax.get_legend_handles_labels()[1]
        if labels and labels not in shown:
            ax.legend(fontsize=8, ncol=2)
            shown.append(labels)
    fig.suptitle(title)
    _fixed_layout(fig, axes)
    return fig


def _fixed_layout(fig, axes) -> None:
    """Place the grid of ``axes`` with the margins and gaps above (inches)."""
    rows, cols = axes[0].get_subplotspec().get_gridspec().get_geometry()
    width, height = fig.get_size_inches()
    gap = GAP_TITLED_ROWS if any(ax.get_title() for ax in axes) else GAP_ROWS
    top = MARGIN_TOP + (TITLE if gap == GAP_TITLED_ROWS else 0.0)
    free_h = height - top - MARGIN_BOTTOM
    free_w = width - MARGIN_LEFT - MARGIN_RIGHT
    fig.subplots_adjust(left=MARGIN_LEFT / width, right=1 - MARGIN_RIGHT / width,
                        top=1 - top / height, bottom=MARGIN_BOTTOM / height,
                        hspace=gap * rows / (free_h - (rows - 1) * gap),
                        wspace=GAP_COLUMNS * cols / (free_w - (cols - 1) * GAP_COLUMNS))


def _present(runs, names) -> list[str]:
    return [n for n in names if any(r.has(n) for r in runs)]


def _of_vehicles(runs, what) -> list:
    """``what(vehicle)`` of every run's vehicle (runtime/vehicle.py), joined in order
    without repeats; runs whose model is not available add nothing."""
    out = []
    for run in runs:
        try:
            vehicle = run_vehicle(run)
        except SceneError:
            continue
        out += [x for x in what(vehicle) if x not in out]
    return out


def trajectory(runs, outline_every: float = 5.0):
    """x-y paths of both frames' mass centres and the wheel contact points, with
    the frames' outlines drawn every ``outline_every`` seconds."""
    runs = _runs(runs)
    frames = [f for f in _of_vehicles(runs, lambda v: v.drawing.frames) if any(r.has(f"{f}.x") for r in runs)]
    if not frames:
        return None
    fig, ax = _subplots(figsize=(8, 7))
    many = len(runs) > 1
    for k, run in enumerate(runs):
        ls = _style(k)
        for j, body in enumerate(frames):
            colour = FRAME_COLOURS[j] if j < len(FRAME_COLOURS) else f"C{j + 4}"
            if run.has(f"{body}.x"):
                ax.plot(run.channel(f"{body}.x"), run.channel(f"{body}.y"), ls, color=colour, lw=1.6,
                        label=_label(run, f"{body} mass centre", many))
        try:
            tracks = wheel_tracks(run)
        except SceneError:
            tracks = {}
        for j, (name, c) in enumerate(tracks.items()):
            ax.plot(c[:, 0], c[:, 1], ls, color=f"C{4 + j}", lw=0.7, alpha=0.8,
                    label=_label(run, f"wheel {name} contact", many))
        if outline_every and outline_every > 0:
            _outlines(ax, run, outline_every, ls)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    return _finish(fig, ax, f"Trajectory (outlines every {outline_every:.3g} s)")


def _outlines(ax, run, every: float, ls: str):
    try:
        drawing = drawing_for(run)
    except SceneError:
        return
    times = np.arange(run.t[0], run.t[-1] + 1e-9, every)
    idx = np.unique(np.searchsorted(run.t, times - 1e-9).clip(0, len(run.t) - 1))
    for body in drawing.frames:
        if not run.has(f"{body}.x"):
            continue
        box = frame_box(run, drawing, body)
        lx, ly, _ = box["size"]
        corners = np.array([[lx, ly, 0], [lx, -ly, 0], [-lx, -ly, 0], [-lx, ly, 0], [lx, ly, 0]]) / 2
        pos, R = body_pose(run, body)
        for i in idx:
            c = pos[i] + corners @ R[i].T
            ax.plot(c[:, 0], c[:, 1], ls, color=box["color"], lw=0.6, alpha=0.6)


def _component_rows(runs, items, components, unit: str, scale: float, title: str):
    """One axes per component (``<item>.<component>`` channels divided by
    ``scale``), one colour per item, one line style per run."""
    fig, axes = _subplots(len(components), 1, figsize=(9, 8), sharex=True)
    many = len(runs) > 1
    for comp, ax in zip(components, axes):
        for k, run in enumerate(runs):
            for j, item in enumerate(items):
                if run.has(f"{item}.{comp}"):
                    ax.plot(run.t, run.channel(f"{item}.{comp}") / scale, _style(k), color=f"C{j}",
                            label=_label(run, item, many) if comp == components[0] else None)
        ax.set_ylabel(f"{comp} [{unit}]")
    axes[-1].set_xlabel("t [s]")
    return _finish(fig, axes, title)


def body_positions(runs, bodies: Sequence[str] | None = None):
    """x, y, z of the bodies' mass centres against time (the seed's figure 59);
    default: the vehicle's frames and wheels."""
    runs = _runs(runs)
    if bodies is None:
        bodies = _of_vehicles(runs, lambda v: v.bodies)
    bodies = [b for b in bodies if any(r.has(f"{b}.x") for r in runs)]
    if not bodies:
        return None
    return _component_rows(runs, bodies, ("x", "y", "z"), "m", 1.0, "Body positions (mass centres)")


def angles(runs):
    """The articulation angle and the steer angles of the vehicle [deg]."""
    runs = _runs(runs)
    names = _present(runs, _of_vehicles(runs, lambda v: v.angles))
    if not names:
        return None
    fig, ax = _subplots(figsize=(9, 4.5))
    many = len(runs) > 1
    for k, run in enumerate(runs):
        for j, n in enumerate(names):
            if run.has(n):
                ax.plot(run.t, run.channel(n) * DEG, _style(k), color=f"C{j}", label=_label(run, n, many))
    ax.set_xlabel("t [s]")
    ax.set_ylabel("angle [deg]")
    return _finish(fig, ax, "Articulation and wheel steer angles")


def _cylinders(runs) -> list[str]:
    return sorted({n[4:] for r in runs for n in r.channels if n.startswith("cyl_")})


def _grid(n: int, height: float = 3.0):
    cols = 1 if n == 1 else 2
    rows = (n + cols - 1) // cols
    fig, axes = _subplots(rows, cols, figsize=(5.5 * cols, height * rows), sharex=True, squeeze=False)
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    return fig, axes.ravel()[:n]


def _per_cylinder(runs, cyls, draw, ylabel: str, title: str):
    """One axes per cylinder; ``draw(ax, run, k, c, many)`` draws run k of cylinder c."""
    fig, axes = _grid(len(cyls))
    many = len(runs) > 1
    for ax, c in zip(axes, cyls):
        for k, run in enumerate(runs):
            draw(ax, run, k, c, many)
        ax.set_title(f"cylinder {c}", y=1.0)    # a fixed place: matplotlib would measure every y tick label for it
        ax.set_ylabel(ylabel)
    for ax in axes[-2:]:
        ax.set_xlabel("t [s]")
    return _finish(fig, axes, title)


def cylinders(runs):
    """Cylinder strokes (pin-to-pin length minus closed length) with the end
    stops at 0 and at the full stroke (the seed's figure 60)."""
    runs = _runs(runs)
    cyls = _cylinders(runs)
    if not cyls:
        return None

    def draw(ax, run, k, c, many):
        if not run.has(f"cyl_{c}"):
            return
        closed, stroke = run.param(f"cylinders.{c}.closed_length"), run.param(f"cylinders.{c}.stroke")
        ax.plot(run.t, (run.channel(f"cyl_{c}") - closed) * 1e3, _style(k), color="C0",
                label=_label(run, "stroke", many))
        for limit in (0.0, stroke):
            ax.axhline(limit * 1e3, color="C3", lw=0.8, ls=_style(k),
                       label=_label(run, "end stops", many) if limit == 0.0 else None)

    return _per_cylinder(runs, cyls, draw, "stroke [mm]", "Cylinder strokes and end stops")


def _relief_settings(run) -> dict[float, list[str]]:
    """Relief pressure [Pa] -> the circuit systems set to it."""
    by_value: dict[float, list[str]] = {}
    for k, v in sorted(run.parameters.items()):
        if k.startswith("circuit.") and k.endswith(".relief_pressure"):
            by_value.setdefault(float(v), []).append(k.split(".")[1])
    return by_value


def pressures(runs):
    """Chamber pressures of each cylinder (A cap side, B rod side) [bar] with
    the relief settings (the seed's figure 61)."""
    runs = _runs(runs)
    cyls = [c for c in _cylinders(runs) if _present(runs, (f"p_{c}_A",))]
    if not cyls:
        return None

    def draw(ax, run, k, c, many):
        for chamber, colour in (("A", "C0"), ("B", "C1")):
            if run.has(f"p_{c}_{chamber}"):
                ax.plot(run.t, run.channel(f"p_{c}_{chamber}") / 1e5, _style(k), color=colour,
                        label=_label(run, f"chamber {chamber}", many))
        for value, systems in _relief_settings(run).items():
            ax.axhline(value / 1e5, color="C3", lw=0.8, ls=_style(k),
                       label=_label(run, f"relief setting ({', '.join(systems)})", many))

    return _per_cylinder(runs, cyls, draw, "pressure [bar]", "Chamber pressures and relief settings")


def tyre_forces(runs):
    """Longitudinal, lateral and vertical tyre forces of every wheel [kN]."""
    runs = _runs(runs)
    wheels = [w for w in _of_vehicles(runs, lambda v: [w.name for w in v.wheels]) if _present(runs, (f"{w}.Fz",))]
    if not wheels:
        return None
    return _component_rows(runs, wheels, ("Fx", "Fy", "Fz"), "kN", 1e3,
                           "Tyre forces (wheel axes: Fx forward, Fy left, Fz up)")


def energy(runs):
    """Total energy E and its change from the start [J]."""
    runs = _runs(runs)
    if not _present(runs, ("E",)):
        return None
    fig, axes = _subplots(2, 1, figsize=(9, 5.5), sharex=True)
    many = len(runs) > 1
    for k, run in enumerate(runs):
        if run.has("E"):
            e = run.channel("E")
            axes[0].plot(run.t, e / 1e3, _style(k), color="C0", label=_label(run, "E", many))
            axes[1].plot(run.t, e - e[0], _style(k), color="C1", label=_label(run, "E - E(0)", many))
    axes[0].set_ylabel("E [kJ]")
    axes[1].set_ylabel("E - E(0) [J]")
    axes[1].set_xlabel("t [s]")
    return _finish(fig, axes, "Energy (kinetic + potential + springs + oil)")


def channels(runs, names: Sequence[str]):
    """Any channels by name, one axes each, runs overlaid."""
    runs = _runs(runs)
    missing = [n for n in names if not any(r.has(n) for r in runs)]
    if missing:
        allowed = ", ".join(runs[0].channels[:8]) + ", ..."
        raise KeyError(f"channel {missing[0]!r} is in none of the runs (channels are the "
                       f"trajectory.csv columns, e.g. {allowed})")
    fig, axes = _subplots(len(names), 1, figsize=(9, 2.6 * len(names) + 0.6), sharex=True,
                             squeeze=False)
    axes = axes.ravel()
    for ax, name in zip(axes, names):
        for k, run in enumerate(runs):
            if run.has(name):
                ax.plot(run.t, run.channel(name), _style(k), label=run.label)
        unit = next((r.unit(name) for r in runs if r.has(name) and r.unit(name)), "")
        ax.set_ylabel(f"{name} [{unit}]" if unit else name)
    axes[-1].set_xlabel("t [s]")
    return _finish(fig, axes, ", ".join(names))


# how the figures a model declares (its circuit data, manifest "plots") show SI channels
PLOT_SCALE = {"bar": 1e-5, "L/min": 6e4, "mm": 1e3, "deg": DEG, "1": 1.0}


def _declared_plots(run) -> dict:
    model = getattr(run, "model", None)
    if model is None:                      # a run read from its folder
        from ..model import Model, ModelError
        try:
            model = Model.load(run.model_name)
        except ModelError:
            return {}
    return model.manifest.get("plots", {})


def declared(runs, spec: dict):
    """A figure a model declares: its channels in the figure's unit, on one axes
    (layout "overlay") or one axes each ("rows"), runs overlaid."""
    runs = _runs(runs)
    names = _present(runs, spec["channels"])
    if not names:
        return None
    scale, unit = PLOT_SCALE[spec["unit"]], spec["unit"]
    rows = names if spec.get("layout") == "rows" else [None]
    fig, axes = _subplots(len(rows), 1, figsize=(9, 2.4 * len(rows) + 1.6 if len(rows) > 1 else 4.5),
                          sharex=True, squeeze=False)
    axes = axes.ravel()
    many = len(runs) > 1
    for ax, row in zip(axes, rows):
        for k, run in enumerate(runs):
            for name in [row] if row else names:
                if run.has(name):
                    ax.plot(run.t, run.channel(name) * scale, _style(k), label=_label(run, name, many))
        ax.set_ylabel(f"{row} [{unit}]" if row else f"[{unit}]")
    axes[-1].set_xlabel("t [s]")
    return _finish(fig, axes, spec["title"])


def _declared_specs(runs) -> dict:
    """The figures the runs' models declare: name -> spec (the first run's spec of a name)."""
    specs: dict = {}
    for run in runs:
        for name, spec in _declared_plots(run).items():
            specs.setdefault(name, spec)
    return specs


def declared_figures(runs) -> dict:
    """The figures the runs' models declare, by name (the first run's spec of a name)."""
    runs = _runs(runs)
    return {name: fig for name, spec in _declared_specs(runs).items() if (fig := declared(runs, spec)) is not None}


STANDARD = {"trajectory": trajectory, "body_positions": body_positions, "angles": angles,
            "cylinders": cylinders, "pressures": pressures, "tyre_forces": tyre_forces,
            "energy": energy}


# zlib level of the PNGs: 1 encodes them in about 60 % of the time of the default 6 (the
# same pixels; the files about 12 % larger)
PNG_COMPRESSION = 1


def save(fig, path: Path, dpi: int = 110) -> Path:
    fig.savefig(path, dpi=dpi, pil_kwargs={"compress_level": PNG_COMPRESSION})
    return Path(path)


class Figures(dict):
    """Figures by name; in Jupyter the object shows each figure inline, and
    :meth:`save` writes them as ``<name>.png``."""

    def save(self, out_dir: str | Path) -> list[Path]:
        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        return [save(fig, out_dir / f"{name}.png") for name, fig in self.items()]

    def _ipython_display_(self):
        from IPython.display import display
        for fig in self.values():
            display(fig)

    def __repr__(self) -> str:
        return f"Figures({', '.join(self)})"


def figures(runs, names: Sequence[str] | None = None) -> Figures:
    """The standard figures that have something to show (``names``: these
    channels on one figure instead), for one run or several overlaid."""
    if names:
        return Figures({"channels-" + "-".join(names): channels(runs, names)})
    made = Figures()
    for name, make in STANDARD.items():
        fig = make(runs)
        if fig is not None:
            made[name] = fig
    made.update(declared_figures(runs))
    return made


# the standard figures in two groups of about equal rendering time
_SECOND_PROCESS = ("pressures", "tyre_forces", "trajectory")


def _render(runs, names, out_dir: Path, conn) -> None:
    """Child process: save the figures ``names`` and send their paths back."""
    try:
        made = Figures({n: f for n in names if (f := STANDARD[n](runs)) is not None})
        conn.send([str(path) for path in made.save(out_dir)])
    finally:
        conn.close()


def standard_plots(runs, out_dir: Path) -> list[Path]:
    """Every standard figure that has something to show, as ``<name>.png``.

    Where it is safe (see _fork_is_safe), a forked child renders about half of
    them while this process renders the rest (the same figures in about half the
    time on two cores); if the child fails, this process renders its share too."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    if not _fork_is_safe():
        return figures(runs).save(out_dir)
    import multiprocessing
    context = multiprocessing.get_context("fork")
    receive, send = context.Pipe(duplex=False)
    child = context.Process(target=_render, args=(runs, _SECOND_PROCESS, out_dir, send), daemon=True)
    child.start()
    send.close()
    mine = Figures({n: f for n, make in STANDARD.items()
                    if n not in _SECOND_PROCESS and (f := make(runs)) is not None})
    mine.update(declared_figures(runs))
    paths = {Path(p).stem: Path(p) for p in mine.save(out_dir)}
    try:
        paths.update({Path(p).stem: Path(p) for p in receive.recv()})
    except EOFError:                     # the child failed: render its share here
        paths.update({n: save(f, out_dir / f"{n}.png") for n in _SECOND_PROCESS
                      if (f := STANDARD[n](runs)) is not None})
    finally:
        receive.close()
        child.join()
    return [paths[n] for n in STANDARD if n in paths]


__all__ = ["trajectory", "body_positions", "angles", "cylinders", "pressures", "tyre_forces", "energy",
           "channels", "figures", "Figures", "standard_plots", "save", "STANDARD", "prepare_figures",
           "discard_prepared"]
