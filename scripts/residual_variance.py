"""Table 1 without a rate table: the calibrated residual (gyro - reference) of every
changing-rate log, binned by reference rate; beside it the rate-table Table 1 where it
covers the rate."""
import numpy as np

from gyroakf import calibration, variance
from gyroakf.io import read_csv, read_npz, write_csv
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
    t1 = read_csv(smk.input.table1)
    order = np.argsort(t1["rate_dps"], kind="stable")
    t_rate, t_var = t1["rate_dps"][order], t1["var_dps2"][order]
    source = (f"calibrated residual of {len(smk.input.logs)} changing-rate log(s) "
              f"({', '.join(smk.params.logs)}), bins of {width:g} deg/s")
    exact = dict(zip(t_rate.tolist(), t_var.tolist()))
    for row in rows:
        r = row["rate_dps"]
        v = exact.get(r, np.interp(r, t_rate, t_var) if t_rate.size > 1 and t_rate[0] <= r <= t_rate[-1]
                      else np.nan)
        with np.errstate(divide="ignore", invalid="ignore"):
            over = np.float64(row["var_dps2"]) / v
        row |= {"rate_table_var_dps2": v,
                "rate_table": "measured" if r in exact else ("interpolated" if np.isfinite(v) else ""),
                "over_rate_table": over, "source": source}
    write_csv(smk.output.csv, rows, columns=["rate_dps", "ref_mean_dps", "n", "var_dps2",
                                             "rate_table_var_dps2", "rate_table", "over_rate_table",
                                             "source"])


run(main, snakemake)  # noqa: F821
