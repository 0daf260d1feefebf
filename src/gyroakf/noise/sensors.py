"""The sensors of an IMU (gyroscope, accelerometer) and the units their IEEE 952 terms are
reported in.

The Allan and wavelet analyses are linear in the samples and know no unit: each sensor's
runs in its base unit (deg/s, m/s^2), and only the reported units differ. A constant, such
as gravity on an accelerometer axis or a gyro's bias, changes no Allan deviation (each term
is a difference of means) and no wavelet variance (the Haar filter sums to zero).

For an accelerometer the terms are (base m/s^2, s)::

    Q  velocity quantisation         m/s              sigma = sqrt(3) Q / tau
    N  velocity random walk (VRW)    m/s/sqrt(h)      sigma = N / sqrt(tau)   (60 x m/s^2/sqrt(Hz))
    B  bias instability              m/s^2            sigma_min = 0.664 B     (also micro-g)
    K  acceleration random walk      m/s^3/sqrt(Hz)   sigma = K sqrt(tau / 3)
    R  acceleration ramp             m/s^3            sigma = R tau / sqrt(2)
"""

from __future__ import annotations

from gyroakf.common.units import DPH_PER_DPS, SQRT_S_PER_SQRT_H, UG_PER_MS2

from . import ieee952

SUFFIX = {"gyro": "dps", "accel": "ms2"}  # of the sample arrays' names: adev_dps, adev_ms2
AXIS_NAME = {"gyro": "axis", "accel": "accelerometer axis"}  # how messages name a sensor's axis
UNITS = {"gyro": {**ieee952.UNITS, "ADEV_min": "deg/h"},
         "accel": {"Q": "m/s", "N": "m/s/sqrt(h)", "B": "m/s^2", "K": "m/s^3/sqrt(Hz)", "R": "m/s^3",
                   "ADEV_min": "m/s^2"}}
FACTOR = {"gyro": {**ieee952.FACTOR, "ADEV_min": DPH_PER_DPS},  # reported unit per base unit
          "accel": {"Q": 1.0, "N": SQRT_S_PER_SQRT_H, "B": 1.0, "K": 1.0, "R": 1.0, "ADEV_min": 1.0}}
# A second unit users ask for: noise density per sqrt(Hz) (Kalibr's, datasheets') and micro-g.
ALT_UNITS = {"gyro": {}, "accel": {"N": ("m/s^2/sqrt(Hz)", 1.0), "B": ("micro-g", UG_PER_MS2),
                                   "ADEV_min": ("micro-g", UG_PER_MS2)}}


def relabel(terms: dict, sensor: str) -> dict:
    """Terms computed in the gyro's reported units (:data:`ieee952.UNITS`, the analysis run on
    samples in the sensor's base unit) in ``sensor``'s units: value, lo, hi times
    FACTOR[sensor] / FACTOR['gyro'], ``unit`` set, and alt_value, alt_lo, alt_hi, alt_unit
    where :data:`ALT_UNITS` gives the term a second unit. The gyro's terms are returned as
    they are."""
    if sensor == "gyro":
        return terms
    out = {}
    for name, t in terms.items():
        scale = FACTOR[sensor][name] / FACTOR["gyro"][name]
        new = {**t, **{k: t[k] * scale for k in ("value", "lo", "hi") if k in t}, "unit": UNITS[sensor][name]}
        if name in ALT_UNITS[sensor]:
            unit, alt = ALT_UNITS[sensor][name]
            new |= {f"alt_{k}": new[k] / FACTOR[sensor][name] * alt for k in ("value", "lo", "hi") if k in t}
            new["alt_unit"] = unit
        out[name] = new
    return out


def rename_arrays(result: dict, sensor: str) -> dict:
    """A result whose arrays are named for the gyro (``adev_dps``, ``lo_dps``, ``hi_dps``) with
    the names of ``sensor``'s unit (``adev_ms2`` ...)."""
    suffix = SUFFIX[sensor]
    return {(k.removesuffix("_dps") + f"_{suffix}" if k.endswith("_dps") else k): v
            for k, v in result.items()}
