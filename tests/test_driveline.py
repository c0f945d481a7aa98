"""The driveline (derive/driveline.py, model tractor_driveline) against closed forms:
the kinematic speed ratio of the two axles of the articulated tractor in a steady
turn, the sign and size of the rigid four-wheel drive's wind-up there, the open
differential's equal split and the locked one's coupling, the governor's droop
line, and the energy balance of a whole run (docs/driveline.md)."""
import math
import tomllib

import numpy as np
import pytest
from dualsteer.runtime.errors import InputError
from dualsteer.runtime.files.params import load_parameters
from dualsteer.runtime.files.scenario import scenario_from_table
from dualsteer.runtime.model import Model
from dualsteer.runtime.simulation import simulate

SCENARIO = "scenarios/driveline_turn.toml"
GEAR_10 = 9.682         # gearbox ratio of gear 10 (params/vega85_driveline.toml): 0.65 m/s at 1719 rpm
STIFF_TYRES = {"tyre.vertical_stiffness": 1e7, "tyre.vertical_damping": 3e4}   # loaded radii within 0.1 %


@pytest.fixture(scope="module")
def model():
    return Model.load("tractor_driveline")


@pytest.fixture(scope="module")
def params(root, model):
    return load_parameters(root / "params" / "vega85_driveline.toml", model)


def run(root, params, *, valve=0.0, valve_time=1.0, speed=0.65, changes=None, inputs=None, solver=None,
        duration=12.0, backend="numba"):
    """The driveline scenario at ``speed`` in gear 10 (engine started untwisted), the
    articulation valve at ``valve`` for ``valve_time`` from t = 2 s, then held."""
    path = root / SCENARIO
    table = tomllib.loads(path.read_text())
    changes = {"driveline.gearbox_ratio": GEAR_10, **(changes or {})}
    p = params.replace(changes)
    ratio = p.get("driveline.gearbox_ratio") * p.get("driveline.rear.axle_ratio")
    table["duration"] = duration
    table["initial"]["speed"] = speed
    table["initial"]["states"] = {"engine_speed": speed / p.get("tyre.radius") * ratio}
    end = 2.0 + valve_time
    table["inputs"]["valve_central"] = {"kind": "table", "time": [0.0, 2.0, 2.1, end, end + 0.1, duration],
                                        "value": [0.0, 0.0, valve, valve, 0.0, 0.0]}
    table["inputs"].update(inputs or {})
    table["solver"].update(solver or {})
    result = simulate(scenario_from_table(table, path), params=p, backend=backend)
    assert result.complete
    return result


def steady(result, name, after=8.0):
    """Mean of a channel over the steady end of a run."""
    return float(np.mean(result.channel(name)[result.t > after]))


def axle_mean(result, what, axle, after=8.0):
    names = ("FL", "FR") if axle == "front" else ("BL", "BR")
    return float(np.mean(sum(result.channel(what.format(n)) for n in names)[result.t > after] / 2))


def kinematic_ratio(params, gamma, delta=0.0):
    """Front over rear axle-centre speed of a steady articulated turn without slip:
    R_f / R_r, the distances of the two axle centres from the centre of the turn,
    where the front axle's line (the front wheels steered by ``delta``) meets the
    rear one's.  Front wheels straight: (a cos g + b) / (b cos g + a), a and b the
    front and rear axle's distances from the joint."""
    joint = params.get("points.articulation")[0]
    a = params.get("bodies.VFL.cm")[0] - joint
    b = joint - params.get("bodies.VBL.cm")[0]
    if delta == 0.0:
        return (a * math.cos(gamma) + b) / (b * math.cos(gamma) + a)
    # in V1's axes: front axle centre at 0, joint at (-a, 0), rear axle centre
    # (-a - b cos g, b sin g); the axle lines perpendicular to the wheel headings
    rear = np.array([-a - b * math.cos(gamma), b * math.sin(gamma)])
    along_front = np.array([-math.sin(delta), math.cos(delta)])
    along_rear = np.array([math.sin(gamma), math.cos(gamma)])
    s, u = np.linalg.solve(np.column_stack([along_front, -along_rear]), rear)
    return abs(s) / abs(u)


def test_the_joint_is_not_midway(params):
    joint = params.get("points.articulation")[0]
    assert params.get("bodies.VFL.cm")[0] - joint == pytest.approx(0.65)
    assert joint - params.get("bodies.VBL.cm")[0] == pytest.approx(0.845)


@pytest.mark.slow
def test_in_a_steady_turn_the_axles_run_at_the_kinematic_speed_ratio(root, params):
    """Front shaft free (no torque: the front wheels roll), stiff tyres, 0.65 m/s:
    the axle centres' ground speeds, and the wheels' spin times their loaded radius
    (the rear wheels drive with slips below 1e-3), are in the closed-form ratio."""
    free = {**STIFF_TYRES, "driveline.front.shaft_stiffness": 0.0, "driveline.front.shaft_damping": 0.0}
    for valve in (0.2, 0.5):
        result = run(root, params, valve=valve, valve_time=0.5, changes=free)
        gamma = steady(result, "gamma")
        delta = (steady(result, "delta_FL") + steady(result, "delta_FR")) / 2    # held by the front cylinders
        closed = kinematic_ratio(params, gamma, delta)
        assert kinematic_ratio(params, gamma, 1e-12) == pytest.approx(kinematic_ratio(params, gamma), rel=1e-9)
        assert closed - 1 > 0.004, gamma                     # a turn tight enough to tell
        ground = axle_mean(result, "{}.v_cx", "front") / axle_mean(result, "{}.v_cx", "rear")
        r = params.get("tyre.radius")
        rolled = {axle: axle_mean(result, "spin_{}_dot", axle) * (r - axle_mean(result, "{}.penetration", axle))
                  for axle in ("front", "rear")}
        assert ground - 1 == pytest.approx(closed - 1, rel=0.05), (gamma, ground, closed)
        assert rolled["front"] / rolled["rear"] - 1 == pytest.approx(closed - 1, rel=0.1), (gamma, rolled, closed)


@pytest.mark.slow
def test_a_rigid_drive_in_a_turn_winds_up_the_rear_axle_drives_the_front_one_brakes(root, params):
    """Both shafts rigid (their stiffness), equal axle ratios: the mean wheel speeds of
    the axles are equal, so the front wheels (on the larger radius) turn too slowly
    and the rear ones too fast: the slip difference of the axles is what the common
    spin on the loaded radii forces against the closed-form ground speeds, the front
    shaft's torque is negative (it brakes), the rear one's positive."""
    straight = run(root, params, changes=STIFF_TYRES)
    turn = run(root, params, valve=0.4, valve_time=0.5, changes=STIFF_TYRES)
    delta = (steady(turn, "delta_FL") + steady(turn, "delta_FR")) / 2
    closed = kinematic_ratio(params, steady(turn, "gamma"), delta)
    for result in (straight, turn):
        assert axle_mean(result, "spin_{}_dot", "front") == pytest.approx(
            axle_mean(result, "spin_{}_dot", "rear"), rel=1e-6)
    # the slip difference the kinematics force: the wheels' common spin w on their loaded
    # radii r against the rear axle's ground speed v and the front one's, closed * v
    r0 = params.get("tyre.radius")
    w = axle_mean(turn, "spin_{}_dot", "rear")
    r_f, r_r = (r0 - axle_mean(turn, "{}.penetration", axle) for axle in ("front", "rear"))
    v = axle_mean(turn, "{}.v_cx", "rear")
    forced = w * r_r / v - w * r_f / (closed * v)
    slip = axle_mean(turn, "{}.kappa", "rear") - axle_mean(turn, "{}.kappa", "front")
    # within 15 %: the wind-up's own forces (front braking, rear pushing through the joint)
    # make lateral slip that moves the centre of the turn (measured: 0.00645 against 0.00730)
    assert slip == pytest.approx(forced, rel=0.15), (slip, forced, closed)
    assert forced > 3 * (w * r_r / v - w * r_f / v)            # mostly the turn's, not the axle loads'
    front, rear = steady(turn, "shaft_front.torque"), steady(turn, "shaft_rear.torque")
    assert front < 0 < rear
    windup = (rear - front) / 2
    assert windup > 3 * abs(steady(straight, "shaft_rear.torque") - steady(straight, "shaft_front.torque")) / 2
    assert axle_mean(turn, "{}.Fx", "front") < 0 < axle_mean(turn, "{}.Fx", "rear")


@pytest.mark.slow
def test_an_open_differential_splits_equally_a_locked_one_holds_the_wheels_together(root, params):
    open_ = run(root, params, valve=0.4, valve_time=0.5, changes=STIFF_TYRES)
    outer_faster = steady(open_, "spin_FR_dot") - steady(open_, "spin_FL_dot")
    assert outer_faster > 0.02                                 # a left turn: the right wheels outside
    for left, right in (("FL", "FR"), ("BL", "BR")):
        np.testing.assert_allclose(open_.channel(f"driveline.T_{left}"), open_.channel(f"driveline.T_{right}"),
                                   rtol=1e-12, atol=0)
    locked = run(root, params, valve=0.4, valve_time=0.5, duration=20.0,
                 changes={**STIFF_TYRES, "driveline.front.lock": 1.0, "driveline.rear.lock": 1.0})
    for left, right in (("FL", "FR"), ("BL", "BR")):
        # the two wheels come to spin together (the half shafts wind up with a time
        # constant of about 2 s); the inner one drives, the outer one is held back
        assert abs(steady(locked, f"spin_{right}_dot", after=18.0)
                   - steady(locked, f"spin_{left}_dot", after=18.0)) < 1e-3 * outer_faster
        inner, outer = (steady(locked, f"driveline.T_{n}", after=18.0) for n in (left, right))
        assert inner > 0 > outer


@pytest.mark.slow
def test_the_governor_holds_the_set_speed_on_its_droop_line(root, params):
    """In steady running the engine's speed drop below the set speed is the droop
    times the rated speed times the rack, and the rack is the load the shafts put on
    the crankshaft (plus friction) over the full-load torque at that speed."""
    droop, rated = params.get("engine.governor_droop"), params.get("engine.rated_speed")
    peak, peak_speed = params.get("engine.peak_torque"), params.get("engine.peak_torque_speed")
    rated_torque = params.get("engine.rated_power") / rated
    drops = []
    for brake in (0.0, -1.0):              # a load: the brakes at 1500 N m on each front, 500 on each rear wheel
        result = run(root, params, inputs={"T_FL": 1500 * brake, "T_FR": 1500 * brake,
                                           "T_BL": 500 * brake, "T_BR": 500 * brake})
        w = steady(result, "engine_speed")
        load = (steady(result, "shaft_front.torque") + steady(result, "shaft_rear.torque")) / GEAR_10
        full = peak - (peak - rated_torque) * ((w - peak_speed) / (rated - peak_speed)) ** 2
        rack = (load + params.get("engine.friction") * w) / full
        drop = 180.0 - w                                         # the scenario's set speed [rad/s]
        assert 0 < drop < droop * rated
        assert drop == pytest.approx(droop * rated * rack, rel=1e-3)
        drops.append(drop)
    assert drops[1] > 2 * drops[0]


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["numba", "casadi"])
def test_the_engine_work_is_the_energy_change_plus_the_losses(root, params, backend):
    """Engine work = change of the driveline's and the vehicle's energy (kinetic,
    gravity, stored) + driveline, tyre and hydraulic losses, to 1e-6 of the work,
    over the default scenario (1.5 m/s, a turn to the articulation's stop)."""
    path = root / SCENARIO
    table = tomllib.loads(path.read_text())
    table["duration"] = 8.0
    table["solver"].update({"rtol": 1e-8, "atol": 1e-3})
    r = simulate(scenario_from_table(table, path), backend=backend)
    assert r.complete
    c = r.channel
    work = c("work_engine")
    change = sum(c(f"energy.{k}") - c(f"energy.{k}")[0] for k in ("driveline", "vehicle"))
    losses = c("work_driveline_loss") + c("work_tyre_loss") + c("work_hydraulic_loss")
    assert work[-1] > 1000.0
    assert np.max(np.abs(work - change - losses)) < 1e-6 * work[-1]
    # E: the vehicle's, the driveline's and the circuit's energy together
    assert np.all(np.abs(c("E") - c("energy.vehicle") - c("energy.driveline")) < 0.05 * np.abs(c("E")))


@pytest.mark.parametrize("key, value, says", [
    ("driveline.front.lock", 1.5, "must lie within [0, 1]"),
    ("engine.peak_torque_speed", 300.0, "must be below the rated speed"),
    ("engine.peak_torque", 100.0, "must be at most the peak torque"),
    ("driveline.gearbox_ratio", 0.0, "> 0"),
    ("driveline.rear.shaft_stiffness", -1.0, ">= 0"),
])
def test_bad_driveline_parameters_get_one_line_naming_the_key(params, key, value, says):
    with pytest.raises(InputError) as info:
        params.replace({key: value})
    message = str(info.value)
    assert key in message and says in message and "\n" not in message


def _path_table(root, segments, duration=14.0):
    return {"model": "tractor_driveline", "params": str(root / "params" / "vega85_driveline.toml"),
            "duration": duration, "initial": {"speed": 1.5}, "path": {"segments": segments},
            "speed": {"set": 1.5}}


@pytest.mark.slow
def test_the_driver_holds_the_set_speed_with_the_hand_throttle(root):
    """A scenario by path on the driveline model: the driver moves the governor's set
    speed (the kinematic engine speed of the set speed plus an integral of the speed
    error), never the wheel torques; the speed holds through a 5 m arc whose wind-up
    loads the engine."""
    from dualsteer.driving.run import simulate_driven
    from dualsteer.driving.scenario import load_driven_scenario
    segments = [{"kind": "line", "length": 5.0}, {"kind": "arc", "radius": 5.0, "angle": 2.0},
                {"kind": "line", "length": 5.0}]
    run = simulate_driven(load_driven_scenario(_path_table(root, segments)))
    assert run.complete
    late = run.t > 3.0
    assert np.max(np.abs(run.channel("speed_error")[late])) < 0.05
    assert np.max(np.abs(run.channel("path_lateral_error"))) < 0.2
    # no wheel torque commanded: the engine's work alone balances the energy (a torque
    # input's work would be outside it)
    c = run.channel
    change = sum(c(f"energy.{k}") - c(f"energy.{k}")[0] for k in ("driveline", "vehicle"))
    losses = c("work_driveline_loss") + c("work_tyre_loss") + c("work_hydraulic_loss")
    assert np.max(np.abs(c("work_engine") - change - losses)) < 1e-4 * c("work_engine")[-1]
    rack = run.channel("engine.rack")[late]
    assert np.all((rack > 0) & (rack < 1))                       # the governor in its range throughout


def test_a_reversing_piece_is_refused_on_the_driveline_s_forward_gear(root):
    from dualsteer.driving.run import simulate_driven
    from dualsteer.driving.scenario import load_driven_scenario
    from dualsteer.runtime.files import ScenarioError
    segments = [{"kind": "line", "length": 4.0}, {"kind": "line", "length": 3.0, "reverse": True}]
    with pytest.raises(ScenarioError) as exc:
        simulate_driven(load_driven_scenario(_path_table(root, segments)))
    assert str(exc.value) == ("<scenario>: key 'path': the reversing line at s = 4 m is driven in reverse; the drive "
                              "of model tractor_driveline (a forward gear driven by the engine's hand throttle) "
                              "does not reverse")
