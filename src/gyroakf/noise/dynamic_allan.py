"""Dynamic Allan deviation (Galleani and Tavella's DAVAR): the overlapping ADEV of a window
that slides over the record, and from it a test of whether the record's noise is stationary.

With the rate y_k sampled at fs and a window of L samples starting at sample s, the dynamic
Allan variance at tau = m / fs is the overlapping Allan variance (:func:`allan.oadev`) of
that window alone::

    sigma^2(t_s, tau) = 1 / (2 tau^2 (L - 2m)) sum_{i=s}^{s+L-2m-1} (x_{i+2m} - 2 x_{i+m} + x_i)^2

(x the angle of the window's rate, its mean removed), with Greenhall's EDF interval
(:func:`allan.adev`). Windows of equal length L = floor(n / K) start every L / overlap
samples, so that every K-th one with overlap 1 tiles the record; those K disjoint windows
are independent up to their shared edges, and carry the test (:func:`stationarity`).
"""

from __future__ import annotations

import math

import numpy as np

from . import allan


def windows(n: int, n_windows: int = 16, overlap: int = 2) -> tuple[np.ndarray, int, int]:
    """(first sample of every window, window length L, step L / overlap): windows of L
    samples every step, the last ending at or before n, L = floor(n / n_windows) rounded down
    to a multiple of ``overlap`` so that the windows at multiples of L (every
    ``overlap``-th) are disjoint and tile the record. ValueError for fewer than 2 windows, an
    overlap below 1, or a window shorter than 8 samples.

    Examples
    --------
    >>> starts, length, step = windows(1001, 4, 2)
    >>> length, step, starts.tolist()
    (250, 125, [0, 125, 250, 375, 500, 625, 750])
    """
    if n_windows < 2 or overlap < 1:
        raise ValueError(f"need at least 2 windows and an overlap of 1 or more (got {n_windows}, {overlap})")
    length = n // n_windows // overlap * overlap
    if length < 8:
        raise ValueError(f"{n} samples make windows of {length} samples for {n_windows} windows: "
                         "at least 8 needed")
    step = length // overlap
    return np.arange(0, n - length + 1, step), length, step


def dynamic_adev(y: np.ndarray, fs_hz: float, n_windows: int = 16, overlap: int = 2,
                 taus_per_decade: int = 15, max_tau_fraction: float = 0.1, ci: float = 0.683) -> dict:
    """Dynamic overlapping ADEV (deg/s) of rate samples: :func:`allan.adev` of each window of
    :func:`windows`, at the taus :func:`allan.log_taus` gives a window, with their EDF
    intervals; beside it the whole record's ADEV at the same taus (:func:`allan.oadev`).

    Returns window_start_s, window_end_s (n_win), tau_s (n_tau), adev_dps, lo_dps, hi_dps,
    edf (n_win x n_tau), whole_adev_dps (n_tau), disjoint (the indices of the windows that
    tile the record) and window_samples. ValueError when a window gives fewer than 2 taus.

    Examples
    --------
    Two halves of white noise, 0.1 and 0.2 deg/s at 100 Hz: the ADEV at 0.01 s of the
    disjoint windows doubles at the middle.

    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> y = np.r_[0.1 * rng.standard_normal(20_000), 0.2 * rng.standard_normal(20_000)]
    >>> d = dynamic_adev(y, 100.0, n_windows=4)
    >>> d["window_start_s"][d["disjoint"]].tolist()
    [0.0, 100.0, 200.0, 300.0]
    >>> np.round(d["adev_dps"][d["disjoint"], 0], 2).tolist()
    [0.1, 0.1, 0.2, 0.2]
    """
    y = np.asarray(y, dtype=float)
    starts, length, step = windows(y.size, n_windows, overlap)
    taus = allan.log_taus(length, fs_hz, taus_per_decade, max_tau_fraction)
    if taus.size < 2:
        raise ValueError(f"windows of {length} samples give {taus.size} Allan tau(s), at least 2 needed: "
                         "fewer windows or a longer record")
    rows = [allan.adev(y[s:s + length], fs_hz, taus, ci) for s in starts]
    tau = rows[0]["tau_s"]
    stack = {k: np.array([r[k] for r in rows]) for k in ("adev_dps", "lo_dps", "hi_dps", "edf")}
    return {"window_start_s": starts / fs_hz, "window_end_s": (starts + length) / fs_hz, "tau_s": tau,
            **stack, "whole_adev_dps": allan.oadev(y, fs_hz, tau)[1],
            "disjoint": np.flatnonzero(starts % length == 0), "window_samples": length}


def kolmogorov_sf(d: float, terms: int = 100) -> float:
    """P(max of abs(B(t)) over [0, 1] > d) of a Brownian bridge B (Kolmogorov's distribution)::

        Q(d) = 2 sum_{r>=1} (-1)^(r-1) exp(-2 r^2 d^2)

    (1 for d <= 0.2, where the series converges slowly and Q is 1 to 15 digits).

    Examples
    --------
    >>> round(kolmogorov_sf(1.3581), 4)  # the 5 % point
    0.05
    """
    if d <= 0.2:
        return 1.0
    r = np.arange(1, terms + 1)
    return float(min(1.0, max(0.0, 2.0 * np.sum((-1.0) ** (r - 1) * np.exp(-2.0 * r * r * d * d)))))


def cusum_split(log_avar: np.ndarray, var_log: np.ndarray) -> tuple[float, int]:
    """(D, k): the largest standardized CUSUM of K log Allan variances l_i, each of known
    variance v_i (2 / EDF_i, the log of a chi-square variance with EDF_i degrees of
    freedom), and the split k (windows 0..k-1 before it) where it is reached::

        w_i = 1 / v_i,   lbar = sum w_i l_i / sum w_i
        S_k = sum_{i<k} w_i (l_i - lbar) / sqrt(sum w_i),   D = max_{1<=k<K} |S_k|

    Under stationarity (the l_i independent and Gaussian with one mean) S_k is a Brownian
    bridge read at the information times sum_{i<k} w_i / sum w_i, so P(D > d) <=
    :func:`kolmogorov_sf` (d): the sup over [0, 1] bounds the max over the K - 1 splits."""
    w = 1.0 / np.asarray(var_log, dtype=float)
    lv = np.asarray(log_avar, dtype=float)
    s = np.cumsum(w * (lv - np.sum(w * lv) / np.sum(w)))[:-1] / math.sqrt(np.sum(w))
    k = int(np.argmax(np.abs(s)))
    return float(abs(s[k])), k + 1


def _test(log_avar: np.ndarray, var_log: np.ndarray, min_change: float) -> dict:
    """The CUSUM of each test tau (columns), Bonferroni over them: the tau of the largest D, its
    split, p = min(1, J Q(D)), and the change of the Allan variance at the split (after over
    before, the EDF-weighted means); ``material`` when it is at least 1 + min_change or at most
    1 / (1 + min_change)."""
    d, k, j = max(cusum_split(log_avar[:, j], var_log[:, j]) + (j,) for j in range(log_avar.shape[1]))
    w = 1.0 / var_log[:, j]
    before = np.sum(w[:k] * log_avar[:k, j]) / np.sum(w[:k])
    after = np.sum(w[k:] * log_avar[k:, j]) / np.sum(w[k:])
    ratio = math.exp(after - before)
    p = min(1.0, log_avar.shape[1] * kolmogorov_sf(d))
    return {"statistic": d, "split": k, "column": j, "p_value": p,
            "avar_ratio": ratio, "material": abs(math.log(ratio)) >= math.log1p(min_change)}


def stationarity(d: dict, level: float = 0.01, min_edf: float = 100.0, min_change: float = 0.1,
                 min_windows: int = 4) -> dict:
    """Whether the noise of a record is stationary, from its :func:`dynamic_adev`: the CUSUM
    test of :func:`cusum_split` on the log Allan variances of the disjoint windows at each
    short tau (every tau at which each window has at least ``min_edf`` degrees of freedom,
    so that the log variance is near Gaussian with variance 2 / EDF), Bonferroni over those
    taus. The p-value bounds the chance that a stationary record reaches the statistic;
    ``level`` is the test's size. A record is ``non-stationary`` when p < level and the
    Allan variance changes at the split by ``min_change`` or more (a smaller change,
    however significant, moves no noise term by more than half that share).

    change_s is where the noise changes most: the split of the same CUSUM over all the
    sliding windows (every L / overlap samples, a finer grid than the disjoint windows'; not
    used for the p-value) at the tau of the statistic: halfway between the start of the first
    window after the split and the end of the last before it (a change between their centres
    makes the one mostly before and the other mostly after it). The stationary part is the
    longest run of disjoint windows (at least ``min_windows``) from the start or to the end of
    the record that the same test at the same level finds stationary: stationary_from_s,
    stationary_to_s (NaN where none is).

    Returns verdict, change_s, statistic, p_value, level, tau_s (the tau of the statistic),
    avar_ratio (after / before the disjoint windows' split), test_taus, stationary_from_s, stationary_to_s,
    min_windows.
    ValueError when no tau has ``min_edf`` degrees of freedom in every window.

    Examples
    --------
    White noise whose level doubles at 300 s of 400 (windows of 50 s every 25 s: the change is
    placed within half a step of it):

    >>> import numpy as np
    >>> rng = np.random.default_rng(1)
    >>> y = np.r_[0.1 * rng.standard_normal(30_000), 0.2 * rng.standard_normal(10_000)]
    >>> s = stationarity(dynamic_adev(y, 100.0, n_windows=8))
    >>> s["verdict"], s["change_s"], s["stationary_from_s"], s["stationary_to_s"]
    ('non-stationary', 287.5, 0.0, 300.0)
    """
    idx = d["disjoint"]
    edf = d["edf"][idx]
    cols = np.flatnonzero(np.all(edf >= min_edf, axis=0))
    if cols.size == 0:
        raise ValueError(f"no Allan tau has {min_edf:g} degrees of freedom in every window of "
                         f"{d['window_samples']} samples: fewer windows or a longer record")
    log_avar = 2.0 * np.log(d["adev_dps"][idx][:, cols])
    var_log = 2.0 / edf[:, cols]
    t = _test(log_avar, var_log, min_change)
    starts, ends = d["window_start_s"][idx], d["window_end_s"][idx]
    flagged = t["p_value"] < level and t["material"]
    col = cols[t["column"]]
    split = cusum_split(2.0 * np.log(d["adev_dps"][:, col]), 2.0 / d["edf"][:, col])[1]

    def stationary(a: int, b: int) -> bool:
        s = _test(log_avar[a:b], var_log[a:b], min_change)
        return not (s["p_value"] < level and s["material"])

    k_n = idx.size
    first = next((k for k in range(k_n - min_windows + 1) if stationary(k, k_n)), None)
    last = next((k for k in range(k_n, min_windows - 1, -1) if stationary(0, k)), None)
    parts = [(k_n - first, starts[first], ends[-1])] if first is not None else []
    parts += [(last, starts[0], ends[last - 1])] if last is not None else []
    _, lo_s, hi_s = max(parts, key=lambda p: p[0]) if parts else (0, np.nan, np.nan)
    return {"verdict": "non-stationary" if flagged else "stationary",
            "change_s": 0.5 * float(d["window_start_s"][split] + d["window_end_s"][split - 1]),
            "statistic": t["statistic"],
            "p_value": t["p_value"], "level": level, "tau_s": float(d["tau_s"][col]),
            "avar_ratio": t["avar_ratio"],
            "test_taus": d["tau_s"][cols], "stationary_from_s": float(lo_s), "stationary_to_s": float(hi_s),
            "min_windows": min_windows}
