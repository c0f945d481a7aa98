"""The animation: scene geometry from the parameter set, HTML that plays
offline (checked in headless Chromium), MP4 and GIF with one image per frame."""
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from dualsteer.runtime.viewing.animation import Animation, AnimationError, animate
from dualsteer.runtime.viewing.scene import scene, shapes

ROOT = Path(__file__).resolve().parent.parent


def dualsteer(*args):
    return subprocess.run([sys.executable, "-m", "dualsteer", *args], cwd=ROOT, capture_output=True,
                          text=True)


def test_scene_has_every_body_and_shape(short_tractor_run):
    sc = scene(short_tractor_run, fps=10)
    assert len(sc["t"]) == 41 and sc["t"][-1] == pytest.approx(4.0)
    drawn = {s["body"] for s in sc["shapes"]}
    assert drawn == {"V1", "V2", "VAL", "VAR", "VFL", "VFR", "VBL", "VBR", "BD",
                     "P1A", "P1B", "P2A", "P2B", "P3A", "P3B", "P4A", "P4B"}
    for _body, pose in sc["bodies"].items():
        assert len(pose["p"]) == 3 * 41 and len(pose["q"]) == 4 * 41
        q = np.reshape(pose["q"], (-1, 4))
        assert np.allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-5)
    assert set(sc["tracks"]) == {"FL", "FR", "BL", "BR"}
    assert sc["follow"] == "V1"


def test_cylinder_tubes_telescope_between_their_pins(short_tractor_run):
    """Barrel and rod overlap over the whole stroke: at the closed length the rod
    reaches the barrel's pin end, fully extended it is still inside."""
    run = short_tractor_run
    for c in ("P1", "P3"):
        barrel, rod = [s for s in shapes(run) if s["body"] in (f"{c}A", f"{c}B")]
        lb = np.linalg.norm(np.subtract(barrel["to"], barrel["from"]))
        lr = np.linalg.norm(np.subtract(rod["to"], rod["from"]))
        closed, stroke = run.param(f"cylinders.{c}.closed_length"), run.param(f"cylinders.{c}.stroke")
        assert lb < closed                      # the barrel never pokes through the rod eye
        assert lb + lr > closed + stroke         # overlap left at full extension
        assert rod["radius"] < barrel["radius"]


def test_html_is_self_contained(short_tractor_run, tmp_path):
    path = animate(short_tractor_run, fps=5).save(tmp_path / "a.html")
    text = path.read_text()
    assert "const SCENE = " in text and "THREE" in text
    assert not re.search(r"""(src|href)\s*=\s*["']https?://""", text)
    assert "/*__SCENE_JSON__*/" not in text and "/*__THREE_JS__*/" not in text
    data = json.loads(re.search(r"const SCENE = (\{.*?\});\n", text, flags=re.S).group(1))
    assert len(data["t"]) == 21


def test_jupyter_shows_it_inline(short_tractor_run):
    html = animate(short_tractor_run, fps=2)._repr_html_()
    assert html.startswith("<iframe srcdoc=") and "const SCENE" in html


@pytest.mark.parametrize("fmt", ["gif", "mp4"])
def test_video_has_one_image_per_frame(short_tractor_run, tmp_path, fmt):
    anim = animate(short_tractor_run, fps=5, start=1.0, end=3.0)
    assert anim.n_frames == 11
    path = anim.save(tmp_path / f"a.{fmt}", width=320, height=240)
    if fmt == "gif":
        from PIL import Image
        with Image.open(path) as im:
            assert im.n_frames == 11 and im.size == (320, 240)
    else:
        import imageio_ffmpeg
        frames, _ = imageio_ffmpeg.count_frames_and_secs(str(path))
        assert frames == 11
    assert not list(tmp_path.glob(".dualsteer-*"))


def test_bad_requests_are_refused(short_tractor_run, tmp_path):
    with pytest.raises(AnimationError, match="allowed: .html, .mp4, .gif"):
        animate(short_tractor_run).save(tmp_path / "a.avi")
    with pytest.raises(AnimationError, match="fps"):
        Animation(short_tractor_run, fps=0)
    with pytest.raises(AnimationError, match="no output points"):
        animate(short_tractor_run, start=10.0)
    assert not list(tmp_path.iterdir())


def test_cli_plot_and_animate(short_tractor_run, tmp_path):
    run_dir = str(short_tractor_run.path)
    r = dualsteer("plot", run_dir, run_dir, "--out", str(tmp_path / "cmp"))
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "cmp" / "trajectory.png").exists() and (tmp_path / "cmp" / "pressures.png").exists()
    r = dualsteer("plot", run_dir, "--channels", "gamma", "F_P1", "--out", str(tmp_path / "ch"))
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "ch" / "channels-gamma-F_P1.png").exists()
    r = dualsteer("animate", run_dir, "-o", str(tmp_path / "a.gif"), "--fps", "2", "--width", "200",
                  "--height", "150")
    assert r.returncode == 0, r.stderr
    assert "9 frames" in r.stdout


@pytest.mark.parametrize("args, message", [
    (["plot", "no/such/run"], "not a run folder"),
    (["plot", "{run}", "--channels", "nosuch"], "'nosuch' is in none of the runs"),
    (["animate", "{run}", "-o", "{tmp}/x.avi"], "allowed: .html, .mp4, .gif"),
    (["animate", "{run}", "-o", "{tmp}/x.gif", "--fps", "-1"], "must be > 0"),
])
def test_cli_bad_input_is_one_line(short_tractor_run, tmp_path, args, message):
    args = [a.format(run=short_tractor_run.path, tmp=tmp_path) for a in args]
    r = dualsteer(*args)
    assert r.returncode == 2
    assert message in r.stderr and "Traceback" not in r.stderr
    assert not list(tmp_path.iterdir())


def _render(scene_dict, tmp_path, name):
    from dualsteer.runtime.viewing.animation import html_document

    from tests.browser import screenshot
    page = tmp_path / f"{name}.html"
    page.write_text(html_document(scene_dict))
    from PIL import Image
    with Image.open(screenshot(page, tmp_path / f"{name}.png", fragment="t=2.0", size=(900, 600))) as im:
        return np.asarray(im.convert("RGB"), dtype=float)


def test_html_in_headless_chromium_shows_the_tractor(short_tractor_run, tmp_path):
    """Rendered with and without the two frame boxes: the pixels that differ are
    tinted towards the boxes' colours (red front frame, blue rear frame), and
    the page is a real picture, not a blank canvas."""
    from dualsteer.runtime.viewing.scene import FRAME_COLOURS

    from tests.browser import find_chromium
    if find_chromium() is None:
        pytest.skip("no Chromium found: install Debian's chromium package (.ci/run does) to run this test")
    full = scene(short_tractor_run, fps=10)
    bare = dict(full, shapes=[s for s in full["shapes"] if s["kind"] != "box"])
    a, b = _render(full, tmp_path, "full"), _render(bare, tmp_path, "bare")
    assert a.shape == (600, 900, 3)
    assert a.std() > 10 and len(np.unique(a.reshape(-1, 3), axis=0)) > 500      # a picture
    changed = np.abs(a - b).sum(axis=2) > 30
    assert changed.mean() > 0.01, "the frame boxes cover part of the view"
    diff, base = (a - b)[changed], b[changed]
    towards = np.zeros(len(diff), dtype=bool)
    for colour in FRAME_COLOURS:                   # front frame, rear frame (the drawing's order)
        rgb = np.array([int(colour[k:k + 2], 16) for k in (1, 3, 5)], dtype=float)
        towards |= np.einsum("ij,ij->i", diff, rgb - base) > 0
    assert towards.mean() > 0.9
    # the followed front frame is in the middle of the view: red-shifted pixels there
    red_shift = (a - b)[..., 0] - (a - b)[..., 2]
    assert (red_shift[150:450, 225:675] > 20).sum() > 500
