"""Run folders read back: same channels and parameters as the run in memory;
bad folders rejected with one line."""
import json

import numpy as np
import pytest
from dualsteer.runtime.files.run import RunError, load_run


def test_run_folder_round_trip(short_tractor_result, short_tractor_run):
    res, run = short_tractor_result, short_tractor_run
    assert run.complete and run.model_name == "tractor"
    assert np.allclose(run.t, res.t)
    for name in ("V1.x", "gamma", "p_P1_A", "FL.Fz", "E", "spin_FL"):
        assert np.allclose(run.channel(name), res.channel(name), rtol=1e-9, atol=1e-12)
    assert run.param("cylinders.P1.stroke") == res.param("cylinders.P1.stroke")
    assert np.array_equal(run.param("points.articulation"), res.param("points.articulation"))
    assert run.unit("p_P1_A") == "Pa" and run.unit("t") == "s"


def test_not_a_run_folder(tmp_path):
    with pytest.raises(RunError, match="not a run folder"):
        load_run(tmp_path / "nothing")
    (tmp_path / "half").mkdir()
    (tmp_path / "half" / "trajectory.csv").write_text("t,a\n0,1\n")
    with pytest.raises(RunError, match="summary.json missing"):
        load_run(tmp_path / "half")


def test_bad_trajectory_is_one_line(short_tractor_run, tmp_path):
    bad = tmp_path / "bad"
    bad.mkdir()
    for name in ("summary.json", "parameters.json"):
        (bad / name).write_text((short_tractor_run.path / name).read_text())
    (bad / "trajectory.csv").write_text("t,x\n0,1\n0.1,oops\n")
    with pytest.raises(RunError) as err:
        load_run(bad)
    assert "trajectory.csv" in str(err.value) and "\n" not in str(err.value)
    (bad / "summary.json").write_text("{not json")
    with pytest.raises(RunError, match="not valid JSON"):
        load_run(bad)


def test_parameters_json_holds_every_value_used(short_tractor_run):
    saved = json.loads((short_tractor_run.path / "parameters.json").read_text())
    assert saved["model"] == "tractor"
    assert saved["parameters"]["bodies.V1.mass"] == 1210.0
    assert saved["parameters"]["circuit.central.relief_pressure"] == 1.6e7
