"""Coverage of the GMWM parameter intervals on records with known processes, and the model
selection's hit rate.

    python benchmarks/gmwm_coverage.py                 # the four cases below, 20 records each
    python benchmarks/gmwm_coverage.py --records 40 --replicas 100 --select
    python benchmarks/gmwm_coverage.py --case WN --records 40 --replicas 30 --samples 12000
    python benchmarks/gmwm_coverage.py --hit-rates 100 --processes 1

Each record is simulated from the given sum (``gmwm.simulate``, 2 h at 100 Hz as the default
dataset's long log, or ``--samples``) and fitted with its true model by ``gmwm.fit`` on its
Haar WV; the parametric bootstrap (``gmwm.bootstrap``) gives both interval kinds from the same
replicas. Printed per parameter: how many records' 95 % intervals hold the true value (basic
and percentile), the median estimate over the truth, the estimates' scatter over the records
(sd of log) beside the replicas' (mean over the records) and the basic interval's mean width
relative to the estimate (about 2 x 1.96 x the scatter when the intervals are right).
``--select`` also runs the model selection (every candidate) on each record and counts how
often it picks the true sum. ``--hit-rates`` runs the characterisation's selection (the
IEEE 952 reading, the bootstrapped optimism, near ties) on the composite of a bias with a slow
random walk (WN 0.12 deg/s, GM 0.02 deg/s of 25 s, RW 4e-5 deg/s per sample, at 100 Hz) per
record length, and counts the true sum (with its 95 % Clopper-Pearson interval), the records
whose sum holds the RW and those whose ADEV shows the RW's slope, and, where the true sum is
not selected, what is, whether the true sum was among the near ties and its rank. Figures
only; nothing is asserted.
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
    "WN+GM+RW": (2.5e-3, (1e-4, 30.0), 1e-9),    # a GM of tens of seconds, a slow RW
    "WN+QN+DR": (2.5e-3, 2e-3, 2e-7),
    "WN+GM+GM": (2.5e-3, (4e-4, 0.5), (1e-4, 50.0)),
    "WN": (2.5e-3,),  # white noise alone: the interval's width has a closed form (below)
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
    name, seed, replicas, with_selection, n = args
    model = gmwm.parse_model(name)
    x = transformed(model, CASES[name])
    y = gmwm.simulate(model, x, n, FS_HZ, np.random.default_rng([20261222, seed]))
    wv = wavelet.haar_wv(y)
    f = gmwm.fit(wv, model, seed=seed)
    boot = gmwm.bootstrap(f, y.size, FS_HZ, int(wv["level"][-1]), replicas, seed)
    value = np.array([v for _, _, v in gmwm.natural(model, f["x"], FS_HZ)])
    est = boot["estimates"]
    q_lo, q_hi = np.percentile(est, [2.5, 97.5], axis=0)
    out = {"value": value, "basic": (value**2 / q_hi, value**2 / q_lo), "percentile": (q_lo, q_hi),
           "sd_log": np.std(np.log(est), axis=0, ddof=1)}
    if with_selection:
        t0 = time.perf_counter()
        sel = gmwm.select(wv, seed=seed)
        out["selected"] = next(r["model"] for r in sel["table"] if r["selected"])
        out["select_s"] = time.perf_counter() - t0
    return out


COMPOSITE = ("WN+GM+RW", (0.12**2, (0.02**2, 25.0), (4e-5) ** 2))


def one_composite(args):
    """The characterisation's selection on one composite record: the selected sum, whether the
    ADEV shows the RW slope, and the true sum's row of the selection (its rank among the
    candidates that are not a smaller one in effect, its dWVIC and sd, whether it is in a near
    tie), with the time taken."""
    from gyroakf.experiments import characterize

    n, seed = args
    t0 = time.perf_counter()
    model = gmwm.parse_model(COMPOSITE[0])
    y = gmwm.simulate(model, transformed(model, COMPOSITE[1]), n, FS_HZ, np.random.default_rng([40, n, seed]))
    r = characterize.series_noise(y, FS_HZ, {"bootstrap_replicas": 0})
    g = characterize.series_gmwm(y, FS_HZ, {"bootstrap_replicas": 0}, r["ieee952"])
    ranked = [row for row in g["selection"] if not row.get("nested")]
    true = next(row for row in g["selection"] if row["model"] == COMPOSITE[0])
    return {"model": g["model"], "rw_slope": "RW" in characterize.resolved_processes(r["ieee952"]),
            "true_rank": next((i for i, row in enumerate(ranked, 1) if row is true), None),
            "true_tie": bool(true["tie"]), "true_nested": true.get("nested", ""),
            "true_dwvic": true["delta_wvic"], "true_sd": true["delta_sd"],
            "ties": sum(bool(row["tie"]) for row in g["selection"]), "s": time.perf_counter() - t0}


def binomial_interval(k: int, n: int, level: float = 0.95) -> tuple[float, float]:
    """Clopper-Pearson interval of a proportion k / n: the beta quantiles
    B(a/2; k, n - k + 1) and B(1 - a/2; k + 1, n - k), 0 and 1 at the ends."""
    from scipy.stats import beta

    a = 1.0 - level
    return (0.0 if k == 0 else float(beta.ppf(a / 2, k, n - k + 1)),
            1.0 if k == n else float(beta.ppf(1 - a / 2, k + 1, n - k)))


def hit_rates(records: int, pool, lengths=(19, 20, 21)) -> None:
    from collections import Counter

    print(f"\ncomposite {COMPOSITE[0]} (WN 0.12 deg/s, GM 0.02 deg/s of 25 s, RW 4e-5 deg/s per sample, "
          f"{FS_HZ:g} Hz), {records} records per length; 95 % Clopper-Pearson intervals")
    for log2n in lengths:
        t0 = time.perf_counter()
        res = pool.map(one_composite, [(2**log2n, s) for s in range(records)])
        hits = sum(r["model"] == COMPOSITE[0] for r in res)
        lo, hi = binomial_interval(hits, records)
        rw = sum("RW" in r["model"] for r in res)
        slope = [r for r in res if r["rw_slope"]]
        print(f"  2^{log2n} samples ({2**log2n / FS_HZ / 3600:.2f} h): true sum {hits} / {records} "
              f"= {hits / records:.2f} [{lo:.2f}, {hi:.2f}]; RW in the sum {rw} / {records}; ADEV shows the "
              f"RW slope on {len(slope)} (RW kept on {sum('RW' in r['model'] for r in slope)} of them); "
              f"{np.median([r['s'] for r in res]):.1f} s a record ({time.perf_counter() - t0:.0f} s)")
        missed = [r for r in res if r["model"] != COMPOSITE[0]]
        if missed:
            won = Counter(r["model"] for r in missed).most_common()
            print(f"    where the true sum is not selected ({len(missed)}): selected "
                  + ", ".join(f"{m} {k}" for m, k in won))
            tied = sum(r["true_tie"] for r in missed)
            ranks = Counter(r["true_rank"] for r in missed)
            print(f"    the true sum among the near ties (within the noise of the least WVIC) on {tied} "
                  f"of {len(missed)}; its rank by WVIC "
                  + ", ".join(f"{k}: {v}" for k, v in sorted(ranks.items(), key=lambda kv: kv[0] or 99))
                  + f"; in effect a smaller model on {sum(bool(r['true_nested']) for r in missed)}; "
                  f"median dWVIC {np.median([r['true_dwvic'] for r in missed]):.2f} "
                  f"(sd of the difference {np.median([r['true_sd'] for r in missed]):.2f})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--records", type=int, default=20)
    ap.add_argument("--replicas", type=int, default=50)
    ap.add_argument("--samples", type=int, default=N_SAMPLES, help="samples a record (default 2 h)")
    ap.add_argument("--select", action="store_true", help="also run the model selection")
    ap.add_argument("--case", choices=list(CASES), action="append")
    ap.add_argument("--hit-rates", type=int, default=0, metavar="RECORDS",
                    help="only the composite's selection hit rates, RECORDS per record length")
    ap.add_argument("--lengths", type=int, nargs="+", default=[19, 20, 21], metavar="LOG2N",
                    help="record lengths of --hit-rates, as log2 of the samples")
    ap.add_argument("--processes", type=int, default=2, help="worker processes (default 2)")
    args = ap.parse_args()
    if args.hit_rates:
        with Pool(args.processes) as pool:
            hit_rates(args.hit_rates, pool, args.lengths)
        return
    print(f"{args.records} records of {args.samples} samples at {FS_HZ:g} Hz per case; "
          f"{args.replicas} bootstrap replicas; 95 % intervals")
    with Pool(args.processes) as pool:
        for name in args.case or CASES:
            t0 = time.perf_counter()
            res = pool.map(one_record, [(name, s, args.replicas, args.select, args.samples)
                                        for s in range(args.records)])
            model = gmwm.parse_model(name)
            truth = gmwm.natural(model, transformed(model, CASES[name]), FS_HZ)
            print(f"\n{name}")
            print(f"  {'parameter':14s} {'truth':>10s} {'basic':>8s} {'percentile':>10s} "
                  f"{'median est/truth':>17s} {'sd log est':>11s} {'replicas sd log':>16s} "
                  f"{'basic width / est':>18s}")
            for i, (p, k, true) in enumerate(truth):
                cov = {kind: sum(r[kind][0][i] <= true <= r[kind][1][i] for r in res)
                       for kind in ("basic", "percentile")}
                v = np.array([r["value"][i] for r in res])
                print(f"  {p + ' ' + k:14s} {true:10.3g} {cov['basic']:4d}/{len(res):<3d} "
                      f"{cov['percentile']:6d}/{len(res):<3d} {np.median(v) / true:17.3f} "
                      f"{np.std(np.log(v), ddof=1):11.4f} {np.mean([r['sd_log'][i] for r in res]):16.4f} "
                      f"{np.mean([(r['basic'][1][i] - r['basic'][0][i]) / r['value'][i] for r in res]):18.3f}"
                      )
            if args.select:
                hits = sum(r["selected"] == name for r in res)
                picked = sorted({r["selected"] for r in res})
                print(f"  selection: true sum picked in {hits} / {len(res)} (picked: {', '.join(picked)}); "
                      f"median {np.median([r['select_s'] for r in res]):.1f} s per selection")
            print(f"  ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
