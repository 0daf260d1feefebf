"""Every filter on every experiment with the same metrics; low-pass filters at the A-KF's lag."""
import numpy as np
import pandas as pd

from gyroakf import lowpass, metrics, plotting
from gyroakf.io import read_npz, save_figure, write_csv
from gyroakf.rulekit import run
from gyroakf.units import MS_PER_S, samples

FILTERS = ["kf", "akf", "akf_mle", "sage_husa", "iae", "vb", "rts"]


def main(smk):
    exp = smk.params.exp
    fs = exp["fs_hz"]
    b, max_lag = samples(exp["burn_in_s"], fs), samples(exp["max_lag_s"], fs)
    rows = []
    for source in smk.params.sources:
        runs = {e: read_npz(getattr(smk.input, f"{source}_{e}"))
                for e in ("constant", "changing", "long") if hasattr(smk.input, f"{source}_{e}")}
        series = {e: {f: r[f] for f in ["raw"] + FILTERS if f in r} for e, r in runs.items()}
        lag = np.nan
        if "changing" in runs:
            c = runs["changing"]
            lag = metrics.error_decomposition(c["akf"][b:], c["ref"][b:], fs, max_lag)["lag_samples"]
            alpha = lowpass.lowpass_alpha_for_lag(max(lag, 0.0))
            n_ma = lowpass.moving_average_for_lag(max(lag, 0.0))
            for s in series.values():
                s["lowpass_iir"] = lowpass.first_order_lowpass(s["raw"], alpha)
                s["moving_average"] = lowpass.moving_average(s["raw"], n_ma)
        for f in series[next(iter(series))]:
            if f == "raw":
                continue
            row = {"model_source": source, "filter": f, "akf_lag_samples": lag,
                   "logs": "; ".join(f"{e}: {i}" for e, i in smk.params.logs.items())}
            for e in ("constant", "long"):
                if e in series:
                    row[f"{e}_var_ratio"] = (np.var(series[e][f][b:], ddof=1)
                                             / np.var(series[e]["raw"][b:], ddof=1))
            if "changing" in series:
                ref = runs["changing"]["ref"][b:]
                d = metrics.error_decomposition(series["changing"][f][b:], ref, fs, max_lag)
                raw = np.var(series["changing"]["raw"][b:] - ref, ddof=1)
                row |= {"changing_err_var_ratio": d["err_var"] / raw, "changing_lag_ms": d["lag_ms"],
                        "changing_noise_var": d["noise_var"]}
            row["status"] = "; ".join(dict.fromkeys(
                st for st in (metrics.filter_status(row[k], row.get("changing_lag_ms") if
                                                    k.startswith("changing") else None,
                                                    MS_PER_S * max_lag / fs)
                              for k in row if k.endswith("_ratio")) if st != "ok")) or "ok"
            rows.append(row)
    df = pd.DataFrame(rows)
    write_csv(smk.output.table, df)
    save_figure(plotting.baselines(df, MS_PER_S * max_lag / fs), smk.output.fig)


run(main, snakemake)  # noqa: F821
