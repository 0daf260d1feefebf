"""Eq. 1: fit V(w) to Table 1 (w in rad/s), check the order, store both unit forms."""
import logging

import pandas as pd

from gyroakf import variance
from gyroakf.io import DataError, write_csv, write_json
from gyroakf.rulekit import run


def main(smk):
    cfg = smk.params.cfg
    t = pd.read_csv(smk.input[0])
    rate, var = t.rate_dps.to_numpy(), t.var_dps2.to_numpy()
    if rate.size <= cfg["order"]:
        raise DataError(f"{smk.input[0]}: {rate.size} rates cannot fit a variance model of "
                        f"order {cfg['order']} (config variance_model.order)")
    coef = variance.fit_variance_model(rate, var, cfg["order"])
    orders = pd.DataFrame(variance.order_selection(rate, var, cfg["max_order_checked"]))
    write_csv(smk.output.orders, orders)
    lo, hi = float(rate.min()), float(rate.max())
    floored = variance.warn_if_floored(coef, lo, hi, cfg["floor_dps2"], smk.input[0])
    resid = var - variance.evaluate(coef, rate)
    model = {
        "form": "V(w) = sum_i c_i w^i, coefficients ascending (c0 first)",
        "order": cfg["order"],
        "coef_rps": coef, "coef_dps": variance.coefficients_per_dps(coef),
        "floor_dps2": cfg["floor_dps2"], "rate_range_dps": [lo, hi],
        "floored_ranges_dps": floored,
        "v0_dps2": float(variance.evaluate(coef, 0.0, cfg["floor_dps2"])),
        "fit_rmse_dps2": float((resid**2).mean() ** 0.5),
        "best_order_loo": int(orders.order[orders.loo_rmse.idxmin()]),
        "best_order_aicc": int(orders.order[orders.aicc.idxmin()]),
        "paper_coef_rps": variance.PAPER_EQ1_RPS,
    }
    logging.info("V(w) coefficients (rad/s, c0..): %s", coef)
    write_json(smk.output.model, model)


run(main, snakemake)  # noqa: F821
