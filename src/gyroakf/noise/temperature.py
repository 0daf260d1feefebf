"""The bias of a static log against its temperature: a polynomial fit whose intervals respect
the sensor's coloured noise, the choice of its order, and its removal.

Model, with T the temperature in degC and T_ref its mean over the record::

    y_k = sum_{j=0}^{p} c_j (T_k - T_ref)^j + e_k,      p = 0..3

fitted by least squares on block means (``n_blocks`` of them: a thermal bias changes over
minutes, so nothing of it is lost, and the noise terms of interest live at the same long
times). The noise e of a MEMS sensor is white at short times and flicker (bias instability)
and random walk at long ones: strongly correlated, long-memory noise. The least-squares
intervals that take e as white are far too narrow, and so are the Newey-West (HAC) ones,
whose kernel assumes the correlation dies out within the bandwidth (flicker's does not: on a
one-hour record with a 15 degC swing the Newey-West 95 % intervals covered the truth 43 to
87 % of the time over bandwidths of 2 to 30 % of the record). So the intervals are from the
record's own noise model: the least-squares error is linear in the noise,
c_hat - c = (X'X)^-1 X' e, and its distribution is found by drawing e from the Allan noise
model (N white, B flicker, K random walk; :func:`gyroakf.noise.allan_fit.synthesize`) and
projecting each draw (:func:`coefficient_draws`). The model is fitted to the Allan variance
of the fit's residual *through* the regression (:func:`noise_model`): the residual lacks the
part of the noise the polynomial absorbed (its slowest part, which dominates the
coefficients' error), so each term's basis is the mean Allan variance of its residual,
E AVAR((I - H) e_k)(tau), not its free-running one.

The order is the lowest whose omitted coefficients the cubic fit does not reject (joint
Wald test of c_{p+1..3} = 0 with the model covariance, at ``level``; :func:`select_order`):
an information criterion such as BIC counts samples as independent and, on this noise,
keeps every order a wandering bias can mimic.
"""

from __future__ import annotations

import numpy as np

from gyroakf.common.units import K_AT_0_DEGC

from .allan import log_taus, oadev
from .allan_fit import synthesize

MAX_ORDER = 3
NOISE_TERMS = "NBK"  # the terms of the noise model: white, flicker, random walk
Z_95 = 1.959963984540054  # the standard normal's 97.5 % quantile
# Temperatures a sensor works at, by unit: degC -60..150 (industrial to automotive ranges
# with margin) is 213..423 K; the two ranges do not overlap, so the data tell one from the other.
DEGC_RANGE = (-60, 150)  # degC
PLAUSIBLE = {"degC": DEGC_RANGE, "K": tuple(t + K_AT_0_DEGC for t in DEGC_RANGE)}


def temperature_unit(temp: np.ndarray, declared: str = "auto") -> str:
    """The temperature's unit, 'degC' or 'K', from its values: every value inside one
    range of :data:`PLAUSIBLE` names it. ValueError, saying why, when the values fit neither
    range, contradict ``declared`` ('degC', 'K' or 'auto'), or are constant (no fit can be
    made against a constant).

    Examples
    --------
    >>> import numpy as np
    >>> temperature_unit(np.array([298.1, 301.4]))
    'K'
    >>> temperature_unit(np.array([25.0, 28.5]), "degC")
    'degC'
    """
    t = np.asarray(temp, dtype=float)
    lo, hi = float(np.min(t)), float(np.max(t))
    found = [u for u, (a, b) in PLAUSIBLE.items() if a <= lo and hi <= b]
    if not found:
        raise ValueError(f"values {lo:.4g} to {hi:.4g} are no sensor temperature in degC "
                         f"({PLAUSIBLE['degC'][0]:g} to {PLAUSIBLE['degC'][1]:g}) or in K: is it the "
                         "temperature column?")
    if declared not in ("auto", found[0]):
        raise ValueError(f"declared {declared} but the values {lo:.4g} to {hi:.4g} look like {found[0]}"
                         f"{' (kelvin)' if found[0] == 'K' else ''}: check the temperature unit")
    if not hi > lo:
        raise ValueError(f"constant ({lo:g} in every sample): no bias can be fitted against it")
    return found[0]


def to_degc(temp: np.ndarray, unit: str) -> np.ndarray:
    """Temperatures in degC from 'degC' or 'K'."""
    return np.asarray(temp, dtype=float) - (K_AT_0_DEGC if unit == "K" else 0.0)


def block_means(x: np.ndarray, n_blocks: int) -> np.ndarray:
    """Means of consecutive blocks of m = max(1, n // n_blocks) samples (the tail that fills
    no block dropped)."""
    x = np.asarray(x, dtype=float)
    m = max(1, x.size // n_blocks)
    k = x.size // m
    return x[:k * m].reshape(k, m).mean(axis=1)


def design(temp_degc: np.ndarray, t_ref_degc: float, order: int) -> np.ndarray:
    """The regressors [1, (T - T_ref), ..., (T - T_ref)^order], one row per sample."""
    return np.vander(np.asarray(temp_degc, float) - t_ref_degc, order + 1, increasing=True)


def noise_draws(k: int, fs_hz: float, terms: dict, draws: int, rng: np.random.Generator) -> np.ndarray:
    """``draws`` records of k samples at fs_hz of the noise model (IEEE 952 ``terms``, units of
    :data:`gyroakf.noise.ieee952.UNITS`; only N, B, K: a ramp is no noise), one a row."""
    kept = {t: terms.get(t, 0.0) for t in NOISE_TERMS}
    return np.stack([synthesize(k, fs_hz, kept, rng) for _ in range(draws)])


def residual_basis(X: np.ndarray, fs_hz: float, taus: np.ndarray, draws: int,
                   rng: np.random.Generator) -> np.ndarray:
    """E AVAR((I - H) e_t)(tau) for each term t of :data:`NOISE_TERMS` at unit value (1 in
    its IEEE 952 unit), H = X (X'X)^-1 X' the least-squares projection, averaged over
    ``draws`` records: a column per term, a row per tau."""
    hat = X @ np.linalg.pinv(X)
    out = np.empty((taus.size, len(NOISE_TERMS)))
    for j, t in enumerate(NOISE_TERMS):
        e = noise_draws(X.shape[0], fs_hz, {t: 1.0}, draws, rng)
        r = e - e @ hat.T
        out[:, j] = np.mean([oadev(ri, fs_hz, taus)[1] ** 2 for ri in r], axis=0)
    return out


def noise_model(resid: np.ndarray, X: np.ndarray, fs_hz: float, draws: int = 20,
                seed: int = 0) -> dict:
    """The N, B, K (IEEE 952 units) whose noise, passed through the regression, has the
    Allan variance of the residual ``resid`` of the fit with regressors X (samples at fs_hz)::

        AVAR_resid(tau) = sum_t theta_t^2 E AVAR((I - H) e_t)(tau)

    (the expectations by :func:`residual_basis`), theta^2 >= 0 by non-negative least squares
    on relative residuals (each tau alike, as :mod:`gyroakf.noise.allan_fit`'s joint fit
    weighs them)."""
    from scipy.optimize import nnls

    taus = log_taus(resid.size, fs_hz)
    tau, dev = oadev(resid, fs_hz, taus)
    basis = residual_basis(X, fs_hz, tau, draws, np.random.default_rng(seed))
    theta2, _ = nnls(basis / (dev**2)[:, None], np.ones(tau.size))
    return {t: float(np.sqrt(v)) for t, v in zip(NOISE_TERMS, theta2)}


def coefficient_draws(X: np.ndarray, noise: np.ndarray) -> np.ndarray:
    """The least-squares coefficients' errors for each noise record (a row of ``noise``)::

        c_hat - c = (X'X)^-1 X' e

    one row per record: their spread is the coefficients' sampling distribution under the
    noise model."""
    return noise @ np.linalg.pinv(X).T


def select_order(coef: np.ndarray, cov: np.ndarray, level: float = 0.05) -> tuple[int, list[float]]:
    """The lowest order p whose omitted coefficients the full fit (``coef`` of order
    len - 1, covariance ``cov``) does not reject::

        W_p = c_{p+1..}' V_{p+1..}^-1 c_{p+1..}  ~ chi2(len - 1 - p)    under c_{p+1..} = 0

    p the first with P(chi2 > W_p) > ``level``; returns (p, the p-values of p = 0..len-2).

    Examples
    --------
    A clear slope and nothing above it: order 1.

    >>> import numpy as np
    >>> select_order(np.array([0.1, 2.0, 0.01, 0.0]), np.eye(4) * 0.01)[0]
    1
    """
    from scipy.stats import chi2

    top = coef.size - 1
    pvalues = []
    for p in range(top):
        c, v = coef[p + 1:], cov[p + 1:, p + 1:]
        pvalues.append(float(chi2.sf(float(c @ np.linalg.solve(v, c)), top - p)))
    return next((p for p, pv in enumerate(pvalues) if pv > level), top), pvalues


def fit_bias_temperature(y: np.ndarray, temp_degc: np.ndarray, fs_hz: float, max_order: int = MAX_ORDER,
                         n_blocks: int = 2048, draws: int = 1000, level: float = 0.05,
                         seed: int = 0) -> dict:
    """Bias against temperature of a static record ``y`` (any unit: deg/s, m/s^2) with its
    temperature in degC at each sample (module docstring): the order chosen by
    :func:`select_order` from the order-``max_order`` fit, its coefficients with 95 %
    intervals from the noise model (:func:`noise_model`, :func:`coefficient_draws`), and the
    bias change over the measured range, f(T_max) - f(T_min) with its interval (linear in c)
    and the fitted curve's peak to peak there.

    Returns order, t_ref_degc, t_min_degc, t_max_degc, coef, lo, hi, sd (index j: the
    coefficient of (T - T_ref)^j, in y's unit per degC^j), cov, change, change_lo, change_hi,
    peak_to_peak, pvalues (of :func:`select_order`), noise (the model's N, B, K in IEEE 952
    units of y's base unit), block_s (the blocks' length), n_blocks. ValueError for a constant temperature.

    Examples
    --------
    A bias of 0.002 deg/s per degC over a 15 degC ramp, in white noise of 0.05 deg/s:

    >>> import numpy as np
    >>> rng = np.random.default_rng(1)
    >>> temp = np.linspace(20.0, 35.0, 200_000)
    >>> y = 0.002 * temp + 0.05 * rng.standard_normal(temp.size)
    >>> r = fit_bias_temperature(y, temp, 100.0, draws=200)
    >>> r["order"], bool(r["lo"][1] < 0.002 < r["hi"][1])
    (1, True)
    """
    y, temp = np.asarray(y, float), np.asarray(temp_degc, float)
    if not np.ptp(temp) > 0:
        raise ValueError("the temperature is constant: no bias can be fitted against it")
    m = max(1, y.size // n_blocks)
    yb, tb = block_means(y, n_blocks), block_means(temp, n_blocks)
    fs_b = fs_hz / m
    t_ref = float(np.mean(tb))
    X = design(tb, t_ref, max_order)
    coef = np.linalg.lstsq(X, yb, rcond=None)[0]
    noise = noise_model(yb - X @ coef, X, fs_b, seed=seed)
    e = noise_draws(yb.size, fs_b, noise, draws, np.random.default_rng(seed + 1))
    order, pvalues = select_order(coef, np.cov(coefficient_draws(X, e), rowvar=False), level)
    X = X[:, :order + 1]
    coef = np.linalg.lstsq(X, yb, rcond=None)[0]
    err = coefficient_draws(X, e)
    cov = np.atleast_2d(np.cov(err, rowvar=False))
    sd = np.sqrt(np.diag(cov))
    t_min, t_max = float(np.min(temp)), float(np.max(temp))
    g = (design([t_max], t_ref, order) - design([t_min], t_ref, order))[0]
    change, change_sd = float(g @ coef), float(np.sqrt(g @ cov @ g))
    curve = design(np.linspace(t_min, t_max, 201), t_ref, order) @ coef
    return {"order": order, "t_ref_degc": t_ref, "t_min_degc": t_min, "t_max_degc": t_max,
            "coef": coef, "lo": coef - Z_95 * sd, "hi": coef + Z_95 * sd, "sd": sd, "cov": cov,
            "change": change, "change_lo": change - Z_95 * change_sd, "change_hi": change + Z_95 * change_sd,
            "peak_to_peak": float(np.ptp(curve)), "pvalues": pvalues, "noise": noise, "block_s": m / fs_hz,
            "n_blocks": n_blocks}


def thermal_bias(fit: dict, temp_degc: np.ndarray) -> np.ndarray:
    """The fitted bias change at each temperature, relative to T_ref::

        b(T) = sum_{j>=1} c_j (T - T_ref)^j

    (c_0, a constant, changes no Allan variance and is left in the data)."""
    X = design(temp_degc, fit["t_ref_degc"], fit["order"])
    return X[:, 1:] @ np.asarray(fit["coef"])[1:]


def compensate(y: np.ndarray, temp_degc: np.ndarray, fit: dict) -> np.ndarray:
    """The record with its fitted thermal bias removed: y - b(T) (:func:`thermal_bias`).

    Examples
    --------
    >>> import numpy as np
    >>> fit = {"order": 1, "t_ref_degc": 25.0, "coef": np.array([0.0, 0.01])}
    >>> compensate(np.array([1.0, 1.0]), np.array([25.0, 35.0]), fit).tolist()
    [1.0, 0.9]
    """
    return np.asarray(y, float) - thermal_bias(fit, temp_degc)

