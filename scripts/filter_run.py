"""Run the KF and the A-KF on every run (each experiment's logs) with each model source."""
import logging

import numpy as np

from gyroakf.common import jit
from gyroakf.common.errors import DataError
from gyroakf.filters import gmwm_kf, kalman
from gyroakf.io.results import read_json, read_npz, write_npz
from gyroakf.pipeline.rulekit import filter_models, run


def filter_log(path, log, model, source, cfg, rate_dps, out, fs_model_hz):
    z = log["rate_dps"]
    ref = log.get("ref_dps")
    if ref is None and rate_dps is not None:
        ref = np.full(z.size, rate_dps)  # commanded rate of a constant-rate log
    if cfg["rate_source"] == "reference" and ref is None:
        raise DataError(f"{path}: filter.rate_source is 'reference' but the log has none")
    q, r0 = model["q"], model["r_static"]
    kf, akf, r_akf = kalman.kf_and_akf(z, model, cfg["rate_source"], ref)
    logging.info("%s, %s model: R_static %.5g, A-KF R mean %.5g (range %.5g..%.5g), q %.5g",
                 path, source, r0, r_akf.mean(), r_akf.min(), r_akf.max(), q)
    if not np.isclose(float(log["fs_hz"]), fs_model_hz):
        logging.warning("%s: the %s model was fitted at %.6g Hz and is run on this log at %.6g Hz "
                        "(a held log decimated to its sensor's rate: reader.decimate_hold)", path, source,
                        fs_model_hz, float(log["fs_hz"]))
    write_npz(out, t_s=log["t_s"], fs_hz=log["fs_hz"], raw=z, kf=kf, akf=akf, r_akf=r_akf,
              ref=ref if ref is not None else np.full(z.size, np.nan),
              r_static=r0, q=q, rate_source=cfg["rate_source"])


def main(smk):
    cfg = smk.params.filter
    models = filter_models(smk)
    fs_model_hz = float(read_json(smk.input.arima)["sample_rate_hz"])  # the AR model's logs' rate
    jit.ensure_compiled(kalman.companion_sizes(models.values()), kalman.kf_and_akf,
                        *([gmwm_kf.gmwm_filter_core] if "gmwm" in models else []))
    logs = {}
    for r, out in zip(smk.params.runs, smk.output, strict=True):
        path = getattr(smk.input, r["run"])
        if path not in logs:
            logs[path] = read_npz(path)
        filter_log(path, logs[path], models[r["source"]], r["source"], cfg, r["rate_dps"], out,
                   fs_model_hz)


run(main, snakemake)  # noqa: F821
