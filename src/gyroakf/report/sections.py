"""The reproduction report's sections beside the paper's numbers, as Markdown lines: the data
(quality, calibration, logs), the Monte Carlo replicates, the baselines, the noise-versus-lag
trade-off, every model source and the noise models side by side.

Every sentence is formatted from the tables it describes, never written by hand.
"""

from __future__ import annotations

import numpy as np

from gyroakf.common.names import FILTER_NAMES, paper_point_name
from gyroakf.experiments.metrics import filter_status

from . import markdown
from .reproduction import duration_text, pct


def data_section(quality: list[dict], cal: list[dict], residual: list[dict] | None,
                 scale_tolerance: float) -> list[str]:
    """Markdown lines: the data-quality table with what each quirk does to the models, the
    calibration against each reference, and Table 1 from the binned residual (None: no
    changing-rate log)."""
    def g(x, spec="", blank=""):
        return blank if not np.isfinite(x) else f"{x:{spec}}"

    out = ["", "## Data", ""]
    out += markdown.table(
        ([q["log"], q["kind"], str(q["n"]), duration_text(q["duration_s"]), g(q["logged_rate_hz"], ".4g"),
          g(q["effective_rate_hz"], ".4g"), g(q["quantisation_step_dps"], ".3g", "continuous"),
          str(q.get("spikes", 0)), str(q["spikes_removed"]), str(q["gaps"]), str(q["dropped_by_window"])]
         for q in quality),
        ["log", "kind", "samples", "duration", "logged (Hz)", "effective (Hz)", "quantisation step (deg/s)",
         "spikes found", "spikes removed", "gaps", "dropped by window"], "llrrrrrrrrr")
    spiky = [q for q in quality if q.get("spikes", 0) and not q["spikes_removed"]]
    if spiky:
        out += ["", f"Spikes (lone samples far from both neighbours) were found and kept in "
                f"{len(spiky)} log(s) ({', '.join(q['log'] for q in spiky)}): they are in every "
                "variance and model of those logs; `despike_sigma` in the manifest replaces them."]
    held = [q for q in quality if q["hold_samples"] > 1 and q.get("decimated")]
    for h in sorted({q["hold_samples"] for q in held}):
        logs = [q for q in held if q["hold_samples"] == h]
        for rate in sorted({q["modelled_rate_hz"] for q in logs}):
            ids = [q["log"] for q in logs if q["modelled_rate_hz"] == rate]
            out += ["", f"Sample-and-hold in {len(ids)} log(s) ({', '.join(ids)}): held {h} samples; "
                    f"modelled at {rate:.4g} Hz, the sensor's rate (one logged sample per hold, "
                    f"{logs[0]['logged_rate_hz']:.4g} Hz logged): every stage after ingest, the AR "
                    "model among them, sees the sensor's samples (`reader: {decimate_hold: false}` keeps "
                    "the logged ones)."]
    held = [q for q in quality if q["hold_samples"] > 1 and not q.get("decimated")]
    for h in sorted({q["hold_samples"] for q in held}):
        ids = [q["log"] for q in held if q["hold_samples"] == h]
        out += ["", f"Sample-and-hold in {len(ids)} log(s) ({', '.join(ids)}): the sensor updates "
                f"every {h} logged samples, so the effective rate is {held[0]['logged_rate_hz'] / h:.4g} Hz, "
                f"below the logged {held[0]['logged_rate_hz']:.4g} Hz. The differenced series is zero "
                f"except at every {h}th sample, so an AR model of it carries its weight at lags "
                f"{h}, {2 * h}, {3 * h}, ...: the AR order, coefficients and q describe the logger's hold, "
                "not the sensor's noise. Log at the sensor's rate, or let ingest decimate to it (the "
                "manifest's `reader: {decimate_hold: false}` keeps the logged samples)."]
    coarse = [q for q in quality if np.isfinite(q.get("quantisation_over_sd", np.nan))
              and q["quantisation_over_sd"] > 0.5]
    if coarse:
        out += ["", f"Coarse quantisation in {len(coarse)} log(s) ({', '.join(q['log'] for q in coarse)}): "
                f"steps of up to {max(q['quantisation_step_dps'] for q in coarse):.3g} deg/s against a "
                "noise standard deviation (a motion log's: of its residual) below twice that; the "
                "variances include the rounding (q^2/12 for a uniform error)."]
    if cal:
        out += ["", "Gyro against the reference, y = b + sign scale w(t - d) (least squares, the delay d "
                "searched by cross-correlation and refined by a fractional shift of the reference; "
                "Newey-West standard errors):", ""]
        out += markdown.table(
            ([c["log"], f"{c['bias_dps']:.4g} +- {c['bias_se_dps']:.2g}",
              f"{c['scale']:.5g} +- {c['scale_se']:.2g}", f"{c['sign']:+d}",
              f"{c['delay_ms']:.3g} +- {c['delay_se_ms']:.2g}" if np.isfinite(c.get("delay_ms", np.nan))
              else "",
              "yes" if c["applied"] else "no"]
             for c in cal),
            ["log", "bias (deg/s)", "scale", "sign", "delay (ms)", "applied before filtering"], "lrrrrl")
        out += delay_lines(cal)
        bad = [c["log"] for c in cal if c["sign"] < 0 or abs(c["scale"] - 1) > scale_tolerance]
        if bad:
            out += ["", f"Check the reference unit and sign of {', '.join(bad)}: a negative sign or a "
                    f"scale further than {scale_tolerance:g} from 1 is how a unit or sign mix-up shows."]
    if residual is not None and not residual:
        out += ["", "Table 1 from the residual of the changing-rate logs: no reference-rate bin holds "
                "enough samples (manifest residual_variance: bin_width_dps, min_samples)."]
    if residual:
        out += ["", f"Table 1 from the residual ({residual[0]['source']}), against the rate table:", ""]
        out += markdown.table(
            ([f"{r['rate_dps']:g}", str(r["n"]), f"{r['var_dps2']:.4g} +- {r.get('var_se_dps2', np.nan):.2g}",
              g(r.get("var_unaligned_dps2", np.nan), ".4g"), pct(r.get("rate_of_change_share", np.nan)),
              g(r.get("var_per_ms2_dps2", np.nan), ".3g"),
              g(r["rate_table_var_dps2"], ".4g") + (f" ({r['rate_table']})" if np.isfinite(
                  r["rate_table_var_dps2"]) else ""), g(r["over_rate_table"], ".3f")] for r in residual),
            ["rate (deg/s)", "n", "aligned residual variance", "without the delay", "rate-of-change share",
             "added per ms^2 of offset", "rate table", "ratio"], "rrrrrrrr")
        if "var_per_ms2_dps2" in residual[0]:
            worst = max(residual, key=lambda r: r["var_per_ms2_dps2"])
            out += ["", "Variances in (deg/s)^2. A remaining offset of d ms between gyro and reference adds "
                    "(dw/dt)^2 d^2 to a bin's variance, the 'added per ms^2' column times d^2: up to "
                    f"{worst['var_per_ms2_dps2']:.3g} (deg/s)^2 per ms^2 (at {worst['rate_dps']:g} deg/s); "
                    "the fitted delay's own uncertainty adds at most "
                    f"{max(r['delay_se_var_dps2'] for r in residual):.2g} (deg/s)^2. The rate-of-change "
                    "share is the part of the unaligned residual variance that the alignment removed."]
    return out


def delay_lines(cal: list[dict]) -> list[str]:
    """Markdown lines: is the gyro's time offset one delay across the rig's runs
    (:func:`calibration.delay_consistency`), and how much of it is the logger's hold."""
    from gyroakf.io.calibration import delay_consistency

    rows = [c for c in cal if np.isfinite(c.get("delay_ms", np.nan))]
    if not rows:
        return []
    c = delay_consistency([r["delay_ms"] for r in rows], [r["delay_se_ms"] for r in rows])
    if c["runs"] == 0:
        return []
    out = []
    lag = "lags" if c["mean_ms"] >= 0 else "leads"
    if c["runs"] == 1:
        out.append(f"The gyro {lag} the reference by {abs(c['mean_ms']):.3g} +- {c['se_ms']:.2g} ms "
                   "(one run).")
    elif c["consistent"]:
        out.append(f"One delay across the {c['runs']} runs: the gyro {lag} the reference by "
                   f"{abs(c['mean_ms']):.3g} +- {c['se_ms']:.2g} ms (weighted mean; the runs agree within "
                   f"their standard errors, chi^2 = {c['chi2']:.3g} on {c['runs'] - 1} dof).")
    else:
        out.append(f"The delay differs between the {c['runs']} runs ({c['min_ms']:.3g} to {c['max_ms']:.3g} "
                   f"ms; chi^2 = {c['chi2']:.3g} on {c['runs'] - 1} dof, beyond their standard errors): "
                   "each run is aligned with its own.")
    held = [r for r in rows if r.get("hold_delay_ms", 0) > 0]
    if held:
        out.append(f"Of it, sample-and-hold accounts for {held[0]['hold_delay_ms']:.3g} ms in "
                   f"{', '.join(r['log'] for r in held)} (a value held h samples is on average (h - 1) / 2 "
                   "samples old); the rest is the sensor's and the loggers'.")
    limit = [r["log"] for r in rows if r.get("delay_at_limit")]
    if limit:
        out.append(f"The delay of {', '.join(limit)} is at the end of the search range: widen "
                   "calibration.max_delay_ms.")
    return ["", " ".join(out)]


def logs_section(summaries: dict, logs: dict) -> list[str]:
    """Markdown lines: how many logs of each kind were analysed, and for the changing-rate and
    long experiments the mean, min and max of each ratio over their logs (the comparison
    above uses the first log, as the paper has one run of each)."""
    names = {"constant": "constant-rate", "changing": "changing-rate", "long": "long"}
    counts = ", ".join(f"{len(v)} {names[k]} log{'s' if len(v) != 1 else ''}" for k, v in logs.items())
    out = ["", "## Every log", "", f"Analysed: {counts}."]
    for kind, rows in summaries.items():
        ids = logs.get(kind, [])
        out += ["", f"{names[kind].capitalize()} logs ({', '.join(ids)}): the tables above use "
                f"{ids[0] if ids else 'none'}; over all {len(ids)}:", ""]
        out += markdown.table(
            ([r["model_source"], r.get("series", r.get("metric")), r["ratio"], f"{r['mean']:.4g}",
              f"{r['min']:.4g}", f"{r['max']:.4g}"] for r in rows),
            ["model", "series / metric", "ratio", "mean", "min", "max"], "lllrrr")
    return out


def replication_section(summary: list[dict]) -> list[str]:
    """Markdown lines: does A-KF differ from KF beyond replication noise, per experiment?"""
    names = {"constant": "constant rate (Table 2)", "changing": "changing rate", "long": "long term"}
    out = ["", "## Replication noise (Monte Carlo over simulator seeds)", "",
           "A-KF and KF differ beyond replication noise where the 95 % interval of A-KF / KF "
           "excludes 1.", ""]

    def cells(what, source, r):
        return [what, source, f"{r['mean']:.6f}", f"{r['lo']:.6f} - {r['hi']:.6f}",
                "yes" if r["akf_differs_from_kf"] else "no"]

    rows = [cells(names.get(q.split("_")[0], q.split("_")[0]), q.split("_")[1], r)
            for r in summary if (q := r["quantity"]).endswith("_akf_over_kf")]
    rows += [cells(f"ADEV A-KF/KF, tau {q.split('_')[2]}-{q.split('_')[3]} s", q.split("_")[1], r)
             for r in summary if (q := r["quantity"]).startswith("adev_")]
    out += markdown.table(rows, ["experiment", "model", "A-KF / KF mean", "95 % interval", "excludes 1?"],
                          "llrll")
    n = summary[0]["replicates"] if summary else 0
    out += ["", f"{n} replicates; every ratio with its interval is in tables/monte_carlo_summary.csv."]
    return out


def baselines_section(rows: list[dict], max_lag_ms: float | None = None) -> list[str]:
    """Markdown lines: is the A-KF better than other adaptive filters and than a low-pass
    filter with the same lag? From the baselines table. A filter whose ratio diverged or whose
    lag sits at the search limit is flagged (:func:`metrics.filter_status`), not given as a ratio."""
    names = FILTER_NAMES
    cols = [c for c in ("constant_var_ratio", "long_var_ratio", "changing_err_var_ratio", "changing_lag_ms")
            if c in rows[0]]
    head = {"constant_var_ratio": "constant: var / raw", "long_var_ratio": "long: var / raw",
            "changing_err_var_ratio": "changing: error var / raw", "changing_lag_ms": "changing: lag (ms)"}
    out = ["", "## Beyond the paper: other filters on the same experiments", ""]
    flagged, table = [], []
    for r in rows:
        lag = r.get("changing_lag_ms")
        cells = []
        for c in cols:
            if not np.isfinite(r[c]):
                cells.append("")
                continue
            status = "ok" if c == "changing_lag_ms" else filter_status(
                r[c], lag if c.startswith("changing") else None, max_lag_ms)
            if status != "ok":
                flagged.append(f"{names.get(r['filter'], r['filter'])} ({r['model_source']}, "
                               f"{head[c].split(':')[0]}): {status}")
            cells.append(f"{r[c]:.4g}" if status == "ok" else f"**{status}**")
        table.append([r["model_source"], names.get(r["filter"], r["filter"]), *cells])
    out += markdown.table(table, ["model", "filter", *(head[c] for c in cols)], "ll" + "r" * len(cols))
    if flagged:
        out += ["", "Not given as ratios: " + "; ".join(dict.fromkeys(flagged)) + "."]
    if rows[0].get("logs"):
        out += ["", f"Runs compared (the first log of each experiment): {rows[0]['logs']}."]
    if "constant_var_ratio" in cols and any(r["filter"] == "lowpass_iir" for r in rows):
        for source in dict.fromkeys(r["model_source"] for r in rows):
            by = {r["filter"]: r for r in rows if r["model_source"] == source}
            a, lp = by["akf"]["constant_var_ratio"], by["lowpass_iir"]["constant_var_ratio"]
            verdict = "better" if a < lp else "worse"
            out.append(f"\n{source} model: at the A-KF's own lag ({by['akf']['changing_lag_ms']:.0f} ms on "
                       f"the changing run) a first-order low-pass leaves {lp:.3g} of the raw variance at the "
                       f"constant rate, the A-KF {a:.3g}: the A-KF is {verdict} than a plain low-pass at "
                       "equal lag.")
    return out


def _iv(v, lo, hi) -> str:
    """A ratio with its interval: 0.148 [0.142, 0.155]."""
    if v is None or not np.isfinite(v):
        return ""
    return f"{v:.3g} [{lo:.3g}, {hi:.3g}]" if np.isfinite(lo) and np.isfinite(hi) else f"{v:.3g}"


def tradeoff_section(verdicts: list[dict], budgets: list[dict], intervals: list[dict],
                     level: float) -> list[str]:
    """Markdown lines: the paper's KF and A-KF against the noise-lag frontier of every filter
    family (tables/tradeoff_verdicts.csv), the lag budgets (tables/lag_budget.csv), and the
    bootstrap intervals of the filtered ratios (tables/intervals.csv), each sentence from
    those tables."""
    names = {"kf": "KF", "akf": "A-KF"}
    out = ["", "## Beyond the paper: noise against lag (every filter family)", ""]
    pc = f"{100 * level:.0f} %"
    for v in verdicts:
        who = "The " + paper_point_name(names[v["filter"]], v["model_source"])
        if not np.isfinite(v["added_lag_ms"]):
            kept = _iv(v["var_ratio"], v["var_ratio_lo"], v["var_ratio_hi"])
            out.append(f"- {who} keeps {kept} of the raw "
                       f"variance ({pc} interval); {v['status']}, so its place on the frontier is not known.")
            continue
        over = v["over_frontier"]
        where = ("on the frontier" if v["on_frontier"] else
                 f"{over:.3g}x above the frontier ({v['frontier_filter']} reaches "
                 f"{v['frontier_var_ratio']:.3g} "
                 "at that lag or less)")
        if not v["on_frontier"]:
            where += (", within its interval" if v["frontier_in_interval"] else ", beyond its interval")
        lp = v["over_lowpass1"]
        lp_text = ("no first-order low-pass setting spans that lag" if not np.isfinite(lp) else
                   f"a first-order low-pass of equal lag keeps {v['lowpass1_at_equal_lag']:.3g}: the "
                   f"{names[v['filter']]} keeps {lp:.3g}x as much noise"
                   + (f" ({abs(lp - 1) * 100:.0f} % {'less' if lp < 1 else 'more'})" if 0.5 < lp < 2 else ""))
        raw_lag = v["lag_ms"] - v["added_lag_ms"]
        out.append(f"- {who} adds {v['added_lag_ms']:.3g} ms of lag on the changing-rate run "
                   f"({v['lag_ms']:.3g} ms measured, the raw record's {raw_lag:.3g} ms) and keeps "
                   f"{_iv(v['var_ratio'], v['var_ratio_lo'], v['var_ratio_hi'])} of the raw variance at the "
                   f"constant rate ({pc} interval): {where}; {lp_text}.")
    first = budgets[0]["paper_model_source"] if budgets else ""
    rows = [b for b in budgets if b["paper_model_source"] == first]
    if rows and any(np.isfinite(b["paper_added_lag_ms"]) for b in rows):
        out += ["", "Lag budgets: the least noise within each budget (causal filters), and the paper's "
                f"filters ({first} model) against it (tables/lag_budget.csv).", ""]
        by = {}
        for b in rows:
            by.setdefault(b["budget_ms"], {})[b["paper_filter"]] = b
        table = []
        for budget, d in by.items():
            b = next(iter(d.values()))
            best = "none"
            if isinstance(b["best_filter"], str):  # empty (read as NaN) when nothing is within the budget
                source = "" if b["best_model_source"] == "none" else f" ({b['best_model_source']})"
                best = f"{b['best_filter']}{source}, {b['best_setting']}"
            lag = "" if not np.isfinite(b["best_added_lag_ms"]) else f"{b['best_added_lag_ms']:.3g}"
            cells = [f"{budget:g}", best, lag,
                     _iv(b["best_var_ratio"], b["best_var_ratio_lo"], b["best_var_ratio_hi"])]
            for f in ("kf", "akf"):
                p = d.get(f)
                cells.append("" if p is None else ("within, " if p["paper_within_budget"] else "over, ")
                             + f"{p['paper_over_best']:.3g}x")
            table.append(cells)
        out += markdown.table(table, ["budget (ms added)", "best filter, setting", "its added lag (ms)",
                                      f"its var ratio [{pc}]", "paper KF: budget, / best",
                                      "paper A-KF: budget, / best"], "rlrrrr")
    if intervals:
        out += ["", f"Intervals on this record ({pc} moving-block bootstrap, raw, KF and A-KF resampled "
                "together; tables/intervals.csv). The last column: is the A-KF's difference from the KF "
                "larger than its interval?", ""]
        runs: dict = {}
        for r in intervals:
            runs.setdefault((r["experiment"], r["log"], r["model_source"]), {})[r["ratio"]] = r
        table = []
        for (experiment, log, source), by in runs.items():
            d = by["akf_minus_kf_over_raw"]
            verdict = ("identical to round-off" if d["identical"] in (True, "True") else
                       ("yes" if d["exceeds_interval"] in (True, "True") else "no")
                       + f": {d['estimate']:.3g} [{d['lo']:.3g}, {d['hi']:.3g}]")
            table.append([f"{experiment} ({d['measure']})", log, source,
                          *(_iv(by[k]["estimate"], by[k]["lo"], by[k]["hi"])
                            for k in ("kf_over_raw", "akf_over_raw", "akf_over_kf")),
                          f"{d['block_samples']}", verdict])
        out += markdown.table(table, ["experiment", "log", "model", "KF / raw", "A-KF / raw", "A-KF / KF",
                                      "block", "A-KF/raw - KF/raw beyond its interval?"], "lllrrrrl")
    return out


def sources_section(r: dict) -> list[str]:
    """Markdown lines: KF/raw, A-KF/raw and A-KF/KF of every model source on each experiment
    the dataset has (``r``'s table2, changing, long: {source: {raw, kf, akf}}), so that a
    source the comparison tables above do not show (gmwm) stands beside fitted and paper."""
    experiments = (("table2", "constant rate (variance)"), ("changing", "changing rate (error variance)"),
                   ("long", "long term (variance)"))
    pairs = (("kf", "raw"), ("akf", "raw"), ("akf", "kf"))
    rows = [[label, source, *(f"{v[a] / v[b]:.4g}" for a, b in pairs)]
            for key, label in experiments for source, v in (r.get(key) or {}).items()]
    if not rows:
        return []
    out = ["", "## Every model source on each experiment", "",
           "The tables above set the fitted model beside the paper's; here every configured state "
           "model, gmwm (the IMU stage's GMWM noise model with a random-walk rate, docs: the method "
           "page) included, on the first log of each experiment:", ""]
    return out + markdown.table(rows, ["experiment", "model source", "KF / raw", "A-KF / raw", "A-KF / KF"],
                                "llrrr")


def _overlap(a: tuple, b: tuple) -> bool:
    return a[0] <= b[1] and b[0] <= a[1]


def noise_model_section(comparison: list[dict], terms: list[dict], selection: list[dict],
                        n_scales: dict, log: dict | None = None) -> list[str]:
    """Markdown lines: per axis of the IMU stage's log, the IEEE 952 reading, the Allan joint
    fit and the terms the GMWM model implies side by side (noise_model_comparison.csv), where
    their intervals do not overlap, the GMWM model selected with its parameters
    (gmwm_terms.csv) and its margin (gmwm_selection.csv), and whether any candidate fits the
    WV within its intervals (objective against ``n_scales`` {axis: scales}). ``log``: the
    IMU stage's {id, kind, rate_dps, records: the ids of the logs it pooled}, named in the text."""
    log = log or {}
    pooled = log.get("records", [])[1:]
    which = (f" (`{log['id']}`, {log['rate_dps']:g} deg/s"
             + ("; the constant-rate log nearest 0 deg/s, as the dataset has no long log)"
                if log.get("kind") == "constant" else ")") if log.get("id") else "")
    if pooled:
        which = (f"s (the {len(pooled) + 1} long logs at {log['rate_dps']:g} deg/s, "
                 + ", ".join(f"`{i}`" for i in log["records"]) + ", pooled as records of one sensor)")
    out = ["", "## Noise model: IEEE 952 reading, Allan joint fit and GMWM side by side", "",
           f"The IMU stage's log{which}, every axis. N, Q, K, R as each estimator gives them (GMWM: from its "
           "WN, QN, RW and DR processes), with intervals; a blank where an estimator has no such term. "
           "B is the Allan model's flicker term; the GMWM model has Gauss-Markov processes instead "
           "(listed below). Tables: tables/noise_model_comparison.csv, gmwm_terms.csv, "
           "gmwm_selection.csv.", ""]

    def cell(r, m):
        v = r[f"{m}_value"]
        if not np.isfinite(v) or (m == "fit" and v == 0):
            return ""
        lo, hi = r[f"{m}_lo"], r[f"{m}_hi"]
        return f"{v:.4g} [{lo:.3g}, {hi:.3g}]" if np.isfinite(lo) and np.isfinite(hi) else f"{v:.4g}"

    rows, notes = [], []
    for r in comparison:
        cells = [cell(r, m) for m in ("ieee952", "fit", "gmwm")]
        if any(cells):
            rows.append([r["axis"], r["term"], r["unit"], *cells])
        have = {m: (r[f"{m}_lo"], r[f"{m}_hi"]) for m in ("ieee952", "fit", "gmwm")
                if np.isfinite(r[f"{m}_value"]) and r[f"{m}_value"] > 0
                and np.isfinite(r[f"{m}_lo"]) and np.isfinite(r[f"{m}_hi"])}
        names = {"ieee952": "IEEE 952 reading", "fit": "Allan joint fit", "gmwm": "GMWM"}
        for a, b in (("ieee952", "gmwm"), ("fit", "gmwm"), ("ieee952", "fit")):
            if a in have and b in have and not _overlap(have[a], have[b]):
                notes.append(f"axis {r['axis']} {r['term']}: the {names[a]} ({r[f'{a}_value']:.4g}) and the "
                             f"{names[b]} ({r[f'{b}_value']:.4g}) disagree (intervals apart)")
        for m in ("ieee952", "fit"):
            if m in have and "gmwm" not in have and r["term"] in "NK":
                proc = {"N": "WN", "K": "RW"}[r["term"]]
                notes.append(f"axis {r['axis']} {r['term']}: the {names[m]} gives {r[f'{m}_value']:.4g} "
                             f"{r['unit']}; the GMWM model selected has no {proc}")
    out += markdown.table(rows, ["axis", "term", "unit", "IEEE 952 reading", "Allan joint fit", "GMWM"],
                          "lll" + "r" * 3)
    out.append("")
    for axis in dict.fromkeys(t["axis"] for t in selection):
        sel = [s for s in selection if s["axis"] == axis]
        chosen = next(s for s in sel if s["selected"])
        tol = 1e-4 * max(1.0, abs(chosen["wvic"]))  # select()'s tie: the same fit, a process more at 0
        # a fit ranked as a smaller model (its nested model named; NaN or '' when none) is no rival
        distinct = [s for s in sel if s["wvic"] - chosen["wvic"] > tol
                    and not (isinstance(s.get("nested"), str) and s["nested"])]
        nxt = min(distinct, key=lambda s: s["wvic"]) if distinct else None
        margin = (f"next distinct fit {nxt['model']} by {nxt['wvic'] - chosen['wvic']:+.3g}" if nxt
                  else "no other distinct fit")
        idle = sorted({t["process"] for t in terms if t["axis"] == axis and t.get("max_share", 1.0) < 0.01})
        idle_text = (f" {', '.join(idle)} contribute{'s' if len(idle) == 1 else ''} under 1 % of the "
                     "model's WV at every scale (collapsed: the data hold no such process beside the "
                     "others)." if idle else "")
        params = "; ".join(f"{t['process']} {t['parameter']} = {t['value']:.4g} "
                           f"[{t['lo']:.3g}, {t['hi']:.3g}] {t['unit']}" for t in terms if t["axis"] == axis)
        j = n_scales[axis]
        fits = (f"its objective {chosen['objective']:.4g} over {j} scales is "
                + ("within what the WV intervals allow" if chosen["objective"] <= 2 * j else
                   f"{chosen['objective'] / j:.3g} times the number of scales: no candidate sum fits this WV "
                   "within its intervals, the selected one is the least misfit"))
        out.append(f"- axis {axis}: GMWM selected **{chosen['model']}** of {len(sel)} candidates "
                   f"(WVIC {chosen['wvic']:.4g}; {margin}); {fits}. {params}.{idle_text}")
    if notes:
        out += ["", "Where they disagree: " + "; ".join(notes) + "."]
    return out
