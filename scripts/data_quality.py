"""Per dataset: the data-quality table (effective update rate, quantisation, spikes, gaps,
samples dropped by windows) and the calibration of the gyro against each reference."""
from gyroakf.io.results import read_npz, write_csv
from gyroakf.pipeline.rulekit import run


def fields(npz: dict, prefix: str) -> dict:
    return {k.removeprefix(prefix): v.item() for k, v in npz.items() if k.startswith(prefix)}


def main(smk):
    q_rows, c_rows = [], []
    for log, path in zip(smk.params.logs, smk.input.logs, strict=True):
        f = read_npz(path)
        where = {"log": log["id"], "kind": log["kind"], "file": log["file"],
                 "t_start_s": log["t_start_s"], "t_end_s": log["t_end_s"]}
        q_rows.append(where | fields(f, "quality_"))
        cal = fields(f, "calibration_")
        if cal:
            c_rows.append(where | cal)
    write_csv(smk.output.quality, q_rows)
    cols = ["log", "kind", "file", "t_start_s", "t_end_s", "bias_dps", "bias_se_dps", "scale",
            "scale_se", "sign", "delay_ms", "delay_se_ms", "hold_delay_ms", "delay_at_limit", "max_delay_ms",
            "residual_var_dps2", "n", "hac_lags", "ref_span_dps", "applied"]
    write_csv(smk.output.calibration, c_rows, columns=cols)


run(main, snakemake)  # noqa: F821
