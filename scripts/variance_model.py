"""Eq. 1: fit V(w) to Table 1 (w in rad/s), check the order, store both unit forms."""
import logging

from gyroakf.common import paper
from gyroakf.io.results import read_csv, write_csv, write_json
from gyroakf.noise import variance
from gyroakf.pipeline.rulekit import run


def main(smk):
    cfg = smk.params.cfg
    t = read_csv(smk.input.table)
    rate, var = t["rate_dps"], t["var_dps2"]
    vm = variance.variance_model(rate, var, cfg["order"], cfg["floor_dps2"], smk.input.table,
                                 cfg["max_order_checked"])
    var_coef_rps = vm["var_coef_rps"]
    logging.info("variance model order %d: %s", vm["order"], vm["order_reason"])
    write_csv(smk.output.orders, vm["order_rows"], columns=["order", "rss", "loo_rmse", "aicc"])
    model = {
        "form": "V(w) = sum_i c_i w^i, coefficients ascending (c0 first)",
        "source": smk.params.source, "source_table": str(smk.input.table),
        "sample_rate_hz": smk.params.fs_hz,
        "order": vm["order"], "order_configured": cfg["order"],
        "var_coef_rps": var_coef_rps, "var_coef_dps": variance.coefficients_per_dps(var_coef_rps),
        "floor_dps2": cfg["floor_dps2"], "rate_range_dps": vm["rate_range_dps"],
        "floored_ranges_dps": vm["floored_ranges_dps"],
        "v0_dps2": vm["v0_dps2"], "fit_rmse_dps2": vm["fit_rmse_dps2"],
        "order_reason": vm["order_reason"],
        "best_order_loo": vm["best_order_loo"], "best_order_aicc": vm["best_order_aicc"],
        "paper_var_coef_rps": paper.EQ1_RPS,
    }
    logging.info("V(w) coefficients (rad/s, c0..): %s", var_coef_rps)
    write_json(smk.output.model, model)


run(main, snakemake)  # noqa: F821
