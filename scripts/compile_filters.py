"""Compile the filters before the jobs that call them: the shared ones (no input), or those
for the state size of a dataset's fitted model (input: its ARIMA model)."""
import logging
import time

from gyroakf import jit
from gyroakf.io import read_json, write_text
from gyroakf.rulekit import run


def main(smk):
    t0 = time.perf_counter()
    if hasattr(smk.input, "arima"):
        names = jit.compile_state_sizes([len(read_json(smk.input.arima)["arima"])])
    else:
        names = jit.compile_shared()
    logging.info("compiled %s in %.1f s", ", ".join(names), time.perf_counter() - t0)
    write_text(smk.output[0], "\n".join(names) + "\n")


run(main, snakemake)  # noqa: F821
