"""The paper's experiments as stage functions: constant rate and long term (Table 2, Figs. 5
and 8), changing rate (Figs. 6-7) and the Allan analysis of the long runs (Fig. 9).

Each takes one filter run (arrays) and returns records; the rule scripts, the notebooks,
the Monte Carlo replicate and the tests call them. A *run* is one log filtered with one
model source: ``{"log", "model_source", "raw", "kf", "akf", ...}`` (the filter stage's file
contents with their labels). Every metric drops the first ``burn_in_s`` of
raw and filtered series alike (filter transient)::

    ratio  X / Y = m(X) / m(Y),   m the experiment's measure of each series   (Table 2)
"""

from __future__ import annotations

import numpy as np

from gyroakf.common.units import MS_PER_S, samples
from gyroakf.noise import allan

from . import characterize, metrics

SERIES = ("raw", "kf", "akf")
RATIOS = ("kf_over_raw", "akf_over_raw", "akf_over_kf")


def ratios(m: dict) -> dict:
    """KF/raw, A-KF/raw and A-KF/KF of one measure ``m`` = {raw, kf, akf}."""
    return {"kf_over_raw": m["kf"] / m["raw"], "akf_over_raw": m["akf"] / m["raw"],
            "akf_over_kf": m["akf"] / m["kf"]}


def constant_rate(run: dict, fs_hz: float, burn_in_s: float, movmean_window_s: float) -> list[dict]:
    """Stage Table 2 (constant rate) and long term, one run: for each variance definition of
    :func:`metrics.variance_variants` (about the mean, a fitted line, a centred moving mean
    of ``movmean_window_s``) the raw, KF and A-KF variances after the burn-in and their
    :func:`ratios`.

    The run also holds ``rate_dps`` (its constant rate), ``r_static`` (the KF's R), ``r_akf``
    (the A-KF's R_k) and ``rate_source``. Rows: log, model_source, metric, rate_dps, n,
    burn_in_s, raw, kf, akf, the ratios, r_static, r_akf_mean, rate_source.
    """
    b, window = samples(burn_in_s, fs_hz), samples(movmean_window_s, fs_hz)
    v = {s: metrics.variance_variants(run[s][b:], window) for s in SERIES}
    rows = []
    for metric in v["raw"]:
        m = {s: v[s][metric] for s in SERIES}
        rows.append({"log": run["log"], "model_source": run["model_source"], "metric": metric,
                     "rate_dps": run["rate_dps"], "n": run["raw"].size - b, "burn_in_s": burn_in_s,
                     **m, **ratios(m), "r_static": float(run["r_static"]),
                     "r_akf_mean": float(np.mean(run["r_akf"])), "rate_source": str(run["rate_source"])})
    return rows


def changing_rate(run: dict, fs_hz: float, burn_in_s: float, max_lag_s: float) -> list[dict]:
    """Stage changing rate (Figs. 6-7), one run with its reference rate ``ref``: the error
    of raw, KF and A-KF against the reference after the burn-in, split into lag, bias and
    noise (:func:`metrics.error_decomposition`, lag searched within +-``max_lag_s``), its
    error variance over the raw one and the :func:`metrics.filter_status`.

    Rows: log, model_source, series, the decomposition (with its lag, bias and noise shares),
    err_var_over_raw, lag_removed_over_raw (the error once each series' own best lag is
    removed, over the raw one's), status, burn_in_s, n.
    """
    b, max_lag = samples(burn_in_s, fs_hz), samples(max_lag_s, fs_hz)
    max_lag_ms = MS_PER_S * max_lag / fs_hz
    rows, raw = [], None
    for s in SERIES:
        d = metrics.error_decomposition(run[s][b:], run["ref"][b:], fs_hz, max_lag)
        raw = d if s == "raw" else raw
        ratio = d["err_var"] / raw["err_var"]
        rows.append({"log": run["log"], "model_source": run["model_source"], "series": s, **d,
                     "err_var_over_raw": ratio,
                     "lag_removed_over_raw": d["lag_removed_mse"] / raw["lag_removed_mse"],
                     "status": metrics.filter_status(ratio, d["lag_ms"], max_lag_ms),
                     "burn_in_s": burn_in_s, "n": run["raw"].size - b})
    return rows


def summary(rows: list[dict]) -> list[dict]:
    """Mean, min and max over the logs of an experiment's rows (:func:`metrics.across_logs`):
    the ratios per model source and variance definition (constant rate, long term), or per
    filtered series the error-variance ratio and the lag (changing rate)."""
    if "series" in rows[0]:
        return metrics.across_logs([r for r in rows if r["series"] != "raw"], ["model_source", "series"],
                                   ["err_var_over_raw", "lag_ms"])
    return metrics.across_logs(rows, ["model_source", "metric"], list(RATIOS))


def adev_ratios(tau_s: np.ndarray, kf_adev: np.ndarray, akf_adev: np.ndarray,
                ranges_s: list) -> list[dict]:
    """Fig. 9's numbers: the mean A-KF/KF ADEV ratio over the taus of each [lo, hi] range
    (:func:`allan.mean_ratio`), with the tau range actually covered."""
    rows = []
    for lo_s, hi_s in ranges_s:
        r, (c_lo, c_hi) = allan.mean_ratio(np.asarray(tau_s), np.asarray(akf_adev), np.asarray(kf_adev),
                                           lo_s, hi_s)
        rows.append({"tau_lo_s": lo_s, "tau_hi_s": hi_s, "covered_lo_s": c_lo, "covered_hi_s": c_hi,
                     "akf_over_kf_adev": r})
    return rows


def allan_analysis(series: dict[str, np.ndarray], fs_hz: float, cfg: dict,
                   known: dict | None = None) -> dict:
    """Stage Fig. 9 on one long log: :func:`characterize.series_noise` of every series
    (``{"raw": ..., "<source>_kf": ..., "<source>_akf": ...}``, rates after the burn-in)
    and, per model source, the :func:`adev_ratios` over the config's ``ratio_ranges_s``.
    ``known``: results already computed by that function for some of the series (the IMU
    stage's raw series), used as they are once their sample count and first ADEV point
    agree with the series (one pass over it), so that a result of other samples fails
    instead of standing in for them.

    Returns {"series": {name: result}, "ratios": [{model_source, tau_lo_s, ...}]}; raises
    ValueError when the record gives too few taus or a known result is of other samples.
    """
    known = known or {}
    for name, r in known.items():
        y = series[name]
        first = allan.oadev(y, fs_hz, np.asarray(r["tau_s"][:1]))[1]
        if r["n"] != y.size or not np.allclose(first, r["adev_dps"][:1], rtol=1e-12, atol=0):
            raise ValueError(f"the {name} result given is not of these {y.size} samples")
    results = {name: known[name] if name in known else characterize.series_noise(y, fs_hz, cfg)
               for name, y in series.items()}
    ratio_rows = []
    for source in sorted({s.split("_")[0] for s in results if s != "raw"}):
        kf, akf = results[f"{source}_kf"], results[f"{source}_akf"]
        ratio_rows += [{"model_source": source, **r} for r in
                       adev_ratios(kf["tau_s"], kf["adev_dps"], akf["adev_dps"], cfg["ratio_ranges_s"])]
    return {"series": results, "ratios": ratio_rows}
