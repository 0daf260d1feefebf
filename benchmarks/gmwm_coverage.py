"""Coverage of the GMWM parameter intervals on records with known processes, and the model
selection's hit rate.

    python benchmarks/gmwm_coverage.py                 # the three cases below, 20 records each
    python benchmarks/gmwm_coverage.py --records 40 --replicas 100 --select

Each record is simulated from the given sum (``gmwm.simulate``, 2 h at 100 Hz as the
default dataset's long log) and fitted with its true model by ``gmwm.fit`` on its Haar WV;
the parametric bootstrap (``gmwm.bootstrap``) gives both interval kinds from the same
replicas. Printed per parameter: how many records' 95 % intervals hold the true value (basic
and percentile), the median estimate over the truth and the estimates' scatter (sd of log).
``--select`` also runs the model selection (every candidate) on each record and counts how
often it picks the true sum. ``--hit-rates`` runs the characterisation's selection (the
IEEE 952 reading, the bootstrapped optimism, near ties) on the composite of issue 40 (WN 0.12
deg/s, GM 0.02 deg/s of 25 s, RW 4e-5 deg/s per sample, at 100 Hz) per record length, and
counts the true sum, the records whose sum holds the RW, and those whose ADEV shows the RW's
slope. Figures only; nothing is asserted.
"""
from __future__ import annotations

import argparse
import os
import time
from multiprocessing import Pool

os.environ.setdefault("NUMBA_NUM_THREADS", "1")  # two worker processes share the two cores
import numpy as np  # noqa: E402

from gyroakf.noise import gmwm, wavelet  # noqa: E402

FS_HZ, N_SAMPLES = 100.0, 720_000
CASES = {  # model: natural parameters in its order, GM as (sigma2 (deg/s)^2, tau_s)
    "WN+GM+RW": (2.5e-3, (1e-4, 30.0), 1e-9),    # the log: GM of tens of seconds, slow RW
    "WN+QN+DR": (2.5e-3, 2e-3, 2e-7),
    "WN+GM+GM": (2.5e-3, (4e-4, 0.5), (1e-4, 50.0)),
}


def transformed(model, params) -> np.ndarray:
    x = []
    for p, v in zip(model, params):
        if p == "GM":
            x += [np.log(v[0]), -np.log(np.expm1(1.0 / (FS_HZ * v[1])))]
        else:
            x.append(np.log(v**2) if p == "DR" else np.log(v))
    return np.array(x)


def one_record(args):
    name, seed, replicas, with_selection = args
    model = gmwm.parse_model(name)
    x = transformed(model, CASES[name])
    y = gmwm.simulate(model, x, N_SAMPLES, FS_HZ, np.random.default_rng([20261222, seed]))
    wv = wavelet.haar_wv(y)
    f = gmwm.fit(wv, model, seed=seed)
    boot = gmwm.bootstrap(f, y.size, FS_HZ, int(wv["level"][-1]), replicas, seed)
    value = np.array([v for _, _, v in gmwm.natural(model, f["x"], FS_HZ)])
    est = boot["estimates"]
    q_lo, q_hi = np.percentile(est, [2.5, 97.5], axis=0)
    out = {"value": value, "basic": (value**2 / q_hi, value**2 / q_lo), "percentile": (q_lo, q_hi)}
    if with_selection:
        t0 = time.perf_counter()
        sel = gmwm.select(wv, seed=seed)
        out["selected"] = next(r["model"] for r in sel["table"] if r["selected"])
        out["select_s"] = time.perf_counter() - t0
    return out


COMPOSITE = ("WN+GM+RW", (0.12**2, (0.02**2, 25.0), (4e-5) ** 2))


def one_composite(args):
    from gyroakf.experiments import characterize

    n, seed = args
    model = gmwm.parse_model(COMPOSITE[0])
    y = gmwm.simulate(model, transformed(model, COMPOSITE[1]), n, FS_HZ, np.random.default_rng([40, n, seed]))
    r = characterize.series_noise(y, FS_HZ, {"bootstrap_replicas": 0})
    g = characterize.series_gmwm(y, FS_HZ, {"bootstrap_replicas": 0}, r["ieee952"])
    return g["model"], "RW" in characterize.resolved_processes(r["ieee952"])


def hit_rates(records: int, pool) -> None:
    print(f"\ncomposite {COMPOSITE[0]} of issue 40, {records} records per length; selected sums")
    for log2n in (19, 20, 21):
        res = pool.map(one_composite, [(2**log2n, s) for s in range(records)])
        picked = sorted({m for m, _ in res})
        hits = sum(m == COMPOSITE[0] for m, _ in res)
        print(f"  2^{log2n} samples ({2**log2n / FS_HZ / 3600:.2f} h): true sum {hits} / {records}, "
              f"RW in the sum {sum('RW' in m for m, _ in res)}, ADEV shows the RW slope "
              f"{sum(k for _, k in res)} (RW kept there: {sum(k and 'RW' in m for m, k in res)}); "
              f"picked: {', '.join(picked)}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--records", type=int, default=20)
    ap.add_argument("--replicas", type=int, default=50)
    ap.add_argument("--select", action="store_true", help="also run the model selection")
    ap.add_argument("--case", choices=list(CASES), action="append")
    ap.add_argument("--hit-rates", type=int, default=0, metavar="RECORDS",
                    help="only the composite's selection hit rates, RECORDS per record length")
    args = ap.parse_args()
    if args.hit_rates:
        with Pool(2) as pool:
            hit_rates(args.hit_rates, pool)
        return
    print(f"{args.records} records of {N_SAMPLES} samples at {FS_HZ:g} Hz per case; "
          f"{args.replicas} bootstrap replicas; 95 % intervals")
    with Pool(2) as pool:
        for name in args.case or CASES:
            t0 = time.perf_counter()
            res = pool.map(one_record, [(name, s, args.replicas, args.select) for s in range(args.records)])
            model = gmwm.parse_model(name)
            truth = gmwm.natural(model, transformed(model, CASES[name]), FS_HZ)
            print(f"\n{name}")
            print(f"  {'parameter':14s} {'truth':>10s} {'basic':>8s} {'percentile':>10s} "
                  f"{'median est/truth':>17s} {'sd log est':>11s}")
            for i, (p, k, true) in enumerate(truth):
                cov = {kind: sum(r[kind][0][i] <= true <= r[kind][1][i] for r in res)
                       for kind in ("basic", "percentile")}
                v = np.array([r["value"][i] for r in res])
                print(f"  {p + ' ' + k:14s} {true:10.3g} {cov['basic']:4d}/{len(res):<3d} "
                      f"{cov['percentile']:6d}/{len(res):<3d} {np.median(v) / true:17.3f} "
                      f"{np.std(np.log(v), ddof=1):11.3f}")
            if args.select:
                hits = sum(r["selected"] == name for r in res)
                picked = sorted({r["selected"] for r in res})
                print(f"  selection: true sum picked in {hits} / {len(res)} (picked: {', '.join(picked)}); "
                      f"median {np.median([r['select_s'] for r in res]):.1f} s per selection")
            print(f"  ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
