"""Export a generated model as an FMI 2.0 co-simulation FMU that runs without
Python (``dualsteer.export``; docs/fmu.md).

* :func:`export_fmu` - model + parameter set -> ``NAME.fmu``: CasADi-generated C
  of the residual, iteration matrix and outputs, a BDF integrator and the
  consistent initialisation in C (``export/c``), compiled with the system C
  compiler for linux-x86_64, sources included.
* :class:`ExportError` - bad input to the export (one line naming the option).

Builds on the runtime one way (its public API: models, parameter sets, errors);
never imports SymPy or derive.
"""
from dualsteer._exports import lazy_exports

_API = {"export_fmu": ".fmu", "ExportError": ".fmu", "FmuVariables": ".variables"}
__getattr__, __dir__ = lazy_exports(__name__, _API)
__all__ = sorted(_API)
