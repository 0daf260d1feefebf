"""Command line: apply a calibrated KF / A-KF to a new log, or characterise a static one,
without the pipeline::

    gyroakf filter --models results/<dataset>/models --input my.csv \\
        --output filtered.csv [--gyro-column gz --time-column t --time-tick 0.001 ...]
    gyroakf characterize --input imu0/data.csv --format euroc --output-dir out
    gyroakf --version

``python -m gyroakf`` is the same command. This module holds its parser and entry point;
each command is a module of its own (:mod:`gyroakf.cli.filter`,
:mod:`gyroakf.cli.characterize`), and both read a log with the pipeline's readers.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from gyroakf import __version__
from gyroakf.common.errors import DataError, shorten, storage_error

from . import characterize, progress
from . import compile as compile_cmd
from .filter import filter_command


def _positive(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{shorten(text, 30)!r} is not a number") from None
    if not (x > 0 and np.isfinite(x)):
        raise argparse.ArgumentTypeError(f"{shorten(text, 30)} must be a positive number")
    return x


def add_reader_arguments(p: argparse.ArgumentParser) -> None:
    """The options of the log readers (the manifest's reader: block, as command-line options)."""
    g = p.add_argument_group("reading the log")
    g.add_argument("--format", choices=["delimited", "euroc", "rosbag", "npy"], default="delimited",
                   help="file layout: delimited text (.gz read transparently), EuRoC imu0/data.csv, "
                        "ROS 1/2 bag, or a NumPy .npy array")
    g.add_argument("--delimiter", default=",", help="field delimiter of delimited text: a character "
                   "or 'whitespace'")
    g.add_argument("--no-header", action="store_true", help="the file has no header row (columns "
                   "are then 0-based indices)")
    g.add_argument("--gyro-column", default="rate_dps", help="gyro rate column: a name, or a "
                   "0-based index")
    g.add_argument("--time-column", default=None, help="time column (name or index); without it "
                   "the samples are taken as evenly spaced at --fs")
    g.add_argument("--time-tick", type=_positive, default=1.0, help="seconds per unit of the time "
                   "column (0.001 for ms, 1e-9 for ns)")
    g.add_argument("--fs", type=_positive, default=None, help="sample rate in Hz, checked against "
                   "the time stamps; required without them (EuRoC and bags have them, CSV with "
                   "--time-column). Without --fs, filter takes the model's rate and characterize "
                   "the stamps' median step; filter checks it against the model's")
    g.add_argument("--unit", choices=["dps", "rps"], default="dps", help="unit of the gyro column: "
                   "deg/s or rad/s (EuRoC and ROS bags are always rad/s)")
    g.add_argument("--axis", choices=["x", "y", "z"], default="z", help="gyro axis of EuRoC and ROS "
                   "bag logs")
    g.add_argument("--topic", default=None, help="ROS bag topic of the sensor_msgs/Imu messages")


class _HelpFormatter(argparse.HelpFormatter):
    """Every option's help ends with its default (or says it is required)."""

    def _get_help_string(self, action):
        h = action.help or ""
        if not action.option_strings or action.default is argparse.SUPPRESS:
            return h
        if action.required:
            return h + " (required)"
        if isinstance(action, argparse._StoreTrueAction):
            return h + " (default: off)"
        return h + (" (default: none)" if action.default is None else " (default: %(default)s)")


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="gyroakf", description=" ".join(__doc__.split("\n\n")[0].split()))
    p.add_argument("--version", action="version", version=f"gyroakf {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    f = sub.add_parser("filter", help="run KF and A-KF on a log with a calibrated model",
                       description="KF and A-KF of a log with the models of a pipeline run; writes "
                       "t_s, raw_dps, kf_dps, akf_dps, akf_r_dps2", formatter_class=_HelpFormatter)
    f.add_argument("--models", required=True, help="the models/ folder of a pipeline run: "
                   "results/<dataset>/models")
    f.add_argument("--input", required=True, help="the log to filter (never modified)")
    f.add_argument("--output", required=True, help="CSV to write: t_s, raw_dps, kf_dps, akf_dps, "
                   "akf_r_dps2 (must not be an input)")
    f.add_argument("--source", choices=["fitted", "paper"], default="fitted",
                   help="model source: this dataset's fitted model, or the paper's Eq. 1 and 10 (the "
                   "pipeline's gmwm source needs its IMU stage's tables: not offered here)")
    f.add_argument("--rate-source", choices=["estimate", "measurement"], default="estimate",
                   help="where the A-KF takes w_k for R_k = V(w_k)")
    add_reader_arguments(f)
    c = characterize.add_parser(sub, _HelpFormatter)
    add_reader_arguments(c)
    c.set_defaults(axis=None)  # characterize: all axes of EuRoC and bags unless one is named
    compile_cmd.add_parser(sub, _HelpFormatter)
    for s in (f, c):
        s.add_argument("--quiet", action="store_true", help="no progress on stderr (shown only on a "
                       f"terminal, for logs of {progress.MIN_SAMPLES:,} samples or more)")
    return p


def main(argv=None) -> int:
    """``gyroakf`` with the arguments ``argv`` (default: the command line's): 0 on success;
    on bad input one line ``error: ...`` on stderr and 1, with no output written.

    Examples
    --------
    ``gyroakf characterize`` of a file that is not there:

    >>> import contextlib, sys, tempfile
    >>> out = tempfile.mkdtemp()
    >>> with contextlib.redirect_stderr(sys.stdout):
    ...     status = main(["characterize", "--input", "no_such.csv", "--fs", "100",
    ...                    "--output-dir", f"{out}/imu"])
    error: no_such.csv: file not found
    >>> status
    1
    """
    a = build_parser().parse_args(argv)
    try:
        {"characterize": characterize.run, "filter": filter_command, "compile": compile_cmd.run}[a.command](a)
    except DataError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    except OSError as e:
        if (msg := storage_error(e)) is None:
            raise
        print(f"error: {msg}", file=sys.stderr)
        return 1
    return 0

