"""Metrics shared by raw and filtered series, so both are measured the same way.

Every metric drops the first ``burn_in`` samples (filter transient) from raw and filtered
series alike; variances are unbiased (ddof = 1) about the series' own mean unless stated.
"""

from __future__ import annotations

import numpy as np

from gyroakf.common.units import MS_PER_S


def error_variance(y: np.ndarray, ref: np.ndarray | None = None) -> float:
    """Unbiased variance of y about its own mean, or of its error y - ref against a reference."""
    return float(np.var(y if ref is None else y - ref, ddof=1))


def variance_variants(y: np.ndarray, window: int) -> dict:
    """Variance about the mean, about a least-squares line, and about a centred moving
    mean of ``window`` samples (the last isolates noise from slow drift)."""
    from scipy.ndimage import uniform_filter1d  # a quarter second to import: here only

    # The least-squares line in closed form, about the centre of the record: polyfit's SVD
    # of the (n, 2) Vandermonde matrix took 40 ms of a 2-hour log, this 3 ms.
    k = np.arange(y.size) - (y.size - 1) / 2.0
    yc = y - np.mean(y)
    slope = np.dot(k, yc) / np.dot(k, k) if y.size > 1 else 0.0
    mov = uniform_filter1d(y, size=max(1, window), mode="nearest")
    return {"var": error_variance(y),
            "var_detrended": float(np.var(yc - slope * k, ddof=1)),
            "var_movmean": float(np.var(y - mov, ddof=1))}


def estimate_lag(y: np.ndarray, ref: np.ndarray, max_lag: int) -> float:
    """Delay of y behind ref in samples: the integer lag L in [-max_lag, max_lag] that
    minimises var(y - ref delayed by L) (the peak of their cross-covariance, without the
    shrinking-overlap bias of a raw correlation sum), refined by a parabola.

    Examples
    --------
    >>> import numpy as np
    >>> ref = np.sin(np.arange(2000) / 50.0)
    >>> round(estimate_lag(np.roll(ref, 7), ref, max_lag=20), 2)
    7.01
    """
    max_lag = min(int(max_lag), y.size - 1)
    lags = np.arange(-max_lag, max_lag + 1)
    cost = lag_costs(y, ref, max_lag)
    i = int(np.argmin(cost))
    frac = 0.0
    if 0 < i < lags.size - 1:
        den = cost[i - 1] - 2 * cost[i] + cost[i + 1]
        frac = 0.5 * (cost[i - 1] - cost[i + 1]) / den if den > 0 else 0.0
    return float(lags[i] + frac)


def lag_costs(y: np.ndarray, ref: np.ndarray, max_lag: int) -> np.ndarray:
    """var(y - shift(ref, L)) (ddof 0) for the integer lags L = -max_lag..max_lag, from sums
    instead of 2 max_lag + 1 shifted copies. With r_L = shift(ref, L) (ends held, so for
    L >= 0 the first L samples are r_0) and C the cumulative sums::

        n var(y - r_L) = S_yy - 2 S_yr(L) + S_rr(L) - (S_y - S_r(L))^2 / n
        L >= 0:  S_r(L) = L r_0 + C_r[n - L],    S_yr(L) = r_0 C_y[L] + y[L:] . r[:n-L]
        L < 0:   S_r(L) = C_r[n] - C_r[l] + l r_{n-1},
                 S_yr(L) = y[:n-l] . r[l:] + r_{n-1} (C_y[n] - C_y[n-l]),   l = -L

    (S_rr as S_r with r^2). Both series are first centred on the mean of ref, which changes
    no variance and keeps the sums small."""
    c = float(np.mean(ref))
    y, r = np.asarray(y, dtype=float) - c, np.asarray(ref, dtype=float) - c
    n = y.size
    max_lag = min(int(max_lag), n - 1)
    cy, cr, crr = (np.concatenate([[0.0], np.cumsum(v)]) for v in (y, r, r * r))
    syy, r0, r1 = float(y @ y), r[0], r[-1]
    cost = np.empty(2 * max_lag + 1)
    for i, L in enumerate(range(-max_lag, max_lag + 1)):
        if L >= 0:
            sr, srr = L * r0 + cr[n - L], L * r0 * r0 + crr[n - L]
            syr = r0 * cy[L] + y[L:] @ r[:n - L]
        else:
            lo = -L
            sr, srr = cr[n] - cr[lo] + lo * r1, crr[n] - crr[lo] + lo * r1 * r1
            syr = y[:n - lo] @ r[lo:] + r1 * (cy[n] - cy[n - lo])
        d = cy[n] - sr
        cost[i] = (syy - 2.0 * syr + srr - d * d / n) / n
    return cost


def shift(ref: np.ndarray, lag: float) -> np.ndarray:
    """ref delayed by ``lag`` samples (linear interpolation, ends held)."""
    k = np.arange(ref.size, dtype=float)
    return np.interp(k - lag, k, ref)


def error_decomposition(y: np.ndarray, ref: np.ndarray, fs_hz: float, max_lag: int) -> dict:
    """Error against a reference rate, split into lag, bias and noise.

    e = y - ref;  lag L from :func:`estimate_lag`;  e_lag = shift(ref, L) - ref (what a pure
    delay costs);  e_rest = y - shift(ref, L) = bias + noise. Shares of the three parts
    (var e_lag, bias^2, var e_rest about its mean) in their sum, the error's mean square but
    for their cross terms: lag_share, bias_share, noise_share; lag_removed_mse = bias^2 +
    var e_rest, the error left once the series' own best lag is removed.
    """
    e = y - ref
    lag = estimate_lag(y, ref, max_lag)
    ref_lag = shift(ref, lag)
    rest = y - ref_lag
    parts = {"lag": float(np.var(ref_lag - ref, ddof=1)), "bias": float(rest.mean()) ** 2,
             "noise": float(np.var(rest, ddof=1))}
    total = sum(parts.values())
    return {"err_var": error_variance(y, ref), "err_mse": float(np.mean(e**2)),
            "lag_samples": lag, "lag_ms": MS_PER_S * lag / fs_hz,
            "lag_err_var": parts["lag"], "bias": float(rest.mean()), "noise_var": parts["noise"],
            "lag_removed_mse": parts["bias"] + parts["noise"],
            **{f"{k}_share": v / total if total > 0 else np.nan for k, v in parts.items()}}


def filter_status(var_ratio: float, lag_ms: float | None = None, max_lag_ms: float | None = None,
                  diverged_above: float = 100.0) -> str:
    """'ok', 'diverged' (output variance or error variance more than ``diverged_above`` times
    the raw one, or not finite: lag alone at a low sample rate costs tens, not hundreds) or
    'lag at search limit' (the lag estimate sits at the end of the search window, so neither
    the lag nor the ratio is a measurement)."""
    if var_ratio is None or not np.isfinite(var_ratio) or var_ratio > diverged_above:
        return "diverged"
    if lag_ms is not None and max_lag_ms is not None and abs(lag_ms) >= 0.999 * max_lag_ms:
        return "lag at search limit"
    return "ok"


def across_logs(rows: list[dict], by: list[str], ratios: list[str]) -> list[dict]:
    """Mean, min and max of each ratio over the logs of an experiment, for each combination of
    the ``by`` columns; the logs' count beside them (the summary of a per-log table)."""
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        groups.setdefault(tuple(r[k] for k in by), []).append(r)
    out = []
    for key, g in groups.items():
        for ratio in ratios:
            v = np.array([r[ratio] for r in g], dtype=float)
            out.append({**dict(zip(by, key)), "ratio": ratio, "logs": len(g),
                        "mean": float(np.mean(v)), "min": float(np.min(v)), "max": float(np.max(v))})
    return out
