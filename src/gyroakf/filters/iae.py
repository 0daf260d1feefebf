"""Innovation-based adaptive estimation of R (IAE, Mohamed & Schwarz 1999): R_k from the mean
squared innovation of a sliding window. Compiled like :mod:`gyroakf.filters.kalman` (state
model there, the per-sample steps in :mod:`gyroakf.filters.steps`); units deg/s and
(deg/s)^2."""

from __future__ import annotations

import numpy as np

from gyroakf.common.jit import numba

from .steps import loop_state, p_history, predict_step, prepare, update_and_record


@numba.njit(cache=True, nogil=True)
def _innovation_adaptive_core(z, coeffs, q, r0, x0, P0, window, r_min, p_out):
    n, m = z.size, x0.size
    x, P, Pn, u, est, r_out = loop_state(x0, P0, n)
    buf = np.empty(window)  # circular buffer of past squared innovations
    count, pos, ssum = 0, 0, 0.0
    for k in range(n):
        xp, p00 = predict_step(coeffs, q, x, P, u, m)
        if count == 0:
            rk = r0
        else:
            rk = ssum / count - p00
            if rk < r_min:
                rk = r_min
        e = z[k] - xp
        P, Pn = update_and_record(k, x, P, Pn, u, xp, p00, z[k], rk, m, est, r_out, p_out)
        e2 = e * e
        if count < window:
            buf[count] = e2
            ssum += e2
            count += 1
        else:
            ssum += e2 - buf[pos]
            buf[pos] = e2
            pos += 1
            if pos == window:
                # Re-sum once per window: an early huge innovation must not leave a
                # cancellation error in the running sum.
                pos = 0
                ssum = 0.0
                for i in range(window):
                    ssum += buf[i]
    return est, r_out


def innovation_adaptive(z, coeffs, q, r0, p0, window=100, r_min_dps2=1e-8, store_cov=False):
    """Innovation-based adaptive estimation of R (IAE, Mohamed & Schwarz 1999).

    Before the update at k (N = ``window``)::

        C_k = 1/N_k sum_{j=k-N_k}^{k-1} e_j^2,      N_k = min(N, k)
        R_k = max(r_min, C_k - H P-_k H^T)          (R_0 = r0: no innovation yet)

    C_k uses the innovations up to k-1 only, so R_k does not depend on z_k and the update
    at k is not self-referential (the paper's form averages e_{k-N+1..k}). H P-_k H^T is the
    current prediction's. R_k is floored at ``r_min_dps2`` (C_k can fall below H P- H^T).

    Returns (estimate_dps, r_dps2[, P history if ``store_cov``]).
    """
    window = int(window)
    if window < 1:
        raise ValueError("window must be >= 1")
    z, coeffs, x0, P0 = prepare(z, coeffs, p0)
    p_out = p_history(z.size, coeffs.size, store_cov)
    est, r = _innovation_adaptive_core(z, coeffs, float(q), float(r0), x0, P0, window,
                                       float(r_min_dps2), p_out)
    return (est, r, p_out) if store_cov else (est, r)
