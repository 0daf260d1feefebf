"""The noise-versus-lag trade-off: every filter family swept over its own knob.

Every causal smoother trades noise for lag. For one dataset's constant-rate, changing-rate
and long runs, each family is run at each setting of a log grid of its knob, and measured
as the paper's experiments measure KF and A-KF (first ``burn_in_s`` dropped)::

    var_ratio      = var(y) / var(z)                 constant-rate run (raw = 1)
    lag_ms         = lag of y behind the reference     changing-rate run, from
    added_lag_ms   = lag_ms - the raw record's lag      metrics.error_decomposition
    err_var_ratio  = var(y - ref) / var(z - ref)
    long_var_ratio = var(y) / var(z)                 long run

(the constant-rate and long runs cut to their first ``max_samples``: the stage's time).
The frontier and the lag budgets use the lag a filter adds: a reference rebuilt from a
profile (turntable-xinli: the raw gyro lags it by 40 ms) or a clock offset delays the raw
record itself, and no filter can remove that.

Families and knobs (``value``):

- ``lowpass1``: :func:`lowpass.first_order_lowpass`, time constant tau (s):
  alpha = 1 / (1 + tau fs), so the ramp lag is tau and white noise keeps 1 / (1 + 2 tau fs).
- ``lowpass2``: :func:`lowpass.second_order_lowpass`, two such stages of time constant tau
  each (lag 2 tau).
- ``movmean``: :func:`lowpass.moving_average` of M samples (lag (M - 1) / 2, keeps 1 / M).
- ``kf``: the KF of each model source, R / q (q the model's: for 'gmwm' the rate's, the
  bias states' as fitted; P0 = R).
- ``akf``: the A-KF of each model source, R_k = s max(floor, V(w_k)), scale s (q the model's,
  P0 = R_static, w_k the previous estimate).
- ``sage_husa``, ``iae``, ``vb``: the adaptive-R filters with the first ARIMA model source,
  forgetting factor b, window N (samples), forgetting rho.
- ``rts``: the RTS smoother with the first ARIMA model source, R / q: the non-causal reference,
  never a frontier point.

The paper's own configurations (KF with R = R_static, A-KF with s = 1, each source) are
extra rows with ``paper_point`` true. Intervals: :mod:`gyroakf.experiments.bootstrap` (moving blocks
of the raw and filtered series together).
"""

from __future__ import annotations

import numpy as np

from gyroakf.common.units import MS_PER_S, samples
from gyroakf.filters import iae, kalman, lowpass, rts, sage_husa, vb

from . import bootstrap, metrics

CAUSAL = ("lowpass1", "lowpass2", "movmean", "kf", "akf", "sage_husa", "iae", "vb")
FAMILIES = CAUSAL + ("rts",)
KNOBS = {"lowpass1": "tau_s", "lowpass2": "tau_s", "movmean": "window_samples", "kf": "r_over_q",
         "akf": "v_scale", "sage_husa": "b", "iae": "window_samples", "vb": "rho", "rts": "r_over_q"}
PER_SOURCE = ("kf", "akf")  # swept with every model source; the others with the first ARIMA one
LOWPASS = ("lowpass1", "lowpass2", "movmean")  # no model
NOT_AVAILABLE = "lag not available (no changing-rate run)"
NO_MODEL = "none"  # the model source of the low-pass families


def log_grid(lo: float, hi: float, points: int) -> np.ndarray:
    """``points`` values from lo to hi, evenly spaced in log."""
    return np.logspace(np.log10(lo), np.log10(hi), points)


def knob_grid(family: str, cfg: dict, fs_hz: float) -> np.ndarray:
    """The family's settings from the config's ranges (``cfg``: the ``tradeoff`` config):
    ``settings`` points on a log grid; windows in whole samples (see below),
    forgetting factors as 1 - (a log grid of 1 - b)."""
    n = cfg["settings"]
    if family in ("lowpass1", "lowpass2"):
        return log_grid(*cfg["lowpass_tau_s"], n)
    if family in ("movmean", "iae"):
        lo, hi = cfg[f"{family}_window_s"]
        w = np.round(log_grid(max(2.0, lo * fs_hz), max(3.0, hi * fs_hz), n))
        # Whole samples, each at least one more than the last: at a low sample rate the
        # range widens rather than the grid losing settings.
        return (np.maximum.accumulate(w - np.arange(n)) + np.arange(n)).astype(int)
    if family in ("kf", "rts"):
        return log_grid(*cfg["r_over_q"], n)
    if family == "akf":
        return log_grid(*cfg["akf_scale"], n)
    key = {"sage_husa": "sage_husa_one_minus_b", "vb": "vb_one_minus_rho"}[family]
    return 1.0 - log_grid(*cfg[key], n)[::-1]


def setting_label(family: str, value: float) -> str:
    """The setting as the tables print it: "tau_s=0.05", "N=11", "1-b=0.03"."""
    if KNOBS[family] == "window_samples":
        return f"N={int(value)}"
    if family in ("sage_husa", "vb"):
        return f"1-{KNOBS[family]}={1.0 - value:.3g}"
    return f"{KNOBS[family]}={value:.3g}"


def apply(family: str, value: float, z: np.ndarray, model: dict, fs_hz: float,
          vb_iterations: int = 3) -> np.ndarray:
    """The family's output for raw rate ``z`` (deg/s) at knob ``value``; ``model``: a
    :func:`kalman.filter_model` dict (unused by the low-pass families)."""
    c, q, r0 = model.get("coeffs"), model.get("q"), model.get("r_static")
    if family in ("lowpass1", "lowpass2"):
        alpha = lowpass.lowpass_alpha_for_lag(value * fs_hz)
        f = lowpass.first_order_lowpass if family == "lowpass1" else lowpass.second_order_lowpass
        return f(z, alpha)
    if family == "movmean":
        return lowpass.moving_average(z, int(value))
    if family == "kf":
        return kalman.run_model(z, model | {"r_static": value * q}, r=value * q, store_r=False)[0]
    if family == "akf":
        return kalman.run_model(z, model, var_coef_rps=value * model["var_coef_rps"],
                                floor_dps2=value * model["floor_dps2"], store_r=False)[0]
    if family == "sage_husa":
        return sage_husa.sage_husa(z, c, q, r0, r0, b=value)[0]
    if family == "iae":
        return iae.innovation_adaptive(z, c, q, r0, r0, window=int(value))[0]
    if family == "vb":
        return vb.vb_adaptive(z, c, q, r0, r0, rho=value, iterations=vb_iterations)[0]
    if family == "rts":
        r = value * q
        return rts.rts_smoother(z, c, q, r, r)
    raise ValueError(f"unknown filter family {family!r}")


def prepare_runs(runs: dict, fs_hz: float, cfg: dict) -> dict:
    """The runs as the sweep uses them: the constant-rate and long runs cut to their first
    ``max_samples`` (bounding the sweep's time; the changing-rate run is kept whole, its
    profile is the point), the burn-in length in samples, the raw series' bootstrap blocks
    and the raw record's lag on the changing-rate run."""
    out = dict(runs)
    for key in ("constant", "long"):
        if out.get(key) is not None:
            out[key] = out[key][:cfg["max_samples"]]
    b = out["burn_in"] = samples(cfg["burn_in_s"], fs_hz)
    # The raw series' bootstrap block lengths, the same for every setting.
    out["blocks"] = {}
    for key in ("constant", "long"):
        if out.get(key) is not None:
            out["blocks"][key] = bootstrap.block_length(out[key][b:])
    out["raw_lag_ms"] = np.nan
    if out.get("changing") is not None:
        z, ref = out["changing"]
        out["blocks"]["changing"] = bootstrap.block_length(z[b:] - ref[b:])
        out["raw_lag_ms"] = metrics.error_decomposition(z[b:], ref[b:], fs_hz,
                                                        samples(cfg["max_lag_s"], fs_hz))["lag_ms"]
    return out


def measure(family: str, value: float, runs: dict, model: dict, fs_hz: float, cfg: dict,
            seed: int) -> dict:
    """One setting's row: the ratios, the lag, their intervals and the status (module
    docstring). ``runs``: from :func:`prepare_runs`."""
    b = runs["burn_in"]
    row: dict = {"lag_ms": np.nan, "added_lag_ms": np.nan}
    statuses = []

    def ratio(key, run, raw, y):
        """var(y) / var(raw) after the burn-in, with its interval, into ``row``."""
        raw, y = raw[b:], y[b:]
        v = metrics.error_variance(y) / metrics.error_variance(raw)
        lo = hi = np.nan
        if np.isfinite(v) and cfg["bootstrap_replicas"] > 0:
            lo, hi = bootstrap.ratio_intervals({"y": y}, raw, cfg["bootstrap_replicas"], cfg["level"], seed,
                                               runs["blocks"][run])["y"]
        row.update({key: v, f"{key}_lo": lo, f"{key}_hi": hi})
        return v

    def filtered(z):
        return apply(family, value, z, model, fs_hz, cfg["vb_iterations"])

    z = runs["constant"]
    statuses.append(metrics.filter_status(ratio("var_ratio", "constant", z, filtered(z))))
    if runs.get("changing") is not None:
        zc, ref = runs["changing"]
        yc = filtered(zc)
        max_lag = samples(cfg["max_lag_s"], fs_hz)
        row["lag_ms"] = metrics.error_decomposition(yc[b:], ref[b:], fs_hz, max_lag)["lag_ms"]
        row["added_lag_ms"] = row["lag_ms"] - runs["raw_lag_ms"]
        err = ratio("err_var_ratio", "changing", zc - ref, yc - ref)
        # Only a lost ramp or a non-finite error: a long lag makes a large error ratio, not a divergence.
        statuses.append(metrics.filter_status(err, row["lag_ms"], MS_PER_S * max_lag / fs_hz, np.inf))
    else:
        row.update(err_var_ratio=np.nan, err_var_ratio_lo=np.nan, err_var_ratio_hi=np.nan)
        statuses.append(NOT_AVAILABLE)
    if runs.get("long") is not None:
        zl = runs["long"]
        statuses.append(metrics.filter_status(ratio("long_var_ratio", "long", zl, filtered(zl))))
    else:
        row.update(long_var_ratio=np.nan, long_var_ratio_lo=np.nan, long_var_ratio_hi=np.nan)
    row["status"] = "; ".join(dict.fromkeys(s for s in statuses if s != "ok")) or "ok"
    return row


def sweep(runs: dict, models: dict, fs_hz: float, cfg: dict) -> list[dict]:
    """Every family at every setting (and the paper's points), one row each: filter,
    model_source, knob, setting, value, lag_ms, added_lag_ms, var_ratio, err_var_ratio, long_var_ratio
    (each ratio with _lo, _hi: its bootstrap interval), status, paper_point, causal.

    ``runs``: {"constant": z, "changing": (z, ref) or None, "long": z or None} (deg/s);
    ``models``: {source: :func:`kalman.filter_model` dict}, in config order; ``cfg``: the
    ``tradeoff`` config with ``burn_in_s``, ``max_lag_s`` and ``vb_iterations``."""
    runs = prepare_runs(runs, fs_hz, cfg)
    # The adaptive-R filters' and the smoother's state model: the first ARIMA source.
    first = [s for s, m in models.items() if m.get("kind") != "gmwm"][:1]
    jobs = []
    for family in FAMILIES:
        sources = list(models) if family in PER_SOURCE else [NO_MODEL] if family in LOWPASS else first
        for source in sources:
            jobs += [(family, source, v, False) for v in knob_grid(family, cfg, fs_hz)]
    for source, m in models.items():  # the paper's configurations
        jobs += [("kf", source, m["r_static"] / m["q"], True), ("akf", source, 1.0, True)]
    rows = []
    for i, (family, source, value, paper_point) in enumerate(jobs):
        model = models.get(source, {})
        rows.append({"filter": family, "model_source": source, "knob": KNOBS[family],
                     "setting": "paper configuration" if paper_point else setting_label(family, value),
                     "value": float(value),
                     **measure(family, value, runs, model, fs_hz, cfg, cfg["seed"] + i),
                     "paper_point": paper_point, "causal": family in CAUSAL})
    mark_frontier(rows)
    return rows


def eligible(r: dict) -> bool:
    """A frontier candidate: causal, 'ok', with a measured lag and variance ratio. A lag
    counts by its size (:func:`delay`)."""
    return (r["causal"] and r["status"] == "ok" and np.isfinite(r["added_lag_ms"])
            and np.isfinite(r["var_ratio"]))


def delay(r: dict) -> float:
    """The size of the lag a setting adds: a causal filter that seems to lead the raw record
    (a negative lag, e.g. an adaptive filter thrown by the profile's corners) is as far from
    it as one that lags by as much, and no nearer a lag budget."""
    return abs(r["added_lag_ms"])


def curves(rows: list[dict]) -> dict:
    """The grid rows (not the paper points) that are frontier candidates, per (filter,
    model source), in order of lag."""
    out: dict = {}
    for r in rows:
        if eligible(r) and not r["paper_point"]:
            out.setdefault((r["filter"], r["model_source"]), []).append(r)
    return {k: sorted(v, key=delay) for k, v in out.items()}


def at_equal_lag(curve: list[dict], lag_ms: float) -> float:
    """A family curve's variance ratio at a lag of size ``lag_ms``: its log ratio
    interpolated in :func:`delay` between its settings (the family tuned to that lag); NaN
    outside their range."""
    lag_ms = abs(lag_ms)
    if len(curve) < 2 or not delay(curve[0]) <= lag_ms <= delay(curve[-1]):
        return float("nan")
    log_v = [np.log(r["var_ratio"]) for r in curve]
    return float(np.exp(np.interp(lag_ms, [delay(r) for r in curve], log_v)))


def frontier_at(rows: list[dict], lag_ms: float) -> tuple[float, str]:
    """The least constant-rate variance ratio any causal family reaches at a lag of at most
    ``lag_ms``: a grid setting lagging no more, or a family's curve at that lag
    (:func:`at_equal_lag`). Returns (ratio, "filter (model source)" that reaches it)."""
    best, who = np.inf, ""
    for (f, source), curve in curves(rows).items():
        name = f if source == NO_MODEL else f"{f} ({source})"
        for v in [r["var_ratio"] for r in curve if delay(r) <= abs(lag_ms)] + [at_equal_lag(curve, lag_ms)]:
            if np.isfinite(v) and v < best:
                best, who = v, name
    return float(best), who


def mark_frontier(rows: list[dict]) -> None:
    """Set ``on_frontier``: a candidate whose variance ratio no family beats at its lag or
    less (:func:`frontier_at`; the Pareto frontier of lag against constant-rate variance)."""
    for r in rows:
        r["on_frontier"] = bool(eligible(r)
                                and r["var_ratio"] <= frontier_at(rows, r["added_lag_ms"])[0] * (1 + 1e-9))


def best_within(rows: list[dict], lag_ms: float) -> dict | None:
    """The candidate setting of least variance ratio among those lagging at most ``lag_ms``."""
    cand = [r for r in rows if eligible(r) and delay(r) <= lag_ms]
    return min(cand, key=lambda r: r["var_ratio"]) if cand else None


def paper_points(rows: list[dict]) -> list[dict]:
    """The rows of the paper's own KF and A-KF configurations."""
    return [r for r in rows if r["paper_point"]]


def lag_budget(rows: list[dict], budgets_ms: list[float]) -> list[dict]:
    """For each lag budget (of added lag, :func:`delay`) and each paper point: the best
    candidate within the budget (filter, model source, setting, lag, variance ratio with its
    interval) and the paper
    point against it (its lag, ratio and interval, whether it is within the budget, and
    paper / best). Without a changing-rate run every row says so in ``status``."""
    out = []
    for budget in budgets_ms:
        best = best_within(rows, budget)
        for p in paper_points(rows):
            row = {"budget_ms": budget, "best_filter": "", "best_model_source": "", "best_setting": "",
                   "best_lag_ms": np.nan, "best_added_lag_ms": np.nan, "best_var_ratio": np.nan,
                   "best_var_ratio_lo": np.nan,
                   "best_var_ratio_hi": np.nan}
            if best is not None:
                row |= {"best_filter": best["filter"], "best_model_source": best["model_source"],
                        "best_setting": best["setting"], "best_lag_ms": best["lag_ms"],
                        "best_added_lag_ms": best["added_lag_ms"],
                        "best_var_ratio": best["var_ratio"], "best_var_ratio_lo": best["var_ratio_lo"],
                        "best_var_ratio_hi": best["var_ratio_hi"]}
            within = bool(np.isfinite(p["added_lag_ms"]) and delay(p) <= budget)
            row |= {"paper_filter": p["filter"], "paper_model_source": p["model_source"],
                    "paper_lag_ms": p["lag_ms"], "paper_added_lag_ms": p["added_lag_ms"],
                    "paper_var_ratio": p["var_ratio"],
                    "paper_var_ratio_lo": p["var_ratio_lo"], "paper_var_ratio_hi": p["var_ratio_hi"],
                    "paper_within_budget": within,
                    "paper_over_best": p["var_ratio"] / row["best_var_ratio"],
                    "status": NOT_AVAILABLE if not np.isfinite(p["added_lag_ms"]) else
                    "ok" if best is not None else "no filter within the budget"}
            out.append(row)
    return out


def verdicts(rows: list[dict]) -> list[dict]:
    """For each paper point: the frontier at its lag (:func:`frontier_at`) and the point's
    ratio over it (> 1: above the frontier, by that factor; <= 1: on it), whether the
    frontier lies inside the point's interval, and the first-order low-pass at equal lag
    (its ratio and the point's over it)."""
    out = []
    lp = curves(rows).get(("lowpass1", NO_MODEL), [])
    for p in paper_points(rows):
        lag = p["added_lag_ms"]
        front, who = frontier_at(rows, lag) if np.isfinite(lag) else (np.nan, "")
        lp_v = at_equal_lag(lp, lag) if np.isfinite(lag) else np.nan
        out.append({"filter": p["filter"], "model_source": p["model_source"], "lag_ms": p["lag_ms"],
                    "added_lag_ms": lag,
                    "var_ratio": p["var_ratio"], "var_ratio_lo": p["var_ratio_lo"],
                    "var_ratio_hi": p["var_ratio_hi"], "status": p["status"],
                    "on_frontier": p["on_frontier"], "frontier_var_ratio": front, "frontier_filter": who,
                    "over_frontier": p["var_ratio"] / front,
                    "frontier_in_interval": bool(p["var_ratio_lo"] <= front <= p["var_ratio_hi"]),
                    "lowpass1_at_equal_lag": lp_v, "over_lowpass1": p["var_ratio"] / lp_v})
    return out


def experiment_intervals(run: dict, experiment: str, fs_hz: float, burn_in_s: float, replicas: int,
                         level: float, seed: int, raw_block: int | None = None) -> list[dict]:
    """Bootstrap intervals of one filtered run's ratios (the filter stage's file contents:
    raw, kf, akf, ref): KF/raw, A-KF/raw, A-KF/KF of the variance after the burn-in (constant
    rate, long run) or of the error variance against ``ref`` (changing rate), and of the
    difference A-KF/raw - KF/raw, all from the same blocks. ``exceeds_interval``: the
    interval of the difference excludes 0 (the two filters differ by more than the noise
    of this record); never when the two outputs agree to round-off (``identical``: a flat
    variance model makes the A-KF the KF). ``raw_block``: the raw series' block length, if known (returned as
    ``raw_block`` of every row)."""
    b = samples(burn_in_s, fs_hz)
    s = {k: np.asarray(run[k], dtype=float)[b:] for k in ("raw", "kf", "akf")}
    if experiment == "changing":
        ref = np.asarray(run["ref"], dtype=float)[b:]
        s = {k: v - ref for k, v in s.items()}
    v = {k: metrics.error_variance(x) for k, x in s.items()}
    identical = bool(np.max(np.abs(s["akf"] - s["kf"])) <= 1e-9 * np.sqrt(v["raw"]))
    if raw_block is None:
        raw_block = bootstrap.block_length(s["raw"])
    iv = bootstrap.ratio_intervals({"kf": s["kf"], "akf": s["akf"]}, s["raw"], replicas, level, seed,
                                   raw_block)
    rep = iv["replicas"]
    est = {"kf_over_raw": v["kf"] / v["raw"], "akf_over_raw": v["akf"] / v["raw"],
           "akf_over_kf": v["akf"] / v["kf"]}
    est["akf_minus_kf_over_raw"] = est["akf_over_raw"] - est["kf_over_raw"]
    ivs = {"kf_over_raw": iv["kf"], "akf_over_raw": iv["akf"],
           "akf_over_kf": bootstrap.percentile(rep[:, 1] / rep[:, 0], level),
           "akf_minus_kf_over_raw": bootstrap.percentile(rep[:, 1] - rep[:, 0], level)}
    measure_name = "error variance" if experiment == "changing" else "variance"
    rows = []
    for name, e in est.items():
        lo, hi = ivs[name]
        rows.append({"experiment": experiment, "measure": measure_name, "ratio": name, "estimate": e,
                     "lo": lo, "hi": hi, "level": level, "block_samples": iv["block"],
                     "raw_block": raw_block, "n": s["raw"].size, "replicas": replicas,
                     "identical": identical,
                     "exceeds_interval": (not identical and not lo <= 0.0 <= hi)
                     if name == "akf_minus_kf_over_raw" else ""})
    return rows


def stage(runs: dict, models: dict, filtered: list[dict], fs_hz: float, cfg: dict) -> dict:
    """The trade-off stage of one dataset: {"tradeoff": :func:`sweep` rows, "lag_budget":
    :func:`lag_budget` rows, "verdicts": :func:`verdicts` rows, "intervals":
    :func:`experiment_intervals` rows of every filtered run}. ``filtered``: the filter
    stage's runs, each {"experiment", "log", "model_source", ``**file contents``}."""
    rows = sweep(runs, models, fs_hz, cfg)
    intervals, raw_blocks = [], {}  # every model source's run of a log has the same raw series
    for i, f in enumerate(filtered):
        key = (f["experiment"], f["log"])
        iv = experiment_intervals(f, f["experiment"], fs_hz, cfg["burn_in_s"], cfg["bootstrap_replicas"],
                                  cfg["level"], cfg["seed"] + 100_000 + i, raw_blocks.get(key))
        raw_blocks[key] = iv[0]["raw_block"]
        intervals += [{"log": f["log"], "model_source": f["model_source"], **r} for r in iv]
    return {"tradeoff": rows, "lag_budget": lag_budget(rows, cfg["budgets_ms"]),
            "verdicts": verdicts(rows), "intervals": intervals}
