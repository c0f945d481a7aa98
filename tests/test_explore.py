"""ds.explore without a browser: the controller (dualsteer.explore.Explorer) and
the widgets that drive it (ExploreApp): a value changed re-runs the scenario and
the figures' data change; a refused value is not run; a failed run keeps the
last good figures; pins are overlaid and labelled by what differs; Save writes
an extends variant and a run folder that reproduce the run."""
import asyncio
import subprocess
import sys
import time

import numpy as np
import pytest
from dualsteer.explore import Debounce, ExploreError, Explorer, figure_svgs
from dualsteer.runtime.files import data_path, load_parameters, load_run, read_toml

import dualsteer as ds

pytest.importorskip("ipywidgets")

VARY = {"bodies.V2.mass": (400.0, 2000.0), "cylinders.P1.bore": None, "points.articulation[0]": None}


def headland(duration: float = 3.0) -> dict:
    """The bundled headland turn's keys, shortened (its parameter file given apart)."""
    table = read_toml(data_path("headland_turn"))
    table.pop("params")
    table["duration"] = duration
    return table


@pytest.fixture
def app():
    app = ds.explore(headland(), params="vega85", vary=VARY, debounce=0, view=False, parallel=False)
    yield app
    app.close()


def test_the_controls_come_with_units_and_ranges_from_the_parameter_set_and_the_scenario(app):
    c = app.explorer.controls
    assert list(c) == ["bodies.V2.mass", "cylinders.P1.bore", "points.articulation[0]", "inputs.T_FL",
                       "inputs.T_FR", "inputs.valve_central.amplitude", "inputs.valve_front.amplitude", "duration"]
    mass = load_parameters("vega85").get("bodies.V2.mass")
    assert (c["bodies.V2.mass"].unit, c["bodies.V2.mass"].value, c["bodies.V2.mass"].low) == ("kg", mass, 400.0)
    bore = load_parameters("vega85").get("cylinders.P1.bore")
    assert c["cylinders.P1.bore"].unit == "m" and c["cylinders.P1.bore"].low == pytest.approx(0.5 * bore)
    assert c["inputs.T_FL"].unit == "N m" and c["inputs.T_FL"].value == 60.0
    assert c["inputs.valve_front.amplitude"].value == 1.0 and c["duration"].value == 3.0
    assert app.sliders["bodies.V2.mass"].description == "bodies.V2.mass [kg]"
    assert not app.sliders["bodies.V2.mass"].continuous_update          # runs on release


def test_moving_a_slider_reruns_and_the_figures_change(app):
    first = app.explorer.current
    images = {n: i.value for n, i in app.figures.items()}
    assert all(images.values()) and first.number == 1
    app.sliders["inputs.valve_front.amplitude"].value = 0.4
    now = app.explorer.current
    assert now.number == 2 and now.values["inputs.valve_front.amplitude"] == 0.4
    assert all(app.figures[n].value != images[n] for n in images)
    # the run itself changed: the front valve's profile as run, and the steering it gives
    assert now.result.scenario.inputs["valve_front"].value(2.0) == pytest.approx(0.4)
    assert first.result.scenario.inputs["valve_front"].value(2.0) == pytest.approx(1.0)
    assert np.max(np.abs(now.result.channel("delta_FL") - first.result.channel("delta_FL"))) > 1e-3
    app.sliders["bodies.V2.mass"].value = 1500.0
    assert app.explorer.current.result.params.get("bodies.V2.mass") == 1500.0
    assert app.explorer.current.values["inputs.valve_front.amplitude"] == 0.4      # earlier changes stay
    assert "run 3" in app.status.value


def test_an_item_of_an_array_key_and_the_duration_are_set(app):
    x = load_parameters("vega85").get("points.articulation")
    app.sliders["points.articulation[0]"].value = float(x[0]) - 0.05
    got = app.explorer.current.result.params.get("points.articulation")
    assert got[0] == pytest.approx(x[0] - 0.05) and list(got[1:]) == list(x[1:])
    app.sliders["duration"].value = 2.0
    assert app.explorer.current.result.t[-1] == pytest.approx(2.0)


def test_a_value_the_validator_refuses_is_shown_refused_and_not_run(app):
    images = app.figures["pressures"].value
    rod = load_parameters("vega85").get("cylinders.P1.rod_diameter")
    app.sliders["cylinders.P1.bore"].value = rod          # the bore must be larger than the rod
    assert app.explorer.runs == 1 and app.figures["pressures"].value == images
    assert "refused, not run" in app.status.value and "cylinders.P1.bore" in app.status.value
    assert app.sliders["cylinders.P1.bore"].style.handle_color is not None
    assert "cylinders.P1.bore" in app.explorer.refused
    app.sliders["inputs.T_FL"].value = 70.0                # other changes still run, with the last good bore
    assert app.explorer.runs == 2
    assert app.explorer.current.result.params.get("cylinders.P1.bore") != rod
    assert app.explorer.set("bodies.V2.mass", "heavy").startswith("bodies.V2.mass [kg]: must be a number")


def test_a_failed_run_says_why_in_one_line_and_keeps_the_last_good_figures():
    app = ds.explore(headland(), params="vega85", vary={"bodies.V2.mass": (1.0, 2000.0)}, debounce=0, view=False,
                     parallel=False)
    app.sliders["bodies.V2.mass"].value = 400.0            # still settles
    assert app.explorer.runs == 2
    images = {n: i.value for n, i in app.figures.items()}
    good = app.explorer.current
    app.sliders["bodies.V2.mass"].value = 5.0              # a 5 kg rear frame: the static settling fails
    assert app.explorer.current is good and app.explorer.runs == 2
    assert {n: i.value for n, i in app.figures.items()} == images
    assert "run failed, the figures show the last good run: initial conditions: " in app.status.value
    assert "\n" not in app.explorer.message and app.explorer.message.startswith("initial conditions: ")
    outcome = app.explorer.run()
    assert not outcome.ok and outcome.run is None and outcome.message == app.explorer.message


def test_pinned_runs_are_overlaid_and_labelled_by_what_differs(app):
    app.pin_button.click()
    app.sliders["inputs.valve_front.amplitude"].value = 0.5
    ex = app.explorer
    assert [r.number for r in ex.shown()] == [2, 1]
    assert ex.differences() == ["inputs.valve_front.amplitude"]
    assert ex.label(ex.current) == "now: inputs.valve_front.amplitude = 0.5"
    assert ex.label(ex.pins[0]) == "pin 1: inputs.valve_front.amplitude = 1"
    svg = bytes(app.figures["angles"].value).decode()
    assert "now: inputs.valve_front.amplitude = 0.5" in svg and "pin 1: inputs.valve_front.amplitude = 1" in svg
    app.clear_button.click()
    assert ex.pins == [] and "pin 1" not in bytes(app.figures["angles"].value).decode()


def test_save_writes_an_extends_variant_and_a_run_folder_that_reproduce_the_run(app, tmp_path):
    app.sliders["bodies.V2.mass"].value = 1500.0
    app.sliders["inputs.valve_central.amplitude"].value = 0.5
    app.folder.value = str(tmp_path / "saved")
    app.save_button.click()
    assert "saved the run" in app.status.value
    folder = tmp_path / "saved"
    variant = load_parameters(folder / "variant.toml")
    assert variant.get("bodies.V2.mass") == 1500.0
    assert variant.raw() == app.explorer.current.result.params.raw()
    text = (folder / "variant.toml").read_text()
    assert "extends = " in text and "bodies.V2.mass = 1500.0" in text and "cylinders" not in text
    run = load_run(folder)
    assert np.allclose(run.channel("gamma"), app.explorer.current.result.channel("gamma"))
    again = ds.simulate(folder / "scenario.toml")
    assert np.allclose(again.channel("gamma"), app.explorer.current.result.channel("gamma"), atol=1e-6)
    app.save_button.click()                    # an earlier run folder of the same kind is replaced as a whole
    assert "saved the run" in app.status.value
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "notes.txt").write_text("mine")
    app.folder.value = str(tmp_path / "other")
    app.save_button.click()
    assert "not saved: " in app.status.value and (tmp_path / "other" / "notes.txt").read_text() == "mine"
    assert sorted(p.name for p in (tmp_path / "other").iterdir()) == ["notes.txt"]


def test_the_3d_view_is_the_animation_player_of_the_current_run():
    app = ds.explore(headland(2.0), params="vega85", debounce=0, view=True, parallel=False)
    (output,) = app.view.outputs
    page = output["data"]["text/html"]
    assert page.startswith("<iframe") and "const SCENE" in page and "three" in page.lower()
    app.sliders["inputs.T_FL"].value = 90.0
    assert app.view.outputs[0]["data"]["text/html"] != page
    app.show_view.value = False
    assert app.view.outputs == ()


def test_bad_arguments_get_one_line_errors():
    t = headland()
    cases = [({"vary": {"bodies.V9.mass": None}}, "vary: 'bodies.V9.mass': not a parameter of model tractor"),
             ({"vary": {"points.articulation": None}}, "an array of 3; name one item, e.g. points.articulation[0]"),
             ({"vary": {"points.articulation[3]": None}}, "no such item (allowed index: 0..2)"),
             ({"vary": {"bodies.V2.mass": (2.0, 1.0)}}, "high must be above low"),
             ({"vary": {"bodies.V2.mass": "wide"}}, "None or (low, high) or (low, high, step)"),
             ({"vary": "bodies.V2.mass"}, "explore: vary: a table of parameter key"),
             ({"backend": "julia"}, "explore: backend: allowed numba, casadi"),
             ({"scenario": 42}, "explore: scenario: a scenario file"),
             ({"scenario": "headland_closed_loop"}, "a scenario by path")]
    for kwargs, words in cases:
        scenario = kwargs.pop("scenario", t)
        with pytest.raises(ds.InputError) as err:
            Explorer.of(scenario, "vega85", **kwargs)
        assert words in str(err.value) and "\n" not in str(err.value), (kwargs, str(err.value))
    ex = Explorer.of(t, "vega85")
    with pytest.raises(ExploreError, match="no control 'bodies.V2.mass'"):
        ex.set("bodies.V2.mass", 1.0)
    with pytest.raises(ExploreError, match="nothing to pin"):
        ex.pin()
    with pytest.raises(ExploreError, match="nothing to save"):
        ex.save("results/never")


def test_the_figure_worker_draws_the_same_figures_and_the_app_draws_them_when_it_dies():
    app = ds.explore(headland(2.0), params="vega85", debounce=0, view=False)
    try:
        deadline = time.monotonic() + 60
        while not app.renderer.parallel and time.monotonic() < deadline:
            time.sleep(0.1)
        assert app.renderer.parallel and app.renderer.own() == ["trajectory", "angles"]
        app.sliders["inputs.T_FL"].value = 80.0
        results = app.explorer.labelled()
        assert {n: bytes(i.value) for n, i in app.figures.items()} == figure_svgs(results)
        app.renderer._process.kill()                   # the worker dies: this process draws its share
        app.renderer._process.join()
        assert app.renderer.render(results) == figure_svgs(results)
        app.sliders["inputs.T_FL"].value = 70.0
        assert app.explorer.runs == 3 and set(app.figures) == set(figure_svgs(app.explorer.labelled()))
        assert not app.renderer.parallel and app.renderer.own() == ["trajectory", "angles", "pressures"]
    finally:
        app.close()


def test_quick_changes_make_one_run():
    calls = []
    debounce = Debounce(0.05, lambda: calls.append(1))

    async def changes():
        for _ in range(3):
            debounce()
            await asyncio.sleep(0.01)
        await asyncio.sleep(0.15)
    asyncio.run(changes())
    assert calls == [1]
    Debounce(0.05, lambda: calls.append(2))()          # no event loop: at once
    assert calls == [1, 2]


def test_ds_explore_is_the_function_whichever_was_imported_first():
    """An import of the package dualsteer.explore binds it to the name ``explore`` of
    dualsteer: the package is callable as the function, in either order of imports."""
    for code in ("import dualsteer.explore\nimport dualsteer as ds\n",
                 "import dualsteer as ds\nds.explore\nimport dualsteer.explore.app\n",
                 "import dualsteer as ds\n"):
        code += ("try:\n    ds.explore(42)\nexcept ds.InputError as exc:\n"
                 "    assert str(exc).startswith('explore: scenario: '), exc\n"
                 "else:\n    raise SystemExit('ds.explore(42) took a number for a scenario')\nprint('ok')\n")
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
        assert out.returncode == 0 and out.stdout.strip() == "ok", (code, out.stderr[-1500:])


@pytest.mark.slow
def test_the_backend_menu_runs_casadi_and_labels_the_difference(app):
    app.pin()
    app.backend.value = "casadi"
    ex = app.explorer
    assert ex.current.backend == "casadi" and ex.current.result.backend == "casadi"
    assert ex.differences() == ["backend"] and ex.label(ex.current) == "now: casadi"
    assert np.allclose(ex.current.result.channel("gamma"), ex.pins[0].result.channel("gamma"), atol=2e-3)


def test_the_docs_section_runs_as_written():
    """docs/visualisation.md, "Exploring in Jupyter": its Python block runs (the app is made and runs once)."""
    import re
    from pathlib import Path
    root = Path(__file__).resolve().parent.parent
    text = (root / "docs" / "visualisation.md").read_text()
    section = text.split("## Exploring in Jupyter", 1)[1].split("\n## ", 1)[0]
    (block,) = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    code = block + "assert app.explorer.current is not None and app.explorer.runs == 1\nprint('ok')\n"
    out = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0 and out.stdout.strip().endswith("ok"), out.stderr[-2000:]
