"""Fig. 1: measured variances, the fitted V(w) and the paper's Eq. 1."""
import numpy as np

from gyroakf.common import paper
from gyroakf.experiments import plotting
from gyroakf.io.results import read_csv, read_json, save_figure
from gyroakf.noise import variance
from gyroakf.pipeline.rulekit import run


def main(smk):
    t = read_csv(smk.input.table)
    m = read_json(smk.input.model)
    lo, hi = m["rate_range_dps"]
    w = np.linspace(lo, hi, 301)
    fig = plotting.fig1_variance_model(
        t["rate_dps"], t["var_dps2"], w, variance.evaluate(np.array(m["var_coef_rps"]), w, m["floor_dps2"]),
        variance.evaluate(paper.EQ1_RPS, w), m["order"])
    save_figure(fig, smk.output[0])


run(main, snakemake)  # noqa: F821
