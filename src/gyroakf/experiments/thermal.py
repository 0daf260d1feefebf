"""The thermal bias of a static log: each axis's bias against the sensor's temperature
(:mod:`gyroakf.noise.temperature`), its table and figure, and how removing it changes the
noise terms and Kalibr's values.

:func:`fit_axes` is the one function the ``characterize`` command (and tests) call for the
fits; :func:`temperature_table`, :func:`temperature_figure` and :func:`compensation_table`
make what it writes (``temperature_model.csv``, ``temperature_model.png``,
``temperature_compensation.csv``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from gyroakf.noise import kalibr, sensors, temperature

if TYPE_CHECKING:
    import pandas as pd

BASE_UNIT = {"gyro": "deg/s", "accel": "m/s^2"}
FIT_DEFAULTS = {"max_order": temperature.MAX_ORDER, "n_blocks": 2048, "draws": 1000, "level": 0.05,
                "seed": 0}


def fit_axes(series: dict, temp_degc: np.ndarray, fs_hz: float, cfg: dict | None = None) -> dict:
    """:func:`temperature.fit_bias_temperature` of each series, ``series`` {(sensor, axis):
    samples in the sensor's base unit}; ``cfg`` overrides :data:`FIT_DEFAULTS`. Returns
    {(sensor, axis): fit}."""
    cfg = {**FIT_DEFAULTS, **(cfg or {})}
    return {key: temperature.fit_bias_temperature(y, temp_degc, fs_hz, **cfg) for key, y in series.items()}


def compensated(series: dict, temp_degc: np.ndarray, fits: dict) -> dict:
    """Each series with its fitted thermal bias removed (:func:`temperature.compensate`)."""
    return {key: temperature.compensate(y, temp_degc, fits[key]) for key, y in series.items()}


def temperature_table(fits: dict) -> pd.DataFrame:
    """One row per axis and coefficient of the selected polynomial: sensor, axis, order, power
    (j of (T - T_ref)^j), coef, lo, hi (95 %, from the noise model), unit, t_ref_degc,
    t_min_degc, t_max_degc, change (f(T_max) - f(T_min)), change_lo, change_hi,
    peak_to_peak (of the fitted curve over the range), change_unit (the sensor's bias
    instability unit), the noise model the intervals come from (noise_N, noise_B, noise_K,
    in the sensor's units) and selection_p (the p-value of omitting the orders above each
    order; :func:`temperature.select_order`)."""
    import pandas as pd

    rows = []
    for (sensor, axis), f in fits.items():
        to_b = sensors.FACTOR[sensor]["B"]
        noise = sensors.relabel({t: {"value": v} for t, v in f["noise"].items()}, sensor)
        shared = {"t_ref_degc": f["t_ref_degc"], "t_min_degc": f["t_min_degc"], "t_max_degc": f["t_max_degc"],
                  **{k: f[k] * to_b for k in ("change", "change_lo", "change_hi", "peak_to_peak")},
                  "change_unit": sensors.UNITS[sensor]["B"],
                  **{f"noise_{t}": noise[t]["value"] for t in temperature.NOISE_TERMS},
                  "selection_p": "; ".join(f"order {p}: {pv:.3g}" for p, pv in enumerate(f["pvalues"]))}
        for j in range(f["order"] + 1):
            unit = BASE_UNIT[sensor] + ("" if j == 0 else "/degC" if j == 1 else f"/degC^{j}")
            rows.append({"sensor": sensor, "axis": axis, "order": f["order"], "power": j,
                         "coef": f["coef"][j], "lo": f["lo"][j], "hi": f["hi"][j], "unit": unit, **shared})
    return pd.DataFrame(rows)


def temperature_figure(series: dict, temp_degc: np.ndarray, fits: dict, title: str):
    """Bias against temperature, a panel per axis: the block means the fit was made on (in
    the sensor's bias instability unit, about their mean) and the fitted polynomial over the
    measured range."""
    from . import plotting

    fig, axes = plotting.figure(1, len(fits), figsize=(3.2 * len(fits) + 0.8, 3.4), squeeze=False)
    for ax, (key, f) in zip(axes[0], fits.items()):
        sensor, axis = key
        to_b = sensors.FACTOR[sensor]["B"]
        yb = temperature.block_means(series[key], f["n_blocks"])
        tb = temperature.block_means(temp_degc, f["n_blocks"])
        grid = np.linspace(f["t_min_degc"], f["t_max_degc"], 200)
        curve = temperature.design(grid, f["t_ref_degc"], f["order"]) @ f["coef"]
        ax.plot(tb, (yb - yb.mean()) * to_b, ".", ms=1.5, color="0.6", label="block means")
        ax.plot(grid, (curve - yb.mean()) * to_b, color="tab:red", label=f"order {f['order']} fit")
        ax.set_xlabel("temperature (degC)")
        ax.set_ylabel(f"bias about its mean ({sensors.UNITS[sensor]['B']})")
        ax.set_title(f"{'gyro' if sensor == 'gyro' else 'accelerometer'} {axis}")
        ax.legend()
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def compensation_table(before: dict, after: dict, fs_hz: float,
                       band_s: tuple[float, float] | None = None) -> pd.DataFrame:
    """The noise terms and Kalibr's values before and after the thermal bias is removed,
    ``before`` and ``after`` {(sensor, axis): ``characterize.series_noise`` result in the
    sensor's units}: sensor, axis, quantity (an IEEE 952 term, ADEV_min or a Kalibr key),
    method (ieee952, fit, or the Kalibr row's estimator), unit, value_before, lo_before,
    hi_before, value_after, lo_after, hi_after, ratio (after / before)."""
    import pandas as pd

    rows = []
    for key, b in before.items():
        sensor, axis = key
        a = after[key]
        for method in ("ieee952", "fit"):
            for term, v in b[method].items():
                w = a[method][term]
                rows.append({"sensor": sensor, "axis": axis, "quantity": term, "method": method,
                             "unit": v["unit"], **_pair(v, w)})
        kb = kalibr.kalibr_table({axis: b}, None, sensor, band_s)
        ka = kalibr.kalibr_table({axis: a}, None, sensor, band_s)
        for (_, rb), (_, ra) in zip(kb.iterrows(), ka.iterrows()):
            rows.append({"sensor": sensor, "axis": axis, "quantity": rb["key"],
                         "method": f"{rb['method']} -> {ra['method']}" if rb["method"] != ra["method"]
                         else rb["method"], "unit": rb["unit"], **_pair(rb, ra)})
    return pd.DataFrame(rows)


def _pair(before, after) -> dict:
    out = {f"{k}_{when}": float(r[k]) for when, r in (("before", before), ("after", after))
           for k in ("value", "lo", "hi")}
    out["ratio"] = out["value_after"] / out["value_before"] if out["value_before"] else np.nan
    return out
