"""Fig. 4: ARIMA residual variance against rate, next to the raw variance of Table 1."""
from gyroakf.common import paper
from gyroakf.experiments import plotting
from gyroakf.io.results import read_csv, read_json, save_figure
from gyroakf.pipeline.rulekit import run


def main(smk):
    m = read_json(smk.input.model)
    t1 = read_csv(smk.input.table1)
    rv = m["residual_var_by_rate"]
    fig = plotting.fig4_residual_variance(t1["rate_dps"], t1["var_dps2"], rv["rate_dps"], rv["fitted"],
                                          rv["paper_model"], m["n"], m["d"], m["q"],
                                          paper.numbers()["time_series_model"]["residual_variance_range"])
    save_figure(fig, smk.output[0])


run(main, snakemake)  # noqa: F821
