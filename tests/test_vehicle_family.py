"""A vehicle family added without touching runtime/, studies/ or calibration/:
the chain of two articulated units (derive/chain.py: frames U1, U2 on a pin,
wheels 1L, 1R, 2L, 2R, cylinders C2R, C2L on the simple circuit) as a model
spec of this test, derived into a temporary folder, found through
$DUALSTEER_MODELS, simulated, plotted, drawn, its tip-over margin, metrics and
sensitivities computed, all from what derive recorded of the vehicle.

Deriving the chain takes about 10 s on a quiet machine (its mechanics then come
from the mechanics cache, .derive-cache/); compiling it for numba and CasADi
about a minute more."""
import math
import os

import numpy as np
import pytest
from dualsteer.derive.chain import build_chain
from dualsteer.derive.generate import derive_model
from dualsteer.derive.models import ModelSpec

pytestmark = pytest.mark.slow

# chain key <- the tractor's key (params/vega85.toml): the front frame, the rear frame,
# the central articulation with its cylinders and circuit block, the four wheels
RENAMED = {"bodies.U1": "bodies.V1", "bodies.U2": "bodies.V2", "points.hitch2": "points.articulation",
           "points.C2R_barrel": "points.P1_barrel", "points.C2R_rod": "points.P1_rod",
           "points.C2L_barrel": "points.P2_barrel", "points.C2L_rod": "points.P2_rod",
           "bodies.C2RA": "bodies.P1A", "bodies.C2RB": "bodies.P1B", "bodies.C2LA": "bodies.P2A",
           "bodies.C2LB": "bodies.P2B", "cylinders.C2R": "cylinders.P1", "cylinders.C2L": "cylinders.P2",
           "bodies.W1L": "bodies.VFL", "bodies.W1R": "bodies.VFR", "bodies.W2L": "bodies.VBL",
           "bodies.W2R": "bodies.VBR", "circuit.art2": "circuit.central"}
SPEC = ModelSpec("chain2", build_chain, {"units": 2}, "chain",
                 "two articulated units on four wheels (tests/test_vehicle_family.py)",
                 parameters="../chain.toml", sensors="../chain_sensors.toml")
SCENARIO = """
name = "chain_turn"
model = "chain2"
duration = 3.0
output_rate = 20.0
[initial]
speed = 1.0
settle = true
[inputs]
T_1L = 60.0
T_1R = 60.0
valve_art2 = { kind = "table", time = [0.0, 0.5, 0.6, 3.0], value = [0.0, 0.0, 1.0, 1.0] }
[solver]
rtol = 1e-5
atol = 1.0
max_step = 0.02
"""


def _toml_value(v) -> str:
    return "[" + ", ".join(repr(float(x)) for x in v) + "]" if isinstance(v, list) else repr(float(v))


def _chain_parameters(keys: list[str]) -> str:
    """The chain's parameter file, every value the tractor's (params/vega85.toml)."""
    from dualsteer.runtime.files import load_parameters
    tractor = load_parameters("vega85").raw()
    lines = ['description = "chain of two units with the Vega 85 frames, wheels and articulation"']
    for key in keys:
        head = next((h for h in RENAMED if key == h or key.startswith(h + ".")), None)
        source = RENAMED[head] + key[len(head):] if head else key
        lines.append(f"{key} = {_toml_value(tractor[source])}")
    return "\n".join(lines) + "\n"


@pytest.fixture(scope="module")
def chain(tmp_path_factory):
    """(model, scenario file, folder of models) with $DUALSTEER_MODELS pointing at the folder."""
    import tomllib

    from dualsteer.runtime.model import Model
    folder = tmp_path_factory.mktemp("models")
    derive_model(SPEC, folder)
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("DUALSTEER_MODELS", str(folder))
        model = Model.load("chain2")
        (folder / "chain.toml").write_text(_chain_parameters(list(model.parameter_keys)))
        (folder / "chain_sensors.toml").write_text(
            'seed = 3\n[sensors.gnss]\nchannels = ["U1.x", "U1.y"]\nnoise = 0.01\nrate = 10.0\n')
        scenario = folder / "chain_turn.toml"
        scenario.write_text(f'params = "{folder / "chain.toml"}"\n' + SCENARIO)
        assert tomllib.loads(scenario.read_text())["model"] == "chain2"
        yield model, scenario, folder


@pytest.fixture(scope="module")
def run(chain):
    from dualsteer.runtime.simulation import simulate
    return simulate(chain[1])


def test_the_new_family_is_a_model_like_the_bundled_ones(chain):
    from dualsteer.runtime.model import Model
    from dualsteer.runtime.simulation import default_parameters
    model, _, folder = chain
    assert "chain2" in Model.available() and model.family == "chain"
    v = model.vehicle
    assert [w.name for w in v.wheels] == ["1L", "1R", "2L", "2R"]
    assert {a: [w.name for w in ws] for a, ws in v.axles.items()} == {"U1": ["1L", "1R"], "U2": ["2L", "2R"]}
    assert [w.side for w in v.wheels] == [1, -1, 1, -1]
    assert v.base.body == "U1" and v.articulation.angle == "gamma2" and v.articulation.valve == "valve_art2"
    assert v.steering is None and list(v.drawing.frames) == ["U1", "U2"]
    assert default_parameters(model) == folder / "chain.toml"


def test_it_runs_and_its_articulation_turns(run):
    assert run.complete, run.failure
    gamma = run.channel("gamma2")
    assert abs(gamma[0]) < 1e-3 and gamma[-1] > 0.05          # valve open from 0.6 s: the units fold
    assert run.channel("U1.x")[-1] > 1.5                       # driven at about 1 m/s
    # the tip-over margin from the vehicle's wheels: static loads that carry the weight
    ref = run.tip_over["reference_loads_N"]
    mass = sum(run.param(k) for k in run.parameters if k.startswith("bodies.") and k.endswith(".mass"))
    assert list(ref) == ["1L", "1R", "2L", "2R"]
    assert sum(ref.values()) == pytest.approx(mass * run.param("gravity"), rel=1e-3)
    assert run.tip_over["tipped"] is None


def test_its_figures_show_its_own_wheels_frames_and_articulation(run):
    from dualsteer.runtime.viewing import plots
    figures = run.plot()
    assert {"trajectory", "body_positions", "angles", "tyre_forces", "cylinders", "pressures"} <= set(figures)
    labels = [line.get_label() for line in figures["tyre_forces"].axes[0].lines]
    assert labels == ["1L", "1R", "2L", "2R"]
    assert [line.get_label() for line in plots.angles(run).axes[0].lines] == ["gamma2"]
    traces = [line.get_label() for line in figures["trajectory"].axes[0].lines if not line.get_label().startswith("_")]
    assert traces[:2] == ["U1 mass centre", "U2 mass centre"] and "wheel 2R contact" in traces


def test_its_scene_draws_its_frames_wheels_and_cylinders(run):
    from dualsteer.runtime.viewing.scene import scene
    data = scene(run, fps=5)
    drawn = {(s["body"], s["kind"]) for s in data["shapes"]}
    assert {("U1", "box"), ("U2", "box"), ("W1L", "wheel"), ("W2R", "wheel"), ("C2RA", "tube")} <= drawn
    wheel = next(s for s in data["shapes"] if s["kind"] == "wheel")
    assert wheel["radius"] == run.param("tyre.radius")
    assert data["follow"] == "U1" and set(data["tracks"]) == {"1L", "1R", "2L", "2R"}
    assert "gamma2 [deg]" in data["hud"]


def test_a_run_folder_of_it_reads_back_with_its_figures(run, tmp_path):
    import dualsteer as ds
    folder = ds.load_run(run.write(tmp_path / "chain", plots=False))
    assert set(folder.plot()) == set(run.plot())


def test_sweep_metrics_read_its_articulation_and_front_axle(run):
    from dualsteer.studies.sweep.metrics import METRICS, front_axle_path, unavailable
    model = run.model
    assert unavailable("turning_radius", model) is None and unavailable("time_to_90_articulation", model) is None
    x, y = front_axle_path(run)
    np.testing.assert_allclose(x, 0.5 * (run.channel("W1L.x") + run.channel("W1R.x")))
    assert math.isfinite(METRICS["time_to_90_articulation"].compute(run, {}))


def test_its_sensitivities_and_default_sensors(chain, run):
    from dualsteer.calibration.sensitivities import sensitivity
    from dualsteer.calibration.sensors import load_sensors
    model, scenario, _ = chain
    sens = sensitivity(str(scenario), ["bodies.U2.mass"])
    assert sens.default_channels() == ["gamma2", "U1.yaw", "U1.x", "U1.y", "p_C2R_A"]
    # against central differences of two runs (numba) with the rear unit 2 % heavier and lighter
    from dualsteer.runtime.files import load_scenario
    from dualsteer.runtime.simulation import simulate
    sc = load_scenario(scenario)
    m = run.param("bodies.U2.mass")
    h = 0.02 * m
    up, down = (simulate(sc, params=run.params.replace({"bodies.U2.mass": m + d})) for d in (h, -h))
    k = int(np.searchsorted(run.t, 1.5))                 # while the articulation folds
    for channel in ("gamma2", "U1.x"):                    # (about 5e-6 rad/kg, -7.5e-5 m/kg)
        fd = (up.channel(channel)[k] - down.channel(channel)[k]) / (2 * h)
        assert sens.channel(channel, "bodies.U2.mass")[k] == pytest.approx(fd, rel=0.05), channel
    sensors = load_sensors(None, model)
    assert [s.name for s in sensors.sensors] == ["gnss"] and os.path.basename(str(sensors.path)) == "chain_sensors.toml"
