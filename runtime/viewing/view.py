"""What every run offers, in memory (:class:`~dualsteer.runtime.simulation.Result`)
or read back from its folder (:class:`~dualsteer.runtime.files.run.RunData`): plots,
the 3D animation and a table.  Needs ``t``, ``channels``, ``channel(name)``,
``unit(name)`` and ``label`` from the class it is mixed into."""
from __future__ import annotations


class RunViews:
    def plot(self, channels=None):
        """The standard figures (or these ``channels`` on one figure) as a
        :class:`~dualsteer.runtime.viewing.plots.Figures`; shown inline in Jupyter,
        ``.save(folder)`` writes PNGs."""
        from . import plots
        return plots.figures(self, channels)

    def animate(self, fps: float = 20.0, start: float = 0.0, end: float | None = None,
                title: str | None = None):
        """The 3D animation (inline in Jupyter; ``.save("file.html"|".mp4"|".gif")``)."""
        from .animation import animate
        return animate(self, fps=fps, start=start, end=end, title=title)

    def to_dataframe(self):
        """Every channel as a pandas DataFrame indexed by ``t`` [s] (needs pandas:
        ``pip install 'dualsteer[pandas]'``); units in ``df.attrs["units"]``."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("to_dataframe needs pandas: pip install 'dualsteer[pandas]'") from None
        names = [c for c in self.channels if c != "t"]
        frame = pd.DataFrame({c: self.channel(c) for c in names},
                             index=pd.Index(self.t, name="t"))
        frame.attrs["units"] = {c: self.unit(c) for c in names}
        return frame
