"""Variational-Bayes adaptive Kalman filter (Särkkä & Nummenmaa 2009): an inverse-gamma
posterior of R_k updated by fixed-point iterations. Compiled like
:mod:`gyroakf.filters.kalman` (state model there, the per-sample steps in
:mod:`gyroakf.filters.steps`); units deg/s and (deg/s)^2."""

from __future__ import annotations

from gyroakf.common.jit import numba

from .steps import loop_state, p_history, predict_step, prepare, update_and_record


@numba.njit(cache=True, nogil=True)
def _vb_core(z, coeffs, q, r0, x0, P0, rho, iterations, alpha0, p_out):
    n, m = z.size, x0.size
    x, P, Pn, u, est, r_out = loop_state(x0, P0, n)
    alpha, beta = alpha0, alpha0 * r0
    for k in range(n):
        xp, p00 = predict_step(coeffs, q, x, P, u, m)
        beta_m = rho * beta
        alpha = rho * alpha + 0.5
        beta = beta_m
        e = z[k] - xp
        rk = beta / alpha
        for _ in range(iterations):
            rk = beta / alpha
            s = p00 + rk
            # Only H X_k and H P_k H^T enter beta: z - H X_k = e R/S, H P_k H^T = p R/S.
            res = e * rk / s
            beta = beta_m + 0.5 * (res * res + p00 * rk / s)
        P, Pn = update_and_record(k, x, P, Pn, u, xp, p00, z[k], rk, m, est, r_out, p_out)
    return est, r_out


def vb_adaptive(z, coeffs, q, r0, p0, rho=1 - 1e-3, iterations=3, alpha0=1.0, store_cov=False):
    """Variational-Bayes adaptive Kalman filter (Särkkä & Nummenmaa 2009), scalar R.

    Posterior q(X_k, R_k) = N(X_k; X, P) Inv-Gamma(R_k; alpha, beta), prior alpha_{-1} =
    ``alpha0``, beta_{-1} = alpha0 r0. Predict (heuristic dynamics of R, 0 < rho <= 1)::

        X- = Phi X_{k-1},  P- = Phi P_{k-1} Phi^T + Q,  alpha- = rho alpha,  beta- = rho beta

    Update: alpha_k = alpha- + 1/2, beta^(0) = beta-, then for i = 1..``iterations``::

        R^(i) = beta^(i-1) / alpha_k
        S = H P- H^T + R^(i),  K = P- H^T / S
        X^(i) = X- + K (z_k - H X-),  P^(i) = P- - K H P-
        beta^(i) = beta- + ((z_k - H X^(i))^2 + H P^(i) H^T) / 2

    X_k = X^(N), P_k = P^(N), beta_k = beta^(N). The returned R_k is R^(N), the R of the
    final update (not beta_k / alpha_k). No floor is needed: beta > 0 for beta_{-1} > 0.

    Returns (estimate_dps, r_dps2[, P history if ``store_cov``]).
    """
    iterations = int(iterations)
    if iterations < 1:
        raise ValueError("iterations must be >= 1")
    if not 0.0 < rho <= 1.0:
        raise ValueError("rho must be in (0, 1]")
    if alpha0 <= 0 or r0 <= 0:
        raise ValueError("alpha0 and r0 must be positive")
    z, coeffs, x0, P0 = prepare(z, coeffs, p0)
    p_out = p_history(z.size, coeffs.size, store_cov)
    est, r = _vb_core(z, coeffs, float(q), float(r0), x0, P0, float(rho), iterations,
                      float(alpha0), p_out)
    return (est, r, p_out) if store_cov else (est, r)
