"""Coverage of the joint fit's noise-term intervals on records with known terms: the
AVAR-domain bootstrap (the default) against the time-domain one (main before issue 13).

    python benchmarks/allan_coverage.py                      # the three cases below, 20 records each
    python benchmarks/allan_coverage.py --records 40 --time-replicas 200
    python benchmarks/allan_coverage.py --truth "N=0.26,B=5.1,K=20"

Each record is synthesised with exactly the IEEE 952 terms given (``allan_fit.synthesize``, 2 h at
100 Hz as the default dataset's long log) and characterised by the Allan stage's function
(``characterize.series_noise``) once per bootstrap domain, the other ``allan:`` keys at their
defaults. Printed per term: how many records' 95 % intervals hold the true value, their median
width, and the scatter of the estimate over the records (3.92 sd is the width a 95 % interval
of a normal estimator needs). Figures only; nothing is asserted.
"""
from __future__ import annotations

import argparse
import os
import time
from multiprocessing import Pool

os.environ.setdefault("NUMBA_NUM_THREADS", "1")  # two worker processes share the two cores
import numpy as np  # noqa: E402

from gyroakf.experiments import characterize
from gyroakf.noise import (
    allan_fit,
    ieee952,  # noqa: E402
)

FS_HZ, N_SAMPLES = 100.0, 720_000
CASES = {  # units of ieee952.UNITS
    # the joint fit of adis16488-sim's raw long log (its drift read as K and R); B near the
    # datasheet's 5.1 deg/h, which that fit, with the drift beside it, sets to 0
    "ramp and random walk": {"Q": 4.0, "N": 0.263, "B": 5.0, "K": 192.0, "R": 2900.0},
    "ramp, no random walk": {"Q": 4.0, "N": 0.263, "B": 5.0, "R": 2900.0},
    "no ramp (the unit test's terms)": {"N": 0.26, "B": 5.1, "K": 20.0},
}


def one_record(args):
    truth, seed, methods = args
    y = allan_fit.synthesize(N_SAMPLES, FS_HZ, truth, np.random.default_rng([20181114, seed]))
    out = {}
    for domain, replicas in methods:
        cfg = {"bootstrap_domain": domain, "bootstrap_replicas": replicas, "seed": seed}
        fit = characterize.series_noise(y, FS_HZ, cfg)["fit"]
        out[f"{domain} {replicas}"] = {k: (v["value"], v["lo"], v["hi"], v["fitted"]) for k, v in fit.items()}
    return out


def report(name: str, truth: dict, results: list[dict], methods: list[tuple[str, int]]) -> None:
    print(f"\n{name}: {truth}")
    print(f"  {'term':4s} {'method':10s} {'covered':>9s} {'median width':>13s} {'estimate mean':>14s} "
          f"{'sd':>9s} {'3.92 sd':>9s}")
    for k, true in truth.items():
        for domain, replicas in methods:
            m = f"{domain} {replicas}"
            v = np.array([r[m][k][:3] for r in results if r[m][k][3]], dtype=float)
            if v.size == 0:
                print(f"  {k:4s} {m:10s} never fitted")
                continue
            covered = int(np.sum((v[:, 1] <= true) & (true <= v[:, 2])))
            sd = v[:, 0].std(ddof=1) if len(v) > 1 else np.nan
            print(f"  {k:4s} {m:10s} {covered:4d} / {len(v):<3d} {np.median(v[:, 2] - v[:, 1]):13.4g} "
                  f"{v[:, 0].mean():14.4g} {sd:9.3g} {3.92 * sd:9.3g}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--records", type=int, default=20)
    ap.add_argument("--time-replicas", type=int, default=30, help="the baseline's 30")
    ap.add_argument("--avar-replicas", type=int, default=characterize.ALLAN_DEFAULTS["bootstrap_replicas"],
                    help="the config's default")
    ap.add_argument("--truth", help="terms as Q=..,N=..,B=..,K=..,R=.. (units of ieee952.UNITS)")
    args = ap.parse_args()
    cases = CASES if args.truth is None else {"given": {
        k.strip(): float(v) for k, v in (p.split("=") for p in args.truth.split(","))}}
    for truth in cases.values():
        if unknown := set(truth) - set(ieee952.UNITS):
            ap.error(f"--truth: unknown terms {sorted(unknown)}; the terms are {', '.join(ieee952.UNITS)}")
    methods = [("avar", args.avar_replicas), ("time", args.time_replicas)]
    print(f"{args.records} records of {N_SAMPLES} samples at {FS_HZ:g} Hz per case; 95 % intervals")
    with Pool(2) as pool:
        for name, truth in cases.items():
            t0 = time.perf_counter()
            results = pool.map(one_record, [(truth, s, methods) for s in range(args.records)])
            report(name, truth, results, methods)
            print(f"  ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
