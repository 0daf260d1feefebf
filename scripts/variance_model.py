"""Eq. 1: fit V(w) to Table 1 (w in rad/s), check the order, store both unit forms."""
import logging

import pandas as pd

from gyroakf import paper, variance
from gyroakf.io import write_csv, write_json
from gyroakf.rulekit import run


def best(orders, col):
    ok = orders[col].notna()
    return int(orders.order[orders[col][ok].idxmin()]) if ok.any() else None


def main(smk):
    cfg = smk.params.cfg
    t = pd.read_csv(smk.input.table)
    rate, var = t.rate_dps.to_numpy(), t.var_dps2.to_numpy()
    order = min(cfg["order"], rate.size - 1)
    if order < cfg["order"]:
        logging.warning("%s: %d rate(s) cannot fit a variance model of order %d "
                        "(variance_model.order); using order %d%s", smk.input.table, rate.size,
                        cfg["order"], order, " (a constant: A-KF = KF)" if order == 0 else "")
    coef = variance.fit_variance_model(rate, var, order)
    orders = pd.DataFrame(variance.order_selection(rate, var, cfg["max_order_checked"]),
                          columns=["order", "rss", "loo_rmse", "aicc"])
    write_csv(smk.output.orders, orders)
    lo, hi = float(rate.min()), float(rate.max())
    floored = variance.warn_if_floored(coef, lo, hi, cfg["floor_dps2"], smk.input.table)
    resid = var - variance.evaluate(coef, rate)
    model = {
        "form": "V(w) = sum_i c_i w^i, coefficients ascending (c0 first)",
        "sample_rate_hz": smk.params.fs_hz,
        "order": order, "order_configured": cfg["order"],
        "coef_rps": coef, "coef_dps": variance.coefficients_per_dps(coef),
        "floor_dps2": cfg["floor_dps2"], "rate_range_dps": [lo, hi],
        "floored_ranges_dps": floored,
        "v0_dps2": float(variance.evaluate(coef, 0.0, cfg["floor_dps2"])),
        "fit_rmse_dps2": float((resid**2).mean() ** 0.5),
        "best_order_loo": best(orders, "loo_rmse"), "best_order_aicc": best(orders, "aicc"),
        "paper_coef_rps": paper.EQ1_RPS,
    }
    logging.info("V(w) coefficients (rad/s, c0..): %s", coef)
    write_json(smk.output.model, model)


run(main, snakemake)  # noqa: F821
