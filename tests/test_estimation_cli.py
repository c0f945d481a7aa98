"""`dualsteer estimate` and ds.estimate on the toy arm: the output folder
(estimated.csv with every channel and its sd, summary.json, the figures),
MDF4 input with its mapping, and bad files and options as one line and exit 2
before the filter runs."""
import json

import pytest
from estimation_data import TOY_SCENARIO, TOY_SENSORS, dualsteer, estimation_file, make_truth


@pytest.fixture(scope="module")
def toy(tmp_path_factory):
    return make_truth(tmp_path_factory.mktemp("toy-estimate"), TOY_SCENARIO.format(duration=2.0), TOY_SENSORS,
                      estimation_file(tractor=False))


def test_estimate_writes_every_channel_with_its_sd_and_the_consistency_summary(toy, tmp_path):
    out = tmp_path / "out"
    r = dualsteer("estimate", str(toy / "estimate.toml"), "--truth", str(toy / "run"), "--out", str(out), cwd=toy)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "real time" in r.stdout and "rejected" in r.stdout
    header = (out / "estimated.csv").read_text().splitlines()[0].split(",")
    for c in ("t", "theta", "sd(theta)", "F_P1", "sd(F_P1)", "p_boom_A", "sd(p_boom_A)", "theta_dot"):
        assert c in header
    rows = (out / "estimated.csv").read_text().splitlines()[1:]
    assert len(rows) == 201                                  # 2 s at 100 Hz, both ends
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "complete" and summary["dualsteer_run"]["kind"] == "estimate"
    assert summary["steps"] == 201 and summary["wall_time_s"] > 0
    assert set(summary["rejected_samples"]) == {"angle", "pressure"}
    assert summary["truth"]["nees"]["dof"] == 5 and summary["truth"]["rms_errors"]["theta"]["rms_error"] < 0.002
    assert (out / "estimate.png").stat().st_size > 0 and (out / "nees.png").stat().st_size > 0
    units = json.loads((out / "units.json").read_text())
    assert units["theta"] == "rad" and units["sd(p_boom_A)"] == "Pa"


def test_the_same_from_the_mdf4_file_and_python(toy, tmp_path):
    import dualsteer as ds
    a = ds.estimate(toy / "estimate.toml")
    b = ds.estimate(toy / "estimate.toml", measured=toy / "measured" / "measured.mf4",
                    mapping=toy / "measured" / "mapping.toml")
    assert a.complete and b.complete
    assert abs(a.channel("theta")[-1] - b.channel("theta")[-1]) < 1e-6
    assert a.sd("theta")[-1] == pytest.approx(b.sd("theta")[-1], rel=1e-6)
    out = a.write(tmp_path / "py", plots=False)
    assert (out / "estimated.csv").is_file() and not (out / "estimate.png").exists()


BAD = {
    "rate = 100.0": ("rate = -1.0", "key 'rate'"),
    'measured = "measured/measured.csv"': ('measured = "measured/nothere.csv"', "key 'measured'"),
    "[initial]": ("[initial]\nstd = { nosuch = 1.0 }", "key 'initial.std.nosuch'"),
    "[process]": ("[time_offset]\ngps = 0.1\n[process]", "key 'time_offset.gps'"),
    "draw = 1": ("draw = 1\nbogus = 2", "key 'initial.bogus'"),
}


@pytest.mark.parametrize("old", list(BAD))
def test_a_bad_estimation_file_is_one_line_naming_the_key_and_exit_2(toy, tmp_path, old):
    new, key = BAD[old]
    text = (toy / "estimate.toml").read_text()
    assert old in text
    bad = toy / f"bad_{abs(hash(old))}.toml"
    bad.write_text(text.replace(old, new, 1))
    r = dualsteer("estimate", str(bad), "--out", str(tmp_path / "out"), cwd=toy)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and str(bad.name) in lines[0] and key in lines[0], lines
    assert not (tmp_path / "out").exists()


def test_bad_options_are_one_line_and_exit_2(toy, tmp_path):
    cases = [(["--truth", str(toy / "measured")], "run"),           # not a run folder
             (["--out", str(toy / "measured")], "output folder"),   # another command's folder
             (["--measured", str(toy / "sensors.toml")], "--measured"),
             (["--params", "vega85"], "vega85")]
    for options, word in cases:
        r = dualsteer("estimate", str(toy / "estimate.toml"), *options, cwd=toy)
        lines = r.stderr.strip().splitlines()
        assert r.returncode == 2 and len(lines) == 1 and word in lines[0], (options, lines)
