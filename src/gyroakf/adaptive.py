"""Adaptive-R Kalman filters, the RTS smoother, causal low-pass baselines and the
maximum-likelihood fit of the noise parameters, all on the state model of :mod:`gyroakf.kalman`.

State model (identical to :mod:`gyroakf.kalman`)::

    X_k = Phi X_{k-1} + w_k,    Phi = companion(Phi_1..Phi_m),  Q = E[w w^T] = q e_1 e_1^T
    z_k = H X_k + v_k,          H = e_1 = [1, 0, ..., 0],       E[v_k^2] = R_k

Initial condition (:func:`gyroakf.kalman.initial_state`): X_{-1} = z_0 [1..1], P_{-1} = p0 I;
every sample k = 0..n-1, including the first, is a predict + update::

    X- = Phi X_{k-1}                 P- = Phi P_{k-1} Phi^T + Q
    e_k = z_k - H X-                 S_k = H P- H^T + R_k
    K  = P- H^T / S_k
    X_k = X- + K e_k                 P_k = P- - K H P-

The adaptive filters differ only in how R_k is chosen before the update at k.

Implementation: each per-sample loop is an ordinary ``numba.njit(cache=True, nogil=True)``
function over arrays of runtime size m (one disk-cache entry per function, no per-m
closures), O(m^2) per step through the companion structure of :func:`gyroakf.kalman.kf_core`.
Each has a ``*_reference`` in the plain generic-matrix form above that the tests compare it to.

Units: rates deg/s, variances (deg/s)^2; variance polynomials take the rate in rad/s
(ascending coefficients, as :mod:`gyroakf.variance`).
"""

from __future__ import annotations

import numba
import numpy as np
from scipy.optimize import minimize

from . import kalman
from . import timeseries as ts
from .kalman import predict_step, update_step
from .units import RPS_PER_DPS

_LOG_2PI = float(np.log(2.0 * np.pi))

# How tables, figures and the report name every filter the pipeline compares.
FILTER_NAMES = {"kf": "KF", "akf": "A-KF", "akf_mle": "A-KF (MLE q, R)", "sage_husa": "Sage-Husa",
                "iae": "IAE", "vb": "VB-AKF", "rts": "RTS smoother (offline)",
                "lowpass_iir": "IIR low-pass at the A-KF's lag",
                "moving_average": "moving average at the A-KF's lag"}


# --------------------------------------------------------------------------------------
# Compiled building blocks (structured predict / update, see kalman.kf_core)
# --------------------------------------------------------------------------------------

@numba.njit(cache=True, nogil=True)
def _sage_husa_core(z, coeffs, q, r0, x0, P0, b, r_min, p_out):
    n, m = z.size, x0.size
    x, P = x0.copy(), P0.copy()
    Pn, u = np.empty_like(P), np.empty(m)
    est, r_out = np.empty(n), np.empty(n)
    store = p_out.shape[0] == n
    rk, bpow = r0, 1.0
    for k in range(n):
        xp, p00 = predict_step(coeffs, q, x, P, u, m)
        e = z[k] - xp
        bpow *= b  # b^(k+1), so d_0 = 1
        d = (1.0 - b) / (1.0 - bpow)
        rk = (1.0 - d) * rk + d * (e * e - p00)
        if rk < r_min:  # e^2 < H P- H^T makes the raw estimate negative
            rk = r_min
        update_step(x, P, Pn, u, xp, p00, z[k], rk, m)
        P, Pn = Pn, P
        est[k], r_out[k] = x[0], rk
        if store:
            p_out[k] = P
    return est, r_out


@numba.njit(cache=True, nogil=True)
def _innovation_adaptive_core(z, coeffs, q, r0, x0, P0, window, r_min, p_out):
    n, m = z.size, x0.size
    x, P = x0.copy(), P0.copy()
    Pn, u = np.empty_like(P), np.empty(m)
    est, r_out = np.empty(n), np.empty(n)
    store = p_out.shape[0] == n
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
        update_step(x, P, Pn, u, xp, p00, z[k], rk, m)
        P, Pn = Pn, P
        est[k], r_out[k] = x[0], rk
        if store:
            p_out[k] = P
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


@numba.njit(cache=True, nogil=True)
def _vb_core(z, coeffs, q, r0, x0, P0, rho, iterations, alpha0, p_out):
    n, m = z.size, x0.size
    x, P = x0.copy(), P0.copy()
    Pn, u = np.empty_like(P), np.empty(m)
    est, r_out = np.empty(n), np.empty(n)
    store = p_out.shape[0] == n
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
        update_step(x, P, Pn, u, xp, p00, z[k], rk, m)
        P, Pn = Pn, P
        est[k], r_out[k] = x[0], rk
        if store:
            p_out[k] = P
    return est, r_out


@numba.njit(cache=True, nogil=True)
def _loglik_core(z, coeffs, q, r, x0, P0, burn_in):
    n, m = z.size, x0.size
    x, P = x0.copy(), P0.copy()
    Pn, u = np.empty_like(P), np.empty(m)
    per_sample = r.size == n
    ll = 0.0
    for k in range(n):
        rk = r[k] if per_sample else r[0]
        xp, p00 = predict_step(coeffs, q, x, P, u, m)
        s = p00 + rk
        e = z[k] - xp
        if k >= burn_in:
            ll -= 0.5 * (_LOG_2PI + np.log(s) + e * e / s)
        update_step(x, P, Pn, u, xp, p00, z[k], rk, m)
        P, Pn = Pn, P
    return ll


@numba.njit(cache=True, nogil=True)
def _cholesky_solve(S, B, L):
    """Solve S X = B in place of B for symmetric positive-definite S (L: work matrix)."""
    m = S.shape[0]
    for j in range(m):
        d = S[j, j]
        for t in range(j):
            d -= L[j, t] * L[j, t]
        L[j, j] = np.sqrt(d)
        for i in range(j + 1, m):
            v = S[i, j]
            for t in range(j):
                v -= L[i, t] * L[j, t]
            L[i, j] = v / L[j, j]
    for c in range(B.shape[1]):
        for i in range(m):  # L y = b
            v = B[i, c]
            for t in range(i):
                v -= L[i, t] * B[t, c]
            B[i, c] = v / L[i, i]
        for i in range(m - 1, -1, -1):  # L^T x = y
            v = B[i, c]
            for t in range(i + 1, m):
                v -= L[t, i] * B[t, c]
            B[i, c] = v / L[i, i]


@numba.njit(cache=True, nogil=True)
def _rts_core(z, coeffs, q, r, x0, P0):
    n, m = z.size, x0.size
    x, P = x0.copy(), P0.copy()
    Pn, u = np.empty_like(P), np.empty(m)
    xs, Ps = np.empty((n, m)), np.empty((n, m, m))
    per_sample = r.size == n
    for k in range(n):
        rk = r[k] if per_sample else r[0]
        xp, p00 = predict_step(coeffs, q, x, P, u, m)
        update_step(x, P, Pn, u, xp, p00, z[k], rk, m)
        P, Pn = Pn, P
        xs[k] = x
        Ps[k] = P
    # Backward pass. X-_{k+1}, P-_{k+1} are recomputed from X_k, P_k (not stored: half the
    # memory); products with Phi use the companion shift, the gain C_k^T = P-^{-1} Phi P_k
    # comes from an in-place Cholesky solve (P- is SPD), so no per-step allocation.
    est, var = np.empty(n), np.empty(n)
    xsm, Psm = xs[n - 1].copy(), Ps[n - 1].copy()
    est[n - 1], var[n - 1] = xsm[0], Psm[0, 0]
    A, Pp, Ct, L, T = (np.empty((m, m)), np.empty((m, m)), np.empty((m, m)),
                       np.zeros((m, m)), np.empty((m, m)))
    diff, xnew = np.empty(m), np.empty(m)
    for k in range(n - 2, -1, -1):
        Pk, xk = Ps[k], xs[k]
        for j in range(m):                        # A = Phi P_k
            v = 0.0
            for i in range(m):
                v += coeffs[i] * Pk[i, j]
            A[0, j] = v
            for i in range(1, m):
                A[i, j] = Pk[i - 1, j]
        for i in range(m):                        # P-_{k+1} = A Phi^T + Q
            v = 0.0
            for j in range(m):
                v += A[i, j] * coeffs[j]
            Pp[i, 0] = v
            for j in range(1, m):
                Pp[i, j] = A[i, j - 1]
        Pp[0, 0] += q
        v = 0.0                                   # X-_{k+1} = Phi X_k
        for i in range(m):
            v += coeffs[i] * xk[i]
        diff[0] = xsm[0] - v
        for i in range(1, m):
            diff[i] = xsm[i] - xk[i - 1]
        Ct[:, :] = A
        _cholesky_solve(Pp, Ct, L)                # C^T
        for i in range(m):                        # X^s_k = X_k + C (X^s_{k+1} - X-_{k+1})
            v = xk[i]
            for j in range(m):
                v += Ct[j, i] * diff[j]
            xnew[i] = v
        xsm[:] = xnew
        for i in range(m):                        # T = (P^s_{k+1} - P-_{k+1}) C^T
            for j in range(m):
                v = 0.0
                for t in range(m):
                    v += (Psm[i, t] - Pp[i, t]) * Ct[t, j]
                T[i, j] = v
        for i in range(m):                        # P^s_k = P_k + C T
            for j in range(m):
                v = Pk[i, j]
                for t in range(m):
                    v += Ct[t, i] * T[t, j]
                Psm[i, j] = v
        est[k], var[k] = xsm[0], Psm[0, 0]
    return est, var


@numba.njit(cache=True, nogil=True)
def _lowpass_core(z, alpha):
    y = np.empty(z.size)
    acc = z[0]
    for k in range(z.size):
        acc += alpha * (z[k] - acc)
        y[k] = acc
    return y


@numba.njit(cache=True, nogil=True)
def _moving_average_core(z, n):
    y = np.empty(z.size)
    s = 0.0
    for k in range(z.size):
        s += z[k]
        if k >= n:
            s -= z[k - n]
            if (k + 1) % n == 0:  # re-sum once per window against drift
                s = 0.0
                for i in range(k - n + 1, k + 1):
                    s += z[i]
        y[k] = s / min(k + 1, n)
    return y


# --------------------------------------------------------------------------------------
# Argument handling
# --------------------------------------------------------------------------------------

def _prepare(z, coeffs, p0):
    z = np.ascontiguousarray(z, dtype=float)
    if z.ndim != 1 or z.size == 0:
        raise ValueError("z must be a non-empty 1-d array")
    coeffs = np.ascontiguousarray(coeffs, dtype=float)
    x0, P0 = kalman.initial_state(z[0], coeffs.size, p0)
    return z, coeffs, x0, P0


def _r_array(r, n):
    r_arr = np.ascontiguousarray(np.atleast_1d(r), dtype=float)
    if r_arr.ndim != 1 or r_arr.size not in (1, n):
        raise ValueError(f"r has {r_arr.size} values for {n} samples")
    return r_arr


def _p_out(n, m, store_cov):
    return np.empty((n if store_cov else 0, m, m))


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


# --------------------------------------------------------------------------------------
# a) Sage-Husa
# --------------------------------------------------------------------------------------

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
    """
    if not 0.0 < b < 1.0:
        raise ValueError("forgetting factor b must be in (0, 1)")
    z, coeffs, x0, P0 = _prepare(z, coeffs, p0)
    p_out = _p_out(z.size, coeffs.size, store_cov)
    est, r = _sage_husa_core(z, coeffs, float(q), float(r0), x0, P0, float(b), float(r_min_dps2),
                             p_out)
    return (est, r, p_out) if store_cov else (est, r)


def sage_husa_reference(z, coeffs, q, r0, p0, b=0.97, r_min_dps2=1e-8):
    """Plain generic-matrix form of :func:`sage_husa`. Returns (estimate, r, P history)."""
    z = np.asarray(z, dtype=float)
    phi, H, Q = _model_matrices(coeffs, q)
    x, P = kalman.initial_state(z[0], phi.shape[0], p0)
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


# --------------------------------------------------------------------------------------
# b) Innovation-based adaptive estimation
# --------------------------------------------------------------------------------------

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
    z, coeffs, x0, P0 = _prepare(z, coeffs, p0)
    p_out = _p_out(z.size, coeffs.size, store_cov)
    est, r = _innovation_adaptive_core(z, coeffs, float(q), float(r0), x0, P0, window,
                                       float(r_min_dps2), p_out)
    return (est, r, p_out) if store_cov else (est, r)


def innovation_adaptive_reference(z, coeffs, q, r0, p0, window=100, r_min_dps2=1e-8):
    """Plain generic-matrix form of :func:`innovation_adaptive`. Returns (estimate, r, P)."""
    z = np.asarray(z, dtype=float)
    phi, H, Q = _model_matrices(coeffs, q)
    x, P = kalman.initial_state(z[0], phi.shape[0], p0)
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


# --------------------------------------------------------------------------------------
# c) Variational Bayes (Särkkä & Nummenmaa 2009)
# --------------------------------------------------------------------------------------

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
    z, coeffs, x0, P0 = _prepare(z, coeffs, p0)
    p_out = _p_out(z.size, coeffs.size, store_cov)
    est, r = _vb_core(z, coeffs, float(q), float(r0), x0, P0, float(rho), iterations,
                      float(alpha0), p_out)
    return (est, r, p_out) if store_cov else (est, r)


def vb_adaptive_reference(z, coeffs, q, r0, p0, rho=1 - 1e-3, iterations=3, alpha0=1.0):
    """Plain generic-matrix form of :func:`vb_adaptive` (full KF update every iteration)."""
    z = np.asarray(z, dtype=float)
    phi, H, Q = _model_matrices(coeffs, q)
    x, P = kalman.initial_state(z[0], phi.shape[0], p0)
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


# --------------------------------------------------------------------------------------
# d) Rauch-Tung-Striebel smoother
# --------------------------------------------------------------------------------------

def rts_smoother(z, coeffs, q, r, p0, return_var=False):
    """Rauch-Tung-Striebel fixed-interval smoother: the offline (non-causal) bound.

    Forward: the Kalman filter of the module docstring with R_k = ``r`` (scalar or one
    per sample), keeping X_k, P_k. Backward, from X^s_{n-1} = X_{n-1}, P^s_{n-1} = P_{n-1}::

        X-_{k+1} = Phi X_k,  P-_{k+1} = Phi P_k Phi^T + Q
        C_k = P_k Phi^T (P-_{k+1})^{-1}
        X^s_k = X_k + C_k (X^s_{k+1} - X-_{k+1})
        P^s_k = P_k + C_k (P^s_{k+1} - P-_{k+1}) C_k^T

    Both passes are compiled (backward: companion-structured products and an in-place
    Cholesky solve, O(m^3) per step); memory is O(n m^2) for the stored X_k, P_k.
    Returns the smoothed state 0 (deg/s), and with ``return_var`` also P^s_k[0, 0] ((deg/s)^2).
    """
    z, coeffs, x0, P0 = _prepare(z, coeffs, p0)
    est, var = _rts_core(z, coeffs, float(q), _r_array(r, z.size), x0, P0)
    return (est, var) if return_var else est


def rts_reference(z, coeffs, q, r, p0):
    """Plain generic-matrix RTS smoother, storing X-, P-, X, P. Returns (estimate, var)."""
    z = np.asarray(z, dtype=float)
    n = z.size
    phi, H, Q = _model_matrices(coeffs, q)
    m = phi.shape[0]
    r_arr = np.broadcast_to(np.asarray(r, dtype=float), z.shape)
    x, P = kalman.initial_state(z[0], m, p0)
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


# --------------------------------------------------------------------------------------
# e) Causal low-pass baselines
# --------------------------------------------------------------------------------------

def first_order_lowpass(z, alpha):
    """First-order IIR (exponential smoothing), causal::

        y_0 = z_0,    y_k = y_{k-1} + alpha (z_k - y_{k-1}),   0 < alpha <= 1

    On a ramp it lags by (1 - alpha) / alpha samples in steady state.
    """
    if not 0.0 < alpha <= 1.0:
        raise ValueError("alpha must be in (0, 1]")
    z = np.ascontiguousarray(z, dtype=float)
    return _lowpass_core(z, float(alpha)) if z.size else z.copy()


def moving_average(z, n):
    """Causal moving average y_k = mean(z_{k-n+1..k}), over the k+1 samples available when
    k < n - 1. On a ramp it lags by (n - 1) / 2 samples once the window is full.
    """
    n = int(n)
    if n < 1:
        raise ValueError("n must be >= 1")
    z = np.ascontiguousarray(z, dtype=float)
    return _moving_average_core(z, n) if z.size else z.copy()


def lowpass_alpha_for_lag(lag_samples):
    """alpha of :func:`first_order_lowpass` whose ramp lag (1 - alpha)/alpha is ``lag_samples``:
    alpha = 1 / (1 + lag)."""
    if lag_samples < 0:
        raise ValueError("lag must be >= 0")
    return 1.0 / (1.0 + float(lag_samples))


def moving_average_for_lag(lag_samples):
    """Window n of :func:`moving_average` whose ramp lag (n - 1)/2 is nearest ``lag_samples``:
    n = round(2 lag + 1) (halves rounded up), at least 1."""
    if lag_samples < 0:
        raise ValueError("lag must be >= 0")
    return max(1, int(np.floor(2.0 * float(lag_samples) + 1.5)))


# --------------------------------------------------------------------------------------
# f) Maximum likelihood of the noise parameters
# --------------------------------------------------------------------------------------

def kf_loglik(z, coeffs, q, r, p0=None, burn_in=0):
    """Gaussian log-likelihood of the innovations (prediction-error decomposition)::

        log L = sum_{k >= burn_in} -1/2 (log(2 pi S_k) + e_k^2 / S_k)
        e_k = z_k - H X-_k,  S_k = H P-_k H^T + R_k

    with the filter of the module docstring; ``r`` scalar or one per sample. ``p0=None``
    uses P_{-1} = mean(r) I (the repo's P0 = R convention). The first ``burn_in`` terms,
    dominated by the arbitrary initial condition, are left out.
    """
    z, coeffs, _, _ = _prepare(z, coeffs, 1.0)
    r_arr = _r_array(r, z.size)
    x0, P0 = kalman.initial_state(z[0], coeffs.size, float(np.mean(r_arr)) if p0 is None else p0)
    return float(_loglik_core(z, coeffs, float(q), r_arr, x0, P0, int(burn_in)))


def kf_loglik_reference(z, coeffs, q, r, p0, burn_in=0):
    """Plain generic-matrix form of :func:`kf_loglik` (explicit ``p0``)."""
    z = np.asarray(z, dtype=float)
    phi, H, Q = _model_matrices(coeffs, q)
    r_arr = np.broadcast_to(np.asarray(r, dtype=float), z.shape)
    x, P = kalman.initial_state(z[0], phi.shape[0], p0)
    ll = 0.0
    for k in range(z.size):
        xm, Pm = phi @ x, phi @ P @ phi.T + Q
        S = (H @ Pm @ H.T)[0, 0] + r_arr[k]
        e = z[k] - (H @ xm)[0]
        if k >= burn_in:
            ll += -0.5 * (np.log(2 * np.pi * S) + e**2 / S)
        x, P = _ref_update(xm, Pm, H, z[k], r_arr[k])
    return ll


def hessian(f, x, step=1e-3):
    """Central-difference Hessian of a scalar f at x, step h_i = step max(1, |x_i|)::

        H_ii = (f(x + h_i) - 2 f(x) + f(x - h_i)) / h_i^2
        H_ij = (f(x+h_i+h_j) - f(x+h_i-h_j) - f(x-h_i+h_j) + f(x-h_i-h_j)) / (4 h_i h_j)
    """
    x = np.asarray(x, dtype=float)
    n = x.size
    h = step * np.maximum(1.0, np.abs(x))
    E = np.diag(h)
    f0 = f(x)
    out = np.empty((n, n))
    for i in range(n):
        out[i, i] = (f(x + E[i]) - 2.0 * f0 + f(x - E[i])) / h[i] ** 2
        for j in range(i):
            v = (f(x + E[i] + E[j]) - f(x + E[i] - E[j]) - f(x - E[i] + E[j])
                 + f(x - E[i] - E[j])) / (4.0 * h[i] * h[j])
            out[i, j] = out[j, i] = v
    return out


def _residual_variance(z, coeffs):
    """Variance of the one-step AR residual of z itself: about q + R (1 + sum Phi_i^2)."""
    m = coeffs.size
    if z.size <= m + 1:
        return float(np.var(z)) or 1.0
    return float(np.var(ts.residuals(z, coeffs)))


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
    :func:`hessian` of the total negative log-likelihood in theta, mapped by the delta method
    (q_se = q se(log q); cov(c) = J cov(log v) J^T, J = A^{-1} diag(v)).

    Returns a dict: q, q_se, coef_rps, coef_se, loglik, nobs, converged (optimiser success
    and a positive-definite Hessian), message, plus anchor_rate_dps, anchor_r_dps2, cov_theta.
    """
    zs = [np.ascontiguousarray(z, dtype=float) for z in z_list]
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
    Hm = hessian(nll, theta)
    eig = np.linalg.eigvalsh(0.5 * (Hm + Hm.T))
    pd = bool(eig.min() > 0)
    cov = np.linalg.inv(Hm) if pd else np.full_like(Hm, np.nan)
    q = float(np.exp(theta[0]))
    v = np.exp(theta[1:])
    Ainv = np.linalg.inv(A)
    coef = Ainv @ v
    J = Ainv * v[None, :]
    coef_cov = J @ cov[1:, 1:] @ J.T
    return {"q": q, "q_se": float(q * np.sqrt(cov[0, 0])), "coef_rps": coef,
            "coef_se": np.sqrt(np.diag(coef_cov)), "loglik": float(loglik(theta)), "nobs": nobs,
            "converged": bool(res.success) and pd, "message": str(res.message),
            "anchor_rate_dps": anchors / RPS_PER_DPS, "anchor_r_dps2": v, "cov_theta": cov}
