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

The recursion again on tuples (:func:`packed_index` to :func:`store_packed`), for the
small state sizes of :func:`gyroakf.filters.kalman.kf_core`: numba keeps a tuple of a fixed
size in registers once LLVM has unrolled the loops over it, where an array is memory, loaded
and stored again every step because any store might alias it. Those are inlined by numba
(``inline='always'``): a tuple passed to a function LLVM does not inline (:func:`lagged_step`
is over its size limit) goes through memory: a loop of :func:`lagged_step` alone ran at
51-55 M samples/s instead of 84-86 M (m = 4, CPU time, one run on the 2-core machine).
"""

from __future__ import annotations

import numpy as np
from numba.cpython.unsafe.tuple import tuple_setitem

from gyroakf.common.jit import numba, read_only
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


# The recursion on tuples (module docstring): X, Phi_1, u and P's upper triangle packed by
# rows. tuple_setitem returns the tuple with one element replaced.

@numba.njit(nogil=True)
def packed_index(i, j, m):
    """Where P[i, j] (either triangle) is in the upper triangle of an m x m P packed by rows."""
    a, b = min(i, j), max(i, j)
    return a * m - a * (a - 1) // 2 + b - a


@numba.njit(nogil=True, inline='always')
def gain_terms(coeffs, q, x, P):
    """H X- = Phi_1 X, u = P Phi_1^T (u_j = sum_i Phi_i P_ij, P symmetric) and
    p = Phi_1 u + q = P-_00 of X and a packed P: what :func:`lagged_step` carries from one
    step to the next."""
    m = len(coeffs)
    xp = 0.0
    for i in range(m):
        xp += coeffs[i] * x[i]
    u = coeffs
    for j in range(m):
        s = 0.0
        for i in range(m):
            s += coeffs[i] * P[packed_index(i, j, m)]
        u = tuple_setitem(u, j, s)
    p00 = q
    for j in range(m):
        p00 += u[j] * coeffs[j]
    return xp, u, p00


@numba.njit(nogil=True, inline='always')
def shifted_state(x, u, xp, p00, g):
    """X_k = [H X- + p00 g, X_{k-1,0..m-2} + u g] with g = innovation / S, as a new tuple."""
    for i in range(len(x) - 1, 0, -1):
        x = tuple_setitem(x, i, x[i - 1] + u[i - 1] * g)
    return tuple_setitem(x, 0, xp + p00 * g)


@numba.njit(nogil=True, inline='always')
def next_prediction(coeffs, x, xp, h, g):
    """H X-_{k+1} = Phi_1 X_k from X_{k-1} (``x``), H X-_k (``xp``), h = Phi_0 p + sum_{i>=1}
    Phi_i u_{i-1} and g (:func:`shifted_state`)::

        Phi_1 X_k = Phi_0 H X-_k + sum_{i>=1} Phi_i X_{k-1,i-1} + g h

    exactly (substitute X_k), so that only a multiply-add follows g."""
    a = coeffs[0] * xp
    for i in range(1, len(x)):
        a += coeffs[i] * x[i - 1]
    return a + g * h


@numba.njit(nogil=True, inline='always')
def lagged_step(coeffs, q, x, P, u, p00, xp, zk, rk):
    """One predict and update from X_{k-1}, packed P_{k-1} and their H X-, u, p
    (:func:`gain_terms`): returns X_k, packed P_k (as :func:`update_step`) and the H X-, u, p
    of X_k, P_k for the next step.

    The next u, p follow from P_k's formula without forming P_k first, so that the only
    work after the division by S is a multiply-add (the loop's chain of dependent
    operations is the division and two operations, not two dot products more); the next
    H X- likewise (:func:`next_prediction`). With s = 1/S, w = sum_{i>=1} Phi_i u_{i-1},
    h = Phi_0 p + w, d = Phi_0 R_k - w and A_j = sum_{i>=1} Phi_i P_{k-1}[i-1, j-1]::

        u'_0 = R_k s h,   u'_j = A_j + s d u_{j-1}   (j >= 1)
        p'   = q + sum_{j>=1} Phi_j A_j + s (Phi_0 R_k h + d w)

    which is P_k Phi_1^T and Phi_1 P_k Phi_1^T + q exactly (substitute P_k), whatever u, p:
    the rounding of one step does not carry into the next's u, p."""
    m = len(x)
    w = 0.0
    for i in range(1, m):
        w += coeffs[i] * u[i - 1]
    h = coeffs[0] * p00 + w
    d = coeffs[0] * rk - w
    a, alpha = u, q
    for j in range(1, m):
        s = 0.0
        for i in range(1, m):
            s += coeffs[i] * P[packed_index(i - 1, j - 1, m)]
        a = tuple_setitem(a, j, s)
        alpha += coeffs[j] * s
    s_inv = 1.0 / (p00 + rk)
    g = (zk - xp) * s_inv
    xp_next = next_prediction(coeffs, x, xp, h, g)
    x = shifted_state(x, u, xp, p00, g)
    f = rk * s_inv
    Pn = tuple_setitem(P, 0, p00 * f)
    for j in range(1, m):
        Pn = tuple_setitem(Pn, j, u[j - 1] * f)
    for i in range(1, m):
        ci = u[i - 1] * s_inv
        for j in range(i, m):
            Pn = tuple_setitem(Pn, packed_index(i, j, m), P[packed_index(i - 1, j - 1, m)] - ci * u[j - 1])
    ds = d * s_inv
    un = tuple_setitem(a, 0, f * h)
    for j in range(1, m):
        un = tuple_setitem(un, j, a[j] + u[j - 1] * ds)
    return x, Pn, un, alpha + s_inv * (coeffs[0] * rk * h + d * w), xp_next


@numba.njit(nogil=True, inline='always')
def packed_at_steady_state(P, Pn, m):
    """:func:`at_steady_state` of packed P_{k-1} (``P``) and P_k (``Pn``), m x m."""
    if abs(Pn[0] - P[0]) > STEADY_RTOL * Pn[0]:
        return False
    scale, diff = 0.0, 0.0
    for i in range(m):
        for j in range(i, m):
            v = Pn[packed_index(i, j, m)]
            scale = max(scale, abs(v))
            diff = max(diff, abs(v - P[packed_index(i, j, m)]))
    return diff <= STEADY_RTOL * scale


@numba.njit(nogil=True, inline='always')
def held_step(coeffs, x, u, p00, xp, s_inv, zk):
    """:func:`steady_step` on tuples: X_k at the held gain and the next H X-
    (:func:`next_prediction`)."""
    w = 0.0
    for i in range(1, len(x)):
        w += coeffs[i] * u[i - 1]
    g = (zk - xp) * s_inv
    return shifted_state(x, u, xp, p00, g), next_prediction(coeffs, x, xp, coeffs[0] * p00 + w, g)


@numba.njit(nogil=True, inline='always')
def store_packed(out, k, P, m):
    """out[k] = the m x m matrix of packed P (``m`` the caller's constant, so that the
    indices into the tuple are constants)."""
    for i in range(m):
        for j in range(m):
            out[k, i, j] = P[packed_index(i, j, m)]


def initial_state(z0: float, m: int, p0: float) -> tuple[np.ndarray, np.ndarray]:
    """X_{-1} = z_0 [1..1], P_{-1} = p0 I (documented in the module docstring)."""
    return np.full(m, float(z0)), np.eye(m) * float(p0)


def prepare(z, coeffs, p0):
    """z as the kernels take it (:func:`gyroakf.common.jit.read_only`; non-empty, 1-d), contiguous
    float coeffs, and X_{-1}, P_{-1} = p0 I."""
    z = read_only(z)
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
