"""The dynamic Allan deviation of each axis of a static log and its stationarity verdict
(:mod:`gyroakf.noise.dynamic_allan`), as ``gyroakf characterize`` and the IMU stage write them:
``dynamic_allan.csv``, ``stationarity.csv``, the heat map, and the warning that the noise
terms were read from a non-stationary record, naming its stationary part.

:func:`series_dynamic` is the one function per axis (CLI, pipeline script and tests call it).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from gyroakf.common import schemas
from gyroakf.common.units import DPH_PER_DPS
from gyroakf.noise import dynamic_allan, records

if TYPE_CHECKING:
    import pandas as pd

DEFAULTS = schemas.defaults("dynamic_allan")  # the config's dynamic_allan: keys


def series_dynamic(y_dps: np.ndarray | list, fs_hz: float, cfg: dict | None = None) -> dict:
    """Dynamic ADEV (:func:`dynamic_allan.dynamic_adev`) and stationarity verdict
    (:func:`dynamic_allan.stationarity`) of rate samples, with the config's ``dynamic_allan``
    keys: {"dynamic": ..., "stationarity": ..., "duration_s": ...}; {"skipped": why} when the
    record is too short for its windows (the axis then gets no rows and a warning). Of a list
    of several records of one sensor, each record's own: {"records": [result of each]} (the
    noise of one record in time; a list of one is that record).

    Examples
    --------
    >>> import numpy as np
    >>> y = 0.1 * np.random.default_rng(0).standard_normal(40_000)
    >>> series_dynamic(y, 100.0)["stationarity"]["verdict"]
    'stationary'
    """
    cfg = {**DEFAULTS, **(cfg or {})}
    ys = records.as_records(y_dps)
    if len(ys) > 1:  # records of one sensor: each its own time line
        return {"records": [series_dynamic(r, fs_hz, cfg) for r in ys]}
    y = ys[0]
    try:
        d = dynamic_allan.dynamic_adev(y, fs_hz, cfg["windows"], cfg["overlap"])
        s = dynamic_allan.stationarity(d, cfg["level"], cfg["min_edf"], cfg["min_change"])
    except ValueError as e:
        return {"skipped": f"no dynamic Allan deviation or stationarity test ({e})"}
    return {"dynamic": d, "stationarity": s, "duration_s": y.size / fs_hz}


def by_record(dyn: dict, names: list[str] | None = None) -> dict:
    """{axis: :func:`series_dynamic`} with several records' axes ({"records": [...]}) spread to
    {(axis, record name): result}, ``names`` the records' (default 1, 2, ...); without
    several records as given."""
    if not any("records" in r for r in dyn.values()):
        return dyn
    out = {}
    for axis, r in dyn.items():
        rs = r.get("records", [r])
        out |= {(axis, str(name)): x for name, x in zip(names or range(1, len(rs) + 1), rs, strict=True)}
    return out


def tested(dyn: dict) -> dict:
    """The axes of {axis: :func:`series_dynamic`} (or {(axis, record): ...}, :func:`by_record`)
    that were long enough to be tested."""
    return {key: r for key, r in dyn.items() if "skipped" not in r}


TABLE_COLUMNS = ("axis", "window_start_s", "window_end_s", "tau_s", "adev", "lo", "hi")


def _labels(key) -> dict:
    """The label columns of a key of :func:`by_record`: axis, and record when there are several."""
    return {"axis": key[0], "record": key[1]} if isinstance(key, tuple) else {"axis": key}


def _label_columns(dyn: dict) -> list[str]:
    return ["axis", "record"] if any(isinstance(k, tuple) for k in dyn) else ["axis"]


def dynamic_table(dyn: dict) -> pd.DataFrame:
    """Per axis (and record, :func:`by_record`), window and tau: axis, [record,]
    window_start_s, window_end_s, tau_s, adev, lo, hi (the window's ADEV and its EDF interval,
    deg/h)."""
    import pandas as pd

    frames = [pd.DataFrame(columns=[*_label_columns(dyn), *TABLE_COLUMNS[1:]])]
    for key, r in tested(dyn).items():
        d = r["dynamic"]
        n_win, n_tau = d["adev_dps"].shape
        frames.append(pd.DataFrame({
            **_labels(key), "window_start_s": np.repeat(d["window_start_s"], n_tau),
            "window_end_s": np.repeat(d["window_end_s"], n_tau), "tau_s": np.tile(d["tau_s"], n_win),
            **{k: d[f"{k}_dps"].ravel() * DPH_PER_DPS for k in ("adev", "lo", "hi")}}))
    return pd.concat(frames, ignore_index=True) if len(frames) > 1 else frames[0]


STATIONARITY_COLUMNS = ("verdict", "change_s", "statistic", "p_value", "level", "tau_s", "avar_ratio",
                        "stationary_from_s", "stationary_to_s")


def stationarity_table(dyn: dict) -> pd.DataFrame:
    """One row per axis (and record, :func:`by_record`): axis, [record,] verdict, change_s,
    statistic (the CUSUM), p_value, level, tau_s (the tau of the statistic), avar_ratio (Allan
    variance after / before change_s), stationary_from_s, stationary_to_s."""
    import pandas as pd

    return pd.DataFrame([{**_labels(key), **{k: r["stationarity"][k] for k in STATIONARITY_COLUMNS}}
                         for key, r in tested(dyn).items()],
                        columns=[*_label_columns(dyn), *STATIONARITY_COLUMNS])


def stationary_part(r: dict) -> str:
    """The stationary part of a :func:`series_dynamic` result in words: "from 812 s to the end",
    "from the start to 2400 s", or that no run of windows is stationary."""
    s, d = r["stationarity"], r["dynamic"]
    lo, hi = s["stationary_from_s"], s["stationary_to_s"]
    if not np.isfinite(lo):
        return f"no run of {s['min_windows']} or more of its windows is stationary"
    last = d["window_end_s"][d["disjoint"]][-1]  # the tail shorter than a window is in no test window
    start = "the start" if lo == 0 else f"{lo:.6g} s"
    end = f"the end ({r['duration_s']:.6g} s)" if hi >= last else f"{hi:.6g} s"
    return f"the part from {start} to {end} is stationary"


def notes(r: dict, names: list[str] | None = None) -> list[str]:
    """The warning of a non-stationary :func:`series_dynamic` result: the noise terms describe no
    part of the record, where its noise changes and by how much, and which part is stationary;
    or why an axis was not tested; else none. Of several records, each one's, named by
    ``names`` (default 1, 2, ...)."""
    if "records" in r:
        return [f"record {name}: {note}" for (_, name), x in by_record({"": r}, names).items()
                for note in notes(x)]
    if "skipped" in r:
        return [r["skipped"]]
    s = r["stationarity"]
    if s["verdict"] == "stationary":
        return []
    return [f"the noise terms are read from a non-stationary record: the Allan variance at tau "
            f"{s['tau_s']:.3g} s changes x{s['avar_ratio']:.3g} at {s['change_s']:.6g} s (CUSUM "
            f"{s['statistic']:.3g}, p = {s['p_value']:.2g} < {s['level']:g}; dynamic_allan.csv); "
            f"{stationary_part(r)}: characterise that part alone"]


def outputs(dyn: dict, sensor: str = "", names: list[str] | None = None) -> dict:
    """The files of the dynamic Allan step, by name: dynamic_allan.csv, stationarity.csv and
    the heat map dynamic_allan.png (:func:`plotting.dynamic_allan`); several records' each
    record's (:func:`by_record`, ``names`` theirs), with a record column."""
    from . import plotting

    dyn = by_record(dyn, names)
    title = f"Dynamic Allan deviation{f', {sensor}' if sensor else ''}: each window's ADEV over the record's"
    return {"dynamic_allan.csv": dynamic_table(dyn), "stationarity.csv": stationarity_table(dyn),
            "dynamic_allan.png": plotting.dynamic_allan(dyn, title)}
