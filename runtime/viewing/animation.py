"""3D animation of a run: a self-contained HTML player (three.js, embedded,
plays offline), an MP4 or GIF rendered with matplotlib, and inline display in
Jupyter.  All three draw the same :func:`runtime.viewing.scene.scene`."""
from __future__ import annotations

import html as html_escape
import json
import os
import tempfile
from importlib import resources
from pathlib import Path

from ..errors import InputError
from .scene import scene as make_scene

FORMATS = (".html", ".mp4", ".gif")


class AnimationError(InputError):
    """Bad animation request (one line)."""


def _asset(name: str) -> str:
    return resources.files(__package__).joinpath("assets", name).read_text(encoding="utf-8")


def html_document(scene: dict) -> str:
    """The player page with three.js and the scene embedded (no network needed)."""
    try:
        data = json.dumps(scene, separators=(",", ":"), allow_nan=False)
    except ValueError:
        raise AnimationError("the run has non-finite values (NaN or inf) in the channels drawn") from None
    # "</" inside the embedded script would end it early; three.min.js has none.
    page = _asset("animation.html").replace("/*__SCENE_JSON__*/",
                                            "const SCENE = " + data.replace("</", "<\\/") + ";", 1)
    return page.replace("/*__THREE_JS__*/", _asset("three.min.js"), 1)


def _atomic_write(path: Path, write) -> Path:
    """Write through a temporary file in the same folder, then move into place."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".dualsteer-", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        write(Path(tmp))
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


class Animation:
    """An animation of one run; ``save`` writes HTML, MP4 or GIF, and in Jupyter
    the object shows the HTML player inline."""

    def __init__(self, run, fps: float = 20.0, start: float = 0.0, end: float | None = None,
                 title: str | None = None):
        if fps <= 0:
            raise AnimationError(f"fps must be > 0, got {fps}")
        self.run = run
        self.fps = fps
        self.scene = make_scene(run, fps=fps, start=start, end=end, title=title)
        if len(self.scene["t"]) == 0:
            raise AnimationError(f"no output points between t = {start} s and t = {end} s")

    @property
    def n_frames(self) -> int:
        return len(self.scene["t"])

    def html(self) -> str:
        return html_document(self.scene)

    def _repr_html_(self) -> str:
        doc = html_escape.escape(self.html(), quote=True)
        return (f'<iframe srcdoc="{doc}" style="width:100%;height:560px;border:1px solid #ccc" '
                f'sandbox="allow-scripts"></iframe>')

    def save(self, path: str | Path, width: int = 800, height: int = 600) -> Path:
        """Write ``.html`` (player), ``.mp4`` or ``.gif`` (one image per frame)."""
        path = Path(path)
        suffix = path.suffix.lower()
        if suffix not in FORMATS:
            raise AnimationError(f"{path}: unknown format {suffix or '(none)'!r} (allowed: "
                                 f"{', '.join(FORMATS)})")
        if suffix == ".html":
            text = self.html()
            return _atomic_write(path, lambda p: p.write_text(text, encoding="utf-8"))
        from .video import write_video
        return _atomic_write(path, lambda p: write_video(self.scene, p, self.fps, width, height,
                                                         fmt=suffix[1:]))


def animate(run, fps: float = 20.0, start: float = 0.0, end: float | None = None,
            title: str | None = None) -> Animation:
    """The animation of a run (a Result or a run folder read by load_run)."""
    return Animation(run, fps=fps, start=start, end=end, title=title)

