"""Solving a generated model (``dualsteer.runtime.solvers``): the two backends
(numba + SUNDIALS IDA, CasADi + IDAS on compiled C), consistent initial
conditions and the integration with its solver-effort budget."""
from dualsteer._exports import lazy_exports

_API = {
    "backend": ".backends", "NumbaBackend": ".backends", "CasadiBackend": ".backends",
    "integrate_ida": ".integrate", "integrate_idas": ".integrate", "Trajectory": ".integrate",
    "InitialConditionError": ".initial", "settle_system": (".initial", "_settle_system"),
    "c_compiler": (".casadi_c", "compiler"),
}
__getattr__, __dir__ = lazy_exports(__name__, _API)
__all__ = sorted(_API)
