# Stage 5a: IMU noise characterisation of the long logs at the first one's rate, several of
# them records of one sensor with one model pooled over them, their agreement tested, each
# one's own fit written beside the pooled one and their means' spread against the in-run
# noise (the turn-on bias repeatability) (else the constant-rate log nearest 0 deg/s,
# common.smk imu_logs), every axis listed (Allan, GMWM, and the dynamic Allan
# deviation with the stationarity test), the accelerometer's too when the manifest's reader has
# accel: true (its tables empty otherwise), and Kalibr's imu.yaml (what allan_variance_ros / imu_utils give a ROS user). It needs only the
# ingested log, so it runs early; the Allan stage reads its result for the manifest's axis
# (``primary``) as the raw series of that log.


def imu_record_names(ds):
    """The IMU stage's records as its tables name them: the files, a segment's window added
    where one file gives several."""
    logs = [LOGS[ds][i] for i in imu_logs(ds)]
    files = [log["file"] for log in logs]
    return [f if files.count(f) == 1 else f"{f}[{log['t_start_s'] or 0:g}-{'end' if log['t_end_s'] is None else format(log['t_end_s'], 'g')}s]"
            for f, log in zip(files, logs)]


rule imu_noise:
    input:
        logs=lambda wc: [f"results/{wc.ds}/ingest/{i}.npz" for i in imu_logs(wc.ds)],
        code=code("scripts/imu_noise.py"),
    output:
        terms=report("results/{ds}/tables/imu_noise_terms.csv", caption="../report/imu_terms.rst", category="5. IMU noise (Kalibr)", subcategory="{ds}", labels={"dataset": "{ds}", "item": "noise terms per axis"}),
        adev="results/{ds}/tables/imu_allan_deviation.csv",
        yaml=report("results/{ds}/models/imu.yaml", caption="../report/imu_yaml.rst", category="5. IMU noise (Kalibr)", subcategory="{ds}", labels={"dataset": "{ds}", "item": "imu.yaml"}),
        intervals="results/{ds}/models/imu_intervals.csv",
        primary="results/{ds}/imu/primary_axis.json",
        fig=report("results/{ds}/figures/imu_allan_deviation.png", caption="../report/imu_fig.rst", category="5. IMU noise (Kalibr)", subcategory="{ds}", labels={"dataset": "{ds}", "item": "ADEV per axis"}),
        wavelet_variance="results/{ds}/tables/wavelet_variance.csv",
        gmwm_terms=report("results/{ds}/tables/gmwm_terms.csv", caption="../report/gmwm_terms.rst", category="5. IMU noise (Kalibr)", subcategory="{ds}", labels={"dataset": "{ds}", "item": "GMWM noise model"}),
        gmwm_selection="results/{ds}/tables/gmwm_selection.csv",
        gmwm_robust_comparison="results/{ds}/tables/gmwm_robust_comparison.csv",
        noise_model_comparison=report("results/{ds}/tables/noise_model_comparison.csv", caption="../report/noise_model_comparison.rst", category="5. IMU noise (Kalibr)", subcategory="{ds}", labels={"dataset": "{ds}", "item": "Allan vs GMWM"}),
        accel_noise_terms="results/{ds}/tables/imu_accel_noise_terms.csv",
        accel_allan_deviation="results/{ds}/tables/imu_accel_allan_deviation.csv",
        accel_gmwm_terms="results/{ds}/tables/imu_accel_gmwm_terms.csv",
        wv_fig=report("results/{ds}/figures/imu_wavelet_variance.png", caption="../report/gmwm_fig.rst", category="5. IMU noise (Kalibr)", subcategory="{ds}", labels={"dataset": "{ds}", "item": "wavelet variance and GMWM"}),
        dynamic_allan="results/{ds}/tables/imu_dynamic_allan.csv",
        stationarity=report("results/{ds}/tables/imu_stationarity.csv", caption="../report/imu_stationarity.rst", category="5. IMU noise (Kalibr)", subcategory="{ds}", labels={"dataset": "{ds}", "item": "stationarity of the noise"}),
        records_agreement=report("results/{ds}/tables/imu_records_agreement.csv", caption="../report/imu_records.rst", category="5. IMU noise (Kalibr)", subcategory="{ds}", labels={"dataset": "{ds}", "item": "agreement of the records"}),
        gmwm_records="results/{ds}/tables/imu_gmwm_records.csv",
        bias_repeatability=report("results/{ds}/tables/imu_bias_repeatability.csv", caption="../report/imu_bias_repeatability.rst", category="5. IMU noise (Kalibr)", subcategory="{ds}", labels={"dataset": "{ds}", "item": "turn-on bias repeatability"}),
        dynamic_fig=report("results/{ds}/figures/imu_dynamic_allan.png", caption="../report/imu_dynamic_allan.rst", category="5. IMU noise (Kalibr)", subcategory="{ds}", labels={"dataset": "{ds}", "item": "dynamic Allan deviation"}),
    params:
        allan=config["allan"],
        gmwm=config["gmwm"],
        dynamic_allan=config["dynamic_allan"],
        burn_in_s=config["experiments"]["burn_in_s"],
        axis=lambda wc: MANIFESTS[wc.ds]["axis"],
        sensor=lambda wc: MANIFESTS[wc.ds]["sensor"],
        rostopic=lambda wc: MANIFESTS[wc.ds]["reader"].get("topic"),
        sources=lambda wc: [raw_path(wc.ds, i) for i in imu_logs(wc.ds)],  # the user's files, for messages
        records=lambda wc: imu_record_names(wc.ds),
        # long logs at another commanded rate: another condition, not pooled (said in the log)
        not_pooled=lambda wc: [raw_path(wc.ds, i) for i in sorted(set(log_ids(wc.ds, "long")) - set(imu_logs(wc.ds)))],
        manifest=lambda wc: MANIFESTS[wc.ds]["manifest_path"],
    threads: 1
    priority: PRIORITY["analyses"]
    resources:
        mem_mb=4000,
        runtime=30,
        imu_kernels=1,  # one at a time (profiles/default)
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/imu_noise.log",
    benchmark:
        "benchmarks/results/{ds}/imu_noise.tsv"
    script:
        "../../scripts/imu_noise.py"
