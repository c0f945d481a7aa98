"""A process that renders a run's standard figures, started before the run.

Importing matplotlib and drawing the first figure cost about as much as a warm
figure8 integration.  :class:`PlotProcess` forks a child before the run starts
(where a fork is safe: :func:`fork_is_safe`); the child imports matplotlib and
the plot module on the second core while this process loads the model and
integrates, then waits.  :meth:`PlotProcess.start` sends it the run's channels
(as a :class:`~dualsteer.runtime.files.run.RunData`, the form a run has when it
is read back from its folder) and the child writes the PNGs with
:func:`~dualsteer.runtime.viewing.plots.standard_plots`, the same bytes as this
process would write.  Without a safe fork, or when the child fails, this
process renders them itself.  Given the run's model, the child also makes the
figures' axes and tick objects while it waits (they do not depend on the data;
about a quarter of the rendering time).  This module imports neither matplotlib
nor the plot module: a command that writes no plots never loads them.
"""
from __future__ import annotations

import signal
import sys
from pathlib import Path

import numpy as np

from ..files import RunData
from ..forking import fork_is_safe


def run_data(run, folder: Path) -> RunData:
    """A run's channels, units, parameters and label as a :class:`RunData` (what
    the plots read; pickled to the child without the model or the solver)."""
    if isinstance(run, RunData):
        return run
    return RunData(path=Path(folder), label=run.label, model_name=run.model_name, t=run.t,
                   data={c: run.channel(c) for c in run.channels if c != "t"},
                   units={c: run.unit(c) for c in run.channels}, summary={}, parameters=dict(run.parameters))


def layout_run(model) -> RunData:
    """A run of ``model`` without samples: the channels of its runs (as
    :func:`run_data` gives them) with no data, what the figures' layout depends on."""
    channels = [*model.output_names, *(s for s in model.state_names if s not in model.output_names)]
    empty = np.zeros(0)
    return RunData(path=Path("."), label="", model_name=model.name, t=empty, data={c: empty for c in channels},
                   units={}, summary={}, parameters={})


def _serve(conn, model) -> None:
    """The child: import the plot module, make the figures of a run of ``model``
    ahead until the job comes (:func:`~dualsteer.runtime.viewing.plots.prepare_figures`),
    then render the one job ``(run, folder)`` and send back the paths (or ``None``
    if rendering failed)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)       # the parent handles Ctrl-C and ends this process
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))     # exit, so that a grandchild is ended too
    from . import plots
    if model is not None:
        try:
            for _ in plots.prepare_figures(layout_run(model)):
                if conn.poll():         # the job has come: render, making the rest as needed
                    break
        except Exception:               # noqa: BLE001 (figures made ahead only save time; render makes them)
            plots.discard_prepared()
    try:
        job = conn.recv()
    except EOFError:                    # the parent ended without a job
        return
    try:
        paths = [str(p) for p in plots.standard_plots(*job)]
    except Exception:                   # noqa: BLE001 (the parent renders again and raises it there)
        paths = None
    conn.send(paths)


class PlotProcess:
    """``with PlotProcess(model) as renderer: ... renderer.render(run, folder)``: the
    standard figures of ``run`` as ``<name>.png`` in ``folder``, rendered by a
    child forked at construction (see the module docstring); with ``model`` (the
    :class:`~dualsteer.runtime.model.Model` of the coming run) the child makes
    the figures ahead while it waits."""

    def __init__(self, model=None):
        self._child = self._conn = None
        self._job: tuple | None = None
        if not fork_is_safe():
            return
        import multiprocessing
        context = multiprocessing.get_context("fork")
        self._conn, theirs = context.Pipe()
        # not daemonic: the child forks a grandchild of its own (plots.standard_plots)
        self._child = context.Process(target=_serve, args=(theirs, model), name="dualsteer-plots")
        self._child.start()
        theirs.close()

    def render(self, run, folder: str | Path) -> list[Path]:
        """The standard figures of ``run`` in ``folder``: :meth:`start`, then :meth:`finish`."""
        self.start(run, folder)
        return self.finish()

    def start(self, run, folder: str | Path) -> None:
        """Send ``run`` to the child to render into ``folder`` and return at once (the
        caller writes its other files meanwhile); :meth:`finish` waits for the PNGs."""
        self._job = (run, Path(folder))
        if self._child is not None:
            try:
                self._conn.send((run_data(run, folder), Path(folder)))
            except (EOFError, OSError):          # the child died: finish renders here
                self.close()

    def finish(self) -> list[Path]:
        """The paths of the figures of the job :meth:`start` sent, once the child has
        written them (or rendered here if the child failed or there is none)."""
        run, folder = self._job
        paths = None
        if self._child is not None:
            try:
                paths = self._conn.recv()
            except (EOFError, OSError):          # the child died: render here
                paths = None
            finally:
                self.close()
        if paths is None:
            from .plots import standard_plots
            return standard_plots(run, folder)
        return [Path(p) for p in paths]

    def close(self) -> None:
        """End the child (if it still runs) and release the pipe."""
        if self._child is None:
            return
        self._conn.close()
        if self._child.is_alive():
            self._child.terminate()
        self._child.join()
        self._child = self._conn = None

    def __enter__(self) -> PlotProcess:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
