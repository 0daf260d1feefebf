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
