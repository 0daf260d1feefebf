"""The thermal bias fit and the record plan against simulated truths.

1. Coverage of the temperature coefficients' 95 % intervals over seeds (a static gyro with
   N 0.3 deg/sqrt(h), B 5 deg/h flicker and bias b1 T + b2 T^2, T a 15 degC swing or ramp
   over one hour at 100 Hz), beside the Newey-West (HAC, Bartlett, bandwidth 10 % of the
   blocks) intervals of the same fits; and the bias instability reading of the raw,
   compensated and noise-only (truth) records.
2. Planned against achieved precision: records of the planned length simulated, the term's
   ADEV at the planned tau and the IEEE 952 reading of the term, their 68 % half spread
   over the records against the target.

    PYTHONPATH=src python benchmarks/temperature_plan_bench.py [--seeds 20] [--reps 60]
"""
import argparse

import numpy as np

from gyroakf.experiments import characterize
from gyroakf.io.calibration import hac_covariance
from gyroakf.noise import allan, ieee952, record_plan, temperature
from gyroakf.noise.allan_fit import synthesize

FS, N = 100.0, 360_000
B1, B2 = 2e-3, 2e-4


def thermal_case(seed: int, swing: bool):
    rng = np.random.default_rng(seed)
    s = np.arange(N) / (N - 1)
    temp = 20.0 + 15.0 * ((1 - np.cos(2 * np.pi * s)) / 2 if swing else s)
    noise = synthesize(N, FS, {"N": 0.3, "B": 5.0}, rng)
    return noise + B1 * temp + B2 * temp**2, temp, noise


def hac_sd(y, temp, t_ref, order, n_blocks=2048):
    yb, tb = temperature.block_means(y, n_blocks), temperature.block_means(temp, n_blocks)
    X = temperature.design(tb, t_ref, order)
    e = yb - X @ np.linalg.lstsq(X, yb, rcond=None)[0]
    return np.sqrt(np.diag(hac_covariance(X, e, int(0.1 * yb.size))))


def b_reading(y):
    return characterize.characterize({"z": y}, FS, {"bootstrap_replicas": 0})["z"]["ieee952"]["B"]["value"]


def coverage(seeds: int) -> None:
    print("1. temperature coefficients, 1 h at 100 Hz, 95 % intervals")
    for swing in (True, False):
        hits, hac_hits, orders, bs = [], [], [], []
        for seed in range(seeds):
            y, temp, noise = thermal_case(seed, swing)
            f = temperature.fit_bias_temperature(y, temp, FS)
            orders.append(f["order"])
            truth = np.array([np.nan, B1 + 2 * B2 * f["t_ref_degc"], B2, 0.0])
            sd_hac = hac_sd(y, temp, f["t_ref_degc"], f["order"])
            for j in range(1, f["order"] + 1):
                hits.append(f["lo"][j] <= truth[j] <= f["hi"][j])
                hac_hits.append(abs(f["coef"][j] - truth[j]) <= temperature.Z_95 * sd_hac[j])
            bs.append((b_reading(noise), b_reading(y), b_reading(temperature.compensate(y, temp, f))))
        bs = np.array(bs)
        print(f"  {'swing' if swing else 'ramp '}: orders chosen {np.bincount(orders, minlength=4).tolist()} "
              f"(truth 2); coverage noise model {np.mean(hits):.0%} of {len(hits)}, "
              f"Newey-West {np.mean(hac_hits):.0%}")
        print(f"         B reading (deg/h), median over seeds: truth {np.median(bs[:, 0]):.3g}, raw "
              f"{np.median(bs[:, 1]):.3g}, compensated {np.median(bs[:, 2]):.3g}; compensated / truth "
              f"{np.median(bs[:, 2] / bs[:, 0]):.3g} (raw / truth {np.median(bs[:, 1] / bs[:, 0]):.3g})")


def half_spread(x) -> float:
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    q = np.quantile(x, [0.1587, 0.8413])
    return float((q[1] - q[0]) / 2 / np.median(x))


def plan(reps: int) -> None:
    print("2. record plan: planned against achieved (68 % half spread over records)")
    cases = [("N", 100.0, 0.1, {"N": 0.3, "B": 5.0, "K": 0.0}),
             ("B", 10.0, 0.1, {"N": 0.3, "B": 5.0, "K": 0.0}),
             ("K", 1.0, 0.2, {"N": 0.3, "B": 5.0, "K": 20.0})]
    rng = np.random.default_rng(0)
    for term, fs, precision, terms in cases:
        p = record_plan.plan_term(terms, term, fs, precision)
        n = int(round(p["record_s"] * fs))
        dev, read = [], []
        for _ in range(reps):
            y = synthesize(n, fs, terms, rng)
            dev.append(allan.oadev(y, fs, np.array([p["tau_s"]]))[1][0])
            read.append(ieee952.noise_terms(allan.adev(y, fs, allan.log_taus(n, fs)))[term]["value"])
        print(f"  {term} at {fs:g} Hz, target +-{precision:.0%}: record {p['record_s'] / 3600:.3g} h, "
              f"tau {p['tau_s']:.3g} s "
              f"(share {p['share']:.2f}); ADEV half spread {half_spread(dev):.3f} (planned "
              f"{precision * p['share']:.3f}); IEEE 952 reading {half_spread(read):.3f} "
              f"({np.isfinite(read).sum()} of {reps} read)")


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--reps", type=int, default=60)
    args = ap.parse_args()
    coverage(args.seeds)
    plan(args.reps)
