# Stage 1: read and validate each raw log into a binary intermediate (t_s, rate_dps[, ref_dps]).


def ingest_params(wc):
    m, log = MANIFESTS[wc.ds], LOGS[wc.ds][wc.log]
    ref = None
    if log["kind"] == "changing":
        k = int(wc.log.split("_")[1])
        ref = {"column": m["changing_rate_logs"][k]["reference_column"]}
    return {"reader": m["reader"], "fs_hz": m["sample_rate_hz"], "gyro_unit": m["gyro_unit"],
            "min_samples": m["min_samples"], "reference": ref}


rule ingest:
    input:
        lambda wc: raw_path(wc.ds, wc.log),
    output:
        "results/{ds}/ingest/{log}.npz",
    params:
        ingest=ingest_params,
    log:
        "logs/{ds}/ingest/{log}.log",
    script:
        "../../scripts/ingest.py"
