"""Forward sensitivities through IDAS against central finite differences of the
plain simulation, with many directions at once (casadi issue 4383: wrong joint
Jacobians with three or more directions in cvodes), ties, array elements, and
the sensitivities in IDAS's error control (casadi issue 2509: fsens_err_con
made IDAS fail)."""
import json

import numpy as np
import pytest
from dualsteer.calibration.parameters import ParameterKeyError, directions, with_values
from dualsteer.calibration.sensitivities import sensitivity
from helpers import coloured_share

import dualsteer as ds

# eight parameters that move the toy's channels well above the solver's noise
STRONG = ["bodies.V2.mass", "bodies.V2.cm[0]", "circuit.boom.relief_pressure", "circuit.boom.pump_flow",
          "fluid.bulk_modulus", "cylinders.P1.bore", "circuit.boom.valve_area", "circuit.boom.pipe_resistance"]
SMOOTH = ("theta", "p_boom_A", "p_P1_B")


def _swing(rtol=1e-10, atol=1e-9):
    """The toy arm swinging without touching its end stops (smooth channels)."""
    return ds.load_scenario({
        "name": "toy_swing", "model": "toy", "params": str(ds.data_path("toy")), "duration": 2.0,
        "output_rate": 50.0, "inputs": {"valve_boom": {"kind": "sine", "amplitude": 0.4, "frequency": 1.0,
                                                       "offset": 0.1}},
        "solver": {"rtol": rtol, "atol": atol, "max_step": 0.01}})


@pytest.fixture(scope="module")
def joint():
    sc = _swing()
    return sc, sensitivity(sc, STRONG + ["cylinders.P1.friction"])


def test_nine_directions_at_once_agree_with_central_differences(joint):
    sc, sens = joint
    params = ds.load_parameters(sc.params)
    assert sens.stats["directions"] == 9 and "compiled C" in sens.stats["solver"]
    # the differences at 10 x tighter tolerances: their solver noise (~ rtol / h) stays well
    # below the 1e-4 asked of the sensitivities also in the weakest direction (pipe resistance,
    # whose noise at the sensitivities' own rtol came to 0.5 to 1.6e-4, depending on round-off)
    fine = _swing(rtol=1e-11, atol=1e-10)

    def central(d, h):
        up = ds.simulate(fine, params=with_values(params, [d], [d.value + h]), backend="casadi")
        down = ds.simulate(fine, params=with_values(params, [d], [d.value - h]), backend="casadi")
        return {ch: (up.channel(ch) - down.channel(ch)) / (2 * h) for ch in SMOOTH}

    for d in sens.directions[:8]:
        # Richardson on central differences at 0.25 % and 0.125 %: the h^2 term cancels, and the
        # steps stay large against the solver's noise (rtol / h; weak directions need it)
        h = 2.5e-3 * abs(d.value)
        wide, narrow = central(d, h), central(d, h / 2)
        for ch in SMOOTH:
            fd = (4 * narrow[ch] - wide[ch]) / 3
            err = np.max(np.abs(fd - sens.channel(ch, d.name))) / np.max(np.abs(fd))
            assert err < 1e-4, (d.name, ch, err)


def test_linearised_once_per_step_as_accurate_as_at_every_iterate():
    """The default linearises the sensitivity equations once per IDAS step (at
    its prediction); per point is the exact forward derivative at every Newton
    iterate.  They differ by the order of the local error, and both are as far
    from a tighter answer as the tolerance allows (measured: 1.3e-9 apart at
    rtol 1e-10, 2.0e-5 at rtol 1e-5)."""
    keys = STRONG[:4]
    ref = sensitivity(_swing(rtol=1e-11, atol=1e-10), keys, per_step=False)

    def err(a, b):
        return max(np.max(np.abs(a.channel(ch) - b.channel(ch))) / np.max(np.abs(b.channel(ch)))
                   for ch in SMOOTH)

    for rtol in (1e-10, 1e-5):
        step = sensitivity(_swing(rtol=rtol, atol=10 * rtol), keys)
        point = sensitivity(_swing(rtol=rtol, atol=10 * rtol), keys, per_step=False)
        assert (step.stats["linearised"], point.stats["linearised"]) == ("per step", "per point")
        assert err(step, point) < 30 * rtol
        assert err(point, ref) < 30 * rtol
        assert err(step, ref) < 3 * err(point, ref) + 10 * rtol


def test_joint_directions_equal_one_at_a_time(joint):
    sc, sens = joint
    for key in ("bodies.V2.mass", "circuit.boom.pump_flow", "cylinders.P1.friction"):
        alone = sensitivity(sc, [key])
        for ch in SMOOTH:
            a, b = alone.channel(ch, key), sens.channel(ch, key)
            assert np.max(np.abs(a - b)) <= 1e-5 * np.max(np.abs(a)), (key, ch)


def test_a_tie_is_the_sum_of_its_keys():
    sc = _swing(1e-8, 1e-5)
    tied = sensitivity(sc, [["bodies.P1A.mass", "bodies.P1B.mass"]])
    apart = sensitivity(sc, ["bodies.P1A.mass", "bodies.P1B.mass"])
    for ch in SMOOTH:
        total = apart.channel(ch, "bodies.P1A.mass") + apart.channel(ch, "bodies.P1B.mass")
        assert np.max(np.abs(tied.channel(ch)[:, 0] - total)) <= 1e-5 * np.max(np.abs(total)), ch
    assert tied.directions[0].label == "bodies.P1A.mass (= bodies.P1B.mass)"


def test_bad_keys_are_one_line_errors():
    params = ds.load_parameters("toy")
    cases = {"bodies.V2.mas": "not a parameter", "bodies.V2.cm": "name one element",
             "bodies.V2.mass[0]": "is a scalar", "bodies.V2.cm[3]": "name one element"}
    for key, text in cases.items():
        with pytest.raises(ParameterKeyError) as err:
            directions(params, [key])
        assert text in str(err.value) and "\n" not in str(err.value)
    with pytest.raises(ParameterKeyError, match="tied keys must have equal values"):
        directions(params, [["bodies.V2.mass", "bodies.P1A.mass"]])


def test_outputs_and_states_and_the_written_table(joint, tmp_path):
    sc, sens = joint
    # theta is both a state and an output: the two derivatives are the same numbers
    np.testing.assert_allclose(sens.d_states[:, sens.result.model.state_index["theta"], :],
                               sens.channel("theta"), rtol=1e-9, atol=1e-15)
    # channels= selects the columns of sensitivity.csv and the panels of the plot alike
    chosen = ["theta", "p_boom_A"]
    out = sens.write(tmp_path / "s", channels=chosen)
    table = np.genfromtxt(out / "sensitivity.csv", delimiter=",", names=True, deletechars="")
    assert list(table.dtype.names) == ["t"] + [f"d({c})/d({k})" for k in sens.keys for c in chosen]
    np.testing.assert_allclose(table["t"], sens.t, rtol=1e-9)
    for k in sens.keys:
        for c in chosen:
            np.testing.assert_allclose(table[f"d({c})/d({k})"], sens.channel(c, k), rtol=1e-9, atol=1e-300)
    units = json.loads((out / "units.json").read_text())
    assert units["d(p_boom_A)/d(bodies.V2.mass)"] == "Pa/kg" and len(units) == len(table.dtype.names)
    fig = sens.plot(chosen)
    assert [ax.get_ylabel().split("\n")[0] for ax in fig.axes] == chosen
    for ax, c in zip(fig.axes, chosen):
        assert [ln.get_label() for ln in ax.get_lines()] == [d.label for d in sens.directions]
        for ln, k in zip(ax.get_lines(), sens.keys):
            np.testing.assert_allclose(ln.get_ydata(), sens.relative(c, k))
    assert coloured_share(out / "sensitivity.png") > 0.005      # the PNG shows the lines
    everything = sens.write(tmp_path / "all", plots=False)
    header = (everything / "sensitivity.csv").read_text().splitlines()[0].split(",")
    model = sens.result.model
    assert len(header) == 1 + 9 * len(set(model.output_names) | set(model.state_names))
    with pytest.raises(KeyError, match="no channel 'thetta'"):
        sens.write(tmp_path / "bad", channels=["thetta"])
    assert not (tmp_path / "bad").exists()


@pytest.mark.slow
def test_tractor_sensitivities_in_error_control_run_where_the_plain_run_does():
    sc = ds.load_scenario("headland_turn")
    sc.duration = 3.0
    plain = ds.simulate(sc, backend="casadi")
    sens = sensitivity(sc, ["bodies.V2.mass", "bodies.V1.cm[0]", ["cylinders.P1.friction", "cylinders.P2.friction"],
                            "tyre.relaxation_length_y"])
    assert plain.complete and sens.result.complete
    assert sens.stats["steps"] >= plain.stats["steps"] * 0.8
    # two integrations to rtol 1e-5 (their steps differ): agree to a few rtol x |gamma|
    np.testing.assert_allclose(sens.result.channel("gamma"), plain.channel("gamma"), atol=1e-4)
    assert np.all(np.isfinite(sens.d_outputs))


# -- issue 20 ---------------------------------------------------------------------------------

def test_a_key_given_as_a_string_is_one_key():
    """The issue: wrt="bodies.V2.mass" was split into its characters."""
    params = ds.load_parameters("toy")
    dirs = directions(params, "bodies.V2.mass")
    assert [d.name for d in dirs] == ["bodies.V2.mass"] and dirs[0].unit == "kg"
    for bad in (3, [3], [["bodies.V2.mass", 3]], [], None):
        with pytest.raises(ParameterKeyError) as err:
            directions(params, bad)
        assert "\n" not in str(err.value)


def test_a_tie_of_keys_of_different_units_is_refused():
    """The sweep refuses the same tie; the sensitivity command did not."""
    with pytest.raises(ParameterKeyError, match=r"tied keys must have one unit, got bodies.V2.mass \[kg\], "
                                                r"cylinders.P1.bore \[m\]"):
        directions(ds.load_parameters("toy"), [["bodies.V2.mass", "cylinders.P1.bore"]])


def test_an_unknown_channel_to_plot_is_refused_before_the_run(capsys, monkeypatch, tmp_path):
    import dualsteer.calibration.sensitivities as S

    from dualsteer.cli import main
    monkeypatch.setattr(S, "simulate_sensitivities", lambda *a, **k: pytest.fail("ran before checking --channels"))
    assert main(["sensitivity", "toy_lift", "--wrt", "bodies.V2.mass", "--channels", "nosuch",
                 "--out", str(tmp_path / "s")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--channels: 'nosuch' is not a channel of model toy" in err[0]


def test_a_grid_without_a_time_after_its_start_is_refused_not_a_crash():
    """casadi.integrator(..., tout=[]) ends the process (exit 139): one-point grids are caught first."""
    from dualsteer.runtime.solvers import idas_call, semi_explicit
    form = semi_explicit.semi_explicit_dae(ds.Model.load("toy"))
    with pytest.raises(ValueError, match="at least one time after its start"):
        idas_call.integrate(form, np.zeros(1), np.zeros(1), np.zeros(1), np.array([0.0]), np.zeros((1, 1)),
                            idas_call.IdasOptions(1e-6, 1.0, 0.01, 1000))


def test_bad_arguments_of_the_python_functions_are_input_errors():
    for call in (lambda: sensitivity(5, "bodies.V2.mass"), lambda: sensitivity("toy_lift", "bodies.V2.mass", params=0),
                 lambda: sensitivity("toy_lift", 7), lambda: sensitivity("toy_lift", "bodies.V2.mass", per_step=1),
                 lambda: ds.identifiability("toy_lift", "bodies.V2.mass", max_relative=-1),
                 lambda: ds.identifiability(5, "bodies.V2.mass"), lambda: ds.identifiability([], "bodies.V2.mass"),
                 lambda: ds.identifiability("toy_lift", "bodies.V2.mass", sensors=5)):
        with pytest.raises(ds.InputError) as err:
            call()
        assert "\n" not in str(err.value)
