"""Noise terms of every axis of the static or long log (Allan and GMWM), Kalibr's imu.yaml, and the
dynamic Allan deviation with the stationarity verdict of each axis."""
import logging

from gyroakf.common import jit
from gyroakf.common.errors import DataError
from gyroakf.common.units import samples
from gyroakf.experiments import characterize, dynamic_allan
from gyroakf.io.results import read_npz, save_figure, write_csv, write_json, write_text
from gyroakf.noise import allan, wavelet
from gyroakf.pipeline.rulekit import run


def main(smk):
    p = smk.params
    log = read_npz(smk.input.log)
    fs_hz = float(log["fs_hz"])  # a held log: its sensor's rate (ingest)
    skip = samples(p.burn_in_s, fs_hz)
    jit.ensure_compiled([], allan.oadev, wavelet.gm_wv)
    rates = {p.axis: log["rate_dps"][skip:]} | {
        k.removeprefix("rate_").removesuffix("_dps"): v[skip:] for k, v in log.items()
        if k.startswith("rate_") and k != "rate_dps"}
    results, gm, dyn = {}, {}, {}
    for axis, y in rates.items():
        try:
            results[axis] = characterize.series_noise(y, fs_hz, p.allan)
            gm[axis] = characterize.series_gmwm(y, fs_hz, p.gmwm, results[axis]["ieee952"])
            gm[axis]["comparison"] = characterize.robust_comparison(y, fs_hz, gm[axis], p.gmwm)
            dyn[axis] = dynamic_allan.series_dynamic(y, fs_hz, p.dynamic_allan)
        except ValueError as e:
            raise DataError(f"{p.source}: axis {axis}: {e}") from None
        for note in (dynamic_allan.notes(dyn[axis])
                     + characterize.short_record_notes(results[axis], fs_hz, p.allan)
                     + characterize.gmwm_notes(gm[axis])):
            logging.warning("%s: axis %s: %s", p.source, axis, note)
        logging.info("axis %s: GMWM selected %s of %d candidates", axis, gm[axis]["model"],
                     len(gm[axis]["selection"]))
    write_json(smk.output.primary, results[p.axis])  # the Allan stage's raw series of this log
    files = characterize.outputs(dict(sorted(results.items())), fs_hz, p.sensor, p.rostopic,
                                 dict(sorted(gm.items())))
    write_csv(smk.output.terms, files["noise_terms.csv"])
    write_csv(smk.output.adev, files["allan_deviation.csv"])
    write_csv(smk.output.intervals, files["imu_intervals.csv"])
    write_text(smk.output.yaml, files["imu.yaml"])
    save_figure(files["allan_deviation.png"], smk.output.fig)
    for name in ("wavelet_variance", "gmwm_terms", "gmwm_selection", "noise_model_comparison",
                 "gmwm_robust_comparison"):
        write_csv(getattr(smk.output, name), files[f"{name}.csv"])
    save_figure(files["wavelet_variance.png"], smk.output.wv_fig)
    dyn_files = dynamic_allan.outputs(dict(sorted(dyn.items())), p.sensor)
    write_csv(smk.output.dynamic_allan, dyn_files["dynamic_allan.csv"])
    write_csv(smk.output.stationarity, dyn_files["stationarity.csv"])
    save_figure(dyn_files["dynamic_allan.png"], smk.output.dynamic_fig)
    for _, row in files["imu_intervals.csv"].query("written").iterrows():
        logging.info("%s = %.4g %s (axis %s)", row.key, row.value, row.unit, row.axis)


run(main, snakemake)  # noqa: F821
