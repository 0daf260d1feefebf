"""Table 2 (constant rate, Fig. 5) and the long-term runs (Fig. 8): raw, KF, A-KF variance,
for every log of the experiment (the figure shows the first), and their summary.

Same definition for all three series: samples after the burn-in, unbiased variance about
the series' own mean; also about a fitted line and about a centred moving mean.
"""
import pandas as pd

from gyroakf import metrics, plotting
from gyroakf.io import read_npz, save_figure, write_csv
from gyroakf.rulekit import run

SERIES = ("raw", "kf", "akf")
RATIOS = ["kf_over_raw", "akf_over_raw", "akf_over_kf"]


def main(smk):
    exp = smk.params.exp
    b = int(round(exp["burn_in_s"] * exp["fs_hz"]))
    window = int(round(exp["movmean_window_s"] * exp["fs_hz"]))
    rows, first, by_log = [], {}, {}
    for source in smk.params.sources:
        for log, rate, path in zip(exp["logs"], exp["rates_dps"], getattr(smk.input, source),
                                   strict=True):
            f = read_npz(path)
            first.setdefault(source, f)
            if source == smk.params.sources[0]:
                by_log[log] = f
            for row in metrics.variance_ratios(*(f[s][b:] for s in SERIES), window):
                rows.append({"log": log, "model_source": source, "metric": row.pop("metric"),
                             "rate_dps": rate, "n": f["raw"].size - b, "burn_in_s": exp["burn_in_s"],
                             **row, "r_static": float(f["r_static"]),
                             "r_akf_mean": float(f["r_akf"].mean()),
                             "rate_source": str(f["rate_source"])})
    write_csv(smk.output.table, pd.DataFrame(rows))
    title = ("Fig. 5  Constant rate" if smk.params.kind == "constant" else "Fig. 8  Long term")
    fig = plotting.filtered_series(first, f"{title}, {exp['rate_dps']:g} deg/s ({exp['logs'][0]})")
    save_figure(fig, smk.output.fig)
    if smk.params.kind == "long":
        write_csv(smk.output.summary, pd.DataFrame(
            metrics.across_logs(rows, ["model_source", "metric"], RATIOS)))
        save_figure(plotting.per_log(by_log, f"Every long log ({smk.params.sources[0]} model)",
                                     error=False), smk.output.per_log)


run(main, snakemake)  # noqa: F821
