"""Kalibr / allan_variance_ros ``imu.yaml`` from the IEEE 952 noise terms.

Kalibr's IMU noise model (ethz-asl/kalibr wiki, "IMU Noise Model") is continuous time::

    gyroscope_noise_density  sigma_g   rad/s/sqrt(Hz)     white rate noise   = N (ADEV N / sqrt(tau))
    gyroscope_random_walk    sigma_bg  rad/s^2/sqrt(Hz)   bias random walk   = K (ADEV K sqrt(tau / 3))
    update_rate              Hz                           for the discretisation sigma_gd = sigma_g sqrt(fs)

so the conversion is a change of units only: N in deg/sqrt(h) is N / 60 deg/sqrt(s), K in
deg/h/sqrt(h) is K / 3600 / 60 deg/s/sqrt(s), then deg -> rad. The accelerometer's
``accelerometer_noise_density`` (m/s^2/sqrt(Hz)) is its VRW in m/s/sqrt(h) over 60, and
``accelerometer_random_walk`` (m/s^3/sqrt(Hz)) its K as read (:mod:`gyroakf.noise.sensors`).

Kalibr takes one number per sensor; the file carries the largest (worst) axis of each
term, and the per-axis values stay in :func:`kalibr_table`. Each value is the IEEE 952
reading (as allan_variance_ros reads it), or the joint fit where the record has no slope
region for the term, or the ADEV's upper bound on it where neither resolves it
(:func:`pick_term`). Beside them, the inflated pair (:func:`bounding_model`): Kalibr's
model has only white noise and a random walk, a real sensor also bias instability and
Gauss-Markov terms, so the white-noise reading under-states the ADEV between the two
slopes; the smallest pair whose model ADEV bounds the measured one over a band of taus is
the inflation the data call for. The same bound of the GMWM model's ADEV (:func:`gmwm_bound`)
is written beside it: the fitted processes' curve, without the scatter of the long taus. The
GMWM model's values (noise density from its WN, random walk from its RW,
:mod:`gyroakf.noise.gmwm`) are offered beside them as commented alternatives, and listed in
:func:`kalibr_table` (method ``gmwm``). A gyro-only dataset has no
accelerometer: the ``accelerometer_*`` keys are left out (not invented), and the file's
header says so; with an accelerometer all four keys are written.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from gyroakf.common.units import RPS_PER_DPS

from . import sensors
from .ieee952 import TERMS

KEYS = {  # Kalibr key: (IEEE 952 term, SI unit)
    "gyroscope_noise_density": ("N", "rad/s/sqrt(Hz)"),
    "gyroscope_random_walk": ("K", "rad/s^2/sqrt(Hz)"),
}
ACCEL_KEYS = {
    "accelerometer_noise_density": ("N", "m/s^2/sqrt(Hz)"),
    "accelerometer_random_walk": ("K", "m/s^3/sqrt(Hz)"),
}
SENSOR_KEYS = {"gyro": KEYS, "accel": ACCEL_KEYS}
SI_PER_BASE = {"gyro": RPS_PER_DPS, "accel": 1.0}  # Kalibr's unit per base unit (deg/s, m/s^2)
# Default top of the Kalibr band: a VIO estimator's bias states are re-observed within seconds
# to a minute or two; slower error is the estimator's bias random walk's job, not the band's.
BAND_HI_S = 100.0


def default_band(fs_hz: float) -> tuple[float, float]:
    """The Kalibr band (s) without a user's: the sample period to :data:`BAND_HI_S`."""
    return 1.0 / fs_hz, BAND_HI_S


def noise_density_rps_rthz(n_deg_rth: float) -> float:
    """ARW N in deg/sqrt(h) -> Kalibr noise density in rad/s/sqrt(Hz) = rad/sqrt(s)."""
    return to_kalibr(n_deg_rth, "N")


def random_walk_rps2_rthz(k_dph_rth: float) -> float:
    """Rate random walk K in deg/h/sqrt(h) -> Kalibr random walk in rad/s^2/sqrt(Hz)."""
    return to_kalibr(k_dph_rth, "K")


def to_kalibr(value: float, term: str, sensor: str = "gyro") -> float:
    """N or K in ``sensor``'s reported unit (:data:`sensors.UNITS`) -> Kalibr's SI value:
    value / FACTOR (the base unit per sqrt(Hz), per s per sqrt(Hz)) times the SI unit per base
    unit (rad per deg for the gyro; 1 for the accelerometer, whose VRW in m/s/sqrt(h) is 60
    times its density in m/s^2/sqrt(Hz))."""
    return value / sensors.FACTOR[sensor][term] * SI_PER_BASE[sensor]


def upper_bound(result: dict, term: str, sensor: str = "gyro") -> float:
    """The largest value of a term the ADEV allows: every other term adds to the Allan
    variance, so at each tau its line lies below the upper confidence bound,
    term <= min over tau of hi(tau) (tau0 / tau)^slope (in the term's unit of ``sensor``)."""
    slope, tau0, _, _, _ = TERMS[term]
    tau, hi = np.asarray(result["tau_s"]), np.asarray(result[f"hi_{sensors.SUFFIX[sensor]}"])
    return float(np.min(hi * (tau0 / tau) ** slope) * sensors.FACTOR[sensor][term])


def pick_term(result: dict, term: str, sensor: str = "gyro") -> tuple[str, dict]:
    """The IEEE 952 graphical reading of a term (what allan_variance_ros and imu_utils
    report); where the record shows no slope region for it, the joint fit; where the fit
    too finds none (0), the ADEV's upper bound on it (:func:`upper_bound`), so that a filter
    given the file does not take the term as known to be zero. (On white noise the joint
    fit's N runs a few per cent low: relative residuals over noisy long-tau points; the
    reading at tau = 1 s does not.)"""
    reading, fit = result["ieee952"][term], result["fit"][term]
    if np.isfinite(reading["value"]) and reading.get("status", "read") == "read":
        return "ieee952", reading
    if fit["value"] > 0:
        return "fit", fit
    bound = upper_bound(result, term, sensor)
    return "upper_bound", {"value": bound, "lo": 0.0, "hi": bound, "unit": fit["unit"]}


def bounding_model(tau_s: np.ndarray, adev: np.ndarray, density: float,
                   walk: float) -> tuple[float, float]:
    """The Kalibr model that bounds a measured ADEV: the white-noise density sigma_w and random
    walk sigma_b (base units: per sqrt(Hz), per s per sqrt(Hz)), at least the given ones, with::

        sigma_w^2 / tau + sigma_b^2 tau / 3 >= adev(tau)^2   at every tau given

    that least over-state it, minimising the mean of model / measured AVAR over the taus (on
    a log-spaced grid, each decade alike). In p = (sigma_w / density)^2, q = (sigma_b / walk)^2
    this is a linear programme with p, q >= 1; returns the factors (sqrt(p), sqrt(q)), each
    1 where the Allan reading already bounds the curve. ValueError without taus."""
    from scipy.optimize import linprog

    tau, avar = np.asarray(tau_s, float), np.asarray(adev, float) ** 2
    if tau.size == 0:
        raise ValueError("no Allan taus in the Kalibr band")
    # each term's AVAR at factor 1, over the measured: every constraint reads "at least 1", so
    # the solver's absolute tolerances (1e-7) mean the same at any unit (an AVAR of 1e-7
    # (rad/s)^2, unscaled, left the constraints within the tolerance: factors 1.4 % high)
    white, walk_ = density**2 / tau / avar, walk**2 * tau / 3.0 / avar
    res = linprog(c=[np.mean(white), np.mean(walk_)], A_ub=-np.column_stack([white, walk_]),
                  b_ub=-np.ones(tau.size), bounds=[(1.0, None), (1.0, None)], method="highs")
    if not res.success:
        raise ValueError(f"the Kalibr bound has no solution ({res.message})")
    return float(np.sqrt(res.x[0])), float(np.sqrt(res.x[1]))


def band_taus(result: dict, band_s: tuple[float, float],
              sensor: str = "gyro") -> tuple[np.ndarray, np.ndarray]:
    """(tau_s, adev) of a result within the band lo <= tau <= hi (base unit)."""
    tau = np.asarray(result["tau_s"])
    keep = (tau >= band_s[0] * (1 - 1e-9)) & (tau <= band_s[1] * (1 + 1e-9))
    return tau[keep], np.asarray(result[f"adev_{sensors.SUFFIX[sensor]}"])[keep]


GMWM_SOURCE = {"N": "WN (and GMs faster than the sampling)", "K": "RW"}


def gmwm_term(gm: dict, term: str, sensor: str = "gyro") -> dict | None:
    """N or K (units of ``sensors.UNITS``) the GMWM fit of an axis implies
    (``characterize.series_gmwm``: its ``ieee952``, relabelled for ``sensor``), with its
    interval; None where the selected model has no such process."""
    t = gm["ieee952"].get(term)
    return None if t is None else {**t, "unit": sensors.UNITS[sensor][term]}


def gmwm_bound(gm: dict, tau_s: np.ndarray, density: float, walk: float) -> tuple[float, float]:
    """:func:`bounding_model` of the ADEV that an axis' GMWM fit implies (:func:`gmwm.model_adev`
    of ``gm["fit"]`` at ``gm["fs_hz"]``) at the taus ``tau_s``: the factors over ``density`` and
    ``walk`` (base units) of the smallest Kalibr pair whose model ADEV bounds the fitted model's.
    Where the measured ADEV's bound follows the curve's scatter, this one follows the fitted
    processes (the Gauss-Markov and quantisation terms included), free of the long taus' noise."""
    from . import gmwm

    fitted = gm["fit"]
    return bounding_model(tau_s, gmwm.model_adev(fitted["model"], fitted["x"], tau_s, gm["fs_hz"]),
                          density, walk)


def kalibr_table(results_by_axis: dict[str, dict], gm: dict | None = None, sensor: str = "gyro",
                 band_s: tuple[float, float] | None = None) -> pd.DataFrame:
    """Kalibr's values per axis with their intervals, from each axis' noise terms
    (``characterize.series_noise`` output: ``ieee952`` and ``fit``, units of
    :data:`sensors.UNITS` of ``sensor``), and, with ``gm`` ({axis: GMWM result with fs_hz}),
    the GMWM model's as method ``gmwm``; with ``band_s`` (lo, hi in s) the pair that bounds
    the ADEV over the band (:func:`bounding_model`) as method ``bound``, ``factor`` the ratio
    to the Allan value, and with ``gm`` too the pair that bounds the GMWM model's ADEV over the
    band (:func:`gmwm_bound`, on the same Allan values) as method ``bound gmwm <model>``.

    Columns: sensor, axis, key, value, lo, hi, unit, term, method, term_value, term_lo,
    term_hi, term_unit, factor, band_lo_s, band_hi_s, written. ``written`` marks the axis
    whose value goes into imu.yaml (the largest value of each key among the Allan-based rows).
    """
    rows = []
    keys = SENSOR_KEYS[sensor]

    def row(axis, key, term, unit, method, t, factor=np.nan):
        rows.append({"sensor": sensor, "axis": axis, "key": key,
                     **{k: to_kalibr(t[k], term, sensor) for k in ("value", "lo", "hi")},
                     "unit": unit, "term": term, "method": method, "term_value": t["value"],
                     "term_lo": t["lo"], "term_hi": t["hi"], "term_unit": t["unit"], "factor": factor,
                     "band_lo_s": band_s[0] if band_s and method.startswith("bound") else np.nan,
                     "band_hi_s": band_s[1] if band_s and method.startswith("bound") else np.nan})

    for axis, result in results_by_axis.items():
        picked = {term: pick_term(result, term, sensor) for term, _ in keys.values()}
        for key, (term, unit) in keys.items():
            row(axis, key, term, unit, *picked[term])
            if gm and axis in gm and (t := gmwm_term(gm[axis], term, sensor)) is not None:
                row(axis, key, term, unit, f"gmwm {gm[axis]['model']}", t)
        if band_s is not None:
            base = {term: picked[term][1]["value"] / sensors.FACTOR[sensor][term] for term in "NK"}
            tau, adev = band_taus(result, band_s, sensor)
            bounds = {"bound": bounding_model(tau, adev, base["N"], base["K"])}
            if gm and axis in gm:
                bounds[f"bound gmwm {gm[axis]['model']}"] = gmwm_bound(gm[axis], tau, base["N"], base["K"])
            for method, pair in bounds.items():
                for key, (term, unit) in keys.items():
                    f = dict(zip("NK", pair))[term]
                    row(axis, key, term, unit, method, {"value": picked[term][1]["value"] * f, "lo": np.nan,
                                                        "hi": np.nan, "unit": picked[term][1]["unit"]}, f)
    df = pd.DataFrame(rows)
    df["written"] = False
    allan_rows = ~df["method"].str.startswith("gmwm") & ~df["method"].str.startswith("bound")
    for _, g in df[allan_rows].groupby("key", sort=False):
        df.loc[g["value"].idxmax(), "written"] = True
    return df


def imu_yaml(table: pd.DataFrame, update_rate_hz: float, sensor: str = "",
             rostopic: str | None = None) -> str:
    """Kalibr's imu.yaml text: the worst axis of each key from :func:`kalibr_table` (the
    gyroscope's, and the accelerometer's where the table has them), the update rate, the ROS
    topic when the data came from a bag; the GMWM and the bounding sets as commented
    alternatives; comments say where each number came from."""
    sensors_in = list(dict.fromkeys(table["sensor"])) if "sensor" in table else ["gyro"]
    axes = ", ".join(dict.fromkeys(table["axis"]))
    of = f" of {sensor}" if sensor else ""
    lines = [f"# Kalibr IMU noise parameters{of} (gyroakf, IEEE 952 Allan analysis).",
             "# Estimator of each value: in parentheses after it (ieee952: slope-line reading; fit: Allan",
             "# joint fit; upper_bound: the ADEV's bound; gmwm: wavelet-variance GMWM fit; bound: the",
             "# Kalibr model that bounds the ADEV over a band of taus).",
             f"# Axes analysed: {axes}; each value is the largest over these axes (Kalibr takes one",
             "# number per sensor); per-axis values and intervals are in imu_intervals.csv. Values are",
             "# the IEEE 952 slope-line reading (interval: ADEV 68 % bounds and the region's spread),",
             "# or the joint fit (95 % bootstrap interval) where no slope region of the term is seen,",
             "# or, where neither resolves it, the upper bound the ADEV allows."]
    if "accel" not in sensors_in:
        lines += ["# Gyro-only data: accelerometer_noise_density and accelerometer_random_walk are not",
                  "# measured here and are left out; add them from an accelerometer analysis for Kalibr."]
    if rostopic is None:
        lines.append("# No ROS topic in the input: add rostopic: for Kalibr.")
    keys = {k: v for s in sensors_in for k, v in SENSOR_KEYS[s].items()}
    lines.append("")
    for key, (term, unit) in keys.items():
        row = table[(table["key"] == key) & table["written"]].iloc[0]
        if row["method"] == "upper_bound":
            lines.append(f"# {term} is not resolved by this record (no slope region, joint fit 0): "
                         "the value is the largest the ADEV's upper bounds allow")
        lines.append(f"{key}: {row['value']:.6e}  # {unit}; {term} = {row['term_value']:.4g} "
                     f"{row['term_unit']} ({row['method']}), axis {row['axis']}, "
                     f"[{row['lo']:.3e}, {row['hi']:.3e}]")
    bound = table[table["method"] == "bound"]
    if len(bound):
        lo_s, hi_s = bound["band_lo_s"].iloc[0], bound["band_hi_s"].iloc[0]
        lines += ["", "# Option: inflated for Kalibr/VIO: the smallest white noise and random walk whose",
                  f"# Kalibr-model ADEV bounds the measured one from {lo_s:.3g} s to {hi_s:.3g} s (bias",
                  "# instability and Gauss-Markov terms included), largest axis; xF: F times the value"]
        for key, (_, unit) in keys.items():
            r = bound.loc[bound[bound["key"] == key]["value"].idxmax()]
            lines.append(f"# {key}: {r['value']:.6e}  # {unit}; x{r['factor']:.3g}, axis {r['axis']}")
    gm_bound = table[table["method"].str.startswith("bound gmwm")]
    if len(gm_bound):
        lines += ["", "# Option: inflated from the GMWM model instead: the smallest pair whose Kalibr-model",
                  "# ADEV bounds the fitted noise model's ADEV over the same band, largest axis; xF: F times",
                  "# the value above"]
        for key, (_, unit) in keys.items():
            g = gm_bound[gm_bound["key"] == key]
            if g.empty:  # the other sensor's axes had no GMWM fit
                continue
            r = g.loc[g["value"].idxmax()]
            lines.append(f"# {key}: {r['value']:.6e}  # {unit}; x{r['factor']:.3g}, axis {r['axis']} "
                         f"({r['method'].removeprefix('bound ')})")
    gm_rows = table[table["method"].str.startswith("gmwm")]
    if len(gm_rows):
        lines += ["", "# Option: the GMWM noise model's values (wavelet variance; gmwm_terms.csv), the",
                  "# largest axis of each; uncomment to use them instead of the Allan-based values above."]
        for key, (term, unit) in keys.items():
            g = gm_rows[gm_rows["key"] == key]
            if g.empty:
                lines.append(f"# {key}: no {GMWM_SOURCE[term]} process in the selected GMWM models")
                continue
            r = g.loc[g["value"].idxmax()]
            lines.append(f"# {key}: {r['value']:.6e}  # {unit}; {term} = {r['term_value']:.4g} "
                         f"{r['term_unit']} ({r['method']}: {GMWM_SOURCE[term]}), axis {r['axis']}, "
                         f"[{r['lo']:.3e}, {r['hi']:.3e}]")
    if rostopic is not None:
        lines.append(f"rostopic: {rostopic}")
    lines.append(f"update_rate: {float(update_rate_hz):.1f}  # Hz")
    return "\n".join(lines) + "\n"
