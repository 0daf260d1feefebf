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
        table=report("results/{ds}/tables/mle_noise.csv", caption="../report/mle_noise.rst", category="6. Beyond the paper", subcategory="{ds}", labels={"dataset": "{ds}", "item": "MLE noise parameters"}),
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


def arima_sources(ds):
    """The model sources with an ARIMA state model (not 'gmwm'): what the adaptive-R filters,
    the smoother and the Monte Carlo replicates (which refit the ARIMA model and V(w) per
    record, not GMWM) run with."""
    return [s for s in model_sources(ds) if s != "gmwm"]


def baseline_inputs(wc):
    """The first run of each experiment (the paper's runs; the table names the logs), filtered
    by KF and A-KF, and the models the baseline filters run with."""
    inp = {f"{s}_{e}": filtered_path(wc.ds, s, experiment_runs(wc.ds, e)[0])
           for s in arima_sources(wc.ds) for e in available_experiments(wc.ds)}
    inp |= {"arima": output_of("arima_model", wc.ds, "model")[0],
            "variance": output_of("variance_model", wc.ds, "model")[0]}
    if "fitted" in config["filter"]["model_sources"] and rate_table_logs(wc.ds):
        inp["mle"] = output_of("mle_noise", wc.ds, "model")[0]
    return inp


rule baselines:
    input:
        unpack(baseline_inputs),
        code=code("scripts/baselines.py"),
    output:
        table=report("results/{ds}/tables/baselines.csv", caption="../report/baselines.rst", category="6. Beyond the paper", subcategory="{ds}", labels={"dataset": "{ds}", "item": "baselines"}),
        fig=report("results/{ds}/figures/baselines_lag.png", caption="../report/baselines_fig.rst", category="6. Beyond the paper", subcategory="{ds}", labels={"dataset": "{ds}", "item": "variance against lag"}),
    params:
        exp=config["experiments"],
        sources=lambda wc: arima_sources(wc.ds),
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
    benchmark:
        "benchmarks/results/{ds}/baselines.tsv"
    script:
        "../../scripts/baselines.py"


def monte_carlo_batches(ds):
    """Seeds of each batch of replicates (one job each)."""
    mc = config["monte_carlo"]
    seeds = list(range(mc["first_seed"], mc["first_seed"] + mc["replicates"]))
    step = mc["replicates_per_job"]
    return [seeds[i:i + step] for i in range(0, len(seeds), step)]


def monte_carlo_cfg(ds):
    """What one replicate needs from the config and the manifest: the same choices the
    pipeline's rules make (d and AR order, possibly 'auto' / a criterion, included)."""
    ts_cfg, al = config["timeseries"], config["allan"]
    return {"rates_dps": [LOGS[ds][i]["rate_dps"] for i in log_ids(ds, "constant")],
            "constant_rate_dps": LOGS[ds][constant_rate_log(ds)]["rate_dps"],
            "variance_order": config["variance_model"]["order"],
            "max_order_checked": config["variance_model"]["max_order_checked"],
            "floor_dps2": config["variance_model"]["floor_dps2"],
            "d": ts_cfg["d"], "ar_order": ts_cfg["ar_order"], "max_ar_order": ts_cfg["max_ar_order"],
            "alpha": ts_cfg["alpha"], "max_test_samples": ts_cfg["max_test_samples"],
            "r_static": config["filter"]["r_static"], "rate_source": config["filter"]["rate_source"],
            "model_sources": arima_sources(ds),
            "burn_in_s": config["experiments"]["burn_in_s"],
            "taus_per_decade": al["taus_per_decade"], "max_tau_fraction": al["max_tau_fraction"],
            "adev_ranges_s": al["ratio_ranges_s"]}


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
        summary=report("results/{ds}/tables/monte_carlo_summary.csv", caption="../report/monte_carlo.rst", category="6. Beyond the paper", subcategory="{ds}", labels={"dataset": "{ds}", "item": "Monte Carlo"}),
        fig=report("results/{ds}/figures/monte_carlo.png", caption="../report/monte_carlo_fig.rst", category="6. Beyond the paper", subcategory="{ds}", labels={"dataset": "{ds}", "item": "Monte Carlo spread"}),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/monte_carlo.log",
    benchmark:
        "benchmarks/results/{ds}/monte_carlo.tsv"
    script:
        "../../scripts/monte_carlo.py"
