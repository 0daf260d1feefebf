"""The per-sample steps that every compiled filter of the package calls, and the arrays
they start from: the predict and update of the companion-form state (the recursion of
:mod:`gyroakf.filters.kalman`), the step at a held gain once P is at its steady state, and
R_k (fixed, per sample, or V(w) at the previous estimate, floored).

They are plain ``numba.njit`` functions, which a process compiles once for every filter
that calls them, and which LLVM inlines into each caller's loop (with the caller's constant
state size m, so the loops unroll). numba's own inlining (``inline='always'``) copied them
into each filter before typing: the six filters of the trade-off then took 8.3 s of CPU to
compile against 4.9 s, and the KF core ran at 18 M samples/s against 32 M (the R_k of
:func:`r_at` was no longer hoisted out of the loop), measured on the 2-core machine.
"""

from __future__ import annotations

import numpy as np

from gyroakf.common.jit import numba
from gyroakf.common.units import RPS_PER_DPS


@numba.njit(nogil=True)
def predict_step(coeffs, q, x, P, u, m):
    """Return (H X-, H P- H^T) from X_{k-1}, P_{k-1} and fill u = P_{k-1} Phi_1^T: the rest of
    X-, P- is a shift of X_{k-1}, P_{k-1}, so nothing else is formed. ``m`` is the state
    size, passed in so that a caller compiled for a fixed m unrolls the loops."""
    xp = 0.0
    for i in range(m):
        xp += coeffs[i] * x[i]
    for j in range(m):
        u[j] = 0.0
    for i in range(m):  # by rows of P (symmetric): the inner loop vectorises
        c = coeffs[i]
        for j in range(m):
            u[j] += c * P[i, j]
    p00 = q
    for j in range(m):
        p00 += u[j] * coeffs[j]
    return xp, p00


@numba.njit(nogil=True)
def state_update(x, u, xp, p00, g, m):
    """X_k = [H X- + p00 g, X_{k-1,0..m-2} + u g] with g = innovation / S: overwrites x."""
    for i in range(m - 1, 0, -1):  # downwards: x[i-1] is still X_{k-1} when x[i] is written
        x[i] = x[i - 1] + u[i - 1] * g
    x[0] = xp + p00 * g


@numba.njit(nogil=True)
def update_step(x, P, Pn, u, xp, p00, zk, rk, m):
    """Posterior for R = rk: X_k overwrites x, P_k is written to Pn (P is only read), its
    upper triangle computed and mirrored, so that P_k is exactly symmetric."""
    s_inv = 1.0 / (p00 + rk)
    state_update(x, u, xp, p00, (zk - xp) * s_inv, m)
    f = rk * s_inv
    Pn[0, 0] = p00 * f
    for j in range(1, m):
        v = u[j - 1] * f
        Pn[0, j] = v
        Pn[j, 0] = v
    for i in range(1, m):
        ci = u[i - 1] * s_inv
        for j in range(i, m):
            v = P[i - 1, j - 1] - ci * u[j - 1]
            Pn[i, j] = v
            Pn[j, i] = v


STEADY_RTOL = 1e-14


@numba.njit(nogil=True)
def at_steady_state(P, Pn):
    """True when P_k (``Pn``) differs from P_{k-1} (``P``) by at most STEADY_RTOL max|P_k|
    in every element, and P_00 by at most STEADY_RTOL P_00 (checked first: a filter far
    from its steady state pays O(1) per step for this test)."""
    if abs(Pn[0, 0] - P[0, 0]) > STEADY_RTOL * Pn[0, 0]:
        return False
    scale, diff = 0.0, 0.0
    n = P.shape[0]  # not the compile-time m: rarely run, not worth unrolling
    for i in range(n):
        for j in range(n):
            scale = max(scale, abs(Pn[i, j]))
            diff = max(diff, abs(Pn[i, j] - P[i, j]))
    return diff <= STEADY_RTOL * scale


@numba.njit(nogil=True)
def steady_step(coeffs, x, u, p00, s_inv, zk, m):
    """One step at the held gain (u, p00 and 1/S of the converged P): X_k overwrites x.
    Returns the innovation z_k - H X-."""
    xp = 0.0
    for i in range(m):
        xp += coeffs[i] * x[i]
    e = zk - xp
    state_update(x, u, xp, p00, e * s_inv, m)
    return e


@numba.njit(nogil=True)
def r_at(k, estimate, r, poly_rps, floor_dps2):
    """R_k: max(floor, R(w)) at w = the estimate of step k-1 (the A-KF, causal) when the
    ascending coefficients ``poly_rps`` (w in rad/s) are given, else the given R_k (``r``:
    one per sample, or one for all)."""
    npoly = poly_rps.size
    if npoly > 0:
        w = estimate * RPS_PER_DPS
        rk = poly_rps[npoly - 1]
        for i in range(npoly - 2, -1, -1):
            rk = rk * w + poly_rps[i]
        return max(rk, floor_dps2)
    return r[k] if r.size > 1 else r[0]


@numba.njit(nogil=True)
def loop_state(x0, P0, n):
    """Working X, P, spare P, u of a filter loop over n samples, and its outputs (estimate, R_k)."""
    return x0.copy(), P0.copy(), np.empty_like(P0), np.empty(x0.size), np.empty(n), np.empty(n)


@numba.njit(nogil=True)
def store_matrix(out, k, M):
    """out[k] = M, element by element: numpy's broadcasting assignment carries error-message
    code whose compilation costs every compiling process about 3.5 s."""
    for i in range(M.shape[0]):
        for j in range(M.shape[1]):
            out[k, i, j] = M[i, j]


@numba.njit(nogil=True)
def update_and_record(k, x, P, Pn, u, xp, p00, zk, rk, m, est, r_out, p_out):
    """:func:`update_step` with R = rk, then record X_k[0] and R_k, and P_k when ``p_out`` has a
    row per sample. Returns (P_k, spare matrix) for the next step."""
    update_step(x, P, Pn, u, xp, p00, zk, rk, m)
    est[k], r_out[k] = x[0], rk
    if p_out.shape[0] == est.size:
        store_matrix(p_out, k, Pn)
    return Pn, P


def initial_state(z0: float, m: int, p0: float) -> tuple[np.ndarray, np.ndarray]:
    """X_{-1} = z_0 [1..1], P_{-1} = p0 I (documented in the module docstring)."""
    return np.full(m, float(z0)), np.eye(m) * float(p0)


def prepare(z, coeffs, p0):
    """Contiguous float z (non-empty, 1-d) and coeffs, and X_{-1}, P_{-1} = p0 I."""
    z = np.ascontiguousarray(z, dtype=float)
    if z.ndim != 1 or z.size == 0:
        raise ValueError("z must be a non-empty 1-d array")
    coeffs = np.ascontiguousarray(coeffs, dtype=float)
    x0, P0 = initial_state(z[0], coeffs.size, p0)
    return z, coeffs, x0, P0


def r_array(r, n):
    """R_k as a contiguous array: one value for all samples, or one per sample."""
    r_arr = np.ascontiguousarray(np.atleast_1d(r), dtype=float)
    if r_arr.ndim != 1 or r_arr.size not in (1, n):
        raise ValueError(f"r has {r_arr.size} values for {n} samples")
    return r_arr


def p_history(n, m, store_cov):
    """Where a compiled core stores P_k: (n, m, m), or (0, m, m) to skip storing."""
    return np.empty((n if store_cov else 0, m, m))
