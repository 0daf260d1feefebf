# Stage 7: the paper's filtered numbers under each simulated sensor hypothesis (issue 16):
# per dataset the forensic rows, then one cross-dataset table and the report's summary.


def forensic_inputs(wc):
    logs = {e: f"results/{wc.ds}/ingest/{experiment_log(wc.ds, e)}.npz"
            for e in ("constant", "changing", "long")}
    return logs | {"arima": output_of("arima_model", wc.ds, "model")[0],
                   "variance": output_of("variance_model", wc.ds, "model")[0]}


rule forensic:
    input:
        unpack(forensic_inputs),
        code=code("scripts/forensic.py"),
    output:
        "results/{ds}/tables/forensic.csv",
    params:
        rates_dps=lambda wc: {e: LOGS[wc.ds][experiment_log(wc.ds, e)]["rate_dps"]
                              for e in ("constant", "changing", "long")},
        cfg=lambda wc: {"fs_hz": fs(wc.ds),
                        "burn_in": int(round(config["experiments"]["burn_in_s"] * fs(wc.ds))),
                        "window": int(round(config["experiments"]["movmean_window_s"] * fs(wc.ds))),
                        "max_lag": int(round(config["experiments"]["max_lag_s"] * fs(wc.ds))),
                        "taus_per_decade": config["allan"]["taus_per_decade"],
                        "max_tau_fraction": config["allan"]["max_tau_fraction"],
                        "tau_ranges_s": config["allan"]["ratio_ranges_s"],
                        "r_over_q": [config["experiments"]["sensitivity"]["r_over_q_min"],
                                     config["experiments"]["sensitivity"]["r_over_q_max"]],
                        "points": config["hypotheses"]["points"],
                        "tolerance": config["hypotheses"]["tolerance"]},
    threads: 1
    priority: PRIORITY["analyses"]
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/forensic.log",
    benchmark:
        "benchmarks/results/{ds}/forensic.tsv"
    script:
        "../../scripts/forensic.py"


rule hypotheses:
    input:
        unpack(lambda wc: {f"{ds}_{k}": p for ds in hypothesis_datasets() for k, p in (
            ("forensic", output_of("forensic", ds)[0]),
            ("sweep", experiment_output(ds, "sensitivity_needed")[0]),
            ("simulation", f"results/{ds}/raw/simulation.json"))}),
        code=code("scripts/hypotheses.py"),
    output:
        csv=report("results/hypotheses.csv", caption="../report/hypotheses.rst", category="0. Reproduction", subcategory="hypotheses", labels={"dataset": "all simulated", "item": "hypotheses table"}),
        md="results/hypotheses.md",
        summary=report("results/hypotheses_summary.txt", caption="../report/hypotheses_summary.rst", category="0. Reproduction", subcategory="hypotheses", labels={"dataset": "all simulated", "item": "hypotheses summary"}),
    params:
        datasets=hypothesis_datasets(),
        tolerance=config["hypotheses"]["tolerance"],
        monte_carlo=[ds for ds in hypothesis_datasets() if monte_carlo_on(ds)],
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    localrule: True
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/hypotheses.log",
    benchmark:
        "benchmarks/results/hypotheses.tsv"
    script:
        "../../scripts/hypotheses.py"
