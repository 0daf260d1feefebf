"""Fit the chosen AR(n) to the differenced logs, expand to ARIMA(n,d,0), residuals, q."""
import logging

import numpy as np

from gyroakf.io.ingest import modelled_rate_hz
from gyroakf.io.results import read_csv, read_npz, write_csv, write_json
from gyroakf.noise import timeseries as ts
from gyroakf.pipeline.rulekit import run


def main(smk):
    cfg = smk.params.cfg
    orders = read_csv(smk.input.orders)
    d = int(orders["d"][0])
    st = read_csv(smk.input.stationarity)
    first = np.unique(st["log_id"], return_index=True)[1]  # a row per log (one per test in the file)
    tests_d = int(st["chosen_d_overall"][0])
    agree = int((st["chosen_d_log"][first] == tests_d).sum())
    kind = "constant-rate logs" if np.isfinite(smk.params.logs["rates"]).all() else "aligned residuals"
    d_reason = (f"ADF/KPSS choose d = {tests_d} for {agree} of {first.size} {kind}"
                + (" (timeseries.d: auto)" if cfg["d"] == "auto" else f"; configured d = {d}"))
    pooled = orders["scope"] == "pooled"
    fits = [{"n": int(n), "aic": float(a), "bic": float(b)}
            for n, a, b in zip(orders["n"][pooled], orders["aic"][pooled], orders["bic"][pooled])]
    n, criterion = ts.resolve_order(cfg["ar_order"], fits)
    logs = {p: read_npz(p) for p in smk.input.logs}
    x = [log["rate_dps"] for log in logs.values()]
    z = [np.diff(xi, n=d) for xi in x]
    ids, rates = smk.params.logs["ids"], smk.params.logs["rates"]

    model = ts.arima_model(x, d, n)
    rows = []
    for log_id, rate, zi in zip(ids, rates, z):
        f = ts.fit_ar([zi], n)
        rows += coefficient_rows(log_id, rate, d, n, f, ts.implied(f["ar"], [zi]))
    pooled = {"ar": model["ar"], "se": model["ar_se"], "sigma2": model["sigma2"]}
    rows = coefficient_rows("pooled", np.nan, d, n, pooled, model["implied"]) + rows
    write_csv(smk.output.coefficients, rows)

    pm = ts.paper_model()
    resid_paper = [float(np.var(ts.residuals(xi, pm["arima"]))) for xi in x]
    logging.info("AR(%d) on d=%d differences (%s): %s; q = %.5g", n, d, criterion,
                 np.round(model["ar"], 4), model["q"])
    write_json(smk.output.model, {
        "sample_rate_hz": modelled_rate_hz(logs), "d": d, "d_reason": d_reason, "n": n,
        "criterion": criterion,
        "ar": model["ar"], "ar_se": model["ar_se"], "arima": model["arima"],
        "phi": ts.companion(model["arima"]), "q": model["q"],
        "residual_var_by_rate": {"rate_dps": rates, "fitted": model["residual_var"],
                                 "paper_model": resid_paper},
        "implied": model["implied"],
        "paper": pm,
    })


def coefficient_rows(scope, rate, d, n, fit, info):
    return [{"scope": scope, "rate_dps": rate, "d": d, "n": n, "lag": i, "phi": c, "se": se,
             "sigma2": fit["sigma2"], **info}
            for i, (c, se) in enumerate(zip(fit["ar"], fit["se"]), start=1)]


run(main, snakemake)  # noqa: F821
