"""Gyro calibration against a reference rate (encoder or rate-table command).

Model, with w the reference rate in deg/s (after its declared unit and sign)::

    y_k = b + k w_k + e_k,     k = sign * scale,  scale > 0

fitted by ordinary least squares. The noise e_k of a MEMS gyro is coloured (AR terms, bias
drift), so the standard errors are heteroskedasticity-and-autocorrelation consistent
(Newey-West, Bartlett kernel), not the white-noise OLS ones that would be far too small.
The calibrated output, on the reference's axis and unit, is ``(y - b) / k``.
"""

from __future__ import annotations

import numpy as np

from .units import DPS_PER_RPM, RPS_PER_DPS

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


def fit_calibration(gyro_dps: np.ndarray, ref_dps: np.ndarray, hac_lags: int | None = None) -> dict:
    """Least-squares bias, scale and sign of the gyro against the reference.

    beta = (X'X)^-1 X'y with X = [1, w];  Cov(beta) = (X'X)^-1 S (X'X)^-1 with
    S = sum_{l=-L..L} (1 - abs(l)/(L+1)) sum_k x_k e_k e_{k-l} x_{k-l}'  (Newey-West).
    Returns bias_dps, scale, sign, their standard errors (bias_se_dps, scale_se),
    residual_var_dps2, n, hac_lags and ref_span_dps (max - min of the reference).
    """
    y = np.asarray(gyro_dps, dtype=float)
    w = np.asarray(ref_dps, dtype=float)
    n = y.size
    span = float(w.max() - w.min())
    if span <= 0:
        raise ValueError("the reference is constant: scale and bias cannot be separated")
    X = np.column_stack([np.ones(n), w])
    xtx_inv = np.linalg.inv(X.T @ X)
    beta = xtx_inv @ (X.T @ y)
    e = y - X @ beta
    L = newey_west_lags(n) if hac_lags is None else int(hac_lags)
    u = X * e[:, None]
    S = u.T @ u
    for lag in range(1, L + 1):
        g = u[lag:].T @ u[:-lag]
        S += (1.0 - lag / (L + 1.0)) * (g + g.T)
    cov = xtx_inv @ S @ xtx_inv
    k = float(beta[1])
    return {"bias_dps": float(beta[0]), "scale": abs(k), "sign": 1 if k >= 0 else -1,
            "bias_se_dps": float(np.sqrt(cov[0, 0])), "scale_se": float(np.sqrt(cov[1, 1])),
            "residual_var_dps2": float(np.var(e, ddof=2)), "n": n, "hac_lags": L,
            "ref_span_dps": span}


def apply_calibration(gyro_dps: np.ndarray, cal: dict) -> np.ndarray:
    """Gyro output on the reference's scale and sign: (y - b) / (sign * scale)."""
    return (np.asarray(gyro_dps, dtype=float) - cal["bias_dps"]) / (cal["sign"] * cal["scale"])


def calibration_warnings(cal: dict, source: str, scale_tolerance: float) -> list[str]:
    """Messages for a fit that points at a unit or sign mix-up: a negative sign, or a scale
    further than ``scale_tolerance`` from 1 (naming the unit ratio it matches, if any)."""
    out = []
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
