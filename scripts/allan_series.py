"""Allan deviation of one series of the long log, with IEEE 952 terms (reading and fit)."""
import logging

from gyroakf import characterize
from gyroakf.io import DataError, read_npz, write_json
from gyroakf.rulekit import run


def main(smk):
    fs = smk.params.fs_hz
    y = read_npz(smk.input.log)[smk.params.column][int(round(smk.params.burn_in_s * fs)):]
    try:
        out = characterize.series_noise(y, fs, smk.params.allan)
    except ValueError as e:
        raise DataError(f"{smk.input.log}: {e}") from None
    logging.info("%s: N %.3g deg/sqrt(h), B %.3g deg/h (fit)", smk.wildcards.series,
                 out["fit"]["N"]["value"], out["fit"]["B"]["value"])
    write_json(smk.output[0], out)


run(main, snakemake)  # noqa: F821
