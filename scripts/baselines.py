"""The baseline filters on the first run of every experiment, every filter measured the same
way as KF and A-KF; low-pass filters at the A-KF's lag."""
import numpy as np
import pandas as pd

from gyroakf.common import jit
from gyroakf.common.units import MS_PER_S, samples
from gyroakf.experiments import metrics, plotting
from gyroakf.filters import iae, kalman, lowpass, rts, sage_husa, vb
from gyroakf.io.ingest import modelled_rate_hz
from gyroakf.io.results import read_json, read_npz, save_figure, write_csv
from gyroakf.pipeline.rulekit import run


def baseline_series(z, model, bl, mle):
    """The adaptive-R filters and the smoother with the model's q and R_static, and the A-KF
    with q and R(w) from the likelihood fit (``mle``, fitted model only)."""
    c, q, r0 = model["coeffs"], model["q"], model["r_static"]
    series = {}
    if mle is not None:
        series["akf_mle"] = kalman.run_filter(z, c, mle["q"], r0, var_coef_rps=mle["var_coef_rps"],
                                              floor_dps2=model["floor_dps2"], store_r=False)[0]
    return series | {
        "sage_husa": sage_husa.sage_husa(z, c, q, r0, r0, b=bl["sage_husa_b"])[0],
        "iae": iae.innovation_adaptive(z, c, q, r0, r0, window=bl["iae_window"])[0],
        "vb": vb.vb_adaptive(z, c, q, r0, r0, rho=bl["vb_rho"], iterations=bl["vb_iterations"])[0],
        "rts": rts.rts_smoother(z, c, q, r0, r0),
    }


def main(smk):
    exp = smk.params.exp
    arima, variance = read_json(smk.input.arima), read_json(smk.input.variance)
    jit.ensure_compiled(kalman.state_sizes(arima), kalman.kf_and_akf, rts.rts_smoother, sage_husa.sage_husa,
                        iae.innovation_adaptive, vb.vb_adaptive, lowpass.first_order_lowpass)
    rows = []
    for source in smk.params.sources:
        model = kalman.filter_model(arima, variance, source, smk.params.filter["r_static"])
        mle = read_json(smk.input.mle) if source == "fitted" and hasattr(smk.input, "mle") else None
        runs = {e: read_npz(getattr(smk.input, f"{source}_{e}"))
                for e in ("constant", "changing", "long") if hasattr(smk.input, f"{source}_{e}")}
        fs = modelled_rate_hz({smk.params.logs[e]: r for e, r in runs.items()})
        b, max_lag = samples(exp["burn_in_s"], fs), samples(exp["max_lag_s"], fs)
        series = {e: {"raw": r["raw"], "kf": r["kf"], "akf": r["akf"],
                      **baseline_series(r["raw"], model, smk.params.baselines, mle)}
                  for e, r in runs.items()}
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
