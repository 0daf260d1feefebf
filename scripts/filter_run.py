"""Run the KF and the A-KF on one experiment's log with one model source."""
import logging

import numpy as np

from gyroakf import kalman
from gyroakf.io import DataError, read_json, read_npz, write_npz
from gyroakf.rulekit import run


def main(smk):
    cfg, rate_dps = smk.params.filter, smk.params.rate_dps
    log = read_npz(smk.input.log)
    z = log["rate_dps"]
    ref = log.get("ref_dps")
    if ref is None and rate_dps is not None:
        ref = np.full(z.size, rate_dps)  # commanded rate of a constant-rate log
    model = kalman.filter_model(read_json(smk.input.arima), read_json(smk.input.variance),
                                smk.wildcards.source, cfg["r_static"])
    if cfg["rate_source"] == "reference" and ref is None:
        raise DataError(f"{smk.input.log}: filter.rate_source is 'reference' but the log has none")
    kf, akf, r_akf = kalman.kf_and_akf(z, model["coeffs"], model["q"], model["r_static"],
                                       model["var_coef_rps"], model["floor_dps2"],
                                       cfg["rate_source"], ref)
    logging.info("%s model: R_static %.5g, A-KF R mean %.5g (range %.5g..%.5g), q %.5g",
                 smk.wildcards.source, model["r_static"], r_akf.mean(), r_akf.min(),
                 r_akf.max(), model["q"])
    write_npz(smk.output[0], t_s=log["t_s"], raw=z, kf=kf, akf=akf, r_akf=r_akf,
              ref=ref if ref is not None else np.full(z.size, np.nan),
              r_static=model["r_static"], q=model["q"], rate_source=cfg["rate_source"])


run(main, snakemake)  # noqa: F821
