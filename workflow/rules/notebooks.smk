# Stage 7: the notebooks a researcher opens, executed headless and saved with their outputs
# (results/<ds>/notebooks/). They recompute from the ingested logs and the models with the
# package's functions; the same files open by hand with `jupyter lab notebooks/`. Each rule
# lists what its notebook reads, so the executed copy depends on nothing else.


def notebook_code():
    return pkg("notebook", "io", "plotting")


rule notebook_variance_model:
    input:
        logs=lambda wc: ingested(wc.ds, "constant"),
        table1="results/{ds}/tables/table1_variance.csv",
        model="results/{ds}/models/variance_model.json",
        orders="results/{ds}/tables/variance_order_selection.csv",
        code=notebook_code() + pkg("variance"),
    output:
        touch("results/{ds}/notebooks/01_variance_model.done"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    localrule: True
    conda:
        "../envs/gyroakf.yaml"
    log:
        notebook="results/{ds}/notebooks/01_variance_model.ipynb",
    notebook:
        "../../notebooks/01_variance_model.ipynb"


rule notebook_time_series_model:
    input:
        logs=lambda wc: ingested(wc.ds, "constant"),
        stationarity="results/{ds}/tables/stationarity.csv",
        orders="results/{ds}/tables/ar_order_selection.csv",
        arima="results/{ds}/models/arima_model.json",
        fig4="results/{ds}/figures/fig4_residual_variance.png",
        code=notebook_code(),
    output:
        touch("results/{ds}/notebooks/02_time_series_model.done"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    localrule: True
    conda:
        "../envs/gyroakf.yaml"
    log:
        notebook="results/{ds}/notebooks/02_time_series_model.ipynb",
    notebook:
        "../../notebooks/02_time_series_model.ipynb"


def filtering_notebook_inputs(wc):
    r, exps = f"results/{wc.ds}", available_experiments(wc.ds)
    inp = {"constant": f"{r}/ingest/{constant_rate_log(wc.ds)}.npz",
           "table1": f"{r}/tables/table1_variance.csv", "arima": f"{r}/models/arima_model.json",
           "variance": f"{r}/models/variance_model.json",
           "table2": f"{r}/tables/table2_constant_rate.csv", "needed": f"{r}/tables/sensitivity_needed.csv",
           "baselines": f"{r}/tables/baselines.csv", "code": notebook_code() + pkg("kalman", "metrics", "variance")}
    if "changing" in exps:
        inp |= {"changing_log": f"{r}/ingest/{experiment_log(wc.ds, 'changing')}.npz",
                "changing": f"{r}/tables/changing_rate.csv"}
    if "long" in exps:
        inp["long"] = f"{r}/tables/long_term.csv"
    return inp


rule notebook_filtering:
    input:
        unpack(filtering_notebook_inputs),
    output:
        touch("results/{ds}/notebooks/03_filtering_experiments.done"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    localrule: True
    conda:
        "../envs/gyroakf.yaml"
    log:
        notebook="results/{ds}/notebooks/03_filtering_experiments.ipynb",
    notebook:
        "../../notebooks/03_filtering_experiments.ipynb"


def allan_notebook_inputs(wc):
    r = f"results/{wc.ds}"
    inp = {"terms": rules.imu_noise.output.terms, "adev": rules.imu_noise.output.adev,
           "yaml": rules.imu_noise.output.yaml, "intervals": rules.imu_noise.output.intervals,
           "code": notebook_code() + pkg("characterize")}
    if "long" in available_experiments(wc.ds):
        inp |= {s: f"{r}/allan/{s}.json" for s in allan_series_names()}
        inp["ratios"] = f"{r}/tables/allan_ratios.csv"
    return {k: v.format(ds=wc.ds) if isinstance(v, str) else v for k, v in inp.items()}


rule notebook_allan:
    input:
        unpack(allan_notebook_inputs),
    output:
        touch("results/{ds}/notebooks/04_allan_deviation.done"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    localrule: True
    conda:
        "../envs/gyroakf.yaml"
    log:
        notebook="results/{ds}/notebooks/04_allan_deviation.ipynb",
    notebook:
        "../../notebooks/04_allan_deviation.ipynb"
