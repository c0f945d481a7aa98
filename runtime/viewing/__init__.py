"""Looking at runs (``dualsteer.runtime.viewing``): the standard figures and
overlays, the 3D scene of a run, the HTML animation and MP4/GIF video."""
from dualsteer._exports import lazy_exports

_API = {
    "plots": (".plots", None), "Figures": ".plots", "standard_plots": ".plots", "save_figure": (".plots", "save"),
    "animate": ".animation", "Animation": ".animation", "AnimationError": ".animation",
    "RunViews": ".view", "Renderer": ".video", "PlotProcess": ".plot_process", "run_data": ".plot_process",
    "plan_outline": ".scene", "plan_rectangles": (".scene", "rectangles"), "TYRE_WIDTH": ".scene",
    "body_pose": ".pose", "body_point": ".pose", "rotation": ".pose",
}
__getattr__, __dir__ = lazy_exports(__name__, _API)
__all__ = sorted(_API)
