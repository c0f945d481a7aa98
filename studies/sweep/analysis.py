"""Which parameters matter: the influence of each varied parameter on each
result, per scenario, from the complete runs.

* Standardised regression coefficients (SRC): the result and the parameters
  scaled to zero mean and unit standard deviation, fitted by least squares;
  SRC_i is the change of the result (in its standard deviations) per standard
  deviation of parameter i, and R^2 says how much of the result a linear model
  explains (SRC_i^2 sums to about R^2 for uncorrelated parameters).
* Sobol indices, for a Saltelli design (``method = "sobol"``,
  ``sobol_indices = true``): first-order and total indices from
  ``scipy.stats.sobol_indices`` on the runs' results.
"""
from __future__ import annotations

import numpy as np

COLUMNS = ["scenario", "result", "parameter", "method", "index", "total", "r2", "runs", "rank"]


def src(X: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, float]:
    """Standardised regression coefficients of y on the columns of X, and R^2."""
    X, y = np.asarray(X, float), np.asarray(y, float)
    sx, sy = X.std(axis=0), y.std()
    if sy == 0:
        return np.zeros(X.shape[1]), float("nan")
    Z = (X - X.mean(axis=0)) / np.where(sx > 0, sx, 1.0)
    w = (y - y.mean()) / sy
    beta, *_ = np.linalg.lstsq(Z, w, rcond=None)
    beta = np.where(sx > 0, beta, 0.0)
    resid = w - Z @ beta
    return beta, float(1.0 - resid @ resid / (w @ w))


def sobol(y: np.ndarray, n: int, d: int) -> tuple[np.ndarray, np.ndarray]:
    """First-order and total Sobol indices from the results of a Saltelli
    design laid out as A (n), B (n), AB_1 .. AB_d (n each)."""
    from scipy.stats import sobol_indices

    y = np.asarray(y, float)
    f_A, f_B = y[:n][None, :], y[n:2 * n][None, :]
    f_AB = np.stack([y[(2 + i) * n:(3 + i) * n][None, :] for i in range(d)])
    res = sobol_indices(func={"f_A": f_A, "f_B": f_B, "f_AB": f_AB}, n=n)
    return np.reshape(res.first_order, (-1, d))[0], np.reshape(res.total_order, (-1, d))[0]


def influence(runs, keys: list[str], results: list[str], saltelli: int | None = None) -> list[dict]:
    """Influence rows (see ``COLUMNS``) for every scenario and result, ranked
    within each (rank 1: the largest |SRC|, or the largest total Sobol index)."""
    out = []
    if not keys:
        return out
    for scenario in sorted(set(runs["scenario"])):
        sub = runs[runs["scenario"] == scenario].sort_values("point")
        ok = (sub["status"] == "complete").to_numpy()
        X = sub[keys].to_numpy(float)
        for result in results:
            y = sub[result].to_numpy(float)
            use = ok & np.isfinite(y)
            rows = []
            if saltelli is not None:
                if use.all() and len(y) == saltelli * (len(keys) + 2):
                    first, total = sobol(y, saltelli, len(keys))
                    rows = [dict(parameter=k, method="sobol", index=float(f), total=float(t),
                                 r2=float("nan"), runs=int(use.sum())) for k, f, t in zip(keys, first, total)]
                    score = np.abs(total)
                else:                          # Sobol indices need every run of the design
                    rows = [dict(parameter=k, method="sobol", index=float("nan"), total=float("nan"),
                                 r2=float("nan"), runs=int(use.sum())) for k in keys]
                    score = np.zeros(len(keys))
            elif use.sum() >= len(keys) + 2:
                beta, r2 = src(X[use], y[use])
                rows = [dict(parameter=k, method="src", index=float(b), total=float("nan"), r2=r2,
                             runs=int(use.sum())) for k, b in zip(keys, beta)]
                score = np.abs(beta)
            else:
                rows = [dict(parameter=k, method="src", index=float("nan"), total=float("nan"),
                             r2=float("nan"), runs=int(use.sum())) for k in keys]
                score = np.zeros(len(keys))
            order = np.argsort(-np.nan_to_num(score, nan=-1.0), kind="stable")
            for rank, i in enumerate(order, start=1):
                out.append({"scenario": scenario, "result": result, **rows[i], "rank": rank})
    return out


def ranking_text(rows: list[dict], top: int = 3) -> list[str]:
    """One line per scenario and result: the most influential parameters."""
    lines = []
    groups: dict = {}
    for r in rows:
        groups.setdefault((r["scenario"], r["result"]), []).append(r)
    for (scenario, result), items in groups.items():
        items = sorted(items, key=lambda r: r["rank"])[:top]
        if all(not np.isfinite(r["index"]) for r in items):
            lines.append(f"{scenario} / {result}: not enough complete runs to rank the parameters")
            continue
        if items[0]["method"] == "sobol":
            text = ", ".join(f"{r['parameter']} S1 {r['index']:.2f} ST {r['total']:.2f}" for r in items)
        else:
            text = ", ".join(f"{r['parameter']} {r['index']:+.2f}" for r in items)
            text += f" (R^2 {items[0]['r2']:.2f})" if np.isfinite(items[0]["r2"]) else ""
        lines.append(f"{scenario} / {result}: {text}")
    return lines
