"""Small numerical helpers shared by the physics tests (independent of runtime's solvers)."""
import numpy as np


def mass_matrix(model, backend, p, y, u=None, t=0.0):
    """M(q) read off the generated iteration matrix (validation.crosscheck)."""
    from validation.crosscheck import mass_matrix_and_bias
    u = np.zeros(len(model.input_names)) if u is None else u
    return mass_matrix_and_bias(model, backend, p, y, u, t)[0]


def smooth_namespace():
    """Python implementations of derive's smooth functions, for sympy.lambdify."""
    from dualsteer.derive import smooth
    return smooth.python_functions()


def coloured_share(png) -> float:
    """The share of a PNG's pixels in a saturated colour (max - min of R, G, B above
    60 of 255).  Text, axes, ticks, grid and background of a matplotlib figure are
    grey; data lines in the default colour cycle are coloured: a figure that shows
    no data has a share of 0 (tests/test_plots.py)."""
    from PIL import Image
    rgb = np.asarray(Image.open(png).convert("RGB"), dtype=int)
    return float(np.mean(rgb.max(axis=-1) - rgb.min(axis=-1) > 60))
