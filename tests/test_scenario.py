"""Scenarios and typed input profiles."""
import math

import numpy as np
import pytest
from dualsteer.runtime.files.profiles import PackedInputs, ProfileError, parse_profile
from dualsteer.runtime.files.scenario import ScenarioError, load_scenario, scenario_from_table


def test_figure8_scenario(root):
    s = load_scenario(root / "scenarios" / "figure8.toml")
    assert s.duration == 25.0 and s.model == "tractor"
    assert len(s.output_times()) == 501
    assert s.inputs["T_FL"].value(3.0) == 100.0 and s.inputs["T_BL"].value(3.0) == 0.0
    assert s.inputs["valve_central"].value(1.0) == pytest.approx(math.sin(0.5))


PROFILES = [
    {"kind": "constant", "value": 2.5},
    {"kind": "step", "time": 1.0, "before": -1.0, "after": 3.0},
    {"kind": "ramp", "start": 0.5, "end": 2.0, "from": 0.0, "to": 4.0},
    {"kind": "sine", "amplitude": 2.0, "omega": 0.5, "phase": 0.3, "offset": 1.0, "start": 0.2},
    {"kind": "sine", "amplitude": 1.0, "frequency": 2.0},
    {"kind": "table", "time": [0.0, 1.0, 2.5], "value": [0.0, 1.0, -2.0]},
]


def test_profiles_agree_numpy_numba_casadi(tmp_path):
    import casadi as ca
    csv = tmp_path / "u.csv"
    csv.write_text("t,valve\n0,0\n1,1\n2.5,-2\n")
    profs = [parse_profile(p, "x", tmp_path) for p in PROFILES]
    profs.append(parse_profile({"kind": "csv", "file": "u.csv", "column": "valve"}, "x", tmp_path))
    packed = PackedInputs.pack(profs)
    t = ca.SX.sym("t")
    f = ca.Function("f", [t], [ca.vertcat(*[p.casadi(t) for p in profs])])
    out = np.zeros(len(profs))
    for tt in np.linspace(-0.5, 3.0, 57):
        ref = np.array([p.value(tt) for p in profs])
        assert np.allclose(packed.evaluate(tt, out), ref, atol=1e-14)
        assert np.allclose(np.array(f(tt)).ravel(), ref, atol=1e-14)
    assert profs[-1].value(1.75) == profs[-2].value(1.75) == pytest.approx(-0.5)


def test_idas_input_coefficients_give_the_profile_on_every_interval(tmp_path):
    """The CasADi path's piecewise input coefficients (a + b t + A sin(w t + phi) per
    grid interval) are the profile's value at every midpoint, for every kind, and
    the right form: a ramp or a table is linear only between its ends, a sine
    oscillates only from its start."""
    csv = tmp_path / "u.csv"
    csv.write_text("t,valve\n0,0\n1,1\n2.5,-2\n")
    specs = PROFILES + [{"kind": "csv", "file": "u.csv", "column": "valve"}]
    mids = np.concatenate([np.linspace(-0.5, 3.0, 71), [0.0, 0.2, 0.5, 1.0, 2.0, 2.5]])
    for spec in specs:
        prof = parse_profile(spec, "x", tmp_path)
        a, b, amp, w, phi = prof.coefficients(mids)
        np.testing.assert_allclose(a + b * mids + amp * np.sin(w * mids + phi), [prof.value(m) for m in mids],
                                   atol=1e-12, err_msg=spec["kind"])
        if spec["kind"] == "ramp":          # linear on [start, end)
            outside = (mids < spec["start"]) | (mids >= spec["end"])
        elif spec["kind"] == "sine":        # oscillating from its start
            outside = mids < spec.get("start", 0.0)
        elif spec["kind"] in ("table", "csv"):
            times = spec.get("time", [0.0, 1.0, 2.5])
            outside = (mids < times[0]) | (mids >= times[-1])
        else:                               # constant, step
            outside = np.ones(len(mids), dtype=bool)
        assert np.all(b[outside] == 0) and np.all(amp[outside] == 0), spec["kind"]
        assert np.all(b[~outside] != 0) or spec["kind"] == "sine", spec["kind"]
        assert np.all(amp[~outside] != 0) or spec["kind"] != "sine"


def test_every_evaluation_of_a_profile_is_the_same_arithmetic_as_its_kind(tmp_path):
    """The one representation (pieces a + b s + A sin(w s + phi)) gives, in numpy,
    numba and the IDAS coefficients, the numbers of each kind's own formula, to
    the last bit (a ramp from + (to - from) (t - start) / (end - start), a sine
    offset + amplitude sin(omega (t - start) + phase), a table linear between
    samples and held outside)."""
    import math

    ramp, sine, table = (parse_profile(PROFILES[k], "x", tmp_path) for k in (2, 3, 5))
    packed = PackedInputs.pack([ramp, sine, table])
    out = np.zeros(3)
    for t in np.concatenate([np.linspace(-0.5, 3.0, 151), [0.5, 2.0, 0.2, 1.0, 2.5]]):
        t = float(t)
        r = 0.0 if t < 0.5 else 4.0 if t >= 2.0 else 0.0 + (4.0 - 0.0) * ((t - 0.5) / (2.0 - 0.5))
        s = 1.0 if t < 0.2 else 1.0 + 2.0 * math.sin(0.5 * (t - 0.2) + 0.3)
        k = min(max(int(np.searchsorted([0.0, 1.0, 2.5], t, side="right")) - 1, 0), 1)
        ts, vs = [0.0, 1.0, 2.5], [0.0, 1.0, -2.0]
        tb = (vs[0] if t < ts[0] else vs[-1] if t >= ts[-1]
              else vs[k] + (vs[k + 1] - vs[k]) * ((t - ts[k]) / (ts[k + 1] - ts[k])))
        assert [ramp.value(t), sine.value(t), table.value(t)] == [r, s, tb], t
        assert list(packed.evaluate(t, out)) == [r, s, tb], t
    a, b, amp, w, phi = ramp.coefficients([1.0])[:, 0]
    assert (b, a) == (4.0 / 1.5, 0.0 - 4.0 / 1.5 * 0.5)
    a, b, amp, w, phi = sine.coefficients([1.0])[:, 0]
    assert (a, amp, w, phi) == (1.0, 2.0, 0.5, 0.3 - 0.5 * 0.2)


@pytest.mark.parametrize("spec, fragment", [
    ({"kind": "square"}, "'kind'"),
    ({"kind": "sine"}, "'amplitude'"),
    ({"kind": "sine", "amplitude": 1, "omega": 1, "frequency": 1}, "either omega"),
    ({"kind": "step", "time": 1, "before": 0, "after": 1, "slope": 2}, "'slope'"),
    ({"kind": "ramp", "start": 2, "end": 1, "from": 0, "to": 1}, "after 'start'"),
    ({"kind": "table", "time": [0, 1], "value": [1]}, "equal length"),
    ({"kind": "table", "time": [0, 0], "value": [1, 2]}, "increasing"),
    ({"kind": "constant", "value": float("nan")}, "finite"),
    ("sin(t)", "must be a number or a table"),
    ({"kind": "csv", "file": "none.csv", "column": "v"}, "cannot read"),
])
def test_bad_profiles(tmp_path, spec, fragment):
    with pytest.raises(ProfileError) as info:
        parse_profile(spec, "s.toml: inputs.valve_front", tmp_path)
    assert fragment in str(info.value) and "inputs.valve_front" in str(info.value)


def test_bad_csv_content(tmp_path):
    (tmp_path / "m.csv").write_text("t,v\n0,1\n1,abc\n")
    with pytest.raises(ProfileError, match=r"m.csv: line 3"):
        parse_profile({"kind": "csv", "file": "m.csv", "column": "v"}, "x", tmp_path)
    with pytest.raises(ProfileError, match="columns 't' and 'w'"):
        parse_profile({"kind": "csv", "file": "m.csv", "column": "w"}, "x", tmp_path)


@pytest.mark.parametrize("table, fragment", [
    ({"duration": 1.0, "colour": "red"}, "'colour'"),
    ({"model": "bicycle", "duration": 1.0}, "'model'"),
    ({"output_rate": 10}, "'duration'"),
    ({"duration": -1.0}, "> 0"),
    ({"duration": 1.0, "inputs": {"T_XX": 1.0}}, "inputs.T_XX"),
    ({"duration": 1.0, "initial": {"states": {"P1_stroke": 0.01}}}, "initial.states.P1_stroke"),
    ({"duration": 1.0, "initial": {"speed": "fast"}}, "initial.speed"),
    ({"duration": 1.0, "solver": {"rtol": 0}}, "solver.rtol"),
    ({"duration": 1.0, "solver": {"order": 3}}, "solver.order"),
])
def test_bad_scenarios(tmp_path, table, fragment):
    with pytest.raises(ScenarioError) as info:
        scenario_from_table(table, tmp_path / "s.toml")
    assert fragment in str(info.value) and "s.toml" in str(info.value)
    assert "\n" not in str(info.value)


def test_huge_output_grid_is_refused_before_anything_is_allocated(tmp_path):
    """Issue 9 (1): duration 1e9 s at 1e6 Hz used to end in numpy's 7 PiB MemoryError."""
    import tracemalloc
    tracemalloc.start()
    try:
        with pytest.raises(ScenarioError) as info:
            scenario_from_table({"model": "tractor", "duration": 1e9, "output_rate": 1e6},
                                tmp_path / "huge.toml")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    msg = str(info.value)
    assert "\n" not in msg and "huge.toml" in msg
    assert "'duration'" in msg and "'output_rate'" in msg and "allowed: at most" in msg
    assert "(2 GiB)" in msg and "EiB of results" in msg     # the limit, and what was asked for
    assert peak < 20e6                           # nothing of the grid's size was allocated


def test_output_grid_limit_is_what_fits_in_memory(tmp_path):
    from dualsteer.runtime.files.scenario import MAX_RESULT_BYTES, check_output_grid
    from dualsteer.runtime.model import Model
    toy = Model.load("toy")
    per_point = 8 * (1 + 4 * toy.n + len(toy.output_names)) + 2 * 112
    limit = MAX_RESULT_BYTES // per_point
    assert check_output_grid("s.toml", (limit - 1) / 10.0, 10.0, toy) == limit - 1
    with pytest.raises(ScenarioError, match="allowed: at most"):
        check_output_grid("s.toml", limit / 10.0, 10.0, toy)
    with pytest.raises(ScenarioError, match="no output interval"):
        check_output_grid("s.toml", 0.01, 10.0, toy)


@pytest.mark.parametrize("solver, fragment", [
    ({"min_step_ratio": 1.5}, "solver.min_step_ratio"),
    ({"max_wall_time": 0}, "solver.max_wall_time"),
    ({"max_steps": 2**40}, "solver.max_steps"),
    ({"rtol": 2.0}, "solver.rtol"),
])
def test_bad_solver_budget(tmp_path, solver, fragment):
    with pytest.raises(ScenarioError, match=fragment):
        scenario_from_table({"model": "toy", "duration": 1.0, "solver": solver}, tmp_path / "s.toml")


def test_solver_budget_keys(tmp_path):
    s = scenario_from_table({"model": "toy", "duration": 1.0,
                             "solver": {"min_step_ratio": 1e-3, "max_wall_time": 60}}, tmp_path / "s.toml")
    assert s.solver.min_step_ratio == 1e-3 and s.solver.max_wall_time == 60.0
    default = scenario_from_table({"model": "toy", "duration": 1.0})
    assert 0 < default.solver.min_step_ratio < 1e-2 and default.solver.max_wall_time >= 600


@pytest.mark.parametrize("name", ["../../etc", "/tmp/x", "", ".", "a\nb", 3])
def test_scenario_name_is_a_plain_folder_name(tmp_path, name):
    """The name is the default results folder: no paths."""
    with pytest.raises(ScenarioError, match="key 'name'"):
        scenario_from_table({"model": "toy", "duration": 1.0, "name": name}, tmp_path / "s.toml")


def test_keys_from_the_file_stay_on_one_line(tmp_path):
    with pytest.raises(ScenarioError) as info:
        scenario_from_table({"model": "toy", "duration": 1.0, "inputs": {"a\nb": 1.0}}, tmp_path / "s.toml")
    assert "\n" not in str(info.value) and "inputs.a\\nb" in str(info.value)
