"""The stationarity test of the dynamic Allan deviation: its false-alarm rate on stationary
records, where it puts a warm-up's change, and what it costs ``gyroakf characterize``.

    python benchmarks/stationarity_bench.py                 # 200 records of each kind, 1 h cost log
    python benchmarks/stationarity_bench.py --records 20 --no-cost

1. False alarms: stationary records of 10 min at 100 Hz (white; white + Gauss-Markov + random
   walk as in docs/gmwm.md; a strongly coloured one whose GM and random walk reach the short
   taus), the share called non-stationary at levels 0.01 and 0.05, by the test alone
   (min_change 0) and with the default materiality floor.
2. Warm-up: white noise 3x at the start decaying linearly to 1x at a fraction of the record
   (the truth: where the decay ends), plus a small random walk; change_s and the start of the
   stationary part against the truth.
3. Cost: ``python -m cProfile -m gyroakf characterize`` on 1 h of 100 Hz one-axis data (the
   white + GM + random walk above), the cumulative time of the dynamic Allan step
   (experiments.dynamic_allan.series_dynamic) against the whole command's.
"""
import argparse
import pstats
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.signal import lfilter

from gyroakf.experiments import dynamic_allan

FS = 100.0
KINDS = {  # name: (white, GM sigma, GM tau_s, RW per sample), deg/s
    "white": (0.12, 0.0, 25.0, 0.0),
    "WN+GM+RW": (0.12, 0.02, 25.0, 4e-5),
    "strongly coloured": (0.05, 0.1, 0.5, 4e-4),
}


def coloured(n: int, rng, wn: float, gm: float, tc_s: float, rw: float) -> np.ndarray:
    phi = np.exp(-1.0 / (FS * tc_s))
    g = lfilter([1.0], [1.0, -phi], gm * np.sqrt(1 - phi**2) * rng.standard_normal(n))
    return wn * rng.standard_normal(n) + g + np.cumsum(rw * rng.standard_normal(n))


def warm_up(n: int, rng, end_fraction: float) -> tuple[np.ndarray, float]:
    t = np.arange(n) / FS
    end_s = end_fraction * n / FS
    sd = 0.12 * np.where(t < end_s, 3.0 - 2.0 * t / end_s, 1.0)
    return sd * rng.standard_normal(n) + np.cumsum(4e-5 * rng.standard_normal(n)), end_s


def false_alarms(records: int) -> None:
    print(f"1. false alarms, {records} stationary records of 600 s at {FS:g} Hz each (16 disjoint windows)")
    print(f"   {'record':18s} {'p<0.01':>7s} {'p<0.05':>7s}  {'flagged (default)':>18s}")
    for name, params in KINDS.items():
        rng = np.random.default_rng(2026)
        p, flagged = [], 0
        t0 = time.perf_counter()
        for _ in range(records):
            y = coloured(60_000, rng, *params)
            s = dynamic_allan.series_dynamic(y, FS, {"min_change": 0.0})["stationarity"]
            p.append(s["p_value"])
            flagged += dynamic_allan.series_dynamic(y, FS)["stationarity"]["verdict"] == "non-stationary"
        p = np.array(p)
        print(f"   {name:18s} {np.mean(p < 0.01):7.3f} {np.mean(p < 0.05):7.3f}  {flagged:>9d} of {records}"
              f"   ({(time.perf_counter() - t0) / records / 2 * 1e3:.0f} ms a test)")


def warm_ups(seeds: int) -> None:
    print(f"2. warm-up (3x -> 1x white noise over the first part), {seeds} records each; "
          "truth = end of the decay")
    print(f"   {'record':>9s} {'truth_s':>8s} {'non-stat.':>9s} {'change_s (rel. err.)':>28s} "
          f"{'stationary from (rel. err.)':>30s}")
    for n, frac in ((60_000, 0.25), (60_000, 0.3), (360_000, 0.25), (360_000, 0.1)):
        rows = []
        for seed in range(seeds):
            y, end_s = warm_up(n, np.random.default_rng(seed), frac)
            s = dynamic_allan.series_dynamic(y, FS)["stationarity"]
            rows.append((s["verdict"] == "non-stationary", s["change_s"], s["stationary_from_s"]))
        flagged, ch, fr = (np.array(c) for c in zip(*rows))
        err_c, err_f = (ch - end_s) / end_s, (fr - end_s) / end_s
        print(f"   {n / FS:8.0f}s {end_s:8.0f} {flagged.sum():5d}/{seeds:<3d} "
              f"{ch.min():7.0f}-{ch.max():<7.0f} ({err_c.min():+.2f}..{err_c.max():+.2f}) "
              f"{fr.min():9.0f}-{fr.max():<7.0f} ({err_f.min():+.2f}..{err_f.max():+.2f})")


def cost() -> None:
    print("3. cost: gyroakf characterize on 1 h at 100 Hz, one axis (WN+GM+RW), under cProfile")
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        np.save(d / "log.npy", coloured(360_000, np.random.default_rng(1), *KINDS["WN+GM+RW"])[:, None])
        args = ["--input", str(d / "log.npy"), "--format", "npy", "--gyro-column", "0", "--fs", str(FS),
                "--output-dir", str(d / "out"), "--quiet"]
        subprocess.run([sys.executable, "-m", "gyroakf", "characterize", *args],
                       check=True, capture_output=True)  # numba caches compiled, as a user's second run
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "cProfile", "-o", str(d / "prof"), "-m", "gyroakf",
                        "characterize", *args], check=True, capture_output=True)
        wall = time.perf_counter() - t0
        stats = pstats.Stats(str(d / "prof")).stats
        cum = {f"{Path(k[0]).parent.name}/{Path(k[0]).name}:{k[2]}": v[3] for k, v in stats.items()}
        total = cum["cli/characterize.py:run"]
        step = sum(v for k, v in cum.items() if k.endswith("experiments/dynamic_allan.py:series_dynamic"))
        figure = sum(v for k, v in cum.items() if k.endswith("experiments/plotting.py:dynamic_allan"))
        print(f"   characterize: {wall:.1f} s wall, its run() {total:.2f} s under the profiler; "
              f"dynamic ADEV + test {step:.2f} s ({step / total:.1%}), its heat map {figure:.2f} s "
              f"({figure / total:.1%})")


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--records", type=int, default=200)
    p.add_argument("--seeds", type=int, default=10)
    p.add_argument("--no-cost", action="store_true")
    a = p.parse_args()
    false_alarms(a.records)
    warm_ups(a.seeds)
    if not a.no_cost:
        cost()


if __name__ == "__main__":
    main()
