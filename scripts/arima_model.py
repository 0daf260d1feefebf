"""Fit the chosen AR(n) to the differenced logs, expand to ARIMA(n,d,0), residuals, q."""
import logging

import numpy as np
import pandas as pd

from gyroakf import timeseries as ts
from gyroakf.io import read_npz, write_csv, write_json
from gyroakf.rulekit import run


def chosen_order(cfg, orders: pd.DataFrame) -> tuple[int, str]:
    pooled = orders[orders.scope == "pooled"]
    if isinstance(cfg["ar_order"], int):
        return cfg["ar_order"], "fixed"
    crit = cfg["ar_order"]
    return int(pooled.n[pooled[f"best_{crit}"]].iloc[0]), crit


def implied(ar, z_list):
    roots = ts.ar_roots(ar)
    return {"min_root_modulus": float(np.abs(roots).min()),
            "ar_stationary": bool(np.all(np.abs(roots) > 1.0)),
            "diff_lag1_autocorr": float(np.mean([ts.lag1_autocorrelation(z) for z in z_list]))}


def main(smk):
    cfg = smk.params.cfg
    orders = pd.read_csv(smk.input.orders)
    d = int(orders.d.iloc[0])
    n, criterion = chosen_order(cfg, orders)
    x = [read_npz(p)["rate_dps"] for p in smk.input.logs]
    z = [np.diff(xi, n=d) for xi in x]
    ids, rates = smk.params.logs["ids"], smk.params.logs["rates"]

    rows = []
    for scope, rate, series in [("pooled", np.nan, z)] + list(zip(ids, rates, [[zi] for zi in z])):
        f = ts.fit_ar(series, n)
        info = implied(f["ar"], series)
        for i, (c, se) in enumerate(zip(f["ar"], f["se"]), start=1):
            rows.append({"scope": scope, "rate_dps": rate, "d": d, "n": n, "lag": i,
                         "phi": c, "se": se, "sigma2": f["sigma2"], **info})
        if scope == "pooled":
            pooled = f
            pooled_info = info
    write_csv(smk.output.coefficients, pd.DataFrame(rows))

    arima = ts.expand_arima(pooled["ar"], d)
    paper_arima = ts.expand_arima(ts.PAPER_AR, 1)
    resid = [float(np.var(ts.residuals(xi, arima))) for xi in x]
    resid_paper = [float(np.var(ts.residuals(xi, paper_arima))) for xi in x]
    q = float(np.mean(resid))
    logging.info("AR(%d) on d=%d differences (%s): %s; q = %.5g", n, d, criterion,
                 np.round(pooled["ar"], 4), q)
    write_json(smk.output.model, {
        "sample_rate_hz": smk.params.fs_hz, "d": d, "n": n, "criterion": criterion,
        "ar": pooled["ar"], "ar_se": pooled["se"], "arima": arima,
        "phi": ts.companion(arima), "q": q,
        "residual_var_by_rate": {"rate_dps": rates, "fitted": resid, "paper_model": resid_paper},
        "implied": pooled_info,
        "paper": {"d": 1, "n": 3, "ar": ts.PAPER_AR, "arima": paper_arima,
                  "phi": ts.companion(paper_arima), "q": ts.PAPER_Q_DPS2},
    })


run(main, snakemake)  # noqa: F821
