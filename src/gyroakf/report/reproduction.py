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

from gyroakf.common.paper import printed
from gyroakf.common.units import S_PER_H
from gyroakf.noise.variance import evaluate

from . import markdown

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
