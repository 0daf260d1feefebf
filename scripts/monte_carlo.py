"""Replicates of the simulated dataset with new seeds: the spread of every reported ratio."""
import logging
import time
from concurrent.futures import ProcessPoolExecutor
from functools import partial

import pandas as pd

from gyroakf import montecarlo, paper, plotting
from gyroakf.io import read_json, save_figure, write_csv
from gyroakf.rulekit import run


def main(smk):
    mc = smk.params.mc
    cal = read_json(smk.input.calibration)
    seeds = range(mc["first_seed"], mc["first_seed"] + mc["replicates"])
    job = partial(montecarlo.replicate, smk.params.sim, cal, smk.params.cfg)
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=smk.threads) as pool:
        rows = list(pool.map(job, seeds))
    logging.info("%d replicates in %.1f s on %d workers", len(rows), time.perf_counter() - t0,
                 smk.threads)
    write_csv(smk.output.replicates, pd.DataFrame(rows))
    summary = pd.DataFrame(montecarlo.summarise(rows))
    write_csv(smk.output.summary, summary)
    save_figure(plotting.monte_carlo(pd.DataFrame(rows), paper.numbers()), smk.output.fig)


run(main, snakemake)  # noqa: F821
