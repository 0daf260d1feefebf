"""One dataset's forensic rows: for each filtered number the paper prints, the method as
written, the parameter that reproduces it and the metric definitions that do."""
import numpy as np

from gyroakf.common import jit, paper
from gyroakf.filters import kalman
from gyroakf.io.results import read_json, read_npz, write_csv
from gyroakf.noise import allan
from gyroakf.pipeline.rulekit import run
from gyroakf.report import forensic


def main(smk):
    data = {}
    for exp, rate_dps in smk.params.rates_dps.items():
        log = read_npz(getattr(smk.input, exp))
        z = log["rate_dps"]
        ref = log["ref_dps"] if "ref_dps" in log else np.full(z.size, float(rate_dps))
        data[exp] = {"z": z, "ref": ref}
    model = kalman.filter_model(read_json(smk.input.arima), read_json(smk.input.variance), "paper")
    jit.ensure_compiled([model["coeffs"].size], kalman.kf_and_akf, allan.oadev)
    rows = forensic.forensics(data, model, paper.numbers(), smk.params.cfg)
    write_csv(smk.output[0], rows)


run(main, snakemake)  # noqa: F821
