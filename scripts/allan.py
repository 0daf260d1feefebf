"""Allan deviation of each series of the long log with IEEE 952 terms (reading and fit);
Fig. 9, the ADEV table, the noise terms and the paper's A-KF/KF ADEV ratios."""
import logging

import numpy as np
import pandas as pd

from gyroakf import allan, plotting
from gyroakf.io import DataError, read_npz, save_figure, write_csv, write_json
from gyroakf.rulekit import run
from gyroakf.units import DPH_PER_DPS as DPH


def series(path: str, y: np.ndarray, fs: float, cfg: dict, name: str) -> dict:
    taus = allan.log_taus(y.size, fs, cfg["taus_per_decade"], cfg["max_tau_fraction"])
    if taus.size < 3:
        raise DataError(f"{path}: {y.size} samples give {taus.size} Allan taus, at least 3 needed")
    a = allan.adev(y, fs, taus)
    ieee = allan.noise_terms(a, cfg["slope_tolerance"], cfg["min_edf"])
    fit = allan.fit_noise_terms(a, y.size, fs, allan.fit_terms_for(ieee), cfg["bootstrap_replicas"],
                                cfg["seed"], cfg["min_edf"], domain=cfg["bootstrap_domain"])
    logging.info("%s: N %.3g deg/sqrt(h), B %.3g deg/h (fit)", name, fit["N"]["value"],
                 fit["B"]["value"])
    return {**a, "n": y.size, "ieee952": ieee, "fit": fit}


def main(smk):
    cfg, fs = smk.params.allan, smk.params.fs_hz
    burn = int(round(smk.params.burn_in_s * fs))
    logs = {}
    runs = {}
    for (name, (source, column)), out in zip(smk.params.series.items(), smk.output.series):
        path = getattr(smk.input, source)
        if path not in logs:
            logs[path] = read_npz(path)
        runs[name] = series(path, logs[path][column][burn:], fs, cfg, name)
        write_json(out, runs[name])
    adev_rows, term_rows = [], []
    for s, a in runs.items():
        for t, d, lo, hi, e in zip(a["tau_s"], a["adev_dps"], a["lo_dps"], a["hi_dps"], a["edf"]):
            adev_rows.append({"series": s, "tau_s": t, "adev_dph": d * DPH, "lo_dph": lo * DPH,
                              "hi_dph": hi * DPH, "edf": e})
        for method in ("ieee952", "fit"):
            for term, v in a[method].items():
                term_rows.append({"series": s, "method": method, "term": term, **v})
    write_csv(smk.output.adev, pd.DataFrame(adev_rows))
    write_csv(smk.output.terms, pd.DataFrame(term_rows))
    ratio_rows = []
    for source in sorted({s.split("_")[0] for s in runs if s != "raw"}):
        kf, akf = runs[f"{source}_kf"], runs[f"{source}_akf"]
        t = np.asarray(kf["tau_s"])
        for lo_s, hi_s in cfg["ratio_ranges_s"]:
            r, (c_lo, c_hi) = allan.mean_ratio(t, np.asarray(akf["adev_dps"]),
                                               np.asarray(kf["adev_dps"]), lo_s, hi_s)
            ratio_rows.append({"model_source": source, "tau_lo_s": lo_s, "tau_hi_s": hi_s,
                               "covered_lo_s": c_lo, "covered_hi_s": c_hi,
                               "akf_over_kf_adev": r})
    write_csv(smk.output.ratios, pd.DataFrame(ratio_rows))
    save_figure(plotting.fig9_allan(runs, cfg["zoom_s"]), smk.output.fig)


run(main, snakemake)  # noqa: F821
