"""Steady motions, linearisation and modes (studies/stability*.py, ``dualsteer
stability``): the linear model against a small-perturbation simulation of the
nonlinear one, the published trends (He et al. 2005), the root locus of the
seed vehicle, no steady motion, and the command's bad input."""
import json
import subprocess
import sys

import numpy as np
import pytest
from dualsteer.studies.stability.perturbation import perturbed_run

import dualsteer as ds


@pytest.mark.slow
def test_linearisation_agrees_with_a_small_perturbation_simulation():
    """Straight running at 3 m/s: the nonlinear model started on the least-damped
    lateral mode's shape decays at the eigenvalue's rate and frequency (within 2 %)."""
    steady = ds.steady_state("vega85", speed=3.0)
    lin = ds.linearise(steady)
    mode = min((m for m in ds.modes(lin) if m.lateral), key=lambda m: m.damping_ratio)
    assert mode.name.startswith("snaking") and mode.oscillatory
    run = perturbed_run(lin, mode)
    lam, fit = run.eigenvalue, run.fitted
    assert abs(fit.real - lam.real) <= 0.02 * abs(lam.real), (lam, fit)
    assert abs(fit.imag - lam.imag) <= 0.02 * abs(lam.imag), (lam, fit)


@pytest.mark.slow
def test_root_locus_of_the_seed_vehicle_names_every_mode():
    """0.5 to 10 m/s straight on the default circuit: a steady motion at every
    speed, every mode named, stable throughout (the least damping is reported)."""
    result = ds.stability("vega85", "0.5:10:0.25")
    assert len(result.points) == 39 and not result.skipped
    for point in result.points:
        names = [m.name for m in point.modes]
        assert all(names) and not [n for n in names if "unknown" in n or "?" in n], names
        assert {"snaking", "bounce and pitch", "roll"} & {n.split(",")[0] for n in names}
    assert result.critical_speed() is None
    speed, mode = result.minimum_damping()
    assert 0.0 < mode.damping_ratio < 0.2


def _snaking_damping(changes, speed=5.0):
    point, = ds.stability("vega85", [speed], changes=changes).points
    return min(m.damping_ratio for m in point.modes if m.name.startswith("snaking"))


@pytest.mark.slow
def test_leakage_in_the_articulation_cylinders_damps_snaking():
    tight = _snaking_damping({})
    leaky = _snaking_damping({"cylinders.P1.leakage": 1e-11, "cylinders.P2.leakage": 1e-11})
    assert leaky > tight + 0.02, (tight, leaky)


@pytest.mark.slow
def test_softer_articulation_moves_the_oversteer_mode_towards_jack_knife():
    """Lowering the oil's bulk modulus (the articulation's hydraulic stiffness):
    the yaw/sideslip (oversteer) mode folds the articulation more and more, and
    at 3e7 Pa a jack-knife mode appears (He et al. 2005)."""
    index, names = [], []
    for bulk in (1e9, 1e8, 3e7):
        point, = ds.stability("vega85", [5.0], changes={"fluid.bulk_modulus": bulk}).points
        yaw = [m for m in point.modes if m.name.startswith("yaw/sideslip")]
        index.append(max(m.articulation_index for m in yaw))
        names.append({m.name for m in point.modes})
    assert index[0] < index[1] < index[2], index
    assert "jack-knife" not in names[0] and "jack-knife" in names[2]


@pytest.mark.slow
def test_no_steady_turn_beyond_the_tyres_grip_is_said_in_one_line():
    with pytest.raises(ds.InputError) as err:
        ds.steady_state("vega85", speed=9.0, radius=8.0)
    msg = str(err.value)
    assert "\n" not in msg and "none found" in msg and "8 m" in msg


def dualsteer(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "dualsteer", *args], capture_output=True, text=True, cwd=cwd)


@pytest.mark.slow
def test_stability_command_writes_the_root_locus(tmp_path):
    out = tmp_path / "st"
    r = dualsteer("stability", "vega85", "--speeds", "1:3:1", "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert "least-damped mode" in r.stdout and "stable over 1-3 m/s" in r.stdout
    for name in ("root_locus.csv", "summary.json", "root_locus.png", "least_damped.png"):
        assert (out / name).exists(), name
    summary = json.loads((out / "summary.json").read_text())
    assert summary["speeds_m_s"] == [1.0, 2.0, 3.0] and summary["critical_speed"] is None


@pytest.mark.parametrize("args, words", [
    (["vega85", "--speeds", "fast"], ["--speeds", "'fast'"]),
    (["vega85", "--speeds", "3:1:1"], ["--speeds", "STOP >= START"]),
    (["vega85", "--speeds", "0"], ["--speeds", "> 0"]),
    (["vega85", "--circle", "-5"], ["--circle", "> 0"]),
    (["no_such.toml"], ["no_such.toml"]),
    # issue 20: an OverflowError, a misleading "no static equilibrium", an ignored --gamma
    (["vega85", "--speeds", "0:1:1e-320"], ["--speeds", "too many values", "at most 2000"]),
    (["vega85", "--speeds", "1:inf:1"], ["--speeds", "must be finite"]),
    (["vega85", "--gamma", "90"], ["--gamma", "|gamma| < 34 deg", "90 deg"]),
    (["vega85", "--circle", "8", "--gamma", "10"], ["--gamma", "not both", "--circle"]),
    (["vega85", "--preload", "-1"], ["--preload", "> 0 [Pa]"]),
    (["vega85", "--front-steer", "100"], ["--front-steer", "+-90 deg"]),
])
def test_stability_bad_input_gets_one_line(tmp_path, root, args, words):
    out = tmp_path / "st"
    r = dualsteer("stability", *args, "--out", str(out), cwd=root)
    assert r.returncode == 2, (r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("dualsteer: error: "), r.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])
    assert not out.exists()


def _bicycle_limit():
    """The Vega 85 made a linear rigid bicycle: the oil nearly rigid (the
    articulation and front steer locked), tyres radially rigid, their lag
    negligible (relaxation 1 mm), no carcass damping, no camber forces, no
    aligning moment, no leakage."""
    base = ds.load_parameters("vega85")
    changes = {"fluid.bulk_modulus": 1e11, "tyre.relaxation_length_x": 0.001, "tyre.relaxation_length_y": 0.001,
               "tyre.vertical_stiffness": 3e7, "tyre.vertical_damping": 3e4, "tyre.contact_width": 1e-5,
               "tyre.carcass_damping_x": 0.0, "tyre.carcass_damping_y": 0.0,
               "pacejka.Mz.a3": base.get("pacejka.Mz.a3") * 1e-6, "pacejka.Mz.a4": base.get("pacejka.Mz.a4") * 1e-6}
    changes.update({f"pacejka.{f}.{c}": 0.0 for f in ("Fy", "Mz") for c in ("a9", "a10", "a11")})
    changes.update({f"cylinders.{c}.leakage": 0.0 for c in ("P1", "P2", "P3", "P4")})
    return base.replace(changes)


def bicycle_matrix(params, speed):
    """The hand-derived linear yaw/sideslip model of a rigid vehicle on two axles
    (the two-body yaw model with the articulation locked): states lateral
    velocity v and yaw rate r, m v' = -(Cf+Cr)/U v - ((a Cf - b Cr)/U + m U) r,
    Iz r' = -(a Cf - b Cr)/U v - (a^2 Cf + b^2 Cr)/U r.  Mass, mass centre and
    yaw inertia from the bodies of the parameter set; axle cornering
    stiffnesses from Pacejka '87 (BCD = a3 sin(a4 atan(a5 Fz)) [N/deg], Fz in
    kN) at the static wheel loads of a rigid vehicle on four equal springs."""
    from dualsteer.runtime.tipping import level_loads
    bodies = sorted({k.split(".")[1] for k in params.model.parameter_keys
                     if k.startswith("bodies.") and k.endswith(".mass")})
    m = np.array([params.get(f"bodies.{b}.mass") for b in bodies])
    cm = np.array([params.get(f"bodies.{b}.cm") for b in bodies])
    g = (m[:, None] * cm).sum(axis=0) / m.sum()
    iz = sum(params.get(f"bodies.{b}.inertia")[2] + mi * ((c[0] - g[0]) ** 2 + (c[1] - g[1]) ** 2)
             for b, mi, c in zip(bodies, m, cm))
    front, rear = params.get("bodies.VFL.cm")[0], params.get("bodies.VBL.cm")[0]
    a, b = front - g[0], g[0] - rear
    loads = level_loads(params)

    def cornering(fz):       # [N/rad]
        f = fz / 1000.0
        return (params.get("pacejka.Fy.a3") * np.sin(params.get("pacejka.Fy.a4")
                * np.arctan(params.get("pacejka.Fy.a5") * f)) * 180.0 / np.pi)

    cf, cr = 2 * cornering(loads["FL"]), 2 * cornering(loads["BL"])
    M, U = m.sum(), speed
    return np.array([[-(cf + cr) / (M * U), -(a * cf - b * cr) / (M * U) - U],
                     [-(a * cf - b * cr) / (iz * U), -(a * a * cf + b * b * cr) / (iz * U)]])


@pytest.mark.slow
@pytest.mark.parametrize("speed", [3.0, 10.0])
def test_bicycle_limit_matches_the_hand_derived_yaw_model(speed):
    """In the linear bicycle-like limit the two yaw/sideslip eigenvalues of the
    full model (two real ones at 3 m/s, a complex pair at 10 m/s) have the sum
    and product of the hand-derived model's within 4 % (measured: 0.8 % and
    0.3 % at 3 m/s, 1.2 % and 2.9 % at 10 m/s)."""
    params = _bicycle_limit()
    A = bicycle_matrix(params, speed)
    modes = ds.modes(ds.linearise(ds.steady_state(params, speed=speed)))
    yaw = [m.eigenvalue for m in modes if m.name.startswith("yaw/sideslip")]
    if len(yaw) == 1:                     # a complex pair is listed once
        yaw = [yaw[0], yaw[0].conjugate()]
    assert len(yaw) == 2, [m.name for m in modes]
    trace, det = sum(yaw).real, (yaw[0] * yaw[1]).real
    assert abs(trace - np.trace(A)) <= 0.04 * abs(np.trace(A)), (trace, np.trace(A))
    assert abs(det - np.linalg.det(A)) <= 0.04 * abs(np.linalg.det(A)), (det, np.linalg.det(A))
    assert all(abs(m.articulation_index) < 0.01 for m in modes if m.name.startswith("yaw/sideslip"))


def test_bad_arguments_of_ds_stability_are_input_errors():
    for kwargs in ({"source": 5}, {"speeds": [0.0, 1.0]}, {"speeds": "x"}, {"speeds": [[1.0]]}, {"speeds": {"a": 1}},
                   {"circle": float("nan")}, {"circle": 8.0, "gamma": 0.1}, {"gamma": "0.1"}, {"gamma": 1.0},
                   {"drive": "middle"}, {"preload": 0.0}, {"backend": "fortran"}, {"changes": [1]},
                   {"changes": {"bodies.V2.mass": -1.0}}):
        with pytest.raises(ds.InputError) as err:
            ds.stability(**{"source": "vega85", "speeds": [1.0], **kwargs})
        assert "\n" not in str(err.value) and "np.float64" not in str(err.value), (kwargs, str(err.value))
