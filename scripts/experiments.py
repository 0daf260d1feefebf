"""The filtered experiments' tables and figures, every log of each (the figures show the
first): Table 2 (constant rate, Fig. 5) and the long-term runs (Fig. 8) by
:func:`gyroakf.experiments.paper_runs.constant_rate`, the changing-rate runs (Figs. 6 and 7) by
:func:`gyroakf.experiments.paper_runs.changing_rate`, the last two with their summary over the logs;
and the KF variance ratio at the constant rate against R/q with the R/q each of the paper's
Table 2 ratios would need, for the ARIMA model sources (the paper's question of its own model)."""
import numpy as np

from gyroakf.common import jit, paper
from gyroakf.common.units import samples
from gyroakf.experiments import paper_runs, plotting
from gyroakf.filters import kalman
from gyroakf.io.results import read_json, read_npz, save_figure, write_csv
from gyroakf.pipeline.rulekit import run


def main(smk):
    exps = smk.params.exp  # one function each: a run's arrays go before the next's are read
    if "constant" in exps:
        table2(smk)
        sensitivity(smk, exps["constant"])
    if "long" in exps:
        long_term(smk)
    if "changing" in exps:
        changing(smk)


def table2(smk):
    runs = filtered_runs(smk, "constant", paper_runs.constant_rate, "movmean_window_s")
    write_csv(smk.output.table2, runs["rows"])
    title = first_title(smk.params.exp["constant"], "Fig. 5  Constant rate")
    save_figure(plotting.filtered_series(runs["first"], title), smk.output.fig5)


def long_term(smk):
    out = smk.output
    runs = filtered_runs(smk, "long", paper_runs.constant_rate, "movmean_window_s")
    write_csv(out.long, runs["rows"])
    write_csv(out.long_summary, paper_runs.summary(runs["rows"]))
    title = first_title(smk.params.exp["long"], "Fig. 8  Long term")
    save_figure(plotting.filtered_series(runs["first"], title), out.fig8)
    save_figure(plotting.per_log(runs["by_log"], f"Every long log ({smk.params.sources[0]} model)",
                                 error=False), out.long_per_log)


def changing(smk):
    out = smk.output
    runs = filtered_runs(smk, "changing", paper_runs.changing_rate, "max_lag_s")
    write_csv(out.changing, runs["rows"])
    write_csv(out.changing_summary, paper_runs.summary(runs["rows"]))
    zoom_s = smk.params.exp["changing"]["changing_zoom_s"]
    save_figure(plotting.changing_rate(runs["first"], zoom_s), out.fig6)
    save_figure(plotting.changing_rate_error(runs["first"]), out.fig7)
    save_figure(plotting.per_log(runs["by_log"], f"Every changing-rate log ({smk.params.sources[0]} model)",
                                 error=True), out.changing_per_log)


def filtered_runs(smk, experiment, measure, key):
    """Rows of ``measure`` for every log and model source; the first run of each source and
    every run of the first source, for the figures."""
    exp, sources = smk.params.exp[experiment], smk.params.sources
    rows, first, by_log = [], {}, {}
    for source in sources:
        for log, rate, path in zip(exp["logs"], exp["rates_dps"], smk.input[f"{experiment}__{source}"],
                                   strict=True):
            r = {"log": log, "model_source": source, "rate_dps": rate, **read_npz(path)}
            rows += measure(r, float(r["fs_hz"]), exp["burn_in_s"], exp[key])
            first.setdefault(source, r)
            if source == sources[0]:
                by_log[log] = r
    return {"rows": rows, "first": first, "by_log": by_log}


def first_title(exp, title):
    return f"{title}, {exp['rate_dps']:g} deg/s ({exp['logs'][0]})"


def sensitivity(smk, exp):
    sw = exp["sensitivity"]
    log = read_npz(smk.input.constant_log)
    b, z = samples(exp["burn_in_s"], float(log["fs_hz"])), log["rate_dps"]
    arima = read_json(smk.input.arima)
    jit.ensure_compiled(kalman.state_sizes(arima), kalman.kf_and_akf)
    ratios = np.logspace(np.log10(sw["r_over_q_min"]), np.log10(sw["r_over_q_max"]), sw["points"])
    t2 = paper.numbers()["constant_rate_40dps"]
    targets = {"kf": t2["kf_variance"] / t2["raw_variance"],
               "akf": t2["akf_variance"] / t2["raw_variance"]}
    rows, needed, curves = [], [], {}
    raw_var = np.var(z[b:], ddof=1)
    for source in [s for s in smk.params.sources if s in kalman.ARIMA_SOURCES]:
        m = arima["paper"] if source == "paper" else arima
        coeffs, q = np.asarray(m["arima"]), float(m["q"])
        vr = np.array([np.var(kalman.run_filter(z, coeffs, q, rq * q, r=rq * q, store_r=False)[0][b:], ddof=1)
                       for rq in ratios]) / raw_var
        curves[source] = vr
        rows += [{"model_source": source, "r_over_q": rq, "r_dps2": rq * q, "q_dps2": q,
                  "var_ratio": v} for rq, v in zip(ratios, vr)]
        for name, target in targets.items():
            rq_needed = crossing(ratios, vr, target)
            needed.append({"model_source": source, "paper_filter": name, "paper_ratio": target,
                           "r_over_q_needed": rq_needed, "q_dps2": q, "r_needed_dps2": rq_needed * q})
    write_csv(smk.output.sensitivity, rows)
    write_csv(smk.output.sensitivity_needed, needed)
    save_figure(plotting.sensitivity(ratios, curves, targets, needed), smk.output.sensitivity_fig)


def crossing(x, y, target):
    """x where the (monotone decreasing) curve y first reaches target; NaN if never."""
    below = np.flatnonzero(y <= target)
    if below.size == 0 or below[0] == 0:
        return float("nan")
    i = below[0]
    # Interpolate in log x between the bracketing grid points.
    lx = np.interp(target, [y[i], y[i - 1]], [np.log(x[i]), np.log(x[i - 1])])
    return float(np.exp(lx))


run(main, snakemake)  # noqa: F821
