"""Exploring a scenario in Jupyter (``dualsteer.explore``, ``ds.explore``):
sliders for parameters, the scenario's inputs and its duration; each change
re-runs the scenario in the kernel (the model loaded once) and redraws the
figures and the 3D view; runs pinned for comparison; a variant saved as an
``extends`` parameter file with its run folder.  The logic is
:class:`Explorer` (no widgets: the tests drive it); :class:`ExploreApp` is
its ipywidgets face.  Builds on the runtime's public API, one way.

``ds.explore`` is :func:`~dualsteer.explore.app.explore`; the package itself is
callable the same way (``dualsteer.explore(...)``), so that the name means the
one thing whether or not the package was imported first (an import of
``dualsteer.explore`` binds the package to that name of ``dualsteer``)."""
import sys
import types

from dualsteer._exports import lazy_exports

_API = {
    "explore": ".app", "ExploreApp": ".app", "Debounce": ".app",
    "Explorer": ".controller", "Run": ".controller", "Outcome": ".controller", "BACKENDS": ".controller",
    "Control": ".controls", "ExploreError": ".controls",
    "figure_svgs": ".figures", "player_html": ".figures", "FIGURES": ".figures",
}
__getattr__, __dir__ = lazy_exports(__name__, _API)
__all__ = sorted(_API)


class _CallablePackage(types.ModuleType):
    def __call__(self, *args, **kwargs):
        from .app import explore
        return explore(*args, **kwargs)


sys.modules[__name__].__class__ = _CallablePackage
