"""Several records of one sensor (nights of static logs of one IMU): one wavelet variance and
one Allan variance pooled over them, whether the records agree, and how far their means
spread beyond the in-run noise (the turn-on bias repeatability, :func:`bias_repeatability`).

Concatenating the records would put a step at every seam into the coefficients that straddle
it; pooling averages each record's own estimate, weighted by how many terms it has. At scale
j, record i has M_ij Haar coefficients (no boundary) and wavelet variance nu_ij::

    nu_j = sum_i M_ij nu_ij / sum_i M_ij

the WV of the records taken as one sample of coefficients. The records being independent,
the pooled estimate's degrees of freedom are the sum of theirs: with eta_ij = M_ij / 2^j
(the interval's, :func:`gyroakf.noise.wavelet.haar_wv`), var(nu_ij) = 2 nu_j^2 / eta_ij and
the weights M_ij give var(nu_j) = 2 nu_j^2 / sum_i eta_ij, so the pooled interval is the
chi-square one with eta_j = sum_i M_ij / 2^j. The overlapping Allan variance is pooled alike,
weighted by its number of terms N_i - 2m, and its Greenhall EDFs add.

Agreement (:func:`agreement`): under the hypothesis that every record is the same process,
k_ij = eta_ij nu_ij / nu_j is chi-square with eta_ij degrees of freedom, and the homogeneity
of k variances with known degrees of freedom is Bartlett's test::

    T_j = [E_j ln(nu_j) - sum_i eta_ij ln(nu_ij)] / C_j,   E_j = sum_i eta_ij,
    C_j = 1 + (sum_i 1 / eta_ij - 1 / E_j) / (3 (k_j - 1))

(nu_j here the eta-weighted mean, which is the M-weighted one: eta_ij is M_ij / 2^j), which is
chi-square on k_j - 1 degrees of freedom. The eta_ij are those of the chi-square intervals,
``wv``'s "eta3": for white noise the Haar WV's equivalent degrees of freedom are 3 M_j / 2^j
(the wavelet filter's autocorrelation sums to 2^j / 3), about three times more, so the test
with eta3 is conservative (p too large where white noise dominates). :func:`agreement` takes
the degrees of freedom as an argument; :func:`replica_edf` gives them from records
resimulated from the pooled model, EDF_ij = 2 mean(nu)^2 / var(nu). Overall: the scales'
statistics are correlated (neighbouring scales share coefficients), so the overall p-value is
Holm-Bonferroni's smallest adjusted p, min_j (J p_(j)), valid under any dependence.
"""

from __future__ import annotations

import numpy as np

from gyroakf.common import chisquare


def as_records(y) -> list[np.ndarray]:
    """One sensor's samples as its list of records, each a float array: a list of records as
    given, one array as a list of one.

    Examples
    --------
    >>> import numpy as np
    >>> [r.size for r in as_records([np.zeros(3), [1, 2]])], len(as_records(np.zeros(4)))
    ([3, 2], 1)
    """
    return [np.asarray(r, dtype=float) for r in y] if isinstance(y, list) else [np.asarray(y, dtype=float)]


def as_input(y) -> np.ndarray | list[np.ndarray]:
    """One sensor's samples as the functions of one axis take them: several records as a list
    of float arrays, one record (an array, or a list of one) as its array.

    Examples
    --------
    >>> import numpy as np
    >>> type(as_input([np.zeros(3)])).__name__, len(as_input([np.zeros(3), np.zeros(2)]))
    ('ndarray', 2)
    """
    ys = as_records(y)
    return ys if len(ys) > 1 else ys[0]


def pool_wv(wvs: list[dict]) -> dict:
    """Pooled Haar WV of several records (each :func:`gyroakf.noise.wavelet.haar_wv` or its
    robust version, one alpha): at each scale any record has, nu_j = sum_i M_ij nu_ij / sum_i M_ij
    over the records that have it, with the chi-square interval of eta_j = max(sum_i
    eta_ij, 1). Returns the keys of a WV (level, tau, wv, lo, hi, n_coef, eta, alpha) and
    ``records``: the per-record wv, n_coef and eta (k x J arrays, NaN / 0 where a record is
    too short for the scale).

    Examples
    --------
    Two records whose WV at one scale are 1 (3 coefficients) and 2 (1 coefficient):

    >>> import numpy as np
    >>> one = {"level": np.array([1]), "tau": np.array([2]), "wv": np.array([1.0]),
    ...        "n_coef": np.array([3]), "eta": np.array([1.5]), "alpha": 0.05}
    >>> two = {**one, "wv": np.array([2.0]), "n_coef": np.array([1]), "eta": np.array([1.0])}
    >>> pool_wv([one, two])["wv"].tolist()
    [1.25]
    """
    alpha = wvs[0]["alpha"]
    levels = np.unique(np.concatenate([w["level"] for w in wvs]))
    k, j = len(wvs), levels.size
    nu, m, eta = np.full((k, j), np.nan), np.zeros((k, j)), np.zeros((k, j))
    for i, w in enumerate(wvs):
        at = np.searchsorted(levels, w["level"])
        nu[i, at], m[i, at], eta[i, at] = w["wv"], w["n_coef"], w["eta"]
    total = m.sum(axis=0)
    pooled = np.nansum(m * np.nan_to_num(nu), axis=0) / total
    e = np.maximum(eta.sum(axis=0), 1.0)
    return {"level": levels, "tau": 2**levels, "wv": pooled,
            "lo": e * pooled / chisquare.quantile(1.0 - alpha / 2.0, e),
            "hi": e * pooled / chisquare.quantile(alpha / 2.0, e),
            "n_coef": total.astype(np.int64), "eta": e, "alpha": alpha,
            "records": {"wv": nu, "n_coef": m, "eta": eta}}


def record_wv(pooled: dict, i: int) -> dict:
    """Record i's own WV out of a :func:`pool_wv` result, at the scales it has."""
    rec = pooled["records"]
    ok = np.isfinite(rec["wv"][i])
    nu, eta, a = rec["wv"][i][ok], rec["eta"][i][ok], pooled["alpha"]
    return {"level": pooled["level"][ok], "tau": pooled["tau"][ok], "wv": nu,
            "lo": eta * nu / chisquare.quantile(1.0 - a / 2.0, eta),
            "hi": eta * nu / chisquare.quantile(a / 2.0, eta),
            "n_coef": rec["n_coef"][i][ok].astype(np.int64), "eta": eta, "alpha": a}


def pool_adev(adevs: list[dict], ns: list[int], fs_hz: float, ci: float = 0.683) -> dict:
    """Pooled overlapping ADEV of several records (each :func:`gyroakf.noise.allan.adev` of
    n_i rate samples, taus from one grid): AVAR(tau) = sum_i T_i AVAR_i / sum_i T_i over the
    records that have the tau, T_i = n_i + 1 - 2m its terms; the EDFs added and the interval
    :func:`gyroakf.noise.allan.deviation_interval` at ``ci``; alpha (the noise type) that of
    the record with most terms at each tau."""
    from .allan import deviation_interval

    taus = np.unique(np.concatenate([a["tau_s"] for a in adevs]))
    k = len(adevs)
    avar, terms, edf = np.zeros((k, taus.size)), np.zeros((k, taus.size)), np.zeros((k, taus.size))
    alpha = np.zeros((k, taus.size), dtype=int)
    for i, (a, n) in enumerate(zip(adevs, ns, strict=True)):
        t = np.asarray(a["tau_s"])
        at = np.searchsorted(taus, t)
        m = np.rint(t * fs_hz).astype(np.int64)
        avar[i, at] = np.asarray(a["adev_dps"]) ** 2
        terms[i, at] = n + 1 - 2 * m
        edf[i, at], alpha[i, at] = a["edf"], a["alpha"]
    pooled = np.sqrt((terms * avar).sum(axis=0) / terms.sum(axis=0))
    e = edf.sum(axis=0)
    lo, hi = deviation_interval(pooled, e, ci)
    return {"tau_s": taus, "adev_dps": pooled, "lo_dps": lo, "hi_dps": hi, "edf": e,
            "alpha": alpha[np.argmax(terms, axis=0), np.arange(taus.size)]}


def replica_edf(replicated: list[dict]) -> np.ndarray:
    """Equivalent degrees of freedom of each record's WV at each scale, 2 mean(nu)^2 /
    var(nu) over pooled WVs (:func:`pool_wv`) of records resimulated from one model
    (k x J; NaN where a record lacks the scale)."""
    nu = np.array([r["records"]["wv"] for r in replicated])
    with np.errstate(invalid="ignore", divide="ignore"):
        return 2.0 * np.nanmean(nu, axis=0) ** 2 / np.nanvar(nu, axis=0, ddof=1)


def agreement(pooled: dict, edf: np.ndarray | None = None, names=None, level: float = 0.01) -> dict:
    """Whether the records of :func:`pool_wv` show one process (Bartlett's homogeneity test
    per scale, module docstring). ``edf`` the records' degrees of freedom per scale (k x J;
    default the intervals' eta); ``level`` the test's level for the verdicts. Returns
    ``scales``: rows scale, tau (samples), records, statistic, dof, p_value, and per record
    record_<name>_wv, record_<name>_ratio (its WV over the pooled one), record_<name>_lo,
    record_<name>_hi (its chi-square interval, ``pooled['alpha']``); ``overall``: p_value
    (Holm-Bonferroni), scales tested, the scales that disagree at ``level`` after the
    adjustment, and agree (bool)."""
    from scipy.special import chdtrc as chi2_sf  # chdtrc(dof, t) = P(chi2_dof > t)

    rec = pooled["records"]
    nu, eta = rec["wv"], np.asarray(rec["eta"] if edf is None else edf, dtype=float)
    k, j = nu.shape
    names = [str(i) for i in range(k)] if names is None else [str(x) for x in names]
    a = pooled["alpha"]
    rows, pvals = [], []
    for s in range(j):
        ok = np.isfinite(nu[:, s]) & (nu[:, s] > 0) & np.isfinite(eta[:, s]) & (eta[:, s] > 0)
        row = {"scale": int(pooled["level"][s]), "tau": int(pooled["tau"][s]), "records": int(ok.sum())}
        if ok.sum() >= 2:
            e, v = eta[ok, s], nu[ok, s]
            big = e.sum()
            mean = float((e * v).sum() / big)
            c = 1.0 + ((1.0 / e).sum() - 1.0 / big) / (3.0 * (e.size - 1))
            t = float((big * np.log(mean) - (e * np.log(v)).sum()) / c)
            p = float(chi2_sf(e.size - 1, t))
            row |= {"statistic": t, "dof": e.size - 1, "p_value": p}
            pvals.append(p)
        else:
            row |= {"statistic": np.nan, "dof": 0, "p_value": np.nan}
        for i, name in enumerate(names):
            v, e = nu[i, s], eta[i, s]
            lo, hi = ((e * v / chisquare.quantile(1.0 - a / 2.0, e), e * v / chisquare.quantile(a / 2.0, e))
                      if e > 0 else (np.nan, np.nan))
            row |= {f"record_{name}_wv": v, f"record_{name}_ratio": v / pooled["wv"][s],
                    f"record_{name}_lo": lo, f"record_{name}_hi": hi}
        rows.append(row)
    adjusted = holm(pvals)
    tested = [r for r in rows if np.isfinite(r["p_value"])]
    for r, q in zip(tested, adjusted, strict=True):
        r["p_adjusted"] = float(q)
    for r in rows:
        r.setdefault("p_adjusted", np.nan)
    bad = [r["scale"] for r in tested if r["p_adjusted"] < level]
    overall = float(adjusted.min()) if adjusted.size else np.nan
    return {"scales": rows, "overall": {"p_value": overall, "scales_tested": len(tested),
                                        "disagreeing_scales": bad, "agree": not bad, "level": level}}


def holm(p) -> np.ndarray:
    """Holm's step-down adjusted p-values, valid under any dependence between the tests: the
    i-th smallest of the J finite ones becomes max_{j <= i} min(1, (J - j + 1) p_(j)), in the
    given order; a NaN (no test) stays NaN and is not counted in J.

    Examples
    --------
    >>> holm([0.01, 0.04, float("nan"), 0.03]).tolist()
    [0.03, 0.06, nan, 0.06]
    """
    p = np.asarray(p, dtype=float)
    adjusted = np.full(p.shape, np.nan)
    tested = np.flatnonzero(np.isfinite(p))
    order = tested[np.argsort(p[tested])]
    adjusted[order] = np.minimum(1.0, np.maximum.accumulate((order.size - np.arange(order.size)) * p[order]))
    return adjusted


def mean_variance(processes, n: int, fs_hz: float) -> float:
    """Variance of the mean of n samples of a sum of independent processes, each as
    :func:`gyroakf.noise.gmwm.natural` gives it (process, parameter, value), each started as
    :func:`gyroakf.noise.gmwm.simulate` starts it: what the in-run noise alone gives a record's
    mean, its turn-on state included::

        WN sigma2:        sigma2 / n
        QN q2:            2 q2 / n^2                     (the sum of e_t - e_{t-1} telescopes)
        RW gamma2:        gamma2 (n + 1)(2n + 1) / (6n)  (from 0: sum_k (n - k) e_k / n)
        GM sigma2, tau:   sigma2 [n + 2 sum_{k=1}^{n-1} (n - k) phi^k] / n^2,
                          phi = exp(-1 / (fs tau)), stationary at turn-on (the level a GM
                          of tau >> T holds through a record is in-run noise)
        DR omega:         0                              (a ramp from turn-on: its mean
                                                          omega (n - 1) / 2 is fixed by n)

    Examples
    --------
    >>> mean_variance([("WN", "sigma2", 4.0), ("RW", "gamma2", 0.0)], 100, 100.0)
    0.04
    """
    by_process: dict[str, dict] = {}
    for process, parameter, value in processes:
        by_process.setdefault(process, {})[parameter] = float(value)
    var = 0.0
    for process, v in by_process.items():
        if process == "WN":
            var += v["sigma2"] / n
        elif process == "QN":
            var += 2.0 * v["q2"] / n**2
        elif process == "RW":
            var += v["gamma2"] * (n + 1) * (2 * n + 1) / (6.0 * n)
        elif process.startswith("GM"):
            a, lag_sum = 1.0 / (fs_hz * v["tau_s"]), 0.0
            for k0 in range(1, n, 1 << 20):  # in blocks: a kHz night is tens of millions of lags
                k = np.arange(k0, min(n, k0 + (1 << 20)), dtype=float)
                lag_sum += float(np.sum((n - k) * np.exp(-a * k)))
            var += v["sigma2"] * (n + 2.0 * lag_sum) / n**2
        elif process != "DR":
            raise ValueError(f"no mean variance for process {process!r}")
    return var


def bias_repeatability(means, in_run_var, level: float = 0.95) -> dict:
    """Turn-on bias repeatability of records of one sensor: how far their means m_i spread
    beyond what the in-run noise alone gives a mean over each record.

    ``in_run_var`` v_i is that noise's share, the variance of a record's mean under the in-run
    model (:func:`mean_variance`). With w_i = 1 / v_i, Cochran's::

        Q = sum_i w_i (m_i - m_w)^2,   m_w = sum_i w_i m_i / sum_i w_i

    is chi-square on k - 1 degrees of freedom when the records differ by in-run noise only
    (``p_value``). The variance between turn-ons, tau^2, is DerSimonian and Laird's moment
    estimate::

        tau^2 = max(0, (Q - (k - 1)) / (S1 - S2 / S1)),   S1 = sum w_i, S2 = sum w_i^2

    and its ``level`` interval the Q-profile (Viechtbauer 2007): the tau^2 at which
    Q(tau^2) = sum_i (m_i - m(tau^2))^2 / (v_i + tau^2), which falls as tau^2 grows, meets
    the chi-square quantiles: the lower bound is 0 where Q(0) is already below its quantile,
    and where Q(0) is below the upper one too the interval is empty (the means lie closer
    than the in-run noise predicts; lo and hi NaN). Returns records, mean (m_w), sd (the
    means' sample standard deviation), statistic (Q), dof, p_value, repeatability (tau), lo,
    hi (tau's interval), in the means' unit. The v_i are taken as known: they come from a
    fitted model, so the p-value is somewhat small and the interval narrow.

    Examples
    --------
    Means that spread less than the in-run noise predicts leave no turn-on term:

    >>> r = bias_repeatability([0.5, -0.5, 0.5, -0.5], [1.0, 1.0, 1.0, 1.0])
    >>> r["statistic"], r["dof"], r["repeatability"], r["lo"]
    (1.0, 3, 0.0, 0.0)
    """
    from scipy.special import chdtrc as chi2_sf  # chdtrc(dof, t) = P(chi2_dof > t)

    m, v = np.asarray(means, dtype=float), np.asarray(in_run_var, dtype=float)
    k = m.size
    if k < 2 or m.shape != v.shape or not (np.isfinite(m).all() and np.isfinite(v).all() and (v > 0).all()):
        raise ValueError(f"the bias repeatability needs two or more finite means, each with a positive "
                         f"in-run variance (means {m.tolist()}, variances {v.tolist()})")

    def q_of(tau2):
        w = 1.0 / (v + tau2)
        return float(np.sum(w * (m - np.sum(w * m) / np.sum(w)) ** 2))

    q, w = q_of(0.0), 1.0 / v
    s1, s2 = w.sum(), (w**2).sum()
    tau2 = max(0.0, (q - (k - 1)) / (s1 - s2 / s1))

    def solve(target):
        if q <= target:
            return 0.0
        lo, hi = 0.0, max(tau2, float(v.max()), float(np.var(m)))
        while q_of(hi) > target:
            hi *= 4.0
        for _ in range(200):  # bisection: Q is monotone in tau^2
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if q_of(mid) > target else (lo, mid)
            if hi - lo <= 1e-12 * hi:
                break
        return 0.5 * (lo + hi)

    a = 1.0 - level
    lo2, hi2 = (solve(float(chisquare.quantile(p, k - 1))) for p in (1.0 - a / 2.0, a / 2.0))
    if hi2 == 0.0:  # Q(0) below both quantiles: no tau^2 >= 0 fits (Viechtbauer's null set)
        lo2 = hi2 = np.nan
    return {"records": k, "mean": float(np.sum(w * m) / s1), "sd": float(np.std(m, ddof=1)), "statistic": q,
            "dof": k - 1, "p_value": float(chi2_sf(k - 1, q)), "repeatability": float(np.sqrt(tau2)),
            "lo": float(np.sqrt(lo2)), "hi": float(np.sqrt(hi2))}
