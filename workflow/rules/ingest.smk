# Stage 1: read and validate each raw log into a binary intermediate (t_s, rate_dps[, ref_dps]).
# One job per dataset reads all its logs: a log takes less than a start-up.

for _ds in MANIFESTS:

    rule:
        name:
            f"ingest_{rule_id(_ds)}"
        input:
            raw=[raw_path(_ds, i) for i in LOGS[_ds]],
            code=code("scripts/ingest.py"),
        output:
            [f"results/{_ds}/ingest/{i}.npz" for i in LOGS[_ds]],
        params:
            logs=[ingest_params(_ds, i) for i in LOGS[_ds]],
        threads: 1
        priority: PRIORITY["models"]
        resources:
            mem_mb=4000,
            runtime=20,
        conda:
            "../envs/gyroakf.yaml"
        log:
            f"logs/{_ds}/ingest.log",
        benchmark:
            f"benchmarks/results/{_ds}/ingest.tsv"
        script:
            "../../scripts/ingest.py"


rule data_quality:
    input:
        logs=lambda wc: [f"results/{wc.ds}/ingest/{i}.npz" for i in LOGS[wc.ds]],
        code=code("scripts/data_quality.py"),
    output:
        quality=report("results/{ds}/tables/data_quality.csv", caption="../report/data_quality.rst", category="0. Data", subcategory="{ds}", labels={"dataset": "{ds}", "item": "data quality"}),
        calibration=report("results/{ds}/tables/calibration.csv", caption="../report/calibration.rst", category="0. Data", subcategory="{ds}", labels={"dataset": "{ds}", "item": "calibration against the reference"}),
    params:
        logs=lambda wc: list(LOGS[wc.ds].values()),
    threads: 1
    resources:
        mem_mb=2000,
        runtime=5,
    localrule: True
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/data_quality.log",
    script:
        "../../scripts/data_quality.py"
