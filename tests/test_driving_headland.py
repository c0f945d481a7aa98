"""dualsteer headland (driving/headland.py, headland_spec.py, headland_study.py,
headland_cli.py): the search finds the minimum of the headland a turn needs
over the radius among the turns that succeed; a real closed-loop turn is
judged by the issue's targets; the study file's faults are one line; the
command writes its table, summary and figures all or nothing."""
import json
import math

import numpy as np
import pytest
from dualsteer.driving import headland as hl
from dualsteer.driving.geometry import Geometry
from dualsteer.driving.headland import HeadlandCase, HeadlandRun, radius_range, search, turn_run
from dualsteer.driving.headland_spec import HeadlandError, load_headland
from dualsteer.driving.outline import Implement

import dualsteer as ds


def _case(vega85, mode="both", pattern="U", **kw):
    return HeadlandCase(mode, pattern, vega85, 2.5, 1, 1.0, Implement(1.0, 1.2), **kw)


def test_the_radius_range_follows_the_pattern_and_the_mode(vega85):
    g = Geometry.of(vega85)
    lo, hi = radius_range(_case(vega85), g)
    assert lo == pytest.approx(g.min_radius("both")) and hi == 1.25               # U: up to w / 2
    lo, hi = radius_range(_case(vega85, "front", "three_point"), g)
    assert lo == pytest.approx(g.min_radius("front")) and hi == pytest.approx(2 * lo)
    lo, hi = radius_range(_case(vega85, "both", "omega"), g)
    assert lo == pytest.approx(1.25)                                              # an omega needs w <= 2R
    why = radius_range(_case(vega85, "front", "U"), g)
    assert why == ("a U turn into the row 1 over (2.5 m) needs a radius <= 1.25 m; front steering turns no "
                   "tighter than 2.04 m")


def _fake(needed, succeeds):
    def run(case, radius):
        ok = succeeds(radius)
        return HeadlandRun(case.mode, case.pattern, radius, True, ok, needed(radius), needed(radius), "wheel FR",
                           0.0, 0.0, 0.0, 0.0, 1.0, 0.01, "" if ok else "ends 0.2 m off the row")
    return run


def test_the_search_finds_the_narrowest_headland_inside_the_range(vega85, monkeypatch):
    """m(R) = 2 + (R - 1.1)^2 (a minimum inside the range, as measured): found to the tolerance."""
    monkeypatch.setattr(hl, "turn_run", _fake(lambda r: 2 + (r - 1.1) ** 2, lambda r: True))
    result = search(_case(vega85, tolerance=0.01))
    assert abs(result.radius_m - 1.1) < 0.01 and result.width_m == pytest.approx(2.0, abs=1e-4)
    assert len(result.runs) <= 5 + 12


def test_the_search_keeps_to_the_turns_that_succeed(vega85, monkeypatch):
    """The unconstrained minimum's turns do not end on the row: the answer is the
    narrowest of those that do (at the edge of the succeeding radii)."""
    monkeypatch.setattr(hl, "turn_run", _fake(lambda r: 2 + (r - 1.0) ** 2, lambda r: r >= 1.15))
    result = search(_case(vega85, tolerance=0.01))
    assert result.best.succeeded and result.radius_m >= 1.15
    assert result.width_m <= 2 + (1.15 - 1.0) ** 2 + 0.03


def test_a_case_with_no_turn_that_succeeds_says_why(vega85, monkeypatch):
    monkeypatch.setattr(hl, "turn_run", _fake(lambda r: 2.0, lambda r: False))
    result = search(_case(vega85))
    assert not result.feasible and math.isnan(result.width_m)
    assert result.why.startswith("no turn of radius 0.915 to 1.25 m succeeded: ends 0.2 m off the row")


@pytest.mark.slow
def test_a_closed_loop_u_turn_is_judged_by_the_issue_s_targets(vega85):
    """A half circle into the next row (R 1.25 m, mode both, 1 m/s): it ends on the
    row (0.1 m, 2 deg, 0.1 m/s), and the headland it needs is its plan's within
    the path error: the implement's side 0.6 m beyond the rear axle's centre at the turn's apex."""
    run = turn_run(_case(vega85), 1.25)
    assert run.succeeded and run.complete and abs(run.lateral_m) < 0.1
    assert run.furthest_part == "implement"
    assert abs(run.needed_m - run.planned_m) < run.max_lateral_m
    assert run.needed_m > 1.25 + 0.6


STUDY = b'''spacing = 2.5
skip = 1
speed = 1.0
modes = ["both", "front"]
patterns = ["U", "three_point"]
tolerance = 0.05
[implement]
length = 1.0
width = 1.2
[targets]
heading = 2.0
'''


def test_the_study_file_is_read_into_cases(tmp_path):
    (tmp_path / "h.toml").write_bytes(STUDY)
    spec = load_headland(tmp_path / "h.toml")
    assert [(c.mode, c.pattern) for c in spec.cases] == [("both", "U"), ("both", "three_point"), ("front", "U"),
                                                          ("front", "three_point")]
    c = spec.cases[0]
    assert c.implement == Implement(1.0, 1.2, 0.7) and c.targets.heading == pytest.approx(math.radians(2))
    assert spec.files[0] == tmp_path / "h.toml"


@pytest.mark.parametrize("text, message", [
    (b"speed = 1.0\n", "key 'spacing': required"),
    (STUDY.replace(b'"front"]', b'"rear"]'),
     "key 'modes': must be a list of both, front, articulation, got ['both', 'rear']"),
    (STUDY.replace(b'"both", "front"', b'"both", "both"'), "key 'modes': must not repeat a value"),
    (STUDY.replace(b"width = 1.2", b"width = -1"), "key 'implement.width': must be > 0 [m]"),
    (b'params = "nosuch"\n' + STUDY, "key 'params': "),
])
def test_a_bad_study_file_is_one_line_naming_the_key(tmp_path, text, message):
    (tmp_path / "h.toml").write_bytes(text)
    with pytest.raises(HeadlandError) as exc:
        load_headland(tmp_path / "h.toml")
    assert "\n" not in str(exc.value) and str(exc.value).startswith(str(tmp_path / "h.toml"))
    assert message in str(exc.value)


@pytest.mark.slow
def test_the_command_writes_the_table_summary_and_figures(tmp_path, monkeypatch):
    """One case (both, U) through ``dualsteer headland``: headland.csv, runs.csv, summary.json, the figures."""
    from dualsteer.cli import main
    (tmp_path / "h.toml").write_bytes(b'spacing = 2.5\nspeed = 1.0\nmodes = ["both"]\npatterns = ["U"]\n'
                                      b'tolerance = 0.2\nscan = 3\n')
    assert main(["headland", str(tmp_path / "h.toml"), "--out", str(tmp_path / "out")]) == 0
    out = tmp_path / "out"
    summary = json.loads((out / "summary.json").read_text())
    case = summary["cases"][0]
    assert (case["mode"], case["pattern"]) == ("both", "U") and 1.5 < case["headland_m"] < 3.0
    written = {p.name for p in out.iterdir()}
    assert {"headland.csv", "runs.csv", "headland.png", "outlines.png", "headland.txt"} <= written
    rows = (out / "runs.csv").read_text().splitlines()
    assert rows[0].startswith("mode,pattern,radius,succeeded,needed_m") and len(rows) - 1 == case["runs"]
    # an earlier output folder of headland is replaced; another command's is refused
    assert main(["headland", str(tmp_path / "h.toml"), "--out", str(out), "--no-plots"]) == 0
    assert not (out / "headland.png").exists()


def test_ds_headland_takes_a_table_and_says_why_a_pattern_cannot_turn():
    study = ds.headland({"spacing": 2.5, "speed": 1.0, "modes": ["front"], "patterns": ["U"]})
    (row,) = study.rows()
    assert math.isnan(row["headland_m"]) and row["runs"] == 0
    assert row["why"].endswith("front steering turns no tighter than 2.04 m")
    assert "none" in study.text() and study.as_dict()["cases"][0]["headland_m"] is None


def test_the_command_refuses_bad_input_in_one_line_before_any_run(tmp_path, capsys):
    from dualsteer.cli import main
    (tmp_path / "h.toml").write_bytes(STUDY.replace(b"speed = 1.0", b"speed = 0"))
    assert main(["headland", str(tmp_path / "h.toml"), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "key 'speed': must be > 0 [m/s]" in err
    assert not (tmp_path / "out").exists()
    np.testing.assert_equal(main(["headland", str(tmp_path / "nosuch.toml")]), 2)


@pytest.mark.slow
def test_the_cases_run_as_tasks_on_a_local_dask_cluster_in_their_order():
    """workers > 1: one task per case on the sweep machinery's local cluster; the
    results come back in the order of the cases (here two that need no run)."""
    study = ds.headland({"spacing": 2.5, "speed": 1.0, "modes": ["front", "articulation"], "patterns": ["U"],
                         "workers": 2})
    assert [(r["mode"], r["runs"]) for r in study.rows()] == [("front", 0), ("articulation", 0)]
    assert study.rows()[1]["why"].endswith("articulation steering turns no tighter than 2.4 m")
