"""One dataset's forensic rows: for each filtered number the paper prints, the method as
written, the parameter that reproduces it and the metric definitions that do."""
import numpy as np

from gyroakf.common import jit, paper
from gyroakf.common.errors import DataError
from gyroakf.filters import kalman
from gyroakf.io.ingest import modelled_rate_hz
from gyroakf.io.results import read_json, read_npz, write_csv
from gyroakf.noise import allan
from gyroakf.pipeline.rulekit import run
from gyroakf.report import forensic


def main(smk):
    data, logs = {}, {}
    for exp, rate_dps in smk.params.rates_dps.items():
        log = logs[getattr(smk.input, exp)] = read_npz(getattr(smk.input, exp))
        z = log["rate_dps"]
        ref = log["ref_dps"] if "ref_dps" in log else np.full(z.size, float(rate_dps))
        data[exp] = {"z": z, "ref": ref}
    if modelled_rate_hz(logs) != smk.params.cfg["fs_hz"]:  # its sample counts are of the manifest's rate
        raise DataError(f"{', '.join(logs)}: held logs decimated to {modelled_rate_hz(logs):.6g} Hz: the "
                        f"forensic rows are of the manifest's {smk.params.cfg['fs_hz']:g} Hz "
                        "(reader.decimate_hold: false)")
    model = kalman.filter_model(read_json(smk.input.arima), read_json(smk.input.variance), "paper")
    jit.ensure_compiled([model["coeffs"].size], kalman.kf_and_akf, allan.oadev)
    rows = forensic.forensics(data, model, paper.numbers(), smk.params.cfg)
    write_csv(smk.output[0], rows)


run(main, snakemake)  # noqa: F821
