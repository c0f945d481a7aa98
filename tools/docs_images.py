"""Regenerate the example images in docs/img/ from the figure-eight run:
``make images`` (needs Chromium for the frame of the HTML player)."""
from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from dualsteer.runtime.simulation import simulate
from dualsteer.runtime.viewing import Renderer, animate, plots

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))          # `python tools/docs_images.py` (make images): the tests' browser helper
from tests.browser import find_chromium, screenshot  # noqa: E402

IMG = ROOT / "docs" / "img"


def main() -> int:
    IMG.mkdir(parents=True, exist_ok=True)
    result = simulate(ROOT / "scenarios" / "figure8.toml")
    for name in ("trajectory", "angles", "cylinders", "pressures"):
        print(plots.save(plots.STANDARD[name](result), IMG / f"{name}.png", dpi=90))
    anim = animate(result, fps=20)
    from PIL import Image
    frame = Renderer(anim.scene, 800, 600).frame(int(9.0 * 20))
    Image.fromarray(frame).save(IMG / "video_frame.png")
    print(IMG / "video_frame.png")
    if find_chromium() is None:
        print("no Chromium: docs/img/animation_frame.png not updated", file=sys.stderr)
        return 1
    with tempfile.TemporaryDirectory() as tmp:
        page = anim.save(Path(tmp) / "figure8.html")
        print(screenshot(page, IMG / "animation_frame.png", fragment="t=9.0", size=(1000, 650)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
