"""The cross-dataset forensic table: every printed filtered number under each sensor
hypothesis (results/hypotheses.{csv,md}) and the summary sentences of the report."""
import pandas as pd

from gyroakf.common import paper
from gyroakf.io.results import read_json, write_csv, write_text
from gyroakf.pipeline.rulekit import run
from gyroakf.report import forensic_summary


def main(smk):
    rows, labels, sweeps = {}, {}, {}
    for ds in smk.params.datasets:
        rows[ds] = pd.read_csv(smk.input[f"{ds}_forensic"]).to_dict("records")
        nd = pd.read_csv(smk.input[f"{ds}_sweep"]).query("model_source == 'paper'")
        sweeps[ds] = dict(zip(nd.paper_filter, nd.r_needed_dps2))
        sim = read_json(smk.input[f"{ds}_simulation"])
        labels[ds] = forensic_summary.hypothesis_label(sim["parameters"]["excess_colour"],
                                               sim["arw_dpsh_long_rate"])
    table, sentences, md = forensic_summary.hypotheses(rows, labels, paper.numbers(),
                                               smk.params.tolerance, smk.params.monte_carlo, sweeps)
    write_csv(smk.output.csv, pd.DataFrame(table))
    write_text(smk.output.md, md)
    write_text(smk.output.summary, "\n\n".join(sentences) + "\n")


run(main, snakemake)  # noqa: F821
