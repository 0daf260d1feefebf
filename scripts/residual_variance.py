"""Table 1 without a rate table: the calibrated residual (gyro - reference) of every
changing-rate log, binned by reference rate; beside it the rate-table Table 1 where it
covers the rate."""
import numpy as np
import pandas as pd

from gyroakf import calibration, variance
from gyroakf.io import read_npz, write_csv
from gyroakf.rulekit import run


def main(smk):
    cfg = smk.params.cfg
    width = float(cfg["bin_width_dps"])
    resid, ref = [], []
    for path in smk.input.logs:
        f = read_npz(path)
        cal = calibration.fit_calibration(f["rate_dps"], f["ref_dps"])
        resid.append(calibration.apply_calibration(f["rate_dps"], cal) - f["ref_dps"])
        ref.append(f["ref_dps"])
    rows = variance.binned_residual_variance(np.concatenate(resid), np.concatenate(ref), width,
                                             int(cfg["min_samples"]))
    t1 = pd.read_csv(smk.input.table1).sort_values("rate_dps")
    source = (f"calibrated residual of {len(smk.input.logs)} changing-rate log(s) "
              f"({', '.join(smk.params.logs)}), bins of {width:g} deg/s")
    df = pd.DataFrame(rows, columns=["rate_dps", "ref_mean_dps", "n", "var_dps2"])
    exact = dict(zip(t1.rate_dps, t1.var_dps2))
    lo, hi = t1.rate_dps.min(), t1.rate_dps.max()
    df["rate_table_var_dps2"] = [exact.get(r, np.interp(r, t1.rate_dps, t1.var_dps2)
                                           if lo <= r <= hi and len(t1) > 1 else np.nan)
                                 for r in df.rate_dps]
    df["rate_table"] = ["measured" if r in exact else ("interpolated" if np.isfinite(v) else "")
                        for r, v in zip(df.rate_dps, df.rate_table_var_dps2)]
    df["over_rate_table"] = df.var_dps2 / df.rate_table_var_dps2
    df["source"] = source
    write_csv(smk.output.csv, df)


run(main, snakemake)  # noqa: F821
