"""Metrics shared by raw and filtered series, so both are measured the same way.

Every metric drops the first ``burn_in`` samples (filter transient) from raw and filtered
series alike; variances are unbiased (ddof = 1) about the series' own mean unless stated.
"""

from __future__ import annotations

import numpy as np
from scipy.ndimage import uniform_filter1d


def error_variance(y: np.ndarray, ref: np.ndarray | None = None) -> float:
    """Unbiased variance of y about its own mean, or of its error y - ref against a reference."""
    return float(np.var(y if ref is None else y - ref, ddof=1))


def variance_variants(y: np.ndarray, window: int) -> dict:
    """Variance about the mean, about a least-squares line, and about a centred moving
    mean of ``window`` samples (the last isolates noise from slow drift)."""
    k = np.arange(y.size)
    line = np.polyval(np.polyfit(k, y, 1), k)
    mov = uniform_filter1d(y, size=max(1, window), mode="nearest")
    return {"var": error_variance(y),
            "var_detrended": float(np.var(y - line, ddof=1)),
            "var_movmean": float(np.var(y - mov, ddof=1))}


def variance_ratios(raw: np.ndarray, kf: np.ndarray, akf: np.ndarray, window: int) -> list[dict]:
    """Table 2 rows: for each definition of :func:`variance_variants`, the raw, KF and A-KF
    variances and the ratios KF/raw, A-KF/raw, A-KF/KF (samples after the burn-in)."""
    v = {s: variance_variants(y, window) for s, y in (("raw", raw), ("kf", kf), ("akf", akf))}
    return [{"metric": metric, "raw": v["raw"][metric], "kf": v["kf"][metric], "akf": v["akf"][metric],
             "kf_over_raw": v["kf"][metric] / v["raw"][metric],
             "akf_over_raw": v["akf"][metric] / v["raw"][metric],
             "akf_over_kf": v["akf"][metric] / v["kf"][metric]} for metric in v["raw"]]


def estimate_lag(y: np.ndarray, ref: np.ndarray, max_lag: int) -> float:
    """Delay of y behind ref in samples: the integer lag L in [-max_lag, max_lag] that
    minimises var(y - ref delayed by L) (the peak of their cross-covariance, without the
    shrinking-overlap bias of a raw correlation sum), refined by a parabola."""
    lags = np.arange(-max_lag, max_lag + 1)
    cost = np.array([np.var(y - shift(ref, L)) for L in lags])
    i = int(np.argmin(cost))
    frac = 0.0
    if 0 < i < lags.size - 1:
        den = cost[i - 1] - 2 * cost[i] + cost[i + 1]
        frac = 0.5 * (cost[i - 1] - cost[i + 1]) / den if den > 0 else 0.0
    return float(lags[i] + frac)


def shift(ref: np.ndarray, lag: float) -> np.ndarray:
    """ref delayed by ``lag`` samples (linear interpolation, ends held)."""
    k = np.arange(ref.size, dtype=float)
    return np.interp(k - lag, k, ref)


def error_decomposition(y: np.ndarray, ref: np.ndarray, fs_hz: float, max_lag: int) -> dict:
    """Error against a reference rate, split into lag, bias and noise.

    e = y - ref;  lag L from :func:`estimate_lag`;  e_lag = shift(ref, L) - ref (what a pure
    delay costs);  e_rest = y - shift(ref, L) = bias + noise.
    """
    e = y - ref
    lag = estimate_lag(y, ref, max_lag)
    ref_lag = shift(ref, lag)
    rest = y - ref_lag
    return {"err_var": error_variance(y, ref), "err_mse": float(np.mean(e**2)),
            "lag_samples": lag, "lag_ms": 1000.0 * lag / fs_hz,
            "lag_err_var": float(np.var(ref_lag - ref, ddof=1)),
            "bias": float(rest.mean()), "noise_var": float(np.var(rest, ddof=1))}
