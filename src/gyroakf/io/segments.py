"""Selecting data from a log: time windows, and constant-rate plateaus of a reference.

A plateau is a run of samples where the reference stays within ``tolerance_dps`` over a
centred window of ``window_s``: max - min <= 2 tolerance. Windows that straddle a ramp or a
step are not flat, so each plateau ends about window_s / 2 before its ramp starts, which
keeps the table's transients out of the constant-rate segment.
"""

from __future__ import annotations

import numpy as np


def window_mask(t_s: np.ndarray, t_start_s: float | None = None,
                t_end_s: float | None = None) -> np.ndarray:
    """Samples with t_start_s <= t < t_end_s (either bound optional)."""
    t = np.asarray(t_s, dtype=float)
    keep = np.ones(t.size, dtype=bool)
    if t_start_s is not None:
        keep &= t >= t_start_s
    if t_end_s is not None:
        keep &= t < t_end_s
    return keep


def find_plateaus(t_s: np.ndarray, ref_dps: np.ndarray, min_duration_s: float,
                  tolerance_dps: float, window_s: float = 1.0) -> list[dict]:
    """Constant-rate plateaus of a reference: [{rate_dps, t_start_s, t_end_s, n}], in time
    order; rate_dps is the plateau's median reference. Runs shorter than min_duration_s drop."""
    from scipy.ndimage import maximum_filter1d, minimum_filter1d  # slow to import: here only

    t = np.asarray(t_s, dtype=float)
    r = np.asarray(ref_dps, dtype=float)
    fs = 1.0 / np.median(np.diff(t))
    w = max(3, int(round(window_s * fs)) | 1)
    flat = (maximum_filter1d(r, w, mode="nearest") - minimum_filter1d(r, w, mode="nearest")
            <= 2.0 * tolerance_dps)
    edges = np.flatnonzero(np.diff(np.r_[0, flat.astype(np.int8), 0]))
    out = []
    for a, b in zip(edges[::2], edges[1::2]):
        if b - a < 2:
            continue
        # A slow drift can stay locally flat yet wander; split where it leaves the tolerance.
        for a2, b2 in _split_by_level(r, a, b, tolerance_dps):
            t0, t1 = float(t[a2]), float(t[b2 - 1] + 1.0 / fs)
            if t1 - t0 >= min_duration_s:
                out.append({"rate_dps": float(np.median(r[a2:b2])), "t_start_s": t0,
                            "t_end_s": t1, "n": int(b2 - a2)})
    return out


def _split_by_level(r: np.ndarray, a: int, b: int, tol: float) -> list[tuple[int, int]]:
    """Cut [a, b) wherever the value moves more than 2 tol from the start of its piece."""
    pieces, start = [], a
    for k in range(a, b):
        if abs(r[k] - r[start]) > 2.0 * tol:
            pieces.append((start, k))
            start = k
    pieces.append((start, b))
    return pieces
