"""Changing-rate runs: error of raw, KF, A-KF against the reference, split into lag, bias
and noise, for every changing-rate log (Figs. 6 and 7 show the first), and their summary."""
import pandas as pd

from gyroakf import metrics, plotting, reproduction
from gyroakf.io import read_npz, save_figure, write_csv
from gyroakf.rulekit import run


def main(smk):
    exp = smk.params.exp
    fs = exp["fs_hz"]
    b = int(round(exp["burn_in_s"] * fs))
    max_lag = int(round(exp["max_lag_s"] * fs))
    rows, first, by_log = [], {}, {}
    for source in smk.params.sources:
        for log, path in zip(exp["logs"], getattr(smk.input, source), strict=True):
            f = read_npz(path)
            first.setdefault(source, f)
            if source == smk.params.sources[0]:
                by_log[log] = f
            raw_err = None
            for s in ("raw", "kf", "akf"):
                d = metrics.error_decomposition(f[s][b:], f["ref"][b:], fs, max_lag)
                raw_err = d["err_var"] if s == "raw" else raw_err
                ratio = d["err_var"] / raw_err
                rows.append({"log": log, "model_source": source, "series": s, **d,
                             "err_var_over_raw": ratio,
                             "status": reproduction.filter_status(ratio, d["lag_ms"],
                                                                  1000.0 * max_lag / fs),
                             "burn_in_s": exp["burn_in_s"], "n": f["raw"].size - b})
    write_csv(smk.output.table, pd.DataFrame(rows))
    filt = [r for r in rows if r["series"] != "raw"]
    write_csv(smk.output.summary, pd.DataFrame(metrics.across_logs(
        filt, ["model_source", "series"], ["err_var_over_raw", "lag_ms"])))
    save_figure(plotting.changing_rate(first, exp["changing_zoom_s"]), smk.output.fig6)
    save_figure(plotting.changing_rate_error(first), smk.output.fig7)
    save_figure(plotting.per_log(by_log, f"Every changing-rate log ({smk.params.sources[0]} model)",
                                 error=True), smk.output.per_log)


run(main, snakemake)  # noqa: F821
