"""The GMWM's search, compiled: the processes' Haar WV and its Jacobian in the transformed
parameters (:mod:`gyroakf.noise.gmwm`) in one pass, and a bounded Levenberg-Marquardt
minimisation of the weighted distance to the empirical WV::

    min_x 0.5 |L' (nu_hat - nu(x))|^2,  lo <= x <= hi,   step (J'J + lam diag(J'J)) d = -J'r

The search evaluates the model some 10^5 times per record: in Python (and in scipy's
``least_squares``) the overhead per evaluation and per step was most of a fit's time.
"""

from __future__ import annotations

import math

import numpy as np

from gyroakf.common.jit import numba

from . import wavelet


def kinds_of(model) -> np.ndarray:
    """The processes of a model as the kernels number them (:data:`wavelet.KINDS`)."""
    return np.array([wavelet.KINDS.index(p) for p in model], dtype=np.int64)


@numba.njit(cache=True, nogil=True)
def wv_and_jacobian(kinds, x, tau, step):
    """(comps, A): each process' Haar WV at transformed parameters ``x`` (rows; each held
    within +-200) and A = d nu / d x (columns), in one compiled pass. Each log-variance's
    column is its process' WV (nu is linear in the variance); a GM's logit phi column is by
    central differences of ``step`` of that process alone."""
    comps = np.empty((kinds.size, tau.size))
    jac = np.empty((tau.size, x.size))
    i = 0
    for k in range(kinds.size):
        v = min(max(x[i], -200.0), 200.0)  # e^200 = 7e86: a search's wild step stays finite
        if kinds[k] == 2:
            z = min(max(x[i + 1], -200.0), 200.0)
            var = math.exp(v)
            comps[k] = var * wavelet.unit_wv(2, _softplus(-z), tau)
            jac[:, i] = comps[k]
            jac[:, i + 1] = var * (wavelet.unit_wv(2, _softplus(-z - step), tau)
                                   - wavelet.unit_wv(2, _softplus(-z + step), tau)) / (2.0 * step)
            i += 2
        else:
            comps[k] = math.exp(v) * wavelet.unit_wv(kinds[k], 0.0, tau)
            jac[:, i] = comps[k]
            i += 1
    return comps, jac


@numba.njit(cache=True, nogil=True)
def _softplus(z):
    # log(1 + e^z) = np.logaddexp(0, z), without overflow
    return max(z, 0.0) + math.log1p(math.exp(-abs(z)))


@numba.njit(cache=True, nogil=True)
def _cost(kinds, x, tau, nu, white):
    comps, a = wv_and_jacobian(kinds, x, tau, 1e-6)
    r = white @ (nu - comps.sum(axis=0))
    return r, -(white @ a), 0.5 * (r @ r)


@numba.njit(cache=True, nogil=True)
def _solve_spd(h, g):
    # h d = g for a small symmetric positive definite h (Cholesky): no LAPACK call per step
    p = g.size
    low = np.zeros((p, p))
    for i in range(p):
        for j in range(i + 1):
            s = h[i, j]
            for k in range(j):
                s -= low[i, k] * low[j, k]
            low[i, j] = math.sqrt(max(s, 1e-300)) if i == j else s / low[j, j]
    d = np.empty(p)
    for i in range(p):  # L z = g
        s = g[i]
        for k in range(i):
            s -= low[i, k] * d[k]
        d[i] = s / low[i, i]
    for i in range(p - 1, -1, -1):  # L' d = z
        s = d[i]
        for k in range(i + 1, p):
            s -= low[k, i] * d[k]
        d[i] = s / low[i, i]
    return d


@numba.njit(cache=True, nogil=True)
def levenberg_marquardt(kinds, x0, lo, hi, tau, nu, white, ftol, max_nfev):
    """(x, cost): ``min 0.5 |white (nu - nu(x))|^2`` over lo <= x <= hi from x0, by
    Levenberg-Marquardt steps (J'J + lam diag(J'J)) d = -J'r projected on the box, the
    coordinates held at a bound that the gradient pushes outwards left out of the step (a
    collapsing process stops at its bound while the others move). Stops when an accepted step
    lowers the cost by less than ``ftol`` of it, when no damping lowers it, or after
    ``max_nfev`` evaluations."""
    x = np.minimum(np.maximum(x0, lo), hi)
    r, jac, cost = _cost(kinds, x, tau, nu, white)
    lam, nfev = 1e-3, 1
    while nfev < max_nfev:
        g = jac.T @ r
        free = np.ones(x.size, dtype=np.bool_)
        for i in range(x.size):
            if (x[i] <= lo[i] and g[i] > 0.0) or (x[i] >= hi[i] and g[i] < 0.0):
                free[i] = False
        idx = np.nonzero(free)[0]
        if idx.size == 0:
            break
        jf = jac[:, idx]
        h = jf.T @ jf
        diag = np.empty(idx.size)
        top = 0.0
        for i in range(idx.size):
            top = max(top, h[i, i])
        for i in range(idx.size):
            diag[i] = max(h[i, i], 1e-12 * top, 1e-300)
        rhs = np.empty(idx.size)
        for k in range(idx.size):
            rhs[k] = -g[idx[k]]
        accepted, drop = False, 0.0
        while nfev < max_nfev:
            hd = h.copy()
            for i in range(idx.size):
                hd[i, i] += lam * diag[i]
            d = _solve_spd(hd, rhs)
            xn = x.copy()
            for k in range(idx.size):
                xn[idx[k]] = min(max(x[idx[k]] + d[k], lo[idx[k]]), hi[idx[k]])
            rn, jn, cn = _cost(kinds, xn, tau, nu, white)
            nfev += 1
            if cn < cost:
                drop = cost - cn
                x, r, jac, cost = xn, rn, jn, cn
                lam = max(lam / 3.0, 1e-12)
                accepted = True
                break
            lam *= 4.0
            if lam > 1e16:
                break
        if not accepted or drop <= ftol * cost:
            break
    return x, cost
