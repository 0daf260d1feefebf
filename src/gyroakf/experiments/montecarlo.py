"""Monte Carlo replicates of the simulated dataset: are the reported ratios more than noise?

One replicate is the whole method on a freshly seeded copy of the simulated experiment, by
the same stage functions the pipeline's rules call: Table 1 -> V(w) (Eq. 1) -> d, AR order,
ARIMA(n,d,0) and q (Eq. 9-10) -> filter model -> KF and A-KF on the constant-rate,
changing-rate and long runs, for each model source, measured by :mod:`gyroakf.experiments.paper_runs`
(ratios and the ADEV ratios of Fig. 9). The
simulator's calibration (scale error, drift) is held fixed: it is part of the sensor, not of
the replicate. Every ratio the reproduction report compares is returned, so their spread over
replicates is the replication noise of each number.
"""

from __future__ import annotations

import numpy as np

from gyroakf.common.units import samples

EXPERIMENTS = ("constant", "changing", "long")


def replicate(p: dict, cal: dict, cfg: dict, seed: int) -> dict:
    """Every ratio of one replicate: the pipeline's stage functions chained on simulated logs.

    ``p``: simulator parameters (as the pipeline's sim_params); ``cal``: {scale_error,
    drift_amplitude_dps}; ``cfg``: {rates_dps, constant_rate_dps, variance_order, floor_dps2,
    max_order_checked, d (an order or 'auto'), ar_order ('aic', 'bic' or n), max_ar_order, alpha,
    max_test_samples, r_static, rate_source, model_sources, burn_in_s, taus_per_decade,
    max_tau_fraction, adev_ranges_s}."""
    # Here, not at the top: they load numba, which the summary job (summarise) does not need.
    from gyroakf.common import jit
    from gyroakf.filters import kalman
    from gyroakf.io import simulate
    from gyroakf.noise import allan
    from gyroakf.noise import timeseries as ts
    from gyroakf.noise import variance as V

    from . import metrics, paper_runs

    p = dict(p, seed=int(seed))
    fs = p["sample_rate_hz"]
    b = samples(cfg["burn_in_s"], fs)
    logs = {r: simulate.simulate_log(simulate.constant_profile(r, p["constant_duration_s"], fs), p,
                                     cal["scale_error"], k)
            for k, r in enumerate(cfg["rates_dps"])}
    t1 = V.table1({r: [V.log_stats(x)] for r, x in logs.items()})
    vm = V.variance_model(np.array([r["rate_dps"] for r in t1], dtype=float),
                          np.array([r["var_dps2"] for r in t1]), cfg["variance_order"],
                          cfg["floor_dps2"], f"Monte Carlo seed {seed}", cfg["max_order_checked"])
    tsm = ts.time_series_model(list(logs.values()), cfg["d"], cfg["ar_order"], cfg["max_ar_order"],
                               cfg["alpha"], cfg["max_test_samples"])
    arima = tsm | {"paper": ts.paper_model()}
    variance = {"var_coef_rps": vm["var_coef_rps"], "floor_dps2": cfg["floor_dps2"]}

    c = p["changing_rate"]
    ref_changing = simulate.changing_profile(c["start_dps"], c["peak_dps"], c["ramp_s"],
                                             c["hold_s"], c["static_s"], fs)
    n_keys = len(cfg["rates_dps"])
    lg = p["long"]
    z_const = logs[cfg["constant_rate_dps"]]
    runs = {
        "constant": (z_const, np.full(z_const.size, float(cfg["constant_rate_dps"])), False),
        "changing": (simulate.simulate_log(ref_changing, p, cal["scale_error"], n_keys),
                     ref_changing, True),
        "long": (simulate.simulate_log(
            simulate.constant_profile(lg["rate_dps"], lg["duration_s"], fs), p, cal["scale_error"],
            n_keys + 1, cal["drift_amplitude_dps"]), None, False),
    }
    out = {"seed": int(seed), "ar_order": tsm["n"], "d": tsm["d"], "variance_order": vm["order"],
           "q": tsm["q"]}
    models = {s: kalman.filter_model(arima, variance, s, cfg["r_static"]) for s in cfg["model_sources"]}
    # Compiled once for all batch jobs, which start together (each compiles what the others
    # do not); after the first replicate a lock and a call per kernel, 0.3 ms.
    jit.ensure_compiled(kalman.companion_sizes(models.values()), kalman.kf_and_akf, allan.oadev)
    for source, m in models.items():
        for exp, (z, ref, against_ref) in runs.items():
            kf, akf, _ = kalman.kf_and_akf(
                z, m, cfg["rate_source"], ref if ref is not None else np.full(z.size, float(lg["rate_dps"])))
            # The measure the report compares (Table 2's variance about the mean, the
            # changing run's error variance), without the stages' other definitions.
            r = ref[b:] if against_ref else None
            measure = {s: metrics.error_variance(y[b:], r) for s, y in zip(paper_runs.SERIES, (z, kf, akf))}
            out |= {f"{exp}_{source}_{k}": v for k, v in paper_runs.ratios(measure).items()}
            if exp == "long":
                taus = allan.log_taus(z.size - b, fs, cfg["taus_per_decade"], cfg["max_tau_fraction"])
                taus = taus[allan.taus_in_ranges(taus, cfg["adev_ranges_s"])]  # only the taus read
                t, a_kf = allan.oadev(kf[b:], fs, taus)
                _, a_akf = allan.oadev(akf[b:], fs, taus)
                for row in paper_runs.adev_ratios(t, a_kf, a_akf, cfg["adev_ranges_s"]):
                    out[f"adev_{source}_{row['tau_lo_s']:g}_{row['tau_hi_s']:g}_s"] = row["akf_over_kf_adev"]
    return out


def summarise(rows: list[dict], ci: float = 0.95) -> list[dict]:
    """Mean and central ``ci`` interval of every ratio over the replicates, and whether
    A-KF and KF differ beyond replication noise (the A-KF/KF interval excludes 1)."""
    keys = [k for k in rows[0] if k not in ("seed", "ar_order", "d", "variance_order")]
    lo_p, hi_p = (1 - ci) / 2 * 100, (1 + ci) / 2 * 100
    out = []
    for k in keys:
        v = np.array([r[k] for r in rows], dtype=float)
        v = v[np.isfinite(v)]
        if v.size == 0:
            continue
        lo, hi = np.percentile(v, [lo_p, hi_p])
        row = {"quantity": k, "replicates": v.size, "mean": float(v.mean()),
               "sd": float(v.std(ddof=1)) if v.size > 1 else np.nan, "lo": float(lo), "hi": float(hi)}
        if k.endswith("akf_over_kf") or k.startswith("adev_"):
            row["akf_differs_from_kf"] = bool(lo > 1.0 or hi < 1.0)
        out.append(row)
    return out
