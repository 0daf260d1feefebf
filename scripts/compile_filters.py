"""Compile the filters once, for the state sizes of every dataset's models (fitted and
paper), so that the jobs after it load them from numba's cache instead of each compiling
them."""
import logging
import time

from gyroakf import jit
from gyroakf.io import read_json, write_text
from gyroakf.rulekit import run


def main(smk):
    t0 = time.perf_counter()
    names = jit.compile_all([len(read_json(p)["arima"]) for p in smk.input.arima])
    logging.info("compiled %s in %.1f s", ", ".join(names), time.perf_counter() - t0)
    write_text(smk.output[0], "\n".join(names) + "\n")


run(main, snakemake)  # noqa: F821
