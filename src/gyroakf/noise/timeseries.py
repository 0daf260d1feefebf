"""Differencing, stationarity tests, AR order selection and the ARIMA state model.

Paper Eq. 2-4 and 9-10. With B the backward shift (B x_k = x_{k-1})::

    z_k = (1 - B)^d x_k                                         (Eq. 2)
    z_k = phi_1 z_{k-1} + ... + phi_n z_{k-n} + a_k,  a_k ~ N(0, sigma_a^2)   (Eq. 3, m = 0)
    (1 - phi_1 B - ... - phi_n B^n)(1 - B)^d x_k = a_k          (Eq. 4)

so x_k = Phi_1 x_{k-1} + ... + Phi_{n+d} x_{k-n-d} + a_k with the Phi_i read off the
product polynomial (Eq. 10). The Kalman filter's transition matrix is its companion form.
"""

from __future__ import annotations

import math
import warnings
from collections import Counter

import numpy as np
from numpy.polynomial import polynomial as P

from gyroakf.common import paper


def adf_test(x: np.ndarray) -> tuple[float, float, int]:
    """Augmented Dickey-Fuller test with a constant, the lag chosen by AIC::

        dx_k = alpha + gamma x_{k-1} + sum_{i=1..p} delta_i dx_{k-i} + e_k,   H0: gamma = 0

    p in 0..p_max, p_max = ceil(12 (nobs / 100)^(1/4)), by AIC with every p on the same
    sample (k > p_max): the nested fits of one QR (:func:`ols_nested`). The statistic is
    gamma / se(gamma) of the chosen p refitted on its own sample; the p-value is MacKinnon's
    (1994) response surface. The same definitions as statsmodels' ``adfuller(x, 'c',
    autolag='AIC')`` (tests compare the two), without one OLS fit per candidate p.
    Returns (statistic, p-value, p).
    """
    x = np.asarray(x, dtype=float)
    if x.size == 0 or x.max() == x.min():
        raise ValueError("the series is constant")
    p_max = min(int(np.ceil(12.0 * (x.size / 100.0) ** 0.25)), x.size // 2 - 2)
    if p_max < 0:
        raise ValueError(f"{x.size} samples are too few for the ADF regression")
    dx = np.diff(x)

    def design(p: int, lags: int) -> tuple[np.ndarray, np.ndarray]:
        """Regressand dx_k (k >= p) and columns [x_{k-1}, dx_{k-1..k-lags}, 1]."""
        cols = [x[p:-1]] + [dx[p - i:dx.size - i] for i in range(1, lags + 1)]
        return dx[p:], np.column_stack(cols + [np.ones(dx.size - p)])

    y, X = design(p_max, p_max)
    X = np.roll(X, 1, axis=1)  # constant first: the candidates are nested column prefixes
    fits = ols_nested(y, X, range(2, p_max + 3))
    p = min(fits, key=lambda f: (f["aic"], f["n"]))["n"] - 2
    fit = ols_nested(*design(p, p), [p + 2])[0]
    stat = float(fit["ar"][0] / fit["se"][0])
    return stat, mackinnon_p(stat), p


# MacKinnon (1994)'s response surface for the ADF tau statistic with a constant and one
# variable (N = 1), as statsmodels' adfvalues tabulates it: p = Phi(c0 + c1 t + c2 t^2 [+ c3 t^3]),
# the first polynomial up to TAU_STAR, the second above; p = 0 below TAU_MIN, 1 above TAU_MAX.
TAU_MIN, TAU_STAR, TAU_MAX = -18.83, -1.61, 2.74
TAU_SMALL_P = (2.1659, 1.4412, 3.8269e-2)
TAU_LARGE_P = (1.7339, 9.3202e-1, -1.2745e-1, -1.0368e-2)


def mackinnon_p(stat: float) -> float:
    """The ADF p-value of ``stat`` (constant, N = 1) from MacKinnon's (1994) response surface."""
    if stat > TAU_MAX:
        return 1.0
    if stat < TAU_MIN:
        return 0.0
    v = 0.0
    for c in reversed(TAU_SMALL_P if stat <= TAU_STAR else TAU_LARGE_P):
        v = v * stat + c
    return 0.5 * math.erfc(-v / math.sqrt(2.0))  # the standard normal CDF


# Kwiatkowski et al. (1992), Table 1: the level-stationarity test's upper-tail critical values.
KPSS_CRIT = (0.347, 0.463, 0.574, 0.739)
KPSS_P = (0.10, 0.05, 0.025, 0.01)


def kpss_test(x: np.ndarray) -> tuple[float, float, int]:
    """KPSS test of level stationarity (Kwiatkowski et al. 1992, eq. 10-11), H0: stationary::

        e_k = x_k - mean(x),  S_k = e_1 + ... + e_k,  gamma_i = sum_k e_k e_{k-i} / n
        KPSS = (sum_k S_k^2 / n^2) / s^2(l),  s^2(l) = gamma_0 + 2 sum_{i=1..l} (1 - i/(l+1)) gamma_i

    with the Bartlett-kernel lag l of Hobijn, Franses & Ooms (1998): c = floor(n^(2/9)),
    s0 = gamma_0 + 2 sum_{i<=c} gamma_i, s1 = 2 sum_{i<=c} i gamma_i,
    l = min(n - 1, floor(1.1447 ((s1/s0)^2)^(1/3) n^(1/3))). The p-value interpolates the
    10, 5, 2.5 and 1 % critical values linearly, so it is clipped to [0.01, 0.10]. The same
    definitions as statsmodels' ``kpss(x, 'c', nlags='auto')`` (tests compare the two).
    Returns (statistic, p-value, l).
    """
    e = np.asarray(x, dtype=float)
    n = e.size
    e = e - e.mean()

    def lag_sum(i: int) -> float:  # n gamma_i
        return np.dot(e[i:], e[: n - i])

    sum_sq = np.sum(e**2)
    s0, s1 = sum_sq / n, 0.0
    for i in range(1, int(np.power(n, 2.0 / 9.0)) + 1):
        g = lag_sum(i) / (n / 2.0)  # 2 gamma_i
        s0 += g
        s1 += i * g
    lags = min(int(1.1447 * np.power((s1 / s0) ** 2, 1.0 / 3.0) * np.power(n, 1.0 / 3.0)), n - 1)
    s_hat = sum_sq
    for i in range(1, lags + 1):
        s_hat += 2 * lag_sum(i) * (1.0 - (i / (lags + 1.0)))
    stat = float(np.sum(e.cumsum() ** 2) / n**2 / (s_hat / n))
    return stat, float(np.interp(stat, KPSS_CRIT, KPSS_P)), lags


def stationarity_tests(x: np.ndarray, max_d: int = 2) -> list[dict]:
    """ADF (:func:`adf_test`, H0: unit root) and KPSS (:func:`kpss_test`, H0:
    level-stationary) on x and its differences."""
    rows = []
    y = np.asarray(x, dtype=float) - np.mean(x)
    for d in range(max_d + 1):
        try:
            adf_stat, adf_p, _ = adf_test(y)
            kpss_stat, kpss_p, _ = kpss_test(y)
        except (ValueError, OverflowError, ZeroDivisionError, np.linalg.LinAlgError) as e:
            # Degenerate series (constant, exactly periodic): no test, recorded as NaN.
            warnings.warn(f"stationarity tests failed for d = {d}: {e}", stacklevel=2)
            adf_stat = adf_p = kpss_stat = kpss_p = np.nan
        rows.append({"d": d, "adf_stat": float(adf_stat), "adf_p": float(adf_p),
                     "kpss_stat": float(kpss_stat), "kpss_p": float(kpss_p)})
        y = np.diff(y)
    return rows


def choose_d(rows: list[dict], alpha: float = 0.05) -> int:
    """Smallest d at which ADF rejects a unit root and KPSS does not reject stationarity."""
    for r in rows:
        if r["adf_p"] < alpha and r["kpss_p"] > alpha:
            return r["d"]
    return rows[-1]["d"]


def overall_d(chosen: list[int]) -> int:
    """One d for all logs: the most common per-log :func:`choose_d`, ties to the larger d."""
    counts = Counter(chosen)
    return max(counts, key=lambda d: (counts[d], d))


def resolve_d(d, x_list: list[np.ndarray], alpha: float = 0.05,
              max_samples: int | None = None) -> int:
    """The difference order: ``d`` itself, or for 'auto' :func:`overall_d` of the ADF/KPSS
    choice on each log (first ``max_samples`` samples)."""
    if d != "auto":
        return int(d)
    return overall_d([choose_d(stationarity_tests(x[:max_samples]), alpha) for x in x_list])


def resolve_order(ar_order, fits: list[dict]) -> tuple[int, str]:
    """(n, how): a fixed ``ar_order``, or the best of :func:`select_order` ``fits`` by 'aic'
    or 'bic'."""
    if isinstance(ar_order, int):
        return ar_order, "fixed"
    return best_order(fits, ar_order), ar_order


def time_series_model(x_list: list[np.ndarray], d, ar_order, max_ar_order: int,
                      alpha: float = 0.05, max_test_samples: int | None = None) -> dict:
    """Stage Sec. 4.3.1 on the constant-rate logs: d (given, or 'auto' from the stationarity
    tests), the AR order (given, or by AIC / BIC over AR(1..max_ar_order) pooled), then
    :func:`arima_model`; adds 'criterion'."""
    d = resolve_d(d, x_list, alpha, max_test_samples)
    fits = [] if isinstance(ar_order, int) else select_order([np.diff(x, n=d) for x in x_list],
                                                            max_ar_order)
    n, criterion = resolve_order(ar_order, fits)
    return arima_model(x_list, d, n) | {"criterion": criterion}


def paper_model() -> dict:
    """The paper's ARIMA(3,1,0) and q (Eq. 9-10) in the form of :func:`arima_model`."""
    arima = expand_arima(paper.AR, paper.D)
    return {"d": paper.D, "n": paper.AR.size, "ar": paper.AR, "arima": arima,
            "phi": companion(arima), "q": paper.Q_DPS2}


def lagged(z: np.ndarray, n: int, start: int) -> tuple[np.ndarray, np.ndarray]:
    """Regression of z_k on z_{k-1..k-n} for k >= start (start >= n)."""
    y = z[start:]
    X = np.column_stack([z[start - i:z.size - i] for i in range(1, n + 1)])
    return y, X


def _r_factor(a: np.ndarray, block: int = 2048) -> np.ndarray:
    """R of the QR decomposition a = Q R of a tall matrix, by blocks (TSQR)::

        a = [a_1; ...; a_B],  a_i = Q_i R_i,  [R_1; ...; R_B] = Q' R  =>  a = diag(Q_i) Q' R

    Every step is an orthogonal transformation, so R is as accurate as LAPACK's of the whole
    matrix (equal up to the signs of its rows), and each block's QR fits in the cache: for
    the AR designs (10^5-10^6 rows, about ten columns) 3-7 times faster than one QR, which
    sweeps the whole matrix once per column.
    """
    n = a.shape[0] // block * block
    if n < 2 * block:
        return np.linalg.qr(a, mode="r")
    parts = np.linalg.qr(a[:n].reshape(-1, block, a.shape[1]), mode="r").reshape(-1, a.shape[1])
    return np.linalg.qr(np.vstack([parts, a[n:]]), mode="r")


def ols_nested(y: np.ndarray, X: np.ndarray, orders) -> list[dict]:
    """OLS of y on the first n columns of X, for each n in ``orders``, from one QR of [X y]::

        [X y] = Q [[R, t], [0, rho]],  beta_n = R_n^-1 t_{1..n},
        SSR_n = rho^2 + sum_{j > n} t_j^2,  Cov(beta_n) = s^2 R_n^-1 R_n^-T

    with s^2 = SSR_n / (nobs - n) (Q itself is never formed); log-likelihood, AIC and BIC
    as statsmodels' OLS without a constant: llf = -nobs/2 (log(2 pi SSR / nobs) + 1),
    AIC = -2 llf + 2 n, BIC = -2 llf + n log(nobs). Returns ar, se, sigma2 (SSR / nobs),
    aic, bic, nobs per n.
    """
    k = X.shape[1]
    r_aug = _r_factor(np.column_stack([X, y]))
    r, t, rho2 = r_aug[:k, :k], r_aug[:k, k], r_aug[k, k] ** 2 if r_aug.shape[0] > k else 0.0
    nobs = y.size
    out = []
    for n in orders:
        rn_inv = np.linalg.inv(r[:n, :n])
        beta = rn_inv @ t[:n]
        ssr = float(rho2 + t[n:] @ t[n:])
        se = np.sqrt(np.sum(rn_inv**2, axis=1) * ssr / (nobs - n))
        llf = -nobs / 2.0 * (np.log(2.0 * np.pi * ssr / nobs) + 1.0)
        out.append({"n": n, "ar": beta, "se": se, "sigma2": ssr / nobs,
                    "aic": float(-2.0 * llf + 2.0 * n), "bic": float(-2.0 * llf + n * np.log(nobs)),
                    "nobs": nobs})
    return out


def pooled_design(series: list[np.ndarray], n: int, start: int) -> tuple[np.ndarray, np.ndarray]:
    """The regression of every series' z_k on its own z_{k-1..k-n}, stacked."""
    ys, Xs = zip(*(lagged(np.asarray(z, float), n, start) for z in series))
    return np.concatenate(ys), np.vstack(Xs)


def fit_ar(series: list[np.ndarray], n: int, start: int | None = None) -> dict:
    """OLS AR(n) without intercept, pooled over several series (lags never cross series).

    ``start`` is the first regressand index of each series; a common ``start`` across
    orders makes AIC/BIC comparable. Returns ar, se, sigma2 (residual variance, ML),
    aic, bic, nobs (:func:`ols_nested`).
    """
    return ols_nested(*pooled_design(series, n, n if start is None else start), [n])[0]


def select_order(series: list[np.ndarray], max_n: int) -> list[dict]:
    """AIC and BIC of AR(1..max_n), all on the same sample (from index max_n of each
    series): the nested fits of one design matrix."""
    return ols_nested(*pooled_design(series, max_n, max_n), range(1, max_n + 1))


def expand_arima(ar: np.ndarray, d: int) -> np.ndarray:
    """Coefficients Phi_1..Phi_{n+d} of x_k on its past, from (1 - sum phi_i B^i)(1 - B)^d."""
    poly = np.r_[1.0, -np.asarray(ar, float)]
    for _ in range(d):
        poly = P.polymul(poly, [1.0, -1.0])
    return -poly[1:]


def companion(coeffs: np.ndarray) -> np.ndarray:
    """Companion matrix: first row the coefficients, identity below the diagonal."""
    m = len(coeffs)
    phi = np.zeros((m, m))
    phi[0] = coeffs
    phi[1:, :-1] = np.eye(m - 1)
    return phi


def ar_roots(ar: np.ndarray) -> np.ndarray:
    """Roots z of 1 - phi_1 z - ... - phi_n z^n; the AR part is stationary iff all abs(z) > 1."""
    return P.polyroots(np.r_[1.0, -np.asarray(ar, float)])


def residuals(x: np.ndarray, coeffs: np.ndarray) -> np.ndarray:
    """One-step prediction errors a_k = x_k - sum Phi_i x_{k-i} of the expanded model."""
    m = len(coeffs)
    _, X = lagged(np.asarray(x, float), m, m)
    return x[m:] - X @ coeffs


def autocorrelation(z: np.ndarray, nlags: int) -> np.ndarray:
    """Sample autocorrelation r(0..nlags) about the mean, the biased (1/N) estimator that
    keeps the sequence positive definite::

        r(k) = sum_t (z_t - zbar)(z_{t+k} - zbar) / sum_t (z_t - zbar)^2
    """
    z = np.asarray(z, float) - np.mean(z)
    if not 0 <= nlags < z.size:
        raise ValueError(f"{nlags} lags of {z.size} samples: need 0 <= nlags < samples")
    return np.array([np.dot(z[k:], z[:z.size - k]) for k in range(nlags + 1)]) / np.dot(z, z)


def lag1_autocorrelation(z: np.ndarray) -> float:
    """r(1) of a series about its mean; -0.5 for differenced white noise (an MA unit root)."""
    return float(autocorrelation(z, 1)[1])


def partial_autocorrelation(z: np.ndarray, nlags: int) -> np.ndarray:
    """Partial autocorrelation phi_kk (k = 0..nlags) by the Durbin-Levinson recursion on
    :func:`autocorrelation` (the Yule-Walker estimate, statsmodels' ``pacf(method='ywm')``)::

        phi_kk = (r(k) - sum_{j<k} phi_{k-1,j} r(k-j)) / v_{k-1},   v_k = v_{k-1} (1 - phi_kk^2)
        phi_kj = phi_{k-1,j} - phi_kk phi_{k-1,k-j}
    """
    r = autocorrelation(z, nlags)
    out, phi, v = np.ones(nlags + 1), np.empty(0), 1.0
    for k in range(1, nlags + 1):
        a = (r[k] - phi @ r[k - 1:0:-1]) / v
        phi = np.r_[phi - a * phi[::-1], a]
        v *= 1.0 - a * a
        out[k] = a
    return out


def best_order(fits: list[dict], criterion: str) -> int:
    """The AR order with the smallest 'aic' or 'bic' among :func:`select_order` fits."""
    return int(min(fits, key=lambda f: f[criterion])["n"])


def implied(ar: np.ndarray, z_list: list[np.ndarray]) -> dict:
    """What a fitted AR model implies: smallest root modulus, stationarity, and the mean
    lag-1 autocorrelation of the differenced data it was fitted to."""
    roots = np.abs(ar_roots(ar))
    return {"min_root_modulus": float(roots.min()), "ar_stationary": bool(np.all(roots > 1.0)),
            "diff_lag1_autocorr": float(np.mean([lag1_autocorrelation(z) for z in z_list]))}


def arima_model(x_list: list[np.ndarray], d: int, n: int) -> dict:
    """Sec. 4.3.1 as the paper does it: AR(n) pooled over the d-th differences of the
    constant-rate logs, expanded to ARIMA(n,d,0); each log's residual variance, and the
    process noise q = their mean (the paper's 0.0019).


    Examples
    --------
    ARIMA(3,1,0) of a random walk in white noise:

    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> x = 0.01 * np.cumsum(rng.standard_normal(20000)) + 0.1 * rng.standard_normal(20000)
    >>> m = arima_model([x], d=1, n=3)
    >>> m["arima"].size, round(m["q"], 3)
    (4, 0.013)
    """
    z = [np.diff(x, n=d) for x in x_list]
    f = fit_ar(z, n)
    arima = expand_arima(f["ar"], d)
    resid = [float(np.var(residuals(x, arima))) for x in x_list]
    return {"d": d, "n": n, "ar": f["ar"], "ar_se": f["se"], "sigma2": f["sigma2"], "arima": arima,
            "residual_var": resid, "q": float(np.mean(resid)), "implied": implied(f["ar"], z)}
