"""The realistic steering circuit (model tractor_orbitrol, derive/circuits/tractor/
orbitrol.toml) on its three scenarios: every run completes at default tolerances
on both backends; oil is conserved; no pressure leaves its physical bounds; the
orbitrol and the priority valve do what their closed forms say at steady state;
and the simple circuit still gives the seed's figure8 exactly as before."""
import csv
import math

import numpy as np
import pytest

import dualsteer as ds

SCENARIOS = ("headland_turn_orbitrol", "step_steer", "circle")
# 1 kPa absolute (vapour pressure of mineral oil and dissolved air, generously) as gauge pressure
VAPOUR_FLOOR = 1.0e3 - 1.01325e5          # [Pa]


@pytest.fixture(scope="module")
def runs(root):
    return {name: ds.simulate(root / "scenarios" / f"{name}.toml") for name in SCENARIOS}


@pytest.mark.slow
@pytest.mark.parametrize("name", SCENARIOS)
def test_the_realistic_circuit_runs_each_scenario_to_its_end_at_default_tolerances(runs, name):
    r = runs[name]
    assert r.complete, r.failure
    assert r.t[-1] == pytest.approx(r.scenario.duration)
    assert r.scenario.solver.rtol == 1e-5 and r.scenario.solver.atol == 1.0


@pytest.mark.slow
@pytest.mark.parametrize("name", SCENARIOS)
def test_oil_is_conserved_over_the_whole_run(runs, name):
    """pumped = returned to the tank (reliefs, leakage, return lines) + compressed +
    taken up by the cylinders, to 1e-6 of the pumped volume."""
    r = runs[name]
    pumped = r.channel("oil_pumped")
    gap = pumped - r.channel("oil_returned") - r.channel("oil_compressed") - r.channel("oil_swept")
    assert pumped[-1] > 1e-3                                  # [m^3] litres went through
    assert np.max(np.abs(gap)) < 1e-6 * pumped[-1]


@pytest.mark.slow
@pytest.mark.parametrize("name", SCENARIOS)
def test_no_pressure_below_the_vapour_floor_or_above_its_relief_by_more_than_the_override(runs, name):
    r = runs[name]
    nodes = [n for n in r.model.state_names if n.startswith("p_")]
    assert min(r.channel(n).min() for n in nodes) > VAPOUR_FLOOR
    q_pump = r.param("circuit.pump.displacement") * r.param("circuit.pump.speed")

    def limit(valve):        # setting plus the override at the whole pump flow
        return r.param(f"circuit.{valve}.setting") + q_pump / r.param(f"circuit.{valve}.gain")
    assert r.channel("p_pump_line").max() <= limit("main_relief")
    for line in ("p_front_L", "p_front_R"):
        assert r.channel(line).max() <= limit("orbitrol_shock")
    for line in ("p_central_A", "p_central_B"):
        assert r.channel(line).max() <= limit("port_relief")


@pytest.fixture(scope="module")
def steady_steering(root):
    """Standing, the driver turns the wheel at a steady quarter turn per second
    (pi/2 rad/s) for 2 s, well within the front lock.  (Rolling, the front wheels'
    own steering moments make the flow hunt between the two lines: no steady state.)"""
    scenario = ds.load_scenario(root / "scenarios" / "step_steer.toml")
    table = {"name": "steady_steering", "model": "tractor_orbitrol", "params": str(root / "params" / "vega85.toml"),
             "duration": 3.5, "output_rate": 100.0, "initial": {"speed": 0.0, "settle": True},
             "inputs": {"steering_wheel": {"kind": "ramp", "start": 1.0, "end": 3.0, "from": 0.0, "to": math.pi}},
             "solver": {"rtol": scenario.solver.rtol, "atol": 1.0, "max_step": 0.02}}
    r = ds.simulate(ds.load_scenario(table))
    assert r.complete, r.failure
    window = (r.t > 1.4) & (r.t < 2.9)
    return r, window, math.pi / 2


@pytest.mark.slow
def test_orbitrol_meters_displacement_times_wheel_speed_at_steady_state(steady_steering):
    r, window, omega = steady_steering
    expected = r.param("circuit.orbitrol.displacement") * omega          # [m^3/s]
    assert np.mean(r.channel("Q_orbitrol_meter")[window]) == pytest.approx(expected, rel=0.01)
    # and that is the oil the front cylinders take up on the left-turn line
    area = {c: math.pi * r.param(f"cylinders.{c}.bore") ** 2 / 4 for c in ("P3", "P4")}
    annulus = {c: area[c] - math.pi * r.param(f"cylinders.{c}.rod_diameter") ** 2 / 4 for c in ("P3", "P4")}
    into_l = area["P4"] * r.channel("P4_stroke_dot") - annulus["P3"] * r.channel("P3_stroke_dot")
    assert np.mean(into_l[window]) == pytest.approx(expected, rel=0.02)


@pytest.mark.slow
def test_priority_valve_serves_the_steering_first_and_holds_the_standby_margin(steady_steering):
    r, window, omega = steady_steering
    demand = r.param("circuit.orbitrol.displacement") * omega
    assert np.mean(r.channel("Q_priority_CF")[window]) == pytest.approx(demand, rel=0.02)
    rest = r.channel("Q_pump") - r.channel("Q_main_relief") - r.channel("Q_priority_CF")
    assert np.mean(r.channel("Q_priority_EF")[window]) == pytest.approx(np.mean(rest[window]), rel=0.01)
    # spool balance, quasi-static: A_s (p_CF - p_LS) = F_0 + k x
    x = r.channel("spool_priority")[window]
    assert np.all((x > 0) & (x < r.param("circuit.priority.stroke")))       # off its stops: regulating
    margin = r.channel("p_CF")[window] - r.channel("p_LS")[window]
    spring = (r.param("circuit.priority.preload") + r.param("circuit.priority.stiffness") * x) / \
        r.param("circuit.priority.spool_area")
    assert np.mean(margin) == pytest.approx(np.mean(spring), rel=0.02)


@pytest.fixture(scope="module")
def casadi_runs(root):
    return {name: ds.simulate(root / "scenarios" / f"{name}.toml", backend="casadi") for name in SCENARIOS}


@pytest.mark.slow
@pytest.mark.parametrize("name", SCENARIOS)
def test_the_realistic_circuit_runs_each_scenario_to_its_end_on_casadi_too(casadi_runs, name):
    r = casadi_runs[name]
    assert r.complete, r.failure
    assert r.t[-1] == pytest.approx(r.scenario.duration)


@pytest.mark.slow
def test_both_backends_agree_on_the_realistic_circuit(runs, casadi_runs):
    numba, casadi = runs["step_steer"], casadi_runs["step_steer"]
    for name, tol in (("gamma", 5e-3), ("delta_FL", 5e-3), ("V1.x", 5e-3), ("V1.y", 5e-3)):
        assert np.max(np.abs(casadi.channel(name) - numba.channel(name))) < tol, name
    assert np.max(np.abs(casadi.channel("oil_pumped") - numba.channel("oil_pumped"))) < 1e-6


@pytest.mark.slow
def test_the_circuit_figures_are_drawn(runs):
    from dualsteer.runtime.viewing.plots import declared_figures
    made = declared_figures(runs["step_steer"])
    assert set(made) == {"circuit_pressures", "chamber_pressures", "circuit_flows", "spools", "priority_spool",
                         "strokes", "steering"}
    assert len(made["steering"].axes) == 6                    # one axes per channel ("rows")


@pytest.mark.slow
def test_the_simple_circuit_still_gives_figure8_as_before(root):
    """tests/data/figure8_simple_reference.csv: figure8 on model tractor at commit
    3ef0c27, before circuits became data (the seed's simple circuit as one Python
    class); every 0.5 s, 10 significant digits.  The circuit machinery builds the
    same equations: on its own it reproduced the file to its 10 digits.  The
    mechanics cache then split the common subexpressions at the cylinder forces,
    which changes the order of the arithmetic (not the equations): the run moves
    by as much as the two backends differ on the same equations (numba against
    CasADi: 3e-5 rad, 0.12 bar); measured 0.26 mm, 1.7e-5 rad, 0.07 bar, 0.13 mm/s.
    The limits are a few times that: far below what a change of the equations
    (a flow counted twice, a lost leak, a wrong area) would do."""
    r = ds.simulate("figure8")
    with (root / "tests" / "data" / "figure8_simple_reference.csv").open() as f:
        rows = list(csv.DictReader(f))
    t = np.array([float(row["t"]) for row in rows])
    for name in rows[0]:
        if name == "t":
            continue
        ref = np.array([float(row[name]) for row in rows])
        new = np.interp(t, r.t, r.channel(name))
        assert np.max(np.abs(new - ref)) <= AGREEMENT[r.unit(name)], name


# how closely figure8 must reproduce the reference, by the channel's unit
AGREEMENT = {"m": 1e-3, "rad": 1e-4, "Pa": 3e4, "m/s": 1e-3, "J": 1.0}
