"""A changing-rate log's aligned residual (gyro minus the calibrated, delayed reference): the
noise series the time-series stages fit where a rig has no constant-rate or long log."""
from gyroakf.common.units import MS_PER_S
from gyroakf.io import calibration
from gyroakf.io.results import read_npz, write_npz
from gyroakf.pipeline.rulekit import run


def main(smk):
    f = read_npz(smk.input.log)
    log = calibration.residual_log(f["t_s"], f.get("raw_rate_dps", f["rate_dps"]),  # as read
                                   f.get("raw_ref_dps", f["ref_dps"]), float(f["fs_hz"]),
                                   smk.params.max_delay_ms / MS_PER_S)
    write_npz(smk.output[0], **log, fs_hz=f["fs_hz"])


run(main, snakemake)  # noqa: F821
