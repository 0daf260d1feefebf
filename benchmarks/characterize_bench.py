"""``python -m gyroakf characterize`` on a few hours of 200 Hz three-axis data, timed.

    python benchmarks/characterize_bench.py               # 3 h at 200 Hz, CSV and EuRoC
    python benchmarks/characterize_bench.py --hours 1

A static three-axis log (white noise plus a rate random walk, a different level per axis) is
written (not timed) as a plain CSV and as an EuRoC imu0/data.csv; then the whole command
(read, ADEV, IEEE 952 reading, joint fit with 30 bootstrap records per axis, figure,
imu.yaml) runs on each in a fresh process, and the wall time is printed with the N it
recovered next to the truth.
"""
import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

FS = 200.0
N_DPH = {"x": 0.2, "y": 0.3, "z": 0.4}       # deg/sqrt(h)
K_DPHH = {"x": 20.0, "y": 10.0, "z": 5.0}    # deg/h/sqrt(h)


def generate(d: Path, hours: float, seed: int = 1) -> dict:
    rng = np.random.default_rng(seed)
    n = int(hours * 3600 * FS)
    w = {a: rng.standard_normal(n) * N_DPH[a] / 60 * np.sqrt(FS)
         + np.cumsum(rng.standard_normal(n)) * K_DPHH[a] / 216000 / np.sqrt(FS) for a in "xyz"}
    pd.DataFrame({f"g{a}": w[a] for a in "xyz"}).to_csv(d / "static.csv", index=False, float_format="%.6f")
    t = 1_403_636_579_758_555_392 + np.arange(n, dtype=np.int64) * int(1e9 / FS)
    cols = {"#timestamp [ns]": t} | {f"w_RS_S_{a} [rad s^-1]": np.deg2rad(w[a]) for a in "xyz"}
    cols |= {f"a_RS_S_{a} [m s^-2]": 0.0 for a in "xyz"}
    pd.DataFrame(cols).to_csv(d / "data.csv", index=False, float_format="%.9g")
    return {"samples": n}


def run(args: list[str], out: Path) -> tuple[float, pd.DataFrame]:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "gyroakf", "characterize", *args, "--fs", str(FS),
                    "--output-dir", str(out)], check=True, capture_output=True)
    wall = time.perf_counter() - t0
    terms = pd.read_csv(out / "noise_terms.csv")
    return wall, terms[(terms.term == "N") & (terms.method == "ieee952")].set_index("axis")


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--hours", type=float, default=3.0)
    a = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        info = generate(d, a.hours)
        print(f"{a.hours:g} h at {FS:g} Hz, three axes: {info['samples']} samples per axis")
        for name, args in (("CSV", ["--input", str(d / "static.csv"), "--gyro-column", "gx,gy,gz"]),
                           ("EuRoC", ["--input", str(d / "data.csv"), "--format", "euroc"])):
            wall, n = run(args, d / f"out_{name}")
            got = ", ".join(f"{ax} {n.loc[ax, 'value']:.3f} ({N_DPH[ax]:g})" for ax in "xyz")
            print(f"{name:6s} characterize: {wall:6.1f} s wall; N deg/sqrt(h) read (true): {got}")


if __name__ == "__main__":
    main()
