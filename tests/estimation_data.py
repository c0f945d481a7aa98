"""Synthetic truths for the estimation tests: a scenario run at 100 Hz output
(so that the sensors' samples are the simulated values themselves) and at
tight tolerances (:data:`TRUTH_SOLVER`: its own integration error negligible
beside the filter's, whose prediction runs at the scenario's), measured by
`dualsteer measure` with a sensor set that also logs the inputs, and an
estimation file next to them."""
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

TOY_SCENARIO = """name = "toy_lift_fast"
model = "toy"
params = "toy"
duration = {duration}
output_rate = 100.0
[initial]
settle = true
[inputs]
valve_boom = {{ kind = "sine", amplitude = 0.6, frequency = 0.5, offset = 0.1 }}
[solver]
rtol = 1e-7
atol = 0.01
max_step = 0.01
"""

TOY_SENSORS = """seed = 3
[sensors.angle]
channels = ["theta"]
noise = 0.001                  # [rad]
rate = 50.0
[sensors.pressure]
channels = ["p_boom_A", "p_boom_B"]
noise = 5.0e4                  # [Pa]
rate = 50.0
[sensors.valve]                # the valve command, logged exactly
channels = ["valve_boom"]
noise = 0.0
rate = 100.0
"""

TRACTOR_INPUTS = """
[sensors.torque]               # the drive's torque commands
channels = ["T_FL", "T_FR"]
noise = 2.0                    # [N m]
rate = {rate}
[sensors.valves]               # the valve commands, logged exactly
channels = ["valve_central", "valve_front"]
noise = 0.0
rate = {rate}
"""

# the truth's solver settings: rtol and atol a ten-thousandth and a thousandth of the scenarios' (1e-5, 1),
# so that the truth's own error is far below the filter's prediction error at the scenario's tolerances
TRUTH_SOLVER = {"rtol": 1e-9, "atol": 1e-3, "max_step": 0.005}
PRESSURES = ("p_central_pump", "p_central_A", "p_central_B", "p_front_pump", "p_front_A", "p_front_B")


def dualsteer(*args, cwd):
    return subprocess.run([sys.executable, "-m", "dualsteer", *args], cwd=cwd, capture_output=True, text=True)


def scenario_variant(name: str, duration: float, output_rate: float = 100.0) -> str:
    """A bundled scenario's text with its duration and output rate changed and its
    parameter file named by its bundled name."""
    text = (ROOT / "scenarios" / f"{name}.toml").read_text()
    lines = []
    for line in text.splitlines():
        key = line.split("=")[0].strip()
        if key == "duration":
            line = f"duration = {duration}"
        elif key == "output_rate":
            line = f"output_rate = {output_rate}"
        elif key == "params":
            line = f'params = "{(ROOT / "params" / Path(line.split(chr(34))[1]).name).as_posix()}"'
        lines.append(line)
    return "\n".join(lines) + "\n"


def tight(scenario: str) -> str:
    """A scenario's text with its [solver] settings replaced by :data:`TRUTH_SOLVER`."""
    lines, section = [], ""
    for line in scenario.splitlines():
        stripped = line.strip()
        if stripped.startswith("["):
            section = stripped
        key = line.split("=")[0].strip()
        if section == "[solver]" and key in TRUTH_SOLVER:
            line = f"{key} = {TRUTH_SOLVER[key]}"
        lines.append(line)
    return "\n".join(lines) + "\n"


def tractor_sensors(rate: float = 100.0, imu_rate: float = 100.0) -> str:
    """The bundled tractor logger (its IMU and pressures at ``imu_rate``) and the logged inputs."""
    text = (ROOT / "calibration" / "tractor_sensors.toml").read_text()
    text = text.replace("rate = 100.0", f"rate = {imu_rate}").replace("rate = 50.0", f"rate = {min(50.0, imu_rate)}")
    return text + TRACTOR_INPUTS.format(rate=rate)


def estimation_file(measured: str = "measured/measured.csv", rate: float = 100.0, extra: str = "",
                    pressures_sd: float | None = None, state_factor: float = 0.0, tractor: bool = True) -> str:
    stds = {"V1_x": 0.05, "V1_y": 0.05} if tractor else {}     # [m] the start known to a few cm
    if pressures_sd is not None:
        stds.update(dict.fromkeys(PRESSURES, pressures_sd))
    std = "std = { " + ", ".join(f"{k} = {v}" for k, v in stds.items()) + " }\n" if stds else ""
    return (f'scenario = "scenario.toml"\nmeasured = "{measured}"\nsensors = "sensors.toml"\nrate = {rate}\n'
            f"[initial]\ndraw = 1\n{std}[process]\nstate_factor = {state_factor}\n{extra}")


def make_truth(folder: Path, scenario: str, sensors: str, estimate: str) -> Path:
    """scenario.toml (the filter's), truth.toml (the same at :data:`TRUTH_SOLVER`'s
    tolerances), its run (run/), sensors.toml, measured/ and estimate.toml in ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "scenario.toml").write_text(scenario)
    (folder / "truth.toml").write_text(tight(scenario))
    (folder / "sensors.toml").write_text(sensors)
    (folder / "estimate.toml").write_text(estimate)
    r = dualsteer("simulate", "truth.toml", "--out", "run", "--no-plots", "--quiet", cwd=folder)
    assert r.returncode == 0, r.stderr[-2000:]
    r = dualsteer("measure", "run", "--sensors", "sensors.toml", "--out", "measured", cwd=folder)
    assert r.returncode == 0, r.stderr[-2000:]
    return folder


def make_stepped_truth(folder: Path, scenario: str, sensors: str, estimate: str, key: str, value: float,
                       at: float) -> Path:
    """As :func:`make_truth`, with the parameter ``key`` set to ``value`` at ``at`` [s]: the
    run integrated to ``at``, restarted there through the solver layer with the changed
    parameter vector (``problem.restarted``: the differential states kept, the rest made
    consistent), and integrated on; run/parameters.json holds the values before the step."""
    import dataclasses

    import numpy as np
    from dualsteer.runtime.files import load_parameters, load_scenario
    from dualsteer.runtime.model import Model
    from dualsteer.runtime.simulation import Result
    from dualsteer.runtime.solvers import prepare, solver

    folder.mkdir(parents=True, exist_ok=True)
    (folder / "scenario.toml").write_text(scenario)
    (folder / "sensors.toml").write_text(sensors)
    (folder / "estimate.toml").write_text(estimate)
    spec = load_scenario(folder / "scenario.toml")
    model = Model.load(spec.model)
    params = load_parameters(spec.params, model)
    problem = prepare(model, params, spec)
    k = int(np.argmin(np.abs(problem.times - at)))
    before = solver("numba").solve(problem, times=problem.times[:k + 1])
    changed = params.replace({key: value})
    after_problem = dataclasses.replace(problem, p=changed.vector(), params=changed).restarted(
        before, times=problem.times[k:])
    after = solver("numba").solve(after_problem)
    assert before.failure is None and after.failure is None
    def join(a, b):                   # the restart's first point is the step's (the state before it kept)
        return np.concatenate([a, b[1:]])

    run = Result(model, spec, params, "numba", join(before.t, after.t), join(before.y, after.y),
                 join(before.yp, after.yp), join(before.outputs(), after.outputs()), True,
                 after.statistics.as_dict(), None)
    run.write(folder / "run", plots=False)
    r = dualsteer("measure", "run", "--sensors", "sensors.toml", "--out", "measured", cwd=folder)
    assert r.returncode == 0, r.stderr[-2000:]
    return folder


def scenario_point(name: str, fraction: float = 0.5):
    """(problem, t, y, y') of a bundled scenario's numba run at ``fraction`` of its output times."""
    from dualsteer.runtime.files import load_scenario
    from dualsteer.runtime.model import Model
    from dualsteer.runtime.solvers import prepare, solver

    scenario = load_scenario(name)
    problem = prepare(Model.load(scenario.model), scenario.params, scenario)
    sol = solver("numba").solve(problem)
    k = int(fraction * (len(sol.t) - 1))
    return problem, float(sol.t[k]), sol.y[k], sol.yp[k]
