"""A Kalman filter whose state model is a fitted GMWM noise model (model source 'gmwm').

The paper's filters take their state model from an ARIMA fit to the gyro output. This one
takes it from the processes :mod:`gyroakf.noise.gmwm` fitted to the wavelet variance of a static
(or constant-rate) log, one state per process, plus the rate::

    z_k = s_k + sum_i g_ik + (e_k - e_{k-1}) + v_k,        v_k ~ N(0, R_k)

    s_k = s_{k-1} + d_{k-1} + w_k     rate, with the RW bias:  var w = q_rate + gamma2
    d_k = d_{k-1}                     DR: a slope per sample,  P0 = omega^2
    g_ik = phi_i g_i,k-1 + u_ik       GM i: phi_i = exp(-1 / (fs tau_i)),
                                      var u = sigma2_i (1 - phi_i^2), P0 = sigma2_i
    e_k ~ N(0, q2), e_{k-1} kept      QN: the differenced white noise of gyroakf.noise.wavelet

and R = the fitted WN's sigma2. A state enters only when the fitted model has its process.
The rate is a random walk of increment variance ``q_rate`` (deg/s)^2 per sample: a
static log says nothing of how fast the turntable may move, so this is the one setting
not fitted (``filter.gmwm_rate_q_dps2``; by default the fitted ARIMA model's q, the
process noise the paper's filters run with). A random-walk bias cannot be told from a
random-walk rate through one gyro's output, so it is part of s, as are the bias's mean
and the slope d. The estimate is s_k = X_k[0]: the rate with the bias the model cannot
separate from it, and without the GM biases, QN and WN, which it can.

With H the measurement row ([1, 0, 1, ..., 1, 1, -1] in the order above) each step is the
textbook filter::

    X- = Phi X_{k-1}               P- = Phi P_{k-1} Phi^T + Q
    S  = H P- H^T + R_k            K  = P- H^T / S
    X_k = X- + K (z_k - H X-)      P_k = P- - K S K^T

KF: R_k = R. A-KF: R_k = max(floor, R + V(w_k) - V(w_fit)), the WN plus what the dynamic
variance model adds at the rate w_k (the previous estimate, the raw sample or the
reference, as for the paper's A-KF) over the rate w_fit of the log GMWM was fitted on,
where the WN was measured: the increase of output variance with rate that V(w) was fitted
to is put on the white noise (:func:`gyroakf.filters.kalman.filter_model`). X_{-1} = [z_0, 0, ...,
0], P_{-1} = diag(P0 of each state, R_static for s). With R fixed the gain is held once P has converged, as
:func:`gyroakf.filters.kalman.kf_core` does (tests compare with the full recursion).
"""

from __future__ import annotations

import re

import numpy as np

from gyroakf.common.jit import numba, read_only
from gyroakf.noise.gmwm import PARAMETERS
from gyroakf.noise.wavelet import UNITS

from .steps import at_steady_state, r_array, r_at


def state_model(terms, fs_hz: float, rate_q_dps2: float) -> dict:
    """Phi, Q, H and the initial variances (``p0``, the rate's entry filled in by the run)
    of the state model above, from ``terms``: (process, parameter, value) rows as
    :func:`gyroakf.noise.gmwm.natural` gives them (GM1, GM2, ... named per GM). Also ``r_wn``
    (the WN's sigma2, 0 without WN), ``q`` (the rate state's process noise) and
    ``states`` (a name per state)."""
    if not rate_q_dps2 > 0:
        raise ValueError(f"the rate's process noise must be > 0, not {rate_q_dps2}")
    if fs_hz <= 0:
        raise ValueError(f"sample rate must be > 0, not {fs_hz}")
    vals: dict = {}
    for process, parameter, value in terms:
        kind = "GM" if re.fullmatch(r"GM[1-9][0-9]*", process) else process
        if parameter not in PARAMETERS.get(kind, ()):
            raise ValueError(f"{process} {parameter}: not a parameter of a GMWM process "
                             f"({', '.join(f'{p} {k}' for p, ks in PARAMETERS.items() for k in ks)})")
        if not np.isfinite(value) or value < 0:
            raise ValueError(f"{process} {parameter} = {value}: not a variance, time or slope")
        if parameter in vals.get(process, {}):
            raise ValueError(f"{process} {parameter} is given twice")
        vals.setdefault(process, {})[parameter] = float(value)
    for process, given in vals.items():
        missing = [k for k in PARAMETERS["GM" if process.startswith("GM") else process] if k not in given]
        if missing:
            raise ValueError(f"{process} has no {missing[0]}")
    q_s = float(rate_q_dps2) + vals.get("RW", {}).get("gamma2", 0.0)
    rows = [("rate", 1.0, q_s, np.nan, 1.0)]  # (state, phi, process noise, P0, H)
    if "DR" in vals:
        rows.append(("DR", 1.0, 0.0, vals["DR"]["omega"] ** 2, 0.0))
    for gm in sorted((p for p in vals if p.startswith("GM")), key=lambda p: int(p[2:] or 0)):
        sigma2, tau_s = vals[gm]["sigma2"], vals[gm]["tau_s"]
        if tau_s <= 0:
            raise ValueError(f"{gm} tau_s = {tau_s}: a correlation time must be > 0")
        a = 1.0 / (fs_hz * tau_s)
        rows.append((gm, np.exp(-a), sigma2 * -np.expm1(-2.0 * a), sigma2, 1.0))
    if "QN" in vals:
        q2 = vals["QN"]["q2"]
        rows += [("QN e_k", 0.0, q2, q2, 1.0), ("QN e_k-1", 0.0, 0.0, q2, -1.0)]
    states, phi_diag, q_diag, p0, h = (list(c) for c in zip(*rows))
    m = len(states)
    Phi = np.diag(phi_diag)
    if "DR" in vals:
        Phi[0, 1] = 1.0  # the slope carries the rate
    if "QN" in vals:
        Phi[m - 1, m - 2] = 1.0  # e_{k-1} is the last step's e_k
    return {"Phi": Phi, "Q": np.diag(q_diag), "H": np.array(h), "p0": np.array(p0),
            "r_wn": vals.get("WN", {}).get("sigma2", 0.0), "q": q_s, "states": states}


@numba.njit(cache=True, nogil=True)
def gmwm_filter_core(z, Phi, Q, H, r, x0, P0, poly_rps, floor_dps2, r_out):
    """The filter of the module docstring on z. ``r``: R_k per sample, or one value for all
    (used when ``poly_rps`` is empty); ``poly_rps``: ascending coefficients of R(w), w in
    rad/s, evaluated at the previous estimate when non-empty; ``r_out``: R_k stored when it
    has a value per sample. Returns X_k[0] per sample."""
    n, m = z.size, x0.size
    x, P = x0.copy(), P0.copy()
    xm, T, Pm, Pn, ph = np.empty(m), np.empty((m, m)), np.empty((m, m)), np.empty((m, m)), np.empty(m)
    est = np.empty(n)
    fixed_r = poly_rps.size == 0 and r.size != n
    held, rk, s = n, 0.0, 1.0
    for k in range(n):
        rk = r_at(k, x[0], r, poly_rps, floor_dps2)
        for i in range(m):
            xm[i] = 0.0
            for j in range(m):
                xm[i] += Phi[i, j] * x[j]
                acc = 0.0
                for ll in range(m):
                    acc += Phi[i, ll] * P[ll, j]
                T[i, j] = acc
        for i in range(m):
            for j in range(m):
                acc = Q[i, j]
                for ll in range(m):
                    acc += T[i, ll] * Phi[j, ll]
                Pm[i, j] = acc
        s, e = rk, z[k]
        for i in range(m):
            acc = 0.0
            for j in range(m):
                acc += Pm[i, j] * H[j]
            ph[i] = acc
            s += H[i] * acc
            e -= H[i] * xm[i]
        for i in range(m):
            x[i] = xm[i] + ph[i] * e / s
        for i in range(m):
            for j in range(i, m):
                v = Pm[i, j] - ph[i] * ph[j] / s
                Pn[i, j] = v
                Pn[j, i] = v
        steady = fixed_r and at_steady_state(P, Pn)
        P, Pn = Pn, P
        est[k] = x[0]
        if r_out.size == n:
            r_out[k] = rk
        if steady:
            held = k + 1
            break
    # The held gain K = P- H^T / S of the converged P: X_k = Phi X + K (z_k - H Phi X).
    for j in range(held, n):
        e = z[j]
        for i in range(m):
            xm[i] = 0.0
            for ll in range(m):
                xm[i] += Phi[i, ll] * x[ll]
            e -= H[i] * xm[i]
        for i in range(m):
            x[i] = xm[i] + ph[i] * e / s
        est[j] = x[0]
        if r_out.size == n:
            r_out[j] = rk
    return est


def run_gmwm_filter(z, model: dict, p0_rate: float, r=None, var_coef_rps=None, floor_dps2=0.0,
                    store_r=True):
    """Run :func:`gmwm_filter_core` with the state model ``model`` (:func:`state_model`'s
    dict) and P_{-1} = diag(p0_rate, the model's p0). Give ``r`` (scalar or per sample) or
    ``var_coef_rps`` (R(w) ascending, w in rad/s, at the previous estimate). Returns
    (estimate, R_k used or None if not ``store_r``)."""
    z = read_only(z)
    if z.ndim != 1 or z.size == 0:
        raise ValueError("z must be a non-empty 1-d array")
    m = model["H"].size
    x0 = np.zeros(m)
    x0[0] = z[0]
    p0 = np.array(model["p0"], dtype=float)
    p0[0] = float(p0_rate)
    if var_coef_rps is None:
        if r is None:
            raise ValueError("give r or var_coef_rps")
        r_arr, poly = r_array(r, z.size), np.empty(0)
    else:
        r_arr, poly = np.empty(0), np.ascontiguousarray(var_coef_rps, dtype=float)
    r_out = np.empty(z.size if store_r else 0)
    est = gmwm_filter_core(z, np.ascontiguousarray(model["Phi"], dtype=float),
                           np.ascontiguousarray(model["Q"], dtype=float),
                           np.ascontiguousarray(model["H"], dtype=float), r_arr, x0, np.diag(p0),
                           poly, float(floor_dps2), r_out)
    return est, (r_out if store_r else None)


def gmwm_spec(table: dict, axis, fs_hz: float, rate_q_dps2, rate_dps: float) -> dict:
    """What :func:`gyroakf.filters.kalman.filter_model` needs for source 'gmwm' from a gmwm_terms
    table (columns axis, process, parameter, value, unit, as :func:`gyroakf.io.results.read_csv`
    reads it): the terms of ``axis``, the sample rate, the rate's process noise (a number,
    or 'fitted_q') and the rate of the log GMWM was fitted on (deg/s). Raises ValueError
    when the axis has no terms or a unit is not the one :mod:`gyroakf.noise.wavelet` fits in."""
    terms = []
    for a, p, k, v, unit in zip(table["axis"], table["process"], table["parameter"], table["value"],
                                table["unit"], strict=True):
        if str(a) != str(axis):
            continue
        want = UNITS.get(("GM" if str(p).startswith("GM") else p, k))
        if want is not None and unit != want:
            raise ValueError(f"axis {axis} {p} {k}: unit {str(unit)!r}, not {want!r}")
        terms.append((p, k, float(v)))
    if not terms:
        raise ValueError(f"no GMWM terms for axis {axis!r}")
    return {"terms": terms, "fs_hz": float(fs_hz), "rate_q_dps2": rate_q_dps2, "rate_dps": float(rate_dps)}
