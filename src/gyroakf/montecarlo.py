"""Monte Carlo replicates of the simulated dataset: are the reported ratios more than noise?

One replicate is the whole method on a freshly seeded copy of the simulated experiment:
Table 1 -> V(w) (Eq. 1) -> ARIMA(n,d,0) and q (Eq. 9-10) -> KF and A-KF on the constant-rate,
changing-rate and long runs, with both model sources, and the ADEV ratios of Fig. 9. The
simulator's calibration (scale error, drift) is held fixed: it is part of the sensor, not of
the replicate. Every ratio the reproduction report compares is returned, so their spread over
replicates is the replication noise of each number.
"""

from __future__ import annotations

import numpy as np

from . import allan, kalman, paper, simulate
from . import timeseries as ts
from . import variance as V

EXPERIMENTS = ("constant", "changing", "long")


def replicate(p: dict, cal: dict, cfg: dict, seed: int) -> dict:
    """Every ratio of one replicate. ``p``: simulator parameters (as the pipeline's
    sim_params); ``cal``: {scale_error, drift_amplitude_dps}; ``cfg``: {rates_dps,
    constant_rate_dps, variance_order, floor_dps2, d, ar_order ('aic', 'bic' or n),
    max_ar_order, burn_in_s, max_lag_s, adev_ranges_s}."""
    p = dict(p, seed=int(seed))
    fs = p["sample_rate_hz"]
    b = int(round(cfg["burn_in_s"] * fs))
    logs = {r: simulate.simulate_log(simulate.constant_profile(r, p["constant_duration_s"], fs), p,
                                     cal["scale_error"], k)
            for k, r in enumerate(cfg["rates_dps"])}
    rates = np.array(list(logs), dtype=float)
    var = np.array([np.var(x, ddof=1) for x in logs.values()])
    coef = V.fit_variance_model(rates, var, min(cfg["variance_order"], rates.size - 1))
    d = cfg["d"]
    x_list = list(logs.values())
    if isinstance(cfg["ar_order"], int):
        n = cfg["ar_order"]
    else:
        fits = ts.select_order([np.diff(x, n=d) for x in x_list], cfg["max_ar_order"])
        n = ts.best_order(fits, cfg["ar_order"])
    arima = ts.arima_model(x_list, d, n)
    models = {"fitted": (arima["arima"], arima["q"], coef),
              "paper": (ts.expand_arima(paper.AR, 1), paper.Q_DPS2, paper.EQ1_RPS)}

    c = p["changing_rate"]
    ref_changing = simulate.changing_profile(c["start_dps"], c["peak_dps"], c["ramp_s"],
                                             c["hold_s"], c["static_s"], fs)
    n_keys = len(cfg["rates_dps"])
    lg = p["long"]
    runs = {
        "constant": (logs[cfg["constant_rate_dps"]], None),
        "changing": (simulate.simulate_log(ref_changing, p, cal["scale_error"], n_keys),
                     ref_changing),
        "long": (simulate.simulate_log(
            simulate.constant_profile(lg["rate_dps"], lg["duration_s"], fs), p, cal["scale_error"],
            n_keys + 1, cal["drift_amplitude_dps"]), None),
    }
    out = {"seed": int(seed), "ar_order": n, "q": arima["q"]}
    for source, (coeffs, q, vcoef) in models.items():
        r0 = float(V.evaluate(vcoef, 0.0, cfg["floor_dps2"]))
        for exp, (z, ref) in runs.items():
            kf, akf, _ = kalman.kf_and_akf(z, coeffs, q, r0, vcoef, cfg["floor_dps2"])
            if ref is None:
                raw_v, kf_v, akf_v = (np.var(s[b:], ddof=1) for s in (z, kf, akf))
            else:
                raw_v, kf_v, akf_v = (np.var(s[b:] - ref[b:], ddof=1) for s in (z, kf, akf))
            out |= {f"{exp}_{source}_kf_over_raw": kf_v / raw_v,
                    f"{exp}_{source}_akf_over_raw": akf_v / raw_v,
                    f"{exp}_{source}_akf_over_kf": akf_v / kf_v}
            if exp == "long":
                taus = allan.log_taus(z.size - b, fs)
                taus = taus[np.any([allan.tau_mask(taus, lo, hi) for lo, hi in cfg["adev_ranges_s"]],
                                   axis=0)]  # only the taus the ratios read
                t, a_kf = allan.oadev(kf[b:], fs, taus)
                _, a_akf = allan.oadev(akf[b:], fs, taus)
                for lo, hi in cfg["adev_ranges_s"]:
                    out[f"adev_{source}_{lo:g}_{hi:g}_s"] = allan.mean_ratio(t, a_akf, a_kf, lo, hi)[0]
    return out


def summarise(rows: list[dict], ci: float = 0.95) -> list[dict]:
    """Mean and central ``ci`` interval of every ratio over the replicates, and whether
    A-KF and KF differ beyond replication noise (the A-KF/KF interval excludes 1)."""
    keys = [k for k in rows[0] if k not in ("seed", "ar_order")]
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
