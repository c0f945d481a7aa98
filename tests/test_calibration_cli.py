"""`dualsteer sensitivity` and `dualsteer measure` on the toy arm: their output
folders follow the rules of run folders (refuse a folder of other files, --force
keeps them, an earlier output is replaced as a whole, nothing half-written), and
bad input is a one-line error with exit status 2."""
import json

import pytest
from dualsteer.runtime.files.run import RUN_MARKER, output_folder_state

import dualsteer as ds
from dualsteer.cli import main


def _err_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("dualsteer: error:"), err
    return err[0]


def _user_folder(tmp_path):
    user = tmp_path / "mine"
    user.mkdir()
    (user / "notes.txt").write_text("my notes\n")
    return user


def test_sensitivity_writes_a_marked_folder_and_replaces_it_as_a_whole(tmp_path, capsys):
    out = tmp_path / "sens"
    args = ["sensitivity", "toy_lift", "--wrt", "bodies.V2.mass", "--out", str(out), "--no-plots"]
    assert main(args) == 0
    info = json.loads((out / "sensitivity.json").read_text())
    assert info[RUN_MARKER] == {"format": 1, "kind": "sensitivity", "shared": False}
    assert output_folder_state(out) == "run"
    header = (out / "sensitivity.csv").read_text().splitlines()[0]
    assert header.startswith("t,") and "d(theta)/d(bodies.V2.mass)" in header
    (out / "stale.txt").write_text("from before\n")
    assert main(args) == 0                                   # replaced as a whole
    assert not (out / "stale.txt").exists() and (out / "sensitivity.csv").exists()


def test_sensitivity_refuses_a_folder_of_other_files_before_running(tmp_path, capsys, monkeypatch):
    import dualsteer.calibration.sensitivities as S
    user = _user_folder(tmp_path)
    monkeypatch.setattr(S, "sensitivity", lambda *a, **k: pytest.fail("ran before checking --out"))
    assert main(["sensitivity", "toy_lift", "--wrt", "bodies.V2.mass", "--out", str(user)]) == 2
    line = _err_line(capsys)
    assert str(user) in line and "not a dualsteer run folder" in line and "--force" in line
    assert sorted(p.name for p in user.iterdir()) == ["notes.txt"]


def test_sensitivity_with_force_keeps_the_other_files(tmp_path, capsys):
    user = _user_folder(tmp_path)
    assert main(["sensitivity", "toy_lift", "--wrt", "bodies.V2.mass", "--out", str(user), "--no-plots",
                 "--force"]) == 0
    assert (user / "notes.txt").read_text() == "my notes\n" and (user / "sensitivity.csv").exists()
    assert output_folder_state(user) == "shared"


@pytest.mark.parametrize("wrt, expected", [("bodies.V2.mas", "bodies.V2.mas"), ("bodies.V2.cm", "name one element"),
                                           ("bodies.V2.mass+bodies.P1A.mass", "tied keys must have equal values")])
def test_sensitivity_bad_keys_are_one_line_errors(tmp_path, capsys, wrt, expected):
    out = tmp_path / "s"
    assert main(["sensitivity", "toy_lift", "--wrt", wrt, "--out", str(out)]) == 2
    assert expected in _err_line(capsys)
    assert not out.exists()


def test_measure_follows_the_output_folder_rules(tmp_path, capsys):
    run = tmp_path / "run"
    ds.simulate("toy_lift").write(run, plots=False)
    assert main(["measure", str(run)]) == 0                    # default: RUN_DIR/measured
    measured = run / "measured"
    assert json.loads((measured / "sensors.json").read_text())[RUN_MARKER]["shared"] is False
    assert {"measured.csv", "measured.mf4", "mapping.toml"} <= {p.name for p in measured.iterdir()}
    first = (measured / "measured.csv").read_text()
    assert main(["measure", str(run)]) == 0                    # the same seed: the same data, replaced
    assert (measured / "measured.csv").read_text() == first
    capsys.readouterr()
    user = _user_folder(tmp_path)
    assert main(["measure", str(run), "--out", str(user)]) == 2
    assert "not a dualsteer run folder" in _err_line(capsys)
    assert sorted(p.name for p in user.iterdir()) == ["notes.txt"]
    assert main(["measure", str(run), "--out", str(user), "--force"]) == 0
    assert (user / "notes.txt").exists() and (user / "measured.csv").exists()


def test_measure_of_a_folder_that_is_not_a_run_is_a_one_line_error(tmp_path, capsys):
    user = _user_folder(tmp_path)
    assert main(["measure", str(user), "--out", str(tmp_path / "m")]) == 2
    assert str(user) in _err_line(capsys)
    assert not (tmp_path / "m").exists()
