"""Allan deviation of one series of the long log, with IEEE 952 terms (reading and fit)."""
import logging

from gyroakf import allan
from gyroakf.io import DataError, read_npz, write_json
from gyroakf.rulekit import run


def main(smk):
    cfg, fs = smk.params.allan, smk.params.fs_hz
    y = read_npz(smk.input.log)[smk.params.column][int(round(smk.params.burn_in_s * fs)):]
    taus = allan.log_taus(y.size, fs, cfg["taus_per_decade"], cfg["max_tau_fraction"])
    if taus.size < 3:
        raise DataError(f"{smk.input.log}: {y.size} samples give {taus.size} Allan taus, "
                        "at least 3 needed")
    a = allan.adev(y, fs, taus)
    ieee = allan.noise_terms(a, cfg["slope_tolerance"], cfg["min_edf"])
    fit = allan.fit_noise_terms(a, y.size, fs, allan.fit_terms_for(ieee),
                                cfg["bootstrap_replicas"], cfg["seed"], cfg["min_edf"],
                                domain=cfg["bootstrap_domain"])
    logging.info("%s: N %.3g deg/sqrt(h), B %.3g deg/h (fit)", smk.wildcards.series,
                 fit["N"]["value"], fit["B"]["value"])
    write_json(smk.output[0], {**a, "n": y.size, "ieee952": ieee, "fit": fit})


run(main, snakemake)  # noqa: F821
