"""Write one simulated raw log as a logger would: CSV with t_s, rate_dps[, ref_dps]."""
import numpy as np
import pandas as pd

from gyroakf import simulate
from gyroakf.io import read_json, write_csv
from gyroakf.rulekit import run


def main(smk):
    p, log = smk.params.sim, smk.params.log
    cal = read_json(smk.input.calibration)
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
    write_csv(smk.output[0], pd.DataFrame(cols), float_format="%.6f")


run(main, snakemake)  # noqa: F821
