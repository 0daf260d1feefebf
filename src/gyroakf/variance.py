"""Per-rate output variance (Table 1) and the dynamic variance model (Eq. 1 / Eq. 8).

Eq. 1 of the paper::

    V(w) = c4 w^4 + c3 w^3 + c2 w^2 + c1 w + c0          (c3 = 0 as printed)

Its printed coefficients reproduce Table 1 only with w in **rad/s**; rates stay in deg/s
everywhere else and are converted here, explicitly. Coefficients are stored in ascending
order ``[c0, c1, ..., cn]``.
"""

from __future__ import annotations

import warnings

import numpy as np
from numpy.polynomial import polynomial as P

from .units import RPS_PER_DPS


def log_stats(rate_dps: np.ndarray) -> tuple[int, float, float]:
    """(n, mean, unbiased variance) of one log."""
    return rate_dps.size, float(rate_dps.mean()), float(rate_dps.var(ddof=1))


def pooled_stats(stats: list[tuple[int, float, float]]) -> tuple[int, float, float]:
    """Pool several logs of one rate: within-log variance, each log about its own mean.

    var = sum (n_i - 1) s_i^2 / sum (n_i - 1); a bias change between files is not noise.
    """
    n = np.array([s[0] for s in stats])
    mean = np.array([s[1] for s in stats])
    var = np.array([s[2] for s in stats])
    return int(n.sum()), float((n * mean).sum() / n.sum()), float(((n - 1) * var).sum() / (n - 1).sum())


def fit_variance_model(rate_dps: np.ndarray, var_dps2: np.ndarray, order: int) -> np.ndarray:
    """Least-squares polynomial of variance against rate in rad/s, ascending coefficients."""
    if rate_dps.size <= order:
        raise ValueError(f"{rate_dps.size} rates cannot determine a polynomial of order {order}")
    return P.polyfit(rate_dps * RPS_PER_DPS, var_dps2, order)


def coefficients_per_dps(coef_rps: np.ndarray) -> np.ndarray:
    """Same polynomial with w in deg/s: c_i,dps = c_i,rps (pi/180)^i."""
    return coef_rps * RPS_PER_DPS ** np.arange(coef_rps.size)


def evaluate(coef_rps: np.ndarray, rate_dps, floor_dps2: float = 0.0) -> np.ndarray:
    """V(w) with w given in deg/s, never below ``floor_dps2``."""
    return np.maximum(P.polyval(np.asarray(rate_dps, dtype=float) * RPS_PER_DPS, coef_rps),
                      floor_dps2)


def negative_ranges(coef_rps: np.ndarray, lo_dps: float, hi_dps: float,
                    floor_dps2: float, n: int = 2001) -> list[tuple[float, float]]:
    """Rate intervals inside [lo, hi] where the raw polynomial falls below the floor."""
    w = np.linspace(lo_dps, hi_dps, n)
    below = P.polyval(w * RPS_PER_DPS, coef_rps) < floor_dps2
    edges = np.flatnonzero(np.diff(np.r_[0, below.astype(int), 0]))
    return [(float(w[a]), float(w[b - 1])) for a, b in zip(edges[::2], edges[1::2])]


def order_selection(rate_dps: np.ndarray, var_dps2: np.ndarray, max_order: int) -> list[dict]:
    """Leave-one-out CV error and AICc of each polynomial order 0..max_order.

    AICc = n ln(RSS/n) + 2k + 2k(k+1)/(n-k-1), k = order + 1 (undefined when n <= k + 1).
    """
    w, n = rate_dps * RPS_PER_DPS, rate_dps.size
    rows = []
    for order in range(0, max_order + 1):
        k = order + 1
        if n <= k:
            break
        rss = float(np.sum((P.polyval(w, P.polyfit(w, var_dps2, order)) - var_dps2) ** 2))
        loo = []
        for i in range(n):
            keep = np.arange(n) != i
            loo.append(P.polyval(w[i], P.polyfit(w[keep], var_dps2[keep], order)) - var_dps2[i])
        aicc = (n * np.log(rss / n) + 2 * k + 2 * k * (k + 1) / (n - k - 1)) if n > k + 1 else np.nan
        rows.append({"order": order, "rss": rss, "loo_rmse": float(np.sqrt(np.mean(np.square(loo)))),
                     "aicc": float(aicc)})
    return rows


def warn_if_floored(coef_rps: np.ndarray, lo_dps: float, hi_dps: float, floor_dps2: float,
                    source: str) -> list[tuple[float, float]]:
    """Warn, naming the rate range, where V(w) is floored inside the calibrated range."""
    ranges = negative_ranges(coef_rps, lo_dps, hi_dps, floor_dps2)
    for a, b in ranges:
        warnings.warn(f"{source}: variance model is below the floor {floor_dps2:g} (deg/s)^2 "
                      f"for rates {a:g} .. {b:g} deg/s; R is floored there", stacklevel=2)
    return ranges
