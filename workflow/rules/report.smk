# Stage 6: the reproduction report (paper versus this dataset, with computed reasons).


rule reproduction:
    input:
        unpack(reproduction_inputs),
        code=code("scripts/reproduction.py"),
    output:
        md="results/{ds}/reproduction.md",
        csv=report("results/{ds}/tables/reproduction.csv", caption="../report/reproduction.rst", category="0. Reproduction", subcategory="{ds}", labels={"dataset": "{ds}", "item": "paper vs ours"}),
    params:
        max_ar_order=config["timeseries"]["max_ar_order"],
        variance_source=config["variance_model"]["source"],
        table2_want_dps=lambda wc: MANIFESTS[wc.ds].get("experiments", {}).get(
            "constant_rate_dps", config["experiments"]["constant_rate_dps"]),
        max_lag_s=config["experiments"]["max_lag_s"],
        scale_tolerance=lambda wc: MANIFESTS[wc.ds]["calibration"]["scale_tolerance"],
        logs=lambda wc: {k: log_ids(wc.ds, k) for k in ("constant", "changing", "long")},
        movmean_window_s=config["experiments"]["movmean_window_s"],
        tradeoff_level=config["tradeoff"]["level"],
        monte_carlo_off=lambda wc: ("manifest simulate.monte_carlo: false"
                                    if wc.ds in SIMULATED and not MANIFESTS[wc.ds]["simulate"]["monte_carlo"]
                                    else f"config monte_carlo.replicates: {config['monte_carlo']['replicates']}"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/reproduction.log",
    localrule: True
    script:
        "../../scripts/reproduction.py"
