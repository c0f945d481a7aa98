"""ds.explore in a real browser: the app served by Voila on loopback, rendered
by headless Chromium (driven over its DevTools protocol: tests/devtools.py), a
slider dragged with the mouse; the figure must change (its image in the DOM and
its pixels on screen) within a time limit.  Skipped where there is no Chromium
(CI installs Debian's: .ci/run)."""
import os
import socket
import subprocess
import sys
import time

import nbformat
import pytest
from browser import BrowserError, find_chromium

LIMIT = 240.0           # [s] for the whole test: server, kernel, first run, the drag and the redraw
REDRAW_LIMIT = 30.0     # [s] from the release of the mouse to the new figure on screen

APP = """\
import dualsteer as ds
from dualsteer.runtime.files import data_path, read_toml

table = read_toml(data_path("headland_turn"))
table.pop("params")
table["duration"] = 2.0       # [s] the first seconds of the headland turn: a quick run
app = ds.explore(table, params="vega85", vary={"bodies.V2.mass": (400.0, 2000.0)}, view=False)
app
"""

IMAGE = "img.dualsteer-explore-trajectory"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def voila(tmp_path):
    pytest.importorskip("voila")
    pytest.importorskip("websocket")
    book = nbformat.v4.new_notebook()
    book.cells = [nbformat.v4.new_code_cell(APP)]
    book.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nbformat.write(book, tmp_path / "explore_app.ipynb")
    port = _free_port()
    env = {**os.environ, **{f"JUPYTER_{k}_DIR": str(tmp_path / f"jupyter-{k.lower()}")
                            for k in ("CONFIG", "DATA", "RUNTIME")}}
    log = open(tmp_path / "voila.log", "w")
    server = subprocess.Popen([sys.executable, "-m", "voila", "explore_app.ipynb", f"--port={port}",
                               "--no-browser", "--Voila.ip=127.0.0.1", "--VoilaConfiguration.show_tracebacks=True"],
                              cwd=tmp_path, env=env, stdout=log, stderr=subprocess.STDOUT)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1).close()
                break
            except OSError:
                assert server.poll() is None, (tmp_path / "voila.log").read_text()[-2000:]
                time.sleep(0.2)
        yield f"http://127.0.0.1:{port}/", tmp_path / "voila.log"
    finally:
        server.terminate()
        try:
            server.wait(20)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait()
        log.close()


@pytest.mark.skipif(find_chromium() is None, reason="no Chromium (CI installs Debian's chromium)")
def test_dragging_a_slider_in_the_browser_reruns_and_redraws_the_figure(voila):
    from devtools import Page

    url, log = voila
    start = time.monotonic()
    with Page() as page:
        page.goto(url)
        left = LIMIT - (time.monotonic() - start)
        loaded = (f"(() => {{ const i = document.querySelector('{IMAGE}'); "
                  "return i && i.naturalWidth > 0 ? i.src : null })()")
        try:
            first = page.wait_for(loaded, left, "the app's first figure")
        except BrowserError as exc:
            raise AssertionError(f"{exc}; Voila's log: {log.read_text()[-3000:]}") from None
        status = "document.querySelector('.dualsteer-explore-status').innerText"
        assert page.evaluate(status).startswith("run 1 (numba)")
        box = page.evaluate(f"(() => {{ const r = document.querySelector('{IMAGE}').getBoundingClientRect(); "
                            "return {x: r.x, y: r.y, width: r.width, height: r.height}; })()")
        before = page.screenshot(box)
        handle = page.evaluate("(() => { const h = document.querySelector('.dualsteer-explore-control .noUi-handle');"
                               " const r = h.getBoundingClientRect(); return [r.x + r.width / 2, r.y + r.height / 2];"
                               " })()")
        readout = ("(() => { const r = document.querySelector('.dualsteer-explore-control .widget-readout'); "
                   "return r.value || r.innerText; })()")
        mass = float(page.evaluate(readout))
        page.drag(handle[0], handle[1], 60)
        released = time.monotonic()
        changed = (f"(() => {{ const i = document.querySelector('{IMAGE}'); "
                   f"return i && i.src !== {first!r} && i.naturalWidth > 0 && "
                   f"{status}.startsWith('run 2') ? i.src : null }})()")
        page.wait_for(changed, min(REDRAW_LIMIT, LIMIT - (released - start)), "the figure redrawn after the drag")
        redraw = time.monotonic() - released
        assert float(page.evaluate(readout)) > mass + 50          # the slider moved to a heavier rear frame
        assert page.evaluate(status).startswith("run 2 (numba)")
        time.sleep(0.3)                                            # let the new image paint
        after = page.screenshot(box)
        assert after != before, "the figure on screen is the same after the drag"
    assert redraw < REDRAW_LIMIT and time.monotonic() - start < LIMIT
