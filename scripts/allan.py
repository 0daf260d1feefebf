"""Allan deviation of each series of every long log with IEEE 952 terms (reading and fit);
Fig. 9 (first long log), and for every long log the ADEV table, the noise terms and the
paper's A-KF/KF ADEV ratios."""
import logging

import numpy as np
import pandas as pd

from gyroakf import allan, characterize, plotting
from gyroakf.io import DataError, read_npz, save_figure, write_csv, write_json
from gyroakf.rulekit import run
from gyroakf.units import DPH_PER_DPS as DPH


def main(smk):
    cfg, fs = smk.params.allan, smk.params.fs_hz
    burn = int(round(smk.params.burn_in_s * fs))
    outs = iter(smk.output.series)
    files, adev_rows, term_rows, ratio_rows, first = {}, [], [], [], None
    for log in smk.params.logs:
        runs = {}
        for name, (source, column) in smk.params.series.items():
            path = getattr(smk.input, f"{source}__{log}")
            if path not in files:
                files[path] = read_npz(path)
            try:
                runs[name] = characterize.series_noise(files[path][column][burn:], fs, cfg)
            except ValueError as e:
                raise DataError(f"{path}: {e}") from None
            logging.info("%s %s: N %.3g deg/sqrt(h), B %.3g deg/h (fit)", log, name,
                         runs[name]["fit"]["N"]["value"], runs[name]["fit"]["B"]["value"])
            write_json(next(outs), runs[name])
        first = first or runs
        for s, a in runs.items():
            for t, d, lo, hi, e in zip(a["tau_s"], a["adev_dps"], a["lo_dps"], a["hi_dps"], a["edf"]):
                adev_rows.append({"log": log, "series": s, "tau_s": t, "adev_dph": d * DPH,
                                  "lo_dph": lo * DPH, "hi_dph": hi * DPH, "edf": e})
            for method in ("ieee952", "fit"):
                for term, v in a[method].items():
                    term_rows.append({"log": log, "series": s, "method": method, "term": term, **v})
        for source in sorted({s.split("_")[0] for s in runs if s != "raw"}):
            kf, akf = runs[f"{source}_kf"], runs[f"{source}_akf"]
            t = np.asarray(kf["tau_s"])
            for lo_s, hi_s in cfg["ratio_ranges_s"]:
                r, (c_lo, c_hi) = allan.mean_ratio(t, np.asarray(akf["adev_dps"]),
                                                   np.asarray(kf["adev_dps"]), lo_s, hi_s)
                ratio_rows.append({"log": log, "model_source": source, "tau_lo_s": lo_s,
                                   "tau_hi_s": hi_s, "covered_lo_s": c_lo, "covered_hi_s": c_hi,
                                   "akf_over_kf_adev": r})
    write_csv(smk.output.adev, pd.DataFrame(adev_rows))
    write_csv(smk.output.terms, pd.DataFrame(term_rows))
    write_csv(smk.output.ratios, pd.DataFrame(ratio_rows))
    save_figure(plotting.fig9_allan(first, cfg["zoom_s"]), smk.output.fig)


run(main, snakemake)  # noqa: F821
