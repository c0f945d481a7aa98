"""Fitting MF 6.1 to rig data (tyres/fit.py, ``dualsteer tyre-fit``): the round
trip (rig data made from a known .tir plus noise, its coefficients recovered
within their intervals), the bundled Vega 85 file against the '87 curves it was
fitted to, and the command's bad input."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from dualsteer.runtime.files.tir import load_tir
from dualsteer.tyres.fit import default_free, evaluate, fit_tyre
from dualsteer.tyres.rig import RigData, load_rig, write_rig
from fuzzing import fuzz_loader

EXAMPLE = Path(__file__).parent / "data" / "mf61_example.tir"
NOISE = {"FX": 10.0, "FY": 10.0, "MZ": 0.5}        # [N], [N], [N m]


def rig_columns(values, seed=1, camber=False):
    """Longitudinal and lateral sweeps at three loads (and cambers), plus noise."""
    rng = np.random.default_rng(seed)
    cambers = (-0.04, 0.0, 0.04) if camber else (0.0,)
    fz = np.repeat([2000.0, 4000.0, 6000.0], 60 * len(cambers))
    one = np.r_[np.linspace(-0.25, 0.25, 30), np.zeros(30)]
    sa = np.tile(one, 3 * len(cambers))
    sl = np.tile(np.r_[np.zeros(30), np.linspace(-0.3, 0.3, 30)], 3 * len(cambers))
    ia = np.tile(np.repeat(cambers, 60), 3)
    cols = {"FZ": fz, "SA": sa, "SL": sl, "IA": ia}
    for c, v in evaluate(values, cols).items():
        cols[c] = v + rng.normal(0.0, NOISE[c], len(fz))
    return cols


def test_a_fit_recovers_the_coefficients_of_a_known_tyre_within_its_intervals():
    """41 pure-slip coefficients of the example file, started 15 % off: each
    estimate within its 95 % interval of the true value (a few may miss at 95 %;
    with this seed none does), intervals small against the values, residuals at
    the noise."""
    truth = load_tir(EXAMPLE).values
    data = RigData(EXAMPLE, rig_columns(truth))
    free = default_free(data)
    assert len(free) == 41 and "RBX1" not in free and "PKY6" not in free
    start = {**truth, **{k: truth[k] * 1.15 + 0.01 for k in free}}
    fit = fit_tyre(data, base=start)
    outside = [k for k in free if abs(fit.values[k] - truth[k]) > fit.interval[k]]
    assert outside == []
    for k in ("PDX1", "PKX1", "PDY1", "PKY1", "QDZ1"):
        assert fit.interval[k] < 0.05 * abs(truth[k]), (k, fit.interval[k])
    for c, rms in fit.rms.items():
        assert 0.8 * NOISE[c] < rms < 1.2 * NOISE[c], (c, rms)


def test_the_bundled_vega85_tyre_matches_the_87_curves():
    """params/vega85.tir (tools/fit_vega85_tyre.py): Fx exactly (MF 6.1 holds the
    '87 longitudinal form), Fy and Mz within 1 % of their peaks (0.75 %, 0.81 %)."""
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
    import dualsteer as ds
    from tools.fit_vega85_tyre import TIR, curves_87
    cols = curves_87(ds.load_parameters("vega85", "tractor_combined"))
    model = evaluate(load_tir(TIR).values, cols)
    for c, tol in (("FX", 1e-9), ("FY", 1e-2), ("MZ", 1e-2)):
        assert np.max(np.abs(model[c] - cols[c])) < tol * np.max(np.abs(cols[c])), c


def dualsteer(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "dualsteer", *args], capture_output=True, text=True, cwd=cwd)


def test_tyre_fit_writes_a_tir_file_that_reads_back(tmp_path):
    truth = load_tir(EXAMPLE).values
    rig = tmp_path / "rig.csv"
    cols = rig_columns(truth, seed=2)
    write_rig(rig, {k: cols[k] for k in ("FZ", "SA", "SL", "IA", "FY")})
    r = dualsteer("tyre-fit", str(rig), "--base", str(EXAMPLE), "--free", "PDY1,PKY1,PKY2,PCY1,PEY1")
    assert r.returncode == 0, r.stderr
    assert "PKY1" in r.stdout and "95 %" in r.stdout
    fitted = load_tir(tmp_path / "rig.tir").values
    assert abs(fitted["PKY1"] - truth["PKY1"]) < 0.02 * abs(truth["PKY1"])
    assert fitted["QDZ1"] == truth["QDZ1"]               # not fitted: the base file's


@pytest.mark.parametrize("content, args, words", [
    ("FZ,SA,SL,FY\n4000,0.1,0,-3000\n", [], ["line 1", "IA", "missing"]),
    ("FZ,SA,SL,IA,FQ\n4000,0.1,0,0,1\n", [], ["line 1", "column 5", "'FQ'"]),
    ("FZ,SA,SL,IA,FY\n4000,abc,0,0,1\n", [], ["line 2", "column 2", "SA", "'abc'"]),
    ("FZ,SA,SL,IA,FY\n-5,0.1,0,0,1\n", [], ["line 2", "FZ", "> 0"]),
    ("FZ,SA,SL,IA,FY\n4000,0.1,0\n", [], ["line 2", "3 cells"]),
    ("FZ,SA,SL,IA,FY\n4000,0.1,0,0,1\n", ["--free", "PKY1,NOPE"], ["--free", "'NOPE'"]),
    ("FZ,SA,SL,IA,FY\n4000,0.1,0,0,1\n", ["--radius", "-1"], ["--radius", "> 0"]),
])
def test_tyre_fit_bad_input_gets_one_line(tmp_path, content, args, words):
    rig = tmp_path / "rig.csv"
    rig.write_text(content)
    r = dualsteer("tyre-fit", str(rig), *args)
    assert r.returncode == 2, (r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("dualsteer: error: "), r.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])
    assert not (tmp_path / "rig.tir").exists()


def test_fuzz_rig_file(tmp_path):
    cols = rig_columns(load_tir(EXAMPLE).values)
    write_rig(tmp_path / "rig.csv", {k: v[:20] for k, v in cols.items()})
    fuzz_loader(lambda folder: load_rig(folder / "rig.csv"), {"rig.csv": (tmp_path / "rig.csv").read_bytes()},
                "rig.csv", name="rig")
