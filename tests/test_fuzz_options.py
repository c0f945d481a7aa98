"""Fuzzing of the option parsers of every command (issue 20): random command
lines of a command's options, its files and odd values are parsed by the
command's parser and checked by its ``prepare`` function, everything the
command checks before its long work (files, options, the output folder); the
result is a usage error, a one-line InputError, or a valid start, and nothing
is written.  No integration runs in the fuzz loop."""
import pytest
from fuzzing import fuzz_options

OUT = ["{tmp}/out", "{tmp}/afile/sub", "{tmp}", "{tmp}/afile"]
NUMBERS = ["1", "0.5", "1e-3", "-1", "0", "nan", "inf", "1e400"]


@pytest.fixture(scope="module")
def f(toy_calibration, root):
    """The files the command lines name."""
    t = toy_calibration
    sensors = t / "sensors.toml"
    sensors.write_text('[sensors.angle]\nchannels = ["theta"]\nnoise = 0.001\nrate = 50.0\n')
    tight = t / "tight.toml"
    tight.write_text(f'model = "tractor"\nparams = "{(root / "params" / "vega85.toml").as_posix()}"\n'
                     'duration = 5.0\n[path]\nsegments = [{ kind = "arc", radius = 1.2, angle = 3.0 }]\n'
                     '[speed]\nset = 1.0\n[driver]\nmode = "front"\n')
    toy_path = t / "toy_path.toml"      # a path for a model that cannot drive one
    toy_path.write_text('model = "toy"\nduration = 5.0\n[path]\nsegments = [{ kind = "line", length = 5.0 }]\n'
                        '[speed]\nset = 1.0\n')
    steep_params = t / "steep_params.toml"     # a 45 deg plane: steeper than the drive-force limit holds
    steep_params.write_text(f'extends = "{(root / "params" / "vega85.toml").as_posix()}"\n[terrain]\n'
                            'slope = 0.7854\nslope_heading = 0.0\n')
    steep = t / "steep.toml"
    steep.write_text('model = "tractor_terrain"\nparams = "steep_params.toml"\nduration = 5.0\n[path]\n'
                     'segments = [{ kind = "line", length = 5.0 }]\n[speed]\nset = 1.0\n')
    study = t / "headland.toml"
    study.write_text('spacing = 2.5\nspeed = 1.0\nmodes = ["both"]\npatterns = ["U"]\n[implement]\nlength = 1.0\n'
                     'width = 1.2\n')
    return {"tight": str(tight), "study": str(study), "toy_path": str(toy_path), "steep": str(steep),
            "calib": str(t / "calib.toml"), "scenario": str(t / "lift.toml"),
            "run": str(t / "run"),
            "data": str(t / "data"), "csv": str(t / "data" / "measured.csv"), "sensors": str(sensors),
            "sweep": str(root / "studies" / "examples" / "toy_bore_flow.toml"),
            "toy": str(root / "params" / "toy.toml"), "vega85": str(root / "params" / "vega85.toml"),
            "rig": str(root / "tyres" / "examples" / "vega85_87_rig.csv"), "tir": str(root / "params" / "vega85.tir")}


def _lines(name, f):
    """(positionals, options) of each command."""
    scenarios = [f["scenario"], "toy_lift", f["calib"], "headland_closed_loop", f["tight"], f["toy_path"], f["steep"]]
    keys = ["bodies.V2.mass", "cylinders.P1.friction+cylinders.P2.friction", "bodies.V2.cm[0]", "bodies.V2.mas"]
    return {
        "simulate": ([scenarios], {"--params": [f["toy"], "toy", f["vega85"]], "--backend": ["numba", "casadi"],
                                   "--out": OUT + [f["data"], f["run"]], "--force": None, "--max-wall-time": NUMBERS,
                                   "--min-step-ratio": NUMBERS, "--no-plots": None, "--quiet": None}),
        "sensitivity": ([scenarios], {"--wrt": keys, "--params": [f["toy"], "toy"], "--out": OUT + [f["data"]],
                                      "--channels": ["theta", "p_boom_A", "nosuch"], "--no-plots": None,
                                      "--force": None}),
        "identifiability": ([scenarios, scenarios], {"--wrt": keys, "--sensors": [f["sensors"], f["calib"]],
                                                     "--params": [f["toy"]], "--max-relative": NUMBERS,
                                                     "--out": ["{tmp}/r.md", "{tmp}/afile/r.md", f["scenario"]]}),
        "measure": ([[f["run"], f["data"]]], {"--sensors": [f["sensors"], f["calib"]],
                                              "--out": OUT + [f["run"], f["data"]], "--force": None}),
        "calibrate": ([[f["calib"], f["scenario"], f["data"]]], {"--out": OUT + [f["data"]], "--quiet": None,
                                                                  "--force": None,
                                                                  "--coverage": ["1", "0", "x", "1000000"]}),
        "sweep": ([[f["sweep"], f["calib"]]], {"--out": OUT + [f["run"]], "--scheduler": ["tcp://127.0.0.1:8786",
                                                                                         "tls://127.0.0.1:8786"],
                                               "--tls-ca-file": [f["csv"]], "--tls-cert": [f["csv"]],
                                               "--tls-key": [f["csv"]], "--workers": ["1", "2", "0", "1000000"],
                                               "--resume": None, "--no-plots": None, "--quiet": None}),
        "stability": ([["vega85", f["vega85"], f["toy"], "figure8"]],
                      {"--speeds": ["1", "0.5:10:0.5", "0:1:1e-320", "1:inf:1"], "--circle": NUMBERS + ["8"],
                       "--gamma": NUMBERS + ["10", "90"], "--front-steer": NUMBERS, "--drive": ["front", "all"],
                       "--preload": NUMBERS + ["5e6"], "--out": OUT, "--force": None}),
        "turning": ([["vega85", f["vega85"], f["toy"]]], {"--modes": ["both", "front,articulation", "rear", ""],
                                                          "--speed": NUMBERS + ["2", "3"],
                                                          "--backend": ["numba", "casadi"], "--out": OUT,
                                                          "--force": None}),
        "headland": ([[f["study"], f["scenario"], f["vega85"], "nosuch.toml"]],
                     {"--workers": ["1", "2", "0", "65", "x"], "--out": OUT + [f["run"]], "--force": None,
                      "--no-plots": None}),
        "tipover": ([["vega85", f["vega85"], f["toy"]]], {"--gamma": ["0", "-30:30:10", "40", "0:1:1e-320"],
                                                          "--grip": NUMBERS + ["4"], "--out": OUT, "--force": None}),
        "tyre-fit": ([[f["rig"], f["csv"], f["tir"]]], {"--out": ["{tmp}/t.tir", "{tmp}", "{tmp}/afile/t.tir",
                                                                  f["rig"]],
                                                         "--base": [f["tir"], f["vega85"], f["rig"]],
                                                         "--radius": NUMBERS, "--free": ["PKY1", "PKY1,NOPE", ""]}),
        "plot": ([[f["run"], f["data"]], [f["run"]]], {"--channels": ["theta", "nosuch"], "--out": OUT}),
        "describe": ([["toy", "tractor", "nosuch", "", f["toy"]]],
                     {"--out": ["{tmp}/e.md", "{tmp}/afile/e.md", "{tmp}", "{tmp}/afile", f["toy"]],
                      "--sparsity": ["{tmp}/s.png", "{tmp}/s.txt", "{tmp}/afile/s.png", "{tmp}"],
                      "--check": ["{tmp}/afile", "{tmp}/none.md", "{tmp}"]}),
        "animate": ([[f["run"], f["data"]]], {"-o": ["{tmp}/a.html", "{tmp}/a.gif"], "--fps": NUMBERS,
                                              "--start": NUMBERS, "--end": NUMBERS, "--width": ["800", "-1"],
                                              "--height": ["600", "0"]}),
    }[name]


REQUIRED = {"sensitivity": ("--wrt",), "identifiability": ("--wrt",), "animate": ("-o",)}


def _prepare(name):
    import importlib

    from dualsteer.cli import COMMANDS
    return importlib.import_module(COMMANDS[name][0]).prepare


@pytest.mark.parametrize("name", ["simulate", "sensitivity", "identifiability", "measure", "calibrate", "sweep",
                                  "stability", "tipover", "turning", "headland", "tyre-fit", "plot",
                                  "animate", "describe"])
def test_fuzz_options(name, f):
    fuzz_options(name, _prepare(name), *_lines(name, f), REQUIRED.get(name, ()))
