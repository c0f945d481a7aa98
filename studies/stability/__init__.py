"""Stability of steady motions (``dualsteer.studies.stability``), each stage a module:

* :mod:`.steady` - steady motions (straight running, steady turns) as relative
  equilibria of the generated DAE, wheel torques as trim inputs.
* :mod:`.linearise` - the linear DAE about a steady motion (constraints and
  cyclic coordinates eliminated).
* :mod:`.modes` - eigenvalues of the generalised problem, each mode named.
* :mod:`.perturbation` - a mode checked by a small-perturbation simulation.
* :mod:`.locus` - root locus against speed (``dualsteer stability``; docs/stability.md).
"""
from dualsteer._exports import lazy_exports

_API = {
    "stability": ".locus", "StabilityResult": ".locus",
    "steady_state": ".steady", "SteadyState": ".steady", "SteadyStateError": ".steady",
    "linearise": ".linearise", "LinearModel": ".linearise",
    "modes": ".modes", "Mode": ".modes", "least_damped": ".modes",
    "perturbed_run": ".perturbation",
}
__getattr__, __dir__ = lazy_exports(__name__, _API)
__all__ = sorted(_API)
