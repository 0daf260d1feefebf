"""Read and validate one raw log; store it as a binary intermediate."""
import logging

from gyroakf import metrics
from gyroakf.io import DataError, read_log, write_npz
from gyroakf.rulekit import run

RAD = 57.29577951308232


def check_mean(path, mean, rate, tol_dps, unit):
    """A constant-rate log must sit near its commanded rate; say which unit would fit."""
    if abs(mean - rate) <= tol_dps + 0.05 * abs(rate):
        return
    hint = ""
    if rate and abs(mean / RAD - rate) <= tol_dps + 0.05 * abs(rate):
        hint = "; the values look like rad/s read as deg/s" if unit == "dps" else ""
    elif rate and abs(mean * RAD - rate) <= tol_dps + 0.05 * abs(rate):
        hint = "; the values look like deg/s (gyro_unit says rad/s)" if unit == "rps" else ""
    raise DataError(f"{path}: mean rate {mean:.4g} deg/s is far from the commanded "
                    f"{rate:g} deg/s{hint}")


def main(smk):
    p = smk.params.ingest
    path = smk.input.raw
    log = read_log(path, p["reader"], p["fs_hz"], p["gyro_unit"], p["min_samples"],
                   p["reference"], p["axis"])
    y = log["rate_dps"]
    if p["despike_sigma"]:
        log["rate_dps"], spikes = metrics.despike(y, p["despike_sigma"])
        if spikes.size:
            logging.warning("%s: %d samples beyond %g robust sigmas replaced by interpolation "
                            "(first at t = %.2f s)", path, spikes.size, p["despike_sigma"],
                            log["t_s"][spikes[0]])
    if p["rate_dps"] is not None:
        check_mean(path, float(log["rate_dps"].mean()), p["rate_dps"], p["rate_tolerance_dps"],
                   p["gyro_unit"])
    if p["profile"] is not None:
        try:
            log["ref_dps"] = metrics.trapezoid_reference(log["t_s"], log["rate_dps"],
                                                         p["profile"]["rate_dps"],
                                                         p["profile"]["angle_deg"])
        except ValueError as e:
            raise DataError(f"{path}: reference profile: {e}") from None
    logging.info("%s: %d samples, %.1f s", path, log["rate_dps"].size, log["t_s"][-1])
    write_npz(smk.output[0], **log)


run(main, snakemake)  # noqa: F821
