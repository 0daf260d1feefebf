# Stage 1: read and validate each raw log into a binary intermediate (t_s, rate_dps[, ref_dps]).


rule ingest:
    input:
        raw=lambda wc: raw_path(wc.ds, wc.log),
        code=code("scripts/ingest.py"),
    output:
        "results/{ds}/ingest/{log}.npz",
    params:
        ingest=ingest_params,
    threads: 1
    resources:
        mem_mb=4000,
        runtime=20,
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/ingest/{log}.log",
    script:
        "../../scripts/ingest.py"
