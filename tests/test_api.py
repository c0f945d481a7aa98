"""The public API of `import dualsteer`: small, documented, and the three-line path."""
import numpy as np
import pytest

import dualsteer as ds


def test_public_names_are_the_documented_ones():
    assert set(ds.__all__) == {"simulate", "load_scenario", "load_parameters", "load_run", "Model",
                               "plots", "data_path", "InputError", "sweep", "__version__",
                               "sensitivity", "identifiability", "measure", "load_sensors", "load_measurement",
                               "calibrate", "load_calibration", "Fit", "tipover",
                               "stability", "steady_state", "linearise", "modes", "export_fmu",
                               "load_tir", "load_rig", "fit_tyre", "write_tir", "headland", "estimate",
                               "explore"}
    assert set(dir(ds)) == set(ds.__all__)
    for name in ds.__all__:
        assert getattr(ds, name) is not None, name
        assert name in ds.__doc__ or name == "__version__", f"{name} is not described in the docstring"
    with pytest.raises(AttributeError):
        ds.no_such_thing      # noqa: B018 (the attribute access is the test)


def test_bundled_files_by_name():
    assert ds.data_path("vega85.toml").name == "vega85.toml"
    assert ds.data_path("vega85") == ds.data_path("params/vega85.toml")
    assert ds.data_path("figure8").parent.name == "scenarios"
    with pytest.raises(ds.InputError, match="no such bundled file.*figure8") as err:
        ds.data_path("figure9")
    assert "\n" not in str(err.value)


def test_parameters_find_their_model_family():
    assert ds.load_parameters("vega85").model.name == "tractor"
    assert ds.load_parameters("toy").model.name == "toy"
    assert ds.load_parameters("vega85", model="tractor_seed_tyre").model.name == "tractor_seed_tyre"
    assert ds.load_parameters(ds.data_path("toy"), ds.Model.load("toy")).get("bodies.V2.mass") == 100.0


def test_every_bad_input_is_an_input_error(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("duration = -1\n")
    with pytest.raises(ds.InputError, match="bad.toml.*duration"):
        ds.load_scenario(bad)
    with pytest.raises(ds.InputError, match="file not found"):
        ds.simulate(tmp_path / "missing.toml")
    with pytest.raises(ds.InputError, match="unknown model"):
        ds.Model.load("bicycle")


@pytest.fixture(scope="module")
def toy_run():
    return ds.simulate("toy_lift")


def test_a_run_plots_itself(toy_run):
    figures = toy_run.plot()
    assert {"cylinders", "pressures", "energy"} <= set(figures)
    one = toy_run.plot(["theta", "p_P1_A"])
    assert len(one) == 1 and len(next(iter(one.values())).axes) == 2
    assert "cylinders" in repr(figures)


def test_a_run_as_a_dataframe(toy_run):
    frame = toy_run.to_dataframe()
    assert frame.index.name == "t" and len(frame) == len(toy_run.t)
    np.testing.assert_array_equal(frame["theta"].to_numpy(), toy_run.channel("theta"))
    assert frame.attrs["units"]["p_P1_A"] == "Pa"


def test_a_run_folder_offers_the_same(toy_run, tmp_path):
    run = ds.load_run(toy_run.write(tmp_path / "toy", plots=False))
    assert set(run.plot()) == set(toy_run.plot())
    np.testing.assert_allclose(run.to_dataframe()["theta"], toy_run.to_dataframe()["theta"], rtol=1e-9)
    anim = run.animate(fps=5)
    assert anim.n_frames == 21
    assert toy_run.animate(fps=5).n_frames == 21


# -- issue 20: bad arguments of the public functions, numbers in messages, bundled extends ----

def test_bad_argument_types_of_the_public_functions_are_one_line_input_errors(tmp_path):
    """The issue: TypeError, KeyError and AttributeError instead of InputError."""
    calls = [lambda: ds.load_scenario(5), lambda: ds.load_parameters(5), lambda: ds.load_parameters(""),
             lambda: ds.load_parameters("toy", model=3.0), lambda: ds.simulate(None),
             lambda: ds.sensitivity("toy_lift", {"bodies.V2.mass": 1}), lambda: ds.calibrate(3),
             lambda: ds.load_calibration([1]), lambda: ds.measure(None, ds.load_sensors(None, "toy")),
             lambda: ds.load_sensors(None, ds), lambda: ds.load_measurement(tmp_path / "m.txt", "toy"),
             lambda: ds.sweep(3), lambda: ds.sweep("studies/examples/toy_bore_flow.toml", workers=0),
             lambda: ds.sweep("studies/examples/toy_bore_flow.toml", workers=10**6),
             lambda: ds.sweep("studies/examples/toy_bore_flow.toml", out=5),
             lambda: ds.sweep("studies/examples/toy_bore_flow.toml", resume="yes"),
             lambda: ds.sweep("studies/examples/toy_bore_flow.toml", scheduler=8786),
             lambda: ds.stability(3.5), lambda: ds.tipover(gammas=None), lambda: ds.headland(3),
             lambda: ds.headland({"spacing": 2.5, "speed": 1.0}, workers="2"), lambda: ds.headland({"speed": 1}),
             lambda: ds.estimate(3), lambda: ds.estimate(tmp_path / "e.toml", measured=5)]
    for k, call in enumerate(calls):
        with pytest.raises(ds.InputError) as err:
            call()
        assert "\n" not in str(err.value), (k, str(err.value))


def test_messages_show_numpy_numbers_as_plain_numbers():
    from dualsteer.runtime.errors import shown
    assert shown(np.float64(1.5)) == "1.5" and shown([np.float64(2.0), 3]) == "[2.0, 3]"
    assert shown(np.int64(7)) == "7" and shown(np.array([1.0, 2.0])) == "[1.0, 2.0]"
    with pytest.raises(ds.InputError) as err:
        ds.load_parameters("toy").replace({"bodies.V2.mass": np.float64(-1.0)})
    assert "np.float64" not in str(err.value) and "got -1.0" in str(err.value)


def test_a_parameter_file_extends_a_bundled_set_by_name(tmp_path):
    """`extends = "toy"` works like `params = "toy"` in a scenario."""
    variant = tmp_path / "heavy.toml"
    variant.write_text('extends = "toy"\n[bodies.V2]\nmass = 150.0\n')
    p = ds.load_parameters(variant)
    assert p.get("bodies.V2.mass") == 150.0 and p.model.name == "toy"
    assert [f.name for f in p.files()] == ["toy.toml", "heavy.toml"]
    scenario = tmp_path / "s.toml"
    scenario.write_text('model = "toy"\nparams = "toy"\nduration = 1.0\n')
    assert ds.load_scenario(scenario).params == ds.data_path("toy")
