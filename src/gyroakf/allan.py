"""Overlapping Allan deviation of rate data and the IEEE Std 952 noise terms.

Gyro rate is frequency-type data (``data_type='freq'`` in allantools). With the Allan
variance sigma^2(tau) of rate in deg/s and tau in s, IEEE Std 952-1997 Annex C reads::

    quantisation     Q:  sigma = sqrt(3) Q / tau       (slope -1),   line read at tau = sqrt(3)
    angle random walk N: sigma = N / sqrt(tau)         (slope -1/2), line read at tau = 1
    bias instability B:  sigma_min ~ sqrt(2 ln 2 / pi) B = 0.664 B   (flat region)
    rate random walk  K: sigma = K sqrt(tau / 3)       (slope +1/2), line read at tau = 3
    rate ramp         R: sigma = R tau / sqrt(2)       (slope +1),   line read at tau = sqrt(2)

Each line is fitted with its slope fixed, on the points whose local log-log slope is within
``tol`` of it (Q and N left of the minimum, K right of it; B on the flat region around the
minimum).
"""

from __future__ import annotations

import numpy as np

from . import chisquare
from .jit import numba
from .units import ARCSEC_PER_DEG, DPH_PER_DPS, FLICKER_ADEV, FLICKER_AVAR, SQRT_S_PER_SQRT_H

# Each term in its reported unit: factor from the SI-like base (deg, s) and unit name.
UNITS = {"Q": "arcsec", "N": "deg/sqrt(h)", "B": "deg/h", "K": "deg/h/sqrt(h)", "R": "deg/h/h"}
FACTOR = {"Q": ARCSEC_PER_DEG, "N": SQRT_S_PER_SQRT_H, "B": DPH_PER_DPS,
          "K": DPH_PER_DPS * SQRT_S_PER_SQRT_H, "R": DPH_PER_DPS**2}
TO_SI = {k: 1 / f for k, f in FACTOR.items()}

TERMS = {  # name: (slope, tau read at, side of the minimum, factor to the reported unit, unit)
    name: (slope, tau, side, FACTOR[name], UNITS[name]) for name, slope, tau, side in (
        ("Q", -1.0, np.sqrt(3.0), "left"), ("N", -0.5, 1.0, "left"),
        ("K", 0.5, 3.0, "right"), ("R", 1.0, np.sqrt(2.0), "right"))}


def log_taus(n: int, fs_hz: float, per_decade: int = 15, max_fraction: float = 0.1) -> np.ndarray:
    """Log-spaced averaging times, as unique whole numbers of samples, from 1/fs to
    ``max_fraction`` of the record."""
    m_max = max(1, int(n * max_fraction))
    decades = np.log10(m_max)
    m = np.unique(np.round(np.logspace(0, decades, max(2, int(np.ceil(decades * per_decade)) + 1))))
    return m / fs_hz


def local_slope(taus: np.ndarray, dev: np.ndarray, half_width_decades: float = 0.0) -> np.ndarray:
    """d log(dev) / d log(tau); with a half width, the least-squares slope over the points
    within that many decades (smooths the noisy long-tau end)."""
    lt, ld = np.log10(taus), np.log10(dev)
    if half_width_decades <= 0 or taus.size < 3:
        return np.gradient(ld, lt)
    out = np.empty(taus.size)
    for i in range(taus.size):
        sel = np.abs(lt - lt[i]) <= half_width_decades
        x = lt[sel] - lt[sel].mean()
        out[i] = np.dot(x, ld[sel] - ld[sel].mean()) / np.dot(x, x) if sel.sum() > 1 else 0.0
    return out


def alpha_from_slope(slope: np.ndarray) -> np.ndarray:
    """Power-law noise exponent alpha (S_y ~ f^alpha) from the ADEV slope mu/2:
    AVAR ~ tau^mu with mu = -alpha - 1 for -2 <= alpha <= 0 (mu = -2 above)."""
    return np.clip(np.round(-2.0 * slope - 1.0), -2, 2).astype(int)


# reassoc: the sums may be reordered, so that they vectorise (half the time). The last bits
# then depend on the CPU's vector width; both orders are within 1e-13 of the exact sum (tested).
@numba.njit(cache=True, parallel=True, nogil=True, fastmath={"reassoc"})
def _oavar_sums(x, ms, strides):
    out = np.empty(ms.size)
    for j in numba.prange(ms.size):
        m, st = ms[j], strides[j]
        s = 0.0
        if st == 1:  # a constant unit step compiles to faster code
            for i in range(x.size - 2 * m):
                d = x[i + 2 * m] - 2.0 * x[i + m] + x[i]
                s += d * d
        else:
            for i in range(0, x.size - 2 * m, st):
                d = x[i + 2 * m] - 2.0 * x[i + m] + x[i]
                s += d * d
        out[j] = s
    return out


def oadev(y: np.ndarray, fs_hz: float, taus: np.ndarray,
          max_terms: int = 10_000_000) -> tuple[np.ndarray, np.ndarray]:
    """Overlapping Allan deviation of rate samples, compiled, one pass per tau::

        x_i = tau_0 sum_{k<i} (y_k - ybar)            (angle, x_0 = 0)
        AVAR(m tau_0) = sum_{i=0}^{N-2m-1} (x_{i+2m} - 2 x_{i+m} + x_i)^2 / (2 (m tau_0)^2 (N - 2m))

    with N = n + 1 angle samples; the same estimator as ``allantools.oadev(data_type='freq')``
    (tested against it), without its temporaries. Above ``max_terms`` terms a tau's sum runs
    over every s-th start only, s <= m/8, so neighbouring terms, which share 7/8 of their
    data, are thinned without changing what is averaged; records under ``max_terms``
    samples are exact. Taus are rounded to whole samples and kept where N - 2m >= 1.
    Returns (taus, adev).
    """
    y = np.asarray(y, dtype=float)
    x = np.empty(y.size + 1)
    x[0] = 0.0
    np.cumsum(y - y.mean(), out=x[1:])
    x /= fs_hz
    ms = np.unique(np.round(np.asarray(taus) * fs_hz).astype(np.int64))
    ms = ms[(ms >= 1) & (x.size - 2 * ms >= 1)]
    terms = x.size - 2 * ms
    strides = np.maximum(1, np.minimum(ms // 8, -(-terms // max_terms)))
    used = -(-terms // strides)  # ceil(terms / stride)
    tau = ms / fs_hz
    avar = _oavar_sums(x, ms, strides) / (2.0 * tau**2 * used)
    return tau, np.sqrt(avar)


# Greenhall & Riley (2003), "Uncertainty of stability variances based on finite
# differences", for the Allan variance (d = 2): Table 2's (a0, a1) by alpha and Table 3's
# (b0, b1) for alpha = +1, used when the basic sum would need more than J_MAX terms.
_EDF_TABLE2 = {1: (790.0, 410.0), 0: (2.0 / 3.0, 1.0 / 3.0), -1: (0.852, 0.375), -2: (1.079, 0.368)}
_EDF_TABLE3 = (15.23, 12.0)
_EDF_J_MAX = 100


def _edf_sw(t: float, alpha: int) -> float:
    """Greenhall's Eq. 7: |t|^(3-alpha), times ln|t| (0 at t = 0) for odd alpha; -|t| for 2."""
    if alpha == 2:
        return -abs(t)
    if alpha % 2 == 0:
        return abs(pow(t, 3 - alpha))
    return 0.0 if t == 0 else pow(t, 3 - alpha) * float(np.log(abs(t)))


def _edf_sx(t: float, f: float, alpha: int) -> float:
    """Eq. 8: F^2 (2 sw(t) - sw(t - 1/F) - sw(t + 1/F)); sw(t, alpha + 2) for F = inf."""
    if f == np.inf:
        return _edf_sw(t, alpha + 2)
    return pow(f, 2) * (2 * _edf_sw(t, alpha) - _edf_sw(t - 1.0 / f, alpha) - _edf_sw(t + 1.0 / f, alpha))


def _edf_sz(t: float, f: float, alpha: int) -> float:
    """Eq. 9 for d = 2: 6 sx(t) - 4 sx(t - 1) - 4 sx(t + 1) + sx(t - 2) + sx(t + 2)."""
    return (6 * _edf_sx(t, f, alpha) - 4 * _edf_sx(t - 1.0, f, alpha) - 4 * _edf_sx(t + 1.0, f, alpha)
            + _edf_sx(t - 2.0, f, alpha) + _edf_sx(t + 2.0, f, alpha))


def _edf_basic_sum(j_terms: float, big_m: float, s: float, f: float, alpha: int) -> float:
    """Eq. 10: sz(0)^2 + (1 - J/M) sz(J/S)^2 + 2 sum_{j=1}^{J-1} (1 - j/M) sz(j/S)^2. Python
    floats summed in order of j, at most J_MAX terms: the same bits as allantools gives."""
    inner = 0.0
    for j in range(1, int(j_terms)):
        inner += 2 * (1.0 - j / big_m) * pow(_edf_sz(j / s, f, alpha), 2)
    last = (1 - j_terms / big_m) * pow(_edf_sz(j_terms / s, f, alpha), 2)
    return pow(_edf_sz(0.0, f, alpha), 2) + last + inner


def _edf_scaled_sum(norm: float, j_terms: float, big_m: float, s: float, f: float, alpha: int) -> float:
    """1/edf from the basic sum: BasicSum(J, M, S, F) / (norm^2 M)."""
    return (1.0 / (norm**2 * big_m)) * _edf_basic_sum(j_terms, big_m, s, f, alpha)


def edf_greenhall(alpha: int, m: int, n: int) -> float:
    """Equivalent degrees of freedom of the overlapping Allan variance at m samples of n,
    for power-law noise S_y ~ f^alpha (-2 <= alpha <= 2), Greenhall & Riley (2003)::

        M = n - 2m terms,  J = min(M, 3m),  r = M / m,  c = sz(0, F) (b0 + b1 ln m for alpha = 1
        outside the first case)
        1/edf = BasicSum(J, M, m, F) / (c^2 M)      J <= 100, F = m (inf for alpha <= 0 and m > 33)
              = (a0 - a1/r) / (c^2 r)               r > 3, Table 2's (a0, a1); c = 1 for alpha <= 0
              = BasicSum(100, 100, 100/r, F) / (100 c^2)   otherwise, F = 100/r (inf for alpha <= 0)

    and 1/edf = (a0 - a1/r) / M, a0 = C(8,4) / C(4,2)^2, a1 = 1, for alpha = 2. The same as
    ``allantools.edf_greenhall(alpha, d=2, m, N=n, overlapping=True)`` (tested), without its
    import of scipy.stats (about a second). ``n`` counts angle (phase) samples: rate samples
    + 1, as :func:`oadev` sums M of them. ValueError where there is no EDF (M < 1, or alpha =
    2 with M <= 2m)."""
    if int(alpha) != alpha or not -2 <= alpha <= 2:
        raise ValueError(f"alpha must be an integer in -2..2, not {alpha}")
    alpha, m = int(alpha), int(m)
    big_m = float(n - 2 * m)  # Greenhall's 1 + floor(S (N - L) / m) with S = F = m, L = 1 + 2m
    if m < 1 or big_m < 1:
        raise ValueError(f"no EDF at m = {m} with {n} samples")
    j_terms = min(big_m, 3 * m)
    r = big_m / m
    if alpha == 2:
        if np.ceil(r) <= 2:
            raise ValueError(f"no EDF for alpha = +2 with {n} samples at m = {m}")
        return 1.0 / ((1.0 / big_m) * (70.0 / 36.0 - 1.0 / r))
    b0, b1 = _EDF_TABLE3
    if j_terms <= _EDF_J_MAX:
        f = m if alpha == 1 or 3 * m <= _EDF_J_MAX else np.inf
        inv = _edf_scaled_sum(_edf_sz(0.0, f, alpha), j_terms, big_m, m, f, alpha)
    elif r > 3:
        a0, a1 = _EDF_TABLE2[alpha]
        scale = (1.0 / ((b0 + b1 * np.log(m)) ** 2 * r)) if alpha == 1 else (1.0 / r)
        inv = scale * (a0 - a1 / r)
    elif alpha == 1:
        m_p = _EDF_J_MAX / r
        inv = _edf_scaled_sum(b0 + b1 * np.log(m), _EDF_J_MAX, _EDF_J_MAX, m_p, m_p, 1)
    else:
        inv = _edf_scaled_sum(_edf_sz(0.0, np.inf, alpha), _EDF_J_MAX, _EDF_J_MAX,
                              _EDF_J_MAX / r, np.inf, alpha)
    return 1.0 / inv


def deviation_interval(dev: np.ndarray, edf: np.ndarray, ci: float) -> tuple[np.ndarray, np.ndarray]:
    """Chi-square interval of a deviation with ``edf`` degrees of freedom (NIST SP 1065 Eq. 45)::

        edf dev^2 / chi2_{1-p}(edf)  <=  sigma^2  <=  edf dev^2 / chi2_p(edf),   p = min(ci, 1 - ci) / 2

    as ``allantools.confidence_interval`` computes it (its p is not always the same float as
    the (1 - ci) / 2 of :func:`gyroakf.variance.variance_interval`, hence two functions)."""
    p = min(abs(ci), abs(ci - 1)) / 2
    dev, edf = np.asarray(dev, dtype=float), np.asarray(edf, dtype=float)
    var = dev * dev
    return (np.sqrt(edf * var / chisquare.quantile(1 - p, edf)),
            np.sqrt(edf * var / chisquare.quantile(p, edf)))


def adev(y: np.ndarray, fs_hz: float, taus: np.ndarray, ci: float = 0.683) -> dict:
    """Overlapping ADEV (deg/s) with a confidence interval from Greenhall's EDF, the noise
    type at each tau taken from the local slope."""
    t, dev = oadev(y, fs_hz, taus)
    alpha = alpha_from_slope(local_slope(t, dev)) if t.size > 1 else np.zeros(t.size, int)
    edf = np.array([edf_greenhall(a, round(tau * fs_hz), y.size + 1) for a, tau in zip(alpha, t)])
    lo, hi = deviation_interval(dev, edf, ci)
    return {"tau_s": t, "adev_dps": dev, "lo_dps": lo, "hi_dps": hi, "edf": edf, "alpha": alpha}


def _readings(taus, dev, slope, tau0):
    """Each point's reading of a fixed-slope line at tau0: dev (tau0/tau)^slope."""
    return dev * (tau0 / taus) ** slope


def noise_terms(a: dict, tol: float = 0.1, min_edf: float = 10.0,
                half_width_decades: float = 0.25, min_points: int = 4) -> dict:
    """IEEE 952 terms from :func:`adev` output, in the units of :data:`TERMS` (B and the
    ADEV minimum in deg/h): value, lo, hi, the points used and their tau range.

    Value: the fixed-slope line through the region's points (geometric mean of their
    readings); B = minimum / 0.664. Interval: from the lowest lower-bound reading to the
    highest upper-bound reading in the region, so it covers both the ADEV confidence
    interval and the spread that neighbouring noise terms cause. NaN where the record
    shows no region of that slope. Only taus with at least ``min_edf`` degrees of freedom
    are read; slopes are smoothed over +-``half_width_decades``.

    Each term has a ``status``: 'read' (a region of at least ``min_points`` taus), 'not
    resolved' (fewer: value NaN; two or three neighbouring points of a noisy curve can
    share any slope), or, for B and the ADEV minimum, 'upper bound' when no run of flat
    slope holds ``min_points`` taus (the ADEV still falling at the longest tau, or a sharp
    turn): the flicker floor 0.664 B lies below the ADEV at every tau, so B <= min ADEV /
    0.664 holds, but the record does not show the floor itself (lo is then 0).
    """
    ok = a["edf"] >= min_edf
    t, d, lo, hi = (a[k][ok] for k in ("tau_s", "adev_dps", "lo_dps", "hi_dps"))
    slope = local_slope(t, d, half_width_decades)
    i_min = int(np.argmin(d))
    idx = np.arange(t.size)
    out = {}
    regions = {name: ((idx <= i_min) if side == "left" else (idx >= i_min)) & (np.abs(slope - s) < tol)
               for name, (s, _, side, _, _) in TERMS.items()}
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


def tau_mask(taus: np.ndarray, lo_s: float, hi_s: float) -> np.ndarray:
    """The taus inside [lo_s, hi_s] (up to rounding of whole-sample taus)."""
    return (taus >= lo_s * (1 - 1e-9)) & (taus <= hi_s * (1 + 1e-9))


def taus_in_ranges(taus: np.ndarray, ranges_s) -> np.ndarray:
    """The taus inside any of the [lo_s, hi_s] ranges (:func:`tau_mask`)."""
    return np.any([tau_mask(taus, lo, hi) for lo, hi in ranges_s], axis=0)


def mean_ratio(taus: np.ndarray, num: np.ndarray, den: np.ndarray, lo_s: float, hi_s: float):
    """Mean of num/den over the taus inside [lo_s, hi_s], and the range actually covered."""
    sel = tau_mask(taus, lo_s, hi_s)
    if not sel.any():
        return np.nan, (np.nan, np.nan)
    return float(np.mean(num[sel] / den[sel])), (float(taus[sel].min()), float(taus[sel].max()))


BASIS = {"Q": lambda t: 3.0 / t**2, "N": lambda t: 1.0 / t, "B": lambda t: np.full(t.size, FLICKER_AVAR),
         "K": lambda t: t / 3.0, "R": lambda t: t**2 / 2.0}


def _fit(tau_s: np.ndarray, dev_dps: np.ndarray, terms: str) -> dict:
    from scipy.optimize import nnls

    basis = np.column_stack([BASIS[k](tau_s) for k in terms])
    theta, _ = nnls(basis / (dev_dps**2)[:, None], np.ones(tau_s.size))
    out = dict.fromkeys("QNBKR", 0.0)
    out.update({k: float(np.sqrt(v) / TO_SI[k]) for k, v in zip(terms, theta)})
    return out


def synthesize(n: int, fs_hz: float, terms: dict, rng: np.random.Generator) -> np.ndarray:
    """Rate samples (deg/s) with exactly the IEEE 952 terms (units of :data:`UNITS`):
    Q as white angle noise differenced, N white rate, B flicker, K a random walk, R a ramp."""
    from .simulate import flicker_noise

    si = {k: terms.get(k, 0.0) * TO_SI[k] for k in "QNBKR"}
    x = rng.standard_normal(n + 1) * si["Q"]
    y = np.diff(x) * fs_hz
    y += rng.standard_normal(n) * si["N"] * np.sqrt(fs_hz)
    y += flicker_noise(n, si["B"], rng)
    y += np.cumsum(rng.standard_normal(n)) * si["K"] / np.sqrt(fs_hz)
    y += si["R"] * np.arange(n) / fs_hz
    return y


def psd_model(f_hz: np.ndarray, fs_hz: float, terms: dict) -> np.ndarray:
    """One-sided PSD (deg/s)^2/Hz, 0 < f <= fs/2, of the rate that :func:`synthesize`
    generates from the IEEE 952 ``terms`` (units of :data:`UNITS`), with w = 2 pi f / fs::

        Q: 8 fs Q^2 sin^2(w/2)      (white angle noise, differenced)
        N: 2 N^2                    (white rate)
        B: B^2 / (fs sin(w/2))      (Kasdin's (1 - z^-1)^(-1/2) flicker; ~ B^2 / (pi f))
        K: K^2 / (2 fs^2 sin^2(w/2))  (random walk; ~ K^2 / (2 pi^2 f^2))

    A ramp R is deterministic: no PSD.
    """
    si = {k: terms.get(k, 0.0) * TO_SI[k] for k in "QNBK"}
    s = np.sin(np.pi * np.asarray(f_hz, float) / fs_hz)
    return (8.0 * fs_hz * si["Q"] ** 2 * s**2 + 2.0 * si["N"] ** 2 + si["B"] ** 2 / (fs_hz * s)
            + si["K"] ** 2 / (2.0 * fs_hz**2 * s**2))


def allan_response(f_hz: np.ndarray, fs_hz: float, m) -> np.ndarray:
    """``|H_m(f)|^2`` of the Allan increment (x_{k+2m} - 2 x_{k+m} + x_k) / (sqrt(2) m tau_0) of
    rate samples, so that ``AVAR(m tau_0) = int_0^{fs/2} S(f) |H_m(f)|^2 df``::

        |H_m|^2 = 2 sin^4(m w / 2) / (m^2 sin^2(w / 2)),  w = 2 pi f / fs

    ``m`` may be an array: one row per m.
    """
    w2 = np.pi * np.asarray(f_hz, float) / fs_hz
    m = np.asarray(m, float)
    num = np.square(np.square(np.sin(np.multiply.outer(m, w2))))
    return 2.0 * num / np.multiply.outer(m**2, np.square(np.sin(w2)))


def avar_correlation(tau_s: np.ndarray, n: int, fs_hz: float, terms: dict,
                     block: int = 1 << 14) -> np.ndarray:
    """Correlation of the overlapping AVAR estimates at ``tau_s`` for Gaussian noise with
    the PSD of :func:`psd_model` (long-record limit, Isserlis' theorem and Parseval)::

        Cov(AVAR_i, AVAR_j) = 2 min(M_i, M_j) / (M_i M_j) sum_d C_ij(d)^2
                            = 2 min(M_i, M_j) / (M_i M_j) int S^2 |H_i|^2 |H_j|^2 df

    with C_ij the cross-covariance of the two Allan-increment sequences and M_i = N - 2 m_i
    their lengths (N = n + 1 angle samples). The integral is the Riemann sum on the
    uniform grid of L >= 4 (m_max + 1) frequencies, which is the lag sum exactly because
    C_ij vanishes beyond 2 (m_i + m_j) lags (for Q, N and K; flicker's slowly decaying
    tail is folded back). Neighbouring taus share most of their data, hence correlations
    near 1; ignoring them (a least-squares covariance) would make the intervals too narrow.
    """
    ms = np.round(np.asarray(tau_s) * fs_hz).astype(np.int64)
    size = 1 << int(np.ceil(np.log2(4 * (ms.max() + 1))))
    f = (np.arange(1, size // 2 + 1)) * fs_hz / size  # 0 < f <= fs/2; f = 0 carries no weight
    gram = np.zeros((ms.size, ms.size))
    for start in range(0, f.size, block):
        fb = f[start:start + block]
        g = psd_model(fb, fs_hz, terms) * allan_response(fb, fs_hz, ms)
        gram += g @ g.T
    d = np.sqrt(np.diag(gram))
    terms_n = (n + 1 - 2 * ms).astype(float)
    overlap = np.sqrt(np.minimum.outer(terms_n, terms_n) / np.maximum.outer(terms_n, terms_n))
    return gram / np.outer(d, d) * overlap


def avar_draws(avar: np.ndarray, edf: np.ndarray, corr: np.ndarray, draws: int,
               rng: np.random.Generator) -> np.ndarray:
    """``draws`` AVAR curves from the estimator's sampling distribution: each tau's estimate
    is AVAR chi^2_edf / edf (Greenhall's EDF, as for the ADEV intervals), the taus tied
    together by a Gaussian copula with correlation ``corr`` (:func:`avar_correlation`)."""
    from scipy.special import ndtr

    u = np.clip(ndtr(normal_draws(corr, draws, rng)), 1e-300, 1 - 1e-16)
    return avar * chisquare.quantile(u, edf) / edf


def normal_draws(cov: np.ndarray, draws: int, rng: np.random.Generator) -> np.ndarray:
    """``draws`` zero-mean Gaussian vectors (rows) with covariance ``cov``."""
    w, v = np.linalg.eigh(cov)
    root = v * np.sqrt(np.clip(w, 0.0, None))  # cov = root root^T; eigh tolerates rank loss
    return rng.standard_normal((draws, cov.shape[0])) @ root.T


def mean_increment_covariance(tau_s: np.ndarray, n: int, fs_hz: float, terms: dict,
                              points: int = 1024, high_points: int = 2048) -> np.ndarray:
    """Covariance over ``tau_s`` of the mean Allan increment dbar_m = mean_k d_k,
    d_k = x_{k+2m} - 2 x_{k+m} + x_k (k < M = N - 2m, N = n + 1 angle samples), of noise with
    the PSD of :func:`psd_model`. A ramp R adds c = R tau^2 to every d_k, so its AVAR estimate
    is R^2 tau^2 / 2 + R dbar_m + the noise's own: dbar_m is the ramp's only scatter.

    The sum over k telescopes to the rates of the record's two ends, triangle-weighted
    (tri_m = box_m * box_m)::

        dbar_m = (tau_0 / M) (<tri_m, y at the end> - <tri_m, y at the start>)
        Cov(dbar_i, dbar_j) = int_0^{fs/2} S(f) 4 tau_0^2 / (M_i M_j) A_i A_j
                              sin(w M_i / 2) sin(w M_j / 2) df
        A_i = (sin(m_i w / 2) / sin(w / 2))^2,  w = 2 pi f / fs

    (the two ends' weights lie M samples apart), evaluated with ``points`` midpoints below
    64 fs / n, where the sines (period ~ fs / n) are resolved, and above it on ``high_points``
    log-spaced frequencies with their product averaged to cos(w (m_i - m_j)) / 2. Against the
    exact covariance of the weights (tested): white, angle-white and random-walk noise within
    1 %; the flicker of :func:`synthesize`, which starts at rest, gets the stationary limit,
    an overstatement (720,000 samples: 55 % above the exact variance at the shortest tau,
    11 % at the longest, where a ramp's term is largest). Above oadev's ``max_terms`` the
    estimate averages every s-th increment only; dbar, carried by low frequencies, hardly
    changes.
    """
    ms = np.round(np.asarray(tau_s) * fs_hz).astype(np.int64)
    big_m = (n + 1 - 2 * ms).astype(float)
    tau0 = 1.0 / fs_hz
    f_split = min(64.0 * fs_hz / n, fs_hz / 2)

    def envelope(f, weight):
        w = 2 * np.pi * f / fs_hz
        a = np.square(np.sin(np.multiply.outer(ms, w) / 2) / np.sin(w / 2))
        return a * np.sqrt(psd_model(f, fs_hz, terms) * weight), w

    f = (np.arange(points) + 0.5) * (f_split / points)
    env, w = envelope(f, f_split / points)
    u = (2 * tau0 / big_m)[:, None] * env * np.sin(np.multiply.outer(big_m, w) / 2)
    cov = u @ u.T
    if f_split < fs_hz / 2:
        f = np.geomspace(f_split, fs_hz / 2, high_points)
        weight = np.gradient(f)
        weight[[0, -1]] /= 2
        env, w = envelope(f, weight)
        env *= (np.sqrt(2) * tau0 / big_m)[:, None]
        mw = np.multiply.outer(ms, w)
        uc, us = env * np.cos(mw), env * np.sin(mw)
        cov += uc @ uc.T + us @ us.T
    return cov


def _time_domain_replicas(tau_s, n, fs_hz, terms, replicas, rng):
    """ADEV curves of ``replicas`` records synthesised from ``terms`` (the reference)."""
    return [oadev(synthesize(n, fs_hz, terms, rng), fs_hz, tau_s)[1] for _ in range(replicas)]


def fit_noise_terms(a: dict, n: int, fs_hz: float, terms: str = "NBK", replicas: int = 1000,
                    seed: int = 0, min_edf: float = 10.0, ci: float = 0.95,
                    domain: str = "avar") -> dict:
    """Joint fit of the IEEE 952 Allan-variance model to the whole curve::

        AVAR(tau) = 3 Q^2 / tau^2 + N^2 / tau + (2 ln 2 / pi) B^2 + K^2 tau / 3 + R^2 tau^2 / 2

    Non-negative least squares on relative residuals (every tau weighs alike) over the taus
    with at least ``min_edf`` degrees of freedom, with the ``terms`` named (the others are
    0; Q and R only where their slope region is seen, see :func:`fit_terms_for`). Unlike
    reading each slope line alone, the fit does not charge one term with its neighbours'
    share.

    Interval (``ci``, central): parametric bootstrap from the fitted terms, each replica
    fitted the same way; the spread of their estimates is the estimator's own scatter,
    overlapping-tau correlations included (which a least-squares covariance would ignore).
    ``domain='avar'`` draws the replicas' AVAR curves from the estimator's distribution
    (:func:`avar_draws`: Greenhall EDF per tau, correlations from the model's PSD), so
    ``replicas`` costs milliseconds; ``domain='time'`` synthesises ``replicas`` records of
    the same length (:func:`synthesize`) and computes their ADEV (exact, ~0.3 s each for
    720,000 samples; the reference the AVAR-domain draws are checked against).

    A fitted ramp R's share of each AVAR is deterministic: the draws scatter only the noise's
    share, and add R dbar_m with dbar_m drawn as :func:`mean_increment_covariance` gives
    (``benchmarks/allan_coverage.py`` compares both domains on records with known terms).
    """
    ok = a["edf"] >= min_edf
    t = a["tau_s"][ok]
    mid = _fit(t, a["adev_dps"][ok], terms)
    rng = np.random.default_rng(seed)
    if replicas == 0:
        curves = []
    elif domain == "time":
        curves = _time_domain_replicas(t, n, fs_hz, mid, replicas, rng)
    elif domain == "avar":
        model = np.column_stack([BASIS[k](t) for k in "QNBKR"]) @ np.array(
            [(mid[k] * TO_SI[k]) ** 2 for k in "QNBKR"])
        ramp = BASIS["R"](t) * (mid["R"] * TO_SI["R"]) ** 2
        # The noise's share scatters as chi^2 (with the data's EDF, which reads a ramp's region
        # as random walk, the fewest degrees of freedom); a ramp's is fixed but for its cross term.
        draws = avar_draws(model - ramp, a["edf"][ok], avar_correlation(t, n, fs_hz, mid), replicas,
                           rng)
        if mid["R"] > 0:
            cross = normal_draws(mean_increment_covariance(t, n, fs_hz, mid), replicas, rng)
            # Drawn apart from the chi^2 share (uncorrelated, not independent), the sum can in
            # rare draws fall below zero: floored, not at 0, so that its fit weight stays sane.
            draws = np.maximum(draws + ramp + mid["R"] * TO_SI["R"] * cross, 1e-3 * model)
        curves = np.sqrt(draws)
    else:
        raise ValueError(f"bootstrap domain '{domain}': expected 'avar' or 'time'")
    boot = [_fit(t, dev, terms) for dev in curves]
    pct = [(1 - ci) / 2 * 100, (1 + ci) / 2 * 100]
    out = {}
    for k in "QNBKR":
        if k not in terms:  # held at zero: no slope region of its own in this record
            out[k] = {"value": 0.0, "lo": np.nan, "hi": np.nan, "unit": UNITS[k], "fitted": False}
            continue
        # Basic bootstrap interval [2 est - P_hi, 2 est - P_lo], floored at zero and widened
        # to hold the estimate (a fit that is biased for this model shows as a wide side).
        p_lo, p_hi = np.percentile([r[k] for r in boot], pct) if boot else (np.nan, np.nan)
        out[k] = {"value": mid[k], "lo": float(max(0.0, min(2 * mid[k] - p_hi, mid[k]))),
                  "hi": float(max(2 * mid[k] - p_lo, mid[k])), "unit": UNITS[k], "fitted": True}
    return out


def fit_terms_for(reading: dict) -> str:
    """Terms for the joint fit: N, B, K always; Q and R where the graphical reading found
    their slope region (a term with no visible region is not identifiable)."""
    return "".join(k for k in "QNBKR" if k in "NBK" or np.isfinite(reading[k]["value"]))
