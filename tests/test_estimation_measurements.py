"""The measurement models: a sensor's time offset shifts its samples back to the
time they are of, a point on a body is the body's position plus its lever arm
turned by the body's angles (as the calibration's antenna), a bias is part of h."""
import numpy as np
import pytest
from dualsteer.estimation.config import load_estimate
from dualsteer.estimation.measurements import predicted, sensor_models
from dualsteer.estimation.run import estimate
from dualsteer.runtime.viewing import rotation
from estimation_data import TOY_SCENARIO, TOY_SENSORS, estimation_file, make_truth


@pytest.fixture(scope="module")
def toy(tmp_path_factory):
    return make_truth(tmp_path_factory.mktemp("toy-measurements"), TOY_SCENARIO.format(duration=1.0), TOY_SENSORS,
                      estimation_file(tractor=False))


def test_a_time_offset_takes_each_sample_back_to_the_time_it_is_of(toy):
    """The angle sensor's clock runs 0.04 s ahead: its samples logged at t + 0.04.  With
    time_offset 0.04 the estimate is the unshifted one (until the last, dropped, samples);
    without it, another."""
    lines = (toy / "measured" / "measured.csv").read_text().splitlines()
    header = lines[0].split(",")
    col = header.index("theta")
    rows = [r.split(",") for r in lines[1:]]
    angle = {round(float(r[0]) + 0.04, 6): r[col] for r in rows if r[col] != ""}
    out = [header]
    for r in rows:
        t = round(float(r[0]), 6)
        out.append([r[0]] + [angle.get(t, "") if j == col else v for j, v in enumerate(r) if j])
    (toy / "measured" / "late.csv").write_text("\n".join(",".join(r) for r in out) + "\n")
    text = (toy / "estimate.toml").read_text().replace("measured/measured.csv", "measured/late.csv")
    (toy / "late.toml").write_text(text + "[time_offset]\nangle = 0.04\n")
    (toy / "late_ignored.toml").write_text(text)
    base, shifted, ignored = (estimate(toy / f) for f in ("estimate.toml", "late.toml", "late_ignored.toml"))
    k = int(np.argmin(np.abs(base.t - 0.9)))
    assert shifted.t[k] == pytest.approx(0.9)
    assert shifted.channel("theta")[k] == pytest.approx(base.channel("theta")[k], abs=1e-12)
    assert abs(ignored.channel("theta")[k] - base.channel("theta")[k]) > 1e-6


def test_a_point_on_a_body_is_its_position_plus_the_turned_lever_arm(toy):
    """An antenna at [0.6, 0, 0.3] on the arm V2 (the toy's design configuration):
    h = V2.x/z + R(yaw, pitch, roll) (point - cm), and a bias adds to it."""
    sensors = toy / "antenna.toml"
    sensors.write_text(TOY_SENSORS + '[sensors.gnss]\nchannels = ["V2.x", "V2.z"]\nnoise = 0.005\nbias = 0.01\n'
                                     'rate = 10.0\npoint = [0.6, 0.0, 0.3]\n')
    from dualsteer.calibration.sensors import load_sensors, measure, write_measurement
    from dualsteer.runtime.files import load_run, load_scenario
    run = load_run(toy / "run")
    s = load_sensors(sensors, run.model_name)
    write_measurement(measure(run, s, load_scenario(toy / "scenario.toml")), s, toy / "antenna_measured")
    (toy / "antenna_estimate.toml").write_text((toy / "estimate.toml").read_text().replace(
        "measured/measured.csv", "antenna_measured/measured.csv").replace("sensors.toml", "antenna.toml"))
    config = load_estimate(toy / "antenna_estimate.toml")
    gnss = next(m for m in sensor_models(config) if m.name == "gnss")
    model = config.model
    names = model.output_names
    k = len(run.t) // 2
    out = np.array([run.channel(n)[k] for n in names])
    y = np.array([run.channel(n)[k] for n in model.state_names])
    h = predicted(gnss, out, y)[0]
    R = rotation(*(out[names.index(f"V2.{a}")] for a in ("yaw", "pitch", "roll")))
    arm = np.array([0.6, 0.0, 0.3]) - np.asarray(config.params.get("bodies.V2.cm"), dtype=float)
    expected = np.array([out[names.index("V2.x")], out[names.index("V2.z")]]) + (R @ arm)[[0, 2]] + 0.01
    assert h == pytest.approx(expected, abs=1e-12)
    assert np.abs(arm).max() > 0.05                    # the lever arm is no zero vector
    est = estimate(config)                             # and the filter uses it: innovations of the noise's size
    from dualsteer.estimation.consistency import nis_summary
    g = nis_summary(est)["gnss"]
    assert g["rejected"] == 0 and abs(g["mean_nis_per_dof"] - 1) <= 4 * (2 / (g["samples"] * 2)) ** 0.5, g
