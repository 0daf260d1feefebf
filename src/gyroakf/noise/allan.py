"""Overlapping Allan deviation of rate data, with Greenhall's equivalent degrees of freedom and
its confidence intervals.

Gyro rate is frequency-type data (``data_type='freq'`` in allantools): with the rate y_k in
deg/s sampled at fs, the overlapping Allan variance at tau = m / fs is::

    sigma^2(tau) = 1 / (2 (N - 2m + 1)) sum_k (ybar_{k+m} - ybar_k)^2

with ybar_k the mean of m samples from k. The IEEE 952 reading of the curve is
:mod:`gyroakf.noise.ieee952`, the joint fit of its terms :mod:`gyroakf.noise.allan_fit`.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from gyroakf.common import chisquare
from gyroakf.common.jit import numba, read_only


def log_taus(n: int, fs_hz: float, per_decade: int = 15, max_fraction: float = 0.1) -> np.ndarray:
    """Log-spaced averaging times, as unique whole numbers of samples, from 1/fs to
    ``max_fraction`` of the record."""
    m_max = max(1, int(n * max_fraction))
    decades = np.log10(m_max)
    m = np.unique(np.round(np.logspace(0, decades, max(2, int(np.ceil(decades * per_decade)) + 1))))
    return m / fs_hz


def local_slope(taus: np.ndarray, dev: np.ndarray, half_width_decades: float = 0.0) -> np.ndarray:
    """d log(dev) / d log(tau); with a half width, the least-squares slope over the points
    within that many decades (smooths the noisy long-tau end)."""
    lt, ld = np.log10(taus), np.log10(dev)
    if half_width_decades <= 0 or taus.size < 3:
        return np.gradient(ld, lt)
    out = np.empty(taus.size)
    for i in range(taus.size):
        sel = np.abs(lt - lt[i]) <= half_width_decades
        x = lt[sel] - lt[sel].mean()
        out[i] = np.dot(x, ld[sel] - ld[sel].mean()) / np.dot(x, x) if sel.sum() > 1 else 0.0
    return out


def alpha_from_slope(slope: np.ndarray) -> np.ndarray:
    """Power-law noise exponent alpha (S_y ~ f^alpha) from the ADEV slope mu/2:
    AVAR ~ tau^mu with mu = -alpha - 1 for -2 <= alpha <= 0 (mu = -2 above)."""
    return np.clip(np.round(-2.0 * slope - 1.0), -2, 2).astype(int)


# reassoc: the sums may be reordered, so that they vectorise (half the time). The last bits
# then depend on the CPU's vector width; both orders are within 1e-13 of the exact sum (tested).
# The three terms are read through views that start at 0, 2m and m: with x[i + 2m] the
# index is a signed sum numba must check for wrap-around, which keeps LLVM from vectorising
# the loop (5x slower, measured).
@numba.njit(cache=True, parallel=True, nogil=True, fastmath={"reassoc"})
def _oavar_sums(x, ms, strides):
    out = np.empty(ms.size)
    for j in numba.prange(ms.size):
        m, st = ms[j], strides[j]
        n = x.size - 2 * m
        s = 0.0
        if st == 1:  # a constant unit step compiles to faster code
            a, b = x[2 * m:], x[m:]
            for i in range(n):
                d = a[i] - 2.0 * b[i] + x[i]
                s += d * d
        else:
            a, b, c = x[2 * m::st], x[m::st], x[:n:st]
            for i in range(c.size):
                d = a[i] - 2.0 * b[i] + c[i]
                s += d * d
        out[j] = s
    return out


@numba.njit(cache=True, nogil=True)
def _angle(y, mean, tau0):
    # x_0 = 0, x_{i+1} = x_i + tau0 (y_i - mean): one pass, no temporary of the record's size
    x = np.empty(y.size + 1)
    x[0] = 0.0
    s = 0.0
    for i in range(y.size):
        s += y[i] - mean
        x[i + 1] = s * tau0
    return x


def oadev(y: np.ndarray, fs_hz: float, taus: np.ndarray,
          max_terms: int = 10_000_000) -> tuple[np.ndarray, np.ndarray]:
    """Overlapping Allan deviation of rate samples, compiled, one pass per tau::

        x_i = tau_0 sum_{k<i} (y_k - ybar)            (angle, x_0 = 0)
        AVAR(m tau_0) = sum_{i=0}^{N-2m-1} (x_{i+2m} - 2 x_{i+m} + x_i)^2 / (2 (m tau_0)^2 (N - 2m))

    with N = n + 1 angle samples; the same estimator as ``allantools.oadev(data_type='freq')``
    (tested against it), without its temporaries. Above ``max_terms`` terms a tau's sum runs
    over every s-th start only, s <= m/8, so neighbouring terms, which share 7/8 of their
    data, are thinned without changing what is averaged; records under ``max_terms``
    samples are exact. Taus are rounded to whole samples and kept where N - 2m >= 1.
    Returns (taus, adev).
    """
    y = read_only(y)
    x = _angle(y, y.mean(), 1.0 / fs_hz)
    ms = np.unique(np.round(np.asarray(taus) * fs_hz).astype(np.int64))
    ms = ms[(ms >= 1) & (x.size - 2 * ms >= 1)]
    terms = x.size - 2 * ms
    strides = np.maximum(1, np.minimum(ms // 8, -(-terms // max_terms)))
    used = -(-terms // strides)  # ceil(terms / stride)
    tau = ms / fs_hz
    avar = _oavar_sums(x, ms, strides) / (2.0 * tau**2 * used)
    return tau, np.sqrt(avar)


# Greenhall & Riley (2003), "Uncertainty of stability variances based on finite
# differences", for the Allan variance (d = 2): Table 2's (a0, a1) by alpha and Table 3's
# (b0, b1) for alpha = +1, used when the basic sum would need more than J_MAX terms.
_EDF_TABLE2 = {1: (790.0, 410.0), 0: (2.0 / 3.0, 1.0 / 3.0), -1: (0.852, 0.375), -2: (1.079, 0.368)}
_EDF_TABLE3 = (15.23, 12.0)
_EDF_J_MAX = 100


def _edf_sw(t: float, alpha: int) -> float:
    """Greenhall's Eq. 7: |t|^(3-alpha), times ln|t| (0 at t = 0) for odd alpha; -|t| for 2."""
    if alpha == 2:
        return -abs(t)
    if alpha % 2 == 0:
        return abs(pow(t, 3 - alpha))
    return 0.0 if t == 0 else pow(t, 3 - alpha) * float(np.log(abs(t)))


def _edf_sx(t: float, f: float, alpha: int) -> float:
    """Eq. 8: F^2 (2 sw(t) - sw(t - 1/F) - sw(t + 1/F)); sw(t, alpha + 2) for F = inf."""
    if f == np.inf:
        return _edf_sw(t, alpha + 2)
    return pow(f, 2) * (2 * _edf_sw(t, alpha) - _edf_sw(t - 1.0 / f, alpha) - _edf_sw(t + 1.0 / f, alpha))


def _edf_sz(t: float, f: float, alpha: int) -> float:
    """Eq. 9 for d = 2: 6 sx(t) - 4 sx(t - 1) - 4 sx(t + 1) + sx(t - 2) + sx(t + 2)."""
    return (6 * _edf_sx(t, f, alpha) - 4 * _edf_sx(t - 1.0, f, alpha) - 4 * _edf_sx(t + 1.0, f, alpha)
            + _edf_sx(t - 2.0, f, alpha) + _edf_sx(t + 2.0, f, alpha))


def _edf_basic_sum(j_terms: float, big_m: float, s: float, f: float, alpha: int) -> float:
    """Eq. 10: sz(0)^2 + (1 - J/M) sz(J/S)^2 + 2 sum_{j=1}^{J-1} (1 - j/M) sz(j/S)^2. Python
    floats summed in order of j, at most J_MAX terms: the same bits as allantools gives."""
    inner = 0.0
    for j in range(1, int(j_terms)):
        inner += 2 * (1.0 - j / big_m) * pow(_edf_sz(j / s, f, alpha), 2)
    last = (1 - j_terms / big_m) * pow(_edf_sz(j_terms / s, f, alpha), 2)
    return pow(_edf_sz(0.0, f, alpha), 2) + last + inner


def _edf_scaled_sum(norm: float, j_terms: float, big_m: float, s: float, f: float, alpha: int) -> float:
    """1/edf from the basic sum: BasicSum(J, M, S, F) / (norm^2 M)."""
    return (1.0 / (norm**2 * big_m)) * _edf_basic_sum(j_terms, big_m, s, f, alpha)


# cached: a dynamic ADEV asks for the same (alpha, m, n) in every window of a record
@lru_cache(maxsize=4096)
def edf_greenhall(alpha: int, m: int, n: int) -> float:
    """Equivalent degrees of freedom of the overlapping Allan variance at m samples of n,
    for power-law noise S_y ~ f^alpha (-2 <= alpha <= 2), Greenhall & Riley (2003)::

        M = n - 2m terms,  J = min(M, 3m),  r = M / m,  c = sz(0, F) (b0 + b1 ln m for alpha = 1
        outside the first case)
        1/edf = BasicSum(J, M, m, F) / (c^2 M)      J <= 100, F = m (inf for alpha <= 0 and m > 33)
              = (a0 - a1/r) / (c^2 r)               r > 3, Table 2's (a0, a1); c = 1 for alpha <= 0
              = BasicSum(100, 100, 100/r, F) / (100 c^2)   otherwise, F = 100/r (inf for alpha <= 0)

    and 1/edf = (a0 - a1/r) / M, a0 = C(8,4) / C(4,2)^2, a1 = 1, for alpha = 2. The same as
    ``allantools.edf_greenhall(alpha, d=2, m, N=n, overlapping=True)`` (tested), without its
    import of scipy.stats (about a second). ``n`` counts angle (phase) samples: rate samples
    + 1, as :func:`oadev` sums M of them. ValueError where there is no EDF (M < 1, or alpha =
    2 with M <= 2m)."""
    if int(alpha) != alpha or not -2 <= alpha <= 2:
        raise ValueError(f"alpha must be an integer in -2..2, not {alpha}")
    alpha, m = int(alpha), int(m)
    big_m = float(n - 2 * m)  # Greenhall's 1 + floor(S (N - L) / m) with S = F = m, L = 1 + 2m
    if m < 1 or big_m < 1:
        raise ValueError(f"no EDF at m = {m} with {n} samples")
    j_terms = min(big_m, 3 * m)
    r = big_m / m
    if alpha == 2:
        if np.ceil(r) <= 2:
            raise ValueError(f"no EDF for alpha = +2 with {n} samples at m = {m}")
        return 1.0 / ((1.0 / big_m) * (70.0 / 36.0 - 1.0 / r))
    b0, b1 = _EDF_TABLE3
    if j_terms <= _EDF_J_MAX:
        f = m if alpha == 1 or 3 * m <= _EDF_J_MAX else np.inf
        inv = _edf_scaled_sum(_edf_sz(0.0, f, alpha), j_terms, big_m, m, f, alpha)
    elif r > 3:
        a0, a1 = _EDF_TABLE2[alpha]
        scale = (1.0 / ((b0 + b1 * np.log(m)) ** 2 * r)) if alpha == 1 else (1.0 / r)
        inv = scale * (a0 - a1 / r)
    elif alpha == 1:
        m_p = _EDF_J_MAX / r
        inv = _edf_scaled_sum(b0 + b1 * np.log(m), _EDF_J_MAX, _EDF_J_MAX, m_p, m_p, 1)
    else:
        inv = _edf_scaled_sum(_edf_sz(0.0, np.inf, alpha), _EDF_J_MAX, _EDF_J_MAX,
                              _EDF_J_MAX / r, np.inf, alpha)
    return 1.0 / inv


def deviation_interval(dev: np.ndarray, edf: np.ndarray, ci: float) -> tuple[np.ndarray, np.ndarray]:
    """Chi-square interval of a deviation with ``edf`` degrees of freedom (NIST SP 1065 Eq. 45)::

        edf dev^2 / chi2_{1-p}(edf)  <=  sigma^2  <=  edf dev^2 / chi2_p(edf),   p = min(ci, 1 - ci) / 2

    as ``allantools.confidence_interval`` computes it (its p is not always the same float as
    the (1 - ci) / 2 of :func:`gyroakf.noise.variance.variance_interval`, hence two functions)."""
    p = min(abs(ci), abs(ci - 1)) / 2
    dev, edf = np.asarray(dev, dtype=float), np.asarray(edf, dtype=float)
    var = dev * dev
    return (np.sqrt(edf * var / chisquare.quantile(1 - p, edf)),
            np.sqrt(edf * var / chisquare.quantile(p, edf)))


def adev(y: np.ndarray, fs_hz: float, taus: np.ndarray, ci: float = 0.683) -> dict:
    """Overlapping ADEV (deg/s) with a confidence interval from Greenhall's EDF, the noise
    type at each tau taken from the local slope.


    Examples
    --------
    White rate noise of 0.1 deg/s at 100 Hz: ADEV(tau) = 0.1 / sqrt(100 tau) deg/s.

    >>> import numpy as np
    >>> y = 0.1 * np.random.default_rng(0).standard_normal(100_000)
    >>> a = adev(y, 100.0, np.array([0.01, 1.0]))
    >>> np.round(a["adev_dps"], 2).tolist()
    [0.1, 0.01]
    """
    t, dev = oadev(y, fs_hz, taus)
    alpha = alpha_from_slope(local_slope(t, dev)) if t.size > 1 else np.zeros(t.size, int)
    edf = np.array([edf_greenhall(a, round(tau * fs_hz), y.size + 1) for a, tau in zip(alpha, t)])
    lo, hi = deviation_interval(dev, edf, ci)
    return {"tau_s": t, "adev_dps": dev, "lo_dps": lo, "hi_dps": hi, "edf": edf, "alpha": alpha}


def tau_mask(taus: np.ndarray, lo_s: float, hi_s: float) -> np.ndarray:
    """The taus inside [lo_s, hi_s] (up to rounding of whole-sample taus)."""
    return (taus >= lo_s * (1 - 1e-9)) & (taus <= hi_s * (1 + 1e-9))


def taus_in_ranges(taus: np.ndarray, ranges_s) -> np.ndarray:
    """The taus inside any of the [lo_s, hi_s] ranges (:func:`tau_mask`)."""
    return np.any([tau_mask(taus, lo, hi) for lo, hi in ranges_s], axis=0)


def mean_ratio(taus: np.ndarray, num: np.ndarray, den: np.ndarray, lo_s: float, hi_s: float):
    """Mean of num/den over the taus inside [lo_s, hi_s], and the range actually covered."""
    sel = tau_mask(taus, lo_s, hi_s)
    if not sel.any():
        return np.nan, (np.nan, np.nan)
    return float(np.mean(num[sel] / den[sel])), (float(taus[sel].min()), float(taus[sel].max()))
