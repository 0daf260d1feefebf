"""Reading gyro logs and manifests, and writing results atomically.

All file I/O of the package lives here; the math modules take and return numpy arrays.
Every error on user input is a :class:`DataError` whose message is one line that names
the file and what is wrong.
"""

from __future__ import annotations

import glob
import json
import os
import socket
import tempfile
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from .units import RPS_PER_DPS


class DataError(ValueError):
    """Bad user input; the message is one line naming the file and the problem."""


# ---------------------------------------------------------------- atomic writes
# A temporary is named .<name>.tmp~<host>~<pid>~<random><suffix>: a killed writer (kill -9,
# power loss) leaves it behind, and the next write of <name>, or the pipeline's start-up
# sweep, removes it once no process of that id runs on this host.
_TMP = ".tmp~"


@contextmanager
def atomic_path(path: str | os.PathLike, suffix: str = ""):
    """Yield a temporary path beside ``path``; rename it into place only on success."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    for stale in path.parent.glob(f".{glob.escape(path.name)}{_TMP}*"):
        _remove_if_orphaned(stale)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=suffix,
                               prefix=f".{path.name}{_TMP}{socket.gethostname()}~{os.getpid()}~")
    os.close(fd)
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def remove_orphaned_temporaries(root) -> list[Path]:
    """Delete the temporaries under ``root`` whose writer no longer runs; return them."""
    return [p for p in Path(root).rglob(f".*{_TMP}*") if _remove_if_orphaned(p)]


def _remove_if_orphaned(tmp: Path) -> bool:
    try:
        host, pid = tmp.name.rsplit(_TMP, 1)[1].split("~")[:2]
        pid = int(pid)
    except ValueError:
        return False
    if host != socket.gethostname() or _running(pid):
        return False  # another host's writer, or one still at work
    tmp.unlink(missing_ok=True)
    return True


def _running(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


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
    if not seen:
        raise DataError(f"{source}: constant_rate_logs is empty")
    want = m.get("experiments", {}).get("constant_rate_dps")
    if want is not None and float(want) not in seen:
        raise DataError(f"{source}: experiments.constant_rate_dps = {want:g} deg/s, but no "
                        f"constant-rate log has that rate (rates: {', '.join(f'{r:g}' for r in seen)})")
    reader = m.get("reader", {})
    if reader.get("format", "delimited") == "delimited" and "gyro_column" not in reader:
        raise DataError(f"{source}: reader.gyro_column is required for delimited files")
    if reader.get("format") == "rosbag" and "topic" not in reader:
        raise DataError(f"{source}: reader.topic is required for ROS bags")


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


def check_commanded_rate(path, mean_dps: float, rate_dps: float, tol_dps: float,
                         unit: str) -> None:
    """A constant-rate log must sit within tol + 5 % of its commanded rate; when it does not,
    say whether the other unit would fit (a declared unit that disagrees with the data)."""

    def near(x):
        return abs(x - rate_dps) <= tol_dps + 0.05 * abs(rate_dps)

    if near(mean_dps):
        return
    hint = ""
    if rate_dps and unit == "dps" and near(mean_dps / RPS_PER_DPS):
        hint = "; the values look like rad/s (gyro_unit says deg/s)"
    elif rate_dps and unit == "rps" and near(mean_dps * RPS_PER_DPS):
        hint = "; the values look like deg/s (gyro_unit says rad/s)"
    raise DataError(f"{path}: mean rate {mean_dps:.4g} deg/s is far from the commanded "
                    f"{rate_dps:g} deg/s{hint}")


# ---------------------------------------------------------------- log readers
EUROC_READER = {"delimiter": ",", "header": True, "time_column": "#timestamp [ns]",
                "time_tick_s": 1e-9}


def read_log(path, reader: dict, fs_hz: float, gyro_unit: str, min_samples: int,
             reference: dict | None = None, axis: str = "z") -> dict:
    """Read one log into {'t_s', 'rate_dps'[, 'ref_dps']}; raise DataError on bad input.

    ``reader['format']``:

    - ``delimited`` (default): delimiter (',', '\t' or 'whitespace'), header (bool),
      gyro_column (name or 0-based index), optional time_column and time_tick_s (seconds
      per tick); ``.gz`` files are decompressed on the fly;
    - ``euroc``: the EuRoC / ASL ``imu0/data.csv`` layout (timestamp in ns, rates in rad/s),
      gyro column chosen by ``axis``;
    - ``npy``: a NumPy ``.npy`` array, memory-mapped (1-D rates, or 2-D with ``gyro_column``
      an index); time implied by the sample rate. For very long logs.
    - ``rosbag``: ``sensor_msgs/Imu`` messages on ``reader['topic']`` of a ROS 1 bag or a
      ROS 2 bag folder, header stamps as time, angular_velocity.<axis> in rad/s.

    time_tolerance: allowed relative deviation of a time step from 1/fs.
    ``reference``: {'column': ...} for a reference-rate column in deg/s.
    """
    path = Path(path)
    fmt = reader.get("format", "delimited")
    if fmt == "rosbag":
        t, gyro = _read_rosbag(path, reader.get("topic"), axis)
        gyro_unit, first_line, ref = "rps", 1, None
    elif fmt == "npy":
        gyro, t, first_line, ref = _read_npy(path, reader), None, 1, None
    else:
        if fmt == "euroc":
            reader = {**reader, **EUROC_READER, "gyro_column": f"w_RS_S_{axis} [rad s^-1]"}
            gyro_unit = "rps"
        df, first_line = _read_table(path, reader)

        def column(spec, role):
            return _numeric(_pick(df, spec, role, path, reader.get("header", True)), path, role,
                            first_line)

        gyro = column(reader["gyro_column"], "gyro")
        t = None
        if reader.get("time_column") is not None:
            raw_t = _pick(df, reader["time_column"], "time", path, reader.get("header", True))
            if pd.api.types.is_integer_dtype(raw_t):  # ns counters: subtract before float
                t = (raw_t - raw_t.iloc[0]).to_numpy(dtype=float)
            else:
                t = column(reader["time_column"], "time")
                t = t - t[0]
            t = t * float(reader.get("time_tick_s", 1.0))
        ref = column(reference["column"], "reference") if reference is not None else None
    if gyro_unit == "rps":
        gyro = gyro / RPS_PER_DPS
    if gyro.size < min_samples:
        raise DataError(f"{path}: {gyro.size} samples, at least {min_samples} needed")
    if t is None:
        t = np.arange(gyro.size) / fs_hz
    else:
        _check_time(t, path, fs_hz, float(reader.get("time_tolerance", 0.2)), first_line)
    out = {"t_s": t, "rate_dps": gyro}
    if ref is not None:
        out["ref_dps"] = ref
    return out


def _read_npy(path: Path, reader: dict) -> np.ndarray:
    if not path.is_file():
        raise DataError(f"{path}: file not found")
    try:
        a = np.load(path, mmap_mode="r")
    except ValueError as e:
        raise DataError(f"{path}: not a .npy array ({e})") from None
    if a.ndim == 2:
        col = reader.get("gyro_column", 0)
        if not isinstance(col, int) or not 0 <= col < a.shape[1]:
            raise DataError(f"{path}: gyro_column must be an index below {a.shape[1]} for a 2-D array")
        a = a[:, col]
    if a.size == 0:
        raise DataError(f"{path}: file is empty")
    finite = np.isfinite(a)
    if not finite.all():
        raise DataError(f"{path}: sample {int(np.argmin(finite))}: non-finite value in gyro column")
    return a


def _read_table(path: Path, reader: dict) -> tuple[pd.DataFrame, int]:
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
    except (pd.errors.ParserError, UnicodeDecodeError, EOFError, OSError) as e:
        raise DataError(f"{path}: cannot parse as delimited text ({str(e).splitlines()[0]})") from None
    if len(df) == 0:
        raise DataError(f"{path}: no data rows (header only)")
    return df, (2 if header else 1)


def _pick(df: pd.DataFrame, spec, role: str, path, header: bool) -> pd.Series:
    if isinstance(spec, int) or (isinstance(spec, str) and spec.isdigit() and not header):
        idx = int(spec)
        if not 0 <= idx < df.shape[1]:
            raise DataError(f"{path}: {role} column index {idx} out of range "
                            f"(file has {df.shape[1]} columns)")
        return df.iloc[:, idx]
    if spec not in df.columns:
        raise DataError(f"{path}: no {role} column '{spec}' "
                        f"(columns: {', '.join(map(str, df.columns))})")
    return df[spec]


def _read_rosbag(path: Path, topic: str | None, axis: str) -> tuple[np.ndarray, np.ndarray]:
    """Header stamps (s, from the first) and angular_velocity.<axis> (rad/s) of Imu messages."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    if not path.exists():
        raise DataError(f"{path}: file not found")
    try:
        with AnyReader([path], default_typestore=get_typestore(Stores.LATEST)) as bag:
            conns = [c for c in bag.connections if c.topic == topic]
            if not conns:
                topics = ", ".join(sorted({c.topic for c in bag.connections})) or "none"
                raise DataError(f"{path}: no topic '{topic}' (topics: {topics})")
            if not conns[0].msgtype.endswith("Imu"):
                raise DataError(f"{path}: topic '{topic}' has type {conns[0].msgtype}, "
                                "not sensor_msgs/Imu")
            stamps, rates = [], []
            for conn, _, raw in bag.messages(connections=conns):
                msg = bag.deserialize(raw, conn.msgtype)
                stamps.append(msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec)
                rates.append(getattr(msg.angular_velocity, axis))
    except DataError:
        raise
    except Exception as e:  # rosbags raises several types for unreadable bags
        raise DataError(f"{path}: cannot read as a ROS bag ({type(e).__name__}: {e})") from None
    if not stamps:
        raise DataError(f"{path}: topic '{topic}' has no messages")
    ns = np.asarray(stamps, dtype=np.int64)
    return (ns - ns[0]).astype(float) * 1e-9, np.asarray(rates, dtype=float)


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
