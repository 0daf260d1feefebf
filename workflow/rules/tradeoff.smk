# Stage 4c: the noise-versus-lag trade-off of every filter family (gyroakf.experiments.tradeoff), the
# lag budgets, and bootstrap intervals of every filtered ratio. One job per dataset with a
# constant-rate run (the changing-rate and long runs are used when the dataset has them).


def tradeoff_inputs(wc):
    """The first log of each experiment (ingested), the models, and every filtered run of
    the filter stage (for the intervals), as <experiment>__<source>__<i>."""
    ds, exps = wc.ds, available_experiments(wc.ds)
    inp = {e: f"results/{ds}/ingest/{experiment_log(ds, e)}.npz" for e in exps}
    inp |= {"arima": output_of("arima_model", ds, "model")[0],
            "variance": output_of("variance_model", ds, "model")[0]}
    if "gmwm" in model_sources(ds):
        inp["gmwm_terms"] = output_of("imu_noise", ds, "gmwm_terms")[0]
    for e in exps:
        for s, paths in filtered(ds, e).items():
            inp |= {f"{e}__{s}__{i}": p for i, p in enumerate(paths)}
    return inp


def tradeoff_runs(ds):
    """Labels of the filtered runs tradeoff_inputs names: experiment, log, model source."""
    return [{"key": f"{e}__{s}__{i}", "experiment": e, "log": run_log(ds, r), "model_source": s}
            for e in available_experiments(ds) for s in model_sources(ds)
            for i, r in enumerate(experiment_runs(ds, e))]


def _tradeoff_report(path, caption, item):
    return report(f"results/{{ds}}/{path}", caption=f"../report/{caption}", category="6. Beyond the paper",
                  subcategory="{ds}", labels={"dataset": "{ds}", "item": item})


rule tradeoff:
    input:
        unpack(tradeoff_inputs),
        code=code("scripts/tradeoff.py"),
    output:
        table=_tradeoff_report("tables/tradeoff.csv", "tradeoff.rst", "noise-lag trade-off"),
        budget=_tradeoff_report("tables/lag_budget.csv", "lag_budget.rst", "lag budgets"),
        verdicts=_tradeoff_report("tables/tradeoff_verdicts.csv", "tradeoff_verdicts.rst", "paper's filters on the frontier"),
        intervals=_tradeoff_report("tables/intervals.csv", "intervals.rst", "bootstrap intervals"),
        fig=_tradeoff_report("figures/tradeoff.png", "tradeoff_fig.rst", "noise-lag trade-off figure"),
    params:
        cfg=lambda wc: config["tradeoff"] | {"burn_in_s": config["experiments"]["burn_in_s"],
                                             "max_lag_s": config["experiments"]["max_lag_s"],
                                             "vb_iterations": config["baselines"]["vb_iterations"]},
        sources=lambda wc: model_sources(wc.ds),
        filter=config["filter"],
        axis=lambda wc: MANIFESTS[wc.ds]["axis"],
        imu_rate_dps=lambda wc: imu_rate(wc.ds),
        runs=lambda wc: tradeoff_runs(wc.ds),
    threads: 1
    priority: PRIORITY["analyses"]
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/tradeoff.log",
    benchmark:
        "benchmarks/results/{ds}/tradeoff.tsv"
    script:
        "../../scripts/tradeoff.py"
