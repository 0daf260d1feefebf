"""Table 1: variance of the raw output at each constant rate (files of one rate pooled); a rig
without rate-table logs takes the binned aligned residual (table1_residual.csv)."""
from gyroakf.io.results import read_csv, read_npz, write_csv, write_text
from gyroakf.noise import variance
from gyroakf.pipeline.rulekit import run
from gyroakf.report import markdown


def main(smk):
    if hasattr(smk.input, "residual"):  # no rate table: the binned aligned residual stands in
        t = read_csv(smk.input.residual)
        rows = [{"rate_dps": float(r), "n": int(n), "n_files": 0, "mean_dps": float(m), "var_dps2": float(v)}
                for r, n, m, v in zip(t["rate_dps"], t["n"], t["ref_mean_dps"], t["var_dps2"])]
    else:
        by_rate = {}
        for path, rate in zip(smk.input.logs, smk.params.rates, strict=True):
            by_rate.setdefault(rate, []).append(variance.log_stats(read_npz(path)["rate_dps"]))
        rows = variance.table1(by_rate)
    source = "aligned residual" if hasattr(smk.input, "residual") else "rate table"
    write_csv(smk.output.csv, [r | {"source": source} for r in rows])
    md = markdown.table(([f"{r['rate_dps']:g}", str(r["n"]), f"{r['mean_dps']:.4f}", f"{r['var_dps2']:.4f}"]
                         for r in rows),
                        ["rate (deg/s)", "n", "mean (deg/s)", "variance ((deg/s)^2)"], "rrrr")
    write_text(smk.output.md, "\n".join(md) + "\n")


run(main, snakemake)  # noqa: F821
