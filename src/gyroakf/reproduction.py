"""Paper-versus-pipeline comparison: every number of the paper, ours, and why they differ.

:func:`comparison` takes the paper's numbers (``reported_numbers.yaml``) and a dict of this
dataset's results (plain numbers and small tables, gathered by the report script) and
returns one row per reported number. Explanations are formatted from the results, never
written by hand; where an experiment is missing the row says so.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from . import markdown
from .metrics import filter_status
from .names import FILTER_NAMES
from .paper import printed
from .units import S_PER_H
from .variance import evaluate

NA = "not available for this dataset"


def pct(x) -> str:
    return "" if x is None or not np.isfinite(x) else f"{100 * x:.1f}%"


def _row(section, quantity, paper, ours=None, ours_paper_model=None, note="", paper_text=None,
         percent=False):
    def ratio(v):
        ok = v is not None and np.isfinite(v) and paper not in (None, 0)
        return v / paper if ok else None
    return {"section": section, "quantity": quantity,
            "paper": paper_text if paper_text is not None else printed(paper),
            "paper_value": paper, "ours": ours, "ratio": ratio(ours),
            "ours_paper_model": ours_paper_model, "ratio_paper_model": ratio(ours_paper_model),
            "explanation": note, "percent": percent}


def comparison(paper: dict, r: dict) -> list[dict]:
    """Rows for every reported number. ``r`` keys (any may be missing):

    table1 {rate: var}; variance {var_coef_rps, v0, v40}; paper_variance {v0, v40};
    table2_rate_dps (the constant rate of this dataset's Table 2, default 40);
    arima {n, d, ar, arima, q, resid_min, resid_max, lag1, criterion, min_root};
    table2 / changing / long {source: {raw, kf, akf}} (variance or error variance);
    long_movmean {source: {raw, kf, akf}}; needed {source: {kf, akf}} (R/q each paper
    ratio needs); q {source}; r_static {source}; sim {scale_error, changing_ref_var, ...};
    adev_ratio {source: [r(0.01-1 s), r(100-1000 s)]}; adev_cover [[lo, hi], ...];
    noise {B, N} (fit on the raw long log).
    """
    rows = []
    rows += _table1(paper, r)
    rows += _eq1(paper, r)
    rows += _arima(paper, r)
    rows += _table2(paper, r)
    rows += _changing(paper, r)
    rows += _long(paper, r)
    rows += _sensor(paper, r)
    return rows


def _table1(paper, r):
    """One row per rate of the dataset and of the paper (union, in rate order)."""
    t = r.get("table1")
    sim = r.get("sim")
    by_paper = {float(e["rate_dps"]): e["variance"] for e in paper["table1_variance"]}
    rates = sorted(set(by_paper) | set(t or {}))
    out = []
    for rate in rates:
        ours = None if t is None else t.get(rate)
        pv = by_paper.get(rate)
        if ours is None:
            note = NA if t is None else "rate not measured in this dataset"
        elif pv is None:
            note = "rate not in the paper's Table 1"
        elif sim:
            note = "simulator calibrated to this raw variance; ratio is sampling scatter"
        else:
            note = ""
        eq1 = float(evaluate(np.asarray(r["paper_eq1_rps"]), rate)) if "paper_eq1_rps" in r else None
        out.append(_row("Table 1", f"variance at {rate:g} deg/s", pv, ours, eq1, note=note,
                        paper_text=None if pv is not None else "(not in the paper)"))
    return out


def _eq1(paper, r):
    c = paper["variance_model"]["coefficients"]
    v = r.get("variance")
    out = []
    for i in (4, 3, 2, 1, 0):
        ours = None if v is None or len(v["var_coef_rps"]) <= i else v["var_coef_rps"][i]
        if i == 4:
            note = "w in rad/s (the only unit in which Eq. 1 fits Table 1)"
        elif i == 1 and v and "max_curve_diff" in v and "n_rates" in v:
            note = (f"the odd and small terms are poorly determined by {v['n_rates']} noisy "
                    f"variance{'s' if v['n_rates'] != 1 else ''}; as curves the "
                    f"two models differ by at most {v['max_curve_diff']:.4f} (deg/s)^2 over the measured "
                    f"rates (fit RMSE {v['fit_rmse']:.4f}), see Fig. 1")
        else:
            note = ""
        out.append(_row("Eq. 1", f"c{i} (w in rad/s)", c[f"c{i}"], ours, note=note))
    if v and "order" in v:
        out.append(_row("Eq. 1", "order of V(w)", 4, v["order"], note=v.get("order_reason", "")))
    pv = r.get("paper_variance")
    if v and pv:
        out.append(_row("Eq. 1", "V(40 deg/s) / V(0)", None, v["v40"] / v["v0"],
                        pv["v40"] / pv["v0"], paper_text="(implied, not printed)",
                        note=f"the A-KF's R at 40 deg/s is only {100 * (pv['v40'] / pv['v0'] - 1):.1f} % "
                             f"(paper model) / {100 * (v['v40'] / v['v0'] - 1):.1f} % (fitted) above the "
                             "KF's, so the two filters can barely differ at a constant 40 deg/s"))
    return out


def _arima(paper, r):
    ts = paper["time_series_model"]
    a = r.get("arima")
    out = []
    if a is None:
        return [_row("Eq. 2-4, 9-10, Fig. 4", "AR / ARIMA model", None, None,
                     paper_text="AR(3), d = 1", note=NA)]
    boundary = (" - the largest order searched: the criterion keeps improving, as it does for a "
                "process no finite AR represents") if a["n"] == a["max_n"] else ""
    order_note = (f"{a['criterion'].upper()} over AR(1..{a['max_n']}) chose n = {a['n']}{boundary}; "
                  f"differenced data have lag-1 autocorrelation {a['lag1']:.2f} (-0.5 = over-differenced "
                  "white noise, an MA(1) unit root)") if a["n"] != 3 else ""
    out.append(_row("Eq. 2-4, 9-10, Fig. 4", "AR order n", 3, a["n"], note=order_note))
    out.append(_row("Eq. 2-4, 9-10, Fig. 4", "difference order d", ts["d"], a["d"],
                    note=a.get("d_reason", "")))
    for i, p in enumerate(ts["ar"]):
        ours = a["ar"][i] if i < len(a["ar"]) else None
        out.append(_row("Eq. 2-4, 9-10, Fig. 4", f"phi_{i + 1} (Eq. 9)", p, ours,
                        note=order_note and "different model order: coefficients not comparable"))
    exact = np.polynomial.polynomial.polymul(np.r_[1.0, -np.asarray(ts["ar"])], [1.0, -1.0])
    for i, p in enumerate(ts["arima_expanded"]):
        notes = []
        if not math.isclose(-exact[i + 1], p, abs_tol=5e-4):
            notes.append(f"exact expansion of Eq. 9 gives {-exact[i + 1]:.3f}; the paper's {p} is rounding")
        if a["n"] != 3:
            notes.append(f"ours is ARIMA({a['n']},{a['d']},0): not comparable term by term")
        note = "; ".join(notes)
        ours = a["arima"][i] if i < len(a["arima"]) else None
        out.append(_row("Eq. 2-4, 9-10, Fig. 4", f"Phi_{i + 1} (Eq. 10)", p, ours, note=note))
    lo, hi = ts["residual_variance_range"]
    q_note = (f"our residual variance is {a['q'] / r['raw40']:.0%} of the raw variance: the data are "
              "nearly unpredictable from their past, so q is close to R (the paper's "
              f"{printed(ts['process_noise_q'])} is "
              f"{ts['process_noise_q'] / paper['constant_rate_40dps']['raw_variance']:.0%} "
              "of its raw variance)") if r.get("raw40") else ""
    pm = a.get("paper_resid")
    pm_note = (f"the paper's ARIMA(3,1,0) applied to these data leaves {pm['mean']:.4f}, "
               f"{pm['mean'] / r['raw40']:.1f}x the raw variance: Eq. 10 does not describe them"
               if pm and r.get("raw40") else "")
    out.append(_row("Eq. 2-4, 9-10, Fig. 4", "residual variance, smallest", lo, a["resid_min"],
                    pm and pm["min"]))
    out.append(_row("Eq. 2-4, 9-10, Fig. 4", "residual variance, largest", hi, a["resid_max"],
                    pm and pm["max"], note=pm_note))
    out.append(_row("Eq. 2-4, 9-10, Fig. 4", "process noise q", ts["process_noise_q"], a["q"],
                    pm and pm["mean"], note=q_note))
    return out


def _three(section, paper, ours: dict | None, needed=None, extra=None, kind="variance"):
    """raw / KF / A-KF rows and their ratios, fitted and paper model side by side."""
    keys = {"raw": "raw_" + kind, "kf": "kf_" + kind, "akf": "akf_" + kind}
    if ours is None:
        return [_row(section, f"{k} {kind}", paper[v], None, None, note=NA) for k, v in keys.items()]
    f, p = ours.get("fitted"), ours.get("paper")

    def get(src, k):
        return None if src is None else src[k]

    rows = [_row(section, f"{k} {kind}", paper[v], get(f, k), get(p, k),
                 note=(extra or {}).get(k, "")) for k, v in keys.items()]
    ratios = [("KF / raw", "kf", "raw"), ("A-KF / raw", "akf", "raw"), ("A-KF / KF", "akf", "kf")]
    printed_pct = paper.get("printed_percent", {})
    for name, a, b in ratios:
        pv = paper[keys[a]] / paper[keys[b]]
        text = printed_pct.get(f"{a}_over_{b}", pct(pv))
        rows.append(_row(section, name, pv, f and f[a] / f[b], p and p[a] / p[b],
                         paper_text=text, note=(extra or {}).get(name, ""), percent=True))
    return rows


def _table2(paper, r):
    t2 = r.get("table2")
    extra = {}
    if t2 and r.get("needed") and r.get("q"):
        n = r["needed"].get("paper", {})
        q, r0 = r["q"].get("paper"), r["r_static"].get("paper")
        if q and r0 and n:
            pp = paper["constant_rate_40dps"]["printed_percent"]
            extra["KF / raw"] = (f"paper model: R/q = {r0 / q:.1f} gives this; the paper's "
                                 f"{pp['kf_over_raw']} needs "
                                 f"R/q = {n['kf']:.2f} (R = {n['kf'] * q:.4f}), see the R/q sweep")
            extra["A-KF / KF"] = (f"the paper's A-KF ratio {pp['akf_over_raw']} needs "
                                  f"R/q = {n['akf']:.2f}, i.e. "
                                  f"R_A-KF/R_KF = {n['akf'] / n['kf']:.1f}; Eq. 1 gives "
                                  f"{r['paper_variance']['v40'] / r['paper_variance']['v0']:.4f} at 40 deg/s")
    rate = r.get("table2_rate_dps", 40)
    label = "Table 2 (40 deg/s)" if rate == 40 else f"Table 2 (paper 40 deg/s, here {rate:g} deg/s)"
    return _three(label, paper["constant_rate_40dps"], t2, extra=extra)


def _changing(paper, r):
    extra = {}
    sim = r.get("sim")
    ch = r.get("changing")
    if ch and sim:
        floor = sim["scale_error"] ** 2 * sim["changing_ref_var"]
        extra["raw"] = (f"calibrated: a {100 * sim['scale_error']:.2f} % scale-factor error adds "
                        f"s^2 var(w) = {floor:.4f} to white noise")
        extra["KF / raw"] = (f"no filter removes the scale-factor error: error variance cannot fall "
                             f"below {floor:.4f} = {floor / ch['fitted']['raw']:.0%} of raw, whereas the "
                             "paper's KF reaches "
                             f"{paper['continuous_changing_rate']['printed_percent']['kf_over_raw']}, "
                             "so its raw error must have been mostly noise")
    a = r.get("arima")
    if ch and a and ch.get("fitted") and ch["fitted"]["kf"] > ch["fitted"]["raw"]:
        extra["A-KF / raw"] = (f"above 100 % with the fitted model: its AR coefficients sum to "
                               f"{sum(a['ar']):.2f}, so on a ramp it predicts the next difference as "
                               f"{sum(a['ar']):.1f}x the last one and the filter adds error; lag in "
                               "tables/changing_rate.csv")
    return _three("Changing rate", paper["continuous_changing_rate"], ch, extra=extra,
                  kind="error_variance")


def _long(paper, r):
    lg = r.get("long")
    p = paper["long_term_40dps_2h"]
    extra = {}
    mm = r.get("long_movmean")
    if lg and mm:
        extra["raw"] = drift_statement(lg["fitted"]["raw"], mm["fitted"]["raw"],
                                       r["movmean_window_s"])
        extra["KF / raw"] = (f"a random-walk state model passes drift through; around the moving mean "
                             f"KF/raw is {mm['fitted']['kf'] / mm['fitted']['raw']:.1%} (fitted), "
                             f"{mm['paper']['kf'] / mm['paper']['raw']:.1%} (paper model)"
                             if "paper" in mm else "")
    dur = r.get("long_duration_s")
    label = "Long term (paper 2 h" + (f", here {duration_text(dur)})" if dur else ")")
    rows = _three(label, p, lg, extra=extra)
    ar = r.get("adev_ratio")
    for i, (key, label) in enumerate((("tau_0.01_to_1_s", "0.01-1 s"), ("tau_100_to_1000_s", "100-1000 s"))):
        pv = p["adev_ratio_akf_over_kf"][key]
        if ar is None:
            rows.append(_row("Fig. 9", f"mean A-KF/KF ADEV, tau {label}", pv, None,
                             paper_text=f"{100 * pv:.2f}%", note=NA, percent=True))
            continue
        cov = r["adev_cover"][i]
        note = (f"tau covered: {cov[0]:g}-{cov[1]:g} s" if np.all(np.isfinite(cov))
                else "the record is too short for this tau range")
        rows.append(_row("Fig. 9", f"mean A-KF/KF ADEV, tau {label}", pv,
                         ar.get("fitted", [None, None])[i], ar.get("paper", [None, None])[i],
                         paper_text=f"{100 * pv:.2f}%", note=note, percent=True))
    return rows


def duration_text(seconds: float) -> str:
    """A duration as a person writes it: 45 s, 30 min, 2 h, 2.8 h."""
    if seconds < 120:
        return f"{seconds:.3g} s"
    if seconds < 2 * S_PER_H - 60:
        return f"{seconds / 60:.3g} min"
    return f"{seconds / S_PER_H:.3g} h"


def drift_statement(raw_var: float, movmean_var: float, window_s: float) -> str:
    """What the moving-mean variance says about slow drift, from the two numbers: its share
    of the raw variance is 1 - var(y - moving mean) / var(y)."""
    share = 1.0 - movmean_var / raw_var
    what = ("slow drift dominates" if share > 0.5 else
            "slow drift is a minor part" if share > 0.05 else "slow drift is negligible")
    return (f"{what}: around a centred {window_s:g}-s moving mean the raw variance is "
            f"{movmean_var:.4f}, {max(share, 0.0):.0%} below its variance about the mean")


def _sensor(paper, r):
    s = paper["sensor"]
    nz = r.get("noise")
    if nz is None:
        return [_row("Sec. 4.1", "bias stability (deg/h)", s["bias_stability_dph"], None, note=NA)]
    return [_row("Sec. 4.1", "bias stability (deg/h)", s["bias_stability_dph"], nz["B_ieee"],
                 note=nz.get("note", ""))]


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
          str(q["spikes_removed"]), str(q["gaps"]), str(q["dropped_by_window"])] for q in quality),
        ["log", "kind", "samples", "duration", "logged (Hz)", "effective (Hz)", "quantisation step (deg/s)",
         "spikes removed", "gaps", "dropped by window"], "llrrrrrrrr")
    held = [q for q in quality if q["hold_samples"] > 1]
    for h in sorted({q["hold_samples"] for q in held}):
        ids = [q["log"] for q in held if q["hold_samples"] == h]
        out += ["", f"Sample-and-hold in {len(ids)} log(s) ({', '.join(ids)}): the sensor updates "
                f"every {h} logged samples, so the effective rate is {held[0]['logged_rate_hz'] / h:.4g} Hz, "
                f"below the logged {held[0]['logged_rate_hz']:.4g} Hz. The differenced series is zero "
                f"except at every {h}th sample, so an AR model of it carries its weight at lags "
                f"{h}, {2 * h}, {3 * h}, ...: the AR order, coefficients and q describe the logger's hold, "
                "not the sensor's noise. Log at the sensor's rate, or decimate to it, before modelling."]
    coarse = [q for q in quality if np.isfinite(q.get("quantisation_over_sd", np.nan))
              and q["quantisation_over_sd"] > 0.5]
    if coarse:
        out += ["", f"Coarse quantisation in {len(coarse)} log(s) ({', '.join(q['log'] for q in coarse)}): "
                f"steps of up to {max(q['quantisation_step_dps'] for q in coarse):.3g} deg/s against an "
                "output standard deviation below twice that; the variances include the rounding "
                "(q^2/12 for a uniform error)."]
    if cal:
        out += ["", "Gyro against the reference, y = b + sign scale w (least squares, Newey-West "
                "standard errors):", ""]
        out += markdown.table(
            ([c["log"], f"{c['bias_dps']:.4g} +- {c['bias_se_dps']:.2g}",
              f"{c['scale']:.5g} +- {c['scale_se']:.2g}", f"{c['sign']:+d}", "yes" if c["applied"] else "no"]
             for c in cal),
            ["log", "bias (deg/s)", "scale", "sign", "applied before filtering"], "lrrrl")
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
            ([f"{r['rate_dps']:g}", str(r["n"]), f"{r['var_dps2']:.4g}",
              g(r["rate_table_var_dps2"], ".4g") + (f" ({r['rate_table']})" if np.isfinite(
                  r["rate_table_var_dps2"]) else ""), g(r["over_rate_table"], ".3f")] for r in residual),
            ["rate (deg/s)", "n", "residual variance", "rate table", "ratio"], "rrrrr")
    return out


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


def render_markdown(rows: list[dict], title: str, inconsistencies: list[str],
                    extra: list[str] | None = None, lead: list[str] | None = None) -> str:
    """The comparison as a Markdown document; ``lead`` paragraphs come first (the summary of
    the sensor hypotheses)."""

    def f(x):
        return "" if x is None or (isinstance(x, float) and not np.isfinite(x)) else f"{x:.4g}"

    def cell(x, percent):
        return pct(x) if percent and x is not None else f(x)

    out = [f"# {title}", ""]
    for paragraph in lead or []:
        out += [paragraph, ""]
    q_text = next((r["paper"] for r in rows if r["quantity"] == "process noise q"), "as printed")
    out += ["Paper value as printed; ours with the fitted model (this dataset's AR order, "
            f"coefficients, q and V(w)) and with the paper's model (Eq. 10, q = {q_text}, Eq. 1); "
            "ratio = ours / paper.", ""]
    for section, group in itertools.groupby(rows, key=lambda r: r["section"]):
        out += ["", f"## {section}", ""]
        out += markdown.table(
            ([r["quantity"], r["paper"], cell(r["ours"], r["percent"]), f(r["ratio"]),
              cell(r["ours_paper_model"], r["percent"]), f(r["ratio_paper_model"]), r["explanation"]]
             for r in group),
            ["quantity", "paper", "ours (fitted)", "ratio", "ours (paper model)", "ratio", "why they differ"],
            "lrrrrrl")
    out += extra or []
    out += ["", "## Typos and inconsistencies in the paper, and what the pipeline does", ""]
    out += [f"- {x}" for x in inconsistencies]
    return "\n".join(out) + "\n"


def inconsistencies(paper_v40_over_v0: float, paper: dict, n_rates: int = 18) -> list[str]:
    """The paper's typos and contradictions, each with its resolution here; the numbers are
    the paper's own (``paper``: reported_numbers) or computed from them (``n_rates``: the
    number of rates of this dataset's Table 1)."""
    eq1 = np.array([float(paper["variance_model"]["coefficients"][f"c{i}"]) for i in range(5)])
    t1 = {float(e["rate_dps"]): e["variance"] for e in paper["table1_variance"]}
    w_max = max(t1)
    in_dps = float(np.polynomial.polynomial.polyval(w_max, eq1))
    ts = paper["time_series_model"]
    printed_phi2 = ts["arima_expanded"][1]
    exact = -np.polynomial.polynomial.polymul(np.r_[1.0, -np.asarray(ts["ar"], dtype=float)],
                                              [1.0, -1.0])[2]
    pp = paper["constant_rate_40dps"]["printed_percent"]
    return [
        "Eq. 1 / Eq. 8 give no unit for w. The coefficients reproduce Table 1 only with w in rad/s "
        f"(V({w_max:g} deg/s) = {float(evaluate(eq1, w_max)):.4f} vs {printed(t1[w_max])} measured; "
        f"in deg/s it would be {in_dps:.1e}). Rates are kept in "
        "deg/s and converted to rad/s inside the variance model.".replace("e+0", "e"),
        f"Eq. 10 prints {printed(printed_phi2)} for the second coefficient; expanding Eq. 9 gives "
        f"{exact:.3f} exactly. The pipeline expands by polynomial multiplication.",
        "The printed transition matrix Phi has five rows; for ARIMA(3,1,0) it is the 4x4 companion "
        "matrix (the stray row is dropped).",
        "Eq. 5 writes the measurement as Z_k = H X_{k-1} + V_k; the filter (and Sec. 4.3.2, 'the "
        "current moment output') measures the current state: z_k = H X_k + v_k.",
        f"Table 2: at 40 deg/s Eq. 1 gives R/R(0) = {paper_v40_over_v0:.4f}, so KF and A-KF use almost "
        f"the same R and should give almost the same variance, yet the paper reports {pp['kf_over_raw']} "
        f"vs {pp['akf_over_raw']}. "
        "The pipeline runs the method as written and reports what comes out; the R/q sweep shows "
        "which R each printed ratio would have needed.",
        "Sec. 2.2 lists the rates without +-120 deg/s, Table 1 includes them (18 rates); this "
        f"dataset has {n_rates} rate{'s' if n_rates != 1 else ''}.",
        "Fig. 2 (a photograph of the equipment) cannot be reproduced; Fig. 3 (the experimental "
        "scheme) is the pipeline's own rule graph (`snakemake --rulegraph`).",
    ]


def _overlap(a: tuple, b: tuple) -> bool:
    return a[0] <= b[1] and b[0] <= a[1]


def noise_model_section(comparison: list[dict], terms: list[dict], selection: list[dict],
                        n_scales: dict) -> list[str]:
    """Markdown lines: per axis of the IMU stage's log, the IEEE 952 reading, the Allan joint
    fit and the terms the GMWM model implies side by side (noise_model_comparison.csv), where
    their intervals do not overlap, the GMWM model selected with its parameters
    (gmwm_terms.csv) and its margin (gmwm_selection.csv), and whether any candidate fits the
    WV within its intervals (objective against ``n_scales`` {axis: scales})."""
    out = ["", "## Noise model: IEEE 952 reading, Allan joint fit and GMWM side by side", "",
           "The IMU stage's log, every axis. N, Q, K, R as each estimator gives them (GMWM: from its "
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
        distinct = [s for s in sel if s["wvic"] - chosen["wvic"] > tol]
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
