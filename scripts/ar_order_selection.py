"""AIC and BIC of AR(1..N) on the differenced constant-rate logs, per log and pooled."""
import numpy as np

from gyroakf.common.errors import DataError
from gyroakf.io.preflight import SAMPLES_PER_AR_ORDER
from gyroakf.io.results import read_csv, read_npz, write_csv
from gyroakf.noise import timeseries as ts
from gyroakf.pipeline.rulekit import run


def resolve_d(cfg, stationarity_csv):
    if cfg["d"] == "auto":
        return int(read_csv(stationarity_csv)["chosen_d_overall"][0])
    return int(cfg["d"])


def main(smk):
    cfg = smk.params.cfg
    d = resolve_d(cfg, smk.input.stationarity)
    z = [np.diff(read_npz(p)["rate_dps"], n=d) for p in smk.input.logs]
    need = SAMPLES_PER_AR_ORDER * cfg["max_ar_order"]
    for path, zi in zip(smk.params.sources, z, strict=True):
        if zi.size < need:
            raise DataError(f"{path}: {zi.size} differenced samples, at least {need} needed for AR "
                            f"orders up to {cfg['max_ar_order']} (timeseries.max_ar_order)")
    scopes = [(i, r, [zi]) for i, r, zi in zip(smk.params.logs["ids"], smk.params.logs["rates"], z)]
    scopes.append(("pooled", np.nan, z))
    rows = []
    for scope, rate, series in scopes:
        fits = ts.select_order(series, cfg["max_ar_order"])
        best_aic = min(fits, key=lambda f: f["aic"])["n"]
        best_bic = min(fits, key=lambda f: f["bic"])["n"]
        for f in fits:
            rows.append({"scope": scope, "rate_dps": rate, "d": d, "n": f["n"],
                         "nobs": f["nobs"], "sigma2": f["sigma2"], "aic": f["aic"],
                         "bic": f["bic"], "best_aic": f["n"] == best_aic,
                         "best_bic": f["n"] == best_bic})
    write_csv(smk.output[0], rows)


run(main, snakemake)  # noqa: F821
