"""``gyroakf characterize`` on six axes (gyro and accelerometer) of a simulated EuRoC log: its
Kalibr values against the truth and its wall time. (The side-by-side run of
allan_variance_analyzer that issue 43 asks for is not in it yet.)

    python benchmarks/imu_bench.py                 # 1.5 h at 200 Hz
    python benchmarks/imu_bench.py --hours 0.5 --profile out.prof

The log (not timed) is white noise plus a bias random walk on every axis with
allan_variance_ros's simulator parameters, gravity on z. ``characterize`` runs in a fresh
process (imports included); with ``--profile`` under cProfile, its statistics written there.
"""
import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

FS = 200.0
TRUTH = {"gyroscope_noise_density": 1.89e-4, "gyroscope_random_walk": 2.56e-6,
         "accelerometer_noise_density": 2.50e-3, "accelerometer_random_walk": 6.97e-5}


def generate(path: Path, hours: float, seed: int = 1) -> dict:
    rng = np.random.default_rng(seed)
    n = int(hours * 3600 * FS)

    def axis(density, walk):
        return (density * np.sqrt(FS) * rng.standard_normal(n)
                + np.cumsum(rng.standard_normal(n)) * walk / np.sqrt(FS))

    t = 1_403_636_579_758_555_392 + np.arange(n, dtype=np.int64) * int(1e9 / FS)
    cols = {"#timestamp [ns]": t}
    cols |= {f"w_RS_S_{a} [rad s^-1]": axis(TRUTH["gyroscope_noise_density"],
                                             TRUTH["gyroscope_random_walk"]) for a in "xyz"}
    cols |= {f"a_RS_S_{a} [m s^-2]": g + axis(TRUTH["accelerometer_noise_density"],
                                              TRUTH["accelerometer_random_walk"])
             for a, g in zip("xyz", (0.0, 0.0, 9.80665))}
    df = pd.DataFrame(cols)
    df.to_csv(path, index=False, float_format="%.9g")
    return {"samples": n}


def ours(path: Path, out: Path, profile: str | None) -> tuple[float, dict]:
    prof = ["-m", "cProfile", "-o", profile] if profile else []
    t0 = time.perf_counter()
    subprocess.run([sys.executable, *prof, "-m", "gyroakf", "characterize", "--input", str(path),
                    "--format", "euroc", "--output-dir", str(out), "--quiet"],
                   check=True, capture_output=True)
    wall = time.perf_counter() - t0
    return wall, {k: v for k, v in yaml.safe_load((out / "imu.yaml").read_text()).items() if k in TRUTH}


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--hours", type=float, default=1.5)
    p.add_argument("--profile", default=None, help="write characterize's cProfile statistics here")
    a = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        info = generate(d / "data.csv", a.hours)
        print(f"{a.hours:g} h at {FS:g} Hz, six axes: {info['samples']} samples per axis")
        runs = {"gyroakf characterize": ours(d / "data.csv", d / "out", a.profile)}
        for name, (wall, got) in runs.items():
            errs = ", ".join(f"{k} {100 * (got[k] / v - 1):+.1f} %" for k, v in TRUTH.items() if k in got)
            print(f"{name:24s} {wall:7.1f} s wall; error against the truth: {errs}")


if __name__ == "__main__":
    main()
