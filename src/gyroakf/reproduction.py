"""Paper-versus-pipeline comparison: every number of the paper, ours, and why they differ.

:func:`comparison` takes the paper's numbers (``reported_numbers.yaml``) and a dict of this
dataset's results (plain numbers and small tables, gathered by the report script) and
returns one row per reported number. Explanations are formatted from the results, never
written by hand; where an experiment is missing the row says so.
"""

from __future__ import annotations

import math

import numpy as np

from .names import FILTER_NAMES
from .paper import printed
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

    table1 {rate: var}; variance {coef_rps, v0, v40}; paper_variance {v0, v40};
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
    t = r.get("table1")
    sim = r.get("sim")
    out = []
    for e in paper["table1_variance"]:
        ours = None if t is None else t.get(float(e["rate_dps"]))
        if ours is None:
            note = NA if t is None else "rate not measured in this dataset"
        elif sim:
            note = "simulator calibrated to this raw variance; ratio is sampling scatter"
        else:
            note = ""
        eq1 = float(evaluate(np.asarray(r["paper_eq1_rps"]), e["rate_dps"])) if "paper_eq1_rps" in r else None
        out.append(_row("Table 1", f"variance at {e['rate_dps']:g} deg/s", e["variance"], ours, eq1,
                        note=note))
    return out


def _eq1(paper, r):
    c = paper["variance_model"]["coefficients"]
    v = r.get("variance")
    out = []
    for i in (4, 3, 2, 1, 0):
        ours = None if v is None or len(v["coef_rps"]) <= i else v["coef_rps"][i]
        if i == 4:
            note = "w in rad/s (the only unit in which Eq. 1 fits Table 1)"
        elif i == 1 and v and "max_curve_diff" in v:
            note = (f"the odd and small terms are poorly determined by 18 noisy variances; as curves the "
                    f"two models differ by at most {v['max_curve_diff']:.4f} (deg/s)^2 over the measured "
                    f"rates (fit RMSE {v['fit_rmse']:.4f}), see Fig. 1")
        else:
            note = ""
        out.append(_row("Eq. 1", f"c{i} (w in rad/s)", c[f"c{i}"], ours, note=note))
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
    out.append(_row("Eq. 2-4, 9-10, Fig. 4", "difference order d", ts["d"], a["d"]))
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
        window = f"{r['movmean_window_s']:g}-s " if "movmean_window_s" in r else ""
        extra["raw"] = (f"slow drift dominates: around a centred {window}moving mean the raw variance "
                        f"is {mm['fitted']['raw']:.4f}")
        extra["KF / raw"] = (f"a random-walk state model passes drift through; around the moving mean "
                             f"KF/raw is {mm['fitted']['kf'] / mm['fitted']['raw']:.1%} (fitted), "
                             f"{mm['paper']['kf'] / mm['paper']['raw']:.1%} (paper model)"
                             if "paper" in mm else "")
    rows = _three("Long term (2 h)", p, lg, extra=extra)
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


def _sensor(paper, r):
    s = paper["sensor"]
    nz = r.get("noise")
    if nz is None:
        return [_row("Sec. 4.1", "bias stability (deg/h)", s["bias_stability_dph"], None, note=NA)]
    return [_row("Sec. 4.1", "bias stability (deg/h)", s["bias_stability_dph"], nz["B_ieee"],
                 note=nz.get("note", ""))]


def replication_section(summary: list[dict]) -> list[str]:
    """Markdown lines: does A-KF differ from KF beyond replication noise, per experiment?"""
    names = {"constant": "constant rate (Table 2)", "changing": "changing rate", "long": "long term"}
    out = ["", "## Replication noise (Monte Carlo over simulator seeds)", "",
           "A-KF and KF differ beyond replication noise where the 95 % interval of A-KF / KF "
           "excludes 1.", "",
           "| experiment | model | A-KF / KF mean | 95 % interval | excludes 1? |",
           "|---|---|---:|---|---|"]
    for r in summary:
        q = r["quantity"]
        if not q.endswith("_akf_over_kf"):
            continue
        exp, source = q.split("_")[:2]
        out.append(f"| {names.get(exp, exp)} | {source} | {r['mean']:.6f} | "
                   f"{r['lo']:.6f} - {r['hi']:.6f} | {'yes' if r['akf_differs_from_kf'] else 'no'} |")
    for r in summary:
        if r["quantity"].startswith("adev_"):
            _, source, lo, hi, _ = r["quantity"].split("_")
            out.append(f"| ADEV A-KF/KF, tau {lo}-{hi} s | {source} | {r['mean']:.6f} | "
                       f"{r['lo']:.6f} - {r['hi']:.6f} | {'yes' if r['akf_differs_from_kf'] else 'no'} |")
    n = summary[0]["replicates"] if summary else 0
    out += ["", f"{n} replicates; every ratio with its interval is in tables/monte_carlo_summary.csv."]
    return out


def baselines_section(rows: list[dict]) -> list[str]:
    """Markdown lines: is the A-KF better than other adaptive filters and than a low-pass
    filter with the same lag? From the baselines table."""
    names = FILTER_NAMES
    cols = [c for c in ("constant_var_ratio", "long_var_ratio", "changing_err_var_ratio", "changing_lag_ms")
            if c in rows[0]]
    head = {"constant_var_ratio": "constant: var / raw", "long_var_ratio": "long: var / raw",
            "changing_err_var_ratio": "changing: error var / raw", "changing_lag_ms": "changing: lag (ms)"}
    out = ["", "## Beyond the paper: other filters on the same experiments", "",
           "| model | filter | " + " | ".join(head[c] for c in cols) + " |",
           "|---|---|" + "---:|" * len(cols)]
    for r in rows:
        out.append(f"| {r['model_source']} | {names.get(r['filter'], r['filter'])} | "
                   + " | ".join("" if not np.isfinite(r[c]) else f"{r[c]:.4g}" for c in cols) + " |")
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
    section = None
    for r in rows:
        if r["section"] != section:
            section = r["section"]
            out += ["", f"## {section}", "",
                    "| quantity | paper | ours (fitted) | ratio | ours (paper model) | ratio "
                    "| why they differ |",
                    "|---|---:|---:|---:|---:|---:|---|"]
        out.append(f"| {r['quantity']} | {r['paper']} | {cell(r['ours'], r['percent'])} | "
                   f"{f(r['ratio'])} | {cell(r['ours_paper_model'], r['percent'])} | "
                   f"{f(r['ratio_paper_model'])} | {r['explanation']} |")
    out += extra or []
    out += ["", "## Typos and inconsistencies in the paper, and what the pipeline does", ""]
    out += [f"- {x}" for x in inconsistencies]
    return "\n".join(out) + "\n"


def inconsistencies(paper_v40_over_v0: float, paper: dict) -> list[str]:
    """The paper's typos and contradictions, each with its resolution here; the numbers are
    the paper's own (``paper``: reported_numbers) or computed from them."""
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
        "Sec. 2.2 lists the rates without +-120 deg/s, Table 1 includes them; the simulated dataset "
        "has all 18 rates of Table 1.",
        "Fig. 2 (a photograph of the equipment) cannot be reproduced; Fig. 3 (the experimental "
        "scheme) is the pipeline's own rule graph (`snakemake --rulegraph`).",
    ]
