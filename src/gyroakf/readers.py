"""Gyro log readers, one per file format, behind :func:`read_log`.

Each reader turns a file into (time in s or None, gyro samples, reference or None, unit of
the gyro samples, file line of the first sample); :func:`read_log` converts to deg/s and
checks length and timing the same way for every format. A new format is one more entry in
:data:`READERS`. Every error is a :class:`gyroakf.io.DataError` naming the file.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .io import DataError
from .units import RPS_PER_DPS

EUROC_READER = {"delimiter": ",", "header": True, "time_column": "#timestamp [ns]",
                "time_tick_s": 1e-9}


def read_log(path, reader: dict, fs_hz: float, gyro_unit: str, min_samples: int,
             reference: dict | None = None, axis: str = "z") -> dict:
    """Read one log into {'t_s', 'rate_dps'[, 'ref_dps']}; raise DataError on bad input.

    ``reader['format']`` (a key of :data:`READERS`):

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
    t, gyro, ref, unit, first_line = READERS[fmt](path, reader, gyro_unit, reference, axis)
    if unit == "rps":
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


def read_delimited(path: Path, reader: dict, gyro_unit: str, reference: dict | None, axis: str):
    """Delimited text (CSV, TSV, whitespace; optionally gzipped)."""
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
    return t, gyro, ref, gyro_unit, first_line


def read_euroc(path: Path, reader: dict, gyro_unit: str, reference: dict | None, axis: str):
    """EuRoC / ASL imu0/data.csv: a delimited layout with rates in rad/s."""
    reader = {**reader, **EUROC_READER, "gyro_column": f"w_RS_S_{axis} [rad s^-1]"}
    return read_delimited(path, reader, "rps", reference, axis)


def read_npy(path: Path, reader: dict, gyro_unit: str, reference: dict | None, axis: str):
    """NumPy .npy array, memory-mapped; time implied by the sample rate."""
    return None, _read_npy(path, reader), None, gyro_unit, 1


def read_rosbag(path: Path, reader: dict, gyro_unit: str, reference: dict | None, axis: str):
    """ROS 1 bag or ROS 2 bag folder of sensor_msgs/Imu; rates in rad/s."""
    t, gyro = _read_rosbag(path, reader.get("topic"), axis)
    return t, gyro, None, "rps", 1


READERS = {"delimited": read_delimited, "euroc": read_euroc, "npy": read_npy,
           "rosbag": read_rosbag}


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
