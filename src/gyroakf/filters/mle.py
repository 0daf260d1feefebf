"""Maximum likelihood of the noise parameters q and R(w) from the Kalman filter's
innovations (prediction-error decomposition), on the state model of :mod:`gyroakf.filters.kalman`.

Units: rates deg/s, variances (deg/s)^2; R(w) takes the rate in rad/s (ascending
coefficients, as :mod:`gyroakf.noise.variance`).
"""

from __future__ import annotations

import functools

import numpy as np
from scipy.optimize import minimize

from gyroakf.common.jit import numba, read_only
from gyroakf.common.units import RPS_PER_DPS
from gyroakf.noise import timeseries as ts

from .steps import at_steady_state, initial_state, predict_step, prepare, r_array, steady_step, update_step

_LOG_2PI = float(np.log(2.0 * np.pi))


@functools.cache
def loglik_core(m: int):
    """The compiled innovations log-likelihood for state dimension ``m`` (a compile-time
    constant, as :func:`gyroakf.filters.kalman.kf_core`):
    ``core(z, coeffs, q, r, x0, P0, burn_in) -> log L``."""

    def core(z, coeffs, q, r, x0, P0, burn_in):
        n = z.size
        x, P = x0.copy(), P0.copy()
        Pn, u = np.empty_like(P), np.empty(m)
        per_sample = r.size == n
        ll = 0.0
        held, p00, s, log_s = n, 0.0, 1.0, 0.0  # held: the first sample at the held gain
        for k in range(n):
            rk = r[k] if per_sample else r[0]
            xp, p00 = predict_step(coeffs, q, x, P, u, m)
            s = p00 + rk
            log_s = np.log(s)
            e = z[k] - xp
            update_step(x, P, Pn, u, xp, p00, z[k], rk, m)
            steady = not per_sample and at_steady_state(P, Pn)
            P, Pn = Pn, P
            if k >= burn_in:
                ll -= 0.5 * (_LOG_2PI + log_s + e * e / s)
            if steady:
                held = k + 1
                break
        # S and the gain held (see gyroakf.filters.kalman): O(m) per step, in a loop of its own.
        s_inv = 1.0 / s
        for j in range(held, n):
            e = steady_step(coeffs, x, u, p00, s_inv, z[j], m)
            if j >= burn_in:
                ll -= 0.5 * (_LOG_2PI + log_s + e * e / s)
        return ll

    core.__qualname__ = core.__name__ = f"loglik_core_m{m}"
    return numba.njit(cache=True, nogil=True)(core)


def kf_loglik(z, coeffs, q, r, p0=None, burn_in=0):
    """Gaussian log-likelihood of the innovations (prediction-error decomposition)::

        log L = sum_{k >= burn_in} -1/2 (log(2 pi S_k) + e_k^2 / S_k)
        e_k = z_k - H X-_k,  S_k = H P-_k H^T + R_k

    with the filter of the module docstring; ``r`` scalar or one per sample (scalar: S and
    the gain are held once P has converged, as in :mod:`gyroakf.filters.kalman`). ``p0=None``
    uses P_{-1} = mean(r) I (the repo's P0 = R convention). The first ``burn_in`` terms,
    dominated by the arbitrary initial condition, are left out.
    """
    z, coeffs, _, _ = prepare(z, coeffs, 1.0)
    r_arr = r_array(r, z.size)
    x0, P0 = initial_state(z[0], coeffs.size, float(np.mean(r_arr)) if p0 is None else p0)
    return float(loglik_core(coeffs.size)(z, coeffs, float(q), r_arr, x0, P0, int(burn_in)))


def _residual_variance(z, coeffs):
    """Variance of the one-step AR residual of z itself: about q + R (1 + sum Phi_i^2)."""
    m = coeffs.size
    if z.size <= m + 1:
        return float(np.var(z)) or 1.0
    return float(np.var(ts.residuals(z, coeffs)))


def central_hessian(f, x: np.ndarray) -> np.ndarray:
    """Central-difference Hessian of a scalar f at x, each element from four evaluations::

        H_ij = [f(x + h_i e_i + h_j e_j) - f(x + h_i e_i - h_j e_j)
                - (f(x - h_i e_i + h_j e_j) - f(x - h_i e_i - h_j e_j))] / (4 h_i h_j)

    with h_i = eps^(1/4) max(abs(x_i), 0.1), the step that balances truncation against rounding
    for a second difference; the rule (and so the numbers) of statsmodels' ``approx_hess3``,
    which tests compare it with, without importing statsmodels (a third of a second of CPU per job)."""
    x = np.asarray(x, dtype=float)
    h = np.finfo(float).eps ** 0.25 * np.maximum(np.abs(x), 0.1)
    e = np.diag(h)
    out = np.outer(h, h)
    for i in range(x.size):
        for j in range(i, x.size):
            out[i, j] = out[j, i] = (f(x + e[i] + e[j]) - f(x + e[i] - e[j])
                                     - (f(x - e[i] + e[j]) - f(x - e[i] - e[j]))) / (4.0 * out[i, j])
    return out


def mle_noise(z_list, rate_dps_list, coeffs, order=2, p0=None, burn_in=100):
    """Maximum-likelihood q and rate-dependent R(w) = sum_i c_i w^i (w in rad/s, ascending).

    Each log j has one known constant rate w_j, so R is constant within it; the objective is
    the summed :func:`kf_loglik` over the logs (same q and coeffs, each log's own filter).
    ``p0=None``: P_{-1} = R(w_j) I in log j.

    Parameterisation (unconstrained theta = [log q, log v_1, ..., log v_{order+1}]): v_a =
    R(a_a) are the polynomial's values at order+1 anchor rates, c = A^{-1} v with A the
    Vandermonde matrix of the anchors. With exactly order+1 distinct rates the anchors are
    those rates, so q > 0 and R > 0 at every rate hold by construction and the fit is the
    per-rate ML variance interpolated exactly. With more rates the anchors are Chebyshev
    points of the rate span (positive there by construction) and a quadratic penalty keeps
    R(w_j) > 0 at the other rates. Fewer distinct rates than order+1 is an error.

    Optimiser: scipy L-BFGS-B on the mean negative log-likelihood per sample (well scaled
    gradients), 3-point numerical gradient. Standard errors: inverse of the central-difference
    Hessian (:func:`central_hessian`) of the total negative log-likelihood in theta, mapped
    by the delta method (q_se = q se(log q); cov(c) = J cov(log v) J^T, J = A^{-1} diag(v)).

    Returns a dict: q, q_se, var_coef_rps (R(w), ascending, w in rad/s), var_coef_se, loglik,
    nobs, converged (optimiser success and a positive-definite Hessian), message, plus
    anchor_rate_dps, anchor_r_dps2, cov_theta.
    """
    zs = [read_only(z) for z in z_list]
    rates_dps = np.asarray(rate_dps_list, dtype=float).ravel()
    if len(zs) != rates_dps.size or not zs:
        raise ValueError("need one known rate per log")
    coeffs = np.ascontiguousarray(coeffs, dtype=float)
    order = int(order)
    if order < 0:
        raise ValueError("order must be >= 0")
    k = order + 1
    w_rps = rates_dps * RPS_PER_DPS
    distinct = np.unique(w_rps)
    if distinct.size < k:
        raise ValueError(f"{distinct.size} distinct rates cannot determine a polynomial of order {order}")
    exact = distinct.size == k
    if exact:
        anchors = distinct
        M = (w_rps[:, None] == anchors[None, :]).astype(float)  # R of log j = v of its rate
    else:
        mid, half = 0.5 * (distinct[0] + distinct[-1]), 0.5 * (distinct[-1] - distinct[0])
        anchors = mid - half * np.cos(np.pi * (2 * np.arange(k) + 1) / (2 * k))
        M = np.linalg.solve(np.vander(anchors, k, increasing=True).T,
                            np.vander(w_rps, k, increasing=True).T).T
    A = np.vander(anchors, k, increasing=True)
    nobs = int(sum(max(z.size - burn_in, 0) for z in zs))
    if nobs == 0:
        raise ValueError("no samples after burn-in")

    def r_logs(theta):
        return M @ np.exp(theta[1:])

    def loglik(theta):
        q = float(np.exp(theta[0]))
        return sum(kf_loglik(z, coeffs, q, r, p0=r if p0 is None else p0, burn_in=burn_in)
                   for z, r in zip(zs, r_logs(theta)))

    def nll(theta):
        r = r_logs(theta)
        tiny = 1e-9 * float(np.exp(theta[1:]).max())
        bad = r < tiny
        if not bad.any():
            return -loglik(theta)
        # Outside the admissible set (only possible with more rates than order+1):
        # evaluate at R clipped to tiny and add a penalty growing with the violation.
        q = float(np.exp(theta[0]))
        rc = np.maximum(r, tiny)
        ll = sum(kf_loglik(z, coeffs, q, rj, p0=rj if p0 is None else p0, burn_in=burn_in)
                 for z, rj in zip(zs, rc))
        return -ll + nobs * 1e3 * float(np.sum(((tiny - r[bad]) / np.exp(theta[1:]).mean()) ** 2))

    # Start: split each log's AR residual variance ~ q + R (1 + sum Phi^2) evenly.
    var_e = np.array([_residual_variance(z, coeffs) for z in zs])
    r_start = var_e / (2.0 * (1.0 + coeffs @ coeffs))
    q_start = 0.5 * float(var_e.mean())
    if exact:
        v_start = np.array([r_start[w_rps == a].mean() for a in anchors])
    else:
        c_start = np.linalg.lstsq(np.vander(w_rps, k, increasing=True), r_start, rcond=None)[0]
        v_start = np.maximum(A @ c_start, 0.1 * r_start.mean())
    theta0 = np.r_[np.log(q_start), np.log(v_start)]

    res = minimize(lambda t: nll(t) / nobs, theta0, method="L-BFGS-B", jac="3-point",
                   options={"gtol": 1e-9, "ftol": 1e-14, "maxiter": 2000})
    theta = res.x
    Hm = central_hessian(nll, theta)
    eig = np.linalg.eigvalsh(0.5 * (Hm + Hm.T))
    pd = bool(eig.min() > 0)
    cov = np.linalg.inv(Hm) if pd else np.full_like(Hm, np.nan)
    q = float(np.exp(theta[0]))
    v = np.exp(theta[1:])
    Ainv = np.linalg.inv(A)
    var_coef_rps = Ainv @ v
    J = Ainv * v[None, :]
    var_coef_cov = J @ cov[1:, 1:] @ J.T
    return {"q": q, "q_se": float(q * np.sqrt(cov[0, 0])), "var_coef_rps": var_coef_rps,
            "var_coef_se": np.sqrt(np.diag(var_coef_cov)), "loglik": float(loglik(theta)), "nobs": nobs,
            "converged": bool(res.success) and pd, "message": str(res.message),
            "anchor_rate_dps": anchors / RPS_PER_DPS, "anchor_r_dps2": v, "cov_theta": cov}
