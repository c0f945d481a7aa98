"""The exported FMU through an independent importer (FMPy): FMPy's validation
finds nothing, and figure8, a heavier rear frame and a valve step through the
FMU at 10 ms communication steps match `dualsteer simulate` (numba + IDA)
within 1 mm and 1 mrad; failures reach the FMI logger with the runtime's words
and FMI status, without harming the host.

The FMU is built once per session (its model C is compiled once per content
and kept in generated/tractor/__pycache__)."""
from __future__ import annotations

import re

import numpy as np
import pytest
from dualsteer.export.fmpy_run import run_with_fmpy

import dualsteer as ds

fmpy = pytest.importorskip("fmpy")

POSITIONS = ("V1.x", "V1.y", "V2.x", "V2.y")                     # [m]
ANGLES = ("V1.yaw", "V2.yaw", "gamma", "delta_FL", "delta_FR")   # [rad]
FMI_DISCARD, FMI_ERROR = 2, 3


@pytest.fixture(scope="session")
def tractor_fmu(tmp_path_factory):
    return ds.export_fmu("tractor", out=tmp_path_factory.mktemp("fmu") / "tractor.fmu").path


def _largest_differences(native, run) -> dict[str, float]:
    """max |FMU - native| of each compared channel at the native output times (every 5th
    communication point at 10 ms)."""
    assert run.complete, run.messages
    out = {}
    for name in POSITIONS + ANGLES:
        at = np.interp(native.t, run.t, run.channel(name))
        out[name] = float(np.max(np.abs(at - native.channel(name))))
    return out


def _within_tolerance(diff: dict[str, float]) -> None:
    for name in POSITIONS:
        assert diff[name] < 1e-3, (name, diff)
    for name in ANGLES:
        assert diff[name] < 1e-3, (name, diff)


def test_fmpy_validation_finds_nothing(tractor_fmu):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(tractor_fmu)) == []


def test_figure8_through_fmpy_matches_the_native_run(tractor_fmu):
    """The scenario's inputs (constant torque, sine valves) go in as their values at each
    communication point with the slope to the next (FMI input derivatives)."""
    scenario = ds.load_scenario("figure8")
    native = ds.simulate(scenario)
    run = run_with_fmpy(tractor_fmu, scenario, step=0.01)
    assert run.t[-1] == pytest.approx(25.0) and len(run.t) == 2501
    _within_tolerance(_largest_differences(native, run))
    assert np.ptp(native.channel("V1.x")) > 3.0 and np.ptp(native.channel("gamma")) > 1.0   # it went somewhere


def test_a_heavier_rear_frame_through_fmpy_matches_the_native_variant(tractor_fmu):
    scenario = ds.load_scenario("figure8")
    base = ds.load_parameters("vega85")
    heavy = base.replace({"bodies.V2.mass": 900.0})
    native = ds.simulate(scenario, params=heavy)
    run = run_with_fmpy(tractor_fmu, scenario, step=0.01, start_values={"bodies.V2.mass": 900.0})
    _within_tolerance(_largest_differences(native, run))
    reference = ds.simulate(scenario, params=base)        # the change itself is much larger than the tolerance
    assert np.max(np.abs(native.channel("V2.y") - reference.channel("V2.y"))) > 20e-3


def test_a_valve_step_driven_from_fmpy_matches_the_native_scenario(tractor_fmu):
    """A step of the central valve at 2 s (a jump between communication points: the FMU
    re-solves its algebraic states and restarts its step-size history there)."""
    table = {"model": "tractor", "params": str(ds.data_path("vega85")), "duration": 8.0, "output_rate": 20.0,
             "initial": {"speed": 0.0, "settle": True},
             "inputs": {"T_FL": 100.0, "T_FR": 100.0,
                        "valve_central": {"kind": "step", "time": 2.0, "before": 0.0, "after": 0.8}}}
    scenario = ds.load_scenario(table)
    native = ds.simulate(scenario)
    run = run_with_fmpy(tractor_fmu, scenario, step=0.01)
    _within_tolerance(_largest_differences(native, run))
    assert np.max(np.abs(native.channel("gamma"))) > 0.2        # the step steered


def test_the_toy_arm_through_fmpy_matches_the_native_run(tmp_path):
    """toy_lift: a valve table with corners between the 20 ms communication points (the
    grid takes the breakpoints) and the pump pressure jumping to the relief setting."""
    fmu = ds.export_fmu("toy", outputs=["theta", "p_P1_A"], out=tmp_path / "toy.fmu").path
    scenario = ds.load_scenario("toy_lift")
    native = ds.simulate(scenario)
    run = run_with_fmpy(fmu, scenario, step=0.02)
    assert run.complete, run.messages
    theta = np.interp(native.t, run.t, run.channel("theta"))
    pressure = np.interp(native.t, run.t, run.channel("p_P1_A"))
    assert np.max(np.abs(theta - native.channel("theta"))) < 1e-4 * np.ptp(native.channel("theta"))
    assert np.max(np.abs(pressure - native.channel("p_P1_A"))) < 1e-4 * np.ptp(native.channel("p_P1_A"))


def test_a_solver_failure_is_a_discard_with_the_runtimes_report(tractor_fmu):
    """An absurd wheel torque: the FMU stops where its solver gives up, logs the
    runtime's failure line (time, cause, fastest-changing states), returns fmi2Discard
    with fmi2Terminated, and keeps what it computed."""
    table = {"model": "tractor", "params": str(ds.data_path("vega85")), "duration": 2.0, "output_rate": 20.0,
             "inputs": {"T_FL": 1e7}}
    run = run_with_fmpy(tractor_fmu, ds.load_scenario(table), step=0.01)
    assert not run.complete and run.status == FMI_DISCARD
    (status, text), = [m for m in run.messages if m[0] == FMI_DISCARD]
    assert text.startswith("solver failed at t = ") and "(fastest-changing states: " in text, text
    assert 0.0 < run.t[-1] < 2.0
    assert "\n" not in text


def test_bad_values_are_errors_with_one_line(tractor_fmu):
    scenario = ds.load_scenario("figure8")
    run = run_with_fmpy(tractor_fmu, scenario, step=0.01, start_values={"bodies.V2.mass": -5.0})
    assert not run.complete
    assert run.messages == [(FMI_ERROR, "parameter bodies.V2.mass: must be > 0 [kg], got -5")]


def test_initial_conditions_that_cannot_be_found_are_an_error(tractor_fmu):
    """Under 10^4 g the static settling finds no equilibrium: fmi2Error from
    fmi2ExitInitializationMode with the runtime's words, never a crash."""
    from dualsteer.runtime.solvers import InitialConditionError

    scenario = ds.load_scenario("figure8")
    with pytest.raises(InitialConditionError) as native:
        ds.simulate(scenario, params=ds.load_parameters("vega85").replace({"gravity": 1e5}))
    run = run_with_fmpy(tractor_fmu, scenario, step=0.01, start_values={"gravity": 1e5})
    assert not run.complete and run.status == FMI_ERROR
    assert run.messages == [(FMI_ERROR, f"initial conditions: {native.value}")]


@pytest.mark.slow
def test_a_tipped_tractor_is_a_discard_with_the_runtimes_message(tmp_path):
    """Dropped onto a 50 deg side slope (tests/test_terrain.py) the tractor tips: at a
    communication step of the native output interval (50 ms) the FMU logs the runtime's
    tip-over message, returns fmi2Discard with fmi2Terminated and keeps the state at that
    time.  The FMU checks at its communication points, the native run locates the
    tip-over between its output times: the two agree within one step."""
    import math

    base = ds.load_parameters("vega85_side_slope", model="tractor_terrain")
    grip = {f"pacejka.{f}.{a}": 4 * base.get(f"pacejka.{f}.{a}") for f in ("Fx", "Fy") for a in ("a1", "a2")}
    steep = base.replace({**grip, "terrain.slope": math.radians(50.0)})
    scenario = ds.load_scenario({"model": "tractor_terrain", "duration": 3.0, "output_rate": 20.0,
                                 "initial": {"speed": 0.0, "settle": False}, "solver": {"max_step": 0.02}})
    native = ds.simulate(scenario, params=steep)
    assert native.failure["kind"] == "event" and native.failure["event"] == "tip-over"
    fmu = ds.export_fmu("tractor_terrain", params=steep, out=tmp_path / "terrain.fmu").path
    run = run_with_fmpy(fmu, scenario, step=0.05)
    assert not run.complete and run.status == FMI_DISCARD
    assert [level for level, _ in run.messages] == [FMI_DISCARD]
    when = f"t = {run.t[-1]:.3f} s"
    assert run.messages[0][1] == re.sub(r"t = [0-9.]+ s", when, native.failure["cause"])
    assert native.t[-1] <= run.t[-1] < native.t[-1] + 0.05 + 1e-9


def test_fmpy_builds_the_fmu_from_its_own_sources(tmp_path):
    """The sources/ folder is self-contained: FMPy's own build (CMake and the system C
    compiler, `fmpy compile`) makes a binary from it alone, and that binary runs the toy arm like the
    one the export built."""
    import subprocess
    import sys
    import zipfile
    from pathlib import Path

    built = ds.export_fmu("toy", outputs=["theta"], out=tmp_path / "toy.fmu").path
    bare = tmp_path / "toy-sources-only.fmu"
    with zipfile.ZipFile(built) as zin, zipfile.ZipFile(bare, "w") as zout:
        for item in zin.infolist():
            if not item.filename.startswith("binaries/"):
                zout.writestr(item, zin.read(item.filename))
    done = subprocess.run([str(Path(sys.executable).parent / "fmpy"), "compile", str(bare)], capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    with zipfile.ZipFile(bare) as zf:
        assert "binaries/linux64/dualsteer_toy.so" in zf.namelist()
    scenario = ds.load_scenario("toy_lift")
    ours, theirs = run_with_fmpy(built, scenario, step=0.02), run_with_fmpy(bare, scenario, step=0.02)
    assert ours.complete and theirs.complete
    assert np.allclose(ours.channel("theta"), theirs.channel("theta"), rtol=1e-9, atol=1e-12)


def test_a_smaller_tyre_through_fmpy_starts_on_the_ground_like_the_native_run(tractor_fmu):
    """A tyre radius 23 mm under the design wheel-centre height: the FMU's initial guess
    lowers the body by the difference (as runtime/solvers/initial.py does), so the static
    settling finds the tractor standing on its tyres and the run matches the native one."""
    scenario = ds.load_scenario("figure8")
    small = ds.load_parameters("vega85").replace({"tyre.radius": 0.40})
    native = ds.simulate(scenario, params=small)
    run = run_with_fmpy(tractor_fmu, scenario, step=0.01, start_values={"tyre.radius": 0.40})
    _within_tolerance(_largest_differences(native, run))
