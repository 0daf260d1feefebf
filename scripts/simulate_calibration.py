"""Calibrate the simulator's scale error and drift to the paper's raw statistics."""
import logging

from gyroakf import simulate
from gyroakf.io import write_json
from gyroakf.rulekit import run


def main(smk):
    p = smk.params.sim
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
    write_json(smk.output[0], out)


run(main, snakemake)  # noqa: F821
