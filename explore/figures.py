"""The app's figures: runtime/viewing's standard figures (trajectory with the
frames' outlines, angles, pressures) of the runs shown, overlaid, as SVG text
(matplotlib's SVG with text left as text draws in about half the time of a
PNG of the same figure), and the 3D player of the current run.  Between two
runs the app makes the next figures' axes and tick objects ahead
(:func:`prepare`: they do not depend on the data; about a third of the time a
figure takes)."""
from __future__ import annotations

import html
import io

from dualsteer.runtime.viewing import animate, plots

FIGURES = ("trajectory", "angles", "pressures")
SVG_STYLE: dict = {"svg.fonttype": "none", "svg.hashsalt": "dualsteer-explore"}


def figure_svgs(results, names=FIGURES) -> dict[str, bytes]:
    """Name -> SVG of each figure that has something to show for ``results`` (overlaid)."""
    import matplotlib

    out = {}
    with matplotlib.rc_context(SVG_STYLE):
        for name in names:
            fig = getattr(plots, name)(results)        # plots.STANDARD[name]: the function of that name
            if fig is None:
                continue
            buf = io.BytesIO()
            fig.savefig(buf, format="svg", metadata={"Date": None})
            out[name] = buf.getvalue()
    return out


def prepare(results, names=FIGURES):
    """A generator that makes the figures of the next update ahead, one a step (the
    runs' layout: ``results`` like the coming ones); what was made before and not
    used is dropped first."""
    plots.discard_prepared()
    yield from plots.prepare_figures(results, names)


def player_html(result, height: int = 480) -> str:
    """The 3D player of ``result`` (runtime/viewing's animation: play, pause and a
    time slider to scrub) as an iframe for an HTML output area."""
    doc = html.escape(animate(result).html(), quote=True)
    return (f'<iframe class="dualsteer-explore-3d" srcdoc="{doc}" style="width:100%;height:{height}px;'
            f'border:1px solid #ccc" sandbox="allow-scripts"></iframe>')
