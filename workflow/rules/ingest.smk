# Stage 1: read and validate each raw log into a binary intermediate (t_s, rate_dps[, ref_dps]).
# One job per dataset reads all its logs: a log takes less than a start-up.

def ingest_params(ds, log_id):
    m, log = MANIFESTS[ds], LOGS[ds][log_id]
    ref = profile = None
    if log["kind"] == "changing":
        entry = m["changing_rate_logs"][int(log_id.split("_")[1])]
        if "reference_column" in entry:
            ref = {"column": entry["reference_column"], "unit": entry.get("reference_unit", "dps"),
                   "sign": entry.get("reference_sign", 1)}
        else:
            profile = entry["reference_profile"]
    return {"reader": m["reader"], "fs_hz": m["sample_rate_hz"], "gyro_unit": m["gyro_unit"],
            "window": [log["t_start_s"], log["t_end_s"]], "calibration": m["calibration"],
            "min_samples": m["min_samples"], "reference": ref, "profile": profile,
            "axis": m["axis"], "axes": m.get("axes", [m["axis"]]), "despike_sigma": m.get("despike_sigma"),
            "kind": log["kind"], "rate_dps": log["rate_dps"] if log["kind"] == "constant" else None,
            "rate_tolerance_dps": m["constant_rate_tolerance_dps"],
            # the log's content: a new one reruns the job whatever its mtime (params trigger)
            "sha256": CHECKSUMS.get(ds, {}).get(log_id)}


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
    benchmark:
        "benchmarks/results/{ds}/data_quality.tsv"
    script:
        "../../scripts/data_quality.py"
