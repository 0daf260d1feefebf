"""Unit conversions, defined once: rates are deg/s in data and names, rad/s where a model
needs it (Eq. 1), deg/h in Allan-deviation reports."""

import numpy as np

RPS_PER_DPS = np.pi / 180.0
DPH_PER_DPS = 3600.0
