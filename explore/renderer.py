"""The app's figures drawn by two processes: a worker started with the app
(``spawn``: safe in a kernel, whose threads rule out a fork) draws the
pressures while this process draws the trajectory and the angles, the two
halves of the drawing time; between two updates each makes its next figures
ahead (:func:`~.figures.prepare`).  The worker gets the runs as
:class:`~dualsteer.runtime.files.RunData` (channels, units, parameters, label;
no model or solver).  Until it is ready (it imports matplotlib and the plots
first, a few seconds) and if it fails, this process draws everything itself:
the same figures either way."""
from __future__ import annotations

from pathlib import Path

from dualsteer.runtime.viewing import run_data

from .figures import FIGURES, figure_svgs, prepare

WORKER_FIGURES = ("pressures",)      # about half of the drawing time of FIGURES


def serve(conn) -> None:
    """The worker: say "ready", then draw each job ``(runs, names)`` and send the
    SVGs back (None when drawing failed: the app draws them itself); make the
    next figures ahead while waiting."""
    import signal
    signal.signal(signal.SIGINT, signal.SIG_IGN)     # a Ctrl-C (interrupt of the kernel) is the app's
    conn.send("ready")
    while True:
        try:
            runs, names = conn.recv()
        except (EOFError, OSError):
            return
        try:
            svgs = figure_svgs(runs, names)
        except Exception:                 # noqa: BLE001 (the app draws them again and raises it there)
            svgs = None
        conn.send(svgs)
        for _ in prepare(runs, names):
            if conn.poll():
                break


class Renderer:
    """``render(results)`` -> name -> SVG of :data:`~.figures.FIGURES`;
    ``parallel=False``: this process only."""

    def __init__(self, parallel: bool = True):
        self._conn = self._process = None
        self._ready = False
        if not parallel:
            return
        import multiprocessing
        context = multiprocessing.get_context("spawn")
        try:
            self._conn, theirs = context.Pipe()
            self._process = context.Process(target=serve, args=(theirs,), daemon=True,
                                            name="dualsteer-explore-figures")
            self._process.start()
            theirs.close()
        except OSError:
            self.close()

    @property
    def parallel(self) -> bool:
        """Whether the worker is ready to take its share."""
        if not self._ready and self._conn is not None:
            try:
                self._ready = self._conn.poll() and self._conn.recv() == "ready"
            except (EOFError, OSError):
                self.close()
        return self._ready

    @property
    def pid(self) -> int | None:
        """The worker's process id (None without a worker)."""
        return self._process.pid if self._process is not None else None

    def own(self, names=FIGURES) -> list[str]:
        """The figures this process draws (the rest go to the worker when it is ready)."""
        return [n for n in names if n not in WORKER_FIGURES or not self.parallel]

    def render(self, results, names=FIGURES) -> dict[str, bytes]:
        """Name -> SVG of each figure of ``names`` that has something to show."""
        return dict(self.each(results, names))

    def each(self, results, names=FIGURES):
        """(name, SVG) of each figure as soon as it is drawn: this process's share in
        the order of ``names`` while the worker draws its own, then the worker's."""
        theirs = [n for n in names if n not in self.own(names)]
        conn = self._conn
        if theirs and conn is not None:
            try:
                conn.send(([run_data(r, Path(".")) for r in results], theirs))
            except (OSError, ValueError):
                self.close()
                theirs = []
        else:
            theirs = []
        for name in names:
            if name not in theirs:
                yield from figure_svgs(results, [name]).items()
        if theirs and conn is not None:
            try:
                got = conn.recv()
            except (EOFError, OSError):
                self.close()
                got = None
            yield from (got if got is not None else figure_svgs(results, theirs)).items()

    def prepare(self, results, names=FIGURES):
        """The steps of making this process's next figures ahead (a generator)."""
        yield from prepare(results, self.own(names))

    def close(self) -> None:
        """End the worker."""
        if self._conn is not None:
            self._conn.close()
        if self._process is not None:
            if self._process.is_alive():
                self._process.terminate()
            self._process.join(5)
        self._conn = self._process = None
        self._ready = False
