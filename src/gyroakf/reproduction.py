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
from .names import FILTER_NAMES, paper_point_name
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

    table1 {rate: var}; table1_source ('rate table' or 'aligned residual'); variance
    {var_coef_rps, v0, v40, source}; paper_variance {v0, v40};
    table2_rate_dps (the constant rate of this dataset's Table 2, default 40);
    arima {n, d, ar, arima, q, resid_min, resid_max, lag1, criterion, min_root};
    table2 / changing / long {source: {raw, kf, akf}} (variance or error variance);
    long_movmean {source: {raw, kf, akf}}; needed {source: {kf, akf}} (R/q each paper
    ratio needs); q {source}; r_static {source}; sim {scale_error, changing_ref_var, ...};
    changing_decomp {source: {series: changing_rate.csv row}} (lag, bias, noise shares);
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
        elif r.get("table1_source") == "aligned residual":
            note = ("no rate table: the aligned residual of the changing-rate logs in the bin around this "
                    "rate" + ("" if pv is not None else "; rate not in the paper's Table 1"))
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
    if v and "source" in v:
        what = {"rate_table": "Table 1 of the rate-table logs (constant-rate, else long)",
                "residual": "Table 1 from the aligned residual of the changing-rate logs, binned by rate"}
        out.append(_row("Eq. 1", "V(w) fitted to", None, None, paper_text="Table 1 (rate table)",
                        note=f"{what.get(v['source'], v['source'])} (variance_model.source: "
                             f"{v.get('source_configured', v['source'])})"))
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
    if t2 and r.get("table2_note"):
        extra["raw"] = r["table2_note"]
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
    dec = r.get("changing_decomp")
    for key, series in (("raw", "raw"), ("KF / raw", "kf"), ("A-KF / raw", "akf")):
        sources = list(dec or {})[:1] if series == "raw" else list(dec or {})  # raw: one series
        notes = [cause_note(dec[src][series], src) for src in sources if series in dec[src]]
        if notes:
            extra[key] = "; ".join(filter(None, [extra.get(key, ""), *notes]))
    return _three("Changing rate", paper["continuous_changing_rate"], ch, extra=extra,
                  kind="error_variance")


def cause_note(d: dict, source: str) -> str:
    """Why a series' changing-rate error is what it is, from its error decomposition
    (:func:`metrics.error_decomposition`, a row of changing_rate.csv): the lag, bias and noise
    shares of its mean square, the largest named, and the error once its own lag is removed."""
    shares = {"lag": d["lag_share"], "noise": d["noise_share"], "bias": d["bias_share"]}
    largest = max(shares, key=lambda k: shares[k] if np.isfinite(shares[k]) else -1)
    who = "raw" if d["series"] == "raw" else f"{source} model"
    text = (f"{who}: lag {d['lag_ms']:.3g} ms {pct(shares['lag'])}, noise {pct(shares['noise'])}, "
            f"bias {pct(shares['bias'])} of the error's mean square, mostly {largest}")
    if d["series"] != "raw":
        text += (f"; with each series' own lag removed the error is {pct(d['lag_removed_over_raw'])} "
                 "of the raw one's")
    return text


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
          str(q.get("spikes", 0)), str(q["spikes_removed"]), str(q["gaps"]), str(q["dropped_by_window"])]
         for q in quality),
        ["log", "kind", "samples", "duration", "logged (Hz)", "effective (Hz)", "quantisation step (deg/s)",
         "spikes found", "spikes removed", "gaps", "dropped by window"], "llrrrrrrrrr")
    spiky = [q for q in quality if q.get("spikes", 0) and not q["spikes_removed"]]
    if spiky:
        out += ["", f"Spikes (lone samples far from both neighbours) were found and kept in "
                f"{len(spiky)} log(s) ({', '.join(q['log'] for q in spiky)}): they are in every "
                "variance and model of those logs; `despike_sigma` in the manifest replaces them."]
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
    from .calibration import delay_consistency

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
                        n_scales: dict, log: dict | None = None) -> list[str]:
    """Markdown lines: per axis of the IMU stage's log, the IEEE 952 reading, the Allan joint
    fit and the terms the GMWM model implies side by side (noise_model_comparison.csv), where
    their intervals do not overlap, the GMWM model selected with its parameters
    (gmwm_terms.csv) and its margin (gmwm_selection.csv), and whether any candidate fits the
    WV within its intervals (objective against ``n_scales`` {axis: scales}). ``log``: the
    IMU stage's {id, kind, rate_dps}, named in the text."""
    log = log or {}
    which = (f" (`{log['id']}`, {log['rate_dps']:g} deg/s"
             + ("; the constant-rate log nearest 0 deg/s, as the dataset has no long log)"
                if log.get("kind") == "constant" else ")") if log.get("id") else "")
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
