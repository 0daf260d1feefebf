"""Read and validate each raw log of a dataset; store each as a binary intermediate."""
import logging

from gyroakf import ingest
from gyroakf.io import DataError, write_npz
from gyroakf.manifest import check_commanded_rate, noise_level_warning
from gyroakf.readers import read_log
from gyroakf.rulekit import run


def ingest_log(path: str, p: dict, out: str) -> None:
    log = read_log(path, p["reader"], p["fs_hz"], p["gyro_unit"], p["min_samples"],
                   p["reference"], p["axis"], p["axes"])
    y = log["rate_dps"]
    if warning := noise_level_warning(path, y, p["fs_hz"], p["gyro_unit"]):
        logging.warning("%s", warning)
    for key in [k for k in log if k.startswith("rate_")] if p["despike_sigma"] else []:
        log[key], spikes = ingest.despike(log[key], p["despike_sigma"])  # every axis read
        if spikes.size:
            logging.warning("%s: %s: %d samples beyond %g robust sigmas replaced by interpolation "
                            "(first at t = %.2f s)", path, key, spikes.size, p["despike_sigma"],
                            log["t_s"][spikes[0]])
    if p["rate_dps"] is not None:
        check_commanded_rate(path, float(log["rate_dps"].mean()), p["rate_dps"],
                             p["rate_tolerance_dps"], p["gyro_unit"])
    if p["profile"] is not None:
        try:
            log["ref_dps"] = ingest.trapezoid_reference(log["t_s"], log["rate_dps"],
                                                         p["profile"]["rate_dps"],
                                                         p["profile"]["angle_deg"])
        except ValueError as e:
            raise DataError(f"{path}: reference profile: {e}") from None
    logging.info("%s: %d samples, %.1f s", path, log["rate_dps"].size, log["t_s"][-1])
    write_npz(out, **log)


def main(smk):
    errors = []  # every bad log is named, not only the first
    for path, p, out in zip(smk.input.raw, smk.params.logs, smk.output):
        try:
            ingest_log(path, p, out)
        except DataError as e:
            errors.append(e)
    for e in errors[:-1]:
        logging.error("%s", e)
    if errors:
        raise errors[-1]


run(main, snakemake)  # noqa: F821
