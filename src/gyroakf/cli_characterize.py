"""``python -m gyroakf characterize``: noise terms and Kalibr imu.yaml of a static log, no manifest.

    python -m gyroakf characterize --input imu0/data.csv --format euroc --fs 200 --output-dir out
    python -m gyroakf characterize --input bag/ --format rosbag --topic /imu0 --fs 200 --output-dir out
    python -m gyroakf characterize --input log.csv --gyro-column gx,gy,gz --fs 100 --output-dir out

Writes to the output directory: allan_deviation.png (ADEV per axis with the IEEE 952 lines),
noise_terms.csv (reading and joint fit, with intervals), allan_deviation.csv, imu.yaml
(Kalibr) and imu_intervals.csv. The log is read with the manifest readers, so a bad log
stops with the same one-line error; nothing is written then.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from . import characterize
from .io import DataError, read_log, save_figure, write_csv, write_text

AXES = ("x", "y", "z")


def add_parser(sub) -> None:
    c = sub.add_parser("characterize", help="Allan noise terms and Kalibr imu.yaml of a static log",
                       description=__doc__.splitlines()[0],
                       formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    c.add_argument("--input", required=True,
                   help="CSV (.gz too), EuRoC imu0/data.csv, ROS 1 bag or ROS 2 bag folder, .npy")
    c.add_argument("--output-dir", required=True)
    c.add_argument("--fs", type=float, required=True,
                   help="sample rate in Hz (checked against the time stamps)")
    c.add_argument("--format", choices=["delimited", "euroc", "rosbag", "npy"], default="delimited")
    c.add_argument("--axes", default=None,
                   help="comma-separated axes; euroc/rosbag: default x,y,z; delimited/npy: one name "
                   "per --gyro-column (default z for one column, x,y,z for three)")
    c.add_argument("--gyro-column", default="rate_dps",
                   help="delimited/npy: column name or 0-based index, comma-separated for several axes")
    c.add_argument("--delimiter", default=",")
    c.add_argument("--no-header", action="store_true")
    c.add_argument("--time-column", default=None)
    c.add_argument("--time-tick", type=float, default=1.0, help="seconds per time tick")
    c.add_argument("--unit", choices=["dps", "rps"], default="dps", help="delimited/npy gyro unit")
    c.add_argument("--topic", default=None, help="ROS bag sensor_msgs/Imu topic")
    c.add_argument("--sensor", default="", help="sensor name for the figure and imu.yaml")
    c.add_argument("--bootstrap-replicas", type=int,
                   default=characterize.ALLAN_DEFAULTS["bootstrap_replicas"])
    c.set_defaults(run=run)


def _col(v: str):
    return int(v) if v.isdigit() else v


def read_axes(a) -> dict:
    """{axis: rate_dps} with the manifest readers (one pass per axis)."""
    columns = [_col(c) for c in a.gyro_column.split(",")]
    per_column = a.format in ("delimited", "npy")
    if not per_column:
        default = AXES
    else:
        default = {1: ["z"], 3: list(AXES)}.get(len(columns), [str(c) for c in columns])
    axes = a.axes.split(",") if a.axes else list(default)
    if per_column and len(axes) != len(columns):
        raise DataError(f"{a.input}: {len(columns)} gyro column(s) but {len(axes)} axis name(s) in --axes")
    if not per_column and not set(axes) <= set(AXES):
        raise DataError(f"{a.input}: --axes must name x, y or z for the {a.format} reader (got {a.axes})")
    if a.format == "rosbag" and a.topic is None:
        raise DataError(f"{a.input}: --topic is required for ROS bags")
    base = {"format": a.format, "delimiter": a.delimiter, "header": not a.no_header,
            "time_column": _col(a.time_column) if a.time_column else None,
            "time_tick_s": a.time_tick, "topic": a.topic}
    out = {}
    for k, axis in enumerate(axes):
        reader = {**base, "gyro_column": columns[k] if per_column else None}
        out[axis] = read_log(a.input, reader, a.fs, a.unit, min_samples=100,
                             axis=axis if not per_column else "z")["rate_dps"]
    return out


def run(a) -> None:
    rates = read_axes(a)
    try:
        results = characterize.characterize(rates, a.fs, {"bootstrap_replicas": a.bootstrap_replicas})
    except ValueError as e:
        raise DataError(f"{a.input}: {e}") from None
    files = characterize.outputs(results, a.fs, a.sensor, a.topic if a.format == "rosbag" else None)
    out = Path(a.output_dir)
    for name, obj in files.items():
        if name.endswith(".csv"):
            write_csv(out / name, obj)
        elif name.endswith(".png"):
            save_figure(obj, out / name)
        else:
            write_text(out / name, obj)
    print(f"{out}: {', '.join(files)} ({', '.join(rates)} axis, {next(iter(rates.values())).size} samples)")
    print(files["imu.yaml"].split("\n\n", 1)[1], end="")
