"""Forensics of the paper's filtered numbers: for each printed number, the filter parameter
or the metric definition that reproduces it on a dataset.

The data are fixed (a dataset simulated to the paper's *raw* statistics only, one per sensor
hypothesis); the inference runs from the printed number to the parameter, never the other
way. For a printed number rho* (a filtered variance over the printed raw one, or the
printed A-KF/KF Allan-deviation ratio) solve::

    f(theta) = rho*                                                              (F1)

where f runs the paper's filter on the data with one parameter changed and measures its
output as the paper's table does::

    KF    R_k = R                  theta = R,  as written R = V(0)           (Eq. 1, 5-6)
    A-KF  R_k = a V(w_{k-1})       theta = a,  as written a = 1              (Eq. 7-8)

with the paper's state model (Eq. 10) and q (Sec. 4.3.1), w_{k-1} the previous estimate and
X_{-1} = z_0 1, P_{-1} = R_method I (:mod:`gyroakf.filters.kalman`). An A-KF parameter is reported
as the mean R_k it gives. The KF's gains depend on R/q only (scaling R and q together scales
P and leaves K unchanged), so R needed at q = q0 is the same statement as::

    q_equiv = q0 R_method / R_needed      at R = R_method                         (F2)

and a value is one the paper's method would produce when R lies in the range of its
per-rate raw variances (Table 1) or q_equiv in its residual-variance band (Fig. 4).
f is evaluated on a log grid of theta; every sign change of f - rho* is refined by Brent's
method in log theta. No sign change: no value of theta reaches rho* (the reachable range
is reported).

Metric definitions (theta at the method's value, the definition changed; each a ratio of
filtered to raw under the same definition, e = y - w_ref)::

    about the mean          sum (y - ybar)^2 / (n - 1)                 (as in our tables)
    about the reference     mean((y - w_ref)^2)
    about a fitted line     var(y - (c0 + c1 k))                       constant, long
    about a moving mean     var(y - movmean_W(y))                      constant, long
    after lag alignment     var(y - w_ref(k - L)), L minimising it     changing
    after removing a scale  var(e - (c0 + s w_ref)), least squares     changing
    ADEV (Fig. 9):  mean(sigma_A / sigma_K) (as ours),  mean(sigma_A^2 / sigma_K^2),
                    mean(sigma_A) / mean(sigma_K)       over the taus in the printed range
"""

from __future__ import annotations

import numpy as np

from gyroakf.experiments import metrics
from gyroakf.filters import kalman
from gyroakf.noise import allan

# Printed filtered numbers: (section, key in reported_numbers.yaml, experiment, filter, label).
PRINTED = [
    ("constant_rate_40dps", "kf_variance", "constant", "kf", "Table 2 KF variance"),
    ("constant_rate_40dps", "akf_variance", "constant", "akf", "Table 2 A-KF variance"),
    ("continuous_changing_rate", "kf_error_variance", "changing", "kf", "changing-rate KF error variance"),
    ("continuous_changing_rate", "akf_error_variance", "changing", "akf",
     "changing-rate A-KF error variance"),
    ("long_term_40dps_2h", "kf_variance", "long", "kf", "2-h KF variance"),
    ("long_term_40dps_2h", "akf_variance", "long", "akf", "2-h A-KF variance"),
    ("long_term_40dps_2h", "tau_0.01_to_1_s", "adev", "akf", "Fig. 9 A-KF/KF ADEV, tau 0.01-1 s"),
    ("long_term_40dps_2h", "tau_100_to_1000_s", "adev", "akf", "Fig. 9 A-KF/KF ADEV, tau 100-1000 s"),
]
RAW_KEY = {"constant": "raw_variance", "changing": "raw_error_variance", "long": "raw_variance"}
DEFAULT_METRIC = {"constant": "about the mean", "changing": "about the mean", "long": "about the mean",
                  "adev": "mean of ADEV ratios"}


def printed_targets(paper: dict) -> list[dict]:
    """Every filtered number the paper prints, with its target rho* of (F1).

    Variances are divided by the paper's own raw value (the datasets reproduce the raw
    statistics, not the paper's exact records); the ADEV ratios are already ratios.
    """
    out = []
    for section, key, exp, filt, label in PRINTED:
        sec = paper[section]
        if exp == "adev":
            value = sec["adev_ratio_akf_over_kf"][key]
            tau = key.removeprefix("tau_").removesuffix("_s").split("_to_")
            target, raw = value, None
            tau_range = (float(tau[0]), float(tau[1]))
        else:
            value, raw, tau_range = sec[key], sec[RAW_KEY[exp]], None
            target = value / raw
        out.append({"number": f"{section}.{key}", "label": label, "experiment": exp,
                    "filter": filt, "printed": value, "printed_raw": raw, "target": target,
                    "tau_range_s": tau_range})
    return out


def log_roots(f, target: float, lo: float, hi: float, points: int,
              rtol: float = 1e-4) -> tuple[np.ndarray, float, float]:
    """All theta in [lo, hi] with f(theta) = target, from sign changes on a log grid of
    ``points`` values refined by Brent's method in log theta.

    Returns (roots, min f, max f over the grid): the reachable range when there is no root.
    """
    from scipy.optimize import brentq  # half a second to import: here only

    grid = np.logspace(np.log10(lo), np.log10(hi), points)
    g = np.array([f(t) for t in grid]) - target
    roots = []
    for i in np.flatnonzero(np.sign(g[:-1]) * np.sign(g[1:]) <= 0):
        if g[i] == 0:
            roots.append(grid[i])
            continue
        if g[i + 1] == 0:
            continue  # found as the left end of the next interval
        u = brentq(lambda s: f(np.exp(s)) - target, np.log(grid[i]), np.log(grid[i + 1]),
                   xtol=rtol)
        roots.append(float(np.exp(u)))
    return np.array(roots), float(np.min(g) + target), float(np.max(g) + target)


def run_kf(z: np.ndarray, model: dict, r_dps2: float) -> tuple[np.ndarray, np.ndarray]:
    """The KF with R_k = r (P_{-1} = R_method I); returns (estimate, [r])."""
    est, _ = kalman.run_filter(z, model["coeffs"], model["q"], model["r_static"], r=r_dps2,
                               store_r=False)
    return est, np.full(1, float(r_dps2))


def run_akf(z: np.ndarray, model: dict, scale: float) -> tuple[np.ndarray, np.ndarray]:
    """The A-KF with R_k = max(floor, a V(w_{k-1})) (P_{-1} = R_method I); (estimate, R_k)."""
    return kalman.run_filter(z, model["coeffs"], model["q"], model["r_static"],
                             var_coef_rps=scale * np.asarray(model["var_coef_rps"]),
                             floor_dps2=model["floor_dps2"])


def variance_definitions(y: np.ndarray, ref: np.ndarray, window: int) -> dict:
    """Variance of a constant-rate record under each definition of the module docstring."""
    v = metrics.variance_variants(y, window)
    return {"about the mean": v["var"], "about the reference": float(np.mean((y - ref) ** 2)),
            "about a fitted line": v["var_detrended"], "about a moving mean": v["var_movmean"]}


def error_definitions(y: np.ndarray, ref: np.ndarray, max_lag: int) -> dict:
    """Error variance against a changing reference under each definition of the docstring."""
    e = y - ref
    lag = metrics.estimate_lag(y, ref, max_lag)
    design = np.column_stack([np.ones(ref.size), ref])
    resid = e - design @ np.linalg.lstsq(design, e, rcond=None)[0]
    return {"about the mean": float(np.var(e, ddof=1)), "about the reference": float(np.mean(e**2)),
            "after lag alignment": float(np.var(y - metrics.shift(ref, lag), ddof=1)),
            "after removing a scale": float(np.var(resid, ddof=1))}


def adev_definitions(akf_dev: np.ndarray, kf_dev: np.ndarray, taus: np.ndarray,
                     tau_range_s: tuple[float, float]) -> dict:
    """A-KF/KF Allan-deviation ratio over the taus in ``tau_range_s``, three definitions."""
    r, _ = allan.mean_ratio(taus, akf_dev, kf_dev, *tau_range_s)
    r2, _ = allan.mean_ratio(taus, akf_dev**2, kf_dev**2, *tau_range_s)
    sel = allan.tau_mask(taus, *tau_range_s)
    mean_of = float(akf_dev[sel].mean() / kf_dev[sel].mean()) if sel.any() else np.nan
    return {"mean of ADEV ratios": r, "mean of AVAR ratios": r2,
            "ratio of mean ADEVs": mean_of}


class _Record:
    """One experiment's record and the metrics of a filter output on it, memoised per
    (filter, theta): the grid scan and the root refinements of several printed numbers
    share runs. The long record also gives the A-KF/KF Allan deviations (Fig. 9)."""

    def __init__(self, exp: str, src: dict, model: dict, cfg: dict):
        self.exp, self.model, self.cfg = exp, model, cfg
        self.z, self.ref, self.b = src["z"], src["ref"], cfg["burn_in"]
        self.memo = {}
        self.raw = self._measure(self.z)
        if exp == "long":
            taus = allan.log_taus(self.z.size - self.b, cfg["fs_hz"], cfg["taus_per_decade"],
                                  cfg["max_tau_fraction"])
            kf, _ = run_kf(self.z, model, model["r_static"])
            self.taus, self.kf_dev = allan.oadev(kf[self.b:], cfg["fs_hz"],
                                                 taus[allan.taus_in_ranges(taus, cfg["tau_ranges_s"])])

    def _measure(self, y: np.ndarray, every: bool = True) -> dict:
        """Every definition, or (searching) only the default one, which is cheap."""
        y, ref = y[self.b:], self.ref[self.b:]
        if not every:
            e = y - ref if self.exp == "changing" else y
            return {"about the mean": float(np.var(e, ddof=1))}
        if self.exp == "changing":
            return error_definitions(y, ref, self.cfg["max_lag"])
        return variance_definitions(y, ref, self.cfg["window"])

    def run(self, filt: str, theta: float, every: bool = False) -> dict:
        """Mean R_k and filtered/raw ratios (the default definition, or ``every`` one); on the
        long record the A-KF's Allan deviations too, so the Fig. 9 and the 2-h numbers share
        the grid runs."""
        key = (filt, float(theta), every)
        if key not in self.memo:
            y, r_k = (run_kf if filt == "kf" else run_akf)(self.z, self.model, theta)
            out = {"r_mean": float(np.mean(r_k[self.b:] if r_k.size == y.size else r_k)),
                   "ratios": {k: v / self.raw[k] for k, v in self._measure(y, every).items()}}
            if self.exp == "long" and filt == "akf":
                out["dev"] = allan.oadev(y[self.b:], self.cfg["fs_hz"], self.taus)[1]
            self.memo[key] = out
        return self.memo[key]

    def ratios(self, filt: str, theta: float, tau_range_s=None, every: bool = False) -> dict:
        """Filtered/raw (the default definition, or ``every`` one), or the A-KF/KF ADEV
        ratios over a tau range (all three definitions)."""
        out = self.run(filt, theta, every)
        if tau_range_s is None:
            return out["ratios"]
        return adev_definitions(out["dev"], self.kf_dev, self.taus, tau_range_s)


def method_parameter(filt: str, model: dict) -> float:
    """theta of the method as written: R = V(0) for the KF, a = 1 for the A-KF."""
    return model["r_static"] if filt == "kf" else 1.0


def forensics(data: dict, model: dict, paper: dict, cfg: dict) -> list[dict]:
    """Stage function: the forensic rows of one dataset, for every printed filtered number.

    ``data``: {"constant"|"changing"|"long": {"z": raw deg/s, "ref": true rate deg/s}} (an
    experiment may be missing: its numbers get no rows). ``model``: the paper's filter
    (:func:`gyroakf.filters.kalman.filter_model` with source 'paper'). ``cfg``: fs_hz, burn_in,
    window, max_lag (samples), taus_per_decade, max_tau_fraction, tau_ranges_s, r_over_q
    (lo, hi) of the search, points, tolerance (relative: a value matches a printed number
    within it).

    One row per (printed number, candidate): the method as written, the parameter solving
    (F1) (one row per root, or one row with none), and each alternative metric definition.
    """
    t1 = [e["variance"] for e in paper["table1_variance"]]
    bands = {"r": (min(t1), max(t1)), "q": tuple(paper["time_series_model"]["residual_variance_range"])}
    records, rows = {}, []
    for t in printed_targets(paper):
        rec = "long" if t["experiment"] == "adev" else t["experiment"]
        if rec in data:
            e = records.setdefault(rec, _Record(rec, data[rec], model, cfg))
            rows += _number_rows(t, e, model, cfg, bands)
    return rows


def _number_rows(t: dict, e: _Record, model: dict, cfg: dict, bands: dict) -> list[dict]:
    """The :func:`forensics` rows of one printed number ``t`` on one record."""
    filt, default, q0 = t["filter"], DEFAULT_METRIC[t["experiment"]], model["q"]
    theta0 = method_parameter(filt, model)
    r_method = e.run(filt, theta0)["r_mean"]

    def row(kind, candidate, value, theta=np.nan, r_mean=np.nan, reach=(np.nan, np.nan)):
        q_equiv = q0 * r_method / r_mean if np.isfinite(r_mean) else np.nan
        plausible = (bool(bands["r"][0] <= r_mean <= bands["r"][1]
                          or bands["q"][0] <= q_equiv <= bands["q"][1])
                     if np.isfinite(r_mean) else None)
        return {**{k: t[k] for k in ("number", "label", "experiment", "filter", "printed", "target")},
                "kind": kind, "candidate": candidate, "value": value,
                "value_over_target": value / t["target"],
                "matches": bool(np.isfinite(value) and abs(value / t["target"] - 1) <= cfg["tolerance"]),
                "theta": theta, "r_mean_dps2": r_mean, "r_method_dps2": r_method,
                "r_factor": r_mean / r_method, "q_equiv_dps2": q_equiv,
                "plausible": plausible, "reach_lo": reach[0], "reach_hi": reach[1]}

    as_written = e.ratios(filt, theta0, t["tau_range_s"], every=True)
    rows = [row("as written", "R = V(0)" if filt == "kf" else "R_k = V(w_k)",
                as_written[default], theta0, r_method)]
    lo, hi = cfg["r_over_q"][0] * q0, cfg["r_over_q"][1] * q0
    if filt == "akf":  # a scales V(w); the same span of R as the KF search
        lo, hi = lo / r_method, hi / r_method

    def f(theta):
        return e.ratios(filt, theta, t["tau_range_s"])[default]

    roots, reach_lo, reach_hi = log_roots(f, t["target"], lo, hi, cfg["points"])
    name = "R" if filt == "kf" else "a in R_k = a V(w_k)"
    if roots.size == 0:
        rows.append(row("parameter", name, np.nan, reach=(reach_lo, reach_hi)))
    for th in roots:
        rows.append(row("parameter", name, f(th), th, e.run(filt, th)["r_mean"], (reach_lo, reach_hi)))
    rows += [row("metric", k, v, theta0, r_method) for k, v in as_written.items() if k != default]
    return rows


def verdict(rows: list[dict]) -> dict:
    """What explains one printed number on one dataset, from its :func:`forensics` rows.

    status: 'as written' (the method as written matches), 'parameter' (a parameter value
    the method would produce matches), 'metric' (another metric definition matches with
    the method as written), or 'none'. ``needed``: the parameter rows (roots) found.
    """
    aw = next(r for r in rows if r["kind"] == "as written")
    params = [r for r in rows if r["kind"] == "parameter" and np.isfinite(r["theta"])]
    good = [r for r in params if r["plausible"]]
    mets = [r["candidate"] for r in rows if r["kind"] == "metric" and r["matches"]]
    status = ("as written" if aw["matches"] else "parameter" if good
              else "metric" if mets else "none")
    nothing = next((r for r in rows if r["kind"] == "parameter" and not np.isfinite(r["theta"])), None)
    return {"number": aw["number"], "label": aw["label"], "filter": aw["filter"],
            "printed": aw["printed"], "target": aw["target"], "as_written": aw["value"],
            "status": status, "needed": params, "plausible": good, "metrics": mets,
            "reach": None if nothing is None else (nothing["reach_lo"], nothing["reach_hi"])}


def verdicts(rows: list[dict]) -> list[dict]:
    """:func:`verdict` of each printed number in one dataset's rows, in the paper's order."""
    numbers = list(dict.fromkeys(r["number"] for r in rows))
    return [verdict([r for r in rows if r["number"] == n]) for n in numbers]
