"""How long to record: the record length at which each IEEE 952 term is read to a stated
precision, from the terms a shorter record shows.

Each term is read where it dominates the Allan variance (the model of the current terms,
AVAR(tau) = sum_t theta_t^2 basis_t(tau), :data:`gyroakf.noise.allan_fit.BASIS`)::

    N  at the largest tau <= 1 s (its line's tau) where its share of the AVAR is >= SHARE
    B  at the model's ADEV minimum, or before it at its first tau of share >= SHARE
    K  at the smallest tau past the minimum where its share is >= SHARE

With share s of the term at that tau, an ADEV read to a relative half-width h gives the term
to h / s (the other terms taken as known: d theta / theta = (d sigma / sigma) / s). The ADEV's
interval is the chi-square one of its equivalent degrees of freedom
(:func:`gyroakf.noise.allan.deviation_interval`); those grow with the record
(:func:`gyroakf.noise.allan.edf_greenhall` of the term's power law, alpha 0 white, -1
flicker, -2 random walk), and the tau must lie within ``max_tau_fraction`` of the record, so
the record needed is the shortest n with::

    edf(alpha, m = tau fs, n) >= edf_needed(h = precision s)    and   n / fs >= tau / max_tau_fraction

A random walk read at taus several times its crossover with the flicker floor, with the few
degrees of freedom a random walk's ADEV has at long taus (edf ~ r / 1.08 for r = record /
tau), needs a record tens of times longer than those taus. The plan is for the ADEV at one
tau: N's IEEE 952 reading fits a line through many and reads better than planned; B's
reading is the curve's minimum over noisy taus, which spreads about twice as much as the ADEV
at the planned tau (benchmarks/temperature_plan_bench.py).
"""

from __future__ import annotations

import numpy as np

from .allan import deviation_interval, edf_greenhall
from .allan_fit import BASIS
from .ieee952 import TO_SI

SHARE = 0.9  # a term is read where it holds at least this share of the AVAR
ALPHA = {"N": 0, "B": -1, "K": -2}  # power-law exponent of each term's rate noise (S ~ f^alpha)
TAU_GRID_MAX_S = 1e8


def shares(terms: dict, tau_s: np.ndarray) -> dict:
    """Each term's share of the model AVAR at each tau, and the AVAR itself (``avar``), for
    IEEE 952 ``terms`` (units of :data:`gyroakf.noise.ieee952.UNITS`; Q, N, B, K, R)."""
    tau = np.asarray(tau_s, float)
    parts = {t: (v * TO_SI[t]) ** 2 * BASIS[t](tau) for t, v in terms.items() if t in BASIS}
    total = sum(parts.values())
    return {t: p / total for t, p in parts.items()} | {"avar": total}


def reading_tau(terms: dict, term: str, fs_hz: float) -> tuple[float, float]:
    """(tau_s, share) where ``term`` is read (module docstring), on a log grid from 1/fs."""
    tau = np.unique(np.r_[np.geomspace(1.0 / fs_hz, TAU_GRID_MAX_S, 2000), 1.0])  # N's own tau too
    sh = shares(terms, tau)
    s = sh[term]
    i_min = int(np.argmin(sh["avar"]))
    if term == "B":  # its first tau of SHARE, or the minimum where the others leave it less
        ok = np.flatnonzero(s >= SHARE)
        i = min(i_min, int(ok[0])) if ok.size else i_min
    elif term == "N":
        ok = np.flatnonzero((s >= SHARE) & (tau <= 1.0))
        i = int(ok[-1]) if ok.size else int(np.argmax(s))
    else:
        ok = np.flatnonzero((s >= SHARE) & (np.arange(tau.size) >= i_min))
        i = int(ok[0]) if ok.size else int(np.argmax(s))
    return float(tau[i]), float(s[i])


def relative_half_width(edf: float, ci: float = 0.683) -> float:
    """Half the width of a deviation's chi-square interval over the deviation, at ``edf``."""
    lo, hi = deviation_interval(np.array([1.0]), np.array([float(edf)]), ci)
    return float((hi[0] - lo[0]) / 2.0)


def edf_needed(precision: float, ci: float = 0.683) -> float:
    """The equivalent degrees of freedom at which a deviation's interval has relative half
    width ``precision`` (bisection on log edf; the half width falls as edf grows).

    Examples
    --------
    About 1 / (2 h^2) for a small h: 52 for 10 % (1 / (2 h^2) = 50).

    >>> round(edf_needed(0.1))
    52
    """
    lo, hi = np.log(1e-2), np.log(1e12)
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if relative_half_width(np.exp(mid), ci) <= precision else (mid, hi)
    return float(np.exp(hi))


def record_samples(alpha: int, m: int, edf: float, min_n: int) -> int:
    """The fewest rate samples n >= min_n with edf_greenhall(alpha, m, n + 1) >= edf (the edf
    grows with n; bisection)."""
    def enough(n):
        return edf_greenhall(alpha, m, n + 1) >= edf

    lo = max(min_n, 2 * m + 1)
    if enough(lo):
        return lo
    hi = 2 * lo
    while not enough(hi):
        lo, hi = hi, 2 * hi
    while hi - lo > max(1, lo // 1000):  # to 0.1 %
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if enough(mid) else (mid, hi)
    return hi


def plan_term(terms: dict, term: str, fs_hz: float, precision: float = 0.1,
              max_tau_fraction: float = 0.1, ci: float = 0.683) -> dict:
    """The record that reads ``term`` (N, B or K) to a relative half-width ``precision``
    (module docstring): tau_s, share, alpha, edf (needed at tau), record_s. A term the model
    lacks (0) gets NaN.

    Examples
    --------
    White noise alone is read at 1 s; 10 % needs 52 degrees of freedom there, which the
    overlapping ADEV of white noise has at about 36 s (edf ~ 1.4 record / tau):

    >>> p = plan_term({"N": 0.3, "B": 0.0, "K": 0.0}, "N", 100.0)
    >>> p["tau_s"], round(p["record_s"])
    (1.0, 36)
    """
    if not terms.get(term, 0.0) > 0:
        return {"tau_s": np.nan, "share": np.nan, "alpha": ALPHA[term], "edf": np.nan, "record_s": np.nan}
    tau, share = reading_tau(terms, term, fs_hz)
    edf = edf_needed(precision * share, ci)
    m = max(1, int(round(tau * fs_hz)))
    n = record_samples(ALPHA[term], m, edf, int(np.ceil(m / max_tau_fraction)))
    return {"tau_s": m / fs_hz, "share": share, "alpha": ALPHA[term], "edf": edf, "record_s": n / fs_hz}
