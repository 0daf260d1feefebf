"""q and R(w) by maximising the Kalman filter likelihood of the constant-rate logs."""
import logging

import numpy as np

from gyroakf.common import jit
from gyroakf.filters import mle
from gyroakf.io.results import read_json, read_npz, write_csv, write_json
from gyroakf.pipeline.rulekit import run


def main(smk):
    cfg = smk.params.baselines
    rates = smk.params.rates
    arima, var = read_json(smk.input.arima), read_json(smk.input.variance)
    jit.ensure_compiled([len(arima["arima"])], mle.kf_loglik)
    order = min(cfg["mle_order"], len(set(rates)) - 1)
    z = [read_npz(p)["rate_dps"] for p in smk.input.logs]
    res = mle.mle_noise(z, rates, np.asarray(arima["arima"]), order=order,
                             burn_in=cfg["mle_burn_in"])
    if not res["converged"]:
        logging.warning("likelihood fit did not converge: %s", res["message"])
    logging.info("MLE q = %.4g +- %.2g (moment-based %.4g)", res["q"], res["q_se"], arima["q"])
    write_json(smk.output.model, {**{k: res[k] for k in ("q", "q_se", "var_coef_rps", "var_coef_se", "loglik",
                                                           "nobs", "converged", "message")},
                                  "order": order, "arima_n": arima["n"], "arima_d": arima["d"]})
    rows = [{"parameter": "q", "unit": "(deg/s)^2", "mle": res["q"], "se": res["q_se"],
             "moment_based": arima["q"]}]
    moment = var["var_coef_rps"]
    for i, (c, se) in enumerate(zip(res["var_coef_rps"], res["var_coef_se"])):
        rows.append({"parameter": f"c{i} of R(w), w in rad/s", "unit": f"(deg/s)^2/(rad/s)^{i}",
                     "mle": c, "se": se, "moment_based": moment[i] if i < len(moment) else np.nan})
    write_csv(smk.output.table, rows)


run(main, snakemake)  # noqa: F821
