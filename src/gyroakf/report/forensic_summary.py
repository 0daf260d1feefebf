"""The forensics of the paper's filtered numbers across the sensor hypotheses, in words: for
each printed number, what explains it on each simulated dataset (:mod:`gyroakf.report.forensic`),
as summary sentences, a table and a Markdown page.

Every sentence is formatted from the forensic rows, never written by hand.
"""

from __future__ import annotations

import numpy as np

from . import markdown
from .forensic import verdicts


def _param_text(r: dict) -> str:
    """'R = ... (...x the method's ...; q = ... at the method's R)' for a parameter row."""
    return (f"R = {r['r_mean_dps2']:.3g} ({r['r_factor']:.3g}x the method's "
            f"{r['r_method_dps2']:.3g}; q = {r['q_equiv_dps2']:.2g} at the method's R)")


def _reach_text(v: dict) -> str:
    lo, hi = v["reach"]
    if not (np.isfinite(lo) and np.isfinite(hi)):
        return "the record has no tau in the printed range"
    side = "below the lowest" if v["target"] < lo else "above the highest"
    return (f"no parameter value reaches it: {v['target']:.3g} is {side} ratio any value gives "
            f"({lo:.3g} to {hi:.3g})")


def _flat_text(v: dict, tolerance: float) -> str:
    """A note when every parameter value gives nearly the same number (it cannot tell
    filters apart), from the reachable range of the search."""
    if v["reach"] is None or not np.all(np.isfinite(v["reach"])):
        return ""
    lo, hi = v["reach"]
    if hi - lo > tolerance * abs(v["target"]):
        return ""
    return f" (which does not discriminate: every parameter value gives {lo:.4g} to {hi:.4g})"


def needed_text(v: dict) -> str:
    """What reproduces a printed number on one dataset, in words (no claim beyond the rows)."""
    if v["status"] == "as written":
        return f"the method as written gives {v['as_written']:.3g} (printed {v['target']:.3g})"
    parts = []
    if v["needed"]:
        parts.append(" or ".join(_param_text(r) for r in v["needed"][:2]))
    elif v["reach"] is not None:
        parts.append(_reach_text(v))
    if v["metrics"]:
        parts.append("the metric " + " or ".join(f"'{m}'" for m in v["metrics"]))
    return "; ".join(parts) if parts else "nothing tried reproduces it"


def summary(verdicts: dict, labels: dict, tolerance: float, mc_datasets: list[str]) -> list[str]:
    """Computed sentences: per hypothesis, which printed numbers it explains and how; which
    none explains and what the authors must then have done. ``verdicts``: {dataset:
    [verdict per printed number]}; ``labels``: {dataset: hypothesis description}."""
    out = []
    names = None
    for ds, vs in verdicts.items():
        names = [v["label"] for v in vs]
        by = {s: [v for v in vs if v["status"] == s] for s in ("as written", "parameter", "metric")}
        text = (f"Under the {labels[ds]} (`{ds}`), the method as written reproduces "
                f"{len(by['as written'])} of the {len(vs)} printed filtered numbers within "
                f"{tolerance:.0%}")
        text += (": " + ", ".join(v["label"] + _flat_text(v, tolerance) for v in by["as written"])
                 if by["as written"] else "")
        text += "."
        if by["parameter"]:
            text += (" With a parameter the paper's method could produce it also reproduces " +
                     "; ".join(f"{v['label']} ({_param_text(v['plausible'][0])})"
                               for v in by["parameter"]) + ".")
        if by["metric"]:
            text += (" Only with another metric definition: " +
                     "; ".join(f"{v['label']} ('{v['metrics'][0]}')" for v in by["metric"]) + ".")
        out.append(text)
    if names is None:
        return out
    vs_all = list(verdicts.values())
    unexplained = [i for i in range(len(names)) if all(vs[i]["status"] == "none" for vs in vs_all)]
    tuned = [i for i in unexplained if any(vs[i]["needed"] for vs in vs_all)]
    out_of_reach = [i for i in unexplained if i not in tuned]
    if not unexplained:
        out.append("Every printed filtered number is explained by at least one hypothesis.")
    if tuned:
        out.append(f"No hypothesis explains {', '.join(names[i] for i in tuned)} with the "
                   "paper's own parameters: to print them the authors must have run the filter "
                   "with an R (or q) outside what their Table 1 and Fig. 4 give: " + "; ".join(
                       f"{names[i]}: " + ", ".join(f"{needed_text(vs[i])} under `{ds}`"
                                                   for ds, vs in verdicts.items())
                       for i in tuned) + ".")
    if out_of_reach:
        def reach(v):
            lo, hi = v["reach"] if v["reach"] is not None else (np.nan, np.nan)
            return f"{lo:.3g}-{hi:.3g}" if np.isfinite(lo) and np.isfinite(hi) else "no tau in range"
        out.append("No hypothesis, no value of the filter parameter and no metric definition "
                   "tried gives " + "; ".join(
                       f"{names[i]} (printed {vs_all[0][i]['target']:.3g}; reachable " + ", ".join(
                           f"{reach(vs[i])} under `{ds}`" for ds, vs in verdicts.items()) + ")"
                       for i in out_of_reach) + ". For these the authors' records, or the way "
                   "they measured the numbers, must differ from what the paper describes.")
    if mc_datasets:
        out.append("Monte Carlo replicates ran on " + ", ".join(f"`{d}`" for d in mc_datasets)
                   + " only; the other hypotheses are single simulated records.")
    return out


def hypothesis_label(colour: str, arw_dpsh: float) -> str:
    """How the report names a simulated sensor hypothesis."""
    kind = "white-noise" if colour == "white" else "high-frequency (blue) noise"
    return f"{kind} hypothesis, ARW {arw_dpsh:.2f} deg/sqrt(h)"


STATUS_TEXT = {"as written": "yes, as written", "parameter": "yes, with that parameter",
               "metric": "only with another metric", "none": "no"}


def render_markdown(verdicts: dict, labels: dict, sentences: list[str], cfg: dict,
                    sweeps: dict | None = None) -> str:
    """results/hypotheses.md: the summary sentences, then one table per hypothesis, each
    with the cross-check of the Table 2 roots against the R/q sweep (``sweeps``: {dataset:
    {"kf"|"akf": R needed by the sweep}}, optional)."""
    out = ["# The paper's filtered numbers under each sensor hypothesis", ""]
    for sentence in sentences:
        out += [sentence, ""]
    out += [
           "For every filtered number the paper prints: our value with the method as written "
           f"(paper's Eq. 10, q = {cfg['q']:g}, R = V(0) for the KF, R_k = V(w_k) of Eq. 1 for the "
           "A-KF, as a ratio to raw or as the A-KF/KF ADEV ratio), the parameter that "
           "reproduces the printed ratio (root finding on the filter run: R for the KF, a in "
           "R_k = a V(w_k) for the A-KF, shown as the mean R_k), whether the paper's method "
           f"would produce that value (R within its Table 1 range {cfg['r_band'][0]:g}-"
           f"{cfg['r_band'][1]:g}, or the equivalent q within its Fig. 4 band "
           f"{cfg['q_band'][0]:g}-{cfg['q_band'][1]:g}), and the metric definitions that "
           f"reproduce it with the method as written. A value matches within "
           f"{cfg['tolerance']:.0%}. Every candidate with its value is in hypotheses.csv; "
           "the equations are in gyroakf.report.forensic.", ""]
    for ds, vs in verdicts.items():
        cells = []
        for v in vs:
            if v["needed"]:
                par = "; ".join(_param_text(r) for r in v["needed"])
                would = "; ".join("yes" if r["plausible"] else "no" for r in v["needed"])
            else:
                par = "none: " + _reach_text(v) if v["reach"] is not None else "none"
                would = ""
            cells.append([v["label"], f"{v['printed']:g}", f"{v['target']:.4g}", f"{v['as_written']:.4g}",
                          par, would, ", ".join(v["metrics"]), STATUS_TEXT[v["status"]]])
        out += [f"## `{ds}`: {labels[ds]}", ""]
        out += markdown.table(cells, ["printed number", "printed", "as ratio", "as written",
                                      "parameter that gives it", "method would produce it?",
                                      "metrics that give it", "explained?"], "lrrrllll")
        out.append("")
        sweep = (sweeps or {}).get(ds)
        if sweep:
            roots = {v["filter"]: v["needed"] for v in vs if v["number"].startswith("constant_rate")}
            out += ["Cross-check, Table 2: the R/q sweep (tables/sensitivity_needed.csv, fixed R, "
                    "paper model, grid interpolation) needs " + " and ".join(
                        f"R = {sweep[f]:.3g} for the {name}"
                        + (f" (root finding: {roots[f][0]['r_mean_dps2']:.3g})" if roots.get(f) else "")
                        for f, name in (("kf", "KF"), ("akf", "A-KF")) if f in sweep) + ".", ""]
    return "\n".join(out) + "\n"


def hypotheses(rows_by_dataset: dict, labels: dict, paper: dict, tolerance: float,
               mc_datasets: list[str], sweeps: dict | None = None) -> tuple[list[dict], list[str], str]:
    """Stage function of the cross-dataset table: (csv rows, summary sentences, Markdown)."""
    vs = {ds: verdicts(rows) for ds, rows in rows_by_dataset.items()}
    sentences = summary(vs, labels, tolerance, mc_datasets)
    t1 = [e["variance"] for e in paper["table1_variance"]]
    cfg = {"tolerance": tolerance, "r_band": (min(t1), max(t1)),
           "q": paper["time_series_model"]["process_noise_q"],
           "q_band": tuple(paper["time_series_model"]["residual_variance_range"])}
    table = [{"dataset": ds, "hypothesis": labels[ds], **r}
             for ds, rows in rows_by_dataset.items() for r in rows]
    return table, sentences, render_markdown(vs, labels, sentences, cfg, sweeps)
