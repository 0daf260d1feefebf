"""Noise characterisation of a static (or constant-rate) log, one or three axes, as
allan_variance_ros / imu_utils do it: overlapping ADEV with EDF intervals, the IEEE 952
graphical reading, the joint fit with bootstrap intervals, and Kalibr's numbers; beside
them the Haar wavelet variance and the GMWM noise model (:mod:`gyroakf.noise.gmwm`).

:func:`series_noise` is the Allan stage's one function (pipeline rule, ``characterize``
CLI, notebooks and tests call it); :func:`characterize` runs it per axis, and
:func:`series_gmwm` the GMWM. An accelerometer axis gets the same analysis in m/s^2
(:func:`accel_noise`, :func:`accel_gmwm`; gravity, a constant, changes no Allan or wavelet
variance), its terms reported in its own units (:mod:`gyroakf.noise.sensors`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from gyroakf.common import schemas
from gyroakf.common.jit import numba
from gyroakf.common.units import DPH_PER_DPS, FLICKER_ADEV
from gyroakf.noise import allan, allan_fit, gmwm, ieee952, records, robust_wv, sensors

from . import dynamic_allan, repeatability

if TYPE_CHECKING:  # imported by the tables only: the Monte Carlo jobs write none
    import pandas as pd

ALLAN_DEFAULTS = schemas.defaults("allan")  # the config's allan: keys, for runs without it
GMWM_DEFAULTS = schemas.defaults("gmwm")


def series_noise(y_dps: np.ndarray | list, fs_hz: float, cfg: dict | None = None) -> dict:
    """ADEV (deg/s, :func:`allan.adev`) of rate samples with the IEEE 952 reading
    (``ieee952``, :func:`ieee952.noise_terms`) and the joint fit (``fit``,
    :func:`allan_fit.fit_noise_terms`); ``cfg`` holds the config's ``allan`` keys. A list of
    records of one sensor: the taus of the longest, each record's ADEV up to its own
    ``max_tau_fraction``, pooled by terms (:func:`records.pool_adev`); the joint fit's
    draws then take the pooled EDFs and the records' total length. Raises ValueError when the
    record gives fewer than 3 taus."""
    cfg = {**ALLAN_DEFAULTS, **(cfg or {})}
    ys = records.as_records(y_dps)
    n_max = max(r.size for r in ys)
    taus = allan.log_taus(n_max, fs_hz, cfg["taus_per_decade"], cfg["max_tau_fraction"])
    if taus.size < 3:
        raise ValueError(f"{n_max} samples give {taus.size} Allan taus, at least 3 needed")
    n = sum(r.size for r in ys)
    if len(ys) == 1:
        a = allan.adev(ys[0], fs_hz, taus)
    else:
        top = [max(1.0, cfg["max_tau_fraction"] * r.size) / fs_hz for r in ys]
        a = records.pool_adev([allan.adev(r, fs_hz, taus[taus <= t]) for r, t in zip(ys, top)],
                              [r.size for r in ys], fs_hz)
    ieee = ieee952.noise_terms(a, cfg["slope_tolerance"], cfg["min_edf"], min_points=cfg["min_points"])
    fit = allan_fit.fit_noise_terms(a, n, fs_hz, ieee952.fit_terms_for(ieee),
                                cfg["bootstrap_replicas"], cfg["seed"], cfg["min_edf"],
                                domain=cfg["bootstrap_domain"])
    return {**a, "n": n, "n_longest": n_max, "ieee952": ieee, "fit": fit}


def characterize(rates_dps: dict[str, np.ndarray], fs_hz: float, cfg: dict | None = None) -> dict:
    """:func:`series_noise` of each axis: {axis: result}. ValueError for a constant axis
    (nothing to characterise; an Allan deviation of 0 has no slopes).


    Examples
    --------
    The angle random walk N of 10 minutes of white noise, 0.1 deg/s at 100 Hz (0.1 /
    sqrt(100) x 60 = 0.6 deg/sqrt(h)), by the IEEE 952 reading:

    >>> import numpy as np
    >>> y = 0.1 * np.random.default_rng(0).standard_normal(60_000)
    >>> terms = characterize({"z": y}, 100.0, {"bootstrap_replicas": 0})["z"]["ieee952"]
    >>> round(terms["N"]["value"], 1), terms["N"]["unit"]
    (0.6, 'deg/sqrt(h)')
    """
    for axis, ys in rates_dps.items():
        recs = records.as_records(ys)
        for k, y in enumerate(recs):  # each record of one sensor
            if not np.ptp(y) > 0:
                which = f"record {k + 1} of {len(recs)}: " if len(recs) > 1 else ""
                raise ValueError(f"{which}axis {axis} is constant ({y[0]:g} deg/s in all {y.size} samples): "
                                 "no noise to characterise; is the gyro column right?")
    return {axis: series_noise(y, fs_hz, cfg) for axis, y in rates_dps.items()}


def accel_noise(y_ms2: np.ndarray, fs_hz: float, cfg: dict | None = None) -> dict:
    """:func:`series_noise` of accelerometer samples in m/s^2: arrays named ``*_ms2``, terms in
    the accelerometer's units (:func:`sensors.relabel`: VRW in m/s/sqrt(h) with its density in
    m/s^2/sqrt(Hz), B in m/s^2 and micro-g, K in m/s^3/sqrt(Hz)). Gravity on the axis is a
    constant and changes nothing. ValueError for a constant axis."""
    ys = records.as_records(y_ms2)
    for k, y in enumerate(ys):
        if not np.ptp(y) > 0:
            which = f"record {k + 1} of {len(ys)}: " if len(ys) > 1 else ""
            raise ValueError(f"{which}accelerometer axis constant ({y[0]:g} m/s^2 in all {y.size} samples): "
                             "no noise to characterise; is the accelerometer column right?")
    r = sensors.rename_arrays(series_noise(ys, fs_hz, cfg), "accel")
    return {**r, "ieee952": sensors.relabel(r["ieee952"], "accel"),
            "fit": sensors.relabel(r["fit"], "accel"), "sensor": "accel"}


def accel_gmwm(y_ms2: np.ndarray, fs_hz: float, cfg: dict | None = None, ieee: dict | None = None) -> dict:
    """:func:`series_gmwm` of accelerometer samples in m/s^2 (``ieee`` the axis' IEEE 952
    reading, :func:`accel_noise`'s), the implied terms and the parameters' units the
    accelerometer's."""
    g = series_gmwm(y_ms2, fs_hz, cfg, ieee)
    terms = [{**t, "unit": t["unit"].replace("deg/s", "m/s^2")} for t in g["terms"]]
    return {**g, "ieee952": sensors.relabel(g["ieee952"], "accel"), "terms": terms, "sensor": "accel"}


def warm_up() -> None:
    """:func:`imu_noise` of 60 s of a synthetic gyro axis (white noise and a random walk, at
    100 Hz) with two bootstrap replicas, its result dropped: it compiles (or loads) every
    kernel the stage calls on a record, for :func:`gyroakf.common.jit.warmed`."""
    rng = np.random.default_rng(0)
    y = 0.1 * rng.standard_normal(6000) + 1e-3 * np.cumsum(rng.standard_normal(6000))
    imu_noise({"z": y}, {}, 100.0, {"bootstrap_replicas": 2}, {"bootstrap_replicas": 2, "max_gm": 1})


def imu_noise(rates_dps: dict[str, np.ndarray], accels_ms2: dict[str, np.ndarray], fs_hz: float,
              allan_cfg: dict | None = None, gmwm_cfg: dict | None = None, dynamic_cfg: dict | None = None,
              step=None) -> dict:
    """The IMU stage's one function (the pipeline's ``imu_noise`` rule and ``characterize``):
    per gyro axis the Allan analysis (:func:`characterize`), the GMWM
    (:func:`series_gmwm`, the IEEE 952 reading's resolved processes kept among ties) and the
    other WV's fit beside it (:func:`robust_comparison`) and the dynamic Allan deviation with
    the stationarity verdict (:func:`dynamic_allan.series_dynamic`, ``dynamic_cfg``); per
    accelerometer axis
    :func:`accel_noise` and :func:`accel_gmwm` (its reading's processes kept likewise).
    The axes are analysed in numba's number of threads at once (each axis' random draws its
    own: the results do not depend on it; the generator and the compiled kernels release the
    GIL). ``step(name)``, when given, is called as each axis' analysis starts (a progress
    bar). An axis, gyro or accelerometer, may be a list of records of one sensor (pooled; the
    dynamic Allan deviation each record's). Returns {"gyro", "gyro_gmwm", "gyro_dynamic",
    "accel", "accel_gmwm"}, each {axis: result}, in the order of the axes given; a ValueError
    names the axis (the first failing, in that order)."""
    from concurrent.futures import ThreadPoolExecutor

    step = step or (lambda name: None)
    n = sum(r.size for r in records.as_records(next(iter(rates_dps.values()))))

    def gyro(axis, y):
        step(f"axis {axis}, Allan deviation, noise terms and GMWM ({n} samples)")
        try:
            r = characterize({axis: y}, fs_hz, allan_cfg)[axis]
            g = series_gmwm(y, fs_hz, gmwm_cfg, r["ieee952"])
            try:
                g["comparison"] = robust_comparison(y, fs_hz, g, gmwm_cfg)
            except robust_wv.UndefinedScale as e:  # a diagnostic: the classical fit stands (gmwm_notes)
                g["comparison"], g["robust_undefined"] = [], str(e)
            d = dynamic_allan.series_dynamic(y, fs_hz, dynamic_cfg)
        except ValueError as e:  # named once (characterize's constant-axis error names it)
            raise ValueError(str(e) if str(e).startswith(f"axis {axis} ") else f"axis {axis}: {e}") from None
        return r, g, d

    def accel(axis, y):
        step(f"accelerometer axis {axis}, Allan deviation, noise terms and GMWM")
        try:
            r = accel_noise(y, fs_hz, allan_cfg)
            return r, accel_gmwm(y, fs_hz, gmwm_cfg, r["ieee952"]), None
        except ValueError as e:
            raise ValueError(f"accelerometer axis {axis}: {e}") from None

    tasks = [("gyro", axis, gyro, y) for axis, y in rates_dps.items()]
    tasks += [("accel", axis, accel, y) for axis, y in accels_ms2.items()]
    out = {"gyro": {}, "gyro_gmwm": {}, "gyro_dynamic": {}, "accel": {}, "accel_gmwm": {}}
    if numba.config.NUMBA_NUM_THREADS <= 1:  # in this thread, where a profiler sees it
        done = [f(axis, y) for _, axis, f, y in tasks]
    else:
        with ThreadPoolExecutor(numba.config.NUMBA_NUM_THREADS) as pool:
            done = [job.result() for job in [pool.submit(f, axis, y) for _, axis, f, y in tasks]]
    for (kind, axis, _, _), (r, g, d) in zip(tasks, done):
        out[kind][axis], out[f"{kind}_gmwm"][axis] = r, g
        if d is not None:
            out["gyro_dynamic"][axis] = d
    return out


def short_record_notes(result: dict, fs_hz: float, cfg: dict | None = None) -> list[str]:
    """Sentences for the terms of Kalibr's imu.yaml (N, K) and B that one :func:`series_noise`
    result does not resolve, with the record each would need: a term is read from
    ``min_points`` taus of its slope, taus run up to ``max_tau_fraction`` of the record, so
    seeing the ADEV floor past the longest tau read, or K's rise past the minimum, takes a
    record of (that tau) x 10^(min_points / taus_per_decade) / max_tau_fraction. Of several
    records pooled, the taus are the longest record's: its length is the one compared."""
    cfg = {**ALLAN_DEFAULTS, **(cfg or {})}
    n = result.get("n_longest", result["n"])
    frac, t_s = cfg["max_tau_fraction"], n / fs_hz
    rec = "the record is" if n == result["n"] else "the longest record is"
    span = 10 ** (cfg["min_points"] / cfg["taus_per_decade"])  # min_points taus on the log grid
    tau = np.asarray(result["tau_s"])
    i_min = int(np.argmin(result[f"adev_{sensors.SUFFIX[result.get('sensor', 'gyro')]}"]))
    out = []
    b = result["ieee952"]["B"]
    if b["status"] == "upper bound":
        if i_min == tau.size - 1:
            why = (f"the ADEV still falls at the longest tau read, {tau[-1]:.3g} s: its floor needs a "
                   f"record of at least {tau[-1] * span / frac:.3g} s")
        else:
            why = "the record shows no flat region of the ADEV that holds its minimum"
        out.append(f"B <= {b['value']:.3g} {b['unit']} is an upper bound ({why}; {rec} {t_s:.4g} s)")
    if result["ieee952"]["N"]["status"] == "not resolved":
        out.append(f"N not resolved ({result['ieee952']['N']['points']} tau(s) of slope -1/2: other "
                   "noise dominates the short taus; imu.yaml takes N from the joint fit)")
    if result["ieee952"]["K"]["status"] == "not resolved":
        out.append(f"K not resolved ({result['ieee952']['K']['points']} tau(s) of slope +1/2 past the "
                   f"ADEV minimum at {tau[i_min]:.3g} s): reading it needs a record of at least "
                   f"{tau[i_min] * span / frac:.3g} s ({rec} {t_s:.4g} s); imu.yaml takes K "
                   "from the joint fit or its upper bound")
    return out


# The IEEE 952 term of each GMWM process (B, flicker noise, has none: a GM is not flicker).
PROCESS_OF_TERM = {"Q": "QN", "N": "WN", "K": "RW", "R": "DR"}
MIN_RESOLVED_TAUS = 2  # a slope region of two taus: the fewest that show a slope at all


def resolved_processes(ieee: dict) -> tuple[str, ...]:
    """The GMWM processes whose IEEE 952 slope the ADEV shows over at least
    MIN_RESOLVED_TAUS taus (:func:`ieee952.noise_terms`' ``points``)."""
    return tuple(p for t, p in PROCESS_OF_TERM.items()
                 if ieee.get(t, {}).get("points", 0) >= MIN_RESOLVED_TAUS)


def series_gmwm(y_dps: np.ndarray, fs_hz: float, cfg: dict | None = None, ieee: dict | None = None) -> dict:
    """Haar WV and GMWM of rate samples (:func:`gmwm.series_gmwm`) with the config's
    ``gmwm`` keys; ``ieee`` the record's IEEE 952 reading, whose resolved processes
    (:func:`resolved_processes`) are kept among near ties and reported when absent
    (:func:`gmwm_notes`). Raises ValueError for a bad model name or too short a record."""
    cfg = {**GMWM_DEFAULTS, **(cfg or {})}
    y = records.as_input(y_dps)
    n = max(r.size for r in records.as_records(y))
    if n < 64:
        raise ValueError(f"{n} samples give too few wavelet scales for a GMWM fit (64 samples needed)")
    return gmwm.series_gmwm(y, fs_hz, cfg["model"], cfg["max_gm"], cfg["starts"], cfg["bootstrap_replicas"],
                            cfg["weights"], cfg["seed"], interval_kind=cfg["interval"],
                            resolved=resolved_processes(ieee or {}), tie_level=cfg["tie_level"],
                            robust_efficiency=cfg["robust_efficiency"] if cfg["robust"] else None)


def robust_comparison(y_dps: np.ndarray, fs_hz: float, gm: dict, cfg: dict | None = None) -> list[dict]:
    """The other WV's fit beside a :func:`series_gmwm` result: its selected model fitted to the
    robust WV (:mod:`gyroakf.noise.robust_wv`, the config's ``robust_efficiency``) when the result
    is classical, to the classical one when it is robust (started from its estimate; one fit,
    no selection or bootstrap, so it costs a fraction of the GMWM). Rows: process, parameter,
    value (the result's), lo, hi, other (the other fit's), ratio (other / value), within (other
    inside [lo, hi]), other_wv ('robust' or 'classical'). Raises
    :class:`~gyroakf.noise.robust_wv.UndefinedScale` where the robust WV is not defined."""
    cfg = {**GMWM_DEFAULTS, **(cfg or {})}
    robust = gm.get("robust_efficiency") is None
    wv = gmwm.wv_of(records.as_input(y_dps), int(gm["wv"]["level"][-1]),
                    cfg["robust_efficiency"] if robust else None)
    other = gmwm.fit(wv, gm["fit"]["model"], cfg["starts"], cfg["seed"], x0=gm["fit"]["x"])
    rows = []
    for t, (_, _, v) in zip(gm["terms"], gmwm.natural(other["model"], other["x"], fs_hz)):
        rows.append({"process": t["process"], "parameter": t["parameter"], "value": t["value"],
                     "lo": t["lo"], "hi": t["hi"], "other": v, "ratio": v / t["value"],
                     "within": bool(t["lo"] <= v <= t["hi"]),
                     "other_wv": "robust" if robust else "classical"})
    return rows


def records_fits(gm: dict, fs_hz: float, names: list[str], cfg: dict | None = None,
                 level: float = 0.01) -> dict:
    """Beside a :func:`series_gmwm` of several records (a list): each record's WV fitted with
    the pooled model (started from the pooled estimate), its intervals from the same fit of
    that record's WV in the replicas resimulated from the pooled model (the selection's, so
    no record is simulated again), their scatter about the pooled value v0 moved to the
    record's value v (draws x v / v0); and the records' agreement (:func:`records.agreement`, the
    degrees of freedom from those replicas, :func:`records.replica_edf`, else the intervals'
    eta). Returns ``fits`` (rows record, process, parameter, value, lo, hi, unit; the pooled
    fit's rows as record 'pooled') and ``agreement`` (:func:`records.agreement`)."""
    cfg = {**GMWM_DEFAULTS, **(cfg or {})}
    pooled, model, x = gm["wv"], gm["fit"]["model"], gm["fit"]["x"]
    reps = gm.get("replicas") or []
    edf = records.replica_edf(reps) if len(reps) > 2 else None
    rows = [{"record": "pooled", **t} for t in gm["terms"]]
    v0 = np.array([v for _, _, v in gmwm.natural(model, x, fs_hz)])
    for i, name in enumerate(names):
        own = gmwm.fit(records.record_wv(pooled, i), model, cfg["starts"], cfg["seed"], x0=x)
        refits = [gmwm.fit(records.record_wv(r, i), model, 1, cfg["seed"], x0=x)["x"] for r in reps]
        draws = np.array([[v for _, _, v in gmwm.natural(model, xr, fs_hz)] for xr in refits])
        for k, (p, par, v) in enumerate(gmwm.natural(model, own["x"], fs_hz)):
            # the replicas scatter about the pooled value v0: moved to the record's own on a log
            # scale (the error of log v taken as the same there), then the interval's kind
            lo, hi = (gmwm.interval(v, draws[:, k] * v / v0[k], kind=cfg["interval"]) if reps
                      else (np.nan, np.nan))
            rows.append({"record": name, "process": p, "parameter": par, "value": v, "lo": lo, "hi": hi,
                         "unit": gm["terms"][k]["unit"]})
    return {"fits": rows, "agreement": records.agreement(pooled, edf, names, level)}


RECORDS_COLUMNS = {"gmwm_records.csv": ["sensor", "axis", "record", "process", "parameter", "value", "lo",
                                        "hi", "unit"],
                   "records_agreement.csv": ["sensor", "axis", "scale", "tau_s", "records", "statistic",
                                             "dof", "p_value", "p_adjusted"],
                   "bias_repeatability.csv": repeatability.COLUMNS}


def records_tables(gm: dict, fs_hz: float, names: list[str], cfg: dict | None = None,
                   accel_gm: dict | None = None, data: dict | None = None) -> dict:
    """The records' files of a characterisation of several records, {axis: :func:`series_gmwm`
    of a list} of the gyro (``gm``) and of the accelerometer (``accel_gm``, :func:`accel_gmwm`):
    ``gmwm_records.csv`` (sensor, axis, record, process, parameter, value, lo, hi, unit; record
    'pooled' the one model) and ``records_agreement.csv`` (sensor, axis, scale, tau_s, records,
    statistic, dof, p_value, p_adjusted, the records' WV, ratio to the pooled one and interval,
    and a row scale 'overall' with the Holm-Bonferroni p-value; :func:`records_fits`); with
    ``data`` ({"gyro": {axis: records}, "accel": ...}, the samples fitted) also
    ``bias_repeatability.csv`` (:func:`gyroakf.experiments.repeatability.bias_rows`). Of one
    record (``names`` of fewer than two) the tables have their columns and no rows."""
    import pandas as pd

    fits, agree, bias, names = [], [], [], [str(x) for x in names]
    for sensor, fitted in (("gyro", gm), ("accel", accel_gm or {})):
        for axis, g in fitted.items() if len(names) > 1 else ():
            if data is not None:
                bias += [{"sensor": sensor, "axis": axis, **row}
                         for row in repeatability.bias_rows(data[sensor][axis], g, fs_hz, names, sensor)]
            r = records_fits(g, fs_hz, names, cfg)
            fits += [{"sensor": sensor, "axis": axis, **row} for row in r["fits"]]
            ov = r["agreement"]["overall"]
            agree += [{"sensor": sensor, "axis": axis, **{k: v for k, v in row.items() if k != "tau"},
                       "tau_s": row["tau"] / fs_hz} for row in r["agreement"]["scales"]]
            agree.append({"sensor": sensor, "axis": axis, "scale": "overall", "records": len(names),
                          "p_value": ov["p_value"], "p_adjusted": ov["p_value"], "statistic": np.nan,
                          "dof": ov["scales_tested"]})
    cols = RECORDS_COLUMNS["records_agreement.csv"]
    per_record = [k for k in (agree[0] if agree else {}) if k not in cols]  # record_<name>_wv ...
    agree_table = pd.DataFrame(agree, columns=[*cols, *per_record])
    out = {"gmwm_records.csv": pd.DataFrame(fits, columns=RECORDS_COLUMNS["gmwm_records.csv"]),
           "records_agreement.csv": agree_table}
    if data is not None:
        out["bias_repeatability.csv"] = pd.DataFrame(bias, columns=RECORDS_COLUMNS["bias_repeatability.csv"])
    return out


def _overall(table: pd.DataFrame) -> pd.DataFrame:
    """The agreement table's overall row of each sensor axis, with p_axes: its p-value after
    Holm-Bonferroni's adjustment over the sensor axes tested (a verdict on every axis at a
    level holds at that level for all of them together)."""
    ov = table[table.scale == "overall"].copy()
    ov["p_axes"] = records.holm(ov.p_value.to_numpy()) if len(ov) else []
    return ov


def records_notes(table: pd.DataFrame, level: float = 0.01, file: str = "records_agreement.csv") -> list[str]:
    """A sentence per sensor axis whose records disagree (:func:`records_tables`' agreement
    table, read as ``file``; its overall p-value adjusted over the sensor axes below ``level``,
    :func:`_overall`): the scales (tau) where they do, after the Holm-Bonferroni adjustment
    over the scales."""
    out, ov = [], _overall(table)
    tested = int(np.isfinite(ov.p_axes).sum())
    for (sensor, axis), t in table.groupby(["sensor", "axis"], sort=False):
        p = ov[(ov.sensor == sensor) & (ov.axis == axis)].p_axes.iloc[0]
        rows = t[t.scale != "overall"]
        bad = rows[rows.p_adjusted < level]
        if p < level and len(bad):
            name = sensors.AXIS_NAME[sensor]
            over = f"{len(rows)} scales" + (f" and {tested} sensor axes" if tested > 1 else "")
            out.append(f"{name} {axis}: the records disagree (p = {p:.2g}, Holm-Bonferroni over {over}) "
                       f"at tau {', '.join(f'{v:.3g}' for v in bad.tau_s)} s: the pooled model "
                       f"averages different noise ({file})")
    return out


def records_summary(table: pd.DataFrame, n_records: int, level: float = 0.01) -> str:
    """One sentence of how many records were pooled and whether they agree, from
    :func:`records_tables`' agreement table: each sensor axis' overall Holm-Bonferroni p-value,
    adjusted over the sensor axes (:func:`_overall`), against ``level``."""
    if n_records < 2:
        return "one record: no pooling, no agreement test"
    ov = _overall(table)
    untested = [f"{'gyro' if s == 'gyro' else 'accelerometer'} {a}"
                for s, a in zip(*ov[~np.isfinite(ov.p_axes)][["sensor", "axis"]].to_numpy().T)]
    ov = ov[np.isfinite(ov.p_axes)]  # an axis with no scale to test is no test
    if not len(ov):
        return f"{n_records} records of one sensor pooled into one model; no sensor axis had a scale to test"
    bad = ov[ov.p_axes < level]
    names = [f"{'gyro' if s == 'gyro' else 'accelerometer'} {a} (p = {p:.2g})"
             for s, a, p in zip(bad.sensor, bad.axis, bad.p_axes)]
    p = (f"overall p = {ov.p_value.min():.2g}" if len(ov) == 1 else
         f"on all {len(ov)} sensor axes, the smallest overall p {ov.p_axes.min():.2g}")
    over = "the scales" + (f" and the {len(ov)} sensor axes" if len(ov) > 1 else "")
    verdict = (f"they agree ({p}, Holm-Bonferroni over {over}, level {level:g})" if not names else
               f"they disagree on {', '.join(names)} (Holm-Bonferroni over {over}, level {level:g}): "
               "the pooled model averages different noise there")
    skipped = f"; {', '.join(untested)}: no scale to test" if untested else ""
    return f"{n_records} records of one sensor pooled into one model; {verdict}{skipped}"


def gmwm_notes(gm: dict) -> list[str]:
    """Sentences for one :func:`series_gmwm` result: the near ties of its selection (values
    side by side), and each process the IEEE 952 reading resolves that the selected model
    lacks, with the values of the best candidate that has it."""
    out = []
    ties = [r for r in gm["selection"] if r["tie"]]
    if len(ties) > 1:
        out.append("GMWM selection: near tie (WVIC within the noise of the difference, "
                   f"one-sided at {gm['tie_level']:g}) of " + "; ".join(
            f"{r['model']}{' (selected)' if r['selected'] else ''}: dWVIC {r['delta_wvic']:.3g} "
            f"+- {r['delta_sd']:.2g} [{r['values']}]" for r in ties))
    for m in gm.get("missing", []):
        term = next(t for t, p in PROCESS_OF_TERM.items() if p == m["process"])
        has = (f"the best candidate with it, {m['model']} (dWVIC {m['delta_wvic']:.3g} +- "
               f"{m['delta_sd']:.2g}): {m['values']}" if m["model"] else "no candidate has it")
        out.append(f"the ADEV shows the {term} slope but the selected GMWM model {gm['model']} has no "
                   f"{m['process']}; {has}")
    if "robust_undefined" in gm:
        out.append(f"no robust WV's fit beside this one: {gm['robust_undefined']}")
    rows = gm.get("comparison", [])
    apart = [r for r in rows if not r["within"] and np.isfinite(r["lo"])]
    if apart:
        kind = rows[0]["other_wv"]
        out.append(f"the {kind} WV's fit of {gm['model']} differs from this one outside its intervals: "
                   + "; ".join(
            f"{r['process']} {r['parameter']} {r['other']:.4g} vs {r['value']:.4g} (x{r['ratio']:.3g})"
            for r in apart) + (" -- the wavelet coefficients are not Gaussian at the scales these parameters "
                               "rest on: outlier bursts the spike check passes, or a slow drift that is no "
                               "random process; --robust fits the robust WV" if kind == "robust" else ""))
    return out


ROBUST_TABLE_COLUMNS = ["axis", "process", "parameter", "value", "lo", "hi", "other", "ratio", "within",
                        "other_wv"]


def robust_table(gm: dict) -> pd.DataFrame:
    """The classical and robust fits side by side per axis (:func:`robust_comparison`): axis,
    process, parameter, value, lo, hi, other, ratio, within, other_wv."""
    import pandas as pd

    rows = [{"axis": axis, **row} for axis, r in gm.items() for row in r.get("comparison", [])]
    # rows name their own columns; with none (no axis has a robust WV) the header still says them
    return pd.DataFrame(rows) if rows else pd.DataFrame(columns=ROBUST_TABLE_COLUMNS)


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


def adev_table(results: dict, by: tuple[str, ...] = ("axis",), sensor: str = "gyro") -> pd.DataFrame:
    """The ADEV curves in deg/h (an accelerometer's in m/s^2) with their intervals: the labels
    ``by`` (as in :func:`terms_table`), tau_s, adev_dph, lo_dph, hi_dph (adev_ms2 ...), edf."""
    import pandas as pd

    cols = ("adev", "lo", "hi")
    out, scale = ("dph", DPH_PER_DPS) if sensor == "gyro" else ("ms2", 1.0)
    src = sensors.SUFFIX[sensor]
    frames = [pd.DataFrame({**_labels(key, by), "tau_s": r["tau_s"],
                            **{f"{k}_{out}": np.asarray(r[f"{k}_{src}"]) * scale for k in cols},
                            "edf": r["edf"]}) for key, r in results.items()]
    return pd.concat(frames, ignore_index=True)


WV_SUFFIX = {"gyro": "dps2", "accel": "m2ps4"}  # (deg/s)^2, (m/s^2)^2


def wavelet_table(gm: dict, sensor: str = "gyro") -> pd.DataFrame:
    """Haar WV per axis: axis, scale (level j; tau = 2^j samples), tau_s, wv_dps2, lo_dps2,
    hi_dps2 (an accelerometer's wv_m2ps4 ...), n_coef (coefficients without boundary, M_j)."""
    import pandas as pd

    u = WV_SUFFIX[sensor]
    return pd.concat([pd.DataFrame({"axis": axis, "scale": r["wv"]["level"],
                                    "tau_s": r["wv"]["tau"] / r["fs_hz"], f"wv_{u}": r["wv"]["wv"],
                                    f"lo_{u}": r["wv"]["lo"], f"hi_{u}": r["wv"]["hi"],
                                    "n_coef": r["wv"]["n_coef"]}) for axis, r in gm.items()],
                     ignore_index=True)


def gmwm_terms_table(gm: dict) -> pd.DataFrame:
    """The selected model's parameters per axis: axis, process, parameter, value, lo, hi, unit,
    max_share (the largest share of the model's WV the process has at any scale)."""
    import pandas as pd

    return pd.DataFrame([{"axis": axis, **row} for axis, r in gm.items() for row in r["terms"]],
                        columns=["axis", "process", "parameter", "value", "lo", "hi", "unit", "max_share"])


def gmwm_selection_table(gm: dict) -> pd.DataFrame:
    """Every candidate per axis: axis, model, n_params, objective, optimism, wvic, delta_wvic, selected."""
    import pandas as pd

    return pd.DataFrame([{"axis": axis, **row} for axis, r in gm.items() for row in r["selection"]])


def comparison_table(results: dict, gm: dict, sensor: str = "gyro") -> pd.DataFrame:
    """Per axis and IEEE 952 term, the graphical reading, the Allan joint fit and the terms the
    GMWM model implies (:func:`gmwm.ieee952_equivalents`, with bootstrap intervals), side by
    side: axis, term, unit, then value, lo, hi of each estimator (NaN where it has none). B
    has no GMWM value (a GM is not flicker noise); the GMs are in gmwm_terms.csv."""
    import pandas as pd

    rows = []
    for axis, r in results.items():
        g = gm.get(axis)
        eq = g["ieee952"] if g is not None else {}
        for term in "QNBKR":
            row = {"axis": axis, "term": term, "unit": sensors.UNITS[sensor][term]}
            for method in ("ieee952", "fit"):
                v = r[method].get(term, {})
                row |= {f"{method}_{b}": v.get(b, np.nan) for b in ("value", "lo", "hi")}
            row |= {f"gmwm_{b}": eq.get(term, {}).get(b, np.nan) for b in ("value", "lo", "hi")}
            row["gmwm_model"] = g["model"] if g is not None else ""
            rows.append(row)
    return pd.DataFrame(rows)


def slope_line(term: dict, name: str, n_points: int = 20,
               sensor: str = "gyro") -> tuple[np.ndarray, np.ndarray]:
    """The IEEE 952 fixed-slope line of one read term over the taus it was read on, as
    (tau_s, adev_dph) (an accelerometer's adev in m/s^2): sigma(tau) = sigma(tau0) (tau /
    tau0)^slope with sigma(tau0) the term's value in base units (B: the flat line at
    FLICKER_ADEV B). Empty where not read."""
    if not np.isfinite(term["value"]) or not np.isfinite(term.get("tau_lo_s", np.nan)):
        return np.empty(0), np.empty(0)
    tau = np.geomspace(term["tau_lo_s"], max(term["tau_hi_s"], term["tau_lo_s"] * 1.01), n_points)
    if name == "B":
        return tau, np.full(tau.size, term["value"] * FLICKER_ADEV)
    slope, tau0, _, _, _ = ieee952.TERMS[name]
    plotted = DPH_PER_DPS if sensor == "gyro" else 1.0
    return tau, term["value"] / sensors.FACTOR[sensor][name] * (tau / tau0) ** slope * plotted


def outputs(results: dict[str, dict], fs_hz: float, sensor: str = "",
            rostopic: str | None = None, gm: dict | None = None, accel: dict | None = None,
            accel_gm: dict | None = None, band_s: tuple[float, float] | None = None) -> dict:
    """Everything a characterisation writes, by file name: the noise-term and ADEV tables,
    Kalibr's imu.yaml and its per-axis intervals, the ADEV figure with slope lines; with
    ``gm`` ({axis: :func:`series_gmwm`}) also the wavelet-variance, GMWM term, selection and
    comparison tables and the WV figure. ``accel`` ({axis: :func:`accel_noise`}) and
    ``accel_gm`` ({axis: :func:`accel_gmwm`}) add the accelerometer's tables (``accel_*``),
    its keys in imu.yaml and its panels in the figures; ``band_s`` (lo, hi in s) the
    Kalibr pair that bounds each ADEV over that band (:func:`kalibr.bounding_model`)."""
    import pandas as pd

    from gyroakf.noise import kalibr

    from . import plotting

    gm = {axis: {**r, "fs_hz": fs_hz} for axis, r in (gm or {}).items()}
    accel = accel or {}
    accel_gm = {axis: {**r, "fs_hz": fs_hz} for axis, r in (accel_gm or {}).items()}
    tables = [kalibr.kalibr_table(results, gm, "gyro", band_s)]
    if accel:
        tables.append(kalibr.kalibr_table(accel, accel_gm, "accel", band_s))
    table = pd.concat(tables, ignore_index=True)

    def lines(res, kind):
        return {axis: {name: slope_line(v, name, sensor=kind) for name, v in r["ieee952"].items()
                       if name in "QNBKR"} for axis, r in res.items()}

    title = f"Allan deviation{f', {sensor}' if sensor else ''}: IEEE 952 lines where each term was read"
    files = {"noise_terms.csv": terms_table(results), "allan_deviation.csv": adev_table(results),
             "imu.yaml": kalibr.imu_yaml(table, fs_hz, sensor, rostopic), "imu_intervals.csv": table,
             "allan_deviation.png": plotting.allan_slopes(results, lines(results, "gyro"), title,
                                                          accel, lines(accel, "accel"))}
    if accel:
        files |= {"accel_noise_terms.csv": terms_table(accel),
                  "accel_allan_deviation.csv": adev_table(accel, sensor="accel")}
    if gm:
        files |= {"wavelet_variance.csv": wavelet_table(gm), "gmwm_terms.csv": gmwm_terms_table(gm),
                  "gmwm_selection.csv": gmwm_selection_table(gm),
                  "noise_model_comparison.csv": comparison_table(results, gm),
                  "gmwm_robust_comparison.csv": robust_table(gm),
                  "wavelet_variance.png": plotting.wavelet_variance(
                      gm, f"Haar wavelet variance{f', {sensor}' if sensor else ''} and the GMWM model",
                      accel_gm)}
    if accel_gm:
        files |= {"accel_wavelet_variance.csv": wavelet_table(accel_gm, "accel"),
                  "accel_gmwm_terms.csv": gmwm_terms_table(accel_gm),
                  "accel_gmwm_selection.csv": gmwm_selection_table(accel_gm),
                  "accel_noise_model_comparison.csv": comparison_table(accel, accel_gm, "accel")}
    return files
