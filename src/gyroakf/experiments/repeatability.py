"""The turn-on bias repeatability of several records of one sensor (nights of static logs):
each record's mean against what the in-run noise alone gives it, as a table and a sentence.

The in-run noise is the GMWM model pooled over the records (:func:`gyroakf.experiments.
characterize.series_gmwm` of a list), each process started at turn-on as
:func:`gyroakf.noise.gmwm.simulate` starts it (:func:`gyroakf.noise.records.mean_variance`);
the statistic is :func:`gyroakf.noise.records.bias_repeatability`. A gyro's mean holds the
Earth's rate along its axis and an accelerometer's the gravity along it, so a sensor set down
again in another attitude moves them: the table's spread is the sensor's only where it was
not moved between the records.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from gyroakf.noise import gmwm, records, sensors

if TYPE_CHECKING:
    import pandas as pd

COLUMNS = ["sensor", "axis", "record", "records", "mean", "in_run_sd", "drift_in_mean", "sd", "statistic",
           "dof", "p_value", "repeatability", "lo", "hi", "unit"]
ALL = "all records"  # the summary row's record: not a file name
LEVEL = 0.01  # Cochran's test's, as the records' agreement test's (characterize.records_notes)


def bias_rows(records_y: list, g: dict, fs_hz: float, names: list[str], sensor: str) -> list[dict]:
    """``bias_repeatability.csv``'s rows of one sensor axis: each record's mean m_i and
    in_run_sd = sqrt(v_i), v_i the variance of a mean of its n_i samples under the pooled
    model ``g`` (:func:`gyroakf.noise.records.mean_variance`), and drift_in_mean = omega (n_i - 1)
    / 2 where the model has a drift (DR): mean_variance takes that ramp as the same in every
    record, and were its slope to differ between turn-ons, up to that much of the mean would
    be it (the fit gives omega no sign). Then a row :data:`ALL` with
    :func:`gyroakf.noise.records.bias_repeatability` of (m_i, v_i). Gyro in deg/h,
    accelerometer in m/s^2."""
    to_unit, unit = sensors.FACTOR[sensor]["B"], sensors.UNITS[sensor]["B"]  # a bias's, as B's
    ys = records.as_records(records_y)
    processes = gmwm.natural(g["fit"]["model"], g["fit"]["x"], fs_hz)
    means_u = np.array([np.mean(y) for y in ys]) * to_unit
    var_u2 = np.array([records.mean_variance(processes, y.size, fs_hz) for y in ys]) * to_unit**2
    omega = next((v for p, _, v in processes if p == "DR"), np.nan)
    rows = [{"record": str(name), "mean": m, "in_run_sd": float(np.sqrt(v)),
             "drift_in_mean": omega * (y.size - 1) / 2.0 * to_unit, "unit": unit}
            for name, m, v, y in zip(names, means_u, var_u2, ys, strict=True)]
    return rows + [{"record": ALL, **records.bias_repeatability(means_u, var_u2), "unit": unit}]


def bias_notes(table: pd.DataFrame, level: float = LEVEL, stationarity: pd.DataFrame | None = None,
               file: str = "bias_repeatability.csv") -> list[str]:
    """A sentence per sensor axis of the bias table (:func:`bias_rows`' rows of every axis):
    the repeatability with its 95 % interval, Cochran's test at ``level`` of the means' spread
    against the in-run noise's, and both spreads; with the records' ``stationarity`` table
    (the dynamic Allan deviation's, a record column), the gyro records found non-stationary,
    whose means hold the warm-up or change that made them so. ``file``: the table's name where
    the sentence is read."""
    moved = {}
    if stationarity is not None and "record" in stationarity:
        for row in stationarity[stationarity.verdict == "non-stationary"].itertuples():
            moved.setdefault(("gyro", row.axis), []).append(f"{row.record} (changes at {row.change_s:.6g} s)")
    out = []
    for r in table[table.record == ALL].itertuples():
        own = table[(table.sensor == r.sensor) & (table.axis == r.axis) & (table.record != ALL)]
        name = sensors.AXIS_NAME[r.sensor]
        test = f"Cochran's Q = {r.statistic:.3g} on {int(r.dof)} dof, p = {r.p_value:.2g}"
        verdict = (f"the means spread beyond the in-run noise ({test})" if r.p_value < level else
                   f"no spread beyond the in-run noise is detected at {level:g} ({test})")
        interval = (f"95 % interval [{r.lo:.3g}, {r.hi:.3g}]" if np.isfinite(r.hi) else
                    "no interval: the means lie closer together than the in-run noise predicts")
        lo, hi = (f"{v:.3g}" for v in (own.in_run_sd.min(), own.in_run_sd.max()))
        in_run = lo if lo == hi else f"{lo} to {hi}"
        clauses = [f"{name} {r.axis}: turn-on bias repeatability {r.repeatability:.3g} {r.unit}, {interval}, "
                   f"over {int(r.records)} records", verdict,
                   f"the means' SD {r.sd:.3g} {r.unit}, the in-run noise's {in_run} {r.unit} "
                   f"({file})"]
        if (key := (r.sensor, r.axis)) in moved:
            clauses.append(f"not stationary, so their means hold the change: {', '.join(moved[key])}")
        if own.drift_in_mean.notna().any():
            clauses.append(f"the model's drift, taken as one ramp in every record, is up to "
                           f"{own.drift_in_mean.max():.3g} {r.unit} of a mean")
        out.append("; ".join(clauses))
    return out
