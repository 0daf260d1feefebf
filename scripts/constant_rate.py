"""Table 2 (constant rate, Fig. 5) and the long-term run (Fig. 8): raw, KF, A-KF variance.

Same definition for all three series: samples after the burn-in, unbiased variance about
the series' own mean; also about a fitted line and about a centred moving mean.
"""
import pandas as pd

from gyroakf import metrics, plotting
from gyroakf.io import read_npz, save_figure, write_csv
from gyroakf.rulekit import run

SERIES = ("raw", "kf", "akf")


def main(smk):
    exp = smk.params.exp
    b = int(round(exp["burn_in_s"] * exp["fs_hz"]))
    window = int(round(exp["movmean_window_s"] * exp["fs_hz"]))
    rows, runs = [], {}
    for source in smk.params.sources:
        f = read_npz(getattr(smk.input, source))
        runs[source] = f
        for row in metrics.variance_ratios(*(f[s][b:] for s in SERIES), window):
            rows.append({"model_source": source, "metric": row.pop("metric"), "rate_dps": exp["rate_dps"],
                         "n": f["raw"].size - b, "burn_in_s": exp["burn_in_s"], **row,
                         "r_static": float(f["r_static"]), "r_akf_mean": float(f["r_akf"].mean()),
                         "rate_source": str(f["rate_source"])})
    write_csv(smk.output.table, pd.DataFrame(rows))
    title = ("Fig. 5  Constant rate" if smk.params.kind == "constant" else "Fig. 8  Long term")
    fig = plotting.filtered_series(runs, f"{title}, {exp['rate_dps']:g} deg/s")
    save_figure(fig, smk.output.fig)


run(main, snakemake)  # noqa: F821
