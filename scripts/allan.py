"""Allan deviation of each series of every long log with IEEE 952 terms (reading and fit);
Fig. 9 (first long log), and for every long log the ADEV table, the noise terms and the
paper's A-KF/KF ADEV ratios (:func:`gyroakf.experiments.paper_runs.allan_analysis`)."""
import logging

import pandas as pd

from gyroakf.common import jit
from gyroakf.common.errors import DataError
from gyroakf.common.units import samples
from gyroakf.experiments import characterize, paper_runs, plotting
from gyroakf.io.ingest import modelled_rate_hz
from gyroakf.io.results import read_json, read_npz, save_figure, write_csv, write_json
from gyroakf.noise import allan
from gyroakf.pipeline.rulekit import run


def main(smk):
    cfg = smk.params.allan
    jit.ensure_compiled([], allan.oadev)
    outs = iter(smk.output.series)
    files, results, ratio_rows, first = {}, {}, [], None
    for log, user_file in zip(smk.params.logs, smk.params.sources, strict=True):
        paths = {name: getattr(smk.input, f"{source}__{log}")
                 for name, (source, _) in smk.params.series.items()}
        for path in paths.values():
            files.setdefault(path, read_npz(path))
        fs = modelled_rate_hz({p: files[p] for p in paths.values()})  # a held log: its sensor's
        burn = samples(smk.params.burn_in_s, fs)
        series = {name: files[paths[name]][column][burn:]
                  for name, (_, column) in smk.params.series.items()}
        known = {"raw": read_json(smk.input.imu_raw)} if log == smk.params.imu_log else {}
        try:
            a = paper_runs.allan_analysis(series, fs, cfg, known)
        except ValueError as e:  # the record is too short: every series of a log alike
            raise DataError(f"{user_file}: {e}") from None
        for name, r in a["series"].items():
            logging.info("%s %s: N %.3g deg/sqrt(h), B %.3g deg/h (fit)", log, name,
                         r["fit"]["N"]["value"], r["fit"]["B"]["value"])
            write_json(next(outs), r)
            results[log, name] = r
        ratio_rows += [{"log": log, **row} for row in a["ratios"]]
        first = first or a["series"]
    write_csv(smk.output.adev, characterize.adev_table(results, by=("log", "series")))
    write_csv(smk.output.terms, characterize.terms_table(results, by=("log", "series")))
    write_csv(smk.output.ratios, pd.DataFrame(ratio_rows))
    save_figure(plotting.fig9_allan(first, cfg["zoom_s"]), smk.output.fig)


run(main, snakemake)  # noqa: F821
