"""The numbers Zhang et al. (2018) report, loaded once from the package's own data file
(``data/reported_numbers.yaml``, transcribed from the paper), and the paper's model as arrays.
"""

from __future__ import annotations

import copy
import functools
from pathlib import Path

import numpy as np
import yaml

DATA_FILE = Path(__file__).with_name("data") / "reported_numbers.yaml"


@functools.cache
def _load() -> dict:
    with open(DATA_FILE, encoding="utf-8") as f:
        return yaml.safe_load(f)


def numbers() -> dict:
    """Every number the paper reports (a fresh copy: callers may modify it)."""
    return copy.deepcopy(_load())


_N = _load()
# Eq. 1, ascending c0..c4, w in rad/s.
EQ1_RPS = np.array([_N["variance_model"]["coefficients"][f"c{i}"] for i in range(5)], dtype=float)
# Eq. 9: AR(3) of the first difference, and the process noise q of Sec. 4.3.1.
AR = np.array(_N["time_series_model"]["ar"], dtype=float)
D = int(_N["time_series_model"]["d"])
Q_DPS2 = float(_N["time_series_model"]["process_noise_q"])
