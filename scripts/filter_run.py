"""Run the KF, the A-KF and the baselines on every run (each experiment's logs) with each model source."""
import logging

import numpy as np

from gyroakf import iae, jit, kalman, rts, sage_husa, vb
from gyroakf.io import DataError, read_json, read_npz, write_npz
from gyroakf.rulekit import run


def filter_log(path, log, model, source, cfg, bl, rate_dps, mle, out):
    z = log["rate_dps"]
    ref = log.get("ref_dps")
    if ref is None and rate_dps is not None:
        ref = np.full(z.size, rate_dps)  # commanded rate of a constant-rate log
    if cfg["rate_source"] == "reference" and ref is None:
        raise DataError(f"{path}: filter.rate_source is 'reference' but the log has none")
    c, q, r0 = model["coeffs"], model["q"], model["r_static"]
    kf, akf, r_akf = kalman.kf_and_akf(z, c, q, r0, model["var_coef_rps"], model["floor_dps2"],
                                       cfg["rate_source"], ref)
    logging.info("%s, %s model: R_static %.5g, A-KF R mean %.5g (range %.5g..%.5g), q %.5g",
                 path, source, r0, r_akf.mean(), r_akf.min(), r_akf.max(), q)
    series = {
        "sage_husa": sage_husa.sage_husa(z, c, q, r0, r0, b=bl["sage_husa_b"])[0],
        "iae": iae.innovation_adaptive(z, c, q, r0, r0, window=bl["iae_window"])[0],
        "vb": vb.vb_adaptive(z, c, q, r0, r0, rho=bl["vb_rho"], iterations=bl["vb_iterations"])[0],
        "rts": rts.rts_smoother(z, c, q, r0, r0),
    }
    if source == "fitted":  # the A-KF with q and R(w) from the likelihood fit
        series["akf_mle"] = kalman.run_filter(z, c, mle["q"], r0, var_coef_rps=mle["var_coef_rps"],
                                              floor_dps2=model["floor_dps2"], store_r=False)[0]
    write_npz(out, t_s=log["t_s"], raw=z, kf=kf, akf=akf, r_akf=r_akf,
              ref=ref if ref is not None else np.full(z.size, np.nan),
              r_static=r0, q=q, rate_source=cfg["rate_source"], **series)


def main(smk):
    cfg, bl = smk.params.filter, smk.params.baselines
    arima, variance = read_json(smk.input.arima), read_json(smk.input.variance)
    jit.ensure_compiled([len(arima["arima"]), len(arima["paper"]["arima"])], kalman.kf_and_akf,
                        rts.rts_smoother, sage_husa.sage_husa, iae.innovation_adaptive, vb.vb_adaptive)
    mle = read_json(smk.input.mle) if hasattr(smk.input, "mle") else None
    logs = {}
    for r, out in zip(smk.params.runs, smk.output, strict=True):
        path = getattr(smk.input, r["run"])
        if path not in logs:
            logs[path] = read_npz(path)
        model = kalman.filter_model(arima, variance, r["source"], cfg["r_static"])
        filter_log(path, logs[path], model, r["source"], cfg, bl, r["rate_dps"], mle, out)


run(main, snakemake)  # noqa: F821
