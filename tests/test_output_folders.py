"""Where a run is written (issue 9, case 3): a new, empty or earlier run folder
is replaced as a whole (atomically: an interrupted write leaves the earlier run
as it was); a folder holding anything else is refused unless forced."""
import json
import os
import subprocess
import sys
import tomllib

import pytest
from dualsteer.runtime.files.run import (
    RUN_MARKER,
    OutputFolderError,
    check_output_folder,
    load_run,
    output_folder_state,
)


@pytest.fixture(scope="module")
def toy_result(root):
    from dualsteer.runtime.files.scenario import scenario_from_table
    from dualsteer.runtime.simulation import simulate
    path = root / "scenarios" / "toy_lift.toml"
    table = tomllib.loads(path.read_text())
    table["duration"] = 0.2
    return simulate(scenario_from_table(table, path))


def listing(folder):
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def no_leftovers(parent):
    return not [p for p in parent.iterdir() if p.name.startswith(".dualsteer-")]


def test_a_run_folder_carries_the_marker(toy_result, tmp_path):
    out = toy_result.write(tmp_path / "run", plots=False)
    summary = json.loads((out / "summary.json").read_text())
    assert summary[RUN_MARKER] == {"format": 1, "shared": False}
    assert output_folder_state(out) == "run" and load_run(out).complete
    assert no_leftovers(tmp_path)


def test_a_folder_of_other_files_is_refused(toy_result, tmp_path):
    user = tmp_path / "params"
    user.mkdir()
    (user / "vega85.toml").write_text("gravity = 9.81\n")
    before = listing(user)
    with pytest.raises(OutputFolderError) as info:
        toy_result.write(user, plots=False)
    msg = str(info.value)
    assert "\n" not in msg and str(user) in msg and "not a dualsteer run folder" in msg
    assert "vega85.toml" in msg and "--force" in msg
    assert listing(user) == before and no_leftovers(tmp_path)


def test_force_writes_among_other_files_and_keeps_them(toy_result, tmp_path):
    user = tmp_path / "mine"
    user.mkdir()
    (user / "notes.txt").write_text("mine")
    toy_result.write(user, plots=False, force=True)
    assert (user / "notes.txt").read_text() == "mine" and (user / "trajectory.csv").exists()
    assert json.loads((user / "summary.json").read_text())[RUN_MARKER]["shared"] is True
    # the next run does not take the folder as its own (that would delete notes.txt)
    with pytest.raises(OutputFolderError, match="among other files"):
        toy_result.write(user, plots=False)
    toy_result.write(user, plots=False, force=True)
    assert (user / "notes.txt").read_text() == "mine"


def test_an_earlier_run_is_replaced_as_a_whole(toy_result, tmp_path):
    out = toy_result.write(tmp_path / "run")
    assert (out / "cylinders.png").exists()
    (out / "old-animation.html").write_text("of the earlier run")
    toy_result.write(out, plots=False)
    names = set(listing(out))
    assert names == {"trajectory.csv", "units.json", "summary.json", "parameters.json"}
    assert no_leftovers(tmp_path)


def test_an_interrupted_write_leaves_the_earlier_run(toy_result, tmp_path, monkeypatch):
    out = toy_result.write(tmp_path / "run", plots=False)
    before = listing(out)
    import dualsteer.runtime.viewing.plots as plots

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt
    monkeypatch.setattr(plots, "standard_plots", interrupted)
    with pytest.raises(KeyboardInterrupt):
        toy_result.write(out, plots=True)
    assert listing(out) == before and no_leftovers(tmp_path)


def test_a_failed_swap_puts_the_earlier_run_back(toy_result, tmp_path, monkeypatch):
    out = toy_result.write(tmp_path / "run", plots=False)
    before = listing(out)
    real_rename = os.rename
    calls = []

    def rename(src, dst):
        calls.append((src, dst))
        if len(calls) == 2:              # the new folder into place
            raise OSError(28, "No space left on device")
        return real_rename(src, dst)
    monkeypatch.setattr(os, "rename", rename)
    with pytest.raises(OutputFolderError, match="No space left"):
        toy_result.write(out, plots=False)
    monkeypatch.undo()
    assert listing(out) == before and no_leftovers(tmp_path)


def test_an_empty_folder_and_a_file(toy_result, tmp_path):
    (tmp_path / "empty").mkdir()
    assert check_output_folder(tmp_path / "empty") == "empty"
    toy_result.write(tmp_path / "empty", plots=False)
    assert output_folder_state(tmp_path / "empty") == "run"
    (tmp_path / "file").write_text("x")
    with pytest.raises(OutputFolderError, match="is a file"):
        toy_result.write(tmp_path / "file", plots=False, force=True)


def test_a_run_folder_from_before_the_marker_is_a_run_folder(toy_result, tmp_path):
    out = toy_result.write(tmp_path / "old", plots=False)
    summary = json.loads((out / "summary.json").read_text())
    del summary[RUN_MARKER]
    (out / "summary.json").write_text(json.dumps(summary))
    assert output_folder_state(out) == "run"


def test_simulate_refuses_a_folder_before_running(tmp_path, root):
    user = tmp_path / "params"
    user.mkdir()
    (user / "toy.toml").write_text((root / "params" / "toy.toml").read_text())
    cmd = [sys.executable, "-m", "dualsteer", "simulate", "scenarios/toy_lift.toml", "--quiet",
           "--no-plots", "--out", str(user)]
    r = subprocess.run(cmd, cwd=root, capture_output=True, text=True)
    assert r.returncode == 2 and "simulated" not in r.stdout
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "not a dualsteer run folder" in lines[0] and "--force" in lines[0]
    assert sorted(p.name for p in user.iterdir()) == ["toy.toml"]
    r = subprocess.run(cmd + ["--force"], cwd=root, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (user / "toy.toml").exists() and (user / "trajectory.csv").exists()
