"""`dualsteer simulate` on a scenario by path: the driver closes the loop,
the run folder holds the path error channels and figures; a path the
vehicle cannot turn is one line and exit 2 before anything runs."""
import json
import subprocess
import sys

import pytest


def _dualsteer(*args, cwd):
    return subprocess.run([sys.executable, "-m", "dualsteer", *args], cwd=cwd, capture_output=True, text=True)


@pytest.mark.slow
def test_simulate_drives_the_bundled_headland_turn(root, tmp_path):
    out = tmp_path / "run"
    r = _dualsteer("simulate", "headland_closed_loop", "--out", str(out), cwd=root)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "path error" in r.stdout
    header = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
    for column in ("path_lateral_error", "path_heading_error", "speed_error", "path_s"):
        assert column in header
    units = json.loads((out / "units.json").read_text())
    assert units["path_lateral_error"] == "m" and units["path_heading_error"] == "rad"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "complete"
    assert abs(summary["driving"]["final"]["lateral_error_m"]) < 0.1
    assert (out / "path.png").stat().st_size > 0 and (out / "path_error.png").stat().st_size > 0


def test_a_path_too_tight_for_the_mode_is_one_line_and_exit_2(root, tmp_path):
    f = tmp_path / "tight.toml"
    f.write_text(f'model = "tractor"\nparams = "{(root / "params" / "vega85.toml").as_posix()}"\n'
                 'duration = 5.0\n[path]\nsegments = [{ kind = "line", length = 14.0 }, '
                 '{ kind = "arc", radius = 1.2, angle = 3.0 }]\n[speed]\nset = 1.0\n[driver]\nmode = "front"\n')
    out = tmp_path / "out"
    r = _dualsteer("simulate", str(f), "--out", str(out), cwd=tmp_path)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1
    assert ("key 'path': the arc at s = 14 m has radius 1.2 m; front steering turns the rear axle's centre "
            "no tighter than 2.04 m") in lines[0]
    assert not out.exists()
