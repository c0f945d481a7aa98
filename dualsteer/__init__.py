"""dualsteer: simulate and calibrate articulated, dual-steering vehicles.

The three-line path::

    import dualsteer as ds
    run = ds.simulate("figure8")      # a bundled scenario by name, or a scenario file
    run.plot()                        # the standard figures (inline in Jupyter)

Public API (everything else is an implementation detail of a stage):

* :func:`simulate` - run a scenario -> :class:`~dualsteer.runtime.simulation.Result`
  (``.plot()``, ``.animate()``, ``.write(folder)``, ``.channel(name)``, ``.to_dataframe()``).
* :func:`load_scenario`, :func:`load_parameters` - read and validate a scenario or a
  parameter file (a path, or the name of a bundled file: ``"figure8"``, ``"vega85"``).
* :func:`load_run` - read back a run folder written by ``dualsteer simulate`` or ``Result.write``.
* :class:`Model` - a generated model (state, parameter, input and output names and units).
* :mod:`plots` - the figures, for one run or several overlaid.
* :func:`data_path` - where a bundled parameter set or scenario lies.
* :func:`sweep` - a parameter sweep or Monte Carlo study on Dask from a sweep file ->
  :class:`~dualsteer.studies.sweep.engine.SweepResult` (``.runs`` table, ``.series()``,
  ``.influence``, ``.figures()``); see docs/sweeps.md.
* :class:`InputError` - every rejection of bad input (one line naming file, key and what is allowed).
* :func:`sensitivity` - forward sensitivities (IDAS) of every channel to named parameters
  -> :class:`~dualsteer.calibration.sensitivities.Sensitivity` (``.channel(name, key)``, ``.write()``, ``.plot()``).
* :func:`identifiability` - Fisher information of candidate parameters for scenarios and a sensor set:
  rank, condition, expected intervals, correlations, what cannot be told apart (``.report()``).
* :func:`measure`, :func:`load_sensors` - synthetic measurements of a run by a sensor set.
* :func:`load_measurement` - a measured CSV or MDF4 file (with a mapping table).
* :func:`calibrate` - fit parameters to measured data (a calib.toml) -> :class:`Fit`
  (``.table()``, ``.parameters()``, ``.plot()``, ``.write(folder)``); :func:`load_calibration`.
* :func:`stability` - root locus against speed (straight running or on a circle): named modes,
  least damping, critical speed -> :class:`~dualsteer.studies.stability.locus.StabilityResult`;
  see docs/stability.md.
* :func:`steady_state` - a steady motion (straight running, steady turn) of the tractor;
  :func:`linearise` - the linear model about it; :func:`modes` - its eigenvalues and named modes.
* :func:`tipover` - the quasi-static side-slope limit against the articulation angle ->
  :class:`~dualsteer.studies.tipover.TipoverResult`; see docs/terrain.md.
* :func:`export_fmu` - a model and parameter set as an FMI 2.0 co-simulation FMU (C inside,
  no Python) -> :class:`~dualsteer.export.fmu.ExportedFmu`; see docs/fmu.md.
* :func:`load_tir` - an MF 6.1 ``.tir`` property file, converted to SI ->
  :class:`~dualsteer.runtime.files.tir.TyreProperties` (``.values``, ``.parameters()``).
* :func:`load_rig` - force-slip rig data (CSV) -> :class:`~dualsteer.tyres.rig.RigData`;
  :func:`fit_tyre` - MF 6.1 coefficients fitted to it with 95 % intervals ->
  :class:`~dualsteer.tyres.fit.TyreFit` (``.values``, ``.table()``); :func:`write_tir` - a ``.tir``
  file of such values; see docs/tyres.md.
* :func:`headland` - the narrowest headland per steering mode and turn pattern from a study file ->
  :class:`~dualsteer.driving.headland_study.HeadlandStudy` (``.rows()``, ``.text()``, ``.write(folder)``);
  see docs/driving.md.
* :func:`estimate` - an extended Kalman filter on the model over a measured file (an estimation
  file) -> :class:`~dualsteer.estimation.run.Estimate` (``.channel(name)``, ``.sd(name)``,
  ``.write(folder, truth=...)``): every state and output with its sd, the tip-over warning;
  see docs/estimation.md.
* :func:`explore` - the Jupyter app of a scenario: sliders for parameters and inputs, each change
  re-runs it and redraws the figures and the 3D view; pinned runs overlaid; a variant saved as an
  ``extends`` file with its run folder -> :class:`~dualsteer.explore.app.ExploreApp`; see
  docs/visualisation.md.

The stages are subpackages: :mod:`dualsteer.derive` (SymPy; regenerates
:mod:`dualsteer.generated`), :mod:`dualsteer.runtime` (loads the generated code,
integrates, writes; never imports SymPy), :mod:`dualsteer.calibration`
(measured data, sensitivities, identifiability, fits), :mod:`dualsteer.studies`
(sweeps on Dask, stability, tip-over), :mod:`dualsteer.export` (FMUs) and
:mod:`dualsteer.tyres` (tyre fits, ``.tir`` files), all building
on the runtime.  Attributes are imported on first use,
so ``import dualsteer`` itself is cheap.
"""
from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING


def _version() -> str:
    """The installed distribution's version (read on first use of ``__version__``:
    importlib.metadata costs about 30 ms of every command's start)."""
    from importlib import metadata
    try:
        return metadata.version("dualsteer")
    except metadata.PackageNotFoundError:     # a source tree that is not installed
        return "0+unknown"

# public name -> (module, attribute in it; None: the module itself)
_API = {
    "simulate": ("dualsteer.driving.run", "simulate"),
    "load_scenario": ("dualsteer.runtime.files.scenario", "load_scenario"),
    "load_parameters": ("dualsteer.runtime.files.params", "load_parameters"),
    "load_run": ("dualsteer.runtime.files.run", "load_run"),
    "Model": ("dualsteer.runtime.model", "Model"),
    "plots": ("dualsteer.runtime.viewing.plots", None),
    "data_path": ("dualsteer.runtime.files.data", "data_path"),
    "InputError": ("dualsteer.runtime.errors", "InputError"),
    "sweep": ("dualsteer.studies.sweep.engine", "sweep"),
    "sensitivity": ("dualsteer.calibration.sensitivities", "sensitivity"),
    "identifiability": ("dualsteer.calibration.identifiability", "identifiability"),
    "measure": ("dualsteer.calibration.sensors", "measure"),
    "load_sensors": ("dualsteer.calibration.sensors", "load_sensors"),
    "load_measurement": ("dualsteer.calibration.data", "load_measurement"),
    "calibrate": ("dualsteer.calibration.fit", "calibrate"),
    "load_calibration": ("dualsteer.calibration.config", "load_calibration"),
    "Fit": ("dualsteer.calibration.fit", "Fit"),
    "stability": ("dualsteer.studies.stability.locus", "stability"),
    "steady_state": ("dualsteer.studies.stability.steady", "steady_state"),
    "linearise": ("dualsteer.studies.stability.linearise", "linearise"),
    "modes": ("dualsteer.studies.stability.modes", "modes"),
    "tipover": ("dualsteer.studies.tipover", "tipover"),
    "export_fmu": ("dualsteer.export.fmu", "export_fmu"),
    "load_tir": ("dualsteer.runtime.files.tir", "load_tir"),
    "load_rig": ("dualsteer.tyres.rig", "load_rig"),
    "fit_tyre": ("dualsteer.tyres.fit", "fit_tyre"),
    "write_tir": ("dualsteer.tyres.tir_writer", "write_tir"),
    "headland": ("dualsteer.driving.headland_study", "headland"),
    "estimate": ("dualsteer.estimation.run", "estimate"),
    "explore": ("dualsteer.explore", "explore"),
}

if TYPE_CHECKING:     # what type checkers see (tools/typecheck.py, tests/test_typecheck.py); at run time: _API
    __version__: str
    import dualsteer.runtime.viewing.plots as plots  # noqa: F401 (the public name ds.plots)
    from dualsteer.calibration.config import load_calibration as load_calibration
    from dualsteer.calibration.data import load_measurement as load_measurement
    from dualsteer.calibration.fit import Fit as Fit
    from dualsteer.calibration.fit import calibrate as calibrate
    from dualsteer.calibration.identifiability import identifiability as identifiability
    from dualsteer.calibration.sensitivities import sensitivity as sensitivity
    from dualsteer.calibration.sensors import load_sensors as load_sensors
    from dualsteer.calibration.sensors import measure as measure
    from dualsteer.driving.headland_study import headland as headland
    from dualsteer.driving.run import simulate as simulate
    from dualsteer.estimation.run import estimate as estimate
    from dualsteer.explore import explore as explore
    from dualsteer.export.fmu import export_fmu as export_fmu
    from dualsteer.runtime.errors import InputError as InputError
    from dualsteer.runtime.files.data import data_path as data_path
    from dualsteer.runtime.files.params import load_parameters as load_parameters
    from dualsteer.runtime.files.run import load_run as load_run
    from dualsteer.runtime.files.scenario import load_scenario as load_scenario
    from dualsteer.runtime.files.tir import load_tir as load_tir
    from dualsteer.runtime.model import Model as Model
    from dualsteer.studies.stability.linearise import linearise as linearise
    from dualsteer.studies.stability.locus import stability as stability
    from dualsteer.studies.stability.modes import modes as modes
    from dualsteer.studies.stability.steady import steady_state as steady_state
    from dualsteer.studies.sweep.engine import sweep as sweep
    from dualsteer.studies.tipover import tipover as tipover
    from dualsteer.tyres.fit import fit_tyre as fit_tyre
    from dualsteer.tyres.rig import load_rig as load_rig
    from dualsteer.tyres.tir_writer import write_tir as write_tir

__all__ = sorted(_API) + ["__version__"]


def __getattr__(name: str):
    if name == "__version__":
        globals()[name] = version = _version()
        return version
    try:
        module, attr = _API[name]
    except KeyError:
        raise AttributeError(f"module 'dualsteer' has no attribute {name!r}") from None
    value = import_module(module)
    if attr is not None:
        value = getattr(value, attr)
    globals()[name] = value
    return value


def __dir__():
    return __all__
