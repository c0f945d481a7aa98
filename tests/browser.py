"""Screenshots of an animation page in headless Chromium (software WebGL), for
the tests and the documentation images.  Chromium is not a dependency of
dualsteer: :func:`find_chromium` returns None where there is none."""
from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

CANDIDATES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
FLAGS = ("--headless=new", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
         "--use-angle=swiftshader", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--hide-scrollbars")


class BrowserError(RuntimeError):
    pass


def find_chromium() -> str | None:
    for name in CANDIDATES:
        path = shutil.which(name)
        if path:
            return path
    return None


def screenshot(page: str | Path, png: str | Path, fragment: str = "", size: tuple[int, int] = (1000, 700),
               chromium: str | None = None, timeout: float = 120.0) -> Path:
    """Render ``page`` (a local HTML file; ``fragment`` e.g. ``t=3.5``) to ``png``."""
    chromium = chromium or find_chromium()
    if chromium is None:
        raise BrowserError("no Chromium found (install Debian's chromium package)")
    page, png = Path(page).resolve(), Path(png).resolve()
    url = page.as_uri() + (f"#{fragment}" if fragment else "")
    with tempfile.TemporaryDirectory(prefix="dualsteer-chromium-") as profile:
        cmd = [chromium, *FLAGS, f"--user-data-dir={profile}", f"--window-size={size[0]},{size[1]}",
               "--virtual-time-budget=5000", f"--screenshot={png}", url]
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    if not png.is_file():
        raise BrowserError(f"chromium wrote no screenshot (exit {done.returncode}): {done.stderr[-500:]}")
    return png
