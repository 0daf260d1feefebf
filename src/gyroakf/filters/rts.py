"""Rauch-Tung-Striebel fixed-interval smoother: the offline (non-causal) bound.

State model and forward filter: :mod:`gyroakf.filters.kalman`. The smoothed estimates are computed
in the modified Bryson-Frazier form (Bierman 1977), which gives the RTS smoother's mean and
covariance without inverting P-_{k+1}; with H = e_1 and a companion Phi every step is
O(m) for the mean and O(m^2) for the variance, and only X-_k[0], the first row of P-_k, the
innovation and its variance S_k are stored. Compiled per state size (``numba.njit(cache=True, nogil=True)``);
tests compare with the textbook RTS recursion (tests/reference.py). Units: rates deg/s,
variances (deg/s)^2.
"""

from __future__ import annotations

import functools

import numpy as np

from gyroakf.common.jit import numba

from .steps import predict_step, prepare, r_array, update_step


@functools.cache
def rts_core(m: int):
    """The compiled smoother for state dimension ``m`` (a compile-time constant, so the
    loops unroll, as :func:`gyroakf.filters.kalman.kf_core`).

    ``core(z, coeffs, q, r, x0, P0, want_var) -> (estimate, P^s_k[0, 0] or empty)``.
    """

    def core(z, coeffs, q, r, x0, P0, want_var):
        n = z.size
        x, P = x0.copy(), P0.copy()
        Pn, u = np.empty_like(P), np.empty(m)
        xp0, row, e, s = np.empty(n), np.empty((n, m)), np.empty(n), np.empty(n)
        per_sample = r.size == n
        for k in range(n):  # forward: the filter, keeping X-_k[0], P-_k[0, :], e_k, S_k
            rk = r[k] if per_sample else r[0]
            xp, p00 = predict_step(coeffs, q, x, P, u, m)
            xp0[k], e[k], s[k] = xp, z[k] - xp, p00 + rk
            row[k, 0] = p00  # P-[0, j] = u_{j-1} (j >= 1): see predict_step
            for j in range(1, m):
                row[k, j] = u[j - 1]
            update_step(x, P, Pn, u, xp, p00, z[k], rk, m)
            P, Pn = Pn, P
        est, var = np.empty(n), np.empty(n if want_var else 0)
        lam, Lam, W, v = np.zeros(m), np.zeros((m, m)), np.empty((m, m)), np.empty(m)
        for k in range(n - 1, -1, -1):  # backward
            p, sk = row[k], s[k]
            c = 0.0  # K_k^T lam^_k, K_k = P-_k[:, 0] / S_k
            for j in range(m):
                c += p[j] * lam[j]
            lam[0] -= (c + e[k]) / sk  # lam~_k
            acc = 0.0
            for j in range(m):
                acc += p[j] * lam[j]
            est[k] = xp0[k] - acc  # X^s_k[0] = X-_k[0] - (P-_k lam~_k)[0]
            if want_var:
                sK = 0.0  # v = Lam^ K, sK = K^T Lam^ K
                for i in range(m):
                    t = 0.0
                    for j in range(m):
                        t += Lam[i, j] * p[j]
                    v[i] = t / sk
                    sK += v[i] * p[i] / sk
                Lam[0, 0] += sK - 2.0 * v[0] + 1.0 / sk  # Lam~_k
                for i in range(1, m):
                    Lam[i, 0] -= v[i]
                    Lam[0, i] -= v[i]
                quad = 0.0
                for i in range(m):
                    for j in range(m):
                        quad += p[i] * Lam[i, j] * p[j]
                var[k] = p[0] - quad  # P^s_k[0, 0]
                for i in range(m):  # Lam^_{k-1} = Phi^T Lam~_k Phi
                    for b in range(m):
                        W[i, b] = coeffs[i] * Lam[0, b] + (Lam[i + 1, b] if i + 1 < m else 0.0)
                for i in range(m):
                    for j in range(m):
                        Lam[i, j] = coeffs[j] * W[i, 0] + (W[i, j + 1] if j + 1 < m else 0.0)
            l0 = lam[0]  # lam^_{k-1} = Phi^T lam~_k
            for j in range(m - 1):
                lam[j] = coeffs[j] * l0 + lam[j + 1]
            lam[m - 1] = coeffs[m - 1] * l0
        return est, var

    core.__qualname__ = core.__name__ = f"rts_core_m{m}"
    return numba.njit(cache=True, nogil=True)(core)


def rts_smoother(z, coeffs, q, r, p0, return_var=False):
    """Rauch-Tung-Striebel fixed-interval smoother: the offline (non-causal) bound.

    Forward: the Kalman filter of :mod:`gyroakf.filters.kalman` with R_k = ``r`` (scalar or one per
    sample). The RTS recursion, from X^s_{n-1} = X_{n-1}, P^s_{n-1} = P_{n-1}::

        C_k = P_k Phi^T (P-_{k+1})^{-1}
        X^s_k = X_k + C_k (X^s_{k+1} - X-_{k+1})
        P^s_k = P_k + C_k (P^s_{k+1} - P-_{k+1}) C_k^T

    is computed in its equivalent modified Bryson-Frazier form, from lam^_{n-1} = 0,
    Lam^_{n-1} = 0, with e_k, S_k, K_k the filter's innovation, its variance and gain::

        lam~_k = -H^T e_k / S_k + (I - K_k H)^T lam^_k,   lam^_{k-1} = Phi^T lam~_k
        Lam~_k = H^T H / S_k + (I - K_k H)^T Lam^_k (I - K_k H),   Lam^_{k-1} = Phi^T Lam~_k Phi
        X^s_k = X-_k - P-_k lam~_k,   P^s_k = P-_k - P-_k Lam~_k P-_k

    Returns the smoothed state 0 (deg/s), and with ``return_var`` also P^s_k[0, 0] ((deg/s)^2).
    """
    z, coeffs, x0, P0 = prepare(z, coeffs, p0)
    est, var = rts_core(coeffs.size)(z, coeffs, float(q), r_array(r, z.size), x0, P0,
                                     bool(return_var))
    return (est, var) if return_var else est
