"""How long to record, from a short log: for each axis the record length at which its
noise density N, bias instability B and random walk K (Kalibr's two keys among them) are read
to a stated precision (:mod:`gyroakf.noise.record_plan`), planned from the terms the log
shows.

:func:`plan_table` is the one function the ``characterize`` command calls
(``record_plan.csv``); :func:`plan_lines` turns it into sentences a user can act on.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from gyroakf.common.units import S_PER_H
from gyroakf.noise import kalibr, record_plan, sensors

if TYPE_CHECKING:
    import pandas as pd

NAMES = {"N": "noise density (N)", "B": "bias instability (B)", "K": "random walk (K)"}
KALIBR_KEY = {"N": "noise_density", "B": "", "K": "random_walk"}


def model_terms(result: dict, sensor: str) -> tuple[dict, dict]:
    """The terms to plan from, in the gyro's units (:data:`gyroakf.noise.ieee952.UNITS`, which
    :mod:`gyroakf.noise.record_plan` works in) and how each was found: the joint fit's N, B, K;
    where the fit finds none (0), the largest value the ADEV allows (K: :func:`kalibr.upper_bound`;
    B: the ADEV minimum over 0.664, the reading's upper bound), so that the plan is for the
    largest term the log cannot rule out."""
    out, how = {}, {}
    for t in "NBK":
        v = result["fit"][t]["value"]
        how[t] = "fit"
        if not v > 0:
            v = result["ieee952"]["B"]["value"] if t == "B" else kalibr.upper_bound(result, t, sensor)
            how[t] = "upper bound"
        out[t] = v / sensors.FACTOR[sensor][t] * sensors.FACTOR["gyro"][t]
    return out, how


def plan_table(results: dict, fs_hz: float, precision: float = 0.1,
               max_tau_fraction: float = 0.1) -> pd.DataFrame:
    """The record plan of every axis, ``results`` {(sensor, axis): ``characterize.series_noise``
    result in the sensor's units}: a row per axis and term (N, B, K) with sensor, axis, term,
    kalibr_key, value, lo, hi, unit (the value reported now: Kalibr's pick for N and K,
    :func:`kalibr.pick_term`; the IEEE 952 reading for B), status (read, fit or upper_bound),
    planned_from (fit or upper bound: :func:`model_terms`), tau_s (where the term is read),
    share (its share of the AVAR there), edf_needed, record_now_s, record_needed_s,
    record_needed_h, precision, resolved_now (read or fitted, and the record at least as long
    as needed)."""
    import pandas as pd

    rows = []
    for (sensor, axis), r in results.items():
        terms, how = model_terms(r, sensor)
        now_s = r["n"] / fs_hz
        prefix = "gyroscope" if sensor == "gyro" else "accelerometer"
        for t in "NBK":
            p = record_plan.plan_term(terms, t, fs_hz, precision, max_tau_fraction)
            if t == "B":
                method, v = ("ieee952" if r["ieee952"]["B"]["status"] == "read" else "upper_bound",
                             r["ieee952"]["B"])
            else:
                method, v = kalibr.pick_term(r, t, sensor)
            rows.append({"sensor": sensor, "axis": axis, "term": t,
                         "kalibr_key": f"{prefix}_{KALIBR_KEY[t]}" if KALIBR_KEY[t] else "",
                         "value": v["value"], "lo": v["lo"], "hi": v["hi"],
                         "unit": sensors.UNITS[sensor][t], "status": method, "planned_from": how[t],
                         "tau_s": p["tau_s"], "share": p["share"], "edf_needed": p["edf"],
                         "record_now_s": now_s, "record_needed_s": p["record_s"],
                         "record_needed_h": p["record_s"] / S_PER_H, "precision": precision,
                         "resolved_now": bool(method != "upper_bound" and now_s >= p["record_s"])})
    return pd.DataFrame(rows)


def plan_lines(table: pd.DataFrame, every: bool = False) -> list[str]:
    """Sentences of a :func:`plan_table`: one per term not resolved now (``every``: per term),
    and the record that resolves every term of the table."""
    out = []
    for _, r in table.iterrows():
        if r["resolved_now"] and not every:
            continue
        who = f"{'gyro' if r['sensor'] == 'gyro' else 'accelerometer'} axis {r['axis']}"
        need = _duration(r["record_needed_s"])
        tail = (f"; the value now, {r['value']:.3g} {r['unit']}, is an upper bound, and the plan is for a "
                "term that large (a smaller one needs longer)" if r["planned_from"] == "upper bound" else "")
        if r["resolved_now"]:
            out.append(f"{who}: {NAMES[r['term']]} is read to +-{r['precision']:.0%} by this record "
                       f"({_duration(r['record_now_s'])}; {need} needed, at tau = {r['tau_s']:.3g} s)")
        else:
            out.append(f"record at least {need} to read the {NAMES[r['term']]} of {who} to "
                       f"+-{r['precision']:.0%} (at tau = {r['tau_s']:.3g} s; the record is "
                       f"{_duration(r['record_now_s'])}){tail}")
    longest = table["record_needed_s"].max()
    if np.isfinite(longest):
        out.append(f"a record of {_duration(longest)} reads every term above to "
                   f"+-{table['precision'].iloc[0]:.0%}")
    return out


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.3g} s"
    if seconds < 2 * S_PER_H:
        return f"{seconds / 60:.3g} min"
    return f"{seconds / S_PER_H:.3g} h"
