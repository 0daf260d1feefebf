"""Sensor and logger quirks that change what a log can tell: sample-and-hold (the sensor
updates slower than it is logged), quantisation, gaps in time.

Sample-and-hold: a sensor that updates every h-th logged sample repeats each value h times,
so value changes happen only on a grid of period h. Coarse quantisation also repeats values,
but its changes fall anywhere; requiring (almost) every change on one grid separates the two.
An AR model fitted to held data sees lags only at multiples of h (3, 6, 9 for h = 3).
"""

from __future__ import annotations

import numpy as np


def robust_sd(x: np.ndarray) -> float:
    """1.4826 MAD, the standard deviation of Gaussian samples, unmoved by a few outliers
    (0 when more than half the values are equal)."""
    x = np.asarray(x, dtype=float)
    return float(1.4826 * np.median(np.abs(x - np.median(x))))


def white_noise_sd(rate_dps: np.ndarray) -> float:
    """Standard deviation per sample of a series' white noise, from its first differences::

        sigma = robust_sd(y_k - y_{k-1}) / sqrt(2)

    blind to slow motion and ramps, robust to spikes; where the MAD is 0 (coarsely
    quantised data) the plain standard deviation of the differences stands in for it.
    """
    d = np.diff(np.asarray(rate_dps, dtype=float))
    return float((robust_sd(d) or np.std(d)) / np.sqrt(2.0))


# A spike is checked for on every log. With sigma the robust standard deviation of the
# first differences, a glitch of up to MAX_SPIKE_SAMPLES samples A away from its neighbours
# makes a difference of about +A into it and -A out of it; two such differences beyond 8
# sigma happen by chance in Gaussian noise far less than once in 1e12 samples, and a rate
# step (one large difference) is not one. Held data are looked at as their sequence of
# distinct values (a held glitch repeats), and a jump of a few quantisation steps is never one.
SPIKE_SIGMA = 8.0
MAX_SPIKE_SAMPLES = 2


def spike_indices(y: np.ndarray, k_sigma: float = SPIKE_SIGMA,
                  keep_out: np.ndarray | None = None) -> np.ndarray:
    """Indices of glitches: runs of at most MAX_SPIKE_SAMPLES values (after merging repeats
    of a held value) entered and left by differences of opposite signs, both beyond
    ``k_sigma`` robust sigmas of the differences and beyond 3 quantisation steps; the two
    within a factor 2 of each other (the level returns). Blind to motion and to steps of the
    rate, so it runs on constant-rate logs and on a motion log's residual alike. Samples
    where ``keep_out`` is true are never flagged (:func:`near_corners`)."""
    y = np.asarray(y, dtype=float)
    if y.size < 4:
        return np.array([], dtype=int)
    starts = np.r_[0, change_indices(y)]  # first sample of each run of equal values
    v = y[starts]
    d = np.diff(v)
    if d.size < 3:
        return np.array([], dtype=int)
    sigma = robust_sd(d) or float(np.std(d))
    lo, hi = np.quantile(v, [0.01, 0.99])  # the grid of the values, not of the glitches
    q = quantisation_step(v[(v >= lo) & (v <= hi)])
    thr = max(k_sigma * sigma, 3 * q if np.isfinite(q) else 0.0)
    if not thr > 0:
        return np.array([], dtype=int)
    big = np.abs(d) > thr
    runs = []
    for m in range(1, MAX_SPIKE_SAMPLES + 1):  # d[i] enters a glitch of m values, d[i + m] leaves it
        a, b = d[:-m], d[m:]
        hit = big[:-m] & big[m:] & (np.sign(a) == -np.sign(b)) & (np.abs(a) <= 2 * np.abs(b)) \
            & (np.abs(b) <= 2 * np.abs(a))
        runs += [(i + 1, i + 1 + m) for i in np.flatnonzero(hit)]
    ends = np.r_[starts[1:], y.size]
    out = np.array(sorted({k for a, b in runs for r in range(a, b) for k in range(starts[r], ends[r])}),
                   dtype=int)
    return out if keep_out is None else out[~keep_out[out]]


def near_corners(ref_dps: np.ndarray, width: int = 3) -> np.ndarray:
    """Samples within ``width`` of a corner of a piecewise-linear reference (a rate profile
    rebuilt from its commanded rate and angle): there the gyro's residual against it jumps
    in and out as a glitch would, since the real table turns the corner smoothly."""
    ref = np.asarray(ref_dps, dtype=float)
    curv = np.abs(np.diff(ref, 2))
    corners = np.flatnonzero(curv > 1e-9 * max(float(np.max(np.abs(ref))), 1.0)) + 1
    mask = np.zeros(ref.size, dtype=bool)
    for c in corners:
        mask[max(0, c - width):c + width + 1] = True
    return mask


def set_aside(y: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """A copy of ``y`` with the samples at ``idx`` replaced by linear interpolation between
    their good neighbours (so that the checks after it see the sensor, not the glitch)."""
    if idx.size == 0:
        return y
    keep = np.ones(y.size, dtype=bool)  # a mask, not setdiff1d: no sort of every index
    keep[idx] = False
    good = np.flatnonzero(keep)
    out = np.array(y, dtype=float)
    out[idx] = np.interp(idx, good, out[good])
    return out


def change_indices(y: np.ndarray) -> np.ndarray:
    """Indices k at which y_k differs from y_{k-1}."""
    return np.flatnonzero(np.diff(np.asarray(y)) != 0) + 1


def hold_grid(y: np.ndarray, max_hold: int = 20, min_changes: int = 20,
              on_grid: float = 0.99) -> tuple[int, int, int]:
    """(h, phase, off_grid) of a log's sample-and-hold: h samples per sensor update, the
    largest h <= max_hold such that at least ``on_grid`` of the value changes fall on one
    residue class k = phase (mod h), and the number of changes off it (the hold's
    irregularities). (1, 0, 0) when there is no hold, or too few changes (< min_changes) to
    tell. Each sensor sample is then y[phase + m h], m = 0, 1, ...

    Examples
    --------
    >>> import numpy as np
    >>> y = np.repeat(np.random.default_rng(0).standard_normal(100), 3)
    >>> hold_grid(np.r_[0.5, 0.5, y])  # two samples of a run held from before the log
    (3, 2, 0)
    """
    c = change_indices(y)
    if c.size < min_changes:
        return 1, 0, 0
    for h in range(max_hold, 1, -1):
        counts = np.bincount(c % h, minlength=h)
        if counts.max() >= on_grid * c.size:
            phase = int(np.argmax(counts))
            return h, phase, int(c.size - counts[phase])
    return 1, 0, 0


def hold_period(y: np.ndarray, max_hold: int = 20, min_changes: int = 20,
                on_grid: float = 0.99) -> int:
    """Samples per sensor update h (:func:`hold_grid`'s h)."""
    return hold_grid(y, max_hold, min_changes, on_grid)[0]


def quantisation_step(y: np.ndarray, rel_tol: float = 1e-6, on_grid: float = 0.99) -> float:
    """Step q of the value grid: the smallest spacing of distinct values when (almost, share
    ``on_grid``) all spacings are integer multiples of it; NaN for continuous values.

    Spacings below rel_tol * max|y| are float noise and merged."""
    u = np.unique(np.asarray(y, dtype=float))
    if u.size < 2:
        return np.nan
    tol = rel_tol * max(float(np.max(np.abs(u))), np.finfo(float).tiny)
    d = np.diff(u)
    d = d[d > tol]
    if d.size == 0:
        return np.nan
    q = float(d.min())
    r = d / q
    ok = np.abs(r - np.round(r)) <= 0.01
    return q if ok.mean() >= on_grid else np.nan


def time_gaps(t_s: np.ndarray, fs_hz: float, factor: float = 1.5) -> tuple[int, int]:
    """(number of time steps longer than ``factor`` sample periods, samples they miss)."""
    dt = np.diff(np.asarray(t_s, dtype=float)) * fs_hz
    long = dt[dt > factor]
    return int(long.size), int(np.round(long - 1).sum())


def quality_row(t_s: np.ndarray, rate_dps: np.ndarray, fs_hz: float,
                noise_dps: np.ndarray | None = None) -> dict:
    """Data-quality summary of one log (inside its window, spikes set aside, before despiking;
    the hold's h, phase and changes off its grid by :func:`hold_grid`). The
    quantisation is set against the standard deviation of ``noise_dps`` (a motion log's
    residual against its reference), else of the output itself (a constant-rate log)."""
    h, phase, off = hold_grid(rate_dps)
    q = quantisation_step(rate_dps)
    gaps, missing = time_gaps(t_s, fs_hz)
    noise = rate_dps if noise_dps is None else np.asarray(noise_dps, dtype=float)
    sd = float(np.std(noise, ddof=1)) if noise.size > 1 else np.nan
    return {"n": int(rate_dps.size), "duration_s": float(rate_dps.size / fs_hz),
            "logged_rate_hz": float(fs_hz), "hold_samples": h,
            "hold_phase": phase, "hold_off_grid": off,
            "effective_rate_hz": float(fs_hz / h), "quantisation_step_dps": q,
            "quantisation_over_sd": q / sd if sd > 0 else np.nan,
            "gaps": gaps, "samples_missing_in_gaps": missing}


def quality_warnings(row: dict, source: str) -> list[str]:
    """Messages for quirks that change the models: sample-and-hold, coarse quantisation."""
    out = []
    if row["hold_samples"] > 1:
        h = row["hold_samples"]
        out.append(f"{source}: the sensor updates every {h} logged samples (effective rate "
                   f"{row['effective_rate_hz']:.4g} Hz < logged {row['logged_rate_hz']:.4g} Hz); "
                   f"an AR model of the log as logged has its lags at multiples of {h}")
    if np.isfinite(row["quantisation_over_sd"]) and row["quantisation_over_sd"] > 0.5:
        out.append(f"{source}: values are quantised in steps of {row['quantisation_step_dps']:.4g}"
                   f" deg/s, {row['quantisation_over_sd']:.2g} times the noise's standard "
                   "deviation (a motion log's: of its residual against the reference); the "
                   "variance includes q^2/12 of rounding")
    if row["gaps"]:
        out.append(f"{source}: {row['gaps']} gap(s) in time, {row['samples_missing_in_gaps']} "
                   "samples missing")
    return out
