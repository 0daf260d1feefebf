"""``gyroakf characterize`` on six axes (gyro and accelerometer) of a simulated EuRoC log, side
by side with allan_variance_analyzer on the same file: both tools' Kalibr values against the
truth, both wall times and their ratio.

    python benchmarks/imu_bench.py                                  # ours only, 1.5 h at 200 Hz
    python benchmarks/imu_bench.py --peer-python /tmp/avaenv/bin/python --repeat 3
    python benchmarks/imu_bench.py --hours 0.5 --profile out.prof   # ours under cProfile

The log (not timed) is white noise plus a bias random walk on every axis with
allan_variance_ros's simulator parameters, gravity on z, written as EuRoC's ``imu0/data.csv``.
Each tool runs in a fresh process, imports and reading the CSV included: ``characterize``
with its defaults; allan_variance_analyzer (its ``AllanVarianceAnalyzer`` on the Tx6 array,
accelerometer then gyro, the log read with ``numpy.loadtxt``, as its README asks of a user,
``imu_rate`` = ``measure_rate`` = the log's rate, no plots) by the interpreter given with
``--peer-python``. Its pins (numpy >= 2.2.4 among them) differ from this project's, so it
lives in an environment of its own::

    python3 -m venv /tmp/avaenv && /tmp/avaenv/bin/pip install allan_variance_analyzer==1.0.4

Without ``--peer-python`` (or where that interpreter cannot import it) the peer is skipped,
and the script says so. ``--repeat K`` runs the pair K times, alternating, each pair's ratio
printed (on a shared machine compare the two within a run, not across runs). ``--profile``
runs ours once more, not timed, under cProfile on one thread (``NUMBA_NUM_THREADS=1``:
cProfile sees the main thread only; the records' WV, drawn in a second thread even then, is
not in its figures), writes its statistics there and prints the stages' cumulative times
and the top functions.
"""
import argparse
import json
import os
import pstats
import statistics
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

# Run in the peer's interpreter: argv = csv, output folder, rate (Hz). EuRoC's columns are
# stamp, gyro x y z, accel x y z; the analyser wants accel x y z, gyro x y z (rad/s).
PEER = r"""
import json, sys, time
t0 = time.perf_counter()
from pathlib import Path
import numpy as np
from allan_variance_analyzer import AllanVarianceAnalyzer
t1 = time.perf_counter()
csv, out, fs = sys.argv[1], Path(sys.argv[2]), float(sys.argv[3])
data = np.loadtxt(csv, delimiter=",", skiprows=1)[:, [4, 5, 6, 1, 2, 3]]
t2 = time.perf_counter()
(out / "config.yaml").write_text(f"imu_rate: {int(fs)}\nmeasure_rate: {int(fs)}\nshow_plots: false\n")
AllanVarianceAnalyzer(out / "config.yaml", out)(data)
t3 = time.perf_counter()
(out / "times.json").write_text(json.dumps({"import": t1 - t0, "read": t2 - t1, "analysis": t3 - t2}))
"""

# Our stages: (label, function in the profile: file suffix, name), cumulative time each.
STAGES = [("reading the log", "io/readers.py", "read_log"),
          ("data checks", "io/checks.py", "check_log"),
          ("Allan: ADEV, IEEE 952, joint fit", "experiments/characterize.py", "characterize"),
          ("  joint fit's bootstrap", "noise/allan_fit.py", "fit_noise_terms"),
          ("Allan (accelerometer)", "experiments/characterize.py", "accel_noise"),
          ("GMWM (gyro)", "experiments/characterize.py", "series_gmwm"),
          ("GMWM (accelerometer)", "experiments/characterize.py", "accel_gmwm"),
          ("  candidate fits", "noise/gmwm.py", "select"),
          ("  ranking (optimism, ties)", "noise/gmwm.py", "rank"),
          ("  resimulated WVs", "noise/gmwm.py", "replicate_wv"),
          ("  bootstrap refits", "noise/gmwm.py", "bootstrap"),
          ("robust WV comparison", "experiments/characterize.py", "robust_comparison"),
          ("tables, imu.yaml, figures", "experiments/characterize.py", "outputs"),
          ("writing", "io/results.py", "save_figure")]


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


def ours(path: Path, out: Path, profile: str | None) -> tuple[float, dict, dict, dict]:
    prof = ["-m", "cProfile", "-o", profile] if profile else []
    # profiled on one thread: cProfile sees the main thread only (the records' WV, drawn in a
    # second thread even then, is not in its figures)
    env = {**os.environ, "NUMBA_NUM_THREADS": "1"} if profile else None
    t0 = time.perf_counter()
    subprocess.run([sys.executable, *prof, "-m", "gyroakf", "characterize", "--input", str(path),
                    "--format", "euroc", "--output-dir", str(out), "--quiet"],
                   check=True, capture_output=True, env=env)
    wall = time.perf_counter() - t0
    table = pd.read_csv(out / "imu_intervals.csv")
    written = table[table["written"]].set_index("key")
    got = {k: v for k, v in yaml.safe_load((out / "imu.yaml").read_text()).items() if k in TRUTH}
    covered = {k: bool(written.loc[k, "lo"] <= TRUTH[k] <= written.loc[k, "hi"]) for k in got}
    allan = table[table["method"].isin(["ieee952", "fit", "upper_bound"])]
    per_axis = {k: {r.axis: (r.value, r.lo <= TRUTH[k] <= r.hi) for r in allan[allan.key == k].itertuples()}
                for k in got}
    return wall, got, covered, per_axis


def peer_available(python: str | None) -> str | None:
    """Why the peer cannot run (None when it can)."""
    if python is None:
        return "no --peer-python given"
    r = subprocess.run([python, "-c", "import allan_variance_analyzer"], capture_output=True, text=True)
    if r.returncode:
        last = (r.stderr.strip().splitlines() or ["?"])[-1]
        return f"{python} cannot import allan_variance_analyzer ({last})"
    return None


def peer(python: str, path: Path, out: Path) -> tuple[float, dict, dict]:
    out.mkdir()
    t0 = time.perf_counter()
    subprocess.run([python, "-c", PEER, str(path), str(out), f"{FS:g}"], check=True, capture_output=True)
    wall = time.perf_counter() - t0
    got = {k: float(v) for k, v in yaml.safe_load((out / "imu.yaml").read_text()).items() if k in TRUTH}
    return wall, got, json.loads((out / "times.json").read_text())


def errors(got: dict, covered: dict | None = None) -> str:
    return ", ".join(f"{k} {100 * (got[k] / v - 1):+.1f} %"
                     + ("" if covered is None else (" (covered)" if covered[k] else " (NOT covered)"))
                     for k, v in TRUTH.items() if k in got)


def stage_times(profile: str, top: int = 15) -> None:
    st = pstats.Stats(profile)
    cum = {}
    for (file, _, name), (_, _, _, ct, _) in st.stats.items():
        for label, suffix, func in STAGES:
            if name == func and file.endswith(suffix):
                cum[label] = cum.get(label, 0.0) + ct
    print(f"our stages (cumulative, from {profile}; nested rows indented; under cProfile):")
    for label, _, _ in STAGES:
        if label in cum:
            print(f"  {label:36s} {cum[label]:7.2f} s")
    print(f"top {top} functions by own time:")
    st.sort_stats("tottime").print_stats(top)


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--hours", type=float, default=1.5)
    p.add_argument("--profile", default=None, help="write characterize's cProfile statistics here")
    p.add_argument("--peer-python", default=None,
                   help="an interpreter that imports allan_variance_analyzer (run side by side)")
    p.add_argument("--repeat", type=int, default=1, help="run the pair this many times")
    a = p.parse_args()
    why = peer_available(a.peer_python)
    if why:
        print(f"allan_variance_analyzer skipped: {why} (see this script's docstring to install it)")
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        info = generate(d / "data.csv", a.hours)
        print(f"{a.hours:g} h at {FS:g} Hz, six axes: {info['samples']} samples per axis; "
              f"truth {', '.join(f'{k} {v:.3g}' for k, v in TRUTH.items())}")
        ratios = []
        for i in range(a.repeat):
            wall, got, covered, per_axis = ours(d / "data.csv", d / f"out{i}", None)
            print(f"run {i + 1}: gyroakf characterize       {wall:7.2f} s wall; against the truth: "
                  f"{errors(got, covered)}")
            if i == 0:  # imu.yaml takes the largest axis: biased up; each axis scatters about the truth
                for k, axes in per_axis.items():
                    print(f"    {k} per axis: " + ", ".join(
                        f"{ax} {100 * (v / TRUTH[k] - 1):+.1f} %{'' if ok else ' (not covered)'}"
                        for ax, (v, ok) in axes.items()))
            if why is None:
                pw, pgot, times = peer(a.peer_python, d / "data.csv", d / f"peer{i}")
                print(f"run {i + 1}: allan_variance_analyzer    {pw:7.2f} s wall (import "
                      f"{times['import']:.2f}"
                      f", loadtxt {times['read']:.2f}, analysis {times['analysis']:.2f}); against the "
                      f"truth: {errors(pgot)}")
                ratios.append(wall / pw)
                print(f"run {i + 1}: ratio ours / allan_variance_analyzer: {wall / pw:.2f}")
        if ratios:
            print(f"ratio over {len(ratios)} run(s): median {statistics.median(ratios):.2f}, "
                  f"range {min(ratios):.2f} .. {max(ratios):.2f}")
        if a.profile:  # apart from the timed runs: cProfile slows a run down
            ours(d / "data.csv", d / "profiled", a.profile)
    if a.profile:
        stage_times(a.profile)


if __name__ == "__main__":
    main()
