"""Haar wavelet variance (MODWT) of rate samples and the closed-form Haar WV of the
processes of a MEMS gyro's error (Percival & Walden 2000, ch. 8; Guerrier et al., JASA 2013).

The Haar MODWT wavelet coefficient at level j (scale tau_j = 2^j samples, m = 2^(j-1)) is the
difference of the means of two adjacent blocks of m samples, halved::

    W_{j,t} = (1 / 2^j) (sum_{l=0}^{m-1} y_{t-l} - sum_{l=m}^{2m-1} y_{t-l})

The wavelet variance nu^2_j is the mean of W_{j,t}^2 over the M_j = N - 2^j + 1 coefficients
that do not touch the record's ends (boundary coefficients removed). With the angle
x_i = sum_{k<i} y_k it is (x_{t+2m} - 2 x_{t+m} + x_t)^2 / 2^{2j}, the overlapping Allan
variance's term, so nu^2_j = AVAR(m) / 2 exactly, and the same compiled O(N) pass per scale
(:func:`gyroakf.noise.allan.oadev`, unthinned) computes it.

The interval is the ``wv`` R package's ("eta3"): a chi-square with eta_j = max(M_j / 2^j, 1)
degrees of freedom, [eta nu^2 / chi2_{1-a/2}(eta), eta nu^2 / chi2_{a/2}(eta)].

Parameters of the processes are per sample (as in ``gmwm``/``simts``), rates in deg/s:
WN ``sigma2`` (white noise variance), QN ``q2`` (y_t = e_t - e_{t-1}, var e = q2), RW
``gamma2`` (increment variance of a random walk), DR ``omega`` (y_t = omega t, t in samples),
GM ``sigma2`` (stationary variance) and ``tau_s`` (correlation time; the AR(1) coefficient is
phi = exp(-1 / (fs tau_s))).
"""

from __future__ import annotations

import math

import numpy as np

from gyroakf.common import chisquare
from gyroakf.common.jit import numba

from . import allan

UNITS = {("WN", "sigma2"): "(deg/s)^2", ("QN", "q2"): "(deg/s)^2", ("RW", "gamma2"): "(deg/s)^2",
         ("DR", "omega"): "deg/s", ("GM", "sigma2"): "(deg/s)^2", ("GM", "tau_s"): "s"}


def default_levels(n: int) -> int:
    """floor(log2(N) - 1) levels, the ``wv`` package's default for the MODWT."""
    return max(1, math.floor(math.log2(n) - 1))


def haar_wv(y: np.ndarray, levels: int | None = None, alpha: float = 0.05) -> dict:
    """Haar MODWT wavelet variance of rate samples at scales 2^1 .. 2^J samples (J =
    ``levels``, default :func:`default_levels`; scales needing more than N samples dropped),
    with (1 - alpha) chi-square intervals of eta_j = max(M_j / 2^j, 1) degrees of freedom.

    Returns arrays level, tau (samples), wv, lo, hi (units of y squared), n_coef (M_j), eta;
    and alpha.

    Examples
    --------
    White noise of variance sigma^2 has nu^2(tau) = sigma^2 / tau (:func:`wn_wv`):

    >>> import numpy as np
    >>> y = 0.05 * np.random.default_rng(1).standard_normal(100_000)
    >>> wv = haar_wv(y, levels=4)
    >>> wv["tau"].tolist()
    [2, 4, 8, 16]
    >>> np.round(wv["wv"] / wn_wv(0.05**2, wv["tau"]), 2).tolist()
    [1.0, 1.0, 0.98, 0.98]
    """
    y = np.asarray(y, dtype=float)
    levels = default_levels(y.size) if levels is None else int(levels)
    level = np.arange(1, levels + 1)
    level = level[2.0**level <= y.size]
    if level.size == 0:
        raise ValueError(f"{y.size} samples give no wavelet scale (2 needed)")
    tau = 2**level
    # oadev at fs = 1: AVAR at m = tau/2 samples, every term summed (no thinning).
    _, dev = allan.oadev(y, 1.0, tau / 2.0, max_terms=np.iinfo(np.int64).max)
    wv = dev**2 / 2.0
    n_coef = y.size - tau + 1
    eta = np.maximum(n_coef / tau, 1.0)
    lo = eta * wv / chisquare.quantile(1.0 - alpha / 2.0, eta)
    hi = eta * wv / chisquare.quantile(alpha / 2.0, eta)
    return {"level": level, "tau": tau, "wv": wv, "lo": lo, "hi": hi, "n_coef": n_coef, "eta": eta,
            "alpha": alpha}


# The processes' kinds, as the compiled kernels number them (:func:`unit_wv`).
KINDS = ("WN", "QN", "GM", "RW", "DR")


def _tau(tau) -> np.ndarray:
    return np.atleast_1d(np.asarray(tau, dtype=float))


def wn_wv(sigma2: float, tau) -> np.ndarray:
    """White noise: nu^2 = sigma2 / tau."""
    t = _tau(tau)
    return sigma2 * unit_wv(0, 0.0, t).reshape(np.shape(tau))


def qn_wv(q2: float, tau) -> np.ndarray:
    """Quantisation noise y_t = e_t - e_{t-1}: W = (e_t - 2 e_{t-m} + e_{t-2m}) / tau, so
    nu^2 = 6 q2 / tau^2."""
    return q2 * unit_wv(1, 0.0, _tau(tau)).reshape(np.shape(tau))


def rw_wv(gamma2: float, tau) -> np.ndarray:
    """Random walk of increment variance gamma2: nu^2 = gamma2 (tau^2 + 2) / (12 tau)."""
    return gamma2 * unit_wv(3, 0.0, _tau(tau)).reshape(np.shape(tau))


def dr_wv(omega: float, tau) -> np.ndarray:
    """Drift y_t = omega t: W = omega m^2 / tau = omega tau / 4, so nu^2 = omega^2 tau^2 / 16."""
    return omega**2 * unit_wv(4, 0.0, _tau(tau)).reshape(np.shape(tau))


@numba.njit(cache=True, nogil=True)
def unit_wv(kind, a, tau):
    """The Haar WV at unit variance (gamma2, q2, omega^2) of the process ``KINDS[kind]``, at
    tau (samples, an array): WN 1 / tau, QN 6 / tau^2, GM (phi = exp(-a)) :func:`gm_wv`'s
    bracket, RW (tau^2 + 2) / (12 tau), DR tau^2 / 16. Compiled: the GMWM's search calls it
    for every process at every step."""
    if kind == 0:
        return 1.0 / tau
    if kind == 1:
        return 6.0 / tau**2
    if kind == 2:
        return _gm_unit_wv(tau / 2.0, a)
    if kind == 3:
        return (tau**2 + 2.0) / (12.0 * tau)
    return tau**2 / 16.0


_SERIES_ORDERS = 10  # (2ma)^n / n! < 1e-16 relative beyond, at 2ma <= 0.01


@numba.njit(cache=True, nogil=True)
def _gm_unit_wv(m, a):
    # bracket / (1 - phi)^2 with both scaled by a^2, so that a -> 0 (phi -> 1) does not divide 0 by 0
    out = np.empty(m.size)
    e1_a = -math.expm1(-a) / a if a > 0.0 else 1.0
    for i in range(m.size):
        mi = m[i]
        if 2.0 * mi * a <= 0.01:
            bracket, coef = 0.0, 0.5
            for n in range(3, _SERIES_ORDERS + 1):
                coef *= a / n
                s_n = mi * 2.0**n + 3.0 - 4.0 * (mi + 1.0) ** n + (2.0 * mi + 1.0) ** n
                bracket += coef * s_n if n % 2 == 1 else -coef * s_n
        else:
            bracket = (-mi * math.expm1(-2.0 * a) - 3.0 * math.expm1(-a) + 4.0 * math.expm1(-(mi + 1.0) * a)
                       - math.expm1(-(2.0 * mi + 1.0) * a)) / (a * a)
        out[i] = bracket / (2.0 * mi * mi * e1_a * e1_a)
    return out


def gm_wv(sigma2: float, a: float, tau) -> np.ndarray:
    """First-order Gauss-Markov / AR(1) of stationary variance sigma2 and phi = exp(-a)
    (a = 1 / (fs tau_s)), at tau = 2m samples::

        nu^2 = sigma2 (m - 3 phi - m phi^2 + 4 phi^(m+1) - phi^(2m+1)) / (2 m^2 (1 - phi)^2)

    (Guerrier et al. 2013; ``wv::ar1_to_wv`` with its innovation variance sigma2 (1 - phi^2)).
    With E(k) = 1 - phi^k the bracket is m E(2) + 3 E(1) - 4 E(m+1) + E(2m+1), whose terms of
    order a and a^2 cancel, so the closed form loses about 3 log10(1 / (2 m a)) digits; where
    2 m a <= 0.01 (at most 6 digits lost above) the bracket is summed as the series
    sum_{n>=3} (-1)^(n+1) a^n S_n / n!, S_n = m 2^n + 3 - 4 (m+1)^n + (2m+1)^n, so a correlation
    time long against the scale (the usual case) loses no digits. Compiled: the GMWM calls it
    some 10^5 times per record.
    """
    m = np.asarray(tau, dtype=float) / 2.0
    return sigma2 * _gm_unit_wv(np.atleast_1d(m), float(a)).reshape(m.shape)


def wv_from_autocovariance(acov: np.ndarray, tau: int) -> float:
    """nu^2 at scale tau (samples) of a stationary process from its autocovariance
    acov[0 .. tau-1]: the variance of the Haar filter's output, sum_l sum_k h_l h_k acov(abs(l-k))
    (h_l = 1/tau for l < tau/2, -1/tau after). An independent check of the closed forms."""
    h = np.r_[np.ones(tau // 2), -np.ones(tau // 2)] / tau
    lag = np.abs(np.subtract.outer(np.arange(tau), np.arange(tau)))
    return float(h @ np.asarray(acov)[lag] @ h)
