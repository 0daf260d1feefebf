"""One batch of Monte Carlo replicates: the whole method on freshly seeded simulated logs."""
import logging
import time

from gyroakf.experiments import montecarlo
from gyroakf.io.results import read_json, write_json
from gyroakf.pipeline.rulekit import run


def main(smk):
    cal = read_json(smk.input.calibration)
    t0 = time.perf_counter()
    rows = [montecarlo.replicate(smk.params.sim, cal, smk.params.cfg, s) for s in smk.params.seeds]
    logging.info("seeds %d-%d in %.1f s", smk.params.seeds[0], smk.params.seeds[-1],
                 time.perf_counter() - t0)
    write_json(smk.output[0], rows)


run(main, snakemake)  # noqa: F821
