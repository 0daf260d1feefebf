"""Read and validate one raw log; cut its time window, put the reference in deg/s on the
gyro's sign, calibrate against it (bias, scale, sign, delay); note its quirks and despike (a
motion log on its residual against the reference); decimate a held log to its sensor's
samples (reader.decimate_hold); store a binary intermediate with the rate it is modelled at
(``fs_hz``), which every later stage reads."""
import logging

import numpy as np

from gyroakf.common.errors import DataError
from gyroakf.common.units import MS_PER_S
from gyroakf.io import calibration, checks, ingest, quality
from gyroakf.io.manifest import check_commanded_rate
from gyroakf.io.readers import read_log, sample_place
from gyroakf.io.results import write_npz
from gyroakf.pipeline.rulekit import run


def ingest_log(path: str, p: dict, out: str) -> None:
    # the window is cut as the log is read: its time stamps are judged inside it only
    # a static log's accelerometer, when the manifest asks for it, for the IMU stage (a motion
    # log's accelerometer sees the motion: not read)
    accel_axes = p["axes"] if p["reader"].get("accel") and p["kind"] != "changing" else []
    reader = {**p["reader"], "accel_axes": accel_axes}
    log = read_log(path, reader, p["fs_hz"], p["gyro_unit"], p["min_samples"],
                   p["reference"], p["axis"], p["axes"], window=tuple(p["window"]))
    first, n_file = log.pop("first_sample"), log.pop("file_samples")
    dropped = n_file - log["rate_dps"].size  # every statistic below is of the window only
    if dropped:
        logging.info("%s: window %s..%s s keeps %d of %d samples", path, *p["window"],
                     log["rate_dps"].size, n_file)
    if not np.ptp(log["rate_dps"]) > 0:
        raise DataError(f"{path}: the gyro column is constant ({log['rate_dps'][0]:g} deg/s in all "
                        f"{log['rate_dps'].size} samples): no noise to model; is gyro_column the right "
                        "column?")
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
    # A motion log's noise is its residual against the reference: the checks of unit, noise
    # level, quantisation and spikes run on it, not on the motion.
    cal, resid = fit_reference(path, log, p) if "ref_dps" in log else ({}, None)
    # Every data check (spikes set aside for the others, so that a glitch is named as one,
    # not blamed on quantisation, the unit or the mean), as characterize and filter run them.
    # a rebuilt profile's corners are sharper than the table's: no spike is looked for there
    corners = quality.near_corners(log["ref_dps"]) if p["profile"] is not None else None
    found = checks.check_log(path, log["rate_dps"], log["t_s"], p["fs_hz"], p["gyro_unit"], p["kind"],
                             lambda k: sample_place(p["reader"], first + k), noise_dps=resid,
                             keep_out=corners, despike_sigma=p["despike_sigma"] or 0.0)
    glitches, q = found["spikes"], found["quality"]
    q["dropped_by_window"] = dropped
    q["spikes"] = int(glitches.size)
    # The other axes of a static log, which the IMU stage characterises too, named by axis
    by_axis = {"rate_dps": found}
    for key in sorted(k for k in log if k.startswith("rate_") and k != "rate_dps") if resid is None else []:
        by_axis[key] = checks.check_log(
            f"{path}: axis {key.removeprefix('rate_').removesuffix('_dps')}", log[key], log["t_s"],
            p["fs_hz"], p["gyro_unit"], p["kind"], lambda k: sample_place(p["reader"], first + k),
            despike_sigma=p["despike_sigma"] or 0.0)
        found["warnings"] += by_axis[key]["warnings"]
    if accel_axes:  # in m/s^2, the unit checked against gravity; the same checks per axis
        for ax, v in checks.accel_ms2(path, log, reader, accel_axes).items():
            del log[f"accel_{ax}"]
            log[f"accel_{ax}_ms2"] = v
            found["warnings"] += checks.check_log(
                f"{path}: accelerometer axis {ax}", v, log["t_s"], p["fs_hz"], "ms2", p["kind"],
                lambda k: sample_place(p["reader"], first + k))["warnings"]
        del log["accel_unit"]
    for msg in found["warnings"]:
        logging.warning("%s", msg)
    q["spikes_removed"] = 0
    # despiking as the checks did it (check_log's "despiked"), not a second time
    if p["despike_sigma"] and resid is not None:
        clean, spikes = found["despiked"]
        q["spikes_removed"] = int(spikes.size)
        if spikes.size:
            logging.warning("%s: %d samples beyond %g robust sigmas of the residual against the "
                            "reference replaced by interpolation (first at t = %.2f s)", path,
                            spikes.size, p["despike_sigma"], log["t_s"][spikes[0]])
            log["rate_dps"] = log["rate_dps"] + (clean - resid)
            cal, resid = fit_reference(path, log, p)
    for key in by_axis if p["despike_sigma"] and resid is None else []:
        log[key], spikes = by_axis[key]["despiked"]  # every axis read
        q["spikes_removed"] += int(spikes.size)
        if spikes.size:
            logging.warning("%s: %s: %d samples beyond %g robust sigmas replaced by interpolation "
                            "(first at t = %.2f s)", path, key, spikes.size, p["despike_sigma"],
                            log["t_s"][spikes[0]])
    if p["rate_dps"] is not None:
        check_commanded_rate(path, float(quality.set_aside(log["rate_dps"], glitches).mean()), p["rate_dps"],
                             p["rate_tolerance_dps"], p["gyro_unit"])
    if cal:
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
    fs_hz = p["fs_hz"]  # every later stage reads the rate the log is modelled at from here
    q["decimated"] = False
    if q["hold_samples"] > 1 and p["reader"].get("decimate_hold", True):
        log, fs_hz, msgs = ingest.decimate_hold(log, fs_hz, path)
        q["decimated"] = fs_hz != p["fs_hz"]
        logging.info("%s", msgs[0])
        for msg in msgs[1:]:
            logging.warning("%s", msg)
        found["warnings"] += msgs[1:]
    q["modelled_rate_hz"] = fs_hz
    logging.info("%s: %d samples, %.1f s", path, log["rate_dps"].size, log["t_s"][-1] - log["t_s"][0])
    write_npz(out, **log, fs_hz=fs_hz, check_warnings=np.array(found["warnings"], dtype=str),
              **{f"quality_{k}": np.asarray(v) for k, v in q.items()},
              **{f"calibration_{k}": np.asarray(v) for k, v in cal.items()})


def fit_reference(path: str, log: dict, p: dict) -> tuple[dict, np.ndarray]:
    """The gyro's bias, scale, sign and delay against the reference, and its residual."""
    try:
        cal = calibration.fit_calibration_delay(log["rate_dps"], log["ref_dps"], p["fs_hz"],
                                                p["calibration"]["max_delay_ms"] / MS_PER_S)
    except ValueError as e:
        raise DataError(f"{path}: calibration against the reference: {e}") from None
    return cal, calibration.aligned_residual(log["rate_dps"], log["ref_dps"], cal, p["fs_hz"])["residual_dps"]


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
