"""Read and validate one raw log; store it as a binary intermediate."""
import logging

from gyroakf.io import read_log, write_npz
from gyroakf.rulekit import run


def main(smk):
    p = smk.params.ingest
    log = read_log(smk.input[0], p["reader"], p["fs_hz"], p["gyro_unit"], p["min_samples"],
                   p["reference"])
    logging.info("%s: %d samples, %.1f s", smk.input[0], log["rate_dps"].size,
                 log["t_s"][-1] if log["t_s"].size else 0.0)
    write_npz(smk.output[0], **log)


run(main, snakemake)  # noqa: F821
