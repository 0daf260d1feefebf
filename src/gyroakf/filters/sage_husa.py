"""Sage-Husa adaptive-R Kalman filter: R_k a fading-memory mean of bias-corrected squared
innovations. Compiled like :mod:`gyroakf.filters.kalman` (state model there, the per-sample
steps in :mod:`gyroakf.filters.steps`); units deg/s and (deg/s)^2."""

from __future__ import annotations

from gyroakf.common.jit import numba

from .steps import loop_state, p_history, predict_step, prepare, update_and_record


@numba.njit(cache=True, nogil=True)
def _sage_husa_core(z, coeffs, q, r0, x0, P0, b, r_min, p_out):
    n, m = z.size, x0.size
    x, P, Pn, u, est, r_out = loop_state(x0, P0, n)
    rk, bpow = r0, 1.0
    for k in range(n):
        xp, p00 = predict_step(coeffs, q, x, P, u, m)
        e = z[k] - xp
        bpow *= b  # b^(k+1), so d_0 = 1
        d = (1.0 - b) / (1.0 - bpow)
        rk = (1.0 - d) * rk + d * (e * e - p00)
        if rk < r_min:  # e^2 < H P- H^T makes the raw estimate negative
            rk = r_min
        P, Pn = update_and_record(k, x, P, Pn, u, xp, p00, z[k], rk, m, est, r_out, p_out)
    return est, r_out


def sage_husa(z, coeffs, q, r0, p0, b=0.97, r_min_dps2=1e-8, store_cov=False):
    """Sage-Husa adaptive-R Kalman filter with forgetting factor ``b``.

    Before the update at k::

        e_k = z_k - H X-_k
        d_k = (1 - b) / (1 - b^(k+1)),     k = 0, 1, ...
        R_k = max(r_min, (1 - d_k) R_{k-1} + d_k (e_k^2 - H P-_k H^T))

    and R_k is the R of the update at k. The clamp keeps R_k positive: the raw estimate is
    negative whenever e_k^2 < H P-_k H^T, and the clamped value is what the recursion
    carries on. Because d_0 = 1, R_{-1} = ``r0`` has weight 0: R_k is the normalised
    fading-memory mean (weights b^(k-j)) of the bias-corrected squared innovations
    0..k (before clamping); ``r0`` is kept for a signature common with the other filters.

    Parameters: z (deg/s), coeffs Phi_1..Phi_m, q (deg/s)^2, r0 (deg/s)^2, p0 (P_{-1} = p0 I),
    0 < b < 1. Returns (estimate_dps, r_dps2[, P history (n, m, m) if ``store_cov``]).

    Examples
    --------
    The paper's ARIMA(3,1,0) state model on 60 s of white noise of variance 0.0256
    (deg/s)^2 at 40 deg/s and 100 Hz:

    >>> import numpy as np
    >>> from gyroakf.noise import timeseries
    >>> m = timeseries.paper_model()
    >>> z = 40 + 0.16 * np.random.default_rng(0).standard_normal(6000)
    >>> estimate, r_k = sage_husa(z, m["arima"], m["q"], 0.0256, 0.0256)
    >>> round(float(np.var(estimate[100:]) / np.var(z)), 2), round(float(r_k[-1]), 4)
    (0.17, 0.0133)
    """
    if not 0.0 < b < 1.0:
        raise ValueError("forgetting factor b must be in (0, 1)")
    z, coeffs, x0, P0 = prepare(z, coeffs, p0)
    p_out = p_history(z.size, coeffs.size, store_cov)
    est, r = _sage_husa_core(z, coeffs, float(q), float(r0), x0, P0, float(b), float(r_min_dps2),
                             p_out)
    return (est, r, p_out) if store_cov else (est, r)
