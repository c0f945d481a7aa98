"""The public API used as the README and docs/ use it, for the type check (tools/typecheck.py,
`make check`; mypy reads it, pytest does not run it): a change of a public signature or
return type that breaks these uses fails `make check`."""
from __future__ import annotations

from pathlib import Path

import numpy as np

import dualsteer as ds


def three_line_path(out: Path) -> Path:
    run: ds.runtime.simulation.Result = ds.simulate("figure8", backend="casadi", label="figure8")
    gamma: np.ndarray = run.channel("gamma")
    assert len(gamma) == len(run.t) and run.complete
    figures = run.plot(["gamma"])
    figures.save(out / "figures")
    return run.write(out / "run", plots=False)


def files(folder: Path) -> None:
    scenario = ds.load_scenario("figure8")
    params = ds.load_parameters("vega85")
    model: ds.Model = ds.Model.load(scenario.model)
    run = ds.load_run(folder)
    ds.plots.figures([run], ["gamma"]).save(folder)
    path: Path = ds.data_path("vega85")
    assert params.path is None or path.exists() and model.n > 0
    described = ds.Model("tractor").describe()
    markdown: str = described.to_markdown()
    png: bytes = described.sparsity_png()
    assert markdown and png and described.sparsity.shape == (model.n, model.n)
    try:
        ds.load_scenario(folder / "missing.toml")
    except ds.InputError as exc:
        print(exc)
