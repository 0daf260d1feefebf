"""Gyro calibration against a reference rate (encoder or rate-table command).

Model, with w the reference rate in deg/s (after its declared unit and sign)::

    y_k = b + k w_k + e_k,     k = sign * scale,  scale > 0

fitted by ordinary least squares. The noise e_k of a MEMS gyro is coloured (AR terms, bias
drift), so the standard errors are heteroskedasticity-and-autocorrelation consistent
(Newey-West, Bartlett kernel), not the white-noise OLS ones that would be far too small.
The calibrated output, on the reference's axis and unit, is ``(y - b) / k``.

With a time offset (:func:`fit_calibration_delay`)::

    y_k = b + k w(t_k - d) + e_k,      d > 0: the gyro lags the reference

The delay is applied to the *reference*, a low-noise, smooth signal, by a fractional shift
(:func:`delay_reference`); shifting the gyro instead would interpolate its noise and bias its
variance low (linear interpolation half-way between samples halves white noise's variance).
An unmodelled delay d adds (dw/dt)^2 d^2 to the residual variance, which on a rig moving at
hundreds of deg/s dwarfs the noise. A gyro logged with sample-and-hold (each sensor value
repeated h times) is seen on average (h - 1) / 2 samples late: that part of d is the logger's.
"""

from __future__ import annotations

import numpy as np

from gyroakf.common.units import DPS_PER_RPM, MS_PER_S, RPS_PER_DPS

# deg/s per unit of each named reference unit.
DPS_PER_UNIT = {"dps": 1.0, "rps": 1.0 / RPS_PER_DPS, "rpm": DPS_PER_RPM}


def dps_per_unit(unit: str | float) -> float:
    """deg/s per reference unit: 'dps', 'rps' (rad/s), 'rpm', or a number (deg/s per unit)."""
    if isinstance(unit, str):
        return DPS_PER_UNIT[unit]
    return float(unit)


def reference_to_dps(values: np.ndarray, unit: str | float = "dps", sign: int = 1) -> np.ndarray:
    """Reference readings converted to deg/s on the gyro's sign convention."""
    return np.asarray(values, dtype=float) * dps_per_unit(unit) * sign


def newey_west_lags(n: int) -> int:
    """Bandwidth 4 (n/100)^(2/9) (Newey and West 1994)."""
    return int(np.floor(4.0 * (n / 100.0) ** (2.0 / 9.0)))


def hac_covariance(X: np.ndarray, e: np.ndarray, lags: int) -> np.ndarray:
    """Newey-West covariance of least-squares coefficients with regressors (or Jacobian) X and
    residuals e: (X'X)^-1 S (X'X)^-1, S = sum_{l=-L..L} (1 - abs(l)/(L+1)) sum_k x_k e_k e_{k-l} x_{k-l}'."""
    xtx_inv = np.linalg.inv(X.T @ X)
    u = X * e[:, None]
    S = u.T @ u
    for lag in range(1, lags + 1):
        g = u[lag:].T @ u[:-lag]
        S += (1.0 - lag / (lags + 1.0)) * (g + g.T)
    return xtx_inv @ S @ xtx_inv


def fit_calibration(gyro_dps: np.ndarray, ref_dps: np.ndarray, hac_lags: int | None = None) -> dict:
    """Least-squares bias, scale and sign of the gyro against the reference.

    beta = (X'X)^-1 X'y with X = [1, w];  Cov(beta) from :func:`hac_covariance` (Newey-West).
    Returns bias_dps, scale, sign, their standard errors (bias_se_dps, scale_se),
    residual_var_dps2, n, hac_lags and ref_span_dps (max - min of the reference).

    Examples
    --------
    A gyro with a bias of 0.3 deg/s and a scale of 1.01 on four rate-table plateaus:

    >>> import numpy as np
    >>> ref = np.repeat([-40.0, -20.0, 20.0, 40.0], 500)
    >>> gyro = 0.3 + 1.01 * ref + 0.1 * np.random.default_rng(2).standard_normal(ref.size)
    >>> c = fit_calibration(gyro, ref)
    >>> round(c["bias_dps"], 2), round(c["scale"], 3), c["sign"]
    (0.29, 1.01, 1)
    """
    y = np.asarray(gyro_dps, dtype=float)
    w = np.asarray(ref_dps, dtype=float)
    n = y.size
    span = float(w.max() - w.min())
    if span <= 0:
        raise ValueError("the reference is constant: scale and bias cannot be separated")
    X = np.column_stack([np.ones(n), w])
    beta = np.linalg.lstsq(X, y, rcond=None)[0]
    e = y - X @ beta
    L = newey_west_lags(n) if hac_lags is None else int(hac_lags)
    cov = hac_covariance(X, e, L)
    k = float(beta[1])
    return {"bias_dps": float(beta[0]), "scale": abs(k), "sign": 1 if k >= 0 else -1,
            "bias_se_dps": float(np.sqrt(cov[0, 0])), "scale_se": float(np.sqrt(cov[1, 1])),
            "residual_var_dps2": float(np.var(e, ddof=2)), "n": n, "hac_lags": L,
            "ref_span_dps": span}


def delay_reference(ref: np.ndarray, delay_samples: float) -> np.ndarray:
    """The reference delayed by a (fractional) number of samples, w(t_k - d), by a phase
    shift in the frequency domain: W(f) exp(-2 pi i f d). The record is mirrored first
    (x, reversed x), so that it is continuous around the circle and the ends do not ring;
    within d of either end the result is the mirror image, not data (fit on the interior)."""
    return _delayer(ref)(delay_samples)


def _delayer(ref: np.ndarray):
    """d -> :func:`delay_reference` (ref, d), the mirrored record's spectrum computed once
    (the delay search evaluates a dozen d)."""
    x = np.asarray(ref, dtype=float)
    n, size = x.size, 2 * x.size
    spectrum = np.fft.rfft(np.r_[x, x[::-1]])
    phase = -2j * np.pi * np.fft.rfftfreq(size)
    return lambda d: np.fft.irfft(spectrum * np.exp(phase * d), size)[:n]


def _ols_rss(y: np.ndarray, w: np.ndarray) -> float:
    """Residual sum of squares of y on [1, w]: Syy - Swy^2 / Sww about the means."""
    yc, wc = y - y.mean(), w - w.mean()
    sww = float(wc @ wc)
    return float(yc @ yc - (wc @ yc) ** 2 / sww) if sww > 0 else float(yc @ yc)


def fit_calibration_delay(gyro_dps: np.ndarray, ref_dps: np.ndarray, fs_hz: float,
                          max_delay_s: float = 0.1, hac_lags: int | None = None) -> dict:
    """Bias, scale, sign and time offset of the gyro against the reference, jointly::

        y_k = b + k w(t_k - d) + e_k,   k = sign scale,   |d| <= max_delay_s

    d by least residual sum of squares: first over whole-sample lags (the peak of the squared
    cross-correlation of y with the shifted reference), then refined between the neighbours
    of the best lag by bounded Brent search on the fractional shift of :func:`delay_reference`;
    b and k are the least-squares fit at that d. Only the interior samples, ceil(max_delay fs)
    + 1 from either end, enter the fit, the same ones at every trial d. Standard errors of
    (b, k, d) from :func:`hac_covariance` on the Gauss-Newton Jacobian J = [1, w_d, -k dw_d/dk]
    at the optimum (the delta method for the nonlinear d).

    Returns what :func:`fit_calibration` does (n the interior samples), plus delay_ms,
    delay_se_ms (positive when the gyro lags the reference), delay_at_limit (the minimum is at
    the search range's end: widen it) and max_delay_ms.
    """
    from scipy.optimize import minimize_scalar  # slow to import: here only

    y = np.asarray(gyro_dps, dtype=float)
    w = np.asarray(ref_dps, dtype=float)
    n = y.size
    max_lag = int(np.ceil(max_delay_s * fs_hz))
    m = max_lag + 1
    if n - 2 * m < 10:
        raise ValueError(f"{n} samples are too few for a delay search of +-{MS_PER_S * max_delay_s:g} ms")
    inner = slice(m, n - m)
    yi = y[inner]
    if not float(np.ptp(w[inner])) > 0:
        raise ValueError("the reference is constant: scale and bias cannot be separated")
    lags = np.arange(-max_lag, max_lag + 1)
    rss = np.array([_ols_rss(yi, w[m - L:n - m - L]) for L in lags])
    i = int(np.argmin(rss))
    lo, hi = float(lags[max(i - 1, 0)]), float(lags[min(i + 1, lags.size - 1)])
    if hi > lo:
        delayed = _delayer(w)
        best = minimize_scalar(lambda d: _ols_rss(yi, delayed(d)[inner]), bounds=(lo, hi),
                               method="bounded", options={"xatol": 1e-4})
        d = float(best.x) if best.fun <= rss[i] else float(lags[i])
    else:
        d = float(lags[i])
    wd = delay_reference(w, d)
    cal = fit_calibration(yi, wd[inner], hac_lags)
    k = cal["sign"] * cal["scale"]
    e = yi - cal["bias_dps"] - k * wd[inner]
    dwd = np.gradient(wd)[inner]  # per sample
    J = np.column_stack([np.ones(yi.size), wd[inner], -k * dwd])
    se_d = np.nan
    if float(dwd @ dwd) > 0:
        cov = hac_covariance(J, e, cal["hac_lags"])
        cal["bias_se_dps"], cal["scale_se"] = float(np.sqrt(cov[0, 0])), float(np.sqrt(cov[1, 1]))
        se_d = float(np.sqrt(cov[2, 2]))
    cal["residual_var_dps2"] = float(np.var(e, ddof=3))
    return cal | {"delay_ms": MS_PER_S * d / fs_hz, "delay_se_ms": MS_PER_S * se_d / fs_hz,
                  "delay_at_limit": bool(abs(d) >= max_lag - 1e-3) and max_lag > 0,
                  "max_delay_ms": MS_PER_S * max_delay_s}


def aligned_residual(gyro_dps: np.ndarray, ref_dps: np.ndarray, cal: dict, fs_hz: float) -> dict:
    """The gyro's residual against the reference delayed by the fitted d (a fit of
    :func:`fit_calibration_delay`, or of :func:`fit_calibration`: no delay)::

        e_k = y_k - b - k w(t_k - d)

    in the gyro's own units, so that its variance is the gyro's output noise, as a rate
    table's Table 1 measures it (divide by k^2 for the calibrated output's).

    Returns {residual_dps, ref_dps (the delayed reference), ref_rate_dps_per_s (dw/dt of it),
    valid (samples not within the delay search's margin of either end)}."""
    d = cal.get("delay_ms", 0.0) * fs_hz / MS_PER_S
    wd = delay_reference(ref_dps, d) if d else np.asarray(ref_dps, dtype=float)
    margin = int(np.ceil(cal.get("max_delay_ms", 0.0) * fs_hz / MS_PER_S)) + 1 if "delay_ms" in cal else 0
    valid = np.zeros(wd.size, bool)
    valid[margin:wd.size - margin] = True
    k = cal["sign"] * cal["scale"]
    return {"residual_dps": np.asarray(gyro_dps, dtype=float) - cal["bias_dps"] - k * wd, "ref_dps": wd,
            "ref_rate_dps_per_s": np.gradient(wd) * fs_hz, "valid": valid}


def residual_log(t_s: np.ndarray, gyro_dps: np.ndarray, ref_dps: np.ndarray, fs_hz: float,
                 max_delay_s: float) -> dict:
    """A changing-rate log as noise only, to stand in for constant-rate logs where a rig has
    none: its :func:`aligned_residual` after :func:`fit_calibration_delay`, over the samples
    not within the delay search's margin of either end. Returns {t_s, rate_dps (the residual),
    ref_dps (the delayed reference)}."""
    a = aligned_residual(gyro_dps, ref_dps, fit_calibration_delay(gyro_dps, ref_dps, fs_hz, max_delay_s),
                         fs_hz)
    v = a["valid"]
    return {"t_s": np.asarray(t_s, dtype=float)[v], "rate_dps": a["residual_dps"][v],
            "ref_dps": a["ref_dps"][v]}


def delay_consistency(delay_ms: np.ndarray, delay_se_ms: np.ndarray) -> dict:
    """Do the runs of one rig share one delay? Inverse-variance mean and its SE, and
    chi2 = sum ((d_i - mean) / se_i)^2 on runs - 1 degrees of freedom; consistent when chi2
    is below its 99 % quantile (one run: consistent by definition)."""
    from gyroakf.common.chisquare import quantile

    d, se = np.asarray(delay_ms, dtype=float), np.asarray(delay_se_ms, dtype=float)
    ok = np.isfinite(d) & np.isfinite(se) & (se > 0)
    d, se = d[ok], se[ok]
    if d.size == 0:
        return {"runs": 0, "mean_ms": np.nan, "se_ms": np.nan, "chi2": np.nan, "consistent": False,
                "min_ms": np.nan, "max_ms": np.nan}
    wt = 1.0 / se**2
    mean = float((wt * d).sum() / wt.sum())
    chi2 = float((wt * (d - mean) ** 2).sum())
    consistent = d.size == 1 or chi2 <= float(quantile(0.99, d.size - 1))
    return {"runs": int(d.size), "mean_ms": mean, "se_ms": float(wt.sum() ** -0.5), "chi2": chi2,
            "consistent": bool(consistent), "min_ms": float(d.min()), "max_ms": float(d.max())}


def hold_delay_ms(hold_samples: int, fs_hz: float) -> float:
    """Mean age of a held value: a sensor value repeated h times is, over its h logged
    samples, 0, 1, ..., h - 1 samples old, (h - 1) / 2 on average."""
    return MS_PER_S * (hold_samples - 1) / 2.0 / fs_hz


def apply_calibration(gyro_dps: np.ndarray, cal: dict) -> np.ndarray:
    """Gyro output on the reference's scale and sign: (y - b) / (sign * scale)."""
    return (np.asarray(gyro_dps, dtype=float) - cal["bias_dps"]) / (cal["sign"] * cal["scale"])


def calibration_warnings(cal: dict, source: str, scale_tolerance: float) -> list[str]:
    """Messages for a fit that points at a unit or sign mix-up: a negative sign, or a scale
    further than ``scale_tolerance`` from 1 (naming the unit ratio it matches, if any)."""
    out = []
    if cal.get("delay_at_limit"):
        out.append(f"{source}: the fitted delay {cal['delay_ms']:.4g} ms is at the end of the search "
                   f"range (+-{cal['max_delay_ms']:g} ms): widen calibration.max_delay_ms")
    if cal["sign"] < 0:
        out.append(f"{source}: the gyro runs opposite to the reference (fitted scale "
                   f"{-cal['scale']:.4g}); set reference_sign: -1 if that is the rig's convention")
    s = cal["scale"]
    if abs(s - 1.0) > scale_tolerance:
        hint = ""
        for ratio, what in unit_ratios().items():
            if abs(s / ratio - 1.0) < scale_tolerance:
                hint = f"; {what}"
                break
        out.append(f"{source}: fitted gyro/reference scale {s:.4g} +- {cal['scale_se']:.2g} is far "
                   f"from 1{hint}")
    return out


def unit_ratios() -> dict[float, str]:
    """Gyro/reference scale of each plausible unit mix-up (reference declared as A, really B)."""
    out = {}
    names = {"dps": "deg/s", "rps": "rad/s", "rpm": "rpm"}
    for declared, dec_f in DPS_PER_UNIT.items():
        for actual, act_f in DPS_PER_UNIT.items():
            if declared != actual:
                out[act_f / dec_f] = (f"the reference looks like {names[actual]} "
                                      f"(declared {names[declared]})")
    return out
