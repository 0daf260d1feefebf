"""Read and validate one raw log; note its quirks, cut its time window, despike, put the
reference in deg/s on the gyro's sign, calibrate against it; store a binary intermediate."""
import logging

import numpy as np

from gyroakf import calibration, ingest, quality, segments
from gyroakf.io import DataError, write_npz
from gyroakf.manifest import check_commanded_rate, noise_level_warning
from gyroakf.readers import read_log
from gyroakf.rulekit import run
from gyroakf.units import MS_PER_S


def ingest_log(path: str, p: dict, out: str) -> None:
    log = read_log(path, p["reader"], p["fs_hz"], p["gyro_unit"], p["min_samples"],
                   p["reference"], p["axis"], p["axes"])
    q = quality.quality_row(log["t_s"], log["rate_dps"], p["fs_hz"])
    for msg in quality.quality_warnings(q, path):
        logging.warning("%s", msg)
    keep = segments.window_mask(log["t_s"], *p["window"])
    q["dropped_by_window"] = int(keep.size - keep.sum())
    if q["dropped_by_window"]:
        if keep.sum() < p["min_samples"]:
            raise DataError(f"{path}: {int(keep.sum())} samples in t_start_s..t_end_s = "
                            f"{p['window'][0]}..{p['window'][1]} s, at least {p['min_samples']} needed")
        log = {k: v[keep] for k, v in log.items()}
        logging.info("%s: window %s..%s s keeps %d of %d samples", path, *p["window"],
                     keep.sum(), keep.size)
    y = log["rate_dps"]
    if warning := noise_level_warning(path, y, p["fs_hz"], p["gyro_unit"]):
        logging.warning("%s", warning)
    q["spikes_removed"] = 0
    despike = p["despike_sigma"] and p["reference"] is None and p["profile"] is None
    if p["despike_sigma"] and not despike:  # the whole-log median would take rate steps for spikes
        logging.warning("%s: not despiked: a changing-rate log's rate steps would be taken for "
                        "spikes (despike_sigma applies to constant-rate and long logs)", path)
    for key in [k for k in log if k.startswith("rate_")] if despike else []:
        log[key], spikes = ingest.despike(log[key], p["despike_sigma"])  # every axis read
        q["spikes_removed"] += int(spikes.size)
        if spikes.size:
            logging.warning("%s: %s: %d samples beyond %g robust sigmas replaced by interpolation "
                            "(first at t = %.2f s)", path, key, spikes.size, p["despike_sigma"],
                            log["t_s"][spikes[0]])
    if p["rate_dps"] is not None:
        check_commanded_rate(path, float(log["rate_dps"].mean()), p["rate_dps"],
                             p["rate_tolerance_dps"], p["gyro_unit"])
    if p["reference"] is not None:
        log["ref_dps"] = calibration.reference_to_dps(log["ref_dps"], p["reference"]["unit"],
                                                      p["reference"]["sign"])
    if p["profile"] is not None:
        try:
            log["ref_dps"] = ingest.trapezoid_reference(log["t_s"], log["rate_dps"],
                                                         p["profile"]["rate_dps"],
                                                         p["profile"]["angle_deg"])
        except ValueError as e:
            raise DataError(f"{path}: reference profile: {e}") from None
    cal = {}
    if "ref_dps" in log:
        try:
            cal = calibration.fit_calibration_delay(log["rate_dps"], log["ref_dps"], p["fs_hz"],
                                                    p["calibration"]["max_delay_ms"] / MS_PER_S)
        except ValueError as e:
            raise DataError(f"{path}: calibration against the reference: {e}") from None
        cal["hold_delay_ms"] = calibration.hold_delay_ms(q["hold_samples"], p["fs_hz"])
        for msg in calibration.calibration_warnings(cal, path, p["calibration"]["scale_tolerance"]):
            logging.warning("%s", msg)
        logging.info("%s: gyro lags the reference by %.3f +- %.3f ms (of it %.3g ms from sample-and-hold)",
                     path, cal["delay_ms"], cal["delay_se_ms"], cal["hold_delay_ms"])
        cal["applied"] = bool(p["calibration"]["apply"])
        if cal["applied"]:  # scaled and aligned: the reference delayed, the gyro untouched
            # as read, for the residual stages (their tables do not depend on apply)
            log["raw_rate_dps"], log["raw_ref_dps"] = log["rate_dps"], log["ref_dps"]
            log["rate_dps"] = calibration.apply_calibration(log["rate_dps"], cal)
            log["ref_dps"] = calibration.delay_reference(log["ref_dps"],
                                                         cal["delay_ms"] * p["fs_hz"] / MS_PER_S)
    logging.info("%s: %d samples, %.1f s", path, log["rate_dps"].size, log["t_s"][-1] - log["t_s"][0])
    write_npz(out, **log, **{f"quality_{k}": np.asarray(v) for k, v in q.items()},
              **{f"calibration_{k}": np.asarray(v) for k, v in cal.items()})


def main(smk):
    errors = []  # every bad log is named, not only the first
    for path, p, out in zip(smk.input.raw, smk.params.logs, smk.output, strict=True):
        try:
            ingest_log(path, p, out)
        except DataError as e:
            errors.append(e)
    for e in errors[:-1]:
        logging.error("%s", e)
    if errors:
        raise errors[-1]


run(main, snakemake)  # noqa: F821
