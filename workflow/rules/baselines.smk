# Stage 4b: what a reviewer would compare A-KF with: adaptive-R filters, the RTS smoother,
# low-pass filters at equal lag, and the noise parameters by maximum likelihood.


rule mle_noise:
    input:
        logs=lambda wc: [f"results/{wc.ds}/ingest/{i}.npz" for i in rate_table_logs(wc.ds)],
        arima=rules.arima_model.output.model,
        variance=rules.variance_model.output.model,
        code=code("scripts/mle_noise.py"),
    output:
        model="results/{ds}/models/mle_noise.json",
        table=report("results/{ds}/tables/mle_noise.csv", caption="../report/mle_noise.rst", category="5. Beyond the paper", subcategory="{ds}", labels={"dataset": "{ds}", "item": "MLE noise parameters"}),
    params:
        rates=lambda wc: [LOGS[wc.ds][i]["rate_dps"] for i in rate_table_logs(wc.ds)],
        baselines=config["baselines"],
    threads: 1
    priority: PRIORITY["filters"]
    resources:
        mem_mb=2000,
        runtime=30,
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/mle_noise.log",
    benchmark:
        "benchmarks/results/{ds}/mle_noise.tsv"
    script:
        "../../scripts/mle_noise.py"


rule baselines:
    input:
        unpack(baseline_inputs),
        code=code("scripts/baselines.py"),
    output:
        table=report("results/{ds}/tables/baselines.csv", caption="../report/baselines.rst", category="5. Beyond the paper", subcategory="{ds}", labels={"dataset": "{ds}", "item": "baselines"}),
        fig=report("results/{ds}/figures/baselines_lag.png", caption="../report/baselines_fig.rst", category="5. Beyond the paper", subcategory="{ds}", labels={"dataset": "{ds}", "item": "variance against lag"}),
    params:
        exp=lambda wc: {"fs_hz": fs(wc.ds), **config["experiments"]},
        sources=config["filter"]["model_sources"],
        logs=lambda wc: {e: experiment_log(wc.ds, e) for e in available_experiments(wc.ds)},
        filter=config["filter"],
        baselines=config["baselines"],
    threads: 1
    priority: PRIORITY["analyses"]
    resources:
        mem_mb=4000,
        runtime=10,
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/baselines.log",
    script:
        "../../scripts/baselines.py"


rule monte_carlo_batch:
    input:
        calibration="results/{ds}/raw/simulation.json",
        code=code("scripts/monte_carlo_batch.py"),
    output:
        "results/{ds}/monte_carlo/batch_{batch}.json",  # kept: its params (the seeds) stay a rerun trigger
    params:
        sim=lambda wc: sim_params(wc.ds),
        cfg=lambda wc: monte_carlo_cfg(wc.ds),
        seeds=lambda wc: monte_carlo_batches(wc.ds)[int(wc.batch)],
    wildcard_constraints:
        batch="[0-9]+",
    threads: 1
    priority: PRIORITY["analyses"]
    resources:
        mem_mb=2000,
        runtime=30,
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/monte_carlo_batch_{batch}.log",
    benchmark:
        "benchmarks/results/{ds}/monte_carlo_batch_{batch}.tsv"
    script:
        "../../scripts/monte_carlo_batch.py"


rule monte_carlo:
    input:
        batches=lambda wc: expand(rules.monte_carlo_batch.output[0], ds=wc.ds,
                                  batch=range(len(monte_carlo_batches(wc.ds)))),
        code=code("scripts/monte_carlo.py"),
    output:
        replicates="results/{ds}/tables/monte_carlo.csv",
        summary=report("results/{ds}/tables/monte_carlo_summary.csv", caption="../report/monte_carlo.rst", category="5. Beyond the paper", subcategory="{ds}", labels={"dataset": "{ds}", "item": "Monte Carlo"}),
        fig=report("results/{ds}/figures/monte_carlo.png", caption="../report/monte_carlo_fig.rst", category="5. Beyond the paper", subcategory="{ds}", labels={"dataset": "{ds}", "item": "Monte Carlo spread"}),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/monte_carlo.log",
    script:
        "../../scripts/monte_carlo.py"
