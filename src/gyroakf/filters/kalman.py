"""Kalman filter with the ARIMA state model: the paper's KF and A-KF (Eq. 5-8).

State and measurement (Eq. 5, with the measurement read at time k, not k-1)::

    X_k = Phi X_{k-1} + G w_k,     X_k = [x_k, x_{k-1}, ..., x_{k-m+1}]^T,  m = n + d
    z_k = H X_k + v_k,             H = [1, 0, ..., 0]

    Phi = [[Phi_1 Phi_2 ... Phi_m],       (companion form of the expanded ARIMA, Eq. 10)
           [  1     0   ...   0  ],
           [        ...          ],
           [  0    ...    1   0  ]]

    Q = G q G^T = q e_1 e_1^T,  E[v_k v_j] = R_k delta_kj                   (Eq. 6)

Each step predicts and updates::

    X-  = Phi X_{k-1}                 P- = Phi P_{k-1} Phi^T + Q
    S   = H P- H^T + R_k              K  = P- H^T / S
    X_k = X- + K (z_k - H X-)         P_k = P- - K H P-

KF: R_k = R fixed (the static variance). A-KF: R_k = V(w_k), the dynamic variance model
(Eq. 7-8), floored, with w_k from the previous estimate H X_{k-1} (causal), the raw z_k,
or a reference rate.

Initial condition (same for KF and A-KF): X_{-1} = z_0 [1, ..., 1]^T, P_{-1} = P0 I.

Steady state: with R fixed (the KF, and the likelihood of :mod:`gyroakf.filters.mle`) P_k converges
to the fixed point of the Riccati recursion, for the default dataset within 200 samples
(slowly or never when q is near 0, where the full recursion simply goes on). Once one step
changes no element of P by more than :data:`~gyroakf.filters.steps.STEADY_RTOL` of max|P_k|,
the gain is held, which is the same filter to that tolerance at O(m) per step instead of
O(m^2)::

    X_k = [Phi_1 X_{k-1} + p g,  X_{k-1,0..m-2} + u g],  g = (z_k - Phi_1 X_{k-1}) / S

with u, p, S of the converged P (tests compare with the full recursion and with the
algebraic Riccati equation's solution).

:func:`kf_core` is the compiled loop that uses the structure (companion Phi, scalar
measurement of state 0), O(m^2) per step until the gain is held (below), with the state in
registers for m <= :data:`REGISTER_MAX_M`; tests compare it with the plain matrix form
(tests/reference.py). The adaptive-R filters
(:mod:`gyroakf.filters.sage_husa`, :mod:`gyroakf.filters.iae`, :mod:`gyroakf.filters.vb`),
the smoother (:mod:`gyroakf.filters.rts`) and the likelihood (:mod:`gyroakf.filters.mle`) are
the same loop with another choice of R_k, inlining the steps of :mod:`gyroakf.filters.steps`: the adaptive-R
filters as ordinary ``numba.njit(cache=True, nogil=True)`` functions over arrays of runtime
size m, the smoother and the likelihood compiled per state size as :func:`kf_core` is; each
is tested against a plain generic-matrix form.
"""

from __future__ import annotations

import functools

import numpy as np
from numba.np.unsafe.ndarray import to_fixed_tuple

from gyroakf.common.jit import numba, read_only

from .gmwm_kf import run_gmwm_filter, state_model
from .steps import (
    at_steady_state,
    gain_terms,
    held_step,
    initial_state,
    lagged_step,
    p_history,
    packed_at_steady_state,
    packed_index,
    predict_step,
    r_array,
    r_at,
    steady_step,
    store_matrix,
    store_packed,
    update_step,
)

REGISTER_MAX_M = 4  # the largest state size whose loops LLVM unrolls fully (measured: not at 5)


@functools.cache
def kf_core(m: int):
    """The compiled structured filter for state dimension ``m`` (a compile-time constant,
    so LLVM unrolls the O(m^2) loops).

    ``core(z, coeffs, q, r, x0, p0, poly_rps, floor_dps2, p_out, r_out) -> estimate``.
    ``r``: R_k per sample, or one value for all (used when ``poly_rps`` is empty). ``poly_rps``: ascending
    coefficients of V(w), w in rad/s, evaluated at the previous estimate when non-empty.
    ``p_out``: (n, m, m) array to store P_k in, or shape (0, m, m) to skip; ``r_out``: (n,)
    array to store R_k in, or empty (:func:`run_filter` gives one only for V(w)). With one R
    for all samples the gain is held once P has converged (module docstring), and the held
    P_k is what is stored.

    With u = P_{k-1} Phi_1^T (P symmetric, so u_j = sum_i Phi_i P_ij) and
    p = Phi_1 u + q = P-_00, the predict and update steps collapse to::

        S = p + R_k,  g = (z_k - Phi_1 X_{k-1}) / S
        X_k = [Phi_1 X_{k-1} + p g,  X_{k-1,0..m-2} + u_{0..m-2} g]
        P_k[0, 0] = p R_k / S,   P_k[0, j] = u_{j-1} R_k / S,
        P_k[i, j] = P_{k-1}[i-1, j-1] - u_{i-1} u_{j-1} / S      (i, j >= 1)

    For m <= :data:`REGISTER_MAX_M` the state (X, P's m (m + 1) / 2 distinct elements, u, p)
    is kept in tuples, that is in registers, and the next step's u, p are formed from
    P_{k-1} while the division by S runs (:func:`gyroakf.filters.steps.lagged_step`); larger
    m keep them in arrays (:func:`gyroakf.filters.steps.predict_step`,
    :func:`~gyroakf.filters.steps.update_step`). Both are the recursion above to rounding
    (tests compare them with each other and with the plain matrix form).
    """
    core = _register_core(m) if m <= REGISTER_MAX_M else _array_core(m)
    # One disk-cache entry per m: numba keys its cache by qualified name, not closure value.
    core.__qualname__ = core.__name__ = f"kf_core_m{m}"
    return numba.njit(cache=True, nogil=True)(core)


def _register_core(m: int):
    """:func:`kf_core`'s loop with the state in tuples (m <= :data:`REGISTER_MAX_M`)."""
    size = m * (m + 1) // 2

    def core(z, coeffs, q, r, x0, p0, poly_rps, floor_dps2, p_out, r_out):
        n = z.size
        flat = np.empty(size)
        for i in range(m):
            for j in range(i, m):
                flat[packed_index(i, j, m)] = p0[i, j]
        c, x, P = to_fixed_tuple(coeffs, m), to_fixed_tuple(x0, m), to_fixed_tuple(flat, size)
        xp, u, p00 = gain_terms(c, q, x, P)
        est = np.empty(n)
        store = p_out.shape[0] == n
        store_r = r_out.size == n
        fixed_r = poly_rps.size == 0 and r.size != n
        held, rk = n, 0.0  # held: the first sample at the held gain
        for k in range(n):
            rk = r_at(k, x[0], r, poly_rps, floor_dps2)
            x, Pn, u, p00, xp = lagged_step(c, q, x, P, u, p00, xp, z[k], rk)
            steady = fixed_r and packed_at_steady_state(P, Pn, m)
            P = Pn
            est[k] = x[0]
            if store_r:
                r_out[k] = rk
            if store:
                store_packed(p_out, k, P, m)
            if steady:
                held = k + 1
                break
        # The held gain (fixed R only), with the u, p of the converged P, in a loop of its own.
        s_inv = 1.0 / (p00 + rk)
        for j in range(held, n):
            x, xp = held_step(c, x, u, p00, xp, s_inv, z[j])
            est[j] = x[0]
            if store:
                store_packed(p_out, j, P, m)
        return est

    return core


def _array_core(m: int):
    """:func:`kf_core`'s loop with the state in arrays (m > :data:`REGISTER_MAX_M`)."""

    def core(z, coeffs, q, r, x0, p0, poly_rps, floor_dps2, p_out, r_out):
        n = z.size
        x = x0.copy()
        P = p0.copy()
        Pn = np.empty_like(P)
        u = np.empty(m)
        est = np.empty(n)
        npoly = poly_rps.size
        store = p_out.shape[0] == n
        store_r = r_out.size == n
        fixed_r = npoly == 0 and r.size != n
        held, rk, p00 = n, 0.0, 0.0  # held: the first sample at the held gain
        for k in range(n):
            rk = r_at(k, x[0], r, poly_rps, floor_dps2)
            xp, p00 = predict_step(coeffs, q, x, P, u, m)
            update_step(x, P, Pn, u, xp, p00, z[k], rk, m)
            steady = fixed_r and at_steady_state(P, Pn)
            P, Pn = Pn, P
            est[k] = x[0]
            if store_r:
                r_out[k] = rk
            if store:
                store_matrix(p_out, k, P)
            if steady:
                held = k + 1
                break
        # The held gain (fixed R only), in a loop of its own, which compiles to tighter code.
        s_inv = 1.0 / (p00 + rk)
        for j in range(held, n):
            steady_step(coeffs, x, u, p00, s_inv, z[j], m)
            est[j] = x[0]
            if store:
                store_matrix(p_out, j, P)
        return est

    return core


def run_filter(z, coeffs, q, p0, r=None, var_coef_rps=None, floor_dps2=0.0, store_cov=False,
               store_r=True):
    """Run the compiled core. Give ``r`` (scalar or per-sample array) for a KF or an A-KF
    with precomputed R_k, or ``var_coef_rps`` (V(w), ascending, w in rad/s) for the A-KF
    with R_k = V(previous estimate).

    Returns (estimate, R_k used or None if not ``store_r``), and the P history
    third with ``store_cov``.
    """
    z = read_only(z)
    coeffs = np.ascontiguousarray(coeffs, dtype=float)
    m = coeffs.size
    x0, P0 = initial_state(z[0], m, p0)
    if var_coef_rps is None:
        if r is None:
            raise ValueError("give r or var_coef_rps")
        r_arr = r_array(r, z.size)
        poly = np.empty(0)
    else:
        r_arr = np.empty(0)
        poly = np.ascontiguousarray(var_coef_rps, dtype=float)
    p_out = p_history(z.size, m, store_cov)
    # The loop records R_k only where it computes it (V(w)): a store per sample of a given R
    # cost a quarter of the loop's time (measured); the given R is copied after it instead.
    r_out = np.empty(z.size if store_r and poly.size else 0)
    est = kf_core(m)(z, coeffs, float(q), r_arr, x0, P0, poly, float(floor_dps2), p_out, r_out)
    r_used = None if not store_r else r_out if poly.size else np.broadcast_to(r_arr, z.shape).copy()
    return (est, r_used, p_out) if store_cov else (est, r_used)


def run_model(z, model: dict, r=None, var_coef_rps=None, floor_dps2=0.0, store_r=True):
    """Run the filter of a :func:`filter_model` dict on z: the ARIMA companion form
    (:func:`run_filter`) or a GMWM state model (:func:`gyroakf.filters.gmwm_kf.run_gmwm_filter`),
    with P0 = R_static. Give ``r`` (scalar or per sample) or ``var_coef_rps`` (R_k = max(floor,
    R(previous estimate))). Returns (estimate, R_k used or None if not ``store_r``)."""
    if model.get("kind") == "gmwm":
        return run_gmwm_filter(z, model, model["r_static"], r=r, var_coef_rps=var_coef_rps,
                               floor_dps2=floor_dps2, store_r=store_r)
    return run_filter(z, model["coeffs"], model["q"], model["r_static"], r=r, var_coef_rps=var_coef_rps,
                      floor_dps2=floor_dps2, store_r=store_r)


def kf_and_akf(z, model: dict, rate_source="estimate", ref_dps=None):
    """The paper's two filters on one log with one :func:`filter_model` dict, same initial
    state and P0 = R_static.

    KF: R_k = R_static. A-KF: R_k = max(floor, V(w_k)) with w_k the previous estimate
    (``rate_source='estimate'``), the raw z_k ('measurement') or ``ref_dps`` ('reference').
    Returns (kf estimate, A-KF estimate, R_k used by the A-KF).



    Examples
    --------
    Both filters with the paper's ARIMA(3,1,0), q and Eq. 1 on 60 s of white noise at
    40 deg/s and 100 Hz:

    >>> import numpy as np
    >>> from gyroakf.noise import timeseries
    >>> z = 40 + 0.16 * np.random.default_rng(0).standard_normal(6000)
    >>> model = filter_model({"paper": timeseries.paper_model()}, {"floor_dps2": 1e-4}, "paper")
    >>> kf, akf, r_k = kf_and_akf(z, model)
    >>> round(float(np.var(kf[100:]) / np.var(z)), 2), round(float(r_k[-1]), 4)
    (0.15, 0.0268)
    """
    poly, floor = model["var_coef_rps"], model["floor_dps2"]
    kf, _ = run_model(z, model, r=model["r_static"], store_r=False)
    if rate_source == "estimate":
        akf, r_akf = run_model(z, model, var_coef_rps=poly, floor_dps2=floor)
    else:
        w = z if rate_source == "measurement" else ref_dps
        if w is None:
            raise ValueError("rate_source 'reference' needs a reference rate")
        from gyroakf.noise.variance import evaluate

        akf, r_akf = run_model(z, model, r=evaluate(poly, w, floor))
    return kf, akf, r_akf


def scaled(model: dict, r_scale: float = 1.0, q_scale: float = 1.0) -> dict:
    """A :func:`filter_model` dict with R (R_static, V(w) and its floor) times ``r_scale``
    and the rate's process noise (q; for 'gmwm' the rate state's) times ``q_scale``."""
    out = model | {"r_static": model["r_static"] * r_scale, "var_coef_rps": model["var_coef_rps"] * r_scale,
                   "floor_dps2": model["floor_dps2"] * r_scale, "q": model["q"] * q_scale}
    if model.get("kind") == "gmwm":
        out["Q"] = model["Q"].copy()
        out["Q"][0, 0] *= q_scale
    return out


def state_sizes(arima: dict) -> list[int]:
    """The state size of each ARIMA model source in an ARIMA model file's contents (fitted,
    paper): what the compiled cores are compiled for (:func:`gyroakf.common.jit.ensure_compiled`)."""
    return [len(arima["arima"]), len(arima["paper"]["arima"])]


def companion_sizes(models) -> list[int]:
    """The state sizes of the ARIMA models among :func:`filter_model` dicts: what the
    compiled companion cores are compiled for (:func:`gyroakf.common.jit.ensure_compiled`)."""
    return [m["coeffs"].size for m in models if m.get("kind") != "gmwm"]


ARIMA_SOURCES = ("fitted", "paper")  # model sources with an ARIMA (companion) state model


def model_dict(coeffs, q, var_coef_rps, floor_dps2, r_static) -> dict:
    """An ARIMA model source's filter parameters, as :func:`filter_model` returns them."""
    return {"kind": "arima", "coeffs": np.asarray(coeffs, dtype=float), "q": float(q),
            "var_coef_rps": np.asarray(var_coef_rps, dtype=float), "floor_dps2": float(floor_dps2),
            "r_static": float(r_static)}


def filter_model(arima: dict, variance: dict, source: str, r_static="model_at_zero",
                 gmwm: dict | None = None) -> dict:
    """The filter parameters of one model source, from the model files' contents.

    'fitted': this dataset's ARIMA, q and V(w). 'paper': Eq. 10, q = 0.0019 and Eq. 1
    exactly as published. 'gmwm': :func:`gyroakf.filters.gmwm_kf.state_model` of ``gmwm`` ({terms,
    fs_hz, rate_q_dps2: a number or 'fitted_q', the fitted ARIMA's q; rate_dps: the rate of
    the log GMWM was fitted on}), R(w) = WN + V(w) - V(rate_dps) of the fitted variance
    model (the WN was measured at rate_dps), with ``r_floored`` true when the floor, not the
    fitted WN, sets R there. R_static (the KF's R) is R(0) of that source's variance model
    unless a number is given.
    """
    from gyroakf.common import paper
    from gyroakf.noise import variance as V

    floor = variance["floor_dps2"]
    if source == "gmwm":
        if gmwm is None:
            raise ValueError("model source 'gmwm' needs the GMWM terms")
        rate_q = arima["q"] if gmwm["rate_q_dps2"] == "fitted_q" else gmwm["rate_q_dps2"]
        sm = state_model(gmwm["terms"], gmwm["fs_hz"], float(rate_q))
        poly = np.array(variance["var_coef_rps"], dtype=float)
        poly[0] += sm["r_wn"] - float(V.evaluate(poly, gmwm["rate_dps"], -np.inf))
        r0 = float(V.evaluate(poly, 0.0, floor)) if r_static == "model_at_zero" else float(r_static)
        # R(rate_dps) is the fitted WN by construction.
        return sm | {"kind": "gmwm", "var_coef_rps": poly, "floor_dps2": float(floor), "r_static": r0,
                     "r_floored": bool(sm["r_wn"] < floor)}
    if source == "paper":
        p = arima["paper"]
        coeffs, q, poly = p["arima"], p["q"], paper.EQ1_RPS
    else:
        coeffs, q, poly = arima["arima"], arima["q"], variance["var_coef_rps"]
    poly = np.asarray(poly, dtype=float)
    r0 = float(V.evaluate(poly, 0.0, floor)) if r_static == "model_at_zero" else float(r_static)
    return model_dict(coeffs, q, poly, floor, r0)
