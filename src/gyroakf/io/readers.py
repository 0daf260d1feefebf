"""Gyro log readers, one per file format, behind :func:`read_log`.

Each reader turns a file into (time in s or None, gyro samples, reference or None, unit of
the gyro samples, file line of the first sample), the accelerometer's columns (when the
reader names ``accel_axes``) after the gyro's; :func:`read_log` converts the gyro to deg/s
and checks length and timing the same way for every format. A new format is one more entry in
:data:`READERS`. Every error is a :class:`gyroakf.common.errors.DataError` naming the file.
"""

from __future__ import annotations

import gzip
import logging
import re
import zlib
from pathlib import Path

import numpy as np
import pandas as pd

from gyroakf.common.errors import DataError, shorten
from gyroakf.common.units import RPS_PER_DPS

from .quality import white_noise_sd
from .segments import window_mask
from .validation import why_missing

ACCEL_UNIT = {"euroc": "ms2", "rosbag": "ms2"}  # formats whose accelerometer unit is fixed
EUROC_READER = {"delimiter": ",", "header": True, "time_column": "#timestamp [ns]",
                "time_tick_s": 1e-9}


def read_log(path, reader: dict, fs_hz: float, gyro_unit: str, min_samples: int,
             reference: dict | None = None, axis: str = "z", axes: list[str] | None = None,
             window: tuple | None = None) -> dict:
    """Read one log into {'t_s', 'rate_dps'[, 'ref_dps', 'rate_<a>_dps']}; raise DataError on
    bad input.

    ``rate_dps`` is ``axis``; ``axes`` (default ``[axis]``) lists every axis read, in one
    pass, and each other one is stored as ``rate_<a>_dps``. With several axes a delimited
    or npy ``gyro_column`` is a list, one column per axis in the order of ``axes``.

    ``reader['format']`` (a key of :data:`READERS`):

    - ``delimited`` (default): delimiter (',', '\\t' or 'whitespace'), header (bool),
      gyro_column (name or 0-based index), optional time_column and time_tick_s (seconds
      per tick); ``.gz`` files are decompressed on the fly;
    - ``euroc``: the EuRoC / ASL ``imu0/data.csv`` layout (timestamp in ns, rates in rad/s),
      gyro column chosen by ``axis``;
    - ``npy``: a NumPy ``.npy`` array, memory-mapped (1-D rates, or 2-D with ``gyro_column``
      an index); time implied by the sample rate. For very long logs.
    - ``rosbag``: ``sensor_msgs/Imu`` messages on ``reader['topic']`` of a ROS 1 bag or a
      ROS 2 bag folder, header stamps as time, angular_velocity.<axis> in rad/s.

    time_tolerance: allowed relative deviation of a time step from 1/fs.
    ``fs_hz`` None: the rate is the log's own, from its time stamps (:func:`stamp_rate`;
    returned as ``fs_hz`` with ``time_step_s`` and ``jitter_s``); a log without stamps
    then raises DataError.
    ``reference``: {'column': ...} for a reference-rate column in deg/s.
    ``reader['accel_axes']`` (e.g. ['x', 'y', 'z']): the accelerometer axes to read as well,
    each returned as ``accel_<a>`` in the file's unit (``accel_unit``: 'ms2' for EuRoC and
    bags, else ``reader['accel_unit']``, default 'auto': decided from gravity by
    :func:`gyroakf.io.checks.accel_unit`); delimited and npy logs name one
    ``reader['accel_column']`` per axis, EuRoC reads ``a_RS_S_<a>``, bags
    ``linear_acceleration.<a>``.
    ``reader['temperature_column']`` (delimited, EuRoC-layout and npy logs) or
    ``reader['temperature_topic']`` (bags: ``sensor_msgs/Temperature``, interpolated onto the
    IMU's stamps): the sensor's temperature, returned as ``temperature`` in the file's unit.
    ``window``: (t_start_s, t_end_s), either None: only the samples with t_start_s <= t <
    t_end_s are returned, and the time stamps, gaps and jitter are judged on them alone (a
    gap outside a log's window is none of its business); ``first_sample`` is then the index
    in the file of the first sample kept, ``file_samples`` the file's count.

    Examples
    --------
    A CSV log of 20 s at 100 Hz with a header, its time column in seconds:

    >>> import tempfile
    >>> from pathlib import Path
    >>> path = Path(tempfile.mkdtemp()) / "log.csv"
    >>> _ = path.write_text("t_s,rate_dps\\n" + "".join(f"{k / 100:.2f},{40 + 0.1 * (-1) ** k}\\n"
    ...                                               for k in range(2000)))
    >>> reader = {"delimiter": ",", "header": True, "gyro_column": "rate_dps",
    ...           "time_column": "t_s", "time_tick_s": 1.0}
    >>> log = read_log(path, reader, fs_hz=100.0, gyro_unit="dps", min_samples=1000)
    >>> sorted(log), log["rate_dps"][:3].tolist(), float(log["t_s"][-1])
    (['rate_dps', 't_s'], [40.1, 39.9, 40.1], 19.99)
    >>> read_log(path, reader, fs_hz=100.0, gyro_unit="dps", min_samples=5000)
    Traceback (most recent call last):
    ...
    gyroakf.common.errors.DataError: ...log.csv: ...
    """
    path = Path(path)
    fmt = reader.get("format", "delimited")
    axes = list(axes or [axis])
    if axis not in axes:
        raise DataError(f"{path}: axis {axis} is not among the axes read ({', '.join(axes)})")
    accel_axes = list(reader.get("accel_axes") or [])
    t, gyro, ref, unit, first_line = READERS[fmt](path, reader, gyro_unit, reference, axes)
    if has_temperature(reader):  # readers append the accel columns, then the temperature
        temperature, gyro = gyro[:, -1], gyro[:, :-1]
    accel, gyro = gyro[:, len(axes):], gyro[:, :len(axes)]
    if unit == "rps":
        gyro = gyro / RPS_PER_DPS
    n = gyro.shape[0]
    if n < min_samples:
        raise DataError(f"{path}: {n} samples, at least {min_samples} needed")
    stamps = {}
    stamped = t is not None
    if not stamped:
        if fs_hz is None:
            raise DataError(f"{path}: the {fmt} log has no time stamps, so the sample rate must be given")
        t = np.arange(n) / fs_hz
    first = 0
    if window is not None and window != (None, None):
        keep = window_mask(t, *window)
        first = int(np.argmax(keep)) if keep.any() else 0
        t, gyro, accel = t[keep], gyro[keep], accel[keep]
        temperature = temperature[keep] if has_temperature(reader) else None
        ref = None if ref is None else ref[keep]
        if gyro.shape[0] < min_samples:
            raise DataError(f"{path}: {gyro.shape[0]} samples in t_start_s..t_end_s = "
                            f"{window[0]}..{window[1]} s, at least {min_samples} needed")
    if stamped:
        if fs_hz is None:
            stamps = stamp_rate(t, path)
            fs_hz = stamps["fs_hz"]
        _check_time(t, path, fs_hz, float(reader.get("time_tolerance", 0.2)), first_line + first)
    out = {"t_s": t, "rate_dps": gyro[:, axes.index(axis)]} | stamps
    if window is not None:
        out |= {"first_sample": first, "file_samples": n}
    out |= {f"rate_{a}_dps": gyro[:, i] for i, a in enumerate(axes) if a != axis}
    if accel_axes:
        out |= {f"accel_{a}": accel[:, i] for i, a in enumerate(accel_axes)}
        out["accel_unit"] = ACCEL_UNIT.get(fmt, reader.get("accel_unit", "auto"))
    if has_temperature(reader):
        out["temperature"] = temperature
    if ref is not None:
        out["ref_dps"] = ref
    return out


def has_temperature(reader: dict) -> bool:
    """Whether the reader names a temperature column (or, for a bag, topic)."""
    key = "temperature_topic" if reader.get("format") == "rosbag" else "temperature_column"
    return reader.get(key) is not None


def sample_place(reader: dict, index: int) -> str:
    """Where sample ``index`` of a log stands in its file, for a message: the line of a text
    log (blank and comment lines before it not counted), else the sample's index."""
    if reader.get("format", "delimited") in ("delimited", "euroc"):
        head = 1 if reader.get("header", True) or reader.get("format") == "euroc" else 0
        skip = int(reader.get("skip_rows", 0)) + int(reader.get("skip_rows_after_header", 0))
        return f"line {index + 1 + head + skip}"
    return f"sample {index}"


def stamp_rate(t_s: np.ndarray, path) -> dict:
    """The sample rate of time stamps: fs = 1 / median step, robust to gaps and to the
    odd late sample; ``jitter_s`` is the steps' RMS deviation from the median step and
    ``max_jitter_s`` the largest (gaps included: :func:`read_log` then refuses them)."""
    dt = np.diff(t_s)
    step = float(np.median(dt)) if dt.size else 0.0
    if not step > 0:
        raise DataError(f"{path}: the time stamps do not advance (median step {step:g} s): "
                        "no sample rate can be read from them")
    dev = dt - step
    return {"fs_hz": 1.0 / step, "time_step_s": step, "jitter_s": float(np.sqrt(np.mean(dev**2))),
            "max_jitter_s": float(np.max(np.abs(dev)))}


def gyro_columns(path, spec, axes: list[str]) -> list:
    """One gyro column per axis: ``spec`` itself for one axis, else a list as long as ``axes``."""
    specs = spec if isinstance(spec, list) else [spec]
    if len(specs) != len(axes):
        raise DataError(f"{path}: {len(specs)} gyro column(s) for {len(axes)} axes ({', '.join(axes)})")
    return specs


def accel_columns(path, reader: dict, accel_axes: list[str]) -> list:
    """The accelerometer column of each of ``accel_axes`` (``reader['accel_column']``, a list
    as long); none when no accelerometer axis is asked for."""
    if not accel_axes:
        return []
    specs = reader.get("accel_column")
    specs = specs if isinstance(specs, list) else [] if specs is None else [specs]
    if len(specs) != len(accel_axes):
        raise DataError(f"{path}: {len(specs)} accelerometer column(s) for {len(accel_axes)} "
                        f"accelerometer axes ({', '.join(accel_axes)})")
    return specs


def read_delimited(path: Path, reader: dict, gyro_unit: str, reference: dict | None, axes: list[str]):
    """Delimited text (CSV, TSV, whitespace; optionally gzipped)."""
    accel_axes = list(reader.get("accel_axes") or [])
    specs = gyro_columns(path, reader["gyro_column"], axes) + accel_columns(path, reader, accel_axes)
    roles = (["gyro"] if len(axes) == 1 else [f"gyro {a}" for a in axes]) + [f"accel {a}" for a in accel_axes]
    if has_temperature(reader):
        specs, roles = specs + [reader["temperature_column"]], roles + ["temperature"]
    df, first_line = _read_table(path, reader)
    header = reader.get("header", True)
    used = list(zip(specs, roles)) + (
        [(reader["time_column"], "time")] if reader.get("time_column") is not None else []) + (
        [(reference["column"], "reference")] if reference is not None else [])
    df = _drop_cut_last_row(df, [(_pick(df, c, r, path, header), r) for c, r in used], path,
                            first_line)

    def column(spec, role):
        return _numeric(_pick(df, spec, role, path, header), path, role, first_line)

    gyro = np.column_stack([column(c, r) for c, r in zip(specs, roles)])
    t = None
    if reader.get("time_column") is not None:
        raw_t = _pick(df, reader["time_column"], "time", path, header)
        if pd.api.types.is_integer_dtype(raw_t):  # ns counters: subtract before float
            t = (raw_t - raw_t.iloc[0]).to_numpy(dtype=float)
        else:
            t = column(reader["time_column"], "time")
            t = t - t[0]
        t = t * float(reader.get("time_tick_s", 1.0))
    ref = column(reference["column"], "reference") if reference is not None else None
    return t, gyro, ref, gyro_unit, first_line


def read_euroc(path: Path, reader: dict, gyro_unit: str, reference: dict | None, axes: list[str]):
    """EuRoC / ASL imu0/data.csv: a delimited layout with rates in rad/s."""
    reader = {**reader, **EUROC_READER, "gyro_column": [f"w_RS_S_{a} [rad s^-1]" for a in axes],
              "accel_column": [f"a_RS_S_{a} [m s^-2]" for a in reader.get("accel_axes") or []]}
    return read_delimited(path, reader, "rps", reference, axes)


def read_npy(path: Path, reader: dict, gyro_unit: str, reference: dict | None, axes: list[str]):
    """NumPy .npy array, memory-mapped; time implied by the sample rate."""
    cols = gyro_columns(path, reader.get("gyro_column", 0), axes)
    cols += accel_columns(path, reader, list(reader.get("accel_axes") or []))
    cols += [reader["temperature_column"]] if has_temperature(reader) else []
    parts = [_read_npy(path, {**reader, "gyro_column": c}) for c in cols]
    gyro = parts[0][:, None] if len(parts) == 1 else np.column_stack(parts)  # one axis: still mapped
    return None, gyro, None, gyro_unit, 1


def read_rosbag(path: Path, reader: dict, gyro_unit: str, reference: dict | None, axes: list[str]):
    """ROS 1 bag or ROS 2 bag folder of sensor_msgs/Imu; rates in rad/s."""
    t, gyro = _read_rosbag(path, reader.get("topic"), axes, list(reader.get("accel_axes") or []),
                           reader.get("temperature_topic"))
    return t, gyro, None, "rps", 1


READERS = {"delimited": read_delimited, "euroc": read_euroc, "npy": read_npy,
           "rosbag": read_rosbag}


def _read_npy(path: Path, reader: dict) -> np.ndarray:
    _check_file(path)
    try:
        a = np.load(path, mmap_mode="r")
    except Exception as e:  # numpy raises several types for a damaged header
        raise DataError(f"{path}: not a .npy array ({type(e).__name__}: {shorten(e, 100)})") from None
    if a.dtype.kind not in "biuf" or a.ndim not in (1, 2):
        raise DataError(f"{path}: a 1-D or 2-D numeric array is needed, not {a.ndim}-D {a.dtype}")
    if a.dtype.kind == "f" and a.dtype.itemsize < 4:
        raise DataError(f"{path}: half-precision ({a.dtype}) array: store it as float32 or float64 "
                        "(3 significant digits cannot hold a gyro's noise)")
    if not a.dtype.isnative:  # compiled kernels take native byte order only
        a = a.astype(a.dtype.newbyteorder("="))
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


def _check_file(path: Path) -> None:
    if path.is_dir():
        raise DataError(f"{path}: is a directory, not a log file")
    if not path.is_file():
        raise DataError(f"{path}: {why_missing(path)}")
    if path.stat().st_size == 0:
        raise DataError(f"{path}: file is empty")


def _read_table(path: Path, reader: dict) -> tuple[pd.DataFrame, int]:
    from .preflight import scan_text

    _check_file(path)
    scan_text(path, reader.get("max_mb", 1000))  # before pandas holds any of it
    delim = reader.get("delimiter", ",")
    header = reader.get("header", True)
    skip, after = int(reader.get("skip_rows", 0)), int(reader.get("skip_rows_after_header", 0))
    try:
        df = pd.read_csv(path, sep=r"\s+" if delim == "whitespace" else delim,
                         header=0 if header else None, compression="infer",
                         skip_blank_lines=True, comment=reader.get("comment"),
                         # ', ' separators: the spaces belong to no column name or value
                         skipinitialspace=delim != "whitespace",
                         decimal=reader.get("decimal", "."),
                         skiprows=list(range(skip)) + list(range(skip + 1, skip + 1 + after)))
    except pd.errors.EmptyDataError:
        raise DataError(f"{path}: file is empty") from None
    except (zlib.error, EOFError, gzip.BadGzipFile) as e:
        raise DataError(f"{path}: damaged or truncated compressed file ({shorten(e, 100)})") from None
    except UnicodeDecodeError:
        raise DataError(f"{path}: {_not_utf8(path)}") from None
    except (ValueError, OSError) as e:  # pandas' ParserError is a ValueError
        first = str(e).strip().splitlines()[-1] if str(e).strip() else type(e).__name__
        raise DataError(f"{path}: cannot parse as delimited text ({shorten(first, 100)})") from None
    if len(df) == 0:
        raise DataError(f"{path}: no data rows (header only)")
    if header and not isinstance(df.index, pd.RangeIndex):
        # pandas turns the extra leading fields of rows longer than the header into an index
        raise DataError(f"{path}: line {2 + skip + after}: "
                        f"{_extra_fields(path, delim, df.shape[1], skip + after)}")
    return df, (2 if header else 1) + skip + after


def _not_utf8(path: Path) -> str:
    """Where a text log stops being UTF-8 (pandas' byte offset is within its own buffer)."""
    with (gzip.open if path.suffix == ".gz" else open)(path, "rb") as f:
        for line_no, raw in enumerate(f, 1):
            try:
                raw.decode("utf-8")
            except UnicodeDecodeError as e:
                byte = raw[e.start]
                latin = " (Windows-1252 or Latin-1 text?)" if byte >= 0x80 else ""
                return (f"line {line_no}, byte {e.start + 1} (0x{byte:02x}): not UTF-8 text{latin}; "
                        "save the file as UTF-8")
    return "not UTF-8 text: save the file as UTF-8"


def _extra_fields(path: Path, delim: str, n_header: int, skip_rows: int = 0) -> str:
    """Why the data rows have more fields than the header, from the first data row."""
    with (gzip.open if path.suffix == ".gz" else open)(path, "rt", errors="replace") as f:
        for _ in range(1 + skip_rows):
            f.readline()
        row = f.readline(10_000).rstrip("\r\n")
    fields = row.split() if delim == "whitespace" else row.split(delim)
    what = f"{len(fields)} fields where the header has {n_header}"
    if delim != "whitespace" and row.endswith(delim):
        return f"{what}: a trailing '{delim}' ends each row (an extra empty column); remove it"
    if delim == "," and re.search(r"\d,\d", row):
        return (f"{what} ({shorten(row, 40)!r}): decimal commas? Write decimal points, or use "
                "another delimiter (e.g. ';') with reader decimal: ','")
    return f"{what} ({shorten(row, 40)!r}): name every column in the header"


def _drop_cut_last_row(df: pd.DataFrame, columns, path, first_line: int) -> pd.DataFrame:
    """Drop a last row that a logger killed mid-write (or an interrupted copy) left cut short.

    The last row is cut when one of its used cells is missing or not a number, its time
    step is far from the preceding ones, or a value lies far outside the preceding
    samples (40.123 cut to 4). Only the last row: damage elsewhere stays an error.
    """
    if len(df) < 10:
        return df
    for series, role in columns:
        tail = pd.to_numeric(series.iloc[-101:], errors="coerce").to_numpy(dtype=float)
        x, prev = tail[-1], tail[:-1]
        if not np.isfinite(prev).all():
            continue  # damage before the last row: reported by _numeric
        why = None
        if not np.isfinite(x):
            why = f"its {role} cell is {shorten(series.iloc[-1], 20)!r}"
        elif role == "time":
            step, usual = x - prev[-1], np.median(np.diff(prev))
            if usual > 0 and not 0.5 * usual < step < 1.5 * usual:
                why = f"time step {step:.4g} where the others are {usual:.4g}"
        elif _far_outside(x, prev):
            why = f"{role} {x:.6g} far outside the preceding samples ({prev.min():.6g} to {prev.max():.6g})"
        if why:
            line = first_line + len(df) - 1
            logging.getLogger(__name__).warning("%s: line %d: last row looks cut mid-write (%s); "
                                                "dropped", path, line, why)
            return df.iloc[:-1]
    return df


def _far_outside(x: float, prev: np.ndarray) -> bool:
    noise = np.sqrt(2.0) * white_noise_sd(prev)  # of a sample-to-sample step
    band = max(prev.max() - prev.min(), 0.05 * abs(np.median(prev)))
    return abs(x - prev[-1]) > 20 * noise and not prev.min() - band <= x <= prev.max() + band


def _pick(df: pd.DataFrame, spec, role: str, path, header: bool) -> pd.Series:
    if isinstance(spec, int) or (isinstance(spec, str) and spec.isdigit() and not header):
        idx = int(spec)
        if not 0 <= idx < df.shape[1]:
            raise DataError(f"{path}: {role} column index {idx} out of range "
                            f"(file has {df.shape[1]} columns)")
        return df.iloc[:, idx]
    if spec not in df.columns:
        names = ", ".join(shorten(c, 30) for c in map(str, df.columns[:12]))
        more = f" and {df.shape[1] - 12} more" if df.shape[1] > 12 else ""
        sep = next((d for d in (";", "\t", ",", "|") if df.shape[1] == 1 and d in str(df.columns[0])), None)
        hint = f"; the header looks delimited by {sep!r}: set the delimiter" if sep else ""
        raise DataError(f"{path}: no {role} column {shorten(spec, 40)!r} (columns: {names}{more}){hint}")
    return df[spec]


def _read_rosbag(path: Path, topic: str | None, axes: list[str], accel_axes: list[str],
                 temperature_topic: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Header stamps (s, from the first) and angular_velocity.<axis> (rad/s, a column per
    axis), then linear_acceleration.<axis> (m/s^2) of ``accel_axes``, of Imu messages, in one
    pass; with ``temperature_topic`` a last column, its sensor_msgs/Temperature messages'
    temperature linearly interpolated at the Imu stamps (held at the first and last reading
    outside them)."""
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
            temp_conns = [c for c in bag.connections if c.topic == temperature_topic]
            if temperature_topic is not None and not temp_conns:
                topics = ", ".join(sorted({c.topic for c in bag.connections}))
                raise DataError(f"{path}: no temperature topic '{temperature_topic}' (topics: {topics})")
            if temp_conns and not temp_conns[0].msgtype.endswith("Temperature"):
                raise DataError(f"{path}: topic '{temperature_topic}' has type {temp_conns[0].msgtype}, "
                                "not sensor_msgs/Temperature")
            stamps, rates, temp_stamps, temps = [], [], [], []
            for conn, _, raw in bag.messages(connections=conns + temp_conns):
                msg = bag.deserialize(raw, conn.msgtype)
                ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
                if conn.topic == temperature_topic:
                    temp_stamps.append(ns)
                    temps.append(msg.temperature)
                    continue
                stamps.append(ns)
                rates.append([getattr(msg.angular_velocity, a) for a in axes]
                             + [getattr(msg.linear_acceleration, a) for a in accel_axes])
    except DataError:
        raise
    except Exception as e:  # rosbags raises several types for unreadable bags
        raise DataError(f"{path}: cannot read as a ROS bag ({type(e).__name__}: {shorten(e, 100)})") from None
    if not stamps:
        raise DataError(f"{path}: topic '{topic}' has no messages")
    ns = np.asarray(stamps, dtype=np.int64)
    width = len(axes) + len(accel_axes)
    values = np.asarray(rates, dtype=float).reshape(len(rates), width)
    if temperature_topic is not None:
        if len(temps) < 2:
            raise DataError(f"{path}: temperature topic '{temperature_topic}' has {len(temps)} message(s): "
                            "at least 2 are needed to interpolate it onto the Imu stamps")
        order = np.argsort(temp_stamps, kind="stable")
        t_ns = np.asarray(temp_stamps, dtype=np.int64)[order]
        values = np.column_stack([values, np.interp((ns - ns[0]).astype(float),
                                                    (t_ns - ns[0]).astype(float),
                                                    np.asarray(temps, dtype=float)[order])])
    return (ns - ns[0]).astype(float) * 1e-9, values


def _numeric(s: pd.Series, path, role: str, first_line: int) -> np.ndarray:
    v = pd.to_numeric(s, errors="coerce").to_numpy(dtype=float)
    bad = np.flatnonzero(~np.isfinite(v))
    if bad.size:
        i = bad[0]
        raw = s.iloc[i]
        cell = shorten(raw, 40)
        if pd.isna(raw):
            what = "missing value"
        elif _is_float(raw):
            what = f"non-finite value '{cell}'"
        elif re.fullmatch(r"\s*[-+]?\d*,\d+\s*", str(raw)):
            what = f"decimal comma in '{cell}' (write decimal points, or set reader decimal: ',')"
        else:
            what = f"non-numeric value '{cell}'"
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
        zeros = int(np.count_nonzero(dt == 0))
        if zeros > 0.25 * dt.size:  # e.g. ns stamps written as %.6e: 7 digits of 19
            raise DataError(f"{path}: line {i + first_line}: duplicate timestamp, and {zeros} of "
                            f"{dt.size} time steps are 0: the timestamps lost precision (written "
                            "with too few digits, e.g. as %.6e?); write them as integers")
        raise DataError(f"{path}: line {i + first_line}: {kind} timestamp")
    usual = float(np.median(dt)) if dt.size else nominal
    if abs(usual - nominal) > tol * nominal:
        raise DataError(f"{path}: time steps are {usual:.6g} s ({1 / usual:.6g} Hz) but the sample "
                        f"rate is {fs_hz:g} Hz: check the sample rate and the time tick "
                        "(time_tick_s / --time-tick)")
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


def column_spec(text: str | None):
    """A column given on the command line: digits are a 0-based index, anything else a name."""
    return int(text) if text is not None and text.isdigit() else text
