"""reproduction.md: every number of the paper next to this dataset's, with the reasons; the
report's front-page sentences and figure, and its pages of the tables."""
import html

import numpy as np
import pandas as pd

from gyroakf.common import paper
from gyroakf.common.units import FLICKER_ADEV, MS_PER_S
from gyroakf.experiments import characterize, plotting, repeatability
from gyroakf.io import manifest
from gyroakf.io.results import read_json, save_figure, write_csv, write_text
from gyroakf.noise import variance
from gyroakf.pipeline.rulekit import run
from gyroakf.report import pages, reproduction, sections


def first_log(df):
    """The rows of the experiment's first log: the paper has one run of each experiment."""
    return df[df.log == df.log.iloc[0]] if "log" in df else df


def three(path, metric_col, metric="var"):
    """{source: {raw, kf, akf}} from a Table 2 / long-term / changing-rate table."""
    df = first_log(pd.read_csv(path))
    if "series" in df:  # changing-rate table: one row per series
        return {s: dict(zip(g.series, g.err_var)) for s, g in df.groupby("model_source")}
    df = df[df[metric_col] == metric]
    return {r.model_source: {"raw": r.raw, "kf": r.kf, "akf": r.akf} for r in df.itertuples()}


def main(smk):
    inp = smk.input
    has = lambda k: hasattr(inp, k)  # noqa: E731
    reported = paper.numbers()
    r = {}
    t1 = pd.read_csv(inp.table1)
    r["table1"] = dict(zip(t1.rate_dps.astype(float), t1.var_dps2))
    r["table1_source"] = t1.source.iloc[0] if "source" in t1 and len(t1) else "rate table"
    vm = read_json(inp.variance)
    var_coef_rps = np.asarray(vm["var_coef_rps"])
    r["variance"] = {"var_coef_rps": list(var_coef_rps),
                     "v0": float(variance.evaluate(var_coef_rps, 0.0, vm["floor_dps2"])),
                     "v40": float(variance.evaluate(var_coef_rps, 40.0, vm["floor_dps2"]))}
    rate_lo, rate_hi = vm["rate_range_dps"]
    w = np.linspace(rate_lo, rate_hi, 301)
    r["variance"]["max_curve_diff"] = float(np.max(np.abs(
        variance.evaluate(var_coef_rps, w) - variance.evaluate(paper.EQ1_RPS, w))))
    r["variance"]["fit_rmse"] = vm["fit_rmse_dps2"]
    r["variance"] |= {"n_rates": len(t1), "order": vm["order"], "order_reason": vm["order_reason"],
                      "source": vm.get("source", "rate_table"),
                      "source_configured": smk.params.variance_source}
    r["paper_eq1_rps"] = list(paper.EQ1_RPS)
    r["paper_variance"] = {"v0": float(variance.evaluate(paper.EQ1_RPS, 0.0)),
                           "v40": float(variance.evaluate(paper.EQ1_RPS, 40.0))}
    am = read_json(inp.arima)
    rv = am["residual_var_by_rate"]["fitted"]
    pr = am["residual_var_by_rate"]["paper_model"]
    r["arima"] = {"n": am["n"], "d": am["d"], "ar": am["ar"], "arima": am["arima"], "q": am["q"],
                  "resid_min": min(rv), "resid_max": max(rv), "criterion": am["criterion"],
                  "lag1": am["implied"]["diff_lag1_autocorr"], "max_n": smk.params.max_ar_order,
                  "d_reason": am.get("d_reason", ""),
                  "paper_resid": {"min": min(pr), "max": max(pr), "mean": float(np.mean(pr))}}
    r["q"] = {"fitted": am["q"], "paper": am["paper"]["q"]}
    r["r_static"] = {"fitted": r["variance"]["v0"], "paper": r["paper_variance"]["v0"]}
    near40 = t1.iloc[(t1.rate_dps - 40).abs().argmin()]
    r["raw40"] = float(near40.var_dps2)
    r["movmean_window_s"] = smk.params.movmean_window_s
    if has("table2"):
        r["table2"] = three(inp.table2, "metric")
        r["table2_rate_dps"] = float(pd.read_csv(inp.table2).rate_dps.iloc[0])
        r["table2_note"] = manifest.table2_rate([r["table2_rate_dps"]], smk.params.table2_want_dps)["note"]
        nd = pd.read_csv(inp.needed)
        r["needed"] = {s: dict(zip(g.paper_filter, g.r_over_q_needed)) for s, g in nd.groupby("model_source")}
    if has("changing"):
        r["changing"] = three(inp.changing, None)
        r["changing_decomp"] = {s: {row["series"]: row for row in g.to_dict("records")}
                                for s, g in first_log(pd.read_csv(inp.changing)).groupby("model_source")}
    if has("long"):
        r["long"] = three(inp.long, "metric")
        r["long_movmean"] = three(inp.long, "metric", metric="var_movmean")
        lt = first_log(pd.read_csv(inp.long)).iloc[0]
        r["long_duration_s"] = float(lt.n / vm["sample_rate_hz"] + lt.burn_in_s)
        ar = first_log(pd.read_csv(inp.allan_ratios))
        r["adev_ratio"] = {s: list(g.akf_over_kf_adev) for s, g in ar.groupby("model_source")}
        first = ar[ar.model_source == ar.model_source.iloc[0]]
        r["adev_cover"] = [[a, b] for a, b in zip(first.covered_lo_s, first.covered_hi_s)]
        nt = first_log(pd.read_csv(inp.allan_terms))
        fit = nt[(nt.series == "raw") & (nt.method == "fit")].set_index("term")
        v = fit["value"]
        reading = nt[(nt.series == "raw") & (nt.method == "ieee952")].set_index("term")
        ieee = reading["value"]
        bound = ("; an upper bound: the record shows no flat region of the ADEV"
                 if reading.loc["B"].get("status") == "upper bound" else "")
        r["noise"] = {"B_ieee": float(ieee["B"]),
                      "note": (f"IEEE 952 reading (minimum {ieee['ADEV_min']:.3g} deg/h / "
                               f"{FLICKER_ADEV:.3f}{bound}) of the raw "
                               f"long log; the joint fit gives B = {v['B']:.3g} deg/h with N = {v['N']:.3f} "
                               f"deg/sqrt(h), K = {v['K']:.3g} deg/h/sqrt(h), R = {v['R']:.3g} deg/h/h: "
                               "where slow drift dominates the minimum, B is not separable from it")}
    if has("simulation"):
        sim = read_json(inp.simulation)
        r["sim"] = {"scale_error": sim["scale_error"],
                    "changing_ref_var": sim["changing_ref_var_dps2"]}
    rows = reproduction.comparison(reported, r)
    write_csv(smk.output.csv, pd.DataFrame(rows))
    title = f"Reproduction of Zhang et al. (2018) on `{smk.wildcards.ds}`"
    extra = []
    extra += sections.data_section(
        pd.read_csv(inp.data_quality).to_dict("records"), pd.read_csv(inp.calibration).to_dict("records"),
        pd.read_csv(inp.residual).to_dict("records") if has("residual") else None,
        smk.params.scale_tolerance)
    extra += sections.logs_section({
        k: pd.read_csv(getattr(inp, f"{k}_summary")).to_dict("records")
        for k in ("changing", "long") if has(f"{k}_summary")}, smk.params.logs)
    extra += sections.sources_section(r)
    if has("baselines"):
        extra += sections.baselines_section(pd.read_csv(inp.baselines).to_dict("records"),
                                              MS_PER_S * smk.params.max_lag_s)
    if has("tradeoff_verdicts"):
        extra += sections.tradeoff_section(
            pd.read_csv(inp.tradeoff_verdicts).to_dict("records"),
            pd.read_csv(inp.lag_budget).to_dict("records"),
            pd.read_csv(inp.intervals).to_dict("records"), smk.params.tradeoff_level)
    if has("noise_model_comparison"):
        records = {k: pd.read_csv(getattr(inp, k)).to_dict("records")
                   for k in ("noise_model_comparison", "gmwm_terms", "gmwm_selection")}
        n_scales = pd.read_csv(inp.wavelet_variance).groupby("axis").size().to_dict()
        extra += sections.noise_model_section(records["noise_model_comparison"], records["gmwm_terms"],
                                                  records["gmwm_selection"], n_scales, smk.params.imu_log)
        agreement = pd.read_csv(inp.records_agreement)
        if len(agreement):  # several records of one sensor pooled: how many, and whether they agree
            extra += ["", f"{characterize.records_summary(agreement, len(smk.params.imu_log['records']))}. "
                      "Tables: tables/imu_records_agreement.csv, imu_gmwm_records.csv (each record's own fit "
                      "beside the pooled one)."]
            bias = repeatability.bias_notes(pd.read_csv(inp.bias_repeatability),  # a sentence per axis
                                            stationarity=pd.read_csv(inp.stationarity),
                                            file=inp.bias_repeatability)
            extra += ["", *(f"- {note}" for note in bias)]
    if has("monte_carlo"):
        extra += sections.replication_section(pd.read_csv(inp.monte_carlo).to_dict("records"))
    elif has("simulation"):
        extra += ["", "## Replication noise", "", "No Monte Carlo replicates for this dataset "
                  f"({smk.params.monte_carlo_off}); the numbers above are one simulated record."]
    lead = []
    if has("hypotheses"):
        with open(inp.hypotheses, encoding="utf-8") as f:
            lead = [p for p in f.read().split("\n\n") if p.strip()]
        lead += ["Every printed filtered number under each hypothesis, with the parameter that "
                 "reproduces it: [hypotheses.md](../hypotheses.md) (table: ../hypotheses.csv)."]
    md = reproduction.render_markdown(rows, title, reproduction.inconsistencies(
        r["paper_variance"]["v40"] / r["paper_variance"]["v0"], reported, len(t1)), extra, lead)
    write_text(smk.output.md, md)
    write_pages(smk, rows)


def caption(smk, key):
    with open(getattr(smk.input, f"caption_{key}"), encoding="utf-8") as f:
        return " ".join(f.read().split())


def write_pages(smk, rows):
    """The front page's sentences and figure, and the report's pages of the tables."""
    inp, out = smk.input, smk.output
    has = lambda k: hasattr(inp, k)  # noqa: E731
    intervals = pd.read_csv(inp.intervals).to_dict("records") if has("intervals") else None
    save_figure(plotting.paper_against_ours(
        pages.ratio_points(rows, intervals), smk.params.tradeoff_level if intervals else None,
        f"The paper's filtered ratios against ours ({smk.wildcards.ds})"), out.figure)
    with open(out.figure, "rb") as f:
        write_text(out.findings, pages.findings_html(
            pages.findings(rows, smk.params.tolerance), f.read(),
            "The paper's filtered ratios against ours, with intervals"))
    absent = {"table2": "no constant-rate log", "lag_budget": "no constant-rate log",
              "noise_terms": "no static or long log", "imu_yaml": "no static or long log"}
    titles = {"table1": "Table 1: raw variance at each constant rate",
              "table2": "Table 2: raw, KF and A-KF variance at the constant rate",
              "reproduction": "Every number of the paper, paper vs ours",
              "noise_terms": "Noise terms of every axis (IEEE 952 and the joint fit)",
              "lag_budget": "The best filter within each lag budget",
              "imu_yaml": "Kalibr's imu.yaml"}
    sources = {"table1": "table1", "table2": "table2", "noise_terms": "terms", "lag_budget": "lag_budget"}
    for key, title in titles.items():
        if key == "reproduction":
            blocks = pages.reproduction_blocks(rows)
        elif key == "imu_yaml" and has("yaml"):
            with open(inp.yaml, encoding="utf-8") as f:
                blocks = [f"<pre>{html.escape(f.read())}</pre>"]
        elif key in sources and has(sources[key]):
            records = pd.read_csv(getattr(inp, sources[key])).to_dict("records")
            first = "log" if key == "table2" else "axis" if key == "noise_terms" else None
            blocks = (pages.section_tables(records, first) if first and records and first in records[0]
                      else [pages.html_table(records)])
        else:
            blocks = [f"<p>Not measured on {html.escape(smk.wildcards.ds)}: {absent[key]}.</p>"]
        write_text(getattr(out, key), pages.html_page(f"{title} ({smk.wildcards.ds})",
                                                      caption(smk, key), blocks))


run(main, snakemake)  # noqa: F821
