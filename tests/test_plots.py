"""The plots show what they say: the right channels, limits and settings,
one line per run when runs are overlaid."""
import io
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from dualsteer.runtime.viewing import PlotProcess, plots


def _lines(ax):
    return [ln for ln in ax.get_lines() if len(ln.get_xdata()) > 2]


def _hlines(ax):
    return sorted({float(ln.get_ydata()[0]) for ln in ax.get_lines() if len(ln.get_xdata()) == 2
                   and ln.get_ydata()[0] == ln.get_ydata()[1]})


def _pixels(source) -> np.ndarray:
    """The RGBA pixels of a PNG file or of a figure rendered as plots.save does (dpi 110)."""
    from PIL import Image
    if not isinstance(source, (str, Path)):
        buf = io.BytesIO()
        source.savefig(buf, format="png", dpi=110)
        source = buf
    return np.asarray(Image.open(source).convert("RGBA"))


def test_every_standard_figure_for_the_tractor(short_tractor_run, tmp_path):
    """Every standard figure is written, every visible axes has data lines and a
    unit, and the PNG shows the lines: hiding them changes a share of its pixels."""
    made = plots.standard_plots(short_tractor_run, tmp_path)
    assert sorted(p.stem for p in made) == sorted(plots.STANDARD)
    for p in made:
        fig = plots.STANDARD[p.stem](short_tractor_run)
        visible = [ax for ax in fig.axes if ax.get_visible()]
        for ax in visible:
            assert "[" in ax.get_ylabel(), f"{p.stem}: y label without unit"
            assert _lines(ax), f"{p.stem}: an axes without data lines"
        assert fig._suptitle.get_text()
        written = _pixels(p)
        for ax in visible:
            for line in _lines(ax):
                line.set_visible(False)
        blank = _pixels(fig)
        assert written.shape == blank.shape, p.stem
        assert np.mean(np.any(written != blank, axis=-1)) > 0.005, f"{p.stem}: the PNG does not show its lines"


def test_plots_rendered_in_two_processes_equal_those_of_one(short_tractor_run, tmp_path, monkeypatch):
    """standard_plots forks a child for half of the figures where that is safe: the
    PNG files are the same bytes as when one process renders them all."""
    if not plots._fork_is_safe():
        pytest.skip("no safe fork here: standard_plots renders in one process")
    forked = plots.standard_plots(short_tractor_run, tmp_path / "forked")
    monkeypatch.setattr(plots, "_fork_is_safe", lambda: False)
    single = plots.standard_plots(short_tractor_run, tmp_path / "single")
    assert [p.name for p in forked] == [p.name for p in single] == [f"{n}.png" for n in plots.STANDARD]
    for a, b in zip(forked, single):
        assert a.read_bytes() == b.read_bytes(), a.name


@pytest.mark.parametrize("model_name", ["tractor", "tractor_orbitrol"])
def test_figures_made_ahead_are_used_and_write_the_bytes_of_fresh_ones(model_name, short_tractor_run, tmp_path,
                                                                       monkeypatch):
    """prepare_figures, given a run of the model without samples (what the plot
    process has before the run), makes every figure's axes ahead (the declared
    figures of a circuit model too); standard_plots and figures use them all, and
    the PNGs are the bytes of figures made afresh."""
    from dualsteer.runtime.model import Model
    from dualsteer.runtime.viewing.plot_process import layout_run
    monkeypatch.setattr(plots, "_fork_is_safe", lambda: False)
    model = Model.load(model_name)
    run = short_tractor_run if model_name == "tractor" else _sampled(layout_run(model), short_tractor_run)
    fresh = plots.figures(run).save(tmp_path / "fresh")
    assert not plots._PREPARED
    made = list(plots.prepare_figures(layout_run(model)))
    assert len(made) == len(fresh) >= 7
    ahead = plots.figures(run).save(tmp_path / "ahead")
    assert not any(plots._PREPARED.values())          # every figure made ahead was used
    plots.discard_prepared()
    assert [p.name for p in ahead] == [p.name for p in fresh]
    for a, b in zip(ahead, fresh):
        assert a.read_bytes() == b.read_bytes(), a.name


def _sampled(layout, like):
    """``layout`` (a run without samples) with smooth made-up data on the time grid of ``like``."""
    t = like.t
    data = {c: (like.channel(c) if like.has(c) else np.sin(t + k)) for k, c in enumerate(layout.data)}
    return type(layout)(path=like.path, label="made up", model_name=layout.model_name, t=t, data=data,
                        units=dict(like.units), summary={}, parameters=dict(like.parameters))


def test_an_empty_figure_has_no_coloured_pixels_and_a_line_has(tmp_path):
    """tests/helpers.py's coloured_share, the check that a written PNG shows data."""
    from helpers import coloured_share
    from matplotlib.figure import Figure
    fig = Figure(figsize=(4, 3))
    ax = fig.subplots()
    ax.set_xlabel("t [s]")
    ax.grid(True, alpha=0.3)
    plots.save(fig, tmp_path / "empty.png")
    ax.plot([0, 1, 2], [0, 1, 0])
    plots.save(fig, tmp_path / "line.png")
    assert coloured_share(tmp_path / "empty.png") == 0.0
    assert coloured_share(tmp_path / "line.png") > 0.002


def test_the_plot_process_writes_the_bytes_this_process_writes(short_tractor_result, tmp_path, monkeypatch):
    """PlotProcess (forked before a run, given the run's channels after it) writes
    the same PNG files as standard_plots of the Result in this process; when its
    child has died, render() renders them here."""
    if not plots._fork_is_safe():
        pytest.skip("no safe fork here: PlotProcess renders in this process")
    with PlotProcess() as renderer:
        assert renderer._child.is_alive()
        early = renderer.render(short_tractor_result, tmp_path / "early")
    dead = PlotProcess()
    dead._child.kill()
    dead._child.join()
    fallback = dead.render(short_tractor_result, tmp_path / "fallback")
    monkeypatch.setattr(plots, "_fork_is_safe", lambda: False)
    here = plots.standard_plots(short_tractor_result, tmp_path / "here")
    assert [p.name for p in early] == [p.name for p in fallback] == [p.name for p in here]
    for a, b, c in zip(early, fallback, here):
        assert a.read_bytes() == b.read_bytes() == c.read_bytes(), a.name


def test_the_simulate_command_leaves_matplotlib_to_its_plot_process(root, tmp_path):
    """`dualsteer simulate` writes its plots from a forked child: its own process
    never imports matplotlib (a command imports only what it uses)."""
    if not plots._fork_is_safe():
        pytest.skip("no safe fork here: the plots are rendered in the command's process")
    code = ("import sys; from dualsteer.cli import main; "
            f"code = main(['simulate', 'toy_lift', '--out', {str(tmp_path / 'run')!r}, '--quiet']); "
            "print(code, 'matplotlib' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True, check=True)
    assert out.stdout.splitlines()[-1] == "0 False", out.stderr
    from dualsteer.runtime.files import load_run
    expected = plots.figures(load_run(tmp_path / "run"))
    assert len(expected) > 3 and sorted(p.stem for p in (tmp_path / "run").glob("*.png")) == sorted(expected)


def test_angles_are_in_degrees(short_tractor_run):
    fig = plots.angles(short_tractor_run)
    gamma = _lines(fig.axes[0])[0]
    assert np.allclose(gamma.get_ydata(), np.degrees(short_tractor_run.channel("gamma")))


def test_cylinder_strokes_with_their_end_stops(short_tractor_run):
    run = short_tractor_run
    fig = plots.cylinders(run)
    titles = [ax.get_title() for ax in fig.axes if ax.get_visible()]
    assert titles == ["cylinder P1", "cylinder P2", "cylinder P3", "cylinder P4"]
    ax = fig.axes[2]
    stroke = run.param("cylinders.P3.stroke")
    assert _hlines(ax) == pytest.approx([0.0, stroke * 1e3])
    line = _lines(ax)[0]
    expected = (run.channel("cyl_P3") - run.param("cylinders.P3.closed_length")) * 1e3
    assert np.allclose(line.get_ydata(), expected)


def test_pressures_in_bar_with_the_relief_setting(short_tractor_run):
    fig = plots.pressures(short_tractor_run)
    ax = fig.axes[0]
    assert _hlines(ax) == pytest.approx([160.0])        # both systems: 1.6e7 Pa
    assert np.allclose(_lines(ax)[0].get_ydata(), short_tractor_run.channel("p_P1_A") / 1e5)


def test_trajectory_draws_frames_wheels_and_outlines(short_tractor_run):
    fig = plots.trajectory(short_tractor_run, outline_every=1.0)
    ax = fig.axes[0]
    labels = [ln.get_label() for ln in ax.get_lines()]
    for name in ("V1 mass centre", "V2 mass centre", "wheel FL contact", "wheel BR contact"):
        assert name in labels
    outlines = [ln for ln in ax.get_lines() if len(ln.get_xdata()) == 5]
    assert len(outlines) == 2 * 5                      # V1 and V2 at t = 0, 1, 2, 3, 4 s
    box = outlines[0]
    side = np.hypot(np.diff(box.get_xdata()), np.diff(box.get_ydata()))
    assert side[0] == pytest.approx(side[2]) and side[1] == pytest.approx(side[3])


def test_several_runs_are_overlaid(short_tractor_run, short_tractor_result):
    one = plots.angles(short_tractor_run)
    two = plots.angles([short_tractor_run, short_tractor_result])
    assert len(_lines(two.axes[0])) == 2 * len(_lines(one.axes[0])) == 6
    styles = {ln.get_linestyle() for ln in _lines(two.axes[0])}
    assert len(styles) == 2
    assert any(short_tractor_result.label in ln.get_label() for ln in _lines(two.axes[0]))


def test_channels_by_name(short_tractor_run):
    fig = plots.channels(short_tractor_run, ["F_P1", "speed"])
    assert [ax.get_ylabel() for ax in fig.axes] == ["F_P1 [N]", "speed [m/s]"]
    with pytest.raises(KeyError, match="nosuch"):
        plots.channels(short_tractor_run, ["nosuch"])


def test_toy_model_plots_what_it_has(root, tmp_path):
    from dualsteer.runtime.simulation import simulate
    res = simulate(root / "scenarios" / "toy_lift.toml")
    made = {p.stem for p in plots.standard_plots(res, tmp_path)}
    assert {"cylinders", "pressures", "energy"} <= made
    # no wheels; its articulation (theta, the toy's vehicle description) is an angle to show
    assert "tyre_forces" not in made and "angles" in made
    assert [line.get_label() for line in plots.angles(res).axes[0].lines] == ["theta"]


def test_a_progress_bar_leaves_no_thread_that_stops_the_forked_plots():
    """`dualsteer simulate` shows a progress bar and then writes the plots: the bar must
    not leave a thread behind (tqdm's monitor), or the plots render in one process."""
    import threading

    import dualsteer as ds
    before = set(threading.enumerate())
    ds.simulate("toy_lift", progress=True)
    assert not set(threading.enumerate()) - before, [t.name for t in threading.enumerate()]
