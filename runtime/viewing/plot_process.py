"""A process that renders a run's standard figures, started before the run.

Importing matplotlib and drawing the first figure cost about as much as a warm
figure8 integration.  :class:`PlotProcess` forks a child before the run starts
(where a fork is safe: :func:`fork_is_safe`); the child imports matplotlib and
the plot module on the second core while this process loads the model and
integrates, then waits.  :meth:`PlotProcess.render` sends it the run's channels
(as a :class:`~dualsteer.runtime.files.run.RunData`, the form a run has when it
is read back from its folder) and the child writes the PNGs with
:func:`~dualsteer.runtime.viewing.plots.standard_plots`, the same bytes as this
process would write.  Without a safe fork, or when the child fails, this
process renders them itself.  This module imports neither matplotlib nor the
plot module: a command that writes no plots never loads them.
"""
from __future__ import annotations

import signal
import sys
from pathlib import Path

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


def _serve(conn) -> None:
    """The child: import the plot module, then render one job ``(run, folder)``
    and send back the paths (or ``None`` if rendering failed)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)       # the parent handles Ctrl-C and ends this process
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))     # exit, so that a grandchild is ended too
    from . import plots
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
    """``with PlotProcess() as renderer: ... renderer.render(run, folder)``: the
    standard figures of ``run`` as ``<name>.png`` in ``folder``, rendered by a
    child forked at construction (see the module docstring)."""

    def __init__(self):
        self._child = self._conn = None
        if not fork_is_safe():
            return
        import multiprocessing
        context = multiprocessing.get_context("fork")
        self._conn, theirs = context.Pipe()
        # not daemonic: the child forks a grandchild of its own (plots.standard_plots)
        self._child = context.Process(target=_serve, args=(theirs,), name="dualsteer-plots")
        self._child.start()
        theirs.close()

    def render(self, run, folder: str | Path) -> list[Path]:
        folder = Path(folder)
        paths = None
        if self._child is not None:
            try:
                self._conn.send((run_data(run, folder), folder))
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
