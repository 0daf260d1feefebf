"""Calibrate the simulator's scale error and drift to the paper's raw statistics, then write
every simulated raw log as a logger would: CSV with t_s, rate_dps[, ref_dps]."""
import logging

import numpy as np

from gyroakf.io import simulate
from gyroakf.io.results import write_columns_csv, write_json
from gyroakf.pipeline.rulekit import run


def calibration(p: dict) -> dict:
    cal = simulate.calibration(p)
    out = {"scale_error": cal["scale_error"], "drift_amplitude_dps": cal["drift_amplitude_dps"],
           "changing_noise_var_dps2": cal["changing_noise_var_dps2"],
           "changing_ref_var_dps2": float(cal["changing_ref_dps"].var()),
           "long_expected_other_var_dps2": cal["long_expected_other_var_dps2"],
           "white_var_dps2": simulate.white_variance_dps2(p["arw_dpsh"], p["sample_rate_hz"]),
           "arw_dpsh_long_rate": simulate.sensor_arw_dpsh(p["long"]["rate_dps"], p),
           "parameters": p}
    logging.info("scale error %.5f, drift amplitude %.4f deg/s, ARW %.3f deg/sqrt(h)",
                 out["scale_error"], out["drift_amplitude_dps"], out["arw_dpsh_long_rate"])
    return out


def write_log(path: str, p: dict, cal: dict, log: dict) -> None:
    fs = p["sample_rate_hz"]
    drift = 0.0
    if log["kind"] == "constant":
        ref = simulate.constant_profile(log["rate_dps"], p["constant_duration_s"], fs)
    elif log["kind"] == "long":
        ref = simulate.constant_profile(log["rate_dps"], p["long"]["duration_s"], fs)
        drift = cal["drift_amplitude_dps"]
    else:
        c = p["changing_rate"]
        ref = simulate.changing_profile(c["start_dps"], c["peak_dps"], c["ramp_s"],
                                        c["hold_s"], c["static_s"], fs)
    y = simulate.simulate_log(ref, p, cal["scale_error"], log["seed_key"], drift)
    cols = {"t_s": np.arange(y.size) / fs, "rate_dps": y}
    if log["kind"] == "changing":
        cols["ref_dps"] = ref
    write_columns_csv(path, cols, float_format="%.6f")


def main(smk):
    p = smk.params.sim
    cal = calibration(p)
    write_json(smk.output.calibration, cal)
    for path, log in zip(smk.output.logs, smk.params.logs, strict=True):
        write_log(path, p, cal, log)


run(main, snakemake)  # noqa: F821
