"""Command line: apply a calibrated KF / A-KF to a new log, or characterise a static one,
without the pipeline::

    gyroakf filter --models results/<dataset>/models --input my.csv \\
        --output filtered.csv [--gyro-column gz --time-column t --time-tick 0.001 ...]
    gyroakf characterize --input imu0/data.csv --format euroc --output-dir out
    gyroakf --version

``python -m gyroakf`` is the same command.

The log is read with the same reader as the pipeline's manifests; the sample rate and the
noise level must match the model's (a wrong unit shows as a variance off by (180/pi)^2).
"""

from __future__ import annotations

import argparse
import gzip
import json
import os
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from . import __version__, cli_characterize, kalman, progress
from .io import DataError, read_json, write_csv
from .messages import shorten
from .quality import white_noise_sd
from .readers import column_spec, read_log
from .units import RPS_PER_DPS

UNIT_RATIO = RPS_PER_DPS**-2


def check_noise_level(path, z: np.ndarray, r0_dps2: float, limit: float = 300.0) -> None:
    """Raise if the log's sample-to-sample noise is far from the model's R(0).

    The white part of the noise (:func:`quality.white_noise_sd`) ignores slow motion.
    """
    noise = white_noise_sd(z) ** 2
    if not noise > 0:
        raise DataError(f"{path}: the gyro column is constant: no noise to filter; is it the right column?")
    ratio = noise / r0_dps2
    if not 1.0 / limit < ratio < limit:
        hint = (" (about (180/pi)^2: rad/s and deg/s mixed up?)"
                if abs(np.log(max(ratio, 1 / ratio) / UNIT_RATIO)) < np.log(10) else "")
        raise DataError(f"{path}: noise variance {noise:.3g} (deg/s)^2 is {ratio:.3g} times the "
                        f"model's R(0) = {r0_dps2:.3g}: units or sensor do not match the model{hint}")


def read_models(models) -> tuple[dict, dict]:
    """The two model files of a pipeline run; DataError (one line) on anything else."""
    d = Path(models)
    if not d.exists():
        raise DataError(f"{d}: model folder not found (run the pipeline first; --models takes "
                        "results/<dataset>/models)")
    if not d.is_dir():
        raise DataError(f"{d}: --models is a file, not a folder: give results/<dataset>/models")
    out = []
    for name in ("arima_model.json", "variance_model.json"):
        p = d / name
        try:
            obj = read_json(p)
        except FileNotFoundError:
            raise DataError(f"{p}: model file not found (run the pipeline first)") from None
        except json.JSONDecodeError as e:
            raise DataError(f"{p}: line {e.lineno}: not valid JSON ({e.msg}): the file is "
                            "truncated or damaged; rerun the pipeline") from None
        except (UnicodeDecodeError, OSError) as e:
            raise DataError(f"{p}: cannot read the model file ({shorten(e, 80)})") from None
        if not isinstance(obj, dict):
            raise DataError(f"{p}: not a model file (a JSON object expected)")
        out.append(obj)
    return out[0], out[1]


def check_output(output, inputs) -> None:
    """Never write over an input (the same path, a symlink or a hard link to it), nor onto a folder."""
    out = Path(output)
    if out.is_dir():
        raise DataError(f"{out}: --output is a directory; give a file name, e.g. {out / 'filtered.csv'}")
    if not out.exists():
        return
    for src in inputs:
        if Path(src).exists() and os.path.samefile(out, src):
            how = "is" if os.path.abspath(out) == os.path.abspath(src) else "is a link to"
            raise DataError(f"{out}: --output {how} the input {src}; refusing to write over an "
                            "input (give a new file name)")


def filter_command(a) -> None:
    models = Path(a.models)
    arima, var = read_models(models)
    check_output(a.output, [a.input, models / "arima_model.json", models / "variance_model.json"])
    try:
        fs_model = float(arima["sample_rate_hz"])
        model = kalman.filter_model(arima, var, a.source)
    except (KeyError, TypeError, ValueError) as e:
        raise DataError(f"{models}: model files lack or garble {shorten(e, 60)} (written by another "
                        "version? rerun the pipeline)") from None
    has_time = a.format in ("euroc", "rosbag") or a.time_column is not None
    if a.fs is None and not has_time:
        raise DataError(f"{a.input}: no time column, so the sample rate must be stated: add --fs "
                        f"(the model is for {fs_model:g} Hz) or --time-column")
    fs = a.fs if a.fs is not None else fs_model
    if not np.isclose(fs, fs_model, rtol=1e-6):
        raise DataError(f"{a.input}: sample rate {fs:g} Hz does not match the model's {fs_model:g} Hz "
                        f"({models})")
    reader = {"format": a.format, "delimiter": a.delimiter, "header": not a.no_header,
              "gyro_column": column_spec(a.gyro_column), "time_column": column_spec(a.time_column),
              "time_tick_s": a.time_tick, "topic": a.topic}
    progress.reading(a.input, a.quiet)
    try:
        log = read_log(a.input, reader, fs, a.unit, min_samples=10, axis=a.axis)
    except DataError as e:
        raise DataError(f"{e}{_euroc_hint(a.input) if a.format == 'delimited' else ''}") from None
    z = log["rate_dps"]
    with progress.Stages(3, z.size, a.quiet) as stages:
        stages.step("filter: noise level against the model")
        check_noise_level(a.input, z, model["r_static"])
        stages.step(f"filter: KF and A-KF over {z.size} samples")
        kf, akf, r_akf = kalman.kf_and_akf(z, model, a.rate_source)
        stages.step(f"filter: writing {a.output}")
        try:
            write_csv(a.output, pd.DataFrame({"t_s": log["t_s"], "raw_dps": z, "kf_dps": kf,
                                              "akf_dps": akf, "akf_r_dps2": r_akf}), float_format="%.7g")
        except OSError as e:
            raise DataError(f"{a.output}: cannot write the output ({e.strerror or shorten(e, 80)})") from None
    print(f"{a.output}: {z.size} samples filtered ({a.source} model, R from {a.rate_source})")


def _euroc_hint(path) -> str:
    """A hint when a delimited file's header is the EuRoC / ASL layout."""
    try:
        with (gzip.open if str(path).endswith(".gz") else open)(path, "rt", errors="replace") as f:
            head = f.readline(4096)
    except (OSError, EOFError):
        return ""
    return "; the header looks like EuRoC's imu0/data.csv: use --format euroc" if "w_RS_S_" in head else ""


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
    c = cli_characterize.add_parser(sub, _HelpFormatter)
    add_reader_arguments(c)
    c.set_defaults(axis=None)  # characterize: all axes of EuRoC and bags unless one is named
    for s in (f, c):
        s.add_argument("--quiet", action="store_true", help="no progress on stderr (shown only on a "
                       f"terminal, for logs of {progress.MIN_SAMPLES:,} samples or more)")
    return p


def main(argv=None) -> int:
    a = build_parser().parse_args(argv)
    try:
        (cli_characterize.run if a.command == "characterize" else filter_command)(a)
    except DataError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
