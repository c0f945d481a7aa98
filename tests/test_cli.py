"""The dualsteer command: a run writes its results; bad input gets one line,
no traceback and no output folder."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def dualsteer(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "dualsteer", *args], cwd=cwd, capture_output=True,
                          text=True)


def test_simulate_writes_results(tmp_path):
    out = tmp_path / "toy"
    r = dualsteer("simulate", "scenarios/toy_lift.toml", "--out", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    assert "results in" in r.stdout
    for name in ("trajectory.csv", "summary.json", "units.json", "cylinders.png", "pressures.png"):
        assert (out / name).exists(), name
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "complete" and summary["solver"]["steps"] > 0
    header = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "t" and "theta" in header and "cyl_P1" in header and "E" in header


def test_simulate_ends_without_the_teardown_after_flushing_its_output(tmp_path):
    """The command's process ends once simulate has returned and its output is
    flushed (to a pipe here): no atexit handler runs after simulate, one does after
    a command that keeps the teardown (plot)."""
    out = tmp_path / "toy"
    code = ("import atexit, sys; atexit.register(lambda: print('teardown ran')); "
            "from dualsteer.cli import entry; entry()")

    def command(*args):
        return subprocess.run([sys.executable, "-c", code, *args], cwd=ROOT, capture_output=True, text=True)

    ran = command("simulate", "scenarios/toy_lift.toml", "--out", str(out), "--quiet", "--no-plots")
    assert ran.returncode == 0, ran.stderr
    assert ran.stdout.splitlines()[-1].startswith("results in") and "teardown ran" not in ran.stdout
    bad = command("simulate", str(tmp_path / "none.toml"))
    assert bad.returncode == 2 and "none.toml" in bad.stderr and "teardown ran" not in bad.stdout
    plotted = command("plot", str(out))
    assert plotted.returncode == 0, plotted.stderr
    assert plotted.stdout.splitlines()[-1] == "teardown ran"


def test_figure8_columns(tmp_path, root):
    """The CSV of a tractor run has the documented columns (short run of figure8)."""
    scen = tmp_path / "short.toml"
    text = (root / "scenarios" / "figure8.toml").read_text().replace("duration = 25.0", "duration = 0.5")
    scen.write_text(text.replace('params = "../params/vega85.toml"', f'params = "{root}/params/vega85.toml"'))
    out = tmp_path / "f8"
    r = dualsteer("simulate", str(scen), "--out", str(out), "--quiet", "--no-plots")
    assert r.returncode == 0, r.stderr
    header = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
    bodies = ["V1", "V2", "VFL", "VFR", "VBL", "VBR", "VAL", "VAR", "P1A", "P1B", "P2A", "P2B",
              "P3A", "P3B", "P4A", "P4B", "BD"]
    expected = ["t"] + [f"{b}.{c}" for b in bodies for c in ("x", "y", "z", "yaw", "pitch", "roll")]
    expected += ["gamma", "delta_FL", "delta_FR", "cyl_P1", "cyl_P2", "cyl_P3", "cyl_P4", "E"]
    expected += [f"p_P{i}_{s}" for i in range(1, 5) for s in "AB"]
    expected += [f"{w}.F{c}" for w in ("FL", "FR", "BL", "BR") for c in "xyz"]
    assert not set(expected) - set(header)


@pytest.mark.parametrize("edit, fragment", [
    (lambda s: s.replace("duration = 4.0", "duration = -4.0"), "'duration'"),
    (lambda s: s.replace("[solver]", "[solver]\norder = 3"), "solver.order"),
    (lambda s: s.replace('kind = "table"', 'kind = "wiggle"'), "'inputs.valve_boom.kind'"),
    (lambda s: s.replace("duration = 4.0", "duration = 1e9").replace("output_rate = 50.0",
                                                                      "output_rate = 1e6"),
     "allowed: at most"),
])
def test_bad_scenario_is_one_line(tmp_path, root, edit, fragment):
    scen = tmp_path / "bad.toml"
    text = (root / "scenarios" / "toy_lift.toml").read_text()
    scen.write_text(edit(text).replace('params = "../params/toy.toml"', f'params = "{root}/params/toy.toml"'))
    out = tmp_path / "never"
    r = dualsteer("simulate", str(scen), "--out", str(out))
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr
    assert fragment in lines[0] and "bad.toml" in lines[0]
    assert not out.exists()


def test_bad_parameter_file_is_one_line(tmp_path, root):
    bad = tmp_path / "heavy.toml"
    bad.write_text(f'extends = "{root}/params/toy.toml"\n[bodies.V2]\nmass = -1\n')
    out = tmp_path / "never"
    r = dualsteer("simulate", "scenarios/toy_lift.toml", "--params", str(bad), "--out", str(out))
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "heavy.toml" in lines[0] and "bodies.V2.mass" in lines[0]
    assert not out.exists()


def test_bad_option_is_rejected():
    r = dualsteer("simulate", "scenarios/toy_lift.toml", "--backend", "fortran")
    assert r.returncode == 2 and "invalid choice" in r.stderr and "Traceback" not in r.stderr


def test_solver_failure_exit_code_and_message(tmp_path, root):
    scen = tmp_path / "hard.toml"
    text = (root / "scenarios" / "toy_lift.toml").read_text()
    text = text.replace("max_step = 0.01", "max_step = 0.01\nmax_steps = 20")
    scen.write_text(text.replace('params = "../params/toy.toml"', f'params = "{root}/params/toy.toml"'))
    out = tmp_path / "part"
    r = dualsteer("simulate", str(scen), "--out", str(out), "--quiet")
    assert r.returncode == 1
    assert "solver failed at t =" in r.stderr and "incomplete" in r.stderr and "Traceback" not in r.stderr
    assert json.loads((out / "summary.json").read_text())["status"] == "incomplete"
