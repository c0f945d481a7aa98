"""One import name: the stage folders install as `dualsteer.*` (regular and
editable installs), nothing else goes top-level, and bundled data works from a
wheel without the repository."""
import importlib.util
import os
import shutil
import subprocess
import sys
import textwrap
import tomllib
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
CONFIG = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]


def _folder(package: str) -> Path:
    """The repository folder a package name maps to (setuptools' package-dir rule)."""
    parts = package.split(".")
    for k in range(len(parts), 0, -1):
        head = ".".join(parts[:k])
        if head in CONFIG["package-dir"]:
            return ROOT / CONFIG["package-dir"][head] / Path(*parts[k:])
    raise KeyError(package)


def _setup():
    spec = importlib.util.spec_from_file_location("dualsteer_setup", ROOT / "setup.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_package_folder_is_packaged():
    from dualsteer import generated
    packages = _setup().packages()
    assert {f"dualsteer.generated.{name}" for name in generated.MODELS} <= set(packages)
    assert {"dualsteer.runtime.viewing", "dualsteer.runtime.viewing.assets", "dualsteer.derive.emit"} <= set(packages)
    for package in packages:
        assert _folder(package).is_dir() and any(_folder(package).iterdir()), package


def test_a_new_model_folder_is_packaged_without_editing_pyproject(tmp_path):
    root = tmp_path / "repo"
    root.mkdir()
    shutil.copy(ROOT / "pyproject.toml", root)
    for folder in CONFIG["package-dir"].values():
        shutil.copytree(ROOT / folder, root / folder, ignore=shutil.ignore_patterns("__pycache__", "*.so", "*.o"))
    before = _setup().packages(root)
    shutil.copytree(root / "generated" / "toy", root / "generated" / "toy_copy")
    assert set(_setup().packages(root)) - set(before) == {"dualsteer.generated.toy_copy"}


def test_the_editable_install_maps_the_repository_folders():
    import dualsteer.derive
    import dualsteer.runtime
    assert Path(dualsteer.runtime.__file__).parent == ROOT / "runtime"
    assert Path(dualsteer.derive.__file__).parent == ROOT / "derive"


THREE_LINES = textwrap.dedent("""
    import dualsteer as ds
    run = ds.simulate("figure8")
    figures = run.plot()
    assert run.complete and run.t[-1] == 25.0, run.summary()
    assert {"trajectory", "angles", "pressures"} <= set(figures), figures
    assert abs(run.channel("gamma")).max() > 0.3
    print("three lines ok", ds.data_path("vega85.toml"))
""")


@pytest.mark.slow
def test_a_wheel_installs_alone_and_runs_the_three_lines(tmp_path):
    dist = tmp_path / "dist"
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet", "-w", str(dist),
                        str(ROOT)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    wheel = next(dist.glob("dualsteer-*.whl"))
    with zipfile.ZipFile(wheel) as zf:
        names = zf.namelist()
    top = {n.split("/")[0] for n in names if not n.split("/")[0].endswith((".dist-info", ".data"))}
    assert top == {"dualsteer"}
    from dualsteer import generated
    for needed in ("dualsteer/params/vega85.toml", "dualsteer/scenarios/figure8.toml",
                   "dualsteer/runtime/viewing/assets/three.min.js", "dualsteer/export/c/fmu.c",
                   "dualsteer/export/c/fmi2/fmi2Functions.h", "dualsteer/export/c/fmi2/LICENSE.txt",
                   *(f"dualsteer/generated/{m}/{f}" for m in generated.MODELS
                     for f in ("manifest.json", "equations.json", "numba_model.py", "casadi_model.py"))):
        assert needed in names, needed

    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    py = venv / "bin" / "python"
    r = subprocess.run([str(py), "-m", "pip", "install", "--quiet", str(wheel)], capture_output=True,
                       text=True, timeout=1200)
    assert r.returncode == 0, r.stderr[-3000:]
    away = tmp_path / "elsewhere"
    away.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["MPLBACKEND"] = "Agg"
    r = subprocess.run([str(py), "-c", THREE_LINES], cwd=away, capture_output=True, text=True,
                       timeout=1200, env=env)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "three lines ok" in r.stdout and str(venv) in r.stdout
    for name in ("derive", "runtime", "generated", "params", "scenarios"):
        r = subprocess.run([str(py), "-c", f"import {name}"], cwd=away, capture_output=True, text=True,
                           env=env)
        assert r.returncode != 0 and "ModuleNotFoundError" in r.stderr, name
    r = subprocess.run([str(venv / "bin" / "dualsteer"), "simulate", "toy_lift", "--quiet", "--no-plots",
                        "--out", str(away / "toy")], cwd=away, capture_output=True, text=True, env=env,
                       timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    assert (away / "toy" / "trajectory.csv").is_file()
    r = subprocess.run([str(venv / "bin" / "dualsteer"), "describe", "toy"], cwd=away, capture_output=True,
                       text=True, env=env, timeout=600)          # what derive recorded, without the repository
    assert r.returncode == 0 and "# The equations of model `toy`" in r.stdout, r.stderr[-3000:]
