"""Lack of fit per channel and test: what the residuals of a finished fit say.

Per fitted channel of every test, from its noise-normalised residuals r
(simulated - measured, divided by the stated noise; the mean removed for a
channel with an estimated offset): chi-square per sample (sum r^2 / n, about
1 for a model that explains the channel), the lag-1 autocorrelation, the
Durbin-Watson statistic (about 2 for white residuals, towards 0 for slowly
varying ones) and the Ljung-Box test over the first LAGS lags.  A channel is
*not explained* when its chi-square or its Ljung-Box statistic has a
probability below :data:`~.fit.LACK_OF_FIT_LEVEL` under white noise of the
stated level (under Huber's loss: of the winsorised residuals, each channel
counting the samples beyond the threshold).  Then the noise level of that channel is re-estimated
for the covariance, sd x sqrt(chi-square per sample) x sqrt((1 + rho) / (1 - rho)) with rho
the lag-1 autocorrelation (a model error is slow: its samples are not independent), and its
intervals widen instead of staying tight.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .loss import threshold_of, winsorised

LAGS = 10          # lags of the Ljung-Box test
MAX_LAG1 = 0.99    # the autocorrelation counted in a noise factor (at most 14 x for a slow model error)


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
    beyond: int = 0              # samples beyond the Huber threshold (counted as the threshold; 0 for squares)

    @property
    def noise_factor(self) -> float:
        """How much larger than stated the channel's noise is to be taken for the intervals (1 when
        explained): sqrt(chi-square per sample) for the level, times sqrt((1 + rho) / (1 - rho)) for
        residuals correlated from sample to sample (rho the lag-1 autocorrelation, 0 to MAX_LAG1): n
        samples of an AR(1) error tell as much as n (1 - rho) / (1 + rho) independent ones."""
        if self.explained:
            return 1.0
        rho = min(max(self.lag1, 0.0), MAX_LAG1)
        return float(np.sqrt(max(self.chi2_per_sample, 1.0) * (1.0 + rho) / (1.0 - rho)))

    def words(self) -> str:
        return (f"the model does not explain channel {self.channel} in test {self.test}: chi-square per sample "
                f"{self.chi2_per_sample:.3g} ({self.samples} samples), lag-1 autocorrelation {self.lag1:+.2f}, "
                f"Durbin-Watson {self.durbin_watson:.2f}, Ljung-Box p {self.ljung_box_p:.2g}")

    def as_dict(self) -> dict:
        return {"test": self.test, "channel": self.channel, "samples": self.samples,
                "chi2_per_sample": self.chi2_per_sample, "lag1_autocorrelation": self.lag1,
                "durbin_watson": self.durbin_watson, "ljung_box_p": self.ljung_box_p, "explained": self.explained,
                "noise_factor": self.noise_factor, "beyond_huber_threshold": self.beyond}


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


def channel_fits(cal, ev, level: float, residuals: np.ndarray | None = None) -> list[ChannelFit]:
    """The statistics of every fitted channel of every test of the evaluation ``ev`` (under
    Huber's loss of the winsorised residuals, :func:`.loss.winsorised`, with the count of
    samples beyond the threshold); ``residuals``: the data residuals with the estimated
    nuisance parameters (sensor and time offsets) taken out (default: ``ev.r`` less each
    offset channel's mean)."""
    out = []
    offsets = {c.name for c in cal.channels if c.offset} if residuals is None else set()
    threshold = threshold_of(cal)
    for test, rows in zip(cal.tests, ev.rows):
        for name, _t, _y, sl, _sim in rows:
            r = np.asarray((ev.r if residuals is None else residuals)[sl], dtype=float)
            if name in offsets:
                r = r - r.mean()
            beyond = 0 if threshold is None else int(np.sum(np.abs(r) > threshold))
            r = winsorised(r, threshold)
            out.append(ChannelFit(test.name, name, len(r), *_statistics(r, level), beyond=beyond))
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
