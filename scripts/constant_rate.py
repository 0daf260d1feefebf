"""Table 2 (constant rate, Fig. 5) and the long-term runs (Fig. 8): raw, KF, A-KF variance,
for every log of the experiment (the figure shows the first), and their summary
(:func:`gyroakf.experiments.constant_rate`)."""
import pandas as pd

from gyroakf import experiments, plotting
from gyroakf.io import read_npz, save_figure, write_csv
from gyroakf.rulekit import run


def main(smk):
    exp, sources = smk.params.exp, smk.params.sources
    rows, first, by_log = [], {}, {}
    for source in sources:
        for log, rate, path in zip(exp["logs"], exp["rates_dps"], getattr(smk.input, source), strict=True):
            r = {"log": log, "model_source": source, "rate_dps": rate, **read_npz(path)}
            rows += experiments.constant_rate(r, exp["fs_hz"], exp["burn_in_s"], exp["movmean_window_s"])
            first.setdefault(source, r)
            if source == sources[0]:
                by_log[log] = r
    write_csv(smk.output.table, pd.DataFrame(rows))
    title = ("Fig. 5  Constant rate" if smk.params.kind == "constant" else "Fig. 8  Long term")
    save_figure(plotting.filtered_series(first, f"{title}, {exp['rate_dps']:g} deg/s ({exp['logs'][0]})"),
                smk.output.fig)
    if smk.params.kind == "long":
        write_csv(smk.output.summary, pd.DataFrame(experiments.summary(rows)))
        save_figure(plotting.per_log(by_log, f"Every long log ({sources[0]} model)", error=False),
                    smk.output.per_log)


run(main, snakemake)  # noqa: F821
