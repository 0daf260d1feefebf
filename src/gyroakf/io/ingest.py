"""Ingest-time cleaning and references of raw logs: despiking, and the turntable rate of a
run known only by its commanded rate and total angle."""

from __future__ import annotations

import numpy as np

from .quality import robust_sd, set_aside, spike_indices


def despike(y: np.ndarray, k_sigma: float,
            keep_out: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Replace by linear interpolation between their good neighbours the samples more than k
    robust sigmas (:func:`quality.robust_sd`) from the median, and the glitches that
    :func:`quality.spike_indices` finds (which a drifting log's median would hide), except
    where ``keep_out`` is true. Returns (cleaned copy, spike indices)."""
    med = np.median(y)
    sigma = robust_sd(y)
    level = np.flatnonzero(np.abs(y - med) > k_sigma * sigma) if sigma > 0 else np.array([], int)
    bad = np.union1d(level, spike_indices(y, keep_out=keep_out))
    if keep_out is not None:
        bad = bad[~keep_out[bad]]
    return (set_aside(y, bad) if bad.size else y.copy()), bad


def trapezoid_reference(t_s: np.ndarray, y: np.ndarray, rate_dps: float, angle_deg: float,
                        rest_s: float = 2.0) -> np.ndarray:
    """Turntable rate of a start - constant rate - stop run known only by its commanded rate
    and total angle (no encoder log).

    The rest level is the median of the first and last ``rest_s``; the ramps are located where
    the output, less that level, crosses 10 % and 90 % of the commanded rate, extrapolated
    linearly to 0 and 100 %; the hold then lasts so that the profile turns exactly
    ``angle_deg``. Timing therefore comes from the gyro itself, the levels from the command.
    """
    fs = 1.0 / np.median(np.diff(t_s))
    n_rest = max(1, int(rest_s * fs))
    rest = np.median(np.r_[y[:n_rest], y[-n_rest:]])
    u = (y - rest) / rate_dps  # 0 at rest, 1 at the commanded rate
    above = np.flatnonzero(u > 0.5)
    if above.size == 0:
        raise ValueError("the output never reaches half the commanded rate")
    i_up, i_down = above[0], above[-1]

    def walk(start, step, keep_going):
        i = start
        while 0 < i < u.size - 1 and keep_going(u[i]):
            i += step
        return t_s[i]

    # Rising edge: back from the first sample above 1/2 until below 10 %, forward until 90 %;
    # falling edge the mirror image.
    t10_up = walk(i_up, -1, lambda v: v > 0.1)
    t90_up = walk(i_up, +1, lambda v: v < 0.9)
    t90_dn = walk(i_down, -1, lambda v: v < 0.9)
    t10_dn = walk(i_down, +1, lambda v: v > 0.1)
    ramp_up = (t90_up - t10_up) / 0.8
    ramp_dn = (t10_dn - t90_dn) / 0.8
    t0 = t10_up - 0.1 * ramp_up
    t1 = t0 + ramp_up
    hold = angle_deg / abs(rate_dps) - 0.5 * (ramp_up + ramp_dn)
    t2 = t1 + max(hold, 0.0)
    t3 = t2 + ramp_dn
    return np.interp(t_s, [t0, t1, t2, t3], [0.0, rate_dps, rate_dps, 0.0], left=0.0, right=0.0)
