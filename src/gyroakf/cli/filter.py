"""``gyroakf filter``: the KF and A-KF of a pipeline run's calibrated models applied to a new
log, without the pipeline.

The log is read with the same reader as the pipeline's manifests and gets the pipeline's data
checks (:func:`gyroakf.io.checks.check_log`, those that hold for a log in motion); the sample
rate must match the model's and the noise level be within 30x of its R(0) (a wrong unit shows
as a variance off by (180/pi)^2), with a warning beyond 4x.
"""

from __future__ import annotations

import gzip
import json
import os
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from gyroakf.common.errors import DataError, shorten
from gyroakf.common.units import RPS_PER_DPS
from gyroakf.filters import kalman
from gyroakf.io import checks
from gyroakf.io.quality import white_noise_sd
from gyroakf.io.readers import column_spec, read_log, sample_place
from gyroakf.io.results import read_json, write_csv

from . import progress

UNIT_RATIO = RPS_PER_DPS**-2


# The log's white-noise variance against the model's R(0). A log of the model's sensor sits
# within V(w) / V(0) of it at any rate the model covers (1.5-3x over Table 1's +-150 deg/s)
# and the estimate's own error (a few % in 1000 samples): beyond 4x it is worth a warning.
# Another sensor grade differs by more than 5x in noise sd (MEMS ARW spans 0.02-15
# deg/sqrt(h)), a unit mix-up by (180/pi)^2 = 3283x: at 30x in variance the model cannot be
# the log's, and R would be wrong by more than an order of magnitude.
NOISE_WARN_RATIO, NOISE_LIMIT_RATIO = 4.0, 30.0


def check_noise_level(path, z: np.ndarray, r0_dps2: float, limit: float = NOISE_LIMIT_RATIO,
                      warn: float = NOISE_WARN_RATIO) -> str | None:
    """Raise if the log's sample-to-sample noise is ``limit`` times or more from the model's
    R(0) either way; the warning beyond ``warn`` times, else None.

    The white part of the noise (:func:`quality.white_noise_sd`) ignores slow motion.
    """
    noise = white_noise_sd(z) ** 2
    if not noise > 0:
        raise DataError(f"{path}: the gyro column is constant: no noise to filter; is it the right column?")
    ratio = noise / r0_dps2
    off = max(ratio, 1 / ratio)
    unit_mixup = abs(np.log(off / UNIT_RATIO)) < np.log(10)
    hint = " (about (180/pi)^2: rad/s and deg/s mixed up?)" if unit_mixup else ""
    what = (f"{path}: noise variance {noise:.3g} (deg/s)^2 is {ratio:.3g} times the model's R(0) = "
            f"{r0_dps2:.3g}")
    if off >= limit:
        raise DataError(f"{what}: units or sensor do not match the model (refused beyond {limit:g}x)"
                        f"{hint}; filter with models calibrated on this sensor")
    if off > warn:
        return (f"{what}: beyond the {warn:g}x a log of the model's sensor shows; the filter's R "
                "is the model's, not this log's: are the models of this sensor?")
    return None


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


def _euroc_hint(path) -> str:
    """A hint when a delimited file's header is the EuRoC / ASL layout."""
    try:
        with (gzip.open if str(path).endswith(".gz") else open)(path, "rt", errors="replace") as f:
            head = f.readline(4096)
    except (OSError, EOFError):
        return ""
    return "; the header looks like EuRoC's imu0/data.csv: use --format euroc" if "w_RS_S_" in head else ""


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
        found = checks.check_log(a.input, z, log["t_s"], fs, a.unit, "any", lambda k: sample_place(reader, k))
        for msg in [*found["warnings"], check_noise_level(a.input, z, model["r_static"])]:
            if msg:
                print(f"warning: {msg}", file=sys.stderr)
        stages.step(f"filter: KF and A-KF over {z.size} samples")
        kf, akf, r_akf = kalman.kf_and_akf(z, model, a.rate_source)
        stages.step(f"filter: writing {a.output}")
        try:
            write_csv(a.output, pd.DataFrame({"t_s": log["t_s"], "raw_dps": z, "kf_dps": kf,
                                              "akf_dps": akf, "akf_r_dps2": r_akf}), float_format="%.7g")
        except OSError as e:
            raise DataError(f"{a.output}: cannot write the output ({e.strerror or shorten(e, 80)})") from None
    print(f"{a.output}: {z.size} samples filtered ({a.source} model, R from {a.rate_source})")
