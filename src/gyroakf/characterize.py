"""Noise characterisation of a static (or constant-rate) log, one or three axes, as
allan_variance_ros / imu_utils do it: overlapping ADEV with EDF intervals, the IEEE 952
graphical reading, the joint fit with bootstrap intervals, and Kalibr's numbers.

:func:`series_noise` is the Allan stage's one function (pipeline rule, ``characterize``
CLI, notebooks and tests call it); :func:`characterize` runs it per axis.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from . import allan, schemas
from .units import DPH_PER_DPS, FLICKER_ADEV

if TYPE_CHECKING:  # imported by the tables only: the Monte Carlo jobs write none
    import pandas as pd

ALLAN_DEFAULTS = schemas.defaults("allan")  # the config's allan: keys, for runs without it


def series_noise(y_dps: np.ndarray, fs_hz: float, cfg: dict | None = None) -> dict:
    """ADEV (deg/s, :func:`allan.adev`) of rate samples with the IEEE 952 reading
    (``ieee952``, :func:`allan.noise_terms`) and the joint fit (``fit``,
    :func:`allan.fit_noise_terms`); ``cfg`` holds the config's ``allan`` keys.
    Raises ValueError when the record gives fewer than 3 taus."""
    cfg = {**ALLAN_DEFAULTS, **(cfg or {})}
    y = np.asarray(y_dps, dtype=float)
    taus = allan.log_taus(y.size, fs_hz, cfg["taus_per_decade"], cfg["max_tau_fraction"])
    if taus.size < 3:
        raise ValueError(f"{y.size} samples give {taus.size} Allan taus, at least 3 needed")
    a = allan.adev(y, fs_hz, taus)
    ieee = allan.noise_terms(a, cfg["slope_tolerance"], cfg["min_edf"], min_points=cfg["min_points"])
    fit = allan.fit_noise_terms(a, y.size, fs_hz, allan.fit_terms_for(ieee),
                                cfg["bootstrap_replicas"], cfg["seed"], cfg["min_edf"],
                                domain=cfg["bootstrap_domain"])
    return {**a, "n": y.size, "ieee952": ieee, "fit": fit}


def characterize(rates_dps: dict[str, np.ndarray], fs_hz: float, cfg: dict | None = None) -> dict:
    """:func:`series_noise` of each axis: {axis: result}. ValueError for a constant axis
    (nothing to characterise; an Allan deviation of 0 has no slopes)."""
    for axis, y in rates_dps.items():
        if not np.ptp(y) > 0:
            raise ValueError(f"axis {axis} is constant ({y[0]:g} deg/s in all {y.size} samples): "
                             "no noise to characterise; is the gyro column right?")
    return {axis: series_noise(y, fs_hz, cfg) for axis, y in rates_dps.items()}


def short_record_notes(result: dict, fs_hz: float, cfg: dict | None = None) -> list[str]:
    """Sentences for the terms of Kalibr's imu.yaml (N, K) and B that one :func:`series_noise`
    result does not resolve, with the record each would need: a term is read from
    ``min_points`` taus of its slope, taus run up to ``max_tau_fraction`` of the record, so
    seeing the ADEV floor past the longest tau read, or K's rise past the minimum, takes a
    record of (that tau) x 10^(min_points / taus_per_decade) / max_tau_fraction."""
    cfg = {**ALLAN_DEFAULTS, **(cfg or {})}
    frac, t_s = cfg["max_tau_fraction"], result["n"] / fs_hz
    span = 10 ** (cfg["min_points"] / cfg["taus_per_decade"])  # min_points taus on the log grid
    tau = np.asarray(result["tau_s"])
    i_min = int(np.argmin(result["adev_dps"]))
    out = []
    b = result["ieee952"]["B"]
    if b["status"] == "upper bound":
        if i_min == tau.size - 1:
            why = (f"the ADEV still falls at the longest tau read, {tau[-1]:.3g} s: its floor needs a "
                   f"record of at least {tau[-1] * span / frac:.3g} s")
        else:
            why = "the record shows no flat region of the ADEV that holds its minimum"
        out.append(f"B <= {b['value']:.3g} deg/h is an upper bound ({why}; the record is {t_s:.4g} s)")
    if result["ieee952"]["N"]["status"] == "not resolved":
        out.append(f"N not resolved ({result['ieee952']['N']['points']} tau(s) of slope -1/2: other "
                   "noise dominates the short taus; imu.yaml takes N from the joint fit)")
    if result["ieee952"]["K"]["status"] == "not resolved":
        out.append(f"K not resolved ({result['ieee952']['K']['points']} tau(s) of slope +1/2 past the "
                   f"ADEV minimum at {tau[i_min]:.3g} s): reading it needs a record of at least "
                   f"{tau[i_min] * span / frac:.3g} s (the record is {t_s:.4g} s); imu.yaml takes K "
                   "from the joint fit or its upper bound")
    return out


def _labels(key, by: tuple[str, ...]) -> dict:
    return dict(zip(by, key if isinstance(key, tuple) else (key,), strict=True))


def terms_table(results: dict, by: tuple[str, ...] = ("axis",)) -> pd.DataFrame:
    """Noise terms of every result and method, one row each: the result's labels ``by``
    (its key, or the parts of a tuple key: ("log", "series") in the Allan stage), method,
    term, value, lo, hi, unit (ieee952 rows also points and the tau range read)."""
    rows = [{**_labels(key, by), "method": method, "term": term, **v}
            for key, r in results.items() for method in ("ieee952", "fit")
            for term, v in r[method].items()]
    import pandas as pd

    return pd.DataFrame(rows)


def adev_table(results: dict, by: tuple[str, ...] = ("axis",)) -> pd.DataFrame:
    """The ADEV curves in deg/h with their intervals: the labels ``by`` (as in
    :func:`terms_table`), tau_s, adev_dph, lo_dph, hi_dph, edf."""
    import pandas as pd

    cols = ("adev", "lo", "hi")
    frames = [pd.DataFrame({**_labels(key, by), "tau_s": r["tau_s"],
                            **{f"{k}_dph": np.asarray(r[f"{k}_dps"]) * DPH_PER_DPS for k in cols},
                            "edf": r["edf"]}) for key, r in results.items()]
    return pd.concat(frames, ignore_index=True)


def slope_line(term: dict, name: str, n_points: int = 20) -> tuple[np.ndarray, np.ndarray]:
    """The IEEE 952 fixed-slope line of one read term over the taus it was read on, as
    (tau_s, adev_dph): sigma(tau) = sigma(tau0) (tau / tau0)^slope with sigma(tau0) the
    term's value in deg/s units (B: the flat line at FLICKER_ADEV B). Empty where not read."""
    if not np.isfinite(term["value"]) or not np.isfinite(term.get("tau_lo_s", np.nan)):
        return np.empty(0), np.empty(0)
    tau = np.geomspace(term["tau_lo_s"], max(term["tau_hi_s"], term["tau_lo_s"] * 1.01), n_points)
    if name == "B":
        return tau, np.full(tau.size, term["value"] * FLICKER_ADEV)
    slope, tau0, _, factor, _ = allan.TERMS[name]
    return tau, term["value"] / factor * (tau / tau0) ** slope * DPH_PER_DPS


def outputs(results: dict[str, dict], fs_hz: float, sensor: str = "",
            rostopic: str | None = None) -> dict:
    """Everything a characterisation writes, by file name: the noise-term and ADEV tables,
    Kalibr's imu.yaml and its per-axis intervals, the ADEV figure with slope lines."""
    from . import kalibr, plotting

    table = kalibr.kalibr_table(results)
    lines = {axis: {name: slope_line(v, name) for name, v in r["ieee952"].items() if name in "QNBKR"}
             for axis, r in results.items()}
    title = f"Allan deviation{f', {sensor}' if sensor else ''}: IEEE 952 lines where each term was read"
    return {"noise_terms.csv": terms_table(results), "allan_deviation.csv": adev_table(results),
            "imu.yaml": kalibr.imu_yaml(table, fs_hz, sensor, rostopic), "imu_intervals.csv": table,
            "allan_deviation.png": plotting.allan_slopes(results, lines, title)}
