"""Where a run is written (issue 9, case 3): a new, empty or earlier run folder
is replaced as a whole (atomically: an interrupted write leaves the earlier run
as it was); a folder holding anything else is refused unless forced."""
import json
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from dualsteer.runtime.files.run import (
    RUN_MARKER,
    OutputFolderError,
    check_output_folder,
    load_run,
    output_folder_state,
)

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def toy_result(root):  # noqa: D103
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
    assert summary[RUN_MARKER] == {"format": 1, "kind": "simulate", "shared": False}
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
    assert check_output_folder(tmp_path / "empty", kind="simulate") == "empty"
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


# -- issue 20: kinds, inputs, the whole path ---------------------------------------------------

def _listing_deep(folder):
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def _one_error_line(capsys):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("dualsteer: error:"), err
    return err[0]


def test_calibrate_never_replaces_the_folder_of_its_measured_data(toy_calibration, copy_of, capsys):
    """The issue's data loss: `calibrate calib.toml --out <the folder of measured data
    it reads>` deleted measured.csv, .mf4 and mapping.toml; with --force too."""
    from dualsteer.cli import main
    folder = copy_of(toy_calibration)
    before = _listing_deep(folder / "data")
    for force in ([], ["--force"]):
        assert main(["calibrate", str(folder / "calib.toml"), "--out", str(folder / "data"), "--quiet",
                     *force]) == 2
        line = _one_error_line(capsys)
        assert "holds the output of `dualsteer measure`" in line and str(folder / "data") in line
        assert _listing_deep(folder / "data") == before


def test_measure_never_replaces_another_commands_run(toy_calibration, copy_of, capsys):
    """The issue's `dualsteer measure run --out <another simulate run>` deleted that run."""
    import shutil

    from dualsteer.cli import main
    folder = copy_of(toy_calibration)
    shutil.copytree(folder / "run", folder / "other-run")
    before = {name: _listing_deep(folder / name) for name in ("run", "other-run")}
    for out in ("run", "other-run"):
        for force in ([], ["--force"]):
            assert main(["measure", str(folder / "run"), "--out", str(folder / out), *force]) == 2
            assert "holds the output of `dualsteer simulate`" in _one_error_line(capsys)
    assert {name: _listing_deep(folder / name) for name in before} == before


def test_a_folder_holding_an_input_is_refused_even_with_force(toy_calibration, copy_of, capsys):
    from dualsteer.cli import main
    folder = copy_of(toy_calibration)
    mine = folder / "mine"
    mine.mkdir()
    (mine / "lift.toml").write_text((folder / "lift.toml").read_text())
    (mine / "notes.txt").write_text("keep")
    before = _listing_deep(mine)
    for cmd in (["simulate", str(mine / "lift.toml")], ["sensitivity", str(mine / "lift.toml"), "--wrt",
                                                        "bodies.V2.mass"]):
        assert main([*cmd, "--out", str(mine), "--force", "--no-plots"]) == 2
        line = _one_error_line(capsys)
        assert "an input of this command" in line and "lift.toml" in line
    calib = mine / "calib.toml"          # at any depth, symlinks resolved
    calib.write_text((folder / "calib.toml").read_text().replace('"lift.toml"', f'"{folder / "lift.toml"}"')
                     .replace('"data/', f'"{folder}/data/'))
    link = folder / "link"
    link.symlink_to(mine)
    assert main(["calibrate", str(link / "calib.toml"), "--out", str(folder), "--force", "--quiet"]) == 2
    assert "an input of this command" in _one_error_line(capsys)
    assert _listing_deep(mine) == {**before, "calib.toml": calib.read_bytes()}


@pytest.mark.parametrize("command", ["simulate", "sensitivity", "measure", "calibrate", "stability", "tipover",
                                     "sweep", "identifiability"])
def test_the_whole_out_path_is_checked_before_any_work(command, toy_calibration, tmp_path, capsys, monkeypatch):
    """`--out afile/sub`: one line before the work starts (the work functions fail the test)."""
    import dualsteer.calibration.fit as fit
    import dualsteer.calibration.sensitivities as sens
    import dualsteer.runtime.simulation as sim
    import dualsteer.studies.stability.locus as locus
    import dualsteer.studies.sweep.engine as engine
    import dualsteer.studies.tipover as tip

    from dualsteer.cli import main
    for module, name in ((sim, "simulate"), (sens, "simulate_sensitivities"), (fit, "calibrate"),
                         (locus, "stability"), (tip, "tipover"), (engine, "sweep")):
        monkeypatch.setattr(module, name, lambda *a, **k: pytest.fail("worked before checking --out"))
    (tmp_path / "afile").write_text("a file\n")
    out = str(tmp_path / "afile" / "sub")
    t = toy_calibration
    args = {"simulate": [str(t / "lift.toml")], "sensitivity": [str(t / "lift.toml"), "--wrt", "bodies.V2.mass"],
            "measure": [str(t / "run")], "calibrate": [str(t / "calib.toml")], "stability": ["vega85"],
            "tipover": [], "sweep": [str(ROOT / "studies" / "examples" / "toy_bore_flow.toml")],
            "identifiability": [str(t / "lift.toml"), "--wrt", "bodies.V2.mass"]}[command]
    if command == "identifiability":
        out = str(tmp_path / "afile" / "report.md")
    assert main([command, *args, "--out", out]) == 2
    line = _one_error_line(capsys)
    assert "afile is a file, not a folder" in line and out in line


def test_an_unwritable_folder_is_refused_before_any_work(toy_result, tmp_path):
    if os.geteuid() == 0:
        pytest.skip("root may write anywhere")
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    try:
        with pytest.raises(OutputFolderError, match="permission denied"):
            check_output_folder(locked / "run", kind="simulate")
    finally:
        locked.chmod(0o755)


def test_replacing_a_run_keeps_the_output_folders_of_other_commands_in_it(toy_result, tmp_path):
    """RUN/measured (written by `dualsteer measure RUN`) survives a new run into RUN."""
    from dualsteer.calibration.sensors import load_sensors, measure, write_measurement
    out = toy_result.write(tmp_path / "run", plots=False)
    sensors = load_sensors(None, toy_result.model)
    write_measurement(measure(toy_result, sensors), sensors, out / "measured", source=str(out))
    kept = _listing_deep(out / "measured")
    (out / "stale.txt").write_text("of the earlier run")
    toy_result.write(out, plots=False)
    assert _listing_deep(out / "measured") == kept and not (out / "stale.txt").exists()
    assert no_leftovers(tmp_path)


def test_force_never_writes_over_a_file_it_did_not_write(toy_result, tmp_path):
    user = tmp_path / "mine"
    user.mkdir()
    (user / "summary.json").write_text('{"mine": true}')
    with pytest.raises(OutputFolderError, match="did not write"):
        toy_result.write(user, plots=False, force=True)
    assert (user / "summary.json").read_text() == '{"mine": true}' and no_leftovers(tmp_path)


def test_every_kind_of_output_folder_is_recognised_old_ones_too(toy_result, tmp_path):
    from dualsteer.runtime.files.run import KINDS, folder_kind
    out = toy_result.write(tmp_path / "run", plots=False)
    assert folder_kind(out) == ("simulate", False) and set(KINDS) == {
        "simulate", "sensitivity", "measure", "calibrate", "sweep", "stability", "tipover", "turning",
        "headland"}
    legacy = {"sensitivity.json": ({RUN_MARKER: {"format": 1, "shared": False}}, "sensitivity"),
              "fit.json": ({RUN_MARKER: {"format": 1, "shared": False}}, "calibrate"),
              "sensors.json": ({RUN_MARKER: {"format": 1, "shared": True}}, "measure"),
              "sweep.json": ({"digest": "abc", "name": "s"}, "sweep")}
    for name, (index, kind) in legacy.items():
        folder = tmp_path / kind
        folder.mkdir()
        (folder / name).write_text(json.dumps(index))
        assert folder_kind(folder)[0] == kind
    for study in ("stability", "tipover"):
        folder = tmp_path / study
        folder.mkdir()
        (folder / "summary.json").write_text(json.dumps({RUN_MARKER: {"format": 1, "shared": False},
                                                         "study": study}))
        assert folder_kind(folder) == (study, False)
        with pytest.raises(OutputFolderError, match=f"holds the output of `dualsteer {study}`"):
            toy_result.write(folder, plots=False, force=True)


def test_an_output_file_is_written_whole_and_never_over_an_input(tmp_path):
    from dualsteer.runtime.files.run import write_output_file
    scenario = tmp_path / "s.toml"
    scenario.write_text("duration = 1.0\n")
    with pytest.raises(OutputFolderError, match="is an input of this command"):
        write_output_file(scenario, "# report\n", inputs=[scenario], what="--out")
    with pytest.raises(OutputFolderError, match="is a folder"):
        write_output_file(tmp_path, "# report\n")
    path = write_output_file(tmp_path / "sub" / "report.md", "# report\n")
    assert path.read_text() == "# report\n" and not list(tmp_path.rglob("*.tmp"))
