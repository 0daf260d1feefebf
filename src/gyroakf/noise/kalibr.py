"""Kalibr / allan_variance_ros ``imu.yaml`` from the IEEE 952 noise terms.

Kalibr's IMU noise model (ethz-asl/kalibr wiki, "IMU Noise Model") is continuous time::

    gyroscope_noise_density  sigma_g   rad/s/sqrt(Hz)     white rate noise   = N (ADEV N / sqrt(tau))
    gyroscope_random_walk    sigma_bg  rad/s^2/sqrt(Hz)   bias random walk   = K (ADEV K sqrt(tau / 3))
    update_rate              Hz                           for the discretisation sigma_gd = sigma_g sqrt(fs)

so the conversion is a change of units only: N in deg/sqrt(h) is N / 60 deg/sqrt(s), K in
deg/h/sqrt(h) is K / 3600 / 60 deg/s/sqrt(s), then deg -> rad.

Kalibr takes one number per sensor; the file carries the largest (worst) axis of each
term, and the per-axis values stay in :func:`kalibr_table`. Each value is the IEEE 952
reading (as allan_variance_ros reads it), or the joint fit where the record has no slope
region for the term, or the ADEV's upper bound on it where neither resolves it
(:func:`pick_term`). The GMWM model's values (noise density from its WN, random walk from
its RW, :mod:`gyroakf.noise.gmwm`) are offered beside them as commented alternatives, and listed in
:func:`kalibr_table` (method ``gmwm``). A gyro-only dataset has no
accelerometer: the ``accelerometer_*`` keys are left out (not invented), and the file's
header says so; Kalibr needs them added from an accelerometer analysis before use.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from gyroakf.common.units import RPS_PER_DPS

from .ieee952 import TERMS, TO_SI, UNITS

KEYS = {  # Kalibr key: (IEEE 952 term, SI unit)
    "gyroscope_noise_density": ("N", "rad/s/sqrt(Hz)"),
    "gyroscope_random_walk": ("K", "rad/s^2/sqrt(Hz)"),
}


def noise_density_rps_rthz(n_deg_rth: float) -> float:
    """ARW N in deg/sqrt(h) -> Kalibr noise density in rad/s/sqrt(Hz) = rad/sqrt(s)."""
    return n_deg_rth * TO_SI["N"] * RPS_PER_DPS


def random_walk_rps2_rthz(k_dph_rth: float) -> float:
    """Rate random walk K in deg/h/sqrt(h) -> Kalibr random walk in rad/s^2/sqrt(Hz)."""
    return k_dph_rth * TO_SI["K"] * RPS_PER_DPS


TO_KALIBR = {"N": noise_density_rps_rthz, "K": random_walk_rps2_rthz}


def upper_bound(result: dict, term: str) -> float:
    """The largest value of a term the ADEV allows: every other term adds to the Allan
    variance, so at each tau its line lies below the upper confidence bound,
    term <= min over tau of hi(tau) (tau0 / tau)^slope (in the term's unit)."""
    slope, tau0, _, factor, _ = TERMS[term]
    tau, hi = np.asarray(result["tau_s"]), np.asarray(result["hi_dps"])
    return float(np.min(hi * (tau0 / tau) ** slope) * factor)


def pick_term(result: dict, term: str) -> tuple[str, dict]:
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
    bound = upper_bound(result, term)
    return "upper_bound", {"value": bound, "lo": 0.0, "hi": bound, "unit": fit["unit"]}


GMWM_SOURCE = {"N": "WN (and GMs faster than the sampling)", "K": "RW"}


def gmwm_term(gm: dict, term: str) -> dict | None:
    """N or K (units of ``ieee952.UNITS``) the GMWM fit of an axis implies
    (``characterize.series_gmwm``: its ``ieee952``), with its interval; None where the
    selected model has no such process."""
    t = gm["ieee952"].get(term)
    return None if t is None else {**t, "unit": UNITS[term]}


def kalibr_table(results_by_axis: dict[str, dict], gm: dict | None = None) -> pd.DataFrame:
    """Kalibr's values per axis with their intervals, from each axis' noise terms
    (``characterize.series_noise`` output: ``ieee952`` and ``fit``, units of ``ieee952.UNITS``),
    and, with ``gm`` ({axis: GMWM result with fs_hz}), the GMWM model's as method ``gmwm``.

    Columns: axis, key, value, lo, hi, unit, term, method, term_value, term_lo, term_hi,
    term_unit, written. ``written`` marks the axis whose value goes into imu.yaml (the
    largest value of each key among the Allan-based rows).
    """
    rows = []

    def row(axis, key, term, unit, method, t):
        conv = TO_KALIBR[term]
        rows.append({"axis": axis, "key": key, "value": conv(t["value"]), "lo": conv(t["lo"]),
                     "hi": conv(t["hi"]), "unit": unit, "term": term, "method": method,
                     "term_value": t["value"], "term_lo": t["lo"], "term_hi": t["hi"],
                     "term_unit": t["unit"]})

    for axis, result in results_by_axis.items():
        for key, (term, unit) in KEYS.items():
            row(axis, key, term, unit, *pick_term(result, term))
            if gm and axis in gm and (t := gmwm_term(gm[axis], term)) is not None:
                row(axis, key, term, unit, f"gmwm {gm[axis]['model']}", t)
    df = pd.DataFrame(rows)
    df["written"] = False
    allan_rows = ~df["method"].str.startswith("gmwm")
    for _, g in df[allan_rows].groupby("key", sort=False):
        df.loc[g["value"].idxmax(), "written"] = True
    return df


def imu_yaml(table: pd.DataFrame, update_rate_hz: float, sensor: str = "",
             rostopic: str | None = None) -> str:
    """Kalibr's imu.yaml text: the worst axis of each key from :func:`kalibr_table`, the
    update rate, the ROS topic when the data came from a bag; comments say where each
    number came from."""
    axes = ", ".join(dict.fromkeys(table["axis"]))
    of = f" of {sensor}" if sensor else ""
    lines = [f"# Kalibr IMU noise parameters{of} (gyroakf, IEEE 952 Allan analysis).",
             "# Estimator of each value: in parentheses after it (ieee952: slope-line reading; fit: Allan",
             "# joint fit; upper_bound: the ADEV's bound; gmwm: wavelet-variance GMWM fit).",
             f"# Axes analysed: {axes}; each value is the largest over these axes (Kalibr takes one",
             "# number per sensor); per-axis values and intervals are in imu_intervals.csv. Values are",
             "# the IEEE 952 slope-line reading (interval: ADEV 68 % bounds and the region's spread),",
             "# or the joint fit (95 % bootstrap interval) where no slope region of the term is seen,",
             "# or, where neither resolves it, the upper bound the ADEV allows.",
             "# Gyro-only data: accelerometer_noise_density and accelerometer_random_walk are not",
             "# measured here and are left out; add them from an accelerometer analysis for Kalibr.",
             "# Kalibr's guide suggests inflating Allan values for real sequences; none is applied."]
    if rostopic is None:
        lines.append("# No ROS topic in the input: add rostopic: for Kalibr.")
    lines.append("")
    for key, (term, unit) in KEYS.items():
        row = table[(table["key"] == key) & table["written"]].iloc[0]
        if row["method"] == "upper_bound":
            lines.append(f"# {term} is not resolved by this record (no slope region, joint fit 0): "
                         "the value is the largest the ADEV's upper bounds allow")
        lines.append(f"{key}: {row['value']:.6e}  # {unit}; {term} = {row['term_value']:.4g} "
                     f"{row['term_unit']} ({row['method']}), axis {row['axis']}, "
                     f"[{row['lo']:.3e}, {row['hi']:.3e}]")
    gm_rows = table[table["method"].str.startswith("gmwm")]
    if len(gm_rows):
        lines += ["", "# Option: the GMWM noise model's values (wavelet variance; gmwm_terms.csv), the",
                  "# largest axis of each; uncomment to use them instead of the Allan-based values above."]
        for key, (term, unit) in KEYS.items():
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
