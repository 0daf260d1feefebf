"""What a dataset manifest lists (its logs) and the checks its JSON schema cannot express."""

from __future__ import annotations

from .io import DataError
from .units import RPS_PER_DPS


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
