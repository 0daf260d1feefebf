"""Robust Haar wavelet variance: a Huber-type M-estimator of each scale's variance from the
wavelet coefficients (the robust GMWM of Guerrier, Molinari, Victoria-Feser and co-authors;
the ``gmwm`` package's ``robust = TRUE``, efficiency 0.6 by default).

At scale tau_j the coefficients W_t (:mod:`gyroakf.noise.wavelet`, mean zero) give the
M-estimate nu^2 = s^2 that solves::

    (1 / M_j) sum_t rho_c(W_t / s) = b_c,   rho_c(u) = min(u^2, c^2),   b_c = E rho_c(Z), Z ~ N(0, 1)

(Huber's bounded rho for scale; b_c makes it consistent at the Gaussian, c = inf is the
classical WV). A burst of outliers then moves each scale's estimate by at most the share of
coefficients it touches times c^2 / b_c, where it moves the classical one without bound. c is
set by the estimator's asymptotic efficiency at the Gaussian against the classical one::

    efficiency = (1 / 2) / (Var rho_c(Z) / (E Z rho_c'(Z))^2)

The interval is the classical chi-square interval with efficiency x eta_j degrees of
freedom: the estimator's variance is the classical one's over the efficiency (the
coefficients' dependence scaling both alike, an approximation).
"""

from __future__ import annotations

import math

import numpy as np

from gyroakf.common import chisquare
from gyroakf.common.jit import numba

from . import wavelet


def _moments(c: float) -> tuple[float, float, float]:
    """(E rho_c(Z), Var rho_c(Z), E Z rho_c'(Z)) at the standard normal, in closed form."""
    phi = math.exp(-c * c / 2.0) / math.sqrt(2.0 * math.pi)
    inside = math.erf(c / math.sqrt(2.0))  # P(|Z| < c)
    m2 = inside - 2.0 * c * phi  # E Z^2 1(|Z| < c)
    m4 = 3.0 * inside - 2.0 * (c**3 + 3.0 * c) * phi
    tail = 1.0 - inside
    b = m2 + c * c * tail
    return b, m4 + c**4 * tail - b * b, 2.0 * m2


def efficiency_of(c: float) -> float:
    """The M-estimator's asymptotic efficiency at the Gaussian for the constant c."""
    _, var, slope = _moments(c)
    return 0.5 / (var / slope**2)


def tuning_constant(efficiency: float) -> float:
    """The c of a given efficiency in (0, 1) (:func:`efficiency_of`, increasing in c)."""
    from scipy.optimize import brentq

    if not 0.0 < efficiency < 1.0:
        raise ValueError(f"the robust WV's efficiency must be in (0, 1), not {efficiency}")
    return float(brentq(lambda c: efficiency_of(c) - efficiency, 1e-3, 40.0, xtol=1e-12))


# reassoc and views from 0, m and 2m: the loop vectorises, as allan._oavar_sums' (whose comment
# says why); the sums' last bits then depend on the CPU's vector width
@numba.njit(cache=True, nogil=True, fastmath={"reassoc"})
def _rho_sums(x, m, u, c2):
    # h(u) = mean min(u W^2, c^2) and h'(u) = mean W^2 1(u W^2 < c^2) over the coefficients
    # W = (x[t+2m] - 2 x[t+m] + x[t]) / (2m), in one pass
    n = x.size - 2 * m
    k = 1.0 / (4.0 * m * m)
    cut = c2 / (u * k)  # u W^2 < c^2 where the second difference d^2 < cut
    a, b = x[2 * m:], x[m:]
    tot, inside = 0.0, 0.0
    for t in range(n):
        d = a[t] - 2.0 * b[t] + x[t]
        d2 = d * d
        tot += min(d2, cut)
        inside += d2 * (d2 < cut)
    return u * k * tot / n, k * inside / n


class UndefinedScale(ValueError):
    """The M-estimate of a scale does not exist: more of its wavelet coefficients are exactly
    zero than the estimate's breakdown point allows, so h(u) < b for every u."""


def _solve_scale(x: np.ndarray, m: int, s2: float, c2: float, b: float, rtol: float) -> float:
    """The scale's M-estimate s^2 = 1 / u, u the root of h(u) = mean min(u W^2, c^2) = b, by
    Newton's steps u <- u - (h(u) - b) / h'(u) from u = 1 / ``s2``. h is increasing and
    concave (a mean of minima of lines), so every step after the first lands at or below the
    root and the steps then rise to it, each error about the square of the one before (the
    slope changes by the share of coefficients whose clipping changes between u and the
    root); the solve stops after a step under sqrt(``rtol``) of u, the error left then about
    ``rtol``."""
    if not s2 > 0:
        return s2
    u = 1.0 / s2
    for _ in range(100):
        h, slope = _rho_sums(x, m, u, c2)
        if not slope > 0 and h <= b:
            # every non-zero coefficient clipped, so h = c^2 x (their share) for all larger u
            raise UndefinedScale(f"the robust WV has no solution at the scale of {2 * m} samples: "
                                 f"{1.0 - h / c2:.0%} of its Haar coefficients are exactly 0, more than "
                                 f"the {1.0 - b / c2:.0%} it tolerates (a held or coarsely quantised record)")
        # every coefficient clipped (h = c^2 > b): the root is below u * b / c^2
        new = u - (h - b) / slope if slope > 0 else u * b / c2
        if not new > 0:  # a first step from far above the root: halve instead
            new = 0.5 * u
        step = abs(new - u)
        done, u = step <= np.sqrt(rtol) * u, new
        if done:
            return 1.0 / u
    # h is piecewise linear, so Newton ends on the root's segment in a few steps (under 10 on
    # every record tested): a scale still moving is a bug, not an answer.
    raise ArithmeticError(f"robust WV: the scale of {2 * m} samples did not converge in 100 Newton steps "
                          f"(last u = {u:.6g}, step {step:.3g})")


def robust_haar_wv(y: np.ndarray, levels: int | None = None, alpha: float = 0.05,
                   efficiency: float = 0.6, rtol: float = 1e-9) -> dict:
    """Robust Haar WV of rate samples (the M-estimate of the module docstring) at the scales of
    :func:`wavelet.haar_wv`, with (1 - alpha) chi-square intervals of efficiency x eta_j
    degrees of freedom. Solved per scale by Newton's method on 1 / s^2 (:func:`_solve_scale`),
    to a relative ``rtol``, from the classical WV times the ratio of the robust to the
    classical at the scale before (near at neighbouring scales: fewer steps). Returns the keys
    of :func:`wavelet.haar_wv` plus efficiency, c and breakdown (b_c / c^2: the share of
    coefficients that can carry the estimate away)."""
    classical = wavelet.haar_wv(y, levels, alpha)
    c = tuning_constant(efficiency)
    b = _moments(c)[0]
    y = np.asarray(y, dtype=float)
    x = np.empty(y.size + 1)
    x[0] = 0.0
    np.cumsum(y - y.mean(), out=x[1:])
    wv = np.array(classical["wv"], dtype=float)
    ratio = 1.0
    for j, tau in enumerate(classical["tau"]):
        s2 = _solve_scale(x, int(tau // 2), wv[j] * ratio, c * c, b, rtol)
        ratio = s2 / wv[j] if wv[j] > 0 and s2 > 0 else 1.0
        wv[j] = s2
    eta = efficiency * classical["eta"]
    lo = eta * wv / chisquare.quantile(1.0 - alpha / 2.0, eta)
    hi = eta * wv / chisquare.quantile(alpha / 2.0, eta)
    return {**classical, "wv": wv, "lo": lo, "hi": hi, "eta": eta, "efficiency": efficiency, "c": c,
            "breakdown": b / (c * c)}
