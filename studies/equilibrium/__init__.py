"""Static and steady equilibria shared by the stability and tip-over studies
(``dualsteer.studies.equilibrium``): a damped least-squares Newton
(:mod:`.newton`) and the parameter set or scenario a study starts from
(:mod:`.source`)."""
from dualsteer._exports import lazy_exports

_API = {
    "gauss_newton": ".newton", "NotConverged": ".newton",
    "resolve_parameters": ".source", "as_parameters": (".source", "_as_parameters"),
    "steering_systems": ".source", "DEFAULT_PRELOAD": ".source",
}
__getattr__, __dir__ = lazy_exports(__name__, _API)
__all__ = sorted(_API)
