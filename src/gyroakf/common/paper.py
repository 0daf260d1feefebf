"""The numbers Zhang et al. (2018) report, loaded once from the package's own data file
(``data/reported_numbers.yaml``, transcribed from the paper), and the paper's model as arrays.

Each float keeps the text the paper prints (``.text``: 0.0040, not 0.004), so that a report
can quote it as printed.
"""

from __future__ import annotations

import copy
import functools
from pathlib import Path

import numpy as np
import yaml

DATA_FILE = Path(__file__).resolve().parents[1] / "data" / "reported_numbers.yaml"


class Printed(float):
    """A float that remembers how the paper prints it."""

    text: str

    def __new__(cls, value: float, text: str):
        self = super().__new__(cls, value)
        self.text = text
        return self

    def __reduce__(self):
        return Printed, (float(self), self.text)


class _Loader(yaml.SafeLoader):
    pass


def _float(loader, node):
    return Printed(loader.construct_yaml_float(node), node.value)


_Loader.add_constructor("tag:yaml.org,2002:float", _float)


@functools.cache
def _load() -> dict:
    with open(DATA_FILE, encoding="utf-8") as f:
        return yaml.load(f, Loader=_Loader)  # noqa: S506 (a SafeLoader subclass)


def printed(x) -> str:
    """A paper number as the paper prints it (its text; shortest decimal for others)."""
    text = getattr(x, "text", None)
    if text is not None:
        return text
    return repr(float(x)) if not float(x).is_integer() else f"{x:g}"


def numbers() -> dict:
    """Every number the paper reports (a fresh copy: callers may modify it).

    Examples
    --------
    Table 1's first rows, and the paper's KF / raw variance ratio at 40 deg/s (Table 2):

    >>> n = numbers()
    >>> n["table1_variance"][:2]
    [{'rate_dps': -150, 'variance': 0.0456}, {'rate_dps': -120, 'variance': 0.0359}]
    >>> t2 = n["constant_rate_40dps"]
    >>> t2["raw_variance"], t2["kf_variance"], t2["printed_percent"]["kf_over_raw"]
    (0.0267, 0.0084, '31.5%')
    """
    return copy.deepcopy(_load())


_N = _load()
# Eq. 1, ascending c0..c4, w in rad/s.
EQ1_RPS = np.array([float(_N["variance_model"]["coefficients"][f"c{i}"]) for i in range(5)])
# Eq. 9: AR(3) of the first difference, and the process noise q of Sec. 4.3.1.
AR = np.array([float(a) for a in _N["time_series_model"]["ar"]])
D = int(_N["time_series_model"]["d"])
Q_DPS2 = float(_N["time_series_model"]["process_noise_q"])
