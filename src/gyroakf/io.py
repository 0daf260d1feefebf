"""Reading gyro logs and manifests, and writing results atomically.

All file I/O of the package lives here; the math modules take and return numpy arrays.
Every error on user input is a :class:`DataError` whose message is one line that names
the file and what is wrong.
"""

from __future__ import annotations

import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

RPS_PER_DPS = np.pi / 180.0


class DataError(ValueError):
    """Bad user input; the message is one line naming the file and the problem."""


# ---------------------------------------------------------------- atomic writes
@contextmanager
def atomic_path(path: str | os.PathLike, suffix: str = ""):
    """Yield a temporary path beside ``path``; rename it into place only on success."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=suffix)
    os.close(fd)
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def write_text(path, text: str) -> None:
    with atomic_path(path) as tmp, open(tmp, "w", encoding="utf-8") as f:
        f.write(text)


def write_json(path, obj) -> None:
    write_text(path, json.dumps(obj, indent=2, sort_keys=False, default=_json_default) + "\n")


def _json_default(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def read_json(path) -> dict:
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def write_csv(path, df: pd.DataFrame, float_format: str = "%.6g") -> None:
    with atomic_path(path, ".csv") as tmp:
        df.to_csv(tmp, index=False, float_format=float_format, lineterminator="\n")


def write_npz(path, **arrays) -> None:
    with atomic_path(path, ".npz") as tmp:
        np.savez(tmp, **arrays)


def read_npz(path) -> dict:
    with np.load(path) as z:
        return {k: z[k] for k in z.files}


def save_figure(fig, path) -> None:
    """PNG without timestamps or version strings, so reruns give the same bytes."""
    with atomic_path(path, ".png") as tmp:
        fig.savefig(tmp, format="png", metadata={"Software": None})


def paper_numbers() -> dict:
    """The repository's copy of every number the paper reports."""
    with open(Path(__file__).with_name("data") / "reported_numbers.yaml", encoding="utf-8") as f:
        return yaml.safe_load(f)


# ---------------------------------------------------------------- manifests
def check_manifest(m: dict, source: str) -> None:
    """Semantic checks the JSON schema cannot express (the schema runs first)."""
    seen = {}
    for log in m.get("constant_rate_logs", []):
        r = float(log["rate_dps"])
        if r in seen:
            raise DataError(f"{source}: rate {r:g} deg/s is listed twice in constant_rate_logs;"
                            " put several files of one rate under one entry's 'files'")
        seen[r] = True
    if len(seen) < 2:
        raise DataError(f"{source}: constant_rate_logs needs at least 2 distinct rates "
                        f"to fit a variance model, found {len(seen)}")


def log_table(m: dict) -> list[dict]:
    """Every log of a manifest as {id, kind, file, rate_dps} with a stable, readable id."""
    logs = []
    for entry in m.get("constant_rate_logs", []):
        r = float(entry["rate_dps"])
        for k, f in enumerate(entry["files"]):
            logs.append({"id": f"const_{_rate_tag(r)}_{k}", "kind": "constant",
                         "file": f, "rate_dps": r})
    for k, entry in enumerate(m.get("changing_rate_logs", [])):
        logs.append({"id": f"changing_{k}", "kind": "changing", "file": entry["file"],
                     "rate_dps": None})
    for k, entry in enumerate(m.get("long_logs", [])):
        logs.append({"id": f"long_{k}", "kind": "long", "file": entry["file"],
                     "rate_dps": float(entry["rate_dps"])})
    return logs


def _rate_tag(rate_dps: float) -> str:
    return ("p" if rate_dps >= 0 else "m") + f"{abs(rate_dps):g}"


# ---------------------------------------------------------------- log readers
def read_log(path, reader: dict, fs_hz: float, gyro_unit: str, min_samples: int,
             reference: dict | None = None) -> dict:
    """Read one log into {'t_s', 'rate_dps'[, 'ref_dps']}; raise DataError on bad input.

    ``reader``: delimiter (',', '\\t' or 'whitespace'), header (bool), gyro_column (name or
    0-based index), optional time_column and time_tick_s (seconds per tick),
    time_tolerance (allowed relative deviation of a time step from 1/fs).
    ``reference``: {'column': ...} for a reference-rate column in deg/s.
    """
    path = Path(path)
    if not path.is_file():
        raise DataError(f"{path}: file not found")
    if path.stat().st_size == 0:
        raise DataError(f"{path}: file is empty")
    delim = reader.get("delimiter", ",")
    header = reader.get("header", True)
    try:
        df = pd.read_csv(path, sep=r"\s+" if delim == "whitespace" else delim,
                         header=0 if header else None, compression="infer",
                         skip_blank_lines=True, comment=reader.get("comment"))
    except pd.errors.EmptyDataError:
        raise DataError(f"{path}: file is empty") from None
    except (pd.errors.ParserError, UnicodeDecodeError) as e:
        raise DataError(f"{path}: cannot parse as delimited text ({str(e).splitlines()[0]})") from None
    if len(df) == 0:
        raise DataError(f"{path}: no data rows (header only)")
    first_line = 2 if header else 1

    def column(spec, role):
        if isinstance(spec, int) or (isinstance(spec, str) and spec.isdigit() and not header):
            idx = int(spec)
            if not 0 <= idx < df.shape[1]:
                raise DataError(f"{path}: {role} column index {idx} out of range "
                                f"(file has {df.shape[1]} columns)")
            s = df.iloc[:, idx]
        else:
            if spec not in df.columns:
                raise DataError(f"{path}: no {role} column '{spec}' "
                                f"(columns: {', '.join(map(str, df.columns))})")
            s = df[spec]
        return _numeric(s, path, role, first_line)

    gyro = column(reader["gyro_column"], "gyro")
    if gyro_unit == "rps":
        gyro = gyro / RPS_PER_DPS
    out = {"rate_dps": gyro}
    if gyro.size < min_samples:
        raise DataError(f"{path}: {gyro.size} samples, at least {min_samples} needed")
    if reader.get("time_column") is not None:
        t = column(reader["time_column"], "time") * float(reader.get("time_tick_s", 1.0))
        t = t - t[0]
        _check_time(t, path, fs_hz, float(reader.get("time_tolerance", 0.2)), first_line)
    else:
        t = np.arange(gyro.size) / fs_hz
    out["t_s"] = t
    if reference is not None:
        out["ref_dps"] = column(reference["column"], "reference")
    return out


def _numeric(s: pd.Series, path, role: str, first_line: int) -> np.ndarray:
    v = pd.to_numeric(s, errors="coerce").to_numpy(dtype=float)
    bad = np.flatnonzero(~np.isfinite(v))
    if bad.size:
        i = bad[0]
        raw = s.iloc[i]
        what = "missing value" if pd.isna(raw) else (
            f"non-finite value '{raw}'" if _is_float(raw) else f"non-numeric value '{raw}'")
        raise DataError(f"{path}: line {i + first_line}: {what} in {role} column "
                        f"({bad.size} bad cell{'s' if bad.size > 1 else ''} in all)")
    return v


def _is_float(x) -> bool:
    try:
        float(x)
        return True
    except (TypeError, ValueError):
        return False


def _check_time(t: np.ndarray, path, fs_hz: float, tol: float, first_line: int) -> None:
    dt = np.diff(t)
    nominal = 1.0 / fs_hz
    bad = np.flatnonzero(dt <= 0)
    if bad.size:
        i = bad[0] + 1
        kind = "duplicate" if dt[bad[0]] == 0 else "decreasing"
        raise DataError(f"{path}: line {i + first_line}: {kind} timestamp")
    gap = np.flatnonzero(dt > nominal * (1.5 + tol))
    if gap.size:
        i = gap[0] + 1
        raise DataError(f"{path}: line {i + first_line}: gap in time of {dt[gap[0]]:.6g} s "
                        f"(sample period {nominal:.6g} s)")
    jitter = np.flatnonzero(np.abs(dt - nominal) > tol * nominal)
    if jitter.size:
        i = jitter[0] + 1
        raise DataError(f"{path}: line {i + first_line}: time step {dt[jitter[0]]:.6g} s "
                        f"deviates from 1/fs = {nominal:.6g} s by more than {tol:.0%}")
