"""Sweep files are validated completely before anything runs: every rejection
is one line naming the file and the key; the designs they make are the ones asked for."""
import json
import tomllib

import numpy as np
import pytest
from dualsteer.runtime.errors import InputError
from dualsteer.studies.sweep.design import build_design
from dualsteer.studies.sweep.fitfile import load_fit
from dualsteer.studies.sweep.spec import load_sweep

BORE, FLOW = "cylinders.P1.bore", "circuit.boom.pump_flow"

GOOD = f"""
name = "good"
params = "toy"
scenarios = [{{ file = "toy_lift", duration = 1.0 }}]
[vary]
method = "grid"
[vary.parameters]
"{BORE}" = {{ values = [0.035, 0.04] }}
"{FLOW}" = {{ min = 0.5e-4, max = 1.5e-4, count = 3 }}
[results]
metrics = ["peak_pressure"]
channels = {{ theta = ["min"] }}
keep = ["theta"]
"""


def _write(tmp_path, text, name="sweep.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def _with(changes: dict) -> dict:
    table = tomllib.loads(GOOD)
    for dotted, value in changes.items():
        *head, last = dotted.split("/")
        t = table
        for h in head:
            t = t.setdefault(h, {})
        if value is None:
            t.pop(last, None)
        else:
            t[last] = value
    return table


def _toml(table) -> str:
    """A small TOML writer for the test tables (strings, numbers, lists, tables)."""
    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{ " + ", ".join(f"{json.dumps(k)} = {value(x)}" for k, x in v.items()) + " }"
        return repr(v)
    return "\n".join(f"{json.dumps(k)} = {value(v)}" for k, v in table.items()) + "\n"


def test_a_good_sweep_file_and_its_grid(tmp_path):
    spec = load_sweep(_write(tmp_path, GOOD))
    d = build_design(spec)
    assert d.keys == (BORE, FLOW) and d.n_runs == 6
    np.testing.assert_allclose(d.points[:, 1], [0.5e-4, 1e-4, 1.5e-4] * 2)
    np.testing.assert_allclose(d.points[:, 0], [0.035] * 3 + [0.04] * 3)
    assert spec.scenarios[0].scenario.duration == 1.0
    assert spec.units()[FLOW] == "m^3/s" and spec.units()["min(theta)"] == "rad"
    assert spec.digest == load_sweep(_write(tmp_path, GOOD + "# a comment\n", "same.toml")).digest


BAD = [
    ({"colour": "red"}, "'colour'"),
    ({"scenarios": None}, "'scenarios'"),
    ({"scenarios": ["no_such_scenario"]}, "'scenarios[0].file'"),
    ({"scenarios": [{"file": "toy_lift", "duration": -1.0}]}, "'scenarios[0].duration'"),
    ({"scenarios": ["toy_lift", "toy_lift"]}, "'scenarios[1].name'"),
    ({"scenarios": ["toy_lift", "figure8"]}, "'scenarios'"),
    ({"backend": "fortran"}, "'backend'"),
    ({"params": "no_such_params"}, "'params'"),
    ({"solver": {"tolerance": 1e-3}}, "'scenarios[0]'"),
    ({"vary/method": "random"}, "'vary.method'"),
    ({"vary/parameters": {"cylinders.P1.bor": {"values": [0.04]}}}, "did you mean cylinders.P1.bore"),
    ({"vary/parameters": {"points.pivot": {"values": [0.04]}}}, "only scalar parameters"),
    ({"vary/parameters": {BORE: {"values": [0.04, "big"]}}}, f"'vary.parameters.{BORE}.values'"),
    ({"vary/parameters": {BORE: {"values": [-0.04]}}}, "must be > 0"),
    ({"vary/parameters": {BORE: {"values": [0.015]}}}, "must be larger than cylinders.P1.rod_diameter"),
    ({"vary/parameters": {BORE: {"min": 0.05, "max": 0.04, "count": 2}}}, f"'vary.parameters.{BORE}.max'"),
    ({"vary/parameters": {BORE: {"min": 0.03, "max": 0.04}}}, f"'vary.parameters.{BORE}.count'"),
    ({"vary/parameters": {BORE: {"values": [0.03], "step": 1}}}, f"'vary.parameters.{BORE}.step'"),
    ({"vary/parameters": {BORE: {"values": [0.04], "tied": ["circuit.boom.pump_flow"]}}}, "same unit"),
    ({"vary/method": "sobol", "vary/samples": 10,
      "vary/parameters": {BORE: {"min": 0.03, "max": 0.04}}}, "power of 2"),
    ({"vary/method": "lhs", "vary/parameters": {BORE: {"min": 0.03, "max": 0.04}}}, "'vary.samples'"),
    ({"vary/method": "list", "vary/parameters": {BORE: {"values": [0.03, 0.04]}, FLOW: {"values": [1e-4]}}},
     "same number of values"),
    ({"vary/sobol_indices": True}, "'vary.sobol_indices'"),
    ({"vary/method": "covariance", "vary/samples": 8, "vary/parameters": None}, "'vary.fit'"),
    ({"set": {BORE: 0.04}}, f"'set.{BORE}'"),
    ({"set": {"bodies.V2.mass": -5.0}}, "'set.bodies.V2.mass'"),
    ({"results/metrics": ["turning_radius"]}, "turning_radius: model toy"),
    ({"results/metrics": ["fun"]}, "unknown metric 'fun'"),
    ({"results/keep": ["gamma"]}, "'results.keep'"),
    ({"results/channels": {"theta": ["median"]}}, "unknown statistic 'median'"),
    ({"results/reference": "nominal"}, "'results.reference'"),
    ({"results": {}}, "nothing to keep"),
    ({"execution": {"runs_per_task": 0}}, "'execution.runs_per_task'"),
]


@pytest.mark.parametrize("changes, key", BAD, ids=[b[1][:40] for b in BAD])
def test_bad_sweep_files_get_one_line_naming_file_and_key(tmp_path, changes, key):
    path = _write(tmp_path, _toml(_with(changes)))
    with pytest.raises(InputError) as err:
        load_sweep(path)
    msg = str(err.value)
    assert "\n" not in msg and str(path) in msg and key in msg, msg


def test_unreadable_sweep_files(tmp_path):
    with pytest.raises(InputError, match="file not found"):
        load_sweep(tmp_path / "missing.toml")
    with pytest.raises(InputError, match="not valid TOML"):
        load_sweep(_write(tmp_path, "name = \n"))


def test_latin_hypercube_and_sobol_samples_are_seeded_and_within_bounds(tmp_path):
    base = _with({"vary": {"method": "lhs", "samples": 16, "seed": 7,
                           "parameters": {BORE: {"min": 0.03, "max": 0.05},
                                          FLOW: {"min": 1e-5, "max": 1e-3, "log": True}}}})
    a = build_design(load_sweep(_write(tmp_path, _toml(base), "a.toml")))
    b = build_design(load_sweep(_write(tmp_path, _toml(base), "b.toml")))
    np.testing.assert_array_equal(a.points, b.points)
    # one sample in each of the 16 strata of each (log-)scaled axis
    u = np.column_stack([(a.points[:, 0] - 0.03) / 0.02, np.log(a.points[:, 1] / 1e-5) / np.log(100)])
    for j in range(2):
        assert sorted(np.floor(u[:, j] * 16).astype(int)) == list(range(16))
    base["vary"]["seed"] = 8
    assert not np.array_equal(a.points, build_design(load_sweep(_write(tmp_path, _toml(base), "c.toml"))).points)
    base["vary"]["method"] = "sobol"
    s = build_design(load_sweep(_write(tmp_path, _toml(base), "d.toml")))
    assert s.points.shape == (16, 2) and np.all((s.points[:, 0] >= 0.03) & (s.points[:, 0] <= 0.05))


def test_list_runs_and_scenarios_number_the_runs(tmp_path):
    table = _with({"scenarios": [{"file": "toy_lift", "duration": 1.0},
                                 {"file": "toy_lift", "duration": 0.5, "name": "short"}],
                   "vary": {"method": "list", "parameters": {BORE: {"values": [0.03, 0.04, 0.05]},
                                                             "bodies.V2.mass": {"values": [90.0, 100.0, 110.0]}}}})
    d = build_design(load_sweep(_write(tmp_path, _toml(table))))
    assert d.scenarios == ("toy_lift", "short") and d.n_runs == 6
    r = d.run(5)
    assert (r.point, r.scenario, r.changes) == (2, 1, {BORE: 0.05, "bodies.V2.mass": 110.0})


def _fit(tmp_path, matrix=None, **extra):
    fit = {"parameters": {"bodies.V2.mass": 105.0, "cylinders.P1.bore": 0.041},
           "covariance": {"keys": ["bodies.V2.mass", "cylinders.P1.bore"],
                          "matrix": matrix or [[4.0, 0.002], [0.002, 4e-6]]},
           "ties": {"cylinders.P1.bore": []}, **extra}
    path = tmp_path / "fit.json"
    path.write_text(json.dumps(fit))
    return path


def test_samples_from_a_fit_have_its_mean_and_covariance(tmp_path):
    _fit(tmp_path)
    table = _with({"vary": {"method": "covariance", "fit": "fit.json", "samples": 1024, "seed": 1}})
    d = build_design(load_sweep(_write(tmp_path, _toml(table))))
    assert d.keys == ("bodies.V2.mass", "cylinders.P1.bore")
    np.testing.assert_allclose(d.points.mean(axis=0), [105.0, 0.041], rtol=1e-3)
    C = np.cov(d.points.T)
    np.testing.assert_allclose(np.sqrt(np.diag(C)), [2.0, 2e-3], rtol=0.05)
    assert C[0, 1] / np.sqrt(C[0, 0] * C[1, 1]) == pytest.approx(0.5, abs=0.05)


def test_ties_of_a_fit_move_together(tmp_path, toy):
    path = tmp_path / "fit.json"
    path.write_text(json.dumps({"parameters": {"cylinders.P1.bore": 0.041},
                                "covariance": {"keys": ["cylinders.P1.bore"], "matrix": [[1e-6]]},
                                "ties": {"cylinders.P1.bore": ["cylinders.P1.rod_diameter"]}}))
    # (a silly tie, bore = rod, but it shows the mechanism: every sample is rejected by validation)
    table = _with({"vary": {"method": "covariance", "fit": "fit.json", "samples": 4}})
    with pytest.raises(InputError, match="fit's estimates make an invalid parameter set: "
                                         "cylinders.P1.rod_diameter: must be smaller"):
        load_sweep(_write(tmp_path, _toml(table)))


BAD_FITS = [
    ({"matrix": [[4.0, 1.0], [0.0, 4e-6]]}, "symmetric"),
    ({"matrix": [[1.0, 2.0], [2.0, 1.0]]}, "positive semi-definite"),
    ({"matrix": [[1.0, 0.0]]}, "2 x 2"),
    ({"matrix": [[1.0, 0.0], [0.0, float("nan")]]}, "finite"),
]


@pytest.mark.parametrize("change, what", BAD_FITS, ids=[b[1] for b in BAD_FITS])
def test_bad_fit_files(tmp_path, change, what):
    path = _fit(tmp_path, **change)
    with pytest.raises(InputError) as err:
        load_fit(path)
    assert str(path) in str(err.value) and "covariance.matrix" in str(err.value) and what in str(err.value)


def test_fit_files_name_known_keys(tmp_path):
    path = tmp_path / "fit.json"
    path.write_text(json.dumps({"parameters": {"bodies.V2.mas": 1.0},
                                "covariance": {"keys": ["bodies.V2.mas"], "matrix": [[1.0]]}}))
    table = _with({"vary": {"method": "covariance", "fit": "fit.json", "samples": 4}})
    with pytest.raises(InputError, match="'vary.fit'.*bodies.V2.mas.*not a parameter"):
        load_sweep(_write(tmp_path, _toml(table)))
    path.write_text("{not json")
    with pytest.raises(InputError, match="fit.json: not valid JSON"):
        load_fit(path)


def test_the_sweep_files_the_docs_name_are_valid():
    """Every sweep file named by README.md and docs/sweeps.md loads (the
    commands themselves are run by test_readme, or by hand for the docs)."""
    import re
    from pathlib import Path
    root = Path(__file__).resolve().parent.parent
    named = set()
    for doc in ("README.md", "docs/sweeps.md"):
        named |= set(re.findall(r"dualsteer sweep (studies/\S+\.toml)", (root / doc).read_text()))
        named |= set(re.findall(r'ds\.sweep\("(studies/\S+\.toml)"', (root / doc).read_text()))
    assert {"studies/examples/toy_bore_flow.toml", "studies/examples/headland_bore_flow.toml"} <= named
    for name in sorted(named):
        spec = load_sweep(root / name)
        assert build_design(spec).n_runs > 0, name


def test_a_reference_path_from_a_csv_file(tmp_path):
    (tmp_path / "path.csv").write_text("x,y\n0,0\n10,0\n10,5\n")
    table = _with({"params": "vega85", "scenarios": [{"file": "headland_turn", "duration": 2.0}],
                   "vary": {"method": "list", "parameters": {"cylinders.P1.bore": {"values": [0.05]}}},
                   "results": {"metrics": ["lateral_deviation"], "reference": "path.csv"}})
    spec = load_sweep(_write(tmp_path, _toml(table)))
    np.testing.assert_array_equal(spec.results.reference["headland_turn"], [[0, 0], [10, 0], [10, 5]])
    (tmp_path / "path.csv").write_text("east,north\n0,0\n")
    with pytest.raises(InputError, match="'results.reference'.*header x,y"):
        load_sweep(_write(tmp_path, _toml(table)))


# -- issue 20: limits before allocation, unreadable files -----------------------------------------

@pytest.mark.parametrize("changes, words", [
    ({"vary/parameters": {BORE: {"min": 0.03, "max": 0.05, "count": 10**9}}},
     ["key 'vary.parameters'", "a grid of 1000000000 values", "at most 1,000,000 runs"]),
    ({"vary/parameters": {BORE: {"min": 0.03, "max": 0.05, "count": 10**5},
                          FLOW: {"min": 0.5e-4, "max": 1.5e-4, "count": 10**5}}},
     ["a grid of 100000 x 100000 values", "1e+10 runs"]),
    ({"vary/method": "lhs", "vary/samples": 10**9, "vary/parameters": {BORE: {"min": 0.03, "max": 0.04}}},
     ["key 'vary.samples'", "1000000000 samples"]),
    ({"vary/method": "sobol", "vary/samples": 2**19, "vary/sobol_indices": True,
      "vary/parameters": {BORE: {"min": 0.03, "max": 0.04}}}, ["key 'vary.samples'", "(parameters + 2)"]),
    ({"execution": {"workers": 10**6}}, ["key 'execution.workers'", "4 per core"]),
])
def test_the_number_of_runs_and_workers_is_limited_before_anything_is_allocated(tmp_path, changes, words):
    """The issue: count = 1e9, samples = 1e9 or a 1e5 x 1e5 grid were a MemoryError."""
    path = _write(tmp_path, _toml(_with(changes)))
    with pytest.raises(InputError) as err:
        load_sweep(path)
    assert all(w in str(err.value) for w in words), str(err.value)


def test_a_sweep_file_that_is_no_text_or_a_folder_is_one_line(tmp_path):
    latin = tmp_path / "latin.toml"
    latin.write_bytes(GOOD.encode() + b"# caf\xe9\n")
    with pytest.raises(InputError, match="latin.toml: line .*: not UTF-8"):
        load_sweep(latin)
    with pytest.raises(InputError, match="is a folder"):
        load_sweep(tmp_path)
    folder = tmp_path / "scenario.toml"
    folder.mkdir()
    with pytest.raises(InputError, match="key 'scenarios\\[0\\].file'"):
        load_sweep(_write(tmp_path, _toml(_with({"scenarios": [str(folder)]}))))
    with pytest.raises(InputError, match="a sweep file .TOML. or a table"):
        load_sweep(42)


def test_a_fit_json_that_is_no_text_or_too_large_is_one_line(tmp_path):
    bad = tmp_path / "fit.json"
    bad.write_bytes(b'{"parameters": {"a": 1.0}, "x": "caf\xe9"}')
    with pytest.raises(InputError, match="fit.json: line 1: not UTF-8"):
        load_fit(bad)
    keys = [f"k{i}" for i in range(1001)]
    bad.write_text(json.dumps({"parameters": dict.fromkeys(keys, 1.0), "covariance": {"keys": keys, "matrix": []}}))
    with pytest.raises(InputError, match="key 'covariance.keys': 1001 keys; at most 1000"):
        load_fit(bad)
