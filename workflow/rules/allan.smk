# Stage 5b: Allan deviation of raw, KF and A-KF on every long log, IEEE 952 terms, Fig. 9.
# One job per dataset for all logs and series: each series takes about a second, less than a
# start-up. The raw series of the log the IMU stage characterises is that stage's result for
# the manifest's axis (the same function of the same samples), read instead of recomputed.


def allan_inputs(ds):
    """The filtered file of every long log and model source, named <source>__<log>, and the
    IMU stage's result for the raw series of its log when that is a long log characterised
    alone (several records pooled give the pooled ADEV, not the log's)."""
    inp = {f"{s}__{log}": filtered_path(ds, s, log) for s in model_sources(ds)
           for log in log_ids(ds, "long")}
    if imu_log(ds) in log_ids(ds, "long") and len(imu_logs(ds)) == 1:
        inp["imu_raw"] = output_of("imu_noise", ds, "primary")[0]
    return inp | {"code": code("scripts/allan.py")}


def allan_series_source(ds, series):
    """(model source whose long-log file holds the series, column): raw from the first."""
    if series == "raw":
        return model_sources(ds)[0], "raw"
    return tuple(series.split("_", 1))


for _ds in [ds for ds in MANIFESTS if "long" in available_experiments(ds)]:

    rule:
        name:
            f"allan_{rule_id(_ds)}"
        input:
            **allan_inputs(_ds),
        output:
            series=[allan_path(_ds, log, s) for log in log_ids(_ds, "long") for s in allan_series_names(_ds)],
            adev=f"results/{_ds}/tables/allan_deviation.csv",
            terms=report(f"results/{_ds}/tables/allan_noise_terms.csv", caption="../report/allan_terms.rst", category="4. Allan deviation", subcategory=_ds, labels={"dataset": _ds, "item": "noise terms"}),
            ratios=report(f"results/{_ds}/tables/allan_ratios.csv", caption="../report/allan_ratios.rst", category="4. Allan deviation", subcategory=_ds, labels={"dataset": _ds, "item": "ADEV ratios"}),
            fig=report(f"results/{_ds}/figures/fig9_allan_deviation.png", caption="../report/fig9.rst", category="4. Allan deviation", subcategory=_ds, labels={"dataset": _ds, "item": "Fig. 9"}),
        params:
            allan=config["allan"],
            burn_in_s=config["experiments"]["burn_in_s"],
            logs=log_ids(_ds, "long"),
            sources=[raw_path(_ds, i) for i in log_ids(_ds, "long")],  # the user's files, for messages
            series={s: allan_series_source(_ds, s) for s in allan_series_names(_ds)},
            imu_log=imu_log(_ds) if len(imu_logs(_ds)) == 1 else None,
        threads: 1
        priority: PRIORITY["analyses"]
        resources:
            mem_mb=4000,
            runtime=60,
        conda:
            "../envs/gyroakf.yaml"
        log:
            f"logs/{_ds}/allan.log",
        benchmark:
            f"benchmarks/results/{_ds}/allan.tsv"
        script:
            "../../scripts/allan.py"
