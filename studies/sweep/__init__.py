"""Parameter sweeps and Monte Carlo on Dask (``dualsteer.studies.sweep``).

A sweep file (TOML) names a parameter set, one or more scenarios, what to vary
(grid, list, Latin hypercube or Sobol samples within bounds, or samples from a
fit's covariance), the scalar results to keep per run and the channels to keep
as time series.  The stages, each a small module:

* :mod:`.spec` - read and validate the sweep file (every rejection one line).
* :mod:`.fitfile` - read a calibration's ``fit.json`` (estimates and covariance).
* :mod:`.design` - the runs: design points x scenarios.
* :mod:`.metrics` - the scalar results of one run (built-in metrics, channel statistics).
* :mod:`.runner` - what a Dask worker does: load the model once, run batches of runs.
* :mod:`.store` - the output folder: Parquet rows and series as runs finish, resume.
* :mod:`.cluster` - where it runs: a local cluster deaf to the terminal's Ctrl-C, or a
  scheduler by address (checked first; plain or TLS), closed in bounded time.
* :mod:`.engine` - the client: batches in flight, progress, interruption.
* :mod:`.analysis`, :mod:`.figures` - influence ranking and summary figures at the end.
* :mod:`.cli` - ``dualsteer sweep``.
"""
from dualsteer._exports import lazy_exports

_API = {
    "sweep": ".engine", "SweepResult": ".engine", "open_sweep": ".engine", "connect": ".cluster",
    "probe_scheduler": ".cluster",
    "load_sweep": ".spec", "sweep_from_table": ".spec", "SweepSpec": ".spec", "SweepError": ".spec",
    "build_design": ".design",
    "SweepTable": ".spec", "FitJsonTable": ".fitfile",
}
__getattr__, __dir__ = lazy_exports(__name__, _API)
__all__ = sorted(_API)
