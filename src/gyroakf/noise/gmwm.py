"""Generalized Method of Wavelet Moments (Guerrier, Skaloud, Stebler, Victoria-Feser, JASA
2013): the parameters theta of a sum of processes (WN, QN, RW, DR and one or more GM) are
those whose closed-form Haar WV (:mod:`gyroakf.noise.wavelet`) is nearest the empirical one::

    theta_hat = argmin (nu_hat - nu(theta))' Omega (nu_hat - nu(theta))

``weights="fast"``: Omega = diag(1 / s_j^2), s_j the half width of the WV's (1 - alpha)
interval over z_{1-alpha/2} (the ``gmwm`` package's "fast" diagonal weights); ``"bootstrap"``:
Omega = V^-1, V the covariance of the WV over records resimulated from the fast fit (two-step).

The search runs on transformed parameters (log of each variance, log omega^2 for the drift,
logit phi for each GM, phi = exp(-1 / (fs tau_s))), from a guess read off the WV and
randomly perturbed copies of it (the objective has local minima); GMs are ordered by
correlation time. Model selection (:func:`select`) ranks candidate sums by the wavelet
variance information criterion of ``gmwm``/``simts``, the objective plus its optimism::

    WVIC = Q(theta_hat) + 2 tr(Omega A dtheta/dnu_hat V),   dtheta/dnu_hat = (A' Omega A)^+ A' Omega

A = dnu/dtheta at the fit, V the WV's covariance; this uses the Gauss-Newton form of
dtheta/dnu_hat (gmwm's D term, the residuals' curvature, dropped). With the fast weights and
V = Omega^-1 the optimism is twice the number of parameters the WV resolves (rank of A).

Intervals (:func:`bootstrap`): percentiles of the estimates on records resimulated from the
fitted model (parametric bootstrap), each refitted as the data were.
"""

from __future__ import annotations

import itertools
import re

import numpy as np

from gyroakf.common.jit import numba

from . import gmwm_nested, gmwm_search, records, robust_wv, wavelet

BASIC = ("WN", "QN", "RW", "DR")
ORDER = ("WN", "QN", "GM", "RW", "DR")  # how a model's name lists its processes
PARAMETERS = {"WN": ("sigma2",), "QN": ("q2",), "RW": ("gamma2",), "DR": ("omega",),
              "GM": ("sigma2", "tau_s")}


def parse_model(spec: str) -> tuple[str, ...]:
    """'WN+GM+RW', '2GM+WN' or 'WN+GM+GM' -> processes in :data:`ORDER` (GM repeated).
    Raises ValueError naming what is not a process."""
    out = []
    for part in re.split(r"\s*\+\s*", spec.strip().upper()):
        m = re.fullmatch(r"(\d*)\s*\*?\s*(WN|QN|RW|DR|GM|AR1)", part)
        if not m:
            raise ValueError(f"'{part}' in noise model '{spec}' is not one of WN, QN, RW, DR, GM")
        name = "GM" if m.group(2) == "AR1" else m.group(2)
        count = int(m.group(1) or 1)
        if name != "GM" and (count > 1 or name in out):
            raise ValueError(f"noise model '{spec}' has {name} more than once (only GM may repeat)")
        out += [name] * count
    return tuple(sorted(out, key=ORDER.index))


def model_name(model) -> str:
    """The canonical name of a model, e.g. 'WN+GM+GM+RW'."""
    return "+".join(sorted(model, key=ORDER.index))


def candidates(max_gm: int = 3, always: tuple[str, ...] = ("WN",)) -> list[tuple[str, ...]]:
    """Every sum of WN, QN, RW, DR with 0 .. max_gm GMs that contains the processes
    ``always`` (default: white noise, which every gyro has): 8 x 4 = 32 models by default."""
    free = [p for p in BASIC if p not in always]
    out = []
    for k in range(len(free) + 1):
        for basic in itertools.combinations(free, k):
            for n_gm in range(max_gm + 1):
                model = tuple(sorted((*always, *basic, *["GM"] * n_gm), key=ORDER.index))
                if model:
                    out.append(model)
    return out


def _split(model, x):
    i = 0
    for p in model:
        n = 2 if p == "GM" else 1
        yield p, x[i:i + n]
        i += n


def _gm_a(logit_phi):
    """a = -log(phi) with phi = 1 / (1 + exp(-x)): log1p(exp(-x)), exact for phi near 1."""
    return np.logaddexp(0.0, -logit_phi)


def _evaluate(model, x, tau, step: float = 1e-6):
    return gmwm_search.wv_and_jacobian(gmwm_search.kinds_of(model), np.asarray(x, float),
                                       np.asarray(tau, float), step)


def components(model, x: np.ndarray, tau) -> list[np.ndarray]:
    """The Haar WV of each process of ``model`` at transformed parameters ``x`` (held within
    +-200, e^200 = 7e86: a search's wild step stays finite)."""
    return list(_evaluate(model, x, tau)[0])


def model_wv(model, x: np.ndarray, tau) -> np.ndarray:
    """The Haar WV of the sum: the sum of its processes' (they are independent)."""
    return _evaluate(model, x, tau)[0].sum(axis=0)


def model_adev(model, x: np.ndarray, tau_s, fs_hz: float) -> np.ndarray:
    """The overlapping ADEV the model implies at averaging times ``tau_s`` (m = tau fs samples),
    in the units of the rate: the Haar WV at scale 2m is half the Allan variance at m
    (:mod:`gyroakf.noise.wavelet`), so::

        AVAR(m) = 2 nu^2(tau = 2m)

    Examples
    --------
    White noise of variance sigma2 per sample has AVAR(m) = sigma2 / m:

    >>> import numpy as np
    >>> x = np.array([np.log(0.04)])
    >>> model_adev(("WN",), x, np.array([0.01, 1.0]), 100.0).round(4).tolist()
    [0.2, 0.02]
    """
    return np.sqrt(2.0 * model_wv(model, x, 2.0 * np.asarray(tau_s, float) * fs_hz))


def natural(model, x: np.ndarray, fs_hz: float) -> list[tuple[str, str, float]]:
    """(process, parameter, value) in the units of :data:`gyroakf.noise.wavelet.UNITS`; GMs named
    GM1, GM2, ... in the order of ``model`` (the fits keep them by correlation time)."""
    rows, k = [], 0
    for p, v in _split(model, x):
        if p == "GM":
            k += 1
            rows += [(f"GM{k}", "sigma2", float(np.exp(v[0]))),
                     (f"GM{k}", "tau_s", float(1.0 / (fs_hz * _gm_a(v[1]))))]
        elif p == "DR":
            rows.append((p, "omega", float(np.exp(0.5 * v[0]))))
        else:
            rows.append((p, PARAMETERS[p][0], float(np.exp(v[0]))))
    return rows


def _sort_gms(model, x):
    """Order the GMs (a contiguous block in a model sorted by :data:`ORDER`) by correlation
    time, shortest first (largest a, smallest logit phi): one labelling per fit."""
    x = np.array(x, dtype=float)
    first = sum(2 if p == "GM" else 1 for p in model[:model.index("GM")]) if "GM" in model else 0
    gms = x[first:first + 2 * model.count("GM")].reshape(-1, 2)
    x[first:first + gms.size] = gms[np.argsort(gms[:, 1])].ravel()
    return x


def guess(model, wv: dict) -> np.ndarray:
    """A starting point read off the WV: white noise from the first scale (nu = sigma2 / 2),
    quantisation a tenth of what the first scale allows, random walk and drift from the last
    scale, GMs with correlation times spread over the scales (tau_gm = tau_j / 2) and
    variances of the WV there (a GM's WV peaks near 0.3 of its variance)."""
    tau, nu = np.asarray(wv["tau"], float), np.asarray(wv["wv"], float)
    n_gm = model.count("GM")
    gm_levels = np.linspace(2, max(2, tau.size - 3), n_gm + 2)[1:-1] if n_gm else []
    gms = iter(np.clip(np.round(gm_levels).astype(int), 0, tau.size - 1))
    x = []
    for p in model:
        if p == "WN":
            x.append(np.log(tau[0] * nu[0]))
        elif p == "QN":
            x.append(np.log(0.1 * nu[0] * tau[0] ** 2 / 6.0))
        elif p == "RW":
            x.append(np.log(0.5 * 12.0 * nu[-1] / tau[-1]))
        elif p == "DR":
            x.append(np.log(0.1 * 16.0 * nu[-1] / tau[-1] ** 2))
        else:
            j = next(gms)
            a = 2.0 / tau[j]
            x += [np.log(3.0 * nu[j]), -np.log(np.expm1(a))]  # logit phi for phi = exp(-a)
    return np.array(x, dtype=float)


def _phi_mask(model) -> np.ndarray:
    """True at each GM's logit phi in the transformed parameters."""
    return np.array([k == 1 for p in model for k in range(2 if p == "GM" else 1)])


def fast_weights(wv: dict) -> np.ndarray:
    """The WV's standard errors s_j from its intervals: (hi - lo) / (2 z_{1-alpha/2})."""
    from scipy.special import ndtri

    return (np.asarray(wv["hi"]) - np.asarray(wv["lo"])) / (2.0 * ndtri(1.0 - wv["alpha"] / 2.0))


def _whitener(wv: dict, cov: np.ndarray | None) -> np.ndarray:
    """L' with L L' = Omega, so that the objective is |L' (nu_hat - nu)|^2."""
    if cov is None:
        return np.diag(1.0 / fast_weights(wv))
    scale = np.sqrt(np.diag(cov))
    corr = cov / np.outer(scale, scale) + 1e-9 * np.eye(scale.size)  # a ridge: V is estimated
    chol = np.linalg.cholesky(np.linalg.inv(corr))
    return np.ascontiguousarray((chol / scale[:, None]).T)  # C, as the diagonal: one compile per layout


def fit(wv: dict, model, starts: int = 6, seed: int = 0, cov: np.ndarray | None = None,
        x0: np.ndarray | None = None) -> dict:
    """GMWM fit of ``model`` (processes, :func:`parse_model`) to a WV (:func:`wavelet.haar_wv`). ``cov``
    the WV's covariance for Omega = V^-1 (None: the fast diagonal weights). ``starts`` points: the guess
    and perturbed copies of it (normal, sd 1.5 in the transformed parameters), and ``x0`` when given; from
    each a compiled bounded Levenberg-Marquardt search with the analytic Jacobian, the least objective
    kept. Returns x (transformed), objective, model, whitening."""
    model = tuple(sorted(model, key=ORDER.index))
    tau, nu = np.asarray(wv["tau"], float), np.asarray(wv["wv"], float)
    white = _whitener(wv, cov)
    kinds = gmwm_search.kinds_of(model)
    base = guess(model, wv)
    rng = np.random.default_rng(seed)
    points = [base] + [base + rng.normal(0.0, 1.5, base.size) for _ in range(max(0, starts - 1))]
    if x0 is not None:
        points.append(np.asarray(x0, float))
    # Bounds 40 e-folds either side of the guess (a variance 4e-18 of it is no process) and
    # logit phi in [-10, 30] (tau from 1e-4 to 1e13 samples): a collapsing process stops there
    # instead of drifting to -inf, which took most of the search's time.
    lo, hi = base - 40.0, base + 40.0
    is_phi = _phi_mask(model)
    lo[is_phi], hi[is_phi] = -10.0, 30.0
    best = None
    for p0 in points:
        x, cost = gmwm_search.levenberg_marquardt(kinds, p0, lo, hi, tau, nu, white, 1e-6, 50 * base.size)
        if best is None or cost < best[1]:
            best = (x, cost)
    return {"model": model, "x": _sort_gms(model, best[0]), "objective": float(2.0 * best[1]), "white": white}


def jacobian(model, x: np.ndarray, tau, step: float = 1e-6) -> np.ndarray:
    """A = d nu / d x (J x p). Each log-variance's column is its process' WV (nu is linear in
    the variance); a GM's logit phi column by central differences of that process alone."""
    return _evaluate(model, x, tau, step)[1]


def _hat(fitted: dict, wv: dict) -> np.ndarray:
    """The fit's hat matrix on the whitened WV, P = L' A (A' Omega A)^+ A' L (Omega = L L'):
    to first order the whitened residual is (I - P) times the whitened error of the WV."""
    a = jacobian(fitted["model"], fitted["x"], np.asarray(wv["tau"], float))
    w = fitted["white"]
    wa = w @ a
    return wa @ np.linalg.pinv(wa.T @ wa, rcond=1e-10) @ wa.T


def _whitened_cov(fitted: dict, wv: dict, cov: np.ndarray | None) -> np.ndarray:
    """S = L' V L, the whitened WV's covariance (V = ``cov`` or the fast weights' diagonal)."""
    w = fitted["white"]
    v = np.diag(fast_weights(wv) ** 2) if cov is None else cov
    return w @ v @ w.T


def optimism(fitted: dict, wv: dict, cov: np.ndarray | None = None) -> float:
    """2 tr(Omega A (A' Omega A)^+ A' Omega V) = 2 tr(P S) (:func:`_hat`, :func:`_whitened_cov`),
    V = ``cov`` or the fast weights' diagonal."""
    return float(2.0 * np.trace(_hat(fitted, wv) @ _whitened_cov(fitted, wv, cov)))


def delta_sd(first: dict, other: dict, wv: dict, cov: np.ndarray | None = None) -> float:
    """Standard deviation of the difference of two fits' objectives from the WV's noise alone,
    where both models hold the truth: Q_other - Q_first = r' (P_first - P_other) r to first
    order, r the whitened WV error (covariance S), so (Gaussian r)::

        sd = sqrt(2 tr(((P_first - P_other) S)^2))

    The same weights are assumed for both (those of ``first``)."""
    d = (_hat(first, wv) - _hat({**other, "white": first["white"]}, wv)) @ _whitened_cov(first, wv, cov)
    return float(np.sqrt(max(2.0 * np.trace(d @ d), 0.0)))  # >= 0 but for rounding, near P_first = P_other


def describe(fitted: dict, fs_hz: float) -> str:
    """A fit's parameters on one line, e.g. 'WN sigma2=0.0144; GM1 sigma2=0.0004, tau_s=25.6'."""
    by_process: dict[str, list[str]] = {}
    for p, k, v in natural(fitted["model"], fitted["x"], fs_hz):
        by_process.setdefault(p, []).append(f"{k}={v:.4g}")
    return "; ".join(f"{p} {', '.join(v)}" for p, v in by_process.items())


def rank(fits: dict, wv: dict, cov: np.ndarray | None = None, tie: float = 1e-4, prefer=(),
         fs_hz: float = 1.0, tie_level: float = 0.05) -> dict:
    """Rank fits ({model: :func:`fit`}) by WVIC = objective + :func:`optimism` under V = ``cov`` (None:
    the fast weights' diagonal). Near ties, candidates whose WVIC exceeds the least by at most z_(1 -
    tie_level) standard deviations of the difference (:func:`delta_sd`; a one-sided test of the difference
    at ``tie_level``), are marked ``tie``: the record cannot tell them apart. Of those, the ones with the
    most processes of ``prefer`` (what another reading of the record resolves, e.g. the IEEE 952 slopes)
    are kept; of these the least WVIC is selected, and of fits within ``tie`` (relative) of it (a process
    collapsed to nothing) the one with fewest parameters. A fit with a vanished process whose nested model
    is a candidate (:func:`gmwm_nested.nested_fits`: it may hand that model a better fit, searched on from
    the restriction) is ranked as that model: no tie, never selected. Returns ``best`` (the fit), ``table``
    rows (model, n_params, objective, optimism, wvic, delta_wvic, delta_sd, tie, values (:func:`describe`
    at ``fs_hz``), selected, nested (that model, or '')) by WVIC, and ``fits``."""
    from scipy.special import ndtri
    fits, nested = gmwm_nested.nested_fits(fits, wv["tau"], wv["wv"], fast_weights(wv),
                                           lambda m, x: fit(wv, m, 1, 0, cov, x0=x))
    rows = []
    for m, f in fits.items():
        pen = optimism(f, wv, cov)
        rows.append({"model": model_name(m), "n_params": int(f["x"].size), "objective": f["objective"],
                     "optimism": pen, "wvic": f["objective"] + pen, "fit": f})
    rows.sort(key=lambda r: r["wvic"])
    first, z = next(r for r in rows if r["fit"]["model"] not in nested), float(ndtri(1.0 - tie_level))
    for r in rows:
        r["delta_wvic"] = r["wvic"] - first["wvic"]
        r["delta_sd"] = delta_sd(first["fit"], r["fit"], wv, cov) if r is not first else 0.0
        r["tie"] = r["delta_wvic"] <= z * r["delta_sd"] and r["fit"]["model"] not in nested
    near = [r for r in rows if r["tie"]]
    most = max(sum(p in r["fit"]["model"] for p in set(prefer)) for r in near)
    near = [r for r in near if sum(p in r["fit"]["model"] for p in set(prefer)) == most]
    least = near[0]["wvic"]
    chosen = min((r for r in near if r["wvic"] <= least + tie * max(1.0, abs(least))),
                 key=lambda r: r["n_params"])
    for i, r in enumerate(rows):  # a fit equal to a smaller one (a process collapsed) is no rival
        r["tie"] = r["tie"] and not any(q["n_params"] < r["n_params"] and r["wvic"] <= q["wvic"] + tie
                                        * max(1.0, abs(q["wvic"])) for q in rows[:i + 1] + [chosen])
    if sum(r["tie"] for r in rows) == 1:
        for r in rows:
            r["tie"] = False  # a tie needs two
    table = []
    for r in rows:
        f = r.pop("fit")
        table.append({**r, "values": describe(f, fs_hz), "selected": r is chosen,
                      "nested": model_name(nested[f["model"]]) if f["model"] in nested else ""})
    return {"best": fits[parse_model(chosen["model"])], "table": table, "fits": fits}


def select(wv: dict, models=None, starts: int = 6, seed: int = 0, cov: np.ndarray | None = None,
           tie: float = 1e-4, prefer=(), fs_hz: float = 1.0, tie_level: float = 0.05) -> dict:
    """Fit every candidate (default :func:`candidates`; weights from ``cov`` as in :func:`fit`)
    and :func:`rank` them, the optimism under V = ``cov``."""
    models = candidates() if models is None else [tuple(sorted(m, key=ORDER.index)) for m in models]
    return rank({m: fit(wv, m, starts, seed, cov) for m in models}, wv, cov, tie, prefer, fs_hz, tie_level)


def missing_processes(sel: dict, wanted) -> list[dict]:
    """For each process of ``wanted`` the selected model lacks: the best-ranked candidate that has it
    (process, model, delta_wvic, delta_sd, values) -- or None as model when no candidate has it."""
    best = sel["best"]["model"]
    out = []
    for p in dict.fromkeys(wanted):
        if p in best:
            continue
        row = next((r for r in sel["table"] if p in parse_model(r["model"]) and not r["nested"]), None)
        out.append({"process": p, "model": row and row["model"],
                    "delta_wvic": row and row["delta_wvic"], "delta_sd": row and row["delta_sd"],
                    "values": row and row["values"]})
    return out


def simulate(model, x: np.ndarray, n: int, fs_hz: float, rng: np.random.Generator,
             out: np.ndarray | None = None, work: np.ndarray | None = None) -> np.ndarray:
    """A record of n samples of the sum: WN normal, QN e_t - e_{t-1} (e normal), RW a
    cumulative sum, DR omega t, GM an AR(1) started in its stationary law. Written into
    ``out`` (n values) with the draws in ``work`` (n + 1) when given, to reuse across
    records: a replicate's arrays are tens of megabytes, and a fresh one costs as much in page
    faults as the arithmetic on it. Each process is added in one compiled pass over its draws."""
    if out is None:
        y = np.zeros(n)
    else:
        y = out
        y.fill(0.0)
    e = np.empty(n + 1) if work is None else work  # the same stream as rng.standard_normal(n)
    w = e[:n]
    for p, v in _split(tuple(model), x):
        if p == "QN":
            rng.standard_normal(out=e)
            _add_process(y, e, 1, np.sqrt(np.exp(v[0])), 0.0, 0.0)
        elif p == "DR":
            _add_process(y, e, 4, np.exp(0.5 * v[0]), 0.0, 0.0)
        elif p == "GM":
            var, a = np.exp(v[0]), float(_gm_a(v[1]))
            rng.standard_normal(out=w)
            first = rng.standard_normal() * np.sqrt(var)
            _add_process(y, e, 2, np.sqrt(var * -np.expm1(-2.0 * a)), np.exp(-a), first)
        else:  # WN, or RW its cumulative sum
            rng.standard_normal(out=w)
            _add_process(y, e, 0 if p == "WN" else 3, np.sqrt(np.exp(v[0])), 0.0, 0.0)
    return y


@numba.njit(cache=True, nogil=True)
def _add_process(y, e, kind, scale, phi, first):
    # y += one process from its standard normal draws e (kinds of wavelet.KINDS): WN scale e_t;
    # QN scale (e_{t+1} - e_t); GM s_t = phi s_{t-1} + scale e_t from s_0 = first; RW scale
    # sum_{k<=t} e_k; DR scale t
    s = 0.0
    for t in range(y.size):
        if kind == 0:
            y[t] += scale * e[t]
        elif kind == 1:
            y[t] += scale * (e[t + 1] - e[t])
        elif kind == 2:
            s = first if t == 0 else phi * s + scale * e[t]
            y[t] += s
        elif kind == 3:
            s += e[t]
            y[t] += scale * s
        else:
            y[t] += scale * t


def wv_of(y: np.ndarray | list, levels: int | None = None, efficiency: float | None = None) -> dict:
    """The classical Haar WV, or with an ``efficiency`` the robust one (:mod:`robust_wv`); of
    a list of records (several records of one sensor) their WVs pooled
    (:func:`records.pool_wv`) at the levels of the longest (``levels`` default)."""
    if len(ys := records.as_records(y)) > 1:
        levels = wavelet.default_levels(max(r.size for r in ys)) if levels is None else levels
        return records.pool_wv([wv_of(r, levels, efficiency) for r in ys])
    if efficiency is None:
        return wavelet.haar_wv(ys[0], levels)
    return robust_wv.robust_haar_wv(ys[0], levels, efficiency=efficiency)


def replicate_wv(model, x, n: int, levels: int, fs_hz: float, replicas: int, seed: int,
                 efficiency: float | None = None):
    """The WV (:func:`wv_of`) of ``replicas`` records resimulated from the model: list of WV dicts. ``n``
    a tuple of record lengths: each replica is that many independent records, their WVs pooled
    (:func:`records.pool_wv`). The records are drawn in order from one stream; with one record a replica,
    each one's WV is computed in a second thread while the next is drawn (numpy's generator and the
    compiled WV release the GIL), into two buffers in turn."""
    from concurrent.futures import ThreadPoolExecutor

    rng = np.random.default_rng(seed)
    if isinstance(n, tuple):
        bufs = [(np.empty(k), np.empty(k + 1)) for k in n]
        return [records.pool_wv([wv_of(simulate(model, x, k, fs_hz, rng, out=y, work=w), levels, efficiency)
                                 for k, (y, w) in zip(n, bufs, strict=True)]) for _ in range(replicas)]
    buffers = [np.empty(n), np.empty(n)]
    work = np.empty(n + 1)
    pending = [None, None]  # the WV under way on each buffer
    out = []
    with ThreadPoolExecutor(1) as pool:
        for k in range(replicas):
            b = k % 2
            if pending[b] is not None:  # the buffer's previous record is done with
                out.append(pending[b].result())
            y = simulate(model, x, n, fs_hz, rng, out=buffers[b], work=work)
            pending[b] = pool.submit(wv_of, y, levels, efficiency)
        out += [f.result() for f in (pending[replicas % 2], pending[(replicas + 1) % 2]) if f is not None]
    return out


def wv_covariance(replicated: list[dict]) -> np.ndarray:
    """V: the covariance of the WV over replicated records."""
    return np.cov(np.array([r["wv"] for r in replicated]), rowvar=False)


def bootstrap(fitted: dict, n: int, fs_hz: float, levels: int, replicas: int = 100, seed: int = 0,
              level: float = 0.95, cov: np.ndarray | None = None, starts: int = 6,
              kind: str = "basic", efficiency: float | None = None, replicated: list | None = None) -> dict:
    """Parametric bootstrap of a fit: ``replicas`` records of n samples from the fitted model, each
    refitted as the data were (the same weights and ``starts``, and the estimate as one more start).
    Intervals at ``level`` from the estimates' (1 -+ level) / 2 quantiles q_lo, q_hi:
    ``kind="percentile"`` [q_lo, q_hi]; ``"basic"`` reflected about the estimate on a log scale, [v^2 /
    q_hi, v^2 / q_lo] (every parameter is positive), which corrects the estimator's bias where the
    percentile interval inherits it. Returns ``intervals`` {(process, parameter): (lo, hi)}, ``estimates``
    (replicas x parameters) and ``replicas`` (the replicated WVs; robust ones with an ``efficiency``,
    :func:`wv_of`). ``replicated``: the WVs of at least ``replicas`` records already resimulated from this
    fit, to refit instead of simulating new ones."""
    if kind not in ("basic", "percentile"):
        raise ValueError(f"interval kind must be 'basic' or 'percentile', not '{kind}'")
    model, x = fitted["model"], fitted["x"]
    reps = (replicate_wv(model, x, n, levels, fs_hz, replicas, seed, efficiency) if replicated is None
            else replicated[:replicas])
    est = np.array([[v for _, _, v in natural(model, fit(r, model, starts, seed + i, cov, x0=x)["x"], fs_hz)]
                    for i, r in enumerate(reps)])
    rows = natural(model, x, fs_hz)
    return {"intervals": {(p, k): interval(v, est[:, i], level, kind) for i, (p, k, v) in enumerate(rows)},
            "estimates": est, "replicas": reps}


def ieee952_equivalents(rows: list[tuple[str, str, float]], fs_hz: float) -> dict:
    """The IEEE 952 terms a fit implies (units of :data:`gyroakf.noise.ieee952.UNITS`): N from the white
    noise (N^2 = sigma2 / fs), Q from QN (Q = sqrt(q2) / fs), K from RW (K^2 = gamma2 fs), R from DR (R =
    omega fs). A GM faster than the sampling (tau_s < 1 / fs, phi < 1/e) is white at every scale the WV
    has: its long-run variance sigma2 (1 + phi) / (1 - phi) counts as white noise in N (measured sensors'
    internal filters correlate neighbouring samples so; the WN itself may then vanish). Other GMs have no
    IEEE 952 term (the Allan model's B is not a GM)."""
    from .ieee952 import FACTOR

    v = {(p, k): val for p, k, val in rows}
    white, has_white = v.get(("WN", "sigma2"), 0.0), ("WN", "sigma2") in v
    for p, k in list(v):
        if k == "tau_s" and v[p, k] * fs_hz < 1.0:
            phi = np.exp(-1.0 / (v[p, k] * fs_hz))
            white += v[p, "sigma2"] * (1.0 + phi) / (1.0 - phi)
            has_white = True
    out = {}
    if has_white:
        out["N"] = np.sqrt(white / fs_hz) * FACTOR["N"]
    if ("QN", "q2") in v:
        out["Q"] = np.sqrt(v["QN", "q2"]) / fs_hz * FACTOR["Q"]
    if ("RW", "gamma2") in v:
        out["K"] = np.sqrt(v["RW", "gamma2"] * fs_hz) * FACTOR["K"]
    if ("DR", "omega") in v:
        out["R"] = v["DR", "omega"] * fs_hz * FACTOR["R"]
    return out


def interval(value: float, draws: np.ndarray, level: float = 0.95, kind: str = "basic") -> tuple:
    """The bootstrap interval of a positive quantity from its replicas' values (:func:`bootstrap`)."""
    q_lo, q_hi = np.percentile(draws, [50 * (1 - level), 50 * (1 + level)])
    return (float(q_lo), float(q_hi)) if kind == "percentile" else (value**2 / q_hi, value**2 / q_lo)


def terms_rows(fitted: dict, fs_hz: float, intervals: dict) -> list[dict]:
    """The fit's parameters as rows: process, parameter, value, lo, hi, unit."""
    rows = []
    for p, k, v in natural(fitted["model"], fitted["x"], fs_hz):
        lo, hi = intervals.get((p, k), (np.nan, np.nan))
        unit = wavelet.UNITS[("GM" if p.startswith("GM") else p, k)]
        rows.append({"process": p, "parameter": k, "value": v, "lo": lo, "hi": hi, "unit": unit})
    return rows


def series_gmwm(y_dps: np.ndarray, fs_hz: float, model: str = "auto", max_gm: int = 3, starts: int = 6,
                replicas: int = 100, weights: str = "fast", seed: int = 0, levels: int | None = None,
                interval_kind: str = "basic", resolved=(), tie_level: float = 0.05,
                robust_efficiency: float | None = None) -> dict:
    """Wavelet variance and GMWM of one axis' rate samples (or of a list of records of one
    sensor: their WVs pooled, :func:`records.pool_wv`, and every replica as many records of
    the same lengths): ``model`` a sum such as
    'WN+GM+RW', or 'auto' (:func:`select` over :func:`candidates` with up to ``max_gm``
    GMs); ``weights`` 'fast' or 'bootstrap'. Selection: the candidates are fitted with the
    fast weights, V is the WV's covariance over max(``replicas``, 2 J) records resimulated
    from the model so selected (``simts``' bootstrapped optimism: with the fast weights the
    asymptotic 2 x rank(A) assumes V = Omega^-1, while the chi-square intervals behind them are
    2-3 times wider than the WV's scatter, which overcharges every process), and they are
    ranked again under it (:func:`rank` at ``tie_level``; ``prefer`` = ``resolved``, the processes another
    reading of the record resolves); with 'bootstrap' weights refitted and reselected with
    Omega = V^-1. Intervals from ``replicas`` parametric-bootstrap records (none when 0), of
    ``interval_kind`` (:func:`bootstrap`), for the parameters and for the IEEE 952 terms they
    imply (from each replica's estimates). With ``robust_efficiency`` every WV, the record's
    and the replicas', is the robust one of that efficiency (:func:`wv_of`): the robust GMWM.

    Returns wv (:func:`wavelet.haar_wv`), fit, model (its name), selection (rows of
    :func:`rank`; the one model when given), missing (:func:`missing_processes` of
    ``resolved``), terms (:func:`terms_rows` with max_share, the
    largest share of the model's WV the process has at any scale: near 0, the data hold no
    such process beside the others), ieee952
    ({term: {value, lo, hi}}, :func:`ieee952_equivalents`), components (each process' WV at
    the scales), replicas (the resimulated WVs of the weights, and of several records' own
    intervals; None when there are neither)."""
    ys = records.as_records(y_dps)
    y, n = records.as_input(ys), tuple(r.size for r in ys) if len(ys) > 1 else ys[0].size
    wv = wv_of(y, levels, robust_efficiency)
    levels = int(wv["level"][-1])
    models = candidates(max_gm) if model == "auto" else [parse_model(model)]
    if weights not in ("fast", "bootstrap"):
        raise ValueError(f"weights must be 'fast' or 'bootstrap', not '{weights}'")
    sel = select(wv, models, starts, seed, prefer=resolved, fs_hz=fs_hz, tie_level=tie_level)
    cov = first = v_reps = None
    if len(models) > 1 or weights == "bootstrap":
        # V under the best candidate holding what the record shows to either reading: the
        # optimism and the ties' noise are then those of a model that has the resolved
        # processes (a drift, deterministic, would give a random walk's scales no scatter)
        name = next((r["model"] for r in sel["table"]
                     if set(resolved) <= set(parse_model(r["model"])) and not r["nested"]),
                    model_name(sel["best"]["model"]))
        first = sel["fits"][parse_model(name)]
        v_reps = replicate_wv(first["model"], first["x"], n, levels, fs_hz,
                              max(replicas, 2 * levels), seed + 1, robust_efficiency)
        v = wv_covariance(v_reps)
        if weights == "bootstrap":
            cov = v
            sel = select(wv, models, starts, seed, cov, prefer=resolved, fs_hz=fs_hz, tie_level=tie_level)
        else:
            sel = rank(sel["fits"], wv, v, prefer=resolved, fs_hz=fs_hz, tie_level=tie_level)
    best = sel["best"]
    rows = natural(best["model"], best["x"], fs_hz)
    ieee = {k: {"value": float(v), "lo": np.nan, "hi": np.nan}
            for k, v in ieee952_equivalents(rows, fs_hz).items()}
    boot = {}
    if replicas:
        # The fast weights' bootstrap refits records of the selected fit: those V came from
        # when it is that fit (the resimulation is most of the stage's time). With bootstrap
        # weights they made the weights, so new records are drawn.
        same = cov is None and first is not None and best is first
        b = bootstrap(best, n, fs_hz, levels, replicas, seed + 2, cov=cov, starts=starts,
                      kind=interval_kind, efficiency=robust_efficiency, replicated=v_reps if same else None)
        boot = b["intervals"]
        keys = [(p, k) for p, k, _ in rows]
        eq = [ieee952_equivalents([(*key, v) for key, v in zip(keys, e)], fs_hz) for e in b["estimates"]]
        for term, t in ieee.items():
            t["lo"], t["hi"] = interval(t["value"], np.array([e[term] for e in eq]), kind=interval_kind)
    if v_reps is None and isinstance(n, tuple) and replicas:  # for the records' own intervals
        v_reps = replicate_wv(best["model"], best["x"], n, levels, fs_hz, replicas, seed + 1,
                              robust_efficiency)
    comps = components(best["model"], best["x"], np.asarray(wv["tau"], float))
    labels, k = [], 0
    for p in best["model"]:
        k += p == "GM"
        labels.append(f"GM{k}" if p == "GM" else p)
    total = np.sum(comps, axis=0)
    share = {name: float(np.max(c / total)) for name, c in zip(labels, comps)}
    terms = [{**t, "max_share": share[t["process"]]} for t in terms_rows(best, fs_hz, boot)]
    return {"wv": wv, "fit": best, "model": model_name(best["model"]), "selection": sel["table"],
            "missing": missing_processes(sel, resolved),
            "terms": terms, "ieee952": ieee,
            "components": dict(zip(labels, comps)), "weights": weights, "tie_level": tie_level,
            "robust_efficiency": robust_efficiency, "replicas": v_reps}
