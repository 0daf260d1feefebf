"""Changing-rate runs: error of raw, KF, A-KF against the reference, split into lag, bias
and noise, for every changing-rate log (Figs. 6 and 7 show the first), and their summary
(:func:`gyroakf.experiments.changing_rate`)."""
import pandas as pd

from gyroakf import experiments, plotting
from gyroakf.io import read_npz, save_figure, write_csv
from gyroakf.rulekit import run


def main(smk):
    exp, sources = smk.params.exp, smk.params.sources
    rows, first, by_log = [], {}, {}
    for source in sources:
        for log, path in zip(exp["logs"], getattr(smk.input, source), strict=True):
            r = {"log": log, "model_source": source, **read_npz(path)}
            rows += experiments.changing_rate(r, exp["fs_hz"], exp["burn_in_s"], exp["max_lag_s"])
            first.setdefault(source, r)
            if source == sources[0]:
                by_log[log] = r
    write_csv(smk.output.table, pd.DataFrame(rows))
    write_csv(smk.output.summary, pd.DataFrame(experiments.summary(rows)))
    save_figure(plotting.changing_rate(first, exp["changing_zoom_s"]), smk.output.fig6)
    save_figure(plotting.changing_rate_error(first), smk.output.fig7)
    save_figure(plotting.per_log(by_log, f"Every changing-rate log ({sources[0]} model)", error=True),
                smk.output.per_log)


run(main, snakemake)  # noqa: F821
