"""Replicates of the simulated dataset with new seeds, gathered from their batch jobs: the
spread of every reported ratio."""
from gyroakf.common import paper
from gyroakf.experiments import montecarlo, plotting
from gyroakf.io.results import read_json, save_figure, write_csv
from gyroakf.pipeline.rulekit import run


def main(smk):
    rows = [row for path in smk.input.batches for row in read_json(path)]
    write_csv(smk.output.replicates, rows)
    write_csv(smk.output.summary, montecarlo.summarise(rows))
    save_figure(plotting.monte_carlo(rows, paper.numbers()), smk.output.fig)


run(main, snakemake)  # noqa: F821
