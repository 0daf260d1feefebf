"""Moving-block bootstrap intervals for variance ratios of measured series.

A measured dataset has one record per experiment, so the spread of a ratio such as
var(KF) / var(raw) cannot come from replicates. The moving-block bootstrap (Künsch 1989)
resamples the record in blocks of b consecutive samples, keeping the autocorrelation within
a block: series that belong together (raw, KF and A-KF of one log) are resampled with the
same block starts, so a ratio and a difference of ratios keep their pairing::

    x*  = [x_{s_1} .. x_{s_1+b-1}, x_{s_2} .. x_{s_2+b-1}, ...],   s_j ~ U{0 .. n-b}
    var*(x) = (sum x*^2 - (sum x*)^2 / n*) / (n* - 1),             n* = ceil(n / b) b

The interval is the percentile interval of the replicas. The block length b comes from the
autocorrelation of the data (Politis & White 2004, with the correction of Patton, Politis &
White 2009), the largest over the series resampled together.

What it covers: the sampling noise of a variance of a stationary record of this length,
given the filtered series. It does not re-run the filters, and it treats a changing-rate
error series as stationary (its lag part is not), so there it is indicative.
"""

from __future__ import annotations

import numpy as np

MAX_BLOCKS = 1000


def flat_top(t: np.ndarray) -> np.ndarray:
    """Politis-White's flat-top lag window: 1 for abs(t) <= 1/2, 2 (1 - abs(t)) to abs(t) = 1,
    then 0."""
    a = np.abs(t)
    return np.where(a <= 0.5, 1.0, np.where(a <= 1.0, 2.0 * (1.0 - a), 0.0))


def autocovariance(x: np.ndarray, max_lag: int) -> np.ndarray:
    """Biased autocovariance R(0..max_lag) of x about its mean (by FFT)."""
    x = np.asarray(x, dtype=float) - np.mean(x)
    n = x.size
    nfft = 1 << int(np.ceil(np.log2(n + max_lag + 1)))  # no wrap-around up to max_lag
    f = np.fft.rfft(x, nfft)
    return np.fft.irfft(f * np.conj(f), nfft)[:max_lag + 1] / n


def block_length(x: np.ndarray) -> int:
    """Block length of the moving (circular) block bootstrap for the mean of x, Politis &
    White (2004) as corrected by Patton, Politis & White (2009)::

        m^ = the least m with |rho(m + k)| < 2 sqrt(log10(n) / n) for k = 1..K_n,
             K_n = max(5, sqrt(log10 n)),  M = 2 m^
        G = sum_{|k|<=M} lambda(k/M) |k| R(k),  g = sum_{|k|<=M} lambda(k/M) R(k)
        b = (2 G^2 / (4/3 g^2))^(1/3) n^(1/3),  1 <= b <= min(3 sqrt(n), n/3)

    (lambda: :func:`flat_top`). White noise gives b = 1; an AR(1) of coefficient a about
    (3 a^2 / (1 - a^2)^2)^(1/3) n^(1/3).
    """
    x = np.asarray(x, dtype=float)
    n = x.size
    if n < 8:
        return 1
    k_n = max(5, int(np.sqrt(np.log10(n))))
    max_lag = min(n - 1, int(np.ceil(np.sqrt(n))) + k_n)
    r = autocovariance(x, max_lag)
    if r[0] <= 0:
        return 1
    rho = r / r[0]
    small = np.abs(rho[1:]) < 2.0 * np.sqrt(np.log10(n) / n)  # small[j]: lag j + 1
    m_hat = max_lag - k_n  # no run of K_n small lags: the longest the search allows
    for m in range(max_lag - k_n + 1):
        if small[m:m + k_n].all():
            m_hat = m
            break
    big_m = min(2 * max(m_hat, 1), max_lag)
    k = np.arange(1, big_m + 1)
    w = flat_top(k / big_m)
    g = r[0] + 2.0 * np.sum(w * r[1:big_m + 1])
    big_g = 2.0 * np.sum(w * k * r[1:big_m + 1])
    if g <= 0 or big_g == 0:
        return 1
    b = (2.0 * big_g**2 / (4.0 / 3.0 * g**2)) ** (1.0 / 3.0) * n ** (1.0 / 3.0)
    return int(np.clip(np.ceil(b), 1, max(1, min(3 * np.sqrt(n), n / 3))))


def variances(series: np.ndarray, block: int, replicas: int, seed: int = 0,
              chunk_blocks: int = 2_000_000) -> np.ndarray:
    """Moving-block bootstrap replicas of the unbiased variance of each row of ``series``
    ((k, n), resampled with the same block starts, module docstring). Returns (replicas, k).

    Each replica sums block sums taken from cumulative sums: O(n / b) per replica and series."""
    x = np.atleast_2d(np.asarray(series, dtype=float))
    k, n = x.shape
    b = int(min(max(block, 1), n))
    x = x - x.mean(axis=1, keepdims=True)  # shift for accuracy: variances do not change
    c1 = np.concatenate([np.zeros((k, 1)), np.cumsum(x, axis=1)], axis=1)
    c2 = np.concatenate([np.zeros((k, 1)), np.cumsum(x * x, axis=1)], axis=1)
    s1, s2 = c1[:, b:] - c1[:, :-b], c2[:, b:] - c2[:, :-b]  # (k, n - b + 1) block sums
    nblocks = -(-n // b)
    n_star = nblocks * b
    rng = np.random.default_rng(seed)
    out = np.empty((replicas, k))
    step = max(1, chunk_blocks // nblocks)
    for i in range(0, replicas, step):
        starts = rng.integers(0, n - b + 1, size=(min(step, replicas - i), nblocks))
        t1 = s1[:, starts].sum(axis=2)  # (k, chunk)
        t2 = s2[:, starts].sum(axis=2)
        out[i:i + starts.shape[0]] = ((t2 - t1 * t1 / n_star) / (n_star - 1)).T
    return out


def ratio_intervals(num: dict, den: np.ndarray, replicas: int, level: float = 0.9, seed: int = 0,
                    den_block: int | None = None, max_blocks: int = MAX_BLOCKS) -> dict:
    """Percentile intervals of var(num[name]) / var(den) for each named series of ``num``
    (each as long as ``den``), all resampled with the same blocks. Block length: the
    largest :func:`block_length` of the series (``den_block``: den's, if already known),
    and at least n / ``max_blocks`` (bounding the time; a longer block than the optimum
    keeps more of the correlation). Returns {"block": b, name: (lo, hi), ..., "replicas":
    (replicas, len(num)) array of the ratio replicas, columns in num's order}."""
    names = list(num)
    x = np.vstack([den] + [num[s] for s in names])
    b = max([den_block if den_block is not None else block_length(den)]
            + [block_length(row) for row in x[1:]] + [-(-x.shape[1] // max_blocks)])
    v = variances(x, b, replicas, seed)
    rep = v[:, 1:] / v[:, :1]
    return {"block": b, "replicas": rep} | {s: percentile(rep[:, j], level) for j, s in enumerate(names)}


def percentile(values: np.ndarray, level: float = 0.9) -> tuple[float, float]:
    """The central ``level`` percentile interval of bootstrap replicas."""
    lo, hi = np.quantile(values, [(1.0 - level) / 2.0, (1.0 + level) / 2.0])
    return float(lo), float(hi)
