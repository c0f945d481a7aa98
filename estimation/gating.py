"""Innovation gating: a sensor's sample is used only when its normalised
innovation squared, NIS = nu^T S^-1 nu (nu the innovation, S its predicted
covariance), lies below the ``gate`` quantile of the chi-square distribution
with as many degrees of freedom as the sample has channels.  With the filter
consistent, a fraction 1 - gate of the good samples is rejected as well
(1e-4 at the default 0.9999); an outlier of k sd in one channel is rejected
once k^2 exceeds the quantile (15.1 for one channel: about 3.9 sd)."""
from __future__ import annotations

from functools import cache

from scipy.stats import chi2


@cache
def threshold(gate: float, dof: int) -> float:
    """The NIS above which a sample of ``dof`` channels is rejected (inf for gate 1)."""
    return float("inf") if gate >= 1.0 else float(chi2.ppf(gate, dof))


def band(dof: int, probability: float = 0.95) -> tuple[float, float]:
    """The two-sided ``probability`` interval of a chi-square variable of ``dof`` degrees of freedom."""
    tail = (1.0 - probability) / 2
    return float(chi2.ppf(tail, dof)), float(chi2.ppf(1.0 - tail, dof))
