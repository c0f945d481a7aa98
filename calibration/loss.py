"""The loss of the fit: least squares (``[fit] loss = "squares"``, the default) or
Huber's robust loss (``loss = "huber"``) for outliers such as GNSS multipath jumps.

Huber's loss of a noise-normalised residual r is r^2 / 2 up to the threshold k
(``[fit] huber_threshold``, in noise standard deviations, default 3) and
k |r| - k^2 / 2 beyond it: a sample k or more standard deviations off pulls on
the estimate with a constant force instead of one that grows with its distance.
The Gauss-Newton solvers (single and multiple shooting) see it as least squares
of transformed residuals r~ = sign(r) sqrt(2 rho(r)) (r~ = r within the
threshold), whose Jacobian rows are scaled by d r~ / d r = k / |r~| beyond it:
0.5 sum r~^2 is Huber's cost, and its Gauss-Newton Hessian weighs an outlier by
k / |r~|, the iteratively reweighted least squares of Huber's M-estimate.

The chi-square judgement of the result (:func:`~.fit.lack_of_fit`, the channels'
statistics in :mod:`.residuals`) then counts a residual beyond the threshold as
the threshold (winsorised residuals), and each channel reports how many samples
lay beyond it: outliers are named, not mistaken for a model that cannot follow.
"""
from __future__ import annotations

import numpy as np

LOSSES = ("squares", "huber")
HUBER_THRESHOLD = 3.0      # [noise sd] default threshold of Huber's loss


def robust(r: np.ndarray, J: np.ndarray | None, threshold: float | None):
    """(r~, J~): the residuals and Jacobian rows whose least squares is Huber's loss with
    ``threshold`` (None: least squares, returned as they are)."""
    if threshold is None:
        return r, J
    a = np.abs(r)
    out = a > threshold
    if not out.any():
        return r, J
    rt = np.array(r, dtype=float)
    rt[out] = np.sign(r[out]) * np.sqrt(2.0 * threshold * a[out] - threshold ** 2)
    if J is None:
        return rt, None
    w = np.ones(len(r))
    w[out] = threshold / np.abs(rt[out])
    return rt, J * w[:, None]


def winsorised(r: np.ndarray, threshold: float | None) -> np.ndarray:
    """The residuals with every one beyond ``threshold`` counted as the threshold (None: as they are)."""
    return r if threshold is None else np.clip(r, -threshold, threshold)


def threshold_of(cal) -> float | None:
    """[noise sd] the Huber threshold of a calibration, None for least squares."""
    return cal.huber_threshold if cal.loss == "huber" else None
