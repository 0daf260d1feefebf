"""Table 1 without a rate table: the calibrated and time-aligned residual (gyro - delayed
reference) of every changing-rate log, binned by reference rate, with the unaligned residual
and the rate-of-change terms; beside it the rate-table Table 1 where it covers the rate."""
import numpy as np

from gyroakf.common.units import MS_PER_S
from gyroakf.io.ingest import modelled_rate_hz
from gyroakf.io.results import read_csv, read_npz, write_csv
from gyroakf.noise import variance
from gyroakf.pipeline.rulekit import run


def main(smk):
    cfg = smk.params.cfg
    width = float(cfg["bin_width_dps"])
    # the log as read where ingest calibrated it (calibration: {apply: true})
    files = {p: read_npz(p) for p in smk.input.logs}
    logs = [(f.get("raw_rate_dps", f["rate_dps"]), f.get("raw_ref_dps", f["ref_dps"]))
            for f in files.values()]
    out = variance.motion_residual_variance(logs, modelled_rate_hz(files), width, int(cfg["min_samples"]),
                                            smk.params.max_delay_ms / MS_PER_S)
    rows = out["rows"]
    delays = ", ".join(f"{log} {f['delay_ms']:.2f} +- {f['delay_se_ms']:.2f} ms"
                       for log, f in zip(smk.params.logs, out["fits"], strict=True))
    t1 = read_csv(smk.input.table1) if hasattr(smk.input, "table1") else {"rate_dps": np.array([]),
                                                                         "var_dps2": np.array([])}
    order = np.argsort(t1["rate_dps"], kind="stable")
    t_rate, t_var = t1["rate_dps"][order], t1["var_dps2"][order]
    source = (f"calibrated and aligned residual of {len(smk.input.logs)} changing-rate log(s) "
              f"(gyro delay {delays}), bins of {width:g} deg/s")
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
    write_csv(smk.output.csv, rows, columns=["rate_dps", "ref_mean_dps", "n", "var_dps2", "var_se_dps2",
                                             "var_unaligned_dps2", "rate_of_change_share",
                                             "var_per_ms2_dps2", "delay_se_var_dps2",
                                             "rate_table_var_dps2", "rate_table", "over_rate_table",
                                             "source"])


run(main, snakemake)  # noqa: F821
