"""What a dataset manifest lists (its logs) and the checks its JSON schema cannot express."""

from __future__ import annotations

import os
import re

import numpy as np

from gyroakf.common.errors import DataError, short_repr, shorten
from gyroakf.common.units import RPS_PER_DPS, SQRT_S_PER_SQRT_H

from .quality import white_noise_sd


def check_manifest(m: dict, source: str) -> None:
    """Semantic checks the JSON schema cannot express (the schema runs first)."""
    seen = {}
    for log in m.get("constant_rate_logs", []):
        r = float(log["rate_dps"])
        if r in seen:
            raise DataError(f"{source}: rate {r:g} deg/s is listed twice in constant_rate_logs;"
                            " put several files of one rate under one entry's 'files'")
        seen[r] = True
    if not seen and not m.get("changing_rate_logs") and not m.get("long_logs"):
        raise DataError(f"{source}: no logs: list constant_rate_logs, changing_rate_logs (with a "
                        "reference) or long_logs")
    for log in log_table(m):
        a, b = log["t_start_s"], log["t_end_s"]
        if a is not None and b is not None and b <= a:
            raise DataError(f"{source}: {log['file']}: t_end_s = {b:g} is not after "
                            f"t_start_s = {a:g}")
    want = m.get("experiments", {}).get("constant_rate_dps")
    if want is not None and float(want) not in seen:
        raise DataError(f"{source}: experiments.constant_rate_dps = {want:g} deg/s, but no "
                        f"constant-rate log has that rate (rates: {', '.join(f'{r:g}' for r in seen)})")
    for kind in ("constant_rate_logs", "changing_rate_logs", "long_logs"):
        check_one_place(list_files(m, kind), source, os.path.normpath)
    if "simulate" in m:
        for where, f, _ in list_files(m):
            if not re.fullmatch(r"[^/]+\.csv", f):
                raise DataError(f"{source}: {where}: {short_repr(f)}: a simulated dataset's logs are "
                                "written as CSV files in results/<dataset>/raw: name them <name>.csv")
    reader = m.get("reader", {})
    if reader.get("skip_rows_after_header") and not reader.get("header", True):
        raise DataError(f"{source}: reader.skip_rows_after_header needs a header (header: true); "
                        "without one, skip_rows drops the lines at the top")
    if reader.get("format", "delimited") == "delimited" and "gyro_column" not in reader:
        raise DataError(f"{source}: reader.gyro_column is required for delimited files")
    if reader.get("format") == "rosbag" and "topic" not in reader:
        raise DataError(f"{source}: reader.topic is required for ROS bags")
    axes = m.get("axes", [m.get("axis", "z")])
    if m.get("axis", "z") not in axes:
        raise DataError(f"{source}: axis {m.get('axis', 'z')} is not listed in axes ({', '.join(axes)})")
    cols = reader.get("gyro_column", 0)
    _check_distinct_columns(m, reader, source)
    n_cols = len(cols) if isinstance(cols, list) else 1
    if reader.get("format", "delimited") in ("delimited", "npy") and n_cols != len(axes):
        raise DataError(f"{source}: reader.gyro_column names {n_cols} column(s) for {len(axes)} "
                        f"axis/axes ({', '.join(axes)}): one column per axis")


def _check_distinct_columns(m: dict, reader: dict, source: str) -> None:
    """Time, gyro and reference are different columns: one read twice would filter the
    time stamps, or calibrate the gyro against itself (scale 1, no noise)."""
    if reader.get("format", "delimited") != "delimited":
        return
    gyro = reader.get("gyro_column")
    roles = [(f"reader.gyro_column[{i}]", c) for i, c in enumerate(gyro)] if isinstance(gyro, list) \
        else [("reader.gyro_column", gyro)]
    if reader.get("time_column") is not None:
        roles.append(("reader.time_column", reader["time_column"]))
    for k, entry in enumerate(m.get("changing_rate_logs", [])):
        ref = entry.get("reference_column")
        clash = next((key for key, c in roles if ref is not None and c == ref), None)
        if clash:
            raise DataError(f"{source}: changing_rate_logs[{k}].reference_column is the column "
                            f"{short_repr(ref)} of {clash}: the reference must be a column of its own")
    seen = {}
    for key, c in roles:
        if c in seen:
            raise DataError(f"{source}: {key} is the column {short_repr(c)} of {seen[c]}: time and "
                            "each gyro axis need a column of their own")
        seen[c] = key


def list_files(m: dict, kind: str | None = None) -> list[tuple[str, str, tuple]]:
    """(key path with its rate, file, time window) of every log listed under ``kind``
    (default: all); the window is (t_start_s, t_end_s), None where open."""
    out = []
    constant = m.get("constant_rate_logs", []) if kind in (None, "constant_rate_logs") else []
    for k, entry in enumerate(constant):
        for j, f in enumerate(entry["files"]):
            f = f if isinstance(f, dict) else {"file": f}
            out.append((f"constant_rate_logs[{k}].files[{j}] ({entry['rate_dps']:g} deg/s)",
                        f["file"], tuple(_window(f).values())))
    for key in ("changing_rate_logs", "long_logs"):
        if kind in (None, key):
            out += [(f"{key}[{k}].file", e["file"], tuple(_window(e).values()))
                    for k, e in enumerate(m.get(key, []))]
    return out


def check_one_place(entries, source: str, identity) -> None:
    """One file, one place in a list: the same log twice would count its samples twice
    (Table 1's n, the variance model's weights). ``identity(file)`` says when two are one;
    segments of one file (different time windows) are different logs."""
    seen = {}
    for where, f, window in entries:
        key = (identity(f), window)
        if key in seen:
            first, name = seen[key]
            raise DataError(f"{source}: {shorten(f, 60)} at {where} is the file "
                            f"{shorten(name, 60)} already listed at {first}: one file, one place")
        seen[key] = (where, f)


def log_table(m: dict) -> list[dict]:
    """Every log of a manifest as {id, kind, file, rate_dps, t_start_s, t_end_s} with a stable,
    readable id. A constant-rate file given as {file, t_start_s, t_end_s} is a segment of a
    longer log; several segments may come from one file."""
    logs = []
    for entry in m.get("constant_rate_logs", []):
        r = float(entry["rate_dps"])
        for k, f in enumerate(entry["files"]):
            f = f if isinstance(f, dict) else {"file": f}
            logs.append({"id": f"const_{_rate_tag(r)}_{k}", "kind": "constant", "file": f["file"],
                         "rate_dps": r, **_window(f)})
    for k, entry in enumerate(m.get("changing_rate_logs", [])):
        logs.append({"id": f"changing_{k}", "kind": "changing", "file": entry["file"],
                     "rate_dps": None, **_window(entry)})
    for k, entry in enumerate(m.get("long_logs", [])):
        logs.append({"id": f"long_{k}", "kind": "long", "file": entry["file"],
                     "rate_dps": float(entry["rate_dps"]), **_window(entry)})
    return logs


def imu_log(logs: list[dict]) -> dict | None:
    """The log the IMU stage characterises, and the gmwm model source is fitted on, among
    :func:`log_table`'s: the first long log, else the constant-rate log nearest 0 deg/s (the
    first listed among equals: a rate table's noise at a constant rate is the sensor's noise
    there); None for a rig with motion runs only."""
    longs = [log for log in logs if log["kind"] == "long"]
    if longs:
        return longs[0]
    const = [log for log in logs if log["kind"] == "constant"]
    return min(const, key=lambda log: abs(log["rate_dps"])) if const else None


def imu_logs(logs: list[dict]) -> list[dict]:
    """The records the IMU stage characterises as one sensor's, among :func:`log_table`'s:
    every long log at the commanded rate of the first (nights of static logs of one IMU,
    one model pooled over them; a long log at another rate is another condition), else
    :func:`imu_log`'s one log; empty for a rig with motion runs only."""
    first = imu_log(logs)
    if first is None or first["kind"] != "long":
        return [first] if first else []
    return [log for log in logs if log["kind"] == "long" and log["rate_dps"] == first["rate_dps"]]


def _window(entry: dict) -> dict:
    return {"t_start_s": entry.get("t_start_s"), "t_end_s": entry.get("t_end_s")}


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


# Angle random walk of MEMS gyros, deg/sqrt(h): about 0.02 (best tactical-grade parts) to
# 15 (the noisiest consumer parts). rad/s data read as deg/s are 57x below, deg/s data read
# as rad/s 57x above, so a unit mix-up leaves the range even when the mean rate cannot tell.
MEMS_ARW_DPSH = (0.02, 15.0)


def noise_level_warning(path, rate_dps: np.ndarray, fs_hz: float, unit: str) -> str | None:
    """A warning when the log's white-noise level is outside what MEMS gyros show.

    sigma per sample from :func:`quality.white_noise_sd`; ARW = sigma / sqrt(fs) * 60 deg/sqrt(h).
    """
    if np.size(rate_dps) < 3:
        return None
    sigma = white_noise_sd(rate_dps)
    if not sigma > 0:
        return None
    arw = sigma / np.sqrt(fs_hz) * SQRT_S_PER_SQRT_H
    lo, hi = MEMS_ARW_DPSH
    if lo <= arw <= hi:
        return None
    other = arw * RPS_PER_DPS if unit == "rps" else arw / RPS_PER_DPS
    hint = (f"read as {'deg/s' if unit == 'rps' else 'rad/s'} it would be {other:.3g}: is "
            f"gyro_unit '{unit}' right?" if lo <= other <= hi else
            "check gyro_unit, sample_rate_hz and the gyro column")
    return (f"{path}: white noise {sigma:.3g} deg/s per sample at {fs_hz:g} Hz (angle random walk "
            f"{arw:.3g} deg/sqrt(h)) is {'above' if arw > hi else 'below'} the range of MEMS gyros "
            f"({lo:g} to {hi:g} deg/sqrt(h)); {hint}")


def table2_rate(rates_dps: list[float], want_dps: float) -> dict:
    """The constant rate of Table 2: ``want_dps`` when a log has it, else the nearest rate
    available (the larger on a tie), with a note; None without constant-rate logs.
    Returns {rate_dps, note}."""
    if not rates_dps:
        return {"rate_dps": None, "note": "no constant-rate log: Table 2 not available"}
    rates = sorted(set(map(float, rates_dps)))
    if any(np.isclose(r, want_dps) for r in rates):
        return {"rate_dps": float(want_dps), "note": ""}
    best = min(rates, key=lambda r: (abs(r - want_dps), -r))
    return {"rate_dps": best, "note": f"no constant-rate log at {want_dps:g} deg/s: the nearest rate, "
                                      f"{best:g} deg/s, stands in for Table 2"}
