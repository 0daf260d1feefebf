"""Speed of the Haar wavelet variance and of a GMWM fit with model selection.

    python benchmarks/gmwm_speed.py                  # 24 h at 1 kHz; selection on 2 h at 100 Hz
    python benchmarks/gmwm_speed.py --hours 2 --fs 100

Prints the wall time of ``wavelet.haar_wv`` on a white-noise record of the given length
(the compiled kernel loaded first, so the figure is the computation), then of
``gmwm.select`` over every candidate (32 sums, 4 starts each) and of the parametric
bootstrap (30 replicas) on a WN + GM + RW record of 2 h at 100 Hz (one axis of the default
dataset's long log), and the model selected. Figures only; nothing is asserted.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from gyroakf.common import jit
from gyroakf.noise import allan, gmwm, wavelet


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hours", type=float, default=24.0)
    ap.add_argument("--fs", type=float, default=1000.0)
    args = ap.parse_args()
    jit.ensure_compiled([], allan.oadev, wavelet.gm_wv)
    n = int(args.hours * 3600 * args.fs)
    y = np.random.default_rng(0).standard_normal(n)
    t0 = time.perf_counter()
    w = wavelet.haar_wv(y)
    print(f"haar_wv: {n:,} samples ({args.hours:g} h at {args.fs:g} Hz), {w['level'][-1]} scales: "
          f"{time.perf_counter() - t0:.2f} s")
    del y
    fs, model = 100.0, ("WN", "GM", "RW")
    x = np.array([np.log(2.5e-3), np.log(1e-4), -np.log(np.expm1(1 / (fs * 30.0))), np.log(1e-9)])
    y = gmwm.simulate(model, x, 720_000, fs, np.random.default_rng(1))
    t0 = time.perf_counter()
    w = wavelet.haar_wv(y)
    sel = gmwm.select(w, starts=4)
    t1 = time.perf_counter()
    gmwm.bootstrap(sel["best"], y.size, fs, int(w["level"][-1]), 30, starts=4)
    t2 = time.perf_counter()
    chosen = next(r for r in sel["table"] if r["selected"])
    print(f"GMWM selection, {len(sel['table'])} candidates on 720,000 samples (WN+GM+RW): {t1 - t0:.1f} s; "
          f"selected {chosen['model']}")
    print(f"parametric bootstrap of the selected model, 30 replicas: {t2 - t1:.1f} s")


if __name__ == "__main__":
    main()
