"""ADF and KPSS on each constant-rate log (mean removed) and its 1st and 2nd differences."""
from gyroakf.io.results import read_npz, write_csv
from gyroakf.noise import timeseries as ts
from gyroakf.pipeline.rulekit import run


def main(smk):
    alpha = smk.params.alpha
    rows, chosen = [], []
    for path, log_id, rate in zip(smk.input.logs, smk.params.logs["ids"], smk.params.logs["rates"]):
        tests = ts.stationarity_tests(read_npz(path)["rate_dps"][: smk.params.max_samples])
        d = ts.choose_d(tests, alpha)
        chosen.append(d)
        for r in tests:
            rows.append({"log_id": log_id, "rate_dps": rate, **r,
                         "adf_rejects_unit_root": r["adf_p"] < alpha,
                         "kpss_rejects_stationarity": r["kpss_p"] < alpha, "chosen_d_log": d})
    overall = ts.overall_d(chosen)
    write_csv(smk.output[0], [r | {"chosen_d_overall": overall} for r in rows])


run(main, snakemake)  # noqa: F821
