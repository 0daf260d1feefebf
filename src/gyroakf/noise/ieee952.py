"""The IEEE Std 952 noise terms read off an Allan deviation curve, one fixed-slope line each.

With the Allan variance sigma^2(tau) of rate in deg/s and tau in s, IEEE Std 952-1997
Annex C reads::

    quantisation     Q:  sigma = sqrt(3) Q / tau       (slope -1),   line read at tau = sqrt(3)
    angle random walk N: sigma = N / sqrt(tau)         (slope -1/2), line read at tau = 1
    bias instability B:  sigma_min ~ sqrt(2 ln 2 / pi) B = 0.664 B   (flat region)
    rate random walk  K: sigma = K sqrt(tau / 3)       (slope +1/2), line read at tau = 3
    rate ramp         R: sigma = R tau / sqrt(2)       (slope +1),   line read at tau = sqrt(2)

Each line is fitted with its slope fixed, on the points whose local log-log slope is within
``tol`` of it (Q and N left of the minimum, K right of it; B on the flat region around the
minimum); where no run of flat slope shows the floor, B is an upper bound.
"""

from __future__ import annotations

import numpy as np

from gyroakf.common.units import ARCSEC_PER_DEG, DPH_PER_DPS, FLICKER_ADEV, SQRT_S_PER_SQRT_H

from .allan import local_slope

# Each term in its reported unit: factor from the SI-like base (deg, s) and unit name.
UNITS = {"Q": "arcsec", "N": "deg/sqrt(h)", "B": "deg/h", "K": "deg/h/sqrt(h)", "R": "deg/h/h"}
FACTOR = {"Q": ARCSEC_PER_DEG, "N": SQRT_S_PER_SQRT_H, "B": DPH_PER_DPS,
          "K": DPH_PER_DPS * SQRT_S_PER_SQRT_H, "R": DPH_PER_DPS**2}
TO_SI = {k: 1 / f for k, f in FACTOR.items()}

TERMS = {  # name: (slope, tau read at, side of the minimum, factor to the reported unit, unit)
    name: (slope, tau, side, FACTOR[name], UNITS[name]) for name, slope, tau, side in (
        ("Q", -1.0, np.sqrt(3.0), "left"), ("N", -0.5, 1.0, "left"),
        ("K", 0.5, 3.0, "right"), ("R", 1.0, np.sqrt(2.0), "right"))}


def _readings(taus, dev, slope, tau0):
    """Each point's reading of a fixed-slope line at tau0: dev (tau0/tau)^slope."""
    return dev * (tau0 / taus) ** slope


def noise_terms(a: dict, tol: float = 0.1, min_edf: float = 10.0,
                half_width_decades: float = 0.25, min_points: int = 4) -> dict:
    """IEEE 952 terms from :func:`gyroakf.noise.allan.adev` output, in the units of :data:`TERMS` (B and the
    ADEV minimum in deg/h): value, lo, hi, the points used and their tau range.

    Value: the fixed-slope line through the region's points (geometric mean of their
    readings); B = minimum / 0.664. Interval: from the lowest lower-bound reading to the
    highest upper-bound reading in the region, so it covers both the ADEV confidence
    interval and the spread that neighbouring noise terms cause. NaN where the record
    shows no region of that slope. Only taus with at least ``min_edf`` degrees of freedom
    are read; slopes are smoothed over +-``half_width_decades``. Q's region ends before the
    first tau whose slope is N's (-1/2) or shallower (:func:`_first_shallow`).

    Each term has a ``status``: 'read' (a region of at least ``min_points`` taus), 'not
    resolved' (fewer: value NaN; two or three neighbouring points of a noisy curve can
    share any slope), or, for B and the ADEV minimum, 'upper bound' when no run of flat
    slope holds ``min_points`` taus (the ADEV still falling at the longest tau, or a sharp
    turn): the flicker floor 0.664 B lies below the ADEV at every tau, so B <= min ADEV /
    0.664 holds, but the record does not show the floor itself (lo is then 0).

    Examples
    --------
    White noise of 0.05 deg/s at 100 Hz has N = 0.05 / sqrt(100) deg/sqrt(s) = 0.3
    deg/sqrt(h); 1000 s of it resolve no other term:

    >>> import numpy as np
    >>> from gyroakf.noise import allan
    >>> y = 0.05 * np.random.default_rng(1).standard_normal(100_000)
    >>> terms = noise_terms(allan.adev(y, 100.0, allan.log_taus(y.size, 100.0)))
    >>> round(terms["N"]["value"], 2), terms["N"]["unit"], terms["N"]["status"]
    (0.3, 'deg/sqrt(h)', 'read')
    >>> terms["K"]["status"], terms["B"]["status"]
    ('not resolved', 'upper bound')
    """
    ok = a["edf"] >= min_edf
    t, d, lo, hi = (a[k][ok] for k in ("tau_s", "adev_dps", "lo_dps", "hi_dps"))
    slope = local_slope(t, d, half_width_decades)
    i_min = int(np.argmin(d))
    idx = np.arange(t.size)
    out = {}
    regions = {name: ((idx <= i_min) if side == "left" else (idx >= i_min)) & (np.abs(slope - s) < tol)
               for name, (s, _, side, _, _) in TERMS.items()}
    regions["Q"] &= idx < _first_shallow(t, slope, TERMS["N"][0] - tol, half_width_decades)
    flat = np.zeros(t.size, bool)
    lo_i = hi_i = i_min  # the contiguous run of |slope| < tol that holds the minimum
    while lo_i > 0 and abs(slope[lo_i - 1]) < tol:
        lo_i -= 1
    while hi_i < t.size - 1 and abs(slope[hi_i + 1]) < tol:
        hi_i += 1
    flat[lo_i:hi_i + 1] = True
    specs = dict(TERMS, B=(0.0, 1.0, "", FACTOR["B"] / FLICKER_ADEV, UNITS["B"]))
    regions["B"] = flat
    floor_seen = _floor_seen(np.abs(slope) < tol, d[i_min], lo, hi, min_points)
    for name, (s, tau0, _, factor, unit) in specs.items():
        sel = regions[name]
        if name != "B" and sel.sum() < min_points:
            out[name] = {"value": np.nan, "lo": np.nan, "hi": np.nan, "points": int(sel.sum()),
                         "unit": unit, "tau_lo_s": np.nan, "tau_hi_s": np.nan, "status": "not resolved"}
            continue
        r_lo = _readings(t[sel], lo[sel], s, tau0) * factor
        r_hi = _readings(t[sel], hi[sel], s, tau0) * factor
        value = (d[i_min] * factor if name == "B"
                 else float(np.exp(np.mean(np.log(_readings(t[sel], d[sel], s, tau0) * factor)))))
        bound = name == "B" and not floor_seen
        out[name] = {"value": float(value), "lo": 0.0 if bound else float(min(r_lo.min(), value)),
                     "hi": float(max(r_hi.max(), value)), "points": int(sel.sum()), "unit": unit,
                     "tau_lo_s": float(t[sel].min()), "tau_hi_s": float(t[sel].max()),
                     "status": "upper bound" if bound else "read"}
    out["ADEV_min"] = {"value": float(d[i_min] * DPH_PER_DPS),
                       "lo": float(lo[i_min] * DPH_PER_DPS) if floor_seen else 0.0,
                       "hi": float(hi[i_min] * DPH_PER_DPS), "points": 1, "unit": "deg/h",
                       "tau_lo_s": float(t[i_min]), "tau_hi_s": float(t[i_min]),
                       "status": "read" if floor_seen else "upper bound"}
    return out


def _first_shallow(taus: np.ndarray, slope: np.ndarray, limit: float, half_width_decades: float) -> int:
    """The first tau whose smoothed slope is ``limit`` or shallower (the size where none is),
    skipping taus with no neighbour within the half width (their slope, 0, is no reading).
    Quantisation noise shows at the short-tau end only: the log Allan variance of a sum of
    power-law noises, log sum_i c_i tau^mu_i, is convex in log tau, so its slope only rises;
    a slope of -1 past a tau where the ADEV already falls as slowly as white noise is the
    scatter of the curve, not QN (a region of two taus or more of it in 8 of 40 records of
    60 s of white noise at 100 Hz, 5 of 40 of 10 s). A GM hump does not break this: it ends
    in a fall of -1/2."""
    lt = np.log10(taus)
    alone = np.array([np.sum(np.abs(lt - x) <= half_width_decades) <= 1 for x in lt], bool)
    shallow = np.flatnonzero((slope >= limit) & ~alone)
    return int(shallow[0]) if shallow.size else taus.size


def _floor_seen(flat: np.ndarray, minimum: float, lo: np.ndarray, hi: np.ndarray,
                min_points: int) -> bool:
    """Whether the ADEV shows its flicker floor: a run of ``min_points`` or more taus of flat
    slope whose confidence band holds the minimum. The minimum of a noisy floor may fall at
    any of its taus, the last included, so the run need not hold it; a flat run far above it
    (the top of a vibration hump) is no floor."""
    edges = np.flatnonzero(np.diff(np.r_[0, flat.astype(np.int8), 0]))
    for a, b in zip(edges[::2], edges[1::2]):
        if b - a >= min_points and lo[a:b].min() <= minimum <= hi[a:b].max():
            return True
    return False


def fit_terms_for(reading: dict) -> str:
    """Terms for the joint fit: N, B, K always; Q and R where the graphical reading found
    their slope region (a term with no visible region is not identifiable)."""
    return "".join(k for k in "QNBKR" if k in "NBK" or np.isfinite(reading[k]["value"]))
