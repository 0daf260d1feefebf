"""What the dynamic Allan, robust and several-records steps cost ``gyroakf characterize``.

    python benchmarks/step_costs.py                  # 1 h logs, 3 gyro axes, 100 and 200 Hz
    python benchmarks/step_costs.py --hours 0.5 --repeats 2

Static logs of three gyro axes (white noise 0.12 deg/s, a GM of 0.02 deg/s and 25 s and a
random walk of 4e-5 deg/s per sample, a seed per axis) are written (not timed) as .npy, and
``gyroakf characterize`` runs on them in this process, with numba on one thread (the axes are
then analysed one after the other in this thread, so each step's wall time is its own):

- one record at 100 Hz and at 200 Hz, default options;
- one record at 100 Hz with ``--robust`` (the GMWM, its selection and replicas on the robust WV);
- three records of that length at 100 Hz (``--input`` three times).

Each step's own time is the wall time of its functions (outermost calls in each thread, so that
no time is counted twice), against the whole command's wall time (``cli.main.main``; its CPU
time beside it):

- dynamic Allan: the dynamic ADEV and stationarity test of every axis
  (``experiments.dynamic_allan.series_dynamic``), its tables and heat map (``outputs``) and
  its warnings (``notes``);
- robust: the other WV's fit beside the GMWM (``characterize.robust_comparison``, robust WV and
  one fit) and its table; with ``--robust`` also every robust WV of the record and of the
  replicas (``robust_wv.robust_haar_wv``), and apart the part of it beyond the classical WV
  pass each robust WV makes (the classical WV being what a --robust run does not compute);
- several records: the WV and ADEV pooling (``records.pool_wv``, ``records.pool_adev``) and
  the records' own fits and agreement (``characterize.records_tables``).

A first run on a short log loads numba's cache (not timed). Figures only; nothing is asserted.
"""
from __future__ import annotations

import argparse
import os
import tempfile
import threading
import time
from pathlib import Path

os.environ["NUMBA_NUM_THREADS"] = "1"  # the axes one after the other, each step timed in this thread
import numpy as np  # noqa: E402

from gyroakf.cli import main as cli  # noqa: E402
from gyroakf.experiments import characterize, dynamic_allan  # noqa: E402
from gyroakf.noise import gmwm, records, robust_wv  # noqa: E402

COMPOSITE = ("WN", "GM", "RW")
STEPS = {
    "dynamic Allan": [(dynamic_allan, "series_dynamic"), (dynamic_allan, "outputs"),
                      (dynamic_allan, "notes")],
    "robust": [(characterize, "robust_comparison"), (characterize, "robust_table"),
               (robust_wv, "robust_haar_wv")],
    "several records": [(records, "pool_wv"), (records, "pool_adev"), (characterize, "records_tables")],
}
spent = dict.fromkeys(STEPS, 0.0)
inner = {"classical WV in robust": 0.0}
_local = threading.local()  # per thread: inside a timed call already (its inner calls count once)


def _timed(step: str, f):
    def wrapper(*args, **kwargs):
        if getattr(_local, "busy", False):
            return f(*args, **kwargs)
        _local.busy = True
        t0 = time.perf_counter()
        try:
            return f(*args, **kwargs)
        finally:
            spent[step] += time.perf_counter() - t0
            _local.busy = False
    return wrapper


def install() -> None:
    """The steps' functions timed; and the classical WV pass inside each robust WV (its
    starting point and intervals), which a --robust run does instead of the classical WV."""
    import types

    for step, targets in STEPS.items():
        for module, name in targets:
            setattr(module, name, _timed(step, getattr(module, name)))
    classical = robust_wv.wavelet.haar_wv

    def timed_classical(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return classical(*args, **kwargs)
        finally:
            inner["classical WV in robust"] += time.perf_counter() - t0
    robust_wv.wavelet = types.SimpleNamespace(**{**vars(robust_wv.wavelet), "haar_wv": timed_classical})


def write_log(path: Path, hours: float, fs_hz: float, seed: int) -> Path:
    """Three axes of the composite (per-sample parameters), one seed each."""
    x = np.array([np.log(0.12**2), np.log(0.02**2), -np.log(np.expm1(1.0 / (fs_hz * 25.0))), np.log(4e-5**2)])
    n = int(hours * 3600 * fs_hz)
    y = np.column_stack([gmwm.simulate(COMPOSITE, x, n, fs_hz, np.random.default_rng([seed, k]))
                         for k in range(3)])
    np.save(path, y)
    return path


def run(files: list[Path], fs_hz: float, out: Path, extra=()) -> tuple[float, float]:
    for k in spent:
        spent[k] = 0.0
    inner["classical WV in robust"] = 0.0
    args = ["characterize", *[a for f in files for a in ("--input", str(f))], "--format", "npy",
            "--gyro-column", "0,1,2", "--fs", str(fs_hz), "--output-dir", str(out), "--quiet", *extra]
    t0, c0 = time.perf_counter(), time.process_time()
    status = cli.main(args)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    if status:
        raise SystemExit(f"characterize failed on {files}")
    return wall, cpu


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--hours", type=float, default=1.0)
    p.add_argument("--repeats", type=int, default=1, help="runs of each case (each printed)")
    a = p.parse_args()
    install()
    import contextlib
    import io

    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        cases = [("1 record, 100 Hz", [write_log(d / "a100.npy", a.hours, 100.0, 1)], 100.0, ()),
                 ("1 record, 200 Hz", [write_log(d / "a200.npy", a.hours, 200.0, 2)], 200.0, ()),
                 ("1 record, 100 Hz, --robust", [d / "a100.npy"], 100.0, ("--robust",)),
                 ("3 records, 100 Hz", [d / "a100.npy", write_log(d / "b100.npy", a.hours, 100.0, 3),
                                        write_log(d / "c100.npy", a.hours, 100.0, 4)], 100.0, ())]
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            run([write_log(d / f"short{k}.npy", 0.2, 100.0, 9 + k) for k in range(2)], 100.0,
                d / "warm")  # loads numba's cache
        print(f"gyroakf characterize, three gyro axes of {a.hours:g} h (WN+GM+RW), numba on one thread; "
              "each step's own wall time and its share of the whole command's")
        print(f"  {'case':28s} {'wall s':>6s} {'CPU s':>6s} " + " ".join(f"{k:>20s}" for k in STEPS)
              + f" {'all three':>18s}")
        walls = {}
        for name, files, fs_hz, extra in cases:
            for i in range(a.repeats):
                with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
                    wall, cpu = run(files, fs_hz, d / f"out{len(files)}_{fs_hz:g}_{len(extra)}_{i}", extra)
                walls.setdefault(name, []).append(wall)
                cells = " ".join(f"{spent[k]:8.2f} s ({spent[k] / wall:6.1%})" for k in STEPS)
                total = sum(spent.values())
                own = spent["robust"] - inner["classical WV in robust"]
                print(f"  {name:28s} {wall:6.1f} {cpu:6.1f} {cells} {total:6.2f} s ({total / wall:5.1%})"
                      + (f"; robust beyond its classical pass {own:.2f} s ({own / wall:.1%})" if extra
                         else ""),
                      flush=True)
        plain, rob = np.median(walls[cases[0][0]]), np.median(walls[cases[2][0]])
        print(f"  --robust adds {rob - plain:.1f} s to the 100 Hz record's median wall time ({plain:.1f} -> "
              f"{rob:.1f} s: {(rob - plain) / rob:.1%} of the --robust run). The replicas' WVs are computed "
              "in a second thread while the next replica is drawn, so the robust WV's own time overlaps "
              "the drawing and exceeds what it adds to the wall time")


if __name__ == "__main__":
    main()
