"""What the model's drive can do (driving/drive.py): a model the driver cannot
drive, a reversing piece on a drive that does not reverse and a piece steeper
than the drive-force limit holds are refused before running in one line
naming where and why; a set speed the drive does not reach while running
stops the run at that point with a typed failure, the run kept and marked."""
import math

import pytest
from dualsteer.driving import speed as speed_module
from dualsteer.driving.drive import Drive, StallWatch, check_drive
from dualsteer.driving.geometry import Geometry
from dualsteer.driving.run import simulate_driven
from dualsteer.driving.scenario import load_driven_scenario
from dualsteer.runtime.files import ScenarioError, load_parameters


def _table(root, **over):
    table = {"model": "tractor", "params": str(root / "params" / "vega85.toml"), "duration": 6.0,
             "path": {"segments": [{"kind": "line", "length": 4.0}, {"kind": "line", "length": 3.0, "reverse": True}]},
             "speed": {"set": 1.0}}
    return {**table, **over}


def test_a_model_without_the_tractor_s_frames_and_wheels_is_refused_in_one_line(root):
    d = load_driven_scenario(_table(root, model="toy", params=str(root / "params" / "toy.toml")))
    with pytest.raises(ScenarioError) as exc:
        simulate_driven(d)
    assert str(exc.value) == ("<scenario>: key 'model': model toy cannot drive a path (it has no states V1_x, V1_y, "
                              "V1_yaw, V1_vx, gamma, delta_FL, delta_FR); allowed: a tractor model (tractor, "
                              "tractor_orbitrol, tractor_terrain, ...)")


def test_a_reversing_piece_on_a_drive_that_does_not_reverse_is_refused_naming_it(root, vega85):
    d = load_driven_scenario(_table(root))
    with pytest.raises(ScenarioError) as exc:
        check_drive(d, d.path, Drive(("T_FL",), reverses=False, kind="a gearbox without reverse"), vega85,
                    Geometry.of(vega85))
    assert str(exc.value) == ("<scenario>: key 'path': the reversing line at s = 4 m is driven in reverse; the drive "
                              "of model tractor (a gearbox without reverse) does not reverse")
    check_drive(d, d.path, Drive(("T_FL",)), vega85, Geometry.of(vega85))        # the torque models reverse


def test_a_climb_steeper_than_the_drive_force_holds_is_refused_before_running(root, tmp_path):
    """The limit: 0.6 m_e g against m g sin(grade) (no rolling resistance): 40.6 deg for
    vega85; a 45 deg plane rising along -x is climbed by the reversing line (driven toward -x)."""
    (tmp_path / "steep.toml").write_text(f'extends = "{(root / "params" / "vega85.toml").as_posix()}"\n'
                                         '[terrain]\nslope = 0.7854\nslope_heading = 3.14159\n')
    d = load_driven_scenario(_table(root, model="tractor_terrain", params=str(tmp_path / "steep.toml")))
    with pytest.raises(ScenarioError) as exc:
        simulate_driven(d)
    g = Geometry.of(load_parameters(tmp_path / "steep.toml", "tractor_terrain"))
    limit = math.degrees(math.asin(0.6 * g.mass / g.body_mass))
    assert f"which holds no more than {limit:.3g} deg" in str(exc.value) and "\n" not in str(exc.value)
    assert str(exc.value).startswith("<scenario>: key 'path': the reversing line at s = 4 m climbs 45 deg")
    # the forward line runs downhill: a plane of 30 deg is driven
    (tmp_path / "mild.toml").write_text((tmp_path / "steep.toml").read_text().replace("0.7854", "0.5236"))
    d = load_driven_scenario(_table(root, model="tractor_terrain", params=str(tmp_path / "mild.toml")))
    check_drive(d, d.path, Drive(("T_FL",)), load_parameters(tmp_path / "mild.toml", "tractor_terrain"), g)


def test_the_stall_watch_fires_after_five_seconds_at_the_limit_and_short_of_the_speed():
    w = StallWatch(14.8e3)
    for k in range(100):                      # 5 s at 20 Hz, saturated, 0.5 m/s short
        w.sample(k * 0.05, 0.1 * k, 0.5, 1.0, saturated=True)
    assert w.message is None
    w.sample(5.0, 10.0, 0.5, 1.0, saturated=True)
    assert w.message.startswith("the set speed 1 m/s is not reached: at s = 10 m (t = 5 s) the speed is 0.5 m/s")
    w2 = StallWatch(14.8e3)
    for k in range(200):                      # at the limit but within 0.1 m/s: accelerating as it should
        w2.sample(k * 0.05, 0.0, 0.95, 1.0, saturated=True)
    assert w2.message is None


@pytest.mark.slow
def test_a_speed_the_drive_does_not_reach_stops_the_run_there_kept_and_marked(root, tmp_path, monkeypatch):
    """A drive force limited to 100 N (0.04 m/s^2 for 2.5 t) from rest: after 5 s at
    the limit the run stops with the event speed-unreachable, kept and marked incomplete."""
    original = speed_module.SpeedController.__post_init__

    def weak(self):
        original(self)
        self.force_max = 100.0
    monkeypatch.setattr(speed_module.SpeedController, "__post_init__", weak)
    table = _table(root, duration=10.0, path={"segments": [{"kind": "line", "length": 20.0}]})
    run = simulate_driven(load_driven_scenario(table))
    assert not run.complete
    assert run.failure["kind"] == "event" and run.failure["event"] == "speed-unreachable"
    assert 4.9 < run.failure["time"] < 5.2 and run.t[-1] == pytest.approx(run.failure["time"], abs=0.06)
    assert "after 5 s at the drive-force limit (0.1 kN" in run.failure["cause"]
    out = run.write(tmp_path / "run", plots=False)
    import json
    assert json.loads((out / "summary.json").read_text())["status"] == "incomplete"


def test_a_set_speed_above_the_driveline_s_top_speed_in_its_gear_is_refused_before_running(root):
    """The top speed: the governor's no-load speed at the throttle's end, rated speed x (1 +
    droop), over gear x rear axle ratio / tyre radius (no slip): 2.21 m/s in vega85_driveline's
    gear 12; a set speed above it is refused naming the key, below it passes."""
    params = load_parameters(root / "params" / "vega85_driveline.toml", "tractor_driveline")
    ratio = params.get("driveline.gearbox_ratio") * params.get("driveline.rear.axle_ratio") / params.get("tyre.radius")
    top = params.get("engine.rated_speed") * (1 + params.get("engine.governor_droop")) / ratio
    assert top == pytest.approx(2.21, abs=0.01)
    drive = Drive(("T_FL",), reverses=False, kind="a forward gear", throttle=True)
    forward = {"segments": [{"kind": "line", "length": 10.0}]}
    fast = load_driven_scenario(_table(root, model="tractor_driveline", path=forward, speed={"set": 3.0},
                                       params=str(root / "params" / "vega85_driveline.toml")))
    with pytest.raises(ScenarioError) as exc:
        check_drive(fast, fast.path, drive, params, Geometry.of(params))
    assert str(exc.value).startswith(f"<scenario>: key 'speed': the set speed 3 m/s is above the top speed "
                                     f"{top:.3g} m/s of model tractor_driveline in its selected gear "
                                     "(driveline.gearbox_ratio 4.153")
    assert "\n" not in str(exc.value)
    profile = load_driven_scenario(_table(root, model="tractor_driveline", path=forward,
                                          speed={"stations": [0.0, 5.0], "speeds": [1.0, 2.5]},
                                          params=str(root / "params" / "vega85_driveline.toml")))
    with pytest.raises(ScenarioError, match="the set speed 2.5 m/s from s = 5 m is above the top speed"):
        check_drive(profile, profile.path, drive, params, Geometry.of(params))
    slow = load_driven_scenario(_table(root, model="tractor_driveline", path=forward, speed={"set": 2.0},
                                       params=str(root / "params" / "vega85_driveline.toml")))
    check_drive(slow, slow.path, drive, params, Geometry.of(params))


def test_the_stall_watch_names_the_limit_it_was_held_at():
    w = StallWatch(14.8e3, limit="the hand throttle's end (260.1 rad/s engine speed)")
    for k in range(101):
        w.sample(k * 0.05, 0.1 * k, 0.5, 1.0, saturated=True)
    assert w.message.endswith("after 5 s at the hand throttle's end (260.1 rad/s engine speed)")
