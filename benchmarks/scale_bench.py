"""Scale: a long 1 kHz log through ingest, KF, A-KF and Allan deviation, timed and measured.

    python benchmarks/scale_bench.py                 # 1, 6, 12, 24 h at 1 kHz
    python benchmarks/scale_bench.py --hours 24      # one size

For each length a log is simulated (in 1-h chunks, not timed) into a .npy file; then
`/usr/bin/time -v python benchmarks/scale_bench.py run FILE` reads it memory-mapped (the
pipeline's `npy` reader), runs the KF and the A-KF (the paper's ARIMA(3,1,0), q and Eq. 1)
and the overlapping ADEV of raw, KF and A-KF on log-spaced taus, and the wall time and peak
RSS of that process are printed. Targets for 24 h: <= 60 s wall, <= 4 GB RSS.
"""
import argparse
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from gyroakf.common import paper
from gyroakf.filters import kalman
from gyroakf.io import simulate
from gyroakf.io.readers import read_log
from gyroakf.noise import allan
from gyroakf.noise import timeseries as ts
from gyroakf.noise import variance as V

FS = 1000.0


def generate(path: Path, hours: float, seed: int = 1) -> None:
    t1 = paper.numbers()["table1_variance"]
    p = {"sample_rate_hz": FS, "arw_dpsh": 0.26, "quantization_lsb_dps": 0.0,
         "table_rate_dps": [r["rate_dps"] for r in t1], "table_var_dps2": [r["variance"] for r in t1],
         "bias_instability_dph": 5.1, "rrw_dphsh": 0.0, "drift_warmup_s": 1200.0}
    n_chunk = int(3600 * FS)
    n = int(hours * 3600 * FS)
    out = np.lib.format.open_memmap(path, mode="w+", dtype=np.float64, shape=(n,))
    rng = np.random.default_rng(seed)
    for start in range(0, n, n_chunk):
        k = min(n_chunk, n - start)
        out[start:start + k] = 40.0 + simulate.sensor_noise(np.full(k, 40.0), p, rng)
    out.flush()
    del out


def run(path: str) -> None:
    stages = {}
    t0 = time.perf_counter()
    log = read_log(path, {"format": "npy"}, FS, "dps", min_samples=10)
    z = log.pop("rate_dps")
    del log  # the time vector is implied by the sample rate
    stages["ingest"] = time.perf_counter() - t0
    coeffs = ts.expand_arima(paper.AR, 1)
    r0 = float(V.evaluate(paper.EQ1_RPS, 0.0))
    taus = allan.log_taus(z.size, FS, 15, 0.1)
    t = time.perf_counter()
    adev_raw = allan.oadev(z, FS, taus)[1]
    stages["adev raw"] = time.perf_counter() - t
    t = time.perf_counter()
    kf, _ = kalman.run_filter(z, coeffs, paper.Q_DPS2, r0, r=r0, store_r=False)
    stages["KF"] = time.perf_counter() - t
    t = time.perf_counter()
    adev_kf = allan.oadev(kf, FS, taus)[1]
    stages["adev KF"] = time.perf_counter() - t
    del kf
    t = time.perf_counter()
    akf, _ = kalman.run_filter(z, coeffs, paper.Q_DPS2, r0, var_coef_rps=paper.EQ1_RPS,
                               floor_dps2=1e-4, store_r=False)
    stages["A-KF"] = time.perf_counter() - t
    t = time.perf_counter()
    adev_akf = allan.oadev(akf, FS, taus)[1]
    stages["adev A-KF"] = time.perf_counter() - t
    total = time.perf_counter() - t0
    print(f"{z.size:,} samples, {taus.size} taus: " + ", ".join(f"{k} {v:.2f} s" for k, v in stages.items())
          + f"; total {total:.1f} s; ADEV(1 s) raw/KF/A-KF = "
          + "/".join(f"{a[np.argmin(np.abs(taus - 1))] * 3600:.2f}" for a in (adev_raw, adev_kf, adev_akf))
          + " deg/h")


def measure(hours: float, workdir: Path) -> tuple[float, float, str]:
    path = workdir / f"log_{hours:g}h.npy"
    generate(path, hours)
    p = subprocess.run(["/usr/bin/time", "-v", sys.executable, __file__, "run", str(path)],
                       capture_output=True, text=True, check=True)
    path.unlink()
    wall = re.search(r"Elapsed \(wall clock\) time.*: (?:(\d+):)?(\d+):([\d.]+)", p.stderr)
    h, m, s = (float(x) if x else 0.0 for x in wall.groups())
    rss_kb = float(re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr).group(1))
    return h * 3600 + m * 60 + s, rss_kb / 1024**2, p.stdout.strip()


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("command", nargs="?", default="sweep")
    ap.add_argument("file", nargs="?")
    ap.add_argument("--hours", type=float, nargs="+", default=[1, 6, 12, 24])
    a = ap.parse_args()
    if a.command == "run":
        run(a.file)
        return
    with tempfile.TemporaryDirectory(dir="/tmp") as d:
        rows = []
        for h in a.hours:
            wall, rss, detail = measure(h, Path(d))
            rows.append((h, wall, rss))
            print(f"{h:>5g} h at 1 kHz: wall {wall:6.1f} s, peak RSS {rss:5.2f} GB  ({detail})", flush=True)
    if len(rows) > 1:
        h0, w0, _ = rows[0]
        print("wall time per hour of log: " + ", ".join(f"{h:g} h: {w / h:.2f} s/h" for h, w, _ in rows)
              + f" (x{rows[-1][1] / w0:.1f} for x{rows[-1][0] / h0:g} the data)")


if __name__ == "__main__":
    main()
