"""Terrain (model tractor_terrain): level terrain runs as the flat model, the
side-slope and bump scenarios run on both backends and agree, the tip-over
margin of a run, and a run that tips stops and says so."""
import functools
import json
import math
import subprocess
import sys

import numpy as np
import pytest

import dualsteer as ds

CHANNELS = ("V1_x", "V1_y", "V1_yaw", "gamma", "FL.Fz", "BL.Fz", "BR.Fz")


def _runs_alike(a, b, tol):
    assert a.complete and b.complete
    assert np.allclose(a.t, b.t)
    for name in CHANNELS:
        x, y = a.channel(name), b.channel(name)
        scale = max(np.max(np.abs(x)), 1.0)
        assert np.max(np.abs(x - y)) <= tol * scale, (name, np.max(np.abs(x - y)))


@pytest.mark.slow
def test_flat_ground_stays_the_default_model():
    """tractor has no ground parameters; tractor_terrain with level terrain (the
    defaults of vega85.toml) has the same residual and iteration matrix as tractor
    (to rounding) along the first 2 s of headland_turn, and runs it alike (the
    two runs part at rounding level only: 1e-6 of each channel)."""
    from dualsteer.runtime.solvers.backends import backend
    assert not [k for k in ds.Model.load("tractor").parameter_keys if k.startswith("terrain.")]
    assert _table("headland_turn")["model"] == "tractor"
    flat = ds.simulate(ds.load_scenario({**_table("headland_turn"), "duration": 2.0}))
    level = ds.simulate(ds.load_scenario({**_table("headland_turn"), "duration": 2.0,
                                          "model": "tractor_terrain"}))
    assert flat.model.state_names == level.model.state_names
    bf, bl = backend(flat.model, "numba"), backend(level.model, "numba")
    pf, pl = flat.params.vector(), level.params.vector()
    u = np.zeros(len(flat.model.input_names))
    for k in range(0, len(flat.t), 8):
        t, y, yp = flat.t[k], flat.y[k], flat.yp[k]
        rf, rl = bf.residual(t, y, yp, pf, u), bl.residual(t, y, yp, pl, u)
        assert np.allclose(rf, rl, rtol=1e-12, atol=1e-9 * np.max(np.abs(rf)))
        jf, jl = bf.iteration_matrix(t, y, yp, pf, u, 50.0), bl.iteration_matrix(t, y, yp, pl, u, 50.0)
        assert np.allclose(jf, jl, rtol=1e-12, atol=1e-9 * np.max(np.abs(jf)))
    _runs_alike(flat, level, 1e-6)


def _table(name):
    import tomllib
    path = ds.data_path(name)
    table = tomllib.loads(path.read_text())
    table["params"] = str((path.parent / table["params"]).resolve())
    return table


@functools.cache
def both_backends(name):
    """The bundled scenario ``name`` on numba (IDA) and on CasADi (IDAS), run once."""
    return ds.simulate(name), ds.simulate(name, backend="casadi")


@pytest.mark.slow
@pytest.mark.parametrize("name", ["side_slope_turn", "bump"])
def test_terrain_scenarios_agree_on_both_backends(name):
    numba, casadi = both_backends(name)
    assert numba.complete and casadi.complete
    for name_ in CHANNELS:           # IDA and IDAS, both at rtol 1e-5: within 1 % of each channel's range
        x, y = numba.channel(name_), casadi.channel(name_)
        assert np.max(np.abs(x - y)) <= 0.01 * max(np.ptp(x), 1e-3), name_
    a, b = numba.tip_over, casadi.tip_over
    assert a["wheel_lift"]["wheels"] == b["wheel_lift"]["wheels"]
    assert abs(a["wheel_lift"]["time"] - b["wheel_lift"]["time"]) <= 0.05
    assert a["tipped"] is None and b["tipped"] is None


@pytest.mark.slow
def test_side_slope_start_lies_on_the_slope():
    """On the 15 deg slope rising to +y the tractor starts rolled 15 deg left side
    up (plus the tyres' deflection), the downhill wheels carry more than the uphill ones."""
    run, _ = both_backends("side_slope_turn")
    assert abs(math.degrees(run.channel("V1_roll")[0]) - 15.0) < 1.0
    assert run.channel("FR.Fz")[0] > 1.2 * run.channel("FL.Fz")[0]
    assert run.channel("BR.Fz")[0] > 1.2 * run.channel("BL.Fz")[0]


@pytest.mark.slow
def test_bump_lifts_the_wheels_under_it():
    """Over the 0.1 m bump in the left wheels' track the front left wheel rises
    by about the bump's height, and the tip-over margin names the lightly loaded
    diagonal wheel that unloads (rear left, when the front left climbs)."""
    run, _ = both_backends("bump")
    z = run.channel("VFL.z")
    assert 0.08 < z.max() - z[0] < 0.13
    margin = run.tip_over
    assert margin["smallest_normalised_wheel_load"] < 0.5
    assert 1.0 < margin["wheel_lift"]["time"] < 2.0


def _steep(root, tmp_path, slope_deg):
    """A standing start dropped onto a ``slope_deg`` side slope (not settled),
    tyres with four times their grip (so that they hold instead of sliding)."""
    base = ds.load_parameters("vega85_side_slope", model="tractor_terrain")
    grip = "\n".join(f"[pacejka.{f}]\na1 = {4 * base.get(f'pacejka.{f}.a1')!r}\n"
                     f"a2 = {4 * base.get(f'pacejka.{f}.a2')!r}" for f in ("Fx", "Fy"))
    params = tmp_path / f"steep{slope_deg:g}.toml"
    params.write_text(f'extends = "{root}/params/vega85_side_slope.toml"\n{grip}\n'
                      f"[terrain]\nslope = {math.radians(slope_deg)!r}\n")
    scen = tmp_path / f"steep{slope_deg:g}_run.toml"
    scen.write_text(f'name = "steep"\nmodel = "tractor_terrain"\nparams = "{params}"\n'
                    "duration = 3.0\noutput_rate = 20.0\n[initial]\nspeed = 0.0\nsettle = false\n"
                    "[solver]\nmax_step = 0.02\n")
    return scen


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["numba", "casadi"])
def test_a_run_that_tips_stops_and_says_so(root, tmp_path, backend):
    """Dropped onto a 50 deg side slope (the static limit is 46.9 deg) the tractor
    tips: the run stops there, marked, and the command says so (exit 1); on 40 deg
    it stands."""
    stands = ds.simulate(_steep(root, tmp_path, 40.0), backend=backend)
    assert stands.complete and stands.tip_over["tipped"] is None
    out = tmp_path / "tips"
    r = subprocess.run([sys.executable, "-m", "dualsteer", "simulate", str(_steep(root, tmp_path, 50.0)),
                        "--out", str(out), "--quiet", "--no-plots", "--backend", backend],
                       capture_output=True, text=True)
    assert r.returncode == 1, r.stderr
    assert "Traceback" not in r.stderr
    assert "tipped over at t = " in r.stderr and "wheels FL and BL lifted" in r.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "incomplete"
    tipped = summary["tip_over"]["tipped"]
    assert 0.0 < tipped["time"] < 3.0
    assert summary["failure"]["cause"] == tipped["message"]


@pytest.mark.slow
def test_both_backends_stop_at_the_tip_over_at_the_same_time(root, tmp_path):
    """On the 50 deg slope IDA and IDAS stop the run at the tip-over within one
    output interval of each other (the event is located between output times,
    on each backend by re-integrating the interval: they agree far closer); the
    run's last point is the tip-over, the point before it is not tipped."""
    scen = _steep(root, tmp_path, 50.0)
    runs = [ds.simulate(scen, backend=b) for b in ("numba", "casadi")]
    interval = 1.0 / ds.load_scenario(scen).output_rate
    times = []
    for r in runs:
        assert not r.complete and r.failure["kind"] == "event" and r.failure["event"] == "tip-over"
        assert r.tip_over["tipped"]["time"] == r.t[-1] == r.failure["time"]
        assert r.failure["cause"] == r.tip_over["tipped"]["message"]
        assert r.t[-1] - r.t[-2] <= interval + 1e-12               # the located point after the last output time
        times.append(r.t[-1])
    assert abs(times[0] - times[1]) < interval
    assert abs(times[0] - times[1]) < 0.01 * interval             # located, not just bracketed


def test_a_slope_beyond_80_degrees_is_refused(tmp_path, root):
    bad = tmp_path / "cliff.toml"
    bad.write_text(f'extends = "{root}/params/vega85.toml"\n[terrain]\nslope = 1.6\n')
    with pytest.raises(ds.InputError) as err:
        ds.load_parameters(bad, model="tractor_terrain")
    msg = str(err.value)
    assert "\n" not in msg and "cliff.toml" in msg and "'terrain.slope'" in msg and "1.6" in msg


@pytest.mark.slow
def test_a_settled_start_beyond_the_limit_is_refused_in_one_line(root, tmp_path):
    scen = _steep(root, tmp_path, 50.0)
    scen.write_text(scen.read_text().replace("settle = false", "settle = true"))
    r = subprocess.run([sys.executable, "-m", "dualsteer", "simulate", str(scen), "--out", str(tmp_path / "no"),
                        "--quiet", "--no-plots"], capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    lines = [line for line in r.stderr.strip().splitlines() if not line.startswith("compiling ")]   # first use
    assert len(lines) == 1 and lines[0].startswith("dualsteer: error: initial conditions: ")
    assert "terrain.slope 50.0 deg" in lines[0] and "dualsteer tipover" in lines[0]
    assert not (tmp_path / "no").exists()
