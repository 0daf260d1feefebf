"""Unit conversions, defined once: rates are deg/s in data and names, rad/s where a model
needs it (Eq. 1), deg/h in Allan-deviation reports, lags in ms in tables; and IEEE 952's
flicker constant, here so that the report's scripts need not import the compiled ADEV."""

import numpy as np

RPS_PER_DPS = np.pi / 180.0
S_PER_H = 3600.0
DPH_PER_DPS = S_PER_H
ARCSEC_PER_DEG = 3600.0
SQRT_S_PER_SQRT_H = 60.0  # ARW: deg/sqrt(h) = 60 deg/sqrt(s)
DPS_PER_RPM = 6.0  # 360 deg per revolution, 60 s per minute
MS_PER_S = 1000.0
STANDARD_GRAVITY_MS2 = 9.80665  # 1 g (CGPM 1901): accelerometers in g, bias instability in micro-g
UG_PER_MS2 = 1e6 / STANDARD_GRAVITY_MS2
US_PER_S = 1e6
K_AT_0_DEGC = 273.15  # kelvin at 0 degC: temperatures in K or degC
# IEEE 952: AVAR of flicker noise = (2 ln 2 / pi) B^2, so the ADEV floor is FLICKER_ADEV B = 0.664 B.
FLICKER_AVAR = 2.0 * np.log(2.0) / np.pi
FLICKER_ADEV = float(np.sqrt(FLICKER_AVAR))


def samples(seconds: float, fs_hz: float) -> int:
    """A duration as a whole number of samples at ``fs_hz``."""
    return int(round(seconds * fs_hz))
