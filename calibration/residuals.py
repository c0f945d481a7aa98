"""Lack of fit per channel and test: what the residuals of a finished fit say.

Per fitted channel of every test, from its noise-normalised residuals r
(simulated - measured, divided by the stated noise; the mean removed for a
channel with an estimated offset): chi-square per sample (sum r^2 / n, about
1 for a model that explains the channel), the lag-1 autocorrelation, the
Durbin-Watson statistic (about 2 for white residuals, towards 0 for slowly
varying ones) and the Ljung-Box test over the first LAGS lags.  A channel is
*not explained* when its chi-square or its Ljung-Box statistic has a
probability below :data:`~.fit.LACK_OF_FIT_LEVEL` under white noise of the
stated level.  Then the noise level of that channel is re-estimated
(sd x sqrt(chi-square per sample)) for the covariance: its intervals widen
instead of staying tight.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

LAGS = 10          # lags of the Ljung-Box test


@dataclass
class ChannelFit:
    test: str
    channel: str
    samples: int
    chi2_per_sample: float
    lag1: float
    durbin_watson: float
    ljung_box_p: float
    explained: bool

    @property
    def noise_factor(self) -> float:
        """How much larger than stated the channel's noise would have to be (1 when explained)."""
        return 1.0 if self.explained else float(np.sqrt(max(self.chi2_per_sample, 1.0)))

    def words(self) -> str:
        return (f"the model does not explain channel {self.channel} in test {self.test}: chi-square per sample "
                f"{self.chi2_per_sample:.3g} ({self.samples} samples), lag-1 autocorrelation {self.lag1:+.2f}, "
                f"Durbin-Watson {self.durbin_watson:.2f}, Ljung-Box p {self.ljung_box_p:.2g}")

    def as_dict(self) -> dict:
        return {"test": self.test, "channel": self.channel, "samples": self.samples,
                "chi2_per_sample": self.chi2_per_sample, "lag1_autocorrelation": self.lag1,
                "durbin_watson": self.durbin_watson, "ljung_box_p": self.ljung_box_p, "explained": self.explained,
                "noise_factor": self.noise_factor}


def _statistics(r: np.ndarray, level: float) -> tuple[float, float, float, float, bool]:
    from scipy.stats import chi2
    n = len(r)
    chi = float(r @ r)
    c = r - r.mean()
    denom = float(c @ c) or 1e-300
    lag1 = float(c[1:] @ c[:-1]) / denom if n > 1 else 0.0
    dw = float(np.sum(np.diff(r) ** 2)) / (chi or 1e-300) if n > 1 else 2.0
    h = min(LAGS, n - 1)
    if h >= 1:
        rho = np.array([float(c[k:] @ c[:-k]) / denom for k in range(1, h + 1)])
        q = n * (n + 2) * float(np.sum(rho ** 2 / (n - np.arange(1, h + 1))))
        p_lb = float(chi2.sf(q, h))
    else:
        p_lb = 1.0
    explained = float(chi2.sf(chi, max(n, 1))) >= level and p_lb >= level
    return chi / max(n, 1), lag1, dw, p_lb, explained


def channel_fits(cal, ev, level: float) -> list[ChannelFit]:
    """The statistics of every fitted channel of every test of the evaluation ``ev``."""
    out = []
    offsets = {c.name for c in cal.channels if c.offset}
    for test, rows in zip(cal.tests, ev.rows):
        for name, _t, _y, sl, _sim in rows:
            r = np.asarray(ev.r[sl], dtype=float)
            if name in offsets:
                r = r - r.mean()
            out.append(ChannelFit(test.name, name, len(r), *_statistics(r, level)))
    return out


def row_scale(ev, fits: list[ChannelFit]) -> np.ndarray | None:
    """Per data row of ``ev``: 1 / the channel's noise factor (None when every channel is explained)."""
    if all(f.explained for f in fits):
        return None
    scale = np.ones(len(ev.r))
    it = iter(fits)
    for rows in ev.rows:
        for _, _, _, sl, _ in rows:
            scale[sl] = 1.0 / next(it).noise_factor
    return scale
