"""Rauch-Tung-Striebel fixed-interval smoother: the offline (non-causal) bound.

State model and forward filter: :mod:`gyroakf.kalman`. Both passes are compiled
(``numba.njit(cache=True, nogil=True)``); tests compare with a plain generic-matrix
reference (tests/reference.py). Units: rates deg/s, variances (deg/s)^2.
"""

from __future__ import annotations

import numba
import numpy as np

from . import kalman
from .kalman import predict_step, update_step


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
    z, coeffs, x0, P0 = kalman.prepare(z, coeffs, p0)
    est, var = _rts_core(z, coeffs, float(q), kalman.r_array(r, z.size), x0, P0)
    return (est, var) if return_var else est
