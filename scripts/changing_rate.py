"""Changing-rate run: error of raw, KF, A-KF against the reference, split into lag, bias
and noise (Figs. 6 and 7)."""
import pandas as pd

from gyroakf import metrics, plotting
from gyroakf.io import read_npz, save_figure, write_csv
from gyroakf.rulekit import run


def main(smk):
    exp = smk.params.exp
    fs = exp["fs_hz"]
    b = int(round(exp["burn_in_s"] * fs))
    max_lag = int(round(exp["max_lag_s"] * fs))
    rows, runs = [], {}
    for source in smk.params.sources:
        f = read_npz(getattr(smk.input, source))
        runs[source] = f
        raw_err = None
        for s in ("raw", "kf", "akf"):
            d = metrics.error_decomposition(f[s][b:], f["ref"][b:], fs, max_lag)
            raw_err = d["err_var"] if s == "raw" else raw_err
            rows.append({"model_source": source, "series": s, **d,
                         "err_var_over_raw": d["err_var"] / raw_err,
                         "burn_in_s": exp["burn_in_s"], "n": f["raw"].size - b})
    write_csv(smk.output.table, pd.DataFrame(rows))
    save_figure(plotting.changing_rate(runs, exp["changing_zoom_s"]), smk.output.fig6)
    save_figure(plotting.changing_rate_error(runs), smk.output.fig7)


run(main, snakemake)  # noqa: F821
