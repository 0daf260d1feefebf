"""``gyroakf characterize``: noise terms and Kalibr imu.yaml of a static log, no manifest.

    gyroakf characterize --input imu0/data.csv --format euroc --output-dir out
    gyroakf characterize --input bag/ --format rosbag --topic /imu0 --output-dir out
    gyroakf characterize --input log.csv --gyro-column gx,gy,gz --fs 100 --output-dir out

A log with time stamps (EuRoC, a ROS bag, a --time-column) gives its own sample rate, the
median time step (the jitter is printed); --fs is then optional and, given, checked
against the stamps. Without stamps --fs is required.

Writes to the output directory: allan_deviation.png (ADEV per axis with the IEEE 952 lines),
noise_terms.csv (reading and joint fit, with intervals), allan_deviation.csv, imu.yaml
(Kalibr) and imu_intervals.csv; and the wavelet variance and GMWM noise model
(docs/gmwm.md): wavelet_variance.csv/.png, gmwm_terms.csv, gmwm_selection.csv,
noise_model_comparison.csv, gmwm_robust_comparison.csv (the classical and robust WV's fits
side by side); and per gyro axis the dynamic Allan deviation (a sliding-window ADEV) and the
test of whether the noise is stationary: dynamic_allan.csv/.png, stationarity.csv, with a
warning naming the stationary part when it is not (of several records, each record's). The
log is read with the manifest readers, so a bad log stops with the same one-line error;
nothing is written then. Each axis gets the pipeline's data checks
(:func:`gyroakf.io.checks.check_log`; units, spikes, bursts, stuck values, bias steps, a
changing noise level), their warnings printed as the ingest job logs them.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np

from gyroakf.common.errors import DataError
from gyroakf.common.units import MS_PER_S, S_PER_H, US_PER_S
from gyroakf.experiments import characterize, dynamic_allan, planning, repeatability, thermal
from gyroakf.io import checks, ingest, quality
from gyroakf.io.readers import column_spec, read_log, sample_place
from gyroakf.io.results import save_figure, write_csv, write_text
from gyroakf.noise import gmwm, kalibr, records, sensors, temperature

from . import progress

AXES = ("x", "y", "z")
SENSORS = ("gyro", "accel")


def add_parser(sub, formatter_class):
    """The subcommand's own options; the reader options are added by the caller (the same
    as ``filter``'s)."""
    c = sub.add_parser("characterize", help="Allan noise terms and Kalibr imu.yaml of a static log",
                       description=__doc__.splitlines()[0], formatter_class=formatter_class)
    c.add_argument("--input", required=True, action="append",
                   help="CSV (.gz too), EuRoC imu0/data.csv, ROS 1 bag or ROS 2 bag folder, .npy; given "
                   "several times, records of one sensor fitted as one (pooled wavelet and Allan "
                   "variance; the records' agreement, gyro and accelerometer axes, in records_agreement.csv)")
    c.add_argument("--output-dir", required=True, help="folder for the figure, tables and imu.yaml")
    c.add_argument("--axes", default=None,
                   help="comma-separated axes; EuRoC and bags: x,y,z unless --axis names one; "
                   "delimited/npy: one name per --gyro-column (z for one column, x,y,z for three)")
    c.add_argument("--sensor", default="", help="sensor name for the figure and imu.yaml")
    c.add_argument("--bootstrap-replicas", type=int,
                   default=characterize.ALLAN_DEFAULTS["bootstrap_replicas"],
                   help="records synthesised for the joint fit's intervals")
    c.add_argument("--noise-model", default="auto",
                   help='GMWM noise model: "auto" (selected by WVIC) or a sum such as "WN+GM+RW" '
                   "(processes WN, QN, RW, DR, GM; GM may repeat: 2GM)")
    c.add_argument("--gmwm-replicas", type=int, default=characterize.GMWM_DEFAULTS["bootstrap_replicas"],
                   help="records resimulated for the GMWM parameters' intervals")
    c.add_argument("--sensors", default=None,
                   help="comma-separated sensors to analyse, of gyro and accel; default: every sensor "
                   "the log carries (EuRoC and bags: both; delimited/npy: accel with --accel-column)")
    c.add_argument("--accel-column", default=None,
                   help="accelerometer columns of a delimited or npy log, one per axis (names or "
                   "0-based indices, comma-separated; the axes as for --gyro-column)")
    c.add_argument("--accel-unit", choices=["auto", "ms2", "g"], default="auto",
                   help="unit of the accelerometer columns: m/s^2 or g; auto decides from the static "
                   "magnitude of gravity (9.81 or 1), and a declared unit the data contradict is an error "
                   "(EuRoC and ROS bags are always m/s^2)")
    c.add_argument("--kalibr-band-s", default=None, metavar="LO:HI",
                   help="averaging times (s) over which the inflated Kalibr values bound the ADEV; "
                   f"default: the sample period to {kalibr.BAND_HI_S:g} s")
    c.add_argument("--keep-hold", action="store_true",
                   help="analyse every logged sample of a held log (a sensor updating every h-th "
                   "logged sample); by default it is decimated to the sensor's samples, one per hold")
    c.add_argument("--robust", action="store_true",
                   help="fit the GMWM to the robust wavelet variance (outlier bursts); the classical "
                   "fit is written beside it either way (gmwm_robust_comparison.csv)")
    t = c.add_argument_group("temperature and record plan")
    t.add_argument("--temperature-column", default=None,
                   help="temperature column of a delimited, EuRoC-layout or npy log (name or 0-based index): "
                   "each axis's bias is fitted against it (temperature_model.csv/.png)")
    t.add_argument("--temperature-topic", default=None,
                   help="ROS bag: a sensor_msgs/Temperature topic, interpolated onto the Imu stamps")
    t.add_argument("--temperature-unit", choices=["auto", "degC", "K"], default="auto",
                   help="unit of the temperature; auto decides from the values, and a declared unit the "
                   "values contradict is an error")
    t.add_argument("--temperature-compensate", action="store_true",
                   help="remove each axis's fitted bias(T) before the noise analysis, and write how the "
                   "terms and Kalibr values change (temperature_compensation.csv)")
    t.add_argument("--plan", action="store_true",
                   help="print the record plan of every term (record_plan.csv is always written; without "
                   "--plan only the terms this record does not resolve are printed)")
    t.add_argument("--plan-precision", type=float, default=0.1,
                   help="relative half-width (68 %% interval) the record plan reads each term to")
    return c


def has_stamps(a) -> bool:
    """Whether the log's samples carry time stamps (the rate can then be read from them)."""
    return a.format in ("euroc", "rosbag") or a.time_column is not None


def read_axes(a) -> tuple[dict, float]:
    """({axis: rate_dps}, sample rate in Hz): the gyro of :func:`read_records`."""
    rates, _, fs, _ = read_records(a)
    return rates, fs


def chosen_sensors(a) -> tuple[str, ...]:
    """The sensors to analyse: --sensors, else every one the log carries (EuRoC and bags
    carry both; a delimited or npy log an accelerometer when --accel-column names it)."""
    if a.sensors is None:
        carried = a.format in ("euroc", "rosbag") or getattr(a, "accel_column", None) is not None
        return SENSORS if carried else ("gyro",)
    chosen = tuple(s.strip() for s in a.sensors.split(","))
    if "gyro" not in chosen or not set(chosen) <= set(SENSORS) or len(set(chosen)) != len(chosen):
        raise DataError(f"{a.input}: --sensors takes gyro or gyro,accel (the gyro is always analysed; "
                        f"got {a.sensors})")
    if "accel" in chosen and a.format in ("delimited", "npy") and a.accel_column is None:
        raise DataError(f"{a.input}: --sensors accel needs --accel-column for a {a.format} log")
    return chosen


def band(a, fs_hz: float) -> tuple[float, float]:
    """The Kalibr band (lo, hi) in s: --kalibr-band-s LO:HI, else the sample period to
    :data:`kalibr.BAND_HI_S`."""
    if getattr(a, "kalibr_band_s", None) is None:
        return kalibr.default_band(fs_hz)
    try:
        lo, hi = (float(x) for x in a.kalibr_band_s.split(":"))
    except ValueError:
        raise DataError(f"--kalibr-band-s: expected LO:HI in seconds, not {a.kalibr_band_s!r}") from None
    if not 0 < lo < hi:
        raise DataError(f"--kalibr-band-s: need 0 < LO < HI (got {a.kalibr_band_s})")
    return lo, hi


def read_sensors(a) -> tuple[dict, dict, float, np.ndarray | None]:
    """({axis: rate_dps}, {axis: accel_ms2}, sample rate in Hz, temperature in degC or None),
    every axis of both sensors read in one pass by the manifest readers; the rate is --fs, or
    the time stamps' when --fs is not given (printed). The accelerometer's unit is
    --accel-unit checked against gravity (:func:`checks.accel_unit`), the temperature's
    --temperature-unit against its values (:func:`read_temperature`); each axis gets the data
    checks."""
    if a.fs is None and not has_stamps(a):
        raise DataError(f"{a.input}: --fs is required (the sample rate; checked against the time stamps)")
    if a.format == "rosbag" and a.topic is None:
        raise DataError(f"{a.input}: --topic is required for ROS bags")
    columns = [column_spec(c) for c in a.gyro_column.split(",")]
    per_column = a.format in ("delimited", "npy")
    if a.axes and a.axis:
        raise DataError(f"{a.input}: give --axes or --axis, not both")
    if a.axes or a.axis:
        axes = (a.axes or a.axis).split(",")
    elif per_column:
        axes = {1: ["z"], 3: list(AXES)}.get(len(columns), [str(c) for c in columns])
    else:
        axes = list(AXES)
    if not per_column and not set(axes) <= set(AXES):
        raise DataError(f"{a.input}: --axes must name x, y or z for the {a.format} reader (got {a.axes})")
    if len(set(axes)) != len(axes):
        raise DataError(f"{a.input}: an axis is named twice in --axes ({a.axes})")
    which = chosen_sensors(a)
    accel_axes, accel_cols = [], None
    if "accel" in which and per_column:
        accel_cols = [column_spec(c) for c in a.accel_column.split(",")]
        accel_axes = {1: ["z"], 3: list(AXES)}.get(len(accel_cols), [str(c) for c in accel_cols])
    elif "accel" in which:
        accel_axes = list(axes)
    reader = {"format": a.format, "delimiter": a.delimiter, "header": not a.no_header,
              "gyro_column": columns if len(columns) > 1 else columns[0],
              "time_column": column_spec(a.time_column) if a.time_column else None,
              "time_tick_s": a.time_tick, "topic": a.topic, "accel_axes": accel_axes,
              "accel_column": accel_cols, "accel_unit": getattr(a, "accel_unit", "auto"),
              **temperature_reader(a)}
    progress.reading(a.input, a.quiet)
    log = read_log(a.input, reader, a.fs, a.unit, min_samples=100, axis=axes[0], axes=axes)
    if a.fs is None:
        print(f"{a.input}: {log['fs_hz']:.6g} Hz from the time stamps (median step "
              f"{log['time_step_s'] * MS_PER_S:.6g} ms; jitter {log['jitter_s'] * US_PER_S:.3g} us RMS, "
              f"{log['max_jitter_s'] * US_PER_S:.3g} us at most)")
    rates = {axes[0]: log["rate_dps"]} | {ax: log[f"rate_{ax}_dps"] for ax in axes[1:]}
    fs = a.fs or log["fs_hz"]
    accels = {}
    if accel_axes and a.sensors is None and not any(np.ptp(log[f"accel_{ax}"]) > 0 for ax in accel_axes):
        # a gyro-only driver fills sensor_msgs/Imu's linear_acceleration with zeros
        print(f"{a.input}: the accelerometer is constant on every axis: analysing the gyro only")
        accel_axes = []
    if accel_axes:
        accels = checks.accel_ms2(a.input, log, reader, accel_axes)
    series = [(f"axis {ax}", y, a.unit) for ax, y in rates.items()] + [
        (f"accelerometer axis {ax}", y, "ms2") for ax, y in accels.items()]
    for name, y, unit in series:  # the pipeline's checks; the axis named where there are several
        found = checks.check_log(a.input if len(series) == 1 else f"{a.input}: {name}", y, log["t_s"], fs,
                                 unit, "long", lambda k: sample_place(reader, k))
        for msg in found["warnings"]:
            print(f"warning: {msg}", file=sys.stderr)
    temp_degc = read_temperature(a, log)
    if not getattr(a, "keep_hold", False):
        held = next(iter(rates.values()))
        rates, accels, fs_modelled, msgs = ingest.decimate_sensors(a.input, fs, log["t_s"], rates, accels)
        for k, msg in enumerate(msgs):
            print(f"warning: {msg}" if k else msg, file=sys.stderr if k else sys.stdout)
        if fs_modelled != fs and temp_degc is not None:  # the temperature sampled with the sensor
            h, phase, _ = quality.hold_grid(held)
            temp_degc = temp_degc[phase::h]
        fs = fs_modelled
    return rates, accels, fs, temp_degc


def temperature_reader(a) -> dict:
    """The reader keys of --temperature-column / --temperature-topic (a bag's is a topic, any
    other log's a column); DataError for the one the format has not."""
    col, topic = getattr(a, "temperature_column", None), getattr(a, "temperature_topic", None)
    if col is not None and a.format == "rosbag":
        raise DataError(f"{a.input}: a ROS bag's temperature is a topic: give --temperature-topic, "
                        "not --temperature-column")
    if topic is not None and a.format != "rosbag":
        raise DataError(f"{a.input}: --temperature-topic is for ROS bags; a {a.format} log's temperature is "
                        "a --temperature-column")
    if getattr(a, "temperature_compensate", False) and col is None and topic is None:
        raise DataError(f"{a.input}: --temperature-compensate needs --temperature-column (or, for a bag, "
                        "--temperature-topic)")
    return {"temperature_column": column_spec(col), "temperature_topic": topic}


def read_temperature(a, log: dict) -> np.ndarray | None:
    """The log's temperature in degC (None without one): its unit --temperature-unit checked
    against the values (:func:`temperature.temperature_unit`); a DataError names the file and
    the column or topic."""
    if "temperature" not in log:
        return None
    where = (f"temperature topic {a.temperature_topic}" if a.format == "rosbag"
             else f"temperature column {a.temperature_column}")
    try:
        unit = temperature.temperature_unit(log["temperature"], a.temperature_unit)
    except ValueError as e:
        raise DataError(f"{a.input}: {where}: {e}") from None
    t = temperature.to_degc(log["temperature"], unit)
    print(f"{a.input}: {where}: {unit}, {t.min():.4g} to {t.max():.4g} degC")
    return t


def thermal_stage(a, rates: dict, accels: dict, temp_degc: np.ndarray, fs: float, cfg: dict, stages):
    """Each axis's bias against temperature (:func:`thermal.fit_axes`; its table and figure by
    file name) and, with --temperature-compensate, the axes with it removed and the Allan
    analysis of the axes as read (for temperature_compensation.csv). Returns (rates, accels,
    files, before: {(sensor, axis): result}, empty without compensation)."""
    source = ", ".join(a.input)
    series = {("gyro", ax): y for ax, y in rates.items()} | {("accel", ax): y for ax, y in accels.items()}
    try:
        fits = thermal.fit_axes(series, temp_degc, fs)
    except ValueError as e:
        raise DataError(f"{source}: temperature fit: {e}") from None
    for (sensor, axis), f in fits.items():
        to_b, unit = sensors.FACTOR[sensor]["B"], sensors.UNITS[sensor]["B"]
        print(f"{source}: {'gyro' if sensor == 'gyro' else 'accelerometer'} axis {axis}: bias against "
              f"temperature, order {f['order']}: {f['change'] * to_b:+.4g} {unit} from "
              f"{f['t_min_degc']:.4g} to {f['t_max_degc']:.4g} degC "
              f"[{f['change_lo'] * to_b:+.4g}, {f['change_hi'] * to_b:+.4g}]")
    files = {"temperature_model.csv": thermal.temperature_table(fits),
             "temperature_model.png": thermal.temperature_figure(
                 series, temp_degc, fits, f"Bias against temperature{f', {a.sensor}' if a.sensor else ''}")}
    if not a.temperature_compensate:
        return rates, accels, files, {}
    before = {}
    for (sensor, axis), y in series.items():
        stages.step(f"characterize: {sensor} axis {axis}, Allan analysis before the thermal compensation")
        try:
            before[(sensor, axis)] = (characterize.characterize({axis: y}, fs, cfg)[axis] if sensor == "gyro"
                                      else characterize.accel_noise(y, fs, cfg))
        except ValueError as e:
            raise DataError(f"{source}: {sensor} axis {axis}: {e}") from None
    comp = thermal.compensated(series, temp_degc, fits)
    return ({ax: comp[("gyro", ax)] for ax in rates}, {ax: comp[("accel", ax)] for ax in accels}, files,
            before)


def print_compensation(table) -> None:
    """The bias instability and Kalibr's values before and after the thermal compensation."""
    kalibr_keys = table["quantity"].str.contains("scope_|meter_")
    keep = ((table["method"] == "ieee952") & (table["quantity"] == "B")) | kalibr_keys
    for _, r in table[keep].iterrows():
        print(f"temperature compensation: {r['sensor']} axis {r['axis']}: {r['quantity']} ({r['method']}) "
              f"{r['value_before']:.4g} -> {r['value_after']:.4g} {r['unit']} (x{r['ratio']:.3g})")


RATE_TOLERANCE = 1e-3  # records' rates from their stamps agree to their jitter, far inside this


def read_records(a) -> tuple[dict, dict, float, np.ndarray | None]:
    """:func:`read_sensors` of each --input: one log as it gives, several records of one
    sensor as {axis: [samples of each record]} for both sensors. DataError naming the files
    when their rates (after any decimation) differ by more than RATE_TOLERANCE or their axes
    differ, and, before any is read, when a file is listed twice or a temperature is asked of
    several records (its fit is of one record)."""
    source = ", ".join(a.input)
    if len(set(a.input)) < len(a.input):
        raise DataError(f"{source}: a record is listed twice in --input")
    if len(a.input) > 1 and (getattr(a, "temperature_column", None) or getattr(a, "temperature_topic", None)):
        raise DataError(f"{source}: the bias against temperature is fitted on one record; "
                        "characterise the records apart for it")
    reads = {p: read_sensors(argparse.Namespace(**{**vars(a), "input": p})) for p in a.input}
    if len(reads) == 1:
        return next(iter(reads.values()))

    def axes(g, acc):
        return f"gyro {', '.join(g) or 'none'}; accelerometer {', '.join(acc) or 'none'}"

    (first, (g0, acc0, fs, _)), *rest = reads.items()
    for p, (g, acc, f, _) in rest:
        if abs(f - fs) > RATE_TOLERANCE * fs:
            raise DataError(f"{first}, {p}: records of one sensor at different rates ({fs:.6g} and "
                            f"{f:.6g} Hz): characterise them apart")
        if list(g) != list(g0) or list(acc) != list(acc0):
            raise DataError(f"{first}, {p}: records with different axes ({axes(g0, acc0)} against "
                            f"{axes(g, acc)})")
    return ({ax: [r[0][ax] for r in reads.values()] for ax in g0},
            {ax: [r[1][ax] for r in reads.values()] for ax in acc0}, fs, None)


def check_output_dir(out: Path) -> None:
    """DataError unless ``out`` is a writable folder or can be made as one (its nearest
    existing parent a writable folder); nothing is created."""
    if out.exists() and not out.is_dir():
        raise DataError(f"{out}: --output-dir is a file, not a folder")
    parent = next(p for p in [out, *out.parents] if p.exists())
    if not parent.is_dir():
        raise DataError(f"{out}: cannot create the output folder (Not a directory)")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise DataError(f"{out}: the output folder is not writable" if parent == out else
                        f"{out}: cannot create the output folder ({parent} is not writable)")


def run(a) -> None:
    if a.noise_model != "auto":
        try:
            gmwm.parse_model(a.noise_model)
        except ValueError as e:
            raise DataError(f"--noise-model: {e}") from None
    rates, accels, fs, temp_degc = read_records(a)
    source = ", ".join(a.input)
    band_s = band(a, fs)
    if not 0 < a.plan_precision < 1:
        raise DataError(f"--plan-precision: a relative half-width between 0 and 1, not {a.plan_precision:g}")
    out = Path(a.output_dir)
    check_output_dir(out)  # before the work, which can take minutes
    n = sum(r.size for r in records.as_records(next(iter(rates.values()))))
    cfg = {"bootstrap_replicas": a.bootstrap_replicas}
    gm_cfg = {"model": a.noise_model, "bootstrap_replicas": a.gmwm_replicas, "robust": a.robust}
    thermal_steps = (1 + (len(rates) + len(accels)) * a.temperature_compensate) * (temp_degc is not None)
    with progress.Stages(len(rates) + len(accels) + 2 + thermal_steps, n, a.quiet) as stages:
        thermal_files, before = {}, {}
        if temp_degc is not None:
            stages.step("characterize: bias against temperature")
            rates, accels, thermal_files, before = thermal_stage(a, rates, accels, temp_degc, fs, cfg, stages)
        try:
            done = characterize.imu_noise(rates, accels, fs, cfg, gm_cfg,
                                          step=lambda name: stages.step(f"characterize: {name}"))
        except ValueError as e:
            raise DataError(f"{source}: {e}") from None
        results, gm, acc, acc_gm = done["gyro"], done["gyro_gmwm"], done["accel"], done["accel_gmwm"]
        dyn = done["gyro_dynamic"]
        stages.step("characterize: tables, imu.yaml and figure")
        for name, res, sensor in (("axis", results, "gyro"), ("accelerometer axis", acc, "accel")):
            for axis, r in res.items():  # before the tables, so that no other error is blamed on it
                if kalibr.band_taus(r, band_s, sensor)[0].size == 0:
                    raise DataError(f"{source}: --kalibr-band-s {band_s[0]:g}:{band_s[1]:g}: no Allan tau "
                                    f"of {name} {axis} in the band (its taus: {r['tau_s'][0]:.3g} to "
                                    f"{r['tau_s'][-1]:.3g} s)")
        files = characterize.outputs(results, fs, a.sensor, a.topic if a.format == "rosbag" else None,
                                     gm, acc, acc_gm, band_s)
        by_sensor = {("gyro", ax): r for ax, r in results.items()} | {("accel", ax): r
                                                                      for ax, r in acc.items()}
        plan = planning.plan_table(by_sensor, fs, a.plan_precision,
                                   characterize.ALLAN_DEFAULTS["max_tau_fraction"])
        files |= thermal_files | {"record_plan.csv": plan}
        if before:
            files["temperature_compensation.csv"] = thermal.compensation_table(before, by_sensor, fs, band_s)
        files |= dynamic_allan.outputs(dyn, a.sensor, a.input)
        if len(a.input) > 1:  # the records' own fits and their agreement, beside the pooled one
            files |= characterize.records_tables(gm, fs, a.input, gm_cfg, acc_gm,
                                                 {"gyro": rates, "accel": accels})
            print(f"{source}: {characterize.records_summary(files['records_agreement.csv'], len(a.input))}")
            for note in characterize.records_notes(files["records_agreement.csv"]):
                print(f"warning: {source}: {note}", file=sys.stderr)
            for note in repeatability.bias_notes(files["bias_repeatability.csv"],
                                                 stationarity=files["stationarity.csv"]):
                print(f"{source}: {note}")
        stages.step(f"characterize: writing {out}")
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise DataError(f"{out}: cannot create the output folder ({e.strerror})") from None
        for name, obj in files.items():
            if name.endswith(".csv"):
                write_csv(out / name, obj)
            elif name.endswith(".png"):
                save_figure(obj, out / name)
            else:
                write_text(out / name, obj)
    for name, res, fits in (("axis", results, gm), ("accelerometer axis", acc, {})):
        for axis, r in res.items():
            gm_notes = characterize.gmwm_notes(fits[axis]) if axis in fits else []
            dyn_notes = dynamic_allan.notes(dyn[axis], a.input) if name == "axis" else []
            for note in dyn_notes + characterize.short_record_notes(r, fs) + gm_notes:
                print(f"warning: {source}: {name} {axis}: {note}", file=sys.stderr)
    for line in planning.plan_lines(plan, a.plan):
        print(f"plan: {line}")
    if before:
        print_compensation(files["temperature_compensation.csv"])
    print(f"{out}: {', '.join(files)} (axes {', '.join(rates)}; {n} samples, {n / fs / S_PER_H:.2f} h)")
    print(files["imu.yaml"].split("\n\n", 1)[1], end="")
