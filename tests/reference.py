"""Plain generic-matrix forms of the package's compiled filters: the definitions the tests
compare the fast, structured code with (not part of the package: nothing else uses them).

State model as in :mod:`gyroakf.filters.kalman`: X_k = Phi X_{k-1} + w_k, z_k = H X_k + v_k.
"""

import numpy as np

from gyroakf.common.units import RPS_PER_DPS
from gyroakf.filters.steps import initial_state
from gyroakf.noise import timeseries as ts


def kf_reference(z, phi, q, p0, r=None, var_coef_rps=None, floor_dps2=0.0):
    """Plain generic-matrix Kalman filter (the definition), for cross-checking the core.

    Returns (estimate, r_used, P history).
    """
    z = np.asarray(z, dtype=float)
    m = phi.shape[0]
    _, H, Q = _model_matrices(phi[0], q)
    x, P = initial_state(z[0], m, p0)
    r_arr = None if r is None else np.broadcast_to(np.asarray(r, float), z.shape)
    est, r_used, hist = np.empty(z.size), np.empty(z.size), np.empty((z.size, m, m))
    for k in range(z.size):
        if var_coef_rps is not None:
            rk = max(floor_dps2, np.polynomial.polynomial.polyval(x[0] * RPS_PER_DPS, var_coef_rps))
        else:
            rk = r_arr[k]
        x = phi @ x
        P = phi @ P @ phi.T + Q
        S = (H @ P @ H.T)[0, 0] + rk
        K = P @ H.T / S
        x = x + (K * (z[k] - (H @ x)[0])).ravel()
        P = P - K @ H @ P
        est[k], r_used[k], hist[k] = x[0], rk, P
    return est, r_used, hist


def _model_matrices(coeffs, q):
    phi = ts.companion(np.asarray(coeffs, dtype=float))
    m = phi.shape[0]
    H = np.zeros((1, m))
    H[0, 0] = 1.0
    Q = np.zeros((m, m))
    Q[0, 0] = q
    return phi, H, Q


def _ref_update(xm, Pm, H, zk, rk):
    S = (H @ Pm @ H.T)[0, 0] + rk
    K = Pm @ H.T / S
    x = xm + (K * (zk - (H @ xm)[0])).ravel()
    P = Pm - K @ H @ Pm
    return x, P


def sage_husa_reference(z, coeffs, q, r0, p0, b=0.97, r_min_dps2=1e-8):
    """Plain generic-matrix form of :func:`sage_husa`. Returns (estimate, r, P history)."""
    z = np.asarray(z, dtype=float)
    phi, H, Q = _model_matrices(coeffs, q)
    x, P = initial_state(z[0], phi.shape[0], p0)
    rk = float(r0)
    est, r_out, hist = np.empty(z.size), np.empty(z.size), np.empty((z.size,) + P.shape)
    for k in range(z.size):
        xm, Pm = phi @ x, phi @ P @ phi.T + Q
        e = z[k] - (H @ xm)[0]
        d = (1 - b) / (1 - b ** (k + 1))
        rk = max(r_min_dps2, (1 - d) * rk + d * (e**2 - (H @ Pm @ H.T)[0, 0]))
        x, P = _ref_update(xm, Pm, H, z[k], rk)
        est[k], r_out[k], hist[k] = x[0], rk, P
    return est, r_out, hist


def innovation_adaptive_reference(z, coeffs, q, r0, p0, window=100, r_min_dps2=1e-8):
    """Plain generic-matrix form of :func:`innovation_adaptive`. Returns (estimate, r, P)."""
    z = np.asarray(z, dtype=float)
    phi, H, Q = _model_matrices(coeffs, q)
    x, P = initial_state(z[0], phi.shape[0], p0)
    e2 = np.empty(z.size)
    est, r_out, hist = np.empty(z.size), np.empty(z.size), np.empty((z.size,) + P.shape)
    for k in range(z.size):
        xm, Pm = phi @ x, phi @ P @ phi.T + Q
        if k == 0:
            rk = float(r0)
        else:
            rk = max(r_min_dps2, e2[max(0, k - window):k].mean() - (H @ Pm @ H.T)[0, 0])
        e2[k] = (z[k] - (H @ xm)[0]) ** 2
        x, P = _ref_update(xm, Pm, H, z[k], rk)
        est[k], r_out[k], hist[k] = x[0], rk, P
    return est, r_out, hist


def vb_adaptive_reference(z, coeffs, q, r0, p0, rho=1 - 1e-3, iterations=3, alpha0=1.0):
    """Plain generic-matrix form of :func:`vb_adaptive` (full KF update every iteration)."""
    z = np.asarray(z, dtype=float)
    phi, H, Q = _model_matrices(coeffs, q)
    x, P = initial_state(z[0], phi.shape[0], p0)
    alpha, beta = float(alpha0), float(alpha0) * float(r0)
    est, r_out, hist = np.empty(z.size), np.empty(z.size), np.empty((z.size,) + P.shape)
    for k in range(z.size):
        xm, Pm = phi @ x, phi @ P @ phi.T + Q
        alpha, beta_m = rho * alpha + 0.5, rho * beta
        beta = beta_m
        for _ in range(iterations):
            rk = beta / alpha
            x, P = _ref_update(xm, Pm, H, z[k], rk)
            beta = beta_m + 0.5 * ((z[k] - (H @ x)[0]) ** 2 + (H @ P @ H.T)[0, 0])
        est[k], r_out[k], hist[k] = x[0], rk, P
    return est, r_out, hist


def rts_reference(z, coeffs, q, r, p0):
    """Plain generic-matrix RTS smoother, storing X-, P-, X, P. Returns (estimate, var)."""
    z = np.asarray(z, dtype=float)
    n = z.size
    phi, H, Q = _model_matrices(coeffs, q)
    m = phi.shape[0]
    r_arr = np.broadcast_to(np.asarray(r, dtype=float), z.shape)
    x, P = initial_state(z[0], m, p0)
    Xm, Pm, X, Pf = np.empty((n, m)), np.empty((n, m, m)), np.empty((n, m)), np.empty((n, m, m))
    for k in range(n):
        Xm[k], Pm[k] = phi @ x, phi @ P @ phi.T + Q
        x, P = _ref_update(Xm[k], Pm[k], H, z[k], r_arr[k])
        X[k], Pf[k] = x, P
    xs, Ps = X[-1], Pf[-1]
    est, var = np.empty(n), np.empty(n)
    est[-1], var[-1] = xs[0], Ps[0, 0]
    for k in range(n - 2, -1, -1):
        C = Pf[k] @ phi.T @ np.linalg.inv(Pm[k + 1])
        xs = X[k] + C @ (xs - Xm[k + 1])
        Ps = Pf[k] + C @ (Ps - Pm[k + 1]) @ C.T
        est[k], var[k] = xs[0], Ps[0, 0]
    return est, var


def kf_loglik_reference(z, coeffs, q, r, p0, burn_in=0):
    """Plain generic-matrix form of :func:`kf_loglik` (explicit ``p0``)."""
    z = np.asarray(z, dtype=float)
    phi, H, Q = _model_matrices(coeffs, q)
    r_arr = np.broadcast_to(np.asarray(r, dtype=float), z.shape)
    x, P = initial_state(z[0], phi.shape[0], p0)
    ll = 0.0
    for k in range(z.size):
        xm, Pm = phi @ x, phi @ P @ phi.T + Q
        S = (H @ Pm @ H.T)[0, 0] + r_arr[k]
        e = z[k] - (H @ xm)[0]
        if k >= burn_in:
            ll += -0.5 * (np.log(2 * np.pi * S) + e**2 / S)
        x, P = _ref_update(xm, Pm, H, z[k], r_arr[k])
    return ll


def lowpass_reference(z, alpha):
    """The first-order IIR as a loop: y_0 = z_0, y_k = y_{k-1} + alpha (z_k - y_{k-1})."""
    y, acc = np.empty(len(z)), z[0]
    for k, zk in enumerate(z):
        acc += alpha * (zk - acc)
        y[k] = acc
    return y


def moving_average_reference(z, n):
    """The causal moving average as a loop: mean of z_{max(0, k-n+1)..k}."""
    return np.array([np.mean(z[max(0, k - n + 1):k + 1]) for k in range(len(z))])


def statespace_reference(z, Phi, Q, H, x0, P0, r=None, var_coef_rps=None, floor_dps2=0.0):
    """Plain matrix Kalman filter for any (Phi, Q, H) and scalar R_k: the definition the
    GMWM state model's compiled core is compared with. Returns (X_k[0], R_k) per sample."""
    z = np.asarray(z, dtype=float)
    H = np.asarray(H, dtype=float)[None, :]
    x, P = np.array(x0, dtype=float), np.array(P0, dtype=float)
    r_arr = None if r is None else np.broadcast_to(np.asarray(r, float), z.shape)
    est, r_used = np.empty(z.size), np.empty(z.size)
    for k in range(z.size):
        if var_coef_rps is not None:
            rk = max(floor_dps2, np.polynomial.polynomial.polyval(x[0] * RPS_PER_DPS, var_coef_rps))
        else:
            rk = r_arr[k]
        x, P = _ref_update(Phi @ x, Phi @ P @ Phi.T + Q, H, z[k], rk)
        est[k], r_used[k] = x[0], rk
    return est, r_used
