"""Run the KF, the A-KF and the baselines on one experiment's log with one model source."""
import logging

import numpy as np

from gyroakf import iae, kalman, rts, sage_husa, vb
from gyroakf.io import DataError, read_json, read_npz, write_npz
from gyroakf.rulekit import run


def main(smk):
    cfg, rate_dps, bl = smk.params.filter, smk.params.rate_dps, smk.params.baselines
    log = read_npz(smk.input.log)
    z = log["rate_dps"]
    ref = log.get("ref_dps")
    if ref is None and rate_dps is not None:
        ref = np.full(z.size, rate_dps)  # commanded rate of a constant-rate log
    model = kalman.filter_model(read_json(smk.input.arima), read_json(smk.input.variance),
                                smk.wildcards.source, cfg["r_static"])
    if cfg["rate_source"] == "reference" and ref is None:
        raise DataError(f"{smk.input.log}: filter.rate_source is 'reference' but the log has none")
    c, q, r0 = model["coeffs"], model["q"], model["r_static"]
    kf, akf, r_akf = kalman.kf_and_akf(z, c, q, r0, model["var_coef_rps"], model["floor_dps2"],
                                       cfg["rate_source"], ref)
    logging.info("%s model: R_static %.5g, A-KF R mean %.5g (range %.5g..%.5g), q %.5g",
                 smk.wildcards.source, r0, r_akf.mean(), r_akf.min(), r_akf.max(), q)
    series = {
        "sage_husa": sage_husa.sage_husa(z, c, q, r0, r0, b=bl["sage_husa_b"])[0],
        "iae": iae.innovation_adaptive(z, c, q, r0, r0, window=bl["iae_window"])[0],
        "vb": vb.vb_adaptive(z, c, q, r0, r0, rho=bl["vb_rho"], iterations=bl["vb_iterations"])[0],
        "rts": rts.rts_smoother(z, c, q, r0, r0),
    }
    if hasattr(smk.input, "mle"):  # the A-KF with q and R(w) from the likelihood fit
        mle = read_json(smk.input.mle)
        series["akf_mle"] = kalman.run_filter(z, c, mle["q"], r0, poly_rps=mle["coef_rps"],
                                              floor_dps2=model["floor_dps2"], store_r=False)[0]
    write_npz(smk.output[0], t_s=log["t_s"], raw=z, kf=kf, akf=akf, r_akf=r_akf,
              ref=ref if ref is not None else np.full(z.size, np.nan),
              r_static=r0, q=q, rate_source=cfg["rate_source"], **series)


run(main, snakemake)  # noqa: F821
