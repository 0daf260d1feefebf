"""Noise terms of every axis of the static or long logs (Allan and GMWM; several records of one
sensor pooled, their agreement and own fits beside), gyro and, when the
manifest reads it, accelerometer, Kalibr's imu.yaml, and the dynamic Allan deviation with the
stationarity verdict of each gyro axis."""
import logging

import pandas as pd

from gyroakf.common import jit
from gyroakf.common.errors import DataError
from gyroakf.common.units import samples
from gyroakf.experiments import characterize, dynamic_allan, repeatability
from gyroakf.io.ingest import modelled_rate_hz
from gyroakf.io.results import read_npz, save_figure, write_csv, write_json, write_text
from gyroakf.noise import allan, kalibr, records, wavelet
from gyroakf.pipeline.rulekit import run

# the accelerometer's tables of a dataset without one: the columns, no rows
ACCEL_EMPTY = {"accel_noise_terms.csv": ["axis", "method", "term", "value", "lo", "hi", "points", "unit",
                                         "tau_lo_s", "tau_hi_s", "status", "alt_value", "alt_lo", "alt_hi",
                                         "alt_unit", "fitted"],
               "accel_allan_deviation.csv": ["axis", "tau_s", "adev_ms2", "lo_ms2", "hi_ms2", "edf"],
               "accel_gmwm_terms.csv": ["axis", "process", "parameter", "value", "lo", "hi", "unit",
                                        "max_share"]}


def read_records(smk) -> tuple[dict, dict, float]:
    """({axis: rate_dps}, {axis: accel_ms2}, modelled rate) of the IMU stage's logs, each with
    its burn-in removed: one log's arrays, several records of one sensor as lists (records
    pooled). DataError naming the manifest and the logs when they are modelled at different
    rates (a held log decimated beside logs that are not); their axes are the manifest's, one
    set for all (ingest reads every long log alike)."""
    p = smk.params
    rates, accels, fs = [], [], {}
    for path, source in zip(smk.input.logs, p.sources, strict=True):
        log = read_npz(path)
        fs[source] = {"fs_hz": float(log["fs_hz"])}  # a held log: its sensor's rate (ingest)
        skip = samples(p.burn_in_s, fs[source]["fs_hz"])
        rates.append({p.axis: log["rate_dps"][skip:]} | {
            k.removeprefix("rate_").removesuffix("_dps"): v[skip:] for k, v in log.items()
            if k.startswith("rate_") and k != "rate_dps"})
        accels.append({k.removeprefix("accel_").removesuffix("_ms2"): v[skip:] for k, v in sorted(log.items())
                       if k.startswith("accel_") and k.endswith("_ms2")})
    try:
        fs_hz = modelled_rate_hz(fs)
    except DataError as e:
        raise DataError(f"{p.manifest}: the IMU stage's records: {e}") from None
    return ({ax: records.as_input([r[ax] for r in rates]) for ax in rates[0]},
            {ax: records.as_input([a[ax] for a in accels]) for ax in accels[0]}, fs_hz)


def main(smk):
    p = smk.params
    rates, accels, fs_hz = read_records(smk)
    source = ", ".join(p.sources)
    if p.not_pooled:
        logging.info("%s: long logs at another commanded rate, not pooled with these records: %s",
                     p.manifest, ", ".join(p.not_pooled))
    jit.ensure_compiled([], allan.oadev, wavelet.gm_wv)
    jit.warmed("imu_noise", characterize.warm_up)  # one job compiles, the others load
    try:
        done = characterize.imu_noise(rates, accels, fs_hz, p.allan, p.gmwm, p.dynamic_allan)
    except ValueError as e:
        raise DataError(f"{source}: {e}") from None
    results, gm, dyn = done["gyro"], done["gyro_gmwm"], done["gyro_dynamic"]
    for name, res, fits in (("axis", results, gm), ("accelerometer axis", done["accel"], done["accel_gmwm"])):
        for axis, r in res.items():
            notes = (dynamic_allan.notes(dyn[axis], p.records) if name == "axis" else []) + (
                characterize.short_record_notes(r, fs_hz, p.allan) + characterize.gmwm_notes(fits[axis]))
            for note in notes:
                logging.warning("%s: %s %s: %s", source, name, axis, note)
            logging.info("%s %s: GMWM selected %s of %d candidates", name, axis, fits[axis]["model"],
                         len(fits[axis]["selection"]))
    # the records' own fits beside the pooled one and their agreement (no rows for one record)
    rec = characterize.records_tables(gm, fs_hz, p.records, p.gmwm, done["accel_gmwm"],
                                      {"gyro": rates, "accel": accels})
    write_json(smk.output.primary, results[p.axis])  # the Allan stage's raw series of a log alone
    files = characterize.outputs(dict(sorted(results.items())), fs_hz, p.sensor, p.rostopic,
                                 dict(sorted(gm.items())), done["accel"], done["accel_gmwm"],
                                 kalibr.default_band(fs_hz))
    write_csv(smk.output.terms, files["noise_terms.csv"])
    write_csv(smk.output.adev, files["allan_deviation.csv"])
    write_csv(smk.output.intervals, files["imu_intervals.csv"])
    write_text(smk.output.yaml, files["imu.yaml"])
    save_figure(files["allan_deviation.png"], smk.output.fig)
    for name in ("wavelet_variance", "gmwm_terms", "gmwm_selection", "noise_model_comparison",
                 "gmwm_robust_comparison"):
        write_csv(getattr(smk.output, name), files[f"{name}.csv"])
    for name, columns in ACCEL_EMPTY.items():
        table = files.get(name, pd.DataFrame(columns=columns))
        write_csv(getattr(smk.output, name.removesuffix(".csv")), table)
    save_figure(files["wavelet_variance.png"], smk.output.wv_fig)
    dyn_files = dynamic_allan.outputs(dict(sorted(dyn.items())), p.sensor, p.records)
    write_csv(smk.output.dynamic_allan, dyn_files["dynamic_allan.csv"])
    write_csv(smk.output.stationarity, dyn_files["stationarity.csv"])
    save_figure(dyn_files["dynamic_allan.png"], smk.output.dynamic_fig)
    write_csv(smk.output.records_agreement, rec["records_agreement.csv"])
    write_csv(smk.output.gmwm_records, rec["gmwm_records.csv"])
    write_csv(smk.output.bias_repeatability, rec["bias_repeatability.csv"])
    logging.info("%s: %s", source, characterize.records_summary(rec["records_agreement.csv"], len(p.records)))
    for note in characterize.records_notes(rec["records_agreement.csv"], file=smk.output.records_agreement):
        logging.warning("%s: %s", source, note)
    for note in repeatability.bias_notes(rec["bias_repeatability.csv"], file=smk.output.bias_repeatability,
                                         stationarity=dyn_files["stationarity.csv"]):
        logging.info("%s: %s", source, note)
    for _, row in files["imu_intervals.csv"].query("written").iterrows():
        logging.info("%s = %.4g %s (axis %s)", row.key, row.value, row.unit, row.axis)


run(main, snakemake)  # noqa: F821
