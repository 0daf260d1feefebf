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

from gyroakf.common import chisquare
from gyroakf.common.units import MS_PER_S, RPS_PER_DPS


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


def table1(stats_by_rate: dict) -> list[dict]:
    """Stage Table 1: per rate (ascending), the pooled n, mean and variance of its logs.

    ``stats_by_rate``: {rate_dps: [:func:`log_stats` of each log at that rate]} (statistics,
    not samples, so that long logs need not be held in memory together).
    """
    rows = []
    for rate in sorted(stats_by_rate):
        n, mean, var = pooled_stats(stats_by_rate[rate])
        rows.append({"rate_dps": rate, "n": n, "n_files": len(stats_by_rate[rate]),
                     "mean_dps": mean, "var_dps2": var})
    return rows


def variance_model(rate_dps: np.ndarray, var_dps2: np.ndarray, order: int | str, floor_dps2: float,
                   source: str, max_checked: int) -> dict:
    """Stage Eq. 1: V(w) fitted to Table 1, the order configured (capped at rates - 1, with a
    warning) or "auto" (:func:`resolve_order`: least leave-one-out error, AICc beside it).

    Returns order, order_reason, best_order_loo, best_order_aicc, order_rows, var_coef_rps
    (ascending, w in rad/s), rate_range_dps, floored_ranges_dps, v0_dps2 = V(0) and
    fit_rmse_dps2.
    """
    rate_dps, var_dps2 = np.asarray(rate_dps, dtype=float), np.asarray(var_dps2, dtype=float)
    choice = resolve_order(rate_dps, var_dps2, order, max_checked)
    used = choice["order"]
    if order != "auto" and used < order:
        warnings.warn(f"{source}: {rate_dps.size} rate(s) cannot fit a variance model of order "
                      f"{order} (variance_model.order); using order {used}"
                      f"{' (a constant: A-KF = KF)' if used == 0 else ''}", stacklevel=2)
    var_coef_rps = fit_variance_model(rate_dps, var_dps2, used)
    lo, hi = float(rate_dps.min()), float(rate_dps.max())
    resid = var_dps2 - evaluate(var_coef_rps, rate_dps)
    return {"order": used, "order_reason": choice["reason"],
            "best_order_loo": choice["best_order_loo"], "best_order_aicc": choice["best_order_aicc"],
            "order_rows": choice["rows"], "var_coef_rps": var_coef_rps, "rate_range_dps": [lo, hi],
            "floored_ranges_dps": warn_if_floored(var_coef_rps, lo, hi, floor_dps2, source),
            "v0_dps2": float(evaluate(var_coef_rps, 0.0, floor_dps2)),
            "fit_rmse_dps2": float((resid**2).mean() ** 0.5)}


def fit_variance_model(rate_dps: np.ndarray, var_dps2: np.ndarray, order: int) -> np.ndarray:
    """Least-squares polynomial of variance against rate in rad/s, ascending coefficients.

    Examples
    --------
    Eq. 1 fitted to the paper's Table 1, and V(w) at 40 deg/s:

    >>> import numpy as np
    >>> from gyroakf.common import paper
    >>> t1 = paper.numbers()["table1_variance"]
    >>> rate = np.array([r["rate_dps"] for r in t1], float)
    >>> coef = fit_variance_model(rate, np.array([r["variance"] for r in t1], float), 4)
    >>> np.round(coef, 4).tolist(), round(float(evaluate(coef, 40.0)), 4)
    ([0.0268, -0.0003, 0.0005, 0.0, 0.0003], 0.0269)
    """
    if rate_dps.size <= order:
        raise ValueError(f"{rate_dps.size} rates cannot determine a polynomial of order {order}")
    return P.polyfit(rate_dps * RPS_PER_DPS, var_dps2, order)


def coefficients_per_dps(var_coef_rps: np.ndarray) -> np.ndarray:
    """Same polynomial with w in deg/s: c_i,dps = c_i,rps (pi/180)^i."""
    return var_coef_rps * RPS_PER_DPS ** np.arange(var_coef_rps.size)


def evaluate(var_coef_rps: np.ndarray, rate_dps, floor_dps2: float = 0.0) -> np.ndarray:
    """V(w) with w given in deg/s, never below ``floor_dps2``."""
    return np.maximum(P.polyval(np.asarray(rate_dps, dtype=float) * RPS_PER_DPS, var_coef_rps),
                      floor_dps2)


def negative_ranges(var_coef_rps: np.ndarray, lo_dps: float, hi_dps: float,
                    floor_dps2: float, n: int = 2001) -> list[tuple[float, float]]:
    """Rate intervals inside [lo, hi] where the raw polynomial falls below the floor."""
    w = np.linspace(lo_dps, hi_dps, n)
    below = P.polyval(w * RPS_PER_DPS, var_coef_rps) < floor_dps2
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


def warn_if_floored(var_coef_rps: np.ndarray, lo_dps: float, hi_dps: float, floor_dps2: float,
                    source: str) -> list[tuple[float, float]]:
    """Warn, naming the rate range, where V(w) is floored inside the calibrated range."""
    ranges = negative_ranges(var_coef_rps, lo_dps, hi_dps, floor_dps2)
    for a, b in ranges:
        warnings.warn(f"{source}: variance model is below the floor {floor_dps2:g} (deg/s)^2 "
                      f"for rates {a:g} .. {b:g} deg/s; R is floored there", stacklevel=2)
    return ranges


def choose_order(rows: list[dict]) -> int:
    """The order with the smallest leave-one-out error among :func:`order_selection` rows
    (AICc is reported beside it; LOO decides because AICc is undefined for few rates)."""
    if not rows:
        raise ValueError("no polynomial order can be fitted")
    return int(min(rows, key=lambda r: r["loo_rmse"])["order"])


def binned_residual_variance(residual_dps: np.ndarray, ref_dps: np.ndarray, bin_width_dps: float,
                             min_samples: int) -> list[dict]:
    """Table 1 without a rate table: variance of the calibrated residual (gyro - reference)
    in bins of the reference rate, centred on multiples of ``bin_width_dps``.

    Bin j holds abs(w - j b) < b / 2; var_j is unbiased about the bin's own mean. Bins with fewer
    than ``min_samples`` samples are left out. Returns [{rate_dps, ref_mean_dps, n, var_dps2}].
    """
    e = np.asarray(residual_dps, dtype=float)
    w = np.asarray(ref_dps, dtype=float)
    j = np.round(w / bin_width_dps).astype(np.int64)
    rows = []
    for b in np.unique(j):
        sel = j == b
        if sel.sum() >= max(min_samples, 2):
            rows.append({"rate_dps": float(b * bin_width_dps), "ref_mean_dps": float(w[sel].mean()),
                         "n": int(sel.sum()), "var_dps2": float(np.var(e[sel], ddof=1))})
    return rows


def motion_residual_variance(logs: list[tuple[np.ndarray, np.ndarray]], fs_hz: float,
                             bin_width_dps: float, min_samples: int, max_delay_s: float) -> dict:
    """Stage V(w) from motion: Table 1 from changing-rate logs (gyro y, reference w in deg/s
    on the gyro's sign), each calibrated and aligned by :func:`calibration.fit_calibration_delay`,
    the residuals e = y - b - k w(t - d) (:func:`calibration.aligned_residual`, gyro units)
    pooled and binned by the delayed reference (:func:`binned_residual_variance`). Beside
    each bin:

    - var_se_dps2 = var sqrt(2 / dof), dof by :func:`effective_dof` of the bin's residual;
    - var_unaligned_dps2: the same bin of the residual calibrated without a delay
      (:func:`calibration.fit_calibration`), and rate_of_change_share = 1 - var / var_unaligned,
      the part of it that was (dw/dt) times the offset;
    - var_per_ms2_dps2 = mean (dw/dt)^2 10^-6: what a remaining misalignment of d ms adds,
      (dw/dt)^2 d^2, per ms^2; delay_se_var_dps2 = mean (dw/dt)^2 se_d^2, that of the fit's own
      delay uncertainty.

    A perfectly aligned, noiseless rig leaves zero. Returns {"rows": [...], "fits": [each log's
    fit with delay]}.
    """
    from gyroakf.io import calibration as cal_

    e, w, rate2, se2, e0, w0 = [], [], [], [], [], []
    fits = []
    for y, ref in logs:
        fit = cal_.fit_calibration_delay(y, ref, fs_hz, max_delay_s)
        a = cal_.aligned_residual(y, ref, fit, fs_hz)
        v = a["valid"]
        e.append(a["residual_dps"][v])
        w.append(a["ref_dps"][v])
        rate2.append(a["ref_rate_dps_per_s"][v] ** 2)
        se2.append(np.full(v.sum(), (fit["delay_se_ms"] / MS_PER_S) ** 2))
        plain = cal_.fit_calibration(y[v], np.asarray(ref, dtype=float)[v])
        e0.append(cal_.aligned_residual(y[v], np.asarray(ref, dtype=float)[v], plain, fs_hz)["residual_dps"])
        w0.append(np.asarray(ref, dtype=float)[v])
        fits.append(fit)
    e, w, rate2, se2 = map(np.concatenate, (e, w, rate2, se2))
    e0, w0 = np.concatenate(e0), np.concatenate(w0)
    rows = binned_residual_variance(e, w, bin_width_dps, min_samples)
    j, j0 = np.round(w / bin_width_dps), np.round(w0 / bin_width_dps)
    for row in rows:
        sel, sel0 = j == row["rate_dps"] / bin_width_dps, j0 == row["rate_dps"] / bin_width_dps
        dof = effective_dof(e[sel]) if row["var_dps2"] > 0 else np.inf
        v0 = float(np.var(e0[sel0], ddof=1)) if sel0.sum() > 1 else np.nan
        row |= {"var_se_dps2": row["var_dps2"] * float(np.sqrt(2.0 / dof)), "var_unaligned_dps2": v0,
                "rate_of_change_share": 1.0 - row["var_dps2"] / v0 if v0 > 0 else np.nan,
                "var_per_ms2_dps2": float(rate2[sel].mean()) / MS_PER_S**2,
                "delay_se_var_dps2": float((rate2[sel] * se2[sel]).mean())}
    return {"rows": rows, "fits": fits}


def resolve_order(rate_dps: np.ndarray, var_dps2: np.ndarray, order: int | str,
                  max_checked: int) -> dict:
    """The order of Eq. 1 to fit: the configured one (capped at rates - 1), or for "auto" the
    leave-one-out choice among 0..max_checked. Returns order, rows (:func:`order_selection`),
    best_order_loo, best_order_aicc and a one-line reason."""
    n_rates = np.unique(rate_dps).size
    rows = order_selection(rate_dps, var_dps2, max_checked)
    loo = choose_order(rows) if rows else 0  # one rate: only a constant
    aicc = [r for r in rows if np.isfinite(r["aicc"])]
    best_aicc = int(min(aicc, key=lambda r: r["aicc"])["order"]) if aicc else None
    if order == "auto":
        chosen = loo
        reason = (f"auto: least leave-one-out error among orders 0..{rows[-1]['order'] if rows else 0} "
                  f"(AICc prefers {best_aicc if best_aicc is not None else 'none: too few rates'})")
    else:
        chosen = min(int(order), n_rates - 1)
        reason = f"configured order {order}" + (
            f", capped at {chosen} by {n_rates} rate(s)" if chosen < int(order) else "")
    return {"order": chosen, "rows": rows, "best_order_loo": loo, "best_order_aicc": best_aicc,
            "reason": reason}


def variance_interval(var_dps2, dof, ci: float = 0.95) -> tuple[np.ndarray, np.ndarray]:
    """Chi-square interval of a variance estimate s^2 with ``dof`` degrees of freedom::

        dof s^2 / chi2_{(1+ci)/2}(dof)  <=  sigma^2  <=  dof s^2 / chi2_{(1-ci)/2}(dof)

    Independent Gaussian samples: dof = n - 1 (files pooled about their own means:
    n - files); correlated samples: :func:`effective_dof`.
    """
    var, dof = np.asarray(var_dps2, dtype=float), np.asarray(dof, dtype=float)
    return (dof * var / chisquare.quantile((1 + ci) / 2, dof),
            dof * var / chisquare.quantile((1 - ci) / 2, dof))


def effective_dof(x: np.ndarray, max_lag: int = 50) -> float:
    """Degrees of freedom of the sample variance of a correlated Gaussian series (Bartlett)::

        Var(s^2) = 2 sigma^4 (1 + 2 sum_k rho_k^2) / n   ->   dof = (n - 1) / (1 + 2 sum_{k=1}^{L} rho_k^2)

    with the sample autocorrelations rho_k up to L = ``max_lag``.
    """
    x = np.asarray(x, dtype=float) - np.mean(x)
    lags = min(max_lag, x.size - 2)
    c0 = np.dot(x, x)
    rho = np.array([np.dot(x[:-k], x[k:]) / c0 for k in range(1, lags + 1)])
    return float((x.size - 1) / (1.0 + 2.0 * np.sum(rho**2)))
