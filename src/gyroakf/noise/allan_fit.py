"""The joint fit of the IEEE 952 Allan-variance model to a whole ADEV curve, with bootstrap
intervals::

    AVAR(tau) = 3 Q^2 / tau^2 + N^2 / tau + (2 ln 2 / pi) B^2 + K^2 tau / 3 + R^2 tau^2 / 2

The replicas are drawn in the AVAR domain (Greenhall EDF per tau, correlations from the
model's PSD) or synthesised in time from the fitted terms.
"""

from __future__ import annotations

import math

import numpy as np

from gyroakf.common import chisquare
from gyroakf.common.jit import numba
from gyroakf.common.units import FLICKER_AVAR

from .allan import oadev
from .ieee952 import TO_SI, UNITS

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
    from gyroakf.io.simulate import flicker_noise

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
    out = _response(np.atleast_1d(m).ravel(), np.atleast_1d(w2).ravel(), np.square(np.sin(w2)).ravel())
    return out.reshape(m.shape + w2.shape)


@numba.njit(cache=True, nogil=True, parallel=True)
def _response(m, w2, sin2):
    # compiled: the AVAR correlations evaluate it at ~10^7 (m, f) pairs for a long record
    out = np.empty((m.size, w2.size))
    for i in numba.prange(m.size):
        scale = 2.0 / (m[i] * m[i])
        for j in range(w2.size):
            s = math.sin(m[i] * w2[j])
            s *= s
            out[i, j] = scale * s * s / sin2[j]
    return out


@numba.njit(cache=True, nogil=True, parallel=True, fastmath={"reassoc"})
def _gram(g):
    # g g': compiled rather than BLAS, whose threads, spinning on a busy machine, took 8 s of
    # wall for what one thread does in 1 s (measured, two cores shared with other jobs)
    k = g.shape[0]
    out = np.empty((k, k))
    for i in numba.prange(k):
        for j in range(i + 1):
            a, b = g[i], g[j]
            s = 0.0
            for f in range(g.shape[1]):
                s += a[f] * b[f]
            out[i, j] = s
            out[j, i] = s
    return out


def avar_correlation(tau_s: np.ndarray, n: int, fs_hz: float, terms: dict,
                     block: int = 1 << 14) -> np.ndarray:
    """Correlation of the overlapping AVAR estimates at ``tau_s`` for Gaussian noise with
    the PSD of :func:`psd_model` (long-record limit, Isserlis' theorem and Parseval)::

        Cov(AVAR_i, AVAR_j) = 2 min(M_i, M_j) / (M_i M_j) sum_d C_ij(d)^2
                            = 2 min(M_i, M_j) / (M_i M_j) int S^2 |H_i|^2 |H_j|^2 df

    with C_ij the cross-covariance of the two Allan-increment sequences and M_i = N - 2 m_i
    their lengths (N = n + 1 angle samples). The integral is the Riemann sum on the uniform
    grid of L = 4 (m_max + 1) frequencies, which is the lag sum exactly because C_ij
    vanishes beyond 2 (m_i + m_j) lags (for Q, N and K; flicker's slowly decaying tail is
    folded back, which moves a correlation by about 1e-4 from one L to another). No FFT is
    taken, so L need not be a power of two (the next one is up to twice the work).
    Neighbouring taus share most of their data, hence correlations near 1; ignoring them (a
    least-squares covariance) would make the intervals too narrow.
    """
    ms = np.round(np.asarray(tau_s) * fs_hz).astype(np.int64)
    size = 4 * (int(ms.max()) + 1)
    f = (np.arange(1, size // 2 + 1)) * fs_hz / size  # 0 < f <= fs/2; f = 0 carries no weight
    gram = np.zeros((ms.size, ms.size))
    for start in range(0, f.size, block):
        fb = f[start:start + block]
        gram += _gram(psd_model(fb, fs_hz, terms) * allan_response(fb, fs_hz, ms))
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
    0; Q and R only where their slope region is seen, see :func:`gyroakf.noise.ieee952.fit_terms_for`). Unlike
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
