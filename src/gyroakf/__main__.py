"""Command line: apply a calibrated KF / A-KF to a new log, without the pipeline.

    python -m gyroakf filter --models results/<dataset>/models --input my.csv \\
        --output filtered.csv [--gyro-column gz --time-column t --time-tick 0.001 ...]

The log is read with the same reader as the pipeline's manifests; the sample rate and the
noise level must match the model's (a wrong unit shows as a variance off by (180/pi)^2).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from . import kalman
from .io import DataError, read_json, write_csv
from .readers import read_log
from .units import RPS_PER_DPS

UNIT_RATIO = RPS_PER_DPS**-2


def check_noise_level(path, z: np.ndarray, r0_dps2: float, limit: float = 300.0) -> None:
    """Raise if the log's sample-to-sample noise is far from the model's R(0).

    var(diff z) / 2 estimates the white part of the noise and ignores slow motion.
    """
    noise = np.var(np.diff(z)) / 2.0
    ratio = noise / r0_dps2
    if not 1.0 / limit < ratio < limit:
        hint = (" (about (180/pi)^2: rad/s and deg/s mixed up?)"
                if abs(np.log(max(ratio, 1 / ratio) / UNIT_RATIO)) < np.log(10) else "")
        raise DataError(f"{path}: noise variance {noise:.3g} (deg/s)^2 is {ratio:.3g} times the "
                        f"model's R(0) = {r0_dps2:.3g}: units or sensor do not match the model{hint}")


def filter_command(a) -> None:
    models = Path(a.models)
    try:
        arima, var = read_json(models / "arima_model.json"), read_json(models / "variance_model.json")
    except FileNotFoundError as e:
        raise DataError(f"{e.filename}: model file not found (run the pipeline first)") from None
    fs_model = float(arima["sample_rate_hz"])
    fs = a.fs if a.fs is not None else fs_model
    if not np.isclose(fs, fs_model, rtol=1e-6):
        raise DataError(f"{a.input}: sample rate {fs:g} Hz does not match the model's {fs_model:g} Hz "
                        f"({models})")
    reader = {"format": a.format, "delimiter": a.delimiter, "header": not a.no_header,
              "gyro_column": _col(a.gyro_column), "time_column": _col(a.time_column),
              "time_tick_s": a.time_tick, "topic": a.topic}
    log = read_log(a.input, reader, fs, a.unit, min_samples=10, axis=a.axis)
    z = log["rate_dps"]
    model = kalman.filter_model(arima, var, a.source)
    check_noise_level(a.input, z, model["r_static"])
    kf, akf, r_akf = kalman.kf_and_akf(z, model["coeffs"], model["q"], model["r_static"],
                                       model["var_coef_rps"], model["floor_dps2"], a.rate_source)
    write_csv(a.output, pd.DataFrame({"t_s": log["t_s"], "raw_dps": z, "kf_dps": kf,
                                      "akf_dps": akf, "akf_r_dps2": r_akf}), float_format="%.7g")
    print(f"{a.output}: {z.size} samples filtered ({a.source} model, R from {a.rate_source})")


def _col(v):
    return int(v) if v is not None and v.isdigit() else v


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m gyroakf", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    f = sub.add_parser("filter", help="run KF and A-KF on a log with a calibrated model")
    f.add_argument("--models", required=True, help="results/<dataset>/models of a pipeline run")
    f.add_argument("--input", required=True)
    f.add_argument("--output", required=True, help="CSV: t_s, raw_dps, kf_dps, akf_dps, akf_r_dps2")
    f.add_argument("--source", choices=["fitted", "paper"], default="fitted")
    f.add_argument("--rate-source", choices=["estimate", "measurement"], default="estimate")
    f.add_argument("--format", choices=["delimited", "euroc", "rosbag"], default="delimited")
    f.add_argument("--delimiter", default=",")
    f.add_argument("--no-header", action="store_true")
    f.add_argument("--gyro-column", default="rate_dps", help="name, or 0-based index (default: rate_dps)")
    f.add_argument("--time-column", default=None)
    f.add_argument("--time-tick", type=float, default=1.0, help="seconds per time tick")
    f.add_argument("--fs", type=float, default=None, help="sample rate (default: the model's)")
    f.add_argument("--unit", choices=["dps", "rps"], default="dps")
    f.add_argument("--axis", choices=["x", "y", "z"], default="z")
    f.add_argument("--topic", default=None, help="ROS bag topic")
    a = p.parse_args(argv)
    try:
        filter_command(a)
    except DataError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
